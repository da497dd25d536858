//! The interaction-control benchmark (`aeroarm bench BENCH.toml --out DIR`, docs/benchmark.md):
//! controllers × tasks × seeded samples, with the same tuning budget for every controller.
//!
//! A bench file names controllers (a `controller.kind` plus settings, and `tune`: candidate
//! settings, the same number for every controller) and tasks (a base scenario, settings,
//! randomized parameters drawn as in a sweep's Monte Carlo, pass criteria). It runs in two
//! phases:
//! 1. **Tuning**, on the training seed set: every candidate of every controller on every task's
//!    `train_samples` samples. A controller's score is its mean success rate over the tasks, ties
//!    broken by the lower mean of the tasks' median force RMSE, then by the earlier candidate.
//! 2. **Evaluation**, on the test seed set (disjoint from the training set): every controller
//!    with its chosen candidate on every task's `samples` samples.
//!
//! Each (task, controller, candidate) is a [`Sweep`] of the task's base with the controller's
//! settings, so that samples, seeds, validation and metrics are a sweep's. Every controller sees
//! the same samples (same walls, gusts and noise) on a task. Results are in a fixed order and
//! every run is independent, so they are identical for any thread count and shard split.

use crate::{mix, Criteria, MonteCarlo, Parameter, RunRecord, Sweep, SweepFile, METRICS};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// A bench file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchFile {
    /// Free text; defaults to the file stem.
    pub name: Option<String>,
    /// The bench's seed: the test seed set is derived from it, the training set from
    /// `mix(seed ^ TRAINING)`.
    #[serde(default)]
    pub seed: u64,
    /// Test samples per task.
    pub samples: usize,
    /// Training samples per task for the tuning run (0: no tuning; the first candidate, or the
    /// controller's own settings, is used).
    #[serde(default)]
    pub train_samples: usize,
    /// The controllers.
    #[serde(rename = "controller")]
    pub controllers: Vec<ControllerEntry>,
    /// The tasks.
    #[serde(rename = "task")]
    pub tasks: Vec<TaskEntry>,
}

/// One controller of a bench.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerEntry {
    /// `controller.kind`.
    pub kind: String,
    /// Name in the results (defaults to the kind).
    pub label: Option<String>,
    /// Settings by dotted scenario key, on every task (e.g. `"controller.integral.ki" = 4.0`).
    #[serde(default)]
    pub set: Table,
    /// Candidate settings for the tuning run (dotted keys); every controller gets the same number.
    #[serde(default)]
    pub tune: Vec<Table>,
}

/// One task of a bench.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskEntry {
    /// Name in the results.
    pub name: String,
    /// Base scenario, relative to the bench file.
    pub base: String,
    /// Settings by dotted key, for every controller.
    #[serde(default)]
    pub set: Table,
    /// Randomized parameters (as a sweep's `[[monte_carlo.parameters]]`).
    #[serde(default)]
    pub parameters: Vec<Parameter>,
    /// Pass criteria (a sweep's `[criteria]`).
    #[serde(default)]
    pub criteria: Criteria,
}

/// Seed-set selector mixed into the bench seed for the training set.
const TRAINING: u64 = 0x7EA1_5EED;

/// Which seed set a run belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The tuning run (training seeds).
    Tuning,
    /// The evaluation (test seeds).
    Test,
}

impl Phase {
    /// `tuning` or `test`.
    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Tuning => "tuning",
            Phase::Test => "test",
        }
    }
}

/// A loaded, validated bench.
#[derive(Clone, Debug)]
pub struct Bench {
    /// Name.
    pub name: String,
    /// The file.
    pub file: BenchFile,
    /// What identifies the bench: FNV-1a 64 (hex) of the bench file's text and every task's base
    /// scenario text. Shards of one bench have the same; `aeroarm bench-merge` refuses others.
    pub fingerprint: String,
    /// `sweeps[task][controller][candidate]` for the test set, and the same on the training set.
    test: Vec<Vec<Vec<Sweep>>>,
    train: Vec<Vec<Vec<Sweep>>>,
}

/// One run of a bench, with its place in the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchRecord {
    /// Tuning or test.
    pub phase: Phase,
    /// Task index.
    pub task: usize,
    /// Controller index.
    pub controller: usize,
    /// Candidate index (0 without tuning).
    pub candidate: usize,
    /// The run (its `sample`, `seed`, `params` are the sample's: equal across controllers).
    pub run: RunRecord,
}

