//! What a 3-D controller reads, follows and returns (the [`super::Spatial`] side of
//! [`crate::control::Controller`]).

use super::{Input3, State3};
use crate::control::Diagnostics;
use crate::reference::Sample;

/// What a 3-D controller reads at a control sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement3 {
    /// The state as the sensors report it (the true state without a sensor model).
    pub state: State3,
    /// The force sensor's reading of the normal contact force f_c \[N\] (the true f_c without a
    /// force-sensor model).
    pub contact_force: f64,
}

/// The 3-D reference at one instant (values and time derivatives): position, heading yaw*, the
/// three joints and the force set point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceSample3 {
    /// x* \[m\]
    pub x: Sample,
    /// y* \[m\]
    pub y: Sample,
    /// z* \[m\]
    pub z: Sample,
    /// yaw* \[rad\], the heading of the thrust vectoring
    pub yaw: Sample,
    /// d_m* \[m\]
    pub d_m: Sample,
    /// d_l* \[m\]
    pub d_l: Sample,
    /// d_e* \[m\]
    pub d_e: Sample,
    /// f_c* \[N\] (0 unless a force set point is configured)
    pub f_c: Sample,
}

/// Everything a 3-D control sample produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput3 {
    /// Inputs applied (clamped to the actuator ranges).
    pub input: Input3,
    /// Inputs commanded before clamping.
    pub commanded: Input3,
    /// Which of `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` were clamped.
    pub saturated: [bool; 7],
    /// Attitude reference `[roll_c, pitch_c, yaw_c]` \[rad\] (NaN for open loop).
    pub attitude_c: [f64; 3],
    /// Control vector v_c \[N\], inertial (NaN for open loop).
    pub v_c: [f64; 3],
    /// |v_c| = 0 or the thrust-vectoring root s = 0 at this sample (the 3-D assumption (15)).
    pub assumption_15_violated: bool,
    /// `|v_c|^2 < f_e^2 + f_l^2`, so the root was clipped at zero (paper law only).
    pub vc_below_arm: bool,
    /// The law's estimates (NaN where it has none).
    pub diagnostics: Diagnostics,
}

impl Default for ControlOutput3 {
    fn default() -> Self {
        Self {
            input: Input3::default(),
            commanded: Input3::default(),
            saturated: [false; 7],
            attitude_c: [f64::NAN; 3],
            v_c: [f64::NAN; 3],
            assumption_15_violated: false,
            vc_below_arm: false,
            diagnostics: Diagnostics::NONE,
        }
    }
}

impl ControlOutput3 {
    /// The output of a law that only commands inputs: `input = commanded = u` (the runner clamps
    /// it), no attitude reference or control vector (NaN).
    pub fn from_command(u: Input3) -> Self {
        Self { input: u, commanded: u, ..Self::default() }
    }

    /// Clamp the command to the actuator ranges (`input` and `saturated` from `commanded`).
    #[inline]
    pub fn clamp_to(&mut self, limits: &super::ActuatorLimits3) {
        let (input, saturated) = limits.clamp(&self.commanded);
        self.input = input;
        self.saturated = saturated;
    }
}
