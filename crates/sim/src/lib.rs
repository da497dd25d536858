//! # aeroarm-sim
//!
//! Simulation on top of `aeroarm-core`: generic integrators ([`integrate`]), scenario loading and
//! validation ([`scenario`]), the design conditions evaluated for a scenario ([`check`]), and the
//! runner that owns time, zero-order-hold sampling and recording ([`runner`]); the 3-D vehicle
//! (`[plant] model = "full-3d"`) in [`spatial`].
#![warn(missing_docs)]

pub mod batch;
pub mod check;
pub mod check_text;
pub mod engine;
pub mod external;
pub mod family_check;
pub mod integrate;
pub mod loader;
pub mod multirotor;
pub mod planar;
pub mod px4;
pub mod realism;
pub mod runner;
pub mod scenario;
pub mod set_point;
pub mod spatial;
pub mod stops;
pub mod urdf;

pub use loader::AnyScenario;
