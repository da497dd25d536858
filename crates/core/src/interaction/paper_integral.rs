//! `paper-integral`: the paper's law with integral action on the UAV position loop.
//!
//! The paper's position law (eqs. 17-18) is a nested saturation of the position error with no
//! integral term, so any constant force it does not model leaves a steady offset: on the full
//! model the small-body force (the link and effector masses the design model leaves out, the
//! damping) holds x 7.8 cm from x* while the arm pushes in the docking experiment. This law adds
//! a saturated integral of the position error:
//!
//! ```text
//! z_k = z_{k-1} + (t_k - t_{k-1}) [x - x*, y - y*]          (backward Euler at the control rate)
//! v_c = [0, M g] - kappa(x_tilde, x_tilde_dot) - sigma_L(k_I z_k)     eq. (17) plus the integral
//! ```
//!
//! with `sigma_L` the componentwise clamp to `[-L, L]` (`L` = `integral.limit`). Anti-windup: the
//! integrator state itself is clamped so that `|k_I z| <= L` (it never stores more than the term
//! can use), and it is frozen while the thrust or the flap saturates (conditional integration:
//! the loop cannot act on what it integrates then). The arm keeps the paper's compliant law
//! (eqs. 7-9) and the UAV the paper's thrust vectoring (eq. 16) and attitude law (eqs. 20-22).
//!
//! ## The arm loop stays compliant
//! An integrator on the arm error `d_e - d_e*` would be the wrong tool against a wall: with
//! `d_e*` beyond the surface the error cannot vanish, so the integral grows the push for as long
//! as contact lasts, until an actuator gives out: `f_e` at its limit, or, on the Table I vehicle,
//! first the flap, which can no longer hold the attitude against the arm's torque. The key
//! `integral.ki_arm` (0 by default) exists to show that: on scenarios/docking_integral.toml,
//! `ki_arm = 5` ends with the push still growing at four times the compliant law's force, and
//! `ki_arm = 10` tips the vehicle past the 1 rad envelope at t = 49.4 s
//! (tests/interaction_paper_integral.rs).
//!
//! ## What it does to Props. 1-3
//! The arm loop is unchanged, so Prop. 1 (the bound on `|[f_e, f_m]|`) holds as before. The
//! integral adds a bounded term to v_c (`|sigma_L(k_I z)|_inf <= L`): the position loop's control
//! vector is then bounded by the nested saturation's bound plus `sqrt(2) L`, so assumption (15)
//! (`|v_c| > 0`) needs `M g - lambda_2 - L > 0` in y, and Props. 2-3's saturated-feedback
//! argument (a static nested saturation) no longer applies as proved: the closed loop has one
//! more state per axis. Stability of the PI loop around the paper's inner loops is a linear
//! design here: for small errors the x loop is `M s^3 + k_2 s^2 + k_2 k_1 s + k_I` (the nested
//! saturation's slopes at the origin are `k_1 = eps k_1*`, `k_2 = eps k_2*` in force units), stable
//! for `k_I < k_2^2 k_1 / M` by Routh-Hurwitz.
//!
//! Source: the standard conditional-integration anti-windup (Åström & Hägglund, *Advanced PID
//! Control*, 2006, Sec. 3.5) on the paper's position loop.

use crate::control::{Controller, PaperLaws};
use crate::family::Space;
use crate::interaction::frame::ContactCascade;

/// Gains of `paper-integral` (`[controller.integral]` in a scenario file; the field names are
/// the keys).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct IntegralGains {
    /// Integral gain k_I of the position loop, both axes \[N/(m s)\].
    pub ki: f64,
    /// Largest integral force L per axis, `|k_I z| <= L` \[N\].
    pub limit: f64,
    /// Integral gain on the arm's `d_e - d_e*` \[N/(m s)\]: 0 (off) by default. Against a wall it
    /// winds `f_e` up to its actuator limit (module docs); it exists to show that.
    pub ki_arm: f64,
}

impl IntegralGains {
    /// Defaults on the Table I plant: `k_I = 1 N/(m s)`, `L = 2 N`. The integral cannot be faster
    /// than the position loop it sits on; at small errors that loop is
    /// `M s^3 + k_2 s^2 + k_2 k_1 s + k_I` with `k_1 = eps k_1*`, `k_2 = eps k_2*` (Routh:
    /// `k_I < k_2^2 k_1 / M`). With Table II's eps = 0.1 (bound 11.8 N/(m s)) `k_I = 1` gives
    /// poles near `-0.05 +- 0.26i` (a 22 s time constant) and removes the 0.75 m hover offset of
    /// scenarios/table2_pd_reading.toml; docking's eps = 0.3 (bound ~318) takes `k_I = 4`
    /// (scenarios/docking_integral.toml). `L = 2 N` keeps, at eps = 0.1,
    /// `M g - eps lambda_2* - L = 0.66 N > 0`: the integral cannot cancel the weight's share of
    /// v_c (assumption 15 in y).
    pub const DEFAULT: Self = Self { ki: 1.0, limit: 2.0, ki_arm: 0.0 };

    /// Non-finite or negative gains, a non-positive limit.
    pub fn problems(&self, report: &mut impl FnMut(crate::params::Problem)) {
        use crate::params::{non_negative, positive};
        non_negative("ki", None, self.ki, report);
        positive("limit", None, self.limit, report);
        non_negative("ki_arm", None, self.ki_arm, report);
    }
}

