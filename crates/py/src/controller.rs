//! The controllers the bindings run: a Python object behind the `Controller` trait, and the
//! scenario's own law with an optional command (or residual) set from outside for each period.

use aeroarm_core::control::{ControlOutput, Controller, ControllerMemory, Measurement, ShippedController};
use aeroarm_core::reference::{ReferenceSample, Sample};
use aeroarm_core::Input;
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
    let items: Vec<f64> = match v.extract::<Vec<f64>>() {
        Ok(x) => x,
        Err(_) => {
            // numpy arrays of other shapes, generators...: go through numpy for a clear message
            let np = v.py().import("numpy")?;
            let a = np.call_method1("asarray", (v, "float64")).map_err(|_| {
                PyTypeError::new_err(format!("{what} must be 4 numbers [T, F, f_m, f_e], got {}", short(v)))
            })?;
            let shape: Vec<usize> = a.getattr("shape")?.extract()?;
            if shape != [4] {
                return Err(PyValueError::new_err(format!(
                    "{what} must be 4 numbers [T, F, f_m, f_e], got an array of shape {shape:?}"
                )));
            }
            a.extract()?
        }
    };
    if items.len() != 4 {
        return Err(PyValueError::new_err(format!(
            "{what} must be 4 numbers [T, F, f_m, f_e], got {} ({})",
            items.len(),
            short(v)
        )));
    }
    let names = ["T", "F", "f_m", "f_e"];
    for (i, x) in items.iter().enumerate() {
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!("{what}: {} = {x} is not finite", names[i])));
        }
    }
    Ok([items[0], items[1], items[2], items[3]])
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
        })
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
        let obj = self.obj.bind(py);
        let f = if self.method { obj.getattr("update")? } else { obj.clone() };
        let out = match self.force {
            ForceArg::No => f.call1((t, state, reference))?,
            ForceArg::Positional => f.call1((t, state, reference, m.contact_force))?,
            ForceArg::Keyword => {
                let kw = PyDict::new(py);
                kw.set_item("contact_force", m.contact_force)?;
                f.call((t, state, reference), Some(&kw))?
            }
        };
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
                *self.error.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                ControlOutput::from_command(Input::default())
            }
        })
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        if !self.has_bound {
            return None;
        }
        Python::attach(|py| {
            self.obj.bind(py).call_method1("arm_force_bound", (max_ref_accel,)).and_then(|v| v.extract::<Option<f64>>())
        })
        .unwrap_or_else(|e| {
            *self.error.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
            None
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
