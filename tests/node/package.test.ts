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
});
