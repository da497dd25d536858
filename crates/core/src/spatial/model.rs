//! The full 3-D model (`scenario-contract-3d.md`, "Full model"): the plant `full-3d`.
//!
//! [`Plant3`] is a pure function of (state, input, loads, parameters, contact mode) returning the
//! state derivative, like the planar [`crate::planar::plant::Plant`]: no integrator, no clock, no I/O. A
//! moving wall is handed to it at the current instant ([`Plant3::with_plane_at`]).
//!
//! ## The system
//! Three point masses and the rigid inertias that rotate with the body:
//! - the UAV, mass `M` at `p` (inertial position of the c.g.),
//! - the link, mass `m_m` at `O_m = p + R a_1`, `a_1 = [r, 0, a]`,
//! - the end effector, mass `m_e` at `O_e = p + R a_2`, `a_2 = [b, l, a]`,
//!
//! with `a = d_m - h`, `b = r + d_e`, `l = d_l` \[m\] (body-frame offsets, functions of the joints
//! `d = [d_m, d_l, d_e]` only) and `J = J_uav + J_m + J_e` (body diag, \[kg m^2\]). `R` maps body
//! to inertial; it is read from the *normalized* stored quaternion ([`Plant3::rotation`]), so an
//! integrator's drift of `|q|` never enters the physics.
//!
//! ## Generalized speeds and the kinematics
//! `nu = [v, omega, d_dot]` (9): `v = p_dot` (inertial), `omega` the body rates
//! (`omega^ = R^T R_dot`), `d_dot` the joint rates. With `a_i_dot = S_i d_dot`,
//! `S_1 = [e_z, 0, 0]`, `S_2 = [e_z, e_y, e_x]` (columns d_m, d_l, d_e):
//! ```text
//! v_i = v + R (omega x a_i + S_i d_dot)
//! a_i'' := R^T x_i_ddot = R^T v_dot + omega_dot x a_i + S_i d_ddot + c_i,
//! c_i = omega x (omega x a_i) + 2 omega x (S_i d_dot)        (velocity products, body frame)
//! ```
//! The partial velocities (Kane) of point i are `dv_i/dv = I`, `dv_i/domega = -R a_i^`,
//! `dv_i/dd_dot = R S_i`; that of the rigid inertias' angular velocity is `I` for omega and 0
//! otherwise.
//!
//! ## Kane's equations
//! `sum_i (dv_i/dnu)^T (F_i - m_i x_i_ddot) + (domega/dnu)^T (tau - J omega_dot - omega x J omega) = 0`.
//! With the translational unknown in body components, `alpha = R^T v_dot`, the mass matrix is
//! constant in the attitude and depends on the joints only:
//! ```text
//! [ M_t I   -s^    P ] [alpha    ]   [ r_t     ]
//! [ s^      I_p    K ] [omega_dot] = [ r_omega ]
//! [ P^T     K^T    D ] [d_ddot   ]   [ r_d     ]
//! ```
//! - `m_a = m_m + m_e`, `M_t = M + m_a`;
//! - first moment `s = m_m a_1 + m_e a_2 = [m_m r + m_e b, m_e l, m_a a]`;
//! - `P = sum_i m_i S_i`: columns `m_a e_z`, `m_e e_y`, `m_e e_x`;
//! - inertia about p, `I_p = J + sum_i m_i (|a_i|^2 I - a_i a_i^T)`;
//! - `K = sum_i m_i a_i^ S_i`: columns `s x e_z = [s_y, -s_x, 0]`, `m_e a_2 x e_y = m_e [-a, 0, b]`,
//!   `m_e a_2 x e_x = m_e [0, a, -l]`;
//! - `D = sum_i m_i S_i^T S_i = diag(m_a, m_e, m_e)`.
//!
//! The right-hand sides (everything in body components; `g_b = R^T [0, 0, -g]`,
//! `F_e^b = R^T F_e` the total force at O_e, `F_p^b = R^T F_p` the total force at p):
//! ```text
//! r_t     = [F_x, F_y, T] + M_t g_b + F_p^b + F_e^b - sum_i m_i c_i
//! r_omega = [c F_y, -c F_x, tau_z] - D_rpy * omega + s x g_b + a_2 x F_e^b
//!           - omega x J omega - sum_i m_i a_i x c_i
//! r_d     = [f_m, f_l, f_e] - D_j * d_dot + [m_a g_bz, m_e g_by, m_e g_bx] + [F_ez, F_ey, F_ex]^b
//!           - [m_m c_1z + m_e c_2z, m_e c_2y, m_e c_2x]
//! ```
//! where `F_p = loads.uav - D_xyz * v` (wind and the inertial damping force at p) and
//! `F_e = f_c n + f_t + loads.effector` (the wall's normal force, its friction and a push at the
//! end effector). The thrust `T` acts along z_b at p (no moment about p); the flaps `F_x`, `F_y`
//! along x_b, y_b at `[0, 0, -c]`, moment `[0, 0, -c] x [F_x, F_y, 0] = [c F_y, -c F_x, 0]`; the
//! yaw torque `tau_z` about z_b. The joint forces act between the links (action and reaction),
//! so they appear in their own rows only: internal forces cancel in the rows of `v` and `omega`
//! (what the momentum tests check).
//!
//! In the inertial speeds `nu` the mass matrix is `B M_b B^T`, `B = diag(R, I, I)`
//! ([`Plant3::mass_matrix`]); its quadratic form is the kinetic energy (tested).
//!
//! ## The structured solve
//! The `(alpha, d_ddot)` block `Q = [[M_t I, P], [P^T, D]]` is constant and splits into three
//! 2x2 pairs, `(alpha_x, d_e)` and `(alpha_y, d_l)`: `[[M_t, m_e], [m_e, m_e]]`, `(alpha_z, d_m)`:
//! `[[M_t, m_a], [m_a, m_a]]`, with the exact inverse of `[[M_t, m], [m, m]]` =
//! `[[A, -A], [-A, 1/m + A]]`, `A = 1 / (M_t - m)` (pivots `M + m_m`, `m_e`, `M`, `m_a`, all > 0
//! for a valid scenario). Write the omega columns of the other rows as `G = [-s^; K^T]` (6x3, rows
//! alpha_x, alpha_y, alpha_z, d_m, d_l, d_e):
//! ```text
//! G = [ 0, s_z, -s_y ;  -s_z, 0, s_x ;  s_y, -s_x, 0 ;  s_y, -s_x, 0 ;  -m_e a, 0, m_e b ;  0, m_e a, -m_e l ]
//! ```
//! and `W = Q^-1 G` in closed form (`A_e = 1 / (M + m_m)`):
//! ```text
//! W_alpha_x = [0, m_m A_e a, 0]           W_d_e = [0, M A_e a, -l]
//! W_alpha_y = [-m_m A_e a, 0, m_m A_e r]  W_d_l = [-M A_e a, 0, b - m_m A_e r]
//! W_alpha_z = 0                            W_d_m = [s_y, -s_x, 0] / m_a
//! ```
//! Eliminating `(alpha, d_ddot)` leaves the 3x3 Schur complement of the attitude,
//! `S = I_p - G^T W`. Multiplied out (with `mu = M m_m / (M + m_m)`, the reduced mass of the UAV
//! and the link, and `nu = m_m m_e / m_a`, that of the link and the effector):
//! ```text
//!     [ J_x + mu a^2 + nu l^2    -nu l d_e                 -mu r a      ]
//! S = [ -nu l d_e                J_y + mu a^2 + nu d_e^2   0            ]
//!     [ -mu r a                  0                         J_z + mu r^2 ]
//! ```
//! the inertia that omega feels when the body may translate and the joints slide freely: the
//! relative offset `[r, 0, a]` of O_m from p counts only where the link is rigid (x_b, y_b: d_m
//! slides along z_b), the offset `[d_e, l, 0]` of O_e from O_m only along z_b (d_l, d_e slide in
//! x_b, y_b). Its `S_yy` is the planar Schur complement `I_theta + m_m M a^2 / (M + m_m) + m_m m_e
//! d_e^2 / m_a` of [`crate::planar::full_model::accelerations`]. Then
//! ```text
//! z = Q^-1 [r_t; r_d],   omega_dot = S^-1 (r_omega - G^T z),   [alpha; d_ddot] = z - W omega_dot,
//! v_dot = R alpha.
//! ```
//! `S` depends on the joints only (not on the attitude or any rate): its inverse (adjugate over
//! the determinant: one division) is computed off the chain from the rates to the right-hand
//! side. The four pivots' reciprocals depend on the parameters only. This is [`accelerations`];
//! [`accelerations_cholesky`] assembles the 9x9 matrix from the Kane sums (`sum_i m_i J_i^T J_i`,
//! `J_i = [I, -a_i^, S_i]` in body components) and solves it by Cholesky: the test oracle and the
//! benchmark's comparison (agreement to 4e-15 relative over random states, tested).
//!
//! The `accelerations3` group of `crates/sim/benches/plant3d.rs` measures both on one core of
//! the shared 2-core Xeon (thread CPU time): about 60 ns for the structured solve against about
//! 500 ns for the 9x9 Cholesky, so the plant uses the structured one. (A first version that
//! formed `G^T W` as five dense outer products and solved S as a full 3x3 took about 80 ns;
//! writing out the zeros, as above, took the whole derivative from about 68 to 50 ns free and
//! from 100 to 56 ns in contact.) Outside the structured solve's assumptions (`M > 0`,
//! `m_e > 0`, `m_m >= 0`) the plant falls back to the Cholesky form, which returns NaN when the
//! mass matrix is singular.
//!
//! ## The plane inside
//! For a state in the inertial x-z plane ([`super::from_planar`]), an in-plane input and loads
//! and a wall whose normal is in the plane, every out-of-plane term is an exact zero (R has exact
//! zeros off the x-z block, `l = 0`, `s_y = 0`, `omega = [0, omega_y, 0]`), so the out-of-plane
//! accelerations are exactly 0 and the in-plane ones are the planar full model's (planar
//! `theta_ddot = -omega_y_dot`) to round-off: both are tested.
//!
//! ## The wall
//! [`super::Plane`]: penetration `delta = -n . (O_e - point)`, rate `delta_dot = -n . (O_e_dot -
//! velocity)` (relative to the plane), the planar law of `(delta, delta_dot)` for the normal force
//! `f_c n` at O_e, with the planar [`Wall`]'s rules (unilateral, adhesive, indicator) applied to
//! the scalar pair: [`Plant3::indicator`] is exactly the planar indicator of the same
//! `(delta, delta_dot)`. Friction acts on the tangential part `v_t` of the effector's velocity
//! relative to the plane (Galilean invariant; for the planar wall, which moves along its normal,
//! this is the contract's tangential part of `O_e_dot`):
//! `f_t = F(f_c, |v_t|) v_t / |v_t|` with `F` the planar [`crate::contact::Friction::force`],
//! i.e. `-(mu_v v_t + mu f_c tanh(|v_t| / v_s) v_t / |v_t|)`, zero at `|v_t| = 0`.
//!
//! ## The contact guard (for the runner)
//! [`Plant3::guard`]`(x, in_contact)` is positive while `in_contact` is the right mode, exactly
//! as the planar [`crate::planar::plant::Plant::guard`]: `+phi` in contact, `-phi` out of it, with
//! `phi` = [`Plant3::indicator`] (continuous in the state; 1 without a wall). For a moving plane
//! the runner evaluates it on `plant.with_plane_at(point(t), velocity(t))`.
//!
//! ## Energy and momentum
//! [`Plant3::energy`] is `T + U` (kinetic energy of the points and the rigid inertias, gravity
//! potential); it does not include the wall. [`Plant3::wall_energy`] is the elastic energy of the
//! law's spring part in the given mode (`k delta^2 / 2` for Kelvin-Voigt, `k |delta|^(n+1) / (n+1)`
//! for Hunt-Crossley), which makes `energy + wall_energy` conserved for an undamped (`b = 0`) wall
//! without friction. [`Plant3::momentum`] is the linear momentum and the angular momentum about
//! the inertial origin, `sum_i m_i x_i x v_i + R J omega`.
//!
//! ## The quaternion
//! `q_dot = 1/2 q (x) [0, omega]` ([`super::rotation::quat_derivative`]) of the stored quaternion:
//! it keeps `|q|` constant in exact arithmetic, and RK4 drifts by round-off and truncation only
//! (the 10 s tumbling test measures it). The plant reads R from the normalized quaternion, so the
//! runner need not renormalize (it may, at any time: nothing changes but the stored norm).

