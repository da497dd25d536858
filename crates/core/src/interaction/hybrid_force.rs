//! `hybrid-force`: explicit force regulation along the wall normal, position along the wall.
//!
//! The paper's arm law (eqs. 7-9) is a compliant position law: the contact force it produces is
//! whatever the arm stiffness and the penetration of `d_e*` into the wall give, so it changes with
//! the wall. This law regulates the force itself to the set point `f_c*` (`[reference] f_c`, a
//! constant, knot list or sine like every reference) and keeps the paper's law for everything
//! else. The wall normal is the inertial x axis (a vertical wall at `x = wall_x`, the effector
//! coming from `x < wall_x`); along it the law commands the inertial-x force `F_x` the arm applies
//! to the end effector:
//!
//! ```text
//! free space (f_c* <= 0):    [f_e, f_m] = paper's arm law (eq. 7), position control on d_e*, d_m*
//! approach (f_c* > 0, no contact):   F_x = D C (u - d_e_dot)                  (guarded move)
//!     u = clamp((v_a - v_b) / C, lambda (d_lo - d_e), lambda (d_hi - d_e))   v_b = x_e_dot - C d_e_dot
//! contact  (f_c* > 0, f_meas > f_on): F_x = f_r + sigma_L(k_I z) - D x_e_dot
//!                                     z_k = z_{k-1} + (t_k - t_{k-1}) (f_r - f_meas)
//!          f_r: f_c* rate-limited to |f_r_dot| <= rho, starting at contact from the normal
//!               force F_x the arm applied at the previous sample, clamped to [0, f_meas] (bumpless)
//! along the wall:  f_m = the y component of the paper's arm law (eq. 7: d_m follows d_m*,
//!                  with its gravity compensation C m g)
//! mapped by R(theta): F_x = C f_e - S f_m   =>   f_e = (F_x + S f_m) / C
//! UAV: the paper's position law (eqs. 17-18), modified thrust vectoring (eq. 16), attitude
//!      law (eqs. 20-22): the thrust vectoring compensates whatever f_e, f_m the arm applies.
//! ```
//!
//! The guarded approach is a velocity servo of the effector toward the wall inside a bounded
//! stroke (module [`approach`]): `v_b` is the velocity the
//! effector would have with the d_e joint locked, so `u` is the joint speed that moves the
//! effector at `v_a` along the normal, and where no funnel binds `F_x = D (v_a - x_e_dot)`.
//! Near the stroke's ends `[d_lo, d_hi]` (`approach_stroke`) the funnel `lambda (d_hi - d_e)`
//! stops the joint exponentially (rate `lambda`): the arm never extends past `d_hi`, whatever
//! the set-point timing, and waits there until the wall is in reach. Without the funnel an
//! `f_c*` set while the UAV is still far from the wall extends the arm without limit.
//!
//! `x_e_dot` is the end effector's inertial x velocity (eq. 2, the nominal r, h), `f_meas` the
//! force sensor's reading (`Measurement::contact_force`; a missing reading, NaN, counts as no
//! contact). Contact is entered when `f_meas > f_on` (`contact_threshold`) and left when
//! `f_meas < f_on / 2` (hysteresis; a bounce sends the law back to the guarded approach, which
//! resets the integrator). The ramp starts from the force the arm applied before contact (about
//! 0 in the approach), not from the impact's first reading: on a 1e5 N/m wall that reading is
//! up to 3.5 N, and starting there stepped F_x to 3.5 N at once (issue 23 item 12: the vehicle
//! then tipped over for a 0.3 % change of its pitch inertia). The rate limit `rho` (`force_rate`) is for the UAV, not the wall: a
//! step of the arm force at impact turns eq. (16)'s theta_c by `atan(f_c* / |v_c|)` at once,
//! which the attitude loop follows only with the flap saturated; ramping the force in keeps
//! the attitude error small. The gravity compensation of eq. (7) is kept exactly: with `F_x = 0` the
//! mapping gives `f_e = S m g + ...`, eq. (7)'s `R^T [0, m g]`. Anti-windup: the integrator state
//! is clamped so that `|k_I z| <= L` (`limit`), and frozen while `f_e` saturates.
//!
//! ## Why this law and these gains
//! Explicit force control with a feed-forward of the set point, integral action and velocity
//! damping (Volpe & Khosla, "A theoretical and experimental investigation of explicit force
//! control strategies for manipulators", IEEE TAC 38(11), 1993; Siciliano & Villani, *Robot Force
//! Control*, Kluwer 2000, ch. 3 and 5). With the effector (mass `m`) on a Kelvin-Voigt wall
//! (`k`, `b`) and the UAV held, the closed loop of the penetration is
//! `m s^3 + (D + b) s^2 + k s + k_I k`: at steady state `f_c = F_x = f_c*` exactly (the
//! feed-forward alone gives it; the integral removes what the model leaves out: joint damping or
//! friction, a wrong effector mass, actuator lag), the integral's pole sits near `-k_I` whatever
//! `k` is, and Routh-Hurwitz asks `k_I < (D + b) / m` only, for every stiffness. The transient of
//! the fast pair `m s^2 + (D + b) s + k` decays at `(D + b) / (2 m)` when underdamped (stiff
//! walls) and at about `k / (D + b)` when overdamped (soft walls). There is deliberately **no
//! proportional force gain**: sampled at the control period T, a force feedback `k_F f_meas` on a
//! wall of stiffness k acts as a delayed stiffness `k_F k`, i.e. a negative damping of about
//! `k_F k T / 2` (50 k_F N s/m on a 1e5 N/m wall at 1 kHz), which the damping `D` must beat;
//! the integral acts on the force's average and has no such limit.
//!
//! ## Assumptions
//! - The wall is vertical (normal = inertial x, facing -x) and within the guarded approach's
//!   stroke (`approach_stroke`, default `[0, 0.25] m`); the law does not know `wall_x` or `k`
//!   (the guarded approach finds the wall, or parks the arm at the stroke's end).
//! - `f_c*(t) > f_on` while in contact is wanted (a set point below the threshold cannot hold
//!   contact); `f_c* <= 0` means free space.
//! - Small attitude: the mapping divides by `C = cos(theta)` (`|theta| < pi/2`).
//!
//! ## What it does to Props. 1-3
//! In free space it is the paper's law, and Props. 1-3 apply unchanged. In the guarded approach
//! and in contact the arm loop is replaced: Prop. 1's bound on `|[f_e, f_m]|` no longer follows
//! from the nested saturation (`F_x` is bounded by `f_c* + L + D |x_e_dot|`, and the actuator
//! ranges clamp), so the law reports no Prop. 1 bound. The UAV loop is the paper's: Props. 2-3's
//! argument needs only that the arm forces are bounded and compensated by eq. (16), which the
//! clamp to `[actuators] f_e` and the thrust vectoring give; assumption (15) needs
//! `|v_c| > |f_e|`, i.e. the pushing force stays below the control vector's magnitude (about
//! `M g`), which `[actuators] f_e` guarantees on the Table I plant (7 N < 17.7 N).

