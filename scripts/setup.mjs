#!/usr/bin/env node
// The set-up shared by `npm start` and `npm test`. Each step runs only where it is needed,
// so a second run takes a few seconds:
//   1. `npm ci` when node_modules is missing or older than package-lock.json;
//   2. the `wasm32-unknown-unknown` Rust target;
//   3. `wasm-bindgen-cli` at exactly the version of the `wasm-bindgen` crate in Cargo.lock;
//   4. the wasm package (cargo → wasm-bindgen → npm binaryen's wasm-opt) into web/generated/,
//      rebuilt when a source of the crates it contains changed;
//   5. with --browser: Debian's chromium for the browser tests.
// Uses node built-ins only: it runs before `npm ci`.

import { spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync, readdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { homedir } from 'node:os';
import { delimiter, dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = join(dirname(fileURLToPath(import.meta.url)), '..');

// rustup installs cargo into ~/.cargo/bin, which a non-login shell may not have on PATH;
// every script that imports this module (and what it starts) then finds it.
const cargoBin = join(homedir(), '.cargo', 'bin');
if (existsSync(cargoBin) && !(process.env.PATH ?? '').split(delimiter).includes(cargoBin)) {
  process.env.PATH = `${cargoBin}${delimiter}${process.env.PATH ?? ''}`;
}
export const generatedDir = join(root, 'web', 'generated');
const wasmCrates = ['crates/core', 'crates/formats', 'crates/job', 'crates/wasm'];
const wasmTarget = 'wasm32-unknown-unknown';

export function step(message) {
  console.log(`\x1b[1m[setup]\x1b[0m ${message}`);
}

export class SetupError extends Error {}

/** Runs a command with inherited output; throws a SetupError naming the step when it fails. */
export function run(command, args, { what, cwd = root, env } = {}) {
  const result = spawnSync(command, args, { cwd, stdio: 'inherit', env: env ?? process.env });
  if (result.error) throw new SetupError(`${what ?? command}: could not run '${command}': ${result.error.message}`);
  if (result.status !== 0) {
    throw new SetupError(`${what ?? command}: '${command} ${args.join(' ')}' exited with status ${result.status}`);
  }
}

/** Runs a command and returns its standard output, or null when it cannot run or fails. */
function capture(command, args) {
  const result = spawnSync(command, args, { cwd: root, encoding: 'utf8' });
  return result.status === 0 ? result.stdout : null;
}

function ensureNodeModules() {
  const lock = join(root, 'package-lock.json');
  const installed = join(root, 'node_modules', '.package-lock.json');
  if (existsSync(installed) && statSync(installed).mtimeMs >= statSync(lock).mtimeMs) return;
  step('installing npm packages (npm ci)');
  run('npm', ['ci', '--no-audit', '--no-fund'], { what: 'npm ci' });
}

function ensureWasmTarget() {
  const installed = capture('rustup', ['target', 'list', '--installed']);
  if (installed === null) throw new SetupError('rustup is not available: install Rust with rustup (https://rustup.rs)');
  if (installed.split('\n').includes(wasmTarget)) return;
  step(`adding the Rust target ${wasmTarget}`);
  run('rustup', ['target', 'add', wasmTarget], { what: 'rustup target add' });
}

/** The `wasm-bindgen` version pinned in Cargo.lock. */
export function pinnedWasmBindgenVersion() {
  const lock = readFileSync(join(root, 'Cargo.lock'), 'utf8');
  const match = lock.match(/\[\[package\]\]\nname = "wasm-bindgen"\nversion = "([^"]+)"/);
  if (!match) throw new SetupError('Cargo.lock has no wasm-bindgen package: run `cargo generate-lockfile`');
  return match[1];
}

function ensureWasmBindgenCli() {
  const wanted = pinnedWasmBindgenVersion();
  const have = capture('wasm-bindgen', ['--version'])?.trim().split(/\s+/)[1];
  if (have === wanted) return;
  step(`installing wasm-bindgen-cli ${wanted}${have ? ` (found ${have})` : ''}: cargo install, about 6 minutes`);
  run('cargo', ['install', 'wasm-bindgen-cli', '--version', wanted], { what: 'installing wasm-bindgen-cli' });
}

function listFiles(dir) {
  if (!existsSync(dir)) return [];
  return readdirSync(dir, { withFileTypes: true }).flatMap((entry) => {
    const path = join(dir, entry.name);
    if (entry.isDirectory()) return entry.name === 'target' ? [] : listFiles(path);
    return [path];
  });
}

/** A hash of everything the wasm package is built from. */
function wasmSourceHash() {
  const hash = createHash('sha256');
  const files = [join(root, 'Cargo.toml'), join(root, 'Cargo.lock'), join(root, '.cargo', 'config.toml'), join(root, 'scripts', 'setup.mjs')];
  for (const crate of wasmCrates) files.push(...listFiles(join(root, crate)));
  for (const file of files.sort()) {
    hash.update(relative(root, file));
    hash.update('\0');
    hash.update(readFileSync(file));
    hash.update('\0');
  }
  return hash.digest('hex');
}

/** Builds web/generated/ (regrade_wasm.js, regrade_wasm_bg.wasm, .d.ts) when out of date. */
export function buildWasm({ force = false } = {}) {
  const stamp = join(generatedDir, '.source-hash');
  const hash = wasmSourceHash();
  const outputs = ['regrade_wasm.js', 'regrade_wasm_bg.wasm', 'regrade_wasm.d.ts'].map((f) => join(generatedDir, f));
  if (!force && outputs.every(existsSync) && existsSync(stamp) && readFileSync(stamp, 'utf8') === hash) {
    step('wasm package is up to date');
    return;
  }
  step('building the wasm core (cargo, profile wasm)');
  run('cargo', ['build', '-p', 'regrade-wasm', '--target', wasmTarget, '--profile', 'wasm'], { what: 'cargo build (wasm)' });
  rmSync(generatedDir, { recursive: true, force: true });
  mkdirSync(generatedDir, { recursive: true });
  const built = join(root, 'target', wasmTarget, 'wasm', 'regrade_wasm.wasm');
  step('generating the JS bindings (wasm-bindgen --target web)');
  run('wasm-bindgen', ['--target', 'web', '--out-dir', generatedDir, '--out-name', 'regrade_wasm', built], {
    what: 'wasm-bindgen',
  });
  const wasm = join(generatedDir, 'regrade_wasm_bg.wasm');
  const wasmOpt = join(root, 'node_modules', '.bin', 'wasm-opt');
  if (existsSync(wasmOpt)) {
    step('optimising with wasm-opt -O3 (npm binaryen)');
    const features = [
      '--enable-bulk-memory',
      '--enable-nontrapping-float-to-int',
      '--enable-sign-ext',
      '--enable-mutable-globals',
      '--enable-reference-types',
      '--enable-multivalue',
      '--enable-simd',
    ];
    run(wasmOpt, ['-O3', ...features, wasm, '-o', wasm], { what: 'wasm-opt' });
  } else {
    step('wasm-opt not found in node_modules: keeping the unoptimised module');
  }
  writeFileSync(stamp, hash);
  step(`wasm package ready: ${(statSync(wasm).size / 1024).toFixed(0)} KiB`);
}

function ensureChromium() {
  if (existsSync('/usr/bin/chromium')) return;
  step("installing Debian's chromium for the browser tests (apt-get)");
  const sudo = process.getuid?.() === 0 ? [] : ['sudo'];
  const env = { ...process.env, DEBIAN_FRONTEND: 'noninteractive' };
  const apt = (...args) => (sudo.length ? run('sudo', ['apt-get', ...args], { env, what: 'apt-get' }) : run('apt-get', args, { env, what: 'apt-get' }));
  apt('update', '-q');
  apt('install', '-y', '-q', 'chromium');
}

/** The Python tools of the tests, pinned, in a virtual environment under .cache/python:
 * ezdxf (reads the size run's DXF back) and Ray (the distributed batch runner). */
export const pythonTools = { dir: join(root, '.cache', 'python'), packages: ['ezdxf==1.4.5', 'ray==2.60.0'] };
export const python = join(pythonTools.dir, 'bin', 'python');

function ensurePythonTools() {
  const has = existsSync(python) && spawnSync(python, ['-c', 'import ezdxf, ray'], { stdio: 'ignore' }).status === 0;
  if (has) return;
  step(`installing the tests' Python tools (${pythonTools.packages.join(', ')}) into .cache/python`);
  if (!existsSync(python)) run('python3', ['-m', 'venv', pythonTools.dir], { what: 'python3 -m venv' });
  run(join(pythonTools.dir, 'bin', 'pip'), ['install', '-q', ...pythonTools.packages], { what: 'pip install' });
}

export function setup({ browser = false } = {}) {
  const started = Date.now();
  ensureNodeModules();
  ensureWasmTarget();
  ensureWasmBindgenCli();
  buildWasm();
  if (browser) {
    ensureChromium();
    ensurePythonTools();
  }
  step(`done in ${((Date.now() - started) / 1000).toFixed(1)} s`);
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  try {
    setup({ browser: process.argv.includes('--browser') });
  } catch (error) {
    console.error(`\x1b[31m[setup] failed:\x1b[0m ${error.message}`);
    process.exit(1);
  }
}