use super::rotation::quat_rate;
use super::{Input3, Loads3, Params3, Plane, State3};
use crate::contact::{friction_of, ContactLaw, ContactState, NormalForceLaw, Wall};
use crate::lanes::{Real, RealMask};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector4};

/// Generalized speeds `nu = [p_dot (inertial), omega (body), d_dot]` (or their rates, or
/// generalized forces in their rows).
pub type Speeds3 = SVector<f64, 9>;
/// A 9x9 matrix over the generalized speeds.
pub type Matrix9 = SMatrix<f64, 9, 9>;

/// The 3-D plant: parameters and wall, constant during a run (a moving wall is set per instant
/// with [`Plant3::with_plane_at`]). `L` is the wall's normal force law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant3<L = ContactLaw> {
    /// Mechanical parameters.
    pub params: Params3,
    /// The wall as a plane.
    pub wall: Plane<L>,
}

/// The accelerations of one evaluation: `v_dot` (inertial) [m/s^2], `omega_dot` (body)
/// [rad/s^2], `d_ddot` [m/s^2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accelerations3 {
    /// p_ddot, inertial [m/s^2].
    pub v_dot: Vector3<f64>,
    /// omega_dot, body [rad/s^2].
    pub omega_dot: Vector3<f64>,
    /// `[d_m_ddot, d_l_ddot, d_e_ddot]` [m/s^2].
    pub d_ddot: Vector3<f64>,
}

