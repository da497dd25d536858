//! Scenario files: TOML per `shared/scenario-contract.md`, with documented defaults, unknown keys
//! rejected everywhere, and validation whose errors name the key, the value and what is allowed.
//!
//! Parsing (serde) and validation are separate: [`ScenarioFile`] mirrors the file one to one;
//! [`Scenario::from_file`] checks it and builds the core's runtime types.

use aeroarm_core::conditions::{DesignInputs, ReferenceBounds, StarGains};
use aeroarm_core::contact::{ContactLaw, Wall};
use aeroarm_core::control::{ArmLaw, AttitudeLaw, Controller, ControllerKind, PositionLaw};
use aeroarm_core::math::NestedSaturation;
use aeroarm_core::params::{ActuatorLimits, PlantParams, Range};
use aeroarm_core::plant::{ModelKind, Plant};
use aeroarm_core::reference::{Knot, Reference, Signal, Sine};
use aeroarm_core::{state_from, Coords, Input, State};
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// Documented defaults of every key that has one (see docs/scenario.md).
pub mod defaults {
    /// Stable gain set of paper/NOTES.md: Table II k*, lambda*, with eps = 0.3, eps_m = 0.2,
    /// k_P = 80, k_D = 0.35 (printed form of eq. 22). Table II's eps = 0.1, eps_m = 0.05,
    /// k_P = 30, k_D = 9 is unstable at 1 kHz in the printed form and so a poor default.
    pub const GAINS: [f64; 8] = [1.0, 150.0, 5.0, 150.0, 0.3, 0.2, 80.0, 0.35];
    /// Controller rate [Hz].
    pub const RATE: f64 = 1000.0;
    /// Integration step [s].
    pub const STEP: f64 = 1e-4;
    /// Output rate [Hz].
    pub const OUTPUT_RATE: f64 = 100.0;
    /// Initial configuration q.
    pub const Q0: [f64; 5] = [0.0, 1.0, 0.0, 0.0, 0.05];
    /// DP5 relative tolerance.
    pub const RTOL: f64 = 1e-9;
    /// DP5 absolute tolerance.
    pub const ATOL: f64 = 1e-12;
}

// ---------------------------------------------------------------------------------------------
// The file, one to one.

/// A scenario file as written (all sections optional except `duration`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Free text; defaults to the file stem.
    pub name: Option<String>,
    /// Simulated duration [s], required.
    pub duration: f64,
    /// `[plant]`
    #[serde(default)]
    pub plant: PlantSection,
    /// `[actuators]`
    #[serde(default)]
    pub actuators: ActuatorSection,
    /// `[initial]`
    #[serde(default)]
    pub initial: InitialSection,
    /// `[contact]`
    #[serde(default)]
    pub contact: ContactSection,
    /// `[controller]`
    #[serde(default)]
    pub controller: ControllerSection,
    /// `[reference]`
    #[serde(default)]
    pub reference: ReferenceSection,
    /// `[sim]`
    #[serde(default)]
    pub sim: SimSection,
}

/// `plant.model`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ModelName {
    /// Lagrangian model, Sec. II-B.
    #[default]
    Full,
    /// Approximated model, eqs. (4)-(6).
    Reduced,
}

/// `[plant]`: Table I and the contract's defaults.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PlantSection {
    pub model: ModelName,
    pub gravity: f64,
    pub uav_mass: f64,
    pub uav_inertia: f64,
    pub link_mass: f64,
    pub link_inertia: f64,
    pub effector_mass: f64,
    pub effector_inertia: f64,
    pub r: f64,
    pub h: f64,
    pub c: f64,
    pub damping: [f64; 5],
}

impl Default for PlantSection {
    fn default() -> Self {
        let p = PlantParams::TABLE_I;
        Self {
            model: ModelName::Full,
            gravity: p.gravity,
            uav_mass: p.uav_mass,
            uav_inertia: p.uav_inertia,
            link_mass: p.link_mass,
            link_inertia: p.link_inertia,
            effector_mass: p.effector_mass,
            effector_inertia: p.effector_inertia,
            r: p.r,
            h: p.h,
            c: p.c,
            damping: p.damping,
        }
    }
}

