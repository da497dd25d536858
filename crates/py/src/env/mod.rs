//! The Gymnasium tasks' core, one for every plant family: N environments, each a run of a
//! scenario built from a base scenario with the episode's wall and set points, stepped
//! `frame_skip` control periods per action, in parallel (rayon) with the GIL released. The Python
//! classes (`aeroarm.gym`) draw the episodes' parameters from Gymnasium's seeded generators and
//! wrap a batch as a single env, a Gymnasium vector env and an SB3 `VecEnv`.
//!
//! [`Batch`] is the whole of it over a [`Task`] (what a family's tasks add: how an episode's
//! scenario is built, the observation, the reward, how a chunk of environments advances); the
//! Python classes are thin: [`planar`] (`EnvBatch`: `Dock-v0`, `ForcePush-v0`), [`spatial`]
//! (`EnvBatch3`: `Dock3D-v0`), both stepped in their family's SIMD lanes ([`advance_in_lanes`]),
//! and [`multirotor`] (`EnvBatchMultirotor`: `DockMultirotor-v0`, whose action is a set point for
//! the law inside, not the raw inputs; one environment after the other).

use aeroarm_core::contact::ContactState;
use aeroarm_core::control::Controller;
use aeroarm_core::family::Family;
use aeroarm_sim::batch::{run_lanes, LaneFamily, LaneJob};
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::runner::{step, Model, NullRecorder, SimData};
use numpy::{ndarray::Array2, IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

pub mod multirotor;
pub mod planar;
pub mod spatial;

pub use multirotor::EnvBatchMultirotor;
pub use planar::EnvBatch;
pub use spatial::EnvBatch3;

/// Force scale of the observations [N].
pub const F_SCALE: f64 = 10.0;
/// Dock: contact forces above this are penalized [N].
pub const DOCK_F_MAX: f64 = 5.0;
/// Reward added on a terminating stop (diverged, crashed, limit).
pub const STOP_PENALTY: f64 = -10.0;
/// Batches at least this large step on rayon's pool.
pub(crate) const PARALLEL_FROM: usize = 4;
/// Environments a rayon task advances together in SIMD lanes ([`advance_in_lanes`]).
pub(crate) const LANE_CHUNK: usize = 16;
/// Episode parameters per row (every family: three numbers).
pub const PARAMS: usize = 3;

/// What an action is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// The raw input, normalized: `a = -1..1` maps to each actuator's range.
    Raw,
    /// A residual on the scenario's law: `u = law + scale * a * half range`.
    Residual,
}

/// One environment: the run of one episode.
pub struct Env<T: Task> {
    /// The episode's model (its scenario with the shipped law behind a switch).
    pub model: Model<T::F, T::C>,
    /// The run so far.
    pub data: SimData<T::F, T::M>,
    /// The episode's parameters.
    pub episode: T::Episode,
}

/// The contact of `env` now: its wall where the wall's motion puts it at the run's time (the
/// plant itself when the wall does not move).
pub fn contact_now<T: Task>(env: &Env<T>) -> ContactState {
    env.model.with_plant_at(env.data.t(&env.model), |plant| T::F::contact_state(plant, &env.data.state))
}

/// `contact - gap - 0.1 tilt - 0.1 max(f_c - 5 N, 0)`: the docking reward on a plane wall (the
/// gap of the effector point to the plane along its normal, clamped to [0, 1] m; `tilt` \[rad\]
/// of the body's z axis from the inertial z; the force above [`DOCK_F_MAX`], clamped to 20 N).
/// Dock3D-v0's and DockMultirotor-v0's reward, the planar Dock's with the gap along the normal.
pub fn plane_dock_reward<T: Task>(env: &Env<T>, tilt: f64) -> f64 {
    let c = contact_now(env);
    let gap = (-c.penetration).clamp(0.0, 1.0);
    let contact = if env.data.in_contact { 1.0 } else { 0.0 };
    contact - gap - 0.1 * tilt - 0.1 * (c.force - DOCK_F_MAX).clamp(0.0, 20.0)
}

