//! 3-D scenario files: TOML per `docs/scenario-contract-3d.md` (`[plant] model = "full-3d"`),
//! with the planar loader's habits: documented defaults, unknown keys rejected everywhere (at
//! their line and column, every allowed key named), wrong array lengths named by serde at their
//! line and column, and validation whose errors name the key, the value and the allowed range.
//!
//! The sections are the planar ones made 3-D ([`crate::scenario`] has the planar file); what is
//! shared is shared, not copied: signals ([`SignalSpec`]), `[sim]` ([`SimSection`]), the force
//! sensor, the contact-law and gust names, the one-table-two-types reader ([`Keyed`]) and the
//! validator.
//!
//! What 3-D adds to the contract's keys (extensions, docs/scenario.md "3-D scenarios"):
//! - `contact.wall_point`: each of its three components may be a signal (a number, a knot list
//!   or a sine) — a moving plane that translates (its normal stays fixed), the 3-D form of the
//!   planar moving wall `wall_x`; its velocity is the signals' analytic derivative.
//! - `controller.kp_yaw`, `kd_yaw` (the contract's), `[controller.model]` with 3-vector inertias.
//! - `[limits]` `ground_z`, `max_tilt` (the angle between z_b and z), `d_m`, `d_l`, `d_e`.
//! - `[sensors]`: noise and bias on each of the 18 file coordinates (`x ... d_e`, `x_dot ...
//!   d_e_dot`, Euler angles and Euler rates).
//! - `[actuators]` `time_constant`, `rate_limit` per input: `thrust`, `flap` (both flaps),
//!   `flap_x`, `flap_y` (one flap, over `flap`), `yaw_torque`, `f_m`, `f_l`, `f_e`.
//! - `[disturbances]`: `wind`, gust `intensity` / `amplitude` and the effector pulse's `force`
//!   as 3-vectors (inertial frame).

use crate::scenario::{
    defaults, parse_text, validate_star, ActuatorDynamics, ContactName, DisturbanceSection, ExtraKeys, Family,
    FamilyScenario, KappaSign, KeyError, Keyed, NominalSection, PerInputTable, ScenarioError, SensorSection,
    SignalSpec, SimConfig, SimSection, Validator,
};
use aeroarm_core::interaction::WallFrame;
use aeroarm_core::math::NestedSaturation;
use aeroarm_core::spatial::control::{AttitudeLaw3, ControllerKind3, PaperLaws3, ShippedController3};
use aeroarm_core::spatial::{state_from_q, ActuatorLimits3, Coords3, Input3, Params3, Plane, State3};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Documented defaults of the 3-D keys that differ from the planar ones.
pub mod defaults3 {
    /// Initial configuration `q = [x, y, z, roll, pitch, yaw, d_m, d_l, d_e]`: the planar
    /// default `[0, 1, 0, 0, 0.05]` under the contract's map.
    pub const Q0: [f64; 9] = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05];
    /// Yaw PD gains `[kp_yaw, kd_yaw]` (the contract's example).
    pub const YAW_GAINS: [f64; 2] = [0.5, 0.5];
}

// ---------------------------------------------------------------------------------------------
// The file, one to one.

/// A 3-D scenario file as written (all sections optional except `duration`; `[plant]` must say
/// `model = "full-3d"`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario3File {
    /// Free text; defaults to the file stem.
    pub name: Option<String>,
    /// Simulated duration \[s\], required.
    pub duration: f64,
    /// `[plant]`
    #[serde(default)]
    pub plant: Plant3Section,
    /// `[actuators]`
    #[serde(default)]
    pub actuators: Actuator3Section,
    /// `[initial]`
    #[serde(default)]
    pub initial: Initial3Section,
    /// `[contact]`
    #[serde(default)]
    pub contact: Contact3Section,
    /// `[controller]`
    #[serde(default)]
    pub controller: Controller3Section,
    /// `[reference]`
    #[serde(default)]
    pub reference: Reference3Section,
    /// `[sim]` (as the planar one)
    #[serde(default)]
    pub sim: SimSection,
    /// `[limits]`: the envelope outside which a run stops.
    #[serde(default)]
    pub limits: Limits3,
    /// `[sensors]`: noise, bias, delay of the measurements.
    #[serde(default)]
    pub sensors: SensorSection<State3, 18>,
    /// `[disturbances]`: wind, gusts, pushes.
    #[serde(default)]
    pub disturbances: DisturbanceSection<3>,
    /// `[output]` (as the planar one): extra files of a run.
    #[serde(default)]
    pub output: crate::scenario::OutputSection,
}

