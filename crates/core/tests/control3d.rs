//! The 3-D controllers (`scenario-contract-3d.md`, "Controllers") checked against mathematics,
//! not against a second copy of their formulas:
//!
//! - the thrust vectoring: `R_c w = v_c` with `R_c` built from its Euler angles as rotation
//!   matrices, the heading of `R_c` is yaw*, the branch of smaller |roll| against roots of the
//!   roll equation found by bisection, and the degenerate cases finite;
//! - the plane inside: for in-plane states, references and `yaw* = 0` the 3-D laws are eq. (16)
//!   and eqs. (20)-(22), and the whole 3-D paper law (and the baseline) is the planar one, for
//!   random states, references and gains;
//! - the log-map error is the rotation vector (built with Rodrigues' formula);
//! - the arm law's defining properties (gravity compensation, saturation bound per component) and
//!   Prop. 1's 3-D bound, attained;
//! - tau_FF cancels the moment of the arm's joint forces on the UAV, computed from positions (a
//!   cross product in the inertial frame, and the virtual work of the joint forces by finite
//!   differences), with h, d_l, d_m, roll, pitch and yaw all non-zero;
//! - the controller trait and the three kinds.
//!
//! The worst residuals are printed (`cargo test -p aeroarm-core --test control3d -- --nocapture`).

mod common;

use aeroarm_core::control::{ArmLaw, AttitudeLaw, Controller, PaperLaws, PositionLaw, Vectoring};
use aeroarm_core::math::{arg, NestedSaturation};
use aeroarm_core::params::{ActuatorLimits, Range};
use aeroarm_core::planar::{idx, State};
use aeroarm_core::reference::{ReferenceSample, Sample};
use aeroarm_core::spatial::control::{
    standard_vectoring, thrust_vectoring, ArmLaw3, AttitudeLaw3, ControllerKind3, ControllerMemory3, Measurement3,
    PaperLaws3, ReferenceSample3, ShippedController3,
};
use aeroarm_core::spatial::rotation::{euler_from_quat, quat_from_euler, wrap_pi};
use aeroarm_core::spatial::{self, idx3, ActuatorLimits3, Input3, Params3, State3};
use common::Rng;
use core::f64::consts::PI;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector2, Vector3};

// ---------------------------------------------------------------------------------------------
// helpers
// ---------------------------------------------------------------------------------------------

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `Rz(yaw) Ry(pitch) Rx(roll)` as a product of matrices (independent of the quaternion code).
fn r_zyx(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    rz(yaw) * ry(pitch) * rx(roll)
}

/// exp(phi^) by Rodrigues' formula.
fn exp_so3(phi: &Vector3<f64>) -> Matrix3<f64> {
    let a = phi.norm();
    if a == 0.0 {
        return Matrix3::identity();
    }
    let k = phi / a;
    let kx = Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
    Matrix3::identity() + kx * a.sin() + kx * kx * (1.0 - a.cos())
}

fn quat_of(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m))
}

/// A 3-D state with the given attitude (as Euler angles), everything else random.
fn random_state3(rng: &mut Rng, euler: Vector3<f64>) -> State3 {
    let mut x = State3::zeros();
    let q = quat_from_euler(euler);
    let c = q.quaternion().coords;
    x.fixed_rows_mut::<3>(idx3::P).copy_from(&rng.vec3(2.0));
    x[idx3::QUAT] = c[3];
    x[idx3::QUAT + 1] = c[0];
    x[idx3::QUAT + 2] = c[1];
    x[idx3::QUAT + 3] = c[2];
    x[idx3::D_M] = rng.uniform(-0.15, 0.15);
    x[idx3::D_L] = rng.uniform(-0.15, 0.15);
    x[idx3::D_E] = rng.uniform(0.0, 0.3);
    x.fixed_rows_mut::<3>(idx3::V).copy_from(&rng.vec3(1.0));
    x.fixed_rows_mut::<3>(idx3::OMEGA).copy_from(&rng.vec3(2.0));
    x.fixed_rows_mut::<3>(idx3::JOINT_RATES).copy_from(&rng.vec3(0.5));
    x
}

fn rot_of(x: &State3) -> Matrix3<f64> {
    spatial::attitude(x).to_rotation_matrix().into_inner()
}

/// One measured value in the fixed format `docs/numbers.sh` collects (`measure: NAME = VALUE`,
/// three significant digits; docs/3d.md's Control table quotes them).
fn measure(name: &str, value: f64) {
    eprintln!("measure: control3d.{name} = {value:.2e}");
}

/// A count in the same format.
fn measure_count(name: &str, value: usize) {
    eprintln!("measure: control3d.{name} = {value}");
}

/// |a - b| relative to max(1, |b|).
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// Angle difference modulo 2 pi, in (-pi, pi].
fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_pi(a - b)
}

// ---------------------------------------------------------------------------------------------
// thrust vectoring
// ---------------------------------------------------------------------------------------------

