//! The algorithms on a [`Multibody`]: kinematics, RNEA, CRBA, ABA, energy, momentum, point
//! Jacobians, the arm's reaction on the base. Conventions in the [module docs](super).

use super::spatial::{
    add_inertia_to_parent, ang, cross_force, cross_motion, join, lin, Force, Inertia, Motion, Scalar, Transform,
};
use super::{
    DofMatrix, DofVector, Frame, JointKind, JointVector, Multibody, State, GENERAL_AXIS, MAX_BODIES, MAX_DOF,
    MAX_JOINTS,
};
use crate::lanes::RealMask;
use nalgebra::{Matrix6, SMatrix, Vector3, Vector6};

/// `sized!(n, B => expr)`: `expr` with the const `B` (the length of the algorithms' per-body
/// arrays) the smallest of 4, 8 and [`MAX_BODIES`] that holds the `n + 1` bodies. The arrays
/// live on the stack and safe Rust initializes them whole: sized to the tree, a 3-joint arm
/// zeroes (and copies) 4 articulated inertias per call instead of 13.
macro_rules! sized {
    ($n:expr, $b:ident => $e:expr) => {
        match $n {
            0..=3 => {
                const $b: usize = 4;
                $e
            }
            4..=7 => {
                const $b: usize = 8;
                $e
            }
            _ => {
                const $b: usize = MAX_BODIES;
                $e
            }
        }
    };
}

/// The 3 x (6 + n) Jacobian of a point's inertial velocity with respect to the generalized
/// velocity `[v_b, omega, qd]` (columns past `6 + n` are zero).
pub type PointJacobian = SMatrix<f64, 3, MAX_DOF>;

/// External wrenches on the bodies, each `[force; torque about the body origin]` in that body's
/// coordinates (Featherstone's `f^x`). Gravity is not a load: [`Multibody::gravity`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loads<T = f64> {
    /// Per body (0 the base).
    pub wrench: [Force<T>; MAX_BODIES],
}

impl<T: Scalar> Loads<T> {
    /// No loads (of any scalar; [`Loads::zero`] for `f64`).
    #[inline(always)]
    pub fn none() -> Self {
        Self { wrench: [Force::zeros(); MAX_BODIES] }
    }
}

impl Default for Loads<f64> {
    fn default() -> Self {
        Self::zero()
    }
}

impl Loads<f64> {
    /// No loads.
    pub fn zero() -> Self {
        Self { wrench: [Force::zeros(); MAX_BODIES] }
    }

    /// Adds a force `f` \[N\] given in the coordinates of `frame`'s link, acting at the point
    /// `offset` \[m\] of that link frame (e.g. a rotor's thrust on the base).
    pub fn add_force(&mut self, frame: &Frame, offset: &Vector3<f64>, f: &Vector3<f64>) {
        let r = frame.placement.act_point(offset);
        let fb = frame.placement.rotation * f;
        self.wrench[frame.body] += join(&fb, &r.cross(&fb));
    }

    /// Adds a torque `t` [N m] given in the coordinates of `frame`'s link.
    pub fn add_torque(&mut self, frame: &Frame, t: &Vector3<f64>) {
        let tb = frame.placement.rotation * t;
        self.wrench[frame.body] += join(&Vector3::zeros(), &tb);
    }

    /// Adds a force `f` \[N\] in inertial coordinates acting at the point `offset` of `frame`'s
    /// link (e.g. a wall's contact force on the end effector), at the configuration `kin`.
    pub fn add_inertial_force(&mut self, kin: &Kinematics, frame: &Frame, offset: &Vector3<f64>, f: &Vector3<f64>) {
        let r = frame.placement.act_point(offset);
        let fb = kin.pose[frame.body].rotation.transpose() * f;
        self.wrench[frame.body] += join(&fb, &r.cross(&fb));
    }
}

/// What [`Multibody::arm_terms`] gives: the arm's reaction, its gravity efforts and its joints'
/// inertias at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmTerms {
    /// [`Multibody::arm_reaction`] with the feed-forward's accelerations (`None` without them).
    pub reaction: Option<ArmReaction>,
    /// The efforts that hold the arm still against gravity [N m or N].
    pub gravity: JointVector,
    /// The mass matrix's joint diagonal `M_jj` [kg m^2 or kg] ([`Multibody::joint_inertias`]).
    pub joint_inertias: JointVector,
}

/// Positions and velocities of every body at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// Each body's pose in the inertial frame.
    pub pose: [Transform; MAX_BODIES],
    /// Each body's twist in its own coordinates.
    pub twist: [Motion; MAX_BODIES],
}

/// Kinetic and potential energy \[J\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    /// `1/2 nu^T M nu` \[J\].
    pub kinetic: f64,
    /// `-sum_i m_i g0 . c_i` \[J\] (zero at the inertial origin).
    pub potential: f64,
}

impl Energy {
    /// `kinetic + potential` \[J\].
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// The arm's reaction on the base ([`Multibody::arm_reaction`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmReaction {
    /// The wrench the arm exerts on the base, `[force; torque about the base origin]` in base
    /// coordinates [N, N m], gravity on the arm included.
    pub wrench: Force,
    /// The joint efforts that produce the given joint accelerations [N m or N] (actuated order).
    pub efforts: JointVector,
}

