//! The scalar trait of the model's formulas ([`Real`], implemented by `f64` and by `L` values side
//! by side), and [`F64s`], the structure-of-arrays scalar of the batched plants
//! ([`crate::planar::lanes`], [`crate::spatial::lanes`]), which advance `L` independent
//! trajectories at once.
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

#![allow(clippy::needless_range_loop)] // lanes are indexed in lockstep across arrays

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

/// The scalar of the model's formulas: `f64` (the scalar path) or `L` lanes of `f64` (the batched
/// plants), as rapier's `SimdRealField` (simba) or Drake's templated scalar `T`. The plant's
/// formulas (`full_model::body_frame_solve_of`, `kinematics::effector_x_and_velocity_of`,
/// `contact::friction_of`, the 3-D model's structured solve) are written once over it, so a lane
/// performs the scalar operations of its trajectory by construction, not by a second copy.
///
/// Every arithmetic operation is the IEEE operation per lane; `sqrt` is correctly rounded (IEEE),
/// `sincos` is libm's and `tanh` [`crate::math::tanh`], bit for bit ([`sincos`], [`tanh`]). `min`
/// and `max` may differ from `f64::min`/`max` where an argument is NaN in a register type (a NaN
/// state is redone on the scalar path anyway); nothing else may differ from the scalar operation.
/// A branch of the scalar code is a [`Real::Mask`] and a [`Real::select`]; `f64`'s mask is a
/// `bool`, so the scalar path keeps its branches.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// The lane-wise condition (`bool` for `f64`).
    type Mask: RealMask;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Lane-wise minimum (see the trait docs for NaN).
    fn min(self, b: Self) -> Self;
    /// Lane-wise maximum (see the trait docs for NaN).
    fn max(self, b: Self) -> Self;
    /// `|x|`: the sign bit cleared.
    fn abs(self) -> Self;
    /// The magnitude of `self` with the sign bit of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// The square root (IEEE, correctly rounded).
    fn sqrt(self) -> Self;
    /// `self > b` (false for NaN).
    fn gt(self, b: Self) -> Self::Mask;
    /// `self >= b` (false for NaN).
    fn ge(self, b: Self) -> Self::Mask;
    /// `self == b` (false for NaN).
    fn eq(self, b: Self) -> Self::Mask;
    /// Lanes that are NaN.
    fn is_nan(self) -> Self::Mask;
    /// Lanes that are finite.
    fn is_finite(self) -> Self::Mask;
    /// `a` where `m` is set, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `(sin x, cos x)`: libm's `sincos`, bit for bit.
    fn sincos(self) -> (Self, Self);
    /// [`crate::math::tanh`], bit for bit.
    fn tanh(self) -> Self;
}

/// The lane-wise condition of a [`Real`].
pub trait RealMask: Copy {
    /// Every lane `v`.
    fn splat(v: bool) -> Self;
    /// Lane-wise and.
    fn and(self, b: Self) -> Self;
    /// Lane-wise or.
    fn or(self, b: Self) -> Self;
    /// Lane-wise not.
    fn not(self) -> Self;
    /// Whether any lane is set (a branch the lanes take together when one of them needs it).
    fn any(self) -> bool;
    /// Whether every lane is set.
    fn all(self) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        f64::min(self, b)
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        f64::max(self, b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, b: Self) -> bool {
        self > b
    }
    #[inline(always)]
    fn ge(self, b: Self) -> bool {
        self >= b
    }
    #[inline(always)]
    fn eq(self, b: Self) -> bool {
        self == b
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        crate::math::tanh(self)
    }
}

