// The package's main export, built by `npm run build` into dist/lib/, imported from plain
// node as ESM by its package name (no bundler, no vitest transform).
import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { repoRoot } from '../support/wasm';

describe("the built package ('regrade')", () => {
  it('transfers a garment from plain node', () => {
    expect(existsSync(join(repoRoot, 'dist', 'lib', 'lib', 'index.js')), 'run `npm run build` first').toBe(true);
    const script = `
      import { readFileSync } from 'node:fs';
      import { transferGarment, RegradeError } from 'regrade';
      const file = (f) => readFileSync('public/' + f);
      const { glb, report } = await transferGarment({
        source: file('characters/woman.glb'),
        target: file('characters/short-stocky-woman.glb'),
        garments: [file('baselines/woman/helper-skirt.glb')],
        options: { baselines: false },
      });
      const bad = await transferGarment({ source: new Uint8Array(4), target: new Uint8Array(4) }).catch((e) => e);
      console.log(JSON.stringify({ bytes: glb.byteLength, inside: report.garments[0].penetrating_vertices, code: bad.code, isError: bad instanceof RegradeError }));
    `;
    const run = spawnSync(process.execPath, ['--input-type=module', '-e', script], { cwd: repoRoot, encoding: 'utf8' });
    expect(run.stderr).toBe('');
    const result = JSON.parse(run.stdout.trim().split('\n').at(-1)!);
    expect(result.bytes).toBeGreaterThan(10_000);
    expect(result.inside).toBe(0);
    expect(result.code).toBe('bad_gltf');
    expect(result.isError).toBe(true);
  });

  it('transfers many pairs over a pool of worker threads, a bad target failing alone', () => {
    const script = `
      import { readFileSync } from 'node:fs';
      import { transferGarment, transferMany } from 'regrade';
      const file = (f) => readFileSync('public/' + f);
      const source = file('characters/woman.glb');
      const skirt = file('baselines/woman/helper-skirt.glb');
      const targets = [file('characters/short-stocky-woman.glb'), new Uint8Array(8), file('characters/girl.glb')];
      const options = { baselines: false };
      const events = [];
      const results = await transferMany({ source, targets, garments: [skirt], options, workers: 2, onProgress: (e) => { if (e.result) events.push(e.finished); } });
      const single = await transferGarment({ source, target: targets[2], garments: [skirt], options });
      const same = Buffer.compare(Buffer.from(single.glb), Buffer.from(results[2].output.glb)) === 0;
      console.log(JSON.stringify({
        pairs: results.map((r) => [r.garment, r.target, r.error?.code ?? null, r.output?.report.garments[0].penetrating_vertices ?? null]),
        events,
        same,
      }));
    `;
    const run = spawnSync(process.execPath, ['--input-type=module', '-e', script], { cwd: repoRoot, encoding: 'utf8', timeout: 120_000 });
    expect(run.status, run.stderr).toBe(0);
    const result = JSON.parse(run.stdout.trim().split('\n').at(-1)!);
    expect(result.pairs).toEqual([
      [0, 0, null, 0],
      [0, 1, 'bad_gltf', null],
      [0, 2, null, 0],
    ]);
    expect(result.events).toEqual([1, 2, 3]);
    expect(result.same, 'a pair from the pool is byte-identical to transferGarment').toBe(true);
  });
});
