// The app's result views, parameters, comparison and patterns in a real browser (Debian's
// Chromium through playwright-core, against the built app on localhost): keyboard use,
// drag and drop of real files, parameters that change the result, the views, the
// baselines beside the result, the patterns, offline use, and tablet viewports.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { launchBrowser, screenshot, servePreview, type Browser, type Served } from '../support/browser';
import { manifest } from '../support/wasm';

type Report = {
  options: { solver: string; tight_threshold_cm: number | string; collision_batch: number };
  garments: { name: string; penetrating_vertices: number; folded_edges: number; normal_deviation_deg: { mean: number }; baselines: Record<string, unknown>; tight_triangles: number; tight_vertices: number[]; collision_vertices: number[]; collision_steps: number; iterations: number }[];
};

const enabled = (page: Page, testId: string) =>
  page.waitForFunction((id) => !(document.querySelector(`[data-testid="${id}"]`) as HTMLButtonElement).disabled, testId);

async function downloadedReport(page: Page): Promise<Report> {
  return page.evaluate(async () => {
    const href = document.querySelector<HTMLAnchorElement>('[data-testid="download-report"]')!.href;
    return (await fetch(href)).json();
  });
}

const finishedRuns = (page: Page) => page.evaluate(() => Number(document.body.dataset.runs ?? 0));

/** Waits until `count` transfers have finished (done, failed or cancelled). */
const runsFinished = (page: Page, count: number) =>
  page.waitForFunction((n) => Number(document.body.dataset.runs ?? 0) >= n, count, { timeout: 120_000 });

/** Runs a transfer from the Transfer button and returns its report. */
async function transfer(page: Page): Promise<Report> {
  await enabled(page, 'transfer-button');
  const before = await finishedRuns(page);
  // The graded garment is shown before the report, patterns and downloads: the job still runs
  // when it appears (a mutation observer sees the state in the same task).
  await page.evaluate(() => {
    const seen: string[] = [];
    (window as unknown as { gradedStates: string[] }).gradedStates = seen;
    new MutationObserver(() => seen.push(document.body.dataset.state ?? '')).observe(document.body, { attributeFilter: ['data-graded'] });
  });
  await page.click('[data-testid="transfer-button"]');
  await runsFinished(page, before + 1);
  expect(await page.evaluate(() => (window as unknown as { gradedStates: string[] }).gradedStates)).toEqual(['running']);
  expect(await page.locator('[data-testid="error"]').isHidden(), (await page.locator('[data-testid="error"]').textContent()) ?? '').toBe(true);
  expect(await page.evaluate(() => document.body.dataset.state)).toBe('done');
  return downloadedReport(page);
}

/** Resolves once the progress line reports an iteration of at least `n` (seen on each change). */
const progressReaches = (page: Page, n: number) =>
  page.evaluate(
    (n) =>
      new Promise<string>((resolve) => {
        const line = document.querySelector('[data-testid="progress"]')!;
        const observer = new MutationObserver(() => {
          const iteration = /iteration (\d+)/.exec(line.textContent ?? '');
          if (iteration && Number(iteration[1]) >= n) {
            observer.disconnect();
            resolve(line.textContent!);
          }
        });
        observer.observe(line, { childList: true, characterData: true, subtree: true });
      }),
    n,
  );

/** Share of the 3D view's pixels close to an RGB colour (sRGB, 0–255), from the fraction
 * `fromX` of its width to the right edge. */
function share(page: Page, [r, g, b]: [number, number, number], tolerance = 40, fromX = 0): Promise<number> {
  return page.locator('[data-testid="viewport-canvas"]').evaluate(
    (element: HTMLCanvasElement, [r, g, b, tolerance, fromX]) => {
      const probe = document.createElement('canvas');
      probe.width = element.width;
      probe.height = element.height;
      const context = probe.getContext('2d')!;
      context.drawImage(element, 0, 0);
      const left = Math.floor(probe.width * fromX);
      const { data } = context.getImageData(left, 0, probe.width - left, probe.height);
      let hits = 0;
      for (let i = 0; i < data.length; i += 4) {
        if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - g) + Math.abs(data[i + 2] - b) < tolerance) hits++;
      }
      return hits / (data.length / 4);
    },
    [r, g, b, tolerance, fromX] as const,
  );
}

