//! The pictures of a 3-D run (`[plant] model = "full-3d"`): its figures
//! ([`aeroarm_plot::figures3d`]) and its `view.html`, one self-contained page (no network) with
//! the 3-D scene under an orbit camera, a time scrubber and plots.
//!
//! The page is `assets/view3d.html` with the 3-D renderer (`assets/viewer3d.js`), the planar
//! viewer's styles (`assets/viewer.css`) and the run embedded as JSON `{meta, columns, scene}`:
//! `meta` from `summary.json` (geometry r, h, c, the seven actuator ranges, the wall), `columns`
//! the [`VIEW_COLUMNS_3D`] the file has, every `stride`-th row so that at most
//! [`crate::view::MAX_ROWS`] rows are embedded, and `scene` the compact display list of
//! [`aeroarm_plot::scene3d::Scene3::to_json`]. The pose, joint, effector and wall columns are
//! embedded to 1e-10 (the page recomputes O_e from the joints to 1e-9), forces to 1e-5 N.
//!
//! A run is 3-D when its `trajectory.csv` header has `z` and `roll`
//! ([`aeroarm_plot::data3d::is_3d_run`]); `aeroarm view`, `aeroarm animate` and `aeroarm plot`
//! then come here, and `aeroarm run` of a 3-D scenario calls [`write_run_pictures_3d`].

use crate::view::{html_escape, kept_rows, stride, ViewError, MAX_ROWS};
use aeroarm_plot::data3d::{InputLimits3, Run3, CONTRACT_COLUMNS_3D, EXTENSION_COLUMNS_3D, FIGURE_COLUMNS_3D};
use aeroarm_plot::scene3d::Scene3;
use aeroarm_plot::PlotError;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("../assets/view3d.html");
const VIEWER3D_JS: &str = include_str!("../assets/viewer3d.js");
const VIEWER_CSS: &str = include_str!("../assets/viewer.css");

/// The `trajectory.csv` columns the 3-D page embeds (those the file has): the figures' columns
/// ([`FIGURE_COLUMNS_3D`], the one list) and the yaw rate the page shows beside them.
pub const VIEW_COLUMNS_3D: [&str; FIGURE_COLUMNS_3D.len() + 1] = {
    let mut out = [""; FIGURE_COLUMNS_3D.len() + 1];
    let mut i = 0;
    while i < FIGURE_COLUMNS_3D.len() {
        out[i] = FIGURE_COLUMNS_3D[i];
        i += 1;
    }
    out[i] = "omega_z";
    out
};

/// The columns the page cannot be drawn without: every contract column it embeds.
pub fn view_required() -> Vec<&'static str> {
    VIEW_COLUMNS_3D.iter().copied().filter(|c| CONTRACT_COLUMNS_3D.contains(c)).collect()
}

/// A plot error as the CLI reports it: a file's content is bad input, the rest I/O.
pub fn view_error(e: PlotError) -> ViewError {
    match e {
        PlotError::Io { path, source, hint } if source.kind() == std::io::ErrorKind::NotFound => {
            ViewError::Input(format!("{}: not found{hint}", path.display()))
        }
        PlotError::Io { path, source, .. } => ViewError::Io { path: path.display().to_string(), source },
        e @ PlotError::Data { .. } => ViewError::Input(e.to_string()),
        PlotError::Draw(m) => ViewError::Input(format!("drawing failed: {m}")),
    }
}

/// Read the 3-D run in `dir` for the page: the [`VIEW_COLUMNS_3D`] it has (the contract's must
/// be there), streamed and thinned to at most `max_rows` rows plus the last.
pub fn load_run_3d(dir: &Path, max_rows: usize) -> Result<Run3, ViewError> {
    Run3::load_columns(dir, &VIEW_COLUMNS_3D, &view_required(), max_rows).map_err(view_error)
}

