//! A finished 3-D run (`[plant] model = "full-3d"`) as its output directory holds it:
//! `trajectory.csv` read **by header name** (the columns of `scenario-contract-3d.md` and any
//! extensions, in any order; extra columns are ignored) and the facts of `summary.json` the
//! pictures need (actuator ranges, the plant's r, h, c, the wall).
//!
//! A run is 3-D when its header has both `z` and `roll` ([`is_3d_header`]); the planar header has
//! neither.

use crate::data::{run_dir_error as hint, InputRanges};
use crate::PlotError;
use aeroarm_io::Trajectory;
use serde_json::{json, Value};
use std::path::Path;

/// The contract's 3-D `trajectory.csv` columns (`scenario-contract-3d.md`, "trajectory.csv
/// (3-D)"), in its order: the I/O crate's table ([`aeroarm_io::columns3::CONTRACT3`]), the one
/// place the names are written.
pub use aeroarm_io::columns3::CONTRACT3 as CONTRACT_COLUMNS_3D;

/// Extension columns the pictures use when the file has them: `contact` (1 in contact; without
/// it, `f_c > 0`), `penetration` δ \[m\] (without it, computed from the wall and O_e), and the
/// wall's plane per row, `wall_point_x/y/z` \[m\] and `wall_normal_x/y/z` (without them, the
/// wall of `summary.json`).
pub const EXTENSION_COLUMNS_3D: [&str; 8] = [
    "contact",
    "penetration",
    "wall_point_x",
    "wall_point_y",
    "wall_point_z",
    "wall_normal_x",
    "wall_normal_y",
    "wall_normal_z",
];

/// The wall's per-row point columns.
pub const WALL_POINT_COLUMNS: [&str; 3] = ["wall_point_x", "wall_point_y", "wall_point_z"];
/// The wall's per-row normal columns.
pub const WALL_NORMAL_COLUMNS: [&str; 3] = ["wall_normal_x", "wall_normal_y", "wall_normal_z"];

/// Whether the column `name` is a rate (`..._dot`, `omega_...`): the pictures draw none.
const fn is_rate(name: &str) -> bool {
    let b = name.as_bytes();
    let (dot, omega) = (b"_dot", b"omega_");
    let mut ends = b.len() >= dot.len();
    let mut i = 0;
    while ends && i < dot.len() {
        ends = b[b.len() - dot.len() + i] == dot[i];
        i += 1;
    }
    let mut starts = b.len() >= omega.len();
    let mut i = 0;
    while starts && i < omega.len() {
        starts = b[i] == omega[i];
        i += 1;
    }
    ends || starts
}

