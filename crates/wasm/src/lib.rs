//! # aeroarm-wasm
//!
//! The live page's simulation: `aeroarm-sim` (scenario parsing, validation, the runner, the
//! integrators) compiled to `wasm32-unknown-unknown`, behind a handful of plain `extern "C"`
//! exports that hand-written JavaScript calls (no wasm-bindgen). The module imports nothing.
//!
//! The protocol, as `web/worker.js` uses it:
//! 1. `alloc_bytes(n)` twice, copy the base scenario TOML (empty: the built-in docking scenario;
//!    the 3-D page passes the built-in 3-D docking scenario, [`Text::Docking3D`]) and the
//!    overrides TOML (the page's sliders) into the buffers as UTF-8;
//! 2. `simulate(base_ptr, base_len, over_ptr, over_len)` returns a [`Status`] code; it frees
//!    neither buffer (`free_bytes` does);
//! 3. `rows_ptr()` / `rows_len()`: the recorded rows, row-major `f64`, the meta's `columns` per
//!    row ([`COLUMNS`] for a planar run, [`aeroarm_plot::data3d::VIEW_COLUMNS_3D`] for a 3-D one;
//!    on failure, the rows up to the failure);
//! 4. `text_ptr(k)` / `text_len(k)` for `k` a [`Text`]: the message, the meta JSON (columns,
//!    geometry, actuator ranges, metrics), the merged scenario TOML that was simulated (the CLI
//!    gives the same result on it), and the built-in docking scenario.
//!
//! The scenario's `[plant] model` picks its family (the one loader, [`AnyScenario`]); one code
//! path ([`run_live`] over [`LiveFamily`]) runs either, the family adding its rows' columns and
//! its meta (the 3-D part: [`spatial`]).
//!
//! Everything is also reachable from Rust ([`run_live`]), which is what the host tests use.
#![warn(missing_docs)]

use aeroarm_io::Col;
use aeroarm_plot::scene::{Geometry, Scene, State};
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::runner::{self, Recorder, Row, RunError, RunReport};
use aeroarm_sim::scenario::{merge_table, Scenario};
use aeroarm_sim::AnyScenario;
use serde_json::json;
use std::sync::Mutex;

pub mod spatial;

/// The docking scenario shipped in `scenarios/`: the default base of the live page.
pub const DOCKING_TOML: &str = include_str!("../../../scenarios/docking.toml");

/// The 3-D docking scenario shipped in `scenarios/3d/`: the base of the 3-D live page.
pub const DOCKING_3D_TOML: &str = include_str!("../../../scenarios/3d/docking_3d.toml");

/// The columns of each recorded row: the viewer's (`aeroarm_io::columns::VIEWER`).
pub const LIVE_COLUMNS: [Col; 19] = aeroarm_io::columns::VIEWER;

/// Their names, as in `trajectory.csv`.
pub const COLUMNS: [&str; 19] = aeroarm_io::columns::names(LIVE_COLUMNS);

/// Result codes of `simulate`, the same as the CLI's exit codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Status {
    /// Simulated to the end.
    Ok = 0,
    /// The TOML or a value in it is invalid (the message names the key).
    BadInput = 2,
    /// The simulation failed (e.g. the state became non-finite); rows up to the failure are kept.
    SimulationFailed = 3,
}

/// Which text `text_ptr` / `text_len` return.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Text {
    /// Error message (empty after a successful run).
    Message = 0,
    /// Meta JSON: columns, geometry, actuator ranges, metrics.
    Meta = 1,
    /// The merged scenario TOML that was simulated.
    Scenario = 2,
    /// The built-in docking scenario.
    Docking = 3,
    /// The built-in 3-D docking scenario.
    Docking3D = 4,
}

/// The outcome of one live run.
#[derive(Clone, Debug, Default)]
pub struct LiveResult {
    /// Status code ([`Status`] as u32).
    pub status: u32,
    /// Rows, row-major, [`COLUMNS`] values each.
    pub rows: Vec<f64>,
    /// Error message, empty on success.
    pub message: String,
    /// Meta JSON (empty if the scenario did not parse).
    pub meta: String,
    /// The merged scenario TOML (empty if base or overrides did not parse).
    pub scenario: String,
}

