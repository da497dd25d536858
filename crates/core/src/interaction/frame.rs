//! The contact frame the interaction laws are written over, once for every plant family.
//!
//! Each law of this module ([`super`]) is one generic function of a [`ContactCascade`]: the
//! family's paper cascade (arm law eqs. 7-9, position law eqs. 17-18, thrust vectoring eq. 16,
//! attitude eqs. 20-22) together with the wall the law acts on. A law reads and commands only
//! contact-frame quantities, and the cascade maps them to and from the family's joints:
//!
//! ```text
//! nu            the wall's inward unit normal (from the free side into the wall)  [-]
//! B = [nu, t1, t2]   an orthonormal contact basis: nu and two tangents of the wall
//! p_e, p_e_dot  the end effector's inertial position and velocity (nominal r, h)  [m, m/s]
//! v_n = nu . p_e_dot                   the effector's rate along the normal         [m/s]
//! f = [f_e, (f_l,) f_m]                the joint forces, body axes x_b, (y_b,) z_b [N]
//! F = R f                              the arm's inertial force on the effector     [N]
//! F_n = nu . (R f - m g e_up)          with the weight, along the normal (into the wall) [N]
//! c_e = nu . R e_1                     the d_e axis' cosine to the normal           [-]
//! ```
//!
//! `F_n` is everything that pushes the effector along the normal but the contact, so at rest in
//! contact the wall pushes back with `f_c = F_n` (on a vertical wall, the planar one, the weight
//! has no normal part and `F_n = nu . R f`; on an inclined wall leaving the weight out would
//! bias the force by `m g nu . e_up`, 0.17 N at 10 deg on the Table I effector). A normal force
//! `F_n` is put on the wall through the d_e joint alone (the joint that points at the wall), the
//! other joints keeping the paper's law:
//! `f_e = (F_n + m g nu.e_up - f_l nu.R e_2 - f_m nu.R e_3) / c_e` (needs `c_e > 0`: the d_e axis
//! within 90 deg of the normal). A Cartesian force `F` (impedance) goes through the arm's Jacobian transpose,
//! `f = R^T (F + m g e_up)`, with eq. (7)'s gravity compensation.
//!
//! ## The families
//! - **Planar** ([`PaperLaws`]): the contract's wall is vertical at `x = wall_x`, facing -x, so
//!   `nu = e_x`, `B = I`, `R = R(theta)`, `c_e = cos(theta)`, `F_n = C f_e - S f_m`,
//!   `f_e = (F_n + S f_m) / C` (the laws as they were, bit for bit).
//! - **3-D** (`spatial::control::Cascade3`): `nu = -n` of the scenario's `[contact] wall_normal`
//!   (any orientation), `R` the attitude, `e_up = e_z`, `f = [f_e, f_l, f_m]`.
//!
//! In the plane of a 3-D run (`n = -e_x`, motion in x-z, `d_l = 0`) every 3-D quantity above is
//! the planar one: `B^T v = [v_x, v_z, -v_y]` is exact (products with 0 and +-1), `nu.R e_1 =
//! cos(pitch) = C`, `nu.R e_3 = sin(pitch) = -S`, so the 3-D laws restrict to the planar laws.

use crate::control::{ControlOutput, Diagnostics, PaperLaws, Vectoring};
use crate::family::{ForceSetPoint, Measured, Planar, ReachSetPoint, Space};
use crate::planar::{idx, State};
use crate::reference::ReferenceSample;
use core::ops::{Add, Mul, Sub};
use nalgebra::{Vector2, Vector3};

/// A family's paper cascade seen from the contact frame: what the interaction laws need of a
/// plant family (module docs). Implemented by [`PaperLaws`] (planar) and by the 3-D cascade
/// `spatial::control::Cascade3` (the 3-D laws and the wall's frame).
pub trait ContactCascade: Copy + core::fmt::Debug + PartialEq {
    /// The family (what the law measures, follows and returns).
    type Family: Space<Measurement: Measured<Self::State>, Reference: ForceSetPoint + ReachSetPoint>;
    /// The plant state the law reads.
    type State;
    /// Joint forces `[f_e, (f_l,) f_m]` \[N\], body axes.
    type Arm: Copy + core::fmt::Debug;
    /// An inertial vector of the family's space (positions \[m\], velocities \[m/s\], forces \[N\]).
    type Cart: Copy
        + core::fmt::Debug
        + PartialEq
        + Add<Output = Self::Cart>
        + Sub<Output = Self::Cart>
        + Mul<f64, Output = Self::Cart>
        + From<Self::Coords>
        + Into<Self::Coords>;
    /// The same vector as a plain array (the laws' memories), `[f64; 2]` or `[f64; 3]`.
    type Coords: Copy + core::fmt::Debug + Default + PartialEq + AsRef<[f64]> + AsMut<[f64]>;

