//! The joints' end stops in the integrated system (`[plant] joint_stops = true`,
//! [`aeroarm_core::stops`]): a run with stops steps [`WithStops`], the held-input system of its
//! family with the stops' generalized forces added to the joints' inputs, whose mode is
//! `(in contact, stop mode)` and whose guard is the smaller of the wall's and the stops' guards,
//! so that the integrators locate a stop's onset or release inside a step exactly as they locate
//! the wall's. Without stops a run steps the family's system as before (the same bits).

use crate::integrate::{HybridSystem, IntegrationError, Integrator, Stats, Switch};
use aeroarm_core::contact::NormalForceLaw;
use aeroarm_core::stops::{JointStops, StopMode};
use nalgebra::SVector;

// The stops' scenario keys are read with the rest of a scenario (`scenario::stop_keys`); their
// public name stays here.
pub use crate::scenario::stop_keys::StopKeys;

/// A held-input system (`HybridSystem<N>` with the wall's mode) whose `J` prismatic joints can
/// take extra generalized forces: what [`WithStops`] wraps.
pub trait JointForced<const N: usize, const J: usize>: HybridSystem<N, Mode = bool> + Sized {
    /// The joints' positions and rates \[m, m/s\] in the state.
    fn joints(x: &SVector<f64, N>) -> ([f64; J], [f64; J]);
    /// The same system with `f` \[N\] added to the joints' held input forces.
    fn with_joint_forces(&self, f: &[f64; J]) -> Self;
}

/// A held-input system with end stops on its joints.
pub struct WithStops<'a, S, const J: usize> {
    /// The family's held-input system (plant, input, loads, wall motion).
    pub inner: S,
    /// The stops.
    pub stops: &'a JointStops<J>,
}

impl<const N: usize, const J: usize, S: JointForced<N, J>> HybridSystem<N> for WithStops<'_, S, J> {
    type Mode = (bool, StopMode);
    #[inline]
    fn derivative(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> SVector<f64, N> {
        let (d, dd) = S::joints(x);
        self.inner.with_joint_forces(&self.stops.forces(&d, &dd, mode.1)).derivative(t, x, mode.0)
    }
    #[inline]
    fn guard(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> f64 {
        let (d, dd) = S::joints(x);
        self.inner.guard(t, x, mode.0).min(self.stops.guard(&d, &dd, mode.1))
    }
    #[inline]
    fn derivative_and_guard(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> (SVector<f64, N>, f64) {
        let (d, dd) = S::joints(x);
        let (dx, g) =
            self.inner.with_joint_forces(&self.stops.forces(&d, &dd, mode.1)).derivative_and_guard(t, x, mode.0);
        (dx, g.min(self.stops.guard(&d, &dd, mode.1)))
    }
    /// The wall's mode or one joint's stop switches: the one whose guard is the smaller.
    fn switch(&self, t: f64, x: &SVector<f64, N>, mode: Self::Mode) -> (Self::Mode, SVector<f64, N>) {
        let (d, dd) = S::joints(x);
        if self.inner.guard(t, x, mode.0) <= self.stops.guard(&d, &dd, mode.1) {
            let (contact, x1) = self.inner.switch(t, x, mode.0);
            ((contact, mode.1), x1)
        } else {
            ((mode.0, self.stops.switch(&d, &dd, mode.1)), *x)
        }
    }
}

/// `integrator.advance` over `[t0, t1]` of `sys`, with `stops` when there are some: the wall's
/// mode is `in_contact`, the stops' `stop_mode`; `on_switch` hears the wall's switches only (a
/// stop's onset or release is not a contact with the wall).
#[allow(clippy::too_many_arguments)]
pub fn advance_with_stops<const N: usize, const J: usize, S: JointForced<N, J>, I: Integrator>(
    integrator: &mut I,
    sys: S,
    stops: &JointStops<J>,
    (t0, t1): (f64, f64),
    x: &mut SVector<f64, N>,
    in_contact: &mut bool,
    stop_mode: &mut StopMode,
    on_switch: &mut dyn FnMut(Switch<bool>),
) -> Result<Stats, IntegrationError> {
    let sys = WithStops { inner: sys, stops };
    let mut mode = (*in_contact, *stop_mode);
    let mut wall_switch = |s: Switch<(bool, StopMode)>| {
        if s.from.0 != s.to.0 {
            on_switch(Switch { t: s.t, from: s.from.0, to: s.to.0 });
        }
    };
    let r = integrator.advance(&sys, t0, t1, x, &mut mode, &mut wall_switch);
    (*in_contact, *stop_mode) = mode;
    r
}

impl<L: NormalForceLaw> JointForced<10, 2> for crate::engine::Held<'_, aeroarm_core::family::Planar, L> {
    #[inline]
    fn joints(x: &aeroarm_core::planar::State) -> ([f64; 2], [f64; 2]) {
        use aeroarm_core::planar::idx;
        ([x[idx::D_M], x[idx::D_E]], [x[idx::RATE + idx::D_M], x[idx::RATE + idx::D_E]])
    }
    #[inline]
    fn with_joint_forces(&self, f: &[f64; 2]) -> Self {
        let mut input = self.input;
        input.f_m += f[0];
        input.f_e += f[1];
        Self { input, ..*self }
    }
}

impl<L: NormalForceLaw> JointForced<19, 3> for crate::engine::Held<'_, aeroarm_core::family::Spatial, L> {
    #[inline]
    fn joints(x: &aeroarm_core::spatial::State3) -> ([f64; 3], [f64; 3]) {
        use aeroarm_core::spatial::idx3::{JOINTS, JOINT_RATES};
        ([x[JOINTS], x[JOINTS + 1], x[JOINTS + 2]], [x[JOINT_RATES], x[JOINT_RATES + 1], x[JOINT_RATES + 2]])
    }
    #[inline]
    fn with_joint_forces(&self, f: &[f64; 3]) -> Self {
        let mut input = self.input;
        input.f_m += f[0];
        input.f_l += f[1];
        input.f_e += f[2];
        Self { input, ..*self }
    }
}

/// The multirotor's joints: revolute (the stop's `k` in N m/rad, its force a torque) or prismatic
/// (N/m), every actuated joint (the unused ones carry no stroke).
impl<L: NormalForceLaw> JointForced<{ aeroarm_core::multirotor::idx::N }, { aeroarm_core::multirotor::MAX_JOINTS }>
    for crate::engine::Held<'_, aeroarm_core::family::Multirotor, L>
{
    #[inline]
    fn joints(x: &aeroarm_core::multirotor::StateMr) -> ([f64; 8], [f64; 8]) {
        use aeroarm_core::multirotor::idx::{JOINTS, JOINT_RATES};
        let mut q = [0.0; 8];
        let mut qd = [0.0; 8];
        for j in 0..8 {
            q[j] = x[JOINTS + j];
            qd[j] = x[JOINT_RATES + j];
        }
        (q, qd)
    }
    #[inline]
    fn with_joint_forces(&self, f: &[f64; 8]) -> Self {
        let mut input = self.input;
        for (u, f) in input[aeroarm_core::multirotor::MAX_ROTORS..].iter_mut().zip(f) {
            *u += f;
        }
        Self { input, ..*self }
    }
}
