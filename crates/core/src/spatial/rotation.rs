//! Attitude in 3-D: unit quaternions (what the simulator integrates), rotation matrices, the
//! contract's ZYX Euler angles (what files and CSV carry), Euler rates and body rates, the log
//! map.
//!
//! `R = Rz(yaw) Ry(pitch) Rx(roll)` maps body to inertial (nalgebra's
//! [`UnitQuaternion::from_euler_angles`] is exactly this product). Euler angles come back with
//! roll and yaw in (-pi, pi] and pitch in [-pi/2, pi/2]; at pitch = +-pi/2 (gimbal lock) roll and
//! yaw are not separately defined (nalgebra then puts the whole rotation about z_b into yaw with
//! roll = 0) and the Euler rates are not finite: the simulator never needs them there, only
//! files and CSV do, and the contract keeps its scenarios away from that attitude.

use crate::lanes::Real;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3, Vector4};

/// The unit quaternion of ZYX Euler angles `[roll, pitch, yaw]` \[rad\].
#[inline]
pub fn quat_from_euler(euler: Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(euler[0], euler[1], euler[2])
}

/// `[roll, pitch, yaw]` \[rad\] of an attitude: roll and yaw in (-pi, pi], pitch in
/// [-pi/2, pi/2].
#[inline]
pub fn euler_from_quat(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (roll, pitch, yaw) = q.euler_angles();
    Vector3::new(wrap_pi(roll), pitch, wrap_pi(yaw))
}

/// An angle wrapped to (-pi, pi] \[rad\].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    use core::f64::consts::PI;
    if a > -PI && a <= PI {
        return a;
    }
    let mut w = libm::remainder(a, 2.0 * PI);
    if w <= -PI {
        w += 2.0 * PI;
    }
    w
}

/// Body rates omega [rad/s] (`omega^ = R^T R_dot`) from ZYX Euler angles and their rates:
/// `omega = [roll_dot - sin(pitch) yaw_dot, cos(roll) pitch_dot + sin(roll) cos(pitch) yaw_dot,
/// -sin(roll) pitch_dot + cos(roll) cos(pitch) yaw_dot]`.
#[inline]
pub fn body_rates_from_euler_rates(euler: Vector3<f64>, euler_dot: Vector3<f64>) -> Vector3<f64> {
    let (sr, cr) = libm::sincos(euler[0]);
    let (sp, cp) = libm::sincos(euler[1]);
    let (rd, pd, yd) = (euler_dot[0], euler_dot[1], euler_dot[2]);
    Vector3::new(rd - sp * yd, cr * pd + sr * cp * yd, -sr * pd + cr * cp * yd)
}

/// ZYX Euler rates [rad/s] from body rates (the inverse of
/// [`body_rates_from_euler_rates`]; not finite at pitch = +-pi/2).
#[inline]
pub fn euler_rates_from_body_rates(euler: Vector3<f64>, omega: Vector3<f64>) -> Vector3<f64> {
    let (sr, cr) = libm::sincos(euler[0]);
    let (sp, cp) = libm::sincos(euler[1]);
    let (wx, wy, wz) = (omega[0], omega[1], omega[2]);
    let a = sr * wy + cr * wz; // = cos(pitch) yaw_dot
    Vector3::new(wx + sp / cp * a, cr * wy - sr * wz, a / cp)
}

/// Time derivative of the stored quaternion `[w, x, y, z]` for body rates omega:
/// `q_dot = 1/2 q (x) [0, omega]`.
#[inline]
pub fn quat_derivative(q: &Vector4<f64>, omega: &Vector3<f64>) -> Vector4<f64> {
    Vector4::from(quat_rate([q[0], q[1], q[2], q[3]], [omega[0], omega[1], omega[2]]))
}

/// [`quat_derivative`] over a scalar `V` (`f64` or lanes, [`crate::lanes::Real`]): `1/2 q (x) [0, omega]` of the stored `[w, x, y, z]`.
#[inline(always)]
pub fn quat_rate<V: Real>(q: [V; 4], omega: [V; 3]) -> [V; 4] {
    let [w, x, y, z] = q;
    let [p, r, s] = omega;
    let h = V::splat(0.5);
    [
        h * (-x * p - y * r - z * s),
        h * (w * p + y * s - z * r),
        h * (w * r - x * s + z * p),
        h * (w * s + x * r - y * p),
    ]
}

/// The stored `[w, x, y, z]` of a unit quaternion.
#[inline]
pub fn to_wxyz(q: &UnitQuaternion<f64>) -> Vector4<f64> {
    let c = q.quaternion().coords; // nalgebra keeps [x, y, z, w]
    Vector4::new(c[3], c[0], c[1], c[2])
}

