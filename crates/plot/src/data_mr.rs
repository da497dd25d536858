//! A finished multirotor run (`[plant] model = "multirotor"`) as its output directory holds it:
//! `trajectory.csv` read by header name through the 3-D reader ([`Run3`]: the base's pose, the
//! effector and the wall have the 3-D names) and the multirotor part of `summary.json`
//! ([`InfoMr`]: the joints' URDF names, the rotors, the input ranges, the URDF and the rotor
//! table), with the column lists the pictures use, built from those names
//! (`aeroarm_io::columns_mr`'s prefixes: `q_<joint>`, `thrust_<i>`, ...).

use crate::data3d::Run3;
use crate::items3d::Geometry3;
use crate::scene3d::{max_fc, Scene3};
use crate::vehicle3d::RotorGeom;
use crate::PlotError;
use aeroarm_sim::urdf::UrdfModel;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// The multirotor facts of `summary.json` the pictures need.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InfoMr {
    /// The actuated joints' URDF names, in URDF order.
    pub joints: Vec<String>,
    /// Number of rotors.
    pub rotors: usize,
    /// Input ranges `[lo, hi]` by input name (`T_1` ..., `tau_<joint>`).
    pub actuators: BTreeMap<String, [f64; 2]>,
    /// The URDF file as the run resolved it.
    pub urdf: Option<String>,
    /// The rotor table (position, axis, spin, thrust range) when the summary has it.
    pub rotor_table: Vec<RotorGeom>,
}

fn v3(v: Option<&Value>) -> Option<[f64; 3]> {
    let a = v?.as_array()?;
    (a.len() == 3).then_some([a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?])
}

