// transferMeshes: the same job on flat typed arrays (for callers that already hold their
// meshes) gives the same garment as transferGarment on the glTF files they came from.
import { describe, expect, it } from 'vitest';
import { transferGarment, transferMeshes, type MeshCharacter, type MeshGarment } from '../../web/lib/index';
import { inspect } from '../../web/solver/worker';
import { parseGlb, readVec3, type GlbJson } from '../support/glb';
import { publicFile, wasmBytes } from '../support/wasm';

const wasm = wasmBytes();

/** The body and skeleton of a shipped character as flat arrays, read independently of the core. */
async function meshCharacter(file: string): Promise<MeshCharacter> {
  const bytes = publicFile(file);
  const body = (await inspect(bytes, wasm)).meshes[0];
  const glb = parseGlb(bytes);
  const json = glb.json as GlbJson & { nodes: { name: string; children?: number[] }[]; skins: { joints: number[]; inverseBindMatrices: number }[] };
  const joints = json.skins[0].joints;
  const parentOf = new Map<number, number>();
  json.nodes.forEach((n, i) => n.children?.forEach((c) => parentOf.set(c, i)));
  const ibm = json.accessors[json.skins[0].inverseBindMatrices];
  const view = json.bufferViews[ibm.bufferView!];
  const matrices = new Float32Array(glb.bin.slice((view.byteOffset ?? 0) + (ibm.byteOffset ?? 0)).buffer, 0, 16 * joints.length);
  const jointPositions = new Float32Array(3 * joints.length);
  joints.forEach((_, j) => {
    const m = matrices.subarray(16 * j, 16 * j + 16);
    // The shipped skins have rest rotations of identity: inverse(IBM) is the translation −t.
    expect([m[0], m[5], m[10], m[15]]).toEqual([1, 1, 1, 1]);
    jointPositions.set([-m[12], -m[13], -m[14]], 3 * j);
  });
  return {
    positions: body.positions,
    indices: body.indices,
    jointNames: joints.map((n) => json.nodes[n].name),
    jointParents: Int32Array.from(joints.map((n) => (parentOf.has(n) ? joints.indexOf(parentOf.get(n)!) : -1))),
    jointPositions,
  };
}

async function meshGarment(file: string): Promise<MeshGarment> {
  const bytes = publicFile(file);
  const garment = (await inspect(bytes, wasm)).meshes[0];
  const glb = parseGlb(bytes);
  const primitive = glb.json.meshes![0].primitives[0];
  const uvAccessor = glb.json.accessors[primitive.attributes.TEXCOORD_0];
  const view = glb.json.bufferViews[uvAccessor.bufferView!];
  const uv = new Float32Array(glb.bin.slice((view.byteOffset ?? 0) + (uvAccessor.byteOffset ?? 0)).buffer, 0, 2 * uvAccessor.count);
  return { name: garment.name, positions: garment.positions, indices: garment.indices, uv };
}

describe('transferMeshes (wasm in node)', () => {
  it('gives the garment transferGarment gives from the same files', async () => {
    const source = { ...(await meshCharacter('characters/woman.glb')), garments: [await meshGarment('garments/a-line-skirt.glb')] };
    const target = await meshCharacter('characters/girl.glb');
    const options = { baselines: false };
    const flat = await transferMeshes({ source, target, options, wasm });
    const files = await transferGarment({
      source: publicFile('characters/woman.glb'),
      target: publicFile('characters/girl.glb'),
      garments: [publicFile('garments/a-line-skirt.glb')],
      options,
      wasm,
    });
    expect(flat.garments).toHaveLength(1);
    expect(flat.garments![0].name).toBe('a-line-skirt');
    const glb = parseGlb(files.glb);
    const expected = readVec3(glb, glb.json.meshes![0].primitives[0].attributes.POSITION);
    const got = flat.garments![0].positions;
    expect(got.length).toBe(expected.length);
    let worst = 0;
    for (let i = 0; i < got.length; i++) worst = Math.max(worst, Math.abs(got[i] - expected[i]));
    expect(worst).toBeLessThan(1e-6);
    expect((flat.report.garments[0] as { penetrating_vertices: number }).penetrating_vertices).toBe(0);
  });

  it('rejects inconsistent arrays with bad_input', async () => {
    const target = await meshCharacter('characters/girl.glb');
    const broken = { ...target, indices: Uint32Array.from([0, 1, 999_999]), garments: [] };
    const error = await transferMeshes({ source: broken, target, wasm }).catch((e) => e);
    expect(error.code).toBe('bad_input');
    expect(error.message).toContain('source');
  });
});
