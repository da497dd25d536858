//! `aeroarm/Dock3D-v0` on the core of [`super`]: the 3-D vehicle docking on a wall plane drawn
//! per episode (its position along x, the yaw of its normal, its stiffness), the 35-number
//! observation and the Dock reward with the gap along the plane's normal; the environments
//! advance in the 3-D SIMD lanes (`aeroarm_sim::batch`, as the planar ones: each environment's run
//! is the one it would have alone).
//!
//! The wall of an episode is the plane through `[wall_x, 0, 0]` with the unit normal
//! `n = -[cos(wall_yaw), sin(wall_yaw), 0]` into the free side: `wall_yaw = 0` is the planar wall
//! `x = wall_x`; a yawed wall turns about the vertical through that point (the effector, at
//! `y = 0` when it arrives, meets it at the same `x`, obliquely).

use super::{plane_dock_reward, ActionMode, Env, InfoHead, Task, F_SCALE, PARAMS};
use crate::controller::{state3_vector, Switch3, SwitchMemory3};
use aeroarm_core::family::Spatial;
use aeroarm_core::spatial::{ActuatorLimits3, Input3};
use aeroarm_sim::scenario::{set_dotted, Family};
use aeroarm_sim::spatial::runner::tilt_of;
use aeroarm_sim::spatial::{Model3, Scenario3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Observation size: the 25-number state ([`state3_vector`]), the references x*, y*, z*, yaw*,
/// d_m*, d_l*, d_e* (7), f_c / F_SCALE, contact, t / duration.
pub const OBS3_DIM: usize = 35;

/// The 3-D docking task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dock3D;

/// The episode parameters (the multirotor docking task's too).
#[derive(Clone, Copy, Debug)]
pub struct Episode3 {
    /// x where the plane crosses the line y = z = 0 \[m\].
    pub(crate) wall_x: f64,
    /// Yaw of the wall's outward direction `-n` about z \[rad\].
    pub(crate) wall_yaw: f64,
    /// Kelvin-Voigt stiffness \[N/m\].
    pub(crate) stiffness: f64,
    /// Realism seed.
    pub(crate) seed: u64,
}

impl Task for Dock3D {
    type F = Spatial;
    type C = Switch3;
    type M = SwitchMemory3;
    type Held = Input3;
    type Episode = Episode3;
    type Info = (f64, f64, bool, &'static str, f64, f64, f64);
    const CHUNK: usize = super::LANE_CHUNK;

    fn named(name: &str) -> Result<Self, String> {
        match name {
            "dock3d" => Ok(Dock3D),
            t => Err(format!("task `{t}`: expected `dock3d`")),
        }
    }

    fn obs_dim(&self) -> usize {
        OBS3_DIM
    }

    fn command(&self, limits: &ActuatorLimits3, mode: ActionMode, scale: f64, a: &[f64]) -> Input3 {
        super::normalized_input::<Spatial>(limits, mode, scale, a)
    }

    fn base_limits(&mut self, py: Python<'_>, text: &str, origin: &str) -> PyResult<ActuatorLimits3> {
        if Family::of_text(text).ok() != Some(Family::Spatial) {
            return Err(PyValueError::new_err(
                "the 3-D task needs a 3-D base scenario (`[plant] model = \"full-3d\"`)".to_string(),
            ));
        }
        let scn = Scenario3::parse(text, origin, "env").map_err(|e| crate::errors::scenario_error(py, &e))?;
        Ok(scn.actuator_limits)
    }

    fn episode([wall_x, wall_yaw, stiffness]: [f64; PARAMS], seed: u64) -> Episode3 {
        Episode3 { wall_x, wall_yaw, stiffness, seed }
    }

    fn model(base: &toml::Table, origin: &str, sections: &[&str], e: &Episode3) -> Result<Model3<Switch3>, String> {
        let mut t = super::with_wall_plane(base, e.wall_x, e.wall_yaw, e.stiffness)?;
        for s in sections {
            set_dotted(&mut t, &format!("{s}.seed"), toml::Value::Integer((e.seed >> 1) as i64))?;
        }
        let scn = Scenario3::from_table(&t, origin, "episode").map_err(|e| e.to_string())?;
        Ok(scn.model().with_controller(Switch3(scn.controller)))
    }

    fn observe(&self, env: &Env<Self>, out: &mut [f32]) {
        let x = &env.data.state;
        let t = env.data.t(&env.model);
        let r = env.model.reference.sample(t);
        for (o, v) in out.iter_mut().zip(state3_vector(x)) {
            *o = v as f32;
        }
        for (i, s) in [&r.x, &r.y, &r.z, &r.yaw, &r.d_m, &r.d_l, &r.d_e].into_iter().enumerate() {
            out[25 + i] = s.value as f32;
        }
        out[32] = (Self::contact_force(env) / F_SCALE) as f32;
        out[33] = if env.data.in_contact { 1.0 } else { 0.0 };
        out[34] = (t / env.model.duration) as f32;
    }

    /// [`plane_dock_reward`].
    fn reward(&self, env: &Env<Self>) -> f64 {
        plane_dock_reward(env, tilt_of(&env.data.state))
    }

    fn hold(memory: &mut SwitchMemory3, u: Input3, mode: ActionMode) {
        match mode {
            ActionMode::Raw => memory.command = Some(u),
            ActionMode::Residual => memory.residual = Some(u),
        }
    }

    fn info(env: &Env<Self>, (t, f_c, c, status): InfoHead) -> Self::Info {
        let e = &env.episode;
        (t, f_c, c, status, e.wall_x, e.wall_yaw, e.stiffness)
    }

    fn advance(chunk: &mut [&mut Env<Self>], periods: u32) {
        super::advance_in_lanes(chunk, periods);
    }
}

crate::env::py_batch! {
    /// N environments of the 3-D docking task (`dock3d`); `params` rows are `[wall_x, wall_yaw,
    /// stiffness]`, infos `(t, f_c, in_contact, status, wall_x, wall_yaw, stiffness)`.
    EnvBatch3, "EnvBatch3", Dock3D, (f64, f64, bool, &'static str, f64, f64, f64), (f64::NAN, f64::NAN, f64::NAN)
}