impl Accelerations3 {
    /// As `[v_dot, omega_dot, d_ddot]`.
    pub fn to_speeds(&self) -> Speeds3 {
        let mut s = Speeds3::zeros();
        s.fixed_rows_mut::<3>(0).copy_from(&self.v_dot);
        s.fixed_rows_mut::<3>(3).copy_from(&self.omega_dot);
        s.fixed_rows_mut::<3>(6).copy_from(&self.d_ddot);
        s
    }
}

/// The rotation matrix of the stored quaternion `[w, x, y, z]`, normalized on the way (`2 / |q|^2`
/// scaling: the exact rotation of `q / |q|`, no square root).
#[inline]
pub fn rotation_of(q: &Vector4<f64>) -> Matrix3<f64> {
    mat3(&rotation_rows([q[0], q[1], q[2], q[3]]))
}

/// [`rotation_of`] over a scalar `V`, as rows (`R[i][j]`).
#[inline(always)]
pub(crate) fn rotation_rows<V: Real>(q: [V; 4]) -> [[V; 3]; 3] {
    let [w, x, y, z] = q;
    let one = V::splat(1.0);
    let s = V::splat(2.0) / (w * w + x * x + y * y + z * z);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    [
        [one - s * (yy + zz), s * (xy - wz), s * (xz + wy)],
        [s * (xy + wz), one - s * (xx + zz), s * (yz - wx)],
        [s * (xz - wy), s * (yz + wx), one - s * (xx + yy)],
    ]
}

// 3-vectors and 3x3 matrices over a scalar `V` as arrays, each operation in nalgebra's order of
// the same operation on `f64` (`dot` and a matrix-vector product sum left to right, `cross` as
// nalgebra writes it), so the scalar path's numbers are those of the nalgebra form it replaced.
pub(crate) type V3<V> = [V; 3];

#[inline(always)]
pub(crate) fn add3<V: Real>(a: V3<V>, b: V3<V>) -> V3<V> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
fn sub3<V: Real>(a: V3<V>, b: V3<V>) -> V3<V> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
pub(crate) fn scale3<V: Real>(a: V3<V>, k: V) -> V3<V> {
    [a[0] * k, a[1] * k, a[2] * k]
}
#[inline(always)]
fn dot3<V: Real>(a: V3<V>, b: V3<V>) -> V {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross3<V: Real>(a: V3<V>, b: V3<V>) -> V3<V> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
/// `R a`.
#[inline(always)]
fn mul3<V: Real>(r: &[V3<V>; 3], a: V3<V>) -> V3<V> {
    [dot3(r[0], a), dot3(r[1], a), dot3(r[2], a)]
}
/// `R^T a`.
#[inline(always)]
fn mul3t<V: Real>(r: &[V3<V>; 3], a: V3<V>) -> V3<V> {
    let col = |j: usize| [r[0][j], r[1][j], r[2][j]];
    [dot3(col(0), a), dot3(col(1), a), dot3(col(2), a)]
}

#[inline(always)]
fn vec3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}
#[inline(always)]
fn arr3(a: &Vector3<f64>) -> [f64; 3] {
    [a[0], a[1], a[2]]
}
#[inline(always)]
fn mat3(r: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2])
}

/// Everything configuration- and rate-dependent of one evaluation (the kinematics), computed
/// once and shared by the contact and the dynamics, over a scalar `V`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Kin<V = f64> {
    /// R, rows.
    r: [V3<V>; 3],
    p: V3<V>,
    v: V3<V>,
    omega: V3<V>,
    d_dot: V3<V>,
    /// a = d_m - h
    a: V,
    /// b = r + d_e
    b: V,
    /// l = d_l
    l: V,
    /// d_e
    de: V,
    /// the arm offset r
    r_arm: V,
}

impl Kin {
    #[inline(always)]
    fn new(x: &State3, p: &Params3) -> Self {
        Kin::of(&x.data.0[0], p.h, p.r)
    }
    /// `a_1` as a vector.
    #[inline(always)]
    fn a1v(&self) -> Vector3<f64> {
        vec3(self.a1())
    }
    /// `a_2` as a vector.
    #[inline(always)]
    fn a2v(&self) -> Vector3<f64> {
        vec3(self.a2())
    }
    /// [`Kin::point`] as vectors.
    #[inline(always)]
    fn point_v(&self, a: V3<f64>, a_dot: V3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (x, v) = self.point(a, a_dot);
        (vec3(x), vec3(v))
    }
}