/** Drops files served from public/ on the 3D view, on its left (source) or right (target) half. */
async function drop(page: Page, files: string[], side: 'left' | 'right'): Promise<void> {
  const box = (await page.locator('#viewport').boundingBox())!;
  const x = box.x + box.width * (side === 'left' ? 0.25 : 0.75);
  await page.evaluate(
    async ({ files, x, y }) => {
      const transfer = new DataTransfer();
      for (const path of files) {
        const bytes = await (await fetch(`./${path}`)).arrayBuffer();
        transfer.items.add(new File([bytes], path.split('/').pop()!, { type: 'model/gltf-binary' }));
      }
      const zone = document.getElementById('viewport')!;
      zone.dispatchEvent(new DragEvent('dragover', { dataTransfer: transfer, clientX: x, clientY: y, bubbles: true, cancelable: true }));
      zone.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, clientX: x, clientY: y, bubbles: true, cancelable: true }));
    },
    { files, x, y: box.y + box.height / 2 },
  );
}

describe('the app: parameters, views, comparison, patterns', () => {
  let served: Served;
  let browser: Browser;
  const requests: string[] = [];
  beforeAll(async () => {
    served = await servePreview();
    browser = await launchBrowser();
    browser.context.on('request', (request) => requests.push(request.url()));
    await browser.page.goto(served.url);
    await browser.page.waitForSelector('body[data-ready="true"]', { timeout: 60_000 });
  });
  afterAll(async () => {
    await browser?.close();
    await served?.stop();
  });

  it('is usable with the keyboard: Tab reaches the controls and Enter starts the transfer', async () => {
    const { page } = browser;
    await enabled(page, 'transfer-button');
    await page.locator('body').focus();
    const reached: string[] = [];
    for (let i = 0; i < 40; i++) {
      await page.keyboard.press('Tab');
      reached.push(await page.evaluate(() => (document.activeElement as HTMLElement | null)?.dataset.testid ?? document.activeElement?.id ?? ''));
    }
    for (const id of ['tab-scene', 'viewport-canvas', 'source-input', 'target-select', 'target-input', 'transfer-button', 'param-tight-threshold-cm', 'param-solver', 'param-collision-batch', 'parameters-reset']) {
      expect(reached, `Tab never reached ${id}`).toContain(id);
    }
    // Every reachable control has an accessible name.
    const unnamed = await page.evaluate(() =>
      [...document.querySelectorAll<HTMLElement>('button, input, select, a[href]')]
        .filter((e) => !e.closest('[hidden]'))
        .filter((e) => !(e.getAttribute('aria-label') || (e as HTMLInputElement).labels?.length || e.textContent?.trim()))
        .map((e) => e.id),
    );
    expect(unnamed).toEqual([]);
    // The fat man with the iterative solver and one collision per step: the longest of the
    // demo's transfers, so the screenshot catches it mid-way.
    await page.selectOption('[data-testid="target-select"]', 'fat-man');
    await page.selectOption('[data-testid="param-solver"]', 'cg');
    await page.fill('[data-testid="param-collision-batch"]', '1');
    await enabled(page, 'transfer-button');
    await page.focus('[data-testid="transfer-button"]');
    const midway = progressReaches(page, 6);
    await page.keyboard.press('Enter');
    await midway;
    await page.evaluate(() => (document.getElementById('panel')!.scrollTop = 0));
    // A picture taken while the garment is moving: the progress line names the optimisation
    // or the collision steps both before and after the screenshot (on a busy machine a
    // screenshot can take seconds, so try again until one falls inside).
    const moving = () => page.evaluate(() => document.body.dataset.state === 'running' && /optimisation|collisions/.test(document.querySelector('[data-testid="progress"]')!.textContent ?? ''));
    let [caught, shots] = [false, 0];
    while (!caught && (shots === 0 || (await moving()))) {
      await screenshot(page, 'app-mid-transfer', { docs: 'app-mid-transfer' });
      [caught, shots] = [await moving(), shots + 1];
    }
    // The README's picture must show the job mid-way.
    if (process.env.REGRADE_UPDATE_DOCS === '1') expect(caught).toBe(true);
    await runsFinished(page, 1);
    expect(await page.evaluate(() => document.body.dataset.state)).toBe('done');
    expect((await downloadedReport(page)).options).toMatchObject({ solver: 'cg', collision_batch: 1 });
  });

  it('shows tight regions, collisions and the normal deviation heat map on the result', async () => {
    const { page } = browser;
    const report = await downloadedReport(page);
    const garment = report.garments[0];
    expect(garment.tight_vertices.length).toBeGreaterThan(0);
    const tight: [number, number, number] = [0x0f, 0xa1, 0x96];
    const collision: [number, number, number] = [0xe8, 0x12, 0x7a];
    const before = { tight: await share(page, tight, 60), collision: await share(page, collision, 60) };
    await screenshot(page, 'view-plain');

    await page.check('[data-testid="view-tight"]');
    await page.waitForSelector('body[data-views="tight"]');
    await page.waitForTimeout(100);
    expect(await share(page, tight, 60)).toBeGreaterThan(before.tight + 0.002);
    await screenshot(page, 'view-tight');
    await page.uncheck('[data-testid="view-tight"]');

    await page.check('[data-testid="view-collisions"]');
    await page.waitForTimeout(100);
    if (garment.collision_vertices.length > 0) expect(await share(page, collision, 60)).toBeGreaterThan(before.collision);
    await screenshot(page, 'view-collisions');
    await page.uncheck('[data-testid="view-collisions"]');

    // On the target (the right half of the view) the fabric colour gives way to the heat map.
    const fabric = await share(page, [0x3f, 0x6f, 0xb5], 90, 0.5);
    expect(fabric).toBeGreaterThan(0.01);
    await page.check('[data-testid="view-heat"]');
    await page.waitForTimeout(100);
    expect(await page.locator('[data-testid="legend"]').textContent()).toContain('30°');
    // The scale's 0° end is a blue within the fabric colour's tolerance, so a garment that keeps
    // its design well (most triangles near 0°) keeps part of that share.
    expect(await share(page, [0x3f, 0x6f, 0xb5], 90, 0.5)).toBeLessThan(fabric * 0.8);
    await screenshot(page, 'view-heat');
    await page.uncheck('[data-testid="view-heat"]');
    await page.waitForTimeout(100);
    expect(await share(page, [0x3f, 0x6f, 0xb5], 90, 0.5)).toBeGreaterThan(fabric * 0.9);
  });

  it('shows the target dressed by proportional scaling, skinning and Regrade side by side, with their metrics', async () => {
    const { page } = browser;
    // The job measured the baselines beside the result and returned their positions: the
    // comparison is ready as soon as the transfer is done, with no second job.
    expect(await page.evaluate(() => [document.body.dataset.state, document.body.dataset.comparison])).toEqual(['done', 'ready']);
    await page.click('[data-testid="tab-comparison"]');
    await page.waitForSelector('body[data-view="comparison"]');
    const garment = (await downloadedReport(page)).garments[0].name;
    const checksums = await page.evaluate(
      (name) => ['proportional', 'skinning', 'target'].map((stage) => window.regrade.garmentChecksum(name, stage)),
      garment,
    );
    expect(checksums.every((c) => c !== null)).toBe(true);
    expect(new Set(checksums).size).toBe(3); // three different garments
    const captions = page.locator('[data-testid="captions"] .caption:not([hidden])');
    expect(await captions.count()).toBe(3);
    const texts = await captions.allTextContents();
    expect(texts[0]).toMatch(/Proportional scaling.*\d+\.\d° normal dev.*inside/);
    expect(texts[1]).toMatch(/Skinning.*\d+\.\d° normal dev/);
    expect(texts[2]).toMatch(/Regrade.*0 inside/);
    // The metrics table: a row per method, its columns the report's numbers (folds included).
    const report = await downloadedReport(page);
    const rows = await page.locator('[data-testid="metrics"] tbody tr').evaluateAll((trs) => trs.map((tr) => Array.from(tr.children, (td) => td.textContent ?? '')));
    expect(rows[0]).toEqual([`${garment} · Regrade`, report.garments[0].normal_deviation_deg.mean.toFixed(2), String(report.garments[0].penetrating_vertices), String(report.garments[0].folded_edges)]);
    expect(rows.length).toBe(1 + Object.keys(report.garments[0].baselines).length);
    expect(rows.every((r) => r.length === 4 && /^\d+$/.test(r[3]))).toBe(true);
    const xs = await captions.evaluateAll((elements) => elements.map((e) => e.getBoundingClientRect().left));
    expect(xs[0]).toBeLessThan(xs[1]);
    expect(xs[1]).toBeLessThan(xs[2]);
    await screenshot(page, 'comparison');
    await page.check('[data-testid="view-heat"]');
    await page.waitForTimeout(100);
    await page.evaluate(() => (document.getElementById('panel')!.scrollTop = document.getElementById('results')!.offsetTop - 40));
    await screenshot(page, 'comparison-heat', { docs: 'app-comparison' });
    await page.uncheck('[data-testid="view-heat"]');
  });

  it('shows the graded patterns over the source panels', async () => {
    const { page } = browser;
    await page.click('[data-testid="tab-patterns"]');
    await page.waitForSelector('[data-testid="patterns-view"]:not([hidden]) svg');
    const counts = await page.locator('[data-testid="patterns-view"] svg').evaluate((svg) => ({
      panels: svg.querySelectorAll('g[data-panel]').length,
      source: svg.querySelectorAll('path.source-line').length,
      graded: svg.querySelectorAll('path.sewing-line').length,
      width: svg.getBoundingClientRect().width,
    }));
    expect(counts.panels).toBeGreaterThan(0);
    expect(counts.source).toBe(counts.panels);
    expect(counts.graded).toBe(counts.panels);
    expect(counts.width).toBeGreaterThan(300);
    expect(await page.locator('#viewport').isHidden()).toBe(true);
    await screenshot(page, 'patterns');
    // The arrow keys move between the tabs.
    await page.focus('[data-testid="tab-patterns"]');
    await page.keyboard.press('ArrowLeft');
    await page.waitForSelector('body[data-view="comparison"]');
    await page.keyboard.press('ArrowLeft');
    await page.waitForSelector('body[data-view="scene"]');
    expect(await page.evaluate(() => document.activeElement?.id)).toBe('tab-scene');
    await page.click('[data-testid="parameters-reset"]');
  });

  it('dresses several targets at once over two workers and shows them side by side with their figures', async () => {
    const { page } = browser;
    await page.click('#many summary');
    await page.check('[data-testid="many-girl"]');
    await page.check('[data-testid="many-short-stocky-woman"]');
    await enabled(page, 'many-button');
    await page.click('[data-testid="many-button"]');
    await page.waitForSelector('body[data-many="done"]', { timeout: 180_000 });
    await page.waitForSelector('body[data-view="many"]');
    expect(await page.locator('[data-testid="many-progress"]').textContent()).toBe('2 of 2 dressed.');
    const captions = page.locator('[data-testid="captions"] .caption:not([hidden])');
    expect(await captions.count()).toBe(2);
    const texts = await captions.allTextContents();
    expect(texts[0]).toMatch(/^Girl.*\d+\.\d° normal dev\. · 0 inside · 0 crossing · \d+\.\d s$/);
    expect(texts[1]).toMatch(/^Short stocky woman.*\d+\.\d° normal dev\. · 0 inside · 0 crossing/);
    const garment = (await page.locator('[data-testid="mesh-summary"] tbody tr').nth(1).getAttribute('data-mesh'))!;
    const checksums = await page.evaluate((name) => ['many-girl', 'many-short-stocky-woman'].map((stage) => window.regrade.garmentChecksum(name, stage)), garment);
    expect(checksums.every((c) => c !== null)).toBe(true);
    expect(checksums[0]).not.toBe(checksums[1]);
    await screenshot(page, 'many-targets', { docs: 'app-many-targets' });
    await page.click('[data-testid="tab-scene"]');
    await page.waitForSelector('body[data-view="scene"]');
    await page.click('#many summary');
  });

  it('takes a source body with a garment and a target by drag and drop', async () => {
    const { page } = browser;
    await drop(page, ['characters/woman.glb', 'baselines/woman/helper-skirt.glb'], 'left');
    await page.waitForFunction(() => document.querySelector('[data-testid="source-name"]')!.textContent === 'woman.glb + helper-skirt.glb');
    const rows = await page.locator('[data-testid="mesh-summary"] tbody tr').allTextContents();
    expect(rows).toEqual(['bodybody26756', 'helper-skirtgarment 11368']);
    await drop(page, ['characters/girl.glb'], 'right');
    const girl = manifest().characters.find((c: { id: string }) => c.id === 'girl');
    await page.waitForFunction(
      (height) => document.querySelector('[data-testid="target-measures"]')!.textContent!.includes(`height ${height} cm`),
      (girl.height * 100).toFixed(1),
    );
    expect(await page.locator('[data-testid="error"]').isHidden()).toBe(true);
    await screenshot(page, 'drop-loaded');
    // A garment dropped on the target side is refused with a readable message.
    await drop(page, ['baselines/woman/helper-skirt.glb'], 'right');
    await page.waitForSelector('[data-testid="error"]:not([hidden])');
    expect(await page.locator('[data-testid="error"]').textContent()).toMatch(/helper-skirt\.glb: no skinned body/);
  });

  it('explains every parameter and passes them to the job: solver and tight threshold change the result', async () => {
    const { page } = browser;
    for (const id of ['param-tight-threshold-cm', 'param-alpha-loose', 'param-alpha-strong', 'param-beta', 'param-solver', 'param-collision-batch', 'param-collision-steps']) {
      await page.focus(`[data-testid="${id}"]`);
      const tip = page.locator(`#${id}-tip`);
      expect((await tip.textContent())!.length).toBeGreaterThan(40);
      await page.waitForFunction((tipId) => getComputedStyle(document.getElementById(tipId)!).visibility === 'visible', `${id}-tip`);
    }
    await page.focus('[data-testid="param-beta"]');
    await screenshot(page, 'parameters-tooltip');
    // A bad value is refused with a readable message and starts nothing.
    await page.fill('[data-testid="param-beta"]', '');
    await page.click('[data-testid="transfer-button"]');
    await page.waitForSelector('[data-testid="error"]:not([hidden])');
    expect(await page.locator('[data-testid="error"]').textContent()).toMatch(/Fit weight β: enter a number/);
    await page.click('[data-testid="parameters-reset"]');

    await page.selectOption('[data-testid="param-solver"]', 'cg');
    await page.selectOption('[data-testid="param-tight-threshold-cm"]', 'fixed');
    await page.fill('[data-testid="param-tight-threshold-cm-value"]', '0.5');
    const narrow = await transfer(page);
    await page.selectOption('[data-testid="param-solver"]', 'cholesky');
    await page.fill('[data-testid="param-tight-threshold-cm-value"]', '3');
    const wide = await transfer(page);
    expect(narrow.options.solver).toBe('cg');
    expect(wide.options.solver).toBe('cholesky');
    expect([narrow.options.tight_threshold_cm, wide.options.tight_threshold_cm]).toEqual([0.5, 3]);
    expect(narrow.garments[0].penetrating_vertices).toBe(0);
    expect(wide.garments[0].penetrating_vertices).toBe(0);
    expect(wide.garments[0].tight_triangles).toBeGreaterThan(narrow.garments[0].tight_triangles);
    // The paper's procedure: the preset reaches the job (pinned collisions, each step to
    // convergence), the result is outside the body too, in no fewer iterations than the default.
    await page.selectOption('[data-testid="param-collision-steps"]', 'paper');
    const paper = await transfer(page);
    expect(paper.options).toMatchObject({ preset: 'paper', collision_method: 'pin', collision_batch_band_cm: 0, collision_step_iterations: 0, tight_threshold_cm: 3 });
    expect(wide.options).toMatchObject({ preset: 'default', collision_method: 'contact' });
    expect(paper.garments[0].penetrating_vertices).toBe(0);
    expect(paper.garments[0].iterations).toBeGreaterThanOrEqual(wide.garments[0].iterations);
    await page.selectOption('[data-testid="param-collision-steps"]', 'default');
    // The summary is the result on screen: the paper preset's, the last run.
    const summary = await page.locator('[data-testid="result-summary"]').textContent();
    expect(summary).toContain(`${paper.garments[0].iterations} iterations, ${paper.garments[0].tight_triangles} tight triangles`);
    expect(summary).toMatch(/Bones matched by name: \d+ source and \d+ target joints/);
    await page.click('[data-testid="parameters-reset"]');
    expect(await page.locator('[data-testid="param-tight-threshold-cm"]').inputValue()).toBe('auto');
  });

  it('works offline once loaded, and never fetched beyond its own origin', async () => {
    const { page, context, errors } = browser;
    // Everything is loaded and kept by the offline cache (and the worker idle) before the network goes.
    await page.waitForSelector('body[data-offline="ready"]', { timeout: 30_000 });
    await page.waitForSelector('body[data-comparison="ready"]', { timeout: 60_000 });
    await context.setOffline(true);
    try {
      const errorsBefore = errors.length;
      expect(await page.evaluate(() => fetch('./manifest.json?offline-probe').then(() => 'online', () => 'offline'))).toBe('offline');
      // The probe's own failed request is the one error expected here.
      expect(errors.splice(errorsBefore).every((e) => /ERR_FAILED|ERR_INTERNET_DISCONNECTED/.test(e))).toBe(true);
      // A target never opened before comes from the offline cache.
      const target = manifest().characters.find((c: { id: string }) => c.id === 'pregnant-woman');
      await page.selectOption('[data-testid="target-select"]', target.id);
      await page.waitForFunction(
        (height) => document.querySelector('[data-testid="target-measures"]')!.textContent!.includes(`height ${height} cm`),
        (target.height * 100).toFixed(1),
      );
      // Cancelling terminates the worker; the next job's fresh worker loads from the cache.
      await enabled(page, 'transfer-button');
      const before = await finishedRuns(page);
      // Start and cancel in one go: the job is with the worker when Cancel terminates it.
      await page.evaluate(() => {
        document.querySelector<HTMLButtonElement>('[data-testid="transfer-button"]')!.click();
        document.querySelector<HTMLButtonElement>('[data-testid="cancel-button"]')!.click();
      });
      await runsFinished(page, before + 1);
      expect(await page.evaluate(() => document.body.dataset.state)).toBe('cancelled');
      const report = await transfer(page);
      expect(report.garments[0].penetrating_vertices).toBe(0);
      await page.waitForSelector('body[data-comparison="ready"]', { timeout: 60_000 });
      await screenshot(page, 'offline-transfer');
    } finally {
      await context.setOffline(false);
    }
    const origin = new URL(served.url).origin;
    const foreign = requests.filter((url) => !url.startsWith(`${origin}/`) && !url.startsWith('blob:') && !url.startsWith('data:'));
    expect(requests.length).toBeGreaterThan(5);
    expect(foreign).toEqual([]);
    expect(errors).toEqual([]);
  });
});