/// `[actuators]`: ranges `[lo, hi]` of Table I.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ActuatorSection {
    pub thrust: [f64; 2],
    pub flap: [f64; 2],
    pub f_m: [f64; 2],
    pub f_e: [f64; 2],
}

impl Default for ActuatorSection {
    fn default() -> Self {
        let a = ActuatorLimits::TABLE_I;
        let r = |r: Range| [r.lo, r.hi];
        Self { thrust: r(a.thrust), flap: r(a.flap), f_m: r(a.f_m), f_e: r(a.f_e) }
    }
}

/// `[initial]`
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct InitialSection {
    pub q: [f64; 5],
    pub q_dot: [f64; 5],
}

impl Default for InitialSection {
    fn default() -> Self {
        Self { q: defaults::Q0, q_dot: [0.0; 5] }
    }
}

/// `contact.model`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ContactName {
    #[default]
    None,
    KelvinVoigt,
    HuntCrossley,
}

/// `[contact]`
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ContactSection {
    pub model: ContactName,
    pub wall_x: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub exponent: f64,
    /// Extension: `false` lets the wall pull while penetrated (default `true`, never pulls).
    pub unilateral: bool,
}

impl Default for ContactSection {
    fn default() -> Self {
        Self {
            model: ContactName::None,
            wall_x: 1.0,
            stiffness: 1000.0,
            damping: 10.0,
            exponent: 1.5,
            unilateral: true,
        }
    }
}

/// `controller.kind`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ControllerName {
    #[default]
    Paper,
    VtolBaseline,
    OpenLoop,
}

/// `controller.kappa_m_sign` (extension): which sign of kappa_m in eq. (7).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KappaSign {
    /// `-kappa_m`: negative feedback (the physically correct law; default).
    #[default]
    Stabilizing,
    /// `+kappa_m` as printed in eq. (7): positive feedback, the arm diverges.
    Printed,
}

/// `[controller]`
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ControllerSection {
    pub kind: ControllerName,
    pub rate: f64,
    pub k1: f64,
    pub k2: f64,
    pub lambda1: f64,
    pub lambda2: f64,
    pub epsilon: f64,
    pub epsilon_m: f64,
    pub kp: f64,
    pub kd: f64,
    pub input: [f64; 4],
    pub kappa_m_sign: KappaSign,
}

impl Default for ControllerSection {
    fn default() -> Self {
        let g = defaults::GAINS;
        Self {
            kind: ControllerName::Paper,
            rate: defaults::RATE,
            k1: g[0],
            k2: g[1],
            lambda1: g[2],
            lambda2: g[3],
            epsilon: g[4],
            epsilon_m: g[5],
            kp: g[6],
            kd: g[7],
            input: [0.0; 4],
            kappa_m_sign: KappaSign::Stabilizing,
        }
    }
}

/// One reference entry as written: a number, a knot list or a sine table.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum SignalSpec {
    /// `x = 0.5`
    Constant(f64),
    /// `d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]]`
    Knots(Vec<Knot>),
    /// `d_m = { offset = 0.0, amplitude = 0.05, frequency = 0.2, phase = 0.0 }`
    Sine(SineSpec),
}

/// A sine as written; `offset` and `phase` default to 0.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SineSpec {
    #[serde(default)]
    pub offset: f64,
    pub amplitude: f64,
    pub frequency: f64,
    #[serde(default)]
    pub phase: f64,
}

impl SignalSpec {
    /// The core signal, borrowing the knots.
    pub fn signal(&self) -> Signal<'_> {
        match self {
            SignalSpec::Constant(v) => Signal::Constant(*v),
            SignalSpec::Knots(k) => Signal::Knots(k),
            SignalSpec::Sine(s) => {
                Signal::Sine(Sine { offset: s.offset, amplitude: s.amplitude, frequency: s.frequency, phase: s.phase })
            }
        }
    }
}

