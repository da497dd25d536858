//! The rigid-body model of the multirotor family (`aeroarm_core::multibody` on the URDFs that
//! `aeroarm_sim::urdf` reads), checked against physics and against an independent derivation:
//!
//! - CRBA, RNEA and ABA agree (`M a + h = tau` both ways) on the shipped hexacopter;
//! - the energy's rate (central finite differences along the motion) is the power of the joint
//!   efforts, the damping, the loads and nothing else (gravity is in the energy);
//! - the momentum's rate (finite differences) is the sum of the external wrenches; the joint
//!   efforts are internal and drop out;
//! - free tumbling (g = 0, damping 0, no efforts) conserves the energy to 1e-9 relative over
//!   10 s with RK4, and RK4's convergence order is measured (printed);
//! - the point Jacobian is the derivative of the point's position;
//! - the arm's reaction wrench closes the base's Newton-Euler equation;
//! - a prismatic 3-joint URDF of the 3-D ducted fan (`docs/scenario-contract-3d.md`) gives the
//!   `full-3d` model's accelerations (Kane's equations, `aeroarm_core::spatial::model`) to 1e-9
//!   for the same applied forces: two derivations, Featherstone's and Kane's, agreeing.

use aeroarm_core::multibody::{DofVector, Force, JointVector, Loads, Multibody, State, Transform};
use aeroarm_core::spatial::model::{accelerations, rotation_of};
use aeroarm_core::spatial::rotation::quat_derivative;
use aeroarm_core::spatial::{idx3, Input3, Params3, State3};
use aeroarm_sim::urdf::{load, parse, UrdfModel};
use nalgebra::{Matrix3, SVector, UnitQuaternion, Vector3, Vector4};

/// The integrated state of the hexacopter (3 joints): `[p, quaternion wxyz, q, v_b, omega, qd]`.
type X = SVector<f64, 19>;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::path::Path;

fn hexacopter() -> UrdfModel {
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hexacopter370_flying_arm_3.urdf")).unwrap()
}

fn uniform(rng: &mut Pcg64, a: f64) -> f64 {
    rng.gen_range(-a..a)
}

fn random_rotation(rng: &mut Pcg64) -> Matrix3<f64> {
    let q = Vector4::new(uniform(rng, 1.0), uniform(rng, 1.0), uniform(rng, 1.0), uniform(rng, 1.0));
    rotation_of(&q)
}

fn random_state(rng: &mut Pcg64, mb: &Multibody) -> State {
    let mut s = State {
        base: Transform {
            rotation: random_rotation(rng),
            translation: Vector3::new(uniform(rng, 2.0), uniform(rng, 2.0), uniform(rng, 2.0)),
        },
        ..State::default()
    };
    for j in 0..mb.joints() {
        s.q[j] = uniform(rng, 1.5);
    }
    for i in 0..mb.dofs() {
        s.v[i] = uniform(rng, 2.0);
    }
    s
}

fn random_loads(rng: &mut Pcg64, mb: &Multibody) -> Loads {
    let mut l = Loads::zero();
    for b in 0..=mb.joints() {
        for k in 0..6 {
            l.wrench[b][k] = uniform(rng, 1.0);
        }
    }
    l
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(1e-300)
}

#[test]
fn crba_rnea_aba_agree_on_the_hexacopter() {
    let m = hexacopter();
    let mb = &m.multibody;
    let nv = mb.dofs();
    let mut rng = Pcg64::seed_from_u64(1);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let s = random_state(&mut rng, mb);
        let loads = random_loads(&mut rng, mb);
        let mut tau = DofVector::zeros();
        for i in 0..nv {
            tau[i] = uniform(&mut rng, 3.0);
        }
        let a = mb.aba(&s, &tau, &loads);
        let mm = mb.crba(&s);
        let h = mb.bias(&s, &loads);
        let back = mb.rnea(&s, &a, &loads);
        let via_m = mm * a + h;
        worst = worst.max(rel(&back.as_slice()[..nv], &tau.as_slice()[..nv]));
        worst = worst.max(rel(&via_m.as_slice()[..nv], &tau.as_slice()[..nv]));
        // M is symmetric and its quadratic form is twice the kinetic energy
        assert!((mm - mm.transpose()).abs().max() < 1e-15);
        let t = 0.5 * s.v.dot(&(mm * s.v));
        assert!((t - mb.energy(&s).kinetic).abs() < 1e-13 * t.max(1.0));
    }
    println!("measure: multibody.crba_rnea_aba_worst_residual = {worst:.1e}");
    assert!(worst < 1e-12, "{worst}");
}

