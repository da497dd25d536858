//! The controllers of Sec. III: a sampled function of (measured state, reference, parameters)
//! returning the commanded inputs, with its internal state explicit.
//!
//! [`Controller`] is the seam: any type implementing it runs through the runner (zero-order
//! hold at the control rate, clamping to the actuator ranges, realism models, metrics,
//! recording). The runner clamps every command to the model's actuator ranges, so a law need not
//! clamp; the shipped laws clamp the arm forces themselves because eq. (16) must use the forces
//! actually applied (clamping twice gives the same numbers). [`ShippedController`] dispatches over
//! the laws a scenario file can name:
//!
//! - [`ControllerKind::Paper`]: arm law eqs. (7)-(9), position law eqs. (17)-(18), modified thrust
//!   vectoring eq. (16) (with the missing eq. (13)), attitude law eqs. (20)-(22).
//! - [`ControllerKind::VtolBaseline`]: standard thrust vectoring that ignores the arm's reaction
//!   forces: `T = |v_c|`, `theta_c = arg(v_c)`, `tau = tau_FB`; the arm keeps eqs. (7)-(8).
//! - [`ControllerKind::OpenLoop`]: a constant input.
//!
//! ## Conventions (scenario contract, docs/paper-notes.md)
//! - Eq. (7) prints `+kappa_m`; with `d_tilde = d - d*` that is positive feedback. The
//!   stabilizing law is `-kappa_m` ([`ArmLaw::kappa_sign`] = -1, the default; +1 reproduces the
//!   printed, diverging law).
//! - `arg(v) = atan2(-v_x, v_y)`; sigma is componentwise.
//! - Eq. (16) uses the arm forces actually applied (after clamping), and
//!   `s = sqrt(max(|v_c|^2 - f_e^2, 0))` so the law stays defined when `|v_c| < |f_e|`.
//! - Eq. (22) is kept as printed: `tau_FB = -k_P((theta - theta_c) + k_D theta_dot)`.

use crate::family::{Planar, Space};
use crate::math::{arg, NestedSaturation};
use crate::params::ActuatorLimits;
use crate::planar::{idx, Input, State};
use crate::reference::ReferenceSample;
use nalgebra::Vector2;

/// Arm law, eqs. (7)-(9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmLaw {
    /// Nested-saturation gains k_i^m, lambda_i^m, eq. (9).
    pub gains: NestedSaturation,
    /// End-effector mass m the law compensates \[kg\].
    pub mass: f64,
    /// Gravity g [m/s^2].
    pub gravity: f64,
    /// Sign in front of kappa_m in eq. (7): -1 stabilizes (default); +1 is the printed sign.
    pub kappa_sign: f64,
}

impl ArmLaw {
    /// Commanded `[f_e, f_m]` before clamping:
    /// `R(theta)^T [0, m g] + m [dd_e*, dd_m*] + kappa_sign * kappa_m`.
    #[inline]
    pub fn forces(&self, x: &State, r: &ReferenceSample) -> Vector2<f64> {
        let (s, c) = libm::sincos(x[idx::THETA]);
        let mg = self.mass * self.gravity;
        let e = Vector2::new(x[idx::D_E] - r.d_e.value, x[idx::D_M] - r.d_m.value);
        let e_dot = Vector2::new(x[idx::RATE + idx::D_E] - r.d_e.d1, x[idx::RATE + idx::D_M] - r.d_m.d1);
        let kappa = self.gains.eval(e, e_dot);
        // R^T [0, m g] = [S m g, C m g]
        Vector2::new(s * mg, c * mg) + Vector2::new(r.d_e.d2, r.d_m.d2) * self.mass + kappa * self.kappa_sign
    }

    /// Prop. 1 bound on |[f_e, f_m]|: `m g + m |[dd_e*, dd_m*]|_inf + sqrt(2) lambda_2^m` \[N\].
    pub fn force_bound(&self, max_ref_accel: f64) -> f64 {
        self.mass * self.gravity + self.mass * max_ref_accel + self.gains.bound()
    }
}

/// Position law, eqs. (17)-(18): `v_c = [0, M g] - kappa(x_tilde, x_tilde_dot)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionLaw {
    /// Nested-saturation gains k_i, lambda_i, eq. (18).
    pub gains: NestedSaturation,
    /// UAV mass M \[kg\].
    pub mass: f64,
    /// Gravity g [m/s^2].
    pub gravity: f64,
}

