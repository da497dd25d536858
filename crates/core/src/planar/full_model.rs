//! The full Lagrangian model of Sec. II-B, eq. (3).
//!
//! ## Derivation (so a reader can check it)
//! The system is three point masses plus rigid-body pitch inertia, all rotating with theta:
//! the UAV (mass M at p_b = [x, y]), the link (m_m at O_m) and the end effector (m_e at O_e),
//! with `T = 1/2 sum_i m_i |p_i_dot|^2 + 1/2 (J_uav + J_m + J_e) theta_dot^2` and
//! `U = g (M y + m_m y_m + m_e y_e)` (g_0 = [0, -g]).
//! Writing each point velocity as `p_i_dot = J_i(q) q_dot` (see [`crate::planar::kinematics`]),
//! `d/dt dL/dq_dot - dL/dq = sum_i m_i J_i^T (J_i q_ddot + J_i_dot q_dot) + I_theta e_3 theta_ddot + dU/dq`,
//! the standard identity for a point mass (d'Alembert in generalized coordinates). Hence
//!
//! `M(q) q_ddot + C(q, q_dot) q_dot + G(q) = xi`, with
//! - `M(q) = diag(M, M, I_theta, 0, 0) + m_m J_m^T J_m + m_e J_e^T J_e`, `I_theta = J_uav + J_m + J_e`;
//! - `C(q, q_dot) q_dot = m_m J_m^T gamma_m + m_e J_e^T gamma_e`, `gamma_i = J_i_dot q_dot`;
//! - `G(q) = g (M e_2 + m_m J_m^T e_2 + m_e J_e^T e_2)`, e_2 the inertial vertical;
//! - `xi = U(q) u - D q_dot + J_e(q)^T F_e + J_b^T F_b` with the loads below.
//!
//! ## Loads: point forces through the Jacobian transpose
//! A force `F` \[N\] (inertial frame) applied at a point `p(q)` of the system does virtual work
//! `F . delta p = F . J_p(q) delta q`, so its generalized force is `J_p(q)^T F`. Two points carry
//! loads:
//! - the end effector, `F_e = [-f_c + F_x, f_t + F_y]`: the wall's normal force f_c >= 0 (it pushes
//!   the end effector in -x; the paper's `J(q)^T [-f_c, 0, 0]^T`), its tangential friction f_t and
//!   any external force `[F_x, F_y]` (a push). With the columns of `J_e` (x: e_x, y: e_y,
//!   theta: `b n - a t`, d_m: n, d_e: t),
//!   `J_e^T F_e = [F_ex, F_ey, b (n . F_e) - a (t . F_e), n . F_e, t . F_e]`;
//!   the theta entry is the moment about the c.g. of `F_e` at the lever `p_e - p_b = b t + a n`,
//!   in inertial components `(-S b - C a) F_ex + (C b - S a) F_ey`;
//! - the UAV c.g., `F_b` (wind, gusts): `J_b = [I_2, 0]`, so `J_b^T F_b = [F_bx, F_by, 0, 0, 0]`
//!   (no moment: the force acts at the point about which theta turns).
//!
//! Projected on the body axes, the x, y rows receive `t . (F_e + F_b)` and `n . (F_e + F_b)`;
//! that is all [`accelerations`] needs. With `F_e = [-f_c, 0]`, `F_b = 0` the terms reduce
//! to the normal-force terms of the paper's model with the same floating-point operations.
//!
//! In closed form, with `a = d_m - h`, `b = r + d_e`, `m_a = m_m + m_e`, `M_t = M + m_a`:
//! ```text
//! M11 = M22 = M_t, M12 = 0,
//! M13 = -m_m (S r + C a) - m_e (S b + C a),   M23 = m_m (C r - S a) + m_e (C b - S a),
//! M14 = -m_a S, M24 = m_a C, M15 = m_e C, M25 = m_e S,
//! M33 = I_theta + m_m (a^2 + r^2) + m_e (a^2 + b^2), M34 = m_m r + m_e b, M35 = -m_e a,
//! M44 = m_a, M45 = 0, M55 = m_e.
//! ```
//! The tests check M against these entries, the whole equation against a finite-difference
//! Euler-Lagrange residual of the energy functions, and energy conservation.

use crate::lanes::Real;
use crate::params::PlantParams;
use crate::planar::kinematics::{point_bias_acceleration, point_jacobian, Frame};
use crate::planar::{idx, Coords, Input};
use nalgebra::{Matrix5, Matrix5x4, Vector2};

/// Everything configuration-dependent the model needs, computed once per evaluation.
struct Terms {
    f: Frame,
    jm: nalgebra::Matrix2x5<f64>,
    je: nalgebra::Matrix2x5<f64>,
}

impl Terms {
    #[inline]
    fn new(q: &Coords, p: &PlantParams) -> Self {
        let f = Frame::new(q, p.r, p.h);
        let jm = point_jacobian(&f, p.r, false);
        let je = point_jacobian(&f, f.b, true);
        Self { f, jm, je }
    }
}

/// Pitch inertia of the rigid parts, I_theta = J_uav + J_m + J_e [kg m^2].
pub fn pitch_inertia(p: &PlantParams) -> f64 {
    p.uav_inertia + p.link_inertia + p.effector_inertia
}

/// Mass matrix M(q) of eq. (3) [kg, kg m, kg m^2].
pub fn mass_matrix(q: &Coords, p: &PlantParams) -> Matrix5<f64> {
    mass_matrix_of(&Terms::new(q, p), p)
}

fn mass_matrix_of(t: &Terms, p: &PlantParams) -> Matrix5<f64> {
    let mut m = t.jm.transpose() * t.jm * p.link_mass + t.je.transpose() * t.je * p.effector_mass;
    m[(0, 0)] += p.uav_mass;
    m[(1, 1)] += p.uav_mass;
    m[(2, 2)] += pitch_inertia(p);
    m
}

/// Coriolis and centrifugal forces C(q, q_dot) q_dot [N, N m].
pub fn coriolis_forces(q: &Coords, q_dot: &Coords, p: &PlantParams) -> Coords {
    coriolis_of(&Terms::new(q, p), q_dot, p)
}

fn coriolis_of(t: &Terms, q_dot: &Coords, p: &PlantParams) -> Coords {
    let (th_d, a_d, b_d) = (q_dot[idx::THETA], q_dot[idx::D_M], q_dot[idx::D_E]);
    let gm = point_bias_acceleration(&t.f, p.r, 0.0, a_d, th_d);
    let ge = point_bias_acceleration(&t.f, t.f.b, b_d, a_d, th_d);
    t.jm.transpose() * gm * p.link_mass + t.je.transpose() * ge * p.effector_mass
}

