//! The runner: owns time, zero-order-hold sampling of the controller, integration and recording.
//!
//! Time lives on the integration-step grid `t_n = n h`: control samples every
//! `steps_per_control` steps (taken at `t_k = k / rate`), output rows every `steps_per_output`
//! steps (at `t_j = j / output_rate`) plus a last row at `t = duration`. Between control samples
//! the input is held; the contact force is part of the plant and acts continuously, with contact
//! onset and release located inside steps by the integrator.

use crate::engine::{ContactTally, MonitoredMetrics, RowAt, RunFamily, SampleAt};
// The held-input system, the stepper and a run's stop are the engine's (the runner's public
// names, where they were before).
pub use crate::engine::{Held, Stepper, Stop, StopKind};
use crate::integrate::{HybridSystem, IntegrationError, Stats, Switch};
use crate::realism::{ActuatorModel, LoadModel, Realism, StateSensor};
use crate::scenario::{Scenario, SignalSpec, SimConfig};
use aeroarm_core::contact::{ContactLaw, ContactState, NormalForceLaw};
use aeroarm_core::control::{ControlOutput, Controller, Measurement, ShippedController};
use aeroarm_core::family::{Family, Planar};
use aeroarm_core::planar::plant::{Loads, Plant};
use aeroarm_core::planar::{idx, Input, State};
use aeroarm_core::reference::ReferenceSample;
use aeroarm_core::reference::ReferenceSignal;
use aeroarm_core::stops::StopMode;

/// The planar [`Held`].
pub type HeldInput<'a, L = ContactLaw> = Held<'a, Planar, L>;

/// A prescribed motion of the wall along x: its position x_bar(t) \[m\] and velocity
/// x_bar_dot(t) \[m/s\] at time t \[s\]. `contact.wall_x` written as a knot list or a sine is one
/// ([`SignalSpec`]); a motion of your own (a ramp, a measured trace) can be too, with
/// [`Model::with_wall_motion`]. The wall is kinematic: nothing the effector does moves it.
///
/// `at(t).1` must be the derivative of `at(t).0` (the force laws damp on `x_e_dot - x_bar_dot`),
/// and both smooth between control samples for the integrators' order.
pub trait WallMotion {
    /// `(x_bar, x_bar_dot)` at `t`.
    fn at(&self, t: f64) -> (f64, f64);
}

impl WallMotion for SignalSpec {
    #[inline]
    fn at(&self, t: f64) -> (f64, f64) {
        let s = self.signal().sample(t);
        (s.value, s.d1)
    }
}

/// `plant` with its wall where `motion` puts it at time `t` \[s\]: position x_bar(t) and velocity
/// x_bar_dot(t) ([`Plant::with_wall_at`]); the plant as it is when `motion` is `None`.
#[inline]
pub fn plant_at<L: NormalForceLaw>(plant: &Plant<L>, motion: Option<&dyn WallMotion>, t: f64) -> Plant<L> {
    match motion {
        None => *plant,
        Some(m) => {
            let (x_bar, x_bar_dot) = m.at(t);
            plant.with_wall_at(x_bar, x_bar_dot)
        }
    }
}

/// [`HeldInput`] in the paper's case ([`Plant::is_paper_case`]: the full model with its solver,
/// no disturbance model, a frictionless fixed wall), the system nearly every run steps: the
/// plant's [`Plant::derivative_paper`], inlined into the integrator's step without the general
/// path's branches. The same numbers as [`HeldInput`] for the same run.
pub struct PaperCase<'a, L = ContactLaw> {
    /// The plant.
    pub plant: &'a Plant<L>,
    /// The held input.
    pub input: Input,
    /// The full model's solver ([`Plant::solver`]).
    pub solver: aeroarm_core::planar::full_model::BodyFrameSolver,
}

impl<L: NormalForceLaw> HybridSystem<10> for PaperCase<'_, L> {
    type Mode = bool;
    #[inline(always)]
    fn derivative(&self, _t: f64, x: &State, in_contact: bool) -> State {
        self.plant.derivative_paper::<false>(&self.solver, x, &self.input, in_contact).0
    }
    #[inline]
    fn guard(&self, _t: f64, x: &State, in_contact: bool) -> f64 {
        self.plant.guard(x, in_contact)
    }
    #[inline(always)]
    fn derivative_and_guard(&self, _t: f64, x: &State, in_contact: bool) -> (State, f64) {
        self.plant.derivative_paper::<true>(&self.solver, x, &self.input, in_contact)
    }
    #[inline]
    fn switch(&self, _t: f64, x: &State, in_contact: bool) -> (bool, State) {
        (!in_contact, *x)
    }
}

/// One output row. Its columns (names, units, accessors) are `aeroarm_io::COLUMNS`.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// Time \[s\].
    pub t: f64,
    /// State [q, q_dot].
    pub state: State,
    /// References at t.
    pub reference: ReferenceSample,
    /// The latest control sample (commanded and clamped inputs, theta_c, v_c).
    pub control: ControlOutput,
    /// The input applied to the plant at t (the clamped command, through the actuator dynamics
    /// when configured).
    pub applied: Input,
    /// What the controller measured at its latest sample (state and force-sensor reading).
    pub measured: Measurement,
    /// External (disturbance) loads acting at t \[N\].
    pub external: Loads,
    /// Friction force along the wall on the end effector \[N\].
    pub friction: f64,
    /// Contact quantities at t (contract force law).
    pub contact: ContactState,
    /// End-effector position p_e^i \[m\].
    pub effector: [f64; 2],
    /// Wall position x_bar at t \[m\] (it moves with a moving wall; NaN without a wall).
    pub wall_x: f64,
}

