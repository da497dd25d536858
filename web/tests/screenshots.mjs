// Regenerate the screenshots in docs/img/ (see docs/viewer.md) with headless Chromium:
//   AEROARM_BIN=target/release/aeroarm node web/tests/screenshots.mjs
// view.png: the docking run's view.html at t = 45 s (pushing on the wall);
// view3d.png: the 3-D fixture's view.html (crates/plot/tests/fixtures/helix3d) at t = 4.9 s
// (pressing on the tilted wall);
// live.png: the live page after simulating the docking scenario and then switching the controller
// to vtol-baseline (the paper controller's run in grey), at the same instant.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { launch } from './browser.mjs';
import { serve } from './serve.mjs';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const bin = path.resolve(repo, process.env.AEROARM_BIN || 'target/debug/aeroarm');
const img = path.join(repo, 'docs/img');
fs.mkdirSync(img, { recursive: true });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'aeroarm-shots-'));
const out = path.join(tmp, 'docking');
execFileSync(bin, ['run', path.join(repo, 'scenarios/docking.toml'), '--out', out, '--quiet']);

const browser = await launch();
try {
  const page = await browser.context.newPage();
  await page.setViewportSize({ width: 1100, height: 820 });
  await page.goto(pathToFileURL(path.join(out, 'view.html')).href + '#t=45&paused');
  await page.waitForFunction(() => window.aeroarmViewer && window.aeroarmViewer.frames > 1);
  await page.screenshot({ path: path.join(img, 'view.png'), fullPage: true });

  const run3d = path.join(tmp, 'helix3d');
  fs.mkdirSync(run3d);
  for (const f of ['trajectory.csv', 'summary.json']) fs.copyFileSync(path.join(repo, 'crates/plot/tests/fixtures/helix3d', f), path.join(run3d, f));
  execFileSync(bin, ['view', run3d]);
  await page.goto(pathToFileURL(path.join(run3d, 'view.html')).href + '#t=4.9&paused');
  await page.waitForFunction(() => window.aeroarmViewer && window.aeroarmViewer.frames > 1);
  await page.screenshot({ path: path.join(img, 'view3d.png'), fullPage: true });

  const server = await serve(path.join(repo, 'web'));
  try {
    await page.goto(`http://127.0.0.1:${server.address().port}/index.html`);
    await page.waitForFunction(() => window.aeroarmLive && window.aeroarmLive.runs >= 1, null, { timeout: 180000 });
    // then the baseline controller: the paper's run stays on screen in grey
    await page.selectOption('#kind', 'vtol-baseline');
    await page.waitForFunction(() => window.aeroarmLive.runs >= 2, null, { timeout: 180000 });
    await page.evaluate(() => { const v = window.aeroarmLive.viewer; v.pause(); v.setTime(45); });
    await page.waitForTimeout(300);
    await page.screenshot({ path: path.join(img, 'live.png'), fullPage: true });
    console.log('live page: ' + (await page.textContent('#status')));
  } finally {
    server.close();
  }
} finally {
  await browser.close();
  fs.rmSync(tmp, { recursive: true, force: true });
}
for (const f of ['view.png', 'view3d.png', 'live.png']) console.log(`docs/img/${f}: ${fs.statSync(path.join(img, f)).size} bytes`);
