//! The controllers the bindings run: a Python object behind the `Controller` trait (one adapter,
//! [`PyController`], for every plant family: `Controller<Planar>`, `Controller<Spatial>` and
//! `Controller<Multirotor>`), and the scenario's own law with an optional command (or residual)
//! set from outside for each period ([`Switch`] planar, [`Switch3`] 3-D,
//! [`crate::multirotor::SwitchMr`]).
//!
//! What a multirotor Python law gets and returns: `crate::multirotor`'s module docs.
//!
//! ## What a 3-D Python law gets
//! `update(t, state, reference[, f_c])` with `state` the measured 3-D state as 25 numbers
//! ([`STATE3_NAMES`], [`state3_vector`]): `q = [x, y, z, roll, pitch, yaw, d_m, d_l, d_e]` and
//! `q_dot` (their time derivatives, Euler rates) in the contract's order, as trajectory.csv
//! writes them, then the body rates `omega = [omega_x, omega_y, omega_z]` (`omega^ = R^T R_dot`)
//! and the unit attitude quaternion `[qw, qx, qy, qz]` (`R = Rz(yaw) Ry(pitch) Rx(roll)`; the
//! normalized stored quaternion, exactly what the Rust laws read the attitude from).
//! `reference` is a dict of `x, y, z, yaw, d_m, d_l, d_e, f_c` with `_dot`, `_ddot`, `_dddot`.
//! It returns the 7 inputs `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`, or a dict with `u` and
//! optionally `attitude_c` (`[roll_c, pitch_c, yaw_c]`) and `v_c` (3 numbers) for the record.

pub use crate::scenario::STATE3_NAMES;
use aeroarm_core::control::{ControlOutput, Controller, ControllerMemory, Measurement, ShippedController};
use aeroarm_core::family::{Multirotor, Spatial};
use aeroarm_core::multirotor::control::{MeasurementMr, OutputMr, ReferenceMr};
use aeroarm_core::planar::Input;
use aeroarm_core::reference::{ReferenceSample, Sample};
use aeroarm_core::spatial::control::{
    ControlOutput3, ControllerMemory3, Measurement3, ReferenceSample3, ShippedController3,
};
use aeroarm_core::spatial::{attitude, body_rates, q_of, rotation, Input3, State3};
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;

/// `[T, F, f_m, f_e]` as an [`Input`].
pub fn input_of(u: [f64; 4]) -> Input {
    Input { thrust: u[0], flap: u[1], f_m: u[2], f_e: u[3] }
}

/// The reference sample as the dict a Python controller gets: `x`, `x_dot`, `x_ddot`, `x_dddot`
/// (and the same for `y`, `d_m`, `d_e`).
pub fn reference_dict<'py>(py: Python<'py>, r: &ReferenceSample) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let put = |name: &str, s: &Sample| -> PyResult<()> {
        d.set_item(name, s.value)?;
        d.set_item(format!("{name}_dot"), s.d1)?;
        d.set_item(format!("{name}_ddot"), s.d2)?;
        d.set_item(format!("{name}_dddot"), s.d3)?;
        Ok(())
    };
    put("x", &r.x)?;
    put("y", &r.y)?;
    put("d_m", &r.d_m)?;
    put("d_e", &r.d_e)?;
    Ok(d)
}

/// Four finite numbers from `v` (a sequence or an array), or an error naming `what`.
pub fn four_finite(v: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 4]> {
    n_finite(v, what, &INPUT_NAMES)
}

/// The planar inputs' names, in `u` order.
pub const INPUT_NAMES: [&str; 4] = ["T", "F", "f_m", "f_e"];
/// The 3-D inputs' names, in `u` order.
pub const INPUT3_NAMES: [&str; 7] = ["T", "F_x", "F_y", "tau_z", "f_m", "f_l", "f_e"];

/// `N` finite numbers named `names` from `v` (a sequence or an array), or an error naming `what`.
pub fn n_finite<const N: usize>(v: &Bound<'_, PyAny>, what: &str, names: &[&str; N]) -> PyResult<[f64; N]> {
    let items = finite_values(v, what, names)?;
    let mut out = [0.0; N];
    out.copy_from_slice(&items);
    Ok(out)
}