/// The names of `parts` one after another (without the rates when `no_rates`), as an array of
/// exactly `N`: a list of columns built at compile time from the lists that define them, so no
/// column name is written twice.
pub const fn join_names<const N: usize>(parts: &[&[&'static str]], no_rates: bool) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut p, mut k) = (0, 0);
    while p < parts.len() {
        let mut i = 0;
        while i < parts[p].len() {
            if !(no_rates && is_rate(parts[p][i])) {
                out[k] = parts[p][i];
                k += 1;
            }
            i += 1;
        }
        p += 1;
    }
    assert!(k == N, "join_names: N is not the number of names");
    out
}

/// The columns the 3-D figures draw: the contract's but the rates, then the
/// [`EXTENSION_COLUMNS_3D`]; all but the extensions must be present.
pub const FIGURE_COLUMNS_3D: [&str; 39] = join_names(&[&CONTRACT_COLUMNS_3D, &EXTENSION_COLUMNS_3D], true);

/// The `trajectory.csv` columns a 3-D page (view.html, the live page) embeds, those the run has:
/// the figures' columns ([`FIGURE_COLUMNS_3D`], the one list) and the yaw rate the page shows
/// beside them.
pub const VIEW_COLUMNS_3D: [&str; FIGURE_COLUMNS_3D.len() + 1] = join_names(&[&FIGURE_COLUMNS_3D, &["omega_z"]], false);

/// Whether a `trajectory.csv` header is a 3-D run's: it has both `z` and `roll`.
pub fn is_3d_header(names: &[String]) -> bool {
    names.iter().any(|n| n == "z") && names.iter().any(|n| n == "roll")
}

/// Whether `dir/trajectory.csv` is a 3-D run's (its header has `z` and `roll`); false when the
/// file cannot be read (the planar reader then says why).
pub fn is_3d_run(dir: &Path) -> bool {
    Trajectory::read_header(&dir.join("trajectory.csv")).is_ok_and(|h| is_3d_header(&h))
}

/// Actuator ranges `[lo, hi]` of the seven inputs `u = [T, F_x, F_y, tau_z, f_m, f_l, f_e]`
/// (\[N\], tau_z \[N m\]): the scenario's `[actuators]`, with `flap` for both F_x and F_y.
pub type InputLimits3 = InputRanges<7>;

impl InputLimits3 {
    /// The inputs' `trajectory.csv` column names, in `u` order.
    pub const COLUMNS: [&'static str; 7] = ["T", "F_x", "F_y", "tau_z", "f_m", "f_l", "f_e"];

    /// The summary's `actuators` object: each input under its column name (`T`, `F_x`, `F_y`,
    /// `tau_z`, `f_m`, `f_l`, `f_e`) or its scenario key (`thrust`, `flap` for both flaps,
    /// `yaw_torque`), as `[lo, hi]` or `{"lo": .., "hi": ..}`. `None` unless all seven are there.
    pub fn from_json(v: &Value) -> Option<Self> {
        const KEYS: [&[&str]; 7] = [
            &["T", "thrust"],
            &["F_x", "flap_x", "flap", "F"],
            &["F_y", "flap_y", "flap", "F"],
            &["tau_z", "yaw_torque"],
            &["f_m"],
            &["f_l"],
            &["f_e"],
        ];
        let mut out = [[0.0; 2]; 7];
        for (slot, keys) in out.iter_mut().zip(KEYS) {
            *slot = keys.iter().find_map(|k| range_of(v.get(*k)?))?;
        }
        Some(Self::from_array(out))
    }
}

impl From<&aeroarm_core::spatial::ActuatorLimits3> for InputLimits3 {
    fn from(l: &aeroarm_core::spatial::ActuatorLimits3) -> Self {
        Self::from_array(std::array::from_fn(|i| {
            let r = l.range(i);
            [r.lo, r.hi]
        }))
    }
}

fn range_of(v: &Value) -> Option<[f64; 2]> {
    let (lo, hi) = match v {
        Value::Array(a) if a.len() == 2 => (a[0].as_f64()?, a[1].as_f64()?),
        Value::Object(o) => (o.get("lo")?.as_f64()?, o.get("hi")?.as_f64()?),
        _ => return None,
    };
    (lo.is_finite() && hi.is_finite() && lo <= hi).then_some([lo, hi])
}

fn vec3_of(v: Option<&Value>) -> Option<[f64; 3]> {
    let a = v?.as_array()?;
    if a.len() != 3 {
        return None;
    }
    let out = [a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?];
    out.iter().all(|x| x.is_finite()).then_some(out)
}

/// The plant's arm and flap geometry \[m\] (contract: O_e = p + R [r + d_e, d_l, d_m − h]; the
/// flap forces act at p + R [0, 0, −c]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant3 {
    /// Forward offset r of the arm base from the c.g. \[m\].
    pub r: f64,
    /// Offset h of the arm base below the c.g. \[m\].
    pub h: f64,
    /// Distance c from the c.g. down to the flap forces \[m\].
    pub c: f64,
}

impl Default for Plant3 {
    /// The contract's example (Table I): r = 0.15 m, h = 0, c = 0.2 m.
    fn default() -> Self {
        Self { r: 0.15, h: 0.0, c: 0.2 }
    }
}

/// A wall plane: a point and the unit normal into the free side (contract, "Wall").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallPlane {
    /// A point of the surface \[m\].
    pub point: [f64; 3],
    /// Unit normal, pointing into the free side.
    pub normal: [f64; 3],
}

impl WallPlane {
    /// The plane through `point` with normal `normal` (normalized); `None` when the normal is
    /// zero or anything is not finite.
    pub fn new(point: [f64; 3], normal: [f64; 3]) -> Option<Self> {
        let n = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
        (n.is_finite() && n > 0.0 && point.iter().all(|v| v.is_finite()))
            .then(|| Self { point, normal: normal.map(|v| v / n) })
    }

    /// Penetration δ = −n·(p − point) of a point \[m\] (positive inside the wall).
    pub fn penetration(&self, p: [f64; 3]) -> f64 {
        -(0..3).map(|k| self.normal[k] * (p[k] - self.point[k])).sum::<f64>()
    }
}

/// What `summary.json` of a 3-D run says, as far as the pictures need it. Every fact is
/// optional: the pictures say what they do not know.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo3 {
    /// Scenario name.
    pub scenario: String,
    /// Controller kind (`paper`, `vtol-baseline`, `open-loop`).
    pub controller: String,
    /// Plant model (`full-3d`).
    pub model: String,
    /// Contact model (`none`, `kelvin-voigt`, `hunt-crossley`).
    pub contact_model: String,
    /// How the run ended: `ok`, `crashed at t = 1.234 s`, ...
    pub status: String,
    /// Actuator ranges (`actuators`), for the inputs' limit lines.
    pub limits: Option<InputLimits3>,
    /// r, h, c (`geometry` or `plant`); the contract's example when absent.
    pub plant: Plant3,
    /// Whether [`RunInfo3::plant`] came from the summary (else it is the default).
    pub plant_known: bool,
    /// The wall at t = 0 (`wall_point`, `wall_normal` at the top level, in `geometry` or in
    /// `contact`); `None` without a wall (`contact_model = "none"`) or when not given.
    pub wall: Option<WallPlane>,
}

