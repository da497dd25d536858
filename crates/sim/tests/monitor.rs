//! The one monitor: every metric at every control sample, the `after` window, the phases.

use aeroarm_sim::runner::{run_model, MemoryRecorder, Model};
use aeroarm_sim::scenario::Scenario;

fn docking() -> Scenario {
    let mut s =
        Scenario::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking.toml")).unwrap();
    s.duration = 45.0;
    s.sim.steps = (45.0 / s.sim.step).round() as u64;
    s
}

#[test]
fn metrics_cover_every_control_sample_and_both_phases() {
    let scn = docking();
    let model = Model { metrics_after: 20.0, ..scn.model() };
    let mut rec = MemoryRecorder::default();
    let rep = run_model(&model, &mut rec, &mut |_| {}).unwrap();
    let m = &rep.metrics;
    // every control sample is in exactly one phase
    assert_eq!(m.free_flight.samples + m.in_contact.samples, rep.samples);
    assert!(m.in_contact.samples > 1000 && m.free_flight.samples > 1000, "{m:?}");
    // the phases' maxima make up the run's maximum; RMS <= max
    assert_eq!(m.free_flight.max.max(m.in_contact.max), m.max_position_error);
    for p in [m.free_flight, m.in_contact] {
        assert!(p.rms().unwrap() <= p.max);
    }
    // the rows are sampled at control instants (100 Hz rows, 1 kHz control): the monitor sees them all
    let row_max = |f: &dyn Fn(&aeroarm_sim::runner::Row) -> f64| rec.rows.iter().map(f).fold(0.0, f64::max);
    assert!(m.max_f_c >= row_max(&|r| r.contact.force));
    assert!(m.max_f_c <= row_max(&|r| r.contact.force) * 1.01, "control-rate max far above the rows' max?");
    // the after window: a subset of the run, and at least the rows' values in it
    let after = m.max_position_error_after.unwrap();
    assert!(after <= m.max_position_error);
    let row_after = row_max(&|r| {
        if r.t >= 20.0 {
            (r.state[0] - r.reference.x.value).hypot(r.state[1] - r.reference.y.value)
        } else {
            0.0
        }
    });
    assert!(after >= row_after && after < row_after * 1.01 + 1e-9, "{after} vs rows {row_after}");
    let last = rec.rows.last().unwrap();
    let final_err = (last.state[0] - last.reference.x.value).hypot(last.state[1] - last.reference.y.value);
    assert_eq!(m.final_position_error, final_err);
}

#[test]
fn a_window_the_run_never_reaches_is_unmeasured_not_zero() {
    let mut scn = docking();
    scn.duration = 2.0;
    scn.sim.steps = (2.0 / scn.sim.step).round() as u64;
    let model = Model { metrics_after: 5.0, ..scn.model() };
    let rep = run_model(&model, &mut MemoryRecorder::default(), &mut |_| {}).unwrap();
    assert_eq!(rep.metrics.max_position_error_after, None);
    assert_eq!(rep.metrics.max_abs_theta_after, None);
    let model = Model { metrics_after: 0.0, ..scn.model() };
    let rep = run_model(&model, &mut MemoryRecorder::default(), &mut |_| {}).unwrap();
    assert_eq!(rep.metrics.max_position_error_after, Some(rep.metrics.max_position_error));
    assert_eq!(rep.metrics.max_abs_theta_after, Some(rep.metrics.max_abs_theta));
}

/// The ground (y < 0) and a flip (|theta| > pi/2) are monitored whatever the envelope: without
/// `[limits]` the run goes on and the metrics say when it happened; with them the envelope stops
/// the run at that same control sample.
#[test]
fn the_ground_and_a_flip_are_monitored_without_limits() {
    let fall = "duration = 2.0\n[controller]\nkind = \"open-loop\"\ninput = [0.0, 0.0, 0.0, 0.0]\n";
    let scn = Scenario::parse(fall, "fall", "fall").unwrap();
    assert!(scn.limits.ground_y.is_none());
    let rep = aeroarm_sim::runner::run(&scn, &mut aeroarm_sim::runner::NullRecorder, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none() && rep.t_end == 2.0, "the file is simulated as written");
    let m = &rep.metrics;
    let t_exact = (2.0f64 / 9.81).sqrt();
    let t = m.ground_crossed_t.expect("the crossing is recorded");
    assert!(t >= t_exact && t <= t_exact + 1e-3 + 1e-12, "crossing at {t}, exact {t_exact}");
    let y = m.ground_crossed_y.unwrap();
    assert!(y < 0.0 && y > -0.01, "{y}");
    assert!(m.flipped_t.is_none(), "a level fall does not flip");

    let limited = Scenario::parse(&format!("{fall}[limits]\nground_y = 0.0\n"), "fall", "fall").unwrap();
    let rep2 = aeroarm_sim::runner::run(&limited, &mut aeroarm_sim::runner::NullRecorder, &mut |_| {}).unwrap();
    let stop = rep2.stop.expect("the envelope stops the run");
    assert_eq!(rep2.metrics.ground_crossed_t, Some(stop.t), "the same sample: nothing went on past it");

    // a torque with nothing to hold it: the vehicle turns over
    let spin = "duration = 3.0\n[controller]\nkind = \"open-loop\"\ninput = [18.7, 1.0, 0.98, 0.0]\n";
    let rep3 = aeroarm_sim::runner::run(
        &Scenario::parse(spin, "spin", "spin").unwrap(),
        &mut aeroarm_sim::runner::NullRecorder,
        &mut |_| {},
    )
    .unwrap();
    let m3 = &rep3.metrics;
    let tf = m3.flipped_t.expect("the flip is recorded");
    assert!(m3.flipped_theta.unwrap().abs() > std::f64::consts::FRAC_PI_2 && tf > 0.0 && tf < 3.0, "{m3:?}");
}
