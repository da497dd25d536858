//! `aeroarm check`: the paper's design conditions for a scenario's gains, as an aligned table with
//! margins and a plain-language verdict, or as JSON. The conditions are pure functions of the core
//! (`aeroarm_core::conditions`), their verdict and notes for a scenario are `aeroarm_sim::check`;
//! this module only formats them.

use crate::error::CliError;
use aeroarm_sim::check::{CheckReport, ConditionResult, Verdict};
use aeroarm_sim::scenario::Scenario;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// A number with about four significant digits, trailing zeros trimmed.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn with_unit(x: f64, unit: &str) -> String {
    if unit.is_empty() {
        num(x)
    } else {
        format!("{} {unit}", num(x))
    }
}

fn signed(x: f64, unit: &str) -> String {
    let s = with_unit(x, unit);
    if x > 0.0 && x.is_finite() {
        format!("+{s}")
    } else {
        s
    }
}

/// The conditions as an aligned table (one line each: group, name, equation, value, limit, ratio,
/// difference, OK/FAIL), shared by the planar and the 3-D report.
/// The report's closing lines for either family: its notes and the exit status with what it
/// means.
fn notes_and_exit(o: &mut String, notes: &[impl std::fmt::Display], exit_status: u8, verdict: &Verdict) {
    for n in notes {
        let _ = writeln!(o, "note: {n}");
    }
    let meaning = match verdict {
        Verdict::AllHold => "all hold",
        Verdict::Fails { .. } => "some condition fails",
        Verdict::NotApplicable { .. } => "not applicable",
    };
    let _ = writeln!(o, "exit status: {exit_status} ({meaning})");
}

/// The conditions' table and the verdict line (`tail` closes a "not applicable" verdict), as
/// the 3-D and the family reports print them.
fn table_and_verdict(o: &mut String, conditions: &[ConditionResult], verdict: &Verdict, tail: &str) {
    o.push('\n');
    o.push_str(&table(conditions));
    o.push('\n');
    let n = conditions.len();
    let head = match verdict {
        Verdict::AllHold => format!("all {n} conditions hold."),
        Verdict::Fails { conditions } => {
            format!("{} of {n} conditions fail: {}.", conditions.len(), conditions.join(", "))
        }
        Verdict::NotApplicable { reason } => format!("not applicable: {reason}{tail}."),
    };
    let _ = writeln!(o, "verdict: {head}");
}

