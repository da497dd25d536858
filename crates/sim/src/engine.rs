//! What the one runner ([`crate::runner`]) needs of a plant family beyond the core's
//! [`Family`]: how its wall moves and its references are sampled, its envelope, its realism
//! models' types ([`RealismFamily`]: the one realism layer at its dimensions), its monitor and
//! metrics, its output row, and how its held-input system is integrated.
//! Implementations: [`Planar`](aeroarm_core::family::Planar) in [`crate::runner`] and
//! [`Spatial`](aeroarm_core::family::Spatial) in [`crate::spatial::runner`].

use crate::integrate::{DormandPrince, HybridSystem, IntegrationError, Integrator, Rk4, Stats, Switch};
use crate::realism::RealismFamily;
use crate::scenario::{IntegratorConfig, SimConfig};
use aeroarm_core::contact::{ContactLaw, ContactState, NormalForceLaw};
use aeroarm_core::family::Family;
use aeroarm_core::spatial::Plane;
use aeroarm_core::stops::StopMode;
use nalgebra::{SVector, Vector3};

/// A family state the runner's held-input system [`Held`] integrates: implemented for every
/// fixed-size vector `SVector<f64, N>` (the integrators' state), which is what lets
/// [`RunFamily::advance`] have a default.
pub trait Integrated: Sized {
    /// Integrate `sys` over `span` with the stepper, locating contact switches
    /// ([`crate::integrate::Integrator::advance`]).
    fn advance_held<F: RunFamily<State = Self>, L: NormalForceLaw>(
        stepper: &mut Stepper,
        sys: &Held<'_, F, L>,
        span: (f64, f64),
        x: &mut Self,
        mode: &mut bool,
        on_switch: &mut dyn FnMut(Switch<bool>),
    ) -> Result<Stats, IntegrationError>;
}

impl<const N: usize> Integrated for SVector<f64, N> {
    #[inline]
    fn advance_held<F: RunFamily<State = Self>, L: NormalForceLaw>(
        stepper: &mut Stepper,
        sys: &Held<'_, F, L>,
        (t0, t1): (f64, f64),
        x: &mut Self,
        mode: &mut bool,
        on_switch: &mut dyn FnMut(Switch<bool>),
    ) -> Result<Stats, IntegrationError> {
        stepper.advance(sys, t0, t1, x, mode, on_switch)
    }
}

/// Contact counters every family's metrics keep, filled from the located switches by the runner
/// (one code for every family): onsets, releases, the first onset and the time in contact.
pub trait ContactTally {
    /// `(onsets, releases, first onset [s], time in contact [s])`.
    fn tally(&mut self) -> (&mut u64, &mut u64, &mut Option<f64>, &mut f64);
}

/// A family's metrics as a run starts and closes them, with the monitor's counters `Mon`: what
/// [`RunFamily::initial_metrics`] and [`RunFamily::finish`] call by default.
/// `runner::CommonMetrics<M>` is one (with `runner::SaturationCounts<M>`), and so is every
/// metrics type that holds one and reads through to it (`DerefMut`), as the shipped families'
/// `Metrics`, `Metrics3` and `MetricsMr` do.
pub trait MonitoredMetrics<Mon>: Sized {
    /// The metrics at the start of a run: Prop. 1's bound \[N\], the `after` window \[s\], the
    /// first contact.
    fn start(prop1_force_bound: f64, after: f64, first_contact_t: Option<f64>) -> Self;
    /// Close them at the end of a run of `samples` control samples, step `h` \[s\].
    fn finish(&mut self, mon: &Mon, samples: u64, h: f64);
}

/// What one control sample gives the monitor: its time, how many grid steps it is held, the
/// step, the true state, the contact mode, the true contact force and the current contact's
/// onset.
pub struct SampleAt<'a, F: Family> {
    /// Sample time `t_k` \[s\].
    pub t: f64,
    /// Grid steps the sample is held for (0 for a last sample at `t = duration`).
    pub hold_steps: u64,
    /// The integration step h \[s\].
    pub h: f64,
    /// The true state.
    pub x: &'a F::State,
    /// The contact mode.
    pub in_contact: bool,
    /// The true contact force f_c \[N\].
    pub f_c: f64,
    /// Onset of the current contact \[s\] (`None` out of contact).
    pub onset: Option<f64>,
}

