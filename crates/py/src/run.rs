//! `aeroarm.run`, `aeroarm.Simulator`, `aeroarm.check`: the runner, one control period at a time
//! or to the end, with the scenario's law, a Python law, or commands set from Python. Every
//! family goes through the same runner (`aeroarm_sim::runner::step` on its `Model`): a 3-D
//! scenario (`plant.model = "full-3d"`) with the 3-D column table (`aeroarm_io::COLUMNS3`) and
//! `Summary::new3`, a multirotor one (`"multirotor"`) with its table and summary
//! ([`crate::multirotor`]), exactly as `aeroarm run` does. `Run.save(dir, mcap=True)` writes
//! trajectory.mcap with the CLI's writer (`aeroarm_io::ros2`) for the families it has.

use crate::controller::{
    finite_values, four_finite, input3_of, input_of, n_finite, state3_vector, PyController, Switch, Switch3,
    SwitchMemory, SwitchMemory3, INPUT3_NAMES, STATE3_NAMES,
};
use crate::multirotor::{SwitchMemoryMr, SwitchMr, Table as TableMr};
use crate::scenario::{AnyScenario, PyScenario};
use aeroarm_core::contact::NormalForceLaw;
use aeroarm_core::control::Controller;
use aeroarm_core::family::Multirotor;
use aeroarm_core::planar::Input;
use aeroarm_core::spatial::Input3;
use aeroarm_io::{CsvRecorder, Summary, Tabled, COLUMNS, COLUMNS3};
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::multirotor::{MemoryRecorderMr, ModelMr, RowMr};
use aeroarm_sim::runner::{step, MemoryRecorder, Model, NullRecorder, Recorder, Row, RunError, RunReport, SimData};
use aeroarm_sim::spatial::{MemoryRecorder3, Model3, Row3, SimData3};
use numpy::{ndarray::Array2, IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyFileExistsError, PyNotADirectoryError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

fn run_error(e: RunError) -> PyErr {
    PyOSError::new_err(e.to_string())
}

/// The trajectory.csv column names of a planar run, in file order.
#[pyfunction]
pub fn column_names() -> Vec<&'static str> {
    COLUMNS.iter().map(|c| c.name).collect()
}

/// The trajectory.csv column names of a 3-D run, in file order (the contract's 43 first).
#[pyfunction]
pub fn column_names_3d() -> Vec<&'static str> {
    COLUMNS3.iter().map(|c| c.name).collect()
}

/// The names of the 25 numbers of a 3-D state as Python laws and `Simulator.state` give it.
#[pyfunction]
pub fn state3_names() -> Vec<&'static str> {
    STATE3_NAMES.to_vec()
}

/// Rows as a `(columns, rows)` float64 array, in the order of their column table.
fn rows_array<'py, R: Tabled>(py: Python<'py>, rows: &[R]) -> Bound<'py, PyArray2<f64>> {
    let (n, cols) = (rows.len(), R::COLUMNS);
    let mut flat = vec![0.0; cols.len() * n];
    for (j, r) in rows.iter().enumerate() {
        for (i, c) in cols.iter().enumerate() {
            flat[i * n + j] = (c.get)(r);
        }
    }
    Array2::from_shape_vec((cols.len(), n), flat).expect("shape matches").into_pyarray(py)
}

/// A run's rows, of any plant family.
enum Rows {
    Planar(Vec<Row>),
    Spatial(Vec<Row3>),
    Multirotor(Vec<RowMr>, TableMr),
}

/// A multirotor run's rows as a `(columns, rows)` float64 array, in its table's order.
fn rows_array_mr<'py>(py: Python<'py>, rows: &[RowMr], table: &TableMr) -> Bound<'py, PyArray2<f64>> {
    let (n, cols) = (rows.len(), table.len());
    let mut flat = vec![0.0; cols * n];
    for (j, r) in rows.iter().enumerate() {
        for (i, v) in table.values(r).into_iter().enumerate() {
            flat[i * n + j] = v;
        }
    }
    Array2::from_shape_vec((cols, n), flat).expect("shape matches").into_pyarray(py)
}