/// Where rows go (a CSV file, memory, nothing). Rows are the planar [`Row`] unless said
/// otherwise (the 3-D runner records [`crate::spatial::Row3`] through `Recorder<Row3>`).
pub trait Recorder<R = Row> {
    /// Record one row.
    fn record(&mut self, row: &R) -> std::io::Result<()>;
}

/// Rows of any family kept in memory (tests, small runs).
pub struct MemoryRecorder<R = Row> {
    /// The rows.
    pub rows: Vec<R>,
}

impl<R> Default for MemoryRecorder<R> {
    fn default() -> Self {
        Self { rows: Vec::new() }
    }
}

impl<R: Copy> Recorder<R> for MemoryRecorder<R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        self.rows.push(*row);
        Ok(())
    }
}

/// A recorder that drops everything.
pub struct NullRecorder;

impl<R> Recorder<R> for NullRecorder {
    fn record(&mut self, _row: &R) -> std::io::Result<()> {
        Ok(())
    }
}

/// The metrics every plant family keeps, written once and accumulated by one monitor
/// ([`CommonMetrics::observe`]) at every control sample: position errors, contact (exact time
/// from the located switches), the interaction metrics, saturated time per input (`M` inputs,
/// in [`aeroarm_core::family::Family::INPUT_NAMES`] order), Prop. 1's numbers. A family's
/// metrics ([`Metrics`], `Metrics3`) are this plus its own part, and read through to it
/// (`Deref`), so `m.force_error` is the same field in every family.
#[derive(Clone, Debug, PartialEq)]
pub struct CommonMetrics<const M: usize> {
    /// max |p - p*| \[m\] (planar `|[x - x*, y - y*]|`, 3-D `|[x, y, z] - [x*, y*, z*]|`).
    pub max_position_error: f64,
    /// |p - p*| at the last control sample \[m\].
    pub final_position_error: f64,
    /// Start of the `after` window \[s\] ([`Model::metrics_after`]): the `*_after` metrics leave
    /// out what happens before it (a take-off transient, say).
    pub after: f64,
    /// max |p - p*| from `after` on \[m\]; `None` when the run ended before `after` (never
    /// measured, not zero).
    pub max_position_error_after: Option<f64>,
    /// Position error over the control samples out of contact (max and RMS) \[m\].
    pub free_flight: PhaseError,
    /// Position error over the control samples in contact (max and RMS) \[m\].
    pub in_contact: PhaseError,
    /// max f_c \[N\], over the control samples.
    pub max_f_c: f64,
    /// f_c at the last control sample \[N\].
    pub final_f_c: f64,
    /// Time in contact \[s\] (from the located switches).
    pub time_in_contact: f64,
    /// Number of contact onsets.
    pub contact_onsets: u64,
    /// Number of contact releases (losses of contact) \[-\].
    pub contact_releases: u64,
    /// Time of the first contact onset \[s\] (from the located switch; 0 when the run starts
    /// in contact).
    pub first_contact_t: Option<f64>,
    /// Contact-force error `|f_c - f_c*|` over the control samples in contact where a force set
    /// point is given (f_c* > 0) (max and RMS) \[N\].
    pub force_error: PhaseError,
    /// Peak impact force: the largest f_c over the control samples within
    /// [`IMPACT_WINDOW`] of a contact onset \[N\].
    pub peak_impact_force: f64,
    /// Start of the final uninterrupted stretch of *steady contact* \[s\]: control samples in
    /// contact with, where a force set point is given (f_c* > 0), `|f_c - f_c*|` within
    /// [`STEADY_FORCE_BAND`] of it. `None` when the run does not end in steady contact.
    pub steady_contact_since: Option<f64>,
    /// Mechanical energy the arm actuators put through their joints, `∫ sum_j |f_j d_j_dot| dt`
    /// over the control samples (rectangle rule at the control rate) \[J\].
    pub arm_energy: f64,
    /// Fraction of the control samples each input was clamped.
    pub saturation_fraction: [f64; M],
    /// Time each input was clamped \[s\]: the hold time of every control sample whose command
    /// was outside its range (the last sample, at t = duration, holds for 0 s).
    pub saturation_seconds: [f64; M],
    /// First control sample at which each input was clamped \[s\].
    pub saturation_first_t: [Option<f64>; M],
    /// Control samples where assumption (15) failed (`|v_c| = 0`, or the thrust's root zero).
    pub assumption_15_violations: u64,
    /// First such sample \[s\].
    pub assumption_15_first_t: Option<f64>,
    /// max |arm forces| applied \[N\] (planar `|[f_e, f_m]|`, 3-D `|[f_e, f_l, f_m]|`; compare
    /// with the Prop. 1 bound).
    pub max_arm_force: f64,
    /// max |arm forces| commanded before clamping \[N\].
    pub max_arm_force_commanded: f64,
    /// Prop. 1's bound `m g + m |dd_arm*|_inf + sqrt2 lambda_2^m` for this scenario's gains and
    /// references (the acceleration term through the hypot upper bound) \[N\]; NaN when the
    /// law has none.
    pub prop1_force_bound: f64,
}

impl<const M: usize> Default for CommonMetrics<M> {
    fn default() -> Self {
        Self {
            max_position_error: 0.0,
            final_position_error: 0.0,
            after: 0.0,
            max_position_error_after: None,
            free_flight: PhaseError::default(),
            in_contact: PhaseError::default(),
            max_f_c: 0.0,
            final_f_c: 0.0,
            time_in_contact: 0.0,
            contact_onsets: 0,
            contact_releases: 0,
            first_contact_t: None,
            force_error: PhaseError::default(),
            peak_impact_force: 0.0,
            steady_contact_since: None,
            arm_energy: 0.0,
            saturation_fraction: [0.0; M],
            saturation_seconds: [0.0; M],
            saturation_first_t: [None; M],
            assumption_15_violations: 0,
            assumption_15_first_t: None,
            max_arm_force: 0.0,
            max_arm_force_commanded: 0.0,
            prop1_force_bound: 0.0,
        }
    }
}

