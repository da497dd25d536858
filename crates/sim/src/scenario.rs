//! Scenario files: TOML per `docs/scenario-contract.md`, with documented defaults, unknown keys
//! rejected everywhere, and validation whose errors name the key, the value and what is allowed.
//!
//! Parsing (serde) and validation are separate: [`ScenarioFile`] mirrors the file one to one;
//! [`Scenario::from_file`] checks it and builds the core's runtime types.

use aeroarm_core::conditions::{DesignInputs, ReferenceBounds, StarGains};
use aeroarm_core::contact::{ContactLaw, Wall};
use aeroarm_core::control::{ArmLaw, AttitudeLaw, ControllerKind, PositionLaw, ShippedController};
use aeroarm_core::math::NestedSaturation;
use aeroarm_core::params::{ActuatorLimits, PlantParams, Range};
use aeroarm_core::plant::{ModelKind, Plant};
use aeroarm_core::reference::{Knot, Reference, ReferenceSample, ReferenceSignal, Signal, Sine};
use aeroarm_core::{state_from, Coords, Input, State};
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// Documented defaults of every key that has one (see docs/scenario.md).
pub mod defaults {
    /// Stable gain set of docs/paper-notes.md: Table II k*, lambda*, with eps = 0.3, eps_m = 0.2,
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
    /// `[limits]` (extension): the envelope outside which a run stops.
    #[serde(default)]
    pub limits: Limits,
    /// `[sensors]` (extension): noise, bias, delay of the measurements.
    #[serde(default)]
    pub sensors: SensorSection,
    /// `[disturbances]` (extension): wind, gusts, pushes.
    #[serde(default)]
    pub disturbances: DisturbanceSection,
}

/// A value per measured state, by state name (unset = 0).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PerState {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub d_m: f64,
    pub d_e: f64,
    pub x_dot: f64,
    pub y_dot: f64,
    pub theta_dot: f64,
    pub d_m_dot: f64,
    pub d_e_dot: f64,
}

impl PerState {
    /// In state order.
    pub fn to_array(self) -> [f64; 10] {
        [
            self.x,
            self.y,
            self.theta,
            self.d_m,
            self.d_e,
            self.x_dot,
            self.y_dot,
            self.theta_dot,
            self.d_m_dot,
            self.d_e_dot,
        ]
    }
}

/// `[sensors]` (extension). Off by default.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSection {
    /// Seed of the noise [-].
    pub seed: u64,
    /// Measurement delay in whole control periods [-].
    pub delay: u32,
    /// Standard deviation of Gaussian noise per state [unit of the state].
    pub noise: PerState,
    /// Constant bias per state [unit of the state].
    pub bias: PerState,
}

/// A value per input, by input name.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PerInput {
    #[serde(default)]
    pub thrust: Option<f64>,
    #[serde(default)]
    pub flap: Option<f64>,
    #[serde(default)]
    pub f_m: Option<f64>,
    #[serde(default)]
    pub f_e: Option<f64>,
}

impl PerInput {
    fn to_array(self, default: f64) -> [f64; 4] {
        [self.thrust, self.flap, self.f_m, self.f_e].map(|v| v.unwrap_or(default))
    }
}

/// `disturbances.gust.model`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum GustName {
    #[default]
    None,
    Dryden,
    OneMinusCosine,
}

/// `[disturbances.gust]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct GustSection {
    /// "none", "dryden" or "one-minus-cosine".
    pub model: GustName,
    /// Dryden: standard deviation of the gust force per axis [N].
    pub intensity: [f64; 2],
    /// Dryden: correlation time [s].
    pub correlation_time: f64,
    /// 1-cosine: peak force per axis [N].
    pub amplitude: [f64; 2],
    /// 1-cosine: start [s].
    pub start: f64,
    /// 1-cosine: length [s].
    pub length: f64,
}

impl Default for GustSection {
    fn default() -> Self {
        Self {
            model: GustName::None,
            intensity: [0.0; 2],
            correlation_time: 1.0,
            amplitude: [0.0; 2],
            start: 0.0,
            length: 1.0,
        }
    }
}

/// `[disturbances.effector_pulse]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PulseSection {
    /// Force on the end effector, inertial frame [N].
    pub force: [f64; 2],
    /// Start [s].
    pub start: f64,
    /// Length [s].
    pub length: f64,
}

/// `[disturbances]` (extension). Off by default.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct DisturbanceSection {
    /// Seed of the gusts [-].
    pub seed: u64,
    /// Constant wind force on the UAV c.g., inertial frame [N].
    pub wind: [f64; 2],
    /// Gusts on the UAV.
    pub gust: GustSection,
    /// A push on the end effector.
    pub effector_pulse: Option<PulseSection>,
}

