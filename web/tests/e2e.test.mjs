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
import { readCsv } from './csv.mjs';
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

/** Runs in the page before its scripts: records what each canvas's last frame drew with
 *  fillText / fillRect (boxes in canvas pixels, from measureText and the current transform), so
 *  the tests can check what covers what. `window.__drawn(selector, i)` returns {w, h, texts, rects}
 *  of the i-th canvas matching `selector`, including an offscreen canvas copied onto it whole. */
function recordCanvasDrawing() {
  const P = CanvasRenderingContext2D.prototype;
  const log = new WeakMap();
  const linked = new WeakMap();
  const fresh = () => ({ texts: [], rects: [] });
  const get = (c) => { if (!log.has(c)) log.set(c, fresh()); return log.get(c); };
  const box = (ctx, x0, y0, x1, y1) => {
    const m = ctx.getTransform();
    return [m.a * x0 + m.e, m.d * y0 + m.f, m.a * x1 + m.e, m.d * y1 + m.f];
  };
  const { fillText, fillRect, drawImage } = P;
  P.fillText = function (text, x, y, ...rest) {
    const mt = this.measureText(text);
    get(this.canvas).texts.push({
      text: String(text), font: this.font,
      box: box(this, x - mt.actualBoundingBoxLeft, y - mt.actualBoundingBoxAscent, x + mt.actualBoundingBoxRight, y + mt.actualBoundingBoxDescent),
    });
    return fillText.call(this, text, x, y, ...rest);
  };
  P.fillRect = function (x, y, w, h) {
    const b = box(this, x, y, x + w, y + h);
    if (b[0] <= 0 && b[1] <= 0 && b[2] >= this.canvas.width && b[3] >= this.canvas.height) log.set(this.canvas, fresh()); // a new frame
    get(this.canvas).rects.push({ fill: String(this.fillStyle), box: b });
    return fillRect.call(this, x, y, w, h);
  };
  P.drawImage = function (src, ...args) {
    if (src instanceof HTMLCanvasElement) { log.set(this.canvas, fresh()); linked.set(this.canvas, src); }
    return drawImage.call(this, src, ...args);
  };
  window.__drawn = (selector, i = 0) => {
    const c = document.querySelectorAll(selector)[i];
    const own = get(c), src = linked.has(c) ? get(linked.get(c)) : fresh();
    return { w: c.width, h: c.height, texts: [...src.texts, ...own.texts], rects: [...src.rects, ...own.rects] };
  };
}

/** A page that records console errors, uncaught exceptions and requests leaving `allowed`. */
async function openPage(url, allowed) {
  const page = await browser.context.newPage();
  await page.addInitScript(recordCanvasDrawing);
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

/** The docking run (60 s) in tmp, written once. */
function dockingRun() {
  const out = path.join(tmp, 'docking');
  if (!fs.existsSync(path.join(out, 'view.html'))) aeroarm('run', path.join(repo, 'scenarios/docking.toml'), '--out', out, '--quiet', '--force');
  return out;
}

const overlap = (a, b) => a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
const inside = (a, b) => a[0] >= b[0] - 0.5 && a[1] >= b[1] - 0.5 && a[2] <= b[2] + 0.5 && a[3] <= b[3] + 0.5;
const area = (b) => (b[2] - b[0]) * (b[3] - b[1]);
/** The smallest drawn rectangle that holds all these text boxes (the panel behind them). */
function panelOf(drawn, texts) {
  const holds = drawn.rects.filter((r) => texts.every((t) => inside(t.box, r.box)) && area(r.box) < drawn.w * drawn.h * 0.9);
  holds.sort((a, b) => area(a.box) - area(b.box));
  return holds[0] && holds[0].box;
}
const NUMBER = /^[-\u2212]?\d+(\.\d+)?$/;
const rgb = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));

