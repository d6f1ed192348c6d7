import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const page = (path: string) => fileURLToPath(new URL(path, import.meta.url));

// The app lives in web/, the shipped demo data in public/, the build goes to dist/.
export default defineConfig({
  root: 'web',
  publicDir: '../public',
  base: './',
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
    rollupOptions: {
      input: {
        app: page('./web/index.html'),
        'fitting-room': page('./web/examples/fitting-room.html'),
        'solver-client': page('./web/examples/solver-client.html'),
        // The service worker must sit at the root to control the whole app.
        sw: page('./web/sw.ts'),
      },
      output: { entryFileNames: (chunk) => (chunk.name === 'sw' ? 'sw.js' : 'assets/[name]-[hash].js') },
    },
  },
  worker: { format: 'es' },
  server: { fs: { allow: ['..'] } },
});
