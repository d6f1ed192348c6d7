// Regrade's embeddable API: the package's main export.
//
//   import { transferGarment } from 'regrade';
//   const { glb, svg, report } = await transferGarment({ source, target });
//
// In a browser page the job runs in a Web Worker (the page stays responsive, and
// `signal` cancels it at once by terminating the worker). In node it runs in the calling
// thread with the same wasm core; `signal` is then checked between iterations.

import { RegradeError } from '../solver/errors.js';
import { SolverClient } from '../solver/client.js';
import type { BoneMatch, JobOptions, TransferOutput, TransferProgress } from '../solver/protocol.js';

export { RegradeError } from '../solver/errors.js';
export type { RegradeErrorCode } from '../solver/errors.js';
export type { BoneMatch, JobOptions, MeshCharacter, MeshGarment, OutputGarment, Report, TransferOutput, TransferProgress } from '../solver/protocol.js';
export type * from './report.generated.js';
export { OPTIONS, type OptionInfo, type OptionKey, type OptionKind } from './options.generated.js';
import type { MeshCharacter, MeshGarment } from '../solver/protocol.js';

export type Bytes = ArrayBuffer | Uint8Array;

export interface TransferGarmentRequest {
  /** The dressed source character (`.glb`): its skinned body and the garments it wears. */
  source: Bytes;
  /** The target character (`.glb`). */
  target: Bytes;
  /** Further garments on the source character, one `.glb` each. */
  garments?: Bytes[];
  /** Job options (the README's option table). */
  options?: JobOptions;
  /** Called at every iteration (and phase change) with the current garment positions. */
  onIteration?: (progress: TransferProgress) => void;
  /** Cancels the job; the promise rejects with a RegradeError of code `cancelled`. */
  signal?: AbortSignal;
  /** Node only: the wasm module's bytes, when not next to this file. */
  wasm?: BufferSource | WebAssembly.Module;
}

/** Owned copies: the request's buffers are transferred to the worker, so copy them first. */
function copy(bytes: Bytes): ArrayBuffer {
  const view = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  return view.slice().buffer as ArrayBuffer;
}

const inBrowser = typeof window !== 'undefined' && typeof Worker !== 'undefined';
let client: SolverClient | null = null;

/** The page's solver: one module worker, dropped after a minute without jobs. The URL names
 * the TypeScript source for bundlers; scripts/build.mjs points the built library at the .js. */
function browserClient(): SolverClient {
  return new SolverClient(() => new Worker(new URL('../solver/worker.ts', import.meta.url), { type: 'module' }), { idleTimeoutMs: 60_000 });
}

async function nodeWasm(): Promise<Uint8Array> {
  const { readFile } = await import(/* @vite-ignore */ 'node:fs/promises');
  return readFile(new URL('../generated/regrade_wasm_bg.wasm', import.meta.url));
}

/** In-thread progress (node): report each iteration, and stop once `signal` is aborted. */
function observe(request: { onIteration?: (progress: TransferProgress) => void; signal?: AbortSignal }) {
  return (progress: TransferProgress) => {
    request.onIteration?.(progress);
    return !request.signal?.aborted;
  };
}

/** Transfers the source's garments onto the target. */
export async function transferGarment(request: TransferGarmentRequest): Promise<TransferOutput> {
  const body = {
    source: copy(request.source),
    target: copy(request.target),
    garments: (request.garments ?? []).map(copy),
    options: request.options ?? {},
    positionsIntervalMs: 0,
  };
  if (request.signal?.aborted) throw new RegradeError('cancelled', 'regrade: job cancelled');
  if (inBrowser) {
    client ??= browserClient();
    return client.transfer(body, { signal: request.signal, onProgress: request.onIteration });
  }
  const { transfer } = await import('../solver/worker.js');
  return transfer(body, observe(request), request.wasm ?? (await nodeWasm()));
}

export interface TransferMeshesRequest {
  /** The source character as flat arrays, with the garments it wears. */
  source: MeshCharacter & { garments: MeshGarment[] };
  target: MeshCharacter;
  options?: JobOptions;
  onIteration?: (progress: TransferProgress) => void;
  signal?: AbortSignal;
  /** Node only: the wasm module's bytes, when not next to this file. */
  wasm?: BufferSource | WebAssembly.Module;
}

/**
 * `transferGarment` for callers that already hold meshes as flat typed arrays (no glTF on
 * the way in). Resolves to the same `{ glb, svg, report }` plus `garments`: each garment's
 * result positions. In a browser the arrays are copied to the worker.
 */
export async function transferMeshes(request: TransferMeshesRequest): Promise<TransferOutput> {
  const body = { source: request.source, target: request.target, options: request.options ?? {}, positionsIntervalMs: 0 };
  if (request.signal?.aborted) throw new RegradeError('cancelled', 'regrade: job cancelled');
  if (inBrowser) {
    client ??= browserClient();
    return client.transferMeshes(body, { signal: request.signal, onProgress: request.onIteration });
  }
  const { transferMeshes: run } = await import('../solver/worker.js');
  return run(body, observe(request), request.wasm ?? (await nodeWasm()));
}

export interface MatchBonesRequest {
  source: Bytes;
  target: Bytes;
  /** Job options; `bone_map` is the one that matters here. */
  options?: JobOptions;
  /** Node only: the wasm module's bytes, when not next to this file. */
  wasm?: BufferSource | WebAssembly.Module;
}

/**
 * How `transferGarment` with these options would match the bones of `source` and
 * `target`, without running it: `{ kind: 'by_name' | 'humanoid', source_convention?,
 * target_convention?, bones, source_joints, target_joints }`. Rejects as the transfer would
 * (`skeleton_mismatch` naming the essential bones one side lacks, `bad_gltf`, …).
 */
export async function matchBones(request: MatchBonesRequest): Promise<BoneMatch> {
  if (inBrowser) {
    client ??= browserClient();
    return client.matchBones(copy(request.source), copy(request.target), request.options ?? {});
  }
  const { matchBones: run } = await import('../solver/worker.js');
  return run(copy(request.source), copy(request.target), request.options ?? {}, request.wasm ?? (await nodeWasm()));
}
