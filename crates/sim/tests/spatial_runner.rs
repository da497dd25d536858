//! The 3-D runner: the planar runner's timing (rows at the output rate and a last one at
//! `t = duration`, samples at the control rate, zero-order hold), clamping to the seven ranges,
//! the integrator's exact contact location on planes of any orientation (moving too), the
//! envelope, and the plane inside at the library level (a planar run and its conversion, row by
//! row, through `to_planar`).

use aeroarm_core::spatial::{idx3, q_of, to_planar};
use aeroarm_sim::runner::{MemoryRecorder, StopKind};
use aeroarm_sim::scenario::Scenario;
use aeroarm_sim::spatial::{run3, MemoryRecorder3, Scenario3};

fn scenario(text: &str) -> Scenario3 {
    Scenario3::parse(text, "test.toml", "test").unwrap_or_else(|e| panic!("{e}"))
}

fn run(s: &Scenario3) -> (aeroarm_sim::spatial::RunReport3, Vec<aeroarm_sim::spatial::Row3>) {
    let mut rec = MemoryRecorder3::default();
    let rep = run3(s, &mut rec, &mut |_| {}).unwrap();
    (rep, rec.rows)
}

const OPEN_LOOP: &str = "duration = 0.5\n[plant]\nmodel = \"full-3d\"\n[controller]\nkind = \"open-loop\"\n\
    input = [40.0, 0.1, -5.0, 0.01, 0.98, 0.1, 0.0]\n[sim]\noutput_rate = 40.0\n";

#[test]
fn rows_samples_and_the_last_row_are_on_the_planar_grid() {
    let (rep, rows) = run(&scenario(OPEN_LOOP));
    assert_eq!(rep.samples, 501, "samples at k / 1000 Hz for k = 0..=500");
    assert_eq!(rows.len(), 21, "rows at j / 40 Hz, the last at t = duration");
    assert_eq!(rows.last().unwrap().t, 0.5);
    for (j, r) in rows.iter().enumerate() {
        assert_eq!(r.t, j as f64 / 40.0);
    }
    assert_eq!(rep.stats.steps, 5000);
    assert!(rep.stop.is_none() && rep.t_end == 0.5);
}

