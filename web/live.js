/* aeroarm live page, of either plant family: controls -> scenario overrides (TOML) -> the wasm
 * simulation (worker.js) -> the shared viewer (viewer.js; viewer3d.js for the 3-D page). No physics
 * here: every number drawn comes from aeroarm-sim. The page says its family on <body
 * data-family="3d"> (the 3-D page, 3d.html); without it, the planar page (index.html). One code
 * for both: a family adds its sliders, its base scenario, its overrides, its viewer and its line
 * of metrics (FAMILIES below).
 *
 * For tests and scripts, window.aeroarmLive holds the state: runs (completed simulations),
 * lastStatus, lastMs, lastScenario (the merged TOML the CLI reproduces), lastMeta, viewer.
 */
(function () {
  'use strict';
  const $ = (id) => document.getElementById(id);
  const DEG = 180 / Math.PI;

  function fmt(v, d, unit) {
    return typeof v === 'number' && isFinite(v) ? v.toFixed(d) + (unit ? ' ' + unit : '') : '\u2013';
  }

  /** A TOML float: always with a decimal point or an exponent. */
  function tomlFloat(v) {
    let s = String(v);
    if (!/[.eE]/.test(s)) s += '.0';
    return s;
  }

  // Per family: slider id -> [section of meta.values, key, decimals shown, logarithmic, shown as
  // value * scale]; the selects; the base scenario ('' = the module's planar docking; the 3-D page
  // takes the module's 3-D docking scenario); the TOML of the sections the controls set; the viewer
  // of a result; the status line of a finished run.
  // the controls both families have: the gains of eqs. (9), (18), (22) and the wall's stiffness
  const GAINS = {
    epsilon: ['controller', 'epsilon', 2, false],
    epsilon_m: ['controller', 'epsilon_m', 2, false],
    kp: ['controller', 'kp', 0, false],
    kd: ['controller', 'kd', 2, false],
    stiffness: ['contact', 'stiffness', 0, true],
  };
  const FAMILIES = {
    planar: {
      sliders: {
        ...GAINS,
        wall_x: ['contact', 'wall_x', 3, false],
      },
      selects: ['kind', 'model', 'duration', 'step'],
      base: () => '',
      sections(lines) {
        return [
          '[plant]', 'model = "' + $('model').value + '"',
          '[controller]', 'kind = "' + $('kind').value + '"', ...lines.controller,
          '[contact]', ...lines.contact,
        ];
      },
      setSelects(values) { $('model').value = values.plant.model; },
      mount: (root, run) => AeroarmViewer.mount(root, run, { autoplay: true, speed: 4 }),
      run: (meta, rows) => AeroarmViewer.runFromRows(meta, rows),
      line: (k) => 'max position error ' + fmt(k.max_position_error, 4, 'm') + ' \u00b7 max |\u03b8| ' +
        fmt(k.max_abs_theta * DEG, 2, '\u00b0'),
    },
    '3d': {
      sliders: {
        ...GAINS,
        wall_yaw: ['wall_pose', 'yaw', 1, false, DEG],
        wall_inclination: ['wall_pose', 'inclination', 1, false, DEG],
        wall_distance: ['wall_pose', 'distance', 3, false],
      },
      selects: ['kind', 'duration', 'step'],
      base: () => live.docking3d,
      sections(lines, vals, values) {
        // the pose -> the plane (crates/wasm/src/spatial.rs): n = [-cos(i) cos(y), -cos(i) sin(y),
        // sin(i)] into the free side, the point `distance` from the origin against n
        const p = vals.wall_pose;
        const [y, i, d] = [p.yaw, p.inclination, p.distance];
        const n = [-Math.cos(i) * Math.cos(y), -Math.cos(i) * Math.sin(y), Math.sin(i)];
        const o = values.wall_pose.origin;
        const q = o.map((ok, k) => ok - d * n[k]);
        const vec = (a) => '[' + a.map((x) => tomlFloat(Number(x.toPrecision(15)) + 0)).join(', ') + ']';
        return [
          '[controller]', 'kind = "' + $('kind').value + '"', ...lines.controller,
          '[contact]', ...lines.contact, 'wall_point = ' + vec(q), 'wall_normal = ' + vec(n),
        ];
      },
      setSelects() {},
      mount: (root, run) => AeroarmViewer3D.mount(root, run, { autoplay: true, speed: 2 }),
      run: (meta, rows) => {
        const names = meta.columns, w = names.length, n = w ? rows.length / w : 0;
        const columns = {};
        names.forEach((name, j) => {
          const c = new Array(n);
          for (let r = 0; r < n; r++) c[r] = rows[r * w + j];
          columns[name] = c;
        });
        return AeroarmViewer3D.runFromJson({ meta, columns, scene: meta.scene });
      },
      line: (k) => 'max position error ' + fmt(k.max_position_error, 4, 'm') + ' \u00b7 max tilt ' +
        fmt(k.max_tilt * DEG, 2, '\u00b0') + ' \u00b7 max yaw error ' + fmt(k.max_yaw_error * DEG, 2, '\u00b0'),
    },
  };
  const family = FAMILIES[document.body.dataset.family === '3d' ? '3d' : 'planar'];
  const SLIDERS = family.sliders;

  const live = {
    ready: false, runs: 0, requested: 0, lastStatus: null, lastMs: NaN, lastScenario: '', lastMeta: null,
    viewer: null, error: null, overrides: '',
  };
  window.aeroarmLive = live;

  let base = null; // meta.values of the base scenario
  let busy = false;
  let pending = null;
  let timer = null;
  let downloadUrl = null;
  let shown = null; // the run on screen
  let previous = null; // the one before, drawn in grey beneath

  function sliderValue(id) {
    const [, , , log] = SLIDERS[id];
    const v = Number($(id).value);
    if (!log) return v;
    const k = Math.pow(10, v);
    const p = Math.pow(10, Math.floor(Math.log10(k)) - 2); // 3 significant digits
    return Math.round(k / p) * p;
  }

  function showValues() {
    for (const id of Object.keys(SLIDERS)) {
      const d = SLIDERS[id][2];
      document.querySelector('output[for="' + id + '"]').textContent = sliderValue(id).toFixed(d);
    }
  }

  function setControls(values) {
    for (const id of Object.keys(SLIDERS)) {
      const [sec, key, , log, scale] = SLIDERS[id];
      const v = values[sec][key] * (scale || 1);
      $(id).value = String(log ? Math.log10(Math.max(v, 1e-9)) : v);
    }
    $('kind').value = values.controller.kind;
    family.setSelects(values);
    const dur = String(values.duration);
    if (![...$('duration').options].some((o) => o.value === dur)) $('duration').add(new Option(dur + ' s', dur), 0);
    $('duration').value = dur;
    const step = String(values.sim.step);
    if (![...$('step').options].some((o) => Number(o.value) === values.sim.step)) $('step').add(new Option(step + ' s', step), 0);
    $('step').value = [...$('step').options].find((o) => Number(o.value) === values.sim.step).value;
    showValues();
  }

  /** The page's controls as TOML merged over the base scenario. */
  function overrides() {
    // the sliders' values by section, in their units (`scale` undone), and as TOML lines
    const vals = {}, lines = {};
    for (const id of Object.keys(SLIDERS)) {
      const [sec, key, , , scale] = SLIDERS[id];
      const v = sliderValue(id);
      (vals[sec] = vals[sec] || {})[key] = scale ? v / scale : v;
      (lines[sec] = lines[sec] || []).push(key + ' = ' + tomlFloat(v));
    }
    return [
      'duration = ' + tomlFloat(Number($('duration').value)),
      ...family.sections(lines, vals, base),
      '[sim]', 'step = ' + tomlFloat(Number($('step').value)),
      '',
    ].join('\n');
  }

  /** Why the page cannot run (shown in #status), with how to serve it when opened from disk. */
  const SERVE_HINT = 'the live page must be served over http, not opened from a file: ' +
    'python3 -m http.server --bind 127.0.0.1 --directory web 8000 (or node web/tests/serve.mjs 8000), ' +
    'then open http://127.0.0.1:8000/ (docs/viewer.md)';
  function fail(what, e) {
    live.error = String(e && e.message ? e.message : e).replace(/\.$/, '');
    const hint = location.protocol === 'file:' ? '; ' + SERVE_HINT : '';
    status('failed', what + ': ' + live.error + hint);
  }

  // From file:// Chromium refuses the worker outright (SecurityError) and other browsers refuse
  // its fetch of aeroarm.wasm: either way say so on the page instead of "loading...".
  let worker;
  try {
    worker = new Worker('worker.js');
  } catch (e) {
    fail('cannot load the simulation module', e);
    return;
  }

  function request(over) {
    live.requested++;
    live.overrides = over;
    if (busy) { pending = { id: live.requested, over }; return; }
    busy = true;
    status('busy', 'simulating\u2026');
    worker.postMessage({ id: live.requested, base: family.base(), overrides: over });
  }

  function schedule(delay) {
    if (!base) return;
    clearTimeout(timer);
    timer = setTimeout(() => request(overrides()), delay);
  }

  function status(kind, text) {
    const el = $('status');
    el.className = kind;
    el.textContent = text;
  }

  worker.onmessage = (ev) => {
    const m = ev.data;
    if (m.fatal) {
      fail('cannot load the simulation module', m.fatal);
      return;
    }
    if (m.ready) {
      live.ready = true;
      live.docking3d = m.docking3d;
      request(''); // the base scenario as it is; the controls start from its values
      return;
    }
    busy = false;
    if (pending) {
      // a newer request is waiting: drop this result and run that one
      const p = pending;
      pending = null;
      busy = true;
      worker.postMessage({ id: p.id, base: family.base(), overrides: p.over });
      return;
    }
    live.lastStatus = m.status;
    live.lastMs = m.ms;
    live.lastScenario = m.scenario;
    $('scenario').textContent = m.scenario || '';
    if (downloadUrl) URL.revokeObjectURL(downloadUrl);
    downloadUrl = URL.createObjectURL(new Blob([m.scenario || ''], { type: 'application/toml' }));
    $('download').href = downloadUrl;
    if (m.status === 2 || !m.meta) {
      status('failed', 'invalid scenario: ' + m.message);
      live.runs++;
      return;
    }
    const meta = JSON.parse(m.meta);
    live.lastMeta = meta;
    if (!base) { base = meta.values; setControls(base); }
    const run = family.run(meta, m.rows);
    previous = shown;
    shown = run;
    if (!live.viewer) live.viewer = family.mount($('viewer'), run);
    else live.viewer.setRun(run, true, $('compare').checked ? previous : null);
    if (m.status === 0) {
      const k = meta.metrics;
      status('', meta.duration + ' s simulated in ' + fmt(m.ms, 0, 'ms') + ' in WebAssembly (' + meta.steps + ' RK4 steps, ' +
        fmt(meta.duration / (m.ms / 1000), 0, '\u00d7 real time') + ') \u00b7 ' + family.line(k) + ' \u00b7 max f_c ' + fmt(k.max_f_c, 3, 'N') +
        ' \u00b7 ' + fmt(k.time_in_contact, 2, 's') + ' in contact');
    } else {
      status('failed', 'the simulation failed: ' + m.message + ' (showing the ' + meta.rows + ' rows up to the failure)');
    }
    live.runs++;
  };
  worker.onerror = (e) => {
    e.preventDefault();
    fail('the simulation worker failed', e.message || 'worker error (is worker.js there?)');
  };

  for (const id of Object.keys(SLIDERS)) {
    $(id).addEventListener('input', () => { showValues(); schedule(300); });
    $(id).addEventListener('change', () => schedule(0));
  }
  for (const id of family.selects) $(id).addEventListener('change', () => schedule(0));
  $('reset').addEventListener('click', () => { if (base) { setControls(base); schedule(0); } });
  $('compare').addEventListener('change', () => {
    if (live.viewer && shown) live.viewer.setRun(shown, true, $('compare').checked ? previous : null);
  });
})();
