//! The native module of the `aeroarm` Python package (`aeroarm._native`).
//!
//! Everything here is glue over the library crates: scenarios are parsed and validated by
//! `aeroarm_sim::scenario` (3-D ones, `plant.model = "full-3d"`, by `aeroarm_sim::spatial`,
//! multirotor ones by `aeroarm_sim::multirotor`), runs go through `aeroarm_sim::runner::step`
//! for every family (the runner the CLI,
//! sweeps and the live page use), columns and summaries come from `aeroarm_io`, campaigns from
//! `aeroarm_sweep`. The Python package (`crates/py/python/aeroarm`) wraps these in the public API.
//!
//! No Rust panic crosses into Python as a crash: pyo3 turns a panic at the boundary into a
//! `PanicException`, and the entry points validate their input first so that bad input is a
//! `ValueError`/`TypeError` naming what is wrong.

// The doc comments of #[pymethods] are also the Python docstrings, where units read `[s]`, `[N]`:
// not links.
#![allow(rustdoc::broken_intra_doc_links)]

use pyo3::prelude::*;

mod controller;
mod env;
mod errors;
mod multibody;
mod multirotor;
mod run;
mod scenario;
mod sweep;

pub use controller::{PyController, Switch, Switch3, SwitchMemory, SwitchMemory3};
pub use env::{EnvBatch, EnvBatch3, EnvBatchMultirotor};
pub use scenario::PyScenario;

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<errors::ScenarioError>())?;
    m.add_class::<PyScenario>()?;
    m.add_class::<run::RunResult>()?;
    m.add_class::<run::Simulator>()?;
    m.add_class::<controller::PyLaw>()?;
    m.add_class::<EnvBatch>()?;
    m.add_class::<EnvBatch3>()?;
    m.add_class::<EnvBatchMultirotor>()?;
    m.add_class::<multibody::PyMultibody>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::check, m)?)?;
    m.add_function(wrap_pyfunction!(run::column_names, m)?)?;
    m.add_function(wrap_pyfunction!(run::column_names_3d, m)?)?;
    m.add_function(wrap_pyfunction!(run::state3_names, m)?)?;
    m.add_function(wrap_pyfunction!(multirotor::shipped_urdf, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::read_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_runs_csv, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::merge_runs_csv, m)?)?;
    m.add("COLUMN_COUNT", aeroarm_io::COLUMNS.len())?;
    m.add("COLUMN_COUNT_3D", aeroarm_io::COLUMNS3.len())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
