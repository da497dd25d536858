//! The plane inside (issue 15, "What it must show"): every shipped planar full-model scenario
//! whose controller has a 3-D law, converted with `aeroarm convert --to-3d` and run, reproduces
//! the planar `trajectory.csv` under the contract's map (planar x, y, theta, d_m, d_e = 3-D x, z,
//! -pitch, d_m, d_e; F = F_x; f_c, x_e, y_e = z_e ...) to 1e-9 on every mapped column, and its
//! out-of-plane columns are exactly 0. The scenarios that do not convert (the reduced model) are
//! refused with an error naming the model.
//!
//! Both runs go through the binary, so this is the whole chain: planar loader and runner, the
//! converter, the 3-D loader, plant, controller, runner, realism models and CSV writer.
//!
//! Two scenarios need a word ([`SENSITIVE`], [`tolerance`]): `table2_printed`, an unstable loop by
//! design, is compared to 1e-9 for its first 0.06 s and in its statistics; the one-hour soak (an
//! ignored test) to 1e-8, the contact release being located to `1e-13 t` s. The planar `f_t`
//! column reports a viscous term out of contact where no friction acts; there the 3-D column
//! must be 0.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod common;
use common::aeroarm;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A trajectory.csv by column name.
struct Csv {
    cols: BTreeMap<String, Vec<f64>>,
}

fn read_csv(path: &Path) -> Csv {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let mut cols: BTreeMap<String, Vec<f64>> = names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for l in lines {
        for (n, v) in names.iter().zip(l.split(',')) {
            cols.get_mut(n).unwrap().push(v.parse().unwrap());
        }
    }
    Csv { cols }
}

/// Planar column -> (3-D column, sign): the contract's map on every column the planar file has.
const MAP: [(&str, &str, f64); 45] = [
    ("t", "t", 1.0),
    ("x", "x", 1.0),
    ("y", "z", 1.0),
    ("theta", "pitch", -1.0),
    ("d_m", "d_m", 1.0),
    ("d_e", "d_e", 1.0),
    ("x_dot", "x_dot", 1.0),
    ("y_dot", "z_dot", 1.0),
    ("theta_dot", "pitch_dot", -1.0),
    ("d_m_dot", "d_m_dot", 1.0),
    ("d_e_dot", "d_e_dot", 1.0),
    ("x_ref", "x_ref", 1.0),
    ("y_ref", "z_ref", 1.0),
    ("d_m_ref", "d_m_ref", 1.0),
    ("d_e_ref", "d_e_ref", 1.0),
    ("theta_c", "pitch_c", -1.0),
    ("T", "T", 1.0),
    ("F", "F_x", 1.0),
    ("f_m", "f_m", 1.0),
    ("f_e", "f_e", 1.0),
    ("f_c", "f_c", 1.0),
    ("x_e", "x_e", 1.0),
    ("y_e", "z_e", 1.0),
    ("penetration", "penetration", 1.0),
    ("penetration_rate", "penetration_rate", 1.0),
    ("contact", "contact", 1.0),
    ("T_cmd", "T_cmd", 1.0),
    ("F_cmd", "F_x_cmd", 1.0),
    ("f_m_cmd", "f_m_cmd", 1.0),
    ("f_e_cmd", "f_e_cmd", 1.0),
    ("v_c_x", "v_c_x", 1.0),
    ("v_c_y", "v_c_z", 1.0),
    ("f_t", "f_t_z", 1.0),
    ("f_uav_x", "f_uav_x", 1.0),
    ("f_uav_y", "f_uav_z", 1.0),
    ("f_eff_x", "f_eff_x", 1.0),
    ("f_eff_y", "f_eff_z", 1.0),
    ("x_meas", "x_meas", 1.0),
    ("y_meas", "z_meas", 1.0),
    ("theta_meas", "pitch_meas", -1.0),
    ("d_m_meas", "d_m_meas", 1.0),
    ("d_e_meas", "d_e_meas", 1.0),
    ("f_c_ref", "f_c_ref", 1.0),
    ("f_c_meas", "f_c_meas", 1.0),
    ("wall_x", "wall_point_x", 1.0),
];