impl PositionLaw {
    /// The control vector v_c \[N\]. No acceleration feed-forward (the paper's x*, y* are constant).
    #[inline]
    pub fn control_vector(&self, x: &State, r: &ReferenceSample) -> Vector2<f64> {
        let e = Vector2::new(x[idx::X] - r.x.value, x[idx::Y] - r.y.value);
        let e_dot = Vector2::new(x[idx::RATE + idx::X] - r.x.d1, x[idx::RATE + idx::Y] - r.y.d1);
        Vector2::new(0.0, self.mass * self.gravity) - self.gains.eval(e, e_dot)
    }
}

/// Attitude law, eqs. (20)-(22), and the flap mapping `F = tau / c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeLaw {
    /// k_P [N m/rad]
    pub kp: f64,
    /// k_D \[s\] (printed form: the derivative gain is k_P k_D)
    pub kd: f64,
    /// r \[m\]
    pub r: f64,
    /// h \[m\]
    pub h: f64,
    /// c \[m\]
    pub c: f64,
}

impl AttitudeLaw {
    /// Feed-forward `tau_FF = -(d_m - h) f_e + (r + d_e) f_m`, eq. (21) [N m].
    #[inline]
    pub fn feed_forward(&self, x: &State, f_e: f64, f_m: f64) -> f64 {
        -(x[idx::D_M] - self.h) * f_e + (self.r + x[idx::D_E]) * f_m
    }
    /// Feedback `tau_FB = -k_P((theta - theta_c) + k_D theta_dot)`, eq. (22) [N m].
    #[inline]
    pub fn feedback(&self, x: &State, theta_c: f64) -> f64 {
        -self.kp * ((x[idx::THETA] - theta_c) + self.kd * x[idx::RATE + idx::THETA])
    }
}

/// Which control law (`controller.kind`), for the family whose input is `I`: one enum for the
/// planar (`ControllerKind`, `I = Input`) and the 3-D (`spatial::control::ControllerKind3`, `I =
/// Input3`) laws, which are the same laws on each family's cascade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControllerKind<I = Input> {
    /// The paper's modified thrust vectoring (Sec. III; in 3-D the arm, position, modified
    /// vectoring and attitude with tau_FF laws extended).
    Paper,
    /// Standard thrust vectoring that ignores the arm's reaction forces (Fig. 2, left; in 3-D
    /// `T = |v_c|`, `w = [0, 0, |v_c|]`, `tau = tau_FB`).
    VtolBaseline,
    /// A constant input (`u = [T, F, f_m, f_e]`, 3-D `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`).
    OpenLoop(I),
    /// The paper's law with integral action on the UAV position loop
    /// ([`crate::interaction::PaperIntegral`]).
    PaperIntegral(crate::interaction::IntegralGains),
    /// Cartesian impedance of the end effector on the paper's UAV loop
    /// ([`crate::interaction::Impedance`]).
    Impedance(crate::interaction::ImpedanceGains),
    /// Cartesian impedance made passive by an energy tank ([`crate::interaction::EnergyTank`]).
    EnergyTank(crate::interaction::EnergyTankGains),
    /// The arm's set point shaped from the measured contact force
    /// ([`crate::interaction::Admittance`]).
    Admittance(crate::interaction::AdmittanceGains),
    /// Explicit force regulation along the wall normal on the force sensor's reading
    /// ([`crate::interaction::HybridForce`]).
    HybridForce(crate::interaction::HybridForceGains),
    /// The same regulation on a momentum observer's estimate of the contact force, no sensor
    /// ([`crate::interaction::ObserverForce`]).
    ObserverForce(crate::interaction::ObserverForceGains),
}

impl<I> ControllerKind<I> {
    /// The name a scenario file uses (`"paper"`, `"vtol-baseline"`, `"open-loop"`, ...).
    pub const fn as_str(&self) -> &'static str {
        match self {
            ControllerKind::Paper => "paper",
            ControllerKind::VtolBaseline => "vtol-baseline",
            ControllerKind::OpenLoop(_) => "open-loop",
            ControllerKind::PaperIntegral(_) => "paper-integral",
            ControllerKind::Impedance(_) => "impedance",
            ControllerKind::EnergyTank(_) => "energy-tank",
            ControllerKind::Admittance(_) => "admittance",
            ControllerKind::HybridForce(_) => "hybrid-force",
            ControllerKind::ObserverForce(_) => "observer-force",
        }
    }
}

