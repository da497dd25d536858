//! A run's rows as ROS 2 messages (docs/ros2.md): the topics, their standard types and frames,
//! defined once for every plant family; [`McapRecorder`] writes them to `trajectory.mcap`.
//!
//! A family plugs in by implementing [`Ros2Family`] for its row type: its arm joints in chain
//! order ([`Joint`]: the columns of position, rate and force, the axis), the columns of its
//! references and applied inputs, and three readings of a row in the common inertial embedding
//! (`aeroarm_core::family`: planar `(x, y)` is 3-D `(x, 0, z)`): the base's pose and velocity
//! ([`Base`]) and the wall contact ([`WallContact`]). Everything else (topics, frames, the
//! transform tree, the wall frame, the encoding) is family-neutral and lives here.
//!
//! The named-value topics (`/aeroarm/reference`, `/aeroarm/input`) are `sensor_msgs/JointState`
//! messages whose `name` are the trajectory.csv column names and whose `position` are the very
//! column values (velocity and effort empty): stamped, self-describing, bit-equal to the CSV.

pub mod cdr;
pub mod dds;
mod families;
mod mcap_out;
pub mod msgs;

pub use families::MultirotorLayout;
pub use mcap_out::{Maybe, McapRecorder, MCAP_FILE, METADATA_FILE};
pub use msgs::{MsgType, Pose, Stamp};

use crate::columns::{Column, Table, Tabled};
use cdr::Cdr;

/// How a joint moves its child link.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Translation `q * axis` \[m\].
    Prismatic,
    /// Rotation by `q` \[rad\] about `axis`.
    Revolute,
}

/// One arm joint of a family, in chain order from the base's arm mount to the end effector.
pub struct Joint<R: 'static> {
    /// Prismatic or revolute.
    pub kind: JointKind,
    /// Its axis (unit) in the parent link's frame (FLU body axes at zero joint values).
    pub axis: [f64; 3],
    /// The joint coordinate's column (its name is the joint's name) \[m or rad\].
    pub position: Column<R>,
    /// Its rate's column \[m/s or rad/s\].
    pub velocity: Column<R>,
    /// The applied joint force's column \[N or N m\].
    pub effort: Column<R>,
}

/// The base (the UAV body, `base_link`, FLU axes) at a row, in the inertial ENU frame `world`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Base {
    /// Pose of `base_link` in `world`.
    pub pose: Pose,
    /// Velocity of its origin, inertial axes \[m/s\].
    pub velocity: [f64; 3],
    /// Angular velocity, body axes \[rad/s\].
    pub rates: [f64; 3],
}

/// The wall and the contact force on the end effector at a row, inertial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    /// A point of the wall's surface \[m\] (NaN without a wall).
    pub point: [f64; 3],
    /// The wall's unit normal into the free side (NaN without a wall).
    pub normal: [f64; 3],
    /// Normal force f_c \[N\] (along `normal`, on the effector).
    pub normal_force: f64,
    /// Friction on the effector, inertial \[N\] (along the wall).
    pub friction: [f64; 3],
}

/// A plant family's rows as ROS 2 messages (module docs).
pub trait Ros2Family: Tabled {
    /// What the messages need besides the rows, fixed for a run: the arm mount and the chain of
    /// joints of the planar and 3-D families ([`Chain`]), the multirotor's tree and names.
    type Layout: Send;
    /// The joints' names on `/joint_states`, in order.
    fn joint_names(layout: &Self::Layout) -> Vec<String>;
    /// Joint `j`'s `[position, velocity, effort]` at `row`.
    fn joint_values(layout: &Self::Layout, row: &Self, j: usize) -> [f64; 3];
    /// The transforms below `base_link` at `row` (`(parent, child, pose)`, parents first), down
    /// to [`EFFECTOR`]; the frames' names are the layout's.
    fn arm_transforms<'a>(layout: &'a Self::Layout, row: &Self, tf: &mut Vec<(&'a str, &'a str, Pose)>);
    /// The reference columns (`/aeroarm/reference`) with their names.
    fn reference(layout: &Self::Layout) -> &Table<Self>;
    /// The applied input columns (`/aeroarm/input`) with their names.
    fn input(layout: &Self::Layout) -> &Table<Self>;
    /// Simulated time \[s\].
    fn time(row: &Self) -> f64;
    /// The base's pose and velocity.
    fn base(row: &Self) -> Base;
    /// The wall and the contact force.
    fn contact(row: &Self) -> WallContact;
}