/// 3-D columns that are exactly 0 in the plane (NaN where the planar counterpart is NaN: the
/// attitude reference of open loop, the wall without a wall).
const OUT_OF_PLANE: [&str; 32] = [
    "y",
    "roll",
    "yaw",
    "d_l",
    "y_dot",
    "roll_dot",
    "yaw_dot",
    "d_l_dot",
    "omega_x",
    "omega_z",
    "y_ref",
    "yaw_ref",
    "d_l_ref",
    "F_y",
    "tau_z",
    "f_l",
    "y_e",
    "F_y_cmd",
    "tau_z_cmd",
    "f_l_cmd",
    "v_c_y",
    "f_t_x",
    "f_t_y",
    "f_uav_y",
    "f_eff_y",
    "y_meas",
    "roll_meas",
    "yaw_meas",
    "d_l_meas",
    "qx",
    "qz",
    "wall_point_y",
];

/// The worst relative difference `|a - b| / max(1, |a|)` over the mapped columns, and where.
#[derive(Debug, Default)]
struct Worst {
    diff: f64,
    at: String,
}

/// Scenarios whose closed loop is unstable by design, with how long their round-off stays small:
/// `table2_printed` is Table II's gains as printed, whose sampled attitude loop is unstable at
/// 1 kHz (its file says so; the flap is held at a limit 92 % of the time). There the last-digit
/// differences of any two implementations (here: theta integrated as an angle, pitch as a
/// quaternion, 6e-19 rad at t = 0.025 s) grow tenfold every 12 ms, past 1e-9 in the commanded flap force (gain k_P k_D = 270 N m s) at t = 0.09 s. It
/// is compared to 1e-9 up to the horizon, exactly 0 out of the plane over the whole run, and
/// alike in its statistics (status, flap saturation fraction within 0.005).
const SENSITIVE: [(&str, f64); 1] = [("scenarios_table2_printed", 0.06)];

/// The tolerance of the mapped columns: 1e-9, and 1e-8 for the one-hour soak. There the
/// integrators locate a contact release to `1e-13 t` s (`root_tol` in crates/sim/src/integrate.rs:
/// 1e-10 s at t = 1000 s), each model within that tolerance of the true instant, and the flap
/// command (k_P k_D / c = 140 N s per rad/s of pitch rate) at a row within a step of a release
/// shows the difference: up to 4e-9 relative at t = 964.8 s, a single row, gone at the next one
/// (no drift: 1e-12 elsewhere through the hour).
fn tolerance(name: &str) -> f64 {
    if name == "scenarios_soak_docking_cycles" {
        1e-8
    } else {
        1e-9
    }
}

/// Compare the planar and the 3-D files of one scenario; returns the worst mapped difference.
fn compare(name: &str, planar: &Csv, spatial: &Csv) -> Worst {
    let horizon = SENSITIVE.iter().find(|(n, _)| *n == name).map_or(f64::INFINITY, |(_, h)| *h);
    let tol = tolerance(name);
    let n = planar.cols["t"].len();
    assert_eq!(spatial.cols["t"].len(), n, "{name}: {n} planar rows, {} 3-D rows", spatial.cols["t"].len());
    let mut worst = Worst::default();
    for (p, s, sign) in MAP {
        let Some(a) = planar.cols.get(p) else { continue };
        let b = spatial.cols.get(s).unwrap_or_else(|| panic!("{name}: the 3-D file has no column `{s}`"));
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            if planar.cols["t"][i] > horizon {
                break;
            }
            let y = sign * y;
            if x.is_nan() || y.is_nan() {
                assert!(x.is_nan() && y.is_nan(), "{name}: row {i}: planar {p} = {x}, 3-D {s} = {y}");
                continue;
            }
            if p == "f_t" && planar.cols["contact"][i] == 0.0 {
                // the planar column reports the viscous term -mu_v y_e_dot out of contact too,
                // where no friction acts (the planar derivative applies it in contact only); the
                // 3-D column is the friction that acts: 0 out of contact
                assert_eq!(y, 0.0, "{name}: row {i}: friction out of contact");
                continue;
            }
            let d = (x - y).abs() / x.abs().max(1.0);
            let t = planar.cols["t"][i];
            assert!(d <= tol, "{name}: row {i} (t = {t}): planar {p} = {x}, 3-D {sign}*{s} = {y}");
            if d > worst.diff {
                worst = Worst { diff: d, at: format!("{name}: {p} at t = {}", planar.cols["t"][i]) };
            }
        }
    }
    let theta_c_nan = planar.cols["theta_c"].iter().all(|v| v.is_nan());
    let no_wall = planar.cols["wall_x"].iter().all(|v| v.is_nan());
    for c in OUT_OF_PLANE.iter().chain(&["roll_c", "yaw_c", "wall_point_z", "wall_normal_y", "wall_normal_z"]) {
        let col = spatial.cols.get(*c).unwrap_or_else(|| panic!("{name}: no 3-D column `{c}`"));
        let nan_ok = (theta_c_nan && c.ends_with("_c")) || (no_wall && c.starts_with("wall_"));
        for (i, v) in col.iter().enumerate() {
            assert!(*v == 0.0 || (nan_ok && v.is_nan()), "{name}: row {i}: out-of-plane {c} = {v}, not 0");
        }
    }
    // the attitude quaternion stays in the plane: [cos(pitch/2), 0, sin(pitch/2), 0]
    for (i, (w, y)) in spatial.cols["qw"].iter().zip(&spatial.cols["qy"]).enumerate() {
        let pitch = spatial.cols["pitch"][i];
        assert!((w - (pitch / 2.0).cos()).abs() < 1e-12 && (y - (pitch / 2.0).sin()).abs() < 1e-12, "{name}: row {i}");
    }
    worst
}

