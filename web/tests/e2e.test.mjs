// End-to-end tests in a real headless browser (Debian's /usr/bin/chromium via playwright-core):
// a run's view.html opened from disk, and the live page served over http from 127.0.0.1 (and, opened
// from file://, saying how to serve it).
//
//   AEROARM_BIN=target/debug/aeroarm node --test web/tests/e2e.test.mjs
//
// AEROARM_BIN: the aeroarm binary (default: target/debug/aeroarm). The live-page tests need
// web/aeroarm.wasm (web/build.sh); without it they are skipped with a message, unless
// AEROARM_REQUIRE_WASM=1, when they fail.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { launch } from './browser.mjs';
import { serve } from './serve.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../..');
const web = path.join(repo, 'web');
const bin = path.resolve(repo, process.env.AEROARM_BIN || 'target/debug/aeroarm');
const hasWasm = fs.existsSync(path.join(web, 'aeroarm.wasm')) && fs.existsSync(path.join(web, 'viewer.js'));
const requireWasm = process.env.AEROARM_REQUIRE_WASM === '1';

let browser;
let tmp;

before(async () => {
  assert.ok(fs.existsSync(bin), `${bin} not found: build it (cargo build -p aeroarm) or set AEROARM_BIN`);
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'aeroarm-e2e-'));
  browser = await launch();
});

after(async () => {
  if (browser) await browser.close();
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
});

