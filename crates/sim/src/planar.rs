//! The planar family in the runner: how [`crate::runner`]'s one generic `step` runs the paper's
//! vehicle (its wall moving along x, its references, rows, metrics and monitor, the paper's-case
//! fast path). The 3-D family's counterpart is [`crate::spatial::runner`].

use crate::engine::{ContactTally, RowAt, RunFamily, SampleAt};
use crate::integrate::{IntegrationError, Integrator, Stats, Switch};
use crate::runner::{
    envelope_violation, plant_at, HeldInput, Metrics, PaperCase, Row, Stepper, Stop, WallMotion, IMPACT_WINDOW,
    STEADY_FORCE_BAND,
};
use aeroarm_core::contact::NormalForceLaw;
use aeroarm_core::control::{ControlOutput, Measurement};
use aeroarm_core::family::Planar;
use aeroarm_core::kinematics::p_e;
use aeroarm_core::planar::{coords, idx, Input, State};
use aeroarm_core::plant::{Loads, Plant};
use aeroarm_core::reference::{ReferenceSample, ReferenceSignal};
use aeroarm_core::stops::{JointStops, StopMode};

/// A row at `t` from the plant with its wall at `t`.
fn make_row<L: NormalForceLaw>(
    plant: &Plant<L>,
    reference: &dyn ReferenceSignal,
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
        measured: Measurement::new(*x, f64::NAN),
        external: Loads::ZERO,
        friction: 0.0,
        contact: plant.contact_state(x),
        effector: [pe.x, pe.y],
        wall_x: if plant.wall.exists() { plant.wall.x } else { f64::NAN },
    }
}

impl ContactTally for Metrics {
    #[inline]
    fn tally(&mut self) -> (&mut u64, &mut u64, &mut Option<f64>, &mut f64) {
        (&mut self.contact_onsets, &mut self.contact_releases, &mut self.first_contact_t, &mut self.time_in_contact)
    }
}

/// The planar family in the runner: the wall moves along x ([`WallMotion`]), the references are
/// a [`ReferenceSignal`], rows are [`Row`], metrics [`Metrics`]; the paper's case is integrated
/// through [`PaperCase`] (the same numbers as [`HeldInput`], fewer branches).
impl RunFamily for Planar {
    type Motion = dyn WallMotion + Send + Sync;
    type Signal = dyn ReferenceSignal + Send + Sync;
    type Envelope = crate::scenario::Limits;
    type Metrics = Metrics;
    type Monitor = SaturationCounts;
    type Row = Row;
    type Stops = JointStops<2>;

    #[inline]
    fn plant_at<L: NormalForceLaw>(plant: &Plant<L>, motion: Option<&Self::Motion>, t: f64) -> Plant<L> {
        plant_at(plant, motion.map(|m| m as &dyn WallMotion), t)
    }
    fn with_contact_law<L: NormalForceLaw, M: NormalForceLaw>(plant: Plant<L>, law: M) -> Plant<M> {
        plant.with_contact_law(law)
    }
    #[inline]
    fn reference(signal: &Self::Signal, t: f64) -> ReferenceSample {
        signal.sample(t)
    }
    fn arm_accel_bound(signal: &Self::Signal) -> f64 {
        signal.arm_accel_bound()
    }
    #[inline]
    fn envelope_violation(envelope: &crate::scenario::Limits, x: &State, t: f64) -> Option<Stop> {
        envelope_violation(envelope, x, t)
    }
    fn initial_metrics(prop1_force_bound: f64, after: f64, first_contact_t: Option<f64>) -> Metrics {
        Metrics { prop1_force_bound, after, first_contact_t, ..Metrics::default() }
    }
    #[inline]
    fn monitor(
        mon: &mut SaturationCounts,
        m: &mut Metrics,
        s: &SampleAt<'_, Self>,
        r: &ReferenceSample,
        c: &ControlOutput,
        u: &Input,
    ) {
        let sample_state = (s.x, s.in_contact, s.f_c);
        mon.accumulate(m, (s.t, s.hold_steps), sample_state, r, c, u);
        mon.interaction(m, (s.t, s.hold_steps as f64 * s.h, s.onset), sample_state, r, u);
    }
    fn finish(mon: &SaturationCounts, m: &mut Metrics, samples: u64, h: f64) {
        let samples = samples.max(1) as f64;
        for i in 0..4 {
            m.saturation_fraction[i] = mon.samples[i] as f64 / samples;
            m.saturation_seconds[i] = mon.steps[i] as f64 * h;
        }
    }
    #[inline]
    fn row<L: NormalForceLaw>(plant: &Plant<L>, signal: &Self::Signal, at: &RowAt<'_, Self>) -> Row {
        Row {
            measured: *at.measured,
            external: *at.external,
            applied: *at.applied,
            friction: plant.friction_force(at.state),
            ..make_row(plant, signal, at.t, at.state, at.control)
        }
    }
    fn stop_mode_at(stops: &JointStops<2>, x: &State) -> StopMode {
        let (d, dd) = <HeldInput<'_> as crate::stops::JointForced<10, 2>>::joints(x);
        stops.mode_at(&d, &dd)
    }
    #[inline(always)]
    fn advance<L: NormalForceLaw>(
        stepper: &mut Stepper,
        sys: &HeldInput<'_, L>,
        stops: Option<(&JointStops<2>, &mut StopMode)>,
        (t0, t1): (f64, f64),
        x: &mut State,
        mode: &mut bool,
        on_switch: &mut dyn FnMut(Switch<bool>),
    ) -> Result<Stats, IntegrationError> {
        if let Some((stops, stop_mode)) = stops {
            let sys = HeldInput { ..*sys };
            return crate::stops::advance_with_stops(stepper, sys, stops, (t0, t1), x, mode, stop_mode, on_switch);
        }
        let plant = sys.plant;
        match sys.solver {
            // the hot path: the same numbers, without the general system's branches
            Some(solver) if sys.wall_motion.is_none() && plant.is_paper_case(sys.loads.as_ref(), Some(&solver)) => {
                let fast = PaperCase { plant, input: sys.input, solver };
                stepper.advance(&fast, t0, t1, x, mode, on_switch)
            }
            _ => stepper.advance(sys, t0, t1, x, mode, on_switch),
        }
    }
}

