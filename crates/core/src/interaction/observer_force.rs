//! `observer-force`: force regulation without a force sensor, on a momentum observer's estimate
//! of the contact force, with a recursive-least-squares estimate of the wall stiffness.
//!
//! The law is [`hybrid-force`](crate::interaction::HybridForce)'s (guarded approach, then
//! feed-forward + integral + damping on the wall normal, the paper's law along the wall and for the
//! UAV) with the force reading replaced by an estimate `f_hat` built from the commanded joint
//! force and the measured state only: `Measurement::contact_force` is never read.
//!
//! ## The observer (generalized momentum of the d_e joint)
//! The end effector (mass m) slides on the d_e joint along the body axis `t = [C, S]`. Its
//! Lagrange equation in the full model (Sec. II-B; kinetic energy `m |p_e_dot|^2 / 2`) is
//!
//! ```text
//! d/dt p = f_e + beta - C f_c,   p = m p_e_dot . t,   beta = m theta_dot (p_e_dot . n) - m g S
//! ```
//!
//! (`n = [-S, C]`; the contact force enters through `J^T [-f_c, 0, 0]`, whose d_e row is
//! `-C f_c`). The momentum p and beta need only the measured state (eq. 2, nominal r, h, m), not
//! accelerations. De Luca's residual (De Luca & Mattone, "Sensorless robot collision detection
//! and hybrid force/motion control", ICRA 2005; Haddadin, De Luca & Albu-Schäffer, IEEE T-RO
//! 33(6), 2017)
//!
//! ```text
//! rho(t) = K_O ( p(t) - p(0) - int_0^t (f_e + beta + rho) ds ),    f_hat = -rho / C
//! ```
//!
//! obeys `rho_dot = K_O (-C f_c - rho)`: a first-order filter of the contact force with bandwidth
//! `K_O` (`bandwidth`). Sampled at the control period T: `f_e` is the law's own clamped command
//! of the previous sample (held by the zero-order hold, so integrated exactly), beta by the
//! trapezoid rule; the discrete residual is then `rho_k = (1 - K_O T) rho_{k-1} + K_O T
//! (mean of -C f_c over the period)`, stable for `K_O T < 2` and without overshoot for
//! `K_O T < 1`.
//!
//! ## The stiffness estimate (recursive least squares)
//! With the wall's position `wall_x` known (an assumption: the `[contact] wall_x` of the scenario
//! unless `observer.wall_x` says otherwise), the penetration `delta = x_e - wall_x` and its rate
//! come from the kinematics, and a Kelvin-Voigt wall gives `f_c = k delta + b delta_dot` while
//! `delta > 0`. The observer sees that force through its filter, so the regressor
//! `phi = [delta, delta_dot]` (zero while `delta <= 0`) is passed through the same discrete filter
//! (`phi_f,k = (1 - K_O T) phi_f,k-1 + K_O T (phi_{k-1} + phi_k) / 2`) and RLS fits
//! `f_hat = phi_f^T [k_hat, b_hat]` (forgetting factor `lambda`, `forgetting`; 1: none):
//!
//! ```text
//! K = P phi_f / (lambda + phi_f^T P phi_f),  theta += K (f_hat - phi_f^T theta),  P = (P - K phi_f^T P) / lambda
//! ```
//!
//! from `theta = 0`, `P = diag(1e10 N^2/m^2 per N^2, 1e6)`. The steady contact alone identifies k
//! (delta > 0 constant); the transient at impact identifies b. `k_hat` is the trajectory column
//! `k_est`, `f_hat` the column `f_c_est` (NaN before the first update of the RLS for `k_est`).
//!
//! ## Assumptions
//! - Nominal parameters (m, g, r, h) equal the plant's; the plant's joint damping on d_e, wall
//!   friction (its d_e row is `S f_t`) and an actuator model between command and plant (lag,
//!   rate limit) are lumped into `f_hat` as if they were contact force.
//! - The velocities are measured (sensor noise enters `f_hat` through p, amplified by `K_O`).
//! - The stiffness estimate assumes a Kelvin-Voigt wall at a known, fixed `wall_x`; on a
//!   Hunt-Crossley wall `k_hat` is the secant stiffness at the operating point.
//! - Those of `hybrid-force` (a vertical wall facing -x, small attitude).
//!
//! ## What it does to Props. 1-3
//! As for `hybrid-force` (the regulation is the same; only its input is estimated): in free
//! space the paper's law, with Props. 1-3 unchanged; in contact no Prop. 1 bound from the nested
//! saturation, the arm forces bounded by the actuator ranges and compensated by eq. (16).

