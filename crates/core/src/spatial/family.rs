//! The 3-D family's [`Family`] implementation: the plant [`Plant3`] (its
//! [`crate::family::Space`] is beside the controllers' types, in [`super::control`]). The planar
//! sibling is [`crate::planar`].

use super::model::Plant3;
use super::{ActuatorLimits3, Input3, Loads3, Params3, State3};
use crate::contact::NormalForceLaw;
use crate::family::{Family, Spatial};
use crate::params::Range;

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
    fn input_range(limits: &ActuatorLimits3, i: usize) -> Range {
        limits.range(i)
    }

    crate::family::plant_methods!(plane);
}