/// What a family reads off one control sample for the common monitor (the rest it takes from
/// [`SampleAt`] and the reference's f_c*). `Default` is a sample of a force task with nothing
/// observed (no position reference, no arm, nothing clamped).
#[derive(Clone, Copy, Debug, Default)]
pub struct Observed<'a> {
    /// |p - p*| \[m\].
    pub position_error: f64,
    /// `sum_j |f_j d_j_dot|` over the arm joints with the applied forces \[W\].
    pub arm_power: f64,
    /// |arm forces| applied \[N\].
    pub arm_force: f64,
    /// |arm forces| commanded before clamping \[N\].
    pub arm_force_commanded: f64,
    /// Which inputs the sample clamped.
    pub saturated: &'a [bool],
    /// Whether assumption (15) failed at the sample.
    pub assumption_15_violated: bool,
}

/// The monitor's private counters: per input, control samples clamped and grid steps held
/// clamped (closed into [`CommonMetrics`]' saturation metrics by [`CommonMetrics::finish`]).
#[derive(Clone, Debug)]
pub struct SaturationCounts<const M: usize> {
    samples: [u64; M],
    steps: [u64; M],
}

impl<const M: usize> Default for SaturationCounts<M> {
    fn default() -> Self {
        Self { samples: [0; M], steps: [0; M] }
    }
}

impl<const M: usize> CommonMetrics<M> {
    /// The metrics at the start of a run: Prop. 1's bound \[N\], the `after` window \[s\], the
    /// first contact (0 when the run starts in contact).
    pub fn start(prop1_force_bound: f64, after: f64, first_contact_t: Option<f64>) -> Self {
        Self { prop1_force_bound, after, first_contact_t, ..Self::default() }
    }

    /// The one monitor at one control sample of any family: `s` the sample, `target` its force
    /// set point f_c* \[N\], `o` what the family read off it. A few comparisons, no allocation.
    #[inline]
    pub fn observe<F: Family>(
        &mut self,
        mon: &mut SaturationCounts<M>,
        s: &SampleAt<'_, F>,
        target: f64,
        o: &Observed<'_>,
    ) {
        let (t, e) = (s.t, o.position_error);
        self.max_position_error = self.max_position_error.max(e);
        self.final_position_error = e;
        if t >= self.after {
            self.max_position_error_after = Some(self.max_position_error_after.map_or(e, |v| v.max(e)));
        }
        if s.in_contact {
            self.in_contact.add(e);
        } else {
            self.free_flight.add(e);
        }
        self.max_f_c = self.max_f_c.max(s.f_c);
        self.final_f_c = s.f_c;
        self.max_arm_force = self.max_arm_force.max(o.arm_force);
        self.max_arm_force_commanded = self.max_arm_force_commanded.max(o.arm_force_commanded);
        for (i, sat) in o.saturated.iter().enumerate() {
            if *sat {
                mon.samples[i] += 1;
                mon.steps[i] += s.hold_steps;
                self.saturation_first_t[i].get_or_insert(t);
            }
        }
        if o.assumption_15_violated {
            self.assumption_15_violations += 1;
            self.assumption_15_first_t.get_or_insert(t);
        }
        // interaction: force error, impact, steady contact, arm energy
        let error = (s.f_c - target).abs();
        if s.in_contact && target > 0.0 {
            self.force_error.add(error);
        }
        if s.in_contact && s.onset.is_some_and(|t0| t - t0 <= IMPACT_WINDOW) {
            self.peak_impact_force = self.peak_impact_force.max(s.f_c);
        }
        let (rel, abs) = STEADY_FORCE_BAND;
        let steady = s.in_contact && (target <= 0.0 || error <= (rel * target).max(abs));
        if !steady {
            self.steady_contact_since = None;
        } else if self.steady_contact_since.is_none() {
            self.steady_contact_since = Some(t);
        }
        let hold = s.hold_steps as f64 * s.h;
        self.arm_energy += hold * o.arm_power;
    }

    /// Close the saturation metrics at the end of a run of `samples` control samples, step `h`.
    pub fn finish(&mut self, mon: &SaturationCounts<M>, samples: u64, h: f64) {
        let samples = samples.max(1) as f64;
        for i in 0..M {
            self.saturation_fraction[i] = mon.samples[i] as f64 / samples;
            self.saturation_seconds[i] = mon.steps[i] as f64 * h;
        }
    }

    /// Time from the first contact onset to the start of the final stretch of steady contact
    /// \[s\]; `None` without contact, or when the run does not end in steady contact.
    pub fn time_to_steady_contact(&self) -> Option<f64> {
        Some(self.steady_contact_since? - self.first_contact_t?).map(|d| d.max(0.0))
    }

