#!/usr/bin/env node
// `npm run bench [-- --garments a,b --targets x,y --skip-cg --skip-refactor --skip-wasm --rounds N]`
// (`--presets`, `--peer DIR`, `--scaling`, `--app` and `--batch` run only their own section, below):
// not a test. For each shipped garment × target it runs, in this one process run and on this machine:
//   - the native `regrade` (release build) with the sparse Cholesky solver (low-rank updates
//     on, the default), with it refactorising on every change (`low_rank_max_dofs: 0`), and
//     with CG;
//   - the same transfer through the wasm core in node (the API users call);
// and prints a table like the paper's Table 1 (triangles, total and init time, iterations,
// collisions) with the paper's own figures beside it, the CG/Cholesky and wasm/native time
// ratios (wall clock, and CPU time where GNU time is present), and the peak wasm memory.
// Each measurement follows one warm-up run of the same job; with `--rounds N` (3 unless given) the
// settings compared in a row run N times in turn (native, wasm, native, …) and each keeps its
// fastest run, so a load spike on the host does not land on one side of a ratio. Everything
// printed also goes into BENCHMARKS.md, with the command that printed it.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { root, run } from './setup.mjs';

const args = process.argv.slice(2);
/** The fastest of `rounds` runs of each job, the jobs run in turn round by round. */
async function fastestInTurn(jobs, seconds) {
  const best = jobs.map(() => null);
  for (let r = 0; r < rounds; r++) {
    for (const [i, job] of jobs.entries()) {
      const run = await job();
      if (best[i] === null || seconds(run) < seconds(best[i])) best[i] = run;
    }
  }
  return best;
}
const option = (name) => {
  const at = args.indexOf(name);
  return at >= 0 ? args[at + 1] : undefined;
};
const rounds = Math.max(1, Number(option('--rounds') ?? 3));
const manifest = JSON.parse(readFileSync(join(root, 'public', 'manifest.json'), 'utf8'));
const allGarments = [
  { id: 'helper-skirt', file: 'baselines/woman/helper-skirt.glb' },
  ...(manifest.garments ?? []).map((g) => ({ id: g.id, file: g.file })),
];
const garments = option('--garments') ? allGarments.filter((g) => option('--garments').split(',').includes(g.id)) : allGarments;
const source = manifest.characters.find((c) => c.source);
const targets = (option('--targets')?.split(',') ?? manifest.characters.filter((c) => !c.source).map((c) => c.id)).map((id) =>
  manifest.characters.find((c) => c.id === id),
);

// The paper's Table 1 (2 GHz Core 2 Duo): model → [triangles, runtime s, init s, iterations, collisions].
const paper = {
  'dress:short-stocky-woman': '8178 tris, 61 s (init 15 s), 19 it, 15 coll',
  'dress:pregnant-woman': '8178 tris, 189 s, 64 it, 57 coll',
  'dress:man': '8178 tris, 99 s, 34 it, 18 coll',
  'tunic:pregnant-woman': '9102 tris, 70 s (init 16 s), 23 it, 13 coll',
  'overall:man': '11631 tris, 181 s (init 19 s), 46 it, 34 coll',
  'overall:pregnant-woman': '11631 tris, 112 s, 28 it, 18 coll',
  'flamenco-skirt:girl': '18560 tris, 76 s (init 11 s), 12 it, 5 coll',
  'layered-skirts:girl': '6274/5979 tris, 11 s/10 s, 5/6 it, 0/2 coll',
};

run('cargo', ['build', '--release', '-q', '-p', 'regrade-cli'], { what: 'cargo build --release' });
const regrade = join(root, 'target', 'release', 'regrade');
const work = mkdtempSync(join(tmpdir(), 'regrade-bench-'));

function native(garment, target, solver, options = {}) {
  const report = join(work, 'report.json');
  const argv = ['transfer', '--source', `public/${source.file}`, '--target', `public/${target.file}`, '--garment', `public/${garment.file}`, '--out', join(work, 'out.glb'), '--report', report, '--solver', solver, '--options', JSON.stringify({ baselines: false, ...options })];
  // CPU seconds of the child through GNU time when present (robust on a loaded machine).
  const timed = existsSync('/usr/bin/time');
  const once = () => {
    const started = performance.now();
    const result = timed
      ? spawnSync('/usr/bin/time', ['-f', 'cpu %U %S', regrade, ...argv], { cwd: root, encoding: 'utf8' })
      : spawnSync(regrade, argv, { cwd: root, encoding: 'utf8' });
    if (result.status !== 0) throw new Error(`regrade failed: ${result.stderr}`);
    const parsed = JSON.parse(readFileSync(report, 'utf8'));
    const cpu = /cpu ([\d.]+) ([\d.]+)/.exec(result.stderr);
    parsed.cpu_s = cpu ? Number(cpu[1]) + Number(cpu[2]) : undefined;
    // The whole process, as the wasm side is timed around the whole call.
    parsed.wall_ms = performance.now() - started;
    return parsed;
  };
  return once;
}

