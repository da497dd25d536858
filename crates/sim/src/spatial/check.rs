//! The design conditions of a 3-D scenario, as data (`aeroarm check` on a `full-3d` file): the
//! conditions of [`aeroarm_core::spatial::conditions`] evaluated for the scenario's gains, nominal
//! parameters, actuator ranges, references and rate, with a verdict and notes (the sampled
//! attitude loop per axis is a note, as in the plane: it is not one of the paper's conditions).

use super::scenario::{Controller3Name, Scenario3};
use crate::check_text::{num, verdict_head};
use crate::check_text::{ConditionResult, Verdict};
use crate::scenario::KappaSign;
use aeroarm_core::conditions::StarGains;
use aeroarm_core::spatial::conditions::{
    check_design3, AttitudeInputs3, DesignInputs3, DesignReport3, ReferenceBounds3,
};
use serde_json::{json, Value};

/// What an open-loop scenario's verdict says (the gains in its file are not used).
const OPEN_LOOP_REASON: &str = "controller.kind = \"open-loop\" uses no feedback gains";

/// Everything the 3-D design conditions say about one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport3 {
    /// The numbers of every condition group (core's report).
    pub design: DesignReport3,
    /// The conditions one by one, in report order (ids `eq10_<1|2|3>_<x|y|z|e|l|m>`, `prop1_*`,
    /// `prop2_*`, `eq15_*`).
    pub conditions: Vec<ConditionResult>,
    /// The verdict.
    pub verdict: Verdict,
    /// Remarks that do not change the verdict (one sentence each).
    pub notes: Vec<String>,
}

impl CheckReport3 {
    /// Evaluate the 3-D design conditions for a loaded scenario: one set of star gains for every
    /// component (the contract's keys), the nominal parameters' masses, the attitude loop at the
    /// initial joint positions.
    pub fn of(scn: &Scenario3) -> Self {
        let g = &scn.gains;
        let r = &scn.reference;
        let references = ReferenceBounds3::of(
            [&r.x.signal(), &r.y.signal(), &r.z.signal()],
            [&r.d_e.signal(), &r.d_l.signal(), &r.d_m.signal()],
        );
        let x0 = &scn.initial;
        let joints = [
            x0[aeroarm_core::spatial::idx3::D_M],
            x0[aeroarm_core::spatial::idx3::D_L],
            x0[aeroarm_core::spatial::idx3::D_E],
        ];
        let attitude = AttitudeInputs3::of(&scn.nominal, joints, g.kp, g.kd, g.kp_yaw, g.kd_yaw, scn.rate);
        let inputs = DesignInputs3::shared_gains(
            &scn.nominal,
            StarGains { k1: g.k1, k2: g.k2, lambda1: g.lambda1, lambda2: g.lambda2 },
            g.epsilon,
            g.epsilon_m,
            scn.actuator_limits,
            references,
            attitude,
        );
        let design = check_design3(&inputs);
        let conditions: Vec<ConditionResult> = design.conditions().iter().map(ConditionResult::from).collect();
        let open_loop = scn.controller_kind == Controller3Name::OpenLoop;
        let verdict = Verdict::of(open_loop.then_some(OPEN_LOOP_REASON), design.all_hold(), &conditions);
        let mut notes = Vec::new();
        if scn.controller_kind == Controller3Name::VtolBaseline {
            notes.push(
                "vtol-baseline: the arm law is the paper's, so (10) and Prop. 1 apply to it; its thrust vectoring \
                 ignores the arm's reaction forces, which the paper's conditions assume compensated."
                    .to_string(),
            );
        }
        if g.kappa_m_sign == KappaSign::Printed {
            notes.push("kappa_m_sign = \"printed\": eq. (7)'s printed sign is positive feedback on d_tilde.".into());
        }
        if !references.position_constant {
            notes.push("x*, y* or z* moves: the paper's analysis is for a constant position set point.".into());
        }
        for a in &design.attitude {
            let (gain, inertia) = (a.kp, a.uav_inertia);
            if a.stable() {
                notes.push(format!(
                    "{} loop at {} Hz: stable, spectral radius {:.4} on J = {} kg m^2 ({:.4} on the locked-arm {:.4} \
                     kg m^2); stable above {:.1} Hz.",
                    a.axis.name(),
                    scn.rate,
                    a.sampled.spectral_radius,
                    inertia,
                    a.sampled_locked.spectral_radius,
                    a.locked_inertia,
                    a.sampled.min_rate
                ));
            } else if !open_loop {
                notes.push(format!(
                    "{} loop at {} Hz: UNSTABLE under zero-order hold (spectral radius {:.4} >= 1 with k_P = {gain}, \
                     k_D = {} on J = {inertia} kg m^2): raise controller.rate above {:.1} Hz or lower the gains.",
                    a.axis.name(),
                    scn.rate,
                    a.sampled.spectral_radius,
                    a.kd,
                    a.sampled.min_rate
                ));
            }
        }
        Self { design, conditions, verdict, notes }
    }

    /// The conditions that fail (whatever the verdict).
    pub fn failed(&self) -> impl Iterator<Item = &ConditionResult> {
        self.conditions.iter().filter(|c| !c.holds)
    }

    /// Whether the sampled attitude loop of some axis is unstable at the scenario's rate.
    pub fn attitude_unstable(&self) -> bool {
        self.design.attitude.iter().any(|a| !a.stable())
    }
}

/// What `aeroarm check` prints of a 3-D report besides the table and the notes
/// ([`crate::family_check::FamilyReport::from_spatial`] carries them; one printer prints every
/// family's report).
impl CheckReport3 {
    /// The design numbers above the conditions' table: the masses, the star gains (every
    /// component's) and levels, the references' peak accelerations.
    pub fn input_lines(&self) -> Vec<String> {
        let i = &self.design.inputs;
        let g = i.position_gains[0];
        let dd = i.references.dd;
        vec![
            format!(
                "M = {} kg, m = {} kg, g = {} m/s^2; k1* = {}, k2* = {}, lambda1* = {}, lambda2* = {} (every \
                 component); eps = {}, eps_m = {}",
                num(i.uav_mass),
                num(i.effector_mass),
                num(i.gravity),
                num(g.k1),
                num(g.k2),
                num(g.lambda1),
                num(g.lambda2),
                num(i.epsilon),
                num(i.epsilon_m)
            ),
            format!("references: |dd_e*| = {}, |dd_l*| = {}, |dd_m*| = {} m/s^2", num(dd[0]), num(dd[1]), num(dd[2])),
        ]
    }

    /// The verdict in words (one line, naming the failing conditions).
    pub fn verdict_text(&self) -> Vec<String> {
        let tail = "; the lines above are about the gains in the file";
        vec![verdict_head(self.conditions.len(), &self.verdict, true, tail)]
    }

    /// The 3-D fields of `aeroarm check --json` besides every family's: the model, the sampled
    /// attitude loop of each axis, Prop. 1's force bound.
    pub fn json_fields(&self) -> serde_json::Map<String, Value> {
        let r = &self.design;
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
        let mut j = serde_json::Map::new();
        j.insert("model".into(), super::MODEL_3D.into());
        j.insert("attitude_loop".into(), attitude.into());
        j.insert("prop1_bound".into(), r.prop1.bound.into());
        j
    }
}
