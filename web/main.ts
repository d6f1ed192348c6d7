// The app: opens on the shipped demo (the source woman in the demo garment), lets the
// user pick or drop a target, runs the transfer in the solver worker with the garment
// updating on screen, and offers the graded glTF, the SVG patterns and the report. After a
// transfer it shows the result's views (tight regions, collisions, normal deviation), the
// same target dressed by the proportional-scaling and skinning baselines beside it, and
// the graded patterns over the source ones.

import { Viewer, type ViewMesh } from './app/viewer';
import { EnergyPlot } from './app/energy-plot';
import { controlledByOfflineCache, keepForOffline } from './app/offline';
import { ParametersPanel } from './app/parameters';
import { showPatterns } from './app/patterns-view';
import { cornerColors, heatGradientCss, heatMaxDegrees } from './app/views';
import { SolverClient } from './solver/client';
import { transferMany, type TransferManyResult } from './lib/index';
import type { RegradeError } from './solver/errors';
import type { BoneMatch, Inspection, JobOptions, MeshInfo, TransferOutput, TransferProgress } from './solver/protocol';
import type { GarmentReport, Metrics } from './lib/report.generated';

interface ManifestCharacter {
  id: string;
  name: string;
  file: string;
  source?: boolean;
  height?: number;
  bust?: number;
  waist?: number;
  hip?: number;
}
interface ManifestGarment {
  id: string;
  name?: string;
  file: string;
  demo?: boolean;
}
interface Manifest {
  characters: ManifestCharacter[];
  garments?: ManifestGarment[];
  baselines?: { character: string; file: string; garment: string; role: string }[];
}

/** A loaded glTF file: its bytes and what the wasm core found in it. */
interface Loaded {
  name: string;
  bytes: ArrayBuffer;
  inspection: Inspection;
}

/** The baselines shown beside the result, left to right, by their job `method`. */
const comparisonMethods = [
  ['proportional', 'Proportional scaling'],
  ['skinning', 'Skinning'],
] as const;
type ViewMode = 'scene' | 'comparison' | 'patterns' | 'many';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const viewer = new Viewer($('viewport'));
const solver = new SolverClient(() => new Worker(new URL('./solver/worker.ts', import.meta.url), { type: 'module' }));
const plot = new EnergyPlot($<HTMLCanvasElement>('energy-plot'));
const parametersPanel = new ParametersPanel($('parameter-rows'), $<HTMLButtonElement>('parameters-reset'));
const progressText = $('progress');
const progressBar = $<HTMLProgressElement>('progress-bar');
const errorBox = $('error');
const transferButton = $<HTMLButtonElement>('transfer-button');
const cancelButton = $<HTMLButtonElement>('cancel-button');
const targetSelect = $<HTMLSelectElement>('target-select');
const garmentSelect = $<HTMLSelectElement>('garment-select');
const viewToggles = { tight: $<HTMLInputElement>('view-tight'), collisions: $<HTMLInputElement>('view-collisions'), heat: $<HTMLInputElement>('view-heat') };

let manifest: Manifest = { characters: [] };
let source: Loaded | null = null;
/** The shipped source character (for the garment picker). */
let shippedSource: Loaded | null = null;
let sourceGarments: Loaded[] = [];
let target: Loaded | null = null;
let running: AbortController | null = null;
let downloads: string[] = [];
/** The last transfer's output (its report, and the baselines that fill the comparison). */
let result: TransferOutput | null = null;
let viewMode: ViewMode = 'scene';
/** The last run onto several targets: each target, and its pair's result once finished. */
let many: { id: string; name: string; loaded: Loaded; result?: TransferManyResult; seconds?: number }[] = [];
let manyRunning: AbortController | null = null;

// Exposed for the browser tests: the current garment fingerprint on a stage.
Object.assign(window, {
  regrade: { garmentChecksum: (name: string, stage = 'target') => viewer.garmentChecksum(stage, name) },
});

function showError(message: string | null): void {
  errorBox.textContent = message ?? '';
  errorBox.hidden = !message;
}

const copyBytes = (bytes: ArrayBuffer) => bytes.slice(0);
const describeError = (e: RegradeError) => `${e.message}${e.code ? ` [${e.code}]` : ''}`;

