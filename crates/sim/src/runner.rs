//! The runner: owns time, zero-order-hold sampling of the controller, integration and recording.
//!
//! Time lives on the integration-step grid `t_n = n h`: control samples every
//! `steps_per_control` steps (taken at `t_k = k / rate`), output rows every `steps_per_output`
//! steps (at `t_j = j / output_rate`) plus a last row at `t = duration`. Between control samples
//! the input is held; the contact force is part of the plant and acts continuously, with contact
//! onset and release located inside steps by the integrator.

use crate::integrate::{DormandPrince, HybridSystem, IntegrationError, Integrator, Rk4, Stats, Switch};
use crate::scenario::{IntegratorConfig, Scenario};
use aeroarm_core::contact::ContactState;
use aeroarm_core::control::{ControlOutput, ControllerMemory};
use aeroarm_core::kinematics::p_e;
use aeroarm_core::plant::{Loads, Plant};
use aeroarm_core::reference::ReferenceSample;
use aeroarm_core::{coords, idx, Input, State};

/// The plant with its input and external loads held (zero-order hold): the system the
/// integrator steps.
pub struct HeldInput<'a> {
    /// The plant.
    pub plant: &'a Plant,
    /// The held input.
    pub input: Input,
    /// Held external loads ([`Loads::ZERO`] when there are none).
    pub loads: Loads,
    /// The full model's parameter-only solver data, built once per run ([`Plant::solver`]).
    pub solver: Option<aeroarm_core::full_model::BodyFrameSolver>,
}

impl<'a> HeldInput<'a> {
    /// The plant with `input` held and no external load.
    pub fn new(plant: &'a Plant, input: Input) -> Self {
        Self { plant, input, loads: Loads::ZERO, solver: plant.solver() }
    }
}

impl HybridSystem<10> for HeldInput<'_> {
    type Mode = bool;
    #[inline]
    fn derivative(&self, _t: f64, x: &State, in_contact: bool) -> State {
        self.plant.derivative(x, &self.input, in_contact, &self.loads, self.solver.as_ref())
    }
    #[inline]
    fn guard(&self, _t: f64, x: &State, in_contact: bool) -> f64 {
        self.plant.guard(x, in_contact)
    }
    #[inline]
    fn switch(&self, _t: f64, x: &State, in_contact: bool) -> (bool, State) {
        (!in_contact, *x)
    }
}

/// One output row.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// Time [s].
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
    /// What the controller measured at its latest sample.
    pub measured: State,
    /// External (disturbance) loads acting at t [N].
    pub external: Loads,
    /// Friction force along the wall on the end effector [N].
    pub friction: f64,
    /// Contact quantities at t (contract force law).
    pub contact: ContactState,
    /// End-effector position p_e^i [m].
    pub effector: [f64; 2],
}

/// Column names of a recorded row, in [`Row::values`] order: the scenario contract's columns, then
/// extensions (shared by `trajectory.csv`, the benchmarks and the live page).
pub const COLUMNS: [&str; 42] = [
    "t",
    "x",
    "y",
    "theta",
    "d_m",
    "d_e",
    "x_dot",
    "y_dot",
    "theta_dot",
    "d_m_dot",
    "d_e_dot",
    "x_ref",
    "y_ref",
    "d_m_ref",
    "d_e_ref",
    "theta_c",
    "T",
    "F",
    "f_m",
    "f_e",
    "f_c",
    "x_e",
    "y_e",
    "penetration",
    "penetration_rate",
    "contact",
    "T_cmd",
    "F_cmd",
    "f_m_cmd",
    "f_e_cmd",
    "v_c_x",
    "v_c_y",
    "f_t",
    "f_uav_x",
    "f_uav_y",
    "f_eff_x",
    "f_eff_y",
    "x_meas",
    "y_meas",
    "theta_meas",
    "d_m_meas",
    "d_e_meas",
];

impl Row {
    /// The row's numbers in [`COLUMNS`] order.
    pub fn values(&self) -> [f64; 42] {
        let s = &self.state;
        let r = &self.reference;
        let c = &self.control;
        [
            self.t,
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            s[6],
            s[7],
            s[8],
            s[9],
            r.x.value,
            r.y.value,
            r.d_m.value,
            r.d_e.value,
            c.theta_c,
            self.applied.thrust,
            self.applied.flap,
            self.applied.f_m,
            self.applied.f_e,
            self.contact.force,
            self.effector[0],
            self.effector[1],
            self.contact.penetration,
            self.contact.penetration_rate,
            if self.contact.active { 1.0 } else { 0.0 },
            c.commanded.thrust,
            c.commanded.flap,
            c.commanded.f_m,
            c.commanded.f_e,
            c.v_c[0],
            c.v_c[1],
            self.friction,
            self.external.uav[0],
            self.external.uav[1],
            self.external.effector[0],
            self.external.effector[1],
            self.measured[0],
            self.measured[1],
            self.measured[2],
            self.measured[3],
            self.measured[4],
        ]
    }
}