use crate::control::{Controller, Diagnostics, PaperLaws};
use crate::family::Space;
use crate::interaction::approach;
use crate::interaction::frame::ContactCascade;

/// Gains of `hybrid-force` (`[controller.hybrid]` in a scenario file; the field names are the
/// keys).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct HybridForceGains {
    /// Integral gain k_I on the force error \[1/s\] (`F_x += k_I z`, z in N s).
    pub ki: f64,
    /// Velocity damping D on the effector's inertial x velocity \[N s/m\] (approach and contact).
    pub damping: f64,
    /// Largest integral force L, `|k_I z| <= L` \[N\].
    pub limit: f64,
    /// Guarded-approach speed v_a toward the wall \[m/s\].
    pub approach_speed: f64,
    /// Contact threshold f_on: contact from `f_meas > f_on`, released below `f_on / 2` \[N\].
    pub contact_threshold: f64,
    /// Rate limit rho of the force set point in contact \[N/s\] (infinite: a step).
    pub force_rate: f64,
    /// The d_e range `[d_lo, d_hi]` the guarded approach keeps the joint in \[m\]
    /// ([`approach`]).
    pub approach_stroke: [f64; 2],
}

impl HybridForceGains {
    /// Defaults on the Table I plant (m = 0.1 kg): `D = 5 N s/m`, `k_I = 5 /s`, `L = 3 N`,
    /// `v_a = 0.05 m/s`, `f_on = 0.1 N`. `D / m = 50 /s` keeps `k_I = 5` a factor 10 inside the
    /// Routh bound `k_I < (D + b) / m` even on a wall without damping, and puts the integral's
    /// pole near `-5 /s`; on a 1e5 N/m wall the ~160 Hz mode decays at `(D + b) / (2 m)` (25 /s
    /// with b = 0), on a 1e2 N/m wall the slow pole is near `-k / (D + b)`. The approach at
    /// 5 cm/s hits a 1e5 N/m wall with a peak force of about `v_a sqrt(k m) = 5 N` (within the
    /// 7 N actuator range); `L = 3 N` is room for the model errors the integral corrects;
    /// `rho = 10 N/s` brings a 2 N set point in over 0.2 s.
    pub const DEFAULT: Self = Self {
        ki: 5.0,
        damping: 5.0,
        limit: 3.0,
        approach_speed: approach::DEFAULT_SPEED,
        contact_threshold: approach::DEFAULT_THRESHOLD,
        force_rate: 10.0,
        approach_stroke: approach::DEFAULT_STROKE,
    };