/// A controller's tuning outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Tuning {
    /// Candidate chosen.
    pub chosen: usize,
    /// Per candidate: (mean success rate over tasks, mean of the median force RMSE over the tasks
    /// that measure one; NaN when none does).
    pub scores: Vec<(f64, f64)>,
}

impl Bench {
    /// Read a bench file and its tasks' base scenarios; check every run of both phases.
    pub fn load(path: &Path) -> Result<Self, String> {
        let p = path.display();
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read bench {p}: {e}"))?;
        let file: BenchFile = toml::from_str(&text)
            .map_err(|e| format!("{p}: {}", aeroarm_sim::scenario::toml_error_message(&text, &e)))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Self::new(file, dir, &stem, &text).map_err(|e| format!("{p}: {e}"))
    }

    /// Build from a parsed file; task bases are relative to `dir`; `text` (the bench file's)
    /// locates problems.
    pub fn new(file: BenchFile, dir: &Path, default_name: &str, text: &str) -> Result<Self, String> {
        if file.controllers.is_empty() || file.tasks.is_empty() {
            return Err("a bench needs at least one [[controller]] and one [[task]]".into());
        }
        if file.samples == 0 || file.samples > 1_000_000 {
            return Err(format!("samples = {}: must be in [1, 1000000]", file.samples));
        }
        let budget = file.controllers[0].tune.len();
        for c in &file.controllers {
            if c.tune.len() != budget {
                return Err(format!(
                    "controller {:?} has {} tuning candidates, controller {:?} has {budget}: every controller gets the same tuning budget",
                    label(c),
                    c.tune.len(),
                    label(&file.controllers[0])
                ));
            }
        }
        let mut labels: Vec<String> = file.controllers.iter().map(|c| label(c).to_string()).collect();
        labels.sort();
        labels.dedup();
        if labels.len() != file.controllers.len() {
            return Err("two controllers share a label: give each a distinct `label`".into());
        }
        let candidates = budget.max(1);
        let mut hash = Fnv::default();
        hash.write(text.as_bytes());
        let mut test = Vec::new();
        let mut train = Vec::new();
        for task in &file.tasks {
            let base_path: PathBuf = dir.join(&task.base);
            let base_text = std::fs::read_to_string(&base_path)
                .map_err(|e| format!("task {:?}: cannot read its base {}: {e}", task.name, base_path.display()))?;
            hash.write(&[0]);
            hash.write(base_text.as_bytes());
            let (mut te, mut tr) = (Vec::new(), Vec::new());
            for c in &file.controllers {
                let (mut ce, mut cr) = (Vec::new(), Vec::new());
                for k in 0..candidates {
                    let mut set = task.set.clone();
                    set.insert("controller.kind".into(), Value::String(c.kind.clone()));
                    set.extend(c.set.clone());
                    if let Some(cand) = c.tune.get(k) {
                        set.extend(cand.clone());
                    }
                    let sweep_of = |seed: u64, samples: usize| {
                        let f = SweepFile {
                            name: Some(format!("{}/{}", task.name, label(c))),
                            base: task.base.clone(),
                            seed,
                            set: set.clone(),
                            grid: Vec::new(),
                            monte_carlo: Some(MonteCarlo { samples, parameters: task.parameters.clone() }),
                            criteria: task.criteria,
                        };
                        let s = Sweep::new(f, &base_text, base_path.clone(), default_name)
                            .map_err(|e| format!("task {:?}, controller {:?}: {e}", task.name, label(c)))?;
                        s.check_every_run(text)
                            .map_err(|e| format!("task {:?}, controller {:?}: {e}", task.name, label(c)))?;
                        Ok::<_, String>(s)
                    };
                    // the test set always uses the chosen candidate, which may be any: build all
                    ce.push(sweep_of(file.seed, file.samples)?);
                    if file.train_samples > 0 && budget > 0 {
                        cr.push(sweep_of(mix(file.seed ^ TRAINING), file.train_samples)?);
                    }
                }
                te.push(ce);
                tr.push(cr);
            }
            test.push(te);
            train.push(tr);
        }
        Ok(Self {
            name: file.name.clone().unwrap_or_else(|| default_name.to_string()),
            fingerprint: format!("{:016x}", hash.0),
            file,
            test,
            train,
        })
    }

