// The solver client (web/solver/client.ts) in Chromium with real workers: an idle worker
// is dropped after the timeout and the next job starts a fresh one; a worker that crashes
// mid-job rejects that job with `worker_crashed` and the next job runs on a fresh worker;
// jobs submitted together share one worker; a transfer submitted during the warm-up goes before
// its next part, which the worker then skips.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchBrowser, screenshot, servePreview, type Browser, type Served } from '../support/browser';

type Probe = Window['solverClient'];

describe('the solver client in Chromium', () => {
  let served: Served;
  let browser: Browser;
  beforeAll(async () => {
    served = await servePreview();
    browser = await launchBrowser({ width: 900, height: 700 });
    await browser.page.goto(`${served.url}examples/solver-client.html`);
    await browser.page.waitForFunction(() => 'solverClient' in window);
  });
  afterAll(async () => {
    await browser?.close();
    await served?.stop();
  });

  const probe = <T>(body: (p: Probe) => T | Promise<T>) =>
    browser.page.evaluate(`(${body.toString()})(window.solverClient)`) as Promise<T>;

  it('drops an idle worker and starts a fresh one for the next job', async () => {
    expect(await probe((p) => p.inspect())).toEqual({ meshes: 1 });
    expect(await probe((p) => p.workers())).toEqual({ started: 1, stopped: 0 });
    // Two jobs at once queue on the same worker.
    expect(await probe((p) => Promise.all([p.inspect(), p.inspect()]))).toEqual([{ meshes: 1 }, { meshes: 1 }]);
    expect(await probe((p) => p.workers())).toEqual({ started: 1, stopped: 0 });
    const idle = await probe((p) => p.idleTimeoutMs);
    await browser.page.waitForFunction(() => window.solverClient.workers().stopped === 1, undefined, {
      timeout: idle + 5000,
    });
    expect(await probe((p) => p.inspect())).toEqual({ meshes: 1 });
    expect(await probe((p) => p.workers())).toEqual({ started: 2, stopped: 1 });
  });

  it('rejects the job of a crashed worker with worker_crashed and runs the next job on a fresh worker', async () => {
    const before = await probe((p) => p.workers());
    // Wait for the idle drop so the next job starts a new (crashing) worker.
    await browser.page.waitForFunction((stopped) => window.solverClient.workers().stopped > stopped, before.stopped, {
      timeout: 10_000,
    });
    await probe((p) => p.crashNextWorker());
    expect(await probe((p) => p.inspect())).toEqual({ code: 'worker_crashed' });
    const crashed = await probe((p) => p.workers());
    expect(crashed.started).toBe(before.started + 1);
    expect(crashed.stopped).toBe(crashed.started); // the crashed worker was terminated
    expect(await probe((p) => p.inspect())).toEqual({ meshes: 1 });
    expect((await probe((p) => p.workers())).started).toBe(crashed.started + 1);
    expect(await browser.page.locator('[data-testid="log"]').textContent()).toContain('[worker_crashed]');
    await screenshot(browser.page, 'solver-client');
    // The worker's own uncaught error is reported by the browser; nothing else went wrong.
    expect(browser.errors.filter((e) => !e.includes('this worker crashes on purpose'))).toEqual([]);
  });

  it('warms up in two parts, and a transfer submitted meanwhile waits for the running part only', async () => {
    // A fresh worker (the idle drop), which has run no transfer.
    const before = await probe((p) => p.workers());
    await browser.page.waitForFunction((stopped) => window.solverClient.workers().stopped > stopped, before.stopped, { timeout: 10_000 });
    expect(await probe((p) => p.warmUp(true))).toEqual({ parts: 1, transferred: true });
    // That worker has run a transfer: a warm-up now runs nothing.
    expect(await probe((p) => p.warmUp(false))).toEqual({ parts: 0 });
    const after = await probe((p) => p.workers());
    await browser.page.waitForFunction((stopped) => window.solverClient.workers().stopped > stopped, after.stopped, { timeout: 10_000 });
    expect(await probe((p) => p.warmUp(false))).toEqual({ parts: 2 });
    expect(browser.errors.filter((e) => !e.includes('this worker crashes on purpose'))).toEqual([]);
  });
});
