//! The one table of a multirotor run's `trajectory.csv` columns
//! (docs/scenario-contract-multirotor.md, "trajectory.csv (multirotor)"): first exactly the
//! contract's columns in its order, then extensions, appended. A column is written once
//! ([`Repeat::Once`]), once per actuated joint with the joint's URDF name after its prefix
//! (`q_<joint>`, [`Repeat::Joint`]) or once per rotor numbered from 1 (`thrust_<i>`,
//! [`Repeat::Rotor`]); [`TableMr`] expands the table for one scenario's joints and rotors, and
//! [`CsvRecorderMr`] writes it with the same number format and `.partial` + fsync + rename as
//! the other families' files.

use aeroarm_core::multirotor::{idx, MAX_ROTORS};
use aeroarm_sim::multirotor::RowMr;
use aeroarm_sim::runner::Recorder;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// How often a column appears.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Repeat {
    /// Once, named as written.
    Once,
    /// Once per actuated joint: the name is the prefix and the joint's URDF name.
    Joint,
    /// Once per rotor: the name is the prefix and the rotor's number (from 1).
    Rotor,
}

/// How a column reads its value from a row (the index is the joint's or rotor's, 0 for `Once`).
pub type GetMr = fn(&RowMr, usize) -> f64;

/// One entry of the table.
#[derive(Clone, Copy, Debug)]
pub struct ColumnMr {
    /// The name (or the prefix of a repeated column).
    pub name: &'static str,
    /// Unit (`rad|m` for a joint: rad for a revolute joint, m for a prismatic one).
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// How often it appears.
    pub repeat: Repeat,
    /// The value in a row.
    pub get: GetMr,
}

macro_rules! columns_mr {
    ($( $repeat:ident $name:literal $unit:literal $desc:literal |$r:ident, $i:ident| $get:expr; )*) => {
        /// The columns of a multirotor `trajectory.csv`, in file order.
        pub const COLUMNS_MR: &[ColumnMr] = &[
            $( ColumnMr { name: $name, unit: $unit, description: $desc, repeat: Repeat::$repeat,
                          get: |$r: &RowMr, $i: usize| $get }, )*
        ];
    };
}

columns_mr! {
    Once "t" "s" "time" |r, _i| r.t;
    Once "x" "m" "base position x (inertial, forward)" |r, _i| r.state[idx::P];
    Once "y" "m" "base position y (inertial, left)" |r, _i| r.state[idx::P + 1];
    Once "z" "m" "base position z (inertial, up)" |r, _i| r.state[idx::P + 2];
    Once "roll" "rad" "ZYX Euler roll of the base" |r, _i| r.euler[0];
    Once "pitch" "rad" "ZYX Euler pitch of the base" |r, _i| r.euler[1];
    Once "yaw" "rad" "ZYX Euler yaw of the base" |r, _i| r.euler[2];
    Joint "q_" "rad|m" "joint position" |r, i| r.state[idx::JOINTS + i];
    Once "x_dot" "m/s" "base velocity x (inertial)" |r, _i| r.state[idx::V];
    Once "y_dot" "m/s" "base velocity y (inertial)" |r, _i| r.state[idx::V + 1];
    Once "z_dot" "m/s" "base velocity z (inertial)" |r, _i| r.state[idx::V + 2];
    Once "omega_x" "rad/s" "body rate about x_b" |r, _i| r.state[idx::OMEGA];
    Once "omega_y" "rad/s" "body rate about y_b" |r, _i| r.state[idx::OMEGA + 1];
    Once "omega_z" "rad/s" "body rate about z_b" |r, _i| r.state[idx::OMEGA + 2];
    Joint "qd_" "rad/s|m/s" "joint rate" |r, i| r.state[idx::JOINT_RATES + i];
    Rotor "thrust_" "N" "thrust acting (applied command, through the motor lag)" |r, i| r.thrust[i];
    Joint "tau_" "N m|N" "joint effort applied (clamped to the URDF effort)" |r, i| r.applied[MAX_ROTORS + i];
    Once "f_c" "N" "normal contact force f_c (along the wall normal)" |r, _i| r.contact.force;
    Once "x_e" "m" "end-effector point x" |r, _i| r.effector[0];
    Once "y_e" "m" "end-effector point y" |r, _i| r.effector[1];
    Once "z_e" "m" "end-effector point z" |r, _i| r.effector[2];
    Once "contact" "" "1 in contact, 0 not" |r, _i| if r.contact.active { 1.0 } else { 0.0 };
    Once "x_ref" "m" "reference x*" |r, _i| r.reference.x.value;
    Once "y_ref" "m" "reference y*" |r, _i| r.reference.y.value;
    Once "z_ref" "m" "reference z*" |r, _i| r.reference.z.value;
    Once "yaw_ref" "rad" "reference yaw*" |r, _i| r.reference.yaw.value;
    Joint "q_ref_" "rad|m" "joint reference q*" |r, i| r.reference.joints[i].value;
    Rotor "thrust_cmd_" "N" "thrust commanded before clamping" |r, i| r.control.commanded[i];
    Once "penetration" "m" "penetration delta = -n . (p_e - wall_point)" |r, _i| r.contact.penetration;
    Once "penetration_rate" "m/s" "rate of the penetration (relative to the wall)" |r, _i| r.contact.penetration_rate;
}

