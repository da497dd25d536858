//! `DIR/view.html`: one self-contained page (no network) that animates a run and plots it.
//!
//! The page is `assets/view.html` with the shared drawing code (`assets/viewer.js`, also used by
//! the live page in `web/`), its styles, and the run embedded as JSON: `{meta, columns, scene}`, where
//! `meta` comes from `summary.json` (geometry, actuator ranges, metrics) and `columns` holds the
//! [`VIEW_COLUMNS`] of `trajectory.csv`, every `stride`-th row so that at most [`MAX_ROWS`] rows
//! are embedded, and `scene` the display list of [`scene_of`] (the docking run at 1 kHz output,
//! 60 001 rows, gives 1.7 MB; at 100 Hz 1.0 MB). `aeroarm run`
//! writes it; `aeroarm view` rewrites it from the files of a finished run, and `aeroarm animate`
//! reads the same data (streamed and thinned the same way, see [`crate::animate::load`]).

use aeroarm_io::{Col, Summary, Trajectory};
use aeroarm_plot::scene::{push_number, Geometry, Scene, State};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("../assets/view.html");
const VIEWER_JS: &str = include_str!("../assets/viewer.js");
const VIEWER_CSS: &str = include_str!("../assets/viewer.css");

/// The `trajectory.csv` columns the viewer uses (the same as the live page's, crates/wasm).
pub const VIEW_COLUMNS: &[Col] = &aeroarm_io::columns::VIEWER;

/// The columns the scene cannot be drawn without.
const REQUIRED: &[Col] = &[Col::Time, Col::X, Col::Y, Col::Theta, Col::Dm, Col::De];

/// At most this many rows (the page's frames) are embedded; longer runs keep every `stride`-th
/// row and the last. They are taken from at most [`aeroarm_io::MAX_MEMORY_ROWS`] rows kept in
/// memory (`aeroarm run`) or read thinned from the file (`aeroarm view`), so the page and the
/// memory that builds it are bounded whatever the run's length.
pub const MAX_ROWS: usize = 12_000;

/// Why a run could not be loaded or its page written.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// A file of the run is missing or malformed: the message names it (bad input, exit 2).
    #[error("{0}")]
    Input(String),
    /// Reading or writing failed (exit 4).
    #[error("{path}: {source}")]
    Io {
        /// the file
        path: String,
        /// cause
        source: std::io::Error,
    },
}

/// A finished run as the viewer and the GIF see it.
pub struct RunData {
    /// `summary.json`.
    pub summary: Summary,
    /// `trajectory.csv`.
    pub trajectory: Trajectory,
}

impl RunData {
    /// The column `col`.
    pub fn column(&self, col: Col) -> Option<&[f64]> {
        self.trajectory.get(col)
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.trajectory.len()
    }
    /// A geometry number from `summary.json` (`geometry.KEY`: `r`, `h`, `c`, `wall_x`).
    pub fn geometry(&self, key: &str) -> Option<f64> {
        let g = self.summary.geometry?;
        let v = match key {
            "r" => g.r,
            "h" => g.h,
            "c" => g.c,
            "wall_x" => g.wall_x?,
            _ => return None,
        };
        Some(v).filter(|v| !v.is_nan())
    }
    /// An actuator range from `summary.json` (`actuators.KEY`; `thrust`, `flap` are written `T`, `F`).
    pub fn actuator(&self, key: &str) -> Option<[f64; 2]> {
        let a = self.summary.actuators?;
        match key {
            "thrust" | "T" => Some(a.thrust),
            "flap" | "F" => Some(a.flap),
            "f_m" => Some(a.f_m),
            "f_e" => Some(a.f_e),
            _ => None,
        }
    }
}

/// A file of the run that cannot be read: missing is bad input, other failures are I/O.
fn input_error(e: aeroarm_io::Error) -> ViewError {
    match e {
        aeroarm_io::Error::Io { path, source } if source.kind() == std::io::ErrorKind::NotFound => ViewError::Input(
            format!("{}: not found (is this the --out directory of a finished `aeroarm run`?)", path.display()),
        ),
        aeroarm_io::Error::Io { path, source } => ViewError::Io { path: path.display().to_string(), source },
        e @ aeroarm_io::Error::Data { .. } => ViewError::Input(e.to_string()),
    }
}

