//! The realism models of [`crate::realism`] for the 3-D vehicle: sensors on the 18 file
//! coordinates (positions, ZYX Euler angles, joints and their rates), actuator dynamics on the
//! seven inputs, wind, gusts and pushes as inertial 3-vectors. The force sensor is the planar
//! one ([`crate::realism::ForceSensor`]: it reads the scalar f_c either way).
//!
//! ## Random numbers: the plane inside
//! A converted planar scenario (`aeroarm convert --to-3d`) must see the very noise the planar
//! run sees, so the 3-D models draw their normals in the planar order from a stream seeded as
//! the planar one, and draw everything out of the plane from a second stream of its own:
//! - [`Sensors3`]: the main stream (`seed`) serves the ten in-plane coordinates in the planar
//!   state order `x, z, pitch, d_m, d_e, x_dot, z_dot, pitch_dot, d_m_dot, d_e_dot` (planar
//!   `x, y, theta, d_m, d_e` and rates), each drawing only when its noise is non-zero, as in the
//!   plane; the eight out-of-plane coordinates `y, roll, yaw, d_l` and rates draw, in that order,
//!   from the stream `seed ^ OUT_OF_PLANE_STREAM`. The planar theta is -pitch, so the pitch
//!   channels *subtract* their draw (`pitch_meas = pitch + bias - sigma n`): n is a standard
//!   normal, symmetric, so the statistics are the same, and a converted scenario (its pitch bias
//!   the planar theta bias negated) measures exactly `-theta_meas`.
//! - [`Disturbances3`]: the Dryden gust draws its x and z axes from the main stream in that
//!   order (the planar x, y), its y axis from the second stream.
//!
//! So adding out-of-plane noise to a scenario never changes the in-plane noise, and with none
//! the out-of-plane measurements are exact (0 in the plane).
//!
//! Measurement goes through the file coordinates: the true state's `(q, q_dot)` ([`q_of`]),
//! plus bias and noise, back into a state ([`state_from_q`]: quaternion, body rates). Without a
//! sensor model the controller reads the true state itself (no round trip).

use crate::realism::{ActuatorModel, LoadModel, Noise, StateSensor};
use aeroarm_core::spatial::{q_of, state_from_q, Coords3, Input3, Loads3, State3};
use std::collections::VecDeque;

