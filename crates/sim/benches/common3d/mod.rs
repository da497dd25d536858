//! Shared by the 3-D benches: the 3-D plant with its input held, as a hybrid system for
//! `aeroarm_sim::integrate` (the benches' stand-in for the runner's 3-D system).

#![allow(dead_code)]

use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::{Input3, Loads3, State3};
use aeroarm_sim::integrate::HybridSystem;

/// `plant` with `input` and `loads` held; the mode is "in contact", the guard the plant's.
pub struct Held3<'a> {
    /// The plant.
    pub plant: &'a Plant3,
    /// The held input.
    pub input: Input3,
    /// Held loads (`None`: none).
    pub loads: Option<Loads3>,
}

impl HybridSystem<19> for Held3<'_> {
    type Mode = bool;
    #[inline]
    fn derivative(&self, _t: f64, x: &State3, in_contact: bool) -> State3 {
        self.plant.derivative(x, &self.input, in_contact, self.loads.as_ref())
    }
    #[inline]
    fn guard(&self, _t: f64, x: &State3, in_contact: bool) -> f64 {
        self.plant.guard(x, in_contact)
    }
    fn switch(&self, _t: f64, x: &State3, in_contact: bool) -> (bool, State3) {
        (!in_contact, *x)
    }
}
