//! The family parts of `summary.json`: the 3-D run's `spatial` ([`Spatial3`]) and the
//! multirotor run's `multirotor` ([`MultirotorPart`]), the values [`crate::summary::Summary`]
//! holds beside its common part. Their builders are `Summary::new3` (`summary3`) and
//! `Summary::new_mr` ([`crate::summary_mr`]); the types live here, apart from both, so that the
//! summary and its builders import them and not each other.

use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;

/// `null` (a non-finite number as written) reads back as NaN.
pub(crate) fn num<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// One value per input `u = [T, F_x, F_y, tau_z, f_m, f_l, f_e]`, keyed as in summary.json.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct PerInput3<T> {
    #[serde(rename = "F_x")]
    pub flap_x: T,
    #[serde(rename = "F_y")]
    pub flap_y: T,
    #[serde(rename = "T")]
    pub thrust: T,
    pub f_e: T,
    pub f_l: T,
    pub f_m: T,
    pub tau_z: T,
}

impl<T: Copy> PerInput3<T> {
    /// From `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
    pub fn from_array(v: [T; 7]) -> Self {
        Self { thrust: v[0], flap_x: v[1], flap_y: v[2], tau_z: v[3], f_m: v[4], f_l: v[5], f_e: v[6] }
    }
    /// As `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
    pub fn to_array(self) -> [T; 7] {
        [self.thrust, self.flap_x, self.flap_y, self.tau_z, self.f_m, self.f_l, self.f_e]
    }
}

/// One value per arm joint, by name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Joints3 {
    #[serde(deserialize_with = "num")]
    pub d_e: f64,
    #[serde(deserialize_with = "num")]
    pub d_l: f64,
    #[serde(deserialize_with = "num")]
    pub d_m: f64,
}

impl Joints3 {
    /// From `[d_m, d_l, d_e]`.
    pub fn from_array(v: [f64; 3]) -> Self {
        Self { d_m: v[0], d_l: v[1], d_e: v[2] }
    }
}

/// The final state of a 3-D run by name: the file coordinates, their rates (Euler rates), the
/// body rates and the attitude quaternion (normalized, `[w, x, y, z]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FinalState3 {
    /// `[x, y, z, roll, pitch, yaw, d_m, d_l, d_e]` [m, rad].
    pub q: [f64; 9],
    /// Their time derivatives.
    pub q_dot: [f64; 9],
    /// Body rates [rad/s].
    pub omega: [f64; 3],
    /// Attitude quaternion `[w, x, y, z]`.
    pub quaternion: [f64; 4],
}

/// The 3-D part of `summary.json` (fields in file order: alphabetical).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Spatial3 {
    /// Actuator ranges `[lo, hi]` of the seven inputs.
    pub actuators: PerInput3<[f64; 2]>,
    /// Start of the `*_after` window \[s\].
    #[serde(default, deserialize_with = "num")]
    pub after: f64,
    /// f_c at the last control sample \[N\].
    #[serde(default, deserialize_with = "num")]
    pub final_f_c: f64,
    /// The final state.
    pub final_state: FinalState3,
    /// |yaw - yaw*| at the last control sample \[rad\].
    #[serde(default, deserialize_with = "num")]
    pub final_yaw_error: f64,
    /// max |f_m|, |f_l|, |f_e| applied \[N\].
    pub max_abs_arm: Joints3,
    /// max |d - d*| per joint \[m\].
    pub max_joint_error: Joints3,
    /// max |d - d*| per joint from `after` on \[m\].
    #[serde(default)]
    pub max_joint_error_after: Option<Joints3>,
    /// max |p - p*| from `after` on \[m\].
    #[serde(default)]
    pub max_position_error_after: Option<f64>,
    /// max tilt, the angle between z_b and z \[rad\].
    #[serde(default, deserialize_with = "num")]
    pub max_tilt: f64,
    /// max tilt from `after` on \[rad\].
    #[serde(default)]
    pub max_tilt_after: Option<f64>,
    /// max |yaw - yaw*| \[rad\].
    #[serde(default, deserialize_with = "num")]
    pub max_yaw_error: f64,
    /// max |yaw - yaw*| from `after` on \[rad\].
    #[serde(default)]
    pub max_yaw_error_after: Option<f64>,
    /// First control sample at which each input was clamped \[s\].
    pub saturation_first_t: PerInput3<Option<f64>>,
    /// Fraction of the control samples each input was clamped.
    pub saturation_fraction: PerInput3<f64>,
    /// Time each input was clamped \[s\].
    pub saturation_seconds: PerInput3<f64>,
}

/// The final state of a multirotor run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FinalStateMr {
    /// Base position \[m\].
    pub position: [f64; 3],
    /// ZYX Euler `[roll, pitch, yaw]` \[rad\].
    pub attitude: [f64; 3],
    /// Base velocity, inertial \[m/s\].
    pub velocity: [f64; 3],
    /// Body rates \[rad/s\].
    pub body_rates: [f64; 3],
    /// Joint positions by URDF name.
    pub joints: BTreeMap<String, f64>,
    /// Joint rates by URDF name.
    pub joint_rates: BTreeMap<String, f64>,
}

/// The multirotor part of `summary.json` (fields in file order: alphabetical).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultirotorPart {
    /// Input ranges `[lo, hi]` by input name (`T_1` ... then the joints' `tau_<joint>`).
    pub actuators: BTreeMap<String, [f64; 2]>,
    /// Control samples where the allocation left the least-squares thrusts (a rotor at its range).
    pub allocation_saturated_samples: u64,
    /// The final state.
    pub final_state: FinalStateMr,
    /// The actuated joints, URDF order.
    pub joints: Vec<String>,
    /// max |q - q*| per joint \[rad or m\].
    pub max_joint_error: BTreeMap<String, f64>,
    /// max tilt \[rad\].
    pub max_tilt: f64,
    /// max |yaw - yaw*| \[rad\].
    pub max_yaw_error: f64,
    /// RMS of |p - p*| over all control samples (free flight and contact) \[m\].
    pub rms_position_error: Option<f64>,
    /// Number of rotors.
    pub rotors: usize,
    /// The rotor table (what the pictures draw: position, axis, spin, range); absent in files
    /// written before it was added.
    #[serde(default)]
    pub rotor_table: Vec<RotorEntry>,
    /// First control sample at which each input was clamped \[s\], by input name.
    #[serde(default)]
    pub saturation_first_t: BTreeMap<String, Option<f64>>,
    /// Fraction of the control samples each input was clamped, by input name.
    pub saturation_fraction: BTreeMap<String, f64>,
    /// Time each input was clamped \[s\], by input name.
    #[serde(default)]
    pub saturation_seconds: BTreeMap<String, f64>,
    /// The URDF as written in the scenario.
    pub urdf: String,
}

/// One rotor of the scenario's table (`[[rotors]]`, base link frame).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RotorEntry {
    /// Position \[m\].
    pub position: [f64; 3],
    /// Unit thrust axis.
    pub axis: [f64; 3],
    /// +1 counter-clockwise about +axis, -1 clockwise.
    pub spin: f64,
    /// Thrust range \[N\].
    pub thrust: [f64; 2],
}
