//! What real aerial manipulators meet and the paper's ideal experiment does not: noisy, biased,
//! delayed sensors; actuators with lag and rate limits; wind, gusts and pushes. Each is off by
//! default, configured in its scenario section, and seeded (same seed, same noise).
//!
//! These are simulation models, so they live here and not in the `no_std` core. They are sampled
//! by the runner: sensors and disturbances at every control sample (held between samples),
//! actuators at every integration step (an exact discretisation of the first-order lag).
//!
//! ## One layer for every family
//! The models are written once over the family's dimensions (const generics): [`Sensors`] over
//! a state read through `N` measured coordinates ([`Sensed`]), [`Actuators`] over `M` input
//! channels ([`Channels`]), [`Disturbances`] over point loads with `D` force components
//! ([`PointLoads`]), [`Gust`] and [`Pulse`] over `D`. A family says, in one small impl each, how
//! its state maps to the measured coordinates and in which order the noise is drawn; the
//! family's [`RealismFamily`] names the instantiation (planar: `Sensors<State, 10>`,
//! `Actuators<4>`, `Disturbances<Loads, 2>`; 3-D: `Sensors<State3, 18>`, `Actuators<7>`,
//! `Disturbances<Loads3, 3>`, in [`crate::spatial::realism`]).
//!
//! ## Random numbers: two streams, a draw plan per family
//! Every seeded model has a main stream (`seed`) and a second one (`seed ^ SECOND_STREAM`); a
//! family's draw plan ([`Sensed::DRAWS`], [`PointLoads::GUST_DRAWS`]) says which coordinate
//! draws, in which order, from which stream, with which sign. The planar family draws
//! everything from the main stream in state order; the 3-D family draws its in-plane
//! coordinates from the main stream in the planar order and the out-of-plane ones from the
//! second (so a converted planar scenario sees the very noise the planar run sees; see
//! [`crate::spatial::realism`]).

use aeroarm_core::family::Family;
use aeroarm_core::planar::plant::Loads;
use aeroarm_core::planar::{Input, State};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64Mcg;
use std::collections::VecDeque;

/// The force sensor's noise stream: its seed is `sensors.seed ^ FORCE_SENSOR_STREAM`, so that adding
/// it leaves the state noise unchanged (planar and 3-D scenarios alike).
pub const FORCE_SENSOR_STREAM: u64 = 0x5f0_5e75_0f0c_e5e7;

/// The second stream of a seeded model: its seed is `seed ^ SECOND_STREAM` (the 3-D family's
/// out-of-plane draws; [`crate::spatial::realism`]).
pub const SECOND_STREAM: u64 = 0x07f0_91a4_e3d5_b2c1;

/// A sensor model of a family's state `S`: what the controller is told the state is at a
/// control sample ([`Sensors`]).
pub trait StateSensor<S> {
    /// The reading of the true state `x` at this sample.
    fn read(&mut self, x: &S) -> S;
}

/// An actuator model of a family's inputs `U` ([`Actuators`]).
pub trait ActuatorModel<U> {
    /// The applied input at a control sample for the command `cmd` (before any step).
    fn applied(&self, cmd: &U) -> U;
    /// Advance one integration step `h` \[s\] towards `cmd`; the applied input after it.
    fn advance(&mut self, cmd: &U, h: f64) -> U;
}

/// A disturbance model of a family's loads `L` ([`Disturbances`]).
pub trait LoadModel<L> {
    /// The loads held from the control sample at `t` \[s\].
    fn loads_at(&mut self, t: f64) -> L;
}

/// The realism models' types of a family: the one layer's instantiation at its dimensions.
pub trait RealismFamily: Family {
    /// Sensors on the state.
    type Sensors: StateSensor<Self::State> + Clone + core::fmt::Debug + Send + Sync;
    /// Actuator dynamics.
    type Actuators: ActuatorModel<Self::Input> + Clone + core::fmt::Debug + Send + Sync;
    /// Wind, gusts, pushes.
    type Disturbances: LoadModel<Self::Loads> + Clone + core::fmt::Debug + Send + Sync;
}