/// What a controller reads at a control sample: the state `[q, q_dot]` as the sensors report it
/// and the force sensor's reading f_c \[N\] (the one measurement shape of every family,
/// [`crate::family::Reading`]; `Measurement::new(state, f_c)` as before).
pub type Measurement = crate::family::Reading<State>;

/// The planar family's controller space: [`Measurement`], [`ReferenceSample`], [`ControlOutput`].
impl Space for Planar {
    type Measurement = Measurement;
    type Reference = ReferenceSample;
    type Output = ControlOutput;
}

/// What a law estimates or stores internally, recorded as trajectory columns (`f_c_est`,
/// `k_est`, `tank_energy`, `d_e_cmd`); NaN where the law has no such quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    /// Estimated contact force f_c_hat \[N\] (laws that observe the contact force).
    pub f_c_estimate: f64,
    /// Estimated wall stiffness k_hat \[N/m\] (recursive least squares).
    pub stiffness_estimate: f64,
    /// Energy in the tank of a passivity-based law \[J\].
    pub tank_energy: f64,
    /// The d_e set point the law commanded when it is not the reference's d_e* \[m\]: the
    /// admittance's shaped set point `d_e* - x_a`, the guarded approach's stroke end `d_max`
    /// (docs/interaction.md, "The guarded approach"); NaN where the law follows d_e* as given or
    /// commands a force.
    pub d_e_command: f64,
}

impl Diagnostics {
    /// Nothing estimated.
    pub const NONE: Self =
        Self { f_c_estimate: f64::NAN, stiffness_estimate: f64::NAN, tank_energy: f64::NAN, d_e_command: f64::NAN };
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self::NONE
    }
}

/// A sampled control law: `update` is called every control period with the measured state and
/// the reference sample; its state between samples lives in [`Controller::Memory`], owned by the
/// caller (the runner keeps it in its mutable run data), so the law itself stays constant and can
/// be shared by many runs.
///
/// The returned [`ControlOutput::commanded`] is what the law asks for; the runner clamps it to the
/// actuator ranges (filling `input` and `saturated`). Laws without an attitude reference or a
/// control vector leave `theta_c` and `v_c` NaN ([`ControlOutput::from_command`]).
///
/// The trait is generic over the plant family [`Space`]: `Controller` (= `Controller<Planar>`)
/// is a law for the paper's planar vehicle, `Controller<Spatial>` one for the 3-D vehicle of
/// [`crate::spatial`] (its measurement, reference and output types).
pub trait Controller<S: Space = Planar> {
    /// The law's state between samples (integrators, observers, filters); `()` for static laws.
    type Memory: Clone + core::fmt::Debug;

    /// The memory at the start of a run.
    fn init(&self) -> Self::Memory;

    /// Put `mem` back to the start-of-run state.
    fn reset(&self, mem: &mut Self::Memory) {
        *mem = self.init();
    }

    /// One control sample at time `t` \[s\]: `measured` is what the sensors report (the state
    /// `[q, q_dot]` and the force sensor's contact-force reading), `reference` the reference
    /// sample at `t`.
    fn update(&self, mem: &mut Self::Memory, t: f64, measured: &S::Measurement, reference: &S::Reference) -> S::Output;

    /// Prop. 1's bound on `|[f_e, f_m]|` for references whose joint accelerations are bounded by
    /// `max_ref_accel` [m/s^2], if the law has such a bound (monitors report the ratio) \[N\].
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        let _ = max_ref_accel;
        None
    }
}

impl<S: Space, C: Controller<S> + ?Sized> Controller<S> for &C {
    type Memory = C::Memory;
    fn init(&self) -> Self::Memory {
        (**self).init()
    }
    fn update(&self, mem: &mut Self::Memory, t: f64, measured: &S::Measurement, reference: &S::Reference) -> S::Output {
        (**self).update(mem, t, measured, reference)
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        (**self).arm_force_bound(max_ref_accel)
    }
}

