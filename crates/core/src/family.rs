//! What a plant family is: the seam between one vehicle model and the machinery around it
//! (controllers, the runner, realism, monitor, outputs).
//!
//! A family is a zero-sized marker type ([`Planar`], [`Spatial`]) implementing [`Space`] (what a
//! controller measures, follows and returns: [`crate::control::Controller`] is generic over it)
//! and [`Family`] (the plant's state, inputs, loads, parameters, its derivative, contact guard and
//! effector kinematics, and the contact frame every interaction metric is written in). The
//! families are sibling implementations: [`crate::planar`] (the paper's vehicle) and
//! [`crate::spatial`] (the 3-D one). This module depends on neither, so nothing here closes an
//! import circle (`control` reads [`Space`] from here, the families read `control`).
//!
//! ## The common embedding
//! Family-neutral quantities (the effector's position and velocity, the wall's normal) are
//! inertial 3-vectors. The planar family lives in the inertial x-z plane: planar `(x, y)` is 3-D
//! `(x, 0, z)` (the convention of `spatial::from_planar` and of `Plane::from_planar`), so the
//! planar wall `x = x_bar` is the plane through `[x_bar, 0, 0]` with normal `[-1, 0, 0]`.

use crate::contact::{ContactState, NormalForceLaw};
use crate::params::Range;
use nalgebra::Vector3;

/// What a controller of a family reads at a sample, follows and returns.
/// [`crate::control::Controller`] is generic over it (planar by default), so one trait serves
/// every plant and a law names what it measures, follows and commands.
pub trait Space {
    /// What the law reads at a sample.
    type Measurement: Clone + core::fmt::Debug;
    /// The reference sample it follows.
    type Reference: Clone + core::fmt::Debug;
    /// What it returns.
    type Output: Clone + core::fmt::Debug;
}

/// A family's inputs by index, in [`Family::INPUT_NAMES`] order: what [`Family::input`] and
/// [`Family::input_from`] read and build by default. Implemented for `[f64; M]` (an input that
/// is its values) and the shipped families' input structs.
pub trait InputValues: Sized {
    /// Input `i`.
    fn value(&self, i: usize) -> f64;
    /// The input with the values `values` (at least as many as there are inputs).
    fn from_values(values: &[f64]) -> Self;
}

impl<const M: usize> InputValues for [f64; M] {
    #[inline]
    fn value(&self, i: usize) -> f64 {
        self[i]
    }
    #[inline]
    fn from_values(values: &[f64]) -> Self {
        let mut u = [0.0; M];
        u.copy_from_slice(&values[..M]);
        u
    }
}

/// What a controller reads at a control sample: the (measured) state and the force sensor's
/// reading. Every shipped family's measurement is one (`control::Measurement`,
/// `spatial::Measurement3`, `multirotor::MeasurementMr` are `Reading<State>`, `Reading<State3>`,
/// `Reading<StateMr>`), ready for a new family's [`Space::Measurement`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading<S> {
    /// The state as the sensors report it (the true state when no sensor model is configured).
    pub state: S,
    /// The force/torque sensor's reading of the contact force along the wall normal, f_c \[N\]
    /// (positive when the wall pushes the end effector; the true f_c at the sample when no force
    /// sensor model is configured: an ideal sensor). Laws without a force sensor ignore it.
    pub contact_force: f64,
}

impl<S> Reading<S> {
    /// A measurement of `state` with a contact-force reading `contact_force` \[N\].
    #[inline]
    pub const fn new(state: S, contact_force: f64) -> Self {
        Self { state, contact_force }
    }
}

/// A measurement built from the state and the force reading, and the state it carries: what
/// [`Family::measurement`]'s and [`Family::measured_state`]'s defaults use. Implemented by
/// [`Reading`].
pub trait Measured<S> {
    /// The measurement of `state` with the force reading `contact_force` \[N\].
    fn of(state: S, contact_force: f64) -> Self;
    /// The state it carries.
    fn state(&self) -> &S;
    /// The force sensor's reading of f_c \[N\] (NaN: none).
    fn contact_force(&self) -> f64;
}