impl Default for RunInfo3 {
    fn default() -> Self {
        Self {
            scenario: String::new(),
            controller: String::new(),
            model: "full-3d".into(),
            contact_model: String::new(),
            status: "ok".into(),
            limits: None,
            plant: Plant3::default(),
            plant_known: false,
            wall: None,
        }
    }
}

impl RunInfo3 {
    /// The facts of a parsed `summary.json`. Keys read (all optional): `scenario`,
    /// `controller`, `model`, `contact_model` (or `contact.model`), `status` and `stop.t`,
    /// `actuators` ([`InputLimits3::from_json`]), `geometry.{r,h,c}` (or `plant.{r,h,c}`),
    /// `wall_point`/`wall_normal` (top level, `geometry.` or `contact.`).
    pub fn from_summary_json(v: &Value) -> Self {
        let s = |key: &str| v.get(key).and_then(Value::as_str).map(str::to_string);
        let contact_model = s("contact_model")
            .or_else(|| v.get("contact").and_then(|c| c.get("model")).and_then(Value::as_str).map(str::to_string))
            .unwrap_or_default();
        let status = match s("status").as_deref() {
            None | Some("ok") => "ok".to_string(),
            Some(other) => match v.get("stop").and_then(|s| s.get("t")).and_then(Value::as_f64) {
                Some(t) => format!("{other} at t = {t:.3} s"),
                None => other.to_string(),
            },
        };
        let plant = ["geometry", "plant"].iter().find_map(|k| {
            let g = v.get(*k)?;
            let f = |name: &str| g.get(name).and_then(Value::as_f64).filter(|x| x.is_finite());
            Some(Plant3 { r: f("r")?, h: f("h")?, c: f("c")? })
        });
        let wall = if contact_model == "none" {
            None
        } else {
            [Some(v), v.get("geometry"), v.get("contact")]
                .into_iter()
                .flatten()
                .find_map(|o| WallPlane::new(vec3_of(o.get("wall_point"))?, vec3_of(o.get("wall_normal"))?))
        };
        Self {
            scenario: s("scenario").unwrap_or_default(),
            controller: s("controller").unwrap_or_default(),
            model: s("model").unwrap_or_else(|| "full-3d".into()),
            contact_model,
            status,
            // a 3-D summary.json writes the planar `actuators` as null beside `spatial.actuators`
            limits: v
                .get("actuators")
                .filter(|a| !a.is_null())
                .or_else(|| v.get("spatial").and_then(|s| s.get("actuators")))
                .and_then(InputLimits3::from_json),
            plant: plant.unwrap_or_default(),
            plant_known: plant.is_some(),
            wall,
        }
    }
}