impl Default for IntegralGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The integrator state of [`PaperIntegral`] (`Z` the position's coordinates: `[f64; 2]` in
/// the plane, `[f64; 3]` in 3-D).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntegralMemory<Z = [f64; 2]> {
    /// z = integral of the position error `p - p*` (`[x - x*, y - y*]` in the plane) \[m s\].
    pub z: Z,
    /// Integral of `d_e - d_e*` \[m s\] (only with `ki_arm > 0`).
    pub z_arm: f64,
    /// Time of the previous sample \[s\] (`None` before the first).
    pub last_t: Option<f64>,
    /// The thrust or a flap saturated at the previous sample (integration frozen).
    pub frozen: bool,
}

/// The paper's law with integral action on the position loop (module docs), on the cascade `C`
/// of a plant family ([`ContactCascade`]); the integral acts per inertial axis, as eq. (17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperIntegral<C = PaperLaws> {
    /// The paper's cascade.
    pub paper: C,
    /// The integral gains.
    pub gains: IntegralGains,
}

impl<C: ContactCascade> PaperIntegral<C> {
    /// The integral force `sigma_L(k_I z)` \[N\] added (with a minus sign) to v_c.
    pub fn integral_force(&self, mem: &IntegralMemory<C::Coords>) -> C::Cart {
        let l = self.gains.limit;
        let mut f = mem.z;
        for x in f.as_mut() {
            *x = (self.gains.ki * *x).clamp(-l, l);
        }
        f.into()
    }
}

impl<C: ContactCascade> Controller<C::Family> for PaperIntegral<C> {
    type Memory = IntegralMemory<C::Coords>;

    fn init(&self) -> IntegralMemory<C::Coords> {
        IntegralMemory::default()
    }

    fn update(
        &self,
        mem: &mut IntegralMemory<C::Coords>,
        t: f64,
        m: &<C::Family as Space>::Measurement,
        r: &<C::Family as Space>::Reference,
    ) -> <C::Family as Space>::Output {
        let x = C::state(m);
        let dt = mem.last_t.map_or(0.0, |t0| t - t0);
        mem.last_t = Some(t);
        let e = C::position_error(x, r);
        let g = &self.gains;
        if !mem.frozen && dt > 0.0 {
            let zmax = if g.ki > 0.0 { g.limit / g.ki } else { 0.0 };
            for (z, e) in mem.z.as_mut().iter_mut().zip(e.as_ref()) {
                *z = (*z + dt * e).clamp(-zmax, zmax);
            }
            mem.z_arm += dt * (self.paper.d_e(x).0 - self.paper.d_e_set_point(r));
        }
        let p = &self.paper;
        let v_c = p.control_vector(x, r) - self.integral_force(mem);
        let arm = C::add_f_e(p.paper_arm(x, r), -(g.ki_arm * mem.z_arm));
        let out = p.cascade(x, arm, v_c, r);
        mem.frozen = C::position_saturated(&out);
        out
    }

    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        (self.gains.ki_arm == 0.0).then(|| self.paper.arm_force_bound(max_ref_accel))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Measurement;
    use crate::params::{ActuatorLimits, PlantParams, Range};
    use crate::planar::{idx, State};
    use crate::reference::ReferenceSample;
    use crate::reference::Sample;

    fn law(thrust: Range) -> PaperIntegral {
        let p = PlantParams::TABLE_I;
        let paper = PaperLaws::docking(&p, ActuatorLimits { thrust, ..ActuatorLimits::TABLE_I });
        PaperIntegral { paper, gains: IntegralGains::DEFAULT }
    }

    fn offset_state() -> (Measurement, ReferenceSample) {
        let mut x = State::zeros();
        x[idx::X] = 1e-3; // 1 mm past x* (small enough that no actuator saturates)
        x[idx::Y] = 1.0;
        x[idx::D_E] = 0.05;
        let c = |v| Sample { value: v, ..Sample::default() };
        let r = ReferenceSample { x: c(0.0), y: c(1.0), d_m: c(0.0), d_e: c(0.05), f_c: c(0.0) };
        (Measurement::new(x, 0.0), r)
    }

    #[test]
    fn the_integral_accumulates_the_error_and_pushes_back() {
        let law = law(Range::new(0.0, 30.0));
        let (m, r) = offset_state();
        let mut mem = law.init();
        let first = law.update(&mut mem, 0.0, &m, &r);
        assert_eq!(mem.z, [0.0, 0.0], "no time has passed at the first sample");
        let out = law.update(&mut mem, 0.5, &m, &r);
        assert!((mem.z[0] - 0.5 * 1e-3).abs() < 1e-15, "z = {:?}", mem.z);
        // the integral's k_I z pulls v_c_x further toward x* (negative) by exactly k_I z
        assert!((first.v_c[0] - out.v_c[0] - law.gains.ki * 0.5e-3).abs() < 1e-12, "{:?} {:?}", first.v_c, out.v_c);
    }

    #[test]
    fn integration_freezes_while_the_thrust_saturates() {
        let law = law(Range::new(0.0, 1.0)); // far below the weight: every sample saturates T
        let (m, r) = offset_state();
        let mut mem = law.init();
        for k in 0..10 {
            let out = law.update(&mut mem, k as f64 * 1e-3, &m, &r);
            assert!(out.saturated[0] && !out.saturated[1], "only the thrust saturates here");
        }
        assert_eq!(mem.z, [0.0, 0.0], "a saturated loop must not wind its integrator up");
        assert!(mem.frozen);
    }
}
