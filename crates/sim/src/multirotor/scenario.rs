//! Multirotor scenario files (`[plant] model = "multirotor"`,
//! `docs/scenario-contract-multirotor.md`): the URDF (relative to the scenario file), the rotors
//! (a `[[rotors]]` table per rotor, or a `layout`), the initial state, the controller, the
//! references, the wall (`[contact]` as in 3-D), `[sim]` and `[limits]`. Unknown keys are
//! rejected at their line and column; validation errors name the key, the value and what is
//! allowed; a URDF problem names the URDF file, its line and the element.
//!
//! Extensions beyond the contract (docs/multirotor.md, "Scenario keys"):
//! - `[plant] layout = "quad-x" | "hex-x"` with `arm_length` \[m\], `drag` \[m\], `thrust` \[N\]
//!   and `time_constant` \[s\] generates the rotor table (the contract's layout keys, written in
//!   `[plant]`); a file has either `layout` or `[[rotors]]`.
//! - `controller.kind = "geometric" | "geometric-ff"` with the gains `kx, kv, kr, kw, kp_joint,
//!   kd_joint` ([`aeroarm_core::multirotor::control`]).
//! - `[reference]` `x`, `y`, `z`, `yaw` (signals, default: the initial value) and
//!   `[reference.joints]` a signal per joint by URDF name (default: its initial value); `f_c`;
//!   `d_e`, the effector's reach along the wall's inward normal nu from the base,
//!   `nu . (p_e* - p*)` \[m\] (the planar d_e*, the arm's extension towards the wall, on a
//!   revolute arm: the effector goes there while the base holds p*; the interaction laws follow
//!   it with their Cartesian arm law, the geometric laws with the arm's inverse kinematics
//!   ([`aeroarm_core::multirotor::reach`]); not open loop; only with a wall; unset, the joints'
//!   set points place the effector).
//! - `[limits]` `ground_z`, `max_tilt` as in 3-D.
//! - The six interaction laws by their planar names with their tables (`[controller.hybrid]`
//!   etc.) and `controller.feed_forward` ([`aeroarm_core::multirotor::interaction`]);
//!   `[plant] stop_stiffness`, `stop_damping` for the contract's `joint_stops`.
//! - `[sensors]`, `[actuators]` (`time_constant`, `rate_limit` by input name `T_<i>`,
//!   `tau_<j>`) and `[disturbances]` as for the other families, through the one loader's
//!   sections ([`SensorSection`], [`ActuatorDynamics`], [`DisturbanceSection`]) at the family's
//!   dimensions ([`super::realism`]).

use super::realism::SENSED;
use crate::scenario::{
    parse_text, read_path, table_text, ActuatorDynamics, DisturbanceSection, Family, FamilyScenario,
    ForceSensorSection, KeyError, Keyed, PerInputTable, ScenarioError, SensorSection, SignalSpec, SimConfig,
    SimSection, Validator,
};
use crate::spatial::scenario::{Contact3Section, Limits3};
use crate::urdf::UrdfModel;
use aeroarm_core::family::Multirotor;
use aeroarm_core::multirotor::control::{Geometric, GeometricGains, ShippedControllerMr};
use aeroarm_core::multirotor::model::{LimitsMr, ParamsMr, PlantMr};
use aeroarm_core::multirotor::rotors::{Layout, Rotor};
use aeroarm_core::multirotor::{state_from, StateMr, INPUTS, MAX_JOINTS, MAX_ROTORS};
use aeroarm_core::params::Range;
use aeroarm_core::spatial::Plane;
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The `plant.model` of the multirotor family.
pub const MODEL_MR: &str = "multirotor";

/// A multirotor scenario file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioMrFile {
    /// Free text; defaults to the file stem.
    pub name: Option<String>,
    /// Simulated duration \[s\], required.
    pub duration: f64,
    /// `[plant]`
    pub plant: PlantMrSection,
    /// `[[rotors]]`
    #[serde(default)]
    pub rotors: Vec<RotorSection>,
    /// `[initial]`
    #[serde(default)]
    pub initial: InitialMrSection,
    /// `[contact]` (as in 3-D)
    #[serde(default)]
    pub contact: Contact3Section,
    /// `[controller]`
    #[serde(default)]
    pub controller: ControllerMrSection,
    /// `[reference]`
    #[serde(default)]
    pub reference: ReferenceMrSection,
    /// `[sim]`
    #[serde(default)]
    pub sim: SimSection,
    /// `[limits]` (`ground_z`, `max_tilt`)
    #[serde(default)]
    pub limits: LimitsMrSection,
    /// `[sensors]`: noise, bias, delay of the measurements ([`super::realism`]), the joints'
    /// coordinates by URDF name ([`SensorMrSection`]).
    #[serde(default)]
    pub sensors: SensorMrSection,
    /// `[actuators]`: actuator dynamics per input (the ranges are the rotors' and the URDF's).
    #[serde(default)]
    pub actuators: ActuatorMrSection,
    /// `[disturbances]`: wind, gusts on the base, pushes on the effector.
    #[serde(default)]
    pub disturbances: DisturbanceSection<3>,
    /// `[output]` (`mcap = true` also writes trajectory.mcap).
    #[serde(default)]
    pub output: crate::scenario::OutputSection,
}

