//! Integrators, generic over the system they step.
//!
//! A [`HybridSystem`] is a vector field with a discrete mode (here: in contact with the wall or
//! not), a guard that is positive while the mode is valid, and a switch (new mode and an optional
//! reset of the state). Both integrators locate a guard's zero inside a step on the step's dense
//! output, then split the step there: they integrate exactly up to the switch, switch, and go on
//! with the rest of the step in the new mode, so that the accuracy of a fixed step does not
//! collapse at contact onset or release.

use nalgebra::SVector;

/// A continuous vector field with discrete modes.
pub trait HybridSystem<const N: usize> {
    /// Discrete mode (e.g. `bool`: in contact).
    type Mode: Copy + PartialEq + core::fmt::Debug;
    /// `dx/dt = f(t, x, mode)`. Must be smooth in (t, x) for a fixed mode.
    fn derivative(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> SVector<f64, N>;
    /// Guard of `mode`: positive while `mode` is valid at `x`; a crossing to <= 0 is a switch.
    /// Systems without switches return a positive constant.
    fn guard(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> f64;
    /// `(derivative, guard)` at the same point, for a system that can share work between them
    /// (the plant shares its `sincos` and contact kinematics). Must return exactly what the two
    /// calls return; the default makes them. The integrators take a step's end-point guard
    /// with the next stage there: the next RK4 step's first stage, DP5's FSAL stage.
    #[inline(always)]
    fn derivative_and_guard(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> (SVector<f64, N>, f64) {
        (self.derivative(t, x, mode), self.guard(t, x, mode))
    }
    /// The mode after the guard of `mode` crossed zero at `(t, x)`, and the state after the
    /// switch (identity for contact; a velocity reversal for a bouncing ball).
    fn switch(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> (Self::Mode, SVector<f64, N>);
}

/// A located mode switch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch<M> {
    /// Time of the switch \[s\].
    pub t: f64,
    /// Mode before.
    pub from: M,
    /// Mode after.
    pub to: M,
}

/// Why an integration failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// The state became NaN or infinite.
    #[error("state became non-finite at t = {t} s")]
    NonFinite {
        /// time \[s\]
        t: f64,
    },
    /// The adaptive step fell below its minimum.
    #[error("step size collapsed to {h:e} s at t = {t} s")]
    StepSizeCollapse {
        /// time \[s\]
        t: f64,
        /// step \[s\]
        h: f64,
    },
    /// Too many switches inside one step (chatter).
    #[error("{count} mode switches inside one step at t = {t} s (chatter)")]
    Chatter {
        /// time \[s\]
        t: f64,
        /// switches
        count: usize,
    },
}

/// Work counters of an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps (split steps count once per piece).
    pub steps: u64,
    /// Rejected steps (adaptive only).
    pub rejected: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
    /// Mode switches.
    pub switches: u64,
}

impl core::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Self) {
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.evaluations += o.evaluations;
        self.switches += o.switches;
    }
}

/// Advance a hybrid system over an interval.
pub trait Integrator {
    /// Integrate from `t0` to `t1` (> t0), updating `x` and `mode` in place; `on_switch` is told
    /// every located switch, in time order.
    fn advance<const N: usize, S: HybridSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        mode: &mut S::Mode,
        on_switch: &mut dyn FnMut(Switch<S::Mode>),
    ) -> Result<Stats, IntegrationError>;
}

/// Fixed-step classic Runge-Kutta 4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rk4 {
    /// Step h \[s\].
    pub step: f64,
}

/// Adaptive Dormand-Prince 5(4) with its 4th-order dense output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DormandPrince {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step \[s\].
    pub max_step: f64,
    /// Smallest step before giving up \[s\].
    pub min_step: f64,
    /// Current step proposal \[s\] (carried from one `advance` to the next).
    pub h: f64,
}

/// Most mode switches allowed inside one step (one grid step for [`Rk4`], one attempted step for
/// [`DormandPrince`]) before the integration is declared chattering.
pub const MAX_SWITCHES_PER_STEP: usize = 64;

impl Rk4 {
    /// RK4 with step `step` \[s\].
    pub const fn new(step: f64) -> Self {
        Self { step }
    }

    /// Number of steps for an interval of length `span`: `round(span / step)` if `span` is a
    /// whole multiple of the step within 1e-9 (relative), otherwise `ceil(span / step)` with a
    /// shortened last step.
    pub fn steps_for(&self, span: f64) -> u64 {
        let r = span / self.step;
        let n = r.round();
        if n >= 1.0 && (r - n).abs() <= 1e-9 * r {
            n as u64
        } else {
            r.ceil().max(1.0) as u64
        }
    }
}

