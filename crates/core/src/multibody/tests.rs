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

/// A tree whose joints take every shortcut (coordinate axes x, y, z; origins with and without
/// rotation; revolute, continuous, prismatic) and one that takes none (a skewed axis).
fn shortcut_tree() -> Multibody {
    let mut t = TreeBuilder::new();
    let base = t.add_link(Some(box_inertia(2.0, Vector3::new(0.01, 0.0, -0.02)))).unwrap();
    let mut links = [0; 5];
    for (i, l) in links.iter_mut().enumerate() {
        *l = t.add_link(Some(box_inertia(0.1 + 0.05 * i as f64, Vector3::new(0.03, -0.01, 0.02)))).unwrap();
    }
    let turned = Transform::from_xyz_rpy(Vector3::new(0.0, 0.02, -0.1), Vector3::new(0.3, -0.2, 0.1));
    let plain = Transform::from_translation(Vector3::new(0.1, 0.0, 0.0));
    let joints = [
        (base, links[0], JointKind::Revolute, turned, Vector3::z()),
        (links[0], links[1], JointKind::Continuous, plain, Vector3::x()),
        (links[1], links[2], JointKind::Prismatic, turned, Vector3::y()),
        (links[0], links[3], JointKind::Revolute, plain, Vector3::y()),
        (links[3], links[4], JointKind::Revolute, turned, Vector3::new(0.2, -0.5, 1.0)),
    ];
    for (p, c, kind, o, axis) in joints {
        t.add_joint(p, c, JointSpec::new(kind, o, axis)).unwrap();
    }
    t.build().unwrap()
}

#[test]
fn shortcuts_give_the_general_numbers() {
    // the coordinate-axis and plain-origin shortcuts skip products by exact zeros and ones:
    // the same numbers as the general path, bit for bit
    let fast = shortcut_tree();
    let general = fast.without_shortcuts();
    assert_eq!(fast.unit_row[..5], [5, 3, 1, 4, GENERAL_AXIS]);
    assert_eq!(fast.plain_origin[..5], [false, true, false, true, false]);
    let mut s = state();
    for (j, q) in [0.7, -1.1, 0.05, 2.0, -0.4].iter().enumerate() {
        s.q[j] = *q;
    }
    for (i, v) in [0.5, -0.3, 0.2, 1.1, -0.7, 0.4, 0.9, -1.3, 0.2, 0.6, -0.8].iter().enumerate() {
        s.v[i] = *v;
    }
    let mut tau = DofVector::zeros();
    for (i, x) in [0.3, -1.0, 20.0, 0.1, 0.2, -0.3, 0.05, 1.5, -0.2, 0.4, 0.1].iter().enumerate() {
        tau[i] = *x;
    }
    let mut loads = Loads::zero();
    loads.wrench[2] = Force::new(0.1, -0.2, 0.3, 0.01, 0.02, -0.03);
    for j in 0..5 {
        let (a, b) = (fast.joint_transform(j, s.q[j]), general.joint_transform(j, s.q[j]));
        assert!(a.rotation == b.rotation && a.translation == b.translation, "joint {j}");
    }
    let a = fast.aba(&s, &tau, &loads);
    assert_eq!(a, general.aba(&s, &tau, &loads));
    assert_eq!(fast.rnea(&s, &a, &loads), general.rnea(&s, &a, &loads));
    let m = fast.crba(&s);
    assert_eq!(m, general.crba(&s));
    let d = fast.joint_inertias(&s);
    assert_eq!(d, general.joint_inertias(&s));
    for j in 0..5 {
        assert_eq!(d[j], m[(6 + j, 6 + j)], "joint_inertias is crba's diagonal");
    }
    // and the algorithms still agree with one another on this tree
    let back = fast.rnea(&s, &a, &loads);
    for i in 0..fast.dofs() {
        assert!((back[i] - tau[i]).abs() < 1e-12 * (1.0 + tau[i].abs()), "rnea(aba) row {i}");
    }
}

