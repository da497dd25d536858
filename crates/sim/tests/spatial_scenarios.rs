//! The shipped 3-D scenarios (`scenarios/3d/`): each loads without warnings, runs to status ok,
//! and shows what its comment says it shows.

use aeroarm_sim::spatial::{run3, MemoryRecorder3, Metrics3, Row3, RunReport3, Scenario3};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/3d")
}

fn load(name: &str) -> Scenario3 {
    let s = Scenario3::load(&dir().join(format!("{name}.toml"))).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.warnings.is_empty(), "{name}: {:?}", s.warnings);
    s
}

/// Run with the metrics' `after` window from `after` seconds; status ok asserted.
fn run(name: &str, after: f64) -> (Scenario3, RunReport3, Vec<Row3>) {
    let s = load(name);
    let model = aeroarm_sim::spatial::Model3 { metrics_after: after, ..s.model() };
    let mut rec = MemoryRecorder3::default();
    let rep = aeroarm_sim::runner::run_model(&model, &mut rec, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none(), "{name}: stopped: {:?}", rep.stop);
    assert_eq!(rep.t_end, s.duration);
    (s, rep, rec.rows)
}

fn in_contact_at_the_end(name: &str, rep: &RunReport3) {
    assert!(rep.final_in_contact, "{name}: in contact at the end");
    assert!(rep.metrics.final_f_c > 0.3, "{name}: pushing at the end: f_c = {}", rep.metrics.final_f_c);
}

#[test]
fn every_shipped_3d_scenario_loads_and_runs_to_ok() {
    let mut names: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 10, "five tasks, each with the paper's and the plain VTOL law: {names:?}");
    for n in &names {
        let text = std::fs::read_to_string(dir().join(format!("{n}.toml"))).unwrap();
        assert!(text.starts_with('#') && text.contains("What it shows"), "{n}: commented with what it shows");
        let mut rec = aeroarm_sim::runner::NullRecorder;
        let rep = run3(&load(n), &mut rec, &mut |_| {}).unwrap();
        assert!(rep.stop.is_none(), "{n}: {:?}", rep.stop);
        let m = &rep.metrics;
        assert!(m.prop1_bound_held(), "{n}: Prop. 1 ({} of {} N)", m.max_arm_force_commanded, m.prop1_force_bound);
        assert_eq!(m.assumption_15_violations, 0, "{n}: (15) held");
    }
}

/// The contract's example: the planar docking inside the 3-D model, out-of-plane exactly 0.
#[test]
fn docking_3d_docks_in_the_plane() {
    let (_, rep, rows) = run("docking_3d", 0.0);
    in_contact_at_the_end("docking_3d", &rep);
    assert!(rep.metrics.first_contact_t.unwrap() > 30.0, "contact once d_e extends");
    for r in &rows {
        for (what, v) in [
            ("y", r.q[1]),
            ("roll", r.q[3]),
            ("yaw", r.q[5]),
            ("d_l", r.q[7]),
            ("y_dot", r.q_dot[1]),
            ("roll_dot", r.q_dot[3]),
            ("yaw_dot", r.q_dot[5]),
            ("d_l_dot", r.q_dot[7]),
            ("F_y", r.applied.flap_y),
            ("tau_z", r.applied.yaw_torque),
            ("f_l", r.applied.f_l),
            ("y_e", r.effector[1]),
        ] {
            assert_eq!(v, 0.0, "t = {}: {what}", r.t);
        }
    }
}