/// One finished 3-D run: label, summary facts and trajectory columns (by name).
#[derive(Clone, Debug)]
pub struct Run3 {
    /// Label (the scenario name, or "run").
    pub label: String,
    /// Facts from `summary.json`.
    pub info: RunInfo3,
    /// `trajectory.csv` (the columns read).
    pub trajectory: Trajectory,
}

impl Run3 {
    /// A run from its facts and trajectory; `required` columns must all be present (the error
    /// names the first missing one and `origin`, the file).
    pub fn new(info: RunInfo3, trajectory: Trajectory, required: &[&str], origin: &str) -> Result<Self, PlotError> {
        check_columns(&trajectory, required, origin)?;
        if trajectory.is_empty() {
            return Err(PlotError::Data { origin: origin.into(), message: "no data rows".into() });
        }
        let label = if info.scenario.is_empty() { "run".to_string() } else { info.scenario.clone() };
        Ok(Self { label, info, trajectory })
    }

    /// Load `dir/summary.json` and the `columns` of `dir/trajectory.csv` (streamed, thinned to at
    /// most `max_rows` rows plus the last), requiring `required`.
    pub fn load_columns(dir: &Path, columns: &[&str], required: &[&str], max_rows: usize) -> Result<Self, PlotError> {
        let info = read_info(dir)?;
        let csv = dir.join("trajectory.csv");
        let t = Trajectory::read_thinned_named(&csv, columns, max_rows).map_err(|e| hint(e, dir))?;
        Self::new(info, t, required, &csv.display().to_string())
    }

    /// Load what the figures need ([`FIGURE_COLUMNS_3D`], at most
    /// [`aeroarm_io::MAX_MEMORY_ROWS`] rows plus the last).
    pub fn load(dir: &Path) -> Result<Self, PlotError> {
        Self::load_columns(dir, &FIGURE_COLUMNS_3D, &figure_required(), aeroarm_io::MAX_MEMORY_ROWS)
    }

    /// What the figures need of the rows with `t` in `window` \[s\] (at most
    /// [`aeroarm_io::MAX_MEMORY_ROWS`]), and the time span of the whole file (as the planar
    /// [`crate::Run::load_window`]); `None` when no row lies in the window.
    pub fn load_window(dir: &Path, window: (f64, f64)) -> Result<(Option<Self>, (f64, f64)), PlotError> {
        Self::load_columns_window(dir, &FIGURE_COLUMNS_3D, &figure_required(), window)
    }

    /// [`Run3::load_window`] of the `columns` named (`required` must all be present): the rows
    /// with `from <= t <= to` (none: `None`) and the whole file's first and last `t`.
    pub fn load_columns_window(
        dir: &Path,
        columns: &[&str],
        required: &[&str],
        window: (f64, f64),
    ) -> Result<(Option<Self>, (f64, f64)), PlotError> {
        let info = read_info(dir)?;
        let csv = dir.join("trajectory.csv");
        let (t, span) = Trajectory::read_window_named(&csv, columns, aeroarm_io::MAX_MEMORY_ROWS, window)
            .map_err(|e| hint(e, dir))?;
        if t.is_empty() {
            return Ok((None, span));
        }
        Ok((Some(Self::new(info, t, required, &csv.display().to_string())?), span))
    }