impl Row {
    /// Append the row as one CSV line (values in [`COLUMNS`] order, comma separated, newline
    /// terminated) to `line`. f64's Display is the shortest representation that round-trips.
    pub fn write_csv(&self, line: &mut String) {
        use std::fmt::Write as _;
        for (i, v) in self.values().iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            let _ = write!(line, "{v}");
        }
        line.push('\n');
    }
}

/// Where rows go (a CSV file, memory, nothing).
pub trait Recorder {
    /// Record one row.
    fn record(&mut self, row: &Row) -> std::io::Result<()>;
}

/// Rows kept in memory (tests, small runs).
#[derive(Default)]
pub struct MemoryRecorder {
    /// The rows.
    pub rows: Vec<Row>,
}

impl Recorder for MemoryRecorder {
    fn record(&mut self, row: &Row) -> std::io::Result<()> {
        self.rows.push(*row);
        Ok(())
    }
}

/// A recorder that drops everything.
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn record(&mut self, _row: &Row) -> std::io::Result<()> {
        Ok(())
    }
}

/// Metrics of a run, accumulated at every control sample (and exact contact time from switches).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metrics {
    /// max |[x - x*, y - y*]| [m].
    pub max_position_error: f64,
    /// max |theta| [rad].
    pub max_abs_theta: f64,
    /// max |f_e| applied [N].
    pub max_abs_f_e: f64,
    /// max |f_m| applied [N].
    pub max_abs_f_m: f64,
    /// max |[f_e, f_m]| applied [N] (compare with the Prop. 1 bound).
    pub max_arm_force: f64,
    /// max |[f_e, f_m]| commanded before clamping [N].
    pub max_arm_force_commanded: f64,
    /// max f_c [N].
    pub max_f_c: f64,
    /// Time in contact [s] (from the located switches).
    pub time_in_contact: f64,
    /// Number of contact onsets.
    pub contact_onsets: u64,
    /// Fraction of time each input [T, F, f_m, f_e] was clamped.
    pub saturation_fraction: [f64; 4],
    /// Time each input [T, F, f_m, f_e] was clamped [s]: the hold time of every control sample
    /// whose command was outside its range (the last sample, at t = duration, holds for 0 s).
    pub saturation_seconds: [f64; 4],
    /// First control sample at which each input [T, F, f_m, f_e] was clamped [s].
    pub saturation_first_t: [Option<f64>; 4],
    /// Control samples where assumption (15) failed (`|v_c| = 0` or `|T_c - f_m| = 0`).
    pub assumption_15_violations: u64,
    /// First such sample [s].
    pub assumption_15_first_t: Option<f64>,
    /// Control samples where |v_c|^2 < f_e^2 (eq. 16's root clipped at zero; paper law only).
    pub vc_below_fe_samples: u64,
    /// First such sample [s].
    pub vc_below_fe_first_t: Option<f64>,
    /// Largest `|f_e| - |v_c|` over those samples [N]: with the root clipped the achieved force
    /// `R(theta_c)[-f_e, T_c - f_m]` points along v_c with magnitude |f_e|, this much too large.
    pub vc_below_fe_max_excess: f64,
    /// Prop. 1's bound `m g + m |[dd_e*, dd_m*]|_inf + sqrt2 lambda_2^m` for this scenario's
    /// gains and references (the acceleration term through the hypot upper bound) [N].
    pub prop1_force_bound: f64,
}

impl Metrics {
    /// `max |[f_e, f_m]|` applied over Prop. 1's bound (<= 1 when the bound held).
    pub fn prop1_ratio(&self) -> f64 {
        self.max_arm_force / self.prop1_force_bound
    }
    /// `max |[f_e, f_m]|` commanded by eq. (7), before clamping, over Prop. 1's bound.
    pub fn prop1_ratio_commanded(&self) -> f64 {
        self.max_arm_force_commanded / self.prop1_force_bound
    }
    /// Whether the arm forces eq. (7) commanded stayed within Prop. 1's bound (the applied ones,
    /// clamped componentwise, are never larger). Rounding slack: 1e-12 relative.
    pub fn prop1_bound_held(&self) -> bool {
        self.max_arm_force_commanded <= self.prop1_force_bound * (1.0 + 1e-12)
    }
}

/// Result of a completed run.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// Control samples taken.
    pub samples: u64,
    /// Rows recorded.
    pub rows: u64,
    /// Integration work.
    pub stats: Stats,
    /// Metrics.
    pub metrics: Metrics,
    /// Final state.
    pub final_state: State,
    /// Final contact mode.
    pub final_in_contact: bool,
    /// Why the run ended before `duration`, if it did.
    pub stop: Option<Stop>,
    /// Simulated time reached [s] (`duration` unless stopped early).
    pub t_end: f64,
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
}

