//! The multirotor trajectory.csv's extension columns (crates/io/src/columns_multirotor.rs)
//! against facts that do not come from the columns' own accessors: the disturbance columns are
//! the configured 1-cosine gust's closed form at the row's time, the measured state equals the
//! true state with the sensors off (and a joint's noise, keyed by its URDF name, moves only that
//! joint's measurement), the wall columns are NaN without a wall and the contract's wall with
//! one, and the energy tank's column stays within its floor and cap.

use aeroarm_io::columns_multirotor::table;
use aeroarm_sim::multirotor::{run_mr, MemoryRecorderMr, RowMr, ScenarioMr};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn parse(text: &str) -> ScenarioMr {
    let origin = repo().join("scenarios/multirotor/inline.toml");
    ScenarioMr::parse(text, &origin.display().to_string(), "inline").unwrap_or_else(|e| panic!("{e}"))
}

/// Run `text` and read every row through the scenario's table: `(names, rows of values, rows)`.
fn run(text: &str) -> (ScenarioMr, Vec<String>, Vec<Vec<f64>>, Vec<RowMr>) {
    let s = parse(text);
    let mut rec = MemoryRecorderMr::default();
    let rep = run_mr(&s, &mut rec, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    let t = table(&s.urdf.joint_names, s.params.rotor_count);
    let names: Vec<String> = t.names().map(String::from).collect();
    let values = rec.rows.iter().map(|r| t.columns().iter().map(|c| (c.get)(r)).collect()).collect();
    (s, names, values, rec.rows)
}

fn col(names: &[String], name: &str) -> usize {
    names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name} in {names:?}"))
}

/// The hover of scenarios/multirotor/hover_arm_sweep_ff.toml for 1 s, rows at every control
/// sample (500 Hz), plus `extra`.
fn hover(extra: &str) -> String {
    let text = std::fs::read_to_string(repo().join("scenarios/multirotor/hover_arm_sweep_ff.toml")).unwrap();
    let text = text.replace("duration = 8.0", "duration = 1.0").replace("output_rate = 100.0", "output_rate = 500.0");
    format!("{text}\n{extra}")
}

const J1: &str = "flying_arm_3__j_base_link_link_1";

#[test]
fn the_disturbance_columns_are_the_configured_gust() {
    let (amp, start, length) = ([0.3, -0.2, 0.1], 0.2, 0.5);
    let (_, names, values, _) = run(&hover(&format!(
        "[disturbances.gust]\nmodel = \"one-minus-cosine\"\namplitude = {amp:?}\nstart = {start:?}\nlength = {length:?}\n"
    )));
    let t = col(&names, "t");
    let f = ["f_uav_x", "f_uav_y", "f_uav_z"].map(|n| col(&names, n));
    let e = ["f_eff_x", "f_eff_y", "f_eff_z"].map(|n| col(&names, n));
    let mut peak = 0.0f64;
    for v in &values {
        let tt = v[t];
        let w = if tt >= start && tt <= start + length {
            0.5 * (1.0 - (std::f64::consts::TAU * (tt - start) / length).cos())
        } else {
            0.0
        };
        for i in 0..3 {
            assert!((v[f[i]] - amp[i] * w).abs() < 1e-9, "t = {tt}: f_uav[{i}] = {} vs {}", v[f[i]], amp[i] * w);
            assert_eq!(v[e[i]], 0.0, "no push on the effector");
        }
        peak = peak.max(v[f[0]]);
    }
    assert!((peak - amp[0]).abs() < 1e-3, "the gust's peak is in the file: {peak}");
}

#[test]
fn the_measured_columns_are_the_true_state_with_the_sensors_off() {
    let (s, names, values, _) = run(&hover(""));
    let pairs = ["x", "y", "z", "roll", "pitch", "yaw"]
        .map(|n| (n.to_string(), format!("{n}_meas")))
        .into_iter()
        .chain(s.urdf.joint_names.iter().map(|j| (format!("q_{j}"), format!("q_meas_{j}"))));
    let mut checked = 0;
    for (truth, meas) in pairs.collect::<Vec<(String, String)>>() {
        let (a, b) = (col(&names, &truth), col(&names, &meas));
        for v in &values {
            assert_eq!(v[a], v[b], "{meas} at t = {}", v[0]);
        }
        checked += 1;
    }
    assert_eq!(checked, 6 + 3);
    // without a wall its columns are NaN; no law: no diagnostics; no force sensor: NaN reading
    // or the true force
    for n in ["wall_point_x", "wall_normal_z", "f_c_est", "k_est", "tank_energy", "d_e_ref", "d_e_cmd"] {
        let c = col(&names, n);
        assert!(values.iter().all(|v| v[c].is_nan()), "{n}");
    }
    // a joint's noise by its URDF name moves that joint's measurement only
    let (_, names, values, _) = run(&hover(&format!("[sensors]\nseed = 7\n[sensors.noise]\nq_{J1} = 0.01\n")));
    let (q, qm) = (col(&names, &format!("q_{J1}")), col(&names, &format!("q_meas_{J1}")));
    let rms = (values.iter().skip(1).map(|v| (v[qm] - v[q]).powi(2)).sum::<f64>() / (values.len() - 1) as f64).sqrt();
    assert!((rms / 0.01 - 1.0).abs() < 0.15, "noise std {rms} vs 0.01");
    let (z, zm) = (col(&names, "z"), col(&names, "z_meas"));
    assert!(values.iter().all(|v| v[z] == v[zm]), "z has no noise");
}

#[test]
fn the_tank_and_wall_columns_of_an_energy_tank_docking() {
    let text = std::fs::read_to_string(repo().join("scenarios/tasks/dock_mr.toml")).unwrap();
    let (t_min, t_max) = (0.05, 1.0);
    let text = text
        .replace("kind = \"geometric-ff\"   # the baseline; the bench runs every law on it", "kind = \"energy-tank\"")
        .replace(
            "[reference]",
            &format!("[controller.energy_tank]\ntank_min = {t_min:?}\ntank_max = {t_max:?}\n\n[reference]"),
        );
    let (s, names, values, rows) = run(&text);
    let tank = col(&names, "tank_energy");
    assert!(values.iter().all(|v| v[tank] >= t_min && v[tank] <= t_max), "tank within [T_min, T_max]");
    let wp = ["wall_point_x", "wall_point_y", "wall_point_z"].map(|n| col(&names, n));
    let wn = ["wall_normal_x", "wall_normal_y", "wall_normal_z"].map(|n| col(&names, n));
    let (point, normal) = (s.wall.point, s.wall.normal);
    for v in &values {
        for i in 0..3 {
            assert!((v[wn[i]] - normal[i]).abs() < 1e-15 && (v[wp[i]] - point[i]).abs() < 1e-15);
        }
    }
    let contract = s.contact.geometry.wall_normal;
    let n = contract.iter().map(|x| x * x).sum::<f64>().sqrt();
    for i in 0..3 {
        assert!((normal[i] - contract[i] / n).abs() < 1e-12, "the file's wall_normal, normalised");
    }
    // in contact the force columns agree: f_c > 0 exactly where contact = 1
    let (fc, c) = (col(&names, "f_c"), col(&names, "contact"));
    assert!(rows.iter().any(|r| r.contact.active), "it docks");
    assert!(values.iter().all(|v| (v[c] == 1.0) == (v[fc] > 0.0) || v[fc] == 0.0));
}