/// The state's time derivative along the motion: base pose, joints.
fn advance(s: &State, nu: &DofVector, a: &DofVector, eps: f64, n: usize) -> State {
    // configuration moved along the velocity by eps (first order: the FD is central, the
    // second-order term cancels), velocity along the acceleration
    let w = Vector3::new(nu[3], nu[4], nu[5]) * eps;
    let r = s.base.rotation * UnitQuaternion::from_scaled_axis(w).to_rotation_matrix().into_inner();
    let vb = Vector3::new(nu[0], nu[1], nu[2]);
    let mut out = *s;
    out.base = Transform { rotation: r, translation: s.base.translation + s.base.rotation * vb * eps };
    for j in 0..n {
        out.q[j] += nu[6 + j] * eps;
    }
    out.v += a * eps;
    out
}

#[test]
fn energy_rate_is_the_power_of_efforts_damping_and_loads() {
    let m = hexacopter();
    let mb = &m.multibody;
    let n = mb.joints();
    let mut rng = Pcg64::seed_from_u64(2);
    let effector = m.frame("flying_arm_3__gripper").unwrap();
    for _ in 0..20 {
        let s = random_state(&mut rng, mb);
        let mut efforts = JointVector::zeros();
        for j in 0..n {
            efforts[j] = uniform(&mut rng, 1.0);
        }
        // a wall's push on the effector (inertial) and a rotor-like force and torque on the base
        let kin = mb.kinematics(&s);
        let mut loads = Loads::zero();
        let fe = Vector3::new(uniform(&mut rng, 2.0), uniform(&mut rng, 2.0), uniform(&mut rng, 2.0));
        loads.add_inertial_force(&kin, &effector, &Vector3::zeros(), &fe);
        let fr = Vector3::new(0.0, 0.0, 5.0);
        let at = Vector3::new(0.16, 0.09, 0.05);
        loads.add_force(&mb.base_frame(), &at, &fr);
        let tz = Vector3::new(0.0, 0.0, 0.3);
        loads.add_torque(&mb.base_frame(), &tz);
        let a = mb.forward_dynamics(&s, &efforts, &loads);
        let e = |st: &State| mb.energy(st).total();
        let fd = |eps: f64| (e(&advance(&s, &s.v, &a, eps, n)) - e(&advance(&s, &s.v, &a, -eps, n))) / (2.0 * eps);
        // Richardson: the central difference's eps^2 term is large here (the light last link
        // accelerates at ~1e4 rad/s^2), so extrapolate it away
        let rate = (4.0 * fd(5e-5) - fd(1e-4)) / 3.0;
        // the power of every applied force
        let qd = s.qd();
        let mut power = 0.0;
        for j in 0..n {
            power += (efforts[j] - mb.damping()[j] * qd[j]) * qd[j];
        }
        power += fe.dot(&mb.point_velocity(&kin, &effector, &Vector3::zeros()));
        let base_point_v = mb.point_velocity(&kin, &mb.base_frame(), &at);
        power += (s.base.rotation * fr).dot(&base_point_v);
        power += tz.dot(&s.omega());
        assert!((rate - power).abs() < 1e-9 * (1.0 + power.abs()), "dE/dt = {rate}, power = {power}");
    }
}

#[test]
fn momentum_rate_is_the_external_wrench() {
    let m = hexacopter();
    let mb = &m.multibody;
    let n = mb.joints();
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..20 {
        let s = random_state(&mut rng, mb);
        let loads = random_loads(&mut rng, mb);
        let mut tau = DofVector::zeros();
        for i in 0..mb.dofs() {
            tau[i] = uniform(&mut rng, 2.0);
        }
        let a = mb.aba(&s, &tau, &loads);
        let eps = 1e-5;
        let rate =
            (mb.momentum(&advance(&s, &s.v, &a, eps, n)) - mb.momentum(&advance(&s, &s.v, &a, -eps, n))) / (2.0 * eps);
        let base: Force = tau.fixed_rows::<6>(0).into_owned();
        let w = mb.external_wrench(&s, &loads, &base);
        // (the joint rows of tau are nonzero and absent from the wrench: efforts are internal)
        assert!((rate - w).norm() < 1e-7 * (1.0 + w.norm()), "rate {rate} vs wrench {w}");
    }
}

