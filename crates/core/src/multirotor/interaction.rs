//! The six interaction laws (`paper-integral`, `impedance`, `admittance`, `hybrid-force`,
//! `observer-force`, `energy-tank`, [`crate::interaction`]) on the multirotor: the family's
//! contact-frame cascade ([`CascadeMr`], the [`ContactCascade`] the laws are written over), so
//! each law is the same generic function as on the planar and 3-D plants (docs/multirotor.md,
//! "Interaction laws").
//!
//! ## The cascade
//! - **Base**: the geometric SE(3) law ([`Geometric`], Lee, Leok, McClamroch, CDC 2010): the
//!   laws' control vector `v_c` is its `F_d` without the arm's force
//!   ([`Geometric::control_vector`]), the base wrench follows from `v_c + R f_arm`
//!   ([`Geometric::wrench_for`]) and goes to the allocation. With the reaction feed-forward
//!   (`geometric-ff`, `feed_forward = true`) `[f_arm; n_arm]` is the wrench the base must apply
//!   to the arm, by recursive Newton-Euler at the measured state with the base accelerating at
//!   `p_ddot*`, the joints at rest, gravity and the wall's expected push `-F` on the effector
//!   (the arm pushes with `F`, the wall pushes back): the generalisation of the paper's modified
//!   thrust vectoring, eq. (16), which absorbs the arm's force into the thrust vector.
//! - **Arm**: a task-space force `F` on the effector point (inertial) through the effector
//!   Jacobian's transpose, plus gravity compensation:
//!   `tau = tau_g(q) + P (b qd) + J_q^T F` ([`ArmMr`]), `J_q` the joint columns of the point Jacobian
//!   ([`crate::multibody::Multibody::point_jacobian`], virtual work: `F . delta p_e = (J_q^T
//!   F) . delta q`), `tau_g` the efforts that hold the arm still against gravity at the measured
//!   attitude ([`Geometric::gravity_efforts`]), `P (b qd)` the URDF's viscous joint damping at
//!   the measured rates cancelled where it reaches the effector (`P = J_q^T (J_q J_q^T)^+ J_q`;
//!   without it the hexacopter's 0.1 N m s/rad per joint, about 10 N s/m at the gripper, slows
//!   the guarded approach to a third of `v_a`), kept in the null space, where it damps the
//!   self-motion of a redundant arm (the hexacopter's three parallel joints move the gripper in
//!   a plane: one joint too many). Because `tau_g` carries the whole arm's weight,
//!   `F` is everything the arm pushes with but its weight, and the contact frame's
//!   `F_n = nu . F` (at rest in contact `f_c = F_n`).
//! - **The family's own arm law** (what `paper_arm` is on this family, the laws' "position
//!   control"): a Cartesian PD of the effector point towards its set point,
//!   `F = m_e (p_e*'' + k_p (p_e* - p_e) + k_d (p_e*' - p_e'))`, with the joint PD's gains
//!   `kp_joint` \[1/s^2\] and `kd_joint` \[1/s\] and `m_e` the effector's apparent mass along the
//!   wall normal at the initial configuration (Khatib's operational-space inertia,
//!   `1 / (nu^T J_q M_qq^-1 J_q^T nu)`, the arm's joint block of the mass matrix): the same
//!   natural frequency as the joint PD, in the task space where the laws act.
//!
//! ## The contact frame on a revolute arm (`d_e` and the momentum)
//! A revolute arm has no `d_e` joint. Its analogue here is the effector's **reach along the
//! normal**, `d_e = nu . (p_e - p)` (from the base origin; rate `nu . (p_e_dot - p_dot)`), with
//! `c_e = 1`: the task force along the normal is exactly the laws' `f_e`. So the guarded
//! approach's stroke `approach_stroke` is a range of that reach, the admittance's shaped set point
//! shifts the effector's set point along nu (`ReferenceMr::d_e`), and `paper-integral`'s
//! `ki_arm` integrates the reach error.
//!
//! The momentum observer (`observer-force`) watches the **whole vehicle's linear momentum along
//! the normal**, `p = nu . P` (`P` the sum of every body's momentum,
//! [`crate::multibody::Multibody::momentum`]): the joint efforts are internal, so Newton's second
//! law gives `p_dot = nu . R sum_i T_i a_i + M nu . g0 - f_c` exactly (friction is tangential,
//! `c_e = 1`), with the rotors' force as the law's "applied f_e" (the clamped thrusts at the
//! sample's attitude, held over the period: exact up to the attitude's change within a period)
//! and `M g0` as beta. It needs the masses and the rotor table, not the arm's dynamics.
//!
//! ## The effector's set point
//! The references' base pose with a level body at the heading, `(p*, Rz(yaw*))`, and the joints
//! at `q*`: `p_0* = FK(p*, Rz(yaw*), q*)` (the 3-D cascade's "level body at the reference
//! heading"). With `reference.d_e` (the reach r*, [`ReferenceMr::reach`]) its normal part is
//! replaced: `p_e* = p_0* + nu (r* - nu . (p_0* - p*))`, so that `nu . (p_e* - p*) = r*` exactly
//! and the tangential part stays where the joints put it: the arm reaches towards the wall by r*
//! while the base holds p* (the planar d_e*, the arm's extension, with the base's set point
//! fixed). Unset (NaN), `p_e* = p_0*`. The admittance's shift adds `nu d_e` on top. Its rate from the kinematics with the references' rates, its
//! acceleration the central difference of that rate along the references' second-order Taylor
//! expansion over `+-1 ms` (exact for constant references and for references with constant
//! second derivatives up to the kinematics' curvature, O(h^2)).

