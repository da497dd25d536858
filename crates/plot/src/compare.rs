//! Metrics that compare runs, computed from their trajectories (`trajectory.csv` rows), and the
//! tables `compare.md` / `compare.json`.
//!
//! Definitions (all over the output rows):
//! - position error `e = |[x − x*, y − y*]|` \[m\]; *free flight* = rows not in contact, *contact* =
//!   rows in contact (the `contact` column); max and RMS of `e` in each;
//! - *arm phase* = from the first row where the arm's reference d_e* or d_m* has left its initial
//!   value (or the first contact, if earlier) to the end: the UAV error while the arm moves and
//!   pushes;
//! - contact-force settling: with `f_c(T)` the final contact force, the time from the first contact
//!   until `f_c` stays within 5 % of `f_c(T)` for good; `n/a` without contact, when the contact is
//!   lost by the end, or when the band is not held for at least [`SETTLE_HOLD`] before the end.

use crate::data::Run;
use crate::PlotError;
use aeroarm_io::Col;
use serde_json::json;

/// Settling band: a fraction of the final contact force.
pub const SETTLE_BAND: f64 = 0.05;
/// The band must hold at least this long before the end of the run to count as settled \[s\].
pub const SETTLE_HOLD: f64 = 1.0;

/// The UAV position error over one phase of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseError {
    /// Rows in the phase.
    pub rows: usize,
    /// max |[x − x*, y − y*]| \[m\].
    pub max: f64,
    /// RMS of |[x − x*, y − y*]| over the rows \[m\].
    pub rms: f64,
    /// max |x − x*| \[m\].
    pub max_abs_x: f64,
    /// max |y − y*| \[m\].
    pub max_abs_y: f64,
}

/// max, RMS and per-axis max of the position error over the rows pushed so far.
#[derive(Clone, Copy, Debug, Default)]
struct PhaseAcc {
    n: usize,
    max: f64,
    sq: f64,
    mx: f64,
    my: f64,
}

impl PhaseAcc {
    fn push(&mut self, ex: f64, ey: f64) {
        let e = ex.hypot(ey);
        self.n += 1;
        self.max = self.max.max(e);
        self.sq += e * e;
        self.mx = self.mx.max(ex.abs());
        self.my = self.my.max(ey.abs());
    }

    fn finish(self) -> Option<PhaseError> {
        (self.n > 0).then(|| PhaseError {
            rows: self.n,
            max: self.max,
            rms: (self.sq / self.n as f64).sqrt(),
            max_abs_x: self.mx,
            max_abs_y: self.my,
        })
    }
}

impl PhaseError {
    fn json(p: &Option<Self>) -> serde_json::Value {
        match p {
            Some(p) => json!({
                "rows": p.rows,
                "max_position_error": p.max,
                "rms_position_error": p.rms,
                "max_abs_x_error": p.max_abs_x,
                "max_abs_y_error": p.max_abs_y,
            }),
            None => serde_json::Value::Null,
        }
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

/// The comparison metrics of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunMetrics {
    /// Label (directory name in a comparison).
    pub label: String,
    /// Scenario name.
    pub scenario: String,
    /// Controller kind.
    pub controller: String,
    /// Plant model.
    pub model: String,
    /// How the run ended: `ok`, or e.g. `crashed at t = 0.452 s` (a run that stopped early is
    /// compared over the rows it has).
    pub status: String,
    /// Position error while not in contact.
    pub free_flight: Option<PhaseError>,
    /// Position error while in contact.
    pub contact: Option<PhaseError>,
    /// Start of the arm phase \[s\] (arm reference leaves its initial value, or first contact).
    pub arm_phase_start: Option<f64>,
    /// Position error from `arm_phase_start` to the end.
    pub arm_phase: Option<PhaseError>,
    /// max |theta| \[rad\].
    pub max_abs_theta: f64,
    /// max |f_e| \[N\] (applied).
    pub max_abs_f_e: f64,
    /// max |f_m| \[N\] (applied).
    pub max_abs_f_m: f64,
    /// max f_c \[N\].
    pub max_f_c: f64,
    /// First row in contact \[s\].
    pub first_contact: Option<f64>,
    /// f_c at the last row \[N\].
    pub final_f_c: f64,
    /// Settling of the contact force.
    pub settling: Settling,
}

/// The columns the metrics read, in the order the accumulator takes them (a missing
/// column is NaN; without `contact`, contact is `f_c > 0`).
pub const METRIC_COLUMNS: [Col; 12] = [
    Col::Time,
    Col::X,
    Col::Y,
    Col::XRef,
    Col::YRef,
    Col::Contact,
    Col::DeRef,
    Col::DmRef,
    Col::Theta,
    Col::Fe,
    Col::Fm,
    Col::Fc,
];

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
    /// d_e*, d_m* of the first row (the arm phase starts when either leaves it)
    arm_ref0: Option<[f64; 2]>,
    max_theta: f64,
    max_fe: f64,
    max_fm: f64,
    max_fc: f64,
    final_fc: f64,
    has_contact_col: bool,
}

