//! Direct and differential kinematics, Sec. II-A.
//!
//! With `a = d_m - h`, `b = r + d_e`, body axes `t = [C, S]` (i_b) and `n = [-S, C]` (j_b):
//! - `p_m^i = [x, y] + r t + a n`  (O_m, the first link / base of the second joint)
//! - `p_e^i = [x, y] + b t + a n`  (O_e, the end effector)
//!
//! (The extracted text prints p_m^b as `[r, d_m h]`; the minus is lost: it is `[r, d_m - h]`.)

use crate::lanes::Real;
use crate::planar::{idx, Coords};
use nalgebra::{Matrix2x5, Matrix3x5, Vector2};

/// Trigonometric and lever-arm terms shared by every kinematic quantity at one configuration.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// sin(theta)
    pub s: f64,
    /// cos(theta)
    pub c: f64,
    /// a = d_m - h \[m\]
    pub a: f64,
    /// b = r + d_e \[m\]
    pub b: f64,
    /// r \[m\]
    pub r: f64,
}

impl Frame {
    /// Evaluate at configuration `q` with arm geometry `r`, `h`.
    #[inline]
    pub fn new(q: &Coords, r: f64, h: f64) -> Self {
        let (s, c) = libm::sincos(q[idx::THETA]);
        Self { s, c, a: q[idx::D_M] - h, b: r + q[idx::D_E], r }
    }
    /// Body x axis i_b in the inertial frame, `[C, S]`.
    #[inline]
    pub fn t(&self) -> Vector2<f64> {
        Vector2::new(self.c, self.s)
    }
    /// Body y axis j_b in the inertial frame, `[-S, C]`.
    #[inline]
    pub fn n(&self) -> Vector2<f64> {
        Vector2::new(-self.s, self.c)
    }
}

/// Inertial position of O_m, p_m^i \[m\].
pub fn p_m(q: &Coords, r: f64, h: f64) -> Vector2<f64> {
    let f = Frame::new(q, r, h);
    Vector2::new(q[0], q[1]) + f.t() * f.r + f.n() * f.a
}

/// Inertial position of the end effector O_e, p_e^i \[m\].
pub fn p_e(q: &Coords, r: f64, h: f64) -> Vector2<f64> {
    let f = Frame::new(q, r, h);
    Vector2::new(q[0], q[1]) + f.t() * f.b + f.n() * f.a
}

/// Jacobian J(q) of `[p_e^i; theta]` with respect to q, eq. (2).
pub fn jacobian(q: &Coords, r: f64, h: f64) -> Matrix3x5<f64> {
    let f = Frame::new(q, r, h);
    let je = point_jacobian(&f, f.b, true);
    let mut j = Matrix3x5::zeros();
    j.fixed_rows_mut::<2>(0).copy_from(&je);
    j[(2, idx::THETA)] = 1.0;
    j
}

/// Jacobian of a point `[x, y] + l t + a n` carried by the arm: `l = b` for the end effector
/// (moves with d_e), `l = r` for O_m (does not). Columns: x, y, theta, d_m, d_e.
#[inline]
pub fn point_jacobian(f: &Frame, l: f64, moves_with_d_e: bool) -> Matrix2x5<f64> {
    let (s, c) = (f.s, f.c);
    // d/dtheta (l t + a n) = l n - a t
    let jt = Vector2::new(-s * l - c * f.a, c * l - s * f.a);
    let (ex, ey) = if moves_with_d_e { (c, s) } else { (0.0, 0.0) };
    Matrix2x5::new(1.0, 0.0, jt.x, -s, ex, 0.0, 1.0, jt.y, c, ey)
}

/// Velocity-product acceleration `J_dot(q, q_dot) q_dot` of a point `[x, y] + l t + a n`:
/// `-theta_dot^2 (l t + a n) + 2 theta_dot (l_dot n - a_dot t)`, with `l_dot = d_e_dot` for the
/// end effector and 0 for O_m. This is the point's acceleration when `q_ddot = 0`.
#[inline]
pub fn point_bias_acceleration(f: &Frame, l: f64, l_dot: f64, a_dot: f64, theta_dot: f64) -> Vector2<f64> {
    let rho = f.t() * l + f.n() * f.a;
    -rho * (theta_dot * theta_dot) + (f.n() * l_dot - f.t() * a_dot) * (2.0 * theta_dot)
}

