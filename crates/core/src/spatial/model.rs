//! The full 3-D model (`scenario-contract-3d.md`, "Full model"): the plant `full-3d`.
//!
//! [`Plant3`] is a pure function of (state, input, loads, parameters, contact mode) returning the
//! state derivative, like the planar [`crate::plant::Plant`]: no integrator, no clock, no I/O. A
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
//! d_e^2 / m_a` of [`crate::full_model::accelerations`]. Then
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
//! as the planar [`crate::plant::Plant::guard`]: `+phi` in contact, `-phi` out of it, with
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

use super::rotation::quat_derivative;
use super::{Input3, Loads3, Params3, Plane, State3};
use crate::contact::{ContactLaw, ContactState, NormalForceLaw, Wall};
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
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let s = 2.0 / (w * w + x * x + y * y + z * z);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    Matrix3::new(
        1.0 - s * (yy + zz),
        s * (xy - wz),
        s * (xz + wy),
        s * (xy + wz),
        1.0 - s * (xx + zz),
        s * (yz - wx),
        s * (xz - wy),
        s * (yz + wx),
        1.0 - s * (xx + yy),
    )
}

/// Everything configuration- and rate-dependent of one evaluation (the kinematics), computed
/// once and shared by the contact and the dynamics.
#[derive(Clone, Copy, Debug)]
struct Kin {
    r: Matrix3<f64>,
    p: Vector3<f64>,
    v: Vector3<f64>,
    omega: Vector3<f64>,
    d_dot: Vector3<f64>,
    /// a = d_m - h
    a: f64,
    /// b = r + d_e
    b: f64,
    /// l = d_l
    l: f64,
    /// d_e
    de: f64,
}

impl Kin {
    #[inline(always)]
    fn new(x: &State3, p: &Params3) -> Self {
        use super::idx3;
        let q = x.fixed_rows::<4>(idx3::QUAT).into_owned();
        Self {
            r: rotation_of(&q),
            p: x.fixed_rows::<3>(idx3::P).into_owned(),
            v: x.fixed_rows::<3>(idx3::V).into_owned(),
            omega: x.fixed_rows::<3>(idx3::OMEGA).into_owned(),
            d_dot: x.fixed_rows::<3>(idx3::JOINT_RATES).into_owned(),
            a: x[idx3::D_M] - p.h,
            b: p.r + x[idx3::D_E],
            l: x[idx3::D_L],
            de: x[idx3::D_E],
        }
    }
    /// `a_1 = [r, 0, a]` (O_m in the body frame, from p).
    #[inline(always)]
    fn a1(&self, p: &Params3) -> Vector3<f64> {
        Vector3::new(p.r, 0.0, self.a)
    }
    /// `a_2 = [b, l, a]` (O_e in the body frame, from p).
    #[inline(always)]
    fn a2(&self) -> Vector3<f64> {
        Vector3::new(self.b, self.l, self.a)
    }
    /// `a_1_dot = [0, 0, d_m_dot]`.
    #[inline(always)]
    fn a1_dot(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.d_dot[0])
    }
    /// `a_2_dot = [d_e_dot, d_l_dot, d_m_dot]`.
    #[inline(always)]
    fn a2_dot(&self) -> Vector3<f64> {
        Vector3::new(self.d_dot[2], self.d_dot[1], self.d_dot[0])
    }
    /// Position and velocity of the point at body offset `a` moving at `a_dot` (inertial).
    #[inline(always)]
    fn point(&self, a: &Vector3<f64>, a_dot: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        (self.p + self.r * a, self.v + self.r * (self.omega.cross(a) + a_dot))
    }
}

/// The total rigid inertia `J = J_uav + J_m + J_e` (body diagonal) [kg m^2].
#[inline]
pub fn rigid_inertia(p: &Params3) -> Vector3<f64> {
    let (u, m, e) = (p.uav_inertia, p.link_inertia, p.effector_inertia);
    Vector3::new(u[0] + m[0] + e[0], u[1] + m[1] + e[1], u[2] + m[2] + e[2])
}

