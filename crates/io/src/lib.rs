//! # aeroarm-io
//!
//! The output files of a run, defined once:
//! - [`columns`]: the column table of `trajectory.csv` ([`COLUMNS`]: name, unit, description,
//!   accessor over the runner's [`Row`](aeroarm_sim::runner::Row)) and its typed handle [`Col`];
//! - [`trajectory`]: writing it ([`RowWriter`], [`CsvRecorder`] with `.partial` + fsync +
//!   rename), reading it back as columns ([`Trajectory`]), and the same columns built in memory
//!   while a run streams ([`TrajectoryRecorder`], bounded by [`MAX_MEMORY_ROWS`]; [`Tee`]) or read
//!   back thinned to the same bound ([`Trajectory::read_thinned`]);
//! - [`summary`]: `summary.json` as a serde struct ([`Summary`], [`Status`]; a 3-D run's own
//!   numbers in [`Spatial3`], `Summary::new3`);
//! - [`columns3`]: the one column table of a 3-D run's `trajectory.csv` ([`COLUMNS3`], [`Col3`]),
//!   written by the same [`RowWriter`] / [`CsvRecorder`] (`CsvRecorder::<Row3>::create_with_table`);
//! - [`columns_multirotor`]: the multirotor run's column table through the same macro
//!   ([`columns_multirotor::COLUMNS_MR`] at the family's capacity; a run writes the
//!   [`Table`] of its joints and rotors, [`columns_multirotor::table`], with the same
//!   [`CsvRecorder`]) and [`summary_mr`] its `summary.json` part;
//! - [`ros2`]: the rows as ROS 2 messages (standard types, CDR) and `trajectory.mcap`
//!   ([`ros2::McapRecorder`], streamed, `.partial` + rename, with rosbag2's `metadata.yaml`);
//! - [`outdir`]: the output directory (the marker, the checks before writing, the cleaning).
//!
//! The CLI, the figures, the viewer, the GIF, the live page's module, the sweep and the
//! benchmarks all go through this crate; see docs/library.md, "Output files".
#![warn(missing_docs)]

pub mod columns;
pub mod columns3;
pub mod columns_multirotor;
pub mod float;
pub mod outdir;
pub mod ros2;
pub mod summary;
mod summary3;
pub mod summary_mr;
mod summary_parts;
pub mod trajectory;

pub use columns::{values, Col, Column, Table, Tabled, COLUMNS};
pub use columns3::{Col3, COLUMNS3};
pub use summary::Spatial3;
pub use summary::{FinalState, Geometry, MonitorEvent, PerInput, Status, StopInfo, Summary, VC_BELOW_FE_HANDLING};
pub use trajectory::{CsvRecorder, RowWriter, Tee, Trajectory, TrajectoryRecorder, MAX_MEMORY_ROWS};

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The content is not what aeroarm writes: the message names the line and column.
    #[error("{origin}: {message}")]
    Data {
        /// The file (or other source).
        origin: String,
        /// What is wrong.
        message: String,
    },
}

/// Write `path` atomically: `PATH.partial` next to it, fsync, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