/// Penetration-side kinematics of the end effector: `(x_e, y_e, x_e_dot)`, with
/// `x_e = x + C b - S a`, `y_e = y + S b + C a` and `x_e_dot` the first row of J(q) times q_dot,
/// eq. (2). Evaluated on every contact-force and guard evaluation, so written out by hand.
#[inline]
pub fn effector_x_and_rate(q: &Coords, q_dot: &Coords, r: f64, h: f64) -> (f64, f64, f64) {
    let (s, c) = libm::sincos(q[idx::THETA]);
    let a = q[idx::D_M] - h;
    let b = r + q[idx::D_E];
    let xe = q[idx::X] + (c * b - s * a);
    let ye = q[idx::Y] + (s * b + c * a);
    let xe_dot = q_dot[idx::X] + (-s * b - c * a) * q_dot[idx::THETA] - s * q_dot[idx::D_M] + c * q_dot[idx::D_E];
    (xe, ye, xe_dot)
}

/// [`effector_x_and_velocity`] with `(sin theta, cos theta)` given: the plant's derivative
/// computes them once for the contact kinematics and the dynamics. The same expressions, hence
/// the same bits, as [`effector_x_and_rate`] and [`effector_x_and_velocity`].
#[inline(always)]
pub fn effector_x_and_velocity_sc(s: f64, c: f64, q: &Coords, q_dot: &Coords, r: f64, h: f64) -> (f64, f64, f64) {
    effector_x_and_velocity_of(s, c, &(*q).into(), &(*q_dot).into(), r, h)
}

/// [`effector_x_and_velocity_sc`] over a scalar `V` (`f64` or lanes, [`crate::lanes::Real`]):
/// `(x_e, x_e_dot, y_e_dot)` from `(sin theta, cos theta)`, `q`, `q_dot`, `r`, `h` (eq. 2). The
/// one source of the contact kinematics for the scalar and the batched plant.
#[inline(always)]
pub fn effector_x_and_velocity_of<V: Real>(s: V, c: V, q: &[V; 5], q_dot: &[V; 5], r: V, h: V) -> (V, V, V) {
    let a = q[idx::D_M] - h;
    let b = r + q[idx::D_E];
    let xe = q[idx::X] + (c * b - s * a);
    let xe_dot = q_dot[idx::X] + (-s * b - c * a) * q_dot[idx::THETA] - s * q_dot[idx::D_M] + c * q_dot[idx::D_E];
    let ye_dot = q_dot[idx::Y] + (c * b - s * a) * q_dot[idx::THETA] + c * q_dot[idx::D_M] + s * q_dot[idx::D_E];
    (xe, xe_dot, ye_dot)
}

