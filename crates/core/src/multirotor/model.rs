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

use super::rotors::Rotor;
use super::{idx, InputMr, LoadsMr, StateMr, INPUTS, MAX_JOINTS, MAX_ROTORS};
use crate::contact::{ContactState, NormalForceLaw};
use crate::lanes::{Real, RealMask};
use crate::multibody::dynamics::select6;
use crate::multibody::{Frame, JointVector, Kinematics, Loads, Multibody, Scalar, State, Transform, Tree};
use crate::params::Range;
use crate::spatial::rotation::quat_rate;
use crate::spatial::Plane;
use nalgebra::{Matrix3, SVector, Vector3, Vector6};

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
    body_state_of(x)
}

/// [`body_state`] over a scalar `T` (`f64` or lanes).
#[inline(always)]
pub(crate) fn body_state_of<T: Scalar>(x: &SVector<T, { idx::N }>) -> State<T> {
    let mut q = JointVector::zeros();
    let mut qd = JointVector::zeros();
    for j in 0..MAX_JOINTS {
        q[j] = x[idx::JOINTS + j];
        qd[j] = x[idx::JOINT_RATES + j];
    }
    let three = |i: usize| Vector3::new(x[i], x[i + 1], x[i + 2]);
    let r = crate::spatial::model::rotation_rows([x[idx::QUAT], x[idx::QUAT + 1], x[idx::QUAT + 2], x[idx::QUAT + 3]]);
    let r = Matrix3::new(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]);
    State::from_contract(three(idx::P), r, &q, three(idx::V), three(idx::OMEGA), &qd)
}

/// The rotor table as the derivative reads it, over a scalar `T`: the [`Rotor`]s themselves on
/// the scalar path ([`ScalarRotors`]), [`RotorsOf`] on the lanes.
pub(crate) trait RotorTable<T: Scalar> {
    /// Number of rotors.
    fn count(&self) -> usize;
    /// Column i of the allocation matrix `A`, [`Rotor::unit_wrench`].
    fn unit(&self, i: usize) -> Vector6<T>;
    /// Whether rotor i has a motor lag (`tau_i > 0`: the thrust is the state, else the command).
    fn lag(&self, i: usize) -> T::Mask;
    /// The motor lag's time constant tau_i \[s\].
    fn time_constant(&self, i: usize) -> T;
}

/// The first `count` rotors of a table (the scalar path's [`RotorTable`]).
pub(crate) struct ScalarRotors<'a>(pub &'a [Rotor; MAX_ROTORS], pub usize);

impl RotorTable<f64> for ScalarRotors<'_> {
    #[inline(always)]
    fn count(&self) -> usize {
        self.1
    }
    #[inline(always)]
    fn unit(&self, i: usize) -> Vector6<f64> {
        self.0[i].unit_wrench()
    }
    #[inline(always)]
    fn lag(&self, i: usize) -> bool {
        self.0[i].time_constant > 0.0
    }
    #[inline(always)]
    fn time_constant(&self, i: usize) -> f64 {
        self.0[i].time_constant
    }
}

impl<T: Scalar> RotorTable<T> for RotorsOf<T> {
    #[inline(always)]
    fn count(&self) -> usize {
        self.count
    }
    #[inline(always)]
    fn unit(&self, i: usize) -> Vector6<T> {
        self.unit[i]
    }
    #[inline(always)]
    fn lag(&self, i: usize) -> T::Mask {
        self.lag[i]
    }
    #[inline(always)]
    fn time_constant(&self, i: usize) -> T {
        self.time_constant[i]
    }
}

/// A rotor table stored per lane (one table a lane, the count shared).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RotorsOf<T: Scalar> {
    /// Column i of the allocation matrix `A`, [`Rotor::unit_wrench`].
    pub unit: [Vector6<T>; MAX_ROTORS],
    /// The motor lag's time constant tau_i \[s\].
    pub time_constant: [T; MAX_ROTORS],
    /// The rotors with a lag (`tau_i > 0`: the thrust is the state, else the command).
    pub lag: [T::Mask; MAX_ROTORS],
    /// Number of rotors.
    pub count: usize,
}

impl RotorsOf<f64> {
    /// The table of `count` rotors.
    #[inline(always)]
    pub(crate) fn of(rotors: &[Rotor; MAX_ROTORS], count: usize) -> Self {
        let mut o = RotorsOf {
            unit: [Vector6::zeros(); MAX_ROTORS],
            time_constant: [0.0; MAX_ROTORS],
            lag: [false; MAX_ROTORS],
            count,
        };
        for (i, r) in rotors.iter().enumerate().take(count) {
            o.unit[i] = r.unit_wrench();
            o.time_constant[i] = r.time_constant;
            o.lag[i] = r.time_constant > 0.0;
        }
        o
    }
}

/// The effector point's body, its link frame's placement in that body, and the point in that
/// link frame \[m\], over a scalar `T`.
pub(crate) type EffectorOf<'a, T> = (usize, &'a Transform<T>, &'a Vector3<T>);