/// `[sensors]` of a multirotor scenario: the one [`SensorSection`]'s keys, with the
/// `[sensors.noise]` / `[sensors.bias]` tables keyed by the measured coordinates' names as the
/// trajectory.csv has them: `x, y, z, roll, pitch, yaw`, `q_<joint>` per actuated joint (URDF
/// name), `x_dot, y_dot, z_dot, omega_x, omega_y, omega_z`, `qd_<joint>`. The joints' names are
/// the URDF's, so the table is resolved once the URDF is read; an
/// unknown name is an error at its line naming the allowed ones.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct SensorMrSection {
    /// Seed of the noise [-].
    pub seed: u64,
    /// Measurement delay in whole control periods [-].
    pub delay: u32,
    /// Standard deviation of Gaussian noise per measured coordinate, by name.
    pub noise: BTreeMap<String, f64>,
    /// Constant bias per measured coordinate, by name.
    pub bias: BTreeMap<String, f64>,
    /// `[sensors.force]`, as for every family.
    pub force: ForceSensorSection,
}

impl Default for SensorMrSection {
    fn default() -> Self {
        let s = SensorSection::<StateMr, SENSED>::default();
        SensorMrSection { seed: s.seed, delay: s.delay, noise: BTreeMap::new(), bias: BTreeMap::new(), force: s.force }
    }
}

impl SensorMrSection {
    /// The measured coordinates' names of a plant with these actuated `joints` and their index
    /// into [`super::realism::SENSED`]'s coordinates (`q_<joint>` at the joint's slot).
    pub fn names(joints: &[String]) -> Vec<(String, usize)> {
        let base = <StateMr as crate::realism::Sensed<SENSED>>::NAMES;
        let mut out: Vec<(String, usize)> = (0..6).map(|i| (base[i].to_string(), i)).collect();
        out.extend(joints.iter().enumerate().map(|(j, n)| (format!("q_{n}"), 6 + j)));
        out.extend((0..6).map(|i| (base[6 + MAX_JOINTS + i].to_string(), 6 + MAX_JOINTS + i)));
        out.extend(joints.iter().enumerate().map(|(j, n)| (format!("qd_{n}"), 12 + MAX_JOINTS + j)));
        out
    }

    /// The family's [`SensorSection`] for a plant with these actuated `joints` (URDF names):
    /// every name looked up, an unknown one (or a bad value) reported at `sensors.<table>.<name>`.
    pub(crate) fn resolve(&self, joints: &[String], v: &mut Validator) -> SensorSection<StateMr, SENSED> {
        let names = Self::names(joints);
        let allowed = || names.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ");
        let table = |which: &str, m: &BTreeMap<String, f64>, v: &mut Validator| {
            let mut out = [0.0; SENSED];
            for (key, x) in m {
                let full = format!("sensors.{which}.{key}");
                match names.iter().find(|(n, _)| n == key) {
                    None => v.fail(&full, key, &format!("a measured coordinate: {}", allowed())),
                    Some(&(_, i)) => {
                        // checked here under its own name (the section's own check sees 0)
                        let ok = x.is_finite() && (which != "noise" || *x >= 0.0);
                        if ok {
                            out[i] = *x;
                        } else if which == "noise" {
                            v.fail(&full, x, "a finite number >= 0");
                        } else {
                            v.finite(&full, *x);
                        }
                    }
                }
            }
            crate::scenario::PerState::from_array(out)
        };
        let noise = table("noise", &self.noise, v);
        let bias = table("bias", &self.bias, v);
        let s = SensorSection { seed: self.seed, delay: self.delay, noise, bias, force: self.force };
        s.validate(v);
        s
    }
}

/// A value per input of a multirotor `[actuators.time_constant]` / `rate_limit` table, keyed
/// by the family's input names `T_1 .. T_8`, `tau_1 .. tau_8` (joint `j` in the URDF's order of
/// the actuated joints).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PerInputMr(pub [Option<f64>; INPUTS]);

impl<'de> Deserialize<'de> for PerInputMr {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let names = <Multirotor as aeroarm_core::family::Family>::INPUT_NAMES;
        let m = BTreeMap::<String, f64>::deserialize(d)?;
        let mut out = [None; INPUTS];
        for (k, v) in m {
            match names.iter().position(|n| *n == k) {
                Some(i) => out[i] = Some(v),
                None => return Err(serde::de::Error::unknown_field(&k, names)),
            }
        }
        Ok(PerInputMr(out))
    }
}