/// `R_c w = v_c` to 1e-12 (relative to |v_c|) with R_c = Rz(yaw*) Ry(pitch_c) Rx(roll_c) built from
/// matrices, for control vectors pointing up, sideways and down (tilted beyond 90 degrees), any
/// heading; R_c's heading is yaw* (its x_b axis lies in the vertical plane of heading yaw*, and
/// the ZYX yaw of R_c is yaw* when |pitch_c| < pi/2, yaw* + pi otherwise). `roll_unreachable` is
/// set exactly when the geometry says no roll exists: v_c's part in the heading's x-z plane is
/// shorter than |f_e|.
#[test]
fn thrust_vectoring_solves_r_c_w_equals_v_c_with_heading_yaw_star() {
    let mut rng = Rng(1);
    let (mut worst, mut worst_heading, mut worst_yaw) = (0.0f64, 0.0f64, 0.0f64);
    let (mut tilted, mut unreachable, mut solved) = (0, 0, 0);
    for i in 0..200_000 {
        let vc = if i % 2 == 0 {
            // thrust up: v_c,z > 0
            Vector3::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(0.1, 30.0))
        } else {
            rng.vec3(30.0)
        };
        let n = vc.norm();
        // arm forces below |v_c|, so the root is not clipped
        let (f_e, f_l) = (rng.uniform(-0.7, 0.7) * n, rng.uniform(-0.7, 0.7) * n);
        if f_e * f_e + f_l * f_l >= n * n {
            continue;
        }
        let yaw = rng.uniform(-7.0, 7.0);
        let v = thrust_vectoring(&vc, f_e, f_l, yaw);
        assert!(!v.vc_below_arm);
        assert_eq!(v.yaw_c, yaw);
        let heading_plane = rz(yaw).transpose() * vc;
        let should_be_unreachable = heading_plane.x.powi(2) + heading_plane.z.powi(2) < f_e * f_e * (1.0 - 1e-9);
        if should_be_unreachable != v.roll_unreachable {
            // only at the boundary (within rounding)
            let d = (heading_plane.x.powi(2) + heading_plane.z.powi(2) - f_e * f_e).abs();
            assert!(d < 1e-9 * n * n, "flag {} at {vc:?} f_e {f_e} f_l {f_l} yaw {yaw}", v.roll_unreachable);
            continue;
        }
        if v.roll_unreachable {
            unreachable += 1;
            continue;
        }
        solved += 1;
        let r_c = r_zyx(v.roll_c, v.pitch_c, yaw);
        let w = Vector3::new(-f_e, -f_l, v.s);
        // T_c - f_m = s: |w| = |v_c|
        assert!(rel(w.norm(), n) < 1e-14);
        worst = worst.max((r_c * w - vc).amax() / n);
        assert!((v.residual(&vc) - (r_c * w - vc)).amax() < 1e-12 * n);
        // the heading: Rz(yaw*)^T R_c = Ry Rx, whose (1, 0) entry is 0
        worst_heading = worst_heading.max((rz(yaw).transpose() * r_c)[(1, 0)].abs());
        let e = euler_from_quat(&quat_of(&r_c));
        let want = if v.pitch_c.abs() < PI / 2.0 { yaw } else { yaw + PI };
        if (v.pitch_c.abs() - PI / 2.0).abs() > 1e-3 {
            worst_yaw = worst_yaw.max(angle_diff(e.z, want).abs());
        }
        if vc.z < 0.0 {
            tilted += 1;
        }
        assert!(v.roll_c > -PI && v.roll_c <= PI && v.pitch_c > -PI && v.pitch_c <= PI);
    }
    eprintln!(
        "thrust vectoring: {solved} solved ({tilted} with v_c,z < 0), {unreachable} flagged unreachable; \
         worst |R_c w - v_c| / |v_c| = {worst:.2e}, heading {worst_heading:.2e}, ZYX yaw {worst_yaw:.2e}"
    );
    measure_count("vectoring_solved", solved);
    measure_count("vectoring_solved_vcz_negative", tilted);
    measure("vectoring_rel", worst);
    assert!(solved > 100_000 && tilted > 20_000 && unreachable > 100);
    assert!(worst < 1e-12, "{worst}");
    assert!(worst_heading < 1e-12 && worst_yaw < 1e-9, "{worst_heading} {worst_yaw}");
}

/// Every solution of the roll equation `(Rx(roll) w)_y = u_y` found by bisection on a fine grid
/// (no arccosine): two roots; each with its pitch solves R_c w = v_c, and the law takes the one of
/// smaller |roll|.
#[test]
fn vectoring_takes_the_branch_of_smaller_roll() {
    let mut rng = Rng(2);
    let mut worst: f64 = 0.0;
    let mut cases = 0;
    for _ in 0..2000 {
        let vc = rng.vec3(20.0);
        let n = vc.norm();
        let (f_e, f_l) = (rng.uniform(-0.3, 0.3) * n, rng.uniform(-0.6, 0.6) * n);
        let yaw = rng.uniform(-PI, PI);
        let v = thrust_vectoring(&vc, f_e, f_l, yaw);
        if v.roll_unreachable || v.vc_below_arm {
            continue;
        }
        let w = Vector3::new(-f_e, -f_l, v.s);
        let u = rz(yaw).transpose() * vc;
        let g = |roll: f64| (rx(roll) * w).y - u.y;
        let mut roots = Vec::new();
        let m = 4000;
        for k in 0..m {
            let (mut a, mut b) = (-PI + 2.0 * PI * k as f64 / m as f64, -PI + 2.0 * PI * (k + 1) as f64 / m as f64);
            if g(a) == 0.0 {
                roots.push(a);
                continue;
            }
            if g(a).signum() == g(b).signum() {
                continue;
            }
            for _ in 0..200 {
                let c = 0.5 * (a + b);
                if g(c).signum() == g(a).signum() {
                    a = c;
                } else {
                    b = c;
                }
            }
            roots.push(0.5 * (a + b));
        }
        assert_eq!(roots.len(), 2, "{vc:?} {f_e} {f_l} {yaw}: {roots:?}");
        // the pitch of each root: turn (w_x, (Rx w)_z) onto (u_x, u_z)
        let mut sols: Vec<(f64, f64)> = roots
            .iter()
            .map(|&roll| {
                let a = rx(roll) * w;
                (roll, u.x.atan2(u.z) - a.x.atan2(a.z))
            })
            .collect();
        for &(roll, pitch) in &sols {
            let r = r_zyx(roll, pitch, yaw);
            assert!((r * w - vc).amax() < 1e-9 * n, "root {roll} does not solve");
        }
        sols.sort_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
        worst = worst.max(angle_diff(v.roll_c, sols[0].0).abs()).max(angle_diff(v.pitch_c, sols[0].1).abs());
        assert!(sols[1].0.abs() >= v.roll_c.abs() - 1e-9);
        cases += 1;
    }
    eprintln!("branch choice: {cases} cases, worst angle difference to the bisected smaller-|roll| root {worst:.2e}");
    measure("branch_choice_rad", worst);
    assert!(cases > 1000);
    assert!(worst < 1e-9, "{worst}");
}

