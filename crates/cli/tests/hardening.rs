//! A run that ends early says so (status, time, reason, exit code) and keeps its rows; results are
//! never half-written; output directories are not silently overwritten; error texts are exact.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{aeroarm, write};

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// (header, rows) of trajectory.csv
fn trajectory(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    (header, lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect())
}

fn run_in(tmp: &Path, text: &str) -> (Output, PathBuf) {
    let scn = write(tmp, "s.toml", text);
    let out = tmp.join("out");
    (aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]), out)
}

#[test]
fn a_fall_to_the_ground_is_a_crash_at_the_right_time() {
    let tmp = tempfile::tempdir().unwrap();
    // No thrust, no arm force: the whole vehicle falls freely from y = 1 m: y = 1 - g t^2 / 2.
    let (o, out) = run_in(
        tmp.path(),
        "duration = 5.0\n[controller]\nkind = \"open-loop\"\ninput = [0.0, 0.0, 0.0, 0.0]\n[limits]\nground_y = 0.0\n",
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(4), "{err}");
    assert!(err.contains("crashed") && err.contains("limits.ground_y"), "{err}");
    let s = summary(&out);
    assert_eq!(s["status"], "crashed");
    let t_exact = (2.0f64 / 9.81).sqrt();
    let t = s["stop"]["t"].as_f64().unwrap();
    // detected at the first control sample (1 ms grid) after the crossing
    assert!(t >= t_exact && t <= t_exact + 1e-3 + 1e-12, "crash at {t}, exact {t_exact}");
    let (h, rows) = trajectory(&out);
    let ti = h.iter().position(|c| c == "t").unwrap();
    let yi = h.iter().position(|c| c == "y").unwrap();
    let last = rows.last().unwrap();
    assert_eq!(last[ti], t, "the last row is the state at the stop");
    assert!(last[yi] < 0.0 && rows[rows.len() - 2][yi] >= 0.0);
    assert_eq!(s["t_end"].as_f64().unwrap(), t);
}

/// Without `[limits]` a file is simulated as written, but the ground and a flip are always
/// monitored: the run ends `ok` and summary.json, stderr and the figures' titles say what happened
/// and when. Table II's feasible gains on the full model (the comment of table2_feasible.toml).
#[test]
fn a_fall_without_limits_runs_on_and_warns() {
    let tmp = tempfile::tempdir().unwrap();
    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/table2_feasible.toml"))
            .unwrap();
    let text = shipped.replace("model = \"reduced\"", "model = \"full\"");
    let text = text.split("\n[limits]").next().unwrap().to_string();
    assert!(!text.lines().any(|l| l.starts_with("[limits]")) && text.contains("model = \"full\""));
    let (o, out) = run_in(tmp.path(), &text);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "the run goes on: {err}");
    let s = summary(&out);
    assert_eq!(s["status"], "ok");
    assert!(s["final_state"]["y"].as_f64().unwrap() < -1000.0, "it fell: {}", s["final_state"]);
    let ev = s["monitor_events"].as_array().unwrap();
    assert_eq!(ev.len(), 2, "{ev:?}");
    let (ground, flip) = (&ev[0], &ev[1]);
    assert_eq!(ground["kind"], "below_ground");
    assert_eq!(flip["kind"], "flipped");
    let (tg, tf) = (ground["t"].as_f64().unwrap(), flip["t"].as_f64().unwrap());
    assert!((34.0..35.0).contains(&tg) && (34.0..35.0).contains(&tf), "{tg} {tf}");
    assert!(
        ground["value"].as_f64().unwrap() < 0.0 && flip["value"].as_f64().unwrap().abs() > std::f64::consts::FRAC_PI_2
    );
    assert!(ground["ran_on"].as_bool().unwrap() && flip["ran_on"].as_bool().unwrap());
    let warnings: Vec<&str> = s["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap()).collect();
    assert!(
        warnings.iter().any(|w| w.contains("below the ground") && w.contains(&format!("t = {tg:.3} s"))),
        "{warnings:?}"
    );
    assert!(warnings.iter().any(|w| w.contains("flipped") && w.contains(&format!("t = {tf:.3} s"))), "{warnings:?}");
    assert!(err.contains("warning: table2-feasible: the UAV went below the ground"), "{err}");
    assert!(err.contains("monitors: WARNING below ground at t = "), "{err}");
    let svg = std::fs::read_to_string(out.join("fig4_uav.svg")).unwrap();
    assert!(svg.contains("WARNING: below ground at t = ") && svg.contains("flipped at t = "), "the title warns");

    // the same file with the shipped [limits]: the envelope stops it first, nothing ran on
    let (o, out) = run_in(tmp.path(), &shipped.replace("model = \"reduced\"", "model = \"full\""));
    assert_eq!(o.status.code(), Some(5), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["status"], "limit");
    assert!(s["warnings"].as_array().unwrap().is_empty() && s["monitor_events"].as_array().unwrap().is_empty(), "{s}");
}

