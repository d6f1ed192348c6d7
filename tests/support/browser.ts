// Browser-test support: serves the built app (dist/) with `vite preview` on a free
// localhost port and drives Debian's Chromium through playwright-core.
import { spawn, type ChildProcess } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium, type BrowserContext, type Page } from 'playwright-core';
import { repoRoot } from './wasm';

export const artifactsDir = join(repoRoot, 'tests', 'artifacts');
export const chromiumPath = '/usr/bin/chromium';
const chromiumFlags = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const server = createServer();
    server.unref();
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address() as { port: number };
      server.close(() => resolve(port));
    });
  });
}

export interface Served {
  url: string;
  stop(): Promise<void>;
}

/** Serves dist/ with `vite preview`; resolves once it answers. */
export async function servePreview(): Promise<Served> {
  if (!existsSync(join(repoRoot, 'dist', 'index.html'))) throw new Error('dist/ is missing: run `npx vite build` first');
  const port = await freePort();
  const child: ChildProcess = spawn(
    process.execPath,
    [join(repoRoot, 'node_modules', 'vite', 'bin', 'vite.js'), 'preview', '--port', String(port), '--strictPort', '--host', '127.0.0.1'],
    { cwd: repoRoot, stdio: ['ignore', 'pipe', 'pipe'] },
  );
  const url = `http://127.0.0.1:${port}/`;
  const deadline = Date.now() + 30_000;
  for (;;) {
    if (child.exitCode !== null) throw new Error(`vite preview exited with ${child.exitCode}`);
    try {
      if ((await fetch(url)).ok) break;
    } catch {
      // not listening yet
    }
    if (Date.now() > deadline) throw new Error('vite preview did not start within 30 s');
    await new Promise((r) => setTimeout(r, 200));
  }
  return {
    url,
    stop: () =>
      new Promise((resolve) => {
        if (child.exitCode !== null) return resolve();
        child.once('exit', () => resolve());
        child.kill('SIGTERM');
      }),
  };
}

export interface Browser {
  context: BrowserContext;
  page: Page;
  /** Console errors and page errors seen so far. */
  errors: string[];
  close(): Promise<void>;
}

/** Launches Chromium with a fresh profile directory and opens one page; `touch` emulates
 * a tablet (touch events, mobile viewport meta). */
export async function launchBrowser(viewport = { width: 1280, height: 800 }, { touch = false } = {}): Promise<Browser> {
  const userDataDir = mkdtempSync(join(tmpdir(), 'regrade-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath,
    headless: true,
    args: chromiumFlags,
    viewport,
    hasTouch: touch,
    isMobile: touch,
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const errors: string[] = [];
  page.on('console', (message) => {
    if (message.type() === 'error') errors.push(message.text());
  });
  page.on('pageerror', (error) => errors.push(error.message));
  return {
    context,
    page,
    errors,
    close: async () => {
      await context.close();
      rmSync(userDataDir, { recursive: true, force: true });
    },
  };
}

/** Saves a screenshot as a test artefact (tests/artifacts/NAME.png) and returns its bytes.
 * With `docs`, and REGRADE_UPDATE_DOCS=1 in the environment, it also becomes the README's
 * picture docs/DOCS.png. */
export async function screenshot(page: Page, name: string, { docs }: { docs?: string } = {}): Promise<Buffer> {
  mkdirSync(artifactsDir, { recursive: true });
  const bytes = await page.screenshot({ path: join(artifactsDir, `${name}.png`) });
  if (docs && process.env.REGRADE_UPDATE_DOCS === '1') writeFileSync(join(repoRoot, 'docs', `${docs}.png`), bytes);
  return bytes;
}