/// rho = 0 (w along x_b), |v_c| = 0, w = 0 and the clipped root give finite angles, with the
/// flags set; in the plane the clipped case is eq. (16)'s `arg(v_c) - sign(f_e) pi/2`.
#[test]
fn vectoring_degenerate_cases_are_finite_and_flagged() {
    let finite = |v: &aeroarm_core::spatial::control::Vectoring3| {
        v.s.is_finite() && v.roll_c.is_finite() && v.pitch_c.is_finite() && v.w.iter().all(|c| c.is_finite())
    };
    // |v_c| = 0, arm forces non-zero: clipped, s = 0
    let v = thrust_vectoring(&Vector3::zeros(), 1.0, -0.5, 0.3);
    assert!(finite(&v) && v.vc_below_arm && v.s == 0.0, "{v:?}");
    // |v_c| = 0, no arm force: w = 0
    let v = thrust_vectoring(&Vector3::zeros(), 0.0, 0.0, 0.3);
    assert!(finite(&v) && !v.vc_below_arm && v.s == 0.0 && v.roll_c == 0.0 && v.pitch_c == 0.0, "{v:?}");
    let v = standard_vectoring(&Vector3::zeros(), -1.0);
    assert!(finite(&v) && v.roll_c == 0.0 && v.pitch_c == 0.0);
    // rho = 0: f_l = 0 and s = 0 (|v_c| < |f_e|); in-plane v_c: roll 0, the planar clipped angle
    let vc = Vector3::new(0.3, 0.0, 0.8);
    let v = thrust_vectoring(&vc, 2.0, 0.0, 0.0);
    assert!(finite(&v) && v.vc_below_arm && !v.roll_unreachable && v.roll_c == 0.0, "{v:?}");
    let planar = arg(Vector2::new(vc.x, vc.z)) - PI / 2.0;
    assert!(angle_diff(-v.pitch_c, planar).abs() < 1e-15, "{} vs {planar}", -v.pitch_c);
    // the clipped force points along v_c
    let d = r_zyx(v.roll_c, v.pitch_c, 0.0) * v.w;
    assert!((d.normalize() - vc.normalize()).amax() < 1e-15);
    // rho = 0 with an out-of-plane v_c: no roll can help, flagged
    let v = thrust_vectoring(&Vector3::new(0.3, 0.2, 0.1), 2.0, 0.0, 0.0);
    assert!(finite(&v) && v.roll_unreachable);
    // v_c sideways, larger than its heading-plane part by more than |f_e|: unreachable, finite
    let v = thrust_vectoring(&Vector3::new(0.0, 10.0, 0.5), 3.0, 0.0, 0.0);
    assert!(finite(&v) && v.roll_unreachable && !v.vc_below_arm, "{v:?}");
    // NaN in, NaN out, no panic
    let v = thrust_vectoring(&Vector3::new(f64::NAN, 0.0, 1.0), 0.0, 0.0, 0.0);
    assert!(v.pitch_c.is_nan());
}

/// In the plane (`v_c,y = 0`, `f_l = 0`, `yaw* = 0`): roll_c = 0, -pitch_c = theta_c of eq. (16)
/// (modulo 2 pi), the same root s; the standard vectoring gives theta_c = arg(v_c), T = |v_c|.
#[test]
fn vectoring_in_the_plane_is_eq_16() {
    let mut rng = Rng(3);
    let mut worst: f64 = 0.0;
    for i in 0..100_000 {
        let v2 = if i % 2 == 0 {
            Vector2::new(rng.uniform(-10.0, 10.0), rng.uniform(0.1, 30.0))
        } else {
            Vector2::new(rng.uniform(-30.0, 30.0), rng.uniform(-30.0, 30.0))
        };
        let f_e = rng.uniform(-1.2, 1.2) * v2.norm();
        let vc = Vector3::new(v2.x, 0.0, v2.y);
        let v = thrust_vectoring(&vc, f_e, 0.0, 0.0);
        let s = (v2.norm_squared() - f_e * f_e).max(0.0).sqrt();
        let theta_c = arg(v2) + arg(Vector2::new(f_e, s));
        assert_eq!(v.roll_c, 0.0, "{vc:?} {f_e}");
        assert_eq!(v.s, s);
        assert_eq!(v.vc_below_arm, v2.norm_squared() < f_e * f_e);
        worst = worst.max(angle_diff(-v.pitch_c, theta_c).abs());
        let b = standard_vectoring(&vc, 0.0);
        assert_eq!(b.roll_c, 0.0);
        assert_eq!(b.s, v2.norm());
        worst = worst.max(angle_diff(-b.pitch_c, arg(v2)).abs());
    }
    eprintln!("planar vectoring: worst |-pitch_c - theta_c| (mod 2 pi) = {worst:.2e} rad");
    measure("planar_vectoring_rad", worst);
    assert!(worst < 1e-12, "{worst}");
}

// ---------------------------------------------------------------------------------------------
// attitude law
// ---------------------------------------------------------------------------------------------

/// `e_R = vee(log(R_c^T R))` is the rotation vector phi of `R = R_c exp(phi^)` (Rodrigues), for
/// |phi| < pi; beyond pi it is the same rotation the short way round (angle in [0, pi)).
#[test]
fn log_map_error_is_the_rotation_vector() {
    let mut rng = Rng(4);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let r_c = quat_from_euler(rng.vec3(3.0));
        let axis = rng.vec3(1.0).normalize();
        let angle = rng.uniform(0.0, 2.0 * PI);
        let phi = axis * angle;
        let r = r_c.to_rotation_matrix().into_inner() * exp_so3(&phi);
        let mut x = State3::zeros();
        let q = quat_of(&r);
        let c = q.quaternion().coords;
        x[idx3::QUAT] = c[3];
        x[idx3::QUAT + 1] = c[0];
        x[idx3::QUAT + 2] = c[1];
        x[idx3::QUAT + 3] = c[2];
        let e = AttitudeLaw3::error(&x, &r_c);
        let want = if angle < PI { phi } else { axis * (angle - 2.0 * PI) };
        if (angle - PI).abs() > 1e-6 {
            worst = worst.max((e - want).amax());
        }
        assert!(e.norm() <= PI + 1e-12);
    }
    eprintln!("log map: worst |e_R - phi| = {worst:.2e} rad");
    assert!(worst < 1e-9, "{worst}");
}

