//! Reference set points from outside the process (`aeroarm serve`, `aeroarm px4 --ros2`;
//! docs/ros2.md, "Reference set points"): a [`SetPoints`] board that a transport writes and a
//! [`Steered`] reference that reads it over the scenario's own references.
//!
//! A set point is a held value: from its effective time on, the channel's reference is the value
//! with its time derivatives 0 (a step), until the next set point of the channel; channels
//! without one keep the scenario's reference. A transport takes a set point during the exchange
//! of control sample k and makes it effective from sample k + 1 ([`SetPoints::set`] with
//! `from = (k + 1) / rate`): the runner sampled sample k's reference before the exchange, so
//! every reading of the reference at a time (the law's sample, the monitor, the rows) sees one
//! value. A set point is therefore exactly a scenario knot list that steps between t_k and
//! t_{k+1}.

use crate::engine::RunFamily;
use crate::multirotor::runner::ReferenceSignalMr;
use crate::spatial::runner::ReferenceSignal3;
use aeroarm_core::family::{Multirotor, Planar, Spatial};
use aeroarm_core::multirotor::MAX_JOINTS;
use aeroarm_core::reference::{ReferenceSample, ReferenceSignal, Sample};
use std::sync::{Arc, Mutex};

/// A reference channel a set point moves, in the common embedding's axes (ENU `world`:
/// `aeroarm_core::family`): the planar family's `(x, y)` is `(X, Z)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// x* \[m\].
    X,
    /// y* \[m\] (3-D and multirotor; the planar family has no y in the embedding).
    Y,
    /// z* \[m\] (the planar family's y*, its vertical).
    Z,
    /// yaw* \[rad\] (3-D and multirotor).
    Yaw,
    /// The contact-force set point f_c* \[N\].
    Force,
    /// The arm's joint `j` (the family's joint order: planar d_m, d_e; 3-D d_m, d_l, d_e;
    /// multirotor the URDF's actuated joints) \[m or rad\].
    Joint(usize),
}

const SLOTS: usize = 5 + MAX_JOINTS;

impl Channel {
    fn slot(self) -> usize {
        match self {
            Channel::X => 0,
            Channel::Y => 1,
            Channel::Z => 2,
            Channel::Yaw => 3,
            Channel::Force => 4,
            Channel::Joint(j) => 5 + j.min(MAX_JOINTS - 1),
        }
    }
    fn of_slot(i: usize) -> Self {
        match i {
            0 => Channel::X,
            1 => Channel::Y,
            2 => Channel::Z,
            3 => Channel::Yaw,
            4 => Channel::Force,
            j => Channel::Joint(j - 5),
        }
    }
}

/// One channel's set point: `value` from `from` on, `before` (the previous set point, or the
/// scenario's reference when `None`) until then.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Held {
    from: f64,
    value: f64,
    before: Option<f64>,
}

/// The set points of a run, shared between the transport that writes them and the [`Steered`]
/// reference that reads them (a clone shares the board). Its memory is one entry per channel.
#[derive(Clone, Debug, Default)]
pub struct SetPoints(Arc<Mutex<[Option<Held>; SLOTS]>>);

impl SetPoints {
    /// An empty board: the scenario's references everywhere.
    pub fn new() -> Self {
        Self::default()
    }

    /// Channel `c` is `value` from time `from` \[s\] on. Set points are made effective in
    /// increasing time; a second one for the same `from` replaces the first.
    pub fn set(&self, c: Channel, value: f64, from: f64) {
        let mut board = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let slot = &mut board[c.slot()];
        let before = match *slot {
            Some(h) if h.from >= from => h.before,
            Some(h) => Some(h.value),
            None => None,
        };
        *slot = Some(Held { from, value, before });
    }

