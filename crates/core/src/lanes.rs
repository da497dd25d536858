//! `L` values side by side: the structure-of-arrays scalar of the batched plant
//! ([`crate::full_model_lanes`]), which advances `L` independent trajectories at once.
//!
//! [`F64s`] is `[f64; L]` with elementwise arithmetic written as plain loops over the lanes, and
//! [`Mask`] a lane-wise condition with `select`. Nothing here names an instruction set: LLVM turns
//! the loops into vector instructions of whatever the enclosing function is compiled for (SSE2 on
//! any x86_64, AVX2 in a `#[target_feature(enable = "avx2")]` function that inlines these, NEON on
//! aarch64; plain scalar code on wasm32), so the same source is the portable fallback and the wide
//! path, and runtime dispatch is the caller's (`aeroarm_sim::batch`).
//!
//! **Exactness.** Every operation is the IEEE operation of the scalar code on each lane (Rust never
//! contracts `a * b + c` into an FMA, whatever the target features), and the functions here
//! ([`sincos`], [`tanh`]) are the scalar functions' operations in the same order, with their
//! branches as masks, so a lane computes bit for bit what the scalar path computes for its
//! trajectory. Where a lane leaves the branch-free range (an angle beyond pi/4 in [`sincos`]) the
//! lane calls the scalar function itself.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// `L` lanes of `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct F64s<const L: usize>(pub [f64; L]);

/// A lane-wise condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct Mask<const L: usize>(pub [bool; L]);

impl<const L: usize> F64s<L> {
    /// Every lane `v`.
    #[inline(always)]
    pub const fn splat(v: f64) -> Self {
        Self([v; L])
    }

    /// `f` of each lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut o = self.0;
        for v in o.iter_mut() {
            *v = f(*v);
        }
        Self(o)
    }

    /// `f` of each pair of lanes.
    #[inline(always)]
    pub fn zip(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut o = self.0;
        for i in 0..L {
            o[i] = f(self.0[i], b.0[i]);
        }
        Self(o)
    }

    /// `f64::min` per lane (the scalar code's `a.min(b)`, NaN rules included).
    #[inline(always)]
    pub fn min(self, b: Self) -> Self {
        self.zip(b, f64::min)
    }

    /// `f64::max` per lane.
    #[inline(always)]
    pub fn max(self, b: Self) -> Self {
        self.zip(b, f64::max)
    }

    /// `|x|` per lane (the sign bit cleared).
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// `self > b` per lane (false for NaN).
    #[inline(always)]
    pub fn gt(self, b: Self) -> Mask<L> {
        let mut m = [false; L];
        for i in 0..L {
            m[i] = self.0[i] > b.0[i];
        }
        Mask(m)
    }

    /// `self >= b` per lane.
    #[inline(always)]
    pub fn ge(self, b: Self) -> Mask<L> {
        let mut m = [false; L];
        for i in 0..L {
            m[i] = self.0[i] >= b.0[i];
        }
        Mask(m)
    }

    /// Lanes that are finite.
    #[inline(always)]
    pub fn is_finite(self) -> Mask<L> {
        let mut m = [false; L];
        for i in 0..L {
            m[i] = self.0[i].is_finite();
        }
        Mask(m)
    }
}

impl<const L: usize> Mask<L> {
    /// Every lane `v`.
    #[inline(always)]
    pub const fn splat(v: bool) -> Self {
        Self([v; L])
    }

    /// `a` where set, else `b`.
    #[inline(always)]
    pub fn select(self, a: F64s<L>, b: F64s<L>) -> F64s<L> {
        let mut o = b.0;
        for i in 0..L {
            if self.0[i] {
                o[i] = a.0[i];
            }
        }
        F64s(o)
    }

    /// Lane-wise and.
    #[inline(always)]
    pub fn and(self, b: Self) -> Self {
        let mut o = self.0;
        for i in 0..L {
            o[i] &= b.0[i];
        }
        Self(o)
    }

    /// Lane-wise or.
    #[inline(always)]
    pub fn or(self, b: Self) -> Self {
        let mut o = self.0;
        for i in 0..L {
            o[i] |= b.0[i];
        }
        Self(o)
    }