/// `[reference]`: x*, y*, d_m*, d_e*; each defaults to the initial value of its coordinate.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ReferenceSection {
    pub x: Option<SignalSpec>,
    pub y: Option<SignalSpec>,
    pub d_m: Option<SignalSpec>,
    pub d_e: Option<SignalSpec>,
}

/// `sim.integrator`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorName {
    /// Fixed-step classic RK4 with event splitting.
    #[default]
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with dense output and event location.
    Dp5,
}

/// `[sim]`
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SimSection {
    pub integrator: IntegratorName,
    /// RK4: the step; DP5: the grid on which control samples and output rows lie.
    pub step: f64,
    pub output_rate: f64,
    /// DP5 only.
    pub rtol: f64,
    /// DP5 only.
    pub atol: f64,
    /// DP5 only; default: one control period.
    pub max_step: Option<f64>,
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            integrator: IntegratorName::Rk4,
            step: defaults::STEP,
            output_rate: defaults::OUTPUT_RATE,
            rtol: defaults::RTOL,
            atol: defaults::ATOL,
            max_step: None,
        }
    }
}

/// The names as written in scenario files (for reports).
macro_rules! names {
    ($($t:ty { $($v:ident => $s:literal),* })*) => {$(
        impl $t {
            /// The name as written in a scenario file.
            pub fn as_str(self) -> &'static str {
                match self { $(Self::$v => $s),* }
            }
        }
    )*};
}

names! {
    ModelName { Full => "full", Reduced => "reduced" }
    ContactName { None => "none", KelvinVoigt => "kelvin-voigt", HuntCrossley => "hunt-crossley" }
    ControllerName { Paper => "paper", VtolBaseline => "vtol-baseline", OpenLoop => "open-loop" }
    IntegratorName { Rk4 => "rk4", Dp5 => "dp5" }
    KappaSign { Stabilizing => "stabilizing", Printed => "printed" }
}

// ---------------------------------------------------------------------------------------------
// Errors.

/// One problem with one key.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyError {
    /// Dotted key, e.g. `plant.uav_mass`.
    pub key: String,
    /// The offending value as written.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.key, self.value, self.allowed)
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// path
        path: String,
        /// cause
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type, a missing required key or an unknown key.
    #[error("{path}: {message}")]
    Parse {
        /// path
        path: String,
        /// the parser's message (names the line, column and key)
        message: String,
    },
    /// Values out of their allowed ranges.
    #[error("{path}: invalid scenario:\n{}", .errors.iter().map(|e| format!("  - {e}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// path
        path: String,
        /// every problem found
        errors: Vec<KeyError>,
    },
}

// ---------------------------------------------------------------------------------------------
// The validated scenario.

/// Which integrator, configured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegratorConfig {
    /// RK4 with step = `SimConfig::step`.
    Rk4,
    /// DP5 with these tolerances.
    Dp5 {
        /// relative tolerance
        rtol: f64,
        /// absolute tolerance
        atol: f64,
        /// largest step [s]
        max_step: f64,
    },
}

/// Timing of a run, on the integration-step grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Integrator.
    pub integrator: IntegratorConfig,
    /// Integration step (grid) h [s].
    pub step: f64,
    /// Total number of grid steps (duration / h).
    pub steps: u64,
    /// Grid steps per control period.
    pub steps_per_control: u64,
    /// Grid steps per output row.
    pub steps_per_output: u64,
    /// Output rate [Hz].
    pub output_rate: f64,
}

/// Owned references (the core's [`Reference`] borrows from this).
#[derive(Clone, Debug)]
#[allow(missing_docs)]
pub struct ReferenceSpec {
    pub x: SignalSpec,
    pub y: SignalSpec,
    pub d_m: SignalSpec,
    pub d_e: SignalSpec,
}

impl ReferenceSpec {
    /// The core reference.
    pub fn reference(&self) -> Reference<'_> {
        Reference { x: self.x.signal(), y: self.y.signal(), d_m: self.d_m.signal(), d_e: self.d_e.signal() }
    }
}

