#!/usr/bin/env node
// `npm run build`: the app into dist/ (vite) and the embeddable library into dist/lib/
// (tsc: plain ES modules with type declarations, plus the wasm package beside them), so
// that `import { transferGarment } from 'regrade'` works from node and from bundlers.
import { cpSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { generatedDir, root, run } from './setup.mjs';

const node = process.execPath;
try {
run(node, [join(root, 'node_modules', 'vite', 'bin', 'vite.js'), 'build', '--logLevel', 'warn'], { what: 'vite build' });
const lib = join(root, 'dist', 'lib');
rmSync(lib, { recursive: true, force: true });
run(node, [join(root, 'node_modules', 'typescript', 'bin', 'tsc'), '-p', 'tsconfig.lib.json'], { what: 'tsc (library)' });
cpSync(generatedDir, join(lib, 'generated'), { recursive: true, filter: (src) => !src.endsWith('.source-hash') });
// The worker URL names the TypeScript source (for vite); the built library has the .js.
const index = join(lib, 'lib', 'index.js');
const text = readFileSync(index, 'utf8');
if (!text.includes("'../solver/worker.ts'")) throw new Error('build: the worker URL in web/lib/index.ts changed; update scripts/build.mjs');
writeFileSync(index, text.replaceAll("'../solver/worker.ts'", "'../solver/worker.js'"));
console.log(`[build] app in dist/, library in dist/lib/`);
} catch (error) {
  console.error(`\x1b[31m[build] failed:\x1b[0m ${error.message}`);
  process.exit(1);
}
