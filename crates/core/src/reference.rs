//! Reference signals with analytic derivatives up to third order.

use core::f64::consts::TAU;

/// A knot `(t, v)` of a quintic knot list.
pub type Knot = [f64; 2];

/// Value and first three time derivatives of a signal at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// v
    pub value: f64,
    /// dv/dt
    pub d1: f64,
    /// d^2v/dt^2
    pub d2: f64,
    /// d^3v/dt^3
    pub d3: f64,
}

/// A sine `offset + amplitude sin(2 pi frequency t + phase)`. With the `serde` feature, written
/// as `{ offset, amplitude, frequency, phase }` (`offset` and `phase` default to 0).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Sine {
    /// Offset [unit of the signal].
    #[cfg_attr(feature = "serde", serde(default))]
    pub offset: f64,
    /// Amplitude [unit of the signal].
    pub amplitude: f64,
    /// Frequency \[Hz\].
    pub frequency: f64,
    /// Phase \[rad\].
    #[cfg_attr(feature = "serde", serde(default))]
    pub phase: f64,
}

impl Sine {
    /// Non-finite offset, amplitude or phase, negative frequency.
    pub fn problems(&self, report: &mut impl FnMut(crate::params::Problem)) {
        use crate::params::{finite, non_negative};
        finite("offset", None, self.offset, report);
        finite("amplitude", None, self.amplitude, report);
        non_negative("frequency", None, self.frequency, report);
        finite("phase", None, self.phase, report);
    }
}

/// A scalar reference signal. Knot lists borrow their knots, so the core needs no allocator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Signal<'a> {
    /// A constant.
    Constant(f64),
    /// Knots `[[t0, v0], [t1, v1], ...]` with strictly increasing times: v0 before t0, the last
    /// value after the last knot, and between knots the quintic blend
    /// `v = v0 + (v1 - v0)(10 s^3 - 15 s^4 + 6 s^5)`, `s = (t - t0)/(t1 - t0)`
    /// (zero velocity and acceleration at every knot).
    Knots(&'a [Knot]),
    /// A sine.
    Sine(Sine),
}

impl Signal<'_> {
    /// Value and derivatives at time t \[s\].
    pub fn sample(&self, t: f64) -> Sample {
        match *self {
            Signal::Constant(v) => Sample { value: v, ..Sample::default() },
            Signal::Sine(s) => {
                let w = TAU * s.frequency;
                let (sn, cs) = libm::sincos(w * t + s.phase);
                let a = s.amplitude;
                Sample { value: s.offset + a * sn, d1: a * w * cs, d2: -a * w * w * sn, d3: -a * w * w * w * cs }
            }
            Signal::Knots(k) => knots_sample(k, t),
        }
    }

    /// The largest |second derivative| over all time (used by the paper's conditions).
    /// Exact for constants, sines and knot lists (the quintic's peak |p''| is 10/sqrt(3)).
    pub fn max_abs_d2(&self) -> f64 {
        match *self {
            Signal::Constant(_) => 0.0,
            Signal::Sine(s) => libm::fabs(s.amplitude) * (TAU * s.frequency) * (TAU * s.frequency),
            Signal::Knots(k) => k
                .windows(2)
                .map(|w| {
                    10.0 / libm::sqrt(3.0) * libm::fabs(w[1][1] - w[0][1]) / ((w[1][0] - w[0][0]) * (w[1][0] - w[0][0]))
                })
                .fold(0.0, f64::max),
        }
    }

    /// The largest |third derivative| over all time (the jerk bound of Prop. 3, eq. 23's
    /// `|d_e^(3)*|_inf`). Exact for constants, sines (`|a| w^3`) and knot lists: the quintic's
    /// `p'''(s) = 60 - 360 s + 360 s^2` peaks in magnitude at the knots (`|p'''| = 60`, a jump
    /// from zero: the jerk is bounded but not continuous there).
    pub fn max_abs_d3(&self) -> f64 {
        match *self {
            Signal::Constant(_) => 0.0,
            Signal::Sine(s) => {
                let w = TAU * s.frequency;
                libm::fabs(s.amplitude) * w * w * w
            }
            Signal::Knots(k) => k
                .windows(2)
                .map(|w| {
                    let dt = w[1][0] - w[0][0];
                    60.0 * libm::fabs(w[1][1] - w[0][1]) / (dt * dt * dt)
                })
                .fold(0.0, f64::max),
        }
    }

    /// Whether the signal never changes (a constant, a zero-amplitude or zero-frequency sine, or
    /// a knot list whose values are all equal).
    pub fn is_constant(&self) -> bool {
        match *self {
            Signal::Constant(_) => true,
            Signal::Sine(s) => s.amplitude == 0.0 || s.frequency == 0.0,
            Signal::Knots(k) => k.windows(2).all(|w| w[0][1] == w[1][1]),
        }
    }
}

