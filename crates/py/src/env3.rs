//! `aeroarm/Dock3D-v0`'s core: N environments of the 3-D vehicle, each a run of a scenario built
//! from a base 3-D scenario with the episode's wall plane (its position along x, the yaw of its
//! normal, its stiffness), stepped `frame_skip` control periods per action, in parallel (rayon)
//! with the GIL released. The planar tasks' [`crate::env::EnvBatch`] for the 3-D runner
//! ([`aeroarm_sim::runner::step`]); the Python classes (`aeroarm.gym`) draw the episodes from Gymnasium's seeded
//! generators and wrap it as a single env and a Gymnasium vector env.
//!
//! The wall of an episode is the plane through `[wall_x, 0, 0]` with the unit normal
//! `n = -[cos(wall_yaw), sin(wall_yaw), 0]` into the free side: `wall_yaw = 0` is the planar wall
//! `x = wall_x`; a yawed wall turns about the vertical through that point (the effector, at
//! `y = 0` when it arrives, meets it at the same `x`, obliquely).

use crate::controller::{state3_vector, Switch3, SwitchMemory3};
use crate::env::{DOCK_F_MAX, F_SCALE, PARALLEL_FROM, STOP_PENALTY};
use aeroarm_core::spatial::{ActuatorLimits3, Input3};
use aeroarm_sim::runner::step;
use aeroarm_sim::runner::NullRecorder;
use aeroarm_sim::scenario::set_dotted;
use aeroarm_sim::spatial::runner::tilt_of;
use aeroarm_sim::spatial::{Model3, Scenario3, SimData3};
use numpy::{ndarray::Array2, IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

/// Observation size: the 25-number state ([`state3_vector`]), the references x*, y*, z*, yaw*,
/// d_m*, d_l*, d_e* (7), f_c / F_SCALE, contact, t / duration.
pub const OBS3_DIM: usize = 35;
/// Action size: the 7 inputs.
pub const ACT3_DIM: usize = 7;
/// Episode parameters per row: wall_x [m], wall_yaw [rad], stiffness [N/m].
pub const PARAMS3: usize = 3;

/// What an action is (as the planar tasks).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ActionMode {
    /// The raw input, normalized: `a = -1..1` maps to each actuator's range.
    Raw,
    /// A residual on the scenario's law: `u = law + scale * a * half range`.
    Residual,
}

/// The episode parameters.
#[derive(Clone, Copy, Debug)]
struct Episode3 {
    /// x where the plane crosses the line y = z = 0 \[m\].
    wall_x: f64,
    /// Yaw of the wall's outward direction `-n` about z \[rad\].
    wall_yaw: f64,
    /// Kelvin-Voigt stiffness \[N/m\].
    stiffness: f64,
    /// Realism seed.
    seed: u64,
}

/// One environment: the run of one episode.
struct Env3 {
    model: Model3<Switch3>,
    data: SimData3<SwitchMemory3>,
    episode: Episode3,
}

fn episode_scenario(base: &toml::Table, origin: &str, sections: &[&str], e: &Episode3) -> Result<Scenario3, String> {
    let mut t = base.clone();
    let (s, c) = e.wall_yaw.sin_cos();
    let floats = |v: [f64; 3]| toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect());
    set_dotted(&mut t, "contact.wall_point", floats([e.wall_x, 0.0, 0.0]))?;
    set_dotted(&mut t, "contact.wall_normal", floats([-c, -s, 0.0]))?;
    set_dotted(&mut t, "contact.stiffness", toml::Value::Float(e.stiffness))?;
    for s in sections {
        set_dotted(&mut t, &format!("{s}.seed"), toml::Value::Integer((e.seed >> 1) as i64))?;
    }
    Scenario3::from_table(&t, origin, "episode").map_err(|e| e.to_string())
}