fn pack(s: &State, n: usize) -> X {
    assert_eq!(2 * n + 13, 19);
    let mut x = X::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&s.base.translation);
    let uq = UnitQuaternion::from_matrix(&s.base.rotation);
    x[3] = uq.w;
    x[4] = uq.i;
    x[5] = uq.j;
    x[6] = uq.k;
    for j in 0..n {
        x[7 + j] = s.q[j];
    }
    for i in 0..6 + n {
        x[7 + n + i] = s.v[i];
    }
    x
}

fn unpack(x: &X, n: usize) -> State {
    let mut s = State::default();
    let q = Vector4::new(x[3], x[4], x[5], x[6]);
    s.base = Transform { rotation: rotation_of(&q), translation: Vector3::new(x[0], x[1], x[2]) };
    for j in 0..n {
        s.q[j] = x[7 + j];
    }
    for i in 0..6 + n {
        s.v[i] = x[7 + n + i];
    }
    s
}

fn derivative(mb: &Multibody, x: &X) -> X {
    let n = mb.joints();
    let s = unpack(x, n);
    let a = mb.forward_dynamics(&s, &JointVector::zeros(), &Loads::zero());
    let mut dx = X::zeros();
    dx.fixed_rows_mut::<3>(0).copy_from(&s.p_dot());
    let q = Vector4::new(x[3], x[4], x[5], x[6]);
    dx.fixed_rows_mut::<4>(3).copy_from(&quat_derivative(&q, &s.omega()));
    for j in 0..n {
        dx[7 + j] = s.v[6 + j];
    }
    for i in 0..6 + n {
        dx[7 + n + i] = a[i];
    }
    dx
}

fn rk4(mb: &Multibody, x0: &X, dt: f64, steps: usize) -> X {
    let mut x = *x0;
    for _ in 0..steps {
        let k1 = derivative(mb, &x);
        let k2 = derivative(mb, &(x + k1 * (dt / 2.0)));
        let k3 = derivative(mb, &(x + k2 * (dt / 2.0)));
        let k4 = derivative(mb, &(x + k3 * dt));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    x
}

fn tumbling() -> (Multibody, State) {
    let mut mb = hexacopter().multibody;
    mb.gravity = Vector3::zeros();
    mb.set_damping(&JointVector::zeros());
    let mut s = State {
        base: Transform::from_xyz_rpy(Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.3, -0.2, 0.5)),
        ..State::default()
    };
    s.q[0] = 0.4;
    s.q[1] = -0.6;
    s.q[2] = 0.9;
    let v = [0.3, -0.2, 0.1, 2.0, -1.5, 3.0, 4.0, -5.0, 6.0];
    for (i, x) in v.iter().enumerate() {
        s.v[i] = *x;
    }
    (mb, s)
}

