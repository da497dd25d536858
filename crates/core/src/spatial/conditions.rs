//! The paper's design conditions for the 3-D controller (`aeroarm check` of a full-3d scenario):
//! conditions (10) per component of the position loop (x, y, z) and of the arm loop (e, l, m),
//! Prop. 1's force bound in 3-D against the three arm actuator ranges, Prop. 2's bound against
//! the thrust range, assumption (15) a priori, and the sampled attitude loop per axis (roll,
//! pitch, yaw).
//!
//! The 3-D laws ([`super::control`]) are the planar ones componentwise, so each component's
//! conditions are the planar ones applied to that component ([`crate::conditions`] is reused:
//! [`conditions_10`], [`sampled_attitude`], [`Inequality`], [`Condition`]). What changes in 3-D is
//! only where the components are added up:
//! - Prop. 1: `|[f_e, f_l, f_m]| <= m g + m |dd*|_inf + |[lambda2_e, lambda2_l, lambda2_m]|`, i.e.
//!   `sqrt(3) lambda_2^m` for the contract's shared gains (`sqrt(2)` in the plane), see
//!   [`crate::spatial::control::ArmLaw3::force_bound`];
//! - Prop. 2: `|kappa| <= sqrt(3) lambda_2` for the position loop;
//! - (15): `|v_c|^2 > f_e^2 + f_l^2` (the 3-D root), guaranteed by `hypot(|f_e|max, |f_l|max) <
//!   M g - lambda_2,z` since `|v_c| >= v_c,z >= M g - lambda_2,z`.
//!
//! Conditions (23) of Prop. 3 are not extended: the paper's proof is planar and the contract
//! does not state a 3-D Prop. 3.
//!
//! The sampled attitude loop is not one of the paper's conditions (as in the plane it is a
//! separate part of the report, [`DesignReport3::attitude`]). Each axis is the planar model
//! `J phi'' = tau` with zero-order hold at the controller rate and `tau = -k(phi + k_D phi')`:
//! roll and pitch with k_P, k_D, yaw with kp_yaw, kd_yaw. For this loop the Jury conditions give,
//! with `T` the period and `k_P > 0`: stable iff `k_D > T/2` and `k_P k_D T < 2 J` (tested against
//! the spectral radius), so a larger inertia is never less stable. The verdict is taken on the UAV's
//! own inertia (what the planar check uses, and the smallest of the readings below, so the
//! conservative one); the locked-arm inertia about the c.g. at the current joint positions
//! ([`locked_inertia`]: the UAV's, the link's and the effector's rotational inertias plus the
//! point masses' parallel-axis terms) is reported beside it.
//!
//! As in the plane these are sufficient conditions, not necessary ones.

use super::{ActuatorLimits3, Params3};
use crate::conditions::{
    conditions_10, largest_magnitude, sampled_attitude, symmetric_room, Condition, Conditions10, Group, Inequality,
    SampledAttitude, StarGains,
};
use crate::reference::Signal;

/// A component of the nested-saturation loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// x position (position loop).
    X,
    /// y position (position loop).
    Y,
    /// z position (position loop; the planar y).
    Z,
    /// d_e joint (arm loop).
    E,
    /// d_l joint (arm loop; new in 3-D).
    L,
    /// d_m joint (arm loop).
    M,
}

impl Component {
    /// The six components, position loop first, in report order.
    pub const ALL: [Component; 6] =
        [Component::X, Component::Y, Component::Z, Component::E, Component::L, Component::M];

    /// Short name: `"x"`, `"y"`, `"z"`, `"e"`, `"l"`, `"m"`.
    pub const fn name(self) -> &'static str {
        match self {
            Component::X => "x",
            Component::Y => "y",
            Component::Z => "z",
            Component::E => "e",
            Component::L => "l",
            Component::M => "m",
        }
    }

    /// In words: `"x position"`, ..., `"d_e joint"`, ...
    pub const fn describe(self) -> &'static str {
        match self {
            Component::X => "x position",
            Component::Y => "y position",
            Component::Z => "z position",
            Component::E => "d_e joint",
            Component::L => "d_l joint",
            Component::M => "d_m joint",
        }
    }

    /// Whether it belongs to the position loop (else the arm loop).
    pub const fn is_position(self) -> bool {
        matches!(self, Component::X | Component::Y | Component::Z)
    }

    const fn index(self) -> usize {
        self as usize
    }
}

