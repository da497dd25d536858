//! `energy-tank`: the Cartesian impedance of [`super::impedance`] made passive at the effector's
//! port by an energy tank; the UAV keeps the paper's position law, thrust vectoring and attitude
//! law.
//!
//! A spring-damper with a *constant* anchor is passive: it can give back at most the energy stored
//! in its spring. Moving the anchor (a time-varying set point, the docking extension) is not: each
//! move changes the spring's energy by work nobody accounts for, and a set point that oscillates
//! against a wall pumps energy into it cycle after cycle. Following the two-layer / tank approach
//! of the port-Hamiltonian literature, the law keeps an energy tank `x_t` (stored energy
//! `T = x_t^2 / 2`, recorded as the `tank_energy` column) and lets power into the plant only through
//! it. The storage of the controller is
//!
//! ```text
//! H = T + V(p_e - a),   V = the spring's potential about the anchor a (quadratic, linear beyond
//!                            the force limit: the potential of sigma_L(K e))
//! ```
//!
//! and at each control sample `t_k` (ideal actuators, the port force held over the period):
//!
//! ```text
//! 1. port energy      E_{k-1} = F_{k-1} . (p_e(t_k) - p_e(t_{k-1}))       delivered over the last period
//!    tank             T <- T + V(p_{k-1} - a) - V(p_k - a) - E_{k-1}      so that H_k = H_{k-1} - E_{k-1}
//!    cap              T <- min(T, T_max)                                  (the excess is dissipated; a
//!                                                                        refill in step 2 is capped at the next sample)
//!    floor            if T < T_min: a <- a + s (p_e(t_k) - a), T <- T + V(p_k - a_old) - V(p_k - a_new)
//!                     s in [0, 1] the least that gives T >= T_min          (H unchanged: the spring pays)
//! 2. anchor move      a <- a + s (p_e*(t_k) - a),  T <- T - [V(p_k - a_new) - V(p_k - a_old)]
//!                     s in [0, 1] the largest step that keeps T >= T_min
//! 3. force            F_k = s m p_e*'' + sigma_L(K (a - p_k) + D (s p_e*' - p_e'))
//!                     [f_e, f_m] = R(theta)^T (F_k + [0, m g])            as `impedance`
//! ```
//!
//! Step 1 is a passivity observer (the energy actually exchanged at the port, from the sampled
//! positions and the force applied); step 2 draws the anchor's motion from the tank, so the anchor
//! follows the set point only while the tank can pay (and refills it when the move gives spring
//! energy back); the feed-forward terms that inject power (`D p_e*'`, `m p_e*''`) are scaled by the
//! same `s` and paid for through step 1. The damper's dissipation returns to the tank through
//! step 1 (it makes `E` negative).
//!
//! ## The energy balance
//! By construction `H_k = H_0 - sum_{j<k} E_j - (energy the cap dissipated)`, and `T, V >= 0`, so
//! `sum E_j <= H_0 - H_k <= H_0`: the law never delivers to the effector more energy than it
//! started with (`H_0 = T_0` when the effector starts at its set point), however the set point
//! moves. The recorded trajectory shows it at the true, continuous port:
//! crates/sim/tests/interaction_energy_tank.rs integrates `F . p_e'` along it. With the tank empty
//! down to `T_min` the anchor stops and the law is a fixed spring-damper, passive in continuous
//! time, but its sampled exchange is not: with the force held at `K (a - p_{k-1})` over a move
//! `dp` the port receives `K |dp|^2 / 2` more than the spring releases, and step 1 books that
//! against the tank. The floor step pays such a deficit from the spring instead: the anchor
//! moves towards the effector until the spring's released energy lifts the tank back to `T_min`
//! (`H` is unchanged, so the balance above still holds; the spring gets softer, the way a
//! passivity controller dissipates an observed deficit). So `T >= T_min` at every sample,
//! exactly (the comparisons use the very expressions assigned). Only if the anchor reaches the
//! effector (`V = 0`) with a deficit left is the rest booked in [`EnergyTankMemory::unpaid`]
//! (the one term the balance then gains; zero unless the effector moved farther in one period
//! than it was from the anchor).
//!
//! ## Assumptions
//! Those of `impedance` (wall normal along x, level set point, known effector mass), plus: the arm
//! forces are applied as commanded after clamping (no actuator lag: with `[actuators]
//! time_constant` the applied force differs from the one booked) and the joint positions are
//! measured (a noisy `p_e` books noise as energy).
//!
//! ## What it does to Props. 1-3
//! As `impedance`: the UAV loop is the paper's, and the arm forces stay below
//! `m g + m |p_e*''| + sqrt(2) L`.
//!
//! Source: C. Secchi, S. Stramigioli, C. Fantuzzi, "Position drift compensation in
//! port-Hamiltonian based telemanipulation" (IROS 2006) and F. Ferraguti, C. Secchi, C. Fantuzzi,
//! "A tank-based approach to impedance control with variable stiffness" (ICRA 2013), for the tank
//! `T = x_t^2 / 2` with a lower bound and a cap; J.-H. Ryu, B. Hannaford et al., "Time domain
//! passivity control" (IEEE TCST 2004) for the sampled port-energy observer of step 1.

