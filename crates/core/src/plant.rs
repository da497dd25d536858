//! The plant: a pure function of (state, input, parameters, contact mode) returning the state
//! derivative. It holds no integrator and does no I/O.

use crate::contact::{ContactState, Wall};
use crate::params::PlantParams;
use crate::{coords, full_model, kinematics, rates, reduced_model, Input, State};

/// Which dynamic model to integrate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// The Lagrangian model of Sec. II-B (eq. 3).
    Full,
    /// The approximated model of Sec. II-C (eqs. 4-6).
    Reduced,
}

/// Model + parameters + wall: everything constant during a run (MuJoCo's "model").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant {
    /// Which model.
    pub model: ModelKind,
    /// Mechanical parameters.
    pub params: PlantParams,
    /// The wall.
    pub wall: Wall,
}

impl Plant {
    /// End-effector penetration delta and its rate at a state.
    #[inline]
    pub fn penetration(&self, x: &State) -> (f64, f64) {
        let (xe, _, xe_dot) = kinematics::effector_x_and_rate(&coords(x), &rates(x), self.params.r, self.params.h);
        (xe - self.wall.x, xe_dot)
    }

    /// Contact force while in the given mode: the smooth branch in contact, zero out of it.
    #[inline]
    pub fn mode_force(&self, x: &State, in_contact: bool) -> f64 {
        if !in_contact {
            return 0.0;
        }
        let (d, dd) = self.penetration(x);
        self.wall.branch_force(d, dd)
    }

    /// State derivative `[q_dot, q_ddot]` with the contact force of the given mode.
    #[inline]
    pub fn derivative(&self, x: &State, u: &Input, in_contact: bool) -> State {
        let f_c = self.mode_force(x, in_contact);
        self.derivative_with_force(x, u, f_c)
    }

    /// State derivative with an explicitly given contact force f_c [N].
    pub fn derivative_with_force(&self, x: &State, u: &Input, f_c: f64) -> State {
        let q = coords(x);
        let qd = rates(x);
        let qdd = match self.model {
            ModelKind::Full => full_model::accelerations(&q, &qd, u, f_c, &self.params),
            ModelKind::Reduced => reduced_model::accelerations(&q, u, f_c, &self.params),
        };
        crate::state_from(&qd, &qdd)
    }

    /// Guard of the contact mode: positive while `in_contact` is the right mode for `x`.
    #[inline]
    pub fn guard(&self, x: &State, in_contact: bool) -> f64 {
        if !self.wall.exists() {
            return 1.0;
        }
        let (d, dd) = self.penetration(x);
        let phi = self.wall.indicator(d, dd);
        if in_contact {
            phi
        } else {
            -phi
        }
    }

    /// The contact mode a state is in when nothing else is known (start of a run).
    pub fn contact_mode(&self, x: &State) -> bool {
        self.wall.exists() && self.guard(x, true) > 0.0
    }

    /// Contact quantities at a state, by the contract's force law (penetration NaN without a wall).
    pub fn contact_state(&self, x: &State) -> ContactState {
        if !self.wall.exists() {
            return ContactState { penetration: f64::NAN, penetration_rate: f64::NAN, force: 0.0, active: false };
        }
        let (d, dd) = self.penetration(x);
        self.wall.state(d, dd)
    }

    /// Total mechanical energy T + U of the full model [J] (used by conservation tests and monitors).
    pub fn energy(&self, x: &State) -> f64 {
        let (q, qd) = (coords(x), rates(x));
        full_model::kinetic_energy(&q, &qd, &self.params) + full_model::potential_energy(&q, &self.params)
    }
}
