//! What real aerial manipulators meet and the paper's ideal experiment does not: noisy, biased,
//! delayed sensors; actuators with lag and rate limits; wind, gusts and pushes. Each is off by
//! default, configured in its scenario section, and seeded (same seed, same noise).
//!
//! These are simulation models, so they live here and not in the `no_std` core. They are sampled
//! by the runner: sensors and disturbances at every control sample (held between samples),
//! actuators at every integration step (an exact discretisation of the first-order lag).

use aeroarm_core::{Input, State};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64Mcg;
use std::collections::VecDeque;

/// Names of the measured states, in state order.
pub const STATE_NAMES: [&str; 10] =
    ["x", "y", "theta", "d_m", "d_e", "x_dot", "y_dot", "theta_dot", "d_m_dot", "d_e_dot"];

/// The force sensor's noise stream: its seed is `sensors.seed ^ FORCE_SENSOR_STREAM`, so that adding
/// it leaves the state noise unchanged (planar and 3-D scenarios alike).
pub const FORCE_SENSOR_STREAM: u64 = 0x5f0_5e75_0f0c_e5e7;

/// A sensor model of a family's state `S`: what the controller is told the state is at a
/// control sample ([`Sensors`], [`Sensors3`](crate::spatial::realism::Sensors3)).
pub trait StateSensor<S> {
    /// The reading of the true state `x` at this sample.
    fn read(&mut self, x: &S) -> S;
}

/// An actuator model of a family's inputs `U` ([`Actuators`], [`Actuators3`](crate::spatial::realism::Actuators3)).
pub trait ActuatorModel<U> {
    /// The applied input at a control sample for the command `cmd` (before any step).
    fn applied(&self, cmd: &U) -> U;
    /// Advance one integration step `h` \[s\] towards `cmd`; the applied input after it.
    fn advance(&mut self, cmd: &U, h: f64) -> U;
}

/// A disturbance model of a family's loads `L` ([`Disturbances`],
/// [`Disturbances3`](crate::spatial::realism::Disturbances3)).
pub trait LoadModel<L> {
    /// The loads held from the control sample at `t` \[s\].
    fn loads_at(&mut self, t: f64) -> L;
}

impl StateSensor<State> for Sensors {
    #[inline]
    fn read(&mut self, x: &State) -> State {
        self.measure(x)
    }
}

impl ActuatorModel<Input> for Actuators {
    #[inline]
    fn applied(&self, cmd: &Input) -> Input {
        self.output(cmd)
    }
    #[inline]
    fn advance(&mut self, cmd: &Input, h: f64) -> Input {
        self.step(cmd, h)
    }
}

impl LoadModel<aeroarm_core::plant::Loads> for Disturbances {
    #[inline]
    fn loads_at(&mut self, t: f64) -> aeroarm_core::plant::Loads {
        self.sample(t)
    }
}

/// A reproducible Gaussian source.
#[derive(Clone, Debug)]
pub struct Noise {
    rng: Pcg64Mcg,
}

impl Noise {
    /// A source seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self { rng: Pcg64Mcg::seed_from_u64(seed) }
    }
    /// One standard normal sample.
    #[inline]
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}

/// Sensors: each measured state is `x_i + bias_i + sigma_i n`, n standard normal, delivered
/// `delay` control periods late. Until `delay` samples exist the first measurement is repeated.
#[derive(Clone, Debug)]
pub struct Sensors {
    /// Standard deviation per state [unit of the state].
    pub noise: [f64; 10],
    /// Constant bias per state [unit of the state].
    pub bias: [f64; 10],
    /// Delay in control periods.
    pub delay: usize,
    rng: Noise,
    line: VecDeque<State>,
}

impl Sensors {
    /// Sensors with the given noise, bias, delay (control periods) and seed.
    pub fn new(noise: [f64; 10], bias: [f64; 10], delay: usize, seed: u64) -> Self {
        Self { noise, bias, delay, rng: Noise::new(seed), line: VecDeque::with_capacity(delay + 1) }
    }

    /// Whether the sensors change anything.
    pub fn is_ideal(&self) -> bool {
        self.delay == 0 && self.noise.iter().chain(&self.bias).all(|v| *v == 0.0)
    }

    /// The measurement the controller sees at this sample, for the true state `x`.
    pub fn measure(&mut self, x: &State) -> State {
        let mut m = *x;
        for i in 0..10 {
            m[i] += self.bias[i];
            if self.noise[i] != 0.0 {
                m[i] += self.noise[i] * self.rng.normal();
            }
        }
        if self.delay == 0 {
            return m;
        }
        self.line.push_back(m);
        if self.line.len() > self.delay + 1 {
            self.line.pop_front();
        }
        // the oldest entry is `delay` samples old once the line is full
        self.line[0]
    }
}