use crate::control::{Controller, Diagnostics, PaperLaws};
use crate::family::Space;
use crate::interaction::frame::ContactCascade;
use crate::interaction::hybrid_force::{regulate, HybridForceGains, HybridForceMemory};

/// Gains of `observer-force` (`[controller.observer]` in a scenario file; the field names are
/// the keys). The regulation keys mean what they mean for `hybrid-force`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ObserverForceGains {
    /// Observer bandwidth K_O \[1/s\].
    pub bandwidth: f64,
    /// Forgetting factor lambda of the RLS, in (0, 1] (1: none).
    pub forgetting: f64,
    /// The wall position the RLS assumes \[m\] (NaN: the scenario's `[contact] wall_x`).
    pub wall_x: f64,
    /// Integral gain k_I on `f_r - f_hat` \[1/s\].
    pub ki: f64,
    /// Velocity damping D on the effector's normal velocity \[N s/m\].
    pub damping: f64,
    /// Largest integral force L \[N\].
    pub limit: f64,
    /// Guarded-approach speed v_a \[m/s\].
    pub approach_speed: f64,
    /// Contact threshold f_on on the estimate \[N\].
    pub contact_threshold: f64,
    /// Rate limit rho of the set point in contact \[N/s\].
    pub force_rate: f64,
    /// The d_e range the guarded approach keeps the joint in \[m\].
    pub approach_stroke: [f64; 2],
}

impl ObserverForceGains {
    /// Defaults on the Table I plant: `K_O = 100 /s` (a 10 ms filter, `K_O T = 0.1` at 1 kHz: a
    /// factor 20 inside the force loop's integral pole, 5 /s, and fast enough that the contact
    /// is seen within a few ms), `lambda = 1` (a fixed wall), `wall_x` from the scenario, and
    /// the regulation gains of [`HybridForceGains::DEFAULT`].
    pub const DEFAULT: Self = {
        let h = HybridForceGains::DEFAULT;
        Self {
            bandwidth: 100.0,
            forgetting: 1.0,
            wall_x: f64::NAN,
            ki: h.ki,
            damping: h.damping,
            limit: h.limit,
            approach_speed: h.approach_speed,
            contact_threshold: h.contact_threshold,
            force_rate: h.force_rate,
            approach_stroke: h.approach_stroke,
        }
    };

    /// The regulation gains (those `hybrid-force` has).
    pub fn regulation(&self) -> HybridForceGains {
        HybridForceGains {
            ki: self.ki,
            damping: self.damping,
            limit: self.limit,
            approach_speed: self.approach_speed,
            contact_threshold: self.contact_threshold,
            force_rate: self.force_rate,
            approach_stroke: self.approach_stroke,
        }
    }

    /// The regulation gains' problems, a non-positive bandwidth, a forgetting factor outside
    /// (0, 1], an infinite `wall_x` (NaN is allowed: the scenario's wall).
    pub fn problems(&self, report: &mut impl FnMut(crate::params::Problem)) {
        use crate::params::{positive, Problem, ProblemValue};
        self.regulation().problems(report);
        positive("bandwidth", None, self.bandwidth, report);
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            report(Problem {
                key: "forgetting",
                index: None,
                value: ProblemValue::Number(self.forgetting),
                allowed: "a number in (0, 1]",
            });
        }
        if self.wall_x.is_infinite() {
            report(Problem {
                key: "wall_x",
                index: None,
                value: ProblemValue::Number(self.wall_x),
                allowed: "a finite number (or unset: the scenario's wall)",
            });
        }
    }
}