#[test]
fn a_crash_with_limits_is_no_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = run_in(
        tmp.path(),
        "duration = 5.0\n[controller]\nkind = \"open-loop\"\ninput = [0.0, 0.0, 0.0, 0.0]\n[limits]\nground_y = 0.0\n",
    );
    assert_eq!(o.status.code(), Some(4));
    let s = summary(&out);
    assert!(s["warnings"].as_array().unwrap().is_empty(), "{s}");
    assert_eq!(s["monitor_events"][0]["kind"], "below_ground");
    assert_eq!(s["monitor_events"][0]["ran_on"], false);
    assert_eq!(s["monitor_events"][0]["t"], s["stop"]["t"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
}

/// `validate` says what `run` would warn about, and still exits 0.
#[test]
fn validate_prints_the_warnings() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "w.toml", "duration = 0.1\n[actuators]\nthrust = [0.0, 10.0]\n");
    let o = aeroarm(&["validate", &scn]);
    assert!(o.status.success());
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(out.contains(": ok, with 1 warning (0.1 s,"), "{out}");
    assert!(err.contains("warning: ") && err.contains("actuators.thrust = [0, 10]"), "{err}");
    let clean = write(tmp.path(), "c.toml", "duration = 0.1\n");
    let o = aeroarm(&["validate", &clean]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && out.contains(": ok (0.1 s,") && o.stderr.is_empty(), "{out}");
}

#[test]
fn leaving_the_tilt_envelope_is_a_limit_stop() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = run_in(
        tmp.path(),
        "duration = 5.0\n[controller]\nkind = \"open-loop\"\ninput = [18.7, 1.0, 0.98, 0.0]\n[limits]\nmax_tilt = 0.5\n",
    );
    assert_eq!(o.status.code(), Some(5), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["status"], "limit");
    assert!(s["stop"]["reason"].as_str().unwrap().contains("limits.max_tilt = 0.5"));
}

#[test]
fn leaving_the_joint_stroke_is_a_limit_stop() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = run_in(
        tmp.path(),
        "duration = 5.0\n[controller]\nkind = \"open-loop\"\ninput = [18.7, 0.0, 0.98, 2.0]\n[limits]\nd_e = [0.0, 0.3]\n",
    );
    assert_eq!(o.status.code(), Some(5));
    let reason = summary(&out)["stop"]["reason"].as_str().unwrap().to_string();
    assert!(reason.contains("d_e") && reason.contains("[0, 0.3]"), "{reason}");
}

#[test]
fn a_state_that_blows_up_is_diverged_with_its_rows_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = run_in(
        tmp.path(),
        "duration = 10.0\n[actuators]\nthrust = [1e300, 1e300]\n[controller]\nkind = \"open-loop\"\ninput = [1e300, 0, 0, 0]\n",
    );
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["status"], "diverged");
    assert!(s["stop"]["reason"].as_str().unwrap().contains("non-finite"));
    let (_, rows) = trajectory(&out);
    assert!(!rows.is_empty());
    assert!(rows.iter().all(|r| r.iter().take(11).all(|v| v.is_finite())), "rows kept are the finite ones");
}

#[test]
fn a_run_killed_midway_leaves_no_complete_looking_result() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // an earlier complete result in the same directory
    let short = write(tmp.path(), "short.toml", "duration = 0.1\n");
    assert!(aeroarm(&["run", &short, "--out", out.to_str().unwrap()]).status.success());
    assert!(out.join("summary.json").exists());
    // a long run, killed while it writes
    let long = write(tmp.path(), "long.toml", "duration = 100000.0\n[sim]\noutput_rate = 1000.0\n");
    let mut child = Command::new(env!("CARGO_BIN_EXE_aeroarm"))
        .args(["run", &long, "--out", out.to_str().unwrap(), "--quiet"])
        .spawn()
        .unwrap();
    let partial = out.join("trajectory.csv.partial");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while std::fs::metadata(&partial).map(|m| m.len()).unwrap_or(0) < 100_000 {
        assert!(std::time::Instant::now() < deadline, "the run never started writing");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.join("summary.json").exists(), "the earlier summary must be gone, and no new one written");
    assert!(!out.join("trajectory.csv").exists(), "no complete-looking trajectory");
    assert!(partial.exists());
}