/// `names.len()` finite numbers named `names` from `v` (a sequence or an array), or an error
/// naming `what`.
pub fn finite_values<S: AsRef<str>>(v: &Bound<'_, PyAny>, what: &str, names: &[S]) -> PyResult<Vec<f64>> {
    let n = names.len();
    let list = names.iter().map(AsRef::as_ref).collect::<Vec<_>>().join(", ");
    let items: Vec<f64> = match v.extract::<Vec<f64>>() {
        Ok(x) => x,
        Err(_) => {
            // numpy arrays of other shapes, generators...: go through numpy for a clear message
            let np = v.py().import("numpy")?;
            let a = np
                .call_method1("asarray", (v, "float64"))
                .map_err(|_| PyTypeError::new_err(format!("{what} must be {n} numbers [{list}], got {}", short(v))))?;
            let shape: Vec<usize> = a.getattr("shape")?.extract()?;
            if shape != [n] {
                return Err(PyValueError::new_err(format!(
                    "{what} must be {n} numbers [{list}], got an array of shape {shape:?}"
                )));
            }
            a.extract()?
        }
    };
    if items.len() != n {
        return Err(PyValueError::new_err(format!(
            "{what} must be {n} numbers [{list}], got {} ({})",
            items.len(),
            short(v)
        )));
    }
    for (i, x) in items.iter().enumerate() {
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!("{what}: {} = {x} is not finite", names[i].as_ref())));
        }
    }
    Ok(items)
}

/// `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` as an [`Input3`].
pub fn input3_of(u: [f64; 7]) -> Input3 {
    Input3::from_array(u)
}

/// A 3-D state as the 25 numbers a Python law (and `Simulator.state`) gets: `q` and `q_dot` in
/// the contract's order ([`q_of`]: ZYX Euler angles, roll and yaw in (-pi, pi], pitch in
/// [-pi/2, pi/2], Euler rates), the body rates omega [rad/s], the normalized attitude quaternion
/// `[w, x, y, z]` ([`attitude`]). The first 21 are trajectory.csv's numbers for the same state
/// (negative zeros written as 0, as there).
pub fn state3_vector(x: &State3) -> [f64; 25] {
    let (q, qd) = q_of(x);
    let w = body_rates(x);
    let quat = rotation::to_wxyz(&attitude(x));
    let mut out = [0.0; 25];
    for i in 0..9 {
        out[i] = q[i] + 0.0;
        out[9 + i] = qd[i] + 0.0;
    }
    for i in 0..3 {
        out[18 + i] = w[i] + 0.0;
    }
    for i in 0..4 {
        out[21 + i] = quat[i];
    }
    out
}

/// The 3-D reference sample as the dict a Python controller gets: `x`, `x_dot`, `x_ddot`,
/// `x_dddot` and the same for `y`, `z`, `yaw`, `d_m`, `d_l`, `d_e`, `f_c`.
pub fn reference3_dict<'py>(py: Python<'py>, r: &ReferenceSample3) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, s) in [
        ("x", &r.x),
        ("y", &r.y),
        ("z", &r.z),
        ("yaw", &r.yaw),
        ("d_m", &r.d_m),
        ("d_l", &r.d_l),
        ("d_e", &r.d_e),
        ("f_c", &r.f_c),
    ] {
        d.set_item(name, s.value)?;
        d.set_item(format!("{name}_dot"), s.d1)?;
        d.set_item(format!("{name}_ddot"), s.d2)?;
        d.set_item(format!("{name}_dddot"), s.d3)?;
    }
    Ok(d)
}

fn short(v: &Bound<'_, PyAny>) -> String {
    let s = v.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    if s.len() > 80 {
        format!("{}...", &s[..77])
    } else {
        s
    }
}

/// How a Python law takes the force sensor's reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceArg {
    /// It does not: `update(t, state, reference)`.
    No,
    /// As a fourth positional argument: `update(t, state, reference, f_c)`.
    Positional,
    /// As the keyword `contact_force`.
    Keyword,
}

/// Whether `f` takes a fourth argument (the force sensor's reading), from its signature.
fn force_arg(py: Python<'_>, f: &Bound<'_, PyAny>) -> ForceArg {
    let probe = || -> PyResult<ForceArg> {
        let sig = py.import("inspect")?.call_method1("signature", (f,))?;
        let params = sig.getattr("parameters")?;
        if params.contains("contact_force")? {
            return Ok(ForceArg::Keyword);
        }
        let mut positional = 0;
        for p in params.call_method0("values")?.try_iter()? {
            let kind: String = p?.getattr("kind")?.getattr("name")?.extract()?;
            match kind.as_str() {
                "POSITIONAL_ONLY" | "POSITIONAL_OR_KEYWORD" => positional += 1,
                _ => {}
            }
        }
        Ok(if positional >= 4 { ForceArg::Positional } else { ForceArg::No })
    };
    probe().unwrap_or(ForceArg::No)
}

