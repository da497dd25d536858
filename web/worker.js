/* aeroarm live page: runs the simulation (aeroarm.wasm, built from crates/wasm by web/build.sh)
 * off the page's thread. The module imports nothing and exports plain C functions; see
 * crates/wasm/src/lib.rs for the protocol.
 *
 * in:  {id, base, overrides}            (TOML text; base '' = the built-in docking scenario)
 * out: {id, status, ms, rows, meta, message, scenario} | {ready: true, docking, docking3d} | {fatal}
 */
'use strict';

let wasm = null;
const enc = new TextEncoder();
const dec = new TextDecoder();

function text(kind) {
  const p = wasm.text_ptr(kind);
  const n = wasm.text_len(kind);
  return n ? dec.decode(new Uint8Array(wasm.memory.buffer, p, n)) : '';
}

function put(s) {
  const bytes = enc.encode(s);
  const p = wasm.alloc_bytes(bytes.length);
  new Uint8Array(wasm.memory.buffer, p, bytes.length).set(bytes);
  return [p, bytes.length];
}

async function load() {
  const res = await fetch('aeroarm.wasm');
  if (!res.ok) throw new Error('aeroarm.wasm: HTTP ' + res.status + ' (run web/build.sh first)');
  const { instance } = await WebAssembly.instantiate(await res.arrayBuffer(), {});
  wasm = instance.exports;
  postMessage({ ready: true, docking: text(3), docking3d: text(4) });
}

self.onmessage = (ev) => {
  const { id, base, overrides } = ev.data;
  const [bp, bl] = put(base || '');
  const [op, ol] = put(overrides || '');
  const t0 = performance.now();
  const status = wasm.simulate(bp, bl, op, ol);
  const ms = performance.now() - t0;
  wasm.free_bytes(bp, bl);
  wasm.free_bytes(op, ol);
  // copy out of wasm memory (the next call reuses it) and hand the copy over without another copy
  const rows = new Float64Array(wasm.memory.buffer, wasm.rows_ptr(), wasm.rows_len()).slice();
  postMessage({ id, status, ms, rows, meta: text(1), message: text(0), scenario: text(2) }, [rows.buffer]);
};

load().catch((e) => postMessage({ fatal: String(e && e.message ? e.message : e) }));
