//! Micro-benchmarks of the per-step work: plant derivative (full and reduced model, with and
//! without contact, with external loads and wall friction, and the Cholesky path loads took
//! before), the full model's closed-form solve against the Cholesky reference, the
//! controller, one RK4 step and one Dormand-Prince step, all at a docking state with the
//! parameters of `scenarios/docking.toml`. Numbers are in docs/performance.md.
//!
//! `cargo bench -p aeroarm-sim --bench hot_path`

mod common;

use aeroarm_core::contact::{Friction, Wall};
use aeroarm_core::planar::plant::{Loads, ModelKind, Plant};
use aeroarm_core::planar::{full_model, reduced_model, Coords};
use aeroarm_sim::integrate::{DormandPrince, Integrator, Rk4};
use aeroarm_sim::runner::HeldInput;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn derivatives(c: &mut Criterion<common::ThreadCpuTime>) {
    let scn = common::scenario("docking.toml");
    let full = scn.plant;
    let reduced = Plant { model: ModelKind::Reduced, ..full };
    let x = common::docking_state(&full);
    assert!(full.contact_mode(&x), "the bench state must be in contact");
    let u = common::hover_input();
    let rough = Friction { viscous: 0.5, coulomb: 0.3, velocity_scale: 1e-3 };
    let full_rough = Plant { wall: Wall { friction: rough, ..full.wall }, ..full };
    let full_viscous = Plant { wall: Wall { friction: Friction { coulomb: 0.0, ..rough }, ..full.wall }, ..full };
    let windy = Loads { uav: [-0.3, 0.1], effector: [0.0, 0.5] };
    let solver = full.solver();
    let mut g = c.benchmark_group("derivative");
    for (name, plant, contact, loads, solver) in [
        ("full/free", &full, false, Loads::ZERO, None),
        ("full/contact", &full, true, Loads::ZERO, None),
        ("full/free_prebuilt", &full, false, Loads::ZERO, solver.as_ref()),
        ("full/contact_prebuilt", &full, true, Loads::ZERO, solver.as_ref()),
        ("full/contact_loads_prebuilt", &full, true, windy, solver.as_ref()),
        ("full/contact_loads_friction_prebuilt", &full_rough, true, windy, solver.as_ref()),
        ("full/contact_loads_viscous_prebuilt", &full_viscous, true, windy, solver.as_ref()),
        ("reduced/free", &reduced, false, Loads::ZERO, None),
        ("reduced/contact", &reduced, true, Loads::ZERO, None),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                plant.derivative(black_box(&x), black_box(&u), black_box(contact), black_box(Some(&loads)), solver)
            })
        });
    }
    // The Cholesky path the runner took for every load before (wind, pushes, friction).
    g.bench_function("full/contact_loads_friction_cholesky", |b| {
        b.iter(|| {
            let x = black_box(&x);
            let (q, qd) = (aeroarm_core::planar::coords(x), aeroarm_core::planar::rates(x));
            let (d, dd) = full_rough.penetration(x);
            let f_c = full_rough.wall.branch_force(d, dd);
            let vy = (aeroarm_core::planar::kinematics::jacobian(&q, full.params.r, full.params.h) * qd)[1];
            let fe = [windy.effector[0] - f_c, windy.effector[1] + rough.force(f_c, vy)];
            let qdd = full_model::accelerations_cholesky(&q, &qd, black_box(&u), fe, windy.uav, &full.params);
            aeroarm_core::planar::state_from(&qd, &qdd)
        })
    });
    // What the plant's derivative costs when the penetration and the dynamics share one sincos
    // (full_model::accelerations_with_wall), for the runner-level proposal in docs/performance.md.
    let wall = full.wall;
    let params = full.params;
    g.bench_function("full/contact_fused", |b| {
        b.iter(|| {
            let x = black_box(&x);
            let (q, qd) = (aeroarm_core::planar::coords(x), aeroarm_core::planar::rates(x));
            let (qdd, _) = full_model::accelerations_with_wall(
                &q,
                &qd,
                black_box(&u),
                wall.x,
                |d, dd| wall.branch_force(d, dd),
                &params,
            );
            aeroarm_core::planar::state_from(&qd, &qdd)
        })
    });
    g.bench_function("full/guard", |b| b.iter(|| full.guard(black_box(&x), black_box(true))));
    g.finish();

    let p = full.params;
    let q = Coords::new(0.75, 1.0, 0.01, 0.0, 0.2);
    let qd = Coords::new(0.01, -0.02, 0.05, 0.0, 0.01);
    let mut g = c.benchmark_group("accelerations");
    let (fe, fu) = ([-1.0, 0.0], [0.0; 2]);
    g.bench_function("full/closed_form", |b| {
        b.iter(|| full_model::accelerations(black_box(&q), black_box(&qd), black_box(&u), black_box(fe), fu, &p))
    });
    g.bench_function("full/cholesky_reference", |b| {
        b.iter(|| {
            full_model::accelerations_cholesky(black_box(&q), black_box(&qd), black_box(&u), black_box(fe), fu, &p)
        })
    });
    let solver = full_model::BodyFrameSolver::new(&p).expect("valid parameters");
    g.bench_function("full/closed_form_prebuilt", |b| {
        b.iter(|| solver.accelerations(black_box(&q), black_box(&qd), black_box(&u), black_box(fe), fu, &p))
    });
    g.bench_function("reduced", |b| {
        b.iter(|| reduced_model::accelerations(black_box(&q), black_box(&u), black_box(fe), fu, &p))
    });
    g.finish();

    // Building blocks: the core's trigonometry (libm, no_std) against std's (the platform libm).
    let mut g = c.benchmark_group("building_blocks");
    g.bench_function("libm_sincos", |b| b.iter(|| libm::sincos(black_box(0.37))));
    g.bench_function("std_sin_cos", |b| b.iter(|| black_box(0.37f64).sin_cos()));
    g.bench_function("libm_atan2", |b| b.iter(|| libm::atan2(black_box(0.37), black_box(18.0))));
    g.bench_function("libm_tanh", |b| b.iter(|| libm::tanh(black_box(0.37))));
    g.bench_function("std_tanh", |b| b.iter(|| black_box(0.37f64).tanh()));
    g.bench_function("core_tanh", |b| b.iter(|| aeroarm_core::math::tanh(black_box(0.37))));
    // Latency: a dependent chain of 100 calls (what a derivative on an RK4 stage chain pays).
    g.bench_function("chain100_libm_tanh", |b| {
        b.iter(|| (0..100).fold(black_box(0.37), |x, _| libm::tanh(x * 3.0) + 0.1))
    });
    g.bench_function("chain100_core_tanh", |b| {
        b.iter(|| (0..100).fold(black_box(0.37), |x, _| aeroarm_core::math::tanh(x * 3.0) + 0.1))
    });
    g.bench_function("chain100_libm_exp", |b| b.iter(|| (0..100).fold(black_box(0.37), |x, _| libm::exp(-x) + 0.1)));
    g.bench_function("chain100_libm_sincos", |b| {
        b.iter(|| (0..100).fold(black_box(0.37), |x, _| libm::sincos(x).0 + 0.1))
    });
    g.bench_function("chain100_div", |b| b.iter(|| (0..100).fold(black_box(0.37), |x, _| 1.0 / x + 0.1)));
    g.finish();
}