/// A force/torque sensor at the end effector, reading the contact force along the wall normal:
/// the true f_c through a first-order low-pass of bandwidth `f_b` (the sensor's mechanical and
/// anti-aliasing filter, `tau y' = f_c - y` with `tau = 1 / (2 pi f_b)`, discretised exactly over
/// the control period), plus a constant bias and Gaussian noise:
/// `reading = y + bias + sigma n`. `bandwidth = inf` is no filter. Sampled at every control
/// sample; the filter starts at the first true force (no start-up transient).
#[derive(Clone, Debug)]
pub struct ForceSensor {
    /// Noise standard deviation sigma \[N\].
    pub noise: f64,
    /// Bias \[N\].
    pub bias: f64,
    /// Bandwidth f_b \[Hz\] (infinite: unfiltered).
    pub bandwidth: f64,
    rng: Noise,
    filtered: Option<f64>,
}

impl ForceSensor {
    /// A sensor with noise sigma \[N\], bias \[N\], bandwidth \[Hz\] and seed.
    pub fn new(noise: f64, bias: f64, bandwidth: f64, seed: u64) -> Self {
        Self { noise, bias, bandwidth, rng: Noise::new(seed), filtered: None }
    }

    /// Whether the sensor reads the true force exactly.
    pub fn is_ideal(&self) -> bool {
        self.noise == 0.0 && self.bias == 0.0 && self.bandwidth.is_infinite()
    }

    /// The reading at this sample for the true contact force `f_c` \[N\], `dt` \[s\] after the
    /// previous sample (the control period).
    pub fn measure(&mut self, f_c: f64, dt: f64) -> f64 {
        let y = self.filtered.get_or_insert(f_c);
        if self.bandwidth.is_finite() {
            let a = 1.0 - (-core::f64::consts::TAU * self.bandwidth * dt).exp();
            *y += a * (f_c - *y);
        } else {
            *y = f_c;
        }
        let mut r = *y + self.bias;
        if self.noise != 0.0 {
            r += self.noise * self.rng.normal();
        }
        r
    }
}

/// Actuator dynamics per input [T, F, f_m, f_e]: a first-order lag with time constant tau
/// (`tau y' = u_cmd - y`, discretised exactly over a step h: `y += (1 - e^{-h/tau})(u - y)`),
/// then a rate limit |y'| <= rate. tau = 0 is no lag, rate = inf no limit. The actuator starts at
/// the first command (no start-up transient).
#[derive(Clone, Debug)]
pub struct Actuators {
    /// Time constants tau \[s\].
    pub time_constant: [f64; 4],
    /// Rate limits [N/s].
    pub rate_limit: [f64; 4],
    state: Option<[f64; 4]>,
    /// `(h, 1 - e^{-h/tau})` per input for the last step length h (the lag's gain depends on h
    /// and tau only: computed once, the same bits as at every step).
    gain: Option<(f64, [f64; 4])>,
}

impl Actuators {
    /// Actuators with these time constants and rate limits.
    pub fn new(time_constant: [f64; 4], rate_limit: [f64; 4]) -> Self {
        Self { time_constant, rate_limit, state: None, gain: None }
    }
    /// Whether the actuators are ideal (output = command).
    pub fn is_ideal(&self) -> bool {
        self.time_constant.iter().all(|t| *t == 0.0) && self.rate_limit.iter().all(|r| r.is_infinite())
    }
    /// Advance by one step `h` \[s\] towards the command; returns the applied input.
    #[inline]
    pub fn step(&mut self, cmd: &Input, h: f64) -> Input {
        let u = cmd.to_array();
        let y = self.state.get_or_insert(u);
        let gain = match self.gain {
            Some((hg, g)) if hg == h => g,
            _ => {
                let tc = self.time_constant;
                let g = core::array::from_fn(|i| if tc[i] > 0.0 { 1.0 - (-h / tc[i]).exp() } else { 0.0 });
                self.gain = Some((h, g));
                g
            }
        };
        for i in 0..4 {
            let tau = self.time_constant[i];
            let target = if tau > 0.0 { y[i] + gain[i] * (u[i] - y[i]) } else { u[i] };
            let max = self.rate_limit[i] * h;
            y[i] += (target - y[i]).clamp(-max, max);
        }
        Input::from_array(*y)
    }
    /// The applied input now (the command before the first step).
    pub fn output(&self, cmd: &Input) -> Input {
        self.state.map(Input::from_array).unwrap_or(*cmd)
    }
}

