//! The geometric SE(3) law with control allocation and the joint-space PD ([`Geometric`], the
//! `geometric` and `geometric-ff` kinds; docs/multirotor.md, "Controllers"), the base of the
//! interaction laws' cascade ([`super::interaction`]).
//!
//! ## The geometric law (z up, `e3 = [0, 0, 1]`)
//! `e_x = p - p*`, `e_v = p_dot - p_dot*`,
//! `F_d = -k_x e_x - k_v e_v + m g e3 + m p_ddot* + R f_arm`, thrust `f = F_d . R e3`,
//! `b3 = F_d / |F_d|`, `b1* = [cos yaw*, sin yaw*, 0]`, `b2 = b3 x b1* / |b3 x b1*|`,
//! `R_d = [b2 x b3, b2, b3]`; `e_R = 1/2 vee(R_d^T R - R^T R_d)`, `e_W = omega` (the desired body
//! rate and its derivative are taken as zero: set-point regulation and slow references, the
//! scenarios' case), `M = -k_R e_R - k_W e_W + omega x J omega + n_arm`. The base wrench
//! `[M; 0, 0, f]` goes to the allocation.
//!
//! - plain law (`geometric`): `m` the whole vehicle's mass, `f_arm = 0`, `n_arm = 0`;
//! - feed-forward (`geometric-ff`): `m` the base's mass and `[f_arm; n_arm]` the wrench the base
//!   must apply to the arm (the negative of the arm's reaction on it, base frame), from
//!   [`Multibody::arm_reaction`] (recursive Newton-Euler over the arm) with the base accelerating
//!   at `p_ddot*` and the joints at `q_ddot*` (gravity included).
//!
//! `J` is the base's rotational inertia about its origin (the shipped URDFs put the base's centre
//! of mass there).
//!
//! ## The arm
//! `tau_j = tau_g,j(q) + b_j q_dot_j* + M_jj (q_ddot_j* + k_p (q_j* - q_j) + k_d (q_dot_j* -
//! q_dot_j))`: a PD per joint with gravity compensation, `tau_g` the efforts that hold the arm
//! still against gravity at the measured attitude ([`Multibody::arm_reaction`] with zero rates
//! and accelerations), the URDF damping `b_j` of the reference's rate compensated, and the gains
//! scaled by the joint's own inertia `M_jj` (the diagonal of the mass matrix,
//! [`Multibody::joint_inertias`]) so that `k_p` \[1/s^2\] and `k_d` \[1/s\] set the same natural frequency
//! on a 0.03 kg wrist as on the 0.12 kg first link.
//!
//! With a task-space set point (`reference.d_e`, [`Geometric::reach`]) the joints' set points
//! `q*, q_dot*, q_ddot*` are the arm's inverse kinematics of the effector's set point
//! ([`ArmIk`], damped least squares) instead of `reference.joints`, which then only start it.

use super::model::{body_state, ParamsMr};
use super::reach::ArmIk;
use super::rotors::Allocation;
use super::space::{OutputMr, ReferenceMr};
use super::{idx, InputMr, StateMr, INPUTS, MAX_ROTORS};
#[allow(unused_imports)] // the docs' links
use crate::multibody::Multibody;
use crate::multibody::{DofVector, JointVector, Loads, State};
use crate::spatial::rotation::hat;
use nalgebra::{Matrix3, Vector3, Vector6};

/// The gains of the geometric law and the joint PD. With the `serde` feature, the field names
/// are the scenario file's `[controller]` keys (unset: [`GeometricGains::DEFAULT`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct GeometricGains {
    /// k_x \[N/m\].
    pub kx: f64,
    /// k_v \[N s/m\].
    pub kv: f64,
    /// k_R \[N m/rad\].
    pub kr: f64,
    /// k_W \[N m s/rad\].
    pub kw: f64,
    /// Joint k_p \[1/s^2\] (scaled by the joint's inertia).
    pub kp_joint: f64,
    /// Joint k_d \[1/s\] (scaled by the joint's inertia).
    pub kd_joint: f64,
}

impl GeometricGains {
    /// The shipped defaults (docs/multirotor.md).
    pub const DEFAULT: Self = Self { kx: 16.0, kv: 8.0, kr: 4.0, kw: 0.6, kp_joint: 400.0, kd_joint: 40.0 };
}

