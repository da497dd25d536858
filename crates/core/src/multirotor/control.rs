//! Multirotor controllers (docs/multirotor.md, "Controllers"): what they measure
//! ([`MeasurementMr`]), follow ([`ReferenceMr`]) and return ([`OutputMr`]), and the shipped laws
//! ([`ShippedControllerMr`]):
//!
//! - `open-loop`: a constant input `[T_1 .. T_n, tau_1 .. tau_k]` (the contract's);
//! - `geometric`: the geometric tracking law on SE(3) of T. Lee, M. Leok, N. H. McClamroch,
//!   "Geometric tracking control of a quadrotor UAV on SE(3)", CDC 2010 (eqs. (15)-(16) there,
//!   written here with z up), its wrench allocated to the rotors ([`Allocation`]), and a
//!   joint-space PD with gravity compensation for the arm;
//! - `geometric-ff`: the same, with the arm's reaction wrench on the base fed forward — the
//!   paper's idea (the modified thrust vectoring eq. (16) and the feed-forward of eq. (21))
//!   generalised to a multirotor: the reaction is computed by recursive Newton-Euler at the
//!   measured state with the reference's joint accelerations ([`Multibody::arm_reaction`]);
//! - the six interaction laws on the geometric cascade ([`super::interaction`]).
//!
//! The laws' types live in [`super::space`] (what a law reads and returns) and
//! [`super::geometric`] (the geometric law), re-exported here; this module only dispatches, so
//! the interaction laws, which build on the geometric law, and this dispatch, which names them,
//! import each other's parts without a circle.

pub use super::geometric::{Geometric, GeometricGains};
#[allow(unused_imports)] // the docs' links
use super::rotors::Allocation;
pub use super::space::{MeasurementMr, OutputMr, ReferenceMr};
use super::InputMr;
use crate::control::Controller;
use crate::family::Multirotor;
#[allow(unused_imports)] // the docs' links
use crate::multibody::Multibody;

/// The laws a scenario file names (`controller.kind`). The geometric variant carries the model
/// (a few kB); the controller is built once per run and must stay `Copy` like the plant, so it is
/// not boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShippedControllerMr {
    /// `open-loop`: a constant input.
    OpenLoop(InputMr),
    /// `geometric` / `geometric-ff`.
    Geometric(Geometric),
    /// One of the six interaction laws on the geometric cascade ([`super::interaction`]).
    Interaction(super::interaction::InteractionMr),
}

impl Controller<Multirotor> for ShippedControllerMr {
    type Memory = super::interaction::LawMemoryMr;
    fn init(&self) -> super::interaction::LawMemoryMr {
        match self {
            ShippedControllerMr::Interaction(i) => i.init(),
            _ => Default::default(),
        }
    }
    fn update(
        &self,
        mem: &mut super::interaction::LawMemoryMr,
        t: f64,
        m: &MeasurementMr,
        r: &ReferenceMr,
    ) -> OutputMr {
        match self {
            ShippedControllerMr::OpenLoop(u) => OutputMr::from_command(*u),
            ShippedControllerMr::Geometric(g) => g.update(&m.state, r),
            ShippedControllerMr::Interaction(i) => i.update(mem, t, m, r),
        }
    }
}