impl PerInputTable for PerInputMr {
    type Channels = [f64; INPUTS];
    fn entries(&self) -> Vec<(&'static str, Option<f64>)> {
        <Multirotor as aeroarm_core::family::Family>::INPUT_NAMES.iter().copied().zip(self.0).collect()
    }
    fn channels(self, default: f64) -> [f64; INPUTS] {
        self.0.map(|v| v.unwrap_or(default))
    }
}

/// `[actuators]` of a multirotor scenario: only the actuator dynamics' keys (no core keys).
pub type ActuatorMrSection = Keyed<NoKeys, ActuatorDynamics<PerInputMr>>;

/// A section part without keys of its own (`[actuators]` of a multirotor: only the extension's).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoKeys {}

/// `[plant]` of a multirotor scenario.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PlantMrSection {
    /// Must be `"multirotor"`.
    pub model: String,
    /// The URDF, relative to the scenario file.
    pub urdf: String,
    /// g \[m/s^2\] (default 9.81).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// The link the end-effector point is on (default: the last link of the file).
    pub effector: Option<String>,
    /// The point in that link's frame \[m\].
    #[serde(default)]
    pub effector_offset: [f64; 3],
    /// End stops at the URDF limits `lower`/`upper` (default false).
    #[serde(default)]
    pub joint_stops: bool,
    /// The stops' stiffness k \[N m/rad or N/m\] (default [`STOP_STIFFNESS`]).
    #[serde(default = "default_stop_stiffness")]
    pub stop_stiffness: f64,
    /// The stops' damping b \[N m s/rad or N s/m\] (default [`STOP_DAMPING`]).
    #[serde(default = "default_stop_damping")]
    pub stop_damping: f64,
    /// `"quad-x"` or `"hex-x"`: generate the rotor table.
    pub layout: Option<String>,
    /// The layout's arm length \[m\].
    pub arm_length: Option<f64>,
    /// The layout's drag torque per unit thrust k_m \[m\].
    pub drag: Option<f64>,
    /// The layout's thrust range \[N\].
    pub thrust: Option<[f64; 2]>,
    /// The layout's motor time constant \[s\].
    pub time_constant: Option<f64>,
}

fn default_gravity() -> f64 {
    9.81
}

/// The default `stop_stiffness` \[N m/rad\]: 20 N m/rad holds the hexacopter's 1 N m joints
/// within 0.05 rad past a limit, and keeps the stiffest stop mode (the 0.03 kg wrist, about
/// 3e-5 kg m^2 about its joint: `sqrt(k / I)` ~ 800 rad/s) resolved by RK4 at 1e-4 s
/// (`omega h = 0.08`).
pub const STOP_STIFFNESS: f64 = 20.0;
/// The default `stop_damping` \[N m s/rad\].
pub const STOP_DAMPING: f64 = 0.01;

fn default_stop_stiffness() -> f64 {
    STOP_STIFFNESS
}

fn default_stop_damping() -> f64 {
    STOP_DAMPING
}

/// One `[[rotors]]` table (the contract's).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct RotorSection {
    pub position: [f64; 3],
    #[serde(default = "default_axis")]
    pub axis: [f64; 3],
    pub spin: f64,
    #[serde(default)]
    pub drag: f64,
    pub thrust: [f64; 2],
    #[serde(default)]
    pub time_constant: f64,
}

fn default_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// Values per actuated joint: a list in URDF order or a table by joint name.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum JointValues {
    /// One per actuated joint.
    List(Vec<f64>),
    /// By joint name (unset = 0).
    Named(BTreeMap<String, f64>),
}

/// `[initial]`: the contract's keys (unset = 0).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct InitialMrSection {
    pub position: [f64; 3],
    /// `[roll, pitch, yaw]` \[rad\].
    pub attitude: [f64; 3],
    pub joints: Option<JointValues>,
    pub velocity: [f64; 3],
    pub body_rates: [f64; 3],
    pub joint_rates: Option<JointValues>,
}

/// `controller.kind`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerMrName {
    /// The constant `controller.input`.
    #[default]
    OpenLoop,
    /// The geometric SE(3) law, allocation and joint PD, no feed-forward.
    Geometric,
    /// The same with the arm's reaction wrench fed forward.
    GeometricFf,
    /// The interaction laws on the geometric cascade
    /// ([`aeroarm_core::multirotor::interaction`]), the planar and 3-D names.
    PaperIntegral,
    #[allow(missing_docs)]
    Impedance,
    #[allow(missing_docs)]
    EnergyTank,
    #[allow(missing_docs)]
    Admittance,
    #[allow(missing_docs)]
    HybridForce,
    #[allow(missing_docs)]
    ObserverForce,
}

