//! `DIR/view.html`: one self-contained page (no network) that animates a run and plots it, for
//! every plant family: one code path ([`ViewRun`]: the run's embedded JSON, its title and its
//! page) over a planar run ([`RunData`]) and a 3-D run ([`Run3`]), and the 3-D run's other
//! pictures (its figures, [`write_run_pictures_3d`]).
//!
//! A planar page is `assets/view.html` with the shared drawing code (`assets/viewer.js`, also used by
//! the live page in `web/`), its styles, and the run embedded as JSON: `{meta, columns, scene}`, where
//! `meta` comes from `summary.json` (geometry, actuator ranges, metrics) and `columns` holds the
//! [`VIEW_COLUMNS`] of `trajectory.csv`, every `stride`-th row so that at most [`MAX_ROWS`] rows
//! are embedded, and `scene` the display list of [`scene_of`] (the docking run at 1 kHz output,
//! 60 001 rows, gives 1.7 MB; at 100 Hz 1.0 MB). `aeroarm run`
//! writes it; `aeroarm view` rewrites it from the files of a finished run, and `aeroarm animate`
//! reads the same data (streamed and thinned the same way, see [`crate::animate::load`]).
//!
//! A 3-D page (`[plant] model = "full-3d"`) is the same `assets/view.html` with the 3-D renderer
//! (`assets/viewer3d.js`, after `assets/viewer.js` whose player parts it uses), the same styles and the run embedded as JSON `{meta, columns, scene}`:
//! `meta` from `summary.json` (geometry r, h, c, the seven actuator ranges, the wall), `columns`
//! the [`VIEW_COLUMNS_3D`] the file has, every `stride`-th row as above, and `scene` the compact
//! display list of [`aeroarm_plot::scene3d::Scene3::to_json`]. The pose, joint, effector and wall
//! columns are embedded to 1e-10 (the page recomputes O_e from the joints to 1e-9), forces to
//! 1e-5 N. A run is 3-D when its `trajectory.csv` header has `z` and `roll`
//! ([`aeroarm_plot::data3d::is_3d_run`]); `aeroarm view`, `aeroarm animate` and `aeroarm plot`
//! tell the families apart by that.
//!
//! A multirotor page (`[plant] model = "multirotor"`, [`RunMrView`]) is the 3-D page with the
//! vehicle drawn from its URDF (each link's `<visual>` boxes, cylinders, spheres, meshes as their
//! bounding boxes, posed per row by the tree's forward kinematics of the `q_<joint>` columns) and
//! the rotors from the scenario's table; its `scene` carries the `bodies` and the page's plots
//! and readout by joint and rotor name. [`write_run_pictures_mr`] writes it and the figures.
//! A run is a multirotor's when its summary.json says `model = "multirotor"`
//! ([`aeroarm_plot::data_mr::is_multirotor_run`]), checked before the 3-D header test.

use aeroarm_core::multirotor::rotors::Rotor;
use aeroarm_io::{Col, Summary, Trajectory};
use aeroarm_plot::data3d::{
    InputLimits3, Run3, CONTRACT_COLUMNS_3D, EXTENSION_COLUMNS_3D, FIGURE_COLUMNS_3D, VIEW_COLUMNS_3D,
};
use aeroarm_plot::data_mr::RunMr;
use aeroarm_plot::scene::{Geometry, Scene, State};
use aeroarm_plot::scene3d::Scene3;
use aeroarm_plot::vehicle3d::RotorGeom;
use aeroarm_plot::PlotError;
use aeroarm_sim::urdf::UrdfModel;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("../assets/view.html");
const VIEWER_JS: &str = include_str!("../assets/viewer.js");
/// The 3-D page's code: the shared player parts of `viewer.js` first (`AeroarmViewer.kit`), then
/// the 3-D renderer that uses them.
const VIEWER3D_JS: &str = concat!(include_str!("../assets/viewer.js"), "\n", include_str!("../assets/viewer3d.js"));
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