fn controller(c: &mut Criterion<common::ThreadCpuTime>) {
    let scn = common::scenario("docking.toml");
    let x = common::docking_state(&scn.plant);
    let reference = scn.reference.reference();
    let r = reference.sample(35.0);
    let ctl = scn.controller;
    let mut g = c.benchmark_group("controller");
    g.bench_function("paper/update", |b| {
        let mut mem = Default::default();
        b.iter(|| ctl.sample(&mut mem, black_box(&x), black_box(&r)))
    });
    g.bench_function("reference/sample", |b| b.iter(|| reference.sample(black_box(35.0))));
    g.finish();
}

fn steps(c: &mut Criterion<common::ThreadCpuTime>) {
    let scn = common::scenario("docking.toml");
    let plant = scn.plant;
    let x0 = common::docking_state(&plant);
    let sys = HeldInput::new(&plant, common::hover_input());
    let mut g = c.benchmark_group("step");
    for (name, contact) in [("rk4/free", false), ("rk4/contact", true)] {
        let x = if contact { x0 } else { common::free_state() };
        common::bench_advance(&mut g, name, &Rk4::new(1e-4), &sys, (x, contact), 35.0, 35.0 + 1e-4);
    }
    // One accepted DP5 step of 1 ms (7 stages, FSAL not reused across calls) at the docking
    // scenario's tolerances.
    let dp = DormandPrince { rtol: 1e-9, atol: 1e-12, max_step: 1e-3, min_step: 1e-14, h: 1e-3 };
    let (mut xp, mut mp) = (x0, true);
    let st = dp.clone().advance(&sys, 35.0, 35.001, &mut xp, &mut mp, &mut |_| {}).expect("dp5 probe");
    eprintln!(
        "dp5 over 1 ms at the bench state: {} accepted, {} rejected, {} evaluations",
        st.steps, st.rejected, st.evaluations
    );
    common::bench_advance(&mut g, "dp5/contact_1ms", &dp, &sys, (x0, true), 35.0, 35.001);
    g.finish();
}

criterion_group! { name = benches; config = common::short(); targets = derivatives, controller, steps }
criterion_main!(benches);
