//! The Gymnasium tasks' core: N environments, each a run of a scenario built from a base
//! scenario with the episode's wall (position, stiffness) and force set point, stepped
//! `frame_skip` control periods per action, in SIMD lanes (`aeroarm_sim::batch`: each
//! environment's run is the one it would have alone) and in parallel (rayon) with the GIL
//! released. The Python classes (`aeroarm.gym`) draw the episodes' parameters from Gymnasium's
//! seeded generators and wrap this as a single env, a Gymnasium vector env and an SB3 `VecEnv`.

use crate::controller::{Switch, SwitchMemory};
use aeroarm_core::family::Planar;
use aeroarm_core::kinematics::p_e;
use aeroarm_core::params::ActuatorLimits;
use aeroarm_core::{coords, idx, Input};
use aeroarm_sim::batch::{run_lanes, LaneJob};
use aeroarm_sim::runner::{step, Model, NullRecorder, SimData};
use aeroarm_sim::scenario::{set_dotted, Scenario};
use numpy::{ndarray::Array2, IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

/// Observation size: state (10), references x*, y*, d_m*, d_e* (4), f_c / F_SCALE, contact,
/// t / duration, f_ref / F_SCALE.
pub const OBS_DIM: usize = 18;
/// Force scale of the observation [N].
pub const F_SCALE: f64 = 10.0;
/// Dock: contact forces above this are penalized [N].
pub const DOCK_F_MAX: f64 = 5.0;
/// Reward added on a terminating stop (diverged, crashed, limit).
pub const STOP_PENALTY: f64 = -10.0;
/// Batches at least this large step on rayon's pool.
pub(crate) const PARALLEL_FROM: usize = 4;
/// Environments a rayon task advances together in SIMD lanes.
const LANE_CHUNK: usize = 16;

/// Which task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// Approach and keep contact with a wall of randomized position and stiffness.
    Dock,
    /// Hold a contact-force set point.
    ForcePush,
}

/// What an action is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// The raw input, normalized: `a = -1..1` maps to each actuator's range.
    Raw,
    /// A residual on the scenario's law: `u = law + scale * a * half range`.
    Residual,
}

/// One environment: the run of one episode.
struct Env {
    model: Model<Planar, Switch>,
    data: SimData<Planar, SwitchMemory>,
    wall_x: f64,
    f_ref: f64,
}

/// The episode parameters: wall x [m], stiffness [N/m], force set point [N], realism seed.
#[derive(Clone, Copy, Debug)]
struct Episode {
    wall_x: f64,
    stiffness: f64,
    f_ref: f64,
    seed: u64,
}

/// N environments of one task.
#[pyclass(name = "EnvBatch", module = "aeroarm._native")]
pub struct EnvBatch {
    base: toml::Table,
    origin: String,
    realism_sections: Vec<&'static str>,
    task: Task,
    mode: ActionMode,
    frame_skip: u32,
    residual_scale: f64,
    limits: ActuatorLimits,
    envs: Vec<Option<Env>>,
}

fn episode_scenario(base: &toml::Table, origin: &str, sections: &[&str], e: &Episode) -> Result<Scenario, String> {
    let mut t = base.clone();
    set_dotted(&mut t, "contact.wall_x", toml::Value::Float(e.wall_x))?;
    set_dotted(&mut t, "contact.stiffness", toml::Value::Float(e.stiffness))?;
    for s in sections {
        set_dotted(&mut t, &format!("{s}.seed"), toml::Value::Integer((e.seed >> 1) as i64))?;
    }
    Scenario::from_table(&t, origin, "episode").map_err(|e| e.to_string())
}

impl EnvBatch {
    fn make_env(&self, e: &Episode) -> Result<Env, String> {
        let scn = episode_scenario(&self.base, &self.origin, &self.realism_sections, e)?;
        let model = scn.model().with_controller(Switch(scn.controller));
        let data = SimData::new(&model);
        Ok(Env { model, data, wall_x: e.wall_x, f_ref: e.f_ref })
    }

    fn command(&self, a: &[f64]) -> Input {
        let l = &self.limits;
        let r = [l.thrust, l.flap, l.f_m, l.f_e];
        let mut u = [0.0; 4];
        for i in 0..4 {
            let a = a[i].clamp(-1.0, 1.0);
            let half = 0.5 * (r[i].hi - r[i].lo);
            u[i] = match self.mode {
                ActionMode::Raw => r[i].lo + (a + 1.0) * half,
                ActionMode::Residual => self.residual_scale * a * half,
            };
        }
        Input { thrust: u[0], flap: u[1], f_m: u[2], f_e: u[3] }
    }
}