impl Multibody {
    /// The bodies' poses and twists at `s`.
    pub fn kinematics(&self, s: &State) -> Kinematics {
        let mut k = Kinematics { pose: [Transform::identity(); MAX_BODIES], twist: [Motion::zeros(); MAX_BODIES] };
        k.pose[0] = s.base;
        k.twist[0] = s.v.fixed_rows::<6>(0).into_owned();
        for &j in &self.order[..self.n] {
            let b = j + 1;
            let p = self.parent[j];
            let x = self.joint_transform(j, s.q[j]);
            k.pose[b] = k.pose[p].compose(&x);
            k.twist[b] = x.motion_to_child(&k.twist[p]) + self.subspace(j) * s.v[6 + j];
        }
        k
    }

    /// Each body's pose in its parent and its twist (what ABA, RNEA and CRBA need: no world
    /// poses), written into the first `n + 1` entries.
    #[inline(always)]
    fn local_pass<const B: usize>(&self, s: &State, local: &mut [Transform; B], twist: &mut [Motion; B]) {
        self.tree().local_pass(s, local, twist)
    }

    /// A point of a link (`offset` \[m\] in `frame`'s link frame) in inertial coordinates.
    pub fn point_position(&self, kin: &Kinematics, frame: &Frame, offset: &Vector3<f64>) -> Vector3<f64> {
        kin.pose[frame.body].act_point(&frame.placement.act_point(offset))
    }

    /// That point's inertial velocity [m/s].
    pub fn point_velocity(&self, kin: &Kinematics, frame: &Frame, offset: &Vector3<f64>) -> Vector3<f64> {
        let r = frame.placement.act_point(offset);
        let t = &kin.twist[frame.body];
        kin.pose[frame.body].rotation * (lin(t) + ang(t).cross(&r))
    }

    /// The Jacobian `J` of that point's inertial velocity: `p_dot_point = J nu`; the effector
    /// force `f` (inertial) maps to the generalized forces `J^T f`, whose joint rows are the
    /// efforts the arm needs to push with `f` and whose base rows are `f` and `r x f` in base
    /// coordinates.
    pub fn point_jacobian(&self, kin: &Kinematics, frame: &Frame, offset: &Vector3<f64>) -> PointJacobian {
        let mut jac = PointJacobian::zeros();
        let p = self.point_position(kin, frame, offset);
        let r0 = kin.pose[0].rotation;
        let d0 = p - kin.pose[0].translation;
        for c in 0..3 {
            let e = r0.column(c).into_owned();
            jac.fixed_view_mut::<3, 1>(0, c).copy_from(&e);
            jac.fixed_view_mut::<3, 1>(0, 3 + c).copy_from(&e.cross(&d0));
        }
        let mut b = frame.body;
        while b != 0 {
            let j = b - 1;
            let pose = &kin.pose[b];
            let a = pose.rotation * self.axis[j];
            let col = if self.kind[j] == super::JointKind::Prismatic { a } else { a.cross(&(p - pose.translation)) };
            jac.fixed_view_mut::<3, 1>(0, 6 + j).copy_from(&col);
            b = self.parent[j];
        }
        jac
    }

    /// The base's acceleration with gravity folded in (Featherstone's fictitious `-g`): the
    /// body-frame `[v_b_dot - R^T g0, omega_dot]`.
    #[inline(always)]
    fn base_accel_with_gravity(&self, s: &State, a: &DofVector) -> Motion {
        let g = s.base.rotation.transpose() * self.gravity;
        Vector6::new(a[0] - g[0], a[1] - g[1], a[2] - g[2], a[3], a[4], a[5])
    }

    /// Inverse dynamics by recursive Newton-Euler (RBDA Table 5.1): the generalized forces
    /// `tau = M(q) a + h(q, nu)` (gravity and loads in `h`) that give the generalized
    /// accelerations `a = [v_b_dot, omega_dot, qdd]`. The base rows are the wrench the base
    /// needs, `[force; torque]` in base coordinates. No damping (pure rigid body, as Pinocchio's
    /// `rnea`).
    pub fn rnea(&self, s: &State, a: &DofVector, loads: &Loads) -> DofVector {
        let (base, efforts) = self.newton_euler(s, a, loads, true);
        let mut tau = DofVector::zeros();
        tau.fixed_rows_mut::<6>(0).copy_from(&base);
        tau.fixed_rows_mut::<MAX_JOINTS>(6).copy_from(&efforts);
        tau
    }

    /// RNEA's two passes: the joint efforts, and the wrench the base must supply to the arm's
    /// bodies (plus, with `with_base`, the base's own Newton-Euler terms and loads: RNEA's base
    /// rows). Sized to the tree ([`sized!`]).
    #[inline(always)]
    fn newton_euler(&self, s: &State, a: &DofVector, loads: &Loads, with_base: bool) -> (Force, JointVector) {
        sized!(self.n, B => self.newton_euler_in::<B>(s, a, loads, with_base))
    }