/// A gust on the UAV.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gust {
    /// No gust.
    None,
    /// Dryden-like turbulence: per axis a first-order Gauss-Markov force with standard deviation
    /// `intensity` \[N\] and correlation time `correlation_time` \[s\] (the force of Dryden's
    /// first-order longitudinal filter; sampled at the control rate, exact in distribution).
    Dryden {
        /// Standard deviation per axis \[N\].
        intensity: [f64; 2],
        /// Correlation time \[s\].
        correlation_time: f64,
    },
    /// A discrete 1-cosine gust: `F = A/2 (1 - cos(2 pi (t - start)/length))` for t in
    /// [start, start + length].
    OneMinusCosine {
        /// Peak force per axis \[N\].
        amplitude: [f64; 2],
        /// Start \[s\].
        start: f64,
        /// Length \[s\].
        length: f64,
    },
}

/// A force pulse on the end effector: `force` from `start` for `length` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pulse {
    /// Force \[N\], inertial frame.
    pub force: [f64; 2],
    /// Start \[s\].
    pub start: f64,
    /// Length \[s\].
    pub length: f64,
}

/// Wind, gusts and pushes.
#[derive(Clone, Debug)]
pub struct Disturbances {
    /// Constant wind force on the UAV \[N\].
    pub wind: [f64; 2],
    /// Gust model.
    pub gust: Gust,
    /// Push on the end effector.
    pub pulse: Option<Pulse>,
    rng: Noise,
    gust_state: [f64; 2],
    last_t: Option<f64>,
}

impl Disturbances {
    /// Disturbances with their seed.
    pub fn new(wind: [f64; 2], gust: Gust, pulse: Option<Pulse>, seed: u64) -> Self {
        Self { wind, gust, pulse, rng: Noise::new(seed), gust_state: [0.0; 2], last_t: None }
    }
    /// Whether there is no disturbance at all.
    pub fn is_none(&self) -> bool {
        self.wind == [0.0; 2] && self.gust == Gust::None && self.pulse.is_none()
    }
    /// Sample the forces at time t (called once per control sample, in time order).
    pub fn sample(&mut self, t: f64) -> aeroarm_core::plant::Loads {
        let mut uav = self.wind;
        match self.gust {
            Gust::None => {}
            Gust::Dryden { intensity, correlation_time } => {
                match self.last_t {
                    // stationary start: draw from the stationary distribution
                    None => {
                        for (g, s) in self.gust_state.iter_mut().zip(intensity) {
                            *g = s * self.rng.normal();
                        }
                    }
                    Some(t0) => {
                        let a = (-(t - t0) / correlation_time).exp();
                        let b = (1.0 - a * a).sqrt();
                        for (g, s) in self.gust_state.iter_mut().zip(intensity) {
                            *g = a * *g + s * b * self.rng.normal();
                        }
                    }
                }
                uav[0] += self.gust_state[0];
                uav[1] += self.gust_state[1];
            }
            Gust::OneMinusCosine { amplitude, start, length } => {
                if t >= start && t <= start + length {
                    let w = 0.5 * (1.0 - (std::f64::consts::TAU * (t - start) / length).cos());
                    uav[0] += amplitude[0] * w;
                    uav[1] += amplitude[1] * w;
                }
            }
        }
        self.last_t = Some(t);
        let effector = match self.pulse {
            Some(p) if t >= p.start && t < p.start + p.length => p.force,
            _ => [0.0; 2],
        };
        aeroarm_core::plant::Loads { uav, effector }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_noise_has_the_configured_statistics() {
        let mut noise = [0.0; 10];
        let mut bias = [0.0; 10];
        noise[2] = 0.01;
        bias[2] = 0.003;
        noise[5] = 0.2;
        let mut s = Sensors::new(noise, bias, 0, 7);
        let x = State::from_element(1.0);
        let n = 200_000;
        let (mut m2, mut s2, mut m5, mut s5) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let m = s.measure(&x);
            m2 += m[2] - 1.0;
            s2 += (m[2] - 1.0 - 0.003).powi(2);
            m5 += m[5] - 1.0;
            s5 += (m[5] - 1.0).powi(2);
            assert_eq!(m[0], 1.0, "unconfigured states are exact");
        }
        let (m2, s2, m5, s5) = (m2 / n as f64, (s2 / n as f64).sqrt(), m5 / n as f64, (s5 / n as f64).sqrt());
        // mean within 4 standard errors, std within 1%
        assert!((m2 - 0.003).abs() < 4.0 * 0.01 / (n as f64).sqrt(), "mean {m2}");
        assert!((s2 / 0.01 - 1.0).abs() < 0.01, "std {s2}");
        assert!(m5.abs() < 4.0 * 0.2 / (n as f64).sqrt(), "mean {m5}");
        assert!((s5 / 0.2 - 1.0).abs() < 0.01, "std {s5}");
        // same seed, same sequence
        let mut a = Sensors::new(noise, bias, 0, 7);
        let mut b = Sensors::new(noise, bias, 0, 7);
        assert_eq!(a.measure(&x), b.measure(&x));
    }