/// A validated, ready-to-run scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Duration [s].
    pub duration: f64,
    /// The plant (model, parameters, wall).
    pub plant: Plant,
    /// The controller.
    pub controller: Controller,
    /// Controller rate [Hz].
    pub rate: f64,
    /// Initial state [q, q_dot].
    pub initial: State,
    /// References.
    pub reference: ReferenceSpec,
    /// Timing.
    pub sim: SimConfig,
    /// The file as parsed (for reports and sweeps).
    pub file: ScenarioFile,
}

impl Scenario {
    /// What the paper's design conditions depend on (`aeroarm check`): the masses M, m, the star
    /// gains, eps, eps_m, the actuator ranges and the peak derivatives of the references.
    pub fn design_inputs(&self) -> DesignInputs {
        let p = &self.plant.params;
        let k = &self.file.controller;
        DesignInputs {
            uav_mass: p.uav_mass,
            effector_mass: p.effector_mass,
            gravity: p.gravity,
            gains: StarGains { k1: k.k1, k2: k.k2, lambda1: k.lambda1, lambda2: k.lambda2 },
            epsilon: k.epsilon,
            epsilon_m: k.epsilon_m,
            limits: self.controller.limits,
            references: ReferenceBounds::of(&self.reference.reference()),
        }
    }