    #[inline(always)]
    fn newton_euler_in<const B: usize>(
        &self,
        s: &State,
        a: &DofVector,
        loads: &Loads,
        with_base: bool,
    ) -> (Force, JointVector) {
        let mut local = [Transform::identity(); B];
        let mut twist = [Motion::zeros(); B];
        self.local_pass(s, &mut local, &mut twist);
        self.newton_euler_local(s, &local, &twist, a, loads, with_base)
    }

    /// RNEA's two passes on the joints' transforms `local` and the bodies' twists `twist` at `s`
    /// (the local pass's).
    #[inline(always)]
    fn newton_euler_local<const B: usize>(
        &self,
        s: &State,
        local: &[Transform; B],
        twist: &[Motion; B],
        a: &DofVector,
        loads: &Loads,
        with_base: bool,
    ) -> (Force, JointVector) {
        let mut acc = [Motion::zeros(); B];
        let mut f = [Force::zeros(); B];
        acc[0] = self.base_accel_with_gravity(s, a);
        if with_base {
            let v0 = &twist[0];
            f[0] = self.inertia[0].apply(&acc[0]) + cross_force(v0, &self.inertia[0].apply(v0)) - loads.wrench[0];
        }
        for &j in &self.order[..self.n] {
            let b = j + 1;
            let x = &local[b];
            let v = &twist[b];
            let sj = self.subspace(j);
            acc[b] = x.motion_to_child(&acc[self.parent[j]]) + sj * a[6 + j] + cross_motion(v, &(sj * s.v[6 + j]));
            f[b] = self.inertia[b].apply(&acc[b]) + cross_force(v, &self.inertia[b].apply(v)) - loads.wrench[b];
        }
        let mut efforts = JointVector::zeros();
        for &j in self.order[..self.n].iter().rev() {
            let b = j + 1;
            efforts[j] = self.s_dot(j, &f[b]);
            let fp = local[b].force_to_parent(&f[b]);
            f[self.parent[j]] += fp;
        }
        (f[0], efforts)
    }

    /// The bias forces `h(q, nu)` (Coriolis, centrifugal, gravity, loads): [`Multibody::rnea`]
    /// at zero acceleration.
    pub fn bias(&self, s: &State, loads: &Loads) -> DofVector {
        self.rnea(s, &DofVector::zeros(), loads)
    }

    /// The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm (RBDA Table
    /// 6.2), over `nu = [v_b, omega, qd]`; its quadratic form is twice the kinetic energy. The
    /// top-left `(6 + n)` block is filled; the base block is the composite inertia of the whole
    /// system in base coordinates.
    pub fn crba(&self, s: &State) -> DofMatrix {
        sized!(self.n, B => self.crba_in::<B>(s))
    }

    fn crba_in<const B: usize>(&self, s: &State) -> DofMatrix {
        let (local, ic) = self.composite_inertias::<B>(s, true);
        let mut m = DofMatrix::zeros();
        for &j in self.order[..self.n].iter().rev() {
            let b = j + 1;
            let mut f: Force = self.times_s(j, &ic[b]);
            m[(6 + j, 6 + j)] = self.s_dot(j, &f);
            let mut k = b;
            loop {
                f = local[k].force_to_parent(&f);
                k = self.parent[k - 1];
                if k == 0 {
                    break;
                }
                let v = self.s_dot(k - 1, &f);
                m[(6 + j, 6 + k - 1)] = v;
                m[(6 + k - 1, 6 + j)] = v;
            }
            for r in 0..6 {
                m[(r, 6 + j)] = f[r];
                m[(6 + j, r)] = f[r];
            }
        }
        m.fixed_view_mut::<6, 6>(0, 0).copy_from(&ic[0]);
        m
    }

    /// The joint rows' diagonal of the mass matrix, `M_jj = S_j^T I^c_j S_j` (`I^c_j` the
    /// composite inertia of the subtree joint `j` moves): [`Multibody::crba`]'s diagonal entries
    /// `M[(6 + j, 6 + j)]`, the same numbers, without the off-diagonal entries, the base block
    /// and the base's composite inertia.
    pub fn joint_inertias(&self, s: &State) -> JointVector {
        sized!(self.n, B => self.joint_inertias_in::<B>(s))
    }

    fn joint_inertias_in<const B: usize>(&self, s: &State) -> JointVector {
        let mut local = [Transform::identity(); B];
        let mut twist = [Motion::zeros(); B];
        self.local_pass(s, &mut local, &mut twist);
        self.joint_inertias_local(&local)
    }

    #[inline(always)]
    fn joint_inertias_local<const B: usize>(&self, local: &[Transform; B]) -> JointVector {
        let ic = self.composite_local::<B>(local, false);
        let mut d = JointVector::zeros();
        for j in 0..self.n {
            d[j] = self.s_dot(j, &self.times_s(j, &ic[j + 1]));
        }
        d
    }

