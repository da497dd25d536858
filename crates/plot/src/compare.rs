//! Metrics that compare runs of one plant family — planar, 3-D or multirotor — computed from
//! their trajectories (`trajectory.csv` rows) and their summaries (`summary.json`), and the
//! tables `compare.md` / `compare.json`. One code path for every family: the family gives the
//! columns ([`FamilyColumns`], named from the I/O crate's column tables), everything else is the
//! same.
//!
//! Definitions (over the output rows of `trajectory.csv`):
//! - position error `e = |p − p*|` \[m\] with p the family's position (planar `[x, y]`, 3-D and
//!   multirotor `[x, y, z]`, the base's); *free flight* = rows not in contact, *contact* = rows
//!   in contact (the `contact` column); max and RMS of `e` in each;
//! - *arm phase* = from the first row where one of the arm's references (planar d_e*, d_m*;
//!   3-D d_m*, d_l*, d_e*; multirotor q*_j of each joint) has left its initial value (or the
//!   first contact, if earlier) to the end: the base's error while the arm moves and pushes;
//! - contact-force settling: with `f_c(T)` the final contact force, the time from the first contact
//!   until `f_c` stays within 5 % of `f_c(T)` for good; `n/a` without contact, when the contact is
//!   lost by the end, or when the band is not held for at least [`SETTLE_HOLD`] before the end;
//! - the family part of the rows: max |·| of the family's attitude and arm-effort columns
//!   (planar θ, f_e, f_m; 3-D roll, pitch, f_e, f_l, f_m; multirotor roll, pitch, tau_j).
//!
//! And, as the run's `summary.json` has them (the runner's monitor at every control sample,
//! the same numbers for every family, docs/benchmark.md): max and final |p − p*|, force RMSE,
//! peak impact force, time to steady contact, arm energy, time in contact, the time each input
//! was saturated (by input name), and the family's own numbers (3-D and multirotor: max tilt,
//! max yaw error; multirotor: RMS |p − p*|, samples where the allocation saturated).

use crate::data::{RunInfo, Trajectory};
use crate::PlotError;
use aeroarm_io::columns_multirotor::ColMr;
use aeroarm_io::{Col, Col3, Summary};
use aeroarm_sim::scenario::Family;
use serde_json::json;
use std::path::Path;

/// Settling band: a fraction of the final contact force.
pub const SETTLE_BAND: f64 = 0.05;
/// The band must hold at least this long before the end of the run to count as settled \[s\].
pub const SETTLE_HOLD: f64 = 1.0;

/// One column whose max |·| the tables give (the family part of the rows).
#[derive(Clone, Debug, PartialEq)]
pub struct Extremum {
    /// The `trajectory.csv` column.
    pub column: String,
    /// How the table names it (`θ` for the planar `theta`, else the column).
    pub label: String,
    /// An angle \[rad\], shown in degrees.
    pub angle: bool,
}

impl Extremum {
    fn new(column: &str, label: &str, angle: bool) -> Self {
        Self { column: column.into(), label: label.into(), angle }
    }
}

/// The `trajectory.csv` columns a comparison reads, by family: named from the I/O crate's tables
/// (planar [`Col`], 3-D [`Col3`], multirotor [`ColMr`] and its per-joint names).
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyColumns {
    /// The family.
    pub family: Family,
    /// The position p (the base's) \[m\].
    pub position: Vec<String>,
    /// Its reference p*, in the same order.
    pub reference: Vec<String>,
    /// The arm's references (the arm phase starts when one leaves its initial value).
    pub arm_refs: Vec<String>,
    /// The family part of the rows: max |·| of each.
    pub extrema: Vec<Extremum>,
}

impl FamilyColumns {
    /// The planar family: p = [x, y], arm d_e*, d_m*, extrema θ, f_e, f_m.
    pub fn planar() -> Self {
        let n = |c: &[Col]| c.iter().map(|c| c.name().to_string()).collect();
        Self {
            family: Family::Planar,
            position: n(&[Col::X, Col::Y]),
            reference: n(&[Col::XRef, Col::YRef]),
            arm_refs: n(&[Col::DeRef, Col::DmRef]),
            extrema: vec![
                Extremum::new(Col::Theta.name(), "θ", true),
                Extremum::new(Col::Fe.name(), Col::Fe.name(), false),
                Extremum::new(Col::Fm.name(), Col::Fm.name(), false),
            ],
        }
    }

    /// The 3-D family: p = [x, y, z], arm d_m*, d_l*, d_e*, extrema roll, pitch, f_e, f_l, f_m.
    pub fn spatial() -> Self {
        let n = |c: &[Col3]| c.iter().map(|c| c.name().to_string()).collect();
        Self {
            family: Family::Spatial,
            position: n(&[Col3::X, Col3::Y, Col3::Z]),
            reference: n(&[Col3::XRef, Col3::YRef, Col3::ZRef]),
            arm_refs: n(&[Col3::DmRef, Col3::DlRef, Col3::DeRef]),
            extrema: [(Col3::Roll, true), (Col3::Pitch, true), (Col3::Fe, false), (Col3::Fl, false), (Col3::Fm, false)]
                .map(|(c, angle)| Extremum::new(c.name(), c.name(), angle))
                .to_vec(),
        }
    }

    /// The multirotor family with these actuated `joints` (URDF names) and `rotors`: p = [x, y,
    /// z] of the base, arm q*_j (`q_ref_<joint>`), extrema roll, pitch and each joint's effort
    /// (`tau_<joint>`), the names of the run's own table ([`aeroarm_io::columns_multirotor::table`]).
    pub fn multirotor(joints: &[String], rotors: usize) -> Self {
        let n = |c: &[ColMr]| c.iter().map(|c| c.name().to_string()).collect();
        let table = aeroarm_io::columns_multirotor::table(joints, rotors);
        let per_joint = |first: ColMr| -> Vec<String> {
            table
                .names()
                .zip(table.columns())
                .filter(|(_, c)| ColMr::from_name(c.name).and_then(ColMr::repeat).is_some_and(|(f, _)| f == first))
                .map(|(n, _)| n.to_string())
                .collect()
        };
        let mut extrema: Vec<Extremum> =
            [ColMr::Roll, ColMr::Pitch].map(|c| Extremum::new(c.name(), c.name(), true)).to_vec();
        extrema.extend(per_joint(ColMr::Tau1).iter().map(|c| Extremum::new(c, c, false)));
        Self {
            family: Family::Multirotor,
            position: n(&[ColMr::X, ColMr::Y, ColMr::Z]),
            reference: n(&[ColMr::XRef, ColMr::YRef, ColMr::ZRef]),
            arm_refs: per_joint(ColMr::QRef1),
            extrema,
        }
    }