/** A native job's measured run function, after its warm-up run (page cache, allocator). */
function nativeJob(garment, target, solver, options = {}) {
  const once = native(garment, target, solver, options);
  once();
  return once;
}

const { transferGarment } = await import(pathToFileURL(join(root, 'dist', 'lib', 'lib', 'index.js')).href).catch(() => {
  throw new Error('dist/lib is missing: run `npm run build` first');
});
const { wasmMemoryBytes } = await import(pathToFileURL(join(root, 'dist', 'lib', 'solver', 'raw.js')).href);
const file = (f) => readFileSync(join(root, 'public', f));

/** The wasm job's measured run function, after its warm-up run (compiles the module). */
async function wasmJob(garment, target) {
  const request = { source: file(source.file), target: file(target.file), garments: [file(garment.file)], options: { baselines: false } };
  await transferGarment(request);
  return async () => {
    const started = performance.now();
    const cpu = process.cpuUsage();
    const { report } = await transferGarment(request);
    const used = process.cpuUsage(cpu);
    return { ms: performance.now() - started, cpu_s: (used.user + used.system) / 1e6, report };
  };
}

const printed = [];
const print = (line = '') => {
  console.log(line);
  printed.push(line);
};
const fmt = (x, d = 0) => (x === undefined || x === null ? '–' : Number(x).toFixed(d));
const cpuName = /model name\s*:\s*(.*)/.exec(existsSync('/proc/cpuinfo') ? readFileSync('/proc/cpuinfo', 'utf8') : '')?.[1] ?? process.arch;

/** Replaces (or appends) the section `name` of BENCHMARKS.md with what this run printed. */
function writeSection(name, title, text) {
  const path = join(root, 'BENCHMARKS.md');
  const intro = [
    '# Benchmarks',
    '',
    'The current figures, each section written by the command in it (`scripts/bench.mjs`). Absolute times move 2–3× between',
    'machines of one kind: compare the ratios, measured side by side in one run. Why each default is what it is:',
    '[docs/decisions](docs/decisions/README.md).',
    '',
  ].join('\n');
  let current = existsSync(path) ? readFileSync(path, 'utf8') : intro;
  if (!current.includes('<!-- bench:')) current = intro;
  const begin = `<!-- bench:${name} -->`;
  const end = `<!-- /bench:${name} -->`;
  const section = `${begin}\n## ${title}\n\n${text}\n${end}`;
  const at = current.indexOf(begin);
  const next = at >= 0 ? current.slice(0, at) + section + current.slice(current.indexOf(end) + end.length) : `${current.trimEnd()}\n\n${section}\n`;
  writeFileSync(path, next);
  console.log(`\nwritten to BENCHMARKS.md (section ${name})`);
}

const command = `npm run bench${args.length ? ` -- ${args.join(' ')}` : ''}`;
const header = (what) => [`\`\`\`sh`, command, '```', '', `${what}; ${cpuName}, node ${process.version}; ${new Date().toISOString().slice(0, 10)}.`, ''].join('\n');

