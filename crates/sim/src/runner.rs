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
use aeroarm_core::plant::Plant;
use aeroarm_core::reference::ReferenceSample;
use aeroarm_core::{coords, idx, Input, State};

/// The plant with its input held (zero-order hold): the system the integrator steps.
pub struct HeldInput<'a> {
    /// The plant.
    pub plant: &'a Plant,
    /// The held input.
    pub input: Input,
}

impl HybridSystem<10> for HeldInput<'_> {
    type Mode = bool;
    #[inline]
    fn derivative(&self, _t: f64, x: &State, in_contact: bool) -> State {
        self.plant.derivative(x, &self.input, in_contact)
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
    /// The control sample being applied at t.
    pub control: ControlOutput,
    /// Contact quantities at t (contract force law).
    pub contact: ContactState,
    /// End-effector position p_e^i [m].
    pub effector: [f64; 2],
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
    /// Control samples where assumption (15) failed.
    pub assumption_15_violations: u64,
    /// Control samples where |v_c|^2 < f_e^2 (eq. 16's root clipped).
    pub vc_below_fe_samples: u64,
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
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The integrator failed (divergence, step collapse, chatter).
    #[error("integration failed: {source}")]
    Integration {
        /// cause
        #[from]
        source: IntegrationError,
    },
    /// The recorder failed.
    #[error("writing output failed: {0}")]
    Record(#[from] std::io::Error),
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
    let mut m = Metrics::default();
    let mut stats = Stats::default();
    let (mut samples, mut rows) = (0u64, 0u64);
    let mut sat_count = [0u64; 4];
    let mut contact_since = if in_contact { Some(0.0) } else { None };
    let progress_every = (sim.steps / 100).max(1);
    let mut next_progress = progress_every;

    let mut n: u64 = 0;
    loop {
        if n.is_multiple_of(sim.steps_per_control) {
            let k = n / sim.steps_per_control;
            let t_k = k as f64 / scn.rate;
            let r = reference.sample(t_k);
            control = ctl.update(&mut mem, &x, &r);
            samples += 1;
            accumulate(&mut m, &mut sat_count, &x, &r, &control);
        }
        let output_now = n.is_multiple_of(sim.steps_per_output);
        if output_now || n == sim.steps {
            let t = if output_now { (n / sim.steps_per_output) as f64 / sim.output_rate } else { scn.duration };
            let cs = plant.contact_state(&x);
            m.max_f_c = m.max_f_c.max(cs.force);
            let pe = p_e(&coords(&x), plant.params.r, plant.params.h);
            rec.record(&Row {
                t,
                state: x,
                reference: reference.sample(t),
                control,
                contact: cs,
                effector: [pe.x, pe.y],
            })?;
            rows += 1;
        }
        if n >= sim.steps {
            break;
        }
        // next breakpoint: the next control sample, output row, or the end
        let next_c = (n / sim.steps_per_control + 1) * sim.steps_per_control;
        let next_o = (n / sim.steps_per_output + 1) * sim.steps_per_output;
        let n1 = next_c.min(next_o).min(sim.steps);
        let sys = HeldInput { plant, input: control.input };
        let mut on_switch = |s: Switch<bool>| {
            if s.to {
                m.contact_onsets += 1;
                contact_since = Some(s.t);
            } else if let Some(t0) = contact_since.take() {
                m.time_in_contact += s.t - t0;
            }
        };
        stats += integrator.advance(&sys, n as f64 * h, n1 as f64 * h, &mut x, &mut in_contact, &mut on_switch)?;
        n = n1;
        if n >= next_progress {
            progress(n as f64 / sim.steps as f64);
            next_progress = n + progress_every;
        }
    }
    if let Some(t0) = contact_since {
        m.time_in_contact += scn.duration - t0;
    }
    for (i, c) in sat_count.iter().enumerate() {
        m.saturation_fraction[i] = *c as f64 / samples.max(1) as f64;
    }
    progress(1.0);
    Ok(RunReport { samples, rows, stats, metrics: m, final_state: x, final_in_contact: in_contact })
}

fn accumulate(m: &mut Metrics, sat: &mut [u64; 4], x: &State, r: &ReferenceSample, c: &ControlOutput) {
    let ex = x[idx::X] - r.x.value;
    let ey = x[idx::Y] - r.y.value;
    m.max_position_error = m.max_position_error.max(ex.hypot(ey));
    m.max_abs_theta = m.max_abs_theta.max(x[idx::THETA].abs());
    m.max_abs_f_e = m.max_abs_f_e.max(c.input.f_e.abs());
    m.max_abs_f_m = m.max_abs_f_m.max(c.input.f_m.abs());
    m.max_arm_force = m.max_arm_force.max(c.input.f_e.hypot(c.input.f_m));
    m.max_arm_force_commanded = m.max_arm_force_commanded.max(c.commanded.f_e.hypot(c.commanded.f_m));
    for (i, s) in c.saturated.iter().enumerate() {
        sat[i] += *s as u64;
    }
    m.assumption_15_violations += c.assumption_15_violated as u64;
    m.vc_below_fe_samples += c.vc_below_fe as u64;
}