/// The controllers a scenario file can name (`controller.kind`): the laws, their parameters and
/// the actuator ranges the arm forces are clamped to before eq. (16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShippedController {
    /// Which law.
    pub kind: ControllerKind,
    /// Arm law (eqs. 7-9).
    pub arm: ArmLaw,
    /// Position law (eqs. 17-18).
    pub position: PositionLaw,
    /// Attitude law (eqs. 20-22).
    pub attitude: AttitudeLaw,
    /// Actuator ranges every input is clamped to.
    pub limits: ActuatorLimits,
}

/// Internal state of a [`ShippedController`] between samples: the paper's laws are static; the
/// interaction laws ([`crate::interaction`]) keep their integrators, observers and tanks here,
/// one field per law (only the running law's field changes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerMemory {
    /// Number of samples taken so far.
    pub samples: u64,
    /// The interaction laws' memories.
    pub law: LawMemory,
}

/// The memory of each interaction law ([`ControllerMemory::law`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawMemory {
    /// `paper-integral`.
    pub integral: crate::interaction::IntegralMemory,
    /// `energy-tank`.
    pub energy_tank: crate::interaction::EnergyTankMemory,
    /// `admittance`.
    pub admittance: crate::interaction::AdmittanceMemory,
    /// `hybrid-force`.
    pub hybrid: crate::interaction::HybridForceMemory,
    /// `observer-force`.
    pub observer: crate::interaction::ObserverForceMemory,
}

/// Everything a control sample produces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlOutput {
    /// Inputs applied (clamped to the actuator ranges).
    pub input: Input,
    /// Inputs commanded before clamping.
    pub commanded: Input,
    /// Which of [T, F, f_m, f_e] were clamped.
    pub saturated: [bool; 4],
    /// Attitude reference theta_c \[rad\] (NaN for open loop).
    pub theta_c: f64,
    /// Control vector v_c \[N\] (NaN for open loop).
    pub v_c: [f64; 2],
    /// Assumption (15) violated at this sample: |v_c| = 0 or |T_c - f_m| = 0.
    pub assumption_15_violated: bool,
    /// |v_c|^2 < f_e^2 at this sample, so eq. (16)'s square root was clipped at zero: `s = 0`,
    /// `T_c = f_m`, `theta_c = arg(v_c) - sign(f_e) pi/2`; the force achieved then points along
    /// v_c but has magnitude |f_e| > |v_c|. Paper law only (the baseline takes no such root).
    pub vc_below_fe: bool,
    /// The law's estimates and internal energies (NaN where it has none).
    pub diagnostics: Diagnostics,
}

impl Controller for ShippedController {
    type Memory = ControllerMemory;
    fn init(&self) -> ControllerMemory {
        let laws = self.laws();
        let mut law = LawMemory::default();
        if let ControllerKind::PaperIntegral(gains) = self.kind {
            law.integral = crate::interaction::PaperIntegral { paper: laws, gains }.init();
        }
        if let ControllerKind::EnergyTank(gains) = self.kind {
            law.energy_tank = crate::interaction::EnergyTank { paper: laws, gains }.init();
        }
        if let ControllerKind::Admittance(gains) = self.kind {
            law.admittance = crate::interaction::Admittance { paper: laws, gains }.init();
        }
        if let ControllerKind::HybridForce(gains) = self.kind {
            law.hybrid = crate::interaction::HybridForce { paper: laws, gains }.init();
        }
        if let ControllerKind::ObserverForce(gains) = self.kind {
            law.observer = crate::interaction::ObserverForce { paper: laws, gains }.init();
        }
        ControllerMemory { samples: 0, law }
    }
    fn update(&self, mem: &mut ControllerMemory, t: f64, m: &Measurement, r: &ReferenceSample) -> ControlOutput {
        self.sample_at(mem, t, m, r)
    }
    fn arm_force_bound(&self, max_ref_accel: f64) -> Option<f64> {
        match self.kind {
            ControllerKind::Impedance(gains) => {
                crate::interaction::Impedance { paper: self.laws(), gains }.arm_force_bound(max_ref_accel)
            }
            ControllerKind::EnergyTank(gains) => {
                crate::interaction::EnergyTank { paper: self.laws(), gains }.arm_force_bound(max_ref_accel)
            }
            // force regulation replaces the arm loop in contact: no nested-saturation bound
            ControllerKind::HybridForce(_) | ControllerKind::ObserverForce(_) => None,
            _ => Some(self.arm.force_bound(max_ref_accel)),
        }
    }
}

