//! The live page's entry points on the host: the same numbers as the runner, overrides that take
//! effect, and bad input answered with a status and a message naming the key (never a panic).

use aeroarm_sim::runner::{run, MemoryRecorder};
use aeroarm_sim::scenario::Scenario;
use aeroarm_wasm::{
    alloc_bytes, free_bytes, merge_scenario, row_values, rows_len, rows_ptr, run_live, simulate, text_len, text_ptr,
    Status, COLUMNS, DOCKING_TOML,
};

const SHORT: &str = "duration = 1.5\n[sim]\noutput_rate = 50.0\n";

#[test]
fn live_rows_are_the_runner_rows_of_the_merged_scenario() {
    let live = run_live("", SHORT);
    assert_eq!(live.status, Status::Ok as u32, "{}", live.message);
    // the merged text is a scenario the CLI accepts, and running it gives the same rows exactly
    let scn = Scenario::parse(&live.scenario, "merged", "live").unwrap();
    assert_eq!(scn.duration, 1.5);
    assert_eq!(scn.sim.output_rate, 50.0);
    let mut rec = MemoryRecorder::default();
    run(&scn, &mut rec, &mut |_| {}).unwrap();
    assert_eq!(rec.rows.len(), 76, "rows at t = 0, 0.02, ..., 1.5");
    assert_eq!(live.rows.len(), rec.rows.len() * COLUMNS.len());
    for (chunk, row) in live.rows.chunks(COLUMNS.len()).zip(&rec.rows) {
        assert_eq!(chunk, row_values(row).as_slice());
    }
    // the docking scenario's other keys survive the merge
    let docking = Scenario::parse(DOCKING_TOML, "docking", "docking").unwrap();
    assert_eq!(scn.plant.wall.x, docking.plant.wall.x);
    assert_eq!(scn.gains.kp, docking.gains.kp);
    let meta: serde_json::Value = serde_json::from_str(&live.meta).unwrap();
    assert_eq!(meta["status"], "ok");
    assert_eq!(meta["rows"], 76);
    assert_eq!(meta["geometry"]["wall_x"], 1.1);
    assert_eq!(meta["geometry"]["r"], 0.15);
    assert_eq!(meta["actuators"]["thrust"], serde_json::json!([0.0, 30.0]));
    assert_eq!(meta["columns"].as_array().unwrap().len(), COLUMNS.len());
    // the live page's controls start from the base scenario's values
    assert_eq!(meta["values"]["controller"]["kp"], docking.gains.kp);
    assert_eq!(meta["values"]["contact"]["stiffness"], 1000.0);
    assert_eq!(meta["values"]["duration"], 1.5);
}

#[test]
fn columns_hold_what_their_names_say() {
    let live = run_live("", SHORT);
    let col = |name: &str| COLUMNS.iter().position(|c| *c == name).unwrap();
    let n = COLUMNS.len();
    let first = &live.rows[..n];
    // docking starts at q = [0, 1, 0, 0, 0.05], x* = 0 before t = 2 s, d_e* = 0.05
    assert_eq!(first[col("t")], 0.0);
    assert_eq!(first[col("x")], 0.0);
    assert_eq!(first[col("y")], 1.0);
    assert_eq!(first[col("d_e")], 0.05);
    assert_eq!(first[col("x_ref")], 0.0);
    assert_eq!(first[col("d_e_ref")], 0.05);
    // x_e = x + (r + d_e) cos(theta) - (d_m - h) sin(theta) on every row
    for r in live.rows.chunks(n) {
        let (th, dm, de) = (r[col("theta")], r[col("d_m")], r[col("d_e")]);
        let xe = r[col("x")] + (0.15 + de) * th.cos() - dm * th.sin();
        assert!((xe - r[col("x_e")]).abs() < 1e-12);
        assert_eq!(r[col("f_c")], 0.0, "the wall at 1.1 m is out of reach early on");
    }
    // hover thrust: about (M + m_m + m_e) g
    let t_hover = live.rows[live.rows.len() - n + col("T")];
    assert!((t_hover - 1.91 * 9.81).abs() < 0.5, "T = {t_hover}");
}

#[test]
fn overrides_take_effect() {
    let base = run_live("", SHORT);
    let changed = run_live("", &format!("{SHORT}[controller]\nkp = 20.0\nkind = \"vtol-baseline\"\n"));
    assert_eq!(changed.status, Status::Ok as u32, "{}", changed.message);
    let scn = Scenario::parse(&changed.scenario, "merged", "live").unwrap();
    assert_eq!(scn.gains.kp, 20.0);
    assert_eq!(scn.controller_kind.as_str(), "vtol-baseline");
    // epsilon, not overridden, keeps the docking value
    assert_eq!(scn.gains.epsilon, 0.3);
    assert_ne!(base.rows, changed.rows);
}