impl<V: Real> Kin<V> {
    /// The kinematics of state `x` with the arm offsets `h`, `r` \[m\].
    #[inline(always)]
    pub(crate) fn of(x: &[V; 19], h: V, r: V) -> Self {
        use super::idx3;
        let at = |i: usize| [x[i], x[i + 1], x[i + 2]];
        let q = idx3::QUAT;
        Self {
            r: rotation_rows([x[q], x[q + 1], x[q + 2], x[q + 3]]),
            p: at(idx3::P),
            v: at(idx3::V),
            omega: at(idx3::OMEGA),
            d_dot: at(idx3::JOINT_RATES),
            a: x[idx3::D_M] - h,
            b: r + x[idx3::D_E],
            l: x[idx3::D_L],
            de: x[idx3::D_E],
            r_arm: r,
        }
    }
    /// `a_1 = [r, 0, a]` (O_m in the body frame, from p).
    #[inline(always)]
    fn a1(&self) -> V3<V> {
        [self.r_arm, V::splat(0.0), self.a]
    }
    /// `a_2 = [b, l, a]` (O_e in the body frame, from p).
    #[inline(always)]
    pub(crate) fn a2(&self) -> V3<V> {
        [self.b, self.l, self.a]
    }
    /// `a_1_dot = [0, 0, d_m_dot]`.
    #[inline(always)]
    fn a1_dot(&self) -> V3<V> {
        [V::splat(0.0), V::splat(0.0), self.d_dot[0]]
    }
    /// `a_2_dot = [d_e_dot, d_l_dot, d_m_dot]`.
    #[inline(always)]
    pub(crate) fn a2_dot(&self) -> V3<V> {
        [self.d_dot[2], self.d_dot[1], self.d_dot[0]]
    }
    /// Position and velocity of the point at body offset `a` moving at `a_dot` (inertial).
    #[inline(always)]
    pub(crate) fn point(&self, a: V3<V>, a_dot: V3<V>) -> (V3<V>, V3<V>) {
        (add3(self.p, mul3(&self.r, a)), add3(self.v, mul3(&self.r, add3(cross3(self.omega, a), a_dot))))
    }
}

/// The total rigid inertia `J = J_uav + J_m + J_e` (body diagonal) [kg m^2].
#[inline]
pub fn rigid_inertia(p: &Params3) -> Vector3<f64> {
    let (u, m, e) = (p.uav_inertia, p.link_inertia, p.effector_inertia);
    Vector3::new(u[0] + m[0] + e[0], u[1] + m[1] + e[1], u[2] + m[2] + e[2])
}

/// The parameters the structured solve reads, over a scalar `V` (`f64`, or one plant a lane):
/// [`Params3`]' masses, offsets, gravity and damping, the total rigid inertia and the solve's
/// parameter-only reciprocals (module doc, "The structured solve").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consts3<V = f64> {
    /// r \[m\].
    pub r: V,
    /// h \[m\].
    pub h: V,
    /// The flaps' lever c \[m\].
    pub c: V,
    /// M \[kg\].
    pub uav_mass: V,
    /// m_m \[kg\].
    pub link_mass: V,
    /// m_e \[kg\].
    pub effector_mass: V,
    /// g [m/s^2].
    pub gravity: V,
    /// J = J_uav + J_m + J_e (body diagonal) [kg m^2].
    pub jr: V3<V>,
    /// [`Params3::damping`].
    pub damping: [V; 9],
    /// A_e = 1 / (M + m_m) [1/kg].
    pub inv_e: V,
    /// 1 / M [1/kg].
    pub inv_m: V,
    /// 1 / m_e [1/kg].
    pub inv_me: V,
    /// 1 / m_a [1/kg].
    pub inv_ma: V,
    /// mu = M m_m / (M + m_m) \[kg\].
    pub mu: V,
    /// nu = m_m m_e / m_a \[kg\].
    pub nu: V,
}

impl Consts3 {
    /// The constants of `p` (the reciprocals meaningful where the structured solve applies).
    #[inline(always)]
    pub fn of(p: &Params3) -> Self {
        let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
        let ma = mm + me;
        // parameter-only reciprocals (independent divisions, off the chain from the rates)
        let inv_e = 1.0 / (big_m + mm); // A_e
        let inv_m = 1.0 / big_m;
        let inv_me = 1.0 / me;
        let inv_ma = 1.0 / ma;
        Self {
            r: p.r,
            h: p.h,
            c: p.c,
            uav_mass: big_m,
            link_mass: mm,
            effector_mass: me,
            gravity: p.gravity,
            jr: arr3(&rigid_inertia(p)),
            damping: p.damping,
            inv_e,
            inv_m,
            inv_me,
            inv_ma,
            mu: mm * big_m * inv_e,
            nu: mm * me * inv_ma,
        }
    }
}

/// Inertial forces at the two load points of one evaluation \[N\].
#[derive(Clone, Copy, Debug)]
struct PointForces<V = f64> {
    /// Total force at O_e (wall, friction, push).
    effector: V3<V>,
    /// Total force at p (wind, inertial damping force).
    uav: V3<V>,
}

/// The body-frame right-hand sides `[r_t, r_omega, r_d]` of the module doc; `u` is
/// [`Input3::to_array`]'s `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
#[inline(always)]
fn rhs_body<V: Real>(k: &Kin<V>, u: &[V; 7], f: &PointForces<V>, p: &Consts3<V>) -> [V3<V>; 3] {
    let [thrust, flap_x, flap_y, yaw_torque, f_m, f_l, f_e] = *u;
    let (mm, me) = (p.link_mass, p.effector_mass);
    let ma = mm + me;
    let mt = p.uav_mass + ma;
    let (a1, a2) = (k.a1(), k.a2());
    let (a1d, a2d) = (k.a1_dot(), k.a2_dot());
    let w = k.omega;
    // body components: R^T F; g_b = R^T [0, 0, -g] = -g (third row of R)
    let fe = mul3t(&k.r, f.effector);
    let fp = mul3t(&k.r, f.uav);
    let g = p.gravity;
    let gb = [-g * k.r[2][0], -g * k.r[2][1], -g * k.r[2][2]];
    // velocity products c_i = omega x (omega x a_i) + 2 omega x a_i_dot
    let two = V::splat(2.0);
    let c1 = add3(cross3(w, cross3(w, a1)), scale3(cross3(w, a1d), two));
    let c2 = add3(cross3(w, cross3(w, a2)), scale3(cross3(w, a2d), two));
    let s = [mm * p.r + me * k.b, me * k.l, ma * k.a];
    let jw = [p.jr[0] * w[0], p.jr[1] * w[1], p.jr[2] * w[2]];
    let dmp = &p.damping;
    let m_c = add3(scale3(c1, mm), scale3(c2, me));
    let r_t = sub3(add3(add3(add3([flap_x, flap_y, thrust], scale3(gb, mt)), fp), fe), m_c);
    let own = [p.c * flap_y - dmp[3] * w[0], -p.c * flap_x - dmp[4] * w[1], yaw_torque - dmp[5] * w[2]];
    let m_ac = add3(scale3(cross3(a1, c1), mm), scale3(cross3(a2, c2), me));
    let r_w = sub3(sub3(add3(add3(own, cross3(s, gb)), cross3(a2, fe)), cross3(w, jw)), m_ac);
    let dd = k.d_dot;
    let r_d = [
        f_m - dmp[6] * dd[0] + ma * gb[2] + fe[2] - (mm * c1[2] + me * c2[2]),
        f_l - dmp[7] * dd[1] + me * gb[1] + fe[1] - me * c2[1],
        f_e - dmp[8] * dd[2] + me * gb[0] + fe[0] - me * c2[0],
    ];
    [r_t, r_w, r_d]
}

