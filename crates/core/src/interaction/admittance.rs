//! `admittance`: an outer loop that shapes the arm's set point `d_e*` from the measured contact
//! force; the inner loops are the paper's (arm eqs. 7-9, position eqs. 17-18, eq. 16, eqs. 20-22).
//!
//! The force sensor's reading `f_meas` (`Measurement::contact_force`) drives a virtual
//! mass-damper-spring whose displacement `x_a` is taken off the reference's `d_e*`:
//!
//! ```text
//! M_a x_a'' + D_a x_a' + K_a x_a = f_meas - f_c*        (semi-implicit Euler at the control rate)
//! d_e*_cmd = d_e* - x_a,   d_e*_cmd' = d_e*' - x_a'      |x_a| <= X (the state is clamped, x_a' zeroed)
//! ```
//!
//! `f_c*` is `[reference] f_c`. Pressing harder than `f_c*` makes `x_a` grow and the arm retract;
//! pressing less (or no contact) extends it. With `K_a = 0` (the default) the virtual dynamics are
//! a mass-damper, whose only rest is `f_meas = f_c*`: in steady contact the force converges to its
//! set point whatever the wall's stiffness, the UAV's offset or the arm's compliance (the outer
//! loop integrates the force error). With `K_a > 0` the rest is `f_meas - f_c* = K_a x_a`: an
//! admittance of static gain `1 / K_a` about the reference `d_e*`.
//!
//! ## Tuning against the paper's arm law
//! The paper's arm loop is soft: at small errors eq. (9) is a spring of `k_1 k_2 = eps_m^2 k_1*
//! k_2*` (6 N/m with docking's eps_m = 0.2), so a force `f_c*` needs `d_e*_cmd` about `f_c* / 6 N/m`
//! past the surface (33 cm for 2 N): `X` must allow it. In contact the outer loop is then
//! `M_a s^2 + D_a s + k_s` with `k_s` the arm's and the wall's springs in series (~6 N/m): the
//! defaults `M_a = 0.5 kg`, `D_a = 5 N s/m` give real poles near -1.6 and -8.4 rad/s, well below the
//! arm loop.
//!
//! ## The guarded approach
//! Out of contact (the reading below `f_on`, left below `f_on / 2`) with `f_c* > 0` the force
//! error is `-f_c*` and the virtual damper alone would extend the set point at `f_c* / D_a`
//! (0.4 m/s for 2 N) up to the offset limit: with `f_c*` set before the wall is in reach, the
//! arm is out at `d_e* + X` before the UAV arrives (0.55 m on the docking task, whose weight
//! torque the flap cannot hold). The guard ([`approach`]):
//!
//! ```text
//! out of contact, f_c* > 0:   x_a' >= -v_a,   d_e* - x_a in [min(d_e*, d_lo), max(d_e*, d_hi)]
//! ```
//!
//! (`approach_speed`, `approach_stroke`), applied after each integration step (a clamped state
//! has its velocity zeroed in the clamped direction). In contact the virtual dynamics are as
//! above, with `|x_a| <= X`.
//!
//! ## Assumptions
//! A force sensor along the wall normal (ideal unless `[sensors.force]` is configured; its noise
//! is filtered by the virtual mass). The approach speed `v_a` is the set point's, in joint
//! space: the effector meets the wall at up to `v_a` plus the UAV's own speed toward it.
//!
//! ## What it does to Props. 1-3
//! The arm law is eqs. (7)-(9) with a moving set point: Prop. 1's bound holds with the commanded
//! set point's acceleration, and the law uses the reference's `d_e*''` only (the virtual
//! acceleration is not fed forward), so the bound is the paper's. Prop. 3 regulates constant set
//! points: the arm's set point moves while `x_a` does.
//!
//! Source: the classical position-based admittance (explicit force) control, e.g. B. Siciliano,
//! L. Villani, *Robot Force Control*, Kluwer 2000, Ch. 3-4; D. E. Whitney, "Force feedback control
//! of manipulator fine motions", ASME J. Dyn. Syst. Meas. Control 99, 1977.

