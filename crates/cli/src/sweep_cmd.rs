//! `aeroarm sweep` and `aeroarm merge`: campaigns on the command line.

use crate::error::CliError;
use crate::output;
use aeroarm_plot::campaign::{Campaign, CampaignRun};
use aeroarm_sweep::{merge_runs_csv, parse_runs_csv, runs_csv, shard_indices, tallies, RunRecord, Sweep};
use serde_json::json;
use std::io::IsTerminal;
use std::path::Path;

/// Parse `K/N` (1 <= K <= N).
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s.split_once('/').ok_or_else(|| format!("--shard {s}: expected K/N, e.g. 2/8"))?;
    let k: usize = k.trim().parse().map_err(|_| format!("--shard {s}: K is not a whole number"))?;
    let n: usize = n.trim().parse().map_err(|_| format!("--shard {s}: N is not a whole number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(format!("--shard {s}: need 1 <= K <= N"));
    }
    Ok((k, n))
}

/// What identifies an interrupted sweep in its directory (`sweep.json.partial`, see
/// [`resume_ident`]). `--resume` continues only the same one.
const RESUME_FILE: &str = "sweep.json.partial";

/// FNV-1a (64 bit) of `bytes`, as 16 hex digits: a stable fingerprint of a file's contents.
fn fnv1a(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3));
    format!("{h:016x}")
}

/// The identity of a sweep (or shard) for `--resume`: the campaign file and its base scenario by
/// canonical path, so that `c.toml`, `./c.toml`, `/abs/dir/c.toml` and `sub/../c.toml` are one
/// campaign, and by contents (an edited campaign or base is another sweep); the sweep's
/// definition with the base's canonical path; and the shard.
fn resume_ident(path: &Path, sweep: &Sweep, (k, n): (usize, usize)) -> Result<serde_json::Value, CliError> {
    let id = |p: &Path, what: &str| -> Result<(String, String), CliError> {
        let canon = std::fs::canonicalize(p).map_err(|e| CliError::Io(format!("{what} {}: {e}", p.display())))?;
        let bytes =
            std::fs::read(&canon).map_err(|e| CliError::Io(format!("cannot read {what} {}: {e}", p.display())))?;
        Ok((canon.display().to_string(), fnv1a(&bytes)))
    };
    let (campaign, campaign_fnv) = id(path, "the campaign")?;
    let (base, base_fnv) = id(&sweep.base_path, "the sweep's base")?;
    let mut meta = sweep_meta(sweep);
    meta["base"] = json!(base);
    Ok(json!({
        "campaign": campaign,
        "campaign_fnv1a": campaign_fnv,
        "base": base,
        "base_fnv1a": base_fnv,
        "sweep": meta,
        "shard": format!("{k}/{n}"),
    }))
}

/// Why the interrupted sweep described by `theirs` (its `sweep.json.partial`) is not `ours`, or
/// `None` when it is the same one. `legacy` is the identity an older aeroarm wrote (the sweep's
/// definition as spelled on its command line, and the shard).
fn resume_mismatch(theirs: &serde_json::Value, ours: &serde_json::Value, legacy: &serde_json::Value) -> Option<String> {
    if theirs.get("campaign").is_none() {
        return (theirs != legacy).then(|| {
            format!("its {RESUME_FILE} (from an older aeroarm) describes another sweep or shard, or this campaign spelled another way")
        });
    }
    let s = |v: &serde_json::Value, k: &str| v[k].as_str().unwrap_or("?").to_string();
    if theirs["campaign"] != ours["campaign"] {
        return Some(format!(
            "another sweep: it holds an interrupted run of the campaign {}, not {}",
            s(theirs, "campaign"),
            s(ours, "campaign")
        ));
    }
    if theirs["shard"] != ours["shard"] {
        return Some(format!(
            "it holds shard {} of this campaign, not {} (resume it with --shard {})",
            s(theirs, "shard"),
            s(ours, "shard"),
            s(theirs, "shard")
        ));
    }
    if theirs["campaign_fnv1a"] != ours["campaign_fnv1a"] {
        return Some(format!("the campaign {} changed since the sweep was interrupted", s(ours, "campaign")));
    }
    if theirs["base"] != ours["base"] {
        return Some(format!(
            "the campaign's base scenario is now {}, the interrupted sweep ran {}",
            s(ours, "base"),
            s(theirs, "base")
        ));
    }
    if theirs["base_fnv1a"] != ours["base_fnv1a"] {
        return Some(format!("the base scenario {} changed since the sweep was interrupted", s(ours, "base")));
    }
    (theirs != ours).then(|| format!("its {RESUME_FILE} describes another definition of this sweep"))
}

