//! The 3-D side of the commands: `aeroarm run` on a `full-3d` scenario (trajectory.csv with the
//! 3-D columns, summary.json with its `spatial` part, then view.html and the figures through
//! [`crate::view`]; same output-directory rules, progress, interruption and exit codes as a
//! planar run, through the same helpers), and `aeroarm convert PLANAR.toml --to-3d`.

use crate::error::CliError;
use crate::{interrupt, output, Outputs};
use aeroarm_sim::spatial::{run3, Row3, Scenario3};
use std::path::Path;

/// Simulate the 3-D scenario `scn` into `out` (already prepared): trajectory.csv streamed under
/// its partial name and renamed when complete, then summary.json (the mark of a finished
/// result). A run that cannot finish leaves the partial file and no summary.
pub fn run_into3(scn: &Scenario3, out: &Path, quiet: bool, outputs: Outputs) -> Result<(), CliError> {
    let mcap = output::mcap_recorder(out, outputs.mcap || scn.output.mcap, scn.params.r, scn.params.h)?;
    let mut rec = match output::CsvRecorder::<Row3>::create_with_table(out) {
        Ok(r) => aeroarm_io::Tee(r, mcap),
        Err(e) => return Err(CliError::Io(format!("cannot write into {}: {e}", out.display()))),
    };
    let (result, wall_time) = crate::with_progress(&scn.name, scn.sim.steps, quiet, |on_progress| {
        run3(scn, &mut interrupt::Interruptible(&mut rec), on_progress)
    });
    let report = match result {
        Ok(report) => report,
        Err(e) => {
            drop(rec);
            return Err(crate::run_failed(&scn.name, out, e));
        }
    };
    let summary = output::Summary::new3(scn, &report, wall_time);
    let aeroarm_io::Tee(csv, mcap) = rec;
    if let Err(e) = csv.finish().and_then(|_| output::finish_mcap(mcap)).and_then(|_| summary.write(out)) {
        return Err(CliError::Io(format!("writing results into {} failed: {e}", out.display())));
    }
    let m = &report.metrics;
    if !crate::report_events_and_stop(&scn.name, out, &summary, report.stop.as_ref()) && !quiet {
        eprintln!(
            "{}; max position error {:.4} m, max tilt {:.4} rad, max yaw error {:.4} rad, \
             max |[f_e, f_l, f_m]| {:.3} N, max f_c {:.3} N, {:.2} s in contact -> {}",
            crate::simulated(&format!("{} (3-D)", scn.name), scn.duration, wall_time, scn.sim.steps),
            m.max_position_error,
            m.max_tilt,
            m.max_yaw_error,
            m.max_arm_force,
            m.max_f_c,
            m.time_in_contact,
            out.display(),
        );
        eprintln!("{}", monitor_line3(scn, &report.metrics));
    }
    // the 3-D pictures (crates/cli/src/view.rs): view.html and the five figures, from the files
    // just written, with the scenario's seven actuator ranges for the inputs' limit lines
    let pictures = crate::view::Pictures3 { figures: outputs.plots, view: outputs.view };
    if pictures.figures || pictures.view {
        let started = std::time::Instant::now();
        let limits = aeroarm_plot::data3d::InputLimits3::from(&scn.actuator_limits);
        let files = crate::view::write_run_pictures_3d(out, Some(&limits), pictures)?;
        if !quiet {
            eprintln!(
                "{} {} of a 3-D run in {:.2} s -> {}{}",
                files.len(),
                if files.len() == 1 { "picture" } else { "pictures" },
                started.elapsed().as_secs_f64(),
                out.display(),
                if pictures.view { format!(" (view: {})", out.join("view.html").display()) } else { String::new() }
            );
        }
    }
    match report.stop {
        None => Ok(()),
        Some(stop) => Err(CliError::Stopped(stop.kind)),
    }
}

/// The monitors of a 3-D run in one line: assumption (15), the vectoring root, saturation per
/// input and Prop. 1's bound.
fn monitor_line3(scn: &Scenario3, m: &aeroarm_sim::spatial::Metrics3) -> String {
    let mut parts = vec![output::assumption_15_part(m.assumption_15_violations, m.assumption_15_first_t)];
    if m.vc_below_arm_samples > 0 {
        let (n, t, excess) = (m.vc_below_arm_samples, m.vc_below_arm_first_t, m.vc_below_arm_max_excess);
        parts.push(output::root_part("[f_e, f_l]", n, t, excess));
    }
    let names = ["T", "F_x", "F_y", "tau_z", "f_m", "f_l", "f_e"];
    parts.push(output::saturation_part(&names, &m.saturation_seconds, &m.saturation_first_t));
    if scn.controller_kind != aeroarm_sim::spatial::scenario::Controller3Name::OpenLoop {
        parts.push(output::prop1_phrase(
            "[f_e, f_l, f_m]",
            [m.max_arm_force, m.max_arm_force_commanded, m.prop1_force_bound],
            m.prop1_applies().then(|| m.prop1_bound_held()),
        ));
    }
    format!("monitors: {}", parts.join("; "))
}

/// `aeroarm convert PLANAR.toml --to-3d [--out FILE] [--force]`: the 3-D scenario on stdout or
/// in FILE (written atomically; an existing FILE only with `--force`).
pub fn cmd_convert(path: &Path, out: Option<&Path>, force: bool) -> Result<(), CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Input(format!("cannot read scenario {}: {e}", path.display())))?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let converted = aeroarm_sim::spatial::convert::planar_to_3d(&text, &path.display().to_string(), &stem).map_err(
        |e| match &e {
            aeroarm_sim::spatial::convert::ConvertError::Scenario(_) => {
                match crate::kind::campaign_not_scenario(path) {
                    Some(m) => CliError::Input(m),
                    None => CliError::Input(e.to_string()),
                }
            }
            _ => CliError::Input(e.to_string()),
        },
    )?;
    // what is written must load: a converter bug is never a file that looks fine
    if let Err(e) = Scenario3::parse(&converted, "the converted scenario", &stem) {
        return Err(CliError::Io(format!(
            "internal error: the converted scenario of {} does not load: {e}",
            path.display()
        )));
    }
    match out {
        None => {
            print!("{converted}");
            Ok(())
        }
        Some(file) => {
            if file.is_dir() {
                return Err(CliError::Input(format!("--out {}: is a directory, not a file", file.display())));
            }
            if file.exists() && !force {
                return Err(CliError::Input(format!(
                    "--out {}: the file exists; use --force to replace it",
                    file.display()
                )));
            }
            output::write_atomic(file, converted.as_bytes())
                .map_err(|e| CliError::Io(format!("cannot write {}: {e}", file.display())))?;
            eprintln!("{} -> {} (3-D)", path.display(), file.display());
            Ok(())
        }
    }
}
