//! One RK4 grid step on `L` lanes, and the choice of instruction set at run time.
//!
//! [`rk4_step`] is [`crate::integrate::Rk4`]'s hot path (`grid_step`: four derivatives, the
//! combination, the finiteness check and the guard at the step's end) with every lane doing the
//! scalar operations in the scalar order. It is compiled twice on x86_64: for the baseline
//! (SSE2: two lanes a register) and in a `#[target_feature(enable = "avx2")]` function (four lanes
//! a register), picked once at run time by [`Isa::detected`]; elsewhere (aarch64's NEON, wasm32)
//! the baseline build is the only one. Rust does not contract `a * b + c` into FMAs whatever the
//! enabled features, so both builds give the same bits.

use aeroarm_core::full_model_lanes::{HeldLanes, PlantLanes};
use aeroarm_core::lanes::{F64s, Mask};

type F<const L: usize> = F64s<L>;

/// The state and held inputs of one step on every lane, and its length.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepIn<const L: usize> {
    /// `[q, q_dot]` at the step's start.
    pub x: [F<L>; 10],
    /// Inputs, loads and contact modes.
    pub held: HeldLanes<L>,
    /// The step's length `t_end - t` per lane (as the scalar step computes it).
    pub h: F<L>,
}

/// The candidate end of the step on every lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepOut<const L: usize> {
    /// `x + h/6 (k1 + 2 k2 + 2 k3 + k4)`.
    pub x: [F<L>; 10],
    /// The guard at the end.
    pub guard: F<L>,
    /// Lanes whose end is finite with a positive guard: the scalar step takes exactly this step.
    /// The others cross a contact switch (or failed) and are redone by the scalar integrator.
    pub accepted: Mask<L>,
}

/// The instruction sets the step is built for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// The target's baseline (SSE2 on x86_64, NEON on aarch64, scalar on wasm32).
    Baseline,
    /// AVX2 (x86_64, detected at run time).
    Avx2,
}

impl Isa {
    /// The best one this CPU runs (`AEROARM_ISA=baseline` forces the baseline).
    pub fn detected() -> Self {
        static ISA: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *ISA.get_or_init(|| {
            if std::env::var("AEROARM_ISA").is_ok_and(|v| v == "baseline") {
                return Isa::Baseline;
            }
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
            Isa::Baseline
        })
    }

    /// Its name (`baseline`, `avx2`).
    pub fn as_str(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
        }
    }
}

/// One RK4 grid step on every lane with the instruction set `isa` (which must be one this CPU
/// runs: [`Isa::detected`]).
#[inline]
pub(crate) fn rk4_step<const L: usize>(isa: Isa, p: &PlantLanes<L>, s: &StepIn<L>) -> StepOut<L> {
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Isa::Avx2` is only ever the detected instruction set of this CPU.
        Isa::Avx2 => unsafe { rk4_step_avx2(p, s) },
        _ => rk4_step_baseline(p, s),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rk4_step_avx2<const L: usize>(p: &PlantLanes<L>, s: &StepIn<L>) -> StepOut<L> {
    rk4_step_body(p, s)
}

#[inline(never)]
fn rk4_step_baseline<const L: usize>(p: &PlantLanes<L>, s: &StepIn<L>) -> StepOut<L> {
    rk4_step_body(p, s)
}

/// `integrate::rk4_step` + the checks of `Rk4::grid_step`, per lane.
#[inline(always)]
fn rk4_step_body<const L: usize>(p: &PlantLanes<L>, s: &StepIn<L>) -> StepOut<L> {
    let (x, held, h) = (&s.x, &s.held, s.h);
    let hh = 0.5 * h;
    let k1 = p.derivative(x, held);
    let x2: [F<L>; 10] = core::array::from_fn(|k| x[k] + k1[k] * hh);
    let k2 = p.derivative(&x2, held);
    let x3: [F<L>; 10] = core::array::from_fn(|k| x[k] + k2[k] * hh);
    let k3 = p.derivative(&x3, held);
    let x4: [F<L>; 10] = core::array::from_fn(|k| x[k] + k3[k] * h);
    let k4 = p.derivative(&x4, held);
    let h6 = h / 6.0;
    let xn: [F<L>; 10] = core::array::from_fn(|k| x[k] + (k1[k] + (k2[k] + k3[k]) * 2.0 + k4[k]) * h6);
    let mut finite = Mask::splat(true);
    for v in &xn {
        finite = finite.and(v.is_finite());
    }
    let guard = p.guard(&xn, held.in_contact);
    StepOut { x: xn, guard, accepted: finite.and(guard.gt(F::splat(0.0))) }
}