    /// Lane-wise not.
    #[inline(always)]
    pub fn not(self) -> Self {
        let mut o = self.0;
        for v in o.iter_mut() {
            *v = !*v;
        }
        Self(o)
    }

    /// Whether every lane is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        let mut a = true;
        for v in self.0 {
            a &= v;
        }
        a
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> $tr for F64s<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: Self) -> Self {
                let mut o = self.0;
                for i in 0..L {
                    o[i] = self.0[i] $op b.0[i];
                }
                Self(o)
            }
        }
        impl<const L: usize> $tr<f64> for F64s<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: f64) -> Self {
                let mut o = self.0;
                for i in 0..L {
                    o[i] = self.0[i] $op b;
                }
                Self(o)
            }
        }
        impl<const L: usize> $tr<F64s<L>> for f64 {
            type Output = F64s<L>;
            #[inline(always)]
            fn $f(self, b: F64s<L>) -> F64s<L> {
                let mut o = b.0;
                for i in 0..L {
                    o[i] = self $op b.0[i];
                }
                F64s(o)
            }
        }
    };
}

binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

impl<const L: usize> Neg for F64s<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|v| -v)
    }
}

/// `libm::sincos` per lane, bit for bit.
///
/// libm's `sincos` (FreeBSD's) evaluates its two kernels directly for `2^-27 sqrt 2 <= |x| <=
/// pi/4` (high word `0x3e46a09e..=0x3fe921fb`) and returns `(x, 1)` below; both are written here
/// with the same operations (no branch but a lane mask). A lane beyond pi/4 (an attitude that
/// needs argument reduction, rare for the UAV) makes the whole call take `libm::sincos` lane by
/// lane: the result is the same, only slower.
#[inline(always)]
pub fn sincos<const L: usize>(x: F64s<L>) -> (F64s<L>, F64s<L>) {
    let mut tiny = [false; L];
    let mut direct = true;
    for i in 0..L {
        let ix = ((x.0[i].to_bits() >> 32) as u32) & 0x7fff_ffff;
        tiny[i] = ix < 0x3e46_a09e;
        direct &= ix <= 0x3fe9_21fb;
    }
    if !direct {
        return sincos_per_lane(x);
    }
    let tiny = Mask(tiny);
    let s = k_sin(x);
    let c = k_cos(x, F64s::splat(0.0));
    (tiny.select(x, s), tiny.select(F64s::splat(1.0), c))
}

#[cold]
#[inline(never)]
fn sincos_per_lane<const L: usize>(x: F64s<L>) -> (F64s<L>, F64s<L>) {
    let (mut s, mut c) = ([0.0; L], [0.0; L]);
    for i in 0..L {
        (s[i], c[i]) = libm::sincos(x.0[i]);
    }
    (F64s(s), F64s(c))
}

/// libm's `__sin(x, 0, 0)`.
#[inline(always)]
fn k_sin<const L: usize>(x: F64s<L>) -> F64s<L> {
    const S1: f64 = -1.66666666666666324348e-01;
    const S2: f64 = 8.33333333332248946124e-03;
    const S3: f64 = -1.98412698298579493134e-04;
    const S4: f64 = 2.75573137070700676789e-06;
    const S5: f64 = -2.50507602534068634195e-08;
    const S6: f64 = 1.58969099521155010221e-10;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x + v * (S1 + z * r)
}