fn table(conditions: &[ConditionResult]) -> String {
    let mut o = String::new();
    let header = ["", "condition", "equation", "value", "limit", "ratio", "diff", ""];
    let mut rows: Vec<[String; 8]> = vec![header.map(String::from)];
    for c in conditions {
        rows.push([
            c.group.to_string(),
            c.name.to_string(),
            c.equation.to_string(),
            with_unit(c.value, c.unit),
            with_unit(c.limit, c.unit),
            if !c.margin_ratio.is_finite() { "-".to_string() } else { format!("{}x", num(c.margin_ratio)) },
            signed(c.margin_difference, c.unit),
            if c.holds { "OK".to_string() } else { "FAIL".to_string() },
        ]);
    }
    let mut width = [0usize; 8];
    for row in &rows {
        for (w, cell) in width.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    for row in &rows {
        let mut line = String::from(" ");
        for (k, cell) in row.iter().enumerate() {
            let pad = width[k] - cell.chars().count();
            line.push(' ');
            if (3..=6).contains(&k) {
                line.push_str(&" ".repeat(pad));
                line.push_str(cell);
            } else {
                line.push_str(cell);
                line.push_str(&" ".repeat(pad));
            }
            line.push(' ');
        }
        let _ = writeln!(o, "{}", line.trim_end());
    }
    o
}

/// Everything `aeroarm check` reports for one scenario: the library's report, and where it came
/// from.
pub struct Check {
    /// The conditions, the verdict and the notes (`aeroarm_sim::check`).
    pub report: CheckReport,
    /// Scenario name.
    pub name: String,
    /// Where it came from.
    pub origin: String,
}

impl Check {
    /// Evaluate the design conditions of a loaded scenario.
    pub fn of(scn: &Scenario, origin: &str) -> Self {
        Self { report: CheckReport::of(scn), name: scn.name.clone(), origin: origin.to_string() }
    }

    /// The exit status the verdict asks for: 0, or [`CliError::ConditionsFail`]'s when some
    /// condition fails.
    pub fn exit_status(&self) -> u8 {
        if self.report.verdict.passes() {
            0
        } else {
            CliError::ConditionsFail.exit_code()
        }
    }

    /// The plain-language verdict, one item a line.
    pub fn verdict(&self) -> Vec<String> {
        let r = &self.report.design;
        let i = &r.inputs;
        let e = &r.eq23;
        let mut v = Vec::new();
        let n = self.report.conditions.len();
        v.push(match &self.report.verdict {
            Verdict::AllHold => format!("all {n} conditions hold."),
            Verdict::Fails { conditions } => format!("{} of {n} conditions fail.", conditions.len()),
            Verdict::NotApplicable { reason } => {
                format!("not applicable: {reason}; the lines below are about the gains in the file.")
            }
        });
        if r.eq10.holds() {
            v.push(format!(
                "(10) hold (margins {}x, {}x, {}x).",
                num(r.eq10.first.ratio()),
                num(r.eq10.second.ratio()),
                num(r.eq10.third.ratio())
            ));
        } else {
            let which: Vec<&str> = [("1st", r.eq10.first), ("2nd", r.eq10.second), ("3rd", r.eq10.third)]
                .iter()
                .filter(|(_, q)| !q.holds())
                .map(|(n, _)| *n)
                .collect();
            v.push(format!(
                "(10) fail ({} inequality): the star gains are outside the nested-saturation design of [15, App. D].",
                which.join(", ")
            ));
        }
        if let Some((lo, hi)) = e.interval() {
            v.push(format!(
                "(23) feasible: v_lower in [{}, {}] N (inside (m g, M g) = ({}, {}) N); eps + eps_m = {} of at most {}.",
                num(lo),
                num(hi),
                num(e.mg),
                num(e.big_mg),
                num(i.epsilon + i.epsilon_m),
                num(e.max_sum)
            ));
        } else {
            let mut s = format!(
                "(23) infeasible: sqrt2 lambda2*(eps+eps_m) = {} N exceeds (M-m)g - m|d''*| = {} N \
                 (eps + eps_m = {}, at most {} for these masses and references)",
                num(e.together.value),
                num(e.together.limit),
                num(i.epsilon + i.epsilon_m),
                num(e.max_sum)
            );
            if e.together.holds() {
                s = "(23) infeasible".to_string();
            }
            if !e.position_alone.holds() {
                let _ = write!(
                    s,
                    "; the position term alone, sqrt2 lambda2* eps = {} N, already exceeds (M-m)g = {} N",
                    num(e.position_alone.value),
                    num(e.position_alone.limit)
                );
            }
            if !e.arm_alone.holds() {
                let _ = write!(
                    s,
                    "; the arm terms alone, m|d''*| + sqrt2 lambda2* eps_m = {} N, exceed (M-m)g = {} N",
                    num(e.arm_alone.value),
                    num(e.arm_alone.limit)
                );
            }
            if !e.masses.holds() {
                s.push_str("; m >= M, so (m g, M g) is empty");
            }
            s.push_str(
                ". These are sufficient conditions, not necessary: the paper's Table II gains fail them too, and \
                 its experiment worked anyway.",
            );
            v.push(s);
        }
        let p1 = &r.prop1;
        if p1.within_f_e.holds() && p1.within_f_m.holds() {
            v.push(format!(
                "Prop. 1: |[f_e, f_m]| <= {} N fits the f_e, f_m ranges: the nested saturation, not the actuator \
                 clamps, bounds the arm forces, whatever f_c is.",
                num(p1.bound)
            ));
        } else {
            let mut which = Vec::new();
            if !p1.within_f_e.holds() {
                which.push(format!("f_e (up to {} N)", num(p1.within_f_e.limit)));
            }
            if !p1.within_f_m.holds() {
                which.push(format!("f_m (up to {} N)", num(p1.within_f_m.limit)));
            }
            v.push(format!(
                "Prop. 1: the force bound {} N exceeds the range of {}: the actuator clamps, not the nested \
                 saturation, are what bound the arm forces (per component eq. (7) commands up to |f_e| {} N, \
                 |f_m| {} N); when a clamp acts, eq. (7) is not applied exactly.",
                num(p1.bound),
                which.join(" and "),
                num(p1.component_f_e),
                num(p1.component_f_m)
            ));
        }
        let p2 = &r.prop2;
        let t = i.limits.thrust;
        if p2.upper.holds() && p2.lower.holds() {
            v.push(format!(
                "Prop. 2: M g +- sqrt2 lambda2* eps = [{}, {}] N lies inside the thrust range [{}, {}] N.",
                num(p2.lower.limit),
                num(p2.upper.value),
                num(t.lo),
                num(t.hi)
            ));
        } else {
            v.push(format!(
                "Prop. 2: M g +- sqrt2 lambda2* eps = [{}, {}] N is not inside the thrust range [{}, {}] N: a large \
                 position correction saturates the thrust.",
                num(p2.lower.limit),
                num(p2.upper.value),
                num(t.lo),
                num(t.hi)
            ));
        }
        let q = &r.eq15;
        if q.vc_nonzero.holds() && q.vc_above_fe.holds() {
            v.push(format!(
                "(15) guaranteed a priori: |v_c| >= M g - eps lambda2* = {} N > |f_e| max = {} N.",
                num(q.min_vc),
                num(q.max_f_e)
            ));
        } else if !q.vc_nonzero.holds() {
            v.push(format!(
                "(15) not guaranteed a priori: eps lambda2* = {} N >= M g = {} N, so v_c may vanish; `aeroarm run` \
                 counts violations (summary.json: assumption_15_violations).",
                num(q.vc_nonzero.value),
                num(q.vc_nonzero.limit)
            ));
        } else {
            v.push(format!(
                "(15) not guaranteed a priori: |f_e| may reach {} N > min |v_c| = M g - eps lambda2* = {} N, so \
                 eq. (16)'s root can be clipped; `aeroarm run` counts it (summary.json: vc_below_fe_samples).",
                num(q.max_f_e),
                num(q.min_vc)
            ));
        }
        v
    }

    /// The human-readable report.
    pub fn text(&self) -> String {
        let r = &self.report.design;
        let i = &r.inputs;
        let b = &i.references;
        let e = &r.eq23;
        let mut o = String::new();
        let _ = writeln!(o, "aeroarm check: {} ({})", self.name, self.origin);
        let _ = writeln!(
            o,
            "  M = {} kg, m = {} kg, g = {} m/s^2; k1* = {}, k2* = {}, lambda1* = {}, lambda2* = {}; eps = {}, eps_m = {}",
            num(i.uav_mass),
            num(i.effector_mass),
            num(i.gravity),
            num(i.gains.k1),
            num(i.gains.k2),
            num(i.gains.lambda1),
            num(i.gains.lambda2),
            num(i.epsilon),
            num(i.epsilon_m)
        );
        let _ = writeln!(
            o,
            "  references: |dd_e*| = {}, |dd_m*| = {} m/s^2, so D-bar* = |[dd_e*, dd_m*]| <= {} m/s^2 (hypot of the \
             two peaks: an upper bound); D-bar_e* = |d_e*'''| = {} m/s^3 (|d_m*'''| = {})",
            num(b.dd_e),
            num(b.dd_m),
            num(b.accel_bound()),
            num(b.ddd_e),
            num(b.ddd_m)
        );
        o.push('\n');
        o.push_str(&table(&self.report.conditions));
        o.push('\n');
        match e.interval() {
            Some((lo, hi)) => {
                let _ = writeln!(
                    o,
                    "  (23) v_lower in [{}, {}] N: m g + m|dd*| + sqrt2 lambda2* eps_m <= v_lower <= M g - sqrt2 lambda2* eps, \
                     inside (m g, M g) = ({}, {}) N",
                    num(lo),
                    num(hi),
                    num(e.mg),
                    num(e.big_mg)
                );
            }
            None => {
                let _ = writeln!(
                    o,
                    "  (23) v_lower would need m g + m|dd*| + sqrt2 lambda2* eps_m = {} N <= v_lower <= M g - sqrt2 lambda2* eps = {} N \
                     inside (m g, M g) = ({}, {}) N: no such v_lower",
                    num(e.lower),
                    num(e.upper),
                    num(e.mg),
                    num(e.big_mg)
                );
            }
        }
        let largest = |x: f64| if x > 0.0 { num(x) } else { "none".to_string() };
        let _ = writeln!(
            o,
            "       largest eps for eps_m = {}: {}; largest eps_m for eps = {}: {}; largest eps = eps_m: {} (eps + eps_m <= {})",
            num(i.epsilon_m),
            largest(e.max_epsilon),
            num(i.epsilon),
            largest(e.max_epsilon_m),
            largest(e.max_equal_epsilon),
            num(e.max_sum)
        );
        let _ = writeln!(
            o,
            "  Prop. 1  |[f_e, f_m]| <= {} N (per component |f_e| <= {} N, |f_m| <= {} N); f_e range [{}, {}] N, f_m range [{}, {}] N",
            num(r.prop1.bound),
            num(r.prop1.component_f_e),
            num(r.prop1.component_f_m),
            num(i.limits.f_e.lo),
            num(i.limits.f_e.hi),
            num(i.limits.f_m.lo),
            num(i.limits.f_m.hi)
        );
        let _ = writeln!(
            o,
            "  (15)     |v_c| >= M g - eps lambda2* = {} N; |f_e| <= {} N (the smaller of its range and the per-component bound)",
            num(r.eq15.min_vc),
            num(r.eq15.max_f_e)
        );
        o.push('\n');
        let verdict = self.verdict();
        let _ = writeln!(o, "verdict: {}", verdict[0]);
        for line in &verdict[1..] {
            let _ = writeln!(o, "  - {line}");
        }
        notes_and_exit(&mut o, &self.report.notes, self.exit_status(), &self.report.verdict);
        o
    }

    /// The machine-readable report.
    pub fn json(&self) -> Value {
        let r = &self.report.design;
        let i = &r.inputs;
        let b = &i.references;
        let e = &r.eq23;
        let positive = |x: f64| if x > 0.0 { json!(x) } else { Value::Null };
        let attitude = &self.report.attitude;
        let failed: Vec<&str> = self.report.failed().map(|c| c.id).collect();
        let notes: Vec<String> = self.report.notes.iter().map(ToString::to_string).collect();
        let range = |r: aeroarm_core::params::Range| json!([r.lo, r.hi]);
        json!({
            "scenario": self.name,
            "file": self.origin,
            "all_hold": self.report.all_hold(),
            "outcome": self.report.verdict,
            "exit_status": self.exit_status(),
            "attitude_loop": {
                "sampled_spectral_radius": attitude.spectral_radius,
                "stable_at_rate": attitude.stable(),
                "min_stable_rate_hz": if attitude.min_rate.is_finite() { json!(attitude.min_rate) } else { Value::Null },
                "model": "J_uav theta'' = tau, zero-order hold at controller.rate (eq. 22 as printed)",
            },
            "failed": failed,
            "inputs": {
                "uav_mass": i.uav_mass,
                "effector_mass": i.effector_mass,
                "gravity": i.gravity,
                "k1_star": i.gains.k1,
                "k2_star": i.gains.k2,
                "lambda1_star": i.gains.lambda1,
                "lambda2_star": i.gains.lambda2,
                "epsilon": i.epsilon,
                "epsilon_m": i.epsilon_m,
                "actuators": {
                    "thrust": range(i.limits.thrust),
                    "flap": range(i.limits.flap),
                    "f_m": range(i.limits.f_m),
                    "f_e": range(i.limits.f_e),
                },
            },
            "references": {
                "max_abs_dd_e": b.dd_e,
                "max_abs_dd_m": b.dd_m,
                "accel_bound": b.accel_bound(),
                "accel_bound_note": "hypot of the two joints' peak accelerations: an upper bound on |[dd_e*, dd_m*]|_inf",
                "max_abs_ddd_e": b.ddd_e,
                "max_abs_ddd_m": b.ddd_m,
                "d_bar_star": b.accel_bound(),
                "d_bar_e_star": b.ddd_e,
                "position_constant": b.position_constant,
            },
            "conditions": self.report.conditions,
            "eq10": {
                "holds": r.eq10.holds(),
                "margin_ratios": [r.eq10.first.ratio(), r.eq10.second.ratio(), r.eq10.third.ratio()],
            },
            "eq23": {
                "feasible": e.feasible(),
                "v_lower_interval": e.interval().map(|(lo, hi)| json!([lo, hi])),
                "lower": e.lower,
                "upper": e.upper,
                "open_interval": [e.mg, e.big_mg],
                "position_term": e.position_term,
                "arm_term": e.arm_term,
                "budget": e.together.limit,
                "excess": (-e.together.difference()).max(0.0),
                "position_alone_holds": e.position_alone.holds(),
                "arm_alone_holds": e.arm_alone.holds(),
                "max_epsilon": positive(e.max_epsilon),
                "max_epsilon_m": positive(e.max_epsilon_m),
                "max_equal_epsilon": positive(e.max_equal_epsilon),
                "max_epsilon_sum": positive(e.max_sum),
            },
            "prop1": {
                "force_bound": r.prop1.bound,
                "component_bound_f_e": r.prop1.component_f_e,
                "component_bound_f_m": r.prop1.component_f_m,
                "within_actuator_ranges": r.prop1.within_f_e.holds() && r.prop1.within_f_m.holds(),
                "bounded_by": if r.prop1.within_f_e.holds() && r.prop1.within_f_m.holds() {
                    "nested saturation"
                } else {
                    "actuator clamps"
                },
            },
            "prop2": {
                "kappa_bound": r.prop2.kappa_bound,
                "vc_y_range": [r.prop2.lower.limit, r.prop2.upper.value],
                "thrust_range": range(i.limits.thrust),
                "holds": r.prop2.upper.holds() && r.prop2.lower.holds(),
            },
            "eq15": {
                "vc_nonzero_guaranteed": r.eq15.vc_nonzero.holds(),
                "vc_above_fe_guaranteed": r.eq15.vc_above_fe.holds(),
                "min_vc": r.eq15.min_vc,
                "max_f_e": r.eq15.max_f_e,
            },
            "notes": notes,
            "note_kinds": self.report.notes,
            "verdict": self.verdict(),
            "sufficient_not_necessary": true,
        })
    }
}

/// `aeroarm check` of a 3-D scenario: the 3-D report (`aeroarm_sim::spatial::check`) and where
/// it came from.
pub struct Check3 {
    /// The conditions, the verdict and the notes.
    pub report: aeroarm_sim::spatial::check::CheckReport3,
    /// Scenario name.
    pub name: String,
    /// Where it came from.
    pub origin: String,
}

impl Check3 {
    /// Evaluate the 3-D design conditions of a loaded scenario.
    pub fn of(scn: &aeroarm_sim::spatial::Scenario3, origin: &str) -> Self {
        Self {
            report: aeroarm_sim::spatial::check::CheckReport3::of(scn),
            name: scn.name.clone(),
            origin: origin.to_string(),
        }
    }

    /// The exit status the verdict asks for (as the planar check).
    pub fn exit_status(&self) -> u8 {
        if self.report.verdict.passes() {
            0
        } else {
            CliError::ConditionsFail.exit_code()
        }
    }

    /// The human-readable report.
    pub fn text(&self) -> String {
        let r = &self.report.design;
        let i = &r.inputs;
        let mut o = String::new();
        let _ = writeln!(o, "aeroarm check (3-D): {} ({})", self.name, self.origin);
        let g = i.position_gains[0];
        let _ = writeln!(
            o,
            "  M = {} kg, m = {} kg, g = {} m/s^2; k1* = {}, k2* = {}, lambda1* = {}, lambda2* = {} (every component); \
             eps = {}, eps_m = {}",
            num(i.uav_mass),
            num(i.effector_mass),
            num(i.gravity),
            num(g.k1),
            num(g.k2),
            num(g.lambda1),
            num(g.lambda2),
            num(i.epsilon),
            num(i.epsilon_m)
        );
        let dd = i.references.dd;
        let _ = writeln!(
            o,
            "  references: |dd_e*| = {}, |dd_l*| = {}, |dd_m*| = {} m/s^2",
            num(dd[0]),
            num(dd[1]),
            num(dd[2])
        );
        table_and_verdict(
            &mut o,
            &self.report.conditions,
            &self.report.verdict,
            "; the lines above are about the gains in the file",
        );
        notes_and_exit(&mut o, &self.report.notes, self.exit_status(), &self.report.verdict);
        o
    }

    /// The machine-readable report.
    pub fn json(&self) -> Value {
        let r = &self.report.design;
        let failed: Vec<&str> = self.report.failed().map(|c| c.id).collect();
        let attitude: Vec<Value> = r
            .attitude
            .iter()
            .map(|a| {
                json!({
                    "axis": a.axis.name(),
                    "kp": a.kp,
                    "kd": a.kd,
                    "uav_inertia": a.uav_inertia,
                    "locked_inertia": a.locked_inertia,
                    "sampled_spectral_radius": a.sampled.spectral_radius,
                    "sampled_spectral_radius_locked": a.sampled_locked.spectral_radius,
                    "stable_at_rate": a.stable(),
                    "min_stable_rate_hz": if a.sampled.min_rate.is_finite() { json!(a.sampled.min_rate) } else { Value::Null },
                })
            })
            .collect();
        json!({
            "scenario": self.name,
            "file": self.origin,
            "model": aeroarm_sim::spatial::MODEL_3D,
            "all_hold": r.all_hold(),
            "outcome": self.report.verdict,
            "exit_status": self.exit_status(),
            "failed": failed,
            "conditions": self.report.conditions,
            "attitude_loop": attitude,
            "prop1_bound": r.prop1.bound,
            "notes": self.report.notes,
        })
    }
}

/// `aeroarm check` of any family through the one report ([`FamilyReport`](aeroarm_sim::family_check::FamilyReport)): the conditions'
/// table, the verdict and the notes, as the planar and 3-D reports print theirs (the multirotor's
/// report; the other two print their design numbers besides, `Check` and `Check3`).
pub struct CheckFamily {
    /// The conditions, the verdict and the notes.
    pub report: aeroarm_sim::family_check::FamilyReport,
    /// Scenario name.
    pub name: String,
    /// Where it came from.
    pub origin: String,
}

impl CheckFamily {
    /// The exit status the verdict asks for.
    pub fn exit_status(&self) -> u8 {
        if self.report.verdict.passes() {
            0
        } else {
            CliError::ConditionsFail.exit_code()
        }
    }

    /// The human-readable report.
    pub fn text(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(o, "aeroarm check ({}): {} ({})", self.report.family, self.name, self.origin);
        table_and_verdict(&mut o, &self.report.conditions, &self.report.verdict, "");
        notes_and_exit(&mut o, &self.report.notes, self.exit_status(), &self.report.verdict);
        o
    }

    /// The machine-readable report.
    pub fn json(&self) -> Value {
        let failed: Vec<&str> = self.report.conditions.iter().filter(|c| !c.holds).map(|c| c.id).collect();
        json!({
            "scenario": self.name,
            "file": self.origin,
            "family": self.report.family,
            "all_hold": failed.is_empty(),
            "outcome": self.report.verdict,
            "exit_status": self.exit_status(),
            "failed": failed,
            "conditions": self.report.conditions,
            "notes": self.report.notes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(num(31.819805), "31.82");
        assert_eq!(num(0.07860), "0.0786");
        assert_eq!(num(1.25), "1.25");
        assert_eq!(num(1.0416667), "1.042");
        assert_eq!(num(-3.5532), "-3.553");
        assert_eq!(num(17.658), "17.66");
        assert_eq!(num(150.0), "150");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(f64::INFINITY), "inf");
        assert_eq!(num(2.5e-7), "2.500e-7");
    }
}