    // --- what is measured and followed
    /// The measured state. Default: [`Measured::state`].
    #[inline]
    fn state(m: &<Self::Family as Space>::Measurement) -> &Self::State {
        m.state()
    }
    /// The force sensor's reading of f_c \[N\] (NaN: none). Default: [`Measured::contact_force`].
    #[inline]
    fn contact_force(m: &<Self::Family as Space>::Measurement) -> f64 {
        m.contact_force()
    }
    /// The force set point f_c* \[N\]. Default: [`ForceSetPoint::force_set_point`].
    #[inline]
    fn force_set_point(r: &<Self::Family as Space>::Reference) -> f64 {
        r.force_set_point()
    }
    /// d_e* \[m\]. Default: the reference's [`ReachSetPoint::d_e`].
    fn d_e_set_point(&self, r: &<Self::Family as Space>::Reference) -> f64 {
        ReachSetPoint::d_e(r).value
    }
    /// `r` with `d_e* -= dx`, `d_e*' -= dv` (the admittance's shaped set point).
    fn shift_d_e(r: &mut <Self::Family as Space>::Reference, dx: f64, dv: f64) {
        let d_e = r.d_e_mut();
        d_e.value -= dx;
        d_e.d1 -= dv;
    }
    /// The UAV position error `p - p*` \[m\].
    fn position_error(x: &Self::State, r: &<Self::Family as Space>::Reference) -> Self::Coords;
    /// d_e \[m\] and its rate \[m/s\].
    fn d_e(&self, x: &Self::State) -> (f64, f64);

    // --- the paper's cascade
    /// The paper's arm law (eqs. 7-9), unclamped \[N\].
    fn paper_arm(&self, x: &Self::State, r: &<Self::Family as Space>::Reference) -> Self::Arm;
    /// `arm` with `f_e += df` \[N\].
    fn add_f_e(arm: Self::Arm, df: f64) -> Self::Arm;
    /// The paper's control vector v_c (eqs. 17-18) \[N\].
    fn control_vector(&self, x: &Self::State, r: &<Self::Family as Space>::Reference) -> Self::Cart;
    /// Eqs. (16), (20)-(22) for the commanded arm forces and control vector (modified vectoring).
    fn cascade(
        &self,
        x: &Self::State,
        arm: Self::Arm,
        v_c: Self::Cart,
        r: &<Self::Family as Space>::Reference,
    ) -> <Self::Family as Space>::Output;
    /// Prop. 1's bound on the paper's arm forces \[N\].
    fn arm_force_bound(&self, max_ref_accel: f64) -> f64;
    /// The nominal effector mass m \[kg\] and gravity g \[m/s^2\].
    fn effector_mass_and_gravity(&self) -> (f64, f64);