use super::geometric::Geometric;
use super::model::body_state;
use super::reach::{with_reach, SET_POINT_H};
use super::space::{OutputMr, ReferenceMr};
use super::{idx, StateMr, MAX_ROTORS};
use crate::control::{Controller, Diagnostics};
use crate::family::{Multirotor, Space};
use crate::interaction::{
    Admittance, AdmittanceGains, AdmittanceMemory, ContactCascade, EnergyTank, EnergyTankGains, EnergyTankMemory,
    HybridForce, HybridForceGains, HybridForceMemory, Impedance, ImpedanceGains, IntegralGains, IntegralMemory,
    ObserverForce, ObserverForceGains, ObserverForceMemory, PaperIntegral, WallFrame,
};
use crate::multibody::{JointVector, Kinematics, Loads, PointJacobian, State};
use crate::reference::Sample;
use nalgebra::{Matrix3, Vector3};

/// The arm's command on the multirotor: `tau = tau_g + P (b qd) + J_q^T F` (`P` the task
/// part, [`CascadeMr::task_part`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmMr {
    /// The joint-space part \[N m or N\]: the gravity compensation `tau_g(q)`.
    pub tau: JointVector,
    /// The task-space force on the effector in the contact basis, `B^T F = [F_n, F_t1, F_t2]`
    /// \[N\] (normal first).
    pub force: [f64; 3],
}

/// The multirotor's contact-frame cascade (module docs): the geometric law, the wall's frame
/// and the effector's apparent mass along the normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CascadeMr {
    /// The geometric law (base, allocation, gains, the model it believes).
    pub law: Geometric,
    /// The wall the laws push on.
    pub wall: WallFrame,
    /// m_e \[kg\]: the effector's apparent mass along the normal (module docs).
    pub effector_mass: f64,
}

impl CascadeMr {
    /// The cascade of `law` pushing on `wall`, its apparent mass taken at the state `x0`.
    pub fn new(law: Geometric, wall: WallFrame, x0: &StateMr) -> Self {
        let mut c = CascadeMr { law, wall, effector_mass: 0.0 };
        c.effector_mass = c.apparent_mass(x0);
        c
    }

