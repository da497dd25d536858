//! The paper's design conditions evaluated for a scenario, as data: every condition with its
//! value, limit, margin and whether it holds; the verdict; the notes that do not change it.
//!
//! The conditions themselves are pure functions of the core (`aeroarm_core::conditions`); this
//! module decides what they mean for a loaded [`Scenario`] (which controller uses the gains, which
//! sign of kappa_m, the sampled attitude loop at the scenario's rate). Formatting (the table, the
//! sentences, JSON) is the caller's: `aeroarm check` is one.

use crate::check_text::{num, verdict_head};
pub use crate::check_text::{ConditionResult, Verdict};
use crate::scenario::{ControllerName, KappaSign, Scenario};
use aeroarm_core::conditions::{check_design, sampled_attitude, DesignReport, SampledAttitude};
use serde::Serialize;
use serde_json::{json, Value};
use std::fmt;
use std::fmt::Write as _;

/// A remark that does not change the verdict.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Note {
    /// `controller.kind = vtol-baseline`: the gains are used, but not by the paper's law.
    VtolBaseline,
    /// `controller.kappa_m_sign = printed`: positive feedback in the arm law.
    PrintedKappaSign,
    /// x*, y* move: Prop. 3 is about constant set points.
    MovingSetPoint,
    /// The attitude loop (22) sampled at the controller rate with zero-order hold is unstable.
    AttitudeUnstable {
        /// `controller.rate` \[Hz\].
        rate: f64,
        /// Spectral radius of the sampled loop (>= 1).
        spectral_radius: f64,
        /// `controller.kp`.
        kp: f64,
        /// `controller.kd`.
        kd: f64,
        /// The lowest stable rate \[Hz\] (NaN: none up to 1 MHz).
        min_rate: f64,
    },
    /// `controller.kind = impedance`: the arm conditions are about eqs. (8)-(9), which this law
    /// replaces.
    Impedance,
    /// `controller.kind = energy-tank`: as [`Note::Impedance`], plus the tank's passivity claim.
    EnergyTank,
    /// `controller.kind = admittance`: the paper's inner loops with a force-driven arm set point.
    Admittance,
    /// `controller.kind = hybrid-force`: the conditions describe free space and the UAV loop only.
    HybridForce,
    /// `controller.kind = observer-force`: as hybrid-force, plus the sampled observer's
    /// `K_O T` (stable below 2, without overshoot below 1).
    ObserverForce {
        /// `controller.observer.bandwidth` K_O \[1/s\].
        bandwidth: f64,
        /// `controller.rate` \[Hz\].
        rate: f64,
    },
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Note::VtolBaseline => f.write_str(
                "controller.kind = vtol-baseline: the arm and position laws use these gains, but eq. (16) and \
                 Prop. 3 are about the paper's law; (15) and (23) describe the paper's controller",
            ),
            Note::PrintedKappaSign => f.write_str(
                "controller.kappa_m_sign = printed: eq. (7) as printed is positive feedback and the arm diverges; \
                 Props. 1 and 3 assume the stabilizing sign (the force bound still holds, tracking does not)",
            ),
            Note::MovingSetPoint => f.write_str(
                "x*, y* are not constant: Prop. 3 regulates constant set points, so it says nothing while x* or y* \
                 moves (the law has no acceleration feed-forward)",
            ),
            Note::AttitudeUnstable { rate, spectral_radius, kp, kd, min_rate } => write!(
                f,
                "the attitude loop (22) sampled at {} Hz with zero-order hold is UNSTABLE on J_uav theta'' = tau \
                 (spectral radius {:.3}): k_P = {}, k_D = {} (derivative gain k_P k_D = {} N m s) needs a controller \
                 rate above {:.0} Hz. Not one of the paper's conditions, but what the run will show (flap chatter)",
                rate,
                spectral_radius,
                kp,
                kd,
                kp * kd,
                min_rate
            ),
            Note::Impedance => f.write_str(
                "controller.kind = impedance: the UAV keeps the paper's position law, so the position-loop \
                 conditions and Prop. 3 apply as stated; the arm conditions describe eqs. (8)-(9), which this law \
                 replaces by a saturated Cartesian spring-damper: its Prop. 1 bound is m g + m |p_e*''| + \
                 sqrt(2) impedance.force_limit (docs/interaction.md#impedance)",
            ),
            Note::EnergyTank => f.write_str(
                "controller.kind = energy-tank: as impedance (the position-loop conditions and Prop. 3 apply; the \
                 arm conditions describe eqs. (8)-(9), which this law replaces; Prop. 1's bound is m g + m |p_e*''| + \
                 sqrt(2) energy_tank.force_limit); in addition the law delivers at most tank_initial - tank_min \
                 (plus the initial spring energy) at the effector's port (docs/interaction.md#energy-tank)",
            ),
            Note::Admittance => f.write_str(
                "controller.kind = admittance: the inner loops are the paper's, so the conditions and Prop. 1's bound \
                 apply as stated; the arm's set point d_e* moves with the force error, so Prop. 3 (constant set \
                 points) says nothing until the admittance's offset settles (docs/interaction.md#admittance)",
            ),
            Note::HybridForce => f.write_str(FORCE_REGULATION_NOTE),
            Note::ObserverForce { bandwidth, rate } => {
                let a = bandwidth / rate;
                let verdict = if a >= 2.0 {
                    "UNSTABLE: the residual diverges; raise controller.rate or lower the bandwidth"
                } else if a >= 1.0 {
                    "stable but oscillating from sample to sample (K_O T >= 1)"
                } else {
                    "a first-order filter of f_c"
                };
                write!(
                    f,
                    "{FORCE_REGULATION_NOTE}. controller.kind = observer-force regulates on an estimate of f_c: the \
                     sampled momentum observer has K_O T = {bandwidth} / {rate} = {a:.3}: {verdict}"
                )
            }
        }
    }
}

