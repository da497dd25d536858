//! The multirotor plant and its allocation against mathematics: energy conservation of free
//! tumbling, the momentum balance under rotor thrust (force and drag torque) and gravity, the
//! layouts against their explicit tables and the allocation's exactness when unsaturated (the
//! rigid-body algorithms themselves are checked in `multibody`'s tests and against Pinocchio).

use aeroarm_core::contact::ContactLaw;
use aeroarm_core::multibody::{Inertia, JointKind, JointSpec, Multibody, Transform, TreeBuilder};
use aeroarm_core::multirotor::model::{ParamsMr, PlantMr};
use aeroarm_core::multirotor::rotors::{allocation_matrix, Allocation, Layout, Rotor};
use aeroarm_core::multirotor::{state_from, InputMr, StateMr, INPUTS, MAX_JOINTS, MAX_ROTORS};
use aeroarm_core::params::Range;
use aeroarm_core::spatial::Plane;
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

use proptest::prelude::*;

/// A small deterministic generator (xorshift) so the random trees are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
}

fn random_inertia(rng: &mut Rng) -> Inertia {
    // principal moments in [0.02, 0.035]: any two sum past the third (a physical body)
    let d = Vector3::new(rng.range(0.02, 0.035), rng.range(0.02, 0.035), rng.range(0.02, 0.035));
    let rot = Rotation3::from_scaled_axis(rng.vec(1.0));
    Inertia {
        mass: rng.range(0.1, 1.0),
        com: rng.vec(0.1),
        inertia: rot.matrix() * Matrix3::from_diagonal(&d) * rot.matrix().transpose(),
    }
}

/// A 6-joint tree with mixed revolute and prismatic joints and a branch (parents of the links
/// 1..6: [0, 1, 2, 1, 4, 0]), gravity `[0, 0, -9.81]`, no damping.
fn random_tree(seed: u64) -> Multibody {
    let mut rng = Rng(seed);
    let mut t = TreeBuilder::new();
    t.add_link(Some(Inertia { mass: 2.0, ..random_inertia(&mut rng) })).unwrap();
    let parents = [0, 1, 2, 1, 4, 0];
    for (j, p) in parents.iter().enumerate() {
        let child = t.add_link(Some(random_inertia(&mut rng))).unwrap();
        let kind = if j % 3 == 1 { JointKind::Prismatic } else { JointKind::Revolute };
        let origin =
            Transform { rotation: *Rotation3::from_scaled_axis(rng.vec(1.0)).matrix(), translation: rng.vec(0.2) };
        t.add_joint(*p, child, JointSpec::new(kind, origin, rng.vec(1.0).normalize())).unwrap();
    }
    t.build().unwrap()
}

fn random_state(rng: &mut Rng, joints: usize) -> StateMr {
    let q: Vec<f64> = (0..joints).map(|_| rng.range(-1.0, 1.0)).collect();
    let qd: Vec<f64> = (0..joints).map(|_| rng.range(-2.0, 2.0)).collect();
    let euler = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-3.0, 3.0)];
    state_from(rng.vec(1.0).into(), euler, &q, rng.vec(1.0).into(), rng.vec(2.0).into(), &qd)
}

fn plant(body: Multibody, rotors: [Rotor; MAX_ROTORS], count: usize) -> PlantMr<ContactLaw> {
    PlantMr {
        params: ParamsMr {
            body,
            rotors,
            rotor_count: count,
            effector: body.link_frame(6).unwrap(),
            effector_offset: Vector3::new(0.05, 0.0, 0.0),
            efforts: [Range::new(-10.0, 10.0); MAX_JOINTS],
        },
        wall: Plane::NONE,
    }
}