fn knots_sample(k: &[Knot], t: f64) -> Sample {
    let constant = |v: f64| Sample { value: v, ..Sample::default() };
    match k {
        [] => constant(0.0),
        [first, ..] if t <= first[0] => constant(first[1]),
        [.., last] if t >= last[0] => constant(last[1]),
        _ => {
            // first knot strictly after t; knots are strictly increasing (validated at load)
            let i = k.partition_point(|kn| kn[0] <= t);
            let ([t0, v0], [t1, v1]) = (k[i - 1], k[i]);
            let dt = t1 - t0;
            let s = (t - t0) / dt;
            let dv = v1 - v0;
            let (s2, s3) = (s * s, s * s * s);
            let p = 10.0 * s3 - 15.0 * s2 * s2 + 6.0 * s3 * s2;
            let p1 = 30.0 * s2 - 60.0 * s3 + 30.0 * s2 * s2;
            let p2 = 60.0 * s - 180.0 * s2 + 120.0 * s3;
            let p3 = 60.0 - 360.0 * s + 360.0 * s2;
            Sample { value: v0 + dv * p, d1: dv * p1 / dt, d2: dv * p2 / (dt * dt), d3: dv * p3 / (dt * dt * dt) }
        }
    }
}

/// The references of Sec. III: UAV position x*, y* and joint positions d_m*, d_e*; plus the
/// contact-force set point f_c* of the force-regulating laws (an extension: the paper's laws
/// ignore it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<'a> {
    /// x* \[m\]
    pub x: Signal<'a>,
    /// y* \[m\]
    pub y: Signal<'a>,
    /// d_m* \[m\]
    pub d_m: Signal<'a>,
    /// d_e* \[m\]
    pub d_e: Signal<'a>,
    /// f_c*: contact-force set point along the wall normal \[N\] (`[reference] f_c`, default 0).
    pub f_c: Signal<'a>,
}

/// All reference samples at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceSample {
    /// x*
    pub x: Sample,
    /// y*
    pub y: Sample,
    /// d_m*
    pub d_m: Sample,
    /// d_e*
    pub d_e: Sample,
    /// f_c* \[N\] (0 unless a force set point is configured)
    pub f_c: Sample,
}

/// A reference generator: what the controller is asked to follow, sampled at any time. The
/// shipped [`Reference`] (four [`Signal`]s) implements it; a planner, a teleoperation input or a
/// recorded trajectory can too.
pub trait ReferenceSignal {
    /// The reference sample (values and time derivatives) at time `t` \[s\].
    fn sample(&self, t: f64) -> ReferenceSample;

    /// An upper bound on `|[dd_e*, dd_m*]|_inf` over the run [m/s^2], for Prop. 1's and
    /// Prop. 3's bounds; NaN (the default) when the generator cannot say.
    fn arm_accel_bound(&self) -> f64 {
        f64::NAN
    }
}

impl ReferenceSignal for Reference<'_> {
    #[inline]
    fn sample(&self, t: f64) -> ReferenceSample {
        Reference::sample(self, t)
    }
    fn arm_accel_bound(&self) -> f64 {
        Reference::arm_accel_bound(self)
    }
}