/// A law whose command is set from outside before each control period: the memory *is* the
/// command. For hardware-in-the-loop loops, agents (reinforcement learning) and bindings to other
/// languages: write `data.memory = u` and step the runner; clamping, actuator dynamics, metrics and
/// recording apply as for any law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExternalCommand {
    /// The command before the first one is set (e.g. hover thrust) [T, F, f_m, f_e].
    pub initial: Input,
}

impl Controller for ExternalCommand {
    type Memory = Input;
    fn init(&self) -> Input {
        self.initial
    }
    fn update(&self, mem: &mut Input, _t: f64, _measured: &Measurement, _reference: &ReferenceSample) -> ControlOutput {
        ControlOutput::from_command(*mem)
    }
}

impl ControlOutput {
    /// The output of a law that only commands inputs: `input = commanded = u` (the runner clamps
    /// it), no attitude reference or control vector (NaN), no assumption flags.
    pub fn from_command(u: Input) -> Self {
        Self { input: u, commanded: u, theta_c: f64::NAN, v_c: [f64::NAN; 2], ..Self::default() }
    }

    /// Clamp the command to the actuator ranges: `input` and `saturated` are recomputed from
    /// `commanded` (idempotent for an output that was clamped already).
    #[inline]
    pub fn clamp_to(&mut self, limits: &ActuatorLimits) {
        let (input, saturated) = clamp_all(limits, &self.commanded);
        self.input = input;
        self.saturated = saturated;
    }
}

/// The paper's cascade without the choice of law: the arm, position and attitude laws and the
/// actuator ranges. [`PaperLaws::cascade`] is eqs. (16), (20)-(22) for any commanded arm forces
/// and control vector, so laws that change only the arm loop (impedance, force regulation) or
/// only the position loop (integral action) reuse the paper's thrust vectoring unchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperLaws {
    /// Arm law (eqs. 7-9).
    pub arm: ArmLaw,
    /// Position law (eqs. 17-18).
    pub position: PositionLaw,
    /// Attitude law (eqs. 20-22).
    pub attitude: AttitudeLaw,
    /// Actuator ranges the arm forces are clamped to before eq. (16).
    pub limits: ActuatorLimits,
}

/// Which thrust vectoring [`PaperLaws::cascade`] applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Vectoring {
    /// The paper's modified thrust vectoring, eq. (16), with tau_FF of eq. (21).
    Modified,
    /// Standard thrust vectoring that ignores the arm: `T = |v_c|`, `theta_c = arg(v_c)`,
    /// `tau = tau_FB`.
    Standard,
}

