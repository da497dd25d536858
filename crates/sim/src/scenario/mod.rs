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
use aeroarm_core::planar::plant::{ModelKind, Plant};
use aeroarm_core::planar::{state_from, Coords, Input, State};
use aeroarm_core::reference::{Knot, Reference, ReferenceSample, ReferenceSignal, Signal, Sine};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

mod contact;
mod controller;
mod errors;
mod family;
mod keyed;
mod realism_sections;
mod signal;
pub(crate) mod stop_keys;
pub(crate) mod strict;
mod table;
mod validate;

pub use contact::*;
pub use controller::*;
pub use errors::*;
pub(crate) use family::{load_and_from_table, parse_text, read_path, table_text, Failed};
pub use family::{Family, FamilyScenario, MODEL_3D};
pub use keyed::*;
pub use realism_sections::*;
pub use signal::*;
pub use table::*;
pub(crate) use validate::Validator;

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
    pub sensors: SensorSection<State, 10>,
    /// `[disturbances]` (extension): wind, gusts, pushes.
    #[serde(default)]
    pub disturbances: DisturbanceSection<2>,
    /// `[output]` (extension): which files a run writes besides trajectory.csv and summary.json.
    #[serde(default)]
    pub output: OutputSection,
}

/// `[output]` (extension, both families; docs/scenario.md, "\[output\]"): extra files of a run.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSection {
    /// Also write `trajectory.mcap` (ROS 2 messages, docs/ros2.md), as `aeroarm run --mcap`.
    pub mcap: bool,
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
    pub stops: stop_keys::StopKeys<2>,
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

/// A family's table of one optional value per input, by input name.
pub trait PerInputTable: Copy + serde::de::DeserializeOwned {
    /// One value per actuator channel (`[f64; M]`, [`crate::realism::Channels`] order).
    type Channels;
    /// Every key of the table with its value.
    fn entries(&self) -> Vec<(&'static str, Option<f64>)>;
    /// The value per channel, unset entries `default`.
    fn channels(self, default: f64) -> Self::Channels;
}

impl PerInputTable for PerInput {
    type Channels = [f64; 4];
    fn entries(&self) -> Vec<(&'static str, Option<f64>)> {
        vec![("thrust", self.thrust), ("flap", self.flap), ("f_m", self.f_m), ("f_e", self.f_e)]
    }
    fn channels(self, default: f64) -> [f64; 4] {
        self.to_array(default)
    }
}

/// The extension keys of `[actuators]`, of any family (`P`: its per-input table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorDynamics<P = PerInput> {
    /// First-order lag time constant per input \[s\] (unset = no lag).
    pub time_constant: Option<P>,
    /// Rate limit per input [N/s, N m/s] (unset = none).
    pub rate_limit: Option<P>,
}

impl<P> Default for ActuatorDynamics<P> {
    fn default() -> Self {
        Self { time_constant: None, rate_limit: None }
    }
}

impl<P: PerInputTable> ExtraKeys for ActuatorDynamics<P> {
    const KEYS: &'static [&'static str] = &["time_constant", "rate_limit"];
    const FIRST: bool = false;
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error> {
        let slot = if key == "time_constant" { &mut self.time_constant } else { &mut self.rate_limit };
        *slot = Some(map.next_value()?);
        Ok(())
    }
}