    /// max |arm forces| applied over Prop. 1's bound (<= 1 when the bound held).
    pub fn prop1_ratio(&self) -> f64 {
        self.max_arm_force / self.prop1_force_bound
    }
    /// max |arm forces| commanded (planar: by eq. (7)), before clamping, over Prop. 1's bound.
    pub fn prop1_ratio_commanded(&self) -> f64 {
        self.max_arm_force_commanded / self.prop1_force_bound
    }
    /// Whether Prop. 1's bound applies to the law: it does for the paper's arm loop (eqs. 7-9)
    /// and the laws that keep a bound of the same kind ([`Controller::arm_force_bound`]
    /// `Some`); the force-regulating laws replace the arm loop and have none (the bound is NaN).
    /// Where it does not apply, [`Self::prop1_bound_held`] means nothing and the summary's
    /// `prop1_bound_held` is `null`.
    pub fn prop1_applies(&self) -> bool {
        self.prop1_force_bound.is_finite()
    }
    /// Whether the commanded arm forces stayed within Prop. 1's bound (the applied ones,
    /// clamped componentwise, are never larger). Rounding slack: 1e-12 relative. False when the
    /// bound does not apply ([`Self::prop1_applies`]): ask that first.
    pub fn prop1_bound_held(&self) -> bool {
        self.max_arm_force_commanded <= self.prop1_force_bound * (1.0 + 1e-12)
    }
}

impl<const M: usize> MonitoredMetrics<SaturationCounts<M>> for CommonMetrics<M> {
    #[inline]
    fn start(prop1_force_bound: f64, after: f64, first_contact_t: Option<f64>) -> Self {
        CommonMetrics::start(prop1_force_bound, after, first_contact_t)
    }
    #[inline]
    fn finish(&mut self, mon: &SaturationCounts<M>, samples: u64, h: f64) {
        CommonMetrics::finish(self, mon, samples, h);
    }
}

/// A family's metrics that hold the common ones and read through to them (`Metrics`,
/// `Metrics3`, `MetricsMr`): the family's own part starts at its default.
impl<T, const M: usize> MonitoredMetrics<SaturationCounts<M>> for T
where
    T: Default + core::ops::DerefMut<Target = CommonMetrics<M>>,
{
    #[inline]
    fn start(prop1_force_bound: f64, after: f64, first_contact_t: Option<f64>) -> Self {
        let mut m = T::default();
        *m = CommonMetrics::start(prop1_force_bound, after, first_contact_t);
        m
    }
    #[inline]
    fn finish(&mut self, mon: &SaturationCounts<M>, samples: u64, h: f64) {
        (**self).finish(mon, samples, h);
    }
}

impl<const M: usize> ContactTally for CommonMetrics<M> {
    #[inline]
    fn tally(&mut self) -> (&mut u64, &mut u64, &mut Option<f64>, &mut f64) {
        (&mut self.contact_onsets, &mut self.contact_releases, &mut self.first_contact_t, &mut self.time_in_contact)
    }
}

/// Metrics of a planar run: the [`CommonMetrics`] of its four inputs `[T, F, f_m, f_e]`
/// (`common`, read through) and the planar family's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metrics {
    /// What every family keeps.
    pub common: CommonMetrics<4>,
    /// max |theta| \[rad\].
    pub max_abs_theta: f64,
    /// max |f_e| applied \[N\].
    pub max_abs_f_e: f64,
    /// max |f_m| applied \[N\].
    pub max_abs_f_m: f64,
    /// max |theta| from `after` on \[rad\]; `None` when the run ended before `after`.
    pub max_abs_theta_after: Option<f64>,
    /// Control samples where |v_c|^2 < f_e^2 (eq. 16's root clipped at zero; paper law only).
    pub vc_below_fe_samples: u64,
    /// First such sample \[s\].
    pub vc_below_fe_first_t: Option<f64>,
    /// Largest `|f_e| - |v_c|` over those samples \[N\]: with the root clipped the achieved force
    /// `R(theta_c)[-f_e, T_c - f_m]` points along v_c with magnitude |f_e|, this much too large.
    pub vc_below_fe_max_excess: f64,
    /// First control sample with the UAV below the ground plane y = 0 \[s\]. Always monitored,
    /// with or without `[limits]` (which may stop the run there; without them it goes on).
    pub ground_crossed_t: Option<f64>,
    /// y at that sample \[m\].
    pub ground_crossed_y: Option<f64>,
    /// First control sample with |theta| > pi/2 (upside down) \[s\]; always monitored.
    pub flipped_t: Option<f64>,
    /// theta at that sample \[rad\].
    pub flipped_theta: Option<f64>,
}

/// `Deref` and `DerefMut` of a family's metrics `$metrics` to the [`CommonMetrics`] of its `$m`
/// inputs it holds as `common`: the common fields read through, and the metrics are
/// [`MonitoredMetrics`] (every shipped family's metrics: `Metrics`, `Metrics3`, `MetricsMr`).
macro_rules! reads_through_common {
    ($metrics:ty, $m:expr) => {
        impl core::ops::Deref for $metrics {
            type Target = $crate::runner::CommonMetrics<{ $m }>;
            fn deref(&self) -> &Self::Target {
                &self.common
            }
        }
        impl core::ops::DerefMut for $metrics {
            fn deref_mut(&mut self) -> &mut Self::Target {
                &mut self.common
            }
        }
    };
}
pub(crate) use reads_through_common;

reads_through_common!(Metrics, 4);

/// Max and RMS of the UAV position error |[x - x*, y - y*]| over the control samples of one
/// phase of a run (free flight or contact).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseError {
    /// Control samples in the phase.
    pub samples: u64,
    /// max error \[m\] (0 when the phase has no sample).
    pub max: f64,
    /// Sum of squared errors [m^2] (for the RMS).
    pub sum_sq: f64,
}

impl PhaseError {
    /// Add one sample.
    #[inline]
    pub fn add(&mut self, e: f64) {
        self.samples += 1;
        self.max = self.max.max(e);
        self.sum_sq += e * e;
    }
    /// The two phases' samples together (free flight and contact: the whole run).
    pub fn merged(&self, other: &PhaseError) -> PhaseError {
        PhaseError {
            samples: self.samples + other.samples,
            max: self.max.max(other.max),
            sum_sq: self.sum_sq + other.sum_sq,
        }
    }
    /// RMS error \[m\]; `None` when the phase has no sample.
    pub fn rms(&self) -> Option<f64> {
        (self.samples > 0).then(|| (self.sum_sq / self.samples as f64).sqrt())
    }
}

