//! `aeroarm.Scenario`: a parsed, validated scenario of either plant family and the TOML text it
//! came from (so that `with_values` can set dotted keys as sweeps do and parse again).
//!
//! Which loader parses the text is its `[plant] model`, as `aeroarm run` decides
//! ([`aeroarm_sim::AnyScenario`], the one registry of families): `"full-3d"` is the 3-D vehicle
//! ([`aeroarm_sim::spatial::Scenario3`]), `"multirotor"` the multirotor with an arm from URDF
//! ([`aeroarm_sim::multirotor::ScenarioMr`]; its `plant.urdf` is found from the scenario's
//! origin, the file's directory), `"full"`, `"reduced"` or nothing the planar one.

use crate::errors::{scenario_error, scenario_error_in};
use aeroarm_sim::scenario::{set_dotted, ScenarioError};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::Path;

// The names of the 25 numbers of `crate::controller::state3_vector`, in order: the io crate's,
// derived from the 3-D column table. (A plain comment: rustdoc 1.95 crashes on a doc link on
// this re-export.)
pub use aeroarm_io::columns3::STATE3_NAMES;

pub use aeroarm_sim::AnyScenario;

/// A validated scenario. Build it with `Scenario.load(path)` or `Scenario.from_toml(text)`.
#[pyclass(frozen, name = "Scenario", module = "aeroarm._native")]
#[derive(Clone)]
pub struct PyScenario {
    /// The validated scenario.
    pub scn: AnyScenario,
    /// The TOML text it was parsed from.
    pub text: String,
    /// Where it came from (file path or `<string>`), as errors name it.
    pub origin: String,
    /// The name used when the text sets none.
    pub default_name: String,
}

impl PyScenario {
    /// Parse and validate `text` (errors as `aeroarm.ScenarioError`).
    pub fn parse(py: Python<'_>, text: String, origin: String, default_name: String) -> PyResult<Self> {
        match AnyScenario::parse(&text, &origin, &default_name) {
            Ok(scn) => Ok(Self { scn, text, origin, default_name }),
            Err(e) => Err(scenario_error_in(py, &e, Some(&text))),
        }
    }

    /// Whether it is a 3-D scenario.
    pub fn is_3d(&self) -> bool {
        matches!(self.scn, AnyScenario::Spatial(_))
    }

    /// The plant family's name (`Family::NAME`: `"planar"`, `"3d"`, `"multirotor"`).
    pub fn family_name(&self) -> &'static str {
        use aeroarm_core::family::{Family, Multirotor, Planar, Spatial};
        match self.scn {
            AnyScenario::Planar(_) => Planar::NAME,
            AnyScenario::Spatial(_) => Spatial::NAME,
            AnyScenario::Multirotor(_) => Multirotor::NAME,
        }
    }

    /// The timing of the run.
    pub fn sim(&self) -> &aeroarm_sim::scenario::SimConfig {
        self.scn.sim()
    }

    /// The scenario's TOML table.
    pub fn table(&self) -> PyResult<toml::Table> {
        self.text.parse::<toml::Table>().map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The same scenario with dotted `values` set (as a sweep sets them), validated.
    pub fn with_toml_values(&self, py: Python<'_>, values: &[(String, toml::Value)]) -> PyResult<Self> {
        let mut table = self.table()?;
        let origin = format!("{} (with_values)", self.origin);
        for (k, v) in values {
            if let Err(message) = set_dotted(&mut table, k, v.clone()) {
                return Err(scenario_error(
                    py,
                    &ScenarioError::Parse { path: origin, message: format!("{k}: {message}") },
                ));
            }
        }
        let text = toml::to_string(&table).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Self::parse(py, text, origin, self.default_name.clone())
    }
}

/// A Python value as a TOML value (bool, int, float, str, lists and dicts of them).
pub fn to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| PyValueError::new_err(format!("{key}: the integer {v} does not fit in 64 bits")));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            out.push(to_toml(&format!("{key}[{i}]"), &x?)?);
        }
        return Ok(toml::Value::Array(out));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| PyTypeError::new_err(format!("{key}: table keys must be str")))?;
            let sub = to_toml(&format!("{key}.{k}"), &x)?;
            t.insert(k, sub);
        }
        return Ok(toml::Value::Table(t));
    }
    // numpy scalars and other numbers: an integer if it has __index__, else a float
    if v.hasattr("__index__")? {
        if let Ok(i) = v.call_method0("__index__").and_then(|i| i.extract::<i64>()) {
            return Ok(toml::Value::Integer(i));
        }
    }
    if v.hasattr("__float__")? {
        if let Ok(f) = v.call_method0("__float__").and_then(|f| f.extract::<f64>()) {
            return Ok(toml::Value::Float(f));
        }
    }
    if v.hasattr("tolist")? {
        return to_toml(key, &v.call_method0("tolist")?);
    }
    Err(PyTypeError::new_err(format!(
        "{key}: a value of type {} cannot be a scenario value (use bool, int, float, str, or lists of them)",
        v.get_type().name()?
    )))
}

