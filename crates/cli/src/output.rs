//! File output at the edge: `trajectory.csv` (streamed) and `summary.json`, written under
//! temporary names and renamed into place only when complete.

use aeroarm_core::control::ControllerKind;
use aeroarm_sim::runner::{Metrics, Recorder, Row, RunReport};
use aeroarm_sim::scenario::Scenario;
use serde_json::json;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The columns of trajectory.csv.
pub use aeroarm_sim::runner::COLUMNS;

/// Streams rows to `trajectory.csv.partial`; [`CsvRecorder::finish`] renames it into place.
pub struct CsvRecorder {
    out: BufWriter<File>,
    partial: PathBuf,
    final_path: PathBuf,
    line: String,
}

impl CsvRecorder {
    /// Create `dir/trajectory.csv.partial` and write the header.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        let partial = dir.join("trajectory.csv.partial");
        let mut out = BufWriter::with_capacity(1 << 16, File::create(&partial)?);
        writeln!(out, "{}", COLUMNS.join(","))?;
        Ok(Self { out, partial, final_path: dir.join("trajectory.csv"), line: String::with_capacity(512) })
    }

    /// Flush, sync and rename to `trajectory.csv`.
    pub fn finish(mut self) -> std::io::Result<PathBuf> {
        self.out.flush()?;
        self.out.get_ref().sync_all()?;
        std::fs::rename(&self.partial, &self.final_path)?;
        Ok(self.final_path)
    }
}

impl Recorder for CsvRecorder {
    fn record(&mut self, row: &Row) -> std::io::Result<()> {
        self.line.clear();
        row.write_csv(&mut self.line);
        self.out.write_all(self.line.as_bytes())
    }
}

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

/// Write `dir/summary.json` atomically (temporary name, then rename).
pub fn write_summary(dir: &Path, value: &serde_json::Value) -> std::io::Result<()> {
    let tmp = dir.join("summary.json.partial");
    {
        let mut f = BufWriter::new(File::create(&tmp)?);
        serde_json::to_writer_pretty(&mut f, value)?;
        f.write_all(b"\n")?;
        f.flush()?;
        f.get_ref().sync_all()?;
    }
    std::fs::rename(&tmp, dir.join("summary.json"))
}

/// Write `path` atomically: a temporary name next to it, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

fn state_json(s: &aeroarm_core::State) -> serde_json::Value {
    let names = ["x", "y", "theta", "d_m", "d_e", "x_dot", "y_dot", "theta_dot", "d_m_dot", "d_e_dot"];
    let mut map = serde_json::Map::new();
    for (i, n) in names.iter().enumerate() {
        map.insert((*n).into(), json!(s[i]));
    }
    serde_json::Value::Object(map)
}

/// How eq. (16) treats `|v_c| < |f_e|` (written into summary.json next to the counts).
pub const VC_BELOW_FE_HANDLING: &str = "root clipped at zero: s = sqrt(max(|v_c|^2 - f_e^2, 0)) = 0, T_c = f_m, \
theta_c = arg(v_c) - sign(f_e) pi/2; the force R(theta_c)[-f_e, T_c - f_m] then points along v_c with magnitude \
|f_e|, too large by |f_e| - |v_c| (max in vc_below_fe_max_excess)";