/// Merge `overrides` into `base` (both TOML text; [`merge_table`], as sweeps do) and return the
/// merged scenario text.
pub fn merge_scenario(base: &str, overrides: &str) -> Result<String, String> {
    let mut b: toml::Table = base.parse().map_err(|e: toml::de::Error| format!("base scenario: {}", e.message()))?;
    let o: toml::Table = overrides.parse().map_err(|e: toml::de::Error| format!("overrides: {}", e.message()))?;
    merge_table(&mut b, o);
    toml::to_string(&b).map_err(|e| format!("cannot write the merged scenario: {e}"))
}

/// One row's values, in [`COLUMNS`] order (a subset of trajectory.csv's, the same numbers).
pub fn row_values(row: &Row) -> [f64; 19] {
    LIVE_COLUMNS.map(|c| c.get(row))
}

/// What the viewer needs besides the rows: names, geometry to draw the scene to scale, actuator
/// ranges to scale the force arrows, and the run's metrics. Same keys as the CLI's view data.
fn meta_json(scn: &Scenario, report: Option<&runner::RunReport>, error: Option<&str>, rows: &[[f64; 19]]) -> String {
    let (p, a, k, c) = (&scn.plant.params, &scn.controller.limits, &scn.gains, &scn.contact);
    let range = |r: aeroarm_core::params::Range| [r.lo, r.hi];
    let scene = scene_json(scn, rows);
    let rows = rows.len();
    let wall_x = c.wall_x();
    let metrics = report.map(|r| {
        let m = &r.metrics;
        json!({
            "max_position_error": m.max_position_error,
            "max_abs_theta": m.max_abs_theta,
            "max_arm_force": m.max_arm_force,
            "max_f_c": m.max_f_c,
            "time_in_contact": m.time_in_contact,
            "contact_onsets": m.contact_onsets,
        })
    });
    json!({
        "scenario": scn.name,
        "status": if error.is_some() { "failed" } else { "ok" },
        "error": error,
        "model": scn.plant.model.as_str(),
        "controller": scn.controller_kind.as_str(),
        "contact_model": c.model.as_str(),
        "integrator": scn.sim.integrator.as_str(),
        "duration": scn.duration,
        "steps": scn.sim.steps,
        "rows": rows,
        "columns": COLUMNS,
        "geometry": { "r": p.r, "h": p.h, "c": p.c, "wall_x": wall_x },
        "actuators": {
            "thrust": range(a.thrust),
            "flap": range(a.flap),
            "f_m": range(a.f_m),
            "f_e": range(a.f_e),
        },
        "metrics": metrics,
        "scene": scene,
        // the values the live page's controls start from (those of the base scenario)
        "values": {
            "duration": scn.duration,
            "plant": { "model": scn.plant.model.as_str() },
            "controller": {
                "kind": scn.controller_kind.as_str(),
                "epsilon": k.epsilon,
                "epsilon_m": k.epsilon_m,
                "kp": k.kp,
                "kd": k.kd,
            },
            "contact": { "model": c.model.as_str(), "wall_x": c.wall_x_at(0.0), "stiffness": c.stiffness },
            "sim": { "step": scn.sim.step, "output_rate": scn.sim.output_rate },
        },
    })
    .to_string()
}

/// The contact force drawn as 0.25 m of arrow on the live page ([`Geometry::max_fc`]): a quarter
/// of the arm's force limit max |f_e| (`[actuators] f_e`), i.e. 1 m of arrow = the largest force
/// the end-effector actuator can push with (in a steady push f_c = f_e). It depends on no run and
/// on no control of the page, so successive runs draw f_c to the same scale and the grey previous
/// run compares (view.html instead scales to the run's own largest f_c). 0 without a wall (no
/// arrow).
pub fn contact_arrow_scale(scn: &Scenario) -> f64 {
    let f_e = scn.controller.limits.f_e;
    let limit = f_e.lo.abs().max(f_e.hi.abs());
    if scn.contact.wall_x().is_some() && limit.is_finite() && limit > 0.0 {
        limit / 4.0
    } else {
        0.0
    }
}