/// The unit quaternion of stored `[w, x, y, z]` (normalized).
#[inline]
pub fn from_wxyz(q: &Vector4<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// The skew matrix `v^` with `v^ w = v x w`.
#[inline]
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0)
}

/// `vee(log(R))`: the rotation vector of an attitude \[rad\], angle in [0, pi] (the shorter way
/// round; at exactly pi either axis direction is a solution).
#[inline]
pub fn log_vee(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    // nalgebra's scaled_axis takes the quaternion with w >= 0, i.e. the angle in [0, pi]
    q.scaled_axis()
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use core::f64::consts::PI;

    /// One measured value in the fixed format `docs/numbers.sh` collects (`measure: NAME = VALUE`,
    /// three significant digits; docs/3d.md's Physics table quotes them).
    fn measure(name: &str, value: f64) {
        std::eprintln!("measure: rotation.{name} = {value:.2e}");
    }

    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = libm::sincos(a);
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn ry(a: f64) -> Matrix3<f64> {
        let (s, c) = libm::sincos(a);
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = libm::sincos(a);
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    #[test]
    fn the_quaternion_is_rz_ry_rx_and_euler_round_trips() {
        let mut worst: f64 = 0.0;
        for i in 0..7 {
            for j in 0..7 {
                for k in 0..7 {
                    let e = Vector3::new(-3.0 + i as f64, -1.5 + 0.5 * j as f64 + 0.01, -3.1 + k as f64);
                    let q = quat_from_euler(e);
                    let r = rz(e[2]) * ry(e[1]) * rx(e[0]);
                    worst = worst.max((q.to_rotation_matrix().into_inner() - r).abs().max());
                    let back = euler_from_quat(&q);
                    worst = worst.max((back - e).abs().max());
                }
            }
        }
        measure("euler_round_trip", worst);
        assert!(worst < 1e-12, "{worst}");
        // the wrapping convention: yaw = pi stays pi, -pi becomes pi
        assert_eq!(wrap_pi(-PI), PI);
        assert_eq!(wrap_pi(PI), PI);
        assert!((wrap_pi(3.0 * PI + 0.25) - (-PI + 0.25)).abs() < 1e-12);
    }

    #[test]
    fn body_rates_are_r_transpose_r_dot_by_finite_differences() {
        let e = Vector3::new(0.3, -0.7, 2.1);
        let ed = Vector3::new(0.4, -1.1, 0.9);
        let h = 1e-6;
        let r = |t: f64| quat_from_euler(e + ed * t).to_rotation_matrix().into_inner();
        let rdot = (r(h) - r(-h)) / (2.0 * h);
        let w_hat = r(0.0).transpose() * rdot;
        let w = Vector3::new(w_hat[(2, 1)], w_hat[(0, 2)], w_hat[(1, 0)]);
        let omega = body_rates_from_euler_rates(e, ed);
        let fd = (w - omega).abs().max();
        measure("body_rates_fd", fd);
        assert!(fd < 1e-8, "{w} vs {omega}");
        let inverse = (euler_rates_from_body_rates(e, omega) - ed).abs().max();
        measure("euler_rates_inverse", inverse);
        assert!(inverse < 1e-13);
        // the quaternion derivative agrees with d/dt of the quaternion of the Euler path
        let qv = |t: f64| to_wxyz(&quat_from_euler(e + ed * t));
        let qdot = (qv(h) - qv(-h)) / (2.0 * h);
        let qfd = (quat_derivative(&qv(0.0), &omega) - qdot).abs().max();
        measure("quat_derivative_fd", qfd);
        assert!(qfd < 1e-8);
    }

    #[test]
    fn log_map_is_the_rotation_vector() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        let mut worst: f64 = 0.0;
        for angle in [0.0, 1e-9, 0.5, 2.0, 3.1] {
            let q = UnitQuaternion::from_scaled_axis(axis * angle);
            let e = (log_vee(&q) - axis * angle).abs().max();
            assert!(e < 1e-12);
            // the quaternion's sign does not matter
            let neg = UnitQuaternion::new_unchecked(-q.into_inner());
            let e_neg = (log_vee(&neg) - axis * angle).abs().max();
            assert!(e_neg < 1e-12);
            worst = worst.max(e).max(e_neg);
        }
        measure("log_map", worst);
        let v = Vector3::new(1.0, 2.0, 3.0);
        let w = Vector3::new(-0.5, 0.25, 4.0);
        assert_eq!(hat(&v) * w, v.cross(&w));
    }
}
