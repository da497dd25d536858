//! The 3-D runner: the planar runner's design ([`crate::runner`]) for the 19-number state.
//!
//! [`Model3`] is everything constant during a run (the true plant, the controller, the actuator
//! ranges, the references, the realism configuration, the envelope and the timing; MuJoCo's
//! `mjModel`), [`SimData3`] the mutable part (`mjData`), [`step3`] advances one control period
//! and [`run_model3`] runs to the end. Time lives on the integration-step grid exactly as in the
//! plane: control samples at `t_k = k / rate` (zero-order hold between them, every command
//! clamped to [`ActuatorLimits3`]), output rows at `t_j = j / output_rate` plus a last row at
//! `t = duration` reporting the sample taken there; the contact force is part of the plant and
//! acts continuously, with onset and release located inside steps by the integrator on the
//! guard `+-indicator` (the plant's continuous contact indicator, > 0 iff in contact).
//!
//! The attitude is the stored quaternion; the plant reads R from it normalized, so the runner
//! does not renormalize it (the 3-D plant's docs: `aeroarm_core::spatial::model`).

use super::realism::{Actuators3, Disturbances3, Sensors3};
use super::scenario::{Limits3, Realism3, Scenario3};
use crate::integrate::{HybridSystem, Integrator, Stats, Switch};
use crate::realism::ForceSensor;
use crate::runner::{
    integration_stop, PhaseError, Recorder, RunError, Stepper, Stop, StopKind, IMPACT_WINDOW, STEADY_FORCE_BAND,
};
use crate::scenario::SimConfig;
use aeroarm_core::contact::{ContactLaw, ContactState, NormalForceLaw};
use aeroarm_core::control::Controller;
use aeroarm_core::family::Spatial;
use aeroarm_core::spatial::control::{ControlOutput3, Measurement3, ReferenceSample3};
use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::rotation::wrap_pi;
use aeroarm_core::spatial::{body_rates, idx3, q3, q_of, ActuatorLimits3, Coords3, Input3, Loads3, Params3, State3};
use nalgebra::Vector3;

/// A 3-D reference generator: values and derivatives of x*, y*, z*, yaw*, d_m*, d_l*, d_e* and
/// f_c* at any time. [`super::scenario::Reference3Spec`] (the file's signals) is one.
pub trait ReferenceSignal3 {
    /// The reference sample at time `t` \[s\].
    fn sample(&self, t: f64) -> ReferenceSample3;
    /// An upper bound on `|[dd_e*, dd_l*, dd_m*]|` over the run [m/s^2] for Prop. 1's bound
    /// (NaN, the default, when the generator cannot say).
    fn arm_accel_bound(&self) -> f64 {
        f64::NAN
    }
}

/// A prescribed translation of the wall plane: its point \[m\] and velocity [m/s] at time t \[s\]
/// (the normal stays). `at(t).1` must be the derivative of `at(t).0` (the force laws damp on the
/// relative velocity, friction acts on it) and both smooth between control samples.
pub trait PlaneMotion {
    /// `(point, velocity)` at `t`.
    fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>);
}

/// `plant` with its plane where `motion` puts it at time `t`; the plant as it is without one.
#[inline]
pub fn plant_at<L: NormalForceLaw>(plant: &Plant3<L>, motion: Option<&dyn PlaneMotion>, t: f64) -> Plant3<L> {
    match motion {
        None => *plant,
        Some(m) => {
            let (point, velocity) = m.at(t);
            plant.with_plane_at(point, velocity)
        }
    }
}

/// The 3-D plant with its input and external loads held (zero-order hold): the system the
/// integrator steps, `HybridSystem<19>`. The mode is "in contact"; the guard is the plant's
/// ([`Plant3::guard`]: its contact indicator, positive iff in contact, with the sign of the mode;
/// 1 without a wall), so that a zero crossing inside a step is an onset or a release located
/// there, as in the plane.
pub struct HeldInput3<'a, L = ContactLaw> {
    /// The plant (for a moving plane, evaluated with the plane where it is at each `t`).
    pub plant: &'a Plant3<L>,
    /// The held input.
    pub input: Input3,
    /// Held external loads; `None` when the run has no disturbance model.
    pub loads: Option<Loads3>,
    /// The plane's motion; `None` for a fixed plane.
    pub wall_motion: Option<&'a dyn PlaneMotion>,
}

