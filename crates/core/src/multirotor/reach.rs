//! The effector's set point from the references ([`effector_reference`], [`with_reach`]) and the
//! arm's inverse kinematics that turns it into joint set points for the geometric laws' joint PD
//! ([`ArmIk`]; docs/multirotor.md, "`reference.d_e` (the reach set point)").
//!
//! ## The effector's set point
//! The references' base pose with a level body at the heading, `(p*, Rz(yaw*))`, and the joints
//! at `q*` (`reference.joints`) place the effector at `p_0* = FK(p*, Rz(yaw*), q*)`. With
//! `reference.d_e`, the reach r* along the wall's inward normal nu ([`ReferenceMr::reach`]), its
//! normal part is replaced, `p_e* = p_0* + nu (r* - nu . (p_0* - p*))`, so that `nu . (p_e* - p*)
//! = r*` and the tangential part stays where the joints put it (the planar d_e*, the arm's
//! extension towards the wall with the base's set point fixed). The interaction laws' Cartesian
//! arm law follows `p_e*` directly ([`super::interaction`]); the geometric laws follow it
//! through [`ArmIk`].
//!
//! ## The arm's inverse kinematics (the geometric laws)
//! The geometric laws' arm law is a joint-space PD ([`super::geometric`]); with a reach set point
//! its joint set points `q*` are replaced by the joints that put the effector at `p_e*` with the
//! base at its reference pose (level at the heading): damped least squares (Levenberg-Marquardt;
//! C. W. Wampler, IEEE SMC 1986; Y. Nakamura, H. Hanafusa, ASME JDSMC 1986) on the effector's
//! point Jacobian `J_q` (its joint columns, [`crate::multibody::Multibody::point_jacobian`]),
//! started from the joints' references and iterated on the multibody's forward kinematics:
//!
//! ```text
//! e_k = p_e* - FK(q_k),  e_k' = e_k min(1, s / |e_k|),
//! q_{k+1} = clamp(q_k + J_q^T (J_q J_q^T + lambda^2 I)^-1 e_k', lower, upper)
//! ```
//!
//! until no joint moves by more than [`IK_TOLERANCE`] (at most [`IK_ITERATIONS`] steps).
//!
//! - **Damping** `lambda` = [`IK_DAMPING`] = 0.01 m: each step minimises `|J_q dq - e|^2 +
//!   lambda^2 |dq|^2`, so a step is at most `|e| / (2 lambda)` long (1.5 rad for a 3 cm error),
//!   and along a direction of the arm's reach with singular value `sigma` the error shrinks by
//!   `lambda^2 / (sigma^2 + lambda^2)` per step (1 % for the hexacopter's links, `sigma` ~ 0.1 m):
//!   a handful of steps to machine precision.
//! - **Redundancy**: the step is the least-norm one; started from `q*` the solution is the
//!   configuration near the joints' references that puts the effector at `p_e*` (the
//!   hexacopter's three parallel joints move the gripper in a plane: one joint too many).
//! - **Singularities and targets out of reach**: `J_q J_q^T + lambda^2 I` stays invertible (the
//!   3x3 matrix is positive definite for lambda > 0), so the iteration never divides by zero; along
//!   a direction the arm cannot move (`sigma = 0`: out of the hexacopter's arm plane, or
//!   stretched straight) the step is zero and the error there stays: the solution is the
//!   least-squares point of the reachable set (a stretched arm pointing at a target beyond
//!   reach). [`IkSolution::residual`] reports what is left. A far target's error is clamped to
//!   `s` = [`IK_STEP_LENGTH`] = 2 cm per step (S. R. Buss, J.-S. Kim, "Selectively damped least
//!   squares for inverse kinematics", J. Graphics Tools 2005, the target clamping): the
//!   linearisation holds over a step, and the iteration walks towards the target instead of
//!   jumping (an unclamped step from 1 m off is up to 50 rad long). Near the target (`|e| < s`,
//!   every control sample of a slowly moving set point) the step is the plain one.
//! - **Joint limits**: every iterate is clamped to the URDF's `[lower, upper]` (projected
//!   iteration); a joint at its limit stops there and the others take what they can of the
//!   error; the residual says how short the effector falls. A joint whose limits are no range
//!   (`continuous`, or `lower = upper`, URDF's default when a `<limit>` gives neither) is not
//!   clamped, as the end stops ignore it.
//!
//! The joint PD also needs `q_dot*` and `q_ddot*` (its damping and the feed-forward's reaction):
//! the solution is taken at the references advanced by `+-h` along their second-order Taylor
//! expansion (as the Cartesian set point's acceleration, [`SET_POINT_H`]), each solved from the
//! joints' references at that instant (so `q*(t)` is one smooth function of the references),
//! `q_dot* = (q+ - q-) / 2h`, `q_ddot* = (q+ - 2 q0 + q-) / h^2`.
//!
//! The base's tracking error is not corrected by the arm: the effector is off `p_e*` by what the
//! base is off its pose (the geometric law's job; mm in hover, docs/multirotor.md).

