//! The 3-D family's facts for the one realism layer ([`crate::realism`]): how its state is
//! sensed (the 18 file coordinates: positions, ZYX Euler angles, joints and their rates), its
//! seven actuator channels and its 3-vector point loads. The models themselves (sensors,
//! actuator dynamics, wind, gusts, pushes, the force sensor) are the generic ones.
//!
//! ## Random numbers: the plane inside
//! A converted planar scenario (`aeroarm convert --to-3d`) must see the very noise the planar
//! run sees, so the 3-D draw plans draw their normals in the planar order from the main stream
//! and everything out of the plane from the second stream ([`crate::realism::SECOND_STREAM`]):
//! - sensors ([`Sensed::DRAWS`] of [`State3`]): the main stream serves the ten in-plane
//!   coordinates in the planar state order `x, z, pitch, d_m, d_e, x_dot, z_dot, pitch_dot,
//!   d_m_dot, d_e_dot` (planar `x, y, theta, d_m, d_e` and rates), each drawing only when its
//!   noise is non-zero, as in the plane; the eight out-of-plane coordinates `y, roll, yaw, d_l`
//!   and rates draw, in that order, from the second stream. The planar theta is -pitch, so the
//!   pitch channels *subtract* their draw (`pitch_meas = pitch + bias - sigma n`): n is a
//!   standard normal, symmetric, so the statistics are the same, and a converted scenario (its
//!   pitch bias the planar theta bias negated) measures exactly `-theta_meas`.
//! - the Dryden gust ([`PointLoads::GUST_DRAWS`] of [`Loads3`]) draws its x and z axes from the
//!   main stream in that order (the planar x, y), its y axis from the second stream.
//!
//! So adding out-of-plane noise to a scenario never changes the in-plane noise, and with none
//! the out-of-plane measurements are exact (0 in the plane).
//!
//! Measurement goes through the file coordinates: the true state's `(q, q_dot)` ([`q_of`]),
//! plus bias and noise, back into a state ([`state_from_q`]: quaternion, body rates). Without a
//! sensor model the controller reads the true state itself (no round trip).

use crate::realism::{Actuators, Channels, Disturbances, Draw, PointLoads, RealismFamily, Sensed, Sensors, Stream};
use aeroarm_core::family::Spatial;
use aeroarm_core::spatial::{q_of, state_from_q, Coords3, Input3, Loads3, State3};

/// The in-plane coordinates in the planar state order `[x, y, theta, d_m, d_e, rates]`: their
/// index in the file coordinates `[q, q_dot]` and the sign of the planar coordinate (theta =
/// -pitch).
pub const IN_PLANE: [(usize, f64); 10] =
    [(0, 1.0), (2, 1.0), (4, -1.0), (6, 1.0), (8, 1.0), (9, 1.0), (11, 1.0), (13, -1.0), (15, 1.0), (17, 1.0)];

/// The out-of-plane coordinates `y, roll, yaw, d_l` and their rates, in `[q, q_dot]` order.
pub const OUT_OF_PLANE: [usize; 8] = [1, 3, 5, 7, 10, 12, 14, 16];

const fn sensor_draws() -> [Draw; 18] {
    let mut out = [Draw { index: 0, sign: 1.0, stream: Stream::Main }; 18];
    let mut k = 0;
    while k < 10 {
        out[k] = Draw { index: IN_PLANE[k].0, sign: IN_PLANE[k].1, stream: Stream::Main };
        k += 1;
    }
    while k < 18 {
        out[k] = Draw { index: OUT_OF_PLANE[k - 10], sign: 1.0, stream: Stream::Second };
        k += 1;
    }
    out
}

/// The 3-D state is sensed in its file coordinates `[q, q_dot]` (module docs).
impl Sensed<18> for State3 {
    const NAMES: &'static [&'static str] = &[
        "x",
        "y",
        "z",
        "roll",
        "pitch",
        "yaw",
        "d_m",
        "d_l",
        "d_e",
        "x_dot",
        "y_dot",
        "z_dot",
        "roll_dot",
        "pitch_dot",
        "yaw_dot",
        "d_m_dot",
        "d_l_dot",
        "d_e_dot",
    ];
    const DRAWS: [Draw; 18] = sensor_draws();
    #[inline]
    fn coords(&self) -> [f64; 18] {
        let (q, q_dot) = q_of(self);
        core::array::from_fn(|i| if i < 9 { q[i] } else { q_dot[i - 9] })
    }
    #[inline]
    fn from_coords(m: &[f64; 18]) -> Self {
        state_from_q(&Coords3::from_row_slice(&m[..9]), &Coords3::from_row_slice(&m[9..]))
    }
}

/// The seven inputs `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`.
impl Channels<7> for Input3 {
    #[inline]
    fn channels(&self) -> [f64; 7] {
        self.to_array()
    }
    #[inline]
    fn from_channels(c: [f64; 7]) -> Self {
        Input3::from_array(c)
    }
}

