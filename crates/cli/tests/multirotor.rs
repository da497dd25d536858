//! The multirotor family through the binary's one code path per front end: `run` (trajectory.csv
//! with the contract's columns named from the URDF, summary.json's common and multirotor parts,
//! trajectory.mcap), `validate`, `check` (the multirotor's own conditions), `convert` (a clear refusal),
//! `sweep` (runs.csv of a multirotor base).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn aeroarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().expect("run aeroarm")
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor").join(name)
}

/// The contract's columns (docs/scenario-contract-multirotor.md) for the hexacopter's three
/// joints and six rotors, in its order, then the extensions.
fn contract_header() -> String {
    let j = ["flying_arm_3__j_base_link_link_1", "flying_arm_3__j_link_1_link_2", "flying_arm_3__j_link_2_link_3"];
    let per = |p: &str| j.iter().map(|n| format!("{p}{n}")).collect::<Vec<_>>();
    let rotors = |p: &str| (1..=6).map(|i| format!("{p}{i}")).collect::<Vec<_>>();
    let mut h: Vec<String> = ["t", "x", "y", "z", "roll", "pitch", "yaw"].map(String::from).to_vec();
    h.extend(per("q_"));
    h.extend(["x_dot", "y_dot", "z_dot", "omega_x", "omega_y", "omega_z"].map(String::from));
    h.extend(per("qd_"));
    h.extend(rotors("thrust_"));
    h.extend(per("tau_"));
    h.extend(["f_c", "x_e", "y_e", "z_e", "contact", "x_ref", "y_ref", "z_ref", "yaw_ref"].map(String::from));
    h.extend(per("q_ref_"));
    h.extend(rotors("thrust_cmd_"));
    h.extend(["penetration", "penetration_rate", "d_e_ref", "f_t", "f_t_x", "f_t_y", "f_t_z"].map(String::from));
    h.extend(["f_uav_x", "f_uav_y", "f_uav_z", "f_eff_x", "f_eff_y", "f_eff_z"].map(String::from));
    h.extend(["x_meas", "y_meas", "z_meas", "roll_meas", "pitch_meas", "yaw_meas"].map(String::from));
    h.extend(per("q_meas_"));
    h.extend(["f_c_ref", "f_c_meas", "f_c_est", "k_est", "tank_energy", "d_e_cmd"].map(String::from));
    h.extend(["wall_point_x", "wall_point_y", "wall_point_z"].map(String::from));
    h.extend(["wall_normal_x", "wall_normal_y", "wall_normal_z"].map(String::from));
    h.join(",")
}

#[test]
fn run_writes_the_contract_columns_the_summary_and_the_mcap() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let scn = scenario("docking_wall.toml");
    let o = aeroarm(&["run", scn.to_str().unwrap(), "--out", out.to_str().unwrap(), "--mcap", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), contract_header());
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["model"], "multirotor");
    assert_eq!(s["status"], "ok");
    assert_eq!(s["multirotor"]["rotors"], 6);
    assert_eq!(s["multirotor"]["joints"].as_array().unwrap().len(), 3);
    // the common part: contact and the interaction metrics, the arm's energy over the joints
    assert!(s["time_in_contact"].as_f64().unwrap() > 1.0, "{}", s["time_in_contact"]);
    assert!(s["interaction"]["arm_energy"].as_f64().unwrap() > 0.0);
    assert!(s["interaction"]["peak_impact_force"].as_f64().unwrap() > 0.0);
    assert!(s["multirotor"]["saturation_seconds"]["T_1"].is_number());
    assert!(s.get("final_state").is_none() && s.get("spatial").is_none());
    for f in ["trajectory.mcap", "metadata.yaml"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn validate_accepts_check_evaluates_and_convert_refuses_with_a_reason() {
    let scn = scenario("hover_arm_sweep_ff.toml");
    let o = aeroarm(&["validate", scn.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("ok (multirotor, 8 s"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // `check` evaluates the multirotor's own conditions (crates/cli/tests/check.rs)
    let o = aeroarm(&["check", scn.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("aeroarm check (multirotor)"));
    // `convert` has nothing to convert it to: a documented refusal naming the file and why
    let o = aeroarm(&["convert", scn.to_str().unwrap(), "--to-3d"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("hover_arm_sweep_ff.toml") && err.contains("no 3-D counterpart"), "{err}");
    assert!(err.contains("revolute") && !err.contains("panicked") && o.stdout.is_empty(), "{err}");
}

/// A sweep over a multirotor base goes through the sweep crate's family path: one runs.csv row
/// per run, judged by the criteria; a stronger wind leaves a larger offset (the law has no
/// integral: `w / k_x`).
#[test]
fn sweep_runs_a_multirotor_base() {
    let tmp = tempfile::tempdir().unwrap();
    let base = scenario("hover_arm_sweep_ff.toml");
    let campaign = tmp.path().join("wind.toml");
    std::fs::write(
        &campaign,
        format!(
            "name = \"mr-wind\"\nbase = \"{}\"\n[set]\nduration = 4.0\n\"disturbances.wind\" = [0.0, 0.0, 0.0]\n[[grid]]\nkey = \"disturbances.wind[0]\"\n\
             values = [0.0, 0.8]\n[criteria]\nmax_final_position_error = 0.04\n",
            base.display()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = aeroarm(&["sweep", campaign.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", "2"]);
    let err = String::from_utf8_lossy(&o.stderr);
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap_or_else(|e| panic!("{e}\n{err}"));
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 3, "{runs}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |line: &str, name: &str| {
        line.split(',').nth(header.iter().position(|h| *h == name).unwrap()).unwrap().to_string()
    };
    let fe = |line: &str| col(line, "final_position_error").parse::<f64>().unwrap();
    assert_eq!(col(lines[1], "status"), "ok");
    assert!(fe(lines[2]) > 0.04 && fe(lines[1]) < 0.04, "{runs}");
    assert_eq!((col(lines[1], "pass"), col(lines[2], "pass")), ("1".to_string(), "0".to_string()), "{runs}");
}