/// Gravity forces G(q) = dU/dq [N, N m].
pub fn gravity_forces(q: &Coords, p: &PlantParams) -> Coords {
    gravity_of(&Terms::new(q, p), p)
}

fn gravity_of(t: &Terms, p: &PlantParams) -> Coords {
    let up = Vector2::new(0.0, p.gravity);
    let mut g = t.jm.transpose() * up * p.link_mass + t.je.transpose() * up * p.effector_mass;
    g[idx::Y] += p.uav_mass * p.gravity;
    g
}

/// Input matrix U(q) of eq. (3): maps `u = [T, F, f_m, f_e]` to generalized forces.
pub fn input_matrix(q: &Coords, p: &PlantParams) -> Matrix5x4<f64> {
    let (s, c) = libm::sincos(q[idx::THETA]);
    Matrix5x4::new(
        -s, c, 0.0, 0.0, //
        c, s, 0.0, 0.0, //
        0.0, p.c, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0, //
        0.0, 0.0, 0.0, 1.0,
    )
}

/// Generalized forces `xi = U(q) u - D q_dot + J_e(q)^T effector + [uav; 0; 0; 0]` [N, N m], with
/// `effector` the total inertial force on the end effector (the wall's `[-f_c, f_t]` plus any
/// external force) and `uav` the external force at the UAV c.g. \[N\] (module doc, "Loads").
pub fn generalized_forces(
    q: &Coords,
    q_dot: &Coords,
    u: &Input,
    effector: [f64; 2],
    uav: [f64; 2],
    p: &PlantParams,
) -> Coords {
    let t = Terms::new(q, p);
    generalized_forces_of(&t, q_dot, u, effector, uav, p)
}

fn generalized_forces_of(
    t: &Terms,
    q_dot: &Coords,
    u: &Input,
    effector: [f64; 2],
    uav: [f64; 2],
    p: &PlantParams,
) -> Coords {
    let (s, c) = (t.f.s, t.f.c);
    let mut xi = Coords::new(-s * u.thrust + c * u.flap, c * u.thrust + s * u.flap, p.c * u.flap, u.f_m, u.f_e);
    for k in 0..5 {
        xi[k] -= p.damping[k] * q_dot[k];
    }
    // J_e^T F_e (the end effector's Jacobian, assembled as a matrix: this is the reference form).
    xi += t.je.transpose() * Vector2::new(effector[0], effector[1]);
    // J_b^T F_b: the c.g. moves with x, y only.
    xi[idx::X] += uav[0];
    xi[idx::Y] += uav[1];
    xi
}

/// Generalized accelerations q_ddot = M(q)^{-1} (xi - C q_dot - G) of the full model [m/s^2, rad/s^2],
/// with `effector` the total inertial force on the end effector (the wall's `[-f_c, f_t]` plus
/// any external force) and `uav` the external force at the UAV c.g. \[N\]
/// (see [`generalized_forces`] and the module doc, "Loads").
///
/// This is the hot path of every full-model simulation. It evaluates the same equation as
/// [`accelerations_cholesky`] (the straightforward `J^T J` assembly and a 5x5 Cholesky solve), but
/// written in the body frame, where M(q) is almost constant, and solved in closed form.
///
/// ## The body-frame form
/// Project the x, y rows on the body axes t = [C, S], n = [-S, C] (`a_t = t . [x_ddot, y_ddot]`,
/// `a_n = n . [x_ddot, y_ddot]`, and the same for the right-hand side). In the unknowns
/// `[a_t, a_n, theta_ddot, d_m_ddot, d_e_ddot]` the mass matrix is
/// ```text
/// [ M_t    0     -m_a a   0     m_e   ]
/// [ 0      M_t    b_n     m_a   0     ]
/// [ -m_a a b_n    M33     b_n   -m_e a]      b_n = M34 = m_m r + m_e b
/// [ 0      m_a    b_n     m_a   0     ]
/// [ m_e    0     -m_e a   0     m_e   ]
/// ```
/// (M33 as in the module doc). Without the theta row and column it splits into two constant 2x2
/// blocks, `(a_t, d_e)`: `[[M_t, m_e], [m_e, m_e]]` and `(a_n, d_m)`: `[[M_t, m_a], [m_a, m_a]]`,
/// whose inverses are exact with the pivots `M + m_m`, `m_e`, `M`, `m_a`. Eliminating them leaves
/// the Schur complement of the theta pivot,
/// `I_theta + m_m M a^2 / (M + m_m) + m_m m_e d_e^2 / m_a  > 0`,
/// so one division and one `sincos` per evaluation (instead of the 5x5 factorisation's chain of
/// dependent divisions and square roots). The velocity-product and
/// gravity terms are also simplest in the body frame: a point at `l t + a n` has
/// `gamma = [-theta_dot^2 l - 2 theta_dot a_dot, -theta_dot^2 a + 2 theta_dot l_dot]` there.
/// So are the loads: with `W = F_e + F_b`, the rows (t, n, theta, d_m, d_e) of the right-hand
/// side receive `t . W`, `n . W`, `(-S b - C a) F_ex + (C b - S a) F_ey`, `n . F_e`, `t . F_e`
/// (about 20 flops, all off the chain from `sincos` to the elimination but the final adds).
///
/// The four pivots and the Schur complement share one division here (they are multiplied back
/// out of `1 / (s_num M m_e (M + m_m) m_a)`); [`BodyFrameSolver`] keeps the pivots for callers
/// that evaluate one plant many times. It requires `M > 0`, `m_e > 0`,
/// `m_m >= 0` and `I_theta > 0` (always true for a valid scenario; then the Schur complement is
/// positive); otherwise this falls back to [`accelerations_cholesky`], which returns NaN when
/// M(q) is not positive definite. Agreement with [`accelerations_cholesky`] to round-off is tested.
#[inline]
pub fn accelerations(
    q: &Coords,
    q_dot: &Coords,
    u: &Input,
    effector: [f64; 2],
    uav: [f64; 2],
    p: &PlantParams,
) -> Coords {
    let loads = PointLoads { effector, uav };
    match shared_reciprocals(q, p) {
        Some((pivots, inv_schur)) => body_frame_solve(q, q_dot, u, &loads, p, &pivots, inv_schur),
        None => accelerations_fallback(q, q_dot, u, &loads, p),
    }
}

/// The two point forces of the module doc's "Loads", inertial frame \[N\], over a scalar `V`
/// (`f64` or lanes, [`crate::lanes::Real`]).
#[derive(Clone, Copy, Debug)]
pub struct PointLoads<V = f64> {
    /// Total force on the end effector F_e.
    pub effector: [V; 2],
    /// Force at the UAV c.g. F_b.
    pub uav: [V; 2],
}

