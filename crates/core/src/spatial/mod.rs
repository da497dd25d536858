//! The three-dimensional case (`scenario-contract-3d.md`, the paper's "future activities"): a
//! ducted fan in 3-D with a three-joint prismatic arm, its full model, walls as planes of any
//! orientation, and the paper's controller extended.
//!
//! ## Frames and state
//! - Inertial frame: x forward, y left, z up; gravity `[0, 0, -g]`.
//! - Body frame (FLU) at the UAV c.g.; attitude `R = Rz(yaw) Ry(pitch) Rx(roll)` maps body to
//!   inertial. Files and CSV use these ZYX Euler angles; the simulator integrates a unit
//!   quaternion (no Euler singularity inside), see [`rotation`].
//! - The integrated state [`State3`] (19 numbers, [`idx3`]): position `p` (inertial), the
//!   attitude quaternion `[w, x, y, z]`, the joints `d = [d_m, d_l, d_e]`, the inertial velocity
//!   `p_dot`, the body rates `omega` (`omega^ = R^T R_dot`) and the joint rates `d_dot`.
//! - The file/CSV coordinates [`Coords3`] `q = [x, y, z, roll, pitch, yaw, d_m, d_l, d_e]` and
//!   their time derivatives (Euler-angle rates, not body rates): [`q_of`], [`state_from_q`].
//!
//! ## The plane inside
//! A motion in the inertial x-z plane is the planar system with planar
//! `(x, y, theta, d_m, d_e) = (x, z, -pitch, d_m, d_e)`: [`from_planar`], [`to_planar`].

pub mod conditions;
pub mod control;
pub mod family;
pub mod lanes;
pub mod model;
pub mod rotation;

use crate::contact::{ContactLaw, Friction, NormalForceLaw};
use crate::params::{Problem, Range};
use nalgebra::{SVector, UnitQuaternion, Vector3};

/// File/CSV coordinates `q = [x, y, z, roll, pitch, yaw, d_m, d_l, d_e]` [m, m, m, rad, rad,
/// rad, m, m, m] (or their time derivatives).
pub type Coords3 = SVector<f64, 9>;
/// The integrated plant state: `[p (3), quaternion w x y z (4), d_m d_l d_e (3), p_dot (3),
/// omega body (3), d_dot (3)]` (indices in [`idx3`]).
pub type State3 = SVector<f64, 19>;

/// Index of each part of a [`State3`].
pub mod idx3 {
    /// Inertial position p = [x, y, z] \[m\] (3 entries from here).
    pub const P: usize = 0;
    /// Attitude quaternion `[w, x, y, z]` (unit; 4 entries from here).
    pub const QUAT: usize = 3;
    /// Joints `[d_m, d_l, d_e]` \[m\] (3 entries from here).
    pub const JOINTS: usize = 7;
    /// d_m \[m\], along z_b.
    pub const D_M: usize = 7;
    /// d_l \[m\], along y_b (the lateral stage, new in 3-D).
    pub const D_L: usize = 8;
    /// d_e \[m\], along x_b.
    pub const D_E: usize = 9;
    /// Inertial velocity p_dot [m/s] (3 entries from here).
    pub const V: usize = 10;
    /// Body rates omega [rad/s] (3 entries from here).
    pub const OMEGA: usize = 13;
    /// Joint rates `[d_m_dot, d_l_dot, d_e_dot]` [m/s] (3 entries from here).
    pub const JOINT_RATES: usize = 16;
    /// Number of state entries.
    pub const N: usize = 19;
}

/// Index of each coordinate in [`Coords3`] (the file/CSV order).
pub mod q3 {
    /// x \[m\]
    pub const X: usize = 0;
    /// y \[m\]
    pub const Y: usize = 1;
    /// z \[m\] (altitude)
    pub const Z: usize = 2;
    /// roll \[rad\]
    pub const ROLL: usize = 3;
    /// pitch \[rad\]
    pub const PITCH: usize = 4;
    /// yaw \[rad\]
    pub const YAW: usize = 5;
    /// d_m \[m\]
    pub const D_M: usize = 6;
    /// d_l \[m\]
    pub const D_L: usize = 7;
    /// d_e \[m\]
    pub const D_E: usize = 8;
}