impl Default for GeometricGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The geometric SE(3) law with allocation and the joint PD (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometric {
    /// Gains.
    pub gains: GeometricGains,
    /// The parameters the law believes.
    pub model: ParamsMr,
    /// The rotors' allocation.
    pub allocation: Allocation,
    /// Feed the arm's reaction wrench forward (`geometric-ff`) or not (`geometric`).
    pub feed_forward: bool,
    /// The task-space set point: with `reference.d_e` the joints' set points come from the arm's
    /// inverse kinematics of the effector's set point ([`ArmIk`]; `None`: `reference.joints`).
    pub reach: Option<ArmIk>,
}

impl Geometric {
    /// The law for `model`.
    pub fn new(gains: GeometricGains, model: ParamsMr, feed_forward: bool) -> Self {
        Geometric {
            gains,
            model,
            allocation: Allocation::new(&model.rotors, model.rotor_count),
            feed_forward,
            reach: None,
        }
    }

    /// The law with the reach set point along the wall's inward normal `nu` ([`ArmIk`]).
    pub fn with_reach(mut self, nu: Vector3<f64>) -> Self {
        self.reach = Some(ArmIk::new(nu));
        self
    }

    /// The reference the joint PD follows: `r` with the joints' set points from the inverse
    /// kinematics when [`Geometric::reach`] is set and the reach is (module docs).
    pub fn joint_reference(&self, r: &ReferenceMr) -> ReferenceMr {
        let mut out = *r;
        if let Some((joints, _)) = self.reach.and_then(|ik| ik.joint_set_points(&self.model, r)) {
            out.joints = joints;
        }
        out
    }

    /// The wrench the base exerts on the arm `[f; n]` (base frame, at its origin) with the base
    /// accelerating at `p_ddot` (inertial) and the joints at `qdd`: the negative of the arm's
    /// reaction on the base.
    pub fn arm_wrench(&self, x: &StateMr, p_ddot: &Vector3<f64>, qdd: &JointVector) -> Vector6<f64> {
        self.arm_wrench_under(x, p_ddot, qdd, &Loads::zero())
    }

    /// [`Geometric::arm_wrench`] with external `loads` on the arm's bodies (the wall's expected
    /// push on the effector, [`super::interaction`]).
    pub fn arm_wrench_under(
        &self,
        x: &StateMr,
        p_ddot: &Vector3<f64>,
        qdd: &JointVector,
        loads: &Loads,
    ) -> Vector6<f64> {
        let s = body_state(x);
        -self.model.body.arm_reaction(&s, &base_accel(&s, p_ddot), qdd, loads).wrench
    }

    /// The efforts that hold the arm still against gravity at the state's attitude and joints.
    pub fn gravity_efforts(&self, x: &StateMr) -> JointVector {
        let mut s = body_state(x);
        s.v = DofVector::zeros();
        self.model.body.arm_reaction(&s, &Vector6::zeros(), &JointVector::zeros(), &Loads::zero()).efforts
    }

    /// The base wrench `[0, 0, f; M]` the law commands (module docs).
    pub fn base_wrench(&self, x: &StateMr, r: &ReferenceMr) -> Vector6<f64> {
        let arm = if self.feed_forward {
            let mut qdd = JointVector::zeros();
            for (j, s) in r.joints.iter().enumerate() {
                qdd[j] = s.d2;
            }
            self.arm_wrench(x, &Vector3::new(r.x.d2, r.y.d2, r.z.d2), &qdd)
        } else {
            Vector6::zeros()
        };
        self.wrench_for(x, self.control_vector(x, r), &arm, r.yaw.value)
    }

    /// The control vector `F_d` without the arm's force: `-k_x e_x - k_v e_v - m g0 + m
    /// p_ddot*` \[N\], inertial (`m` the base's mass with the feed-forward, the whole vehicle's
    /// without).
    pub fn control_vector(&self, x: &StateMr, r: &ReferenceMr) -> Vector3<f64> {
        let g = &self.gains;
        let m = &self.model;
        let pd = Vector3::new(r.x.value, r.y.value, r.z.value);
        let vd = Vector3::new(r.x.d1, r.y.d1, r.z.d1);
        let ad = Vector3::new(r.x.d2, r.y.d2, r.z.d2);
        let mass = if self.feed_forward { m.body.body_inertia(0).mass } else { m.body.total_mass() };
        -(super::position(x) - pd) * g.kx - (super::velocity(x) - vd) * g.kv - m.body.gravity * mass + ad * mass
    }

    /// The base wrench `[0, 0, f; M]` for the control vector `v_c` (inertial), the wrench the
    /// base must apply to the arm `arm = [f_arm; n_arm]` (base frame; zero for the plain law) and
    /// the heading `yaw*`: `F_d = v_c + R f_arm`, `f = F_d . R e3`, `R_d` from `b3 = F_d / |F_d|`
    /// and `b1*`, `M = -k_R e_R - k_W omega + omega x J omega + n_arm` (module docs).
    pub fn wrench_for(&self, x: &StateMr, v_c: Vector3<f64>, arm: &Vector6<f64>, yaw: f64) -> Vector6<f64> {
        let g = &self.gains;
        let rot = super::rotation(x);
        let omega = super::body_rates(x);
        let e3 = Vector3::z();
        let base = self.model.body.body_inertia(0);
        let f_d = v_c + rot * arm.fixed_rows::<3>(0);
        let n_arm = arm.fixed_rows::<3>(3).into_owned();
        let thrust = f_d.dot(&(rot * e3));
        let b3 = f_d.try_normalize(1e-9).unwrap_or(e3);
        let (sy, cy) = libm::sincos(yaw);
        let b1c = Vector3::new(cy, sy, 0.0);
        let b2 = b3.cross(&b1c).try_normalize(1e-9).unwrap_or(Vector3::y());
        let rd = Matrix3::from_columns(&[b2.cross(&b3), b2, b3]);
        let er = vee(&(rd.transpose() * rot - rot.transpose() * rd)) * 0.5;
        // the base's rotational inertia about its origin
        let j0 = base.inertia - hat(&base.com) * hat(&base.com) * base.mass;
        let moment = -er * g.kr - omega * g.kw + omega.cross(&(j0 * omega)) + n_arm;
        Vector6::new(0.0, 0.0, thrust, moment[0], moment[1], moment[2])
    }

    /// The thrusts for a base wrench (the allocation) in the input layout, and whether the
    /// allocation left the least-squares solution.
    pub fn allocate(&self, w: &Vector6<f64>) -> (InputMr, bool) {
        let (t, sat) = self.allocation.allocate(w);
        let mut u = [0.0; INPUTS];
        u[..MAX_ROTORS].copy_from_slice(t.as_slice());
        (u, sat)
    }

    /// One control sample at the measured state `x` (module docs).
    ///
    /// The numbers of [`Geometric::base_wrench`], [`Geometric::gravity_efforts`] and
    /// [`Multibody::joint_inertias`] (the mass matrix's joint diagonal, not the whole CRBA), from
    /// one [`Multibody::arm_terms`]: one rigid-body state and one set of joint transforms for
    /// the three recursions (tested against the separate calls).
    pub fn update(&self, x: &StateMr, r: &ReferenceMr) -> OutputMr {
        let ik;
        let r = if self.reach.is_some() {
            ik = self.joint_reference(r);
            &ik
        } else {
            r
        };
        let body = &self.model.body;
        let s = body_state(x);
        let mut qdd = JointVector::zeros();
        for (j, sample) in r.joints.iter().enumerate() {
            qdd[j] = sample.d2;
        }
        let a0 = base_accel(&s, &Vector3::new(r.x.d2, r.y.d2, r.z.d2));
        let terms = body.arm_terms(&s, self.feed_forward.then_some((&a0, &qdd)));
        let arm = terms.reaction.map_or_else(Vector6::zeros, |re| -re.wrench);
        let w = self.wrench_for(x, self.control_vector(x, r), &arm, r.yaw.value);
        let (mut u, sat) = self.allocate(&w);
        let (tg, m_diag) = (terms.gravity, terms.joint_inertias);
        let g = &self.gains;
        for j in 0..self.model.joints() {
            let (q, qd) = (x[idx::JOINTS + j], x[idx::JOINT_RATES + j]);
            let s = &r.joints[j];
            let m_jj = m_diag[j];
            let pd = s.d2 + g.kp_joint * (s.value - q) + g.kd_joint * (s.d1 - qd);
            u[MAX_ROTORS + j] = tg[j] + body.damping()[j] * s.d1 + m_jj * pd;
        }
        let mut wrench = [0.0; 6];
        wrench.copy_from_slice(w.as_slice());
        OutputMr { input: u, commanded: u, wrench, allocation_saturated: sat, ..OutputMr::default() }
    }
}

/// The base's acceleration `[v_b_dot; 0]` (base frame) when its origin accelerates at `p_ddot`
/// (inertial) and it does not turn faster: `v_b_dot = R^T p_ddot - omega x v_b`.
#[inline]
fn base_accel(s: &State, p_ddot: &Vector3<f64>) -> Vector6<f64> {
    let vb = s.v.fixed_rows::<3>(0).into_owned();
    let vb_dot = s.base.rotation.transpose() * p_ddot - s.omega().cross(&vb);
    Vector6::new(vb_dot[0], vb_dot[1], vb_dot[2], 0.0, 0.0, 0.0)
}

/// `vee` of a skew matrix.
#[inline]
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}
