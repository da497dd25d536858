//! # aeroarm-sweep
//!
//! Campaigns over scenarios: a base scenario plus a grid of axes and/or Monte Carlo samples over
//! any scenario key by dotted path (`contact.stiffness`, `controller.epsilon_m`,
//! `sensors.noise.theta`, `disturbances.wind[0]`), run in parallel (rayon), each run judged
//! against the criteria the sweep declares.
//!
//! Reproducibility: run `i = g * samples + j` (grid point g, sample j) draws its Monte Carlo
//! parameters and its noise seeds from generators seeded by `(sweep seed, j)` only, so results
//! are identical for any thread count and any shard split, and every grid point sees the same
//! samples (paired comparisons: paper vs baseline on the same noise, walls and lags).
#![warn(missing_docs)]

use aeroarm_core::family::{Multirotor, Planar, Spatial};
use aeroarm_sim::batch::LaneStats;
use aeroarm_sim::multirotor::ScenarioMr;
use aeroarm_sim::runner::{run_model, CommonMetrics, Model, Recorder, RunReport, StopKind};
use aeroarm_sim::scenario::{set_dotted, Family, Scenario, ScenarioError};
use aeroarm_sim::spatial::Scenario3;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

pub mod bench;
mod family;
mod runs_csv;
use family::{run_alone_of, run_together};
pub use runs_csv::{
    merge_runs_csv, parse_runs_csv, runs_csv, runs_csv_header, runs_csv_row, shard_indices, value_text, RunRecord,
    METRICS,
};

/// Runs a worker takes at a time: it advances them together in SIMD lanes, a finished run's lane
/// taking the next run of the chunk (so lanes stay full but for a chunk's last runs).
pub const LANE_CHUNK: usize = 32;
use toml::{Table, Value};

/// A sweep file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Free text; defaults to the file stem.
    pub name: Option<String>,
    /// The base scenario, relative to the sweep file.
    pub base: String,
    /// The campaign's seed.
    #[serde(default)]
    pub seed: u64,
    /// Values set on every run, by dotted key (e.g. `duration = 30.0`, `"sim.output_rate" = 10.0`).
    #[serde(default)]
    pub set: Table,
    /// Grid axes, in order (the last varies fastest).
    #[serde(default)]
    pub grid: Vec<Axis>,
    /// Monte Carlo sampling.
    pub monte_carlo: Option<MonteCarlo>,
    /// Pass/fail criteria.
    #[serde(default)]
    pub criteria: Criteria,
}

/// One grid axis: `key` and exactly one of `values`, `linspace`, `logspace`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Dotted scenario key.
    pub key: String,
    /// Explicit values (numbers, strings, booleans).
    pub values: Option<Vec<Value>>,
    /// `[start, stop, n]`: n evenly spaced values, both ends included.
    pub linspace: Option<[f64; 3]>,
    /// `[start, stop, n]`: n logarithmically spaced values, both ends included.
    pub logspace: Option<[f64; 3]>,
}

/// Monte Carlo sampling: `samples` draws of every parameter.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarlo {
    /// Number of samples.
    pub samples: usize,
    /// Sampled parameters.
    #[serde(default)]
    pub parameters: Vec<Parameter>,
}

/// A sampled parameter: `key` and exactly one distribution.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Dotted scenario key.
    pub key: String,
    /// `[low, high]`
    pub uniform: Option<[f64; 2]>,
    /// `[mean, std]`
    pub normal: Option<[f64; 2]>,
    /// `[low, high]`, both > 0: uniform in log.
    pub log_uniform: Option<[f64; 2]>,
}

/// Pass/fail criteria. A run passes when its status is `ok` and every configured bound holds.
/// Bounds on the motion apply from `after` seconds on (to leave out the take-off transient).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Criteria {
    /// Time from which the motion bounds apply \[s\].
    pub after: f64,
    /// Largest allowed UAV position error |[x - x*, y - y*]| \[m\].
    pub max_position_error: Option<f64>,
    /// Largest allowed |theta| \[rad\].
    pub max_abs_theta: Option<f64>,
    /// Largest allowed applied |[f_e, f_m]| \[N\].
    pub max_arm_force: Option<f64>,
    /// Least time in contact \[s\].
    pub min_time_in_contact: Option<f64>,
    /// The effector must still be on the wall at the end (no loss of contact).
    pub contact_at_end: bool,
    /// Largest allowed RMS contact-force error `|f_c - f_c*|` in contact \[N\].
    pub max_force_rmse: Option<f64>,
    /// Largest allowed UAV position error at the end \[m\].
    pub max_final_position_error: Option<f64>,
    /// The run must end in steady contact (`Metrics::steady_contact_since`).
    pub steady_contact_at_end: bool,
}

