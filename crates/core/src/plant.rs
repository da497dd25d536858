//! The plant: a pure function of (state, input, parameters, contact mode) returning the state
//! derivative. It holds no integrator and does no I/O.

use crate::contact::{ContactState, Wall};
use crate::params::PlantParams;
use crate::{coords, full_model, kinematics, rates, reduced_model, Input, State};

/// External (disturbance) forces in the inertial frame [N].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExternalForces {
    /// Force at the UAV c.g. (wind, gusts).
    pub uav: [f64; 2],
    /// Force at the end effector (a push, a pulse).
    pub effector: [f64; 2],
}

impl ExternalForces {
    /// No external force.
    pub const ZERO: Self = Self { uav: [0.0; 2], effector: [0.0; 2] };
}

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
        if self.wall.friction.exists() {
            return self.derivative_loaded(x, u, in_contact, &ExternalForces::ZERO);
        }
        let f_c = self.mode_force(x, in_contact);
        self.derivative_with_force(x, u, f_c)
    }

    /// State derivative with the contact (and friction) forces of the given mode plus external
    /// disturbance forces.
    pub fn derivative_loaded(&self, x: &State, u: &Input, in_contact: bool, ext: &ExternalForces) -> State {
        let (q, qd) = (coords(x), rates(x));
        let mut fe = ext.effector;
        if in_contact {
            let f = kinematics::Frame::new(&q, self.params.r, self.params.h);
            let v = kinematics::point_jacobian(&f, f.b, true) * qd;
            let pe_x = q[0] + f.c * f.b - f.s * f.a;
            let f_c = self.wall.branch_force(pe_x - self.wall.x, v.x);
            fe[0] -= f_c;
            fe[1] += self.wall.friction.force(f_c, v.y);
        }
        let qdd = match self.model {
            ModelKind::Full => full_model::accelerations_loaded(&q, &qd, u, fe, ext.uav, &self.params),
            ModelKind::Reduced => reduced_model::accelerations_loaded(&q, u, fe, ext.uav, &self.params),
        };
        crate::state_from(&qd, &qdd)
    }

    /// The full model's parameter-only solver data (`None` for the reduced model or parameters
    /// outside the closed-form solver's range), to build once per run for
    /// [`Plant::derivative_with_solver`].
    pub fn solver(&self) -> Option<full_model::BodyFrameSolver> {
        match self.model {
            ModelKind::Full => full_model::BodyFrameSolver::new(&self.params),
            ModelKind::Reduced => None,
        }
    }

    /// [`Plant::derivative`] with the full model's solver built beforehand (from
    /// [`Plant::solver`] of this plant): the same derivative, without the per-evaluation work
    /// that depends on the parameters only.
    #[inline]
    pub fn derivative_with_solver(
        &self,
        x: &State,
        u: &Input,
        in_contact: bool,
        solver: Option<&full_model::BodyFrameSolver>,
    ) -> State {
        match solver {
            Some(sv) if self.model == ModelKind::Full && !self.wall.friction.exists() => {
                let f_c = self.mode_force(x, in_contact);
                let (q, qd) = (coords(x), rates(x));
                crate::state_from(&qd, &sv.accelerations(&q, &qd, u, f_c, &self.params))
            }
            _ => self.derivative(x, u, in_contact),
        }
    }

    /// State derivative with an explicitly given contact force f_c [N].
    #[inline]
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

    /// Tangential friction force on the end effector at a state [N] (0 out of contact).
    pub fn friction_force(&self, x: &State) -> f64 {
        if !self.wall.friction.exists() || !self.wall.exists() {
            return 0.0;
        }
        let (q, qd) = (coords(x), rates(x));
        let f = kinematics::Frame::new(&q, self.params.r, self.params.h);
        let vy = (kinematics::point_jacobian(&f, f.b, true) * qd).y;
        self.wall.friction.force(self.contact_state(x).force, vy)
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