impl Env {
    fn observe(&self, out: &mut [f32]) {
        let x = &self.data.state;
        let t = self.data.t(&self.model);
        let r = self.model.reference.sample(t);
        for i in 0..10 {
            out[i] = x[i] as f32;
        }
        out[10] = r.x.value as f32;
        out[11] = r.y.value as f32;
        out[12] = r.d_m.value as f32;
        out[13] = r.d_e.value as f32;
        out[14] = (self.model.plant.contact_state(x).force / F_SCALE) as f32;
        out[15] = if self.data.in_contact { 1.0 } else { 0.0 };
        out[16] = (t / self.model.duration) as f32;
        out[17] = (self.f_ref / F_SCALE) as f32;
    }

    fn reward(&self, task: Task) -> f64 {
        let x = &self.data.state;
        let f_c = self.model.plant.contact_state(x).force;
        let tilt = x[idx::THETA].abs().min(10.0);
        let p = self.model.plant.params;
        let r = match task {
            Task::Dock => {
                let x_e = p_e(&coords(x), p.r, p.h).x;
                let gap = (self.wall_x - x_e).clamp(0.0, 1.0);
                let contact = if self.data.in_contact { 1.0 } else { 0.0 };
                contact - gap - 0.1 * tilt - 0.1 * (f_c - DOCK_F_MAX).clamp(0.0, 20.0)
            }
            Task::ForcePush => 1.0 - ((f_c - self.f_ref).abs() / self.f_ref.max(1e-3)).min(2.0) - 0.1 * tilt,
        };
        let r = if r.is_finite() { r } else { -10.0 };
        if self.data.stop.is_some() {
            r + STOP_PENALTY
        } else {
            r
        }
    }

    /// A run whose periods reached the duration still has the zero-length closing sample at
    /// `t = duration` (`runner::step`'s last period: the last row, the run's end) to take; take it
    /// now, so the step that reaches the duration is the episode's last (truncated), not a further
    /// step of zero length.
    fn close_at_duration(&mut self) {
        if !self.data.done && self.data.n >= self.model.sim.steps {
            // the null recorder never fails
            let _ = step(&self.model, &mut self.data, &mut NullRecorder);
        }
    }

    /// Hold `u` for the next control samples (the action of a step).
    fn command(&mut self, u: Input, mode: ActionMode) {
        match mode {
            ActionMode::Raw => self.data.memory.command = Some(u),
            ActionMode::Residual => self.data.memory.residual = Some(u),
        }
    }
}

fn params_of(params: &numpy::ndarray::ArrayView2<'_, f64>, seeds: &[u64], k: usize) -> Result<Episode, String> {
    let e = Episode { wall_x: params[[k, 0]], stiffness: params[[k, 1]], f_ref: params[[k, 2]], seed: seeds[k] };
    if !(e.wall_x.is_finite() && e.stiffness.is_finite() && e.f_ref.is_finite()) {
        return Err(format!("episode parameters must be finite, got {e:?}"));
    }
    Ok(e)
}

