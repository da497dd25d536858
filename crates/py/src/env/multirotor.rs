//! `aeroarm/DockMultirotor-v0` on the core of [`super`]: the hexacopter370 with its 3-DOF arm
//! (or any multirotor base scenario) docking its end effector on a wall plane drawn per episode
//! (its position along x, the yaw of its normal, its stiffness), as `Dock3D-v0` draws it.
//!
//! ## The action: a set point for the law inside, and the arm's efforts
//! A multirotor flown from raw rotor thrusts at the envs' decision rate (50 Hz) tips over within
//! a few decisions: its attitude loop needs the control rate (500 Hz) and the allocation. So the
//! action does not command the rotors: the scenario's geometric SE(3) law
//! (`aeroarm_core::multirotor::control`, with its allocation) keeps flying the base, and the
//! action is
//!
//! - `a[0..3]`: an offset of the base's position set point, `p* + OFFSET_SCALE a[0..3]` (in both
//!   action modes: `a = 0` is the scenario's reference);
//! - `a[3..3 + n]`: the arm's joint efforts: with `action_mode = "raw"` the efforts themselves,
//!   normalized to their URDF ranges (the law's joint PD is replaced), with `"residual"` a
//!   residual `residual_scale a (hi - lo) / 2` on the law's joint efforts.
//!
//! The action size is `3 + n` (6 for the hexacopter's 3 joints).
//!
//! ## Termination
//! The runner's stops (the base below the ground: `crashed`; tilt over the scenario's
//! `max_tilt`, which catches a flip: `limit`; a non-finite state: `diverged`) and the task's
//! envelope: the base farther than [`ENVELOPE_RADIUS`] from where it started (`limit`, stopped as
//! the runner stops on its envelope).

use super::spatial::Episode3;
use super::{plane_dock_reward, ActionMode, Env, InfoHead, Task, F_SCALE, PARAMS};
use crate::multirotor::{state_vector, SwitchMemoryMr, SwitchMr};
use aeroarm_core::family::Multirotor;
use aeroarm_core::multirotor::model::LimitsMr;
use aeroarm_core::multirotor::{idx, INPUTS, MAX_JOINTS, MAX_ROTORS};
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::multirotor::runner::tilt_of;
use aeroarm_sim::multirotor::{ModelMr, ScenarioMr};
use aeroarm_sim::runner::{step, NullRecorder, Stop, StopKind};
use aeroarm_sim::scenario::Family;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The largest offset of the base's position set point an action asks for, per axis \[m\].
pub const OFFSET_SCALE: f64 = 0.25;
/// The task's envelope: the base at most this far from its initial position \[m\].
pub const ENVELOPE_RADIUS: f64 = 1.0;
/// Observation entries besides the state: the effector point (3), the references x*, y*, z*,
/// yaw* (4), f_c / F_SCALE, contact, t / duration.
const OBS_EXTRA: usize = 10;

/// The multirotor docking task, sized by its base scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DockMultirotor {
    /// Actuated joints of the base scenario's URDF.
    joints: usize,
}

/// What an action holds: the set-point offset \[m\] and the joint efforts (raw) or their
/// residual \[N m or N\].
#[derive(Clone, Copy, Debug, Default)]
pub struct HeldMr {
    offset: [f64; 3],
    efforts: [f64; MAX_JOINTS],
}

