//! `DIR/view.html`: one self-contained page (no network) that animates a run and plots it.
//!
//! The page is `assets/view.html` with the shared drawing code (`assets/viewer.js`, also used by
//! the live page in `web/`), its styles, and the run embedded as JSON: `{meta, columns, scene}`, where
//! `meta` comes from `summary.json` (geometry, actuator ranges, metrics) and `columns` holds the
//! [`VIEW_COLUMNS`] of `trajectory.csv`, every `stride`-th row so that at most [`MAX_ROWS`] rows
//! are embedded, and `scene` the display list of [`scene_of`] (the docking run at 1 kHz output,
//! 60 001 rows, gives 1.7 MB; at 100 Hz 1.0 MB). `aeroarm run`
//! writes it; `aeroarm view` rewrites it from the files of a finished run, and `aeroarm animate`
//! reads the same data.

use aeroarm_plot::scene::{Geometry, Scene, State};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("../assets/view.html");
const VIEWER_JS: &str = include_str!("../assets/viewer.js");
const VIEWER_CSS: &str = include_str!("../assets/viewer.css");

/// The `trajectory.csv` columns the viewer uses (the same as the live page's, crates/wasm).
pub const VIEW_COLUMNS: &[&str] = &[
    "t", "x", "y", "theta", "d_m", "d_e", "x_ref", "y_ref", "d_m_ref", "d_e_ref", "theta_c", "T", "F", "f_m", "f_e",
    "f_c", "x_e", "y_e", "contact",
];

/// The columns the scene cannot be drawn without.
const REQUIRED: &[&str] = &["t", "x", "y", "theta", "d_m", "d_e"];

/// At most this many rows are embedded; longer runs keep every `stride`-th row and the last.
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
    pub summary: Value,
    /// Column names of `trajectory.csv`, in file order.
    pub header: Vec<String>,
    /// Columns (column-major), same order as `header`.
    pub columns: Vec<Vec<f64>>,
}

impl RunData {
    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.header.iter().position(|h| h == name).map(|i| self.columns[i].as_slice())
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    /// A geometry number from `summary.json` (`geometry.KEY`).
    pub fn geometry(&self, key: &str) -> Option<f64> {
        self.summary.get("geometry").and_then(|g| g.get(key)).and_then(Value::as_f64)
    }
    /// An actuator range from `summary.json` (`actuators.KEY`; `thrust`, `flap` are written `T`, `F`).
    pub fn actuator(&self, key: &str) -> Option<[f64; 2]> {
        let alias = match key {
            "thrust" => "T",
            "flap" => "F",
            k => k,
        };
        let acts = self.summary.get("actuators")?;
        let a = acts.get(key).or_else(|| acts.get(alias))?.as_array()?;
        Some([a.first()?.as_f64()?, a.get(1)?.as_f64()?])
    }
}

fn read(path: &Path) -> Result<String, ViewError> {
    std::fs::read_to_string(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            ViewError::Input(format!(
                "{}: not found (is this the --out directory of a finished `aeroarm run`?)",
                path.display()
            ))
        } else {
            ViewError::Io { path: path.display().to_string(), source: e }
        }
    })
}

/// Read `dir/trajectory.csv` and `dir/summary.json` of a finished run.
pub fn load_run(dir: &Path) -> Result<RunData, ViewError> {
    let summary_path = dir.join("summary.json");
    let csv_path = dir.join("trajectory.csv");
    let summary: Value = serde_json::from_str(&read(&summary_path)?)
        .map_err(|e| ViewError::Input(format!("{}: not valid JSON: {e}", summary_path.display())))?;
    for key in ["geometry", "actuators"] {
        if !summary.get(key).is_some_and(Value::is_object) {
            return Err(ViewError::Input(format!(
                "{}: no `{key}` object (written by an older aeroarm?); run the scenario again",
                summary_path.display()
            )));
        }
    }
    let text = read(&csv_path)?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| ViewError::Input(format!("{}: empty file", csv_path.display())))?
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    for r in REQUIRED {
        if !header.iter().any(|h| h == r) {
            return Err(ViewError::Input(format!("{}: no column `{r}` in the header", csv_path.display())));
        }
    }
    let mut columns = vec![Vec::new(); header.len()];
    for (n, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut count = 0;
        for (j, field) in line.split(',').enumerate() {
            let v: f64 = field.trim().parse().map_err(|_| {
                ViewError::Input(format!(
                    "{}: line {}, column `{}`: `{field}` is not a number",
                    csv_path.display(),
                    n + 2,
                    header.get(j).map_or("?", String::as_str)
                ))
            })?;
            if j < header.len() {
                columns[j].push(v);
            }
            count += 1;
        }
        if count != header.len() {
            return Err(ViewError::Input(format!(
                "{}: line {} has {count} fields, the header {}",
                csv_path.display(),
                n + 2,
                header.len()
            )));
        }
    }
    if columns[0].is_empty() {
        return Err(ViewError::Input(format!("{}: no rows", csv_path.display())));
    }
    Ok(RunData { summary, header, columns })
}