/// The attitude law in the plane is eqs. (20)-(22): for in-plane states and R_c = Ry(-theta_c),
/// `-tau_y` is the planar `tau_FF + tau_FB`, `F_x` the planar F, and nothing acts out of the plane.
#[test]
fn attitude_law_in_the_plane_is_eqs_20_to_22() {
    let mut rng = Rng(5);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let (kp, kd, r, h, c) = (
            rng.uniform(1.0, 200.0),
            rng.uniform(0.01, 2.0),
            rng.uniform(0.0, 0.4),
            rng.uniform(-0.2, 0.2),
            rng.uniform(0.05, 0.5),
        );
        let planar = AttitudeLaw { kp, kd, r, h, c };
        let law = AttitudeLaw3 { kp, kd, kp_yaw: rng.uniform(0.1, 5.0), kd_yaw: rng.uniform(0.1, 2.0), r, h, c };
        let mut s = State::zeros();
        s[idx::X] = rng.uniform(-2.0, 2.0);
        s[idx::Y] = rng.uniform(0.0, 2.0);
        s[idx::THETA] = rng.uniform(-1.5, 1.5);
        s[idx::D_M] = rng.uniform(-0.2, 0.2);
        s[idx::D_E] = rng.uniform(0.0, 0.3);
        for k in 0..5 {
            s[idx::RATE + k] = rng.uniform(-2.0, 2.0);
        }
        let theta_c = s[idx::THETA] + rng.uniform(-3.0, 3.0);
        let (f_e, f_m) = (rng.uniform(-7.0, 7.0), rng.uniform(-7.0, 7.0));
        let x = spatial::from_planar(&s);
        let r_c = quat_from_euler(Vector3::new(0.0, -theta_c, 0.0));
        let tau = law.feed_forward(&x, &Vector3::new(f_e, 0.0, f_m)) + law.feedback(&x, &r_c);
        let tau_planar = planar.feed_forward(&s, f_e, f_m) + planar.feedback(&s, theta_c);
        let (fx, fy, tz) = law.flaps(&tau);
        worst = worst.max(rel(-tau.y, tau_planar)).max(rel(fx, tau_planar / c));
        assert!(tau.x.abs() < 1e-12 && tau.z.abs() < 1e-12 && fy.abs() < 1e-12 && tz.abs() < 1e-12, "{tau:?}");
        // the error is [0, pitch - pitch_c, 0] = -(theta - theta_c) e_y
        let e = AttitudeLaw3::error(&x, &r_c);
        assert!((e - Vector3::new(0.0, -(s[idx::THETA] - theta_c), 0.0)).amax() < 1e-12);
    }
    eprintln!("planar attitude law: worst relative difference {worst:.2e}");
    measure("planar_attitude_law_rel", worst);
    assert!(worst < 1e-12, "{worst}");
}

/// tau_FF cancels the moment of the joint forces on the UAV about its c.g. The joint forces
/// `f = [f_e, f_l, f_m]` (body axes) push the effector with `R f` and the UAV with the reaction
/// `-R f` through O_e. Computed from positions two ways: the cross product `(O_e - p) x (-R f)` in
/// the inertial frame, with O_e from the contract's `O_e = p + R [r + d_e, d_l, d_m - h]`; and the
/// virtual work `f . delta_d` of the joint forces when the body turns by a small body rotation with
/// the effector held in place (central finite differences, no cross product). Every lever entry,
/// every Euler angle non-zero.
#[test]
fn feed_forward_cancels_the_arm_moment_about_the_cg() {
    let mut rng = Rng(6);
    let (mut worst_cross, mut worst_work): (f64, f64) = (0.0, 0.0);
    for _ in 0..5000 {
        let (r, h) = (rng.uniform(0.05, 0.4), rng.uniform(-0.2, 0.2));
        let law = AttitudeLaw3 { kp: 1.0, kd: 1.0, kp_yaw: 1.0, kd_yaw: 1.0, r, h, c: 0.2 };
        let euler = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.2, 1.2), rng.uniform(-3.0, 3.0));
        let x = random_state3(&mut rng, euler);
        let f = rng.vec3(7.0);
        let tau_ff = law.feed_forward(&x, &f);
        let rm = rot_of(&x);
        let p = spatial::position(&x);
        let (d_m, d_l, d_e) = (x[idx3::D_M], x[idx3::D_L], x[idx3::D_E]);
        let o_e = p + rm * Vector3::new(r + d_e, d_l, d_m - h);
        let moment = rm.transpose() * (o_e - p).cross(&(-(rm * f)));
        worst_cross = worst_cross.max((tau_ff + moment).amax());
        // virtual work: joints that keep O_e where it is when R -> R exp(delta e_k^)
        let joints_at = |rot: &Matrix3<f64>| {
            let b = rot.transpose() * (o_e - p);
            Vector3::new(b.x - r, b.y, b.z + h) // [d_e, d_l, d_m]
        };
        let dh = 1e-6;
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = dh;
            let dd = joints_at(&(rm * exp_so3(&e))) - joints_at(&(rm * exp_so3(&-e)));
            // moment on the UAV about axis k = dW/d(angle)
            let q_k = f.dot(&dd) / (2.0 * dh);
            worst_work = worst_work.max((tau_ff[k] + q_k).abs());
        }
    }
    eprintln!("tau_FF + arm moment: cross product {worst_cross:.2e} N m, virtual work (FD) {worst_work:.2e} N m");
    measure("feed_forward_cross_Nm", worst_cross);
    measure("feed_forward_virtual_work_Nm", worst_work);
    assert!(worst_cross < 1e-13 && worst_work < 1e-7, "{worst_cross} {worst_work}");
}

