//! The full Lagrangian model of Sec. II-B, eq. (3).
//!
//! ## Derivation (so a reader can check it)
//! The system is three point masses plus rigid-body pitch inertia, all rotating with theta:
//! the UAV (mass M at p_b = [x, y]), the link (m_m at O_m) and the end effector (m_e at O_e),
//! with `T = 1/2 sum_i m_i |p_i_dot|^2 + 1/2 (J_uav + J_m + J_e) theta_dot^2` and
//! `U = g (M y + m_m y_m + m_e y_e)` (g_0 = [0, -g]).
//! Writing each point velocity as `p_i_dot = J_i(q) q_dot` (see [`crate::kinematics`]),
//! `d/dt dL/dq_dot - dL/dq = sum_i m_i J_i^T (J_i q_ddot + J_i_dot q_dot) + I_theta e_3 theta_ddot + dU/dq`,
//! the standard identity for a point mass (d'Alembert in generalized coordinates). Hence
//!
//! `M(q) q_ddot + C(q, q_dot) q_dot + G(q) = xi`, with
//! - `M(q) = diag(M, M, I_theta, 0, 0) + m_m J_m^T J_m + m_e J_e^T J_e`, `I_theta = J_uav + J_m + J_e`;
//! - `C(q, q_dot) q_dot = m_m J_m^T gamma_m + m_e J_e^T gamma_e`, `gamma_i = J_i_dot q_dot`;
//! - `G(q) = g (M e_2 + m_m J_m^T e_2 + m_e J_e^T e_2)`, e_2 the inertial vertical;
//! - `xi = U(q) u - D q_dot + J(q)^T [-f_c, 0, 0]^T` (f_c >= 0 pushes the end effector in -x).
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

use crate::kinematics::{point_bias_acceleration, point_jacobian, Frame};
use crate::params::PlantParams;
use crate::{idx, Coords, Input};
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

/// Generalized forces xi = U(q) u - D q_dot + J(q)^T [-f_c, 0, 0]^T [N, N m].
pub fn generalized_forces(q: &Coords, q_dot: &Coords, u: &Input, f_c: f64, p: &PlantParams) -> Coords {
    let t = Terms::new(q, p);
    generalized_forces_of(&t, q_dot, u, f_c, p)
}

fn generalized_forces_of(t: &Terms, q_dot: &Coords, u: &Input, f_c: f64, p: &PlantParams) -> Coords {
    let (s, c) = (t.f.s, t.f.c);
    let mut xi = Coords::new(-s * u.thrust + c * u.flap, c * u.thrust + s * u.flap, p.c * u.flap, u.f_m, u.f_e);
    for k in 0..5 {
        xi[k] -= p.damping[k] * q_dot[k];
    }
    // J(q)^T [-f_c, 0, 0]: only the first row of J (the x-row of J_e) contributes.
    for k in 0..5 {
        xi[k] -= f_c * t.je[(0, k)];
    }
    xi
}

/// Generalized accelerations q_ddot = M(q)^{-1} (xi - C q_dot - G) of the full model.
pub fn accelerations(q: &Coords, q_dot: &Coords, u: &Input, f_c: f64, p: &PlantParams) -> Coords {
    accelerations_loaded(q, q_dot, u, [-f_c, 0.0], [0.0, 0.0], p)
}

/// Generalized accelerations with an inertial force `effector_force` on the end effector (the
/// wall's `[-f_c, f_t]` plus any disturbance) and `uav_force` at the UAV c.g. [N]:
/// `xi = U(q) u - D q_dot + J_e(q)^T effector_force + [uav_force; 0; 0; 0]`.
pub fn accelerations_loaded(
    q: &Coords,
    q_dot: &Coords,
    u: &Input,
    effector_force: [f64; 2],
    uav_force: [f64; 2],
    p: &PlantParams,
) -> Coords {
    let t = Terms::new(q, p);
    let m = mass_matrix_of(&t, p);
    let mut xi = generalized_forces_of(&t, q_dot, u, 0.0, p);
    xi += t.je.transpose() * Vector2::new(effector_force[0], effector_force[1]);
    xi[idx::X] += uav_force[0];
    xi[idx::Y] += uav_force[1];
    let rhs = xi - coriolis_of(&t, q_dot, p) - gravity_of(&t, p);
    // M(q) is symmetric positive definite whenever M, m_e > 0 (tested): Cholesky is exact and cheap.
    match m.cholesky() {
        Some(ch) => ch.solve(&rhs),
        None => Coords::from_element(f64::NAN),
    }
}

/// Kinetic energy T(q, q_dot) [J], computed from the point velocities (not from M).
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

/// Potential energy U(q) = -g_0^T (M p_b + m_m p_m + m_e p_e) [J], g_0 = [0, -g].
pub fn potential_energy(q: &Coords, p: &PlantParams) -> f64 {
    let pm = crate::kinematics::p_m(q, p.r, p.h);
    let pe = crate::kinematics::p_e(q, p.r, p.h);
    p.gravity * (p.uav_mass * q[idx::Y] + p.link_mass * pm.y + p.effector_mass * pe.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{p_e, p_m};
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn params() -> PlantParams {
        PlantParams { h: 0.03, ..PlantParams::TABLE_I }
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
            let qdd = accelerations(&q, &qd, &u, 0.0, &p);
            let xi = generalized_forces(&q, &qd, &u, 0.0, &p);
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
        let with = generalized_forces(&q, &qd, &u, 2.0, &p);
        let without = generalized_forces(&q, &qd, &u, 0.0, &p);
        let j = crate::kinematics::jacobian(&q, p.r, p.h);
        let want = -(j.transpose() * nalgebra::Vector3::new(2.0, 0.0, 0.0));
        assert_relative_eq!(with - without, want, epsilon = 1e-14);
        // A push in -x: the UAV is pushed back, and the d_e joint (aligned with x at theta = 0) too.
        assert!(want[0] < 0.0);
    }

    #[test]
    fn external_forces_obey_newtons_law_for_the_whole_system() {
        // With no input, the system's total momentum changes only by the external forces:
        // sum_i m_i p_i_ddot = F_uav + F_effector - M_t g e_y (internal forces cancel).
        let p = params();
        let q = Coords::new(0.1, 1.0, 0.4, 0.1, 0.2);
        let qd = Coords::new(0.3, -0.2, 0.9, 0.5, -0.4);
        let (fu, fe) = ([0.7, -0.3], [-1.5, 0.4]);
        let qdd = accelerations_loaded(&q, &qd, &Input::default(), fe, fu, &p);
        let t = Terms::new(&q, &p);
        let gm = point_bias_acceleration(&t.f, p.r, 0.0, qd[3], qd[2]);
        let ge = point_bias_acceleration(&t.f, t.f.b, qd[4], qd[3], qd[2]);
        let ab = Vector2::new(qdd[0], qdd[1]);
        let am = t.jm * qdd + gm;
        let ae = t.je * qdd + ge;
        let momentum_rate = ab * p.uav_mass + am * p.link_mass + ae * p.effector_mass;
        let want = Vector2::new(fu[0] + fe[0], fu[1] + fe[1] - p.total_mass() * p.gravity);
        assert_relative_eq!(momentum_rate, want, epsilon = 1e-12);
    }
}
