//! What every multirotor controller reads ([`MeasurementMr`]), follows ([`ReferenceMr`]) and
//! returns ([`OutputMr`]): the family's [`Space`]. Its own module, below the laws: the geometric
//! law ([`super::geometric`]), the interaction laws' cascade ([`super::interaction`]) and the
//! shipped laws' dispatch ([`super::control`]) all import it, none of them imports another's
//! caller.

use super::model::LimitsMr;
use super::{InputMr, StateMr, INPUTS, MAX_JOINTS};
use crate::family::{Multirotor, Space};
use crate::reference::Sample;

/// What a multirotor controller reads: the state and the contact-force reading f_c \[N\]
/// ([`crate::family::Reading`], the one measurement shape).
pub type MeasurementMr = crate::family::Reading<StateMr>;

/// The reference sample: base position and heading, the joints, the effector's reach, the force
/// set point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceMr {
    /// x* \[m\]
    pub x: Sample,
    /// y* \[m\]
    pub y: Sample,
    /// z* \[m\]
    pub z: Sample,
    /// yaw* \[rad\]
    pub yaw: Sample,
    /// q_j* per joint \[rad or m\]
    pub joints: [Sample; MAX_JOINTS],
    /// f_c* \[N\]
    pub f_c: Sample,
    /// The scenario's `reference.d_e`: the effector's reach along the wall's inward normal nu
    /// from the base, `nu . (p_e* - p*)` \[m\] (the planar contract's d_e, the arm's extension
    /// towards the wall, on an arm of revolute joints; [`super::interaction`], "The effector's
    /// set point"). A NaN value (the default) leaves the effector where the joints' set points
    /// put it.
    pub reach: Sample,
    /// A shift of the effector's set point along nu on top of that \[m\] (0 from a scenario; the
    /// admittance's shaped set point, [`super::interaction`]).
    pub d_e: Sample,
}

impl Default for ReferenceMr {
    fn default() -> Self {
        let z = Sample::default();
        ReferenceMr {
            x: z,
            y: z,
            z,
            yaw: z,
            joints: [z; MAX_JOINTS],
            f_c: z,
            reach: Sample { value: f64::NAN, ..z },
            d_e: z,
        }
    }
}

/// What a control sample produces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OutputMr {
    /// The input applied (clamped).
    pub input: InputMr,
    /// The input commanded before clamping.
    pub commanded: InputMr,
    /// Which inputs were clamped.
    pub saturated: [bool; INPUTS],
    /// The base wrench the law asked of the rotors `[F; M]` \[N, N m\] (base frame; 0 open loop).
    pub wrench: [f64; 6],
    /// Whether the allocation had to leave the least-squares thrusts (a rotor at its range).
    pub allocation_saturated: bool,
    /// The interaction laws' estimates (NaN where the law has none).
    pub diagnostics: crate::control::Diagnostics,
}

impl OutputMr {
    /// The output of a law that commands `u` directly.
    pub fn from_command(u: InputMr) -> Self {
        OutputMr { input: u, commanded: u, ..OutputMr::default() }
    }
    /// Clamp the command to `limits` (input and flags recomputed).
    pub fn clamp_to(&mut self, limits: &LimitsMr) {
        for i in 0..INPUTS {
            let (v, s) = limits.ranges[i].clamp(self.commanded[i]);
            self.input[i] = v;
            self.saturated[i] = s;
        }
    }
}

crate::commanded_output!(OutputMr, InputMr, [bool; INPUTS]);

crate::family::set_points!(ReferenceMr);

impl Space for Multirotor {
    type Measurement = MeasurementMr;
    type Reference = ReferenceMr;
    type Output = OutputMr;
}