    /// The columns of the family a run's summary names (`model`; an older summary without it is
    /// planar).
    pub fn of_summary(s: &Summary) -> Self {
        let family = Family::of_model(&s.model).unwrap_or(if s.multirotor.is_some() {
            Family::Multirotor
        } else if s.spatial.is_some() {
            Family::Spatial
        } else {
            Family::Planar
        });
        match (family, &s.multirotor) {
            (Family::Multirotor, Some(m)) => Self::multirotor(&m.joints, m.rotors),
            (Family::Multirotor, None) => Self::multirotor(&[], 0),
            (Family::Spatial, _) => Self::spatial(),
            (Family::Planar, _) => Self::planar(),
        }
    }

    /// Every column the metrics read, in the order the accumulator takes them: `t`, p, p*,
    /// `contact`, the arm's references, the extrema, `f_c`.
    pub fn names(&self) -> Vec<&str> {
        let mut v = vec![Col::Time.name()];
        v.extend(self.position.iter().map(String::as_str));
        v.extend(self.reference.iter().map(String::as_str));
        v.push(Col::Contact.name());
        v.extend(self.arm_refs.iter().map(String::as_str));
        v.extend(self.extrema.iter().map(|e| e.column.as_str()));
        v.push(Col::Fc.name());
        v
    }

    /// Whether the metrics can do without column `i` of [`FamilyColumns::names`] (`contact`
    /// and the arm's references: without `contact`, contact is `f_c > 0`; without the arm's
    /// references, the arm phase starts at the first contact).
    fn optional(&self, i: usize) -> bool {
        let k = self.position.len();
        i > 2 * k && i <= 2 * k + 1 + self.arm_refs.len()
    }

    /// `|[x − x*, y − y*]|`, `|[x − x*, y − y*, z − z*]|`: the error's formula as the tables say it.
    fn error_formula(&self) -> String {
        let parts: Vec<String> = self
            .position
            .iter()
            .zip(&self.reference)
            .map(|(p, r)| format!("{p} − {}", r.replace("_ref", "*")))
            .collect();
        format!("|[{}]|", parts.join(", "))
    }
}

/// The base's position error over one phase of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseError {
    /// Rows in the phase.
    pub rows: usize,
    /// max |p − p*| \[m\].
    pub max: f64,
    /// RMS of |p − p*| over the rows \[m\].
    pub rms: f64,
    /// max |p_i − p*_i| per axis, in [`FamilyColumns::position`] order \[m\].
    pub max_abs: Vec<f64>,
}

/// max, RMS and per-axis max of the position error over the rows pushed so far.
#[derive(Clone, Debug, Default)]
struct PhaseAcc {
    n: usize,
    max: f64,
    sq: f64,
    axes: Vec<f64>,
}

impl PhaseAcc {
    fn push(&mut self, e: &[f64]) {
        if self.axes.len() != e.len() {
            self.axes = vec![0.0; e.len()];
        }
        let norm = e.iter().map(|v| v * v).sum::<f64>().sqrt();
        self.n += 1;
        self.max = self.max.max(norm);
        self.sq += norm * norm;
        for (m, v) in self.axes.iter_mut().zip(e) {
            *m = m.max(v.abs());
        }
    }

    fn finish(self) -> Option<PhaseError> {
        (self.n > 0).then(|| PhaseError {
            rows: self.n,
            max: self.max,
            rms: (self.sq / self.n as f64).sqrt(),
            max_abs: self.axes,
        })
    }
}

impl PhaseError {
    fn json(p: &Option<Self>, axes: &[String]) -> serde_json::Value {
        let Some(p) = p else { return serde_json::Value::Null };
        let mut o = serde_json::Map::new();
        o.insert("rows".into(), json!(p.rows));
        o.insert("max_position_error".into(), json!(p.max));
        o.insert("rms_position_error".into(), json!(p.rms));
        for (a, v) in axes.iter().zip(&p.max_abs) {
            o.insert(format!("max_abs_{a}_error"), json!(v));
        }
        serde_json::Value::Object(o)
    }
}

/// Whether and when the contact force settled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Settling {
    /// Settled this long after the first contact \[s\].
    After(f64),
    /// The run never touched the wall.
    NoContact,
    /// Not in contact (f_c = 0) at the end.
    ContactLost,
    /// Still outside the band less than [`SETTLE_HOLD`] before the end.
    NotSettled,
}

impl Settling {
    /// Seconds, if settled.
    pub fn seconds(self) -> Option<f64> {
        match self {
            Settling::After(s) => Some(s),
            _ => None,
        }
    }

    /// How a table shows it.
    pub fn text(self) -> String {
        match self {
            Settling::After(s) => format!("{s:.2}"),
            Settling::NoContact => "n/a (no contact)".into(),
            Settling::ContactLost => "n/a (contact lost)".into(),
            Settling::NotSettled => "n/a (not settled)".into(),
        }
    }
}

