//! What a 3-D controller reads, follows and returns (the [`crate::family::Spatial`] side of
//! [`crate::control::Controller`]), and the 3-D laws of `scenario-contract-3d.md`: the paper's
//! controller extended ([`PaperLaws3`]) and the laws a 3-D scenario can name
//! ([`ShippedController3`]).
//!
//! ## The laws (contract "Controllers")
//! - Arm ([`ArmLaw3`], eqs. 7-9 extended): `[f_e, f_l, f_m] = R^T [0, 0, m g] + m [dd_e*, dd_l*,
//!   dd_m*] - kappa_m(d_tilde, d_tilde_dot)`, the planar nested saturation in three components
//!   with the same gains; `-kappa_m` as in the plane ([`ArmLaw3::kappa_sign`]).
//! - Position ([`PositionLaw3`], eqs. 17-18 extended): `v_c = [0, 0, M g] - kappa(p_tilde,
//!   p_tilde_dot)`.
//! - Thrust vectoring ([`thrust_vectoring`], eq. 16 extended): find `R_c = Rz(yaw*) Ry(pitch_c)
//!   Rx(roll_c)` with `R_c w = v_c` for the body-frame force `w = [-f_e, -f_l, s]`,
//!   `s = sqrt(max(|v_c|^2 - f_e^2 - f_l^2, 0))`, `T_c = s + f_m`. The closed form and its branch
//!   choice are derived on [`vectoring_angles`]. The standard vectoring of the baseline is the
//!   same solve with `w = [0, 0, |v_c|]` ([`standard_vectoring`]).
//! - Attitude ([`AttitudeLaw3`], eqs. 20-22 extended): `e_R = vee(log(R_c^T R))`, `tau = tau_FF +
//!   tau_FB`, flaps `F_x = -tau_y / c`, `F_y = tau_x / c`, yaw torque `tau_z`.
//!
//! ## The plane inside
//! For a state in the inertial x-z plane, in-plane references, `f_l = 0` and `yaw* = 0`, every
//! law above is the planar one under the contract's map (planar `theta = -pitch`, `F = F_x`,
//! `tau = -tau_y`): `roll_c = 0`, `pitch_c = -theta_c` of eq. (16) (modulo 2 pi), the same `T_c`,
//! `F`, `f_m`, `f_e` (tested to 1e-12 over random states, references and gains, both vectorings).
//! One difference is deliberate: the log-map error turns the short way (|e_R| < pi), while the
//! planar eq. (22) uses `theta - theta_c` unwrapped, so the two agree while
//! `|theta - theta_c| < pi`.

use super::{idx3, rotation, ActuatorLimits3, Input3, Params3, State3};
use crate::control::{Controller, Diagnostics, PaperLaws, Vectoring};
use crate::family::Spatial;
use crate::interaction::{ContactCascade, WallFrame};
use crate::math::NestedSaturation;
use crate::params::Range;
use crate::reference::Sample;
use nalgebra::{UnitQuaternion, Vector3};

/// What a 3-D controller reads at a control sample: the state as the sensors report it and the
/// force sensor's reading f_c \[N\] ([`crate::family::Reading`], the one measurement shape).
pub type Measurement3 = crate::family::Reading<State3>;

/// The 3-D family's controller space: [`Measurement3`], [`ReferenceSample3`], [`ControlOutput3`].
impl crate::family::Space for Spatial {
    type Measurement = Measurement3;
    type Reference = ReferenceSample3;
    type Output = ControlOutput3;
}

/// The 3-D reference at one instant (values and time derivatives): position, heading yaw*, the
/// three joints and the force set point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceSample3 {
    /// x* \[m\]
    pub x: Sample,
    /// y* \[m\]
    pub y: Sample,
    /// z* \[m\]
    pub z: Sample,
    /// yaw* \[rad\], the heading of the thrust vectoring
    pub yaw: Sample,
    /// d_m* \[m\]
    pub d_m: Sample,
    /// d_l* \[m\]
    pub d_l: Sample,
    /// d_e* \[m\]
    pub d_e: Sample,
    /// f_c* \[N\] (0 unless a force set point is configured)
    pub f_c: Sample,
}

/// Everything a 3-D control sample produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput3 {
    /// Inputs applied (clamped to the actuator ranges).
    pub input: Input3,
    /// Inputs commanded before clamping.
    pub commanded: Input3,
    /// Which of `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` were clamped.
    pub saturated: [bool; 7],
    /// Attitude reference `[roll_c, pitch_c, yaw_c]` \[rad\] (NaN for open loop).
    pub attitude_c: [f64; 3],
    /// Control vector v_c \[N\], inertial (NaN for open loop).
    pub v_c: [f64; 3],
    /// |v_c| = 0 or the thrust-vectoring root s = 0 at this sample (the 3-D assumption (15)),
    /// or, with the heading fixed at yaw*, no roll solves `R_c w = v_c`
    /// ([`Vectoring3::roll_unreachable`]): the thrust vectoring has no exact solution.
    pub assumption_15_violated: bool,
    /// `|v_c|^2 < f_e^2 + f_l^2`, so the root was clipped at zero (paper law only).
    pub vc_below_arm: bool,
    /// The law's estimates (NaN where it has none).
    pub diagnostics: Diagnostics,
}

impl Default for ControlOutput3 {
    fn default() -> Self {
        Self {
            input: Input3::default(),
            commanded: Input3::default(),
            saturated: [false; 7],
            attitude_c: [f64::NAN; 3],
            v_c: [f64::NAN; 3],
            assumption_15_violated: false,
            vc_below_arm: false,
            diagnostics: Diagnostics::NONE,
        }
    }
}