#[inline(always)]
fn vec3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Inertial forces at the two load points of one evaluation \[N\].
#[derive(Clone, Copy, Debug)]
struct PointForces {
    /// Total force at O_e (wall, friction, push).
    effector: Vector3<f64>,
    /// Total force at p (wind, inertial damping force).
    uav: Vector3<f64>,
}

/// The body-frame right-hand sides `[r_t, r_omega, r_d]` of the module doc.
#[inline(always)]
fn rhs_body(k: &Kin, u: &Input3, f: &PointForces, p: &Params3) -> [Vector3<f64>; 3] {
    let (mm, me) = (p.link_mass, p.effector_mass);
    let ma = mm + me;
    let mt = p.uav_mass + ma;
    let (a1, a2) = (k.a1(p), k.a2());
    let (a1d, a2d) = (k.a1_dot(), k.a2_dot());
    let w = k.omega;
    // body components: R^T F; g_b = R^T [0, 0, -g] = -g (third row of R)
    let rt = k.r.transpose();
    let fe = rt * f.effector;
    let fp = rt * f.uav;
    let g = p.gravity;
    let gb = Vector3::new(-g * k.r[(2, 0)], -g * k.r[(2, 1)], -g * k.r[(2, 2)]);
    // velocity products c_i = omega x (omega x a_i) + 2 omega x a_i_dot
    let c1 = w.cross(&w.cross(&a1)) + w.cross(&a1d) * 2.0;
    let c2 = w.cross(&w.cross(&a2)) + w.cross(&a2d) * 2.0;
    let s = Vector3::new(mm * p.r + me * k.b, me * k.l, ma * k.a);
    let jw = rigid_inertia(p).component_mul(&w);
    let dmp = &p.damping;
    let r_t = Vector3::new(u.flap_x, u.flap_y, u.thrust) + gb * mt + fp + fe - (c1 * mm + c2 * me);
    let r_w =
        Vector3::new(p.c * u.flap_y - dmp[3] * w[0], -p.c * u.flap_x - dmp[4] * w[1], u.yaw_torque - dmp[5] * w[2])
            + s.cross(&gb)
            + a2.cross(&fe)
            - w.cross(&jw)
            - (a1.cross(&c1) * mm + a2.cross(&c2) * me);
    let dd = k.d_dot;
    let r_d = Vector3::new(
        u.f_m - dmp[6] * dd[0] + ma * gb[2] + fe[2] - (mm * c1[2] + me * c2[2]),
        u.f_l - dmp[7] * dd[1] + me * gb[1] + fe[1] - me * c2[1],
        u.f_e - dmp[8] * dd[2] + me * gb[0] + fe[0] - me * c2[0],
    );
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
fn structured_solve(k: &Kin, rhs: &[Vector3<f64>; 3], p: &Params3) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
    let ma = mm + me;
    // parameter-only reciprocals (independent divisions, off the chain from the rates)
    let inv_e = 1.0 / (big_m + mm); // A_e
    let inv_m = 1.0 / big_m;
    let inv_me = 1.0 / me;
    let inv_ma = 1.0 / ma;
    let mu = mm * big_m * inv_e; // reduced mass of (M, m_m)
    let nu = mm * me * inv_ma; // reduced mass of (m_m, m_e)
    let (a, b, l, de, r) = (k.a, k.b, k.l, k.de, p.r);
    let (sx, sy, sz) = (mm * r + me * b, me * l, ma * a);
    // The Schur complement S (module doc), from the joints only.
    let jr = rigid_inertia(p);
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
    let inv_det = 1.0 / (s00 * c00 + s01 * c01 + s02 * c02);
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
    let wd = Vector3::new(
        (c00 * y0 + c01 * y1 + c02 * y2) * inv_det,
        (c01 * y0 + c11 * y1 + c12 * y2) * inv_det,
        (c02 * y0 + c12 * y1 + c22 * y2) * inv_det,
    );
    // [alpha; d_ddot] = z - W omega_dot
    let (wma, wmr, wba) = (mm * inv_e * a, mm * inv_e * r, big_m * inv_e * a);
    let alpha = Vector3::new(zx - wma * wd[1], zy + wma * wd[0] - wmr * wd[2], zz);
    let d_ddot = Vector3::new(
        zdm - (sy * wd[0] - sx * wd[1]) * inv_ma,
        zdl + wba * wd[0] - (b - wmr) * wd[2],
        zde - wba * wd[1] + l * wd[2],
    );
    (alpha, wd, d_ddot)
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
    let j1 = jac(&k.a1(p), true, false);
    let j2 = jac(&k.a2(), true, true);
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
    let dmp = &p.damping;
    let uav = uav - Vector3::new(dmp[0] * k.v[0], dmp[1] * k.v[1], dmp[2] * k.v[2]);
    let f = PointForces { effector, uav };
    if !structured_applies(p) {
        return cholesky_of(k, u, &f, p);
    }
    let rhs = rhs_body(k, u, &f, p);
    let (alpha, omega_dot, d_ddot) = structured_solve(k, &rhs, p);
    Accelerations3 { v_dot: k.r * alpha, omega_dot, d_ddot }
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
    let k = Kin::new(x, p);
    let dmp = &p.damping;
    let uav = uav - Vector3::new(dmp[0] * k.v[0], dmp[1] * k.v[1], dmp[2] * k.v[2]);
    cholesky_of(&k, u, &PointForces { effector, uav }, p)
}

