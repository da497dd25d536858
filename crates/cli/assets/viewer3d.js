/* aeroarm 3-D viewer: animates one run of a 3-D aerial manipulator (the ducted fan of
 * scenario-contract-3d.md, or a URDF multirotor of scenario-contract-multirotor.md) on a <canvas> under an orbit camera (drag: orbit, wheel: zoom,
 * double-click: reset), with play/pause, speed, a time scrubber and time-series plots whose cursor
 * follows the animation.
 *
 * Embedded, unchanged, in every 3-D run's self-contained view.html after viewer.js, whose player
 * parts (controls, plots' cursor, playback, input) it uses as AeroarmViewer.kit (the CLI inlines
 * both files with include_str!, crates/cli/src/view.rs). No network, no dependencies: a hand-written
 * canvas-2D renderer of a few hundred lines (docs/viewer.md says why).
 *
 * Data: {meta, columns, scene}. columns are named as in trajectory.csv (t, x, y, z, roll, pitch,
 * yaw, d_m, d_l, d_e, x_e, y_e, z_e, f_c, contact, wall_point_x ...). scene is the display list of
 * crates/plot/src/scene3d.rs (the same one the GIFs are rasterized from), and nothing of the
 * vehicle is known here:
 *  - frames: null (world) or {o: point, rot}: rot null (identity), {rpy: [c, c, c]}
 *    (R = Rz(yaw) Ry(pitch) Rx(roll)), {normal: [c, c, c]} (the wall basis of a normal) or
 *    {of: k} (the axes of frame k) or {joint: {of, m, axis, q}} (R_of m rot(axis, q): a URDF
 *    joint, chained parent first); a channel c is a column name or a number;
 *  - points [f, x, y, z] or [f, x, y, z, [[channel, dx, dy, dz], ...]]: (x, y, z) plus each
 *    channel's value times its direction, in frame f's axes, placed by the frame;
 *  - items {k: path | dot | arrow | text | trace, layer: ground | wall | body, when?, name?,
 *    fill?, stroke?, lw?, dash?};
 *  - depth: ground items first, body items far to near (dots a little nearer, DOT_BIAS), the
 *    wall before the body when the camera is on its free side, after it otherwise.
 *  - optional plots [{title, scale?, unwrap?, series: [[column, colour, label], ...]}] and hud
 *    [{label, cols, scale?, digits?, unit?}] replace the ducted fan's (a multirotor's joints
 *    and rotors are named by its URDF); bodies (the solids by link) are data for tests.
 * Channels are interpolated at the animation time (angles along the shorter arc, contact from
 * the nearer row).
 */
