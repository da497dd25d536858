//! The 3-D family's [`Family`] and [`Space`] implementations: the plant [`Plant3`], the
//! controllers' [`Measurement3`], [`ReferenceSample3`] and [`ControlOutput3`]. The planar sibling
//! is [`crate::planar`].

use super::control::{ControlOutput3, Measurement3, ReferenceSample3};
use super::model::Plant3;
use super::{ActuatorLimits3, Input3, Loads3, Params3, State3};
use crate::contact::{ContactState, NormalForceLaw};
use crate::family::{Family, Space, Spatial};
use crate::params::Range;
use nalgebra::Vector3;

impl Space for Spatial {
    type Measurement = Measurement3;
    type Reference = ReferenceSample3;
    type Output = ControlOutput3;
}

impl Family for Spatial {
    const NAME: &'static str = "3d";
    const STATE_NAMES: &'static [&'static str] = &[
        "x", "y", "z", "qw", "qx", "qy", "qz", "d_m", "d_l", "d_e", "x_dot", "y_dot", "z_dot", "omega_x", "omega_y",
        "omega_z", "d_m_dot", "d_l_dot", "d_e_dot",
    ];
    const INPUT_NAMES: &'static [&'static str] = &["T", "F_x", "F_y", "tau_z", "f_m", "f_l", "f_e"];

    type State = State3;
    type Input = Input3;
    type InputFlags = [bool; 7];
    type Loads = Loads3;
    type Params = Params3;
    type Limits = ActuatorLimits3;
    type Plant<L: NormalForceLaw> = Plant3<L>;
    type Solver = ();

    #[inline]
    fn input(u: &Input3, i: usize) -> f64 {
        u.to_array()[i]
    }
    #[inline]
    fn input_from(v: &[f64]) -> Input3 {
        Input3::from_array([v[0], v[1], v[2], v[3], v[4], v[5], v[6]])
    }
    #[inline]
    fn input_range(limits: &ActuatorLimits3, i: usize) -> Range {
        limits.range(i)
    }
    #[inline]
    fn params<L: NormalForceLaw>(plant: &Plant3<L>) -> &Params3 {
        &plant.params
    }
    #[inline]
    fn solver<L: NormalForceLaw>(_plant: &Plant3<L>) {}
    #[inline]
    fn derivative<L: NormalForceLaw>(
        plant: &Plant3<L>,
        _solver: &(),
        x: &State3,
        u: &Input3,
        in_contact: bool,
        loads: Option<&Loads3>,
    ) -> State3 {
        plant.derivative(x, u, in_contact, loads)
    }
    #[inline]
    fn guard<L: NormalForceLaw>(plant: &Plant3<L>, x: &State3, in_contact: bool) -> f64 {
        plant.guard(x, in_contact)
    }
    #[inline]
    fn contact_state<L: NormalForceLaw>(plant: &Plant3<L>, x: &State3) -> ContactState {
        plant.contact_state(x)
    }
    fn wall<L: NormalForceLaw>(plant: &Plant3<L>) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
        let w = &plant.wall;
        w.exists().then_some((w.point, w.normal, w.velocity))
    }
    #[inline]
    fn effector<L: NormalForceLaw>(plant: &Plant3<L>, x: &State3) -> (Vector3<f64>, Vector3<f64>) {
        plant.effector(x)
    }
}
