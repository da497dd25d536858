//! `summary.json` of a 3-D run: the planar [`Summary`] with `model = "full-3d"` and its
//! `spatial` part ([`Spatial3`]), built by [`Summary::new3`].
//!
//! The keys a planar and a 3-D run share mean the same in 3-D: `status`, `stop`, `t_end`, the
//! integrator's counts, `contact_onsets`, `time_in_contact`, `max_f_c`, the interaction metrics,
//! the position errors (`|p - p*|` in 3-D), the arm forces and Prop. 1's numbers
//! (`|[f_e, f_l, f_m]|`), assumption (15) and `vc_below_fe_*` (in 3-D: `|v_c|^2 < f_e^2 + f_l^2`).
//! The planar family's part has no 3-D value and is left out: `final_state` (the 3-D one is
//! `spatial.final_state`), `max_abs_theta` (the 3-D tilt is `spatial.max_tilt`), the planar
//! four-input `saturation_*` (seven inputs in `spatial`), `actuators` (the seven ranges in
//! `spatial.actuators`), `wall_x`. `geometry` has r, h, c and, instead of the planar `wall_x`
//! (null), the plane: `wall_point`, `wall_normal` (absent without a wall) and `wall_moving`.

use crate::summary::{Geometry, MonitorEvent, RunFacts, Summary};
use crate::summary_parts::{FinalState3, Joints3, PerInput3, Spatial3};
use aeroarm_core::spatial::{idx3, q_of};
use aeroarm_sim::spatial::{RunReport3, Scenario3};

/// How the 3-D thrust vectoring treats `|v_c|^2 < f_e^2 + f_l^2`.
pub const VC_BELOW_ARM_HANDLING: &str = "root clipped at zero: s = sqrt(max(|v_c|^2 - f_e^2 - f_l^2, 0)) = 0, \
T_c = f_m; the force R_c [-f_e, -f_l, T_c - f_m] then has magnitude |[f_e, f_l]|, larger than |v_c| by up to \
vc_below_fe_max_excess";

/// The always-on monitor's events of a 3-D run: below the ground (z < 0), upside down (tilt >
/// pi/2), as the planar [`MonitorEvent::of`].
pub fn monitor_events3(rep: &RunReport3) -> Vec<MonitorEvent> {
    let m = &rep.metrics;
    let below = m.ground_crossed_t.zip(m.ground_crossed_z);
    let flipped = m.flipped_t.zip(m.flipped_tilt);
    events_z_up(rep.stop.as_ref(), below, flipped, m.max_tilt, (rep.final_state[idx3::P + 2], rep.t_end))
}

/// The always-on monitor's events of a family with z up (3-D, multirotor): `below` the ground
/// at `(t, z)`, `flipped` at `(t, tilt)`, with the run's max tilt and its final `(z, t_end)`.
pub(crate) fn events_z_up(
    stop: Option<&aeroarm_sim::runner::Stop>,
    below: Option<(f64, f64)>,
    flipped: Option<(f64, f64)>,
    max_tilt: f64,
    (z_end, t_end): (f64, f64),
) -> Vec<MonitorEvent> {
    let ran_on = |t: f64| stop.is_none_or(|s| s.t > t);
    let mut v = Vec::new();
    if let Some((t, z)) = below {
        let message = if ran_on(t) {
            format!(
                "the UAV went below the ground (z = {z:.4} m < 0) at t = {t:.3} s and the run went on \
                 (set [limits] ground_z = 0.0 to stop there); z = {z_end:.3} m at t = {t_end:.3} s"
            )
        } else {
            format!("the UAV went below the ground (z = {z:.4} m < 0) at t = {t:.3} s; the run stopped there")
        };
        v.push(MonitorEvent { kind: "below_ground".into(), message, ran_on: ran_on(t), t, value: z });
    }
    if let Some((t, tilt)) = flipped {
        let message = if ran_on(t) {
            format!(
                "the UAV flipped (tilt = {tilt:.4} rad > pi/2) at t = {t:.3} s and the run went on \
                 (set [limits] max_tilt = 1.0 to stop there); max tilt {max_tilt:.3} rad"
            )
        } else {
            format!("the UAV flipped (tilt = {tilt:.4} rad > pi/2) at t = {t:.3} s; the run stopped there")
        };
        v.push(MonitorEvent { kind: "flipped".into(), message, ran_on: ran_on(t), t, value: tilt });
    }
    v.sort_by(|a, b| a.t.total_cmp(&b.t));
    v
}