async function load(name: string, bytes: ArrayBuffer): Promise<Loaded> {
  return { name, bytes, inspection: await solver.inspect(copyBytes(bytes)) };
}

const bodyOf = (l: Loaded): MeshInfo | undefined => l.inspection.meshes.find((m) => m.body);
const garmentsOf = (l: Loaded): MeshInfo[] => {
  const body = bodyOf(l);
  return l.inspection.meshes.filter((m) => m !== body);
};
const sourceGarmentMeshes = (): MeshInfo[] => (source ? [...garmentsOf(source), ...sourceGarments.flatMap((g) => g.inspection.meshes)] : []);
const view = (m: MeshInfo): ViewMesh => ({ name: m.name, positions: m.positions, indices: m.indices });

function cell(text: string, numeric = false): HTMLTableCellElement {
  const td = document.createElement('td');
  td.textContent = text;
  if (numeric) td.className = 'num';
  return td;
}

function renderSource(): void {
  if (!source) return;
  const garments = sourceGarmentMeshes();
  const body = bodyOf(source);
  viewer.showCharacter('source', body ? view(body) : null, garments.map(view));
  $('source-name').textContent = `${source.name}${sourceGarments.length ? ` + ${sourceGarments.map((g) => g.name).join(', ')}` : ''}`;
  const table = $<HTMLTableElement>('source-meshes');
  const rows = [...(body ? [[body.name, 'body', body.triangles] as const] : []), ...garments.map((g, i) => [g.name, `garment ${i + 1}${g.parts ? `, sewn from ${g.parts.length} objects` : ''}`, g.triangles] as const)];
  table.tBodies[0].replaceChildren(
    ...rows.map(([name, role, triangles]) => {
      const row = document.createElement('tr');
      row.dataset.mesh = name;
      row.append(cell(name), cell(role), cell(String(triangles), true));
      return row;
    }),
  );
  table.hidden = false;
  // Results onto several targets were of the previous source.
  manyRunning?.abort();
  many = [];
  if (!body) showError(`${source.name}: no skinned body mesh found. The source must be a rigged character.`);
  else if (garments.length === 0) showError(`${source.name}: no garment found beside the body. Open a dressed character, or the body with garment files.`);
  clearResult();
  void checkBones();
}

function renderTarget(): void {
  if (!target) return;
  const body = bodyOf(target) ?? target.inspection.meshes[0];
  viewer.showCharacter('target', body ? view(body) : null);
  const entry = manifest.characters.find((c) => c.file.split('/').pop() === target!.name);
  const cm = (m?: number) => (m ? `${(m * 100).toFixed(1)} cm` : '–');
  $('target-measures').textContent = entry
    ? `height ${cm(entry.height)} · bust ${cm(entry.bust)} · waist ${cm(entry.waist)} · hips ${cm(entry.hip)}`
    : `${target.name}: ${body?.triangles ?? 0} triangles`;
  clearResult();
  void checkBones();
}

/**
 * Says how the transfer will match the two skeletons, as soon as both characters are open
 * (the same matching the job does, with the current `bone_map`): by name, or through the
 * humanoid map with each rig's convention; or which essential bones a rig lacks.
 */
let boneCheck = 0;
/** False while the two open skeletons are known not to match (the transfer would fail). */
let bonesMatch = true;
async function checkBones(): Promise<void> {
  const line = $('bone-match');
  bonesMatch = true;
  if (!source || !target || !bodyOf(source) || !bodyOf(target)) {
    line.textContent = '';
    return;
  }
  const check = ++boneCheck;
  let options: JobOptions = {};
  try {
    options = parametersPanel.values();
  } catch {
    // Unparsable parameters are reported when the transfer starts; match with the defaults.
  }
  try {
    const m: BoneMatch = await solver.matchBones(copyBytes(source.bytes), copyBytes(target.bytes), options);
    if (check !== boneCheck) return;
    const how = m.kind === 'humanoid' ? `through the humanoid skeleton (${m.source_convention} → ${m.target_convention})` : 'by name (the same rig)';
    line.textContent = `Bones: ${m.bones.length} matched ${how}; ${m.source_joints} source and ${m.target_joints} target joints.`;
    line.dataset.state = 'ok';
  } catch (error) {
    if (check !== boneCheck) return;
    line.textContent = `Bones: ${describeError(error as RegradeError)}`;
    line.dataset.state = 'error';
    bonesMatch = false;
  }
  updateButtons();
}