/// The run's one monitor: every metric, accumulated at every control sample; saturation counters
/// per input [T, F, f_m, f_e] (samples clamped and grid steps held clamped).
#[derive(Clone, Debug, Default)]
pub struct SaturationCounts {
    samples: [u64; 4],
    steps: [u64; 4],
}

/// Per-sample monitors: a few comparisons, no allocation.
impl SaturationCounts {
    /// The interaction metrics at one control sample `(t, hold time [s], onset of the current
    /// contact)`: force error, impact force, steady contact, arm energy.
    fn interaction(
        &mut self,
        m: &mut Metrics,
        (t, hold, onset): (f64, f64, Option<f64>),
        (x, in_contact, f_c): (&State, bool, f64),
        r: &ReferenceSample,
        u: &Input,
    ) {
        let target = r.f_c.value;
        let error = (f_c - target).abs();
        if in_contact && target > 0.0 {
            m.force_error.add(error);
        }
        if in_contact && onset.is_some_and(|t0| t - t0 <= IMPACT_WINDOW) {
            m.peak_impact_force = m.peak_impact_force.max(f_c);
        }
        let (rel, abs) = STEADY_FORCE_BAND;
        let steady = in_contact && (target <= 0.0 || error <= (rel * target).max(abs));
        if !steady {
            m.steady_contact_since = None;
        } else if m.steady_contact_since.is_none() {
            m.steady_contact_since = Some(t);
        }
        m.arm_energy += hold * ((u.f_e * x[idx::RATE + idx::D_E]).abs() + (u.f_m * x[idx::RATE + idx::D_M]).abs());
    }

    /// Per-sample monitors at `(t, grid steps the sample is held for)`.
    fn accumulate(
        &mut self,
        m: &mut Metrics,
        (t, hold_steps): (f64, u64),
        (x, in_contact, f_c): (&State, bool, f64),
        r: &ReferenceSample,
        c: &ControlOutput,
        u: &Input,
    ) {
        let ex = x[idx::X] - r.x.value;
        let ey = x[idx::Y] - r.y.value;
        let e = ex.hypot(ey);
        let tilt = x[idx::THETA].abs();
        m.max_position_error = m.max_position_error.max(e);
        m.max_abs_theta = m.max_abs_theta.max(tilt);
        // the ground and a flip, whatever the envelope: a run without `[limits]` goes on, and
        // the summary says what happened and when
        if x[idx::Y] < 0.0 && m.ground_crossed_t.is_none() {
            m.ground_crossed_t = Some(t);
            m.ground_crossed_y = Some(x[idx::Y]);
        }
        if tilt > core::f64::consts::FRAC_PI_2 && m.flipped_t.is_none() {
            m.flipped_t = Some(t);
            m.flipped_theta = Some(x[idx::THETA]);
        }
        m.final_position_error = e;
        if t >= m.after {
            m.max_position_error_after = Some(m.max_position_error_after.map_or(e, |v| v.max(e)));
            m.max_abs_theta_after = Some(m.max_abs_theta_after.map_or(tilt, |v| v.max(tilt)));
        }
        if in_contact {
            m.in_contact.add(e);
        } else {
            m.free_flight.add(e);
        }
        m.max_f_c = m.max_f_c.max(f_c);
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