/// `[plant]`: `model` plus the core's [`Params3`] (the contract's defaults).
pub type Plant3Section = Keyed<Params3, PlantModel3>;

/// The `model` key of a 3-D `[plant]` (must be `"full-3d"`; checked by [`Scenario3::from_file`]
/// so that a planar name gets a message saying which loader takes it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlantModel3 {
    /// `plant.model` as written.
    pub model: Option<String>,
    /// `joint_stops`, `stop_stiffness`, `stop_damping`, `stroke_d_m`, `stroke_d_l`, `stroke_d_e`
    /// (extension).
    pub stops: crate::stops::StopKeys<3>,
}

impl ExtraKeys for PlantModel3 {
    const KEYS: &'static [&'static str] =
        &["model", "joint_stops", "stop_stiffness", "stop_damping", "stroke_d_m", "stroke_d_l", "stroke_d_e"];
    const FIRST: bool = true;
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error> {
        if key == "model" {
            self.model = Some(map.next_value()?);
            return Ok(());
        }
        self.stops.read(key, map, &["d_m", "d_l", "d_e"])
    }
}

/// `[actuators]`: the seven inputs' ranges (the core's [`ActuatorLimits3`]) plus actuator
/// dynamics.
pub type Actuator3Section = Keyed<ActuatorLimits3, ActuatorDynamics3>;

/// A value per input of a 3-D `[actuators.time_constant]` / `rate_limit` table: `flap` sets both
/// flaps, `flap_x` / `flap_y` one of them (over `flap`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PerInput3 {
    pub thrust: Option<f64>,
    pub flap: Option<f64>,
    pub flap_x: Option<f64>,
    pub flap_y: Option<f64>,
    pub yaw_torque: Option<f64>,
    pub f_m: Option<f64>,
    pub f_l: Option<f64>,
    pub f_e: Option<f64>,
}

/// Names of the seven inputs in `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` order, as the actuator
/// dynamics tables name them.
pub const INPUT_KEYS3: [&str; 7] = ["thrust", "flap_x", "flap_y", "yaw_torque", "f_m", "f_l", "f_e"];

impl PerInput3 {
    /// `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`, unset entries `default`.
    pub fn to_array(self, default: f64) -> [f64; 7] {
        [
            self.thrust,
            self.flap_x.or(self.flap),
            self.flap_y.or(self.flap),
            self.yaw_torque,
            self.f_m,
            self.f_l,
            self.f_e,
        ]
        .map(|v| v.unwrap_or(default))
    }
}

impl PerInputTable for PerInput3 {
    type Channels = [f64; 7];
    fn channels(self, default: f64) -> [f64; 7] {
        self.to_array(default)
    }
    fn entries(&self) -> Vec<(&'static str, Option<f64>)> {
        vec![
            ("thrust", self.thrust),
            ("flap", self.flap),
            ("flap_x", self.flap_x),
            ("flap_y", self.flap_y),
            ("yaw_torque", self.yaw_torque),
            ("f_m", self.f_m),
            ("f_l", self.f_l),
            ("f_e", self.f_e),
        ]
    }
}

/// The extension keys of a 3-D `[actuators]` (the planar ones over the seven inputs).
pub type ActuatorDynamics3 = ActuatorDynamics<PerInput3>;

