//! `aeroarm`: simulate aerial-manipulator scenarios.

mod animate;
mod bench_cmd;
mod check;
mod convert;
mod error;
mod interrupt;
mod kind;
mod output;
mod px4;
mod run;
mod serve;
mod sweep_cmd;
mod view;

use clap::{Parser, Subcommand};
use error::CliError;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "aeroarm", version, about = "Model, control and simulate aerial manipulators")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// What `aeroarm run` and `aeroarm serve` take: the scenario, the output directory and which
/// outputs.
#[derive(clap::Args)]
struct RunArgs {
    /// Scenario file (TOML, see docs/scenario.md; any family).
    scenario: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, short)]
    out: PathBuf,
    /// No progress bar and no summary on stderr.
    #[arg(long, short)]
    quiet: bool,
    /// Do not draw the figures (PNG and SVG; docs/figures.md).
    #[arg(long)]
    no_plots: bool,
    /// Do not write view.html (the animation; `aeroarm view DIR` writes it later).
    #[arg(long)]
    no_view: bool,
    /// Write into DIR even if it holds files that are not an earlier aeroarm result.
    #[arg(long)]
    force: bool,
    /// Also write trajectory.mcap (ROS 2 messages, CDR; with metadata.yaml DIR is a rosbag2
    /// bag: docs/ros2.md), as the scenario's `[output] mcap = true` does.
    #[arg(long)]
    mcap: bool,
}