/// The yawed wall: the heading turns to face it, and the docking is docking_3d's turned by 30 deg
/// (a yaw-symmetric vehicle): the same contact force and time in contact.
#[test]
fn docking_on_a_yawed_wall_is_the_docking_turned() {
    let (s, rep, rows) = run("docking_yawed_wall", 10.0);
    in_contact_at_the_end("docking_yawed_wall", &rep);
    let m = &rep.metrics;
    assert!(m.max_yaw_error_after.unwrap() < 1e-3, "heading held at pi/6 from t = 10 s: {:?}", m.max_yaw_error_after);
    let (_, plain, _) = run("docking_3d", 10.0);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(m.final_f_c, plain.metrics.final_f_c) < 1e-6, "{} vs {}", m.final_f_c, plain.metrics.final_f_c);
    assert!((m.time_in_contact - plain.metrics.time_in_contact).abs() < 1e-3);
    assert!(rel(m.max_position_error_after.unwrap(), plain.metrics.max_position_error_after.unwrap()) < 1e-4);
    // at the end the arm pushes along the wall's normal: the effector is in the plane, on the
    // heading's line through the UAV
    let last = rows.last().unwrap();
    let n = s.wall.normal;
    let heading = Vector3::new(last.q[5].cos(), last.q[5].sin(), 0.0);
    assert!((heading + n).norm() < 1e-3, "facing the wall: heading {heading:?}, normal {n:?}");
    assert!(last.contact.penetration > 0.0 && last.contact.penetration < 1e-3);
}

/// Hover with all three joints moving and a yaw set point: from t = 10 s the UAV holds its set
/// point (to the full model's steady offset, as the planar hover: the flap force that holds the
/// arm's weight torque also pushes the body) and its heading, the joints track their sines, and
/// the arm forces stay inside Prop. 1's bound; the plain VTOL law holds it less well.
#[test]
fn hover_3d_holds_position_and_yaw_while_the_arm_moves() {
    let (_, rep, rows) = run("hover_3d", 10.0);
    let m: &Metrics3 = &rep.metrics;
    let pos = m.max_position_error_after.unwrap();
    assert!(pos < 0.11, "max |p - p*| from t = 10 s: {pos}");
    assert!(m.max_yaw_error_after.unwrap() < 1e-3, "max |yaw - yaw*| from t = 10 s: {:?}", m.max_yaw_error_after);
    // d_m carries the link mass too, whose weight m_m g eq. (7) does not feed forward (it
    // compensates m g = m_e g): a steady 1.6 cm = m_m g / (k1 k2 eps_m^2 = 6 N/m), as in the plane
    let link_sag = 0.01 * 9.81 / (1.0 * 150.0 * 0.2 * 0.2);
    let [em, el, ee] = m.max_joint_error_after.unwrap();
    assert!((em - link_sag).abs() < 2e-3, "d_m: {em} vs the link's sag {link_sag}");
    assert!(el < 0.01 && ee < 0.01, "d_l, d_e track their sines within 1 cm from t = 10 s: {el}, {ee}");
    assert!(m.prop1_bound_held() && m.prop1_ratio_commanded() < 0.1, "Prop. 1: {}", m.prop1_ratio_commanded());
    assert_eq!((m.contact_onsets, m.max_f_c), (0, 0.0));
    // no drift: the last 10 s stay within the error of the 10 s before
    let err = |from: f64, to: f64| {
        rows.iter()
            .filter(|r| r.t >= from && r.t <= to)
            .map(|r| Vector3::new(r.q[0], r.q[1], r.q[2] - 1.0).norm())
            .fold(0.0, f64::max)
    };
    assert!(err(20.0, 30.0) <= err(10.0, 20.0) + 5e-3, "{} vs {}", err(20.0, 30.0), err(10.0, 20.0));
    // every joint moved (the arm's reactions act in every direction)
    for j in 0..3 {
        let (lo, hi) = rows.iter().map(|r| r.q[6 + j]).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        assert!(hi - lo > 0.07, "joint {j} stroke {}", hi - lo);
    }
    let (_, base, _) = run("hover_3d_baseline", 10.0);
    assert!(
        base.metrics.max_position_error_after.unwrap() > pos * 1.1,
        "the plain law: {:?} vs {pos}",
        base.metrics.max_position_error_after
    );
}

