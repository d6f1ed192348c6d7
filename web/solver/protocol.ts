// The typed message protocol between the page (client.ts) and the solver worker (worker.ts).

import type { RegradeErrorCode } from './errors';

export interface MeshInfo {
  name: string;
  skinned: boolean;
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
}

export interface Inspection {
  meshes: MeshInfo[];
}

export type SolverRequest = { type: 'inspect'; id: number; bytes: ArrayBuffer };

export type SolverResponse =
  | { type: 'inspected'; id: number; result: Inspection }
  | { type: 'error'; id: number; code: RegradeErrorCode; message: string };

/** The buffers of a response that can be transferred rather than copied. */
export function transferables(response: SolverResponse): Transferable[] {
  if (response.type !== 'inspected') return [];
  return response.result.meshes.flatMap((m) => [m.positions.buffer, m.indices.buffer]);
}