impl<'a, L: NormalForceLaw> HeldInput3<'a, L> {
    /// The plant with `input` held, no external load and its plane fixed.
    pub fn new(plant: &'a Plant3<L>, input: Input3) -> Self {
        Self { plant, input, loads: None, wall_motion: None }
    }
}

impl<L: NormalForceLaw> HybridSystem<19> for HeldInput3<'_, L> {
    type Mode = bool;
    #[inline]
    fn derivative(&self, t: f64, x: &State3, in_contact: bool) -> State3 {
        let (u, loads) = (&self.input, self.loads.as_ref());
        match self.wall_motion {
            None => self.plant.derivative(x, u, in_contact, loads),
            Some(_) => plant_at(self.plant, self.wall_motion, t).derivative(x, u, in_contact, loads),
        }
    }
    #[inline]
    fn guard(&self, t: f64, x: &State3, in_contact: bool) -> f64 {
        match self.wall_motion {
            None => self.plant.guard(x, in_contact),
            Some(_) => plant_at(self.plant, self.wall_motion, t).guard(x, in_contact),
        }
    }
    #[inline]
    fn switch(&self, _t: f64, x: &State3, in_contact: bool) -> (bool, State3) {
        (!in_contact, *x)
    }
}

/// One output row of a 3-D run. Its columns (names, units, accessors) are
/// `aeroarm_io::columns3::COLUMNS3`.
#[derive(Clone, Copy, Debug)]
pub struct Row3 {
    /// Time \[s\].
    pub t: f64,
    /// The integrated state (19 numbers).
    pub state: State3,
    /// File coordinates q of the state (ZYX Euler angles).
    pub q: Coords3,
    /// Their time derivatives (Euler rates).
    pub q_dot: Coords3,
    /// Body rates omega [rad/s].
    pub omega: Vector3<f64>,
    /// References at t.
    pub reference: ReferenceSample3,
    /// The latest control sample (commanded and clamped inputs, attitude reference, v_c).
    pub control: ControlOutput3,
    /// The input applied to the plant at t (the clamped command, through the actuator dynamics).
    pub applied: Input3,
    /// What the controller measured at its latest sample.
    pub measured: Measurement3,
    /// The measured state's file coordinates (q, then q_dot).
    pub measured_q: (Coords3, Coords3),
    /// External (disturbance) loads acting at t \[N\].
    pub external: Loads3,
    /// Tangential friction force on the end effector, inertial \[N\].
    pub friction: Vector3<f64>,
    /// Contact quantities at t (penetration along the normal, its rate, f_c, active).
    pub contact: ContactState,
    /// End-effector position p_e \[m\].
    pub effector: Vector3<f64>,
    /// The wall's point at t \[m\] (NaN without a wall).
    pub wall_point: Vector3<f64>,
    /// The wall's unit normal (NaN without a wall).
    pub wall_normal: Vector3<f64>,
}

/// 3-D rows kept in memory (tests, small runs).
#[derive(Default)]
pub struct MemoryRecorder3 {
    /// The rows.
    pub rows: Vec<Row3>,
}

impl Recorder<Row3> for MemoryRecorder3 {
    fn record(&mut self, row: &Row3) -> std::io::Result<()> {
        self.rows.push(*row);
        Ok(())
    }
}