/// The load terms of the body-frame right-hand side: `[w_t, w_n, fe_t, fe_n, fe_th]`, the
/// generalized loads `J_e^T F_e + J_b^T F_b` in the (t, n) body axes of the translation rows and
/// the effector's share in the (theta, d_m, d_e) rows. Two implementations, so the solve is
/// compiled once for general point loads and once for the wall's normal force alone (the paper's
/// case: fewer flops on the step's critical chain, the same numbers).
pub trait LoadTerms<V: Real> {
    /// `[w_t, w_n, fe_t, fe_n, fe_th]` given `sin theta`, `cos theta`, `a = d_m - h`, `b = r + d_e`.
    fn terms(&self, s: V, c: V, a: V, b: V) -> [V; 5];
}

impl<V: Real> LoadTerms<V> for PointLoads<V> {
    #[inline(always)]
    fn terms(&self, s: V, c: V, a: V, b: V) -> [V; 5] {
        let [fex, fey] = self.effector;
        let (wx, wy) = (fex + self.uav[0], fey + self.uav[1]);
        let (w_t, w_n) = (c * wx + s * wy, c * wy - s * wx);
        let (fe_t, fe_n) = (c * fex + s * fey, c * fey - s * fex);
        let fe_th = (-s * b - c * a) * fex + (c * b - s * a) * fey;
        [w_t, w_n, fe_t, fe_n, fe_th]
    }
}

/// The wall's normal force f_c alone: `F_e = [-f_c, 0]`, `F_b = 0`. Bit for bit what
/// [`PointLoads`] gives for those forces (negation is exact; only the sign of a zero may differ).
pub struct NormalForce<V = f64>(pub V);

impl<V: Real> LoadTerms<V> for NormalForce<V> {
    #[inline(always)]
    fn terms(&self, s: V, c: V, a: V, b: V) -> [V; 5] {
        let f = self.0;
        let (t, n) = (-(c * f), s * f);
        [t, n, t, n, f * (s * b + c * a)]
    }
}

/// Outside [`shared_reciprocals`]' range: separate divisions, or Cholesky (NaN if singular).
#[cold]
#[inline(never)]
fn accelerations_fallback(q: &Coords, q_dot: &Coords, u: &Input, l: &PointLoads, p: &PlantParams) -> Coords {
    match BodyFrameSolver::new(p) {
        Some(solver) => solver.accelerations(q, q_dot, u, l.effector, l.uav, p),
        None => accelerations_cholesky(q, q_dot, u, l.effector, l.uav, p),
    }
}

/// The four reciprocal pivots and the reciprocal Schur complement at `q` from one division:
/// with `schur = s_num / q1`, `q1 = (M + m_m) m_a`, take `inv = 1 / (s_num M m_e q1)` and
/// multiply back. The division depends on q only, so it overlaps with the trigonometry. `None`
/// when the parameters are outside the solver's assumptions or the product leaves the normal
/// range (masses far from 1 kg in magnitude).
#[inline(always)]
fn shared_reciprocals(q: &Coords, p: &PlantParams) -> Option<(Pivots, f64)> {
    let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
    let i_theta = pitch_inertia(p);
    if !(big_m > 0.0 && me > 0.0 && mm >= 0.0 && i_theta > 0.0) {
        return None;
    }
    let (a, de) = (q[idx::D_M] - p.h, q[idx::D_E]);
    let (m_plus_mm, ma) = (big_m + mm, mm + me);
    let q1 = m_plus_mm * ma;
    let s_num = i_theta * q1 + mm * big_m * ma * (a * a) + mm * me * m_plus_mm * (de * de);
    let m_me = big_m * me;
    let m_me_q1 = m_me * q1;
    let denominator = s_num * m_me_q1;
    let inv = 1.0 / denominator;
    if !(denominator.is_normal() && inv.is_normal()) {
        return None;
    }
    let w = inv * s_num; // 1 / (M m_e q1)
    let pivots = Pivots {
        inv_m_plus_mm: w * m_me * ma,
        inv_m: w * me * q1,
        inv_ma: w * m_me * m_plus_mm,
        inv_me: w * big_m * q1,
    };
    Some((pivots, inv * m_me_q1 * q1))
}

/// [`accelerations`] with a wall force that depends on the end effector's penetration, sharing
/// one `sincos` between the contact kinematics and the dynamics.
///
/// `force(delta, delta_dot)` gets the penetration `delta = x_e - wall_x` \[m\] and its rate
/// [m/s] (as [`crate::planar::kinematics::effector_x_and_rate`]) and returns f_c \[N\] (>= 0 pushes the end
/// effector in -x). Returns `(q_ddot, f_c)`. The plant evaluates the penetration and the
/// accelerations separately, with two `sincos` of the same angle; this is the fused form a
/// contact-aware derivative can use (the `derivative/full/contact_fused` bench measures it).
#[inline]
pub fn accelerations_with_wall(
    q: &Coords,
    q_dot: &Coords,
    u: &Input,
    wall_x: f64,
    force: impl FnOnce(f64, f64) -> f64,
    p: &PlantParams,
) -> (Coords, f64) {
    let (s, c) = libm::sincos(q[idx::THETA]);
    let a = q[idx::D_M] - p.h;
    let b = p.r + q[idx::D_E];
    let delta = q[idx::X] + (c * b - s * a) - wall_x;
    let delta_dot = q_dot[idx::X] + (-s * b - c * a) * q_dot[idx::THETA] - s * q_dot[idx::D_M] + c * q_dot[idx::D_E];
    let f_c = force(delta, delta_dot);
    let loads = PointLoads { effector: [-f_c, 0.0], uav: [0.0; 2] };
    let qdd = match shared_reciprocals(q, p) {
        Some((pivots, inv_schur)) => body_frame_solve_sc(s, c, q, q_dot, u, &loads, p, &pivots, inv_schur),
        None => accelerations_fallback(q, q_dot, u, &loads, p),
    };
    (qdd, f_c)
}

/// Reciprocal pivots of the two constant 2x2 blocks of the body-frame mass matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pivots<V = f64> {
    /// 1 / (M + m_m) [1/kg], pivot of the (a_t, d_e) block.
    pub inv_m_plus_mm: V,
    /// 1 / M [1/kg], pivot of the (a_n, d_m) block.
    pub inv_m: V,
    /// 1 / (m_m + m_e) [1/kg].
    pub inv_ma: V,
    /// 1 / m_e [1/kg].
    pub inv_me: V,
}