/// A finished run of one plant family as its page sees it: the one code path of view.html
/// ([`render`], [`write_view_of`]) over both families.
pub trait ViewRun {
    /// The family's drawing code, inlined into the page.
    const SCRIPT: &'static str;
    /// What the title says after the scenario's name (`" (3-D)"`).
    const TITLE_SUFFIX: &'static str;
    /// The scenario's name (empty when the summary has none).
    fn scenario(&self) -> &str;
    /// The run as the page embeds it: `{"meta": {...}, "columns": {...}, "scene": {...}}`.
    fn view_json(&self) -> String;
}

/// Append `"name":[v, ...]` for each `(name, column, decimals)` of `columns`, the rows `kept` of
/// each, comma-separated (what both families' `columns` object holds).
fn push_columns<'a>(out: &mut String, columns: impl Iterator<Item = (&'a str, &'a [f64], i32)>, kept: &[usize]) {
    for (j, (name, c, d)) in columns.enumerate() {
        if j > 0 {
            out.push(',');
        }
        let _ = write!(out, "\"{name}\":");
        aeroarm_plot::scene::push_array(out, kept.iter().map(|&k| c[k]), d);
    }
}

/// `{"meta":META,"columns":{COLUMNS},"scene":SCENE}` of a page, `columns` written by `columns`.
fn page_json(meta: &serde_json::Value, capacity: usize, columns: impl FnOnce(&mut String), scene: &str) -> String {
    let mut out = String::with_capacity(capacity + scene.len() + 1024);
    out.push_str("{\"meta\":");
    out.push_str(&meta.to_string());
    out.push_str(",\"columns\":{");
    columns(&mut out);
    out.push_str("},\"scene\":");
    out.push_str(scene);
    out.push('}');
    out
}

impl ViewRun for RunData {
    const SCRIPT: &'static str = VIEWER_JS;
    const TITLE_SUFFIX: &'static str = "";
    fn scenario(&self) -> &str {
        &self.summary.scenario
    }
    /// `scene`: [`Scene::to_json`] over the embedded rows.
    fn view_json(&self) -> String {
        let run = self;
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
        // the scene: its static part once, its derived channels per embedded row
        let states: Vec<State> = kept.iter().map(|&i| state_of_row(run, i)).collect();
        let scene = scene_of(run).to_json(&states).to_string();
        let cols = columns.iter().map(|c| (c.name(), run.column(*c).expect("filtered above"), decimals(*c)));
        page_json(&meta, kept.len() * columns.len() * 10, |out| push_columns(out, cols, &kept), &scene)
    }
}

/// Escape text for an HTML element's content.
pub(crate) fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The whole page for `run`.
pub fn render<R: ViewRun>(run: &R) -> String {
    // `<` only occurs inside JSON strings, where `\u003c` means the same and cannot close the
    // <script> element.
    let data = run.view_json().replace('<', "\\u003c");
    let name = if run.scenario().is_empty() { "run" } else { run.scenario() };
    TEMPLATE
        .replace("@TITLE@", &html_escape(&format!("aeroarm · {name}{}", R::TITLE_SUFFIX)))
        .replace("@VERSION@", env!("CARGO_PKG_VERSION"))
        .replace("/*@VIEWER_CSS@*/", VIEWER_CSS)
        .replace("/*@VIEWER_JS@*/", R::SCRIPT)
        .replace("/*@RUN_JSON@*/", &data)
}

/// Write `dir/view.html` from the run's files (under a temporary name, then renamed), of either
/// family (a 3-D run's header has `z` and `roll`).
pub fn write_view(dir: &Path) -> Result<PathBuf, ViewError> {
    if aeroarm_plot::data_mr::is_multirotor_run(dir) {
        return write_view_of(&RunMrView::load(dir, None, aeroarm_io::MAX_MEMORY_ROWS, false)?, dir);
    }
    if aeroarm_plot::data3d::is_3d_run(dir) {
        return write_view_of(&load_run_3d(dir, aeroarm_io::MAX_MEMORY_ROWS)?, dir);
    }
    write_view_of(&load_run_rows(dir, Some(aeroarm_io::MAX_MEMORY_ROWS))?, dir)
}