/// Window after a contact onset in which f_c counts as impact force \[s\].
pub const IMPACT_WINDOW: f64 = 0.5;
/// Steady contact with a force set point: `|f_c - f_c*| <= max(5 % f_c*, 0.02 N)`.
pub const STEADY_FORCE_BAND: (f64, f64) = (0.05, 0.02);

/// Result of a completed run of family `F` (planar unless said otherwise; `RunReport3` is the
/// 3-D one).
#[derive(Clone, Debug)]
pub struct RunReport<F: RunFamily = Planar> {
    /// Control samples taken.
    pub samples: u64,
    /// Rows recorded.
    pub rows: u64,
    /// Integration work.
    pub stats: Stats,
    /// Metrics.
    pub metrics: F::Metrics,
    /// Final state.
    pub final_state: F::State,
    /// Final contact mode.
    pub final_in_contact: bool,
    /// Why the run ended before `duration`, if it did.
    pub stop: Option<Stop>,
    /// Simulated time reached \[s\] (`duration` unless stopped early).
    pub t_end: f64,
}

/// A run that could not be carried out at all (a physical stop is not an error: see [`Stop`]).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The recorder failed.
    #[error("writing output failed: {0}")]
    Record(#[from] std::io::Error),
}

/// Check the envelope of [`crate::scenario::Limits`] at a state.
pub(crate) fn envelope_violation(lim: &crate::scenario::Limits, x: &State, t: f64) -> Option<Stop> {
    let stop = |kind, reason: String| Some(Stop { kind, t, reason });
    if let Some(g) = lim.ground_y {
        if x[idx::Y] < g {
            return stop(
                StopKind::Crashed,
                format!("UAV below the ground: y = {:.6} m < limits.ground_y = {g} m", x[idx::Y]),
            );
        }
    }
    if let Some(mt) = lim.max_tilt {
        if x[idx::THETA].abs() > mt {
            return stop(
                StopKind::Limit,
                format!("tilt |theta| = {:.6} rad > limits.max_tilt = {mt} rad", x[idx::THETA].abs()),
            );
        }
    }
    for (name, i, r) in [("d_m", idx::D_M, lim.d_m), ("d_e", idx::D_E, lim.d_e)] {
        if let Some([lo, hi]) = r {
            if !(lo..=hi).contains(&x[i]) {
                return stop(
                    StopKind::Limit,
                    format!("joint {name} = {:.6} m outside limits.{name} = [{lo}, {hi}] m", x[i]),
                );
            }
        }
    }
    None
}

pub(crate) fn integration_stop(e: IntegrationError) -> Stop {
    let t = match e {
        IntegrationError::NonFinite { t }
        | IntegrationError::StepSizeCollapse { t, .. }
        | IntegrationError::Chatter { t, .. } => t,
    };
    Stop { kind: StopKind::Diverged, t, reason: e.to_string() }
}

/// Everything constant during a run of a plant of family `F` (MuJoCo's `mjModel`): the true
/// plant, the controller (built from the nominal parameters it believes), the actuator ranges
/// every command is clamped to, the references, the realism models' configuration, the envelope
/// and the timing. A run's mutable part is [`SimData`]; [`step`] advances one control period.
///
/// `C` is any [`Controller`] of the family: [`Scenario::model`] builds the file's
/// [`ShippedController`]; [`Model::with_controller`] swaps in a law written anywhere else.
pub struct Model<F: RunFamily = Planar, C: Controller<F> = ShippedController, L: NormalForceLaw = ContactLaw> {
    /// The true plant: parameters and wall (with its normal-force law `L`; for a moving wall,
    /// the wall at t = 0).
    pub plant: F::Plant<L>,
    /// The wall's motion (planar: `contact.wall_x` as a knot list or a sine, or any
    /// [`WallMotion`]): the runner evaluates the plant with the wall there at every time
    /// ([`Model::plant_at`]). `None`: the wall stays where `plant` has it.
    pub wall_motion: Option<Box<F::Motion>>,
    /// The parameters the controller was designed with (`[controller.model]`, defaulting to the
    /// plant's).
    pub nominal: F::Params,
    /// The control law.
    pub controller: C,
    /// Actuator ranges every command is clamped to (the runner clamps, not the law).
    pub actuator_limits: F::Limits,
    /// The references.
    pub reference: Box<F::Signal>,
    /// Controller rate \[Hz\].
    pub rate: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// Initial state.
    pub initial: F::State,
    /// Timing on the integration-step grid.
    pub sim: SimConfig,
    /// The envelope (ground, tilt, joint strokes).
    pub envelope: F::Envelope,
    /// Sensors, actuator dynamics, disturbances as configured (their run state is in [`SimData`]).
    pub realism: Realism<F>,
    /// Start of the metrics' `after` window \[s\] (campaign criteria; 0 by default).
    pub metrics_after: f64,
    /// The joints' end stops (`[plant] joint_stops = true`; `None`: the strokes are unbounded).
    pub stops: Option<F::Stops>,
}

impl<F: RunFamily, C: Controller<F>, L: NormalForceLaw> Model<F, C, L> {
    /// The same model with another control law (the references, realism, limits and timing stay).
    pub fn with_controller<D: Controller<F>>(self, controller: D) -> Model<F, D, L> {
        self.remap(|_, plant| (controller, plant))
    }

