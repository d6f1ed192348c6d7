// The batch on Ray (scripts/ray_batch.py) against a local Ray head on 127.0.0.1 with two
// workers: the same garments as the plain `regrade batch` (identical GLB bytes, the same
// reports apart from timings), a bad target failing alone with its code, and a pair whose
// process is killed on its first attempt retried once.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { repoRoot } from '../support/wasm';

const python = join(repoRoot, '.cache', 'python', 'bin', 'python');
const ray = join(repoRoot, '.cache', 'python', 'bin', 'ray');
const env = { ...process.env, RAY_USAGE_STATS_ENABLED: '0' };

/** The report without what differs from run to run (timings). */
function withoutTimings(value: unknown): unknown {
  if (Array.isArray(value)) return value.map(withoutTimings);
  if (value && typeof value === 'object') {
    return Object.fromEntries(Object.entries(value).filter(([k]) => !['timings_ms', 'seconds', 'transfer_ms'].includes(k)).map(([k, v]) => [k, withoutTimings(v)]));
  }
  return value;
}

describe('the batch on Ray', () => {
  it('matches the plain batch on a local two-worker head, retrying a task that died', () => {
    // The binary `cargo test --workspace` built (the same features: no rebuild after it).
    const build = spawnSync('cargo', ['test', '--workspace', '--no-run', '-q'], { cwd: repoRoot, encoding: 'utf8' });
    expect(build.status, build.stderr).toBe(0);
    const regrade = join(repoRoot, 'target', 'debug', 'regrade');
    const dir = mkdtempSync(join(tmpdir(), 'regrade-ray-'));
    writeFileSync(join(dir, 'broken.glb'), 'not a glTF file');
    const manifest = join(dir, 'manifest.json');
    writeFileSync(manifest, JSON.stringify({ source: 'woman', garments: [join(repoRoot, 'public/baselines/woman/helper-skirt.glb')], targets: ['girl', 'broken.glb', 'short-stocky-woman'] }));
    const plain = spawnSync(regrade, ['batch', manifest, '--out', join(dir, 'plain'), '--jobs', '2', '--quiet'], { cwd: repoRoot, encoding: 'utf8' });
    expect(plain.status, plain.stderr).toBe(3);

    const port = String(20000 + (process.pid % 20000));
    const head = spawnSync(ray, ['start', '--head', '--node-ip-address=127.0.0.1', `--port=${port}`, '--num-cpus=2', '--include-dashboard=false', '--disable-usage-stats'], { encoding: 'utf8', env });
    expect(head.status, head.stderr).toBe(0);
    let run;
    try {
      run = spawnSync(python, [join(repoRoot, 'scripts', 'ray_batch.py'), manifest, '--out', join(dir, 'ray'), '--address', `127.0.0.1:${port}`, '--regrade', regrade, '--kill-first-attempt', '2'], {
        cwd: repoRoot,
        encoding: 'utf8',
        env,
        timeout: 300_000,
      });
    } finally {
      spawnSync(ray, ['stop', '--force'], { encoding: 'utf8', env });
    }
    expect(run.status, `${run.stdout}\n${run.stderr}`).toBe(3);
    expect(run.stdout).toContain('ray_batch: 3 pairs on a cluster of 2 CPUs (1 nodes)');
    expect(run.stdout).toContain('skirt -> short-stocky-woman: done (retried after its first attempt died)');

    const summary = (which: string) => JSON.parse(readFileSync(join(dir, which, 'summary.json'), 'utf8'));
    expect(withoutTimings(summary('ray'))).toEqual(withoutTimings(summary('plain')));
    expect(summary('ray').rows.map((r: { status: string; code: string | null }) => [r.status, r.code])).toEqual([
      ['done', null],
      ['failed', 'bad_gltf'],
      ['done', null],
    ]);
    for (const pair of ['helper-skirt--girl', 'helper-skirt--short-stocky-woman']) {
      const glb = (which: string) => readFileSync(join(dir, which, pair, 'graded.glb'));
      expect(Buffer.compare(glb('ray'), glb('plain')), `${pair}: the GLB bytes`).toBe(0);
      const report = (which: string) => withoutTimings(JSON.parse(readFileSync(join(dir, which, pair, 'report.json'), 'utf8')));
      expect(report('ray')).toEqual(report('plain'));
    }
    rmSync(dir, { recursive: true, force: true });
  }, 400_000);
});
