#!/usr/bin/env node
// `npm run pictures`: renders the documentation pictures in docs/ from the shipped files,
// in Debian's Chromium (playwright-core) with three.js (web/tools/pictures.ts, served by a
// vite dev server created here, apart from the app's vite.config.ts):
//   characters.png   every public/characters/*.glb, front and side, to scale;
//   wardrobe.png     every public/garments/*.glb on the source woman, front and side;
//   dress-<target>.png   the dress transferred onto the pregnant woman and onto the man:
//                    the source, proportional scaling (§4.2), Regrade, the skinning baseline,
//                    each from the front, three-quarter, side and back;
//   patterns-dress-<target>.png   the dress's source and graded patterns (§5.5), from the SVG.
// The transfers run with the native command (target/release/regrade, built first) into a
// temporary directory. `--only characters,wardrobe,dress,patterns` renders a subset;
// `--keep` keeps the temporary directory and prints its path.
// For looking at any files while developing: `--look a.glb,b.glb --out x.png [--scale 400]
// [--views back,side]` renders those files together from the front, three-quarter, side and
// back (or the views given) into x.png (pixels per metre `--scale`), and nothing else.

import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { availableParallelism, tmpdir } from 'node:os';
import { basename, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { root, run, SetupError } from './setup.mjs';

const pictureGroups = ['characters', 'wardrobe', 'dress', 'patterns'];
const transferTargets = ['pregnant-woman', 'man'];
const patternTargets = ['girl', 'pregnant-woman'];
// The panel the pattern pictures also show in detail.
const detailPanel = 'bodice-left-front-1';
const docs = join(root, 'docs');
const regrade = join(root, 'target', 'release', 'regrade');

function parseArguments(argv) {
  const options = { only: new Set(pictureGroups), keep: false, look: null, out: null, scale: 400, views: ['front', 'three-quarter', 'side', 'back'] };
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--keep') options.keep = true;
    else if (argv[i] === '--look' && argv[i + 1]) options.look = argv[++i].split(',');
    else if (argv[i] === '--out' && argv[i + 1]) options.out = argv[++i];
    else if (argv[i] === '--scale' && Number(argv[i + 1]) > 0) options.scale = Number(argv[++i]);
    else if (argv[i] === '--views' && argv[i + 1]) options.views = argv[++i].split(',');
    else if (argv[i] === '--only' && argv[i + 1]) {
      options.only = new Set(argv[++i].split(','));
      const unknown = [...options.only].filter((group) => !pictureGroups.includes(group));
      if (unknown.length) throw new SetupError(`--only: unknown picture group ${unknown.join(', ')} (known: ${pictureGroups.join(', ')})`);
    } else
      throw new SetupError(
        `unknown argument ${argv[i]}: usage: npm run pictures -- [--only ${pictureGroups.join(',')}] [--keep] | --look a.glb,b.glb --out x.png [--scale 400] [--views front,three-quarter,side,back]`,
      );
  }
  if (options.look && !options.out) throw new SetupError('--look needs --out x.png');
  const knownViews = ['front', 'three-quarter', 'side', 'back'];
  const badViews = options.views.filter((view) => !knownViews.includes(view));
  if (badViews.length) throw new SetupError(`--views: unknown view ${badViews.join(', ')} (known: ${knownViews.join(', ')})`);
  if (options.look) {
    const missing = options.look.filter((file) => !existsSync(file));
    if (missing.length) throw new SetupError(`--look: no such file ${missing.join(', ')}`);
  }
  return options;
}

const log = (message) => console.log(`\x1b[1m[pictures]\x1b[0m ${message}`);
const readJson = (path) => JSON.parse(readFileSync(path, 'utf8'));

/** Runs `regrade transfer` with these arguments; rejects with its error line when it fails. */
function transfer(args) {
  return new Promise((resolve, reject) => {
    const child = spawn(regrade, ['transfer', ...args, '--quiet'], { cwd: root, stdio: ['ignore', 'ignore', 'pipe'] });
    let stderr = '';
    child.stderr.on('data', (chunk) => (stderr += chunk));
    child.on('error', reject);
    child.on('exit', (code) =>
      code === 0 ? resolve() : reject(new SetupError(`regrade transfer ${args.join(' ')} exited with ${code}: ${stderr.trim()}`)),
    );
  });
}

/** Runs the jobs (functions returning promises) at most `limit` at a time. */
async function runPool(jobs, limit) {
  const queue = [...jobs];
  const worker = async () => {
    while (queue.length) await queue.shift()();
  };
  await Promise.all(Array.from({ length: Math.min(limit, jobs.length) }, worker));
}