    /// Non-finite or negative gains, a non-positive limit or threshold.
    pub fn problems(&self, report: &mut impl FnMut(crate::params::Problem)) {
        use crate::params::{non_negative, positive};
        non_negative("ki", None, self.ki, report);
        non_negative("damping", None, self.damping, report);
        positive("limit", None, self.limit, report);
        non_negative("approach_speed", None, self.approach_speed, report);
        positive("contact_threshold", None, self.contact_threshold, report);
        approach::stroke_problems(self.approach_stroke, report);
        if self.force_rate.is_nan() || self.force_rate <= 0.0 {
            report(crate::params::Problem {
                key: "force_rate",
                index: None,
                value: crate::params::ProblemValue::Number(self.force_rate),
                allowed: "a number > 0 (inf: no rate limit)",
            });
        }
    }
}

impl Default for HybridForceGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Which branch of the law ran at a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ForceMode {
    /// `f_c* <= 0`: the paper's arm law (position control).
    #[default]
    FreeSpace,
    /// `f_c* > 0`, no contact yet: guarded move toward the wall.
    Approach,
    /// In contact: force regulation.
    Contact,
}

/// The state of [`HybridForce`] (and of the regulation part of
/// [`ObserverForce`](crate::interaction::ObserverForce)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HybridForceMemory {
    /// z = integral of `f_r - f_meas` \[N s\].
    pub z: f64,
    /// The rate-limited set point f_r \[N\] (in contact).
    pub f_r: f64,
    /// The branch of the previous sample.
    pub mode: ForceMode,
    /// Time of the previous sample \[s\] (`None` before the first).
    pub last_t: Option<f64>,
    /// `f_e` saturated at the previous sample (integration frozen).
    pub frozen: bool,
    /// The normal force `F_x` the arm was commanded at the previous sample \[N\].
    pub last_fx: f64,
}

/// Explicit force regulation along the wall normal (module docs), on the cascade `C` of a
/// plant family ([`ContactCascade`]: [`PaperLaws`] in the plane, the 3-D cascade with its wall).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HybridForce<C = PaperLaws> {
    /// The paper's cascade (and, in 3-D, the wall's frame).
    pub paper: C,
    /// The force-loop gains.
    pub gains: HybridForceGains,
}