/// libm's `__cos(x, y)`.
#[inline(always)]
fn k_cos<const L: usize>(x: F64s<L>, y: F64s<L>) -> F64s<L> {
    const C1: f64 = 4.16666666666666019037e-02;
    const C2: f64 = -1.38888888888741095749e-03;
    const C3: f64 = 2.48015872894767294178e-05;
    const C4: f64 = -2.75573143513906633035e-07;
    const C5: f64 = 2.08757232129817482790e-09;
    const C6: f64 = -1.13596475577881948265e-11;
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// [`crate::math::tanh`] per lane, bit for bit (its two branches, NaN and `|x| >= 19.5`, as masks).
#[inline(always)]
pub fn tanh<const L: usize>(x: F64s<L>) -> F64s<L> {
    const SIGN: u64 = 1 << 63;
    let mut a = x.0;
    for v in a.iter_mut() {
        *v = f64::from_bits(v.to_bits() & !SIGN);
    }
    let a = F64s(a);
    let e = expm1_down_to_minus_39(-2.0 * a);
    let t = -e / (2.0 + e);
    let mut o = [0.0; L];
    for i in 0..L {
        let xb = x.0[i].to_bits();
        o[i] = if a.0[i].is_nan() {
            x.0[i]
        } else if a.0[i] >= 19.5 {
            f64::from_bits(1f64.to_bits() | (xb & SIGN))
        } else {
            f64::from_bits((t.0[i].to_bits() & !SIGN) | (xb & SIGN))
        };
    }
    F64s(o)
}

/// `crate::math`'s `expm1(y)` for `-39 <= y <= 0`, per lane (the same constants and operations).
#[inline(always)]
fn expm1_down_to_minus_39<const L: usize>(y: F64s<L>) -> F64s<L> {
    const INV_LN2: f64 = core::f64::consts::LOG2_E;
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const ROUND: f64 = 6755399441055744.0;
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
    let p = r + r2 * q;
    // 2^k from the integer k = kf (exact: |k| <= 57)
    let scale = kf.map(|k| f64::from_bits(((1023 + k as i64) as u64) << 52));
    scale * p + (scale - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lanes(v: &[f64]) -> impl Iterator<Item = F64s<4>> + '_ {
        v.chunks(4).map(|c| {
            let mut a = [0.0; 4];
            a[..c.len()].copy_from_slice(c);
            F64s(a)
        })
    }

    /// A deterministic spread of arguments: special values, the kernel range's ends and a
    /// pseudo-random sweep over several scales (both sides of pi/4, of the tiny threshold and of
    /// tanh's 19.5).
    fn samples() -> [f64; 4096] {
        let mut v = [0.0; 4096];
        let special = [
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            f64::MIN_POSITIVE,
            1e-9,
            2.1e-8,
            -2.1e-8,
            0.785,
            -0.785,
            core::f64::consts::FRAC_PI_4,
            0.7853981633974484,
            1.0,
            3.0,
            -20.0,
            19.5,
            -19.5,
            19.499999,
            40.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e300,
            -1e-5,
        ];
        v[..special.len()].copy_from_slice(&special);
        let mut z: u64 = 0x9e37_79b9_7f4a_7c15;
        for item in v.iter_mut().skip(special.len()) {
            z = z.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            let scale = [1e-9, 1e-3, 0.1, 0.8, 4.0, 25.0][(z >> 5) as usize % 6];
            *item = (2.0 * u - 1.0) * scale;
        }
        v
    }

    #[test]
    fn sincos_is_libm_bit_for_bit() {
        let s = samples();
        for x in lanes(&s) {
            let (sv, cv) = sincos(x);
            for i in 0..4 {
                let (ss, cs) = libm::sincos(x.0[i]);
                assert_eq!(sv.0[i].to_bits(), ss.to_bits(), "sin({:e})", x.0[i]);
                assert_eq!(cv.0[i].to_bits(), cs.to_bits(), "cos({:e})", x.0[i]);
            }
        }
        // all four lanes in the kernel range (the vector path), mixed with tiny ones
        for x in [F64s([0.1, -0.7, 0.0, 1e-12]), F64s([0.785, -0.3, 0.2, 0.05])] {
            let (sv, cv) = sincos(x);
            for i in 0..4 {
                let (ss, cs) = libm::sincos(x.0[i]);
                assert_eq!((sv.0[i].to_bits(), cv.0[i].to_bits()), (ss.to_bits(), cs.to_bits()));
            }
        }
    }

    #[test]
    fn tanh_is_the_scalar_tanh_bit_for_bit() {
        let s = samples();
        for x in lanes(&s) {
            let t = tanh(x);
            for i in 0..4 {
                assert_eq!(t.0[i].to_bits(), crate::math::tanh(x.0[i]).to_bits(), "tanh({:e})", x.0[i]);
            }
        }
    }
}