// The peer's public cases (`--peer DIR`, e.g. ../shared/clothfit), then the crossed pairs (below): each case's folder holds
// source.glb, garment.glb, target.glb and case.json (with the peer's reported figures).
if (option('--peer')) {
  const dir = option('--peer');
  /** One native job, timed: its report's garments, or the last line of its error. */
  const peerJob = (source, garment, target, options) => {
    const report = join(work, 'report.json');
    const argv = ['transfer', '--quiet', '--source', source, '--garment', garment, '--target', target, '--out', join(work, 'out.glb'), '--report', report, '--options', JSON.stringify(options)];
    const started = performance.now();
    const result = spawnSync(regrade, argv, { cwd: root, encoding: 'utf8' });
    const seconds = (performance.now() - started) / 1000;
    if (result.status !== 0) return { seconds, failure: result.stderr.trim().split('\n').pop() };
    return { seconds, garments: JSON.parse(readFileSync(report, 'utf8')).garments };
  };
  /** The sum of a metric over a job's garments. */
  const sumOf = (garments) => (pick) => garments.reduce((n, x) => n + (pick(x) ?? 0), 0);
  const cases = readdirSync(dir).filter((name) => existsSync(join(dir, name, 'case.json'))).sort();
  print('| case | method | vertices inside | intersecting edges | body edges through | normal deviation ° (loose, mean) | folded edges | largest stretch | area ratio | hem spread mm (source → result) | time s |');
  print('|---|---|---|---|---|---|---|---|---|---|---|');
  for (const name of cases) {
    const at = (file) => join(dir, name, file);
    const facts = JSON.parse(readFileSync(at('case.json'), 'utf8'));
    const { seconds, failure, garments: g } = peerJob(at('source.glb'), at('garment.glb'), at('target.glb'), { patterns: false });
    if (failure) {
      print(`| ${name} | regrade | failed: ${failure} | | | | | | | ${fmt(seconds, 1)} |`);
      continue;
    }
    const sum = sumOf(g);
    const row = (method, metrics, time) =>
      print(
        `| ${name} | ${method} | ${sum((x) => metrics(x).penetrating_vertices)} | ${sum((x) => metrics(x).intersecting_edges)} | ${sum((x) => metrics(x).body_edges_through)} | ${g.map((x) => metrics(x).normal_deviation_deg.mean.toFixed(1)).join('/')} | ${sum((x) => metrics(x).folded_edges)} | ${g.map((x) => metrics(x).stretch_max.toFixed(1)).join('/')} | ${g.map((x) => metrics(x).area_ratio.toFixed(2)).join('/')} | ${g.map((x) => `${x.source_hem_spread_mm.toFixed(0)} → ${metrics(x).hem_spread_mm.toFixed(0)}`).join('/')} | ${time} |`,
      );
    row('regrade', (x) => x, fmt(seconds, 1));
    for (const method of ['proportional', 'skinning', 'axis']) row(method, (x) => x.baselines[method], '');
    const peer = facts.peer_reported ?? {};
    print(`| ${name} | peer (reported) | | ${peer.static_intersections ?? '–'} | | | | | | | ${peer.wall_s ?? '–'} (${peer.threads ?? '?'} threads) |`);
  }
  // Crossed: the shipped garments from the shipped source onto the peer's bodies, and the
  // peer's garments from their own source onto shipped bodies (inputs neither side made for
  // the other; the case's bone_map names the peer skeleton's joints).
  const shipped = JSON.parse(readFileSync(join(root, 'public', 'manifest.json'), 'utf8'));
  const woman = shipped.characters.find((c) => c.source);
  const ours = ['dress', 't-shirt', 'trousers', 'a-line-skirt'].map((id) => shipped.garments.find((g) => g.id === id)).filter(Boolean);
  const bodies = ['man', 'girl', 'pregnant-woman'].map((id) => shipped.characters.find((c) => c.id === id)).filter(Boolean);
  const crossed = [];
  const seenBodies = new Set();
  const seenGarments = new Set();
  for (const name of cases) {
    const at = (file) => join(dir, name, file);
    const facts = JSON.parse(readFileSync(at('case.json'), 'utf8'));
    const target = facts.target ?? name;
    if (!seenBodies.has(target)) {
      seenBodies.add(target);
      for (const g of ours) crossed.push({ name: `${g.id} → ${target}`, source: join(root, 'public', woman.file), garment: join(root, 'public', g.file), target: at('target.glb'), boneMap: facts.bone_map });
    }
    // Cases that share a garment and its mannequin (the puffer jacket) are run once.
    const garmentId = facts.garment_file ?? name;
    if (seenGarments.has(garmentId)) continue;
    seenGarments.add(garmentId);
    for (const b of bodies) crossed.push({ name: `${name} → ${b.id}`, source: at('source.glb'), garment: at('garment.glb'), target: join(root, 'public', b.file), boneMap: facts.bone_map });
  }
  print('');
  print(`### Crossed: the shipped garments onto the peer's bodies, the peer's garments onto shipped bodies`);
  print('');
  print('| pair | vertices inside | intersecting edges | body edges through | normal deviation ° (loose, mean) | folded edges | largest stretch | area ratio | proportional: inside / ND ° | axis: inside / ND ° | time s |');
  print('|---|---|---|---|---|---|---|---|---|---|---|');
  const tally = { pairs: 0, clean: 0 };
  for (const pair of crossed) {
    const options = { patterns: false, ...(pair.boneMap ? { bone_map: pair.boneMap } : {}) };
    const { seconds, failure, garments: g } = peerJob(pair.source, pair.garment, pair.target, options);
    tally.pairs += 1;
    if (failure) {
      print(`| ${pair.name} | failed: ${failure} | | | | | | | | | ${fmt(seconds, 1)} |`);
      continue;
    }
    const sum = sumOf(g);
    const list = (pick, d) => g.map((x) => pick(x).toFixed(d)).join('/');
    const base = (m) => `${sum((x) => x.baselines[m].penetrating_vertices)} / ${list((x) => x.baselines[m].normal_deviation_deg.mean, 1)}`;
    const clean = sum((x) => x.penetrating_vertices + x.intersecting_edges + x.body_edges_through) === 0;
    tally.clean += clean ? 1 : 0;
    print(
      `| ${pair.name} | ${sum((x) => x.penetrating_vertices)} | ${sum((x) => x.intersecting_edges)} | ${sum((x) => x.body_edges_through)} | ${list((x) => x.normal_deviation_deg.mean, 1)} | ${sum((x) => x.folded_edges)} | ${list((x) => x.stretch_max, 1)} | ${list((x) => x.area_ratio, 2)} | ${base('proportional')} | ${base('axis')} | ${fmt(seconds, 1)} |`,
    );
  }
  print('');
  print(`crossed pairs intersection-free (no vertex inside, no edge through the body, no body edge through the garment): ${tally.clean} of ${tally.pairs}`);
  writeSection('peer', 'The peer\'s public cases (Intersection-free Garment Retargeting, SIGGRAPH 2025)', `${header(`${cases.length} cases from ${dir}; Regrade natively on one thread, the whole job without patterns`)}\n${printed.join('\n')}\n`);
  process.exit(0);
}

