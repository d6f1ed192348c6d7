// The first vertical slice in a real browser: the built app loads the shipped source
// character, the wasm core in the worker measures it, the page lists the numbers and
// three.js draws the body.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchBrowser, screenshot, servePreview, type Browser, type Served } from '../support/browser';
import { parseGlb } from '../support/glb';
import { manifest, publicFile } from '../support/wasm';

describe('the app in Chromium', () => {
  let served: Served;
  let browser: Browser;
  beforeAll(async () => {
    served = await servePreview();
    browser = await launchBrowser();
  });
  afterAll(async () => {
    await browser?.close();
    await served?.stop();
  });

  it('shows the demo character with the measures computed by the wasm worker', async () => {
    const { page, errors } = browser;
    await page.goto(served.url);
    await page.waitForSelector('body[data-ready="true"]', { timeout: 60_000 });
    const source = manifest().characters.find((c: { source?: boolean }) => c.source) ?? manifest().characters[0];
    const glb = parseGlb(publicFile(source.file));
    const triangles = glb.json.meshes!.map((m) => m.primitives.reduce((n, p) => n + glb.json.accessors[p.indices!].count / 3, 0));
    const rows = await page.locator('[data-testid="mesh-summary"] tbody tr').allTextContents();
    expect(rows).toHaveLength(triangles.length);
    for (const [i, count] of triangles.entries()) expect(rows[i]).toContain(String(count));
    await expect(page.locator('[data-testid="error"]').isHidden()).resolves.toBe(true);
    expect(errors).toEqual([]);

    // three.js drew the body: enough skin-coloured pixels on the canvas.
    const shot = await screenshot(page, 'demo-loaded');
    const canvas = page.locator('[data-testid="viewport-canvas"]');
    const pixels = await canvas.evaluate((element: HTMLCanvasElement) => {
      const probe = document.createElement('canvas');
      probe.width = element.width;
      probe.height = element.height;
      const context = probe.getContext('2d')!;
      context.drawImage(element, 0, 0);
      const { data } = context.getImageData(0, 0, probe.width, probe.height);
      // The background and the floor grid are grey-blue (blue ≥ red); the skin material is
      // warm (red well above blue) under every light.
      let body = 0;
      for (let i = 0; i < data.length; i += 4) if (data[i] - data[i + 2] > 25) body++;
      return body / (data.length / 4);
    });
    expect(shot.byteLength).toBeGreaterThan(1000);
    // The figure covers a real part of the view (a few percent at least), not a blank frame.
    expect(pixels).toBeGreaterThan(0.02);
  });
});