impl ControllerMrName {
    /// As written.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerMrName::OpenLoop => "open-loop",
            ControllerMrName::Geometric => "geometric",
            ControllerMrName::GeometricFf => "geometric-ff",
            ControllerMrName::PaperIntegral => "paper-integral",
            ControllerMrName::Impedance => "impedance",
            ControllerMrName::EnergyTank => "energy-tank",
            ControllerMrName::Admittance => "admittance",
            ControllerMrName::HybridForce => "hybrid-force",
            ControllerMrName::ObserverForce => "observer-force",
        }
    }
}

/// `[controller]`: the geometric law's gains ([`GeometricGains`], the core type: `kx, kv, kr,
/// kw, kp_joint, kd_joint`, unset = [`GeometricGains::DEFAULT`]) plus the keys that choose and
/// build the law ([`ControllerMrSettings`]).
pub type ControllerMrSection = Keyed<GeometricGains, ControllerMrSettings>;

/// The keys of a multirotor `[controller]` besides the geometric gains.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerMrSettings {
    /// `controller.kind`
    pub kind: ControllerMrName,
    /// \[Hz\]
    pub rate: f64,
    /// `open-loop`: `[T_1 .. T_n, tau_1 .. tau_k]`.
    pub input: Vec<f64>,
    /// The interaction laws: the base law with the arm's reaction fed forward (default) or the
    /// plain geometric law.
    pub feed_forward: bool,
    /// `[controller.integral]` (the planar and 3-D table and keys).
    pub integral: aeroarm_core::interaction::IntegralGains,
    /// `[controller.impedance]`.
    pub impedance: aeroarm_core::interaction::ImpedanceGains,
    /// `[controller.energy_tank]`.
    pub energy_tank: aeroarm_core::interaction::EnergyTankGains,
    /// `[controller.admittance]`.
    pub admittance: aeroarm_core::interaction::AdmittanceGains,
    /// `[controller.hybrid]`.
    pub hybrid: aeroarm_core::interaction::HybridForceGains,
    /// `[controller.observer]` (`wall_x`: the wall's offset along its inward normal, default
    /// the scenario's).
    pub observer: aeroarm_core::interaction::ObserverForceGains,
}

impl Default for ControllerMrSettings {
    fn default() -> Self {
        Self {
            kind: ControllerMrName::OpenLoop,
            rate: crate::scenario::defaults::RATE,
            input: Vec::new(),
            feed_forward: true,
            integral: Default::default(),
            impedance: Default::default(),
            energy_tank: Default::default(),
            admittance: Default::default(),
            hybrid: Default::default(),
            observer: Default::default(),
        }
    }
}

impl crate::scenario::ExtraKeys for ControllerMrSettings {
    const FIRST: bool = true;
    // `kind, rate, input`, the gains, then the rest: the order of the section's keys before the
    // gains were the core type
    const CORE_AFTER: usize = 3;
    crate::scenario::fields_as_keys!(
        kind,
        rate,
        input,
        feed_forward,
        integral,
        impedance,
        energy_tank,
        admittance,
        hybrid,
        observer,
    );
}

/// `[reference]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ReferenceMrSection {
    pub x: Option<SignalSpec>,
    pub y: Option<SignalSpec>,
    pub z: Option<SignalSpec>,
    pub yaw: Option<SignalSpec>,
    /// A signal per joint, by URDF name.
    pub joints: BTreeMap<String, SignalSpec>,
    /// The effector's reach along the wall's inward normal from the base, `nu . (p_e* - p*)`
    /// \[m\] (unset: the joints' set points place the effector; module docs).
    pub d_e: Option<SignalSpec>,
    pub f_c: Option<SignalSpec>,
}

/// `[limits]` of a multirotor scenario.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsMrSection {
    /// The run stops as `crashed` when the base's z < ground_z \[m\].
    pub ground_z: Option<f64>,
    /// The run stops as `limit` when the tilt exceeds this \[rad\].
    pub max_tilt: Option<f64>,
}

impl LimitsMrSection {
    /// As the 3-D envelope (no joint strokes).
    pub fn envelope(&self) -> Limits3 {
        Limits3 { ground_z: self.ground_z, max_tilt: self.max_tilt, ..Limits3::default() }
    }
}

/// Owned references: base position and heading, a signal per joint, f_c*.
#[derive(Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct ReferenceMrSpec {
    pub x: SignalSpec,
    pub y: SignalSpec,
    pub z: SignalSpec,
    pub yaw: SignalSpec,
    pub joints: Vec<SignalSpec>,
    /// `reference.d_e`, the effector's reach (`None`: unset).
    pub d_e: Option<SignalSpec>,
    pub f_c: SignalSpec,
}