    /// Each body's pose in its parent and its composite inertia (its own and its subtree's, in
    /// its frame), children added before their parents; the base's only `with_base`.
    #[inline(always)]
    fn composite_inertias<const B: usize>(&self, s: &State, with_base: bool) -> ([Transform; B], [Matrix6<f64>; B]) {
        let mut local = [Transform::identity(); B];
        let mut twist = [Motion::zeros(); B];
        self.local_pass(s, &mut local, &mut twist);
        let ic = self.composite_local::<B>(&local, with_base);
        (local, ic)
    }

    /// The composite inertias on the joints' transforms `local`.
    #[inline(always)]
    fn composite_local<const B: usize>(&self, local: &[Transform; B], with_base: bool) -> [Matrix6<f64>; B] {
        let mut ic = [Matrix6::zeros(); B];
        ic[..=self.n].copy_from_slice(&self.inertia6[..=self.n]);
        for &j in self.order[..self.n].iter().rev() {
            let (b, p) = (j + 1, self.parent[j]);
            if with_base || p != 0 {
                // a copy: the parent may come after the child in the joints' order
                let child = ic[b];
                add_inertia_to_parent(&local[b], &child, &mut ic[p]);
            }
        }
        ic
    }

    /// Forward dynamics by the articulated-body algorithm (RBDA Table 9.6, floating base): the
    /// generalized accelerations `[v_b_dot, omega_dot, qdd]` under the generalized forces `tau`
    /// (base rows: a wrench on the base in base coordinates; joint rows: efforts), the loads and
    /// gravity. No damping (pure rigid body, as Pinocchio's `aba`); see
    /// [`Multibody::forward_dynamics`]. Returns NaN where the articulated inertia is singular
    /// (which the builder's inertia checks exclude). ([`Tree::aba`] on the tree's numbers.)
    pub fn aba(&self, s: &State, tau: &DofVector, loads: &Loads) -> DofVector {
        self.tree().aba(s, tau, loads)
    }

    #[cfg(test)]
    pub(super) fn aba_in<const B: usize>(&self, s: &State, tau: &DofVector, loads: &Loads) -> DofVector {
        self.tree().aba_in::<B>(s, tau, loads)
    }

    /// The plant's forward dynamics: [`Multibody::aba`] with the joint efforts `efforts` plus
    /// the damping `-damping_j qd_j`, no generalized force on the base (rotor thrust, contact
    /// and wind come as `loads`).
    pub fn forward_dynamics(&self, s: &State, efforts: &JointVector, loads: &Loads) -> DofVector {
        self.tree().forward_dynamics(s, efforts, loads)
    }

    /// [`Multibody::forward_dynamics`] with, besides `loads`, a force that depends on where a
    /// link point is and how fast it moves (a wall's contact force on the end effector):
    /// `force(p, p_dot)` \[N\], inertial, at the point `offset` \[m\] of `frame`'s link, with
    /// that point's inertial position and velocity at `s` ([`Multibody::point_position`],
    /// [`Multibody::point_velocity`]). The same numbers as computing the kinematics, adding the
    /// force with [`Loads::add_inertial_force`] (when it is not zero) and calling
    /// `forward_dynamics`, with the joints' transforms computed once for both.
    pub fn forward_dynamics_with_point_force(
        &self,
        s: &State,
        efforts: &JointVector,
        loads: &Loads,
        frame: &Frame,
        offset: &Vector3<f64>,
        force: impl FnOnce(&Vector3<f64>, &Vector3<f64>) -> Vector3<f64>,
    ) -> DofVector {
        self.tree().forward_dynamics_with_point_force(s, efforts, loads, frame.body, &frame.placement, offset, force)
    }

    /// The inertial acceleration of the base origin `p_ddot = R (v_b_dot + omega x v_b)` [m/s^2]
    /// from generalized accelerations `a` at state `s` (the contract's state derivative).
    pub fn p_ddot<T: Scalar>(&self, s: &State<T>, a: &DofVector<T>) -> Vector3<T> {
        let vb = s.v.fixed_rows::<3>(0).into_owned();
        let w = s.omega();
        s.base.rotation * (a.fixed_rows::<3>(0) + w.cross(&vb))
    }

    /// The wrench the arm exerts on the base, and the joint efforts it needs, when the base
    /// moves with the state's twist and the base acceleration `base_accel = [v_b_dot,
    /// omega_dot]` (base coordinates) and the joints accelerate with `qdd`: recursive
    /// Newton-Euler over the arm's bodies only (what the reaction feed-forward compensates).
    /// With every body's acceleration given, the base's own Newton-Euler equation then reads
    /// `I_0 a_0 + v_0 x* I_0 v_0 = f_ext_0 + tau_0 + wrench` (tested).
    pub fn arm_reaction(&self, s: &State, base_accel: &Motion, qdd: &JointVector, loads: &Loads) -> ArmReaction {
        let mut a = DofVector::zeros();
        a.fixed_rows_mut::<6>(0).copy_from(base_accel);
        a.fixed_rows_mut::<MAX_JOINTS>(6).copy_from(qdd);
        // without the base's own terms, what is left at the base is what the arm's bodies need
        // from it: the arm's wrench on the base is its opposite
        let (need, efforts) = self.newton_euler(s, &a, loads, false);
        ArmReaction { wrench: -need, efforts }
    }

