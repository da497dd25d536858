//! A controller outside the process: [`External`] implements the core's [`Controller`] for any
//! plant family by handing each control sample to a [`Link`] (a transport: DDS in
//! `aeroarm serve`, a channel in the tests) and applying the command the link returns. It runs
//! through the one [`step`] like every law, so the zero-order hold, the clamping to the actuator
//! ranges, the realism models, the metrics and the rows are the ones `aeroarm run` has; a run
//! whose peer sends the commands the scenario's own law would compute is that run, bit for bit.
//!
//! When the link cannot deliver a command (the peer timed out or went away), the controller
//! holds its last command, remembers why, and [`run_external`] stops the run before anything
//! of that period is recorded: the rows so far are the run up to the last command received.

use crate::engine::RunFamily;
use crate::runner::{step, Model, Recorder, RunError, RunReport, SimData};
use aeroarm_core::contact::NormalForceLaw;
use aeroarm_core::control::{ControlOutput, Controller};
use aeroarm_core::family::{Multirotor, Planar, Spatial};
use aeroarm_core::multirotor::control::OutputMr;
use aeroarm_core::spatial::control::ControlOutput3;
use std::cell::RefCell;

/// What a family's external controller needs beyond [`Family`](aeroarm_core::family::Family): the output of a command, with
/// the law's record values where the peer sends them (the attitude reference and the control
/// vector trajectory.csv records; NaN where absent), and the force sensor's reading in a
/// measurement.
pub trait ExternalFamily: RunFamily {
    /// The record values a command may carry after the inputs, in order.
    const RECORD_NAMES: &'static [&'static str];
    /// The control output of the command `u` (commanded = applied = `u`; the runner clamps it)
    /// with the record values `record` ([`Self::RECORD_NAMES`] order, NaN where not sent).
    fn output_of(u: Self::Input, record: &[f64]) -> Self::Output;
    /// The measured contact force f_c \[N\] (the force sensor's reading).
    fn measured_force(m: &Self::Measurement) -> f64;
}

impl ExternalFamily for Planar {
    /// theta_c \[rad\], v_c \[N\] (eqs. (16)-(18)).
    const RECORD_NAMES: &'static [&'static str] = &["theta_c", "v_c_x", "v_c_y"];
    fn output_of(u: Self::Input, record: &[f64]) -> ControlOutput {
        ControlOutput { theta_c: record[0], v_c: [record[1], record[2]], ..ControlOutput::from_command(u) }
    }
    fn measured_force(m: &Self::Measurement) -> f64 {
        m.contact_force
    }
}

impl ExternalFamily for Spatial {
    /// The attitude reference (roll, pitch, yaw) \[rad\] and v_c \[N\].
    const RECORD_NAMES: &'static [&'static str] = &["roll_c", "pitch_c", "yaw_c", "v_c_x", "v_c_y", "v_c_z"];
    fn output_of(u: Self::Input, record: &[f64]) -> ControlOutput3 {
        let (a, v) = (&record[..3], &record[3..]);
        ControlOutput3 { attitude_c: [a[0], a[1], a[2]], v_c: [v[0], v[1], v[2]], ..ControlOutput3::from_command(u) }
    }
    fn measured_force(m: &Self::Measurement) -> f64 {
        m.contact_force
    }
}

impl ExternalFamily for Multirotor {
    /// None: the command is the family's whole input vector (the rotor thrusts `T_1 .. T_8`
    /// \[N\], then the joint efforts `tau_1 .. tau_8` \[N m or N\]; entries past the scenario's
    /// rotors and joints are ignored by the plant).
    const RECORD_NAMES: &'static [&'static str] = &[];
    fn output_of(u: Self::Input, _record: &[f64]) -> OutputMr {
        OutputMr::from_command(u)
    }
    fn measured_force(m: &Self::Measurement) -> f64 {
        m.contact_force
    }
}

/// One control sample as the peer gets it.
#[derive(Clone, Copy, Debug)]
pub struct Offer<'a> {
    /// Sample index k (the sample is at `t = k / rate`).
    pub k: u64,
    /// Sample time t_k \[s\].
    pub t: f64,
    /// The measurement: the family's state entries ([`Family::STATE_NAMES`](aeroarm_core::family::Family::STATE_NAMES) order) as the sensors
    /// report them, then the force sensor's f_c \[N\].
    pub measured: &'a [f64],
}

/// Why a link gave no command.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LinkEnd {
    /// The summary's status word (`timeout`).
    pub status: &'static str,
    /// A sentence: what was awaited, for how long, what was last heard.
    pub reason: String,
}

