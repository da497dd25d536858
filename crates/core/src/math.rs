//! Saturation functions, `arg(.)` and planar rotations (Sec. I-A and [15, App. D]).

use nalgebra::{Matrix2, Vector2, Vector3};

/// Hyperbolic tangent with a short dependency chain, for the hot path (the wall's regularized
/// Coulomb friction evaluates it on every contact derivative, and the RK4 stages form one
/// dependent chain, so its latency is what a run pays).
///
/// `tanh |x| = -e / (2 + e)` with `e = expm1(-2 |x|)`; `expm1` by Cody-Waite reduction
/// `y = k ln 2 + r`, `|r| <= ln 2 / 2`, the Taylor polynomial of `expm1(r)` to `r^13/13!`
/// (truncation below 0.1 ulp) evaluated by Estrin's scheme, and `expm1(y) = 2^k expm1(r) + (2^k - 1)`
/// (exact scaling; `2^k - 1` is exact). No table, no branch on the argument but `|x| >= 19.5`,
/// where tanh rounds to +-1. Agrees with `libm::tanh` to within 4 ulp, 3 measured (tested); about half its
/// latency (`building_blocks/chain100_*` in the hot_path bench).
#[inline]
pub fn tanh(x: f64) -> f64 {
    const SIGN: u64 = 1 << 63;
    let a = f64::from_bits(x.to_bits() & !SIGN);
    if a.is_nan() {
        return x;
    }
    if a >= 19.5 {
        return f64::from_bits(1f64.to_bits() | (x.to_bits() & SIGN));
    }
    let e = expm1_down_to_minus_39(-2.0 * a);
    let t = -e / (2.0 + e); // >= 0 (but -0.0 at x = 0: the sign comes from x)
    f64::from_bits((t.to_bits() & !SIGN) | (x.to_bits() & SIGN))
}

/// `expm1(y)` for `-39 <= y <= 0` (see [`tanh`]).
#[inline(always)]
fn expm1_down_to_minus_39(y: f64) -> f64 {
    const INV_LN2: f64 = core::f64::consts::LOG2_E;
    // ln 2 = LN2_HI + LN2_LO, LN2_HI with 32 significant bits so that k LN2_HI is exact (musl's split)
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const ROUND: f64 = 6755399441055744.0; // 1.5 * 2^52: adding and subtracting rounds to integer
                                           // 1 / (i + 2)!, i = 0..11
    const C: [f64; 12] = [
        0.5,
        0.16666666666666666,
        0.041666666666666664,
        0.008333333333333333,
        0.001388888888888889,
        0.0001984126984126984,
        2.48015873015873e-05,
        2.7557319223985893e-06,
        2.755731922398589e-07,
        2.505210838544172e-08,
        2.08767569878681e-09,
        1.6059043836821613e-10,
    ];
    let kf = (y * INV_LN2 + ROUND) - ROUND;
    let r = (y - kf * LN2_HI) - kf * LN2_LO;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p01 = C[0] + C[1] * r;
    let p23 = C[2] + C[3] * r;
    let p45 = C[4] + C[5] * r;
    let p67 = C[6] + C[7] * r;
    let p89 = C[8] + C[9] * r;
    let pab = C[10] + C[11] * r;
    let q03 = p01 + p23 * r2;
    let q47 = p45 + p67 * r2;
    let q8b = p89 + pab * r2;
    let q = (q03 + q47 * r4) + q8b * r8;
    let p = r + r2 * q; // expm1(r)
    let scale = f64::from_bits(((1023 + kf as i64) as u64) << 52); // 2^k, -57 <= k <= 0
    scale * p + (scale - 1.0)
}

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

/// Componentwise unit saturation of a 3-vector (the 3-D laws: |kappa|_inf <= sqrt(3) lambda_2).
#[inline]
pub fn sat3(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(sat(v.x), sat(v.y), sat(v.z))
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
    /// lambda_2 \[N\]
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

    /// Evaluate kappa(e, e_dot) componentwise in three components (the 3-D arm and position
    /// laws, `scenario-contract-3d.md`): the same operations as [`NestedSaturation::eval`] in the
    /// same order, so the components that exist in the plane are bit-identical to the planar
    /// ones for the same errors.
    #[inline]
    pub fn eval3(&self, e: Vector3<f64>, e_dot: Vector3<f64>) -> Vector3<f64> {
        let inner = sat3(e * (self.k1 / self.lambda1)) * self.lambda1;
        sat3((e_dot + inner) * (self.k2 / self.lambda2)) * self.lambda2
    }

    /// Bound on |kappa| (Euclidean) of [`NestedSaturation::eval3`]: each of the three
    /// components is at most lambda_2 in magnitude, so `|kappa| <= sqrt(3) lambda_2`, attained
    /// when all three saturate.
    pub fn bound3(&self) -> f64 {
        SQRT_3 * self.lambda2
    }
}

/// sqrt(3) (not in `core::f64::consts` on stable).
pub const SQRT_3: f64 = 1.732_050_807_568_877_2;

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

    fn ulps(a: f64, b: f64) -> u64 {
        let (a, b) = (a.to_bits() as i64, b.to_bits() as i64);
        (a - b).unsigned_abs()
    }

    #[test]
    fn tanh_agrees_with_libm_to_a_few_ulp() {
        // Every scale from subnormal to saturation, both signs, plus a dense sweep of [0, 20].
        let mut worst = (0u64, 0.0f64);
        let mut check = |x: f64| {
            for x in [x, -x] {
                let (got, want) = (tanh(x), libm::tanh(x));
                assert_eq!(got.is_sign_negative(), want.is_sign_negative(), "sign at {x:e}");
                let u = ulps(got, want);
                if u > worst.0 {
                    worst = (u, x);
                }
            }
        };
        let mut x = 1e-310;
        while x < 40.0 {
            check(x);
            x *= 1.0007;
        }
        for i in 0..=200_000 {
            check(20.0 * i as f64 / 200_000.0);
        }
        // libm's own tanh is documented up to 2 ulp off in [0.1, 0.2554] (musl), where the largest
        // difference is found.
        assert!(worst.0 <= 4, "worst {} ulp at {:e}", worst.0, worst.1);
        assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(19.5), 1.0);
        assert_eq!(tanh(-1e300), -1.0);
    }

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
    fn eval3_is_eval_componentwise_bit_for_bit() {
        // the 3-D laws' components that exist in the plane are the planar numbers exactly,
        // whatever the third component does; the third alone is bounded by lambda_2
        let ns = NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.3);
        let mut seed = 0x1234_5678_u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 20.0
        };
        for _ in 0..10_000 {
            let (e, ed) = (Vector3::new(next(), next(), next()), Vector3::new(next(), next(), next()));
            let k3 = ns.eval3(e, ed);
            let k2 = ns.eval(Vector2::new(e.x, e.z), Vector2::new(ed.x, ed.z));
            assert_eq!((k3.x.to_bits(), k3.z.to_bits()), (k2.x.to_bits(), k2.y.to_bits()));
            let ky = ns.eval(Vector2::new(e.y, 0.0), Vector2::new(ed.y, 0.0));
            assert_eq!(k3.y.to_bits(), ky.x.to_bits());
            assert!(k3.norm() <= ns.bound3() * (1.0 + 1e-15));
        }
        let all = ns.eval3(Vector3::new(1e6, -1e6, 1e6), Vector3::new(1e6, -1e6, 1e6));
        assert_relative_eq!(all.norm(), ns.bound3(), epsilon = 1e-12);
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
