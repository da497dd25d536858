//! The multirotor family in the one runner ([`crate::runner`]): its rows ([`RowMr`]), metrics
//! ([`MetricsMr`]: the common metrics of every family and its own), monitor, envelope, wall motion
//! (the 3-D [`PlaneMotion`]) and references, as the [`RunFamily`] implementation of
//! [`Multirotor`]. Time, sampling, clamping, contact location, recording and the realism models
//! (sensors, actuator dynamics, disturbances: [`super::realism`]) are the runner's, as for the
//! planar and 3-D families.

use super::scenario::{ReferenceMrSpec, ScenarioMr};
use crate::engine::{ContactTally, EffectorContact, RowAt, RunFamily, SampleAt};
use crate::integrate::{IntegrationError, Integrator, Stats, Switch};
use crate::runner::{
    run_model, CommonMetrics, Held, Model, Observed, Recorder, RunError, RunReport, SaturationCounts, Stepper, Stop,
    StopKind,
};
use crate::spatial::scenario::Limits3;
use crate::spatial::PlaneMotion;
use aeroarm_core::contact::{ContactLaw, NormalForceLaw};
use aeroarm_core::family::Multirotor;
use aeroarm_core::multirotor::control::{MeasurementMr, OutputMr, ReferenceMr, ShippedControllerMr};
use aeroarm_core::multirotor::model::PlantMr;
use aeroarm_core::multirotor::{euler, idx, InputMr, LoadsMr, StateMr, INPUTS, MAX_JOINTS, MAX_ROTORS};
use aeroarm_core::reference::Sample;
use aeroarm_core::spatial::rotation::wrap_pi;
use aeroarm_core::stops::{JointStops, StopMode};
use nalgebra::Vector3;

/// The multirotor's references: base position, heading, a signal per joint, f_c*.
pub trait ReferenceSignalMr {
    /// The sample at `t` \[s\].
    fn sample(&self, t: f64) -> ReferenceMr;
}

impl ReferenceSignalMr for ReferenceMrSpec {
    fn sample(&self, t: f64) -> ReferenceMr {
        let mut joints = [Sample::default(); MAX_JOINTS];
        for (o, s) in joints.iter_mut().zip(&self.joints) {
            *o = s.signal().sample(t);
        }
        ReferenceMr {
            x: self.x.signal().sample(t),
            y: self.y.signal().sample(t),
            z: self.z.signal().sample(t),
            yaw: self.yaw.signal().sample(t),
            joints,
            f_c: self.f_c.signal().sample(t),
            reach: self.d_e.as_ref().map_or(Sample { value: f64::NAN, ..Sample::default() }, |s| s.signal().sample(t)),
            d_e: Sample::default(),
        }
    }
}

/// One output row of a multirotor run (columns: `aeroarm_io::columns_multirotor`).
#[derive(Clone, Copy, Debug)]
pub struct RowMr {
    /// Time \[s\].
    pub t: f64,
    /// The integrated state.
    pub state: StateMr,
    /// ZYX Euler angles `[roll, pitch, yaw]` \[rad\].
    pub euler: Vector3<f64>,
    /// References at t.
    pub reference: ReferenceMr,
    /// The latest control sample.
    pub control: OutputMr,
    /// The input applied (clamped, through the actuator dynamics when configured).
    pub applied: InputMr,
    /// The thrusts acting at t (the lag's states, or the applied commands) \[N\].
    pub thrust: [f64; MAX_ROTORS],
    /// What the controller measured at its latest sample (state and force-sensor reading).
    pub measured: MeasurementMr,
    /// The ZYX Euler angles of the measured state's attitude `[roll, pitch, yaw]` \[rad\].
    pub measured_euler: Vector3<f64>,
    /// External (disturbance) loads acting at t \[N\].
    pub external: LoadsMr,
    /// The wall, the contact and the effector point at t (read through: `row.contact`,
    /// `row.effector`, ...; the same part as the 3-D row's).
    pub at_wall: EffectorContact,
}

impl core::ops::Deref for RowMr {
    type Target = EffectorContact;
    #[inline]
    fn deref(&self) -> &EffectorContact {
        &self.at_wall
    }
}

/// Multirotor rows kept in memory (tests, small runs): the one [`crate::runner::MemoryRecorder`].
pub type MemoryRecorderMr = crate::runner::MemoryRecorder<RowMr>;