impl PaperLaws {
    /// The paper's cascade with the scenario files' default gains (the docking set: Table II's
    /// k*, lambda* with eps = 0.3, eps_m = 0.2, k_P = 80, k_D = 0.35 in eq. 22's printed form,
    /// stable in both models at 1 kHz, docs/paper-notes.md), built on the parameters `p` the
    /// controller believes, with actuator ranges `limits`.
    pub fn docking(p: &crate::params::PlantParams, limits: ActuatorLimits) -> Self {
        PaperLaws {
            arm: ArmLaw {
                gains: NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.2),
                mass: p.effector_mass,
                gravity: p.gravity,
                kappa_sign: -1.0,
            },
            position: PositionLaw {
                gains: NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.3),
                mass: p.uav_mass,
                gravity: p.gravity,
            },
            attitude: AttitudeLaw { kp: 80.0, kd: 0.35, r: p.r, h: p.h, c: p.c },
            limits,
        }
    }

    /// The UAV part of one sample: the commanded arm forces `arm_command = [f_e, f_m]` \[N\] are
    /// clamped to their ranges, then thrust vectoring turns the control vector `v_c` \[N\] and the
    /// applied arm forces into `T`, `theta_c` and the flap force (eqs. 16, 20-22). Returns the
    /// clamped output with its saturation and assumption flags.
    pub fn cascade(
        &self,
        x: &State,
        arm_command: Vector2<f64>,
        v_c: Vector2<f64>,
        vectoring: Vectoring,
    ) -> ControlOutput {
        let lim = &self.limits;
        let fa = arm_command;
        let (f_e, sat_fe) = lim.f_e.clamp(fa.x);
        let (f_m, sat_fm) = lim.f_m.clamp(fa.y);
        let vc2 = v_c.norm_squared();
        let (t_c, theta_c, tau, s) = match vectoring {
            Vectoring::Modified => {
                // eq. (16) (with eq. 13): R(theta_c)[-f_e, T_c - f_m] = v_c
                let s = libm::sqrt((vc2 - f_e * f_e).max(0.0));
                let theta_c = arg(v_c) + arg(Vector2::new(f_e, s));
                let tau = self.attitude.feed_forward(x, f_e, f_m) + self.attitude.feedback(x, theta_c);
                (s + f_m, theta_c, tau, s)
            }
            Vectoring::Standard => {
                let theta_c = arg(v_c);
                let tau = self.attitude.feedback(x, theta_c);
                let t = libm::sqrt(vc2);
                (t, theta_c, tau, t)
            }
        };
        let commanded = Input { thrust: t_c, flap: tau / self.attitude.c, f_m: fa.y, f_e: fa.x };
        let (thrust, sat_t) = lim.thrust.clamp(t_c);
        let (flap, sat_f) = lim.flap.clamp(commanded.flap);
        ControlOutput {
            input: Input { thrust, flap, f_m, f_e },
            commanded,
            saturated: [sat_t, sat_f, sat_fm, sat_fe],
            theta_c,
            v_c: [v_c.x, v_c.y],
            assumption_15_violated: vc2 <= 0.0 || s <= 0.0,
            // Only the paper's law takes this root; the baseline's T = |v_c| never clips.
            vc_below_fe: vectoring == Vectoring::Modified && vc2 < f_e * f_e,
            diagnostics: Diagnostics::NONE,
        }
    }

    /// The paper's law (arm eqs. 7-9, position eqs. 17-18) through [`PaperLaws::cascade`].
    #[inline]
    pub fn paper(&self, x: &State, r: &ReferenceSample, vectoring: Vectoring) -> ControlOutput {
        self.cascade(x, self.arm.forces(x, r), self.position.control_vector(x, r), vectoring)
    }
}

impl ShippedController {
    /// A controller of `kind` on the cascade `laws`.
    pub fn from_laws(kind: ControllerKind, laws: PaperLaws) -> Self {
        let PaperLaws { arm, position, attitude, limits } = laws;
        ShippedController { kind, arm, position, attitude, limits }
    }

    /// The paper's cascade this controller is built on (its laws and actuator ranges).
    #[inline]
    pub fn laws(&self) -> PaperLaws {
        PaperLaws { arm: self.arm, position: self.position, attitude: self.attitude, limits: self.limits }
    }

    /// One control sample of a static law (paper, vtol-baseline, open-loop) at the measured state
    /// `x` with references `r`: the law is static, so `t` enters only through `r`, and these
    /// laws read no force sensor. For every kind use [`Controller::update`].
    pub fn sample(&self, mem: &mut ControllerMemory, x: &State, r: &ReferenceSample) -> ControlOutput {
        self.sample_at(mem, 0.0, &Measurement::new(*x, f64::NAN), r)
    }

    /// One control sample of any kind at time `t` \[s\] ([`Controller::update`]).
    pub fn sample_at(&self, mem: &mut ControllerMemory, t: f64, m: &Measurement, r: &ReferenceSample) -> ControlOutput {
        mem.samples += 1;
        let x = &m.state;
        match self.kind {
            ControllerKind::OpenLoop(u) => {
                let (input, saturated) = clamp_all(&self.limits, &u);
                ControlOutput { input, saturated, ..ControlOutput::from_command(u) }
            }
            ControllerKind::Paper => self.laws().paper(x, r, Vectoring::Modified),
            ControllerKind::VtolBaseline => self.laws().paper(x, r, Vectoring::Standard),
            ControllerKind::PaperIntegral(gains) => {
                let law = crate::interaction::PaperIntegral { paper: self.laws(), gains };
                law.update(&mut mem.law.integral, t, m, r)
            }
            ControllerKind::Impedance(gains) => {
                crate::interaction::Impedance { paper: self.laws(), gains }.update(&mut (), t, m, r)
            }
            ControllerKind::EnergyTank(gains) => {
                let law = crate::interaction::EnergyTank { paper: self.laws(), gains };
                law.update(&mut mem.law.energy_tank, t, m, r)
            }
            ControllerKind::Admittance(gains) => {
                let law = crate::interaction::Admittance { paper: self.laws(), gains };
                law.update(&mut mem.law.admittance, t, m, r)
            }
            ControllerKind::HybridForce(gains) => {
                let law = crate::interaction::HybridForce { paper: self.laws(), gains };
                law.update(&mut mem.law.hybrid, t, m, r)
            }
            ControllerKind::ObserverForce(gains) => {
                let law = crate::interaction::ObserverForce { paper: self.laws(), gains };
                law.update(&mut mem.law.observer, t, m, r)
            }
        }
    }