    /// A column by name, if present.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.trajectory.get_named(name)
    }

    /// A column that must be present (the error names it).
    pub fn column(&self, name: &str) -> Result<&[f64], PlotError> {
        self.get(name).ok_or_else(|| missing(name, "trajectory.csv"))
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.trajectory.len()
    }

    /// Whether each row is in contact: the `contact` column (> 0.5), else `f_c > 0`.
    pub fn in_contact(&self) -> Vec<bool> {
        match (self.get("contact"), self.get("f_c")) {
            (Some(c), _) => c.iter().map(|&v| v > 0.5).collect(),
            (None, Some(f)) => f.iter().map(|&v| v > 0.0).collect(),
            (None, None) => vec![false; self.rows()],
        }
    }

    /// The wall at row `i`: the `wall_point_*`/`wall_normal_*` columns when the file has them
    /// (NaN there: no wall), else the summary's wall.
    pub fn wall_at(&self, i: usize) -> Option<WallPlane> {
        let cols = |names: [&str; 3]| -> Option<[f64; 3]> {
            let mut out = [0.0; 3];
            for (o, n) in out.iter_mut().zip(names) {
                *o = *self.get(n)?.get(i)?;
            }
            Some(out)
        };
        match (cols(WALL_POINT_COLUMNS), cols(WALL_NORMAL_COLUMNS)) {
            (Some(p), Some(n)) => WallPlane::new(p, n),
            _ => self.info.wall,
        }
    }

    /// Whether the run has a wall at some row.
    pub fn has_wall(&self) -> bool {
        self.info.contact_model != "none" && (0..self.rows()).any(|i| self.wall_at(i).is_some())
    }

    /// Penetration δ per row \[m\]: the `penetration` column, else −n·(O_e − point) from the
    /// wall and `x_e, y_e, z_e` (NaN without a wall).
    pub fn penetration(&self) -> Vec<f64> {
        if let Some(p) = self.get("penetration") {
            return p.to_vec();
        }
        let (Some(xe), Some(ye), Some(ze)) = (self.get("x_e"), self.get("y_e"), self.get("z_e")) else {
            return vec![f64::NAN; self.rows()];
        };
        (0..self.rows()).map(|i| self.wall_at(i).map_or(f64::NAN, |w| w.penetration([xe[i], ye[i], ze[i]]))).collect()
    }

    /// What a 3-D page (view.html, the live page) says of the run beside its `columns`: the
    /// scenario, status, models, geometry, actuator ranges and the wall at t = 0.
    pub fn page_meta(&self, columns: &[&str]) -> Value {
        let i = &self.info;
        let limits = i.limits.map(|l| {
            Value::Object(
                InputLimits3::COLUMNS.iter().zip(l.to_array()).map(|(k, v)| (k.to_string(), json!(v))).collect(),
            )
        });
        json!({
            "kind": "3d",
            "scenario": i.scenario,
            "status": i.status,
            "model": i.model,
            "controller": i.controller,
            "contact_model": i.contact_model,
            "geometry": {"r": i.plant.r, "h": i.plant.h, "c": i.plant.c, "known": i.plant_known},
            "actuators": limits,
            "wall": i.wall.map(|w| json!({"point": w.point, "normal": w.normal})),
            "columns": columns,
        })
    }
}

/// The columns the figures cannot be drawn without: [`FIGURE_COLUMNS_3D`] but the extensions.
pub fn figure_required() -> Vec<&'static str> {
    FIGURE_COLUMNS_3D.iter().copied().filter(|c| !EXTENSION_COLUMNS_3D.contains(c)).collect()
}

fn missing(name: &str, origin: &str) -> PlotError {
    PlotError::Data {
        origin: origin.to_string(),
        message: format!(
            "no column `{name}` in the header (a 3-D run's trajectory.csv has the columns of scenario-contract-3d.md)"
        ),
    }
}

/// Every name of `required` must be a column of `t`: the error names the first missing one.
pub fn check_columns(t: &Trajectory, required: &[&str], origin: &str) -> Result<(), PlotError> {
    match required.iter().find(|c| t.get_named(c).is_none()) {
        Some(c) => Err(missing(c, origin)),
        None => Ok(()),
    }
}

/// Read and parse `dir/summary.json` into [`RunInfo3`].
pub fn read_info(dir: &Path) -> Result<RunInfo3, PlotError> {
    Ok(RunInfo3::from_summary_json(&read_summary_json(dir)?))
}