/// The 3-vector loads; the gust axes x, z from the main stream, y from the second.
impl PointLoads<3> for Loads3 {
    const GUST_DRAWS: [Draw; 3] = [
        Draw { index: 0, sign: 1.0, stream: Stream::Main },
        Draw { index: 2, sign: 1.0, stream: Stream::Main },
        Draw { index: 1, sign: 1.0, stream: Stream::Second },
    ];
    #[inline]
    fn from_points(uav: [f64; 3], effector: [f64; 3]) -> Self {
        Loads3 { uav, effector }
    }
}

/// The 3-D family's realism models.
impl RealismFamily for Spatial {
    type Sensors = Sensors<State3, 18>;
    type Actuators = Actuators<7>;
    type Disturbances = Disturbances<Loads3, 3>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::realism::Gust;
    use aeroarm_core::planar::plant::Loads;
    use aeroarm_core::spatial::{from_planar, to_planar};

    /// The planar sensors and the 3-D ones with the converted configuration measure the same
    /// in-plane state, draw for draw, and nothing out of the plane; out-of-plane noise leaves
    /// the in-plane readings unchanged.
    #[test]
    fn sensors_draw_the_planar_noise_in_the_plane() {
        let mut noise = [0.0; 10];
        let mut bias = [0.0; 10];
        for i in 0..10 {
            noise[i] = 0.01 * (i + 1) as f64;
            bias[i] = 0.001 * (i as f64 - 4.0);
        }
        let (mut n3, mut b3) = ([0.0; 18], [0.0; 18]);
        for (k, (i, sign)) in IN_PLANE.iter().enumerate() {
            n3[*i] = noise[k];
            b3[*i] = sign * bias[k];
        }
        let mut planar = Sensors::<aeroarm_core::planar::State, 10>::new(noise, bias, 2, 11);
        let mut spatial = Sensors::<State3, 18>::new(n3, b3, 2, 11);
        let mut with_out = n3;
        for i in OUT_OF_PLANE {
            with_out[i] = 0.05;
        }
        // in the file coordinates the out-of-plane draws leave the in-plane ones alone (the body
        // rates of the measured state mix in the measured roll, as they must)
        let (mut alone, mut with) =
            (Sensors::<State3, 18>::new(n3, b3, 0, 11), Sensors::<State3, 18>::new(with_out, b3, 0, 11));
        for k in 0..20 {
            let s = aeroarm_core::planar::State::from_fn(|i, _| 0.1 * (i as f64 + 1.0) * (k as f64 * 0.3).sin());
            let m = planar.measure(&s);
            let m3 = spatial.measure(&from_planar(&s));
            let back = to_planar(&m3);
            for i in 0..10 {
                assert!((back[i] - m[i]).abs() < 1e-14, "sample {k}, state {i}: {} vs {}", back[i], m[i]);
            }
            let (q, qd) = q_of(&m3);
            for i in [1, 3, 5, 7] {
                assert_eq!(q[i], 0.0, "out-of-plane q[{i}]");
                assert_eq!(qd[i], 0.0, "out-of-plane q_dot[{i}]");
            }
            let c0 = from_planar(&s).coords();
            let (a, b) = (alone.perturb(&c0), with.perturb(&c0));
            for (i, _) in IN_PLANE {
                assert_eq!(a[i], b[i], "out-of-plane noise changed {}", State3::NAMES[i]);
            }
            assert!(OUT_OF_PLANE.iter().all(|&i| b[i] != a[i]), "the out-of-plane coordinates are noisy");
        }
    }

    #[test]
    fn dryden_gust_draws_the_planar_axes_first() {
        let g = Gust::Dryden { intensity: [0.3, 0.2], correlation_time: 0.4 };
        let g3 = Gust::Dryden { intensity: [0.3, 0.7, 0.2], correlation_time: 0.4 };
        let mut planar = Disturbances::<Loads, 2>::new([0.1, -0.2], g, None, 5);
        let mut spatial = Disturbances::<Loads3, 3>::new([0.1, 0.5, -0.2], g3, None, 5);
        let mut y_seen = 0.0f64;
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let (p, s) = (planar.sample(t), spatial.sample(t));
            assert_eq!([s.uav[0], s.uav[2]], p.uav, "t = {t}");
            y_seen = y_seen.max((s.uav[1] - 0.5).abs());
        }
        assert!(y_seen > 0.0, "the y axis has its own gust");
    }

    /// The coordinates' round trip is exact where the Euler angles are (away from gimbal lock).
    #[test]
    fn the_file_coordinates_round_trip() {
        let c: [f64; 18] = core::array::from_fn(|i| 0.05 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 });
        let back = State3::from_coords(&c).coords();
        for i in 0..18 {
            assert!((back[i] - c[i]).abs() < 1e-12, "{}: {} vs {}", State3::NAMES[i], back[i], c[i]);
        }
    }
}