impl Default for ObserverForceGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Initial RLS covariance `diag(P_k, P_b)`: large against the information one sample brings
/// (delta ~ 1e-5..1e-2 m, delta_dot ~ 1e-2 m/s), so the estimate is the least-squares fit.
const P0: [f64; 2] = [1e10, 1e6];

/// The state of [`ObserverForce`]: the momentum observer, the RLS and the regulation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObserverForceMemory {
    /// p(0), the d_e momentum at the first sample \[N s\] (`None` before it).
    pub p0: Option<f64>,
    /// `int (f_e + beta + rho) ds` \[N s\].
    pub integral: f64,
    /// The residual rho \[N\].
    pub rho: f64,
    /// beta at the previous sample \[N\].
    pub beta: f64,
    /// f_e applied since the previous sample \[N\].
    pub f_e: f64,
    /// The estimate f_hat = -rho / C \[N\].
    pub f_hat: f64,
    /// The regressor `[delta, delta_dot]` at the previous sample.
    pub phi: [f64; 2],
    /// The filtered regressor.
    pub phi_f: [f64; 2],
    /// The RLS estimate `[k_hat, b_hat]` \[N/m, N s/m\].
    pub theta: [f64; 2],
    /// The RLS covariance (row-major 2x2).
    pub p: [f64; 4],
    /// RLS updates so far.
    pub updates: u64,
    /// Time of the previous sample \[s\].
    pub last_t: Option<f64>,
    /// The force regulation's state.
    pub regulation: HybridForceMemory,
}

/// Force regulation on a momentum observer's estimate, with an RLS wall stiffness (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverForce<C = PaperLaws> {
    /// The paper's cascade.
    pub paper: C,
    /// The observer, RLS and regulation gains.
    pub gains: ObserverForceGains,
}

impl<C: ContactCascade> ObserverForce<C> {
    /// The d_e momentum `p = m p_e_dot . t` and `beta = m p_e_dot . t_dot - m g t . e_up`
    /// (planar: `m theta_dot (p_e_dot . n) - m g S`) \[N s, N\] at the measured state (nominal
    /// m, g, r, h; [`ContactCascade::momentum`]).
    pub fn momentum(&self, x: &C::State) -> (f64, f64) {
        let (p, beta, _) = self.paper.momentum(x);
        (p, beta)
    }

    /// The RLS regressor `[delta, delta_dot]` (zero off the wall) at the measured state, for the
    /// wall at `nu . p = wall_x` (planar: `x = wall_x`).
    fn regressor(&self, x: &C::State) -> [f64; 2] {
        let (delta, rate) = self.paper.penetration(x, self.gains.wall_x);
        if delta > 0.0 {
            [delta, rate]
        } else {
            [0.0, 0.0]
        }
    }