/// What a run's `summary.json` says (the runner's monitor at every control sample): the same
/// numbers for every family, then the family's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MonitorMetrics {
    /// max |p − p*| \[m\].
    pub max_position_error: f64,
    /// |p − p*| at the last control sample \[m\].
    pub final_position_error: f64,
    /// max |p − p*| over the control samples out of contact \[m\] (null: none).
    pub free_flight_max: Option<f64>,
    /// RMS |p − p*| over the control samples out of contact \[m\].
    pub free_flight_rms: Option<f64>,
    /// max |p − p*| over the control samples in contact \[m\].
    pub in_contact_max: Option<f64>,
    /// RMS |p − p*| over the control samples in contact \[m\].
    pub in_contact_rms: Option<f64>,
    /// RMS |f_c − f_c*| in contact \[N\] (null without contact or set point).
    pub force_rmse: Option<f64>,
    /// Largest f_c within 0.5 s of a contact onset \[N\].
    pub peak_impact_force: f64,
    /// From the first onset to the final stretch of steady contact \[s\] (null: not steady).
    pub time_to_steady_contact: Option<f64>,
    /// The arm actuators' mechanical energy \[J\].
    pub arm_energy: f64,
    /// Time in contact \[s\].
    pub time_in_contact: f64,
    /// Time each input was clamped \[s\], by the summary's input names.
    pub saturation_seconds: Vec<(String, f64)>,
    /// The family's own numbers, by name (unit in the name).
    pub family: Vec<(String, Option<f64>)>,
}

/// `(name, value)` of a summary's per-input object (planar [`aeroarm_io::PerInput`], 3-D
/// [`aeroarm_io::summary3::PerInput3`], multirotor by name), as summary.json names them.
fn by_name(v: serde_json::Result<serde_json::Value>) -> Vec<(String, f64)> {
    match v {
        Ok(serde_json::Value::Object(o)) => o.into_iter().map(|(k, v)| (k, v.as_f64().unwrap_or(f64::NAN))).collect(),
        _ => Vec::new(),
    }
}

impl MonitorMetrics {
    /// From a summary of any family.
    pub fn of(s: &Summary) -> Self {
        let (saturation_seconds, family) = if let Some(m) = &s.multirotor {
            let mut fam = vec![
                ("max_tilt_rad".to_string(), Some(m.max_tilt)),
                ("max_yaw_error_rad".to_string(), Some(m.max_yaw_error)),
                ("rms_position_error_m".to_string(), m.rms_position_error),
                ("allocation_saturated_samples".to_string(), Some(m.allocation_saturated_samples as f64)),
            ];
            fam.extend(m.max_joint_error.iter().map(|(j, v)| (format!("max_joint_error_{j}"), Some(*v))));
            (by_name(serde_json::to_value(&m.saturation_seconds)), fam)
        } else if let Some(sp) = &s.spatial {
            let fam = vec![
                ("max_tilt_rad".to_string(), Some(sp.max_tilt)),
                ("max_yaw_error_rad".to_string(), Some(sp.max_yaw_error)),
            ];
            (by_name(serde_json::to_value(sp.saturation_seconds)), fam)
        } else {
            let fam = vec![("max_abs_theta_rad".to_string(), s.max_abs_theta)];
            (s.saturation_seconds.map(|v| by_name(serde_json::to_value(v))).unwrap_or_default(), fam)
        };
        let i = &s.interaction;
        Self {
            max_position_error: s.max_position_error,
            final_position_error: s.final_position_error,
            free_flight_max: s.free_flight.max_position_error,
            free_flight_rms: s.free_flight.rms_position_error,
            in_contact_max: s.in_contact.max_position_error,
            in_contact_rms: s.in_contact.rms_position_error,
            force_rmse: i.force_rmse,
            peak_impact_force: i.peak_impact_force,
            time_to_steady_contact: i.time_to_steady_contact,
            arm_energy: i.arm_energy,
            time_in_contact: s.time_in_contact,
            saturation_seconds,
            family,
        }
    }

    /// The inputs clamped for some time, `name s` each (`none` when none was).
    fn saturated_text(&self) -> String {
        let v: Vec<String> =
            self.saturation_seconds.iter().filter(|(_, s)| *s > 0.0).map(|(n, s)| format!("{n} {s:.3}")).collect();
        if v.is_empty() {
            "none".into()
        } else {
            v.join(", ")
        }
    }

    fn json(&self) -> serde_json::Value {
        let sat: serde_json::Map<String, serde_json::Value> =
            self.saturation_seconds.iter().map(|(n, s)| (n.clone(), json!(s))).collect();
        let fam: serde_json::Map<String, serde_json::Value> =
            self.family.iter().map(|(n, v)| (n.clone(), json!(v))).collect();
        json!({
            "max_position_error": self.max_position_error,
            "final_position_error": self.final_position_error,
            "free_flight": {"max_position_error": self.free_flight_max, "rms_position_error": self.free_flight_rms},
            "in_contact": {"max_position_error": self.in_contact_max, "rms_position_error": self.in_contact_rms},
            "force_rmse": self.force_rmse,
            "peak_impact_force": self.peak_impact_force,
            "time_to_steady_contact": self.time_to_steady_contact,
            "arm_energy": self.arm_energy,
            "time_in_contact": self.time_in_contact,
            "saturation_seconds": sat,
            "family": fam,
        })
    }
}

/// The comparison metrics of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunMetrics {
    /// Label (directory name in a comparison).
    pub label: String,
    /// Scenario name (with how it stopped, if it stopped early).
    pub scenario: String,
    /// Controller kind.
    pub controller: String,
    /// Plant model.
    pub model: String,
    /// The family's columns (and the family).
    pub columns: FamilyColumns,
    /// How the run ended: `ok`, or e.g. `crashed at t = 0.452 s` (a run that stopped early is
    /// compared over the rows it has).
    pub status: String,
    /// Position error while not in contact.
    pub free_flight: Option<PhaseError>,
    /// Position error while in contact.
    pub contact: Option<PhaseError>,
    /// Start of the arm phase \[s\] (an arm reference leaves its initial value, or first contact).
    pub arm_phase_start: Option<f64>,
    /// Position error from `arm_phase_start` to the end.
    pub arm_phase: Option<PhaseError>,
    /// max |·| of each of [`FamilyColumns::extrema`] \[rad or N, N m\].
    pub extrema: Vec<f64>,
    /// max f_c \[N\].
    pub max_f_c: f64,
    /// First row in contact \[s\].
    pub first_contact: Option<f64>,
    /// f_c at the last row \[N\].
    pub final_f_c: f64,
    /// Settling of the contact force.
    pub settling: Settling,
    /// The summary's numbers (`None` for rows without a summary).
    pub monitor: Option<MonitorMetrics>,
}