impl<P: PerInputTable> ActuatorDynamics<P> {
    pub(crate) fn validate(&self, v: &mut Validator) {
        for (key, per) in [("actuators.time_constant", &self.time_constant), ("actuators.rate_limit", &self.rate_limit)]
        {
            for (name, val) in per.iter().flat_map(PerInputTable::entries) {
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

/// `[initial]` of a family with `N` coordinates q (planar 5, 3-D 9): q and its time derivative
/// (in 3-D the Euler rates); each family's default q is its own.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields, bound(deserialize = "[f64; N]: Deserialize<'de>, InitialOf<N>: Default"))]
#[allow(missing_docs)]
pub struct InitialOf<const N: usize> {
    pub q: [f64; N],
    pub q_dot: [f64; N],
}

/// `[initial]` of a planar scenario: `q = [x, y, theta, d_m, d_e]`.
pub type InitialSection = InitialOf<5>;

impl Default for InitialSection {
    fn default() -> Self {
        Self { q: defaults::Q0, q_dot: [0.0; 5] }
    }
}

impl<const N: usize> InitialOf<N> {
    pub(crate) fn validate(&self, v: &mut Validator) {
        v.finite_all("initial.q", &self.q);
        v.finite_all("initial.q_dot", &self.q_dot);
    }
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

impl SimSection {
    /// [`SimSection::config`] as the last check of a file: every problem found (`v`'s and the
    /// timing's), or the timing.
    pub(crate) fn checked(&self, mut v: Validator, duration: f64, rate: f64) -> Result<SimConfig, Vec<KeyError>> {
        let sim = self.config(&mut v, duration, rate);
        match sim {
            Some(sim) if v.errors.is_empty() => Ok(sim),
            _ => Err(v.errors),
        }
    }

    /// The run's timing on the integration-step grid, for every family: `duration`, `sim.*` and
    /// the control period checked (each a whole number of steps); `None` with the problems in `v`.
    pub(crate) fn config(&self, v: &mut Validator, duration: f64, rate: f64) -> Option<SimConfig> {
        let s = self;
        v.positive("duration", duration);
        if duration.is_finite() && duration > 1e7 {
            v.fail("duration", duration, "at most 1e7 s");
        }
        v.positive("sim.step", s.step);
        v.positive("sim.output_rate", s.output_rate);
        let mut timing = None;
        if v.errors.is_empty() {
            let steps = v.whole_steps("duration", duration, s.step, "duration");
            let per_control = v.whole_steps("controller.rate", 1.0 / rate, s.step, "control period 1/rate");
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
                if let Some(m) = s.max_step {
                    v.positive("sim.max_step", m);
                }
                IntegratorConfig::Dp5 { rtol: s.rtol, atol: s.atol, max_step: s.max_step.unwrap_or(1.0 / rate) }
            }
        };
        let (steps, steps_per_control, steps_per_output) = timing?;
        Some(SimConfig {
            integrator,
            step: s.step,
            steps,
            steps_per_control,
            steps_per_output,
            output_rate: s.output_rate,
        })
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
    pub realism: crate::realism::Realism<aeroarm_core::family::Planar>,
    /// `[output]`: extra files of a run.
    pub output: OutputSection,
    /// Things that are allowed but probably not meant (e.g. a hover point outside an actuator range).
    pub warnings: Vec<String>,
}

impl FamilyScenario for Scenario {
    const FAMILY: Family = Family::Planar;
    type File = ScenarioFile;
    fn from_file(file: ScenarioFile, default_name: &str) -> Result<Self, Vec<KeyError>> {
        Scenario::from_file(file, default_name)
    }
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

    load_and_from_table!("a scenario");

    /// Parse and validate scenario text; `origin` names it in errors, `default_name` is used when
    /// the file has no `name`. A 3-D text is refused with a message naming its family
    /// ([`crate::AnyScenario`] loads either).
    pub fn parse(text: &str, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        parse_text(text, origin, default_name).map_err(|(e, _)| e)
    }

    /// Validate a parsed file and build the runtime types. Returns every problem found.
    pub fn from_file(file: ScenarioFile, default_name: &str) -> Result<Self, Vec<KeyError>> {
        let mut v = Validator::default();
        let f = &file;

        let params = f.plant.core;
        params.problems(&mut v.core("plant"));
        f.plant.extra.stops.validate(&mut v, "plant", &["d_m", "d_e"]);
        let a = &f.actuators;
        a.core.problems(&mut v.core("actuators"));

        f.initial.validate(&mut v);
        f.contact.validate(&mut v);
        f.controller.validate(&mut v);
        v.signals("reference", f.reference.entries());
        f.sensors.validate(&mut v);
        a.extra.validate(&mut v);
        f.disturbances.validate(&mut v);
        f.limits.validate(&mut v);
        let (gains, k) = (&f.controller.core, &f.controller.extra);
        let sim = f.sim.checked(v, f.duration, k.rate)?;

        let r = &f.reference;
        let q0 = f.initial.q;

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
            sim,
            limits: f.limits,
            stops: f.plant.extra.stops.stops(),
            warnings: hover_warnings(&plant, &controller, &f.initial.q),
            output: f.output,
            realism: crate::realism::Realism::of_sections(&f.sensors, &a.extra, &f.disturbances),
        })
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