fn rk4(p: &PlantMr, x: &StateMr, u: &InputMr, h: f64) -> StateMr {
    let f = |x: &StateMr| p.derivative(x, u, false, None);
    let k1 = f(x);
    let k2 = f(&(x + k1 * (h / 2.0)));
    let k3 = f(&(x + k2 * (h / 2.0)));
    let k4 = f(&(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[test]
fn free_tumbling_conserves_energy() {
    // zero thrust, no damping, gravity on: the total energy is a constant of the motion
    let tree = random_tree(42);
    let p = plant(tree, [Rotor::NONE; MAX_ROTORS], 0);
    let mut rng = Rng(7);
    let mut x = random_state(&mut rng, tree.joints());
    let e0 = p.energy(&x);
    let u = [0.0; INPUTS];
    let h = 1e-3;
    let mut drift: f64 = 0.0;
    for _ in 0..2000 {
        x = rk4(&p, &x, &u, h);
        drift = drift.max((p.energy(&x) - e0).abs() / e0.abs());
    }
    assert!(drift < 1e-8, "relative energy drift over 2 s: {drift:e}");
}

#[test]
fn momentum_rates_equal_the_external_wrench() {
    // with rotor thrusts and gravity: dL/dt = m g0 + R sum T_i a_i and dH_O/dt = sum p x F + n
    let tree = random_tree(3);
    let rotors = Layout::HexX.rotors(0.25, 0.016, Range::new(0.0, 20.0), 0.0);
    let p = plant(tree, rotors, 6);
    let mut rng = Rng(11);
    let x = random_state(&mut rng, tree.joints());
    let mut u = [0.0; INPUTS];
    for (i, v) in u.iter_mut().enumerate().take(6) {
        *v = 3.0 + i as f64;
    }
    for j in 0..tree.joints() {
        u[MAX_ROTORS + j] = 0.3 * j as f64 - 0.5;
    }
    let xd = p.derivative(&x, &u, false, None);
    let eps = 1e-6;
    let (l1, h1) = p.momentum(&(x + xd * eps));
    let (l0, h0) = p.momentum(&(x - xd * eps));
    let (ldot, hdot) = ((l1 - l0) / (2.0 * eps), (h1 - h0) / (2.0 * eps));
    let rot = aeroarm_core::multirotor::rotation(&x);
    let pos = aeroarm_core::multirotor::position(&x);
    let k = p.kinematics(&x);
    let g0 = Vector3::new(0.0, 0.0, -9.81);
    let mut force = g0 * tree.total_mass();
    let mut torque = Vector3::zeros();
    for b in 0..=tree.joints() {
        let i = tree.body_inertia(b);
        torque += k.pose[b].act_point(&i.com).cross(&(g0 * i.mass));
    }
    for (r, t) in rotors.iter().zip(&u).take(6) {
        let f = rot * r.axis * *t;
        force += f;
        torque += (pos + rot * r.position).cross(&f) - rot * r.axis * (r.spin * r.drag * *t);
    }
    assert!((ldot - force).norm() < 1e-6, "dL/dt {ldot} vs {force}");
    assert!((hdot - torque).norm() < 1e-6, "dH/dt {hdot} vs {torque}");
}

#[test]
fn layouts_expand_to_their_explicit_tables() {
    let s = core::f64::consts::FRAC_1_SQRT_2 * 0.2;
    let quad = Layout::QuadX.rotors(0.2, 0.016, Range::new(0.0, 12.0), 0.02);
    let want = [[s, s, 1.0], [-s, s, -1.0], [-s, -s, 1.0], [s, -s, -1.0]];
    for (r, w) in quad.iter().zip(want) {
        assert!((r.position - Vector3::new(w[0], w[1], 0.0)).norm() < 1e-15);
        assert_eq!(
            (r.axis, r.spin, r.drag, r.thrust, r.time_constant),
            (Vector3::z(), w[2], 0.016, Range::new(0.0, 12.0), 0.02)
        );
    }
    let hex = Layout::HexX.rotors(0.3, 0.01, Range::new(0.0, 9.0), 0.0);
    let c = 0.3 * 0.5;
    let y = 0.3 * 3f64.sqrt() / 2.0;
    let want = [[0.3, 0.0, 1.0], [c, y, -1.0], [-c, y, 1.0], [-0.3, 0.0, -1.0], [-c, -y, 1.0], [c, -y, -1.0]];
    for (r, w) in hex.iter().zip(want) {
        assert!((r.position - Vector3::new(w[0], w[1], 0.0)).norm() < 1e-15, "{:?} vs {w:?}", r.position);
        assert_eq!(r.spin, w[2]);
    }
    assert_eq!(hex[6], Rotor::NONE);
}

proptest! {
    /// Allocation reproduces any wrench the rotors can make when no rotor saturates: a wrench
    /// `A T` of thrusts inside the ranges comes back exactly (and as `A T'` in general).
    #[test]
    fn allocation_reproduces_the_commanded_wrench_when_unsaturated(
        t in proptest::collection::vec(2.0f64..10.0, 6), hex in any::<bool>()
    ) {
        let (layout, n) = if hex { (Layout::HexX, 6) } else { (Layout::QuadX, 4) };
        let rotors = layout.rotors(0.25, 0.016, Range::new(0.0, 12.0), 0.0);
        let a = allocation_matrix(&rotors, n);
        let mut tv = nalgebra::SVector::<f64, MAX_ROTORS>::zeros();
        for i in 0..n { tv[i] = t[i]; }
        let w = a * tv;
        let alloc = Allocation::new(&rotors, n);
        let (t2, saturated) = alloc.allocate(&w);
        let back = a * t2;
        prop_assert!((back - w).norm() < 1e-9 * (1.0 + w.norm()), "{back} vs {w}");
        prop_assert!(!saturated || (0..n).any(|i| !(0.0..=12.0).contains(&(alloc.pinv * w)[i])));
    }
}

#[test]
fn allocation_keeps_the_moments_when_the_collective_saturates() {
    let rotors = Layout::QuadX.rotors(0.25, 0.016, Range::new(0.0, 12.0), 0.0);
    let alloc = Allocation::new(&rotors, 4);
    let a = allocation_matrix(&rotors, 4);
    // a collective of 46 N with a roll moment: the least-squares thrusts leave [0, 12]
    let w = Vector6::new(0.0, 0.0, 46.0, 0.4, 0.0, 0.0);
    let (t, sat) = alloc.allocate(&w);
    assert!(sat);
    let back = a * t;
    assert!((back[3] - 0.4).abs() < 1e-9, "roll moment kept: {back}");
    assert!(back[2] < 46.0 && back[2] > 40.0, "collective reduced: {back}");
    assert!((0..4).all(|i| (0.0..=12.0 + 1e-12).contains(&t[i])));
}
