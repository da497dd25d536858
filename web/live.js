/* aeroarm live page: controls -> scenario overrides (TOML) -> the wasm simulation (worker.js) ->
 * the shared viewer (viewer.js). No physics here: every number drawn comes from aeroarm-sim.
 *
 * For tests and scripts, window.aeroarmLive holds the state: runs (completed simulations),
 * lastStatus, lastMs, lastScenario (the merged TOML the CLI reproduces), lastMeta, viewer.
 */
(function () {
  'use strict';
  const $ = (id) => document.getElementById(id);

  // slider id -> [TOML section, key, decimals shown, logarithmic]
  const SLIDERS = {
    epsilon: ['controller', 'epsilon', 2, false],
    epsilon_m: ['controller', 'epsilon_m', 2, false],
    kp: ['controller', 'kp', 0, false],
    kd: ['controller', 'kd', 2, false],
    stiffness: ['contact', 'stiffness', 0, true],
    wall_x: ['contact', 'wall_x', 3, false],
  };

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

  /** A TOML float: always with a decimal point or an exponent. */
  function tomlFloat(v) {
    let s = String(v);
    if (!/[.eE]/.test(s)) s += '.0';
    return s;
  }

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
      const [sec, key, , log] = SLIDERS[id];
      const v = values[sec][key];
      $(id).value = String(log ? Math.log10(Math.max(v, 1e-9)) : v);
    }
    $('kind').value = values.controller.kind;
    $('model').value = values.plant.model;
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
    const sec = { controller: [], contact: [] };
    sec.controller.push('kind = "' + $('kind').value + '"');
    for (const id of Object.keys(SLIDERS)) {
      const [s, key] = SLIDERS[id];
      sec[s].push(key + ' = ' + tomlFloat(sliderValue(id)));
    }
    return [
      'duration = ' + tomlFloat(Number($('duration').value)),
      '[plant]', 'model = "' + $('model').value + '"',
      '[controller]', ...sec.controller,
      '[contact]', ...sec.contact,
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
    worker.postMessage({ id: live.requested, base: '', overrides: over });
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

  function fmt(v, d, unit) {
    return typeof v === 'number' && isFinite(v) ? v.toFixed(d) + (unit ? ' ' + unit : '') : '\u2013';
  }

  worker.onmessage = (ev) => {
    const m = ev.data;
    if (m.fatal) {
      fail('cannot load the simulation module', m.fatal);
      return;
    }
    if (m.ready) {
      live.ready = true;
      request(''); // the base scenario as it is; the controls start from its values
      return;
    }
    busy = false;
    if (pending) {
      // a newer request is waiting: drop this result and run that one
      const p = pending;
      pending = null;
      busy = true;
      worker.postMessage({ id: p.id, base: '', overrides: p.over });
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
    const run = AeroarmViewer.runFromRows(meta, m.rows);
    previous = shown;
    shown = run;
    if (!live.viewer) live.viewer = AeroarmViewer.mount($('viewer'), run, { autoplay: true, speed: 4 });
    else live.viewer.setRun(run, true, $('compare').checked ? previous : null);
    if (m.status === 0) {
      const k = meta.metrics;
      status('', meta.duration + ' s simulated in ' + fmt(m.ms, 0, 'ms') + ' in WebAssembly (' + meta.steps + ' RK4 steps, ' +
        fmt(meta.duration / (m.ms / 1000), 0, '\u00d7 real time') + ') \u00b7 max position error ' + fmt(k.max_position_error, 4, 'm') +
        ' \u00b7 max |\u03b8| ' + fmt(k.max_abs_theta * 180 / Math.PI, 2, '\u00b0') + ' \u00b7 max f_c ' + fmt(k.max_f_c, 3, 'N') +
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
  for (const id of ['kind', 'model', 'duration', 'step']) $(id).addEventListener('change', () => schedule(0));
  $('reset').addEventListener('click', () => { if (base) { setControls(base); schedule(0); } });
  $('compare').addEventListener('change', () => {
    if (live.viewer && shown) live.viewer.setRun(shown, true, $('compare').checked ? previous : null);
  });
})();
