//! `aeroarm bench`: glue around `aeroarm_sweep::bench` (the plan, the runs, the table) that
//! writes the result files.

use crate::error::CliError;
use crate::output::{self, write_atomic};
use aeroarm_plot::bench::{BenchData, BenchMetric};
use aeroarm_sweep::bench::{parse_records_csv, records_csv, run_metric, table_of, Bench, BenchRecord, Cell, Phase};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Run a bench into `out`.
pub fn cmd_bench(
    path: &Path,
    out: &Path,
    threads: usize,
    shard: Option<(usize, usize)>,
    force: bool,
) -> Result<(), CliError> {
    let bench = Bench::load(path).map_err(CliError::Input)?;
    output::prepare_dir(out, output::Kind::Bench, force)?;
    let io = |what: &str, e: std::io::Error| CliError::Io(format!("{what} {}: {e}", out.display()));
    let t0 = std::time::Instant::now();
    let tuning_runs = bench.run_tuning(threads);
    let tuning = bench.choose(&tuning_runs);
    if bench.tunes() {
        write_atomic(&out.join("tuning.csv"), bench.csv(&tuning_runs).as_bytes())
            .map_err(|e| io("cannot write into", e))?;
    }
    let records = bench.run_test(&tuning, threads, shard);
    let labels = bench.labels();
    let controllers: Vec<_> = bench
        .file
        .controllers
        .iter()
        .zip(&tuning)
        .zip(&labels)
        .map(|((c, t), label)| {
            json!({
                "label": label,
                "kind": c.kind,
                "set": c.set,
                "chosen_candidate": t.chosen,
                "chosen": c.tune.get(t.chosen),
                "tuning_scores": t.scores.iter().map(|(rate, rmse)| json!({"success_rate": rate, "force_rmse": rmse})).collect::<Vec<_>>(),
            })
        })
        .collect();
    // what identifies the bench (the same in every shard; `bench-merge` compares it)
    let head = json!({
        "bench": bench.name,
        "fingerprint": bench.fingerprint,
        "seed": bench.file.seed,
        "samples": bench.file.samples,
        "train_samples": bench.file.train_samples,
        "candidates": bench.candidates(),
        "tuned": bench.tunes(),
        "test_runs": bench.test_runs(),
        "shard": shard.map(|(k, n)| format!("{k}/{n}")),
        "tasks": bench.task_names(),
        "controllers": controllers,
    });
    let head = Head::of(head).map_err(|e| CliError::Io(format!("results.json: {e}")))?;
    write_results(out, &head, &records)?;
    let passed = records.iter().filter(|r| r.run.pass).count();
    eprintln!(
        "{}: {} tuning + {} test runs in {:.1} s; {passed} of {} test runs passed -> {}",
        bench.name,
        tuning_runs.len(),
        records.len(),
        t0.elapsed().as_secs_f64(),
        records.len(),
        out.join("results.md").display()
    );
    Ok(())
}

/// results.json without its table: the bench's identity and its controllers' tuning, and what
/// results.md's heading needs.
struct Head {
    value: Value,
    name: String,
    fingerprint: String,
    seed: u64,
    samples: usize,
    train_samples: usize,
    candidates: usize,
    tuned: bool,
    test_runs: usize,
    tasks: Vec<String>,
    labels: Vec<String>,
}

impl Head {
    /// Read the fields back from the JSON value (as written by `cmd_bench`, or read from a
    /// shard's results.json).
    fn of(value: Value) -> Result<Self, String> {
        if value["fingerprint"].is_null() {
            return Err("no `fingerprint`".into());
        }
        let s = |k: &str| value[k].as_str().map(String::from).ok_or(format!("no `{k}` string"));
        let u = |k: &str| value[k].as_u64().ok_or(format!("no `{k}` number"));
        let strings = |v: &Value, what: &str| -> Result<Vec<String>, String> {
            v.as_array()
                .ok_or(format!("no `{what}` list"))?
                .iter()
                .map(|x| x.as_str().map(String::from).ok_or(format!("`{what}` holds a non-string")))
                .collect()
        };
        let labels: Vec<String> = value["controllers"]
            .as_array()
            .ok_or("no `controllers` list")?
            .iter()
            .map(|c| c["label"].as_str().map(String::from).ok_or("a controller without a `label`".to_string()))
            .collect::<Result<_, _>>()?;
        Ok(Head {
            name: s("bench")?,
            fingerprint: s("fingerprint")?,
            seed: u("seed")?,
            samples: u("samples")? as usize,
            train_samples: u("train_samples")? as usize,
            candidates: u("candidates")? as usize,
            tuned: value["tuned"].as_bool().ok_or("no `tuned` flag")?,
            test_runs: u("test_runs")? as usize,
            tasks: strings(&value["tasks"], "tasks")?,
            labels,
            value,
        })
    }
}