#[test]
fn free_tumbling_conserves_energy_and_rk4_is_fourth_order() {
    let (mb, s) = tumbling();
    let n = mb.joints();
    let x0 = pack(&s, n);
    let e0 = mb.energy(&s).total();
    // 10 s at dt = 1e-3 (10 000 RK4 steps, 40 000 ABA calls)
    let dt = 1e-3;
    let mut x = x0;
    let mut drift = 0.0f64;
    for _ in 0..100 {
        x = rk4(&mb, &x, dt, 100);
        drift = drift.max((mb.energy(&unpack(&x, n)).total() - e0).abs() / e0);
    }
    println!("measure: multibody.tumbling_10s_rk4_dt1e-3_energy_drift = {drift:.1e}");
    assert!(drift < 1e-9, "{drift}");
    // the momentum too (no external force at all)
    let h0 = mb.momentum(&s);
    let h1 = mb.momentum(&unpack(&x, n));
    assert!((h1 - h0).norm() < 1e-9 * h0.norm(), "{h0} -> {h1}");
    // convergence order over 1 s: differences of successive halvings of the step
    let t = 1.0;
    let runs: Vec<_> = [1e-2, 5e-3, 2.5e-3].iter().map(|&h| rk4(&mb, &x0, h, (t / h).round() as usize)).collect();
    let e1 = (runs[0] - runs[1]).norm();
    let e2 = (runs[1] - runs[2]).norm();
    let order = (e1 / e2).log2();
    let energy_err: Vec<f64> = runs.iter().map(|x| (mb.energy(&unpack(x, n)).total() - e0).abs() / e0).collect();
    println!("measure: multibody.rk4_observed_order = {order:.2}");
    println!(
        "measure: multibody.rk4_energy_error_1s_dt_1e-2_5e-3_2.5e-3 = {:.1e} {:.1e} {:.1e}",
        energy_err[0], energy_err[1], energy_err[2]
    );
    assert!((3.7..4.3).contains(&order), "order {order}");
}

#[test]
fn point_jacobian_is_the_derivative_of_the_point() {
    let m = hexacopter();
    let mb = &m.multibody;
    let n = mb.joints();
    let f = m.frame("flying_arm_3__gripper").unwrap();
    let off = Vector3::new(0.01, -0.02, 0.03);
    let mut rng = Pcg64::seed_from_u64(5);
    for _ in 0..20 {
        let s = random_state(&mut rng, mb);
        let kin = mb.kinematics(&s);
        let jac = mb.point_jacobian(&kin, &f, &off);
        let v = jac * s.v;
        assert!((v - mb.point_velocity(&kin, &f, &off)).norm() < 1e-13);
        let eps = 1e-6;
        let pos = |st: &State| mb.point_position(&mb.kinematics(st), &f, &off);
        let fd = (pos(&advance(&s, &s.v, &DofVector::zeros(), eps, n))
            - pos(&advance(&s, &s.v, &DofVector::zeros(), -eps, n)))
            / (2.0 * eps);
        assert!((fd - v).norm() < 1e-8, "{fd} vs {v}");
        // J^T f: the efforts that balance a static effector force are the RNEA's joint rows
        // at rest without gravity
        let mut mb0 = *mb;
        mb0.gravity = Vector3::zeros();
        let mut s0 = s;
        s0.v = DofVector::zeros();
        let fe = Vector3::new(1.0, -2.0, 0.5);
        let mut loads = Loads::zero();
        loads.add_inertial_force(&mb0.kinematics(&s0), &f, &off, &fe);
        let tau = mb0.rnea(&s0, &DofVector::zeros(), &loads);
        let jt = mb0.point_jacobian(&mb0.kinematics(&s0), &f, &off).transpose() * fe;
        for i in 0..6 + n {
            assert!((tau[i] + jt[i]).abs() < 1e-12, "row {i}: {} vs {}", tau[i], -jt[i]);
        }
    }
}

#[test]
fn arm_reaction_closes_the_base_equation() {
    let m = hexacopter();
    let mb = &m.multibody;
    let n = mb.joints();
    let mut rng = Pcg64::seed_from_u64(6);
    for _ in 0..20 {
        let s = random_state(&mut rng, mb);
        let loads = random_loads(&mut rng, mb);
        let mut tau = DofVector::zeros();
        for i in 0..6 + n {
            tau[i] = uniform(&mut rng, 2.0);
        }
        let a = mb.aba(&s, &tau, &loads);
        let base_a = a.fixed_rows::<6>(0).into_owned();
        let qdd = a.fixed_rows::<12>(6).into_owned();
        let r = mb.arm_reaction(&s, &base_a, &qdd, &loads);
        for j in 0..n {
            assert!((r.efforts[j] - tau[6 + j]).abs() < 1e-11, "joint {j}");
        }
        // the base alone: I_0 (a_0 - g_b) + v_0 x* I_0 v_0 = f_ext_0 + tau_0 + arm wrench
        let i0 = mb.body_inertia(0);
        let g = s.base.rotation.transpose() * mb.gravity;
        let mut a0 = base_a;
        for k in 0..3 {
            a0[k] -= g[k];
        }
        let v0 = s.v.fixed_rows::<6>(0).into_owned();
        let lhs = i0.apply(&a0) + aeroarm_core::multibody::spatial::cross_force(&v0, &i0.apply(&v0));
        let rhs = loads.wrench[0] + tau.fixed_rows::<6>(0) + r.wrench;
        assert!((lhs - rhs).norm() < 1e-11 * (1.0 + rhs.norm()), "{lhs} vs {rhs}");
    }
    // at rest, arm straight down, no acceleration: the wrench is the arm's weight at its c.g.
    let s = State::default();
    let r = mb.arm_reaction(&s, &Force::zeros(), &JointVector::zeros(), &Loads::zero());
    let arm_mass = mb.total_mass() - mb.body_inertia(0).mass;
    assert!((r.wrench[2] + arm_mass * 9.81).abs() < 1e-12, "{}", r.wrench);
}