/// Push and slide: the effector stays on the wall while d_l and d_m slide it, and the friction
/// opposes its velocity along the wall.
#[test]
fn push_slide_3d_slides_along_the_wall_against_friction() {
    let (s, rep, rows) = run("push_slide_3d", 0.0);
    in_contact_at_the_end("push_slide_3d", &rep);
    let sliding: Vec<&Row3> = rows.iter().filter(|r| r.t > 9.0 && r.contact.active).collect();
    assert!(sliding.len() as f64 > 0.9 * rows.iter().filter(|r| r.t > 9.0).count() as f64, "on the wall while sliding");
    let range = |f: &dyn Fn(&Row3) -> f64| {
        let (lo, hi) = sliding.iter().map(|r| f(r)).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        hi - lo
    };
    assert!(range(&|r| r.effector[1]) > 0.07, "slides sideways: {}", range(&|r| r.effector[1]));
    assert!(range(&|r| r.effector[2]) > 0.04, "and up and down: {}", range(&|r| r.effector[2]));
    let plant = s.plant();
    let n = s.wall.normal;
    let mut opposed = 0;
    for r in &sliding {
        let v = plant.effector(&r.state).1;
        let vt = v - n * n.dot(&v);
        assert!(r.friction.dot(&n).abs() < 1e-12, "friction in the wall's plane");
        if vt.norm() > 1e-3 {
            assert!(r.friction.dot(&vt) < 0.0, "t = {}: friction {:?} against v_t {vt:?}", r.t, r.friction);
            opposed += 1;
        }
    }
    assert!(opposed > 100, "sliding rows: {opposed}");
    assert!(rep.metrics.max_yaw_error < 1e-3, "the heading held: {}", rep.metrics.max_yaw_error);
    let (_, base, _) = run("push_slide_3d_baseline", 0.0);
    assert!(
        base.metrics.max_yaw_error > 10.0 * rep.metrics.max_yaw_error,
        "the plain law turns: {}",
        base.metrics.max_yaw_error
    );
}

/// A gust while in contact: the UAV is pushed back and sideways, the effector leaves the wall,
/// and the position loop brings it back: on the wall again at the end, near where it was.
#[test]
fn gust_in_contact_3d_is_rejected() {
    let (_, rep, rows) = run("gust_in_contact_3d", 0.0);
    in_contact_at_the_end("gust_in_contact_3d", &rep);
    let at = |t: f64| rows.iter().find(|r| r.t == t).unwrap();
    let (before, during, end) = (at(9.5), at(11.5), rows.last().unwrap());
    let shift = |a: &Row3, b: &Row3| Vector3::new(a.q[0] - b.q[0], a.q[1] - b.q[1], a.q[2] - b.q[2]);
    let d = shift(during, before);
    assert!(d[0] < -0.03 && d[1] > 0.02, "pushed back and sideways: {d:?}");
    assert!(shift(end, before).norm() < 5e-3, "back at the end: {:?}", shift(end, before));
    assert!(rep.metrics.contact_releases >= 1 && rep.metrics.contact_onsets >= 2, "off the wall and on again");
    assert!(rep.metrics.max_yaw_error < 0.01);
    let (_, base, _) = run("gust_in_contact_3d_baseline", 0.0);
    assert!(
        base.metrics.max_yaw_error > 4.0 * rep.metrics.max_yaw_error,
        "the plain law: {}",
        base.metrics.max_yaw_error
    );
}

/// The plain VTOL law on the docking: it docks too, but holds the set point less well in contact
/// (the arm's reaction is not compensated), as in the plane.
#[test]
fn the_baseline_docks_but_holds_the_set_point_less_well() {
    for task in ["docking_3d", "docking_yawed_wall"] {
        let (_, paper, _) = run(task, 0.0);
        let (_, base, _) = run(&format!("{task}_baseline"), 0.0);
        in_contact_at_the_end(&format!("{task}_baseline"), &base);
        let (p, b) = (paper.metrics.in_contact.max, base.metrics.in_contact.max);
        assert!(b > p * 1.1, "{task}: max position error in contact {b} (baseline) vs {p} (paper)");
    }
}