/// Why a sweep cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file cannot be read.
    #[error("cannot read sweep {path}: {source}")]
    Io {
        /// path
        path: String,
        /// cause
        source: std::io::Error,
    },
    /// The sweep file is malformed.
    #[error("{path}: {message}")]
    Invalid {
        /// path
        path: String,
        /// what is wrong
        message: String,
    },
}

/// A loaded sweep: the base scenario's text and the expanded run plan.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// Name.
    pub name: String,
    /// The sweep file.
    pub file: SweepFile,
    /// The base scenario as a TOML table (with `set` applied).
    pub base: Table,
    /// Path of the base scenario (for messages).
    pub base_path: PathBuf,
    /// Grid axes' values.
    pub axes: Vec<(String, Vec<Value>)>,
    /// Monte Carlo samples per grid point (1 without Monte Carlo).
    pub samples: usize,
}

/// splitmix64: a bijective mixer, to derive independent seeds.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Sweep {
    /// Read a sweep file and its base scenario.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io { path: p.clone(), source })?;
        let file = Self::parse_file(&text, &p)?;
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
        let base_text = std::fs::read_to_string(&base_path)
            .map_err(|source| SweepError::Io { path: format!("{} (the sweep's base)", base_path.display()), source })?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Self::from_texts(&text, &p, base_path, &base_text, &stem)
    }

    /// Parse a sweep file's text (`origin` names it in messages) without reading its base.
    pub fn parse_file(text: &str, origin: &str) -> Result<SweepFile, SweepError> {
        toml::from_str(text).map_err(|e| SweepError::Invalid {
            path: origin.to_string(),
            message: aeroarm_sim::scenario::toml_error_message(text, &e),
        })
    }

    /// A sweep from its file's text and its base scenario's text (what [`Sweep::load`] reads;
    /// for callers that ship both to another machine): parsed, expanded and every run checked,
    /// with [`Sweep::load`]'s messages.
    pub fn from_texts(
        text: &str,
        origin: &str,
        base_path: PathBuf,
        base_text: &str,
        default_name: &str,
    ) -> Result<Self, SweepError> {
        let file = Self::parse_file(text, origin)?;
        let sweep = Self::new(file, base_text, base_path, default_name)
            .map_err(|message| SweepError::Invalid { path: origin.to_string(), message })?;
        sweep.check_every_run(text).map_err(|message| SweepError::Invalid { path: origin.to_string(), message })?;
        Ok(sweep)
    }

    /// Check that every run of the sweep (every grid point with every Monte Carlo sample) is a
    /// valid scenario, before anything runs. `text` is the sweep file's text: a problem caused
    /// by a grid value or a sampled parameter names its key, its value and the line of the sweep
    /// file that sets it. At most 10 distinct problems are listed.
    pub fn check_every_run(&self, text: &str) -> Result<(), String> {
        let mut problems: Vec<String> = Vec::new();
        let mut bad_runs = 0usize;
        let mut first_bad = None;
        let mut origins = std::collections::HashMap::new();
        // in parallel, a chunk at a time (memory bounded whatever the number of runs)
        let total = self.total();
        let chunks = (0..total).step_by(4096).map(|a| a..(a + 4096).min(total));
        let checked = chunks.flat_map(|c| {
            let r: Vec<_> = c.into_par_iter().filter_map(|i| self.problems_of(i).map(|e| (i, e))).collect();
            r
        });
        for (i, errors) in checked {
            let (g, j, _, vals) = self.values(i);
            bad_runs += 1;
            first_bad.get_or_insert(i);
            if problems.len() >= 10 {
                continue;
            }
            for (key, msg) in errors {
                let culprit = key.as_deref().and_then(|k| {
                    vals.iter().position(|(vk, _)| {
                        k == vk || k.starts_with(&format!("{vk}[")) || k.starts_with(&format!("{vk}."))
                    })
                });
                let line = match culprit {
                    Some(c) => {
                        let (what, at) = origins.entry(c).or_insert_with(|| self.origin_of(text, c));
                        if key.as_deref() == Some(vals[c].0.as_str()) {
                            format!("{at}{what}: {msg}")
                        } else {
                            format!("{at}{what} sets {} = {}: {msg}", vals[c].0, value_text(&vals[c].1))
                        }
                    }
                    None => {
                        let set: Vec<String> = vals.iter().map(|(k, v)| format!("{k} = {}", value_text(v))).collect();
                        format!("run {i} (grid point {g}, sample {j}; {}): {msg}", set.join(", "))
                    }
                };
                if !problems.contains(&line) && problems.len() < 10 {
                    problems.push(line);
                }
            }
        }
        if problems.is_empty() {
            return Ok(());
        }
        Err(format!(
            "{bad_runs} of {} runs would be invalid scenarios (the first is run {}); nothing was run:\n{}",
            self.total(),
            first_bad.unwrap_or(0),
            problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n")
        ))
    }

    /// The problems of run `i` as a scenario, `(key at fault, message)`; None when it is valid.
    fn problems_of(&self, i: usize) -> Option<Vec<(Option<String>, String)>> {
        Some(match self.scenario_table(i) {
            Err(e) => vec![(None, e)],
            Ok(t) => match match self.family() {
                Family::Spatial => Scenario3::from_table(&t, &format!("run {i}"), &self.name).map(|_| ()),
                Family::Multirotor => {
                    ScenarioMr::from_table(&t, &self.base_path.display().to_string(), &self.name).map(|_| ())
                }
                Family::Planar => Scenario::from_table(&t, &format!("run {i}"), &self.name).map(|_| ()),
            } {
                Ok(()) => return None,
                Err(ScenarioError::Invalid { errors, .. }) => errors
                    .into_iter()
                    .map(|e| {
                        let m = format!("{} = {}: {}", e.key, e.value, e.allowed);
                        (Some(e.key), m)
                    })
                    .collect(),
                Err(ScenarioError::Parse { message, .. }) => {
                    // the parser's last line says what is wrong; its line numbers are of a
                    // generated text, not the user's
                    vec![(None, message.lines().last().unwrap_or("").trim().to_string())]
                }
                Err(e) => vec![(None, e.to_string())],
            },
        })
    }

    /// Where parameter column `c` (grid axes, then Monte Carlo parameters) is set in the sweep
    /// file `text`: (`grid[i]` / `monte_carlo.parameters[i]`, `line L: ` or empty).
    fn origin_of(&self, text: &str, c: usize) -> (String, String) {
        let (table, i, forms): (&str, usize, &[&str]) = if c < self.axes.len() {
            ("grid", c, &["values", "linspace", "logspace"])
        } else {
            ("parameters", c - self.axes.len(), &["uniform", "normal", "log_uniform"])
        };
        let what = if table == "grid" { format!("grid[{i}]") } else { format!("monte_carlo.parameters[{i}]") };
        let span = toml_edit::ImDocument::parse(text).ok().and_then(|doc| {
            let root = doc.as_table();
            let arr = if table == "grid" {
                root.get("grid")?
            } else {
                root.get("monte_carlo")?.as_table_like()?.get("parameters")?
            };
            let t = arr.as_array_of_tables()?.get(i)?;
            forms.iter().find_map(|f| t.get(f).and_then(|it| it.span()).or_else(|| t.get(f)?.as_value()?.span()))
        });
        let at = span
            .map_or(String::new(), |r| format!("line {}: ", text[..r.start.min(text.len())].matches('\n').count() + 1));
        (what, at)
    }

    /// Build a sweep from its parts (the base scenario as text).
    pub fn new(file: SweepFile, base_text: &str, base_path: PathBuf, default_name: &str) -> Result<Self, String> {
        let mut base: Table =
            base_text.parse().map_err(|e: toml::de::Error| format!("base scenario {}: {e}", base_path.display()))?;
        for (k, v) in &file.set {
            set_dotted(&mut base, k, v.clone()).map_err(|e| format!("set.{k}: {e}"))?;
        }
        let mut axes = Vec::new();
        for (i, a) in file.grid.iter().enumerate() {
            let forms = [a.values.is_some(), a.linspace.is_some(), a.logspace.is_some()];
            if forms.iter().filter(|f| **f).count() != 1 {
                return Err(format!("grid[{i}] ({}): give exactly one of `values`, `linspace`, `logspace`", a.key));
            }
            let values = if let Some(v) = &a.values {
                v.clone()
            } else {
                let [lo, hi, n] = a.linspace.or(a.logspace).expect("one form is set");
                if !(n >= 1.0 && n.fract() == 0.0 && n <= 1e6) {
                    return Err(format!("grid[{i}] ({}): the count {n} must be a whole number in [1, 1e6]", a.key));
                }
                let log = a.logspace.is_some();
                if log && !(lo > 0.0 && hi > 0.0) {
                    return Err(format!("grid[{i}] ({}): logspace ends must be > 0, got [{lo}, {hi}]", a.key));
                }
                let n = n as usize;
                (0..n)
                    .map(|k| {
                        let s = if n == 1 { 0.0 } else { k as f64 / (n - 1) as f64 };
                        let v = if k == 0 {
                            lo
                        } else if k == n - 1 {
                            hi
                        } else if log {
                            (lo.ln() + s * (hi.ln() - lo.ln())).exp()
                        } else {
                            lo + s * (hi - lo)
                        };
                        Value::Float(v)
                    })
                    .collect()
            };
            if values.is_empty() {
                return Err(format!("grid[{i}] ({}): no values", a.key));
            }
            axes.push((a.key.clone(), values));
        }
        let samples = match &file.monte_carlo {
            None => 1,
            Some(mc) => {
                if mc.samples == 0 {
                    return Err("monte_carlo.samples must be >= 1".into());
                }
                for (i, p) in mc.parameters.iter().enumerate() {
                    let n = [p.uniform.is_some(), p.normal.is_some(), p.log_uniform.is_some()]
                        .iter()
                        .filter(|f| **f)
                        .count();
                    if n != 1 {
                        return Err(format!(
                            "monte_carlo.parameters[{i}] ({}): give exactly one of `uniform`, `normal`, `log_uniform`",
                            p.key
                        ));
                    }
                    let bad = |m: String| Err(format!("monte_carlo.parameters[{i}] ({}): {m}", p.key));
                    if let Some([lo, hi]) = p.uniform {
                        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                            return bad(format!("uniform = [{lo}, {hi}] needs finite low <= high"));
                        }
                    }
                    if let Some([m, s]) = p.normal {
                        if !(m.is_finite() && s.is_finite() && s >= 0.0) {
                            return bad(format!("normal = [{m}, {s}] needs a finite mean and std >= 0"));
                        }
                    }
                    if let Some([lo, hi]) = p.log_uniform {
                        if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
                            return bad(format!("log_uniform = [{lo}, {hi}] needs 0 < low <= high"));
                        }
                    }
                }
                mc.samples
            }
        };
        let name = file.name.clone().unwrap_or_else(|| default_name.to_string());
        let sweep = Sweep { name, file, base, base_path, axes, samples };
        // the base itself must be a valid scenario
        sweep.valid(0).map_err(|e| format!("the base scenario with run 0's values is invalid: {e}"))?;
        Ok(sweep)
    }

    /// Number of grid points.
    pub fn grid_points(&self) -> usize {
        self.axes.iter().map(|(_, v)| v.len()).product()
    }

    /// Total number of runs.
    pub fn total(&self) -> usize {
        self.grid_points() * self.samples
    }

    /// Parameter column names: grid axes, then Monte Carlo parameters.
    pub fn parameter_keys(&self) -> Vec<String> {
        let mut k: Vec<String> = self.axes.iter().map(|(k, _)| k.clone()).collect();
        if let Some(mc) = &self.file.monte_carlo {
            k.extend(mc.parameters.iter().map(|p| p.key.clone()));
        }
        k
    }

    /// The seed of sample j (same for every grid point).
    pub fn sample_seed(&self, sample: usize) -> u64 {
        mix(self.file.seed ^ mix(sample as u64 + 1))
    }

    /// The values of run `index`: (grid index, sample, seed, [(key, value)]).
    pub fn values(&self, index: usize) -> (usize, usize, u64, Vec<(String, Value)>) {
        let (g, j) = (index / self.samples, index % self.samples);
        let mut vals = Vec::new();
        let mut rest = g;
        let mut picks = vec![0; self.axes.len()];
        for (a, (_, v)) in self.axes.iter().enumerate().rev() {
            picks[a] = rest % v.len();
            rest /= v.len();
        }
        for (a, (k, v)) in self.axes.iter().enumerate() {
            vals.push((k.clone(), v[picks[a]].clone()));
        }
        let seed = self.sample_seed(j);
        if let Some(mc) = &self.file.monte_carlo {
            let mut rng = Pcg64Mcg::seed_from_u64(mix(seed ^ 0x5EED));
            for p in &mc.parameters {
                let x = if let Some([lo, hi]) = p.uniform {
                    if lo == hi {
                        lo
                    } else {
                        rng.gen_range(lo..hi)
                    }
                } else if let Some([m, s]) = p.normal {
                    Normal::new(m, s).map(|d| d.sample(&mut rng)).unwrap_or(m)
                } else {
                    let [lo, hi] = p.log_uniform.expect("validated");
                    if lo == hi {
                        lo
                    } else {
                        rng.gen_range(lo.ln()..hi.ln()).exp()
                    }
                };
                vals.push((p.key.clone(), Value::Float(x)));
            }
        }
        (g, j, seed, vals)
    }

    /// The scenario table of run `index`: the base with the run's values set.
    pub fn scenario_table(&self, index: usize) -> Result<Table, String> {
        let (_, _, seed, vals) = self.values(index);
        let mut t = self.base.clone();
        // noise seeds from the sample (unless the sweep sets them itself)
        for key in ["sensors.seed", "disturbances.seed"] {
            if !vals.iter().any(|(k, _)| k == key) && !self.file.set.contains_key(key) {
                set_dotted(&mut t, key, Value::Integer((seed >> 1) as i64))?;
            }
        }
        for (k, v) in vals {
            set_dotted(&mut t, &k, v).map_err(|e| format!("{k}: {e}"))?;
        }
        Ok(t)
    }

    /// The scenario text of run `index`.
    pub fn scenario_text(&self, index: usize) -> Result<String, String> {
        toml::to_string(&self.scenario_table(index)?).map_err(|e| e.to_string())
    }

    /// The scenario of run `index` (a planar base; [`Sweep::scenario3`] for a 3-D one).
    pub fn scenario(&self, index: usize) -> Result<Scenario, String> {
        let t = self.scenario_table(index)?;
        Scenario::from_table(&t, &format!("run {index}"), &self.name).map_err(|e| e.to_string())
    }

    /// Whether the base is a 3-D scenario (`[plant] model = "full-3d"`): its runs go through the
    /// 3-D loader and runner, and the metrics columns take their 3-D meaning
    /// ([`Sweep::run_one`]).
    pub fn is_3d(&self) -> bool {
        self.family() == Family::Spatial
    }

    /// The base scenario's plant family (planar when it cannot say: the planar loader then
    /// reports what is wrong).
    pub fn family(&self) -> Family {
        Family::of_table(&self.base).unwrap_or(Family::Planar)
    }

    /// Run `index` of a multirotor base as its scenario.
    pub fn scenario_mr(&self, index: usize) -> Result<ScenarioMr, String> {
        let t = self.scenario_table(index)?;
        let origin = self.base_path.display().to_string();
        ScenarioMr::from_table(&t, &origin, &self.name).map_err(|e| e.to_string())
    }

    /// Whether run `index` is a valid scenario of the base's family (`Err`: why not).
    fn valid(&self, index: usize) -> Result<(), String> {
        match self.family() {
            Family::Planar => self.scenario(index).map(|_| ()),
            Family::Spatial => self.scenario3(index).map(|_| ()),
            Family::Multirotor => self.scenario_mr(index).map(|_| ()),
        }
    }

    /// The 3-D scenario of run `index` (a 3-D base).
    pub fn scenario3(&self, index: usize) -> Result<Scenario3, String> {
        let t = self.scenario_table(index)?;
        Scenario3::from_table(&t, &format!("run {index}"), &self.name).map_err(|e| e.to_string())
    }

    /// Run the runs `indices` (e.g. a shard) on `threads` threads (0: all cores), calling
    /// `progress(done)` as runs finish. Records come back in index order.
    pub fn run(&self, indices: &[usize], threads: usize, progress: &(dyn Fn(usize) + Sync)) -> Vec<RunRecord> {
        self.run_counted(indices, threads, progress).0
    }

    /// [`Sweep::run`], and what the SIMD lanes did: how many runs went in lanes and how many on
    /// the scalar path ([`aeroarm_sim::batch::eligible`]).
    pub fn run_counted(
        &self,
        indices: &[usize],
        threads: usize,
        progress: &(dyn Fn(usize) + Sync),
    ) -> (Vec<RunRecord>, LaneStats) {
        let done = AtomicUsize::new(0);
        let out = std::sync::Mutex::new(Vec::with_capacity(indices.len()));
        let stats = self.run_each(indices, threads, &|| false, &|r| {
            out.lock().unwrap_or_else(|e| e.into_inner()).push(r);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        });
        let mut recs = out.into_inner().unwrap_or_else(|e| e.into_inner());
        recs.sort_by_key(|r| r.index);
        (recs, stats)
    }

    /// Run the runs `indices` on `threads` threads (0: all cores), handing each record to
    /// `on_record` as soon as its run finishes (in completion order, not index order). Once
    /// `stop()` is true no run starts and the runs under way are abandoned (their records are
    /// not handed over): every record handed over is complete.
    ///
    /// The runs go [`LANE_CHUNK`] at a time to a worker, which advances them in the SIMD lanes of
    /// their plant family where the configuration allows ([`aeroarm_sim::batch`]: planar and
    /// 3-D); a run's record is the one it gets alone ([`Sweep::run_one`]), bit for bit, so the
    /// result does not depend on the threads, the shards or the chunks. Returns what the lanes
    /// did.
    pub fn run_each(
        &self,
        indices: &[usize],
        threads: usize,
        stop: &(dyn Fn() -> bool + Sync),
        on_record: &(dyn Fn(RunRecord) + Sync),
    ) -> LaneStats {
        let stats = std::sync::Mutex::new(LaneStats::default());
        let work = || {
            indices.par_chunks(LANE_CHUNK).for_each(|chunk| {
                if stop() {
                    return;
                }
                let runs: Vec<(&Sweep, usize)> = chunk.iter().map(|&i| (self, i)).collect();
                let s = run_together(&runs, stop, &mut |_, r| on_record(r));
                *stats.lock().unwrap_or_else(|e| e.into_inner()) += s;
            })
        };
        match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(pool) => pool.install(work),
            Err(_) => work(),
        }
        stats.into_inner().unwrap_or_else(|e| e.into_inner())
    }

    /// Run one index.
    pub fn run_one(&self, index: usize) -> RunRecord {
        self.run_one_until(index, &|| false).expect("never stopped")
    }

    /// Run one index, abandoning it (None) as soon as `stop()` is true.
    pub(crate) fn run_one_until(&self, index: usize, stop: &dyn Fn() -> bool) -> Option<RunRecord> {
        let outcome = match self.family() {
            Family::Planar => run_alone_of::<Planar>(self, index, stop),
            Family::Spatial => run_alone_of::<Spatial>(self, index, stop),
            Family::Multirotor => run_alone_of::<Multirotor>(self, index, stop),
        };
        self.judge(self.fresh_record(index), outcome)
    }

    /// The record of run `index` before it runs.
    fn fresh_record(&self, index: usize) -> RunRecord {
        let (g, j, seed, vals) = self.values(index);
        let params = vals.iter().map(|(_, v)| value_text(v)).collect();
        RunRecord {
            index,
            grid_index: g,
            sample: j,
            seed: seed >> 1,
            params,
            status: String::new(),
            pass: false,
            reason: String::new(),
            metrics: vec![f64::NAN; METRICS.len()],
        }
    }

    /// The finished record of a run from how it went: its metrics, status and verdict (None: it
    /// was abandoned because `stop()` became true).
    fn judge(&self, mut rec: RunRecord, outcome: Ran) -> Option<RunRecord> {
        let crit = self.file.criteria;
        let report = match outcome {
            Ran::Done(o) => o,
            Ran::Stopped => return None,
            Ran::Failed { status, reason } => {
                rec.status = status.into();
                rec.reason = reason;
                return Some(rec);
            }
        };
        let (pos_after, tilt_after) = (report.pos_after, report.tilt_after);
        rec.metrics = report.metrics.to_vec();
        let mt = &report;
        let mut fails = Vec::new();
        match &report.stop {
            Some(s) => {
                rec.status = s.kind.as_str().into();
                let what = match s.kind {
                    StopKind::Diverged => "diverged",
                    StopKind::Crashed => "crashed",
                    StopKind::Limit => "left the envelope",
                    StopKind::Disconnected => "lost its peer",
                };
                fails.push(format!("{what} at t = {:.3} s: {}", s.t, s.reason));
            }
            None => rec.status = "ok".into(),
        }
        if report.t_end < crit.after && (crit.max_position_error.is_some() || crit.max_abs_theta.is_some()) {
            fails.push(format!("ended at t = {:.3} s, before criteria.after = {} s", report.t_end, crit.after));
        }
        let mut bound = |name: &str, value: f64, limit: Option<f64>, upper: bool| {
            // NaN: never measured (the run ended before `after`), reported above
            if let (Some(l), false) = (limit, value.is_nan()) {
                let ok = if upper { value <= l } else { value >= l };
                if !ok {
                    fails.push(format!("{name} = {value:.4} {} {l}", if upper { ">" } else { "<" }));
                }
            }
        };
        bound("max_position_error_after", pos_after, crit.max_position_error, true);
        bound("max_abs_theta_after", tilt_after, crit.max_abs_theta, true);
        bound("max_arm_force", mt.max_arm_force, crit.max_arm_force, true);
        bound("time_in_contact", mt.time_in_contact, crit.min_time_in_contact, false);
        let never_in_contact = crit.max_force_rmse.is_some() && mt.force_rmse.is_none();
        bound("force_rmse", mt.force_rmse.unwrap_or(f64::NAN), crit.max_force_rmse, true);
        bound("final_position_error", mt.final_position_error, crit.max_final_position_error, true);
        if never_in_contact {
            fails.push("never in contact (no contact force to compare with f_c*)".into());
        }
        if crit.contact_at_end && !report.final_in_contact {
            fails.push("lost contact with the wall".into());
        }
        if crit.steady_contact_at_end && !mt.steady_contact_at_end {
            fails.push("not in steady contact at the end".into());
        }
        rec.pass = fails.is_empty();
        rec.reason = fails.join("; ");
        Some(rec)
    }
}