/// A controller written in Python: an object with `update(t, state, reference)` or a plain
/// callable with that signature, returning `[T, F, f_m, f_e]` (or a dict with `u` and optionally
/// `theta_c` and `v_c`). A law that takes a fourth argument (or a `contact_force` keyword) also
/// gets the force sensor's reading f_c [N]. An exception inside it is kept and the run stops at
/// the end of that control period; the caller re-raises it.
pub struct PyController {
    /// The Python object.
    pub obj: Py<PyAny>,
    /// Whether to call `obj.update` (else `obj` itself).
    pub method: bool,
    /// The first error raised (or made from a bad return value).
    pub error: Mutex<Option<PyErr>>,
    /// Prop. 1's bound, if the object has `arm_force_bound(max_ref_accel)`.
    pub has_bound: bool,
    /// Whether it takes the force sensor's reading.
    pub force: ForceArg,
    /// On a multirotor: its rotors and its actuated joints' names (what the law's state,
    /// reference and inputs hold; [`PyController::on_multirotor`]).
    pub multirotor: Option<(usize, Vec<String>)>,
}

impl PyController {
    /// Wrap `obj` (checked: it has `update` or is callable).
    pub fn new(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let method = obj.hasattr("update")?;
        if !method && !obj.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "controller must have an update(t, state, reference) method or be callable, got {}",
                short(obj)
            )));
        }
        let f = if method { obj.getattr("update")? } else { obj.clone() };
        Ok(Self {
            obj: obj.clone().unbind(),
            method,
            error: Mutex::new(None),
            has_bound: obj.hasattr("arm_force_bound")?,
            force: force_arg(obj.py(), &f),
            multirotor: None,
        })
    }

    /// The same law on the multirotor `scn` (its state, reference and inputs:
    /// `crate::multirotor`'s module docs).
    pub fn on_multirotor(mut self, scn: &aeroarm_sim::multirotor::ScenarioMr) -> Self {
        self.multirotor = Some((scn.params.rotor_count, scn.urdf.joint_names.clone()));
        self
    }

    /// Take the error raised so far, if any.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).take()
    }

    fn failed(&self) -> bool {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).is_some()
    }

    fn call(&self, py: Python<'_>, t: f64, m: &Measurement, r: &ReferenceSample) -> PyResult<ControlOutput> {
        let state = PyArray1::from_slice(py, m.state.as_slice());
        let reference = reference_dict(py, r)?;
        let out = self.invoke(py, t, state, reference, m.contact_force)?;
        if let Ok(d) = out.cast::<PyDict>() {
            let u = d.get_item("u")?.ok_or_else(|| {
                PyValueError::new_err("the controller returned a dict without `u` ([T, F, f_m, f_e])")
            })?;
            let mut c = ControlOutput::from_command(input_of(four_finite(&u, "the controller's `u`")?));
            if let Some(th) = d.get_item("theta_c")? {
                c.theta_c = th.extract()?;
            }
            if let Some(v) = d.get_item("v_c")? {
                let v: Vec<f64> = v.extract()?;
                if v.len() != 2 {
                    return Err(PyValueError::new_err(format!(
                        "the controller's `v_c` must be 2 numbers, got {}",
                        v.len()
                    )));
                }
                c.v_c = [v[0], v[1]];
            }
            return Ok(c);
        }
        Ok(ControlOutput::from_command(input_of(four_finite(&out, "the controller's return value")?)))
    }

    /// Call the law with `(t, state, reference[, f_c])`, returning what it returned.
    fn invoke<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        state: Bound<'py, PyArray1<f64>>,
        reference: Bound<'py, PyDict>,
        contact_force: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let obj = self.obj.bind(py);
        let f = if self.method { obj.getattr("update")? } else { obj.clone() };
        match self.force {
            ForceArg::No => f.call1((t, state, reference)),
            ForceArg::Positional => f.call1((t, state, reference, contact_force)),
            ForceArg::Keyword => {
                let kw = PyDict::new(py);
                kw.set_item("contact_force", contact_force)?;
                f.call((t, state, reference), Some(&kw))
            }
        }
    }

    fn call3(&self, py: Python<'_>, t: f64, m: &Measurement3, r: &ReferenceSample3) -> PyResult<ControlOutput3> {
        let state = PyArray1::from_slice(py, &state3_vector(&m.state));
        let reference = reference3_dict(py, r)?;
        let out = self.invoke(py, t, state, reference, m.contact_force)?;
        let three = |v: Bound<'_, PyAny>, key: &str| -> PyResult<[f64; 3]> {
            let v: Vec<f64> = v.extract()?;
            v.try_into().map_err(|v: Vec<f64>| {
                PyValueError::new_err(format!("the controller's `{key}` must be 3 numbers, got {}", v.len()))
            })
        };
        if let Ok(d) = out.cast::<PyDict>() {
            let u = d.get_item("u")?.ok_or_else(|| {
                PyValueError::new_err(
                    "the controller returned a dict without `u` ([T, F_x, F_y, tau_z, f_m, f_l, f_e])",
                )
            })?;
            let mut c = ControlOutput3::from_command(input3_of(n_finite(&u, "the controller's `u`", &INPUT3_NAMES)?));
            if let Some(a) = d.get_item("attitude_c")? {
                c.attitude_c = three(a, "attitude_c")?;
            }
            if let Some(v) = d.get_item("v_c")? {
                c.v_c = three(v, "v_c")?;
            }
            return Ok(c);
        }
        let u = n_finite(&out, "the controller's return value", &INPUT3_NAMES)?;
        Ok(ControlOutput3::from_command(input3_of(u)))
    }

    fn call_mr(&self, py: Python<'_>, t: f64, m: &MeasurementMr, r: &ReferenceMr) -> PyResult<OutputMr> {
        let Some((rotors, joints)) = &self.multirotor else {
            return Err(PyValueError::new_err("a Python law on a multirotor needs the scenario's joints and rotors"));
        };
        let state = PyArray1::from_vec(py, crate::multirotor::state_vector(&m.state, joints.len()));
        let reference = PyDict::new(py);
        let named = [("x", &r.x), ("y", &r.y), ("z", &r.z), ("yaw", &r.yaw), ("f_c", &r.f_c)]
            .map(|(n, s)| (n.to_string(), s))
            .into_iter()
            .chain(joints.iter().zip(&r.joints).map(|(j, s)| (format!("q_{j}"), s)));
        for (name, s) in named {
            reference.set_item(&name, s.value)?;
            reference.set_item(format!("{name}_dot"), s.d1)?;
            reference.set_item(format!("{name}_ddot"), s.d2)?;
            reference.set_item(format!("{name}_dddot"), s.d3)?;
        }
        let out = self.invoke(py, t, state, reference, m.contact_force)?;
        let names: Vec<String> =
            (1..=*rotors).map(|i| format!("T_{i}")).chain(joints.iter().map(|j| format!("tau_{j}"))).collect();
        let u = match out.cast::<PyDict>() {
            Ok(d) => d.get_item("u")?.ok_or_else(|| {
                PyValueError::new_err(format!("the controller returned a dict without `u` ([{}])", names.join(", ")))
            })?,
            Err(_) => out,
        };
        let u = finite_values(&u, "the controller's `u`", &names)?;
        Ok(OutputMr::from_command(crate::multirotor::input_of(&u, *rotors)))
    }

    /// Keep the first error.
    fn keep(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|e| e.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
    }

    /// The object's `arm_force_bound(max_ref_accel)`, if it has one.
    fn bound(&self, max_ref_accel: f64) -> Option<f64> {
        if !self.has_bound {
            return None;
        }
        Python::attach(|py| {
            self.obj.bind(py).call_method1("arm_force_bound", (max_ref_accel,)).and_then(|v| v.extract::<Option<f64>>())
        })
        .unwrap_or_else(|e| {
            self.keep(e);
            None
        })
    }

    /// Call `obj.reset()` if it has one (at the start of each run).
    pub fn reset_object(&self, py: Python<'_>) -> PyResult<()> {
        let obj = self.obj.bind(py);
        if self.method && obj.hasattr("reset")? {
            obj.call_method0("reset")?;
        }
        Ok(())
    }
}