impl RunArgs {
    /// The outputs the flags ask for.
    fn outputs(&self) -> Outputs {
        Outputs { plots: !self.no_plots, view: !self.no_view, mcap: self.mcap }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and write trajectory.csv, summary.json and the figures into DIR.
    Run(RunArgs),
    /// Run a scenario as a ROS 2 participant over DDS with the control law outside (docs/ros2.md,
    /// "serve"): publish each control sample's measurement and the run's topics, take the
    /// commands from rt/aeroarm/command; write what `aeroarm run` writes into DIR.
    Serve {
        #[command(flatten)]
        run: RunArgs,
        /// Wall-clock paced, the newest command held (default: lockstep, each period waits for
        /// its own command).
        #[arg(long)]
        realtime: bool,
        /// Lockstep: the wait for each period's command; real time: the longest time without any
        /// command, in seconds. Then the run stops with status "timeout" (exit 7).
        #[arg(long, default_value_t = 5.0)]
        timeout: f64,
        /// The wait for a peer to subscribe to the measurement before the run starts, in seconds.
        #[arg(long, default_value_t = 30.0)]
        wait_peer: f64,
        /// DDS domain id (ROS_DOMAIN_ID).
        #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=232))]
        domain: u16,
    },
    /// Fly a multirotor scenario with PX4 in the loop: a MAVLink 2 simulator server for PX4 SITL
    /// in lockstep (docs/px4.md); trajectory.csv, summary.json and px4.json into DIR.
    Px4(px4::Px4Cli),
    /// Redraw the figures of a finished run from DIR/trajectory.csv and DIR/summary.json.
    ///
    /// With --from/--to only that time window is read and drawn (for long runs); the figures
    /// replace the run's (plain `aeroarm plot DIR` draws the whole run again).
    Plot {
        /// Output directory of `aeroarm run`.
        dir: PathBuf,
        /// Draw from this time on, in seconds (default: the start of the run).
        #[arg(long, allow_negative_numbers = true)]
        from: Option<f64>,
        /// Draw up to this time, in seconds (default: the end of the run).
        #[arg(long, allow_negative_numbers = true)]
        to: Option<f64>,
        /// Another run's directory whose base position error |p - p*| is overlaid with DIR's in
        /// DIR/position_error.png (repeatable; 3-D and multirotor runs).
        #[arg(long)]
        overlay: Vec<PathBuf>,
    },
    /// Run several scenarios (or take finished runs), overlay them in the same figures and
    /// tabulate their metrics; every family (planar, 3-D, multirotor), one family per comparison.
    ///
    /// Each scenario runs into DIR/NAME/ (its own trajectory, summary, figures); a finished run's
    /// directory is compared where it is. DIR gets the overlaid figures, compare.md and
    /// compare.json.
    Compare {
        /// Scenario files or finished runs' directories (two or more), all of one family.
        #[arg(required = true, num_args = 2..)]
        scenarios: Vec<PathBuf>,
        /// Output directory (created if missing).
        #[arg(long, short)]
        out: PathBuf,
        /// No per-run summaries on stderr.
        #[arg(long, short)]
        quiet: bool,
        /// Tables only: no figures, neither per run nor overlaid.
        #[arg(long)]
        no_plots: bool,
        /// No view.html in the runs' directories.
        #[arg(long)]
        no_view: bool,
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
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Continue an interrupted sweep in DIR: keep its finished runs (runs.csv.partial), run
        /// only the missing ones; the result equals an uninterrupted sweep's.
        #[arg(long)]
        resume: bool,
    },
    /// Benchmark controllers on seeded tasks, with the same tuning budget for each
    /// (docs/benchmark.md): results.csv, results.md, results.json, tuning.csv and figures.
    Bench {
        /// Bench file (TOML).
        bench: PathBuf,
        /// Output directory.
        #[arg(long, short)]
        out: PathBuf,
        /// Worker threads (0: one per core); the results are the same for any number.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Run only shard K of N (1-based) of the test runs, e.g. `--shard 2/4` (every shard
        /// repeats the tuning run, which is deterministic).
        #[arg(long, value_parser = sweep_cmd::parse_shard)]
        shard: Option<(usize, usize)>,
        /// Write into DIR even if it holds files that are not an earlier `aeroarm bench` result.
        #[arg(long)]
        force: bool,
    },
    /// Join the output directories of `aeroarm bench --shard K/N` runs of one bench into the
    /// result the unsharded run writes (docs/benchmark.md).
    BenchMerge {
        /// Shard output directories, in any order.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, short)]
        out: PathBuf,
        /// Write into DIR even if it holds files that are not an earlier `aeroarm bench` result.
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
    /// Exit status: 0 when every condition holds (or an open-loop scenario uses none of the
    /// gains), 1 when some fails (they are sufficient, not necessary, conditions), 2 on bad input.
    Check {
        /// Scenario file.
        scenario: PathBuf,
        /// Print machine-readable JSON on stdout instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Write the 3-D scenario that has a planar one inside it (docs/scenario.md, "3-D scenarios").
    ///
    /// The planar motion maps to the x-z plane (planar x, y, theta, d_m, d_e = 3-D x, z, -pitch,
    /// d_m, d_e); every key is written, with comments. The reduced model and the interaction laws
    /// (no 3-D counterpart) are refused.
    Convert {
        /// Planar scenario file.
        scenario: PathBuf,
        /// Convert to the 3-D plant `full-3d` (the one conversion there is; required).
        #[arg(long = "to-3d", required = true)]
        to_3d: bool,
        /// Write the 3-D scenario here instead of stdout.
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Replace FILE if it exists.
        #[arg(long, requires = "out")]
        force: bool,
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
        /// First simulated instant shown, in seconds (default: the start of the run).
        #[arg(long)]
        start: Option<f64>,
        /// Last simulated instant shown, in seconds (default: the end of the run).
        #[arg(long)]
        end: Option<f64>,
        /// Replace the GIF even if the file exists and is not a GIF aeroarm wrote.
        #[arg(long)]
        force: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if matches!(
        cli.command,
        Command::Run(_) | Command::Serve { .. } | Command::Compare { .. } | Command::Sweep { .. } | Command::Px4(_)
    ) {
        interrupt::install();
    }
    let result = match cli.command {
        Command::Run(a) => cmd_run(&a.scenario, &a.out, a.quiet, a.outputs(), a.force),
        Command::Serve { run: a, realtime, timeout, wait_peer, domain } => {
            let mode = if realtime { serve::Mode::Realtime } else { serve::Mode::Lockstep };
            let opts = serve::ServeOptions { mode, timeout, wait_peer, domain };
            cmd_serve(&a.scenario, &a.out, a.quiet, a.outputs(), a.force, opts)
        }
        Command::Plot { dir, from, to, overlay } => cmd_plot(&dir, from, to, &overlay),
        Command::Px4(a) => px4::cmd_px4(a),
        Command::Compare { scenarios, out, quiet, no_plots, no_view, force } => {
            cmd_compare(&scenarios, &out, quiet, Outputs { plots: !no_plots, view: !no_view, mcap: false }, force)
        }
        Command::Sweep { sweep, out, threads, shard, force, resume } => {
            sweep_cmd::cmd_sweep(&sweep, &out, threads, shard, force, resume)
        }
        Command::Merge { shards, out, force } => sweep_cmd::cmd_merge(&shards, &out, force),
        Command::Bench { bench, out, threads, shard, force } => {
            bench_cmd::cmd_bench(&bench, &out, threads, shard, force)
        }
        Command::BenchMerge { shards, out, force } => bench_cmd::cmd_bench_merge(&shards, &out, force),
        Command::Check { scenario, json } => cmd_check(&scenario, json),
        Command::View { dir } => kind::run_dir(&dir, "view")
            .and_then(|()| view::write_view(&dir).map(|path| println!("{}", path.display())).map_err(CliError::from)),
        Command::Animate { dir, gif, fps, speed, width, height, start, end, force } => {
            let opts = animate::GifOptions { fps, speed, width, height, start, end };
            kind::run_dir(&dir, "animate").and_then(|()| {
                animate::animate(&dir, &opts, &gif, force)
                    .map(|frames| println!("{}: {frames} frames, {width} x {height} px", gif.display()))
                    .map_err(CliError::from)
            })
        }
        Command::Validate { scenario } => cmd_validate(&scenario),
        Command::Convert { scenario, to_3d: _, out, force } => convert::cmd_convert(&scenario, out.as_deref(), force),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if !e.reported() {
                eprintln!("error: {e}");
            }
            ExitCode::from(e.exit_code())
        }
    }
}

/// Parse and validate a scenario of either family; print what `run` would warn about (exit 0 all
/// the same).
fn cmd_validate(path: &Path) -> Result<(), CliError> {
    let (family, duration, steps, warnings) = match kind::load_any(path)? {
        kind::AnyScenario::Planar(s) => ("", s.duration, s.sim.steps, s.warnings.clone()),
        kind::AnyScenario::Spatial(s) => ("3-D, ", s.duration, s.sim.steps, s.warnings.clone()),
        kind::AnyScenario::Multirotor(s) => ("multirotor, ", s.duration, s.sim.steps, s.warnings.clone()),
    };
    for w in &warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    let verdict = match warnings.len() {
        0 => "ok".to_string(),
        1 => "ok, with 1 warning".to_string(),
        n => format!("ok, with {n} warnings"),
    };
    println!("{}: {verdict} ({family}{duration} s, {steps} steps)", path.display());
    Ok(())
}

/// `aeroarm check` of a scenario of either family: the report as JSON or text, and whether every
/// condition passes.
fn cmd_check(path: &Path, json: bool) -> Result<(), CliError> {
    let origin = path.display().to_string();
    let c = check::Check::of(&kind::load_any(path)?, &origin);
    let (report, text, passes) = (c.json(), c.text(), c.report.verdict.passes());
    if json {
        let s = serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::Io(format!("cannot format the report as JSON: {e}")))?;
        println!("{s}");
    } else {
        print!("{text}");
    }
    if passes {
        Ok(())
    } else {
        Err(CliError::ConditionsFail)
    }
}

/// What a run writes besides trajectory.csv and summary.json.
#[derive(Clone, Copy)]
pub(crate) struct Outputs {
    /// The figures (PNG + SVG).
    pub(crate) plots: bool,
    /// view.html.
    pub(crate) view: bool,
    /// trajectory.mcap (`--mcap`; the scenario's `[output] mcap` asks for it too).
    pub(crate) mcap: bool,
}

fn cmd_run(path: &Path, out: &Path, quiet: bool, outputs: Outputs, force: bool) -> Result<(), CliError> {
    match kind::load_any(path)? {
        kind::AnyScenario::Planar(s) => run_scenario(&*s, path, out, quiet, outputs, force),
        kind::AnyScenario::Spatial(s) => run_scenario(&*s, path, out, quiet, outputs, force),
        kind::AnyScenario::Multirotor(s) => run_scenario(&*s, path, out, quiet, outputs, force),
    }
}

/// `aeroarm serve`: every family (its external controller, `aeroarm_sim::external`).
fn cmd_serve(
    path: &Path,
    out: &Path,
    quiet: bool,
    outputs: Outputs,
    force: bool,
    opts: serve::ServeOptions,
) -> Result<(), CliError> {
    match kind::load_any(path)? {
        kind::AnyScenario::Planar(s) => serve::serve_scenario(&*s, path, out, quiet, outputs, force, opts),
        kind::AnyScenario::Spatial(s) => serve::serve_scenario(&*s, path, out, quiet, outputs, force, opts),
        kind::AnyScenario::Multirotor(s) => serve::serve_scenario(&*s, path, out, quiet, outputs, force, opts),
    }
}

/// `aeroarm run` of a loaded scenario of any family: its warnings, the output directory, the run.
fn run_scenario<S: run::RunScenario>(
    scn: &S,
    path: &Path,
    out: &Path,
    quiet: bool,
    outputs: Outputs,
    force: bool,
) -> Result<(), CliError> {
    for w in scn.facts().warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    prepare(out, output::Kind::Run, force)?;
    run::run_into(scn, out, quiet, outputs)
}

/// Make `out` ready for a result (docs/hardening.md): create it, clear an earlier aeroarm
/// result, or refuse output-named files aeroarm did not write unless `force`.
fn prepare(out: &Path, kind: output::Kind, force: bool) -> Result<(), CliError> {
    Ok(output::prepare_dir(out, kind, force)?)
}

/// Draw the figures of the run in `dir` (or of the runs in `dirs`, overlaid, into `dir`).
pub(crate) fn draw(runs: &[aeroarm_plot::Run], dir: &Path, quiet: bool) -> Result<(), CliError> {
    let started = std::time::Instant::now();
    let files = aeroarm_plot::draw_all(runs, dir)
        .map_err(|e| CliError::Io(format!("drawing the figures into {} failed: {e}", dir.display())))?;
    if !quiet {
        eprintln!(
            "{} figures (PNG + SVG) in {:.2} s -> {}",
            files.len() / 2,
            started.elapsed().as_secs_f64(),
            dir.display()
        );
    }
    Ok(())
}

/// `aeroarm plot DIR [--from A] [--to B]` of a run of any family: the whole run, or the rows
/// of a time window (the same checks of the window for every family; the 3-D and multirotor
/// figures are `aeroarm_plot::figures3d`'s).
fn cmd_plot(dir: &Path, from: Option<f64>, to: Option<f64>, overlay: &[PathBuf]) -> Result<(), CliError> {
    kind::run_dir(dir, "plot")?;
    if !overlay.is_empty() {
        return cmd_plot_overlay(dir, overlay);
    }
    let multirotor = aeroarm_plot::data_mr::is_multirotor_run(dir);
    if multirotor && from.is_none() && to.is_none() {
        let started = std::time::Instant::now();
        let which = view::Pictures3 { figures: true, view: false };
        let files = view::write_run_pictures_mr(dir, None, which, false)?;
        eprintln!(
            "{} figures of a multirotor run (PNG + SVG) in {:.2} s -> {}",
            files.len() / 2,
            started.elapsed().as_secs_f64(),
            dir.display()
        );
        return Ok(());
    }
    let three_d = aeroarm_plot::data3d::is_3d_run(dir);
    if from.is_none() && to.is_none() {
        if !three_d {
            let run = aeroarm_plot::Run::load(dir)?;
            return draw(&[run], dir, false);
        }
        let started = std::time::Instant::now();
        let files = view::write_run_pictures_3d(dir, None, view::Pictures3 { figures: true, view: false })?;
        eprintln!(
            "{} figures of a 3-D run (PNG + SVG) in {:.2} s -> {}",
            files.len() / 2,
            started.elapsed().as_secs_f64(),
            dir.display()
        );
        return Ok(());
    }
    // what can be said before reading the file
    for (flag, v) in [("--from", from), ("--to", to)] {
        if let Some(v) = v {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CliError::Input(format!("{flag} {v}: must be a time in seconds, finite and >= 0")));
            }
        }
    }
    if let (Some(a), Some(b)) = (from, to) {
        if a >= b {
            return Err(CliError::Input(format!("--from {a} must be less than --to {b}")));
        }
    }
    let window = (from.unwrap_or(f64::NEG_INFINITY), to.unwrap_or(f64::INFINITY));
    // the window's rows (None: none) and the whole file's time span
    enum Rows {
        Planar(aeroarm_plot::Run),
        Spatial(Option<aeroarm_plot::data3d::Run3>),
        Multirotor(Option<aeroarm_plot::data_mr::RunMr>),
    }
    let (rows, (t0, t1)) = if multirotor {
        let (run, span) = aeroarm_plot::data_mr::RunMr::load_window(dir, window).map_err(view::view_error)?;
        (Rows::Multirotor(run), span)
    } else if three_d {
        let (run, span) = aeroarm_plot::data3d::Run3::load_window(dir, window).map_err(view::view_error)?;
        (Rows::Spatial(run), span)
    } else {
        let (run, span) = aeroarm_plot::Run::load_window(dir, window)?;
        (Rows::Planar(run), span)
    };
    let span = format!("the run's time span [{t0}, {t1}] s");
    if let Some(a) = from {
        if a >= t1 {
            return Err(CliError::Input(format!("--from {a}: must lie before the end of {span}")));
        }
    }
    if let Some(b) = to {
        if b > t1 + 1e-9 || b <= t0 {
            return Err(CliError::Input(format!("--to {b}: must lie in {span}, after its start")));
        }
    }
    let (a, b) = (from.unwrap_or(t0).max(t0), to.unwrap_or(t1));
    let started = std::time::Instant::now();
    let no_rows = || CliError::Input(format!("--from {a} --to {b}: no rows of the run in [{a}, {b}] s"));
    let drawn =
        |e: aeroarm_plot::PlotError| CliError::Io(format!("drawing the figures into {} failed: {e}", dir.display()));
    let (files, family) = match rows {
        Rows::Planar(run) if run.trajectory.is_empty() => return Err(no_rows()),
        Rows::Planar(run) => (aeroarm_plot::draw_all_in(&[run], dir, Some((a, b))).map_err(drawn)?, ""),
        Rows::Spatial(None) | Rows::Multirotor(None) => return Err(no_rows()),
        Rows::Multirotor(Some(run)) => (view::write_figures_mr(&run, None, dir)?, " of a multirotor run"),
        Rows::Spatial(Some(run)) => {
            (aeroarm_plot::figures3d::write_run_figures_3d(&run, None, dir).map_err(drawn)?, " of a 3-D run")
        }
    };
    eprintln!(
        "{} figures{family} (PNG + SVG) of t = {a} to {b} s in {:.2} s -> {}",
        files.len() / 2,
        started.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}

/// A directory name from a scenario name: letters, digits, `-`, `_`, `.` kept, others `_`.
fn dir_name(s: &str) -> String {
    let n: String = s.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    let n = n.trim_matches('.').to_string();
    if n.is_empty() {
        "run".into()
    } else {
        n
    }
}

/// One subdirectory per scenario (or label per finished run): its name, or its file stem where
/// names collide, made unique.
fn run_labels(inputs: &[(PathBuf, String)]) -> Vec<String> {
    let names: Vec<String> = inputs.iter().map(|(_, n)| dir_name(n)).collect();
    let mut labels: Vec<String> = Vec::new();
    for (i, (path, _)) in inputs.iter().enumerate() {
        let mut l = names[i].clone();
        if names.iter().filter(|n| **n == l).count() > 1 {
            l = dir_name(&path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
        }
        let base = l.clone();
        let mut k = 2;
        while labels.contains(&l) {
            l = format!("{base}-{k}");
            k += 1;
        }
        labels.push(l);
    }
    labels
}

/// `aeroarm plot DIR --overlay OTHER ...`: DIR/position_error.png of DIR's and the others' base
/// position errors (3-D or multirotor runs: the columns x, y, z, x_ref, y_ref, z_ref).
fn cmd_plot_overlay(dir: &Path, others: &[PathBuf]) -> Result<(), CliError> {
    let cols = ["t", "x", "y", "z", "x_ref", "y_ref", "z_ref"];
    let mut runs = Vec::new();
    for d in std::iter::once(&dir.to_path_buf()).chain(others) {
        kind::run_dir(d, "plot")?;
        let run = aeroarm_plot::data3d::Run3::load_columns(d, &cols, &cols, aeroarm_io::MAX_MEMORY_ROWS)
            .map_err(view::view_error)?;
        runs.push(run);
    }
    let refs: Vec<&aeroarm_plot::data3d::Run3> = runs.iter().collect();
    let files = aeroarm_plot::figures3d::write_position_error_overlay(&refs, dir)
        .map_err(|e| CliError::Io(format!("drawing the figure into {} failed: {e}", dir.display())))?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

/// What `aeroarm compare` was given: a scenario to run, or the directory of a finished run.
enum CompareInput {
    /// A scenario file, loaded (any family).
    Scenario(Box<kind::AnyScenario>),
    /// A finished run's directory and its summary.
    Run(Box<aeroarm_io::Summary>),
}

impl CompareInput {
    /// Load `p`: a directory is a finished run (its `summary.json`), a file a scenario.
    fn load(p: &Path) -> Result<Self, CliError> {
        if p.is_dir() {
            kind::run_dir(p, "compare")?;
            let s = aeroarm_io::Summary::read(&p.join("summary.json")).map_err(|e| CliError::Input(e.to_string()))?;
            return Ok(CompareInput::Run(Box::new(s)));
        }
        Ok(CompareInput::Scenario(Box::new(kind::load_any(p)?)))
    }

    fn family(&self) -> aeroarm_sim::scenario::Family {
        match self {
            CompareInput::Scenario(s) => s.family(),
            CompareInput::Run(s) => aeroarm_plot::compare::FamilyColumns::of_summary(s).family,
        }
    }

    /// The label's source: the scenario's name, the run directory's name.
    fn name(&self, p: &Path) -> String {
        match self {
            CompareInput::Scenario(s) => s.name().to_string(),
            CompareInput::Run(_) => p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        }
    }
}

/// `aeroarm compare A B ...` of scenarios (run each into `out/LABEL/`) or finished runs' directories
/// (compared where they are) of one family, any family: the one path for all (the family gives
/// the columns, `aeroarm_plot::compare`); the overlaid figures, compare.md and compare.json.
fn cmd_compare(paths: &[PathBuf], out: &Path, quiet: bool, outputs: Outputs, force: bool) -> Result<(), CliError> {
    // Every input must be valid, and all of one family, before anything runs or is written.
    let inputs: Vec<CompareInput> = paths.iter().map(|p| CompareInput::load(p)).collect::<Result<_, _>>()?;
    let family = inputs[0].family();
    if let Some((i, other)) = inputs.iter().enumerate().find(|(_, x)| x.family() != family) {
        return Err(CliError::Input(format!(
            "{} is a {} {}, {} a {} one: `aeroarm compare` compares runs of one plant family (the same columns and \
             metrics); compare the {} and the {} ones separately",
            paths[0].display(),
            family.label(),
            if matches!(inputs[0], CompareInput::Run(_)) { "run" } else { "scenario" },
            paths[i].display(),
            other.family().label(),
            family.label(),
            other.family().label(),
        )));
    }
    let named: Vec<(PathBuf, String)> = paths.iter().zip(&inputs).map(|(p, x)| (p.clone(), x.name(p))).collect();
    let labels = run_labels(&named);
    prepare(out, output::Kind::Compare, force)?;
    let mut dirs = Vec::new();
    let mut metrics = Vec::new();
    for ((input, label), path) in inputs.iter().zip(&labels).zip(paths) {
        let dir = match input {
            CompareInput::Run(_) => path.clone(),
            CompareInput::Scenario(scn) => {
                let dir = out.join(label);
                prepare(&dir, output::Kind::Run, force)?;
                // A run that stopped early (diverged, crashed, left its envelope) is a result: its
                // files are complete up to the stop, and the table and the legend give its status.
                let ran = match &**scn {
                    kind::AnyScenario::Planar(s) => run::run_into(&**s, &dir, quiet, outputs),
                    kind::AnyScenario::Spatial(s) => run::run_into(&**s, &dir, quiet, outputs),
                    kind::AnyScenario::Multirotor(s) => run::run_into(&**s, &dir, quiet, outputs),
                };
                match ran {
                    Ok(()) | Err(CliError::Stopped(_)) => {}
                    Err(e) => return Err(e),
                }
                dir
            }
        };
        // the tables' metrics stream every row of the file: exact without holding it
        metrics.push(aeroarm_plot::compare::metrics_of_run(label, &dir)?);
        dirs.push(dir);
    }
    let md = aeroarm_plot::compare::markdown(&metrics);
    let js = aeroarm_plot::compare::json(&metrics);
    let js_text = match serde_json::to_string_pretty(&js) {
        Ok(t) => t + "\n",
        Err(e) => return Err(CliError::Io(format!("encoding compare.json: {e}"))),
    };
    if outputs.plots {
        draw_compare(family, &dirs, &labels, out, quiet)?;
    }
    // The tables last: they exist only when everything else succeeded.
    for (name, bytes) in [("compare.json", js_text.as_bytes()), ("compare.md", md.as_bytes())] {
        let p = out.join(name);
        if let Err(e) = output::write_atomic(&p, bytes) {
            return Err(CliError::Io(format!("cannot write {}: {e}", p.display())));
        }
    }
    print!("{md}");
    if !quiet {
        eprintln!("compare: {} runs -> {} (compare.md, compare.json)", dirs.len(), out.display());
    }
    Ok(())
}

/// The overlaid figures of `aeroarm compare` into `out`: the planar four (fig4_uav, arm, inputs,
/// contact), or the 3-D and multirotor base position error and contact force; each run's rows
/// thinned (bounded memory whatever the duration).
fn draw_compare(
    family: aeroarm_sim::scenario::Family,
    dirs: &[PathBuf],
    labels: &[String],
    out: &Path,
    quiet: bool,
) -> Result<(), CliError> {
    if family == aeroarm_sim::scenario::Family::Planar {
        let mut runs = Vec::new();
        for (dir, label) in dirs.iter().zip(labels) {
            let mut run = aeroarm_plot::Run::load(dir)?;
            run.label = label.clone();
            runs.push(run);
        }
        return draw(&runs, out, quiet);
    }
    let cols = ["t", "x", "y", "z", "x_ref", "y_ref", "z_ref", "f_c"];
    let mut runs = Vec::new();
    for (dir, label) in dirs.iter().zip(labels) {
        let mut run = aeroarm_plot::data3d::Run3::load_columns(dir, &cols, &cols, aeroarm_io::MAX_MEMORY_ROWS)
            .map_err(view::view_error)?;
        run.label = if run.info.status == "ok" { label.clone() } else { format!("{label} ({})", run.info.status) };
        runs.push(run);
    }
    let refs: Vec<&aeroarm_plot::data3d::Run3> = runs.iter().collect();
    let started = std::time::Instant::now();
    let files = aeroarm_plot::figures3d::write_compare_overlays(&refs, out)
        .map_err(|e| CliError::Io(format!("drawing the figures into {} failed: {e}", out.display())))?;
    if !quiet {
        eprintln!(
            "{} figures (PNG + SVG) in {:.2} s -> {}",
            files.len() / 2,
            started.elapsed().as_secs_f64(),
            out.display()
        );
    }
    Ok(())
}

/// Run `simulate` (given the progress callback) under the progress bar of a run `name` of
/// `steps` grid steps; its result and the wall time it took \[s\].
pub(crate) fn with_progress<T>(
    name: &str,
    steps: u64,
    quiet: bool,
    simulate: impl FnOnce(&mut dyn FnMut(f64)) -> T,
) -> (T, f64) {
    let bar = progress_bar(name, steps, quiet);
    let mut on_progress = |f: f64| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
    };
    let started = std::time::Instant::now();
    let result = simulate(&mut on_progress);
    let wall_time = started.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    (result, wall_time)
}

/// The error of a run `name` into `out` that could not finish (`e`; the recorder already dropped,
/// so the rows so far are complete under their partial name): interrupted by SIGINT (said on
/// stderr), or an I/O error naming the partial file.
pub(crate) fn run_failed(name: &str, out: &Path, e: impl std::fmt::Display) -> CliError {
    let partial = out.join("trajectory.csv.partial");
    if interrupt::interrupted() {
        eprintln!(
            "{name}: interrupted (SIGINT); rows so far are in {} (incomplete), no summary.json",
            partial.display()
        );
        return CliError::Interrupted;
    }
    CliError::Io(format!("{name}: {e}; rows so far are in {} (incomplete)", partial.display()))
}

/// `NAME: D s simulated in W s (S steps/s, Rx real time)`: how fast a run of `steps` grid steps
/// and `duration` simulated seconds went in `wall_time` \[s\].
pub(crate) fn simulated(name: &str, duration: f64, wall_time: f64, steps: u64) -> String {
    format!(
        "{name}: {duration} s simulated in {wall_time:.3} s ({:.0} steps/s, {:.0}x real time)",
        steps as f64 / wall_time.max(1e-12),
        duration / wall_time.max(1e-12)
    )
}

/// Say on stderr what the monitors saw run on and why the run `name` stopped early, if it did
/// (then whether it did: the one-line summary is for finished runs).
pub(crate) fn report_events_and_stop(
    name: &str,
    out: &Path,
    summary: &output::Summary,
    stop: Option<&aeroarm_sim::runner::Stop>,
) -> bool {
    for e in summary.monitor_events.iter().filter(|e| e.ran_on) {
        eprintln!("warning: {name}: {}", e.message);
    }
    let Some(stop) = stop else { return false };
    eprintln!(
        "{name}: {} at t = {:.4} s: {}; rows up to then are in {}, summary.json has status \"{}\"",
        stop.kind.as_str(),
        stop.t,
        stop.reason,
        out.join("trajectory.csv").display(),
        stop.kind.as_str()
    );
    true
}

/// The progress bar of a run of `steps` grid steps named `name` (none for short runs or without a
/// terminal).
pub(crate) fn progress_bar(name: &str, steps: u64, quiet: bool) -> Option<indicatif::ProgressBar> {
    // Only for long runs, and only when a person is watching.
    let long = steps > 2_000_000;
    if quiet || !long || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(name.to_string());
    Some(bar)
}