/// What one run gave, for the criteria and runs.csv: the same numbers for a planar and a 3-D run
/// (in 3-D: errors are |p - p*|, the tilt is the angle between z_b and z, the arm force is
/// |[f_e, f_l, f_m]|, saturation `F` is the larger of F_x's and F_y's).
struct Outcome {
    t_end: f64,
    stop: Option<aeroarm_sim::runner::Stop>,
    final_in_contact: bool,
    pos_after: f64,
    tilt_after: f64,
    max_arm_force: f64,
    time_in_contact: f64,
    force_rmse: Option<f64>,
    final_position_error: f64,
    steady_contact_at_end: bool,
    /// In [`METRICS`] order.
    metrics: [f64; METRICS.len()],
}

/// How a run went: done, abandoned (`stop()`), or failed before a report (its status, reason).
enum Ran {
    Done(Box<Outcome>),
    Stopped,
    Failed { status: &'static str, reason: String },
}

impl Outcome {
    /// The outcome of a run of any family from its report, its metrics' common part, its tilt
    /// after `after` (planar |theta|, 3-D and multirotor the angle between z_b and z) and its
    /// saturation in runs.csv's order `[fraction T, F, f_e, f_m, seconds T, F, f_m, f_e]`.
    fn of<F: aeroarm_sim::engine::RunFamily, const M: usize>(
        report: &RunReport<F>,
        mt: &CommonMetrics<M>,
        tilt_after: Option<f64>,
        [st, sf, se, sm, tt, tf, tm, te]: [f64; 8],
    ) -> Ran {
        // a metric that was never measured (the run ended before `after`) is NaN, not 0
        let (pos_after, tilt_after) = (mt.max_position_error_after.unwrap_or(f64::NAN), tilt_after.unwrap_or(f64::NAN));
        Ran::Done(Box::new(Outcome {
            t_end: report.t_end,
            stop: report.stop.clone(),
            final_in_contact: report.final_in_contact,
            pos_after,
            tilt_after,
            max_arm_force: mt.max_arm_force,
            time_in_contact: mt.time_in_contact,
            force_rmse: mt.force_error.rms(),
            final_position_error: mt.final_position_error,
            steady_contact_at_end: mt.steady_contact_since.is_some(),
            metrics: [
                report.t_end,
                mt.max_position_error,
                pos_after,
                mt.final_position_error,
                tilt_after,
                mt.max_arm_force,
                mt.max_f_c,
                mt.time_in_contact,
                if report.final_in_contact { 1.0 } else { 0.0 },
                st,
                sf,
                se,
                sm,
                tt,
                tf,
                tm,
                te,
                mt.contact_releases as f64,
                mt.force_error.rms().unwrap_or(f64::NAN),
                mt.peak_impact_force,
                mt.time_to_steady_contact().unwrap_or(f64::NAN),
                mt.arm_energy,
            ],
        }))
    }
}

/// A scenario that does not load, as a run's outcome.
fn invalid(e: String) -> Ran {
    Ran::Failed { status: "invalid", reason: e.replace('\n', " ") }
}

/// Run `model` of any family alone (not in lanes) to its report, or how it went without one.
fn run_alone<F: aeroarm_sim::engine::RunFamily, C: aeroarm_core::control::Controller<F>>(
    model: &Model<F, C>,
    stop: &dyn Fn() -> bool,
) -> Result<RunReport<F>, Ran> {
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_model(model, &mut StopRecorder(stop), &mut |_| {})
    }));
    caught(outcome, stop)
}