/// Whether the structured solve applies: `M > 0`, `m_e > 0`, `m_m >= 0`, all finite.
#[inline(always)]
fn structured_applies(p: &Params3) -> bool {
    let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
    big_m > 0.0 && me > 0.0 && mm >= 0.0 && big_m.is_finite() && mm.is_finite() && me.is_finite()
}

/// Solve `M_b [alpha, omega_dot, d_ddot] = [r_t, r_omega, r_d]` by the structured elimination
/// of the module doc, written out with its zeros (`S_yz = 0`, the sparse rows of G and W).
/// Returns `(alpha, omega_dot, d_ddot)`.
#[inline(always)]
fn structured_solve<V: Real>(k: &Kin<V>, rhs: &[V3<V>; 3], p: &Consts3<V>) -> (V3<V>, V3<V>, V3<V>) {
    let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
    let (inv_e, inv_m, inv_me, inv_ma, mu, nu) = (p.inv_e, p.inv_m, p.inv_me, p.inv_ma, p.mu, p.nu);
    let ma = mm + me;
    let (a, b, l, de, r) = (k.a, k.b, k.l, k.de, p.r);
    let (sx, sy, sz) = (mm * r + me * b, me * l, ma * a);
    // The Schur complement S (module doc), from the joints only.
    let jr = p.jr;
    let s00 = jr[0] + mu * (a * a) + nu * (l * l);
    let s11 = jr[1] + mu * (a * a) + nu * (de * de);
    let s22 = jr[2] + mu * (r * r);
    let s01 = -nu * l * de;
    let s02 = -mu * r * a;
    // its adjugate (S_12 = 0) and determinant: one division
    let c00 = s11 * s22;
    let c01 = -s01 * s22;
    let c02 = -s02 * s11;
    let c11 = s00 * s22 - s02 * s02;
    let c12 = s01 * s02;
    let c22 = s00 * s11 - s01 * s01;
    let inv_det = V::splat(1.0) / (s00 * c00 + s01 * c01 + s02 * c02);
    // z = Q^-1 [r_t; r_d]: three 2x2 pairs
    let [r_t, r_w, r_d] = rhs;
    let zx = (r_t[0] - r_d[2]) * inv_e;
    let zde = r_d[2] * inv_me - zx;
    let zy = (r_t[1] - r_d[1]) * inv_e;
    let zdl = r_d[1] * inv_me - zy;
    let zz = (r_t[2] - r_d[0]) * inv_m;
    let zdm = r_d[0] * inv_ma - zz;
    // omega_dot = S^-1 (r_omega - G^T z); zz + zdm = r_dm / m_a
    let zm = r_d[0] * inv_ma;
    let y0 = r_w[0] - (sy * zm - sz * zy - me * a * zdl);
    let y1 = r_w[1] - (sz * zx - sx * zm + me * a * zde);
    let y2 = r_w[2] - (sx * zy - sy * zx + me * (b * zdl - l * zde));
    let wd = [
        (c00 * y0 + c01 * y1 + c02 * y2) * inv_det,
        (c01 * y0 + c11 * y1 + c12 * y2) * inv_det,
        (c02 * y0 + c12 * y1 + c22 * y2) * inv_det,
    ];
    // [alpha; d_ddot] = z - W omega_dot
    let (wma, wmr, wba) = (mm * inv_e * a, mm * inv_e * r, big_m * inv_e * a);
    let alpha = [zx - wma * wd[1], zy + wma * wd[0] - wmr * wd[2], zz];
    let d_ddot = [
        zdm - (sy * wd[0] - sx * wd[1]) * inv_ma,
        zdl + wba * wd[0] - (b - wmr) * wd[2],
        zde - wba * wd[1] + l * wd[2],
    ];
    (alpha, wd, d_ddot)
}

/// The structured solve's accelerations `(v_dot, omega_dot, d_ddot)` with the total forces
/// `effector` at O_e and `uav` at p (before the inertial damping at p) over a scalar `V`: the one
/// source of the 3-D dynamics for the scalar path and the batched plant
/// ([`crate::spatial::lanes`]).
#[inline(always)]
pub(crate) fn structured_accelerations<V: Real>(
    k: &Kin<V>,
    u: &[V; 7],
    effector: V3<V>,
    uav: V3<V>,
    p: &Consts3<V>,
) -> (V3<V>, V3<V>, V3<V>) {
    let f = PointForces { effector, uav: damped_uav_force(k, uav, p) };
    let rhs = rhs_body(k, u, &f, p);
    let (alpha, omega_dot, d_ddot) = structured_solve(k, &rhs, p);
    (mul3(&k.r, alpha), omega_dot, d_ddot)
}

/// The total force at p: `uav - D_xyz v` \[N\].
#[inline(always)]
fn damped_uav_force<V: Real>(k: &Kin<V>, uav: V3<V>, p: &Consts3<V>) -> V3<V> {
    let dmp = &p.damping;
    sub3(uav, [dmp[0] * k.v[0], dmp[1] * k.v[1], dmp[2] * k.v[2]])
}

/// The wall of one evaluation over a scalar `V`: the plane, its law's constants (Kelvin-Voigt)
/// and its friction's.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlaneOf<V: Real> {
    pub point: V3<V>,
    pub normal: V3<V>,
    pub velocity: V3<V>,
    pub viscous: V,
    pub coulomb: V,
    /// 1 / v_s
    pub inv_scale: V,
    pub coulomb_on: V::Mask,
}

impl<V: Real> PlaneOf<V> {
    /// Penetration `-n . (O_e - point)` and its rate `-n . (O_e_dot - velocity)`.
    #[inline(always)]
    pub fn penetration(&self, oe: V3<V>, ve: V3<V>) -> (V, V) {
        (-dot3(self.normal, sub3(oe, self.point)), -dot3(self.normal, sub3(ve, self.velocity)))
    }

