//! `aeroarm run`: one code path for every plant family ([`run_into`]) over what a family's
//! scenario adds ([`RunScenario`]: its simulation, its summary, its lines on stderr and its
//! pictures). Same output-directory rules, progress, interruption, files and exit codes for
//! every family.

use crate::error::CliError;
use crate::{interrupt, output, view, Outputs};
use aeroarm_io::ros2::{Chain, Geometry, MultirotorLayout, Ros2Family};
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::multirotor::{RowMr, ScenarioMr};
use aeroarm_sim::runner::{self, Recorder, RunError, RunReport};
use aeroarm_sim::scenario::Scenario;
use aeroarm_sim::spatial::{Row3, Scenario3};
use std::path::Path;

/// What `aeroarm run` reads of every family's scenario alike: the scenario types hold these
/// under the same names (`name`, `duration`, `sim.steps`, `warnings`, `output.mcap`), gathered
/// once by `run_facts!`.
pub(crate) struct Facts<'a> {
    /// The scenario's name.
    pub name: &'a str,
    /// Duration \[s\].
    pub duration: f64,
    /// Grid steps.
    pub steps: u64,
    /// Things that are allowed but probably not meant.
    pub warnings: &'a [String],
    /// `[output] mcap` of the file (`--mcap` also asks for trajectory.mcap).
    pub mcap: bool,
}

/// The [`Facts`] of a scenario of any shipped family.
macro_rules! run_facts {
    ($scn:expr) => {
        Facts {
            name: &$scn.name,
            duration: $scn.duration,
            steps: $scn.sim.steps,
            warnings: &$scn.warnings,
            mcap: $scn.output.mcap,
        }
    };
}

/// What `aeroarm run` needs of a family's scenario beyond the runner.
pub(crate) trait RunScenario {
    /// The plant family.
    type F: RunFamily<Row = Self::Row>;
    /// Its output row (trajectory.csv's table).
    type Row: aeroarm_io::Tabled + Ros2Family;
    /// The columns this scenario's trajectory.csv has (the row's whole table unless the family's
    /// columns depend on the scenario, as the multirotor's joints and rotors do).
    fn table(&self) -> aeroarm_io::Table<Self::Row> {
        aeroarm_io::Table::all()
    }
    /// What is kept in memory while the rows stream, for the pictures.
    type Keep: Recorder<Self::Row>;
    /// The facts every family's scenario holds alike ([`Facts`], `run_facts!`).
    fn facts(&self) -> Facts<'_>;
    /// The name as the lines on stderr give it (a 3-D run says so). Default: the name.
    fn label(&self) -> String {
        self.facts().name.to_string()
    }
    /// What trajectory.mcap's messages need besides the rows (the arm's mount, the tree).
    fn mcap_layout(&self) -> <Self::Row as Ros2Family>::Layout;
    /// The keeper of the rows the pictures `outputs` asks for need.
    fn keep(outputs: Outputs) -> Self::Keep;
    /// Simulate, rows to `rec`.
    fn simulate(
        &self,
        rec: &mut dyn Recorder<Self::Row>,
        progress: &mut dyn FnMut(f64),
    ) -> Result<RunReport<Self::F>, RunError>;
    /// summary.json of a run that took `wall_time` \[s\].
    fn summary(&self, report: &RunReport<Self::F>, wall_time: f64) -> output::Summary;
    /// The largest errors and forces of a finished run, for its line on stderr.
    fn metrics_phrase(&self, m: &<Self::F as RunFamily>::Metrics) -> String;
    /// The monitors' line on stderr.
    fn monitor_line(&self, m: &<Self::F as RunFamily>::Metrics, events: &[aeroarm_io::MonitorEvent]) -> String;
    /// Write view.html and the figures as `outputs` asks, into `out` where trajectory.csv and
    /// summary.json now are, from what was kept.
    fn pictures(
        &self,
        kept: Self::Keep,
        summary: output::Summary,
        out: &Path,
        outputs: Outputs,
        quiet: bool,
    ) -> Result<(), CliError>;
}

/// Simulate `scn` (of any family) into `out` (already prepared): trajectory.csv streamed under
/// its partial name and renamed when complete, then summary.json (the mark of a finished
/// result), then view.html and the figures as `outputs` asks. A run that cannot finish leaves the
/// partial file and no summary.
pub(crate) fn run_into<S: RunScenario>(scn: &S, out: &Path, quiet: bool, outputs: Outputs) -> Result<(), CliError> {
    run_into_with(scn, out, quiet, outputs, |rec, progress| scn.simulate(rec, progress), |_| {})
}