/**
 * Loads in flight (a picked target or garment, opened or dropped files). Transfer waits for
 * them: pressed while the fat man was still loading, it ran on the previous target (the
 * man), and the man's dress was then drawn inside the fat man.
 */
let loading = 0;
async function whileLoading(work: () => Promise<void>): Promise<void> {
  loading++;
  updateButtons();
  try {
    await work();
  } catch (error) {
    showError((error as Error).message);
  } finally {
    loading--;
    updateButtons();
  }
}

function updateButtons(): void {
  const ready = !!source && !!target && !!bodyOf(source) && sourceGarmentMeshes().length > 0 && bonesMatch && loading === 0;
  transferButton.disabled = !ready || !!running;
  cancelButton.disabled = !running;
  const hasResult = !!result && !running;
  $<HTMLButtonElement>('tab-comparison').disabled = !hasResult || document.body.dataset.comparison !== 'ready';
  $<HTMLButtonElement>('tab-patterns').disabled = !hasResult;
  $<HTMLButtonElement>('tab-many').disabled = dressedMany().length === 0 || !!manyRunning;
  const checked = document.querySelectorAll('#many-targets input:checked').length;
  $<HTMLButtonElement>('many-button').disabled = !ready || !!running || !!manyRunning || checked === 0;
  $<HTMLButtonElement>('many-cancel').disabled = !manyRunning;
  for (const toggle of Object.values(viewToggles)) toggle.disabled = !hasResult;
}

/** Forgets the last result (a new source, target or transfer): views, comparison, tabs, and
 * a transfer still running (it was for the previous characters: its garment would be drawn
 * on the new ones). */
function clearResult(): void {
  running?.abort();
  result = null;
  delete document.body.dataset.comparison;
  for (const toggle of Object.values(viewToggles)) toggle.checked = false;
  $('results').hidden = true;
  setViewMode('scene');
  updateButtons();
}

async function fetchBytes(path: string): Promise<ArrayBuffer> {
  const response = await fetch(`./${path}`);
  if (!response.ok) throw new Error(`could not load ${path} (${response.status})`);
  return response.arrayBuffer();
}

/** Dresses the shipped source woman in a shipped garment. */
async function selectGarment(id: string): Promise<void> {
  const entry = manifest.garments?.find((g) => g.id === id);
  if (!entry || !shippedSource) return;
  const garment = await load(entry.file.split('/').pop()!, await fetchBytes(entry.file));
  source = shippedSource;
  sourceGarments = [garment];
  renderSource();
}

async function selectTarget(id: string): Promise<void> {
  const entry = manifest.characters.find((c) => c.id === id);
  if (!entry) return;
  target = await load(entry.file.split('/').pop()!, await fetchBytes(entry.file));
  renderTarget();
}

function describe(p: TransferProgress): string {
  const layer = p.layerCount > 1 ? `layer ${p.layer + 1}/${p.layerCount} · ` : '';
  const garment = p.garment ? `${p.garment} · ` : '';
  const phase = p.phase.replace('_', ' ');
  const count = p.totalIterations ?? p.iteration;
  const iteration = count !== undefined ? ` · iteration ${count}` : '';
  const estimate = p.collisionStepsLeft !== undefined && p.collisionStepsLeft > 0 ? ` (about ${p.collisionStepsLeft} steps to go)` : '';
  const collisions =
    p.collisionsLeft !== undefined && p.phase === 'collisions' ? ` · step ${p.collisionStep ?? 0} · collisions left ${p.collisionsLeft}${estimate}` : '';
  return `${layer}${garment}${phase}${iteration}${collisions}`;
}

const phaseOrder = ['prepare', 'reference_points', 'proportional_scaling', 'optimisation', 'collisions', 'done', 'graded', 'patterns'];

/** Shows a garment's positions on a stage, adding it (with the source's triangles) if new. */
function showGarment(stage: string, name: string, positions: Float32Array): void {
  if (viewer.updateGarment(stage, name, positions)) return;
  const template = sourceGarmentMeshes().find((m) => m.name === name);
  if (template) viewer.addGarment(stage, { name, positions, indices: template.indices });
}