/// An attitude axis of the sampled attitude loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Roll, about x_b (k_P, k_D; the flap force F_y).
    Roll,
    /// Pitch, about y_b (k_P, k_D; the flap force F_x; the planar theta = -pitch).
    Pitch,
    /// Yaw, about z_b (kp_yaw, kd_yaw; the yaw torque tau_z).
    Yaw,
}

impl Axis {
    /// The three axes in order.
    pub const ALL: [Axis; 3] = [Axis::Roll, Axis::Pitch, Axis::Yaw];
    /// `"roll"`, `"pitch"`, `"yaw"`.
    pub const fn name(self) -> &'static str {
        match self {
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
            Axis::Yaw => "yaw",
        }
    }
}

/// Peak derivatives of the 3-D arm references (the `|dd*|_inf` of Prop. 1), in the arm law's
/// `[e, l, m]` order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceBounds3 {
    /// `[|dd_e*|_inf, |dd_l*|_inf, |dd_m*|_inf]` [m/s^2].
    pub dd: [f64; 3],
    /// `[|d_e*'''|_inf, |d_l*'''|_inf, |d_m*'''|_inf]` [m/s^3] (reported, not used).
    pub ddd: [f64; 3],
    /// Whether x*, y*, z* are constant.
    pub position_constant: bool,
}

impl ReferenceBounds3 {
    /// Measured from the reference signals (exact peaks of each signal): the position
    /// references `position = [x*, y*, z*]` and the arm's `arm = [d_e*, d_l*, d_m*]`.
    pub fn of(position: [&Signal<'_>; 3], arm: [&Signal<'_>; 3]) -> Self {
        Self {
            dd: arm.map(|s| s.max_abs_d2()),
            ddd: arm.map(|s| s.max_abs_d3()),
            position_constant: position.iter().all(|s| s.is_constant()),
        }
    }

    /// The planar bounds in 3-D (`dd_l* = 0`).
    pub fn from_planar(b: &crate::conditions::ReferenceBounds) -> Self {
        Self { dd: [b.dd_e, 0.0, b.dd_m], ddd: [b.ddd_e, 0.0, b.ddd_m], position_constant: b.position_constant }
    }

    /// Upper bound on `|[dd_e*, dd_l*, dd_m*]|_inf`: the Euclidean norm of the three peaks
    /// [m/s^2] (exact when at most one joint reference moves; conservative otherwise, as the
    /// planar hypot).
    pub fn accel_bound(&self) -> f64 {
        let [a, b, c] = self.dd;
        libm::sqrt(a * a + b * b + c * c)
    }
}

/// The sampled attitude loop's inputs: the gains, the controller rate and the inertias per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeInputs3 {
    /// k_P [N m/rad], roll and pitch.
    pub kp: f64,
    /// k_D \[s\], roll and pitch (printed form).
    pub kd: f64,
    /// kp_yaw [N m/rad].
    pub kp_yaw: f64,
    /// kd_yaw \[s\].
    pub kd_yaw: f64,
    /// Controller rate \[Hz\].
    pub rate: f64,
    /// The UAV's own inertia `[J_xx, J_yy, J_zz]` [kg m^2] (the verdict's, as the planar check).
    pub uav_inertia: [f64; 3],
    /// The locked-arm inertia about the c.g. [kg m^2] ([`locked_inertia`]), reported beside it.
    pub locked_inertia: [f64; 3],
}

impl AttitudeInputs3 {
    /// The inputs for the nominal parameters `p` at the joint positions `joints = [d_m, d_l,
    /// d_e]` \[m\] (the state's order; the initial joints for `aeroarm check`), with the
    /// attitude gains and the controller rate `rate` \[Hz\].
    pub fn of(p: &Params3, joints: [f64; 3], kp: f64, kd: f64, kp_yaw: f64, kd_yaw: f64, rate: f64) -> Self {
        Self { kp, kd, kp_yaw, kd_yaw, rate, uav_inertia: p.uav_inertia, locked_inertia: locked_inertia(p, joints) }
    }
}