impl Controller for PyController {
    type Memory = ();
    fn init(&self) {}
    fn update(&self, _: &mut (), t: f64, x: &Measurement, r: &ReferenceSample) -> ControlOutput {
        if self.failed() {
            return ControlOutput::from_command(Input::default());
        }
        Python::attach(|py| match self.call(py, t, x, r) {
            Ok(c) => c,
            Err(e) => {
                self.keep(e);
                ControlOutput::from_command(Input::default())
            }
        })
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        self.bound(max_ref_accel)
    }
}

/// The same adapter on the 3-D plant: the law gets the 25-number measured state
/// (`state3_vector`) and the 3-D reference dict, and returns the 7 inputs.
impl Controller<Spatial> for PyController {
    type Memory = ();
    fn init(&self) {}
    fn update(&self, _: &mut (), t: f64, x: &Measurement3, r: &ReferenceSample3) -> ControlOutput3 {
        if self.failed() {
            return ControlOutput3::from_command(Input3::default());
        }
        Python::attach(|py| match self.call3(py, t, x, r) {
            Ok(c) => c,
            Err(e) => {
                self.keep(e);
                ControlOutput3::from_command(Input3::default())
            }
        })
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        self.bound(max_ref_accel)
    }
}

/// The same adapter on the multirotor: the law gets the state of `crate::multirotor` and a
/// reference dict with `x, y, z, yaw, f_c` and `q_<joint>` (each with `_dot`, `_ddot`,
/// `_dddot`), and returns `[T_1 .. T_r, tau_<joint>...]` (or a dict with `u`).
impl Controller<Multirotor> for PyController {
    type Memory = ();
    fn init(&self) {}
    fn update(&self, _: &mut (), t: f64, x: &MeasurementMr, r: &ReferenceMr) -> OutputMr {
        if self.failed() {
            return OutputMr::default();
        }
        Python::attach(|py| match self.call_mr(py, t, x, r) {
            Ok(c) => c,
            Err(e) => {
                self.keep(e);
                OutputMr::default()
            }
        })
    }
}