impl ControlOutput3 {
    /// The output of a law that only commands inputs: `input = commanded = u` (the runner clamps
    /// it), no attitude reference or control vector (NaN).
    pub fn from_command(u: Input3) -> Self {
        Self { input: u, commanded: u, ..Self::default() }
    }

    /// Clamp the command to the actuator ranges (`input` and `saturated` from `commanded`).
    #[inline]
    pub fn clamp_to(&mut self, limits: &super::ActuatorLimits3) {
        let (input, saturated) = limits.clamp(&self.commanded);
        self.input = input;
        self.saturated = saturated;
    }
}

crate::commanded_output!(ControlOutput3, Input3, [bool; 7]);

crate::family::set_points!(ReferenceSample3);

/// Arm law, eqs. (7)-(9) extended to the three joints (contract "Arm"):
/// `[f_e, f_l, f_m] = R^T [0, 0, m g] + m [dd_e*, dd_l*, dd_m*] + kappa_sign kappa_m(d_tilde,
/// d_tilde_dot)`, `d_tilde = [d_e - d_e*, d_l - d_l*, d_m - d_m*]` \[m\], the nested saturation
/// componentwise in three components with one set of gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmLaw3 {
    /// Nested-saturation gains k_i^m, lambda_i^m, eq. (9), shared by the three components.
    pub gains: NestedSaturation,
    /// End-effector mass m the law compensates \[kg\].
    pub mass: f64,
    /// Gravity g [m/s^2].
    pub gravity: f64,
    /// Sign in front of kappa_m: -1 stabilizes (default); +1 is eq. (7)'s printed sign.
    pub kappa_sign: f64,
}

impl ArmLaw3 {
    /// The joint errors `d_tilde = [d_e - d_e*, d_l - d_l*, d_m - d_m*]` \[m\] and their rates
    /// [m/s], in the law's `[e, l, m]` order (the state stores the joints as `[d_m, d_l, d_e]`).
    #[inline]
    pub fn errors(x: &State3, r: &ReferenceSample3) -> (Vector3<f64>, Vector3<f64>) {
        let jr = idx3::JOINT_RATES;
        let e = Vector3::new(x[idx3::D_E] - r.d_e.value, x[idx3::D_L] - r.d_l.value, x[idx3::D_M] - r.d_m.value);
        let e_dot = Vector3::new(x[jr + 2] - r.d_e.d1, x[jr + 1] - r.d_l.d1, x[jr] - r.d_m.d1);
        (e, e_dot)
    }

    /// Gravity compensation `R^T [0, 0, m g]` \[N\] in the `[e, l, m]` order (the third row of R
    /// times m g): the joint forces that hold the effector's weight when the arm is at rest.
    #[inline]
    pub fn gravity_compensation(&self, x: &State3) -> Vector3<f64> {
        let rot = super::attitude(x).to_rotation_matrix();
        let m = rot.matrix();
        Vector3::new(m[(2, 0)], m[(2, 1)], m[(2, 2)]) * (self.mass * self.gravity)
    }

    /// Commanded `[f_e, f_l, f_m]` \[N\] before clamping.
    #[inline]
    pub fn forces(&self, x: &State3, r: &ReferenceSample3) -> Vector3<f64> {
        let (e, e_dot) = Self::errors(x, r);
        let kappa = self.gains.eval3(e, e_dot);
        self.gravity_compensation(x) + Vector3::new(r.d_e.d2, r.d_l.d2, r.d_m.d2) * self.mass + kappa * self.kappa_sign
    }

    /// Prop. 1's bound in 3-D on the Euclidean norm of `[f_e, f_l, f_m]` commanded by
    /// [`ArmLaw3::forces`], for references with `|[dd_e*, dd_l*, dd_m*]| <= max_ref_accel`
    /// [m/s^2]: `m g + m max_ref_accel + sqrt(3) lambda_2^m` \[N\].
    ///
    /// Derivation: the triangle inequality on the three terms. `|R^T [0, 0, m g]| = m g`
    /// exactly (R is a rotation); `|m dd*| <= m max_ref_accel`; each component of kappa_m is
    /// `lambda_2 sigma(.)` with `|sigma| <= 1`, so `|kappa_m| <= sqrt(3) lambda_2` (sqrt(2) in the
    /// plane, where kappa has two components). The bound is attained: when the attitude puts
    /// `R^T e_z` along `[1, 1, 1] / sqrt(3)`, the reference acceleration points the same way and
    /// all three components of kappa saturate with the sign that adds (tested).
    pub fn force_bound(&self, max_ref_accel: f64) -> f64 {
        self.mass * self.gravity + self.mass * max_ref_accel + self.gains.bound3()
    }
}

/// Position law, eqs. (17)-(18) extended (contract "Position"): `v_c = [0, 0, M g] -
/// kappa(p_tilde, p_tilde_dot)`, `p_tilde = p - p*` \[m\], componentwise in three components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionLaw3 {
    /// Nested-saturation gains k_i, lambda_i, eq. (18), shared by x, y, z.
    pub gains: NestedSaturation,
    /// UAV mass M \[kg\].
    pub mass: f64,
    /// Gravity g [m/s^2].
    pub gravity: f64,
}