fn make_env(base: &toml::Table, origin: &str, sections: &[&str], e: &Episode3) -> Result<Env3, String> {
    let scn = episode_scenario(base, origin, sections, e)?;
    let model = scn.model().with_controller(Switch3(scn.controller));
    let data = SimData3::new(&model);
    Ok(Env3 { model, data, episode: *e })
}

impl Env3 {
    fn observe(&self, out: &mut [f32]) {
        let x = &self.data.state;
        let t = self.data.t(&self.model);
        let r = self.model.reference.sample(t);
        for (o, v) in out.iter_mut().zip(state3_vector(x)) {
            *o = v as f32;
        }
        for (i, s) in [&r.x, &r.y, &r.z, &r.yaw, &r.d_m, &r.d_l, &r.d_e].into_iter().enumerate() {
            out[25 + i] = s.value as f32;
        }
        out[32] = (self.model.plant_at(t).contact_state(x).force / F_SCALE) as f32;
        out[33] = if self.data.in_contact { 1.0 } else { 0.0 };
        out[34] = (t / self.model.duration) as f32;
    }

    /// `contact - gap - 0.1 tilt - 0.1 max(f_c - 5 N, 0)` (the planar Dock reward with the gap
    /// measured along the plane's normal and the tilt of z_b from z); -10 more on a stop.
    fn reward(&self) -> f64 {
        let x = &self.data.state;
        let c = self.model.plant_at(self.data.t(&self.model)).contact_state(x);
        let gap = (-c.penetration).clamp(0.0, 1.0);
        let contact = if self.data.in_contact { 1.0 } else { 0.0 };
        let r = contact - gap - 0.1 * tilt_of(x) - 0.1 * (c.force - DOCK_F_MAX).clamp(0.0, 20.0);
        let r = if r.is_finite() { r } else { -10.0 };
        if self.data.stop.is_some() {
            r + STOP_PENALTY
        } else {
            r
        }
    }

    fn advance(&mut self, u: Input3, mode: ActionMode, frame_skip: u32) {
        match mode {
            ActionMode::Raw => self.data.memory.command = Some(u),
            ActionMode::Residual => self.data.memory.residual = Some(u),
        }
        for _ in 0..frame_skip {
            if self.data.done {
                break;
            }
            // the null recorder never fails
            let _ = step(&self.model, &mut self.data, &mut NullRecorder);
        }
        // the zero-length closing sample at t = duration (the run's end) belongs to the step that
        // reached the duration, not to a further step of zero length
        if !self.data.done && self.data.n >= self.model.sim.steps {
            let _ = step(&self.model, &mut self.data, &mut NullRecorder);
        }
    }
}

fn params_of(params: &numpy::ndarray::ArrayView2<'_, f64>, seeds: &[u64], k: usize) -> Result<Episode3, String> {
    let e = Episode3 { wall_x: params[[k, 0]], wall_yaw: params[[k, 1]], stiffness: params[[k, 2]], seed: seeds[k] };
    if !(e.wall_x.is_finite() && e.wall_yaw.is_finite() && e.stiffness.is_finite()) {
        return Err(format!("episode parameters must be finite, got {e:?}"));
    }
    Ok(e)
}

/// N environments of the 3-D docking task.
#[pyclass(name = "EnvBatch3", module = "aeroarm._native")]
pub struct EnvBatch3 {
    base: toml::Table,
    origin: String,
    realism_sections: Vec<&'static str>,
    mode: ActionMode,
    frame_skip: u32,
    residual_scale: f64,
    limits: ActuatorLimits3,
    envs: Vec<Option<Env3>>,
}

impl EnvBatch3 {
    fn command(&self, a: &[f64]) -> Input3 {
        let mut u = [0.0; ACT3_DIM];
        for (i, u) in u.iter_mut().enumerate() {
            let r = self.limits.range(i);
            let a = a[i].clamp(-1.0, 1.0);
            let half = 0.5 * (r.hi - r.lo);
            *u = match self.mode {
                ActionMode::Raw => r.lo + (a + 1.0) * half,
                ActionMode::Residual => self.residual_scale * a * half,
            };
        }
        Input3::from_array(u)
    }
}