use super::impedance::{Impedance, ImpedanceGains};
use crate::control::{Controller, Diagnostics, PaperLaws};
use crate::family::Space;
use crate::interaction::frame::ContactCascade;

/// Gains of `energy-tank` (`[controller.energy_tank]` in a scenario file; the field names are the
/// keys).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct EnergyTankGains {
    /// Stiffness K of the effector's spring, both axes \[N/m\].
    pub stiffness: f64,
    /// Damping D, both axes \[N s/m\].
    pub damping: f64,
    /// Largest spring-damper force L per axis \[N\].
    pub force_limit: f64,
    /// Tank energy at the start T_0 \[J\].
    pub tank_initial: f64,
    /// Lowest tank energy the anchor may draw it to, T_min \[J\].
    pub tank_min: f64,
    /// Largest tank energy T_max; energy beyond is dissipated \[J\].
    pub tank_max: f64,
}

impl EnergyTankGains {
    /// Defaults on the Table I plant: the impedance of [`ImpedanceGains::DEFAULT`] (K = 200 N/m,
    /// D = 8 N s/m, L = 5 N) and a tank T_0 = 0.5 J, T_min = 0.05 J, T_max = 1 J. Docking 2 cm into
    /// docking.toml's wall stores 0.028 J in the law's spring and 0.006 J in the wall
    /// (scenarios/energy_tank.toml), so T_0 pays for the task ten times over; T_max bounds what a
    /// long run can accumulate from the damper, hence what the law can ever give back at once.
    pub const DEFAULT: Self = Self {
        stiffness: ImpedanceGains::DEFAULT.stiffness,
        damping: ImpedanceGains::DEFAULT.damping,
        force_limit: ImpedanceGains::DEFAULT.force_limit,
        tank_initial: 0.5,
        tank_min: 0.05,
        tank_max: 1.0,
    };

    /// The impedance part.
    pub fn impedance(&self) -> ImpedanceGains {
        ImpedanceGains { stiffness: self.stiffness, damping: self.damping, force_limit: self.force_limit }
    }

    /// Those of [`ImpedanceGains::problems`], a non-positive `tank_min`, and
    /// `tank_min <= tank_initial <= tank_max` violated.
    pub fn problems(&self, report: &mut impl FnMut(crate::params::Problem)) {
        use crate::params::{positive, Problem, ProblemValue};
        self.impedance().problems(report);
        positive("tank_min", None, self.tank_min, report);
        positive("tank_initial", None, self.tank_initial, report);
        positive("tank_max", None, self.tank_max, report);
        if self.tank_initial < self.tank_min {
            let value = ProblemValue::Number(self.tank_initial);
            report(Problem { key: "tank_initial", index: None, value, allowed: "at least tank_min" });
        }
        if self.tank_max < self.tank_initial {
            let value = ProblemValue::Number(self.tank_max);
            report(Problem { key: "tank_max", index: None, value, allowed: "at least tank_initial" });
        }
    }
}