use crate::control::{Controller, Diagnostics, PaperLaws};
use crate::family::Space;
use crate::interaction::approach;
use crate::interaction::frame::ContactCascade;

/// Gains of `admittance` (`[controller.admittance]` in a scenario file; the field names are the
/// keys).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct AdmittanceGains {
    /// Virtual mass M_a \[kg\].
    pub mass: f64,
    /// Virtual damping D_a \[N s/m\].
    pub damping: f64,
    /// Virtual stiffness K_a \[N/m\] (0: the force converges to f_c*).
    pub stiffness: f64,
    /// Largest set-point offset X, `|x_a| <= X` \[m\].
    pub offset_limit: f64,
    /// Guarded approach: the largest extension rate of the set point out of contact v_a \[m/s\].
    pub approach_speed: f64,
    /// Guarded approach: the range `[d_lo, d_hi]` out of contact of the set point \[m\].
    pub approach_stroke: [f64; 2],
    /// Contact from a reading above f_on, released below `f_on / 2` \[N\].
    pub contact_threshold: f64,
}

impl AdmittanceGains {
    /// Defaults on the Table I plant with docking's arm gains: `M_a = 0.5 kg`, `D_a = 5 N s/m`,
    /// `K_a = 0`, `X = 0.5 m` (module docs: the paper's soft arm loop needs `f_c* / 6 N/m` of
    /// overlap), the guarded approach's defaults (`v_a = 0.05 m/s`, stroke `[0, 0.25] m`,
    /// `f_on = 0.1 N`: [`approach`]).
    pub const DEFAULT: Self = Self {
        mass: 0.5,
        damping: 5.0,
        stiffness: 0.0,
        offset_limit: 0.5,
        approach_speed: approach::DEFAULT_SPEED,
        approach_stroke: approach::DEFAULT_STROKE,
        contact_threshold: approach::DEFAULT_THRESHOLD,
    };

    /// Non-finite or negative gains, a non-positive mass or offset limit.
    pub fn problems(&self, report: &mut impl FnMut(crate::params::Problem)) {
        use crate::params::{non_negative, positive};
        positive("mass", None, self.mass, report);
        non_negative("damping", None, self.damping, report);
        non_negative("stiffness", None, self.stiffness, report);
        positive("offset_limit", None, self.offset_limit, report);
        non_negative("approach_speed", None, self.approach_speed, report);
        approach::stroke_problems(self.approach_stroke, report);
        positive("contact_threshold", None, self.contact_threshold, report);
    }
}

impl Default for AdmittanceGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The virtual dynamics' state of [`Admittance`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AdmittanceMemory {
    /// x_a \[m\].
    pub x: f64,
    /// x_a' \[m/s\].
    pub v: f64,
    /// Time of the previous sample \[s\].
    pub last_t: Option<f64>,
    /// In contact (the reading above f_on; released below f_on / 2).
    pub in_contact: bool,
}

/// Admittance control of the arm's set point on the paper's cascade (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Admittance<C = PaperLaws> {
    /// The paper's cascade.
    pub paper: C,
    /// The gains.
    pub gains: AdmittanceGains,
}

impl<C> Admittance<C> {
    /// Advance the virtual dynamics by `dt` \[s\] under the force error `f_meas - f_c*` \[N\].
    pub fn integrate(&self, mem: &mut AdmittanceMemory, dt: f64, force_error: f64) {
        let g = &self.gains;
        let a = (force_error - g.damping * mem.v - g.stiffness * mem.x) / g.mass;
        mem.v += dt * a;
        mem.x += dt * mem.v;
        if mem.x.abs() > g.offset_limit {
            mem.x = mem.x.clamp(-g.offset_limit, g.offset_limit);
            mem.v = 0.0;
        }
    }