/// The metrics of one pass over a run's rows, in constant memory; f_c settling needs the final
/// f_c and takes a second pass ([`SettleAcc`]).
#[derive(Clone, Debug, Default)]
struct MetricsAcc {
    rows: usize,
    free: PhaseAcc,
    contact: PhaseAcc,
    arm: PhaseAcc,
    arm_start: Option<f64>,
    first_contact: Option<f64>,
    /// the arm's references in the first row (the arm phase starts when one leaves it)
    arm_ref0: Option<Vec<f64>>,
    extrema: Vec<f64>,
    max_fc: f64,
    final_fc: f64,
    has_contact_col: bool,
    /// scratch: the error's components of the current row
    e: Vec<f64>,
}

fn abs_max(m: f64, v: f64) -> f64 {
    if v.is_finite() {
        m.max(v.abs())
    } else {
        m
    }
}

impl MetricsAcc {
    fn new(cols: &FamilyColumns, has_contact_col: bool) -> Self {
        Self { has_contact_col, extrema: vec![0.0; cols.extrema.len()], ..Self::default() }
    }

    /// One row, its values in [`FamilyColumns::names`] order (a missing column NaN).
    fn push(&mut self, cols: &FamilyColumns, v: &[f64]) {
        let k = cols.position.len();
        let t = v[0];
        let contact = v[1 + 2 * k];
        let arm = &v[2 + 2 * k..2 + 2 * k + cols.arm_refs.len()];
        let ext = &v[2 + 2 * k + cols.arm_refs.len()..v.len() - 1];
        let fc = v[v.len() - 1];
        self.e.clear();
        self.e.extend((0..k).map(|i| v[1 + i] - v[1 + k + i]));
        let in_contact = if self.has_contact_col { contact > 0.5 } else { fc > 0.0 };
        if in_contact {
            self.contact.push(&self.e);
            self.first_contact.get_or_insert(t);
        } else {
            self.free.push(&self.e);
        }
        let r0 = self.arm_ref0.get_or_insert_with(|| arm.to_vec());
        let moved = |a: f64, a0: f64| (a - a0).abs() > 1e-12 * (1.0 + a0.abs());
        if self.arm_start.is_none() && (arm.iter().zip(r0.iter()).any(|(&a, &a0)| moved(a, a0)) || in_contact) {
            self.arm_start = Some(t);
        }
        if self.arm_start.is_some() {
            self.arm.push(&self.e);
        }
        for (m, &x) in self.extrema.iter_mut().zip(ext) {
            *m = abs_max(*m, x);
        }
        if fc.is_finite() {
            self.max_fc = self.max_fc.max(fc);
        }
        self.final_fc = fc;
        self.rows += 1;
    }
}

/// The second pass of f_c settling: given the final f_c, when f_c last left the band.
#[derive(Clone, Copy, Debug)]
struct SettleAcc {
    band: f64,
    final_fc: f64,
    /// the previous row was outside the band
    was_out: bool,
    /// the time of the first row after the last row outside the band (so far)
    settled_from: Option<f64>,
    last_t: f64,
}

impl SettleAcc {
    fn new(final_fc: f64) -> Self {
        Self { band: SETTLE_BAND * final_fc, final_fc, was_out: false, settled_from: None, last_t: f64::NAN }
    }

    fn push(&mut self, t: f64, fc: f64) {
        if self.was_out {
            self.settled_from = Some(t);
        }
        // a NaN force counts as outside the band
        self.was_out = (fc - self.final_fc).abs() > self.band || fc.is_nan();
        if self.was_out {
            self.settled_from = None;
        }
        self.last_t = t;
    }

    fn finish(self, first_contact: f64) -> Settling {
        let ts = if self.was_out { f64::INFINITY } else { self.settled_from.unwrap_or(first_contact) };
        if self.last_t - ts >= SETTLE_HOLD {
            Settling::After(ts - first_contact)
        } else {
            Settling::NotSettled
        }
    }
}

/// The metrics of the rows alone (the summary's part is added by [`metrics_of_run`]).
#[derive(Clone, Debug, PartialEq)]
struct RowMetrics {
    free_flight: Option<PhaseError>,
    contact: Option<PhaseError>,
    arm_phase_start: Option<f64>,
    arm_phase: Option<PhaseError>,
    extrema: Vec<f64>,
    max_f_c: f64,
    first_contact: Option<f64>,
    final_f_c: f64,
    settling: Settling,
}

fn missing(origin: &str, name: &str) -> PlotError {
    PlotError::Data { origin: origin.to_string(), message: format!("missing column `{name}`") }
}

/// The metrics of the rows `tr` holds (every row for exact metrics; [`metrics_of_run`] streams
/// them from the file without keeping them).
fn rows_metrics(cols: &FamilyColumns, tr: &Trajectory, origin: &str) -> Result<RowMetrics, PlotError> {
    let names = cols.names();
    let data: Vec<Option<&[f64]>> = names.iter().map(|n| tr.get_named(n)).collect();
    for (i, (n, d)) in names.iter().zip(&data).enumerate() {
        if d.is_none() && !cols.optional(i) {
            return Err(missing(origin, n));
        }
    }
    let mut acc = MetricsAcc::new(cols, data[1 + 2 * cols.position.len()].is_some());
    let mut row = vec![f64::NAN; names.len()];
    for i in 0..tr.len() {
        for (v, d) in row.iter_mut().zip(&data) {
            *v = d.map_or(f64::NAN, |c| c[i]);
        }
        acc.push(cols, &row);
    }
    let (t, fc) = (data[0].unwrap_or(&[]), data[names.len() - 1].unwrap_or(&[]));
    Ok(finish(acc, |s| t.iter().zip(fc).for_each(|(&t, &f)| s.push(t, f))))
}

