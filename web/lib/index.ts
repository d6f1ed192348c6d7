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
  // Not `view.slice()`: a node Buffer's slice is a view of the same memory.
  const owned = new Uint8Array(view.byteLength);
  owned.set(view);
  return owned.buffer;
}

const inBrowser = typeof window !== 'undefined' && typeof Worker !== 'undefined';
let client: SolverClient | null = null;

/** The page's solver: one module worker, dropped after a minute without jobs. The URL names
 * the TypeScript source for bundlers; scripts/build.mjs points the built library at the .js. */
const browserWorker = () => new Worker(new URL('../solver/worker.ts', import.meta.url), { type: 'module' });

function browserClient(): SolverClient {
  return new SolverClient(browserWorker, { idleTimeoutMs: 60_000 });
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

/**
 * Prepares the solver for a fast first transfer: the wasm core runs two small synthetic jobs so
 * the engine compiles its hot code (about a second of work). In a browser they run in the
 * worker, and a transfer asked for meanwhile waits for the one running at most; in node they run
 * in the calling thread. Call it once the page has what it shows first, before anyone clicks.
 */
export async function warmUp(request: { wasm?: BufferSource | WebAssembly.Module } = {}): Promise<void> {
  if (inBrowser) {
    client ??= browserClient();
    await client.warmUp();
    return;
  }
  const { warmUp: run } = await import('../solver/worker.js');
  await run(undefined, request.wasm ?? (await nodeWasm()));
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

export interface TransferManyRequest {
  /** The dressed source character (`.glb`). */
  source: Bytes;
  /** The target characters (`.glb`), one pair each with every garment. */
  targets: Bytes[];
  /** Garments on the source, one pair each with every target: a `.glb` each, or a list of
   * files worn together (layers); none: the source's own garments, one pair per target. */
  garments?: (Bytes | Bytes[])[];
  /** Job options for every pair. */
  options?: JobOptions;
  /** Every pair's iterations, and each pair's result as it finishes. */
  onProgress?: (event: TransferManyProgress) => void;
  /** Cancels every pair; the promise rejects with a RegradeError of code `cancelled`. */
  signal?: AbortSignal;
  /** Size of the worker pool (default: the cores, at most 4 in a browser). */
  workers?: number;
}

/** One pair of `transferMany`: its garment (index into `garments`, or null for the source's
 * own) and target, and its output or, when it failed, its error (a failed pair fails alone). */
export interface TransferManyResult {
  garment: number | null;
  target: number;
  output?: TransferOutput;
  error?: RegradeError;
}

export interface TransferManyProgress {
  garment: number | null;
  target: number;
  /** Pairs finished so far (failed ones included), and all of them. */
  finished: number;
  total: number;
  /** The pair's latest iteration, while it runs. */
  progress?: TransferProgress;
  /** The pair's result, once, when it finishes. */
  result?: TransferManyResult;
}

/** A node worker thread behind the Web Worker interface the SolverClient drives. */
async function nodeWorkerFactory(): Promise<() => Worker> {
  const { Worker: NodeWorker } = await import(/* @vite-ignore */ 'node:worker_threads');
  const url = new URL('../solver/node-worker.js', import.meta.url);
  return () => {
    // The parent's node flags, without the ones about its own script (`-e SCRIPT`,
    // `--input-type`: node refuses those for a worker's file).
    const execArgv: string[] = [];
    for (let i = 0; i < process.execArgv.length; i++) {
      const a = process.execArgv[i];
      if (['-e', '--eval', '-p', '--print'].includes(a)) i++;
      else if (!/^--(input-type|eval|print)(=|$)/.test(a)) execArgv.push(a);
    }
    const thread = new NodeWorker(url, { execArgv });
    const adapter = {
      onmessage: null as ((event: MessageEvent) => void) | null,
      onerror: null as ((event: ErrorEvent) => void) | null,
      postMessage: (message: unknown, transfer?: Transferable[]) => thread.postMessage(message, transfer as never),
      terminate: () => void thread.terminate(),
    };
    thread.on('message', (data: unknown) => adapter.onmessage?.({ data } as MessageEvent));
    thread.on('error', (error: Error) => adapter.onerror?.({ message: error.message, preventDefault() {} } as ErrorEvent));
    return adapter as unknown as Worker;
  };
}

async function poolSize(requested?: number): Promise<number> {
  if (requested && requested > 0) return Math.floor(requested);
  if (inBrowser) return Math.max(1, Math.min(4, navigator.hardwareConcurrency || 1));
  const os = await import(/* @vite-ignore */ 'node:os');
  return Math.max(1, os.availableParallelism?.() ?? os.cpus().length);
}

/**
 * Every garment onto every target, over a pool of workers (Web Workers in a browser, worker
 * threads in node). Resolves to one result per pair, garments outer and targets inner; a
 * pair that fails carries its error and the others go on.
 */
export async function transferMany(request: TransferManyRequest): Promise<TransferManyResult[]> {
  if (request.signal?.aborted) throw new RegradeError('cancelled', 'regrade: job cancelled');
  const garments: (number | null)[] = request.garments?.length ? request.garments.map((_, i) => i) : [null];
  const pairs = garments.flatMap((garment) => request.targets.map((_, target) => ({ garment, target })));
  const create = inBrowser ? browserWorker : await nodeWorkerFactory();
  const clients = Array.from({ length: Math.min(await poolSize(request.workers), pairs.length) }, () => new SolverClient(create));
  const results: TransferManyResult[] = new Array(pairs.length);
  let next = 0;
  let finished = 0;
  const worker = async (client: SolverClient) => {
    while (next < pairs.length && !request.signal?.aborted) {
      const index = next++;
      const { garment, target } = pairs[index];
      const body = {
        source: copy(request.source),
        target: copy(request.targets[target]),
        garments: garment === null ? [] : [request.garments![garment]].flat().map(copy),
        options: request.options ?? {},
        positionsIntervalMs: 0,
      };
      const onProgress = (progress: TransferProgress) => request.onProgress?.({ garment, target, finished, total: pairs.length, progress });
      const result: TransferManyResult = await client.transfer(body, { signal: request.signal, onProgress }).then(
        (output) => ({ garment, target, output }),
        (error) => ({ garment, target, error: error instanceof RegradeError ? error : new RegradeError('internal', String(error)) }),
      );
      if (request.signal?.aborted) break;
      results[index] = result;
      finished += 1;
      request.onProgress?.({ garment, target, finished, total: pairs.length, result });
    }
  };
  try {
    await Promise.all(clients.map(worker));
  } finally {
    for (const client of clients) client.dispose();
  }
  if (request.signal?.aborted) throw new RegradeError('cancelled', 'regrade: job cancelled');
  return results;
}
