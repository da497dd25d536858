//! The planar tasks (`aeroarm/Dock-v0`, `aeroarm/ForcePush-v0`) on the core of [`super`]: an
//! episode's wall (position, stiffness) and force set point, the 18-number observation, the two
//! rewards, and the environments advanced in SIMD lanes (`aeroarm_sim::batch`: each
//! environment's run is the one it would have alone).

use super::{ActionMode, Env, InfoHead, Task, DOCK_F_MAX, F_SCALE, PARAMS};
use crate::controller::{Switch, SwitchMemory};
use aeroarm_core::family::Planar;
use aeroarm_core::params::ActuatorLimits;
use aeroarm_core::planar::kinematics::p_e;
use aeroarm_core::planar::{coords, idx, Input};
use aeroarm_sim::runner::Model;
use aeroarm_sim::scenario::{set_dotted, Scenario};
use pyo3::prelude::*;

/// Observation size: state (10), references x*, y*, d_m*, d_e* (4), f_c / F_SCALE, contact,
/// t / duration, f_ref / F_SCALE.
pub const OBS_DIM: usize = 18;

/// Which planar task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlanarTask {
    /// Approach and keep contact with a wall of randomized position and stiffness.
    Dock,
    /// Hold a contact-force set point.
    ForcePush,
}

/// The episode parameters: wall x [m], stiffness [N/m], force set point [N], realism seed.
#[derive(Clone, Copy, Debug)]
pub struct Episode {
    wall_x: f64,
    stiffness: f64,
    f_ref: f64,
    seed: u64,
}

impl Task for PlanarTask {
    type F = Planar;
    type C = Switch;
    type M = SwitchMemory;
    type Held = Input;
    type Episode = Episode;
    type Info = (f64, f64, bool, &'static str, f64, f64);
    const CHUNK: usize = super::LANE_CHUNK;

    fn named(name: &str) -> Result<Self, String> {
        match name {
            "dock" => Ok(PlanarTask::Dock),
            "force_push" => Ok(PlanarTask::ForcePush),
            t => Err(format!("task `{t}`: expected `dock` or `force_push`")),
        }
    }

    fn obs_dim(&self) -> usize {
        OBS_DIM
    }

    fn command(&self, limits: &ActuatorLimits, mode: ActionMode, scale: f64, a: &[f64]) -> Input {
        super::normalized_input::<Planar>(limits, mode, scale, a)
    }

    fn base_limits(&mut self, py: Python<'_>, text: &str, origin: &str) -> PyResult<ActuatorLimits> {
        let scn = Scenario::parse(text, origin, "env").map_err(|e| crate::errors::scenario_error(py, &e))?;
        Ok(scn.controller.limits)
    }

    fn episode([wall_x, stiffness, f_ref]: [f64; PARAMS], seed: u64) -> Episode {
        Episode { wall_x, stiffness, f_ref, seed }
    }

    fn model(
        base: &toml::Table,
        origin: &str,
        sections: &[&str],
        e: &Episode,
    ) -> Result<Model<Planar, Switch>, String> {
        let mut t = base.clone();
        set_dotted(&mut t, "contact.wall_x", toml::Value::Float(e.wall_x))?;
        set_dotted(&mut t, "contact.stiffness", toml::Value::Float(e.stiffness))?;
        for s in sections {
            set_dotted(&mut t, &format!("{s}.seed"), toml::Value::Integer((e.seed >> 1) as i64))?;
        }
        let scn = Scenario::from_table(&t, origin, "episode").map_err(|e| e.to_string())?;
        Ok(scn.model().with_controller(Switch(scn.controller)))
    }

    fn observe(&self, env: &Env<Self>, out: &mut [f32]) {
        let x = &env.data.state;
        let t = env.data.t(&env.model);
        let r = env.model.reference.sample(t);
        for i in 0..10 {
            out[i] = x[i] as f32;
        }
        out[10] = r.x.value as f32;
        out[11] = r.y.value as f32;
        out[12] = r.d_m.value as f32;
        out[13] = r.d_e.value as f32;
        out[14] = (Self::contact_force(env) / F_SCALE) as f32;
        out[15] = if env.data.in_contact { 1.0 } else { 0.0 };
        out[16] = (t / env.model.duration) as f32;
        out[17] = (env.episode.f_ref / F_SCALE) as f32;
    }

    fn reward(&self, env: &Env<Self>) -> f64 {
        let x = &env.data.state;
        let f_c = Self::contact_force(env);
        let tilt = x[idx::THETA].abs().min(10.0);
        let p = env.model.plant.params;
        let e = &env.episode;
        match self {
            PlanarTask::Dock => {
                let x_e = p_e(&coords(x), p.r, p.h).x;
                let gap = (e.wall_x - x_e).clamp(0.0, 1.0);
                let contact = if env.data.in_contact { 1.0 } else { 0.0 };
                contact - gap - 0.1 * tilt - 0.1 * (f_c - DOCK_F_MAX).clamp(0.0, 20.0)
            }
            PlanarTask::ForcePush => 1.0 - ((f_c - e.f_ref).abs() / e.f_ref.max(1e-3)).min(2.0) - 0.1 * tilt,
        }
    }

    fn hold(memory: &mut SwitchMemory, u: Input, mode: ActionMode) {
        match mode {
            ActionMode::Raw => memory.command = Some(u),
            ActionMode::Residual => memory.residual = Some(u),
        }
    }

    /// The wall the episode's scenario placed (the planar tasks' walls do not move).
    fn info(env: &Env<Self>, (t, f_c, c, status): InfoHead) -> Self::Info {
        (t, f_c, c, status, env.episode.wall_x, env.episode.f_ref)
    }

    fn advance(chunk: &mut [&mut Env<Self>], periods: u32) {
        super::advance_in_lanes(chunk, periods);
    }
}

crate::env::py_batch! {
    /// N environments of one planar task (`dock` or `force_push`); `params` rows are `[wall_x,
    /// stiffness, f_ref]`, infos `(t, f_c, in_contact, status, wall_x, f_ref)`.
    EnvBatch, "EnvBatch", PlanarTask, (f64, f64, bool, &'static str, f64, f64), (f64::NAN, f64::NAN)
}
