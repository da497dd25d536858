//! The multirotor family in the simulator (`docs/scenario-contract-multirotor.md`): scenario
//! files with `[plant] model = "multirotor"` ([`scenario`]: the URDF, the rotors, the
//! controller), and the family in the one runner ([`runner`]: rows, metrics, monitor, envelope).
//! The plant, its rotors and its controllers are the core's ([`aeroarm_core::multirotor`]); the
//! rigid-body dynamics are [`aeroarm_core::multibody`]'s, the URDF reader [`crate::urdf`].

pub mod realism;
pub mod runner;
pub mod scenario;

pub use runner::{run_mr, MemoryRecorderMr, MetricsMr, ModelMr, ReferenceSignalMr, RowMr, RunReportMr};
pub use scenario::{ControllerMrName, ScenarioMr, ScenarioMrFile, MODEL_MR};
