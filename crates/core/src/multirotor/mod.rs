//! The multirotor family (`[plant] model = "multirotor"`, `docs/scenario-contract-multirotor.md`):
//! a floating base (the URDF's root link) carrying a kinematic tree of revolute and prismatic
//! joints, driven by rotors on the base and efforts on the joints.
//!
//! - the rigid-body dynamics are [`crate::multibody`]'s (the tree a URDF describes,
//!   articulated-body forward dynamics, recursive Newton-Euler, the arm's reaction on the base);
//! - [`rotors`]: the rotor table, the `quad-x` / `hex-x` layouts, the rotors' wrench on the base
//!   and its allocation matrix;
//! - [`model`]: the plant ([`model::PlantMr`]: tree, rotors, joint damping, wall), its state
//!   derivative, contact guard and effector;
//! - [`space`]: what a multirotor controller measures, follows and returns; [`geometric`]: the
//!   geometric law; [`reach`]: the effector's set point and the arm's inverse kinematics; [`control`]: the shipped laws (open loop; the geometric SE(3) law of Lee, Leok and McClamroch with control
//!   allocation and a joint-space PD with gravity compensation; the same with the arm's reaction
//!   wrench fed forward).
//!
//! ## Sizes
//! The core is `no_std` without an allocator, so the family has fixed capacities: up to
//! [`MAX_JOINTS`] actuated joints and [`MAX_ROTORS`] rotors. A plant with fewer uses the leading
//! entries; the others stay zero (their inputs have the range `[0, 0]`). Fixed URDF joints are
//! merged into their parents when the tree is built, so they cost nothing.
//!
//! ## State (`docs/multirotor.md`)
//! `x = [p, quat, q_j, p_dot, omega, q_dot_j, T]` ([`idx`]): base position p \[m\] (inertial,
//! the root link frame's origin), attitude as the unit quaternion `[w, x, y, z]` (body to
//! inertial; singularity free; ZYX Euler angles in files), joint positions, inertial velocity
//! p_dot \[m/s\], body rates omega \[rad/s\] (`omega^ = R^T R_dot`), joint rates, and the rotors'
//! thrusts T \[N\] (the first-order motor lag's states; with `time_constant = 0` the thrust is the
//! command and its entry stays unused).

pub mod control;
pub mod family;
pub mod geometric;
pub mod interaction;
pub mod lanes;
pub mod model;
pub mod reach;
pub mod rotors;
pub mod space;

use nalgebra::{SVector, Vector3};

/// The most actuated joints a multirotor's tree may have (at most
/// [`crate::multibody::MAX_JOINTS`]; with [`MAX_ROTORS`] the inputs fill
/// [`crate::family::MAX_INPUTS`]).
pub const MAX_JOINTS: usize = 8;
/// The most rotors.
pub const MAX_ROTORS: usize = 8;
/// The number of inputs: `[T_1 .. T_MAX_ROTORS, tau_1 .. tau_MAX_JOINTS]`.
pub const INPUTS: usize = MAX_ROTORS + MAX_JOINTS;
const _: () = assert!(INPUTS <= crate::family::MAX_INPUTS && MAX_JOINTS <= crate::multibody::MAX_JOINTS);

/// Indices into the multirotor state.
pub mod idx {
    use super::{MAX_JOINTS, MAX_ROTORS};
    /// Base position p (3).
    pub const P: usize = 0;
    /// Attitude quaternion `[w, x, y, z]` (4).
    pub const QUAT: usize = 3;
    /// Joint positions (MAX_JOINTS).
    pub const JOINTS: usize = 7;
    /// Inertial velocity p_dot (3).
    pub const V: usize = JOINTS + MAX_JOINTS;
    /// Body rates omega (3).
    pub const OMEGA: usize = V + 3;
    /// Joint rates (MAX_JOINTS).
    pub const JOINT_RATES: usize = OMEGA + 3;
    /// Rotor thrusts, the motor lag's states (MAX_ROTORS).
    pub const THRUST: usize = JOINT_RATES + MAX_JOINTS;
    /// State size.
    pub const N: usize = THRUST + MAX_ROTORS;
}

/// The integrated multirotor state ([`idx`]).
pub type StateMr = SVector<f64, { idx::N }>;

/// Inputs `u = [T_1 .. T_8, tau_1 .. tau_8]`: rotor thrusts \[N\] in `[[rotors]]` order, then the
/// joints' efforts \[N m or N\] in URDF order (unused entries 0).
pub type InputMr = [f64; INPUTS];

/// External loads \[N\], inertial: a force at the base origin and one at the end effector.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadsMr {
    /// Force on the base link at its origin \[N\].
    pub base: [f64; 3],
    /// Force at the end-effector point \[N\].
    pub effector: [f64; 3],
}

/// The base position of a state.
#[inline]
pub fn position(x: &StateMr) -> Vector3<f64> {
    x.fixed_rows::<3>(idx::P).into_owned()
}

/// The base's inertial velocity of a state.
#[inline]
pub fn velocity(x: &StateMr) -> Vector3<f64> {
    x.fixed_rows::<3>(idx::V).into_owned()
}

/// The body rates of a state.
#[inline]
pub fn body_rates(x: &StateMr) -> Vector3<f64> {
    x.fixed_rows::<3>(idx::OMEGA).into_owned()
}

/// The rotation body to inertial of a state (from the normalized quaternion).
#[inline]
pub fn rotation(x: &StateMr) -> nalgebra::Matrix3<f64> {
    crate::spatial::model::rotation_of(&x.fixed_rows::<4>(idx::QUAT).into_owned())
}

/// The state with base position `p`, ZYX Euler attitude `[roll, pitch, yaw]`, joints `q`,
/// inertial velocity `v`, body rates `omega` and joint rates `qd` (thrust states 0).
pub fn state_from(p: [f64; 3], euler: [f64; 3], q: &[f64], v: [f64; 3], omega: [f64; 3], qd: &[f64]) -> StateMr {
    let mut x = StateMr::zeros();
    let quat = crate::spatial::rotation::quat_from_euler(Vector3::from(euler));
    let w = crate::spatial::rotation::to_wxyz(&quat);
    for i in 0..3 {
        x[idx::P + i] = p[i];
        x[idx::V + i] = v[i];
        x[idx::OMEGA + i] = omega[i];
    }
    for i in 0..4 {
        x[idx::QUAT + i] = w[i];
    }
    for (i, v) in q.iter().enumerate().take(MAX_JOINTS) {
        x[idx::JOINTS + i] = *v;
    }
    for (i, v) in qd.iter().enumerate().take(MAX_JOINTS) {
        x[idx::JOINT_RATES + i] = *v;
    }
    x
}

/// The ZYX Euler angles `[roll, pitch, yaw]` of a state's attitude \[rad\].
pub fn euler(x: &StateMr) -> Vector3<f64> {
    let q = crate::spatial::rotation::from_wxyz(&x.fixed_rows::<4>(idx::QUAT).into_owned());
    crate::spatial::rotation::euler_from_quat(&q)
}