    /// `1 / (nu^T J_q M_qq^-1 J_q^T nu)` at `x` \[kg\] (the arm's joint block of the mass
    /// matrix; the arm's mass when the normal is out of the arm's reach).
    pub fn apparent_mass(&self, x: &StateMr) -> f64 {
        let body = &self.law.model.body;
        let n = body.joints();
        let s = body_state(x);
        let jac = self.jacobian(&body.kinematics(&s));
        let m = body.crba(&s);
        let arm_mass = body.total_mass() - body.body_inertia(0).mass;
        // J_n = nu^T J_q (1 x n), solve M_qq y = J_n^T by Cholesky on the n x n block
        let mut mqq =
            nalgebra::SMatrix::<f64, { crate::multibody::MAX_JOINTS }, { crate::multibody::MAX_JOINTS }>::identity();
        let mut jn = JointVector::zeros();
        for i in 0..n {
            jn[i] = self.wall.nu.dot(&jac.column(6 + i).into_owned());
            for j in 0..n {
                mqq[(i, j)] = m[(6 + i, 6 + j)];
            }
        }
        let den = match mqq.cholesky() {
            Some(ch) => jn.dot(&ch.solve(&jn)),
            None => 0.0,
        };
        if den > 1e-12 {
            1.0 / den
        } else {
            arm_mass
        }
    }

    /// The Cartesian gains `[K, D] = m_e [kp_joint, kd_joint]` \[N/m, N s/m\] of the arm law.
    pub fn arm_gains(&self) -> [f64; 2] {
        let g = &self.law.gains;
        [self.effector_mass * g.kp_joint, self.effector_mass * g.kd_joint]
    }

    #[inline]
    fn kinematics(&self, x: &StateMr) -> (State, Kinematics) {
        let s = body_state(x);
        let k = self.law.model.body.kinematics(&s);
        (s, k)
    }

    /// The effector point's Jacobian at a configuration.
    #[inline]
    pub fn jacobian(&self, k: &Kinematics) -> PointJacobian {
        let m = &self.law.model;
        m.body.point_jacobian(k, &m.effector, &m.effector_offset)
    }

    #[inline]
    fn effector_at(&self, k: &Kinematics) -> [Vector3<f64>; 2] {
        let m = &self.law.model;
        [
            m.body.point_position(k, &m.effector, &m.effector_offset),
            m.body.point_velocity(k, &m.effector, &m.effector_offset),
        ]
    }

    /// `J_q^T F`: the joint efforts that put the inertial force `F` on the effector (virtual
    /// work) \[N m or N\].
    pub fn jacobian_transpose(&self, jac: &PointJacobian, f: &Vector3<f64>) -> JointVector {
        let mut tau = JointVector::zeros();
        for j in 0..self.law.model.joints() {
            tau[j] = jac.column(6 + j).dot(f);
        }
        tau
    }

    /// The effector point and its rate for the references advanced by `dt` along their
    /// second-order Taylor expansion (level body at the heading, joints at `q*`), without the
    /// shift `d_e*` ([`super::reach::effector_reference`]).
    fn set_point_at(&self, r: &ReferenceMr, dt: f64) -> [Vector3<f64>; 2] {
        super::reach::effector_reference(&self.law.model, r, dt)
    }

    /// The efforts `tau_g` that hold the arm still against gravity at `x`.
    #[inline]
    fn gravity(&self, x: &StateMr) -> JointVector {
        self.law.gravity_efforts(x)
    }

    /// The task-space part `J_q^T (J_q J_q^T)^+ J_q v` of joint efforts `v` (what of `v` reaches
    /// the effector; the rest, `N^T v`, moves the arm in its null space without a force at the
    /// effector).
    pub fn task_part(&self, jac: &PointJacobian, v: &JointVector) -> JointVector {
        let n = self.law.model.joints();
        let mut jv = Vector3::zeros();
        let mut jjt = Matrix3::zeros();
        for j in 0..n {
            let c = jac.column(6 + j).into_owned();
            jv += c * v[j];
            jjt += c * c.transpose();
        }
        let f = jjt.pseudo_inverse(1e-12).map(|p| p * jv).unwrap_or_else(|_| Vector3::zeros());
        self.jacobian_transpose(jac, &f)
    }

