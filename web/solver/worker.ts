// The solver worker: a module of plain functions over the wasm core. `onmessage` is
// attached only when this module runs inside a worker, so node tests call the same code.

import { discardRaw, loadRaw, type RawModule } from './raw.js';
import { toRegradeError } from './errors.js';
import {
  transferables,
  type BoneMatch,
  type Inspection,
  type JobOptions,
  type OutputGarment,
  type Report,
  type SolverRequest,
  type SolverResponse,
  type TransferOutput,
  type TransferProgress,
  type TransferMeshesRequestBody,
  type TransferRequestBody,
} from './protocol.js';

type WasmSource = BufferSource | WebAssembly.Module;
const now = () => (typeof performance !== 'undefined' ? performance.now() : Date.now());

/** A RegradeError for what the core threw; a panicked instance is discarded. */
function failure(error: unknown, raw: RawModule) {
  const e = toRegradeError(error, () => raw.lastPanicMessage());
  if (e.code === 'panic') discardRaw();
  return e;
}

/** Reads a glTF file's meshes with their measures. */
export async function inspect(bytes: ArrayBuffer | Uint8Array, wasmModule?: WasmSource): Promise<Inspection> {
  const raw = await loadRaw(wasmModule);
  try {
    return raw.inspectGltf(bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes)) as Inspection;
  } catch (error) {
    throw failure(error, raw);
  }
}

/** How a transfer with `options` would match the bones of two characters (GLB bytes). */
export async function matchBones(
  source: ArrayBuffer | Uint8Array,
  target: ArrayBuffer | Uint8Array,
  options: JobOptions = {},
  wasmModule?: WasmSource,
): Promise<BoneMatch> {
  const raw = await loadRaw(wasmModule);
  const bytes = (b: ArrayBuffer | Uint8Array) => (b instanceof Uint8Array ? b : new Uint8Array(b));
  try {
    return JSON.parse(raw.matchBones(bytes(source), bytes(target), JSON.stringify(options))) as BoneMatch;
  } catch (error) {
    throw failure(error, raw);
  }
}

/** What the wasm core's transfers return: the report as JSON text. */
interface RawOutput {
  glb: Uint8Array;
  svg?: string;
  report: string;
  garments: OutputGarment[];
}

/** Drops positions from reports closer than `intervalMs` to the last one that had them. */
function throttle(intervalMs: number, onProgress?: (progress: TransferProgress) => boolean | void) {
  if (!onProgress) return undefined;
  let lastPositionsAt = -Infinity;
  return (progress: TransferProgress) => {
    const t = now();
    const changing = progress.phase === 'done' || progress.phase === 'graded' || progress.phase === 'patterns' || progress.phase === 'collisions';
    if (progress.positions && !changing && t - lastPositionsAt < intervalMs) delete progress.positions;
    else if (progress.positions) lastPositionsAt = t;
    return onProgress(progress) !== false;
  };
}

/**
 * Runs one transfer in this thread. `onProgress` gets every report (positions attached at
 * most every `positionsIntervalMs`, and always on the last report before a phase change);
 * returning `false` cancels.
 */
export async function transfer(
  request: TransferRequestBody,
  onProgress?: (progress: TransferProgress) => boolean | void,
  wasmModule?: WasmSource,
): Promise<TransferOutput> {
  const raw = await loadRaw(wasmModule);
  const callback = throttle(request.positionsIntervalMs, onProgress);
  try {
    const result = raw.transferGarment(
      new Uint8Array(request.source),
      new Uint8Array(request.target),
      request.garments.map((g) => new Uint8Array(g)),
      JSON.stringify(request.options ?? {}),
      callback,
      now,
    ) as RawOutput;
    return { glb: result.glb, svg: result.svg, report: JSON.parse(result.report) as Report, garments: result.garments };
  } catch (error) {
    throw failure(error, raw);
  }
}

/** `transfer` for callers holding flat arrays instead of glTF (see `transferMeshes` in crates/wasm). */
export async function transferMeshes(
  request: TransferMeshesRequestBody,
  onProgress?: (progress: TransferProgress) => boolean | void,
  wasmModule?: WasmSource,
): Promise<TransferOutput> {
  const raw = await loadRaw(wasmModule);
  try {
    const result = raw.transferMeshes(request.source, request.target, JSON.stringify(request.options ?? {}), throttle(request.positionsIntervalMs, onProgress), now) as RawOutput;
    return { glb: result.glb, svg: result.svg, report: JSON.parse(result.report) as Report, garments: result.garments };
  } catch (error) {
    throw failure(error, raw);
  }
}

/**
 * Runs the core's warm-up job `part` (every part when not given): a small synthetic skirt graded
 * onto a synthetic body, the whole job, output discarded, so the engine compiles the hot code
 * optimised before the first transfer a user waits for (`regrade_job::warm_up`). Whether that
 * part exists (and ran).
 */
export async function warmUp(part?: number, wasmModule?: WasmSource): Promise<boolean> {
  const raw = await loadRaw(wasmModule);
  try {
    if (part !== undefined) return raw.warmUp(part);
    for (let k = 0; raw.warmUp(k); k++);
    return true;
  } catch (error) {
    throw failure(error, raw);
  }
}

/** Panics inside the wasm core (for tests of the panic boundary). */
export async function debugPanic(message: string, wasmModule?: WasmSource): Promise<never> {
  const raw = await loadRaw(wasmModule);
  try {
    raw.debugPanic(message);
  } catch (error) {
    throw failure(error, raw);
  }
  throw new Error('debugPanic returned');
}

/** Whether this thread has run a transfer already. */
let transferred = false;

/** Handles one request; never throws (errors become an `error` response). */
export async function handle(request: SolverRequest, post: (response: SolverResponse) => void): Promise<void> {
  try {
    if (request.type === 'transfer' || request.type === 'transferMeshes') transferred = true;
    switch (request.type) {
      case 'inspect':
        post({ type: 'inspected', id: request.id, result: await inspect(request.bytes) });
        return;
      case 'matchBones':
        post({ type: 'bonesMatched', id: request.id, result: await matchBones(request.source, request.target, request.options) });
        return;
      case 'transfer': {
        const result = await transfer(request, (progress) => post({ type: 'progress', id: request.id, progress }));
        post({ type: 'transferred', id: request.id, result });
        return;
      }
      case 'transferMeshes': {
        const result = await transferMeshes(request, (progress) => post({ type: 'progress', id: request.id, progress }));
        post({ type: 'transferred', id: request.id, result });
        return;
      }
      case 'warmUp':
        // After a transfer the hot code is compiled already.
        post({ type: 'warmedUp', id: request.id, ran: !transferred && (await warmUp(request.part)) });
        return;
    }
  } catch (error) {
    const e = toRegradeError(error);
    post({ type: 'error', id: request.id, code: e.code, message: e.message });
  }
}

if (typeof DedicatedWorkerGlobalScope !== 'undefined' && self instanceof DedicatedWorkerGlobalScope) {
  const scope = self;
  scope.onmessage = (event: MessageEvent<SolverRequest>) => {
    void handle(event.data, (response) => scope.postMessage(response, transferables(response)));
  };
}
