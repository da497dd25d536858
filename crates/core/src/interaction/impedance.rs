//! `impedance`: Cartesian impedance of the end effector, realised through the arm joints; the UAV
//! keeps the paper's position law, thrust vectoring and attitude law.
//!
//! The paper's arm law (eqs. 7-9) regulates the joint coordinates `d_e`, `d_m`: the force on the
//! wall then depends on where the UAV is (a UAV offset of 7.8 cm in docking.toml is a 7.8 cm
//! change of the effector's inertial position). This law regulates the effector's *inertial*
//! position instead, as a spring-damper of stiffness `K` and damping `D` about a set point:
//!
//! ```text
//! p_e*  = [x* + r + d_e*,  y* + d_m* - h]              set point: the references at theta = 0
//! e     = p_e* - p_e,   e_dot = p_e*' - J_e(q) q_dot   p_e, J_e: Sec. II-A (kinematics)
//! F     = m p_e*'' + sigma_L(K e + D e_dot)            Cartesian force [N], sigma_L: clamp to [-L, L]
//! [f_e, f_m] = R(theta)^T (F + [0, m g])               through the arm Jacobian, with eq. (7)'s
//!                                                     gravity compensation R^T [0, m g]
//! ```
//!
//! The arm's Jacobian with respect to `(d_e, d_m)` is `[t n] = R(theta)` (the joints move the
//! effector along the body axes), so `R^T F` are the joint forces that put the Cartesian force `F`
//! on the effector. `m` is the nominal effector mass (`[controller.model] effector_mass`), `r`, `h`
//! the nominal geometry. The commanded `[f_e, f_m]` go through [`PaperLaws::cascade`] (eq. 16 uses
//! the forces actually applied), so the UAV compensates their reaction as in the paper.
//!
//! ## Steady contact force
//! At rest in contact with a frictionless wall, the effector's balance along `t` and the
//! link-plus-effector balance along `n` give `F_x = f_c - S C m_l g` (`m_l` the link mass the law
//! does not compensate; 11 mN at scenarios/impedance.toml's steady attitude theta = -0.11): the contact force is the
//! law's spring force `K (x_e* - x_e)` at the measured effector position, whatever the UAV's
//! offset (as long as the arm can reach). Against a wall of stiffness `k_w`, `x_e = x_wall +
//! delta` with `k_w delta = K (x_e* - x_wall - delta)`: the springs are in series,
//! `f_c = K k_w / (K + k_w) (x_e* - x_wall)`, and `f_c -> K (x_e* - x_wall)` for a stiff wall. The
//! tests check both on the full model (crates/sim/tests/interaction_impedance.rs).
//!
//! ## Assumptions
//! - The wall is along the inertial y axis (its normal is x) and `theta* = 0`: the set point is
//!   built from the references with a level body. The UAV's attitude enters only through the
//!   measured `theta` in `R(theta)` and `p_e`.
//! - The effector mass is known (feed-forward and gravity compensation); the inertia is not shaped
//!   (the apparent mass stays `m`), so no force sensor is needed.
//!
//! ## What it does to Props. 1-3
//! Prop. 1's bound becomes `m g + m |p_e*''|_inf + sqrt(2) L` (`L` = `impedance.force_limit`
//! plays eq. (9)'s `lambda_2^m`): the arm forces stay bounded whatever the contact does, which is
//! what Props. 2-3 need of the arm. The arm loop itself is no longer the nested saturation of
//! eqs. (8)-(9): it is a saturated PD in Cartesian coordinates, asymptotically stable for
//! `K, D > 0` in free flight when the UAV holds still (a mass-spring-damper), and passive towards
//! a passive wall (the spring-damper with a constant set point).
//!
//! Source: N. Hogan, "Impedance control: an approach to manipulation, Parts I-III", ASME J. Dyn.
//! Syst. Meas. Control 107, 1985 (the stiffness-and-damping form without inertia shaping, with
//! gravity compensation and the reference's acceleration feed-forward).

use crate::control::{Controller, Diagnostics, PaperLaws};
use crate::family::Space;
use crate::interaction::frame::ContactCascade;