    /// The tasks' names.
    pub fn task_names(&self) -> Vec<String> {
        self.file.tasks.iter().map(|t| t.name.clone()).collect()
    }

    /// Test runs of the unsharded bench (tasks × controllers × samples).
    pub fn test_runs(&self) -> usize {
        self.file.tasks.len() * self.file.controllers.len() * self.file.samples
    }

    /// The controllers' labels.
    pub fn labels(&self) -> Vec<String> {
        self.file.controllers.iter().map(|c| label(c).to_string()).collect()
    }

    /// Tuning candidates per controller (1 without tuning).
    pub fn candidates(&self) -> usize {
        self.file.controllers[0].tune.len().max(1)
    }

    /// Whether the bench has a tuning phase.
    pub fn tunes(&self) -> bool {
        self.file.train_samples > 0 && !self.file.controllers[0].tune.is_empty()
    }

    /// The tuning runs, in plan order (task, controller, candidate, sample), on `threads`.
    pub fn run_tuning(&self, threads: usize) -> Vec<BenchRecord> {
        if !self.tunes() {
            return Vec::new();
        }
        let mut plan = Vec::new();
        for (t, per_c) in self.train.iter().enumerate() {
            for (c, per_k) in per_c.iter().enumerate() {
                for (k, sweep) in per_k.iter().enumerate() {
                    plan.extend((0..sweep.total()).map(|i| (t, c, k, i)));
                }
            }
        }
        let runs: Vec<(&Sweep, usize)> = plan.iter().map(|&(t, c, k, i)| (&self.train[t][c][k], i)).collect();
        let records = in_pool(threads, || crate::run_all(&runs));
        plan.iter()
            .zip(records)
            .map(|(&(t, c, k, _), run)| BenchRecord { phase: Phase::Tuning, task: t, controller: c, candidate: k, run })
            .collect()
    }

    /// The chosen candidate of every controller from the tuning records (candidate 0 without
    /// tuning).
    pub fn choose(&self, tuning: &[BenchRecord]) -> Vec<Tuning> {
        let n = self.file.controllers.len();
        let tasks = self.file.tasks.len();
        (0..n)
            .map(|c| {
                let scores: Vec<(f64, f64)> = (0..self.candidates())
                    .map(|k| {
                        let mut rate = 0.0;
                        let (mut rmse, mut measured) = (0.0, 0usize);
                        for t in 0..tasks {
                            let runs: Vec<&RunRecord> = tuning
                                .iter()
                                .filter(|r| r.task == t && r.controller == c && r.candidate == k)
                                .map(|r| &r.run)
                                .collect();
                            rate += runs.iter().filter(|r| r.pass).count() as f64 / runs.len().max(1) as f64;
                            // tasks without a force set point measure no force error
                            let f = median(runs.iter().map(|r| metric(r, "force_rmse")));
                            if f.is_finite() {
                                rmse += f;
                                measured += 1;
                            }
                        }
                        let rmse = if measured > 0 { rmse / measured as f64 } else { f64::NAN };
                        (rate / tasks as f64, rmse)
                    })
                    .collect();
                let chosen = if self.tunes() {
                    (0..scores.len())
                        .min_by(|&a, &b| {
                            let (ra, fa) = scores[a];
                            let (rb, fb) = scores[b];
                            // NaN (no force error measured) ranks after any measured one
                            let key = |f: f64| if f.is_nan() { f64::INFINITY } else { f };
                            rb.total_cmp(&ra).then(key(fa).total_cmp(&key(fb))).then(a.cmp(&b))
                        })
                        .unwrap_or(0)
                } else {
                    0
                };
                Tuning { chosen, scores }
            })
            .collect()
    }

    /// Test runs (task, controller, sample) in plan order; `shard = (k, n)` keeps every n-th run
    /// starting at k-1 (1-based k, as in sweeps). The plan index of a record is
    /// `(task * controllers + controller) * samples + sample`.
    pub fn run_test(&self, tuning: &[Tuning], threads: usize, shard: Option<(usize, usize)>) -> Vec<BenchRecord> {
        let nc = self.file.controllers.len();
        let ns = self.file.samples;
        let total = self.file.tasks.len() * nc * ns;
        let plan: Vec<usize> = match shard {
            Some((k, n)) => crate::shard_indices(total, k, n),
            None => (0..total).collect(),
        };
        let of = |i: usize| (i / (nc * ns), (i / ns) % nc, i % ns);
        let runs: Vec<(&Sweep, usize)> = plan
            .iter()
            .map(|&i| {
                let (t, c, j) = of(i);
                (&self.test[t][c][tuning[c].chosen], j)
            })
            .collect();
        let records = in_pool(threads, || crate::run_all(&runs));
        plan.iter()
            .zip(records)
            .map(|(&i, mut run)| {
                let (t, c, _) = of(i);
                run.index = i;
                BenchRecord { phase: Phase::Test, task: t, controller: c, candidate: tuning[c].chosen, run }
            })
            .collect()
    }