use super::model::ParamsMr;
use super::space::ReferenceMr;
use crate::multibody::{JointVector, State};
use crate::reference::Sample;
use nalgebra::{Matrix3, Vector3};

/// The step of the set point's central differences \[s\].
pub const SET_POINT_H: f64 = 1e-3;
/// lambda, the inverse kinematics' damping \[m\] (module docs).
pub const IK_DAMPING: f64 = 0.01;
/// The most damped least-squares steps.
pub const IK_ITERATIONS: usize = 100;
/// The largest joint step at which the iteration stops \[rad or m\].
pub const IK_TOLERANCE: f64 = 1e-13;
/// The longest error a step aims at \[m\] (module docs, "Targets out of reach").
pub const IK_STEP_LENGTH: f64 = 0.02;

/// The references advanced by `dt` along their second-order Taylor expansion: the base's
/// reference pose (level at the heading), with its rates, and the joints' references.
pub fn reference_state(model: &ParamsMr, r: &ReferenceMr, dt: f64) -> State {
    let at = |s: &Sample| (s.value + dt * s.d1 + 0.5 * dt * dt * s.d2, s.d1 + dt * s.d2);
    let ((x, vx), (y, vy), (z, vz), (yaw, wz)) = (at(&r.x), at(&r.y), at(&r.z), at(&r.yaw));
    let mut q = JointVector::zeros();
    let mut qd = JointVector::zeros();
    for j in 0..model.joints() {
        (q[j], qd[j]) = at(&r.joints[j]);
    }
    let (sy, cy) = libm::sincos(yaw);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    State::from_contract(Vector3::new(x, y, z), rz, &q, Vector3::new(vx, vy, vz), Vector3::new(0.0, 0.0, wz), &qd)
}

/// The effector point and its rate at a state (the multibody's forward kinematics).
pub fn effector_of(model: &ParamsMr, s: &State) -> [Vector3<f64>; 2] {
    let k = model.body.kinematics(s);
    [
        model.body.point_position(&k, &model.effector, &model.effector_offset),
        model.body.point_velocity(&k, &model.effector, &model.effector_offset),
    ]
}

/// `p_0*` and its rate: the effector for the references advanced by `dt` (module docs), without
/// the reach and the shift `d_e*`.
pub fn effector_reference(model: &ParamsMr, r: &ReferenceMr, dt: f64) -> [Vector3<f64>; 2] {
    effector_of(model, &reference_state(model, r, dt))
}

/// `p + nu (reach - nu . (p - base))`: the point `p` with its part along `nu` from `base`
/// replaced by `reach` (the same for rates and accelerations).
#[inline]
pub fn with_reach(p: Vector3<f64>, nu: &Vector3<f64>, base: Vector3<f64>, reach: f64) -> Vector3<f64> {
    p + nu * (reach - nu.dot(&(p - base)))
}

/// The outcome of [`ArmIk::solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    /// The joints \[rad or m\].
    pub q: JointVector,
    /// `p_e* - FK(q)` \[m\]: what the arm could not reach (singular directions, limits).
    pub residual: Vector3<f64>,
    /// The steps taken.
    pub iterations: usize,
}

