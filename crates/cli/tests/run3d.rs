//! The binary on 3-D scenarios: `aeroarm run` writes the 3-D trajectory.csv (the contract's
//! columns first, in order) and summary.json under the planar output-directory rules and exit
//! codes; bad input is exit 2 with nothing that looks complete; `convert`, `validate`, `check`
//! and `sweep` on 3-D files.

use std::path::Path;

mod common;
use common::{aeroarm, stderr, write};

const CONTRACT3: &str = "t,x,y,z,roll,pitch,yaw,d_m,d_l,d_e,x_dot,y_dot,z_dot,roll_dot,pitch_dot,yaw_dot,d_m_dot,\
d_l_dot,d_e_dot,omega_x,omega_y,omega_z,x_ref,y_ref,z_ref,yaw_ref,d_m_ref,d_l_ref,d_e_ref,roll_c,pitch_c,yaw_c,T,F_x,\
F_y,tau_z,f_m,f_l,f_e,f_c,x_e,y_e,z_e";

const SHORT: &str =
    "name = \"short3d\"\nduration = 0.5\n[plant]\nmodel = \"full-3d\"\n[contact]\nmodel = \"kelvin-voigt\"\n\
wall_point = [0.2, 0.0, 0.0]\nwall_normal = [-1.0, 0.1, 0.0]\n[reference]\nyaw = 0.1\n";

#[test]
fn the_pictures_line_counts_in_the_singular_for_one() {
    // --no-plots leaves the page alone: "1 picture of a 3-D run", not "1 pictures"
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "s.toml", SHORT);
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--no-plots"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("1 picture of a 3-D run in "), "{}", stderr(&o));
    assert!(out.join("view.html").is_file() && !out.join("arm.png").exists());
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--force"]);
    // five figures as PNG and SVG, and the page
    assert!(stderr(&o).contains("11 pictures of a 3-D run in "), "{}", stderr(&o));
}