/// What the planar file says its model and controller kind are.
fn model_and_kind(text: &str) -> (String, String) {
    let t: toml::Table = text.parse().unwrap();
    let get = |section: &str, key: &str, default: &str| {
        t.get(section).and_then(|s| s.get(key)).and_then(|v| v.as_str()).unwrap_or(default).to_string()
    };
    (get("plant", "model", "full"), get("controller", "kind", "paper"))
}

/// Every kind converts: the interaction laws run on the 3-D plant over the wall's contact frame.
const CONVERTIBLE: [&str; 9] = [
    "paper",
    "vtol-baseline",
    "open-loop",
    "paper-integral",
    "impedance",
    "energy-tank",
    "admittance",
    "hybrid-force",
    "observer-force",
];

/// Convert and run both; the worst difference. `dir` holds the files.
fn run_both(planar: &Path, dir: &Path, label: &str) -> Worst {
    let s = |p: &Path| p.display().to_string();
    let converted = dir.join(format!("{label}_3d.toml"));
    let o = aeroarm(&["convert", &s(planar), "--to-3d", "--out", &s(&converted)]);
    assert!(o.status.success(), "{label}: convert: {}", String::from_utf8_lossy(&o.stderr));
    let (pd, sd) = (dir.join(format!("{label}_planar")), dir.join(format!("{label}_3d")));
    let (mut status, mut fractions) = (Vec::new(), Vec::new());
    for (src, out) in [(planar.to_path_buf(), &pd), (converted, &sd)] {
        let o = aeroarm(&["run", &s(&src), "--out", &s(out), "--quiet", "--no-plots", "--no-view"]);
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap_or_else(|e| {
                panic!("{label}: {}: no summary ({e}): {}", s(&src), String::from_utf8_lossy(&o.stderr))
            }))
            .unwrap();
        let f_sat = if summary["spatial"].is_object() {
            &summary["spatial"]["saturation_fraction"]["F_x"]
        } else {
            &summary["saturation_fraction"]["F"]
        };
        fractions.push(f_sat.as_f64().unwrap());
        status.push((o.status.code(), summary["status"].clone(), summary["t_end"].clone()));
    }
    assert!((fractions[0] - fractions[1]).abs() <= 0.005, "{label}: flap saturation {fractions:?}");
    assert_eq!(status[0], status[1], "{label}: planar and 3-D runs end alike (exit code, status, t_end)");
    compare(label, &read_csv(&pd.join("trajectory.csv")), &read_csv(&sd.join("trajectory.csv")))
}

fn shipped() -> Vec<PathBuf> {
    let mut v = Vec::new();
    for d in ["scenarios", "scenarios/tasks"] {
        for e in std::fs::read_dir(root().join(d)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                v.push(p);
            }
        }
    }
    v.sort();
    v
}

/// The soak (one simulated hour) runs in its own test, `#[ignore]`d by default (about 50 s), to
/// [`tolerance`]'s 1e-8.
const SOAK: &str = "soak_docking_cycles.toml";

