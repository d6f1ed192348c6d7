// The typed message protocol between the page (client.ts) and the solver worker (worker.ts).

import type { RegradeErrorCode } from './errors.js';
import type { JobOptions } from '../lib/options.generated.js';
import type { BoneMatch, Report } from '../lib/report.generated.js';

export type { BoneMatch, JobOptions, Report };

export interface MeshInfo {
  name: string;
  skinned: boolean;
  /** The character's body: the mesh the transfer takes as the body (the core's rule). */
  body: boolean;
  vertices: number;
  triangles: number;
  /** Surface area, m². */
  area: number;
  /** Enclosed signed volume, m³ (closed meshes). */
  signedVolume: number;
  min: [number, number, number];
  max: [number, number, number];
  positions: Float32Array;
  indices: Uint32Array;
  /** The glTF objects a sewn garment was joined from (objects whose edges meet). */
  parts?: string[];
}

export interface Inspection {
  meshes: MeshInfo[];
}

/** One progress report of a transfer (see `transferGarment` in crates/wasm). */
export interface TransferProgress {
  /** `graded`: the transfer is done and `positions` are a garment's result (sent before the
   * baselines and patterns, which the final output waits for). */
  phase: 'prepare' | 'reference_points' | 'proportional_scaling' | 'optimisation' | 'collisions' | 'done' | 'graded' | 'patterns';
  layer: number;
  layerCount: number;
  /** Name of the garment of this layer. */
  garment?: string;
  /** Iteration within the current optimisation. */
  iteration?: number;
  /** Iterations of this layer so far, over all its optimisations (never goes back). */
  totalIterations?: number;
  collisionStep?: number;
  collisionsLeft?: number;
  /** Collision steps still to come, estimated from the rate so far. */
  collisionStepsLeft?: number;
  energy?: { shape: number; relativeLocation: number; fit: number; total: number };
  /** The current layer's positions (metres, the garment's own vertex order). Attached at
   * most every `positionsIntervalMs`, and always to the last report of a phase. */
  positions?: Float32Array;
}

export interface TransferRequestBody {
  source: ArrayBuffer;
  target: ArrayBuffer;
  garments: ArrayBuffer[];
  options: JobOptions;
  /** Minimum time between two progress reports that carry positions, ms (0: every one). */
  positionsIntervalMs: number;
}

/** A character as flat arrays (metres, Y up): body triangles, skeleton, optional skin. */
export interface MeshCharacter {
  positions: Float32Array;
  indices: Uint32Array;
  jointNames: string[];
  /** Parent joint index per joint, -1 for a root. */
  jointParents: Int32Array;
  /** Joint rest positions, xyz per joint. */
  jointPositions: Float32Array;
  /** Four joint indices and weights per vertex (optional; skins the output). */
  skinJoints?: Uint16Array;
  skinWeights?: Float32Array;
}

/** A garment as flat arrays; `uv` (metres) are its source patterns, split at seams. */
export interface MeshGarment {
  name: string;
  positions: Float32Array;
  indices: Uint32Array;
  uv?: Float32Array;
}

export interface TransferMeshesRequestBody {
  source: MeshCharacter & { garments: MeshGarment[] };
  target: MeshCharacter;
  options: JobOptions;
  positionsIntervalMs: number;
}

export interface TransferOutput {
  glb: Uint8Array;
  svg?: string;
  /** The report, as `regrade transfer --report` writes it. */
  report: Report;
  /** Each garment's result, inner to outer (metres, the garment's own vertex order). */
  garments: OutputGarment[];
}

/** Positions (metres, the garment's own vertex order) and each triangle's normal deviation
 * from the source in degrees (the report's measure, per triangle of the garment's mesh). */
export interface DressedGarment {
  positions: Float32Array;
  deviationDeg: Float32Array;
}

/** One garment of a transfer: the result, and each baseline's when they were measured. */
export interface OutputGarment extends DressedGarment {
  name: string;
  baselines?: { proportional: DressedGarment; skinning: DressedGarment; axis: DressedGarment };
}

export type SolverRequest =
  | { type: 'inspect'; id: number; bytes: ArrayBuffer }
  | { type: 'matchBones'; id: number; source: ArrayBuffer; target: ArrayBuffer; options: JobOptions }
  | ({ type: 'transfer'; id: number } & TransferRequestBody)
  | ({ type: 'transferMeshes'; id: number } & TransferMeshesRequestBody)
  | { type: 'warmUp'; id: number; part: number };

export type SolverResponse =
  | { type: 'inspected'; id: number; result: Inspection }
  | { type: 'bonesMatched'; id: number; result: BoneMatch }
  | { type: 'progress'; id: number; progress: TransferProgress }
  | { type: 'transferred'; id: number; result: TransferOutput }
  | { type: 'warmedUp'; id: number; ran: boolean }
  | { type: 'error'; id: number; code: RegradeErrorCode; message: string };

/** The buffers of a message that can be transferred rather than copied. */
export function transferables(message: SolverResponse | SolverRequest): Transferable[] {
  switch (message.type) {
    case 'inspected':
      return message.result.meshes.flatMap((m) => [m.positions.buffer, m.indices.buffer]);
    case 'progress':
      return message.progress.positions ? [message.progress.positions.buffer] : [];
    case 'transferred':
      return [message.result.glb.buffer, ...message.result.garments.flatMap((g) => [g, ...Object.values(g.baselines ?? {})].flatMap((d) => [d.positions.buffer, d.deviationDeg.buffer]))];
    case 'inspect':
      return [message.bytes];
    case 'matchBones':
      return [message.source, message.target];
    case 'transfer':
      return [message.source, message.target, ...message.garments];
    default:
      return [];
  }
}