impl PositionLaw3 {
    /// The position errors `p - p*` \[m\] and their rates `p_dot - p*_dot` [m/s].
    #[inline]
    pub fn errors(x: &State3, r: &ReferenceSample3) -> (Vector3<f64>, Vector3<f64>) {
        let (p, v) = (idx3::P, idx3::V);
        let e = Vector3::new(x[p] - r.x.value, x[p + 1] - r.y.value, x[p + 2] - r.z.value);
        let e_dot = Vector3::new(x[v] - r.x.d1, x[v + 1] - r.y.d1, x[v + 2] - r.z.d1);
        (e, e_dot)
    }

    /// The control vector v_c \[N\], inertial. No acceleration feed-forward (as in the plane).
    #[inline]
    pub fn control_vector(&self, x: &State3, r: &ReferenceSample3) -> Vector3<f64> {
        let (e, e_dot) = Self::errors(x, r);
        Vector3::new(0.0, 0.0, self.mass * self.gravity) - self.gains.eval3(e, e_dot)
    }
}

/// The solution of the 3-D thrust vectoring `R_c w = v_c` (contract "Thrust vectoring"):
/// the attitude reference `R_c = Rz(yaw_c) Ry(pitch_c) Rx(roll_c)` and the body-frame force `w` it
/// turns into `v_c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vectoring3 {
    /// The thrust's share `s` \[N\]: `sqrt(max(|v_c|^2 - f_e^2 - f_l^2, 0))` for the paper's
    /// vectoring (the paper's `T_c = s + f_m`), `|v_c|` for the standard one (`T = s`).
    pub s: f64,
    /// The body-frame force the solve rotates onto v_c \[N\]: `[-f_e, -f_l, s]` (the thrust's
    /// share and the arm's reaction), or `[0, 0, |v_c|]` for the standard vectoring.
    pub w: Vector3<f64>,
    /// roll_c \[rad\], in (-pi, pi].
    pub roll_c: f64,
    /// pitch_c \[rad\], in (-pi, pi] (beyond +-pi/2 when v_c points below the heading's
    /// horizon: the canonical ZYX angles of R_c are then `(roll_c + pi, pi - pitch_c, yaw_c +
    /// pi)`, wrapped).
    pub pitch_c: f64,
    /// yaw_c = yaw* \[rad\], as given.
    pub yaw_c: f64,
    /// `|v_c|^2 < f_e^2 + f_l^2`: the root was clipped at `s = 0`, so `|w| > |v_c|` and only the
    /// direction of v_c is matched (paper's vectoring only).
    pub vc_below_arm: bool,
    /// `|u_2| > rho` (see [`vectoring_angles`]): with the heading fixed at yaw*, no roll matches
    /// v_c's component along the heading frame's y axis, the arccosine's argument was clamped,
    /// and `R_c w` matches v_c only as closely as that allows. Happens only when the part of v_c
    /// in the heading's x-z plane is smaller than |f_e| (a v_c pointing almost sideways), or
    /// with the root clipped.
    pub roll_unreachable: bool,
}

impl Vectoring3 {
    /// R_c as a unit quaternion.
    #[inline]
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        rotation::quat_from_euler(Vector3::new(self.roll_c, self.pitch_c, self.yaw_c))
    }

    /// `R_c w - v_c` \[N\]: zero (to rounding) unless the root was clipped or the roll was
    /// unreachable.
    pub fn residual(&self, v_c: &Vector3<f64>) -> Vector3<f64> {
        self.rotation() * self.w - v_c
    }
}

/// The closed-form solve of `Rz(yaw) Ry(pitch) Rx(roll) w = v_c` for (roll, pitch) with the
/// heading `yaw` given. Returns `(roll, pitch, roll_unreachable)`, both angles in (-pi, pi].
///
/// Derivation. Let `u = Rz(yaw)^T v_c`, so `Ry(pitch) Rx(roll) w = u`. `Ry` leaves the second
/// component alone, so `u_2 = (Rx(roll) w)_2 = cos(roll) w_2 - sin(roll) w_3`; with
/// `w_2 = rho cos(beta)`, `w_3 = rho sin(beta)` (`rho = hypot(w_2, w_3)`, `beta = atan2(w_3, w_2)`)
/// that is `u_2 = rho cos(roll + beta)`, so `roll = -beta +- acos(u_2 / rho)`. Of the two the one of
/// smaller |roll| after wrapping is taken (the + branch on a tie): the vehicle rolls no more
/// than it must. Then `Rx(roll) w = [w_1, u_2, z_w]` with `z_w = sin(roll) w_2 + cos(roll) w_3`, and
/// `Ry(pitch)` turns the x-z pair `(w_1, z_w)`, of angle `atan2(w_1, z_w)` from z towards x, into
/// `(u_1, u_3)`, of angle `atan2(u_1, u_3)`: `pitch = atan2(u_1, u_3) - atan2(w_1, z_w)`, wrapped. The
/// pair lengths agree because `|u| = |w|` and the second components agree, so the solution is
/// exact whenever `|w| = |v_c|` and `|u_2| <= rho`.
///
/// Degenerate cases, all finite (no NaN from finite input):
/// - `rho = 0` (`w` along x_b: `f_l = 0` and `s = 0`): Rx leaves w alone, any roll works;
///   `roll = 0`. `roll_unreachable` when `u_2 != 0`.
/// - `|u_2| > rho` (or rounding just beyond): `acos` of the clamped ratio, `roll_unreachable`
///   when `|u_2| / rho > 1 + 1e-12` (not for rounding).
/// - `|v_c| = 0` or `w = 0`: `atan2(0, 0) = 0`, so the angles are those of the other vector.
///
/// In the plane (`w_2 = 0`, `w_3 = s > 0`, `u_2 = 0`, `yaw = 0`): `beta = pi/2`, `roll = 0`,
/// `z_w = s`, `pitch = atan2(v_x, v_z) - atan2(-f_e, s)`, and `-pitch` is eq. (16)'s
/// `arg(v_c) + arg([f_e, s])` with `arg(v) = atan2(-v_x, v_y)`.
pub fn vectoring_angles(w: &Vector3<f64>, v_c: &Vector3<f64>, yaw: f64) -> (f64, f64, bool) {
    let (sy, cy) = libm::sincos(yaw);
    let u = Vector3::new(cy * v_c.x + sy * v_c.y, -sy * v_c.x + cy * v_c.y, v_c.z);
    let rho = libm::hypot(w.y, w.z);
    let (roll, unreachable) = if rho > 0.0 {
        let beta = libm::atan2(w.z, w.y);
        let ratio = u.y / rho;
        let a = libm::acos(ratio.clamp(-1.0, 1.0));
        let plus = rotation::wrap_pi(-beta + a);
        let minus = rotation::wrap_pi(-beta - a);
        let roll = if libm::fabs(minus) < libm::fabs(plus) { minus } else { plus };
        (roll, libm::fabs(ratio) > 1.0 + 1e-12)
    } else {
        (0.0, u.y != 0.0)
    };
    let (sr, cr) = libm::sincos(roll);
    let z_w = sr * w.y + cr * w.z;
    let pitch = rotation::wrap_pi(libm::atan2(u.x, u.z) - libm::atan2(w.x, z_w));
    (roll, pitch, unreachable)
}