fn every_shipped_scenario(soak: bool) {
    let tmp = tempfile::tempdir().unwrap();
    let (mut covered, mut refused, mut worst) = (Vec::new(), Vec::new(), Worst::default());
    for p in shipped() {
        let file = p.file_name().unwrap().to_string_lossy().into_owned();
        if (file == SOAK) != soak {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let (model, kind) = model_and_kind(&text);
        if model == "full-3d" || model == "multirotor" {
            // the 3-D bench's tasks (scenarios/tasks/*_3d.toml) are 3-D already, the multirotor
            // bench's (*_mr.toml) another family
            continue;
        }
        let label = format!(
            "{}_{}",
            p.parent().unwrap().file_name().unwrap().to_string_lossy(),
            p.file_stem().unwrap().to_string_lossy()
        );
        if model == "reduced" || !CONVERTIBLE.contains(&kind.as_str()) {
            let o = aeroarm(&["convert", &p.display().to_string(), "--to-3d"]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{label}: refused with exit 2: {err}");
            assert!(o.stdout.is_empty(), "{label}: nothing written on a refusal");
            if model == "reduced" {
                assert!(err.contains("plant.model = \"reduced\""), "{label}: names the model: {err}");
            } else {
                assert!(err.contains(&format!("controller.kind = \"{kind}\"")), "{label}: names the kind: {err}");
                assert!(
                    err.contains("paper, vtol-baseline, open-loop, paper-integral"),
                    "{label}: lists what converts: {err}"
                );
            }
            refused.push(label);
            continue;
        }
        let w = run_both(&p, tmp.path(), &label);
        if SENSITIVE.iter().any(|(n, _)| *n == label) {
            println!("{label} (compared up to its horizon): worst relative difference {:e} ({})", w.diff, w.at);
        } else if w.diff >= worst.diff {
            worst = w;
        }
        covered.push(label);
    }
    println!("plane inside: {} scenarios covered: {}", covered.len(), covered.join(", "));
    println!("refused (no 3-D counterpart): {}: {}", refused.len(), refused.join(", "));
    println!("worst relative difference over whole runs {:e} ({})", worst.diff, worst.at);
    if soak {
        assert_eq!(covered.len(), 1);
    } else {
        // scenarios/ and scenarios/tasks/ hold 22 planar files: the soak (its own test), 19 that
        // convert (paper, vtol-baseline and the 6 interaction laws) and 2 reduced-model scenarios
        assert_eq!(covered.len(), 19, "the shipped full-model scenarios: {covered:?}");
        assert_eq!(refused.len(), 2, "the reduced model: {refused:?}");
    }
}

#[test]
fn every_shipped_planar_scenario_is_inside_its_3d_conversion() {
    every_shipped_scenario(false);
}

#[test]
#[ignore = "one simulated hour twice (about 50 s); run with --ignored"]
fn the_soak_scenario_is_inside_its_3d_conversion() {
    every_shipped_scenario(true);
}

/// Every realism model at once on a planar docking (sensor noise on every state and bias,
/// delay, force sensor, actuator lag and rate limits, wind, Dryden gusts, a push, friction, a
/// moving wall): the converted scenario draws the very same random numbers. The attitude gains
/// are softened (k_P = 15, k_D = 0.4): with the shipped k_P = 80 a two-sample measurement delay
/// makes the flap chatter between its limits (40 % of the samples saturated), a loop so sensitive
/// that round-off differences of 1e-16 grow to newtons in either model; at these gains the delayed
/// loop is well damped and the two runs agree to 1e-11.
#[test]
fn every_realism_model_draws_the_planar_numbers_in_the_plane() {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(root().join("scenarios/docking_windy_friction.toml")).unwrap();
    let base: String = base
        .lines()
        .filter(|l| !l.starts_with("duration"))
        .map(|l| match l {
            "kp = 80.0" => "kp = 15.0",
            "kd = 0.35" => "kd = 0.4",
            l => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    let text = format!(
        "duration = 40.0\n{base}\n\
         [sensors]\nseed = 3\ndelay = 2\n\
         [sensors.noise]\nx = 0.002\ny = 0.002\ntheta = 0.003\nd_m = 0.001\nd_e = 0.001\n\
         x_dot = 0.01\ny_dot = 0.01\ntheta_dot = 0.02\nd_m_dot = 0.005\nd_e_dot = 0.005\n\
         [sensors.bias]\nx = 0.001\ntheta = 0.002\ntheta_dot = -0.001\nd_e = 0.0005\n\
         [sensors.force]\nnoise = 0.05\nbias = 0.02\nbandwidth = 50.0\n"
    )
    .replace("[actuators]\n", "[actuators]\ntime_constant = { thrust = 0.02, flap = 0.01, f_m = 0.005, f_e = 0.005 }\nrate_limit = { thrust = 200.0, flap = 100.0 }\n")
    .replace("wall_x = 1.1", "wall_x = [[36.0, 1.1], [37.0, 1.12]]");
    let p = tmp.path().join("realism.toml");
    std::fs::write(&p, text).unwrap();
    let w = run_both(&p, tmp.path(), "realism");
    println!("every realism model: worst relative difference {:e} ({})", w.diff, w.at);
}