/// [`run_into`] with another source of the rows (`simulate`: `aeroarm px4`'s lockstep with its
/// peer) and a last word in summary.json (`patch`): the same files, messages and exit codes.
pub(crate) fn run_into_with<S: RunScenario>(
    scn: &S,
    out: &Path,
    quiet: bool,
    outputs: Outputs,
    simulate: impl FnOnce(&mut dyn Recorder<S::Row>, &mut dyn FnMut(f64)) -> Result<RunReport<S::F>, RunError>,
    patch: impl FnOnce(&mut output::Summary),
) -> Result<(), CliError> {
    // The rows stream to trajectory.csv; what the pictures draw is kept in memory too where the
    // family draws from memory (bounded: aeroarm_io::MAX_MEMORY_ROWS), so nothing re-reads it.
    let facts = scn.facts();
    let mcap = output::mcap_recorder(out, outputs.mcap || facts.mcap, || scn.mcap_layout())?;
    let mut rec = match output::CsvRecorder::<S::Row>::create_with_columns(out, scn.table()) {
        Ok(csv) => aeroarm_io::Tee(aeroarm_io::Tee(csv, S::keep(outputs)), mcap),
        Err(e) => return Err(CliError::Io(format!("cannot write into {}: {e}", out.display()))),
    };
    let (name, duration, steps) = (facts.name, facts.duration, facts.steps);
    let (result, wall_time) = crate::with_progress(name, steps, quiet, |on_progress| {
        simulate(&mut interrupt::Interruptible(&mut rec), on_progress)
    });
    let report = match result {
        Ok(report) => report,
        Err(e) => {
            // The rows so far stay under their partial name; no summary: nothing looks complete.
            drop(rec);
            return Err(crate::run_failed(name, out, e));
        }
    };
    // Trajectory first, then summary.json (the mark of a finished result), then the page and the
    // figures.
    let mut summary = scn.summary(&report, wall_time);
    patch(&mut summary);
    let aeroarm_io::Tee(aeroarm_io::Tee(csv, kept), mcap) = rec;
    if let Err(e) = csv.finish().and_then(|_| output::finish_mcap(mcap)).and_then(|_| summary.write(out)) {
        return Err(CliError::Io(format!("writing results into {} failed: {e}", out.display())));
    }
    if !crate::report_events_and_stop(name, out, &summary, report.stop.as_ref()) && !quiet {
        eprintln!(
            "{}; {} -> {}{}",
            crate::simulated(&scn.label(), duration, wall_time, steps),
            scn.metrics_phrase(&report.metrics),
            out.display(),
            if outputs.view { format!(" (view: {})", out.join("view.html").display()) } else { String::new() }
        );
        eprintln!("{}", scn.monitor_line(&report.metrics, &summary.monitor_events));
    }
    scn.pictures(kept, summary, out, outputs, quiet)?;
    match report.stop {
        None => Ok(()),
        Some(stop) => Err(CliError::Stopped(stop.kind)),
    }
}