/// The realism models of a run as configured, each `None` where ideal (their run state, once
/// seeded, lives in the runner's `SimData`), for any family.
pub struct Realism<F: RealismFamily> {
    /// Sensors on the state.
    pub sensors: Option<F::Sensors>,
    /// The end effector's force sensor (`None`: ideal, reads the true f_c).
    pub force_sensor: Option<ForceSensor>,
    /// Actuator dynamics.
    pub actuators: Option<F::Actuators>,
    /// Wind, gusts, pushes.
    pub disturbances: Option<F::Disturbances>,
}

impl<F: RealismFamily> Clone for Realism<F> {
    fn clone(&self) -> Self {
        Self {
            sensors: self.sensors.clone(),
            force_sensor: self.force_sensor.clone(),
            actuators: self.actuators.clone(),
            disturbances: self.disturbances.clone(),
        }
    }
}

impl<F: RealismFamily> Default for Realism<F> {
    fn default() -> Self {
        Self { sensors: None, force_sensor: None, actuators: None, disturbances: None }
    }
}

impl<F: RealismFamily> core::fmt::Debug for Realism<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Realism")
            .field("sensors", &self.sensors)
            .field("force_sensor", &self.force_sensor)
            .field("actuators", &self.actuators)
            .field("disturbances", &self.disturbances)
            .finish()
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

/// Which of a model's two streams a draw takes (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// The main stream, seeded with `seed`.
    Main,
    /// The second stream, seeded with `seed ^ SECOND_STREAM`.
    Second,
}

/// One noise draw of a family's plan: the coordinate it perturbs, the sign the draw enters
/// with (a standard normal is symmetric, so the statistics do not depend on it), the stream.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draw {
    /// Index of the coordinate.
    pub index: usize,
    /// +1 or -1.
    pub sign: f64,
    /// The stream it draws from.
    pub stream: Stream,
}

impl Draw {
    /// Every coordinate in order from the main stream with sign +1 (the planar plan).
    pub const fn in_order<const N: usize>() -> [Draw; N] {
        let mut out = [Draw { index: 0, sign: 1.0, stream: Stream::Main }; N];
        let mut i = 0;
        while i < N {
            out[i].index = i;
            i += 1;
        }
        out
    }
}

/// The two streams of a seeded model.
#[derive(Clone, Debug)]
struct Streams {
    main: Noise,
    second: Noise,
}

impl Streams {
    fn new(seed: u64) -> Self {
        Self { main: Noise::new(seed), second: Noise::new(seed ^ SECOND_STREAM) }
    }
    #[inline]
    fn normal(&mut self, stream: Stream) -> f64 {
        match stream {
            Stream::Main => self.main.normal(),
            Stream::Second => self.second.normal(),
        }
    }
}

/// A family's state as its sensors read it: `N` measured coordinates (the names a scenario's
/// `[sensors]` tables use), the order their noise is drawn in, and the round trip.
pub trait Sensed<const N: usize>: Copy {
    /// Names of the measured coordinates, in order (`sensors.noise.<name>`; `N` of them).
    const NAMES: &'static [&'static str];
    /// The draw plan: every coordinate once, in draw order.
    const DRAWS: [Draw; N];
    /// The measured coordinates of a state.
    fn coords(&self) -> [f64; N];
    /// The state of measured coordinates.
    fn from_coords(c: &[f64; N]) -> Self;
}

/// Sensors: each measured coordinate is `c_i + bias_i + s_i sigma_i n` (n standard normal, `s_i`
/// the sign of the family's draw plan, [`Sensed::DRAWS`]), delivered `delay` control periods
/// late. Until `delay` samples exist the first measurement is repeated. Written once for every
/// family: `S` is its state, read through `N` coordinates.
#[derive(Clone, Debug)]
pub struct Sensors<S, const N: usize> {
    /// Standard deviation per coordinate [unit of the coordinate].
    pub noise: [f64; N],
    /// Constant bias per coordinate [unit of the coordinate].
    pub bias: [f64; N],
    /// Delay in control periods.
    pub delay: usize,
    rng: Streams,
    line: VecDeque<S>,
}

impl<S: Sensed<N>, const N: usize> Sensors<S, N> {
    /// Sensors with the given noise, bias (in [`Sensed::NAMES`] order), delay (control periods)
    /// and seed.
    pub fn new(noise: [f64; N], bias: [f64; N], delay: usize, seed: u64) -> Self {
        Self { noise, bias, delay, rng: Streams::new(seed), line: VecDeque::with_capacity(delay + 1) }
    }

