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