// ---------------------------------------------------------------------------------------------
// arm law, Prop. 1
// ---------------------------------------------------------------------------------------------

fn arm(rng: &mut Rng) -> ArmLaw3 {
    ArmLaw3 {
        gains: NestedSaturation {
            k1: rng.uniform(0.1, 5.0),
            k2: rng.uniform(1.0, 200.0),
            lambda1: rng.uniform(0.1, 10.0),
            lambda2: rng.uniform(0.1, 50.0),
        },
        mass: rng.uniform(0.01, 1.0),
        gravity: 9.81,
        kappa_sign: -1.0,
    }
}

/// Zero joint error and zero reference acceleration: exactly the gravity compensation
/// `R^T [0, 0, m g]` (the matrix product, any attitude); otherwise each component differs from
/// `R^T [0, 0, m g] + m dd*` by at most lambda_2; an over-extended joint is pulled back (each
/// of the three), the printed sign pushes it further.
#[test]
fn arm_law_compensates_gravity_and_each_component_saturates_at_lambda2() {
    let mut rng = Rng(7);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let law = arm(&mut rng);
        let x = {
            let e = rng_euler(&mut rng);
            random_state3(&mut rng, e)
        };
        let rm = rot_of(&x);
        let grav = rm.transpose() * Vector3::new(0.0, 0.0, law.mass * law.gravity);
        let at_rest = ReferenceSample3 {
            d_e: Sample { value: x[idx3::D_E], d1: x[idx3::JOINT_RATES + 2], ..Sample::default() },
            d_l: Sample { value: x[idx3::D_L], d1: x[idx3::JOINT_RATES + 1], ..Sample::default() },
            d_m: Sample { value: x[idx3::D_M], d1: x[idx3::JOINT_RATES], ..Sample::default() },
            ..ReferenceSample3::default()
        };
        worst = worst.max((law.forces(&x, &at_rest) - grav).amax());
        let r = ReferenceSample3 {
            d_e: rng.sample(0.3, 1.0, 5.0),
            d_l: rng.sample(0.3, 1.0, 5.0),
            d_m: rng.sample(0.3, 1.0, 5.0),
            ..ReferenceSample3::default()
        };
        let ff = grav + Vector3::new(r.d_e.d2, r.d_l.d2, r.d_m.d2) * law.mass;
        let k = law.forces(&x, &r) - ff;
        assert!(k.amax() <= law.gains.lambda2 * (1.0 + 1e-12) + 1e-12, "{k:?} > {}", law.gains.lambda2);
    }
    eprintln!("arm law at zero error: worst |f - R^T [0, 0, m g]| = {worst:.2e} N");
    assert!(worst < 1e-14, "{worst}");
    // sign, per joint: over-extension by 0.05 m at rest, level attitude
    let law = arm(&mut Rng(8));
    let x = random_state3(&mut Rng(9), Vector3::zeros());
    for j in 0..3 {
        let mut r = ReferenceSample3 {
            d_e: Sample { value: x[idx3::D_E], d1: x[idx3::JOINT_RATES + 2], ..Sample::default() },
            d_l: Sample { value: x[idx3::D_L], d1: x[idx3::JOINT_RATES + 1], ..Sample::default() },
            d_m: Sample { value: x[idx3::D_M], d1: x[idx3::JOINT_RATES], ..Sample::default() },
            ..ReferenceSample3::default()
        };
        [&mut r.d_e, &mut r.d_l, &mut r.d_m][j].value -= 0.05;
        let grav = law.gravity_compensation(&x);
        assert!(law.forces(&x, &r)[j] < grav[j], "joint {j} must be pulled back");
        let printed = ArmLaw3 { kappa_sign: 1.0, ..law };
        assert!(printed.forces(&x, &r)[j] > grav[j]);
    }
}

fn rng_euler(rng: &mut Rng) -> Vector3<f64> {
    Vector3::new(rng.uniform(-PI, PI), rng.uniform(-1.5, 1.5), rng.uniform(-PI, PI))
}

/// Prop. 1 in 3-D: `|[f_e, f_l, f_m]| <= m g + m |dd*| + sqrt(3) lambda_2` on random samples
/// (attitudes, errors, reference accelerations with |dd*| <= A), and the bound is attained (so
/// sqrt(3), not the planar sqrt(2), is needed): attitude with R^T e_z = [1, 1, 1]/sqrt(3), all three
/// components saturated the same way, dd* along the same direction.
#[test]
fn prop1_bound_in_3d_holds_and_is_attained() {
    let mut rng = Rng(10);
    let mut worst_ratio: f64 = 0.0;
    for _ in 0..50_000 {
        let law = arm(&mut rng);
        let x = {
            let e = rng_euler(&mut rng);
            random_state3(&mut rng, e)
        };
        let a_max = rng.uniform(0.0, 20.0);
        let dir = rng.vec3(1.0);
        let dd = if dir.norm() > 0.0 { dir.normalize() * rng.uniform(0.0, a_max) } else { Vector3::zeros() };
        let mut r = ReferenceSample3 {
            d_e: rng.sample(0.5, 3.0, 0.0),
            d_l: rng.sample(0.5, 3.0, 0.0),
            d_m: rng.sample(0.5, 3.0, 0.0),
            ..ReferenceSample3::default()
        };
        r.d_e.d2 = dd.x;
        r.d_l.d2 = dd.y;
        r.d_m.d2 = dd.z;
        let f = law.forces(&x, &r);
        worst_ratio = worst_ratio.max(f.norm() / law.force_bound(a_max));
    }
    eprintln!("Prop. 1 (3-D): worst |f| / bound over random samples = {worst_ratio:.4}");
    assert!(worst_ratio <= 1.0 + 1e-12, "{worst_ratio}");
    // attained
    let law = ArmLaw3 {
        gains: NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.2),
        mass: 0.1,
        gravity: 9.81,
        kappa_sign: -1.0,
    };
    let n = Vector3::new(1.0, 1.0, 1.0).normalize();
    let q = UnitQuaternion::rotation_between(&n, &Vector3::z()).unwrap(); // R n = e_z, so R^T e_z = n
    let mut x = State3::zeros();
    let c = q.quaternion().coords;
    x[idx3::QUAT] = c[3];
    x[idx3::QUAT + 1] = c[0];
    x[idx3::QUAT + 2] = c[1];
    x[idx3::QUAT + 3] = c[2];
    let a = 4.0;
    let big = |d2: f64| Sample { value: 10.0, d1: 100.0, d2, d3: 0.0 }; // d far below d*: -kappa = +lambda2
    let r = ReferenceSample3 { d_e: big(a * n.x), d_l: big(a * n.y), d_m: big(a * n.z), ..ReferenceSample3::default() };
    let f = law.forces(&x, &r);
    let bound = law.force_bound(a);
    eprintln!("Prop. 1 (3-D) attained: |f| = {} N, bound {} N", f.norm(), bound);
    assert!(rel(f.norm(), bound) < 1e-14, "{} vs {bound}", f.norm());
    let planar_style = law.mass * law.gravity + law.mass * a + law.gains.bound();
    assert!(f.norm() > planar_style + 1.0);
}

