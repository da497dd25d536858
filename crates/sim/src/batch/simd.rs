//! x86_64 registers as lane vectors ([`aeroarm_core::lanes::Vf64`]): two f64 lanes in an SSE2
//! register (the x86_64 baseline, always there) and four in an AVX register with AVX2's 64-bit
//! integer operations (detected at run time).
//!
//! Each operation is one or a few instructions on whole registers (`vaddpd`, `vblendvpd`, ...)
//! instead of what LLVM's SLP vectorizer makes of the portable array loops, which mixes lanes and
//! scalar instructions in a derivative this long. The arithmetic is IEEE per lane, as the scalar
//! code's; `min`/`max` are `minpd`/`maxpd` (they differ from `f64::min`/`max` only at NaN, see
//! [`aeroarm_core::lanes::Vf64`]).
//!
//! # Safety
//! [`Avx2x4`]'s methods execute AVX and AVX2 instructions: values of it may only be made and used
//! inside a function compiled with `#[target_feature(enable = "avx2")]` that runs on a CPU with
//! AVX2 (the batched step's AVX2 build, called only when `is_x86_feature_detected!("avx2")`). The
//! type is private to the batch module for that reason.
#![allow(unsafe_code)]

use aeroarm_core::lanes::{self, Real, RealMask, VMask, Vf64};
use core::arch::x86_64::*;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// Four f64 lanes in an AVX register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct Avx2x4(__m256d);

/// A condition on four lanes: each lane all ones or all zeros.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct Avx2Mask(__m256d);

/// Two f64 lanes in an SSE2 register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct Sse2x2(__m128d);

/// A condition on two lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct Sse2Mask(__m128d);

macro_rules! ops {
    ($t:ident, $add:ident, $sub:ident, $mul:ident, $div:ident, $xor:ident, $set1:ident) => {
        impl Add for $t {
            type Output = Self;
            #[inline(always)]
            fn add(self, b: Self) -> Self {
                // SAFETY: see the module docs.
                Self(unsafe { $add(self.0, b.0) })
            }
        }
        impl Sub for $t {
            type Output = Self;
            #[inline(always)]
            fn sub(self, b: Self) -> Self {
                // SAFETY: see the module docs.
                Self(unsafe { $sub(self.0, b.0) })
            }
        }
        impl Mul for $t {
            type Output = Self;
            #[inline(always)]
            fn mul(self, b: Self) -> Self {
                // SAFETY: see the module docs.
                Self(unsafe { $mul(self.0, b.0) })
            }
        }
        impl Div for $t {
            type Output = Self;
            #[inline(always)]
            fn div(self, b: Self) -> Self {
                // SAFETY: see the module docs.
                Self(unsafe { $div(self.0, b.0) })
            }
        }
        impl Neg for $t {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                // SAFETY: see the module docs. (Negation flips the sign bit, as `-x` does.)
                Self(unsafe { $xor(self.0, $set1(-0.0)) })
            }
        }
    };
}

ops!(Avx2x4, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_div_pd, _mm256_xor_pd, _mm256_set1_pd);
ops!(Sse2x2, _mm_add_pd, _mm_sub_pd, _mm_mul_pd, _mm_div_pd, _mm_xor_pd, _mm_set1_pd);