/// Write results.csv, results.md, results.json and the figures of the test `records` (in plan
/// order) of the bench `head` describes.
fn write_results(out: &Path, head: &Head, records: &[BenchRecord]) -> Result<(), CliError> {
    let io = |e: std::io::Error| CliError::Io(format!("cannot write into {}: {e}", out.display()));
    let table = table_of(&head.tasks, &head.labels, records);
    write_atomic(&out.join("results.csv"), records_csv(&head.tasks, &head.labels, records).as_bytes()).map_err(io)?;
    let mut value = head.value.clone();
    value["table"] = serde_json::to_value(&table).map_err(|e| CliError::Io(e.to_string()))?;
    let mut text = serde_json::to_string_pretty(&value).map_err(|e| CliError::Io(e.to_string()))?;
    text.push('\n');
    aeroarm_plot::bench::draw_bench(&figure_data(head, records), out)
        .map_err(|e| CliError::Io(format!("cannot draw the bench's figures into {}: {e}", out.display())))?;
    write_atomic(&out.join("results.md"), markdown(head, &table).as_bytes()).map_err(io)?;
    write_atomic(&out.join("results.json"), text.as_bytes()).map_err(io)?;
    Ok(())
}

/// The metrics drawn as box plots: runs.csv name (`saturated_s`: the four actuators' sum), name,
/// unit.
const BOX_METRICS: [(&str, &str, &str); 6] = [
    ("force_rmse", "force RMSE", "N"),
    ("peak_impact_force", "peak impact force", "N"),
    ("time_to_steady_contact", "time to steady contact", "s"),
    ("final_position_error", "final position error", "m"),
    ("saturated_s", "saturated time (sum of the actuators)", "s"),
    ("arm_energy", "arm energy", "J"),
];

/// The figures' data: per metric, task and controller the runs' values, and the success counts.
fn figure_data(head: &Head, records: &[BenchRecord]) -> BenchData {
    let (nt, nc) = (head.tasks.len(), head.labels.len());
    let mut success = vec![vec![(0usize, 0usize); nc]; nt];
    for r in records {
        let s = &mut success[r.task][r.controller];
        s.0 += r.run.pass as usize;
        s.1 += 1;
    }
    let metrics = BOX_METRICS
        .iter()
        .map(|(key, name, unit)| {
            let mut values = vec![vec![Vec::new(); nc]; nt];
            for r in records {
                values[r.task][r.controller].push(run_metric(&r.run, key));
            }
            BenchMetric { stem: format!("box_{key}"), name: name.to_string(), unit: unit.to_string(), values }
        })
        .collect();
    BenchData { name: head.name.clone(), tasks: head.tasks.clone(), controllers: head.labels.clone(), metrics, success }
}

fn num(v: f64, digits: usize) -> String {
    if v.is_nan() {
        "–".into()
    } else {
        format!("{v:.digits$}")
    }
}

/// results.md: one table per task.
fn markdown(head: &Head, table: &[Cell]) -> String {
    let mut s = format!(
        "# Bench `{}`\n\nSeed {}, {} test samples per task{}. Medians over the runs (– where no run measured it).\n",
        head.name,
        head.seed,
        head.samples,
        if head.tuned {
            format!(
                ", each controller tuned over {} candidates on {} training samples per task",
                head.candidates, head.train_samples
            )
        } else {
            String::new()
        }
    );
    for task in &head.tasks {
        let _ = write!(
            s,
            "\n## {}\n\n| controller | success | force RMSE [N] | peak impact [N] | time to steady contact [s] | contact losses | final position error [m] | saturated [s] | arm energy [J] |\n|---|---|---|---|---|---|---|---|---|\n",
            task
        );
        for c in table.iter().filter(|c| &c.task == task) {
            let _ = writeln!(
                s,
                "| {} | {}/{} | {} | {} | {} | {} | {} | {} | {} |",
                c.controller,
                c.successes,
                c.runs,
                num(c.force_rmse, 3),
                num(c.peak_impact_force, 3),
                num(c.time_to_steady_contact, 2),
                num(c.contact_releases, 0),
                num(c.final_position_error, 4),
                num(c.saturated_s, 2),
                num(c.arm_energy, 3)
            );
        }
    }
    s
}

