//! The 60 s docking scenario end to end through `aeroarm_sim::runner::run` (RK4 at 1e-4 s, the
//! paper controller at 1 kHz, Kelvin-Voigt wall, 100 Hz rows): with rows dropped (NullRecorder)
//! and written as CSV the way `aeroarm run` writes them. Throughput is in integration steps.
//!
//! `cargo bench -p aeroarm-sim --bench end_to_end`

mod common;

use aeroarm_sim::runner::{run, step, NullRecorder, SimData};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::time::Duration;

fn docking(c: &mut Criterion<common::ThreadCpuTime>) {
    let scn = common::scenario("docking.toml");
    let mut g = c.benchmark_group("docking_60s");
    g.throughput(Throughput::Elements(scn.sim.steps));
    g.bench_function("null_recorder", |b| {
        b.iter(|| run(&scn, &mut NullRecorder, &mut |_| {}).expect("run"));
    });
    // The same run driven one control period at a time through `step` (what a hardware-in-the-
    // loop loop or the Python step API does): it should cost what `run` costs.
    let model = scn.model();
    g.bench_function("step_loop", |b| {
        b.iter(|| {
            let mut data = SimData::new(&model);
            while !data.done {
                step(&model, &mut data, &mut NullRecorder).expect("step");
            }
            data.state
        });
    });
    let path = std::env::temp_dir().join(format!("aeroarm-bench-{}.csv", std::process::id()));
    g.bench_function("csv", |b| {
        b.iter(|| {
            let mut rec = common::BenchCsvRecorder::create(&path).expect("create csv");
            let rep = run(&scn, &mut rec, &mut |_| {}).expect("run");
            rec.finish().expect("flush csv");
            rep
        });
    });
    g.finish();
    let _ = std::fs::remove_file(&path);
}

fn config() -> Criterion<common::ThreadCpuTime> {
    // One iteration is a whole 60 s simulation: the minimum sample count, little warm-up.
    Criterion::default()
        .with_measurement(common::ThreadCpuTime)
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5))
}

criterion_group! { name = benches; config = config(); targets = docking }
criterion_main!(benches);