/// The scenario's own law, unless the period's memory holds a command (then that command, as
/// `ExternalCommand` does) or a residual (added to the law's command before clamping).
#[derive(Clone, Copy, Debug)]
pub struct Switch(pub ShippedController);

/// [`Switch`]'s memory: the law's own, and what is set from outside for the next period.
#[derive(Clone, Copy, Debug, Default)]
pub struct SwitchMemory {
    /// The shipped law's memory.
    pub inner: ControllerMemory,
    /// A command replacing the law's for the next periods.
    pub command: Option<Input>,
    /// A residual added to the law's command.
    pub residual: Option<Input>,
}

impl Controller for Switch {
    type Memory = SwitchMemory;
    fn init(&self) -> SwitchMemory {
        SwitchMemory { inner: self.0.init(), command: None, residual: None }
    }
    fn update(&self, mem: &mut SwitchMemory, t: f64, x: &Measurement, r: &ReferenceSample) -> ControlOutput {
        if let Some(u) = mem.command {
            return ControlOutput::from_command(u);
        }
        let mut c = self.0.update(&mut mem.inner, t, x, r);
        if let Some(d) = mem.residual {
            let u = &mut c.commanded;
            u.thrust += d.thrust;
            u.flap += d.flap;
            u.f_m += d.f_m;
            u.f_e += d.f_e;
            c.input = c.commanded;
        }
        c
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        self.0.arm_force_bound(max_ref_accel)
    }
}

/// [`Switch`] on the 3-D plant: the scenario's own 3-D law, unless the period's memory holds a
/// command (then that command) or a residual (added to the law's 7 commanded inputs before
/// clamping).
#[derive(Clone, Copy, Debug)]
pub struct Switch3(pub ShippedController3);

/// [`Switch3`]'s memory.
#[derive(Clone, Copy, Debug, Default)]
pub struct SwitchMemory3 {
    /// The shipped law's memory.
    pub inner: ControllerMemory3,
    /// A command replacing the law's for the next periods.
    pub command: Option<Input3>,
    /// A residual added to the law's command.
    pub residual: Option<Input3>,
}