/// `[initial]`: `q = [x, y, z, roll, pitch, yaw, d_m, d_l, d_e]` and its time derivative
/// (Euler rates).
pub type Initial3Section = crate::scenario::InitialOf<9>;

impl Default for Initial3Section {
    fn default() -> Self {
        Self { q: defaults3::Q0, q_dot: [0.0; 9] }
    }
}

/// The 3-D wall's geometry in `[contact]`: the plane through `wall_point` with `wall_normal`.
#[derive(Clone, Debug, PartialEq)]
pub struct WallPlane {
    /// A point of the plane \[m\]; each component a number (fixed) or a knot list or sine (a
    /// translating plane, [`Contact3Section::wall_motion`]).
    pub wall_point: [SignalSpec; 3],
    /// The normal into the free side (normalized when loaded; must not be zero).
    pub wall_normal: [f64; 3],
}

impl Default for WallPlane {
    fn default() -> Self {
        Self {
            wall_point: [SignalSpec::Constant(1.0), SignalSpec::Constant(0.0), SignalSpec::Constant(0.0)],
            wall_normal: [-1.0, 0.0, 0.0],
        }
    }
}

impl ExtraKeys for WallPlane {
    const KEYS: &'static [&'static str] = &["wall_point", "wall_normal"];
    const FIRST: bool = true;
    const AFTER: usize = 1;
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error> {
        if key == "wall_point" {
            self.wall_point = map.next_value()?;
        } else {
            self.wall_normal = map.next_value()?;
        }
        Ok(())
    }
}

impl crate::scenario::WallCheck for WallPlane {
    fn validate(&self, v: &mut Validator) {
        for (i, s) in self.wall_point.iter().enumerate() {
            v.signal(&format!("contact.wall_point[{i}]"), s);
        }
        let mut finite = true;
        for (i, x) in self.wall_normal.iter().enumerate() {
            finite &= v.finite(&format!("contact.wall_normal[{i}]"), *x);
        }
        if finite && Vector3::from(self.wall_normal).norm() == 0.0 {
            let [a, b, d] = self.wall_normal;
            v.fail(
                "contact.wall_normal",
                format!("[{a}, {b}, {d}]"),
                "a non-zero vector (the plane's normal into the free side; it is normalized)",
            );
        }
    }
}

/// `[contact]` of a 3-D scenario: the wall as a plane and its contact law.
pub type Contact3Section = crate::scenario::ContactOf<WallPlane>;

/// The path of a translating plane: each component of its point a signal ([`SignalSpec`]); the
/// velocity is their analytic derivative.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanePath(pub [SignalSpec; 3]);

impl PlanePath {
    /// `(point, velocity)` at `t` \[s\] (the runner's `PlaneMotion`).
    #[inline]
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let s = [0, 1, 2].map(|i| self.0[i].signal().sample(t));
        (Vector3::new(s[0].value, s[1].value, s[2].value), Vector3::new(s[0].d1, s[1].d1, s[2].d1))
    }
}

impl Contact3Section {
    /// The unit normal (the written one normalized; `[-1, 0, 0]` if it is zero or not finite,
    /// which validation rejects).
    pub fn unit_normal(&self) -> Vector3<f64> {
        let n = Vector3::from(self.geometry.wall_normal);
        let norm = n.norm();
        if norm.is_finite() && norm > 0.0 {
            n / norm
        } else {
            Vector3::new(-1.0, 0.0, 0.0)
        }
    }

    /// The point of the plane at time `t` \[m\] (whether or not there is a wall).
    pub fn point_at(&self, t: f64) -> Vector3<f64> {
        PlanePath(self.geometry.wall_point.clone()).at(t).0
    }

    /// The core's plane at t = 0 (the law's keys into the [`ContactLaw`](aeroarm_core::contact::ContactLaw) enum and a
    /// [`Friction`](aeroarm_core::contact::Friction)); [`Plane::NONE`] without a law.
    pub fn plane(&self) -> Plane {
        let Some(law) = self.law() else { return Plane::NONE };
        let (point, velocity) = PlanePath(self.geometry.wall_point.clone()).at(0.0);
        Plane {
            point,
            normal: self.unit_normal(),
            velocity,
            law,
            unilateral: self.unilateral,
            friction: self.friction(),
        }
    }