impl<S> Measured<S> for Reading<S> {
    #[inline]
    fn of(state: S, contact_force: f64) -> Self {
        Self::new(state, contact_force)
    }
    #[inline]
    fn state(&self) -> &S {
        &self.state
    }
    #[inline]
    fn contact_force(&self) -> f64 {
        self.contact_force
    }
}

/// A reference sample with a contact-force set point: what [`Family::force_set_point`]'s
/// default reads.
pub trait ForceSetPoint {
    /// The force set point f_c* \[N\] (0 without one).
    fn force_set_point(&self) -> f64;
}

/// A reference sample with an arm-reach set point d_e*: what the contact cascade's
/// `d_e_set_point` and `shift_d_e` defaults ([`crate::interaction::ContactCascade`]) read and shift.
pub trait ReachSetPoint {
    /// d_e* and its time derivatives \[m, m/s, m/s^2\].
    fn d_e(&self) -> &crate::reference::Sample;
    /// The same, to shift (the admittance's shaped set point).
    fn d_e_mut(&mut self) -> &mut crate::reference::Sample;
}

/// [`ForceSetPoint`] and [`ReachSetPoint`] for a reference sample with the fields `f_c` and `d_e`
/// (both [`crate::reference::Sample`]s): every shipped family's.
macro_rules! set_points {
    ($ty:ty) => {
        impl $crate::family::ForceSetPoint for $ty {
            #[inline]
            fn force_set_point(&self) -> f64 {
                self.f_c.value
            }
        }
        impl $crate::family::ReachSetPoint for $ty {
            #[inline]
            fn d_e(&self) -> &$crate::reference::Sample {
                &self.d_e
            }
            #[inline]
            fn d_e_mut(&mut self) -> &mut $crate::reference::Sample {
                &mut self.d_e
            }
        }
    };
}
pub(crate) use set_points;

/// A control output made of the commanded input, the applied (clamped) one and which inputs
/// were clamped: what [`Family::applied`]'s and [`Family::clamp_output`]'s defaults read and
/// write. Implemented by [`Command`] and, through [`commanded_output!`](crate::commanded_output),
/// by every shipped family's output.
pub trait Commanded<I, Flags> {
    /// The input commanded before clamping.
    fn commanded(&self) -> &I;
    /// The input applied.
    fn applied(&self) -> I;
    /// Set the applied input and the clamped flags.
    fn set_applied(&mut self, input: I, saturated: Flags);
}

/// [`Commanded`] for an output struct with the fields `commanded`, `input` (both of input type
/// `$input`) and `saturated` (`$flags`): `commanded_output!(MyOutput, [f64; 2], [bool; 2]);`.
#[macro_export]
macro_rules! commanded_output {
    ($ty:ty, $input:ty, $flags:ty) => {
        impl $crate::family::Commanded<$input, $flags> for $ty {
            #[inline]
            fn commanded(&self) -> &$input {
                &self.commanded
            }
            #[inline]
            fn applied(&self) -> $input {
                self.input
            }
            #[inline]
            fn set_applied(&mut self, input: $input, saturated: $flags) {
                self.input = input;
                self.saturated = saturated;
            }
        }
    };
}

/// A control output that is the commanded input, the applied (clamped) one and which inputs
/// were clamped: the common core of every shipped family's output, ready for a new family's
/// [`Space::Output`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command<I, Flags> {
    /// Inputs commanded before clamping.
    pub commanded: I,
    /// Inputs applied (clamped to the actuator ranges by the runner).
    pub input: I,
    /// Which inputs were clamped.
    pub saturated: Flags,
}

impl<I: Copy, Flags: Default> Command<I, Flags> {
    /// The output commanding `u` (applied as it is until the runner clamps it).
    pub fn new(u: I) -> Self {
        Self { commanded: u, input: u, saturated: Flags::default() }
    }
}

impl<I: Copy, Flags> Commanded<I, Flags> for Command<I, Flags> {
    #[inline]
    fn commanded(&self) -> &I {
        &self.commanded
    }
    #[inline]
    fn applied(&self) -> I {
        self.input
    }
    #[inline]
    fn set_applied(&mut self, input: I, saturated: Flags) {
        self.input = input;
        self.saturated = saturated;
    }
}