/// A validated multirotor scenario.
#[derive(Clone, Debug)]
pub struct ScenarioMr {
    /// Name.
    pub name: String,
    /// Duration \[s\].
    pub duration: f64,
    /// The URDF as loaded (names, visuals, the tree).
    pub urdf: UrdfModel,
    /// The URDF's path as resolved.
    pub urdf_path: PathBuf,
    /// The plant's parameters.
    pub params: ParamsMr,
    /// The wall at t = 0.
    pub wall: Plane,
    /// `[contact]` as written.
    pub contact: Contact3Section,
    /// The joints' end stops at the URDF limits (`joint_stops = true`).
    pub stops: Option<aeroarm_core::stops::JointStops<MAX_JOINTS>>,
    /// The controller.
    pub controller: ShippedControllerMr,
    /// `controller.kind`.
    pub controller_kind: ControllerMrName,
    /// Controller rate \[Hz\].
    pub rate: f64,
    /// Input ranges.
    pub limits: LimitsMr,
    /// Initial state.
    pub initial: StateMr,
    /// References.
    pub reference: ReferenceMrSpec,
    /// Timing.
    pub sim: SimConfig,
    /// The envelope.
    pub envelope: Limits3,
    /// Sensors, actuator dynamics, disturbances.
    pub realism: crate::realism::Realism<Multirotor>,
    /// `[output]`.
    pub output: crate::scenario::OutputSection,
    /// Allowed but probably not meant.
    pub warnings: Vec<String>,
}

impl FamilyScenario for ScenarioMr {
    const FAMILY: Family = Family::Multirotor;
    type File = ScenarioMrFile;
    fn from_file(file: ScenarioMrFile, default_name: &str) -> Result<Self, Vec<KeyError>> {
        ScenarioMr::from_file_at(file, default_name, "")
    }
    fn from_file_at(file: ScenarioMrFile, default_name: &str, origin: &str) -> Result<Self, Vec<KeyError>> {
        ScenarioMr::from_file_at(file, default_name, origin)
    }
}

impl ScenarioMr {
    /// The number of actuated joints.
    pub fn joints(&self) -> usize {
        self.params.joints()
    }

