// End-to-end tests of a 3-D run's view.html in a real headless browser (Debian's /usr/bin/chromium
// via playwright-core), as e2e.test.mjs does for planar runs. The run is the analytic helix of
// crates/plot/tests/fixtures/helix3d (a vehicle on one turn of a helix, yawing through ±180°,
// rolling, pitching, the three joints moving as sines, a tilted receding wall it presses into for
// 1.2 s); `aeroarm view` writes its page.
//
//   AEROARM_BIN=target/release/aeroarm node --test web/tests/e2e3d.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { launch } from './browser.mjs';
import { readCsv } from './csv.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../..');
const bin = path.resolve(repo, process.env.AEROARM_BIN || 'target/debug/aeroarm');
const fixture = path.join(repo, 'crates/plot/tests/fixtures/helix3d');

let browser;
let tmp;
let run;

before(async () => {
  assert.ok(fs.existsSync(bin), `${bin} not found: build it (cargo build -p aeroarm) or set AEROARM_BIN`);
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'aeroarm-e2e3d-'));
  run = path.join(tmp, 'helix');
  fs.mkdirSync(run);
  for (const f of ['trajectory.csv', 'summary.json']) fs.copyFileSync(path.join(fixture, f), path.join(run, f));
  const out = execFileSync(bin, ['view', run], { encoding: 'utf8' }).trim();
  assert.equal(out, path.join(run, 'view.html'));
  browser = await launch();
});

after(async () => {
  if (browser) await browser.close();
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
});

async function openView(hash = '#paused') {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('requestfailed', (r) => problems.push('request failed: ' + r.url()));
  page.on('request', (r) => { if (!(r.url().startsWith('file:') || r.url().startsWith('data:'))) problems.push('unexpected request: ' + r.url()); });
  await page.goto(pathToFileURL(path.join(run, 'view.html')).href + hash);
  await page.waitForFunction(() => window.aeroarmViewer && window.aeroarmViewer.frames > 0);
  return { page, problems };
}

/** Pixel statistics of the scene canvas. */
function sceneStats(page) {
  return page.evaluate(() => {
    const c = document.querySelector('.aa-scene3d');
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
  });
}

