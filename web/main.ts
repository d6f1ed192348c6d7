// The app: opens on the shipped demo (the source woman in the demo garment), lets the
// user pick or drop a target, runs the transfer in the solver worker with the garment
// updating on screen, and offers the graded glTF, the SVG patterns and the report.

import { Viewer, type ViewMesh } from './app/viewer';
import { EnergyPlot } from './app/energy-plot';
import { SolverClient } from './solver/client';
import type { RegradeError } from './solver/errors';
import type { Inspection, MeshInfo, TransferOutput, TransferProgress } from './solver/protocol';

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

/** A loaded character file: its bytes and what the wasm core found in it. */
interface Loaded {
  name: string;
  bytes: ArrayBuffer;
  inspection: Inspection;
}

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const viewer = new Viewer($('viewport'));
const solver = new SolverClient(() => new Worker(new URL('./solver/worker.ts', import.meta.url), { type: 'module' }));
const plot = new EnergyPlot($<HTMLCanvasElement>('energy-plot'));
const progressText = $('progress');
const progressBar = $<HTMLProgressElement>('progress-bar');
const errorBox = $('error');
const transferButton = $<HTMLButtonElement>('transfer-button');
const cancelButton = $<HTMLButtonElement>('cancel-button');
const targetSelect = $<HTMLSelectElement>('target-select');

let manifest: Manifest = { characters: [] };
let source: Loaded | null = null;
let sourceGarments: Loaded[] = [];
let target: Loaded | null = null;
let running: AbortController | null = null;
let downloads: string[] = [];

// Exposed for the browser tests: the current garment fingerprint on the target stage.
(window as unknown as { regrade: unknown }).regrade = {
  garmentChecksum: (name: string) => viewer.garmentChecksum('target', name),
};

function showError(message: string | null): void {
  errorBox.textContent = message ?? '';
  errorBox.hidden = !message;
}

const copyBytes = (bytes: ArrayBuffer) => bytes.slice(0);

async function load(name: string, bytes: ArrayBuffer): Promise<Loaded> {
  return { name, bytes, inspection: await solver.inspect(copyBytes(bytes)) };
}

const bodyOf = (l: Loaded): MeshInfo | undefined =>
  l.inspection.meshes.filter((m) => m.skinned).sort((a, b) => b.triangles - a.triangles)[0];
const garmentsOf = (l: Loaded): MeshInfo[] => {
  const body = bodyOf(l);
  return l.inspection.meshes.filter((m) => m !== body);
};
const view = (m: MeshInfo): ViewMesh => ({ name: m.name, positions: m.positions, indices: m.indices });

function renderSource(): void {
  if (!source) return;
  const garments = [...garmentsOf(source), ...sourceGarments.flatMap((g) => g.inspection.meshes)];
  const body = bodyOf(source);
  viewer.showCharacter('source', body ? view(body) : null, garments.map(view));
  $('source-name').textContent = `${source.name}${sourceGarments.length ? ` + ${sourceGarments.map((g) => g.name).join(', ')}` : ''}`;
  const table = $<HTMLTableElement>('source-meshes');
  const rows = [
    ...(body ? [[body.name, 'body', body.triangles] as const] : []),
    ...garments.map((g) => [g.name, 'garment', g.triangles] as const),
  ];
  table.tBodies[0].replaceChildren(
    ...rows.map(([name, role, triangles]) => {
      const row = document.createElement('tr');
      row.dataset.mesh = name;
      for (const [text, numeric] of [[name, false], [role, false], [String(triangles), true]] as const) {
        const cell = document.createElement('td');
        cell.textContent = text;
        if (numeric) cell.className = 'num';
        row.appendChild(cell);
      }
      return row;
    }),
  );
  table.hidden = false;
  if (!body) showError(`${source.name}: no skinned body mesh found. The source must be a rigged character.`);
  else if (garments.length === 0) showError(`${source.name}: no garment found beside the body. Open a dressed character.`);
  updateButtons();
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
  updateButtons();
}

