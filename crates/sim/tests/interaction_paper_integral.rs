//! `paper-integral`: the paper's law with integral action on the UAV position loop. Its defining
//! property is a zero steady-state position error under a constant force the design model does
//! not know (here the full model's small-body force), with the integral bounded (anti-windup);
//! and, as the docs warn, an integrator on the arm's joint error winds the push up to the
//! actuator limit.

use aeroarm_sim::runner::{run_model, step, MemoryRecorder, NullRecorder, Row, SimData};
use aeroarm_sim::scenario::{set_dotted, Scenario};
use std::path::Path;

fn scenario(file: &str, keys: &[(&str, toml::Value)]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(file);
    let mut table: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    for (k, v) in keys {
        set_dotted(&mut table, k, v.clone()).unwrap();
    }
    Scenario::from_table(&table, file, file).unwrap_or_else(|e| panic!("{e}"))
}

fn simulate(scn: &Scenario) -> (Vec<Row>, aeroarm_sim::runner::RunReport) {
    let mut rec = MemoryRecorder::default();
    let rep = run_model(&scn.model(), &mut rec, &mut |_| {}).unwrap();
    (rec.rows, rep)
}

fn final_x_error(rows: &[Row]) -> f64 {
    let last = rows.last().unwrap();
    last.state[0] - last.reference.x.value
}

fn s(v: &str) -> toml::Value {
    toml::Value::String(v.into())
}

#[test]
fn docking_ends_within_2_mm_of_the_set_point_while_the_arm_pushes() {
    let (rows, rep) = simulate(&scenario("docking_integral.toml", &[]));
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    let last = rows.last().unwrap();
    let e = final_x_error(&rows);
    assert!(e.abs() < 2e-3, "paper-integral: x - x* = {e} m at the end");
    assert!(rep.final_in_contact && last.contact.force > 0.05, "still pushing: f_c = {} N", last.contact.force);
    // the paper's law on the same task keeps the offset the integral removes
    let (paper, _) = simulate(&scenario("docking_integral.toml", &[("controller.kind", s("paper"))]));
    let e_paper = final_x_error(&paper);
    assert!(e_paper > 0.05, "paper's law: x - x* = {e_paper} m");
}

#[test]
fn with_zero_integral_gain_it_is_the_papers_law_exactly() {
    let zero = scenario("docking_integral.toml", &[("controller.integral.ki", toml::Value::Float(0.0))]);
    let paper = scenario("docking_integral.toml", &[("controller.kind", s("paper"))]);
    let (a, _) = simulate(&zero);
    let (b, _) = simulate(&paper);
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!(ra.state, rb.state, "t = {}", ra.t);
        assert_eq!(ra.applied, rb.applied, "t = {}", ra.t);
    }
}

#[test]
fn anti_windup_bounds_the_integral_force_and_freezes_it_under_saturation() {
    let limit = 0.05;
    let scn = scenario("docking_integral.toml", &[("controller.integral.limit", toml::Value::Float(limit))]);
    let model = scn.model();
    let ki = match scn.controller.kind {
        aeroarm_core::control::ControllerKind::PaperIntegral(g) => g.ki,
        k => panic!("{k:?}"),
    };
    let mut data = SimData::new(&model);
    let mut reached = false;
    while !data.done {
        step(&model, &mut data, &mut NullRecorder).unwrap();
        for z in data.memory.law.integral.z {
            assert!((ki * z).abs() <= limit * (1.0 + 1e-12), "|k_I z| = {} N > L = {limit} N", (ki * z).abs());
            reached |= (ki * z).abs() >= limit * (1.0 - 1e-9);
        }
    }
    assert!(reached, "the clamp must be active in this run (a limit below the needed force)");
    // with the integral clamped below the force it has to cancel, an offset remains
    let mut rec = MemoryRecorder::default();
    run_model(&model, &mut rec, &mut |_| {}).unwrap();
    assert!(final_x_error(&rec.rows) > 0.01);
}

#[test]
fn an_integrator_on_the_arm_winds_the_push_up_until_the_vehicle_gives_out() {
    // The docs' warning, shown: against a wall d_e - d_e* cannot vanish, so an integral on it
    // grows the push for as long as the contact lasts, until an actuator gives out. On the Table I
    // vehicle the flap saturates (the UAV cannot hold its attitude against the arm's torque)
    // before f_e reaches its 7 N limit.
    let (compliant_rows, compliant) = simulate(&scenario("docking_integral.toml", &[]));
    let ki_arm = |k: f64| ("controller.integral.ki_arm", toml::Value::Float(k));
    let (wound_rows, wound) = simulate(&scenario("docking_integral.toml", &[ki_arm(5.0)]));
    assert!(compliant.stop.is_none() && wound.stop.is_none());
    let f_at = |rows: &[Row], t: f64| rows.iter().find(|r| r.t >= t).unwrap().contact.force;
    // compliant: the push settles; wound: it is still growing at the end, several times larger
    assert!((f_at(&compliant_rows, 60.0) - f_at(&compliant_rows, 55.0)).abs() < 0.01);
    assert!(f_at(&wound_rows, 60.0) > f_at(&wound_rows, 55.0) + 0.1, "the wound-up push keeps growing");
    assert!(
        wound.metrics.max_f_c > 3.0 * compliant.metrics.max_f_c,
        "{} vs {}",
        wound.metrics.max_f_c,
        compliant.metrics.max_f_c
    );
    // a faster arm integrator tips the vehicle over while pushing
    let (_, tipped) = simulate(&scenario("docking_integral.toml", &[ki_arm(10.0)]));
    let stop = tipped.stop.expect("the push must end the run");
    assert_eq!(stop.kind, aeroarm_sim::runner::StopKind::Limit, "{stop:?}");
    assert!(stop.t > 40.0, "while pushing: {stop:?}");
    assert!(tipped.metrics.saturation_first_t[1].is_some(), "the flap saturates first");
}

#[test]
fn the_table_ii_hover_offset_is_removed() {
    // Table II's eps = 0.1 leaves the full-model UAV 0.75 m beside x* (table2_pd_reading.toml);
    // the integral (default gains, a 22 s time constant at these gains) removes it.
    let long = [("duration", toml::Value::Float(200.0))];
    let (paper, _) = simulate(&scenario("table2_pd_reading.toml", &long));
    let (with_i, rep) =
        simulate(&scenario("table2_pd_reading.toml", &[long[0].clone(), ("controller.kind", s("paper-integral"))]));
    assert!(rep.stop.is_none());
    assert!(final_x_error(&paper).abs() > 0.5, "paper: {}", final_x_error(&paper));
    assert!(final_x_error(&with_i).abs() < 2e-3, "paper-integral: {}", final_x_error(&with_i));
}