/// What the paper's conditions mean for the force-regulating laws.
const FORCE_REGULATION_NOTE: &str = "controller.kind = hybrid-force / observer-force: while f_c* <= 0 the law is the \
     paper's and the conditions mean what they do for it; once f_c* > 0 the arm loop is force regulation, so \
     (10)'s arm part and Prop. 1's force bound no longer bound the arm forces (the actuator ranges do), while \
     (15) and (23) still describe the UAV loop, which needs |f_e| < |v_c| (about M g) to stay defined";

/// The reason an open-loop scenario's verdict is "not applicable".
pub const OPEN_LOOP_REASON: &str = "controller.kind = open-loop: this scenario uses none of these gains";

/// Everything the design conditions say about one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// The numbers of every condition group (core's report).
    pub design: DesignReport,
    /// The conditions one by one, in report order.
    pub conditions: Vec<ConditionResult>,
    /// The sampled attitude loop at the scenario's rate (not a condition of the paper).
    pub attitude: SampledAttitude,
    /// The verdict.
    pub verdict: Verdict,
    /// Remarks that do not change the verdict.
    pub notes: Vec<Note>,
}

impl CheckReport {
    /// Evaluate the design conditions for a loaded scenario.
    pub fn of(scn: &Scenario) -> Self {
        let design = check_design(&scn.design_inputs());
        let conditions: Vec<ConditionResult> = design.conditions().iter().map(ConditionResult::from).collect();
        let k = &scn.gains;
        let attitude = sampled_attitude(k.kp, k.kd, scn.plant.params.uav_inertia, scn.rate);
        let open_loop = scn.controller_kind == ControllerName::OpenLoop;
        let verdict = Verdict::of(open_loop.then_some(OPEN_LOOP_REASON), design.all_hold(), &conditions);
        let mut notes = Vec::new();
        if scn.controller_kind == ControllerName::VtolBaseline {
            notes.push(Note::VtolBaseline);
        }
        if scn.controller_kind == ControllerName::Impedance {
            notes.push(Note::Impedance);
        }
        if scn.controller_kind == ControllerName::EnergyTank {
            notes.push(Note::EnergyTank);
        }
        if scn.controller_kind == ControllerName::Admittance {
            notes.push(Note::Admittance);
        }
        if scn.controller_kind == ControllerName::HybridForce {
            notes.push(Note::HybridForce);
        }
        if let aeroarm_core::control::ControllerKind::ObserverForce(g) = scn.controller.kind {
            notes.push(Note::ObserverForce { bandwidth: g.bandwidth, rate: scn.rate });
        }
        if k.kappa_m_sign == KappaSign::Printed {
            notes.push(Note::PrintedKappaSign);
        }
        if !design.inputs.references.position_constant {
            notes.push(Note::MovingSetPoint);
        }
        if !attitude.stable() && !open_loop {
            notes.push(Note::AttitudeUnstable {
                rate: scn.rate,
                spectral_radius: attitude.spectral_radius,
                kp: k.kp,
                kd: k.kd,
                min_rate: attitude.min_rate,
            });
        }
        Self { design, conditions, attitude, verdict, notes }
    }

