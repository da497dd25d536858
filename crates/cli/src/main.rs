//! `aeroarm`: simulate aerial-manipulator scenarios.

mod animate;
mod output;
mod view;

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
    /// Simulate a scenario and write trajectory.csv, summary.json and view.html into DIR.
    Run {
        /// Scenario file (TOML, see docs/scenario.md).
        scenario: PathBuf,
        /// Output directory (created if missing).
        #[arg(long, short)]
        out: PathBuf,
        /// No progress bar and no summary on stderr.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Parse and validate a scenario without running it.
    Validate {
        /// Scenario file.
        scenario: PathBuf,
    },
    /// (Re)write DIR/view.html, the self-contained animation of a finished run, and print its path.
    View {
        /// Output directory of `aeroarm run` (holds trajectory.csv and summary.json).
        dir: PathBuf,
    },
    /// Render a finished run as an animated GIF (for slides and papers).
    Animate {
        /// Output directory of `aeroarm run`.
        dir: PathBuf,
        /// The GIF to write.
        #[arg(long)]
        gif: PathBuf,
        /// Frames per second of the GIF, in (0, 50].
        #[arg(long, default_value_t = 20.0)]
        fps: f64,
        /// Duration scale: simulated seconds per second of GIF.
        #[arg(long, default_value_t = 4.0)]
        speed: f64,
        /// Width in pixels, [64, 4096].
        #[arg(long, default_value_t = 640)]
        width: u32,
        /// Height in pixels, [64, 4096].
        #[arg(long, default_value_t = 360)]
        height: u32,
        /// First simulated instant shown [s] (default: the start of the run).
        #[arg(long)]
        start: Option<f64>,
        /// Last simulated instant shown [s] (default: the end of the run).
        #[arg(long)]
        end: Option<f64>,
    },
}

/// Exit codes: 0 ok, 2 bad input (scenario or arguments), 3 the simulation failed, 4 I/O.
const EXIT_INPUT: u8 = 2;
const EXIT_SIM: u8 = 3;
const EXIT_IO: u8 = 4;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { scenario, out, quiet } => cmd_run(&scenario, &out, quiet),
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
        Command::View { dir } => match view::write_view(&dir) {
            Ok(path) => {
                println!("{}", path.display());
                ExitCode::SUCCESS
            }
            Err(e) => view_error(e),
        },
        Command::Animate { dir, gif, fps, speed, width, height, start, end } => {
            let opts = animate::GifOptions { fps, speed, width, height, start, end };
            match view::load_run(&dir).and_then(|run| animate::write_gif(&run, &opts, &gif)) {
                Ok(frames) => {
                    println!("{}: {frames} frames, {width} x {height} px", gif.display());
                    ExitCode::SUCCESS
                }
                Err(e) => view_error(e),
            }
        }
    }
}

fn view_error(e: view::ViewError) -> ExitCode {
    eprintln!("error: {e}");
    match e {
        view::ViewError::Input(_) => ExitCode::from(EXIT_INPUT),
        view::ViewError::Io { .. } => ExitCode::from(EXIT_IO),
    }
}

fn cmd_run(path: &Path, out: &Path, quiet: bool) -> ExitCode {
    let scn = match Scenario::load(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_INPUT);
        }
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("error: cannot create output directory {}: {e}", out.display());
        return ExitCode::from(EXIT_IO);
    }
    // A stale summary next to a new partial trajectory would look complete: remove it first.
    for stale in ["summary.json", "trajectory.csv", "view.html"] {
        let p = out.join(stale);
        if p.exists() {
            if let Err(e) = std::fs::remove_file(&p) {
                eprintln!("error: cannot remove stale {}: {e}", p.display());
                return ExitCode::from(EXIT_IO);
            }
        }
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
    match result {
        Ok(report) => {
            let summary = output::summary(&scn, &report, wall_time);
            if let Err(e) = rec.finish().and_then(|_| output::write_summary(out, &summary)) {
                eprintln!("error: writing results into {} failed: {e}", out.display());
                return ExitCode::from(EXIT_IO);
            }
            // the page is built from the files just written, exactly as `aeroarm view` does
            if let Err(e) = view::write_view(out) {
                eprintln!("error: writing {} failed: {e}", out.join("view.html").display());
                return ExitCode::from(EXIT_IO);
            }
            if !quiet {
                let m = &report.metrics;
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
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            // Keep the rows up to the failure under their partial name, and say so.
            drop(rec);
            eprintln!(
                "error: {}: {e}; rows up to the failure are in {} (incomplete)",
                scn.name,
                out.join("trajectory.csv.partial").display()
            );
            match e {
                runner::RunError::Integration { .. } => ExitCode::from(EXIT_SIM),
                runner::RunError::Record(_) => ExitCode::from(EXIT_IO),
            }
        }
    }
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