(function (global) {
  'use strict';

  // the player's parts and drawing helpers of viewer.js (inlined before this file)
  const { toColumn, niceStep, arrow, fmt, el, layout, fitAll, blankPlot, plotCanvases, plotWithCursor, transport, bindInput, startPlayer, PM } = global.AeroarmViewer.kit;

  const COLOR = {
    bg: '#fbfbfd', text: '#1f2937', muted: '#6b7280', panel: 'rgba(255,255,255,0.9)', border: '#dfe3ea',
  };
  const ANGLES = new Set(['roll', 'pitch', 'yaw', 'roll_c', 'pitch_c', 'yaw_c', 'yaw_ref']);
  /** Dots are drawn as if this much nearer [m] (an effector at a rod's end stays visible). */
  const DOT_BIAS = 0.03;

  // ---------------------------------------------------------------------------------------------
  // Data

  /** A run from the embedded JSON {meta, columns, scene}. */
  function runFromJson(obj) {
    const cols = {};
    for (const k of Object.keys(obj.columns)) cols[k] = toColumn(obj.columns[k]);
    const t = cols.t || new Float64Array(0);
    const n = t.length;
    return { meta: obj.meta || {}, cols, scene: obj.scene, n, t0: n ? t[0] : 0, t1: n ? t[n - 1] : 0 };
  }

  /** The last row with t_i <= t (0 before the first). */
  function findRow(run, t) {
    const ts = run.cols.t;
    let lo = 0, hi = run.n - 1;
    if (!(t >= ts[0])) return 0;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (ts[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  /** Channel values at time t: {i, t, get(name)}. */
  function sampleAt(run, t) {
    const i = findRow(run, t);
    const j = Math.min(i + 1, run.n - 1);
    const ts = run.cols.t;
    const u = j > i && ts[j] > ts[i] ? Math.min(Math.max((t - ts[i]) / (ts[j] - ts[i]), 0), 1) : 0;
    const get = (name) => {
      if (typeof name === 'number') return name;
      const c = run.cols[name];
      if (!c) return NaN;
      if (name === 'contact') return c[u < 0.5 ? i : j];
      const a = c[i], b = c[j];
      if (u === 0) return a;
      if (ANGLES.has(name)) {
        const tau = 2 * Math.PI;
        const d = (b - a) - tau * Math.round((b - a) / tau);
        return a + d * u;
      }
      return a + (b - a) * u;
    };
    return { i, t, get };
  }

  /** Channel values of row i exactly. */
  function rowAt(run, i) {
    return { i, t: run.cols.t[i], get: (name) => (typeof name === 'number' ? name : run.cols[name] ? run.cols[name][i] : NaN) };
  }

  // ---------------------------------------------------------------------------------------------
  // Rotations and frames (the same formulas as crates/plot/src/orbit.rs and scene3d.rs)

  /** R = Rz(yaw) Ry(pitch) Rx(roll), rows. */
  function rotZYX(r, p, y) {
    const sr = Math.sin(r), cr = Math.cos(r), sp = Math.sin(p), cp = Math.cos(p), sy = Math.sin(y), cy = Math.cos(y);
    return [
      [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
      [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
      [-sp, cp * sr, cp * cr],
    ];
  }
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const norm = (a) => Math.sqrt(dot(a, a));
  const IDENTITY = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
  const NANM = [[NaN, NaN, NaN], [NaN, NaN, NaN], [NaN, NaN, NaN]];
  const mulM = (a, b) => [0, 1, 2].map((i) => [0, 1, 2].map((j) => a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]));

  /** Rotation by angle q about the unit axis (Rodrigues; rot_axis in orbit.rs). */
  function rotAxis(a, q) {
    const s = Math.sin(q), c = Math.cos(q), t = 1 - c;
    const [x, y, z] = a;
    return [
      [c + t * x * x, t * x * y - s * z, t * x * z + s * y],
      [t * x * y + s * z, c + t * y * y, t * y * z - s * x],
      [t * x * z - s * y, t * y * z + s * x, c + t * z * z],
    ];
  }

  /** Columns t1, t2, n/|n| (t1 = a x n / |.|, a = e_z unless |n_z| > 0.9, then e_x; t2 = n x t1). */
  function wallBasis(nv) {
    const len = norm(nv);
    if (!(len > 0) || !isFinite(len)) return null;
    const n = [nv[0] / len, nv[1] / len, nv[2] / len];
    const a = Math.abs(n[2]) > 0.9 ? [1, 0, 0] : [0, 0, 1];
    let t1 = cross(a, n);
    const l1 = norm(t1);
    t1 = [t1[0] / l1, t1[1] / l1, t1[2] / l1];
    const t2 = cross(n, t1);
    return [[t1[0], t2[0], n[0]], [t1[1], t2[1], n[1]], [t1[2], t2[2], n[2]]];
  }

  function evalPoint(p, poses, get) {
    let l0 = p[1], l1 = p[2], l2 = p[3];
    if (p.length > 4) {
      for (const a of p[4]) {
        const v = get(a[0]);
        l0 += v * a[1]; l1 += v * a[2]; l2 += v * a[3];
      }
    }
    const f = poses[p[0]] || { o: [0, 0, 0], m: IDENTITY };
    const m = f.m;
    return [
      f.o[0] + m[0][0] * l0 + m[0][1] * l1 + m[0][2] * l2,
      f.o[1] + m[1][0] * l0 + m[1][1] * l1 + m[1][2] * l2,
      f.o[2] + m[2][0] * l0 + m[2][1] * l1 + m[2][2] * l2,
    ];
  }

  /** The frames' poses [{o, m}] at the channels of `get`. */
  function poses(scene, get) {
    const out = [];
    for (const f of scene.frames) {
      if (!f) { out.push({ o: [0, 0, 0], m: IDENTITY }); continue; }
      const o = evalPoint(f.o, out, get);
      let m = IDENTITY;
      const r = f.rot;
      if (r && r.rpy) m = rotZYX(get(r.rpy[0]), get(r.rpy[1]), get(r.rpy[2]));
      else if (r && r.normal) m = wallBasis([get(r.normal[0]), get(r.normal[1]), get(r.normal[2])]) || NANM;
      else if (r && typeof r.of === 'number') m = out[r.of] ? out[r.of].m : IDENTITY;
      else if (r && r.joint) m = mulM(out[r.joint.of] ? out[r.joint.of].m : IDENTITY, mulM(r.joint.m, rotAxis(r.joint.axis, get(r.joint.q))));
      out.push({ o, m });
    }
    return out;
  }

  // ---------------------------------------------------------------------------------------------
  // The orbit camera (Orbit in crates/plot/src/orbit.rs)

  /** The default view of the scene on a w x h image: its framing sphere seen whole. */
  function fitCamera(scene, w, h) {
    const v = scene.view;
    const t = Math.tan(0.5 * v.fov);
    const half = Math.min(Math.atan(t), Math.atan(t * w / h));
    return {
      target: scene.centre.slice(), distance: scene.radius / Math.sin(half) * 1.02, azimuth: v.azimuth, elevation: v.elevation, fov: v.fov, width: w, height: h,
    };
  }

  function cameraBasis(cam) {
    const el = Math.min(Math.max(cam.elevation, -1.55), 1.55);
    const ce = Math.cos(el);
    const eye = [
      cam.target[0] + cam.distance * ce * Math.cos(cam.azimuth),
      cam.target[1] + cam.distance * ce * Math.sin(cam.azimuth),
      cam.target[2] + cam.distance * Math.sin(el),
    ];
    let f = [cam.target[0] - eye[0], cam.target[1] - eye[1], cam.target[2] - eye[2]];
    const lf = norm(f);
    f = [f[0] / lf, f[1] / lf, f[2] / lf];
    let r = cross(f, [0, 0, 1]);
    const lr = norm(r);
    r = [r[0] / lr, r[1] / lr, r[2] / lr];
    const u = cross(r, f);
    return { eye, r, u, f, k: 0.5 * cam.height / Math.tan(0.5 * cam.fov) };
  }

  /** [px_x, px_y, depth] of world point p, or null (closer than `near` or not finite). */
  function project(cam, b, p, near) {
    const v = [p[0] - b.eye[0], p[1] - b.eye[1], p[2] - b.eye[2]];
    const z = dot(v, b.f);
    if (!(z >= near) || !isFinite(p[0]) || !isFinite(p[1]) || !isFinite(p[2])) return null;
    return [0.5 * cam.width + b.k * dot(v, b.r) / z, 0.5 * cam.height - b.k * dot(v, b.u) / z, z];
  }

  // ---------------------------------------------------------------------------------------------
  // The display list

  /** The items at sample s through `cam`, resolved to pixels and ordered for painting. */
  function resolve(run, s, cam) {
    const sc = run.scene;
    const get = s.get;
    const P = poses(sc, get);
    const b = cameraBasis(cam);
    const near = sc.near || 0.02;
    const proj = (p) => project(cam, b, p, near);
    const ground = [], wall = [], body = [];
    const named = {};
    sc.items.forEach((it, idx) => {
      if (it.when && (get(it.when[0]) > 0.5) !== it.when[1]) return;
      const W = (p) => evalPoint(p, P, get);
      let op = null;
      if (it.k === 'path') {
        const q = it.p.map((p) => proj(W(p)));
        if (q.some((x) => !x)) return;
        op = { k: 'path', pts: q, closed: it.closed, depth: q.reduce((a, x) => a + x[2], 0) / q.length };
      } else if (it.k === 'dot') {
        const w = W(it.c);
        const q = proj(w);
        if (!q) return;
        op = { k: 'dot', c: q, r: it.r, depth: q[2] - DOT_BIAS, world: w };
      } else if (it.k === 'arrow') {
        const a = proj(W(it.a)), c = proj(W(it.b));
        if (!a || !c) return;
        op = { k: 'arrow', a, b: c, w: it.w, depth: 0.5 * (a[2] + c[2]) };
      } else if (it.k === 'text') {
        const q = proj(W(it.at));
        if (!q) return;
        op = { k: 'text', at: q, off: it.off, text: it.text, size: it.size, depth: q[2] };
      } else if (it.k === 'trace') {
        const cx = it.xyz.map((c) => (typeof c === 'number' ? c : run.cols[c]));
        if (cx.some((c) => c === undefined)) return;
        const at = (k, i) => (typeof cx[k] === 'number' ? cx[k] : cx[k][i]);
        const end = it.upto ? Math.min(s.i + 1, run.n) : run.n;
        const q = [];
        for (let i = 0; i < end; i++) {
          const x = proj([at(0, i), at(1, i), at(2, i)]);
          if (x) q.push(x);
        }
        if (it.upto) {
          const x = proj(it.xyz.map((c) => get(c)));
          if (x) q.push(x);
        }
        if (q.length < 2) return;
        op = { k: 'trace', pts: q, depth: 0 };
      }
      op.it = it;
      op.idx = idx;
      if (it.name && !named[it.name]) named[it.name] = op;
      (it.layer === 'ground' ? ground : it.layer === 'wall' ? wall : body).push(op);
    });
    body.sort((x, y) => (y.depth - x.depth) || (x.idx - y.idx));
    let front = true;
    if (sc.items.some((it) => it.layer === 'wall' && it.name === 'wall')) {
      const w = P[2];
      const n = [w.m[0][2], w.m[1][2], w.m[2][2]];
      front = !(dot(n, [b.eye[0] - w.o[0], b.eye[1] - w.o[1], b.eye[2] - w.o[2]]) < 0);
    }
    const list = front ? ground.concat(wall, body) : ground.concat(body, wall);
    return { list, poses: P, basis: b, named, front };
  }

  function paint(ctx, list) {
    ctx.lineJoin = 'round';
    for (const op of list) {
      const it = op.it;
      const stroke = () => {
        if (!it.stroke) return;
        ctx.strokeStyle = it.stroke;
        ctx.lineWidth = it.lw || 1;
        ctx.lineCap = 'butt';
        ctx.setLineDash(it.dash ? [it.dash, it.dash] : []);
        ctx.stroke();
        ctx.setLineDash([]);
      };
      if (op.k === 'path' || op.k === 'trace') {
        ctx.beginPath();
        op.pts.forEach((q, i) => (i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1])));
        if (op.closed) {
          ctx.closePath();
          if (it.fill) { ctx.fillStyle = it.fill; ctx.fill(); }
        }
        stroke();
      } else if (op.k === 'dot') {
        ctx.beginPath();
        ctx.arc(op.c[0], op.c[1], op.r, 0, 2 * Math.PI);
        if (it.fill) { ctx.fillStyle = it.fill; ctx.fill(); }
        stroke();
      } else if (op.k === 'arrow') {
        arrow(ctx, op.a[0], op.a[1], op.b[0] - op.a[0], op.b[1] - op.a[1], it.fill || it.stroke, op.w);
      } else if (op.k === 'text') {
        ctx.fillStyle = it.fill || COLOR.text;
        ctx.font = op.size + 'px sans-serif';
        ctx.fillText(op.text, op.at[0] + op.off[0], op.at[1] + op.off[1]);
      }
    }
  }

  /** The scene at sample s on `canvas` (CSS px = canvas px / dpr) through `cam`. */
  function drawScene(canvas, run, s, cam, dpr) {
    const ctx = canvas.getContext('2d');
    const W = canvas.width / dpr, H = canvas.height / dpr;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = COLOR.bg;
    ctx.fillRect(0, 0, W, H);
    if (!run.n) {
      ctx.fillStyle = COLOR.muted;
      ctx.font = '14px sans-serif';
      ctx.fillText('no data', 20, 30);
      return null;
    }
    const res = resolve(run, s, cam);
    paint(ctx, res.list);
    // HUD, top left
    const g = s.get;
    const deg = 180 / Math.PI;
    const hud = run.scene.hud || [{ label: 'd_m, d_l, d_e', cols: ['d_m', 'd_l', 'd_e'], scale: 1000, digits: 1, unit: ' mm' }];
    const lines = [
      't = ' + fmt(s.t, 2) + ' s',
      'p = (' + fmt(g('x'), 3) + ', ' + fmt(g('y'), 3) + ', ' + fmt(g('z'), 3) + ') m',
      'roll, pitch, yaw = (' + fmt(g('roll') * deg, 1) + ', ' + fmt(g('pitch') * deg, 1) + ', ' + fmt(g('yaw') * deg, 1) + ')\u00b0',
      ...hud.map((h) => h.label + ' = (' + h.cols.map((c) => fmt(g(c) * (h.scale || 1), h.digits === undefined ? 3 : h.digits)).join(', ') + ')' + (h.unit || '')),
      'f_c = ' + fmt(g('f_c'), 3) + ' N' + (g('contact') > 0.5 ? '  (in contact)' : ''),
    ];
    ctx.font = '12px ui-monospace, Menlo, Consolas, monospace';
    const hw = Math.max(...lines.map((l) => ctx.measureText(l).width)) + 16;
    ctx.fillStyle = COLOR.panel;
    ctx.fillRect(8, 8, hw, lines.length * 16 + 10);
    ctx.fillStyle = COLOR.text;
    lines.forEach((l, k) => ctx.fillText(l, 16, 24 + 16 * k));
    // legend, top right (when it fits beside the HUD)
    const legend = run.scene.legend || [];
    ctx.font = '11px sans-serif';
    const lw = Math.max(0, ...legend.map((e) => ctx.measureText(e[1]).width)) + 34;
    if (W - lw - 8 > hw + 16) {
      ctx.fillStyle = COLOR.panel;
      ctx.fillRect(W - lw - 8, 8, lw, legend.length * 15 + 8);
      legend.forEach((e, k) => {
        const y = 20 + 15 * k;
        ctx.fillStyle = e[0];
        ctx.fillRect(W - lw, y - 6, 16, 4);
        ctx.fillStyle = COLOR.text;
        ctx.fillText(e[1], W - lw + 22, y);
      });
    }
    ctx.fillStyle = COLOR.muted;
    ctx.fillText('drag: orbit \u00b7 wheel: zoom \u00b7 double-click: reset view', 10, H - 8);
    return res;
  }

  // ---------------------------------------------------------------------------------------------
  // Plots

  const PLOTS = [
    { title: 'position [m]', series: [['x', '#2563eb', 'x'], ['y', '#16a34a', 'y'], ['z', '#dc2626', 'z']] },
    { title: 'attitude [deg]', scale: 180 / Math.PI, unwrap: true, series: [['roll', '#2563eb', 'roll'], ['pitch', '#16a34a', 'pitch'], ['yaw', '#dc2626', 'yaw']] },
    { title: 'arm joints [mm]', scale: 1000, series: [['d_m', '#2563eb', 'd_m'], ['d_l', '#16a34a', 'd_l'], ['d_e', '#dc2626', 'd_e']] },
    { title: 'contact force f_c [N]', series: [['f_c', '#dc2626', 'f_c']] },
  ];

  /** A series made continuous (angles) and scaled. */
  function plotValues(run, name, def) {
    const c = run.cols[name];
    if (!c) return null;
    const out = new Float64Array(c.length);
    let off = 0, prev = NaN;
    for (let i = 0; i < c.length; i++) {
      const v = c[i];
      if (def.unwrap && isFinite(v) && isFinite(prev) && Math.abs(v - prev) > Math.PI) off -= 2 * Math.PI * Math.round((v - prev) / (2 * Math.PI));
      if (isFinite(v)) prev = v;
      out[i] = (v + off) * (def.scale || 1);
    }
    return out;
  }

  function renderPlot(off, run, def, W, H, dpr) {
    const ctx = blankPlot(off, W, H, dpr);
    const vals = def.series.map((s) => plotValues(run, s[0], def));
    let lo = Infinity, hi = -Infinity;
    for (const v of vals) if (v) for (const x of v) if (isFinite(x)) { lo = Math.min(lo, x); hi = Math.max(hi, x); }
    if (!isFinite(lo)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
    const pad = 0.08 * (hi - lo);
    lo -= pad; hi += pad;
    const T0 = run.t0, T1 = run.t1 > run.t0 ? run.t1 : run.t0 + 1;
    const X = (t) => PM.l + (t - T0) / (T1 - T0) * (W - PM.l - PM.r);
    const Y = (v) => PM.t + (hi - v) / (hi - lo) * (H - PM.t - PM.b);
    // contact phases
    const ct = run.cols.contact || (run.cols.f_c && run.cols.f_c.map((f) => (f > 0 ? 1 : 0)));
    if (ct) {
      ctx.fillStyle = 'rgba(255,160,40,0.2)';
      let on = -1;
      for (let i = 0; i <= run.n; i++) {
        const c = i < run.n && ct[i] > 0.5;
        if (c && on < 0) on = i;
        if (!c && on >= 0) { const x0 = X(run.cols.t[on]), x1 = X(run.cols.t[Math.min(i, run.n - 1)]); ctx.fillRect(x0, PM.t, Math.max(x1 - x0, 1), H - PM.t - PM.b); on = -1; }
      }
    }
    ctx.strokeStyle = '#e6e8ee';
    ctx.fillStyle = COLOR.muted;
    ctx.font = '10px sans-serif';
    ctx.lineWidth = 1;
    const ys = niceStep(hi - lo, 4);
    ctx.beginPath();
    for (let k = Math.ceil(lo / ys); k * ys <= hi; k++) {
      const y = Math.round(Y(k * ys)) + 0.5;
      ctx.moveTo(PM.l, y); ctx.lineTo(W - PM.r, y);
      ctx.fillText(fmt(k * ys, Math.max(0, -Math.floor(Math.log10(ys) + 1e-9))), 4, y + 3);
    }
    const ts = niceStep(T1 - T0, 8);
    for (let k = Math.ceil(T0 / ts); k * ts <= T1 + 1e-9; k++) {
      const x = Math.round(X(k * ts)) + 0.5;
      ctx.moveTo(x, PM.t); ctx.lineTo(x, H - PM.b);
      if (x < W - PM.r - 34) ctx.fillText(fmt(k * ts, Math.max(0, -Math.floor(Math.log10(ts) + 1e-9))), x - 6, H - 5);
    }
    ctx.stroke();
    ctx.fillText('t [s]', W - PM.r - 22, H - 5);
    ctx.fillStyle = COLOR.text;
    ctx.font = 'bold 11px sans-serif';
    ctx.fillText(def.title, PM.l, 12);
    def.series.forEach((s, k) => {
      const v = vals[k];
      if (!v) return;
      ctx.strokeStyle = s[1];
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      let pen = false;
      for (let i = 0; i < run.n; i++) {
        if (!isFinite(v[i])) { pen = false; continue; }
        const x = X(run.cols.t[i]), y = Y(v[i]);
        if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
        pen = true;
      }
      ctx.stroke();
    });
    return { X, Y, T0, T1, vals };
  }

  // ---------------------------------------------------------------------------------------------
  // The viewer

  const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4, 8];

  /** Build the viewer inside `root` and show `run`. opts: {autoplay, speed}. */
  function mount(root, run, opts) {
    opts = opts || {};
    const { canvas, bar, play, speed, setSpeed, scrub, clock, follow } = layout(root, 'aa-scene aa-scene3d',
      '3-D animation of the aerial manipulator (drag to orbit)', SPEEDS, Number(opts.speed) > 0 ? Number(opts.speed) : 1);
    scrub.max = String(run.t1 > run.t0 ? run.t1 : run.t0 + 1);
    scrub.min = String(run.t0);
    scrub.value = String(run.t0);
    const reset = el('button', { class: 'aa-reset', type: 'button', title: 'reset the view (double-click)' }, bar);
    reset.textContent = 'Reset view';
    const plotsWrap = el('div', { class: 'aa-plots' }, root);
    const plots = plotCanvases(plotsWrap, run.scene.plots || PLOTS);

    const state = { time: run.t0, playing: false, dpr: 1, frames: 0, dirty: true, lastWall: null, sample: null, cam: null, res: null, drag: null };

    function resetView() {
      const W = canvas.width / state.dpr, H = canvas.height / state.dpr;
      state.cam = fitCamera(run.scene, W, H);
      state.dirty = true;
    }

    function resize() {
      const dpr = fitAll(state, canvas, plots);
      const W = canvas.width / dpr, H = canvas.height / dpr;
      if (!state.cam) state.cam = fitCamera(run.scene, W, H);
      else { state.cam.width = W; state.cam.height = H; }
    }

    function drawPlots() {
      for (const p of plots) {
        const W = p.canvas.width / state.dpr, H = p.canvas.height / state.dpr;
        if (!run.n) continue;
        if (p.w !== W || p.h !== H) { p.axes = renderPlot(p.off, run, p.def, W, H, state.dpr); p.w = W; p.h = H; }
        const { ctx } = plotWithCursor(p, state.dpr, state.time, H);
        let tx = W - PM.r - 4;
        const i = state.sample.i;
        for (let k = p.def.series.length - 1; k >= 0; k--) {
          const [, color, label] = p.def.series[k];
          const v = p.axes.vals[k] ? p.axes.vals[k][i] : NaN;
          const text = label + ' = ' + fmt(v, Math.abs(v) >= 100 ? 1 : 3);
          tx -= ctx.measureText(text).width;
          ctx.fillStyle = color;
          ctx.fillText(text, tx, 12);
          tx -= 14;
        }
      }
    }

    function draw() {
      state.sample = sampleAt(run, state.time);
      if (follow.checked && run.n) {
        const g = state.sample.get;
        state.cam.target = [g('x'), g('y'), g('z')];
      }
      state.res = drawScene(canvas, run, state.sample, state.cam, state.dpr);
      if (run.n) drawPlots();
      scrub.value = String(state.time);
      clock.textContent = 't = ' + state.time.toFixed(2) + ' / ' + run.t1.toFixed(2) + ' s';
      play.textContent = state.playing ? '\u275a\u275a Pause' : '\u25b6 Play';
      state.frames++;
      state.dirty = false;
    }

    // the 3-D page stops at the end (no loop)
    const playback = transport(state, () => run, () => Number(speed.value), () => false, draw);
    const { setTime, setPlaying } = playback;
    function orbit(dAz, dEl) {
      state.cam.azimuth += dAz;
      state.cam.elevation = Math.min(Math.max(state.cam.elevation + dEl, -1.5), 1.5);
      state.dirty = true;
    }
    function zoom(factor) {
      const r = run.scene.radius;
      state.cam.distance = Math.min(Math.max(state.cam.distance * factor, 0.15 * r), 12 * r);
      state.dirty = true;
    }

    play.addEventListener('click', () => setPlaying(!state.playing));
    scrub.addEventListener('input', () => setTime(Number(scrub.value)));
    follow.addEventListener('change', () => { if (!follow.checked) state.cam.target = run.scene.centre.slice(); state.dirty = true; });
    reset.addEventListener('click', () => { follow.checked = false; resetView(); });
    canvas.style.touchAction = 'none';
    canvas.style.cursor = 'grab';
    canvas.addEventListener('pointerdown', (ev) => {
      state.drag = { x: ev.clientX, y: ev.clientY };
      canvas.setPointerCapture(ev.pointerId);
      canvas.style.cursor = 'grabbing';
    });
    canvas.addEventListener('pointermove', (ev) => {
      if (!state.drag) return;
      const dx = ev.clientX - state.drag.x, dy = ev.clientY - state.drag.y;
      state.drag = { x: ev.clientX, y: ev.clientY };
      orbit(-dx * 0.008, dy * 0.008);
    });
    const endDrag = () => { state.drag = null; canvas.style.cursor = 'grab'; };
    canvas.addEventListener('pointerup', endDrag);
    canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('wheel', (ev) => { ev.preventDefault(); zoom(Math.exp(ev.deltaY * 0.0015)); }, { passive: false });
    canvas.addEventListener('dblclick', () => { follow.checked = false; resetView(); });
    bindInput(plots, state, () => true, () => Number(speed.value), setTime, setPlaying);
    if (typeof ResizeObserver !== 'undefined') new ResizeObserver(resize).observe(root);
    window.addEventListener('resize', resize);

    /** Show run `r` (the live page's next result) with the camera as it is; keepTime: stay at
     *  the current time where `r` has it; prev: the run before (kept for the page, not drawn). */
    function setRun(r, keepTime, prev) {
      run = r;
      state.prev = prev || null;
      scrub.min = String(run.t0);
      scrub.max = String(run.t1 > run.t0 ? run.t1 : run.t0 + 1);
      state.time = keepTime ? Math.min(Math.max(state.time, run.t0), run.t1) : run.t0;
      for (const p of plots) p.w = 0; // re-render
      state.dirty = true;
    }

    const cam = () => state.cam;
    return startPlayer(state, playback, speed, setSpeed, opts.autoplay, {
      setRun,
      get run() { return run; },
      get previous() { return state.prev || null; },
      /** Values at the current time of a few columns. */
      get sample() {
        const g = state.sample.get;
        const o = { t: state.sample.t, row: state.sample.i, contact: g('contact') > 0.5 };
        for (const k of ['x', 'y', 'z', 'roll', 'pitch', 'yaw', 'd_m', 'd_l', 'd_e', 'f_c', 'x_e', 'y_e', 'z_e']) o[k] = g(k);
        for (const h of run.scene.hud || []) for (const k of h.cols) o[k] = g(k);
        return o;
      },
      /** The camera (a copy) and setting it ({azimuth, elevation, distance, target}). */
      get camera() { return JSON.parse(JSON.stringify(state.cam)); },
      setCamera(c) { Object.assign(state.cam, c); state.dirty = true; },
      orbit,
      zoom,
      resetView,
      /** Pixel position [x, y, depth] (CSS px of the canvas) of world point p, null if not visible. */
      project(p) { return project(cam(), cameraBasis(cam()), p, run.scene.near || 0.02); },
      /** O_e of row i computed here from the joints and the pose (the effector frame's origin). */
      effectorAtRow(i) { return poses(run.scene, rowAt(run, i).get)[3].o; },
      /** The named items as drawn in the last frame: {name: {k, world?, px}}. */
      get drawn() {
        const out = {};
        if (!state.res) return out;
        for (const [name, op] of Object.entries(state.res.named)) {
          out[name] = { k: op.k, world: op.world || null, px: op.c || op.a || op.at || (op.pts && op.pts[0]) || null, depth: op.depth };
        }
        out.wallInFront = !state.res.front;
        return out;
      },
      canvas,
      redraw() { resize(); draw(); },
    });
  }

  global.AeroarmViewer3D = { runFromJson, mount, sampleAt, rowAt, poses, rotZYX, wallBasis, fitCamera, cameraBasis, project, resolve };
})(typeof window !== 'undefined' ? window : this);