    fn observe(&self, mem: &mut ObserverForceMemory, t: f64, x: &C::State) {
        let (p, beta, c_e) = self.paper.momentum(x);
        let phi = self.regressor(x);
        let dt = mem.last_t.map_or(0.0, |t0| t - t0);
        mem.last_t = Some(t);
        let Some(p0) = mem.p0 else {
            *mem = ObserverForceMemory {
                p0: Some(p),
                beta,
                phi,
                phi_f: phi,
                p: [P0[0], 0.0, 0.0, P0[1]],
                last_t: mem.last_t,
                ..ObserverForceMemory::default()
            };
            return;
        };
        if dt <= 0.0 {
            return;
        }
        let k_o = self.gains.bandwidth;
        mem.integral += dt * (mem.f_e + 0.5 * (mem.beta + beta) + mem.rho);
        mem.rho = k_o * (p - p0 - mem.integral);
        mem.beta = beta;
        mem.f_hat = -mem.rho / c_e;
        // the regressor through the observer's own discrete filter
        let a = k_o * dt;
        for ((pf, prev), now) in mem.phi_f.iter_mut().zip(mem.phi).zip(phi) {
            *pf = (1.0 - a) * *pf + a * 0.5 * (prev + now);
        }
        mem.phi = phi;
        let f = mem.phi_f;
        if f[0] > 0.0 && self.gains.wall_x.is_finite() {
            let lambda = self.gains.forgetting;
            let pm = mem.p;
            let pf = [pm[0] * f[0] + pm[1] * f[1], pm[2] * f[0] + pm[3] * f[1]];
            let den = lambda + f[0] * pf[0] + f[1] * pf[1];
            let gain = [pf[0] / den, pf[1] / den];
            let err = mem.f_hat - (f[0] * mem.theta[0] + f[1] * mem.theta[1]);
            mem.theta[0] += gain[0] * err;
            mem.theta[1] += gain[1] * err;
            // P - K (P phi)^T, symmetrized against round-off
            let p00 = (pm[0] - gain[0] * pf[0]) / lambda;
            let p11 = (pm[3] - gain[1] * pf[1]) / lambda;
            let p01 = 0.5 * ((pm[1] - gain[0] * pf[1]) + (pm[2] - gain[1] * pf[0])) / lambda;
            mem.p = [p00, p01, p01, p11];
            mem.updates += 1;
        }
    }

    /// The current estimates: f_hat \[N\] and k_hat \[N/m\] (NaN before the RLS's first update).
    pub fn diagnostics(mem: &ObserverForceMemory) -> Diagnostics {
        Diagnostics {
            f_c_estimate: mem.f_hat,
            stiffness_estimate: if mem.updates > 0 { mem.theta[0] } else { f64::NAN },
            ..Diagnostics::NONE
        }
    }
}

impl<C: ContactCascade> Controller<C::Family> for ObserverForce<C> {
    type Memory = ObserverForceMemory;

    fn init(&self) -> ObserverForceMemory {
        ObserverForceMemory::default()
    }

    fn update(
        &self,
        mem: &mut ObserverForceMemory,
        t: f64,
        m: &<C::Family as Space>::Measurement,
        r: &<C::Family as Space>::Reference,
    ) -> <C::Family as Space>::Output {
        let x = C::state(m);
        self.observe(mem, t, x);
        let mut out = regulate(&self.paper, &self.gains.regulation(), &mut mem.regulation, t, x, mem.f_hat, r);
        mem.f_e = self.paper.applied_f_e(x, &out);
        let d = C::diagnostics(&mut out);
        *d = Diagnostics { d_e_command: d.d_e_command, ..Self::diagnostics(mem) };
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ActuatorLimits, PlantParams};
    use crate::planar::{idx, State};

    fn laws() -> PaperLaws {
        let p = PlantParams::TABLE_I;
        PaperLaws::docking(&p, ActuatorLimits::TABLE_I)
    }

    /// The observer's defining property on the d_e joint alone (UAV fixed, theta = 0): an
    /// effector of mass m driven by a known f_e against an unknown constant force F has
    /// `m dd_e_dot = f_e - F`; integrated exactly between samples, the residual converges to F
    /// (first order, rate K_O) from the momentum alone, whatever f_e does.
    #[test]
    fn the_residual_converges_to_an_unknown_constant_force() {
        let law =
            ObserverForce { paper: laws(), gains: ObserverForceGains { wall_x: 10.0, ..ObserverForceGains::DEFAULT } };
        let m = law.paper.arm.mass;
        let dt = 1e-3;
        let mut mem = law.init();
        let (mut d, mut v) = (0.1, 0.0);
        let push = 1.7; // the wall's push on the effector, F = C f_c with C = 1
        for k in 0..300 {
            let t = k as f64 * dt;
            let mut x = State::zeros();
            x[idx::D_E] = d;
            x[idx::RATE + idx::D_E] = v;
            law.observe(&mut mem, t, &x);
            // an arbitrary known joint force, held for the period
            let f_e = 0.5 * libm::sin(7.0 * t) + 1.0;
            mem.f_e = f_e;
            let a = (f_e - push) / m;
            d += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
        }
        assert!((mem.f_hat - push).abs() < 1e-9, "f_hat = {}", mem.f_hat);
    }