    /// Whether the sensors change anything.
    pub fn is_ideal(&self) -> bool {
        self.delay == 0 && self.noise.iter().chain(&self.bias).all(|v| *v == 0.0)
    }

    /// The measured coordinates of the true ones `c` (bias and noise, no delay); a coordinate
    /// without noise draws nothing.
    #[inline]
    pub fn perturb(&mut self, c: &[f64; N]) -> [f64; N] {
        let mut m = *c;
        for (mi, b) in m.iter_mut().zip(&self.bias) {
            *mi += b;
        }
        for d in S::DRAWS {
            if self.noise[d.index] != 0.0 {
                m[d.index] += d.sign * self.noise[d.index] * self.rng.normal(d.stream);
            }
        }
        m
    }

    /// The measurement the controller sees at this sample, for the true state `x`.
    pub fn measure(&mut self, x: &S) -> S {
        let m = S::from_coords(&self.perturb(&x.coords()));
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

impl<S: Sensed<N>, const N: usize> StateSensor<S> for Sensors<S, N> {
    #[inline]
    fn read(&mut self, x: &S) -> S {
        self.measure(x)
    }
}

/// The planar state is measured as it is: its entries ([`Family::STATE_NAMES`]), every one from
/// the main stream in state order.
impl Sensed<10> for State {
    const NAMES: &'static [&'static str] = aeroarm_core::family::Planar::STATE_NAMES;
    const DRAWS: [Draw; 10] = Draw::in_order();
    #[inline]
    fn coords(&self) -> [f64; 10] {
        (*self).into()
    }
    #[inline]
    fn from_coords(c: &[f64; 10]) -> Self {
        State::from(*c)
    }
}

/// The state of a family `F` whose state is `SVector<f64, N>`, measured entry by entry: named by
/// [`Family::STATE_NAMES`], every entry from the main stream in state order (as the planar
/// state is). A family outside this crate cannot implement [`Sensed`] for nalgebra's type (the
/// orphan rule); `Sensors<Entries<F, N>, N>` is a `StateSensor` of its `SVector` state as it is.
pub struct Entries<F, const N: usize>(pub [f64; N], core::marker::PhantomData<F>);

impl<F, const N: usize> Clone for Entries<F, N> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<F, const N: usize> Copy for Entries<F, N> {}
impl<F, const N: usize> core::fmt::Debug for Entries<F, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        self.0.fmt(f)
    }
}

impl<F: Family, const N: usize> Sensed<N> for Entries<F, N> {
    const NAMES: &'static [&'static str] = F::STATE_NAMES;
    const DRAWS: [Draw; N] = Draw::in_order();
    #[inline]
    fn coords(&self) -> [f64; N] {
        self.0
    }
    #[inline]
    fn from_coords(c: &[f64; N]) -> Self {
        Entries(*c, core::marker::PhantomData)
    }
}

impl<F: Family, const N: usize> StateSensor<nalgebra::SVector<f64, N>> for Sensors<Entries<F, N>, N> {
    #[inline]
    fn read(&mut self, x: &nalgebra::SVector<f64, N>) -> nalgebra::SVector<f64, N> {
        self.measure(&Entries((*x).into(), core::marker::PhantomData)).0.into()
    }
}

/// A force/torque sensor at the end effector, reading the contact force along the wall normal:
/// the true f_c through a first-order low-pass of bandwidth `f_b` (the sensor's mechanical and
/// anti-aliasing filter, `tau y' = f_c - y` with `tau = 1 / (2 pi f_b)`, discretised exactly over
/// the control period), plus a constant bias and Gaussian noise:
/// `reading = y + bias + sigma n`. `bandwidth = inf` is no filter. Sampled at every control
/// sample; the filter starts at the first true force (no start-up transient). The same in every
/// family (f_c is a scalar along the normal).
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

/// A family's inputs as `M` actuator channels (in [`Family::INPUT_NAMES`] order).
pub trait Channels<const M: usize>: Copy {
    /// The channels' values.
    fn channels(&self) -> [f64; M];
    /// The input of channel values.
    fn from_channels(c: [f64; M]) -> Self;
}

