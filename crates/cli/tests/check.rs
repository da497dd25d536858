//! `aeroarm check` end to end (exit status, table, JSON) and the runtime monitors that every
//! `aeroarm run` writes into summary.json.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::aeroarm;

fn shipped(name: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name);
    p.display().to_string()
}

fn json_of(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

fn close(a: &serde_json::Value, b: f64, tol: f64) -> bool {
    a.as_f64().is_some_and(|a| (a - b).abs() <= tol)
}

const SQRT2: f64 = std::f64::consts::SQRT_2;

#[test]
fn table_ii_satisfies_10_and_cannot_satisfy_23() {
    let path = shipped("table2_printed.toml");
    let o = aeroarm(&["check", &path]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(text.contains("(10) hold (margins 1.25x, 1.875x, 1.042x)"), "{text}");
    assert!(
        text.contains("(23) infeasible: sqrt2 lambda2*(eps+eps_m) = 31.82 N exceeds (M-m)g - m|d''*| = 16.68 N"),
        "{text}"
    );
    assert!(text.contains("sufficient conditions, not necessary"), "{text}");

    let o = aeroarm(&["check", &path, "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let j = json_of(&o);
    assert_eq!(j["all_hold"], false);
    assert_eq!(j["eq10"]["holds"], true);
    let ratios = j["eq10"]["margin_ratios"].as_array().unwrap();
    assert!(close(&ratios[0], 1.25, 1e-12) && close(&ratios[1], 1.875, 1e-12) && close(&ratios[2], 25.0 / 24.0, 1e-12));
    let e = &j["eq23"];
    assert_eq!(e["feasible"], false);
    assert!(e["v_lower_interval"].is_null());
    // docs/paper-notes.md: together they need sqrt2 lambda2* (eps + eps_m) <= (M - m) g - m|dd*|: 31.8 N against 16.7 N
    assert!(close(&e["position_term"], SQRT2 * 15.0, 1e-9));
    assert!(close(&e["arm_term"], SQRT2 * 7.5, 1e-9));
    assert!(close(&e["budget"], 1.7 * 9.81, 1e-9));
    assert!(close(&e["excess"], SQRT2 * 22.5 - 1.7 * 9.81, 1e-9));
    assert!(close(&e["max_epsilon_sum"], 0.0786, 5e-5));
    assert!(e["max_epsilon_m"].is_null(), "eps = 0.1 leaves no room for any eps_m");
    let failed: Vec<&str> = j["failed"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert!(failed.contains(&"eq23_together") && failed.contains(&"eq23_position"), "{failed:?}");
    assert!(!failed.iter().any(|f| f.starts_with("eq10")), "{failed:?}");
    // every condition line has its numbers and verdict
    for c in j["conditions"].as_array().unwrap() {
        let holds = c["holds"].as_bool().unwrap();
        let (v, l) = (c["value"].as_f64().unwrap(), c["limit"].as_f64().unwrap());
        let expected = if c["relation"] == "<" { v < l } else { v <= l };
        assert_eq!(holds, expected, "{c}");
        assert!(close(&c["margin_difference"], l - v, 1e-12), "{c}");
    }
}

#[test]
fn the_feasible_scenario_passes_with_its_v_lower_interval() {
    let path = shipped("table2_feasible.toml");
    let o = aeroarm(&["check", &path]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(text.contains("(23) feasible: v_lower in ["), "{text}");
    assert!(!text.contains("FAIL"), "{text}");

    let j = json_of(&aeroarm(&["check", &path, "--json"]));
    assert_eq!(j["all_hold"], true);
    assert_eq!(j["eq23"]["feasible"], true);
    // d_e* = 0.05 -> 0.15 m over 10 s: peak |dd_e*| = 10/sqrt(3) * 0.1/100, peak |d_e*'''| = 60 * 0.1/1000
    let acc = 10.0 / 3f64.sqrt() * 0.1 / 100.0;
    assert!(close(&j["references"]["max_abs_dd_e"], acc, 1e-15));
    assert!(close(&j["references"]["max_abs_ddd_e"], 0.006, 1e-15));
    let iv = j["eq23"]["v_lower_interval"].as_array().unwrap();
    assert!(close(&iv[0], 0.1 * 9.81 + 0.1 * acc + SQRT2 * 150.0 * 0.025, 1e-9), "{iv:?}");
    assert!(close(&iv[1], 1.8 * 9.81 - SQRT2 * 150.0 * 0.04, 1e-9), "{iv:?}");
    let open = j["eq23"]["open_interval"].as_array().unwrap();
    assert!(open[0].as_f64() < iv[0].as_f64() && iv[1].as_f64() < open[1].as_f64());
    assert_eq!(j["prop1"]["bounded_by"], "nested saturation");
    assert_eq!(j["eq15"]["vc_above_fe_guaranteed"], true);
}

#[test]
fn the_table_is_aligned_in_columns() {
    let o = aeroarm(&["check", &shipped("docking.toml")]);
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let rows: Vec<&str> = text.lines().filter(|l| l.ends_with(" OK") || l.ends_with(" FAIL")).collect();
    assert_eq!(rows.len(), 12, "{text}");
    let header = text.lines().find(|l| l.contains("condition") && l.contains("equation")).unwrap();
    // numbers are right-aligned: every row's "value" column ends where the header's does
    let value_end = header.find("value").unwrap() + "value".len();
    let ratio_end = header.find("ratio").unwrap() + "ratio".len();
    for r in &rows {
        let before = &r[..value_end];
        assert!(before.ends_with(|c: char| c.is_ascii_digit() || c == 'N'), "misaligned value column: {r:?}");
        assert_eq!(r.as_bytes()[value_end], b' ', "{r:?}");
        assert!(r[..ratio_end].ends_with('x') || r[..ratio_end].ends_with('-'), "misaligned ratio column: {r:?}");
    }
    // docking's x* moves: Prop. 3 is about set points, which the report notes
    assert!(text.contains("note: x*, y* are not constant"), "{text}");
}

#[test]
fn check_rejects_bad_input_like_run() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("bad.toml");
    std::fs::write(&p, "duration = 1.0\n[controller]\nepsilon = -0.1\n").unwrap();
    let o = aeroarm(&["check", p.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("controller.epsilon") && err.contains("> 0"), "{err}");
    assert!(o.stdout.is_empty(), "no half report on stdout");
    let o = aeroarm(&["check", "/nonexistent/x.toml"]);
    assert_eq!(o.status.code(), Some(2));
}

/// A huge, fast arm-force demand (d_e* a 0.2 m sine at 5 Hz: m |dd_e*| = 19.7 N > M g) with wide
/// f_e limits: |v_c| < |f_e| at many samples. summary.json must count exactly the samples where
/// trajectory.csv (one row per control sample) shows |v_c|^2 < f_e^2.
#[test]
fn monitors_record_vc_below_fe_and_saturation_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("demand.toml");
    std::fs::write(
        &p,
        "duration = 1.0\n[plant]\nmodel = \"reduced\"\n[actuators]\nf_e = [-50.0, 50.0]\n\
         [reference]\nd_e = { offset = 0.05, amplitude = 0.2, frequency = 5.0 }\n[sim]\noutput_rate = 1000.0\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("monitors: (15) violated at") && err.contains("|v_c| < |f_e| at"), "{err}");

    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len() as u64, s["control_samples"].as_u64().unwrap(), "one row per control sample");
    let clipped: Vec<&Vec<f64>> =
        rows.iter().filter(|r| r[col("v_c_x")].powi(2) + r[col("v_c_y")].powi(2) < r[col("f_e")].powi(2)).collect();
    assert!(clipped.len() > 10, "the scenario should force |v_c| < |f_e|: {}", clipped.len());
    assert_eq!(s["vc_below_fe_samples"].as_u64().unwrap(), clipped.len() as u64);
    assert!(close(&s["vc_below_fe_first_t"], clipped[0][col("t")], 1e-12), "{}", s["vc_below_fe_first_t"]);
    let excess =
        clipped.iter().map(|r| r[col("f_e")].abs() - r[col("v_c_x")].hypot(r[col("v_c_y")])).fold(0.0, f64::max);
    assert!(close(&s["vc_below_fe_max_excess"], excess, 1e-9));
    // where the root is clipped, T_c = f_m (commanded thrust equals the applied f_m)
    for r in &clipped {
        assert!((r[col("T_cmd")] - r[col("f_m")]).abs() < 1e-12, "{r:?}");
    }
    assert!(s["assumption_15_violations"].as_u64() >= s["vc_below_fe_samples"].as_u64());
    assert!(s["vc_below_fe_handling"].as_str().unwrap().contains("clipped at zero"));
    // saturation: the thrust clamp, sample by sample, each held 1 ms (the last one, at t = 1 s, 0 s)
    let t_sat: Vec<&Vec<f64>> = rows.iter().filter(|r| r[col("T")] != r[col("T_cmd")]).collect();
    assert!(!t_sat.is_empty());
    let held = t_sat.iter().filter(|r| r[col("t")] < 1.0).count() as f64 * 1e-3;
    assert!(close(&s["saturation_seconds"]["T"], held, 1e-9), "{} vs {held}", s["saturation_seconds"]["T"]);
    assert!(close(&s["saturation_first_t"]["T"], t_sat[0][col("t")], 1e-12));
    assert!(close(&s["saturation_fraction"]["T"], t_sat.len() as f64 / rows.len() as f64, 1e-12));
    assert!(s["saturation_first_t"]["f_m"].is_null() && close(&s["saturation_seconds"]["f_m"], 0.0, 0.0));
    // Prop. 1: the commanded forces never exceed the bound, and the ratio is what it says
    assert_eq!(s["prop1_bound_held"], true);
    let ratio = s["max_arm_force_commanded"].as_f64().unwrap() / s["prop1_force_bound"].as_f64().unwrap();
    assert!(close(&s["prop1_ratio_commanded"], ratio, 1e-12));
}

#[test]
fn the_sampled_attitude_loop_of_table_ii_as_printed_is_flagged() {
    let o = aeroarm(&["check", &shipped("table2_printed.toml"), "--json"]);
    let a = &json_of(&o)["attitude_loop"];
    assert_eq!(a["stable_at_rate"], false, "{a}");
    // docs/paper-notes.md: needs a controller rate above about 7 kHz (k_P k_D / (2 J_uav) = 7.1 kHz)
    assert!(close(&a["min_stable_rate_hz"], 270.0 / (2.0 * 0.019), 0.02 * 7105.0), "{a}");
    let text = String::from_utf8_lossy(&aeroarm(&["check", &shipped("table2_printed.toml")]).stdout).to_string();
    assert!(text.contains("UNSTABLE") && text.contains("7105 Hz"), "{text}");
    // the PD reading of Table II and the docking gains are stable at 1 kHz
    for s in ["table2_pd_reading.toml", "docking.toml"] {
        let o = aeroarm(&["check", &shipped(s), "--json"]);
        assert_eq!(json_of(&o)["attitude_loop"]["stable_at_rate"], true, "{s}");
    }
}

/// An open-loop scenario uses none of the gains: the conditions do not apply, whatever they say
/// about the gains in the file (exit 0, a verdict that says so, not "some condition fails").
#[test]
fn an_open_loop_scenario_is_not_applicable() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("open.toml");
    // the default (paper) gains fail some condition: the verdict must not say so
    std::fs::write(&p, "duration = 0.1\n[controller]\nkind = \"open-loop\"\ninput = [18.0, 0.0, 0.98, 0.0]\n").unwrap();
    let o = aeroarm(&["check", p.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(
        text.contains("verdict: not applicable: controller.kind = open-loop: this scenario uses none of these gains"),
        "{text}"
    );
    assert!(text.contains("exit status: 0 (not applicable)"), "{text}");
    assert!(!text.contains("some condition fails"), "{text}");

    let o = aeroarm(&["check", p.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0));
    let j = json_of(&o);
    assert_eq!(j["outcome"]["kind"], "not_applicable", "{}", j["outcome"]);
    assert!(j["outcome"]["reason"].as_str().unwrap().contains("open-loop"));
    assert_eq!(j["exit_status"], 0);
}

#[test]
fn the_json_outcome_lists_the_failing_conditions() {
    let o = aeroarm(&["check", &shipped("table2_printed.toml"), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let j = json_of(&o);
    assert_eq!(j["outcome"]["kind"], "fails");
    assert_eq!(j["outcome"]["conditions"], j["failed"]);
    assert_eq!(j["exit_status"], 1);
    let j = json_of(&aeroarm(&["check", &shipped("table2_feasible.toml"), "--json"]));
    assert_eq!(j["outcome"]["kind"], "all_hold");
    assert_eq!(j["exit_status"], 0);
}

/// Issue 23 item 7: the force-regulating laws replace the paper's arm loop and have no Prop. 1
/// bound. The monitor line and summary.json must say "not applicable" (`null`), never report
/// a failure ("BEYOND ... NaN N (NaNx)", `prop1_bound_held: false`); a law that keeps the bound
/// still reports it.
#[test]
fn prop1_is_not_applicable_to_laws_without_the_bound() {
    let tmp = tempfile::tempdir().unwrap();
    for (kind, applies) in [("hybrid-force", false), ("observer-force", false), ("admittance", true), ("paper", true)] {
        let p = tmp.path().join(format!("{kind}.toml"));
        std::fs::write(
            &p,
            format!(
                "duration = 1.0\n[plant]\nmodel = \"full\"\n[initial]\nq = [0.75, 1.0, 0.0, 0.0, 0.05]\n\
                 [contact]\nmodel = \"kelvin-voigt\"\nwall_x = 1.0\n[controller]\nkind = \"{kind}\"\n\
                 [reference]\nx = 0.75\ny = 1.0\nd_e = 0.05\nf_c = 1.0\n"
            ),
        )
        .unwrap();
        let out = tmp.path().join(kind);
        let o = aeroarm(&["run", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plots", "--no-view"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{kind}: {err}");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        if applies {
            assert!(err.contains("within Prop. 1 bound"), "{kind}: {err}");
            assert_eq!(s["prop1_bound_held"], true, "{kind}");
            assert!(s["prop1_force_bound"].as_f64().is_some_and(f64::is_finite), "{kind}");
        } else {
            assert!(err.contains("Prop. 1 bound not applicable"), "{kind}: {err}");
            assert!(!err.contains("BEYOND") && !err.contains("NaN"), "{kind}: {err}");
            assert!(s["prop1_bound_held"].is_null() && s["prop1_force_bound"].is_null(), "{kind}: {s}");
        }
    }
}

/// A shipped multirotor scenario with `edits` (pairs of text replaced) and its URDF given by an
/// absolute path (`urdf`: the file to use, default the shipped one), written into `dir`.
fn multirotor_variant(dir: &Path, name: &str, edits: &[(&str, &str)], urdf: Option<&Path>) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut text = std::fs::read_to_string(root.join("scenarios/multirotor").join(name)).unwrap();
    let shipped_urdf = root.join("models/hexacopter370_flying_arm_3.urdf");
    let urdf = urdf.unwrap_or(&shipped_urdf);
    text =
        text.replace("\"../../models/hexacopter370_flying_arm_3.urdf\"", &format!("{:?}", urdf.display().to_string()));
    for (from, to) in edits {
        assert!(text.contains(from), "{name} has `{from}`");
        text = text.replace(from, to);
    }
    let p = dir.join(format!("{}-{}", edits.len(), name));
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// `aeroarm check --json` of `path`: its exit status and `condition id -> holds`.
fn mr_check(path: &str) -> (Option<i32>, serde_json::Value) {
    let o = aeroarm(&["check", path, "--json"]);
    (o.status.code(), json_of(&o))
}

fn holds(j: &serde_json::Value, id: &str) -> Option<bool> {
    j["conditions"].as_array().unwrap().iter().find(|c| c["id"] == id).map(|c| c["holds"].as_bool().unwrap())
}

/// The multirotor's conditions (docs/multirotor.md, "aeroarm check"): each passes on a shipped
/// scenario and fails on a variant made to break it, and the report is the one report of
/// every family (conditions with value, bound, equation; verdict; exit status 1 on a failure).
#[test]
fn multirotor_conditions_each_pass_and_fail() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // the shipped ones pass every condition
    for name in ["hover_arm_sweep_ff.toml", "docking_wall.toml"] {
        let (code, j) = mr_check(&multirotor_variant(d, name, &[], None));
        assert_eq!(code, Some(0), "{name}: {j}");
        assert_eq!(j["family"], "multirotor");
        assert_eq!(j["outcome"]["kind"], "all_hold", "{name}");
    }
    let (_, j) = mr_check(&multirotor_variant(d, "docking_wall.toml", &[], None));
    for id in [
        "hover_thrust_max",
        "hover_thrust_min",
        "allocation_rank",
        "effort_initial",
        "effort_reference",
        "contact_step",
    ] {
        assert_eq!(holds(&j, id), Some(true), "{id}: {j}");
    }
    // the weight is the URDF's masses times g (read here from the file's <mass value=..>)
    let urdf_text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hexacopter370_flying_arm_3.urdf"),
    )
    .unwrap();
    let mass: f64 =
        urdf_text.split("<mass value=\"").skip(1).map(|s| s[..s.find('"').unwrap()].parse::<f64>().unwrap()).sum();
    let c = j["conditions"].as_array().unwrap().iter().find(|c| c["id"] == "hover_thrust_min").unwrap().clone();
    assert!(close(&c["limit"], mass * 9.81, 1e-9), "M g = {} vs {}", c["limit"], mass * 9.81);
    assert!(close(&c["value"], 0.0, 0.0) && close(&j["conditions"][0]["limit"], 60.0, 1e-12), "{j}");

    // each condition broken on its own
    let weak_urdf = d.join("weak.urdf");
    std::fs::write(&weak_urdf, urdf_text.replace("effort=\"1\"", "effort=\"0.2\"")).unwrap();
    let lag = |t: &str| format!("drag = 0.016\ntime_constant = {t}\n");
    let (lag_slow, lag_fast) = (lag("0.02"), lag("0.001"));
    /// scenario, its edits, its URDF, the condition that fails, those that still hold
    type Case<'a> = (&'a str, Vec<(&'a str, &'a str)>, Option<&'a Path>, &'a str, &'a [&'a str]);
    let cases: Vec<Case> = vec![
        (
            "hover_arm_sweep_ff.toml",
            vec![("thrust = [0.0, 10.0]", "thrust = [0.0, 5.0]")],
            None,
            "hover_thrust_max",
            &[],
        ),
        (
            "hover_arm_sweep_ff.toml",
            vec![("thrust = [0.0, 10.0]", "thrust = [5.0, 10.0]")],
            None,
            "hover_thrust_min",
            &[],
        ),
        ("hover_arm_sweep_ff.toml", vec![("spin = -1", "spin = 1")], None, "allocation_rank", &[]),
        // the arm hangs at the start (passes) and is lifted by the reference (fails)
        ("hover_arm_sweep_ff.toml", vec![], Some(&weak_urdf), "effort_reference", &["effort_initial"]),
        ("docking_wall.toml", vec![], Some(&weak_urdf), "effort_initial", &[]),
        ("hover_arm_sweep_ff.toml", vec![("drag = 0.016\n", &lag_fast)], None, "control_period_rotor_lag", &[]),
        ("docking_wall.toml", vec![("stiffness = 500.0", "stiffness = 1.0e7")], None, "contact_step", &[]),
    ];
    for (name, edits, urdf, fails, still_hold) in cases {
        let (code, j) = mr_check(&multirotor_variant(d, name, &edits, urdf));
        assert_eq!(code, Some(1), "{fails}: exit 1 on a failing condition: {j}");
        assert_eq!(holds(&j, fails), Some(false), "{fails}: {j}");
        assert!(j["failed"].as_array().unwrap().iter().any(|f| f == fails), "{fails}: {j}");
        for id in still_hold {
            assert_eq!(holds(&j, id), Some(true), "{id} holds in the {fails} case: {j}");
        }
    }
    // the rotor lag passes when the controller samples faster than the rotors respond
    let (code, j) = mr_check(&multirotor_variant(d, "hover_arm_sweep_ff.toml", &[("drag = 0.016\n", &lag_slow)], None));
    assert_eq!((code, holds(&j, "control_period_rotor_lag")), (Some(0), Some(true)), "{j}");
    // the text report: the table with its equations and the verdict
    let o = aeroarm(&["check", &multirotor_variant(d, "hover_arm_sweep_ff.toml", &[("spin = -1", "spin = 1")], None)]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("aeroarm check (multirotor): hover_arm_sweep_ff"), "{text}");
    assert!(text.contains("rank B(f_z, tau) >= 4") && text.contains("FAIL"), "{text}");
    assert!(text.contains("verdict: 1 of 7 conditions fail: allocation_rank."), "{text}");
}

/// The multirotor's conditions follow `controller.kind` (docs/multirotor.md, "aeroarm check"):
/// open loop gets only its input's range (no hover, allocation, gravity or gain condition), the
/// geometric laws their joint PD's sampling, the interaction laws their arm law's damping and
/// their own gains' conditions, `reference.d_e` its reachability; each of the kind's own
/// conditions fails on a variant made to break it.
#[test]
fn multirotor_conditions_follow_the_controller_kind() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let ids = |j: &serde_json::Value| -> Vec<String> {
        j["conditions"].as_array().unwrap().iter().map(|c| c["id"].as_str().unwrap().to_string()).collect()
    };
    let feedback = [
        "hover_thrust_max",
        "hover_thrust_min",
        "allocation_rank",
        "effort_initial",
        "effort_reference",
        "attitude_sampling",
    ];
    // open loop: only its input's range
    let (code, j) = mr_check(&multirotor_variant(d, "tumbling_open_loop.toml", &[], None));
    assert_eq!((code, ids(&j)), (Some(0), vec!["input_range".to_string()]), "{j}");
    let too_much = [("input = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0,", "input = [20.0, 0.0, 0.0, 0.0, 0.0, 0.0,")];
    let (code, j) = mr_check(&multirotor_variant(d, "tumbling_open_loop.toml", &too_much, None));
    assert_eq!((code, holds(&j, "input_range")), (Some(1), Some(false)), "{j}");
    // the geometric laws: the feedback conditions and the joint PD's sampling
    let (code, j) = mr_check(&multirotor_variant(d, "hover_arm_sweep_ff.toml", &[], None));
    let got = ids(&j);
    assert_eq!(code, Some(0), "{j}");
    for id in feedback.iter().chain(&["joint_pd_sampling"]) {
        assert!(got.iter().any(|g| g == id), "{id}: {got:?}");
    }
    for id in ["input_range", "arm_damping_sampling", "observer_sampling", "admittance_sampling", "reach_reachable"] {
        assert!(!got.iter().any(|g| g == id), "{id}: {got:?}");
    }
    let stiff = [("rate = 500.0\n", "rate = 500.0\nkd_joint = 2000.0\n")];
    let (code, j) = mr_check(&multirotor_variant(d, "hover_arm_sweep_ff.toml", &stiff, None));
    assert_eq!((code, holds(&j, "joint_pd_sampling")), (Some(1), Some(false)), "{j}");
    let slow = [("rate = 500.0\n", "rate = 20.0\n")];
    let (code, j) = mr_check(&multirotor_variant(d, "hover_arm_sweep_ff.toml", &slow, None));
    assert_eq!((code, holds(&j, "attitude_sampling")), (Some(1), Some(false)), "{j}");
    // the interaction laws: the arm law's damping, and each law's own
    let law = |kind: &str, table: &str| {
        let edits = [
            ("kind = \"hybrid-force\"", format!("kind = \"{kind}\"")),
            ("# feed_forward = true (default): the base law is geometric-ff\n", table.to_string()),
        ];
        let edits: Vec<(&str, &str)> = edits.iter().map(|(a, b)| (*a, b.as_str())).collect();
        mr_check(&multirotor_variant(d, "force_push.toml", &edits, None))
    };
    let cases = [
        ("hybrid-force", "[controller.hybrid]\ndamping = 100.0\n", "arm_damping_sampling", None),
        ("impedance", "[controller.impedance]\ndamping = 100.0\n", "arm_damping_sampling", None),
        ("energy-tank", "[controller.energy_tank]\ndamping = 100.0\n", "arm_damping_sampling", None),
        ("paper-integral", "kd_joint = 4000.0\n", "arm_damping_sampling", None),
        (
            "observer-force",
            "[controller.observer]\nbandwidth = 1500.0\n",
            "observer_sampling",
            Some("observer_sampling"),
        ),
        ("admittance", "[controller.admittance]\nmass = 0.001\n", "admittance_sampling", Some("admittance_sampling")),
    ];
    for (kind, breaks, fails, own) in cases {
        let (code, j) = law(kind, "");
        let got = ids(&j);
        assert_eq!(code, Some(0), "{kind}: {j}");
        for id in feedback.iter().chain(&["arm_damping_sampling", "contact_step"]).chain(own.as_slice()) {
            assert!(got.iter().any(|g| g == id), "{kind}: {id}: {got:?}");
        }
        assert!(!got.iter().any(|g| g == "joint_pd_sampling" || g == "input_range"), "{kind}: {got:?}");
        let (code, j) = law(kind, breaks);
        assert_eq!((code, holds(&j, fails)), (Some(1), Some(false)), "{kind}: {breaks}: {j}");
    }
    // the reach set point: reachable within 1 mm, or not
    let reach = |d_e: &str| {
        let f = "f_c = [[0.0, 0.0], [1.0, 0.0], [2.0, 2.0]]";
        let edits = [(f, format!("{f}\nd_e = {d_e}"))];
        let edits: Vec<(&str, &str)> = edits.iter().map(|(a, b)| (*a, b.as_str())).collect();
        mr_check(&multirotor_variant(d, "force_push.toml", &edits, None))
    };
    let (code, j) = reach("0.2");
    assert_eq!((code, holds(&j, "reach_reachable")), (Some(0), Some(true)), "{j}");
    let (code, j) = reach("0.5");
    assert_eq!((code, holds(&j, "reach_reachable")), (Some(1), Some(false)), "{j}");
}
