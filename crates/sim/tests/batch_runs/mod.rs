//! What the lanes tests of every family share (`tests/lanes.rs`, `tests/lanes_mr.rs`): a model's
//! scalar run, a batch of models through the lanes (`aeroarm_sim::batch::run_lanes_with`, each
//! job handed over once and ending well), and the bit-for-bit comparison of two runs.

use aeroarm_core::control::Controller;
use aeroarm_sim::batch::{run_lanes_with, Isa, LaneFamily, LaneJob, LaneStats};
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::runner::{run_model, MemoryRecorder, Model, RunReport, SimData};
use core::fmt::Debug;

/// A run's report and its rows.
pub type Run<F> = (RunReport<F>, MemoryRecorder<<F as RunFamily>::Row>);

/// The scalar run of `model`.
pub fn scalar<F: RunFamily, C: Controller<F>>(model: &Model<F, C>) -> Run<F> {
    let mut rec = MemoryRecorder::default();
    let rep = run_model(model, &mut rec, &mut |_| {}).unwrap();
    (rep, rec)
}

/// The runs of `models` through the lanes `width` at a time in the build of `isa`, and the
/// batch's counters: every job is handed over once, done, without an error.
pub fn lanes_and_stats<F: LaneFamily<N>, C: Controller<F>, const N: usize>(
    models: &[Model<F, C>],
    width: usize,
    isa: Isa,
) -> (Vec<Run<F>>, LaneStats) {
    let mut data: Vec<_> = models.iter().map(SimData::new).collect();
    let mut recs: Vec<MemoryRecorder<F::Row>> = models.iter().map(|_| MemoryRecorder::default()).collect();
    let mut jobs: Vec<_> =
        models.iter().zip(data.iter_mut()).zip(recs.iter_mut()).map(|((m, d), r)| LaneJob::new(m, d, r)).collect();
    let mut done = vec![0; models.len()];
    let stats = run_lanes_with(&mut jobs, width, isa, &mut |i, j| {
        assert!(j.data.done);
        done[i] += 1;
    });
    assert!(done.iter().all(|&d| d == 1), "every job is handed over once: {done:?}");
    for j in &jobs {
        assert!(j.result.is_ok());
    }
    drop(jobs);
    (data.iter().map(|d| d.report()).zip(recs).collect(), stats)
}

/// Bit-for-bit equality of two runs (Debug prints every f64 exactly: shortest round trip).
pub fn assert_same<F: RunFamily>(name: &str, a: &Run<F>, b: &Run<F>)
where
    RunReport<F>: Debug,
    F::Row: Debug,
{
    assert_eq!(format!("{:?}", a.0), format!("{:?}", b.0), "{name}: reports differ");
    assert_eq!(a.1.rows.len(), b.1.rows.len(), "{name}: row counts differ");
    for (k, (ra, rb)) in a.1.rows.iter().zip(&b.1.rows).enumerate() {
        assert_eq!(format!("{ra:?}"), format!("{rb:?}"), "{name}: rows {k} differ");
    }
}