/// The wall, contact and effector part of an output row, for the families whose effector touches
/// a plane in space (the 3-D [`crate::spatial::Row3`] and the multirotor's
/// [`crate::multirotor::RowMr`]): written once, each row holds one and reads through it
/// (`row.contact.force`, `row.effector`, ...: the rows `Deref` to it), and its columns keep one
/// meaning in both families' trajectory.csv (`f_c`, `x_e`, `penetration`, `f_t_*`,
/// `wall_point_*`, `wall_normal_*`).
#[derive(Clone, Copy, Debug)]
pub struct EffectorContact {
    /// Tangential friction force on the end effector, inertial \[N\].
    pub friction: Vector3<f64>,
    /// Contact quantities at t (penetration along the normal, its rate, f_c, active).
    pub contact: ContactState,
    /// The end-effector point p_e, inertial \[m\].
    pub effector: Vector3<f64>,
    /// The wall's point at t \[m\] (NaN without a wall).
    pub wall_point: Vector3<f64>,
    /// The wall's unit normal into the free side (NaN without a wall).
    pub wall_normal: Vector3<f64>,
}

impl EffectorContact {
    /// The part of a row with the effector at `effector` against `wall` (its point and normal
    /// NaN when the plant has no wall), `friction` and `contact` as the plant gives them.
    pub fn new<L: NormalForceLaw>(
        wall: &Plane<L>,
        friction: Vector3<f64>,
        contact: ContactState,
        effector: Vector3<f64>,
    ) -> Self {
        let (wall_point, wall_normal) = if wall.exists() {
            (wall.point, wall.normal)
        } else {
            (Vector3::repeat(f64::NAN), Vector3::repeat(f64::NAN))
        };
        EffectorContact { friction, contact, effector, wall_point, wall_normal }
    }
}

/// What an output row is made of besides the plant and the references: the run's state at `t`.
pub struct RowAt<'a, F: Family> {
    /// Row time \[s\].
    pub t: f64,
    /// The state.
    pub state: &'a F::State,
    /// The contact mode.
    pub in_contact: bool,
    /// The latest control sample.
    pub control: &'a F::Output,
    /// What the controller measured at it.
    pub measured: &'a F::Measurement,
    /// External loads held \[N\].
    pub external: &'a F::Loads,
    /// The input applied to the plant.
    pub applied: &'a F::Input,
}

/// A plant family the runner can run (see the module docs).
///
/// Defaults, for what most families agree on: [`RunFamily::plant_at`] (the plant as it is: a
/// family with a moving wall overrides it), [`RunFamily::arm_accel_bound`] (NaN: unknown),
/// [`RunFamily::stop_mode_at`] (every joint free) and [`RunFamily::advance`] (the held-input
/// system through the stepper, without end stops: a family whose `Stops` is not `()`
/// overrides both, as the planar and 3-D ones do with [`crate::stops::advance_with_stops`]).
pub trait RunFamily: Family<State: Integrated, Output: Copy + Default, Measurement: Copy> + RealismFamily {
    /// A prescribed motion of the wall (a trait object: `dyn WallMotion + Send + Sync`, ...).
    type Motion: ?Sized + Send + Sync;
    /// A reference generator (a trait object: `dyn ReferenceSignal + Send + Sync`, ...).
    type Signal: ?Sized + Send + Sync;
    /// The envelope (`[limits]`).
    type Envelope: Clone + core::fmt::Debug;
    /// The run's metrics.
    type Metrics: ContactTally + Clone + core::fmt::Debug + Default + PartialEq + MonitoredMetrics<Self::Monitor>;
    /// The monitor's private counters (saturation per input).
    type Monitor: Clone + core::fmt::Debug + Default;
    /// One output row.
    type Row: Copy + core::fmt::Debug;
    /// The joints' end stops (`[plant] joint_stops`; [`crate::stops`]).
    type Stops: Copy + core::fmt::Debug + Send + Sync;

