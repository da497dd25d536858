//! The planar family: the paper's vehicle in the vertical plane (Sec. II), its state
//! `[q, q_dot]` with `q = [x, y, theta, d_m, d_e]`, its inputs `u = [T, F, f_m, f_e]`, and its
//! [`crate::family::Family`] implementation over [`plant::Plant`] ([`family`]), with its kinematics
//! ([`kinematics`]), full model ([`full_model`]), reduced model ([`reduced_model`]) and plant
//! ([`plant`]). The 3-D sibling is [`crate::spatial`].
//!
//! In the families' common embedding (see [`crate::family`]) the plane is the inertial x-z
//! plane: planar `(x, y)` is `(x, 0, z)`, the wall `x = x_bar` has normal `[-1, 0, 0]`.

pub mod family;
pub mod full_model;
pub mod kinematics;
pub mod lanes;
pub mod plant;
pub mod reduced_model;

/// Generalized coordinates `q = [x, y, theta, d_m, d_e]` [m, m, rad, m, m].
pub type Coords = nalgebra::SVector<f64, 5>;
/// Plant state `[q, q_dot]`.
pub type State = nalgebra::SVector<f64, 10>;

/// Index of each generalized coordinate in `q` (and, offset by 5, of its rate in the state).
pub mod idx {
    /// Lateral position x of the UAV c.g. \[m\].
    pub const X: usize = 0;
    /// Vertical position y of the UAV c.g. \[m\].
    pub const Y: usize = 1;
    /// Attitude theta \[rad\].
    pub const THETA: usize = 2;
    /// First prismatic joint d_m \[m\] (along the body y axis).
    pub const D_M: usize = 3;
    /// Second prismatic joint d_e \[m\] (along the body x axis).
    pub const D_E: usize = 4;
    /// Offset of the rates in the state vector.
    pub const RATE: usize = 5;
}

/// Build a state from positions and rates.
#[inline]
pub fn state_from(q: &Coords, q_dot: &Coords) -> State {
    let mut s = State::zeros();
    s.fixed_rows_mut::<5>(0).copy_from(q);
    s.fixed_rows_mut::<5>(5).copy_from(q_dot);
    s
}

/// Positions `q` of a state.
#[inline]
pub fn coords(s: &State) -> Coords {
    s.fixed_rows::<5>(0).into_owned()
}

/// Rates `q_dot` of a state.
#[inline]
pub fn rates(s: &State) -> Coords {
    s.fixed_rows::<5>(5).into_owned()
}

/// The inputs `u = [T, F, f_m, f_e]` of the paper.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Input {
    /// Propeller thrust T \[N\], along the body y axis through the c.g.
    pub thrust: f64,
    /// Flap force F \[N\], along the body x axis, applied at c_b = [0, -c] (torque tau = F c).
    pub flap: f64,
    /// Joint force f_m \[N\] of the first prismatic joint (d_m).
    pub f_m: f64,
    /// Joint force f_e \[N\] of the second prismatic joint (d_e).
    pub f_e: f64,
}

impl Input {
    /// From the array `[T, F, f_m, f_e]`.
    pub const fn from_array(u: [f64; 4]) -> Self {
        Self { thrust: u[0], flap: u[1], f_m: u[2], f_e: u[3] }
    }
    /// As the array `[T, F, f_m, f_e]`.
    pub const fn to_array(self) -> [f64; 4] {
        [self.thrust, self.flap, self.f_m, self.f_e]
    }
}

impl crate::family::InputValues for Input {
    #[inline]
    fn value(&self, i: usize) -> f64 {
        self.to_array()[i]
    }
    #[inline]
    fn from_values(v: &[f64]) -> Self {
        Self::from_array([v[0], v[1], v[2], v[3]])
    }
}
