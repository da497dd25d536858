//! The multirotor family in the one runner ([`crate::runner`]): its rows ([`RowMr`]), metrics
//! ([`MetricsMr`]), monitor, envelope, wall motion (the 3-D [`PlaneMotion`]) and references, as the
//! [`RunFamily`] implementation of [`Multirotor`]. Time, sampling, clamping, contact location
//! and recording are the runner's, as for the planar and 3-D families. The realism models are
//! ideal for this family (no sensor noise, actuator dynamics or disturbances beyond the rotors'
//! own motor lag, which is part of the plant).

use super::scenario::{ReferenceMrSpec, ScenarioMr};
use crate::engine::{ContactTally, RowAt, RunFamily, SampleAt};
use crate::integrate::{IntegrationError, Integrator, Stats, Switch};
use crate::realism::{ActuatorModel, LoadModel, Realism, RealismFamily, StateSensor};
use crate::runner::{
    run_model, Held, Model, PhaseError, Recorder, RunError, RunReport, Stepper, Stop, StopKind, IMPACT_WINDOW,
    STEADY_FORCE_BAND,
};
use crate::spatial::scenario::Limits3;
use crate::spatial::PlaneMotion;
use aeroarm_core::contact::{ContactLaw, ContactState, NormalForceLaw};
use aeroarm_core::family::Multirotor;
use aeroarm_core::multirotor::control::{OutputMr, ReferenceMr, ShippedControllerMr};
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
            d_e: Sample::default(),
        }
    }
}

/// The ideal realism models of the family (each the identity).
#[derive(Clone, Copy, Debug, Default)]
pub struct IdealMr;

/// The multirotor's realism models: ideal for now (the rotors' motor lag is part of the plant).
impl RealismFamily for Multirotor {
    type Sensors = IdealMr;
    type Actuators = IdealMr;
    type Disturbances = IdealMr;
}

impl StateSensor<StateMr> for IdealMr {
    fn read(&mut self, x: &StateMr) -> StateMr {
        *x
    }
}
impl ActuatorModel<InputMr> for IdealMr {
    fn applied(&self, cmd: &InputMr) -> InputMr {
        *cmd
    }
    fn advance(&mut self, cmd: &InputMr, _h: f64) -> InputMr {
        *cmd
    }
}
impl LoadModel<LoadsMr> for IdealMr {
    fn loads_at(&mut self, _t: f64) -> LoadsMr {
        LoadsMr::default()
    }
}

/// One output row of a multirotor run (columns: `aeroarm_io::columns_mr`).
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
    /// The input applied (clamped).
    pub applied: InputMr,
    /// The thrusts acting at t (the lag's states, or the applied commands) \[N\].
    pub thrust: [f64; MAX_ROTORS],
    /// Contact quantities.
    pub contact: ContactState,
    /// The effector point, inertial \[m\].
    pub effector: Vector3<f64>,
}

/// Multirotor rows kept in memory (tests, small runs).
#[derive(Default)]
pub struct MemoryRecorderMr {
    /// The rows.
    pub rows: Vec<RowMr>,
}

impl Recorder<RowMr> for MemoryRecorderMr {
    fn record(&mut self, row: &RowMr) -> std::io::Result<()> {
        self.rows.push(*row);
        Ok(())
    }
}

/// Metrics of a multirotor run, at every control sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MetricsMr {
    /// max |p - p*| of the base \[m\].
    pub max_position_error: f64,
    /// |p - p*| at the last sample \[m\].
    pub final_position_error: f64,
    /// RMS of |p - p*| over the samples \[m\] (from `sum_sq` / samples).
    pub position_error: PhaseError,
    /// max tilt (angle between z_b and z) \[rad\].
    pub max_tilt: f64,
    /// max |yaw - yaw*| \[rad\].
    pub max_yaw_error: f64,
    /// max |q_j - q_j*| per joint.
    pub max_joint_error: [f64; MAX_JOINTS],
    /// Start of the `after` window \[s\].
    pub after: f64,
    /// max |p - p*| from `after` on \[m\].
    pub max_position_error_after: Option<f64>,
    /// max f_c \[N\].
    pub max_f_c: f64,
    /// f_c at the last sample \[N\].
    pub final_f_c: f64,
    /// Error out of contact.
    pub free_flight: PhaseError,
    /// Error in contact.
    pub in_contact: PhaseError,
    /// Time in contact \[s\].
    pub time_in_contact: f64,
    /// Onsets.
    pub contact_onsets: u64,
    /// Releases.
    pub contact_releases: u64,
    /// First onset \[s\].
    pub first_contact_t: Option<f64>,
    /// |f_c - f_c*| in contact with a set point \[N\].
    pub force_error: PhaseError,
    /// Largest f_c within [`IMPACT_WINDOW`] of an onset \[N\].
    pub peak_impact_force: f64,
    /// Start of the final steady contact \[s\].
    pub steady_contact_since: Option<f64>,
    /// Fraction of samples each input was clamped.
    pub saturation_fraction: [f64; INPUTS],
    /// Time each input was clamped \[s\].
    pub saturation_seconds: [f64; INPUTS],
    /// First sample each input was clamped \[s\].
    pub saturation_first_t: [Option<f64>; INPUTS],
    /// Samples where the allocation left the least-squares thrusts.
    pub allocation_saturated_samples: u64,
    /// First control sample with the base below z = 0 \[s\].
    pub ground_crossed_t: Option<f64>,
    /// First control sample upside down (tilt > pi/2) \[s\].
    pub flipped_t: Option<f64>,
}

