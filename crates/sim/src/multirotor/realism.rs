//! The multirotor family's facts for the one realism layer ([`crate::realism`]): how its state is
//! sensed, its input channels and its point loads. The models themselves (sensors, actuator
//! dynamics, wind, gusts, pushes, the force sensor) are the generic ones, configured by the same
//! `[sensors]`, `[actuators]` and `[disturbances]` sections as the other families'.
//!
//! - **Sensors** ([`Sensed`] of [`StateMr`]): the [`SENSED`] coordinates, what an IMU, a motion
//!   capture system and joint encoders give: the base position, its ZYX Euler angles, the joint
//!   positions `q_1 .. q_8` (in the URDF's order of the actuated joints), the base's inertial
//!   velocity, its body rates `omega` (what a gyroscope measures) and the joint rates
//!   `qd_1 .. qd_8`; every one from the main stream, in that order. A measured state is built
//!   back from them ([`state_from`]: the attitude quaternion from the Euler angles); the rotors'
//!   thrusts (the motor lag's states) are not measured (no controller reads them) and are 0 in it.
//!   Without a sensor model the controller reads the true state itself (no round trip).
//! - **Actuators** ([`Channels`](crate::realism::Channels) of [`InputMr`](aeroarm_core::multirotor::InputMr)): the 16 inputs `[T_1 .. T_8, tau_1 .. tau_8]`
//!   as they are (`[actuators] time_constant` / `rate_limit` by input name, `T_<i>` or
//!   `tau_<joint>`). A rotor's own `time_constant` is part of the plant (its thrust state); an
//!   `[actuators]` lag acts on the command before it.
//! - **Disturbances** ([`PointLoads`] of [`LoadsMr`]): the wind and the gust act on the base link
//!   at its origin, the push on the end-effector point, inertial, axes x, y, z from the main
//!   stream in that order.

use crate::realism::{Actuators, Disturbances, Draw, PointLoads, RealismFamily, Sensed, Sensors};
use aeroarm_core::family::Multirotor;
use aeroarm_core::multirotor::{
    body_rates, euler, idx, position, state_from, velocity, LoadsMr, StateMr, INPUTS, MAX_JOINTS,
};

/// The number of sensed coordinates: 3 positions, 3 angles, the joints, 3 velocities, 3 body
/// rates, the joint rates.
pub const SENSED: usize = 12 + 2 * MAX_JOINTS;

impl Sensed<SENSED> for StateMr {
    const NAMES: &'static [&'static str] = &[
        "x", "y", "z", "roll", "pitch", "yaw", "q_1", "q_2", "q_3", "q_4", "q_5", "q_6", "q_7", "q_8", "x_dot",
        "y_dot", "z_dot", "omega_x", "omega_y", "omega_z", "qd_1", "qd_2", "qd_3", "qd_4", "qd_5", "qd_6", "qd_7",
        "qd_8",
    ];
    const DRAWS: [Draw; SENSED] = Draw::in_order();
    #[inline]
    fn coords(&self) -> [f64; SENSED] {
        let (p, e, v, w) = (position(self), euler(self), velocity(self), body_rates(self));
        let mut c = [0.0; SENSED];
        for i in 0..3 {
            c[i] = p[i];
            c[3 + i] = e[i];
            c[6 + MAX_JOINTS + i] = v[i];
            c[9 + MAX_JOINTS + i] = w[i];
        }
        for j in 0..MAX_JOINTS {
            c[6 + j] = self[idx::JOINTS + j];
            c[12 + MAX_JOINTS + j] = self[idx::JOINT_RATES + j];
        }
        c
    }
    #[inline]
    fn from_coords(c: &[f64; SENSED]) -> Self {
        let three = |o: usize| [c[o], c[o + 1], c[o + 2]];
        let (q, qd) = (&c[6..6 + MAX_JOINTS], &c[12 + MAX_JOINTS..]);
        state_from(three(0), three(3), q, three(6 + MAX_JOINTS), three(9 + MAX_JOINTS), qd)
    }
}

impl PointLoads<3> for LoadsMr {
    const GUST_DRAWS: [Draw; 3] = Draw::in_order();
    #[inline]
    fn from_points(base: [f64; 3], effector: [f64; 3]) -> Self {
        LoadsMr { base, effector }
    }
}

/// The multirotor's realism models: the generic ones at its dimensions.
impl RealismFamily for Multirotor {
    type Sensors = Sensors<StateMr, SENSED>;
    type Actuators = Actuators<INPUTS>;
    type Disturbances = Disturbances<LoadsMr, 3>;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coordinates round-trip through a state away from gimbal lock.
    #[test]
    fn the_sensed_coordinates_round_trip() {
        let c: [f64; SENSED] = core::array::from_fn(|i| 0.04 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 });
        let back = StateMr::from_coords(&c).coords();
        for i in 0..SENSED {
            assert!((back[i] - c[i]).abs() < 1e-12, "{}: {} vs {}", StateMr::NAMES[i], back[i], c[i]);
        }
    }
}