    /// The plane's motion for the runner: `None` without a wall or when every component of
    /// `wall_point` is a number (a fixed plane takes the plant's path untouched).
    pub fn wall_motion(&self) -> Option<PlanePath> {
        let fixed = self.geometry.wall_point.iter().all(|s| matches!(s, SignalSpec::Constant(_)));
        (self.model != ContactName::None && !fixed).then(|| PlanePath(self.geometry.wall_point.clone()))
    }
}

/// `controller.kind` of a 3-D scenario: the planar names, one list for both families (every law,
/// the interaction laws included, runs on the 3-D plant over the wall's contact frame).
pub type Controller3Name = crate::scenario::ControllerName;

/// `[controller]`: the gains ([`Gains3`]) plus the keys that choose and build the law.
pub type Controller3Section = Keyed<Gains3, Controller3Settings>;

/// The gains of a 3-D `[controller]`: the star gains and levels of the nested saturations (the
/// planar ones, used componentwise), the roll/pitch PD gains k_P, k_D and the yaw PD gains.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct Gains3 {
    pub k1: f64,
    pub k2: f64,
    pub lambda1: f64,
    pub lambda2: f64,
    pub epsilon: f64,
    pub epsilon_m: f64,
    /// k_P of roll and pitch [N m/rad].
    pub kp: f64,
    /// k_D of roll and pitch \[s\] (printed form of eq. 22).
    pub kd: f64,
    /// k_P of yaw [N m/rad].
    pub kp_yaw: f64,
    /// k_D of yaw \[s\].
    pub kd_yaw: f64,
    /// The sign of kappa_m in the arm law (eq. 7 extended): as the planar key.
    pub kappa_m_sign: KappaSign,
}

impl Default for Gains3 {
    fn default() -> Self {
        let g = defaults::GAINS;
        let [kp_yaw, kd_yaw] = defaults3::YAW_GAINS;
        Self {
            k1: g[0],
            k2: g[1],
            lambda1: g[2],
            lambda2: g[3],
            epsilon: g[4],
            epsilon_m: g[5],
            kp: g[6],
            kd: g[7],
            kp_yaw,
            kd_yaw,
            kappa_m_sign: KappaSign::Stabilizing,
        }
    }
}

impl crate::scenario::GainKeys for Gains3 {
    fn validate(&self, v: &mut Validator) {
        let k = self;
        validate_star(v, [k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon, k.epsilon_m]);
        for (key, val) in [
            ("controller.kp", k.kp),
            ("controller.kd", k.kd),
            ("controller.kp_yaw", k.kp_yaw),
            ("controller.kd_yaw", k.kd_yaw),
        ] {
            v.non_negative(key, val);
        }
    }
}

/// The keys of a 3-D `[controller]` besides the gains: the planar ones with the 3-D open-loop
/// input `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` and 3-vector inertias in `[controller.model]`.
pub type Controller3Settings = crate::scenario::ControllerSettings<7, [f64; 3]>;

/// `[controller.model]` of a 3-D scenario: the planar section with 3-vector inertias.
pub type Nominal3Section = NominalSection<[f64; 3]>;

crate::scenario::nominal_apply!([f64; 3], Params3);

/// `[reference]` of a 3-D scenario: x*, y*, z*, the heading yaw*, d_m*, d_l*, d_e* (each
/// defaulting to the initial value of its coordinate) and the force set point f_c* (default 0).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct Reference3Section {
    pub x: Option<SignalSpec>,
    pub y: Option<SignalSpec>,
    pub z: Option<SignalSpec>,
    pub yaw: Option<SignalSpec>,
    pub d_m: Option<SignalSpec>,
    pub d_l: Option<SignalSpec>,
    pub d_e: Option<SignalSpec>,
    pub f_c: Option<SignalSpec>,
}