/// [`effector_x_and_rate`] plus the end effector's inertial y velocity (the sliding velocity
/// along a vertical wall): `(x_e, x_e_dot, y_e_dot)`, one `sincos`; `x_e`, `x_e_dot` are the same
/// expressions, hence the same bits, as [`effector_x_and_rate`]'s.
#[inline]
pub fn effector_x_and_velocity(q: &Coords, q_dot: &Coords, r: f64, h: f64) -> (f64, f64, f64) {
    let (s, c) = libm::sincos(q[idx::THETA]);
    effector_x_and_velocity_sc(s, c, q, q_dot, r, h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample_qs() -> [Coords; 4] {
        [
            Coords::new(0.0, 1.0, 0.0, 0.0, 0.05),
            Coords::new(0.3, -0.2, 0.7, -0.1, 0.2),
            Coords::new(-1.0, 2.0, -2.5, 0.3, -0.05),
            Coords::new(0.1, 0.1, 3.0, 0.05, 0.4),
        ]
    }

    #[test]
    fn positions_match_the_paper_formulas() {
        let (r, h) = (0.15, 0.03);
        for q in sample_qs() {
            let (s, c) = (q[2].sin(), q[2].cos());
            let pm = Vector2::new(c * r - s * (q[3] - h) + q[0], s * r + c * (q[3] - h) + q[1]);
            assert_relative_eq!(p_m(&q, r, h), pm, epsilon = 1e-14);
            assert_relative_eq!(p_e(&q, r, h), pm + Vector2::new(c * q[4], s * q[4]), epsilon = 1e-14);
        }
    }

    #[test]
    fn jacobian_matches_finite_differences_of_pe_and_theta() {
        let (r, h) = (0.15, 0.03);
        let eps = 1e-6;
        for q in sample_qs() {
            let j = jacobian(&q, r, h);
            for k in 0..5 {
                let mut qp = q;
                let mut qm = q;
                qp[k] += eps;
                qm[k] -= eps;
                let dp = (p_e(&qp, r, h) - p_e(&qm, r, h)) / (2.0 * eps);
                let dth = (qp[2] - qm[2]) / (2.0 * eps);
                assert_relative_eq!(j[(0, k)], dp.x, epsilon = 1e-8);
                assert_relative_eq!(j[(1, k)], dp.y, epsilon = 1e-8);
                assert_relative_eq!(j[(2, k)], dth, epsilon = 1e-8);
            }
            // and against the printed eq. (2), entry by entry
            let (s, c) = (q[2].sin(), q[2].cos());
            assert_relative_eq!(j[(0, 2)], -s * (q[4] + r) - c * (q[3] - h), epsilon = 1e-14);
            assert_relative_eq!(j[(1, 2)], c * (q[4] + r) - s * (q[3] - h), epsilon = 1e-14);
        }
    }

    #[test]
    fn effector_x_and_rate_matches_position_and_jacobian() {
        let (r, h) = (0.15, 0.03);
        let qd = Coords::new(0.4, -0.3, 1.3, 0.2, -0.7);
        for q in sample_qs() {
            let (xe, ye, xe_dot) = effector_x_and_rate(&q, &qd, r, h);
            let pe = p_e(&q, r, h);
            assert_relative_eq!(xe, pe.x, epsilon = 1e-14);
            assert_relative_eq!(ye, pe.y, epsilon = 1e-14);
            assert_relative_eq!(xe_dot, (jacobian(&q, r, h) * qd)[0], epsilon = 1e-14);
            let (xe2, xe_dot2, ye_dot) = effector_x_and_velocity(&q, &qd, r, h);
            assert_eq!((xe2, xe_dot2), (xe, xe_dot));
            assert_relative_eq!(ye_dot, (jacobian(&q, r, h) * qd)[1], epsilon = 1e-14);
        }
    }

    #[test]
    fn bias_acceleration_matches_second_difference_along_a_line() {
        // p(q + t q_dot) has second derivative J_dot q_dot at t = 0 when q_ddot = 0.
        let (r, h) = (0.15, 0.03);
        let qd = Coords::new(0.4, -0.3, 1.3, 0.2, -0.7);
        let dt = 1e-4;
        for q in sample_qs() {
            let f = Frame::new(&q, r, h);
            let want = point_bias_acceleration(&f, f.b, qd[4], qd[3], qd[2]);
            let got = (p_e(&(q + qd * dt), r, h) - p_e(&q, r, h) * 2.0 + p_e(&(q - qd * dt), r, h)) / (dt * dt);
            assert_relative_eq!(want, got, epsilon = 1e-5);
            let want_m = point_bias_acceleration(&f, r, 0.0, qd[3], qd[2]);
            let got_m = (p_m(&(q + qd * dt), r, h) - p_m(&q, r, h) * 2.0 + p_m(&(q - qd * dt), r, h)) / (dt * dt);
            assert_relative_eq!(want_m, got_m, epsilon = 1e-5);
        }
    }
}