// The demo in the app (`--app`): the built app (dist/, `vite preview`) in Chromium as the
// browser tests launch it; the time from opening the page until the demo's files are loaded,
// from the Transfer button to the result on screen (the dress onto the man, the app's default
// options: baselines and patterns on), and that again, beside the native job with the same
// options in this run.
if (args.includes('--app')) {
  const { spawn } = await import('node:child_process');
  const { chromium } = await import('playwright-core');
  const port = 4000 + Math.floor(Math.random() * 1000);
  const preview = spawn(process.execPath, [join(root, 'node_modules', 'vite', 'bin', 'vite.js'), 'preview', '--port', String(port), '--strictPort', '--host', '127.0.0.1'], { cwd: root, stdio: 'ignore' });
  const url = `http://127.0.0.1:${port}/`;
  for (let tries = 0; ; tries++) {
    try {
      if ((await fetch(url)).ok) break;
    } catch {
      if (tries > 150) throw new Error('vite preview did not start');
      await new Promise((r) => setTimeout(r, 200));
    }
  }
  const flags = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];
  // One fresh browser profile (no code cache) per session: open the page, wait until the demo's
  // files are loaded, stay idle `idleSeconds` (a shopper looks before clicking; the worker warms
  // the core up meanwhile), then click Transfer twice.
  const session = async (idleSeconds) => {
    const context = await chromium.launchPersistentContext(mkdtempSync(join(tmpdir(), 'regrade-bench-chromium-')), { executablePath: '/usr/bin/chromium', headless: true, args: flags, viewport: { width: 1280, height: 800 } });
    const page = context.pages()[0] ?? (await context.newPage());
    const runs = (n) => page.waitForFunction((k) => Number(document.body.dataset.runs ?? 0) >= k, n, { timeout: 300_000 });
    const graded = (n) => page.waitForFunction((k) => Number(document.body.dataset.graded ?? 0) >= k, n, { timeout: 300_000 });
    const ready = () => page.waitForFunction(() => !document.querySelector('[data-testid="transfer-button"]').disabled, null, { timeout: 120_000 });
    const opened = performance.now();
    await page.goto(url);
    await ready();
    const loaded = (performance.now() - opened) / 1000;
    await new Promise((r) => setTimeout(r, idleSeconds * 1000));
    // Transfer run `n`: seconds from the click to the graded garment on screen and to the end.
    const timeTransfer = async (n) => {
      await ready();
      const clicked = performance.now();
      await page.click('[data-testid="transfer-button"]');
      await graded(n);
      const shown = (performance.now() - clicked) / 1000;
      await runs(n);
      return [shown, (performance.now() - clicked) / 1000];
    };
    const first = await timeTransfer(1);
    const again = await timeTransfer(2);
    const state = await page.evaluate(() => document.body.dataset.state);
    await context.close();
    return { loaded, first, again, state };
  };
  // Both kinds of session in turn, twice; each row keeps its fastest (the host's speed drifts).
  const idle = 5;
  const all = [];
  for (let round = 0; round < 2; round++) all.push(await session(0), await session(idle));
  const fastest = (list) => ({
    loaded: Math.min(...list.map((x) => x.loaded)),
    first: [0, 1].map((k) => Math.min(...list.map((x) => x.first[k]))),
    again: [0, 1].map((k) => Math.min(...list.map((x) => x.again[k]))),
    state: list.map((x) => x.state).join(', '),
  });
  const sessions = [fastest(all.filter((_, i) => i % 2 === 0)), fastest(all.filter((_, i) => i % 2 === 1))];
  preview.kill('SIGTERM');
  // Not --quiet: the timing needs the progress lines.
  const argv = ['transfer', '--source', join(root, 'public', source.file), '--garment', join(root, 'public', 'garments', 'dress.glb'), '--target', join(root, 'public', 'characters', 'man.glb'),
    '--out', join(work, 'out.glb'), '--svg', join(work, 'out.svg'), '--report', join(work, 'app.json')];
  // The native job with its progress lines, timed to its `graded` line and to its exit.
  const started = performance.now();
  const nativeGradedSeconds = await new Promise((resolve, reject) => {
    const child = spawn(regrade, argv, { cwd: root, stdio: ['ignore', 'ignore', 'pipe'] });
    let at = null;
    let text = '';
    child.stderr.on('data', (chunk) => {
      text += chunk;
      if (at === null && /: graded 1\/1/.test(text)) at = (performance.now() - started) / 1000;
    });
    child.on('exit', (code) => (code === 0 && at !== null ? resolve(at) : reject(new Error(`the native job failed (${code})`))));
  });
  const nativeSeconds = (performance.now() - started) / 1000;
  print('| the demo (dress → man, baselines and patterns) | graded garment on screen, s | against native | whole job (report, patterns, downloads), s | against native |');
  print('|---|---|---|---|---|');
  const row = (label, [shown, whole]) => print(`| ${label} | ${fmt(shown, 2)} | ${fmt(shown / nativeGradedSeconds, 1)}× | ${fmt(whole, 2)} | ${fmt(whole / nativeSeconds, 1)}× |`);
  print(`| app: page opened → the demo's files loaded | | | ${fmt(sessions[0].loaded, 2)} | |`);
  row('app: first Transfer click, at once →', sessions[0].first);
  row('app: Transfer again →', sessions[0].again);
  row(`app, a fresh page: first Transfer click ${idle} s after loading →`, sessions[1].first);
  row('app, that page: Transfer again →', sessions[1].again);
  print(`| native \`regrade transfer\` | ${fmt(nativeGradedSeconds, 2)} | 1× | ${fmt(nativeSeconds, 2)} | 1× |`);
  print();
  print(`the app's last runs ended: ${sessions.map((x) => x.state).join(', ')}`);
  writeSection('app', 'The demo in the app', `${header('the built app in Chromium (SwiftShader WebGL), one worker, a fresh browser profile per page, two pages of each kind in turn (the fastest of each row), beside the native job in the same run')}\n${printed.join('\n')}\n`);
  process.exit(0);
}

