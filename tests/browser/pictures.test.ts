// The page of `npm run pictures` (web/tools/pictures.ts) in Chromium: characters come out
// to scale, and SVG patterns at their true size in mm, whole or cropped to one panel.
// Small sheets only: the whole command is a developer tool, not part of the tests.
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { serve } from '../../scripts/pictures.mjs';
import type { Sheet } from '../../web/tools/pictures';
import { launchBrowser, type Browser } from '../support/browser';
import { manifest } from '../support/wasm';

interface Box {
  left: number;
  right: number;
  top: number;
  bottom: number;
}

/**
 * Renders a sheet in the page and returns the boxes of the runs of columns holding pixels
 * that `kind` selects ('skin': reddish, R − B > 25; 'ink': dark), left to right.
 */
async function render(browser: Browser, sheet: Sheet, kind: 'skin' | 'ink'): Promise<{ width: number; boxes: Box[] }> {
  return browser.page.evaluate(
    async ({ sheet, kind }) => {
      const image = new Image();
      image.src = await window.pictures.render(sheet);
      await image.decode();
      const canvas = document.createElement('canvas');
      canvas.width = image.width;
      canvas.height = image.height;
      const context = canvas.getContext('2d')!;
      context.drawImage(image, 0, 0);
      const { data, width, height } = context.getImageData(0, 0, image.width, image.height);
      const selected = (x: number, y: number) => {
        const i = 4 * (y * width + x);
        return kind === 'skin' ? data[i] - data[i + 2] > 25 : data[i] + data[i + 1] + data[i + 2] < 150;
      };
      const boxes: { left: number; right: number; top: number; bottom: number }[] = [];
      let box: (typeof boxes)[number] | null = null;
      // Title and captions are ink too: only look below the title band.
      for (let x = 0; x < width; x++) {
        let top = -1;
        let bottom = -1;
        for (let y = 60; y < height; y++) {
          if (!selected(x, y)) continue;
          if (top < 0) top = y;
          bottom = y;
        }
        if (top < 0) {
          box = null;
          continue;
        }
        if (!box) boxes.push((box = { left: x, right: x, top, bottom }));
        box.right = x;
        box.top = Math.min(box.top, top);
        box.bottom = Math.max(box.bottom, bottom);
      }
      return { width, boxes };
    },
    { sheet, kind },
  );
}

describe('the pictures page in Chromium', () => {
  const out = mkdtempSync(join(tmpdir(), 'regrade-pictures-test-'));
  let server: { url: string; close(): Promise<void> };
  let browser: Browser;
  beforeAll(async () => {
    server = await serve(out);
    browser = await launchBrowser();
    await browser.page.goto(`${server.url}pictures.html`);
    await browser.page.waitForFunction(() => 'pictures' in window, null, { timeout: 60_000 });
  });
  afterAll(async () => {
    await browser?.close();
    await server?.close();
    rmSync(out, { recursive: true, force: true });
  });

  it('draws characters side by side to scale', async () => {
    const characters = ['girl', 'woman', 'tall-thin-woman'].map((id) => manifest().characters.find((c: { id: string }) => c.id === id));
    const pixelsPerMetre = 120;
    const sheet: Sheet = {
      kind: 'scene',
      title: 'test',
      pixelsPerMetre,
      rows: [characters.map((c: { file: string }) => ({ models: [`/${c.file}`], views: ['front'] }))],
    };
    const { boxes } = await render(browser, sheet, 'skin');
    expect(boxes).toHaveLength(characters.length);
    boxes.forEach((box, i) => {
      // The camera looks 8° down: heights shrink by cos 8° alike, the toes reach a little lower.
      const metres = (box.bottom - box.top) / pixelsPerMetre / Math.cos((8 * Math.PI) / 180);
      expect(Math.abs(metres - characters[i].height)).toBeLessThan(0.015);
    });
    expect(browser.errors).toEqual([]);
  });

  it('draws SVG patterns at true scale, whole or cropped to one panel', async () => {
    // A 100 × 50 mm sheet with one 80 × 30 mm black panel.
    writeFileSync(
      join(out, 'sheet.svg'),
      '<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" viewBox="0 0 100 50">' +
        '<g data-panel="dress: panel"><rect x="10" y="10" width="80" height="30" fill="#000"/></g></svg>',
    );
    const sheet: Sheet = {
      kind: 'patterns',
      title: '',
      views: [
        { svg: '/out/sheet.svg', label: [], pixelsPerMillimetre: 2 },
        { svg: '/out/sheet.svg', label: [], pixelsPerMillimetre: 3, panel: 'dress: panel' },
      ],
    };
    const { boxes } = await render(browser, sheet, 'ink');
    expect(boxes).toHaveLength(2);
    // 80 × 30 mm at 2 px/mm, then at 3 px/mm.
    const expected = [
      [160, 60],
      [240, 90],
    ];
    boxes.forEach((box, i) => {
      expect(Math.abs(box.right - box.left + 1 - expected[i][0])).toBeLessThanOrEqual(1);
      expect(Math.abs(box.bottom - box.top + 1 - expected[i][1])).toBeLessThanOrEqual(1);
    });
    expect(browser.errors).toEqual([]);
  });
});