/// A family whose arm is a chain of joints, each a column of its rows (the planar and 3-D
/// families): its joints, references and inputs are constant tables; its layout is a [`Chain`].
pub trait ChainFamily: Tabled {
    /// The arm's joints, base to effector.
    const JOINTS: &'static [Joint<Self>];
    /// The reference columns (`/aeroarm/reference`).
    const REFERENCE: &'static [Column<Self>];
    /// The applied input columns (`/aeroarm/input`).
    const INPUT: &'static [Column<Self>];
}

/// The layout of a [`ChainFamily`]: the arm mount, the joints' frames `arm_<joint>`, the named
/// references and inputs.
pub struct Chain<R: 'static> {
    geometry: Geometry,
    frames: Vec<String>,
    reference: Table<R>,
    input: Table<R>,
}

fn table_of<R>(cols: &'static [Column<R>]) -> Table<R> {
    cols.iter().map(|c| (std::borrow::Cow::Borrowed(c.name), *c)).collect()
}

impl<R: ChainFamily> Chain<R> {
    /// For rows of `R` with the arm mounted as `geometry` says.
    pub fn new(geometry: Geometry) -> Self {
        Self {
            geometry,
            frames: R::JOINTS.iter().map(|j| joint_frame(j.position.name)).collect(),
            reference: table_of(R::REFERENCE),
            input: table_of(R::INPUT),
        }
    }

    /// `/joint_states`' names.
    pub fn joint_names(&self) -> Vec<String> {
        R::JOINTS.iter().map(|j| j.position.name.to_string()).collect()
    }

    /// Joint `j` at `row`.
    pub fn joint_values(&self, row: &R, j: usize) -> [f64; 3] {
        let j = &R::JOINTS[j];
        [(j.position.get)(row), (j.velocity.get)(row), (j.effort.get)(row)]
    }

    /// `base_link -> arm_mount -> arm_<joint> ... -> effector`.
    pub fn arm_transforms<'a>(&'a self, row: &R, tf: &mut Vec<(&'a str, &'a str, Pose)>) {
        tf.push((BASE, MOUNT, Pose { position: self.geometry.mount, ..Pose::IDENTITY }));
        let mut parent = MOUNT;
        for (j, frame) in R::JOINTS.iter().zip(&self.frames) {
            let q = (j.position.get)(row);
            let pose = match j.kind {
                JointKind::Prismatic => Pose { position: j.axis.map(|a| a * q), ..Pose::IDENTITY },
                JointKind::Revolute => {
                    let (s, c) = (0.5 * q).sin_cos();
                    let [x, y, z] = j.axis.map(|a| a * s);
                    Pose { position: [0.0; 3], orientation: [x, y, z, c] }
                }
            };
            tf.push((parent, frame, pose));
            parent = frame;
        }
        tf.push((parent, EFFECTOR, Pose::IDENTITY));
    }

    /// The named references.
    pub fn reference(&self) -> &Table<R> {
        &self.reference
    }

    /// The named inputs.
    pub fn input(&self) -> &Table<R> {
        &self.input
    }
}

/// What a [`Chain`]'s messages need besides the rows: the arm mount's offset in `base_link` \[m\]
/// (planar and 3-D: `[r, 0, -h]`, so that the chain of joints ends at `p + R [r + d_e, d_l, d_m - h]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// `base_link -> arm_mount` translation \[m\].
    pub mount: [f64; 3],
}

/// The topics, in channel order: name and type.
pub const TOPICS: [(&str, MsgType); 7] = [
    ("/odom", MsgType::Odometry),
    ("/joint_states", MsgType::JointState),
    ("/tf", MsgType::TfMessage),
    ("/aeroarm/contact_wrench", MsgType::WrenchStamped),
    ("/aeroarm/contact_wrench_wall", MsgType::WrenchStamped),
    ("/aeroarm/reference", MsgType::JointState),
    ("/aeroarm/input", MsgType::JointState),
];

/// The inertial frame (ENU).
pub const WORLD: &str = "world";
/// The UAV body (FLU).
pub const BASE: &str = "base_link";
/// The fixed point of the arm on the body.
pub const MOUNT: &str = "arm_mount";
/// The end effector.
pub const EFFECTOR: &str = "effector";
/// The wall frame: origin at the wall point, x along the normal into the free side.
pub const WALL: &str = "wall";

/// The frame a joint moves: `arm_<joint name>`.
pub fn joint_frame(name: &str) -> String {
    format!("arm_{name}")
}