#[test]
fn commands_are_clamped_to_the_seven_ranges_and_saturation_counted() {
    let (rep, rows) = run(&scenario(OPEN_LOOP));
    let r = &rows[3];
    // T = 40 > 30 and F_y = -5 < -3 are clamped; the others pass
    assert_eq!((r.applied.thrust, r.control.commanded.thrust), (30.0, 40.0));
    assert_eq!((r.applied.flap_y, r.control.commanded.flap_y), (-3.0, -5.0));
    assert_eq!(r.applied.f_l, 0.1);
    let m = &rep.metrics;
    assert_eq!(m.saturation_fraction, [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    assert!((m.saturation_seconds[0] - 0.5).abs() < 1e-12, "held clamped for the whole run");
    assert_eq!(m.saturation_first_t[2], Some(0.0));
    assert!(r.control.attitude_c.iter().all(|v| v.is_nan()), "no attitude reference in open loop");
}

/// A free fall (u = 0) onto a tilted floor: the onset found inside a step is the instant the
/// effector reaches the plane, the same with RK4 at 1e-4 s and DP5 at tight tolerances; the
/// penetration at the onset is zero.
#[test]
fn contact_with_a_tilted_plane_is_located_inside_a_step() {
    let text = |integrator: &str| {
        format!(
            "duration = 0.6\n[plant]\nmodel = \"full-3d\"\n[controller]\nkind = \"open-loop\"\n\
             [contact]\nmodel = \"kelvin-voigt\"\nwall_point = [0.0, 0.0, 0.3]\nwall_normal = [0.3, -0.2, 1.0]\n\
             [sim]\nintegrator = \"{integrator}\"\nrtol = 1e-12\natol = 1e-14\n"
        )
    };
    let (rk, _) = run(&scenario(&text("rk4")));
    let (dp, _) = run(&scenario(&text("dp5")));
    let (a, b) = (rk.metrics.first_contact_t.unwrap(), dp.metrics.first_contact_t.unwrap());
    assert!((a - b).abs() < 1e-9, "onset {a} (RK4) vs {b} (DP5)");
    // free fall: the effector starts at z = 1, the plane's height under it ... its time is
    // sqrt(2 d / g) for the effector's drop d to the plane along z (no rotation from rest)
    let s = scenario(&text("rk4"));
    let pe = s.plant().effector(&s.initial).0;
    let n = s.wall.normal;
    let d = n.dot(&(pe - s.wall.point)) / n[2];
    let t = (2.0 * d / 9.81).sqrt();
    assert!((a - t).abs() < 1e-9, "onset {a} vs the closed form {t}");
    assert!(rk.metrics.contact_onsets >= 1);
}

/// The same contact on a plane moving along its normal: the onset comes when the two meet.
#[test]
fn a_translating_plane_is_met_where_it_is() {
    let text = "duration = 0.6\n[plant]\nmodel = \"full-3d\"\n[controller]\nkind = \"open-loop\"\n\
        [contact]\nmodel = \"kelvin-voigt\"\nwall_point = [0.0, 0.0, { offset = 0.3, amplitude = 0.1, frequency = 1.0 }]\n\
        wall_normal = [0.0, 0.0, 1.0]\n";
    let s = scenario(text);
    let (rep, rows) = run(&s);
    let t = rep.metrics.first_contact_t.unwrap();
    // z_e(t) = z_e(0) - g t^2 / 2 meets 0.3 + 0.1 sin(2 pi t)
    let ze0 = s.plant().effector(&s.initial).0[2];
    let gap = |t: f64| ze0 - 9.81 * t * t / 2.0 - (0.3 + 0.1 * (std::f64::consts::TAU * t).sin());
    assert!(gap(t).abs() < 1e-9, "gap at the onset {}", gap(t));
    // the rows carry the plane where it is
    let r = rows.iter().find(|r| r.t == 0.25).unwrap();
    assert!((r.wall_point[2] - 0.4).abs() < 1e-12);
}

#[test]
fn the_envelope_stops_a_run_with_its_reason() {
    let (rep, rows) = run(&scenario(&format!("{OPEN_LOOP}[limits]\nmax_tilt = 0.2\n")));
    let stop = rep.stop.expect("the flaps tip it over");
    assert_eq!(stop.kind, StopKind::Limit);
    assert!(stop.reason.contains("limits.max_tilt = 0.2"), "{}", stop.reason);
    assert_eq!(rows.last().unwrap().t, stop.t, "the last row is at the stop");
    let (rep, _) = run(&scenario(
        "duration = 2.0\n[plant]\nmodel = \"full-3d\"\n[controller]\nkind = \"open-loop\"\n[limits]\nground_z = 0.5\n",
    ));
    assert_eq!(rep.stop.unwrap().kind, StopKind::Crashed);
}

/// A planar docking and its conversion, run in the library and compared state by state through
/// the contract's map (the CLI test `plane_inside` does every shipped scenario through the files).
#[test]
fn a_planar_run_is_inside_its_conversion() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("scenarios/docking.toml"))
        .unwrap()
        .replace("duration = 60.0", "duration = 38.0");
    let planar = Scenario::parse(&text, "p", "p").unwrap();
    let s = scenario(&aeroarm_sim::spatial::convert::planar_to_3d(&text, "p", "p").unwrap());
    let mut rec = MemoryRecorder::default();
    let rep = aeroarm_sim::runner::run(&planar, &mut rec, &mut |_| {}).unwrap();
    let (rep3, rows3) = run(&s);
    assert_eq!(rec.rows.len(), rows3.len());
    assert!(rep.metrics.contact_onsets > 0, "the run reaches the wall");
    assert_eq!(rep.metrics.contact_onsets, rep3.metrics.contact_onsets);
    assert!((rep.metrics.first_contact_t.unwrap() - rep3.metrics.first_contact_t.unwrap()).abs() < 1e-9);
    let mut worst = 0.0f64;
    for (a, b) in rec.rows.iter().zip(&rows3) {
        let p = to_planar(&b.state);
        for i in 0..10 {
            worst = worst.max((a.state[i] - p[i]).abs());
        }
        let (q, qd) = q_of(&b.state);
        for i in [1, 3, 5, 7] {
            assert_eq!((q[i], qd[i]), (0.0, 0.0), "t = {}: out-of-plane coordinate {i}", b.t);
        }
        assert_eq!((b.applied.flap_y, b.applied.yaw_torque, b.applied.f_l), (0.0, 0.0, 0.0));
        assert!((a.applied.flap - b.applied.flap_x).abs() < 1e-9 && (a.contact.force - b.contact.force).abs() < 1e-9);
        assert_eq!(b.state[idx3::P + 1], 0.0);
    }
    assert!(worst < 1e-9, "worst state difference {worst:e}");
    println!("docking to t = 38 s: worst state difference {worst:e}");
}