/// The metrics of every row of `csv` (a `trajectory.csv`), streamed twice (the settling of f_c
/// needs the final f_c first) and never held: memory does not grow with the run.
fn file_metrics(cols: &FamilyColumns, csv: &Path) -> Result<RowMetrics, PlotError> {
    let names = cols.names();
    let mut acc = MetricsAcc::default();
    // positions of the names among the kept columns, from the first row's names
    let mut index: Option<Vec<Option<usize>>> = None;
    let mut vals = vec![f64::NAN; names.len()];
    aeroarm_io::Trajectory::for_each_row_named(csv, &names, |kept, row| {
        let ix = index.get_or_insert_with(|| {
            let ix: Vec<Option<usize>> = names.iter().map(|n| kept.iter().position(|k| k == n)).collect();
            acc = MetricsAcc::new(cols, ix[1 + 2 * cols.position.len()].is_some());
            ix
        });
        for (v, j) in vals.iter_mut().zip(ix.iter()) {
            *v = j.map_or(f64::NAN, |j| row[j]);
        }
        acc.push(cols, &vals);
    })?;
    let ix = index.unwrap_or_else(|| vec![None; names.len()]);
    if let Some(i) = (0..names.len()).find(|&i| ix[i].is_none() && !cols.optional(i)) {
        return Err(missing(&csv.display().to_string(), names[i]));
    }
    let (jt, jf) = (ix[0].unwrap_or(0), ix[names.len() - 1].unwrap_or(0));
    let mut err = None;
    let m = finish(acc, |s| {
        err = aeroarm_io::Trajectory::for_each_row_named(csv, &names, |_, row| s.push(row[jt], row[jf])).err();
    });
    match err {
        Some(e) => Err(e.into()),
        None => Ok(m),
    }
}

/// The metrics from the first pass and, when the run touched the wall and ends in contact, the
/// settling pass `second` feeds (t, f_c of every row).
fn finish(acc: MetricsAcc, second: impl FnOnce(&mut SettleAcc)) -> RowMetrics {
    let final_f_c = if acc.rows == 0 { 0.0 } else { acc.final_fc };
    let settling = match acc.first_contact {
        None => Settling::NoContact,
        Some(_) if final_f_c.is_nan() || final_f_c <= 1e-9 => Settling::ContactLost,
        Some(t0) => {
            let mut s = SettleAcc::new(final_f_c);
            second(&mut s);
            s.finish(t0)
        }
    };
    RowMetrics {
        free_flight: acc.free.finish(),
        contact: acc.contact.finish(),
        arm_phase_start: acc.arm_start,
        arm_phase: acc.arm.finish(),
        extrema: acc.extrema,
        max_f_c: acc.max_fc,
        first_contact: acc.first_contact,
        final_f_c,
        settling,
    }
}

impl RunMetrics {
    fn new(label: &str, summary: &Summary, columns: FamilyColumns, r: RowMetrics) -> Self {
        let info = RunInfo::from_summary(summary);
        Self {
            label: label.to_string(),
            scenario: info.scenario,
            controller: info.controller,
            model: info.model,
            columns,
            status: info.status,
            free_flight: r.free_flight,
            contact: r.contact,
            arm_phase_start: r.arm_phase_start,
            arm_phase: r.arm_phase,
            extrema: r.extrema,
            max_f_c: r.max_f_c,
            first_contact: r.first_contact,
            final_f_c: r.final_f_c,
            settling: r.settling,
            monitor: Some(MonitorMetrics::of(summary)),
        }
    }
}

/// The metrics of the finished run in `dir` of any family, labelled `label`: `summary.json`
/// gives the family, its columns and the monitor's numbers; every row of `trajectory.csv` is
/// streamed (exact metrics, memory bounded whatever the run's length).
pub fn metrics_of_run(label: &str, dir: &Path) -> Result<RunMetrics, PlotError> {
    let summary = Summary::read(&dir.join("summary.json"))?;
    let columns = FamilyColumns::of_summary(&summary);
    let rows = file_metrics(&columns, &dir.join("trajectory.csv"))?;
    Ok(RunMetrics::new(label, &summary, columns, rows))
}

/// [`metrics_of_run`] of a run in memory: its summary and the rows `trajectory` holds.
pub fn metrics(label: &str, summary: &Summary, trajectory: &Trajectory) -> Result<RunMetrics, PlotError> {
    let columns = FamilyColumns::of_summary(summary);
    let rows = rows_metrics(&columns, trajectory, label)?;
    Ok(RunMetrics::new(label, summary, columns, rows))
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".into(), |v| format!("{v:.digits$}"))
}

/// The family of the runs (the first's; a comparison holds one family).
fn columns_of(ms: &[RunMetrics]) -> FamilyColumns {
    ms.first().map_or_else(FamilyColumns::planar, |m| m.columns.clone())
}

