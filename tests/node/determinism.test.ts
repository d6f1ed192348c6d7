// Determinism of the wasm core: the same job twice gives byte-identical GLB and SVG and the
// same report apart from timings, and so does a job after the warm-up (`warmUp`); and the wasm result agrees with the native command's within
// 0.1 mm, positions and the patterns' sewing lines, on the tiny fixture job (transfer.test.ts checks the
// positions on a shipped job).
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { transferGarment, warmUp } from '../../web/lib/index';
import { parseGlb, readVec3 } from '../support/glb';
import { repoRoot, wasmBytes } from '../support/wasm';

const tiny = (name: string) => join(repoRoot, 'tests', 'fixtures', 'tiny', name);
const bytes = (path: string) => new Uint8Array(readFileSync(path));
const wasm = wasmBytes();
const job = () => transferGarment({ source: bytes(tiny('source.glb')), target: bytes(tiny('target.glb')), garments: [bytes(tiny('skirt.glb'))], wasm });

function withoutTimings(value: unknown): unknown {
  if (Array.isArray(value)) return value.map(withoutTimings);
  if (value && typeof value === 'object') {
    return Object.fromEntries(Object.entries(value).filter(([k]) => k !== 'timings_ms').map(([k, v]) => [k, withoutTimings(v)]));
  }
  return value;
}

const skirtPositions = (glb: Uint8Array) => {
  const parsed = parseGlb(glb);
  const mesh = parsed.json.meshes!.find((m) => m.name === 'skirt')!;
  return readVec3(parsed, mesh.primitives[0].attributes.POSITION);
};
/** The numbers of the SVG's sewing lines: the graded panels' outlines, in millimetres. */
const sewingLines = (svg: string) =>
  Array.from(svg.matchAll(/class="sewing-line" d="([^"]*)"/g)).flatMap((path) => Array.from(path[1].matchAll(/-?\d+(?:\.\d+)?/g), (m) => Number(m[0])));

describe('determinism (wasm in node)', () => {
  it('gives byte-identical GLB and SVG and the same report on two runs', async () => {
    const [a, b] = [await job(), await job()];
    expect(a.glb.length).toBeGreaterThan(1000);
    expect(Buffer.compare(Buffer.from(a.glb), Buffer.from(b.glb))).toBe(0);
    expect(a.svg).toBe(b.svg);
    expect(withoutTimings(a.report)).toEqual(withoutTimings(b.report));
  });

  it('leaves no trace of the warm-up: the job after it is byte-identical to the job before', async () => {
    const before = await job();
    await warmUp({ wasm });
    const after = await job();
    expect(Buffer.compare(Buffer.from(before.glb), Buffer.from(after.glb))).toBe(0);
    expect(after.svg).toBe(before.svg);
    expect(withoutTimings(after.report)).toEqual(withoutTimings(before.report));
  });

  it('agrees with the native command within 0.1 mm, positions and patterns', async () => {
    // A no-op after `cargo test --workspace` (the first stage of `npm test`).
    const build = spawnSync('cargo', ['build', '-q', '--workspace'], { cwd: repoRoot, encoding: 'utf8' });
    expect(build.status, build.stderr).toBe(0);
    const dir = mkdtempSync(join(tmpdir(), 'regrade-native-tiny-'));
    const native = spawnSync(
      join(repoRoot, 'target', 'debug', 'regrade'),
      ['transfer', '--quiet', '--source', tiny('source.glb'), '--target', tiny('target.glb'), '--garment', tiny('skirt.glb'), '--out', join(dir, 'out.glb'), '--svg', join(dir, 'out.svg')],
      { encoding: 'utf8' },
    );
    expect(native.status, native.stderr).toBe(0);
    const result = await job();
    const [a, b] = [skirtPositions(bytes(join(dir, 'out.glb'))), skirtPositions(result.glb)];
    expect(a.length).toBe(b.length);
    let worst = 0;
    for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
    expect(worst).toBeLessThan(1e-4); // metres
    // The SVG is in millimetres: every sewing-line coordinate within 0.1. (The cutting line,
    // an offset outline derived from it, can gain or lose a clipped corner vertex on float
    // noise, so its vertex lists are not compared one to one.)
    const [na, nb] = [sewingLines(readFileSync(join(dir, 'out.svg'), 'utf8')), sewingLines(result.svg!)];
    expect(na.length).toBeGreaterThan(20);
    expect(na.length).toBe(nb.length);
    let worstMm = 0;
    for (let i = 0; i < na.length; i++) worstMm = Math.max(worstMm, Math.abs(na[i] - nb[i]));
    expect(worstMm).toBeLessThan(0.1);
  }, 300_000);
});