    /// What a joint-space arm law with gravity compensation and the reaction feed-forward needs at
    /// one measured state, on one set of joint transforms (the joints' `sincos` and the origins'
    /// products once instead of three times): `reaction`, [`Multibody::arm_reaction`] at `s`
    /// with `feed_forward = (base_accel, qdd)` and no loads (`None` without it); `gravity`, the
    /// efforts that hold the arm still against gravity at `s`'s attitude and joints
    /// ([`Multibody::arm_reaction`]'s efforts at zero rates and accelerations); and
    /// `joint_inertias`, [`Multibody::joint_inertias`]. The same numbers, bit for bit, as the
    /// three calls (tested).
    pub fn arm_terms(&self, s: &State, feed_forward: Option<(&Motion, &JointVector)>) -> ArmTerms {
        sized!(self.n, B => self.arm_terms_in::<B>(s, feed_forward))
    }

    #[inline(always)]
    fn arm_terms_in<const B: usize>(&self, s: &State, feed_forward: Option<(&Motion, &JointVector)>) -> ArmTerms {
        let mut local = [Transform::identity(); B];
        let mut twist = [Motion::zeros(); B];
        self.local_pass(s, &mut local, &mut twist);
        let none = Loads::zero();
        let reaction = feed_forward.map(|(base_accel, qdd)| {
            let mut a = DofVector::zeros();
            a.fixed_rows_mut::<6>(0).copy_from(base_accel);
            a.fixed_rows_mut::<MAX_JOINTS>(6).copy_from(qdd);
            let (need, efforts) = self.newton_euler_local(s, &local, &twist, &a, &none, false);
            ArmReaction { wrench: -need, efforts }
        });
        // at rest: the twists the local pass gives at zero rates, on the same transforms
        let rest = State { v: DofVector::zeros(), ..*s };
        let mut still = [Motion::zeros(); B];
        still[0] = rest.v.fixed_rows::<6>(0).into_owned();
        for &j in &self.order[..self.n] {
            let b = j + 1;
            still[b] = local[b].motion_to_child(&still[self.parent[j]]) + self.subspace(j) * rest.v[6 + j];
        }
        let (_, gravity) = self.newton_euler_local(&rest, &local, &still, &DofVector::zeros(), &none, false);
        ArmTerms { reaction, gravity, joint_inertias: self.joint_inertias_local(&local) }
    }

    /// Kinetic and potential energy at `s`.
    pub fn energy(&self, s: &State) -> Energy {
        let kin = self.kinematics(s);
        let mut t = 0.0;
        let mut u = 0.0;
        for b in 0..=self.n {
            let i = &self.inertia[b];
            t += 0.5 * kin.twist[b].dot(&i.apply(&kin.twist[b]));
            u -= i.mass * self.gravity.dot(&kin.pose[b].act_point(&i.com));
        }
        Energy { kinetic: t, potential: u }
    }

    /// The system's momentum in the inertial frame: `[linear [kg m/s]; angular about the
    /// inertial origin [kg m^2/s]]`. Its rate is the sum of the external wrenches (gravity and
    /// loads, about the origin); joint efforts are internal.
    pub fn momentum(&self, s: &State) -> Force {
        let kin = self.kinematics(s);
        let mut h = Force::zeros();
        for b in 0..=self.n {
            h += kin.pose[b].force_to_parent(&self.inertia[b].apply(&kin.twist[b]));
        }
        h
    }

    /// The sum of the external wrenches (loads and gravity) in the inertial frame, moments
    /// about the inertial origin (the momentum's rate), plus a base generalized force `tau_base`
    /// (a wrench in base coordinates).
    pub fn external_wrench(&self, s: &State, loads: &Loads, tau_base: &Force) -> Force {
        let kin = self.kinematics(s);
        let mut w = kin.pose[0].force_to_parent(tau_base);
        for b in 0..=self.n {
            let i = &self.inertia[b];
            let c = kin.pose[b].act_point(&i.com);
            let fg = self.gravity * i.mass;
            w += join(&fg, &c.cross(&fg)) + kin.pose[b].force_to_parent(&loads.wrench[b]);
        }
        w
    }
}

/// A tree's structure (a [`Multibody`]'s order, parents, joint kinds, axis shortcuts and size)
/// with its numbers (joint origins and axes, inertias, damping, gravity) in the scalar `T`: `f64`
/// for one tree ([`Multibody::tree`], the scalar path) or lanes of `f64` for `L` trees of one
/// structure side by side (`crate::multirotor::lanes`). The forward dynamics (the local pass,
/// ABA's passes, the base's solve) are written once here, over `T`.
#[derive(Clone, Copy, Debug)]
pub struct Tree<'a, T: Scalar> {
    pub(crate) mb: &'a Multibody,
    pub(crate) origin: &'a [Transform<T>; MAX_JOINTS],
    pub(crate) axis: &'a [Vector3<T>; MAX_JOINTS],
    pub(crate) inertia: &'a [Inertia<T>; MAX_BODIES],
    pub(crate) inertia6: &'a [Matrix6<T>; MAX_BODIES],
    pub(crate) damping: &'a JointVector<T>,
    pub(crate) gravity: &'a Vector3<T>,
}