impl StopKind {
    /// The status word written to summary.json.
    pub fn as_str(self) -> &'static str {
        match self {
            StopKind::Diverged => "diverged",
            StopKind::Crashed => "crashed",
            StopKind::Limit => "limit",
        }
    }
}

/// An early end of a run: what, when, why.
#[derive(Clone, Debug, PartialEq)]
pub struct Stop {
    /// What kind of stop.
    pub kind: StopKind,
    /// Simulated time of the stop [s].
    pub t: f64,
    /// A sentence naming the quantity, its value and the limit.
    pub reason: String,
}

/// A run that could not be carried out at all (a physical stop is not an error: see [`Stop`]).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The recorder failed.
    #[error("writing output failed: {0}")]
    Record(#[from] std::io::Error),
}

/// Check the envelope of [`crate::scenario::Limits`] at a state.
fn envelope_violation(lim: &crate::scenario::Limits, x: &State, t: f64) -> Option<Stop> {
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

fn integration_stop(e: IntegrationError) -> Stop {
    let t = match e {
        IntegrationError::NonFinite { t }
        | IntegrationError::StepSizeCollapse { t, .. }
        | IntegrationError::Chatter { t, .. } => t,
    };
    Stop { kind: StopKind::Diverged, t, reason: e.to_string() }
}

/// Run a scenario, sending rows to `rec` and progress (fraction of simulated time) to `progress`.
///
/// The runner reads no clock (so it runs unchanged on `wasm32-unknown-unknown`); callers time it.
pub fn run(scn: &Scenario, rec: &mut dyn Recorder, progress: &mut dyn FnMut(f64)) -> Result<RunReport, RunError> {
    match scn.sim.integrator {
        IntegratorConfig::Rk4 => run_with(scn, Rk4 { step: scn.sim.step }, rec, progress),
        IntegratorConfig::Dp5 { rtol, atol, max_step } => {
            let dp = DormandPrince { rtol, atol, max_step, min_step: 1e-14 * scn.duration.max(1.0), h: 0.0 };
            run_with(scn, dp, rec, progress)
        }
    }
}

fn run_with<I: Integrator>(
    scn: &Scenario,
    mut integrator: I,
    rec: &mut dyn Recorder,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport, RunError> {
    let sim = &scn.sim;
    let h = sim.step;
    let plant = &scn.plant;
    let reference = scn.reference.reference();
    let ctl = &scn.controller;
    let mut mem = ControllerMemory::default();
    let mut x = scn.initial;
    let mut in_contact = plant.contact_mode(&x);
    let mut control = ControlOutput::default();
    let mut m = Metrics { prop1_force_bound: ctl.arm.force_bound(reference.arm_accel_bound()), ..Metrics::default() };
    let mut stats = Stats::default();
    let (mut samples, mut rows) = (0u64, 0u64);
    let mut sat = SaturationCounts::default();
    let mut contact_since = if in_contact { Some(0.0) } else { None };
    let progress_every = (sim.steps / 100).max(1);
    let mut next_progress = progress_every;
    let mut stop = envelope_violation(&scn.limits, &x, 0.0);
    let mut sensors = scn.realism.sensors.clone();
    let mut actuators = scn.realism.actuators.clone();
    let mut disturbances = scn.realism.disturbances.clone();
    let mut measured = x;
    let mut external = Loads::ZERO;
    let mut applied = Input::default();
    let solver = plant.solver();
    let mut t_end = scn.duration;

    let mut n: u64 = 0;
    loop {
        if n.is_multiple_of(sim.steps_per_control) {
            let k = n / sim.steps_per_control;
            let t_k = k as f64 / scn.rate;
            let r = reference.sample(t_k);
            measured = match &mut sensors {
                Some(s) => s.measure(&x),
                None => x,
            };
            control = ctl.update(&mut mem, &measured, &r);
            if let Some(d) = &mut disturbances {
                external = d.sample(t_k);
            }
            applied = match &actuators {
                Some(a) => a.output(&control.input),
                None => control.input,
            };
            samples += 1;
            // grid steps this sample is held for (0 for a last sample at t = duration)
            let hold = ((k + 1) * sim.steps_per_control).min(sim.steps) - n;
            sat.accumulate(&mut m, (t_k, hold), &x, &r, &control, &applied);
        }
        let output_now = n.is_multiple_of(sim.steps_per_output);
        if output_now || n == sim.steps || stop.is_some() {
            let t = match &stop {
                Some(s) => s.t,
                None if output_now => (n / sim.steps_per_output) as f64 / sim.output_rate,
                None => scn.duration,
            };
            let row = Row {
                measured,
                external,
                applied,
                friction: plant.friction_force(&x),
                ..make_row(plant, &reference, t, &x, &control)
            };
            m.max_f_c = m.max_f_c.max(row.contact.force);
            rec.record(&row)?;
            rows += 1;
        }
        if let Some(s) = &stop {
            t_end = s.t;
            break;
        }
        if n >= sim.steps {
            break;
        }
        // next breakpoint: the next control sample, output row, or the end
        let next_c = (n / sim.steps_per_control + 1) * sim.steps_per_control;
        let next_o = (n / sim.steps_per_output + 1) * sim.steps_per_output;
        let mut n1 = next_c.min(next_o).min(sim.steps);
        if actuators.is_some() {
            // actuator dynamics advance on the step grid: the applied input is held per step
            n1 = n + 1;
        }
        let sys = HeldInput { plant, input: applied, loads: external, solver };
        let mut on_switch = |s: Switch<bool>| {
            if s.to {
                m.contact_onsets += 1;
                contact_since = Some(s.t);
            } else if let Some(t0) = contact_since.take() {
                m.time_in_contact += s.t - t0;
            }
        };
        match integrator.advance(&sys, n as f64 * h, n1 as f64 * h, &mut x, &mut in_contact, &mut on_switch) {
            Ok(st) => stats += st,
            Err(e) => {
                // The state is the last finite one; no row is made from it.
                let s = integration_stop(e);
                t_end = s.t;
                stop = Some(s);
                break;
            }
        }
        if let Some(a) = &mut actuators {
            applied = a.step(&control.input, h);
        }
        n = n1;
        stop = envelope_violation(&scn.limits, &x, n as f64 * h);
        if n >= next_progress {
            progress(n as f64 / sim.steps as f64);
            next_progress = n + progress_every;
        }
    }
    if let Some(t0) = contact_since {
        m.time_in_contact += t_end - t0;
    }
    for i in 0..4 {
        m.saturation_fraction[i] = sat.samples[i] as f64 / samples.max(1) as f64;
        m.saturation_seconds[i] = sat.steps[i] as f64 * h;
    }
    if stop.is_none() {
        progress(1.0);
    }
    Ok(RunReport { samples, rows, stats, metrics: m, final_state: x, final_in_contact: in_contact, stop, t_end })
}

fn make_row(
    plant: &Plant,
    reference: &aeroarm_core::reference::Reference,
    t: f64,
    x: &State,
    control: &ControlOutput,
) -> Row {
    let pe = p_e(&coords(x), plant.params.r, plant.params.h);
    Row {
        t,
        state: *x,
        reference: reference.sample(t),
        control: *control,
        applied: control.input,
        measured: *x,
        external: Loads::ZERO,
        friction: 0.0,
        contact: plant.contact_state(x),
        effector: [pe.x, pe.y],
    }
}

/// Saturation counters per input [T, F, f_m, f_e]: samples clamped and grid steps held clamped.
#[derive(Default)]
struct SaturationCounts {
    samples: [u64; 4],
    steps: [u64; 4],
}

/// Per-sample monitors: a few comparisons, no allocation.
impl SaturationCounts {
    /// Per-sample monitors at `(t, grid steps the sample is held for)`.
    fn accumulate(
        &mut self,
        m: &mut Metrics,
        (t, hold_steps): (f64, u64),
        x: &State,
        r: &ReferenceSample,
        c: &ControlOutput,
        u: &Input,
    ) {
        let ex = x[idx::X] - r.x.value;
        let ey = x[idx::Y] - r.y.value;
        m.max_position_error = m.max_position_error.max(ex.hypot(ey));
        m.max_abs_theta = m.max_abs_theta.max(x[idx::THETA].abs());
        m.max_abs_f_e = m.max_abs_f_e.max(u.f_e.abs());
        m.max_abs_f_m = m.max_abs_f_m.max(u.f_m.abs());
        m.max_arm_force = m.max_arm_force.max(u.f_e.hypot(u.f_m));
        m.max_arm_force_commanded = m.max_arm_force_commanded.max(c.commanded.f_e.hypot(c.commanded.f_m));
        for (i, s) in c.saturated.iter().enumerate() {
            if *s {
                self.samples[i] += 1;
                self.steps[i] += hold_steps;
                m.saturation_first_t[i].get_or_insert(t);
            }
        }
        if c.assumption_15_violated {
            m.assumption_15_violations += 1;
            m.assumption_15_first_t.get_or_insert(t);
        }
        if c.vc_below_fe {
            m.vc_below_fe_samples += 1;
            m.vc_below_fe_first_t.get_or_insert(t);
            let excess = c.input.f_e.abs() - c.v_c[0].hypot(c.v_c[1]);
            m.vc_below_fe_max_excess = m.vc_below_fe_max_excess.max(excess);
        }
    }
}