/// The planar vehicle of the paper (its family: [`crate::planar`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Planar;

/// The 3-D vehicle (its family: [`crate::spatial`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Spatial;

/// The multirotor with an articulated arm from URDF (its family: [`crate::multirotor`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Multirotor;

/// The contact frame at a state: where the end effector is and how it moves relative to the
/// wall, in the common inertial embedding (module docs). Every interaction quantity (force
/// error, steady contact, the laws' force direction) is read along `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactFrame {
    /// End-effector position p_e \[m\], inertial.
    pub effector: Vector3<f64>,
    /// End-effector velocity p_e_dot \[m/s\], inertial.
    pub velocity: Vector3<f64>,
    /// The wall's unit normal into the free side (NaN without a wall).
    pub normal: Vector3<f64>,
    /// A point of the wall's surface at this instant \[m\] (NaN without a wall).
    pub wall_point: Vector3<f64>,
    /// The wall's velocity \[m/s\] (0 for a fixed wall, NaN without a wall).
    pub wall_velocity: Vector3<f64>,
}

impl ContactFrame {
    /// Penetration `delta = -n . (p_e - point)` \[m\]: the effector's coordinate along the
    /// inward normal, measured from the surface (positive inside the wall; NaN without a wall).
    #[inline]
    pub fn penetration(&self) -> f64 {
        -self.normal.dot(&(self.effector - self.wall_point))
    }

    /// Penetration rate `delta_dot = -n . (p_e_dot - v_wall)` \[m/s\].
    #[inline]
    pub fn penetration_rate(&self) -> f64 {
        -self.normal.dot(&(self.velocity - self.wall_velocity))
    }

    /// The effector's velocity relative to the wall, along it (normal part removed) \[m/s\]:
    /// what friction acts on.
    #[inline]
    pub fn tangential_velocity(&self) -> Vector3<f64> {
        let v = self.velocity - self.wall_velocity;
        v - self.normal * self.normal.dot(&v)
    }
}