/// Write `rows` as `dir/trajectory.mcap` (and `metadata.yaml`) with `aeroarm run --mcap`'s
/// writer, laid out as `layout` says.
fn write_mcap<R: aeroarm_io::ros2::Ros2Family>(
    dir: &std::path::Path,
    rows: &[R],
    layout: R::Layout,
) -> std::io::Result<()> {
    let mut rec = aeroarm_io::ros2::McapRecorder::<R>::create(dir, layout)?;
    for r in rows {
        rec.record(r)?;
    }
    rec.finish().map(|_| ())
}

/// What trajectory.mcap's messages need besides the rows, as the CLI's: the arm's mount `[r, 0,
/// -h]` in the body (`base_link -> arm_mount`) of the planar and 3-D families, the multirotor's
/// tree (from its scenario).
enum McapLayout {
    Mount([f64; 3]),
    Multirotor(Box<aeroarm_sim::multirotor::ScenarioMr>),
}

/// The scenario's [`McapLayout`] and whether the file asks for trajectory.mcap (`[output] mcap`).
fn mcap_of(scn: &AnyScenario) -> (McapLayout, bool) {
    match scn {
        AnyScenario::Planar(s) => (McapLayout::Mount([s.plant.params.r, 0.0, 0.0 - s.plant.params.h]), s.output.mcap),
        AnyScenario::Spatial(s) => (McapLayout::Mount([s.params.r, 0.0, 0.0 - s.params.h]), s.output.mcap),
        AnyScenario::Multirotor(s) => (McapLayout::Multirotor(s.clone()), s.output.mcap),
    }
}

/// Write `rows` as `dir/trajectory.csv` (the CLI's writer: `.partial`, renamed when complete).
fn write_rows<R: Tabled>(dir: &std::path::Path, rows: &[R]) -> std::io::Result<()> {
    let mut rec = CsvRecorder::<R>::create_with_table(dir)?;
    for r in rows {
        rec.record(r)?;
    }
    rec.finish().map(|_| ())
}

/// A finished run: its rows (the trajectory.csv rows) and its summary.
#[pyclass(frozen, name = "RunResult", module = "aeroarm._native")]
pub struct RunResult {
    rows: Rows,
    summary: Summary,
    /// [`mcap_of`] the scenario.
    mcap: (McapLayout, bool),
}

#[pymethods]
impl RunResult {
    /// The columns as a `(n_columns, n_rows)` float64 array, in trajectory.csv order.
    fn array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        match &self.rows {
            Rows::Planar(r) => rows_array(py, r),
            Rows::Spatial(r) => rows_array(py, r),
            Rows::Multirotor(r, t) => rows_array_mr(py, r, t),
        }
    }
    /// The trajectory.csv column names of this run, in order (its family's table).
    fn column_names(&self) -> Vec<String> {
        match &self.rows {
            Rows::Planar(_) => column_names().into_iter().map(String::from).collect(),
            Rows::Spatial(_) => column_names_3d().into_iter().map(String::from).collect(),
            Rows::Multirotor(_, t) => t.names(),
        }
    }
    /// Whether it is a 3-D run.
    #[getter]
    fn is_3d(&self) -> bool {
        matches!(self.rows, Rows::Spatial(_))
    }
    /// The plant family: `"planar"`, `"3d"` or `"multirotor"`.
    #[getter]
    fn family(&self) -> &'static str {
        use aeroarm_core::family::{Family, Planar, Spatial};
        match self.rows {
            Rows::Planar(_) => Planar::NAME,
            Rows::Spatial(_) => Spatial::NAME,
            Rows::Multirotor(..) => Multirotor::NAME,
        }
    }
    /// summary.json's text.
    fn summary_json(&self) -> String {
        self.summary.to_json()
    }
    /// Number of rows.
    fn __len__(&self) -> usize {
        match &self.rows {
            Rows::Planar(r) => r.len(),
            Rows::Spatial(r) => r.len(),
            Rows::Multirotor(r, _) => r.len(),
        }
    }
    /// Write trajectory.csv and summary.json into `dir` as `aeroarm run --out dir` does: the
    /// same directory checks and marker (an earlier run there is replaced; files aeroarm did not
    /// write, or another kind of result, only with `force`), the same writers (each file under a
    /// `.partial` name, renamed when complete). `mcap` (None: as the scenario's `[output] mcap`
    /// says) also writes trajectory.mcap and metadata.yaml as `aeroarm run --mcap` does, before
    /// summary.json.
    #[pyo3(signature = (dir, force = false, mcap = None))]
    fn save(&self, py: Python<'_>, dir: PathBuf, force: bool, mcap: Option<bool>) -> PyResult<()> {
        use aeroarm_io::outdir::{prepare_dir, DirError, Kind};
        let with_mcap = mcap.unwrap_or(self.mcap.1);
        py.detach(|| prepare_dir(&dir, Kind::Run, force)).map_err(|e| match e {
            DirError::NotOurs(..) | DirError::OtherKind { .. } => PyFileExistsError::new_err(e.to_string()),
            DirError::NotADir(..) => PyNotADirectoryError::new_err(e.to_string()),
            DirError::Io(..) => PyOSError::new_err(e.to_string()),
        })?;
        py.detach(|| -> std::io::Result<()> {
            match &self.rows {
                Rows::Planar(r) => write_rows(&dir, r)?,
                Rows::Spatial(r) => write_rows(&dir, r)?,
                Rows::Multirotor(r, t) => t.write(&dir, r)?,
            }
            if with_mcap {
                use aeroarm_io::ros2::{Chain, Geometry, MultirotorLayout};
                match (&self.rows, &self.mcap.0) {
                    (Rows::Planar(r), McapLayout::Mount(m)) => write_mcap(&dir, r, Chain::new(Geometry { mount: *m }))?,
                    (Rows::Spatial(r), McapLayout::Mount(m)) => {
                        write_mcap(&dir, r, Chain::new(Geometry { mount: *m }))?
                    }
                    (Rows::Multirotor(r, _), McapLayout::Multirotor(s)) => {
                        write_mcap(&dir, r, MultirotorLayout::new(s))?
                    }
                    _ => unreachable!("the rows and the layout come from one scenario"),
                }
            }
            self.summary.write(&dir)
        })
        .map_err(|e| PyOSError::new_err(format!("writing results into {} failed: {e}", dir.display())))
    }
}

