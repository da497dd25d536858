//! # aeroarm-core
//!
//! The `no_std` core of aeroarm: everything a flight computer needs and nothing it does not.
//! Kinematics (Sec. II-A), the full Lagrangian model (Sec. II-B), the approximated model
//! (Sec. II-C, eqs. 4-6), compliant wall contact, saturation functions and the controllers of
//! Sec. III, plus reference signals with analytic derivatives.
//!
//! Equation numbers refer to F. Forte, R. Naldi, A. Macchelli, L. Marconi, *On the Control of an
//! Aerial Manipulator Interacting with the Environment* (ICRA 2014). Conventions and errata are
//! documented next to the code that adopts them and in `docs/conventions.md`.
//!
//! Coordinates are always `q = [x, y, theta, d_m, d_e]` and inputs `u = [T, F, f_m, f_e]`.
//! The plant state is `[q, q_dot]` (10 numbers). Everything is SI: m, kg, s, rad, N.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod conditions;
pub mod contact;
pub mod control;
pub mod family;
pub mod full_model;
pub mod interaction;
pub mod kinematics;
pub mod lanes;
pub mod math;
pub mod multibody;
pub mod multirotor;
pub mod params;
pub mod planar;
pub mod plant;
pub mod reduced_model;
pub mod reference;
pub mod spatial;
pub mod stops;

pub use nalgebra;

// The planar family's state, coordinates and inputs live in [`planar`]; they stay reachable
// from the crate root too, for the code written against them before the families were siblings
// (docs/library.md, "Migrating").
pub use planar::{coords, idx, rates, state_from, Coords, Input, State};