/// A transport to an external controller.
pub trait Link {
    /// Hand the peer `offer` and write its command into `command`: one value per input
    /// ([`Family::INPUT_NAMES`](aeroarm_core::family::Family::INPUT_NAMES) order), then the record values ([`ExternalFamily::RECORD_NAMES`],
    /// NaN where the peer sends none); it holds the previous command on entry. `Err` when no
    /// command can come any more.
    fn exchange(&mut self, offer: &Offer<'_>, command: &mut [f64]) -> Result<(), LinkEnd>;
}

/// The external controller over link `K` (module docs). Its memory is the number of samples
/// exchanged.
pub struct External<F: ExternalFamily, K: Link> {
    link: RefCell<K>,
    state: RefCell<ExternalState>,
    family: std::marker::PhantomData<fn() -> F>,
}

struct ExternalState {
    held: Vec<f64>,
    measured: Vec<f64>,
    ended: Option<(f64, LinkEnd)>,
}

impl<F: ExternalFamily, K: Link> External<F, K> {
    /// The controller over `link`, holding `initial` (INPUT_NAMES order) until the first command.
    pub fn new(link: K, initial: &[f64]) -> Self {
        let mut held = vec![f64::NAN; F::INPUT_NAMES.len() + F::RECORD_NAMES.len()];
        held[..initial.len()].copy_from_slice(initial);
        let measured = Vec::with_capacity(F::STATE_NAMES.len() + 1);
        Self {
            link: RefCell::new(link),
            state: RefCell::new(ExternalState { held, measured, ended: None }),
            family: std::marker::PhantomData,
        }
    }

    /// Why the link ended, and the sample time it ended at, if it has.
    pub fn ended(&self) -> Option<(f64, LinkEnd)> {
        self.state.borrow().ended.clone()
    }

    /// The link (its counters).
    pub fn link(&self) -> std::cell::Ref<'_, K> {
        self.link.borrow()
    }

    /// The link, to be used after the run (e.g. to read what still comes).
    pub fn link_mut(&self) -> std::cell::RefMut<'_, K> {
        self.link.borrow_mut()
    }
}

impl<F: ExternalFamily, K: Link> Controller<F> for External<F, K> {
    type Memory = u64;
    fn init(&self) -> u64 {
        0
    }
    fn update(&self, k: &mut u64, t: f64, measured: &F::Measurement, _reference: &F::Reference) -> F::Output {
        let n = F::INPUT_NAMES.len();
        let mut s = self.state.borrow_mut();
        if s.ended.is_none() {
            let ExternalState { held, measured: buf, ended } = &mut *s;
            buf.clear();
            let x = F::measured_state(measured);
            buf.extend((0..F::STATE_NAMES.len()).map(|i| x[i]));
            buf.push(F::measured_force(measured));
            let offer = Offer { k: *k, t, measured: buf };
            if let Err(e) = self.link.borrow_mut().exchange(&offer, held) {
                *ended = Some((t, e));
            }
        }
        *k += 1;
        F::output_of(F::input_from(&s.held[..n]), &s.held[n..])
    }
}

/// How a run of an external controller ended early: the link's end and the report of the run up
/// to the last period whose command arrived (its rows are what was recorded).
#[derive(Debug)]
pub struct Ended<F: RunFamily> {
    /// Sample time of the period without a command \[s\].
    pub t: f64,
    /// Why.
    pub end: LinkEnd,
    /// The run so far (`t_end` = `t`).
    pub report: RunReport<F>,
}

/// Rows pass while the link holds; the period whose command did not come records nothing.
struct Gate<'a, 'r, F: ExternalFamily, K: Link> {
    controller: &'a External<F, K>,
    rec: &'a mut (dyn Recorder<F::Row> + 'r),
}

impl<F: ExternalFamily, K: Link> Recorder<F::Row> for Gate<'_, '_, F, K> {
    fn record(&mut self, row: &F::Row) -> std::io::Result<()> {
        match self.controller.ended() {
            None => self.rec.record(row),
            Some((_, e)) => Err(std::io::Error::other(e.reason)),
        }
    }
}