/// The 3-D ducted fan as a URDF: the UAV at the base origin (its c.g.), d_m along z_b from
/// `[r, 0, -h]`, then a massless lateral stage d_l along y_b, then d_e along x_b; the link's
/// point mass at O_m, the effector's at O_e, the rigid inertias rotating with the body.
fn ducted_fan_urdf(p: &Params3) -> String {
    let inertial = |m: f64, j: [f64; 3]| {
        format!(
            r#"<inertial><mass value="{m:e}"/><inertia ixx="{:e}" ixy="0" ixz="0" iyy="{:e}" iyz="0" izz="{:e}"/></inertial>"#,
            j[0], j[1], j[2]
        )
    };
    format!(
        r#"<robot name="ducted_fan_3d">
  <link name="uav">{}</link>
  <link name="link">{}</link>
  <link name="lateral"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="effector">{}</link>
  <joint name="d_m" type="prismatic"><origin xyz="{:e} 0 {:e}"/><parent link="uav"/><child link="link"/><axis xyz="0 0 1"/></joint>
  <joint name="d_l" type="prismatic"><parent link="link"/><child link="lateral"/><axis xyz="0 1 0"/></joint>
  <joint name="d_e" type="prismatic"><parent link="lateral"/><child link="effector"/><axis xyz="1 0 0"/></joint>
</robot>
"#,
        inertial(p.uav_mass, p.uav_inertia),
        inertial(p.link_mass, p.link_inertia),
        inertial(p.effector_mass, p.effector_inertia),
        p.r,
        -p.h
    )
}