impl Controller<Spatial> for Switch3 {
    type Memory = SwitchMemory3;
    fn init(&self) -> SwitchMemory3 {
        SwitchMemory3 { inner: self.0.init(), command: None, residual: None }
    }
    fn update(&self, mem: &mut SwitchMemory3, t: f64, x: &Measurement3, r: &ReferenceSample3) -> ControlOutput3 {
        if let Some(u) = mem.command {
            return ControlOutput3::from_command(u);
        }
        let mut c = self.0.update(&mut mem.inner, t, x, r);
        if let Some(d) = mem.residual {
            let (u, d) = (c.commanded.to_array(), d.to_array());
            c.commanded = Input3::from_array(core::array::from_fn(|i| u[i] + d[i]));
            c.input = c.commanded;
        }
        c
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        self.0.arm_force_bound(max_ref_accel)
    }
}

/// The scenario's own law as a function of the measurement, outside any run: `aeroarm.Law(scn)`;
/// `law.update(t, measured, contact_force)` is what the runner's control sample at `t` computes
/// from that measurement (the law's memory carried between calls, the scenario's reference sampled
/// at `t`). `measured` is the family's integrated state as `aeroarm serve` publishes it
/// (`STATE_NAMES` of the family: planar `[x, y, theta, d_m, d_e]` and their rates, 10 numbers;
/// 3-D the 19 of `Simulator.plant_state`). Returns `(u, record)`: the commanded inputs before
/// clamping (the runner clamps) and the law's record values (planar `[theta_c, v_c_x, v_c_y]`,
/// 3-D `[roll_c, pitch_c, yaw_c, v_c_x, v_c_y, v_c_z]`), the command an external controller
/// sends to reproduce the run.
#[pyclass(frozen, name = "Law", module = "aeroarm._native")]
pub struct PyLaw {
    law: Mutex<LawOf>,
}

enum LawOf {
    Planar(Box<aeroarm_sim::runner::Model>, ControllerMemory),
    Spatial(Box<aeroarm_sim::spatial::runner::Model3<ShippedController3>>, ControllerMemory3),
}

#[pymethods]
impl PyLaw {
    #[new]
    fn new(scenario: &crate::PyScenario) -> Self {
        let law = match &scenario.scn {
            crate::scenario::AnyScenario::Planar(s) => {
                let model = s.model();
                let mem = model.controller.init();
                LawOf::Planar(Box::new(model), mem)
            }
            crate::scenario::AnyScenario::Spatial(s) => {
                let model = s.model();
                let mem = model.controller.init();
                LawOf::Spatial(Box::new(model), mem)
            }
            crate::scenario::AnyScenario::Multirotor(_) => unreachable!("Scenario refuses multirotor scenarios"),
        };
        Self { law: Mutex::new(law) }
    }

    /// Put the law's memory back to the start of a run.
    fn reset(&self) {
        match &mut *self.law.lock().unwrap_or_else(|e| e.into_inner()) {
            LawOf::Planar(m, mem) => *mem = m.controller.init(),
            LawOf::Spatial(m, mem) => *mem = m.controller.init(),
        }
    }

    /// `(u, record)` of the control sample at `t` \[s\] with `measured` and the force reading
    /// `contact_force` \[N\].
    fn update(&self, t: f64, measured: Vec<f64>, contact_force: f64) -> PyResult<(Vec<f64>, Vec<f64>)> {
        use aeroarm_sim::engine::RunFamily;
        let want = |n: usize| {
            if measured.len() == n {
                Ok(())
            } else {
                Err(PyValueError::new_err(format!("measured must be {n} numbers, got {}", measured.len())))
            }
        };
        match &mut *self.law.lock().unwrap_or_else(|e| e.into_inner()) {
            LawOf::Planar(m, mem) => {
                want(10)?;
                let x = aeroarm_core::planar::State::from_column_slice(&measured);
                let r = <aeroarm_core::family::Planar as RunFamily>::reference(&*m.reference, t);
                let out = m.controller.update(mem, t, &Measurement::new(x, contact_force), &r);
                let u = out.commanded;
                Ok((vec![u.thrust, u.flap, u.f_m, u.f_e], vec![out.theta_c, out.v_c[0], out.v_c[1]]))
            }
            LawOf::Spatial(m, mem) => {
                want(19)?;
                let x = State3::from_column_slice(&measured);
                let r = <Spatial as RunFamily>::reference(&*m.reference, t);
                let out = m.controller.update(mem, t, &Measurement3::new(x, contact_force), &r);
                let mut record = out.attitude_c.to_vec();
                record.extend(out.v_c);
                Ok((out.commanded.to_array().to_vec(), record))
            }
        }
    }
}