impl Reference<'_> {
    /// Sample every signal at time t \[s\].
    pub fn sample(&self, t: f64) -> ReferenceSample {
        ReferenceSample {
            x: self.x.sample(t),
            y: self.y.sample(t),
            d_m: self.d_m.sample(t),
            d_e: self.d_e.sample(t),
            f_c: self.f_c.sample(t),
        }
    }

    /// An upper bound on `|[dd_e*, dd_m*]|_inf` (Prop. 1, eq. 23) [m/s^2]: the hypot of the two
    /// joints' peak accelerations. It is exact when at most one joint reference moves (or both
    /// peak at the same instant); otherwise the true sup of the vector norm may be smaller, so
    /// conditions using it are conservative.
    pub fn arm_accel_bound(&self) -> f64 {
        libm::hypot(self.d_e.max_abs_d2(), self.d_m.max_abs_d2())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn check_derivatives(sig: &Signal, ts: &[f64]) {
        let h = 1e-5;
        for &t in ts {
            let s = sig.sample(t);
            let (p, m) = (sig.sample(t + h), sig.sample(t - h));
            assert_relative_eq!(s.d1, (p.value - m.value) / (2.0 * h), epsilon = 1e-6, max_relative = 1e-6);
            assert_relative_eq!(s.d2, (p.d1 - m.d1) / (2.0 * h), epsilon = 1e-6, max_relative = 1e-6);
            assert_relative_eq!(s.d3, (p.d2 - m.d2) / (2.0 * h), epsilon = 1e-5, max_relative = 1e-6);
        }
    }

    #[test]
    fn knot_list_follows_the_contract_and_is_smooth() {
        let k = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]];
        let sig = Signal::Knots(&k);
        assert_eq!(sig.sample(-1.0).value, 0.05);
        assert_eq!(sig.sample(50.0).value, 0.20);
        assert_relative_eq!(sig.sample(35.0).value, 0.125, epsilon = 1e-15);
        let s = sig.sample(32.0);
        let sn = 0.2f64;
        assert_relative_eq!(
            s.value,
            0.05 + 0.15 * (10.0 * sn.powi(3) - 15.0 * sn.powi(4) + 6.0 * sn.powi(5)),
            epsilon = 1e-15
        );
        // zero velocity and acceleration at knots
        let at = sig.sample(40.0 - 1e-12);
        assert!(at.d1.abs() < 1e-9 && at.d2.abs() < 1e-9);
        check_derivatives(&sig, &[31.0, 33.3, 37.0, 39.5]);
        // the analytic bound on |d2| is attained near s = 1/2 -/+ 1/(2 sqrt 3)
        let peak = (0..10000).map(|i| sig.sample(30.0 + i as f64 * 1e-3).d2.abs()).fold(0.0, f64::max);
        assert_relative_eq!(peak, sig.max_abs_d2(), max_relative = 1e-6);
    }

    #[test]
    fn sine_derivatives_are_analytic() {
        let sig = Signal::Sine(Sine { offset: 0.1, amplitude: 0.05, frequency: 0.2, phase: 0.3 });
        assert_relative_eq!(sig.sample(0.0).value, 0.1 + 0.05 * 0.3f64.sin(), epsilon = 1e-15);
        check_derivatives(&sig, &[0.0, 0.7, 3.1]);
        assert_relative_eq!(sig.max_abs_d2(), 0.05 * (TAU * 0.2).powi(2), epsilon = 1e-15);
        assert_relative_eq!(sig.max_abs_d3(), 0.05 * (TAU * 0.2).powi(3), epsilon = 1e-15);
        let peak = (0..20000).map(|i| sig.sample(i as f64 * 1e-3).d3.abs()).fold(0.0, f64::max);
        assert_relative_eq!(peak, sig.max_abs_d3(), max_relative = 1e-6);
        assert!(!sig.is_constant());
        assert!(Signal::Sine(Sine { offset: 0.1, amplitude: 0.05, frequency: 0.0, phase: 0.3 }).is_constant());
    }

    #[test]
    fn jerk_bound_of_a_knot_list_is_its_peak_over_every_segment() {
        // two segments: the second, faster one sets both bounds
        let k = [[0.0, 0.0], [10.0, 1.0], [12.0, 0.5]];
        let sig = Signal::Knots(&k);
        let peak =
            |d: fn(Sample) -> f64| (0..1_200_000).map(|i| d(sig.sample(i as f64 * 1e-5)).abs()).fold(0.0, f64::max);
        assert_relative_eq!(sig.max_abs_d3(), 60.0 * 0.5 / 8.0, epsilon = 1e-15);
        assert_relative_eq!(peak(|s| s.d3), sig.max_abs_d3(), max_relative = 1e-3);
        assert_relative_eq!(peak(|s| s.d2), sig.max_abs_d2(), max_relative = 1e-6);
        assert!(!sig.is_constant());
        assert!(Signal::Knots(&[[0.0, 0.2], [5.0, 0.2]]).is_constant());
        assert!(Signal::Constant(3.0).is_constant());
        let refs = Reference {
            x: Signal::Constant(0.0),
            y: Signal::Constant(1.0),
            d_m: sig,
            d_e: Signal::Knots(&k[..2]),
            f_c: Signal::Constant(0.0),
        };
        assert_relative_eq!(
            refs.arm_accel_bound(),
            sig.max_abs_d2().hypot(10.0 / 3f64.sqrt() / 100.0),
            epsilon = 1e-15
        );
    }
}