    /// Read, parse and validate a multirotor scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let (text, stem) = read_path(path)?;
        Self::parse(&text, &path.display().to_string(), &stem)
    }

    /// Parse and validate scenario text; `origin` (a path) names it in errors and is where a
    /// relative `plant.urdf` is found from.
    pub fn parse(text: &str, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        parse_text(text, origin, default_name).map_err(|(e, _)| e)
    }

    /// Parse and validate a scenario built as a TOML table.
    pub fn from_table(table: &toml::Table, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        Self::parse(&table_text(table, origin)?, origin, default_name)
    }

    /// Validate a parsed file (`origin`: the scenario's path, for the URDF's).
    pub fn from_file_at(f: ScenarioMrFile, default_name: &str, origin: &str) -> Result<Self, Vec<KeyError>> {
        let mut v = Validator::default();
        if f.plant.model != MODEL_MR {
            v.fail("plant.model", format!("\"{}\"", f.plant.model), &format!("\"{MODEL_MR}\""));
        }
        let base = Path::new(origin).parent().unwrap_or(Path::new(""));
        let urdf_path = base.join(&f.plant.urdf);
        let urdf = match crate::urdf::load(&urdf_path) {
            Ok(u) => Some(u),
            Err(e) => {
                v.fail("plant.urdf", format!("\"{}\"", f.plant.urdf), &format!("a URDF that loads: {e}"));
                None
            }
        };
        v.positive("plant.gravity", f.plant.gravity);
        if f.plant.joint_stops {
            v.positive("plant.stop_stiffness", f.plant.stop_stiffness);
            v.non_negative("plant.stop_damping", f.plant.stop_damping);
        }
        for (i, x) in f.plant.effector_offset.iter().enumerate() {
            v.finite(&format!("plant.effector_offset[{i}]"), *x);
        }
        let rotors = rotor_table(&f, &mut v);
        let (k, gains) = (&f.controller.extra, f.controller.core);
        v.positive("controller.rate", k.rate);
        for (key, x) in [
            ("controller.kx", gains.kx),
            ("controller.kv", gains.kv),
            ("controller.kr", gains.kr),
            ("controller.kw", gains.kw),
            ("controller.kp_joint", gains.kp_joint),
            ("controller.kd_joint", gains.kd_joint),
        ] {
            v.non_negative(key, x);
        }
        k.integral.problems(&mut v.core("controller.integral"));
        k.impedance.problems(&mut v.core("controller.impedance"));
        k.energy_tank.problems(&mut v.core("controller.energy_tank"));
        k.admittance.problems(&mut v.core("controller.admittance"));
        k.hybrid.problems(&mut v.core("controller.hybrid"));
        k.observer.problems(&mut v.core("controller.observer"));
        let r = &f.reference;
        for (name, s) in [("x", &r.x), ("y", &r.y), ("z", &r.z), ("yaw", &r.yaw), ("d_e", &r.d_e), ("f_c", &r.f_c)] {
            if let Some(s) = s {
                v.signal(&format!("reference.{name}"), s);
            }
        }
        if let Some(g) = f.limits.ground_z {
            v.finite("limits.ground_z", g);
        }
        if let Some(t) = f.limits.max_tilt {
            v.positive("limits.max_tilt", t);
        }
        for (i, x) in f.initial.position.iter().chain(&f.initial.attitude).enumerate() {
            v.finite(&format!("initial.{}", if i < 3 { "position" } else { "attitude" }), *x);
        }
        f.actuators.extra.validate(&mut v);
        f.disturbances.validate(&mut v);
        let wall = f.contact.plane();
        let sim = f.sim.config(&mut v, f.duration, k.rate);
        let Some(urdf) = urdf else { return Err(v.errors) };
        let sensors = f.sensors.resolve(&urdf.joint_names, &mut v);
        let n = urdf.joint_names.len();
        if n > MAX_JOINTS {
            v.fail("plant.urdf", format!("{n} actuated joints"), &format!("at most {MAX_JOINTS} non-fixed joints"));
            return Err(v.errors);
        }
        let effector_name =
            f.plant.effector.clone().unwrap_or_else(|| urdf.link_names.last().cloned().unwrap_or_default());
        let effector = match urdf.frame(&effector_name) {
            Ok(fr) => Some(fr),
            Err(e) => {
                v.fail("plant.effector", format!("\"{effector_name}\""), &e.message);
                None
            }
        };
        let joints = |key: &str, vals: &Option<JointValues>, v: &mut Validator| -> Vec<f64> {
            let mut out = vec![0.0; n];
            match vals {
                None => {}
                Some(JointValues::List(l)) => {
                    if l.len() != n {
                        v.fail(
                            key,
                            format!("{} values", l.len()),
                            &format!("{n} values, one per actuated joint ({})", urdf.joint_names.join(", ")),
                        );
                    }
                    for (o, x) in out.iter_mut().zip(l) {
                        *o = *x;
                    }
                }
                Some(JointValues::Named(m)) => {
                    for (name, x) in m {
                        match urdf.joint_index(name) {
                            Some(j) => out[j] = *x,
                            None => v.fail(
                                &format!("{key}.{name}"),
                                name,
                                &format!("an actuated joint: {}", urdf.joint_names.join(", ")),
                            ),
                        }
                    }
                }
            }
            for (j, x) in out.iter().enumerate() {
                v.finite(&format!("{key}[{j}]"), *x);
            }
            out
        };
        let q0 = joints("initial.joints", &f.initial.joints, &mut v);
        let qd0 = joints("initial.joint_rates", &f.initial.joint_rates, &mut v);
        let mut joint_refs = Vec::with_capacity(n);
        for (j, name) in urdf.joint_names.iter().enumerate() {
            joint_refs.push(r.joints.get(name).cloned().unwrap_or(SignalSpec::Constant(q0[j])));
        }
        for (name, s) in &r.joints {
            if urdf.joint_index(name).is_none() {
                v.fail(
                    &format!("reference.joints.{name}"),
                    name,
                    &format!("an actuated joint: {}", urdf.joint_names.join(", ")),
                );
            } else {
                v.signal(&format!("reference.joints.{name}"), s);
            }
        }
        let (rotors, rotor_count) = rotors;
        let inputs = rotor_count + n;
        if k.kind == ControllerMrName::OpenLoop && k.input.len() != inputs {
            v.fail(
                "controller.input",
                format!("{} values", k.input.len()),
                &format!(
                    "{inputs} values: {rotor_count} rotor thrusts then {n} joint efforts ({})",
                    urdf.joint_names.join(", ")
                ),
            );
        }
        for (i, x) in k.input.iter().enumerate() {
            v.finite(&format!("controller.input[{i}]"), *x);
        }
        if r.d_e.is_some() {
            // the reach is a task-space set point along the wall's normal: the interaction laws'
            // Cartesian arm law follows it, the geometric laws through the arm's inverse
            // kinematics; open loop follows nothing
            if k.kind == ControllerMrName::OpenLoop {
                v.fail(
                    "reference.d_e",
                    format!("set with controller.kind = \"{}\"", k.kind.as_str()),
                    "a feedback law: geometric, geometric-ff (the arm's inverse kinematics of the reach) or an \
                     interaction law (paper-integral, impedance, admittance, hybrid-force, observer-force, \
                     energy-tank: their Cartesian arm law follows the reach); open loop follows no reference",
                );
            } else if !wall.exists() {
                v.fail(
                    "reference.d_e",
                    "set without a wall".to_string(),
                    "a [contact] wall: d_e is the reach along its normal",
                );
            }
        }
        if !v.errors.is_empty() {
            return Err(v.errors);
        }
        let sim = sim.expect("validated above");
        let mut body = urdf.multibody;
        body.gravity = Vector3::new(0.0, 0.0, -f.plant.gravity);
        let mut efforts = [Range::new(0.0, 0.0); MAX_JOINTS];
        for (j, e) in efforts.iter_mut().enumerate().take(n) {
            let b = body.effort()[j];
            *e = Range::new(-b, b);
        }
        let params = ParamsMr {
            body,
            rotors,
            rotor_count,
            effector: effector.expect("validated above"),
            effector_offset: Vector3::from(f.plant.effector_offset),
            efforts,
        };
        let i = &f.initial;
        let initial = state_from(i.position, i.attitude, &q0, i.velocity, i.body_rates, &qd0);
        let mut input = [0.0; INPUTS];
        if k.kind == ControllerMrName::OpenLoop {
            input[..rotor_count].copy_from_slice(&k.input[..rotor_count]);
            input[MAX_ROTORS..MAX_ROTORS + n].copy_from_slice(&k.input[rotor_count..]);
        }
        // the geometric laws' task-space set point: the reach along the wall's inward normal
        let geometric = |ff: bool| {
            let g = Geometric::new(gains, params, ff);
            let nu = aeroarm_core::interaction::WallFrame::new(
                Vector3::from(f.contact.geometry.wall_normal),
                Vector3::zeros(),
            )
            .nu;
            ShippedControllerMr::Geometric(if r.d_e.is_some() { g.with_reach(nu) } else { g })
        };
        let controller = match k.kind {
            ControllerMrName::OpenLoop => ShippedControllerMr::OpenLoop(input),
            ControllerMrName::Geometric => geometric(false),
            ControllerMrName::GeometricFf => geometric(true),
            law => interaction_law(law, k, Geometric::new(gains, params, k.feed_forward), &f.contact, &initial),
        };
        let or = |s: &Option<SignalSpec>, v0: f64| s.clone().unwrap_or(SignalSpec::Constant(v0));
        let reference = ReferenceMrSpec {
            x: or(&r.x, i.position[0]),
            y: or(&r.y, i.position[1]),
            z: or(&r.z, i.position[2]),
            yaw: or(&r.yaw, i.attitude[2]),
            joints: joint_refs,
            d_e: r.d_e.clone(),
            f_c: or(&r.f_c, 0.0),
        };
        let mut warnings = Vec::new();
        let stops = f.plant.joint_stops.then(|| {
            let mut stroke = [None; MAX_JOINTS];
            for (j, s) in stroke.iter_mut().enumerate().take(n) {
                let (lo, hi) = (params.body.lower()[j], params.body.upper()[j]);
                if lo.is_finite() && hi.is_finite() && lo < hi {
                    *s = Some([lo, hi]);
                }
            }
            if stroke.iter().all(Option::is_none) {
                warnings.push("joint_stops = true but no actuated joint has finite URDF limits: no stops".into());
            }
            aeroarm_core::stops::JointStops::kelvin_voigt(stroke, f.plant.stop_stiffness, f.plant.stop_damping)
        });
        let weight = params.body.total_mass() * f.plant.gravity;
        let max_thrust: f64 = rotors[..rotor_count].iter().map(|r| r.thrust.hi * r.axis[2].max(0.0)).sum();
        if k.kind != ControllerMrName::OpenLoop && max_thrust < weight {
            warnings.push(format!(
                "the rotors' largest total thrust {max_thrust:.3} N is below the vehicle's weight {weight:.3} N: it cannot hover"
            ));
        }
        Ok(ScenarioMr {
            name: f.name.clone().unwrap_or_else(|| default_name.to_string()),
            duration: f.duration,
            urdf,
            urdf_path,
            params,
            wall,
            contact: f.contact.clone(),
            stops,
            controller,
            controller_kind: k.kind,
            rate: k.rate,
            limits: params.limits(),
            initial,
            reference,
            sim,
            envelope: f.limits.envelope(),
            realism: crate::realism::Realism {
                sensors: sensors.sensors(),
                force_sensor: sensors.force_sensor(),
                actuators: f.actuators.extra.actuators(),
                disturbances: f.disturbances.disturbances(),
            },
            output: f.output,
            warnings,
        })
    }

    /// The true plant at t = 0.
    pub fn plant(&self) -> PlantMr {
        PlantMr { params: self.params, wall: self.wall }
    }
}