/// An input that is its channels' values (a family may take `[f64; M]` as its `Input`).
impl<const M: usize> Channels<M> for [f64; M] {
    #[inline]
    fn channels(&self) -> [f64; M] {
        *self
    }
    #[inline]
    fn from_channels(c: [f64; M]) -> Self {
        c
    }
}

impl Channels<4> for Input {
    #[inline]
    fn channels(&self) -> [f64; 4] {
        self.to_array()
    }
    #[inline]
    fn from_channels(c: [f64; 4]) -> Self {
        Input::from_array(c)
    }
}

/// Actuator dynamics per input channel (planar `[T, F, f_m, f_e]`, 3-D `[T, F_x, F_y, tau_z,
/// f_m, f_l, f_e]`): a first-order lag with time constant tau (`tau y' = u_cmd - y`, discretised
/// exactly over a step h: `y += (1 - e^{-h/tau})(u - y)`), then a rate limit |y'| <= rate.
/// tau = 0 is no lag, rate = inf no limit. The actuator starts at the first command (no start-up
/// transient). Written once for `M` channels.
#[derive(Clone, Debug)]
pub struct Actuators<const M: usize> {
    /// Time constants tau \[s\].
    pub time_constant: [f64; M],
    /// Rate limits [N/s, N m/s].
    pub rate_limit: [f64; M],
    state: Option<[f64; M]>,
    /// `(h, 1 - e^{-h/tau})` per input for the last step length h (the lag's gain depends on h
    /// and tau only: computed once, the same bits as at every step).
    gain: Option<(f64, [f64; M])>,
}

impl<const M: usize> Actuators<M> {
    /// Actuators with these time constants and rate limits.
    pub fn new(time_constant: [f64; M], rate_limit: [f64; M]) -> Self {
        Self { time_constant, rate_limit, state: None, gain: None }
    }
    /// Whether the actuators are ideal (output = command).
    pub fn is_ideal(&self) -> bool {
        self.time_constant.iter().all(|t| *t == 0.0) && self.rate_limit.iter().all(|r| r.is_infinite())
    }
    /// Advance by one step `h` \[s\] towards the command; returns the applied input.
    #[inline]
    pub fn step<U: Channels<M>>(&mut self, cmd: &U, h: f64) -> U {
        let u = cmd.channels();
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
        for i in 0..M {
            let tau = self.time_constant[i];
            let target = if tau > 0.0 { y[i] + gain[i] * (u[i] - y[i]) } else { u[i] };
            let max = self.rate_limit[i] * h;
            y[i] += (target - y[i]).clamp(-max, max);
        }
        U::from_channels(*y)
    }
    /// The applied input now (the command before the first step).
    pub fn output<U: Channels<M>>(&self, cmd: &U) -> U {
        self.state.map(U::from_channels).unwrap_or(*cmd)
    }
}

impl<U: Channels<M>, const M: usize> ActuatorModel<U> for Actuators<M> {
    #[inline]
    fn applied(&self, cmd: &U) -> U {
        self.output(cmd)
    }
    #[inline]
    fn advance(&mut self, cmd: &U, h: f64) -> U {
        self.step(cmd, h)
    }
}

/// A gust on the UAV, per inertial axis (`D` of them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gust<const D: usize> {
    /// No gust.
    None,
    /// Dryden-like turbulence: per axis a first-order Gauss-Markov force with standard deviation
    /// `intensity` \[N\] and correlation time `correlation_time` \[s\] (the force of Dryden's
    /// first-order longitudinal filter; sampled at the control rate, exact in distribution).
    Dryden {
        /// Standard deviation per axis \[N\].
        intensity: [f64; D],
        /// Correlation time \[s\].
        correlation_time: f64,
    },
    /// A discrete 1-cosine gust: `F = A/2 (1 - cos(2 pi (t - start)/length))` for t in
    /// [start, start + length].
    OneMinusCosine {
        /// Peak force per axis \[N\].
        amplitude: [f64; D],
        /// Start \[s\].
        start: f64,
        /// Length \[s\].
        length: f64,
    },
}

