//! The multirotor family's [`Family`] implementation (its [`crate::family::Space`] is in
//! [`super::space`]). The siblings are [`crate::planar`] and [`crate::spatial`].

use super::model::{LimitsMr, ParamsMr, PlantMr};
use super::{InputMr, LoadsMr, StateMr, INPUTS};
use crate::contact::NormalForceLaw;
use crate::family::{Family, Multirotor};
use crate::params::Range;

const _: () = assert!(<Multirotor as Family>::INPUT_NAMES.len() == INPUTS);

impl Family for Multirotor {
    const NAME: &'static str = "multirotor";
    const STATE_NAMES: &'static [&'static str] = &[
        "x", "y", "z", "qw", "qx", "qy", "qz", "q_1", "q_2", "q_3", "q_4", "q_5", "q_6", "q_7", "q_8", "x_dot",
        "y_dot", "z_dot", "omega_x", "omega_y", "omega_z", "qd_1", "qd_2", "qd_3", "qd_4", "qd_5", "qd_6", "qd_7",
        "qd_8", "thrust_1", "thrust_2", "thrust_3", "thrust_4", "thrust_5", "thrust_6", "thrust_7", "thrust_8",
    ];
    /// All [`INPUTS`] of them (the capacity's; a run names its joints' efforts `tau_<joint>`).
    const INPUT_NAMES: &'static [&'static str] = &[
        "T_1", "T_2", "T_3", "T_4", "T_5", "T_6", "T_7", "T_8", "tau_1", "tau_2", "tau_3", "tau_4", "tau_5", "tau_6",
        "tau_7", "tau_8",
    ];

    type State = StateMr;
    type Input = InputMr;
    type InputFlags = [bool; INPUTS];
    type Loads = LoadsMr;
    type Params = ParamsMr;
    type Limits = LimitsMr;
    type Plant<L: NormalForceLaw> = PlantMr<L>;
    type Solver = ();

    #[inline]
    fn input_range(limits: &LimitsMr, i: usize) -> Range {
        limits.ranges[i]
    }

    crate::family::plant_methods!(plane);
}
