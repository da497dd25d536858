//! Saturation functions, `arg(.)` and planar rotations (Sec. I-A and [15, App. D]).

use nalgebra::{Matrix2, Vector2};

/// Unit saturation sigma(s) = max(-1, min(1, s)) of [15, App. D].
#[inline]
pub fn sat(s: f64) -> f64 {
    s.clamp(-1.0, 1.0)
}

/// Componentwise unit saturation of a 2-vector (this is what gives |kappa|_inf <= sqrt(2) lambda_2).
#[inline]
pub fn sat2(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(sat(v.x), sat(v.y))
}

/// Gains of a two-level nested saturation, eqs. (8)-(9) and (17)-(18):
/// `kappa = lambda2 sigma(k2/lambda2 (e_dot + lambda1 sigma(k1/lambda1 e)))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NestedSaturation {
    /// k_1 [1/s]
    pub k1: f64,
    /// k_2 [N s/m] (per unit mass: the law outputs a force)
    pub k2: f64,
    /// lambda_1 [m/s]
    pub lambda1: f64,
    /// lambda_2 [N]
    pub lambda2: f64,
}

impl NestedSaturation {
    /// Scheduled gains of eqs. (9)/(18): `lambda_i = eps^(i-1) lambda_i*`, `k_i = eps k_i*`.
    pub fn scheduled(k1_star: f64, k2_star: f64, lambda1_star: f64, lambda2_star: f64, eps: f64) -> Self {
        Self { k1: eps * k1_star, k2: eps * k2_star, lambda1: lambda1_star, lambda2: eps * lambda2_star }
    }

    /// Evaluate kappa(e, e_dot) componentwise, eq. (8) / (17).
    #[inline]
    pub fn eval(&self, e: Vector2<f64>, e_dot: Vector2<f64>) -> Vector2<f64> {
        let inner = sat2(e * (self.k1 / self.lambda1)) * self.lambda1;
        sat2((e_dot + inner) * (self.k2 / self.lambda2)) * self.lambda2
    }

    /// Bound on |kappa| (Euclidean) implied by the componentwise saturation: sqrt(2) lambda_2.
    pub fn bound(&self) -> f64 {
        core::f64::consts::SQRT_2 * self.lambda2
    }
}

/// arg(v) of Sec. I-A: `-arctan(v_x / v_y)` for v_y > 0, implemented as `atan2(-v_x, v_y)`,
/// which is identical there and continuous beyond (see docs/paper-notes.md).
#[inline]
pub fn arg(v: Vector2<f64>) -> f64 {
    libm::atan2(-v.x, v.y)
}

/// Planar rotation R(theta) in SO(2).
#[inline]
pub fn rot(theta: f64) -> Matrix2<f64> {
    let (s, c) = libm::sincos(theta);
    Matrix2::new(c, -s, s, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn arg_matches_paper_definition_and_rotation_identity() {
        for &(vx, vy) in &[(0.3, 2.0), (-1.0, 0.5), (2.0, 1e-3)] {
            let v = Vector2::new(vx, vy);
            assert_relative_eq!(arg(v), -libm::atan(vx / vy), epsilon = 1e-14);
            // v = |v| [-sin a, cos a]
            let a = arg(v);
            assert_relative_eq!(v, Vector2::new(-a.sin(), a.cos()) * v.norm(), epsilon = 1e-12);
            // arg(R(t) v) = arg(v) + t (for small t, staying in v_y > 0)
            let t = 0.1;
            assert_relative_eq!(arg(rot(t) * v), a + t, epsilon = 1e-12);
        }
    }

    #[test]
    fn nested_saturation_is_bounded_and_linear_near_zero() {
        let ns = NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.2);
        let big = ns.eval(Vector2::new(1e6, -1e6), Vector2::new(1e6, -1e6));
        assert!(big.norm() <= ns.bound() + 1e-12);
        let e = Vector2::new(1e-4, -2e-4);
        let ed = Vector2::new(1e-4, 3e-4);
        let lin = (ed + e * ns.k1) * ns.k2;
        assert_relative_eq!(ns.eval(e, ed), lin, epsilon = 1e-12);
    }
}
