//! `aeroarm bench`: glue around `aeroarm_sweep::bench` (the plan, the runs, the table) that
//! writes the result files.

use crate::error::CliError;
use crate::output::{self, write_atomic};
use aeroarm_sweep::bench::{Bench, Cell};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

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
    let table = bench.table(&records);
    write_atomic(&out.join("results.csv"), bench.csv(&records).as_bytes()).map_err(|e| io("cannot write into", e))?;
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
    let value = json!({
        "bench": bench.name,
        "seed": bench.file.seed,
        "samples": bench.file.samples,
        "train_samples": bench.file.train_samples,
        "shard": shard.map(|(k, n)| format!("{k}/{n}")),
        "tasks": bench.file.tasks.iter().map(|t| &t.name).collect::<Vec<_>>(),
        "controllers": controllers,
        "table": table,
    });
    let mut text = serde_json::to_string_pretty(&value).map_err(|e| CliError::Io(e.to_string()))?;
    text.push('\n');
    write_atomic(&out.join("results.md"), markdown(&bench, &table).as_bytes())
        .map_err(|e| io("cannot write into", e))?;
    write_atomic(&out.join("results.json"), text.as_bytes()).map_err(|e| io("cannot write into", e))?;
    let passed: usize = table.iter().map(|c| c.successes).sum();
    let runs: usize = table.iter().map(|c| c.runs).sum();
    eprintln!(
        "{}: {} tuning + {} test runs in {:.1} s; {passed} of {runs} test runs passed -> {}",
        bench.name,
        tuning_runs.len(),
        records.len(),
        t0.elapsed().as_secs_f64(),
        out.join("results.md").display()
    );
    Ok(())
}

fn num(v: f64, digits: usize) -> String {
    if v.is_nan() {
        "–".into()
    } else {
        format!("{v:.digits$}")
    }
}

/// results.md: one table per task.
fn markdown(bench: &Bench, table: &[Cell]) -> String {
    let mut s = format!(
        "# Bench `{}`\n\nSeed {}, {} test samples per task{}. Medians over the runs (– where no run measured it).\n",
        bench.name,
        bench.file.seed,
        bench.file.samples,
        if bench.tunes() {
            format!(
                ", each controller tuned over {} candidates on {} training samples per task",
                bench.candidates(),
                bench.file.train_samples
            )
        } else {
            String::new()
        }
    );
    for task in &bench.file.tasks {
        let _ = write!(
            s,
            "\n## {}\n\n| controller | success | force RMSE [N] | peak impact [N] | time to steady contact [s] | contact losses | final position error [m] | saturated [s] | arm energy [J] |\n|---|---|---|---|---|---|---|---|---|\n",
            task.name
        );
        for c in table.iter().filter(|c| c.task == task.name) {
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