/// Position p \[m\] of a state.
#[inline]
pub fn position(x: &State3) -> Vector3<f64> {
    x.fixed_rows::<3>(idx3::P).into_owned()
}

/// Inertial velocity p_dot [m/s] of a state.
#[inline]
pub fn velocity(x: &State3) -> Vector3<f64> {
    x.fixed_rows::<3>(idx3::V).into_owned()
}

/// Body rates omega [rad/s] of a state.
#[inline]
pub fn body_rates(x: &State3) -> Vector3<f64> {
    x.fixed_rows::<3>(idx3::OMEGA).into_owned()
}

/// Joints `[d_m, d_l, d_e]` \[m\] of a state.
#[inline]
pub fn joints(x: &State3) -> Vector3<f64> {
    x.fixed_rows::<3>(idx3::JOINTS).into_owned()
}

/// Joint rates `[d_m_dot, d_l_dot, d_e_dot]` [m/s] of a state.
#[inline]
pub fn joint_rates(x: &State3) -> Vector3<f64> {
    x.fixed_rows::<3>(idx3::JOINT_RATES).into_owned()
}

/// The attitude of a state as a unit quaternion (the stored one, normalized: integrators do not
/// keep |q| = 1 exactly, so everything that reads the attitude goes through here).
#[inline]
pub fn attitude(x: &State3) -> UnitQuaternion<f64> {
    let q = nalgebra::Quaternion::new(x[idx3::QUAT], x[idx3::QUAT + 1], x[idx3::QUAT + 2], x[idx3::QUAT + 3]);
    UnitQuaternion::new_normalize(q)
}

/// A state from file/CSV coordinates `q` and their time derivatives `q_dot` (Euler rates turned
/// into body rates, [`rotation::body_rates_from_euler_rates`]).
pub fn state_from_q(q: &Coords3, q_dot: &Coords3) -> State3 {
    let mut s = State3::zeros();
    let euler = Vector3::new(q[q3::ROLL], q[q3::PITCH], q[q3::YAW]);
    let euler_dot = Vector3::new(q_dot[q3::ROLL], q_dot[q3::PITCH], q_dot[q3::YAW]);
    let quat = rotation::quat_from_euler(euler);
    let qc = quat.quaternion().coords; // nalgebra stores [x, y, z, w]
    s[idx3::P] = q[q3::X];
    s[idx3::P + 1] = q[q3::Y];
    s[idx3::P + 2] = q[q3::Z];
    s[idx3::QUAT] = qc[3];
    s[idx3::QUAT + 1] = qc[0];
    s[idx3::QUAT + 2] = qc[1];
    s[idx3::QUAT + 3] = qc[2];
    s[idx3::D_M] = q[q3::D_M];
    s[idx3::D_L] = q[q3::D_L];
    s[idx3::D_E] = q[q3::D_E];
    s[idx3::V] = q_dot[q3::X];
    s[idx3::V + 1] = q_dot[q3::Y];
    s[idx3::V + 2] = q_dot[q3::Z];
    let w = rotation::body_rates_from_euler_rates(euler, euler_dot);
    s.fixed_rows_mut::<3>(idx3::OMEGA).copy_from(&w);
    s[idx3::JOINT_RATES] = q_dot[q3::D_M];
    s[idx3::JOINT_RATES + 1] = q_dot[q3::D_L];
    s[idx3::JOINT_RATES + 2] = q_dot[q3::D_E];
    s
}

/// File/CSV coordinates and their time derivatives of a state: `(q, q_dot)` with ZYX Euler
/// angles (roll, yaw in (-pi, pi], pitch in [-pi/2, pi/2]) and Euler rates (undefined at
/// pitch = +-pi/2, where they are not finite).
pub fn q_of(x: &State3) -> (Coords3, Coords3) {
    let euler = rotation::euler_from_quat(&attitude(x));
    let euler_dot = rotation::euler_rates_from_body_rates(euler, body_rates(x));
    let mut q = Coords3::zeros();
    let mut qd = Coords3::zeros();
    for i in 0..3 {
        q[q3::X + i] = x[idx3::P + i];
        q[q3::ROLL + i] = euler[i];
        q[q3::D_M + i] = x[idx3::JOINTS + i];
        qd[q3::X + i] = x[idx3::V + i];
        qd[q3::ROLL + i] = euler_dot[i];
        qd[q3::D_M + i] = x[idx3::JOINT_RATES + i];
    }
    (q, qd)
}