/// The episode's `(t, f_c, in_contact, status)`: what every family's infos begin with.
pub type InfoHead = (f64, f64, bool, &'static str);

/// What a family's tasks add to the core.
pub trait Task: Copy + Send + Sync + Sized + 'static {
    /// The plant family.
    type F: RunFamily;
    /// The controller: the scenario's law, with a command or a residual set from outside.
    type C: Controller<Self::F, Memory = Self::M> + Send + Sync;
    /// Its memory.
    type M: Clone + core::fmt::Debug + Send + Sync;
    /// An episode's parameters (one row of `params` and a seed).
    type Episode: Copy + core::fmt::Debug + Send + Sync;
    /// What an action holds for the next control periods (the family's input, or what the
    /// task's law inside takes).
    type Held: Copy + Send + Sync;
    /// One environment's infos.
    type Info;
    /// Environments one call of [`Task::advance`] takes (SIMD lanes).
    const CHUNK: usize;

    /// The task named `name`, or what the names are.
    fn named(name: &str) -> Result<Self, String>;
    /// Parse the base scenario `text`: its actuator ranges (the actions' scale); the task takes
    /// from it what its sizes depend on.
    fn base_limits(&mut self, py: Python<'_>, text: &str, origin: &str) -> PyResult<<Self::F as Family>::Limits>;
    /// Observation size.
    fn obs_dim(&self) -> usize;
    /// Action size (by default the family's inputs).
    fn act_dim(&self) -> usize {
        Self::F::INPUT_NAMES.len()
    }
    /// What action `a` (`act_dim` numbers in [-1, 1], clipped) holds, in `mode`, with the
    /// actuator ranges `limits` and the residual's `scale`.
    fn command(&self, limits: &<Self::F as Family>::Limits, mode: ActionMode, scale: f64, a: &[f64]) -> Self::Held;
    /// An episode from its row of parameters and its seed.
    fn episode(p: [f64; PARAMS], seed: u64) -> Self::Episode;
    /// The model of episode `e` on the base scenario (its realism `sections` reseeded).
    fn model(
        base: &toml::Table,
        origin: &str,
        sections: &[&str],
        e: &Self::Episode,
    ) -> Result<Model<Self::F, Self::C>, String>;
    /// The observation of `env` into `out` (`OBS_DIM` numbers).
    fn observe(&self, env: &Env<Self>, out: &mut [f32]);
    /// The step's reward, before the stop penalty.
    fn reward(&self, env: &Env<Self>) -> f64;
    /// Hold `u` (a command or a residual, as `mode` says) for the next control samples.
    fn hold(memory: &mut Self::M, u: Self::Held, mode: ActionMode);
    /// The contact force f_c \[N\] of `env` now (by default [`contact_now`]'s).
    fn contact_force(env: &Env<Self>) -> f64 {
        contact_now(env).force
    }
    /// The infos of `env`, after `head`.
    fn info(env: &Env<Self>, head: InfoHead) -> Self::Info;

    /// What the task checks after each control period of [`Task::advance`]'s default (the
    /// task's own envelope; nothing by default).
    fn after_period(_env: &mut Env<Self>) {}

    /// Advance every environment of `chunk` by `periods` control periods (one at a time by
    /// default; a family with SIMD lanes runs the chunk in them, each run the one it has alone).
    fn advance(chunk: &mut [&mut Env<Self>], periods: u32) {
        for env in chunk.iter_mut() {
            for _ in 0..periods {
                if env.data.done {
                    break;
                }
                // the null recorder never fails
                let _ = step(&env.model, &mut env.data, &mut NullRecorder);
                Self::after_period(env);
            }
        }
    }
}

/// [`Task::advance`] in the SIMD lanes of the task's family ([`aeroarm_sim::batch::run_lanes`]):
/// every environment of `chunk` advanced by `periods` control periods, the eligible ones
/// ([`aeroarm_sim::batch::eligible`]) side by side, the others on the scalar path in the same call;
/// each run the one it has alone, bit for bit. For a task without [`Task::after_period`] (the
/// lanes do not stop between periods to call it).
pub fn advance_in_lanes<T: Task, const N: usize>(chunk: &mut [&mut Env<T>], periods: u32)
where
    T::F: LaneFamily<N>,
{
    let mut recs: Vec<NullRecorder> = chunk.iter().map(|_| NullRecorder).collect();
    let mut jobs: Vec<LaneJob<'_, T::C, T::F>> = chunk
        .iter_mut()
        .zip(recs.iter_mut())
        .map(|(env, rec)| LaneJob { periods: Some(periods.into()), ..LaneJob::new(&env.model, &mut env.data, rec) })
        .collect();
    run_lanes(&mut jobs);
}

/// `base` with the wall plane through `[wall_x, 0, 0]` whose unit normal into the free side is
/// `-[cos(wall_yaw), sin(wall_yaw), 0]`, of Kelvin-Voigt `stiffness` \[N/m\] (the 3-D and
/// multirotor docking tasks' episode wall).
pub fn with_wall_plane(base: &toml::Table, wall_x: f64, wall_yaw: f64, stiffness: f64) -> Result<toml::Table, String> {
    let mut t = base.clone();
    let (s, c) = wall_yaw.sin_cos();
    let floats = |v: [f64; 3]| toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect());
    aeroarm_sim::scenario::set_dotted(&mut t, "contact.wall_point", floats([wall_x, 0.0, 0.0]))?;
    aeroarm_sim::scenario::set_dotted(&mut t, "contact.wall_normal", floats([-c, -s, 0.0]))?;
    aeroarm_sim::scenario::set_dotted(&mut t, "contact.stiffness", toml::Value::Float(stiffness))?;
    Ok(t)
}