impl DormandPrince {
    /// Adaptive DP5 with tolerances `rtol`, `atol` and largest step `max_step` \[s\]; the minimum
    /// step is 1e-12 s and the first step is chosen automatically.
    pub const fn new(rtol: f64, atol: f64, max_step: f64) -> Self {
        Self { rtol, atol, max_step, min_step: 1e-12, h: 0.0 }
    }
}

impl Default for DormandPrince {
    /// `rtol = 1e-6`, `atol = 1e-9`, no step limit.
    fn default() -> Self {
        Self::new(1e-6, 1e-9, f64::INFINITY)
    }
}

// ------------------------------------------------------------------------------------------------
// Small helpers

#[inline(always)]
fn all_finite<const N: usize>(x: &SVector<f64, N>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Spans shorter than this at time `t` are zero: no step is taken over them.
#[inline(always)]
fn negligible(t: f64) -> f64 {
    1e-15 * t.abs().max(1.0)
}

/// Root-location tolerance at time `t`.
#[inline(always)]
fn root_tol(t: f64) -> f64 {
    1e-13 * t.abs().max(1.0)
}

/// Most iterations of the root finder (it normally needs fewer than 20).
const MAX_ROOT_ITERATIONS: usize = 200;

/// When a step starts with a non-positive guard, the guard is sampled on the interpolant at
/// `t + h 2^-k` for `k = GEOMETRIC_FROM..GEOMETRIC_TO` (close to the start, where a mode that has
/// just become valid turns positive) and then at `t + h j / UNIFORM` for `j = 1..UNIFORM`.
const GEOMETRIC_FROM: i32 = 24;
const GEOMETRIC_TO: i32 = 5;
const UNIFORM: usize = 16;

/// The sample times of [`find_switch`] in `(t, tb)`, in increasing order.
fn guard_samples(t: f64, tb: f64) -> impl Iterator<Item = f64> {
    let h = tb - t;
    (GEOMETRIC_TO..=GEOMETRIC_FROM)
        .rev()
        .map(move |k| t + h * 2f64.powi(-k))
        .chain((1..UNIFORM).map(move |j| t + h * (j as f64 / UNIFORM as f64)))
}

/// Locate a zero of `g` in `(a, b]` given `ga > 0 >= gb`, by the Illinois variant of regula
/// falsi; steps are kept at least half the tolerance away from the bracket ends so the bracket
/// collapses from both sides. Returns the end of the final bracket where `g <= 0` (or an exact
/// zero), i.e. a time at which the mode is already invalid.
fn locate_root(g: &mut impl FnMut(f64) -> f64, mut a: f64, mut ga: f64, mut b: f64, mut gb: f64) -> f64 {
    let tol = root_tol(b);
    let mut side = 0i8;
    for _ in 0..MAX_ROOT_ITERATIONS {
        let w = b - a;
        if w <= tol {
            break;
        }
        let mut s = b - gb * (w / (gb - ga));
        if !(s > a && s < b) {
            s = a + 0.5 * w;
        }
        // (not `clamp`: rounding may leave the two limits crossed by an ulp)
        s = s.max(a + 0.5 * tol).min(b - 0.5 * tol);
        let gs = g(s);
        if gs > 0.0 {
            a = s;
            ga = gs;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        } else {
            if gs == 0.0 {
                return s;
            }
            b = s;
            // a NaN guard counts as "mode invalid"; the next point then falls back to bisection
            gb = gs;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        }
    }
    b
}

/// Decide whether (and when) the current mode must switch inside the step `[t, tb]`, given the
/// guard `g0` at `t` and `g1 <= 0` (or NaN) at `tb`; `g(s)` is the guard on the step's dense
/// interpolant. Returns `None` (no switch: take the step) or `Some(ts)` with `ts` in `[t, tb]`;
/// `ts == t` means "switch now, without a step".
///
/// - `g0 > 0`: a crossing; its zero is located with [`locate_root`].
/// - `g0 <= 0` only happens right after a switch (or at the start of `advance`), where the new
///   mode is taken as valid at `t` although its guard is ~0 or slightly negative. If the guard is
///   positive somewhere inside the step (sampled on the interpolant, see [`guard_samples`]), the
///   first later crossing is bracketed between that sample and the next non-positive one and
///   located. Otherwise, if the guard rises over the step (`g1 > g0`), the mode is entering its
///   region of validity and the step is taken. Otherwise the new mode is invalid from the start:
///   switch again right away (counted towards chatter by the caller).
#[inline(never)]
fn find_switch(t: f64, tb: f64, g0: f64, g1: f64, mut g: impl FnMut(f64) -> f64) -> Option<f64> {
    let ts = if g0 > 0.0 {
        locate_root(&mut g, t, g0, tb, g1)
    } else {
        let mut samples = guard_samples(t, tb);
        let mut first_positive = None;
        for s in samples.by_ref() {
            let gs = g(s);
            if gs > 0.0 {
                first_positive = Some((s, gs));
                break;
            }
        }
        let Some((a, ga)) = first_positive else {
            return if g1 > g0 { None } else { Some(t) };
        };
        let (mut b, mut gb) = (tb, g1);
        for s in samples {
            let gs = g(s);
            if gs.is_nan() || gs <= 0.0 {
                (b, gb) = (s, gs);
                break;
            }
        }
        locate_root(&mut g, a, ga, b, gb)
    };
    Some(if ts - t < negligible(t) {
        t
    } else if tb - ts < negligible(tb) {
        tb
    } else {
        ts
    })
}

/// Switch-count bookkeeping for chatter detection: switches inside one step form a group.
struct ChatterGuard {
    count: usize,
    until: f64,
}

impl ChatterGuard {
    const fn new() -> Self {
        Self { count: 0, until: f64::NEG_INFINITY }
    }

    /// Count a switch at `ts` found in the step ending at `step_end`.
    #[inline]
    fn record(&mut self, ts: f64, step_end: f64) -> Result<(), IntegrationError> {
        if ts > self.until {
            self.count = 0;
            self.until = step_end;
        }
        self.count += 1;
        if self.count > MAX_SWITCHES_PER_STEP {
            return Err(IntegrationError::Chatter { t: ts, count: self.count });
        }
        Ok(())
    }
}

/// Perform the switch at `(ts, xs)`: ask the system, report it, and update the state and mode.
#[inline]
fn do_switch<const N: usize, S: HybridSystem<N>>(
    sys: &S,
    ts: f64,
    xs: &SVector<f64, N>,
    x: &mut SVector<f64, N>,
    mode: &mut S::Mode,
    on_switch: &mut dyn FnMut(Switch<S::Mode>),
    stats: &mut Stats,
) -> Result<(), IntegrationError> {
    let from = *mode;
    let (to, xr) = sys.switch(ts, xs, from);
    if !all_finite(&xr) {
        return Err(IntegrationError::NonFinite { t: ts });
    }
    stats.switches += 1;
    on_switch(Switch { t: ts, from, to });
    *x = xr;
    *mode = to;
    Ok(())
}

// ------------------------------------------------------------------------------------------------
// RK4

/// One classic RK4 step from `(t, x)` to `t_end`, given `k1 = f(t, x)` (3 more evaluations).
#[inline(always)]
fn rk4_step<const N: usize, S: HybridSystem<N>>(
    sys: &S,
    t: f64,
    t_end: f64,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    m: S::Mode,
) -> SVector<f64, N> {
    let h = t_end - t;
    let hh = 0.5 * h;
    let tm = t + hh;
    let k2 = sys.derivative(tm, &(x + k1 * hh), m);
    let k3 = sys.derivative(tm, &(x + k2 * hh), m);
    let k4 = sys.derivative(t_end, &(x + k3 * h), m);
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// Cubic Hermite interpolant on `[t, t + h]` through `(x0, f0)` and `(x1, f1)`, at `s`.
#[inline]
fn hermite<const N: usize>(
    t: f64,
    h: f64,
    x0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    x1: &SVector<f64, N>,
    f1: &SVector<f64, N>,
    s: f64,
) -> SVector<f64, N> {
    let u = (s - t) / h;
    let v = 1.0 - u;
    let h00 = (1.0 + 2.0 * u) * v * v;
    let h10 = u * v * v * h;
    let h01 = u * u * (3.0 - 2.0 * u);
    let h11 = -u * u * v * h;
    x0 * h00 + f0 * h10 + x1 * h01 + f1 * h11
}

impl Rk4 {
    /// One grid step `[ta, tb]` from `x` with `k1 = f(ta, x)`: the hot path (3 evaluations and
    /// the end point's guard) when the guard stays positive, else [`Rk4::split_step`]. With
    /// `next` (another step follows in the same mode on the grid), the end point's guard comes
    /// with the next step's first stage ([`HybridSystem::derivative_and_guard`]), which is
    /// returned; at the end of the interval (the input changes there) the guard alone.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn grid_step<const N: usize, S: HybridSystem<N>>(
        sys: &S,
        ta: f64,
        tb: f64,
        k1: SVector<f64, N>,
        next: bool,
        x: &mut SVector<f64, N>,
        mode: &mut S::Mode,
        g0: &mut f64,
        on_switch: &mut dyn FnMut(Switch<S::Mode>),
        stats: &mut Stats,
    ) -> Result<Option<SVector<f64, N>>, IntegrationError> {
        let m = *mode;
        let xn = rk4_step(sys, ta, tb, x, &k1, m);
        stats.evaluations += 4;
        let mut f1 = None;
        if all_finite(&xn) {
            let g1 = if next {
                let (k, g) = sys.derivative_and_guard(tb, &xn, m);
                f1 = Some(k);
                g
            } else {
                sys.guard(tb, &xn, m)
            };
            if g1 > 0.0 {
                *x = xn;
                *g0 = g1;
                stats.steps += 1;
                return Ok(f1);
            }
        }
        Self::split_step(sys, ta, tb, k1, xn, f1, x, mode, g0, on_switch, stats)?;
        Ok(None)
    }

    /// The rest of a grid step `[ta, tb]` whose candidate `(k1, xn)` is non-finite or fails the
    /// guard: locate the switch on the cubic Hermite interpolant, redo the step up to it, switch,
    /// and take the rest of the grid step as one step (splitting again if needed). `f1` is
    /// `f(tb, xn)` when the caller has it already.
    #[cold]
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn split_step<const N: usize, S: HybridSystem<N>>(
        sys: &S,
        ta: f64,
        tb: f64,
        mut k1: SVector<f64, N>,
        mut xn: SVector<f64, N>,
        mut f1: Option<SVector<f64, N>>,
        x: &mut SVector<f64, N>,
        mode: &mut S::Mode,
        g0: &mut f64,
        on_switch: &mut dyn FnMut(Switch<S::Mode>),
        stats: &mut Stats,
    ) -> Result<(), IntegrationError> {
        let mut t = ta;
        let mut chatter = ChatterGuard::new();
        let mut first = true;
        loop {
            let m = *mode;
            if !first {
                k1 = sys.derivative(t, x, m);
                xn = rk4_step(sys, t, tb, x, &k1, m);
                stats.evaluations += 4;
                f1 = None;
            }
            first = false;
            if !all_finite(&xn) {
                return Err(IntegrationError::NonFinite { t: tb });
            }
            let g1 = sys.guard(tb, &xn, m);
            let found = if g1 > 0.0 {
                None
            } else {
                // (counted here either way: a fused f1 was not counted by the caller)
                let f1 = match f1.take() {
                    Some(f) => f,
                    None => sys.derivative(tb, &xn, m),
                };
                stats.evaluations += 1;
                let (h, x0) = (tb - t, *x);
                find_switch(t, tb, *g0, g1, |s| sys.guard(s, &hermite(t, h, &x0, &k1, &xn, &f1, s), m))
            };
            let Some(ts) = found else {
                *x = xn;
                *g0 = g1;
                stats.steps += 1;
                return Ok(());
            };
            let xs = if ts == tb {
                stats.steps += 1;
                xn
            } else if ts == t {
                *x
            } else {
                // redo the step with the exact length up to the switch
                let xs = rk4_step(sys, t, ts, x, &k1, m);
                stats.evaluations += 3;
                stats.steps += 1;
                if !all_finite(&xs) {
                    return Err(IntegrationError::NonFinite { t: ts });
                }
                xs
            };
            chatter.record(ts, tb)?;
            do_switch(sys, ts, &xs, x, mode, on_switch, stats)?;
            *g0 = sys.guard(ts, x, *mode);
            t = ts;
            if t >= tb {
                return Ok(());
            }
        }
    }
}

impl Integrator for Rk4 {
    /// Fixed steps of `self.step` on the grid `t0 + i h` (see [`Rk4::steps_for`]), the last one
    /// ending exactly on `t1`. A step whose end state fails the guard is split at the located
    /// switch: an exact RK4 step up to the switch, then one step over the rest of the grid step.
    ///
    /// Panics if `self.step` is not positive and finite.
    fn advance<const N: usize, S: HybridSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        mode: &mut S::Mode,
        on_switch: &mut dyn FnMut(Switch<S::Mode>),
    ) -> Result<Stats, IntegrationError> {
        let mut stats = Stats::default();
        if t1.is_nan() || t0.is_nan() || t1 <= t0 {
            return Ok(stats);
        }
        let h = self.step;
        assert!(h > 0.0 && h.is_finite(), "Rk4: the step must be positive and finite, got {h}");
        let n = self.steps_for(t1 - t0);
        let mut g0 = sys.guard(t0, x, *mode);
        let mut k1 = None;
        for i in 0..n {
            let ta = t0 + i as f64 * h;
            let next = i + 1 < n;
            let tb = if next { t0 + (i + 1) as f64 * h } else { t1 };
            // the first stage: from the previous step's end point, or evaluated here
            let k = match k1.take() {
                Some(k) => k,
                None => sys.derivative(ta, x, *mode),
            };
            k1 = Self::grid_step(sys, ta, tb, k, next, x, mode, &mut g0, on_switch, &mut stats)?;
        }
        Ok(stats)
    }
}