// How the transfer time grows with the garment (`--scaling`): the dress made by the wardrobe
// at 0.5–2× its linear density (4k to 67k triangles, the same design), each onto the man with
// the defaults, natively, one after the other; the exponent is the least-squares slope of
// log time against log triangles.
if (args.includes('--scaling')) {
  run('cargo', ['build', '--release', '-q', '-p', 'regrade-assets', '--bin', 'wardrobe'], { what: 'cargo build --release (wardrobe)' });
  const densities = [0.5, 0.7, 1, 1.4, 2];
  const dresses = join(work, 'dresses');
  run(join(root, 'target', 'release', 'wardrobe'), ['--body', join(root, 'public', source.file), '--out', dresses, '--dress-density', densities.join(',')], { what: 'wardrobe --dress-density' });
  const files = readdirSync(dresses).filter((f) => /^dress-\d+\.glb$/.test(f)).sort((a, b) => parseInt(a.slice(6)) - parseInt(b.slice(6)));
  print('| dress triangles | transfer s | whole job s | iterations | collision steps | normal deviation ° (loose, mean) | inside | crossing edges |');
  print('|---|---|---|---|---|---|---|---|');
  const points = [];
  for (const file of files) {
    const report = join(work, 'scaling.json');
    const argv = ['transfer', '--quiet', '--source', join(root, 'public', source.file), '--garment', join(dresses, file), '--target', join(root, 'public', 'characters', 'man.glb'),
      '--out', join(work, 'out.glb'), '--report', report, '--options', JSON.stringify({ baselines: false, patterns: false })];
    const result = spawnSync(regrade, argv, { cwd: root, encoding: 'utf8' });
    if (result.status !== 0) throw new Error(`${file}: ${result.stderr}`);
    const r = JSON.parse(readFileSync(report, 'utf8'));
    const g = r.garments[0];
    const triangles = parseInt(file.slice(6));
    points.push([Math.log(triangles), Math.log(r.timings_ms.transfer)]);
    print(`| ${triangles} | ${fmt(r.timings_ms.transfer / 1000, 2)} | ${fmt(r.timings_ms.total / 1000, 2)} | ${g.iterations} | ${g.collision_steps} | ${fmt(g.normal_deviation_deg.mean, 2)} | ${g.penetrating_vertices} | ${g.intersecting_edges} |`);
  }
  const mean = (k) => points.reduce((a, p) => a + p[k], 0) / points.length;
  const [mx, my] = [mean(0), mean(1)];
  const slope = points.reduce((a, [x, y]) => a + (x - mx) * (y - my), 0) / points.reduce((a, [x]) => a + (x - mx) ** 2, 0);
  print();
  print(`transfer time ∝ triangles^${fmt(slope, 2)} (least squares over ${points.length} sizes)`);
  writeSection('scaling', 'How the transfer time grows with the garment', `${header('the dress at 0.5–2× its density onto the man, natively on one thread, the defaults, baselines and patterns off')}\n${printed.join('\n')}\n`);
  process.exit(0);
}

