//! Consistency of the algorithms (the physics tests are in `tests/multibody.rs`).

use super::*;
use nalgebra::Matrix3;

fn box_inertia(m: f64, com: Vector3<f64>) -> Inertia {
    Inertia { mass: m, com, inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.015)) * m }
}

fn chain() -> Multibody {
    let mut t = TreeBuilder::new();
    let base = t.add_link(Some(box_inertia(2.0, Vector3::new(0.01, 0.0, -0.02)))).unwrap();
    let l1 = t.add_link(Some(box_inertia(0.3, Vector3::new(0.0, 0.0, -0.05)))).unwrap();
    let l2 = t.add_link(Some(box_inertia(0.2, Vector3::new(0.1, 0.0, 0.0)))).unwrap();
    let o = Transform::from_xyz_rpy(Vector3::new(0.0, 0.0, -0.1), Vector3::new(0.1, 0.2, 0.3));
    t.add_joint(base, l1, JointSpec::new(JointKind::Revolute, o, Vector3::y())).unwrap();
    let o2 = Transform::from_translation(Vector3::new(0.0, 0.0, -0.1));
    t.add_joint(l1, l2, JointSpec::new(JointKind::Prismatic, o2, Vector3::new(1.0, 0.0, 1.0))).unwrap();
    t.build().unwrap()
}

fn state() -> State {
    let mut s = State {
        base: Transform::from_xyz_rpy(Vector3::new(0.3, -0.2, 1.0), Vector3::new(0.4, -0.3, 1.2)),
        ..State::default()
    };
    s.q[0] = 0.7;
    s.q[1] = -0.05;
    for (i, x) in [0.5, -0.3, 0.2, 1.1, -0.7, 0.4, 0.9, -1.3].iter().enumerate() {
        s.v[i] = *x;
    }
    s
}

#[test]
fn aba_inverts_rnea_and_matches_crba() {
    let mb = chain();
    let s = state();
    let mut tau = DofVector::zeros();
    for (i, x) in [0.3, -1.0, 20.0, 0.1, 0.2, -0.3, 0.05, 1.5].iter().enumerate() {
        tau[i] = *x;
    }
    let a = mb.aba(&s, &tau, &Loads::zero());
    let back = mb.rnea(&s, &a, &Loads::zero());
    let m = mb.crba(&s);
    let h = mb.bias(&s, &Loads::zero());
    let via_m = m * a + h;
    for i in 0..mb.dofs() {
        assert!((back[i] - tau[i]).abs() < 1e-12 * (1.0 + tau[i].abs()), "rnea(aba) row {i}");
        assert!((via_m[i] - tau[i]).abs() < 1e-12 * (1.0 + tau[i].abs()), "M a + h row {i}");
    }
}

#[test]
fn block_inertia_transform_is_the_matrix_product() {
    let x = Transform::from_xyz_rpy(Vector3::new(0.3, -0.1, 0.2), Vector3::new(0.5, -1.0, 2.0));
    let i = box_inertia(0.7, Vector3::new(0.02, -0.03, 0.05)).matrix();
    // an articulated-like (not rigid) symmetric matrix too
    let mut ia = i;
    ia[(0, 4)] += 0.01;
    ia[(4, 0)] += 0.01;
    ia[(1, 1)] -= 0.1;
    for m in [i, ia] {
        let xm = x.motion_matrix();
        let want = xm.transpose() * m * xm;
        let got = spatial::inertia_to_parent(&x, &m);
        assert!((want - got).abs().max() < 1e-14, "{want} {got}");
    }
}