#[test]
fn every_tree_size_takes_the_same_path() {
    // the per-body arrays are sized to the tree (4, 8 or MAX_BODIES entries): a chain of n
    // joints gives the same numbers whichever size holds it
    for n in [1, 3, 4, 7, 8, MAX_JOINTS] {
        let mut t = TreeBuilder::new();
        let mut prev = t.add_link(Some(box_inertia(2.0, Vector3::new(0.01, 0.0, -0.02)))).unwrap();
        for i in 0..n {
            let l = t.add_link(Some(box_inertia(0.2, Vector3::new(0.05, 0.0, 0.01)))).unwrap();
            let axis = [Vector3::z(), Vector3::y(), Vector3::new(1.0, 1.0, 0.0)][i % 3];
            let o = Transform::from_xyz_rpy(Vector3::new(0.1, 0.0, 0.0), Vector3::new(0.1 * i as f64, 0.0, 0.2));
            t.add_joint(prev, l, JointSpec::new(JointKind::Revolute, o, axis)).unwrap();
            prev = l;
        }
        let mb = t.build().unwrap();
        let mut s = state();
        for j in 0..n {
            s.q[j] = 0.3 - 0.1 * j as f64;
            s.v[6 + j] = 0.2 * j as f64 - 0.5;
        }
        let tau = DofVector::from_fn(|i, _| if i < mb.dofs() { 0.1 * i as f64 - 0.4 } else { 0.0 });
        let a = mb.aba(&s, &tau, &Loads::zero());
        assert_eq!(a, mb.aba_in::<MAX_BODIES>(&s, &tau, &Loads::zero()), "n = {n}");
        let back = mb.rnea(&s, &a, &Loads::zero());
        for i in 0..mb.dofs() {
            assert!((back[i] - tau[i]).abs() < 1e-11 * (1.0 + tau[i].abs()), "n = {n}, row {i}");
        }
    }
}

#[test]
fn point_force_path_is_kinematics_then_forward_dynamics() {
    let mb = shortcut_tree();
    let mut s = state();
    for (j, q) in [0.7, -1.1, 0.05, 2.0, -0.4].iter().enumerate() {
        s.q[j] = *q;
        s.v[6 + j] = 0.3 * j as f64 - 0.5;
    }
    let efforts = JointVector::from_fn(|j, _| if j < 5 { 0.1 - 0.05 * j as f64 } else { 0.0 });
    let mut loads = Loads::zero();
    loads.wrench[0] = Force::new(0.0, 0.0, 25.0, 0.1, -0.1, 0.02);
    let offset = Vector3::new(0.02, -0.01, 0.05);
    for body in [0, 2, 5] {
        let frame = Frame {
            body,
            placement: Transform::from_xyz_rpy(Vector3::new(0.01, 0.0, 0.03), Vector3::new(0.2, 0.1, 0.0)),
        };
        let kin = mb.kinematics(&s);
        let (p, v) = (mb.point_position(&kin, &frame, &offset), mb.point_velocity(&kin, &frame, &offset));
        let f = Vector3::new(-3.0, 0.5 * v[1], p[2]);
        let mut l = loads;
        l.add_inertial_force(&kin, &frame, &offset, &f);
        let want = mb.forward_dynamics(&s, &efforts, &l);
        let mut seen = None;
        let got = mb.forward_dynamics_with_point_force(&s, &efforts, &loads, &frame, &offset, |p, v| {
            seen = Some((*p, *v));
            Vector3::new(-3.0, 0.5 * v[1], p[2])
        });
        assert_eq!(seen, Some((p, v)), "body {body}: the point's position and velocity");
        assert_eq!(got, want, "body {body}");
        // a zero force is no force
        let none = mb.forward_dynamics_with_point_force(&s, &efforts, &loads, &frame, &offset, |_, _| Vector3::zeros());
        assert_eq!(none, mb.forward_dynamics(&s, &efforts, &loads));
    }
}

#[test]
fn arm_terms_are_the_three_separate_recursions() {
    // one local pass for the feed-forward's reaction, the gravity efforts and M's joint
    // diagonal: the numbers of arm_reaction (twice) and joint_inertias, bit for bit
    let mb = shortcut_tree();
    let mut s = state();
    for (j, q) in [0.7, -1.1, 0.05, 2.0, -0.4].iter().enumerate() {
        s.q[j] = *q;
        s.v[6 + j] = 0.3 * j as f64 - 0.5;
    }
    let base_accel = Force::new(0.2, -0.1, 0.4, 0.0, 0.0, 0.0);
    let qdd = JointVector::from_fn(|j, _| if j < 5 { 0.2 - 0.15 * j as f64 } else { 0.0 });
    let t = mb.arm_terms(&s, Some((&base_accel, &qdd)));
    assert_eq!(t.reaction, Some(mb.arm_reaction(&s, &base_accel, &qdd, &Loads::zero())));
    let rest = State { v: DofVector::zeros(), ..s };
    let still = mb.arm_reaction(&rest, &Force::zeros(), &JointVector::zeros(), &Loads::zero());
    assert_eq!(t.gravity, still.efforts);
    assert_eq!(t.joint_inertias, mb.joint_inertias(&s));
    let plain = mb.arm_terms(&s, None);
    assert_eq!((plain.reaction, plain.gravity, plain.joint_inertias), (None, t.gravity, t.joint_inertias));
    // and the gravity efforts hold the arm: they are RNEA's joint rows at rest with the base held
    let tau = mb.rnea(&rest, &DofVector::zeros(), &Loads::zero());
    for j in 0..5 {
        assert!((tau[6 + j] - t.gravity[j]).abs() <= 1e-12 * (1.0 + tau[6 + j].abs()), "joint {j}");
    }
}
