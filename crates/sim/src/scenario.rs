//! Scenario files: TOML per `docs/scenario-contract.md`, with documented defaults, unknown keys
//! rejected everywhere, and validation whose errors name the key, the value and what is allowed.
//!
//! Parsing (serde) and validation are separate: [`ScenarioFile`] is the file, deserialized where
//! the shapes agree straight into the core's types (`[plant]` into [`PlantParams`], the ranges of
//! `[actuators]` into [`ActuatorLimits`], sines into [`Sine`]); [`Scenario::from_file`] checks it
//! (each type checks its own values) and builds the runtime types. Where the file's shape differs
//! from the runtime type (`[contact]`, the realism sections, `[controller]`), one conversion
//! function each says why.

use aeroarm_core::conditions::{DesignInputs, ReferenceBounds, StarGains};
use aeroarm_core::contact::{ContactLaw, Wall};
use aeroarm_core::control::{ArmLaw, AttitudeLaw, ControllerKind, PositionLaw, ShippedController};
use aeroarm_core::math::NestedSaturation;
use aeroarm_core::params::{ActuatorLimits, PlantParams, Problem};
use aeroarm_core::plant::{ModelKind, Plant};
use aeroarm_core::reference::{Knot, Reference, ReferenceSample, ReferenceSignal, Signal, Sine};
use aeroarm_core::{state_from, Coords, Input, State};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// Documented defaults of every key that has one (see docs/scenario.md).
pub mod defaults {
    /// Stable gain set of docs/paper-notes.md: Table II k*, lambda*, with eps = 0.3, eps_m = 0.2,
    /// k_P = 80, k_D = 0.35 (printed form of eq. 22). Table II's eps = 0.1, eps_m = 0.05,
    /// k_P = 30, k_D = 9 is unstable at 1 kHz in the printed form and so a poor default.
    pub const GAINS: [f64; 8] = [1.0, 150.0, 5.0, 150.0, 0.3, 0.2, 80.0, 0.35];
    /// Controller rate \[Hz\].
    pub const RATE: f64 = 1000.0;
    /// Integration step \[s\].
    pub const STEP: f64 = 1e-4;
    /// Output rate \[Hz\].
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
    /// Simulated duration \[s\], required.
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
    /// `[sensors.force]`: the force/torque sensor on the end effector (ideal when unset).
    pub force: ForceSensorSection,
}

/// `[sensors.force]` (extension): the end effector's force/torque sensor, read by the laws that
/// measure the contact force (`admittance`, `hybrid-force`, the tank's port). Unset: ideal (the
/// true f_c at each sample). Its reading is the trajectory column `f_c_meas`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ForceSensorSection {
    /// Gaussian noise standard deviation \[N\].
    pub noise: f64,
    /// Constant bias \[N\].
    pub bias: f64,
    /// First-order bandwidth \[Hz\] (`inf`, the default, is unfiltered).
    pub bandwidth: f64,
}

impl Default for ForceSensorSection {
    fn default() -> Self {
        Self { noise: 0.0, bias: 0.0, bandwidth: f64::INFINITY }
    }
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
    /// Dryden: standard deviation of the gust force per axis \[N\].
    pub intensity: [f64; 2],
    /// Dryden: correlation time \[s\].
    pub correlation_time: f64,
    /// 1-cosine: peak force per axis \[N\].
    pub amplitude: [f64; 2],
    /// 1-cosine: start \[s\].
    pub start: f64,
    /// 1-cosine: length \[s\].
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
    /// Force on the end effector, inertial frame \[N\].
    pub force: [f64; 2],
    /// Start \[s\].
    pub start: f64,
    /// Length \[s\].
    pub length: f64,
}

/// `[disturbances]` (extension). Off by default.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct DisturbanceSection {
    /// Seed of the gusts [-].
    pub seed: u64,
    /// Constant wind force on the UAV c.g., inertial frame \[N\].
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
    /// The ground plane: the run stops as `crashed` when y < ground_y \[m\] (e.g. 0.0).
    pub ground_y: Option<f64>,
    /// The run stops as `limit` when |theta| > max_tilt \[rad\].
    pub max_tilt: Option<f64>,
    /// Stroke of the first joint [lo, hi] \[m\]: the run stops as `limit` outside it.
    pub d_m: Option<[f64; 2]>,
    /// Stroke of the second joint [lo, hi] \[m\].
    pub d_e: Option<[f64; 2]>,
}

/// `[plant]`: `model` plus the core's [`PlantParams`] (Table I defaults), read as one table so
/// that an unknown key is an error at its line and column naming every allowed key.
pub type PlantSection = Keyed<PlantParams, PlantModel>;

/// The `model` key of `[plant]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantModel {
    /// `plant.model`: "full" (default) or "reduced".
    pub model: ModelKind,
    /// `joint_stops`, `stop_stiffness`, `stop_damping`, `stroke_d_m`, `stroke_d_e` (extension).
    pub stops: crate::stops::StopKeys<2>,
}

impl ExtraKeys for PlantModel {
    const KEYS: &'static [&'static str] =
        &["model", "joint_stops", "stop_stiffness", "stop_damping", "stroke_d_m", "stroke_d_e"];
    const FIRST: bool = true;
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error> {
        if key == "model" {
            self.model = map.next_value()?;
            return Ok(());
        }
        self.stops.read(key, map, &["d_m", "d_e"])
    }
}

