// The transfer through the embeddable API, headless in node with the real wasm: the
// shipped source character and MakeHuman's own helper-skirt onto shipped targets.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { transferGarment, RegradeError, type JobOptions } from '../../web/lib/index';
import { wasmMemoryBytes } from '../../web/solver/raw';
import { meshArea, parseGlb, readIndices, readVec3 } from '../support/glb';
import { publicFile, repoRoot, wasmBytes } from '../support/wasm';

const source = publicFile('characters/woman.glb');
const skirt = publicFile('baselines/woman/helper-skirt.glb');
const wasm = wasmBytes();

type Metrics = { penetrating_vertices: number; normal_deviation_all_deg: { mean: number } };

describe('transferGarment (wasm in node)', () => {
  for (const target of ['man', 'girl', 'fat-man']) {
    it(`puts the skirt on the ${target} outside the body and closer to the design than the baselines`, async () => {
      const result = await transferGarment({ source, target: publicFile(`characters/${target}.glb`), garments: [skirt], wasm });
      const garment = result.report.garments[0] as Metrics & { baselines: Record<string, Metrics>; name: string };
      expect(garment.name).toBe('helper-skirt');
      expect(garment.penetrating_vertices).toBe(0);
      const deviation = garment.normal_deviation_all_deg.mean;
      expect(deviation).toBeLessThan(garment.baselines.proportional.normal_deviation_all_deg.mean);
      expect(deviation).toBeLessThan(garment.baselines.skinning.normal_deviation_all_deg.mean);
      // The per-triangle normal deviation the job hands out for the heat map is the report's
      // measure: its area-weighted mean over the source triangles is the report's, for the
      // result and for each baseline. MakeHuman's skirt starts with a few vertices inside the
      // woman and is first settled on her (the warning says so): the report weights by the
      // settled triangles, this by the file's, a few thousandths of a degree apart.
      expect(result.report.warnings.some((w) => w.includes('started inside the source body'))).toBe(true);
      const skirtGlb = parseGlb(skirt);
      const primitive = skirtGlb.json.meshes![0].primitives[0];
      const [positions, indices] = [readVec3(skirtGlb, primitive.attributes.POSITION), readIndices(skirtGlb, primitive.indices!)];
      const weightedMean = (deviation: Float32Array) => {
        let [sum, total] = [0, 0];
        for (let t = 0; t < deviation.length; t++) {
          const area = meshArea(positions, indices.subarray(3 * t, 3 * t + 3));
          [sum, total] = [sum + area * deviation[t], total + area];
        }
        return sum / total;
      };
      const out = result.garments[0];
      expect(out.deviationDeg.length).toBe(indices.length / 3);
      expect(weightedMean(out.deviationDeg)).toBeCloseTo(deviation, 1);
      for (const method of ['proportional', 'skinning'] as const) {
        expect(weightedMean(out.baselines![method].deviationDeg)).toBeCloseTo(garment.baselines[method].normal_deviation_all_deg.mean, 1);
      }
      // The graded GLB holds the garment with as many vertices as the source garment.
      const glb = parseGlb(result.glb);
      const mesh = glb.json.meshes!.find((m) => m.name === 'helper-skirt')!;
      expect(glb.json.accessors[mesh.primitives[0].attributes.POSITION].count).toBe(parseGlb(skirt).json.accessors[0].count);
    });
  }

  // The shipped dress (≈17k triangles; 4–7 s native per target here, twice that in wasm):
  // two targets keep the suite short; `npm run bench` runs every target.
  for (const target of ['tall-thin-woman', 'girl']) {
    it(`puts the dress on the ${target} outside the body, closer to the design than the baselines, with matching seams`, async () => {
      const result = await transferGarment({ source, target: publicFile(`characters/${target}.glb`), garments: [publicFile('garments/dress.glb')], wasm });
      type Dress = Metrics & { baselines: Record<string, Metrics>; patterns: { seam_length_mismatch_mm_max: number; pieces: number } };
      const dress = result.report.garments[0] as Dress;
      expect(dress.penetrating_vertices).toBe(0);
      const deviation = dress.normal_deviation_all_deg.mean;
      expect(deviation).toBeLessThan(dress.baselines.proportional.normal_deviation_all_deg.mean);
      expect(deviation).toBeLessThan(dress.baselines.skinning.normal_deviation_all_deg.mean);
      expect(dress.patterns.pieces).toBeGreaterThan(10);
      expect(dress.patterns.seam_length_mismatch_mm_max).toBeLessThan(1);
      expect(result.svg).toMatch(/<svg[^>]+width="[\d.]+mm"/);
    });
  }

  it('reports every iteration in order and its last positions are the result', async () => {
    const reports: { phase: string; iteration?: number; total?: number; left?: number; stepsLeft?: number; positions?: Float32Array }[] = [];
    const result = await transferGarment({
      source,
      target: publicFile('characters/man.glb'),
      garments: [skirt],
      options: { baselines: false },
      wasm,
      onIteration: (p) =>
        reports.push({ phase: p.phase, iteration: p.iteration, total: p.totalIterations, left: p.collisionsLeft, stepsLeft: p.collisionStepsLeft, positions: p.positions }),
    });
    const optimising = reports.filter((r) => r.phase === 'optimisation');
    expect(optimising.length).toBeGreaterThan(3);
    for (let i = 1; i < optimising.length; i++) expect(optimising[i].iteration!).toBeGreaterThan(optimising[i - 1].iteration!);
    // The layer's iteration count never goes back, across the optimisation and every
    // collision step, and ends at the report's count.
    const counted = reports.filter((r) => r.phase === 'optimisation' || r.phase === 'collisions');
    for (let i = 1; i < counted.length; i++) expect(counted[i].total!).toBeGreaterThanOrEqual(counted[i - 1].total!);
    expect(counted.at(-1)!.total).toBe(result.report.garments[0].iterations);
    // Once nothing collides, no steps are left to come.
    const lastCollisions = reports.filter((r) => r.phase === 'collisions').at(-1);
    if (lastCollisions) expect([lastCollisions.left, lastCollisions.stepsLeft]).toEqual([0, 0]);
    // The graded positions come before the end.
    expect(reports.some((r) => r.phase === 'graded')).toBe(true);
    const last = reports.filter((r) => r.positions && r.positions.length > 0).at(-1)!.positions!;
    const glb = parseGlb(result.glb);
    const mesh = glb.json.meshes!.find((m) => m.name === 'helper-skirt')!;
    const final = readVec3(glb, mesh.primitives[0].attributes.POSITION);
    expect(last.length).toBe(final.length);
    let worst = 0;
    for (let i = 0; i < final.length; i++) worst = Math.max(worst, Math.abs(final[i] - last[i]));
    expect(worst).toBeLessThan(1e-6);
  });

  it('cancels between iterations with the code cancelled, and the next job works', async () => {
    const controller = new AbortController();
    const cancelled = await transferGarment({
      source,
      target: publicFile('characters/girl.glb'),
      garments: [skirt],
      wasm,
      signal: controller.signal,
      onIteration: (p) => {
        if (p.phase === 'optimisation' && (p.iteration ?? 0) >= 2) controller.abort();
      },
    }).catch((e) => e);
    expect(cancelled).toBeInstanceOf(RegradeError);
    expect(cancelled.code).toBe('cancelled');
    const next = await transferGarment({ source, target: publicFile('characters/girl.glb'), garments: [skirt], wasm, options: { baselines: false } });
    expect((next.report.garments[0] as Metrics).penetrating_vertices).toBe(0);
  });

  it('gives the same garment as the native command, within 1e-4 m', async () => {
    // After `cargo test --workspace` (the first stage of `npm test`) this is a no-op; a
    // `-p regrade-cli` build would resolve features differently and rebuild dependencies.
    const build = spawnSync('cargo', ['build', '-q', '--workspace'], { cwd: repoRoot, encoding: 'utf8' });
    expect(build.status, build.stderr).toBe(0);
    const out = join(mkdtempSync(join(tmpdir(), 'regrade-native-')), 'graded.glb');
    const native = spawnSync(
      join(repoRoot, 'target', 'debug', 'regrade'),
      ['transfer', '--quiet', '--source', 'public/characters/woman.glb', '--target', 'public/characters/pregnant-woman.glb', '--garment', 'public/baselines/woman/helper-skirt.glb', '--out', out],
      { cwd: repoRoot, encoding: 'utf8' },
    );
    expect(native.status, native.stderr).toBe(0);
    const wasmResult = await transferGarment({
      source,
      target: publicFile('characters/pregnant-woman.glb'),
      garments: [skirt],
      options: { baselines: false, patterns: false },
      wasm,
    });
    const positions = (bytes: Uint8Array) => {
      const glb = parseGlb(bytes);
      const mesh = glb.json.meshes!.find((m) => m.name === 'helper-skirt')!;
      return readVec3(glb, mesh.primitives[0].attributes.POSITION);
    };
    const [a, b] = [positions(new Uint8Array(readFileSync(out))), positions(wasmResult.glb)];
    expect(a.length).toBe(b.length);
    let worst = 0;
    for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
    expect(worst).toBeLessThan(1e-4);
  }, 600_000);

  it('does not grow the wasm heap from one job to the next (10 jobs)', async () => {
    const target = publicFile('characters/tall-thin-woman.glb');
    const sizes: number[] = [];
    for (let job = 0; job < 10; job++) {
      await transferGarment({ source, target, garments: [skirt], wasm });
      sizes.push(wasmMemoryBytes());
    }
    // The first jobs may grow the heap to its working size; after that it must stay.
    expect(sizes[9]).toBe(sizes[2]);
    expect(sizes[9]).toBeLessThan(256 * 1024 * 1024);
  });

  it('rejects bad input with the right code', async () => {
    const notGltf = await transferGarment({ source: new TextEncoder().encode('nope'), target: source, wasm }).catch((e) => e);
    expect(notGltf.code).toBe('bad_gltf');
    const noGarment = await transferGarment({ source, target: source, wasm }).catch((e) => e);
    expect(noGarment.code).toBe('no_garment');
    const noBody = await transferGarment({ source: skirt, target: source, garments: [skirt], wasm }).catch((e) => e);
    expect(noBody.code).toBe('no_body');
    // An unknown key is refused at run time (the type would not let it through).
    const bogus = JSON.parse('{ "bogus": 1 }') as JobOptions;
    const badOption = await transferGarment({ source, target: source, garments: [skirt], options: bogus, wasm }).catch((e) => e);
    expect(badOption.code).toBe('bad_option');
  });
});
