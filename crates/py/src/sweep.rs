//! Campaigns: the plan of a sweep, the runs.csv text of one shard, and the merge of shards' texts,
//! with `aeroarm sweep` / `aeroarm merge`'s code (`aeroarm_sweep`). The Python side maps shards
//! over Dask (or runs them in-process) and joins them.

use crate::errors::plain_scenario_error;
use aeroarm_sweep::{runs_csv, shard_indices, Sweep};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

fn load(py: Python<'_>, text: &str, origin: &str, base_path: PathBuf, base_text: &str, name: &str) -> PyResult<Sweep> {
    py.detach(|| Sweep::from_texts(text, origin, base_path, base_text, name))
        .map_err(|e| plain_scenario_error(py, e.to_string()))
}

/// A sweep file's text (errors as `aeroarm sweep` words them).
#[pyfunction]
pub fn read_sweep(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    std::fs::read_to_string(&path).map_err(|source| {
        plain_scenario_error(py, aeroarm_sweep::SweepError::Io { path: path.display().to_string(), source }.to_string())
    })
}

/// Check a campaign and read its base: `(total runs, parameter keys, base path, base text)`.
/// `base_dir` is where the file's `base` is relative to.
#[pyfunction]
pub fn sweep_plan(
    py: Python<'_>,
    text: &str,
    origin: &str,
    base_dir: PathBuf,
    name: &str,
) -> PyResult<(usize, Vec<String>, String, String)> {
    let file = Sweep::parse_file(text, origin).map_err(|e| plain_scenario_error(py, e.to_string()))?;
    let base_path = base_dir.join(&file.base);
    let base_text = std::fs::read_to_string(&base_path).map_err(|source| {
        let e = aeroarm_sweep::SweepError::Io { path: format!("{} (the sweep's base)", base_path.display()), source };
        plain_scenario_error(py, e.to_string())
    })?;
    let sweep = load(py, text, origin, base_path.clone(), &base_text, name)?;
    Ok((sweep.total(), sweep.parameter_keys(), base_path.display().to_string(), base_text))
}

/// The runs.csv text (header and rows, in index order) of shard `k` of `n` (1-based), run on
/// `threads` threads (0: all cores) with the GIL released.
#[pyfunction]
#[pyo3(signature = (text, origin, base_path, base_text, name, k = 1, n = 1, threads = 0))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_runs_csv(
    py: Python<'_>,
    text: &str,
    origin: &str,
    base_path: PathBuf,
    base_text: &str,
    name: &str,
    k: usize,
    n: usize,
    threads: usize,
) -> PyResult<String> {
    if n == 0 || k == 0 || k > n {
        return Err(PyValueError::new_err(format!("shard {k}/{n}: need 1 <= k <= n")));
    }
    let sweep = load(py, text, origin, base_path, base_text, name)?;
    let keys = sweep.parameter_keys();
    let indices = shard_indices(sweep.total(), k, n);
    Ok(py.detach(|| runs_csv(&keys, &sweep.run(&indices, threads, &|_| {}))))
}

/// Join shards' runs.csv texts into the whole campaign's (as `aeroarm merge`): same header,
/// rows by index, every run exactly once.
#[pyfunction]
pub fn merge_runs_csv(parts: Vec<String>, total: usize) -> PyResult<String> {
    aeroarm_sweep::merge_runs_csv(&parts, total).map_err(PyValueError::new_err)
}