impl Default for EnergyTankGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The state of [`EnergyTank`] (`V` an inertial vector's coordinates: `[f64; 2]` in the plane,
/// `[f64; 3]` in 3-D).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyTankMemory<V = [f64; 2]> {
    /// Tank energy T = x_t^2 / 2 \[J\].
    pub tank: f64,
    /// The spring's anchor a \[m\] (inertial).
    pub anchor: V,
    /// The effector position at the previous sample \[m\].
    pub last_p: V,
    /// The port force applied since the previous sample, `R(theta) [f_e, f_m] - [0, m g]` \[N\].
    pub last_force: V,
    /// Whether a sample has been taken.
    pub started: bool,
    /// Energy the cap has dissipated so far \[J\].
    pub dissipated: f64,
    /// Energy delivered at the port so far, `sum E_j` \[J\] (step 1's observer).
    pub delivered: f64,
    /// Energy the floor has had to book from nowhere so far \[J\]: what step 1 took below
    /// T_min that the spring could not pay back either (its anchor already on the effector).
    /// Zero unless the effector moved more in one period than it is from the anchor.
    pub unpaid: f64,
}

impl<V> EnergyTankMemory<V> {
    /// The tank state x_t = sqrt(2 T).
    pub fn x_t(&self) -> f64 {
        libm::sqrt(2.0 * self.tank.max(0.0))
    }
}

/// Passivity-based Cartesian impedance with an energy tank (module docs), on the cascade `C` of
/// a plant family ([`ContactCascade`]; the clamped spring's potential is summed over the axes of
/// the contact frame, where [`Impedance`] clamps it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyTank<C = PaperLaws> {
    /// The paper's cascade.
    pub paper: C,
    /// The gains.
    pub gains: EnergyTankGains,
}

impl<C: ContactCascade> EnergyTank<C> {
    fn impedance(&self) -> Impedance<C> {
        Impedance { paper: self.paper, gains: self.gains.impedance() }
    }

    /// The spring's potential `V(e)` for the displacement `e = p_e - a`: per axis of the contact
    /// frame `K e^2 / 2`, and beyond the force limit `L |e| - L^2 / (2 K)` (the potential of the
    /// clamped spring) \[J\].
    pub fn spring_energy(&self, e: C::Cart) -> f64 {
        let (k, l) = (self.gains.stiffness, self.gains.force_limit);
        let axis = |e: &f64| {
            let e = *e;
            if k * e.abs() <= l {
                0.5 * k * e * e
            } else {
                l * e.abs() - 0.5 * l * l / k
            }
        };
        let c = self.paper.frame_coords(e);
        let mut terms = c.as_ref().iter().map(axis);
        let first = terms.next().unwrap_or(0.0);
        terms.fold(first, |sum, v| sum + v)
    }