    /// The same model with another normal-force law for the wall (same position, unilaterality
    /// and friction).
    pub fn with_contact_law<M: NormalForceLaw>(self, law: M) -> Model<F, C, M> {
        self.remap(|controller, plant| (controller, F::with_contact_law(plant, law)))
    }

    /// The model with its controller and plant replaced by `f` of them; everything else stays.
    fn remap<D: Controller<F>, M: NormalForceLaw>(
        self,
        f: impl FnOnce(C, F::Plant<L>) -> (D, F::Plant<M>),
    ) -> Model<F, D, M> {
        let (controller, plant) = f(self.controller, self.plant);
        Model {
            plant,
            wall_motion: self.wall_motion,
            nominal: self.nominal,
            controller,
            actuator_limits: self.actuator_limits,
            reference: self.reference,
            rate: self.rate,
            duration: self.duration,
            initial: self.initial,
            sim: self.sim,
            envelope: self.envelope,
            realism: self.realism,
            metrics_after: self.metrics_after,
            stops: self.stops,
        }
    }

    /// The true plant with the wall where it is at time `t` \[s\] (the plant itself without a
    /// wall motion).
    #[inline]
    pub fn plant_at(&self, t: f64) -> F::Plant<L> {
        F::plant_at(&self.plant, self.motion(), t)
    }

    /// `f` of [`Model::plant_at`]`(t)`, on the plant itself when the wall does not move (what
    /// `plant_at` would copy: a multirotor's plant is about 13 kB).
    #[inline]
    pub fn with_plant_at<R>(&self, t: f64, f: impl FnOnce(&F::Plant<L>) -> R) -> R {
        match self.motion() {
            None => f(&self.plant),
            Some(_) => f(&self.plant_at(t)),
        }
    }

    /// The wall's motion as the integrator's system takes it.
    #[inline]
    pub(crate) fn motion(&self) -> Option<&F::Motion> {
        self.wall_motion.as_deref()
    }
}

impl<C: Controller, L: NormalForceLaw> Model<Planar, C, L> {
    /// The same model with the wall moving as `motion` says: x_bar(t) \[m\] and x_bar_dot(t)
    /// \[m/s\] (the law, unilaterality and friction stay). The plant's wall is set to the wall at
    /// t = 0.
    pub fn with_wall_motion(mut self, motion: impl WallMotion + Send + Sync + 'static) -> Self {
        self.wall_motion = Some(Box::new(motion));
        self.plant = self.plant_at(0.0);
        self
    }

    /// The same model with other references.
    pub fn with_reference(mut self, reference: impl ReferenceSignal + Send + Sync + 'static) -> Self {
        self.reference = Box::new(reference);
        self
    }
}

impl Scenario {
    /// The scenario as a [`Model`] with the controller its file names.
    pub fn model(&self) -> Model<Planar, ShippedController> {
        Model {
            plant: self.plant,
            wall_motion: self.contact.wall_motion().map(|m| Box::new(m) as Box<dyn WallMotion + Send + Sync>),
            nominal: self.nominal,
            controller: self.controller,
            actuator_limits: self.controller.limits,
            reference: Box::new(self.reference.clone()),
            rate: self.rate,
            duration: self.duration,
            initial: self.initial,
            sim: self.sim,
            envelope: self.limits,
            realism: self.realism.clone(),
            metrics_after: 0.0,
            stops: self.stops,
        }
    }
}

/// The mutable part of a run (MuJoCo's `mjData`): time, state, contact mode, the controller's
/// memory, the held input, the realism models' state, the integrator's state and the metrics.
/// Make it with [`SimData::new`], advance it with [`step`].
#[derive(Clone, Debug)]
pub struct SimData<F: RunFamily, M> {
    /// Grid step index: the time is `n * sim.step`.
    pub n: u64,
    /// Plant state at grid step `n`.
    pub state: F::State,
    /// Contact mode at grid step `n`.
    pub in_contact: bool,
    /// The controller's memory.
    pub memory: M,
    /// The latest control sample (clamped).
    pub control: F::Output,
    /// The input applied to the plant (the clamped command through the actuator dynamics).
    pub applied: F::Input,
    /// What the controller measured at its latest sample (state and force-sensor reading).
    pub measured: F::Measurement,
    /// External (disturbance) forces held since the latest sample \[N\].
    pub external: F::Loads,
    /// Control samples taken.
    pub samples: u64,
    /// Rows recorded.
    pub rows: u64,
    /// Integration work so far.
    pub stats: Stats,
    /// Metrics so far (finalized when the run ends).
    pub metrics: F::Metrics,
    /// Which joints are against an end stop ([`Model::stops`]).
    pub stop_mode: StopMode,
    /// Why the run stopped early, once it has.
    pub stop: Option<Stop>,
    /// Whether the run is over (duration reached or stopped).
    pub done: bool,
    /// Simulated time reached when the run ended \[s\].
    pub t_end: f64,
    sensors: Option<F::Sensors>,
    force_sensor: Option<crate::realism::ForceSensor>,
    actuators: Option<F::Actuators>,
    disturbances: Option<F::Disturbances>,
    stepper: Stepper,
    solver: F::Solver,
    monitor: F::Monitor,
    pub(crate) contact_since: Option<f64>,
    /// The next control sample's and output row's grid steps (`> n` between segments; `== n` at
    /// one): the breakpoint tests without a division per step.
    next_control: u64,
    next_output: u64,
}