    /// The conditions that fail (whatever the verdict).
    pub fn failed(&self) -> impl Iterator<Item = &ConditionResult> {
        self.conditions.iter().filter(|c| !c.holds)
    }

    /// Whether every condition holds (for the gains in the file, used or not).
    pub fn all_hold(&self) -> bool {
        self.design.all_hold()
    }
}

/// What `aeroarm check` prints of a planar report besides the table, the verdict line and the
/// notes ([`crate::family_check::FamilyReport::from_planar`] carries them; one printer prints
/// every family's report).
impl CheckReport {
    /// The plain-language verdict, one item a line (the first: how many conditions hold).
    pub fn verdict_text(&self) -> Vec<String> {
        let r = &self.design;
        let i = &r.inputs;
        let e = &r.eq23;
        let mut v = Vec::new();
        let n = self.conditions.len();
        v.push(verdict_head(n, &self.verdict, false, "; the lines below are about the gains in the file"));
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

    /// The design numbers `aeroarm check` prints above the conditions' table: the masses, the
    /// star gains and levels, the references' peak derivatives.
    pub fn input_lines(&self) -> Vec<String> {
        let i = &self.design.inputs;
        let b = &i.references;
        vec![
            format!(
                "M = {} kg, m = {} kg, g = {} m/s^2; k1* = {}, k2* = {}, lambda1* = {}, lambda2* = {}; eps = {}, eps_m = {}",
                num(i.uav_mass),
                num(i.effector_mass),
                num(i.gravity),
                num(i.gains.k1),
                num(i.gains.k2),
                num(i.gains.lambda1),
                num(i.gains.lambda2),
                num(i.epsilon),
                num(i.epsilon_m)
            ),
            format!(
                "references: |dd_e*| = {}, |dd_m*| = {} m/s^2, so D-bar* = |[dd_e*, dd_m*]| <= {} m/s^2 (hypot of the \
                 two peaks: an upper bound); D-bar_e* = |d_e*'''| = {} m/s^3 (|d_m*'''| = {})",
                num(b.dd_e),
                num(b.dd_m),
                num(b.accel_bound()),
                num(b.ddd_e),
                num(b.ddd_m)
            ),
        ]
    }

    /// The lines `aeroarm check` prints below the table: (23)'s interval of v_lower and the
    /// largest levels, Prop. 1's force bound against the arm's ranges, (15)'s bounds.
    pub fn detail_lines(&self) -> Vec<String> {
        let r = &self.design;
        let i = &r.inputs;
        let e = &r.eq23;
        let mut o = Vec::new();
        o.push(match e.interval() {
            Some((lo, hi)) => format!(
                "(23) v_lower in [{}, {}] N: m g + m|dd*| + sqrt2 lambda2* eps_m <= v_lower <= M g - sqrt2 lambda2* eps, \
                 inside (m g, M g) = ({}, {}) N",
                num(lo),
                num(hi),
                num(e.mg),
                num(e.big_mg)
            ),
            None => format!(
                "(23) v_lower would need m g + m|dd*| + sqrt2 lambda2* eps_m = {} N <= v_lower <= M g - sqrt2 lambda2* eps = {} N \
                 inside (m g, M g) = ({}, {}) N: no such v_lower",
                num(e.lower),
                num(e.upper),
                num(e.mg),
                num(e.big_mg)
            ),
        });
        let largest = |x: f64| if x > 0.0 { num(x) } else { "none".to_string() };
        o.push(format!(
            "     largest eps for eps_m = {}: {}; largest eps_m for eps = {}: {}; largest eps = eps_m: {} (eps + eps_m <= {})",
            num(i.epsilon_m),
            largest(e.max_epsilon),
            num(i.epsilon),
            largest(e.max_epsilon_m),
            largest(e.max_equal_epsilon),
            num(e.max_sum)
        ));
        o.push(format!(
            "Prop. 1  |[f_e, f_m]| <= {} N (per component |f_e| <= {} N, |f_m| <= {} N); f_e range [{}, {}] N, f_m range [{}, {}] N",
            num(r.prop1.bound),
            num(r.prop1.component_f_e),
            num(r.prop1.component_f_m),
            num(i.limits.f_e.lo),
            num(i.limits.f_e.hi),
            num(i.limits.f_m.lo),
            num(i.limits.f_m.hi)
        ));
        o.push(format!(
            "(15)     |v_c| >= M g - eps lambda2* = {} N; |f_e| <= {} N (the smaller of its range and the per-component bound)",
            num(r.eq15.min_vc),
            num(r.eq15.max_f_e)
        ));
        o
    }

    /// The planar fields of `aeroarm check --json` besides every family's: the sampled attitude
    /// loop, the design inputs and references, each condition group's numbers, the notes' kinds
    /// and the verdict in words.
    pub fn json_fields(&self) -> serde_json::Map<String, Value> {
        let r = &self.design;
        let i = &r.inputs;
        let b = &i.references;
        let e = &r.eq23;
        let positive = |x: f64| if x > 0.0 { json!(x) } else { Value::Null };
        let attitude = &self.attitude;
        let range = |r: aeroarm_core::params::Range| json!([r.lo, r.hi]);
        let j = json!({
            "attitude_loop": {
                "sampled_spectral_radius": attitude.spectral_radius,
                "stable_at_rate": attitude.stable(),
                "min_stable_rate_hz": if attitude.min_rate.is_finite() { json!(attitude.min_rate) } else { Value::Null },
                "model": "J_uav theta'' = tau, zero-order hold at controller.rate (eq. 22 as printed)",
            },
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
            "note_kinds": self.notes,
            "verdict": self.verdict_text(),
            "sufficient_not_necessary": true,
        });
        match j {
            Value::Object(map) => map,
            _ => unreachable!("json! of an object is an object"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(extra: &str) -> Scenario {
        Scenario::parse(&format!("duration = 1.0\n{extra}"), "test", "test").expect("valid scenario")
    }

    #[test]
    fn an_open_loop_scenario_is_not_applicable() {
        let r = CheckReport::of(&scenario("[controller]\nkind = \"open-loop\"\ninput = [18.0, 0.0, 0.98, 0.0]\n"));
        assert_eq!(r.verdict, Verdict::NotApplicable { reason: OPEN_LOOP_REASON.to_string() });
        assert!(r.verdict.passes());
        assert!(!r.notes.iter().any(|n| matches!(n, Note::AttitudeUnstable { .. })));
    }

    #[test]
    fn failing_conditions_are_listed_by_id() {
        let r = CheckReport::of(&scenario(""));
        match &r.verdict {
            Verdict::AllHold => assert!(r.all_hold()),
            Verdict::Fails { conditions } => {
                assert!(!conditions.is_empty());
                assert_eq!(conditions.len(), r.failed().count());
                assert!(!r.verdict.passes());
            }
            v => panic!("{v:?}"),
        }
        assert_eq!(r.conditions.len(), aeroarm_core::conditions::CONDITION_COUNT);
    }

    #[test]
    fn interaction_laws_get_their_notes() {
        let r = CheckReport::of(&scenario("[controller]\nkind = \"impedance\"\n"));
        assert!(r.notes.contains(&Note::Impedance), "{:?}", r.notes);
        assert!(Note::Impedance.to_string().contains("force_limit"));
        let r = CheckReport::of(&scenario("[controller]\nkind = \"energy-tank\"\n"));
        assert!(r.notes.contains(&Note::EnergyTank) && !r.notes.contains(&Note::Impedance), "{:?}", r.notes);
        let r = CheckReport::of(&scenario("[controller]\nkind = \"admittance\"\n"));
        assert!(r.notes.contains(&Note::Admittance), "{:?}", r.notes);
    }

    #[test]
    fn the_force_laws_say_what_the_conditions_still_mean() {
        let r = CheckReport::of(&scenario("[controller]\nkind = \"hybrid-force\"\n"));
        assert!(r.notes.contains(&Note::HybridForce), "{:?}", r.notes);
        let fast = CheckReport::of(&scenario("[controller]\nkind = \"observer-force\"\n"));
        let text: Vec<String> = fast.notes.iter().map(|n| n.to_string()).collect();
        assert!(text.iter().any(|t| t.contains("K_O T = 100 / 1000 = 0.100: a first-order filter")), "{text:?}");
        let slow = CheckReport::of(&scenario(
            "[controller]\nkind = \"observer-force\"\n[controller.observer]\nbandwidth = 2500.0\n",
        ));
        assert!(
            slow.notes.iter().any(|n| n.to_string().contains("UNSTABLE: the residual diverges")),
            "{:?}",
            slow.notes
        );
    }

    #[test]
    fn notes_read_as_before() {
        let r = CheckReport::of(&scenario("[controller]\nkind = \"vtol-baseline\"\nkappa_m_sign = \"printed\"\n"));
        assert!(r.notes.contains(&Note::VtolBaseline) && r.notes.contains(&Note::PrintedKappaSign), "{:?}", r.notes);
        assert!(Note::VtolBaseline.to_string().starts_with("controller.kind = vtol-baseline: "));
    }
}
