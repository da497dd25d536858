//! Shared by the 3-D benches: the 3-D plant with its input held, as a hybrid system for
//! `aeroarm_sim::integrate` (the benches' stand-in for the runner's 3-D system).

#![allow(dead_code)]

use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::rotation::{quat_from_euler, to_wxyz};
use aeroarm_core::spatial::{idx3, Input3, Loads3, State3};
use aeroarm_sim::integrate::HybridSystem;
use nalgebra::Vector3;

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

/// A general 3-D state: attitude off every axis, all rates and d_l non-zero, the effector 1 mm
/// into the wall plane (tilted by the attitude), moving in.
pub fn general_state(plant: &Plant3) -> State3 {
    let mut x = State3::zeros();
    x.fixed_rows_mut::<3>(idx3::P).copy_from(&Vector3::new(0.75, 0.02, 1.0));
    x.fixed_rows_mut::<4>(idx3::QUAT).copy_from(&to_wxyz(&quat_from_euler(Vector3::new(0.05, -0.02, 0.1))));
    x.fixed_rows_mut::<3>(idx3::JOINTS).copy_from(&Vector3::new(0.01, 0.02, 0.2));
    x.fixed_rows_mut::<3>(idx3::V).copy_from(&Vector3::new(0.01, 0.005, -0.02));
    x.fixed_rows_mut::<3>(idx3::OMEGA).copy_from(&Vector3::new(0.03, -0.05, 0.02));
    x.fixed_rows_mut::<3>(idx3::JOINT_RATES).copy_from(&Vector3::new(0.0, 0.01, 0.01));
    let (d, _) = plant.penetration(&x);
    x[idx3::D_E] += 1e-3 - d;
    x
}