    /// The URDF damping's efforts `b qd` at the measured rates, `b` per joint.
    fn damping(&self, x: &StateMr) -> JointVector {
        let b = self.law.model.body.damping();
        let mut d = JointVector::zeros();
        for j in 0..self.law.model.joints() {
            d[j] = b[j] * x[idx::JOINT_RATES + j];
        }
        d
    }

    /// The clamped thrust each rotor applies under `out` at the state `x` (the lag's state when
    /// it has one) \[N\].
    fn rotor_force(&self, x: &StateMr, out: &OutputMr) -> Vector3<f64> {
        let m = &self.law.model;
        let mut f = Vector3::zeros();
        for (i, r) in m.rotors.iter().enumerate().take(m.rotor_count) {
            let t = if r.time_constant > 0.0 { x[idx::THRUST + i] } else { out.input[i] };
            f += r.axis * t;
        }
        super::rotation(x) * f
    }
}

impl ContactCascade for CascadeMr {
    type Family = Multirotor;
    type State = StateMr;
    type Arm = ArmMr;
    type Cart = Vector3<f64>;
    type Coords = [f64; 3];

    fn d_e_set_point(&self, r: &ReferenceMr) -> f64 {
        let [p, _, _] = self.effector_set_point(r);
        self.wall.nu.dot(&(p - Vector3::new(r.x.value, r.y.value, r.z.value)))
    }
    fn position_error(x: &StateMr, r: &ReferenceMr) -> [f64; 3] {
        (super::position(x) - Vector3::new(r.x.value, r.y.value, r.z.value)).into()
    }
    fn d_e(&self, x: &StateMr) -> (f64, f64) {
        let [p, v] = self.effector(x);
        let nu = &self.wall.nu;
        (nu.dot(&(p - super::position(x))), nu.dot(&(v - super::velocity(x))))
    }

    fn paper_arm(&self, x: &StateMr, r: &ReferenceMr) -> ArmMr {
        let [p, v] = self.effector(x);
        let [ps, vs, as_] = self.effector_set_point(r);
        let g = &self.law.gains;
        let f = (as_ + (ps - p) * g.kp_joint + (vs - v) * g.kd_joint) * self.effector_mass;
        self.joint_forces(x, f)
    }
    fn add_f_e(mut arm: ArmMr, df: f64) -> ArmMr {
        arm.force[0] += df;
        arm
    }
    fn control_vector(&self, x: &StateMr, r: &ReferenceMr) -> Vector3<f64> {
        self.law.control_vector(x, r)
    }
    fn cascade(&self, x: &StateMr, arm: ArmMr, v_c: Vector3<f64>, r: &ReferenceMr) -> OutputMr {
        let (_, k) = self.kinematics(x);
        let jac = self.jacobian(&k);
        let f = self.wall.frame_vector(arm.force);
        let jt = self.jacobian_transpose(&jac, &f);
        let m = &self.law.model;
        let arm_wrench = if self.law.feed_forward {
            let mut loads = Loads::zero();
            loads.add_inertial_force(&k, &m.effector, &m.effector_offset, &(-f));
            let ad = Vector3::new(r.x.d2, r.y.d2, r.z.d2);
            self.law.arm_wrench_under(x, &ad, &JointVector::zeros(), &loads)
        } else {
            nalgebra::Vector6::zeros()
        };
        let w = self.law.wrench_for(x, v_c, &arm_wrench, r.yaw.value);
        let (mut u, sat) = self.law.allocate(&w);
        // the damping's task-space part cancelled (its null-space part keeps damping the
        // redundant arm's self-motion)
        let damp = self.task_part(&jac, &self.damping(x));
        for j in 0..m.joints() {
            u[MAX_ROTORS + j] = arm.tau[j] + damp[j] + jt[j];
        }
        let mut wrench = [0.0; 6];
        wrench.copy_from_slice(w.as_slice());
        let mut out = OutputMr { input: u, commanded: u, wrench, allocation_saturated: sat, ..OutputMr::default() };
        out.clamp_to(&m.limits());
        out
    }
    /// The arm law here has no nested saturation (the actuators' effort ranges bound it): no
    /// Prop. 1 bound.
    fn arm_force_bound(&self, _max_ref_accel: f64) -> f64 {
        f64::INFINITY
    }
    fn effector_mass_and_gravity(&self) -> (f64, f64) {
        (self.effector_mass, self.law.model.body.gravity.norm())
    }