/// The paper's 3-D thrust vectoring (contract "Thrust vectoring", eq. 16 extended) for the
/// control vector `v_c` \[N\], the arm forces actually applied `f_e`, `f_l` \[N\] and the heading
/// `yaw_ref` \[rad\]: `s = sqrt(max(|v_c|^2 - f_e^2 - f_l^2, 0))`, `w = [-f_e, -f_l, s]`, angles by
/// [`vectoring_angles`]. The thrust is `T_c = s + f_m` (the caller adds f_m). Finite for every
/// finite input (see [`vectoring_angles`] for `|v_c| = 0` and `rho = 0`).
pub fn thrust_vectoring(v_c: &Vector3<f64>, f_e: f64, f_l: f64, yaw_ref: f64) -> Vectoring3 {
    let vc2 = v_c.norm_squared();
    let arm2 = f_e * f_e + f_l * f_l;
    let s = libm::sqrt((vc2 - f_e * f_e - f_l * f_l).max(0.0));
    let w = Vector3::new(-f_e, -f_l, s);
    let (roll_c, pitch_c, roll_unreachable) = vectoring_angles(&w, v_c, yaw_ref);
    Vectoring3 { s, w, roll_c, pitch_c, yaw_c: yaw_ref, vc_below_arm: vc2 < arm2, roll_unreachable }
}

/// The standard 3-D thrust vectoring of the vtol-baseline (contract): `w = [0, 0, |v_c|]`,
/// `T = |v_c|`, the arm's reaction ignored. For `|v_c| = 0`: `w = 0`, roll_c = pitch_c = 0.
pub fn standard_vectoring(v_c: &Vector3<f64>, yaw_ref: f64) -> Vectoring3 {
    let s = v_c.norm();
    let w = Vector3::new(0.0, 0.0, s);
    let (roll_c, pitch_c, roll_unreachable) = vectoring_angles(&w, v_c, yaw_ref);
    Vectoring3 { s, w, roll_c, pitch_c, yaw_c: yaw_ref, vc_below_arm: false, roll_unreachable }
}

/// Attitude law, eqs. (20)-(22) extended (contract "Attitude"): the log-map error
/// `e_R = vee(log(R_c^T R))` \[rad\], `tau_FB = -[k_P (e_x + k_D w_x), k_P (e_y + k_D w_y),
/// kp_yaw (e_z + kd_yaw w_z)]`, `tau_FF = [r + d_e, d_l, d_m - h] x [f_e, f_l, f_m]` [N m] (body
/// frame), and the flap mapping `F_x = -tau_y / c`, `F_y = tau_x / c`, `tau_z`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeLaw3 {
    /// k_P [N m/rad], roll and pitch.
    pub kp: f64,
    /// k_D \[s\], roll and pitch (printed form: the derivative gain is k_P k_D).
    pub kd: f64,
    /// Yaw gain [N m/rad].
    pub kp_yaw: f64,
    /// Yaw k_D \[s\] (the yaw derivative gain is kp_yaw kd_yaw).
    pub kd_yaw: f64,
    /// r \[m\]
    pub r: f64,
    /// h \[m\]
    pub h: f64,
    /// c \[m\]
    pub c: f64,
}

impl AttitudeLaw3 {
    /// The attitude error `e_R = vee(log(R_c^T R))` \[rad\]: the rotation vector (body frame)
    /// that takes R_c to R, angle in [0, pi]. In the plane it is `[0, pitch - pitch_c, 0]` with
    /// the difference wrapped, i.e. `-(theta - theta_c)`.
    #[inline]
    pub fn error(x: &State3, r_c: &UnitQuaternion<f64>) -> Vector3<f64> {
        rotation::log_vee(&(r_c.inverse() * super::attitude(x)))
    }

    /// Feedback `tau_FB` [N m], body frame, eq. (22) extended (printed form per axis).
    #[inline]
    pub fn feedback(&self, x: &State3, r_c: &UnitQuaternion<f64>) -> Vector3<f64> {
        let e = Self::error(x, r_c);
        let w = super::body_rates(x);
        -Vector3::new(
            self.kp * (e.x + self.kd * w.x),
            self.kp * (e.y + self.kd * w.y),
            self.kp_yaw * (e.z + self.kd_yaw * w.z),
        )
    }