/// A run's report, or how it went without one (abandoned, an error, a panic).
fn caught<T>(
    outcome: std::thread::Result<Result<T, aeroarm_sim::runner::RunError>>,
    stop: &dyn Fn() -> bool,
) -> Result<T, Ran> {
    match outcome {
        Ok(Ok(r)) => Ok(r),
        Ok(Err(_)) if stop() => Err(Ran::Stopped),
        Ok(Err(e)) => Err(Ran::Failed { status: "error", reason: e.to_string() }),
        Err(_) => Err(Ran::Failed {
            status: "panic",
            reason: "the run panicked (a bug: please report it with this sweep)".into(),
        }),
    }
}

/// Run `runs` (run `i` of sweep `s` each) in lanes, [`LANE_CHUNK`] at a time on the current rayon
/// pool; the records in the order of `runs`.
pub(crate) fn run_all(runs: &[(&Sweep, usize)]) -> Vec<RunRecord> {
    let chunks: Vec<Vec<RunRecord>> = runs
        .par_chunks(LANE_CHUNK)
        .map(|chunk| {
            let mut out: Vec<Option<RunRecord>> = vec![None; chunk.len()];
            run_together(chunk, &|| false, &mut |k, r| out[k] = Some(r));
            out.into_iter().map(|r| r.expect("every run is handed over when nothing stops")).collect()
        })
        .collect();
    chunks.into_iter().flatten().collect()
}

