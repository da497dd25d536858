//! Campaign throughput per core: docking Monte Carlo samples with realism on (sensor noise,
//! actuator lags, a wall position error: what `campaigns/docking_monte_carlo.toml` draws), 8
//! samples of 20 s, run one after the other on the scalar path and together in SIMD lanes
//! (`aeroarm_sim::batch`) in each build: lane arrays (portable), SSE2 registers, AVX2 registers
//! (4 lanes, and 8 in pairs of registers). Throughput is in RK4 steps (all samples); CPU time of
//! the measuring thread. Every variant gives the same runs bit for bit (tests/lanes.rs).
//!
//! `cargo bench -p aeroarm-sim --bench lanes`

mod common;

use aeroarm_sim::batch::{run_lanes_with, Isa, LaneJob};
use aeroarm_sim::runner::{Model, NullRecorder, SimData};
use aeroarm_sim::scenario::{set_dotted, Scenario};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::time::Duration;

/// `n` samples: the campaign's parameters spread over their ranges.
fn samples(n: usize, duration: f64) -> Vec<Model> {
    let path = format!("{}/../../scenarios/docking.toml", env!("CARGO_MANIFEST_DIR"));
    let base: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) / n as f64;
            let mut t = base.clone();
            let set = [
                ("duration", duration),
                ("sensors.noise.x", 0.02 * u),
                ("sensors.noise.y", 0.02 * (1.0 - u)),
                ("sensors.noise.theta", 0.01 * u),
                ("sensors.noise.theta_dot", 0.05 * u),
                ("actuators.time_constant.thrust", 1e-3 * 100f64.powf(u)),
                ("actuators.time_constant.flap", 1e-3 * 50f64.powf(1.0 - u)),
                ("contact.wall_x", 1.1 + 0.03 * (2.0 * u - 1.0)),
            ];
            for (k, v) in set {
                set_dotted(&mut t, k, toml::Value::Float(v)).unwrap();
            }
            set_dotted(&mut t, "sensors.seed", toml::Value::Integer(i as i64)).unwrap();
            Scenario::from_table(&t, "bench", "bench").unwrap().model()
        })
        .collect()
}

fn run(models: &[Model], width: usize, isa: Isa) {
    let mut data: Vec<_> = models.iter().map(SimData::new).collect();
    let mut recs: Vec<NullRecorder> = models.iter().map(|_| NullRecorder).collect();
    let mut jobs: Vec<_> =
        models.iter().zip(data.iter_mut()).zip(recs.iter_mut()).map(|((m, d), r)| LaneJob::new(m, d, r)).collect();
    run_lanes_with(&mut jobs, width, isa, &mut |_, _| {});
}

fn campaign(c: &mut Criterion<common::ThreadCpuTime>) {
    let models = samples(8, 20.0);
    let steps: u64 = models.iter().map(|m| m.sim.steps).sum();
    let mut g = c.benchmark_group("docking_mc_8x20s");
    g.throughput(Throughput::Elements(steps));
    let mut variants =
        vec![("scalar", 1, Isa::Portable), ("portable_4", 4, Isa::Portable), ("baseline_2", 2, Isa::Baseline)];
    if Isa::avx2() {
        variants.extend([("avx2_4", 4, Isa::Avx2), ("avx2_8", 8, Isa::Avx2)]);
    }
    for (name, width, isa) in variants {
        g.bench_function(name, |b| b.iter(|| run(&models, width, isa)));
    }
    g.finish();
}

fn config() -> Criterion<common::ThreadCpuTime> {
    Criterion::default()
        .with_measurement(common::ThreadCpuTime)
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(8))
}

criterion_group! { name = benches; config = config(); targets = campaign }
criterion_main!(benches);
