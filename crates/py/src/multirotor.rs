//! What the bindings need of the multirotor family beyond the one runner, in one place: its
//! trajectory.csv table and summary.json (today `aeroarm_io::columns_mr` and `summary_mr`; when
//! the family moves onto the one `columns!` table and `Summary`, only these functions change),
//! the state a Python law and `Simulator.state` get, the inputs a Python law returns, and the
//! scenario's law with a command, a residual or a set-point offset set from outside
//! ([`SwitchMr`], the multirotor's [`crate::controller::Switch`]).
//!
//! ## The multirotor state from Python (`Scenario.state_names`)
//! `[x, y, z, roll, pitch, yaw, q_<joint>..., x_dot, y_dot, z_dot, omega_x, omega_y, omega_z,
//! qd_<joint>..., qw, qx, qy, qz]`: trajectory.csv's state columns in its order (ZYX Euler
//! angles, inertial velocity, body rates, the joints by URDF name), then the normalized attitude
//! quaternion the laws read (`16 + 2 n` numbers for `n` actuated joints). The motor lag's thrust
//! states are not in it (trajectory.csv's `thrust_<i>` are the thrusts acting).
//!
//! ## The inputs from Python (`Scenario.input_names`)
//! `[T_1 .. T_r, tau_<joint>...]`: the `r` rotor thrusts \[N\] in `[[rotors]]` order, then the
//! joint efforts \[N m or N\] in URDF order (the contract's `controller.input` order; `r + n`
//! numbers).

use aeroarm_core::control::Controller;
use aeroarm_core::family::Multirotor;
use aeroarm_core::multirotor::control::{MeasurementMr, OutputMr, ReferenceMr, ShippedControllerMr};
use aeroarm_core::multirotor::{euler, idx, InputMr, StateMr, INPUTS, MAX_JOINTS, MAX_ROTORS};
use aeroarm_core::spatial::rotation::{from_wxyz, to_wxyz};
use aeroarm_io::Summary;
use aeroarm_sim::multirotor::{RowMr, RunReportMr, ScenarioMr};
use aeroarm_sim::runner::Recorder;
use std::path::Path;

/// A multirotor scenario's trajectory.csv table (its joints' and rotors' columns expanded).
#[derive(Clone, Debug)]
pub struct Table(aeroarm_io::Table<RowMr>);

impl Table {
    /// The table of `scn`.
    pub fn of(scn: &ScenarioMr) -> Self {
        Table(aeroarm_io::columns_multirotor::table(&scn.urdf.joint_names, scn.params.rotor_count))
    }
    /// The column names, in file order.
    pub fn names(&self) -> Vec<String> {
        self.0.names().map(String::from).collect()
    }
    /// The number of columns.
    pub fn len(&self) -> usize {
        self.0.len()
    }
    /// The values of `row`, in file order.
    pub fn values(&self, row: &RowMr) -> Vec<f64> {
        self.0.values(row)
    }
    /// Write `rows` as `dir/trajectory.csv` (the CLI's writer: `.partial`, renamed when complete).
    pub fn write(&self, dir: &Path, rows: &[RowMr]) -> std::io::Result<()> {
        let mut rec = aeroarm_io::CsvRecorder::<RowMr>::create_with_columns(dir, self.0.clone())?;
        for r in rows {
            rec.record(r)?;
        }
        rec.finish().map(|_| ())
    }
}

/// summary.json of a multirotor run of `scn` that took `wall_time` \[s\].
pub fn summary(scn: &ScenarioMr, report: &RunReportMr, wall_time: f64) -> Summary {
    Summary::new_mr(scn, report, wall_time)
}

/// The input names `[T_1 .. T_r, tau_<joint>...]` and where each sits in [`InputMr`].
pub fn inputs(scn: &ScenarioMr) -> Vec<(String, usize)> {
    aeroarm_io::summary_mr::input_names(scn)
}

/// The names of the state a Python law gets (module docs), for the joints `joints`.
pub fn state_names(joints: &[String]) -> Vec<String> {
    let mut v: Vec<String> = ["x", "y", "z", "roll", "pitch", "yaw"].map(String::from).to_vec();
    v.extend(joints.iter().map(|j| format!("q_{j}")));
    v.extend(["x_dot", "y_dot", "z_dot", "omega_x", "omega_y", "omega_z"].map(String::from));
    v.extend(joints.iter().map(|j| format!("qd_{j}")));
    v.extend(["qw", "qx", "qy", "qz"].map(String::from));
    v
}

/// The state a Python law gets (module docs) of `x` with `n` actuated joints: the first
/// `6 + n + 6 + n` numbers are trajectory.csv's for the same state (negative zeros as 0, as there).
pub fn state_vector(x: &StateMr, n: usize) -> Vec<f64> {
    let e = euler(x);
    let mut v = Vec::with_capacity(16 + 2 * n);
    v.extend((0..3).map(|i| x[idx::P + i] + 0.0));
    v.extend((0..3).map(|i| e[i] + 0.0));
    v.extend((0..n).map(|j| x[idx::JOINTS + j] + 0.0));
    v.extend((0..3).map(|i| x[idx::V + i] + 0.0));
    v.extend((0..3).map(|i| x[idx::OMEGA + i] + 0.0));
    v.extend((0..n).map(|j| x[idx::JOINT_RATES + j] + 0.0));
    let q = x.fixed_rows::<4>(idx::QUAT).into_owned();
    v.extend(to_wxyz(&from_wxyz(&q)).iter());
    v
}