/// The scene the viewer draws (aeroarm-plot's display list, the same as view.html's): its
/// static part and the derived channels of every row.
fn scene_json(scn: &Scenario, rows: &[[f64; 19]]) -> serde_json::Value {
    let (p, a) = (&scn.plant.params, &scn.controller.limits);
    let col = |name: &str| -> Vec<f64> {
        let j = COLUMNS.iter().position(|c| *c == name).expect("a column");
        rows.iter().map(|r| r[j]).collect()
    };
    let g = Geometry {
        r: p.r,
        h: p.h,
        c: p.c,
        wall_x: scn.contact.wall_x(),
        thrust_max: a.thrust.hi.max(1e-9),
        flap_max: a.flap.lo.abs().max(a.flap.hi.abs()).max(1e-9),
        max_fc: contact_arrow_scale(scn),
    };
    let (xs, ys) = ([col("x"), col("x_e"), col("x_ref")], [col("y"), col("y_e"), col("y_ref")]);
    let bounds = Scene::bounds_of(&g, &xs.each_ref().map(Vec::as_slice), &ys.each_ref().map(Vec::as_slice));
    let states: Vec<State> =
        rows.iter().map(|r| State::from_row(|name| COLUMNS.iter().position(|c| *c == name).map(|j| r[j]))).collect();
    Scene::new(g, bounds).to_json(&states)
}

/// What the live page needs of a family's scenario beyond the runner: its rows' values and its
/// meta JSON.
pub trait LiveFamily {
    /// The plant family.
    type F: RunFamily;
    /// The scenario's name.
    fn name(&self) -> &str;
    /// Simulate, rows to `rec`.
    fn simulate(&self, rec: &mut dyn Recorder<<Self::F as RunFamily>::Row>) -> Result<RunReport<Self::F>, RunError>;
    /// The rows' values, row-major, in the order of the meta's `columns`.
    fn values(&self, rows: &[<Self::F as RunFamily>::Row]) -> Vec<f64>;
    /// The meta JSON of the run: its report (`None` when the run could not finish), the error
    /// when it failed or stopped early.
    fn meta(
        &self,
        report: Option<&RunReport<Self::F>>,
        error: Option<&str>,
        rows: &[<Self::F as RunFamily>::Row],
    ) -> String;
}

/// Rows kept in memory, of any family.
struct Rows<R>(Vec<R>);

impl<R: Copy> Recorder<R> for Rows<R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        self.0.push(*row);
        Ok(())
    }
}

/// Merge, parse, validate and run, a scenario of any family (its `[plant] model`); never panics
/// on bad input.
pub fn run_live(base: &str, overrides: &str) -> LiveResult {
    let base = if base.trim().is_empty() { DOCKING_TOML } else { base };
    let scenario = match merge_scenario(base, overrides) {
        Ok(s) => s,
        Err(message) => return LiveResult { status: Status::BadInput as u32, message, ..Default::default() },
    };
    match AnyScenario::parse(&scenario, "live scenario", "live") {
        Ok(AnyScenario::Planar(scn)) => run_family(&*scn, scenario),
        Ok(AnyScenario::Spatial(scn)) => run_family(&*scn, scenario),
        Ok(AnyScenario::Multirotor(_)) => LiveResult {
            status: Status::BadInput as u32,
            message: "the live page runs planar and 3-D scenarios; a multirotor scenario (its URDF is a \
                      separate file) runs with `aeroarm run`"
                .into(),
            scenario,
            ..Default::default()
        },
        Err(e) => {
            LiveResult { status: Status::BadInput as u32, message: e.to_string(), scenario, ..Default::default() }
        }
    }
}

/// [`run_live`] of a parsed scenario `scn` (the merged text `scenario`).
fn run_family<S: LiveFamily>(scn: &S, scenario: String) -> LiveResult {
    let mut rec = Rows(Vec::new());
    let result = scn.simulate(&mut rec);
    let rows = scn.values(&rec.0);
    // a run that stopped early (diverged, crashed, left its envelope) shows its rows and says why
    let (report, error) = match result {
        Ok(report) => {
            let error = report
                .stop
                .as_ref()
                .map(|stop| format!("{}: {} at t = {:.3} s: {}", scn.name(), stop.kind.as_str(), stop.t, stop.reason));
            (Some(report), error)
        }
        Err(e) => (None, Some(e.to_string())),
    };
    let meta = scn.meta(report.as_ref(), error.as_deref(), &rec.0);
    match error {
        None => LiveResult { status: Status::Ok as u32, rows, message: String::new(), meta, scenario },
        Some(message) => LiveResult { status: Status::SimulationFailed as u32, rows, meta, message, scenario },
    }
}