// ---------------------------------------------------------------------------------------------
// the whole law, in the plane and out of it
// ---------------------------------------------------------------------------------------------

/// The full paper law (and the baseline) in the plane is the planar law: for random in-plane
/// states, references, gains, masses and geometry (h != 0), the 3-D output maps to the planar
/// `PaperLaws::paper` output (F_x = F, T, f_m, f_e, commanded and applied, saturation flags,
/// -pitch_c = theta_c modulo 2 pi, v_c) to 1e-12, with roll_c = 0 and nothing out of the plane.
/// Samples where the planar attitude error |theta - theta_c| exceeds pi are not compared: there
/// the log map turns the short way and the unwrapped eq. (22) does not (module docs).
#[test]
fn paper_law_in_the_plane_is_the_planar_law() {
    let mut rng = Rng(11);
    let mut worst: f64 = 0.0;
    let (mut compared, mut skipped) = (0, 0);
    for i in 0..40_000 {
        let vectoring = if i % 2 == 0 { Vectoring::Modified } else { Vectoring::Standard };
        let ns = |rng: &mut Rng, eps: f64| {
            NestedSaturation::scheduled(
                rng.uniform(0.3, 3.0),
                rng.uniform(20.0, 300.0),
                rng.uniform(1.0, 10.0),
                rng.uniform(20.0, 300.0),
                eps,
            )
        };
        let (big_m, m, g) = (rng.uniform(0.8, 4.0), rng.uniform(0.02, 0.4), rng.uniform(9.0, 10.0));
        let (eps_m, eps) = (rng.uniform(0.02, 0.4), rng.uniform(0.02, 0.4));
        let planar = PaperLaws {
            arm: ArmLaw { gains: ns(&mut rng, eps_m), mass: m, gravity: g, kappa_sign: -1.0 },
            position: PositionLaw { gains: ns(&mut rng, eps), mass: big_m, gravity: g },
            attitude: AttitudeLaw {
                kp: rng.uniform(5.0, 150.0),
                kd: rng.uniform(0.05, 1.0),
                r: rng.uniform(0.05, 0.3),
                h: rng.uniform(-0.1, 0.1),
                c: rng.uniform(0.1, 0.3),
            },
            limits: ActuatorLimits {
                thrust: Range::new(0.0, rng.uniform(20.0, 60.0)),
                flap: Range::new(-rng.uniform(1.0, 20.0), rng.uniform(1.0, 20.0)),
                f_m: Range::new(-rng.uniform(2.0, 10.0), rng.uniform(2.0, 10.0)),
                f_e: Range::new(-rng.uniform(2.0, 10.0), rng.uniform(2.0, 10.0)),
            },
        };
        let laws =
            PaperLaws3::from_planar(&planar, rng.uniform(0.1, 2.0), rng.uniform(0.1, 2.0), Range::new(-0.5, 0.5));
        let mut s = State::zeros();
        s[idx::X] = rng.uniform(-1.0, 1.0);
        s[idx::Y] = rng.uniform(0.0, 2.0);
        s[idx::THETA] = rng.uniform(-0.8, 0.8);
        s[idx::D_M] = rng.uniform(-0.1, 0.1);
        s[idx::D_E] = rng.uniform(0.0, 0.3);
        s[idx::RATE + idx::X] = rng.uniform(-1.0, 1.0);
        s[idx::RATE + idx::Y] = rng.uniform(-1.0, 1.0);
        s[idx::RATE + idx::THETA] = rng.uniform(-3.0, 3.0);
        s[idx::RATE + idx::D_M] = rng.uniform(-0.5, 0.5);
        s[idx::RATE + idx::D_E] = rng.uniform(-0.5, 0.5);
        let r2 = ReferenceSample {
            x: rng.sample(1.0, 0.5, 0.0),
            y: Sample { value: rng.uniform(0.0, 2.0), d1: rng.uniform(-0.5, 0.5), ..Sample::default() },
            d_m: rng.sample(0.1, 0.2, 2.0),
            d_e: Sample {
                value: rng.uniform(0.0, 0.3),
                d1: rng.uniform(-0.2, 0.2),
                d2: rng.uniform(-2.0, 2.0),
                d3: 0.0,
            },
            f_c: Sample::default(),
        };
        let r3 = ReferenceSample3 {
            x: r2.x,
            y: Sample::default(),
            z: r2.y,
            yaw: Sample::default(),
            d_m: r2.d_m,
            d_l: Sample::default(),
            d_e: r2.d_e,
            f_c: r2.f_c,
        };
        let x = spatial::from_planar(&s);
        let p = planar.paper(&s, &r2, vectoring);
        let o = laws.paper(&x, &r3, vectoring);
        if (s[idx::THETA] - p.theta_c).abs() >= PI - 1e-9 {
            skipped += 1;
            continue;
        }
        compared += 1;
        for (a, b) in [
            (o.commanded.thrust, p.commanded.thrust),
            (o.commanded.flap_x, p.commanded.flap),
            (o.commanded.f_m, p.commanded.f_m),
            (o.commanded.f_e, p.commanded.f_e),
            (o.input.thrust, p.input.thrust),
            (o.input.flap_x, p.input.flap),
            (o.input.f_m, p.input.f_m),
            (o.input.f_e, p.input.f_e),
            (o.v_c[0], p.v_c[0]),
            (o.v_c[2], p.v_c[1]),
        ] {
            worst = worst.max(rel(a, b));
        }
        worst = worst.max(angle_diff(-o.attitude_c[1], p.theta_c).abs());
        assert_eq!(o.attitude_c[0], 0.0);
        assert_eq!(o.attitude_c[2], 0.0);
        assert_eq!(o.v_c[1], 0.0);
        for v in [o.commanded.flap_y, o.commanded.yaw_torque, o.commanded.f_l] {
            assert!(v.abs() < 1e-12, "out of plane {v} in {o:?}");
        }
        let sat = o.saturated;
        assert_eq!([sat[0], sat[1], sat[4], sat[6]], p.saturated, "{o:?}\n{p:?}");
        assert_eq!(o.vc_below_arm, p.vc_below_fe);
        assert_eq!(o.assumption_15_violated, p.assumption_15_violated);
    }
    eprintln!("paper law in the plane: {compared} compared, {skipped} skipped (|theta - theta_c| >= pi), worst relative difference {worst:.2e}");
    measure("planar_paper_law_rel", worst);
    assert!(compared > 39_000, "{compared}");
    assert!(worst < 1e-12, "{worst}");
}