    /// Read, parse and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ScenarioError::Io { path: path.display().to_string(), source })?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Self::parse(&text, &path.display().to_string(), &stem)
    }

    /// Parse and validate scenario text; `origin` names it in errors, `default_name` is used when
    /// the file has no `name`.
    pub fn parse(text: &str, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        Self::from_file(file, default_name)
            .map_err(|errors| ScenarioError::Invalid { path: origin.to_string(), errors })
    }

    /// Validate a parsed file and build the runtime types. Returns every problem found.
    pub fn from_file(file: ScenarioFile, default_name: &str) -> Result<Self, Vec<KeyError>> {
        let mut v = Validator::default();
        let f = &file;
        v.positive("duration", f.duration);
        if f.duration.is_finite() && f.duration > 1e7 {
            v.fail("duration", f.duration, "at most 1e7 s");
        }

        let p = &f.plant;
        v.non_negative("plant.gravity", p.gravity);
        v.positive("plant.uav_mass", p.uav_mass);
        v.positive("plant.uav_inertia", p.uav_inertia);
        v.non_negative("plant.link_mass", p.link_mass);
        v.non_negative("plant.link_inertia", p.link_inertia);
        v.positive("plant.effector_mass", p.effector_mass);
        v.non_negative("plant.effector_inertia", p.effector_inertia);
        v.finite("plant.r", p.r);
        v.finite("plant.h", p.h);
        v.positive("plant.c", p.c);
        for (i, d) in p.damping.iter().enumerate() {
            v.non_negative(&format!("plant.damping[{i}]"), *d);
        }

        let a = &f.actuators;
        for (k, r) in [("thrust", a.thrust), ("flap", a.flap), ("f_m", a.f_m), ("f_e", a.f_e)] {
            v.range(&format!("actuators.{k}"), r);
        }

        for (i, x) in f.initial.q.iter().enumerate() {
            v.finite(&format!("initial.q[{i}]"), *x);
        }
        for (i, x) in f.initial.q_dot.iter().enumerate() {
            v.finite(&format!("initial.q_dot[{i}]"), *x);
        }

        let c = &f.contact;
        v.finite("contact.wall_x", c.wall_x);
        v.non_negative("contact.stiffness", c.stiffness);
        v.non_negative("contact.damping", c.damping);
        if !(c.exponent.is_finite() && c.exponent > 0.0 && c.exponent <= 10.0) {
            v.fail("contact.exponent", c.exponent, "a number in (0, 10]");
        }

        let k = &f.controller;
        v.positive("controller.rate", k.rate);
        for (key, val) in [
            ("controller.k1", k.k1),
            ("controller.k2", k.k2),
            ("controller.lambda1", k.lambda1),
            ("controller.lambda2", k.lambda2),
            ("controller.epsilon", k.epsilon),
            ("controller.epsilon_m", k.epsilon_m),
        ] {
            v.positive(key, val);
        }
        v.non_negative("controller.kp", k.kp);
        v.non_negative("controller.kd", k.kd);
        for (i, x) in k.input.iter().enumerate() {
            v.finite(&format!("controller.input[{i}]"), *x);
        }

        let r = &f.reference;
        let q0 = f.initial.q;
        let entries = [("x", &r.x, q0[0]), ("y", &r.y, q0[1]), ("d_m", &r.d_m, q0[3]), ("d_e", &r.d_e, q0[4])];
        for (name, spec, _) in &entries {
            if let Some(s) = spec {
                v.signal(&format!("reference.{name}"), s);
            }
        }

        let s = &f.sim;
        v.positive("sim.step", s.step);
        v.positive("sim.output_rate", s.output_rate);
        let mut timing = None;
        if v.errors.is_empty() {
            let steps = v.whole_steps("duration", f.duration, s.step, "duration");
            let per_control = v.whole_steps("controller.rate", 1.0 / k.rate, s.step, "control period 1/rate");
            let per_output =
                v.whole_steps("sim.output_rate", 1.0 / s.output_rate, s.step, "output period 1/output_rate");
            if let (Some(a), Some(b), Some(c)) = (steps, per_control, per_output) {
                timing = Some((a, b, c));
            }
        }
        let integrator = match s.integrator {
            IntegratorName::Rk4 => IntegratorConfig::Rk4,
            IntegratorName::Dp5 => {
                v.positive("sim.rtol", s.rtol);
                v.positive("sim.atol", s.atol);
                let max_step = s.max_step.unwrap_or(1.0 / k.rate);
                if let Some(m) = s.max_step {
                    v.positive("sim.max_step", m);
                }
                IntegratorConfig::Dp5 { rtol: s.rtol, atol: s.atol, max_step }
            }
        };

        if !v.errors.is_empty() {
            return Err(v.errors);
        }
        let (steps, steps_per_control, steps_per_output) = timing.expect("validated above");

        let params = PlantParams {
            gravity: p.gravity,
            uav_mass: p.uav_mass,
            uav_inertia: p.uav_inertia,
            link_mass: p.link_mass,
            link_inertia: p.link_inertia,
            effector_mass: p.effector_mass,
            effector_inertia: p.effector_inertia,
            r: p.r,
            h: p.h,
            c: p.c,
            damping: p.damping,
        };
        let law = match c.model {
            ContactName::None => ContactLaw::None,
            ContactName::KelvinVoigt => ContactLaw::KelvinVoigt { stiffness: c.stiffness, damping: c.damping },
            ContactName::HuntCrossley => {
                ContactLaw::HuntCrossley { stiffness: c.stiffness, damping: c.damping, exponent: c.exponent }
            }
        };
        let wall =
            if law == ContactLaw::None { Wall::NONE } else { Wall { x: c.wall_x, law, unilateral: c.unilateral } };
        let plant = Plant {
            model: match p.model {
                ModelName::Full => ModelKind::Full,
                ModelName::Reduced => ModelKind::Reduced,
            },
            params,
            wall,
        };
        let rng = |r: [f64; 2]| Range::new(r[0], r[1]);
        let limits = ActuatorLimits { thrust: rng(a.thrust), flap: rng(a.flap), f_m: rng(a.f_m), f_e: rng(a.f_e) };
        let controller = Controller {
            kind: match k.kind {
                ControllerName::Paper => ControllerKind::Paper,
                ControllerName::VtolBaseline => ControllerKind::VtolBaseline,
                ControllerName::OpenLoop => ControllerKind::OpenLoop(Input::from_array(k.input)),
            },
            arm: ArmLaw {
                gains: NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon_m),
                mass: p.effector_mass,
                gravity: p.gravity,
                kappa_sign: match k.kappa_m_sign {
                    KappaSign::Stabilizing => -1.0,
                    KappaSign::Printed => 1.0,
                },
            },
            position: PositionLaw {
                gains: NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon),
                mass: p.uav_mass,
                gravity: p.gravity,
            },
            attitude: AttitudeLaw { kp: k.kp, kd: k.kd, r: p.r, h: p.h, c: p.c },
            limits,
        };
        let or_initial = |spec: &Option<SignalSpec>, v0: f64| spec.clone().unwrap_or(SignalSpec::Constant(v0));
        let reference = ReferenceSpec {
            x: or_initial(&r.x, q0[0]),
            y: or_initial(&r.y, q0[1]),
            d_m: or_initial(&r.d_m, q0[3]),
            d_e: or_initial(&r.d_e, q0[4]),
        };
        let initial = state_from(&Coords::from_row_slice(&f.initial.q), &Coords::from_row_slice(&f.initial.q_dot));
        Ok(Scenario {
            name: f.name.clone().unwrap_or_else(|| default_name.to_string()),
            duration: f.duration,
            plant,
            controller,
            rate: k.rate,
            initial,
            reference,
            sim: SimConfig {
                integrator,
                step: s.step,
                steps,
                steps_per_control,
                steps_per_output,
                output_rate: s.output_rate,
            },
            file,
        })
    }
}

