//! The realism sections of a planar scenario (extensions): `[sensors]`, `[actuators]`'s
//! dynamics, `[disturbances]`, `[limits]`, as written, and their one conversion each.

use super::*;
use crate::realism::{Actuators, Disturbances, Gust, PointLoads, Pulse, Sensed, Sensors};

/// A value per measured coordinate of a family's state `X` (its [`Sensed::NAMES`]), by name
/// (unset = 0): the `[sensors.noise]` / `[sensors.bias]` tables of every family. An unknown name
/// is an error listing the allowed ones (serde's message for a struct's unknown field).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerState<X, const N: usize> {
    values: [f64; N],
    state: core::marker::PhantomData<fn() -> X>,
}

impl<X, const N: usize> Default for PerState<X, N> {
    fn default() -> Self {
        Self { values: [0.0; N], state: core::marker::PhantomData }
    }
}

impl<X: Sensed<N>, const N: usize> PerState<X, N> {
    /// The table of `values` in [`Sensed::NAMES`] order.
    pub fn from_array(values: [f64; N]) -> Self {
        Self { values, state: core::marker::PhantomData }
    }
    /// In [`Sensed::NAMES`] order.
    pub fn to_array(self) -> [f64; N] {
        self.values
    }
    /// The value of the coordinate named `name` (`None`: no such coordinate).
    pub fn get(&self, name: &str) -> Option<f64> {
        X::NAMES.iter().position(|n| *n == name).map(|i| self.values[i])
    }
}