/// A plant family: everything the runner, the realism models, the monitor and the outputs need
/// to know about one vehicle model, with the plant's physics behind `derivative`, `guard` and
/// `effector`. Implementations: [`Planar`] ([`crate::planar`]) and [`Spatial`]
/// ([`crate::spatial`]).
///
/// The dimensions are associated types (`State`, `Input`, `InputFlags` are fixed-size vectors
/// and arrays), so a family is compiled per family without boxing; names are listed once here
/// (`STATE_NAMES`, `INPUT_NAMES`) for every front end.
pub trait Family:
    Space<
        Measurement: Measured<Self::State>,
        Reference: ForceSetPoint,
        Output: Commanded<Self::Input, Self::InputFlags>,
    > + Copy
    + Default
    + core::fmt::Debug
    + Send
    + Sync
    + 'static
{
    /// The family's name as `[plant] model`-level text and in messages (`"planar"`, `"3d"`).
    const NAME: &'static str;
    /// Names of the integrated state's entries, in order (one per entry of `State`).
    const STATE_NAMES: &'static [&'static str];
    /// Names of the inputs, in order (one per input; the CSV's `u_*`/`*_cmd` suffixes).
    const INPUT_NAMES: &'static [&'static str];

    /// The integrated plant state (a fixed-size vector, indexable by entry).
    type State: Copy + core::fmt::Debug + PartialEq + Send + Sync + core::ops::Index<usize, Output = f64>;
    /// The plant's inputs.
    type Input: Copy + core::fmt::Debug + Default + PartialEq + Send + Sync + InputValues;
    /// One flag per input (which inputs were clamped), `[bool; inputs]`.
    type InputFlags: Copy + core::fmt::Debug + Default + PartialEq + AsRef<[bool]> + AsMut<[bool]>;
    /// External point forces besides the inputs (wind, gusts, pushes) \[N\].
    type Loads: Copy + core::fmt::Debug + Default + PartialEq + Send + Sync;
    /// Mechanical parameters.
    type Params: Clone + core::fmt::Debug + PartialEq;
    /// Actuator ranges (what every command is clamped to).
    type Limits: Clone + core::fmt::Debug + PartialEq;
    /// The true plant (parameters and wall) with normal-force law `L`.
    type Plant<L: NormalForceLaw>: Copy + core::fmt::Debug;
    /// Parameter-only data the plant's derivative reuses over a run (the planar full model's
    /// solver; `()` where there is none), built once by [`Family::solver`].
    type Solver: Copy + core::fmt::Debug + Default;

    /// Input `i` (in [`Family::INPUT_NAMES`] order). Default: [`InputValues::value`].
    fn input(u: &Self::Input, i: usize) -> f64 {
        u.value(i)
    }
    /// The input with the values `values` (in [`Family::INPUT_NAMES`] order). Default:
    /// [`InputValues::from_values`].
    fn input_from(values: &[f64]) -> Self::Input {
        Self::Input::from_values(values)
    }
    /// The range of input `i` in `limits`.
    fn input_range(limits: &Self::Limits, i: usize) -> Range;
    /// `u` clamped to `limits`, and which inputs were clamped.
    fn clamp(limits: &Self::Limits, u: &Self::Input) -> (Self::Input, Self::InputFlags) {
        let mut values = [0.0; MAX_INPUTS];
        let mut flags = Self::InputFlags::default();
        for (i, f) in flags.as_mut().iter_mut().enumerate() {
            let (v, s) = Self::input_range(limits, i).clamp(Self::input(u, i));
            values[i] = v;
            *f = s;
        }
        (Self::input_from(&values[..Self::INPUT_NAMES.len()]), flags)
    }

    /// What an ideal sensor reports: the state and the contact-force reading f_c \[N\].
    /// Default: [`Measured::of`].
    #[inline]
    fn measurement(state: &Self::State, contact_force: f64) -> Self::Measurement {
        Self::Measurement::of(*state, contact_force)
    }
    /// The state a measurement carries. Default: [`Measured::state`].
    #[inline]
    fn measured_state(m: &Self::Measurement) -> &Self::State {
        m.state()
    }
    /// The force set point f_c* \[N\] of a reference sample (0 without one). Default:
    /// [`ForceSetPoint::force_set_point`].
    #[inline]
    fn force_set_point(r: &Self::Reference) -> f64 {
        r.force_set_point()
    }
    /// The applied (clamped) input of a control output. Default: [`Commanded::applied`].
    #[inline]
    fn applied(out: &Self::Output) -> Self::Input {
        out.applied()
    }
    /// Clamp a control output's command to `limits` (its applied input and flags recomputed).
    /// Default: the commanded input through [`Family::clamp`].
    #[inline]
    fn clamp_output(out: &mut Self::Output, limits: &Self::Limits) {
        let (input, saturated) = Self::clamp(limits, out.commanded());
        out.set_applied(input, saturated);
    }

    /// The plant's parameters.
    fn params<L: NormalForceLaw>(plant: &Self::Plant<L>) -> &Self::Params;
    /// The parameter-only solver data for `plant` (once per run). Default: `Solver::default()`
    /// (a family without one, `Solver = ()`).
    fn solver<L: NormalForceLaw>(plant: &Self::Plant<L>) -> Self::Solver {
        let _ = plant;
        Self::Solver::default()
    }
    /// The state derivative with input `u` held, in contact mode `in_contact`, with external
    /// loads (`None`: no disturbance model).
    fn derivative<L: NormalForceLaw>(
        plant: &Self::Plant<L>,
        solver: &Self::Solver,
        x: &Self::State,
        u: &Self::Input,
        in_contact: bool,
        loads: Option<&Self::Loads>,
    ) -> Self::State;
    /// Guard of the contact mode: positive while `in_contact` is the right mode for `x` (1
    /// without a wall); a zero crossing inside a step is an onset or a release.
    fn guard<L: NormalForceLaw>(plant: &Self::Plant<L>, x: &Self::State, in_contact: bool) -> f64;
    /// [`Family::derivative`] and [`Family::guard`] at the same state (a family may share work
    /// between them; the numbers must be bit for bit the two calls').
    #[inline]
    fn derivative_and_guard<L: NormalForceLaw>(
        plant: &Self::Plant<L>,
        solver: &Self::Solver,
        x: &Self::State,
        u: &Self::Input,
        in_contact: bool,
        loads: Option<&Self::Loads>,
    ) -> (Self::State, f64) {
        (Self::derivative(plant, solver, x, u, in_contact, loads), Self::guard(plant, x, in_contact))
    }
    /// The contact mode a state is in when nothing else is known (start of a run).
    fn contact_mode<L: NormalForceLaw>(plant: &Self::Plant<L>, x: &Self::State) -> bool {
        Self::has_wall(plant) && Self::guard(plant, x, true) > 0.0
    }
    /// Contact quantities at a state by the contract's force law.
    fn contact_state<L: NormalForceLaw>(plant: &Self::Plant<L>, x: &Self::State) -> ContactState;
    /// Whether the plant has a wall. Default: whether [`Family::wall`] gives one.
    fn has_wall<L: NormalForceLaw>(plant: &Self::Plant<L>) -> bool {
        Self::wall(plant).is_some()
    }
    /// The wall's `(point, unit normal into the free side, velocity)` in the common embedding;
    /// `None` without a wall.
    fn wall<L: NormalForceLaw>(plant: &Self::Plant<L>) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)>;
    /// End-effector position \[m\] and velocity \[m/s\] at a state, in the common embedding.
    fn effector<L: NormalForceLaw>(plant: &Self::Plant<L>, x: &Self::State) -> (Vector3<f64>, Vector3<f64>);
    /// The contact frame at a state (effector kinematics and the wall).
    fn contact_frame<L: NormalForceLaw>(plant: &Self::Plant<L>, x: &Self::State) -> ContactFrame {
        let (effector, velocity) = Self::effector(plant, x);
        let nan = Vector3::repeat(f64::NAN);
        let (wall_point, normal, wall_velocity) = Self::wall(plant).unwrap_or((nan, nan, nan));
        ContactFrame { effector, velocity, normal, wall_point, wall_velocity }
    }
}