    /// The guarded approach (module docs) on the state after an integration step, out of contact
    /// with `f_c* > 0`: the extension rate at most `v_a`, the set point `d_e* - x_a` inside
    /// `[min(d_e*, d_lo), max(d_e*, d_hi)]`.
    pub fn guard(&self, mem: &mut AdmittanceMemory, d_e_star: f64) {
        let g = &self.gains;
        let [lo, hi] = g.approach_stroke;
        mem.v = mem.v.max(-g.approach_speed);
        let (x_min, x_max) = ((d_e_star - hi).min(0.0), (d_e_star - lo).max(0.0));
        if mem.x < x_min {
            mem.x = x_min;
            mem.v = mem.v.max(0.0);
        } else if mem.x > x_max {
            mem.x = x_max;
            mem.v = mem.v.min(0.0);
        }
    }
}

impl<C: ContactCascade> Controller<C::Family> for Admittance<C> {
    type Memory = AdmittanceMemory;

    fn init(&self) -> AdmittanceMemory {
        AdmittanceMemory::default()
    }

    fn update(
        &self,
        mem: &mut AdmittanceMemory,
        t: f64,
        m: &<C::Family as Space>::Measurement,
        r: &<C::Family as Space>::Reference,
    ) -> <C::Family as Space>::Output {
        let dt = mem.last_t.map_or(0.0, |t0| t - t0);
        mem.last_t = Some(t);
        let reading = C::contact_force(m);
        let f = if reading.is_finite() { reading } else { 0.0 };
        let f_on = self.gains.contact_threshold;
        mem.in_contact = if mem.in_contact { f >= 0.5 * f_on } else { f > f_on };
        let f_star = C::force_set_point(r);
        if dt > 0.0 {
            self.integrate(mem, dt, f - f_star);
        }
        if !mem.in_contact && f_star > 0.0 {
            self.guard(mem, self.paper.d_e_set_point(r));
        }
        let mut shaped = r.clone();
        C::shift_d_e(&mut shaped, mem.x, mem.v);
        let x = C::state(m);
        let p = &self.paper;
        let mut out = p.cascade(x, p.paper_arm(x, &shaped), p.control_vector(x, r), r);
        *C::diagnostics(&mut out) = Diagnostics { d_e_command: self.paper.d_e_set_point(&shaped), ..Diagnostics::NONE };
        out
    }

    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        Some(self.paper.arm_force_bound(max_ref_accel))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Measurement;
    use crate::interaction::impedance::tests::{paper, refs};
    use crate::planar::{idx, State};
    use approx::assert_relative_eq;

    #[test]
    fn pressing_harder_than_the_set_point_retracts_the_arm() {
        let law = Admittance { paper: paper(), gains: AdmittanceGains::DEFAULT };
        let mut mem = law.init();
        let mut x = State::zeros();
        x[idx::Y] = 1.0;
        x[idx::D_E] = 0.2;
        let mut r = refs(0.0, 1.0, 0.0, 0.2);
        r.f_c.value = 2.0;
        let f0 = law.update(&mut mem, 0.0, &Measurement::new(x, 2.0), &r).input.f_e;
        // at the set point, no offset: the paper's law (gravity only)
        assert_relative_eq!(f0, 0.0, epsilon = 1e-12);
        for k in 1..200 {
            law.update(&mut mem, k as f64 * 1e-3, &Measurement::new(x, 3.0), &r);
        }
        assert!(mem.x > 0.0 && mem.v > 0.0, "{mem:?}");
        let f = law.update(&mut mem, 0.2, &Measurement::new(x, 3.0), &r).input.f_e;
        assert!(f < 0.0, "the arm must pull back: f_e = {f}");
    }