/// The markdown tables: one row per run each — the rows' errors and extrema, the arm phase, the
/// summary's numbers (common, then the family's) — and the definitions.
pub fn markdown(ms: &[RunMetrics]) -> String {
    let cols = columns_of(ms);
    let mut s = String::new();
    s.push_str("# Comparison\n\n");
    s.push_str("| run | status | controller | model | free flight: max err [m] | free flight: RMS err [m] | contact: max err [m] | contact: RMS err [m] |");
    for e in &cols.extrema {
        let unit = if e.angle { "deg" } else { "N" };
        let unit = if !e.angle && e.column.starts_with("tau_") { "N m" } else { unit };
        s.push_str(&format!(" max \\|{}\\| [{unit}] |", e.label));
    }
    s.push_str(" max f_c [N] | f_c settling [s] |\n");
    s.push_str("|---|---|---|---|---:|---:|---:|---:|");
    s.push_str(&"---:|".repeat(cols.extrema.len()));
    s.push_str("---:|---:|\n");
    for m in ms {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            m.label,
            m.status,
            m.controller,
            m.model,
            cell(m.free_flight.as_ref().map(|p| p.max), 4),
            cell(m.free_flight.as_ref().map(|p| p.rms), 4),
            cell(m.contact.as_ref().map(|p| p.max), 4),
            cell(m.contact.as_ref().map(|p| p.rms), 4),
        ));
        for (e, v) in cols.extrema.iter().zip(&m.extrema) {
            if e.angle {
                s.push_str(&format!(" {:.2} |", v.to_degrees()));
            } else {
                s.push_str(&format!(" {v:.3} |"));
            }
        }
        s.push_str(&format!(" {:.3} | {} |\n", m.max_f_c, m.settling.text()));
    }
    s.push_str("\nWhile the arm moves and pushes (from the first change of the arm reference or the first contact to the end):\n\n");
    s.push_str("| run | from t [s] | max err [m] | RMS err [m] |");
    for (p, r) in cols.position.iter().zip(&cols.reference) {
        s.push_str(&format!(" max \\|{p} − {}\\| [m] |", r.replace("_ref", "*")));
    }
    s.push_str(" first contact [s] | final f_c [N] |\n");
    s.push_str("|---|---:|---:|---:|");
    s.push_str(&"---:|".repeat(cols.position.len()));
    s.push_str("---:|---:|\n");
    for m in ms {
        let a = m.arm_phase.as_ref();
        s.push_str(&format!(
            "| {} | {} | {} | {} |",
            m.label,
            cell(m.arm_phase_start, 2),
            cell(a.map(|p| p.max), 4),
            cell(a.map(|p| p.rms), 4)
        ));
        for i in 0..cols.position.len() {
            s.push_str(&format!(" {} |", cell(a.and_then(|p| p.max_abs.get(i).copied()), 4)));
        }
        s.push_str(&format!(" {} | {:.3} |\n", cell(m.first_contact, 2), m.final_f_c));
    }
    if ms.iter().any(|m| m.monitor.is_some()) {
        s.push_str("\nThe runner's monitor at every control sample (summary.json):\n\n");
        s.push_str("| run | max err [m] | final err [m] | force RMSE [N] | peak impact [N] | steady contact after [s] | arm energy [J] | in contact [s] | saturated [s] |\n");
        s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
        for m in ms {
            let Some(o) = &m.monitor else { continue };
            s.push_str(&format!(
                "| {} | {:.4} | {:.4} | {} | {:.3} | {} | {:.4} | {:.3} | {} |\n",
                m.label,
                o.max_position_error,
                o.final_position_error,
                cell(o.force_rmse, 4),
                o.peak_impact_force,
                cell(o.time_to_steady_contact, 2),
                o.arm_energy,
                o.time_in_contact,
                o.saturated_text(),
            ));
        }
        let fam: Vec<String> = ms
            .iter()
            .find_map(|m| m.monitor.as_ref())
            .map(|o| o.family.iter().map(|(n, _)| n.clone()).collect())
            .unwrap_or_default();
        if !fam.is_empty() {
            s.push_str(&format!("\nThe {} family's own numbers (summary.json):\n\n| run |", cols.family.label()));
            for n in &fam {
                s.push_str(&format!(" {n} |"));
            }
            s.push_str("\n|---|");
            s.push_str(&"---:|".repeat(fam.len()));
            s.push('\n');
            for m in ms {
                let Some(o) = &m.monitor else { continue };
                s.push_str(&format!("| {} |", m.label));
                for n in &fam {
                    let v = o.family.iter().find(|(k, _)| k == n).and_then(|(_, v)| *v);
                    s.push_str(&format!(" {} |", cell(v, 4)));
                }
                s.push('\n');
            }
        }
    }
    s.push_str(&format!(
        "\nerr = {} over the output rows of trajectory.csv; free flight / contact split by the `contact` column. \
f_c settling: time from the first contact until f_c stays within {:.0} % of its final value (held at least {SETTLE_HOLD} s before the end). \
status: how the run ended (`ok`: it reached its duration; otherwise the stop, docs/hardening.md); a run that stopped early is measured over the rows up to its stop.\n",
        cols.error_formula(),
        SETTLE_BAND * 100.0
    ));
    s
}

