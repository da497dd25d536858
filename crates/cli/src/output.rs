//! File output at the edge: the output directory (marker, cleaning: `aeroarm_io::outdir`) and
//! the monitors line; the files themselves (`trajectory.csv` streamed, `summary.json`) are written by aeroarm-io under
//! temporary names and renamed into place only when complete.

use aeroarm_core::control::ControllerKind;
use aeroarm_sim::runner::Metrics;
use aeroarm_sim::scenario::Scenario;
use std::path::Path;

/// trajectory.csv's streaming recorder and summary.json's schema live in aeroarm-io, and so does
/// the output directory's handling (marker, checks, cleaning).
pub use aeroarm_io::outdir::{check_dir, prepare_dir, Kind, MARKER};
pub use aeroarm_io::{write_atomic, CsvRecorder, Summary};

use crate::error::CliError;
use aeroarm_io::ros2::{Maybe, McapRecorder, Ros2Family};

/// The `trajectory.mcap` recorder of a run into `out` when `on` (`--mcap` or `[output] mcap`),
/// for a run laid out as `layout` says (the family's, `RunScenario::mcap_layout`).
pub fn mcap_recorder<R: Ros2Family>(
    out: &Path,
    on: bool,
    layout: impl FnOnce() -> R::Layout,
) -> Result<Maybe<McapRecorder<R>>, CliError> {
    if !on {
        return Ok(Maybe(None));
    }
    McapRecorder::create(out, layout())
        .map(|m| Maybe(Some(m)))
        .map_err(|e| CliError::Io(format!("cannot write {}: {e}", out.join("trajectory.mcap.partial").display())))
}

/// Close, sync and rename `trajectory.mcap` and write `metadata.yaml`, if the run writes them.
pub fn finish_mcap<R: Ros2Family>(mcap: Maybe<McapRecorder<R>>) -> std::io::Result<()> {
    mcap.0.map_or(Ok(()), |m| m.finish().map(|_| ()))
}

/// Write `dir/summary.json` (a sweep's) atomically: `summary.json.partial`, fsync, rename.
pub fn write_summary(dir: &Path, value: &serde_json::Value) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(&dir.join("summary.json"), text.as_bytes())
}

/// One compact line about the runtime monitors, for stderr: assumption (15), eq. (16)'s root,
/// actuator saturation and Prop. 1's bound; first the ground and a flip (always monitored) when
/// the run went on past them.
pub fn monitor_line(scn: &Scenario, m: &Metrics, events: &[aeroarm_io::MonitorEvent]) -> String {
    let mut parts = Vec::new();
    for e in events.iter().filter(|e| e.ran_on) {
        parts.push(format!("WARNING {} (no [limits] stopped it)", e.short()));
    }
    parts.push(assumption_15_part(m.assumption_15_violations, m.assumption_15_first_t));
    if m.vc_below_fe_samples > 0 {
        parts.push(root_part("f_e", m.vc_below_fe_samples, m.vc_below_fe_first_t, m.vc_below_fe_max_excess));
    }
    let names = <aeroarm_core::family::Planar as aeroarm_core::family::Family>::INPUT_NAMES;
    parts.push(saturation_part(names, &m.saturation_seconds, &m.saturation_first_t));
    if !matches!(scn.controller.kind, ControllerKind::OpenLoop(_)) {
        parts.push(prop1_phrase(
            "[f_e, f_m]",
            [m.max_arm_force, m.max_arm_force_commanded, m.prop1_force_bound],
            m.prop1_applies().then(|| m.prop1_bound_held()),
        ));
    }
    format!("monitors: {}", parts.join("; "))
}

/// `" from t = T s"` of a first instant, or nothing.
pub fn from_t(x: Option<f64>) -> String {
    x.map_or_else(String::new, |t| format!(" from t = {t:.3} s"))
}

/// The monitors line's part on assumption (15) of either family.
pub fn assumption_15_part(violations: u64, first_t: Option<f64>) -> String {
    if violations == 0 {
        "(15) held".to_string()
    } else {
        format!("(15) violated at {violations} samples{}", from_t(first_t))
    }
}

/// The monitors line's part on eq. (16)'s root: at how many samples |v_c| fell below the arm
/// force `arm` (`f_e`, `[f_e, f_l]`), from when, and by how much the force was too large.
pub fn root_part(arm: &str, samples: u64, first_t: Option<f64>, excess: f64) -> String {
    format!(
        "|v_c| < |{arm}| at {samples} samples{} (root clipped at 0, force too large by up to {excess:.3} N)",
        from_t(first_t)
    )
}

/// The monitors line's part on actuator saturation: the seconds each of the inputs `names`
/// spent saturated, from its first instant.
pub fn saturation_part(names: &[&str], seconds: &[f64], first_t: &[Option<f64>]) -> String {
    let sat: Vec<String> = (0..names.len())
        .filter(|&i| first_t[i].is_some())
        .map(|i| format!("{} {:.3} s{}", names[i], seconds[i], from_t(first_t[i])))
        .collect();
    if sat.is_empty() {
        "no actuator saturated".to_string()
    } else {
        format!("saturated: {}", sat.join(", "))
    }
}

/// The monitor line's Prop. 1 part: the largest arm force applied and commanded against the
/// bound `[applied, commanded, bound]` \[N\]; `held` is `None` where the bound does not apply
/// (a law that replaces the paper's arm loop has none): then it says so, never "BEYOND".
pub fn prop1_phrase(forces: &str, [applied, commanded, bound]: [f64; 3], held: Option<bool>) -> String {
    match held {
        Some(held) => format!(
            "max |{forces}| {applied:.3} N (commanded {commanded:.3} N) {} Prop. 1 bound {bound:.3} N ({:.2}x)",
            if held { "within" } else { "BEYOND" },
            commanded / bound
        ),
        None => format!(
            "max |{forces}| {applied:.3} N (commanded {commanded:.3} N), Prop. 1 bound not applicable (the law replaces eqs. 7-9)"
        ),
    }
}
