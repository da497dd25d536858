//! The approximated model of Sec. II-C, eqs. (4)-(6), exactly as printed.
//!
//! It neglects the link mass m_m, the inertias J_m, J_e, the damping D and the flap's small-body
//! force on the position dynamics (the paper's Remark). `m` is the end-effector mass m_e.
//!
//! - eq. (4): `m [d_e_ddot, d_m_ddot] = [f_e, f_m] - R(theta)^T [f_c, m g]`
//! - eq. (5): `M [x_ddot, y_ddot] = -R(theta) [f_e, f_m] + R(theta) [0, T] - [0, M g]`
//! - eq. (6): `J_uav theta_ddot = tau + (d_m - h) f_e - (r + d_e) f_m`, `tau = F c`
//!
//! f_c >= 0 pushes the end effector in -x (docs/paper-notes.md); in this model it acts on the arm joints
//! only, the UAV feels it through the arm forces f_e, f_m.

use crate::params::PlantParams;
use crate::planar::{idx, Coords, Input};

/// Generalized accelerations `[x, y, theta, d_m, d_e]_ddot` of eqs. (4)-(6), with `effector` the
/// total inertial force on the end effector (eq. 4 has the wall's `[-f_c, 0]`; friction and
/// external pushes add to it) and `uav` an external force at the UAV c.g., both \[N\]:
/// `m d_ddot = f + R^T (effector - [0, m g])`, `M p_ddot = (eq. 5) + uav`.
///
/// In this model the end-effector force acts on the arm joints only (the UAV feels it through
/// the arm forces f_e, f_m). One `sincos` and three divisions (the reciprocal masses and inertia,
/// independent of the state, so they overlap with the trigonometry). With `effector = [-f_c, 0]`
/// and `uav = 0` the operations are those of eq. (4) as printed, `-R^T [f_c, m g]`.
#[inline]
pub fn accelerations(q: &Coords, u: &Input, effector: [f64; 2], uav: [f64; 2], p: &PlantParams) -> Coords {
    let (s, c) = libm::sincos(q[idx::THETA]);
    accelerations_sc(s, c, q, u, effector, uav, p)
}

/// [`accelerations`] with `(sin theta, cos theta)` given (the plant shares them with the contact
/// kinematics): the same numbers.
#[inline(always)]
pub fn accelerations_sc(
    s: f64,
    c: f64,
    q: &Coords,
    u: &Input,
    effector: [f64; 2],
    uav: [f64; 2],
    p: &PlantParams,
) -> Coords {
    let m = p.effector_mass;
    let (inv_m, inv_big_m, inv_j) = (1.0 / m, 1.0 / p.uav_mass, 1.0 / p.uav_inertia);
    let mg = m * p.gravity;
    // eq. (4): -R^T [-F_x, m g - F_y] = -[C (-F_x) + S (m g - F_y), -S (-F_x) + C (m g - F_y)]
    let (nx, ny) = (-effector[0], mg - effector[1]);
    let dde = (u.f_e - (c * nx + s * ny)) * inv_m;
    let ddm = (u.f_m - (-s * nx + c * ny)) * inv_m;
    // eq. (5): R [-f_e, T - f_m] - [0, M g], plus the c.g. force
    let (vx, vy) = (-u.f_e, u.thrust - u.f_m);
    let ddx = (c * vx - s * vy + uav[0]) * inv_big_m;
    let ddy = (s * vx + c * vy + uav[1]) * inv_big_m - p.gravity;
    // eq. (6)
    let tau = u.flap * p.c;
    let ddth = (tau + (q[idx::D_M] - p.h) * u.f_e - (p.r + q[idx::D_E]) * u.f_m) * inv_j;
    Coords::new(ddx, ddy, ddth, ddm, dde)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn static_hover_is_an_equilibrium() {
        // Arm holds the effector (f_m = m g), thrust carries everything: T = (M + m) g.
        let p = PlantParams::TABLE_I;
        let m = p.effector_mass;
        let q = Coords::new(0.0, 1.0, 0.0, 0.0, 0.05);
        let u = Input { thrust: (p.uav_mass + m) * p.gravity, flap: 0.0, f_m: m * p.gravity, f_e: 0.0 };
        let a = accelerations(&q, &u, [0.0; 2], [0.0; 2], &p);
        // the torque (r + d_e) m g must be balanced by the flap: F c = (r + d_e) f_m
        let flap = (p.r + q[4]) * u.f_m / p.c;
        let a2 = accelerations(&q, &Input { flap, ..u }, [0.0; 2], [0.0; 2], &p);
        assert!(a[2] < 0.0);
        assert_relative_eq!(a2, Coords::zeros(), epsilon = 1e-12);
    }

    #[test]
    fn contact_force_pushes_the_effector_back() {
        let p = PlantParams::TABLE_I;
        let q = Coords::new(0.0, 1.0, 0.0, 0.0, 0.05);
        let u = Input::default();
        let a = accelerations(&q, &u, [-1.0, 0.0], [0.0; 2], &p) - accelerations(&q, &u, [0.0; 2], [0.0; 2], &p);
        assert_relative_eq!(a[4], -1.0 / p.effector_mass, epsilon = 1e-12);
    }

    #[test]
    fn loads_enter_as_forces_on_the_effector_and_the_uav() {
        // The effector force moves the arm joints by R^T F / m; the c.g. force the UAV by F / M.
        let p = PlantParams::TABLE_I;
        let q = Coords::new(0.0, 1.0, 0.3, 0.02, 0.1);
        let u = Input { thrust: 18.0, flap: 0.4, f_m: 1.0, f_e: -0.5 };
        let base = accelerations(&q, &u, [0.0; 2], [0.0; 2], &p);
        let (fe, fu) = ([-1.5, 0.7], [0.4, -0.9]);
        let d = accelerations(&q, &u, fe, fu, &p) - base;
        let (s, c) = (q[2].sin(), q[2].cos());
        let m = p.effector_mass;
        assert_relative_eq!(d[4], (c * fe[0] + s * fe[1]) / m, epsilon = 1e-12);
        assert_relative_eq!(d[3], (-s * fe[0] + c * fe[1]) / m, epsilon = 1e-12);
        assert_relative_eq!(d[0], fu[0] / p.uav_mass, epsilon = 1e-12);
        assert_relative_eq!(d[1], fu[1] / p.uav_mass, epsilon = 1e-12);
        assert_eq!(d[2], 0.0);
    }
}