impl Summary {
    /// The summary of a 3-D run of `scn` that took `wall_time` seconds (module docs: which keys
    /// mean what in 3-D).
    pub fn new3(scn: &Scenario3, rep: &RunReport3, wall_time: f64) -> Self {
        let m = &rep.metrics;
        let p = &scn.params;
        let run = RunFacts {
            name: &scn.name,
            duration: scn.duration,
            sim: &scn.sim,
            closed_loop: scn.controller_kind != aeroarm_sim::spatial::scenario::Controller3Name::OpenLoop,
            warnings: &scn.warnings,
            monitor_events: monitor_events3(rep),
        };
        let l = &scn.actuator_limits;
        let x = &rep.final_state;
        let (q, qd) = q_of(x);
        let quat = x.fixed_rows::<4>(idx3::QUAT);
        let quat = quat / quat.norm();
        let wall = scn.wall.law != aeroarm_core::contact::ContactLaw::None;
        let spatial = Spatial3 {
            actuators: PerInput3::from_array([0, 1, 2, 3, 4, 5, 6].map(|i| l.range(i).into())),
            after: m.after,
            final_f_c: m.final_f_c,
            final_state: FinalState3 {
                q: q.into(),
                q_dot: qd.into(),
                omega: x.fixed_rows::<3>(idx3::OMEGA).into_owned().into(),
                quaternion: quat.into(),
            },
            final_yaw_error: m.final_yaw_error,
            max_abs_arm: Joints3::from_array(m.max_abs_arm),
            max_joint_error: Joints3::from_array(m.max_joint_error),
            max_joint_error_after: m.max_joint_error_after.map(Joints3::from_array),
            max_position_error_after: m.max_position_error_after,
            max_tilt: m.max_tilt,
            max_tilt_after: m.max_tilt_after,
            max_yaw_error: m.max_yaw_error,
            max_yaw_error_after: m.max_yaw_error_after,
            saturation_first_t: PerInput3::from_array(m.saturation_first_t),
            saturation_fraction: PerInput3::from_array(m.saturation_fraction),
            saturation_seconds: PerInput3::from_array(m.saturation_seconds),
        };
        Summary {
            contact_model: scn.contact.model.as_str().into(),
            controller: scn.controller_kind.as_str().into(),
            geometry: Some(Geometry {
                r: p.r,
                h: p.h,
                c: p.c,
                wall_moving: Some(wall && scn.contact.wall_motion().is_some()),
                wall_normal: wall.then(|| scn.wall.normal.into()),
                wall_point: wall.then(|| scn.wall.point.into()),
                wall_x: None,
            }),
            kappa_m_sign: scn.gains.kappa_m_sign.as_str().into(),
            max_abs_f_e: m.max_abs_arm[2],
            max_abs_f_m: m.max_abs_arm[0],
            model: aeroarm_sim::spatial::MODEL_3D.into(),
            spatial: Some(spatial),
            vc_below_fe_first_t: m.vc_below_arm_first_t,
            vc_below_fe_handling: VC_BELOW_ARM_HANDLING.into(),
            vc_below_fe_max_excess: m.vc_below_arm_max_excess,
            vc_below_fe_samples: m.vc_below_arm_samples,
            ..Summary::common(rep, &m.common, run, wall_time)
        }
    }

    /// Whether this is the summary of a 3-D run.
    pub fn is_3d(&self) -> bool {
        self.model == aeroarm_sim::spatial::MODEL_3D
    }
}
