//! The planar family's [`Family`] implementation: the plant [`crate::planar::plant::Plant`] (its
//! [`crate::family::Space`] is beside the controllers' types, in [`crate::control`]).

use super::{coords, rates, Input, State};
use crate::contact::NormalForceLaw;
use crate::family::{Family, Planar};
use crate::params::{ActuatorLimits, PlantParams, Range};
use crate::planar::plant::{Loads, Plant};
use nalgebra::Vector3;

// the planar reference sample's set points (here, beside the family: `reference` stands below
// `family` and imports none of it)
crate::family::set_points!(crate::reference::ReferenceSample);

impl Family for Planar {
    const NAME: &'static str = "planar";
    const STATE_NAMES: &'static [&'static str] =
        &["x", "y", "theta", "d_m", "d_e", "x_dot", "y_dot", "theta_dot", "d_m_dot", "d_e_dot"];
    const INPUT_NAMES: &'static [&'static str] = &["T", "F", "f_m", "f_e"];

    type State = State;
    type Input = Input;
    type InputFlags = [bool; 4];
    type Loads = Loads;
    type Params = PlantParams;
    type Limits = ActuatorLimits;
    type Plant<L: NormalForceLaw> = Plant<L>;
    type Solver = Option<crate::planar::full_model::BodyFrameSolver>;

    crate::family::plant_methods!();

    #[inline]
    fn input_range(limits: &ActuatorLimits, i: usize) -> Range {
        [limits.thrust, limits.flap, limits.f_m, limits.f_e][i]
    }
    #[inline]
    fn solver<L: NormalForceLaw>(plant: &Plant<L>) -> Self::Solver {
        plant.solver()
    }
    #[inline]
    fn derivative<L: NormalForceLaw>(
        plant: &Plant<L>,
        solver: &Self::Solver,
        x: &State,
        u: &Input,
        in_contact: bool,
        loads: Option<&Loads>,
    ) -> State {
        plant.derivative(x, u, in_contact, loads, solver.as_ref())
    }
    #[inline]
    fn derivative_and_guard<L: NormalForceLaw>(
        plant: &Plant<L>,
        solver: &Self::Solver,
        x: &State,
        u: &Input,
        in_contact: bool,
        loads: Option<&Loads>,
    ) -> (State, f64) {
        plant.derivative_and_guard(x, u, in_contact, loads, solver.as_ref())
    }
    fn wall<L: NormalForceLaw>(plant: &Plant<L>) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
        let w = &plant.wall;
        w.exists()
            .then(|| (Vector3::new(w.x, 0.0, 0.0), Vector3::new(-1.0, 0.0, 0.0), Vector3::new(w.velocity, 0.0, 0.0)))
    }
    fn effector<L: NormalForceLaw>(plant: &Plant<L>, x: &State) -> (Vector3<f64>, Vector3<f64>) {
        let (q, qd) = (coords(x), rates(x));
        let f = crate::planar::kinematics::Frame::new(&q, plant.params.r, plant.params.h);
        let p = crate::planar::kinematics::p_e(&q, plant.params.r, plant.params.h);
        let v = crate::planar::kinematics::point_jacobian(&f, f.b, true) * qd;
        (Vector3::new(p.x, 0.0, p.y), Vector3::new(v.x, 0.0, v.y))
    }
}