/// External loads over a scalar `T`: the base force and the effector force \[N\], inertial, and
/// the lanes that have loads (`true` for the scalar path's `Some`).
pub(crate) type LoadsOf<'a, T> = (&'a [T; 3], &'a [T; 3], <T as Real>::Mask);

/// `a` where `m` is set, else `b`, per entry.
#[inline(always)]
pub(crate) fn select3<T: Scalar>(m: T::Mask, a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(T::select(m, a[0], b[0]), T::select(m, a[1], b[1]), T::select(m, a[2], b[2]))
}

/// The state derivative (module docs) over a scalar `T`, written once for the scalar plant
/// ([`PlantMr::derivative`], `T = f64`) and the lanes (`super::lanes`): `touch` the lanes in
/// contact with a wall, `wall_force(p_e, v_e)` the wall's force on the effector there
/// \[N\] (inertial; read only when some lane touches), `loads` the external loads.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn derivative_of<T: Scalar>(
    tree: &Tree<'_, T>,
    rotors: &impl RotorTable<T>,
    effector: EffectorOf<'_, T>,
    x: &SVector<T, { idx::N }>,
    u: &[T; INPUTS],
    touch: T::Mask,
    loads: Option<LoadsOf<'_, T>>,
    wall_force: impl FnOnce(&Vector3<T>, &Vector3<T>) -> Vector3<T>,
) -> SVector<T, { idx::N }> {
    let mb = tree.mb;
    let s = body_state_of(x);
    // the applied thrusts (the command, or the lag's state) and their wrench `A T` on the base
    let mut l = Loads::none();
    let mut w = Vector6::zeros();
    for i in 0..rotors.count() {
        w += rotors.unit(i) * T::select(rotors.lag(i), x[idx::THRUST + i], u[i]);
    }
    l.wrench[0] = w;
    let mut efforts = JointVector::zeros();
    for j in 0..mb.joints() {
        efforts[j] = u[MAX_ROTORS + j];
    }
    let loaded = loads.map_or(<T::Mask as RealMask>::splat(false), |l| l.2);
    let a = if touch.or(loaded).any() {
        if let Some((base, _, on)) = loads {
            let fb = s.base.rotation.transpose() * Vector3::new(base[0], base[1], base[2]);
            let z = T::zero();
            l.wrench[0] = select6(on, &(l.wrench[0] + Vector6::new(fb[0], fb[1], fb[2], z, z, z)), &l.wrench[0]);
        }
        // the effector's force at its position and velocity, with the joints' transforms
        // shared with the forward dynamics
        let (body, placement, offset) = effector;
        tree.forward_dynamics_with_point_force(&s, &efforts, &l, body, placement, offset, |p_e, v_e| {
            let f_e =
                if touch.any() { select3(touch, &wall_force(p_e, v_e), &Vector3::zeros()) } else { Vector3::zeros() };
            match loads {
                Some((_, eff, on)) => select3(on, &(f_e + Vector3::new(eff[0], eff[1], eff[2])), &f_e),
                None => f_e,
            }
        })
    } else {
        tree.forward_dynamics(&s, &efforts, &l)
    };
    let mut out = SVector::<T, { idx::N }>::zeros();
    let q = idx::QUAT;
    let (o, v) = (idx::OMEGA, idx::V);
    let qd = quat_rate([x[q], x[q + 1], x[q + 2], x[q + 3]], [x[o], x[o + 1], x[o + 2]]);
    let p_ddot = mb.p_ddot(&s, &a);
    for i in 0..3 {
        out[idx::P + i] = x[v + i];
        out[v + i] = p_ddot[i];
        out[o + i] = a[3 + i];
    }
    for i in 0..4 {
        out[q + i] = qd[i];
    }
    for j in 0..mb.joints() {
        out[idx::JOINTS + j] = x[idx::JOINT_RATES + j];
        out[idx::JOINT_RATES + j] = a[6 + j];
    }
    for i in 0..rotors.count() {
        let lag = rotors.lag(i);
        if lag.any() {
            let rate = (u[i] - x[idx::THRUST + i]) / rotors.time_constant(i);
            out[idx::THRUST + i] = T::select(lag, rate, T::zero());
        }
    }
    out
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

    /// The state derivative (module docs): `derivative_of` on this plant's tree, rotors and
    /// wall.
    pub fn derivative(&self, x: &StateMr, u: &InputMr, in_contact: bool, loads: Option<&LoadsMr>) -> StateMr {
        let prm = &self.params;
        let rotors = ScalarRotors(&prm.rotors, prm.rotor_count);
        let effector = (prm.effector.body, &prm.effector.placement, &prm.effector_offset);
        let touch = in_contact && self.wall.exists();
        let loads = loads.map(|l| (&l.base, &l.effector, true));
        derivative_of(&prm.body.tree(), &rotors, effector, x, u, touch, loads, |p_e, v_e| {
            self.wall_force(p_e, v_e, in_contact)
        })
    }
}