// The batch (`--batch`): the shipped wardrobe onto all eight shipped characters as one
// `regrade batch`, with one worker thread and with two, each into a fresh folder, back to back:
// pairs per minute, the scaling ratio and the peak memory (the process's maximum resident set,
// GNU time).
if (args.includes('--batch')) {
  const manifestFile = join(work, 'wardrobe.json');
  const wardrobe = { source: source.id, garments: manifest.garments.map((g) => g.id), targets: manifest.characters.map((c) => c.id), shipped: join(root, 'public') };
  writeFileSync(manifestFile, JSON.stringify(wardrobe));
  const pairs = wardrobe.garments.length * wardrobe.targets.length;
  print('| worker threads | pairs | failed | wall s | pairs per minute | peak memory MiB | per worker MiB |');
  print('|---|---|---|---|---|---|---|');
  const rates = [];
  for (const jobs of [1, 2]) {
    const out = join(work, `batch-${jobs}`);
    const started = performance.now();
    const result = spawnSync('/usr/bin/time', ['-f', 'peak-kib %M', regrade, 'batch', manifestFile, '--out', out, '--jobs', String(jobs), '--quiet'], { cwd: root, encoding: 'utf8' });
    const seconds = (performance.now() - started) / 1000;
    if (result.status !== 0 && result.status !== 3) throw new Error(`batch --jobs ${jobs}: ${result.stderr}`);
    const summary = JSON.parse(readFileSync(join(out, 'summary.json'), 'utf8'));
    const peak = Number(/peak-kib (\d+)/.exec(result.stderr)?.[1] ?? NaN) / 1024;
    rates.push((pairs / seconds) * 60);
    print(`| ${jobs} | ${summary.pairs} | ${summary.failed} | ${fmt(seconds, 1)} | ${fmt(rates.at(-1), 1)} | ${fmt(peak, 0)} | ${fmt(peak / jobs, 0)} |`);
  }
  print();
  print(`2 workers against 1: ${fmt(rates[1] / rates[0], 2)}× the pairs per minute`);
  writeSection('batch', 'A batch: the wardrobe onto every character', `${header(`regrade batch: ${wardrobe.garments.length} garments × ${wardrobe.targets.length} characters (the source included), the whole job of each pair without baselines, one run per worker count`)}\n${printed.join('\n')}\n`);
  process.exit(0);
}

