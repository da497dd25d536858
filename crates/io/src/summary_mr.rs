//! `summary.json` of a multirotor run: the one [`Summary`] with `model = "multirotor"` and its
//! `multirotor` part ([`MultirotorPart`]), built by [`Summary::new_mr`].
//!
//! The shared keys mean what they mean in 3-D (`status`, `stop`, `t_end`, the integrator's
//! counts, contact and interaction metrics, `max_position_error` = max |p - p*| of the base).
//! The keys of the paper's arm and law have no multirotor value and are NaN or null
//! (`max_abs_f_e`, `max_abs_f_m`, `max_arm_force*`, the Prop. 1 and assumption (15) numbers,
//! the planar `final_state`, `saturation_*`, `geometry`'s r, h, c); the inputs, joints and
//! state are in `multirotor`, keyed by input and URDF joint name.

use crate::summary::{Geometry, Interaction, MonitorEvent, Phase, StopInfo, Summary};
use aeroarm_core::multirotor::{euler, idx, MAX_ROTORS};
use aeroarm_sim::multirotor::{RunReportMr, ScenarioMr};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The final state of a multirotor run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FinalStateMr {
    /// Base position \[m\].
    pub position: [f64; 3],
    /// ZYX Euler `[roll, pitch, yaw]` \[rad\].
    pub attitude: [f64; 3],
    /// Base velocity, inertial \[m/s\].
    pub velocity: [f64; 3],
    /// Body rates \[rad/s\].
    pub body_rates: [f64; 3],
    /// Joint positions by URDF name.
    pub joints: BTreeMap<String, f64>,
    /// Joint rates by URDF name.
    pub joint_rates: BTreeMap<String, f64>,
}

/// The multirotor part of `summary.json` (fields in file order: alphabetical).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultirotorPart {
    /// Input ranges `[lo, hi]` by input name (`T_1` ... then the joints' `tau_<joint>`).
    pub actuators: BTreeMap<String, [f64; 2]>,
    /// Control samples where the allocation left the least-squares thrusts (a rotor at its range).
    pub allocation_saturated_samples: u64,
    /// The final state.
    pub final_state: FinalStateMr,
    /// The actuated joints, URDF order.
    pub joints: Vec<String>,
    /// max |q - q*| per joint \[rad or m\].
    pub max_joint_error: BTreeMap<String, f64>,
    /// max tilt \[rad\].
    pub max_tilt: f64,
    /// max |yaw - yaw*| \[rad\].
    pub max_yaw_error: f64,
    /// RMS of |p - p*| over the control samples \[m\].
    pub rms_position_error: Option<f64>,
    /// Number of rotors.
    pub rotors: usize,
    /// The rotor table (what the pictures draw: position, axis, spin, range); absent in files
    /// written before it was added.
    #[serde(default)]
    pub rotor_table: Vec<RotorEntry>,
    /// Fraction of the control samples each input was clamped, by input name.
    pub saturation_fraction: BTreeMap<String, f64>,
    /// The URDF as written in the scenario.
    pub urdf: String,
}

/// One rotor of the scenario's table (`[[rotors]]`, base link frame).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RotorEntry {
    /// Position \[m\].
    pub position: [f64; 3],
    /// Unit thrust axis.
    pub axis: [f64; 3],
    /// +1 counter-clockwise about +axis, -1 clockwise.
    pub spin: f64,
    /// Thrust range \[N\].
    pub thrust: [f64; 2],
}

/// The input names of a scenario: `T_1 .. T_n`, then `tau_<joint>`.
pub fn input_names(scn: &ScenarioMr) -> Vec<(String, usize)> {
    let mut v: Vec<(String, usize)> = (0..scn.params.rotor_count).map(|i| (format!("T_{}", i + 1), i)).collect();
    v.extend(scn.urdf.joint_names.iter().enumerate().map(|(j, n)| (format!("tau_{n}"), MAX_ROTORS + j)));
    v
}

/// The always-on monitor's events of a multirotor run (below the ground, upside down).
pub fn monitor_events_mr(rep: &RunReportMr) -> Vec<MonitorEvent> {
    let m = &rep.metrics;
    let ran_on = |t: f64| rep.stop.as_ref().is_none_or(|s| s.t > t);
    let mut v = Vec::new();
    if let Some(t) = m.ground_crossed_t {
        let message = format!("the base went below the ground (z < 0) at t = {t:.3} s");
        v.push(MonitorEvent { kind: "below_ground".into(), message, ran_on: ran_on(t), t, value: f64::NAN });
    }
    if let Some(t) = m.flipped_t {
        let message = format!("the vehicle flipped (tilt > pi/2) at t = {t:.3} s; max tilt {:.3} rad", m.max_tilt);
        v.push(MonitorEvent { kind: "flipped".into(), message, ran_on: ran_on(t), t, value: m.max_tilt });
    }
    v
}