/// `[limits]` (extension): the envelope of a run. Each check is off unless configured, so that a
/// contract scenario (e.g. an open-loop fall) is simulated as written; the shipped scenarios turn
/// the ground and tilt checks on.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// The ground plane: the run stops as `crashed` when y < ground_y [m] (e.g. 0.0).
    pub ground_y: Option<f64>,
    /// The run stops as `limit` when |theta| > max_tilt [rad].
    pub max_tilt: Option<f64>,
    /// Stroke of the first joint [lo, hi] [m]: the run stops as `limit` outside it.
    pub d_m: Option<[f64; 2]>,
    /// Stroke of the second joint [lo, hi] [m].
    pub d_e: Option<[f64; 2]>,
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
    /// Extension: first-order lag time constant per input [s] (unset = no lag).
    pub time_constant: Option<PerInput>,
    /// Extension: rate limit per input [N/s] (unset = none).
    pub rate_limit: Option<PerInput>,
}

impl Default for ActuatorSection {
    fn default() -> Self {
        let a = ActuatorLimits::TABLE_I;
        let r = |r: Range| [r.lo, r.hi];
        Self {
            thrust: r(a.thrust),
            flap: r(a.flap),
            f_m: r(a.f_m),
            f_e: r(a.f_e),
            time_constant: None,
            rate_limit: None,
        }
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
    /// Extension: viscous friction along the wall mu_v [N s/m] (default 0).
    pub friction_viscous: f64,
    /// Extension: Coulomb friction coefficient mu [-] (default 0).
    pub friction_coulomb: f64,
    /// Extension: Coulomb regularization velocity v_s [m/s] (default 1e-3).
    pub friction_velocity: f64,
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
            friction_viscous: 0.0,
            friction_coulomb: 0.0,
            friction_velocity: 1e-3,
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
    /// `[controller.model]`: the plant parameters the controller believes (nominal model).
    pub model: NominalSection,
}

/// `[controller.model]` (extension): the parameters the controller is built from, each defaulting
/// to the `[plant]` value, so that model uncertainty (true plant != nominal) can be studied.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct NominalSection {
    pub uav_mass: Option<f64>,
    pub uav_inertia: Option<f64>,
    pub link_mass: Option<f64>,
    pub link_inertia: Option<f64>,
    pub effector_mass: Option<f64>,
    pub effector_inertia: Option<f64>,
    pub r: Option<f64>,
    pub h: Option<f64>,
    pub c: Option<f64>,
}

impl NominalSection {
    /// The nominal parameters: the plant's, overridden where the section sets a value.
    pub fn apply(&self, plant: &PlantParams) -> PlantParams {
        PlantParams {
            uav_mass: self.uav_mass.unwrap_or(plant.uav_mass),
            uav_inertia: self.uav_inertia.unwrap_or(plant.uav_inertia),
            link_mass: self.link_mass.unwrap_or(plant.link_mass),
            link_inertia: self.link_inertia.unwrap_or(plant.link_inertia),
            effector_mass: self.effector_mass.unwrap_or(plant.effector_mass),
            effector_inertia: self.effector_inertia.unwrap_or(plant.effector_inertia),
            r: self.r.unwrap_or(plant.r),
            h: self.h.unwrap_or(plant.h),
            c: self.c.unwrap_or(plant.c),
            ..*plant
        }
    }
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
            model: NominalSection::default(),
        }
    }
}

/// One reference entry as written: a number, a knot list or a sine table.
#[derive(Clone, Debug)]
pub enum SignalSpec {
    /// `x = 0.5`
    Constant(f64),
    /// `d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]]`
    Knots(Vec<Knot>),
    /// `d_m = { offset = 0.0, amplitude = 0.05, frequency = 0.2, phase = 0.0 }`
    Sine(SineSpec),
}

/// A sine as written; `offset` and `phase` default to 0.
#[derive(Clone, Debug)]
#[allow(missing_docs)]
pub struct SineSpec {
    pub offset: f64,
    pub amplitude: f64,
    pub frequency: f64,
    pub phase: f64,
}

const SIGNAL_FORMS: &str =
    "a number, a knot list [[t0, v0], [t1, v1], ...], or a sine { offset, amplitude, frequency, phase }";