/// `[actuators]`: the ranges `[lo, hi]` of Table I (the core's [`ActuatorLimits`]) plus the
/// actuator dynamics of the extension.
pub type ActuatorSection = Keyed<ActuatorLimits, ActuatorDynamics>;

/// The extension keys of `[actuators]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorDynamics {
    /// First-order lag time constant per input \[s\] (unset = no lag).
    pub time_constant: Option<PerInput>,
    /// Rate limit per input [N/s] (unset = none).
    pub rate_limit: Option<PerInput>,
}

impl ExtraKeys for ActuatorDynamics {
    const KEYS: &'static [&'static str] = &["time_constant", "rate_limit"];
    const FIRST: bool = false;
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error> {
        let slot = if key == "time_constant" { &mut self.time_constant } else { &mut self.rate_limit };
        *slot = Some(map.next_value()?);
        Ok(())
    }
}

impl ActuatorDynamics {
    fn validate(&self, v: &mut Validator) {
        for (key, per) in [("actuators.time_constant", &self.time_constant), ("actuators.rate_limit", &self.rate_limit)]
        {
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
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ContactName {
    #[default]
    None,
    KelvinVoigt,
    HuntCrossley,
}

/// `[contact]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ContactSection {
    pub model: ContactName,
    /// x_bar(t) \[m\]: a number (a fixed wall), or a knot list or a sine (a moving wall, see
    /// [`ContactSection::wall_motion`]).
    pub wall_x: SignalSpec,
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

impl ContactSection {
    /// The core's wall (at t = 0 for a moving wall: position x_bar(0), velocity x_bar_dot(0)). The
    /// one conversion of `[contact]`: the file has flat keys (`model`, `wall_x`, `stiffness`,
    /// `damping`, `exponent`, `friction_*`) where the core has the [`ContactLaw`] enum, whose
    /// variants carry only the parameters their law uses, and a
    /// [`Friction`](aeroarm_core::contact::Friction) struct; without a law there is no wall.
    pub fn wall(&self) -> Wall {
        let c = self;
        let law = match c.model {
            ContactName::None => return Wall::NONE,
            ContactName::KelvinVoigt => ContactLaw::KelvinVoigt { stiffness: c.stiffness, damping: c.damping },
            ContactName::HuntCrossley => {
                ContactLaw::HuntCrossley { stiffness: c.stiffness, damping: c.damping, exponent: c.exponent }
            }
        };
        let friction = aeroarm_core::contact::Friction {
            viscous: c.friction_viscous,
            coulomb: c.friction_coulomb,
            velocity_scale: c.friction_velocity,
        };
        let at0 = c.wall_x.signal().sample(0.0);
        Wall { x: at0.value, velocity: at0.d1, law, unilateral: c.unilateral, friction }
    }

    /// The wall position x-bar \[m\] (at t = 0 for a moving wall), `None` without a wall.
    pub fn wall_x(&self) -> Option<f64> {
        (self.model != ContactName::None).then(|| self.wall_x_at(0.0))
    }

    /// The written `wall_x` at time `t` \[s\] (x_bar(t) \[m\], whether or not there is a wall).
    pub fn wall_x_at(&self, t: f64) -> f64 {
        self.wall_x.signal().sample(t).value
    }

    /// The wall's motion x_bar(t) for the runner ([`crate::runner::Model::wall_motion`]): `None`
    /// for a fixed wall (`wall_x` a number) or no wall, so that a fixed wall takes the plant's
    /// path untouched; the knot list or sine otherwise (even one that never moves).
    pub fn wall_motion(&self) -> Option<SignalSpec> {
        match self.wall_x {
            _ if self.model == ContactName::None => None,
            SignalSpec::Constant(_) => None,
            ref moving => Some(moving.clone()),
        }
    }

    fn validate(&self, v: &mut Validator) {
        let c = self;
        v.signal("contact.wall_x", &c.wall_x);
        v.non_negative("contact.stiffness", c.stiffness);
        v.non_negative("contact.damping", c.damping);
        if !(c.exponent.is_finite() && c.exponent > 0.0 && c.exponent <= 10.0) {
            v.fail("contact.exponent", c.exponent, "a number in (0, 10]");
        }
        v.non_negative("contact.friction_viscous", c.friction_viscous);
        v.non_negative("contact.friction_coulomb", c.friction_coulomb);
        v.positive("contact.friction_velocity", c.friction_velocity);
    }
}

impl Default for ContactSection {
    fn default() -> Self {
        Self {
            model: ContactName::None,
            wall_x: SignalSpec::Constant(1.0),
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
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ControllerName {
    #[default]
    Paper,
    VtolBaseline,
    OpenLoop,
    PaperIntegral,
    Impedance,
    EnergyTank,
    Admittance,
    HybridForce,
    ObserverForce,
}

/// `controller.kappa_m_sign` (extension): which sign of kappa_m in eq. (7).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KappaSign {
    /// `-kappa_m`: negative feedback (the physically correct law; default).
    #[default]
    Stabilizing,
    /// `+kappa_m` as printed in eq. (7): positive feedback, the arm diverges.
    Printed,
}

/// `[controller]`: the gains ([`Gains`], kept on [`Scenario::gains`]) plus the keys that choose
/// and build the law ([`ControllerSettings`]).
pub type ControllerSection = Keyed<Gains, ControllerSettings>;

/// The gains of `[controller]` as written: the star gains k1, k2, lambda1, lambda2 of the nested
/// saturations (eqs. 7, 8), their levels eps (position) and eps_m (arm), the attitude PD gains
/// k_P, k_D (eq. 22) and the sign of kappa_m in eq. (7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct Gains {
    pub k1: f64,
    pub k2: f64,
    pub lambda1: f64,
    pub lambda2: f64,
    pub epsilon: f64,
    pub epsilon_m: f64,
    pub kp: f64,
    pub kd: f64,
    pub kappa_m_sign: KappaSign,
}

impl Default for Gains {
    fn default() -> Self {
        let g = defaults::GAINS;
        Self {
            k1: g[0],
            k2: g[1],
            lambda1: g[2],
            lambda2: g[3],
            epsilon: g[4],
            epsilon_m: g[5],
            kp: g[6],
            kd: g[7],
            kappa_m_sign: KappaSign::Stabilizing,
        }
    }
}

impl Gains {
    /// The star gains of the design conditions.
    pub fn star(&self) -> StarGains {
        StarGains { k1: self.k1, k2: self.k2, lambda1: self.lambda1, lambda2: self.lambda2 }
    }

    fn validate(&self, v: &mut Validator) {
        let k = self;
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
    }
}

/// The keys of `[controller]` besides the gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSettings {
    /// `controller.kind`
    pub kind: ControllerName,
    /// `controller.rate` \[Hz\]
    pub rate: f64,
    /// `controller.input`: the constant input of `open-loop` \[N\].
    pub input: [f64; 4],
    /// `[controller.model]`: the plant parameters the controller believes (nominal model).
    pub model: NominalSection,
    /// `[controller.integral]`: the gains of `paper-integral`.
    pub integral: aeroarm_core::interaction::IntegralGains,
    /// `[controller.impedance]`: the gains of `impedance`.
    pub impedance: aeroarm_core::interaction::ImpedanceGains,
    /// `[controller.energy_tank]`: the gains of `energy-tank`.
    pub energy_tank: aeroarm_core::interaction::EnergyTankGains,
    /// `[controller.admittance]`: the gains of `admittance`.
    pub admittance: aeroarm_core::interaction::AdmittanceGains,
    /// `[controller.hybrid]`: the gains of `hybrid-force`.
    pub hybrid: aeroarm_core::interaction::HybridForceGains,
    /// `[controller.observer]`: the gains of `observer-force`.
    pub observer: aeroarm_core::interaction::ObserverForceGains,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        Self {
            kind: ControllerName::Paper,
            rate: defaults::RATE,
            input: [0.0; 4],
            model: NominalSection::default(),
            integral: Default::default(),
            impedance: Default::default(),
            energy_tank: Default::default(),
            admittance: Default::default(),
            hybrid: Default::default(),
            observer: Default::default(),
        }
    }
}

impl ExtraKeys for ControllerSettings {
    const KEYS: &'static [&'static str] =
        &["kind", "rate", "input", "model", "integral", "impedance", "energy_tank", "admittance", "hybrid", "observer"];
    const FIRST: bool = true;
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error> {
        match key {
            "kind" => self.kind = map.next_value()?,
            "rate" => self.rate = map.next_value()?,
            "input" => self.input = map.next_value()?,
            "integral" => self.integral = map.next_value()?,
            "impedance" => self.impedance = map.next_value()?,
            "energy_tank" => self.energy_tank = map.next_value()?,
            "admittance" => self.admittance = map.next_value()?,
            "hybrid" => self.hybrid = map.next_value()?,
            "observer" => self.observer = map.next_value()?,
            _ => self.model = map.next_value()?,
        }
        Ok(())
    }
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
    fn validate(&self, v: &mut Validator) {
        let nm = self;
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
    }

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

/// One signal as written (a `[reference]` entry, `contact.wall_x`): a number, a knot list or a
/// sine table. Serializes back to the same form.
#[derive(Clone, Debug, PartialEq)]
pub enum SignalSpec {
    /// `x = 0.5`
    Constant(f64),
    /// `d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]]`
    Knots(Vec<Knot>),
    /// `d_m = { offset = 0.0, amplitude = 0.05, frequency = 0.2, phase = 0.0 }`
    Sine(Sine),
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
                // not `Sine::deserialize`: these messages name the sine's keys (docs/hardening.md)
                Ok(SignalSpec::Sine(Sine {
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

impl Serialize for SignalSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SignalSpec::Constant(v) => s.serialize_f64(*v),
            SignalSpec::Knots(k) => k.serialize(s),
            SignalSpec::Sine(sine) => sine.serialize(s),
        }
    }
}

impl SignalSpec {
    /// The core signal, borrowing the knots.
    pub fn signal(&self) -> Signal<'_> {
        match self {
            SignalSpec::Constant(v) => Signal::Constant(*v),
            SignalSpec::Knots(k) => Signal::Knots(k),
            SignalSpec::Sine(s) => Signal::Sine(*s),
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
    /// Extension: the contact-force set point f_c* \[N\] of the force-regulating laws
    /// (`hybrid-force`, `observer-force`, `admittance`); default 0, unused by the paper's law.
    pub f_c: Option<SignalSpec>,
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
    ContactName { None => "none", KelvinVoigt => "kelvin-voigt", HuntCrossley => "hunt-crossley" }
    ControllerName {
        Paper => "paper",
        VtolBaseline => "vtol-baseline",
        OpenLoop => "open-loop",
        PaperIntegral => "paper-integral",
        Impedance => "impedance",
        EnergyTank => "energy-tank",
        Admittance => "admittance",
        HybridForce => "hybrid-force",
        ObserverForce => "observer-force"
    }
    IntegratorName { Rk4 => "rk4", Dp5 => "dp5" }
    KappaSign { Stabilizing => "stabilizing", Printed => "printed" }
}

// ---------------------------------------------------------------------------------------------
// Building a scenario as a TOML table (sweeps, the live page), then parsing it once.

/// Set the dotted `key` (`controller.kp`, `initial.q[2]`) of `table` to `value`, creating tables
/// on the way; an index replaces one element of an existing array.
pub fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, tables) = parts.split_last().ok_or("empty key")?;
    let cur = tables_along(table, tables, false)?;
    match last.find('[') {
        None => {
            cur.insert(last.to_string(), value);
        }
        Some(i) => {
            let name = &last[..i];
            let idx: usize =
                last[i + 1..].trim_end_matches(']').parse().map_err(|_| format!("bad index in `{last}`"))?;
            let arr = cur
                .get_mut(name)
                .and_then(toml::Value::as_array_mut)
                .ok_or_else(|| format!("`{name}` is not an array"))?;
            let slot = arr.get_mut(idx).ok_or_else(|| format!("`{name}` has no element {idx}"))?;
            *slot = value;
        }
    }
    Ok(())
}

/// Deep merge: every value of `over` replaces the one at its path in `base` (tables are merged
/// key by key, anything else, arrays included, is replaced whole); the same path walk as
/// [`set_dotted`], except that a table replaces a value in its way.
pub fn merge_table(base: &mut toml::Table, over: toml::Table) {
    fn walk(base: &mut toml::Table, path: &mut Vec<String>, over: toml::Table) {
        for (k, v) in over {
            match v {
                toml::Value::Table(t) => {
                    path.push(k);
                    // the table exists afterwards even when `t` is empty
                    tables_along(base, &path.iter().map(String::as_str).collect::<Vec<_>>(), true)
                        .expect("replaces in its way");
                    walk(base, path, t);
                    path.pop();
                }
                v => {
                    let tables: Vec<&str> = path.iter().map(String::as_str).collect();
                    tables_along(base, &tables, true).expect("replaces in its way").insert(k, v);
                }
            }
        }
    }
    walk(base, &mut Vec::new(), over)
}

/// The table at `path` below `t`, created where missing; a value in the way is an error, or
/// replaced by a table with `replace`.
fn tables_along<'t>(t: &'t mut toml::Table, path: &[&str], replace: bool) -> Result<&'t mut toml::Table, String> {
    let mut cur = t;
    for p in path {
        let entry = cur.entry(p.to_string()).or_insert_with(|| toml::Table::new().into());
        if replace && !entry.is_table() {
            *entry = toml::Table::new().into();
        }
        cur = entry.as_table_mut().ok_or_else(|| format!("`{p}` is not a table"))?;
    }
    Ok(cur)
}