impl<F: RunFamily, M> SimData<F, M> {
    /// Simulated time \[s\]: at a control sample (where [`step`] leaves the run) the sample time
    /// `k / rate` the controller is given, elsewhere `n h`.
    pub fn t<C: Controller<F>, L: NormalForceLaw>(&self, model: &Model<F, C, L>) -> f64 {
        let spc = model.sim.steps_per_control;
        if self.n.is_multiple_of(spc) {
            (self.n / spc) as f64 / model.rate
        } else {
            self.n as f64 * model.sim.step
        }
    }

    /// The report of the run so far (complete once `done`).
    pub fn report(&self) -> RunReport<F> {
        RunReport {
            samples: self.samples,
            rows: self.rows,
            stats: self.stats,
            metrics: self.metrics.clone(),
            final_state: self.state,
            final_in_contact: self.in_contact,
            stop: self.stop.clone(),
            t_end: self.t_end,
        }
    }
}

impl<F: RunFamily, M: Clone + core::fmt::Debug> SimData<F, M> {
    /// The start of a run of `model`: the initial state, the controller's initial memory, the
    /// realism models freshly seeded.
    pub fn new<C: Controller<F, Memory = M>, L: NormalForceLaw>(model: &Model<F, C, L>) -> Self {
        let x = model.initial;
        let plant0 = model.plant_at(0.0);
        let in_contact = F::contact_mode(&plant0, &x);
        let bound = model.controller.arm_force_bound(F::arm_accel_bound(&*model.reference)).unwrap_or(f64::NAN);
        let Realism { sensors, force_sensor, actuators, disturbances } = model.realism.clone();
        SimData {
            n: 0,
            state: x,
            in_contact,
            memory: model.controller.init(),
            control: F::Output::default(),
            applied: F::Input::default(),
            measured: F::measurement(&x, F::contact_state(&plant0, &x).force),
            external: F::Loads::default(),
            samples: 0,
            rows: 0,
            stats: Stats::default(),
            metrics: F::initial_metrics(bound, model.metrics_after, in_contact.then_some(0.0)),
            stop_mode: model.stops.as_ref().map_or(StopMode::default(), |s| F::stop_mode_at(s, &x)),
            stop: F::envelope_violation(&model.envelope, &x, 0.0),
            done: false,
            t_end: model.duration,
            sensors,
            force_sensor,
            actuators,
            disturbances,
            stepper: Stepper::new(&model.sim, model.duration),
            solver: F::solver(&model.plant),
            monitor: F::Monitor::default(),
            contact_since: if in_contact { Some(0.0) } else { None },
            next_control: 0,
            next_output: 0,
        }
    }
}

/// Advance a run by one control period: take the control sample at the current grid point (zero-
/// order hold at `controller.rate`), clamp it, apply it through the actuator model, record the
/// output rows that fall inside the period, and integrate to the next control sample. A sample
/// at `t = duration` is a period of its own (it records the last row). At the end of the run
/// (duration reached, envelope left, integration failed) it finalizes the metrics and sets
/// `data.done`; further calls do nothing. One code for every plant family.
pub fn step<F: RunFamily, C: Controller<F>, L: NormalForceLaw>(
    model: &Model<F, C, L>,
    data: &mut SimData<F, C::Memory>,
    rec: &mut dyn Recorder<F::Row>,
) -> Result<(), RunError> {
    let h = model.sim.step;
    while !data.done {
        let Some(n1) = begin_segment(model, data, rec)? else { break };
        let n = data.n;
        let sys = held_input(model, data);
        let metrics = &mut data.metrics;
        let contact_since = &mut data.contact_since;
        let mut on_switch = |s: Switch<bool>| record_switch(metrics, contact_since, s);
        let span = (n as f64 * h, n1 as f64 * h);
        let (x, mode) = (&mut data.state, &mut data.in_contact);
        let stops = model.stops.as_ref().map(|s| (s, &mut data.stop_mode));
        let advanced = F::advance(&mut data.stepper, &sys, stops, span, x, mode, &mut on_switch);
        if end_segment(model, data, advanced, n1) {
            break;
        }
    }
    Ok(())
}

