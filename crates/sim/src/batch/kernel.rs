//! One RK4 grid step on `L` lanes, and the choice of instruction set at run time.
//!
//! The batched step is [`crate::integrate::Rk4`]'s hot path (`grid_step`: four derivatives, the
//! combination, the finiteness check and the guard at the step's end) with every lane doing the
//! scalar operations in the scalar order, written once against [`Vf64`] and built for: lane
//! arrays ([`Portable`], any target and width), SSE2 registers ([`Sse2`], two lanes, x86_64's
//! baseline) and AVX registers in a `#[target_feature(enable = "avx2")]` function ([`Avx2`], four
//! lanes), picked at run time ([`Isa::detected`]). Rust does not contract `a * b + c` into FMAs
//! whatever the enabled features, so every build gives the same bits.

#![allow(clippy::needless_range_loop)] // lanes and state rows are indexed in lockstep

use aeroarm_core::lanes::{F64s, LanePlant, Mask, RealMask, VMask, Vf64};

type F<const L: usize> = F64s<L>;

/// The state and held inputs of one step on every lane, and its length.
#[derive(Clone, Copy, Debug)]
pub struct StepIn<H, const L: usize, const N: usize> {
    /// The state at the step's start.
    pub x: [F<L>; N],
    /// Inputs, loads and contact modes.
    pub held: H,
    /// The step's length `t_end - t` per lane (as the scalar step computes it).
    pub h: F<L>,
}

/// The candidate end of the step on every lane.
#[derive(Clone, Copy, Debug)]
pub struct StepOut<const L: usize, const N: usize> {
    /// `x + h/6 (k1 + 2 k2 + 2 k3 + k4)`.
    pub x: [F<L>; N],
    /// The guard at the end.
    pub guard: F<L>,
    /// Lanes whose end is finite with a positive guard: the scalar step takes exactly this step.
    /// The others cross a contact switch (or failed) and are redone by the scalar integrator.
    pub accepted: Mask<L>,
}

/// The builds of the batched step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// Lane arrays vectorized by LLVM (`aeroarm_core::lanes::F64s`): any target.
    Portable,
    /// The target's baseline registers: SSE2 on x86_64 (two lanes); elsewhere (aarch64's NEON,
    /// wasm32) the portable build.
    Baseline,
    /// AVX registers with AVX2 (x86_64, detected at run time; four lanes).
    Avx2,
}

impl Isa {
    /// The best one this CPU runs; `AEROARM_ISA=baseline` or `portable` asks for another.
    pub fn detected() -> Self {
        static ISA: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *ISA.get_or_init(|| {
            match std::env::var("AEROARM_ISA").as_deref() {
                Ok("baseline") => return Isa::Baseline,
                Ok("portable") => return Isa::Portable,
                _ => {}
            }
            if Self::avx2() {
                return Isa::Avx2;
            }
            Isa::Baseline
        })
    }

    /// Whether the CPU has AVX2 (false off x86_64).
    pub fn avx2() -> bool {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return true;
        }
        false
    }

    /// Its name (`portable`, `baseline`, `avx2`).
    pub fn as_str(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
        }
    }
}

/// A build of the batched step for `L` lanes.
pub(crate) trait Kernel<const L: usize> {
    /// One RK4 grid step on every lane.
    fn rk4_step<P: LanePlant<L, N>, const N: usize>(p: &P, s: &StepIn<P::Held, L, N>) -> StepOut<L, N>;
}

/// The portable build: [`F64s`] lane arrays, vectorized by LLVM for the target's baseline (or
/// not, on wasm32); any `L`.
pub(crate) struct Portable;

impl<const L: usize> Kernel<L> for Portable {
    #[inline(never)]
    fn rk4_step<P: LanePlant<L, N>, const N: usize>(p: &P, s: &StepIn<P::Held, L, N>) -> StepOut<L, N> {
        rk4_step_body::<F64s<L>, P, L, N>(p, s)
    }
}

/// Two lanes in SSE2 registers (x86_64's baseline).
#[cfg(target_arch = "x86_64")]
pub(crate) struct Sse2;

#[cfg(target_arch = "x86_64")]
impl Kernel<2> for Sse2 {
    #[inline(never)]
    fn rk4_step<P: LanePlant<2, N>, const N: usize>(p: &P, s: &StepIn<P::Held, 2, N>) -> StepOut<2, N> {
        rk4_step_body::<super::simd::Sse2x2, P, 2, N>(p, s)
    }
}

