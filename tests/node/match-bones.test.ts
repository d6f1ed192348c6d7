// How a transfer will match two skeletons, asked before running it (the page shows it as
// soon as both characters are open): the real wasm in node, through the public API.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { matchBones, transferGarment } from '../../web/lib/index';
import { parseGlb, writeGlb } from '../support/glb';
import { manifest, publicFile, wasmBytes } from '../support/wasm';

const file = (id: string) => publicFile(manifest().characters.find((c: { id: string }) => c.id === id).file);

/** The man with his MPFB game-engine joints renamed as Mixamo names them. */
function mixamoMan(): Uint8Array {
  const sides = { l: 'Left', r: 'Right' } as const;
  const limbs: Record<string, string> = { clavicle: 'Shoulder', upperarm: 'Arm', lowerarm: 'ForeArm', hand: 'Hand', thigh: 'UpLeg', calf: 'Leg', foot: 'Foot', ball: 'ToeBase' };
  const spine: Record<string, string> = { pelvis: 'Hips', spine_01: 'Spine', spine_02: 'Spine1', spine_03: 'Spine2', neck_01: 'Neck', head: 'Head' };
  const glb = parseGlb(file('man'));
  for (const node of glb.json.nodes ?? []) {
    const name = node.name ?? '';
    const limb = /^([a-z]+)_([lr])$/.exec(name);
    if (spine[name]) node.name = `mixamorig:${spine[name]}`;
    else if (limb && limbs[limb[1]]) node.name = `mixamorig:${sides[limb[2] as 'l' | 'r']}${limbs[limb[1]]}`;
  }
  return writeGlb(glb.json, glb.bin);
}

describe('matchBones (wasm in node)', () => {
  it('matches the same rig by name, with the bones a transfer uses', async () => {
    const m = await matchBones({ source: file('woman'), target: file('man'), wasm: wasmBytes() });
    expect(m.kind).toBe('by_name');
    expect(m.source_joints).toBe(m.target_joints);
    expect(m.bones.length).toBeGreaterThan(20);
  });

  it('matches a Mixamo-named rig through the humanoid map, as the transfer then does', async () => {
    const target = mixamoMan();
    const m = await matchBones({ source: file('woman'), target, wasm: wasmBytes() });
    expect(m).toMatchObject({ kind: 'humanoid', target_convention: 'mixamo' });
    for (const bone of ['leftUpperLeg>leftLowerLeg', 'leftUpperArm>leftLowerArm']) expect(m.bones).toContain(bone);
    // The job itself reports the same matching.
    const garment = publicFile(manifest().garments.find((g: { id: string }) => g.id === 'a-line-skirt').file);
    const { report } = await transferGarment({ source: file('woman'), target, garments: [garment], options: { patterns: false, baselines: false }, wasm: wasmBytes() });
    expect(m.kind).toBe('humanoid');
    expect(report.bone_matching).toEqual({ kind: 'humanoid', source_convention: m.kind === 'humanoid' ? m.source_convention : '', target_convention: 'mixamo' });
  });

  it('names the missing essential bones with the code skeleton_mismatch', async () => {
    const odd = new Uint8Array(readFileSync(new URL('../fixtures/bad/no-common-bones.glb', import.meta.url)));
    await expect(matchBones({ source: file('woman'), target: odd, wasm: wasmBytes() })).rejects.toMatchObject({
      code: 'skeleton_mismatch',
      message: expect.stringMatching(/target skeleton has no joint for the essential humanoid bones hips/),
    });
  });
});