fn abs_max(m: f64, v: f64) -> f64 {
    if v.is_finite() {
        m.max(v.abs())
    } else {
        m
    }
}

impl MetricsAcc {
    /// One row, its values in [`METRIC_COLUMNS`] order.
    fn push(&mut self, v: &[f64; 12]) {
        let [t, x, y, xr, yr, contact, de_ref, dm_ref, theta, fe, fm, fc] = *v;
        let (ex, ey) = (x - xr, y - yr);
        let in_contact = if self.has_contact_col { contact > 0.5 } else { fc > 0.0 };
        if in_contact {
            self.contact.push(ex, ey);
            self.first_contact.get_or_insert(t);
        } else {
            self.free.push(ex, ey);
        }
        let r0 = *self.arm_ref0.get_or_insert([de_ref, dm_ref]);
        let moved = |a: f64, a0: f64| (a - a0).abs() > 1e-12 * (1.0 + a0.abs());
        if self.arm_start.is_none() && (moved(de_ref, r0[0]) || moved(dm_ref, r0[1]) || in_contact) {
            self.arm_start = Some(t);
        }
        if self.arm_start.is_some() {
            self.arm.push(ex, ey);
        }
        self.max_theta = abs_max(self.max_theta, theta);
        self.max_fe = abs_max(self.max_fe, fe);
        self.max_fm = abs_max(self.max_fm, fm);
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

/// The values of row `i` of `tr` in [`METRIC_COLUMNS`] order (missing columns NaN).
fn row_of(cols: &[Option<&[f64]>; 12], i: usize) -> [f64; 12] {
    std::array::from_fn(|k| cols[k].map_or(f64::NAN, |c| c[i]))
}

/// Compute the metrics of one run from its trajectory (the rows it holds: every row for exact
/// metrics; [`metrics_of_file`] reads them from the file without keeping them).
pub fn metrics(run: &Run) -> Result<RunMetrics, PlotError> {
    let tr = &run.trajectory;
    for c in [Col::Time, Col::X, Col::Y, Col::XRef, Col::YRef, Col::Theta, Col::Fe, Col::Fm, Col::Fc] {
        tr.column(c)?;
    }
    let cols: [Option<&[f64]>; 12] = std::array::from_fn(|k| tr.get(METRIC_COLUMNS[k]));
    let mut acc = MetricsAcc { has_contact_col: cols[5].is_some(), ..MetricsAcc::default() };
    for i in 0..tr.len() {
        acc.push(&row_of(&cols, i));
    }
    let (t, fc) = (tr.column(Col::Time)?, tr.column(Col::Fc)?);
    Ok(finish(run, acc, |s| t.iter().zip(fc).for_each(|(&t, &f)| s.push(t, f))))
}

/// [`metrics`] of the run whose every row is in `csv` (its `trajectory.csv`), streamed twice (the
/// settling of f_c needs the final f_c first) and never held: memory does not grow with the run.
/// `run` gives the label and the summary facts (its rows are not read).
pub fn metrics_of_file(run: &Run, csv: &std::path::Path) -> Result<RunMetrics, PlotError> {
    let mut acc = MetricsAcc::default();
    // positions of METRIC_COLUMNS among the kept columns, from the first row's names
    let mut index: Option<[Option<usize>; 12]> = None;
    let mut vals = [f64::NAN; 12];
    aeroarm_io::Trajectory::for_each_row(csv, &METRIC_COLUMNS, |names, row| {
        let ix = *index.get_or_insert_with(|| {
            let ix: [Option<usize>; 12] =
                std::array::from_fn(|k| names.iter().position(|n| n == METRIC_COLUMNS[k].name()));
            acc.has_contact_col = ix[5].is_some();
            ix
        });
        for (v, j) in vals.iter_mut().zip(ix) {
            *v = j.map_or(f64::NAN, |j| row[j]);
        }
        acc.push(&vals);
    })?;
    let ix = index.unwrap_or([None; 12]);
    for (k, c) in METRIC_COLUMNS.iter().enumerate() {
        if ix[k].is_none() && !matches!(c, Col::Contact | Col::DeRef | Col::DmRef) {
            return Err(PlotError::Data {
                origin: csv.display().to_string(),
                message: format!("missing column `{}`", c.name()),
            });
        }
    }
    let (jt, jf) = (ix[0].unwrap_or(0), ix[11].unwrap_or(0));
    let mut err = None;
    let m = finish(run, acc, |s| {
        err = aeroarm_io::Trajectory::for_each_row(csv, &METRIC_COLUMNS, |_, row| s.push(row[jt], row[jf])).err();
    });
    match err {
        Some(e) => Err(e.into()),
        None => Ok(m),
    }
}

/// The metrics from the first pass and, when the run touched the wall and ends in contact, the
/// settling pass `second` feeds (t, f_c of every row).
fn finish(run: &Run, acc: MetricsAcc, second: impl FnOnce(&mut SettleAcc)) -> RunMetrics {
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
    RunMetrics {
        label: run.label.clone(),
        scenario: run.info.scenario.clone(),
        controller: run.info.controller.clone(),
        model: run.info.model.clone(),
        status: run.info.status.clone(),
        free_flight: acc.free.finish(),
        contact: acc.contact.finish(),
        arm_phase_start: acc.arm_start,
        arm_phase: acc.arm.finish(),
        max_abs_theta: acc.max_theta,
        max_abs_f_e: acc.max_fe,
        max_abs_f_m: acc.max_fm,
        max_f_c: acc.max_fc,
        first_contact: acc.first_contact,
        final_f_c,
        settling,
    }
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".into(), |v| format!("{v:.digits$}"))
}

/// The markdown table: one row per run, then the arm-phase table and the definitions.
pub fn markdown(ms: &[RunMetrics]) -> String {
    let mut s = String::new();
    s.push_str("# Comparison\n\n");
    s.push_str(
        "| run | status | controller | model | free flight: max err [m] | free flight: RMS err [m] | contact: max err [m] | contact: RMS err [m] | max \\|θ\\| [deg] | max \\|f_e\\| [N] | max \\|f_m\\| [N] | max f_c [N] | f_c settling [s] |\n",
    );
    s.push_str("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for m in ms {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.3} | {:.3} | {} |\n",
            m.label,
            m.status,
            m.controller,
            m.model,
            cell(m.free_flight.map(|p| p.max), 4),
            cell(m.free_flight.map(|p| p.rms), 4),
            cell(m.contact.map(|p| p.max), 4),
            cell(m.contact.map(|p| p.rms), 4),
            m.max_abs_theta.to_degrees(),
            m.max_abs_f_e,
            m.max_abs_f_m,
            m.max_f_c,
            m.settling.text(),
        ));
    }
    s.push_str("\nWhile the arm moves and pushes (from the first change of the arm reference or the first contact to the end):\n\n");
    s.push_str("| run | from t [s] | max err [m] | RMS err [m] | max \\|x − x*\\| [m] | max \\|y − y*\\| [m] | first contact [s] | final f_c [N] |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for m in ms {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.3} |\n",
            m.label,
            cell(m.arm_phase_start, 2),
            cell(m.arm_phase.map(|p| p.max), 4),
            cell(m.arm_phase.map(|p| p.rms), 4),
            cell(m.arm_phase.map(|p| p.max_abs_x), 4),
            cell(m.arm_phase.map(|p| p.max_abs_y), 4),
            cell(m.first_contact, 2),
            m.final_f_c,
        ));
    }
    s.push_str(&format!(
        "\nerr = |[x − x*, y − y*]| over the output rows of trajectory.csv; free flight / contact split by the `contact` column. \
f_c settling: time from the first contact until f_c stays within {:.0} % of its final value (held at least {SETTLE_HOLD} s before the end). \
status: how the run ended (`ok`: it reached its duration; otherwise the stop, docs/hardening.md); a run that stopped early is measured over the rows up to its stop.\n",
        SETTLE_BAND * 100.0
    ));
    s
}