// ---------------------------------------------------------------------------------------------
// One table, two types: a core type and the file's extra keys of the same section.

/// The keys a section has besides those of its core type `T` (e.g. `plant.model` besides
/// [`PlantParams`]).
pub trait ExtraKeys: Default {
    /// The extra keys.
    const KEYS: &'static [&'static str];
    /// Whether messages list them before the core type's keys.
    const FIRST: bool;
    /// Read the value of `key` (one of [`Self::KEYS`]) from `map`.
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error>;
}

/// One TOML table read as a core type `T` (its derived `Deserialize`, defaults and all) plus the
/// extra keys `X`. Unlike `#[serde(flatten)]` it keeps `deny_unknown_fields`: an unknown key is an
/// error at the key's line and column listing every allowed key of the section.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Keyed<T, X> {
    /// The core type's keys.
    pub core: T,
    /// The others.
    pub extra: X,
}

impl<'de, T: Deserialize<'de>, X: ExtraKeys> Deserialize<'de> for Keyed<T, X> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut extra = X::default();
        let core = T::deserialize(keyed::Intercept { inner: d, extra: &mut extra })?;
        Ok(Keyed { core, extra })
    }
}

mod keyed {
    //! `T::deserialize` sees a deserializer whose struct maps skip (and read) the extra keys.
    use super::ExtraKeys;
    use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
    use std::fmt;