/// Run `model` with its external controller to the end ([`step`] until done, `progress` as
/// [`crate::runner::run_model`]). `Ok(Err(ended))`: the link ended first ([`Ended`]).
#[allow(clippy::type_complexity)]
pub fn run_external<F: ExternalFamily, K: Link, L: NormalForceLaw>(
    model: &Model<F, External<F, K>, L>,
    rec: &mut dyn Recorder<F::Row>,
    progress: &mut dyn FnMut(f64),
) -> Result<Result<RunReport<F>, Ended<F>>, RunError> {
    let mut data = SimData::new(model);
    let steps = model.sim.steps.max(1);
    let every = (steps / 100).max(1);
    let mut next = every;
    let mut gate = Gate { controller: &model.controller, rec };
    while !data.done {
        let stepped = step(model, &mut data, &mut gate);
        if let Some((t, end)) = model.controller.ended() {
            let mut report = data.report();
            report.t_end = t;
            return Ok(Err(Ended { t, end, report }));
        }
        stepped?;
        if data.n >= next {
            progress(data.n as f64 / steps as f64);
            next = data.n + every;
        }
    }
    if data.stop.is_none() {
        progress(1.0);
    }
    Ok(Ok(data.report()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::MemoryRecorder;
    use crate::scenario::Scenario;

    /// A peer in the same thread: the scenario's own law, or nothing after `until` samples.
    struct Own<'a> {
        model: &'a Model,
        memory: aeroarm_core::control::ControllerMemory,
        until: u64,
    }

    impl Link for Own<'_> {
        fn exchange(&mut self, offer: &Offer<'_>, command: &mut [f64]) -> Result<(), LinkEnd> {
            if offer.k >= self.until {
                return Err(LinkEnd { status: "timeout", reason: format!("no command for sample {}", offer.k) });
            }
            let mut x = aeroarm_core::planar::State::zeros();
            x.iter_mut().zip(offer.measured).for_each(|(a, b)| *a = *b);
            let m = aeroarm_core::control::Measurement::new(x, offer.measured[10]);
            let r = aeroarm_core::reference::ReferenceSignal::sample(&*self.model.reference, offer.t);
            let out = self.model.controller.update(&mut self.memory, offer.t, &m, &r);
            let u = out.commanded;
            command.copy_from_slice(&[u.thrust, u.flap, u.f_m, u.f_e, out.theta_c, out.v_c[0], out.v_c[1]]);
            Ok(())
        }
    }

    fn docking() -> Scenario {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/docking.toml");
        Scenario::load(std::path::Path::new(path)).expect("docking loads")
    }

    /// The scenario's own law behind the link gives the run's rows bit for bit (states, contact,
    /// inputs, and theta_c, v_c sent as record values), and a link that ends stops the run with
    /// the rows of the periods whose command came.
    #[test]
    fn the_own_law_behind_the_link_is_the_run_and_an_end_stops_it() {
        let mut scn = docking();
        scn.duration = 2.0;
        scn.sim.steps = (scn.duration / scn.sim.step).round() as u64;
        let model = scn.model();
        let mut plain = MemoryRecorder::default();
        let rep = crate::runner::run_model(&model, &mut plain, &mut |_| {}).expect("runs");
        for until in [u64::MAX, 37] {
            let own = Own { model: &model, memory: model.controller.init(), until };
            let ext = scn.model().with_controller(External::<Planar, _>::new(own, &[0.0; 4]));
            let mut rec = MemoryRecorder::default();
            let r = run_external(&ext, &mut rec, &mut |_| {}).expect("records");
            let rows = match r {
                Ok(r) => {
                    assert_eq!(until, u64::MAX);
                    assert_eq!((r.samples, r.rows), (rep.samples, rep.rows));
                    rec.rows.len()
                }
                Err(e) => {
                    assert_eq!(e.end.status, "timeout");
                    assert_eq!(e.t, 37.0 / scn.rate);
                    // the rows of samples 0..37 (output rows at or before the last period's end)
                    let n = rec.rows.len();
                    assert!(rec.rows[n - 1].t < e.t, "{} < {}", rec.rows[n - 1].t, e.t);
                    n
                }
            };
            assert!(rows > 0);
            for (a, b) in rec.rows.iter().zip(&plain.rows) {
                assert_eq!(a.t.to_bits(), b.t.to_bits());
                for i in 0..10 {
                    assert_eq!(a.state[i].to_bits(), b.state[i].to_bits(), "state {i} at t = {}", a.t);
                }
                assert_eq!(a.applied, b.applied);
                assert_eq!(a.control.commanded, b.control.commanded);
                assert_eq!(a.contact.force.to_bits(), b.contact.force.to_bits());
                assert_eq!(a.control.theta_c.to_bits(), b.control.theta_c.to_bits());
                assert_eq!(a.control.v_c.map(f64::to_bits), b.control.v_c.map(f64::to_bits));
            }
        }
    }
}
