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

/// `paper-integral` with its anti-windup clamp on the state removed, and nothing else changed:
/// the state `z_free` integrates freely (frozen exactly when the law's is) and is handed to the
/// law before each sample. The law then integrates and clamps `z_free + dt e`, and since
/// `sigma_L(k_I clamp(z, L / k_I)) = sigma_L(k_I z)` its output is the unclamped law's.
struct Unclamped(aeroarm_core::interaction::PaperIntegral);

impl aeroarm_core::control::Controller for Unclamped {
    type Memory = (aeroarm_core::interaction::IntegralMemory, [f64; 2]);
    fn init(&self) -> Self::Memory {
        (self.0.init(), [0.0; 2])
    }
    fn update(
        &self,
        (mem, z_free): &mut Self::Memory,
        t: f64,
        m: &aeroarm_core::control::Measurement,
        r: &aeroarm_core::reference::ReferenceSample,
    ) -> aeroarm_core::control::ControlOutput {
        let (frozen, dt) = (mem.frozen, mem.last_t.map_or(0.0, |t0| t - t0));
        mem.z = *z_free;
        let out = self.0.update(mem, t, m, r);
        if !frozen && dt > 0.0 {
            z_free[0] += dt * (m.state[0] - r.x.value);
            z_free[1] += dt * (m.state[1] - r.y.value);
        }
        out
    }
}

/// The anti-windup's defining property (issue 23 item 11): the UAV hovering at x* = 0 is held
/// off by a 1-cosine gust on its c.g. (peak 5 N, 20 s; above the integral's L = 2 N for about
/// 11 s), more than the integral can balance; when the gust
/// ends, the clamped integral (at most L / k_I stored) recovers quickly with a small
/// overshoot, where the same law without the clamp, its state wound up over the whole gust,
/// overshoots far and recovers late.
#[test]
fn the_clamp_shortens_the_recovery_after_a_long_saturated_stretch() {
    let gust: toml::Table =
        "v = { model = \"one-minus-cosine\", amplitude = [5.0, 0.0], start = 5.0, length = 20.0 }".parse().unwrap();
    let scn = scenario(
        "docking_integral.toml",
        &[
            ("reference.x", toml::Value::Float(0.0)),
            ("reference.d_e", toml::Value::Float(0.05)),
            ("disturbances.gust", gust["v"].clone()),
        ],
    );
    let aeroarm_core::control::ControllerKind::PaperIntegral(gains) = scn.controller.kind else {
        panic!("docking_integral.toml is paper-integral")
    };
    let law = aeroarm_core::interaction::PaperIntegral { paper: scn.controller.laws(), gains };
    let measure = |rows: &[Row]| {
        let during = rows.iter().filter(|r| r.t > 12.0 && r.t < 18.0).map(|r| r.state[0]).fold(0.0, f64::max);
        let overshoot = rows.iter().filter(|r| r.t > 25.0).map(|r| -r.state[0]).fold(0.0, f64::max);
        let recovered = rows.iter().filter(|r| r.t > 25.0 && r.state[0].abs() > 5e-3).map(|r| r.t).fold(25.0, f64::max);
        (during, overshoot, recovered - 25.0)
    };
    let run = |rec: &mut MemoryRecorder, clamped: bool| {
        let rep = if clamped {
            run_model(&scn.model().with_controller(law), rec, &mut |_| {}).unwrap()
        } else {
            run_model(&scn.model().with_controller(Unclamped(law)), rec, &mut |_| {}).unwrap()
        };
        assert!(rep.stop.is_none(), "clamped {clamped}: {:?}", rep.stop);
    };
    let (mut with, mut without) = (MemoryRecorder::default(), MemoryRecorder::default());
    run(&mut with, true);
    run(&mut without, false);
    let (held, over, rec) = measure(&with.rows);
    let (held_u, over_u, rec_u) = measure(&without.rows);
    println!("clamped: held off {held:.4} m, overshoot {over:.4} m, within 5 mm after {rec:.2} s");
    println!("without the clamp: held off {held_u:.4} m, overshoot {over_u:.4} m, within 5 mm after {rec_u:.2} s");
    // the gust really saturated the integral: the UAV is held off in both runs alike
    assert!(held > 0.02 && (held - held_u).abs() < 1e-3 * held, "{held} vs {held_u}");
    assert!(over_u > 1.5 * over && rec_u > 1.5 * rec, "overshoot {over} vs {over_u} m, recovery {rec} vs {rec_u} s");
}
