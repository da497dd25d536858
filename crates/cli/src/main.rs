//! `aeroarm`: simulate aerial-manipulator scenarios.

mod check;
mod output;
mod sweep_cmd;

use aeroarm_sim::runner;
use aeroarm_sim::scenario::Scenario;
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "aeroarm", version, about = "Model, control and simulate aerial manipulators")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and write trajectory.csv and summary.json into DIR.
    Run {
        /// Scenario file (TOML, see docs/scenario.md).
        scenario: PathBuf,
        /// Output directory (created if missing).
        #[arg(long, short)]
        out: PathBuf,
        /// No progress bar and no summary on stderr.
        #[arg(long, short)]
        quiet: bool,
        /// Write into DIR even if it holds files that are not an earlier aeroarm result.
        #[arg(long)]
        force: bool,
    },
    /// Run a campaign: a grid and/or Monte Carlo samples over a base scenario (docs/robustness.md).
    Sweep {
        /// Sweep file (TOML).
        sweep: PathBuf,
        /// Output directory: runs.csv, summary.json, figures.
        #[arg(long, short)]
        out: PathBuf,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Run only shard K of N (1-based), e.g. `--shard 3/8`; join shards with `aeroarm merge`.
        #[arg(long, value_parser = sweep_cmd::parse_shard)]
        shard: Option<(usize, usize)>,
        /// Write into DIR even if it holds files that are not an earlier aeroarm result.
        #[arg(long)]
        force: bool,
    },
    /// Join the output directories of sweep shards into one result.
    Merge {
        /// Shard output directories.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, short)]
        out: PathBuf,
        /// Write into DIR even if it holds files that are not an earlier aeroarm result.
        #[arg(long)]
        force: bool,
    },
    /// Check the paper's design conditions (10), (23), Props. 1-2 and (15) for a scenario's gains.
    ///
    /// Exit status: 0 when every condition holds, 1 when some fails (they are sufficient, not
    /// necessary, conditions), 2 on bad input.
    Check {
        /// Scenario file.
        scenario: PathBuf,
        /// Print machine-readable JSON on stdout instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Parse and validate a scenario without running it.
    Validate {
        /// Scenario file.
        scenario: PathBuf,
    },
}

/// Exit codes (docs/hardening.md): 0 ok; 1 a check failed (`check`); 2 bad input (scenario,
/// arguments, or an output directory that is not aeroarm's); 3 diverged; 4 crashed; 5 left the
/// envelope (limit); 6 an I/O error writing results.
const EXIT_CONDITION_FAILS: u8 = 1;
pub(crate) const EXIT_INPUT: u8 = 2;
const EXIT_DIVERGED: u8 = 3;
const EXIT_CRASHED: u8 = 4;
const EXIT_LIMIT: u8 = 5;
pub(crate) const EXIT_IO: u8 = 6;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { scenario, out, quiet, force } => cmd_run(&scenario, &out, quiet, force),
        Command::Sweep { sweep, out, threads, shard, force } => {
            sweep_cmd::cmd_sweep(&sweep, &out, threads, shard, force)
        }
        Command::Merge { shards, out, force } => sweep_cmd::cmd_merge(&shards, &out, force),
        Command::Check { scenario, json } => cmd_check(&scenario, json),
        Command::Validate { scenario } => match Scenario::load(&scenario) {
            Ok(s) => {
                println!("{}: ok ({} s, {} steps)", scenario.display(), s.duration, s.sim.steps);
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(EXIT_INPUT)
            }
        },
    }
}

fn cmd_check(path: &Path, json: bool) -> ExitCode {
    let scn = match Scenario::load(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_INPUT);
        }
    };
    let check = check::Check::of(&scn, &path.display().to_string());
    if json {
        match serde_json::to_string_pretty(&check.json()) {
            Ok(s) => println!("{s}"),
            Err(e) => {
                eprintln!("error: cannot format the report as JSON: {e}");
                return ExitCode::from(EXIT_IO);
            }
        }
    } else {
        print!("{}", check.text());
    }
    if check.all_hold() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_CONDITION_FAILS)
    }
}

fn cmd_run(path: &Path, out: &Path, quiet: bool, force: bool) -> ExitCode {
    let scn = match Scenario::load(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_INPUT);
        }
    };
    for w in &scn.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    if let Err(e) = output::prepare_dir(out, force) {
        eprintln!("error: {e}");
        return ExitCode::from(match e {
            output::DirError::NotOurs(..) => EXIT_INPUT,
            output::DirError::Io(..) => EXIT_IO,
        });
    }
    let mut rec = match output::CsvRecorder::create(out) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot write into {}: {e}", out.display());
            return ExitCode::from(EXIT_IO);
        }
    };
    let bar = progress_bar(&scn, quiet);
    let mut on_progress = |f: f64| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
    };
    let started = std::time::Instant::now();
    let result = runner::run(&scn, &mut rec, &mut on_progress);
    let wall_time = started.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            // The rows so far stay under their partial name; no summary: nothing looks complete.
            eprintln!(
                "error: {}: {e}; rows so far are in {} (incomplete)",
                scn.name,
                out.join("trajectory.csv.partial").display()
            );
            return ExitCode::from(EXIT_IO);
        }
    };
    // Trajectory first, summary last: summary.json is the mark of a finished result.
    let summary = output::summary(&scn, &report, wall_time);
    if let Err(e) = rec.finish().and_then(|_| output::write_summary(out, &summary)) {
        eprintln!("error: writing results into {} failed: {e}", out.display());
        return ExitCode::from(EXIT_IO);
    }
    let m = &report.metrics;
    if let Some(stop) = &report.stop {
        eprintln!(
            "{}: {} at t = {:.4} s: {}; rows up to then are in {}, summary.json has status \"{}\"",
            scn.name,
            stop.kind.as_str(),
            stop.t,
            stop.reason,
            out.join("trajectory.csv").display(),
            stop.kind.as_str()
        );
        return ExitCode::from(match stop.kind {
            runner::StopKind::Diverged => EXIT_DIVERGED,
            runner::StopKind::Crashed => EXIT_CRASHED,
            runner::StopKind::Limit => EXIT_LIMIT,
        });
    }
    if !quiet {
        eprintln!(
            "{}: {} s simulated in {:.3} s ({:.0} steps/s, {:.0}x real time); max position error {:.4} m, max |f_e| {:.3} N, max |f_m| {:.3} N, max f_c {:.3} N, {:.2} s in contact -> {}",
            scn.name,
            scn.duration,
            wall_time,
            scn.sim.steps as f64 / wall_time.max(1e-12),
            scn.duration / wall_time.max(1e-12),
            m.max_position_error,
            m.max_abs_f_e,
            m.max_abs_f_m,
            m.max_f_c,
            m.time_in_contact,
            out.display()
        );
        eprintln!("{}", output::monitor_line(&scn, m));
    }
    ExitCode::SUCCESS
}

fn progress_bar(scn: &Scenario, quiet: bool) -> Option<indicatif::ProgressBar> {
    // Only for long runs, and only when a person is watching.
    let long = scn.sim.steps > 2_000_000;
    if quiet || !long || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(scn.name.clone());
    Some(bar)
}