    fn normal_force(&self, _x: &StateMr, arm: ArmMr) -> f64 {
        // tau_g carries the arm's weight: the task force is everything else
        arm.force[0]
    }
    fn with_normal_force(&self, _x: &StateMr, mut arm: ArmMr, f_n: f64) -> ArmMr {
        arm.force[0] = f_n;
        arm
    }
    fn normal_rate(&self, x: &StateMr) -> f64 {
        self.wall.nu.dot(&self.effector(x)[1])
    }
    fn d_e_axis_normal(&self, _x: &StateMr) -> f64 {
        1.0
    }
    fn effector(&self, x: &StateMr) -> [Vector3<f64>; 2] {
        self.effector_at(&self.kinematics(x).1)
    }
    fn effector_set_point(&self, r: &ReferenceMr) -> [Vector3<f64>; 3] {
        let [mut p, mut v] = self.set_point_at(r, 0.0);
        let [_, v_plus] = self.set_point_at(r, SET_POINT_H);
        let [_, v_minus] = self.set_point_at(r, -SET_POINT_H);
        let mut a = (v_plus - v_minus) / (2.0 * SET_POINT_H);
        let nu = self.wall.nu;
        if r.reach.value.is_finite() {
            // the reach d_e* replaces the normal part of the joints' set point (relative to the
            // base's set point); its tangential part stays
            let base = |f: fn(&Sample) -> f64| Vector3::new(f(&r.x), f(&r.y), f(&r.z));
            p = with_reach(p, &nu, base(|s| s.value), r.reach.value);
            v = with_reach(v, &nu, base(|s| s.d1), r.reach.d1);
            a = with_reach(a, &nu, base(|s| s.d2), r.reach.d2);
        }
        [p + nu * r.d_e.value, v + nu * r.d_e.d1, a + nu * r.d_e.d2]
    }
    crate::interaction::frame::wall_frame_methods!();
    fn joint_forces(&self, x: &StateMr, force: Vector3<f64>) -> ArmMr {
        ArmMr { tau: self.gravity(x), force: self.wall.frame_coords(force) }
    }
    /// The force the applied efforts put on the effector beyond the weight and the damping:
    /// `F = (J_q J_q^T)^+ J_q (tau - tau_g - b qd)` (exactly the commanded `F` when no effort was
    /// clamped and `F` lies in the arm's range; the part of `F` outside it does no work at the
    /// joints).
    fn applied_force(&self, x: &StateMr, out: &OutputMr) -> Vector3<f64> {
        let (_, k) = self.kinematics(x);
        let jac = self.jacobian(&k);
        let tg = self.gravity(x) + self.damping(x);
        let mut jt = Vector3::zeros();
        let mut jjt = Matrix3::zeros();
        for j in 0..self.law.model.joints() {
            let c = jac.column(6 + j).into_owned();
            jt += c * (out.input[MAX_ROTORS + j] - tg[j]);
            jjt += c * c.transpose();
        }
        jjt.pseudo_inverse(1e-12).map(|p| p * jt).unwrap_or_else(|_| Vector3::zeros())
    }

    fn momentum(&self, x: &StateMr) -> (f64, f64, f64) {
        let body = &self.law.model.body;
        let h = body.momentum(&body_state(x));
        let nu = &self.wall.nu;
        (nu.dot(&h.fixed_rows::<3>(0).into_owned()), nu.dot(&body.gravity) * body.total_mass(), 1.0)
    }
    fn penetration(&self, x: &StateMr, wall: f64) -> (f64, f64) {
        let [p, v] = self.effector(x);
        (self.wall.nu.dot(&p) - wall, self.wall.nu.dot(&v))
    }