    /// The set point of each channel in effect at `t` \[s\] (`None`: the scenario's).
    fn each(&self, t: f64, mut f: impl FnMut(Channel, f64)) {
        let board = self.0.lock().unwrap_or_else(|e| e.into_inner());
        for (i, h) in board.iter().enumerate() {
            if let Some(h) = h {
                let v = if t >= h.from { Some(h.value) } else { h.before };
                if let Some(v) = v {
                    f(Channel::of_slot(i), v);
                }
            }
        }
    }
}

/// A family whose references a set point can move.
pub trait SetPointFamily: RunFamily {
    /// The family's base channels besides x and z (the planar family: none; 3-D and multirotor:
    /// y and yaw).
    const SPATIAL_BASE: bool;
    /// Set channel `c` of `r` to the held value `v` (its derivatives 0); channels the family
    /// does not have are left alone.
    fn set(r: &mut Self::Reference, c: Channel, v: f64);
    /// `s` as the family's reference trait object.
    fn boxed(s: Steered<Self>) -> Box<Self::Signal>;
}

fn held(v: f64) -> Sample {
    Sample { value: v, ..Sample::default() }
}

/// The scenario's references `base` with the set points of `points` over them.
pub struct Steered<F: RunFamily> {
    base: Box<F::Signal>,
    points: SetPoints,
}

impl<F: SetPointFamily> Steered<F> {
    /// `base` steered by `points`.
    pub fn new(base: Box<F::Signal>, points: SetPoints) -> Self {
        Self { base, points }
    }

    fn sample(&self, t: f64) -> F::Reference {
        let mut r = F::reference(&*self.base, t);
        self.points.each(t, |c, v| F::set(&mut r, c, v));
        r
    }
}

impl SetPointFamily for Planar {
    const SPATIAL_BASE: bool = false;
    fn set(r: &mut ReferenceSample, c: Channel, v: f64) {
        match c {
            Channel::X => r.x = held(v),
            Channel::Z => r.y = held(v),
            Channel::Force => r.f_c = held(v),
            Channel::Joint(0) => r.d_m = held(v),
            Channel::Joint(1) => r.d_e = held(v),
            _ => {}
        }
    }
    fn boxed(s: Steered<Self>) -> Box<Self::Signal> {
        Box::new(s)
    }
}

/// The arm's acceleration bound of Prop. 1 is unknown once a set point may step a joint: NaN.
impl ReferenceSignal for Steered<Planar> {
    fn sample(&self, t: f64) -> ReferenceSample {
        Steered::sample(self, t)
    }
}

impl SetPointFamily for Spatial {
    const SPATIAL_BASE: bool = true;
    fn set(r: &mut aeroarm_core::spatial::control::ReferenceSample3, c: Channel, v: f64) {
        match c {
            Channel::X => r.x = held(v),
            Channel::Y => r.y = held(v),
            Channel::Z => r.z = held(v),
            Channel::Yaw => r.yaw = held(v),
            Channel::Force => r.f_c = held(v),
            Channel::Joint(0) => r.d_m = held(v),
            Channel::Joint(1) => r.d_l = held(v),
            Channel::Joint(2) => r.d_e = held(v),
            Channel::Joint(_) => {}
        }
    }
    fn boxed(s: Steered<Self>) -> Box<Self::Signal> {
        Box::new(s)
    }
}

impl ReferenceSignal3 for Steered<Spatial> {
    fn sample(&self, t: f64) -> aeroarm_core::spatial::control::ReferenceSample3 {
        Steered::sample(self, t)
    }
}

impl SetPointFamily for Multirotor {
    const SPATIAL_BASE: bool = true;
    fn set(r: &mut aeroarm_core::multirotor::control::ReferenceMr, c: Channel, v: f64) {
        match c {
            Channel::X => r.x = held(v),
            Channel::Y => r.y = held(v),
            Channel::Z => r.z = held(v),
            Channel::Yaw => r.yaw = held(v),
            Channel::Force => r.f_c = held(v),
            Channel::Joint(j) if j < MAX_JOINTS => r.joints[j] = held(v),
            Channel::Joint(_) => {}
        }
    }
    fn boxed(s: Steered<Self>) -> Box<Self::Signal> {
        Box::new(s)
    }
}

