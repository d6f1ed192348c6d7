// The offline cache: a service worker that answers the app's own requests from the
// network while there is one, and from its cache when there is not. The page sends it the
// URLs it loaded (pages, scripts, styles, the solver worker, the wasm module, the shipped
// files) once the demo is up, so a worker started after going offline (after a Cancel, or
// a crash) still finds its script and the wasm core.

const cacheName = 'regrade-offline-v1';
const scope = self as unknown as ServiceWorkerGlobalScope;

scope.addEventListener('install', () => void scope.skipWaiting());
scope.addEventListener('activate', (event) => event.waitUntil(scope.clients.claim()));

scope.addEventListener('message', (event: ExtendableMessageEvent) => {
  const urls = (event.data?.cache ?? []) as string[];
  const sameOrigin = urls.filter((url) => new URL(url).origin === scope.location.origin);
  event.waitUntil(
    caches
      .open(cacheName)
      .then((cache) => cache.addAll([...new Set(sameOrigin)]))
      .then(() => event.source?.postMessage({ cached: sameOrigin.length })),
  );
});

scope.addEventListener('fetch', (event: FetchEvent) => {
  const { request } = event;
  if (request.method !== 'GET' || new URL(request.url).origin !== scope.location.origin) return;
  event.respondWith(
    fetch(request).then(
      (response) => {
        if (response.ok && response.type === 'basic') {
          const copy = response.clone();
          void caches.open(cacheName).then((cache) => cache.put(request, copy));
        }
        return response;
      },
      async (error) => (await caches.match(request, { ignoreSearch: false })) ?? Promise.reject(error),
    ),
  );
});
