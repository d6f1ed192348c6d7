// The bad-input corpus (tests/fixtures/bad) through the wasm API in node: every case
// rejects with its RegradeError code (or is repaired with its warning), never a panic, and
// the next job on the same wasm instance still works. Also: the committed fixtures are
// exactly what their generator writes.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, readdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, relative } from 'node:path';
import { describe, expect, it } from 'vitest';
import { transferGarment, RegradeError } from '../../web/lib/index';
import { loadRaw } from '../../web/solver/raw';
import { repoRoot, wasmBytes } from '../support/wasm';

const fixtures = join(repoRoot, 'tests', 'fixtures');
const file = (path: string) => new Uint8Array(readFileSync(join(fixtures, path)));
type Job = { source: string; target: string; garments: string[] };
type Case = { file: string; what: string; job: Job; code: string | null; triangles?: number; warning?: string };
const manifest = JSON.parse(readFileSync(join(fixtures, 'bad', 'expected.json'), 'utf8')) as { valid: Job; cases: Case[] };
const wasm = wasmBytes();
const run = (job: Job, options?: Record<string, unknown>) =>
  transferGarment({ source: file(job.source), target: file(job.target), garments: job.garments.map(file), options, wasm });
type Garment = { triangles: number; penetrating_vertices: number };

function filesUnder(dir: string): string[] {
  return readdirSync(dir, { withFileTypes: true, recursive: true })
    .filter((e) => e.isFile())
    .map((e) => relative(dir, join(e.parentPath, e.name)))
    .sort();
}

describe('the fixtures', () => {
  it('are byte for byte what tests/fixtures/generate.mjs writes', () => {
    const out = mkdtempSync(join(tmpdir(), 'regrade-fixtures-'));
    const generated = spawnSync(process.execPath, [join(fixtures, 'generate.mjs'), out], { encoding: 'utf8' });
    expect(generated.status, generated.stderr).toBe(0);
    const written = filesUnder(out);
    expect(written.length).toBeGreaterThan(40);
    for (const path of written) {
      expect(Buffer.compare(readFileSync(join(out, path)), readFileSync(join(fixtures, path))), `${path} differs from its generator`).toBe(0);
    }
  });
});

describe('bad inputs through the wasm API (node)', () => {
  for (const c of manifest.cases) {
    it(`${c.file} (${c.what}): ${c.code ?? 'repaired'}`, async () => {
      const instance = await loadRaw(wasm);
      if (c.code) {
        const error = await run(c.job).catch((e) => e);
        expect(error).toBeInstanceOf(RegradeError);
        expect(error.code, error.message).toBe(c.code);
        expect(error.message).not.toMatch(/unreachable|panicked|RuntimeError/);
      } else {
        const result = await run(c.job);
        const garment = result.report.garments[0] as Garment;
        expect(garment.triangles).toBe(c.triangles);
        expect(garment.penetrating_vertices).toBe(0);
        if (c.warning) expect((result.report.warnings as string[]).join('\n')).toContain(c.warning);
      }
      // The next job runs on the same instance (no panic discarded it) and works.
      expect(await loadRaw(wasm)).toBe(instance);
      const next = await run(manifest.valid, { baselines: false });
      expect((next.report.garments[0] as Garment).penetrating_vertices).toBe(0);
    });
  }

  it('stops at the time budget with time_limit, and the next job works', async () => {
    const error = await run(manifest.valid, { time_limit_s: 1e-6 }).catch((e) => e);
    expect(error).toBeInstanceOf(RegradeError);
    expect(error.code).toBe('time_limit');
    const next = await run(manifest.valid);
    expect(next.report.warnings).toEqual([]);
  });
});