    /// The arm's lever from the c.g. to the end effector, body frame:
    /// `b_e = [r + d_e, d_l, d_m - h]` \[m\] (O_e = p + R b_e).
    #[inline]
    pub fn effector_lever(&self, x: &State3) -> Vector3<f64> {
        Vector3::new(self.r + x[idx3::D_E], x[idx3::D_L], x[idx3::D_M] - self.h)
    }

    /// Feed-forward `tau_FF = b_e x [f_e, f_l, f_m]` [N m], body frame, eq. (21) extended: the
    /// joint forces push the effector with `+f` and the UAV with the reaction `-f`, whose line
    /// of action passes through O_e, so the arm's moment on the UAV about its c.g. is
    /// `-b_e x f`; tau_FF cancels it. In the plane `-tau_FF,y = -(d_m - h) f_e + (r + d_e) f_m`, eq. (21).
    #[inline]
    pub fn feed_forward(&self, x: &State3, arm_forces: &Vector3<f64>) -> Vector3<f64> {
        self.effector_lever(x).cross(arm_forces)
    }

    /// The body torque tau [N m] as flap forces and yaw torque `(F_x, F_y, tau_z)`:
    /// the flaps at `[0, 0, -c]` give the body torque `[c F_y, -c F_x, 0]`.
    #[inline]
    pub fn flaps(&self, tau: &Vector3<f64>) -> (f64, f64, f64) {
        (-tau.y / self.c, tau.x / self.c, tau.z)
    }
}

/// The paper's cascade in 3-D: the arm, position and attitude laws and the actuator ranges.
/// [`PaperLaws3::cascade`] is the thrust vectoring and the attitude law for any commanded arm
/// forces and control vector, as [`PaperLaws::cascade`] in the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperLaws3 {
    /// Arm law.
    pub arm: ArmLaw3,
    /// Position law.
    pub position: PositionLaw3,
    /// Attitude law.
    pub attitude: AttitudeLaw3,
    /// Actuator ranges (the arm forces are clamped to them before the thrust vectoring).
    pub limits: ActuatorLimits3,
}

impl PaperLaws3 {
    /// The scenario files' default gains in 3-D (the planar docking set,
    /// [`PaperLaws::docking`]: Table II's k*, lambda* with eps = 0.3 for the position loop and
    /// eps_m = 0.2 for the arm, k_P = 80, k_D = 0.35; yaw kp_yaw = 0.5, kd_yaw = 0.5), built on the
    /// parameters `p` the controller believes, with actuator ranges `limits`.
    pub fn docking(p: &Params3, limits: ActuatorLimits3) -> Self {
        PaperLaws3 {
            arm: ArmLaw3 {
                gains: NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.2),
                mass: p.effector_mass,
                gravity: p.gravity,
                kappa_sign: -1.0,
            },
            position: PositionLaw3 {
                gains: NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.3),
                mass: p.uav_mass,
                gravity: p.gravity,
            },
            attitude: AttitudeLaw3 { kp: 80.0, kd: 0.35, kp_yaw: 0.5, kd_yaw: 0.5, r: p.r, h: p.h, c: p.c },
            limits,
        }
    }

    /// The 3-D laws of planar ones: the same gains, masses and geometry; the yaw gains
    /// `kp_yaw`, `kd_yaw`; the ranges of [`ActuatorLimits3::from_planar`] with the yaw-torque
    /// range `yaw_torque`. In the plane its outputs are the planar laws' ones (module docs).
    pub fn from_planar(laws: &PaperLaws, kp_yaw: f64, kd_yaw: f64, yaw_torque: Range) -> Self {
        let (a, p, t) = (&laws.arm, &laws.position, &laws.attitude);
        PaperLaws3 {
            arm: ArmLaw3 { gains: a.gains, mass: a.mass, gravity: a.gravity, kappa_sign: a.kappa_sign },
            position: PositionLaw3 { gains: p.gains, mass: p.mass, gravity: p.gravity },
            attitude: AttitudeLaw3 { kp: t.kp, kd: t.kd, kp_yaw, kd_yaw, r: t.r, h: t.h, c: t.c },
            limits: ActuatorLimits3::from_planar(&laws.limits, yaw_torque),
        }
    }

    /// The UAV part of one sample: the commanded arm forces `arm_command = [f_e, f_l, f_m]` \[N\]
    /// are clamped to their ranges, then the thrust vectoring turns the control vector `v_c` \[N\]
    /// (inertial), the applied arm forces and the heading `yaw_ref` \[rad\] into `T`, `R_c` and
    /// the flap forces and yaw torque. [`Vectoring::Modified`]: `T_c = s + f_m`, `tau = tau_FF +
    /// tau_FB`; [`Vectoring::Standard`]: `T = |v_c|`, `tau = tau_FB`. Returns the clamped output
    /// with its saturation and assumption flags; `commanded` keeps the unclamped arm forces.
    pub fn cascade(
        &self,
        x: &State3,
        arm_command: Vector3<f64>,
        v_c: Vector3<f64>,
        vectoring: Vectoring,
        yaw_ref: f64,
    ) -> ControlOutput3 {
        let lim = &self.limits;
        let (f_e, _) = lim.f_e.clamp(arm_command.x);
        let (f_l, _) = lim.f_l.clamp(arm_command.y);
        let (f_m, _) = lim.f_m.clamp(arm_command.z);
        let (vec, t_c, tau) = match vectoring {
            Vectoring::Modified => {
                let vec = thrust_vectoring(&v_c, f_e, f_l, yaw_ref);
                let r_c = vec.rotation();
                let tau = self.attitude.feed_forward(x, &Vector3::new(f_e, f_l, f_m)) + self.attitude.feedback(x, &r_c);
                (vec, vec.s + f_m, tau)
            }
            Vectoring::Standard => {
                let vec = standard_vectoring(&v_c, yaw_ref);
                (vec, vec.s, self.attitude.feedback(x, &vec.rotation()))
            }
        };
        let (flap_x, flap_y, yaw_torque) = self.attitude.flaps(&tau);
        let commanded = Input3 {
            thrust: t_c,
            flap_x,
            flap_y,
            yaw_torque,
            f_m: arm_command.z,
            f_l: arm_command.y,
            f_e: arm_command.x,
        };
        let (input, saturated) = lim.clamp(&commanded);
        ControlOutput3 {
            input,
            commanded,
            saturated,
            attitude_c: [vec.roll_c, vec.pitch_c, vec.yaw_c],
            v_c: [v_c.x, v_c.y, v_c.z],
            assumption_15_violated: v_c.norm_squared() <= 0.0 || vec.s <= 0.0 || vec.roll_unreachable,
            vc_below_arm: vec.vc_below_arm,
            diagnostics: Diagnostics::NONE,
        }
    }

    /// The paper's law in 3-D (arm and position laws through [`PaperLaws3::cascade`], heading
    /// `yaw* = r.yaw.value`).
    #[inline]
    pub fn paper(&self, x: &State3, r: &ReferenceSample3, vectoring: Vectoring) -> ControlOutput3 {
        self.cascade(x, self.arm.forces(x, r), self.position.control_vector(x, r), vectoring, r.yaw.value)
    }
}