/// The parameter-only part of [`accelerations`]: the reciprocal pivots of the body-frame
/// elimination, computed once so that an evaluation has a single (state-dependent) division.
///
/// Built by [`BodyFrameSolver::new`] from parameters with `M > 0`, `m_e > 0`, `m_m >= 0` and
/// `I_theta > 0` (every valid scenario); a caller that evaluates many states of one plant can
/// keep it and call [`BodyFrameSolver::accelerations`] directly.
///
/// Over a scalar `V` (`f64`, or one solver a lane, [`crate::lanes::Real`]); the constructors and
/// the `accelerations*` methods are `f64`'s, [`BodyFrameSolver::inv_schur`] any scalar's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFrameSolver<V = f64> {
    /// The reciprocal pivots.
    pub pivots: Pivots<V>,
    /// m_m M / (M + m_m) \[kg\], coefficient of a^2 in the Schur complement.
    pub schur_a2: V,
    /// m_m m_e / (m_m + m_e) \[kg\], coefficient of d_e^2 in the Schur complement.
    pub schur_de2: V,
    /// I_theta = J_uav + J_m + J_e [kg m^2].
    pub pitch_inertia: V,
}

impl<V: Real> BodyFrameSolver<V> {
    /// The reciprocal Schur complement `1 / (I_theta + schur_a2 a^2 + schur_de2 d_e^2)` at
    /// `a = d_m - h` \[m\], `d_e` \[m\] [1/(kg m^2)].
    #[inline(always)]
    pub fn inv_schur(&self, a: V, de: V) -> V {
        let schur = self.pitch_inertia + self.schur_a2 * (a * a) + self.schur_de2 * (de * de);
        V::splat(1.0) / schur
    }
}

impl BodyFrameSolver {
    /// Precompute the pivots, or `None` when the parameters are outside the solver's assumptions
    /// (then M(q) may be singular: use [`accelerations_cholesky`]).
    #[inline]
    pub fn new(p: &PlantParams) -> Option<Self> {
        let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
        let i_theta = pitch_inertia(p);
        if !(big_m > 0.0 && me > 0.0 && mm >= 0.0 && i_theta > 0.0 && big_m.is_finite() && mm.is_finite()) {
            return None;
        }
        let inv_m_plus_mm = 1.0 / (big_m + mm);
        let inv_ma = 1.0 / (mm + me);
        Some(Self {
            pivots: Pivots { inv_m_plus_mm, inv_m: 1.0 / big_m, inv_ma, inv_me: 1.0 / me },
            schur_a2: mm * big_m * inv_m_plus_mm,
            schur_de2: mm * me * inv_ma,
            pitch_inertia: i_theta,
        })
    }

    /// q_ddot of the full model with the force `effector` on the end effector and `uav` at the
    /// c.g. (inertial, \[N\]), as [`accelerations`] (which documents the method). `p` must be the
    /// parameters this solver was built from.
    #[inline]
    pub fn accelerations(
        &self,
        q: &Coords,
        q_dot: &Coords,
        u: &Input,
        effector: [f64; 2],
        uav: [f64; 2],
        p: &PlantParams,
    ) -> Coords {
        let inv_schur = self.inv_schur(q[idx::D_M] - p.h, q[idx::D_E]);
        body_frame_solve(q, q_dot, u, &PointLoads { effector, uav }, p, &self.pivots, inv_schur)
    }

    /// [`BodyFrameSolver::accelerations`] with `(sin theta, cos theta)` given (the plant shares
    /// them with the contact kinematics): the same numbers.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn accelerations_sc(
        &self,
        s: f64,
        c: f64,
        q: &Coords,
        q_dot: &Coords,
        u: &Input,
        effector: [f64; 2],
        uav: [f64; 2],
        p: &PlantParams,
    ) -> Coords {
        let inv_schur = self.inv_schur(q[idx::D_M] - p.h, q[idx::D_E]);
        body_frame_solve_sc(s, c, q, q_dot, u, &PointLoads { effector, uav }, p, &self.pivots, inv_schur)
    }

    /// [`BodyFrameSolver::accelerations_normal`] with `(sin theta, cos theta)` given: the same
    /// numbers.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn accelerations_normal_sc(
        &self,
        s: f64,
        c: f64,
        q: &Coords,
        q_dot: &Coords,
        u: &Input,
        f_c: f64,
        p: &PlantParams,
    ) -> Coords {
        let inv_schur = self.inv_schur(q[idx::D_M] - p.h, q[idx::D_E]);
        body_frame_solve_sc(s, c, q, q_dot, u, &NormalForce(f_c), p, &self.pivots, inv_schur)
    }

    /// [`BodyFrameSolver::accelerations`] with the wall's normal force `f_c` \[N\] (pushing the end
    /// effector in -x) as the only load: the same numbers as `effector = [-f_c, 0]`, `uav = 0`,
    /// with the load terms of the general case left out of the step's critical chain.
    #[inline]
    pub fn accelerations_normal(&self, q: &Coords, q_dot: &Coords, u: &Input, f_c: f64, p: &PlantParams) -> Coords {
        let inv_schur = self.inv_schur(q[idx::D_M] - p.h, q[idx::D_E]);
        body_frame_solve(q, q_dot, u, &NormalForce(f_c), p, &self.pivots, inv_schur)
    }
}

/// The body-frame right-hand side and the closed-form elimination of [`accelerations`], given
/// the reciprocal pivots and the reciprocal Schur complement at `q`.
#[inline(always)]
fn body_frame_solve(
    q: &Coords,
    q_dot: &Coords,
    u: &Input,
    loads: &impl LoadTerms<f64>,
    p: &PlantParams,
    piv: &Pivots,
    inv_schur: f64,
) -> Coords {
    let (s, c) = libm::sincos(q[idx::THETA]);
    body_frame_solve_sc(s, c, q, q_dot, u, loads, p, piv, inv_schur)
}

/// [`body_frame_solve`] with `(sin theta, cos theta)` given: [`body_frame_solve_of`] over `f64`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn body_frame_solve_sc(
    s: f64,
    c: f64,
    q: &Coords,
    q_dot: &Coords,
    u: &Input,
    loads: &impl LoadTerms<f64>,
    p: &PlantParams,
    piv: &Pivots,
    inv_schur: f64,
) -> Coords {
    let u = [u.thrust, u.flap, u.f_m, u.f_e];
    let qdd = body_frame_solve_of(s, c, &(*q).into(), &(*q_dot).into(), &u, loads, &BodyConsts::of(p), piv, inv_schur);
    Coords::from(qdd)
}

/// The plant parameters the closed-form solve reads, over a scalar `V` (`f64`, or one plant a
/// lane): [`PlantParams`]' fields of the same names and units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyConsts<V = f64> {
    /// Arm offset r along the body x axis \[m\].
    pub r: V,
    /// Arm offset h \[m\].
    pub h: V,
    /// Flap lever c \[m\].
    pub c: V,
    /// UAV mass M \[kg\].
    pub uav_mass: V,
    /// Link mass m_m \[kg\].
    pub link_mass: V,
    /// End-effector mass m_e \[kg\].
    pub effector_mass: V,
    /// Gravity g [m/s^2].
    pub gravity: V,
    /// Damping of `[x, y, theta, d_m, d_e]` (D, eq. 3).
    pub damping: [V; 5],
}