#[test]
fn output_directories_are_not_silently_overwritten() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("trajectory.csv"), "precious data\n").unwrap();
    std::fs::write(out.join("notes.txt"), "keep me\n").unwrap();
    let scn = write(tmp.path(), "s.toml", "duration = 0.1\n");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("trajectory.csv") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("trajectory.csv")).unwrap(), "precious data\n");
    // --force replaces the output-named file and leaves other files alone
    assert!(aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--force"]).status.success());
    assert!(std::fs::read_to_string(out.join("trajectory.csv")).unwrap().starts_with("t,"));
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "keep me\n");
    // and a directory holding an earlier aeroarm result is simply replaced
    assert!(aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]).status.success());
    // a scenario kept inside its output directory is fine and untouched
    let inner = write(&out, "inner.toml", "duration = 0.05\n");
    assert!(aeroarm(&["run", &inner, "--out", out.to_str().unwrap()]).status.success());
    assert!(out.join("inner.toml").exists());
}

#[test]
fn hover_outside_an_actuator_range_is_warned() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = run_in(tmp.path(), "duration = 0.1\n[actuators]\nthrust = [0.0, 10.0]\n");
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning") && err.contains("actuators.thrust = [0, 10]") && err.contains("18.7"), "{err}");
    assert!(summary(&out)["warnings"][0].as_str().unwrap().contains("actuators.thrust"));
}

/// Exact texts of the error messages (snapshot tests): what a user sees.
#[test]
fn error_messages_are_exact() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str)] = &[
        (
            "duration = 10.0\n[plant]\nuav_mass = -1.8\n[sim]\nstep = 0.0\n",
            "error: {F}: invalid scenario:\n  \
             - line 3, column 12: plant.uav_mass = -1.8: a number > 0\n  \
             - line 5, column 8: sim.step = 0: a number > 0\n",
        ),
        (
            "duration = 1.0\n[controller]\nrate = 3000.0\n",
            "error: {F}: invalid scenario:\n  \
             - line 3, column 8: controller.rate = 3000: the control period 1/rate (0.0003333333333333333 s) must be a \
             whole number of integration steps (sim.step = 0.0001 s); it is 3.333333333333333 steps\n",
        ),
        (
            "duration = 1.0\n[actuators]\nflap = [3.0, -3.0]\n[reference]\nd_e = [[0.0, 0.1], [0.0, 0.2]]\n",
            "error: {F}: invalid scenario:\n  \
             - line 3, column 8: actuators.flap = [3, -3]: a range [lo, hi] with lo <= hi (reversed?)\n  \
             - line 5, column 21: reference.d_e[1][0] = 0: knot times strictly increasing (previous knot is at t = 0)\n",
        ),
        (
            "duration = 1.0\n[controler]\nkind = \"paper\"\n",
            "error: {F}: TOML parse error at line 2, column 2\n  |\n2 | [controler]\n  |  ^^^^^^^^^\nunknown field \
             `controler`, expected one of `name`, `duration`, `plant`, `actuators`, `initial`, `contact`, `controller`, \
             `reference`, `sim`, `limits`, `sensors`, `disturbances`, `output`\nunknown key `controler` at the top level; did you \
             mean `controller`?\n",
        ),
        (
            "duration = 1.0\n[plant]\nmodel = \"fancy\"\n",
            "error: {F}: invalid scenario:\n  - line 3, column 9: plant.model = \"fancy\": a plant family's model: \
             `full`, `reduced` (planar), `full-3d` (3-D) or `multirotor` (multirotor)\n",
        ),
        (
            "[plant]\nmodel = \"full\"\n",
            "error: {F}: TOML parse error at line 1, column 1\n  |\n1 | [plant]\n  | ^\nmissing field `duration`\n",
        ),
    ];
    for (text, want) in cases {
        let scn = write(tmp.path(), "bad.toml", text);
        let o = aeroarm(&["run", &scn, "--out", tmp.path().join("o").to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        assert_eq!(String::from_utf8_lossy(&o.stderr), want.replace("{F}", &scn), "for\n{text}");
    }
}
