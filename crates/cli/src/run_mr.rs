//! The multirotor side of `aeroarm run` (`[plant] model = "multirotor"`): trajectory.csv with
//! the multirotor columns (`q_<joint>` by URDF name, `thrust_<i>`, ...), summary.json with its
//! `multirotor` part; same output-directory rules, progress, interruption and exit codes as the
//! other families; then view.html and the figures ([`crate::view::write_run_pictures_mr`], with
//! the scenario's URDF and rotor table).

use crate::error::CliError;
use crate::{interrupt, output, Outputs};
use aeroarm_io::columns_mr::{CsvRecorderMr, TableMr};
use aeroarm_sim::multirotor::{run_mr, RowMr, RunReportMr, ScenarioMr};
use aeroarm_sim::runner::{Recorder, RunError};
use std::path::Path;

/// Simulate the multirotor scenario `scn` into `out` (already prepared).
pub fn run_into_mr(scn: &ScenarioMr, out: &Path, quiet: bool, outputs: Outputs) -> Result<(), CliError> {
    run_into_mr_with(scn, out, quiet, outputs, |rec, progress| run_mr(scn, rec, progress), |_| {})
}

/// [`run_into_mr`] with another way to produce the rows (`simulate`: `aeroarm px4`'s lockstep)
/// and a last word in summary.json (`patch`): the same files, messages and exit codes.
pub fn run_into_mr_with(
    scn: &ScenarioMr,
    out: &Path,
    quiet: bool,
    outputs: Outputs,
    simulate: impl FnOnce(&mut dyn Recorder<RowMr>, &mut dyn FnMut(f64)) -> Result<RunReportMr, RunError>,
    patch: impl FnOnce(&mut output::Summary),
) -> Result<(), CliError> {
    let table = TableMr::new(&scn.urdf.joint_names, scn.params.rotor_count);
    let mut rec = match CsvRecorderMr::create(out, table) {
        Ok(r) => r,
        Err(e) => return Err(CliError::Io(format!("cannot write into {}: {e}", out.display()))),
    };
    let (result, wall_time) = crate::with_progress(&scn.name, scn.sim.steps, quiet, |on_progress| {
        simulate(&mut interrupt::Interruptible(&mut rec), on_progress)
    });
    let report = match result {
        Ok(report) => report,
        Err(e) => {
            drop(rec);
            return Err(crate::run_failed(&scn.name, out, e));
        }
    };
    let mut summary = output::Summary::new_mr(scn, &report, wall_time);
    patch(&mut summary);
    if let Err(e) = rec.finish().and_then(|_| summary.write(out)) {
        return Err(CliError::Io(format!("writing results into {} failed: {e}", out.display())));
    }
    let m = &report.metrics;
    if !crate::report_events_and_stop(&scn.name, out, &summary, report.stop.as_ref()) && !quiet {
        eprintln!(
            "{}; max position error {:.4} m, max tilt {:.4} rad, max yaw error {:.4} rad, max f_c {:.3} N, \
             {:.2} s in contact -> {}",
            crate::simulated(&format!("{} (multirotor)", scn.name), scn.duration, wall_time, scn.sim.steps),
            m.max_position_error,
            m.max_tilt,
            m.max_yaw_error,
            m.max_f_c,
            m.time_in_contact,
            out.display(),
        );
    }
    let which = crate::view::Pictures3 { figures: outputs.plots, view: outputs.view };
    if which.figures || which.view {
        let started = std::time::Instant::now();
        let rotors = &scn.params.rotors[..scn.params.rotor_count];
        let vehicle = crate::view::VehicleMr { urdf: &scn.urdf, rotors };
        let files = crate::view::write_run_pictures_mr(out, Some(&vehicle), which, quiet)?;
        if !quiet {
            eprintln!(
                "{} pictures of a multirotor run in {:.2} s -> {}",
                files.len(),
                started.elapsed().as_secs_f64(),
                out.display()
            );
        }
    }
    match report.stop {
        None => Ok(()),
        Some(stop) => Err(CliError::Stopped(stop.kind)),
    }
}