/** The transfers the dress and pattern pictures need, written into `out`. */
async function runTransfers(out, only) {
  const source = ['--source', 'public/characters/woman.glb', '--garment', 'public/garments/dress.glb'];
  const quick = ['--options', JSON.stringify({ baselines: false, patterns: false })];
  const jobs = [];
  const targets = new Set([...(only.has('dress') ? transferTargets : []), ...(only.has('patterns') ? patternTargets : [])]);
  for (const target of targets) {
    // The Regrade run's report also measures the baselines, with the same metrics (the
    // dress pictures show them; the runs only for patterns skip them).
    const args = [...source, '--target', `public/characters/${target}.glb`, '--method', 'regrade'];
    args.push('--out', join(out, `${target}-regrade.glb`), '--report', join(out, `${target}-regrade.json`));
    if (patternTargets.includes(target)) args.push('--svg', join(out, `${target}-regrade.svg`));
    if (transferTargets.includes(target)) args.push('--with-body');
    else args.push('--options', JSON.stringify({ baselines: false }));
    jobs.push(args);
  }
  if (only.has('dress')) {
    for (const target of transferTargets) {
      for (const method of ['proportional', 'skinning']) {
        jobs.push([...source, '--target', `public/characters/${target}.glb`, '--method', method, '--with-body', '--out', join(out, `${target}-${method}.glb`), ...quick]);
      }
    }
  }
  if (only.has('patterns')) {
    // The source patterns: the identity transfer flattens the source garment as it is.
    const identity = ['--options', JSON.stringify({ baselines: false, svg_source_overlay: false })];
    jobs.push([...source, '--target', 'public/characters/woman.glb', '--method', 'proportional', '--out', join(out, 'woman-source.glb'), '--svg', join(out, 'woman-source.svg'), '--report', join(out, 'woman-source.json'), ...identity]);
  }
  // The slow Regrade runs first, so the pool ends together.
  await runPool(jobs.map((args) => () => transfer(args)), Math.max(1, Math.min(2, availableParallelism())));
}

const degrees = (metric) => `${metric.mean.toFixed(1)}° mean, ${metric.p95.toFixed(1)}° p95`;

function dressSheet(target, characters, report) {
  const garment = report.garments[0];
  const result = (label, metrics, extra = []) => [
    label,
    `normal deviation ${degrees(metrics.normal_deviation_deg)}`,
    `${metrics.penetrating_vertices} vertices inside the body`,
    ...extra,
  ];
  const name = characters.get(target).name.toLowerCase();
  return {
    kind: 'scene',
    title: `The dress (public/garments/dress.glb) transferred from the source woman onto the ${name}`,
    caption: [
      'Front, three-quarter, side and back, orthographic, to scale. Normal deviation: area-weighted angle between source and result triangle normals over the loose triangles;',
      'vertices inside the body by a generalized winding number; both from the Regrade run\'s report, which measures the baselines with the same code.',
    ],
    pixelsPerMetre: 230,
    rows: ['front', 'three-quarter', 'side', 'back'].map((view, row) =>
      [
        { models: ['/characters/woman.glb', '/garments/dress.glb'], label: ['Source: on the woman', `${garment.triangles} triangles`, '', ''] },
        { models: [`/out/${target}-proportional.glb`], label: result('Proportional scaling (§4.2)', garment.baselines.proportional) },
        {
          models: [`/out/${target}-regrade.glb`],
          label: result('Regrade', garment, [`${garment.iterations} iterations, ${garment.collisions_resolved} collisions resolved`]),
        },
        { models: [`/out/${target}-skinning.glb`], label: result('Skinning baseline', garment.baselines.skinning) },
      ].map((cell) => ({ ...cell, views: [view], label: row === 0 ? cell.label : undefined })),
    ),
  };
}