/// The 3-D state of a planar state `[x, y, theta, d_m, d_e, rates]` under the contract's map
/// (3-D `x, z, pitch, d_m, d_e` = planar `x, y, -theta, d_m, d_e`; everything out of the plane 0).
pub fn from_planar(s: &crate::planar::State) -> State3 {
    use crate::planar::idx;
    let mut q = Coords3::zeros();
    let mut qd = Coords3::zeros();
    let r = idx::RATE;
    q[q3::X] = s[idx::X];
    q[q3::Z] = s[idx::Y];
    q[q3::PITCH] = -s[idx::THETA];
    q[q3::D_M] = s[idx::D_M];
    q[q3::D_E] = s[idx::D_E];
    qd[q3::X] = s[r + idx::X];
    qd[q3::Z] = s[r + idx::Y];
    qd[q3::PITCH] = -s[r + idx::THETA];
    qd[q3::D_M] = s[r + idx::D_M];
    qd[q3::D_E] = s[r + idx::D_E];
    state_from_q(&q, &qd)
}

/// The planar state of a 3-D state under the contract's map (drops everything out of the
/// plane; planar `theta = -pitch`, `theta_dot = -omega_y`).
pub fn to_planar(x: &State3) -> crate::planar::State {
    use crate::planar::idx;
    let (q, _) = q_of(x);
    let mut s = crate::planar::State::zeros();
    let r = idx::RATE;
    s[idx::X] = x[idx3::P];
    s[idx::Y] = x[idx3::P + 2];
    s[idx::THETA] = -q[q3::PITCH];
    s[idx::D_M] = x[idx3::D_M];
    s[idx::D_E] = x[idx3::D_E];
    s[r + idx::X] = x[idx3::V];
    s[r + idx::Y] = x[idx3::V + 2];
    // in the plane omega_y = pitch_dot
    s[r + idx::THETA] = -x[idx3::OMEGA + 1];
    s[r + idx::D_M] = x[idx3::JOINT_RATES];
    s[r + idx::D_E] = x[idx3::JOINT_RATES + 2];
    s
}

/// The seven inputs of the 3-D vehicle, `u = [T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Input3 {
    /// Thrust T \[N\], along z_b through the c.g.
    pub thrust: f64,
    /// Flap force F_x \[N\] along x_b at `[0, 0, -c]` (body torque `-c F_x` about y_b).
    pub flap_x: f64,
    /// Flap force F_y \[N\] along y_b at `[0, 0, -c]` (body torque `c F_y` about x_b).
    pub flap_y: f64,
    /// Yaw torque tau_z [N m] about z_b.
    pub yaw_torque: f64,
    /// Joint force f_m \[N\] on d_m (along z_b).
    pub f_m: f64,
    /// Joint force f_l \[N\] on d_l (along y_b).
    pub f_l: f64,
    /// Joint force f_e \[N\] on d_e (along x_b).
    pub f_e: f64,
}

impl crate::family::InputValues for Input3 {
    #[inline]
    fn value(&self, i: usize) -> f64 {
        self.to_array()[i]
    }
    #[inline]
    fn from_values(v: &[f64]) -> Self {
        Self::from_array([v[0], v[1], v[2], v[3], v[4], v[5], v[6]])
    }
}

impl Input3 {
    /// From `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
    pub const fn from_array(u: [f64; 7]) -> Self {
        Self { thrust: u[0], flap_x: u[1], flap_y: u[2], yaw_torque: u[3], f_m: u[4], f_l: u[5], f_e: u[6] }
    }
    /// As `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
    pub const fn to_array(self) -> [f64; 7] {
        [self.thrust, self.flap_x, self.flap_y, self.yaw_torque, self.f_m, self.f_l, self.f_e]
    }
    /// The 3-D input of a planar one (planar `F` = `F_x`; out-of-plane inputs 0).
    pub const fn from_planar(u: &crate::planar::Input) -> Self {
        Self { thrust: u.thrust, flap_x: u.flap, flap_y: 0.0, yaw_torque: 0.0, f_m: u.f_m, f_l: 0.0, f_e: u.f_e }
    }
}