    /// The friction force `F(f_c, |v_t|) v_t / |v_t|` (0 at `|v_t| = 0`) for the effector
    /// velocity `ve`, with `F` = [`crate::contact::friction_of`].
    #[inline(always)]
    pub fn friction(&self, f_c: V, ve: V3<V>) -> V3<V> {
        let n = self.normal;
        let rel = sub3(ve, self.velocity);
        let vt = sub3(rel, scale3(n, dot3(n, rel)));
        let speed = dot3(vt, vt).sqrt();
        let zero = V::splat(0.0);
        let moving = speed.eq(zero).not();
        if !moving.any() {
            return [zero; 3];
        }
        let k = friction_of(self.viscous, self.coulomb, self.inv_scale, self.coulomb_on, f_c, speed) / speed;
        [V::select(moving, vt[0] * k, zero), V::select(moving, vt[1] * k, zero), V::select(moving, vt[2] * k, zero)]
    }
}

/// The state derivative `[p_dot, q_dot, d_dot, v_dot, omega_dot, d_ddot]` from the kinematics,
/// the stored quaternion and the accelerations.
#[inline(always)]
pub(crate) fn derivative_of<V: Real>(x: &[V; 19], k: &Kin<V>, acc: (V3<V>, V3<V>, V3<V>)) -> [V; 19] {
    use super::idx3;
    let q = idx3::QUAT;
    let qd = quat_rate([x[q], x[q + 1], x[q + 2], x[q + 3]], k.omega);
    let (v, dd) = (k.v, k.d_dot);
    let (vd, wd, ddd) = acc;
    [
        v[0], v[1], v[2], qd[0], qd[1], qd[2], qd[3], dd[0], dd[1], dd[2], vd[0], vd[1], vd[2], wd[0], wd[1], wd[2],
        ddd[0], ddd[1], ddd[2],
    ]
}

/// The body-frame mass matrix `M_b(d)` over `[alpha, omega_dot, d_ddot]` assembled from the Kane
/// sums `sum_i m_i J_i^T J_i + diag(0, J, 0)` with `J_i = [I, -a_i^, S_i]` (the reference form).
fn body_mass_matrix_kane(k: &Kin, p: &Params3) -> Matrix9 {
    use super::rotation::hat;
    // J_i over [alpha, omega, d_dot] in body components: [I, -a_i^, S_i]
    let jac = |a: &Vector3<f64>, moves_m: bool, moves_l_e: bool| -> SMatrix<f64, 3, 9> {
        let mut j = SMatrix::<f64, 3, 9>::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
        j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hat(a)));
        if moves_m {
            j[(2, 6)] = 1.0; // d_m along z_b
        }
        if moves_l_e {
            j[(1, 7)] = 1.0; // d_l along y_b
            j[(0, 8)] = 1.0; // d_e along x_b
        }
        j
    };
    let j0 = jac(&Vector3::zeros(), false, false);
    let j1 = jac(&k.a1v(), true, false);
    let j2 = jac(&k.a2v(), true, true);
    let mut m =
        j0.transpose() * j0 * p.uav_mass + j1.transpose() * j1 * p.link_mass + j2.transpose() * j2 * p.effector_mass;
    let jr = rigid_inertia(p);
    for i in 0..3 {
        m[(3 + i, 3 + i)] += jr[i];
    }
    m
}

/// Accelerations of the full 3-D model at state `x` under input `u` with the total inertial
/// forces `effector` at O_e and `uav` at p \[N\] (besides gravity, the inputs and the damping of
/// `p`), by the structured solve of the module doc (falls back to [`accelerations_cholesky`]
/// outside its assumptions).
#[inline]
pub fn accelerations(x: &State3, u: &Input3, effector: Vector3<f64>, uav: Vector3<f64>, p: &Params3) -> Accelerations3 {
    let k = Kin::new(x, p);
    accelerations_of(&k, u, effector, uav, p)
}

#[inline(always)]
fn accelerations_of(k: &Kin, u: &Input3, effector: Vector3<f64>, uav: Vector3<f64>, p: &Params3) -> Accelerations3 {
    let (v_dot, omega_dot, d_ddot) = accelerations_arrays(k, &u.to_array(), arr3(&effector), arr3(&uav), p);
    Accelerations3 { v_dot: vec3(v_dot), omega_dot: vec3(omega_dot), d_ddot: vec3(d_ddot) }
}

/// The scalar path's accelerations: the structured solve where it applies, else the Cholesky form.
#[inline(always)]
fn accelerations_arrays(
    k: &Kin,
    u: &[f64; 7],
    effector: V3<f64>,
    uav: V3<f64>,
    p: &Params3,
) -> (V3<f64>, V3<f64>, V3<f64>) {
    if !structured_applies(p) {
        // by value: the hot path keeps the kinematics and the constants in registers
        let a = cholesky_of(*k, *u, effector, uav, p);
        return (arr3(&a.v_dot), arr3(&a.omega_dot), arr3(&a.d_ddot));
    }
    structured_accelerations(k, u, effector, uav, &Consts3::of(p))
}

/// [`accelerations`] by the reference form: the 9x9 body-frame mass matrix from the Kane sums
/// and a Cholesky solve (NaN when the matrix is not positive definite). The test oracle and the
/// benchmark's comparison.
pub fn accelerations_cholesky(
    x: &State3,
    u: &Input3,
    effector: Vector3<f64>,
    uav: Vector3<f64>,
    p: &Params3,
) -> Accelerations3 {
    cholesky_of(Kin::new(x, p), u.to_array(), arr3(&effector), arr3(&uav), p)
}

#[cold]
#[inline(never)]
fn cholesky_of(k: Kin, u: [f64; 7], effector: V3<f64>, uav: V3<f64>, p: &Params3) -> Accelerations3 {
    let c = Consts3::of(p);
    let f = PointForces { effector, uav: damped_uav_force(&k, uav, &c) };
    let m = body_mass_matrix_kane(&k, p);
    let [r_t, r_w, r_d] = rhs_body(&k, &u, &f, &c);
    let mut rhs = Speeds3::zeros();
    rhs.fixed_rows_mut::<3>(0).copy_from(&vec3(r_t));
    rhs.fixed_rows_mut::<3>(3).copy_from(&vec3(r_w));
    rhs.fixed_rows_mut::<3>(6).copy_from(&vec3(r_d));
    let sol = match m.cholesky() {
        Some(ch) => ch.solve(&rhs),
        None => Speeds3::from_element(f64::NAN),
    };
    let alpha = sol.fixed_rows::<3>(0).into_owned();
    Accelerations3 {
        v_dot: vec3(mul3(&k.r, arr3(&alpha))),
        omega_dot: sol.fixed_rows::<3>(3).into_owned(),
        d_ddot: sol.fixed_rows::<3>(6).into_owned(),
    }
}