#[test]
fn run_writes_the_3d_columns_and_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "s.toml", SHORT);
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("short3d (3-D): 0.5 s simulated"), "{}", stderr(&o));
    // the 3-D pictures: the page and the five figures
    for f in ["view.html", "position.png", "attitude.svg", "arm.png", "inputs.png", "contact.svg"] {
        assert!(out.join(f).is_file(), "{f} written");
    }
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(&format!("{CONTRACT3},")), "{header}");
    let names: Vec<&str> = header.split(',').collect();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 51);
    let col = |n: &str| names.iter().position(|h| *h == n).unwrap_or_else(|| panic!("no column {n}"));
    assert_eq!(rows[50][col("t")], 0.5);
    assert!(rows.iter().any(|r| r[col("f_c")] > 0.0), "the wall at 0.2 m is within reach");
    assert!(rows.iter().all(|r| (r[col("yaw_c")] - 0.1).abs() < 1e-15), "yaw_c = yaw* for the paper's law");
    // the wall's normal as written, normalized
    let n = (1.0f64 + 0.01).sqrt();
    assert!(
        (rows[0][col("wall_normal_x")] + 1.0 / n).abs() < 1e-15
            && (rows[0][col("wall_normal_y")] - 0.1 / n).abs() < 1e-15
    );
    // the quaternion is the Euler angles' (ZYX)
    for r in &rows {
        let (ro, pi, ya) = (r[col("roll")], r[col("pitch")], r[col("yaw")]);
        let (cr, sr, cp, sp, cy, sy) = (
            (ro / 2.0).cos(),
            (ro / 2.0).sin(),
            (pi / 2.0).cos(),
            (pi / 2.0).sin(),
            (ya / 2.0).cos(),
            (ya / 2.0).sin(),
        );
        let w = cr * cp * cy + sr * sp * sy;
        assert!((w.abs() - r[col("qw")].abs()).abs() < 1e-12);
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["model"], "full-3d");
    assert_eq!(s["status"], "ok");
    assert_eq!(s["scenario"], "short3d");
    assert!(s["spatial"]["actuators"]["tau_z"].is_array());
    assert_eq!(s["geometry"]["r"], 0.15);
    assert_eq!(s["geometry"]["wall_point"], serde_json::json!([0.2, 0.0, 0.0]));
    assert!(s["geometry"]["wall_x"].is_null() && s["geometry"]["wall_moving"] == false);
    assert!(s["spatial"]["final_state"]["q"].as_array().unwrap().len() == 9);
    // the planar family's part of the summary is absent from a 3-D one (not null)
    let planar = ["actuators", "final_state", "max_abs_theta", "saturation_first_t", "saturation_fraction"];
    for key in planar.iter().chain(&["saturation_seconds", "wall_x"]) {
        assert!(s.get(key).is_none(), "the planar key `{key}` is in a 3-D summary: {}", s[key]);
    }
    assert!(s["spatial"]["saturation_fraction"]["tau_z"].is_number(), "the 3-D part has its seven inputs");
    assert!(s["contact_onsets"].as_u64().unwrap() >= 1);
    // the output directory is aeroarm's now: a second run replaces it, a foreign one is refused
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--quiet", "--no-plots", "--no-view"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("view.html").exists() && !out.join("position.png").exists(), "the earlier result is cleared");
    let foreign = tmp.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("summary.json"), "{}").unwrap();
    let o = aeroarm(&["run", &scn, "--out", foreign.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!foreign.join("trajectory.csv").exists());
    let o = aeroarm(&["run", &scn, "--out", foreign.to_str().unwrap(), "--force", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_3d_run_that_leaves_its_envelope_says_so_and_keeps_its_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(
        tmp.path(),
        "s.toml",
        "duration = 2.0\n[plant]\nmodel = \"full-3d\"\n[controller]\nkind = \"open-loop\"\n[limits]\nground_z = 0.5\n",
    );
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(4), "a crash: {}", stderr(&o));
    assert!(stderr(&o).contains("crashed at t = "), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "crashed");
    // free fall from z = 1 to 0.5: t = sqrt(2 * 0.5 / g) = 0.3193 s, and the envelope is checked
    // at every control sample (1 ms): the first one past it
    let t = s["t_end"].as_f64().unwrap();
    let fall = (1.0f64 / 9.81).sqrt();
    assert!(t >= fall && t - fall <= 1e-3 + 1e-12, "{t}");
    assert!(s["stop"]["reason"].as_str().unwrap().contains("limits.ground_z = 0.5"));
}

#[test]
fn bad_3d_input_is_exit_2_with_nothing_written() {
    let tmp = tempfile::tempdir().unwrap();
    for (text, needle) in [
        (
            "duration = 1.0\n[plant]\nmodel = \"full-3d\"\n[contact]\nwall_normal = [0, 0, 0]\n",
            "contact.wall_normal = [0, 0, 0]",
        ),
        (
            "duration = 1.0\n[plant]\nmodel = \"full-3d\"\n[initial]\nq = [0, 0, 1]\n",
            "`initial.q` has 3 entries: expected an array of length 9",
        ),
        (
            "duration = 1.0\n[plant]\nmodel = \"full-3d\"\n[controller.hybrid]\nlimit = -1.0\n",
            "controller.hybrid.limit",
        ),
    ] {
        let scn = write(tmp.path(), "bad.toml", text);
        let out = tmp.path().join("bad_out");
        let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{needle}: {}", stderr(&o));
        assert!(!out.exists(), "nothing created for bad input");
        let o = aeroarm(&["validate", &scn]);
        assert_eq!(o.status.code(), Some(2));
    }
    let scn = write(tmp.path(), "ok.toml", SHORT);
    let o = aeroarm(&["validate", &scn]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("ok (3-D, 0.5 s, 5000 steps)"));
}

/// `aeroarm check` on a 3-D file: the 25 conditions per component; on the 3-D scenario of a planar
/// one the per-component numbers are the planar check's, and Prop. 1's saturation term is the
/// planar one times sqrt(3/2) (three components instead of two); a violated (10) is named on
/// every component; open loop is "not applicable" (exit 0).
#[test]
fn check_reports_the_3d_conditions_per_component() {
    let tmp = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let planar = root.join("scenarios/docking.toml");
    let converted = tmp.path().join("docking3d.toml");
    let o = aeroarm(&["convert", planar.to_str().unwrap(), "--to-3d", "--out", converted.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = |args: &[&str]| -> (Option<i32>, serde_json::Value) {
        let o = aeroarm(args);
        (o.status.code(), serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", stderr(&o))))
    };
    let (code2, p2) = json(&["check", planar.to_str().unwrap(), "--json"]);
    let (code3, p3) = json(&["check", converted.to_str().unwrap(), "--json"]);
    assert_eq!(code2, code3, "same verdict class");
    assert_eq!(p3["model"], "full-3d");
    let conds = p3["conditions"].as_array().unwrap();
    assert_eq!(conds.len(), 25);
    let value =
        |id: &str| conds.iter().find(|c| c["id"] == id).unwrap_or_else(|| panic!("{id}"))["value"].as_f64().unwrap();
    // (10) per component: the planar values (the planar report's first/second/third inequality)
    let planar_eq10 = &p2["conditions"].as_array().unwrap();
    let pv = |id: &str| {
        planar_eq10.iter().find(|c| c["id"] == id).unwrap_or_else(|| panic!("{id}"))["value"].as_f64().unwrap()
    };
    for (k, planar_id) in [(1, "eq10_1"), (2, "eq10_2"), (3, "eq10_3")] {
        for c in ["x", "y", "z", "e", "l", "m"] {
            assert_eq!(value(&format!("eq10_{k}_{c}")), pv(planar_id), "eq10_{k}_{c}");
        }
    }
    // Prop. 1: m g + m|dd*| + sqrt(n) eps_m lambda2*, n = 2 planar, 3 in 3-D
    let (m, g) = (0.1, 9.81);
    let dd = p2["references"]["max_abs_dd_e"].as_f64().unwrap();
    let sat2 = p2["prop1"]["force_bound"].as_f64().unwrap() - m * g - m * dd;
    let sat3 = p3["prop1_bound"].as_f64().unwrap() - m * g - m * dd;
    assert!((sat3 / sat2 - (1.5f64).sqrt()).abs() < 1e-12, "{sat3} / {sat2}");
    assert_eq!(value("prop1_f_e"), p3["prop1_bound"].as_f64().unwrap());
    // the attitude loop per axis, at the scenario's rate
    let att = p3["attitude_loop"].as_array().unwrap();
    assert_eq!(att.iter().map(|a| a["axis"].as_str().unwrap()).collect::<Vec<_>>(), ["roll", "pitch", "yaw"]);
    assert_eq!(
        att[1]["sampled_spectral_radius"].as_f64().unwrap(),
        p2["attitude_loop"]["sampled_spectral_radius"].as_f64().unwrap(),
        "pitch is the planar loop (same J_yy, k_P, k_D, rate)"
    );
    // k2* so large that (10)'s gain ratio still holds but its first inequality fails: named per component
    let text = std::fs::read_to_string(&converted).unwrap();
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, text.replace("lambda2 = 150.0", "lambda2 = 1000.0")).unwrap();
    let (code, b) = json(&["check", bad.to_str().unwrap(), "--json"]);
    assert_eq!(code, Some(1));
    let failed: Vec<&str> = b["failed"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    for c in ["x", "y", "z", "e", "l", "m"] {
        assert!(failed.contains(&format!("eq10_1_{c}").as_str()), "{failed:?}");
    }
    let o = aeroarm(&["check", bad.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("d_l joint: outer vs inner level"));
    // open loop: not applicable, exit 0
    let open = tmp.path().join("open.toml");
    std::fs::write(&open, text.replace("kind = \"paper\"", "kind = \"open-loop\"")).unwrap();
    let o = aeroarm(&["check", open.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(String::from_utf8_lossy(&o.stdout).contains("not applicable"));
}

#[test]
fn convert_writes_a_3d_scenario_that_runs_and_refuses_what_does_not_convert() {
    let tmp = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let planar = root.join("scenarios/tasks/dock.toml");
    let p = planar.to_str().unwrap();
    let o = aeroarm(&["convert", p, "--to-3d"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("model = \"full-3d\"") && text.contains("wall_normal = [-1.0, 0.0, 0.0]"));
    assert!(text.lines().filter(|l| l.starts_with('#')).count() > 5, "commented");
    let file = tmp.path().join("dock3d.toml");
    let f = file.to_str().unwrap();
    assert!(aeroarm(&["convert", p, "--to-3d", "--out", f]).status.success());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text, "the file is what stdout shows");
    let o = aeroarm(&["convert", p, "--to-3d", "--out", f]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("use --force"), "{}", stderr(&o));
    assert!(aeroarm(&["convert", p, "--to-3d", "--out", f, "--force"]).status.success());
    let o = aeroarm(&["validate", f]);
    assert!(o.status.success(), "{}", stderr(&o));
    // an interaction law converts with its table
    let imp = tmp.path().join("impedance_3d.toml");
    assert!(aeroarm(&[
        "convert",
        root.join("scenarios/impedance.toml").to_str().unwrap(),
        "--to-3d",
        "--out",
        imp.to_str().unwrap()
    ])
    .status
    .success());
    assert!(std::fs::read_to_string(&imp).unwrap().contains("[controller.impedance]"));
    assert!(aeroarm(&["validate", imp.to_str().unwrap()]).status.success());
    // refused: the reduced model; a 3-D file; a missing --to-3d
    for (src, needle) in [
        ("scenarios/docking_reduced.toml", "plant.model = \"reduced\""),
        ("scenarios/3d/hover_3d.toml", "already a 3-D scenario"),
    ] {
        let out = tmp.path().join("refused.toml");
        let o = aeroarm(&["convert", root.join(src).to_str().unwrap(), "--to-3d", "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{src}");
        assert!(stderr(&o).contains(needle), "{src}: {}", stderr(&o));
        assert!(!out.exists(), "{src}: nothing written");
    }
    assert_eq!(aeroarm(&["convert", p]).status.code(), Some(2), "--to-3d is required");
}

#[test]
fn a_sweep_over_a_3d_base_runs_the_3d_runner() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "base.toml", SHORT);
    let sweep = write(
        tmp.path(),
        "sweep.toml",
        "base = \"base.toml\"\n[[grid]]\nkey = \"contact.wall_normal[1]\"\nvalues = [0.0, 0.3]\n[criteria]\nmin_time_in_contact = 0.01\n",
    );
    let out = tmp.path().join("out");
    let o = aeroarm(&["sweep", &sweep, "--out", out.to_str().unwrap(), "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 3, "{runs}");
    assert!(lines[1].contains(",ok,1,") && lines[2].contains(",ok,1,"), "{runs}");
    // a 3-D key that does not exist is the 3-D loader's error, before anything runs
    let bad =
        write(tmp.path(), "bad.toml", "base = \"base.toml\"\n[[grid]]\nkey = \"contact.wall_x\"\nvalues = [1.0]\n");
    let o = aeroarm(&["sweep", &bad, "--out", tmp.path().join("bad_out").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("wall_x"), "{}", stderr(&o));
}

#[test]
fn plot_view_and_animate_take_a_3d_run_and_plot_draws_a_time_window() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "s.toml", SHORT);
    let out = tmp.path().join("out");
    let d = out.to_str().unwrap();
    assert!(aeroarm(&["run", &scn, "--out", d, "--no-plots", "--no-view"]).status.success());
    // the figures of the rows in [0.1, 0.3] s: the same five files, drawn from fewer rows
    let o = aeroarm(&["plot", d, "--from", "0.1", "--to", "0.3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("5 figures of a 3-D run (PNG + SVG) of t = 0.1 to 0.3 s"), "{}", stderr(&o));
    let window = std::fs::read_to_string(out.join("position.svg")).unwrap();
    assert!(aeroarm(&["plot", d]).status.success());
    let whole = std::fs::read_to_string(out.join("position.svg")).unwrap();
    assert_ne!(window, whole, "the window's figure is not the whole run's");
    for f in ["position", "attitude", "arm", "inputs", "contact"] {
        assert!(out.join(format!("{f}.png")).is_file() && out.join(format!("{f}.svg")).is_file(), "{f}");
    }
    // the window's checks are the planar ones: exit 2 naming the problem
    for (args, says) in [
        (vec!["--from", "0.4", "--to", "0.2"], "must be less than --to"),
        (vec!["--from", "0.6"], "must lie before the end of the run's time span [0, 0.5] s"),
        (vec!["--to", "9"], "--to 9: must lie in the run's time span [0, 0.5] s"),
        (vec!["--from", "-1"], "finite and >= 0"),
    ] {
        let mut a = vec!["plot", d];
        a.extend(args);
        let o = aeroarm(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}");
        assert!(stderr(&o).contains(says), "{a:?}: {}", stderr(&o));
    }
    // view.html and a GIF of the same directory, through the commands' one path
    let o = aeroarm(&["view", d]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert!(page.contains("short3d (3-D)") && page.contains("\"kind\":\"3d\""));
    assert!(page.contains("\"actuators\":{\"F_x\":[-3.0,3.0]"), "the page has the actuator ranges");
    let gif = tmp.path().join("a.gif");
    let o = aeroarm(&["animate", d, "--gif", gif.to_str().unwrap(), "--fps", "5", "--width", "160", "--height", "120"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&gif).unwrap().starts_with(b"GIF89a"));
}