function onProgress(p: TransferProgress): void {
  progressText.textContent = p.phase === 'graded' ? `${p.garment ?? 'garment'} graded · measuring and grading its patterns…` : describe(p);
  const within = phaseOrder.indexOf(p.phase) / (phaseOrder.length - 1);
  progressBar.value = p.phase === 'patterns' || p.phase === 'graded' ? 0.97 : (p.layer + Math.max(0, within)) / Math.max(1, p.layerCount);
  if (p.energy && (p.phase === 'optimisation' || p.phase === 'collisions')) plot.add(p.layer, p.energy.total);
  if (p.positions && p.positions.length > 0 && p.garment) showGarment('target', p.garment, p.positions);
  if (p.phase === 'graded' && p.layer === p.layerCount - 1) {
    // Every graded garment is on screen; the report, patterns and downloads follow.
    document.body.dataset.graded = String(Number(document.body.dataset.graded ?? 0) + 1);
  }
}

function setDownload(id: string, data: BlobPart | null, type: string): void {
  const link = $<HTMLAnchorElement>(id);
  if (!data) {
    link.removeAttribute('href');
    link.setAttribute('aria-disabled', 'true');
    return;
  }
  const url = URL.createObjectURL(new Blob([data], { type }));
  downloads.push(url);
  link.href = url;
  link.removeAttribute('aria-disabled');
}

const methodLabels: Record<string, string> = { regrade: 'Regrade', axis: 'Axis-aligned scaling', ...Object.fromEntries(comparisonMethods) };
const methodLabel = (method: string) => methodLabels[method] ?? method;

function showResult(output: TransferOutput): void {
  for (const url of downloads.splice(0)) URL.revokeObjectURL(url);
  setDownload('download-glb', output.glb as BlobPart, 'model/gltf-binary');
  setDownload('download-svg', output.svg ?? null, 'image/svg+xml');
  setDownload('download-report', JSON.stringify(output.report, null, 2), 'application/json');
  const rows: [string, Metrics, boolean][] = [];
  for (const g of output.report.garments) {
    rows.push([`${g.name} · Regrade`, g, true]);
    for (const [method, m] of Object.entries(g.baselines ?? {})) rows.push([`${g.name} · ${methodLabel(method)}`, m, false]);
  }
  $<HTMLTableElement>('metrics').tBodies[0].replaceChildren(
    ...rows.map(([label, m, ours]) => {
      const row = document.createElement('tr');
      if (ours) row.className = 'ours';
      row.append(cell(label), cell(m.normal_deviation_deg.mean.toFixed(2), true), cell(String(m.penetrating_vertices), true), cell(String(m.folded_edges), true));
      return row;
    }),
  );
  const garments = output.report.garments;
  const { bone_matching: bones, source: s, target: t, rest_pose: pose } = output.report;
  const matching = bones.kind === 'humanoid' ? `through the humanoid skeleton (${bones.source_convention} → ${bones.target_convention})` : 'by name';
  $('result-summary').textContent = [
    ...garments.map((g) => `${g.name}: ${g.iterations} iterations, ${g.tight_triangles} tight triangles, ${g.collisions_resolved} collisions resolved.`),
    `Bones matched ${matching}: ${s.joints} source and ${t.joints} target joints.`,
    pose.reposed ? 'The target was re-posed to the source’s arm pose for the transfer.' : '',
  ]
    .filter(Boolean)
    .join(' ');
  result = output;
  const panels = showPatterns($('patterns-view'), output.svg);
  $('patterns-view').dataset.panels = String(panels);
  $('results').hidden = false;
}

/** The job's per-triangle normal deviation of a garment shown on a stage (the result, or a
 * baseline's in the comparison); null when the job's triangles are not the shown ones. */
function deviationOf(stage: string, name: string, triangles: number): Float32Array | null {
  const garment = result?.garments.find((g) => g.name === name);
  const dressed = stage === 'target' ? garment : garment?.baselines?.[stage as (typeof comparisonMethods)[number][0]];
  return dressed && dressed.deviationDeg.length === triangles ? dressed.deviationDeg : null;
}

