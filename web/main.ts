// The app's entry: loads the shipped demo character, reads it with the wasm core in the
// solver worker and shows it with its measures.

import { Viewer } from './app/viewer';
import { SolverClient } from './solver/client';
import type { Inspection } from './solver/protocol';

interface Manifest {
  characters: { id: string; name: string; file: string; source?: boolean }[];
}

const viewer = new Viewer(document.getElementById('viewport')!);
const solver = new SolverClient(() => new Worker(new URL('./solver/worker.ts', import.meta.url), { type: 'module' }));
const status = document.getElementById('status')!;
const errorBox = document.getElementById('error')!;

function showError(message: string): void {
  errorBox.textContent = message;
  errorBox.hidden = false;
}

function showSummary(fileName: string, inspection: Inspection): void {
  const table = document.getElementById('mesh-summary') as HTMLTableElement;
  const body = table.tBodies[0];
  body.replaceChildren(
    ...inspection.meshes.map((m) => {
      const row = document.createElement('tr');
      row.dataset.mesh = m.name;
      const size = m.max.map((v, i) => (v - m.min[i]).toFixed(3)).join(' × ');
      for (const [text, numeric] of [[m.name, false], [String(m.triangles), true], [m.area.toFixed(4), true], [size, true]] as const) {
        const cell = document.createElement('td');
        cell.textContent = text;
        if (numeric) cell.className = 'num';
        row.appendChild(cell);
      }
      return row;
    }),
  );
  table.hidden = false;
  status.textContent = `${fileName}: ${inspection.meshes.length} mesh(es), ${inspection.meshes.reduce((n, m) => n + m.triangles, 0)} triangles`;
}

async function loadDemo(): Promise<void> {
  const manifest = (await (await fetch('./manifest.json')).json()) as Manifest;
  const source = manifest.characters.find((c) => c.source) ?? manifest.characters[0];
  const bytes = await (await fetch(`./${source.file}`)).arrayBuffer();
  const inspection = await solver.inspect(bytes);
  viewer.show(inspection.meshes);
  showSummary(source.file, inspection);
  document.body.dataset.ready = 'true';
}

loadDemo().catch((error: Error) => {
  status.textContent = 'The demo could not be loaded.';
  showError(error.message);
});