    /// results.csv (or tuning.csv) text: one row per run in plan order.
    pub fn csv(&self, records: &[BenchRecord]) -> String {
        records_csv(&self.task_names(), &self.labels(), records)
    }

    /// The per-(task, controller) table of the test records.
    pub fn table(&self, records: &[BenchRecord]) -> Vec<Cell> {
        table_of(&self.task_names(), &self.labels(), records)
    }
}

/// results.csv (or tuning.csv) text of `records` (one row each, in the order given) of a bench
/// with these tasks and controller labels.
pub fn records_csv(tasks: &[String], labels: &[String], records: &[BenchRecord]) -> String {
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    let mut header: Vec<String> =
        ["phase", "task", "controller", "candidate", "sample", "seed", "status", "pass"].map(String::from).to_vec();
    header.extend(METRICS.iter().map(|m| m.to_string()));
    header.push("reason".into());
    w.write_record(&header).expect("memory");
    for r in records {
        let mut f = vec![
            r.phase.as_str().to_string(),
            tasks[r.task].clone(),
            labels[r.controller].clone(),
            r.candidate.to_string(),
            r.run.sample.to_string(),
            r.run.seed.to_string(),
            r.run.status.clone(),
            if r.run.pass { "1" } else { "0" }.into(),
        ];
        f.extend(r.run.metrics.iter().map(|m| format!("{m}")));
        f.push(r.run.reason.clone());
        w.write_record(&f).expect("memory");
    }
    String::from_utf8(w.into_inner().expect("memory")).expect("utf-8")
}

/// The per-(task, controller) table of the test records of a bench with these tasks and
/// controller labels.
pub fn table_of(tasks: &[String], labels: &[String], records: &[BenchRecord]) -> Vec<Cell> {
    let mut out = Vec::new();
    for (t, task) in tasks.iter().enumerate() {
        for (c, lab) in labels.iter().cloned().enumerate() {
            let runs: Vec<&RunRecord> =
                records.iter().filter(|r| r.task == t && r.controller == c).map(|r| &r.run).collect();
            if runs.is_empty() {
                continue;
            }
            let med = |m: &str| median(runs.iter().map(|r| metric(r, m)));
            let sum = |ms: &[&str]| median(runs.iter().map(|r| ms.iter().map(|m| metric(r, m)).sum::<f64>()));
            out.push(Cell {
                task: task.clone(),
                controller: lab,
                runs: runs.len(),
                successes: runs.iter().filter(|r| r.pass).count(),
                force_rmse: med("force_rmse"),
                peak_impact_force: med("peak_impact_force"),
                time_to_steady_contact: med("time_to_steady_contact"),
                contact_releases: med("contact_releases"),
                final_position_error: med("final_position_error"),
                saturated_s: sum(&["saturated_s_T", "saturated_s_F", "saturated_s_f_m", "saturated_s_f_e"]),
                arm_energy: med("arm_energy"),
            });
        }
    }
    out
}

