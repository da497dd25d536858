//! What the one runner ([`crate::runner`]) needs of a plant family beyond the core's
//! [`Family`]: how its wall moves and its references are sampled, its envelope, its realism
//! models' types ([`RealismFamily`]: the one realism layer at its dimensions), its monitor and
//! metrics, its output row, and how its held-input system is integrated.
//! Implementations: [`Planar`](aeroarm_core::family::Planar) in [`crate::runner`] and
//! [`Spatial`](aeroarm_core::family::Spatial) in [`crate::spatial::runner`].

use crate::integrate::{IntegrationError, Integrator, Stats, Switch};
use crate::realism::RealismFamily;
use crate::runner::{Held, Stepper, Stop};
use aeroarm_core::contact::{ContactState, NormalForceLaw};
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
    type Metrics: ContactTally + Clone + core::fmt::Debug + Default + PartialEq;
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
    /// first contact (0 when the run starts in contact).
    fn initial_metrics(prop1_force_bound: f64, after: f64, first_contact_t: Option<f64>) -> Self::Metrics;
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
    fn finish(mon: &Self::Monitor, m: &mut Self::Metrics, samples: u64, h: f64);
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