/// Write `dir/view.html` for `run` (under a temporary name, then renamed).
pub fn write_view_of<R: ViewRun>(run: &R, dir: &Path) -> Result<PathBuf, ViewError> {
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

// -------------------------------------------------------------------------------------------------
// 3-D runs

/// The columns the 3-D page cannot be drawn without: every contract column it embeds.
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

/// Decimals kept per 3-D column: the pose, joints, effector and wall to 1e-10 (O_e recomputed in
/// the page agrees with x_e, y_e, z_e to 1e-9), time to 1e-6 s, flags whole, the rest to 1e-5.
fn decimals_3d(name: &str) -> i32 {
    match name {
        "t" => 6,
        "contact" => 0,
        "x" | "y" | "z" | "roll" | "pitch" | "yaw" | "d_m" | "d_l" | "d_e" | "x_e" | "y_e" | "z_e" => 10,
        n if n.starts_with("wall_") => 10,
        _ => 5,
    }
}

impl ViewRun for Run3 {
    const SCRIPT: &'static str = VIEWER3D_JS;
    const TITLE_SUFFIX: &'static str = " (3-D)";
    fn scenario(&self) -> &str {
        &self.info.scenario
    }
    fn view_json(&self) -> String {
        let run = self;
        let rows = run.rows();
        let s = stride(rows, MAX_ROWS);
        let kept = kept_rows(rows, s);
        let names: Vec<&str> = VIEW_COLUMNS_3D.iter().copied().filter(|c| run.get(c).is_some()).collect();
        let mut meta = run.page_meta(&names);
        meta["rows"] = json!(run.trajectory.source_rows());
        meta["stride"] = json!(s * run.trajectory.source_stride());
        meta["aeroarm_version"] = json!(env!("CARGO_PKG_VERSION"));
        let scene = Scene3::of_run(run).to_json().to_string();
        let cols = names.iter().map(|&n| (n, run.get(n).expect("filtered above"), decimals_3d(n)));
        page_json(&meta, kept.len() * names.len() * 12 + 7168, |out| push_columns(out, cols, &kept), &scene)
    }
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

/// What `aeroarm run` of a 3-D scenario (and `aeroarm plot` of a 3-D run) calls once
/// `dir/trajectory.csv` and `dir/summary.json` are written: read the run back once (by header
/// name, thinned to [`aeroarm_io::MAX_MEMORY_ROWS`] rows) and write what `which` asks — the
/// figures (`position`, `attitude`, `arm`, `inputs`, `contact` .png/.svg, the inputs with
/// `limits` or, when `None`, the summary's `actuators`) and `view.html`. Returns the files written.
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
        files.push(write_view_of(run, dir)?);
    }
    if which.figures {
        files.extend(aeroarm_plot::figures3d::write_run_figures_3d(run, limits, dir).map_err(view_error)?);
    }
    Ok(files)
}

// -------------------------------------------------------------------------------------------------
// Multirotor runs

/// A multirotor run as its page and its GIF see it: the rows by name, and its scene (the links
/// drawn from the URDF's geometry, the rotors from the scenario's table).
#[derive(Clone, Debug)]
pub struct RunMrView {
    /// The rows and facts.
    pub run: RunMr,
    /// The scene.
    pub scene: Scene3,
}

/// The URDF and the rotor table of a multirotor scenario, as the pictures need them.
pub struct VehicleMr<'a> {
    /// The URDF as loaded.
    pub urdf: &'a UrdfModel,
    /// The rotors (`[[rotors]]`, in order).
    pub rotors: &'a [Rotor],
}

fn rotor_geom(r: &Rotor) -> RotorGeom {
    RotorGeom { position: r.position.into(), axis: r.axis.into(), spin: r.spin, thrust_max: r.thrust.hi }
}

