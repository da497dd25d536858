//! A finished run as its output directory holds it (or `aeroarm run` keeps it in memory):
//! `trajectory.csv` (aeroarm-io's [`Trajectory`]) and the few facts of `summary.json`
//! (aeroarm-io's [`Summary`]) that figures and comparisons need.

use crate::PlotError;
use aeroarm_io::{Col, Status, Summary};
use std::path::Path;

/// The columns of `trajectory.csv` (aeroarm-io's reader; [`Col`] handles look them up).
pub use aeroarm_io::Trajectory;

/// The columns the figures draw (what `aeroarm run` keeps in memory for them).
pub const FIGURE_COLUMNS: [Col; 18] = [
    Col::Time,
    Col::X,
    Col::Y,
    Col::Theta,
    Col::ThetaC,
    Col::XRef,
    Col::YRef,
    Col::De,
    Col::Dm,
    Col::DeRef,
    Col::DmRef,
    Col::Thrust,
    Col::Flap,
    Col::Fm,
    Col::Fe,
    Col::Fc,
    Col::Penetration,
    Col::Contact,
];

/// The columns a run cannot be drawn or compared without.
const REQUIRED: [Col; 6] = [Col::Time, Col::X, Col::Y, Col::Theta, Col::XRef, Col::YRef];

/// A read error of a file of the run directory `dir` (every family's), with a hint at why an
/// I/O error happened: the run did not complete (`trajectory.csv.partial` is there) or `dir` is
/// not a run's output directory.
pub(crate) fn run_dir_error(e: aeroarm_io::Error, dir: &Path) -> PlotError {
    match e {
        aeroarm_io::Error::Io { path, source } => PlotError::Io {
            path,
            source,
            hint: if dir.join("trajectory.csv.partial").exists() {
                " (trajectory.csv.partial exists: the run did not complete)"
            } else {
                " (not the output directory of a completed `aeroarm run`?)"
            },
        },
        e => e.into(),
    }
}

impl From<aeroarm_io::Error> for PlotError {
    fn from(e: aeroarm_io::Error) -> Self {
        match e {
            aeroarm_io::Error::Io { path, source } => PlotError::Io { path, source, hint: "" },
            aeroarm_io::Error::Data { origin, message } => PlotError::Data { origin, message },
        }
    }
}

/// Actuator ranges `[lo, hi]` of a family's `M` inputs, in its `u` order and units (\[N\],
/// torques \[N m\]): the scenario's `[actuators]`. One type for every family: the planar
/// [`ActuatorRanges`] and the 3-D [`crate::data3d::InputLimits3`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputRanges<const M: usize>(pub [[f64; 2]; M]);

impl<const M: usize> InputRanges<M> {
    /// The ranges in `u` order.
    pub fn to_array(&self) -> [[f64; 2]; M] {
        self.0
    }

    /// From ranges in `u` order.
    pub fn from_array(a: [[f64; 2]; M]) -> Self {
        Self(a)
    }
}

/// The planar ranges of `u = [T, F, f_m, f_e]` \[N\].
pub type ActuatorRanges = InputRanges<4>;

/// What `summary.json` says about the run, as far as figures and comparisons need it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    /// Scenario name.
    pub scenario: String,
    /// Controller kind (`paper`, `vtol-baseline`, `open-loop`).
    pub controller: String,
    /// Plant model (`full`, `reduced`).
    pub model: String,
    /// Contact model (`none`, `kelvin-voigt`, `hunt-crossley`).
    pub contact_model: String,
    /// Wall position x_bar \[m\], when there is a wall.
    pub wall_x: Option<f64>,
    /// Actuator ranges, when the summary has them (written since figures exist).
    pub actuators: Option<ActuatorRanges>,
    /// How the run ended, with the stop time: `ok`, `crashed at t = 1.234 s`, ...
    pub status: String,
    /// What the always-on monitor saw that the run went on past (`below ground at t = 33.95 s,
    /// flipped at t = 32.10 s`), for the figures' titles; `None` when nothing.
    pub warning: Option<String>,
}

impl RunInfo {
    /// The facts of a summary (read from summary.json or built in memory). A run that stopped
    /// early (docs/hardening.md) is drawn up to its stop, and its label says so.
    pub fn from_summary(v: &Summary) -> Self {
        let actuators = v.actuators.map(|a| ActuatorRanges::from_array([a.thrust, a.flap, a.f_m, a.f_e]));
        let wall_x = if v.contact_model == "none" { None } else { v.wall_x.filter(|w| !w.is_nan()) };
        let status = match v.status {
            Status::Ok => "ok".to_string(),
            status => {
                let t = v.stop.as_ref().map_or(f64::NAN, |s| s.t);
                format!("{} at t = {t:.3} s", status.as_str())
            }
        };
        let events: Vec<String> = v.monitor_events.iter().filter(|e| e.ran_on).map(|e| e.short()).collect();
        let warning = (!events.is_empty()).then(|| events.join(", "));
        Self {
            status,
            warning,
            scenario: match v.status {
                Status::Ok => v.scenario.clone(),
                status => {
                    let t = v.stop.as_ref().map_or(f64::NAN, |s| s.t);
                    format!("{} ({} at t = {t:.3} s)", v.scenario, status.as_str())
                }
            },
            controller: v.controller.clone(),
            model: v.model.clone(),
            contact_model: v.contact_model.clone(),
            wall_x,
            actuators,
        }
    }
}