fn docking_controller(kind: ControllerKind3) -> ShippedController3 {
    let limits = ActuatorLimits3 {
        thrust: Range::new(-1e9, 1e9),
        flap: Range::new(-1e9, 1e9),
        yaw_torque: Range::new(-1e9, 1e9),
        ..ActuatorLimits3::TABLE_I
    };
    let p = Params3 { h: 0.03, ..Params3::TABLE_I };
    ShippedController3::new(kind, PaperLaws3::docking(&p, limits))
}

/// Hover at the set point with a yaw heading, the arm out of the plane (d_l != 0) and h != 0:
/// the arm holds the effector's weight, the thrust carries UAV and effector, R_c is level at
/// yaw*, and the flaps' body torque `[c F_y, -c F_x, 0]` cancels the moment of the effector's
/// weight about the c.g., `b_e x (R^T [0, 0, -m g])`, computed from the contract's O_e.
#[test]
fn hover_with_yaw_and_a_lateral_arm_balances_the_arm_weight() {
    let ctl = docking_controller(ControllerKind3::Paper);
    let p = Params3 { h: 0.03, ..Params3::TABLE_I };
    let yaw = 0.7;
    let mut x = State3::zeros();
    let q = quat_from_euler(Vector3::new(0.0, 0.0, yaw));
    let c = q.quaternion().coords;
    x[idx3::P + 2] = 1.0;
    x[idx3::QUAT] = c[3];
    x[idx3::QUAT + 1] = c[0];
    x[idx3::QUAT + 2] = c[1];
    x[idx3::QUAT + 3] = c[2];
    x[idx3::D_M] = 0.02;
    x[idx3::D_L] = -0.04;
    x[idx3::D_E] = 0.1;
    let val = |v| Sample { value: v, ..Sample::default() };
    let r = ReferenceSample3 {
        z: val(1.0),
        yaw: val(yaw),
        d_m: val(0.02),
        d_l: val(-0.04),
        d_e: val(0.1),
        ..ReferenceSample3::default()
    };
    let out = ctl.sample(&mut ControllerMemory3::default(), &x, &r);
    let mg = p.effector_mass * p.gravity;
    let u = out.input;
    assert!(u.f_e.abs() < 1e-15 && u.f_l.abs() < 1e-15 && (u.f_m - mg).abs() < 1e-14, "{u:?}");
    assert!((u.thrust - (p.uav_mass * p.gravity + mg)).abs() < 1e-12);
    assert!(out.attitude_c[0].abs() < 1e-15 && out.attitude_c[1].abs() < 1e-15 && out.attitude_c[2] == yaw);
    let rm = rot_of(&x);
    let pos = spatial::position(&x);
    let o_e = pos + rm * Vector3::new(p.r + 0.1, -0.04, 0.02 - p.h);
    let weight_moment = rm.transpose() * (o_e - pos).cross(&Vector3::new(0.0, 0.0, -mg));
    let flap_torque = Vector3::new(p.c * u.flap_y, -p.c * u.flap_x, u.yaw_torque);
    assert!((flap_torque + weight_moment).amax() < 1e-14, "{flap_torque:?} vs {weight_moment:?}");
    assert!(u.flap_y.abs() > 0.01 && u.flap_x.abs() > 0.01);
    assert!(ShippedController3::thrust_vectoring_residual(&out).amax() < 1e-13);
}