// The default against the paper preset (`--presets`), natively, each pair's jobs back to back
// in one run: the dress onto every shipped target, the t-shirt onto the fat man, and the peer's
// cases when `../shared/clothfit` (or `--presets-peer DIR`) is there; the whole job without
// baselines and patterns, with `preset: "paper"`, band by band (the paper preset with
// `collision_batch_band_cm` 0.5 and `collision_step_iterations` 1) and the default.
if (args.includes('--presets')) {
  const characters = (id) => join(root, 'public', 'characters', `${id}.glb`);
  const shippedSource = join(root, 'public', source.file);
  const pairs = manifest.characters.filter((c) => !c.source).map((c) => ({ name: `dress → ${c.id}`, source: shippedSource, garment: join(root, 'public', 'garments', 'dress.glb'), target: characters(c.id) }));
  pairs.push({ name: 't-shirt → fat-man', source: shippedSource, garment: join(root, 'public', 'garments', 't-shirt.glb'), target: characters('fat-man') });
  const peerDir = option('--presets-peer') ?? join(root, '..', 'shared', 'clothfit');
  if (existsSync(peerDir)) {
    for (const c of readdirSync(peerDir).filter((c) => existsSync(join(peerDir, c, 'case.json'))).sort()) {
      const d = join(peerDir, c);
      pairs.push({ name: `peer ${c}`, source: join(d, 'source.glb'), garment: join(d, 'garment.glb'), target: join(d, 'target.glb') });
    }
  }
  const settings = [
    ['paper', { preset: 'paper' }],
    ['band', { preset: 'paper', collision_batch_band_cm: 0.5, collision_step_iterations: 1 }],
    ['default', {}],
  ];
  print('| pair | paper s | band by band s | default s | default against paper | iterations paper / band / default | collision steps | normal deviation ° (loose, mean) | inside | crossing edges | body edges through |');
  print('|---|---|---|---|---|---|---|---|---|---|---|');
  const ratios = [];
  for (const pair of pairs) {
    const job = ([name, extra]) => () => {
      const report = join(work, `presets-${name}.json`);
      const options = JSON.stringify({ ...extra, baselines: false, patterns: false });
      const argv = ['transfer', '--quiet', '--source', pair.source, '--garment', pair.garment, '--target', pair.target, '--out', join(work, 'out.glb'), '--report', report, '--options', options];
      const started = performance.now();
      const result = spawnSync(regrade, argv, { cwd: root, encoding: 'utf8' });
      if (result.status !== 0) throw new Error(`${pair.name} (${name}): ${result.stderr}`);
      return { seconds: (performance.now() - started) / 1000, g: JSON.parse(readFileSync(report, 'utf8')).garments[0] };
    };
    const runs = await fastestInTurn(settings.map(job), (run) => run.seconds);
    const [paperRun, , defaultRun] = runs;
    const all = (pick, d = 0) => runs.map((r) => fmt(pick(r.g), d)).join(' / ');
    ratios.push(paperRun.seconds / defaultRun.seconds);
    print(`| ${pair.name} | ${runs.map((r) => fmt(r.seconds, 2)).join(' | ')} | ${fmt(paperRun.seconds / defaultRun.seconds, 1)}× | ${all((x) => x.iterations)} | ${all((x) => x.collision_steps)} | ${all((x) => x.normal_deviation_deg.mean, 2)} | ${all((x) => x.penetrating_vertices)} | ${all((x) => x.intersecting_edges)} | ${all((x) => x.body_edges_through)} |`);
  }
  print();
  print(`speed-up of the default over the paper preset: min ${fmt(Math.min(...ratios), 1)}×, max ${fmt(Math.max(...ratios), 1)}× (every pair at least 20×: ${Math.min(...ratios) >= 20 ? 'yes' : 'no'})`);
  writeSection('presets', 'The default against the paper preset', `${header(`the whole job natively on one thread, baselines and patterns off, the three settings of each pair in turn, the fastest of ${rounds} rounds each`)}\n${printed.join('\n')}\n`);
  process.exit(0);
}