/// Run a sweep (or one shard of it) into `out`. Rows stream to `runs.csv.partial` as runs finish
/// (each appended, flushed and fsynced); on completion the sorted `runs.csv`, the figures and
/// `summary.json` are written and the partial files removed. `resume` continues an interrupted
/// sweep in `out`: its finished rows are kept and only the missing runs run.
pub fn cmd_sweep(
    path: &Path,
    out: &Path,
    threads: usize,
    shard: Option<(usize, usize)>,
    force: bool,
    resume: bool,
) -> Result<(), CliError> {
    let sweep = Sweep::load(path).map_err(|e| match crate::kind::scenario_not_campaign(path) {
        Some(message) => CliError::Input(message),
        None => CliError::from(e),
    })?;
    let total = sweep.total();
    let (k, n) = shard.unwrap_or((1, 1));
    let indices = shard_indices(total, k, n);
    let keys = sweep.parameter_keys();
    let ident = resume_ident(path, &sweep, (k, n))?;
    let partial = out.join("runs.csv.partial");
    let io = |what: &str, e: std::io::Error| CliError::Io(format!("{what} {}: {e}", out.display()));
    let mut done: Vec<RunRecord> = Vec::new();
    let file = if resume {
        let legacy = json!({ "sweep": sweep_meta(&sweep), "shard": format!("{k}/{n}") });
        match resume_state(out, &sweep, (&ident, &legacy), &indices)? {
            Resume::Complete => {
                eprintln!("{}: {} is already complete; nothing to resume", sweep.name, out.display());
                return Ok(());
            }
            Resume::Partial(recs, file) => {
                done = recs;
                file
            }
        }
    } else {
        if !force && partial.exists() && out.join(output::MARKER).exists() {
            let rows = std::fs::read_to_string(&partial).map_or(0, |t| t.lines().count().saturating_sub(1));
            return Err(CliError::Input(format!(
                "{} holds an interrupted sweep ({rows} finished runs in runs.csv.partial): continue it with --resume, or pass --force to start over",
                out.display()
            )));
        }
        output::prepare_dir(out, output::Kind::Sweep, force)?;
        let mut text = serde_json::to_string_pretty(&ident).unwrap_or_default();
        text.push('\n');
        output::write_atomic(&out.join(RESUME_FILE), text.as_bytes()).map_err(|e| io("cannot write into", e))?;
        let mut f = std::fs::File::create(&partial).map_err(|e| io("cannot write into", e))?;
        append_synced(&mut f, &aeroarm_sweep::runs_csv_header(&keys)).map_err(|e| io("cannot write into", e))?;
        f
    };
    let have: std::collections::HashSet<usize> = done.iter().map(|r| r.index).collect();
    let todo: Vec<usize> = indices.iter().copied().filter(|i| !have.contains(i)).collect();
    let bar = (std::io::stderr().is_terminal() && todo.len() > 1).then(|| {
        let b = indicatif::ProgressBar::new(indices.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs, {per_sec}, eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(sweep.name.clone());
        b.set_position(done.len() as u64);
        b
    });
    let stop_after = crate::interrupt::test_stop_after();
    let started = std::time::Instant::now();
    let sink = std::sync::Mutex::new((file, std::mem::take(&mut done), None::<std::io::Error>, 0usize));
    sweep.run_each(&todo, threads, &crate::interrupt::interrupted, &|r| {
        let mut g = sink.lock().unwrap_or_else(|e| e.into_inner());
        let (f, recs, err, new) = &mut *g;
        if err.is_none() {
            if let Err(e) = append_synced(f, &aeroarm_sweep::runs_csv_row(&r)) {
                *err = Some(e);
                crate::interrupt::request();
            }
        }
        recs.push(r);
        *new += 1;
        if let Some(b) = &bar {
            b.set_position(recs.len() as u64);
        }
        if stop_after.is_some_and(|n| *new >= n) {
            crate::interrupt::request();
        }
    });
    let wall = started.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let (file, mut records, err, _) = sink.into_inner().unwrap_or_else(|e| e.into_inner());
    drop(file);
    if let Some(e) = err {
        return Err(io(&format!("writing {} failed:", partial.display()), e));
    }
    records.sort_by_key(|r| r.index);
    if records.len() < indices.len() {
        eprintln!(
            "{}: interrupted (SIGINT) after {} of {} runs; the finished ones are in {}; continue with `aeroarm sweep {} --out {}{} --resume`",
            sweep.name,
            records.len(),
            indices.len(),
            partial.display(),
            path.display(),
            out.display(),
            if n > 1 { format!(" --shard {k}/{n}") } else { String::new() }
        );
        return Err(CliError::Interrupted);
    }
    let csv = runs_csv(&keys, &records);
    let summary = summary(&sweep, &keys, &records, Some(wall), (k, n));
    write_results(out, &csv, &summary, &campaign(&summary["sweep"], &keys, &records))?;
    let _ = std::fs::remove_file(out.join(RESUME_FILE));
    let passed = records.iter().filter(|r| r.pass).count();
    eprintln!(
        "{}: {} runs{}{} in {:.1} s ({:.2} runs/s): {} passed ({:.1}%) -> {}",
        sweep.name,
        records.len(),
        if n > 1 { format!(" (shard {k}/{n} of {total})") } else { String::new() },
        if resume {
            format!(" ({} resumed, {} run now)", records.len() - todo.len(), todo.len())
        } else {
            String::new()
        },
        wall,
        todo.len() as f64 / wall.max(1e-9),
        passed,
        100.0 * passed as f64 / records.len().max(1) as f64,
        out.display()
    );
    Ok(())
}

/// Append `text` to `f`, then flush it to the disk (a finished run survives a crash).
fn append_synced(f: &mut std::fs::File, text: &str) -> std::io::Result<()> {
    use std::io::Write;
    f.write_all(text.as_bytes())?;
    f.flush()?;
    f.sync_data()
}

/// What `--resume` finds in a sweep's directory.
enum Resume {
    /// The sweep finished (runs.csv and summary.json, no partial rows).
    Complete,
    /// Finished records, and runs.csv.partial open for appending (a torn last line cut off).
    Partial(Vec<RunRecord>, std::fs::File),
}

fn resume_state(
    out: &Path,
    sweep: &Sweep,
    (ident, legacy): (&serde_json::Value, &serde_json::Value),
    indices: &[usize],
) -> Result<Resume, CliError> {
    let fail = |m: String| Err(CliError::Input(format!("--resume {}: {m}", out.display())));
    if !out.join(output::MARKER).exists() {
        return fail("not an aeroarm sweep directory (no .aeroarm-output marker)".into());
    }
    output::check_dir(out, output::Kind::Sweep, false)?;
    let partial = out.join("runs.csv.partial");
    let Ok(text) = std::fs::read_to_string(&partial) else {
        if out.join("runs.csv").exists() && out.join("summary.json").exists() {
            return Ok(Resume::Complete);
        }
        return fail("no runs.csv.partial: nothing to resume (run without --resume)".into());
    };
    let start_over = "; rerun without --resume (and with --force) to start over";
    let theirs = match std::fs::read_to_string(out.join(RESUME_FILE))
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).map_err(|e| e.to_string()))
    {
        Ok(v) => v,
        Err(e) => return fail(format!("its {RESUME_FILE} is missing or unreadable ({e}){start_over}")),
    };
    if let Some(why) = resume_mismatch(&theirs, ident, legacy) {
        return fail(format!("{why}{start_over}"));
    }
    // rows are written whole and fsynced; a crash can still leave a torn last line: cut it off
    let keep = text.rfind('\n').map_or(0, |i| i + 1);
    let (keys, recs) = match aeroarm_sweep::parse_runs_csv(&text[..keep]) {
        Ok(x) => x,
        Err(e) => return fail(format!("runs.csv.partial: {e}")),
    };
    if keys != sweep.parameter_keys() {
        return fail("runs.csv.partial has other parameter columns than this sweep".into());
    }
    let wanted: std::collections::HashSet<usize> = indices.iter().copied().collect();
    let mut seen = std::collections::HashSet::new();
    for r in &recs {
        let (g, j, seed, vals) = sweep.values(r.index);
        let params: Vec<String> = vals.iter().map(|(_, v)| aeroarm_sweep::value_text(v)).collect();
        if !wanted.contains(&r.index)
            || !seen.insert(r.index)
            || (g, j, seed >> 1, &params) != (r.grid_index, r.sample, r.seed, &r.params)
        {
            return fail(format!("runs.csv.partial: run {} does not belong to this sweep (or appears twice)", r.index));
        }
    }
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(&partial)
        .and_then(|f| {
            f.set_len(keep as u64)?;
            Ok(f)
        })
        .and_then(|mut f| {
            use std::io::Seek;
            f.seek(std::io::SeekFrom::End(0))?;
            Ok(f)
        })
        .map_err(|e| CliError::Io(format!("cannot append to {}: {e}", partial.display())))?;
    Ok(Resume::Partial(recs, f))
}