// ------------------------------------------------------------------------------------------------
// Dormand-Prince 5(4)

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
/// 5th minus 4th order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
/// Shampine's continuous extension (scipy's RK45 `P`): `b_i(u) = sum_j P[i][j] u^(j+1)`.
const P: [[f64; 4]; 7] = [
    [1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0, -12715105075.0 / 11282082432.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0, 87487479700.0 / 32700410799.0],
    [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0, -10690763975.0 / 1880347072.0],
    [0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0, 701980252875.0 / 199316789632.0],
    [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0, -1453857185.0 / 822651844.0],
    [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
];

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 5.0;

/// Stages 2..6 of a DP5 step of length `h` from `(t, x)` given `k1`, and the 5th-order solution
/// (5 evaluations). Returns `([k1, .., k6, 0], x_new)`; slot 7 is left for `f(t + h, x_new)`.
#[inline(always)]
fn dp5_solution<const N: usize, S: HybridSystem<N>>(
    sys: &S,
    t: f64,
    h: f64,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    m: S::Mode,
) -> ([SVector<f64, N>; 7], SVector<f64, N>) {
    let k2 = sys.derivative(t + C2 * h, &(x + k1 * (h * A21)), m);
    let k3 = sys.derivative(t + C3 * h, &(x + (k1 * A31 + k2 * A32) * h), m);
    let k4 = sys.derivative(t + C4 * h, &(x + (k1 * A41 + k2 * A42 + k3 * A43) * h), m);
    let k5 = sys.derivative(t + C5 * h, &(x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h), m);
    let k6 = sys.derivative(t + h, &(x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h), m);
    let xn = x + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
    ([*k1, k2, k3, k4, k5, k6, SVector::zeros()], xn)
}

/// A full DP5 step: the stages (with `k7 = f(t + h, x_new)`, FSAL), the new state, the
/// embedded error estimate `x5 - x4` (6 evaluations) and the guard at the new state (taken with
/// `k7`, [`HybridSystem::derivative_and_guard`]).
#[inline(always)]
#[allow(clippy::type_complexity)]
fn dp5_step<const N: usize, S: HybridSystem<N>>(
    sys: &S,
    t: f64,
    t_end: f64,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    m: S::Mode,
) -> ([SVector<f64, N>; 7], SVector<f64, N>, SVector<f64, N>, f64) {
    let h = t_end - t;
    let (mut k, xn) = dp5_solution(sys, t, h, x, k1, m);
    let (k7, g1) = sys.derivative_and_guard(t_end, &xn, m);
    k[6] = k7;
    let err = (k[0] * E1 + k[2] * E3 + k[3] * E4 + k[4] * E5 + k[5] * E6 + k[6] * E7) * h;
    (k, xn, err, g1)
}

/// The DP5 dense output on `[t, t + h]` at `s` (4th order, exact at both ends).
#[inline]
fn dp5_dense<const N: usize>(t: f64, h: f64, x: &SVector<f64, N>, k: &[SVector<f64, N>; 7], s: f64) -> SVector<f64, N> {
    let u = (s - t) / h;
    let mut acc = SVector::<f64, N>::zeros();
    for (ki, p) in k.iter().zip(P.iter()) {
        let b = u * (p[0] + u * (p[1] + u * (p[2] + u * p[3])));
        if b != 0.0 {
            acc += ki * b;
        }
    }
    x + acc * h
}

impl DormandPrince {
    /// RMS over components of `e_i / (atol + rtol max(|x_i|, |y_i|))`.
    #[inline]
    fn error_norm<const N: usize>(&self, e: &SVector<f64, N>, x: &SVector<f64, N>, y: &SVector<f64, N>) -> f64 {
        let mut sum = 0.0;
        for i in 0..N {
            let sc = self.atol + self.rtol * x[i].abs().max(y[i].abs());
            let r = e[i] / sc;
            sum += r * r;
        }
        (sum / N.max(1) as f64).sqrt()
    }

    /// RMS of `v_i / (atol + rtol |x_i|)`.
    fn scaled_rms<const N: usize>(&self, v: &SVector<f64, N>, x: &SVector<f64, N>) -> f64 {
        self.error_norm(v, x, x)
    }

    /// Hairer's starting step heuristic (one evaluation).
    fn initial_step<const N: usize, S: HybridSystem<N>>(
        &self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        m: S::Mode,
        span: f64,
    ) -> f64 {
        let d0 = self.scaled_rms(x, x);
        let d1 = self.scaled_rms(f0, x);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(span).min(self.max_step);
        let f1 = sys.derivative(t + h0, &(x + f0 * h0), m);
        let d2 = self.scaled_rms(&(f1 - f0), x) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / dm).powf(0.2) };
        let h = (100.0 * h0).min(h1).min(self.max_step);
        if h > 0.0 && h.is_finite() {
            h
        } else {
            (1e-3 * span).min(self.max_step)
        }
    }
}

