//! The 3-D plant (`aeroarm_core::spatial::model`) against the planar one: derivative evaluations
//! (free, in contact, with loads and friction) of `Plant3::derivative` and of the planar
//! `Plant::derivative` (full model, prebuilt `BodyFrameSolver`); the 3-D structured solve against
//! the 9x9 Cholesky of the Kane sums; one RK4 step of each plant through
//! `aeroarm_sim::integrate::Rk4` (the same integrator code, guard evaluation included). The
//! states are the docking scenario's, the 3-D one also at a general attitude.
//!
//! `cargo bench -p aeroarm-sim --bench plant3d`

mod common;
mod common3d;

use aeroarm_core::contact::{Friction, Wall};
use aeroarm_core::planar::plant::{Loads, Plant};
use aeroarm_core::spatial::model::{accelerations, accelerations_cholesky, Plant3};
use aeroarm_core::spatial::{from_planar, idx3, Input3, Loads3, Params3, Plane};
use aeroarm_sim::integrate::Rk4;
use aeroarm_sim::runner::HeldInput;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use std::hint::black_box;

/// The docking plant in 3-D (planar inertia on J_yy, J_xx = J_uav, J_zz = 0.03 kg m^2).
fn plant3_of(planar: &Plant) -> Plant3 {
    Plant3 {
        params: Params3::from_planar(&planar.params, [planar.params.uav_inertia, 0.03]),
        wall: Plane::from_planar(&planar.wall),
    }
}

fn derivatives(c: &mut Criterion<common::ThreadCpuTime>) {
    let scn = common::scenario("docking.toml");
    let planar = scn.plant;
    let x2 = common::docking_state(&planar);
    assert!(planar.contact_mode(&x2), "the planar bench state must be in contact");
    let plant3 = plant3_of(&planar);
    let x3_plane = from_planar(&x2);
    let x3 = common3d::general_state(&plant3);
    assert!(plant3.contact_mode(&x3_plane) && plant3.contact_mode(&x3), "the 3-D bench states must be in contact");
    let (u2, u3) = (
        common::hover_input(),
        Input3 { flap_y: -0.1, yaw_torque: 0.01, f_l: 0.2, ..Input3::from_planar(&common::hover_input()) },
    );
    let rough = Friction { viscous: 0.5, coulomb: 0.3, velocity_scale: 1e-3 };
    let planar_rough = Plant { wall: Wall { friction: rough, ..planar.wall }, ..planar };
    let plant3_rough = Plant3 { wall: Plane { friction: rough, ..plant3.wall }, ..plant3 };
    let windy = Loads { uav: [-0.3, 0.1], effector: [0.0, 0.5] };
    let windy3 = Loads3 { uav: [-0.3, 0.2, 0.1], effector: [0.0, 0.1, 0.5] };
    let solver = planar.solver();

    let mut g = c.benchmark_group("derivative3");
    for (name, plant, contact, loads) in [
        ("planar/free", &planar, false, None),
        ("planar/contact", &planar, true, None),
        ("planar/contact_loads_friction", &planar_rough, true, Some(windy)),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                plant.derivative(black_box(&x2), black_box(&u2), black_box(contact), loads.as_ref(), solver.as_ref())
            })
        });
    }
    for (name, plant, x, contact, loads) in [
        ("3d/free", &plant3, &x3, false, None),
        ("3d/contact", &plant3, &x3, true, None),
        ("3d/contact_loads_friction", &plant3_rough, &x3, true, Some(windy3)),
        ("3d_in_plane/contact", &plant3, &x3_plane, true, None),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| plant.derivative(black_box(x), black_box(&u3), black_box(contact), loads.as_ref()))
        });
    }
    g.bench_function("3d/guard", |b| b.iter(|| plant3.guard(black_box(&x3), black_box(true))));
    // Latency: 10 dependent evaluations (x <- x + 1e-6 f(x)), what an RK4 stage chain pays;
    // the figures above are throughput (criterion's iterations overlap).
    g.bench_function("planar/contact_chain10", |b| {
        b.iter(|| {
            let mut x = black_box(x2);
            for _ in 0..10 {
                x += planar.derivative(&x, &u2, true, None, solver.as_ref()) * 1e-6;
            }
            x
        })
    });
    g.bench_function("3d/contact_chain10", |b| {
        b.iter(|| {
            let mut x = black_box(x3);
            for _ in 0..10 {
                x += plant3.derivative(&x, &u3, true, None) * 1e-6;
            }
            x
        })
    });
    g.finish();

    // The solve alone: structured elimination against the 9x9 Cholesky of the Kane sums.
    let p = plant3.params;
    let (fe, fu) = (Vector3::new(-11.0, 0.1, 0.5), Vector3::new(-0.3, 0.2, 0.1));
    let mut g = c.benchmark_group("accelerations3");
    g.bench_function("structured", |b| {
        b.iter(|| accelerations(black_box(&x3), black_box(&u3), black_box(fe), black_box(fu), &p))
    });
    g.bench_function("cholesky_9x9", |b| {
        b.iter(|| accelerations_cholesky(black_box(&x3), black_box(&u3), black_box(fe), black_box(fu), &p))
    });
    g.finish();
}

fn steps(c: &mut Criterion<common::ThreadCpuTime>) {
    let scn = common::scenario("docking.toml");
    let planar = scn.plant;
    let x2_contact = common::docking_state(&planar);
    let x2_free = common::free_state();
    let sys2 = HeldInput::new(&planar, common::hover_input());
    let plant3 = plant3_of(&planar);
    let x3_contact = common3d::general_state(&plant3);
    let mut x3_free = x3_contact;
    x3_free[idx3::P] = 0.0;
    assert!(!plant3.contact_mode(&x3_free));
    let sys3 = common3d::Held3 { plant: &plant3, input: Input3::from_planar(&common::hover_input()), loads: None };
    let mut g = c.benchmark_group("step3");
    for (name, x0, contact) in [("planar_rk4/free", x2_free, false), ("planar_rk4/contact", x2_contact, true)] {
        common::bench_advance(&mut g, name, &Rk4::new(1e-4), &sys2, (x0, contact), 35.0, 35.0 + 1e-4);
    }
    for (name, x0, contact) in [("3d_rk4/free", x3_free, false), ("3d_rk4/contact", x3_contact, true)] {
        common::bench_advance(&mut g, name, &Rk4::new(1e-4), &sys3, (x0, contact), 35.0, 35.0 + 1e-4);
    }
    g.finish();
}

criterion_group! { name = benches; config = common::short(); targets = derivatives, steps }
criterion_main!(benches);