    pub(super) struct Intercept<'x, D, X> {
        pub inner: D,
        pub extra: &'x mut X,
    }

    impl<'de, D: de::Deserializer<'de>, X: ExtraKeys> de::Deserializer<'de> for Intercept<'_, D, X> {
        type Error = D::Error;
        fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, D::Error> {
            self.inner.deserialize_any(v)
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _name: &'static str,
            fields: &'static [&'static str],
            v: V,
        ) -> Result<V::Value, D::Error> {
            self.inner.deserialize_map(Wrap { inner: v, fields, extra: self.extra })
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option
            unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
        }
    }

    struct Wrap<'x, V, X> {
        inner: V,
        fields: &'static [&'static str],
        extra: &'x mut X,
    }

    impl<'de, V: Visitor<'de>, X: ExtraKeys> Visitor<'de> for Wrap<'_, V, X> {
        type Value = V::Value;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            self.inner.expecting(f)
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
            self.inner.visit_map(Map { map, fields: self.fields, extra: self.extra })
        }
    }

    struct Map<'x, A, X> {
        map: A,
        fields: &'static [&'static str],
        extra: &'x mut X,
    }

    enum Key<K> {
        Core(K),
        Extra(&'static str),
    }

    impl<'de, A: MapAccess<'de>, X: ExtraKeys> MapAccess<'de> for Map<'_, A, X> {
        type Error = A::Error;
        fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, A::Error> {
            let mut seed = Some(seed);
            loop {
                let key = KeySeed::<K, X> { seed: &mut seed, fields: self.fields, extra: std::marker::PhantomData };
                match self.map.next_key_seed(key)? {
                    None => return Ok(None),
                    Some(Key::Core(k)) => return Ok(Some(k)),
                    Some(Key::Extra(name)) => self.extra.read(name, &mut self.map)?,
                }
            }
        }
        fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> Result<S::Value, A::Error> {
            self.map.next_value_seed(seed)
        }
    }

    /// Reads a key: an extra key, a key of the core type (handed to its field seed), or an error
    /// (raised here, inside the map's key, so that it carries the key's line and column).
    struct KeySeed<'s, K, X> {
        seed: &'s mut Option<K>,
        fields: &'static [&'static str],
        extra: std::marker::PhantomData<X>,
    }

    impl<'de, K: DeserializeSeed<'de>, X: ExtraKeys> DeserializeSeed<'de> for KeySeed<'_, K, X> {
        type Value = Key<K::Value>;
        fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
            d.deserialize_str(self)
        }
    }

    impl<'de, K: DeserializeSeed<'de>, X: ExtraKeys> Visitor<'de> for KeySeed<'_, K, X> {
        type Value = Key<K::Value>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a key")
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
            if let Some(k) = X::KEYS.iter().find(|k| **k == v) {
                return Ok(Key::Extra(k));
            }
            if self.fields.contains(&v) {
                let seed = self.seed.take().expect("one core key per call");
                return seed.deserialize(de::value::StrDeserializer::<E>::new(v)).map(Key::Core);
            }
            let (a, b) = if X::FIRST { (X::KEYS, self.fields) } else { (self.fields, X::KEYS) };
            let all: Vec<String> = a.iter().chain(b).map(|k| format!("`{k}`")).collect();
            // the text of serde's `unknown_field` (whose list must be 'static)
            Err(E::custom(match all.len() {
                0 => format!("unknown field `{v}`, there are no fields"),
                1 => format!("unknown field `{v}`, expected {}", all[0]),
                2 => format!("unknown field `{v}`, expected {} or {}", all[0], all[1]),
                _ => format!("unknown field `{v}`, expected one of {}", all.join(", ")),
            }))
        }
    }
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
pub(crate) fn locate(text: &str, key: &str) -> Option<(usize, usize)> {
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

/// The message of a TOML parse error of `text`: the parser's (line, column, caret and serde's
/// text), and for an unknown key or variant one more line naming its section and the nearest
/// allowed name, e.g. "unknown key `stifness` in `[contact]`; did you mean `stiffness`?".
pub fn toml_error_message(text: &str, e: &toml::de::Error) -> String {
    let message = e.to_string().trim_end().to_string();
    match did_you_mean(text, e) {
        Some(hint) => format!("{message}\n{hint}"),
        None => message,
    }
}

/// "unknown key `K` in [SECTION]; did you mean `NEAR`?" for serde's "unknown field `K`, expected
/// ..." (or variant), when an allowed name is within a small edit distance of `K`.
fn did_you_mean(text: &str, e: &toml::de::Error) -> Option<String> {
    let m = e.message();
    let (what, rest) = if let Some(r) = m.strip_prefix("unknown field `") {
        ("key", r)
    } else {
        ("value", m.strip_prefix("unknown variant `")?)
    };
    let (name, expected) = rest.split_once('`')?;
    let allowed: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    let near = nearest(name, &allowed)?;
    if what == "value" {
        return Some(format!("unknown value `{name}`; did you mean `{near}`?"));
    }
    let section = e.span().map(|s| section_at(text, s.start)).unwrap_or_default();
    let place = if section.is_empty() { "at the top level".to_string() } else { format!("in [{section}]") };
    Some(format!("unknown key `{name}` {place}; did you mean `{near}`?"))
}

/// The table a byte offset of TOML text is in: the last `[header]` (or `[[header]]`) before its
/// line; when the offset is on a header line itself, that header's parent.
fn section_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[').then(|| l.trim_start_matches('[').split(']').next().unwrap_or("").trim().to_string())
    };
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    if let Some(h) = header(&text[line_start..line_end]) {
        return h.rsplit_once('.').map_or(String::new(), |(parent, _)| parent.trim().to_string());
    }
    text[..line_start].lines().rev().find_map(header).unwrap_or_default()
}