/// Decimals kept per column: the pose, joints, effector and wall to 1e-10 (O_e recomputed in the
/// page agrees with x_e, y_e, z_e to 1e-9), time to 1e-6 s, flags whole, the rest to 1e-5.
fn decimals(name: &str) -> i32 {
    match name {
        "t" => 6,
        "contact" => 0,
        "x" | "y" | "z" | "roll" | "pitch" | "yaw" | "d_m" | "d_l" | "d_e" | "x_e" | "y_e" | "z_e" => 10,
        n if n.starts_with("wall_") => 10,
        _ => 5,
    }
}

/// The run as the page embeds it: `{"meta": {...}, "columns": {...}, "scene": {...}}`.
pub fn view_json_3d(run: &Run3) -> String {
    let rows = run.rows();
    let s = stride(rows, MAX_ROWS);
    let kept = kept_rows(rows, s);
    let names: Vec<&str> = VIEW_COLUMNS_3D.iter().copied().filter(|c| run.get(c).is_some()).collect();
    let i = &run.info;
    let limits = i.limits.map(|l| {
        let a = l.to_array();
        json!(InputLimits3::COLUMNS
            .iter()
            .zip(a)
            .map(|(k, v)| (k.to_string(), json!(v)))
            .collect::<serde_json::Map<_, _>>())
    });
    let meta = json!({
        "kind": "3d",
        "scenario": i.scenario,
        "status": i.status,
        "model": i.model,
        "controller": i.controller,
        "contact_model": i.contact_model,
        "geometry": {"r": i.plant.r, "h": i.plant.h, "c": i.plant.c, "known": i.plant_known},
        "actuators": limits,
        "wall": i.wall.map(|w| json!({"point": w.point, "normal": w.normal})),
        "columns": names,
        "rows": run.trajectory.source_rows(),
        "stride": s * run.trajectory.source_stride(),
        "aeroarm_version": env!("CARGO_PKG_VERSION"),
    });
    let mut out = String::with_capacity(kept.len() * names.len() * 12 + 8192);
    out.push_str("{\"meta\":");
    out.push_str(&meta.to_string());
    out.push_str(",\"columns\":{");
    for (j, name) in names.iter().enumerate() {
        if j > 0 {
            out.push(',');
        }
        let _ = write!(out, "\"{name}\":");
        let c = run.get(name).expect("filtered above");
        aeroarm_plot::scene3d::push_array(&mut out, kept.iter().map(|&k| c[k]), decimals(name));
    }
    out.push_str("},\"scene\":");
    out.push_str(&Scene3::of_run(run).to_json().to_string());
    out.push('}');
    out
}

/// The whole page for `run`.
pub fn render_3d(run: &Run3) -> String {
    let data = view_json_3d(run).replace('<', "\\u003c");
    let name = if run.info.scenario.is_empty() { "run" } else { &run.info.scenario };
    TEMPLATE
        .replace("@TITLE@", &html_escape(&format!("aeroarm · {name} (3-D)")))
        .replace("@VERSION@", env!("CARGO_PKG_VERSION"))
        .replace("/*@VIEWER_CSS@*/", VIEWER_CSS)
        .replace("/*@VIEWER3D_JS@*/", VIEWER3D_JS)
        .replace("/*@RUN_JSON@*/", &data)
}

/// Write `dir/view.html` for the 3-D `run` (under a temporary name, then renamed).
pub fn write_view_3d_of(run: &Run3, dir: &Path) -> Result<PathBuf, ViewError> {
    let page = render_3d(run);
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

/// Write `dir/view.html` from the 3-D run's files.
pub fn write_view_3d(dir: &Path) -> Result<PathBuf, ViewError> {
    write_view_3d_of(&load_run_3d(dir, aeroarm_io::MAX_MEMORY_ROWS)?, dir)
}

/// Which pictures [`write_run_pictures_3d`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pictures3 {
    /// The five figures, PNG and SVG.
    pub figures: bool,
    /// view.html.
    pub view: bool,
}

