//! The 60 s docking scenario end to end through `aeroarm_sim::runner::run` (RK4 at 1e-4 s, the
//! paper controller at 1 kHz, Kelvin-Voigt wall, 100 Hz rows): with rows dropped (NullRecorder)
//! and written as CSV the way `aeroarm run` writes them. Throughput is in integration steps.
//! `docking_windy_friction_60s` is the same run with wind, gusts, an effector push and wall
//! friction (`scenarios/docking_windy_friction.toml`): every load on the one closed-form path, to
//! compare with `docking_60s/null_recorder`.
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

    let windy = common::scenario("docking_windy_friction.toml");
    assert_eq!(windy.sim.steps, scn.sim.steps, "the two runs must have the same steps");
    // The same run with parts of the load taken away, to attribute the difference: without the
    // Coulomb part of the friction (its tanh), and without any friction (wind, gusts, push only).
    let mut viscous = windy.clone();
    viscous.plant.wall.friction.coulomb = 0.0;
    let mut frictionless = windy.clone();
    frictionless.plant.wall.friction = aeroarm_core::contact::Friction::NONE;
    let mut g = c.benchmark_group("docking_windy_friction_60s");
    g.throughput(Throughput::Elements(windy.sim.steps));
    for (name, s) in [("null_recorder", &windy), ("viscous_only", &viscous), ("loads_only", &frictionless)] {
        g.bench_function(name, |b| {
            b.iter(|| run(s, &mut NullRecorder, &mut |_| {}).expect("run"));
        });
    }
    g.finish();
}

fn config() -> Criterion<common::ThreadCpuTime> {
    // One iteration is a whole 60 s simulation: the minimum sample count, little warm-up.
    common::config(10, Duration::from_millis(500), Duration::from_secs(5))
}

criterion_group! { name = benches; config = config(); targets = docking }
criterion_main!(benches);