impl Summary {
    /// The summary of a multirotor run of `scn` that took `wall_time` seconds.
    pub fn new_mr(scn: &ScenarioMr, rep: &RunReportMr, wall_time: f64) -> Self {
        let m = &rep.metrics;
        let steps = scn.sim.steps;
        let per_time = |x: f64| if wall_time > 0.0 { x / wall_time } else { f64::INFINITY };
        let monitor_events = monitor_events_mr(rep);
        let mut warnings = scn.warnings.clone();
        warnings.extend(monitor_events.iter().filter(|e| e.ran_on).map(|e| e.message.clone()));
        let nan = f64::NAN;
        let x = &rep.final_state;
        let names = &scn.urdf.joint_names;
        let by_joint = |off: usize| names.iter().enumerate().map(|(j, n)| (n.clone(), x[off + j])).collect();
        let v3 = |o: usize| [x[o], x[o + 1], x[o + 2]];
        let inputs = input_names(scn);
        let wall = scn.wall.law != aeroarm_core::contact::ContactLaw::None;
        let part = MultirotorPart {
            actuators: inputs.iter().map(|(n, i)| (n.clone(), scn.limits.ranges[*i].into())).collect(),
            allocation_saturated_samples: m.allocation_saturated_samples,
            final_state: FinalStateMr {
                position: v3(idx::P),
                attitude: euler(x).into(),
                velocity: v3(idx::V),
                body_rates: v3(idx::OMEGA),
                joints: by_joint(idx::JOINTS),
                joint_rates: by_joint(idx::JOINT_RATES),
            },
            joints: names.clone(),
            max_joint_error: names.iter().enumerate().map(|(j, n)| (n.clone(), m.max_joint_error[j])).collect(),
            max_tilt: m.max_tilt,
            max_yaw_error: m.max_yaw_error,
            rms_position_error: m.position_error.rms(),
            rotors: scn.params.rotor_count,
            rotor_table: scn.params.rotors[..scn.params.rotor_count]
                .iter()
                .map(|r| RotorEntry {
                    position: r.position.into(),
                    axis: r.axis.into(),
                    spin: r.spin,
                    thrust: [r.thrust.lo, r.thrust.hi],
                })
                .collect(),
            saturation_fraction: inputs.iter().map(|(n, i)| (n.clone(), m.saturation_fraction[*i])).collect(),
            urdf: scn.urdf_path.display().to_string(),
        };
        Summary {
            actuators: None,
            assumption_15_first_t: None,
            assumption_15_violations: 0,
            contact_model: scn.contact.model.as_str().into(),
            contact_onsets: m.contact_onsets,
            contact_switches: rep.stats.switches,
            control_samples: rep.samples,
            controller: scn.controller_kind.as_str().into(),
            derivative_evaluations: rep.stats.evaluations,
            duration: scn.duration,
            final_in_contact: rep.final_in_contact,
            final_position_error: m.final_position_error,
            final_state: None,
            free_flight: Phase::of(&m.free_flight),
            geometry: Some(Geometry {
                r: nan,
                h: nan,
                c: nan,
                wall_moving: Some(wall && scn.contact.wall_motion().is_some()),
                wall_normal: wall.then(|| scn.wall.normal.into()),
                wall_point: wall.then(|| scn.wall.point.into()),
                wall_x: None,
            }),
            in_contact: Phase::of(&m.in_contact),
            integrator: scn.sim.integrator.as_str().into(),
            integrator_steps: rep.stats.steps,
            interaction: Interaction {
                contact_releases: m.contact_releases,
                first_contact_t: m.first_contact_t,
                force_rmse: m.force_error.rms(),
                peak_impact_force: m.peak_impact_force,
                time_to_steady_contact: m.time_to_steady_contact(),
                arm_energy: nan,
            },
            kappa_m_sign: "not applicable".into(),
            max_abs_f_e: nan,
            max_abs_f_m: nan,
            max_abs_theta: None,
            max_arm_force: nan,
            max_arm_force_commanded: nan,
            max_f_c: m.max_f_c,
            max_position_error: m.max_position_error,
            model: aeroarm_sim::multirotor::MODEL_MR.into(),
            monitor_events,
            multirotor: Some(part),
            prop1_bound_held: None,
            prop1_force_bound: nan,
            prop1_ratio: nan,
            prop1_ratio_commanded: nan,
            real_time_factor: per_time(scn.duration),
            rejected_steps: rep.stats.rejected,
            rows: rep.rows,
            saturation_first_t: None,
            saturation_fraction: None,
            saturation_seconds: None,
            scenario: scn.name.clone(),
            spatial: None,
            serve: None,
            status: rep.stop.as_ref().map(|s| s.kind).into(),
            steps,
            steps_per_s: per_time(steps as f64),
            stop: rep.stop.as_ref().map(|s| StopInfo { reason: s.reason.clone(), t: s.t }),
            t_end: rep.t_end,
            time_in_contact: m.time_in_contact,
            vc_below_fe_first_t: None,
            vc_below_fe_handling: "not applicable".into(),
            vc_below_fe_max_excess: nan,
            vc_below_fe_samples: 0,
            wall_clock_s: wall_time,
            wall_x: None,
            warnings,
        }
    }
}