/// The family's input of action `a`: with [`ActionMode::Raw`] each input normalized to its range
/// (`lo + (a + 1) (hi - lo) / 2`), with [`ActionMode::Residual`] `scale * a * (hi - lo) / 2`.
pub fn normalized_input<F: Family>(limits: &F::Limits, mode: ActionMode, scale: f64, a: &[f64]) -> F::Input {
    let u: Vec<f64> = (0..F::INPUT_NAMES.len())
        .map(|i| {
            let r = F::input_range(limits, i);
            let a = a[i].clamp(-1.0, 1.0);
            let half = 0.5 * (r.hi - r.lo);
            match mode {
                ActionMode::Raw => r.lo + (a + 1.0) * half,
                ActionMode::Residual => scale * a * half,
            }
        })
        .collect();
    F::input_from(&u)
}

impl<T: Task> Env<T> {
    fn new(base: &toml::Table, origin: &str, sections: &[&str], e: &T::Episode) -> Result<Self, String> {
        let model = T::model(base, origin, sections, e)?;
        let data = SimData::new(&model);
        Ok(Env { model, data, episode: *e })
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

    /// The step's reward: the task's, -10 where it is not finite, plus the stop penalty.
    fn reward(&self, task: &T) -> f64 {
        let r = task.reward(self);
        let r = if r.is_finite() { r } else { -10.0 };
        if self.data.stop.is_some() {
            r + STOP_PENALTY
        } else {
            r
        }
    }

    /// `running`, `ok`, `diverged`, `crashed` or `limit`.
    fn status(&self) -> &'static str {
        match (&self.data.stop, self.data.done) {
            (Some(s), _) => s.kind.as_str(),
            (None, true) => "ok",
            (None, false) => "running",
        }
    }
}

/// One environment's step result: reward, terminated, truncated, an episode error.
type Outcome = (f64, bool, bool, Option<String>);

/// N environments of one task of family `T::F`.
pub struct Batch<T: Task> {
    base: toml::Table,
    origin: String,
    realism_sections: Vec<&'static str>,
    task: T,
    mode: ActionMode,
    frame_skip: u32,
    residual_scale: f64,
    limits: <T::F as Family>::Limits,
    envs: Vec<Option<Env<T>>>,
}