/// Read a finished run for the page: the [`VIEW_COLUMNS`] only, streamed and thinned to at most
/// `max_rows` rows plus the last (`None`: every row and column), so memory is bounded by
/// `max_rows`, not by the file.
pub fn load_run_rows(dir: &Path, max_rows: Option<usize>) -> Result<RunData, ViewError> {
    let summary_path = dir.join("summary.json");
    let csv_path = dir.join("trajectory.csv");
    let summary = Summary::read(&summary_path).map_err(input_error)?;
    let trajectory = match max_rows {
        None => Trajectory::read(&csv_path),
        Some(max) => Trajectory::read_thinned(&csv_path, VIEW_COLUMNS, max),
    }
    .map_err(input_error)?;
    run_data(summary, trajectory, &summary_path, &csv_path)
}

/// A run from its summary and trajectory (`aeroarm run` passes them from memory); `summary_path`
/// and `csv_path` name them in messages.
pub fn run_data(
    summary: Summary,
    trajectory: Trajectory,
    summary_path: &Path,
    csv_path: &Path,
) -> Result<RunData, ViewError> {
    for (key, missing) in [("geometry", summary.geometry.is_none()), ("actuators", summary.actuators.is_none())] {
        if missing {
            return Err(ViewError::Input(format!(
                "{}: no `{key}` object (written by an older aeroarm?); run the scenario again",
                summary_path.display()
            )));
        }
    }
    for r in REQUIRED {
        if trajectory.get(*r).is_none() {
            return Err(ViewError::Input(format!("{}: no column `{}` in the header", csv_path.display(), r.name())));
        }
    }
    Ok(RunData { summary, trajectory })
}

/// The run's scene ([`aeroarm_plot::scene`]): its geometry and actuator ranges from
/// `summary.json`, its framing from the trajectory. view.html and the GIF draw this.
pub fn scene_of(run: &RunData) -> Scene {
    let thrust = run.actuator("thrust").unwrap_or([0.0, 30.0]);
    let flap = run.actuator("flap").unwrap_or([-3.0, 3.0]);
    let max_fc = run.column(Col::Fc).map_or(0.0, |f| f.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max));
    let g = Geometry {
        r: run.geometry("r").unwrap_or(0.15),
        h: run.geometry("h").unwrap_or(0.0),
        c: run.geometry("c").unwrap_or(0.2),
        wall_x: run.geometry("wall_x"),
        thrust_max: thrust[1].max(1e-9),
        flap_max: flap[0].abs().max(flap[1].abs()).max(1e-9),
        max_fc,
    };
    let cols = |names: [Col; 3]| names.iter().filter_map(|c| run.column(*c)).collect::<Vec<_>>();
    let bounds = Scene::bounds_of(&g, &cols([Col::X, Col::Xe, Col::XRef]), &cols([Col::Y, Col::Ye, Col::YRef]));
    Scene::new(g, bounds)
}

/// The state of row `i`.
pub fn state_of_row(run: &RunData, i: usize) -> State {
    State::from_row(|name| run.column(Col::from_name(name)?).map(|c| c[i]))
}

/// Smallest stride that keeps at most `max_rows` rows (the last row is always kept too).
pub fn stride(rows: usize, max_rows: usize) -> usize {
    if rows <= max_rows {
        1
    } else {
        (rows - 1).div_ceil(max_rows.max(2) - 1)
    }
}

/// Row indices kept with `stride`: 0, s, 2s, ..., and the last.
pub fn kept_rows(rows: usize, stride: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..rows).step_by(stride.max(1)).collect();
    if rows > 0 && v.last() != Some(&(rows - 1)) {
        v.push(rows - 1);
    }
    v
}