/// The allowed name nearest to `name` by edit distance, if it is close: at most 2 edits, and
/// fewer than half of `name`'s characters.
fn nearest<'a>(name: &str, allowed: &[&'a str]) -> Option<&'a str> {
    let (d, best) = allowed.iter().map(|a| (levenshtein(name, a), *a)).min_by_key(|(d, _)| *d)?;
    (d > 0 && d <= 2 && 2 * d < name.chars().count()).then_some(best)
}

/// Edit distance (insertions, deletions, substitutions) between two strings, by characters.
pub fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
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
        /// largest step \[s\]
        max_step: f64,
    },
}

impl IntegratorConfig {
    /// The name as written in a scenario file (`sim.integrator`).
    pub fn as_str(&self) -> &'static str {
        match self {
            IntegratorConfig::Rk4 => IntegratorName::Rk4.as_str(),
            IntegratorConfig::Dp5 { .. } => IntegratorName::Dp5.as_str(),
        }
    }
}

/// Timing of a run, on the integration-step grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Integrator.
    pub integrator: IntegratorConfig,
    /// Integration step (grid) h \[s\].
    pub step: f64,
    /// Total number of grid steps (duration / h).
    pub steps: u64,
    /// Grid steps per control period.
    pub steps_per_control: u64,
    /// Grid steps per output row.
    pub steps_per_output: u64,
    /// Output rate \[Hz\].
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
    pub f_c: SignalSpec,
}

