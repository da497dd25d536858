//! The 3-D family in the one runner ([`crate::runner`]): its rows, metrics, monitor, envelope,
//! wall motion and references, as the [`RunFamily`] implementation of [`Spatial`].
//!
//! [`Model3`] (`Model<Spatial, ..>`) is everything constant during a run (the true plant, the
//! controller, the actuator ranges, the references, the realism configuration, the envelope and
//! the timing; MuJoCo's `mjModel`), [`SimData3`] the mutable part (`mjData`),
//! [`crate::runner::step`] advances one control period and [`crate::runner::run_model`] runs to
//! the end, for this family as for the planar one. Time lives on the integration-step grid
//! exactly as in the plane: control samples at `t_k = k / rate` (zero-order hold between them, every command
//! clamped to `ActuatorLimits3`), output rows at `t_j = j / output_rate` plus a last row at
//! `t = duration` reporting the sample taken there; the contact force is part of the plant and
//! acts continuously, with onset and release located inside steps by the integrator on the
//! guard `+-indicator` (the plant's continuous contact indicator, > 0 iff in contact).
//!
//! The attitude is the stored quaternion; the plant reads R from it normalized, so the runner
//! does not renormalize it (the 3-D plant's docs: `aeroarm_core::spatial::model`).

use super::scenario::{Limits3, PlanePath, Reference3Spec, Scenario3};
use crate::engine::{ContactTally, EffectorContact, RowAt, RunFamily, SampleAt};
use crate::integrate::{IntegrationError, Integrator, Stats, Switch};
use crate::runner::{
    run_model, CommonMetrics, Held, Model, Observed, Recorder, RunError, RunReport, SaturationCounts, SimData, Stepper,
    Stop, StopKind,
};
use aeroarm_core::contact::{ContactLaw, NormalForceLaw};
use aeroarm_core::control::Controller;
use aeroarm_core::family::Spatial;
use aeroarm_core::spatial::control::{ControlOutput3, Measurement3, ReferenceSample3};
use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::rotation::wrap_pi;
use aeroarm_core::spatial::{body_rates, idx3, q3, q_of, Coords3, Input3, Loads3, State3};
use aeroarm_core::stops::{JointStops, StopMode};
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

/// The file's wall path ([`PlanePath`], `contact.wall_point` as signals) as a plane motion:
/// written here, beside the trait, so that the loader does not depend on the runner.
impl PlaneMotion for PlanePath {
    #[inline]
    fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        PlanePath::at(self, t)
    }
}

/// The file's signals ([`Reference3Spec`]) as a reference generator (beside the trait, as above).
impl ReferenceSignal3 for Reference3Spec {
    #[inline]
    fn sample(&self, t: f64) -> ReferenceSample3 {
        ReferenceSample3 {
            x: self.x.signal().sample(t),
            y: self.y.signal().sample(t),
            z: self.z.signal().sample(t),
            yaw: self.yaw.signal().sample(t),
            d_m: self.d_m.signal().sample(t),
            d_l: self.d_l.signal().sample(t),
            d_e: self.d_e.signal().sample(t),
            f_c: self.f_c.signal().sample(t),
        }
    }

    /// `|[max |dd_e*|, max |dd_l*|, max |dd_m*|]|`: in the plane (d_l* constant) the planar
    /// `hypot(max |dd_e*|, max |dd_m*|)`.
    fn arm_accel_bound(&self) -> f64 {
        let [e, l, m] = [&self.d_e, &self.d_l, &self.d_m].map(|s| s.signal().max_abs_d2());
        e.hypot(l).hypot(m)
    }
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

/// The 3-D plant with its input and external loads held: the one [`Held`] system of the
/// runner, `HybridSystem<19>`. The guard is the plant's ([`Plant3::guard`]: its contact
/// indicator, positive iff in contact, with the sign of the mode; 1 without a wall), so that a
/// zero crossing inside a step is an onset or a release located there, as in the plane.
pub type HeldInput3<'a, L = ContactLaw> = Held<'a, Spatial, L>;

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
    /// The wall, the contact and the end effector p_e at t (read through: `row.contact`,
    /// `row.effector`, ...).
    pub at_wall: EffectorContact,
}

impl core::ops::Deref for Row3 {
    type Target = EffectorContact;
    #[inline]
    fn deref(&self) -> &EffectorContact {
        &self.at_wall
    }
}

/// 3-D rows kept in memory (tests, small runs): the one [`crate::runner::MemoryRecorder`].
pub type MemoryRecorder3 = crate::runner::MemoryRecorder<Row3>;

