/* aeroarm viewer: animates one run of the planar ducted-fan aerial manipulator on a <canvas>, with
 * play/pause, speed, a time scrubber and time-series plots whose cursor follows the animation.
 *
 * Shared, unchanged, by every run's self-contained view.html (the CLI embeds this file with
 * include_str!) and by the live page web/index.html (web/build.sh copies it there). No network,
 * no dependencies. Its player parts (AeroarmViewer.kit: the controls, the plots' cursor, playback
 * and input) are the 3-D viewer's too (viewer3d.js, inlined after this file in a 3-D run's page).
 *
 * Data: a run is {meta, columns, scene}: meta as written by the CLI (crates/cli/src/view.rs) or the
 * wasm module (crates/wasm): scenario, controller, duration, metrics; columns named as in
 * trajectory.csv (t, x, y, theta, d_m, d_e, x_ref, y_ref, theta_c, T, F, f_m, f_e, f_c, x_e, y_e,
 * contact ...).
 *
 * The scene is not drawn from any knowledge of the vehicle here: `scene` is the display list of
 * crates/plot/src/scene.rs (the same one the GIFs are rasterized from) in its compact form —
 * `bounds` [x0, x1, y0, y1] (m), `frames` (null = world, or {x, y, th}: the channels posing a
 * moving frame), `items` (path / circle / arrow / text / series, points [frame, x, y] or
 * [frame, x, y, channel, dx, dy] = (x, y) + value * (dx, dy) in that frame; fill, stroke, lw px,
 * lwm minimum width in m, dash px, when [channel, flag], turn [channel, gain, px, py]: turned by
 * value * gain about (px, py)), `legend` [[colour, text]] and `channels` (derived values per row:
 * p_m, p_e from the kinematics). A channel is one of `channels` or a column, interpolated at the animation time.
 */
