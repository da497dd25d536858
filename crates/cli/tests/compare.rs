//! `aeroarm compare`: each scenario in its own directory, the overlaid figures, the tables; and the
//! paper's claim on the docking scenario: its controller holds the UAV closer to the set point than
//! a plain VTOL law while the arm moves and pushes on the wall.

use std::path::Path;

mod common;
use common::{aeroarm, write};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const FIGURE_FILES: [&str; 8] =
    ["fig4_uav.png", "fig4_uav.svg", "arm.png", "arm.svg", "inputs.png", "inputs.svg", "contact.png", "contact.svg"];

/// The columns of a trajectory.csv by name.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(path: &Path) -> Self {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(str::to_string).collect();
        let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        Self { header, rows }
    }
    fn col(&self, name: &str) -> Vec<f64> {
        let i = self.header.iter().position(|h| h == name).unwrap();
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// max and RMS of the UAV position error |[x - x*, y - y*]| over the rows `keep` selects, and the
/// max |x - x*|, |y - y*| there.
fn position_error(c: &Csv, keep: impl Fn(usize) -> bool) -> (f64, f64, f64, f64) {
    let (x, y, xr, yr) = (c.col("x"), c.col("y"), c.col("x_ref"), c.col("y_ref"));
    let (mut max, mut sq, mut n, mut mx, mut my) = (0.0f64, 0.0, 0usize, 0.0f64, 0.0f64);
    for i in (0..x.len()).filter(|&i| keep(i)) {
        let (ex, ey) = (x[i] - xr[i], y[i] - yr[i]);
        let e = ex.hypot(ey);
        max = max.max(e);
        sq += e * e;
        n += 1;
        mx = mx.max(ex.abs());
        my = my.max(ey.abs());
    }
    assert!(n > 0);
    (max, (sq / n as f64).sqrt(), mx, my)
}

#[test]
fn compare_runs_each_scenario_overlays_and_tabulates() {
    let tmp = tempfile::tempdir().unwrap();
    // same name twice: the directories fall back to the file stems
    let a = write(
        tmp.path(),
        "pushing.toml",
        "name = \"short\"\nduration = 1.5\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.199\n",
    );
    let b = write(
        tmp.path(),
        "baseline.toml",
        "name = \"short\"\nduration = 1.5\n[controller]\nkind = \"vtol-baseline\"\n",
    );
    let out = tmp.path().join("cmp");
    let o = aeroarm(&["compare", &a, &b, "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for sub in ["pushing", "baseline"] {
        let d = out.join(sub);
        for f in ["trajectory.csv", "summary.json"].iter().chain(FIGURE_FILES.iter()) {
            assert!(d.join(f).exists(), "{sub}/{f} missing");
        }
    }
    for f in FIGURE_FILES {
        assert!(out.join(f).exists(), "overlaid {f} missing");
    }
    let overlay = std::fs::read_to_string(out.join("fig4_uav.svg")).unwrap();
    assert!(overlay.contains("x: pushing") && overlay.contains("x: baseline"), "the overlay has one curve per run");

    // compare.md: a table with one row per scenario, in the order given
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    let table: Vec<&str> =
        md.lines().skip_while(|l| !l.starts_with("| run |")).take_while(|l| l.starts_with('|')).collect();
    assert_eq!(table.len(), 4, "header, rule and one row per scenario:\n{md}");
    assert!(
        table[2].starts_with("| pushing | ok | paper |") && table[3].starts_with("| baseline | ok | vtol-baseline |"),
        "{md}"
    );
    assert!(table[3].contains("n/a (no contact)"), "{md}");
    assert_eq!(String::from_utf8_lossy(&o.stdout), md, "the table is also printed");

    // compare.json: the same runs, with numbers computed from their trajectories
    let j = json(&out.join("compare.json"));
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!((runs[0]["label"].as_str(), runs[1]["label"].as_str()), (Some("pushing"), Some("baseline")));
    assert!(runs[1]["contact"].is_null() && runs[1]["contact_force_settling_s"].is_null());
    let c = Csv::read(&out.join("pushing/trajectory.csv"));
    let f_c = c.col("f_c").into_iter().fold(0.0, f64::max);
    assert_eq!(runs[0]["max_f_c"].as_f64().unwrap(), f_c);
    let contact = c.col("contact");
    let (max_c, rms_c, _, _) = position_error(&c, |i| contact[i] == 1.0);
    assert!((runs[0]["contact"]["max_position_error"].as_f64().unwrap() - max_c).abs() < 1e-15);
    assert!((runs[0]["contact"]["rms_position_error"].as_f64().unwrap() - rms_c).abs() < 1e-12);
}

#[test]
fn compare_with_a_bad_scenario_runs_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let good = write(tmp.path(), "good.toml", "duration = 0.1\n");
    let bad = write(tmp.path(), "bad.toml", "duration = 0.1\n[controller]\nkind = \"pid\"\n");
    let out = tmp.path().join("cmp");
    let o = aeroarm(&["compare", &good, &bad, "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.toml") && err.contains("kind") && !err.contains("panicked"), "{err}");
    assert!(!out.exists(), "nothing runs before every scenario is valid");
    // one scenario is not a comparison
    assert_eq!(aeroarm(&["compare", &good, "--out", out.to_str().unwrap()]).status.code(), Some(2));
}

#[test]
fn docking_paper_controller_holds_position_better_than_the_vtol_baseline() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let o = aeroarm(&[
        "compare",
        &format!("{root}/docking.toml"),
        &format!("{root}/docking_baseline.toml"),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let paper = Csv::read(&out.join("docking/trajectory.csv"));
    let base = Csv::read(&out.join("docking_baseline/trajectory.csv"));
    assert_eq!(json(&out.join("docking/summary.json"))["controller"], "paper");
    assert_eq!(json(&out.join("docking_baseline/summary.json"))["controller"], "vtol-baseline");
    // the two runs differ only in the controller: same references, same time grid
    assert_eq!(paper.col("t"), base.col("t"));
    assert_eq!(paper.col("d_e_ref"), base.col("d_e_ref"));

    // "while the arm moves and pushes": from the first change of d_e* to the end (the arm
    // extends from t = 30 s and touches the wall near t = 34.5 s)
    let t = paper.col("t");
    let de_ref = paper.col("d_e_ref");
    let start = de_ref.iter().position(|&d| d != de_ref[0]).unwrap();
    let (pc, bc) = (paper.col("contact"), base.col("contact"));
    assert!(pc.contains(&1.0) && bc.contains(&1.0), "both runs push on the wall");
    let p_arm = position_error(&paper, |i| i >= start);
    let b_arm = position_error(&base, |i| i >= start);
    let p_contact = position_error(&paper, |i| pc[i] == 1.0);
    let b_contact = position_error(&base, |i| bc[i] == 1.0);
    eprintln!("docking vs docking_baseline, UAV position error |[x - x*, y - y*]| [m]:");
    eprintln!(
        "  arm phase (t >= {:.2} s): paper max {:.4} RMS {:.4} (max |x~| {:.4}, max |y~| {:.4})",
        t[start], p_arm.0, p_arm.1, p_arm.2, p_arm.3
    );
    eprintln!(
        "                          baseline max {:.4} RMS {:.4} (max |x~| {:.4}, max |y~| {:.4})",
        b_arm.0, b_arm.1, b_arm.2, b_arm.3
    );
    eprintln!(
        "  in contact:             paper max {:.4} RMS {:.4}; baseline max {:.4} RMS {:.4}",
        p_contact.0, p_contact.1, b_contact.0, b_contact.1
    );
    assert!(p_arm.0 < b_arm.0, "max error while the arm moves and pushes: paper {} vs baseline {}", p_arm.0, b_arm.0);
    assert!(p_arm.1 < b_arm.1, "RMS error while the arm moves and pushes: paper {} vs baseline {}", p_arm.1, b_arm.1);
    assert!(p_contact.1 < b_contact.1, "RMS error in contact: paper {} vs baseline {}", p_contact.1, b_contact.1);
    // where it comes from: the baseline ignores the arm's reaction (f_m ~ m g along the body
    // axis), so it loses height; the paper's law feeds it forward
    assert!(p_arm.3 < 0.25 * b_arm.3, "height error: paper {} vs baseline {}", p_arm.3, b_arm.3);

    // the comparison table says the same
    let j = json(&out.join("compare.json"));
    let r = j["runs"].as_array().unwrap();
    assert_eq!(r[0]["arm_phase_start_s"].as_f64(), Some(t[start]));
    assert!((r[0]["arm_phase"]["rms_position_error"].as_f64().unwrap() - p_arm.1).abs() < 1e-12);
    assert!((r[1]["arm_phase"]["max_position_error"].as_f64().unwrap() - b_arm.0).abs() < 1e-15);
    assert!(!out.join("fig4_uav.png").exists(), "--no-plots draws nothing");
}

/// A run that crashes is a result: compare.md, compare.json and the overlays are written, and the
/// table and the legend give its status.
#[test]
fn compare_with_a_crashing_run_writes_its_table() {
    let tmp = tempfile::tempdir().unwrap();
    let ok = write(tmp.path(), "hold.toml", "name = \"hold\"\nduration = 1.0\n");
    let crash = write(
        tmp.path(),
        "fall.toml",
        "name = \"fall\"\nduration = 1.0\n[controller]\nkind = \"open-loop\"\ninput = [0.0, 0.0, 0.0, 0.0]\n[limits]\nground_y = 0.0\n",
    );
    let out = tmp.path().join("cmp");
    let o = aeroarm(&["compare", &ok, &crash, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    assert!(md.contains("| run | status |"), "{md}");
    assert!(md.contains("| hold | ok |"), "{md}");
    assert!(md.contains("| fall | crashed at t = 0.452 s |"), "{md}");
    let js = json(&out.join("compare.json"));
    assert_eq!(js["runs"][0]["status"], "ok");
    assert_eq!(js["runs"][1]["status"], "crashed at t = 0.452 s");
    for f in FIGURE_FILES {
        assert!(out.join(f).exists(), "{f}");
    }
    let svg = std::fs::read_to_string(out.join("fig4_uav.svg")).unwrap();
    assert!(svg.contains("fall (crashed at t = 0.452 s)"), "the legend gives the status");
    assert_eq!(json(&out.join("fall/summary.json"))["status"], "crashed");
}

/// max and RMS of the base position error |p - p*| (3-D: x, y, z) over every row of a 3-D or
/// multirotor trajectory.csv, computed here from the columns.
fn position_error_3d(c: &Csv) -> (f64, f64) {
    let cols: Vec<Vec<f64>> = ["x", "y", "z", "x_ref", "y_ref", "z_ref"].iter().map(|n| c.col(n)).collect();
    let e: Vec<f64> = (0..cols[0].len())
        .map(|i| ((0..3).map(|k| (cols[k][i] - cols[k + 3][i]).powi(2)).sum::<f64>()).sqrt())
        .collect();
    (e.iter().copied().fold(0.0, f64::max), (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt())
}

/// The multirotor hover with and without the arm's reaction feed-forward: `compare` overlays and
/// tabulates them through the same path as the planar runs, and what it reports is what each
/// run's own summary.json and trajectory.csv say: the feed-forward's smaller base position error.
#[test]
fn compare_multirotor_runs_shows_what_the_reaction_feed_forward_buys() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/multirotor");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let o = aeroarm(&[
        "compare",
        &format!("{root}/hover_arm_sweep_ff.toml"),
        &format!("{root}/hover_arm_sweep_plain.toml"),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["position_error.png", "position_error.svg", "contact_force.png", "contact_force.svg"] {
        assert!(out.join(f).exists(), "overlaid {f} missing");
    }
    let svg = std::fs::read_to_string(out.join("position_error.svg")).unwrap();
    assert!(svg.contains("hover_arm_sweep_ff") && svg.contains("hover_arm_sweep_plain"), "one curve per run");
    let j = json(&out.join("compare.json"));
    assert_eq!(j["family"], "multirotor");
    let runs = j["runs"].as_array().unwrap();
    let mut max = Vec::new();
    for (r, name) in runs.iter().zip(["hover_arm_sweep_ff", "hover_arm_sweep_plain"]) {
        assert_eq!(r["label"], name);
        let s = json(&out.join(name).join("summary.json"));
        let m = &r["monitor"];
        // the summary's numbers, as the run wrote them
        assert_eq!(m["max_position_error"], s["max_position_error"], "{name}");
        assert_eq!(m["final_position_error"], s["final_position_error"], "{name}");
        assert_eq!(m["arm_energy"], s["interaction"]["arm_energy"], "{name}");
        assert_eq!(m["family"]["rms_position_error_m"], s["multirotor"]["rms_position_error"], "{name}");
        assert_eq!(m["family"]["max_tilt_rad"], s["multirotor"]["max_tilt"], "{name}");
        assert_eq!(m["saturation_seconds"], s["multirotor"]["saturation_seconds"], "{name}");
        // the rows' numbers, as trajectory.csv has them (no contact: every row is free flight)
        let (emax, erms) = position_error_3d(&Csv::read(&out.join(name).join("trajectory.csv")));
        assert!((r["free_flight"]["max_position_error"].as_f64().unwrap() - emax).abs() < 1e-15, "{name}");
        assert!((r["free_flight"]["rms_position_error"].as_f64().unwrap() - erms).abs() < 1e-12, "{name}");
        assert!(r["contact"].is_null());
        max.push(s["max_position_error"].as_f64().unwrap());
    }
    assert!(max[0] < 0.1 * max[1], "the feed-forward holds the base 10x closer: {} vs {} m", max[0], max[1]);
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    assert!(md.contains("| hover_arm_sweep_ff | ok | geometric-ff | multirotor |"), "{md}");
    assert!(md.contains("max \\|z − z*\\| [m]") && md.contains("err = |[x − x*, y − y*, z − z*]|"), "{md}");
}

/// The 3-D hover with the paper's law and with the plain VTOL law, through the same path.
#[test]
fn compare_3d_runs_tabulates_their_summaries_and_rows() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/3d");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let (a, b) = (format!("{root}/hover_3d.toml"), format!("{root}/hover_3d_baseline.toml"));
    let o = aeroarm(&["compare", &a, &b, "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("position_error.png").exists() && out.join("contact_force.svg").exists());
    let j = json(&out.join("compare.json"));
    assert_eq!(j["family"], "3-D");
    let mut max = Vec::new();
    for (r, name) in j["runs"].as_array().unwrap().iter().zip(["hover_3d", "hover_3d_baseline"]) {
        let s = json(&out.join(name).join("summary.json"));
        assert_eq!(r["monitor"]["max_position_error"], s["max_position_error"], "{name}");
        assert_eq!(r["monitor"]["family"]["max_tilt_rad"], s["spatial"]["max_tilt"], "{name}");
        assert_eq!(r["monitor"]["saturation_seconds"], s["spatial"]["saturation_seconds"], "{name}");
        let c = Csv::read(&out.join(name).join("trajectory.csv"));
        let f_e = c.col("f_e").into_iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        assert_eq!(r["max_abs_f_e"].as_f64().unwrap(), f_e, "{name}");
        let (emax, _) = position_error_3d(&c);
        assert!((r["free_flight"]["max_position_error"].as_f64().unwrap() - emax).abs() < 1e-15, "{name}");
        max.push(s["max_position_error"].as_f64().unwrap());
    }
    assert!(max[0] < max[1], "the paper's law holds the UAV closer than the baseline: {max:?}");
    // finished runs' directories compare the same (nothing is run again)
    let again = tmp.path().join("again");
    let dirs = [out.join("hover_3d"), out.join("hover_3d_baseline")];
    let o = aeroarm(&[
        "compare",
        dirs[0].to_str().unwrap(),
        dirs[1].to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(json(&again.join("compare.json"))["runs"], j["runs"]);
}

/// Runs of two families are not one comparison: a clear error naming both files and families,
/// exit 2, nothing written.
#[test]
fn compare_of_two_families_is_refused() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let (mr, planar) = (format!("{root}/multirotor/hover_arm_sweep_ff.toml"), format!("{root}/docking.toml"));
    let o = aeroarm(&["compare", &mr, &planar, "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("hover_arm_sweep_ff.toml") && err.contains("docking.toml"), "{err}");
    assert!(err.contains("multirotor") && err.contains("planar") && !err.contains("panicked"), "{err}");
    assert!(!out.exists(), "nothing written");
}