impl ReferenceSpec {
    /// The core reference.
    pub fn reference(&self) -> Reference<'_> {
        Reference {
            x: self.x.signal(),
            y: self.y.signal(),
            d_m: self.d_m.signal(),
            d_e: self.d_e.signal(),
            f_c: self.f_c.signal(),
        }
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
    /// The end effector's force sensor (`None`: ideal, reads the true f_c).
    pub force_sensor: Option<crate::realism::ForceSensor>,
    /// Actuator dynamics.
    pub actuators: Option<crate::realism::Actuators>,
    /// Disturbances.
    pub disturbances: Option<crate::realism::Disturbances>,
}

/// A validated, ready-to-run scenario: the runtime types and, for reports, the few settings
/// that have none (the controller's name and gains, the contact keys as written).
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Duration \[s\].
    pub duration: f64,
    /// The plant (model, parameters, wall).
    pub plant: Plant,
    /// The parameters the controller was built from (`[controller.model]` over `[plant]`).
    pub nominal: PlantParams,
    /// The controller.
    pub controller: ShippedController,
    /// `controller.kind` (the law's name; [`ShippedController::kind`] is the law).
    pub controller_kind: ControllerName,
    /// The gains of `[controller]` as written.
    pub gains: Gains,
    /// Controller rate \[Hz\].
    pub rate: f64,
    /// `[contact]` as written (`plant.wall` is [`ContactSection::wall`], [`Wall::NONE`] without
    /// a law; this keeps `wall_x`, `stiffness`, ... either way).
    pub contact: ContactSection,
    /// Initial state [q, q_dot].
    pub initial: State,
    /// References.
    pub reference: ReferenceSpec,
    /// Timing.
    pub sim: SimConfig,
    /// The envelope.
    pub limits: Limits,
    /// The joints' end stops (`[plant] joint_stops = true`).
    pub stops: Option<aeroarm_core::stops::JointStops<2>>,
    /// Sensors, actuator dynamics, disturbances (each `None` when ideal).
    pub realism: Realism,
    /// Things that are allowed but probably not meant (e.g. a hover point outside an actuator range).
    pub warnings: Vec<String>,
}