#[cold]
#[inline(never)]
fn cholesky_of(k: &Kin, u: &Input3, f: &PointForces, p: &Params3) -> Accelerations3 {
    let m = body_mass_matrix_kane(k, p);
    let [r_t, r_w, r_d] = rhs_body(k, u, f, p);
    let mut rhs = Speeds3::zeros();
    rhs.fixed_rows_mut::<3>(0).copy_from(&r_t);
    rhs.fixed_rows_mut::<3>(3).copy_from(&r_w);
    rhs.fixed_rows_mut::<3>(6).copy_from(&r_d);
    let sol = match m.cholesky() {
        Some(ch) => ch.solve(&rhs),
        None => Speeds3::from_element(f64::NAN),
    };
    let alpha = sol.fixed_rows::<3>(0).into_owned();
    Accelerations3 {
        v_dot: k.r * alpha,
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
        let w = self.wall;
        Plant3 {
            params: self.params,
            wall: Plane {
                point: w.point,
                normal: w.normal,
                velocity: w.velocity,
                law,
                unilateral: w.unilateral,
                friction: w.friction,
            },
        }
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
        k.point(&k.a1(&self.params), &k.a1_dot())
    }

    /// Position \[m\] and velocity [m/s] (inertial) of the end effector O_e,
    /// `p + R [r + d_e, d_l, d_m - h]`.
    #[inline]
    pub fn effector(&self, x: &State3) -> (Vector3<f64>, Vector3<f64>) {
        let k = Kin::new(x, &self.params);
        k.point(&k.a2(), &k.a2_dot())
    }

    /// Kinetic energy \[J\]: `1/2 (M |v|^2 + m_m |O_m_dot|^2 + m_e |O_e_dot|^2 + omega^T J omega)`,
    /// from the point velocities (not from the mass matrix).
    pub fn kinetic_energy(&self, x: &State3) -> f64 {
        let p = &self.params;
        let k = Kin::new(x, p);
        let (_, vm) = k.point(&k.a1(p), &k.a1_dot());
        let (_, ve) = k.point(&k.a2(), &k.a2_dot());
        let jw = rigid_inertia(p).component_mul(&k.omega);
        0.5 * (p.uav_mass * k.v.norm_squared()
            + p.link_mass * vm.norm_squared()
            + p.effector_mass * ve.norm_squared()
            + k.omega.dot(&jw))
    }

    /// Gravity potential `U = g (M z + m_m z_m + m_e z_e)` \[J\].
    pub fn potential_energy(&self, x: &State3) -> f64 {
        let p = &self.params;
        let k = Kin::new(x, p);
        let (om, _) = k.point(&k.a1(p), &k.a1_dot());
        let (oe, _) = k.point(&k.a2(), &k.a2_dot());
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
        let (om, vm) = k.point(&k.a1(p), &k.a1_dot());
        let (oe, ve) = k.point(&k.a2(), &k.a2_dot());
        let lin = k.v * p.uav_mass + vm * p.link_mass + ve * p.effector_mass;
        let jw = rigid_inertia(p).component_mul(&k.omega);
        let ang =
            k.p.cross(&k.v) * p.uav_mass + om.cross(&vm) * p.link_mass + oe.cross(&ve) * p.effector_mass + k.r * jw;
        (lin, ang)
    }

    /// The generalized mass matrix `M(q)` over `nu = [p_dot (inertial), omega, d_dot]`:
    /// `B M_b B^T`, `B = diag(R, I, I)` (module doc). `1/2 nu^T M nu` is the kinetic energy.
    pub fn mass_matrix(&self, x: &State3) -> Matrix9 {
        let k = Kin::new(x, &self.params);
        let mb = body_mass_matrix_kane(&k, &self.params);
        let mut b = Matrix9::identity();
        b.fixed_view_mut::<3, 3>(0, 0).copy_from(&k.r);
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

    /// Penetration and its rate from the effector's position and velocity.
    #[inline(always)]
    fn penetration_of(&self, oe: &Vector3<f64>, ve: &Vector3<f64>) -> (f64, f64) {
        let n = &self.wall.normal;
        (-n.dot(&(oe - self.wall.point)), -n.dot(&(ve - self.wall.velocity)))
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
    /// contact, `-phi` out of it; 1 without a wall), as [`crate::plant::Plant::guard`].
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
        let n = &self.wall.normal;
        let rel = ve - self.wall.velocity;
        let vt = rel - n * n.dot(&rel);
        let speed = vt.norm();
        if speed == 0.0 {
            return Vector3::zeros();
        }
        vt * (self.wall.friction.force(f_c, speed) / speed)
    }

    /// State derivative `[p_dot, q_dot, d_dot, v_dot, omega_dot, d_ddot]` in the given contact
    /// mode under the external `loads` (`None`: none).
    ///
    /// In contact the wall acts on the end effector: the smooth branch `f_c` of its law at the
    /// plane's penetration and rate, along the normal, and the friction
    /// ([`Plant3::friction_force`]). Everything goes through the structured solve
    /// ([`accelerations`]). The quaternion rate is
    /// [`quat_derivative`] of the stored quaternion.
    #[inline]
    pub fn derivative(&self, x: &State3, u: &Input3, in_contact: bool, loads: Option<&Loads3>) -> State3 {
        use super::idx3;
        let p = &self.params;
        let k = Kin::new(x, p);
        let (mut fe, fu) = match loads {
            Some(l) => (vec3(l.effector), vec3(l.uav)),
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        if in_contact && self.wall.exists() {
            let (oe, ve) = k.point(&k.a2(), &k.a2_dot());
            let (d, dd) = self.penetration_of(&oe, &ve);
            let f_c = self.wall.law.branch_force(d, dd);
            fe += self.wall.normal * f_c;
            if self.wall.friction.exists() {
                fe += self.friction_of(f_c, &ve);
            }
        }
        let acc = accelerations_of(&k, u, fe, fu, p);
        let q = x.fixed_rows::<4>(idx3::QUAT).into_owned();
        let mut out = State3::zeros();
        out.fixed_rows_mut::<3>(idx3::P).copy_from(&k.v);
        out.fixed_rows_mut::<4>(idx3::QUAT).copy_from(&quat_derivative(&q, &k.omega));
        out.fixed_rows_mut::<3>(idx3::JOINTS).copy_from(&k.d_dot);
        out.fixed_rows_mut::<3>(idx3::V).copy_from(&acc.v_dot);
        out.fixed_rows_mut::<3>(idx3::OMEGA).copy_from(&acc.omega_dot);
        out.fixed_rows_mut::<3>(idx3::JOINT_RATES).copy_from(&acc.d_ddot);
        out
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
