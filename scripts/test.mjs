#!/usr/bin/env node
// `npm test`: every test, in order, stopping at the first failure:
//   1. cargo test for the whole workspace (native);
//   2. the core crate's dependency tree has no wasm-bindgen (native and wasm32);
//   3. the wasm build (up to date after setup; rebuilt here if a source changed);
//   4. the TypeScript type check, then vitest in node against the real wasm (tests/node);
//   5. the app built with vite, and the browser tests (tests/browser): playwright-core
//      driving Debian's /usr/bin/chromium against it, served on localhost.
import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { buildWasm, root, run, SetupError } from './setup.mjs';

const stages = [];
function stage(name, body) {
  const started = Date.now();
  console.log(`\n\x1b[1m[test] ${name}\x1b[0m`);
  body();
  stages.push([name, (Date.now() - started) / 1000]);
}

const node = process.execPath;
const bin = (pkg, file) => join(root, 'node_modules', pkg, file);

function checkCoreHasNoWasmBindgen() {
  for (const target of [[], ['--target', 'wasm32-unknown-unknown']]) {
    const tree = spawnSync('cargo', ['tree', '-p', 'regrade-core', '-e', 'normal,build', '--prefix', 'none', ...target], {
      cwd: root,
      encoding: 'utf8',
    });
    if (tree.status !== 0) throw new SetupError(`cargo tree failed: ${tree.stderr}`);
    const offending = tree.stdout.split('\n').filter((line) => /^(wasm-bindgen|js-sys|web-sys)\b/.test(line));
    if (offending.length > 0) {
      throw new SetupError(`regrade-core must not depend on wasm-bindgen, but its tree has: ${offending.join(', ')}`);
    }
    console.log(`regrade-core ${target.length ? 'wasm32' : 'native'}: ${new Set(tree.stdout.split('\n').filter(Boolean)).size} crates, no wasm-bindgen`);
  }
}

try {
  stage('cargo test --workspace', () => run('cargo', ['test', '--workspace'], { what: 'cargo test' }));
  stage('core dependency check', checkCoreHasNoWasmBindgen);
  stage('wasm build', () => buildWasm());
  stage('build: app and library', () => run(node, [join(root, 'scripts', 'build.mjs')], { what: 'npm run build' }));
  stage('typescript check', () => run(node, [bin('typescript', 'bin/tsc'), '-p', 'tsconfig.json'], { what: 'tsc' }));
  stage('vitest: wasm in node', () => run(node, [bin('vitest', 'vitest.mjs'), 'run', '--project', 'node'], { what: 'vitest (node)' }));
  stage('vitest: browser tests', () =>
    run(node, [bin('vitest', 'vitest.mjs'), 'run', '--project', 'browser'], { what: 'vitest (browser)' }),
  );
} catch (error) {
  console.error(`\n\x1b[31m[test] failed:\x1b[0m ${error.message}`);
  process.exit(1);
}
console.log('\n[test] all stages passed:');
for (const [name, seconds] of stages) console.log(`  ${name.padEnd(28)} ${seconds.toFixed(1)} s`);
