//! The multirotor plant (`[plant] model = "multirotor"`): its parameters ([`ParamsMr`]: the
//! rigid-body tree, the rotors, the effector point), the wall ([`Plane`], as in 3-D) and its state
//! derivative.
//!
//! ## The derivative
//! With `R` the base attitude (normalized quaternion), `v_b = R^T p_dot`, body rates `omega`:
//! 1. the applied thrusts `T_i` (the command with `time_constant = 0`, else the lag state, whose
//!    rate is `(T_cmd,i - T_i) / tau_i`);
//! 2. the base's external wrench: the rotors' `A T` ([`super::rotors`]) plus the base load;
//! 3. the end effector's force: the wall's `f_c n` (smooth branch of its law at the plane's
//!    penetration and rate, in contact) plus friction plus the effector load, at the effector
//!    point of its link;
//! 4. the joint efforts `tau_j - b_j q_dot_j` (URDF damping);
//! 5. [`Multibody::forward_dynamics`] (the articulated-body algorithm) gives
//!    `[v_b_dot, omega_dot, q_ddot]`; `p_ddot = R (v_b_dot + omega x v_b)`
//!    ([`Multibody::p_ddot`]), the quaternion rate is `1/2 q (x) [0, omega]`.

use super::rotors::{self, Rotor};
use super::{idx, InputMr, LoadsMr, StateMr, MAX_JOINTS, MAX_ROTORS};
use crate::contact::{ContactState, NormalForceLaw};
use crate::multibody::{Frame, JointVector, Kinematics, Loads, Multibody, State};
use crate::params::Range;
use crate::spatial::rotation::quat_derivative;
use crate::spatial::Plane;
use nalgebra::Vector3;

/// The mechanical parameters of a multirotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamsMr {
    /// The rigid-body tree (fixed joints merged), with its gravity `g0` (inertial) and damping.
    pub body: Multibody,
    /// The rotors (the first `rotor_count` used).
    pub rotors: [Rotor; MAX_ROTORS],
    /// Number of rotors.
    pub rotor_count: usize,
    /// The frame of the link the effector point is on.
    pub effector: Frame,
    /// The effector point in that link's frame \[m\] (`effector_offset`).
    pub effector_offset: Vector3<f64>,
    /// The joints' effort ranges \[N m or N\] (URDF `<limit effort>`: `[-effort, effort]`).
    pub efforts: [Range; MAX_JOINTS],
}

impl ParamsMr {
    /// Gravity g0 \[m/s^2\], inertial.
    #[inline]
    pub fn g0(&self) -> Vector3<f64> {
        self.body.gravity
    }
    /// Number of actuated joints.
    #[inline]
    pub fn joints(&self) -> usize {
        self.body.joints()
    }
    /// The actuator ranges of the inputs.
    pub fn limits(&self) -> LimitsMr {
        let mut ranges = [Range::new(0.0, 0.0); super::INPUTS];
        for (o, r) in ranges.iter_mut().zip(&self.rotors[..self.rotor_count]) {
            *o = r.thrust;
        }
        let n = self.joints();
        ranges[MAX_ROTORS..MAX_ROTORS + n].copy_from_slice(&self.efforts[..n]);
        LimitsMr { ranges }
    }
}

/// The ranges every input is clamped to (unused inputs `[0, 0]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitsMr {
    /// One range per input.
    pub ranges: [Range; super::INPUTS],
}

/// The plant: parameters and the wall at the current instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantMr<L = crate::contact::ContactLaw> {
    /// Parameters.
    pub params: ParamsMr,
    /// The wall ([`Plane::NONE`] without one).
    pub wall: Plane<L>,
}

/// The rigid-body state of a family state.
#[inline]
pub fn body_state(x: &StateMr) -> State {
    let mut q = JointVector::zeros();
    let mut qd = JointVector::zeros();
    for j in 0..MAX_JOINTS {
        q[j] = x[idx::JOINTS + j];
        qd[j] = x[idx::JOINT_RATES + j];
    }
    State::from_contract(super::position(x), super::rotation(x), &q, super::velocity(x), super::body_rates(x), &qd)
}

impl<L: Copy> PlantMr<L> {
    /// The same plant with its plane at `point`, moving at `velocity`.
    pub fn with_plane_at(self, point: Vector3<f64>, velocity: Vector3<f64>) -> Self {
        PlantMr { wall: Plane { point, velocity, ..self.wall }, ..self }
    }
    /// The same plant with another normal-force law.
    pub fn with_contact_law<M>(self, law: M) -> PlantMr<M> {
        let w = self.wall;
        PlantMr {
            params: self.params,
            wall: Plane {
                point: w.point,
                normal: w.normal,
                velocity: w.velocity,
                law,
                unilateral: w.unilateral,
                friction: w.friction,
            },
        }
    }

    /// Every body's pose and velocity at a state.
    pub fn kinematics(&self, x: &StateMr) -> Kinematics {
        self.params.body.kinematics(&body_state(x))
    }

    /// End-effector position \[m\] and velocity \[m/s\] at a configuration, inertial.
    #[inline]
    pub fn effector_at(&self, k: &Kinematics) -> (Vector3<f64>, Vector3<f64>) {
        let (b, f, o) = (&self.params.body, &self.params.effector, &self.params.effector_offset);
        (b.point_position(k, f, o), b.point_velocity(k, f, o))
    }

    /// End-effector position \[m\] and velocity \[m/s\], inertial.
    #[inline]
    pub fn effector(&self, x: &StateMr) -> (Vector3<f64>, Vector3<f64>) {
        self.effector_at(&self.kinematics(x))
    }