/// The columns [`write_run_pictures_3d`] reads: the page's and the figures'.
pub fn picture_columns_3d() -> Vec<&'static str> {
    let mut c: Vec<&'static str> = VIEW_COLUMNS_3D.to_vec();
    for n in FIGURE_COLUMNS_3D.iter().chain(&EXTENSION_COLUMNS_3D) {
        if !c.contains(n) {
            c.push(n);
        }
    }
    c
}

/// What `aeroarm run` of a 3-D scenario calls once `dir/trajectory.csv` and `dir/summary.json`
/// are written: read the run back once (by header name, thinned to
/// [`aeroarm_io::MAX_MEMORY_ROWS`] rows) and write what `which` asks — the figures
/// (`position`, `attitude`, `arm`, `inputs`, `contact` .png/.svg, the inputs with `limits` or, when
/// `None`, the summary's `actuators`) and `view.html`. Returns the files written.
pub fn write_run_pictures_3d(
    dir: &Path,
    limits: Option<&InputLimits3>,
    which: Pictures3,
) -> Result<Vec<PathBuf>, ViewError> {
    let mut required = view_required();
    for c in aeroarm_plot::data3d::figure_required() {
        if !required.contains(&c) {
            required.push(c);
        }
    }
    let run =
        Run3::load_columns(dir, &picture_columns_3d(), &required, aeroarm_io::MAX_MEMORY_ROWS).map_err(view_error)?;
    write_run_pictures_3d_of(&run, dir, limits, which)
}

/// [`write_run_pictures_3d`] of a run already in memory (e.g. kept while it streamed).
pub fn write_run_pictures_3d_of(
    run: &Run3,
    dir: &Path,
    limits: Option<&InputLimits3>,
    which: Pictures3,
) -> Result<Vec<PathBuf>, ViewError> {
    let mut files = Vec::new();
    if which.view {
        aeroarm_plot::data3d::check_columns(&run.trajectory, &view_required(), "trajectory.csv").map_err(view_error)?;
        files.push(write_view_3d_of(run, dir)?);
    }
    if which.figures {
        files.extend(aeroarm_plot::figures3d::write_run_figures_3d(run, limits, dir).map_err(view_error)?);
    }
    Ok(files)
}