impl RunScenario for Scenario {
    type F = aeroarm_core::family::Planar;
    type Row = runner::Row;
    type Keep = aeroarm_io::TrajectoryRecorder;
    fn facts(&self) -> Facts<'_> {
        run_facts!(self)
    }
    fn mcap_layout(&self) -> Chain<runner::Row> {
        let p = &self.plant.params;
        Chain::new(Geometry { mount: [p.r, 0.0, 0.0 - p.h] })
    }
    fn keep(outputs: Outputs) -> Self::Keep {
        let mut keep: Vec<aeroarm_io::Col> = Vec::new();
        if outputs.view {
            keep.extend(view::VIEW_COLUMNS);
        }
        if outputs.plots {
            keep.extend(aeroarm_plot::FIGURE_COLUMNS);
        }
        aeroarm_io::TrajectoryRecorder::new(&keep)
    }
    fn simulate(&self, rec: &mut dyn Recorder, progress: &mut dyn FnMut(f64)) -> Result<RunReport, RunError> {
        runner::run(self, rec, progress)
    }
    fn summary(&self, report: &RunReport, wall_time: f64) -> output::Summary {
        output::Summary::new(self, report, wall_time)
    }
    fn metrics_phrase(&self, m: &runner::Metrics) -> String {
        format!(
            "max position error {:.4} m, max |f_e| {:.3} N, max |f_m| {:.3} N, max f_c {:.3} N, {:.2} s in contact",
            m.max_position_error, m.max_abs_f_e, m.max_abs_f_m, m.max_f_c, m.time_in_contact,
        )
    }
    fn monitor_line(&self, m: &runner::Metrics, events: &[aeroarm_io::MonitorEvent]) -> String {
        output::monitor_line(self, m, events)
    }
    fn pictures(
        &self,
        kept: Self::Keep,
        summary: output::Summary,
        out: &Path,
        outputs: Outputs,
        quiet: bool,
    ) -> Result<(), CliError> {
        // the page and the figures get what `aeroarm view` and `aeroarm plot` read back from the
        // files
        let (summary_path, csv_path) = (out.join("summary.json"), out.join("trajectory.csv"));
        let (mut summary, mut trajectory) = (summary, kept.into_trajectory());
        if outputs.view {
            let data = view::run_data(summary, trajectory, &summary_path, &csv_path)?;
            if let Err(e) = view::write_view_of(&data, out) {
                return Err(CliError::Io(format!("writing {} failed: {e}", out.join("view.html").display())));
            }
            (summary, trajectory) = (data.summary, data.trajectory);
        }
        if outputs.plots {
            let run = aeroarm_plot::Run::new(&summary, trajectory, &csv_path.display().to_string())?;
            crate::draw(&[run], out, quiet)?;
        }
        Ok(())
    }
}

impl RunScenario for Scenario3 {
    type F = aeroarm_core::family::Spatial;
    type Row = Row3;
    type Keep = runner::NullRecorder;
    fn facts(&self) -> Facts<'_> {
        run_facts!(self)
    }
    fn label(&self) -> String {
        format!("{} (3-D)", self.name)
    }
    fn mcap_layout(&self) -> Chain<Row3> {
        Chain::new(Geometry { mount: [self.params.r, 0.0, 0.0 - self.params.h] })
    }
    /// The 3-D pictures read the files back ([`view::write_run_pictures_3d`]).
    fn keep(_: Outputs) -> Self::Keep {
        runner::NullRecorder
    }
    fn simulate(
        &self,
        rec: &mut dyn Recorder<Row3>,
        progress: &mut dyn FnMut(f64),
    ) -> Result<RunReport<Self::F>, RunError> {
        aeroarm_sim::spatial::run3(self, rec, progress)
    }
    fn summary(&self, report: &RunReport<Self::F>, wall_time: f64) -> output::Summary {
        output::Summary::new3(self, report, wall_time)
    }
    fn metrics_phrase(&self, m: &aeroarm_sim::spatial::Metrics3) -> String {
        format!(
            "max position error {:.4} m, max tilt {:.4} rad, max yaw error {:.4} rad, max |[f_e, f_l, f_m]| {:.3} N, \
             max f_c {:.3} N, {:.2} s in contact",
            m.max_position_error, m.max_tilt, m.max_yaw_error, m.max_arm_force, m.max_f_c, m.time_in_contact,
        )
    }
    /// Assumption (15), the vectoring root, saturation per input and Prop. 1's bound.
    fn monitor_line(&self, m: &aeroarm_sim::spatial::Metrics3, _: &[aeroarm_io::MonitorEvent]) -> String {
        let mut parts = vec![output::assumption_15_part(m.assumption_15_violations, m.assumption_15_first_t)];
        if m.vc_below_arm_samples > 0 {
            let (n, t, excess) = (m.vc_below_arm_samples, m.vc_below_arm_first_t, m.vc_below_arm_max_excess);
            parts.push(output::root_part("[f_e, f_l]", n, t, excess));
        }
        let names = <Self::F as aeroarm_core::family::Family>::INPUT_NAMES;
        parts.push(output::saturation_part(names, &m.saturation_seconds, &m.saturation_first_t));
        if self.controller_kind != aeroarm_sim::spatial::scenario::Controller3Name::OpenLoop {
            parts.push(output::prop1_phrase(
                "[f_e, f_l, f_m]",
                [m.max_arm_force, m.max_arm_force_commanded, m.prop1_force_bound],
                m.prop1_applies().then(|| m.prop1_bound_held()),
            ));
        }
        format!("monitors: {}", parts.join("; "))
    }
    /// view.html and the five figures, from the files just written, with the scenario's seven
    /// actuator ranges for the inputs' limit lines.
    fn pictures(
        &self,
        _: runner::NullRecorder,
        _: output::Summary,
        out: &Path,
        outputs: Outputs,
        quiet: bool,
    ) -> Result<(), CliError> {
        let pictures = view::Pictures3 { figures: outputs.plots, view: outputs.view };
        if !(pictures.figures || pictures.view) {
            return Ok(());
        }
        let started = std::time::Instant::now();
        let limits = aeroarm_plot::data3d::InputLimits3::from(&self.actuator_limits);
        let files = view::write_run_pictures_3d(out, Some(&limits), pictures)?;
        if !quiet {
            eprintln!(
                "{} {} of a 3-D run in {:.2} s -> {}",
                files.len(),
                if files.len() == 1 { "picture" } else { "pictures" },
                started.elapsed().as_secs_f64(),
                out.display(),
            );
        }
        Ok(())
    }
}

