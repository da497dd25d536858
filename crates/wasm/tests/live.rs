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