/// A recorder that drops the rows and fails once `stop()` is true (to abandon a run).
struct StopRecorder<'a>(&'a dyn Fn() -> bool);

impl<R> Recorder<R> for StopRecorder<'_> {
    fn record(&mut self, _row: &R) -> std::io::Result<()> {
        if (self.0)() {
            Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "the sweep was stopped"))
        } else {
            Ok(())
        }
    }
}

/// Success statistics of a set of records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tally {
    /// Runs.
    pub runs: usize,
    /// Passed.
    pub passed: usize,
}

impl Tally {
    /// passed / runs (NaN for no runs).
    pub fn rate(&self) -> f64 {
        if self.runs == 0 {
            f64::NAN
        } else {
            self.passed as f64 / self.runs as f64
        }
    }
    fn add(&mut self, pass: bool) {
        self.runs += 1;
        self.passed += pass as usize;
    }
}

/// Success per value of one parameter column: `(key, [(value, tally)])`.
pub type ValueTallies = (String, Vec<(String, Tally)>);

/// Success per grid point (index = grid_index), and per value of each parameter column that has
/// few distinct values (the grid axes): `(key, [(value, tally)])`.
pub fn tallies(keys: &[String], records: &[RunRecord], grid_points: usize) -> (Vec<Tally>, Vec<ValueTallies>) {
    let mut per_point = vec![Tally::default(); grid_points];
    for r in records {
        if let Some(t) = per_point.get_mut(r.grid_index) {
            t.add(r.pass);
        }
    }
    let mut per_axis = Vec::new();
    for (c, k) in keys.iter().enumerate() {
        let mut vals: Vec<(String, Tally)> = Vec::new();
        for r in records {
            match vals.iter_mut().find(|(v, _)| *v == r.params[c]) {
                Some((_, t)) => t.add(r.pass),
                None => {
                    let mut t = Tally::default();
                    t.add(r.pass);
                    vals.push((r.params[c].clone(), t));
                }
            }
            if vals.len() > 64 {
                break;
            }
        }
        if vals.len() <= 64 {
            per_axis.push((k.clone(), vals));
        }
    }
    (per_point, per_axis)
}
