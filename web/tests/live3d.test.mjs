// End-to-end test of the 3-D live page (web/3d.html) in a real headless browser (Debian's
// /usr/bin/chromium via playwright-core), served over http from 127.0.0.1 as e2e.test.mjs serves
// the planar one: the 3-D docking scenario simulated in WebAssembly by the same `simulate` entry
// point as the planar page, drawn by the orbit view of a 3-D view.html; a gain and the wall's pose
// change the run, and the CLI on the merged scenario gives the same trajectory.
//
//   AEROARM_BIN=target/release/aeroarm node --test web/tests/live3d.test.mjs
//
// Needs web/aeroarm.wasm (web/build.sh); without it the test is skipped with a message, unless
// AEROARM_REQUIRE_WASM=1, when it fails.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch } from './browser.mjs';
import { readCsv } from './csv.mjs';
import { serve } from './serve.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../..');
const web = path.join(repo, 'web');
const bin = path.resolve(repo, process.env.AEROARM_BIN || 'target/debug/aeroarm');
const hasWasm = ['aeroarm.wasm', 'viewer.js', 'viewer3d.js'].every((f) => fs.existsSync(path.join(web, f)));
const requireWasm = process.env.AEROARM_REQUIRE_WASM === '1';

let browser;
let tmp;

before(async () => {
  assert.ok(fs.existsSync(bin), `${bin} not found: build it (cargo build -p aeroarm) or set AEROARM_BIN`);
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'aeroarm-live3d-'));
  browser = await launch();
});

after(async () => {
  if (browser) await browser.close();
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
});

/** Set a control as a person would (input, then change) and wait for run number `runs`. */
async function setControl(page, id, value, runs) {
  await page.evaluate(([id, value]) => {
    const s = document.getElementById(id);
    s.value = value;
    s.dispatchEvent(new Event('input', { bubbles: true }));
    s.dispatchEvent(new Event('change', { bubbles: true }));
  }, [id, value]);
  await page.waitForFunction((n) => window.aeroarmLive.runs >= n, runs, { timeout: 120000 });
}

/** The shown run's columns `names` and the page's state. */
function shown(page, names) {
  return page.evaluate((names) => {
    const L = window.aeroarmLive;
    const c = L.viewer.run.cols;
    return {
      status: L.lastStatus, toml: L.lastScenario, meta: L.lastMeta, frames: L.viewer.frames,
      cols: Object.fromEntries(names.map((n) => [n, Array.from(c[n])])),
    };
  }, names);
}