(function (global) {
  'use strict';

  const COLOR = {
    bg: '#fbfbfd',
    grid: '#e6e8ee',
    gridText: '#8a90a0',
    duct: '#3d4a5c',
    ductFill: '#5b6b82',
    fan: '#1f2733',
    hub: '#8795a8',
    vane: '#e08a1e',
    arm: '#6b7280',
    armRod: '#9aa3af',
    effector: '#111827',
    wall: '#b08d6a',
    wallFill: '#efe3d3',
    trace: '#2563eb',
    ghost: '#c7d2fe',
    setpoint: '#16a34a',
    thrust: '#7c3aed',
    flap: '#e08a1e',
    contact: '#dc2626',
    text: '#1f2937',
    muted: '#6b7280',
    cursor: '#dc2626',
    previous: '#c4c9d2',
    previousText: '#8a90a0',
  };

  /** Test seam: set `AeroarmViewer.trace` to an array and the drawing code appends what it drew
   *  with the context's real style at that moment ({k: 'series' | 'legend' | 'axes', ...}). */
  const api = { trace: null };
  function note(rec) {
    if (api.trace) api.trace.push(rec);
  }

  // ---------------------------------------------------------------------------------------------
  // Data

  function toColumn(values) {
    const a = new Float64Array(values.length);
    for (let i = 0; i < values.length; i++) {
      const v = values[i];
      a[i] = v === null || v === undefined ? NaN : v;
    }
    return a;
  }

  /** A run from the embedded JSON {meta, columns: {name: [number|null, ...]}}. */
  function runFromJson(obj) {
    const cols = {};
    for (const k of Object.keys(obj.columns)) cols[k] = toColumn(obj.columns[k]);
    return makeRun(obj.meta, cols, obj.scene);
  }

  /** A run from row-major values (the wasm module's buffer), meta.columns naming each value;
   *  meta.scene is the scene. */
  function runFromRows(meta, flat) {
    const names = meta.columns;
    const w = names.length;
    const n = Math.floor(flat.length / w);
    const cols = {};
    names.forEach((name, j) => {
      const a = new Float64Array(n);
      for (let i = 0; i < n; i++) a[i] = flat[i * w + j];
      cols[name] = a;
    });
    return makeRun(meta, cols, meta.scene);
  }

  function makeRun(meta, cols, scene) {
    for (const k of ['t', 'x', 'y', 'theta', 'd_m', 'd_e']) {
      if (!cols[k]) throw new Error('aeroarm viewer: the run has no column ' + k);
    }
    if (!scene || !scene.items) throw new Error('aeroarm viewer: the run has no scene');
    const n = cols.t.length;
    const channels = {};
    for (const k of Object.keys(scene.channels || {})) channels[k] = toColumn(scene.channels[k]);
    const t0 = n ? cols.t[0] : 0;
    const t1 = n ? cols.t[n - 1] : 0;
    return { meta, cols, n, t0, t1, scene, channels };
  }

  function col(run, name) {
    return run.cols[name];
  }

  /** Index i with t[i] <= t < t[i+1] (clamped). */
  function findIndex(run, t) {
    const ts = run.cols.t;
    let lo = 0;
    let hi = run.n - 1;
    if (t <= ts[0]) return 0;
    if (t >= ts[hi]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (ts[mid] <= t) lo = mid;
      else hi = mid;
    }
    return lo;
  }

  const SAMPLED = ['x', 'y', 'theta', 'd_m', 'd_e', 'x_ref', 'y_ref', 'theta_c', 'T', 'F', 'f_m', 'f_e', 'f_c', 'x_e', 'y_e'];

  /** The state at time t, linearly interpolated between rows. */
  function sampleAt(run, t) {
    const i = findIndex(run, t);
    const j = Math.min(i + 1, run.n - 1);
    const ts = run.cols.t;
    const u = j > i && ts[j] > ts[i] ? Math.min(Math.max((t - ts[i]) / (ts[j] - ts[i]), 0), 1) : 0;
    const s = { t: Math.min(Math.max(t, run.t0), run.t1), i };
    for (const k of SAMPLED) {
      const c = run.cols[k];
      s[k] = c ? c[i] + (c[j] - c[i]) * u : NaN;
    }
    const contact = run.cols.contact;
    s.contact = contact ? contact[u < 0.5 ? i : j] > 0.5 : s.f_c > 0;
    // the scene's derived channels
    s.ch = {};
    for (const k of Object.keys(run.channels)) {
      const c = run.channels[k];
      s.ch[k] = c[i] + (c[j] - c[i]) * u;
    }
    return s;
  }

  // ---------------------------------------------------------------------------------------------
  // The scene

  function sceneBounds(run) {
    const b = run.scene.bounds;
    return { x0: b[0], x1: b[1], y0: b[2], y1: b[3] };
  }

  function niceStep(span, count) {
    const raw = span / Math.max(count, 1);
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }

  /** Arrow from (x, y) to (x + dx, y + dy) in pixels: a round-capped shaft, a filled head. */
  function arrow(ctx, x, y, dx, dy, color, width) {
    const len = Math.hypot(dx, dy);
    if (!(len > 2)) return;
    const ux = dx / len, uy = dy / len;
    const head = Math.min(len * 0.45, width * 2 + 5);
    ctx.strokeStyle = color;
    ctx.fillStyle = color;
    ctx.lineWidth = width;
    ctx.lineCap = 'round';
    ctx.setLineDash([]);
    ctx.beginPath();
    ctx.moveTo(x, y);
    ctx.lineTo(x + dx - ux * head * 0.8, y + dy - uy * head * 0.8);
    ctx.stroke();
    ctx.lineCap = 'butt';
    ctx.beginPath();
    ctx.moveTo(x + dx, y + dy);
    ctx.lineTo(x + dx - ux * head - uy * head * 0.45, y + dy - uy * head + ux * head * 0.45);
    ctx.lineTo(x + dx - ux * head + uy * head * 0.45, y + dy - uy * head - ux * head * 0.45);
    ctx.closePath();
    ctx.fill();
  }

  /** The scene's display list at sample s, through the camera (X, Y: metres to pixels, k px/m).
   *  A generic renderer of the primitives: it knows nothing of the vehicle. */
  function drawItems(ctx, run, s, X, Y, k, prev) {
    const sc = run.scene;
    const val = (name) => {
      if (name in s.ch) return s.ch[name];
      if (name === 'contact') return s.contact ? 1 : 0;
      const v = s[name];
      return typeof v === 'number' ? v : NaN;
    };
    const poses = sc.frames.map((f) => (f ? [val(f.x), val(f.y), f.th ? val(f.th) : 0] : [0, 0, 0]));
    ctx.lineJoin = 'round';
    for (const it of sc.items) {
      if (it.when && (val(it.when[0]) > 0.5) !== it.when[1]) continue;
      const ang = it.turn ? val(it.turn[0]) * it.turn[1] : 0;
      const turn = it.turn ? [isFinite(ang) ? ang : 0, it.turn[2], it.turn[3]] : null;
      let ok = true;
      const P = (p) => {
        let lx = p[1], ly = p[2];
        if (p.length > 3) { const v = val(p[3]); lx += v * p[4]; ly += v * p[5]; }
        if (turn) {
          const c = Math.cos(turn[0]), sn = Math.sin(turn[0]);
          const ux = lx - turn[1], uy = ly - turn[2];
          lx = turn[1] + c * ux - sn * uy;
          ly = turn[2] + sn * ux + c * uy;
        }
        const f = poses[p[0]];
        const c = Math.cos(f[2]), sn = Math.sin(f[2]);
        const q = [X(f[0] + c * lx - sn * ly), Y(f[1] + sn * lx + c * ly)];
        if (!isFinite(q[0]) || !isFinite(q[1])) ok = false;
        return q;
      };
      const stroke = () => {
        if (!it.stroke) return;
        ctx.strokeStyle = it.stroke;
        ctx.lineWidth = Math.max(it.lw || 1, (it.lwm || 0) * k);
        ctx.lineCap = 'butt';
        ctx.setLineDash(it.dash ? [it.dash, it.dash] : []);
        ctx.stroke();
        ctx.setLineDash([]);
      };
      if (it.k === 'path') {
        const pts = it.p.map(P);
        if (!ok) continue;
        ctx.beginPath();
        pts.forEach((q, i) => (i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1])));
        if (it.closed) {
          ctx.closePath();
          if (it.fill) { ctx.fillStyle = it.fill; ctx.fill(); }
        }
        stroke();
      } else if (it.k === 'circle') {
        const c = P(it.c);
        if (!ok) continue;
        ctx.beginPath();
        ctx.arc(c[0], c[1], it.r * k, 0, 2 * Math.PI);
        if (it.fill) { ctx.fillStyle = it.fill; ctx.fill(); }
        stroke();
      } else if (it.k === 'arrow') {
        const a = P(it.a), b = P(it.b);
        if (!ok) continue;
        arrow(ctx, a[0], a[1], b[0] - a[0], b[1] - a[1], it.fill || it.stroke, it.w);
      } else if (it.k === 'text') {
        const a = P(it.at);
        if (!ok) continue;
        ctx.fillStyle = it.fill || COLOR.text;
        ctx.font = it.size + 'px sans-serif';
        ctx.textAlign = it.right ? 'right' : 'left';
        ctx.fillText(it.text, a[0] + it.off[0], a[1] + it.off[1]);
        ctx.textAlign = 'left';
      } else if (it.k === 'series') {
        const xs = run.cols[it.x], ys = run.cols[it.y];
        if (!xs || !ys) continue;
        if (!it.upto && prev && prev.n && prev.cols[it.x] && prev.cols[it.y]) {
          // the previous run (live page) in grey, under the trace
          ctx.strokeStyle = COLOR.previous;
          ctx.lineWidth = 2.5;
          polyline(ctx, prev.cols[it.x], prev.cols[it.y], 0, prev.n - 1, X, Y);
        }
        ctx.strokeStyle = it.stroke;
        ctx.lineWidth = it.lw;
        ctx.setLineDash(it.dash ? [it.dash, it.dash] : []);
        if (it.upto) polyline(ctx, xs, ys, 0, s.i, X, Y, s[it.x], s[it.y]);
        else polyline(ctx, xs, ys, 0, run.n - 1, X, Y);
        ctx.setLineDash([]);
      }
    }
  }

  /** Draw the scene at sample s. view: {x0, x1, y0, y1} in metres (fit) or null (follow). */
  function drawScene(canvas, run, s, opts) {
    const ctx = canvas.getContext('2d');
    const dpr = opts.dpr || 1;
    const W = canvas.width / dpr, H = canvas.height / dpr;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = COLOR.bg;
    ctx.fillRect(0, 0, W, H);
    if (!run || !run.n) {
      ctx.fillStyle = COLOR.muted;
      ctx.font = '14px sans-serif';
      ctx.fillText('no data', 20, 30);
      return;
    }
    // camera: the whole run to scale, or following the UAV
    let bx = opts.bounds;
    if (opts.follow) {
      const span = 1.6;
      bx = { x0: s.x - span / 2, x1: s.x + span / 2, y0: s.y - 0.45, y1: s.y + 0.55 };
    }
    const k = Math.min(W / (bx.x1 - bx.x0), H / (bx.y1 - bx.y0));
    const cx = (bx.x0 + bx.x1) / 2, cy = (bx.y0 + bx.y1) / 2;
    const ox = W / 2 - cx * k, oy = H / 2 + cy * k;
    const wx0 = -ox / k, wx1 = (W - ox) / k, wy0 = (oy - H) / k, wy1 = oy / k;
    const X = (x) => ox + x * k, Y = (y) => oy - y * k;

    // grid in metres (tick i at i * step: no accumulated rounding, no "-0.0")
    const step = niceStep(wx1 - wx0, 10);
    const dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    const ticks = (a, b) => {
      const v = [];
      for (let i = Math.ceil(a / step - 1e-9); i * step <= b + 1e-9 * step; i++) v.push(i * step);
      return v;
    };
    const xt = ticks(wx0, wx1), yt = ticks(wy0, wy1);
    ctx.strokeStyle = COLOR.grid;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (const x of xt) { ctx.moveTo(Math.round(X(x)) + 0.5, 0); ctx.lineTo(Math.round(X(x)) + 0.5, H); }
    for (const y of yt) { ctx.moveTo(0, Math.round(Y(y)) + 0.5); ctx.lineTo(W, Math.round(Y(y)) + 0.5); }
    ctx.stroke();

    // the scene's display list
    drawItems(ctx, run, s, X, Y, k, opts.prev);

    // tick labels on top of the scene, in two gutters that the overlays (HUD, scale bar, legend)
    // keep clear of: the y labels in a column at the left, the x labels in a row at the bottom
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.font = '10px sans-serif';
    ctx.textAlign = 'left';
    const GB = 16; // bottom row: x labels, baseline H - 4
    let gl = 0; // left column width: the widest y label
    for (const y of yt) gl = Math.max(gl, ctx.measureText(fmt(y, dec)).width);
    gl = Math.ceil(gl) + 8;
    const label = (text, x, y) => {
      const w = ctx.measureText(text).width;
      ctx.fillStyle = 'rgba(251,251,253,0.8)';
      ctx.fillRect(x - 1, y - 9, w + 2, 11);
      ctx.fillStyle = COLOR.gridText;
      ctx.fillText(text, x, y);
    };
    for (const x of xt) {
      const px = X(x) + 2;
      if (px + ctx.measureText(fmt(x, dec)).width > W - 2) continue;
      label(fmt(x, dec), px, H - 4);
    }
    for (const y of yt) {
      const py = Y(y) - 2;
      if (py < 10 || py > H - GB - 2) continue; // the bottom row belongs to the x labels
      label(fmt(y, dec), 3, py);
    }

    // overlay text (screen frame)
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const deg = 180 / Math.PI;
    const lines = [
      't = ' + s.t.toFixed(2) + ' s',
      'x = ' + fmt(s.x, 3) + ' m   y = ' + fmt(s.y, 3) + ' m   \u03b8 = ' + fmt(s.theta * deg, 2) + '\u00b0',
      'd_m = ' + fmt(s.d_m, 3) + ' m   d_e = ' + fmt(s.d_e, 3) + ' m',
      'T = ' + fmt(s.T, 2) + ' N   F = ' + fmt(s.F, 2) + ' N   f_c = ' + fmt(s.f_c, 3) + ' N' + (s.contact ? '   in contact' : ''),
    ];
    ctx.font = '12px ui-monospace, Menlo, Consolas, monospace';
    let tw = 0;
    for (const l of lines) tw = Math.max(tw, ctx.measureText(l).width);
    const hx = gl + 2; // right of the y labels
    ctx.fillStyle = 'rgba(255,255,255,0.85)';
    ctx.fillRect(hx, 8, tw + 16, lines.length * 16 + 10);
    ctx.fillStyle = COLOR.text;
    lines.forEach((l, i) => ctx.fillText(l, hx + 8, 24 + i * 16));
    // scale bar, above the x labels and right of the y labels
    const bar = niceStep((wx1 - wx0) * 0.5, 4);
    const bx0 = gl + 8, byy = H - GB - 10;
    ctx.strokeStyle = COLOR.text;
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(bx0, byy - 4); ctx.lineTo(bx0, byy); ctx.lineTo(bx0 + bar * k, byy); ctx.lineTo(bx0 + bar * k, byy - 4);
    ctx.stroke();
    ctx.fillStyle = COLOR.text;
    ctx.font = '11px sans-serif';
    ctx.fillText(fmt(bar, 2) + ' m', bx0 + bar * k + 6, byy);
    // legend (the scene's)
    const legend = run.scene.legend || [];
    ctx.font = '11px sans-serif';
    let lw = 0;
    for (const [, l] of legend) lw = Math.max(lw, ctx.measureText(l).width);
    const lx = W - lw - 40, ly = H - GB - legend.length * 15 - 8; // above the x labels
    ctx.fillStyle = 'rgba(255,255,255,0.85)';
    ctx.fillRect(lx - 8, ly - 6, lw + 44, legend.length * 15 + 10);
    legend.forEach(([c, l], i) => {
      ctx.fillStyle = c;
      ctx.fillRect(lx, ly + i * 15 + 3, 18, 4);
      ctx.fillStyle = COLOR.text;
      ctx.fillText(l, lx + 24, ly + i * 15 + 9);
    });
  }

  function fmt(v, d) {
    if (!isFinite(v)) return '\u2013';
    const s = v.toFixed(d);
    return s === '-' + (0).toFixed(d) ? (0).toFixed(d) : s;
  }

  /** Polyline of (X(xs[i]), Y(ys[i])) for i in [i0, i1] (plus an optional end point), skipping
   *  points closer than a pixel to the previous one. */
  function polyline(ctx, xs, ys, i0, i1, X, Y, xe, ye) {
    ctx.beginPath();
    let started = false, lx = 0, ly = 0;
    for (let i = i0; i <= i1; i++) {
      const x = X(xs[i]), y = Y(ys[i]);
      if (!isFinite(x) || !isFinite(y)) { started = false; continue; }
      if (!started) { ctx.moveTo(x, y); started = true; lx = x; ly = y; continue; }
      if (Math.abs(x - lx) < 1 && Math.abs(y - ly) < 1 && i < i1) continue;
      ctx.lineTo(x, y); lx = x; ly = y;
    }
    if (started && xe !== undefined && isFinite(xe) && isFinite(ye)) ctx.lineTo(X(xe), Y(ye));
    ctx.stroke();
  }

  // ---------------------------------------------------------------------------------------------
  // Time-series plots

  // each series: [column, colour, label, dashed]; a dashed green line is what the controller
  // asks for (x*, y*, the commanded attitude theta_c), a solid one what the plant does
  const PLOTS = [
    { title: 'x [m]', series: [['x', COLOR.trace, 'x', false], ['x_ref', COLOR.setpoint, 'x*', true]] },
    { title: 'y [m]', series: [['y', COLOR.trace, 'y', false], ['y_ref', COLOR.setpoint, 'y*', true]] },
    { title: '\u03b8 [deg]', scale: 180 / Math.PI, series: [['theta', COLOR.trace, '\u03b8', false], ['theta_c', COLOR.setpoint, '\u03b8_c', true]] },
    { title: 'f_c [N]', series: [['f_c', COLOR.contact, 'f_c', false]] },
  ];

  /** Value range of the plot's series over the run (and over the whole of `prev`). */
  function plotRange(run, p, prev) {
    let lo = Infinity, hi = -Infinity;
    const sc = p.scale || 1;
    const scan = (r, names, t1) => {
      for (const name of names) {
        const c = r.cols[name];
        if (!c) continue;
        for (let i = 0; i < c.length; i++) {
          if (r.cols.t[i] > t1) break;
          const v = c[i] * sc;
          if (isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
        }
      }
    };
    scan(run, p.series.map((s) => s[0]), Infinity);
    if (prev && prev.n) scan(prev, [p.series[0][0]], Infinity);
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9 * Math.max(1, Math.abs(hi))) { const d = Math.max(Math.abs(hi) * 0.1, 0.1); lo -= d; hi += d; }
    const pad = (hi - lo) * 0.08;
    return [lo - pad, hi + pad];
  }

  /** One series, with at most a min/max pair per pixel column. */
  function drawSeries(ctx, run, name, sc, X, Y) {
    const c = run.cols[name];
    if (!c) return;
    const tcol = run.cols.t;
    ctx.beginPath();
    let started = false, colX = -1, mn = 0, mx = 0, last = 0;
    const flush = () => { if (colX >= 0) { ctx.lineTo(colX, Y(mn)); ctx.lineTo(colX, Y(mx)); ctx.lineTo(colX, Y(last)); } };
    for (let i = 0; i < run.n; i++) {
      const v = c[i] * sc;
      if (!isFinite(v)) { flush(); colX = -1; started = false; continue; }
      const xx = Math.round(X(tcol[i]));
      if (!started) { ctx.moveTo(xx, Y(v)); started = true; colX = xx; mn = mx = last = v; continue; }
      if (xx === colX) { if (v < mn) mn = v; if (v > mx) mx = v; last = v; continue; }
      flush();
      colX = xx; mn = mx = last = v;
    }
    flush();
    ctx.stroke();
  }

  const PM = { l: 46, r: 10, t: 18, b: 18 };
  const DASH = [5, 4];

  /** The static part of a plot (axes, series) into an offscreen canvas. */
  function renderPlot(off, run, p, W, H, dpr, prev) {
    off.width = Math.max(1, Math.round(W * dpr));
    off.height = Math.max(1, Math.round(H * dpr));
    const ctx = off.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, W, H);
    const [lo, hi] = plotRange(run, p, prev);
    const x0 = PM.l, x1 = W - PM.r, y0 = PM.t, y1 = H - PM.b;
    // the time axis spans the previous run too: a run that failed early does not cut it short
    const T0 = prev && prev.n ? Math.min(run.t0, prev.t0) : run.t0;
    const T1 = Math.max(run.t1, prev && prev.n ? prev.t1 : -Infinity, T0 + 1e-9);
    const X = (t) => x0 + (t - T0) / (T1 - T0) * (x1 - x0);
    const Y = (v) => y1 - (v - lo) / (hi - lo) * (y1 - y0);
    note({ k: 'axes', plot: p.title, T0, T1, x0, x1, y0, y1, lo, hi });
    ctx.strokeStyle = COLOR.grid;
    ctx.fillStyle = COLOR.gridText;
    ctx.font = '10px sans-serif';
    ctx.lineWidth = 1;
    const vs = niceStep(hi - lo, 4);
    const vd = Math.max(0, -Math.floor(Math.log10(vs) + 1e-9));
    ctx.beginPath();
    for (let i = Math.ceil(lo / vs - 1e-9); i * vs <= hi; i++) {
      const v = i * vs;
      const yy = Math.round(Y(v)) + 0.5;
      ctx.moveTo(x0, yy); ctx.lineTo(x1, yy);
      ctx.fillText(fmt(v, vd), 2, yy + 3);
    }
    const ts = niceStep(T1 - T0, 6);
    const td = Math.max(0, -Math.floor(Math.log10(ts) + 1e-9));
    for (let i = Math.ceil(T0 / ts - 1e-9); i * ts <= T1 + 1e-9 * ts; i++) {
      const t = i * ts;
      const xx = Math.round(X(t)) + 0.5;
      ctx.moveTo(xx, y0); ctx.lineTo(xx, y1);
      ctx.fillText(fmt(t, td), xx - 6, H - 5);
    }
    // the time axis' label, in the corner under the value labels
    ctx.fillText('t [s]', 2, H - 5);
    ctx.stroke();
    ctx.strokeStyle = '#c9cdd6';
    ctx.strokeRect(x0 + 0.5, y0 + 0.5, x1 - x0 - 1, y1 - y0 - 1);
    ctx.save();
    ctx.beginPath(); ctx.rect(x0, y0, x1 - x0, y1 - y0); ctx.clip();
    const sc = p.scale || 1;
    if (prev && prev.n) {
      // the previous run (live page), under the current one
      ctx.strokeStyle = COLOR.previous;
      ctx.lineWidth = 2.2;
      ctx.setLineDash([]);
      drawSeries(ctx, prev, p.series[0][0], sc, X, Y);
      note({ k: 'series', plot: p.title, name: p.series[0][0], prev: true, stroke: ctx.strokeStyle, dash: ctx.getLineDash(), t1: prev.t1 });
    }
    for (const [name, color, , dashed] of p.series) {
      ctx.strokeStyle = color;
      ctx.lineWidth = dashed ? 1.4 : 1.6;
      ctx.setLineDash(dashed ? DASH : []);
      drawSeries(ctx, run, name, sc, X, Y);
      if (run.cols[name]) note({ k: 'series', plot: p.title, name, prev: false, stroke: ctx.strokeStyle, dash: ctx.getLineDash(), t1: run.t1 });
    }
    ctx.setLineDash([]);
    ctx.restore();
    ctx.fillStyle = COLOR.text;
    ctx.font = 'bold 11px sans-serif';
    ctx.fillText(p.title, x0 + 4, 12);
    if (prev && prev.n) {
      const w = ctx.measureText(p.title).width;
      ctx.font = '11px sans-serif';
      ctx.fillStyle = COLOR.previousText;
      ctx.fillText('grey: previous run', x0 + 14 + w, 12);
    }
    return { X, Y, lo, hi, T0, T1 };
  }

  // ---------------------------------------------------------------------------------------------
  // The player's parts, shared with the 3-D viewer (viewer3d.js, loaded after this file in a 3-D
  // run's view.html, uses them as AeroarmViewer.kit)

  const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4, 8, 16];

  function el(tag, attrs, parent) {
    const e = document.createElement(tag);
    for (const k of Object.keys(attrs || {})) {
      if (k === 'text') e.textContent = attrs[k];
      else e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  }

  /** The speed menu in `bar`: the `speeds` (with `want` added when missing), `want` chosen.
   *  setSpeed(v) chooses v, adding it to the menu when it is not there. */
  function speedControl(bar, speeds, want) {
    const label = el('label', { class: 'aa-speed-label' }, bar);
    label.appendChild(document.createTextNode('speed '));
    const select = el('select', { class: 'aa-speed' }, label);
    const list = speeds.includes(want) ? speeds.slice() : speeds.concat([want]).sort((a, b) => a - b);
    for (const v of list) el('option', { value: String(v), text: v + '\u00d7' }, select);
    select.value = String(want);
    function setSpeed(v) {
      v = Number(v);
      if (!(v > 0) || !isFinite(v)) return;
      if (![...select.options].some((o) => Number(o.value) === v)) {
        const after = [...select.options].find((o) => Number(o.value) > v) || null;
        select.insertBefore(el('option', { value: String(v), text: v + '\u00d7' }), after);
      }
      select.value = [...select.options].find((o) => Number(o.value) === v).value;
    }
    return { select, setSpeed };
  }

  /** Size canvas `c`'s pixels to its CSS box at `dpr`; whether they changed. */
  function fitCanvas(c, dpr) {
    const w = Math.max(1, Math.round(c.clientWidth * dpr)), h = Math.max(1, Math.round(c.clientHeight * dpr));
    if (c.width !== w || c.height !== h) { c.width = w; c.height = h; return true; }
    return false;
  }

  /** A canvas per plot definition in `wrap`, each with its offscreen copy of the static plot. */
  function plotCanvases(wrap, defs) {
    return defs.map((p) => ({ def: p, canvas: el('canvas', { class: 'aa-plot', 'aria-label': 'plot of ' + p.title }, wrap), off: document.createElement('canvas'), axes: null, w: 0, h: 0 }));
  }

  /** Plot `p` (H CSS px high) copied from its offscreen canvas, with the time cursor at `t`;
   *  returns the context (legend font set) and the cursor's x. */
  function plotWithCursor(p, dpr, t, H) {
    const ctx = p.canvas.getContext('2d');
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(p.off, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const xx = Math.round(p.axes.X(t)) + 0.5;
    ctx.strokeStyle = COLOR.cursor;
    ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(xx, PM.t); ctx.lineTo(xx, H - PM.b); ctx.stroke();
    ctx.font = '11px ui-monospace, Menlo, Consolas, monospace';
    return { ctx, xx };
  }

  /** The playback of `state` ({time, playing, lastWall, dirty}): run() the run shown (or null),
   *  speed() its speed, loop() whether the end starts over, draw() a frame. Returns setTime and
   *  setPlaying, and starts the animation frames. */
  function transport(state, run, speed, loop, draw) {
    function setTime(t) {
      if (!isFinite(t)) return; // e.g. #t=abc: keep the current time rather than show NaN
      const r = run();
      state.time = r ? Math.min(Math.max(t, r.t0), r.t1) : 0;
      state.dirty = true;
    }
    function setPlaying(p) {
      const r = run();
      if (p && r && state.time >= r.t1) state.time = r.t0;
      state.playing = p;
      state.lastWall = null;
      state.dirty = true;
    }
    function tick(now) {
      const r = run();
      if (state.playing && r) {
        if (state.lastWall !== null) {
          const dt = Math.min((now - state.lastWall) / 1000, 0.1);
          state.time += dt * speed();
          if (state.time >= r.t1) {
            if (loop()) state.time = r.t0;
            else { state.time = r.t1; state.playing = false; }
          }
          state.dirty = true;
        }
        state.lastWall = now;
      } else {
        state.lastWall = null;
      }
      if (state.dirty) draw();
      requestAnimationFrame(tick);
    }
    return { setTime, setPlaying, start() { requestAnimationFrame(tick); } };
  }

  /** Dragging on a plot seeks (when it has axes and ready() holds); space plays/pauses and the
   *  arrows step 0.1 s times the speed (outside form fields). */
  function bindInput(plots, state, ready, speed, setTime, setPlaying) {
    for (const p of plots) {
      const seek = (ev) => {
        if (!p.axes || !ready()) return;
        const rect = p.canvas.getBoundingClientRect();
        const f = (ev.clientX - rect.left - PM.l) / Math.max(rect.width - PM.l - PM.r, 1);
        setTime(p.axes.T0 + f * (p.axes.T1 - p.axes.T0));
      };
      p.canvas.addEventListener('pointerdown', (ev) => { seek(ev); p.canvas.setPointerCapture(ev.pointerId); });
      p.canvas.addEventListener('pointermove', (ev) => { if (ev.buttons & 1) seek(ev); });
    }
    document.addEventListener('keydown', (ev) => {
      const tag = (ev.target && ev.target.tagName) || '';
      if (tag === 'INPUT' || tag === 'SELECT' || tag === 'TEXTAREA' || tag === 'BUTTON') return;
      if (ev.key === ' ') { setPlaying(!state.playing); ev.preventDefault(); }
      else if (ev.key === 'ArrowRight') setTime(state.time + 0.1 * speed());
      else if (ev.key === 'ArrowLeft') setTime(state.time - 0.1 * speed());
    });
  }

  /** Show the first frame, play when `autoplay`, start the animation frames, and return the
   *  viewer's API: the playback's part (time, speed, play/pause, frames) and `extra`'s. */
  function startPlayer(state, play, speedSel, setSpeed, autoplay, extra) {
    extra.redraw();
    if (autoplay) play.setPlaying(true);
    play.start();
    const api = {
      setTime: play.setTime,
      /** Playback speed (simulated s per s); a value not in the list is added to it. */
      setSpeed,
      get speed() { return Number(speedSel.value); },
      play() { play.setPlaying(true); },
      pause() { play.setPlaying(false); },
      get playing() { return state.playing; },
      get time() { return state.time; },
      get frames() { return state.frames; },
    };
    return Object.defineProperties(api, Object.getOwnPropertyDescriptors(extra));
  }

  const KIT = { toColumn, niceStep, arrow, fmt, el, speedControl, fitCanvas, plotCanvases, plotWithCursor, transport, bindInput, startPlayer, PM };

  // ---------------------------------------------------------------------------------------------
  // The player

  /** Build the viewer inside `root` and show `run`. opts: {autoplay, speed}. */
  function mount(root, run, opts) {
    opts = opts || {};
    root.classList.add('aa-viewer');
    const sceneWrap = el('div', { class: 'aa-scene-wrap' }, root);
    const canvas = el('canvas', { class: 'aa-scene', 'aria-label': 'animation of the aerial manipulator' }, sceneWrap);
    const bar = el('div', { class: 'aa-controls' }, root);
    const play = el('button', { class: 'aa-play', type: 'button', title: 'play / pause (space)' }, bar);
    const { select: speed, setSpeed } = speedControl(bar, SPEEDS, Number(opts.speed) > 0 ? Number(opts.speed) : 2);
    const scrub = el('input', { class: 'aa-scrub', type: 'range', min: '0', max: '1', step: 'any', value: '0', 'aria-label': 'time' }, bar);
    const clock = el('span', { class: 'aa-clock' }, bar);
    const followLabel = el('label', {}, bar);
    const follow = el('input', { type: 'checkbox', class: 'aa-follow' }, followLabel);
    followLabel.appendChild(document.createTextNode(' follow'));
    const loopLabel = el('label', {}, bar);
    const loop = el('input', { type: 'checkbox', class: 'aa-loop' }, loopLabel);
    loop.checked = true;
    loopLabel.appendChild(document.createTextNode(' loop'));
    const plotsWrap = el('div', { class: 'aa-plots' }, root);
    const plots = plotCanvases(plotsWrap, PLOTS);

    const state = {
      run: null, prev: null, followChosen: false, time: 0, playing: false, bounds: null, dpr: 1, frames: 0, dirty: true, lastWall: null, sample: null,
    };

    function setRun(r, keepTime, prev) {
      state.run = r;
      state.prev = prev || null;
      state.bounds = r && r.n ? sceneBounds(r) : { x0: -1, x1: 1, y0: 0, y1: 2 };
      // a run that wanders far would shrink the UAV to a few pixels: follow it instead (until
      // the user chooses)
      const b = state.bounds;
      if (!state.followChosen) follow.checked = Math.max(b.x1 - b.x0, b.y1 - b.y0) > 6;
      const t0 = r ? r.t0 : 0, t1 = r ? r.t1 : 1;
      scrub.min = String(t0);
      scrub.max = String(t1 > t0 ? t1 : t0 + 1);
      state.time = keepTime ? Math.min(Math.max(state.time, t0), t1) : t0;
      for (const p of plots) p.w = 0; // re-render
      state.dirty = true;
    }

    function resize() {
      const dpr = window.devicePixelRatio || 1;
      state.dpr = dpr;
      fitCanvas(canvas, dpr);
      for (const p of plots) if (fitCanvas(p.canvas, dpr)) p.w = 0;
      state.dirty = true;
    }

    function drawPlots() {
      const r = state.run;
      for (const p of plots) {
        const W = p.canvas.width / state.dpr, H = p.canvas.height / state.dpr;
        if (!r || !r.n) continue;
        if (p.w !== W || p.h !== H) { p.axes = renderPlot(p.off, r, p.def, W, H, state.dpr, state.prev); p.w = W; p.h = H; }
        const { ctx, xx } = plotWithCursor(p, state.dpr, state.sample.t, H);
        // legend, top right: a sample of each series' line, its label and its value at the cursor
        const sc = p.def.scale || 1;
        let tx = W - PM.r - 4;
        for (let k = p.def.series.length - 1; k >= 0; k--) {
          const [name, color, label, dashed] = p.def.series[k];
          const v = state.sample[name] * sc;
          if (!r.cols[name]) continue;
          const text = label + ' = ' + fmt(v, Math.abs(v) >= 100 ? 1 : 3);
          const w = ctx.measureText(text).width;
          tx -= w;
          ctx.fillStyle = color;
          ctx.fillText(text, tx, 12);
          tx -= 22;
          ctx.strokeStyle = color;
          ctx.lineWidth = dashed ? 1.4 : 1.6;
          ctx.setLineDash(dashed ? DASH : []);
          ctx.beginPath(); ctx.moveTo(tx, 8.5); ctx.lineTo(tx + 18, 8.5); ctx.stroke();
          note({ k: 'legend', plot: p.def.title, name, label, stroke: ctx.strokeStyle, dash: ctx.getLineDash(), x: tx, w: 18 + 4 + w });
          ctx.setLineDash([]);
          tx -= 12;
          if (isFinite(v)) {
            ctx.beginPath(); ctx.arc(xx, p.axes.Y(v), 2.5, 0, 2 * Math.PI); ctx.fill();
          }
        }
      }
    }

    function draw() {
      const r = state.run;
      state.sample = r && r.n ? sampleAt(r, state.time) : null;
      drawScene(canvas, r, state.sample, { dpr: state.dpr, bounds: state.bounds, follow: follow.checked, prev: state.prev });
      if (state.sample) drawPlots();
      scrub.value = String(state.time);
      const t1 = r ? r.t1 : 0;
      clock.textContent = 't = ' + state.time.toFixed(2) + ' / ' + t1.toFixed(2) + ' s';
      play.textContent = state.playing ? '\u275a\u275a Pause' : '\u25b6 Play';
      state.frames++;
      state.dirty = false;
    }

    const playback = transport(state, () => state.run, () => Number(speed.value), () => loop.checked, draw);
    const { setTime, setPlaying } = playback;

    play.addEventListener('click', () => setPlaying(!state.playing));
    scrub.addEventListener('input', () => setTime(Number(scrub.value)));
    follow.addEventListener('change', () => { state.followChosen = true; state.dirty = true; });
    bindInput(plots, state, () => !!state.run, () => Number(speed.value), setTime, setPlaying);
    if (typeof ResizeObserver !== 'undefined') new ResizeObserver(resize).observe(root);
    window.addEventListener('resize', resize);

    setRun(run);
    return startPlayer(state, playback, speed, setSpeed, opts.autoplay, {
      /** Show run `r`; keepTime: stay at the current time; prev: a run drawn in grey beneath. */
      setRun(r, keepTime, prev) { setRun(r, keepTime, prev); },
      get run() { return state.run; },
      get previous() { return state.prev; },
      get sample() { return state.sample; },
      canvas,
      /** Draw now (tests and screenshots do not wait for an animation frame). */
      redraw() { resize(); draw(); },
    });
  }

  global.AeroarmViewer = {
    runFromJson, runFromRows, mount, sampleAt, drawScene, sceneBounds, col, kit: KIT,
    get trace() { return api.trace; },
    set trace(v) { api.trace = v; },
  };
})(typeof window !== 'undefined' ? window : this);