/// The [`InputMr`] of `u = [T_1 .. T_r, tau_1 .. tau_n]` (`r + n` numbers, checked by the caller).
pub fn input_of(u: &[f64], rotors: usize) -> InputMr {
    let mut out = [0.0; INPUTS];
    out[..rotors].copy_from_slice(&u[..rotors]);
    for (j, v) in u[rotors..].iter().enumerate().take(MAX_JOINTS) {
        out[MAX_ROTORS + j] = *v;
    }
    out
}

/// `u = [T_1 .. T_r, tau_1 .. tau_n]` of an [`InputMr`].
pub fn input_values(u: &InputMr, rotors: usize, joints: usize) -> Vec<f64> {
    u[..rotors].iter().chain(&u[MAX_ROTORS..MAX_ROTORS + joints]).copied().collect()
}

/// The scenario's own multirotor law, with what may be set from outside for the next periods:
/// a command replacing it, a set-point offset of the base (added to the reference's x*, y*, z*
/// the law follows), joint efforts replacing the law's arm efforts, and a residual added to its
/// command before clamping.
#[derive(Clone, Copy, Debug)]
pub struct SwitchMr(pub ShippedControllerMr);

/// [`SwitchMr`]'s memory.
#[derive(Clone, Copy, Debug, Default)]
pub struct SwitchMemoryMr {
    /// A command replacing the law's for the next periods.
    pub command: Option<InputMr>,
    /// Offset of the base position set point \[m\], inertial.
    pub offset: [f64; 3],
    /// Joint efforts replacing the law's (the rotors stay the law's).
    pub joints: Option<[f64; MAX_JOINTS]>,
    /// A residual added to the law's command.
    pub residual: Option<InputMr>,
    /// The scenario's law's own memory (the interaction laws' integrators and observers).
    pub law: <ShippedControllerMr as Controller<Multirotor>>::Memory,
}

impl Controller<Multirotor> for SwitchMr {
    type Memory = SwitchMemoryMr;
    fn init(&self) -> SwitchMemoryMr {
        SwitchMemoryMr { law: self.0.init(), ..SwitchMemoryMr::default() }
    }
    fn update(&self, mem: &mut SwitchMemoryMr, t: f64, m: &MeasurementMr, r: &ReferenceMr) -> OutputMr {
        if let Some(u) = mem.command {
            return OutputMr::from_command(u);
        }
        let mut r = *r;
        for (s, d) in [&mut r.x, &mut r.y, &mut r.z].into_iter().zip(mem.offset) {
            s.value += d;
        }
        let mut c = self.0.update(&mut mem.law, t, m, &r);
        if let Some(tau) = mem.joints {
            c.commanded[MAX_ROTORS..].copy_from_slice(&tau);
        }
        if let Some(d) = mem.residual {
            for (u, d) in c.commanded.iter_mut().zip(d) {
                *u += d;
            }
        }
        c.input = c.commanded;
        c
    }
}

/// The shipped URDFs the default scenarios of the Python package use (the repository's
/// `models/`, compiled into the module so that an installed wheel has them).
const SHIPPED_URDFS: &[(&str, &str)] =
    &[("hexacopter370_flying_arm_3.urdf", include_str!("../../../models/hexacopter370_flying_arm_3.urdf"))];

/// The path of the shipped URDF `name` (`models/` of the repository), written once into a
/// directory of this version under the system's temporary directory (a scenario's `plant.urdf`
/// names a file; the file is rewritten only when its content differs, through a temporary name
/// and a rename, so concurrent processes never read half a file).
#[pyo3::pyfunction]
pub fn shipped_urdf(name: &str) -> pyo3::PyResult<String> {
    use pyo3::exceptions::{PyOSError, PyValueError};
    let Some((_, text)) = SHIPPED_URDFS.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = SHIPPED_URDFS.iter().map(|(n, _)| *n).collect();
        return Err(PyValueError::new_err(format!(
            "no shipped URDF `{name}`: the shipped ones are {}",
            names.join(", ")
        )));
    };
    let dir = std::env::temp_dir().join(format!("aeroarm-{}-models", env!("CARGO_PKG_VERSION")));
    let path = dir.join(name);
    let io = |e: std::io::Error| PyOSError::new_err(format!("cannot write {}: {e}", path.display()));
    if std::fs::read_to_string(&path).ok().as_deref() != Some(*text) {
        std::fs::create_dir_all(&dir).map_err(io)?;
        let partial = dir.join(format!("{name}.{}.partial", std::process::id()));
        std::fs::write(&partial, text).and_then(|_| std::fs::rename(&partial, &path)).map_err(io)?;
    }
    Ok(path.display().to_string())
}