/// Mechanical parameters of the 3-D vehicle (`[plant]` with `model = "full-3d"`). With the `serde`
/// feature the field names are the scenario keys; every key defaults to Table I extended (the
/// contract's example).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Params3 {
    /// Gravity g [m/s^2].
    pub gravity: f64,
    /// UAV mass M \[kg\].
    pub uav_mass: f64,
    /// UAV inertia diag(J_xx, J_yy, J_zz) in the body frame [kg m^2].
    pub uav_inertia: [f64; 3],
    /// Link mass m_m \[kg\] at O_m.
    pub link_mass: f64,
    /// Link inertia diag(J_xx, J_yy, J_zz), rotating with the body [kg m^2].
    pub link_inertia: [f64; 3],
    /// End-effector mass m_e \[kg\] at O_e.
    pub effector_mass: f64,
    /// End-effector inertia diag(J_xx, J_yy, J_zz), rotating with the body [kg m^2].
    pub effector_inertia: [f64; 3],
    /// Forward offset r of the arm base from the c.g. \[m\].
    pub r: f64,
    /// Offset h of the arm base below the c.g. \[m\].
    pub h: f64,
    /// Distance c from the c.g. down to the flap forces' point \[m\].
    pub c: f64,
    /// Viscous damping `[D_x, D_y, D_z, D_roll, D_pitch, D_yaw, D_m, D_l, D_e]`: force
    /// `-D_xyz * p_dot` at p (inertial), body torque `-D_rpy * omega`, joint forces
    /// `-D_j * d_dot` [N s/m, N m s].
    pub damping: [f64; 9],
}

impl Params3 {
    /// The contract's example (Table I with isotropic roll/pitch and J_zz = 0.03 kg m^2).
    pub const TABLE_I: Self = Self {
        gravity: 9.81,
        uav_mass: 1.8,
        uav_inertia: [0.019, 0.019, 0.03],
        link_mass: 0.01,
        link_inertia: [1e-4; 3],
        effector_mass: 0.1,
        effector_inertia: [1e-4; 3],
        r: 0.15,
        h: 0.0,
        c: 0.2,
        damping: [0.0; 9],
    };

    /// Total mass M + m_m + m_e \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.uav_mass + self.link_mass + self.effector_mass
    }

    /// The 3-D parameters of a planar vehicle: the planar pitch inertias on J_yy, the other body
    /// axes given by `roll_yaw` = (J_xx, J_zz) of the UAV (the links' J_xx, J_zz take the planar
    /// value); planar damping `[dx, dy, dtheta, dm, de]` goes to `[dx, 0, dy, 0, dtheta, 0, dm, 0,
    /// de]`.
    pub fn from_planar(p: &crate::params::PlantParams, roll_yaw: [f64; 2]) -> Self {
        let d = p.damping;
        Self {
            gravity: p.gravity,
            uav_mass: p.uav_mass,
            uav_inertia: [roll_yaw[0], p.uav_inertia, roll_yaw[1]],
            link_mass: p.link_mass,
            link_inertia: [p.link_inertia; 3],
            effector_mass: p.effector_mass,
            effector_inertia: [p.effector_inertia; 3],
            r: p.r,
            h: p.h,
            c: p.c,
            damping: [d[0], 0.0, d[1], 0.0, d[2], 0.0, d[3], 0.0, d[4]],
        }
    }

    /// Every value outside its allowed range, in field order (key and index named): masses and
    /// `c` > 0 (link mass >= 0), UAV inertias > 0, link/effector inertias and damping >= 0,
    /// gravity >= 0, offsets finite.
    pub fn problems(&self, report: &mut impl FnMut(Problem)) {
        use crate::params::{finite, non_negative, positive};
        non_negative("gravity", None, self.gravity, report);
        positive("uav_mass", None, self.uav_mass, report);
        for (i, j) in self.uav_inertia.iter().enumerate() {
            positive("uav_inertia", Some(i), *j, report);
        }
        non_negative("link_mass", None, self.link_mass, report);
        for (i, j) in self.link_inertia.iter().enumerate() {
            non_negative("link_inertia", Some(i), *j, report);
        }
        positive("effector_mass", None, self.effector_mass, report);
        for (i, j) in self.effector_inertia.iter().enumerate() {
            non_negative("effector_inertia", Some(i), *j, report);
        }
        finite("r", None, self.r, report);
        finite("h", None, self.h, report);
        positive("c", None, self.c, report);
        for (i, d) in self.damping.iter().enumerate() {
            non_negative("damping", Some(i), *d, report);
        }
    }
}