function updateButtons(): void {
  const ready = !!source && !!target && !!bodyOf(source) && garmentsOf(source).length + sourceGarments.length > 0;
  transferButton.disabled = !ready || !!running;
  cancelButton.disabled = !running;
}

async function fetchBytes(path: string): Promise<ArrayBuffer> {
  const response = await fetch(`./${path}`);
  if (!response.ok) throw new Error(`could not load ${path} (${response.status})`);
  return response.arrayBuffer();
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
  const iteration = p.iteration !== undefined ? ` · iteration ${p.iteration}` : '';
  const collisions = p.collisionsLeft !== undefined && p.phase === 'collisions' ? ` · collisions left ${p.collisionsLeft}` : '';
  return `${layer}${garment}${phase}${iteration}${collisions}`;
}

const phaseOrder = ['prepare', 'reference_points', 'proportional_scaling', 'optimisation', 'collisions', 'done', 'patterns'];

function onProgress(p: TransferProgress): void {
  progressText.textContent = describe(p);
  const within = phaseOrder.indexOf(p.phase) / (phaseOrder.length - 1);
  progressBar.value = p.phase === 'patterns' ? 0.97 : (p.layer + Math.max(0, within)) / Math.max(1, p.layerCount);
  if (p.energy && (p.phase === 'optimisation' || p.phase === 'collisions')) plot.add(p.layer, p.energy.total);
  if (p.positions && p.positions.length > 0 && p.garment) {
    if (!viewer.updateGarment('target', p.garment, p.positions)) {
      const template = [...garmentsOf(source!), ...sourceGarments.flatMap((g) => g.inspection.meshes)].find((m) => m.name === p.garment);
      if (template) viewer.addGarment('target', { name: p.garment, positions: p.positions, indices: template.indices });
    }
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

function showResult(result: TransferOutput): void {
  for (const url of downloads.splice(0)) URL.revokeObjectURL(url);
  setDownload('download-glb', result.glb as BlobPart, 'model/gltf-binary');
  setDownload('download-svg', result.svg ?? null, 'image/svg+xml');
  setDownload('download-report', JSON.stringify(result.report, null, 2), 'application/json');
  type M = { normal_deviation_deg: { mean: number }; penetrating_vertices: number };
  const rows: [string, M][] = [];
  for (const g of result.report.garments as (M & { name: string; baselines?: Record<string, M> })[]) {
    rows.push([`${g.name} · Regrade`, g]);
    for (const [method, m] of Object.entries(g.baselines ?? {})) rows.push([`${g.name} · ${method}`, m]);
  }
  $<HTMLTableElement>('metrics').tBodies[0].replaceChildren(
    ...rows.map(([label, m]) => {
      const row = document.createElement('tr');
      for (const [text, numeric] of [[label, false], [m.normal_deviation_deg.mean.toFixed(2), true], [String(m.penetrating_vertices), true]] as const) {
        const cell = document.createElement('td');
        cell.textContent = text;
        if (numeric) cell.className = 'num';
        row.appendChild(cell);
      }
      return row;
    }),
  );
  $('results').hidden = false;
}

async function runTransfer(): Promise<void> {
  if (!source || !target || running) return;
  showError(null);
  running = new AbortController();
  updateButtons();
  plot.clear();
  $('results').hidden = true;
  progressText.textContent = 'Starting…';
  progressBar.value = 0;
  document.body.dataset.state = 'running';
  try {
    const result = await solver.transfer(
      {
        source: copyBytes(source.bytes),
        target: copyBytes(target.bytes),
        garments: sourceGarments.map((g) => copyBytes(g.bytes)),
        options: {},
        positionsIntervalMs: 30,
      },
      { signal: running.signal, onProgress },
    );
    showResult(result);
    progressBar.value = 1;
    const garments = result.report.garments as { name: string; iterations: number }[];
    progressText.textContent = `Done: ${garments.map((g) => `${g.name}, ${g.iterations} iterations`).join('; ')}.`;
    document.body.dataset.state = 'done';
  } catch (error) {
    const e = error as RegradeError;
    if (e.code === 'cancelled') {
      progressText.textContent = 'Cancelled.';
      document.body.dataset.state = 'cancelled';
    } else {
      showError(`The transfer failed: ${e.message}${e.code ? ` [${e.code}]` : ''}`);
      progressText.textContent = 'Failed.';
      document.body.dataset.state = 'failed';
    }
  } finally {
    running = null;
    updateButtons();
  }
}

async function openFile(file: File, role: 'source' | 'target' | 'auto'): Promise<void> {
  showError(null);
  try {
    const loaded = await load(file.name, await file.arrayBuffer());
    const hasGarments = !!bodyOf(loaded) && garmentsOf(loaded).length > 0;
    const as = role === 'auto' ? (hasGarments ? 'source' : 'target') : role;
    if (as === 'source') {
      source = loaded;
      sourceGarments = [];
      renderSource();
      renderTarget(); // clears a previous result from the target
    } else {
      if (!bodyOf(loaded)) throw new Error(`${file.name}: no skinned body mesh found. The target must be a rigged character.`);
      target = loaded;
      targetSelect.value = '';
      renderTarget();
    }
  } catch (error) {
    const e = error as RegradeError;
    showError(`${file.name}: ${e.message}${e.code ? ` [${e.code}]` : ''}`);
  }
}

function wireInputs(): void {
  transferButton.addEventListener('click', () => void runTransfer());
  cancelButton.addEventListener('click', () => running?.abort());
  targetSelect.addEventListener('change', () => void selectTarget(targetSelect.value).catch((e: Error) => showError(e.message)));
  for (const role of ['source', 'target'] as const) {
    const input = $<HTMLInputElement>(`${role}-input`);
    input.addEventListener('change', () => {
      const file = input.files?.[0];
      if (file) void openFile(file, role);
      input.value = '';
    });
  }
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
    const side = event.clientX < rect.left + rect.width / 2 ? 'source' : 'target';
    void (async () => {
      if (files.length === 1) await openFile(files[0], side);
      else for (const file of files) await openFile(file, 'auto');
    })();
  });
}