/// Run `model` to its end with its own law (the GIL released), or with the Python law `law` in
/// its place (an exception inside it, or Ctrl-C, stops the run and comes back), rows into `rec`.
fn run_with<F, C, L, R>(
    py: Python<'_>,
    model: Model<F, C, L>,
    law: Option<PyController>,
    rec: &mut R,
) -> PyResult<RunReport<F>>
where
    F: RunFamily,
    C: Controller<F>,
    L: NormalForceLaw,
    R: Recorder<F::Row> + Send,
    Model<F, C, L>: Sync,
    RunReport<F>: Send,
    PyController: Controller<F, Memory = ()>,
{
    let Some(law) = law else {
        return py.detach(|| aeroarm_sim::runner::run_model(&model, rec, &mut |_| {})).map_err(run_error);
    };
    let model = model.with_controller(law);
    let mut data = SimData::new(&model);
    if let Some(e) = model.controller.take_error() {
        return Err(e);
    }
    while !data.done {
        step(&model, &mut data, rec).map_err(run_error)?;
        if let Some(e) = model.controller.take_error() {
            return Err(e);
        }
        // a Ctrl-C in Python stops a long run
        py.check_signals()?;
    }
    Ok(data.report())
}

/// Run `scenario` to its end with its own law, or with `controller` (a Python object with
/// `update(t, state, reference)` or a callable), recording every output row. Planar and 3-D
/// scenarios alike (the 3-D law gets the 25-number state and returns 7 inputs).
#[pyfunction]
#[pyo3(signature = (scenario, controller = None))]
pub fn run(py: Python<'_>, scenario: &PyScenario, controller: Option<&Bound<'_, PyAny>>) -> PyResult<RunResult> {
    let started = Instant::now();
    let ctl = match controller {
        None => None,
        Some(obj) => {
            let ctl = PyController::new(obj)?;
            ctl.reset_object(py)?;
            Some(ctl)
        }
    };
    let python = ctl.is_some();
    let wall = || started.elapsed().as_secs_f64();
    let (rows, mut summary) = match &scenario.scn {
        AnyScenario::Planar(scn) => {
            let mut rec = MemoryRecorder::default();
            let report = run_with(py, scn.model(), ctl, &mut rec)?;
            (Rows::Planar(rec.rows), Summary::new(scn, &report, wall()))
        }
        AnyScenario::Spatial(scn) => {
            let mut rec = MemoryRecorder3::default();
            let report = run_with(py, scn.model(), ctl, &mut rec)?;
            (Rows::Spatial(rec.rows), Summary::new3(scn, &report, wall()))
        }
        AnyScenario::Multirotor(scn) => {
            let mut rec = MemoryRecorderMr::default();
            let report = run_with(py, scn.model(), ctl.map(|c| c.on_multirotor(scn)), &mut rec)?;
            (Rows::Multirotor(rec.rows, TableMr::of(scn)), crate::multirotor::summary(scn, &report, wall()))
        }
    };
    if python {
        summary.controller = "python".into();
    }
    Ok(RunResult { rows, summary, mcap: mcap_of(&scenario.scn) })
}

