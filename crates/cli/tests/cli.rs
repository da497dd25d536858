//! The binary end to end: a run writes every contract column; bad input is a clear error with a
//! non-zero exit, no panic, and no output that looks complete.

mod common;
use common::{aeroarm, write};

const CONTRACT_COLUMNS: &str = "t, x, y, theta, d_m, d_e, x_dot, y_dot, theta_dot, d_m_dot, d_e_dot, \
x_ref, y_ref, d_m_ref, d_e_ref, theta_c, T, F, f_m, f_e, f_c, x_e, y_e";

#[test]
fn run_writes_trajectory_with_contract_columns_and_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(
        tmp.path(),
        "s.toml",
        "name = \"short\"\nduration = 0.5\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.2\n[sim]\noutput_rate = 100.0\n",
    );
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in CONTRACT_COLUMNS.split(", ") {
        assert!(header.contains(&c), "missing column {c}");
    }
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 51, "rows at t = 0, 0.01, ..., 0.5");
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(rows[0][col("t")], 0.0);
    assert_eq!(rows[50][col("t")], 0.5);
    // the wall at 0.2 m is inside the arm's reach from the start: contact force reported
    assert!(rows.iter().any(|r| r[col("f_c")] > 0.0));
    // x_e is the end-effector position p_e^i: x + (r + d_e) cos(theta) - (d_m - h) sin(theta)
    for r in &rows {
        let (th, dm, de) = (r[col("theta")], r[col("d_m")], r[col("d_e")]);
        let xe = r[col("x")] + (0.15 + de) * th.cos() - dm * th.sin();
        assert!((xe - r[col("x_e")]).abs() < 1e-12);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for k in [
        "scenario",
        "model",
        "controller",
        "duration",
        "steps",
        "wall_clock_s",
        "steps_per_s",
        "max_position_error",
        "max_abs_f_e",
        "max_abs_f_m",
        "max_f_c",
        "time_in_contact",
        "saturation_fraction",
        "final_state",
    ] {
        assert!(summary.get(k).is_some(), "summary lacks {k}");
    }
    assert_eq!(summary["scenario"], "short");
    assert_eq!(summary["steps"], 5000);
    assert_eq!(summary["status"], "ok");
    assert!(!out.join("trajectory.csv.partial").exists());
}

#[test]
fn open_loop_writes_nan_theta_c() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(
        tmp.path(),
        "o.toml",
        "duration = 0.1\n[controller]\nkind = \"open-loop\"\ninput = [18.0, 0.0, 0.98, 0.0]\n",
    );
    let out = tmp.path().join("o");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == "theta_c").unwrap();
    let j = header.iter().position(|h| *h == "T").unwrap();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[i], "NaN");
    assert_eq!(row[j], "18");
}

#[test]
fn bad_input_is_a_clear_error_without_output() {
    let tmp = tempfile::tempdir().unwrap();
    for (text, needle) in [
        ("duration = 1.0\n[plant]\nuav_mass = -1.0\n", "plant.uav_mass"),
        ("duration = 1.0\n[sim]\nstep = 0.0\n", "sim.step"),
        ("duration = 1.0\n[controller]\nrate = 3000.0\n", "controller.rate"),
        ("duration = 1.0\n[actuators]\nflap = [3.0, -3.0]\n", "actuators.flap"),
        ("duration = 1.0\n[plant]\nuav_mass = nan\n", "plant.uav_mass"),
        ("duration = 1.0\n[contact]\nwall_x = [[1.0, 1.1], [0.5, 1.2]]\n", "contact.wall_x[1][0]"),
        ("duration = 1.0\n[contact]\nwall_x = { amplitude = 0.1, frequency = -2.0 }\n", "contact.wall_x.frequency"),
        ("duration = 1.0\n[contact]\nwall_x = \"far\"\n", "wall_x"),
        ("duration = 1.0\n[controler]\nkind = \"paper\"\n", "controler"),
        ("duration = \n", "line"),
        ("", "duration"),
    ] {
        let scn = write(tmp.path(), "bad.toml", text);
        let out = tmp.path().join("never");
        let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text}: {err}");
        assert!(err.contains(needle), "{text}: error does not name `{needle}`: {err}");
        assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{err}");
        assert!(!out.exists(), "bad input created the output directory");
    }
    let o = aeroarm(&["run", "/nonexistent/s.toml", "--out", tmp.path().join("x").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/s.toml"));
}