impl RunMrView {
    /// Read the multirotor run in `dir` (at most `max_rows` rows plus the last); the vehicle from
    /// `vehicle`, else from the summary (`multirotor.urdf`, `multirotor.rotor_table`); what
    /// cannot be drawn as written is said on stderr unless `quiet`.
    pub fn load(dir: &Path, vehicle: Option<&VehicleMr>, max_rows: usize, quiet: bool) -> Result<Self, ViewError> {
        let run = RunMr::load(dir, max_rows).map_err(view_error)?;
        Ok(Self::of(run, vehicle, quiet))
    }

    /// [`RunMrView::load`] of a run already read.
    pub fn of(run: RunMr, vehicle: Option<&VehicleMr>, quiet: bool) -> Self {
        let mut notes = Vec::new();
        let loaded;
        let (urdf, rotors): (Option<&UrdfModel>, Option<Vec<RotorGeom>>) = match vehicle {
            Some(v) => (Some(v.urdf), Some(v.rotors.iter().map(rotor_geom).collect())),
            None => {
                loaded = match run.info.urdf.as_deref().map(|p| aeroarm_sim::urdf::load(Path::new(p))) {
                    Some(Ok(m)) => Some(m),
                    Some(Err(e)) => {
                        notes.push(format!("the links are not drawn: {e}"));
                        None
                    }
                    None => {
                        notes.push("the links are not drawn: summary.json names no URDF".into());
                        None
                    }
                };
                if run.info.rotor_table.is_empty() {
                    notes.push("the rotors are not drawn: summary.json has no rotor table (an older aeroarm?)".into());
                }
                (loaded.as_ref(), None)
            }
        };
        let scene = run.scene(urdf, rotors.as_deref(), &mut notes);
        if !quiet {
            for n in notes {
                eprintln!("note: {n}");
            }
        }
        Self { run, scene }
    }
}

/// Decimals kept per multirotor column: the 3-D rule, and the joints to 1e-10 (the page poses
/// the links from them).
fn decimals_mr(name: &str) -> i32 {
    if name.starts_with("q_") && !name.starts_with("q_ref_") {
        10
    } else {
        decimals_3d(name)
    }
}

impl ViewRun for RunMrView {
    const SCRIPT: &'static str = VIEWER3D_JS;
    const TITLE_SUFFIX: &'static str = " (multirotor)";
    fn scenario(&self) -> &str {
        &self.run.run.info.scenario
    }
    fn view_json(&self) -> String {
        let run = &self.run.run;
        let rows = run.rows();
        let s = stride(rows, MAX_ROWS);
        let kept = kept_rows(rows, s);
        let all = self.run.info.picture_columns();
        let names: Vec<&str> = all.iter().map(String::as_str).filter(|c| run.get(c).is_some()).collect();
        let mut meta = run.page_meta(&names);
        // `kind` stays "3d" (the page draws it with the 3-D viewer); the family is said beside it
        meta["family"] = json!("multirotor");
        meta["joints"] = json!(self.run.info.joints);
        meta["rotors"] = json!(self.run.info.rotors);
        meta["actuators"] = json!(self.run.info.actuators);
        meta["rows"] = json!(run.trajectory.source_rows());
        meta["stride"] = json!(s * run.trajectory.source_stride());
        meta["aeroarm_version"] = json!(env!("CARGO_PKG_VERSION"));
        let scene = self.scene.to_json().to_string();
        let cols = names.iter().map(|&n| (n, run.get(n).expect("filtered above"), decimals_mr(n)));
        page_json(&meta, kept.len() * names.len() * 12 + 7168, |out| push_columns(out, cols, &kept), &scene)
    }
}