/** Repaints every shown garment for the checked views (the fabric colour when none). */
function applyViews(): void {
  const garments = result ? result.report.garments : [];
  const stages = viewMode === 'comparison' ? ['target', ...comparisonMethods.map(([m]) => m)] : ['target'];
  const any = viewToggles.tight.checked || viewToggles.collisions.checked || viewToggles.heat.checked;
  for (const stage of stages) {
    for (const name of viewer.garmentNames(stage)) {
      const shown = viewer.garmentMesh(stage, name);
      const sourceMesh = sourceGarmentMeshes().find((m) => m.name === name);
      if (!any || !shown || !sourceMesh) {
        viewer.paint(stage, name, null);
        continue;
      }
      // Tight and collision flags come from the Regrade job; baselines have none.
      const report = stage === 'target' ? garments.find((g) => g.name === name) : undefined;
      const flags = (on: boolean, list?: number[]) => (on && list ? new Set(list) : null);
      viewer.paint(
        stage,
        name,
        cornerColors(shown.indices, {
          base: viewer.fabric(stage, name),
          heat: viewToggles.heat.checked ? deviationOf(stage, name, shown.indices.length / 3) : null,
          tight: flags(viewToggles.tight.checked, report?.tight_vertices),
          collisions: flags(viewToggles.collisions.checked, report?.collision_vertices),
        }),
      );
    }
  }
  const legend = $('legend');
  const parts: string[] = [];
  if (viewToggles.heat.checked) parts.push(`<span class="heat-scale" style="background:${heatGradientCss()}"></span> 0°–${heatMaxDegrees}°+`);
  if (viewToggles.tight.checked) parts.push('<span class="swatch tight"></span> tight');
  if (viewToggles.collisions.checked) parts.push('<span class="swatch collision"></span> collision handled');
  legend.innerHTML = parts.join(' ');
  legend.hidden = parts.length === 0;
  document.body.dataset.views = Object.entries(viewToggles).filter(([, t]) => t.checked).map(([k]) => k).join(' ');
}

/** Captions under each shown stage: what it is and, in the comparison, its metrics. */
function renderCaptions(): void {
  const captions = $('captions');
  const garments = result ? result.report.garments : [];
  const metrics = (method: 'regrade' | (typeof comparisonMethods)[number][0]): string =>
    garments
      .map((g) => {
        const m = method === 'regrade' ? g : g.baselines?.[method];
        return m ? `${m.normal_deviation_deg.mean.toFixed(1)}° normal dev. · ${m.penetrating_vertices} inside` : '';
      })
      .filter(Boolean)
      .join(' / ');
  const entries: [string, string, string][] =
    viewMode === 'many'
      ? dressedMany().map((m) => [`many-${m.id}`, m.name, manyFigures(m)] as [string, string, string])
      : viewMode === 'comparison'
      ? [...comparisonMethods.map(([m, label]) => [m, label, metrics(m)] as [string, string, string]), ['target', 'Regrade', metrics('regrade')]]
      : [
          ['source', 'Source', source?.name ?? ''],
          ['target', 'Target', targetSelect.selectedOptions[0]?.value ? targetSelect.selectedOptions[0].textContent ?? '' : (target?.name ?? '')],
        ];
  captions.replaceChildren(
    ...entries.map(([stage, title, detail]) => {
      const figure = document.createElement('div');
      figure.className = `caption${stage === 'target' && viewMode === 'comparison' ? ' ours' : ''}`;
      figure.dataset.stage = stage;
      figure.dataset.testid = `caption-${stage}`;
      const strong = document.createElement('strong');
      strong.textContent = title;
      const small = document.createElement('span');
      small.textContent = detail;
      figure.append(strong, small);
      return figure;
    }),
  );
  placeCaptions();
}

function placeCaptions(): void {
  for (const caption of $('captions').children as HTMLCollectionOf<HTMLElement>) {
    const x = viewer.stageScreenX(caption.dataset.stage!);
    caption.hidden = x === null;
    if (x !== null) caption.style.left = `${x}px`;
  }
}
viewer.onRender = placeCaptions;

function setViewMode(mode: ViewMode): void {
  viewMode = mode;
  for (const tab of document.querySelectorAll<HTMLButtonElement>('[role="tab"]')) tab.setAttribute('aria-selected', String(tab.dataset.view === mode));
  $('viewport').hidden = mode === 'patterns';
  $('patterns-view').hidden = mode !== 'patterns';
  document.body.dataset.view = mode;
  if (mode === 'comparison') viewer.layout([...comparisonMethods.map(([m]) => m), 'target']);
  else if (mode === 'many') viewer.layout(dressedMany().map((m) => `many-${m.id}`));
  else viewer.layout(['source', 'target']);
  renderCaptions();
  if (result && mode !== 'many') applyViews();
}

