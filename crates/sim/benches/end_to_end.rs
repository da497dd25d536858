//! The 60 s docking scenario end to end through `aeroarm_sim::runner::run` (RK4 at 1e-4 s, the
//! paper controller at 1 kHz, Kelvin-Voigt wall, 100 Hz rows): with rows dropped (NullRecorder)
//! and written as CSV the way `aeroarm run` writes them. Throughput is in integration steps.
//! `docking_windy_friction_60s` is the same run with wind, gusts, an effector push and wall
//! friction (`scenarios/docking_windy_friction.toml`): every load on the one closed-form path, to
//! compare with `docking_60s/null_recorder`.
//!
//! `cargo bench -p aeroarm-sim --bench end_to_end`

mod common;

use aeroarm_core::control::ControllerMemory;
use aeroarm_core::plant::Plant;
use aeroarm_core::{coords, full_model, kinematics, rates, state_from, Input, State};
use aeroarm_sim::integrate::{HybridSystem, Integrator, Rk4};
use aeroarm_sim::runner::{run, NullRecorder};
use aeroarm_sim::scenario::Scenario;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::time::Duration;

/// Prototype of the runner-level changes proposed in docs/performance.md ("next steps"), kept in
/// the bench so that the proposal has a measured number: the full model with a Kelvin-Voigt wall,
/// monomorphised (no per-evaluation match on model or law), the penetration and the dynamics
/// sharing one sincos (`full_model::accelerations_with_wall`), everything inlinable. Same
/// integrator, same guard, same control and row schedule as `runner::run`.
struct FusedFullKv<'a> {
    plant: &'a Plant,
    stiffness: f64,
    damping: f64,
    input: Input,
}

impl HybridSystem<10> for FusedFullKv<'_> {
    type Mode = bool;
    #[inline(always)]
    fn derivative(&self, _t: f64, x: &State, in_contact: bool) -> State {
        let (q, qd) = (coords(x), rates(x));
        let (k, b) = (self.stiffness, self.damping);
        let force = |d: f64, dd: f64| if in_contact { k * d + b * dd } else { 0.0 };
        let (qdd, _) =
            full_model::accelerations_with_wall(&q, &qd, &self.input, self.plant.wall.x, force, &self.plant.params);
        state_from(&qd, &qdd)
    }
    #[inline(always)]
    fn guard(&self, _t: f64, x: &State, in_contact: bool) -> f64 {
        self.plant.guard(x, in_contact)
    }
    #[inline(always)]
    fn switch(&self, _t: f64, x: &State, in_contact: bool) -> (bool, State) {
        (!in_contact, *x)
    }
}

/// A prototype system, with its held input settable by the loop.
trait Prototype: HybridSystem<10, Mode = bool> {
    fn set_input(&mut self, u: Input);
}
impl Prototype for FusedFullKv<'_> {
    fn set_input(&mut self, u: Input) {
        self.input = u;
    }
}

/// The runner's loop for an RK4 full-model Kelvin-Voigt scenario, rows computed (as `make_row`
/// does: effector position, contact state, reference) and dropped. Returns the final state.
fn kv(scn: &Scenario) -> (f64, f64) {
    let aeroarm_core::contact::ContactLaw::KelvinVoigt { stiffness, damping } = scn.plant.wall.law else {
        panic!("the prototype is for a Kelvin-Voigt wall");
    };
    (stiffness, damping)
}

fn fused(scn: &Scenario) -> FusedFullKv<'_> {
    let (stiffness, damping) = kv(scn);
    FusedFullKv { plant: &scn.plant, stiffness, damping, input: Input::default() }
}

fn prototype_run(scn: &Scenario, mut sys: impl Prototype) -> (State, u64) {
    let (sim, plant, ctl) = (&scn.sim, &scn.plant, &scn.controller);
    let reference = scn.reference.reference();
    let mut rk4 = Rk4::new(sim.step);
    let mut mem = ControllerMemory::default();
    let mut x = scn.initial;
    let mut in_contact = plant.contact_mode(&x);
    let mut checksum = 0.0;
    let mut n = 0u64;
    loop {
        if n.is_multiple_of(sim.steps_per_control) {
            let r = reference.sample((n / sim.steps_per_control) as f64 / scn.rate);
            sys.set_input(ctl.update(&mut mem, &x, &r).input);
        }
        if n.is_multiple_of(sim.steps_per_output) {
            let pe = kinematics::p_e(&coords(&x), plant.params.r, plant.params.h);
            let row_ref = reference.sample((n / sim.steps_per_output) as f64 / sim.output_rate);
            checksum += std::hint::black_box(pe.x + plant.contact_state(&x).force + row_ref.x.value);
        }
        if n >= sim.steps {
            break;
        }
        let n1 = (n / sim.steps_per_control + 1) * sim.steps_per_control;
        let n1 = n1.min(sim.steps);
        rk4.advance(&sys, n as f64 * sim.step, n1 as f64 * sim.step, &mut x, &mut in_contact, &mut |_| {})
            .expect("advance");
        n = n1;
    }
    std::hint::black_box(checksum);
    (x, n)
}

fn docking(c: &mut Criterion<common::ThreadCpuTime>) {
    let scn = common::scenario("docking.toml");
    let mut g = c.benchmark_group("docking_60s");
    g.throughput(Throughput::Elements(scn.sim.steps));
    g.bench_function("null_recorder", |b| {
        b.iter(|| run(&scn, &mut NullRecorder, &mut |_| {}).expect("run"));
    });
    // The prototype must reproduce the runner's trajectory before its speed means anything.
    let reference = run(&scn, &mut NullRecorder, &mut |_| {}).expect("run").final_state;
    // (The "prebuilt solver" prototype is gone: the runner now builds the solver once per run.)
    let diff = (prototype_run(&scn, fused(&scn)).0 - reference).amax();
    assert!(diff < 1e-9, "the fused prototype and the runner disagree by {diff:e}");
    eprintln!("fused prototype vs runner: final states differ by {diff:.1e}");
    g.bench_function("prototype_fused_monomorphic", |b| b.iter(|| prototype_run(&scn, fused(&scn))));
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
    Criterion::default()
        .with_measurement(common::ThreadCpuTime)
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(5))
}

criterion_group! { name = benches; config = config(); targets = docking }
criterion_main!(benches);
