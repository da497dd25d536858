//! The one conversion between aeroarm's frames and PX4's (docs/px4.md, "Frames").
//!
//! Inside aeroarm the inertial frame is read as **ENU** (x east, y north, z up: the contract's
//! "x forward, y left, z up" with forward = east, ROS REP 103's world frame) and the body frame
//! is **FLU** (x forward, y left, z up: the URDF base link's). On the wire PX4 wants **NED**
//! (x north, y east, z down) and **FRD** (x forward, y right, z down). Both changes are
//! half-turns, so each is its own inverse:
//!
//! - `v_ned = A v_enu` with `A = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]` (a half-turn about the
//!   bisector of east and north);
//! - `v_frd = B v_flu` with `B = diag(1, -1, -1)` (a half-turn about the body's x);
//! - the attitude `R_ned_frd = A R_enu_flu B` (body to inertial), so that
//!   `R_ned_frd v_frd = A R_enu_flu v_flu`.
//!
//! Consequences (tested): yaw 0 in aeroarm (nose east) is heading +90 deg in PX4, and a yaw ψ
//! counter-clockwise from east is `pi/2 - ψ` clockwise from north; roll keeps its sign, pitch
//! flips it (FLU's +pitch puts the nose down, FRD's puts it up).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// ENU to NED (and back: the map is its own inverse).
#[inline]
pub fn enu_to_ned(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v[1], v[0], -v[2])
}

/// FLU to FRD (and back).
#[inline]
pub fn flu_to_frd(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v[0], -v[1], -v[2])
}

/// `R_ned_frd = A R_enu_flu B` for the rotation `r` body (FLU) to inertial (ENU).
pub fn rotation_ned_frd(r: &Matrix3<f64>) -> Matrix3<f64> {
    let a = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    let b = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    a * r * b
}

/// The attitude quaternion `[w, x, y, z]` PX4 reads (FRD body to NED, `w >= 0`) of the rotation
/// `r` body (FLU) to inertial (ENU).
pub fn quaternion_ned_frd(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rotation_ned_frd(r)));
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.w, s * q.i, s * q.j, s * q.k]
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::FRAC_PI_2;

    /// ZYX Euler of a rotation (roll, pitch, yaw), hand-rolled for the tests.
    fn euler(r: &Matrix3<f64>) -> [f64; 3] {
        [r[(2, 1)].atan2(r[(2, 2)]), (-r[(2, 0)]).asin(), r[(1, 0)].atan2(r[(0, 0)])]
    }
    fn zyx(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
        *(Rotation3::from_euler_angles(roll, pitch, yaw)).matrix()
    }

    #[test]
    fn vectors_by_hand() {
        // 1 m east, 2 m north, 3 m up = 2 m north, 1 m east, 3 m down
        assert_eq!(enu_to_ned(&Vector3::new(1.0, 2.0, 3.0)), Vector3::new(2.0, 1.0, -3.0));
        // forward 1, left 2, up 3 = forward 1, right -2, down -3
        assert_eq!(flu_to_frd(&Vector3::new(1.0, 2.0, 3.0)), Vector3::new(1.0, -2.0, -3.0));
        // each is its own inverse
        let v = Vector3::new(0.3, -1.7, 2.9);
        assert_eq!(enu_to_ned(&enu_to_ned(&v)), v);
        assert_eq!(flu_to_frd(&flu_to_frd(&v)), v);
        // gravity's specific force at rest: +9.81 up in FLU is -9.81 along FRD's z (PX4 reads
        // z_acc = -g level at rest)
        assert_eq!(flu_to_frd(&Vector3::new(0.0, 0.0, 9.81))[2], -9.81);
    }

    #[test]
    fn level_nose_east_is_heading_90_degrees() {
        let q = quaternion_ned_frd(&Matrix3::identity());
        let h = core::f64::consts::FRAC_1_SQRT_2;
        for (a, b) in q.iter().zip([h, 0.0, 0.0, h]) {
            assert!((a - b).abs() < 1e-15, "{q:?}");
        }
    }

    #[test]
    fn euler_angles_by_hand() {
        for &(roll, pitch, yaw) in &[(0.3, 0.0, 0.0), (0.0, 0.2, 0.0), (0.0, 0.0, 0.7), (0.1, -0.25, 1.2)] {
            let e = euler(&rotation_ned_frd(&zyx(roll, pitch, yaw)));
            let want = [roll, -pitch, FRAC_PI_2 - yaw];
            for i in 0..3 {
                assert!((e[i] - want[i]).abs() < 1e-12, "{roll} {pitch} {yaw}: {e:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn rotated_vectors_agree_in_both_frames() {
        let r = zyx(0.4, -0.3, 2.0);
        let v_flu = Vector3::new(0.5, -0.2, 1.1);
        let lhs = rotation_ned_frd(&r) * flu_to_frd(&v_flu);
        let rhs = enu_to_ned(&(r * v_flu));
        assert!((lhs - rhs).norm() < 1e-15);
        // the quaternion is the same rotation
        let [w, x, y, z] = quaternion_ned_frd(&r);
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        assert!((q.to_rotation_matrix().matrix() - rotation_ned_frd(&r)).norm() < 1e-14);
        assert!(w >= 0.0);
    }
}