    /// The observer's gain (issue 23 item 11): the residual is a first-order filter of bandwidth
    /// K_O, so an unknown force F appearing at t_0 is estimated at `(1 - 1/e) F` at
    /// `t_0 + 1 / K_O`. Sampled at `K_O T = 0.01` the discrete filter gives `1 - 0.99^100` =
    /// 0.634 F, within 0.3 % of the continuous 0.632 F.
    #[test]
    fn the_residuals_step_response_reaches_63_percent_at_one_time_constant() {
        for k_o in [50.0, 100.0, 400.0] {
            let gains = ObserverForceGains { wall_x: 10.0, bandwidth: k_o, ..ObserverForceGains::DEFAULT };
            let law = ObserverForce { paper: laws(), gains };
            let m = law.paper.arm.mass;
            let dt = 0.01 / k_o;
            let (t0, push) = (0.05, 1.3);
            let mut mem = law.init();
            let (mut d, mut v) = (0.1, 0.0);
            let n = libm::round((t0 + 1.0 / k_o) / dt) as usize;
            for k in 0..=n {
                let t = k as f64 * dt;
                let mut x = State::zeros();
                x[idx::D_E] = d;
                x[idx::RATE + idx::D_E] = v;
                law.observe(&mut mem, t, &x);
                let f_e = 0.8;
                mem.f_e = f_e;
                let f = if t >= t0 - 1e-12 { push } else { 0.0 };
                let a = (f_e - f) / m;
                d += v * dt + 0.5 * a * dt * dt;
                v += a * dt;
            }
            let want = (1.0 - libm::exp(-1.0)) * push;
            assert!((mem.f_hat - want).abs() < 5e-3 * push, "K_O = {k_o}: f_hat(1/K_O) = {} vs {want}", mem.f_hat);
        }
    }

    /// The RLS's defining property on the same joint pressed against a Kelvin-Voigt wall: the
    /// effector (x_e = r + d_e) meets a wall k = 3000 N/m, b = 8 N s/m under a slowly varying
    /// push, the joint integrated finely between samples; from the residual and the kinematics
    /// alone, k_hat and b_hat converge to the wall's.
    #[test]
    fn the_rls_recovers_the_walls_stiffness_and_damping() {
        let (k, b) = (3000.0, 8.0);
        let wall = ObserverForceGains { wall_x: 0.30, ..ObserverForceGains::DEFAULT };
        let law = ObserverForce { paper: laws(), gains: wall };
        let (m, r) = (law.paper.arm.mass, law.paper.attitude.r);
        let dt = 1e-3;
        let sub = 100;
        let mut mem = law.init();
        let (mut d, mut v) = (0.14, 0.0); // 1 cm short of the wall
        for n in 0..3000 {
            let t = n as f64 * dt;
            let mut x = State::zeros();
            x[idx::D_E] = d;
            x[idx::RATE + idx::D_E] = v;
            law.observe(&mut mem, t, &x);
            let f_e = 2.0 + 0.5 * libm::sin(3.0 * t);
            mem.f_e = f_e;
            let h = dt / sub as f64;
            for _ in 0..sub {
                let delta = r + d - wall.wall_x;
                let f_c = if delta > 0.0 { (k * delta + b * v).max(0.0) } else { 0.0 };
                let a = (f_e - f_c) / m;
                d += v * h + 0.5 * a * h * h;
                v += a * h;
            }
        }
        let [k_hat, b_hat] = mem.theta;
        assert!((k_hat - k).abs() < 1e-3 * k, "k_hat = {k_hat}");
        assert!((b_hat - b).abs() < 0.05 * b, "b_hat = {b_hat}");
    }
}