/// A force pulse on the end effector: `force` from `start` for `length` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pulse<const D: usize> {
    /// Force \[N\], inertial frame.
    pub force: [f64; D],
    /// Start \[s\].
    pub start: f64,
    /// Length \[s\].
    pub length: f64,
}

/// A family's external loads as two point forces of `D` inertial components (on the UAV c.g.
/// and on the end effector), with the order the gust axes draw their noise in.
pub trait PointLoads<const D: usize>: Copy {
    /// The Dryden gust's draw plan: every axis once, in draw order (the sign is unused).
    const GUST_DRAWS: [Draw; D];
    /// The loads of the two forces \[N\].
    fn from_points(uav: [f64; D], effector: [f64; D]) -> Self;
}

/// The planar loads: x then y, from the main stream.
impl PointLoads<2> for Loads {
    const GUST_DRAWS: [Draw; 2] = Draw::in_order();
    #[inline]
    fn from_points(uav: [f64; 2], effector: [f64; 2]) -> Self {
        Loads { uav, effector }
    }
}

/// Wind, gusts and pushes on a family's loads `L` of `D` force components.
#[derive(Clone, Debug)]
pub struct Disturbances<L, const D: usize> {
    /// Constant wind force on the UAV \[N\].
    pub wind: [f64; D],
    /// Gust model.
    pub gust: Gust<D>,
    /// Push on the end effector.
    pub pulse: Option<Pulse<D>>,
    rng: Streams,
    gust_state: [f64; D],
    last_t: Option<f64>,
    loads: core::marker::PhantomData<fn() -> L>,
}