/// The entry point of a multirotor run's pictures (`aeroarm run` calls it once
/// `dir/trajectory.csv` and `dir/summary.json` are written; `aeroarm view`/`plot` with
/// `vehicle = None`, from the summary): read the run back once (by header name, thinned to
/// [`aeroarm_io::MAX_MEMORY_ROWS`] rows) and write what `which` asks — view.html (the links
/// drawn from the URDF's geometry, the rotors from the table) and the figures `position`,
/// `attitude`, `joints`, `thrusts`, `efforts`, `contact` (.png/.svg). Returns the files written.
pub fn write_run_pictures_mr(
    dir: &Path,
    vehicle: Option<&VehicleMr>,
    which: Pictures3,
    quiet: bool,
) -> Result<Vec<PathBuf>, ViewError> {
    let run = RunMr::load(dir, aeroarm_io::MAX_MEMORY_ROWS).map_err(view_error)?;
    let mut files = Vec::new();
    if which.figures {
        files.extend(write_figures_mr(&run, vehicle, dir)?);
    }
    if which.view {
        let page = RunMrView::of(run, vehicle, quiet);
        files.insert(0, write_view_of(&page, dir)?);
    }
    Ok(files)
}

/// The figures of the multirotor run `run` (its rows: the whole run, or a time window's) into
/// `dir`, the joints' units from `vehicle`'s URDF or the one the summary names.
pub fn write_figures_mr(run: &RunMr, vehicle: Option<&VehicleMr>, dir: &Path) -> Result<Vec<PathBuf>, ViewError> {
    let units = match vehicle {
        Some(v) => aeroarm_plot::vehicle3d::joint_units(v.urdf),
        None => run
            .info
            .urdf
            .as_deref()
            .and_then(|p| aeroarm_sim::urdf::load(Path::new(p)).ok())
            .map(|m| aeroarm_plot::vehicle3d::joint_units(&m))
            .unwrap_or_default(),
    };
    let sheets = aeroarm_plot::figures3d::sheets_mr(&run.info, &units);
    aeroarm_plot::figures3d::write_sheets(&run.run, &sheets, dir).map_err(view_error)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use aeroarm_plot::scene::push_number;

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
    fn embedded_code_cannot_close_its_element_and_the_markers_exist() {
        assert!(!VIEWER_CSS.contains("</style"));
        for marker in ["/*@VIEWER_CSS@*/", "/*@VIEWER_JS@*/", "/*@RUN_JSON@*/", "@TITLE@", "@VERSION@"] {
            assert!(TEMPLATE.contains(marker), "{marker}");
        }
        for script in [VIEWER_JS, VIEWER3D_JS] {
            assert!(!script.contains("</script"));
        }
        for text in [TEMPLATE, VIEWER_JS, VIEWER3D_JS] {
            assert!(!text.contains("http://") && !text.contains("https://"), "no network");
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
        let data: serde_json::Value = serde_json::from_str(&run.view_json()).unwrap();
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
    fn the_page_embeds_the_run_to_1e_10_and_the_scene() {
        let d = fixture_dir();
        let run = load_run_3d(d.path(), aeroarm_io::MAX_MEMORY_ROWS).unwrap();
        let v: serde_json::Value = serde_json::from_str(&run.view_json()).unwrap();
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
        let page = render(&run);
        assert!(page.contains("aeroarm · helix_fixture_3d (3-D)"));
        assert!(!page.contains("/*@"), "every marker replaced");
    }

    #[test]
    fn a_missing_contract_column_is_named_and_extra_columns_are_fine() {
        let d = fixture_dir();
        let csv = std::fs::read_to_string(d.path().join("trajectory.csv")).unwrap();
        std::fs::write(d.path().join("trajectory.csv"), csv.replacen(",d_l,", ",d_lateral,", 1)).unwrap();
        let e = write_view(d.path()).unwrap_err().to_string();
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
        let p = write_view(d.path()).unwrap();
        assert!(std::fs::read_to_string(p).unwrap().contains("AeroarmViewer3D"));
        let planar = tempfile::tempdir().unwrap();
        std::fs::write(planar.path().join("trajectory.csv"), "t,x,y,theta\n0,0,1,0\n").unwrap();
        assert!(!aeroarm_plot::data3d::is_3d_run(planar.path()));
    }
}
