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
//! No family owns the crate root: each plant family is a sibling module over the neutral
//! [`family`] traits. The paper's planar vehicle is [`planar`] (`q = [x, y, theta, d_m, d_e]`,
//! `u = [T, F, f_m, f_e]`, state `[q, q_dot]`, its kinematics, full and reduced models and
//! plant), the 3-D case [`spatial`], the URDF multirotor [`multirotor`]. Everything is SI: m, kg,
//! s, rad, N.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod conditions;
pub mod contact;
pub mod control;
pub mod family;
pub mod interaction;
pub mod lanes;
pub mod math;
pub mod multibody;
pub mod multirotor;
pub mod params;
pub mod planar;
pub mod reference;
pub mod spatial;
pub mod stops;

pub use nalgebra;