/// `dir/summary.json` parsed (a JSON object), or the error naming the file.
pub fn read_summary_json(dir: &Path) -> Result<Value, PlotError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|source| PlotError::Io {
        path: path.clone(),
        source,
        hint: " (not the output directory of a completed `aeroarm run`?)",
    })?;
    let v: Value = serde_json::from_str(&text).map_err(|e| PlotError::Data {
        origin: path.display().to_string(),
        message: format!("not the summary.json of a finished run: {e}"),
    })?;
    if !v.is_object() {
        return Err(PlotError::Data {
            origin: path.display().to_string(),
            message: "not the summary.json of a finished run: not a JSON object".into(),
        });
    }
    Ok(v)
}

/// The angle columns: interpolated along the shorter arc between rows.
pub const ANGLE_COLUMNS: [&str; 7] = ["roll", "pitch", "yaw", "roll_c", "pitch_c", "yaw_c", "yaw_ref"];

/// The channels of the instant `t` of `run`: each column linearly interpolated between the rows
/// around `t` (angles along the shorter arc, `contact` from the nearer row); and the row at or
/// before `t`.
pub fn sample(run: &Run3, t: f64) -> (usize, impl Fn(&str) -> f64 + '_) {
    let ts = run.get("t").unwrap_or(&[]);
    let n = ts.len();
    let i = match ts.partition_point(|&ti| ti <= t) {
        0 => 0,
        p => (p - 1).min(n.saturating_sub(1)),
    };
    let j = (i + 1).min(n.saturating_sub(1));
    let u = if j > i && ts[j] > ts[i] { ((t - ts[i]) / (ts[j] - ts[i])).clamp(0.0, 1.0) } else { 0.0 };
    let f = move |name: &str| -> f64 {
        let Some(c) = run.get(name) else { return f64::NAN };
        if c.is_empty() {
            return f64::NAN;
        }
        if name == "contact" {
            return c[if u < 0.5 { i } else { j }];
        }
        let (a, b) = (c[i], c[j]);
        if u == 0.0 {
            return a;
        }
        if ANGLE_COLUMNS.contains(&name) {
            let tau = 2.0 * std::f64::consts::PI;
            let d = (b - a) - tau * ((b - a) / tau).round();
            return a + d * u;
        }
        a + (b - a) * u
    };
    (i, f)
}

