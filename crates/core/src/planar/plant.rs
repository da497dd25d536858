//! The plant: a pure function of (state, input, loads, parameters, contact mode) returning the
//! state derivative. It holds no integrator, no clock and does no I/O: a moving wall is handed to
//! it at the current instant ([`Plant::with_wall_at`]) by whoever steps it.

use crate::contact::{ContactLaw, ContactState, NormalForceLaw, Wall};
use crate::params::PlantParams;
use crate::planar::{coords, full_model, kinematics, rates, reduced_model, Input, State};

/// The generalized loads acting on the plant besides its inputs `u = [T, F, f_m, f_e]`:
/// external point forces, inertial frame \[N\]. (The wall's normal force f_c and its friction are
/// not loads here: the plant computes them from the state in the given contact mode.)
///
/// In the full model a force F at a point p(q) enters as the generalized force `J_p(q)^T F`
/// (see [`crate::planar::full_model`]); in the reduced model the effector force acts on the arm joints
/// and the c.g. force on the UAV's translation (see [`crate::planar::reduced_model`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads {
    /// Force at the UAV c.g. `[F_x, F_y]` \[N\], inertial frame (wind, gusts). No moment about the
    /// c.g.
    pub uav: [f64; 2],
    /// Force at the end effector O_e `[F_x, F_y]` \[N\], inertial frame (a push, a pulse), added
    /// to the wall's `[-f_c, f_t]`.
    pub effector: [f64; 2],
}

impl Loads {
    /// No external force.
    pub const ZERO: Self = Self { uav: [0.0; 2], effector: [0.0; 2] };
}

/// Which dynamic model to integrate (`plant.model`: `"full"` or `"reduced"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ModelKind {
    /// The Lagrangian model of Sec. II-B (eq. 3).
    #[default]
    Full,
    /// The approximated model of Sec. II-C (eqs. 4-6).
    Reduced,
}

impl ModelKind {
    /// The name as written in a scenario file.
    pub fn as_str(self) -> &'static str {
        match self {
            ModelKind::Full => "full",
            ModelKind::Reduced => "reduced",
        }
    }
}

/// Model + parameters + wall: the true plant, constant during a run. `L` is the wall's normal
/// force law: the shipped [`ContactLaw`] or any [`NormalForceLaw`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant<L = ContactLaw> {
    /// Which model.
    pub model: ModelKind,
    /// Mechanical parameters.
    pub params: PlantParams,
    /// The wall.
    pub wall: Wall<L>,
}

impl<L> Plant<L> {
    /// The same plant with another wall law (same position, unilaterality, friction).
    pub fn with_contact_law<M>(self, law: M) -> Plant<M> {
        Plant { model: self.model, params: self.params, wall: self.wall.with_law(law) }
    }

    /// The same plant with the wall's surface at `x_bar` \[m\] moving at `x_bar_dot` \[m/s\]:
    /// a moving wall at one instant (see [`Wall::at`]). The plant itself has no clock; the
    /// runner calls this with the wall's signal at the time it evaluates the plant.
    #[inline]
    pub fn with_wall_at(self, x_bar: f64, x_bar_dot: f64) -> Self {
        Plant { wall: self.wall.at(x_bar, x_bar_dot), ..self }
    }
}

