//! The 3-D live page's part ([`LiveFamily`] for [`Scenario3`]): the rows are the columns a 3-D
//! view.html embeds ([`VIEW_COLUMNS_3D`]), and the meta is that page's ([`Run3::page_meta`], the
//! scene's display list [`Scene3::of_run`], the same code as `aeroarm view`) with the run's
//! metrics and the values the page's controls start from: the gains, the wall's stiffness and
//! its pose (below).
//!
//! The wall pose the page's controls set: the plane's unit normal into the free side is
//! `n = [-cos(inclination) cos(yaw), -cos(inclination) sin(yaw), sin(inclination)]` (yaw 0 and
//! inclination 0: the planar wall facing -x; a positive inclination tilts the wall's face up, a
//! positive yaw turns it about z), and `distance` is the distance along `n` from the point
//! `origin = [0, 0, z(0)]` (above the start at the initial altitude) to the plane, so
//! `wall_point = origin - distance n`. The base's pose is given as those three numbers
//! (`values.wall_pose`) and the page writes `contact.wall_point` and `contact.wall_normal` back
//! from them (web/live.js).

use crate::LiveFamily;
use aeroarm_io::Col3;
use aeroarm_plot::data3d::{Run3, RunInfo3, VIEW_COLUMNS_3D};
use aeroarm_plot::scene3d::Scene3;
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::runner::{Recorder, RunError, RunReport};
use aeroarm_sim::spatial::{Row3, Scenario3};
use serde_json::json;

type Spatial = aeroarm_core::family::Spatial;

/// The columns of a 3-D live row: those of [`VIEW_COLUMNS_3D`] a 3-D row has (all of them).
pub fn columns() -> Vec<Col3> {
    VIEW_COLUMNS_3D.iter().filter_map(|n| Col3::from_name(n)).collect()
}

/// `(yaw, inclination, distance)` \[rad, rad, m\] of the plane through `point` with unit normal
/// `normal` seen from `origin` (the module docs' pose).
pub fn wall_pose(point: [f64; 3], normal: [f64; 3], origin: [f64; 3]) -> (f64, f64, f64) {
    let yaw = (-normal[1]).atan2(-normal[0]);
    let inclination = normal[2].clamp(-1.0, 1.0).asin();
    let distance = (0..3).map(|k| (origin[k] - point[k]) * normal[k]).sum();
    (yaw, inclination, distance)
}

impl LiveFamily for Scenario3 {
    type F = Spatial;
    fn name(&self) -> &str {
        &self.name
    }
    fn simulate(&self, rec: &mut dyn Recorder<Row3>) -> Result<RunReport<Spatial>, RunError> {
        aeroarm_sim::spatial::run3(self, rec, &mut |_| {})
    }
    fn values(&self, rows: &[Row3]) -> Vec<f64> {
        let cols = columns();
        rows.iter().flat_map(|r| cols.iter().map(|c| c.get(r))).collect()
    }
    fn meta(
        &self,
        report: Option<&RunReport<Spatial>>,
        error: Option<&str>,
        rows: &[<Spatial as RunFamily>::Row],
    ) -> String {
        let cols = columns();
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        // the run's facts as `aeroarm view` reads them from summary.json
        let info = report
            .and_then(|r| serde_json::to_value(aeroarm_io::Summary::new3(self, r, 1.0)).ok())
            .map(|v| RunInfo3::from_summary_json(&v))
            .unwrap_or_else(|| RunInfo3 { scenario: self.name.clone(), ..RunInfo3::default() });
        let trajectory = aeroarm_io::Trajectory::from_columns(
            names.iter().map(|n| n.to_string()).collect(),
            cols.iter().map(|c| rows.iter().map(|r| c.get(r)).collect()).collect(),
        );
        let run = Run3::new(info, trajectory, &[], "live run").ok();
        let mut meta = match &run {
            Some(run) => run.page_meta(&names),
            None => json!({ "kind": "3d", "scenario": self.name, "columns": names }),
        };
        let (g, c, w) = (&self.gains, &self.contact, &self.wall);
        let q0 = &self.initial_q.0;
        let origin = [0.0, 0.0, q0[2]];
        let (yaw, inclination, distance) = wall_pose(w.point.into(), w.normal.into(), origin);
        let metrics = report.filter(|_| error.is_none()).map(|r| {
            let m = &r.metrics;
            json!({
                "max_position_error": m.max_position_error,
                "max_tilt": m.max_tilt,
                "max_yaw_error": m.max_yaw_error,
                "max_arm_force": m.max_arm_force,
                "max_f_c": m.max_f_c,
                "time_in_contact": m.time_in_contact,
                "contact_onsets": m.contact_onsets,
            })
        });
        let extra = json!({
            "error": error,
            "live_status": if error.is_some() { "failed" } else { "ok" },
            "duration": self.duration,
            "steps": self.sim.steps,
            "rows": rows.len(),
            "integrator": self.sim.integrator.as_str(),
            "metrics": metrics,
            "scene": run.as_ref().map(|r| Scene3::of_run(r).to_json()),
            // the values the live page's controls start from (those of the base scenario)
            "values": {
                "duration": self.duration,
                "controller": {
                    "kind": self.controller_kind.as_str(),
                    "epsilon": g.epsilon,
                    "epsilon_m": g.epsilon_m,
                    "kp": g.kp,
                    "kd": g.kd,
                    "kp_yaw": g.kp_yaw,
                    "kd_yaw": g.kd_yaw,
                },
                "contact": { "model": c.model.as_str(), "stiffness": c.stiffness },
                "wall_pose": { "origin": origin, "yaw": yaw, "inclination": inclination, "distance": distance },
                "sim": { "step": self.sim.step, "output_rate": self.sim.output_rate },
            },
        });
        if let (Some(m), Some(e)) = (meta.as_object_mut(), extra.as_object()) {
            m.extend(e.clone());
        }
        meta.to_string()
    }
}