// SAFETY (every `unsafe` block below): see the module docs; the SSE2 ones are baseline on x86_64.
#[allow(clippy::undocumented_unsafe_blocks)]
impl Real for Avx2x4 {
    type Mask = Avx2Mask;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self(unsafe { _mm256_set1_pd(v) })
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        Self(unsafe { _mm256_min_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        Self(unsafe { _mm256_max_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        unsafe {
            let s = _mm256_set1_pd(-0.0);
            Self(_mm256_or_pd(_mm256_andnot_pd(s, self.0), _mm256_and_pd(s, sign.0)))
        }
    }
    #[inline(always)]
    fn gt(self, b: Self) -> Avx2Mask {
        Avx2Mask(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, b.0) })
    }
    #[inline(always)]
    fn ge(self, b: Self) -> Avx2Mask {
        Avx2Mask(unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, b.0) })
    }
    #[inline(always)]
    fn is_nan(self) -> Avx2Mask {
        Avx2Mask(unsafe { _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0) })
    }
    #[inline(always)]
    fn is_finite(self) -> Avx2Mask {
        Avx2Mask(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.abs().0, _mm256_set1_pd(f64::INFINITY)) })
    }
    #[inline(always)]
    fn select(m: Avx2Mask, a: Self, b: Self) -> Self {
        Self(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn eq(self, b: Self) -> Avx2Mask {
        Avx2Mask(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, b.0) })
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        lanes::sincos::<Self, 4>(self)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        lanes::tanh::<Self, 4>(self)
    }
}

#[allow(clippy::undocumented_unsafe_blocks)]
impl Vf64<4> for Avx2x4 {
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        Self(unsafe { _mm256_loadu_pd(a.as_ptr()) })
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut a = [0.0; 4];
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        // k + 1.5 2^52 is exact and its bits are those of 1.5 2^52 plus k
        unsafe {
            const ROUND: f64 = 6755399441055744.0;
            let t = _mm256_castpd_si256(_mm256_add_pd(self.0, _mm256_set1_pd(ROUND)));
            let k = _mm256_sub_epi64(t, _mm256_set1_epi64x(ROUND.to_bits() as i64));
            Self(_mm256_castsi256_pd(_mm256_slli_epi64::<52>(_mm256_add_epi64(k, _mm256_set1_epi64x(1023)))))
        }
    }
    #[inline(always)]
    fn sincos_kernel_range(self) -> Option<Avx2Mask> {
        unsafe {
            let hi =
                _mm256_and_si256(_mm256_srli_epi64::<32>(_mm256_castpd_si256(self.0)), _mm256_set1_epi64x(0x7fff_ffff));
            let over = _mm256_cmpgt_epi64(hi, _mm256_set1_epi64x(0x3fe9_21fb));
            if _mm256_movemask_pd(_mm256_castsi256_pd(over)) != 0 {
                return None;
            }
            Some(Avx2Mask(_mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(0x3e46_a09e), hi))))
        }
    }
}