impl Scenario {
    /// What the paper's design conditions depend on (`aeroarm check`): the masses M, m, the star
    /// gains, eps, eps_m, the actuator ranges and the peak derivatives of the references.
    pub fn design_inputs(&self) -> DesignInputs {
        // the masses the design conditions are evaluated with are the ones the controller believes
        let p = &self.nominal;
        let k = &self.gains;
        DesignInputs {
            uav_mass: p.uav_mass,
            effector_mass: p.effector_mass,
            gravity: p.gravity,
            gains: k.star(),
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

    /// Parse and validate a scenario built as a TOML table (a base with [`set_dotted`] or
    /// [`merge_table`] applied). The table is written out and parsed, so that errors name a line
    /// and column of that text, as for a file.
    pub fn from_table(table: &toml::Table, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        let text = toml::to_string(table)
            .map_err(|e| ScenarioError::Parse { path: origin.to_string(), message: e.to_string() })?;
        Self::parse(&text, origin, default_name)
    }

    /// Parse and validate scenario text; `origin` names it in errors, `default_name` is used when
    /// the file has no `name`.
    pub fn parse(text: &str, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let mut message = toml_error_message(text, &e);
            // a 3-D scenario fails here on `plant.model`: say where it is loaded instead
            if crate::spatial::plant_model_of(text).as_deref() == Some(crate::spatial::MODEL_3D) {
                message.push_str(&format!(
                    "\nthis is a 3-D scenario (`[plant] model = \"{}\"`): load it with \
                     aeroarm_sim::spatial::Scenario3 (`aeroarm run` dispatches on `plant.model`)",
                    crate::spatial::MODEL_3D
                ));
            }
            ScenarioError::Parse { path: origin.to_string(), message }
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

        let params = f.plant.core;
        params.problems(&mut v.core("plant"));
        f.plant.extra.stops.validate(&mut v, "plant", &["d_m", "d_e"]);
        let a = &f.actuators;
        a.core.problems(&mut v.core("actuators"));

        for (i, x) in f.initial.q.iter().enumerate() {
            v.finite(&format!("initial.q[{i}]"), *x);
        }
        for (i, x) in f.initial.q_dot.iter().enumerate() {
            v.finite(&format!("initial.q_dot[{i}]"), *x);
        }

        f.contact.validate(&mut v);

        let (gains, k) = (&f.controller.core, &f.controller.extra);
        v.positive("controller.rate", k.rate);
        gains.validate(&mut v);
        k.model.validate(&mut v);
        k.integral.problems(&mut v.core("controller.integral"));
        k.impedance.problems(&mut v.core("controller.impedance"));
        k.energy_tank.problems(&mut v.core("controller.energy_tank"));
        k.admittance.problems(&mut v.core("controller.admittance"));
        k.hybrid.problems(&mut v.core("controller.hybrid"));
        k.observer.problems(&mut v.core("controller.observer"));
        for (i, x) in k.input.iter().enumerate() {
            v.finite(&format!("controller.input[{i}]"), *x);
        }

        let r = &f.reference;
        let q0 = f.initial.q;
        for (name, spec) in [("x", &r.x), ("y", &r.y), ("d_m", &r.d_m), ("d_e", &r.d_e), ("f_c", &r.f_c)] {
            if let Some(s) = spec {
                v.signal(&format!("reference.{name}"), s);
            }
        }

        f.sensors.validate(&mut v);
        a.extra.validate(&mut v);
        f.disturbances.validate(&mut v);
        f.limits.validate(&mut v);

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

        let plant = Plant { model: f.plant.extra.model, params, wall: f.contact.wall() };
        let nominal = k.model.apply(&params);
        let mut controller = k.controller(gains, &nominal, a.core);
        if let ControllerKind::ObserverForce(g) = &mut controller.kind {
            // observer-force's RLS assumes the wall's position known: the scenario's (at t = 0
            // for a moving wall, which the RLS does not follow), unless set
            if g.wall_x.is_nan() {
                g.wall_x = f.contact.wall_x_at(0.0);
            }
        }
        let or_initial = |spec: &Option<SignalSpec>, v0: f64| spec.clone().unwrap_or(SignalSpec::Constant(v0));
        let reference = ReferenceSpec {
            x: or_initial(&r.x, q0[0]),
            y: or_initial(&r.y, q0[1]),
            d_m: or_initial(&r.d_m, q0[3]),
            d_e: or_initial(&r.d_e, q0[4]),
            f_c: or_initial(&r.f_c, 0.0),
        };
        let initial = state_from(&Coords::from_row_slice(&f.initial.q), &Coords::from_row_slice(&f.initial.q_dot));
        Ok(Scenario {
            name: f.name.clone().unwrap_or_else(|| default_name.to_string()),
            duration: f.duration,
            plant,
            nominal,
            controller,
            controller_kind: k.kind,
            gains: *gains,
            rate: k.rate,
            contact: f.contact.clone(),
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
            stops: f.plant.extra.stops.stops(),
            warnings: hover_warnings(&plant, &controller, &f.initial.q),
            realism: Realism {
                sensors: f.sensors.sensors(),
                force_sensor: f.sensors.force_sensor(),
                actuators: a.extra.actuators(),
                disturbances: f.disturbances.disturbances(),
            },
        })
    }
}

impl ControllerSettings {
    /// The shipped controller. The one conversion of `[controller]`: the file names a law and
    /// gives one set of star gains, where the core has one [`NestedSaturation`] per loop (levels
    /// eps_m and eps), the nominal masses inside each law and the kappa_m sign as a number.
    pub fn controller(&self, k: &Gains, n: &PlantParams, limits: ActuatorLimits) -> ShippedController {
        ShippedController {
            kind: match self.kind {
                ControllerName::Paper => ControllerKind::Paper,
                ControllerName::VtolBaseline => ControllerKind::VtolBaseline,
                ControllerName::OpenLoop => ControllerKind::OpenLoop(Input::from_array(self.input)),
                ControllerName::PaperIntegral => ControllerKind::PaperIntegral(self.integral),
                ControllerName::Impedance => ControllerKind::Impedance(self.impedance),
                ControllerName::EnergyTank => ControllerKind::EnergyTank(self.energy_tank),
                ControllerName::Admittance => ControllerKind::Admittance(self.admittance),
                ControllerName::HybridForce => ControllerKind::HybridForce(self.hybrid),
                ControllerName::ObserverForce => ControllerKind::ObserverForce(self.observer),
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
        }
    }
}

// The realism sections: the file has per-state / per-input tables with optional entries and a
// gust `model` name next to every model's keys, where the runtime types hold arrays in state
// order and an enum; one conversion each.

impl SensorSection {
    /// The sensor model, `None` when ideal.
    pub fn sensors(&self) -> Option<crate::realism::Sensors> {
        let s =
            crate::realism::Sensors::new(self.noise.to_array(), self.bias.to_array(), self.delay as usize, self.seed);
        (!s.is_ideal()).then_some(s)
    }

    /// The force sensor model, `None` when ideal. Its noise is seeded from `sensors.seed` on a
    /// stream of its own (the state noise is unchanged by adding it).
    pub fn force_sensor(&self) -> Option<crate::realism::ForceSensor> {
        let f = &self.force;
        let s = crate::realism::ForceSensor::new(
            f.noise,
            f.bias,
            f.bandwidth,
            self.seed ^ crate::realism::FORCE_SENSOR_STREAM,
        );
        (!s.is_ideal()).then_some(s)
    }

    fn validate(&self, v: &mut Validator) {
        v.non_negative("sensors.force.noise", self.force.noise);
        v.finite("sensors.force.bias", self.force.bias);
        let b = self.force.bandwidth;
        if b.is_nan() || b <= 0.0 {
            v.fail("sensors.force.bandwidth", b, "a positive number of Hz (inf: unfiltered)");
        }
        for (i, (n, b)) in self.noise.to_array().iter().zip(self.bias.to_array()).enumerate() {
            let name = crate::realism::STATE_NAMES[i];
            v.non_negative(&format!("sensors.noise.{name}"), *n);
            v.finite(&format!("sensors.bias.{name}"), b);
        }
        if self.delay > 10_000 {
            v.fail("sensors.delay", self.delay, "at most 10000 control periods");
        }
    }
}

impl ActuatorDynamics {
    /// The actuator dynamics, `None` when ideal.
    pub fn actuators(&self) -> Option<crate::realism::Actuators> {
        let a = crate::realism::Actuators::new(
            self.time_constant.map_or([0.0; 4], |p| p.to_array(0.0)),
            self.rate_limit.map_or([f64::INFINITY; 4], |p| p.to_array(f64::INFINITY)),
        );
        (!a.is_ideal()).then_some(a)
    }
}

impl DisturbanceSection {
    /// The disturbances, `None` when there are none.
    pub fn disturbances(&self) -> Option<crate::realism::Disturbances> {
        use crate::realism::{Disturbances, Gust, Pulse};
        let g = &self.gust;
        let gust = match g.model {
            GustName::None => Gust::None,
            GustName::Dryden => Gust::Dryden { intensity: g.intensity, correlation_time: g.correlation_time },
            GustName::OneMinusCosine => {
                Gust::OneMinusCosine { amplitude: g.amplitude, start: g.start, length: g.length }
            }
        };
        let pulse = self.effector_pulse.map(|p| Pulse { force: p.force, start: p.start, length: p.length });
        let d = Disturbances::new(self.wind, gust, pulse, self.seed);
        (!d.is_none()).then_some(d)
    }

    fn validate(&self, v: &mut Validator) {
        let d = self;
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
    }
}

impl Limits {
    fn validate(&self, v: &mut Validator) {
        if let Some(g) = self.ground_y {
            v.finite("limits.ground_y", g);
        }
        if let Some(t) = self.max_tilt {
            v.positive("limits.max_tilt", t);
        }
        for (key, r) in [("limits.d_m", self.d_m), ("limits.d_e", self.d_e)] {
            if let Some(r) = r {
                v.range(key, r);
            }
        }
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

/// Collects every problem of a scenario (shared with the 3-D loader, [`crate::spatial`]).
#[derive(Default)]
pub(crate) struct Validator {
    pub(crate) errors: Vec<KeyError>,
}

impl Validator {
    pub(crate) fn fail(&mut self, key: &str, value: impl fmt::Display, allowed: &str) {
        self.errors.push(KeyError {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
            location: None,
        });
    }
    /// A sink for a core type's [`Problem`]s, keyed `prefix.key[index]`.
    pub(crate) fn core<'v>(&'v mut self, prefix: &'v str) -> impl FnMut(Problem) + 'v {
        move |p: Problem| {
            let key = match p.index {
                Some(i) => format!("{prefix}.{}[{i}]", p.key),
                None => format!("{prefix}.{}", p.key),
            };
            self.fail(&key, p.value, p.allowed);
        }
    }
    pub(crate) fn finite(&mut self, key: &str, x: f64) -> bool {
        if x.is_finite() {
            return true;
        }
        self.fail(key, x, aeroarm_core::params::FINITE);
        false
    }
    pub(crate) fn positive(&mut self, key: &str, x: f64) {
        if self.finite(key, x) && x <= 0.0 {
            self.fail(key, x, aeroarm_core::params::POSITIVE);
        }
    }
    pub(crate) fn non_negative(&mut self, key: &str, x: f64) {
        if self.finite(key, x) && x < 0.0 {
            self.fail(key, x, aeroarm_core::params::NON_NEGATIVE);
        }
    }
    pub(crate) fn range(&mut self, key: &str, r: [f64; 2]) {
        if self.finite(&format!("{key}[0]"), r[0]) & self.finite(&format!("{key}[1]"), r[1]) && r[0] > r[1] {
            self.fail(key, format!("[{}, {}]", r[0], r[1]), aeroarm_core::params::ORDERED);
        }
    }
    pub(crate) fn signal(&mut self, key: &str, s: &SignalSpec) {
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
            SignalSpec::Sine(s) => s.problems(&mut self.core(key)),
        }
    }
    /// `span / step` must be a whole number >= 1 (within 1e-6 of one step).
    pub(crate) fn whole_steps(&mut self, key: &str, span: f64, step: f64, what: &str) -> Option<u64> {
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
