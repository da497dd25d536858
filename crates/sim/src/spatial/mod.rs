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
//! Which loader a file needs is its `plant.model`: [`plant_model_of`] reads it without loading
//! the file; `"full-3d"` ([`MODEL_3D`]) is this module's, anything else (or nothing) is planar.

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

/// The `plant.model` of a 3-D scenario.
pub const MODEL_3D: &str = "full-3d";

/// The `plant.model` written in scenario text, if the text is TOML and has one (`None`: not
/// TOML, no `[plant]`, or no `model`: a planar scenario then, whose default model is "full").
pub fn plant_model_of(text: &str) -> Option<String> {
    let t: toml::Table = text.parse().ok()?;
    t.get("plant")?.as_table()?.get("model")?.as_str().map(str::to_string)
}

/// Whether scenario text is a 3-D scenario (`[plant] model = "full-3d"`).
pub fn is_3d(text: &str) -> bool {
    plant_model_of(text).as_deref() == Some(MODEL_3D)
}
