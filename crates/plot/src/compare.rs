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

impl PhaseError {
    fn over(ex: &[f64], ey: &[f64], rows: impl Iterator<Item = usize>) -> Option<Self> {
        let (mut n, mut max, mut sq, mut mx, mut my) = (0usize, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for i in rows {
            let e = ex[i].hypot(ey[i]);
            n += 1;
            max = max.max(e);
            sq += e * e;
            mx = mx.max(ex[i].abs());
            my = my.max(ey[i].abs());
        }
        (n > 0).then(|| Self { rows: n, max, rms: (sq / n as f64).sqrt(), max_abs_x: mx, max_abs_y: my })
    }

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

fn max_abs(v: &[f64]) -> f64 {
    v.iter().filter(|x| x.is_finite()).fold(0.0, |m, x| m.max(x.abs()))
}

/// Compute the metrics of one run from its trajectory.
pub fn metrics(run: &Run) -> Result<RunMetrics, PlotError> {
    let tr = &run.trajectory;
    let t = tr.column(Col::Time)?;
    let (x, y, xr, yr) = (tr.column(Col::X)?, tr.column(Col::Y)?, tr.column(Col::XRef)?, tr.column(Col::YRef)?);
    let ex: Vec<f64> = x.iter().zip(xr).map(|(a, b)| a - b).collect();
    let ey: Vec<f64> = y.iter().zip(yr).map(|(a, b)| a - b).collect();
    let contact = tr.in_contact()?;
    let n = t.len();
    let free_flight = PhaseError::over(&ex, &ey, (0..n).filter(|&i| !contact[i]));
    let in_contact = PhaseError::over(&ex, &ey, (0..n).filter(|&i| contact[i]));
    let first_contact_row = contact.iter().position(|&c| c);
    let moved = |col: Col| -> Option<usize> {
        let v = tr.get(col)?;
        let v0 = *v.first()?;
        v.iter().position(|&a| (a - v0).abs() > 1e-12 * (1.0 + v0.abs()))
    };
    let arm_row = [moved(Col::DeRef), moved(Col::DmRef), first_contact_row].into_iter().flatten().min();
    let arm_phase = arm_row.and_then(|r| PhaseError::over(&ex, &ey, r..n));
    let f_c = tr.column(Col::Fc)?;
    let final_f_c = *f_c.last().unwrap_or(&0.0);
    let settling = match first_contact_row {
        None => Settling::NoContact,
        Some(_) if final_f_c.is_nan() || final_f_c <= 1e-9 => Settling::ContactLost,
        Some(r0) => {
            let band = SETTLE_BAND * final_f_c;
            // a NaN force counts as outside the band
            let last_out = (0..n).rev().find(|&i| (f_c[i] - final_f_c).abs() > band || f_c[i].is_nan());
            // settled from the first row after the last one outside the band
            let ts = match last_out {
                Some(i) if i + 1 < n => t[i + 1],
                Some(_) => f64::INFINITY,
                None => t[r0],
            };
            if t[n - 1] - ts >= SETTLE_HOLD {
                Settling::After(ts - t[r0])
            } else {
                Settling::NotSettled
            }
        }
    };
    Ok(RunMetrics {
        label: run.label.clone(),
        scenario: run.info.scenario.clone(),
        controller: run.info.controller.clone(),
        model: run.info.model.clone(),
        status: run.info.status.clone(),
        free_flight,
        contact: in_contact,
        arm_phase_start: arm_row.map(|r| t[r]),
        arm_phase,
        max_abs_theta: max_abs(tr.column(Col::Theta)?),
        max_abs_f_e: max_abs(tr.column(Col::Fe)?),
        max_abs_f_m: max_abs(tr.column(Col::Fm)?),
        max_f_c: f_c.iter().filter(|v| v.is_finite()).fold(0.0, |m: f64, &v| m.max(v)),
        first_contact: first_contact_row.map(|r| t[r]),
        final_f_c,
        settling,
    })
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
