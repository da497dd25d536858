//! The paper's design conditions evaluated for a scenario, as data: every condition with its
//! value, limit, margin and whether it holds; the verdict; the notes that do not change it.
//!
//! The conditions themselves are pure functions of the core (`aeroarm_core::conditions`); this
//! module decides what they mean for a loaded [`Scenario`] (which controller uses the gains, which
//! sign of kappa_m, the sampled attitude loop at the scenario's rate). Formatting (the table, the
//! sentences, JSON) is the caller's: `aeroarm check` is one.

use crate::scenario::{ControllerName, KappaSign, Scenario};
use aeroarm_core::conditions::{check_design, sampled_attitude, Condition, DesignReport, SampledAttitude};
use serde::Serialize;
use std::fmt;

/// One design condition, evaluated: the inequality `value relation limit` and its margin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionResult {
    /// Stable identifier (`eq10_first`, `eq23_together`, ...).
    pub id: &'static str,
    /// Which group of the paper it belongs to (`(10)`, `(23)`, `Prop. 1`, ...).
    pub group: &'static str,
    /// Short description.
    pub name: &'static str,
    /// The inequality as written in the paper.
    pub equation: &'static str,
    /// The left-hand side.
    pub value: f64,
    /// `<` or `<=`.
    pub relation: &'static str,
    /// The right-hand side.
    pub limit: f64,
    /// Unit of value and limit (empty: none).
    pub unit: &'static str,
    /// Whether the inequality holds.
    pub holds: bool,
    /// `limit / value` (> 1 with room to spare).
    pub margin_ratio: f64,
    /// `limit - value` (> 0 with room to spare).
    pub margin_difference: f64,
}

impl From<&Condition> for ConditionResult {
    fn from(c: &Condition) -> Self {
        let q = c.inequality;
        Self {
            id: c.id,
            group: c.group.label(),
            name: c.name,
            equation: c.equation,
            value: q.value,
            relation: q.relation.symbol(),
            limit: q.limit,
            unit: c.unit,
            holds: q.holds(),
            margin_ratio: q.ratio(),
            margin_difference: q.difference(),
        }
    }
}

/// What the conditions say about a scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Verdict {
    /// Every condition holds.
    AllHold,
    /// These conditions (ids) fail. They are sufficient, not necessary.
    Fails {
        /// The ids of the failing conditions, in report order.
        conditions: Vec<&'static str>,
    },
    /// The conditions are about gains the scenario does not use.
    NotApplicable {
        /// Why.
        reason: String,
    },
}

impl Verdict {
    /// Whether nothing is wrong with the gains as far as the conditions can tell (every
    /// condition holds, or none applies).
    pub fn passes(&self) -> bool {
        !matches!(self, Verdict::Fails { .. })
    }
}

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
        let verdict = if open_loop {
            Verdict::NotApplicable { reason: OPEN_LOOP_REASON.to_string() }
        } else if design.all_hold() {
            Verdict::AllHold
        } else {
            Verdict::Fails { conditions: conditions.iter().filter(|c| !c.holds).map(|c| c.id).collect() }
        };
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
