// The solver worker: a module of plain functions over the wasm core. `onmessage` is
// attached only when this module runs inside a worker, so node tests call the same code.

import { loadRaw } from './raw';
import { toRegradeError } from './errors';
import { transferables, type Inspection, type SolverRequest, type SolverResponse } from './protocol';

/** Reads a glTF file's meshes with their measures. */
export async function inspect(bytes: ArrayBuffer | Uint8Array, wasmModule?: BufferSource | WebAssembly.Module): Promise<Inspection> {
  const raw = await loadRaw(wasmModule);
  try {
    return raw.inspectGltf(bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes)) as Inspection;
  } catch (error) {
    throw toRegradeError(error, () => raw.lastPanicMessage());
  }
}

/** Handles one request; never throws (errors become an `error` response). */
export async function handle(request: SolverRequest): Promise<SolverResponse> {
  try {
    switch (request.type) {
      case 'inspect':
        return { type: 'inspected', id: request.id, result: await inspect(request.bytes) };
    }
  } catch (error) {
    const e = toRegradeError(error);
    return { type: 'error', id: request.id, code: e.code, message: e.message };
  }
}

declare const WorkerGlobalScope: { new (): unknown } | undefined;
if (typeof WorkerGlobalScope !== 'undefined' && self instanceof WorkerGlobalScope) {
  const scope = self as unknown as DedicatedWorkerGlobalScope;
  scope.onmessage = async (event: MessageEvent<SolverRequest>) => {
    const response = await handle(event.data);
    scope.postMessage(response, transferables(response));
  };
}