#[test]
fn merge_replaces_values_and_merges_tables() {
    let m = merge_scenario("duration = 1.0\n[a]\nx = 1\ny = 2\n", "[a]\ny = 3\nz = 4\n[b]\nw = 5\n").unwrap();
    let t: toml::Table = m.parse().unwrap();
    assert_eq!(t["duration"].as_float(), Some(1.0));
    assert_eq!(t["a"]["x"].as_integer(), Some(1));
    assert_eq!(t["a"]["y"].as_integer(), Some(3));
    assert_eq!(t["a"]["z"].as_integer(), Some(4));
    assert_eq!(t["b"]["w"].as_integer(), Some(5));
}

#[test]
fn bad_input_is_a_status_and_a_message_naming_the_key() {
    let r = run_live("", "[controller]\nepsilon = -1.0\n");
    assert_eq!(r.status, Status::BadInput as u32);
    assert!(r.message.contains("controller.epsilon"), "{}", r.message);
    assert!(r.rows.is_empty());
    let r = run_live("", "[controller]\nepsilonn = 1.0\n");
    assert_eq!(r.status, Status::BadInput as u32);
    assert!(r.message.contains("epsilonn"), "{}", r.message);
    let r = run_live("", "[controller\n");
    assert_eq!(r.status, Status::BadInput as u32);
    assert!(r.message.starts_with("overrides:"), "{}", r.message);
    let r = run_live("duration = ", "");
    assert_eq!(r.status, Status::BadInput as u32);
    assert!(r.message.starts_with("base scenario:"), "{}", r.message);
}

#[test]
fn a_failed_run_keeps_the_rows_up_to_the_failure() {
    // theta_dot = 1e200: its square overflows and the state becomes non-finite at once
    let r = run_live("", "duration = 1.0\n[initial]\nq_dot = [0.0, 0.0, 1e200, 0.0, 0.0]\n");
    assert_eq!(r.status, Status::SimulationFailed as u32);
    assert!(!r.message.is_empty());
    assert_eq!(r.rows.len(), COLUMNS.len(), "only the row at t = 0");
    let meta: serde_json::Value = serde_json::from_str(&r.meta).unwrap();
    assert_eq!(meta["status"], "failed");
    assert_eq!(meta["error"], serde_json::Value::String(r.message.clone()));
}

fn text(kind: u32) -> String {
    let bytes = unsafe { std::slice::from_raw_parts(text_ptr(kind), text_len(kind)) };
    String::from_utf8(bytes.to_vec()).unwrap()
}

#[test]
fn the_extern_c_interface_round_trips() {
    // one test drives the global state, so the calls cannot interleave with another test's
    let over = SHORT.as_bytes();
    let p = alloc_bytes(over.len());
    unsafe { std::ptr::copy_nonoverlapping(over.as_ptr(), p, over.len()) };
    let status = unsafe { simulate(std::ptr::null(), 0, p, over.len()) };
    unsafe { free_bytes(p, over.len()) };
    assert_eq!(status, 0, "{}", text(0));
    let rows = unsafe { std::slice::from_raw_parts(rows_ptr(), rows_len()) };
    assert_eq!(rows, run_live("", SHORT).rows.as_slice());
    assert_eq!(text(0), "");
    assert!(text(1).contains("\"columns\""));
    assert!(text(2).contains("duration = 1.5"));
    assert_eq!(text(3), DOCKING_TOML);

    let bad = b"[sim]\nstep = 0.0\n";
    let p = alloc_bytes(bad.len());
    unsafe { std::ptr::copy_nonoverlapping(bad.as_ptr(), p, bad.len()) };
    let status = unsafe { simulate(std::ptr::null(), 0, p, bad.len()) };
    unsafe { free_bytes(p, bad.len()) };
    assert_eq!(status, 2);
    assert!(text(0).contains("sim.step"), "{}", text(0));
    assert_eq!(rows_len(), 0);
    // invalid UTF-8 is bad input too
    let junk = [0xffu8, 0xfe];
    let status = unsafe { simulate(std::ptr::null(), 0, junk.as_ptr(), junk.len()) };
    assert_eq!(status, 2);
    assert!(text(0).contains("UTF-8"));
}

