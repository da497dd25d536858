// End-to-end test of a multirotor run's view.html in a real headless browser (Debian's
// /usr/bin/chromium via playwright-core): the hexacopter with its 3-DOF arm drawn from its URDF,
// the links posed by the page's own forward kinematics (frames chained on the q_<joint> columns)
// where the simulator put them.
//
//   AEROARM_BIN=target/release/aeroarm node --test web/tests/e2emr.test.mjs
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

let browser;
let tmp;
let run;

before(async () => {
  assert.ok(fs.existsSync(bin), `${bin} not found: build it (cargo build -p aeroarm) or set AEROARM_BIN`);
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'aeroarm-e2emr-'));
  run = path.join(tmp, 'hover');
  execFileSync(bin, ['run', path.join(repo, 'scenarios/multirotor/hover_arm_sweep_ff.toml'), '--out', run, '--no-plots', '--quiet']);
  browser = await launch();
});

after(async () => {
  if (browser) await browser.close();
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
});

test('multirotor view.html draws the URDF links and poses the gripper where the simulator put it', async () => {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('request', (r) => { if (!(r.url().startsWith('file:') || r.url().startsWith('data:'))) problems.push('unexpected request: ' + r.url()); });
  await page.goto(pathToFileURL(path.join(run, 'view.html')).href + '#paused');
  await page.waitForFunction(() => window.aeroarmViewer && window.aeroarmViewer.frames > 0);
  const csv = readCsv(path.join(run, 'trajectory.csv'));
  // the gripper's sphere sits at the gripper link's origin, the effector point (offset 0)
  const got = await page.evaluate(() => {
    const v = window.aeroarmViewer;
    const V = window.AeroarmViewer3D;
    const sc = v.run.scene;
    const b = sc.bodies.find((x) => x.name === 'flying_arm_3__gripper');
    const out = [];
    for (let i = 0; i < v.run.n; i += 7) {
      const P = V.poses(sc, V.rowAt(v.run, i).get);
      const f = P[b.frame], a = b.parts[0].at;
      out.push([i, [0, 1, 2].map((k) => f.o[k] + f.m[k][0] * a[0] + f.m[k][1] * a[1] + f.m[k][2] * a[2])]);
    }
    return { out, drawn: Object.keys(v.drawn), plots: document.querySelectorAll('.aa-plots canvas').length };
  });
  // the page embeds every stride-th row of the file
  const stride = (await page.evaluate(() => window.aeroarmViewer.run.meta.stride)) || 1;
  let worst = 0;
  for (const [i, p] of got.out) {
    const r = i * stride;
    worst = Math.max(worst, Math.hypot(p[0] - csv.x_e[r], p[1] - csv.y_e[r], p[2] - csv.z_e[r]));
  }
  console.log(`multirotor view: |gripper(page FK) - (x_e, y_e, z_e)| <= ${worst.toExponential(2)} m over ${got.out.length} rows`);
  assert.ok(worst < 1e-8, `the page's gripper is ${worst} m from the CSV's effector`);
  for (const name of ['hexacopter370__base_link', 'flying_arm_3__link_1', 'flying_arm_3__link_2', 'rotor_1', 'thrust_6', 'effector']) {
    assert.ok(got.drawn.includes(name), `${name} drawn: ${got.drawn}`);
  }
  assert.ok(got.plots >= 4, `${got.plots} plots`);
  assert.deepEqual(problems, []);
  await page.close();
});