    #[test]
    fn sensor_delay_is_whole_control_periods() {
        let mut s = Sensors::new([0.0; 10], [0.0; 10], 3, 0);
        let seen: Vec<f64> = (0..8).map(|k| s.measure(&State::from_element(k as f64))[0]).collect();
        assert_eq!(seen, [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn lag_step_response_has_the_time_constant() {
        let tau = 0.02;
        let h = 1e-4;
        let mut a = Actuators::new([tau, 0.0, 0.0, 0.0], [f64::INFINITY; 4]);
        a.step(&Input::default(), h); // start at 0
        let cmd = Input { thrust: 10.0, ..Input::default() };
        let mut y = 0.0;
        let n = (tau / h).round() as usize;
        for _ in 0..n {
            y = a.step(&cmd, h).thrust;
        }
        // after one time constant: 1 - 1/e of the step (exact discretisation)
        assert!((y / 10.0 - (1.0 - (-1.0f64).exp())).abs() < 1e-12, "y(tau) = {y}");
        for _ in 0..4 * n {
            y = a.step(&cmd, h).thrust;
        }
        assert!((y / 10.0 - (1.0 - (-5.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn rate_limit_bounds_the_slope() {
        let h = 1e-3;
        let mut a = Actuators::new([0.0; 4], [f64::INFINITY, 5.0, f64::INFINITY, f64::INFINITY]);
        a.step(&Input::default(), h);
        let cmd = Input { flap: 3.0, thrust: 2.0, ..Input::default() };
        let y1 = a.step(&cmd, h);
        assert!((y1.flap - 5.0 * h).abs() < 1e-15 && y1.thrust == 2.0);
        let mut y = y1;
        for _ in 0..1000 {
            y = a.step(&cmd, h);
        }
        assert!((y.flap - 3.0).abs() < 1e-12, "reaches the command after 0.6 s: {}", y.flap);
    }

    #[test]
    fn dryden_gust_has_its_variance_and_correlation() {
        let (sigma, tc, dt) = (0.5, 0.3, 1e-3);
        let mut d =
            Disturbances::new([0.1, 0.0], Gust::Dryden { intensity: [sigma, 0.0], correlation_time: tc }, None, 3);
        let n = 400_000;
        let xs: Vec<f64> = (0..n).map(|k| d.sample(k as f64 * dt).uav[0] - 0.1).collect();
        let var = xs.iter().map(|x| x * x).sum::<f64>() / n as f64;
        let lag = (tc / dt) as usize;
        let cov = xs.windows(lag + 1).map(|w| w[0] * w[lag]).sum::<f64>() / (n - lag) as f64;
        assert!((var.sqrt() / sigma - 1.0).abs() < 0.05, "std {}", var.sqrt());
        // autocorrelation at one correlation time is 1/e
        assert!((cov / var - (-1.0f64).exp()).abs() < 0.05, "rho(tc) = {}", cov / var);
    }

    #[test]
    fn one_minus_cosine_gust_and_pulse_follow_their_definitions() {
        let g = Gust::OneMinusCosine { amplitude: [2.0, -1.0], start: 1.0, length: 0.5 };
        let p = Pulse { force: [0.0, 3.0], start: 2.0, length: 0.1 };
        let mut d = Disturbances::new([0.0; 2], g, Some(p), 0);
        assert_eq!(d.sample(0.9).uav, [0.0, 0.0]);
        let peak = d.sample(1.25);
        assert!((peak.uav[0] - 2.0).abs() < 1e-12 && (peak.uav[1] + 1.0).abs() < 1e-12);
        assert!((d.sample(1.125).uav[0] - 1.0).abs() < 1e-12);
        assert_eq!(d.sample(2.05).effector, [0.0, 3.0]);
        assert_eq!(d.sample(2.1).effector, [0.0, 0.0]);
    }
}
