// The embedding example: a page that uses only the public API (web/lib) to dress a body.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchBrowser, screenshot, servePreview, type Browser, type Served } from '../support/browser';

describe('the fitting-room example in Chromium', () => {
  let served: Served;
  let browser: Browser;
  beforeAll(async () => {
    served = await servePreview();
    browser = await launchBrowser({ width: 900, height: 700 });
  });
  afterAll(async () => {
    await browser?.close();
    await served?.stop();
  });

  it('fits the garment on the chosen size, then on another', async () => {
    const { page, errors } = browser;
    await page.goto(`${served.url}examples/fitting-room.html`);
    await page.waitForSelector('body[data-state="fitted"]', { timeout: 90_000 });
    expect(await page.locator('[data-testid="fitting-status"]').textContent()).toContain('fitted');
    await screenshot(page, 'fitting-room-man');
    await page.selectOption('[data-testid="size-select"]', 'girl');
    await page.waitForSelector('body[data-state="fitting"]');
    await page.waitForSelector('body[data-state="fitted"]', { timeout: 90_000 });
    expect(await page.locator('[data-testid="fitting-status"]').textContent()).toMatch(/Girl.*fitted/);
    await screenshot(page, 'fitting-room-girl');
    expect(errors).toEqual([]);
  });
});