/// `R^T v` for the unit quaternion `q = [x, y, z, w]` (body axes of an inertial vector).
pub fn rotate_inverse(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [x, y, z, w] = q;
    let r00 = 1.0 - 2.0 * (y * y + z * z);
    let r01 = 2.0 * (x * y - w * z);
    let r02 = 2.0 * (x * z + w * y);
    let r10 = 2.0 * (x * y + w * z);
    let r11 = 1.0 - 2.0 * (x * x + z * z);
    let r12 = 2.0 * (y * z - w * x);
    let r20 = 2.0 * (x * z - w * y);
    let r21 = 2.0 * (y * z + w * x);
    let r22 = 1.0 - 2.0 * (x * x + y * y);
    [r00 * v[0] + r10 * v[1] + r20 * v[2], r01 * v[0] + r11 * v[1] + r21 * v[2], r02 * v[0] + r12 * v[1] + r22 * v[2]]
}

/// The wall frame's axes for the unit normal `n`: `x = n`, `y = (e_z x n) / |e_z x n|` (level,
/// along the wall), `z = x cross y` (up the wall for a vertical wall); for a wall facing up or
/// down, `y = e_y`. The planar wall (`n = [-1, 0, 0]`) gets `y = [0, -1, 0]`, `z = [0, 0, 1]`.
pub fn wall_axes(n: [f64; 3]) -> [[f64; 3]; 3] {
    let (cx, cy) = (-n[1], n[0]);
    let s = (cx * cx + cy * cy).sqrt();
    let y = if s > 1e-9 { [cx / s, cy / s, 0.0] } else { [0.0, 1.0, 0.0] };
    let z = [n[1] * y[2] - n[2] * y[1], n[2] * y[0] - n[0] * y[2], n[0] * y[1] - n[1] * y[0]];
    [n, y, z]
}