/// The JSON document: `{"runs": [...], "definitions": {...}}`, one entry per run.
pub fn json(ms: &[RunMetrics]) -> serde_json::Value {
    let runs: Vec<serde_json::Value> = ms
        .iter()
        .map(|m| {
            json!({
                "label": m.label,
                "scenario": m.scenario,
                "controller": m.controller,
                "model": m.model,
                "status": m.status,
                "free_flight": PhaseError::json(&m.free_flight),
                "contact": PhaseError::json(&m.contact),
                "arm_phase_start_s": m.arm_phase_start,
                "arm_phase": PhaseError::json(&m.arm_phase),
                "max_abs_theta_rad": m.max_abs_theta,
                "max_abs_theta_deg": m.max_abs_theta.to_degrees(),
                "max_abs_f_e": m.max_abs_f_e,
                "max_abs_f_m": m.max_abs_f_m,
                "max_f_c": m.max_f_c,
                "first_contact_s": m.first_contact,
                "final_f_c": m.final_f_c,
                "contact_force_settling_s": m.settling.seconds(),
                "contact_force_settling": m.settling.text(),
            })
        })
        .collect();
    json!({
        "runs": runs,
        "definitions": {
            "position_error": "|[x - x_ref, y - y_ref]| [m] over the output rows",
            "free_flight": "rows with contact = 0",
            "contact": "rows with contact = 1",
            "arm_phase": "from the first row where d_e_ref or d_m_ref left its initial value (or the first contact) to the end",
            "contact_force_settling_s": format!(
                "time from the first contact until f_c stays within {} % of its final value, held at least {SETTLE_HOLD} s before the end; null when n/a",
                SETTLE_BAND * 100.0
            ),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{RunInfo, Trajectory};

    fn run(csv: &str) -> Run {
        let info = RunInfo {
            scenario: "s".into(),
            controller: "paper".into(),
            model: "full".into(),
            contact_model: "kelvin-voigt".into(),
            wall_x: Some(1.0),
            actuators: None,
            status: "ok".into(),
            warning: None,
        };
        Run { label: "s".into(), info, trajectory: Trajectory::parse(csv, "mem").unwrap() }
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
        let all = run(&text);
        let streamed = metrics_of_file(&all, &path);
        let thinned = Trajectory::read_thinned(&path, &METRIC_COLUMNS, aeroarm_io::MAX_MEMORY_ROWS)
            .map(|trajectory| Run { trajectory, ..all.clone() });
        std::fs::remove_file(&path).unwrap();
        let (streamed, exact) = (streamed.unwrap(), metrics(&all).unwrap());
        assert_eq!(streamed, exact);
        assert!(exact.settling.seconds().is_some() && exact.arm_phase_start == Some((n / 3 + 1) as f64 * 1e-2));
        let spike = 0.05 * (1234.0f64 * 1e-2 / 3.0).sin() + 0.3;
        assert!((exact.max_abs_theta - spike).abs() < 1e-12, "the one-row spike counts: {}", exact.max_abs_theta);
        // what a thinned load would give is not the same: the spike row is not kept
        assert_ne!(metrics(&thinned.unwrap()).unwrap().max_abs_theta, exact.max_abs_theta);
        // a file without a column the metrics need is an error naming it
        let path = std::env::temp_dir().join(format!("aeroarm-metrics-bad-{}.csv", std::process::id()));
        std::fs::write(&path, "t,x,y,x_ref,y_ref,theta,f_e,f_m\n0,0,0,0,0,0,0,0\n").unwrap();
        let e = metrics_of_file(&all, &path).unwrap_err().to_string();
        std::fs::remove_file(&path).unwrap();
        assert!(e.contains("missing column `f_c`"), "{e}");
    }

    #[test]
    fn phase_errors_and_extrema() {
        let f = [0.0, 0.0, 0.0, 3.0, 1.5, 1.02, 1.0, 1.0, 1.0, 1.0];
        let m = metrics(&run(&csv(&f))).unwrap();
        let ff = m.free_flight.unwrap();
        assert_eq!(ff.rows, 3);
        assert!((ff.max - 0.5).abs() < 1e-12 && (ff.rms - 0.5).abs() < 1e-12);
        assert!((ff.max_abs_x - 0.3).abs() < 1e-12 && (ff.max_abs_y - 0.4).abs() < 1e-12);
        let c = m.contact.unwrap();
        assert_eq!(c.rows, 7);
        assert!((c.max - 0.1).abs() < 1e-12 && (c.rms - 0.1).abs() < 1e-12);
        // arm reference moves at row 2 (t = 1): rows 2..10, one free (0.5) and seven in contact (0.1)
        assert_eq!(m.arm_phase_start, Some(1.0));
        let a = m.arm_phase.unwrap();
        assert_eq!(a.rows, 8);
        assert!((a.rms - ((0.25 + 7.0 * 0.01) / 8.0f64).sqrt()).abs() < 1e-12);
        assert!((m.max_abs_theta - 0.9).abs() < 1e-12);
        assert!((m.max_abs_f_e - 4.5).abs() < 1e-12);
        assert_eq!(m.max_abs_f_m, 2.0);
        assert_eq!(m.max_f_c, 3.0);
        assert_eq!(m.first_contact, Some(1.5));
        // final 1.0; 1.02 is inside 5 %, 1.5 is not: settled from row 5 (t = 2.5), 1.0 s after
        // the first contact; the band then holds 2.0 s ≥ SETTLE_HOLD
        assert_eq!(m.settling, Settling::After(1.0));
    }

    #[test]
    fn settling_not_applicable_cases() {
        assert_eq!(metrics(&run(&csv(&[0.0; 6]))).unwrap().settling, Settling::NoContact);
        assert_eq!(metrics(&run(&csv(&[0.0, 1.0, 1.0, 0.0]))).unwrap().settling, Settling::ContactLost);
        // still moving half a second before the end
        assert_eq!(metrics(&run(&csv(&[0.0, 1.0, 2.0, 3.0, 1.0, 1.0]))).unwrap().settling, Settling::NotSettled);
        let m = metrics(&run(&csv(&[0.0; 6]))).unwrap();
        assert!(m.contact.is_none());
        assert_eq!(m.arm_phase_start, Some(1.0));
    }

    #[test]
    fn tables_have_one_row_per_run() {
        let a = metrics(&run(&csv(&[0.0, 0.0, 0.0, 3.0, 1.0, 1.0, 1.0, 1.0]))).unwrap();
        let mut b = metrics(&run(&csv(&[0.0; 4]))).unwrap();
        b.label = "other".into();
        let md = markdown(&[a.clone(), b.clone()]);
        let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| s |") || l.starts_with("| other |")).collect();
        assert_eq!(rows.len(), 4, "two tables, one row per run each:\n{md}");
        assert!(md.contains("n/a (no contact)"));
        let j = json(&[a, b]);
        assert_eq!(j["runs"].as_array().unwrap().len(), 2);
        assert!(j["runs"][1]["contact"].is_null());
        assert_eq!(j["runs"][0]["max_f_c"], 3.0);
    }
}