#[allow(clippy::undocumented_unsafe_blocks)]
impl RealMask for Avx2Mask {
    #[inline(always)]
    fn splat(v: bool) -> Self {
        Self(unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(-(v as i64))) })
    }
    #[inline(always)]
    fn and(self, b: Self) -> Self {
        Self(unsafe { _mm256_and_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn or(self, b: Self) -> Self {
        Self(unsafe { _mm256_or_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn not(self) -> Self {
        Self(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
    #[inline(always)]
    fn any(self) -> bool {
        (unsafe { _mm256_movemask_pd(self.0) }) != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        (unsafe { _mm256_movemask_pd(self.0) }) == 0b1111
    }
}

#[allow(clippy::undocumented_unsafe_blocks)]
impl VMask<4> for Avx2Mask {
    #[inline(always)]
    fn from_array(a: [bool; 4]) -> Self {
        let l = |i: usize| -(a[i] as i64);
        Self(unsafe { _mm256_castsi256_pd(_mm256_set_epi64x(l(3), l(2), l(1), l(0))) })
    }
    #[inline(always)]
    fn to_array(self) -> [bool; 4] {
        let b = unsafe { _mm256_movemask_pd(self.0) };
        [b & 1 != 0, b & 2 != 0, b & 4 != 0, b & 8 != 0]
    }
}

#[allow(clippy::undocumented_unsafe_blocks)]
impl Real for Sse2x2 {
    type Mask = Sse2Mask;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self(unsafe { _mm_set1_pd(v) })
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        Self(unsafe { _mm_min_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        Self(unsafe { _mm_max_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        unsafe {
            let s = _mm_set1_pd(-0.0);
            Self(_mm_or_pd(_mm_andnot_pd(s, self.0), _mm_and_pd(s, sign.0)))
        }
    }
    #[inline(always)]
    fn gt(self, b: Self) -> Sse2Mask {
        Sse2Mask(unsafe { _mm_cmpgt_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn ge(self, b: Self) -> Sse2Mask {
        Sse2Mask(unsafe { _mm_cmpge_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn is_nan(self) -> Sse2Mask {
        Sse2Mask(unsafe { _mm_cmpunord_pd(self.0, self.0) })
    }
    #[inline(always)]
    fn is_finite(self) -> Sse2Mask {
        Sse2Mask(unsafe { _mm_cmplt_pd(self.abs().0, _mm_set1_pd(f64::INFINITY)) })
    }
    #[inline(always)]
    fn select(m: Sse2Mask, a: Self, b: Self) -> Self {
        Self(unsafe { _mm_or_pd(_mm_and_pd(m.0, a.0), _mm_andnot_pd(m.0, b.0)) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(unsafe { _mm_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn eq(self, b: Self) -> Sse2Mask {
        Sse2Mask(unsafe { _mm_cmpeq_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        lanes::sincos::<Self, 2>(self)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        lanes::tanh::<Self, 2>(self)
    }
}

#[allow(clippy::undocumented_unsafe_blocks)]
impl Vf64<2> for Sse2x2 {
    #[inline(always)]
    fn from_array(a: [f64; 2]) -> Self {
        Self(unsafe { _mm_loadu_pd(a.as_ptr()) })
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 2] {
        let mut a = [0.0; 2];
        unsafe { _mm_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        unsafe {
            const ROUND: f64 = 6755399441055744.0;
            let t = _mm_castpd_si128(_mm_add_pd(self.0, _mm_set1_pd(ROUND)));
            let k = _mm_sub_epi64(t, _mm_set1_epi64x(ROUND.to_bits() as i64));
            Self(_mm_castsi128_pd(_mm_slli_epi64::<52>(_mm_add_epi64(k, _mm_set1_epi64x(1023)))))
        }
    }
    #[inline(always)]
    fn sincos_kernel_range(self) -> Option<Sse2Mask> {
        let x = self.to_array();
        let hi = x.map(|v| ((v.to_bits() >> 32) as u32) & 0x7fff_ffff);
        if hi.iter().any(|&h| h > 0x3fe9_21fb) {
            return None;
        }
        Some(Sse2Mask::from_array(hi.map(|h| h < 0x3e46_a09e)))
    }
}

#[allow(clippy::undocumented_unsafe_blocks)]
impl RealMask for Sse2Mask {
    #[inline(always)]
    fn splat(v: bool) -> Self {
        Self(unsafe { _mm_castsi128_pd(_mm_set1_epi64x(-(v as i64))) })
    }
    #[inline(always)]
    fn and(self, b: Self) -> Self {
        Self(unsafe { _mm_and_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn or(self, b: Self) -> Self {
        Self(unsafe { _mm_or_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn not(self) -> Self {
        Self(unsafe { _mm_xor_pd(self.0, _mm_castsi128_pd(_mm_set1_epi64x(-1))) })
    }
    #[inline(always)]
    fn any(self) -> bool {
        (unsafe { _mm_movemask_pd(self.0) }) != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        (unsafe { _mm_movemask_pd(self.0) }) == 0b11
    }
}

#[allow(clippy::undocumented_unsafe_blocks)]
impl VMask<2> for Sse2Mask {
    #[inline(always)]
    fn from_array(a: [bool; 2]) -> Self {
        Self(unsafe { _mm_castsi128_pd(_mm_set_epi64x(-(a[1] as i64), -(a[0] as i64))) })
    }
    #[inline(always)]
    fn to_array(self) -> [bool; 2] {
        let b = unsafe { _mm_movemask_pd(self.0) };
        [b & 1 != 0, b & 2 != 0]
    }
}

/// Two four-lane vectors as one of eight (lanes `0..4` in `a`, the rest in `b`): every operation
/// is two independent instructions, so one step has two dependency chains to interleave where
/// one register's chain would wait on latency.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2x8 {
    a: Avx2x4,
    b: Avx2x4,
}

/// A condition on eight lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2Mask8 {
    a: Avx2Mask,
    b: Avx2Mask,
}

macro_rules! pair_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Avx2x8 {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Self { a: self.a $op o.a, b: self.b $op o.b }
            }
        }
    };
}
pair_op!(Add, add, +);
pair_op!(Sub, sub, -);
pair_op!(Mul, mul, *);
pair_op!(Div, div, /);

impl Neg for Avx2x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self { a: -self.a, b: -self.b }
    }
}

impl Real for Avx2x8 {
    type Mask = Avx2Mask8;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self { a: Avx2x4::splat(v), b: Avx2x4::splat(v) }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self { a: self.a.min(o.a), b: self.b.min(o.b) }
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self { a: self.a.max(o.a), b: self.b.max(o.b) }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self { a: self.a.abs(), b: self.b.abs() }
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        Self { a: self.a.copysign(s.a), b: self.b.copysign(s.b) }
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Avx2Mask8 {
        Avx2Mask8 { a: self.a.gt(o.a), b: self.b.gt(o.b) }
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Avx2Mask8 {
        Avx2Mask8 { a: self.a.ge(o.a), b: self.b.ge(o.b) }
    }
    #[inline(always)]
    fn is_nan(self) -> Avx2Mask8 {
        Avx2Mask8 { a: self.a.is_nan(), b: self.b.is_nan() }
    }
    #[inline(always)]
    fn is_finite(self) -> Avx2Mask8 {
        Avx2Mask8 { a: self.a.is_finite(), b: self.b.is_finite() }
    }
    #[inline(always)]
    fn select(m: Avx2Mask8, x: Self, y: Self) -> Self {
        Self { a: Avx2x4::select(m.a, x.a, y.a), b: Avx2x4::select(m.b, x.b, y.b) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self { a: self.a.sqrt(), b: self.b.sqrt() }
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Avx2Mask8 {
        Avx2Mask8 { a: self.a.eq(o.a), b: self.b.eq(o.b) }
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        lanes::sincos::<Self, 8>(self)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        lanes::tanh::<Self, 8>(self)
    }
}

impl Vf64<8> for Avx2x8 {
    #[inline(always)]
    fn from_array(x: [f64; 8]) -> Self {
        Self { a: Avx2x4::from_array([x[0], x[1], x[2], x[3]]), b: Avx2x4::from_array([x[4], x[5], x[6], x[7]]) }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 8] {
        let (a, b) = (self.a.to_array(), self.b.to_array());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        Self { a: self.a.pow2i(), b: self.b.pow2i() }
    }
    #[inline(always)]
    fn sincos_kernel_range(self) -> Option<Avx2Mask8> {
        match (self.a.sincos_kernel_range(), self.b.sincos_kernel_range()) {
            (Some(a), Some(b)) => Some(Avx2Mask8 { a, b }),
            _ => None,
        }
    }
}

impl RealMask for Avx2Mask8 {
    #[inline(always)]
    fn splat(v: bool) -> Self {
        Self { a: Avx2Mask::splat(v), b: Avx2Mask::splat(v) }
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        Self { a: self.a.and(o.a), b: self.b.and(o.b) }
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        Self { a: self.a.or(o.a), b: self.b.or(o.b) }
    }
    #[inline(always)]
    fn not(self) -> Self {
        Self { a: self.a.not(), b: self.b.not() }
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.a.any() || self.b.any()
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.a.all() && self.b.all()
    }
}

impl VMask<8> for Avx2Mask8 {
    #[inline(always)]
    fn from_array(x: [bool; 8]) -> Self {
        Self { a: Avx2Mask::from_array([x[0], x[1], x[2], x[3]]), b: Avx2Mask::from_array([x[4], x[5], x[6], x[7]]) }
    }
    #[inline(always)]
    fn to_array(self) -> [bool; 8] {
        let (a, b) = (self.a.to_array(), self.b.to_array());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }
}
