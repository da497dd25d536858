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
    /// The mode after the guard of `mode` crossed zero at `(t, x)`, and the state after the
    /// switch (identity for contact; a velocity reversal for a bouncing ball).
    fn switch(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> (Self::Mode, SVector<f64, N>);
}

/// A located mode switch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Switch<M> {
    /// Time of the switch [s].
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
        /// time [s]
        t: f64,
    },
    /// The adaptive step fell below its minimum.
    #[error("step size collapsed to {h:e} s at t = {t} s")]
    StepSizeCollapse {
        /// time [s]
        t: f64,
        /// step [s]
        h: f64,
    },
    /// Too many switches inside one step (chatter).
    #[error("{count} mode switches inside one step at t = {t} s (chatter)")]
    Chatter {
        /// time [s]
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
    /// Step h [s].
    pub step: f64,
}

/// Adaptive Dormand-Prince 5(4) with its 4th-order dense output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DormandPrince {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step [s].
    pub max_step: f64,
    /// Smallest step before giving up [s].
    pub min_step: f64,
    /// Current step proposal [s] (carried from one `advance` to the next).
    pub h: f64,
}