impl<T: Task> Batch<T>
where
    Env<T>: Send + Sync,
{
    /// `num_envs` environments of `task` on the base scenario `text`.
    #[allow(clippy::too_many_arguments)] // the Python constructor's keyword arguments
    pub fn new(
        py: Python<'_>,
        text: &str,
        task: &str,
        num_envs: usize,
        action_mode: &str,
        frame_skip: u32,
        residual_scale: f64,
        origin: &str,
    ) -> PyResult<Self> {
        let mut task = T::named(task).map_err(PyValueError::new_err)?;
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
        let limits = task.base_limits(py, text, origin)?;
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
            limits,
            envs: (0..num_envs).map(|_| None).collect(),
        })
    }

    /// Number of environments.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.task.act_dim()
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.task.obs_dim()
    }

    /// What action `a` (in [-1, 1], clipped) holds.
    fn command(&self, a: &[f64]) -> T::Held {
        self.task.command(&self.limits, self.mode, self.residual_scale, a)
    }

    fn episode_of(p: &numpy::ndarray::ArrayView2<'_, f64>, seeds: &[u64], k: usize) -> Result<T::Episode, String> {
        let row = [p[[k, 0]], p[[k, 1]], p[[k, 2]]];
        let e = T::episode(row, seeds[k]);
        if !row.iter().all(|v| v.is_finite()) {
            return Err(format!("episode parameters must be finite, got {e:?}"));
        }
        Ok(e)
    }

    /// Start new episodes in environments `indices` with `params` rows and `seeds`; returns
    /// their observations `(len(indices), OBS_DIM)` float32.
    pub fn reset<'py>(
        &mut self,
        py: Python<'py>,
        indices: Vec<usize>,
        params: PyReadonlyArray2<'py, f64>,
        seeds: PyReadonlyArray1<'py, u64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let p = params.as_array();
        let seeds = seeds.as_slice()?;
        if p.shape() != [indices.len(), PARAMS] || seeds.len() != indices.len() {
            return Err(PyValueError::new_err(format!(
                "reset: params must be ({0}, {PARAMS}) and seeds ({0},), got {1:?} and ({2},)",
                indices.len(),
                p.shape(),
                seeds.len()
            )));
        }
        if let Some(i) = indices.iter().find(|&&i| i >= self.envs.len()) {
            return Err(PyValueError::new_err(format!("reset: environment {i} of {}", self.envs.len())));
        }
        let episodes: Vec<T::Episode> = (0..indices.len())
            .map(|k| Self::episode_of(&p, seeds, k))
            .collect::<Result<_, _>>()
            .map_err(PyValueError::new_err)?;
        let (base, origin, sections) = (&self.base, self.origin.as_str(), self.realism_sections.as_slice());
        let made: Vec<Result<Env<T>, String>> = py.detach(|| {
            if episodes.len() >= PARALLEL_FROM {
                episodes.par_iter().map(|e| Env::new(base, origin, sections, e)).collect()
            } else {
                episodes.iter().map(|e| Env::new(base, origin, sections, e)).collect()
            }
        });
        let obs_dim = self.obs_dim();
        let mut obs = vec![0f32; indices.len() * obs_dim];
        for (k, (i, env)) in indices.iter().zip(made).enumerate() {
            let env = env.map_err(PyValueError::new_err)?;
            self.task.observe(&env, &mut obs[k * obs_dim..(k + 1) * obs_dim]);
            self.envs[*i] = Some(env);
        }
        Ok(Array2::from_shape_vec((indices.len(), obs_dim), obs).expect("shape").into_pyarray(py))
    }

    /// Step every environment with `actions` `(N, act_dim)` in [-1, 1] (clipped), except those
    /// with `reset_mask` set, which start a new episode with their row of `params` and `seeds`
    /// instead (reward 0, not terminated, not truncated). Returns `(obs (N, OBS_DIM) float32,
    /// reward (N,), terminated (N,), truncated (N,))`.
    #[allow(clippy::type_complexity)]
    pub fn step<'py>(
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
        let (n, act_dim, obs_dim) = (self.envs.len(), self.act_dim(), self.obs_dim());
        let a = actions.as_array();
        let mask = reset_mask.as_slice()?;
        let p = params.as_array();
        let seeds = seeds.as_slice()?;
        if a.shape() != [n, act_dim] {
            return Err(PyValueError::new_err(format!(
                "step: actions must have shape ({n}, {act_dim}), got {:?}",
                a.shape()
            )));
        }
        if mask.len() != n || p.shape() != [n, PARAMS] || seeds.len() != n {
            return Err(PyValueError::new_err(format!(
                "step: reset_mask ({n},), params ({n}, {PARAMS}) and seeds ({n},) expected, got ({},), {:?}, ({},)",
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
            episodes.push(if reset {
                Some(Self::episode_of(&p, seeds, k).map_err(PyValueError::new_err)?)
            } else {
                None
            });
        }
        let commands: Vec<T::Held> = (0..n).map(|i| self.command(&a.row(i).to_vec())).collect();
        let (mode, skip, task) = (self.mode, self.frame_skip, &self.task);
        let mut obs = vec![0f32; n * obs_dim];
        let mut out: Vec<Outcome> = vec![(0.0, false, false, None); n];
        let (base, origin, sections) = (&self.base, self.origin.as_str(), self.realism_sections.as_slice());
        // 1. new episodes, and the commands of the others
        let work = |(slot, (res, (u, ep))): (&mut Option<Env<T>>, (&mut Outcome, (&_, &Option<T::Episode>)))| {
            if let Some(e) = ep {
                match Env::new(base, origin, sections, e) {
                    Ok(env) => *slot = Some(env),
                    Err(m) => res.3 = Some(m),
                }
            } else if let Some(env) = slot {
                T::hold(&mut env.data.memory, *u, mode);
            }
        };
        // 2. the others advance `frame_skip` control periods, T::CHUNK envs a task
        let advance = |chunk: &mut [&mut Env<T>]| {
            T::advance(chunk, skip);
            for env in chunk.iter_mut() {
                env.close_at_duration();
            }
        };
        // 3. observations, rewards, ends
        let report = |((slot, o), (res, ep)): ((&Option<Env<T>>, &mut [f32]), (&mut Outcome, &Option<T::Episode>))| {
            if let Some(env) = slot {
                task.observe(env, o);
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
            let mut stepping: Vec<&mut Env<T>> = self
                .envs
                .iter_mut()
                .zip(&episodes)
                .filter_map(|(slot, ep)| if ep.is_none() { slot.as_mut() } else { None })
                .collect();
            if parallel {
                stepping.par_chunks_mut(T::CHUNK).for_each(advance);
            } else {
                stepping.chunks_mut(T::CHUNK).for_each(advance);
            }
            if parallel {
                let envs = self.envs.par_iter().zip(obs.par_chunks_mut(obs_dim));
                envs.zip(out.par_iter_mut().zip(episodes.par_iter())).for_each(report);
            } else {
                let envs = self.envs.iter().zip(obs.chunks_mut(obs_dim));
                envs.zip(out.iter_mut().zip(episodes.iter())).for_each(report);
            }
        });
        if let Some(m) = out.iter().find_map(|r| r.3.clone()) {
            return Err(PyValueError::new_err(m));
        }
        let rewards: Vec<f64> = out.iter().map(|r| r.0).collect();
        let term: Vec<bool> = out.iter().map(|r| r.1).collect();
        let trunc: Vec<bool> = out.iter().map(|r| r.2).collect();
        Ok((
            Array2::from_shape_vec((n, obs_dim), obs).expect("shape").into_pyarray(py),
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, term),
            PyArray1::from_vec(py, trunc),
        ))
    }

    /// Per environment: the family's infos, after `(t, f_c, in_contact, status)` (status
    /// `running`, `ok`, `diverged`, `crashed`, `limit`; `None` before the first reset).
    pub fn infos(&self) -> Vec<Option<T::Info>> {
        self.envs
            .iter()
            .map(|e| {
                e.as_ref().map(|e| {
                    let head = (e.data.t(&e.model), T::contact_force(e), e.data.in_contact, e.status());
                    T::info(e, head)
                })
            })
            .collect()
    }
}

