//! `aeroarm.run`, `aeroarm.Simulator`, `aeroarm.check`: the runner, one control period at a time
//! or to the end, with the scenario's law, a Python law, or commands set from Python.

use crate::controller::{four_finite, input_of, PyController, Switch, SwitchMemory};
use crate::scenario::PyScenario;
use aeroarm_core::Input;
use aeroarm_io::{CsvRecorder, Summary, COLUMNS};
use aeroarm_sim::runner::{step, MemoryRecorder, Model, NullRecorder, Recorder, Row, RunError, SimData};
use numpy::{ndarray::Array2, IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyFileExistsError, PyNotADirectoryError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

fn run_error(e: RunError) -> PyErr {
    PyOSError::new_err(e.to_string())
}

/// The trajectory.csv column names, in file order.
#[pyfunction]
pub fn column_names() -> Vec<&'static str> {
    COLUMNS.iter().map(|c| c.name).collect()
}

/// Rows as a `(columns, rows)` float64 array, in `COLUMNS` order.
fn rows_array<'py>(py: Python<'py>, rows: &[Row]) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let mut flat = vec![0.0; COLUMNS.len() * n];
    for (j, r) in rows.iter().enumerate() {
        for (i, c) in COLUMNS.iter().enumerate() {
            flat[i * n + j] = (c.get)(r);
        }
    }
    Array2::from_shape_vec((COLUMNS.len(), n), flat).expect("shape matches").into_pyarray(py)
}

/// A finished run: its rows (the trajectory.csv rows) and its summary.
#[pyclass(frozen, name = "RunResult", module = "aeroarm._native")]
pub struct RunResult {
    rows: Vec<Row>,
    summary: Summary,
}

#[pymethods]
impl RunResult {
    /// The columns as a `(n_columns, n_rows)` float64 array, in trajectory.csv order.
    fn array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_array(py, &self.rows)
    }
    /// summary.json's text.
    fn summary_json(&self) -> String {
        self.summary.to_json()
    }
    /// Number of rows.
    fn __len__(&self) -> usize {
        self.rows.len()
    }
    /// Write trajectory.csv and summary.json into `dir` as `aeroarm run --out dir` does: the
    /// same directory checks and marker (an earlier run there is replaced; files aeroarm did not
    /// write, or another kind of result, only with `force`), the same writers (each file under a
    /// `.partial` name, renamed when complete).
    #[pyo3(signature = (dir, force = false))]
    fn save(&self, py: Python<'_>, dir: PathBuf, force: bool) -> PyResult<()> {
        use aeroarm_io::outdir::{prepare_dir, DirError, Kind};
        py.detach(|| prepare_dir(&dir, Kind::Run, force)).map_err(|e| match e {
            DirError::NotOurs(..) | DirError::OtherKind { .. } => PyFileExistsError::new_err(e.to_string()),
            DirError::NotADir(..) => PyNotADirectoryError::new_err(e.to_string()),
            DirError::Io(..) => PyOSError::new_err(e.to_string()),
        })?;
        py.detach(|| -> std::io::Result<()> {
            let mut rec = CsvRecorder::create(&dir)?;
            for r in &self.rows {
                rec.record(r)?;
            }
            rec.finish()?;
            self.summary.write(&dir)
        })
        .map_err(|e| PyOSError::new_err(format!("writing results into {} failed: {e}", dir.display())))
    }
}

