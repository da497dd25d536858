//! File output at the edge: the output directory (marker, cleaning) and the monitors line; the
//! files themselves (`trajectory.csv` streamed, `summary.json`) are written by aeroarm-io under
//! temporary names and renamed into place only when complete.

use aeroarm_core::control::ControllerKind;
use aeroarm_sim::runner::Metrics;
use aeroarm_sim::scenario::Scenario;
use std::path::{Path, PathBuf};

/// trajectory.csv's streaming recorder and summary.json's schema live in aeroarm-io.
pub use aeroarm_io::{write_atomic, CsvRecorder, Summary};

/// The marker that says a directory holds aeroarm results (and may be replaced by a new run).
pub const MARKER: &str = ".aeroarm-output";

/// Why an output directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum DirError {
    /// It holds a file of an output's name that aeroarm did not write.
    #[error("output directory {} already holds {} which aeroarm did not write (no {MARKER} marker); choose another --out or pass --force to replace it", .0.display(), .1)]
    NotOurs(PathBuf, String),
    /// It cannot be created or cleaned.
    #[error("cannot prepare output directory {}: {}", .0.display(), .1)]
    Io(PathBuf, std::io::Error),
}

/// Whether a file name is one of the outputs a run writes.
fn is_result_name(name: &str) -> bool {
    let ext = Path::new(name).extension().and_then(|e| e.to_str()).unwrap_or("");
    matches!(name, "trajectory.csv" | "summary.json" | "view.html" | "runs.csv" | "compare.md" | "compare.json")
        || name.ends_with(".partial")
        || matches!(ext, "png" | "svg" | "gif")
}

/// Make `dir` ready for a new result. Files of other names (a scenario kept next to its results,
/// say) are never touched. Output files of an earlier aeroarm run (the directory has the marker)
/// are removed, summary.json first so that nothing stale looks complete; output-named files that
/// aeroarm did not write are never overwritten unless `force`.
pub fn prepare_dir(dir: &Path, force: bool) -> Result<(), DirError> {
    let io = |e| DirError::Io(dir.to_path_buf(), e);
    std::fs::create_dir_all(dir).map_err(io)?;
    let ours = dir.join(MARKER).exists();
    let mut results = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let p = entry.map_err(io)?.path();
        if p.is_file() && p.file_name().and_then(|n| n.to_str()).is_some_and(is_result_name) {
            results.push(p);
        }
    }
    if !ours && !force {
        if let Some(p) = results.first() {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            return Err(DirError::NotOurs(dir.to_path_buf(), name));
        }
    }
    results.sort_by_key(|p| !p.ends_with("summary.json"));
    for p in &results {
        std::fs::remove_file(p).map_err(io)?;
    }
    std::fs::write(dir.join(MARKER), "This directory holds the output of `aeroarm run`; a new run replaces it.\n")
        .map_err(io)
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
    let t = |x: Option<f64>| x.map_or_else(String::new, |t| format!(" from t = {t:.3} s"));
    let mut parts = Vec::new();
    for e in events.iter().filter(|e| e.ran_on) {
        parts.push(format!("WARNING {} (no [limits] stopped it)", e.short()));
    }
    if m.assumption_15_violations == 0 {
        parts.push("(15) held".to_string());
    } else {
        parts.push(format!("(15) violated at {} samples{}", m.assumption_15_violations, t(m.assumption_15_first_t)));
    }
    if m.vc_below_fe_samples > 0 {
        parts.push(format!(
            "|v_c| < |f_e| at {} samples{} (root clipped at 0, force too large by up to {:.3} N)",
            m.vc_below_fe_samples,
            t(m.vc_below_fe_first_t),
            m.vc_below_fe_max_excess
        ));
    }
    let names = ["T", "F", "f_m", "f_e"];
    let sat: Vec<String> = (0..4)
        .filter(|&i| m.saturation_first_t[i].is_some())
        .map(|i| format!("{} {:.3} s{}", names[i], m.saturation_seconds[i], t(m.saturation_first_t[i])))
        .collect();
    parts.push(if sat.is_empty() {
        "no actuator saturated".to_string()
    } else {
        format!("saturated: {}", sat.join(", "))
    });
    if !matches!(scn.controller.kind, ControllerKind::OpenLoop(_)) {
        parts.push(format!(
            "max |[f_e, f_m]| {:.3} N (commanded {:.3} N) {} Prop. 1 bound {:.3} N ({:.2}x)",
            m.max_arm_force,
            m.max_arm_force_commanded,
            if m.prop1_bound_held() { "within" } else { "BEYOND" },
            m.prop1_force_bound,
            m.prop1_ratio_commanded()
        ));
    }
    format!("monitors: {}", parts.join("; "))
}
