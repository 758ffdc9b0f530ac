// Shared by tools/render_frames and the browser tests: start tools/view on a free port and
// Debian's Chromium (headless, software WebGL through SwiftShader) through playwright-core.
import { spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
export const VIEW = join(here, '..', '..', 'view');
export const CHROMIUM = process.env.MORPHEUS_CHROMIUM || '/usr/bin/chromium';

// tools/view DIR on port 0; resolves with the URL it prints.
export function startServer(dir) {
  return new Promise((resolve, reject) => {
    const proc = spawn('/usr/bin/python3', [VIEW, dir], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) resolve({ url: m[0], stop: () => proc.kill('SIGTERM') });
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('exit', (code) => reject(new Error(`tools/view exited ${code}: ${err.trim()}`)));
  });
}

export async function launchBrowser() {
  if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: install Debian's chromium (tools/setup.sh does)`);
  // playwright-core starts Chromium with a new empty profile of its own in the temporary folder
  // (it refuses --user-data-dir with launch()) and deletes it on close.
  const browser = await chromium.launch({
    executablePath: CHROMIUM, headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
  });
  const close = async () => { await browser.close(); };
  return { browser, close };
}

// Open the page and wait until it is ready (or failed); returns the page and the console lines.
export async function openPage(browser, url, viewport = { width: 1280, height: 800 }) {
  const page = await browser.newPage({ viewport });
  const consoleLines = [];
  page.on('console', (m) => consoleLines.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => consoleLines.push(`pageerror: ${e.message}`));
  await page.goto(url);
  await page.waitForFunction(() => window.morpheusViewer && window.morpheusViewer.status() !== 'loading', null, { timeout: 60000 });
  return { page, consoleLines };
}
