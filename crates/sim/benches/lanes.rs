//! Campaign throughput per core: docking Monte Carlo samples with realism on (sensor noise,
//! actuator lags, a wall position error: what `campaigns/docking_monte_carlo.toml` draws), 8
//! samples of 20 s, run one after the other on the scalar path and together in SIMD lanes
//! (`aeroarm_sim::batch`) in each build: lane arrays (portable), SSE2 registers, AVX2 registers
//! (4 lanes, and 8 in pairs of registers). Throughput is in RK4 steps (all samples); CPU time of
//! the measuring thread. Every variant gives the same runs bit for bit (tests/lanes.rs).
//!
//! The 3-D plant the same way: push-and-slide samples (contact with friction on a wall whose
//! position and stiffness vary, `scenarios/3d/push_slide_3d.toml`), 8 samples of 10 s through the
//! batched engine against the scalar runs (`push_slide_3d_mc_8x10s`), and the batched RK4 step
//! alone against the scalar `Rk4` step of the same 8 states in contact (`rk4_step_3d_x8`).
//!
//! The multirotor the same way: push-and-slide samples of the hexacopter370 with its 3-DOF arm
//! (`scenarios/multirotor/push_slide.toml`, the wall's stiffness varied), 8 samples of 2 s
//! (`push_slide_mr_mc_8x2s`).
//!
//! `cargo bench -p aeroarm-sim --bench lanes`

mod common;
mod common3d;

use aeroarm_core::control::Controller;
use aeroarm_core::lanes::F64s;
use aeroarm_core::spatial::control::ShippedController3;
use aeroarm_core::spatial::lanes::{HeldLanes3, PlantLanes3};
use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::{Input3, State3};
use aeroarm_sim::batch::{rk4_step, run_lanes_with, Builds, Isa, LaneFamily, LaneJob, LaneWidth, StepIn};
use aeroarm_sim::integrate::{Integrator, Rk4};
use aeroarm_sim::runner::{Model, NullRecorder, SimData};
use aeroarm_sim::scenario::{set_dotted, Scenario};
use aeroarm_sim::spatial::{Model3, Scenario3};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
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

/// Run `models` of any family with lanes (`width` 1: the scalar path, one after the other).
fn run<F: LaneFamily<N>, C: Controller<F>, const N: usize>(models: &[Model<F, C>], width: usize, isa: Isa) {
    let mut data: Vec<_> = models.iter().map(SimData::new).collect();
    let mut recs: Vec<NullRecorder> = models.iter().map(|_| NullRecorder).collect();
    let mut jobs: Vec<_> =
        models.iter().zip(data.iter_mut()).zip(recs.iter_mut()).map(|((m, d), r)| LaneJob::new(m, d, r)).collect();
    run_lanes_with(&mut jobs, width, isa, &mut |_, _| {});
}

/// The benchmark group `name` of the campaign `models` of any family: every variant, throughput
/// in RK4 steps.
fn campaign_of<F: LaneFamily<N>, C: Controller<F>, const N: usize>(
    c: &mut Criterion<common::ThreadCpuTime>,
    name: &str,
    models: &[Model<F, C>],
) {
    let steps: u64 = models.iter().map(|m| m.sim.steps).sum();
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(steps));
    for (name, width, isa) in variants() {
        g.bench_function(name, |b| b.iter(|| run(models, width, isa)));
    }
    g.finish();
}

fn campaign(c: &mut Criterion<common::ThreadCpuTime>) {
    campaign_of(c, "docking_mc_8x20s", &samples(8, 20.0));
}

/// `n` push-and-slide samples: the wall's position and stiffness spread over their ranges.
fn samples3(n: usize, duration: f64) -> Vec<Model3<ShippedController3>> {
    let path = format!("{}/../../scenarios/3d/push_slide_3d.toml", env!("CARGO_MANIFEST_DIR"));
    let base: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) / n as f64;
            let mut t = base.clone();
            set_dotted(&mut t, "duration", toml::Value::Float(duration)).unwrap();
            set_dotted(&mut t, "contact.stiffness", toml::Value::Float(1000.0 * 3f64.powf(u))).unwrap();
            let wall = [1.1 + 0.02 * (2.0 * u - 1.0), 0.0, 0.0].map(toml::Value::Float);
            set_dotted(&mut t, "contact.wall_point", toml::Value::Array(wall.to_vec())).unwrap();
            Scenario3::from_table(&t, "bench", "bench").unwrap().model()
        })
        .collect()
}

/// `n` multirotor push-and-slide samples: the wall's stiffness spread over its range.
fn samples_mr(n: usize, duration: f64) -> Vec<aeroarm_sim::multirotor::ModelMr> {
    let path = format!("{}/../../scenarios/multirotor/push_slide.toml", env!("CARGO_MANIFEST_DIR"));
    let base: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) / n as f64;
            let mut t = base.clone();
            set_dotted(&mut t, "duration", toml::Value::Float(duration)).unwrap();
            set_dotted(&mut t, "contact.stiffness", toml::Value::Float(1000.0 * 3f64.powf(u))).unwrap();
            aeroarm_sim::multirotor::scenario::ScenarioMr::from_table(&t, &path, "bench").unwrap().model()
        })
        .collect()
}