impl<L> Plant3<L> {
    /// The same plant with the plane through `point` \[m\] moving at `velocity` [m/s] (a moving
    /// plane at one instant; the normal, law, unilaterality and friction stay). The plant has no
    /// clock: the runner calls this with the plane's motion at the time it evaluates the plant.
    #[inline]
    pub fn with_plane_at(self, point: Vector3<f64>, velocity: Vector3<f64>) -> Self {
        Plant3 { wall: Plane { point, velocity, ..self.wall }, ..self }
    }

    /// The same plant with another wall law (same plane, unilaterality, friction).
    pub fn with_contact_law<M>(self, law: M) -> Plant3<M> {
        Plant3 { params: self.params, wall: self.wall.with_law(law) }
    }

    /// The attitude R (body to inertial) of a state, from its normalized quaternion.
    #[inline]
    pub fn rotation(&self, x: &State3) -> Matrix3<f64> {
        rotation_of(&x.fixed_rows::<4>(super::idx3::QUAT).into_owned())
    }

    /// Position \[m\] and velocity [m/s] (inertial) of O_m, `p + R [r, 0, d_m - h]`.
    #[inline]
    pub fn link_point(&self, x: &State3) -> (Vector3<f64>, Vector3<f64>) {
        let k = Kin::new(x, &self.params);
        k.point_v(k.a1(), k.a1_dot())
    }

    /// Position \[m\] and velocity [m/s] (inertial) of the end effector O_e,
    /// `p + R [r + d_e, d_l, d_m - h]`.
    #[inline]
    pub fn effector(&self, x: &State3) -> (Vector3<f64>, Vector3<f64>) {
        let k = Kin::new(x, &self.params);
        k.point_v(k.a2(), k.a2_dot())
    }

    /// Kinetic energy \[J\]: `1/2 (M |v|^2 + m_m |O_m_dot|^2 + m_e |O_e_dot|^2 + omega^T J omega)`,
    /// from the point velocities (not from the mass matrix).
    pub fn kinetic_energy(&self, x: &State3) -> f64 {
        let p = &self.params;
        let k = Kin::new(x, p);
        let (_, vm) = k.point_v(k.a1(), k.a1_dot());
        let (_, ve) = k.point_v(k.a2(), k.a2_dot());
        let omega = vec3(k.omega);
        let jw = rigid_inertia(p).component_mul(&omega);
        0.5 * (p.uav_mass * vec3(k.v).norm_squared()
            + p.link_mass * vm.norm_squared()
            + p.effector_mass * ve.norm_squared()
            + omega.dot(&jw))
    }

    /// Gravity potential `U = g (M z + m_m z_m + m_e z_e)` \[J\].
    pub fn potential_energy(&self, x: &State3) -> f64 {
        let p = &self.params;
        let k = Kin::new(x, p);
        let (om, _) = k.point_v(k.a1(), k.a1_dot());
        let (oe, _) = k.point_v(k.a2(), k.a2_dot());
        p.gravity * (p.uav_mass * k.p[2] + p.link_mass * om[2] + p.effector_mass * oe[2])
    }

    /// Mechanical energy `T + U` \[J\] of the vehicle (the wall's elastic energy is not included:
    /// see [`Plant3::wall_energy`]).
    pub fn energy(&self, x: &State3) -> f64 {
        self.kinetic_energy(x) + self.potential_energy(x)
    }

    /// Linear momentum `sum_i m_i v_i` [kg m/s] and angular momentum about the inertial origin
    /// `sum_i m_i x_i x v_i + R J omega` [kg m^2/s], inertial components.
    pub fn momentum(&self, x: &State3) -> (Vector3<f64>, Vector3<f64>) {
        let p = &self.params;
        let k = Kin::new(x, p);
        let (om, vm) = k.point_v(k.a1(), k.a1_dot());
        let (oe, ve) = k.point_v(k.a2(), k.a2_dot());
        let (kp, kv) = (vec3(k.p), vec3(k.v));
        let lin = kv * p.uav_mass + vm * p.link_mass + ve * p.effector_mass;
        let jw = rigid_inertia(p).component_mul(&vec3(k.omega));
        let ang = kp.cross(&kv) * p.uav_mass
            + om.cross(&vm) * p.link_mass
            + oe.cross(&ve) * p.effector_mass
            + mat3(&k.r) * jw;
        (lin, ang)
    }

    /// The generalized mass matrix `M(q)` over `nu = [p_dot (inertial), omega, d_dot]`:
    /// `B M_b B^T`, `B = diag(R, I, I)` (module doc). `1/2 nu^T M nu` is the kinetic energy.
    pub fn mass_matrix(&self, x: &State3) -> Matrix9 {
        let k = Kin::new(x, &self.params);
        let mb = body_mass_matrix_kane(&k, &self.params);
        let mut b = Matrix9::identity();
        b.fixed_view_mut::<3, 3>(0, 0).copy_from(&mat3(&k.r));
        b * mb * b.transpose()
    }
}

impl<L: NormalForceLaw> Plant3<L> {
    /// The planar wall of the same law, at 0 and still: its rules (force, indicator, state) are
    /// applied to the plane's `(delta, delta_dot)`.
    #[inline(always)]
    fn scalar_wall(&self) -> Wall<L> {
        Wall {
            x: 0.0,
            velocity: 0.0,
            law: self.wall.law,
            unilateral: self.wall.unilateral,
            friction: self.wall.friction,
        }
    }

    /// The plane's geometry and friction for the formulas over a scalar.
    #[inline(always)]
    fn plane_of(&self) -> PlaneOf<f64> {
        let (w, fr) = (&self.wall, &self.wall.friction);
        PlaneOf {
            point: arr3(&w.point),
            normal: arr3(&w.normal),
            velocity: arr3(&w.velocity),
            viscous: fr.viscous,
            coulomb: fr.coulomb,
            inv_scale: 1.0 / fr.velocity_scale,
            coulomb_on: fr.coulomb > 0.0,
        }
    }