impl<'de> Deserialize<'de> for SignalSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, MapAccess, SeqAccess, Visitor};
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SignalSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(SIGNAL_FORMS)
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<SignalSpec, E> {
                Ok(SignalSpec::Constant(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<SignalSpec, E> {
                Ok(SignalSpec::Constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<SignalSpec, E> {
                Ok(SignalSpec::Constant(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<SignalSpec, A::Error> {
                let mut knots = Vec::new();
                loop {
                    let bad = |n: usize, why: &str| {
                        de::Error::custom(format!("knot {n} of a knot list must be a pair [t, v] of numbers: {why}"))
                    };
                    match seq.next_element::<Vec<f64>>() {
                        Ok(Some(k)) if k.len() == 2 => knots.push([k[0], k[1]]),
                        Ok(Some(k)) => return Err(bad(knots.len(), &format!("it has {} numbers", k.len()))),
                        Ok(None) => break,
                        Err(e) => {
                            let msg = e.to_string();
                            return Err(bad(knots.len(), msg.trim().lines().last().unwrap_or("")));
                        }
                    }
                }
                Ok(SignalSpec::Knots(knots))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<SignalSpec, A::Error> {
                let (mut offset, mut amplitude, mut frequency, mut phase) = (None, None, None, None);
                while let Some(key) = map.next_key::<String>()? {
                    let slot = match key.as_str() {
                        "offset" => &mut offset,
                        "amplitude" => &mut amplitude,
                        "frequency" => &mut frequency,
                        "phase" => &mut phase,
                        other => {
                            return Err(de::Error::custom(format!(
                                "unknown sine key `{other}`, expected `offset`, `amplitude`, `frequency` or `phase`"
                            )))
                        }
                    };
                    *slot = Some(map.next_value::<f64>()?);
                }
                let need = |v: Option<f64>, k: &str| {
                    v.ok_or_else(|| {
                        de::Error::custom(format!(
                            "a sine needs `amplitude` and `frequency` (`offset` and `phase` default to 0); `{k}` is missing"
                        ))
                    })
                };
                Ok(SignalSpec::Sine(SineSpec {
                    offset: offset.unwrap_or(0.0),
                    amplitude: need(amplitude, "amplitude")?,
                    frequency: need(frequency, "frequency")?,
                    phase: phase.unwrap_or(0.0),
                }))
            }
        }
        d.deserialize_any(V)
    }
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
    /// Dotted key, e.g. `plant.uav_mass`, `initial.q[2]`.
    pub key: String,
    /// The offending value.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
    /// Line and column (1-based) of the value in the file; `None` when the key is not in the file
    /// (its default, or a combination of keys, is at fault).
    pub location: Option<(usize, usize)>,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some((line, col)) => write!(f, "line {line}, column {col}: ")?,
            None => write!(f, "(not set in the file, default used): ")?,
        }
        write!(f, "{} = {}: {}", self.key, self.value, self.allowed)
    }
}

/// Find the line and column of a dotted key path (`a.b[2][0].c`) in TOML text.
fn locate(text: &str, key: &str) -> Option<(usize, usize)> {
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let mut item: &toml_edit::Item = doc.as_item();
    let mut value: Option<&toml_edit::Value> = None;
    let mut span = None;
    for part in key.split('.') {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            match value {
                None => {
                    let (k, it) = item.as_table_like()?.get_key_value(name)?;
                    span = k.span();
                    item = it;
                    value = it.as_value();
                }
                Some(v) => {
                    let (k, v2) = v.as_inline_table()?.get_key_value(name)?;
                    span = k.span();
                    value = Some(v2.as_value()?);
                }
            }
            span = value.and_then(|v| v.span()).or(span);
        }
        for idx in indices.split(['[', ']']).filter(|s| !s.is_empty()) {
            let i: usize = idx.parse().ok()?;
            let v = value?.as_array()?.get(i)?;
            span = v.span().or(span);
            value = Some(v);
        }
    }
    let start = span?.start;
    let before = &text[..start.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, col))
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

impl ReferenceSignal for ReferenceSpec {
    #[inline]
    fn sample(&self, t: f64) -> ReferenceSample {
        self.reference().sample(t)
    }
    fn arm_accel_bound(&self) -> f64 {
        self.reference().arm_accel_bound()
    }
}

/// The realism models of a scenario, validated; `None` where ideal.
#[derive(Clone, Debug, Default)]
pub struct Realism {
    /// Sensors.
    pub sensors: Option<crate::realism::Sensors>,
    /// Actuator dynamics.
    pub actuators: Option<crate::realism::Actuators>,
    /// Disturbances.
    pub disturbances: Option<crate::realism::Disturbances>,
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
    /// The parameters the controller was built from (`[controller.model]` over `[plant]`).
    pub nominal: PlantParams,
    /// The controller.
    pub controller: ShippedController,
    /// Controller rate [Hz].
    pub rate: f64,
    /// Initial state [q, q_dot].
    pub initial: State,
    /// References.
    pub reference: ReferenceSpec,
    /// Timing.
    pub sim: SimConfig,
    /// The envelope (copied from the file).
    pub limits: Limits,
    /// Sensors, actuator dynamics, disturbances (each `None` when ideal).
    pub realism: Realism,
    /// Things that are allowed but probably not meant (e.g. a hover point outside an actuator range).
    pub warnings: Vec<String>,
    /// The file as parsed (for reports and sweeps).
    pub file: ScenarioFile,
}

impl Scenario {
    /// What the paper's design conditions depend on (`aeroarm check`): the masses M, m, the star
    /// gains, eps, eps_m, the actuator ranges and the peak derivatives of the references.
    pub fn design_inputs(&self) -> DesignInputs {
        // the masses the design conditions are evaluated with are the ones the controller believes
        let p = &self.nominal;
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
        Self::from_file(file, default_name).map_err(|mut errors| {
            for e in &mut errors {
                e.location = locate(text, &e.key);
            }
            // in file order; problems with defaults last
            errors.sort_by_key(|e| e.location.unwrap_or((usize::MAX, 0)));
            ScenarioError::Invalid { path: origin.to_string(), errors }
        })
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
        v.non_negative("contact.friction_viscous", c.friction_viscous);
        v.non_negative("contact.friction_coulomb", c.friction_coulomb);
        v.positive("contact.friction_velocity", c.friction_velocity);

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
        let nm = &k.model;
        for (key, val) in [
            ("controller.model.uav_mass", nm.uav_mass),
            ("controller.model.uav_inertia", nm.uav_inertia),
            ("controller.model.effector_mass", nm.effector_mass),
            ("controller.model.c", nm.c),
        ] {
            if let Some(x) = val {
                v.positive(key, x);
            }
        }
        for (key, val) in [
            ("controller.model.link_mass", nm.link_mass),
            ("controller.model.link_inertia", nm.link_inertia),
            ("controller.model.effector_inertia", nm.effector_inertia),
        ] {
            if let Some(x) = val {
                v.non_negative(key, x);
            }
        }
        for (key, val) in [("controller.model.r", nm.r), ("controller.model.h", nm.h)] {
            if let Some(x) = val {
                v.finite(key, x);
            }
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

        let sn = &f.sensors;
        for (i, (n, b)) in sn.noise.to_array().iter().zip(sn.bias.to_array()).enumerate() {
            let name = crate::realism::STATE_NAMES[i];
            v.non_negative(&format!("sensors.noise.{name}"), *n);
            v.finite(&format!("sensors.bias.{name}"), b);
        }
        if sn.delay > 10_000 {
            v.fail("sensors.delay", sn.delay, "at most 10000 control periods");
        }
        for (key, per) in [("actuators.time_constant", &a.time_constant), ("actuators.rate_limit", &a.rate_limit)] {
            if let Some(p) = per {
                for (name, val) in [("thrust", p.thrust), ("flap", p.flap), ("f_m", p.f_m), ("f_e", p.f_e)] {
                    if let Some(x) = val {
                        if key.ends_with("rate_limit") {
                            v.positive(&format!("{key}.{name}"), x);
                        } else {
                            v.non_negative(&format!("{key}.{name}"), x);
                        }
                    }
                }
            }
        }
        let d = &f.disturbances;
        v.finite("disturbances.wind[0]", d.wind[0]);
        v.finite("disturbances.wind[1]", d.wind[1]);
        match d.gust.model {
            GustName::None => {}
            GustName::Dryden => {
                v.non_negative("disturbances.gust.intensity[0]", d.gust.intensity[0]);
                v.non_negative("disturbances.gust.intensity[1]", d.gust.intensity[1]);
                v.positive("disturbances.gust.correlation_time", d.gust.correlation_time);
            }
            GustName::OneMinusCosine => {
                v.finite("disturbances.gust.amplitude[0]", d.gust.amplitude[0]);
                v.finite("disturbances.gust.amplitude[1]", d.gust.amplitude[1]);
                v.finite("disturbances.gust.start", d.gust.start);
                v.positive("disturbances.gust.length", d.gust.length);
            }
        }
        if let Some(p) = &d.effector_pulse {
            v.finite("disturbances.effector_pulse.force[0]", p.force[0]);
            v.finite("disturbances.effector_pulse.force[1]", p.force[1]);
            v.finite("disturbances.effector_pulse.start", p.start);
            v.positive("disturbances.effector_pulse.length", p.length);
        }

        let lim = &f.limits;
        if let Some(g) = lim.ground_y {
            v.finite("limits.ground_y", g);
        }
        if let Some(t) = lim.max_tilt {
            v.positive("limits.max_tilt", t);
        }
        for (key, r) in [("limits.d_m", lim.d_m), ("limits.d_e", lim.d_e)] {
            if let Some(r) = r {
                v.range(key, r);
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
        let wall = if law == ContactLaw::None {
            Wall::NONE
        } else {
            let friction = aeroarm_core::contact::Friction {
                viscous: c.friction_viscous,
                coulomb: c.friction_coulomb,
                velocity_scale: c.friction_velocity,
            };
            Wall { x: c.wall_x, law, unilateral: c.unilateral, friction }
        };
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
        let nominal = k.model.apply(&params);
        let n = &nominal;
        let controller = ShippedController {
            kind: match k.kind {
                ControllerName::Paper => ControllerKind::Paper,
                ControllerName::VtolBaseline => ControllerKind::VtolBaseline,
                ControllerName::OpenLoop => ControllerKind::OpenLoop(Input::from_array(k.input)),
            },
            arm: ArmLaw {
                gains: NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon_m),
                mass: n.effector_mass,
                gravity: n.gravity,
                kappa_sign: match k.kappa_m_sign {
                    KappaSign::Stabilizing => -1.0,
                    KappaSign::Printed => 1.0,
                },
            },
            position: PositionLaw {
                gains: NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon),
                mass: n.uav_mass,
                gravity: n.gravity,
            },
            attitude: AttitudeLaw { kp: k.kp, kd: k.kd, r: n.r, h: n.h, c: n.c },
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
            nominal,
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
            limits: f.limits,
            warnings: hover_warnings(&plant, &controller, &f.initial.q),
            realism: realism_of(f),
            file,
        })
    }
}

fn realism_of(f: &ScenarioFile) -> Realism {
    use crate::realism::{Actuators, Disturbances, Gust, Pulse, Sensors};
    let sn = &f.sensors;
    let sensors = Sensors::new(sn.noise.to_array(), sn.bias.to_array(), sn.delay as usize, sn.seed);
    let a = &f.actuators;
    let actuators = Actuators::new(
        a.time_constant.map_or([0.0; 4], |p| p.to_array(0.0)),
        a.rate_limit.map_or([f64::INFINITY; 4], |p| p.to_array(f64::INFINITY)),
    );
    let d = &f.disturbances;
    let g = &d.gust;
    let gust = match g.model {
        GustName::None => Gust::None,
        GustName::Dryden => Gust::Dryden { intensity: g.intensity, correlation_time: g.correlation_time },
        GustName::OneMinusCosine => Gust::OneMinusCosine { amplitude: g.amplitude, start: g.start, length: g.length },
    };
    let pulse = d.effector_pulse.map(|p| Pulse { force: p.force, start: p.start, length: p.length });
    let disturbances = Disturbances::new(d.wind, gust, pulse, d.seed);
    Realism {
        sensors: (!sensors.is_ideal()).then_some(sensors),
        actuators: (!actuators.is_ideal()).then_some(actuators),
        disturbances: (!disturbances.is_none()).then_some(disturbances),
    }
}

/// Warn when the static hover point lies outside an actuator range the closed loop needs.
fn hover_warnings(plant: &Plant, ctl: &ShippedController, q0: &[f64; 5]) -> Vec<String> {
    if matches!(ctl.kind, ControllerKind::OpenLoop(_)) {
        return Vec::new();
    }
    let p = &plant.params;
    let weight = p.total_mass() * p.gravity;
    let f_m = p.effector_mass * p.gravity;
    let flap = (p.r + q0[4]) * f_m / p.c;
    let l = &ctl.limits;
    let mut w = Vec::new();
    for (key, range, need, what) in [
        ("actuators.thrust", l.thrust, weight, "the total weight (M + m_m + m_e) g"),
        ("actuators.f_m", l.f_m, f_m, "the effector weight m_e g the arm must hold"),
        (
            "actuators.flap",
            l.flap,
            flap,
            "the flap force (r + d_e) m_e g / c that holds the arm's weight torque at the start",
        ),
    ] {
        if !range.contains(need) {
            w.push(format!(
                "{key} = [{}, {}] does not contain {what} = {need:.4} N: the controller cannot hold hover",
                range.lo, range.hi
            ));
        }
    }
    w
}

#[derive(Default)]
struct Validator {
    errors: Vec<KeyError>,
}

impl Validator {
    fn fail(&mut self, key: &str, value: impl fmt::Display, allowed: &str) {
        self.errors.push(KeyError {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
            location: None,
        });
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