#[derive(Default)]
struct Validator {
    errors: Vec<KeyError>,
}

impl Validator {
    fn fail(&mut self, key: &str, value: impl fmt::Display, allowed: &str) {
        self.errors.push(KeyError { key: key.to_string(), value: value.to_string(), allowed: allowed.to_string() });
    }
    fn finite(&mut self, key: &str, x: f64) -> bool {
        if x.is_finite() {
            return true;
        }
        self.fail(key, x, "a finite number");
        false
    }
    fn positive(&mut self, key: &str, x: f64) {
        if self.finite(key, x) && x <= 0.0 {
            self.fail(key, x, "a number > 0");
        }
    }
    fn non_negative(&mut self, key: &str, x: f64) {
        if self.finite(key, x) && x < 0.0 {
            self.fail(key, x, "a number >= 0");
        }
    }
    fn range(&mut self, key: &str, r: [f64; 2]) {
        if self.finite(&format!("{key}[0]"), r[0]) & self.finite(&format!("{key}[1]"), r[1]) && r[0] > r[1] {
            self.fail(key, format!("[{}, {}]", r[0], r[1]), "a range [lo, hi] with lo <= hi (reversed?)");
        }
    }
    fn signal(&mut self, key: &str, s: &SignalSpec) {
        match s {
            SignalSpec::Constant(v) => {
                self.finite(key, *v);
            }
            SignalSpec::Knots(k) => {
                if k.is_empty() {
                    self.fail(key, "[]", "a non-empty knot list [[t0, v0], [t1, v1], ...]");
                }
                for (i, kn) in k.iter().enumerate() {
                    let ok =
                        self.finite(&format!("{key}[{i}][0]"), kn[0]) & self.finite(&format!("{key}[{i}][1]"), kn[1]);
                    if ok && i > 0 && k[i - 1][0].is_finite() && kn[0] <= k[i - 1][0] {
                        self.fail(
                            &format!("{key}[{i}][0]"),
                            kn[0],
                            &format!("knot times strictly increasing (previous knot is at t = {})", k[i - 1][0]),
                        );
                    }
                }
            }
            SignalSpec::Sine(s) => {
                self.finite(&format!("{key}.offset"), s.offset);
                self.finite(&format!("{key}.amplitude"), s.amplitude);
                self.non_negative(&format!("{key}.frequency"), s.frequency);
                self.finite(&format!("{key}.phase"), s.phase);
            }
        }
    }
    /// `span / step` must be a whole number >= 1 (within 1e-6 of one step).
    fn whole_steps(&mut self, key: &str, span: f64, step: f64, what: &str) -> Option<u64> {
        let n = span / step;
        let rounded = n.round();
        if rounded >= 1.0 && (n - rounded).abs() <= 1e-6 && rounded < 1e13 {
            Some(rounded as u64)
        } else {
            let value = if key == "controller.rate" || key == "sim.output_rate" { 1.0 / span } else { span };
            self.fail(
                key,
                value,
                &format!("the {what} ({span} s) must be a whole number of integration steps (sim.step = {step} s); it is {n} steps"),
            );
            None
        }
    }
}