async function start(): Promise<void> {
  wireInputs();
  manifest = (await (await fetch('./manifest.json')).json()) as Manifest;
  const sourceEntry = manifest.characters.find((c) => c.source) ?? manifest.characters[0];
  for (const c of manifest.characters.filter((c) => c !== sourceEntry)) {
    const option = document.createElement('option');
    option.value = c.id;
    option.textContent = c.height ? `${c.name} — ${(c.height * 100).toFixed(0)} cm` : c.name;
    targetSelect.appendChild(option);
  }
  const blank = document.createElement('option');
  blank.value = '';
  blank.textContent = '(opened file)';
  blank.disabled = true;
  targetSelect.appendChild(blank);
  // The demo garment: the manifest's demo garment, else MakeHuman's own helper-skirt.
  const demo = manifest.garments?.find((g) => g.demo) ?? manifest.garments?.[0];
  const demoFile = demo?.file ?? manifest.baselines?.find((b) => b.role === 'source-garment' && b.garment === 'helper-skirt')?.file;
  source = await load(sourceEntry.file.split('/').pop()!, await fetchBytes(sourceEntry.file));
  sourceGarments = demoFile ? [await load(demoFile.split('/').pop()!, await fetchBytes(demoFile))] : [];
  renderSource();
  const firstTarget = manifest.characters.find((c) => c.id === 'man') ?? manifest.characters.find((c) => c !== sourceEntry);
  if (firstTarget) {
    targetSelect.value = firstTarget.id;
    await selectTarget(firstTarget.id);
  }
  document.body.dataset.ready = 'true';
}

start().catch((error: Error) => {
  progressText.textContent = 'The demo could not be loaded.';
  showError(error.message);
});