/** Move the time scrubber as a person would, wait for a frame. */
async function scrubTo(page, t) {
  const before = await page.evaluate(() => window.aeroarmViewer.frames);
  await page.evaluate((t) => {
    const s = document.querySelector('.aa-scrub');
    s.value = String(t);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, t);
  await page.waitForFunction((n) => window.aeroarmViewer.frames > n, before);
}

/** Pixels within `r` CSS px of (x, y) whose colour is within 30 of `hex`, and their count. */
function pixelsNear(page, [x, y], hex, r = 4) {
  return page.evaluate(({ x, y, hex, r }) => {
    const c = document.querySelector('.aa-scene3d');
    const dpr = c.width / c.clientWidth;
    const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
    const d = c.getContext('2d').getImageData(Math.round((x - r) * dpr), Math.round((y - r) * dpr), Math.round(2 * r * dpr) + 1, Math.round(2 * r * dpr) + 1);
    let hits = 0, total = 0;
    for (let j = 0; j < d.height; j++) {
      for (let i = 0; i < d.width; i++) {
        const dx = i / dpr - r, dy = j / dpr - r;
        if (dx * dx + dy * dy > r * r) continue;
        const k = (j * d.width + i) * 4;
        total++;
        if ([0, 1, 2].every((q) => Math.abs(d.data[k + q] - want[q]) <= 30)) hits++;
      }
    }
    return { hits, total };
  }, { x, y, hex, r });
}

test('3-D view.html opens from disk, draws the scene, scrubs and plays, with no console errors', async () => {
  const size = fs.statSync(path.join(run, 'view.html')).size;
  console.log(`view.html of the 3-D fixture: ${size} bytes`);
  const { page, problems } = await openView();
  const csv = readCsv(path.join(run, 'trajectory.csv'));
  const n = await page.evaluate(() => window.aeroarmViewer.run.n);
  assert.equal(n, csv.t.length);

  await scrubTo(page, 1);
  const free = await sceneStats(page);
  assert.ok(free.w > 300 && free.h > 200, `canvas ${free.w} x ${free.h}`);
  assert.ok(free.variance > 50, `luminance variance ${free.variance}`);
  assert.ok(free.colors > 50, `${free.colors} colours`);
  const s1 = await page.evaluate(() => window.aeroarmViewer.sample);
  assert.equal(s1.t, 1);
  assert.equal(s1.contact, false);
  assert.equal(s1.f_c, 0);

  // into the contact phase: another frame, the effector red and the f_c arrow drawn
  await scrubTo(page, 4.9);
  const push = await sceneStats(page);
  const s5 = await page.evaluate(() => window.aeroarmViewer.sample);
  assert.ok(s5.contact && s5.f_c > 1, `f_c at 4.9 s: ${s5.f_c}`);
  assert.notEqual(push.hash, free.hash, 'scrubbing must change the drawn frame');
  assert.ok(push.red > free.red + 30, `red pixels: ${free.red} at 1 s, ${push.red} at 4.9 s`);
  const drawn = await page.evaluate(() => window.aeroarmViewer.drawn);
  assert.ok(drawn.f_c && drawn.f_c.k === 'arrow', 'the contact-force arrow is drawn in contact');
  assert.match(await page.textContent('.aa-clock'), /t = 4\.90 \/ 8\.00 s/);

  // the moving wall is drawn where its row puts it: its first corner moves between 0 and 8 s
  await scrubTo(page, 0);
  const w0 = await page.evaluate(() => window.aeroarmViewer.drawn.wall.px);
  await scrubTo(page, 8);
  const w8 = await page.evaluate(() => window.aeroarmViewer.drawn.wall.px);
  assert.ok(Math.hypot(w0[0] - w8[0], w0[1] - w8[1]) > 0.5, `wall corner ${w0} -> ${w8}`);

  // play advances time, pause stops it
  await scrubTo(page, 2);
  await page.click('.aa-play');
  await page.waitForFunction(() => window.aeroarmViewer.time > 2.2);
  await page.click('.aa-play');
  const t1 = await page.evaluate(() => window.aeroarmViewer.time);
  await page.waitForTimeout(200);
  assert.equal(await page.evaluate(() => window.aeroarmViewer.time), t1, 'paused');
  assert.deepEqual(problems, []);
  await page.close();
});

test('3-D view.html: O_e from the joints is the CSV\'s x_e, y_e, z_e to 1e-9, and the effector is drawn there', async () => {
  const { page, problems } = await openView();
  const csv = readCsv(path.join(run, 'trajectory.csv'));
  // every row: p + R(roll, pitch, yaw) [r + d_e, d_l, d_m - h] in the page's own math
  const oe = await page.evaluate(() => {
    const v = window.aeroarmViewer;
    return Array.from({ length: v.run.n }, (_, i) => v.effectorAtRow(i));
  });
  let worst = 0;
  oe.forEach((p, i) => {
    const d = Math.hypot(p[0] - csv.x_e[i], p[1] - csv.y_e[i], p[2] - csv.z_e[i]);
    worst = Math.max(worst, d);
  });
  console.log(`3-D view: |O_e(joints) - (x_e, y_e, z_e)| <= ${worst.toExponential(2)} m over ${oe.length} rows`);
  assert.ok(worst < 1e-9, `O_e differs from the CSV by ${worst} m`);

  // at row instants the drawn effector is the CSV's point, projected by the page's camera
  let seen = 0, seenContact = 0;
  for (const i of [0, 20, 40, 60, 80, 90, 95, 100, 105, 120, 140, 160]) {
    await scrubTo(page, csv.t[i]);
    const st = await page.evaluate((e) => {
      const v = window.aeroarmViewer;
      return { d: v.drawn, want: v.project(e.oe), body: v.project(e.p), cam: v.camera, contact: v.sample.contact };
    }, { oe: [csv.x_e[i], csv.y_e[i], csv.z_e[i]], p: [csv.x[i], csv.y[i], csv.z[i]] });
    const e = st.d.effector;
    assert.ok(e && e.world, `row ${i}: no effector drawn`);
    const dw = Math.hypot(e.world[0] - csv.x_e[i], e.world[1] - csv.y_e[i], e.world[2] - csv.z_e[i]);
    assert.ok(dw < 1e-9, `row ${i}: the drawn effector is ${dw} m from the CSV's`);
    assert.ok(Math.hypot(e.px[0] - st.want[0], e.px[1] - st.want[1]) < 1e-6, `row ${i}: drawn at ${e.px}, projected ${st.want}`);
    assert.equal(st.contact, csv.contact[i] > 0.5);
    // its pixels, unless the duct hides it (the arm pointing away from the camera)
    const k = 0.5 * st.cam.height / Math.tan(0.5 * st.cam.fov);
    const beside = Math.hypot(st.want[0] - st.body[0], st.want[1] - st.body[1]) > 1.3 * k * 0.1 / st.body[2] + 8;
    if (st.want[2] < st.body[2] - 0.05 || beside) {
      const colour = st.contact ? '#dc2626' : '#111827';
      const px = await pixelsNear(page, st.want, colour);
      assert.ok(px.hits * 2 > px.total, `row ${i} (contact ${st.contact}): ${px.hits} of ${px.total} pixels near ${st.want} are ${colour}`);
      seen++;
      if (st.contact) seenContact++;
    }
  }
  assert.ok(seen >= 4 && seenContact >= 1, `${seen} rows with the effector visible checked (${seenContact} in contact)`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('3-D view.html: dragging the canvas orbits, the wheel zooms, a double-click resets the view', async () => {
  const { page, problems } = await openView('#t=3&paused');
  await page.waitForFunction(() => window.aeroarmViewer.time === 3);
  const cam0 = await page.evaluate(() => window.aeroarmViewer.camera);
  const pic0 = await sceneStats(page);
  const box = await page.locator('.aa-scene3d').boundingBox();
  const [cx, cy] = [box.x + box.width / 2, box.y + box.height / 2];
  let frames = await page.evaluate(() => window.aeroarmViewer.frames);
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 120, cy + 40, { steps: 6 });
  await page.mouse.up();
  await page.waitForFunction((n) => window.aeroarmViewer.frames > n, frames);
  const cam1 = await page.evaluate(() => window.aeroarmViewer.camera);
  const pic1 = await sceneStats(page);
  assert.ok(Math.abs(cam1.azimuth - cam0.azimuth - -120 * 0.008) < 1e-9, `azimuth ${cam0.azimuth} -> ${cam1.azimuth}`);
  assert.ok(Math.abs(cam1.elevation - cam0.elevation - 40 * 0.008) < 1e-9, `elevation ${cam0.elevation} -> ${cam1.elevation}`);
  assert.notEqual(pic1.hash, pic0.hash, 'orbiting must change the picture');
  assert.equal(await page.evaluate(() => window.aeroarmViewer.time), 3, 'orbiting does not seek');
  // the effector moves on screen as the projection of the same point
  const e = await page.evaluate(() => { const v = window.aeroarmViewer; const d = v.drawn.effector; return { px: d.px, want: v.project(d.world) }; });
  assert.ok(Math.hypot(e.px[0] - e.want[0], e.px[1] - e.want[1]) < 1e-6);

  frames = await page.evaluate(() => window.aeroarmViewer.frames);
  await page.mouse.wheel(0, 200);
  await page.waitForFunction((n) => window.aeroarmViewer.frames > n, frames);
  const cam2 = await page.evaluate(() => window.aeroarmViewer.camera);
  assert.ok(cam2.distance > cam1.distance * 1.2, `zoomed out: ${cam1.distance} -> ${cam2.distance}`);
  assert.notEqual((await sceneStats(page)).hash, pic1.hash);

  frames = await page.evaluate(() => window.aeroarmViewer.frames);
  await page.mouse.dblclick(cx, cy);
  await page.waitForFunction((n) => window.aeroarmViewer.frames > n, frames);
  const cam3 = await page.evaluate(() => window.aeroarmViewer.camera);
  for (const k of ['azimuth', 'elevation', 'distance']) assert.ok(Math.abs(cam3[k] - cam0[k]) < 1e-9, `reset ${k}: ${cam3[k]} vs ${cam0[k]}`);
  assert.deepEqual(problems, []);
  await page.close();
});
