#!/usr/bin/env node
// `npm run build`: the app into dist/ (vite) and the embeddable library into dist/lib/
// (tsc: plain ES modules with type declarations, plus the wasm package beside them), so
// that `import { transferGarment } from 'regrade'` works from node and from bundlers.
import { cpSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { generatedDir, root, run } from './setup.mjs';

const node = process.execPath;
try {
run(node, [join(root, 'node_modules', 'vite', 'bin', 'vite.js'), 'build', '--logLevel', 'warn'], { what: 'vite build' });
const lib = join(root, 'dist', 'lib');
rmSync(lib, { recursive: true, force: true });
run(node, [join(root, 'node_modules', 'typescript', 'bin', 'tsc'), '-p', 'tsconfig.lib.json'], { what: 'tsc (library)' });
cpSync(generatedDir, join(lib, 'generated'), { recursive: true, filter: (src) => !src.endsWith('.source-hash') });
console.log(`[build] app in dist/, library in dist/lib/`);
} catch (error) {
  console.error(`\x1b[31m[build] failed:\x1b[0m ${error.message}`);
  process.exit(1);
}
