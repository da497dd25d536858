//! The multirotor family's rigid-body model (`aeroarm_core::multibody`) on the shipped
//! hexacopter370 + 3-DOF arm (`models/hexacopter370_flying_arm_3.urdf`, 9 generalized
//! velocities): the plant's state derivative as the integrator calls it (`PlantMr::derivative`
//! of `scenarios/multirotor/hover_arm_sweep_ff.toml`: six rotors' thrusts and drag torques, joint
//! efforts and damping, ABA, the quaternion's rate; and the same in contact with a wall, which
//! adds the effector's kinematics and the contact force), the forward dynamics with loads built
//! by hand (ABA with damping, six rotor forces and torques on the base, a contact force on the
//! gripper), and for comparison ABA alone, the CRBA mass matrix, its joint diagonal, RNEA, the
//! kinematics and the arm's reaction wrench. Thread CPU time on one core; the state is a general
//! one (attitude off every axis, every rate non-zero).
//!
//! `cargo bench -p aeroarm-sim --bench multibody`

mod common;
mod common_mr;

use aeroarm_core::multibody::{DofVector, Force, JointVector, Loads, State, Transform};
use aeroarm_core::spatial::Plane;
use aeroarm_sim::urdf::load;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion<common::ThreadCpuTime>) {
    let m = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hexacopter370_flying_arm_3.urdf")).unwrap();
    let mb = m.multibody;
    let gripper = m.frame("flying_arm_3__gripper").unwrap();
    let mut s = State {
        base: Transform::from_xyz_rpy(Vector3::new(0.5, -0.2, 1.5), Vector3::new(0.1, -0.05, 0.3)),
        ..State::default()
    };
    for (j, q) in [0.3, -0.4, 0.5].iter().enumerate() {
        s.q[j] = *q;
    }
    for (i, v) in [0.1, -0.05, 0.02, 0.3, -0.2, 0.1, 0.5, -0.4, 0.3].iter().enumerate() {
        s.v[i] = *v;
    }
    let efforts = JointVector::from_fn(|j, _| [0.2, -0.1, 0.05].get(j).copied().unwrap_or(0.0));
    // six rotors (the hex-x layout of the URDF's rotor links), thrust along z_b and drag torque
    let rotors: Vec<(Vector3<f64>, f64)> = (0..6)
        .map(|i| {
            let a = std::f64::consts::PI / 6.0 + i as f64 * std::f64::consts::PI / 3.0;
            (Vector3::new(0.185 * a.cos(), 0.185 * a.sin(), 0.05), if i % 2 == 0 { 1.0 } else { -1.0 })
        })
        .collect();
    let contact = Vector3::new(-3.0, 0.2, 0.1);
    let loads_of = |s: &State| {
        let kin = mb.kinematics(s);
        let mut l = Loads::zero();
        let base = mb.base_frame();
        for (p, spin) in &rotors {
            let t = 4.2;
            l.add_force(&base, p, &Vector3::new(0.0, 0.0, t));
            l.add_torque(&base, &Vector3::new(0.0, 0.0, -spin * 0.016 * t));
        }
        l.add_inertial_force(&kin, &gripper, &Vector3::zeros(), &contact);
        l
    };
    let mut g = c.benchmark_group("multibody_hexacopter370_arm3");
    // the plant's derivative at the same state (examples/mr_step.rs counts its instructions)
    let plant = common_mr::scenario("hover_arm_sweep_ff.toml").plant();
    let (x, u) = (common_mr::general_state(), common_mr::general_input());
    g.bench_function("plant_derivative", |b| b.iter(|| plant.derivative(black_box(&x), black_box(&u), false, None)));
    // in contact: a Kelvin-Voigt wall through the effector point, 1 mm deep
    let (p_e, _) = plant.effector(&x);
    let n = Vector3::new(-1.0, 0.0, 0.0);
    let wall = Plane { point: p_e + n * 1e-3, normal: n, ..common_mr::scenario("docking_wall.toml").wall };
    let touching = aeroarm_core::multirotor::model::PlantMr { wall, ..plant };
    g.bench_function("plant_derivative_in_contact", |b| {
        b.iter(|| touching.derivative(black_box(&x), black_box(&u), true, None))
    });
    g.bench_function("forward_dynamics_with_loads", |b| {
        b.iter(|| {
            let s = black_box(&s);
            let l = loads_of(s);
            mb.forward_dynamics(s, black_box(&efforts), &l)
        })
    });
    let loads = loads_of(&s);
    let mut tau = DofVector::zeros();
    tau.fixed_rows_mut::<12>(6).copy_from(&efforts);
    g.bench_function("aba", |b| b.iter(|| mb.aba(black_box(&s), black_box(&tau), black_box(&loads))));
    g.bench_function("crba", |b| b.iter(|| mb.crba(black_box(&s))));
    g.bench_function("joint_inertias", |b| b.iter(|| mb.joint_inertias(black_box(&s))));
    let a = mb.aba(&s, &tau, &loads);
    g.bench_function("rnea", |b| b.iter(|| mb.rnea(black_box(&s), black_box(&a), black_box(&loads))));
    g.bench_function("kinematics", |b| b.iter(|| mb.kinematics(black_box(&s))));
    g.bench_function("arm_reaction", |b| {
        b.iter(|| mb.arm_reaction(black_box(&s), black_box(&Force::zeros()), black_box(&JointVector::zeros()), &loads))
    });
    g.finish();
}

criterion_group! { name = benches; config = common::short(); targets = bench }
criterion_main!(benches);