/** The parameters as job options, with `extra`; null (the error shown) when one is bad. */
function jobOptions(extra: JobOptions): JobOptions | null {
  try {
    return { ...parametersPanel.values(), ...extra };
  } catch (error) {
    showError(`Parameters: ${(error as Error).message}`);
    return null;
  }
}

/** The targets of the last several-targets run that were dressed, in order. */
function dressedMany() {
  return many.filter((m) => m.result?.output);
}

/** The several-targets progress line: `done` of them, and the failures so far. */
function manyLine(done: string): string {
  const failed = many.filter((m) => m.result?.error).map((m) => `${m.name}: ${describeError(m.result!.error!)}`);
  return `${done}${failed.length ? `; failed: ${failed.join('; ')}` : ''}`;
}

/** A finished pair's headline figures, for its caption. */
function manyFigures(m: (typeof many)[number]): string {
  const garments = m.result?.output?.report.garments ?? [];
  const inside = garments.reduce((a, g) => a + g.penetrating_vertices, 0);
  const crossing = garments.reduce((a, g) => a + g.intersecting_edges, 0);
  const deviation = garments.map((g) => `${g.normal_deviation_deg.mean.toFixed(1)}°`).join(' / ');
  return `${deviation} normal dev. · ${inside} inside · ${crossing} crossing${m.seconds !== undefined ? ` · ${m.seconds.toFixed(1)} s` : ''}`;
}

/** The garment onto every checked target at once (transferMany, two workers); each result
 * on its own stage, side by side, with its figures. A failing target fails alone. */
async function runMany(): Promise<void> {
  if (!source || manyRunning || running || loading > 0) return;
  showError(null);
  const options = jobOptions({ baselines: false });
  if (!options) return;
  const ids = [...document.querySelectorAll<HTMLInputElement>('#many-targets input:checked')].map((c) => c.value);
  const line = $('many-progress');
  manyRunning = new AbortController();
  document.body.dataset.many = 'running';
  updateButtons();
  try {
    line.textContent = `Loading ${ids.length} characters…`;
    many = [];
    for (const id of ids) {
      const entry = manifest.characters.find((c) => c.id === id)!;
      many.push({ id, name: entry.name, loaded: await load(entry.file.split('/').pop()!, await fetchBytes(entry.file)) });
    }
    const started = performance.now();
    const lastAt = new Map<number, number>();
    line.textContent = `0 of ${ids.length} done…`;
    await transferMany({
      source: copyBytes(source.bytes),
      targets: many.map((m) => copyBytes(m.loaded.bytes)),
      garments: sourceGarments.length ? [sourceGarments.map((g) => copyBytes(g.bytes))] : undefined,
      options,
      workers: 2,
      signal: manyRunning.signal,
      onProgress: (event) => {
        if (event.progress) lastAt.set(event.target, performance.now());
        if (!event.result) return;
        const m = many[event.target];
        m.result = event.result;
        m.seconds = ((lastAt.get(event.target) ?? performance.now()) - started) / 1000;
        line.textContent = `${manyLine(`${event.finished} of ${event.total} done`)}…`;
      },
    });
    line.textContent = `${manyLine(`${dressedMany().length} of ${many.length} dressed`)}.`;
    for (const m of dressedMany()) {
      const output = m.result!.output!;
      const body = bodyOf(m.loaded) ?? m.loaded.inspection.meshes[0];
      viewer.showCharacter(`many-${m.id}`, body ? view(body) : null, []);
      for (const garment of output.garments) showGarment(`many-${m.id}`, garment.name, garment.positions);
    }
    document.body.dataset.many = 'done';
    manyRunning = null;
    updateButtons();
    setViewMode('many');
  } catch (error) {
    const e = error as RegradeError;
    line.textContent = e.code === 'cancelled' ? 'Cancelled.' : `Failed: ${describeError(e)}`;
    document.body.dataset.many = e.code === 'cancelled' ? 'cancelled' : 'failed';
  } finally {
    manyRunning = null;
    updateButtons();
  }
}

/** Dresses the target with each baseline for the comparison: the job measured them beside
 * the result and returned their positions. */