function aeroarm(...args) {
  return execFileSync(bin, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}

function readCsv(file) {
  const [head, ...lines] = fs.readFileSync(file, 'utf8').trim().split('\n');
  const names = head.split(',');
  const cols = Object.fromEntries(names.map((n) => [n, []]));
  for (const l of lines) l.split(',').forEach((v, j) => cols[names[j]].push(Number(v)));
  return cols;
}

/** A page that records console errors, uncaught exceptions and requests leaving `allowed`. */
async function openPage(url, allowed) {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('requestfailed', (r) => problems.push('request failed: ' + r.url()));
  page.on('request', (r) => { if (!allowed(r.url())) problems.push('unexpected request: ' + r.url()); });
  await page.goto(url);
  return { page, problems };
}

/** Pixel statistics of a canvas, computed in the page from getImageData. */
function canvasStats(page, selector) {
  return page.evaluate((sel) => {
    const c = document.querySelector(sel);
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let sum = 0, sum2 = 0, red = 0, hash = 2166136261;
    const colors = new Set();
    for (let i = 0; i < d.length; i += 4) {
      const l = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      sum += l; sum2 += l * l;
      if (d[i] > 190 && d[i + 1] < 80 && d[i + 2] < 80) red++;
      if (colors.size < 5000) colors.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      hash = Math.imul(hash ^ (d[i] | (d[i + 1] << 8) | (d[i + 2] << 16)), 16777619) >>> 0;
    }
    const n = d.length / 4;
    return { w: c.width, h: c.height, variance: sum2 / n - (sum / n) ** 2, colors: colors.size, red, hash };
  }, selector);
}

/** Move the time scrubber as a person would (set the value, fire `input`), wait for a frame. */
async function scrubTo(page, t) {
  const before = await page.evaluate(() => window.aeroarmViewer.frames);
  await page.evaluate((t) => {
    const s = document.querySelector('.aa-scrub');
    s.value = String(t);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, t);
  await page.waitForFunction((n) => window.aeroarmViewer.frames > n, before);
}

test('view.html opens from disk, draws the scene, scrubs and plays, with no console errors', async () => {
  const out = path.join(tmp, 'docking');
  aeroarm('run', path.join(repo, 'scenarios/docking.toml'), '--out', out, '--quiet');
  const html = path.join(out, 'view.html');
  assert.ok(fs.existsSync(html));
  const size = fs.statSync(html).size;
  console.log(`view.html for docking: ${size} bytes`);
  const url = pathToFileURL(html).href + '#paused';
  const { page, problems } = await openPage(url, (u) => u.startsWith('file:') || u.startsWith('data:'));
  await page.waitForFunction(() => window.aeroarmViewer && window.aeroarmViewer.frames > 0);

  // the embedded data is the run's trajectory (rounded to 1e-6)
  const csv = readCsv(path.join(out, 'trajectory.csv'));
  const embedded = await page.evaluate(() => {
    const r = window.aeroarmViewer.run;
    const pick = (name) => [0, 1234, 4000, r.n - 1].map((i) => r.cols[name][i]);
    return { n: r.n, t: pick('t'), x: pick('x'), theta: pick('theta'), f_c: pick('f_c') };
  });
  assert.equal(embedded.n, csv.t.length);
  [0, 1234, 4000, csv.t.length - 1].forEach((i, k) => {
    assert.ok(Math.abs(embedded.t[k] - csv.t[i]) < 1e-6);
    assert.ok(Math.abs(embedded.x[k] - csv.x[i]) < 1e-6);
    assert.ok(Math.abs(embedded.theta[k] - csv.theta[i]) < 1e-6);
    assert.ok(Math.abs(embedded.f_c[k] - csv.f_c[i]) < 1e-4);
  });

  // a real picture, not a blank canvas
  await scrubTo(page, 5);
  const free = await canvasStats(page, '.aa-scene');
  assert.ok(free.w > 300 && free.h > 200, `canvas ${free.w} x ${free.h}`);
  assert.ok(free.variance > 50, `luminance variance ${free.variance}`);
  assert.ok(free.colors > 50, `${free.colors} colours`);
  const plot5 = await canvasStats(page, '.aa-plot');
  assert.ok(plot5.variance > 10, `plot variance ${plot5.variance}`);
  const s5 = await page.evaluate(() => window.aeroarmViewer.sample);
  assert.equal(s5.t, 5);
  assert.equal(s5.f_c, 0, 'no contact at t = 5 s');

  // scrubbing into the push changes the frame: the pad is red and the contact-force arrow drawn
  await scrubTo(page, 45);
  const push = await canvasStats(page, '.aa-scene');
  const s45 = await page.evaluate(() => window.aeroarmViewer.sample);
  assert.equal(s45.t, 45);
  assert.ok(s45.f_c > 0.1 && s45.contact, `f_c at 45 s: ${s45.f_c}`);
  assert.notEqual(push.hash, free.hash, 'scrubbing must change the drawn frame');
  assert.ok(push.red > free.red + 100, `red pixels: ${free.red} at 5 s, ${push.red} at 45 s`);
  // the plots' cursor follows
  const plot45 = await canvasStats(page, '.aa-plot');
  assert.notEqual(plot45.hash, plot5.hash, 'the plot cursor must move');
  // the HUD's time matches the scrubber
  assert.match(await page.textContent('.aa-clock'), /t = 45\.00 \/ 60\.00 s/);

  // play advances time, pause stops it
  await page.click('.aa-play');
  await page.waitForFunction(() => window.aeroarmViewer.time > 45.2);
  await page.click('.aa-play');
  const t1 = await page.evaluate(() => window.aeroarmViewer.time);
  await page.waitForTimeout(200);
  assert.equal(await page.evaluate(() => window.aeroarmViewer.time), t1, 'paused');
  assert.equal(await page.evaluate(() => window.aeroarmViewer.playing), false);

  assert.deepEqual(problems, []);
  await page.close();
});

test('the live page opened from file:// says how to serve it instead of hanging', async () => {
  const page = await browser.context.newPage();
  try {
    await page.goto(pathToFileURL(path.join(web, 'index.html')).href);
    await page.waitForFunction(() => /served over http/.test(document.getElementById('status').textContent), null, { timeout: 20000 });
    const st = await page.evaluate(() => ({ text: document.getElementById('status').textContent, cls: document.getElementById('status').className }));
    assert.equal(st.cls, 'failed');
    assert.match(st.text, /^cannot load the simulation module: .+; the live page must be served over http/);
    assert.match(st.text, /python3 -m http\.server --bind 127\.0\.0\.1 --directory web 8000/);
    console.log(`live page from file://: ${st.text}`);
  } finally {
    await page.close();
  }
});

test('the live page simulates in wasm, recomputes when a slider moves, and matches the CLI', { skip: !hasWasm && !requireWasm ? 'web/aeroarm.wasm not built (web/build.sh)' : false }, async () => {
  assert.ok(hasWasm, 'web/aeroarm.wasm and web/viewer.js must exist (web/build.sh)');
  const server = await serve(web);
  const origin = `http://127.0.0.1:${server.address().port}`;
  try {
    const { page, problems } = await openPage(origin + '/index.html', (u) => u.startsWith(origin) || u.startsWith('blob:') || u.startsWith('data:'));
    // first run: the docking scenario as shipped (60 s, RK4 at 0.1 ms)
    await page.waitForFunction(() => window.aeroarmLive.runs >= 1, null, { timeout: 180000 });
    const first = await page.evaluate(() => ({ status: window.aeroarmLive.lastStatus, ms: window.aeroarmLive.lastMs, meta: window.aeroarmLive.lastMeta }));
    assert.equal(first.status, 0);
    assert.equal(first.meta.duration, 60);
    console.log(`live page: docking (60 s, ${first.meta.steps} RK4 steps) simulated in ${first.ms.toFixed(0)} ms`);
    await page.waitForFunction(() => window.aeroarmLive.viewer.frames > 0);
    const drawn = await canvasStats(page, '.aa-scene');
    assert.ok(drawn.variance > 50 && drawn.colors > 50, `live canvas: variance ${drawn.variance}, ${drawn.colors} colours`);
    // the controls start at docking.toml's values
    assert.equal(await page.inputValue('#kp'), '80');
    assert.equal(await page.inputValue('#epsilon'), '0.3');

    // a shorter run, then move k_P as a person would
    await page.selectOption('#duration', '20');
    await page.waitForFunction(() => window.aeroarmLive.runs >= 2, null, { timeout: 60000 });
    const before = await page.evaluate(() => Array.from(window.aeroarmLive.viewer.run.cols.theta));
    await page.evaluate(() => {
      const s = document.getElementById('kp');
      s.value = '50';
      s.dispatchEvent(new Event('input', { bubbles: true }));
      s.dispatchEvent(new Event('change', { bubbles: true }));
    });
    await page.waitForFunction(() => window.aeroarmLive.runs >= 3, null, { timeout: 60000 });
    const live = await page.evaluate(() => {
      const L = window.aeroarmLive;
      const c = L.viewer.run.cols;
      const pick = (n) => Array.from(c[n]);
      return { status: L.lastStatus, toml: L.lastScenario, cols: Object.fromEntries(['t', 'x', 'y', 'theta', 'd_m', 'd_e', 'T', 'f_c'].map((n) => [n, pick(n)])) };
    });
    assert.equal(live.status, 0);
    assert.match(live.toml, /^kp = 50\.0$/m);
    assert.match(live.toml, /^duration = 20\.0$/m);
    assert.equal(await page.textContent('output[for="kp"]'), '50');
    assert.notDeepEqual(live.cols.theta, before, 'k_P must change the attitude response');
    // the run before is drawn in grey beneath (compare is on by default)
    assert.deepEqual(await page.evaluate(() => Array.from(window.aeroarmLive.viewer.previous.cols.theta)), before);

    // the CLI on the same scenario gives the same trajectory
    const toml = path.join(tmp, 'live.toml');
    fs.writeFileSync(toml, live.toml);
    const out = path.join(tmp, 'live');
    aeroarm('run', toml, '--out', out, '--quiet');
    const cli = readCsv(path.join(out, 'trajectory.csv'));
    assert.equal(live.cols.t.length, cli.t.length);
    let worst = 0;
    for (const name of Object.keys(live.cols)) {
      for (let i = 0; i < cli.t.length; i++) {
        const d = Math.abs(live.cols[name][i] - cli[name][i]);
        assert.ok(d <= 1e-9 * Math.max(1, Math.abs(cli[name][i])), `${name} at t = ${cli.t[i]}: live ${live.cols[name][i]}, CLI ${cli[name][i]}`);
        worst = Math.max(worst, d);
      }
    }
    console.log(`live page vs CLI (k_P = 50, 20 s, ${cli.t.length} rows x 8 columns): max |difference| = ${worst}`);

    // bad values are reported, not thrown
    assert.deepEqual(problems, []);
    await page.close();
  } finally {
    server.close();
  }
});
