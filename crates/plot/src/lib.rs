//! aeroarm figures and run comparisons, drawn from a run's output directory
//! (`trajectory.csv` + `summary.json`).
//!
//! - [`data`]: the run as its files hold it;
//! - [`figures`]: the four figures (the paper's Fig. 4, arm joints, inputs with their saturation
//!   limits, contact), PNG and SVG, for one run or several overlaid;
//! - [`compare`]: metrics computed from trajectories and the comparison tables.
//!
//! Plotting uses plotters without system font libraries: text is rasterized by ab_glyph from the
//! DejaVu Sans font embedded in this crate (`fonts/`, Bitstream Vera license).

pub mod campaign;
pub mod compare;
pub mod data;
pub mod figures;

pub use data::{Run, Trajectory, FIGURE_COLUMNS};
pub use figures::{draw_all, Figure};

use std::path::PathBuf;

/// Why a figure or table could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file could not be read or written.
    #[error("{}: {source}{hint}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
        /// What it probably means.
        hint: &'static str,
    },
    /// A file's content is not what a completed run writes.
    #[error("{origin}: {message}")]
    Data {
        /// The file (or other source).
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// Drawing failed.
    #[error("drawing failed: {0}")]
    Draw(String),
}