/// The most inputs a family may have (the size of [`Family::clamp`]'s scratch array).
pub const MAX_INPUTS: usize = 16;

/// The [`Family`] methods that hand the plant's own answers through, written once for the
/// families whose `Plant<L>` has them: `plant_methods!()` gives `params` (the plant's `params`
/// field), `guard` and `contact_state` (its methods of those names); `plant_methods!(plane)`
/// adds `derivative` (a plant without a [`Family::Solver`]), `wall` (a [`crate::spatial::Plane`]
/// wall's point, normal and velocity) and `effector` (its method of that name).
macro_rules! plant_methods {
    () => {
        #[inline]
        fn params<L: $crate::contact::NormalForceLaw>(plant: &Self::Plant<L>) -> &Self::Params {
            &plant.params
        }
        #[inline]
        fn guard<L: $crate::contact::NormalForceLaw>(plant: &Self::Plant<L>, x: &Self::State, in_contact: bool) -> f64 {
            plant.guard(x, in_contact)
        }
        #[inline]
        fn contact_state<L: $crate::contact::NormalForceLaw>(
            plant: &Self::Plant<L>,
            x: &Self::State,
        ) -> $crate::contact::ContactState {
            plant.contact_state(x)
        }
    };
    (plane) => {
        $crate::family::plant_methods!();
        #[inline]
        fn derivative<L: $crate::contact::NormalForceLaw>(
            plant: &Self::Plant<L>,
            _solver: &(),
            x: &Self::State,
            u: &Self::Input,
            in_contact: bool,
            loads: Option<&Self::Loads>,
        ) -> Self::State {
            plant.derivative(x, u, in_contact, loads)
        }
        fn wall<L: $crate::contact::NormalForceLaw>(
            plant: &Self::Plant<L>,
        ) -> Option<(nalgebra::Vector3<f64>, nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)> {
            let w = &plant.wall;
            w.exists().then_some((w.point, w.normal, w.velocity))
        }
        #[inline]
        fn effector<L: $crate::contact::NormalForceLaw>(
            plant: &Self::Plant<L>,
            x: &Self::State,
        ) -> (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>) {
            plant.effector(x)
        }
    };
}
pub(crate) use plant_methods;
