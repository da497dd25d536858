//! File output at the edge: `trajectory.csv` (streamed) and `summary.json`, written under
//! temporary names and renamed into place only when complete.

use aeroarm_sim::runner::{Recorder, Row, RunReport};
use aeroarm_sim::scenario::Scenario;
use serde_json::json;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The contract's columns, then extensions.
pub const COLUMNS: &[&str] = &[
    "t",
    "x",
    "y",
    "theta",
    "d_m",
    "d_e",
    "x_dot",
    "y_dot",
    "theta_dot",
    "d_m_dot",
    "d_e_dot",
    "x_ref",
    "y_ref",
    "d_m_ref",
    "d_e_ref",
    "theta_c",
    "T",
    "F",
    "f_m",
    "f_e",
    "f_c",
    "x_e",
    "y_e",
    // extensions
    "penetration",
    "penetration_rate",
    "contact",
    "T_cmd",
    "F_cmd",
    "f_m_cmd",
    "f_e_cmd",
    "v_c_x",
    "v_c_y",
];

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
        use std::fmt::Write as _;
        let s = &row.state;
        let r = &row.reference;
        let c = &row.control;
        let l = &mut self.line;
        l.clear();
        let vals = [
            row.t,
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            s[6],
            s[7],
            s[8],
            s[9],
            r.x.value,
            r.y.value,
            r.d_m.value,
            r.d_e.value,
            c.theta_c,
            c.input.thrust,
            c.input.flap,
            c.input.f_m,
            c.input.f_e,
            row.contact.force,
            row.effector[0],
            row.effector[1],
            row.contact.penetration,
            row.contact.penetration_rate,
            if row.contact.active { 1.0 } else { 0.0 },
            c.commanded.thrust,
            c.commanded.flap,
            c.commanded.f_m,
            c.commanded.f_e,
            c.v_c[0],
            c.v_c[1],
        ];
        for (i, v) in vals.iter().enumerate() {
            if i > 0 {
                l.push(',');
            }
            // Display of f64 is the shortest representation that round-trips.
            let _ = write!(l, "{v}");
        }
        l.push('\n');
        self.out.write_all(l.as_bytes())
    }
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

fn state_json(s: &aeroarm_core::State) -> serde_json::Value {
    let names = ["x", "y", "theta", "d_m", "d_e", "x_dot", "y_dot", "theta_dot", "d_m_dot", "d_e_dot"];
    let mut map = serde_json::Map::new();
    for (i, n) in names.iter().enumerate() {
        map.insert((*n).into(), json!(s[i]));
    }
    serde_json::Value::Object(map)
}

/// What a viewer needs to draw the scene to scale: the arm base offsets r, h and the flap lever
/// arm c [m] (Sec. II-A), and the wall position x-bar [m] (`null` without a wall).
fn geometry_json(scn: &Scenario) -> serde_json::Value {
    let p = &scn.file.plant;
    let c = &scn.file.contact;
    let wall_x = if c.model == aeroarm_sim::scenario::ContactName::None { None } else { Some(c.wall_x) };
    json!({ "r": p.r, "h": p.h, "c": p.c, "wall_x": wall_x })
}

/// The summary of a completed run.
pub fn summary(scn: &Scenario, rep: &RunReport, wall_time: f64) -> serde_json::Value {
    let m = &rep.metrics;
    let steps = scn.sim.steps;
    let sim_rate = if wall_time > 0.0 { steps as f64 / wall_time } else { f64::INFINITY };
    let arm = &scn.controller.arm;
    let max_ref_acc = scn.reference.d_e.signal().max_abs_d2().hypot(scn.reference.d_m.signal().max_abs_d2());
    json!({
        "status": "ok",
        "scenario": scn.name,
        "model": scn.file.plant.model.as_str(),
        "controller": scn.file.controller.kind.as_str(),
        "kappa_m_sign": scn.file.controller.kappa_m_sign.as_str(),
        "contact_model": scn.file.contact.model.as_str(),
        "integrator": scn.file.sim.integrator.as_str(),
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
        "prop1_force_bound": arm.force_bound(max_ref_acc),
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
        "geometry": geometry_json(scn),
        "actuators": {
            "thrust": scn.file.actuators.thrust,
            "flap": scn.file.actuators.flap,
            "f_m": scn.file.actuators.f_m,
            "f_e": scn.file.actuators.f_e,
        },
    })
}