/// One environment's step result: reward, terminated, truncated, an episode error.
type Outcome = (f64, bool, bool, Option<String>);

#[pymethods]
impl EnvBatch3 {
    /// `num_envs` environments of `task` (`dock3d`) on the base 3-D scenario `text`.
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
        if task != "dock3d" {
            return Err(PyValueError::new_err(format!("task `{task}`: expected `dock3d`")));
        }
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
        if aeroarm_sim::scenario::Family::of_text(text).ok() != Some(aeroarm_sim::scenario::Family::Spatial) {
            return Err(PyValueError::new_err(
                "the 3-D task needs a 3-D base scenario (`[plant] model = \"full-3d\"`)".to_string(),
            ));
        }
        let scn = Scenario3::parse(text, origin, "env").map_err(|e| crate::errors::scenario_error(py, &e))?;
        let base: toml::Table = text.parse().map_err(|e: toml::de::Error| PyValueError::new_err(e.to_string()))?;
        let realism_sections = ["sensors", "disturbances"].into_iter().filter(|s| base.contains_key(*s)).collect();
        Ok(Self {
            base,
            origin: origin.to_string(),
            realism_sections,
            mode,
            frame_skip,
            residual_scale,
            limits: scn.actuator_limits,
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
        OBS3_DIM
    }

    /// Action size.
    #[getter]
    fn act_dim(&self) -> usize {
        ACT3_DIM
    }

    /// Start new episodes in environments `indices` with `params` rows `[wall_x, wall_yaw,
    /// stiffness]` and `seeds`; returns their observations `(len(indices), OBS3_DIM)` float32.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        indices: Vec<usize>,
        params: PyReadonlyArray2<'py, f64>,
        seeds: PyReadonlyArray1<'py, u64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let p = params.as_array();
        let seeds = seeds.as_slice()?;
        if p.shape() != [indices.len(), PARAMS3] || seeds.len() != indices.len() {
            return Err(PyValueError::new_err(format!(
                "reset: params must be ({0}, {PARAMS3}) and seeds ({0},), got {1:?} and ({2},)",
                indices.len(),
                p.shape(),
                seeds.len()
            )));
        }
        if let Some(i) = indices.iter().find(|&&i| i >= self.envs.len()) {
            return Err(PyValueError::new_err(format!("reset: environment {i} of {}", self.envs.len())));
        }
        let episodes: Vec<Episode3> = (0..indices.len())
            .map(|k| params_of(&p, seeds, k))
            .collect::<Result<_, _>>()
            .map_err(PyValueError::new_err)?;
        let (base, origin, sections) = (&self.base, self.origin.as_str(), self.realism_sections.as_slice());
        let made: Vec<Result<Env3, String>> = py.detach(|| {
            if episodes.len() >= PARALLEL_FROM {
                episodes.par_iter().map(|e| make_env(base, origin, sections, e)).collect()
            } else {
                episodes.iter().map(|e| make_env(base, origin, sections, e)).collect()
            }
        });
        let mut obs = vec![0f32; indices.len() * OBS3_DIM];
        for (k, (i, env)) in indices.iter().zip(made).enumerate() {
            let env = env.map_err(PyValueError::new_err)?;
            env.observe(&mut obs[k * OBS3_DIM..(k + 1) * OBS3_DIM]);
            self.envs[*i] = Some(env);
        }
        Ok(Array2::from_shape_vec((indices.len(), OBS3_DIM), obs).expect("shape").into_pyarray(py))
    }