/// Gains of `impedance` (`[controller.impedance]` in a scenario file; the field names are the
/// keys).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ImpedanceGains {
    /// Stiffness K of the effector's spring, both axes \[N/m\].
    pub stiffness: f64,
    /// Damping D, both axes \[N s/m\].
    pub damping: f64,
    /// Largest spring-damper force L per axis, `|sigma_L(K e + D e_dot)| <= L` \[N\].
    pub force_limit: f64,
}

impl ImpedanceGains {
    /// Defaults on the Table I plant: `K = 200 N/m`, `D = 8 N s/m`, `L = 5 N`. With the effector
    /// mass 0.1 kg the free arm is a mass-spring-damper of natural frequency `sqrt(K/m)` = 45 rad/s
    /// and damping ratio `D / (2 sqrt(K m))` = 0.89, well below the 1 kHz control rate; in contact
    /// with the 1000 N/m wall the stiffness is 1200 N/m (110 rad/s). `K` is a fifth of the wall's
    /// stiffness, so a 2 cm overlap gives 3.3 N on docking.toml's wall. `L = 5 N` stays inside
    /// Table I's ±7 N arm range after the 0.98 N gravity compensation.
    pub const DEFAULT: Self = Self { stiffness: 200.0, damping: 8.0, force_limit: 5.0 };

    /// Non-finite or negative gains, a non-positive force limit.
    pub fn problems(&self, report: &mut impl FnMut(crate::params::Problem)) {
        use crate::params::{non_negative, positive};
        non_negative("stiffness", None, self.stiffness, report);
        non_negative("damping", None, self.damping, report);
        positive("force_limit", None, self.force_limit, report);
    }
}

impl Default for ImpedanceGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

// The planar effector's kinematics and joint-force map the law uses live with the planar contact
// frame ([`super::frame`]), which this module builds on; re-exported here where they were.
pub use super::frame::{effector_set_point, effector_state, joint_forces};

/// Cartesian impedance of the end effector on the paper's UAV loop (module docs), on the
/// cascade `C` of a plant family ([`ContactCascade`]): the spring-damper acts on the inertial
/// effector position and is saturated per axis of the contact frame (normal and tangents).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impedance<C = PaperLaws> {
    /// The paper's cascade (its arm law's mass and gravity are the effector's nominal ones).
    pub paper: C,
    /// The impedance gains.
    pub gains: ImpedanceGains,
}

impl<C: ContactCascade> Impedance<C> {
    /// The spring-damper force `B sigma_L(B^T (K (p* - p) + D (v* - v)))` \[N\], saturated per
    /// axis of the contact basis B ([`ContactCascade::frame_coords`]; planar: per inertial axis).
    #[inline]
    pub fn spring_damper(&self, p_star: C::Cart, v_star: C::Cart, p: C::Cart, v: C::Cart) -> C::Cart {
        let g = &self.gains;
        let l = g.force_limit;
        let f = (p_star - p) * g.stiffness + (v_star - v) * g.damping;
        let mut c = self.paper.frame_coords(f);
        for x in c.as_mut() {
            *x = x.clamp(-l, l);
        }
        self.paper.frame_vector(c)
    }

    /// The arm command `[f_e, (f_l,) f_m]` for a spring anchored at `p_star` moving at `v_star`
    /// with acceleration feed-forward `a_star`, and the spring-damper force it contains.
    pub fn arm_command(&self, x: &C::State, p_star: C::Cart, v_star: C::Cart, a_star: C::Cart) -> (C::Arm, C::Cart) {
        let [p, v] = self.paper.effector(x);
        let f_sd = self.spring_damper(p_star, v_star, p, v);
        let (mass, _) = self.paper.effector_mass_and_gravity();
        (self.paper.joint_forces(x, a_star * mass + f_sd), f_sd)
    }

    /// The bound on the arm forces for references whose accelerations are bounded by
    /// `max_ref_accel` [m/s^2]: `m g + 2 m max_ref_accel + sqrt(n) L` \[N\] (`n` axes).
    pub fn force_bound(&self, max_ref_accel: f64) -> f64 {
        let (mass, gravity) = self.paper.effector_mass_and_gravity();
        let n = C::Coords::default().as_ref().len() as f64;
        // |p_e*''|_inf <= |x*''| + |d_e*''|: twice the joint bound covers it
        mass * gravity + mass * 2.0 * max_ref_accel + libm::sqrt(n) * self.gains.force_limit
    }
}