/// The first half of one pass of [`step`]'s loop: at grid step `data.n`, the control sample (at a
/// control point), the output row (at an output point, the end, or a stop), the end of the run;
/// then the end `n1` of the segment to integrate (the next control sample, output row, or the
/// end; the next step with actuator dynamics). `None` when the run has ended (`data.done`).
/// The batched engine ([`crate::batch`]) runs the same halves around its own integration.
#[inline]
pub(crate) fn begin_segment<F: RunFamily, C: Controller<F>, L: NormalForceLaw>(
    model: &Model<F, C, L>,
    data: &mut SimData<F, C::Memory>,
    rec: &mut dyn Recorder<F::Row>,
) -> Result<Option<u64>, RunError> {
    let sim = &model.sim;
    let h = sim.step;
    let n = data.n;
    // (n reaches every multiple of the control and output periods: segments end on them)
    if n == data.next_control {
        data.next_control = n + sim.steps_per_control;
        let k = n / sim.steps_per_control;
        let t_k = k as f64 / model.rate;
        let r = F::reference(&*model.reference, t_k);
        // the true contact force at the sample, with the wall where it is at t_k
        let f_c = model.with_plant_at(t_k, |p| F::contact_state(p, &data.state).force);
        let state = match &mut data.sensors {
            Some(s) => s.read(&data.state),
            None => data.state,
        };
        let force = match &mut data.force_sensor {
            Some(s) => s.measure(f_c, 1.0 / model.rate),
            None => f_c,
        };
        data.measured = F::measurement(&state, force);
        let mut control = model.controller.update(&mut data.memory, t_k, &data.measured, &r);
        F::clamp_output(&mut control, &model.actuator_limits);
        data.control = control;
        if let Some(d) = &mut data.disturbances {
            data.external = d.loads_at(t_k);
        }
        let command = F::applied(&data.control);
        data.applied = match &data.actuators {
            Some(a) => a.applied(&command),
            None => command,
        };
        data.samples += 1;
        // grid steps this sample is held for (0 for a last sample at t = duration)
        let hold_steps = ((k + 1) * sim.steps_per_control).min(sim.steps) - n;
        let (x, in_contact, onset) = (&data.state, data.in_contact, data.contact_since);
        let sample = SampleAt { t: t_k, hold_steps, h, x, in_contact, f_c, onset };
        F::monitor(&mut data.monitor, &mut data.metrics, &sample, &r, &data.control, &data.applied);
    }
    let output_now = n == data.next_output;
    if output_now {
        data.next_output = n + sim.steps_per_output;
    }
    if output_now || n == sim.steps || data.stop.is_some() {
        let t = match &data.stop {
            Some(s) => s.t,
            None if output_now => (n / sim.steps_per_output) as f64 / sim.output_rate,
            None => model.duration,
        };
        let at = RowAt {
            t,
            state: &data.state,
            in_contact: data.in_contact,
            control: &data.control,
            measured: &data.measured,
            external: &data.external,
            applied: &data.applied,
        };
        rec.record(&model.with_plant_at(t, |p| F::row(p, &*model.reference, &at)))?;
        data.rows += 1;
    }
    if let Some(s) = &data.stop {
        data.t_end = s.t;
        finish(data, h);
        return Ok(None);
    }
    if n >= sim.steps {
        finish(data, h);
        return Ok(None);
    }
    if data.actuators.is_some() {
        // actuator dynamics advance on the step grid: the applied input is held per step
        return Ok(Some(n + 1));
    }
    // next breakpoint: the next control sample, output row, or the end
    Ok(Some(data.next_control.min(data.next_output).min(sim.steps)))
}

/// The system [`step`] integrates over a segment: the plant with the applied input and the
/// external loads held.
#[inline]
pub(crate) fn held_input<'a, F: RunFamily, C: Controller<F>, L: NormalForceLaw>(
    model: &'a Model<F, C, L>,
    data: &SimData<F, C::Memory>,
) -> Held<'a, F, L> {
    Held {
        plant: &model.plant,
        input: data.applied,
        loads: data.disturbances.as_ref().map(|_| data.external),
        solver: data.solver,
        wall_motion: model.motion(),
    }
}

/// A located contact switch into the metrics (onsets, releases, time in contact).
#[inline]
pub(crate) fn record_switch(metrics: &mut impl ContactTally, contact_since: &mut Option<f64>, s: Switch<bool>) {
    let (onsets, releases, first_contact_t, time_in_contact) = metrics.tally();
    if s.to {
        *onsets += 1;
        first_contact_t.get_or_insert(s.t);
        *contact_since = Some(s.t);
    } else {
        *releases += 1;
        if let Some(t0) = contact_since.take() {
            *time_in_contact += s.t - t0;
        }
    }
}

/// The second half of one pass of [`step`]'s loop, after the segment `[data.n, n1]` was
/// integrated (`advanced`): the work counters or the stop, the actuator step, the envelope.
/// `true` when the control period is over (the next grid point is a control sample) or the run
/// has ended.
#[inline]
pub(crate) fn end_segment<F: RunFamily, C: Controller<F>, L: NormalForceLaw>(
    model: &Model<F, C, L>,
    data: &mut SimData<F, C::Memory>,
    advanced: Result<Stats, IntegrationError>,
    n1: u64,
) -> bool {
    let h = model.sim.step;
    match advanced {
        Ok(st) => data.stats += st,
        Err(e) => {
            // The state is the last finite one; no row is made from it.
            let s = integration_stop(e);
            data.t_end = s.t;
            data.stop = Some(s);
            finish(data, h);
            return true;
        }
    }
    if let Some(a) = &mut data.actuators {
        data.applied = a.advance(&F::applied(&data.control), h);
    }
    data.n = n1;
    data.stop = F::envelope_violation(&model.envelope, &data.state, n1 as f64 * h);
    // the next control sample (the one at t = duration too) starts the next period
    n1 == data.next_control
}

/// Close the metrics of a run that has ended.
fn finish<F: RunFamily, M>(data: &mut SimData<F, M>, h: f64) {
    data.done = true;
    if let Some(t0) = data.contact_since.take() {
        *data.metrics.tally().3 += data.t_end - t0;
    }
    F::finish(&data.monitor, &mut data.metrics, data.samples, h);
}

/// Run a scenario with the controller its file names, sending rows to `rec` and progress
/// (fraction of simulated time) to `progress`.
///
/// The runner reads no clock (so it runs unchanged on `wasm32-unknown-unknown`); callers time it.
pub fn run(scn: &Scenario, rec: &mut dyn Recorder, progress: &mut dyn FnMut(f64)) -> Result<RunReport, RunError> {
    run_model(&scn.model(), rec, progress)
}

/// Run any [`Model`] to its end: [`step`] until done.
pub fn run_model<F: RunFamily, C: Controller<F>, L: NormalForceLaw>(
    model: &Model<F, C, L>,
    rec: &mut dyn Recorder<F::Row>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport<F>, RunError> {
    let mut data = SimData::new(model);
    let steps = model.sim.steps.max(1);
    let every = (steps / 100).max(1);
    let mut next = every;
    while !data.done {
        step(model, &mut data, rec)?;
        if data.n >= next {
            progress(data.n as f64 / steps as f64);
            next = data.n + every;
        }
    }
    if data.stop.is_none() {
        progress(1.0);
    }
    Ok(data.report())
}