/// Names of the measured coordinates, in `[q, q_dot]` order (`sensors.noise.<name>`).
pub const STATE_NAMES3: [&str; 18] = [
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

/// The in-plane coordinates in the planar state order `[x, y, theta, d_m, d_e, rates]`: their
/// index in [`STATE_NAMES3`] and the sign of the planar coordinate (theta = -pitch).
pub const IN_PLANE: [(usize, f64); 10] =
    [(0, 1.0), (2, 1.0), (4, -1.0), (6, 1.0), (8, 1.0), (9, 1.0), (11, 1.0), (13, -1.0), (15, 1.0), (17, 1.0)];

/// The out-of-plane coordinates `y, roll, yaw, d_l` and their rates, in [`STATE_NAMES3`] order.
pub const OUT_OF_PLANE: [usize; 8] = [1, 3, 5, 7, 10, 12, 14, 16];

/// The second stream's seed is `seed ^ OUT_OF_PLANE_STREAM` (sensors and gusts).
pub const OUT_OF_PLANE_STREAM: u64 = 0x07f0_91a4_e3d5_b2c1;

/// Sensors on the 3-D state: each measured coordinate is `q_i + bias_i + s_i sigma_i n` (the
/// sign `s_i` is -1 on pitch and pitch_dot, +1 elsewhere; see the module docs), delivered
/// `delay` control periods late; until `delay` samples exist the first one is repeated.
#[derive(Clone, Debug)]
pub struct Sensors3 {
    /// Standard deviation per coordinate [unit of the coordinate].
    pub noise: [f64; 18],
    /// Constant bias per coordinate [unit of the coordinate].
    pub bias: [f64; 18],
    /// Delay in control periods.
    pub delay: usize,
    rng: Noise,
    rng_out: Noise,
    line: VecDeque<State3>,
}

impl Sensors3 {
    /// Sensors with the given noise, bias (in [`STATE_NAMES3`] order), delay (control periods)
    /// and seed.
    pub fn new(noise: [f64; 18], bias: [f64; 18], delay: usize, seed: u64) -> Self {
        Self {
            noise,
            bias,
            delay,
            rng: Noise::new(seed),
            rng_out: Noise::new(seed ^ OUT_OF_PLANE_STREAM),
            line: VecDeque::with_capacity(delay + 1),
        }
    }

    /// Whether the sensors change anything.
    pub fn is_ideal(&self) -> bool {
        self.delay == 0 && self.noise.iter().chain(&self.bias).all(|v| *v == 0.0)
    }

    /// The measured coordinates `[q, q_dot]` of the true ones (bias and noise, no delay).
    pub fn perturb(&mut self, q: &Coords3, q_dot: &Coords3) -> [f64; 18] {
        let mut m = [0.0; 18];
        for i in 0..9 {
            m[i] = q[i];
            m[9 + i] = q_dot[i];
        }
        for (mi, b) in m.iter_mut().zip(&self.bias) {
            *mi += b;
        }
        for (i, sign) in IN_PLANE {
            if self.noise[i] != 0.0 {
                m[i] += sign * self.noise[i] * self.rng.normal();
            }
        }
        for i in OUT_OF_PLANE {
            if self.noise[i] != 0.0 {
                m[i] += self.noise[i] * self.rng_out.normal();
            }
        }
        m
    }

    /// The state the controller sees at this sample, for the true state `x`.
    pub fn measure(&mut self, x: &State3) -> State3 {
        let (q, qd) = q_of(x);
        let m = self.perturb(&q, &qd);
        let s = state_from_q(&Coords3::from_row_slice(&m[..9]), &Coords3::from_row_slice(&m[9..]));
        if self.delay == 0 {
            return s;
        }
        self.line.push_back(s);
        if self.line.len() > self.delay + 1 {
            self.line.pop_front();
        }
        self.line[0]
    }
}

/// Actuator dynamics per input `[T, F_x, F_y, tau_z, f_m, f_l, f_e]`: the planar first-order
/// lag (`tau y' = u_cmd - y`, exact over a step h: `y += (1 - e^{-h/tau})(u - y)`) and rate limit
/// `|y'| <= rate`, per input. tau = 0 is no lag, rate = inf no limit; the actuator starts at the
/// first command.
#[derive(Clone, Debug)]
pub struct Actuators3 {
    /// Time constants tau \[s\].
    pub time_constant: [f64; 7],
    /// Rate limits [N/s, N m/s].
    pub rate_limit: [f64; 7],
    state: Option<[f64; 7]>,
}

impl Actuators3 {
    /// Actuators with these time constants and rate limits.
    pub fn new(time_constant: [f64; 7], rate_limit: [f64; 7]) -> Self {
        Self { time_constant, rate_limit, state: None }
    }
    /// Whether the actuators are ideal (output = command).
    pub fn is_ideal(&self) -> bool {
        self.time_constant.iter().all(|t| *t == 0.0) && self.rate_limit.iter().all(|r| r.is_infinite())
    }
    /// Advance by one step `h` \[s\] towards the command; returns the applied input.
    pub fn step(&mut self, cmd: &Input3, h: f64) -> Input3 {
        let u = cmd.to_array();
        let y = self.state.get_or_insert(u);
        for i in 0..7 {
            let tau = self.time_constant[i];
            let target = if tau > 0.0 { y[i] + (1.0 - (-h / tau).exp()) * (u[i] - y[i]) } else { u[i] };
            let max = self.rate_limit[i] * h;
            y[i] += (target - y[i]).clamp(-max, max);
        }
        Input3::from_array(*y)
    }
    /// The applied input now (the command before the first step).
    pub fn output(&self, cmd: &Input3) -> Input3 {
        self.state.map(Input3::from_array).unwrap_or(*cmd)
    }
}

/// A gust on the UAV, per inertial axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gust3 {
    /// No gust.
    None,
    /// Dryden-like turbulence: per axis a first-order Gauss-Markov force (the planar model).
    Dryden {
        /// Standard deviation per axis \[N\].
        intensity: [f64; 3],
        /// Correlation time \[s\].
        correlation_time: f64,
    },
    /// A 1-cosine gust `F = A/2 (1 - cos(2 pi (t - start)/length))` on [start, start + length].
    OneMinusCosine {
        /// Peak force per axis \[N\].
        amplitude: [f64; 3],
        /// Start \[s\].
        start: f64,
        /// Length \[s\].
        length: f64,
    },
}

/// A force pulse on the end effector: `force` from `start` for `length` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pulse3 {
    /// Force \[N\], inertial frame.
    pub force: [f64; 3],
    /// Start \[s\].
    pub start: f64,
    /// Length \[s\].
    pub length: f64,
}

/// Wind, gusts and pushes in 3-D.
#[derive(Clone, Debug)]
pub struct Disturbances3 {
    /// Constant wind force on the UAV \[N\].
    pub wind: [f64; 3],
    /// Gust model.
    pub gust: Gust3,
    /// Push on the end effector.
    pub pulse: Option<Pulse3>,
    rng: Noise,
    rng_out: Noise,
    gust_state: [f64; 3],
    last_t: Option<f64>,
}

/// The gust axes in draw order with their stream: x and z on the main one (the planar x, y), y
/// on the out-of-plane one.
const GUST_AXES: [(usize, bool); 3] = [(0, false), (2, false), (1, true)];