    /// Step every environment with `actions` `(N, 7)` in [-1, 1] (clipped), except those with
    /// `reset_mask` set, which start a new episode with their row of `params` and `seeds`
    /// instead (reward 0, not terminated, not truncated). Returns `(obs (N, OBS3_DIM) float32,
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
        if a.shape() != [n, ACT3_DIM] {
            return Err(PyValueError::new_err(format!(
                "step: actions must have shape ({n}, {ACT3_DIM}), got {:?}",
                a.shape()
            )));
        }
        if mask.len() != n || p.shape() != [n, PARAMS3] || seeds.len() != n {
            return Err(PyValueError::new_err(format!(
                "step: reset_mask ({n},), params ({n}, {PARAMS3}) and seeds ({n},) expected, got ({},), {:?}, ({},)",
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
        let commands: Vec<Input3> = (0..n).map(|i| self.command(&a.row(i).to_vec())).collect();
        let (mode, skip) = (self.mode, self.frame_skip);
        let mut obs = vec![0f32; n * OBS3_DIM];
        let mut out: Vec<Outcome> = vec![(0.0, false, false, None); n];
        let (base, origin, sections) = (&self.base, self.origin.as_str(), self.realism_sections.as_slice());
        let work = |((slot, o), (res, (u, ep))): (
            (&mut Option<Env3>, &mut [f32]),
            (&mut Outcome, (&Input3, &Option<Episode3>)),
        )| {
            if let Some(e) = ep {
                match make_env(base, origin, sections, e) {
                    Ok(env) => {
                        env.observe(o);
                        *slot = Some(env);
                    }
                    Err(m) => res.3 = Some(m),
                }
                return;
            }
            if let Some(env) = slot {
                env.advance(*u, mode, skip);
                env.observe(o);
                let term = env.data.stop.is_some();
                *res = (env.reward(), term, env.data.done && !term, None);
            }
        };
        py.detach(|| {
            if n >= PARALLEL_FROM {
                let envs = self.envs.par_iter_mut().zip(obs.par_chunks_mut(OBS3_DIM));
                envs.zip(out.par_iter_mut().zip(commands.par_iter().zip(episodes.par_iter()))).for_each(work);
            } else {
                let envs = self.envs.iter_mut().zip(obs.chunks_mut(OBS3_DIM));
                envs.zip(out.iter_mut().zip(commands.iter().zip(episodes.iter()))).for_each(work);
            }
        });
        if let Some(m) = out.iter().find_map(|r| r.3.clone()) {
            return Err(PyValueError::new_err(m));
        }
        let rewards: Vec<f64> = out.iter().map(|r| r.0).collect();
        let term: Vec<bool> = out.iter().map(|r| r.1).collect();
        let trunc: Vec<bool> = out.iter().map(|r| r.2).collect();
        Ok((
            Array2::from_shape_vec((n, OBS3_DIM), obs).expect("shape").into_pyarray(py),
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, term),
            PyArray1::from_vec(py, trunc),
        ))
    }

    /// Per environment: `(t, f_c, in_contact, status, wall_x, wall_yaw, stiffness)` (status
    /// `running`, `ok`, `diverged`, `crashed`, `limit`; `unset` before the first reset).
    #[allow(clippy::type_complexity)]
    fn infos(&self) -> Vec<(f64, f64, bool, &'static str, f64, f64, f64)> {
        self.envs
            .iter()
            .map(|e| match e {
                None => (f64::NAN, f64::NAN, false, "unset", f64::NAN, f64::NAN, f64::NAN),
                Some(e) => {
                    let status = match (&e.data.stop, e.data.done) {
                        (Some(s), _) => s.kind.as_str(),
                        (None, true) => "ok",
                        (None, false) => "running",
                    };
                    let t = e.data.t(&e.model);
                    let ep = &e.episode;
                    (
                        t,
                        e.model.plant_at(t).contact_state(&e.data.state).force,
                        e.data.in_contact,
                        status,
                        ep.wall_x,
                        ep.wall_yaw,
                        ep.stiffness,
                    )
                }
            })
            .collect()
    }
}