    /// Penetration and its rate from the effector's position and velocity.
    #[inline(always)]
    fn penetration_of(&self, oe: &Vector3<f64>, ve: &Vector3<f64>) -> (f64, f64) {
        self.plane_of().penetration(arr3(oe), arr3(ve))
    }

    /// Penetration `delta = -n . (O_e - point)` \[m\] and its rate `delta_dot = -n . (O_e_dot -
    /// velocity)` [m/s] (relative to the plane) at a state. Meaningless without a wall.
    #[inline]
    pub fn penetration(&self, x: &State3) -> (f64, f64) {
        let (oe, ve) = self.effector(x);
        self.penetration_of(&oe, &ve)
    }

    /// Contact indicator phi: in contact iff `phi > 0`, continuous in the state; the planar
    /// [`Wall::indicator`] of the plane's `(delta, delta_dot)` (-1 without a wall).
    #[inline]
    pub fn indicator(&self, x: &State3) -> f64 {
        if !self.wall.exists() {
            return -1.0;
        }
        let (d, dd) = self.penetration(x);
        self.scalar_wall().indicator(d, dd)
    }

    /// Guard of the contact mode: positive while `in_contact` is the right mode for `x` (`phi` in
    /// contact, `-phi` out of it; 1 without a wall), as [`crate::planar::plant::Plant::guard`].
    #[inline]
    pub fn guard(&self, x: &State3, in_contact: bool) -> f64 {
        if !self.wall.exists() {
            return 1.0;
        }
        let phi = self.indicator(x);
        if in_contact {
            phi
        } else {
            -phi
        }
    }

    /// The contact mode a state is in when nothing else is known (start of a run).
    pub fn contact_mode(&self, x: &State3) -> bool {
        self.wall.exists() && self.indicator(x) > 0.0
    }

    /// Contact quantities at a state by the contract's force law (penetration NaN without a wall).
    pub fn contact_state(&self, x: &State3) -> ContactState {
        if !self.wall.exists() {
            return ContactState { penetration: f64::NAN, penetration_rate: f64::NAN, force: 0.0, active: false };
        }
        let (d, dd) = self.penetration(x);
        self.scalar_wall().state(d, dd)
    }

    /// The normal force magnitude f_c \[N\] applied in the given mode: the law's smooth branch in
    /// contact (may be slightly negative near a release, which the guard then ends), 0 out of it.
    #[inline]
    pub fn mode_force(&self, x: &State3, in_contact: bool) -> f64 {
        if !in_contact || !self.wall.exists() {
            return 0.0;
        }
        let (d, dd) = self.penetration(x);
        self.wall.law.branch_force(d, dd)
    }

    /// The friction force on the end effector \[N\] (inertial) in the given mode:
    /// `f_t = F(f_c, |v_t|) v_t / |v_t|` with the planar [`crate::contact::Friction::force`] `F`,
    /// `f_c` = [`Plant3::mode_force`] and `v_t` the tangential part of `O_e_dot - velocity`; zero
    /// at `|v_t| = 0`, out of contact and without friction.
    pub fn friction_force(&self, x: &State3, in_contact: bool) -> Vector3<f64> {
        if !in_contact || !self.wall.exists() || !self.wall.friction.exists() {
            return Vector3::zeros();
        }
        let (oe, ve) = self.effector(x);
        let (d, dd) = self.penetration_of(&oe, &ve);
        self.friction_of(self.wall.law.branch_force(d, dd), &ve)
    }

    #[inline(always)]
    fn friction_of(&self, f_c: f64, ve: &Vector3<f64>) -> Vector3<f64> {
        vec3(self.plane_of().friction(f_c, arr3(ve)))
    }

    /// State derivative `[p_dot, q_dot, d_dot, v_dot, omega_dot, d_ddot]` in the given contact
    /// mode under the external `loads` (`None`: none).
    ///
    /// In contact the wall acts on the end effector: the smooth branch `f_c` of its law at the
    /// plane's penetration and rate, along the normal, and the friction
    /// ([`Plant3::friction_force`]). Everything goes through the structured solve
    /// ([`accelerations`]). The quaternion rate is
    /// [`super::rotation::quat_derivative`] of the stored quaternion.
    #[inline]
    pub fn derivative(&self, x: &State3, u: &Input3, in_contact: bool, loads: Option<&Loads3>) -> State3 {
        let p = &self.params;
        let x = &x.data.0[0];
        let k = Kin::of(x, p.h, p.r);
        let (mut fe, fu) = match loads {
            Some(l) => (l.effector, l.uav),
            None => ([0.0; 3], [0.0; 3]),
        };
        if in_contact && self.wall.exists() {
            let plane = self.plane_of();
            let (oe, ve) = k.point(k.a2(), k.a2_dot());
            let (d, dd) = plane.penetration(oe, ve);
            let f_c = self.wall.law.branch_force(d, dd);
            fe = add3(fe, scale3(plane.normal, f_c));
            if self.wall.friction.exists() {
                fe = add3(fe, plane.friction(f_c, ve));
            }
        }
        let acc = accelerations_arrays(&k, &u.to_array(), fe, fu, p);
        State3::from(derivative_of(x, &k, acc))
    }
}

impl Plant3<ContactLaw> {
    /// Elastic energy of the wall's spring part in the given mode \[J\]: `k delta^2 / 2`
    /// (Kelvin-Voigt), `k |delta|^(n+1) / (n+1)` (Hunt-Crossley) in contact, 0 out of it or
    /// without a wall. It is the potential of the branch force with its damping set to zero, so
    /// `energy + wall_energy` is conserved for an undamped wall without friction (for a fixed
    /// plane; a moving one does work).
    pub fn wall_energy(&self, x: &State3, in_contact: bool) -> f64 {
        if !in_contact {
            return 0.0;
        }
        let (d, _) = self.penetration(x);
        match self.wall.law {
            ContactLaw::None => 0.0,
            ContactLaw::KelvinVoigt { stiffness, .. } => 0.5 * stiffness * d * d,
            ContactLaw::HuntCrossley { stiffness, exponent, .. } => {
                stiffness * libm::pow(libm::fabs(d), exponent + 1.0) / (exponent + 1.0)
            }
        }
    }
}