impl Disturbances3 {
    /// Disturbances with their seed.
    pub fn new(wind: [f64; 3], gust: Gust3, pulse: Option<Pulse3>, seed: u64) -> Self {
        Self {
            wind,
            gust,
            pulse,
            rng: Noise::new(seed),
            rng_out: Noise::new(seed ^ OUT_OF_PLANE_STREAM),
            gust_state: [0.0; 3],
            last_t: None,
        }
    }
    /// Whether there is no disturbance at all.
    pub fn is_none(&self) -> bool {
        self.wind == [0.0; 3] && self.gust == Gust3::None && self.pulse.is_none()
    }
    /// Sample the forces at time t (once per control sample, in time order).
    pub fn sample(&mut self, t: f64) -> Loads3 {
        let mut uav = self.wind;
        match self.gust {
            Gust3::None => {}
            Gust3::Dryden { intensity, correlation_time } => {
                let decay = self.last_t.map(|t0| {
                    let a = (-(t - t0) / correlation_time).exp();
                    (a, (1.0 - a * a).sqrt())
                });
                for (i, out) in GUST_AXES {
                    let n = if out { self.rng_out.normal() } else { self.rng.normal() };
                    let s = intensity[i];
                    let g = &mut self.gust_state[i];
                    *g = match decay {
                        // stationary start: draw from the stationary distribution
                        None => s * n,
                        Some((a, b)) => a * *g + s * b * n,
                    };
                }
                for (u, g) in uav.iter_mut().zip(self.gust_state) {
                    *u += g;
                }
            }
            Gust3::OneMinusCosine { amplitude, start, length } => {
                if t >= start && t <= start + length {
                    let w = 0.5 * (1.0 - (std::f64::consts::TAU * (t - start) / length).cos());
                    for (u, a) in uav.iter_mut().zip(amplitude) {
                        *u += a * w;
                    }
                }
            }
        }
        self.last_t = Some(t);
        let effector = match self.pulse {
            Some(p) if t >= p.start && t < p.start + p.length => p.force,
            _ => [0.0; 3],
        };
        Loads3 { uav, effector }
    }
}

impl StateSensor<State3> for Sensors3 {
    #[inline]
    fn read(&mut self, x: &State3) -> State3 {
        self.measure(x)
    }
}

impl ActuatorModel<Input3> for Actuators3 {
    #[inline]
    fn applied(&self, cmd: &Input3) -> Input3 {
        self.output(cmd)
    }
    #[inline]
    fn advance(&mut self, cmd: &Input3, h: f64) -> Input3 {
        self.step(cmd, h)
    }
}

impl LoadModel<Loads3> for Disturbances3 {
    #[inline]
    fn loads_at(&mut self, t: f64) -> Loads3 {
        self.sample(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::realism::{Disturbances, Gust, Sensors};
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
        let mut planar = Sensors::new(noise, bias, 2, 11);
        let mut spatial = Sensors3::new(n3, b3, 2, 11);
        let mut with_out = n3;
        for i in OUT_OF_PLANE {
            with_out[i] = 0.05;
        }
        // in the file coordinates the out-of-plane draws leave the in-plane ones alone (the body
        // rates of the measured state mix in the measured roll, as they must)
        let (mut alone, mut with) = (Sensors3::new(n3, b3, 0, 11), Sensors3::new(with_out, b3, 0, 11));
        for k in 0..20 {
            let s = aeroarm_core::State::from_fn(|i, _| 0.1 * (i as f64 + 1.0) * (k as f64 * 0.3).sin());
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
            let (q0, qd0) = q_of(&from_planar(&s));
            let (a, b) = (alone.perturb(&q0, &qd0), with.perturb(&q0, &qd0));
            for (i, _) in IN_PLANE {
                assert_eq!(a[i], b[i], "out-of-plane noise changed {}", STATE_NAMES3[i]);
            }
            assert!(OUT_OF_PLANE.iter().all(|&i| b[i] != a[i]), "the out-of-plane coordinates are noisy");
        }
    }

    #[test]
    fn dryden_gust_draws_the_planar_axes_first() {
        let g = Gust::Dryden { intensity: [0.3, 0.2], correlation_time: 0.4 };
        let g3 = Gust3::Dryden { intensity: [0.3, 0.7, 0.2], correlation_time: 0.4 };
        let mut planar = Disturbances::new([0.1, -0.2], g, None, 5);
        let mut spatial = Disturbances3::new([0.1, 0.5, -0.2], g3, None, 5);
        let mut y_seen = 0.0f64;
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let (p, s) = (planar.sample(t), spatial.sample(t));
            assert_eq!([s.uav[0], s.uav[2]], p.uav, "t = {t}");
            y_seen = y_seen.max((s.uav[1] - 0.5).abs());
        }
        assert!(y_seen > 0.0, "the y axis has its own gust");
    }

    #[test]
    fn lag_and_rate_limit_act_per_input() {
        let h = 1e-3;
        let mut a = Actuators3::new(
            [0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.0],
            [f64::INFINITY, 5.0, f64::INFINITY, 1.0, 1.0, 1.0, 1.0],
        );
        a.step(&Input3::default(), h);
        let cmd = Input3::from_array([2.0, 3.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        let y = a.step(&cmd, h);
        assert_eq!(y.thrust, 2.0);
        assert!((y.flap_x - 5.0 * h).abs() < 1e-15);
        assert!((y.flap_y - (1.0 - (-h / 0.02f64).exp())).abs() < 1e-15);
    }
}
