//! Tests of behaviour, not of formulas: every property here is derived from physics (Newton-Euler,
//! momentum balance, free fall) or from the defining properties of the nested saturation, never
//! from a second copy of the code's expressions.
//!
//! - the nested saturation of eqs. (8)/(17) (`math::NestedSaturation`), including its inner level;
//! - the reduced model, eqs. (4)-(6), by free fall, linear momentum and Newton-Euler;
//! - the attitude feed-forward, eq. (21), with h != 0, d_m != h and f_e != 0, against the
//!   reduced model and against the point-mass full model;
//! - the reduced model as the limit of the full model for a light arm.

use aeroarm_core::control::{AttitudeLaw, ControllerKind, ControllerMemory, PaperLaws, ShippedController};
use aeroarm_core::math::{rot, NestedSaturation};
use aeroarm_core::params::{ActuatorLimits, PlantParams, Range};
use aeroarm_core::planar::{full_model, kinematics, reduced_model, state_from, Coords, Input};
use aeroarm_core::reference::{ReferenceSample, Sample};
use nalgebra::Vector2;
use proptest::prelude::*;

/// 2-D cross product a x b (z component).
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

// ---------------------------------------------------------------------------------------------
// Nested saturation, eqs. (8)/(17): kappa = l2 sigma(k2/l2 (e_dot + l1 sigma(k1/l1 e)))
// ---------------------------------------------------------------------------------------------

fn gains() -> impl Strategy<Value = NestedSaturation> {
    (0.01f64..10.0, 0.1f64..300.0, 0.1f64..10.0, 0.1f64..100.0)
        .prop_map(|(k1, k2, lambda1, lambda2)| NestedSaturation { k1, k2, lambda1, lambda2 })
}

