// The solver client on its own (web/solver/client.ts): jobs through one worker, the worker
// dropped after an idle timeout, and a crashed worker replaced by a fresh one for the next
// job. The page counts the workers the client starts and stops; `window.solverClient` lets
// the browser tests drive it (tests/browser/solver-client.test.ts).
import { SolverClient } from '../solver/client.js';
import type { RegradeError } from '../solver/errors.js';

const idleTimeoutMs = 1000;
const workers = { started: 0, stopped: 0 };
let crashNext = false;
const log = document.getElementById('log')!;
const note = (text: string) => {
  const item = document.createElement('li');
  item.textContent = `${(performance.now() / 1000).toFixed(2)} s  ${text}`;
  log.appendChild(item);
  document.getElementById('workers')!.textContent = `workers started ${workers.started} · stopped ${workers.stopped}`;
};

/** A worker that throws on its first message: an uncaught error, as a real crash. */
const crashingWorker = () =>
  new Worker(URL.createObjectURL(new Blob(["onmessage = () => { throw new Error('this worker crashes on purpose'); };"], { type: 'text/javascript' })));

const client = new SolverClient(
  () => {
    const worker = crashNext ? crashingWorker() : new Worker(new URL('../solver/worker.ts', import.meta.url), { type: 'module' });
    note(crashNext ? 'started a worker that will crash' : 'started a solver worker');
    crashNext = false;
    workers.started += 1;
    const terminate = worker.terminate.bind(worker);
    worker.terminate = () => {
      workers.stopped += 1;
      terminate();
      note('stopped the worker');
    };
    return worker;
  },
  { idleTimeoutMs },
);

async function inspect(): Promise<{ meshes: number } | { code: string }> {
  const bytes = await (await fetch('../characters/man.glb')).arrayBuffer();
  try {
    const inspection = await client.inspect(bytes);
    note(`inspected: ${inspection.meshes.length} mesh(es), ${inspection.meshes[0]?.triangles ?? 0} triangles`);
    return { meshes: inspection.meshes.length };
  } catch (error) {
    const e = error as RegradeError;
    note(`failed: ${e.message} [${e.code}]`);
    return { code: e.code };
  }
}

document.getElementById('inspect')!.addEventListener('click', () => void inspect());
document.getElementById('crash')!.addEventListener('click', () => {
  crashNext = true;
  note('the next worker will crash');
});

/** The warm-up alone, or with a transfer (the shipped skirt onto the girl) submitted at once:
 * the warm-up parts the worker ran, and whether the transfer succeeded. */
async function warmUp(withTransfer: boolean): Promise<{ parts: number; transferred?: boolean }> {
  if (!withTransfer) return { parts: await client.warmUp() };
  const file = async (path: string) => (await fetch(`../${path}`)).arrayBuffer();
  const [source, target, skirt] = await Promise.all([file('characters/woman.glb'), file('characters/girl.glb'), file('garments/a-line-skirt.glb')]);
  const warming = client.warmUp();
  const done = client.transfer({ source, target, garments: [skirt], options: { baselines: false, patterns: false }, positionsIntervalMs: 0 });
  const parts = await warming;
  const output = await done;
  note(`warm-up: ${parts} part(s) ran before the transfer`);
  return { parts, transferred: output.glb.length > 0 };
}

Object.assign(window, { solverClient: {
  idleTimeoutMs,
  inspect,
  warmUp,
  crashNextWorker: () => (crashNext = true),
  workers: () => ({ ...workers }),
} });