/// One sample of the force regulation on the force reading `f` \[N\] (the sensor's, or an
/// observer's estimate): the law of the module docs, over the contact frame of any family
/// ([`ContactCascade`]: `F_n` along the wall's inward normal, `v_n = nu . p_e_dot`, `c_e = nu . R
/// e_1`). Shared by `hybrid-force` and `observer-force`, which differ only in where `f` comes
/// from.
pub(crate) fn regulate<C: ContactCascade>(
    paper: &C,
    g: &HybridForceGains,
    mem: &mut HybridForceMemory,
    t: f64,
    x: &C::State,
    f: f64,
    r: &<C::Family as Space>::Reference,
) -> <C::Family as Space>::Output {
    let dt = mem.last_t.map_or(0.0, |t0| t - t0);
    mem.last_t = Some(t);
    let f = if f.is_finite() { f } else { 0.0 };
    let f_star = C::force_set_point(r);
    let arm_paper = paper.paper_arm(x, r);
    let v_c = paper.control_vector(x, r);
    let mode = if f_star.is_nan() || f_star <= 0.0 {
        ForceMode::FreeSpace
    } else if mem.mode == ForceMode::Contact {
        if f < 0.5 * g.contact_threshold {
            ForceMode::Approach
        } else {
            ForceMode::Contact
        }
    } else if f > g.contact_threshold {
        ForceMode::Contact
    } else {
        ForceMode::Approach
    };
    if mode != ForceMode::Contact {
        mem.z = 0.0;
    } else if mem.mode != ForceMode::Contact {
        // bumpless transfer: the force ramp starts from the normal force the arm applied at the
        // last sample (the approach's, about 0), not from the impact's reading (issue 23 item
        // 12: a first reading of 3.5 N on a 1e5 N/m wall stepped F_x to 3.5 N at once)
        mem.f_r = mem.last_fx.clamp(0.0, f);
    } else if dt > 0.0 {
        let step = g.force_rate * dt;
        mem.f_r = f_star.clamp(mem.f_r - step, mem.f_r + step);
    }
    mem.mode = mode;
    let arm = match mode {
        ForceMode::FreeSpace => {
            mem.last_fx = paper.normal_force(x, arm_paper);
            arm_paper
        }
        _ => {
            let vn = paper.normal_rate(x);
            let c = paper.d_e_axis_normal(x);
            let fx = if mode == ForceMode::Approach {
                let (d_e, d_e_dot) = paper.d_e(x);
                let u = approach::joint_speed(g.approach_speed, vn - c * d_e_dot, c, d_e, g.approach_stroke);
                g.damping * c * (u - d_e_dot)
            } else {
                if !mem.frozen && dt > 0.0 {
                    let zmax = if g.ki > 0.0 { g.limit / g.ki } else { 0.0 };
                    mem.z = (mem.z + dt * (mem.f_r - f)).clamp(-zmax, zmax);
                }
                mem.f_r + (g.ki * mem.z).clamp(-g.limit, g.limit) - g.damping * vn
            };
            mem.last_fx = fx;
            paper.with_normal_force(x, arm_paper, fx)
        }
    };
    let mut out = paper.cascade(x, arm, v_c, r);
    mem.frozen = mode == ForceMode::Contact && C::f_e_saturated(&out);
    // what the arm was told: the approach's stroke end (NaN in free space, d_e* is followed,
    // and in contact, a force is commanded)
    let d_e_command = if mode == ForceMode::Approach { g.approach_stroke[1] } else { f64::NAN };
    *C::diagnostics(&mut out) = Diagnostics { d_e_command, ..Diagnostics::NONE };
    out
}

impl<C: ContactCascade> Controller<C::Family> for HybridForce<C> {
    type Memory = HybridForceMemory;

    fn init(&self) -> HybridForceMemory {
        HybridForceMemory::default()
    }

