// Every output .glb, over several option combinations (with and without the target body,
// each method, patterns on and off), passes the Khronos glTF Validator with no errors,
// loads in three.js's GLTFLoader with a skinned garment bound to the target's skeleton,
// and keeps the garment's name, material and texture coordinates. Real wasm in node.
import { describe, expect, it } from 'vitest';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import type { Object3D, SkinnedMesh } from 'three';
import validator from 'gltf-validator';
import { transferGarment } from '../../web/lib/index';
import { parseGlb } from '../support/glb';
import { publicFile, wasmBytes } from '../support/wasm';

const source = publicFile('characters/woman.glb');
const wasm = wasmBytes();

// MakeHuman's helper-skirt (no texture coordinates) for most; the shipped a-line skirt
// (with its pattern UVs) once, with the body and graded patterns.
const combinations: [string, Record<string, unknown>][] = [
  ['helper-skirt', { baselines: false, patterns: false }],
  ['helper-skirt', { baselines: false, patterns: false, include_body: true }],
  ['helper-skirt', { baselines: true, patterns: false, method: 'skinning' }],
  ['helper-skirt', { baselines: false, patterns: false, method: 'proportional', include_body: true }],
  ['a-line-skirt', { baselines: false, patterns: true, include_body: true }],
];
const garmentFile = (name: string) => publicFile(name === 'helper-skirt' ? 'baselines/woman/helper-skirt.glb' : `garments/${name}.glb`);

async function load(glb: Uint8Array): Promise<Object3D> {
  const buffer = glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength) as ArrayBuffer;
  const gltf = await new GLTFLoader().parseAsync(buffer, '');
  return gltf.scene;
}

describe('output files (wasm in node)', () => {
  for (const [name, options] of combinations) {
    it(`are valid glTF: ${name}, ${JSON.stringify(options)}`, async () => {
      const input = garmentFile(name);
      const result = await transferGarment({ source, target: publicFile('characters/man.glb'), garments: [input], options, wasm });
      const validation = await validator.validateBytes(result.glb, { maxIssues: 50 });
      expect(validation.issues.numErrors, JSON.stringify(validation.issues.messages.slice(0, 5))).toBe(0);

      const glb = parseGlb(result.glb);
      const names = glb.json.meshes!.map((m) => m.name);
      expect(names).toContain(name);
      expect(names.length).toBe(options.include_body ? 2 : 1);
      const garment = glb.json.meshes!.find((m) => m.name === name)!;
      const hadUv = parseGlb(input).json.meshes![0].primitives[0].attributes.TEXCOORD_0 !== undefined;
      expect(garment.primitives[0].attributes.TEXCOORD_0 !== undefined, 'texture coordinates kept').toBe(hadUv);

      const scene = await load(result.glb);
      const skinned: SkinnedMesh[] = [];
      scene.traverse((o) => {
        if ((o as SkinnedMesh).isSkinnedMesh) skinned.push(o as SkinnedMesh);
      });
      const skirtMesh = skinned.find((m) => m.name === name);
      expect(skirtMesh, 'the garment loads as a SkinnedMesh').toBeDefined();
      const bones = skirtMesh!.skeleton.bones.map((b) => b.name);
      expect(bones).toContain('pelvis');
      expect(bones).toContain('thigh_l');
      const material = Array.isArray(skirtMesh!.material) ? skirtMesh!.material[0] : skirtMesh!.material;
      expect(material.name.length).toBeGreaterThan(0);
      // Up to four normalised influences a vertex.
      const weights = skirtMesh!.geometry.getAttribute('skinWeight');
      for (let v = 0; v < weights.count; v += 97) {
        const sum = weights.getX(v) + weights.getY(v) + weights.getZ(v) + weights.getW(v);
        expect(Math.abs(sum - 1)).toBeLessThan(1e-2);
      }
    });
  }
});