/// Decimals kept per column: time to the microsecond, lengths and angles to 1e-6, forces to 1e-4 N.
fn decimals(column: Col) -> i32 {
    match column {
        Col::Time => 6,
        Col::Contact => 0,
        Col::Thrust | Col::Flap | Col::Fm | Col::Fe | Col::Fc => 4,
        _ => 6,
    }
}

/// The run as the page embeds it: `{"meta": {...}, "columns": {"t": [...], ...}, "scene": {...}}`
/// (`scene`: [`Scene::to_json`] over the embedded rows).
pub fn view_json(run: &RunData) -> String {
    let rows = run.rows();
    let s = stride(rows, MAX_ROWS);
    let kept = kept_rows(rows, s);
    let sm = &run.summary;
    let metrics = json!({
        "max_position_error": sm.max_position_error,
        "max_abs_theta": sm.max_abs_theta,
        "max_arm_force": sm.max_arm_force,
        "max_f_c": sm.max_f_c,
        "time_in_contact": sm.time_in_contact,
        "contact_onsets": sm.contact_onsets,
    });
    let columns: Vec<Col> = VIEW_COLUMNS.iter().copied().filter(|c| run.column(*c).is_some()).collect();
    let names: Vec<&str> = columns.iter().map(|c| c.name()).collect();
    let meta = json!({
        "scenario": sm.scenario,
        "status": sm.status,
        "model": sm.model,
        "controller": sm.controller,
        "contact_model": sm.contact_model,
        "integrator": sm.integrator,
        "duration": sm.duration,
        "geometry": sm.geometry,
        // the page names the ranges as the live module does (summary.json: T, F, f_m, f_e)
        "actuators": json!({
            "thrust": run.actuator("thrust"),
            "flap": run.actuator("flap"),
            "f_m": run.actuator("f_m"),
            "f_e": run.actuator("f_e"),
        }),
        "metrics": metrics,
        "columns": names,
        // as rows of trajectory.csv: the kept rows may themselves be every k-th row of the run
        "rows": run.trajectory.source_rows(),
        "stride": s * run.trajectory.source_stride(),
        "aeroarm_version": env!("CARGO_PKG_VERSION"),
    });
    let mut out = String::with_capacity(kept.len() * columns.len() * 10 + 1024);
    out.push_str("{\"meta\":");
    out.push_str(&meta.to_string());
    out.push_str(",\"columns\":{");
    for (j, name) in columns.iter().enumerate() {
        if j > 0 {
            out.push(',');
        }
        let _ = write!(out, "\"{}\":[", name.name());
        let c = run.column(*name).expect("filtered above");
        let d = decimals(*name);
        for (k, &i) in kept.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            push_number(&mut out, c[i], d);
        }
        out.push(']');
    }
    // the scene: its static part once, its derived channels per embedded row
    let states: Vec<State> = kept.iter().map(|&i| state_of_row(run, i)).collect();
    out.push_str("},\"scene\":");
    out.push_str(&scene_of(run).to_json(&states).to_string());
    out.push('}');
    out
}

/// Escape text for an HTML element's content.
pub(crate) fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The whole page for `run`.
pub fn render(run: &RunData) -> String {
    // `<` only occurs inside JSON strings, where `\u003c` means the same and cannot close the
    // <script> element.
    let data = view_json(run).replace('<', "\\u003c");
    let name = if run.summary.scenario.is_empty() { "run" } else { &run.summary.scenario };
    TEMPLATE
        .replace("@TITLE@", &html_escape(&format!("aeroarm · {name}")))
        .replace("@VERSION@", env!("CARGO_PKG_VERSION"))
        .replace("/*@VIEWER_CSS@*/", VIEWER_CSS)
        .replace("/*@VIEWER_JS@*/", VIEWER_JS)
        .replace("/*@RUN_JSON@*/", &data)
}

/// Write `dir/view.html` from the run's files (under a temporary name, then renamed); a 3-D
/// run's (its header has `z` and `roll`) is [`crate::view3d`]'s page.
pub fn write_view(dir: &Path) -> Result<PathBuf, ViewError> {
    if aeroarm_plot::data3d::is_3d_run(dir) {
        return crate::view3d::write_view_3d(dir);
    }
    write_view_of(&load_run_rows(dir, Some(aeroarm_io::MAX_MEMORY_ROWS))?, dir)
}

