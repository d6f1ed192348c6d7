// The first vertical slice, headless in node with the real wasm: the worker module's
// `inspect` reads the shipped source character and measures it; the numbers are checked
// against an independent GLB parse and area computation in JS.
import { beforeAll, describe, expect, it } from 'vitest';
import { inspect } from '../../web/solver/worker';
import { RegradeError } from '../../web/solver/errors';
import { meshArea, parseGlb, readVec3 } from '../support/glb';
import { manifest, publicFile, wasmBytes } from '../support/wasm';

const source = () => manifest().characters.find((c: { source?: boolean }) => c.source) ?? manifest().characters[0];

describe('inspect (wasm in node)', () => {
  let bytes: Uint8Array;
  beforeAll(() => {
    bytes = publicFile(source().file);
  });

  it('reads every mesh of the source character with the counts the file declares', async () => {
    const result = await inspect(bytes, wasmBytes());
    const glb = parseGlb(bytes);
    const declared = glb.json.meshes!.map((m) => ({
      name: m.name,
      vertices: m.primitives.reduce((n, p) => n + glb.json.accessors[p.attributes.POSITION].count, 0),
      triangles: m.primitives.reduce((n, p) => n + glb.json.accessors[p.indices!].count / 3, 0),
    }));
    expect(result.meshes.map((m) => ({ name: m.name, vertices: m.vertices, triangles: m.triangles }))).toEqual(declared);
  });

  it('measures the body: area and bounds match an independent computation', async () => {
    const result = await inspect(bytes, wasmBytes());
    const body = result.meshes.find((m) => m.skinned) ?? result.meshes[0];
    const glb = parseGlb(bytes);
    const primitive = glb.json.meshes!.find((m) => m.name === body.name)!.primitives[0];
    const positions = readVec3(glb, primitive.attributes.POSITION);
    expect(body.positions).toEqual(positions);
    expect(body.area).toBeCloseTo(meshArea(body.positions, body.indices), 6);
    const accessor = glb.json.accessors[primitive.attributes.POSITION];
    for (let c = 0; c < 3; c++) {
      expect(body.min[c]).toBeCloseTo(accessor.min![c], 6);
      expect(body.max[c]).toBeCloseTo(accessor.max![c], 6);
    }
    // A real adult woman: about 1.59 m tall, 1.4–1.8 m² of skin, a closed outward body.
    expect(body.max[1] - body.min[1]).toBeCloseTo(source().height, 2);
    expect(body.area).toBeGreaterThan(1.3);
    expect(body.area).toBeLessThan(1.9);
    expect(body.signedVolume).toBeGreaterThan(0.03);
    expect(body.signedVolume).toBeLessThan(0.09);
  });

  it('rejects bytes that are not glTF with the code bad_gltf', async () => {
    const error = await inspect(new TextEncoder().encode('this is not a glTF file'), wasmBytes()).catch((e) => e);
    expect(error).toBeInstanceOf(RegradeError);
    expect(error.code).toBe('bad_gltf');
    expect(error.message).toMatch(/glTF/);
  });

  it('returns owned arrays, not views into wasm memory', async () => {
    const result = await inspect(bytes, wasmBytes());
    const { buffer } = result.meshes[0].positions;
    expect(buffer).toBeInstanceOf(ArrayBuffer);
    expect(buffer.byteLength).toBe(result.meshes[0].positions.byteLength);
  });
});