/// `aeroarm bench-merge`: join the output directories of shards of one bench into the result
/// the unsharded run writes. Refuses (exit 2) directories that are not bench results, shards of
/// different benches (their results.json identity or tuning.csv differ), and shards that
/// overlap or leave test runs missing.
pub fn cmd_bench_merge(dirs: &[PathBuf], out: &Path, force: bool) -> Result<(), CliError> {
    let input = CliError::Input;
    let mut first: Option<(Head, Option<String>, &Path)> = None;
    let mut slots: Vec<Option<(BenchRecord, usize)>> = Vec::new();
    let mut shards = Vec::new();
    for (d, dir) in dirs.iter().enumerate() {
        let dp = dir.display();
        let read = |name: &str| {
            std::fs::read_to_string(dir.join(name))
                .map_err(|e| input(format!("{dp} is not an aeroarm bench result: cannot read its {name}: {e}")))
        };
        let json: Value = serde_json::from_str(&read("results.json")?)
            .map_err(|e| input(format!("{dp}/results.json: not JSON: {e}")))?;
        let head = Head::of(json).map_err(|e| {
            input(format!(
                "{dp}/results.json: {e}: not the results.json of an aeroarm bench that records its identity (rerun the shard with this aeroarm)"
            ))
        })?;
        shards.push(head.value["shard"].as_str().unwrap_or("unsharded").to_string());
        let tuning = if head.tuned { Some(read("tuning.csv")?) } else { None };
        if let Some((h0, t0, dir0)) = &first {
            let identity = |v: &Value| {
                let mut v = v.clone();
                v["shard"] = Value::Null;
                v["table"] = Value::Null;
                v
            };
            if h0.fingerprint != head.fingerprint || identity(&h0.value) != identity(&head.value) {
                return Err(input(format!(
                    "{dp} is not a shard of the same bench as {}: bench `{}` (fingerprint {}) against `{}` (fingerprint {}); merge only shards of one bench file run with the same aeroarm",
                    dir0.display(),
                    head.name,
                    head.fingerprint,
                    h0.name,
                    h0.fingerprint
                )));
            }
            if *t0 != tuning {
                return Err(input(format!(
                    "{dp}/tuning.csv differs from {}'s: the shards' tuning runs disagree, so they are not shards of one bench run",
                    dir0.display()
                )));
            }
        } else {
            slots = vec![None; head.test_runs];
        }
        let (tasks, labels, samples) = (&head.tasks, &head.labels, head.samples);
        let records = parse_records_csv(&read("results.csv")?, tasks, labels, samples)
            .map_err(|e| input(format!("{dp}/results.csv: {e}")))?;
        for r in records {
            if r.phase != Phase::Test {
                return Err(input(format!("{dp}/results.csv holds a tuning row: not a bench's results.csv")));
            }
            let what =
                format!("task {:?}, controller {:?}, sample {}", tasks[r.task], labels[r.controller], r.run.sample);
            let i = r.run.index;
            match slots.get_mut(i) {
                None => {
                    return Err(input(format!(
                        "{dp}/results.csv: {what} is beyond the bench's {} test runs",
                        head.test_runs
                    )))
                }
                Some(Some((_, other))) => {
                    return Err(input(format!(
                        "{dp} and {} both hold the test run of {what}: the shards overlap (merge each shard once)",
                        dirs[*other].display()
                    )))
                }
                Some(slot) => *slot = Some((r, d)),
            }
        }
        if first.is_none() {
            first = Some((head, tuning, dir.as_path()));
        }
    }
    let Some((mut head, tuning, _)) = first else {
        return Err(input("bench-merge needs at least one shard directory".into()));
    };
    let missing: Vec<usize> = slots.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(i, _)| i).collect();
    if let Some(&i) = missing.first() {
        let (nc, ns) = (head.labels.len(), head.samples);
        return Err(input(format!(
            "the shards given ({}) hold {} of the bench's {} test runs; missing {} (the first: task {:?}, controller {:?}, sample {}): add the missing shards' directories",
            shards.join(", "),
            slots.len() - missing.len(),
            slots.len(),
            missing.len(),
            head.tasks[i / (nc * ns)],
            head.labels[(i / ns) % nc],
            i % ns
        )));
    }
    let records: Vec<BenchRecord> = slots.into_iter().map(|s| s.expect("none missing").0).collect();
    head.value["shard"] = Value::Null;
    output::prepare_dir(out, output::Kind::Bench, force)?;
    if let Some(t) = &tuning {
        write_atomic(&out.join("tuning.csv"), t.as_bytes())
            .map_err(|e| CliError::Io(format!("cannot write into {}: {e}", out.display())))?;
    }
    write_results(out, &head, &records)?;
    eprintln!(
        "{}: merged {} shards ({}), {} test runs -> {}",
        head.name,
        dirs.len(),
        shards.join(", "),
        records.len(),
        out.join("results.md").display()
    );
    Ok(())
}