    fn update(
        &self,
        mem: &mut HybridForceMemory,
        t: f64,
        m: &<C::Family as Space>::Measurement,
        r: &<C::Family as Space>::Reference,
    ) -> <C::Family as Space>::Output {
        regulate(&self.paper, &self.gains, mem, t, C::state(m), C::contact_force(m), r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Measurement, Vectoring};
    use crate::params::{ActuatorLimits, PlantParams};
    use crate::planar::{idx, State};
    use crate::reference::ReferenceSample;
    use crate::reference::Sample;

    pub(crate) fn laws() -> PaperLaws {
        let p = PlantParams::TABLE_I;
        PaperLaws::docking(&p, ActuatorLimits::TABLE_I)
    }

    fn refs(f_c: f64) -> ReferenceSample {
        let c = |v| Sample { value: v, ..Sample::default() };
        ReferenceSample { x: c(0.75), y: c(1.0), d_m: c(0.0), d_e: c(0.2), f_c: c(f_c) }
    }

    fn hovering(theta: f64) -> State {
        let mut x = State::zeros();
        x[idx::X] = 0.75;
        x[idx::Y] = 1.0;
        x[idx::THETA] = theta;
        x[idx::D_E] = 0.2;
        x
    }

    /// The effector's force balance along the wall normal: at rest in contact with the reading
    /// equal to the set point, the arm's inertial-x force on the effector, `R [f_e, f_m]` (first
    /// row), is exactly f_c* at any attitude, so the wall ends up pushing back with f_c*.
    #[test]
    fn in_contact_the_arm_pushes_the_set_point_along_the_normal_at_any_attitude() {
        let law = HybridForce { paper: laws(), gains: HybridForceGains::DEFAULT };
        for theta in [-0.2, 0.0, 0.15] {
            // in contact, the ramp done (f_r = f_c*), the integrator at rest
            let mut mem = HybridForceMemory { mode: ForceMode::Contact, f_r: 2.0, ..law.init() };
            let x = hovering(theta);
            let m = Measurement::new(x, 2.0);
            let out = law.update(&mut mem, 0.0, &m, &refs(2.0));
            assert_eq!(mem.mode, ForceMode::Contact);
            let (s, c) = libm::sincos(theta);
            let fx = c * out.input.f_e - s * out.input.f_m;
            assert!((fx - 2.0).abs() < 1e-12, "theta {theta}: F_x = {fx}");
        }
    }

    /// The guarded approach drives the effector's normal velocity to v_a: at rest it pushes
    /// toward the wall, at v_a it applies no normal force, faster than v_a it brakes.
    #[test]
    fn the_guarded_approach_is_a_velocity_servo_on_the_normal() {
        let law = HybridForce { paper: laws(), gains: HybridForceGains::DEFAULT };
        let fx = |v: f64| {
            let mut x = hovering(0.0);
            x[idx::RATE + idx::D_E] = v;
            let mut mem = law.init();
            let out = law.update(&mut mem, 0.0, &Measurement::new(x, 0.0), &refs(2.0));
            assert_eq!(mem.mode, ForceMode::Approach);
            out.input.f_e
        };
        assert!(fx(0.0) > 0.0);
        assert!(fx(0.05).abs() < 1e-12);
        assert!(fx(0.2) < 0.0);
    }

    /// A persistent force error is integrated (anti-windup at L) and the mode falls back to the
    /// approach, with the integrator reset, when the contact is lost.
    #[test]
    fn the_integral_winds_to_its_limit_and_resets_on_release() {
        let law = HybridForce { paper: laws(), gains: HybridForceGains::DEFAULT };
        let mut mem = law.init();
        let x = hovering(0.0);
        let mut f_e = 0.0;
        for k in 0..2000 {
            // the wall pushes back 1 N less than asked (an unmodelled friction, say)
            let out = law.update(&mut mem, k as f64 * 1e-3, &Measurement::new(x, 1.0), &refs(2.0));
            f_e = out.input.f_e;
        }
        assert!((f_e - (2.0 + 3.0)).abs() < 1e-9, "f_e = {f_e}");
        law.update(&mut mem, 2.0, &Measurement::new(x, 0.0), &refs(2.0));
        assert_eq!((mem.mode, mem.z), (ForceMode::Approach, 0.0));
    }

    /// The rate limit's defining property (issue 23 item 11): in contact from the first sample
    /// (the ramp starts from the 0 N applied before), a set point of 0.5 N stepped to 2 N at
    /// 0.1 s and back to 0.5 N at 1 s moves f_r by at most `rho T` per sample, at exactly `rho`
    /// while it rises, and f_r reaches 2 N after `2 N / rho`.
    #[test]
    fn in_contact_the_set_point_ramps_at_the_rate_limit() {
        let g = HybridForceGains { force_rate: 4.0, ..HybridForceGains::DEFAULT };
        let law = HybridForce { paper: laws(), gains: g };
        let mut mem = law.init();
        let x = hovering(0.0);
        let dt = 1e-3;
        let f_star = |t: f64| {
            if t < 0.1 {
                0.5
            } else if t < 1.0 {
                2.0
            } else {
                0.5
            }
        };
        let mut prev = None;
        let (mut up, mut at_two) = (0, None);
        for k in 0..1500 {
            let t = k as f64 * dt;
            law.update(&mut mem, t, &Measurement::new(x, 1.0), &refs(f_star(t)));
            assert_eq!(mem.mode, ForceMode::Contact);
            if let Some(p) = prev {
                let step: f64 = mem.f_r - p;
                assert!(step.abs() <= g.force_rate * dt * (1.0 + 1e-12), "t = {t}: |df_r| = {}", step.abs());
                if step > 0.0 {
                    up += 1;
                    assert!((step - g.force_rate * dt).abs() < 1e-12, "t = {t}: ramps at {} N/s", step / dt);
                }
            }
            if at_two.is_none() && (mem.f_r - 2.0).abs() < 1e-12 {
                at_two = Some(t);
            }
            prev = Some(mem.f_r);
        }
        // from the 0 N the arm applied before (bumpless), 2 N at 4 N/s: 500 samples up, 2 N at 0.5 s
        assert_eq!(up, 500);
        assert!((at_two.unwrap() - 0.5).abs() < 1.5e-3, "{at_two:?}");
        assert!((mem.f_r - 0.5).abs() < 1e-12, "back at 0.5 N: {}", mem.f_r);
    }

    #[test]
    fn without_a_set_point_it_is_the_papers_law() {
        let law = HybridForce { paper: laws(), gains: HybridForceGains::DEFAULT };
        let mut x = hovering(0.1);
        x[idx::D_E] = 0.1;
        x[idx::RATE + idx::X] = 0.3;
        let out = law.update(&mut law.init(), 0.0, &Measurement::new(x, 5.0), &refs(0.0));
        let paper = law.paper.paper(&x, &refs(0.0), Vectoring::Modified);
        assert_eq!((out.input, out.commanded, out.theta_c), (paper.input, paper.commanded, paper.theta_c));
    }
}