    /// The floor of step 1: the tank is below T_min after booking the last period's exchange
    /// (the sampled spring delivered more than it released: with the force held at
    /// `K (a - p_{k-1})` over a move `dp` the spring's port gets `K |dp|^2 / 2` more than `dV`).
    /// The storage `H = T + V` is what the balance conserves, so the deficit is taken from `V`
    /// instead of `T`: the anchor moves towards the effector, `a <- a + s (p_e - a)` with the
    /// least `s` in [0, 1] whose released spring energy lifts the tank to T_min (`H` unchanged,
    /// the spring softer, as a passivity controller dissipates an observed deficit). If even
    /// `s = 1` (anchor on the effector, `V = 0`) does not pay, the rest is booked in `unpaid` and
    /// the tank set to T_min.
    fn pay_from_spring(&self, mem: &mut EnergyTankMemory<C::Coords>, p_e: C::Cart) {
        let (t_min, a0) = (self.gains.tank_min, C::Cart::from(mem.anchor));
        let (v0, step) = (self.spring_energy(p_e - a0), p_e - a0);
        // the same expression as the one assigned, so the floor holds exactly
        let tank_at = |s: f64| mem.tank + (v0 - self.spring_energy(p_e - (a0 + step * s)));
        if tank_at(1.0) < t_min {
            mem.unpaid += t_min - tank_at(1.0);
            mem.anchor = p_e.into();
            mem.tank = t_min;
            return;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if tank_at(mid) >= t_min {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        mem.tank = tank_at(hi);
        mem.anchor = (a0 + step * hi).into();
    }

    /// The controller's storage H = T + V(p_e - a) at the effector position `p` \[J\].
    pub fn storage(&self, mem: &EnergyTankMemory<C::Coords>, p: C::Cart) -> f64 {
        mem.tank + self.spring_energy(p - C::Cart::from(mem.anchor))
    }
}

impl<C: ContactCascade> Controller<C::Family> for EnergyTank<C> {
    type Memory = EnergyTankMemory<C::Coords>;

    fn init(&self) -> EnergyTankMemory<C::Coords> {
        EnergyTankMemory { tank: self.gains.tank_initial, ..EnergyTankMemory::default() }
    }

    fn update(
        &self,
        mem: &mut EnergyTankMemory<C::Coords>,
        _t: f64,
        m: &<C::Family as Space>::Measurement,
        r: &<C::Family as Space>::Reference,
    ) -> <C::Family as Space>::Output {
        let x = C::state(m);
        let p = &self.paper;
        let g = &self.gains;
        let [p_e, v_e] = p.effector(x);
        let [target, v_star, a_star] = p.effector_set_point(r);
        if !mem.started {
            mem.started = true;
            mem.anchor = target.into();
        } else {
            // step 1: the energy delivered at the port over the last period, with the force
            // held there (zero-order hold) and the displacement measured
            let a = C::Cart::from(mem.anchor);
            let last_p = C::Cart::from(mem.last_p);
            let e = C::dot(C::Cart::from(mem.last_force), p_e - last_p);
            mem.delivered += e;
            // step 2: H = T + V is conserved but for E, so the tank takes what V did not
            mem.tank += self.spring_energy(last_p - a) - self.spring_energy(p_e - a) - e;
            if mem.tank > g.tank_max {
                mem.dissipated += mem.tank - g.tank_max;
                mem.tank = g.tank_max;
            }
            // the floor: what the sampled exchange took below T_min the spring pays back
            if mem.tank < g.tank_min {
                self.pay_from_spring(mem, p_e);
            }
        }
        // step 3: move the anchor towards the set point as far as the tank pays for
        let a0 = C::Cart::from(mem.anchor);
        let step = target - a0;
        let v0 = self.spring_energy(p_e - a0);
        let cost = |s: f64| self.spring_energy(p_e - (a0 + step * s)) - v0;
        let budget = mem.tank - g.tank_min;
        // `pays`: the tank after the move, the same expression as the one assigned, stays on
        // or above the floor (exactly, not only up to rounding)
        let pays = |s: f64| cost(s) <= budget && mem.tank - cost(s) >= g.tank_min;
        let s = if pays(1.0) {
            1.0
        } else if budget <= 0.0 {
            0.0
        } else {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if pays(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        mem.tank -= cost(s);
        let a = a0 + step * s;
        mem.anchor = a.into();
        // step 4: the impedance about the anchor, feed-forwards scaled by s
        let imp = self.impedance();
        let f_sd = imp.spring_damper(a, v_star * s, p_e, v_e);
        let (mass, _) = p.effector_mass_and_gravity();
        let fj = p.joint_forces(x, a_star * (s * mass) + f_sd);
        let mut out = p.cascade(x, fj, p.control_vector(x, r), r);
        mem.last_force = p.applied_force(x, &out).into();
        mem.last_p = p_e.into();
        *C::diagnostics(&mut out) =
            Diagnostics { f_c_estimate: p.normal_part(f_sd), tank_energy: mem.tank, ..Diagnostics::NONE };
        out
    }

    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        Some(self.impedance().force_bound(max_ref_accel))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Measurement;
    use crate::interaction::impedance::tests::{paper, refs};
    use crate::planar::{idx, State};
    use approx::assert_relative_eq;
    use nalgebra::Vector2;

    fn law() -> EnergyTank {
        EnergyTank { paper: paper(), gains: EnergyTankGains::DEFAULT }
    }

    fn hovering(d_e: f64) -> State {
        let mut x = State::zeros();
        x[idx::Y] = 1.0;
        x[idx::D_E] = d_e;
        x
    }

    #[test]
    fn the_anchor_follows_a_set_point_the_tank_can_pay_for() {
        let law = law();
        let mut mem = law.init();
        let x = hovering(0.10);
        law.update(&mut mem, 0.0, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.10));
        // the set point moves 1 cm: V = K (1 cm)^2 / 2 = 0.01 J, paid from the tank
        let out = law.update(&mut mem, 0.001, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.11));
        assert_relative_eq!(mem.anchor[0], 0.15 + 0.11, epsilon = 1e-12);
        assert_relative_eq!(mem.tank, 0.5 - 0.01, epsilon = 1e-12);
        assert_relative_eq!(out.diagnostics.tank_energy, mem.tank);
        assert_relative_eq!(law.storage(&mem, Vector2::new(0.25, 1.0)), 0.5, epsilon = 1e-12);
    }

    #[test]
    fn the_anchor_stops_where_the_tank_reaches_its_floor() {
        // A 20 cm jump would store L |e| - L^2 / (2 K) = 0.9375 J in the (clamped) spring, more
        // than the 0.45 J the tank has above its floor: the anchor goes as far as 0.45 J buys.
        let law = law();
        let mut mem = law.init();
        let x = hovering(0.10);
        law.update(&mut mem, 0.0, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.10));
        law.update(&mut mem, 0.001, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.30));
        assert_relative_eq!(mem.tank, law.gains.tank_min, epsilon = 1e-9);
        let moved = mem.anchor[0] - 0.25;
        assert!(moved > 0.0 && moved < 0.2, "anchor moved {moved}");
        assert_relative_eq!(law.spring_energy(Vector2::new(moved, 0.0)), 0.5 - 0.05, epsilon = 1e-9);
        // empty tank: a further request does not move the anchor
        law.update(&mut mem, 0.002, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.40));
        assert_relative_eq!(mem.anchor[0], 0.25 + moved, epsilon = 1e-9);
    }

    #[test]
    fn moving_the_anchor_back_refills_the_tank_up_to_its_cap() {
        let mut law = law();
        law.gains.tank_max = 0.505;
        let mut mem = law.init();
        let x = hovering(0.10);
        // effector 1 cm short of the set point at the start: V(0) = 0.01 J
        law.update(&mut mem, 0.0, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.11));
        assert_relative_eq!(law.storage(&mem, Vector2::new(0.25, 1.0)), 0.51, epsilon = 1e-12);
        // the set point comes to the effector: the spring's 0.01 J goes to the tank
        law.update(&mut mem, 0.001, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.10));
        assert_relative_eq!(mem.tank, 0.51, epsilon = 1e-12);
        // above T_max = 0.505 J: the next sample dissipates the excess
        law.update(&mut mem, 0.002, &Measurement::new(x, 0.0), &refs(0.0, 1.0, 0.0, 0.10));
        assert_relative_eq!(mem.tank, 0.505, epsilon = 1e-12);
        assert_relative_eq!(mem.dissipated, 0.005, epsilon = 1e-12);
    }

    #[test]
    fn work_done_at_the_port_is_booked_against_the_tank() {
        // The effector moves 1 mm along the force the law applied: the tank pays F . dp
        // net of the spring energy released.
        let law = law();
        let mut mem = law.init();
        let x0 = hovering(0.10);
        law.update(&mut mem, 0.0, &Measurement::new(x0, 0.0), &refs(0.0, 1.0, 0.0, 0.12));
        let f = Vector2::from(mem.last_force);
        assert!(f.x > 3.9, "{f:?}"); // K * 2 cm = 4 N towards the set point
        let h0 = law.storage(&mem, Vector2::new(0.25, 1.0));
        let x1 = hovering(0.101);
        law.update(&mut mem, 0.001, &Measurement::new(x1, 0.0), &refs(0.0, 1.0, 0.0, 0.12));
        let h1 = law.storage(&mem, Vector2::new(0.251, 1.0));
        assert_relative_eq!(h0 - h1, f.x * 0.001, epsilon = 1e-12);
        assert_relative_eq!(mem.delivered, f.x * 0.001, epsilon = 1e-12);
    }
}