/// Metrics of a multirotor run: the [`CommonMetrics`] of its [`INPUTS`] inputs `[T_1 .. T_8,
/// tau_1 .. tau_8]` (`common`, read through: position errors are `|p - p*|` of the base, the arm
/// force is `|[tau_1 .. tau_k]|` \[N m or N\] and the arm power `sum_j |tau_j q_dot_j|`) and the
/// multirotor family's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MetricsMr {
    /// What every family keeps.
    pub common: CommonMetrics<INPUTS>,
    /// max tilt (angle between z_b and z) \[rad\].
    pub max_tilt: f64,
    /// max tilt from `after` on \[rad\] (`None` when the run ended before `after`).
    pub max_tilt_after: Option<f64>,
    /// max |yaw - yaw*| \[rad\].
    pub max_yaw_error: f64,
    /// max |q_j - q_j*| per joint.
    pub max_joint_error: [f64; MAX_JOINTS],
    /// Samples where the allocation left the least-squares thrusts.
    pub allocation_saturated_samples: u64,
    /// First control sample with the base below z = 0 \[s\] (always monitored).
    pub ground_crossed_t: Option<f64>,
    /// z at that sample \[m\].
    pub ground_crossed_z: Option<f64>,
    /// First control sample upside down (tilt > pi/2) \[s\] (always monitored).
    pub flipped_t: Option<f64>,
    /// The tilt at that sample \[rad\].
    pub flipped_tilt: Option<f64>,
}

crate::runner::reads_through_common!(MetricsMr, INPUTS);

impl ContactTally for MetricsMr {
    #[inline]
    fn tally(&mut self) -> (&mut u64, &mut u64, &mut Option<f64>, &mut f64) {
        self.common.tally()
    }
}

/// The tilt of a state \[rad\]: `2 atan2(|[q_x, q_y]|, |[q_w, q_z]|)`.
#[inline]
pub fn tilt_of(x: &StateMr) -> f64 {
    let q = |i: usize| x[idx::QUAT + i];
    2.0 * q(1).hypot(q(2)).atan2(q(0).hypot(q(3)))
}

/// Everything constant during a multirotor run.
pub type ModelMr<C = ShippedControllerMr, L = ContactLaw> = Model<Multirotor, C, L>;
/// Result of a completed multirotor run.
pub type RunReportMr = RunReport<Multirotor>;

impl ScenarioMr {
    /// The scenario as a [`ModelMr`] with the controller its file names.
    pub fn model(&self) -> ModelMr {
        Model {
            plant: self.plant(),
            wall_motion: self.contact.wall_motion().map(|m| Box::new(m) as Box<dyn PlaneMotion + Send + Sync>),
            nominal: self.params,
            controller: self.controller,
            actuator_limits: self.limits,
            reference: Box::new(self.reference.clone()),
            rate: self.rate,
            duration: self.duration,
            initial: self.initial,
            sim: self.sim,
            envelope: self.envelope,
            realism: self.realism.clone(),
            metrics_after: 0.0,
            stops: self.stops,
        }
    }
}