/// Which 3-D law (`controller.kind` of a full-3d scenario): the one
/// [`ControllerKind`](crate::control::ControllerKind) at the 3-D input; the interaction laws
/// run on [`Cascade3`].
pub type ControllerKind3 = crate::control::ControllerKind<Input3>;

/// The 3-D controllers a scenario file can name, on the paper's cascade `laws`; the
/// interaction laws push on `wall` (its frame, [`WallFrame`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShippedController3 {
    /// Which law.
    pub kind: ControllerKind3,
    /// The laws and actuator ranges.
    pub laws: PaperLaws3,
    /// The wall the interaction laws act on (the scenario's plane at t = 0).
    pub wall: WallFrame,
}

impl ShippedController3 {
    /// A controller of `kind` on `laws` whose interaction laws push on the wall `x = 1 m` facing
    /// -x (the contract's default wall; [`ShippedController3::wall`] for any other).
    pub fn new(kind: ControllerKind3, laws: PaperLaws3) -> Self {
        Self { kind, laws, wall: WallFrame::new(-Vector3::x(), Vector3::x()) }
    }

    /// The interaction laws' cascade: the laws and the wall.
    #[inline]
    pub fn cascade(&self) -> Cascade3 {
        Cascade3 { laws: self.laws, wall: self.wall }
    }
}

/// Internal state of a [`ShippedController3`]: the paper's laws are static; the interaction
/// laws keep their integrators, observers and tanks here, one field per law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerMemory3 {
    /// Number of samples taken so far.
    pub samples: u64,
    /// The interaction laws' memories.
    pub law: LawMemory3,
}

/// The memory of each interaction law in 3-D ([`ControllerMemory3::law`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawMemory3 {
    /// `paper-integral`.
    pub integral: crate::interaction::IntegralMemory<[f64; 3]>,
    /// `energy-tank`.
    pub energy_tank: crate::interaction::EnergyTankMemory<[f64; 3]>,
    /// `admittance`.
    pub admittance: crate::interaction::AdmittanceMemory,
    /// `hybrid-force`.
    pub hybrid: crate::interaction::HybridForceMemory,
    /// `observer-force`.
    pub observer: crate::interaction::ObserverForceMemory,
}

impl ShippedController3 {
    /// One sample of a static law (paper, vtol-baseline, open-loop) at the measured state `x`
    /// with references `r` (these laws read no force sensor and no clock). For every kind use
    /// [`ShippedController3::sample_at`].
    pub fn sample(&self, mem: &mut ControllerMemory3, x: &State3, r: &ReferenceSample3) -> ControlOutput3 {
        self.sample_at(mem, 0.0, &Measurement3::new(*x, f64::NAN), r)
    }

    /// One control sample of any kind at time `t` \[s\] (the interaction laws of
    /// [`crate::interaction`] on [`ShippedController3::cascade`]).
    pub fn sample_at(
        &self,
        mem: &mut ControllerMemory3,
        t: f64,
        m: &Measurement3,
        r: &ReferenceSample3,
    ) -> ControlOutput3 {
        use crate::interaction::{Admittance, EnergyTank, HybridForce, Impedance, ObserverForce, PaperIntegral};
        mem.samples += 1;
        let x = &m.state;
        let paper = self.cascade();
        match self.kind {
            ControllerKind3::OpenLoop(u) => {
                let (input, saturated) = self.laws.limits.clamp(&u);
                ControlOutput3 { input, saturated, ..ControlOutput3::from_command(u) }
            }
            ControllerKind3::Paper => self.laws.paper(x, r, Vectoring::Modified),
            ControllerKind3::VtolBaseline => self.laws.paper(x, r, Vectoring::Standard),
            ControllerKind3::PaperIntegral(gains) => {
                PaperIntegral { paper, gains }.update(&mut mem.law.integral, t, m, r)
            }
            ControllerKind3::Impedance(gains) => Impedance { paper, gains }.update(&mut (), t, m, r),
            ControllerKind3::EnergyTank(gains) => EnergyTank { paper, gains }.update(&mut mem.law.energy_tank, t, m, r),
            ControllerKind3::Admittance(gains) => Admittance { paper, gains }.update(&mut mem.law.admittance, t, m, r),
            ControllerKind3::HybridForce(gains) => HybridForce { paper, gains }.update(&mut mem.law.hybrid, t, m, r),
            ControllerKind3::ObserverForce(gains) => {
                ObserverForce { paper, gains }.update(&mut mem.law.observer, t, m, r)
            }
        }
    }