impl InfoMr {
    /// From a parsed `summary.json`; `None` unless it is a multirotor run's (`model =
    /// "multirotor"` with its `multirotor` object).
    pub fn from_summary_json(v: &Value) -> Option<Self> {
        if v.get("model").and_then(Value::as_str) != Some("multirotor") {
            return None;
        }
        let m = v.get("multirotor")?;
        let joints = m.get("joints")?.as_array()?.iter().filter_map(|j| j.as_str().map(str::to_string)).collect();
        let rotors = m.get("rotors")?.as_u64()? as usize;
        let actuators = m
            .get("actuators")
            .and_then(Value::as_object)
            .map(|o| {
                o.iter()
                    .filter_map(|(k, r)| {
                        let a = r.as_array()?;
                        Some((k.clone(), [a.first()?.as_f64()?, a.get(1)?.as_f64()?]))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let rotor_table = m
            .get("rotor_table")
            .and_then(Value::as_array)
            .map(|t| {
                t.iter()
                    .filter_map(|r| {
                        Some(RotorGeom {
                            position: v3(r.get("position"))?,
                            axis: v3(r.get("axis"))?,
                            spin: r.get("spin")?.as_f64()?,
                            thrust_max: r.get("thrust")?.as_array()?.get(1)?.as_f64()?,
                        })
                    })
                    .collect()
            })
            .unwrap_or_default();
        let urdf = m.get("urdf").and_then(Value::as_str).map(str::to_string);
        Some(Self { joints, rotors, actuators, urdf, rotor_table })
    }

    /// The range of input `name` (`T_1`, `tau_<joint>`), if the summary gives it.
    pub fn range(&self, name: &str) -> Option<[f64; 2]> {
        self.actuators.get(name).copied().filter(|r| r[0].is_finite() && r[1].is_finite())
    }

    /// The columns the pictures read, those a multirotor `trajectory.csv` has: the base's pose
    /// and its reference, the joints and their references, the rotors' thrusts (applied and
    /// commanded), the joint efforts, the contact and the effector.
    pub fn picture_columns(&self) -> Vec<String> {
        let mut c: Vec<String> = ["t", "x", "y", "z", "roll", "pitch", "yaw", "omega_z"].map(String::from).to_vec();
        let per_joint =
            |c: &mut Vec<String>, prefix: &str| c.extend(self.joints.iter().map(|j| format!("{prefix}{j}")));
        let per_rotor = |c: &mut Vec<String>, prefix: &str| c.extend((1..=self.rotors).map(|i| format!("{prefix}{i}")));
        per_joint(&mut c, "q_");
        per_joint(&mut c, "q_ref_");
        per_joint(&mut c, "tau_");
        per_rotor(&mut c, "thrust_");
        per_rotor(&mut c, "thrust_cmd_");
        c.extend(
            ["f_c", "x_e", "y_e", "z_e", "contact", "x_ref", "y_ref", "z_ref", "yaw_ref", "penetration"]
                .map(String::from),
        );
        c
    }

    /// The columns the pictures cannot be drawn without (the contract's among
    /// [`InfoMr::picture_columns`]).
    pub fn required_columns(&self) -> Vec<String> {
        let optional =
            |n: &str| n.contains("_ref") || n.starts_with("thrust_cmd_") || n == "penetration" || n == "omega_z";
        self.picture_columns().into_iter().filter(|n| !optional(n)).collect()
    }
}

/// Whether `dir/summary.json` is a multirotor run's (`model = "multirotor"`).
pub fn is_multirotor_run(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .is_some_and(|v| v.get("model").and_then(Value::as_str) == Some("multirotor"))
}

/// One finished multirotor run: the rows and 3-D facts ([`Run3`]) and the multirotor facts.
#[derive(Clone, Debug)]
pub struct RunMr {
    /// The rows (by name) and the summary's 3-D facts (scenario, status, wall, contact model).
    pub run: Run3,
    /// The summary's multirotor facts.
    pub info: InfoMr,
}

impl RunMr {
    /// Load `dir`: [`InfoMr::picture_columns`] of `trajectory.csv` (streamed, thinned to at most
    /// `max_rows` rows plus the last), requiring [`InfoMr::required_columns`].
    pub fn load(dir: &Path, max_rows: usize) -> Result<Self, PlotError> {
        let info = Self::info(dir)?;
        let cols = info.picture_columns();
        let req = info.required_columns();
        let names: Vec<&str> = cols.iter().map(String::as_str).collect();
        let required: Vec<&str> = req.iter().map(String::as_str).collect();
        let run = Run3::load_columns(dir, &names, &required, max_rows)?;
        Ok(Self { run, info })
    }

    /// [`RunMr::load`] of the rows with `from <= t <= to` only (thinned among themselves), as
    /// the other families' `load_window`: `None` when no row lies in the window, and the whole
    /// file's first and last `t` to check the window against.
    pub fn load_window(dir: &Path, window: (f64, f64)) -> Result<(Option<Self>, (f64, f64)), PlotError> {
        let info = Self::info(dir)?;
        let (cols, req) = (info.picture_columns(), info.required_columns());
        let names: Vec<&str> = cols.iter().map(String::as_str).collect();
        let required: Vec<&str> = req.iter().map(String::as_str).collect();
        let (run, span) = Run3::load_columns_window(dir, &names, &required, window)?;
        Ok((run.map(|run| Self { run, info }), span))
    }

    /// The multirotor facts of `dir/summary.json`.
    fn info(dir: &Path) -> Result<InfoMr, PlotError> {
        let v = crate::data3d::read_summary_json(dir)?;
        let path = dir.join("summary.json");
        InfoMr::from_summary_json(&v).ok_or_else(|| PlotError::Data {
            origin: path.display().to_string(),
            message: "not a multirotor run's summary (no `model = \"multirotor\"` with its `multirotor` part)".into(),
        })
    }
}

/// Colours of the page's plot lines, in turn.
const PLOT_COLOURS: [&str; 8] =
    ["#2563eb", "#16a34a", "#dc2626", "#7c3aed", "#d97706", "#0891b2", "#db2777", "#4b5563"];

impl RunMr {
    /// The run's 3-D scene: the vehicle drawn from `urdf` (`None`: the rotors only) and the
    /// summary's rotor table (`rotors` when given: the scenario's), framed by its rows; with the
    /// page's plots and readout of the joints and rotors by name. `notes`: what could not be
    /// drawn as written (meshes).
    pub fn scene(&self, urdf: Option<&UrdfModel>, rotors: Option<&[RotorGeom]>, notes: &mut Vec<String>) -> Scene3 {
        let rotors = rotors.unwrap_or(&self.info.rotor_table);
        let vehicle = crate::vehicle3d::multirotor(urdf, rotors, notes);
        let run = &self.run;
        // how far the vehicle reaches from p: the effector's farthest, the rotors' disc edge
        let col = |n: &str| run.get(n).unwrap_or(&[]);
        let (x, y, z, xe, ye, ze) = (col("x"), col("y"), col("z"), col("x_e"), col("y_e"), col("z_e"));
        let n = [x.len(), y.len(), z.len(), xe.len(), ye.len(), ze.len()].into_iter().min().unwrap_or(0);
        let arm = (0..n)
            .map(|i| ((xe[i] - x[i]).powi(2) + (ye[i] - y[i]).powi(2) + (ze[i] - z[i]).powi(2)).sqrt())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let span = rotors
            .iter()
            .map(|r| (r.position[0].powi(2) + r.position[1].powi(2) + r.position[2].powi(2)).sqrt())
            .fold(0.0, f64::max);
        let thrust_max = rotors.iter().map(|r| r.thrust_max).fold(0.0, f64::max).max(1e-9);
        let g = Geometry3 { r: arm.max(span + 0.1), h: 0.0, c: 0.0, thrust_max, flap_max: 1.0, max_fc: max_fc(run) };
        let mut sc = Scene3::of_run_with(run, g, vehicle);
        sc.page = Some(self.page());
        sc
    }

    /// The page's plots and readout (`{plots, hud}`: viewer3d.js), by the joints' and rotors' names.
    fn page(&self) -> Value {
        let i = &self.info;
        let series = |cols: Vec<String>| -> Vec<Value> {
            cols.iter().enumerate().map(|(k, c)| json!([c, PLOT_COLOURS[k % PLOT_COLOURS.len()], c])).collect()
        };
        let q: Vec<String> = i.joints.iter().map(|j| format!("q_{j}")).collect();
        let t: Vec<String> = (1..=i.rotors).map(|k| format!("thrust_{k}")).collect();
        let mut plots = vec![
            json!({"title": "base position [m]", "series": series(vec!["x".into(), "y".into(), "z".into()])}),
            json!({"title": "attitude [deg]", "scale": 180.0 / std::f64::consts::PI, "unwrap": true,
                   "series": series(vec!["roll".into(), "pitch".into(), "yaw".into()])}),
        ];
        if !q.is_empty() {
            plots.push(json!({"title": "joints", "series": series(q.clone())}));
        }
        plots.push(json!({"title": "rotor thrusts [N]", "series": series(t.clone())}));
        plots.push(json!({"title": "contact force f_c [N]", "series": [["f_c", "#dc2626", "f_c"]]}));
        let mut hud = Vec::new();
        if !q.is_empty() {
            hud.push(json!({"label": "q", "cols": q, "digits": 3}));
        }
        hud.push(json!({"label": "T", "cols": t, "digits": 2, "unit": " N"}));
        json!({"plots": plots, "hud": hud})
    }
}
