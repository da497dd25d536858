//! `summary.json` of a multirotor run: the one [`Summary`] with `model = "multirotor"`, its
//! common part ([`Summary::common`], as for the planar and 3-D families) and its `multirotor`
//! part ([`MultirotorPart`]), built by [`Summary::new_mr`].
//!
//! The shared keys mean what they mean in 3-D (`status`, `stop`, `t_end`, the integrator's
//! counts, contact and interaction metrics, `max_position_error` = max |p - p*| of the base);
//! the arm's are over the joint efforts: `max_arm_force` is max |[tau_1 .. tau_k]| \[N m or N\]
//! and `interaction.arm_energy` the integral of `sum_j |tau_j q_dot_j|` \[J\]. The keys of the
//! paper's arm and law have no multirotor value and are NaN or null (`max_abs_f_e`,
//! `max_abs_f_m`, the Prop. 1 and assumption (15) numbers, `geometry`'s r, h, c); the planar
//! `final_state`, `actuators` and `saturation_*` are absent. The inputs, joints and state are in
//! `multirotor`, keyed by input and URDF joint name.

use crate::summary::{Geometry, MonitorEvent, RunFacts, Summary};
use aeroarm_core::multirotor::{euler, idx, MAX_ROTORS};
use aeroarm_sim::multirotor::{RunReportMr, ScenarioMr};

// The part's types are in `summary_parts` with the 3-D part's (what `Summary` holds); their
// public names stay here.
pub use crate::summary_parts::{FinalStateMr, MultirotorPart, RotorEntry};

/// The input names of a scenario: `T_1 .. T_n`, then `tau_<joint>`, with their index in the
/// family's inputs.
pub fn input_names(scn: &ScenarioMr) -> Vec<(String, usize)> {
    let mut v: Vec<(String, usize)> = (0..scn.params.rotor_count).map(|i| (format!("T_{}", i + 1), i)).collect();
    v.extend(scn.urdf.joint_names.iter().enumerate().map(|(j, n)| (format!("tau_{n}"), MAX_ROTORS + j)));
    v
}

/// The always-on monitor's events of a multirotor run (below the ground, upside down), as in 3-D.
pub fn monitor_events_mr(rep: &RunReportMr) -> Vec<MonitorEvent> {
    let m = &rep.metrics;
    let below = m.ground_crossed_t.zip(m.ground_crossed_z);
    let flipped = m.flipped_t.zip(m.flipped_tilt);
    let end = (rep.final_state[idx::P + 2], rep.t_end);
    crate::summary3::events_z_up(rep.stop.as_ref(), below, flipped, m.max_tilt, end)
}

impl Summary {
    /// The summary of a multirotor run of `scn` that took `wall_time` seconds (module docs).
    pub fn new_mr(scn: &ScenarioMr, rep: &RunReportMr, wall_time: f64) -> Self {
        let m = &rep.metrics;
        let run = RunFacts {
            name: &scn.name,
            duration: scn.duration,
            sim: &scn.sim,
            closed_loop: scn.controller_kind != aeroarm_sim::multirotor::ControllerMrName::OpenLoop,
            warnings: &scn.warnings,
            monitor_events: monitor_events_mr(rep),
        };
        let nan = f64::NAN;
        let x = &rep.final_state;
        let names = &scn.urdf.joint_names;
        let by_joint = |off: usize| names.iter().enumerate().map(|(j, n)| (n.clone(), x[off + j])).collect();
        let v3 = |o: usize| [x[o], x[o + 1], x[o + 2]];
        let inputs = input_names(scn);
        let by_input = |v: &[f64]| inputs.iter().map(|(n, i)| (n.clone(), v[*i])).collect();
        let wall = scn.wall.law != aeroarm_core::contact::ContactLaw::None;
        let all = m.free_flight.merged(&m.in_contact);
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
            rms_position_error: all.rms(),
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
            saturation_first_t: inputs.iter().map(|(n, i)| (n.clone(), m.saturation_first_t[*i])).collect(),
            saturation_fraction: by_input(&m.saturation_fraction),
            saturation_seconds: by_input(&m.saturation_seconds),
            urdf: scn.urdf_path.display().to_string(),
        };
        Summary {
            contact_model: scn.contact.model.as_str().into(),
            controller: scn.controller_kind.as_str().into(),
            geometry: Some(Geometry {
                r: nan,
                h: nan,
                c: nan,
                wall_moving: Some(wall && scn.contact.wall_motion().is_some()),
                wall_normal: wall.then(|| scn.wall.normal.into()),
                wall_point: wall.then(|| scn.wall.point.into()),
                wall_x: None,
            }),
            kappa_m_sign: "not applicable".into(),
            max_abs_f_e: nan,
            max_abs_f_m: nan,
            model: aeroarm_sim::multirotor::MODEL_MR.into(),
            multirotor: Some(part),
            vc_below_fe_handling: "not applicable".into(),
            vc_below_fe_max_excess: nan,
            ..Summary::common(rep, &m.common, run, wall_time)
        }
    }
}