/// The diagonal of the body's inertia about the UAV c.g. with the joints locked at
/// `joints = [d_m, d_l, d_e]` \[m\], body frame [kg m^2]:
/// `J_i = J_uav,i + J_m,i + J_e,i + m_m (|b_m|^2 - b_m,i^2) + m_e (|b_e|^2 - b_e,i^2)` with the
/// levers `b_m = [r, 0, d_m - h]` (O_m) and `b_e = [r + d_e, d_l, d_m - h]` (O_e). The products of
/// inertia the levers create (e.g. `-m_e b_e,x b_e,z`) couple the axes and are left out of the
/// per-axis analysis.
pub fn locked_inertia(p: &Params3, joints: [f64; 3]) -> [f64; 3] {
    let [d_m, d_l, d_e] = joints;
    let b_m = [p.r, 0.0, d_m - p.h];
    let b_e = [p.r + d_e, d_l, d_m - p.h];
    let n2 = |b: &[f64; 3]| b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
    let mut j = [0.0; 3];
    for (i, ji) in j.iter_mut().enumerate() {
        *ji = p.uav_inertia[i]
            + p.link_inertia[i]
            + p.effector_inertia[i]
            + p.link_mass * (n2(&b_m) - b_m[i] * b_m[i])
            + p.effector_mass * (n2(&b_e) - b_e[i] * b_e[i]);
    }
    j
}

/// Everything the 3-D design conditions depend on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignInputs3 {
    /// UAV mass M \[kg\] (`plant.uav_mass`).
    pub uav_mass: f64,
    /// End-effector mass m \[kg\] (`plant.effector_mass`).
    pub effector_mass: f64,
    /// Gravity g [m/s^2].
    pub gravity: f64,
    /// Star gains of the position loop per component `[x, y, z]` (eq. 18).
    pub position_gains: [StarGains; 3],
    /// Star gains of the arm loop per component `[e, l, m]` (eq. 9).
    pub arm_gains: [StarGains; 3],
    /// Position-loop scaling epsilon.
    pub epsilon: f64,
    /// Arm-loop scaling epsilon_m.
    pub epsilon_m: f64,
    /// Actuator ranges.
    pub limits: ActuatorLimits3,
    /// Peak derivatives of the references.
    pub references: ReferenceBounds3,
    /// The sampled attitude loop's inputs.
    pub attitude: AttitudeInputs3,
}

impl DesignInputs3 {
    /// The contract's case: one set of star gains for every component of both loops (the keys
    /// k1, k2, lambda1, lambda2), the masses of the nominal parameters `p`.
    pub fn shared_gains(
        p: &Params3,
        gains: StarGains,
        epsilon: f64,
        epsilon_m: f64,
        limits: ActuatorLimits3,
        references: ReferenceBounds3,
        attitude: AttitudeInputs3,
    ) -> Self {
        Self {
            uav_mass: p.uav_mass,
            effector_mass: p.effector_mass,
            gravity: p.gravity,
            position_gains: [gains; 3],
            arm_gains: [gains; 3],
            epsilon,
            epsilon_m,
            limits,
            references,
            attitude,
        }
    }

    /// The star gains of a component.
    pub fn gains(&self, c: Component) -> StarGains {
        let i = c.index();
        if c.is_position() {
            self.position_gains[i]
        } else {
            self.arm_gains[i - 3]
        }
    }
}

/// Conditions (10) for one component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComponentConditions10 {
    /// Which component.
    pub component: Component,
    /// The three inequalities ([`conditions_10`] of its star gains).
    pub eq10: Conditions10,
}

/// Prop. 1 in 3-D against the three arm actuator ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prop1Check3 {
    /// `B = m g + m |dd*|_inf + |[lambda2_e, lambda2_l, lambda2_m]|` \[N\] (`lambda2_i = eps_m
    /// lambda2*_i`; `sqrt(3) eps_m lambda2*` for shared gains): the bound on `|[f_e, f_l, f_m]|`.
    pub bound: f64,
    /// `B <= min(-lo, hi)` of the f_e range.
    pub within_f_e: Inequality,
    /// `B <= min(-lo, hi)` of the f_l range.
    pub within_f_l: Inequality,
    /// `B <= min(-lo, hi)` of the f_m range.
    pub within_f_m: Inequality,
    /// Per-component bounds `[|f_e|, |f_l|, |f_m|] <= m g + m |dd_i*|_inf + lambda2_i` \[N\]
    /// (each component of `R^T [0, 0, m g]` is at most m g; sigma is componentwise). In the
    /// plane the e and m entries are the planar `component_f_e`, `component_f_m`.
    pub component: [f64; 3],
}