/// The unit quaternion `[x, y, z, w]` of the rotation whose matrix has columns `axes`.
pub fn quaternion_of_axes([a, b, c]: [[f64; 3]; 3]) -> [f64; 4] {
    // m[i][j] = axes[j][i]; Shepperd's branch on the largest of the trace and the diagonal
    let (m00, m11, m22) = (a[0], b[1], c[2]);
    let tr = m00 + m11 + m22;
    let q = if tr > 0.0 {
        let s = 2.0 * (tr + 1.0).sqrt();
        [(b[2] - c[1]) / s, (c[0] - a[2]) / s, (a[1] - b[0]) / s, 0.25 * s]
    } else if m00 > m11 && m00 > m22 {
        let s = 2.0 * (1.0 + m00 - m11 - m22).sqrt();
        [0.25 * s, (b[0] + a[1]) / s, (c[0] + a[2]) / s, (b[2] - c[1]) / s]
    } else if m11 > m22 {
        let s = 2.0 * (1.0 + m11 - m00 - m22).sqrt();
        [(b[0] + a[1]) / s, 0.25 * s, (c[1] + b[2]) / s, (c[0] - a[2]) / s]
    } else {
        let s = 2.0 * (1.0 + m22 - m00 - m11).sqrt();
        [(c[0] + a[2]) / s, (c[1] + b[2]) / s, 0.25 * s, (a[1] - b[0]) / s]
    };
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Encodes a family's rows as the messages of [`TOPICS`], into one reused buffer.
pub struct Encoder<R: Ros2Family> {
    layout: R::Layout,
    names: Vec<String>,
    buf: Vec<u8>,
    values: Vec<[f64; 3]>,
}

impl<R: Ros2Family> Encoder<R> {
    /// For rows of `R` of a run laid out as `layout` says.
    pub fn new(layout: R::Layout) -> Self {
        let names = R::joint_names(&layout);
        Self { layout, values: Vec::with_capacity(names.len()), names, buf: Vec::with_capacity(4096) }
    }

    /// The stamp of `row`.
    pub fn stamp(row: &R) -> Stamp {
        Stamp::from_seconds(R::time(row))
    }

    /// Encode `row` as one message per topic; `emit(topic index in TOPICS, CDR bytes)`.
    pub fn encode<E>(&mut self, row: &R, mut emit: impl FnMut(usize, &[u8]) -> Result<(), E>) -> Result<(), E> {
        let stamp = Self::stamp(row);
        let base = R::base(row);
        let contact = R::contact(row);
        let layout = &self.layout;
        self.values.clear();
        self.values.extend((0..self.names.len()).map(|j| R::joint_values(layout, row, j)));
        for (topic, (_, ty)) in TOPICS.iter().enumerate() {
            let mut c = Cdr::new(&mut self.buf);
            match (topic, ty) {
                (0, _) => {
                    let linear = rotate_inverse(base.pose.orientation, base.velocity);
                    msgs::odometry(&mut c, stamp, WORLD, BASE, &base.pose, linear, base.rates)
                }
                (1, _) => msgs::joint_state(
                    &mut c,
                    stamp,
                    self.names.iter().map(String::as_str),
                    self.values.iter().map(|v| v[0]),
                    self.values.iter().map(|v| v[1]),
                    self.values.iter().map(|v| v[2]),
                ),
                (2, _) => {
                    let mut tf: Vec<(&str, &str, Pose)> = Vec::with_capacity(self.names.len() + 4);
                    tf.push((WORLD, BASE, base.pose));
                    R::arm_transforms(layout, row, &mut tf);
                    if contact.normal.iter().all(|v| v.is_finite()) {
                        let rot = quaternion_of_axes(wall_axes(contact.normal));
                        tf.push((WORLD, WALL, Pose { position: contact.point, orientation: rot }));
                    }
                    msgs::tf_message(&mut c, stamp, &tf)
                }
                (3, _) => {
                    let (n, f, t) = (contact.normal, contact.normal_force, contact.friction);
                    let force = if n.iter().all(|v| v.is_finite()) {
                        [f * n[0] + t[0], f * n[1] + t[1], f * n[2] + t[2]]
                    } else {
                        t
                    };
                    msgs::wrench_stamped(&mut c, stamp, WORLD, force, [0.0; 3])
                }
                (4, _) => {
                    let force = if contact.normal.iter().all(|v| v.is_finite()) {
                        let [_, y, z] = wall_axes(contact.normal);
                        [contact.normal_force, dot(y, contact.friction), dot(z, contact.friction)]
                    } else {
                        [contact.normal_force, 0.0, 0.0]
                    };
                    msgs::wrench_stamped(&mut c, stamp, WALL, force, [0.0; 3])
                }
                (5, _) | (6, _) => {
                    let t = if topic == 5 { R::reference(layout) } else { R::input(layout) };
                    let values = t.values(row);
                    msgs::joint_state(
                        &mut c,
                        stamp,
                        t.names(),
                        values.into_iter(),
                        std::iter::empty(),
                        std::iter::empty(),
                    )
                }
                _ => unreachable!("TOPICS has 7 entries"),
            }
            emit(topic, &self.buf)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
        // R v = (R^T)^T v: through the conjugate quaternion's inverse rotation
        rotate_inverse([-q[0], -q[1], -q[2], q[3]], v)
    }

    /// The wall axes are orthonormal and right-handed, x along the normal; the quaternion of
    /// them rotates e_x, e_y, e_z onto them (for normals of every octant, and facing up).
    #[test]
    fn wall_frames_are_right_handed_with_x_along_the_normal() {
        let normals = [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.6, -0.8, 0.0], [0.48, 0.6, -0.64]];
        for n in normals {
            let [x, y, z] = wall_axes(n);
            assert_eq!(x, n);
            for (a, b) in [(x, y), (y, z), (z, x)] {
                assert!(dot(a, b).abs() < 1e-15, "{n:?}");
            }
            for a in [x, y, z] {
                assert!((dot(a, a) - 1.0).abs() < 1e-15);
            }
            let cross = [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]];
            assert!(cross.iter().zip(z).all(|(a, b)| (a - b).abs() < 1e-15), "right-handed: {n:?}");
            let q = quaternion_of_axes([x, y, z]);
            for (e, axis) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].into_iter().zip([x, y, z]) {
                let r = rotate(q, e);
                assert!(r.iter().zip(axis).all(|(a, b)| (a - b).abs() < 1e-14), "{n:?}: {r:?} vs {axis:?}");
            }
        }
        assert_eq!(wall_axes([-1.0, 0.0, 0.0]), [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
    }

    /// `rotate_inverse` is the inverse of the rotation: a pitch of +90 deg about y maps body x to
    /// inertial -z, so inertial -z reads as body x.
    #[test]
    fn rotate_inverse_undoes_the_attitude() {
        let h = std::f64::consts::FRAC_PI_4;
        let q = [0.0, h.sin(), 0.0, h.cos()];
        let b = rotate_inverse(q, [0.0, 0.0, -1.0]);
        assert!((b[0] - 1.0).abs() < 1e-15 && b[1].abs() < 1e-15 && b[2].abs() < 1e-15, "{b:?}");
        let v = [0.3, -1.2, 2.5];
        let back = rotate(q, rotate_inverse(q, v));
        assert!(back.iter().zip(v).all(|(a, b)| (a - b).abs() < 1e-15));
    }
}