impl Integrator for DormandPrince {
    /// Adaptive DP5 from `t0` to exactly `t1`; `self.h` is the step proposal carried from call to
    /// call (chosen automatically when it is not positive). A step whose end state fails the
    /// guard is cut at the switch located on the dense output and redone with the exact length.
    /// A trial step with a non-finite result is rejected like a too-large error (the step
    /// shrinks); a non-finite derivative at an accepted point is [`IntegrationError::NonFinite`].
    ///
    /// Panics if `max_step` is not positive or the tolerances are negative or both zero.
    fn advance<const N: usize, S: HybridSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        mode: &mut S::Mode,
        on_switch: &mut dyn FnMut(Switch<S::Mode>),
    ) -> Result<Stats, IntegrationError> {
        let mut stats = Stats::default();
        if t1.is_nan() || t0.is_nan() || t1 <= t0 {
            return Ok(stats);
        }
        assert!(self.max_step > 0.0, "DormandPrince: max_step must be positive, got {}", self.max_step);
        assert!(
            self.rtol >= 0.0 && self.atol >= 0.0 && (self.rtol > 0.0 || self.atol > 0.0),
            "DormandPrince: tolerances must be non-negative and not both zero"
        );
        let mut t = t0;
        let mut k1 = sys.derivative(t, x, *mode);
        stats.evaluations += 1;
        if !all_finite(&k1) || !all_finite(x) {
            return Err(IntegrationError::NonFinite { t });
        }
        let mut g0 = sys.guard(t, x, *mode);
        let mut h = self.h;
        if !(h > 0.0 && h.is_finite()) {
            h = self.initial_step(sys, t, x, &k1, *mode, t1 - t0);
            stats.evaluations += 1;
        }
        h = h.min(self.max_step);
        let mut chatter = ChatterGuard::new();
        while t < t1 {
            let remaining = t1 - t;
            let last = remaining <= 1.01 * h && remaining <= self.max_step;
            let tn = if last { t1 } else { t + h };
            if tn <= t {
                self.h = h;
                return Err(IntegrationError::StepSizeCollapse { t, h });
            }
            let hs = tn - t;
            let m = *mode;
            let (k, xn, e, g1) = dp5_step(sys, t, tn, x, &k1, m);
            stats.evaluations += 6;
            let err = self.error_norm(&e, x, &xn);
            if err.is_nan() || err > 1.0 {
                // too large, or non-finite: reject and shrink
                stats.rejected += 1;
                let fac = if err.is_finite() { (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, 1.0) } else { FAC_MIN };
                h = hs * fac;
                if h < self.min_step || t + h <= t {
                    self.h = h;
                    return Err(IntegrationError::StepSizeCollapse { t, h });
                }
                continue;
            }
            let fac = if err == 0.0 { FAC_MAX } else { (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX) };
            let mut h_next = hs * fac;
            if last && fac >= 1.0 {
                // a step cut short to land on t1 says nothing against the previous proposal
                h_next = h_next.max(h);
            }
            h_next = h_next.min(self.max_step);

            let found = if g1 > 0.0 {
                None
            } else {
                let x0 = *x;
                find_switch(t, tn, g0, g1, |s| sys.guard(s, &dp5_dense(t, hs, &x0, &k, s), m))
            };
            let Some(ts) = found else {
                if !all_finite(&k[6]) {
                    return Err(IntegrationError::NonFinite { t: tn });
                }
                *x = xn;
                k1 = k[6];
                g0 = g1;
                t = tn;
                h = h_next;
                stats.steps += 1;
                continue;
            };
            let xs = if ts == tn {
                stats.steps += 1;
                xn
            } else if ts == t {
                *x
            } else {
                let (_, xs) = dp5_solution(sys, t, ts - t, x, &k1, m);
                stats.evaluations += 5;
                stats.steps += 1;
                if !all_finite(&xs) {
                    return Err(IntegrationError::NonFinite { t: ts });
                }
                xs
            };
            chatter.record(ts, tn)?;
            do_switch(sys, ts, &xs, x, mode, on_switch, &mut stats)?;
            t = ts;
            k1 = sys.derivative(t, x, *mode);
            stats.evaluations += 1;
            if !all_finite(&k1) {
                return Err(IntegrationError::NonFinite { t });
            }
            g0 = sys.guard(t, x, *mode);
            h = h_next;
        }
        self.h = h;
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    /// x' = [x2, -x1].
    struct Oscillator;

    impl HybridSystem<2> for Oscillator {
        type Mode = ();
        fn derivative(&self, _t: f64, x: &Vector2<f64>, _: ()) -> Vector2<f64> {
            Vector2::new(x[1], -x[0])
        }
        fn guard(&self, _t: f64, _x: &Vector2<f64>, _: ()) -> f64 {
            1.0
        }
        fn switch(&self, _t: f64, x: &Vector2<f64>, _: ()) -> ((), Vector2<f64>) {
            ((), *x)
        }
    }

    /// x' = t x, x = x0 exp((t^2 - t0^2) / 2).
    struct TimesT;

    impl HybridSystem<1> for TimesT {
        type Mode = ();
        fn derivative(&self, t: f64, x: &Vector1<f64>, _: ()) -> Vector1<f64> {
            x * t
        }
        fn guard(&self, _t: f64, _x: &Vector1<f64>, _: ()) -> f64 {
            1.0
        }
        fn switch(&self, _t: f64, x: &Vector1<f64>, _: ()) -> ((), Vector1<f64>) {
            ((), *x)
        }
    }

    /// Largest dense-output error over interior points of one DP5 step of length `h` from `t0`,
    /// and the error of the step's end point.
    fn dense_errors<const N: usize, S: HybridSystem<N, Mode = ()>>(
        sys: &S,
        t0: f64,
        x0: SVector<f64, N>,
        h: f64,
        exact: impl Fn(f64) -> SVector<f64, N>,
    ) -> (f64, f64) {
        let k1 = sys.derivative(t0, &x0, ());
        let (k, xn, _, _) = dp5_step(sys, t0, t0 + h, &x0, &k1, ());
        // the interpolant passes through both ends of the step
        assert!((dp5_dense(t0, h, &x0, &k, t0) - x0).norm() <= 1e-15 * x0.norm());
        assert!((dp5_dense(t0, h, &x0, &k, t0 + h) - xn).norm() <= 1e-14 * xn.norm());
        let mid = [0.2, 0.5, 0.8].iter().map(|u| (dp5_dense(t0, h, &x0, &k, t0 + u * h) - exact(t0 + u * h)).norm());
        (mid.fold(0.0, f64::max), (xn - exact(t0 + h)).norm())
    }

    fn observed_orders(e: &[f64]) -> Vec<f64> {
        e.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
    }

    #[test]
    fn dp5_dense_output_is_fourth_order() {
        // a 4th-order continuous extension has a local error O(h^5) inside the step (the step's
        // end point is 5th order, O(h^6) locally)
        let hs = [0.2, 0.1, 0.05, 0.025];
        let t0 = 0.3;
        let osc = |t: f64| Vector2::new((t - t0).cos(), -(t - t0).sin());
        let tx = |t: f64| Vector1::new((0.5 * (t * t - t0 * t0)).exp());
        let cases: [(&str, Vec<(f64, f64)>); 2] = [
            ("oscillator", hs.iter().map(|&h| dense_errors(&Oscillator, t0, Vector2::new(1.0, 0.0), h, osc)).collect()),
            ("x' = t x", hs.iter().map(|&h| dense_errors(&TimesT, t0, Vector1::new(1.0), h, tx)).collect()),
        ];
        for (name, errs) in cases {
            let mid: Vec<f64> = errs.iter().map(|e| e.0).collect();
            let end: Vec<f64> = errs.iter().map(|e| e.1).collect();
            let (pm, pe) = (observed_orders(&mid), observed_orders(&end));
            println!("{name}: dense local errors {mid:?} orders {pm:.2?}; end point orders {pe:.2?}");
            for p in pm {
                assert!((p - 5.0).abs() <= 0.3, "{name}: dense local order {p}");
            }
        }
    }

    #[test]
    fn dp5_error_estimate_is_the_local_error_of_the_embedded_4th_order_solution() {
        let x0 = Vector2::new(1.0, 0.0);
        let mut est = Vec::new();
        for h in [0.2, 0.1, 0.05, 0.025] {
            let k1 = Oscillator.derivative(0.0, &x0, ());
            let (_, x5, e, _) = dp5_step(&Oscillator, 0.0, h, &x0, &k1, ());
            let exact = Vector2::new(h.cos(), -h.sin());
            // x5 - e is the embedded 4th-order solution; x5 is far more accurate
            let err4 = (x5 - e - exact).norm();
            assert!((e.norm() - err4).abs() < 0.05 * err4, "h {h}: estimate {} vs {err4}", e.norm());
            assert!((x5 - exact).norm() < 0.1 * err4, "h {h}");
            est.push(e.norm());
        }
        for p in observed_orders(&est) {
            assert!((p - 5.0).abs() <= 0.3, "estimate order {p} ({est:?})");
        }
    }

    #[test]
    fn hermite_is_exact_for_cubics() {
        let p = |s: f64| Vector1::new(1.0 - 2.0 * s + 0.5 * s * s * s);
        let dp = |s: f64| Vector1::new(-2.0 + 1.5 * s * s);
        let (t, h) = (0.7, 0.3);
        for u in [0.0, 0.1, 0.5, 0.9, 1.0] {
            let s = t + u * h;
            let x = hermite(t, h, &p(t), &dp(t), &p(t + h), &dp(t + h), s);
            assert!((x - p(s)).norm() < 1e-15, "{u}");
        }
    }

    #[test]
    fn root_finder_is_accurate_and_quick() {
        let root = core::f64::consts::FRAC_PI_3;
        let mut calls = 0;
        let mut g = |s: f64| {
            calls += 1;
            s.cos() - 0.5
        };
        let (ga, gb) = (g(0.0), g(2.0));
        let ts = locate_root(&mut g, 0.0, ga, 2.0, gb);
        assert!((ts - root).abs() <= 1e-13 && ts.cos() - 0.5 <= 0.0, "{ts} vs {root}");
        assert!(calls < 20, "{calls} evaluations");

        // a flat (triple) root and a discontinuity still end inside the tolerance
        let mut g = |s: f64| (0.7 - s).powi(3);
        let ts = locate_root(&mut g, 0.0, 0.343, 1.0, -0.027);
        assert!((ts - 0.7).abs() < 1e-4, "{ts}"); // (1e-4)^3 is below double resolution of g
        let mut n = 0;
        let mut g = |s: f64| {
            n += 1;
            if s < 0.3 {
                1.0
            } else {
                -1.0
            }
        };
        let ts = locate_root(&mut g, 0.0, 1.0, 1.0, -1.0);
        assert!((ts - 0.3).abs() <= 1e-13 && ts >= 0.3, "{ts}");
        assert!(n <= 60, "{n}");
    }

    #[test]
    fn find_switch_after_a_switch() {
        // guard slightly negative at the start (just switched), positive inside, negative at the
        // end: the later crossing is found
        let g = |s: f64| s * (0.6 - s) - 1e-16;
        let ts = find_switch(0.0, 1.0, g(0.0), g(1.0), g).unwrap();
        assert!((ts - 0.6).abs() < 1e-12, "{ts}");
        // never positive and falling: switch again at once
        let g = |s: f64| -s;
        assert_eq!(find_switch(0.0, 1.0, -0.0, g(1.0), g), Some(0.0));
        // never positive but rising out of the (round-off) negative region: take the step
        let g = |s: f64| -1e-13 + 1e-14 * s;
        assert_eq!(find_switch(0.0, 1.0, g(0.0), g(1.0), g), None);
        // a root closer to the start than the tolerance: located within the tolerance, mode
        // already invalid there
        let g = |s: f64| 1e-17 - s;
        let ts = find_switch(0.0, 1.0, g(0.0), g(1.0), g).unwrap();
        assert!(ts <= 1e-13 && g(ts) <= 0.0, "{ts}");
        // a root within 1e-15 of the end is a switch at the end (no zero-length rest of step)
        let g = |s: f64| 1.0 - 1e-16 - s;
        assert_eq!(find_switch(0.0, 1.0, g(0.0), g(1.0), g), Some(1.0));
    }

    #[test]
    fn initial_step_is_sane() {
        let dp = DormandPrince::new(1e-8, 1e-8, f64::INFINITY);
        let x = Vector2::new(1.0, 0.0);
        let f0 = Oscillator.derivative(0.0, &x, ());
        let h = dp.initial_step(&Oscillator, 0.0, &x, &f0, (), 10.0);
        // error per step ~ h^5 / 1000 ~ tol  =>  h ~ 0.03
        assert!(h > 1e-3 && h < 0.2, "{h}");
        let dp = DormandPrince::new(1e-8, 1e-8, 1e-4);
        assert_eq!(dp.initial_step(&Oscillator, 0.0, &x, &f0, (), 10.0), 1e-4);
    }
}