/// Parse results.csv (or tuning.csv) text of a bench with these tasks, controller labels and
/// `samples` test samples per task back into records (what [`records_csv`] wrote: the same text
/// again). A test record's `run.index` is its plan index `(task * controllers + controller) *
/// samples + sample`. Errors name the line and the problem.
pub fn parse_records_csv(
    text: &str,
    tasks: &[String],
    labels: &[String],
    samples: usize,
) -> Result<Vec<BenchRecord>, String> {
    let mut r = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
    let mut rows = r.records();
    let header = rows.next().ok_or("empty file")?.map_err(|e| e.to_string())?;
    let fixed = 8;
    let expect: Vec<String> = ["phase", "task", "controller", "candidate", "sample", "seed", "status", "pass"]
        .iter()
        .map(|s| s.to_string())
        .chain(METRICS.iter().map(|m| m.to_string()))
        .chain(["reason".to_string()])
        .collect();
    if header.iter().ne(expect.iter().map(String::as_str)) {
        return Err("its columns are not those aeroarm bench writes".into());
    }
    let mut out = Vec::new();
    for row in rows {
        let row = row.map_err(|e| e.to_string())?;
        let line = row.position().map_or(0, |p| p.line());
        let bad = |what: &str| format!("line {line}: {what}");
        if row.len() != expect.len() {
            return Err(bad(&format!("{} fields, expected {}", row.len(), expect.len())));
        }
        let phase = match &row[0] {
            "test" => Phase::Test,
            "tuning" => Phase::Tuning,
            p => return Err(bad(&format!("phase {p:?} is neither `test` nor `tuning`"))),
        };
        let task = tasks
            .iter()
            .position(|t| t == &row[1])
            .ok_or_else(|| bad(&format!("task {:?} is not one of the bench's", &row[1])))?;
        let controller = labels
            .iter()
            .position(|c| c == &row[2])
            .ok_or_else(|| bad(&format!("controller {:?} is not one of the bench's", &row[2])))?;
        let int = |i: usize| {
            row[i].parse::<u64>().map_err(|_| bad(&format!("{} {:?} is not a whole number", expect[i], &row[i])))
        };
        let candidate = int(3)? as usize;
        let sample = int(4)? as usize;
        let seed = int(5)?;
        if phase == Phase::Test && sample >= samples {
            return Err(bad(&format!("sample {sample}: the bench has {samples} test samples per task")));
        }
        let metrics = (0..METRICS.len())
            .map(|m| {
                row[fixed + m]
                    .parse::<f64>()
                    .map_err(|_| bad(&format!("{} {:?} is not a number", METRICS[m], &row[fixed + m])))
            })
            .collect::<Result<Vec<f64>, String>>()?;
        let index = if phase == Phase::Test { (task * labels.len() + controller) * samples + sample } else { 0 };
        out.push(BenchRecord {
            phase,
            task,
            controller,
            candidate,
            run: RunRecord {
                index,
                grid_index: 0,
                sample,
                seed,
                params: Vec::new(),
                status: row[6].to_string(),
                pass: &row[7] == "1",
                reason: row[fixed + METRICS.len()].to_string(),
                metrics,
            },
        });
    }
    Ok(out)
}

/// A metric of a run by its runs.csv name (NaN for an unknown name); `saturated_s` is the sum of
/// the four actuators' saturated times, as in the table.
pub fn run_metric(r: &RunRecord, name: &str) -> f64 {
    if name == "saturated_s" {
        return ["saturated_s_T", "saturated_s_F", "saturated_s_f_m", "saturated_s_f_e"]
            .iter()
            .map(|m| metric(r, m))
            .sum();
    }
    metric(r, name)
}

/// FNV-1a, 64 bit: the bench's fingerprint (stable across platforms and versions, unlike std's
/// hasher).
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// One cell of the bench table: a controller on a task (medians over the runs; NaN where no run
/// measured the metric).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Cell {
    /// Task.
    pub task: String,
    /// Controller label.
    pub controller: String,
    /// Runs.
    pub runs: usize,
    /// Runs that passed the task's criteria.
    pub successes: usize,
    /// Median RMS of |f_c - f_c*| in contact \[N\].
    pub force_rmse: f64,
    /// Median peak impact force \[N\].
    pub peak_impact_force: f64,
    /// Median time from first contact to steady contact \[s\].
    pub time_to_steady_contact: f64,
    /// Median number of contact losses.
    pub contact_releases: f64,
    /// Median final UAV position error \[m\].
    pub final_position_error: f64,
    /// Median total time any actuator was saturated (sum over the four) \[s\].
    pub saturated_s: f64,
    /// Median arm energy \[J\].
    pub arm_energy: f64,
}

fn label(c: &ControllerEntry) -> &str {
    c.label.as_deref().unwrap_or(&c.kind)
}

/// A run's metric by its runs.csv name. The names are this module's constants, so one missing
/// from [`METRICS`] is a bug here, not bad input (a silent NaN would hide it in the table).
fn metric(r: &RunRecord, name: &str) -> f64 {
    let i = METRICS.iter().position(|m| *m == name).unwrap_or_else(|| panic!("{name} is not in METRICS"));
    r.metrics[i]
}

/// Median of the finite values (NaN when none).
pub fn median(values: impl Iterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}
