//! The planar family in the runner: how [`crate::runner`]'s one generic `step` runs the paper's
//! vehicle (its wall moving along x, its references, rows, metrics and monitor, the paper's-case
//! fast path). The 3-D family's counterpart is [`crate::spatial::runner`].

use crate::engine::{ContactTally, RowAt, RunFamily, SampleAt};
use crate::integrate::{IntegrationError, Integrator, Stats, Switch};
use crate::runner::{
    envelope_violation, plant_at, HeldInput, Metrics, Observed, PaperCase, Row, SaturationCounts, Stepper, Stop,
    WallMotion,
};
use aeroarm_core::contact::NormalForceLaw;
use aeroarm_core::control::{ControlOutput, Measurement};
use aeroarm_core::family::Planar;
use aeroarm_core::planar::kinematics::p_e;
use aeroarm_core::planar::plant::{Loads, Plant};
use aeroarm_core::planar::{coords, idx, Input, State};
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
        self.common.tally()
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
    type Monitor = SaturationCounts<4>;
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
    #[inline]
    fn monitor(
        mon: &mut SaturationCounts<4>,
        m: &mut Metrics,
        s: &SampleAt<'_, Self>,
        r: &ReferenceSample,
        c: &ControlOutput,
        u: &Input,
    ) {
        let x = s.x;
        let e = (x[idx::X] - r.x.value).hypot(x[idx::Y] - r.y.value);
        let observed = Observed {
            position_error: e,
            arm_power: (u.f_e * x[idx::RATE + idx::D_E]).abs() + (u.f_m * x[idx::RATE + idx::D_M]).abs(),
            arm_force: u.f_e.hypot(u.f_m),
            arm_force_commanded: c.commanded.f_e.hypot(c.commanded.f_m),
            saturated: &c.saturated,
            assumption_15_violated: c.assumption_15_violated,
        };
        m.common.observe(mon, s, r.f_c.value, &observed);
        planar_part(m, s.t, x, c, u);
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

/// The planar family's part of the monitor at one control sample at `t`: tilt, the arm's
/// components, the paper law's clipped root, and the ground and a flip, whatever the envelope
/// (a run without `[limits]` goes on, and the summary says what happened and when).
#[inline]
fn planar_part(m: &mut Metrics, t: f64, x: &State, c: &ControlOutput, u: &Input) {
    let tilt = x[idx::THETA].abs();
    m.max_abs_theta = m.max_abs_theta.max(tilt);
    if x[idx::Y] < 0.0 && m.ground_crossed_t.is_none() {
        m.ground_crossed_t = Some(t);
        m.ground_crossed_y = Some(x[idx::Y]);
    }
    if tilt > core::f64::consts::FRAC_PI_2 && m.flipped_t.is_none() {
        m.flipped_t = Some(t);
        m.flipped_theta = Some(x[idx::THETA]);
    }
    if t >= m.after {
        m.max_abs_theta_after = Some(m.max_abs_theta_after.map_or(tilt, |v| v.max(tilt)));
    }
    m.max_abs_f_e = m.max_abs_f_e.max(u.f_e.abs());
    m.max_abs_f_m = m.max_abs_f_m.max(u.f_m.abs());
    if c.vc_below_fe {
        m.vc_below_fe_samples += 1;
        m.vc_below_fe_first_t.get_or_insert(t);
        let excess = c.input.f_e.abs() - c.v_c[0].hypot(c.v_c[1]);
        m.vc_below_fe_max_excess = m.vc_below_fe_max_excess.max(excess);
    }
}