    // --- the contact frame
    /// `F_n = nu . (R f - m g e_up)` \[N\]: the arm's force on the effector and its weight along
    /// the normal (everything but the contact: at rest in contact `f_c = F_n`).
    fn normal_force(&self, x: &Self::State, arm: Self::Arm) -> f64;
    /// `arm` with `f_e` chosen so that `nu . (R f - m g e_up) = f_n` (module docs) \[N\].
    fn with_normal_force(&self, x: &Self::State, arm: Self::Arm, f_n: f64) -> Self::Arm;
    /// `v_n = nu . p_e_dot` \[m/s\] (nominal kinematics).
    fn normal_rate(&self, x: &Self::State) -> f64;
    /// `c_e = nu . R e_1`, the d_e axis' cosine to the normal.
    fn d_e_axis_normal(&self, x: &Self::State) -> f64;
    /// Effector position and velocity (nominal r, h) \[m, m/s\].
    fn effector(&self, x: &Self::State) -> [Self::Cart; 2];
    /// The effector's set point and its two time derivatives from the references (level body,
    /// the reference heading) \[m, m/s, m/s^2\].
    fn effector_set_point(&self, r: &<Self::Family as Space>::Reference) -> [Self::Cart; 3];
    /// `v` in the contact basis `B^T v` (normal first).
    fn frame_coords(&self, v: Self::Cart) -> Self::Coords;
    /// `B c`, the inverse of [`ContactCascade::frame_coords`].
    fn frame_vector(&self, c: Self::Coords) -> Self::Cart;
    /// `nu . v`.
    fn normal_part(&self, v: Self::Cart) -> f64;
    /// `a . b`.
    fn dot(a: Self::Cart, b: Self::Cart) -> f64;
    /// `R^T (F + m g e_up)`: the joint forces that put `F` on the effector \[N\].
    fn joint_forces(&self, x: &Self::State, force: Self::Cart) -> Self::Arm;
    /// `R f_applied - m g e_up`: the force the applied joint forces put on the effector \[N\].
    fn applied_force(&self, x: &Self::State, out: &<Self::Family as Space>::Output) -> Self::Cart;

    // --- the momentum observer (observer-force)
    /// `(p, beta, c_e)`: the d_e joint's momentum `p = m p_e_dot . t` (t = R e_1) \[N s\], the
    /// part of its rate the state gives, `beta = m p_e_dot . t_dot - m g t . e_up` \[N\], and the
    /// contact's weight `c_e` in `p_dot = f_e + beta - c_e f_c`.
    fn momentum(&self, x: &Self::State) -> (f64, f64, f64);
    /// The penetration `delta = nu . p_e - wall` and its rate \[m, m/s\] for a wall at
    /// `nu . p = wall` \[m\] (planar: `wall = wall_x`).
    fn penetration(&self, x: &Self::State, wall: f64) -> (f64, f64);

    // --- the output
    /// f_e was clamped.
    fn f_e_saturated(out: &<Self::Family as Space>::Output) -> bool;
    /// The thrust or a flap was clamped (the position loop cannot act).
    fn position_saturated(out: &<Self::Family as Space>::Output) -> bool;
    /// The applied f_e \[N\] (what the momentum observer integrates as its joint's force) at
    /// the sample's state `x`.
    fn applied_f_e(&self, x: &Self::State, out: &<Self::Family as Space>::Output) -> f64;
    /// The output's diagnostics.
    fn diagnostics(out: &mut <Self::Family as Space>::Output) -> &mut Diagnostics;
}

/// The contact-basis methods of a 3-D [`ContactCascade`] (`Cart = Vector3<f64>`, `Coords =
/// [f64; 3]`) whose wall is its field `wall: WallFrame`, written once for every 3-D family
/// (`spatial::control::Cascade3`, `multirotor::interaction::CascadeMr`).
macro_rules! wall_frame_methods {
    () => {
        fn frame_coords(&self, v: nalgebra::Vector3<f64>) -> [f64; 3] {
            self.wall.frame_coords(v)
        }
        fn frame_vector(&self, c: [f64; 3]) -> nalgebra::Vector3<f64> {
            self.wall.frame_vector(c)
        }
        fn normal_part(&self, v: nalgebra::Vector3<f64>) -> f64 {
            self.wall.nu.dot(&v)
        }
        fn dot(a: nalgebra::Vector3<f64>, b: nalgebra::Vector3<f64>) -> f64 {
            a.dot(&b)
        }
    };
}
pub(crate) use wall_frame_methods;

/// An orthonormal contact basis `[nu, t1, t2]` of a plane wall: `nu` the inward normal, `t1` the
/// wall's "up" (the inertial z axis projected on the wall; the wall's x-or-y tangent when the
/// wall is horizontal), `t2 = nu x t1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallFrame {
    /// Inward unit normal nu (from the free side into the wall).
    pub nu: Vector3<f64>,
    /// First tangent t1 (up the wall).
    pub t1: Vector3<f64>,
    /// Second tangent t2 = nu x t1.
    pub t2: Vector3<f64>,
    /// The wall's offset along nu, `nu . point` \[m\] (NaN: unknown).
    pub offset: f64,
}