/// The interaction law `name` with its table from `[controller]`, on the geometric law `base`
/// pushing on `wall` (its frame at t = 0; `observer.wall_x` unset: the wall's offset along its
/// inward normal), the apparent mass taken at the initial state.
fn interaction_law(
    name: ControllerMrName,
    k: &ControllerMrSettings,
    base: Geometric,
    contact: &Contact3Section,
    initial: &StateMr,
) -> ShippedControllerMr {
    use aeroarm_core::interaction::WallFrame;
    use aeroarm_core::multirotor::interaction::{CascadeMr, InteractionMr, LawMr};
    let frame = WallFrame::new(Vector3::from(contact.geometry.wall_normal), contact.point_at(0.0));
    let kind = match name {
        ControllerMrName::PaperIntegral => LawMr::PaperIntegral(k.integral),
        ControllerMrName::Impedance => LawMr::Impedance(k.impedance),
        ControllerMrName::EnergyTank => LawMr::EnergyTank(k.energy_tank),
        ControllerMrName::Admittance => LawMr::Admittance(k.admittance),
        ControllerMrName::HybridForce => LawMr::HybridForce(k.hybrid),
        ControllerMrName::ObserverForce => {
            let mut g = k.observer;
            if g.wall_x.is_nan() {
                g.wall_x = frame.offset;
            }
            LawMr::ObserverForce(g)
        }
        other => unreachable!("{other:?} is not an interaction law"),
    };
    ShippedControllerMr::Interaction(InteractionMr { kind, cascade: CascadeMr::new(base, frame, initial) })
}