/// The f_c arrow's length per newton in the scene (the `f_c` arrow tip's gain) and its legend.
fn contact_arrow(meta: &str) -> (f64, String) {
    let meta: serde_json::Value = serde_json::from_str(meta).unwrap();
    let scene = &meta["scene"];
    let tip = scene["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|it| it["k"] == "arrow")
        .map(|it| &it["b"])
        .find(|b| b[3] == "f_c")
        .unwrap_or_else(|| panic!("no f_c arrow in {}", scene["items"]));
    let legend = scene["legend"].as_array().unwrap().iter().map(|e| e[1].as_str().unwrap().to_string());
    (tip[4].as_f64().unwrap(), legend.filter(|l| l.contains("f_c")).collect::<Vec<_>>().join("; "))
}

#[test]
fn the_contact_arrow_has_one_scale_from_the_arm_force_limit_whatever_the_run() {
    // no contact in 1.5 s; with the wall at 0.205 m the pad (x_e = 0.2 m) touches it at once
    let free = run_live("", SHORT);
    let pushed = run_live("", &format!("{SHORT}[contact]\nwall_x = 0.205\n"));
    for r in [&free, &pushed] {
        assert_eq!(r.status, Status::Ok as u32, "{}", r.message);
    }
    let max_fc = |r: &aeroarm_wasm::LiveResult| {
        r.rows.chunks(COLUMNS.len()).map(|c| c[COLUMNS.iter().position(|n| *n == "f_c").unwrap()]).fold(0.0, f64::max)
    };
    assert_eq!(max_fc(&free), 0.0);
    assert!(max_fc(&pushed) > 0.1, "max f_c {}", max_fc(&pushed));
    // docking's f_e = [-7, 7] N: 1 m of arrow = 7 N, the legend says 0.25 m = 1.75 N, in both runs
    for r in [&free, &pushed] {
        let (gain, legend) = contact_arrow(&r.meta);
        assert!((gain + 1.0 / 7.0).abs() < 1e-5, "f_c arrow {gain} m/N");
        assert_eq!(legend, "contact force f_c (0.25 m = 1.75 N)");
    }
    // the scale follows the actuator limit, not the run
    let strong = run_live("", &format!("{SHORT}[actuators]\nf_e = [-10.0, 12.0]\n"));
    assert_eq!(strong.status, Status::Ok as u32, "{}", strong.message);
    let (gain, legend) = contact_arrow(&strong.meta);
    assert!((gain + 1.0 / 12.0).abs() < 1e-5, "f_c arrow {gain} m/N");
    assert_eq!(legend, "contact force f_c (0.25 m = 3.00 N)");
}

/// The 3-D page's base with a short run (the flight only, 12 s, rows at 20 Hz) and a wall close
/// enough to be reached by then.
const SHORT3: &str =
    "duration = 12.0\n[sim]\noutput_rate = 20.0\n[reference]\nx = [[0.0, 0.0], [1.0, 0.0], [8.0, 0.9]]\n";

fn meta_of(live: &aeroarm_wasm::LiveResult) -> serde_json::Value {
    serde_json::from_str(&live.meta).unwrap()
}

#[test]
fn a_3d_live_run_is_the_3d_runner_run_of_the_merged_scenario() {
    use aeroarm_sim::spatial::{run3, MemoryRecorder3, Scenario3};
    let live = run_live(aeroarm_wasm::DOCKING_3D_TOML, SHORT3);
    assert_eq!(live.status, Status::Ok as u32, "{}", live.message);
    let scn = Scenario3::parse(&live.scenario, "merged", "live").unwrap();
    let mut rec = MemoryRecorder3::default();
    run3(&scn, &mut rec, &mut |_| {}).unwrap();
    let cols = aeroarm_wasm::spatial::columns();
    assert_eq!(rec.rows.len(), 241, "rows at t = 0, 0.05, ..., 12");
    assert_eq!(live.rows.len(), rec.rows.len() * cols.len());
    for (chunk, row) in live.rows.chunks(cols.len()).zip(&rec.rows) {
        let want: Vec<f64> = cols.iter().map(|c| c.get(row)).collect();
        assert_eq!(chunk, want.as_slice());
    }
    let meta = meta_of(&live);
    assert_eq!(meta["kind"], "3d");
    let names: Vec<&str> = meta["columns"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(names, cols.iter().map(|c| c.name()).collect::<Vec<_>>());
    for n in ["t", "x", "y", "z", "roll", "pitch", "yaw", "d_m", "d_l", "d_e", "x_e", "y_e", "z_e", "f_c", "contact"] {
        assert!(names.contains(&n), "{n}");
    }
    // the page draws the same display list as a 3-D view.html, and reaches the wall by 12 s
    assert!(meta["scene"]["items"].as_array().is_some_and(|a| !a.is_empty()), "{}", meta["scene"]);
    assert_eq!(meta["wall"]["normal"], serde_json::json!([-1.0, 0.0, 0.0]));
    assert_eq!(meta["actuators"]["f_l"], serde_json::json!([-7.0, 7.0]));
    assert!(meta["metrics"]["time_in_contact"].as_f64().unwrap() > 1.0, "{}", meta["metrics"]);
    // the controls start from docking_3d.toml's values; its vertical wall x = 1.1 m is 1.1 m
    // from the point above the start, yaw 0, inclination 0
    let v = &meta["values"];
    assert_eq!(v["controller"]["kp"], 80.0);
    assert_eq!(v["controller"]["epsilon"], 0.3);
    assert_eq!(v["contact"]["stiffness"], 1000.0);
    assert_eq!(v["wall_pose"]["origin"], serde_json::json!([0.0, 0.0, 1.0]));
    assert_eq!((v["wall_pose"]["yaw"].as_f64(), v["wall_pose"]["inclination"].as_f64()), (Some(0.0), Some(0.0)));
    assert!((v["wall_pose"]["distance"].as_f64().unwrap() - 1.1).abs() < 1e-15);
}

/// The plane of a pose as the page writes it (web/live.js): the normal from yaw and inclination,
/// the point `distance` from `origin` against it.
fn pose_overrides(yaw: f64, inclination: f64, distance: f64, origin: [f64; 3]) -> (String, [f64; 3], [f64; 3]) {
    let (sy, cy) = yaw.sin_cos();
    let (si, ci) = inclination.sin_cos();
    let n = [-ci * cy, -ci * sy, si];
    let p = [origin[0] - distance * n[0], origin[1] - distance * n[1], origin[2] - distance * n[2]];
    let toml = format!(
        "{SHORT3}[contact]\nwall_point = [{:?}, {:?}, {:?}]\nwall_normal = [{:?}, {:?}, {:?}]\n",
        p[0], p[1], p[2], n[0], n[1], n[2]
    );
    (toml, p, n)
}

#[test]
fn the_wall_pose_controls_turn_and_tilt_the_plane_and_change_the_run() {
    let base = meta_of(&run_live(aeroarm_wasm::DOCKING_3D_TOML, SHORT3));
    let (yaw, inclination, distance) = (20f64.to_radians(), 10f64.to_radians(), 1.05);
    let (toml, p, n) = pose_overrides(yaw, inclination, distance, [0.0, 0.0, 1.0]);
    let live = run_live(aeroarm_wasm::DOCKING_3D_TOML, &toml);
    assert_eq!(live.status, Status::Ok as u32, "{}", live.message);
    let meta = meta_of(&live);
    // the pose read back from the plane is the one written
    let pose = &meta["values"]["wall_pose"];
    for (k, want) in [("yaw", yaw), ("inclination", inclination), ("distance", distance)] {
        assert!((pose[k].as_f64().unwrap() - want).abs() < 1e-12, "{k}: {} vs {want}", pose[k]);
    }
    assert_eq!(aeroarm_wasm::spatial::wall_pose(p, n, [0.0, 0.0, 1.0]).0, pose["yaw"].as_f64().unwrap());
    // the scene's wall is that plane, and the effector pushes on it: contact rows have the
    // effector on the plane to within the wall's compliance (f_c / k)
    let normal: Vec<f64> = meta["wall"]["normal"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    for k in 0..3 {
        assert!((normal[k] - n[k]).abs() < 1e-12, "{normal:?} vs {n:?}");
    }
    let names: Vec<String> = meta["columns"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().into()).collect();
    let w = names.len();
    let col = |name: &str| names.iter().position(|c| c == name).unwrap();
    let (mut pushed, mut worst) = (0, 0.0f64);
    for r in live.rows.chunks(w) {
        if r[col("contact")] > 0.5 {
            pushed += 1;
            let e = [r[col("x_e")], r[col("y_e")], r[col("z_e")]];
            let depth: f64 = (0..3).map(|k| (p[k] - e[k]) * n[k]).sum();
            worst = worst.max((depth - r[col("f_c")] / 1000.0).abs());
        }
    }
    assert!(pushed > 20, "{pushed} rows in contact");
    assert!(worst < 0.01, "penetration vs f_c / k: {worst} m");
    let (a, b) = (&base["metrics"], &meta["metrics"]);
    assert_ne!(a["max_f_c"], b["max_f_c"], "the pose must change the push");
}

#[test]
fn the_3d_page_bad_input_is_a_status_and_a_message() {
    let live = run_live(aeroarm_wasm::DOCKING_3D_TOML, "[contact]\nwall_normal = [0.0, 0.0, 0.0]\n");
    assert_eq!(live.status, Status::BadInput as u32);
    assert!(live.message.contains("wall_normal"), "{}", live.message);
    assert_eq!(text(4), aeroarm_wasm::DOCKING_3D_TOML);
}