    /// The virtual dynamics' closed forms, issue 23 item 10 (a mass multiplied instead of divided
    /// makes them 4x too fast with M_a = 0.5 kg): with `K_a = 0` and a step force error e from
    /// rest, `M_a v' + D_a v = e` gives `v(t) = e / D_a (1 - exp(-D_a t / M_a))`, so
    /// `v(M_a / D_a) = (1 - 1/e) e / D_a = 0.632 e / D_a`; with `D_a = 0`, `M_a x'' + K_a x = e`
    /// oscillates with period `2 pi sqrt(M_a / K_a)`. Semi-implicit Euler at 1e-5 s is within
    /// 1e-4 of both (its velocity is `e/D_a (1 - (1 - h D_a/M_a)^n)`; its oscillator's frequency
    /// is `omega (1 + O(omega^2 h^2))`).
    #[test]
    fn the_virtual_mass_damper_and_mass_spring_match_their_closed_forms() {
        let (mass, e, h) = (0.5, 1.5, 1e-5);
        let law = |damping: f64, stiffness: f64| Admittance {
            paper: paper(),
            gains: AdmittanceGains { mass, damping, stiffness, offset_limit: 1e3, ..AdmittanceGains::DEFAULT },
        };
        for damping in [2.0, 5.0, 20.0] {
            let tau = mass / damping;
            let a = law(damping, 0.0);
            let mut mem = AdmittanceMemory::default();
            let n = libm::round(tau / h) as usize;
            for _ in 0..n {
                a.integrate(&mut mem, h, e);
            }
            let want = (1.0 - libm::exp(-1.0)) * e / damping;
            assert!((mem.v - want).abs() < 1e-3 * want, "D_a = {damping}: v(M/D) = {} vs {want}", mem.v);
        }
        for stiffness in [5.0, 20.0, 80.0] {
            let a = law(0.0, stiffness);
            let mut mem = AdmittanceMemory::default();
            // upward zero crossings of the velocity, linearly interpolated
            let (mut crossings, mut n) = ([0.0; 4], 0);
            let (mut t, mut x_max) = (0.0, 0.0);
            while n < 4 {
                let v0 = mem.v;
                a.integrate(&mut mem, h, e);
                t += h;
                x_max = f64::max(x_max, mem.x);
                if v0 < 0.0 && mem.v >= 0.0 {
                    crossings[n] = t - h * mem.v / (mem.v - v0);
                    n += 1;
                }
            }
            let period = (crossings[3] - crossings[0]) / 3.0;
            let want = 2.0 * core::f64::consts::PI * libm::sqrt(mass / stiffness);
            assert!((period - want).abs() < 1e-3 * want, "K_a = {stiffness}: period {period} vs {want}");
            // the swing is about the spring's rest e / K_a, from 0 to 2 e / K_a
            assert!((x_max - 2.0 * e / stiffness).abs() < 1e-3 * e / stiffness, "K_a = {stiffness}: x_max {x_max}");
        }
    }

    #[test]
    fn a_pure_damper_rests_only_at_zero_force_error_and_a_spring_at_its_static_gain() {
        // the virtual dynamics alone, under a constant force error of 1 N
        let mut law =
            Admittance { paper: paper(), gains: AdmittanceGains { offset_limit: 10.0, ..AdmittanceGains::DEFAULT } };
        let mut mem = AdmittanceMemory::default();
        for _ in 0..5000 {
            law.integrate(&mut mem, 1e-3, 1.0);
        }
        // K_a = 0: the offset keeps growing at 1 / D_a
        assert_relative_eq!(mem.v, 1.0 / 5.0, epsilon = 1e-6);
        law.gains.stiffness = 20.0;
        let mut mem = AdmittanceMemory::default();
        for _ in 0..20000 {
            law.integrate(&mut mem, 1e-3, 1.0);
        }
        assert_relative_eq!(mem.x, 1.0 / 20.0, epsilon = 1e-9);
        // the clamp
        law.gains.offset_limit = 0.01;
        law.integrate(&mut mem, 1e-3, 1.0);
        assert_eq!((mem.x, mem.v), (0.01, 0.0));
    }
}