impl BodyConsts {
    /// The solve's parameters of `p`.
    #[inline(always)]
    pub fn of(p: &PlantParams) -> Self {
        Self {
            r: p.r,
            h: p.h,
            c: p.c,
            uav_mass: p.uav_mass,
            link_mass: p.link_mass,
            effector_mass: p.effector_mass,
            gravity: p.gravity,
            damping: p.damping,
        }
    }
}

/// The body-frame right-hand side and the closed-form elimination of [`accelerations`] (which
/// documents the method) over a scalar `V`: `q_ddot` from `(sin theta, cos theta)`, `q`, `q_dot`,
/// `u = [T, F, f_m, f_e]` \[N\], the loads' body-frame terms, the parameters, the reciprocal
/// pivots and the reciprocal Schur complement at `q`. The one source of the full model's
/// dynamics for the scalar path (`V = f64`) and the batched plant ([`crate::planar::lanes`]):
/// a lane performs the scalar operations of its trajectory, in the same order.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn body_frame_solve_of<V: Real>(
    s: V,
    c: V,
    q: &[V; 5],
    q_dot: &[V; 5],
    u: &[V; 4],
    loads: &impl LoadTerms<V>,
    p: &BodyConsts<V>,
    piv: &Pivots<V>,
    inv_schur: V,
) -> [V; 5] {
    let (mm, me) = (p.link_mass, p.effector_mass);
    let a = q[idx::D_M] - p.h;
    let b = p.r + q[idx::D_E];
    let ma = mm + me;
    let mt = p.uav_mass + ma;
    let bn = mm * p.r + me * b;
    let (xd, yd, thd, ad, ld) = (q_dot[0], q_dot[1], q_dot[idx::THETA], q_dot[idx::D_M], q_dot[idx::D_E]);
    let g = p.gravity;
    let d = &p.damping;
    let two = V::splat(2.0);

    // Velocity-product accelerations in the body frame: O_m (l = r, l_dot = 0), O_e (l = b).
    let thd2 = thd * thd;
    let gm_t = -thd2 * p.r - two * thd * ad;
    let gm_n = -thd2 * a;
    let ge_t = -thd2 * b - two * thd * ad;
    let ge_n = -thd2 * a + two * thd * ld;

    // Generalized loads (module doc, "Loads"): J_e^T F_e + J_b^T F_b, the x, y rows in body axes.
    // With F_e = [-f_c, 0], F_b = 0 every term is bit for bit the paper's normal-force term
    // (-C f_c, S f_c, f_c (S b + C a)): negation and adding a zero are exact.
    let [w_t, w_n, fe_t, fe_n, fe_th] = loads.terms(s, c, a, b);

    // Right-hand side xi - C q_dot - G, rows (t, n, theta, d_m, d_e); u = [T, F, f_m, f_e].
    let (dx, dy) = (d[idx::X] * xd, d[idx::Y] * yd);
    let r_t = u[1] - (c * dx + s * dy) + w_t - (mm * gm_t + me * ge_t) - g * mt * s;
    let r_n = u[0] - (c * dy - s * dx) + w_n - (mm * gm_n + me * ge_n) - g * mt * c;
    let r_th = p.c * u[1] - d[idx::THETA] * thd + fe_th
        - (mm * (p.r * gm_n - a * gm_t) + me * (b * ge_n - a * ge_t))
        - g * (c * bn - ma * a * s);
    let r_dm = u[2] - d[idx::D_M] * ad + fe_n - (mm * gm_n + me * ge_n) - g * ma * c;
    let r_de = u[3] - d[idx::D_E] * ld + fe_t - me * ge_t - g * me * s;

    // Eliminate the two 2x2 blocks: z = A^-1 r, y = A^-1 (theta column).
    let z_t = (r_t - r_de) * piv.inv_m_plus_mm;
    let z_de = r_de * piv.inv_me - z_t;
    let z_n = (r_n - r_dm) * piv.inv_m;
    let z_dm = r_dm * piv.inv_ma - z_n;
    let y_t = -mm * a * piv.inv_m_plus_mm;
    let y_de = -a - y_t;
    let y_dm = bn * piv.inv_ma;
    // theta row: (theta column) . z + schur theta_ddot = r_th
    let bz = -ma * a * z_t + bn * (z_n + z_dm) - me * a * z_de;
    let thdd = (r_th - bz) * inv_schur;
    let a_t = z_t - y_t * thdd;
    let a_n = z_n;
    [c * a_t - s * a_n, s * a_t + c * a_n, thdd, z_dm - y_dm * thdd, z_de - y_de * thdd]
}

/// Generalized accelerations by the straightforward formulation: assemble `M(q)` from
/// `J^T J`, `C q_dot`, `G` and the loads' `J_e^T effector + J_b^T uav` in the inertial frame and
/// solve with a 5x5 Cholesky factorisation. Returns NaN when M(q) is not positive definite.
/// [`accelerations`] computes the same thing faster; this one is the reference (the test
/// oracle) it is checked against.
pub fn accelerations_cholesky(
    q: &Coords,
    q_dot: &Coords,
    u: &Input,
    effector: [f64; 2],
    uav: [f64; 2],
    p: &PlantParams,
) -> Coords {
    let t = Terms::new(q, p);
    let m = mass_matrix_of(&t, p);
    let rhs = generalized_forces_of(&t, q_dot, u, effector, uav, p) - coriolis_of(&t, q_dot, p) - gravity_of(&t, p);
    // M(q) is symmetric positive definite whenever M, m_e > 0 (tested): Cholesky is exact and cheap.
    match m.cholesky() {
        Some(ch) => ch.solve(&rhs),
        None => Coords::from_element(f64::NAN),
    }
}

/// Kinetic energy T(q, q_dot) \[J\], computed from the point velocities (not from M).
pub fn kinetic_energy(q: &Coords, q_dot: &Coords, p: &PlantParams) -> f64 {
    let t = Terms::new(q, p);
    let vb = Vector2::new(q_dot[0], q_dot[1]);
    let vm = t.jm * q_dot;
    let ve = t.je * q_dot;
    0.5 * (p.uav_mass * vb.norm_squared()
        + p.link_mass * vm.norm_squared()
        + p.effector_mass * ve.norm_squared()
        + pitch_inertia(p) * q_dot[idx::THETA] * q_dot[idx::THETA])
}