impl Task for DockMultirotor {
    type F = Multirotor;
    type C = SwitchMr;
    type M = SwitchMemoryMr;
    type Episode = Episode3;
    type Held = HeldMr;
    type Info = (f64, f64, bool, &'static str, f64, f64, f64);
    const CHUNK: usize = 1;

    fn named(name: &str) -> Result<Self, String> {
        match name {
            "dock_multirotor" => Ok(DockMultirotor { joints: 0 }),
            t => Err(format!("task `{t}`: expected `dock_multirotor`")),
        }
    }

    fn base_limits(&mut self, py: Python<'_>, text: &str, origin: &str) -> PyResult<LimitsMr> {
        if Family::of_text(text).ok() != Some(Family::Multirotor) {
            return Err(PyValueError::new_err(
                "the multirotor task needs a multirotor base scenario (`[plant] model = \"multirotor\"`)".to_string(),
            ));
        }
        let scn = ScenarioMr::parse(text, origin, "env").map_err(|e| crate::errors::scenario_error(py, &e))?;
        self.joints = scn.joints();
        Ok(scn.limits)
    }

    fn obs_dim(&self) -> usize {
        16 + 2 * self.joints + OBS_EXTRA
    }

    fn act_dim(&self) -> usize {
        3 + self.joints
    }

    fn command(&self, limits: &LimitsMr, mode: ActionMode, scale: f64, a: &[f64]) -> HeldMr {
        let mut h = HeldMr::default();
        for (o, a) in h.offset.iter_mut().zip(a) {
            *o = OFFSET_SCALE * a.clamp(-1.0, 1.0);
        }
        for (j, e) in h.efforts.iter_mut().enumerate().take(self.joints) {
            let r = limits.ranges[MAX_ROTORS + j];
            let (a, half) = (a[3 + j].clamp(-1.0, 1.0), 0.5 * (r.hi - r.lo));
            *e = match mode {
                ActionMode::Raw => r.lo + (a + 1.0) * half,
                ActionMode::Residual => scale * a * half,
            };
        }
        h
    }

    /// (The seed is kept but not used: the family has no realism models yet.)
    fn episode([wall_x, wall_yaw, stiffness]: [f64; PARAMS], seed: u64) -> Episode3 {
        Episode3 { wall_x, wall_yaw, stiffness, seed }
    }

    fn model(base: &toml::Table, origin: &str, _sections: &[&str], e: &Episode3) -> Result<ModelMr<SwitchMr>, String> {
        let t = super::with_wall_plane(base, e.wall_x, e.wall_yaw, e.stiffness)?;
        let scn = ScenarioMr::from_table(&t, origin, "episode").map_err(|e| e.to_string())?;
        Ok(scn.model().with_controller(SwitchMr(scn.controller)))
    }

    fn observe(&self, env: &Env<Self>, out: &mut [f32]) {
        let x = &env.data.state;
        let t = env.data.t(&env.model);
        let state = state_vector(x, self.joints);
        let n = state.len();
        for (o, v) in out.iter_mut().zip(&state) {
            *o = *v as f32;
        }
        let plant = env.model.plant_at(t);
        let (p_e, _) = plant.effector(x);
        let r = Multirotor::reference(&*env.model.reference, t);
        let extra = [
            p_e[0],
            p_e[1],
            p_e[2],
            r.x.value,
            r.y.value,
            r.z.value,
            r.yaw.value,
            plant.contact_state(x).force / F_SCALE,
            if env.data.in_contact { 1.0 } else { 0.0 },
            t / env.model.duration,
        ];
        for (o, v) in out[n..].iter_mut().zip(extra) {
            *o = v as f32;
        }
    }

    /// [`plane_dock_reward`].
    fn reward(&self, env: &Env<Self>) -> f64 {
        plane_dock_reward(env, tilt_of(&env.data.state))
    }

    fn hold(memory: &mut SwitchMemoryMr, u: HeldMr, mode: ActionMode) {
        memory.offset = u.offset;
        match mode {
            ActionMode::Raw => memory.joints = Some(u.efforts),
            ActionMode::Residual => {
                let mut d = [0.0; INPUTS];
                d[MAX_ROTORS..].copy_from_slice(&u.efforts);
                memory.residual = Some(d);
            }
        }
    }

    fn info(env: &Env<Self>, (t, f_c, c, status): InfoHead) -> Self::Info {
        let e = &env.episode;
        (t, f_c, c, status, e.wall_x, e.wall_yaw, e.stiffness)
    }

    /// The task's envelope: a base farther than [`ENVELOPE_RADIUS`] from its start stops the run
    /// (`limit`), through the runner's stop (its closing sample, as for its own envelope).
    fn after_period(env: &mut Env<Self>) {
        if env.data.done || env.data.stop.is_some() {
            return;
        }
        let (x, x0) = (&env.data.state, &env.model.initial);
        let d = (0..3).map(|i| (x[idx::P + i] - x0[idx::P + i]).powi(2)).sum::<f64>().sqrt();
        if d > ENVELOPE_RADIUS {
            let t = env.data.t(&env.model);
            let reason = format!(
                "the base is {d:.6} m from where it started, more than the task's envelope {ENVELOPE_RADIUS} m"
            );
            env.data.stop = Some(Stop { kind: StopKind::Limit, t, reason });
            // the null recorder never fails
            let _ = step(&env.model, &mut env.data, &mut NullRecorder);
        }
    }
}

crate::env::py_batch! {
    /// N environments of the multirotor docking task (`dock_multirotor`); `params` rows are
    /// `[wall_x, wall_yaw, stiffness]`, infos `(t, f_c, in_contact, status, wall_x, wall_yaw,
    /// stiffness)`.
    EnvBatchMultirotor, "EnvBatchMultirotor", DockMultirotor, (f64, f64, bool, &'static str, f64, f64, f64), (f64::NAN, f64::NAN, f64::NAN)
}