describe('the app on tablets', () => {
  let served: Served;
  beforeAll(async () => {
    served = await servePreview();
  });
  afterAll(async () => {
    await served?.stop();
  });

  for (const [name, viewport] of [
    ['landscape', { width: 1024, height: 768 }],
    ['portrait', { width: 768, height: 1024 }],
  ] as const) {
    it(`lays out every control visibly at ${viewport.width}×${viewport.height} with touch (${name})`, async () => {
      const browser = await launchBrowser(viewport, { touch: true });
      try {
        const { page } = browser;
        await page.goto(served.url);
        await page.waitForSelector('body[data-ready="true"]', { timeout: 60_000 });
        // No horizontal scrolling; the 3D view and the panel do not overlap.
        const layout = await page.evaluate(() => {
          const rect = (id: string) => document.getElementById(id)!.getBoundingClientRect();
          const [view, panel] = [rect('stage-area'), rect('panel')];
          const overlap = Math.max(0, Math.min(view.right, panel.right) - Math.max(view.left, panel.left)) * Math.max(0, Math.min(view.bottom, panel.bottom) - Math.max(view.top, panel.top));
          return { scrollWidth: document.documentElement.scrollWidth, width: innerWidth, overlap, view: view.height * view.width, panelWidth: panel.width };
        });
        expect(layout.scrollWidth).toBeLessThanOrEqual(layout.width);
        expect(layout.overlap).toBe(0);
        expect(layout.view).toBeGreaterThan(0.3 * viewport.width * viewport.height);
        expect(layout.panelWidth).toBeGreaterThan(300);
        // Each control, once scrolled to, is on screen and not covered by anything.
        for (const id of ['tab-scene', 'view-heat', 'source-input', 'target-select', 'transfer-button', 'cancel-button', 'param-solver', 'parameters-reset']) {
          const control = page.locator(`[data-testid="${id}"]`);
          await control.scrollIntoViewIfNeeded();
          const visible = await control.evaluate((element) => {
            const r = element.getBoundingClientRect();
            const hit = document.elementFromPoint(r.left + r.width / 2, r.top + r.height / 2);
            const onScreen = r.top >= 0 && r.left >= 0 && r.bottom <= innerHeight && r.right <= innerWidth;
            return onScreen && !!hit && (hit === element || element.contains(hit) || (element as HTMLInputElement).labels?.[0]?.contains(hit) === true);
          });
          expect(visible, `${id} is hidden or covered`).toBe(true);
        }
        await page.locator('[data-testid="transfer-button"]').scrollIntoViewIfNeeded();
        await screenshot(page, `tablet-${name}`);
        await page.selectOption('[data-testid="target-select"]', 'fat-man');
        await page.selectOption('[data-testid="param-solver"]', 'cg'); // a longer job, to cancel
        await enabled(page, 'transfer-button');
        await page.tap('[data-testid="transfer-button"]');
        await page.tap('[data-testid="cancel-button"]');
        await page.waitForSelector('body[data-state="cancelled"]');
        expect(browser.errors).toEqual([]);
      } finally {
        await browser.close();
      }
    });
  }
});