    /// Check of the paper's vectoring on an output: `R_c [-f_e, -f_l, T_c - f_m] - v_c` \[N\] with
    /// the applied arm forces and the commanded thrust (zero to rounding unless the root was
    /// clipped or the roll was unreachable).
    pub fn thrust_vectoring_residual(out: &ControlOutput3) -> Vector3<f64> {
        let [roll, pitch, yaw] = out.attitude_c;
        let r_c = rotation::quat_from_euler(Vector3::new(roll, pitch, yaw));
        let w = Vector3::new(-out.input.f_e, -out.input.f_l, out.commanded.thrust - out.input.f_m);
        r_c * w - Vector3::from(out.v_c)
    }
}

impl Controller<Spatial> for ShippedController3 {
    type Memory = ControllerMemory3;
    fn init(&self) -> ControllerMemory3 {
        use crate::interaction::{EnergyTank, ObserverForce};
        let mut law = LawMemory3::default();
        let paper = self.cascade();
        if let ControllerKind3::EnergyTank(gains) = self.kind {
            law.energy_tank = EnergyTank { paper, gains }.init();
        }
        if let ControllerKind3::ObserverForce(gains) = self.kind {
            law.observer = ObserverForce { paper, gains }.init();
        }
        ControllerMemory3 { samples: 0, law }
    }
    fn update(&self, mem: &mut ControllerMemory3, t: f64, m: &Measurement3, r: &ReferenceSample3) -> ControlOutput3 {
        self.sample_at(mem, t, m, r)
    }
    /// Prop. 1's 3-D bound [`ArmLaw3::force_bound`] (as the planar controller: the impedance
    /// laws' own bound, none for the force regulation, which replaces the arm loop in contact).
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        use crate::interaction::{EnergyTank, Impedance, PaperIntegral};
        let paper = self.cascade();
        match self.kind {
            ControllerKind3::Impedance(gains) => Impedance { paper, gains }.arm_force_bound(max_ref_accel),
            ControllerKind3::EnergyTank(gains) => EnergyTank { paper, gains }.arm_force_bound(max_ref_accel),
            ControllerKind3::PaperIntegral(gains) => PaperIntegral { paper, gains }.arm_force_bound(max_ref_accel),
            ControllerKind3::HybridForce(_) | ControllerKind3::ObserverForce(_) => None,
            _ => Some(self.laws.arm.force_bound(max_ref_accel)),
        }
    }
}

/// The 3-D cascade the interaction laws of [`crate::interaction`] run on: the paper's 3-D laws
/// and the wall they push on ([`WallFrame`]: inward normal nu, tangents t1, t2). The contact
/// frame's quantities ([`crate::interaction::frame`]) in 3-D, with `R` the attitude, `e_1` the
/// d_e axis x_b, the joints' forces `f = [f_e, f_l, f_m]` along `[x_b, y_b, z_b]` and the nominal
/// effector point `p_e = p + R a`, `a = [r + d_e, d_l, d_m - h]` (the plant's, eq. 2 extended).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cascade3 {
    /// The paper's 3-D laws and actuator ranges.
    pub laws: PaperLaws3,
    /// The wall's frame.
    pub wall: WallFrame,
}

impl Cascade3 {
    /// The attitude matrix R (body to inertial).
    #[inline]
    fn rot(x: &State3) -> nalgebra::Matrix3<f64> {
        super::attitude(x).to_rotation_matrix().into_inner()
    }

    /// The effector's offset `a = [r + d_e, d_l, d_m - h]` \[m\] and its rate (body frame).
    #[inline]
    fn arm_offset(&self, x: &State3) -> (Vector3<f64>, Vector3<f64>) {
        let at = &self.laws.attitude;
        let jr = idx3::JOINT_RATES;
        let a = Vector3::new(at.r + x[idx3::D_E], x[idx3::D_L], x[idx3::D_M] - at.h);
        (a, Vector3::new(x[jr + 2], x[jr + 1], x[jr]))
    }
}

impl ContactCascade for Cascade3 {
    type Family = Spatial;
    type State = State3;
    type Arm = Vector3<f64>;
    type Cart = Vector3<f64>;
    type Coords = [f64; 3];

    fn position_error(x: &State3, r: &ReferenceSample3) -> [f64; 3] {
        PositionLaw3::errors(x, r).0.into()
    }
    fn d_e(&self, x: &State3) -> (f64, f64) {
        (x[idx3::D_E], x[idx3::JOINT_RATES + 2])
    }