/// `aeroarm plot DIR` of a 3-D run: its five figures (the whole run; `--from`/`--to` are not
/// supported for 3-D runs yet and say so).
pub fn cmd_plot_3d(dir: &Path, from: Option<f64>, to: Option<f64>) -> Result<(), crate::error::CliError> {
    if from.is_some() || to.is_some() {
        return Err(crate::error::CliError::Input(format!(
            "{}: a 3-D run; `aeroarm plot --from/--to` draws planar runs only (plain `aeroarm plot {}` draws the whole run)",
            dir.display(),
            dir.display()
        )));
    }
    let started = std::time::Instant::now();
    let files = write_run_pictures_3d(dir, None, Pictures3 { figures: true, view: false })?;
    eprintln!(
        "{} figures of a 3-D run (PNG + SVG) in {:.2} s -> {}",
        files.len() / 2,
        started.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The pictures choose their columns by name: every name they use is a column of the 3-D
    /// table (`aeroarm_io::columns3`, the one place the columns are defined), so a renamed
    /// column cannot silently leave a picture reading nothing.
    #[test]
    fn every_picture_column_is_in_the_3d_table() {
        for name in VIEW_COLUMNS_3D.iter().chain(&FIGURE_COLUMNS_3D).chain(&EXTENSION_COLUMNS_3D) {
            assert!(aeroarm_io::Col3::from_name(name).is_some(), "`{name}` is not a 3-D trajectory column");
        }
    }

    /// The plot crate's analytic helix (tests/fixtures/helix3d), copied into a temporary directory.
    pub(crate) fn fixture_dir() -> tempfile::TempDir {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../plot/tests/fixtures/helix3d");
        let dir = tempfile::tempdir().unwrap();
        for f in ["trajectory.csv", "summary.json"] {
            std::fs::copy(src.join(f), dir.path().join(f)).unwrap();
        }
        dir
    }

    #[test]
    fn embedded_code_cannot_close_its_element_and_the_markers_exist() {
        assert!(!VIEWER3D_JS.contains("</script"));
        for marker in ["/*@VIEWER_CSS@*/", "/*@VIEWER3D_JS@*/", "/*@RUN_JSON@*/", "@TITLE@", "@VERSION@"] {
            assert!(TEMPLATE.contains(marker), "{marker}");
        }
        assert!(!TEMPLATE.contains("http://") && !TEMPLATE.contains("https://"), "no network");
        assert!(!VIEWER3D_JS.contains("http://") && !VIEWER3D_JS.contains("https://"), "no network");
    }

    #[test]
    fn the_page_embeds_the_run_to_1e_10_and_the_scene() {
        let d = fixture_dir();
        let run = load_run_3d(d.path(), aeroarm_io::MAX_MEMORY_ROWS).unwrap();
        let v: serde_json::Value = serde_json::from_str(&view_json_3d(&run)).unwrap();
        let cols = v["columns"].as_object().unwrap();
        assert_eq!(cols.len(), VIEW_COLUMNS_3D.len(), "the fixture has every column the page reads");
        assert!(!cols.contains_key("zz_unknown"), "unknown columns are not embedded");
        let xe = run.get("x_e").unwrap();
        for (k, e) in cols["x_e"].as_array().unwrap().iter().enumerate() {
            assert!((e.as_f64().unwrap() - xe[k]).abs() <= 5e-11, "row {k}");
        }
        assert_eq!(v["meta"]["actuators"]["tau_z"], json!([-0.4, 0.4]));
        assert_eq!(v["meta"]["geometry"]["h"], json!(0.03));
        assert!(v["scene"]["items"].as_array().unwrap().iter().any(|i| i["name"] == "effector"));
        let page = render_3d(&run);
        assert!(page.contains("aeroarm · helix_fixture_3d (3-D)"));
        assert!(!page.contains("/*@"), "every marker replaced");
    }

    #[test]
    fn a_missing_contract_column_is_named_and_extra_columns_are_fine() {
        let d = fixture_dir();
        let csv = std::fs::read_to_string(d.path().join("trajectory.csv")).unwrap();
        std::fs::write(d.path().join("trajectory.csv"), csv.replacen(",d_l,", ",d_lateral,", 1)).unwrap();
        let e = write_view_3d(d.path()).unwrap_err().to_string();
        assert!(e.contains("`d_l`") && e.contains("trajectory.csv"), "{e}");
    }

    #[test]
    fn the_pictures_are_written_and_planar_runs_are_not_3d() {
        let d = fixture_dir();
        assert!(aeroarm_plot::data3d::is_3d_run(d.path()));
        let files = write_run_pictures_3d(d.path(), None, Pictures3 { figures: true, view: true }).unwrap();
        assert_eq!(files.len(), 11);
        assert!(files[0].ends_with("view.html"));
        for f in &files {
            assert!(std::fs::metadata(f).unwrap().len() > 1000, "{}", f.display());
        }
        // `aeroarm view` of the directory goes the 3-D way
        std::fs::remove_file(d.path().join("view.html")).unwrap();
        let p = crate::view::write_view(d.path()).unwrap();
        assert!(std::fs::read_to_string(p).unwrap().contains("AeroarmViewer3D"));
        let planar = tempfile::tempdir().unwrap();
        std::fs::write(planar.path().join("trajectory.csv"), "t,x,y,theta\n0,0,1,0\n").unwrap();
        assert!(!aeroarm_plot::data3d::is_3d_run(planar.path()));
    }
}