/// Prop. 2 in 3-D: `M g +- |kappa|max` inside the thrust range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prop2Check3 {
    /// `|kappa|max = eps |[lambda2*_x, lambda2*_y, lambda2*_z]|` \[N\] (`sqrt(3) eps lambda2*`
    /// for shared gains).
    pub kappa_bound: f64,
    /// `M g + |kappa|max <= T_hi` \[N\].
    pub upper: Inequality,
    /// `T_lo <= M g - |kappa|max` \[N\].
    pub lower: Inequality,
}

/// Assumption (15) in 3-D, a priori.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Assumption15Check3 {
    /// `lambda_2,z = eps lambda2*_z < M g`: then `v_c,z >= M g - lambda_2,z > 0`, so `|v_c| > 0`.
    pub vc_nonzero: Inequality,
    /// `hypot(|f_e|max, |f_l|max) < M g - lambda_2,z`: then `|v_c|^2 > f_e^2 + f_l^2`, so the
    /// 3-D root `s` is never clipped; and since then `|f_e| < v_c,z`, the roll of the thrust
    /// vectoring is always reachable (`roll_unreachable` needs `u_1^2 + u_3^2 < f_e^2`).
    pub vc_above_arm: Inequality,
    /// `M g - lambda_2,z` \[N\], the smallest v_c,z (so |v_c|) the position law can produce.
    pub min_vc: f64,
    /// `|f_e|max` \[N\]: the smaller of the f_e range's largest magnitude and its Prop. 1
    /// component bound.
    pub max_f_e: f64,
    /// `|f_l|max` \[N\], likewise.
    pub max_f_l: f64,
}

/// The sampled attitude loop on one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeAxis3 {
    /// Which axis.
    pub axis: Axis,
    /// Its proportional gain [N m/rad] (k_P, or kp_yaw).
    pub kp: f64,
    /// Its k_D \[s\] (k_D, or kd_yaw).
    pub kd: f64,
    /// The UAV's own inertia about the axis [kg m^2].
    pub uav_inertia: f64,
    /// The locked-arm inertia about the axis [kg m^2].
    pub locked_inertia: f64,
    /// The loop on the UAV's inertia (the verdict: the conservative reading).
    pub sampled: SampledAttitude,
    /// The loop on the locked-arm inertia.
    pub sampled_locked: SampledAttitude,
}

impl AttitudeAxis3 {
    /// Whether the loop is stable at the controller rate (on the UAV's inertia).
    pub fn stable(&self) -> bool {
        self.sampled.stable()
    }
}

/// Number of conditions in [`DesignReport3::conditions`]: (10) x 6 components x 3, Prop. 1 x 3,
/// Prop. 2 x 2, (15) x 2.
pub const CONDITION_COUNT3: usize = 25;

/// Every 3-D design condition for one scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignReport3 {
    /// The inputs.
    pub inputs: DesignInputs3,
    /// Conditions (10) per component, in [`Component::ALL`] order.
    pub eq10: [ComponentConditions10; 6],
    /// Prop. 1 against the arm actuators.
    pub prop1: Prop1Check3,
    /// Prop. 2 against the thrust range.
    pub prop2: Prop2Check3,
    /// Assumption (15), a priori.
    pub eq15: Assumption15Check3,
    /// The sampled attitude loop per axis (roll, pitch, yaw); not a condition of the paper.
    pub attitude: [AttitudeAxis3; 3],
}

fn norm3(v: [f64; 3]) -> f64 {
    libm::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
}