/// Run a multirotor scenario with its file's controller.
pub fn run_mr(
    scn: &ScenarioMr,
    rec: &mut dyn Recorder<RowMr>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReportMr, RunError> {
    run_model(&scn.model(), rec, progress)
}

/// The envelope: the ground and the tilt.
fn envelope_violation_mr(lim: &Limits3, x: &StateMr, t: f64) -> Option<Stop> {
    let z = x[idx::P + 2];
    if let Some(g) = lim.ground_z {
        if z < g {
            let reason = format!("base below the ground: z = {z:.6} m < limits.ground_z = {g} m");
            return Some(Stop { kind: StopKind::Crashed, t, reason });
        }
    }
    if let Some(mt) = lim.max_tilt {
        let tilt = tilt_of(x);
        if tilt > mt {
            let reason = format!("tilt (angle between z_b and z) = {tilt:.6} rad > limits.max_tilt = {mt} rad");
            return Some(Stop { kind: StopKind::Limit, t, reason });
        }
    }
    None
}

/// The multirotor family's part of the monitor at one control sample (the common part is
/// [`CommonMetrics::observe`]): tilt, heading and joint errors, the allocation, the ground and a
/// flip.
#[inline]
fn multirotor_part(m: &mut MetricsMr, s: &SampleAt<'_, Multirotor>, r: &ReferenceMr, c: &OutputMr) {
    let (x, t) = (s.x, s.t);
    let tilt = tilt_of(x);
    m.max_tilt = m.max_tilt.max(tilt);
    if t >= m.after {
        m.max_tilt_after = Some(m.max_tilt_after.map_or(tilt, |v| v.max(tilt)));
    }
    m.max_yaw_error = m.max_yaw_error.max(wrap_pi(euler(x)[2] - r.yaw.value).abs());
    for (j, mx) in m.max_joint_error.iter_mut().enumerate() {
        *mx = mx.max((x[idx::JOINTS + j] - r.joints[j].value).abs());
    }
    if c.allocation_saturated {
        m.allocation_saturated_samples += 1;
    }
    let z = x[idx::P + 2];
    if z < 0.0 && m.ground_crossed_t.is_none() {
        m.ground_crossed_t = Some(t);
        m.ground_crossed_z = Some(z);
    }
    if tilt > core::f64::consts::FRAC_PI_2 && m.flipped_t.is_none() {
        m.flipped_t = Some(t);
        m.flipped_tilt = Some(tilt);
    }
}

impl RunFamily for Multirotor {
    type Motion = dyn PlaneMotion + Send + Sync;
    type Signal = dyn ReferenceSignalMr + Send + Sync;
    type Envelope = Limits3;
    type Metrics = MetricsMr;
    type Monitor = SaturationCounts<INPUTS>;
    type Row = RowMr;
    type Stops = JointStops<MAX_JOINTS>;

    #[inline]
    fn plant_at<L: NormalForceLaw>(plant: &PlantMr<L>, motion: Option<&Self::Motion>, t: f64) -> PlantMr<L> {
        match motion {
            None => *plant,
            Some(m) => {
                let (p, v) = m.at(t);
                plant.with_plane_at(p, v)
            }
        }
    }
    fn with_contact_law<L: NormalForceLaw, M: NormalForceLaw>(plant: PlantMr<L>, law: M) -> PlantMr<M> {
        plant.with_contact_law(law)
    }
    #[inline]
    fn reference(signal: &Self::Signal, t: f64) -> ReferenceMr {
        signal.sample(t)
    }
    fn arm_accel_bound(_signal: &Self::Signal) -> f64 {
        f64::NAN
    }
    fn envelope_violation(envelope: &Limits3, x: &StateMr, t: f64) -> Option<Stop> {
        envelope_violation_mr(envelope, x, t)
    }
    #[inline]
    fn monitor(
        mon: &mut SaturationCounts<INPUTS>,
        m: &mut MetricsMr,
        s: &SampleAt<'_, Self>,
        r: &ReferenceMr,
        c: &OutputMr,
        u: &InputMr,
    ) {
        let x = s.x;
        let p = x.fixed_rows::<3>(idx::P);
        let (mut power, mut effort, mut commanded) = (0.0, 0.0f64, 0.0f64);
        for j in 0..MAX_JOINTS {
            let tau = u[MAX_ROTORS + j];
            power += (tau * x[idx::JOINT_RATES + j]).abs();
            effort = effort.hypot(tau);
            commanded = commanded.hypot(c.commanded[MAX_ROTORS + j]);
        }
        let observed = Observed {
            position_error: Vector3::new(p[0] - r.x.value, p[1] - r.y.value, p[2] - r.z.value).norm(),
            arm_power: power,
            arm_force: effort,
            arm_force_commanded: commanded,
            saturated: &c.saturated,
            assumption_15_violated: false,
        };
        m.common.observe(mon, s, r.f_c.value, &observed);
        multirotor_part(m, s, r, c);
    }
    fn row<L: NormalForceLaw>(plant: &PlantMr<L>, signal: &Self::Signal, at: &RowAt<'_, Self>) -> RowMr {
        let x = at.state;
        RowMr {
            t: at.t,
            state: *x,
            euler: euler(x).add_scalar(0.0),
            reference: signal.sample(at.t),
            control: *at.control,
            applied: *at.applied,
            thrust: plant.thrusts(x, at.applied),
            measured: *at.measured,
            measured_euler: euler(&at.measured.state).add_scalar(0.0),
            external: *at.external,
            at_wall: EffectorContact::new(
                &plant.wall,
                plant.friction_force(x, at.in_contact),
                plant.contact_state(x),
                plant.effector(x).0,
            ),
        }
    }
    fn stop_mode_at(stops: &JointStops<MAX_JOINTS>, x: &StateMr) -> StopMode {
        let (q, qd) = <Held<'_, Multirotor> as crate::stops::JointForced<{ idx::N }, MAX_JOINTS>>::joints(x);
        stops.mode_at(&q, &qd)
    }
    fn advance<L: NormalForceLaw>(
        stepper: &mut Stepper,
        sys: &Held<'_, Self, L>,
        stops: Option<(&JointStops<MAX_JOINTS>, &mut StopMode)>,
        (t0, t1): (f64, f64),
        x: &mut StateMr,
        mode: &mut bool,
        on_switch: &mut dyn FnMut(Switch<bool>),
    ) -> Result<Stats, IntegrationError> {
        match stops {
            Some((stops, stop_mode)) => {
                let sys = Held { ..*sys };
                crate::stops::advance_with_stops(stepper, sys, stops, (t0, t1), x, mode, stop_mode, on_switch)
            }
            None => stepper.advance(sys, t0, t1, x, mode, on_switch),
        }
    }
}
