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