impl WallFrame {
    /// The frame of the wall with free-side normal `n` (need not be unit; a zero or non-finite
    /// normal gives the planar default `n = -e_x`) through `point` \[m\].
    pub fn new(n: Vector3<f64>, point: Vector3<f64>) -> Self {
        let len = n.norm();
        let nu = if len > 0.0 && len.is_finite() { -n / len } else { Vector3::x() };
        let up = Vector3::z();
        let t = up - nu * nu.dot(&up);
        let t1 = if t.norm() > 1e-9 {
            t / t.norm()
        } else {
            let x = Vector3::x() - nu * nu.dot(&Vector3::x());
            if x.norm() > 1e-9 {
                x / x.norm()
            } else {
                Vector3::y()
            }
        };
        WallFrame { nu, t1, t2: nu.cross(&t1), offset: nu.dot(&point) }
    }

    /// `B^T v`.
    #[inline]
    pub fn frame_coords(&self, v: Vector3<f64>) -> [f64; 3] {
        [self.nu.dot(&v), self.t1.dot(&v), self.t2.dot(&v)]
    }

    /// `B c`.
    #[inline]
    pub fn frame_vector(&self, c: [f64; 3]) -> Vector3<f64> {
        self.nu * c[0] + self.t1 * c[1] + self.t2 * c[2]
    }
}

/// The effector's set point from the references (`theta* = 0`): position, velocity and
/// acceleration of `p_e* = [x* + r + d_e*, y* + d_m* - h]`.
#[inline]
pub fn effector_set_point(r: &ReferenceSample, arm_r: f64, arm_h: f64) -> [Vector2<f64>; 3] {
    [
        Vector2::new(r.x.value + arm_r + r.d_e.value, r.y.value + r.d_m.value - arm_h),
        Vector2::new(r.x.d1 + r.d_e.d1, r.y.d1 + r.d_m.d1),
        Vector2::new(r.x.d2 + r.d_e.d2, r.y.d2 + r.d_m.d2),
    ]
}

/// The effector's inertial position `p_e` and velocity `J_e(q) q_dot` at the state `x`.
#[inline]
pub fn effector_state(x: &State, arm_r: f64, arm_h: f64) -> [Vector2<f64>; 2] {
    let q = x.fixed_rows::<5>(0).into_owned();
    let qd = x.fixed_rows::<5>(idx::RATE).into_owned();
    let p = crate::planar::kinematics::p_e(&q, arm_r, arm_h);
    let f = crate::planar::kinematics::Frame::new(&q, arm_r, arm_h);
    let v = crate::planar::kinematics::point_jacobian(&f, f.b, true) * qd;
    [p, v]
}

/// The joint forces `[f_e, f_m] = R(theta)^T (F + [0, m g])` that put the Cartesian force `F` on
/// an effector of mass `m` and compensate its weight.
#[inline]
pub fn joint_forces(theta: f64, force: Vector2<f64>, mass: f64, gravity: f64) -> Vector2<f64> {
    let (s, c) = libm::sincos(theta);
    let g = force + Vector2::new(0.0, mass * gravity);
    Vector2::new(c * g.x + s * g.y, -s * g.x + c * g.y)
}

/// The end effector's inertial velocity `[x_e_dot, y_e_dot]` (eq. 2) with the nominal r, h.
pub(crate) fn effector_velocity(paper: &PaperLaws, x: &State) -> Vector2<f64> {
    let q = x.fixed_rows::<5>(0).into_owned();
    let qd = x.fixed_rows::<5>(5).into_owned();
    let (_, xe_dot, ye_dot) =
        crate::planar::kinematics::effector_x_and_velocity(&q, &qd, paper.attitude.r, paper.attitude.h);
    Vector2::new(xe_dot, ye_dot)
}

/// The planar family: the contract's wall `x = wall_x`, `nu = e_x`, the contact basis the
/// inertial axes. Every method is the expression the planar laws used before they were generic
/// (the same calls, hence the same bits).
impl ContactCascade for PaperLaws {
    type Family = Planar;
    type State = State;
    type Arm = Vector2<f64>;
    type Cart = Vector2<f64>;
    type Coords = [f64; 2];