#[pymethods]
impl PyScenario {
    /// Read, parse and validate a scenario file.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let origin = path.display().to_string();
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(source) => return Err(scenario_error(py, &ScenarioError::Io { path: origin, source })),
        };
        let stem = Path::new(&path).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Self::parse(py, text, origin, stem)
    }

    /// Parse and validate scenario text; `name` is used when the text sets none.
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario".to_string(), origin = "<string>".to_string()))]
    fn from_toml(py: Python<'_>, text: String, name: String, origin: String) -> PyResult<Self> {
        Self::parse(py, text, origin, name)
    }

    /// A new scenario with the dotted keys of `values` set (`{"contact.stiffness": 3e3}`), validated.
    fn with_values(&self, py: Python<'_>, values: &Bound<'_, PyAny>) -> PyResult<Self> {
        let d = values.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err("with_values takes a dict of dotted keys to values, e.g. {\"contact.stiffness\": 3e3}")
        })?;
        let mut pairs = Vec::new();
        for (k, v) in d.iter() {
            let k: String =
                k.extract().map_err(|_| PyTypeError::new_err("with_values: keys must be str (dotted keys)"))?;
            if k.is_empty() || k.split('.').any(str::is_empty) {
                return Err(PyValueError::new_err(format!(
                    "with_values: `{k}` is not a dotted key like `contact.stiffness`"
                )));
            }
            let value = to_toml(&k, &v)?;
            pairs.push((k, value));
        }
        self.with_toml_values(py, &pairs)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        match &self.scn {
            AnyScenario::Planar(s) => s.name.clone(),
            AnyScenario::Spatial(s) => s.name.clone(),
            AnyScenario::Multirotor(s) => s.name.clone(),
        }
    }
    /// Duration [s].
    #[getter]
    fn duration(&self) -> f64 {
        match &self.scn {
            AnyScenario::Planar(s) => s.duration,
            AnyScenario::Spatial(s) => s.duration,
            AnyScenario::Multirotor(s) => s.duration,
        }
    }
    /// Controller rate [Hz].
    #[getter]
    fn rate(&self) -> f64 {
        match &self.scn {
            AnyScenario::Planar(s) => s.rate,
            AnyScenario::Spatial(s) => s.rate,
            AnyScenario::Multirotor(s) => s.rate,
        }
    }
    /// Integration step [s].
    #[getter]
    fn step(&self) -> f64 {
        self.sim().step
    }
    /// Output rate [Hz].
    #[getter]
    fn output_rate(&self) -> f64 {
        self.sim().output_rate
    }
    /// `controller.kind`.
    #[getter]
    fn controller_kind(&self) -> &'static str {
        self.scn.controller_kind()
    }
    /// `plant.model`: `"full"`, `"reduced"` (planar), `"full-3d"` or `"multirotor"`.
    #[getter]
    fn model(&self) -> &'static str {
        self.scn.model()
    }
    /// Whether it is a 3-D scenario (`plant.model = "full-3d"`).
    #[getter(is_3d)]
    fn is_3d_py(&self) -> bool {
        self.is_3d()
    }
    /// The actuator ranges as `(lo, hi)` pairs: planar `{"thrust", "flap", "f_m", "f_e"}` [N];
    /// 3-D `{"thrust", "flap" (F_x and F_y each), "yaw_torque" [N m], "f_m", "f_l", "f_e"}`;
    /// multirotor by input name (`input_names`: `T_<i>` [N], `tau_<joint>` [N m or N]).
    #[getter]
    fn actuators<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match &self.scn {
            AnyScenario::Planar(s) => {
                let l = &s.controller.limits;
                for (k, r) in [("thrust", l.thrust), ("flap", l.flap), ("f_m", l.f_m), ("f_e", l.f_e)] {
                    d.set_item(k, (r.lo, r.hi))?;
                }
            }
            AnyScenario::Spatial(s) => {
                let l = &s.actuator_limits;
                for (k, r) in [
                    ("thrust", l.thrust),
                    ("flap", l.flap),
                    ("yaw_torque", l.yaw_torque),
                    ("f_m", l.f_m),
                    ("f_l", l.f_l),
                    ("f_e", l.f_e),
                ] {
                    d.set_item(k, (r.lo, r.hi))?;
                }
            }
            AnyScenario::Multirotor(s) => {
                for (name, i) in crate::multirotor::inputs(s) {
                    let r = s.limits.ranges[i];
                    d.set_item(name, (r.lo, r.hi))?;
                }
            }
        }
        Ok(d)
    }
    /// The planar wall's x position [m] (None without a wall, and for a 3-D scenario: see `wall`).
    #[getter]
    fn wall_x(&self) -> Option<f64> {
        match &self.scn {
            AnyScenario::Planar(s) => s.contact.wall_x(),
            AnyScenario::Spatial(_) | AnyScenario::Multirotor(_) => None,
        }
    }
    /// A 3-D scenario's wall plane at t = 0 as `{"point": [x, y, z] [m], "normal": unit normal
    /// into the free side, "moving": bool}` (None without a wall, and for a planar scenario: see
    /// `wall_x`).
    #[getter]
    fn wall<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let (wall, moving) = match &self.scn {
            AnyScenario::Spatial(s) => (&s.wall, s.contact.wall_motion().is_some()),
            AnyScenario::Multirotor(s) => (&s.wall, s.contact.wall_motion().is_some()),
            AnyScenario::Planar(_) => return Ok(None),
        };
        if !wall.exists() {
            return Ok(None);
        }
        let d = PyDict::new(py);
        d.set_item("point", wall.point.as_slice().to_vec())?;
        d.set_item("normal", wall.normal.as_slice().to_vec())?;
        d.set_item("moving", moving)?;
        Ok(Some(d))
    }
    /// The names of the numbers of a state as `Simulator.state` gives it and a Python law gets
    /// it: planar the 10 of `[q, q_dot]`, 3-D the 25 of `aeroarm.STATE3_NAMES`, multirotor
    /// `[x, y, z, roll, pitch, yaw, q_<joint>..., x_dot, y_dot, z_dot, omega_x, omega_y, omega_z,
    /// qd_<joint>..., qw, qx, qy, qz]` (joints by URDF name).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        use aeroarm_core::family::{Family, Planar};
        match &self.scn {
            AnyScenario::Planar(_) => Planar::STATE_NAMES.iter().map(|s| s.to_string()).collect(),
            AnyScenario::Spatial(_) => STATE3_NAMES.iter().map(|s| s.to_string()).collect(),
            AnyScenario::Multirotor(s) => crate::multirotor::state_names(&s.urdf.joint_names),
        }
    }
    /// The names of the inputs `u` (`Simulator.step(u)`, a Python law's return value): planar
    /// `[T, F, f_m, f_e]`, 3-D `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`, multirotor `[T_1 .. T_r,
    /// tau_<joint>...]` (rotors in `[[rotors]]` order, joints by URDF name).
    #[getter]
    fn input_names(&self) -> Vec<String> {
        use aeroarm_core::family::{Family, Planar, Spatial};
        match &self.scn {
            AnyScenario::Planar(_) => Planar::INPUT_NAMES.iter().map(|s| s.to_string()).collect(),
            AnyScenario::Spatial(_) => Spatial::INPUT_NAMES.iter().map(|s| s.to_string()).collect(),
            AnyScenario::Multirotor(s) => crate::multirotor::inputs(s).into_iter().map(|(n, _)| n).collect(),
        }
    }
    /// The plant family: `"planar"`, `"3d"` or `"multirotor"`.
    #[getter]
    fn family(&self) -> &'static str {
        self.family_name()
    }
    /// Initial state `[q, q_dot]` as written: 10 numbers (planar `q = [x, y, theta, d_m, d_e]`)
    /// or 18 (3-D `q = [x, y, z, roll, pitch, yaw, d_m, d_l, d_e]`, `q_dot` their time
    /// derivatives, Euler rates); multirotor the state of `state_names`.
    #[getter]
    fn initial(&self) -> Vec<f64> {
        match &self.scn {
            AnyScenario::Planar(s) => s.initial.iter().copied().collect(),
            AnyScenario::Spatial(s) => s.initial_q.0.iter().chain(s.initial_q.1.iter()).copied().collect(),
            AnyScenario::Multirotor(s) => crate::multirotor::state_vector(&s.initial, s.joints()),
        }
    }
    /// Things allowed but probably not meant (as `aeroarm validate` prints them).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        match &self.scn {
            AnyScenario::Planar(s) => s.warnings.clone(),
            AnyScenario::Spatial(s) => s.warnings.clone(),
            AnyScenario::Multirotor(s) => s.warnings.clone(),
        }
    }
    /// Where it came from (a path or `<string>`).
    #[getter]
    fn origin(&self) -> String {
        self.origin.clone()
    }
    /// The TOML text.
    fn to_toml_text(&self) -> String {
        self.text.clone()
    }
    fn __repr__(&self) -> String {
        let model = match self.scn {
            AnyScenario::Planar(_) => String::new(),
            _ => format!(", model={:?}", self.scn.model()),
        };
        format!(
            "Scenario(name={:?}, duration={} s, controller={:?}{model}, origin={:?})",
            self.name(),
            self.duration(),
            self.controller_kind(),
            self.origin
        )
    }
}
