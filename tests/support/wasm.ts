// Loads the real wasm core in node from web/generated/ (built by scripts/setup.mjs).
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadRaw } from '../../web/solver/raw';

export const repoRoot = join(import.meta.dirname, '..', '..');
export const wasmBytes = () => readFileSync(join(repoRoot, 'web', 'generated', 'regrade_wasm_bg.wasm'));
export const loadWasm = () => loadRaw(wasmBytes());
export const publicFile = (path: string) => new Uint8Array(readFileSync(join(repoRoot, 'public', path)));
export const manifest = () => JSON.parse(readFileSync(join(repoRoot, 'public', 'manifest.json'), 'utf8'));