/// Metrics of a 3-D run, accumulated at every control sample (contact time from the located
/// switches). Errors are Euclidean norms in 3-D; the arm force is `|[f_e, f_l, f_m]|`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metrics3 {
    /// max |p - p*| \[m\].
    pub max_position_error: f64,
    /// |p - p*| at the last control sample \[m\].
    pub final_position_error: f64,
    /// max tilt, the angle between z_b and z \[rad\].
    pub max_tilt: f64,
    /// max |yaw - yaw*| (wrapped to (-pi, pi]) \[rad\].
    pub max_yaw_error: f64,
    /// |yaw - yaw*| at the last control sample \[rad\].
    pub final_yaw_error: f64,
    /// max |d - d*| per joint `[d_m, d_l, d_e]` \[m\].
    pub max_joint_error: [f64; 3],
    /// Start of the `after` window \[s\] (the `*_after` metrics leave out what happens before).
    pub after: f64,
    /// max |p - p*| from `after` on \[m\]; `None` when the run ended before `after`.
    pub max_position_error_after: Option<f64>,
    /// max tilt from `after` on \[rad\].
    pub max_tilt_after: Option<f64>,
    /// max |yaw - yaw*| from `after` on \[rad\].
    pub max_yaw_error_after: Option<f64>,
    /// max |d - d*| per joint from `after` on \[m\].
    pub max_joint_error_after: Option<[f64; 3]>,
    /// max |f_m|, |f_l|, |f_e| applied \[N\].
    pub max_abs_arm: [f64; 3],
    /// max |[f_e, f_l, f_m]| applied \[N\].
    pub max_arm_force: f64,
    /// max |[f_e, f_l, f_m]| commanded before clamping \[N\].
    pub max_arm_force_commanded: f64,
    /// Prop. 1's bound on |[f_e, f_l, f_m]| for this run's gains and references \[N\] (NaN when the
    /// law has none).
    pub prop1_force_bound: f64,
    /// max f_c over the control samples \[N\].
    pub max_f_c: f64,
    /// f_c at the last control sample \[N\].
    pub final_f_c: f64,
    /// Position error out of contact (max, RMS).
    pub free_flight: PhaseError,
    /// Position error in contact (max, RMS).
    pub in_contact: PhaseError,
    /// Time in contact \[s\] (from the located switches).
    pub time_in_contact: f64,
    /// Contact onsets.
    pub contact_onsets: u64,
    /// Contact releases.
    pub contact_releases: u64,
    /// First contact onset \[s\] (0 when the run starts in contact).
    pub first_contact_t: Option<f64>,
    /// |f_c - f_c*| in contact where a set point is given (f_c* > 0) \[N\].
    pub force_error: PhaseError,
    /// Largest f_c within [`IMPACT_WINDOW`] of an onset \[N\].
    pub peak_impact_force: f64,
    /// Start of the final stretch of steady contact \[s\] (as the planar metric).
    pub steady_contact_since: Option<f64>,
    /// `∫ |f_e d_e_dot| + |f_l d_l_dot| + |f_m d_m_dot| dt` over the control samples \[J\].
    pub arm_energy: f64,
    /// Fraction of the control samples each input `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` was
    /// clamped.
    pub saturation_fraction: [f64; 7],
    /// Time each input was clamped \[s\].
    pub saturation_seconds: [f64; 7],
    /// First control sample at which each input was clamped \[s\].
    pub saturation_first_t: [Option<f64>; 7],
    /// Samples where the 3-D assumption (15) failed (|v_c| = 0 or the root s = 0).
    pub assumption_15_violations: u64,
    /// First such sample \[s\].
    pub assumption_15_first_t: Option<f64>,
    /// Samples where |v_c|^2 < f_e^2 + f_l^2 (the root clipped at zero; paper law).
    pub vc_below_arm_samples: u64,
    /// First such sample \[s\].
    pub vc_below_arm_first_t: Option<f64>,
    /// Largest |[f_e, f_l]| - |v_c| over those samples \[N\].
    pub vc_below_arm_max_excess: f64,
    /// First control sample with the UAV below z = 0 \[s\] (always monitored).
    pub ground_crossed_t: Option<f64>,
    /// z at that sample \[m\].
    pub ground_crossed_z: Option<f64>,
    /// First control sample with a tilt > pi/2 (upside down) \[s\] (always monitored).
    pub flipped_t: Option<f64>,
    /// The tilt at that sample \[rad\].
    pub flipped_tilt: Option<f64>,
}

impl Metrics3 {
    /// `max |[f_e, f_l, f_m]|` applied over Prop. 1's bound.
    pub fn prop1_ratio(&self) -> f64 {
        self.max_arm_force / self.prop1_force_bound
    }
    /// `max |[f_e, f_l, f_m]|` commanded over Prop. 1's bound.
    pub fn prop1_ratio_commanded(&self) -> f64 {
        self.max_arm_force_commanded / self.prop1_force_bound
    }
    /// Whether the commanded arm forces stayed within Prop. 1's bound (1e-12 relative slack).
    pub fn prop1_bound_held(&self) -> bool {
        self.max_arm_force_commanded <= self.prop1_force_bound * (1.0 + 1e-12)
    }
    /// From the first onset to the start of the final stretch of steady contact \[s\].
    pub fn time_to_steady_contact(&self) -> Option<f64> {
        Some(self.steady_contact_since? - self.first_contact_t?).map(|d| d.max(0.0))
    }
}