impl Default for Params3 {
    fn default() -> Self {
        Self::TABLE_I
    }
}

/// Actuator ranges of the seven inputs (`[actuators]` of a 3-D scenario).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ActuatorLimits3 {
    /// Thrust range \[N\].
    pub thrust: Range,
    /// Flap force range \[N\], for F_x and F_y each.
    pub flap: Range,
    /// Yaw torque range [N m].
    pub yaw_torque: Range,
    /// f_m range \[N\].
    pub f_m: Range,
    /// f_l range \[N\].
    pub f_l: Range,
    /// f_e range \[N\].
    pub f_e: Range,
}

impl ActuatorLimits3 {
    /// The contract's example: Table I plus tau_z in [-0.5, 0.5] N m and f_l in [-7, 7] N.
    pub const TABLE_I: Self = Self {
        thrust: Range::new(0.0, 30.0),
        flap: Range::new(-3.0, 3.0),
        yaw_torque: Range::new(-0.5, 0.5),
        f_m: Range::new(-7.0, 7.0),
        f_l: Range::new(-7.0, 7.0),
        f_e: Range::new(-7.0, 7.0),
    };

    /// The 3-D ranges of planar ones (planar flap range for both flaps, f_l like f_e) with the
    /// yaw-torque range `yaw_torque`.
    pub const fn from_planar(l: &crate::params::ActuatorLimits, yaw_torque: Range) -> Self {
        Self { thrust: l.thrust, flap: l.flap, yaw_torque, f_m: l.f_m, f_l: l.f_e, f_e: l.f_e }
    }

    /// The range of input `i` of `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
    pub const fn range(&self, i: usize) -> Range {
        match i {
            0 => self.thrust,
            1 | 2 => self.flap,
            3 => self.yaw_torque,
            4 => self.f_m,
            5 => self.f_l,
            _ => self.f_e,
        }
    }

    /// `u` clamped to the ranges, and which inputs were clamped.
    pub fn clamp(&self, u: &Input3) -> (Input3, [bool; 7]) {
        let a = u.to_array();
        let mut out = [0.0; 7];
        let mut sat = [false; 7];
        for i in 0..7 {
            let (v, s) = self.range(i).clamp(a[i]);
            out[i] = v;
            sat[i] = s;
        }
        (Input3::from_array(out), sat)
    }

    /// Every range with a non-finite or reversed bound, in field order.
    pub fn problems(&self, report: &mut impl FnMut(Problem)) {
        self.thrust.problems("thrust", report);
        self.flap.problems("flap", report);
        self.yaw_torque.problems("yaw_torque", report);
        self.f_m.problems("f_m", report);
        self.f_l.problems("f_l", report);
        self.f_e.problems("f_e", report);
    }
}

impl Default for ActuatorLimits3 {
    fn default() -> Self {
        Self::TABLE_I
    }
}

/// External point forces besides the inputs, inertial frame \[N\] (wind and gusts at the c.g., a
/// push at the end effector). The wall's force is not a load: the plant computes it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads3 {
    /// Force at the UAV c.g. \[N\] (no moment about the c.g.).
    pub uav: [f64; 3],
    /// Force at the end effector O_e \[N\].
    pub effector: [f64; 3],
}

impl Loads3 {
    /// No external force.
    pub const ZERO: Self = Self { uav: [0.0; 3], effector: [0.0; 3] };
    /// The 3-D loads of planar ones (planar `[x, y]` = 3-D `[x, z]`).
    pub const fn from_planar(l: &crate::planar::plant::Loads) -> Self {
        Self { uav: [l.uav[0], 0.0, l.uav[1]], effector: [l.effector[0], 0.0, l.effector[1]] }
    }
}