/// The Python class of a [`Batch`] of one family's task: `$name` (`$py` in Python) over `$task`,
/// whose infos are `$info` tuples, `(NaN, NaN, false, "unset", $unset...)` before a first reset.
macro_rules! py_batch {
    ($(#[$doc:meta])* $name:ident, $py:literal, $task:ty, $info:ty, ($($unset:expr),*)) => {
        $(#[$doc])*
        #[pyo3::pyclass(name = $py, module = "aeroarm._native")]
        pub struct $name($crate::env::Batch<$task>);

        #[pyo3::pymethods]
        impl $name {
            /// `num_envs` environments of `task` on the base scenario `text`.
            #[new]
            #[pyo3(signature = (text, task, num_envs, action_mode = "residual", frame_skip = 20, residual_scale = 0.2, origin = "<env scenario>"))]
            #[allow(clippy::too_many_arguments)] // Python's keyword arguments
            fn new(
                py: pyo3::Python<'_>,
                text: &str,
                task: &str,
                num_envs: usize,
                action_mode: &str,
                frame_skip: u32,
                residual_scale: f64,
                origin: &str,
            ) -> pyo3::PyResult<Self> {
                $crate::env::Batch::new(py, text, task, num_envs, action_mode, frame_skip, residual_scale, origin).map(Self)
            }

            /// Number of environments.
            #[getter]
            fn num_envs(&self) -> usize {
                self.0.num_envs()
            }

            /// Observation size.
            #[getter]
            fn obs_dim(&self) -> usize {
                self.0.obs_dim()
            }

            /// Action size.
            #[getter]
            fn act_dim(&self) -> usize {
                self.0.act_dim()
            }

            /// Start new episodes in environments `indices` with `params` rows (3 numbers each)
            /// and `seeds`; returns their observations `(len(indices), obs_dim)` float32.
            fn reset<'py>(
                &mut self,
                py: pyo3::Python<'py>,
                indices: Vec<usize>,
                params: numpy::PyReadonlyArray2<'py, f64>,
                seeds: numpy::PyReadonlyArray1<'py, u64>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, numpy::PyArray2<f32>>> {
                self.0.reset(py, indices, params, seeds)
            }

            /// Step every environment with `actions` `(N, act_dim)` in [-1, 1] (clipped), except
            /// those with `reset_mask` set, which start a new episode with their row of `params`
            /// and `seeds` instead (reward 0, not terminated, not truncated). Returns `(obs (N,
            /// obs_dim) float32, reward (N,), terminated (N,), truncated (N,))`.
            #[allow(clippy::type_complexity)]
            fn step<'py>(
                &mut self,
                py: pyo3::Python<'py>,
                actions: numpy::PyReadonlyArray2<'py, f64>,
                reset_mask: numpy::PyReadonlyArray1<'py, bool>,
                params: numpy::PyReadonlyArray2<'py, f64>,
                seeds: numpy::PyReadonlyArray1<'py, u64>,
            ) -> pyo3::PyResult<(
                pyo3::Bound<'py, numpy::PyArray2<f32>>,
                pyo3::Bound<'py, numpy::PyArray1<f64>>,
                pyo3::Bound<'py, numpy::PyArray1<bool>>,
                pyo3::Bound<'py, numpy::PyArray1<bool>>,
            )> {
                self.0.step(py, actions, reset_mask, params, seeds)
            }

            /// Per environment: `(t, f_c, in_contact, status, ...the episode's parameters)`
            /// (status `running`, `ok`, `diverged`, `crashed`, `limit`; `unset` before the first
            /// reset).
            #[allow(clippy::type_complexity)]
            fn infos(&self) -> Vec<$info> {
                self.0.infos().into_iter().map(|i| i.unwrap_or((f64::NAN, f64::NAN, false, "unset", $($unset),*))).collect()
            }
        }
    };
}
pub(crate) use py_batch;