    /// `plant` with its wall where `motion` puts it at time `t` \[s\]; the plant as it is
    /// without one. Default: the plant as it is (a family without wall motion; one with it
    /// overrides this).
    #[inline]
    fn plant_at<L: NormalForceLaw>(plant: &Self::Plant<L>, motion: Option<&Self::Motion>, t: f64) -> Self::Plant<L> {
        let _ = (motion, t);
        *plant
    }
    /// The same plant with another normal-force law for its wall.
    fn with_contact_law<L: NormalForceLaw, M: NormalForceLaw>(plant: Self::Plant<L>, law: M) -> Self::Plant<M>;
    /// The reference sample at `t` \[s\].
    fn reference(signal: &Self::Signal, t: f64) -> Self::Reference;
    /// An upper bound on the references' arm accelerations (NaN when unknown), for Prop. 1.
    /// Default: NaN.
    fn arm_accel_bound(signal: &Self::Signal) -> f64 {
        let _ = signal;
        f64::NAN
    }
    /// Whether a state at `t` \[s\] has left the envelope, and how.
    fn envelope_violation(envelope: &Self::Envelope, x: &Self::State, t: f64) -> Option<Stop>;
    /// The metrics at the start of a run: Prop. 1's bound \[N\], the `after` window \[s\], the
    /// first contact (0 when the run starts in contact). Default: [`MonitoredMetrics::start`].
    fn initial_metrics(prop1_force_bound: f64, after: f64, first_contact_t: Option<f64>) -> Self::Metrics {
        Self::Metrics::start(prop1_force_bound, after, first_contact_t)
    }
    /// The monitor at one control sample, with its reference, the clamped control output and
    /// the applied input.
    fn monitor(
        mon: &mut Self::Monitor,
        m: &mut Self::Metrics,
        s: &SampleAt<'_, Self>,
        r: &Self::Reference,
        c: &Self::Output,
        u: &Self::Input,
    );
    /// Close the family's metrics at the end of a run of `samples` control samples, step `h`.
    /// Default: [`MonitoredMetrics::finish`].
    fn finish(mon: &Self::Monitor, m: &mut Self::Metrics, samples: u64, h: f64) {
        m.finish(mon, samples, h);
    }
    /// The output row at `at.t`, from the plant with its wall there and the references.
    fn row<L: NormalForceLaw>(plant: &Self::Plant<L>, signal: &Self::Signal, at: &RowAt<'_, Self>) -> Self::Row;
    /// Which joints of state `x` are against one of `stops` (a run's stop mode at its start).
    /// Default: every joint free (a family without end stops).
    fn stop_mode_at(stops: &Self::Stops, x: &Self::State) -> StopMode {
        let _ = (stops, x);
        StopMode::default()
    }
    /// Integrate the held-input system over `[t0, t1]`, with the joints' end stops and their
    /// mode when the run has stops ([`crate::stops::advance_with_stops`]); a family may pick a
    /// faster system that gives the same numbers, as the planar paper case does without stops.
    /// Default: `sys` through the stepper, for a family without end stops (`stops` is not
    /// read: a family with stops overrides this).
    #[inline]
    fn advance<L: NormalForceLaw>(
        stepper: &mut Stepper,
        sys: &Held<'_, Self, L>,
        stops: Option<(&Self::Stops, &mut StopMode)>,
        span: (f64, f64),
        x: &mut Self::State,
        mode: &mut bool,
        on_switch: &mut dyn FnMut(Switch<bool>),
    ) -> Result<Stats, IntegrationError> {
        let _ = stops;
        Self::State::advance_held(stepper, sys, span, x, mode, on_switch)
    }
}

/// A family's plant with its input and external loads held (zero-order hold): the system the
/// integrator steps, for every family (`runner::HeldInput` planar, `HeldInput3` 3-D). With a moving
/// wall its derivative and guard take the wall where it is at the integrator's time `t`, so
/// that onset and release are located on the moving wall.
pub struct Held<'a, F: RunFamily, L: NormalForceLaw = ContactLaw> {
    /// The plant (for a moving wall, its wall is replaced by the wall at each time `t`).
    pub plant: &'a F::Plant<L>,
    /// The held input.
    pub input: F::Input,
    /// Held external loads; `None` when the run has no disturbance model (the planar plant then
    /// takes the normal-force-only fast path unless the wall has friction).
    pub loads: Option<F::Loads>,
    /// The plant's parameter-only solver data, built once per run
    /// ([`aeroarm_core::family::Family::solver`]).
    pub solver: F::Solver,
    /// The wall's motion (`runner::Model::wall_motion`); `None` for a fixed wall (the plant is then
    /// evaluated as it is).
    pub wall_motion: Option<&'a F::Motion>,
}

impl<'a, F: RunFamily, L: NormalForceLaw> Held<'a, F, L> {
    /// The plant with `input` held, no external load and its wall fixed.
    pub fn new(plant: &'a F::Plant<L>, input: F::Input) -> Self {
        Self { plant, input, loads: None, solver: F::solver(plant), wall_motion: None }
    }