/// Merge shard directories into `out`.
pub fn cmd_merge(dirs: &[std::path::PathBuf], out: &Path, force: bool) -> Result<(), CliError> {
    let fail = |msg: String| Err(CliError::Input(msg));
    let mut texts = Vec::new();
    let mut meta: Option<serde_json::Value> = None;
    for d in dirs {
        let csv = match std::fs::read_to_string(d.join("runs.csv")) {
            Ok(t) => t,
            Err(e) => return fail(format!("{}: cannot read runs.csv: {e}", d.display())),
        };
        let sum: serde_json::Value = match std::fs::read_to_string(d.join("summary.json"))
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        {
            Ok(v) => v,
            Err(e) => return fail(format!("{}: no readable summary.json ({e}): is it a finished shard?", d.display())),
        };
        let sweep_meta = sum["sweep"].clone();
        if let Some(m) = &meta {
            if *m != sweep_meta {
                return fail(format!("{}: a shard of a different sweep (its definition differs)", d.display()));
            }
        }
        meta = Some(sweep_meta);
        texts.push(csv);
    }
    let Some(meta) = meta else { return fail("no shard directories given".into()) };
    let total = meta["total_runs"].as_u64().unwrap_or(0) as usize;
    let merged = match merge_runs_csv(&texts, total) {
        Ok(m) => m,
        Err(e) => return fail(e),
    };
    let (keys, records) = match parse_runs_csv(&merged) {
        Ok(x) => x,
        Err(e) => return fail(e),
    };
    output::prepare_dir(out, output::Kind::Sweep, force)?;
    let grid_points = meta["grid_points"].as_u64().unwrap_or(1) as usize;
    let summary = summary_from(&meta, &keys, &records, None, (1, 1), grid_points);
    write_results(out, &merged, &summary, &campaign(&meta, &keys, &records))?;
    eprintln!("merged {} shards: {} runs -> {}", dirs.len(), records.len(), out.display());
    Ok(())
}