function patternSheet(target, characters, source, graded) {
  const stats = (report) => {
    const p = report.garments[0].patterns;
    return [`${p.pieces} panels, L2 stretch ≤ ${p.l2_stretch_max.toFixed(4)}`, `seam length mismatch ≤ ${p.seam_length_mismatch_mm_max.toFixed(2)} mm`];
  };
  const name = characters.get(target).name.toLowerCase();
  const sheet = (svg) => ({ svg, pixelsPerMillimetre: 0.7 });
  const detail = (svg) => ({ svg, pixelsPerMillimetre: 3, panel: `dress: ${detailPanel}` });
  return {
    kind: 'patterns',
    title: `Sewing patterns of the dress: the source, and graded for the ${name}`,
    caption: [
      'Rendered from the SVG that `regrade transfer --svg` writes (true scale in mm): sewing line, cutting line with a 10 mm seam allowance, grain line, notches, seam labels',
      'matching across panels, the 100 mm scale square (top left). On the graded sheet the dashed blue outline is the source panel, aligned rigidly to the graded one.',
    ],
    views: [
      { ...sheet('/out/woman-source.svg'), label: ['Source (woman), 0.7 px/mm', ...stats(source)] },
      { ...sheet(`/out/${target}-regrade.svg`), label: [`Graded for the ${name}, 0.7 px/mm`, ...stats(graded)] },
      { ...detail('/out/woman-source.svg'), label: ['Source', `${detailPanel}, 3 px/mm`] },
      { ...detail(`/out/${target}-regrade.svg`), label: ['Graded', `${detailPanel}, 3 px/mm`] },
    ],
  };
}

function characterSheet(characters) {
  const cells = [...characters.values()].map((character) => ({
    models: [`/${character.file}`],
    label: [character.name, `${character.height.toFixed(2)} m`],
  }));
  return {
    kind: 'scene',
    title: 'The shipped characters (public/characters/*.glb), front and side, to scale',
    caption: ['Orthographic views at one scale; names and heights (measured on the mesh) from public/manifest.json. MakeHuman / MPFB2 data, CC0, via the PyPI package anny 0.6.2.'],
    pixelsPerMetre: 230,
    ruler: true,
    rows: [
      cells.map((cell) => ({ ...cell, views: ['front'] })),
      cells.map((cell) => ({ models: cell.models, views: ['side'] })),
    ],
  };
}

function wardrobeSheet() {
  const index = readJson(join(root, 'public', 'garments', 'index.json'));
  const listed = new Set(index.garments.map((garment) => basename(garment.file)));
  const unlisted = readdirSync(join(root, 'public', 'garments')).filter((f) => f.endsWith('.glb') && !listed.has(f));
  if (unlisted.length) throw new SetupError(`public/garments/index.json does not list ${unlisted.join(', ')}`);
  const cells = index.garments.map((garment) => {
    // "Title: detail" or "Title, detail": split at the first colon or comma.
    const [, title, detail = ''] = /^(.*?)(?:[:,]\s*(.*))?$/.exec(garment.name);
    const layers = garment.layers.length > 1 ? `, ${garment.layers.length} layers` : '';
    return {
      models: ['/characters/woman.glb', `/${garment.file}`],
      views: ['front', 'side'],
      label: [title, detail, `${garment.triangles} triangles${layers}`],
    };
  });
  const perRow = Math.ceil(cells.length / 2);
  return {
    kind: 'scene',
    title: 'The shipped wardrobe (public/garments/*.glb) on the source woman, front and side',
    caption: ['Orthographic views at one scale; names and triangle counts from public/garments/index.json.'],
    pixelsPerMetre: 190,
    rows: [cells.slice(0, perRow), cells.slice(perRow)],
  };
}

function characterList() {
  const manifest = readJson(join(root, 'public', 'manifest.json'));
  const shipped = new Set(readdirSync(join(root, 'public', 'characters')).filter((f) => f.endsWith('.glb')));
  const listed = manifest.characters.filter((c) => shipped.has(basename(c.file)));
  if (listed.length !== shipped.size) throw new SetupError('public/manifest.json does not list every public/characters/*.glb');
  return new Map(listed.map((c) => [c.id, c]));
}

/**
 * Serves web/tools/ with vite's dev server (three.js from node_modules), public/ at the
 * root and the files of `out` at /out/; the browser test of the page uses it too.
 */
export async function serve(out) {
  const { createServer } = await import('vite');
  const server = await createServer({
    configFile: false,
    root: join(root, 'web', 'tools'),
    publicDir: join(root, 'public'),
    cacheDir: join(root, 'node_modules', '.vite-pictures'),
    logLevel: 'warn',
    server: { host: '127.0.0.1', port: 0, hmr: false, fs: { allow: [root] } },
    optimizeDeps: { noDiscovery: true, include: ['three', 'three/addons/loaders/GLTFLoader.js'] },
    plugins: [
      {
        name: 'pictures-transfers',
        // /out/NAME: the transfers of this run.
        configureServer(devServer) {
          devServer.middlewares.use('/out', (request, response, next) => {
            const file = join(out, basename(decodeURIComponent(request.url ?? '')));
            if (!existsSync(file)) return next();
            response.setHeader('Content-Type', file.endsWith('.svg') ? 'image/svg+xml' : 'application/octet-stream');
            response.end(readFileSync(file));
          });
        },
      },
    ],
  });
  await server.listen();
  const address = server.httpServer.address();
  return { url: `http://127.0.0.1:${address.port}/`, close: () => server.close() };
}