impl ContactTally for MetricsMr {
    fn tally(&mut self) -> (&mut u64, &mut u64, &mut Option<f64>, &mut f64) {
        (&mut self.contact_onsets, &mut self.contact_releases, &mut self.first_contact_t, &mut self.time_in_contact)
    }
}

impl MetricsMr {
    /// From the first onset to the final steady contact \[s\].
    pub fn time_to_steady_contact(&self) -> Option<f64> {
        Some(self.steady_contact_since? - self.first_contact_t?).map(|d| d.max(0.0))
    }
}

/// The monitor's counters.
#[derive(Clone, Debug, Default)]
pub struct MonitorMr {
    samples: [u64; INPUTS],
    steps: [u64; INPUTS],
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
            realism: Realism::default(),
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

impl RunFamily for Multirotor {
    type Motion = dyn PlaneMotion + Send + Sync;
    type Signal = dyn ReferenceSignalMr + Send + Sync;
    type Envelope = Limits3;
    type Metrics = MetricsMr;
    type Monitor = MonitorMr;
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
    fn initial_metrics(_prop1: f64, after: f64, first_contact_t: Option<f64>) -> MetricsMr {
        MetricsMr { after, first_contact_t, ..MetricsMr::default() }
    }
    fn monitor(
        mon: &mut MonitorMr,
        m: &mut MetricsMr,
        s: &SampleAt<'_, Self>,
        r: &ReferenceMr,
        c: &OutputMr,
        _u: &InputMr,
    ) {
        let (x, t) = (s.x, s.t);
        let p = x.fixed_rows::<3>(idx::P);
        let e = Vector3::new(p[0] - r.x.value, p[1] - r.y.value, p[2] - r.z.value).norm();
        let tilt = tilt_of(x);
        let yaw_e = wrap_pi(euler(x)[2] - r.yaw.value).abs();
        m.max_position_error = m.max_position_error.max(e);
        m.final_position_error = e;
        m.position_error.add(e);
        m.max_tilt = m.max_tilt.max(tilt);
        m.max_yaw_error = m.max_yaw_error.max(yaw_e);
        for (j, mx) in m.max_joint_error.iter_mut().enumerate() {
            *mx = mx.max((x[idx::JOINTS + j] - r.joints[j].value).abs());
        }
        if t >= m.after {
            m.max_position_error_after = Some(m.max_position_error_after.map_or(e, |v| v.max(e)));
        }
        if p[2] < 0.0 && m.ground_crossed_t.is_none() {
            m.ground_crossed_t = Some(t);
        }
        if tilt > core::f64::consts::FRAC_PI_2 && m.flipped_t.is_none() {
            m.flipped_t = Some(t);
        }
        if s.in_contact {
            m.in_contact.add(e);
        } else {
            m.free_flight.add(e);
        }
        m.max_f_c = m.max_f_c.max(s.f_c);
        m.final_f_c = s.f_c;
        for (i, sat) in c.saturated.iter().enumerate() {
            if *sat {
                mon.samples[i] += 1;
                mon.steps[i] += s.hold_steps;
                m.saturation_first_t[i].get_or_insert(t);
            }
        }
        if c.allocation_saturated {
            m.allocation_saturated_samples += 1;
        }
        let target = r.f_c.value;
        let error = (s.f_c - target).abs();
        if s.in_contact && target > 0.0 {
            m.force_error.add(error);
        }
        if s.in_contact && s.onset.is_some_and(|t0| t - t0 <= IMPACT_WINDOW) {
            m.peak_impact_force = m.peak_impact_force.max(s.f_c);
        }
        let (rel, abs) = STEADY_FORCE_BAND;
        let steady = s.in_contact && (target <= 0.0 || error <= (rel * target).max(abs));
        if !steady {
            m.steady_contact_since = None;
        } else if m.steady_contact_since.is_none() {
            m.steady_contact_since = Some(t);
        }
    }
    fn finish(mon: &MonitorMr, m: &mut MetricsMr, samples: u64, h: f64) {
        let n = samples.max(1) as f64;
        for i in 0..INPUTS {
            m.saturation_fraction[i] = mon.samples[i] as f64 / n;
            m.saturation_seconds[i] = mon.steps[i] as f64 * h;
        }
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
            contact: plant.contact_state(x),
            effector: plant.effector(x).0,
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