    fn f_e_saturated(out: &OutputMr) -> bool {
        out.saturated[MAX_ROTORS..].iter().any(|s| *s)
    }
    fn position_saturated(out: &OutputMr) -> bool {
        out.allocation_saturated || out.saturated[..MAX_ROTORS].iter().any(|s| *s)
    }
    /// The rotors' force along the normal, `nu . R sum_i T_i a_i` \[N\] (module docs).
    fn applied_f_e(&self, x: &StateMr, out: &OutputMr) -> f64 {
        self.wall.nu.dot(&self.rotor_force(x, out))
    }
    fn diagnostics(out: &mut OutputMr) -> &mut Diagnostics {
        &mut out.diagnostics
    }
}

/// Which interaction law, with its gains (`controller.kind` and its `[controller.<law>]` table,
/// the planar and 3-D keys).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LawMr {
    /// `paper-integral`.
    PaperIntegral(IntegralGains),
    /// `impedance`.
    Impedance(ImpedanceGains),
    /// `energy-tank`.
    EnergyTank(EnergyTankGains),
    /// `admittance`.
    Admittance(AdmittanceGains),
    /// `hybrid-force`.
    HybridForce(HybridForceGains),
    /// `observer-force`.
    ObserverForce(ObserverForceGains),
}

impl LawMr {
    /// The name a scenario file uses.
    pub const fn as_str(&self) -> &'static str {
        match self {
            LawMr::PaperIntegral(_) => "paper-integral",
            LawMr::Impedance(_) => "impedance",
            LawMr::EnergyTank(_) => "energy-tank",
            LawMr::Admittance(_) => "admittance",
            LawMr::HybridForce(_) => "hybrid-force",
            LawMr::ObserverForce(_) => "observer-force",
        }
    }
}

/// An interaction law on the multirotor's cascade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InteractionMr {
    /// The law.
    pub kind: LawMr,
    /// The cascade it runs on.
    pub cascade: CascadeMr,
}

/// The interaction laws' memories on the multirotor, one field per law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawMemoryMr {
    /// `paper-integral`.
    pub integral: IntegralMemory<[f64; 3]>,
    /// `energy-tank`.
    pub energy_tank: EnergyTankMemory<[f64; 3]>,
    /// `admittance`.
    pub admittance: AdmittanceMemory,
    /// `hybrid-force`.
    pub hybrid: HybridForceMemory,
    /// `observer-force`.
    pub observer: ObserverForceMemory,
}

impl Controller<Multirotor> for InteractionMr {
    type Memory = LawMemoryMr;
    fn init(&self) -> LawMemoryMr {
        let paper = self.cascade;
        let mut m = LawMemoryMr::default();
        match self.kind {
            LawMr::EnergyTank(gains) => m.energy_tank = EnergyTank { paper, gains }.init(),
            LawMr::ObserverForce(gains) => m.observer = ObserverForce { paper, gains }.init(),
            _ => {}
        }
        m
    }
    fn update(
        &self,
        mem: &mut LawMemoryMr,
        t: f64,
        m: &<Multirotor as Space>::Measurement,
        r: &<Multirotor as Space>::Reference,
    ) -> OutputMr {
        let paper = self.cascade;
        match self.kind {
            LawMr::PaperIntegral(gains) => PaperIntegral { paper, gains }.update(&mut mem.integral, t, m, r),
            LawMr::Impedance(gains) => Impedance { paper, gains }.update(&mut (), t, m, r),
            LawMr::EnergyTank(gains) => EnergyTank { paper, gains }.update(&mut mem.energy_tank, t, m, r),
            LawMr::Admittance(gains) => Admittance { paper, gains }.update(&mut mem.admittance, t, m, r),
            LawMr::HybridForce(gains) => HybridForce { paper, gains }.update(&mut mem.hybrid, t, m, r),
            LawMr::ObserverForce(gains) => ObserverForce { paper, gains }.update(&mut mem.observer, t, m, r),
        }
    }
}