/// Prop. 1's 3-D bound against the arm ranges.
pub fn prop1_check3(i: &DesignInputs3) -> Prop1Check3 {
    let m = i.effector_mass;
    let lambda2 = i.arm_gains.map(|g| i.epsilon_m * g.lambda2);
    let bound = m * i.gravity + m * i.references.accel_bound() + norm3(lambda2);
    let l = &i.limits;
    let component: [f64; 3] = core::array::from_fn(|k| m * i.gravity + m * i.references.dd[k] + lambda2[k]);
    Prop1Check3 {
        bound,
        within_f_e: Inequality::le(bound, symmetric_room(l.f_e)),
        within_f_l: Inequality::le(bound, symmetric_room(l.f_l)),
        within_f_m: Inequality::le(bound, symmetric_room(l.f_m)),
        component,
    }
}

/// Prop. 2's 3-D bound against the thrust range.
pub fn prop2_check3(i: &DesignInputs3) -> Prop2Check3 {
    let kappa_bound = i.epsilon * norm3(i.position_gains.map(|g| g.lambda2));
    let big_mg = i.uav_mass * i.gravity;
    Prop2Check3 {
        kappa_bound,
        upper: Inequality::le(big_mg + kappa_bound, i.limits.thrust.hi),
        lower: Inequality::le(i.limits.thrust.lo, big_mg - kappa_bound),
    }
}

/// Assumption (15) in 3-D, a priori.
pub fn assumption_15_check3(i: &DesignInputs3) -> Assumption15Check3 {
    let lambda2_z = i.epsilon * i.position_gains[2].lambda2;
    let big_mg = i.uav_mass * i.gravity;
    let min_vc = big_mg - lambda2_z;
    let p1 = prop1_check3(i);
    let max_f_e = largest_magnitude(i.limits.f_e).min(p1.component[0]);
    let max_f_l = largest_magnitude(i.limits.f_l).min(p1.component[1]);
    Assumption15Check3 {
        vc_nonzero: Inequality::lt(lambda2_z, big_mg),
        vc_above_arm: Inequality::lt(libm::hypot(max_f_e, max_f_l), min_vc),
        min_vc,
        max_f_e,
        max_f_l,
    }
}

/// The sampled attitude loop per axis ([`sampled_attitude`] of each axis' gains and inertias).
pub fn attitude_axes(a: &AttitudeInputs3) -> [AttitudeAxis3; 3] {
    Axis::ALL.map(|axis| {
        let k = axis as usize;
        let (kp, kd) = if axis == Axis::Yaw { (a.kp_yaw, a.kd_yaw) } else { (a.kp, a.kd) };
        AttitudeAxis3 {
            axis,
            kp,
            kd,
            uav_inertia: a.uav_inertia[k],
            locked_inertia: a.locked_inertia[k],
            sampled: sampled_attitude(kp, kd, a.uav_inertia[k], a.rate),
            sampled_locked: sampled_attitude(kp, kd, a.locked_inertia[k], a.rate),
        }
    })
}

/// Evaluate every 3-D design condition.
pub fn check_design3(inputs: &DesignInputs3) -> DesignReport3 {
    DesignReport3 {
        inputs: *inputs,
        eq10: Component::ALL
            .map(|component| ComponentConditions10 { component, eq10: conditions_10(&inputs.gains(component)) }),
        prop1: prop1_check3(inputs),
        prop2: prop2_check3(inputs),
        eq15: assumption_15_check3(inputs),
        attitude: attitude_axes(&inputs.attitude),
    }
}

/// Ids and names of the (10) conditions, per component (in [`Component::ALL`] order) and inequality.
const EQ10_LABELS: [[(&str, &str); 3]; 6] = [
    [
        ("eq10_1_x", "x position: outer vs inner level"),
        ("eq10_2_x", "x position: inner gain"),
        ("eq10_3_x", "x position: gain ratio"),
    ],
    [
        ("eq10_1_y", "y position: outer vs inner level"),
        ("eq10_2_y", "y position: inner gain"),
        ("eq10_3_y", "y position: gain ratio"),
    ],
    [
        ("eq10_1_z", "z position: outer vs inner level"),
        ("eq10_2_z", "z position: inner gain"),
        ("eq10_3_z", "z position: gain ratio"),
    ],
    [
        ("eq10_1_e", "d_e joint: outer vs inner level"),
        ("eq10_2_e", "d_e joint: inner gain"),
        ("eq10_3_e", "d_e joint: gain ratio"),
    ],
    [
        ("eq10_1_l", "d_l joint: outer vs inner level"),
        ("eq10_2_l", "d_l joint: inner gain"),
        ("eq10_3_l", "d_l joint: gain ratio"),
    ],
    [
        ("eq10_1_m", "d_m joint: outer vs inner level"),
        ("eq10_2_m", "d_m joint: inner gain"),
        ("eq10_3_m", "d_m joint: gain ratio"),
    ],
];