/// Four lanes in AVX registers; only made when the CPU has AVX2 ([`Isa::detected`]).
#[cfg(target_arch = "x86_64")]
pub(crate) struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// The AVX2 build, if this CPU runs it.
    pub(crate) fn detected() -> Option<Self> {
        Isa::avx2().then_some(Avx2(()))
    }

    /// The four-lane step (this value proves the CPU has AVX2).
    #[inline]
    pub(crate) fn rk4_step4<P: LanePlant<4, N>, const N: usize>(
        &self,
        p: &P,
        s: &StepIn<P::Held, 4, N>,
    ) -> StepOut<4, N> {
        <Self as Kernel<4>>::rk4_step(p, s)
    }

    /// The eight-lane step.
    #[inline]
    pub(crate) fn rk4_step8<P: LanePlant<8, N>, const N: usize>(
        &self,
        p: &P,
        s: &StepIn<P::Held, 8, N>,
    ) -> StepOut<8, N> {
        <Self as Kernel<8>>::rk4_step(p, s)
    }
}

#[cfg(target_arch = "x86_64")]
impl Kernel<4> for Avx2 {
    #[inline]
    fn rk4_step<P: LanePlant<4, N>, const N: usize>(p: &P, s: &StepIn<P::Held, 4, N>) -> StepOut<4, N> {
        // SAFETY: an `Avx2` value only exists when the CPU has AVX2 (`Avx2::detected`), and the
        // engine that calls this is only built with one.
        unsafe { rk4_step_avx2(p, s) }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rk4_step_avx2<P: LanePlant<4, N>, const N: usize>(p: &P, s: &StepIn<P::Held, 4, N>) -> StepOut<4, N> {
    rk4_step_body::<super::simd::Avx2x4, P, 4, N>(p, s)
}

#[cfg(target_arch = "x86_64")]
impl Kernel<8> for Avx2 {
    #[inline]
    fn rk4_step<P: LanePlant<8, N>, const N: usize>(p: &P, s: &StepIn<P::Held, 8, N>) -> StepOut<8, N> {
        // SAFETY: as for four lanes.
        unsafe { rk4_step_avx2x8(p, s) }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rk4_step_avx2x8<P: LanePlant<8, N>, const N: usize>(p: &P, s: &StepIn<P::Held, 8, N>) -> StepOut<8, N> {
    rk4_step_body::<super::simd::Avx2x8, P, 8, N>(p, s)
}

/// `integrate::rk4_step` + the checks of `Rk4::grid_step`, per lane.
#[inline(always)]
fn rk4_step_body<V: Vf64<L>, P: LanePlant<L, N>, const L: usize, const N: usize>(
    p: &P,
    s: &StepIn<P::Held, L, N>,
) -> StepOut<L, N> {
    // (plain loops, no `array::map`/`from_fn`: a helper that is not inlined would leave the
    // register operations in a function compiled without the target feature)
    let zero = V::splat(0.0);
    let mut x = [zero; N];
    for k in 0..N {
        x[k] = V::from_array(s.x[k].0);
    }
    let held = P::load::<V>(&s.held);
    let h = V::from_array(s.h.0);
    let hh = V::splat(0.5) * h;
    let k1 = p.derivative(&x, &held);
    let mut x2 = x;
    for k in 0..N {
        x2[k] = x[k] + k1[k] * hh;
    }
    let k2 = p.derivative(&x2, &held);
    let mut x3 = x;
    for k in 0..N {
        x3[k] = x[k] + k2[k] * hh;
    }
    let k3 = p.derivative(&x3, &held);
    let mut x4 = x;
    for k in 0..N {
        x4[k] = x[k] + k3[k] * h;
    }
    let k4 = p.derivative(&x4, &held);
    let h6 = h / V::splat(6.0);
    let two = V::splat(2.0);
    let mut xn = x;
    let mut finite = <V::Mask as RealMask>::splat(true);
    for k in 0..N {
        xn[k] = x[k] + (k1[k] + (k2[k] + k3[k]) * two + k4[k]) * h6;
        finite = finite.and(xn[k].is_finite());
    }
    let guard = p.guard(&xn, P::in_contact(&held));
    let accepted = finite.and(guard.gt(V::splat(0.0)));
    let mut out =
        StepOut { x: [F64s([0.0; L]); N], guard: F64s(guard.to_array()), accepted: Mask(accepted.to_array()) };
    for k in 0..N {
        out.x[k] = F64s(xn[k].to_array());
    }
    out
}