fn vec2(range: f64) -> impl Strategy<Value = Vector2<f64>> {
    (-range..range, -range..range).prop_map(|(a, b)| Vector2::new(a, b))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// |kappa|_inf <= lambda2 for every input, however large.
    #[test]
    fn nested_saturation_output_is_bounded_by_lambda2(ns in gains(), e in vec2(1e6), ed in vec2(1e6)) {
        let k = ns.eval(e, ed);
        prop_assert!(k.amax() <= ns.lambda2, "kappa {k:?}, lambda2 {}", ns.lambda2);
    }

    /// Inner level active (|k1 e / l1| > 1): the inner term is exactly l1 sign(e), so kappa does
    /// not depend on e any more, and with the outer level linear kappa = k2 (e_dot + l1 sign e).
    #[test]
    fn inner_saturation_active_gives_lambda1_sign(
        ns in gains(),
        over in 1.001f64..1e4,
        sign_x in prop::bool::ANY,
        sign_y in prop::bool::ANY,
        slack in -0.99f64..0.99,
        over2 in 1.001f64..1e4,
    ) {
        let sx = if sign_x { 1.0 } else { -1.0 };
        let sy = if sign_y { 1.0 } else { -1.0 };
        let e = Vector2::new(sx, sy) * (over * ns.lambda1 / ns.k1);
        // e_dot puts the outer argument at `slack` (inside (-1, 1)) if the inner term is l1 sign(e)
        let s = slack * ns.lambda2 / ns.k2;
        let ed = Vector2::new(s - ns.lambda1 * sx, s - ns.lambda1 * sy);
        let k = ns.eval(e, ed);
        let want = (ed + Vector2::new(sx, sy) * ns.lambda1) * ns.k2;
        let tol = 8.0 * f64::EPSILON * ns.k2 * (ns.lambda1 + s.abs());
        prop_assert!((k - want).amax() <= tol, "kappa {k:?} want {want:?}");
        // independent of how far beyond the inner saturation e is
        let e2 = Vector2::new(sx, sy) * (over2 * ns.lambda1 / ns.k1);
        prop_assert_eq!(ns.eval(e2, ed), k);
    }

    /// Both levels linear: kappa = k2 (e_dot + k1 e).
    #[test]
    fn linear_region_is_k2_times_edot_plus_k1_e(ns in gains(), u in vec2(0.99), w in vec2(0.99)) {
        let e = u * (ns.lambda1 / ns.k1);
        // outer argument k2/l2 (e_dot + k1 e) = w
        let ed = w * (ns.lambda2 / ns.k2) - e * ns.k1;
        let k = ns.eval(e, ed);
        let want = (ed + e * ns.k1) * ns.k2;
        let scale = ns.k2 * (ed.amax() + ns.k1 * e.amax()) + ns.lambda2;
        prop_assert!((k - want).amax() <= 16.0 * f64::EPSILON * scale, "kappa {k:?} want {want:?}");
    }

    /// The velocity set point: kappa vanishes at e_dot* = -l1 sigma(k1 e / l1), which the inner
    /// level keeps within |e_dot*| <= l1 however large e is; kappa has the sign of e_dot - e_dot*,
    /// so any |e_dot| > l1 is always opposed, whatever e.
    #[test]
    fn inner_saturation_bounds_the_velocity_set_point(ns in gains(), e in vec2(1e4), u in 0.0f64..1.0, v in 1e-3f64..1e3) {
        let star = Vector2::new(
            -ns.lambda1 * (ns.k1 / ns.lambda1 * e.x).clamp(-1.0, 1.0),
            -ns.lambda1 * (ns.k1 / ns.lambda1 * e.y).clamp(-1.0, 1.0),
        );
        prop_assert!(star.amax() <= ns.lambda1);
        let k0 = ns.eval(e, star);
        prop_assert!(k0.amax() <= 8.0 * f64::EPSILON * ns.k2 * ns.lambda1, "kappa at the set point {k0:?}");
        // faster than the set point: positive; slower: negative (componentwise)
        let dv = v * ns.lambda1;
        prop_assert!(ns.eval(e, star.add_scalar(dv)).min() > 0.0);
        prop_assert!(ns.eval(e, star.add_scalar(-dv)).max() < 0.0);
        // any velocity beyond l1 is opposed, for every e
        let fast = ns.lambda1 * (1.0 + u) + 1e-9 * ns.lambda1;
        prop_assert!(ns.eval(e, Vector2::new(fast, fast)).min() > 0.0);
        prop_assert!(ns.eval(e, Vector2::new(-fast, -fast)).max() < 0.0);
    }

    /// Continuity, quantified: kappa is Lipschitz, componentwise
    /// |kappa_i(a) - kappa_i(b)| <= k2 (|e_dot_i(a) - e_dot_i(b)| + k1 |e_i(a) - e_i(b)|).
    #[test]
    fn nested_saturation_is_lipschitz(ns in gains(), e in vec2(10.0), ed in vec2(10.0), de in vec2(1e-2), ded in vec2(1e-2)) {
        let d = ns.eval(e + de, ed + ded) - ns.eval(e, ed);
        for i in 0..2 {
            let bound = ns.k2 * (ded[i].abs() + ns.k1 * de[i].abs());
            prop_assert!(d[i].abs() <= bound * (1.0 + 1e-9) + 1e-9 * ns.lambda2, "component {i}: {} > {bound}", d[i].abs());
        }
    }

    /// Componentwise: component i of kappa depends on (e_i, e_dot_i) only.
    #[test]
    fn nested_saturation_is_componentwise(ns in gains(), e in vec2(100.0), ed in vec2(100.0), e2 in vec2(100.0), ed2 in vec2(100.0)) {
        let k = ns.eval(e, ed);
        let kx = ns.eval(Vector2::new(e.x, e2.y), Vector2::new(ed.x, ed2.y));
        let ky = ns.eval(Vector2::new(e2.x, e.y), Vector2::new(ed2.x, ed.y));
        prop_assert_eq!(k.x, kx.x);
        prop_assert_eq!(k.y, ky.y);
    }
}