/// Metrics of a 3-D run: the [`CommonMetrics`] of its seven inputs `[T, F_x, F_y, tau_z, f_m,
/// f_l, f_e]` (`common`, read through; errors are Euclidean norms in 3-D, the arm force is
/// `|[f_e, f_l, f_m]|`) and the 3-D family's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metrics3 {
    /// What every family keeps.
    pub common: CommonMetrics<7>,
    /// max tilt, the angle between z_b and z \[rad\].
    pub max_tilt: f64,
    /// max |yaw - yaw*| (wrapped to (-pi, pi]) \[rad\].
    pub max_yaw_error: f64,
    /// |yaw - yaw*| at the last control sample \[rad\].
    pub final_yaw_error: f64,
    /// max |d - d*| per joint `[d_m, d_l, d_e]` \[m\].
    pub max_joint_error: [f64; 3],
    /// max tilt from `after` on \[rad\].
    pub max_tilt_after: Option<f64>,
    /// max |yaw - yaw*| from `after` on \[rad\].
    pub max_yaw_error_after: Option<f64>,
    /// max |d - d*| per joint from `after` on \[m\].
    pub max_joint_error_after: Option<[f64; 3]>,
    /// max |f_m|, |f_l|, |f_e| applied \[N\].
    pub max_abs_arm: [f64; 3],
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

crate::runner::reads_through_common!(Metrics3, 7);

/// Result of a completed 3-D run.
pub type RunReport3 = RunReport<Spatial>;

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

/// Everything constant during a 3-D run (see the module docs): the runner's one [`Model`].
/// `C` is any `Controller<Spatial>`: [`Scenario3::model`] builds the file's shipped law;
/// [`Model::with_controller`] swaps in another.
pub type Model3<C, L = ContactLaw> = Model<Spatial, C, L>;

/// The mutable part of a 3-D run: the runner's one [`SimData`].
pub type SimData3<M> = SimData<Spatial, M>;

impl<C: Controller<Spatial>, L: NormalForceLaw> Model<Spatial, C, L> {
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
}

/// Run a 3-D scenario with the controller its file names, sending rows to `rec` and progress
/// (fraction of simulated time) to `progress`. Reads no clock.
pub fn run3(
    scn: &Scenario3,
    rec: &mut dyn Recorder<Row3>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport3, RunError> {
    run_model(&scn.model(), rec, progress)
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
        at_wall: EffectorContact::new(
            &plant.wall,
            plant.friction_force(x, in_contact),
            plant.contact_state(x),
            plant.effector(x).0,
        ),
    }
}

/// The 3-D family's part of the monitor at one control sample (the common part is
/// [`CommonMetrics::observe`]): tilt, heading and joint errors, the arm's components, the
/// clipped root, the ground and a flip.
#[inline]
fn spatial_part(m: &mut Metrics3, s: &SampleAt<'_, Spatial>, r: &ReferenceSample3, c: &ControlOutput3, u: &Input3) {
    let (x, t) = (s.x, s.t);
    let p = x.fixed_rows::<3>(idx3::P);
    let tilt = tilt_of(x);
    let (q, _) = q_of(x);
    let yaw_e = wrap_pi(q[q3::YAW] - r.yaw.value).abs();
    let je =
        [(x[idx3::D_M] - r.d_m.value).abs(), (x[idx3::D_L] - r.d_l.value).abs(), (x[idx3::D_E] - r.d_e.value).abs()];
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
        m.max_tilt_after = up(m.max_tilt_after, tilt);
        m.max_yaw_error_after = up(m.max_yaw_error_after, yaw_e);
        let mut j = m.max_joint_error_after.unwrap_or([0.0; 3]);
        for (mx, e) in j.iter_mut().zip(je) {
            *mx = mx.max(e);
        }
        m.max_joint_error_after = Some(j);
    }
    for (mx, v) in m.max_abs_arm.iter_mut().zip([u.f_m, u.f_l, u.f_e]) {
        *mx = mx.max(v.abs());
    }
    if c.vc_below_arm {
        m.vc_below_arm_samples += 1;
        m.vc_below_arm_first_t.get_or_insert(t);
        let excess = c.input.f_e.hypot(c.input.f_l) - norm3(c.v_c[0], c.v_c[1], c.v_c[2]);
        m.vc_below_arm_max_excess = m.vc_below_arm_max_excess.max(excess);
    }
}