fn campaign_mr(c: &mut Criterion<common::ThreadCpuTime>) {
    campaign_of(c, "push_slide_mr_mc_8x2s", &samples_mr(8, 2.0));
}

fn campaign3(c: &mut Criterion<common::ThreadCpuTime>) {
    campaign_of(c, "push_slide_3d_mc_8x10s", &samples3(8, 10.0));
}

/// The engine's variants: the scalar path and the lane builds this CPU runs.
fn variants() -> Vec<(&'static str, usize, Isa)> {
    let mut v = vec![("scalar", 1, Isa::Portable), ("portable_4", 4, Isa::Portable), ("baseline_2", 2, Isa::Baseline)];
    if Isa::avx2() {
        v.extend([("avx2_4", 4, Isa::Avx2), ("avx2_8", 8, Isa::Avx2)]);
    }
    v
}

/// One batched RK4 step of `L` of the `plants` and `states` (all in contact), `8 / L` calls.
fn batched<const L: usize>(plants: &[Plant3], states: &[State3], u: &Input3, isa: Isa) -> impl FnMut() -> f64
where
    Builds: LaneWidth<L>,
{
    let groups: Vec<(PlantLanes3<L>, StepIn<HeldLanes3<L>, L, 19>)> = plants
        .chunks(L)
        .zip(states.chunks(L))
        .map(|(ps, xs)| {
            let mut pl = PlantLanes3::<L>::default();
            let mut held = HeldLanes3::<L>::default();
            let mut x = [F64s::splat(0.0); 19];
            for (i, (p, xi)) in ps.iter().zip(xs).enumerate() {
                assert!(pl.set(i, p));
                for (k, v) in u.to_array().iter().enumerate() {
                    held.u[k].0[i] = *v;
                }
                held.in_contact.0[i] = true;
                for k in 0..19 {
                    x[k].0[i] = xi[k];
                }
            }
            (pl, StepIn { x, held, h: F64s::splat(1e-4) })
        })
        .collect();
    move || {
        let mut acc = 0.0;
        for (pl, input) in &groups {
            let out = rk4_step(pl, black_box(input), isa);
            acc += out.x[0].0[0];
        }
        acc
    }
}

/// One build's batched step over the 8 states.
type Step = Box<dyn FnMut() -> f64>;

fn step3(c: &mut Criterion<common::ThreadCpuTime>) {
    let models = samples3(8, 1.0);
    let plants: Vec<Plant3> = models.iter().map(|m| m.plant).collect();
    let states: Vec<State3> = plants
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut x = common3d::general_state(p);
            x[aeroarm_core::spatial::idx3::OMEGA] += 0.01 * i as f64;
            assert!(p.contact_mode(&x));
            x
        })
        .collect();
    let u = Input3 { thrust: 18.7, flap_x: 0.3, flap_y: -0.1, yaw_torque: 0.01, f_m: 0.98, f_l: 0.2, f_e: 0.5 };
    let mut g = c.benchmark_group("rk4_step_3d_x8");
    g.throughput(Throughput::Elements(8));
    g.bench_function("scalar", |b| {
        let systems: Vec<_> = plants.iter().map(|p| common3d::Held3 { plant: p, input: u, loads: None }).collect();
        let mut rk4 = Rk4::new(1e-4);
        b.iter(|| {
            let mut acc = 0.0;
            for (sys, x0) in systems.iter().zip(&states) {
                let (mut x, mut mode) = (*black_box(x0), true);
                rk4.advance(sys, 0.0, 1e-4, &mut x, &mut mode, &mut |_| {}).unwrap();
                acc += x[0];
            }
            acc
        })
    });
    let mut builds: Vec<(&str, Step)> = vec![
        ("portable_4", Box::new(batched::<4>(&plants, &states, &u, Isa::Portable))),
        ("baseline_2", Box::new(batched::<2>(&plants, &states, &u, Isa::Baseline))),
    ];
    if Isa::avx2() {
        builds.push(("avx2_4", Box::new(batched::<4>(&plants, &states, &u, Isa::Avx2))));
        builds.push(("avx2_8", Box::new(batched::<8>(&plants, &states, &u, Isa::Avx2))));
    }
    for (name, f) in builds.iter_mut() {
        g.bench_function(*name, |b| b.iter(&mut *f));
    }
    g.finish();
}

fn config() -> Criterion<common::ThreadCpuTime> {
    common::config(10, Duration::from_millis(500), Duration::from_secs(8))
}

criterion_group! { name = benches; config = config(); targets = campaign, campaign3, step3, campaign_mr }
criterion_main!(benches);