/// A row's values by name, for the scene (the exact row, no interpolation).
pub fn row(run: &Run3, i: usize) -> impl Fn(&str) -> f64 + '_ {
    move |name: &str| run.get(name).and_then(|c| c.get(i)).copied().unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figure_columns_are_the_contracts_but_the_rates_then_the_extensions() {
        let rates = ["x_dot", "roll_dot", "d_e_dot", "omega_x", "omega_z"];
        assert!(rates.iter().all(|r| CONTRACT_COLUMNS_3D.contains(r) && !FIGURE_COLUMNS_3D.contains(r)));
        let kept: Vec<&str> = CONTRACT_COLUMNS_3D.iter().copied().filter(|c| !is_rate(c)).collect();
        assert_eq!(kept.len(), 31);
        assert_eq!(&FIGURE_COLUMNS_3D[..31], kept.as_slice());
        assert_eq!(FIGURE_COLUMNS_3D[31..], EXTENSION_COLUMNS_3D);
        assert!(!is_rate("d_e") && !is_rate("omega") && is_rate("omega_y") && is_rate("z_dot"));
    }
    use serde_json::json;

    #[test]
    fn the_summary_gives_limits_under_either_key_set_and_the_wall_unless_there_is_none() {
        let a = RunInfo3::from_summary_json(&json!({
            "status": "ok", "scenario": "s", "contact_model": "kelvin-voigt",
            "actuators": {"thrust": [0, 30], "flap": [-3, 3], "yaw_torque": [-0.5, 0.5], "f_m": [-7, 7],
                          "f_l": [-6, 6], "f_e": [-5, 5]},
            "geometry": {"r": 0.2, "h": 0.05, "c": 0.25, "wall_point": [1, 0, 0], "wall_normal": [-2, 0, 0]},
        }));
        let l = a.limits.unwrap();
        assert_eq!(
            l.to_array(),
            [[0.0, 30.0], [-3.0, 3.0], [-3.0, 3.0], [-0.5, 0.5], [-7.0, 7.0], [-6.0, 6.0], [-5.0, 5.0]]
        );
        assert_eq!(a.plant, Plant3 { r: 0.2, h: 0.05, c: 0.25 });
        assert!(a.plant_known);
        assert_eq!(a.wall.unwrap().normal, [-1.0, 0.0, 0.0], "normalized");
        let b = RunInfo3::from_summary_json(&json!({
            "status": "crashed", "stop": {"t": 1.5},
            "contact": {"model": "none", "wall_point": [1, 0, 0], "wall_normal": [-1, 0, 0]},
            "actuators": {"T": {"lo": 0, "hi": 30}, "F_x": [-3, 3], "F_y": [-2, 2], "tau_z": [-1, 1], "f_m": [-7, 7],
                          "f_l": [-7, 7]},
        }));
        assert_eq!(b.status, "crashed at t = 1.500 s");
        assert_eq!(b.limits, None, "f_e missing: no limits");
        assert_eq!(b.wall, None, "contact model none");
        assert!(!b.plant_known && b.plant == Plant3::default());
        // a reversed range is not a range
        assert_eq!(range_of(&json!([3, -3])), None);
        // the 3-D runner's summary.json keeps them under `spatial.actuators`
        let c = RunInfo3::from_summary_json(&json!({
            "spatial": {"actuators": {"T": [0, 20], "F_x": [-3, 3], "F_y": [-3, 3], "tau_z": [-0.5, 0.5],
                                      "f_m": [-7, 7], "f_l": [-4, 4], "f_e": [-7, 7]}},
        }));
        assert_eq!(c.limits.unwrap().to_array()[0], [0.0, 20.0]);
        assert_eq!(c.limits.unwrap().to_array()[5], [-4.0, 4.0]);
        // ... beside the planar key `actuators`, which a 3-D summary.json writes as null
        let d = RunInfo3::from_summary_json(&json!({
            "actuators": null,
            "spatial": {"actuators": {"T": [0, 20], "F_x": [-3, 3], "F_y": [-3, 3], "tau_z": [-0.5, 0.5],
                                      "f_m": [-7, 7], "f_l": [-4, 4], "f_e": [-7, 7]}},
        }));
        assert_eq!(d.limits, c.limits);
    }

    #[test]
    fn a_missing_column_is_named() {
        let t = Trajectory::from_columns(vec!["t".into(), "x".into()], vec![vec![0.0], vec![1.0]]);
        let e = Run3::new(RunInfo3::default(), t, &["t", "x", "z"], "dir/trajectory.csv").unwrap_err().to_string();
        assert!(e.contains("dir/trajectory.csv") && e.contains("`z`"), "{e}");
    }

    #[test]
    fn penetration_comes_from_the_wall_when_the_column_is_absent() {
        let names = [
            "t",
            "x_e",
            "y_e",
            "z_e",
            "wall_point_x",
            "wall_point_y",
            "wall_point_z",
            "wall_normal_x",
            "wall_normal_y",
            "wall_normal_z",
        ];
        let cols = vec![
            vec![0.0, 1.0],
            vec![1.0, 1.2],
            vec![0.0, 0.0],
            vec![0.0, 0.0],
            vec![1.1, 1.1],
            vec![0.0, 0.0],
            vec![0.0, 0.0],
            vec![-1.0, f64::NAN],
            vec![0.0, 0.0],
            vec![0.0, 0.0],
        ];
        let t = Trajectory::from_columns(names.iter().map(|s| s.to_string()).collect(), cols);
        let r = Run3::new(RunInfo3::default(), t, &["t"], "mem").unwrap();
        let d = r.penetration();
        assert!((d[0] + 0.1).abs() < 1e-12, "1 m is 0.1 m clear of the wall at 1.1 m: {}", d[0]);
        assert!(d[1].is_nan(), "a NaN normal: no wall at that row");
        assert!(is_3d_header(&["t".into(), "z".into(), "roll".into()]));
        assert!(!is_3d_header(&["t".into(), "x".into(), "y".into(), "theta".into()]));
    }
}