function showComparison(output: TransferOutput): void {
  const body = bodyOf(target!) ?? target!.inspection.meshes[0];
  for (const [method] of comparisonMethods) {
    viewer.showCharacter(method, body ? view(body) : null, []);
    for (const garment of output.garments) {
      const dressed = garment.baselines?.[method];
      if (dressed) showGarment(method, garment.name, dressed.positions);
    }
  }
}

async function runTransfer(): Promise<void> {
  if (!source || !target || running || loading > 0) return;
  showError(null);
  const options = jobOptions({ vertex_flags: true });
  if (!options) return;
  clearResult();
  running = new AbortController();
  updateButtons();
  plot.clear();
  progressText.textContent = 'Starting…';
  progressBar.value = 0;
  document.body.dataset.state = 'running';
  try {
    const output = await solver.transfer(
      {
        source: copyBytes(source.bytes),
        target: copyBytes(target.bytes),
        garments: sourceGarments.map((g) => copyBytes(g.bytes)),
        options,
        positionsIntervalMs: 100,
      },
      { signal: running.signal, onProgress },
    );
    showResult(output);
    progressBar.value = 1;
    const garments = output.report.garments;
    progressText.textContent = `Done: ${garments.map((g) => `${g.name}, ${g.iterations} iterations`).join('; ')}.`;
    document.body.dataset.state = 'done';
  } catch (error) {
    const e = error as RegradeError;
    if (e.code === 'cancelled') {
      progressText.textContent = 'Cancelled.';
      document.body.dataset.state = 'cancelled';
    } else {
      showError(`The transfer failed: ${describeError(e)}`);
      progressText.textContent = 'Failed.';
      document.body.dataset.state = 'failed';
    }
  } finally {
    running = null;
    viewer.settle();
    document.body.dataset.runs = String(Number(document.body.dataset.runs ?? 0) + 1);
    updateButtons();
  }
  if (document.body.dataset.state !== 'done') return;
  renderCaptions();
  showComparison(result!);
  document.body.dataset.comparison = 'ready';
  if (viewMode === 'comparison') setViewMode('comparison');
  updateButtons();
}

/**
 * Opens files for one side. On the source side a rigged file becomes the source character
 * (it may wear garments) and files without a skinned body are garments on it; on the
 * target side the file must hold a rigged character.
 */
async function openFiles(files: File[], side: 'source' | 'target'): Promise<void> {
  showError(null);
  const loaded: Loaded[] = [];
  for (const file of files) {
    try {
      loaded.push(await load(file.name, await file.arrayBuffer()));
    } catch (error) {
      showError(`${file.name}: ${describeError(error as RegradeError)}`);
      return;
    }
  }
  const characters = loaded.filter((l) => bodyOf(l));
  const garmentFiles = loaded.filter((l) => !bodyOf(l));
  if (side === 'target') {
    if (characters.length === 0) return showError(`${loaded.map((l) => l.name).join(', ')}: no skinned body mesh found. The target must be a rigged character.`);
    target = characters[0];
    targetSelect.value = '';
    renderTarget();
    return;
  }
  if (characters.length > 1) return showError(`${characters.map((l) => l.name).join(', ')}: more than one rigged character; drop one source at a time.`);
  const empty = garmentFiles.find((l) => l.inspection.meshes.length === 0);
  if (empty) return showError(`${empty.name}: no meshes in this file.`);
  if (characters.length === 1) source = characters[0];
  sourceGarments = garmentFiles;
  garmentSelect.value = '';
  renderSource();
  renderTarget(); // clears a previous result from the target
}