test('view.html: no "-0.0" tick, the legend and the HUD cover no tick label, time axes labelled', async () => {
  const out = dockingRun();
  const { page, problems } = await openPage(pathToFileURL(path.join(out, 'view.html')).href + '#paused', (u) => u.startsWith('file:') || u.startsWith('data:'));
  await page.waitForFunction(() => window.aeroarmViewer && window.aeroarmViewer.frames > 0);
  const legendTexts = await page.evaluate(() => window.aeroarmViewer.run.scene.legend.map((e) => e[1]));
  assert.ok(legendTexts.length >= 4, `legend ${legendTexts}`);
  let frames = 0, topTickBesideHud = 0;
  // window sizes, the fitted and the following camera, times before, in and after the push
  for (const [width, height] of [[1200, 900], [820, 700], [560, 760]]) {
    await page.setViewportSize({ width, height });
    for (const follow of [false, true]) {
      await page.evaluate((f) => { const c = document.querySelector('.aa-follow'); c.checked = f; c.dispatchEvent(new Event('change')); }, follow);
      for (const t of follow ? [0, 3.3, 7.7, 12.1, 16.5, 25, 36.6, 45, 58.8] : [5, 45]) {
        await page.evaluate((t) => { window.aeroarmViewer.setTime(t); window.aeroarmViewer.redraw(); }, t);
        const d = await page.evaluate(() => window.__drawn('.aa-scene'));
        const where = `${width}x${height}, follow ${follow}, t = ${t}`;
        const ticks = d.texts.filter((x) => x.font === '10px sans-serif' && NUMBER.test(x.text));
        const xTicks = ticks.filter((x) => x.box[1] > d.h * 0.9), yTicks = ticks.filter((x) => x.box[1] <= d.h * 0.9);
        assert.ok(xTicks.length >= 3 && yTicks.length >= 2, `${where}: ${xTicks.length} x and ${yTicks.length} y tick labels`);
        for (const x of ticks) assert.doesNotMatch(x.text, /^[-\u2212]0(\.0*)?$/, `${where}: tick label "${x.text}"`);
        const hudTexts = d.texts.filter((x) => /^12px ui-monospace/.test(x.font));
        assert.equal(hudTexts.length, 4, `${where}: HUD lines`);
        assert.match(hudTexts[0].text, /^t = /);
        const hud = panelOf(d, hudTexts);
        const legend = panelOf(d, d.texts.filter((x) => legendTexts.includes(x.text)));
        assert.ok(hud && legend, `${where}: HUD ${hud}, legend ${legend}`);
        assert.equal(d.texts.filter((x) => legendTexts.includes(x.text)).length, legendTexts.length, `${where}: every legend entry drawn`);
        const scaleBar = d.texts.find((x) => / m$/.test(x.text) && x.font === '11px sans-serif');
        for (const x of ticks) {
          assert.ok(!overlap(x.box, hud), `${where}: the HUD ${hud} covers tick "${x.text}" ${x.box}`);
          assert.ok(!overlap(x.box, legend), `${where}: the legend ${legend} covers tick "${x.text}" ${x.box}`);
          if (scaleBar) assert.ok(!overlap(x.box, scaleBar.box), `${where}: the scale bar label covers tick "${x.text}"`);
        }
        // the highest y tick is drawn beside the HUD, not under it
        if (yTicks.some((x) => x.box[1] < hud[3])) topTickBesideHud++;
        frames++;
      }
    }
  }
  assert.ok(topTickBesideHud > 0, 'some frames have a y tick at the height of the HUD');
  console.log(`view.html layout: ${frames} frames checked, ${topTickBesideHud} with a y tick beside the HUD`);

  // every plot labels its time axis, and no two of its labels overlap
  await page.setViewportSize({ width: 1200, height: 900 });
  await page.evaluate(() => { window.aeroarmViewer.setTime(45); window.aeroarmViewer.redraw(); });
  const plots = await page.evaluate(() => [...document.querySelectorAll('.aa-plot')].map((_, i) => window.__drawn('.aa-plot', i)));
  assert.equal(plots.length, 4);
  for (const d of plots) {
    const title = d.texts.find((x) => / \[.*\]$/.test(x.text) && x.font.startsWith('bold')).text;
    assert.equal(d.texts.filter((x) => x.text === 't [s]').length, 1, `${title}: a "t [s]" axis label`);
    const ticks = d.texts.filter((x) => NUMBER.test(x.text));
    for (const x of ticks) assert.doesNotMatch(x.text, /^[-\u2212]0(\.0*)?$/, `${title}: tick "${x.text}"`);
    for (let i = 0; i < d.texts.length; i++) {
      for (let j = i + 1; j < d.texts.length; j++) {
        assert.ok(!overlap(d.texts[i].box, d.texts[j].box), `${title}: "${d.texts[i].text}" and "${d.texts[j].text}" overlap`);
      }
    }
  }
  assert.deepEqual(problems, []);
  await page.close();
});