    /// The same system with the wall moving as `motion` says (`None`: fixed).
    pub fn with_wall_motion(self, motion: Option<&'a F::Motion>) -> Self {
        Self { wall_motion: motion, ..self }
    }
}

impl<const N: usize, F, L> HybridSystem<N> for Held<'_, F, L>
where
    F: RunFamily<State = SVector<f64, N>>,
    L: NormalForceLaw,
{
    type Mode = bool;
    #[inline]
    fn derivative(&self, t: f64, x: &F::State, in_contact: bool) -> F::State {
        let (u, loads, solver) = (&self.input, self.loads.as_ref(), &self.solver);
        match self.wall_motion {
            None => F::derivative(self.plant, solver, x, u, in_contact, loads),
            Some(_) => F::derivative(&F::plant_at(self.plant, self.wall_motion, t), solver, x, u, in_contact, loads),
        }
    }
    #[inline]
    fn guard(&self, t: f64, x: &F::State, in_contact: bool) -> f64 {
        match self.wall_motion {
            None => F::guard(self.plant, x, in_contact),
            Some(_) => F::guard(&F::plant_at(self.plant, self.wall_motion, t), x, in_contact),
        }
    }
    #[inline]
    fn derivative_and_guard(&self, t: f64, x: &F::State, in_contact: bool) -> (F::State, f64) {
        let (u, loads, solver) = (&self.input, self.loads.as_ref(), &self.solver);
        match self.wall_motion {
            None => F::derivative_and_guard(self.plant, solver, x, u, in_contact, loads),
            Some(_) => {
                F::derivative_and_guard(&F::plant_at(self.plant, self.wall_motion, t), solver, x, u, in_contact, loads)
            }
        }
    }
    #[inline]
    fn switch(&self, _t: f64, x: &F::State, in_contact: bool) -> (bool, F::State) {
        (!in_contact, *x)
    }
}

/// How a run that did not reach its duration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopKind {
    /// The state became non-finite, the adaptive step collapsed, or contact chattered.
    Diverged,
    /// The UAV went below the ground plane (`limits.ground_y`).
    Crashed,
    /// The state left a configured envelope (tilt, joint strokes).
    Limit,
    /// The external peer driving the run in lockstep went away: its socket closed, it sent
    /// nothing within the timeout, or it stopped reading (`aeroarm px4`, docs/px4.md).
    Disconnected,
}

impl StopKind {
    /// The status word written to summary.json.
    pub fn as_str(self) -> &'static str {
        match self {
            StopKind::Diverged => "diverged",
            StopKind::Crashed => "crashed",
            StopKind::Limit => "limit",
            StopKind::Disconnected => "disconnected",
        }
    }
}

/// An early end of a run: what, when, why.
#[derive(Clone, Debug, PartialEq)]
pub struct Stop {
    /// What kind of stop.
    pub kind: StopKind,
    /// Simulated time of the stop \[s\].
    pub t: f64,
    /// A sentence naming the quantity, its value and the limit.
    pub reason: String,
}

/// The integrator of a run with its working state (the adaptive step of DP5 carries over between
/// calls), dispatched over the shipped methods.
#[derive(Clone, Copy, Debug)]
pub enum Stepper {
    /// Classic RK4 on the step grid.
    Rk4(Rk4),
    /// Dormand-Prince 5(4) with dense output.
    Dp5(DormandPrince),
}

impl Stepper {
    /// The integrator a scenario configures.
    pub fn new(sim: &SimConfig, duration: f64) -> Self {
        match sim.integrator {
            IntegratorConfig::Rk4 => Stepper::Rk4(Rk4 { step: sim.step }),
            IntegratorConfig::Dp5 { rtol, atol, max_step } => {
                Stepper::Dp5(DormandPrince { rtol, atol, max_step, min_step: 1e-14 * duration.max(1.0), h: 0.0 })
            }
        }
    }
}

impl Integrator for Stepper {
    #[inline]
    fn advance<const N: usize, S: HybridSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut nalgebra::SVector<f64, N>,
        mode: &mut S::Mode,
        on_switch: &mut dyn FnMut(Switch<S::Mode>),
    ) -> Result<Stats, IntegrationError> {
        match self {
            Stepper::Rk4(i) => i.advance(sys, t0, t1, x, mode, on_switch),
            Stepper::Dp5(i) => i.advance(sys, t0, t1, x, mode, on_switch),
        }
    }
}