/// runs.csv, then the figures, then summary.json (the mark of a finished result).
fn write_results(out: &Path, csv: &str, summary: &serde_json::Value, c: &Campaign) -> Result<(), CliError> {
    let write = || -> std::io::Result<()> {
        let tmp = out.join("runs.csv.partial");
        std::fs::write(&tmp, csv)?;
        std::fs::rename(&tmp, out.join("runs.csv"))?;
        aeroarm_plot::campaign::draw_campaign(c, out).map_err(std::io::Error::other)?;
        output::write_summary(out, summary)
    };
    write().map_err(|e| CliError::Io(format!("writing {} failed: {e}", out.display())))
}

/// The metric the campaign's figures draw, its label and the criterion's bound on it: the
/// position error after the criteria's start time, unless the criteria bound only the arm force
/// (the Prop. 1 study) or only the attitude, which is then what the figures are about.
fn figure_metric(meta: &serde_json::Value) -> (&'static str, String, Option<f64>) {
    let after = meta["criteria_after"].as_f64().unwrap_or(0.0);
    let bound = |k: &str| meta["criteria_bounds"][k].as_f64();
    let (pos, theta, arm) = (bound("max_position_error"), bound("max_abs_theta"), bound("max_arm_force"));
    match (pos, theta, arm) {
        (None, _, Some(a)) => ("max_arm_force", "max |[f_e, f_m]| [N]".to_string(), Some(a)),
        (None, Some(t), None) => ("max_abs_theta_after", format!("max |θ| after {after} s [rad]"), Some(t)),
        _ => ("max_position_error_after", format!("max position error after {after} s [m]"), pos),
    }
}