const rows = [];
print(`Source ${source.id}; ${garments.length} garments × ${targets.length} targets; ${cpuName}, node ${process.version}; ${new Date().toISOString().slice(0, 10)}.`);
print();
const tableHeader = '| garment | target | triangles | native total ms | init ms | iterations | collisions | inside | normal deviation ° | folded edges | factorisations | refactorising ms | low-rank speed-up | CG ms | CG/Cholesky | wasm ms | wasm/native | wasm/native CPU | paper (Table 1) |';
print(tableHeader);
print(tableHeader.replace(/[^|]/g, '-'));
for (const garment of garments) {
  for (const target of targets) {
    const jobs = [nativeJob(garment, target, 'cholesky')];
    if (!args.includes('--skip-refactor')) jobs.push(nativeJob(garment, target, 'cholesky', { low_rank_max_dofs: 0 }));
    if (!args.includes('--skip-cg')) jobs.push(nativeJob(garment, target, 'cg'));
    if (!args.includes('--skip-wasm')) jobs.push(await wasmJob(garment, target));
    const best = await fastestInTurn(jobs, (run) => (run.ms !== undefined ? run.ms : run.wall_ms));
    const cholesky = best.shift();
    const refactor = args.includes('--skip-refactor') ? null : best.shift();
    const cg = args.includes('--skip-cg') ? null : best.shift();
    const w = args.includes('--skip-wasm') ? null : best.shift();
    const g = cholesky.garments;
    const sum = (key) => g.reduce((n, x) => n + (x[key] ?? 0), 0);
    const total = cholesky.timings_ms.total;
    const row = {
      garment: garment.id,
      target: target.id,
      triangles: g.map((x) => x.triangles).join('/'),
      total,
      init: g.reduce((n, x) => n + x.timings_ms.init, 0),
      iterations: sum('iterations'),
      collisions: sum('collisions_resolved'),
      inside: sum('penetrating_vertices'),
      deviation: g.map((x) => x.normal_deviation_deg.mean.toFixed(2)).join('/'),
      folds: sum('folded_edges'),
      factorisations: `${sum('factorisations')}${refactor ? ` (${refactor.garments.reduce((n, x) => n + x.factorisations, 0)})` : ''}`,
      refactor: refactor?.timings_ms.total,
      cg: cg?.timings_ms.total,
      wasm: w?.ms,
      wall: cholesky.wall_ms,
      cpuRatio: w?.cpu_s && cholesky.cpu_s ? w.cpu_s / cholesky.cpu_s : undefined,
    };
    rows.push(row);
    print(
      `| ${row.garment} | ${row.target} | ${row.triangles} | ${fmt(total)} | ${fmt(row.init)} | ${row.iterations} | ${row.collisions} | ${row.inside} | ${row.deviation} | ${row.folds} | ${row.factorisations} | ${fmt(row.refactor)} | ${row.refactor ? fmt(row.refactor / total, 2) : '–'} | ${fmt(row.cg)} | ${row.cg ? fmt(row.cg / total, 2) : '–'} | ${fmt(row.wasm)} | ${row.wasm ? fmt(row.wasm / row.wall, 2) : '–'} | ${fmt(row.cpuRatio, 2)} | ${paper[`${garment.id}:${target.id}`] ?? ''} |`,
    );
  }
}
print();
if (!args.includes('--skip-wasm')) print(`peak wasm memory over the run: ${(wasmMemoryBytes() / 2 ** 20).toFixed(1)} MiB`);
const ratios = rows.filter((r) => r.wasm).map((r) => r.wasm / r.wall);
if (ratios.length) print(`wasm/native time ratio (the call in node against the native process, both whole jobs): median ${fmt(ratios.sort((a, b) => a - b)[Math.floor(ratios.length / 2)], 2)}, max ${fmt(Math.max(...ratios), 2)}`);
const cpuRatios = rows.filter((r) => r.cpuRatio).map((r) => r.cpuRatio);
if (cpuRatios.length) print(`wasm/native CPU-time ratio (the job's process time; wasm includes V8's compile threads): median ${fmt(cpuRatios.sort((a, b) => a - b)[Math.floor(cpuRatios.length / 2)], 2)}, max ${fmt(Math.max(...cpuRatios), 2)}`);
const cgRatios = rows.filter((r) => r.cg).map((r) => r.cg / r.total);
if (cgRatios.length) print(`CG/Cholesky time ratio: median ${fmt(cgRatios.sort((a, b) => a - b)[Math.floor(cgRatios.length / 2)], 2)}`);
const lowRank = rows.filter((r) => r.refactor).map((r) => r.refactor / r.total);
if (lowRank.length) print(`refactorising/low-rank time ratio: median ${fmt(lowRank.sort((a, b) => a - b)[Math.floor(lowRank.length / 2)], 2)}, max ${fmt(Math.max(...lowRank), 2)}`);

writeSection('shipped', 'The shipped garments onto the shipped characters', `${header(`Each job is the whole job (read glTF, transfer, grade the patterns, write glTF and SVG) without the baselines, after one warm-up run, natively (release build) and through the wasm core in node, in turn, the fastest of ${rounds} rounds each`)}\n${printed.join('\n')}\n`);