/// `a` where `m` is set, else `b`, per entry.
#[inline(always)]
pub(crate) fn select6<T: Scalar>(m: T::Mask, a: &Vector6<T>, b: &Vector6<T>) -> Vector6<T> {
    Vector6::new(
        T::select(m, a[0], b[0]),
        T::select(m, a[1], b[1]),
        T::select(m, a[2], b[2]),
        T::select(m, a[3], b[3]),
        T::select(m, a[4], b[4]),
        T::select(m, a[5], b[5]),
    )
}

impl<'a, T: Scalar> Tree<'a, T> {
    /// The joint's motion subspace `S_j` in its body frame: `[0; axis]` rotational, `[axis; 0]`
    /// prismatic.
    #[inline(always)]
    pub fn subspace(&self, j: usize) -> Motion<T> {
        let a = self.axis[j];
        let z = T::zero();
        if self.mb.kind[j] == JointKind::Prismatic {
            Motion::new(a[0], a[1], a[2], z, z, z)
        } else {
            Motion::new(z, z, z, a[0], a[1], a[2])
        }
    }

    /// [`Multibody::joint_transform`].
    #[inline(always)]
    pub fn joint_transform(&self, j: usize, q: T) -> Transform<T> {
        let o = &self.origin[j];
        if self.mb.kind[j] == JointKind::Prismatic {
            return Transform { rotation: o.rotation, translation: o.translation + o.rotation * (self.axis[j] * q) };
        }
        let r = match self.mb.unit_row[j] {
            k @ 3..=5 => super::spatial::rot_unit(usize::from(k - 3), q),
            _ => super::spatial::rot_axis(&self.axis[j], q),
        };
        let rotation = if self.mb.plain_origin[j] { r } else { o.rotation * r };
        Transform { rotation, translation: o.translation }
    }

    /// `S_j^T f`: the component of a force along joint `j`'s motion subspace.
    #[inline(always)]
    pub(crate) fn s_dot(&self, j: usize, f: &Force<T>) -> T {
        match self.mb.unit_row[j] {
            GENERAL_AXIS => self.subspace(j).dot(f),
            r => f[usize::from(r)],
        }
    }

    /// `I S_j` for a 6x6 (rigid or articulated) inertia `I`.
    #[inline(always)]
    pub(crate) fn times_s(&self, j: usize, i: &Matrix6<T>) -> Force<T> {
        match self.mb.unit_row[j] {
            GENERAL_AXIS => i * self.subspace(j),
            r => i.column(usize::from(r)).into_owned(),
        }
    }

    /// The damping efforts `-damping_j qd_j`.
    #[inline(always)]
    pub fn damping_efforts(&self, qd: &JointVector<T>) -> JointVector<T> {
        -self.damping.component_mul(qd)
    }

    /// A link point's inertial position \[m\] and velocity \[m/s\] at `s`: the point `offset` of
    /// the link frame at `placement` in body `body` ([`Multibody::point_position`] and
    /// [`Multibody::point_velocity`] on [`Multibody::kinematics`], the same numbers).
    #[inline(always)]
    pub fn point_state(
        &self,
        s: &State<T>,
        body: usize,
        placement: &Transform<T>,
        offset: &Vector3<T>,
    ) -> (Vector3<T>, Vector3<T>) {
        sized!(self.mb.n, B => {
            let mut local = [Transform::eye(); B];
            let mut twist = [Motion::zeros(); B];
            self.local_pass(s, &mut local, &mut twist);
            let (p, v, _, _) = self.point_on(s, &local, &twist, body, placement, offset);
            (p, v)
        })
    }