/// The equations of (10), as in the planar report.
const EQ10_EQUATIONS: [&str; 3] = ["lambda2*/k2* < lambda1*/4", "4 k1* lambda1* < lambda2*/4", "6 k1*/k2* < 1/24"];

impl DesignReport3 {
    /// Every condition, in report order, as the planar [`Condition`] (so the planar report's
    /// formatting applies): (10) per component (ids `eq10_<1|2|3>_<x|y|z|e|l|m>`, the name
    /// starting with the component), Prop. 1 (`prop1_f_e`, `prop1_f_l`, `prop1_f_m`), Prop. 2
    /// (`prop2_upper`, `prop2_lower`), (15) (`eq15_vc`, `eq15_arm`). The planar ids of Prop. 1, 2
    /// and `eq15_vc` are kept for the same inequalities.
    pub fn conditions(&self) -> [Condition; CONDITION_COUNT3] {
        let c = |id, group, name, equation, unit, inequality| Condition { id, group, name, equation, unit, inequality };
        let placeholder = c("", Group::Eq10, "", "", "", Inequality::lt(0.0, 0.0));
        let mut out = [placeholder; CONDITION_COUNT3];
        let mut k = 0;
        for (labels, cc) in EQ10_LABELS.iter().zip(&self.eq10) {
            let q = [cc.eq10.first, cc.eq10.second, cc.eq10.third];
            for j in 0..3 {
                out[k] = c(labels[j].0, Group::Eq10, labels[j].1, EQ10_EQUATIONS[j], "", q[j]);
                k += 1;
            }
        }
        let [upper, lower, vc] = crate::conditions::thrust_conditions(
            [self.prop2.upper, self.prop2.lower, self.eq15.vc_nonzero],
            ["M g + sqrt3 lambda2* eps <= T max", "T min <= M g - sqrt3 lambda2* eps", "eps lambda2*_z < M g"],
        );
        let rest = [
            c("prop1_f_e", Group::Prop1, "force bound in f_e range", p1_eq(0), "N", self.prop1.within_f_e),
            c("prop1_f_l", Group::Prop1, "force bound in f_l range", p1_eq(1), "N", self.prop1.within_f_l),
            c("prop1_f_m", Group::Prop1, "force bound in f_m range", p1_eq(2), "N", self.prop1.within_f_m),
            upper,
            lower,
            vc,
            c(
                "eq15_arm",
                Group::Eq15,
                "root s > 0 (|v_c|^2 > f_e^2 + f_l^2)",
                "hypot(|f_e| max, |f_l| max) < M g - eps lambda2*_z",
                "N",
                self.eq15.vc_above_arm,
            ),
        ];
        for r in rest {
            out[k] = r;
            k += 1;
        }
        debug_assert_eq!(k, CONDITION_COUNT3);
        out
    }

    /// Whether every condition holds (the attitude loop is reported apart, as in the plane).
    pub fn all_hold(&self) -> bool {
        self.conditions().iter().all(|c| c.inequality.holds())
    }

    /// The components whose conditions (10) fail.
    pub fn eq10_failing(&self) -> impl Iterator<Item = Component> + '_ {
        self.eq10.iter().filter(|c| !c.eq10.holds()).map(|c| c.component)
    }

    /// The axes whose sampled attitude loop is unstable at the controller rate.
    pub fn attitude_unstable(&self) -> impl Iterator<Item = &AttitudeAxis3> + '_ {
        self.attitude.iter().filter(|a| !a.stable())
    }
}

/// The equation text of Prop. 1's condition on range `k` (`f_e`, `f_l`, `f_m`).
const fn p1_eq(k: usize) -> &'static str {
    match k {
        0 => "m g + m |dd*| + sqrt3 lambda2* eps_m <= f_e max",
        1 => "m g + m |dd*| + sqrt3 lambda2* eps_m <= f_l max",
        _ => "m g + m |dd*| + sqrt3 lambda2* eps_m <= f_m max",
    }
}