/// The JSON document: `{"family": ..., "runs": [...], "definitions": {...}}`, one entry per run.
pub fn json(ms: &[RunMetrics]) -> serde_json::Value {
    let cols = columns_of(ms);
    let runs: Vec<serde_json::Value> = ms
        .iter()
        .map(|m| {
            let mut o = serde_json::Map::new();
            let mut put = |k: &str, v: serde_json::Value| {
                o.insert(k.to_string(), v);
            };
            put("label", json!(m.label));
            put("scenario", json!(m.scenario));
            put("controller", json!(m.controller));
            put("model", json!(m.model));
            put("family", json!(m.columns.family.label()));
            put("status", json!(m.status));
            put("free_flight", PhaseError::json(&m.free_flight, &m.columns.position));
            put("contact", PhaseError::json(&m.contact, &m.columns.position));
            put("arm_phase_start_s", json!(m.arm_phase_start));
            put("arm_phase", PhaseError::json(&m.arm_phase, &m.columns.position));
            for (e, v) in m.columns.extrema.iter().zip(&m.extrema) {
                if e.angle {
                    put(&format!("max_abs_{}_rad", e.column), json!(v));
                    put(&format!("max_abs_{}_deg", e.column), json!(v.to_degrees()));
                } else {
                    put(&format!("max_abs_{}", e.column), json!(v));
                }
            }
            put("max_f_c", json!(m.max_f_c));
            put("first_contact_s", json!(m.first_contact));
            put("final_f_c", json!(m.final_f_c));
            put("contact_force_settling_s", json!(m.settling.seconds()));
            put("contact_force_settling", json!(m.settling.text()));
            put("monitor", m.monitor.as_ref().map_or(serde_json::Value::Null, MonitorMetrics::json));
            serde_json::Value::Object(o)
        })
        .collect();
    json!({
        "family": cols.family.label(),
        "runs": runs,
        "definitions": {
            "position_error": format!("{} [m] over the output rows", cols.error_formula().replace('*', "_ref").replace('−', "-")),
            "free_flight": "rows with contact = 0",
            "contact": "rows with contact = 1",
            "arm_phase": format!("from the first row where one of {} left its initial value (or the first contact) to the end", cols.arm_refs.join(", ")),
            "contact_force_settling_s": format!(
                "time from the first contact until f_c stays within {} % of its final value, held at least {SETTLE_HOLD} s before the end; null when n/a",
                SETTLE_BAND * 100.0
            ),
            "monitor": "summary.json's numbers: the runner's monitor at every control sample (docs/benchmark.md), the same for every family; `family`: the family's own",
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(model: &str) -> Summary {
        let text = format!(r#"{{"status":"ok","scenario":"s","controller":"paper","model":"{model}"}}"#);
        Summary::parse(&text, "mem").unwrap()
    }

    fn run(csv: &str) -> RunMetrics {
        metrics("s", &summary("full"), &Trajectory::parse(csv, "mem").unwrap()).unwrap()
    }

    /// A hand-made trajectory: errors and forces chosen so every metric is known exactly.
    fn csv(f_c: &[f64]) -> String {
        let mut s = String::from("t,x,y,theta,x_ref,y_ref,d_e_ref,d_m_ref,f_e,f_m,f_c,contact\n");
        for (i, &f) in f_c.iter().enumerate() {
            let t = i as f64 * 0.5;
            // free rows: error (0.3, 0.4) → 0.5; contact rows: error (0, -0.1) → 0.1
            let (ex, ey) = if f > 0.0 { (0.0, -0.1) } else { (0.3, 0.4) };
            let de = if i >= 2 { 0.2 } else { 0.05 };
            s.push_str(&format!(
                "{t},{},{},{},1,2,{de},0,{},-2,{f},{}\n",
                1.0 + ex,
                2.0 + ey,
                -0.1 * i as f64,
                0.5 * i as f64,
                u8::from(f > 0.0)
            ));
        }
        s
    }

    #[test]
    fn metrics_streamed_from_the_file_equal_those_of_every_row_in_memory() {
        // far more rows than a thinned load keeps, contact from row 30 000 settling at the end
        let n = 3 * aeroarm_io::MAX_MEMORY_ROWS;
        let mut text = String::from("t,x,y,theta,x_ref,y_ref,d_e_ref,d_m_ref,f_e,f_m,f_c,contact,junk\n");
        for i in 0..n {
            let t = i as f64 * 1e-2;
            let c = i >= n / 2;
            let f = if c { 0.6 + 0.3 * (-(t - 300.0)).exp() * (7.0 * t).sin() } else { 0.0 };
            let de = if i > n / 3 { 0.2 } else { 0.05 };
            text.push_str(&format!(
                "{t},{},{},{},0.75,1,{de},0,{},{},{f},{},0\n",
                0.8 + 0.01 * (t / 9.0).sin(),
                1.0 + 0.004 * (t / 5.0).cos(),
                0.05 * (t / 3.0).sin() + if i == 1234 { 0.3 } else { 0.0 },
                (t / 11.0).sin(),
                -(t / 13.0).cos(),
                u8::from(c),
            ));
        }
        let path = std::env::temp_dir().join(format!("aeroarm-metrics-{}.csv", std::process::id()));
        std::fs::write(&path, &text).unwrap();
        let cols = FamilyColumns::planar();
        let streamed = file_metrics(&cols, &path);
        let names = cols.names();
        let thinned = Trajectory::read_thinned_named(&path, &names, aeroarm_io::MAX_MEMORY_ROWS);
        std::fs::remove_file(&path).unwrap();
        let all = Trajectory::parse(&text, "mem").unwrap();
        let (streamed, exact) = (streamed.unwrap(), rows_metrics(&cols, &all, "mem").unwrap());
        assert_eq!(streamed, exact);
        assert!(exact.settling.seconds().is_some() && exact.arm_phase_start == Some((n / 3 + 1) as f64 * 1e-2));
        let spike = 0.05 * (1234.0f64 * 1e-2 / 3.0).sin() + 0.3;
        assert!((exact.extrema[0] - spike).abs() < 1e-12, "the one-row spike counts: {}", exact.extrema[0]);
        // what a thinned load would give is not the same: the spike row is not kept
        assert_ne!(rows_metrics(&cols, &thinned.unwrap(), "mem").unwrap().extrema[0], exact.extrema[0]);
        // a file without a column the metrics need is an error naming it
        let path = std::env::temp_dir().join(format!("aeroarm-metrics-bad-{}.csv", std::process::id()));
        std::fs::write(&path, "t,x,y,x_ref,y_ref,theta,f_e,f_m\n0,0,0,0,0,0,0,0\n").unwrap();
        let e = file_metrics(&cols, &path).unwrap_err().to_string();
        std::fs::remove_file(&path).unwrap();
        assert!(e.contains("missing column `f_c`"), "{e}");
    }

    #[test]
    fn phase_errors_and_extrema() {
        let f = [0.0, 0.0, 0.0, 3.0, 1.5, 1.02, 1.0, 1.0, 1.0, 1.0];
        let m = run(&csv(&f));
        let ff = m.free_flight.clone().unwrap();
        assert_eq!(ff.rows, 3);
        assert!((ff.max - 0.5).abs() < 1e-12 && (ff.rms - 0.5).abs() < 1e-12);
        assert!((ff.max_abs[0] - 0.3).abs() < 1e-12 && (ff.max_abs[1] - 0.4).abs() < 1e-12);
        let c = m.contact.clone().unwrap();
        assert_eq!(c.rows, 7);
        assert!((c.max - 0.1).abs() < 1e-12 && (c.rms - 0.1).abs() < 1e-12);
        // arm reference moves at row 2 (t = 1): rows 2..10, one free (0.5) and seven in contact (0.1)
        assert_eq!(m.arm_phase_start, Some(1.0));
        let a = m.arm_phase.clone().unwrap();
        assert_eq!(a.rows, 8);
        assert!((a.rms - ((0.25 + 7.0 * 0.01) / 8.0f64).sqrt()).abs() < 1e-12);
        // theta, f_e, f_m
        assert!((m.extrema[0] - 0.9).abs() < 1e-12);
        assert!((m.extrema[1] - 4.5).abs() < 1e-12);
        assert_eq!(m.extrema[2], 2.0);
        assert_eq!(m.max_f_c, 3.0);
        assert_eq!(m.first_contact, Some(1.5));
        // final 1.0; 1.02 is inside 5 %, 1.5 is not: settled from row 5 (t = 2.5), 1.0 s after
        // the first contact; the band then holds 2.0 s ≥ SETTLE_HOLD
        assert_eq!(m.settling, Settling::After(1.0));
    }

    /// The same rows lifted into 3-D (the error along z too) give the 3-D norm; the multirotor's
    /// arm phase starts when a joint reference moves.
    #[test]
    fn three_d_and_multirotor_rows() {
        let text = "t,x,y,z,x_ref,y_ref,z_ref,roll,pitch,d_m_ref,d_l_ref,d_e_ref,f_e,f_l,f_m,f_c,contact\n\
                    0,1,0,0,0,0,0,0.1,-0.2,0,0,0,1,-2,3,0,0\n\
                    1,0,2,2,0,0,0,0,0,0,0.1,0,0,0,0,4,1\n";
        let m = metrics("s", &summary("full-3d"), &Trajectory::parse(text, "mem").unwrap()).unwrap();
        assert_eq!(m.columns.family, Family::Spatial);
        assert_eq!(m.contact.as_ref().unwrap().max, (8.0f64).sqrt());
        assert_eq!(m.contact.as_ref().unwrap().max_abs, vec![0.0, 2.0, 2.0]);
        assert_eq!(m.arm_phase_start, Some(1.0));
        assert_eq!(m.extrema, vec![0.1, 0.2, 1.0, 2.0, 3.0]);
        let mr = r#"{"status":"ok","scenario":"s","controller":"geometric","model":"multirotor",
            "multirotor":{"actuators":{},"allocation_saturated_samples":0,"final_state":{"position":[0,0,0],
            "attitude":[0,0,0],"velocity":[0,0,0],"body_rates":[0,0,0],"joints":{},"joint_rates":{}},
            "joints":["a","b"],"max_joint_error":{},"max_tilt":0.5,"max_yaw_error":0,"rms_position_error":0.25,
            "rotors":4,"saturation_fraction":{},"saturation_seconds":{"T_1":0.5,"tau_a":0},"urdf":"u.urdf"}}"#;
        let s = Summary::parse(mr, "mem").unwrap();
        let text = "t,x,y,z,roll,pitch,q_a,q_b,tau_a,tau_b,f_c,contact,x_ref,y_ref,z_ref,q_ref_a,q_ref_b\n\
                    0,0,0,1,0,0,0,0,0.5,-0.25,0,0,0,0,1,0,0\n\
                    1,0,0,1.5,0,0,0,0,0,0,0,0,0,0,1,0,0.3\n";
        let m = metrics("m", &s, &Trajectory::parse(text, "mem").unwrap()).unwrap();
        assert_eq!(m.columns.arm_refs, vec!["q_ref_a", "q_ref_b"]);
        assert_eq!(m.arm_phase_start, Some(1.0));
        assert_eq!(m.free_flight.as_ref().unwrap().max, 0.5);
        assert_eq!(&m.extrema[2..], &[0.5, 0.25]);
        let o = m.monitor.as_ref().unwrap();
        assert_eq!(o.saturation_seconds, vec![("T_1".to_string(), 0.5), ("tau_a".to_string(), 0.0)]);
        assert_eq!(o.saturated_text(), "T_1 0.500");
        let md = markdown(std::slice::from_ref(&m));
        assert!(md.contains("max \\|z − z*\\| [m]") && md.contains("max \\|tau_b\\| [N m]"), "{md}");
        assert!(md.contains("The multirotor family's own numbers"), "{md}");
        let j = json(&[m]);
        assert_eq!(j["family"], "multirotor");
        assert_eq!(j["runs"][0]["max_abs_tau_a"], 0.5);
        assert_eq!(j["runs"][0]["monitor"]["family"]["rms_position_error_m"], 0.25);
        assert_eq!(j["runs"][0]["free_flight"]["max_abs_z_error"], 0.5);
    }

    #[test]
    fn settling_not_applicable_cases() {
        assert_eq!(run(&csv(&[0.0; 6])).settling, Settling::NoContact);
        assert_eq!(run(&csv(&[0.0, 1.0, 1.0, 0.0])).settling, Settling::ContactLost);
        // still moving half a second before the end
        assert_eq!(run(&csv(&[0.0, 1.0, 2.0, 3.0, 1.0, 1.0])).settling, Settling::NotSettled);
        let m = run(&csv(&[0.0; 6]));
        assert!(m.contact.is_none());
        assert_eq!(m.arm_phase_start, Some(1.0));
    }

    #[test]
    fn tables_have_one_row_per_run() {
        let a = run(&csv(&[0.0, 0.0, 0.0, 3.0, 1.0, 1.0, 1.0, 1.0]));
        let mut b = run(&csv(&[0.0; 4]));
        b.label = "other".into();
        let md = markdown(&[a.clone(), b.clone()]);
        let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| s |") || l.starts_with("| other |")).collect();
        assert_eq!(rows.len(), 8, "four tables, one row per run each:\n{md}");
        assert!(md.contains("n/a (no contact)"));
        // the planar table's header as it always was
        assert!(md.contains("| max \\|θ\\| [deg] | max \\|f_e\\| [N] | max \\|f_m\\| [N] | max f_c [N] |"), "{md}");
        assert!(md.contains("err = |[x − x*, y − y*]| over the output rows"), "{md}");
        let j = json(&[a, b]);
        assert_eq!(j["runs"].as_array().unwrap().len(), 2);
        assert!(j["runs"][1]["contact"].is_null());
        assert_eq!(j["runs"][0]["max_f_c"], 3.0);
        let deg = j["runs"][0]["max_abs_theta_deg"].as_f64().unwrap();
        assert!((deg - 0.7f64.to_degrees()).abs() < 1e-12, "{deg}");
        assert_eq!(j["definitions"]["position_error"], "|[x - x_ref, y - y_ref]| [m] over the output rows");
    }
}