test('view.html: theta and theta_c differ in colour and dash, both in the legend; #t= seeks after load', async () => {
  const out = dockingRun();
  const { page, problems } = await openPage(pathToFileURL(path.join(out, 'view.html')).href + '#paused', (u) => u.startsWith('file:') || u.startsWith('data:'));
  await page.waitForFunction(() => window.aeroarmViewer && window.aeroarmViewer.frames > 0);
  // what the plots drew, with the context's style at the time
  const trace = await page.evaluate(() => {
    const v = window.aeroarmViewer;
    AeroarmViewer.trace = [];
    v.setRun(v.run, true);
    v.redraw();
    const t = AeroarmViewer.trace;
    AeroarmViewer.trace = null;
    return t;
  });
  const style = (k, name) => {
    const r = trace.find((x) => x.k === k && x.name === name && x.plot === '\u03b8 [deg]' && !x.prev);
    assert.ok(r, `no ${k} record of ${name}`);
    return r;
  };
  const [th, thc] = [style('series', 'theta'), style('series', 'theta_c')];
  assert.notDeepEqual(th.dash, thc.dash, 'theta and theta_c: the same dash');
  const dist = Math.hypot(...rgb(th.stroke).map((c, i) => c - rgb(thc.stroke)[i]));
  assert.ok(dist > 120, `theta ${th.stroke} and theta_c ${thc.stroke} are too close in colour (RGB distance ${dist.toFixed(0)})`);
  for (const [series, label] of [[th, '\u03b8'], [thc, '\u03b8_c']]) {
    const l = style('legend', series.name);
    assert.equal(l.label, label);
    assert.equal(l.stroke, series.stroke, `${label}: legend colour`);
    assert.deepEqual(l.dash, series.dash, `${label}: legend dash`);
  }
  const labels = (await page.evaluate(() => window.__drawn('.aa-plot', 2))).texts.map((x) => x.text);
  assert.ok(labels.some((x) => /^\u03b8 = /.test(x)) && labels.some((x) => /^\u03b8_c = /.test(x)), `theta plot labels: ${labels}`);

  // the hash after load: #t= seeks (staying paused), speed sets the speed, bad values are ignored
  const v = (f) => page.evaluate(f);
  await page.evaluate(() => { location.hash = '#t=12.5'; });
  await page.waitForFunction(() => window.aeroarmViewer.time === 12.5, null, { timeout: 5000 });
  await page.waitForFunction(() => /^t = 12\.50 \//.test(document.querySelector('.aa-clock').textContent));
  assert.equal(await v(() => window.aeroarmViewer.sample.t), 12.5);
  assert.equal(await v(() => window.aeroarmViewer.playing), false);
  await page.evaluate(() => { location.hash = '#t=abc&speed=zero'; });
  await page.waitForTimeout(200);
  assert.equal(await v(() => window.aeroarmViewer.time), 12.5, '#t=abc keeps the time');
  assert.equal(await v(() => window.aeroarmViewer.speed), 2);
  await page.evaluate(() => { location.hash = '#t=30&speed=3'; });
  await page.waitForFunction(() => window.aeroarmViewer.time === 30 && window.aeroarmViewer.speed === 3);
  assert.equal(await page.inputValue('.aa-speed'), '3');
  await page.evaluate(() => { location.hash = '#t=1000'; });
  await page.waitForFunction(() => window.aeroarmViewer.time === 60, null, { timeout: 5000 });
  await page.evaluate(() => { location.hash = '#t=10&play'; });
  await page.waitForFunction(() => window.aeroarmViewer.playing && window.aeroarmViewer.time > 10);
  await page.evaluate(() => { location.hash = '#paused'; });
  await page.waitForFunction(() => !window.aeroarmViewer.playing);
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

/** The shown run's f_c arrow: metres of arrow per newton, its legend entry, the run's largest f_c. */
function fcArrow(page) {
  return page.evaluate(() => {
    const r = window.aeroarmLive.viewer.run;
    const it = r.scene.items.find((i) => i.k === 'arrow' && i.b[3] === 'f_c');
    const legend = r.scene.legend.map((e) => e[1]).find((l) => /f_c/.test(l)) || null;
    return { gain: it ? it.b[4] : null, legend, maxFc: Math.max(0, ...r.cols.f_c) };
  });
}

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
    const arrows = [await fcArrow(page)];
    const drawn = await canvasStats(page, '.aa-scene');
    assert.ok(drawn.variance > 50 && drawn.colors > 50, `live canvas: variance ${drawn.variance}, ${drawn.colors} colours`);
    // the controls start at docking.toml's values
    assert.equal(await page.inputValue('#kp'), '80');
    assert.equal(await page.inputValue('#epsilon'), '0.3');

    // a shorter run, then move k_P as a person would
    await page.selectOption('#duration', '20');
    await page.waitForFunction(() => window.aeroarmLive.runs >= 2, null, { timeout: 60000 });
    arrows.push(await fcArrow(page));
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

    // a run that fails early (no attitude control: it tilts past max_tilt within seconds): the
    // previous 20 s run stays in grey over its whole length, on a time axis that spans it
    await page.evaluate(() => {
      for (const [id, v] of [['kp', '0'], ['kd', '0']]) {
        const s = document.getElementById(id);
        s.value = v;
        s.dispatchEvent(new Event('input', { bubbles: true }));
      }
      document.getElementById('kd').dispatchEvent(new Event('change', { bubbles: true }));
    });
    await page.waitForFunction(() => window.aeroarmLive.runs >= 4 && window.aeroarmLive.lastStatus !== 0, null, { timeout: 60000 });
    assert.equal(await page.evaluate(() => window.aeroarmLive.lastStatus), 3);
    assert.match(await page.textContent('#status'), /^the simulation failed: .*max_tilt/);
    const spans = await page.evaluate(() => {
      const v = window.aeroarmLive.viewer;
      v.pause();
      v.setTime(1);
      v.redraw();
      return { t1: v.run.t1, prev: v.previous.t1 };
    });
    assert.ok(spans.t1 < 5, `the failed run ends at ${spans.t1} s`);
    assert.equal(spans.prev, 20);
    const theta = await page.evaluate(() => {
      const d = window.__drawn('.aa-plot', 2);
      const c = document.querySelectorAll('.aa-plot')[2];
      const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const near = (i, [r, g, b]) => Math.abs(px[i] - r) <= 3 && Math.abs(px[i + 1] - g) <= 3 && Math.abs(px[i + 2] - b) <= 3;
      let grey = -1, blue = -1;
      const dpr = window.devicePixelRatio;
      for (let y = Math.round(20 * dpr); y < c.height - 20 * dpr; y++) { // the plot area (not the legend above it)
        for (let x = 0; x < c.width; x++) {
          const i = (y * c.width + x) * 4;
          if (near(i, [0xc4, 0xc9, 0xd2])) grey = Math.max(grey, x);
          if (near(i, [0x25, 0x63, 0xeb])) blue = Math.max(blue, x);
        }
      }
      const ticks = d.texts.filter((x) => /^\d+(\.\d+)?$/.test(x.text) && x.box[1] > d.h * 0.85).map((x) => Number(x.text));
      return { w: c.width, grey, blue, lastTick: Math.max(...ticks), dpr };
    });
    // time ticks to 20 s; the grey theta reaches the plot's right edge; the failed run's stops early
    assert.equal(theta.lastTick, 20, `the time axis ends at ${theta.lastTick} s`);
    assert.ok(theta.grey >= theta.w - 16 * theta.dpr, `grey theta ends at x = ${theta.grey} of ${theta.w}`);
    assert.ok(theta.blue > 0 && theta.blue < theta.w * 0.3, `the failed run's theta ends at x = ${theta.blue} of ${theta.w}`);
    arrows.push(await fcArrow(page));

    // one f_c arrow scale for every run, from the arm's force limit (docking: f_e = [-7, 7] N,
    // 1 m of arrow = 7 N), whatever each run's largest f_c (1.17 N, 0, 0, 0 here)
    const fe = await page.evaluate(() => window.aeroarmLive.lastMeta.actuators.f_e);
    const limit = Math.max(Math.abs(fe[0]), Math.abs(fe[1]));
    assert.equal(limit, 7);
    assert.equal(arrows.length, 3);
    assert.ok(arrows[0].maxFc > 1 && arrows[1].maxFc === 0, `max f_c: ${arrows.map((a) => a.maxFc)}`);
    for (const a of arrows) {
      assert.ok(a.gain !== null && Math.abs(a.gain + 1 / limit) < 1e-5, `f_c arrow: ${a.gain} m/N, not -1/${limit}`);
      assert.equal(a.legend, 'contact force f_c (0.25 m = 1.75 N)');
    }

    // bad values are reported, not thrown
    assert.deepEqual(problems, []);
    await page.close();
  } finally {
    server.close();
  }
});
