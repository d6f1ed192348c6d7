// The one place that imports the generated wasm-bindgen code (web/generated/, built by
// scripts/setup.mjs and not committed). Everything else goes through this module.
import init, * as generated from '../generated/regrade_wasm.js';

export type RawModule = typeof generated;

let ready: Promise<RawModule> | null = null;
let memory: WebAssembly.Memory | null = null;

/**
 * Instantiates the wasm core once. In a browser or worker it fetches the module next to
 * the generated JS; in node pass the module's bytes (or a compiled WebAssembly.Module).
 */
export function loadRaw(module?: BufferSource | WebAssembly.Module): Promise<RawModule> {
  ready ??= init(module ? { module_or_path: module } : undefined).then((exports) => {
    memory = exports.memory;
    return generated;
  });
  return ready;
}

/** The size of the wasm instance's linear memory in bytes (it only grows: its peak). */
export function wasmMemoryBytes(): number {
  return memory?.buffer.byteLength ?? 0;
}