/// The run's scene ([`aeroarm_plot::scene`]): its geometry and actuator ranges from
/// `summary.json`, its framing from the trajectory. view.html and the GIF draw this.
pub fn scene_of(run: &RunData) -> Scene {
    let thrust = run.actuator("thrust").unwrap_or([0.0, 30.0]);
    let flap = run.actuator("flap").unwrap_or([-3.0, 3.0]);
    let max_fc = run.column("f_c").map_or(0.0, |f| f.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max));
    let g = Geometry {
        r: run.geometry("r").unwrap_or(0.15),
        h: run.geometry("h").unwrap_or(0.0),
        c: run.geometry("c").unwrap_or(0.2),
        wall_x: run.geometry("wall_x"),
        thrust_max: thrust[1].max(1e-9),
        flap_max: flap[0].abs().max(flap[1].abs()).max(1e-9),
        max_fc,
    };
    let cols = |names: [&str; 3]| names.iter().filter_map(|c| run.column(c)).collect::<Vec<_>>();
    let bounds = Scene::bounds_of(&g, &cols(["x", "x_e", "x_ref"]), &cols(["y", "y_e", "y_ref"]));
    Scene::new(g, bounds)
}

/// The state of row `i`.
pub fn state_of_row(run: &RunData, i: usize) -> State {
    State::from_row(|name| run.column(name).map(|c| c[i]))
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
fn decimals(column: &str) -> i32 {
    match column {
        "t" => 6,
        "contact" => 0,
        "T" | "F" | "f_m" | "f_e" | "f_c" => 4,
        _ => 6,
    }
}

/// A JSON number rounded to `d` decimals (`null` for NaN and infinities).
fn push_number(out: &mut String, v: f64, d: i32) {
    if !v.is_finite() {
        out.push_str("null");
        return;
    }
    let p = 10f64.powi(d);
    let r = if v.abs() < 1e9 { (v * p).round() / p } else { v };
    if r == 0.0 {
        out.push('0');
    } else {
        let _ = write!(out, "{r}");
    }
}

/// The run as the page embeds it: `{"meta": {...}, "columns": {"t": [...], ...}, "scene": {...}}`
/// (`scene`: [`Scene::to_json`] over the embedded rows).
pub fn view_json(run: &RunData) -> String {
    let rows = run.rows();
    let s = stride(rows, MAX_ROWS);
    let kept = kept_rows(rows, s);
    let sm = &run.summary;
    let pick = |k: &str| sm.get(k).cloned().unwrap_or(Value::Null);
    let metrics: serde_json::Map<String, Value> =
        ["max_position_error", "max_abs_theta", "max_arm_force", "max_f_c", "time_in_contact", "contact_onsets"]
            .iter()
            .map(|k| ((*k).to_string(), pick(k)))
            .collect();
    let columns: Vec<&str> = VIEW_COLUMNS.iter().copied().filter(|c| run.column(c).is_some()).collect();
    let meta = json!({
        "scenario": pick("scenario"),
        "status": pick("status"),
        "model": pick("model"),
        "controller": pick("controller"),
        "contact_model": pick("contact_model"),
        "integrator": pick("integrator"),
        "duration": pick("duration"),
        "geometry": pick("geometry"),
        // the page names the ranges as the live module does (summary.json: T, F, f_m, f_e)
        "actuators": json!({
            "thrust": run.actuator("thrust"),
            "flap": run.actuator("flap"),
            "f_m": run.actuator("f_m"),
            "f_e": run.actuator("f_e"),
        }),
        "metrics": metrics,
        "columns": columns,
        "rows": rows,
        "stride": s,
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
        let _ = write!(out, "\"{name}\":[");
        let c = run.column(name).expect("filtered above");
        let d = decimals(name);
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
fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The whole page for `run`.
pub fn render(run: &RunData) -> String {
    // `<` only occurs inside JSON strings, where `\u003c` means the same and cannot close the
    // <script> element.
    let data = view_json(run).replace('<', "\\u003c");
    let name = run.summary.get("scenario").and_then(Value::as_str).unwrap_or("run");
    TEMPLATE
        .replace("@TITLE@", &html_escape(&format!("aeroarm · {name}")))
        .replace("@VERSION@", env!("CARGO_PKG_VERSION"))
        .replace("/*@VIEWER_CSS@*/", VIEWER_CSS)
        .replace("/*@VIEWER_JS@*/", VIEWER_JS)
        .replace("/*@RUN_JSON@*/", &data)
}

/// Write `dir/view.html` from the run's files (under a temporary name, then renamed).
pub fn write_view(dir: &Path) -> Result<PathBuf, ViewError> {
    let run = load_run(dir)?;
    let page = render(&run);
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
        let header: Vec<String> = crate::output::COLUMNS.iter().map(|s| s.to_string()).collect();
        let columns = header
            .iter()
            .enumerate()
            .map(|(j, _)| (0..rows).map(|i| 1.0 + (i as f64 * 1e-3 + j as f64).sin() * 0.123456789).collect())
            .collect();
        let summary = json!({
            "scenario": "a</script><b>", "geometry": {"r": 0.15, "h": 0.0, "c": 0.2, "wall_x": 1.1},
            "actuators": {"T": [0.0, 30.0], "F": [-3.0, 3.0], "f_m": [-7.0, 7.0], "f_e": [-7.0, 7.0]},
        });
        RunData { summary, header, columns }
    }

    #[test]
    fn a_long_fast_run_stays_small_and_the_json_parses() {
        // 60 s at 1 kHz
        let run = synthetic(60_001);
        let data: Value = serde_json::from_str(&view_json(&run)).unwrap();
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