/// The geometric laws' task-space set point (module docs): the reach along the wall's inward
/// normal `nu` turned into joint set points by damped least squares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmIk {
    /// The wall's inward unit normal nu.
    pub nu: Vector3<f64>,
    /// lambda \[m\] ([`IK_DAMPING`]).
    pub damping: f64,
}

impl ArmIk {
    /// The inverse kinematics for the reach along `nu` (a unit vector), damping [`IK_DAMPING`].
    pub fn new(nu: Vector3<f64>) -> Self {
        ArmIk { nu, damping: IK_DAMPING }
    }

    /// The joints that put the effector at `target` with the base at `start`'s pose, from
    /// `start`'s joints (module docs: damped least squares, clamped to the URDF limits).
    pub fn solve(&self, model: &ParamsMr, start: &State, target: &Vector3<f64>) -> IkSolution {
        let body = &model.body;
        let n = model.joints();
        let (lo, hi) = (body.lower(), body.upper());
        let mut s = *start;
        let l2 = self.damping * self.damping;
        let mut iterations = 0;
        let residual = loop {
            let k = body.kinematics(&s);
            let e = target - body.point_position(&k, &model.effector, &model.effector_offset);
            if iterations == IK_ITERATIONS {
                break e;
            }
            // aim at most IK_STEP_LENGTH towards a far target
            let e = e * (IK_STEP_LENGTH / e.norm()).min(1.0);
            let jac = body.point_jacobian(&k, &model.effector, &model.effector_offset);
            let mut a = Matrix3::identity() * l2;
            for j in 0..n {
                let c = jac.fixed_view::<3, 1>(0, 6 + j);
                a += c * c.transpose();
            }
            // positive definite for lambda > 0
            let y = a.cholesky().map_or_else(Vector3::zeros, |c| c.solve(&e));
            let mut step: f64 = 0.0;
            for j in 0..n {
                let dq = jac.fixed_view::<3, 1>(0, 6 + j).dot(&y);
                let mut q = s.q[j] + dq;
                if lo[j] < hi[j] {
                    q = q.clamp(lo[j], hi[j]);
                }
                step = step.max((q - s.q[j]).abs());
                s.q[j] = q;
            }
            iterations += 1;
            if step <= IK_TOLERANCE || step.is_nan() {
                let k = body.kinematics(&s);
                break target - body.point_position(&k, &model.effector, &model.effector_offset);
            }
        };
        IkSolution { q: s.q, residual, iterations }
    }

    /// `p_e*` for the references advanced by `dt` (module docs; the reach must be finite).
    pub fn target(&self, model: &ParamsMr, r: &ReferenceMr, dt: f64) -> (State, Vector3<f64>) {
        let s = reference_state(model, r, dt);
        let [p0, _] = effector_of(model, &s);
        let taylor = |x: &Sample| x.value + dt * x.d1 + 0.5 * dt * dt * x.d2;
        let reach = taylor(&r.reach) + taylor(&r.d_e);
        (s, with_reach(p0, &self.nu, s.base.translation, reach))
    }

    /// The joints' set points `[q*, q_dot*, q_ddot*]` that put the effector at `p_e*` (module
    /// docs), and the residual at t; `None` when the reach is unset (NaN).
    pub fn joint_set_points(
        &self,
        model: &ParamsMr,
        r: &ReferenceMr,
    ) -> Option<([Sample; super::MAX_JOINTS], Vector3<f64>)> {
        if !r.reach.value.is_finite() {
            return None;
        }
        let h = SET_POINT_H;
        let solve = |dt: f64| {
            let (s, target) = self.target(model, r, dt);
            self.solve(model, &s, &target)
        };
        let (mid, plus, minus) = (solve(0.0), solve(h), solve(-h));
        let mut out = r.joints;
        for (j, o) in out.iter_mut().enumerate().take(model.joints()) {
            let (q0, qp, qm) = (mid.q[j], plus.q[j], minus.q[j]);
            *o = Sample { value: q0, d1: (qp - qm) / (2.0 * h), d2: (qp - 2.0 * q0 + qm) / (h * h), d3: 0.0 };
        }
        Some((out, mid.residual))
    }
}