    /// [`Tree::point_state`] on the local pass's transforms and twists, with the body's pose and
    /// the point in the body frame.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn point_on<const B: usize>(
        &self,
        s: &State<T>,
        local: &[Transform<T>; B],
        twist: &[Motion<T>; B],
        body: usize,
        placement: &Transform<T>,
        offset: &Vector3<T>,
    ) -> (Vector3<T>, Vector3<T>, Transform<T>, Vector3<T>) {
        // the body's pose: the chain from the base, composed root first (as `kinematics` does)
        let mut chain = [0usize; MAX_JOINTS];
        let mut len = 0;
        let mut b = body;
        while b != 0 {
            chain[len] = b;
            len += 1;
            b = self.mb.parent[b - 1];
        }
        let mut pose = s.base;
        for &b in chain[..len].iter().rev() {
            pose = pose.compose(&local[b]);
        }
        let r = placement.act_point(offset);
        let t = &twist[body];
        let p = pose.act_point(&r);
        let v = pose.rotation * (lin(t) + ang(t).cross(&r));
        (p, v, pose, r)
    }

    /// Each body's pose in its parent and its twist (what ABA, RNEA and CRBA need: no world
    /// poses), written into the first `n + 1` entries.
    #[inline(always)]
    pub(crate) fn local_pass<const B: usize>(
        &self,
        s: &State<T>,
        local: &mut [Transform<T>; B],
        twist: &mut [Motion<T>; B],
    ) {
        twist[0] = s.v.fixed_rows::<6>(0).into_owned();
        for &j in &self.mb.order[..self.mb.n] {
            let b = j + 1;
            let x = self.joint_transform(j, s.q[j]);
            twist[b] = x.motion_to_child(&twist[self.mb.parent[j]]) + self.subspace(j) * s.v[6 + j];
            local[b] = x;
        }
    }

    /// Forward dynamics by the articulated-body algorithm (RBDA Table 9.6, floating base): the
    /// generalized accelerations `[v_b_dot, omega_dot, qdd]` under the generalized forces `tau`
    /// (base rows: a wrench on the base in base coordinates; joint rows: efforts), the loads and
    /// gravity. No damping (pure rigid body, as Pinocchio's `aba`); see
    /// [`Multibody::forward_dynamics`]. Returns NaN where the articulated inertia is singular
    /// (which the builder's inertia checks exclude).
    pub fn aba(&self, s: &State<T>, tau: &DofVector<T>, loads: &Loads<T>) -> DofVector<T> {
        sized!(self.mb.n, B => self.aba_in::<B>(s, tau, loads))
    }

    #[inline(always)]
    pub(super) fn aba_in<const B: usize>(&self, s: &State<T>, tau: &DofVector<T>, loads: &Loads<T>) -> DofVector<T> {
        let mut local = [Transform::eye(); B];
        let mut twist = [Motion::zeros(); B];
        self.local_pass(s, &mut local, &mut twist);
        self.aba_local(s, &local, &twist, tau, loads, None)
    }

    /// ABA's three passes after the local pass (each body's pose in its parent and its twist).
    #[inline(always)]
    fn aba_local<const B: usize>(
        &self,
        s: &State<T>,
        local: &[Transform<T>; B],
        twist: &[Motion<T>; B],
        tau: &DofVector<T>,
        loads: &Loads<T>,
        extra: Option<(usize, Force<T>, T::Mask)>,
    ) -> DofVector<T> {
        let n = self.mb.n;
        // every body's articulated inertia starts as its rigid one
        let mut ia = [Matrix6::zeros(); B];
        ia[..=n].copy_from_slice(&self.inertia6[..=n]);
        let mut pa = [Force::zeros(); B];
        let mut c = [Motion::zeros(); B];
        let mut u = [Force::zeros(); B];
        let mut dinv = [T::zero(); B];
        let mut uj = [T::zero(); B];
        for b in 0..=n {
            let v = &twist[b];
            // `extra`: one more wrench on one body (the effector's contact force), added to its
            // load as `Loads` would add it, without copying the loads (on the lanes where it is
            // not zero: the others keep their load's bits)
            let w = match extra {
                Some((body, f, on)) if body == b => select6(on, &(loads.wrench[b] + f), &loads.wrench[b]),
                _ => loads.wrench[b],
            };
            pa[b] = cross_force(v, &self.inertia[b].apply(v)) - w;
        }
        for &j in &self.mb.order[..n] {
            let b = j + 1;
            c[b] = cross_motion(&twist[b], &(self.subspace(j) * s.v[6 + j]));
        }
        for &j in self.mb.order[..n].iter().rev() {
            let b = j + 1;
            u[j] = self.times_s(j, &ia[b]);
            let d = self.s_dot(j, &u[j]);
            dinv[j] = T::one() / d;
            uj[j] = tau[6 + j] - self.s_dot(j, &pa[b]);
            // I^a - U D^-1 U^T, symmetric: computed on and above the diagonal and mirrored
            let ud = u[j] * dinv[j];
            let mut iab = ia[b];
            for col in 0..6 {
                for row in 0..=col {
                    let v = ia[b][(row, col)] - ud[row] * u[j][col];
                    iab[(row, col)] = v;
                    iab[(col, row)] = v;
                }
            }
            let pab = pa[b] + iab * c[b] + u[j] * (uj[j] * dinv[j]);
            let p = self.mb.parent[j];
            add_inertia_to_parent(&local[b], &iab, &mut ia[p]);
            pa[p] += local[b].force_to_parent(&pab);
        }
        let mut acc = [Motion::zeros(); B];
        let rhs: Force<T> = tau.fixed_rows::<6>(0).into_owned() - pa[0];
        acc[0] = solve_spd6(&ia[0], &rhs);
        let mut out = DofVector::zeros();
        let g = s.base.rotation.transpose() * *self.gravity;
        for r in 0..3 {
            out[r] = acc[0][r] + g[r];
            out[3 + r] = acc[0][3 + r];
        }
        for &j in &self.mb.order[..n] {
            let b = j + 1;
            let ap = local[b].motion_to_child(&acc[self.mb.parent[j]]) + c[b];
            let qdd = (uj[j] - u[j].dot(&ap)) * dinv[j];
            out[6 + j] = qdd;
            acc[b] = ap + self.subspace(j) * qdd;
        }
        out
    }

    /// The plant's forward dynamics: [`Multibody::aba`] with the joint efforts `efforts` plus
    /// the damping `-damping_j qd_j`, no generalized force on the base (rotor thrust, contact
    /// and wind come as `loads`).
    pub fn forward_dynamics(&self, s: &State<T>, efforts: &JointVector<T>, loads: &Loads<T>) -> DofVector<T> {
        let mut tau = DofVector::<T>::zeros();
        let e = efforts + self.damping_efforts(&s.qd());
        tau.fixed_rows_mut::<MAX_JOINTS>(6).copy_from(&e);
        self.aba(s, &tau, loads)
    }

    /// [`Tree::forward_dynamics`] with, besides `loads`, a force that depends on where a
    /// link point is and how fast it moves (a wall's contact force on the end effector):
    /// `force(p, p_dot)` \[N\], inertial, at the point `offset` \[m\] of `frame`'s link, with
    /// that point's inertial position and velocity at `s` ([`Multibody::point_position`],
    /// [`Multibody::point_velocity`]). The same numbers as computing the kinematics, adding the
    /// force with [`Loads::add_inertial_force`] (when it is not zero) and calling
    /// `forward_dynamics`, with the joints' transforms computed once for both.
    #[allow(clippy::too_many_arguments)] // the body, placement and offset of a point, as `Frame` splits them
    pub fn forward_dynamics_with_point_force(
        &self,
        s: &State<T>,
        efforts: &JointVector<T>,
        loads: &Loads<T>,
        body: usize,
        placement: &Transform<T>,
        offset: &Vector3<T>,
        force: impl FnOnce(&Vector3<T>, &Vector3<T>) -> Vector3<T>,
    ) -> DofVector<T> {
        sized!(self.mb.n, B => self.point_force_in::<B>(s, efforts, loads, body, placement, offset, force))
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the body, placement and offset of a point, as `Frame` splits them
    fn point_force_in<const B: usize>(
        &self,
        s: &State<T>,
        efforts: &JointVector<T>,
        loads: &Loads<T>,
        body: usize,
        placement: &Transform<T>,
        offset: &Vector3<T>,
        force: impl FnOnce(&Vector3<T>, &Vector3<T>) -> Vector3<T>,
    ) -> DofVector<T> {
        let mut local = [Transform::eye(); B];
        let mut twist = [Motion::zeros(); B];
        self.local_pass(s, &mut local, &mut twist);
        let (p, v, pose, r) = self.point_on(s, &local, &twist, body, placement, offset);
        let f = force(&p, &v);
        let mut tau = DofVector::<T>::zeros();
        let e = efforts + self.damping_efforts(&s.qd());
        tau.fixed_rows_mut::<MAX_JOINTS>(6).copy_from(&e);
        // a zero force (out of contact, no load) is not added: a branch of the scalar path, a mask
        // on the lanes
        let z = T::zero();
        let zero = f[0].eq(z).and(f[1].eq(z)).and(f[2].eq(z));
        if zero.all() {
            return self.aba_local(s, &local, &twist, &tau, loads, None);
        }
        let fb = pose.rotation.transpose() * f;
        self.aba_local(s, &local, &twist, &tau, loads, Some((body, join(&fb, &r.cross(&fb)), zero.not())))
    }
}