impl<L: PointLoads<D>, const D: usize> Disturbances<L, D> {
    /// Disturbances with their seed.
    pub fn new(wind: [f64; D], gust: Gust<D>, pulse: Option<Pulse<D>>, seed: u64) -> Self {
        Self {
            wind,
            gust,
            pulse,
            rng: Streams::new(seed),
            gust_state: [0.0; D],
            last_t: None,
            loads: core::marker::PhantomData,
        }
    }
    /// Whether there is no disturbance at all.
    pub fn is_none(&self) -> bool {
        self.wind == [0.0; D] && self.gust == Gust::None && self.pulse.is_none()
    }
    /// Sample the forces at time t (called once per control sample, in time order).
    pub fn sample(&mut self, t: f64) -> L {
        let mut uav = self.wind;
        match self.gust {
            Gust::None => {}
            Gust::Dryden { intensity, correlation_time } => {
                let decay = self.last_t.map(|t0| {
                    let a = (-(t - t0) / correlation_time).exp();
                    (a, (1.0 - a * a).sqrt())
                });
                for d in L::GUST_DRAWS {
                    let n = self.rng.normal(d.stream);
                    let s = intensity[d.index];
                    let g = &mut self.gust_state[d.index];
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
            Gust::OneMinusCosine { amplitude, start, length } => {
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
            _ => [0.0; D],
        };
        L::from_points(uav, effector)
    }
}

impl<L: PointLoads<D>, const D: usize> LoadModel<L> for Disturbances<L, D> {
    #[inline]
    fn loads_at(&mut self, t: f64) -> L {
        self.sample(t)
    }
}

/// The planar family's realism models.
impl RealismFamily for aeroarm_core::family::Planar {
    type Sensors = Sensors<State, 10>;
    type Actuators = Actuators<4>;
    type Disturbances = Disturbances<Loads, 2>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multirotor::realism::SENSED;
    use aeroarm_core::multirotor::{InputMr, LoadsMr, StateMr, INPUTS, MAX_ROTORS};
    use aeroarm_core::spatial::{Input3, Loads3, State3};

    /// A toy state of 16 entries measured as it is, with a plan that mixes the streams and the
    /// signs (every third entry from the second stream, every other one negated): the generic
    /// code at an arity no shipped family has.
    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Toy16([f64; 16]);

    const fn toy_draws() -> [Draw; 16] {
        let mut out = Draw::in_order::<16>();
        let mut i = 0;
        while i < 16 {
            out[i].index = 15 - i;
            if i % 3 == 0 {
                out[i].stream = Stream::Second;
            }
            if i % 2 == 1 {
                out[i].sign = -1.0;
            }
            i += 1;
        }
        out
    }

    impl Sensed<16> for Toy16 {
        const NAMES: &'static [&'static str] = &["c"; 16];
        const DRAWS: [Draw; 16] = toy_draws();
        fn coords(&self) -> [f64; 16] {
            self.0
        }
        fn from_coords(c: &[f64; 16]) -> Self {
            Toy16(*c)
        }
    }

    /// Mean and standard deviation of `n` readings of coordinate `i` around `x_i`.
    fn stats<S: Sensed<N>, const N: usize>(s: &mut Sensors<S, N>, x: &S, i: usize, n: usize) -> (f64, f64) {
        let c = x.coords()[i];
        let (mut sum, mut sq) = (0.0, 0.0);
        let mut seen = Vec::with_capacity(n);
        for _ in 0..n {
            let e = s.measure(x).coords()[i] - c;
            sum += e;
            seen.push(e);
        }
        let mean = sum / n as f64;
        for e in &seen {
            sq += (e - mean).powi(2);
        }
        (mean, (sq / n as f64).sqrt())
    }

    /// The statistics of one generic sensor model at any arity: the configured coordinates have
    /// their bias and standard deviation, the others are exact, the same seed gives the same
    /// readings.
    fn sensor_noise_has_the_configured_statistics<S: Sensed<N> + core::fmt::Debug + PartialEq, const N: usize>(
        x: S,
        noisy: [usize; 2],
    ) {
        let (mut noise, mut bias) = ([0.0; N], [0.0; N]);
        noise[noisy[0]] = 0.01;
        bias[noisy[0]] = 0.003;
        noise[noisy[1]] = 0.2;
        let n = 200_000;
        let mut s = Sensors::<S, N>::new(noise, bias, 0, 7);
        let (m0, s0) = stats(&mut s, &x, noisy[0], n);
        let mut s = Sensors::<S, N>::new(noise, bias, 0, 7);
        let (m1, s1) = stats(&mut s, &x, noisy[1], n);
        // mean within 4 standard errors, std within 1%
        let se = |sigma: f64| 4.0 * sigma / (n as f64).sqrt();
        assert!((m0 - 0.003).abs() < se(0.01), "N = {N}: mean {m0}");
        assert!((s0 / 0.01 - 1.0).abs() < 0.01, "N = {N}: std {s0}");
        assert!(m1.abs() < se(0.2), "N = {N}: mean {m1}");
        assert!((s1 / 0.2 - 1.0).abs() < 0.01, "N = {N}: std {s1}");
        // (in the coordinates: a family's round trip through its state may round, as the 3-D
        // quaternion does)
        let mut s = Sensors::<S, N>::new(noise, bias, 0, 7);
        let c = x.coords();
        let m = s.perturb(&c);
        for i in (0..N).filter(|i| !noisy.contains(i)) {
            assert_eq!(m[i], c[i], "N = {N}: unconfigured coordinate {i} is exact");
        }
        // same seed, same sequence; another seed, another one
        let (mut a, mut b) = (Sensors::<S, N>::new(noise, bias, 0, 7), Sensors::<S, N>::new(noise, bias, 0, 7));
        let mut other = Sensors::<S, N>::new(noise, bias, 0, 8);
        let (ma, mb) = (a.measure(&x), b.measure(&x));
        assert_eq!(ma, mb);
        assert_ne!(ma, other.measure(&x));
    }

    #[test]
    fn sensor_noise_statistics_at_10_16_and_18_coordinates() {
        sensor_noise_has_the_configured_statistics(State::from_element(1.0), [2, 5]);
        // one noisy entry on each stream of the toy plan (index 15 draws from the second)
        sensor_noise_has_the_configured_statistics(Toy16([1.0; 16]), [15, 8]);
        // the 3-D family: pitch (a negated draw) and an out-of-plane rate (the second stream)
        let x3 = aeroarm_core::spatial::state_from_q(
            &aeroarm_core::spatial::Coords3::from_fn(|i, _| 0.1 * i as f64),
            &aeroarm_core::spatial::Coords3::from_element(0.05),
        );
        sensor_noise_has_the_configured_statistics::<State3, 18>(x3, [4, 12]);
        // the multirotor: its yaw and a joint rate, at a tilted, moving state
        let xm = aeroarm_core::multirotor::state_from(
            [0.1, -0.2, 1.0],
            [0.1, -0.05, 0.3],
            &[0.2, -0.4, 0.1],
            [0.3, 0.0, -0.1],
            [0.05, 0.1, -0.2],
            &[0.5, 0.0, -0.3],
        );
        sensor_noise_has_the_configured_statistics::<StateMr, SENSED>(xm, [5, 21]);
    }

    /// Every draw of a plan is taken, in plan order, from its stream, with its sign: a plan's
    /// readings equal the two streams' normals replayed by hand.
    #[test]
    fn the_draw_plan_orders_streams_and_signs() {
        let noise: [f64; 16] = core::array::from_fn(|i| 0.1 + i as f64);
        let mut s = Sensors::<Toy16, 16>::new(noise, [0.0; 16], 0, 42);
        let m = s.measure(&Toy16([0.0; 16])).0;
        let (mut main, mut second) = (Noise::new(42), Noise::new(42 ^ SECOND_STREAM));
        for d in Toy16::DRAWS {
            let n = if d.stream == Stream::Main { main.normal() } else { second.normal() };
            assert_eq!(m[d.index], d.sign * noise[d.index] * n, "coordinate {}", d.index);
        }
    }

    /// The delay is whole control periods at any arity.
    #[test]
    fn sensor_delay_is_whole_control_periods() {
        let mut s = Sensors::<State, 10>::new([0.0; 10], [0.0; 10], 3, 0);
        let seen: Vec<f64> = (0..8).map(|k| s.measure(&State::from_element(k as f64))[0]).collect();
        assert_eq!(seen, [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
        let mut s = Sensors::<Toy16, 16>::new([0.0; 16], [0.0; 16], 2, 0);
        let seen: Vec<f64> = (0..6).map(|k| s.measure(&Toy16([k as f64; 16])).0[15]).collect();
        assert_eq!(seen, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
    }

    /// The lag's step response at one time constant is 1 - 1/e, on channel `i` of `M`.
    fn lag_step_response_has_the_time_constant<U: Channels<M> + Default, const M: usize>(i: usize) {
        let (tau, h) = (0.02, 1e-4);
        let mut tc = [0.0; M];
        tc[i] = tau;
        let mut a = Actuators::<M>::new(tc, [f64::INFINITY; M]);
        a.step(&U::default(), h); // start at 0
        let mut c = [0.0; M];
        c[i] = 10.0;
        let cmd = U::from_channels(c);
        let mut y = 0.0;
        let n = (tau / h).round() as usize;
        for _ in 0..n {
            y = a.step(&cmd, h).channels()[i];
        }
        // after one time constant: 1 - 1/e of the step (exact discretisation)
        assert!((y / 10.0 - (1.0 - (-1.0f64).exp())).abs() < 1e-12, "M = {M}: y(tau) = {y}");
        for _ in 0..4 * n {
            y = a.step(&cmd, h).channels()[i];
        }
        assert!((y / 10.0 - (1.0 - (-5.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn lag_step_response_at_4_and_7_channels() {
        lag_step_response_has_the_time_constant::<Input, 4>(0);
        lag_step_response_has_the_time_constant::<Input3, 7>(2);
        lag_step_response_has_the_time_constant::<Input3, 7>(6);
        lag_step_response_has_the_time_constant::<InputMr, INPUTS>(2);
        lag_step_response_has_the_time_constant::<InputMr, INPUTS>(MAX_ROTORS + 1);
    }

    /// The rate limit bounds the slope of channel `i`; the others follow their command at once.
    fn rate_limit_bounds_the_slope<U: Channels<M> + Default, const M: usize>(i: usize) {
        let h = 1e-3;
        let mut rate = [f64::INFINITY; M];
        rate[i] = 5.0;
        let mut a = Actuators::<M>::new([0.0; M], rate);
        a.step(&U::default(), h);
        let c: [f64; M] = core::array::from_fn(|k| if k == i { 3.0 } else { 2.0 });
        let cmd = U::from_channels(c);
        let y1 = a.step(&cmd, h).channels();
        assert!((y1[i] - 5.0 * h).abs() < 1e-15, "M = {M}");
        assert!((0..M).filter(|k| *k != i).all(|k| y1[k] == 2.0));
        let mut y = y1;
        for _ in 0..1000 {
            y = a.step(&cmd, h).channels();
        }
        assert!((y[i] - 3.0).abs() < 1e-12, "reaches the command after 0.6 s: {}", y[i]);
    }

    #[test]
    fn rate_limit_at_4_and_7_channels() {
        rate_limit_bounds_the_slope::<Input, 4>(1);
        rate_limit_bounds_the_slope::<Input3, 7>(1);
        rate_limit_bounds_the_slope::<Input3, 7>(3);
        rate_limit_bounds_the_slope::<InputMr, INPUTS>(MAX_ROTORS + 2);
    }

    /// Per axis of `D`: the Dryden gust has its standard deviation and its autocorrelation at
    /// one correlation time is 1/e.
    fn dryden_gust_has_its_variance_and_correlation<L: PointLoads<D>, const D: usize>(uav: fn(&L) -> [f64; D]) {
        let (tc, dt) = (0.3, 1e-3);
        let sigma: [f64; D] = core::array::from_fn(|i| 0.5 + 0.25 * i as f64);
        let mut wind = [0.0; D];
        wind[0] = 0.1;
        let mut d = Disturbances::<L, D>::new(wind, Gust::Dryden { intensity: sigma, correlation_time: tc }, None, 3);
        let n = 400_000;
        let xs: Vec<[f64; D]> = (0..n).map(|k| uav(&d.sample(k as f64 * dt))).collect();
        let lag = (tc / dt) as usize;
        for a in 0..D {
            let v: Vec<f64> = xs.iter().map(|x| x[a] - wind[a]).collect();
            let var = v.iter().map(|x| x * x).sum::<f64>() / n as f64;
            let cov = v.windows(lag + 1).map(|w| w[0] * w[lag]).sum::<f64>() / (n - lag) as f64;
            assert!((var.sqrt() / sigma[a] - 1.0).abs() < 0.05, "D = {D}, axis {a}: std {}", var.sqrt());
            assert!((cov / var - (-1.0f64).exp()).abs() < 0.05, "D = {D}, axis {a}: rho(tc) = {}", cov / var);
        }
    }

    #[test]
    fn dryden_gust_statistics_at_2_and_3_axes() {
        dryden_gust_has_its_variance_and_correlation::<Loads, 2>(|l| l.uav);
        dryden_gust_has_its_variance_and_correlation::<Loads3, 3>(|l| l.uav);
        dryden_gust_has_its_variance_and_correlation::<LoadsMr, 3>(|l| l.base);
    }

    /// The 1-cosine gust and the pulse follow their definitions on every axis of `D`.
    fn one_minus_cosine_gust_and_pulse<L: PointLoads<D>, const D: usize>(get: fn(&L) -> ([f64; D], [f64; D])) {
        let amplitude: [f64; D] = core::array::from_fn(|i| 2.0 - 3.0 * i as f64);
        let force: [f64; D] = core::array::from_fn(|i| 1.0 + i as f64);
        let g = Gust::OneMinusCosine { amplitude, start: 1.0, length: 0.5 };
        let p = Pulse { force, start: 2.0, length: 0.1 };
        let mut d = Disturbances::<L, D>::new([0.0; D], g, Some(p), 0);
        assert_eq!(get(&d.sample(0.9)).0, [0.0; D]);
        let (peak, _) = get(&d.sample(1.25));
        let (quarter, _) = get(&d.sample(1.125));
        for i in 0..D {
            assert!((peak[i] - amplitude[i]).abs() < 1e-12, "D = {D}, axis {i}");
            assert!((quarter[i] - amplitude[i] / 2.0).abs() < 1e-12, "D = {D}, axis {i}");
        }
        assert_eq!(get(&d.sample(2.05)).1, force);
        assert_eq!(get(&d.sample(2.1)).1, [0.0; D]);
    }

    #[test]
    fn one_minus_cosine_gust_and_pulse_at_2_and_3_axes() {
        one_minus_cosine_gust_and_pulse::<Loads, 2>(|l| (l.uav, l.effector));
        one_minus_cosine_gust_and_pulse::<Loads3, 3>(|l| (l.uav, l.effector));
        one_minus_cosine_gust_and_pulse::<LoadsMr, 3>(|l| (l.base, l.effector));
    }
}