/// One compact line about the runtime monitors, for stderr: assumption (15), eq. (16)'s root,
/// actuator saturation and Prop. 1's bound.
pub fn monitor_line(scn: &Scenario, m: &Metrics) -> String {
    let t = |x: Option<f64>| x.map_or_else(String::new, |t| format!(" from t = {t:.3} s"));
    let mut parts = Vec::new();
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

/// What a viewer needs to draw the scene to scale: the arm base offsets r, h and the flap lever
/// arm c [m] (Sec. II-A), and the wall position x-bar [m] (`null` without a wall).
fn geometry_json(scn: &Scenario) -> serde_json::Value {
    let p = &scn.plant.params;
    json!({ "r": p.r, "h": p.h, "c": p.c, "wall_x": scn.contact.wall_x() })
}

/// The summary of a completed run.
pub fn summary(scn: &Scenario, rep: &RunReport, wall_time: f64) -> serde_json::Value {
    let m = &rep.metrics;
    let steps = scn.sim.steps;
    let sim_rate = if wall_time > 0.0 { steps as f64 / wall_time } else { f64::INFINITY };
    let (status, stop) = match &rep.stop {
        None => ("ok", serde_json::Value::Null),
        Some(s) => (s.kind.as_str(), json!({ "t": s.t, "reason": s.reason })),
    };
    let sat4 = |v: [f64; 4]| json!({ "T": v[0], "F": v[1], "f_m": v[2], "f_e": v[3] });
    let first4 = |v: [Option<f64>; 4]| json!({ "T": v[0], "F": v[1], "f_m": v[2], "f_e": v[3] });
    let closed_loop = !matches!(scn.controller.kind, ControllerKind::OpenLoop(_));
    let mut summary = json!({
        "status": status,
        "stop": stop,
        "t_end": rep.t_end,
        "warnings": scn.warnings,
        "scenario": scn.name,
        "model": scn.plant.model.as_str(),
        "controller": scn.controller_kind.as_str(),
        "kappa_m_sign": scn.gains.kappa_m_sign.as_str(),
        "contact_model": scn.contact.model.as_str(),
        "wall_x": scn.contact.wall_x,
        "actuators": {
            "T": <[f64; 2]>::from(scn.controller.limits.thrust),
            "F": <[f64; 2]>::from(scn.controller.limits.flap),
            "f_m": <[f64; 2]>::from(scn.controller.limits.f_m),
            "f_e": <[f64; 2]>::from(scn.controller.limits.f_e),
        },
        "integrator": scn.sim.integrator.as_str(),
        "duration": scn.duration,
        "steps": steps,
        "integrator_steps": rep.stats.steps,
        "rejected_steps": rep.stats.rejected,
        "derivative_evaluations": rep.stats.evaluations,
        "control_samples": rep.samples,
        "rows": rep.rows,
        "wall_clock_s": wall_time,
        "steps_per_s": sim_rate,
        "real_time_factor": if wall_time > 0.0 { scn.duration / wall_time } else { f64::INFINITY },
        "max_position_error": m.max_position_error,
        "max_abs_theta": m.max_abs_theta,
        "max_abs_f_e": m.max_abs_f_e,
        "max_abs_f_m": m.max_abs_f_m,
        "max_arm_force": m.max_arm_force,
        "max_arm_force_commanded": m.max_arm_force_commanded,
        "max_f_c": m.max_f_c,
        "time_in_contact": m.time_in_contact,
        "contact_onsets": m.contact_onsets,
        "contact_switches": rep.stats.switches,
        "saturation_fraction": {
            "T": m.saturation_fraction[0],
            "F": m.saturation_fraction[1],
            "f_m": m.saturation_fraction[2],
            "f_e": m.saturation_fraction[3],
        },
        "assumption_15_violations": m.assumption_15_violations,
        "vc_below_fe_samples": m.vc_below_fe_samples,
        "final_state": state_json(&rep.final_state),
        "final_in_contact": rep.final_in_contact,
    });
    // Runtime monitors (a second literal: one would exceed the json! macro's recursion limit).
    let monitors = json!({
        "prop1_force_bound": m.prop1_force_bound,
        "prop1_ratio": m.prop1_ratio(),
        "prop1_ratio_commanded": m.prop1_ratio_commanded(),
        "prop1_bound_held": if closed_loop { json!(m.prop1_bound_held()) } else { serde_json::Value::Null },
        "saturation_seconds": sat4(m.saturation_seconds),
        "saturation_first_t": first4(m.saturation_first_t),
        "assumption_15_first_t": m.assumption_15_first_t,
        "vc_below_fe_first_t": m.vc_below_fe_first_t,
        "vc_below_fe_max_excess": m.vc_below_fe_max_excess,
        "vc_below_fe_handling": VC_BELOW_FE_HANDLING,
        "geometry": geometry_json(scn),
    });
    if let (Some(all), serde_json::Value::Object(more)) = (summary.as_object_mut(), monitors) {
        all.extend(more);
    }
    summary
}