// Chromium and its launch flags as in tests/support/browser.ts.
const chromiumPath = '/usr/bin/chromium';
const chromiumFlags = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

/** `--look`: the given files together from four sides (they are served from `out`). */
function lookSheet(files, scale, views) {
  const models = files.map((file, i) => `/out/${i}-${basename(file)}`);
  return {
    kind: 'scene',
    title: files.join(' + '),
    pixelsPerMetre: scale,
    rows: [[{ models, views }]],
  };
}

async function render(url, pictures) {
  const { chromium } = await import('playwright-core');
  const profile = mkdtempSync(join(tmpdir(), 'regrade-pictures-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args: chromiumFlags,
    viewport: { width: 800, height: 600 },
  });
  try {
    const page = context.pages()[0] ?? (await context.newPage());
    const errors = [];
    page.on('console', (message) => message.type() === 'error' && errors.push(message.text()));
    page.on('pageerror', (error) => errors.push(error.message));
    await page.goto(`${url}pictures.html`);
    await page.waitForFunction(() => 'pictures' in window, null, { timeout: 60_000 });
    for (const [file, sheet] of pictures) {
      const started = Date.now();
      const dataUrl = await page.evaluate((s) => window.pictures.render(s), sheet);
      if (errors.length) throw new SetupError(`the picture page reported: ${errors.join('; ')}`);
      const path = file.startsWith('/') ? file : join(docs, file);
      writeFileSync(path, Buffer.from(dataUrl.slice(dataUrl.indexOf(',') + 1), 'base64'));
      log(`${path} (${((Date.now() - started) / 1000).toFixed(1)} s)`);
    }
  } finally {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  }
}

async function main() {
  const { only, keep, look, out: lookOut, scale, views } = parseArguments(process.argv.slice(2));
  if (!existsSync(join(root, 'node_modules', 'vite')) || !existsSync(join(root, 'node_modules', 'playwright-core'))) {
    throw new SetupError('node_modules is missing: run `npm ci` (or `node scripts/setup.mjs`) first');
  }
  if (!existsSync(chromiumPath)) throw new SetupError(`${chromiumPath} is missing: \`sudo apt-get install chromium\` (or \`node scripts/setup.mjs --browser\`)`);
  const started = Date.now();
  const characters = characterList();
  const out = mkdtempSync(join(tmpdir(), 'regrade-pictures-'));
  try {
    if (look) {
      look.forEach((file, i) => writeFileSync(join(out, `${i}-${basename(file)}`), readFileSync(file)));
      const server = await serve(out);
      try {
        await render(server.url, [[resolve(lookOut), lookSheet(look, scale, views)]]);
      } finally {
        await server.close();
      }
      return;
    }
    if (only.has('dress') || only.has('patterns')) {
      log('building the regrade command (cargo build --release -p regrade-cli)');
      run('cargo', ['build', '--release', '-p', 'regrade-cli'], { what: 'cargo build' });
      log('transferring the dress (regrade transfer)');
      const transferStarted = Date.now();
      await runTransfers(out, only);
      log(`transfers done in ${((Date.now() - transferStarted) / 1000).toFixed(1)} s`);
    }
    const pictures = [];
    if (only.has('characters')) pictures.push(['characters.png', characterSheet(characters)]);
    if (only.has('wardrobe')) pictures.push(['wardrobe.png', wardrobeSheet()]);
    if (only.has('dress')) {
      for (const target of transferTargets) {
        pictures.push([`dress-${target}.png`, dressSheet(target, characters, readJson(join(out, `${target}-regrade.json`)))]);
      }
    }
    if (only.has('patterns')) {
      const source = readJson(join(out, 'woman-source.json'));
      for (const target of patternTargets) {
        pictures.push([`patterns-dress-${target}.png`, patternSheet(target, characters, source, readJson(join(out, `${target}-regrade.json`)))]);
      }
    }
    mkdirSync(docs, { recursive: true });
    const server = await serve(out);
    try {
      await render(server.url, pictures);
    } finally {
      await server.close();
    }
  } finally {
    if (keep) log(`transfers kept in ${out}`);
    else rmSync(out, { recursive: true, force: true });
  }
  log(`pictures done in ${((Date.now() - started) / 1000).toFixed(1)} s`);
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  main().catch((error) => {
    console.error(`\x1b[31m[pictures] failed:\x1b[0m ${error.message}`);
    process.exit(1);
  });
}