impl ReferenceSignalMr for Steered<Multirotor> {
    fn sample(&self, t: f64) -> aeroarm_core::multirotor::control::ReferenceMr {
        Steered::sample(self, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::MemoryRecorder;
    use crate::scenario::Scenario;

    fn docking() -> Scenario {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/docking.toml");
        Scenario::load(std::path::Path::new(path)).expect("docking loads")
    }

    /// A set point made effective at t_{k+1} is the scenario whose knot list steps between t_k
    /// and t_{k+1}: the paper's law (inside) follows it and the rows are that run's, bit for
    /// bit, references, states and inputs.
    #[test]
    fn a_set_point_is_a_knot_step_between_two_samples() {
        let mut scn = docking();
        scn.duration = 1.5;
        scn.sim.steps = (scn.duration / scn.sim.step).round() as u64;
        // the scenario with the step: x* 0 -> 0.2 m and d_e* 0.05 -> 0.1 m between
        // t = 0.999 s and 1.0 s (1 kHz), y* 1 -> 1.1 m from 0.5 s
        use crate::scenario::SignalSpec::Knots;
        let mut stepped = scn.clone();
        stepped.reference.x = Knots(vec![[0.9995, 0.0], [1.0, 0.2]]);
        stepped.reference.y = Knots(vec![[0.4995, 1.0], [0.5, 1.1]]);
        stepped.reference.d_e = Knots(vec![[0.9995, 0.05], [1.0, 0.1]]);
        let mut want = MemoryRecorder::default();
        crate::runner::run_model(&stepped.model(), &mut want, &mut |_| {}).expect("runs");

        let points = SetPoints::new();
        let mut model = scn.model();
        model.reference = Planar::boxed(Steered::new(model.reference, points.clone()));
        // as a transport does: taken during the exchange of samples 499 and 999
        points.set(Channel::Z, 1.1, 500.0 / scn.rate);
        points.set(Channel::X, 0.2, 1000.0 / scn.rate);
        points.set(Channel::Joint(1), 0.1, 1000.0 / scn.rate);
        let mut got = MemoryRecorder::default();
        crate::runner::run_model(&model, &mut got, &mut |_| {}).expect("runs");
        assert_eq!(got.rows.len(), want.rows.len());
        for (a, b) in got.rows.iter().zip(&want.rows) {
            assert_eq!(a.reference, b.reference, "t = {}", a.t);
            assert_eq!(a.state.map(f64::to_bits), b.state.map(f64::to_bits), "t = {}", a.t);
            assert_eq!(a.applied, b.applied);
        }
        let at = |t: f64| want.rows.iter().find(|r| r.t == t).unwrap().reference;
        assert_eq!((at(0.99).x.value, at(1.0).x.value, at(1.0).d_e.value), (0.0, 0.2, 0.1));
        assert_eq!((at(0.49).y.value, at(0.5).y.value), (1.0, 1.1));
        // the law followed: the base moved towards the new x*
        assert!(got.rows.last().unwrap().state[0] > 0.001);
    }

    /// A second set point for the same instant replaces the first; a later one keeps the
    /// earlier in effect before its time.
    #[test]
    fn the_board_holds_each_channel_in_time_order() {
        let p = SetPoints::new();
        let read = |t: f64| {
            let mut v = None;
            p.each(t, |c, x| {
                if c == Channel::X {
                    v = Some(x)
                }
            });
            v
        };
        assert_eq!(read(5.0), None);
        p.set(Channel::X, 1.0, 1.0);
        p.set(Channel::X, 2.0, 1.0);
        assert_eq!((read(0.5), read(1.0)), (None, Some(2.0)));
        p.set(Channel::X, 3.0, 2.0);
        assert_eq!((read(1.5), read(2.0)), (Some(2.0), Some(3.0)));
    }
}