    fn paper_arm(&self, x: &State3, r: &ReferenceSample3) -> Vector3<f64> {
        self.laws.arm.forces(x, r)
    }
    fn add_f_e(mut arm: Vector3<f64>, df: f64) -> Vector3<f64> {
        arm.x += df;
        arm
    }
    fn control_vector(&self, x: &State3, r: &ReferenceSample3) -> Vector3<f64> {
        self.laws.position.control_vector(x, r)
    }
    fn cascade(&self, x: &State3, arm: Vector3<f64>, v_c: Vector3<f64>, r: &ReferenceSample3) -> ControlOutput3 {
        self.laws.cascade(x, arm, v_c, Vectoring::Modified, r.yaw.value)
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> f64 {
        self.laws.arm.force_bound(max_ref_accel)
    }
    fn effector_mass_and_gravity(&self) -> (f64, f64) {
        (self.laws.arm.mass, self.laws.arm.gravity)
    }

    fn normal_force(&self, x: &State3, arm: Vector3<f64>) -> f64 {
        // the arm's force and the effector's weight along nu (on an inclined wall the weight has
        // a normal part, which the arm's gravity compensation cancels)
        let a = &self.laws.arm;
        self.wall.nu.dot(&(Self::rot(x) * arm)) - a.mass * a.gravity * self.wall.nu.z
    }
    fn with_normal_force(&self, x: &State3, arm: Vector3<f64>, f_n: f64) -> Vector3<f64> {
        // nu . R e_i for the three joint axes
        let a = &self.laws.arm;
        let c = Self::rot(x).transpose() * self.wall.nu;
        let f_e = (f_n + a.mass * a.gravity * self.wall.nu.z - arm.y * c.y - arm.z * c.z) / c.x;
        Vector3::new(f_e, arm.y, arm.z)
    }
    fn normal_rate(&self, x: &State3) -> f64 {
        self.wall.nu.dot(&self.effector(x)[1])
    }
    fn d_e_axis_normal(&self, x: &State3) -> f64 {
        self.wall.nu.dot(&Self::rot(x).column(0).into_owned())
    }
    fn effector(&self, x: &State3) -> [Vector3<f64>; 2] {
        let rot = Self::rot(x);
        let (a, a_dot) = self.arm_offset(x);
        let w = super::body_rates(x);
        [super::position(x) + rot * a, super::velocity(x) + rot * (w.cross(&a) + a_dot)]
    }
    fn effector_set_point(&self, r: &ReferenceSample3) -> [Vector3<f64>; 3] {
        // p_e* = p* + Rz(yaw*) a*, a* = [r + d_e*, d_l*, d_m* - h] (level body at the heading),
        // differentiated twice with Rz' = yaw*' Rz J, J a = [-a_y, a_x, 0]
        let at = &self.laws.attitude;
        let a = Vector3::new(at.r + r.d_e.value, r.d_l.value, r.d_m.value - at.h);
        let a1 = Vector3::new(r.d_e.d1, r.d_l.d1, r.d_m.d1);
        let a2 = Vector3::new(r.d_e.d2, r.d_l.d2, r.d_m.d2);
        let j = |v: Vector3<f64>| Vector3::new(-v.y, v.x, 0.0);
        let (w1, w2) = (r.yaw.d1, r.yaw.d2);
        let (sy, cy) = libm::sincos(r.yaw.value);
        let rz = nalgebra::Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
        let p = Vector3::new(r.x.value, r.y.value, r.z.value);
        let v = Vector3::new(r.x.d1, r.y.d1, r.z.d1);
        let acc = Vector3::new(r.x.d2, r.y.d2, r.z.d2);
        let flat = Vector3::new(a.x, a.y, 0.0);
        [p + rz * a, v + rz * (a1 + j(a) * w1), acc + rz * (a2 + j(a1) * (2.0 * w1) + j(a) * w2 - flat * (w1 * w1))]
    }
    crate::interaction::frame::wall_frame_methods!();
    fn joint_forces(&self, x: &State3, force: Vector3<f64>) -> Vector3<f64> {
        let arm = &self.laws.arm;
        Self::rot(x).transpose() * (force + Vector3::new(0.0, 0.0, arm.mass * arm.gravity))
    }
    fn applied_force(&self, x: &State3, out: &ControlOutput3) -> Vector3<f64> {
        let arm = &self.laws.arm;
        let f = Vector3::new(out.input.f_e, out.input.f_l, out.input.f_m);
        Self::rot(x) * f - Vector3::new(0.0, 0.0, arm.mass * arm.gravity)
    }

    fn momentum(&self, x: &State3) -> (f64, f64, f64) {
        // p = m v_e . t, t = R e_1; p_dot = f_e + m v_e . t_dot - m g t_z - (nu . t) f_c with
        // t_dot = R (omega x e_1) (the d_e row of the Lagrange equations: only the effector's
        // kinetic energy depends on d_e_dot)
        let arm = &self.laws.arm;
        let rot = Self::rot(x);
        let t = rot.column(0).into_owned();
        let t_dot = rot * super::body_rates(x).cross(&Vector3::x());
        let v = self.effector(x)[1];
        (arm.mass * v.dot(&t), arm.mass * v.dot(&t_dot) - arm.mass * arm.gravity * t.z, self.wall.nu.dot(&t))
    }
    fn penetration(&self, x: &State3, wall: f64) -> (f64, f64) {
        let [p, v] = self.effector(x);
        (self.wall.nu.dot(&p) - wall, self.wall.nu.dot(&v))
    }

    fn f_e_saturated(out: &ControlOutput3) -> bool {
        out.saturated[6]
    }
    fn position_saturated(out: &ControlOutput3) -> bool {
        out.saturated[0] || out.saturated[1] || out.saturated[2]
    }
    fn applied_f_e(&self, _x: &State3, out: &ControlOutput3) -> f64 {
        out.input.f_e
    }
    fn diagnostics(out: &mut ControlOutput3) -> &mut Diagnostics {
        &mut out.diagnostics
    }
}
