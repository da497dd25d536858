//! Interaction-control laws: the baselines a reviewer asks the paper's nested-saturation scheme
//! to be compared with, each a [`Controller`](crate::control::Controller) of its own, usable
//! directly (`Model::with_controller`) or by name from a scenario file (`controller.kind`, through
//! [`ShippedController`](crate::control::ShippedController)).
//!
//! Every law here is built on the paper's cascade ([`PaperLaws`](crate::control::PaperLaws)):
//! it changes the position loop, the arm loop, or both, and keeps the paper's modified thrust
//! vectoring (eq. 16) and attitude law (eqs. 20-22), so that the comparison isolates the
//! interaction strategy. Each module's documentation gives the law's equations, the source it
//! follows, its assumptions and its defaults on the Table I plant; each has a test of its defining
//! property.
//!
//! | `controller.kind` | type | what it changes |
//! |---|---|---|
//! | `paper-integral` | [`PaperIntegral`] | integral action (with anti-windup) on the UAV position loop |
//! | `impedance` | [`Impedance`] | the arm: Cartesian impedance of the end effector |
//! | `admittance` | [`Admittance`] | the arm's set point `d_e*`, shaped from the measured contact force |
//! | `energy-tank` | [`EnergyTank`] | the arm: `impedance` made passive by an energy tank |
//! | `hybrid-force` | [`HybridForce`] | the arm regulates the contact force f_c* along the wall normal (sensor), position along the wall |
//! | `observer-force` | [`ObserverForce`] | the same regulation on a momentum observer's estimate of f_c (no sensor), with an RLS wall stiffness |

pub mod admittance;
pub mod approach;
pub mod energy_tank;
pub mod frame;
pub mod hybrid_force;
pub mod impedance;
pub mod observer_force;
pub mod paper_integral;

pub use admittance::{Admittance, AdmittanceGains, AdmittanceMemory};
pub use energy_tank::{EnergyTank, EnergyTankGains, EnergyTankMemory};
pub use frame::{ContactCascade, WallFrame};
pub use hybrid_force::{ForceMode, HybridForce, HybridForceGains, HybridForceMemory};
pub use impedance::{Impedance, ImpedanceGains};
pub use observer_force::{ObserverForce, ObserverForceGains, ObserverForceMemory};
pub use paper_integral::{IntegralGains, IntegralMemory, PaperIntegral};
