//! The 3-D design conditions (`aeroarm_core::spatial::conditions`): their planar restriction is
//! the planar check's numbers, a failing component is named, the per-axis sampled attitude loop
//! agrees with the Jury conditions of its closed loop (derived by hand, not by the code's
//! spectral radius), the locked-arm inertia is the kinetic energy of the locked body, and the a
//! priori guarantee of (15) holds on random samples of the 3-D law.

mod common;

use aeroarm_core::conditions::{check_design, sampled_attitude, DesignInputs, ReferenceBounds, StarGains};
use aeroarm_core::params::{ActuatorLimits, PlantParams, Range};
use aeroarm_core::reference::{Sample, Signal, Sine};
use aeroarm_core::spatial::conditions::{
    check_design3, locked_inertia, AttitudeInputs3, Axis, Component, DesignInputs3, ReferenceBounds3, CONDITION_COUNT3,
};
use aeroarm_core::spatial::control::{
    ControllerKind3, ControllerMemory3, PaperLaws3, ReferenceSample3, ShippedController3,
};
use aeroarm_core::spatial::rotation::quat_from_euler;
use aeroarm_core::spatial::{idx3, ActuatorLimits3, Params3, State3};
use common::Rng;
use nalgebra::Vector3;

/// The planar scenario's inputs and the 3-D ones of the same vehicle, gains and references
/// (3-D inertias all different; the lateral stage's range `f_l`).
fn pair(
    gains: StarGains,
    eps: f64,
    eps_m: f64,
    dd: (f64, f64),
    f_l: Range,
    rate: f64,
) -> (DesignInputs, DesignInputs3) {
    let p = PlantParams::TABLE_I;
    let planar = DesignInputs {
        uav_mass: p.uav_mass,
        effector_mass: p.effector_mass,
        gravity: p.gravity,
        gains,
        epsilon: eps,
        epsilon_m: eps_m,
        limits: ActuatorLimits::TABLE_I,
        references: ReferenceBounds { dd_e: dd.0, dd_m: dd.1, ..ReferenceBounds::default() },
    };
    let p3 = Params3 { h: 0.02, ..Params3::from_planar(&p, [0.017, 0.031]) };
    let limits =
        ActuatorLimits3 { f_l, ..ActuatorLimits3::from_planar(&ActuatorLimits::TABLE_I, Range::new(-0.5, 0.5)) };
    let attitude = AttitudeInputs3::of(&p3, [0.01, 0.0, 0.05], 80.0, 0.35, 0.5, 0.5, rate);
    let inputs3 = DesignInputs3::shared_gains(
        &p3,
        gains,
        eps,
        eps_m,
        limits,
        ReferenceBounds3::from_planar(&planar.references),
        attitude,
    );
    (planar, inputs3)
}