/// `|[a, b, c]|` as `hypot(hypot(a, b), c)`.
#[inline]
fn norm3(a: f64, b: f64, c: f64) -> f64 {
    a.hypot(b).hypot(c)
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
            controller: self.controller,
            actuator_limits: self.actuator_limits,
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

impl ContactTally for Metrics3 {
    #[inline]
    fn tally(&mut self) -> (&mut u64, &mut u64, &mut Option<f64>, &mut f64) {
        self.common.tally()
    }
}

/// The 3-D family in the runner: the wall is a plane translating as a [`PlaneMotion`], the
/// references a [`ReferenceSignal3`], rows [`Row3`], metrics [`Metrics3`].
impl RunFamily for Spatial {
    type Motion = dyn PlaneMotion + Send + Sync;
    type Signal = dyn ReferenceSignal3 + Send + Sync;
    type Envelope = Limits3;
    type Metrics = Metrics3;
    type Monitor = SaturationCounts<7>;
    type Row = Row3;
    type Stops = JointStops<3>;

    #[inline]
    fn plant_at<L: NormalForceLaw>(plant: &Plant3<L>, motion: Option<&Self::Motion>, t: f64) -> Plant3<L> {
        plant_at(plant, motion.map(|m| m as &dyn PlaneMotion), t)
    }
    fn with_contact_law<L: NormalForceLaw, M: NormalForceLaw>(plant: Plant3<L>, law: M) -> Plant3<M> {
        plant.with_contact_law(law)
    }
    #[inline]
    fn reference(signal: &Self::Signal, t: f64) -> ReferenceSample3 {
        signal.sample(t)
    }
    fn arm_accel_bound(signal: &Self::Signal) -> f64 {
        signal.arm_accel_bound()
    }
    #[inline]
    fn envelope_violation(envelope: &Limits3, x: &State3, t: f64) -> Option<Stop> {
        envelope_violation3(envelope, x, t)
    }
    #[inline]
    fn monitor(
        mon: &mut SaturationCounts<7>,
        m: &mut Metrics3,
        s: &SampleAt<'_, Self>,
        r: &ReferenceSample3,
        c: &ControlOutput3,
        u: &Input3,
    ) {
        let x = s.x;
        let p = x.fixed_rows::<3>(idx3::P);
        let rates = x.fixed_rows::<3>(idx3::JOINT_RATES);
        let cm = &c.commanded;
        let observed = Observed {
            position_error: Vector3::new(p[0] - r.x.value, p[1] - r.y.value, p[2] - r.z.value).norm(),
            arm_power: (u.f_m * rates[0]).abs() + (u.f_l * rates[1]).abs() + (u.f_e * rates[2]).abs(),
            arm_force: norm3(u.f_e, u.f_l, u.f_m),
            arm_force_commanded: norm3(cm.f_e, cm.f_l, cm.f_m),
            saturated: &c.saturated,
            assumption_15_violated: c.assumption_15_violated,
        };
        m.common.observe(mon, s, r.f_c.value, &observed);
        spatial_part(m, s, r, c, u);
    }
    fn row<L: NormalForceLaw>(plant: &Plant3<L>, signal: &Self::Signal, at: &RowAt<'_, Self>) -> Row3 {
        let (q, qd) = q_of(&at.measured.state);
        Row3 {
            measured: *at.measured,
            measured_q: (q.add_scalar(0.0), qd.add_scalar(0.0)),
            external: *at.external,
            applied: *at.applied,
            ..make_row3(plant, signal, at.t, at.state, at.in_contact, at.control)
        }
    }
    fn stop_mode_at(stops: &JointStops<3>, x: &State3) -> StopMode {
        let (d, dd) = <HeldInput3<'_> as crate::stops::JointForced<19, 3>>::joints(x);
        stops.mode_at(&d, &dd)
    }
    #[inline]
    fn advance<L: NormalForceLaw>(
        stepper: &mut Stepper,
        sys: &HeldInput3<'_, L>,
        stops: Option<(&JointStops<3>, &mut StopMode)>,
        (t0, t1): (f64, f64),
        x: &mut State3,
        mode: &mut bool,
        on_switch: &mut dyn FnMut(Switch<bool>),
    ) -> Result<Stats, IntegrationError> {
        match stops {
            Some((stops, stop_mode)) => {
                let sys = HeldInput3 { ..*sys };
                crate::stops::advance_with_stops(stepper, sys, stops, (t0, t1), x, mode, stop_mode, on_switch)
            }
            None => stepper.advance(sys, t0, t1, x, mode, on_switch),
        }
    }
}