/// The design conditions of a scenario (`aeroarm check --json`'s content as data): the
/// conditions, the verdict and the notes, as JSON text.
#[pyfunction]
pub fn check(scenario: &PyScenario) -> PyResult<String> {
    let scn = match &scenario.scn {
        AnyScenario::Planar(s) => s,
        AnyScenario::Multirotor(s) => {
            // the one report of every family (`aeroarm check --json`'s keys: `outcome` is the
            // verdict, `exit_status` the CLI's, 1 when a condition fails), with the keys every
            // family's `check` gives here (`passes`, `verdict`)
            let r = aeroarm_sim::family_check::FamilyReport::of(&scenario.scn);
            let mut v = r.json(&s.name, &scenario.origin, if r.verdict.passes() { 0 } else { 1 });
            if let serde_json::Value::Object(map) = &mut v {
                map.insert("passes".into(), r.verdict.passes().into());
                map.insert(
                    "verdict".into(),
                    serde_json::to_value(&r.verdict).map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
                );
            }
            return serde_json::to_string(&v).map_err(|e| PyRuntimeError::new_err(e.to_string()));
        }
        AnyScenario::Spatial(s) => {
            let r = aeroarm_sim::spatial::check::CheckReport3::of(s);
            let attitude: Vec<serde_json::Value> = r
                .design
                .attitude
                .iter()
                .map(|a| {
                    serde_json::json!({
                        "axis": a.axis.name(),
                        "sampled_spectral_radius": a.sampled.spectral_radius,
                        "stable_at_rate": a.stable(),
                        "min_stable_rate_hz": a.sampled.min_rate,
                    })
                })
                .collect();
            let v = serde_json::json!({
                "scenario": s.name,
                "model": aeroarm_sim::spatial::MODEL_3D,
                "all_hold": r.design.all_hold(),
                "passes": r.verdict.passes(),
                "verdict": r.verdict,
                "conditions": r.conditions,
                "failed": r.failed().map(|c| c.id).collect::<Vec<_>>(),
                "notes": r.notes,
                "attitude_loop": attitude,
            });
            return serde_json::to_string(&v).map_err(|e| PyRuntimeError::new_err(e.to_string()));
        }
    };
    let r = aeroarm_sim::check::CheckReport::of(scn);
    let v = serde_json::json!({
        "scenario": scn.name,
        "all_hold": r.all_hold(),
        "passes": r.verdict.passes(),
        "verdict": r.verdict,
        "conditions": r.conditions,
        "failed": r.failed().map(|c| c.id).collect::<Vec<_>>(),
        "notes": r.notes.iter().map(ToString::to_string).collect::<Vec<_>>(),
        "attitude_loop": {
            "sampled_spectral_radius": r.attitude.spectral_radius,
            "stable_at_rate": r.attitude.stable(),
            "min_stable_rate_hz": r.attitude.min_rate,
        },
    });
    serde_json::to_string(&v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// A run of any plant family with the scenario's law behind a [`Switch`] / [`Switch3`] /
/// [`SwitchMr`].
enum Sim {
    Planar {
        model: Box<Model<aeroarm_core::family::Planar, Switch>>,
        data: Box<SimData<aeroarm_core::family::Planar, SwitchMemory>>,
        rows: MemoryRecorder,
    },
    Spatial {
        model: Box<Model3<Switch3>>,
        data: Box<SimData3<SwitchMemory3>>,
        rows: MemoryRecorder3,
    },
    Multirotor {
        model: Box<ModelMr<SwitchMr>>,
        data: Box<SimData<Multirotor, SwitchMemoryMr>>,
        rows: MemoryRecorderMr,
        table: TableMr,
        /// Rotors and actuated joints.
        shape: (usize, usize),
        /// The input names (the command's).
        inputs: Vec<String>,
    },
}

impl Sim {
    fn build(scenario: &PyScenario) -> Self {
        match &scenario.scn {
            AnyScenario::Planar(s) => {
                let model = s.model().with_controller(Switch(s.controller));
                let data = SimData::new(&model);
                Sim::Planar { model: Box::new(model), data: Box::new(data), rows: MemoryRecorder::default() }
            }
            AnyScenario::Spatial(s) => {
                let model = s.model().with_controller(Switch3(s.controller));
                let data = SimData3::new(&model);
                Sim::Spatial { model: Box::new(model), data: Box::new(data), rows: MemoryRecorder3::default() }
            }
            AnyScenario::Multirotor(s) => {
                let model = s.model().with_controller(SwitchMr(s.controller));
                let data = SimData::new(&model);
                let inputs = crate::multirotor::inputs(s).into_iter().map(|(n, _)| n).collect();
                Sim::Multirotor {
                    model: Box::new(model),
                    data: Box::new(data),
                    rows: MemoryRecorderMr::default(),
                    table: TableMr::of(s),
                    shape: (s.params.rotor_count, s.joints()),
                    inputs,
                }
            }
        }
    }
}

/// One run advanced a control period at a time (`aeroarm.Simulator`).
#[pyclass(name = "Simulator", module = "aeroarm._native")]
pub struct Simulator {
    scenario: PyScenario,
    sim: Sim,
    record: bool,
    started: Instant,
}

/// The scenario with `sensors.seed` and `disturbances.seed` set to `seed` where it has those
/// sections (as a sweep seeds its runs).
pub fn seeded(py: Python<'_>, scn: &PyScenario, seed: Option<u64>) -> PyResult<PyScenario> {
    let Some(seed) = seed else { return Ok(scn.clone()) };
    let table = scn.table()?;
    let mut values = Vec::new();
    for section in ["sensors", "disturbances"] {
        if table.contains_key(section) {
            values.push((format!("{section}.seed"), toml::Value::Integer((seed >> 1) as i64)));
        }
    }
    if values.is_empty() {
        return Ok(scn.clone());
    }
    scn.with_toml_values(py, &values)
}

/// `status` of a run: `running`, or summary.json's status.
fn status_of(stop: &Option<aeroarm_sim::runner::Stop>, done: bool) -> &'static str {
    match (stop, done) {
        (Some(s), _) => s.kind.as_str(),
        (None, true) => "ok",
        (None, false) => "running",
    }
}

#[pymethods]
impl Simulator {
    #[new]
    #[pyo3(signature = (scenario, record = false))]
    fn new(scenario: &PyScenario, record: bool) -> Self {
        Self { scenario: scenario.clone(), sim: Sim::build(scenario), record, started: Instant::now() }
    }

    /// Start the run again; `seed` reseeds the sensors and disturbances (when the scenario has
    /// them).
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, py: Python<'_>, seed: Option<u64>) -> PyResult<()> {
        let scn = seeded(py, &self.scenario, seed)?;
        self.sim = Sim::build(&scn);
        self.started = Instant::now();
        Ok(())
    }

    /// Advance one control period with the command `u` (planar `[T, F, f_m, f_e]`, 3-D `[T, F_x,
    /// F_y, tau_z, f_m, f_l, f_e]`, multirotor `[T_1 .. T_r, tau_<joint>...]`: the scenario's
    /// `input_names`; held, clamped to the actuator ranges), or with the scenario's own law when
    /// `u` is None. Returns whether the run is over.
    #[pyo3(signature = (u = None))]
    fn step(&mut self, u: Option<&Bound<'_, PyAny>>) -> PyResult<bool> {
        let u = u.filter(|v| !v.is_none());
        let record = self.record;
        match &mut self.sim {
            Sim::Planar { model, data, rows } => {
                let command: Option<Input> = u.map(|v| four_finite(v, "u").map(input_of)).transpose()?;
                if data.done {
                    return Ok(true);
                }
                data.memory.command = command;
                let rec: &mut dyn Recorder = if record { rows } else { &mut NullRecorder };
                step(model, data, rec).map_err(run_error)?;
                Ok(data.done)
            }
            Sim::Spatial { model, data, rows } => {
                let command: Option<Input3> = u.map(|v| n_finite(v, "u", &INPUT3_NAMES).map(input3_of)).transpose()?;
                if data.done {
                    return Ok(true);
                }
                data.memory.command = command;
                let rec: &mut dyn Recorder<Row3> = if record { rows } else { &mut NullRecorder };
                step(model, data, rec).map_err(run_error)?;
                Ok(data.done)
            }
            Sim::Multirotor { model, data, rows, shape, inputs, .. } => {
                let command = match u {
                    Some(v) => Some(crate::multirotor::input_of(&finite_values(v, "u", inputs)?, shape.0)),
                    None => None,
                };
                if data.done {
                    return Ok(true);
                }
                data.memory.command = command;
                let rec: &mut dyn Recorder<RowMr> = if record { rows } else { &mut NullRecorder };
                step(model, data, rec).map_err(run_error)?;
                Ok(data.done)
            }
        }
    }

    /// The plant family: `"planar"`, `"3d"` or `"multirotor"`.
    #[getter]
    fn family(&self) -> &'static str {
        self.scenario.family_name()
    }

    /// Whether it runs a 3-D scenario.
    #[getter]
    fn is_3d(&self) -> bool {
        matches!(self.sim, Sim::Spatial { .. })
    }
    /// Simulated time [s].
    #[getter]
    fn t(&self) -> f64 {
        match &self.sim {
            Sim::Planar { model, data, .. } => data.t(model),
            Sim::Spatial { model, data, .. } => data.t(model),
            Sim::Multirotor { model, data, .. } => data.t(model),
        }
    }
    /// The true state: planar `[q, q_dot]` (10 numbers); 3-D the 25 numbers `[q (9), q_dot (9),
    /// omega (3), quaternion w x y z (4)]` (`aeroarm.STATE3_NAMES`); multirotor the scenario's
    /// `state_names`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match &self.sim {
            Sim::Planar { data, .. } => PyArray1::from_slice(py, data.state.as_slice()),
            Sim::Spatial { data, .. } => PyArray1::from_slice(py, &state3_vector(&data.state)),
            Sim::Multirotor { data, shape, .. } => {
                PyArray1::from_vec(py, crate::multirotor::state_vector(&data.state, shape.1))
            }
        }
    }
    /// The integrated state: planar the same 10 numbers as `state`; 3-D the 19 numbers `[p (3),
    /// quaternion w x y z (4, as integrated: not renormalized), d_m d_l d_e (3), p_dot inertial
    /// (3), omega body (3), joint rates (3)]`; multirotor the 37 numbers `[p (3), quaternion w x
    /// y z (4, as integrated), q_1 .. q_8, p_dot (3), omega (3), qd_1 .. qd_8, T_1 .. T_8 (the
    /// motor lags' thrusts)]` (joints and rotors the scenario does not have stay 0).
    #[getter]
    fn plant_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match &self.sim {
            Sim::Planar { data, .. } => PyArray1::from_slice(py, data.state.as_slice()),
            Sim::Spatial { data, .. } => PyArray1::from_slice(py, data.state.as_slice()),
            Sim::Multirotor { data, .. } => PyArray1::from_slice(py, data.state.as_slice()),
        }
    }
    /// The state as measured at the latest control sample (the layout of `state`).
    #[getter]
    fn measured<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match &self.sim {
            Sim::Planar { data, .. } => PyArray1::from_slice(py, data.measured.state.as_slice()),
            Sim::Spatial { data, .. } => PyArray1::from_slice(py, &state3_vector(&data.measured.state)),
            Sim::Multirotor { data, shape, .. } => {
                PyArray1::from_vec(py, crate::multirotor::state_vector(&data.measured.state, shape.1))
            }
        }
    }
    /// The force sensor's contact-force reading at the latest control sample [N].
    #[getter]
    fn measured_contact_force(&self) -> f64 {
        match &self.sim {
            Sim::Planar { data, .. } => data.measured.contact_force,
            Sim::Spatial { data, .. } => data.measured.contact_force,
            Sim::Multirotor { data, .. } => data.measured.contact_force,
        }
    }
    /// The input applied: planar `[T, F, f_m, f_e]`, 3-D `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`,
    /// multirotor `[T_1 .. T_r, tau_<joint>...]` (the commands, clamped; the thrusts acting
    /// through a motor lag are trajectory.csv's `thrust_<i>`).
    #[getter]
    fn applied<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match &self.sim {
            Sim::Planar { data, .. } => {
                let a = data.applied;
                PyArray1::from_slice(py, &[a.thrust, a.flap, a.f_m, a.f_e])
            }
            Sim::Spatial { data, .. } => PyArray1::from_slice(py, &data.applied.to_array()),
            Sim::Multirotor { data, shape, .. } => {
                PyArray1::from_vec(py, crate::multirotor::input_values(&data.applied, shape.0, shape.1))
            }
        }
    }
    /// Whether the end effector is on the wall.
    #[getter]
    fn in_contact(&self) -> bool {
        match &self.sim {
            Sim::Planar { data, .. } => data.in_contact,
            Sim::Spatial { data, .. } => data.in_contact,
            Sim::Multirotor { data, .. } => data.in_contact,
        }
    }
    /// The contact force f_c [N] (3-D: the normal force's magnitude, along the wall normal).
    #[getter]
    fn contact_force(&self) -> f64 {
        match &self.sim {
            Sim::Planar { model, data, .. } => model.plant.contact_state(&data.state).force,
            Sim::Spatial { model, data, .. } => model.plant_at(data.t(model)).contact_state(&data.state).force,
            Sim::Multirotor { model, data, .. } => model.plant_at(data.t(model)).contact_state(&data.state).force,
        }
    }
    /// Whether the run is over.
    #[getter]
    fn done(&self) -> bool {
        match &self.sim {
            Sim::Planar { data, .. } => data.done,
            Sim::Spatial { data, .. } => data.done,
            Sim::Multirotor { data, .. } => data.done,
        }
    }
    /// `running`, or summary.json's status (`ok`, `diverged`, `crashed`, `limit`).
    #[getter]
    fn status(&self) -> &'static str {
        match &self.sim {
            Sim::Planar { data, .. } => status_of(&data.stop, data.done),
            Sim::Spatial { data, .. } => status_of(&data.stop, data.done),
            Sim::Multirotor { data, .. } => status_of(&data.stop, data.done),
        }
    }
    /// The summary.json content of the run so far (complete once done), as JSON text.
    fn summary_json(&self) -> String {
        let wall = self.started.elapsed().as_secs_f64();
        match (&self.sim, &self.scenario.scn) {
            (Sim::Planar { data, .. }, AnyScenario::Planar(s)) => Summary::new(s, &data.report(), wall).to_json(),
            (Sim::Spatial { data, .. }, AnyScenario::Spatial(s)) => Summary::new3(s, &data.report(), wall).to_json(),
            (Sim::Multirotor { data, .. }, AnyScenario::Multirotor(s)) => {
                crate::multirotor::summary(s, &data.report(), wall).to_json()
            }
            _ => unreachable!("a Simulator's run is built from its scenario"),
        }
    }
    /// The trajectory.csv column names of this run's rows, in order.
    fn column_names(&self) -> Vec<String> {
        match &self.sim {
            Sim::Planar { .. } => column_names().into_iter().map(String::from).collect(),
            Sim::Spatial { .. } => column_names_3d().into_iter().map(String::from).collect(),
            Sim::Multirotor { table, .. } => table.names(),
        }
    }
    /// The rows recorded so far (with `record=True`) as a `(n_columns, n_rows)` array.
    fn array<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !self.record {
            return Err(PyValueError::new_err("this Simulator does not record rows: make it with record=True"));
        }
        Ok(match &self.sim {
            Sim::Planar { rows, .. } => rows_array(py, &rows.rows),
            Sim::Spatial { rows, .. } => rows_array(py, &rows.rows),
            Sim::Multirotor { rows, table, .. } => rows_array_mr(py, &rows.rows, table),
        })
    }
}
