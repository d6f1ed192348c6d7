// A small independent GLB reader for tests: it checks the wasm core's numbers against a
// second implementation instead of against themselves.

export interface GlbJson {
  asset: { version: string };
  meshes?: { name?: string; primitives: { attributes: Record<string, number>; indices?: number; mode?: number }[] }[];
  nodes?: { name?: string; mesh?: number; skin?: number; children?: number[] }[];
  accessors: { count: number; componentType: number; type: string; min?: number[]; max?: number[]; bufferView?: number; byteOffset?: number }[];
  bufferViews: { buffer: number; byteOffset?: number; byteLength: number; byteStride?: number }[];
  skins?: { joints: number[]; inverseBindMatrices?: number }[];
  extras?: unknown;
}

export function parseGlb(bytes: Uint8Array): { json: GlbJson; bin: Uint8Array } {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== 0x46546c67) throw new Error('not a GLB');
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength))) as GlbJson;
  const binStart = 20 + jsonLength;
  const binLength = binStart < bytes.byteLength ? view.getUint32(binStart, true) : 0;
  return { json, bin: bytes.subarray(binStart + 8, binStart + 8 + binLength) };
}

/** Reads a float VEC3 accessor (tightly packed or strided). */
export function readVec3(glb: { json: GlbJson; bin: Uint8Array }, accessorIndex: number): Float32Array {
  const accessor = glb.json.accessors[accessorIndex];
  const bufferView = glb.json.bufferViews[accessor.bufferView!];
  const stride = bufferView.byteStride ?? 12;
  const base = glb.bin.byteOffset + (bufferView.byteOffset ?? 0) + (accessor.byteOffset ?? 0);
  const view = new DataView(glb.bin.buffer, base);
  const out = new Float32Array(accessor.count * 3);
  for (let i = 0; i < accessor.count; i++) {
    for (let c = 0; c < 3; c++) out[i * 3 + c] = view.getFloat32(i * stride + c * 4, true);
  }
  return out;
}

/** Reads an index accessor (u8, u16 or u32, tightly packed). */
export function readIndices(glb: { json: GlbJson; bin: Uint8Array }, accessorIndex: number): Uint32Array {
  const accessor = glb.json.accessors[accessorIndex];
  const bufferView = glb.json.bufferViews[accessor.bufferView!];
  const base = glb.bin.byteOffset + (bufferView.byteOffset ?? 0) + (accessor.byteOffset ?? 0);
  const view = new DataView(glb.bin.buffer, base);
  const size = { 5121: 1, 5123: 2, 5125: 4 }[accessor.componentType as 5121 | 5123 | 5125];
  const out = new Uint32Array(accessor.count);
  for (let i = 0; i < accessor.count; i++) out[i] = size === 1 ? view.getUint8(i) : size === 2 ? view.getUint16(2 * i, true) : view.getUint32(4 * i, true);
  return out;
}

/** Total area of a triangle mesh given as flat arrays, m². */
export function meshArea(positions: Float32Array, indices: Uint32Array): number {
  let area = 0;
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [indices[t] * 3, indices[t + 1] * 3, indices[t + 2] * 3];
    const u = [positions[b] - positions[a], positions[b + 1] - positions[a + 1], positions[b + 2] - positions[a + 2]];
    const v = [positions[c] - positions[a], positions[c + 1] - positions[a + 1], positions[c + 2] - positions[a + 2]];
    const cross = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    area += 0.5 * Math.hypot(cross[0], cross[1], cross[2]);
  }
  return area;
}

/** A GLB from a JSON chunk and a BIN chunk (the inverse of `parseGlb`; both chunks padded). */
export function writeGlb(json: unknown, bin: Uint8Array): Uint8Array {
  const pad = (n: number) => (n + 3) & ~3;
  const text = new TextEncoder().encode(JSON.stringify(json));
  const jsonLength = pad(text.length);
  const binLength = pad(bin.byteLength);
  const out = new Uint8Array(12 + 8 + jsonLength + 8 + binLength);
  const view = new DataView(out.buffer);
  view.setUint32(0, 0x46546c67, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, out.byteLength, true);
  view.setUint32(12, jsonLength, true);
  view.setUint32(16, 0x4e4f534a, true);
  out.fill(0x20, 20, 20 + jsonLength);
  out.set(text, 20);
  const binStart = 20 + jsonLength;
  view.setUint32(binStart, binLength, true);
  view.setUint32(binStart + 4, 0x004e4942, true);
  out.set(bin, binStart + 8);
  return out;
}