/// Away from the plane (random attitude, heading, arm), the paper law's output solves the
/// vectoring with the applied forces, `R_c [-f_e, -f_l, T_c - f_m] = v_c`, to 1e-12 relative.
#[test]
fn paper_law_output_solves_the_vectoring_with_the_applied_arm_forces() {
    let ctl = docking_controller(ControllerKind3::Paper);
    let mut rng = Rng(12);
    let mut worst: f64 = 0.0;
    let (mut n, mut unsolvable) = (0, 0);
    for _ in 0..20_000 {
        let x = {
            let e = Vector3::new(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-PI, PI));
            random_state3(&mut rng, e)
        };
        let r = ReferenceSample3 {
            x: rng.sample(2.0, 1.0, 0.0),
            y: rng.sample(2.0, 1.0, 0.0),
            z: rng.sample(2.0, 1.0, 0.0),
            yaw: rng.sample(PI, 0.0, 0.0),
            d_m: rng.sample(0.1, 0.2, 2.0),
            d_l: rng.sample(0.1, 0.2, 2.0),
            d_e: rng.sample(0.3, 0.2, 2.0),
            f_c: Sample::default(),
        };
        let out = ctl.sample(&mut ControllerMemory3::default(), &x, &r);
        assert!(out.input.to_array().iter().all(|v| v.is_finite()));
        // the vectoring's own flags: the root clipped or no roll at this heading
        let v = thrust_vectoring(&Vector3::from(out.v_c), out.input.f_e, out.input.f_l, r.yaw.value);
        assert_eq!(out.assumption_15_violated, v.s <= 0.0 || v.roll_unreachable);
        if out.assumption_15_violated {
            unsolvable += 1;
            continue;
        }
        n += 1;
        let vc = Vector3::from(out.v_c);
        worst = worst.max(ShippedController3::thrust_vectoring_residual(&out).amax() / vc.norm());
        assert_eq!(out.attitude_c[2], r.yaw.value);
    }
    eprintln!(
        "paper law (3-D): {n} samples, worst |R_c w - v_c| / |v_c| = {worst:.2e} ({unsolvable} flagged unsolvable)"
    );
    assert!(n > 19_000 && worst < 1e-12, "{n} {worst}");
}

/// The baseline: T = |v_c|, R_c from w = [0, 0, |v_c|], tau = tau_FB only (the flaps do not hold
/// the arm's weight torque), the same arm law.
#[test]
fn vtol_baseline_ignores_the_arm() {
    let paper = docking_controller(ControllerKind3::Paper);
    let base = docking_controller(ControllerKind3::VtolBaseline);
    let mut rng = Rng(13);
    for _ in 0..1000 {
        let x = {
            let e = Vector3::new(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-PI, PI));
            random_state3(&mut rng, e)
        };
        let r = ReferenceSample3 {
            z: rng.sample(2.0, 0.0, 0.0),
            yaw: rng.sample(PI, 0.0, 0.0),
            ..ReferenceSample3::default()
        };
        let o = base.sample(&mut ControllerMemory3::default(), &x, &r);
        let op = paper.sample(&mut ControllerMemory3::default(), &x, &r);
        let vc = Vector3::from(o.v_c);
        assert!(rel(o.commanded.thrust, vc.norm()) < 1e-15);
        let rc = r_zyx(o.attitude_c[0], o.attitude_c[1], o.attitude_c[2]);
        assert!((rc * Vector3::new(0.0, 0.0, vc.norm()) - vc).amax() < 1e-12 * vc.norm());
        let tau_fb = base.laws.attitude.feedback(&x, &quat_from_euler(Vector3::from(o.attitude_c)));
        let (fx, fy, tz) = base.laws.attitude.flaps(&tau_fb);
        assert_eq!((o.commanded.flap_x, o.commanded.flap_y, o.commanded.yaw_torque), (fx, fy, tz));
        assert_eq!(
            (o.commanded.f_e, o.commanded.f_l, o.commanded.f_m),
            (op.commanded.f_e, op.commanded.f_l, op.commanded.f_m)
        );
        assert!(!o.vc_below_arm);
    }
}

/// Open loop: the input clamped, no attitude reference or control vector (NaN); the controller
/// trait counts samples; the kinds' names are the contract's; Prop. 1's bound is the arm law's.
#[test]
fn shipped_controller_kinds_and_trait() {
    let u = Input3::from_array([50.0, -9.0, 1.0, 2.0, 1.0, -8.0, 0.0]);
    let mut ctl = docking_controller(ControllerKind3::OpenLoop(u));
    ctl.laws.limits = ActuatorLimits3::TABLE_I;
    let mut mem = ctl.init();
    let m = Measurement3::new(State3::zeros(), f64::NAN);
    let out = ctl.update(&mut mem, 0.0, &m, &ReferenceSample3::default());
    assert_eq!(out.input.to_array(), [30.0, -3.0, 1.0, 0.5, 1.0, -7.0, 0.0]);
    assert_eq!(out.saturated, [true, true, false, true, false, true, false]);
    assert_eq!(out.commanded, u);
    assert!(out.attitude_c.iter().all(|a| a.is_nan()) && out.v_c.iter().all(|v| v.is_nan()));
    let _ = ctl.update(&mut mem, 0.001, &m, &ReferenceSample3::default());
    assert_eq!(mem.samples, 2);
    ctl.reset(&mut mem);
    assert_eq!(mem.samples, 0);
    assert_eq!(ControllerKind3::Paper.as_str(), "paper");
    assert_eq!(ControllerKind3::VtolBaseline.as_str(), "vtol-baseline");
    assert_eq!(ControllerKind3::OpenLoop(u).as_str(), "open-loop");
    let b = ctl.arm_force_bound(2.0).unwrap();
    assert!(rel(b, 0.1 * 9.81 + 0.1 * 2.0 + 3f64.sqrt() * 30.0) < 1e-15);
    // the paper's law through the trait = the law itself
    let paper = docking_controller(ControllerKind3::Paper);
    let x = random_state3(&mut Rng(14), Vector3::new(0.1, -0.2, 0.3));
    let r = ReferenceSample3 { z: Sample { value: 1.0, ..Sample::default() }, ..ReferenceSample3::default() };
    let via_trait = paper.update(&mut paper.init(), 0.0, &Measurement3::new(x, 0.0), &r);
    let direct = paper.laws.paper(&x, &r, Vectoring::Modified);
    let same = |a: &aeroarm_core::spatial::control::ControlOutput3,
                b: &aeroarm_core::spatial::control::ControlOutput3| {
        a.input == b.input
            && a.commanded == b.commanded
            && a.saturated == b.saturated
            && a.attitude_c == b.attitude_c
            && a.v_c == b.v_c
    };
    assert!(same(&via_trait, &direct));
    assert!(via_trait.diagnostics.f_c_estimate.is_nan());
    // clamping the output again changes nothing
    let mut again = via_trait;
    again.clamp_to(&paper.laws.limits);
    assert!(same(&again, &via_trait));
}