impl LiveFamily for Scenario {
    type F = aeroarm_core::family::Planar;
    fn name(&self) -> &str {
        &self.name
    }
    fn simulate(&self, rec: &mut dyn Recorder) -> Result<RunReport, RunError> {
        runner::run(self, rec, &mut |_| {})
    }
    fn values(&self, rows: &[Row]) -> Vec<f64> {
        rows.iter().flat_map(row_values).collect()
    }
    fn meta(&self, report: Option<&RunReport>, error: Option<&str>, rows: &[Row]) -> String {
        let picked: Vec<[f64; 19]> = rows.iter().map(row_values).collect();
        // a run that stopped early has no metrics on the page
        meta_json(self, report.filter(|_| error.is_none()), error, &picked)
    }
}

/// The last result, read by the getters (the module is single-threaded).
static LAST: Mutex<Option<LiveResult>> = Mutex::new(None);

fn with_last<T>(f: impl FnOnce(&LiveResult) -> T) -> T {
    let guard = LAST.lock().unwrap_or_else(|p| p.into_inner());
    match guard.as_ref() {
        Some(r) => f(r),
        None => f(&LiveResult::default()),
    }
}

/// Allocate `len` bytes for the caller to fill (free with [`free_bytes`]).
#[no_mangle]
pub extern "C" fn alloc_bytes(len: usize) -> *mut u8 {
    let mut v = Vec::<u8>::with_capacity(len.max(1));
    let p = v.as_mut_ptr();
    std::mem::forget(v);
    p
}

/// Free a buffer from [`alloc_bytes`].
///
/// # Safety
/// `ptr` must come from `alloc_bytes(len)` with the same `len`, and not be freed twice.
#[no_mangle]
pub unsafe extern "C" fn free_bytes(ptr: *mut u8, len: usize) {
    if !ptr.is_null() {
        drop(Vec::from_raw_parts(ptr, 0, len.max(1)));
    }
}

unsafe fn text_arg(ptr: *const u8, len: usize) -> Result<String, String> {
    if len == 0 || ptr.is_null() {
        return Ok(String::new());
    }
    let bytes = std::slice::from_raw_parts(ptr, len);
    String::from_utf8(bytes.to_vec()).map_err(|e| format!("scenario text is not UTF-8: {e}"))
}

/// Simulate `base` (empty: the built-in docking scenario) with `overrides` merged in; returns a
/// [`Status`] code. Results stay available through the getters until the next call.
///
/// # Safety
/// Each `(ptr, len)` must describe readable memory (e.g. from [`alloc_bytes`]), or have `len` 0.
#[no_mangle]
pub unsafe extern "C" fn simulate(base_ptr: *const u8, base_len: usize, over_ptr: *const u8, over_len: usize) -> u32 {
    let result = match (text_arg(base_ptr, base_len), text_arg(over_ptr, over_len)) {
        (Ok(b), Ok(o)) => run_live(&b, &o),
        (Err(message), _) | (_, Err(message)) => {
            LiveResult { status: Status::BadInput as u32, message, ..Default::default() }
        }
    };
    let status = result.status;
    *LAST.lock().unwrap_or_else(|p| p.into_inner()) = Some(result);
    status
}

/// Pointer to the last run's rows (row-major f64, `COLUMNS` per row).
#[no_mangle]
pub extern "C" fn rows_ptr() -> *const f64 {
    with_last(|r| r.rows.as_ptr())
}

/// Number of f64 values at [`rows_ptr`].
#[no_mangle]
pub extern "C" fn rows_len() -> usize {
    with_last(|r| r.rows.len())
}

fn text_of(kind: u32, f: impl FnOnce(&str) -> usize) -> usize {
    match kind {
        0 => with_last(|r| f(&r.message)),
        1 => with_last(|r| f(&r.meta)),
        2 => with_last(|r| f(&r.scenario)),
        3 => f(DOCKING_TOML),
        4 => f(DOCKING_3D_TOML),
        _ => f(""),
    }
}

/// Pointer to text `kind` ([`Text`]) as UTF-8.
#[no_mangle]
pub extern "C" fn text_ptr(kind: u32) -> *const u8 {
    text_of(kind, |s| s.as_ptr() as usize) as *const u8
}

/// Length in bytes of text `kind` ([`Text`]).
#[no_mangle]
pub extern "C" fn text_len(kind: u32) -> usize {
    text_of(kind, |s| s.len())
}