/// The componentwise saturation reaches the corner: |kappa| = sqrt(2) lambda2 (a Euclidean
/// saturation would stop at lambda2). This is the sqrt(2) of Props. 1-2.
#[test]
fn nested_saturation_reaches_the_sqrt2_corner() {
    let ns = NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.2);
    let k = ns.eval(Vector2::new(10.0, -10.0), Vector2::new(10.0, -10.0));
    assert_eq!(k, Vector2::new(ns.lambda2, -ns.lambda2));
    assert!((k.norm() - ns.bound()).abs() < 1e-12);
    // a large error in one component does not reduce the other (no shared vector scaling)
    let small = Vector2::new(0.0, 1e-3);
    let a = ns.eval(Vector2::new(1e3, 0.0), small);
    let b = ns.eval(Vector2::zeros(), small);
    assert_eq!(a.y, b.y);
    assert!((a.y - ns.k2 * 1e-3).abs() < 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Reduced model, eqs. (4)-(6), by physics
// ---------------------------------------------------------------------------------------------

/// Table I with the arm base off the c.g. (h != 0), so every (d_m - h) term is exercised.
fn params_h() -> PlantParams {
    PlantParams { h: 0.04, ..PlantParams::TABLE_I }
}

fn coords() -> impl Strategy<Value = Coords> {
    (-1.0f64..1.0, 0.0f64..2.0, -1.2f64..1.2, -0.15f64..0.15, -0.1f64..0.3)
        .prop_map(|(x, y, th, dm, de)| Coords::new(x, y, th, dm, de))
}

fn input() -> impl Strategy<Value = Input> {
    (0.0f64..30.0, -3.0f64..3.0, -7.0f64..7.0, -7.0f64..7.0).prop_map(|(thrust, flap, f_m, f_e)| Input {
        thrust,
        flap,
        f_m,
        f_e,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// Free arm (f_e = f_m = 0), any theta: eq. (4) is the end effector falling freely, seen
    /// from a non-accelerating base: R(theta) [d_e'', d_m''] = [-f_c / m, -g].
    #[test]
    fn reduced_free_arm_falls_with_gravity_in_body_axes(q in coords(), u in input(), f_c in 0.0f64..20.0) {
        let p = params_h();
        let a = reduced_model::accelerations(&q, &Input { f_e: 0.0, f_m: 0.0, ..u }, [-f_c, 0.0], [0.0; 2], &p);
        let inertial = rot(q[2]) * Vector2::new(a[4], a[3]);
        let want = Vector2::new(-f_c / p.effector_mass, -p.gravity);
        prop_assert!((inertial - want).amax() < 1e-12 * (1.0 + want.amax()), "{inertial:?} vs {want:?}");
    }

    /// Linear momentum of UAV + effector (eq. 4 on an inertial base, eq. 5): the arm forces are
    /// internal, so M a_b + m R d'' = R [0, T] - (M + m) g e_y - [f_c, 0] whatever f_e, f_m.
    #[test]
    fn reduced_arm_forces_are_internal_to_linear_momentum(q in coords(), u in input(), f_c in 0.0f64..20.0) {
        let p = params_h();
        let (big_m, m, g) = (p.uav_mass, p.effector_mass, p.gravity);
        let a = reduced_model::accelerations(&q, &u, [-f_c, 0.0], [0.0; 2], &p);
        let r = rot(q[2]);
        let lhs = Vector2::new(a[0], a[1]) * big_m + r * Vector2::new(a[4], a[3]) * m;
        let rhs = r * Vector2::new(0.0, u.thrust) - Vector2::new(f_c, (big_m + m) * g);
        prop_assert!((lhs - rhs).amax() < 1e-12 * 50.0, "{lhs:?} vs {rhs:?}");
    }

    /// Newton-Euler for the body, eq. (6) against eq. (4): the force the arm exerts on the end
    /// effector, inferred from the effector's motion, is F_arm = m d'' + R^T [f_c, m g] (body
    /// axes); its reaction acts on the body at rho = [r + d_e, d_m - h] and the body turns as
    /// J theta'' = F c - rho x F_arm.
    #[test]
    fn reduced_attitude_obeys_newton_euler_with_the_arm_reaction(q in coords(), u in input(), f_c in 0.0f64..20.0) {
        let p = params_h();
        let m = p.effector_mass;
        let a = reduced_model::accelerations(&q, &u, [-f_c, 0.0], [0.0; 2], &p);
        let f_arm = Vector2::new(a[4], a[3]) * m + rot(q[2]).transpose() * Vector2::new(f_c, m * p.gravity);
        let rho = Vector2::new(p.r + q[4], q[3] - p.h);
        let want = (u.flap * p.c - cross(rho, f_arm)) / p.uav_inertia;
        prop_assert!((a[2] - want).abs() < 1e-10 * (1.0 + want.abs()), "theta'' {} vs {want}", a[2]);
    }
}

// ---------------------------------------------------------------------------------------------
// Attitude feed-forward, eq. (21), with h != 0, d_m != h, f_e != 0
// ---------------------------------------------------------------------------------------------

fn attitude(p: &PlantParams) -> AttitudeLaw {
    AttitudeLaw { kp: 0.0, kd: 0.0, r: p.r, h: p.h, c: p.c }
}

/// Table I with h != 0 and a massless link and no link/effector inertia: the case in which the
/// full model's arm transmits exactly [f_e, f_m] (body axes) to the end effector.
fn massless_link() -> PlantParams {
    PlantParams { link_mass: 0.0, link_inertia: 0.0, effector_inertia: 0.0, ..params_h() }
}

/// Second derivative at s = 0 of `s -> point(q + q_dot s + q_ddot s^2 / 2)`, i.e. the point's
/// inertial acceleration, by Richardson-extrapolated central differences (independent of the
/// model's Jacobians).
fn point_accel(point: impl Fn(&Coords) -> Vector2<f64>, q: &Coords, qd: &Coords, qdd: &Coords) -> Vector2<f64> {
    let at = |s: f64| point(&(q + qd * s + qdd * (0.5 * s * s)));
    let d2 = |h: f64| (at(h) - at(0.0) * 2.0 + at(-h)) / (h * h);
    let h = 2e-3;
    (d2(h / 2.0) * 4.0 - d2(h)) / 3.0
}

fn rates() -> impl Strategy<Value = Coords> {
    (-1.0f64..1.0, -1.0f64..1.0, -2.0f64..2.0, -0.5f64..0.5, -0.5f64..0.5)
        .prop_map(|(a, b, c, d, e)| Coords::new(a, b, c, d, e))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// Reduced model (eq. 6): the flap force F = tau_FF / c cancels the arm's reaction torque,
    /// so at theta_dot = 0 the angular acceleration is exactly zero.
    #[test]
    fn feed_forward_cancels_the_reaction_torque_in_the_reduced_model(q in coords(), u in input(), f_c in 0.0f64..20.0) {
        let p = params_h();
        let x = state_from(&q, &Coords::zeros());
        let tau = attitude(&p).feed_forward(&x, u.f_e, u.f_m);
        let a = reduced_model::accelerations(&q, &Input { flap: tau / p.c, ..u }, [-f_c, 0.0], [0.0; 2], &p);
        let scale = (p.r + 0.3 + 0.2) * 7.0 / p.uav_inertia;
        prop_assert!(a[2].abs() < 1e-13 * scale, "theta'' = {}", a[2]);
    }

    /// Full point-mass model with a massless link: the free-body diagram of the end effector
    /// gives m_e a_e = R [f_e, f_m] - m_e g e_y - f_c e_x (a_e measured by finite differences of
    /// p_e along the full model's motion), and the body, which receives the reaction of that
    /// force at rho = p_e - p_b, turns as J_uav theta'' = F c - rho x R [f_e, f_m]. That torque is
    /// -tau_FF of eq. (21), at every state, velocities included.
    #[test]
    fn full_model_arm_reaction_torque_is_what_eq_21_compensates(
        q in coords(), qd in rates(), u in input(), f_c in 0.0f64..20.0,
    ) {
        let p = massless_link();
        let qdd = full_model::accelerations(&q, &qd, &u, [-f_c, 0.0], [0.0; 2], &p);
        // the end effector's free body: the massless arm delivers exactly [f_e, f_m] in body axes
        let ae = point_accel(|q| kinematics::p_e(q, p.r, p.h), &q, &qd, &qdd);
        let r = rot(q[2]);
        let f_arm = ae * p.effector_mass + Vector2::new(f_c, p.effector_mass * p.gravity);
        let want_f = r * Vector2::new(u.f_e, u.f_m);
        prop_assert!((f_arm - want_f).amax() < 1e-6, "arm force on the effector {f_arm:?} vs {want_f:?}");
        // the body's Euler equation about its c.g.: the reaction torque is -rho x F_arm
        let rho = kinematics::p_e(&q, p.r, p.h) - Vector2::new(q[0], q[1]);
        let reaction = -cross(rho, f_arm);
        let body = p.uav_inertia * qdd[2] - u.flap * p.c;
        prop_assert!((body - reaction).abs() < 1e-6, "J theta'' - F c = {body} vs reaction {reaction}");
        // ... and that is what eq. (21) compensates
        let tau_ff = attitude(&p).feed_forward(&state_from(&q, &qd), u.f_e, u.f_m);
        prop_assert!((body + tau_ff).abs() < 1e-12 * (1.0 + tau_ff.abs()), "J theta'' - F c = {body}, tau_FF = {tau_ff}");
        // so the flap F = tau_FF / c holds the attitude rate in the full model too
        let qdd_ff = full_model::accelerations(&q, &qd, &Input { flap: tau_ff / p.c, ..u }, [-f_c, 0.0], [0.0; 2], &p);
        prop_assert!(qdd_ff[2].abs() < 1e-11, "theta'' with the feed-forward = {}", qdd_ff[2]);
    }

    /// With link mass and inertias the full model's attitude obeys the angular momentum balance
    /// of the arm about the moving c.g.: J_uav theta'' - F c = -sum_i rho_i x (m_i a_i - F_ext,i)
    /// - (J_m + J_e) theta''. Point accelerations are finite differences of the positions.
    #[test]
    fn full_model_attitude_obeys_angular_momentum_balance(q in coords(), qd in rates(), u in input(), f_c in 0.0f64..20.0) {
        let p = PlantParams { link_mass: 0.05, link_inertia: 3e-4, effector_inertia: 2e-4, ..params_h() };
        let qdd = full_model::accelerations(&q, &qd, &u, [-f_c, 0.0], [0.0; 2], &p);
        let pb = Vector2::new(q[0], q[1]);
        let am = point_accel(|q| kinematics::p_m(q, p.r, p.h), &q, &qd, &qdd);
        let ae = point_accel(|q| kinematics::p_e(q, p.r, p.h), &q, &qd, &qdd);
        let (rm, re) = (kinematics::p_m(&q, p.r, p.h) - pb, kinematics::p_e(&q, p.r, p.h) - pb);
        let g = p.gravity;
        let arm = -cross(rm, am * p.link_mass + Vector2::new(0.0, p.link_mass * g))
            - cross(re, ae * p.effector_mass + Vector2::new(f_c, p.effector_mass * g))
            - (p.link_inertia + p.effector_inertia) * qdd[2];
        let body = p.uav_inertia * qdd[2] - u.flap * p.c;
        prop_assert!((body - arm).abs() < 1e-6, "J theta'' - F c = {body} vs arm reaction {arm}");
    }

    /// A free arm with a massless link: the end effector is a free particle, whatever the
    /// vehicle does: a_e = [-f_c / m_e, -g].
    #[test]
    fn full_model_free_effector_falls_freely(q in coords(), qd in rates(), u in input(), f_c in 0.0f64..20.0) {
        let p = massless_link();
        let u = Input { f_e: 0.0, f_m: 0.0, ..u };
        let qdd = full_model::accelerations(&q, &qd, &u, [-f_c, 0.0], [0.0; 2], &p);
        let ae = point_accel(|q| kinematics::p_e(q, p.r, p.h), &q, &qd, &qdd);
        let want = Vector2::new(-f_c / p.effector_mass, -p.gravity);
        prop_assert!((ae - want).amax() < 1e-5, "a_e = {ae:?} vs {want:?}");
    }
}

/// The controller end to end: with the feedback switched off (k_P = 0) the paper's law, through
/// `ShippedController::sample`, commands a flap force that holds theta'' = 0 with h != 0, in the reduced
/// model at rest in theta and in the massless-link full model at any rates.
#[test]
fn controller_feed_forward_holds_the_attitude_with_h_nonzero() {
    let p = massless_link();
    let limits =
        ActuatorLimits { thrust: Range::new(-1e9, 1e9), flap: Range::new(-1e9, 1e9), ..ActuatorLimits::TABLE_I };
    // the docking gains, with the attitude feedback off (k_P = k_D = 0): only tau_FF acts
    let laws = PaperLaws { attitude: attitude(&p), ..PaperLaws::docking(&p, limits) };
    let ctl = ShippedController::from_laws(ControllerKind::Paper, laws);
    let c = |v: f64, d1: f64, d2: f64| Sample { value: v, d1, d2, d3: 0.0 };
    let refs = ReferenceSample {
        x: c(0.1, 0.0, 0.0),
        y: c(1.0, 0.0, 0.0),
        d_m: c(-0.05, 0.1, 1.0),
        d_e: c(0.1, -0.2, 2.0),
        f_c: c(0.0, 0.0, 0.0),
    };
    let (mut worst_fe, mut worst_bare): (f64, f64) = (0.0, 0.0);
    for k in 0..40 {
        let t = k as f64 * 0.1;
        let q =
            Coords::new(0.3 * t.sin(), 1.0, 0.5 * (1.3 * t).sin(), 0.1 * (0.7 * t).cos(), 0.1 + 0.15 * (0.9 * t).sin());
        let qd = Coords::new(0.2, -0.1, 0.8 * t.cos(), 0.3 * t.sin(), -0.2);
        let x = state_from(&q, &qd);
        let out = ctl.sample(&mut ControllerMemory::default(), &x, &refs);
        assert!(!out.saturated[1], "flap must not clamp");
        worst_fe = worst_fe.max(out.input.f_e.abs());
        let full = full_model::accelerations(&q, &qd, &out.input, [-2.0, 0.0], [0.0; 2], &p);
        assert!(full[2].abs() < 1e-11, "full model: theta'' = {} at k = {k}", full[2]);
        let red = reduced_model::accelerations(&q, &out.input, [-2.0, 0.0], [0.0; 2], &p);
        assert!(red[2].abs() < 1e-11, "reduced model: theta'' = {} at k = {k}", red[2]);
        // the same input without the flap does turn the vehicle (the test can fail)
        let bare = reduced_model::accelerations(&q, &Input { flap: 0.0, ..out.input }, [-2.0, 0.0], [0.0; 2], &p);
        worst_bare = worst_bare.max(bare[2].abs());
    }
    assert!(worst_bare > 5.0, "the arm's torque should matter: {worst_bare}");
    assert!(worst_fe > 0.5, "f_e was exercised: {worst_fe}");
}

// ---------------------------------------------------------------------------------------------
// The reduced model as the limit of the full model
// ---------------------------------------------------------------------------------------------

/// Relative difference of the full and reduced models' accelerations, per group (UAV x-y, theta,
/// arm), with the arm's masses, inertias and forces scaled by `mu`, at theta_dot = 0 and with an
/// unaccelerated base (the reduced model's assumptions).
fn full_vs_reduced(mu: f64, theta: f64, gravity: f64) -> [f64; 3] {
    let p = PlantParams {
        gravity,
        effector_mass: 0.1 * mu,
        // m_m << m_e << M (the paper's two approximations): the link scales with mu^2
        link_mass: 0.01 * mu * mu,
        link_inertia: 1e-4 * mu,
        effector_inertia: 1e-4 * mu,
        ..params_h()
    };
    let (mut num, mut den) = ([0.0f64; 3], [0.0f64; 3]);
    for k in 0..20 {
        let s = k as f64;
        let q = Coords::new(0.1, 1.0, theta, 0.08 * (0.7 * s).sin(), 0.1 + 0.1 * (1.1 * s).cos());
        // theta_dot = 0: the reduced model has no centrifugal or Coriolis terms
        let qd = Coords::new(0.3, -0.2, 0.0, 0.2 * (0.3 * s).cos(), -0.3 * (0.5 * s).sin());
        let m = p.effector_mass;
        let u = Input {
            // the base alone is unaccelerated (T = M g at theta = 0, or no gravity and no thrust)
            thrust: p.uav_mass * gravity / theta.cos(),
            flap: 0.0,
            f_m: m * (gravity * theta.cos() + 3.0 * (0.9 * s).sin()),
            f_e: m * (gravity * theta.sin() - 4.0 * (1.3 * s).cos()),
        };
        let f_c = m * 5.0 * (1.0 + (0.4 * s).sin());
        let full = full_model::accelerations(&q, &qd, &u, [-f_c, 0.0], [0.0; 2], &p);
        let red = reduced_model::accelerations(&q, &u, [-f_c, 0.0], [0.0; 2], &p);
        let groups: [&[usize]; 3] = [&[0, 1], &[2], &[3, 4]];
        for (g, idx) in groups.iter().enumerate() {
            for &i in idx.iter() {
                num[g] = num[g].max((full[i] - red[i]).abs());
                den[g] = den[g].max(red[i].abs());
            }
        }
    }
    [num[0] / den[0], num[1] / den[1], num[2] / den[2]]
}

#[test]
fn reduced_model_is_the_light_arm_limit_of_the_full_model_at_first_order() {
    for (theta, gravity) in [(0.0, 9.81), (0.4, 0.0)] {
        let mus = [1.0, 0.1, 0.01, 0.001];
        let errs: Vec<[f64; 3]> = mus.iter().map(|&mu| full_vs_reduced(mu, theta, gravity)).collect();
        eprintln!("theta {theta}, g {gravity}: relative error [uav, theta, arm] for mu = {mus:?}: {errs:?}");
        for g in 0..3 {
            for w in errs.windows(2) {
                // at least first order in m/M; the arm's error (the base acceleration the reduced
                // model neglects) is exactly first order
                let order = (w[0][g] / w[1][g]).log10();
                assert!(order > 0.9, "group {g}: order {order} ({errs:?})");
                if g == 2 {
                    assert!(order < 1.1, "arm: order {order} ({errs:?})");
                }
            }
            assert!(errs[3][g] < 1e-3, "group {g}: {errs:?}");
        }
    }
}