/// The rotor table of a file: its `[[rotors]]` or its `layout`, validated.
fn rotor_table(f: &ScenarioMrFile, v: &mut Validator) -> ([Rotor; MAX_ROTORS], usize) {
    let p = &f.plant;
    let mut out = [Rotor::NONE; MAX_ROTORS];
    match (&p.layout, f.rotors.is_empty()) {
        (Some(_), false) => {
            v.fail("plant.layout", "set with [[rotors]]", "either `layout` or `[[rotors]]` tables, not both");
            (out, 0)
        }
        (Some(name), true) => {
            let layout = match name.as_str() {
                "quad-x" => Layout::QuadX,
                "hex-x" => Layout::HexX,
                other => {
                    v.fail("plant.layout", format!("\"{other}\""), "\"quad-x\" or \"hex-x\"");
                    return (out, 0);
                }
            };
            let arm = p.arm_length.unwrap_or(f64::NAN);
            if p.arm_length.is_none() {
                v.fail("plant.arm_length", "(not set)", "the layout's arm length in metres (> 0)");
            } else {
                v.positive("plant.arm_length", arm);
            }
            let drag = p.drag.unwrap_or(0.0);
            v.non_negative("plant.drag", drag);
            let thrust = match p.thrust {
                Some(t) => {
                    v.range("plant.thrust", t);
                    Range::from(t)
                }
                None => {
                    v.fail("plant.thrust", "(not set)", "the rotors' thrust range [lo, hi] in N");
                    Range::new(0.0, 0.0)
                }
            };
            let tc = p.time_constant.unwrap_or(0.0);
            v.non_negative("plant.time_constant", tc);
            (layout.rotors(arm, drag, thrust, tc), layout.count())
        }
        (None, true) => {
            v.fail("rotors", "(none)", "[[rotors]] tables or `[plant] layout = \"quad-x\" | \"hex-x\"`");
            (out, 0)
        }
        (None, false) => {
            if f.rotors.len() > MAX_ROTORS {
                v.fail("rotors", format!("{} tables", f.rotors.len()), &format!("at most {MAX_ROTORS} rotors"));
            }
            for (i, (r, o)) in f.rotors.iter().zip(out.iter_mut()).enumerate() {
                let key = |k: &str| format!("rotors[{i}].{k}");
                for (j, x) in r.position.iter().enumerate() {
                    v.finite(&format!("{}[{j}]", key("position")), *x);
                }
                let axis = Vector3::from(r.axis);
                if !(axis.norm().is_finite() && axis.norm() > 0.0) {
                    v.fail(&key("axis"), format!("{:?}", r.axis), "a non-zero vector (normalised on load)");
                }
                if r.spin != 1.0 && r.spin != -1.0 {
                    v.fail(&key("spin"), r.spin, "+1 (counter-clockwise about +axis) or -1");
                }
                v.non_negative(&key("drag"), r.drag);
                v.range(&key("thrust"), r.thrust);
                v.non_negative(&key("time_constant"), r.time_constant);
                *o = Rotor {
                    position: Vector3::from(r.position),
                    axis: axis.try_normalize(0.0).unwrap_or(Vector3::z()),
                    spin: r.spin,
                    drag: r.drag,
                    thrust: Range::from(r.thrust),
                    time_constant: r.time_constant,
                };
            }
            (out, f.rotors.len().min(MAX_ROTORS))
        }
    }
}