#[pymethods]
impl EnvBatch {
    /// `num_envs` environments of `task` (`dock` or `force_push`) on the base scenario `text`.
    #[new]
    #[pyo3(signature = (text, task, num_envs, action_mode = "residual", frame_skip = 20, residual_scale = 0.2, origin = "<env scenario>"))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments
    fn new(
        py: Python<'_>,
        text: &str,
        task: &str,
        num_envs: usize,
        action_mode: &str,
        frame_skip: u32,
        residual_scale: f64,
        origin: &str,
    ) -> PyResult<Self> {
        let task = match task {
            "dock" => Task::Dock,
            "force_push" => Task::ForcePush,
            t => return Err(PyValueError::new_err(format!("task `{t}`: expected `dock` or `force_push`"))),
        };
        let mode = match action_mode {
            "raw" => ActionMode::Raw,
            "residual" => ActionMode::Residual,
            m => {
                return Err(PyValueError::new_err(format!(
                    "action_mode `{m}`: expected `raw` (the input normalized to the actuator ranges) or `residual` (added to the scenario's law)"
                )))
            }
        };
        if num_envs == 0 || num_envs > 1 << 20 {
            return Err(PyValueError::new_err(format!("num_envs = {num_envs}: expected 1 to 1048576")));
        }
        if frame_skip == 0 || frame_skip > 1_000_000 {
            return Err(PyValueError::new_err(format!(
                "frame_skip = {frame_skip}: expected 1 to 1000000 control periods per step"
            )));
        }
        if !(residual_scale.is_finite() && residual_scale > 0.0) {
            return Err(PyValueError::new_err(format!(
                "residual_scale = {residual_scale}: expected a finite number > 0"
            )));
        }
        let scn = Scenario::parse(text, origin, "env").map_err(|e| crate::errors::scenario_error(py, &e))?;
        let base: toml::Table = text.parse().map_err(|e: toml::de::Error| PyValueError::new_err(e.to_string()))?;
        let realism_sections = ["sensors", "disturbances"].into_iter().filter(|s| base.contains_key(*s)).collect();
        Ok(Self {
            base,
            origin: origin.to_string(),
            realism_sections,
            task,
            mode,
            frame_skip,
            residual_scale,
            limits: scn.controller.limits,
            envs: (0..num_envs).map(|_| None).collect(),
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Observation size.
    #[getter]
    fn obs_dim(&self) -> usize {
        OBS_DIM
    }

    /// Start new episodes in environments `indices` with `params` rows `[wall_x, stiffness,
    /// f_ref]` and `seeds`; returns their observations `(len(indices), OBS_DIM)` float32.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        indices: Vec<usize>,
        params: PyReadonlyArray2<'py, f64>,
        seeds: PyReadonlyArray1<'py, u64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let p = params.as_array();
        let seeds = seeds.as_slice()?;
        if p.shape() != [indices.len(), 3] || seeds.len() != indices.len() {
            return Err(PyValueError::new_err(format!(
                "reset: params must be ({0}, 3) and seeds ({0},), got {1:?} and ({2},)",
                indices.len(),
                p.shape(),
                seeds.len()
            )));
        }
        if let Some(i) = indices.iter().find(|&&i| i >= self.envs.len()) {
            return Err(PyValueError::new_err(format!("reset: environment {i} of {}", self.envs.len())));
        }
        let episodes: Vec<Episode> = (0..indices.len())
            .map(|k| params_of(&p, seeds, k))
            .collect::<Result<_, _>>()
            .map_err(PyValueError::new_err)?;
        let this = &*self;
        let made: Vec<Result<Env, String>> = py.detach(|| {
            if episodes.len() >= PARALLEL_FROM {
                episodes.par_iter().map(|e| this.make_env(e)).collect()
            } else {
                episodes.iter().map(|e| this.make_env(e)).collect()
            }
        });
        let mut obs = vec![0f32; indices.len() * OBS_DIM];
        for (k, (i, env)) in indices.iter().zip(made).enumerate() {
            let env = env.map_err(PyValueError::new_err)?;
            env.observe(&mut obs[k * OBS_DIM..(k + 1) * OBS_DIM]);
            self.envs[*i] = Some(env);
        }
        Ok(Array2::from_shape_vec((indices.len(), OBS_DIM), obs).expect("shape").into_pyarray(py))
    }

    /// Step every environment with `actions` `(N, 4)` in [-1, 1] (clipped), except those with
    /// `reset_mask` set, which start a new episode with their row of `params` and `seeds`
    /// instead (reward 0, not terminated, not truncated). Returns `(obs (N, OBS_DIM) float32,
    /// reward (N,), terminated (N,), truncated (N,))`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        reset_mask: PyReadonlyArray1<'py, bool>,
        params: PyReadonlyArray2<'py, f64>,
        seeds: PyReadonlyArray1<'py, u64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let n = self.envs.len();
        let a = actions.as_array();
        let mask = reset_mask.as_slice()?;
        let p = params.as_array();
        let seeds = seeds.as_slice()?;
        if a.shape() != [n, 4] {
            return Err(PyValueError::new_err(format!("step: actions must have shape ({n}, 4), got {:?}", a.shape())));
        }
        if mask.len() != n || p.shape() != [n, 3] || seeds.len() != n {
            return Err(PyValueError::new_err(format!(
                "step: reset_mask ({n},), params ({n}, 3) and seeds ({n},) expected, got ({},), {:?}, ({},)",
                mask.len(),
                p.shape(),
                seeds.len()
            )));
        }
        if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
            return Err(PyValueError::new_err(format!("step: action [{i}, {j}] = {v} is not finite")));
        }
        for (i, e) in self.envs.iter().enumerate() {
            if e.is_none() && !mask[i] {
                return Err(PyValueError::new_err(format!("step: environment {i} was never reset")));
            }
        }
        let mut episodes = Vec::with_capacity(n);
        for (k, &reset) in mask.iter().enumerate() {
            episodes.push(if reset { Some(params_of(&p, seeds, k).map_err(PyValueError::new_err)?) } else { None });
        }
        let commands: Vec<Input> = (0..n).map(|i| self.command(&a.row(i).to_vec())).collect();
        let (mode, skip, task) = (self.mode, self.frame_skip, self.task);
        let mut obs = vec![0f32; n * OBS_DIM];
        let mut out: Vec<(f64, bool, bool, Option<String>)> = vec![(0.0, false, false, None); n];
        let base = (&self.base, self.origin.as_str(), self.realism_sections.as_slice());
        // 1. new episodes, and the commands of the others
        let work = |(slot, (res, (u, ep))): (
            &mut Option<Env>,
            (&mut (f64, bool, bool, Option<String>), (&Input, &Option<Episode>)),
        )| {
            if let Some(e) = ep {
                match episode_scenario(base.0, base.1, base.2, e) {
                    Ok(scn) => {
                        let model = scn.model().with_controller(Switch(scn.controller));
                        let data = SimData::new(&model);
                        *slot = Some(Env { model, data, wall_x: e.wall_x, f_ref: e.f_ref });
                    }
                    Err(m) => res.3 = Some(m),
                }
            } else if let Some(env) = slot {
                env.command(*u, mode);
            }
        };
        // 2. the others advance `frame_skip` control periods, in SIMD lanes (`aeroarm_sim::batch`:
        // each env's run is exactly its run alone), LANE_CHUNK envs a task
        let advance = |chunk: &mut [&mut Env]| {
            let mut recs: Vec<NullRecorder> = chunk.iter().map(|_| NullRecorder).collect();
            let mut jobs: Vec<LaneJob<'_, Switch>> = chunk
                .iter_mut()
                .zip(recs.iter_mut())
                .map(|(env, rec)| LaneJob {
                    periods: Some(skip.into()),
                    ..LaneJob::new(&env.model, &mut env.data, rec)
                })
                .collect();
            run_lanes(&mut jobs);
            drop(jobs);
            for env in chunk.iter_mut() {
                env.close_at_duration();
            }
        };
        // 3. observations, rewards, ends
        let report = |((slot, o), (res, ep)): (
            (&Option<Env>, &mut [f32]),
            (&mut (f64, bool, bool, Option<String>), &Option<Episode>),
        )| {
            if let Some(env) = slot {
                env.observe(o);
                if ep.is_none() {
                    let term = env.data.stop.is_some();
                    *res = (env.reward(task), term, env.data.done && !term, None);
                }
            }
        };
        py.detach(|| {
            let parallel = n >= PARALLEL_FROM;
            if parallel {
                self.envs
                    .par_iter_mut()
                    .zip(out.par_iter_mut().zip(commands.par_iter().zip(episodes.par_iter())))
                    .for_each(work);
            } else {
                self.envs.iter_mut().zip(out.iter_mut().zip(commands.iter().zip(episodes.iter()))).for_each(work);
            }
            let mut stepping: Vec<&mut Env> = self
                .envs
                .iter_mut()
                .zip(&episodes)
                .filter_map(|(slot, ep)| if ep.is_none() { slot.as_mut() } else { None })
                .collect();
            if parallel {
                stepping.par_chunks_mut(LANE_CHUNK).for_each(advance);
            } else {
                stepping.chunks_mut(LANE_CHUNK).for_each(advance);
            }
            let envs = self.envs.iter().zip(obs.chunks_mut(OBS_DIM));
            envs.zip(out.iter_mut().zip(episodes.iter())).for_each(report);
        });
        if let Some(m) = out.iter().find_map(|r| r.3.clone()) {
            return Err(PyValueError::new_err(m));
        }
        let rewards: Vec<f64> = out.iter().map(|r| r.0).collect();
        let term: Vec<bool> = out.iter().map(|r| r.1).collect();
        let trunc: Vec<bool> = out.iter().map(|r| r.2).collect();
        Ok((
            Array2::from_shape_vec((n, OBS_DIM), obs).expect("shape").into_pyarray(py),
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, term),
            PyArray1::from_vec(py, trunc),
        ))
    }

    /// Per environment: `(t, f_c, in_contact, status, wall_x, f_ref)` (status `running`, `ok`,
    /// `diverged`, `crashed`, `limit`; `unset` before the first reset).
    fn infos(&self) -> Vec<(f64, f64, bool, &'static str, f64, f64)> {
        self.envs
            .iter()
            .map(|e| match e {
                None => (f64::NAN, f64::NAN, false, "unset", f64::NAN, f64::NAN),
                Some(e) => {
                    let status = match (&e.data.stop, e.data.done) {
                        (Some(s), _) => s.kind.as_str(),
                        (None, true) => "ok",
                        (None, false) => "running",
                    };
                    (
                        e.data.t(&e.model),
                        e.model.plant.contact_state(&e.data.state).force,
                        e.data.in_contact,
                        status,
                        e.wall_x,
                        e.f_ref,
                    )
                }
            })
            .collect()
    }
}