test('the 3-D live page simulates in wasm, a gain and the wall pose change the run, and it matches the CLI', { skip: !hasWasm && !requireWasm ? 'web/aeroarm.wasm not built (web/build.sh)' : false }, async () => {
  assert.ok(hasWasm, 'web/aeroarm.wasm, web/viewer.js and web/viewer3d.js must exist (web/build.sh)');
  const server = await serve(web);
  const origin = `http://127.0.0.1:${server.address().port}`;
  try {
    const page = await browser.context.newPage();
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
    page.on('pageerror', (e) => problems.push('page error: ' + e.message));
    page.on('requestfailed', (r) => problems.push('request failed: ' + r.url()));
    page.on('request', (r) => {
      const u = r.url();
      if (!(u.startsWith(origin) || u.startsWith('blob:') || u.startsWith('data:'))) problems.push('unexpected request: ' + u);
    });
    await page.goto(origin + '/3d.html');
    // first run: docking_3d.toml as shipped (60 s, RK4 at 0.1 ms)
    await page.waitForFunction(() => window.aeroarmLive.runs >= 1, null, { timeout: 180000 });
    const first = await page.evaluate(() => ({ status: window.aeroarmLive.lastStatus, ms: window.aeroarmLive.lastMs, meta: window.aeroarmLive.lastMeta }));
    assert.equal(first.status, 0, await page.textContent('#status'));
    assert.equal(first.meta.kind, '3d');
    assert.equal(first.meta.duration, 60);
    console.log(`3-D live page: docking_3d (60 s, ${first.meta.steps} RK4 steps) simulated in ${first.ms.toFixed(0)} ms`);
    await page.waitForFunction(() => window.aeroarmLive.viewer.frames > 0);
    // the orbit view draws it (the 3-D viewer's canvas, not the planar one)
    const drawn = await page.evaluate(() => {
      const c = document.querySelector('.aa-scene3d');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let sum = 0, sum2 = 0;
      const colors = new Set();
      for (let i = 0; i < d.length; i += 4) {
        const l = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
        sum += l; sum2 += l * l;
        if (colors.size < 5000) colors.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      }
      const n = d.length / 4;
      return { variance: sum2 / n - (sum / n) ** 2, colors: colors.size, planar: document.querySelectorAll('.aa-scene:not(.aa-scene3d)').length };
    });
    assert.ok(drawn.variance > 20 && drawn.colors > 50, `3-D live canvas: variance ${drawn.variance}, ${drawn.colors} colours`);
    assert.equal(drawn.planar, 0);
    // the controls start at docking_3d.toml's values (a vertical wall 1.1 m ahead, facing -x)
    assert.equal(await page.inputValue('#kp'), '80');
    assert.equal(await page.inputValue('#epsilon'), '0.3');
    assert.equal(await page.inputValue('#wall_yaw'), '0');
    assert.equal(await page.inputValue('#wall_inclination'), '0');
    assert.equal(await page.inputValue('#wall_distance'), '1.1');
    const base = await shown(page, ['t', 'f_c']);
    assert.ok(Math.max(...base.cols.f_c) > 0.5, 'the base run pushes on the wall');

    // a shorter run (the flight and the push), then a gain, then the wall's pose
    await page.selectOption('#duration', '45');
    await page.waitForFunction(() => window.aeroarmLive.runs >= 2, null, { timeout: 120000 });
    const before = await shown(page, ['t', 'pitch', 'f_c', 'y_e']);
    await setControl(page, 'kp', '40', 3);
    const gain = await shown(page, ['t', 'pitch']);
    assert.equal(gain.status, 0);
    assert.match(gain.toml, /^kp = 40\.0$/m);
    assert.notDeepEqual(gain.cols.pitch, before.cols.pitch, 'k_P must change the attitude response');
    await setControl(page, 'wall_yaw', '20', 4);
    await setControl(page, 'wall_inclination', '10', 5);
    const names = ['t', 'x', 'y', 'z', 'roll', 'pitch', 'yaw', 'd_m', 'd_l', 'd_e', 'x_e', 'y_e', 'z_e', 'f_c', 'contact'];
    const live = await shown(page, names);
    assert.equal(live.status, 0, await page.textContent('#status'));
    assert.equal(await page.textContent('output[for="wall_yaw"]'), '20.0');
    // the plane the page wrote: n = [-cos 10° cos 20°, -cos 10° sin 20°, sin 10°], 1.1 m from [0, 0, 1]
    const y = (20 * Math.PI) / 180, i = (10 * Math.PI) / 180;
    const n = [-Math.cos(i) * Math.cos(y), -Math.cos(i) * Math.sin(y), Math.sin(i)];
    const normal = live.meta.wall.normal;
    for (let k = 0; k < 3; k++) assert.ok(Math.abs(normal[k] - n[k]) < 1e-12, `wall normal ${normal} vs ${n}`);
    assert.ok(Math.abs(live.meta.values.wall_pose.distance - 1.1) < 1e-12);
    assert.match(live.toml, /^wall_normal = \[/m);
    // the turned wall pushes the effector sideways: y_e leaves 0, which the facing wall never does
    assert.ok(Math.max(...live.cols.contact) > 0.5, 'still reaches the wall');
    assert.ok(Math.max(...before.cols.y_e.map(Math.abs)) < 1e-9 && Math.max(...live.cols.y_e.map(Math.abs)) > 1e-3,
      `|y_e|: ${Math.max(...live.cols.y_e.map(Math.abs))}`);

    // the CLI on the same scenario gives the same trajectory
    const toml = path.join(tmp, 'live3d.toml');
    fs.writeFileSync(toml, live.toml);
    const out = path.join(tmp, 'live3d');
    execFileSync(bin, ['run', toml, '--out', out, '--quiet', '--no-plots', '--no-view'], { stdio: ['ignore', 'pipe', 'pipe'] });
    const cli = readCsv(path.join(out, 'trajectory.csv'));
    assert.equal(live.cols.t.length, cli.t.length);
    let worst = 0;
    for (const name of names) {
      for (let r = 0; r < cli.t.length; r++) {
        const d = Math.abs(live.cols[name][r] - cli[name][r]);
        assert.ok(d <= 1e-9 * Math.max(1, Math.abs(cli[name][r])), `${name} at t = ${cli.t[r]}: live ${live.cols[name][r]}, CLI ${cli[name][r]}`);
        worst = Math.max(worst, d);
      }
    }
    console.log(`3-D live page vs CLI (k_P = 40, wall yawed 20°, inclined 10°, 45 s, ${cli.t.length} rows x ${names.length} columns): max |difference| = ${worst}`);
    assert.deepEqual(problems, []);
    await page.close();
  } finally {
    server.close();
  }
});