/// Result of a completed 3-D run.
#[derive(Clone, Debug)]
pub struct RunReport3 {
    /// Control samples taken.
    pub samples: u64,
    /// Rows recorded.
    pub rows: u64,
    /// Integration work.
    pub stats: Stats,
    /// Metrics.
    pub metrics: Metrics3,
    /// Final state.
    pub final_state: State3,
    /// Final contact mode.
    pub final_in_contact: bool,
    /// Why the run ended before `duration`, if it did.
    pub stop: Option<Stop>,
    /// Simulated time reached \[s\].
    pub t_end: f64,
}

/// The tilt of a state: the angle between the thrust axis z_b and the inertial z \[rad\],
/// `2 atan2(|[q_x, q_y]|, |[q_w, q_z]|)` of the attitude quaternion (in the x-z plane: |pitch|).
#[inline]
pub fn tilt_of(x: &State3) -> f64 {
    let q = |i: usize| x[idx3::QUAT + i];
    2.0 * q(1).hypot(q(2)).atan2(q(0).hypot(q(3)))
}

/// Check the envelope of [`Limits3`] at a state.
fn envelope_violation3(lim: &Limits3, x: &State3, t: f64) -> Option<Stop> {
    let stop = |kind, reason: String| Some(Stop { kind, t, reason });
    let z = x[idx3::P + 2];
    if let Some(g) = lim.ground_z {
        if z < g {
            return stop(StopKind::Crashed, format!("UAV below the ground: z = {z:.6} m < limits.ground_z = {g} m"));
        }
    }
    if let Some(mt) = lim.max_tilt {
        let tilt = tilt_of(x);
        if tilt > mt {
            return stop(
                StopKind::Limit,
                format!("tilt (angle between z_b and z) = {tilt:.6} rad > limits.max_tilt = {mt} rad"),
            );
        }
    }
    for (name, i, r) in [("d_m", idx3::D_M, lim.d_m), ("d_l", idx3::D_L, lim.d_l), ("d_e", idx3::D_E, lim.d_e)] {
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

/// Everything constant during a 3-D run (see the module docs). `C` is any
/// `Controller<Spatial>`: [`Scenario3::model`] builds the file's shipped law;
/// [`Model3::with_controller`] swaps in another.
pub struct Model3<C: Controller<Spatial>, L: NormalForceLaw = ContactLaw> {
    /// The true plant (its plane at t = 0 for a moving plane).
    pub plant: Plant3<L>,
    /// The plane's motion (`contact.wall_point` with signals, or any [`PlaneMotion`]); `None`:
    /// the plane stays.
    pub wall_motion: Option<Box<dyn PlaneMotion + Send + Sync>>,
    /// The parameters the controller was designed with.
    pub nominal: Params3,
    /// The control law.
    pub controller: C,
    /// Actuator ranges every command is clamped to (the runner clamps, not the law).
    pub actuator_limits: ActuatorLimits3,
    /// The references.
    pub reference: Box<dyn ReferenceSignal3 + Send + Sync>,
    /// Controller rate \[Hz\].
    pub rate: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// Initial state.
    pub initial: State3,
    /// Timing on the integration-step grid.
    pub sim: SimConfig,
    /// The envelope.
    pub envelope: Limits3,
    /// Realism models as configured (their run state is in [`SimData3`]).
    pub realism: Realism3,
    /// Start of the metrics' `after` window \[s\].
    pub metrics_after: f64,
}

impl<C: Controller<Spatial>, L: NormalForceLaw> Model3<C, L> {
    /// The same model with another control law.
    pub fn with_controller<D: Controller<Spatial>>(self, controller: D) -> Model3<D, L> {
        Model3 {
            plant: self.plant,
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
        }
    }

    /// The same model with the plane translating as `motion` says (the plant's plane set to
    /// where it is at t = 0).
    pub fn with_wall_motion(mut self, motion: impl PlaneMotion + Send + Sync + 'static) -> Self {
        self.wall_motion = Some(Box::new(motion));
        self.plant = self.plant_at(0.0);
        self
    }

    /// The same model with other references.
    pub fn with_reference(mut self, reference: impl ReferenceSignal3 + Send + Sync + 'static) -> Self {
        self.reference = Box::new(reference);
        self
    }

    /// The true plant with the plane where it is at time `t` \[s\].
    #[inline]
    pub fn plant_at(&self, t: f64) -> Plant3<L> {
        plant_at(&self.plant, self.motion(), t)
    }

    #[inline]
    fn motion(&self) -> Option<&dyn PlaneMotion> {
        self.wall_motion.as_deref().map(|m| m as &dyn PlaneMotion)
    }
}

/// The mutable part of a 3-D run (time, state, contact mode, the controller's memory, the held
/// input, the realism models' state, the integrator's state and the metrics).
#[derive(Clone, Debug)]
pub struct SimData3<M> {
    /// Grid step index: the time is `n * sim.step`.
    pub n: u64,
    /// Plant state at grid step `n`.
    pub state: State3,
    /// Contact mode at grid step `n`.
    pub in_contact: bool,
    /// The controller's memory.
    pub memory: M,
    /// The latest control sample (clamped).
    pub control: ControlOutput3,
    /// The input applied to the plant.
    pub applied: Input3,
    /// What the controller measured at its latest sample.
    pub measured: Measurement3,
    /// External loads held since the latest sample \[N\].
    pub external: Loads3,
    /// Control samples taken.
    pub samples: u64,
    /// Rows recorded.
    pub rows: u64,
    /// Integration work so far.
    pub stats: Stats,
    /// Metrics so far (finalized when the run ends).
    pub metrics: Metrics3,
    /// Why the run stopped early, once it has.
    pub stop: Option<Stop>,
    /// Whether the run is over.
    pub done: bool,
    /// Simulated time reached when the run ended \[s\].
    pub t_end: f64,
    sensors: Option<Sensors3>,
    force_sensor: Option<ForceSensor>,
    actuators: Option<Actuators3>,
    disturbances: Option<Disturbances3>,
    stepper: Stepper,
    saturation: Monitor3,
    contact_since: Option<f64>,
}

impl<M> SimData3<M> {
    /// Simulated time \[s\] (the sample time `k / rate` at a control sample, `n h` elsewhere).
    pub fn t<C: Controller<Spatial, Memory = M>, L: NormalForceLaw>(&self, model: &Model3<C, L>) -> f64 {
        let spc = model.sim.steps_per_control;
        if self.n.is_multiple_of(spc) {
            (self.n / spc) as f64 / model.rate
        } else {
            self.n as f64 * model.sim.step
        }
    }

    /// The report of the run so far (complete once `done`).
    pub fn report(&self) -> RunReport3 {
        RunReport3 {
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

impl<M: Clone + core::fmt::Debug> SimData3<M> {
    /// The start of a run of `model`: the initial state, the controller's initial memory, the
    /// realism models freshly seeded.
    pub fn new<C: Controller<Spatial, Memory = M>, L: NormalForceLaw>(model: &Model3<C, L>) -> Self {
        let x = model.initial;
        let plant0 = model.plant_at(0.0);
        let in_contact = plant0.wall.exists() && plant0.contact_mode(&x);
        let bound = model.controller.arm_force_bound(model.reference.arm_accel_bound()).unwrap_or(f64::NAN);
        SimData3 {
            n: 0,
            state: x,
            in_contact,
            memory: model.controller.init(),
            control: ControlOutput3::default(),
            applied: Input3::default(),
            measured: Measurement3 { state: x, contact_force: plant0.contact_state(&x).force },
            external: Loads3::ZERO,
            samples: 0,
            rows: 0,
            stats: Stats::default(),
            metrics: Metrics3 {
                prop1_force_bound: bound,
                after: model.metrics_after,
                first_contact_t: in_contact.then_some(0.0),
                ..Metrics3::default()
            },
            stop: envelope_violation3(&model.envelope, &x, 0.0),
            done: false,
            t_end: model.duration,
            sensors: model.realism.sensors.clone(),
            force_sensor: model.realism.force_sensor.clone(),
            actuators: model.realism.actuators.clone(),
            disturbances: model.realism.disturbances.clone(),
            stepper: Stepper::new(&model.sim, model.duration),
            saturation: Monitor3::default(),
            contact_since: if in_contact { Some(0.0) } else { None },
        }
    }
}

/// Advance a 3-D run by one control period (the planar [`crate::runner::step`], step for step):
/// take the control sample at the current grid point, clamp it, apply it through the actuator
/// model, record the rows inside the period, integrate to the next sample. A sample at
/// `t = duration` is a period of its own. At the end of the run it finalizes the metrics and
/// sets `data.done`; further calls do nothing.
pub fn step3<C: Controller<Spatial>, L: NormalForceLaw>(
    model: &Model3<C, L>,
    data: &mut SimData3<C::Memory>,
    rec: &mut dyn Recorder<Row3>,
) -> Result<(), RunError> {
    let sim = &model.sim;
    let h = sim.step;
    while !data.done {
        let n = data.n;
        if n.is_multiple_of(sim.steps_per_control) {
            let k = n / sim.steps_per_control;
            let t_k = k as f64 / model.rate;
            let r = model.reference.sample(t_k);
            let f_c = model.plant_at(t_k).contact_state(&data.state).force;
            let state = match &mut data.sensors {
                Some(s) => s.measure(&data.state),
                None => data.state,
            };
            let force = match &mut data.force_sensor {
                Some(s) => s.measure(f_c, 1.0 / model.rate),
                None => f_c,
            };
            data.measured = Measurement3 { state, contact_force: force };
            let mut control = model.controller.update(&mut data.memory, t_k, &data.measured, &r);
            control.clamp_to(&model.actuator_limits);
            data.control = control;
            if let Some(d) = &mut data.disturbances {
                data.external = d.sample(t_k);
            }
            data.applied = match &data.actuators {
                Some(a) => a.output(&data.control.input),
                None => data.control.input,
            };
            data.samples += 1;
            let hold = ((k + 1) * sim.steps_per_control).min(sim.steps) - n;
            let sample = Sample3 { t: t_k, hold_steps: hold, h, x: &data.state, in_contact: data.in_contact, f_c };
            data.saturation.accumulate(
                &mut data.metrics,
                &sample,
                &r,
                &data.control,
                &data.applied,
                data.contact_since,
            );
        }
        let output_now = n.is_multiple_of(sim.steps_per_output);
        if output_now || n == sim.steps || data.stop.is_some() {
            let t = match &data.stop {
                Some(s) => s.t,
                None if output_now => (n / sim.steps_per_output) as f64 / sim.output_rate,
                None => model.duration,
            };
            let plant_t = model.plant_at(t);
            let row = Row3 {
                measured: data.measured,
                measured_q: {
                    let (q, qd) = q_of(&data.measured.state);
                    (q.add_scalar(0.0), qd.add_scalar(0.0))
                },
                external: data.external,
                applied: data.applied,
                ..make_row3(&plant_t, &*model.reference, t, &data.state, data.in_contact, &data.control)
            };
            rec.record(&row)?;
            data.rows += 1;
        }
        if let Some(s) = &data.stop {
            data.t_end = s.t;
            finish3(data, h);
            break;
        }
        if n >= sim.steps {
            finish3(data, h);
            break;
        }
        let next_c = (n / sim.steps_per_control + 1) * sim.steps_per_control;
        let next_o = (n / sim.steps_per_output + 1) * sim.steps_per_output;
        let mut n1 = next_c.min(next_o).min(sim.steps);
        if data.actuators.is_some() {
            // actuator dynamics advance on the step grid: the applied input is held per step
            n1 = n + 1;
        }
        let sys = HeldInput3 {
            plant: &model.plant,
            input: data.applied,
            loads: data.disturbances.as_ref().map(|_| data.external),
            wall_motion: model.motion(),
        };
        let metrics = &mut data.metrics;
        let contact_since = &mut data.contact_since;
        let mut on_switch = |s: Switch<bool>| {
            if s.to {
                metrics.contact_onsets += 1;
                metrics.first_contact_t.get_or_insert(s.t);
                *contact_since = Some(s.t);
            } else {
                metrics.contact_releases += 1;
                if let Some(t0) = contact_since.take() {
                    metrics.time_in_contact += s.t - t0;
                }
            }
        };
        let advanced = data.stepper.advance(
            &sys,
            n as f64 * h,
            n1 as f64 * h,
            &mut data.state,
            &mut data.in_contact,
            &mut on_switch,
        );
        match advanced {
            Ok(st) => data.stats += st,
            Err(e) => {
                let s = integration_stop(e);
                data.t_end = s.t;
                data.stop = Some(s);
                finish3(data, h);
                break;
            }
        }
        if let Some(a) = &mut data.actuators {
            data.applied = a.step(&data.control.input, h);
        }
        data.n = n1;
        data.stop = envelope_violation3(&model.envelope, &data.state, n1 as f64 * h);
        if n1.is_multiple_of(sim.steps_per_control) {
            break;
        }
    }
    Ok(())
}

fn finish3<M>(data: &mut SimData3<M>, h: f64) {
    data.done = true;
    if let Some(t0) = data.contact_since.take() {
        data.metrics.time_in_contact += data.t_end - t0;
    }
    let samples = data.samples.max(1) as f64;
    for i in 0..7 {
        data.metrics.saturation_fraction[i] = data.saturation.samples[i] as f64 / samples;
        data.metrics.saturation_seconds[i] = data.saturation.steps[i] as f64 * h;
    }
}

/// Run a 3-D scenario with the controller its file names, sending rows to `rec` and progress
/// (fraction of simulated time) to `progress`. Reads no clock.
pub fn run3(
    scn: &Scenario3,
    rec: &mut dyn Recorder<Row3>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport3, RunError> {
    run_model3(&scn.model(), rec, progress)
}

/// Run any [`Model3`] to its end: [`step3`] until done.
pub fn run_model3<C: Controller<Spatial>, L: NormalForceLaw>(
    model: &Model3<C, L>,
    rec: &mut dyn Recorder<Row3>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport3, RunError> {
    let mut data = SimData3::new(model);
    let steps = model.sim.steps.max(1);
    let every = (steps / 100).max(1);
    let mut next = every;
    while !data.done {
        step3(model, &mut data, rec)?;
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

/// A row at `t` from the plant with its plane at `t` (the realism fields are the caller's).
fn make_row3<L: NormalForceLaw>(
    plant: &Plant3<L>,
    reference: &dyn ReferenceSignal3,
    t: f64,
    x: &State3,
    in_contact: bool,
    control: &ControlOutput3,
) -> Row3 {
    // `+ 0.0` writes a negative zero (pitch = asin(-0) of a level attitude) as 0
    let (q, q_dot) = q_of(x);
    let (q, q_dot) = (q.add_scalar(0.0), q_dot.add_scalar(0.0));
    let (wall_point, wall_normal) = if plant.wall.exists() {
        (plant.wall.point, plant.wall.normal)
    } else {
        (Vector3::repeat(f64::NAN), Vector3::repeat(f64::NAN))
    };
    Row3 {
        t,
        state: *x,
        q,
        q_dot,
        omega: body_rates(x).add_scalar(0.0),
        reference: reference.sample(t),
        control: *control,
        applied: control.input,
        measured: Measurement3 { state: *x, contact_force: f64::NAN },
        measured_q: (q, q_dot),
        external: Loads3::ZERO,
        friction: plant.friction_force(x, in_contact),
        contact: plant.contact_state(x),
        effector: plant.effector(x).0,
        wall_point,
        wall_normal,
    }
}

/// What one control sample monitors: time, how many grid steps it is held, the step, the true
/// state, the contact mode and the true contact force.
struct Sample3<'a> {
    t: f64,
    hold_steps: u64,
    h: f64,
    x: &'a State3,
    in_contact: bool,
    f_c: f64,
}

/// The run's monitor: every metric at every control sample; saturation counters per input.
#[derive(Clone, Debug, Default)]
struct Monitor3 {
    samples: [u64; 7],
    steps: [u64; 7],
}

impl Monitor3 {
    fn accumulate(
        &mut self,
        m: &mut Metrics3,
        s: &Sample3,
        r: &ReferenceSample3,
        c: &ControlOutput3,
        u: &Input3,
        onset: Option<f64>,
    ) {
        let (x, t) = (s.x, s.t);
        let p = x.fixed_rows::<3>(idx3::P);
        let e = Vector3::new(p[0] - r.x.value, p[1] - r.y.value, p[2] - r.z.value).norm();
        let tilt = tilt_of(x);
        let (q, _) = q_of(x);
        let yaw_e = wrap_pi(q[q3::YAW] - r.yaw.value).abs();
        let je = [
            (x[idx3::D_M] - r.d_m.value).abs(),
            (x[idx3::D_L] - r.d_l.value).abs(),
            (x[idx3::D_E] - r.d_e.value).abs(),
        ];
        m.max_position_error = m.max_position_error.max(e);
        m.final_position_error = e;
        m.max_tilt = m.max_tilt.max(tilt);
        m.max_yaw_error = m.max_yaw_error.max(yaw_e);
        m.final_yaw_error = yaw_e;
        for (mx, e) in m.max_joint_error.iter_mut().zip(je) {
            *mx = mx.max(e);
        }
        if p[2] < 0.0 && m.ground_crossed_t.is_none() {
            m.ground_crossed_t = Some(t);
            m.ground_crossed_z = Some(p[2]);
        }
        if tilt > core::f64::consts::FRAC_PI_2 && m.flipped_t.is_none() {
            m.flipped_t = Some(t);
            m.flipped_tilt = Some(tilt);
        }
        if t >= m.after {
            let up = |v: Option<f64>, x: f64| Some(v.map_or(x, |v| v.max(x)));
            m.max_position_error_after = up(m.max_position_error_after, e);
            m.max_tilt_after = up(m.max_tilt_after, tilt);
            m.max_yaw_error_after = up(m.max_yaw_error_after, yaw_e);
            let mut j = m.max_joint_error_after.unwrap_or([0.0; 3]);
            for (mx, e) in j.iter_mut().zip(je) {
                *mx = mx.max(e);
            }
            m.max_joint_error_after = Some(j);
        }
        if s.in_contact {
            m.in_contact.add(e);
        } else {
            m.free_flight.add(e);
        }
        m.max_f_c = m.max_f_c.max(s.f_c);
        m.final_f_c = s.f_c;
        for (mx, v) in m.max_abs_arm.iter_mut().zip([u.f_m, u.f_l, u.f_e]) {
            *mx = mx.max(v.abs());
        }
        let norm3 = |a: f64, b: f64, c: f64| a.hypot(b).hypot(c);
        m.max_arm_force = m.max_arm_force.max(norm3(u.f_e, u.f_l, u.f_m));
        let cm = &c.commanded;
        m.max_arm_force_commanded = m.max_arm_force_commanded.max(norm3(cm.f_e, cm.f_l, cm.f_m));
        for (i, sat) in c.saturated.iter().enumerate() {
            if *sat {
                self.samples[i] += 1;
                self.steps[i] += s.hold_steps;
                m.saturation_first_t[i].get_or_insert(t);
            }
        }
        if c.assumption_15_violated {
            m.assumption_15_violations += 1;
            m.assumption_15_first_t.get_or_insert(t);
        }
        if c.vc_below_arm {
            m.vc_below_arm_samples += 1;
            m.vc_below_arm_first_t.get_or_insert(t);
            let excess = c.input.f_e.hypot(c.input.f_l) - norm3(c.v_c[0], c.v_c[1], c.v_c[2]);
            m.vc_below_arm_max_excess = m.vc_below_arm_max_excess.max(excess);
        }
        // interaction: force error, impact, steady contact, arm energy
        let target = r.f_c.value;
        let error = (s.f_c - target).abs();
        if s.in_contact && target > 0.0 {
            m.force_error.add(error);
        }
        if s.in_contact && onset.is_some_and(|t0| t - t0 <= IMPACT_WINDOW) {
            m.peak_impact_force = m.peak_impact_force.max(s.f_c);
        }
        let (rel, abs) = STEADY_FORCE_BAND;
        let steady = s.in_contact && (target <= 0.0 || error <= (rel * target).max(abs));
        if !steady {
            m.steady_contact_since = None;
        } else if m.steady_contact_since.is_none() {
            m.steady_contact_since = Some(t);
        }
        let rates = x.fixed_rows::<3>(idx3::JOINT_RATES);
        let hold = s.hold_steps as f64 * s.h;
        m.arm_energy += hold * ((u.f_m * rates[0]).abs() + (u.f_l * rates[1]).abs() + (u.f_e * rates[2]).abs());
    }
}

impl Scenario3 {
    /// The true plant: parameters and the plane at t = 0.
    pub fn plant(&self) -> Plant3 {
        Plant3 { params: self.params, wall: self.wall }
    }

    /// The scenario as a [`Model3`] with the controller its file names.
    pub fn model(&self) -> Model3<aeroarm_core::spatial::control::ShippedController3> {
        Model3 {
            plant: self.plant(),
            wall_motion: self.contact.wall_motion().map(|m| Box::new(m) as Box<dyn PlaneMotion + Send + Sync>),
            nominal: self.nominal,
            controller: self.controller(),
            actuator_limits: self.actuator_limits,
            reference: Box::new(self.reference.clone()),
            rate: self.rate,
            duration: self.duration,
            initial: self.initial,
            sim: self.sim,
            envelope: self.limits,
            realism: self.realism.clone(),
            metrics_after: 0.0,
        }
    }
}
