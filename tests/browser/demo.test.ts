// The app in a real browser (Debian's Chromium through playwright-core) against the built
// app served on localhost: the demo loads, a transfer runs in the worker with the garment
// updating on screen, the downloads are valid, errors are recoverable, cancel works.
import { readFileSync } from 'node:fs';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchBrowser, screenshot, servePreview, type Browser, type Served } from '../support/browser';
import { parseGlb } from '../support/glb';
import { manifest, publicFile } from '../support/wasm';
import validator from 'gltf-validator';

type Log = { text: string; checksum: number | null }[];

describe('the app in Chromium', () => {
  let served: Served;
  let browser: Browser;
  beforeAll(async () => {
    served = await servePreview();
    browser = await launchBrowser();
    await browser.page.goto(served.url);
    await browser.page.waitForSelector('body[data-ready="true"]', { timeout: 60_000 });
  });
  afterAll(async () => {
    await browser?.close();
    await served?.stop();
  });

  it('opens on the demo: the source with its garment and the measures computed by the wasm worker', async () => {
    const { page, errors } = browser;
    const source = manifest().characters.find((c: { source?: boolean }) => c.source);
    const glb = parseGlb(publicFile(source.file));
    const bodyTriangles = glb.json.accessors[glb.json.meshes![0].primitives[0].indices!].count / 3;
    const rows = await page.locator('[data-testid="mesh-summary"] tbody tr').allTextContents();
    expect(rows[0]).toContain('body');
    expect(rows[0]).toContain(String(bodyTriangles));
    expect(rows.length).toBeGreaterThan(1); // a garment beside the body
    expect(await page.locator('[data-testid="target-select"] option').count()).toBeGreaterThanOrEqual(manifest().characters.length - 1);
    expect(await page.locator('[data-testid="error"]').isHidden()).toBe(true);
    // The target's measurements are its own (a regression: 'man.glb' once matched 'woman.glb').
    const targetId = await page.locator('[data-testid="target-select"]').inputValue();
    const target = manifest().characters.find((c: { id: string }) => c.id === targetId);
    expect(await page.locator('#target-measures').textContent()).toContain(`height ${(target.height * 100).toFixed(1)} cm`);
    // The demo garment is the manifest's (the dress), picked in the garment list.
    const demo = manifest().garments.find((g: { demo?: boolean }) => g.demo);
    expect(await page.locator('[data-testid="garment-select"]').inputValue()).toBe(demo.id);
    expect(rows[1]).toContain(demo.layers[0]);
    // Before any transfer the page says how the bones will be matched (same rig: by name).
    await page.waitForSelector('[data-testid="bone-match"][data-state="ok"]');
    expect(await page.locator('[data-testid="bone-match"]').textContent()).toMatch(/^Bones: \d+ matched by name/);
    await screenshot(page, 'demo-loaded');
    // three.js drew the characters: enough skin-coloured pixels on the canvas.
    const skinShare = await page.locator('[data-testid="viewport-canvas"]').evaluate((element: HTMLCanvasElement) => {
      const probe = document.createElement('canvas');
      probe.width = element.width;
      probe.height = element.height;
      const context = probe.getContext('2d')!;
      context.drawImage(element, 0, 0);
      const { data } = context.getImageData(0, 0, probe.width, probe.height);
      // Background and grid are grey-blue (blue ≥ red); skin is warm (red well above blue).
      let skin = 0;
      for (let i = 0; i < data.length; i += 4) if (data[i] - data[i + 2] > 25 && data[i + 1] > data[i + 2]) skin++;
      return skin / (data.length / 4);
    });
    expect(skinShare).toBeGreaterThan(0.02);
    expect(errors).toEqual([]);
  });

  it('runs the demo transfer with live updates and offers valid downloads', async () => {
    const { page, errors } = browser;
    const garmentName = (await page.locator('[data-testid="mesh-summary"] tbody tr').nth(1).getAttribute('data-mesh'))!;
    await page.evaluate((name) => {
      const log: Log = [];
      window.progressLog = log;
      const target = document.querySelector('[data-testid="progress"]')!;
      const api = window.regrade;
      new MutationObserver(() => log.push({ text: target.textContent ?? '', checksum: api.garmentChecksum(name) })).observe(target, {
        childList: true,
        characterData: true,
        subtree: true,
      });
    }, garmentName);
    await page.click('[data-testid="transfer-button"]');
    await page.waitForSelector('body[data-state="running"]');
    await screenshot(page, 'transfer-running');
    await page.waitForSelector('body[data-state="done"]', { timeout: 120_000 });
    await screenshot(page, 'transfer-done');
    const log = (await page.evaluate(() => window.progressLog)) as Log;
    const withIteration = log.filter((l) => /iteration \d+/.test(l.text));
    expect(withIteration.length).toBeGreaterThanOrEqual(3);
    const checksums = new Set(withIteration.map((l) => l.checksum).filter((c) => c !== null));
    expect(checksums.size).toBeGreaterThanOrEqual(2); // the garment moved on screen between updates

    const fetchDownload = (testId: string) =>
      page.evaluate(async (id) => {
        const href = document.querySelector<HTMLAnchorElement>(`[data-testid="${id}"]`)?.getAttribute('href');
        if (!href) return null;
        return [...new Uint8Array(await (await fetch(href)).arrayBuffer())];
      }, testId);
    const glb = new Uint8Array((await fetchDownload('download-glb'))!);
    const validation = await validator.validateBytes(glb);
    expect(validation.issues.numErrors, JSON.stringify(validation.issues.messages.slice(0, 5))).toBe(0);
    const report = JSON.parse(new TextDecoder().decode(new Uint8Array((await fetchDownload('download-report'))!)));
    for (const g of report.garments) expect(g.penetrating_vertices).toBe(0);
    if (report.garments.some((g: { patterns?: unknown }) => g.patterns)) {
      const svg = new TextDecoder().decode(new Uint8Array((await fetchDownload('download-svg'))!));
      expect(svg).toMatch(/<svg[^>]+width="[\d.]+mm"/);
      expect(svg).toContain('class="sewing-line"');
    }
    expect(await page.locator('[data-testid="metrics"] tbody tr').count()).toBeGreaterThanOrEqual(2);
    expect(errors).toEqual([]);
  });

  it('shows a readable error for a corrupt file and keeps working', async () => {
    const { page } = browser;
    // A real character cut short, as an interrupted download leaves it.
    const truncated = Buffer.from(publicFile('characters/man.glb').subarray(0, 4096));
    await page.setInputFiles('[data-testid="source-input"]', { name: 'broken.glb', mimeType: 'model/gltf-binary', buffer: truncated });
    await page.waitForSelector('[data-testid="error"]:not([hidden])');
    expect(await page.locator('[data-testid="error"]').textContent()).toMatch(/broken\.glb: .*truncated.*\[bad_gltf\]/);
    await screenshot(page, 'error-corrupt-file');
    // The previous source is still loaded: a new target and a transfer still work.
    await page.selectOption('[data-testid="target-select"]', 'girl');
    await page.waitForFunction(() => !(document.querySelector('[data-testid="transfer-button"]') as HTMLButtonElement).disabled);
    await page.click('[data-testid="transfer-button"]');
    await page.waitForSelector('body[data-state="done"]', { timeout: 120_000 });
  });

  it('says before a transfer that the bones of a target do not match, and recovers with the next target', async () => {
    const { page } = browser;
    const odd = readFileSync(new URL('../fixtures/bad/no-common-bones.glb', import.meta.url));
    await page.setInputFiles('[data-testid="target-input"]', { name: 'no-common-bones.glb', mimeType: 'model/gltf-binary', buffer: odd });
    await page.waitForSelector('[data-testid="bone-match"][data-state="error"]');
    expect(await page.locator('[data-testid="bone-match"]').textContent()).toMatch(/essential humanoid bones .*\[skeleton_mismatch\]/);
    // Nothing to run until a matching target is open.
    expect(await page.locator('[data-testid="transfer-button"]').isDisabled()).toBe(true);
    await screenshot(page, 'bones-do-not-match');
    await page.selectOption('[data-testid="target-select"]', 'girl');
    await page.waitForSelector('[data-testid="bone-match"][data-state="ok"]');
  });

  it('dresses the source in another shipped garment from the list', async () => {
    const { page } = browser;
    const skirt = manifest().garments.find((g: { id: string }) => g.id === 'a-line-skirt');
    await page.selectOption('[data-testid="garment-select"]', skirt.id);
    await page.waitForFunction((name) => document.querySelector('[data-testid="mesh-summary"] tbody tr:nth-child(2)')?.getAttribute('data-mesh') === name, skirt.layers[0]);
    const rows = await page.locator('[data-testid="mesh-summary"] tbody tr').allTextContents();
    expect(rows).toHaveLength(2);
    expect(rows[1]).toContain(String(skirt.triangles));
  });

  it('waits for a picked target to load before it transfers, so the job runs on that target', async () => {
    const { page } = browser;
    // Pick the target and press Transfer in one task, before its file has loaded: the
    // button is already disabled, so nothing runs on the previous target (the girl).
    const ranAtOnce = await page.evaluate(() => {
      const select = document.querySelector<HTMLSelectElement>('[data-testid="target-select"]')!;
      select.value = 'tall-thin-woman';
      select.dispatchEvent(new Event('change'));
      const button = document.querySelector<HTMLButtonElement>('[data-testid="transfer-button"]')!;
      button.click();
      return { disabled: button.disabled, state: document.body.dataset.state ?? '' };
    });
    expect(ranAtOnce.disabled).toBe(true);
    expect(ranAtOnce.state).not.toBe('running');
    await page.waitForFunction(() => !(document.querySelector('[data-testid="transfer-button"]') as HTMLButtonElement).disabled);
    await page.click('[data-testid="transfer-button"]');
    await page.waitForSelector('body[data-state="done"]', { timeout: 120_000 });
    const bytes = await page.evaluate(async () => {
      const href = document.querySelector<HTMLAnchorElement>('[data-testid="download-glb"]')!.getAttribute('href')!;
      return [...new Uint8Array(await (await fetch(href)).arrayBuffer())];
    });
    const { json } = parseGlb(new Uint8Array(bytes));
    const top = Math.max(...(json.meshes ?? []).flatMap((m) => m.primitives.map((p) => json.accessors[p.attributes.POSITION].max![1])));
    // The A-line skirt's waistband is at the tall woman's waist (1.16 m), far above the girl's (0.75 m).
    expect(top).toBeGreaterThan(1.05);
  });

  it('cancels a running transfer and runs the next one', async () => {
    const { page } = browser;
    await page.selectOption('[data-testid="target-select"]', 'fat-man');
    await page.waitForFunction(() => !(document.querySelector('[data-testid="transfer-button"]') as HTMLButtonElement).disabled);
    await page.click('[data-testid="transfer-button"]');
    await page.waitForSelector('body[data-state="running"]');
    // Cancel while it runs; if the button never becomes clickable, say what the app shows.
    await page.click('[data-testid="cancel-button"]', { timeout: 60_000 }).catch(async (error: Error) => {
      const shown = await page.evaluate(() => ({
        state: document.body.dataset.state,
        progress: document.querySelector('[data-testid="progress"]')?.textContent,
        error: document.querySelector('[data-testid="error"]')?.textContent,
      }));
      throw new Error(`${error.message}\nthe app shows ${JSON.stringify(shown)}`);
    });
    await page.waitForSelector('body[data-state="cancelled"]');
    expect(await page.locator('[data-testid="progress"]').textContent()).toContain('Cancelled');
    await page.click('[data-testid="transfer-button"]');
    await page.waitForSelector('body[data-state="done"]', { timeout: 120_000 });
  });
});