impl Reference3Section {
    fn entries(&self) -> [(&'static str, &Option<SignalSpec>); 8] {
        [
            ("x", &self.x),
            ("y", &self.y),
            ("z", &self.z),
            ("yaw", &self.yaw),
            ("d_m", &self.d_m),
            ("d_l", &self.d_l),
            ("d_e", &self.d_e),
            ("f_c", &self.f_c),
        ]
    }
}

/// `[limits]` of a 3-D scenario: the envelope of a run (each check off unless configured).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Limits3 {
    /// The ground plane: the run stops as `crashed` when z < ground_z \[m\].
    pub ground_z: Option<f64>,
    /// The run stops as `limit` when the tilt (the angle between z_b and z) exceeds this \[rad\].
    pub max_tilt: Option<f64>,
    /// Stroke of d_m [lo, hi] \[m\].
    pub d_m: Option<[f64; 2]>,
    /// Stroke of d_l [lo, hi] \[m\].
    pub d_l: Option<[f64; 2]>,
    /// Stroke of d_e [lo, hi] \[m\].
    pub d_e: Option<[f64; 2]>,
}

impl Limits3 {
    fn validate(&self, v: &mut Validator) {
        if let Some(g) = self.ground_z {
            v.finite("limits.ground_z", g);
        }
        if let Some(t) = self.max_tilt {
            v.positive("limits.max_tilt", t);
        }
        for (key, r) in [("limits.d_m", self.d_m), ("limits.d_l", self.d_l), ("limits.d_e", self.d_e)] {
            if let Some(r) = r {
                v.range(key, r);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The validated scenario.

/// Owned 3-D references (signals as written, every one set).
#[derive(Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct Reference3Spec {
    pub x: SignalSpec,
    pub y: SignalSpec,
    pub z: SignalSpec,
    pub yaw: SignalSpec,
    pub d_m: SignalSpec,
    pub d_l: SignalSpec,
    pub d_e: SignalSpec,
    pub f_c: SignalSpec,
}

/// A validated, ready-to-run 3-D scenario.
#[derive(Clone, Debug)]
pub struct Scenario3 {
    /// Name.
    pub name: String,
    /// Duration \[s\].
    pub duration: f64,
    /// The true plant's parameters.
    pub params: Params3,
    /// The wall at t = 0 ([`Plane::NONE`] without a contact law).
    pub wall: Plane,
    /// The parameters the controller was built from (`[controller.model]` over `[plant]`).
    pub nominal: Params3,
    /// The controller (built from `[controller]` with the nominal parameters, as the planar
    /// [`crate::scenario::Scenario::controller`]).
    pub controller: ShippedController3,
    /// `controller.kind`.
    pub controller_kind: Controller3Name,
    /// The gains as written.
    pub gains: Gains3,
    /// `controller.input` (open-loop).
    pub input: Input3,
    /// Controller rate \[Hz\].
    pub rate: f64,
    /// Actuator ranges every command is clamped to.
    pub actuator_limits: ActuatorLimits3,
    /// `[contact]` as written (the wall's keys, also without a law; the moving plane's path).
    pub contact: Contact3Section,
    /// Initial state (19 numbers, quaternion attitude).
    pub initial: State3,
    /// Initial `(q, q_dot)` as written.
    pub initial_q: (Coords3, Coords3),
    /// References.
    pub reference: Reference3Spec,
    /// Timing.
    pub sim: SimConfig,
    /// The envelope.
    pub limits: Limits3,
    /// The joints' end stops (`[plant] joint_stops = true`).
    pub stops: Option<aeroarm_core::stops::JointStops<3>>,
    /// Sensors, actuator dynamics, disturbances.
    pub realism: crate::realism::Realism<aeroarm_core::family::Spatial>,
    /// `[output]`: extra files of a run.
    pub output: crate::scenario::OutputSection,
    /// Allowed but probably not meant (a hover point outside an actuator range).
    pub warnings: Vec<String>,
}

impl FamilyScenario for Scenario3 {
    const FAMILY: Family = Family::Spatial;
    type File = Scenario3File;
    fn from_file(file: Scenario3File, default_name: &str) -> Result<Self, Vec<KeyError>> {
        Scenario3::from_file(file, default_name)
    }
}

impl Scenario3 {
    crate::scenario::load_and_from_table!("a 3-D scenario");

    /// Parse and validate 3-D scenario text; `origin` names it in errors, `default_name` is used
    /// when the file has no `name`. A planar text is refused with a message naming its family
    /// ([`crate::AnyScenario`] loads either).
    pub fn parse(text: &str, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        parse_text(text, origin, default_name).map_err(|(e, _)| e)
    }

    /// Validate a parsed file and build the runtime types. Returns every problem found.
    pub fn from_file(file: Scenario3File, default_name: &str) -> Result<Self, Vec<KeyError>> {
        let mut v = Validator::default();
        let f = &file;
        match f.plant.extra.model.as_deref() {
            Some(super::MODEL_3D) => {}
            written => v.fail(
                "plant.model",
                written.map_or_else(|| "(not set)".to_string(), |m| format!("\"{m}\"")),
                &format!(
                    "\"{}\" in a 3-D scenario (a file without `model` is planar; every family's models: {})",
                    super::MODEL_3D,
                    Family::model_list()
                ),
            ),
        }
        let params = f.plant.core;
        params.problems(&mut v.core("plant"));
        f.plant.extra.stops.validate(&mut v, "plant", &["d_m", "d_l", "d_e"]);
        let a = &f.actuators;
        a.core.problems(&mut v.core("actuators"));
        a.extra.validate(&mut v);
        f.initial.validate(&mut v);
        f.contact.validate(&mut v);
        f.controller.validate(&mut v);
        v.signals("reference", f.reference.entries());
        f.sensors.validate(&mut v);
        f.disturbances.validate(&mut v);
        f.limits.validate(&mut v);
        let (gains, k) = (&f.controller.core, &f.controller.extra);
        let sim = f.sim.checked(v, f.duration, k.rate)?;

        let q0 = Coords3::from_row_slice(&f.initial.q);
        let qd0 = Coords3::from_row_slice(&f.initial.q_dot);
        let r = &f.reference;
        let or_initial = |spec: &Option<SignalSpec>, v0: f64| spec.clone().unwrap_or(SignalSpec::Constant(v0));
        let reference = Reference3Spec {
            x: or_initial(&r.x, q0[0]),
            y: or_initial(&r.y, q0[1]),
            z: or_initial(&r.z, q0[2]),
            yaw: or_initial(&r.yaw, q0[5]),
            d_m: or_initial(&r.d_m, q0[6]),
            d_l: or_initial(&r.d_l, q0[7]),
            d_e: or_initial(&r.d_e, q0[8]),
            f_c: or_initial(&r.f_c, 0.0),
        };
        let nominal = k.model.apply(&params);
        let wall = f.contact.plane();
        let mut controller = k.controller(gains, &nominal, a.core);
        // the interaction laws push on the scenario's wall (its plane at t = 0; the contract's
        // default plane without a contact law)
        controller.wall = WallFrame::new(Vector3::from(f.contact.geometry.wall_normal), f.contact.point_at(0.0));
        if let ControllerKind3::ObserverForce(g) = &mut controller.kind {
            // observer-force's RLS assumes the wall's position known (as in the plane)
            if g.wall_x.is_nan() {
                g.wall_x = controller.wall.offset;
            }
        }
        let scn = Scenario3 {
            name: f.name.clone().unwrap_or_else(|| default_name.to_string()),
            duration: f.duration,
            params,
            wall,
            nominal,
            controller,
            controller_kind: k.kind,
            gains: *gains,
            input: Input3::from_array(k.input),
            rate: k.rate,
            actuator_limits: a.core,
            contact: f.contact.clone(),
            initial: state_from_q(&q0, &qd0),
            initial_q: (q0, qd0),
            reference,
            sim,
            limits: f.limits,
            stops: f.plant.extra.stops.stops(),
            realism: crate::realism::Realism::of_sections(&f.sensors, &a.extra, &f.disturbances),
            output: f.output,
            warnings: Vec::new(),
        };
        Ok(Scenario3 { warnings: hover_warnings3(&scn), ..scn })
    }
}

impl crate::scenario::ControllerSettings<7, [f64; 3]> {
    /// The shipped 3-D controller the file names. The one conversion of `[controller]`: one set
    /// of star gains into the two nested saturations (levels eps_m for the arm, eps for the
    /// position, componentwise in 3-D), the nominal masses inside each law, the kappa_m sign as a
    /// number and the attitude gains with the nominal geometry (r, h, c).
    pub fn controller(&self, k: &Gains3, n: &Params3, limits: ActuatorLimits3) -> ShippedController3 {
        let mut laws = PaperLaws3::docking(n, limits);
        laws.arm.gains = NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon_m);
        laws.arm.kappa_sign = match k.kappa_m_sign {
            KappaSign::Stabilizing => -1.0,
            KappaSign::Printed => 1.0,
        };
        laws.position.gains = NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon);
        laws.attitude = AttitudeLaw3 { kp: k.kp, kd: k.kd, kp_yaw: k.kp_yaw, kd_yaw: k.kd_yaw, r: n.r, h: n.h, c: n.c };
        let kind = match self.kind {
            Controller3Name::Paper => ControllerKind3::Paper,
            Controller3Name::VtolBaseline => ControllerKind3::VtolBaseline,
            Controller3Name::OpenLoop => ControllerKind3::OpenLoop(Input3::from_array(self.input)),
            Controller3Name::PaperIntegral => ControllerKind3::PaperIntegral(self.integral),
            Controller3Name::Impedance => ControllerKind3::Impedance(self.impedance),
            Controller3Name::EnergyTank => ControllerKind3::EnergyTank(self.energy_tank),
            Controller3Name::Admittance => ControllerKind3::Admittance(self.admittance),
            Controller3Name::HybridForce => ControllerKind3::HybridForce(self.hybrid),
            Controller3Name::ObserverForce => ControllerKind3::ObserverForce(self.observer),
        };
        ShippedController3::new(kind, laws)
    }
}

/// Warn when the static hover point lies outside an actuator range the closed loop needs (the
/// planar warnings, with the arm's weight torque of the initial attitude about both axes).
fn hover_warnings3(s: &Scenario3) -> Vec<String> {
    if s.controller_kind == Controller3Name::OpenLoop {
        return Vec::new();
    }
    let p = &s.params;
    let weight = p.total_mass() * p.gravity;
    let f_m = p.effector_mass * p.gravity;
    let q = &s.initial_q.0;
    // the arm's weight torque about the c.g. at hover, taken by the flaps: F_x = (r + d_e) m_e g / c,
    // F_y = d_l m_e g / c (the contract's tau_FF with [f_e, f_l, f_m] = [0, 0, m_e g])
    let flap_x = (p.r + q[8]) * f_m / p.c;
    let flap_y = q[7] * f_m / p.c;
    let l = &s.actuator_limits;
    let mut w = Vec::new();
    for (key, range, need, what) in [
        ("actuators.thrust", l.thrust, weight, "the total weight (M + m_m + m_e) g".to_string()),
        ("actuators.f_m", l.f_m, f_m, "the effector weight m_e g the arm must hold".to_string()),
        (
            "actuators.flap",
            l.flap,
            flap_x,
            "the flap force F_x = (r + d_e) m_e g / c that holds the arm's weight torque at the start".to_string(),
        ),
        (
            "actuators.flap",
            l.flap,
            flap_y,
            "the flap force F_y = d_l m_e g / c that holds the arm's weight torque at the start".to_string(),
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