    /// Check of eq. (16): `R(theta_c) [-f_e, T_c - f_m] - v_c` for an unclamped output
    /// (zero when |v_c| >= |f_e|). Used by the tests.
    pub fn thrust_vectoring_residual(out: &ControlOutput) -> Vector2<f64> {
        let c = &out.commanded;
        let r = crate::math::rot(out.theta_c);
        let lhs = r * Vector2::new(-out.input.f_e, c.thrust - out.input.f_m);
        lhs - Vector2::new(out.v_c[0], out.v_c[1])
    }
}

crate::commanded_output!(ControlOutput, Input, [bool; 4]);

fn clamp_all(lim: &ActuatorLimits, u: &Input) -> (Input, [bool; 4]) {
    let (t, a) = lim.thrust.clamp(u.thrust);
    let (f, b) = lim.flap.clamp(u.flap);
    let (m, c) = lim.f_m.clamp(u.f_m);
    let (e, d) = lim.f_e.clamp(u.f_e);
    (Input { thrust: t, flap: f, f_m: m, f_e: e }, [a, b, c, d])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ActuatorLimits, PlantParams};
    use crate::reference::{ReferenceSample, Sample};
    use approx::assert_relative_eq;

    fn controller(kind: ControllerKind) -> ShippedController {
        let limits = ActuatorLimits {
            thrust: crate::params::Range::new(-1e9, 1e9),
            flap: crate::params::Range::new(-1e9, 1e9),
            ..ActuatorLimits::TABLE_I
        };
        ShippedController::from_laws(kind, PaperLaws::docking(&PlantParams::TABLE_I, limits))
    }

    fn refs(x: f64, y: f64, dm: f64, de: f64) -> ReferenceSample {
        let c = |v| Sample { value: v, ..Sample::default() };
        ReferenceSample { x: c(x), y: c(y), d_m: c(dm), d_e: c(de), f_c: c(0.0) }
    }

    #[test]
    fn thrust_vectoring_solves_eq_16_exactly() {
        let ctl = controller(ControllerKind::Paper);
        let mut mem = ControllerMemory::default();
        let mut x = State::zeros();
        x[0] = 0.3;
        x[1] = 0.8;
        x[2] = 0.1;
        x[4] = 0.1;
        x[5] = -0.2;
        x[8] = 0.3;
        let out = ctl.sample(&mut mem, &x, &refs(0.0, 1.0, 0.02, 0.2));
        assert!(!out.vc_below_fe);
        assert_relative_eq!(ShippedController::thrust_vectoring_residual(&out), Vector2::zeros(), epsilon = 1e-12);
    }

    #[test]
    fn hover_equilibrium_commands_the_static_forces() {
        let p = PlantParams::TABLE_I;
        let ctl = controller(ControllerKind::Paper);
        let mut mem = ControllerMemory::default();
        let mut x = State::zeros();
        x[1] = 1.0;
        x[4] = 0.05;
        let out = ctl.sample(&mut mem, &x, &refs(0.0, 1.0, 0.0, 0.05));
        let mg = p.effector_mass * p.gravity;
        assert_relative_eq!(out.input.f_m, mg, epsilon = 1e-12);
        assert_relative_eq!(out.input.f_e, 0.0, epsilon = 1e-12);
        assert_relative_eq!(out.input.thrust, p.uav_mass * p.gravity + mg, epsilon = 1e-12);
        assert_relative_eq!(out.theta_c, 0.0, epsilon = 1e-12);
        // F c = tau_FF = (r + d_e) f_m balances the arm's weight torque
        assert_relative_eq!(out.input.flap * p.c, (p.r + 0.05) * mg, epsilon = 1e-12);
    }

    #[test]
    fn arm_feedback_sign_is_stabilizing_by_default() {
        let ctl = controller(ControllerKind::Paper);
        let mut x = State::zeros();
        x[4] = 0.10; // d_e above its reference
        let f = ctl.arm.forces(&x, &refs(0.0, 0.0, 0.0, 0.05));
        assert!(f.x < 0.0, "an over-extended arm must be pulled back: f_e = {}", f.x);
        let printed = ArmLaw { kappa_sign: 1.0, ..ctl.arm };
        assert!(printed.forces(&x, &refs(0.0, 0.0, 0.0, 0.05)).x > 0.0);
    }

    #[test]
    fn baseline_ignores_the_arm() {
        let ctl = controller(ControllerKind::VtolBaseline);
        let mut mem = ControllerMemory::default();
        let mut x = State::zeros();
        x[1] = 1.0;
        x[4] = 0.05;
        let out = ctl.sample(&mut mem, &x, &refs(0.0, 1.0, 0.0, 0.05));
        let p = PlantParams::TABLE_I;
        assert_relative_eq!(out.input.thrust, p.uav_mass * p.gravity, epsilon = 1e-12);
        assert_relative_eq!(out.input.flap, 0.0, epsilon = 1e-12);
    }

    #[test]
    fn open_loop_is_clamped_and_has_no_attitude_reference() {
        let mut ctl = controller(ControllerKind::OpenLoop(Input { thrust: 50.0, flap: -9.0, f_m: 1.0, f_e: 0.0 }));
        ctl.limits = ActuatorLimits::TABLE_I;
        let out = ctl.sample(&mut ControllerMemory::default(), &State::zeros(), &refs(0.0, 0.0, 0.0, 0.0));
        assert_eq!(out.input, Input { thrust: 30.0, flap: -3.0, f_m: 1.0, f_e: 0.0 });
        assert_eq!(out.saturated, [true, true, false, false]);
        assert!(out.theta_c.is_nan());
    }

    #[test]
    fn vanishing_control_vector_gives_finite_inputs() {
        // Assumption (15) fails: v_c = 0 (the position loop cancels gravity compensation exactly).
        let mut ctl = controller(ControllerKind::Paper);
        ctl.position.gains = NestedSaturation { k1: 1.0, k2: 1.0, lambda1: 1e9, lambda2: 1e9 };
        let mut x = State::zeros();
        // choose y_dot so that kappa_y = k2 (y_dot + k1 y_tilde) = M g exactly, x error zero
        let mg = ctl.position.mass * ctl.position.gravity;
        x[6] = mg;
        x[4] = 0.05;
        let out = ctl.sample(&mut ControllerMemory::default(), &x, &refs(0.0, 0.0, 0.0, 0.05));
        assert_eq!(out.v_c, [0.0, 0.0]);
        assert!(out.assumption_15_violated);
        assert!(out.input.to_array().iter().all(|v| v.is_finite()) && out.theta_c.is_finite(), "{out:?}");
        // T_c = s + f_m with s = 0: the thrust only carries the arm
        assert_relative_eq!(out.commanded.thrust, out.input.f_m, epsilon = 1e-12);
    }

    #[test]
    fn control_vector_smaller_than_the_arm_force_clips_the_root() {
        // |v_c| < |f_e|: eq. (16) has no real solution; s = sqrt(max(.., 0)) = 0 and theta_c
        // points the thrust to cancel as much of f_e as possible.
        let mut ctl = controller(ControllerKind::Paper);
        ctl.position.mass = 0.01; // |v_c| ~ 0.1 N
        ctl.limits.f_e = crate::params::Range::new(-7.0, 7.0);
        let mut x = State::zeros();
        x[4] = 0.0;
        x[9] = -1.0; // d_e moving back fast: a large f_e demand
        let out = ctl.sample(&mut ControllerMemory::default(), &x, &refs(0.0, 0.0, 0.0, 0.1));
        assert!(out.vc_below_fe && out.assumption_15_violated, "{out:?}");
        assert!(out.input.to_array().iter().all(|v| v.is_finite()) && out.theta_c.is_finite());
        // arg([f_e, 0]) = -pi/2 sign(f_e): the commanded direction is rotated a quarter turn
        let a = crate::math::arg(Vector2::new(out.v_c[0], out.v_c[1]));
        assert_relative_eq!(out.theta_c, a - core::f64::consts::FRAC_PI_2 * out.input.f_e.signum(), epsilon = 1e-12);
    }
}
