//! aeroarm figures and run comparisons, drawn from a run's output directory
//! (`trajectory.csv` + `summary.json`).
//!
//! - [`data`]: the run as its files hold it;
//! - [`chart`]: a figure as data (panels, series, bands, shaded spans) and its one renderer (PNG
//!   and SVG), shared by every family's figures and the campaign and bench figures;
//! - [`figures`]: the four figures (the paper's Fig. 4, arm joints, inputs with their saturation
//!   limits, contact), PNG and SVG, for one run or several overlaid;
//! - [`campaign`], [`bench`](mod@bench): the figures of a sweep and of a bench (box plots by controller
//!   and task, success rates), from plain data;
//! - [`compare`]: metrics computed from trajectories and the comparison tables;
//! - [`data3d`], [`data_mr`]: a 3-D and a multirotor run by column name; [`figures3d`]: their
//!   figures, one builder over figure descriptions ([`figures3d::SheetDef`]);
//! - [`scene3d`]: the 3-D scene as a display list, its vehicle ([`vehicle3d`]: the ducted fan, or
//!   a multirotor drawn from its URDF) a list of bodies of solids posed per row;
//! - [`scene`]: the animation's scene at one instant as a display list (world coordinates), and
//!   its compact form for view.html and the live page; [`raster`] draws it with tiny-skia (the
//!   GIFs of `aeroarm animate`).
//!
//! Without the default `render` feature only [`data`], [`compare`] and [`scene`] are built (no
//! plotters, tiny-skia or fonts): what the live page's wasm module uses.
//!
//! Plotting uses plotters without system font libraries: text is rasterized by ab_glyph from the
//! DejaVu Sans font embedded in this crate (`fonts/`, Bitstream Vera license).
#![warn(missing_docs)]

#[cfg(feature = "render")]
pub mod bench;
#[cfg(feature = "render")]
pub mod campaign;
#[cfg(feature = "render")]
pub mod chart;
pub mod compare;
pub mod data;
pub mod data3d;
pub mod data_mr;
#[cfg(feature = "render")]
pub mod figures;
#[cfg(feature = "render")]
pub mod figures3d;
#[cfg(test)]
pub(crate) mod fixture3d;
pub mod items3d;
pub mod orbit;
#[cfg(feature = "render")]
pub mod raster;
pub mod scene;
pub mod scene3d;
pub mod vehicle3d;

#[cfg(feature = "render")]
pub use chart::MAX_SERIES_POINTS;
pub use data::{Run, Trajectory, FIGURE_COLUMNS};
#[cfg(feature = "render")]
pub use figures::{draw_all, draw_all_in, Figure};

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
