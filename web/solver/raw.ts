// The one place that imports the generated wasm-bindgen code (web/generated/, built by
// scripts/setup.mjs and not committed). Everything else goes through this module.
//
// A Rust panic aborts the wasm instance (wasm32 has no unwinding): every later call would
// trap. In a worker the client then starts a fresh worker; in node (no worker) the next
// `loadRaw` after `discardRaw` instantiates a fresh copy of the module.
import init, * as generated from '../generated/regrade_wasm.js';

export type RawModule = typeof generated;

let ready: Promise<RawModule> | null = null;
let memory: WebAssembly.Memory | null = null;
let generation = 0;

async function instantiate(module?: BufferSource | WebAssembly.Module): Promise<RawModule> {
  if (generation === 0) {
    memory = (await init(module ? { module_or_path: module } : undefined)).memory;
    return generated;
  }
  // A fresh module instance: the same file under a new URL (node only; workers restart).
  const url = new URL(`../generated/regrade_wasm.js?instance=${generation}`, import.meta.url).href;
  const fresh = (await import(/* @vite-ignore */ url)) as RawModule & { default: typeof init };
  memory = (await fresh.default(module ? { module_or_path: module } : undefined)).memory;
  return fresh;
}

/**
 * Instantiates the wasm core once. In a browser or worker it fetches the module next to
 * the generated JS; in node pass the module's bytes (or a compiled WebAssembly.Module).
 */
export function loadRaw(module?: BufferSource | WebAssembly.Module): Promise<RawModule> {
  ready ??= instantiate(module);
  return ready;
}

/** Forgets a panicked instance; the next `loadRaw` makes a new one. */
export function discardRaw(): void {
  ready = null;
  memory = null;
  generation += 1;
}

/** The size of the wasm instance's linear memory in bytes (it only grows: its peak). */
export function wasmMemoryBytes(): number {
  return memory?.buffer.byteLength ?? 0;
}