/// Write `dir/view.html` for `run` (under a temporary name, then renamed).
pub fn write_view_of(run: &RunData, dir: &Path) -> Result<PathBuf, ViewError> {
    let page = render(run);
    let path = dir.join("view.html");
    let tmp = dir.join("view.html.partial");
    let io = |p: &Path| {
        let p = p.display().to_string();
        move |source| ViewError::Io { path: p, source }
    };
    std::fs::write(&tmp, page).map_err(io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(io(&path))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stride_keeps_at_most_max_rows_and_the_last() {
        for rows in [1, 2, 11_999, 12_000, 12_001, 60_001, 600_001] {
            let s = stride(rows, MAX_ROWS);
            let kept = kept_rows(rows, s);
            assert!(kept.len() <= MAX_ROWS, "{rows} rows: kept {}", kept.len());
            assert_eq!(kept[0], 0);
            assert_eq!(*kept.last().unwrap(), rows - 1);
            assert!(kept.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] <= s));
            if rows <= MAX_ROWS {
                assert_eq!(kept.len(), rows);
            }
        }
    }

    #[test]
    fn numbers_are_rounded_and_non_finite_is_null() {
        let mut s = String::new();
        for (v, d) in [(0.123456789, 6), (-1e-9, 6), (f64::NAN, 4), (f64::INFINITY, 4), (2.0, 4), (18.64999, 4)] {
            push_number(&mut s, v, d);
            s.push(' ');
        }
        assert_eq!(s, "0.123457 0 null null 2 18.65 ");
    }

    #[test]
    fn embedded_code_cannot_close_its_element() {
        assert!(!VIEWER_JS.contains("</script"));
        assert!(!VIEWER_CSS.contains("</style"));
        for marker in ["/*@VIEWER_CSS@*/", "/*@VIEWER_JS@*/", "/*@RUN_JSON@*/", "@TITLE@", "@VERSION@"] {
            assert!(TEMPLATE.contains(marker), "{marker}");
        }
    }

    fn synthetic(rows: usize) -> RunData {
        let names: Vec<String> = aeroarm_io::COLUMNS.iter().map(|c| c.name.to_string()).collect();
        let columns = names
            .iter()
            .enumerate()
            .map(|(j, _)| (0..rows).map(|i| 1.0 + (i as f64 * 1e-3 + j as f64).sin() * 0.123456789).collect())
            .collect();
        let summary = Summary::parse(
            r#"{"status": "ok", "scenario": "a</script><b>", "geometry": {"r": 0.15, "h": 0.0, "c": 0.2, "wall_x": 1.1},
            "actuators": {"T": [0.0, 30.0], "F": [-3.0, 3.0], "f_m": [-7.0, 7.0], "f_e": [-7.0, 7.0]}}"#,
            "mem",
        )
        .unwrap();
        RunData { summary, trajectory: Trajectory::from_columns(names, columns) }
    }

    #[test]
    fn a_long_fast_run_stays_small_and_the_json_parses() {
        // 60 s at 1 kHz
        let run = synthetic(60_001);
        let data: serde_json::Value = serde_json::from_str(&view_json(&run)).unwrap();
        let t = data["columns"]["t"].as_array().unwrap();
        assert!(t.len() <= MAX_ROWS);
        assert_eq!(data["meta"]["stride"], 6);
        assert_eq!(data["meta"]["rows"], 60_001);
        assert_eq!(data["columns"].as_object().unwrap().len(), VIEW_COLUMNS.len());
        let page = render(&run);
        assert!(page.len() < 5_000_000, "view.html of a 60 s 1 kHz run: {} bytes", page.len());
        // the name cannot break out of the page's elements
        assert!(!page.contains("a</script><b>"));
        assert!(page.contains("aeroarm · a&lt;/script&gt;&lt;b&gt;"));
    }
}