/// In the plane each component's numbers are the planar check's: (10) for all six components,
/// Prop. 1's per-component bounds of e and m and its range limits, (15) when the lateral stage
/// cannot push (`f_l` range [0, 0]), and the pitch axis's sampled loop (the planar `aeroarm
/// check` evaluates it on J_uav at the controller rate). Where the components add up, 3-D has the
/// third component's share: Prop. 1's bound is larger by exactly `(sqrt3 - sqrt2) lambda_2^m`,
/// Prop. 2's by the factor sqrt(3/2).
#[test]
fn planar_restriction_of_the_3d_check_is_the_planar_check() {
    let sets = [
        (StarGains::TABLE_II, 0.1, 0.05, (0.0, 0.0)),
        (StarGains::TABLE_II, 0.3, 0.2, (1.2, 0.4)),
        (StarGains::TABLE_II, 0.04, 0.025, (3.0, 4.0)),
        (StarGains { k1: 2.0, k2: 100.0, lambda1: 3.0, lambda2: 90.0 }, 0.2, 0.1, (0.5, 0.0)),
    ];
    for (gains, eps, eps_m, dd) in sets {
        let (planar, inputs3) = pair(gains, eps, eps_m, dd, Range::new(0.0, 0.0), 1000.0);
        let r2 = check_design(&planar);
        let r3 = check_design3(&inputs3);
        for c in &r3.eq10 {
            assert_eq!(c.eq10, r2.eq10, "{:?}", c.component);
        }
        let lambda2_m = eps_m * gains.lambda2;
        assert_eq!(r3.prop1.component[0], r2.prop1.component_f_e);
        assert_eq!(r3.prop1.component[2], r2.prop1.component_f_m);
        assert_eq!(r3.prop1.component[1], planar.effector_mass * planar.gravity + lambda2_m);
        assert_eq!(r3.prop1.within_f_e.limit, r2.prop1.within_f_e.limit);
        assert_eq!(r3.prop1.within_f_m.limit, r2.prop1.within_f_m.limit);
        let extra = (3f64.sqrt() - 2f64.sqrt()) * lambda2_m;
        assert!((r3.prop1.bound - r2.prop1.bound - extra).abs() < 1e-12, "{} {}", r3.prop1.bound, r2.prop1.bound);
        assert!((r3.prop2.kappa_bound - r2.prop2.kappa_bound * 1.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(r3.prop2.upper.limit, r2.prop2.upper.limit);
        assert_eq!(r3.prop2.lower.value, r2.prop2.lower.value);
        assert!((r3.prop2.lower.limit - (planar.uav_mass * planar.gravity - r3.prop2.kappa_bound)).abs() < 1e-15);
        assert_eq!(r3.eq15.vc_nonzero, r2.eq15.vc_nonzero);
        assert_eq!(r3.eq15.vc_above_arm, r2.eq15.vc_above_fe);
        assert_eq!(r3.eq15.min_vc, r2.eq15.min_vc);
        assert_eq!(r3.eq15.max_f_e, r2.eq15.max_f_e);
        assert_eq!(r3.eq15.max_f_l, 0.0);
        let pitch = &r3.attitude[1];
        assert_eq!(pitch.axis, Axis::Pitch);
        let p = PlantParams::TABLE_I;
        assert_eq!(pitch.sampled, sampled_attitude(80.0, 0.35, p.uav_inertia, 1000.0));
        // the conditions list: the planar (10) ids with the component appended, the planar ids of
        // Prop. 1, 2 and eq15_vc for the same inequalities
        let list = r3.conditions();
        assert_eq!(list.len(), CONDITION_COUNT3);
        let planar_list = r2.conditions();
        for c in planar_list.iter().filter(|c| c.id.starts_with("eq10_")) {
            for comp in Component::ALL {
                let id = format!("{}_{}", c.id, comp.name());
                let c3 = list.iter().find(|d| d.id == id).unwrap_or_else(|| panic!("{id} missing"));
                assert_eq!(c3.inequality, c.inequality);
                assert!(c3.name.starts_with(comp.describe()) && c3.name.ends_with(c.name), "{}", c3.name);
                assert_eq!(c3.equation, c.equation);
            }
        }
        // the side that does not add components up is the planar one
        for id in ["prop1_f_e", "prop1_f_m", "prop2_upper", "prop2_lower", "eq15_vc"] {
            let a = planar_list.iter().find(|c| c.id == id).unwrap();
            let b = list.iter().find(|c| c.id == id).unwrap();
            assert_eq!(a.group, b.group);
            if id == "prop2_lower" {
                assert_eq!(a.inequality.value, b.inequality.value, "{id}");
            } else {
                assert_eq!(a.inequality.limit, b.inequality.limit, "{id}");
            }
        }
        assert_eq!(list.iter().find(|c| c.id == "eq15_vc").unwrap().inequality, r2.eq15.vc_nonzero);
        for (i, a) in list.iter().enumerate() {
            assert!(list[i + 1..].iter().all(|b| b.id != a.id), "duplicate {}", a.id);
        }
    }
}

/// A gain set that fails (10) on one component is flagged on that component, by id and name, and
/// on no other.
#[test]
fn a_gain_set_violating_10_on_one_component_is_flagged_by_name() {
    let (_, mut inputs) = pair(StarGains::TABLE_II, 0.04, 0.025, (0.0, 0.0), Range::new(-7.0, 7.0), 1000.0);
    let r = check_design3(&inputs);
    assert_eq!(r.eq10_failing().count(), 0);
    // k1* = 2 on the lateral joint: 4 k1* lambda1* = 40 > 37.5 and 6 k1*/k2* = 0.08 > 1/24
    inputs.arm_gains[1] = StarGains { k1: 2.0, ..StarGains::TABLE_II };
    let r = check_design3(&inputs);
    assert_eq!(r.eq10_failing().collect::<Vec<_>>(), vec![Component::L]);
    let failing: Vec<_> = r.conditions().into_iter().filter(|c| !c.inequality.holds()).collect();
    let ids: Vec<&str> = failing.iter().filter(|c| c.id.starts_with("eq10")).map(|c| c.id).collect();
    assert_eq!(ids, ["eq10_2_l", "eq10_3_l"]);
    assert!(failing.iter().filter(|c| c.id.starts_with("eq10")).all(|c| c.name.starts_with("d_l joint: ")));
    assert!(!r.all_hold());
    // lambda2* too large for k2* on the y position: the first inequality alone
    // (lambda2*/k2* = 190/150 = 1.27 > lambda1*/4 = 1.25)
    let (_, mut inputs) = pair(StarGains::TABLE_II, 0.04, 0.025, (0.0, 0.0), Range::new(-7.0, 7.0), 1000.0);
    inputs.position_gains[1] = StarGains { lambda2: 190.0, ..StarGains::TABLE_II };
    let r = check_design3(&inputs);
    assert_eq!(r.eq10_failing().collect::<Vec<_>>(), vec![Component::Y]);
    let ids: Vec<&str> = r
        .conditions()
        .into_iter()
        .filter(|c| !c.inequality.holds() && c.id.starts_with("eq10"))
        .map(|c| c.id)
        .collect();
    assert_eq!(ids, ["eq10_1_y"]);
}

/// The sampled loop `J phi'' = tau`, ZOH period T, `tau = -k_P (phi + k_D phi')`: with
/// `a = k_P T^2 / J`, `b = k_P k_D T / J` the closed-loop matrix has trace `2 - a/2 - b` and
/// determinant `1 - b + a/2`, and Jury's conditions (`|det| < 1`, `1 + tr + det > 0`,
/// `1 - tr + det > 0`) reduce to `k_D > T/2` and `k_P k_D T < 2 J` (a > 0 always). Each axis of
/// the report (roll on J_xx, pitch on J_yy with k_P, k_D; yaw on J_zz with kp_yaw, kd_yaw) agrees
/// with that, and its lowest stable rate is `max(k_P k_D / (2 J), 1 / (2 k_D))`.
#[test]
fn sampled_attitude_per_axis_is_the_jury_closed_form() {
    let mut rng = Rng(21);
    let mut checked = [0usize; 2];
    for _ in 0..3000 {
        let j = [rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.08)];
        let a = AttitudeInputs3 {
            kp: rng.uniform(1.0, 200.0),
            kd: rng.uniform(0.0005, 2.0),
            kp_yaw: rng.uniform(0.05, 20.0),
            kd_yaw: rng.uniform(0.0005, 2.0),
            rate: rng.uniform(50.0, 5000.0),
            uav_inertia: j,
            locked_inertia: j.map(|v| v * rng.uniform(1.0, 2.0)),
        };
        let (_, mut inputs) = pair(StarGains::TABLE_II, 0.04, 0.025, (0.0, 0.0), Range::new(-7.0, 7.0), a.rate);
        inputs.attitude = a;
        let r = check_design3(&inputs);
        for (k, axis) in r.attitude.iter().enumerate() {
            let (kp, kd) = if k == 2 { (a.kp_yaw, a.kd_yaw) } else { (a.kp, a.kd) };
            assert_eq!((axis.kp, axis.kd, axis.uav_inertia), (kp, kd, j[k]));
            let t = 1.0 / a.rate;
            let margin = (kd / (t / 2.0) - 1.0).abs().min((kp * kd * t / (2.0 * j[k]) - 1.0).abs());
            if margin < 1e-6 {
                continue;
            }
            let jury = kd > t / 2.0 && kp * kd * t < 2.0 * j[k];
            assert_eq!(axis.stable(), jury, "{:?} kp {kp} kd {kd} J {} rate {}", axis.axis, j[k], a.rate);
            checked[usize::from(jury)] += 1;
            let want = (kp * kd / (2.0 * j[k])).max(1.0 / (2.0 * kd));
            assert!((axis.sampled.min_rate - want).abs() < 1e-6 * want, "{} vs {want}", axis.sampled.min_rate);
            // a larger inertia is never less stable
            if axis.stable() {
                assert!(axis.sampled_locked.stable());
            }
        }
        assert_eq!(r.attitude_unstable().count(), r.attitude.iter().filter(|a| !a.stable()).count());
    }
    eprintln!("sampled attitude: {} stable and {} unstable axis samples agree with Jury", checked[1], checked[0]);
    assert!(checked[0] > 500 && checked[1] > 500, "{checked:?}");
}

/// The locked-arm inertia about an axis is twice the kinetic energy of the body (UAV, link and
/// effector point masses, their rotational inertias) turning at 1 rad/s about that body axis
/// through the c.g. with the joints locked: `T = 1/2 sum m |omega x b|^2 + 1/2 omega . J omega`.
#[test]
fn locked_inertia_is_the_kinetic_energy_of_the_locked_body() {
    let p = Params3 {
        uav_inertia: [0.021, 0.019, 0.033],
        link_mass: 0.05,
        link_inertia: [1e-4, 2e-4, 3e-4],
        effector_inertia: [4e-4, 5e-4, 6e-4],
        h: 0.04,
        ..Params3::TABLE_I
    };
    let joints = [0.03, -0.06, 0.12]; // d_m, d_l, d_e
    let j = locked_inertia(&p, joints);
    let b_m = Vector3::new(p.r, 0.0, joints[0] - p.h);
    let b_e = Vector3::new(p.r + joints[2], joints[1], joints[0] - p.h);
    for (k, jk) in j.iter().enumerate() {
        let mut w = Vector3::zeros();
        w[k] = 1.0;
        let rot: f64 = (0..3)
            .map(|i| p.uav_inertia[i] + p.link_inertia[i] + p.effector_inertia[i])
            .zip(w.iter())
            .map(|(a, b)| a * b * b)
            .sum();
        let energy = 0.5 * p.link_mass * w.cross(&b_m).norm_squared()
            + 0.5 * p.effector_mass * w.cross(&b_e).norm_squared()
            + 0.5 * rot;
        assert!((jk - 2.0 * energy).abs() < 1e-15, "axis {k}: {jk} vs {}", 2.0 * energy);
        assert!(*jk > p.uav_inertia[k]);
    }
}

/// Prop. 1's 3-D bound in the report is the arm law's (`ArmLaw3::force_bound`) for the shared
/// gains, and `ReferenceBounds3::of` measures the peaks of the signals.
#[test]
fn report_bound_is_the_arm_law_bound_and_references_are_measured() {
    let sine = |a: f64, f: f64| Signal::Sine(Sine { offset: 0.0, amplitude: a, frequency: f, phase: 0.0 });
    let (e, l, m) = (sine(0.05, 0.2), sine(0.03, 0.5), Signal::Constant(0.0));
    let zero = Signal::Constant(1.0);
    let refs = ReferenceBounds3::of([&zero, &zero, &zero], [&e, &l, &m]);
    let w = |f: f64| 2.0 * std::f64::consts::PI * f;
    assert_eq!(refs.dd, [0.05 * w(0.2) * w(0.2), 0.03 * w(0.5) * w(0.5), 0.0]);
    assert!(refs.position_constant);
    let (_, mut inputs) = pair(StarGains::TABLE_II, 0.3, 0.2, (0.0, 0.0), Range::new(-7.0, 7.0), 1000.0);
    inputs.references = refs;
    let r = check_design3(&inputs);
    let laws = PaperLaws3::docking(&Params3::TABLE_I, ActuatorLimits3::TABLE_I);
    let want = laws.arm.force_bound(refs.accel_bound());
    assert!((r.prop1.bound - want).abs() < 1e-13 * want, "{} vs {want}", r.prop1.bound);
    let moving = sine(0.1, 0.1);
    assert!(!ReferenceBounds3::of([&zero, &moving, &zero], [&e, &l, &m]).position_constant);
}

/// (15) a priori: when the report says `hypot(|f_e|max, |f_l|max) < M g - lambda_2,z`, no sample
/// of the 3-D paper law (random attitudes, positions, velocities, joints, references) clips the
/// root or leaves the roll unreachable; with a stiffer position loop that the report does not
/// clear, samples do.
#[test]
fn the_a_priori_guarantee_of_15_holds_on_random_samples() {
    let p = Params3::TABLE_I;
    let limits = ActuatorLimits3 { f_e: Range::new(-3.0, 3.0), f_l: Range::new(-3.0, 3.0), ..ActuatorLimits3::TABLE_I };
    let count = |eps: f64| {
        let (_, mut inputs) = pair(StarGains::TABLE_II, eps, 0.2, (0.0, 0.0), Range::new(-3.0, 3.0), 1000.0);
        inputs.limits = limits;
        let guaranteed = check_design3(&inputs).eq15.vc_above_arm.holds();
        let mut laws = PaperLaws3::docking(&p, limits);
        laws.position.gains = aeroarm_core::math::NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, eps);
        let ctl = ShippedController3::new(ControllerKind3::Paper, laws);
        let mut rng = Rng(22);
        let mut flagged = 0;
        for _ in 0..20_000 {
            let mut x = State3::zeros();
            let q =
                quat_from_euler(Vector3::new(rng.uniform(-3.0, 3.0), rng.uniform(-1.5, 1.5), rng.uniform(-3.0, 3.0)));
            let c = q.quaternion().coords;
            x[idx3::QUAT] = c[3];
            x[idx3::QUAT + 1] = c[0];
            x[idx3::QUAT + 2] = c[1];
            x[idx3::QUAT + 3] = c[2];
            for k in 0..3 {
                x[idx3::P + k] = rng.uniform(-5.0, 5.0);
                x[idx3::V + k] = rng.uniform(-5.0, 5.0);
                x[idx3::JOINTS + k] = rng.uniform(-0.5, 0.5);
                x[idx3::JOINT_RATES + k] = rng.uniform(-2.0, 2.0);
            }
            let s =
                |rng: &mut Rng| Sample { value: rng.uniform(-0.3, 0.3), d1: 0.0, d2: rng.uniform(-3.0, 3.0), d3: 0.0 };
            let r = ReferenceSample3 {
                yaw: Sample { value: rng.uniform(-3.0, 3.0), ..Sample::default() },
                d_m: s(&mut rng),
                d_l: s(&mut rng),
                d_e: s(&mut rng),
                ..ReferenceSample3::default()
            };
            let out = ctl.sample(&mut ControllerMemory3::default(), &x, &r);
            if out.assumption_15_violated || out.vc_below_arm {
                flagged += 1;
            }
        }
        (guaranteed, flagged)
    };
    let (guaranteed, flagged) = count(0.05);
    assert!(guaranteed && flagged == 0, "{guaranteed} {flagged}");
    let (guaranteed, flagged) = count(0.5);
    eprintln!("(15) with eps = 0.5 (not guaranteed): {flagged} of 20000 samples flagged");
    assert!(!guaranteed && flagged > 0, "{guaranteed} {flagged}");
}
