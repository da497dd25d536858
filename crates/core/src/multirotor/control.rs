//! Multirotor controllers (docs/multirotor.md, "Controllers"): what they measure
//! ([`MeasurementMr`]), follow ([`ReferenceMr`]) and return ([`OutputMr`]), and the shipped laws
//! ([`ShippedControllerMr`]):
//!
//! - `open-loop`: a constant input `[T_1 .. T_n, tau_1 .. tau_k]` (the contract's);
//! - `geometric`: the geometric tracking law on SE(3) of T. Lee, M. Leok, N. H. McClamroch,
//!   "Geometric tracking control of a quadrotor UAV on SE(3)", CDC 2010 (eqs. (15)-(16) there,
//!   written here with z up), its wrench allocated to the rotors ([`Allocation`]), and a
//!   joint-space PD with gravity compensation for the arm;
//! - `geometric-ff`: the same, with the arm's reaction wrench on the base fed forward — the
//!   paper's idea (the modified thrust vectoring eq. (16) and the feed-forward of eq. (21))
//!   generalised to a multirotor: the reaction is computed by recursive Newton-Euler at the
//!   measured state with the reference's joint accelerations ([`Multibody::arm_reaction`]).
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

use super::model::{body_state, LimitsMr, ParamsMr};
use super::rotors::Allocation;
use super::{idx, InputMr, StateMr, INPUTS, MAX_JOINTS, MAX_ROTORS};
use crate::control::Controller;
use crate::family::{Multirotor, Space};
#[allow(unused_imports)] // the docs' links
use crate::multibody::Multibody;
use crate::multibody::{DofVector, JointVector, Loads};
use crate::reference::Sample;
use crate::spatial::rotation::hat;
use nalgebra::{Matrix3, Vector3, Vector6};

/// What a multirotor controller reads: the state and the contact-force reading f_c \[N\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementMr {
    /// The measured state.
    pub state: StateMr,
    /// The force sensor's reading \[N\].
    pub contact_force: f64,
}

/// The reference sample: base position and heading, the joints, the effector's reach, the force
/// set point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceMr {
    /// x* \[m\]
    pub x: Sample,
    /// y* \[m\]
    pub y: Sample,
    /// z* \[m\]
    pub z: Sample,
    /// yaw* \[rad\]
    pub yaw: Sample,
    /// q_j* per joint \[rad or m\]
    pub joints: [Sample; MAX_JOINTS],
    /// f_c* \[N\]
    pub f_c: Sample,
    /// The scenario's `reference.d_e`: the effector's reach along the wall's inward normal nu
    /// from the base, `nu . (p_e* - p*)` \[m\] (the planar contract's d_e, the arm's extension
    /// towards the wall, on an arm of revolute joints; [`super::interaction`], "The effector's
    /// set point"). A NaN value (the default) leaves the effector where the joints' set points
    /// put it.
    pub reach: Sample,
    /// A shift of the effector's set point along nu on top of that \[m\] (0 from a scenario; the
    /// admittance's shaped set point, [`super::interaction`]).
    pub d_e: Sample,
}

impl Default for ReferenceMr {
    fn default() -> Self {
        let z = Sample::default();
        ReferenceMr {
            x: z,
            y: z,
            z,
            yaw: z,
            joints: [z; MAX_JOINTS],
            f_c: z,
            reach: Sample { value: f64::NAN, ..z },
            d_e: z,
        }
    }
}

/// What a control sample produces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OutputMr {
    /// The input applied (clamped).
    pub input: InputMr,
    /// The input commanded before clamping.
    pub commanded: InputMr,
    /// Which inputs were clamped.
    pub saturated: [bool; INPUTS],
    /// The base wrench the law asked of the rotors `[F; M]` \[N, N m\] (base frame; 0 open loop).
    pub wrench: [f64; 6],
    /// Whether the allocation had to leave the least-squares thrusts (a rotor at its range).
    pub allocation_saturated: bool,
    /// The interaction laws' estimates (NaN where the law has none).
    pub diagnostics: crate::control::Diagnostics,
}

impl OutputMr {
    /// The output of a law that commands `u` directly.
    pub fn from_command(u: InputMr) -> Self {
        OutputMr { input: u, commanded: u, ..OutputMr::default() }
    }
    /// Clamp the command to `limits` (input and flags recomputed).
    pub fn clamp_to(&mut self, limits: &LimitsMr) {
        for i in 0..INPUTS {
            let (v, s) = limits.ranges[i].clamp(self.commanded[i]);
            self.input[i] = v;
            self.saturated[i] = s;
        }
    }
}

impl Space for Multirotor {
    type Measurement = MeasurementMr;
    type Reference = ReferenceMr;
    type Output = OutputMr;
}

/// The gains of the geometric law and the joint PD.
#[derive(Clone, Copy, Debug, PartialEq)]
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
}

impl Geometric {
    /// The law for `model`.
    pub fn new(gains: GeometricGains, model: ParamsMr, feed_forward: bool) -> Self {
        Geometric { gains, model, allocation: Allocation::new(&model.rotors, model.rotor_count), feed_forward }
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
        let vb = s.v.fixed_rows::<3>(0).into_owned();
        let vb_dot = s.base.rotation.transpose() * p_ddot - s.omega().cross(&vb);
        let a0 = Vector6::new(vb_dot[0], vb_dot[1], vb_dot[2], 0.0, 0.0, 0.0);
        -self.model.body.arm_reaction(&s, &a0, qdd, loads).wrench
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

    fn update(&self, x: &StateMr, r: &ReferenceMr) -> OutputMr {
        let w = self.base_wrench(x, r);
        let (mut u, sat) = self.allocate(&w);
        let tg = self.gravity_efforts(x);
        let body = &self.model.body;
        // the mass matrix's joint diagonal only (the same numbers as `crba`'s, a fifth of its work)
        let m_diag = body.joint_inertias(&body_state(x));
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

/// `vee` of a skew matrix.
#[inline]
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}

/// The laws a scenario file names (`controller.kind`). The geometric variant carries the model
/// (a few kB); the controller is built once per run and must stay `Copy` like the plant, so it is
/// not boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShippedControllerMr {
    /// `open-loop`: a constant input.
    OpenLoop(InputMr),
    /// `geometric` / `geometric-ff`.
    Geometric(Geometric),
    /// One of the six interaction laws on the geometric cascade ([`super::interaction`]).
    Interaction(super::interaction::InteractionMr),
}

impl Controller<Multirotor> for ShippedControllerMr {
    type Memory = super::interaction::LawMemoryMr;
    fn init(&self) -> super::interaction::LawMemoryMr {
        match self {
            ShippedControllerMr::Interaction(i) => i.init(),
            _ => Default::default(),
        }
    }
    fn update(
        &self,
        mem: &mut super::interaction::LawMemoryMr,
        t: f64,
        m: &MeasurementMr,
        r: &ReferenceMr,
    ) -> OutputMr {
        match self {
            ShippedControllerMr::OpenLoop(u) => OutputMr::from_command(*u),
            ShippedControllerMr::Geometric(g) => g.update(&m.state, r),
            ShippedControllerMr::Interaction(i) => i.update(mem, t, m, r),
        }
    }
}