impl<C: ContactCascade> Controller<C::Family> for Impedance<C> {
    type Memory = ();

    fn init(&self) {}

    fn update(
        &self,
        _: &mut (),
        _t: f64,
        m: &<C::Family as Space>::Measurement,
        r: &<C::Family as Space>::Reference,
    ) -> <C::Family as Space>::Output {
        let x = C::state(m);
        let p = &self.paper;
        let [ps, vs, as_] = p.effector_set_point(r);
        let (arm, f_sd) = self.arm_command(x, ps, vs, as_);
        let mut out = p.cascade(x, arm, p.control_vector(x, r), r);
        // the contact force the law predicts at rest: its spring-damper's normal component
        *C::diagnostics(&mut out) = Diagnostics { f_c_estimate: p.normal_part(f_sd), ..Diagnostics::NONE };
        out
    }

    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        Some(self.force_bound(max_ref_accel))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::control::Measurement;
    use crate::params::{ActuatorLimits, PlantParams};
    use crate::planar::{idx, State};
    use crate::reference::{ReferenceSample, Sample};
    use approx::assert_relative_eq;
    use nalgebra::Vector2;

    pub(crate) fn paper() -> PaperLaws {
        let p = PlantParams::TABLE_I;
        PaperLaws::docking(&p, ActuatorLimits::TABLE_I)
    }

    pub(crate) fn refs(x: f64, y: f64, dm: f64, de: f64) -> ReferenceSample {
        let c = |v| Sample { value: v, ..Sample::default() };
        ReferenceSample { x: c(x), y: c(y), d_m: c(dm), d_e: c(de), f_c: c(0.0) }
    }

    #[test]
    fn joint_forces_put_the_cartesian_force_on_the_effector() {
        // R(theta) [f_e, f_m] is the force the joints exert on the effector in the inertial frame:
        // it must be F plus the weight's compensation, at any attitude.
        let f = Vector2::new(1.3, -0.4);
        for theta in [0.0, 0.3, -1.1] {
            let fj = joint_forces(theta, f, 0.1, 9.81);
            let on_effector = crate::math::rot(theta) * fj;
            assert_relative_eq!(on_effector, f + Vector2::new(0.0, 0.981), epsilon = 1e-12);
        }
    }

    #[test]
    fn a_displaced_effector_is_pulled_back_with_the_stiffness() {
        // Body tilted, arm 1 cm longer than the set point asks: the Cartesian force is -K * 1 cm
        // along the body x axis, i.e. the law is a spring on the effector's inertial position.
        let law = Impedance { paper: paper(), gains: ImpedanceGains::DEFAULT };
        let mut x = State::zeros();
        x[idx::Y] = 1.0;
        x[idx::THETA] = 0.2;
        x[idx::D_E] = 0.21;
        let (s, c) = libm::sincos(0.2);
        // set point: the effector where it would be with d_e = 0.20 at this attitude
        let pe = effector_state(&x, 0.15, 0.0)[0] - Vector2::new(c, s) * 0.01;
        let (_, f_sd) = law.arm_command(&x, pe, Vector2::zeros(), Vector2::zeros());
        assert_relative_eq!(f_sd, -Vector2::new(c, s) * 0.01 * 200.0, epsilon = 1e-9);
        // a large error is clamped per axis
        let (_, f_big) = law.arm_command(&x, pe + Vector2::new(1.0, -1.0), Vector2::zeros(), Vector2::zeros());
        assert_eq!(f_big, Vector2::new(5.0, -5.0));
    }

    #[test]
    fn at_the_set_point_the_arm_only_carries_its_weight() {
        let law = Impedance { paper: paper(), gains: ImpedanceGains::DEFAULT };
        let mut x = State::zeros();
        x[idx::Y] = 1.0;
        x[idx::D_E] = 0.1;
        let out = law.update(&mut (), 0.0, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.1));
        assert_relative_eq!(out.input.f_e, 0.0, epsilon = 1e-12);
        assert_relative_eq!(out.input.f_m, 0.1 * 9.81, epsilon = 1e-12);
        assert_relative_eq!(out.diagnostics.f_c_estimate, 0.0, epsilon = 1e-12);
    }
}