impl<'de, X: Sensed<N>, const N: usize> Deserialize<'de> for PerState<X, N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Table<X, const N: usize>(core::marker::PhantomData<fn() -> X>);
        impl<'de, X: Sensed<N>, const N: usize> serde::de::Visitor<'de> for Table<X, N> {
            type Value = PerState<X, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a table of numbers keyed by {}", X::NAMES.join(", "))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = PerState::default();
                while let Some(key) = map.next_key::<String>()? {
                    match X::NAMES.iter().position(|n| *n == key) {
                        Some(i) => out.values[i] = map.next_value()?,
                        None => return Err(serde::de::Error::unknown_field(&key, X::NAMES)),
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_struct("PerState", X::NAMES, Table(core::marker::PhantomData))
    }
}

/// `[sensors]` (extension), of any family (`X`: its state, sensed through `N` coordinates).
/// Off by default.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields, bound(deserialize = "X: Sensed<N>"))]
pub struct SensorSection<X, const N: usize> {
    /// Seed of the noise [-].
    pub seed: u64,
    /// Measurement delay in whole control periods [-].
    pub delay: u32,
    /// Standard deviation of Gaussian noise per state [unit of the state].
    pub noise: PerState<X, N>,
    /// Constant bias per state [unit of the state].
    pub bias: PerState<X, N>,
    /// `[sensors.force]`: the force/torque sensor on the end effector (ideal when unset).
    pub force: ForceSensorSection,
}

impl<X, const N: usize> Default for SensorSection<X, N> {
    fn default() -> Self {
        Self {
            seed: 0,
            delay: 0,
            noise: PerState::default(),
            bias: PerState::default(),
            force: ForceSensorSection::default(),
        }
    }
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
    /// `[T, F, f_m, f_e]`, unset entries `default`.
    pub fn to_array(self, default: f64) -> [f64; 4] {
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

/// `[disturbances.gust]`, of a family whose forces have `N` components (inertial frame).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields, bound(deserialize = "[f64; N]: Deserialize<'de>"))]
pub struct GustSection<const N: usize> {
    /// "none", "dryden" or "one-minus-cosine".
    pub model: GustName,
    /// Dryden: standard deviation of the gust force per axis \[N\].
    pub intensity: [f64; N],
    /// Dryden: correlation time \[s\].
    pub correlation_time: f64,
    /// 1-cosine: peak force per axis \[N\].
    pub amplitude: [f64; N],
    /// 1-cosine: start \[s\].
    pub start: f64,
    /// 1-cosine: length \[s\].
    pub length: f64,
}

impl<const N: usize> Default for GustSection<N> {
    fn default() -> Self {
        Self {
            model: GustName::None,
            intensity: [0.0; N],
            correlation_time: 1.0,
            amplitude: [0.0; N],
            start: 0.0,
            length: 1.0,
        }
    }
}

/// `[disturbances.effector_pulse]`, `N` force components.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, bound(deserialize = "[f64; N]: Deserialize<'de>"))]
pub struct PulseSection<const N: usize> {
    /// Force on the end effector, inertial frame \[N\].
    pub force: [f64; N],
    /// Start \[s\].
    pub start: f64,
    /// Length \[s\].
    pub length: f64,
}

/// `[disturbances]` (extension), `N` force components. Off by default.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields, bound(deserialize = "[f64; N]: Deserialize<'de>"))]
pub struct DisturbanceSection<const N: usize> {
    /// Seed of the gusts [-].
    pub seed: u64,
    /// Constant wind force on the UAV c.g., inertial frame \[N\].
    pub wind: [f64; N],
    /// Gusts on the UAV.
    pub gust: GustSection<N>,
    /// A push on the end effector.
    pub effector_pulse: Option<PulseSection<N>>,
}

impl<const N: usize> Default for DisturbanceSection<N> {
    fn default() -> Self {
        Self { seed: 0, wind: [0.0; N], gust: GustSection::default(), effector_pulse: None }
    }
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

// The realism sections: the file has per-state / per-input tables with optional entries and a
// gust `model` name next to every model's keys, where the runtime types hold arrays in state
// order and an enum; one conversion each.

impl<X: Sensed<N>, const N: usize> SensorSection<X, N> {
    /// The sensor model, `None` when ideal.
    pub fn sensors(&self) -> Option<Sensors<X, N>> {
        let s = Sensors::new(self.noise.to_array(), self.bias.to_array(), self.delay as usize, self.seed);
        (!s.is_ideal()).then_some(s)
    }

    /// The force sensor model, `None` when ideal. Its noise is seeded from `sensors.seed` on a
    /// stream of its own (the state noise is unchanged by adding it), the same in every family.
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

    pub(crate) fn validate(&self, v: &mut Validator) {
        v.non_negative("sensors.force.noise", self.force.noise);
        v.finite("sensors.force.bias", self.force.bias);
        let b = self.force.bandwidth;
        if b.is_nan() || b <= 0.0 {
            v.fail("sensors.force.bandwidth", b, "a positive number of Hz (inf: unfiltered)");
        }
        for ((name, n), b) in X::NAMES.iter().zip(self.noise.to_array()).zip(self.bias.to_array()) {
            v.non_negative(&format!("sensors.noise.{name}"), n);
            v.finite(&format!("sensors.bias.{name}"), b);
        }
        if self.delay > 10_000 {
            v.fail("sensors.delay", self.delay, "at most 10000 control periods");
        }
    }
}

impl<P: PerInputTable> ActuatorDynamics<P> {
    /// The actuator dynamics over the family's `M` channels, `None` when ideal.
    pub fn actuators<const M: usize>(&self) -> Option<Actuators<M>>
    where
        P: PerInputTable<Channels = [f64; M]>,
    {
        let a = Actuators::new(
            self.time_constant.map_or([0.0; M], |p| p.channels(0.0)),
            self.rate_limit.map_or([f64::INFINITY; M], |p| p.channels(f64::INFINITY)),
        );
        (!a.is_ideal()).then_some(a)
    }
}

impl<const N: usize> DisturbanceSection<N> {
    /// The disturbances on the family's loads `L`, `None` when there are none.
    pub fn disturbances<L: PointLoads<N>>(&self) -> Option<Disturbances<L, N>> {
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

    pub(crate) fn validate(&self, v: &mut Validator) {
        let d = self;
        let each = |v: &mut Validator, key: &str, x: &[f64; N], check: fn(&mut Validator, &str, f64)| {
            for (i, x) in x.iter().enumerate() {
                check(v, &format!("{key}[{i}]"), *x);
            }
        };
        let finite: fn(&mut Validator, &str, f64) = |v, k, x| {
            v.finite(k, x);
        };
        each(v, "disturbances.wind", &d.wind, finite);
        match d.gust.model {
            GustName::None => {}
            GustName::Dryden => {
                each(v, "disturbances.gust.intensity", &d.gust.intensity, Validator::non_negative);
                v.positive("disturbances.gust.correlation_time", d.gust.correlation_time);
            }
            GustName::OneMinusCosine => {
                each(v, "disturbances.gust.amplitude", &d.gust.amplitude, finite);
                v.finite("disturbances.gust.start", d.gust.start);
                v.positive("disturbances.gust.length", d.gust.length);
            }
        }
        if let Some(p) = &d.effector_pulse {
            each(v, "disturbances.effector_pulse.force", &p.force, finite);
            v.finite("disturbances.effector_pulse.start", p.start);
            v.positive("disturbances.effector_pulse.length", p.length);
        }
    }
}

impl Limits {
    pub(crate) fn validate(&self, v: &mut Validator) {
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

impl<F: crate::realism::RealismFamily> crate::realism::Realism<F> {
    /// The realism of a family's file: its `[sensors]`, the actuator dynamics of `[actuators]`
    /// and its `[disturbances]`, each `None` where ideal.
    pub(crate) fn of_sections<X: Sensed<N>, const N: usize, P, const M: usize, L: PointLoads<D>, const D: usize>(
        sensors: &SensorSection<X, N>,
        actuators: &ActuatorDynamics<P>,
        disturbances: &DisturbanceSection<D>,
    ) -> Self
    where
        F: crate::realism::RealismFamily<
            Sensors = Sensors<X, N>,
            Actuators = Actuators<M>,
            Disturbances = Disturbances<L, D>,
        >,
        P: PerInputTable<Channels = [f64; M]>,
    {
        Self {
            sensors: sensors.sensors(),
            force_sensor: sensors.force_sensor(),
            actuators: actuators.actuators(),
            disturbances: disturbances.disturbances(),
        }
    }
}