function wireInputs(): void {
  transferButton.addEventListener('click', () => void runTransfer());
  cancelButton.addEventListener('click', () => running?.abort());
  $('many-button').addEventListener('click', () => void runMany());
  $('many-cancel').addEventListener('click', () => manyRunning?.abort());
  $('many-targets').addEventListener('change', updateButtons);
  targetSelect.addEventListener('change', () => void whileLoading(() => selectTarget(targetSelect.value)));
  garmentSelect.addEventListener('change', () => void whileLoading(() => selectGarment(garmentSelect.value)));
  for (const role of ['source', 'target'] as const) {
    const input = $<HTMLInputElement>(`${role}-input`);
    input.addEventListener('change', () => {
      const files = [...(input.files ?? [])];
      if (files.length > 0) void whileLoading(() => openFiles(files, role));
      input.value = '';
    });
  }
  const tabs = [...document.querySelectorAll<HTMLButtonElement>('[role="tab"]')];
  for (const tab of tabs) tab.addEventListener('click', () => setViewMode(tab.dataset.view as ViewMode));
  // Arrow keys move between the enabled tabs (WAI-ARIA tabs pattern).
  $('tab-scene').parentElement!.addEventListener('keydown', (event) => {
    if (event.key !== 'ArrowRight' && event.key !== 'ArrowLeft') return;
    const enabled = tabs.filter((t) => !t.disabled);
    const next = enabled[(enabled.indexOf(event.target as HTMLButtonElement) + (event.key === 'ArrowRight' ? 1 : -1) + enabled.length) % enabled.length];
    next.focus();
    next.click();
  });
  for (const toggle of Object.values(viewToggles)) toggle.addEventListener('change', applyViews);
  const zone = $('viewport');
  zone.addEventListener('dragover', (event) => {
    event.preventDefault();
    zone.classList.add('dragging');
  });
  zone.addEventListener('dragleave', () => zone.classList.remove('dragging'));
  zone.addEventListener('drop', (event) => {
    event.preventDefault();
    zone.classList.remove('dragging');
    const files = [...(event.dataTransfer?.files ?? [])];
    // Left half of the view is the source's stage, right half the target's.
    const rect = zone.getBoundingClientRect();
    if (files.length > 0) void whileLoading(() => openFiles(files, event.clientX < rect.left + rect.width / 2 ? 'source' : 'target'));
  });
}

async function start(): Promise<void> {
  wireInputs();
  setViewMode('scene');
  const offline = await controlledByOfflineCache();
  manifest = (await (await fetch('./manifest.json')).json()) as Manifest;
  const sourceEntry = manifest.characters.find((c) => c.source) ?? manifest.characters[0];
  for (const c of manifest.characters.filter((c) => c !== sourceEntry)) {
    targetSelect.add(new Option(c.height ? `${c.name} — ${(c.height * 100).toFixed(0)} cm` : c.name, c.id));
  }
  const blank = new Option('(opened file)', '');
  blank.disabled = true;
  targetSelect.add(blank);
  for (const g of manifest.garments ?? []) garmentSelect.add(new Option(g.name ?? g.id, g.id));
  $('many-targets').replaceChildren(
    ...manifest.characters
      .filter((c) => c !== sourceEntry)
      .map((c) => {
        const label = document.createElement('label');
        const box = document.createElement('input');
        box.type = 'checkbox';
        box.value = c.id;
        box.dataset.testid = `many-${c.id}`;
        label.append(box, ` ${c.name}`);
        return label;
      }),
  );
  const opened = new Option('(opened files)', '');
  opened.disabled = true;
  garmentSelect.add(opened);
  // The demo garment: the manifest's demo garment, else MakeHuman's own helper-skirt.
  const demo = manifest.garments?.find((g) => g.demo) ?? manifest.garments?.[0];
  const demoFile = demo?.file ?? manifest.baselines?.find((b) => b.role === 'source-garment' && b.garment === 'helper-skirt')?.file;
  source = shippedSource = await load(sourceEntry.file.split('/').pop()!, await fetchBytes(sourceEntry.file));
  sourceGarments = demoFile ? [await load(demoFile.split('/').pop()!, await fetchBytes(demoFile))] : [];
  garmentSelect.value = demo?.id ?? '';
  renderSource();
  const firstTarget = manifest.characters.find((c) => c.id === 'man') ?? manifest.characters.find((c) => c !== sourceEntry);
  if (firstTarget) {
    targetSelect.value = firstTarget.id;
    await selectTarget(firstTarget.id);
  }
  document.body.dataset.ready = 'true';
  // While the user looks at the demo, the worker compiles the core's hot code (a Transfer
  // clicked meanwhile waits for it, about a second at most).
  solver.warmUp().catch(() => undefined);
  if (offline) {
    await keepForOffline([...manifest.characters.map((c) => c.file), ...(manifest.garments ?? []).map((g) => g.file)]);
    document.body.dataset.offline = 'ready';
  }
}

start().catch((error: Error) => {
  progressText.textContent = 'The demo could not be loaded.';
  showError(error.message);
});