/// Run `scenario` to its end with its own law, or with `controller` (a Python object with
/// `update(t, state, reference)` or a callable), recording every output row.
#[pyfunction]
#[pyo3(signature = (scenario, controller = None))]
pub fn run(py: Python<'_>, scenario: &PyScenario, controller: Option<&Bound<'_, PyAny>>) -> PyResult<RunResult> {
    let scn = &scenario.scn;
    let mut rec = MemoryRecorder::default();
    let started = Instant::now();
    let (report, python) = match controller {
        None => {
            let model = scn.model();
            let report =
                py.detach(|| aeroarm_sim::runner::run_model(&model, &mut rec, &mut |_| {})).map_err(run_error)?;
            (report, false)
        }
        Some(obj) => {
            let ctl = PyController::new(obj)?;
            ctl.reset_object(py)?;
            let model = scn.model().with_controller(ctl);
            let mut data = SimData::new(&model);
            if let Some(e) = model.controller.take_error() {
                return Err(e);
            }
            while !data.done {
                step(&model, &mut data, &mut rec).map_err(run_error)?;
                if let Some(e) = model.controller.take_error() {
                    return Err(e);
                }
                // a Ctrl-C in Python stops a long run
                py.check_signals()?;
            }
            (data.report(), true)
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let mut summary = Summary::new(scn, &report, wall);
    if python {
        summary.controller = "python".into();
    }
    Ok(RunResult { rows: rec.rows, summary })
}

/// The design conditions of a scenario (`aeroarm check --json`'s content as data): the
/// conditions, the verdict and the notes, as JSON text.
#[pyfunction]
pub fn check(scenario: &PyScenario) -> PyResult<String> {
    let r = aeroarm_sim::check::CheckReport::of(&scenario.scn);
    let v = serde_json::json!({
        "scenario": scenario.scn.name,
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

/// One run advanced a control period at a time (`aeroarm.Simulator`).
#[pyclass(name = "Simulator", module = "aeroarm._native")]
pub struct Simulator {
    scenario: PyScenario,
    model: Model<Switch>,
    data: SimData<SwitchMemory>,
    record: bool,
    rows: MemoryRecorder,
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

impl Simulator {
    fn build(scenario: &PyScenario) -> (Model<Switch>, SimData<SwitchMemory>) {
        let m = scenario.scn.model();
        let model = m.with_controller(Switch(scenario.scn.controller));
        let data = SimData::new(&model);
        (model, data)
    }
}

#[pymethods]
impl Simulator {
    #[new]
    #[pyo3(signature = (scenario, record = false))]
    fn new(scenario: &PyScenario, record: bool) -> Self {
        let (model, data) = Self::build(scenario);
        Self {
            scenario: scenario.clone(),
            model,
            data,
            record,
            rows: MemoryRecorder::default(),
            started: Instant::now(),
        }
    }

    /// Start the run again; `seed` reseeds the sensors and disturbances (when the scenario has
    /// them).
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, py: Python<'_>, seed: Option<u64>) -> PyResult<()> {
        let scn = seeded(py, &self.scenario, seed)?;
        let (model, data) = Self::build(&scn);
        self.model = model;
        self.data = data;
        self.rows.rows.clear();
        self.started = Instant::now();
        Ok(())
    }

    /// Advance one control period with the command `u = [T, F, f_m, f_e]` (held, clamped to the
    /// actuator ranges), or with the scenario's own law when `u` is None. Returns whether the run
    /// is over.
    #[pyo3(signature = (u = None))]
    fn step(&mut self, u: Option<&Bound<'_, PyAny>>) -> PyResult<bool> {
        let command: Option<Input> = match u {
            None => None,
            Some(v) if v.is_none() => None,
            Some(v) => Some(input_of(four_finite(v, "u")?)),
        };
        if self.data.done {
            return Ok(true);
        }
        self.data.memory.command = command;
        let rec: &mut dyn Recorder = if self.record { &mut self.rows } else { &mut NullRecorder };
        step(&self.model, &mut self.data, rec).map_err(run_error)?;
        Ok(self.data.done)
    }

    /// Simulated time [s].
    #[getter]
    fn t(&self) -> f64 {
        self.data.t(&self.model)
    }
    /// The true state `[q, q_dot]` (10 numbers).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.data.state.as_slice())
    }
    /// The state as measured at the latest control sample.
    #[getter]
    fn measured<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.data.measured.state.as_slice())
    }
    /// The force sensor's contact-force reading at the latest control sample [N].
    #[getter]
    fn measured_contact_force(&self) -> f64 {
        self.data.measured.contact_force
    }
    /// The input applied `[T, F, f_m, f_e]`.
    #[getter]
    fn applied<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let a = self.data.applied;
        PyArray1::from_slice(py, &[a.thrust, a.flap, a.f_m, a.f_e])
    }
    /// Whether the end effector is on the wall.
    #[getter]
    fn in_contact(&self) -> bool {
        self.data.in_contact
    }
    /// The contact force f_c [N].
    #[getter]
    fn contact_force(&self) -> f64 {
        self.model.plant.contact_state(&self.data.state).force
    }
    /// Whether the run is over.
    #[getter]
    fn done(&self) -> bool {
        self.data.done
    }
    /// `running`, or summary.json's status (`ok`, `diverged`, `crashed`, `limit`).
    #[getter]
    fn status(&self) -> &'static str {
        match (&self.data.stop, self.data.done) {
            (Some(s), _) => s.kind.as_str(),
            (None, true) => "ok",
            (None, false) => "running",
        }
    }
    /// The summary.json content of the run so far (complete once done), as JSON text.
    fn summary_json(&self) -> String {
        let wall = self.started.elapsed().as_secs_f64();
        Summary::new(&self.scenario.scn, &self.data.report(), wall).to_json()
    }
    /// The rows recorded so far (with `record=True`) as a `(n_columns, n_rows)` array.
    fn array<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !self.record {
            return Err(PyValueError::new_err("this Simulator does not record rows: make it with record=True"));
        }
        Ok(rows_array(py, &self.rows.rows))
    }
}