/// The figures' view of a campaign: success per grid point, and the metric of
/// [`figure_metric`] against the sampled parameters.
fn campaign(meta: &serde_json::Value, keys: &[String], recs: &[RunRecord]) -> Campaign {
    let axes = meta["axes"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|ax| {
                    let vals = ax["values"]
                        .as_array()
                        .map(|v| v.iter().filter_map(|x| x.as_str().map(String::from)).collect());
                    (ax["key"].as_str().unwrap_or("").to_string(), vals.unwrap_or_default())
                })
                .collect()
        })
        .unwrap_or_default();
    let (metric, metric_label, threshold) = figure_metric(meta);
    let col = aeroarm_sweep::METRICS.iter().position(|m| *m == metric).unwrap_or(0);
    Campaign {
        name: meta["name"].as_str().unwrap_or("sweep").to_string(),
        axes,
        keys: keys.to_vec(),
        metric_label,
        threshold,
        runs: recs
            .iter()
            .map(|r| CampaignRun {
                grid_index: r.grid_index,
                params: r.params.clone(),
                pass: r.pass,
                metric: r.metrics[col],
            })
            .collect(),
    }
}

fn sweep_meta(sweep: &Sweep) -> serde_json::Value {
    json!({
        "name": sweep.name,
        "base": sweep.base_path.display().to_string(),
        "seed": sweep.file.seed,
        "total_runs": sweep.total(),
        "grid_points": sweep.grid_points(),
        "samples_per_point": sweep.samples,
        "axes": sweep.axes.iter().map(|(k, v)| json!({
            "key": k,
            "values": v.iter().map(aeroarm_sweep::value_text).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "parameters": sweep.parameter_keys(),
        "criteria": format!("{:?}", sweep.file.criteria),
        "criteria_after": sweep.file.criteria.after,
        // the bounds the figures draw (null: not bounded)
        "criteria_bounds": {
            "max_position_error": sweep.file.criteria.max_position_error,
            "max_abs_theta": sweep.file.criteria.max_abs_theta,
            "max_arm_force": sweep.file.criteria.max_arm_force,
        },
    })
}

fn summary(
    sweep: &Sweep,
    keys: &[String],
    recs: &[RunRecord],
    wall: Option<f64>,
    shard: (usize, usize),
) -> serde_json::Value {
    summary_from(&sweep_meta(sweep), keys, recs, wall, shard, sweep.grid_points())
}

fn summary_from(
    meta: &serde_json::Value,
    keys: &[String],
    recs: &[RunRecord],
    wall: Option<f64>,
    shard: (usize, usize),
    grid_points: usize,
) -> serde_json::Value {
    let (per_point, per_axis) = tallies(keys, recs, grid_points);
    let passed = recs.iter().filter(|r| r.pass).count();
    let mut status = serde_json::Map::new();
    for r in recs {
        let e = status.entry(r.status.clone()).or_insert(json!(0));
        *e = json!(e.as_u64().unwrap_or(0) + 1);
    }
    json!({
        "status": "ok",
        "sweep": meta,
        "shard": format!("{}/{}", shard.0, shard.1),
        "runs": recs.len(),
        "passed": passed,
        "failed": recs.len() - passed,
        "success_rate": if recs.is_empty() { serde_json::Value::Null } else { json!(passed as f64 / recs.len() as f64) },
        "status_counts": status,
        "wall_clock_s": wall,
        "runs_per_s": wall.map(|w| recs.len() as f64 / w.max(1e-9)),
        "per_grid_point": per_point.iter().enumerate().map(|(g, t)| json!({"grid_index": g, "runs": t.runs, "passed": t.passed, "success_rate": t.rate()})).collect::<Vec<_>>(),
        "per_value": per_axis.iter().map(|(k, vals)| json!({
            "key": k,
            "values": vals.iter().map(|(v, t)| json!({"value": v, "runs": t.runs, "passed": t.passed, "success_rate": t.rate()})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_is_the_published_function() {
        assert_eq!(fnv1a(b""), "cbf29ce484222325");
        assert_eq!(fnv1a(b"a"), "af63dc4c8601ec8c");
        assert_eq!(fnv1a(b"foobar"), "85944171f73967e8");
    }

    #[test]
    fn a_partial_file_from_an_older_aeroarm_resumes_only_the_same_sweep() {
        let legacy = json!({ "sweep": { "name": "s", "base": "./base.toml" }, "shard": "1/1" });
        let ours = json!({ "campaign": "/d/s.toml", "campaign_fnv1a": "0", "base": "/d/base.toml", "base_fnv1a": "1", "shard": "1/1" });
        assert_eq!(resume_mismatch(&legacy, &ours, &legacy), None);
        let other = json!({ "sweep": { "name": "s", "base": "base.toml" }, "shard": "1/1" });
        assert!(resume_mismatch(&other, &ours, &legacy).unwrap().contains("older aeroarm"));
        assert_eq!(resume_mismatch(&ours, &ours, &legacy), None);
    }
}