/// A wall as a plane (`[contact]` of a 3-D scenario): through `point` with unit normal `normal`
/// pointing into the free side. Penetration `delta = -n . (O_e - point)`, rate
/// `delta_dot = -n . (O_e_dot - velocity)`; the normal force magnitude is the planar law `L` of
/// (delta, delta_dot), applied at O_e as `f_c n`; friction acts on the tangential velocity.
/// The planar wall `x = x_bar` is `point = [x_bar, 0, 0]`, `normal = [-1, 0, 0]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane<L = ContactLaw> {
    /// A point of the surface \[m\] (where it is at the current instant for a moving plane).
    pub point: Vector3<f64>,
    /// Unit normal into the free side.
    pub normal: Vector3<f64>,
    /// Velocity of the surface [m/s] (a moving plane translates; 0 for a fixed one).
    pub velocity: Vector3<f64>,
    /// Normal-force law of (delta, delta_dot).
    pub law: L,
    /// Whether the wall only pushes.
    pub unilateral: bool,
    /// Friction: viscous and regularized Coulomb on the tangential velocity (the planar
    /// [`Friction`] applied along `v_t / |v_t|`).
    pub friction: Friction,
}

impl Plane {
    /// No wall at all.
    pub const NONE: Self = Self {
        point: Vector3::new(f64::INFINITY, 0.0, 0.0),
        normal: Vector3::new(-1.0, 0.0, 0.0),
        velocity: Vector3::new(0.0, 0.0, 0.0),
        law: ContactLaw::None,
        unilateral: true,
        friction: Friction::NONE,
    };
}

impl<L> Plane<L> {
    /// The same plane (surface, motion, unilaterality, friction) with the normal-force law `law`.
    #[inline]
    pub fn with_law<M>(self, law: M) -> Plane<M> {
        let (point, normal, velocity) = (self.point, self.normal, self.velocity);
        Plane { point, normal, velocity, law, unilateral: self.unilateral, friction: self.friction }
    }
}

impl<L: NormalForceLaw> Plane<L> {
    /// Whether there is a wall.
    #[inline]
    pub fn exists(&self) -> bool {
        self.law.exists()
    }
    /// Penetration `delta = -n . (p - point)` \[m\] and its rate `-n . (v - velocity)` \[m/s\] of
    /// a point at `p` moving at `v` (relative to the plane).
    #[inline]
    pub fn penetration_of(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> (f64, f64) {
        (-self.normal.dot(&(p - self.point)), -self.normal.dot(&(v - self.velocity)))
    }
    /// The planar wall of the same law at 0 and still: its rules (force, indicator, state) apply
    /// to the plane's `(delta, delta_dot)`.
    #[inline]
    pub fn scalar_wall(&self) -> crate::contact::Wall<L> {
        crate::contact::Wall {
            x: 0.0,
            velocity: 0.0,
            law: self.law,
            unilateral: self.unilateral,
            friction: self.friction,
        }
    }
    /// The friction force \[N\] on a point moving at `v` pressed with `f_c`: `F(f_c, |v_t|) v_t /
    /// |v_t|` with `v_t` the tangential part of `v - velocity` (0 at `|v_t| = 0`).
    #[inline]
    pub fn friction_at(&self, f_c: f64, v: &Vector3<f64>) -> Vector3<f64> {
        let rel = v - self.velocity;
        let vt = rel - self.normal * self.normal.dot(&rel);
        let speed = vt.norm();
        if speed == 0.0 {
            return Vector3::zeros();
        }
        vt * (self.friction.force(f_c, speed) / speed)
    }
    /// The planar wall `x = x_bar` (moving at `x_bar_dot`) with the same law as a plane.
    pub fn from_planar(w: &crate::contact::Wall<L>) -> Self
    where
        L: Copy,
    {
        Self {
            point: Vector3::new(w.x, 0.0, 0.0),
            normal: Vector3::new(-1.0, 0.0, 0.0),
            velocity: Vector3::new(w.velocity, 0.0, 0.0),
            law: w.law,
            unilateral: w.unilateral,
            friction: w.friction,
        }
    }
}