#[test]
fn the_ducted_fan_urdf_gives_the_full_3d_model() {
    let mut rng = Pcg64::seed_from_u64(7);
    let mut worst = 0.0f64;
    for case in 0..20 {
        let mut p = Params3::TABLE_I;
        if case > 0 {
            // other vehicles of the same geometry
            p.uav_mass = rng.gen_range(0.5..3.0);
            let (jx, jy) = (rng.gen_range(0.01..0.05), rng.gen_range(0.01..0.05));
            p.uav_inertia = [jx, jy, rng.gen_range((jx - jy).abs() + 1e-3..jx + jy)];
            p.link_mass = rng.gen_range(0.01..0.3);
            let (lx, ly) = (rng.gen_range(1e-5..1e-3), rng.gen_range(1e-5..1e-3));
            p.link_inertia = [lx, ly, rng.gen_range((lx - ly).abs() + 1e-6..lx + ly)];
            p.effector_mass = rng.gen_range(0.02..0.3);
            let (ex, ey) = (rng.gen_range(1e-5..1e-3), rng.gen_range(1e-5..1e-3));
            p.effector_inertia = [ex, ey, rng.gen_range((ex - ey).abs() + 1e-6..ex + ey)];
            p.r = rng.gen_range(0.0..0.3);
            p.h = rng.gen_range(-0.1..0.2);
            p.c = rng.gen_range(0.0..0.3);
        }
        let m = parse(&ducted_fan_urdf(&p), "ducted_fan_3d.urdf").unwrap();
        let mut mb = m.multibody;
        mb.gravity = Vector3::new(0.0, 0.0, -p.gravity);
        let eff = m.link_names.iter().position(|l| l == "effector").unwrap();
        let eff = mb.link_frame(eff).unwrap();
        for _ in 0..10 {
            let mut x = State3::zeros();
            for i in 0..idx3::N {
                x[i] = uniform(&mut rng, 1.0);
            }
            let qn = x.fixed_rows::<4>(idx3::QUAT).normalize();
            x.fixed_rows_mut::<4>(idx3::QUAT).copy_from(&qn);
            let u = Input3::from_array([
                rng.gen_range(0.0..30.0),
                uniform(&mut rng, 3.0),
                uniform(&mut rng, 3.0),
                uniform(&mut rng, 0.5),
                uniform(&mut rng, 2.0),
                uniform(&mut rng, 2.0),
                uniform(&mut rng, 2.0),
            ]);
            let fe = Vector3::new(uniform(&mut rng, 5.0), uniform(&mut rng, 5.0), uniform(&mut rng, 5.0));
            let fp = Vector3::new(uniform(&mut rng, 2.0), uniform(&mut rng, 2.0), uniform(&mut rng, 2.0));
            let kane = accelerations(&x, &u, fe, fp, &p);

            // the same state, forces and inputs on the URDF tree
            let r = rotation_of(&x.fixed_rows::<4>(idx3::QUAT).into_owned());
            let d = x.fixed_rows::<3>(idx3::JOINTS);
            let dd = x.fixed_rows::<3>(idx3::JOINT_RATES);
            let mut q = JointVector::zeros();
            let mut qd = JointVector::zeros();
            for j in 0..3 {
                q[j] = d[j];
                qd[j] = dd[j];
            }
            let s = State::from_contract(
                x.fixed_rows::<3>(idx3::P).into_owned(),
                r,
                &q,
                x.fixed_rows::<3>(idx3::V).into_owned(),
                x.fixed_rows::<3>(idx3::OMEGA).into_owned(),
                &qd,
            );
            let kin = mb.kinematics(&s);
            let mut loads = Loads::zero();
            // thrust along z_b at p, flaps along x_b, y_b at [0, 0, -c], yaw torque about z_b
            loads.add_force(&mb.base_frame(), &Vector3::zeros(), &Vector3::new(0.0, 0.0, u.thrust));
            loads.add_force(&mb.base_frame(), &Vector3::new(0.0, 0.0, -p.c), &Vector3::new(u.flap_x, u.flap_y, 0.0));
            loads.add_torque(&mb.base_frame(), &Vector3::new(0.0, 0.0, u.yaw_torque));
            loads.add_inertial_force(&kin, &mb.base_frame(), &Vector3::zeros(), &fp);
            loads.add_inertial_force(&kin, &eff, &Vector3::zeros(), &fe);
            let mut efforts = JointVector::zeros();
            efforts[0] = u.f_m;
            efforts[1] = u.f_l;
            efforts[2] = u.f_e;
            let a = mb.forward_dynamics(&s, &efforts, &loads);
            let p_ddot = mb.p_ddot(&s, &a);
            let ours = [p_ddot[0], p_ddot[1], p_ddot[2], a[3], a[4], a[5], a[6], a[7], a[8]];
            let theirs = kane.to_speeds();
            let e = rel(&ours, theirs.as_slice());
            worst = worst.max(e);
        }
    }
    println!("measure: multibody.ducted_fan_urdf_vs_full3d_worst = {worst:.1e}");
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn the_shipped_ducted_fan_urdf_is_table_i() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/ducted_fan_3d.urdf");
    let shipped = std::fs::read_to_string(&path).unwrap();
    let m = parse(&shipped, "ducted_fan_3d.urdf").unwrap();
    let g = parse(&ducted_fan_urdf(&Params3::TABLE_I), "generated").unwrap();
    assert_eq!(m.joint_names, ["d_m", "d_l", "d_e"]);
    let (a, b) = (&m.multibody, &g.multibody);
    assert!((a.total_mass() - Params3::TABLE_I.total_mass()).abs() < 1e-15);
    for body in 0..=3 {
        assert_eq!(a.body_inertia(body), b.body_inertia(body), "body {body}");
    }
    for j in 0..3 {
        assert_eq!(a.origin(j), b.origin(j));
        assert_eq!(a.axis(j), b.axis(j));
    }
}