/// Potential energy U(q) = -g_0^T (M p_b + m_m p_m + m_e p_e) \[J\], g_0 = [0, -g].
pub fn potential_energy(q: &Coords, p: &PlantParams) -> f64 {
    let pm = crate::planar::kinematics::p_m(q, p.r, p.h);
    let pe = crate::planar::kinematics::p_e(q, p.r, p.h);
    p.gravity * (p.uav_mass * q[idx::Y] + p.link_mass * pm.y + p.effector_mass * pe.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planar::kinematics::{p_e, p_m};
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn params() -> PlantParams {
        PlantParams { h: 0.03, ..PlantParams::TABLE_I }
    }

    const NO_FORCE: [f64; 2] = [0.0; 2];

    /// The paper's load: the wall's normal force alone.
    fn normal(f_c: f64) -> [f64; 2] {
        [-f_c, 0.0]
    }

    /// Lagrangian computed from kinematics only: point velocities by central differences of the
    /// position functions along q_dot (exact for this purpose to O(eps^2)).
    fn lagrangian(q: &Coords, qd: &Coords, p: &PlantParams) -> f64 {
        let e = 1e-6;
        let vel = |f: &dyn Fn(&Coords) -> Vector2<f64>| (f(&(q + qd * e)) - f(&(q - qd * e))) / (2.0 * e);
        let vb = Vector2::new(qd[0], qd[1]);
        let vm = vel(&|x| p_m(x, p.r, p.h));
        let ve = vel(&|x| p_e(x, p.r, p.h));
        let t = 0.5
            * (p.uav_mass * vb.norm_squared()
                + p.link_mass * vm.norm_squared()
                + p.effector_mass * ve.norm_squared()
                + pitch_inertia(p) * qd[2] * qd[2]);
        t - potential_energy(q, p)
    }

    #[test]
    fn mass_matrix_matches_closed_form_entries() {
        let p = params();
        let q = Coords::new(0.2, 1.0, 0.6, 0.1, 0.2);
        let m = mass_matrix(&q, &p);
        let (s, c) = (q[2].sin(), q[2].cos());
        let (a, b) = (q[3] - p.h, p.r + q[4]);
        let (mm, me) = (p.link_mass, p.effector_mass);
        let ma = mm + me;
        let want = Matrix5::new(
            p.uav_mass + ma,
            0.0,
            -mm * (s * p.r + c * a) - me * (s * b + c * a),
            -ma * s,
            me * c,
            0.0,
            p.uav_mass + ma,
            mm * (c * p.r - s * a) + me * (c * b - s * a),
            ma * c,
            me * s,
            0.0,
            0.0,
            pitch_inertia(&p) + mm * (a * a + p.r * p.r) + me * (a * a + b * b),
            mm * p.r + me * b,
            -me * a,
            0.0,
            0.0,
            0.0,
            ma,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            me,
        );
        for i in 0..5 {
            for j in i..5 {
                assert_relative_eq!(m[(i, j)], want[(i, j)], epsilon = 1e-14);
                assert_relative_eq!(m[(j, i)], want[(i, j)], epsilon = 1e-14);
            }
        }
    }

    proptest! {
        #[test]
        fn mass_matrix_is_symmetric_positive_definite(
            th in -6.3f64..6.3, dm in -1.0f64..1.0, de in -1.0f64..1.0,
            x in -5.0f64..5.0, y in -5.0f64..5.0,
        ) {
            let p = params();
            let m = mass_matrix(&Coords::new(x, y, th, dm, de), &p);
            prop_assert!((m - m.transpose()).abs().max() < 1e-15);
            let eig = m.symmetric_eigenvalues();
            prop_assert!(eig.min() > 0.0, "eigenvalues {:?}", eig);
        }

        #[test]
        fn euler_lagrange_residual_vanishes(
            th in -3.0f64..3.0, dm in -0.5f64..0.5, de in -0.5f64..0.5,
            v in proptest::array::uniform5(-2.0f64..2.0),
        ) {
            // d/dt dL/dq_dot - dL/dq evaluated by finite differences of the Lagrangian along the
            // model's own motion must equal xi - (nothing else): M q_ddot + C q_dot + G = xi.
            let p = params();
            let q = Coords::new(0.1, 1.0, th, dm, de);
            let qd = Coords::from_row_slice(&v);
            let u = Input { thrust: 18.0, flap: 0.4, f_m: 1.0, f_e: -0.5 };
            let qdd = accelerations(&q, &qd, &u, NO_FORCE, NO_FORCE, &p);
            let xi = generalized_forces(&q, &qd, &u, NO_FORCE, NO_FORCE, &p);
            // L is quadratic in q_dot, so central differences in q_dot are exact for any step:
            // a large one keeps round-off out of the outer time derivative.
            let e = 1e-3;
            // p(t) = dL/dq_dot along q(t) = q + qd t + qdd t^2/2, q_dot(t) = qd + qdd t.
            let dl_dqd = |qq: &Coords, qqd: &Coords| {
                let mut g = Coords::zeros();
                for k in 0..5 {
                    let h = 0.5;
                    let mut a = *qqd; a[k] += h;
                    let mut b = *qqd; b[k] -= h;
                    g[k] = (lagrangian(qq, &a, &p) - lagrangian(qq, &b, &p)) / (2.0 * h);
                }
                g
            };
            let at = |t: f64| (q + qd * t + qdd * (0.5 * t * t), qd + qdd * t);
            let (q1, qd1) = at(e);
            let (q0, qd0) = at(-e);
            let ddt = (dl_dqd(&q1, &qd1) - dl_dqd(&q0, &qd0)) / (2.0 * e);
            let mut dl_dq = Coords::zeros();
            for k in 0..5 {
                let h = 1e-5;
                let mut a = q; a[k] += h;
                let mut b = q; b[k] -= h;
                dl_dq[k] = (lagrangian(&a, &qd, &p) - lagrangian(&b, &qd, &p)) / (2.0 * h);
            }
            let residual = ddt - dl_dq - xi;
            prop_assert!(residual.amax() < 1e-5 * (1.0 + xi.amax()), "residual {:?}", residual);
        }
    }

    proptest! {
        #[test]
        fn closed_form_solve_agrees_with_the_cholesky_formulation(
            th in -7.0f64..7.0, dm in -0.6f64..0.6, de in -0.6f64..0.6,
            x in -3.0f64..3.0, y in -3.0f64..3.0,
            v in proptest::array::uniform5(-5.0f64..5.0),
            uin in proptest::array::uniform4(-30.0f64..30.0),
            f_c in 0.0f64..50.0,
            f_t in -20.0f64..20.0,
            push in proptest::array::uniform2(-20.0f64..20.0),
            wind in proptest::array::uniform2(-20.0f64..20.0),
            damping in proptest::array::uniform5(0.0f64..2.0),
            masses in proptest::array::uniform3(0.0f64..1.0),
            geometry in proptest::array::uniform3(-0.3f64..0.3),
        ) {
            // Random states, inputs, loads and parameters (link mass down to 0; h and d_m - h
            // non-zero). The end-effector force is the wall's normal force, friction and a push.
            let p = PlantParams {
                uav_mass: 0.5 + 3.0 * masses[0],
                link_mass: 0.2 * masses[1],
                effector_mass: 0.01 + 0.5 * masses[2],
                r: geometry[0],
                h: geometry[1],
                c: 0.2 + geometry[2],
                damping,
                ..PlantParams::TABLE_I
            };
            let q = Coords::new(x, y, th, dm, de);
            let qd = Coords::from_row_slice(&v);
            let u = Input::from_array(uin);
            let fe = [-f_c + push[0], f_t + push[1]];
            let fast = accelerations(&q, &qd, &u, fe, wind, &p);
            let reference = accelerations_cholesky(&q, &qd, &u, fe, wind, &p);
            let err = (fast - reference).amax() / reference.amax().max(1.0);
            prop_assert!(err < 1e-12, "relative difference {err:e}: {fast:?} vs {reference:?}");
            let solver = BodyFrameSolver::new(&p).expect("valid parameters");
            let prebuilt = solver.accelerations(&q, &qd, &u, fe, wind, &p);
            let err = (prebuilt - reference).amax() / reference.amax().max(1.0);
            prop_assert!(err < 1e-12, "prebuilt solver: relative difference {err:e}");
            // Each load alone, so no term can hide behind another.
            for (fe, fu) in [([push[0], 0.0], NO_FORCE), ([0.0, f_t], NO_FORCE), (NO_FORCE, [wind[0], 0.0]), (NO_FORCE, [0.0, wind[1]])] {
                let fast = solver.accelerations(&q, &qd, &u, fe, fu, &p);
                let reference = accelerations_cholesky(&q, &qd, &u, fe, fu, &p);
                let err = (fast - reference).amax() / reference.amax().max(1.0);
                prop_assert!(err < 1e-12, "{fe:?}, {fu:?}: relative difference {err:e}");
            }
        }
    }

    #[test]
    fn fused_wall_form_agrees_with_separate_evaluation() {
        let p = params();
        let u = Input { thrust: 18.0, flap: 0.4, f_m: 1.0, f_e: -0.5 };
        let qd = Coords::new(0.3, -0.2, 0.9, 0.5, -0.4);
        let kv = |d: f64, dd: f64| if d > 0.0 { (1000.0 * d + 10.0 * dd).max(0.0) } else { 0.0 };
        for i in 0..50 {
            let t = i as f64 / 50.0;
            let q = Coords::new(0.75, 1.0, -0.3 + 0.6 * t, 0.02, 0.15 + 0.1 * t);
            let (xe, _, xe_dot) = crate::planar::kinematics::effector_x_and_rate(&q, &qd, p.r, p.h);
            let f_c = kv(xe - 1.1, xe_dot);
            let (qdd, f) = accelerations_with_wall(&q, &qd, &u, 1.1, kv, &p);
            assert_eq!(f, f_c);
            let reference = accelerations_cholesky(&q, &qd, &u, normal(f_c), NO_FORCE, &p);
            assert!((qdd - reference).amax() <= 1e-12 * reference.amax(), "{qdd:?} vs {reference:?}");
        }
    }

    #[test]
    fn closed_form_solve_agrees_at_the_default_parameters() {
        // The shipped parameters, over a sweep of attitudes and arm strokes, to round-off.
        let p = PlantParams::TABLE_I;
        let u = Input { thrust: 18.0, flap: 0.4, f_m: 1.0, f_e: -0.5 };
        let qd = Coords::new(0.3, -0.2, 0.9, 0.5, -0.4);
        for i in 0..200 {
            let t = i as f64 / 200.0;
            let q = Coords::new(0.1, 1.0, -3.2 + 6.4 * t, -0.2 + 0.4 * t, 0.3 - 0.35 * t);
            let (fe, fu) = ([-3.0 * t, 0.5 - t], [1.0 - 2.0 * t, 0.3 * t]);
            let fast = accelerations(&q, &qd, &u, fe, fu, &p);
            let reference = accelerations_cholesky(&q, &qd, &u, fe, fu, &p);
            assert!((fast - reference).amax() <= 1e-12 * reference.amax(), "{fast:?} vs {reference:?}");
        }
    }

    #[test]
    fn closed_form_solve_falls_back_outside_its_assumptions() {
        // A zero effector mass makes M(q) singular: both formulations report NaN.
        let p = PlantParams { effector_mass: 0.0, ..PlantParams::TABLE_I };
        let q = Coords::new(0.0, 1.0, 0.2, 0.0, 0.05);
        let qdd = accelerations(&q, &Coords::zeros(), &Input::default(), [-1.0, 0.5], [0.2, 0.0], &p);
        assert!(qdd.iter().all(|v| v.is_nan()), "{qdd:?}");
        assert!(BodyFrameSolver::new(&p).is_none());
        // Masses and inertias in units of 1e60 kg overflow the shared denominator: separate
        // divisions are used, and the accelerations are those of the same system in kg.
        let k = 1e60;
        let t = PlantParams::TABLE_I;
        let heavy = PlantParams {
            uav_mass: t.uav_mass * k,
            link_mass: t.link_mass * k,
            effector_mass: t.effector_mass * k,
            uav_inertia: t.uav_inertia * k,
            link_inertia: t.link_inertia * k,
            effector_inertia: t.effector_inertia * k,
            ..t
        };
        let u = Input { thrust: 18.0, flap: 0.4, f_m: 1.0, f_e: -0.5 };
        let scaled = Input { thrust: u.thrust * k, flap: u.flap * k, f_m: u.f_m * k, f_e: u.f_e * k };
        let qd = Coords::new(0.1, 0.0, 0.2, 0.0, 0.1);
        let (fe, fu) = ([-1.0, 0.5], [0.2, -0.3]);
        let fast = accelerations(&q, &qd, &scaled, fe.map(|f| f * k), fu.map(|f| f * k), &heavy);
        let reference = accelerations_cholesky(&q, &qd, &u, fe, fu, &t);
        assert!((fast - reference).amax() <= 1e-12 * reference.amax(), "{fast:?} vs {reference:?}");
    }

    #[test]
    fn kinetic_energy_is_half_qdot_m_qdot() {
        let p = params();
        let q = Coords::new(0.1, 1.0, -0.4, 0.1, 0.3);
        let qd = Coords::new(0.3, -0.2, 0.9, 0.5, -0.4);
        let m = mass_matrix(&q, &p);
        assert_relative_eq!(kinetic_energy(&q, &qd, &p), 0.5 * (qd.transpose() * m * qd)[0], epsilon = 1e-13);
    }

    #[test]
    fn contact_force_enters_through_the_jacobian_transpose() {
        let p = params();
        let q = Coords::new(0.1, 1.0, 0.3, 0.05, 0.2);
        let qd = Coords::zeros();
        let u = Input::default();
        let with = generalized_forces(&q, &qd, &u, normal(2.0), NO_FORCE, &p);
        let without = generalized_forces(&q, &qd, &u, NO_FORCE, NO_FORCE, &p);
        let j = crate::planar::kinematics::jacobian(&q, p.r, p.h);
        let want = -(j.transpose() * nalgebra::Vector3::new(2.0, 0.0, 0.0));
        assert_relative_eq!(with - without, want, epsilon = 1e-14);
        // A push in -x: the UAV is pushed back, and the d_e joint (aligned with x at theta = 0) too.
        assert!(want[0] < 0.0);
    }

    /// Every fast path at once: the per-evaluation closed form and the prebuilt solver.
    fn fast_paths(q: &Coords, qd: &Coords, u: &Input, fe: [f64; 2], fu: [f64; 2], p: &PlantParams) -> [Coords; 2] {
        let solver = BodyFrameSolver::new(p).expect("valid parameters");
        [accelerations(q, qd, u, fe, fu, p), solver.accelerations(q, qd, u, fe, fu, p)]
    }

    /// Accelerations of the three points (c.g., O_m, O_e) for given q_ddot [m/s^2].
    fn point_accelerations(q: &Coords, qd: &Coords, qdd: &Coords, p: &PlantParams) -> [Vector2<f64>; 3] {
        let t = Terms::new(q, p);
        let gm = point_bias_acceleration(&t.f, p.r, 0.0, qd[3], qd[2]);
        let ge = point_bias_acceleration(&t.f, t.f.b, qd[4], qd[3], qd[2]);
        [Vector2::new(qdd[0], qdd[1]), t.jm * qdd + gm, t.je * qdd + ge]
    }

    fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
        a.x * b.y - a.y * b.x
    }

    #[test]
    fn a_force_at_the_cg_alone_is_the_rate_of_total_momentum() {
        // Free body, u = 0, gravity 0, no damping, at rest and moving: internal forces cancel, so
        // sum_i m_i p_i_ddot = F exactly as for a single particle of the total mass.
        let p = PlantParams { gravity: 0.0, damping: [0.0; 5], ..params() };
        let q = Coords::new(0.1, 1.0, 0.4, 0.1, 0.2);
        let f = [0.7, -0.3];
        for qd in [Coords::zeros(), Coords::new(0.3, -0.2, 0.9, 0.5, -0.4)] {
            for qdd in fast_paths(&q, &qd, &Input::default(), NO_FORCE, f, &p) {
                let [ab, am, ae] = point_accelerations(&q, &qd, &qdd, &p);
                let momentum_rate = ab * p.uav_mass + am * p.link_mass + ae * p.effector_mass;
                assert_relative_eq!(momentum_rate, Vector2::new(f[0], f[1]), epsilon = 1e-13);
            }
        }
    }

    #[test]
    fn external_forces_obey_newtons_laws_for_the_whole_system() {
        // With no input and no damping, the system's total momentum and its angular momentum about
        // the inertial origin change only by the external forces and their moments:
        // sum_i m_i p_i_ddot = F_b + F_e - M_t g e_y and
        // sum_i m_i p_i x p_i_ddot + I_theta theta_ddot = p_b x F_b + p_e x F_e + sum_i p_i x (-m_i g e_y).
        let p = PlantParams { damping: [0.0; 5], ..params() };
        let q = Coords::new(0.1, 1.0, 0.4, 0.1, 0.2);
        let qd = Coords::new(0.3, -0.2, 0.9, 0.5, -0.4);
        let (fu, fe) = ([0.7, -0.3], [-1.5, 0.4]);
        let (fu_v, fe_v) = (Vector2::new(fu[0], fu[1]), Vector2::new(fe[0], fe[1]));
        let pos = [Vector2::new(q[0], q[1]), p_m(&q, p.r, p.h), p_e(&q, p.r, p.h)];
        let masses = [p.uav_mass, p.link_mass, p.effector_mass];
        let weight = |m: f64| Vector2::new(0.0, -m * p.gravity);
        for qdd in fast_paths(&q, &qd, &Input::default(), fe, fu, &p) {
            let acc = point_accelerations(&q, &qd, &qdd, &p);
            let momentum_rate: Vector2<f64> = (0..3).map(|i| acc[i] * masses[i]).sum();
            let want = fu_v + fe_v + weight(p.total_mass());
            assert_relative_eq!(momentum_rate, want, epsilon = 1e-12);
            let angular_rate: f64 =
                (0..3).map(|i| masses[i] * cross(pos[i], acc[i])).sum::<f64>() + pitch_inertia(&p) * qdd[2];
            let moment = cross(pos[0], fu_v)
                + cross(pos[2], fe_v)
                + (0..3).map(|i| cross(pos[i], weight(masses[i]))).sum::<f64>();
            assert_relative_eq!(angular_rate, moment, epsilon = 1e-12);
        }
    }

    #[test]
    fn a_push_along_the_lever_through_the_cg_is_balanced_by_the_arm_and_a_cg_force() {
        // Gravity 0, at rest. A force F_e on the end effector along p_e - p_b (no moment about the
        // UAV c.g.), held by the arm joints (f_e = -t . F_e, f_m = -n . F_e) and cancelled at the
        // c.g. (F_b = -F_e): every generalized force is zero, so the system stays at rest.
        let p = PlantParams { gravity: 0.0, ..params() };
        for (th, dm, de) in [(0.4, 0.1, 0.2), (-1.1, -0.05, 0.35), (2.5, 0.3, -0.1)] {
            let q = Coords::new(0.1, 1.0, th, dm, de);
            let lever = p_e(&q, p.r, p.h) - Vector2::new(q[0], q[1]);
            let fe_v = lever.normalize() * 2.5;
            let (s, c) = (th.sin(), th.cos());
            let (t, n) = (Vector2::new(c, s), Vector2::new(-s, c));
            let u = Input { thrust: 0.0, flap: 0.0, f_m: -n.dot(&fe_v), f_e: -t.dot(&fe_v) };
            for qdd in fast_paths(&q, &Coords::zeros(), &u, [fe_v.x, fe_v.y], [-fe_v.x, -fe_v.y], &p) {
                assert!(qdd.amax() < 1e-14, "{qdd:?}");
            }
            // Without the c.g. force the push is unbalanced: the momentum rate is F_e.
            let qdd = fast_paths(&q, &Coords::zeros(), &u, [fe_v.x, fe_v.y], NO_FORCE, &p)[0];
            let [ab, am, ae] = point_accelerations(&q, &Coords::zeros(), &qdd, &p);
            let momentum_rate = ab * p.uav_mass + am * p.link_mass + ae * p.effector_mass;
            assert_relative_eq!(momentum_rate, fe_v, epsilon = 1e-13);
        }
    }
}
