// Offline use: registers the service worker (web/sw.ts, built to the site's root) and
// waits until it controls the page, so the solver worker and the wasm core are fetched
// through it; then hands it every URL the app has loaded plus the shipped characters, to
// keep for when the network is gone. Only in the built app (the dev server has no sw.js).

/** Resolves once the page is controlled by the offline cache (or at once without one). */
export async function controlledByOfflineCache(timeoutMs = 3000): Promise<boolean> {
  if (!import.meta.env.PROD || !('serviceWorker' in navigator)) return false;
  try {
    await navigator.serviceWorker.register('./sw.js');
    if (navigator.serviceWorker.controller) return true;
    return await new Promise<boolean>((resolve) => {
      const timer = setTimeout(() => resolve(false), timeoutMs);
      navigator.serviceWorker.addEventListener('controllerchange', () => (clearTimeout(timer), resolve(true)), { once: true });
    });
  } catch {
    return false; // no offline cache (e.g. a private window); the app works online
  }
}

/** Asks the offline cache to keep these URLs and everything loaded so far; resolves with
 * how many it stored. */
export function keepForOffline(urls: string[]): Promise<number> {
  const controller = navigator.serviceWorker?.controller;
  if (!controller) return Promise.resolve(0);
  const loaded = performance.getEntriesByType('resource').map((entry) => entry.name);
  const all = [location.href, ...loaded, ...urls.map((u) => new URL(u, location.href).href)].filter((url) => url.startsWith(location.origin));
  return new Promise((resolve) => {
    const onReply = (event: MessageEvent) => {
      if (typeof event.data?.cached !== 'number') return;
      navigator.serviceWorker.removeEventListener('message', onReply);
      resolve(event.data.cached);
    };
    navigator.serviceWorker.addEventListener('message', onReply);
    controller.postMessage({ cache: all });
  });
}