    fn position_error(x: &State, r: &ReferenceSample) -> [f64; 2] {
        [x[idx::X] - r.x.value, x[idx::Y] - r.y.value]
    }
    fn d_e(&self, x: &State) -> (f64, f64) {
        (x[idx::D_E], x[idx::RATE + idx::D_E])
    }

    fn paper_arm(&self, x: &State, r: &ReferenceSample) -> Vector2<f64> {
        self.arm.forces(x, r)
    }
    fn add_f_e(mut arm: Vector2<f64>, df: f64) -> Vector2<f64> {
        arm.x += df;
        arm
    }
    fn control_vector(&self, x: &State, r: &ReferenceSample) -> Vector2<f64> {
        self.position.control_vector(x, r)
    }
    fn cascade(&self, x: &State, arm: Vector2<f64>, v_c: Vector2<f64>, _r: &ReferenceSample) -> ControlOutput {
        PaperLaws::cascade(self, x, arm, v_c, Vectoring::Modified)
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> f64 {
        self.arm.force_bound(max_ref_accel)
    }
    fn effector_mass_and_gravity(&self) -> (f64, f64) {
        (self.arm.mass, self.arm.gravity)
    }

    fn normal_force(&self, x: &State, arm: Vector2<f64>) -> f64 {
        let (s, c) = libm::sincos(x[idx::THETA]);
        c * arm.x - s * arm.y
    }
    fn with_normal_force(&self, x: &State, arm: Vector2<f64>, f_n: f64) -> Vector2<f64> {
        let (s, c) = libm::sincos(x[idx::THETA]);
        Vector2::new((f_n + s * arm.y) / c, arm.y)
    }
    fn normal_rate(&self, x: &State) -> f64 {
        effector_velocity(self, x).x
    }
    fn d_e_axis_normal(&self, x: &State) -> f64 {
        libm::sincos(x[idx::THETA]).1
    }
    fn effector(&self, x: &State) -> [Vector2<f64>; 2] {
        effector_state(x, self.attitude.r, self.attitude.h)
    }
    fn effector_set_point(&self, r: &ReferenceSample) -> [Vector2<f64>; 3] {
        effector_set_point(r, self.attitude.r, self.attitude.h)
    }
    fn frame_coords(&self, v: Vector2<f64>) -> [f64; 2] {
        v.into()
    }
    fn frame_vector(&self, c: [f64; 2]) -> Vector2<f64> {
        c.into()
    }
    fn normal_part(&self, v: Vector2<f64>) -> f64 {
        v.x
    }
    fn dot(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
        a.dot(&b)
    }
    fn joint_forces(&self, x: &State, force: Vector2<f64>) -> Vector2<f64> {
        joint_forces(x[idx::THETA], force, self.arm.mass, self.arm.gravity)
    }
    fn applied_force(&self, x: &State, out: &ControlOutput) -> Vector2<f64> {
        let applied = crate::math::rot(x[idx::THETA]) * Vector2::new(out.input.f_e, out.input.f_m);
        applied - Vector2::new(0.0, self.arm.mass * self.arm.gravity)
    }

    fn momentum(&self, x: &State) -> (f64, f64, f64) {
        let m = self.arm.mass;
        let v = effector_velocity(self, x);
        let (s, c) = libm::sincos(x[idx::THETA]);
        let along = c * v.x + s * v.y;
        let across = -s * v.x + c * v.y;
        (m * along, m * x[idx::RATE + idx::THETA] * across - m * self.arm.gravity * s, libm::cos(x[idx::THETA]))
    }
    fn penetration(&self, x: &State, wall: f64) -> (f64, f64) {
        let q = x.fixed_rows::<5>(0).into_owned();
        let qd = x.fixed_rows::<5>(5).into_owned();
        let (xe, _, xe_dot) = crate::planar::kinematics::effector_x_and_rate(&q, &qd, self.attitude.r, self.attitude.h);
        (xe - wall, xe_dot)
    }

    fn f_e_saturated(out: &ControlOutput) -> bool {
        out.saturated[3]
    }
    fn position_saturated(out: &ControlOutput) -> bool {
        out.saturated[0] || out.saturated[1]
    }
    fn applied_f_e(&self, _x: &State, out: &ControlOutput) -> f64 {
        out.input.f_e
    }
    fn diagnostics(out: &mut ControlOutput) -> &mut Diagnostics {
        &mut out.diagnostics
    }
}