/// One finished run: its label (used in legends and tables), summary facts and trajectory.
#[derive(Clone, Debug)]
pub struct Run {
    /// Label in legends and tables (the scenario name, or the comparison's directory name).
    pub label: String,
    /// Facts from `summary.json`.
    pub info: RunInfo,
    /// `trajectory.csv`.
    pub trajectory: Trajectory,
}

impl Run {
    /// A run from its summary and trajectory (e.g. kept in memory by `aeroarm run`).
    pub fn new(summary: &Summary, trajectory: Trajectory, origin: &str) -> Result<Self, PlotError> {
        for c in REQUIRED {
            if trajectory.get(c).is_none() {
                return Err(PlotError::Data {
                    origin: origin.to_string(),
                    message: format!("missing column `{}`", c.name()),
                });
            }
        }
        let info = RunInfo::from_summary(summary);
        Ok(Self { label: info.scenario.clone(), info, trajectory })
    }

    /// Load `dir/trajectory.csv` and `dir/summary.json` of a completed run: the
    /// [`FIGURE_COLUMNS`] only, streamed and thinned to at most [`aeroarm_io::MAX_MEMORY_ROWS`]
    /// rows (plus the last; the same rows `aeroarm run` draws from), so memory is bounded
    /// whatever the file's length.
    pub fn load(dir: &Path) -> Result<Self, PlotError> {
        Self::load_rows(dir, aeroarm_io::MAX_MEMORY_ROWS)
    }

    /// [`Run::load`] with at most `max_rows` rows (plus the last) kept; `usize::MAX` keeps all.
    pub fn load_rows(dir: &Path, max_rows: usize) -> Result<Self, PlotError> {
        Self::load_rows_in(dir, max_rows, None).map(|(run, _)| run)
    }

    /// [`Run::load`] of the rows with `from <= t <= to` only (thinned among themselves to at
    /// most [`aeroarm_io::MAX_MEMORY_ROWS`]), and the first and last `t` of the whole file, to
    /// check the window against. The run has no rows when none lies in the window.
    pub fn load_window(dir: &Path, window: (f64, f64)) -> Result<(Self, (f64, f64)), PlotError> {
        let (run, span) = Self::load_rows_in(dir, aeroarm_io::MAX_MEMORY_ROWS, Some(window))?;
        Ok((run, span.unwrap_or((f64::NAN, f64::NAN))))
    }

    fn load_rows_in(
        dir: &Path,
        max_rows: usize,
        window: Option<(f64, f64)>,
    ) -> Result<(Self, Option<(f64, f64)>), PlotError> {
        let csv_path = dir.join("trajectory.csv");
        let hint = |e: aeroarm_io::Error| run_dir_error(e, dir);
        let summary = Summary::read(&dir.join("summary.json")).map_err(hint)?;
        let (trajectory, span) = match window {
            None => (Trajectory::read_thinned(&csv_path, &FIGURE_COLUMNS, max_rows).map_err(hint)?, None),
            Some(w) => {
                let (t, span) = Trajectory::read_window(&csv_path, &FIGURE_COLUMNS, max_rows, w).map_err(hint)?;
                (t, Some(span))
            }
        };
        Ok((Self::new(&summary, trajectory, &csv_path.display().to_string())?, span))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_facts() {
        let s = |text: &str| Summary::parse(text, "s.json").unwrap();
        let i = RunInfo::from_summary(&s(
            r#"{"status":"ok","scenario":"s","controller":"paper","model":"full","contact_model":"kelvin-voigt",
                "wall_x":1.1,"actuators":{"T":[0,30],"F":[-3,3],"f_m":[-7,7],"f_e":[-6,5]}}"#,
        ));
        assert_eq!(i.wall_x, Some(1.1));
        assert_eq!(i.actuators.unwrap().to_array(), [[0.0, 30.0], [-3.0, 3.0], [-7.0, 7.0], [-6.0, 5.0]]);
        let i = RunInfo::from_summary(&s(
            r#"{"status":"ok","scenario":"s","controller":"paper","model":"full","contact_model":"none","wall_x":1.0}"#,
        ));
        assert_eq!((i.wall_x, i.actuators), (None, None));
        let i = RunInfo::from_summary(&s(r#"{"status":"crashed","scenario":"s","stop":{"t":1.5,"reason":"y < 0"}}"#));
        assert_eq!(i.scenario, "s (crashed at t = 1.500 s)");
        let e = Summary::parse(r#"{"status":"failed"}"#, "s.json").unwrap_err().to_string();
        assert!(e.contains("s.json") && e.contains("failed"), "{e}");
    }
}
