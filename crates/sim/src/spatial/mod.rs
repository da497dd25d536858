//! The 3-D vehicle in the simulator (`docs/scenario-contract-3d.md`): scenario files with
//! `[plant] model = "full-3d"` ([`scenario`]), their realism models ([`realism`]), the runner
//! ([`runner`]: the 3-D family in the one runner of [`crate::runner`], with [`Model3`] and
//! [`SimData3`] its `Model<Spatial, ..>` and `SimData<Spatial, ..>`, and [`run3`]) and the conversion of a planar scenario into the 3-D one that has
//! the planar motion inside it ([`convert`]).
//!
//! The integrators of [`crate::integrate`] are generic over the state size: the 3-D plant is a
//! [`crate::integrate::HybridSystem`]`<19>` ([`HeldInput3`], the runner's one `Held` system)
//! stepped by the same RK4 and Dormand-Prince, with contact onset and release located exactly as
//! in the plane.
//!
//! Which loader a file needs is its `plant.model`, read by the one registry of families
//! ([`crate::scenario::Family`]); [`crate::AnyScenario`] loads a file of either family.

pub mod check;
pub mod convert;
pub mod realism;
pub mod runner;
pub mod scenario;

pub use runner::{
    plant_at, run3, HeldInput3, MemoryRecorder3, Metrics3, Model3, PlaneMotion, ReferenceSignal3, Row3, RunReport3,
    SimData3,
};
pub use scenario::{Scenario3, Scenario3File};

pub use crate::scenario::MODEL_3D;