/// Solves `m x = b` for a symmetric positive definite 6x6 `m` (the base's articulated inertia)
/// by an unrolled Cholesky factorization; NaN when `m` is not positive definite.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // triangular index loops read as the textbook's
fn solve_spd6<T: Scalar>(m: &Matrix6<T>, b: &Vector6<T>) -> Vector6<T> {
    let zero = T::zero();
    let mut l = [[zero; 6]; 6];
    // lanes whose matrix is not positive definite: the scalar path returns NaN there at once; a
    // lane finishes the (meaningless) arithmetic and takes NaN at the end
    let mut bad = <T::Mask as RealMask>::splat(false);
    for j in 0..6 {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        let not_spd = d.gt(zero).not(); // `d.is_nan() || d <= 0.0`
        if not_spd.all() {
            return Vector6::repeat(T::splat(f64::NAN));
        }
        if not_spd.any() {
            // (never on the scalar path: `any` is `all` there)
            bad = bad.or(not_spd);
        }
        let dj = d.sqrt();
        l[j][j] = dj;
        let inv = T::one() / dj;
        for i in j + 1..6 {
            let mut v = m[(i, j)];
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            l[i][j] = v * inv;
        }
    }
    let mut y = [zero; 6];
    for i in 0..6 {
        let mut v = b[i];
        for k in 0..i {
            v -= l[i][k] * y[k];
        }
        y[i] = v / l[i][i];
    }
    let mut x = Vector6::zeros();
    for i in (0..6).rev() {
        let mut v = y[i];
        for k in i + 1..6 {
            v -= l[k][i] * x[k];
        }
        x[i] = v / l[i][i];
    }
    if bad.any() {
        let nan = T::splat(f64::NAN);
        for i in 0..6 {
            x[i] = T::select(bad, nan, x[i]);
        }
    }
    x
}
