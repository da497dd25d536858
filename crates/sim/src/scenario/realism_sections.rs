//! The realism sections of a planar scenario (extensions): `[sensors]`, `[actuators]`'s
//! dynamics, `[disturbances]`, `[limits]`, as written, and their one conversion each.

use super::*;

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

    pub(crate) fn validate(&self, v: &mut Validator) {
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

    pub(crate) fn validate(&self, v: &mut Validator) {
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