impl<L: NormalForceLaw> Plant<L> {
    /// End-effector penetration `delta = x_e - x_bar` \[m\] and its rate
    /// `delta_dot = x_e_dot - x_bar_dot` \[m/s\] (relative to the wall, [`Wall::penetration`]) at a
    /// state.
    #[inline]
    pub fn penetration(&self, x: &State) -> (f64, f64) {
        let (xe, _, xe_dot) = kinematics::effector_x_and_rate(&coords(x), &rates(x), self.params.r, self.params.h);
        self.wall.penetration(xe, xe_dot)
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

    /// State derivative `[q_dot, q_ddot]` [m/s, rad/s, m/s^2, rad/s^2] in the given contact mode,
    /// under the external `loads`.
    ///
    /// In contact the wall's force acts on the end effector: the smooth branch of its normal law
    /// at the penetration `x_e - x_bar` and its rate relative to the wall `x_e_dot - x_bar_dot`,
    /// `f_c` along -x, and the friction `f_t(f_c, y_e_dot)` along y (with friction); out of contact
    /// neither. The total effector force `loads.effector + [-f_c, f_t]` and `loads.uav` go to the
    /// model's closed-form solve ([`full_model::BodyFrameSolver::accelerations`] or
    /// [`reduced_model::accelerations`]): every load takes the same fast path.
    ///
    /// `loads: None` says there is no external load at all (no disturbance model in the run): with
    /// a frictionless wall the solve then takes the normal force alone
    /// ([`full_model::BodyFrameSolver::accelerations_normal`], the same numbers as
    /// `Some(&Loads::ZERO)` with fewer flops on the step's critical chain).
    ///
    /// `solver` is the full model's parameter-only data from [`Plant::solver`] of this plant,
    /// built once per run; `None` gives the same derivative (to round-off), recomputing it per
    /// evaluation ([`full_model::accelerations`]). Without loads and friction the result is bit
    /// for bit the paper's model with the normal force alone.
    #[inline]
    pub fn derivative(
        &self,
        x: &State,
        u: &Input,
        in_contact: bool,
        loads: Option<&Loads>,
        solver: Option<&full_model::BodyFrameSolver>,
    ) -> State {
        self.evaluate::<false>(x, u, in_contact, loads, solver).0
    }

    /// [`Plant::derivative`] and [`Plant::guard`] at the same state, sharing one `sincos` and the
    /// contact kinematics: bit for bit the two of them. An RK4 step's guard at its end state is
    /// taken with the next step's first stage there.
    #[inline]
    pub fn derivative_and_guard(
        &self,
        x: &State,
        u: &Input,
        in_contact: bool,
        loads: Option<&Loads>,
        solver: Option<&full_model::BodyFrameSolver>,
    ) -> (State, f64) {
        self.evaluate::<true>(x, u, in_contact, loads, solver)
    }

    /// The derivative and, with `GUARD`, the guard (else 0): one `sincos` of theta for the
    /// contact kinematics and the closed-form solve, the same expressions as the separate
    /// functions (kinematics::effector_x_and_rate, BodyFrameSolver::accelerations*, ...).
    #[inline(always)]
    fn evaluate<const GUARD: bool>(
        &self,
        x: &State,
        u: &Input,
        in_contact: bool,
        loads: Option<&Loads>,
        solver: Option<&full_model::BodyFrameSolver>,
    ) -> (State, f64) {
        let (q, qd) = (coords(x), rates(x));
        let (s, c) = libm::sincos(q[crate::planar::idx::THETA]);
        let wall = self.wall.exists();
        // the end effector's x, x_dot, y_dot (only what is used is computed)
        let (xe, xe_dot, ye_dot) = kinematics::effector_x_and_velocity_sc(s, c, &q, &qd, self.params.r, self.params.h);
        let (d, dd) = self.wall.penetration(xe, xe_dot);
        let guard = if GUARD && wall {
            let phi = self.wall.indicator(d, dd);
            if in_contact {
                phi
            } else {
                -phi
            }
        } else {
            1.0
        };
        let loads = match loads {
            Some(l) => l,
            None if self.wall.friction.exists() => &Loads::ZERO,
            None => {
                // the paper's case: the wall's normal force is the only load
                let f_c = if in_contact { self.wall.branch_force(d, dd) } else { 0.0 };
                let qdd = match (self.model, solver) {
                    (ModelKind::Full, Some(sv)) => return self.normal_full_tail(sv, s, c, &q, &qd, u, f_c, guard),
                    (ModelKind::Full, None) => {
                        full_model::accelerations(&q, &qd, u, [-f_c, 0.0], [0.0; 2], &self.params)
                    }
                    (ModelKind::Reduced, _) => {
                        reduced_model::accelerations_sc(s, c, &q, u, [-f_c, 0.0], [0.0; 2], &self.params)
                    }
                };
                return (crate::planar::state_from(&qd, &qdd), guard);
            }
        };
        let mut fe = loads.effector;
        if in_contact {
            let f_c = self.wall.branch_force(d, dd);
            fe[0] -= f_c;
            if self.wall.friction.exists() {
                fe[1] += self.wall.friction.force(f_c, ye_dot);
            }
        }
        let qdd = match (self.model, solver) {
            (ModelKind::Full, Some(sv)) => sv.accelerations_sc(s, c, &q, &qd, u, fe, loads.uav, &self.params),
            (ModelKind::Full, None) => full_model::accelerations(&q, &qd, u, fe, loads.uav, &self.params),
            (ModelKind::Reduced, _) => reduced_model::accelerations_sc(s, c, &q, u, fe, loads.uav, &self.params),
        };
        (crate::planar::state_from(&qd, &qdd), guard)
    }

    /// [`Plant::derivative`] (and, with `GUARD`, [`Plant::guard`]) in the paper's case, the
    /// hot path of a run: the full model with its prebuilt `solver`, no external load, no wall
    /// friction (the caller checks: [`Plant::is_paper_case`]). The same code as the general
    /// function's branch for that case, so the same bits; without its branches on the model,
    /// the loads and the friction.
    #[inline(always)]
    pub fn derivative_paper<const GUARD: bool>(
        &self,
        sv: &full_model::BodyFrameSolver,
        x: &State,
        u: &Input,
        in_contact: bool,
    ) -> (State, f64) {
        let (q, qd) = (coords(x), rates(x));
        let (s, c) = libm::sincos(q[crate::planar::idx::THETA]);
        let (xe, xe_dot, _) = kinematics::effector_x_and_velocity_sc(s, c, &q, &qd, self.params.r, self.params.h);
        let (d, dd) = self.wall.penetration(xe, xe_dot);
        let guard = if GUARD && self.wall.exists() {
            let phi = self.wall.indicator(d, dd);
            if in_contact {
                phi
            } else {
                -phi
            }
        } else {
            1.0
        };
        let f_c = if in_contact { self.wall.branch_force(d, dd) } else { 0.0 };
        self.normal_full_tail(sv, s, c, &q, &qd, u, f_c, guard)
    }

    /// Whether [`Plant::derivative_paper`] applies with these loads: the full model (its solver
    /// given), no load, a frictionless wall.
    #[inline]
    pub fn is_paper_case(&self, loads: Option<&Loads>, solver: Option<&full_model::BodyFrameSolver>) -> bool {
        self.model == ModelKind::Full && solver.is_some() && loads.is_none() && !self.wall.friction.exists()
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn normal_full_tail(
        &self,
        sv: &full_model::BodyFrameSolver,
        s: f64,
        c: f64,
        q: &crate::planar::Coords,
        qd: &crate::planar::Coords,
        u: &Input,
        f_c: f64,
        guard: f64,
    ) -> (State, f64) {
        let qdd = sv.accelerations_normal_sc(s, c, q, qd, u, f_c, &self.params);
        (crate::planar::state_from(qd, &qdd), guard)
    }

    /// The full model's parameter-only solver data (`None` for the reduced model or parameters
    /// outside the closed-form solver's range), to build once per run for
    /// [`Plant::derivative`].
    pub fn solver(&self) -> Option<full_model::BodyFrameSolver> {
        match self.model {
            ModelKind::Full => full_model::BodyFrameSolver::new(&self.params),
            ModelKind::Reduced => None,
        }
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

    /// Tangential friction force on the end effector at a state \[N\] (0 out of contact).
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

    /// Total mechanical energy T + U of the full model \[J\] (used by conservation tests and monitors).
    pub fn energy(&self, x: &State) -> f64 {
        let (q, qd) = (coords(x), rates(x));
        full_model::kinetic_energy(&q, &qd, &self.params) + full_model::potential_energy(&q, &self.params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ContactLaw, Friction};
    use crate::planar::kinematics::{jacobian, p_e};
    use proptest::prelude::*;

    fn plant(model: ModelKind, p: PlantParams, friction: Friction) -> Plant {
        let law = ContactLaw::KelvinVoigt { stiffness: 800.0, damping: 12.0 };
        Plant { model, params: p, wall: Wall { x: 0.9, velocity: 0.0, law, unilateral: true, friction } }
    }

    /// The wall's moment on the normal-force fast path (issue 23 item 11): with no input, no
    /// damping and an undamped Kelvin-Voigt wall (its smooth branch `f_c = k delta` held on), the
    /// fast path ([`full_model::BodyFrameSolver::accelerations_normal`]: loads `None`, solver
    /// given) must conserve `T + U + k delta^2 / 2`, and the angular momentum about the origin,
    /// `L = sum m_i p_i x v_i + I theta_dot`, must change at the external moment,
    /// `dL/dt = sum p_i x m_i g + p_e x [-f_c, 0]`. Both fail if the wall's generalized force on
    /// theta is left out or has the wrong lever arm. The body tilted, d_m != h, every rate nonzero.
    #[test]
    fn the_fast_path_conserves_energy_and_turns_the_body_by_the_walls_moment() {
        let params = PlantParams { h: 0.03, damping: [0.0; 5], ..PlantParams::TABLE_I };
        let k = 800.0;
        let wall = Wall {
            x: 0.9,
            velocity: 0.0,
            law: ContactLaw::KelvinVoigt { stiffness: k, damping: 0.0 },
            unilateral: true,
            friction: Friction::NONE,
        };
        let pl = Plant { model: ModelKind::Full, params, wall };
        let solver = pl.solver().expect("the full model's solver");
        assert!(pl.is_paper_case(None, Some(&solver)), "the test must run on the fast path");
        let u = Input::default();
        let f = |x: &State| pl.derivative(x, &u, true, None, Some(&solver));
        let mut q = crate::planar::Coords::new(0.0, 1.0, 0.25, 0.08, 0.12);
        q[0] = wall.x + 0.01 - (p_e(&q, params.r, params.h).x - q[0]);
        let mut x = crate::planar::state_from(&q, &crate::planar::Coords::new(0.05, -0.1, 0.4, 0.2, -0.3));
        let energy = |x: &State| pl.energy(x) + 0.5 * k * pl.penetration(x).0.powi(2);
        let momentum = |x: &State| {
            let (q, qd) = (crate::planar::coords(x), crate::planar::rates(x));
            let fr = crate::planar::kinematics::Frame::new(&q, params.r, params.h);
            let cross = |a: nalgebra::Vector2<f64>, b: nalgebra::Vector2<f64>| a.x * b.y - a.y * b.x;
            let (pb, vb) = (nalgebra::Vector2::new(q[0], q[1]), nalgebra::Vector2::new(qd[0], qd[1]));
            let pm = crate::planar::kinematics::p_m(&q, params.r, params.h);
            let vm = crate::planar::kinematics::point_jacobian(&fr, params.r, false) * qd;
            let pe = p_e(&q, params.r, params.h);
            let ve = crate::planar::kinematics::point_jacobian(&fr, fr.b, true) * qd;
            params.uav_mass * cross(pb, vb)
                + params.link_mass * cross(pm, vm)
                + params.effector_mass * cross(pe, ve)
                + full_model::pitch_inertia(&params) * qd[crate::planar::idx::THETA]
        };
        let moment = |x: &State| {
            let q = crate::planar::coords(x);
            let g = params.gravity;
            let (pm, pe) = (crate::planar::kinematics::p_m(&q, params.r, params.h), p_e(&q, params.r, params.h));
            let f_c = k * pl.penetration(x).0;
            -g * (params.uav_mass * q[0] + params.link_mass * pm.x + params.effector_mass * pe.x) + pe.y * f_c
        };
        let e0 = energy(&x);
        let h = 1e-5;
        let (mut worst_e, mut worst_l, mut scale_l) = (0.0f64, 0.0f64, 0.0f64);
        for step in 0..20_000 {
            if step % 500 == 0 {
                // dL/dt along the flow by a central difference, against the moment
                let xd = f(&x);
                let dl = (momentum(&(x + xd * 1e-6)) - momentum(&(x - xd * 1e-6))) / 2e-6;
                worst_l = worst_l.max((dl - moment(&x)).abs());
                scale_l = scale_l.max(moment(&x).abs());
            }
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (h / 2.0)));
            let k3 = f(&(x + k2 * (h / 2.0)));
            let k4 = f(&(x + k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            worst_e = worst_e.max((energy(&x) - e0).abs());
        }
        let delta = pl.penetration(&x).0;
        assert!(worst_e < 1e-9 * e0.abs(), "energy drift {worst_e} J of {e0} J (delta now {delta})");
        assert!(worst_l < 1e-6 * scale_l, "dL/dt off the moment by {worst_l} N m (moments up to {scale_l})");
    }

    proptest! {
        #[test]
        fn every_load_takes_the_fast_path_and_agrees_with_the_cholesky_oracle(
            th in -3.2f64..3.2, dm in -0.3f64..0.3, de in 0.0f64..0.4,
            v in proptest::array::uniform5(-2.0f64..2.0),
            uin in proptest::array::uniform4(-25.0f64..25.0),
            wind in proptest::array::uniform2(-10.0f64..10.0),
            push in proptest::array::uniform2(-10.0f64..10.0),
            h in 0.01f64..0.1, depth in 0.0f64..0.02,
            mu in 0.0f64..1.0, mu_v in 0.0f64..3.0,
        ) {
            // Friction (Coulomb and viscous) on, h != 0, d_m != h, both external forces non-zero,
            // the end effector `depth` into the wall. The oracle is written from the kinematics
            // (p_e, J(q)), the printed laws and the 5x5 Cholesky solve.
            let params = PlantParams { h, damping: [0.05, 0.05, 0.01, 0.2, 0.2], ..PlantParams::TABLE_I };
            prop_assume!((dm - h).abs() > 1e-3);
            let friction = Friction { viscous: mu_v, coulomb: mu, velocity_scale: 0.05 };
            let pl = plant(ModelKind::Full, params, friction);
            let mut q = crate::planar::Coords::new(0.0, 1.0, th, dm, de);
            q[0] = pl.wall.x + depth - (p_e(&q, params.r, h).x - q[0]);
            let qd = crate::planar::Coords::from_row_slice(&v);
            let x = crate::planar::state_from(&q, &qd);
            let u = Input::from_array(uin);
            let loads = Loads { uav: wind, effector: push };
            let solver = pl.solver().expect("valid parameters");
            for in_contact in [false, true] {
                let fe = if in_contact {
                    let pe = p_e(&q, params.r, h);
                    let ve = jacobian(&q, params.r, h) * qd;
                    let f_c = 800.0 * (pe.x - 0.9) + 12.0 * ve[0];
                    let f_t = -(mu_v * ve[1] + mu * f_c.max(0.0) * (ve[1] / 0.05).tanh());
                    [push[0] - f_c, push[1] + f_t]
                } else {
                    push
                };
                let want = full_model::accelerations_cholesky(&q, &qd, &u, fe, wind, &params);
                for sv in [Some(&solver), None] {
                    let got = pl.derivative(&x, &u, in_contact, Some(&loads), sv);
                    let qdd = got.fixed_rows::<5>(5).into_owned();
                    prop_assert_eq!(got.fixed_rows::<5>(0).into_owned(), qd);
                    let err = (qdd - want).amax() / want.amax().max(1.0);
                    prop_assert!(err < 1e-10, "contact {}, solver {}: {err:e}", in_contact, sv.is_some());
                }
            }
        }
    }

    #[test]
    fn no_loads_and_no_friction_is_the_normal_force_alone() {
        // The path without loads is the paper's model: f_c along -x only, bit for bit.
        let p = PlantParams { h: 0.03, ..PlantParams::TABLE_I };
        for model in [ModelKind::Full, ModelKind::Reduced] {
            let pl = plant(model, p, Friction::NONE);
            let x = State::from_row_slice(&[0.72, 1.0, 0.05, 0.02, 0.05, 0.1, -0.1, 0.3, 0.2, 0.4]);
            let (q, qd) = (coords(&x), rates(&x));
            let (xe, _, xe_dot) = kinematics::effector_x_and_rate(&q, &qd, p.r, p.h);
            let f_c = pl.wall.branch_force(xe - pl.wall.x, xe_dot);
            assert!(f_c > 0.0);
            let u = Input { thrust: 18.0, flap: 0.4, f_m: 1.0, f_e: -0.5 };
            let qdd = match model {
                ModelKind::Full => full_model::accelerations(&q, &qd, &u, [-f_c, 0.0], [0.0; 2], &p),
                ModelKind::Reduced => reduced_model::accelerations(&q, &u, [-f_c, 0.0], [0.0; 2], &p),
            };
            let got = pl.derivative(&x, &u, true, None, pl.solver().as_ref());
            if model == ModelKind::Reduced {
                assert_eq!(got, crate::planar::state_from(&qd, &qdd));
            } else {
                // the prebuilt solver's separate reciprocals differ from the shared ones in the last bits
                assert!((got - crate::planar::state_from(&qd, &qdd)).amax() < 1e-12);
            }
        }
    }

    proptest! {
        #[test]
        fn the_shared_evaluations_are_the_separate_ones_bit_for_bit(
            th in -3.2f64..3.2, dm in -0.3f64..0.3, de in 0.0f64..0.4,
            v in proptest::array::uniform5(-2.0f64..2.0),
            uin in proptest::array::uniform4(-25.0f64..25.0),
            wind in proptest::array::uniform2(-10.0f64..10.0),
            depth in -0.02f64..0.02, mu in 0.0f64..1.0, h in 0.0f64..0.1,
        ) {
            // derivative_and_guard (one sincos for the contact kinematics and the solve) is
            // derivative and guard; derivative_paper is derivative in the paper's case. Every
            // model, solver or none, loads or none, friction or none, no wall, both modes.
            let params = PlantParams { h, ..PlantParams::TABLE_I };
            for model in [ModelKind::Full, ModelKind::Reduced] {
                for friction in [Friction::NONE, Friction { viscous: 0.3, coulomb: mu, velocity_scale: 0.05 }] {
                    for walled in [true, false] {
                        let mut pl = plant(model, params, friction);
                        if !walled {
                            pl.wall = Wall::NONE;
                        }
                        let mut q = crate::planar::Coords::new(0.0, 1.0, th, dm, de);
                        q[0] = 0.9 + depth - (p_e(&q, params.r, h).x - q[0]);
                        let x = crate::planar::state_from(&q, &crate::planar::Coords::from_row_slice(&v));
                        let u = Input::from_array(uin);
                        let loads = Loads { uav: wind, effector: [0.5, -0.2] };
                        let solver = pl.solver();
                        for in_contact in [false, true] {
                            for l in [None, Some(&loads)] {
                                for sv in [solver.as_ref(), None] {
                                    let (d, g) = pl.derivative_and_guard(&x, &u, in_contact, l, sv);
                                    let want = pl.derivative(&x, &u, in_contact, l, sv);
                                    prop_assert_eq!(d.map(f64::to_bits), want.map(f64::to_bits));
                                    prop_assert_eq!(g.to_bits(), pl.guard(&x, in_contact).to_bits());
                                    if let (true, Some(sv)) = (pl.is_paper_case(l, sv), sv) {
                                        let (dp, gp) = pl.derivative_paper::<true>(sv, &x, &u, in_contact);
                                        prop_assert_eq!(dp.map(f64::to_bits), want.map(f64::to_bits));
                                        prop_assert_eq!(gp.to_bits(), g.to_bits());
                                        let (dp, _) = pl.derivative_paper::<false>(sv, &x, &u, in_contact);
                                        prop_assert_eq!(dp.map(f64::to_bits), want.map(f64::to_bits));
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}