    /// The thrusts applied at a state under the command `u` \[N\].
    #[inline]
    pub fn thrusts(&self, x: &StateMr, u: &InputMr) -> [f64; MAX_ROTORS] {
        let mut t = [0.0; MAX_ROTORS];
        for (i, r) in self.params.rotors.iter().enumerate().take(self.params.rotor_count) {
            t[i] = if r.time_constant > 0.0 { x[idx::THRUST + i] } else { u[i] };
        }
        t
    }

    /// Kinetic plus gravitational potential energy \[J\].
    pub fn energy(&self, x: &StateMr) -> f64 {
        self.params.body.energy(&body_state(x)).total()
    }

    /// Linear and angular (about the inertial origin) momentum, inertial.
    pub fn momentum(&self, x: &StateMr) -> (Vector3<f64>, Vector3<f64>) {
        let h = self.params.body.momentum(&body_state(x));
        (h.fixed_rows::<3>(0).into_owned(), h.fixed_rows::<3>(3).into_owned())
    }
}

impl<L: NormalForceLaw> PlantMr<L> {
    /// Penetration and its rate at a state.
    #[inline]
    pub fn penetration(&self, x: &StateMr) -> (f64, f64) {
        let (p, v) = self.effector(x);
        self.wall.penetration_of(&p, &v)
    }

    /// Guard of the contact mode (as the 3-D plant's): `phi` in contact, `-phi` out of it, 1
    /// without a wall.
    #[inline]
    pub fn guard(&self, x: &StateMr, in_contact: bool) -> f64 {
        if !self.wall.exists() {
            return 1.0;
        }
        let (d, dd) = self.penetration(x);
        let phi = self.wall.scalar_wall().indicator(d, dd);
        if in_contact {
            phi
        } else {
            -phi
        }
    }

    /// Contact quantities at a state by the contract's force law.
    pub fn contact_state(&self, x: &StateMr) -> ContactState {
        if !self.wall.exists() {
            return ContactState { penetration: f64::NAN, penetration_rate: f64::NAN, force: 0.0, active: false };
        }
        let (d, dd) = self.penetration(x);
        self.wall.scalar_wall().state(d, dd)
    }

    /// The wall's force on the effector (normal and friction) in the given mode \[N\], inertial.
    fn wall_force(&self, p: &Vector3<f64>, v: &Vector3<f64>, in_contact: bool) -> Vector3<f64> {
        if !in_contact || !self.wall.exists() {
            return Vector3::zeros();
        }
        let (d, dd) = self.wall.penetration_of(p, v);
        let f_c = self.wall.law.branch_force(d, dd);
        let mut f = self.wall.normal * f_c;
        if self.wall.friction.exists() {
            f += self.wall.friction_at(f_c, v);
        }
        f
    }

    /// The friction force on the effector in the given mode \[N\], inertial.
    pub fn friction_force(&self, x: &StateMr, in_contact: bool) -> Vector3<f64> {
        if !in_contact || !self.wall.exists() || !self.wall.friction.exists() {
            return Vector3::zeros();
        }
        let (p, v) = self.effector(x);
        let (d, dd) = self.wall.penetration_of(&p, &v);
        self.wall.friction_at(self.wall.law.branch_force(d, dd), &v)
    }

    /// The state derivative (module docs).
    pub fn derivative(&self, x: &StateMr, u: &InputMr, in_contact: bool, loads: Option<&LoadsMr>) -> StateMr {
        let prm = &self.params;
        let mb = &prm.body;
        let s = body_state(x);
        let thrust = self.thrusts(x, u);
        let mut l = Loads::zero();
        l.wrench[0] = rotors::wrench(&prm.rotors, &thrust[..prm.rotor_count]);
        let mut efforts = JointVector::zeros();
        for j in 0..mb.joints() {
            efforts[j] = u[MAX_ROTORS + j];
        }
        let needs_kin = in_contact && self.wall.exists() || loads.is_some();
        let a = if needs_kin {
            if let Some(ld) = loads {
                let fb = s.base.rotation.transpose() * Vector3::from(ld.base);
                l.wrench[0] += nalgebra::Vector6::new(fb[0], fb[1], fb[2], 0.0, 0.0, 0.0);
            }
            // the effector's force at its position and velocity, with the joints' transforms
            // shared with the forward dynamics
            mb.forward_dynamics_with_point_force(&s, &efforts, &l, &prm.effector, &prm.effector_offset, |p_e, v_e| {
                let mut f_e = self.wall_force(p_e, v_e, in_contact);
                if let Some(ld) = loads {
                    f_e += Vector3::from(ld.effector);
                }
                f_e
            })
        } else {
            mb.forward_dynamics(&s, &efforts, &l)
        };
        let omega = super::body_rates(x);
        let mut out = StateMr::zeros();
        out.fixed_rows_mut::<3>(idx::P).copy_from(&super::velocity(x));
        let quat = x.fixed_rows::<4>(idx::QUAT).into_owned();
        out.fixed_rows_mut::<4>(idx::QUAT).copy_from(&quat_derivative(&quat, &omega));
        out.fixed_rows_mut::<3>(idx::V).copy_from(&mb.p_ddot(&s, &a));
        out.fixed_rows_mut::<3>(idx::OMEGA).copy_from(&a.fixed_rows::<3>(3));
        for j in 0..mb.joints() {
            out[idx::JOINTS + j] = x[idx::JOINT_RATES + j];
            out[idx::JOINT_RATES + j] = a[6 + j];
        }
        for (i, r) in prm.rotors.iter().enumerate().take(prm.rotor_count) {
            if r.time_constant > 0.0 {
                out[idx::THRUST + i] = (u[i] - x[idx::THRUST + i]) / r.time_constant;
            }
        }
        out
    }
}