/// The table expanded for one scenario: every column's name and accessor, in file order.
#[derive(Clone, Debug)]
pub struct TableMr {
    /// Header names.
    pub names: Vec<String>,
    cols: Vec<(GetMr, usize)>,
}

impl TableMr {
    /// The columns for `joints` (URDF names, actuated order) and `rotors` rotors.
    pub fn new(joints: &[String], rotors: usize) -> Self {
        let (mut names, mut cols) = (Vec::new(), Vec::new());
        for c in COLUMNS_MR {
            match c.repeat {
                Repeat::Once => {
                    names.push(c.name.to_string());
                    cols.push((c.get, 0));
                }
                Repeat::Joint => {
                    for (j, n) in joints.iter().enumerate() {
                        names.push(format!("{}{n}", c.name));
                        cols.push((c.get, j));
                    }
                }
                Repeat::Rotor => {
                    for i in 0..rotors {
                        names.push(format!("{}{}", c.name, i + 1));
                        cols.push((c.get, i));
                    }
                }
            }
        }
        TableMr { names, cols }
    }

    /// The values of a row, in file order.
    pub fn values(&self, row: &RowMr) -> Vec<f64> {
        self.cols.iter().map(|(g, i)| g(row, *i)).collect()
    }

    /// One CSV line of a row (with its `\n`) appended to `line`.
    pub fn push_line(&self, line: &mut Vec<u8>, row: &RowMr) {
        for (k, (g, i)) in self.cols.iter().enumerate() {
            if k > 0 {
                line.push(b',');
            }
            crate::float::push_display_f64(line, g(row, *i));
        }
        line.push(b'\n');
    }
}

/// Streams a multirotor run's rows to `DIR/trajectory.csv.partial`; [`CsvRecorderMr::finish`]
/// flushes, syncs and renames it to `trajectory.csv`.
pub struct CsvRecorderMr {
    out: std::io::BufWriter<File>,
    table: TableMr,
    line: Vec<u8>,
    partial: PathBuf,
    final_path: PathBuf,
}

impl CsvRecorderMr {
    /// Create the partial file and write the header of `table`.
    pub fn create(dir: &Path, table: TableMr) -> std::io::Result<Self> {
        let partial = dir.join("trajectory.csv.partial");
        let mut out = std::io::BufWriter::with_capacity(1 << 16, File::create(&partial)?);
        out.write_all(table.names.join(",").as_bytes())?;
        out.write_all(b"\n")?;
        Ok(Self { out, table, line: Vec::new(), partial, final_path: dir.join("trajectory.csv") })
    }

    /// Flush, sync and rename to `trajectory.csv`; returns its path.
    pub fn finish(self) -> std::io::Result<PathBuf> {
        let file = self.out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&self.partial, &self.final_path)?;
        Ok(self.final_path)
    }
}

impl Recorder<RowMr> for CsvRecorderMr {
    fn record(&mut self, row: &RowMr) -> std::io::Result<()> {
        self.line.clear();
        self.table.push_line(&mut self.line, row);
        self.out.write_all(&self.line)
    }
}