impl RunScenario for ScenarioMr {
    type F = aeroarm_core::family::Multirotor;
    type Row = RowMr;
    type Keep = runner::NullRecorder;
    /// The columns of the scenario's joints (named by the URDF) and rotors.
    fn table(&self) -> aeroarm_io::Table<RowMr> {
        aeroarm_io::columns_multirotor::table(&self.urdf.joint_names, self.params.rotor_count)
    }
    fn facts(&self) -> Facts<'_> {
        run_facts!(self)
    }
    fn label(&self) -> String {
        format!("{} (multirotor)", self.name)
    }
    fn mcap_layout(&self) -> MultirotorLayout {
        MultirotorLayout::new(self)
    }
    fn keep(_: Outputs) -> Self::Keep {
        runner::NullRecorder
    }
    fn simulate(
        &self,
        rec: &mut dyn Recorder<RowMr>,
        progress: &mut dyn FnMut(f64),
    ) -> Result<RunReport<Self::F>, RunError> {
        aeroarm_sim::multirotor::run_mr(self, rec, progress)
    }
    fn summary(&self, report: &RunReport<Self::F>, wall_time: f64) -> output::Summary {
        output::Summary::new_mr(self, report, wall_time)
    }
    fn metrics_phrase(&self, m: &aeroarm_sim::multirotor::MetricsMr) -> String {
        format!(
            "max position error {:.4} m, max tilt {:.4} rad, max yaw error {:.4} rad, max f_c {:.3} N, {:.2} s in \
             contact",
            m.max_position_error, m.max_tilt, m.max_yaw_error, m.max_f_c, m.time_in_contact,
        )
    }
    /// Saturation per input (by the scenario's input names) and the allocation.
    fn monitor_line(&self, m: &aeroarm_sim::multirotor::MetricsMr, _: &[aeroarm_io::MonitorEvent]) -> String {
        let inputs = aeroarm_io::summary_mr::input_names(self);
        let names: Vec<&str> = inputs.iter().map(|(n, _)| n.as_str()).collect();
        let seconds: Vec<f64> = inputs.iter().map(|(_, i)| m.saturation_seconds[*i]).collect();
        let first: Vec<Option<f64>> = inputs.iter().map(|(_, i)| m.saturation_first_t[*i]).collect();
        let mut parts = vec![output::saturation_part(&names, &seconds, &first)];
        if m.allocation_saturated_samples > 0 {
            parts.push(format!(
                "the allocation left the least-squares thrusts at {} control samples",
                m.allocation_saturated_samples
            ));
        }
        format!("monitors: {}", parts.join("; "))
    }
    /// view.html and the six figures, from the files just written, with the scenario's URDF and
    /// rotor table ([`view::write_run_pictures_mr`]).
    fn pictures(
        &self,
        _: Self::Keep,
        _: output::Summary,
        out: &Path,
        outputs: Outputs,
        quiet: bool,
    ) -> Result<(), CliError> {
        let which = view::Pictures3 { figures: outputs.plots, view: outputs.view };
        if !(which.figures || which.view) {
            return Ok(());
        }
        let started = std::time::Instant::now();
        let rotors = &self.params.rotors[..self.params.rotor_count];
        let vehicle = view::VehicleMr { urdf: &self.urdf, rotors };
        let files = view::write_run_pictures_mr(out, Some(&vehicle), which, quiet)?;
        if !quiet {
            eprintln!(
                "{} pictures of a multirotor run in {:.2} s -> {}",
                files.len(),
                started.elapsed().as_secs_f64(),
                out.display()
            );
        }
        Ok(())
    }
}