impl RealMask for bool {
    #[inline(always)]
    fn splat(v: bool) -> Self {
        v
    }
    #[inline(always)]
    fn and(self, b: Self) -> Self {
        self & b
    }
    #[inline(always)]
    fn or(self, b: Self) -> Self {
        self | b
    }
    #[inline(always)]
    fn not(self) -> Self {
        !self
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
}

/// A vector of `L` f64 lanes: a [`Real`] whose lanes can be loaded and stored. [`F64s`] is the
/// portable implementation (plain loops over an array); `aeroarm_sim::batch` adds SSE2 and AVX2
/// registers through `core::arch`.
pub trait Vf64<const L: usize>: Real<Mask: VMask<L>> {
    /// From an array, lane `i` = `a[i]`.
    fn from_array(a: [f64; L]) -> Self;
    /// To an array.
    fn to_array(self) -> [f64; L];
    /// `2^k` of integer-valued lanes `k` in `-1022..=0` (only those lanes are used).
    fn pow2i(self) -> Self;
    /// libm's `sincos` range test: `None` when a lane's high word (sign cleared) is above
    /// `0x3fe921fb` (|x| beyond pi/4, or not finite), else `Some` of the lanes below `0x3e46a09e`
    /// (|x| < 2^-27 sqrt 2).
    fn sincos_kernel_range(self) -> Option<Self::Mask>;
}

/// The lane-wise condition of a [`Vf64`].
pub trait VMask<const L: usize>: RealMask {
    /// From an array.
    fn from_array(a: [bool; L]) -> Self;
    /// To an array.
    fn to_array(self) -> [bool; L];
}

impl<const L: usize> Real for F64s<L> {
    type Mask = Mask<L>;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64s([v; L])
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        F64s::min(self, b)
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        F64s::max(self, b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F64s::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        self.zip(sign, |m, s| f64::from_bits((m.to_bits() & !SIGN) | (s.to_bits() & SIGN)))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(libm::sqrt)
    }
    #[inline(always)]
    fn gt(self, b: Self) -> Mask<L> {
        F64s::gt(self, b)
    }
    #[inline(always)]
    fn ge(self, b: Self) -> Mask<L> {
        F64s::ge(self, b)
    }
    #[inline(always)]
    fn eq(self, b: Self) -> Mask<L> {
        Mask(core::array::from_fn(|i| self.0[i] == b.0[i]))
    }
    #[inline(always)]
    fn is_nan(self) -> Mask<L> {
        Mask(core::array::from_fn(|i| self.0[i].is_nan()))
    }
    #[inline(always)]
    fn is_finite(self) -> Mask<L> {
        F64s::is_finite(self)
    }
    #[inline(always)]
    fn select(m: Mask<L>, a: Self, b: Self) -> Self {
        m.select(a, b)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        sincos::<Self, L>(self)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        tanh::<Self, L>(self)
    }
}

impl<const L: usize> Vf64<L> for F64s<L> {
    #[inline(always)]
    fn from_array(a: [f64; L]) -> Self {
        F64s(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; L] {
        self.0
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        self.map(|k| f64::from_bits(((1023 + k as i64) as u64) << 52))
    }
    #[inline(always)]
    fn sincos_kernel_range(self) -> Option<Mask<L>> {
        let mut tiny = [false; L];
        let mut direct = true;
        for i in 0..L {
            let ix = ((self.0[i].to_bits() >> 32) as u32) & 0x7fff_ffff;
            tiny[i] = ix < 0x3e46_a09e;
            direct &= ix <= 0x3fe9_21fb;
        }
        direct.then_some(Mask(tiny))
    }
}

impl<const L: usize> RealMask for Mask<L> {
    #[inline(always)]
    fn splat(v: bool) -> Self {
        Mask([v; L])
    }
    #[inline(always)]
    fn and(self, b: Self) -> Self {
        let mut o = self.0;
        for (v, w) in o.iter_mut().zip(b.0) {
            *v &= w;
        }
        Mask(o)
    }
    #[inline(always)]
    fn or(self, b: Self) -> Self {
        let mut o = self.0;
        for (v, w) in o.iter_mut().zip(b.0) {
            *v |= w;
        }
        Mask(o)
    }
    #[inline(always)]
    fn not(self) -> Self {
        Mask(self.0.map(|v| !v))
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().any(|&b| b)
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0.iter().all(|&b| b)
    }
}

impl<const L: usize> VMask<L> for Mask<L> {
    #[inline(always)]
    fn from_array(a: [bool; L]) -> Self {
        Mask(a)
    }
    #[inline(always)]
    fn to_array(self) -> [bool; L] {
        self.0
    }
}

/// A batched plant: what one RK4 step of `L` trajectories of an `N`-entry state needs, the
/// derivative and the contact guard of every lane (`aeroarm_sim::batch` writes the step once over
/// it). Implementations: the planar [`crate::planar::lanes::PlantLanes`] (`N = 10`) and the 3-D
/// [`crate::spatial::lanes::PlantLanes3`] (`N = 19`).
pub trait LanePlant<const L: usize, const N: usize> {
    /// The inputs, loads and contact modes held over a step, one lane each.
    type Held: Copy;
    /// [`LanePlant::Held`] as lane vectors of type `V`.
    type HeldV<V: Vf64<L>>: Copy;
    /// Load the held inputs into lane vectors.
    fn load<V: Vf64<L>>(held: &Self::Held) -> Self::HeldV<V>;
    /// The contact modes.
    fn in_contact<V: Vf64<L>>(held: &Self::HeldV<V>) -> V::Mask;
    /// The state derivative of every lane.
    fn derivative<V: Vf64<L>>(&self, x: &[V; N], held: &Self::HeldV<V>) -> [V; N];
    /// The contact guard of every lane (positive while the lane's mode is right).
    fn guard<V: Vf64<L>>(&self, x: &[V; N], in_contact: V::Mask) -> V;
}

const SIGN: u64 = 1 << 63;

/// `libm::sincos` per lane, bit for bit.
///
/// libm's `sincos` (FreeBSD's) evaluates its two kernels directly for `2^-27 sqrt 2 <= |x| <=
/// pi/4` (high word `0x3e46a09e..=0x3fe921fb`) and returns `(x, 1)` below; both are written here
/// with the same operations (no branch but a lane mask). A lane beyond pi/4 (an attitude that
/// needs argument reduction, rare for the UAV) makes the whole call take `libm::sincos` lane by
/// lane: the result is the same, only slower.
#[inline(always)]
pub fn sincos<V: Vf64<L>, const L: usize>(x: V) -> (V, V) {
    let Some(tiny) = x.sincos_kernel_range() else {
        return sincos_per_lane(x);
    };
    let s = k_sin(x);
    let c = k_cos(x, V::splat(0.0));
    (V::select(tiny, x, s), V::select(tiny, V::splat(1.0), c))
}

#[cold]
#[inline(never)]
fn sincos_per_lane<V: Vf64<L>, const L: usize>(x: V) -> (V, V) {
    let x = x.to_array();
    let (mut s, mut c) = ([0.0; L], [0.0; L]);
    for i in 0..L {
        (s[i], c[i]) = libm::sincos(x[i]);
    }
    (V::from_array(s), V::from_array(c))
}

/// libm's `__sin(x, 0, 0)` (its constants as libm writes them).
#[inline(always)]
#[allow(clippy::excessive_precision)]
fn k_sin<V: Vf64<L>, const L: usize>(x: V) -> V {
    let k = V::splat;
    let (s1, s2, s3) = (k(-1.66666666666666324348e-01), k(8.33333333332248946124e-03), k(-1.98412698298579493134e-04));
    let (s4, s5, s6) = (k(2.75573137070700676789e-06), k(-2.50507602534068634195e-08), k(1.58969099521155010221e-10));
    let z = x * x;
    let w = z * z;
    let r = s2 + z * (s3 + z * s4) + z * w * (s5 + z * s6);
    let v = z * x;
    x + v * (s1 + z * r)
}

/// libm's `__cos(x, y)` (its constants as libm writes them).
#[inline(always)]
#[allow(clippy::excessive_precision)]
fn k_cos<V: Vf64<L>, const L: usize>(x: V, y: V) -> V {
    let k = V::splat;
    let (c1, c2, c3) = (k(4.16666666666666019037e-02), k(-1.38888888888741095749e-03), k(2.48015872894767294178e-05));
    let (c4, c5, c6) = (k(-2.75573143513906633035e-07), k(2.08757232129817482790e-09), k(-1.13596475577881948265e-11));
    let z = x * x;
    let w = z * z;
    let r = z * (c1 + z * (c2 + z * c3)) + w * w * (c4 + z * (c5 + z * c6));
    let hz = k(0.5) * z;
    let one = k(1.0);
    let w = one - hz;
    w + (((one - w) - hz) + (z * r - x * y))
}

/// [`crate::math::tanh`] per lane, bit for bit (its two branches, NaN and `|x| >= 19.5`, as masks).
#[inline(always)]
pub fn tanh<V: Vf64<L>, const L: usize>(x: V) -> V {
    let a = x.abs();
    let e = expm1_down_to_minus_39(V::splat(-2.0) * a);
    let t = -e / (V::splat(2.0) + e);
    let big = V::splat(1.0).copysign(x);
    let small = t.copysign(x);
    V::select(a.is_nan(), x, V::select(a.ge(V::splat(19.5)), big, small))
}

/// `crate::math`'s `expm1(y)` for `-39 <= y <= 0`, per lane (the same constants and operations).
#[inline(always)]
fn expm1_down_to_minus_39<V: Vf64<L>, const L: usize>(y: V) -> V {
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
    let k = V::splat;
    let c = |i: usize| V::splat(C[i]);
    let kf = (y * k(INV_LN2) + k(ROUND)) - k(ROUND);
    let r = (y - kf * k(LN2_HI)) - kf * k(LN2_LO);
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p01 = c(0) + c(1) * r;
    let p23 = c(2) + c(3) * r;
    let p45 = c(4) + c(5) * r;
    let p67 = c(6) + c(7) * r;
    let p89 = c(8) + c(9) * r;
    let pab = c(10) + c(11) * r;
    let q03 = p01 + p23 * r2;
    let q47 = p45 + p67 * r2;
    let q8b = p89 + pab * r2;
    let q = (q03 + q47 * r4) + q8b * r8;
    let p = r + r2 * q;
    let scale = kf.pow2i(); // 2^k, -57 <= k <= 0
    scale * p + (scale - k(1.0))
}

/// A lane array as a lane vector of type `V`.
#[inline(always)]
pub(crate) fn v<V: Vf64<L>, const L: usize>(f: F64s<L>) -> V {
    V::from_array(f.0)
}

/// A lane mask as the condition type `M`.
#[inline(always)]
pub(crate) fn m<M: VMask<L>, const L: usize>(b: Mask<L>) -> M {
    M::from_array(b.0)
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
            let (sv, cv) = sincos::<F64s<4>, 4>(x);
            for i in 0..4 {
                let (ss, cs) = libm::sincos(x.0[i]);
                assert_eq!(sv.0[i].to_bits(), ss.to_bits(), "sin({:e})", x.0[i]);
                assert_eq!(cv.0[i].to_bits(), cs.to_bits(), "cos({:e})", x.0[i]);
            }
        }
        // all four lanes in the kernel range (the vector path), mixed with tiny ones
        for x in [F64s([0.1, -0.7, 0.0, 1e-12]), F64s([0.785, -0.3, 0.2, 0.05])] {
            let (sv, cv) = sincos::<F64s<4>, 4>(x);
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
            let t = tanh::<F64s<4>, 4>(x);
            for i in 0..4 {
                assert_eq!(t.0[i].to_bits(), crate::math::tanh(x.0[i]).to_bits(), "tanh({:e})", x.0[i]);
            }
        }
    }
}
