//! The standard ROS 2 message types aeroarm writes: their definitions (`ros2msg` schema text, the
//! `.msg` files of ROS 2 with their dependencies concatenated as rosbag2 stores them) and their
//! CDR encoders ([`super::cdr`]). Field order and types are those of the ROS 2 interfaces
//! (`std_msgs`, `builtin_interfaces`, `geometry_msgs`, `nav_msgs`, `sensor_msgs`, `tf2_msgs`);
//! the Python tests decode every message with rosbags' own copies of these definitions.

use super::cdr::Cdr;

/// A message type: its full name and its schema text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MsgType {
    /// `nav_msgs/msg/Odometry`
    Odometry,
    /// `sensor_msgs/msg/JointState`
    JointState,
    /// `geometry_msgs/msg/WrenchStamped`
    WrenchStamped,
    /// `tf2_msgs/msg/TFMessage`
    TfMessage,
}

/// `(name, own definition, the types it uses)`; names as in `MSG:` lines (`pkg/Type`).
const DEFS: &[(&str, &str, &[&str])] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n", &[]),
    ("std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n", &["builtin_interfaces/Time"]),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n", &[]),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n", &[]),
    ("geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", &[]),
    (
        "geometry_msgs/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
        &["geometry_msgs/Point", "geometry_msgs/Quaternion"],
    ),
    ("geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose pose\nfloat64[36] covariance\n", &["geometry_msgs/Pose"]),
    (
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
        &["geometry_msgs/Vector3"],
    ),
    (
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist twist\nfloat64[36] covariance\n",
        &["geometry_msgs/Twist"],
    ),
    (
        "nav_msgs/Odometry",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n\
         geometry_msgs/TwistWithCovariance twist\n",
        &["std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/TwistWithCovariance"],
    ),
    (
        "sensor_msgs/JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
        &["std_msgs/Header"],
    ),
    ("geometry_msgs/Wrench", "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n", &["geometry_msgs/Vector3"]),
    (
        "geometry_msgs/WrenchStamped",
        "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
        &["std_msgs/Header", "geometry_msgs/Wrench"],
    ),
    (
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
        &["geometry_msgs/Vector3", "geometry_msgs/Quaternion"],
    ),
    (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
        &["std_msgs/Header", "geometry_msgs/Transform"],
    ),
    ("tf2_msgs/TFMessage", "geometry_msgs/TransformStamped[] transforms\n", &["geometry_msgs/TransformStamped"]),
];

fn def(name: &str) -> &'static (&'static str, &'static str, &'static [&'static str]) {
    DEFS.iter().find(|d| d.0 == name).unwrap_or_else(|| panic!("no definition of {name}"))
}

impl MsgType {
    /// Every type.
    pub const ALL: [MsgType; 4] = [MsgType::Odometry, MsgType::JointState, MsgType::WrenchStamped, MsgType::TfMessage];

    /// `pkg/msg/Type`, the name rosbag2 and DDS (as `pkg::msg::dds_::Type_`) use.
    pub fn name(self) -> &'static str {
        match self {
            MsgType::Odometry => "nav_msgs/msg/Odometry",
            MsgType::JointState => "sensor_msgs/msg/JointState",
            MsgType::WrenchStamped => "geometry_msgs/msg/WrenchStamped",
            MsgType::TfMessage => "tf2_msgs/msg/TFMessage",
        }
    }

    /// The `ros2msg` schema: the type's own definition, then each type it uses (transitively,
    /// depth first, once) after a line of 80 `=` and `MSG: pkg/Type`, as rosbag2 writes it.
    pub fn schema(self) -> String {
        let short = self.name().replace("/msg/", "/");
        let mut seen: Vec<&str> = Vec::new();
        fn visit(name: &'static str, seen: &mut Vec<&'static str>) {
            for &dep in def(name).2 {
                if !seen.contains(&dep) {
                    seen.push(dep);
                    visit(dep, seen);
                }
            }
        }
        let root = def(&short);
        visit(root.0, &mut seen);
        let mut text = root.1.to_string();
        for dep in seen {
            text.push_str(&"=".repeat(80));
            text.push_str("\nMSG: ");
            text.push_str(dep);
            text.push('\n');
            text.push_str(def(dep).1);
        }
        text
    }
}

/// `builtin_interfaces/Time`: simulated time to the nearest nanosecond.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stamp {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `[0, 1e9)`.
    pub nanosec: u32,
}

impl Stamp {
    /// `t` \[s\] (finite, `>= 0`) to the nearest nanosecond.
    pub fn from_seconds(t: f64) -> Self {
        Self::from_nanos((t * 1e9).round() as u64)
    }

    /// From nanoseconds.
    pub fn from_nanos(ns: u64) -> Self {
        Self { sec: (ns / 1_000_000_000) as i32, nanosec: (ns % 1_000_000_000) as u32 }
    }

    /// Nanoseconds since 0.
    pub fn nanos(self) -> u64 {
        self.sec as u64 * 1_000_000_000 + u64::from(self.nanosec)
    }
}

/// A position and an orientation (quaternion `[x, y, z, w]`, ROS order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Translation \[m\].
    pub position: [f64; 3],
    /// Unit quaternion `[x, y, z, w]`.
    pub orientation: [f64; 4],
}

impl Pose {
    /// No translation, no rotation.
    pub const IDENTITY: Pose = Pose { position: [0.0; 3], orientation: [0.0, 0.0, 0.0, 1.0] };
}

fn header(c: &mut Cdr, stamp: Stamp, frame: &str) {
    c.i32(stamp.sec).u32(stamp.nanosec).string(frame);
}

fn pose(c: &mut Cdr, p: &Pose) {
    c.f64s(&p.position).f64s(&p.orientation);
}

/// `nav_msgs/msg/Odometry`: pose in `frame`, twist (`linear`, `angular`) in `child`, zero
/// covariances.
pub fn odometry(c: &mut Cdr, stamp: Stamp, frame: &str, child: &str, p: &Pose, linear: [f64; 3], angular: [f64; 3]) {
    header(c, stamp, frame);
    c.string(child);
    pose(c, p);
    c.f64s(&[0.0; 36]);
    c.f64s(&linear).f64s(&angular);
    c.f64s(&[0.0; 36]);
}

/// `sensor_msgs/msg/JointState` (empty `velocity` / `effort` where not given).
pub fn joint_state<'n>(
    c: &mut Cdr,
    stamp: Stamp,
    names: impl ExactSizeIterator<Item = &'n str>,
    position: impl ExactSizeIterator<Item = f64>,
    velocity: impl ExactSizeIterator<Item = f64>,
    effort: impl ExactSizeIterator<Item = f64>,
) {
    header(c, stamp, "");
    c.string_seq(names).f64_seq(position).f64_seq(velocity).f64_seq(effort);
}

/// `geometry_msgs/msg/WrenchStamped`.
pub fn wrench_stamped(c: &mut Cdr, stamp: Stamp, frame: &str, force: [f64; 3], torque: [f64; 3]) {
    header(c, stamp, frame);
    c.f64s(&force).f64s(&torque);
}

/// `tf2_msgs/msg/TFMessage` of `(parent, child, pose of child in parent)`, all at `stamp`.
pub fn tf_message(c: &mut Cdr, stamp: Stamp, transforms: &[(&str, &str, Pose)]) {
    c.u32(transforms.len() as u32);
    for (parent, child, p) in transforms {
        header(c, stamp, parent);
        c.string(child);
        pose(c, p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_hold_every_dependency_once_after_the_type() {
        let s = MsgType::Odometry.schema();
        assert!(s.starts_with("std_msgs/Header header\nstring child_frame_id\n"));
        for dep in [
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/PoseWithCovariance",
            "geometry_msgs/Pose",
            "geometry_msgs/Point",
            "geometry_msgs/Quaternion",
            "geometry_msgs/TwistWithCovariance",
            "geometry_msgs/Twist",
            "geometry_msgs/Vector3",
        ] {
            assert_eq!(s.matches(&format!("\nMSG: {dep}\n")).count(), 1, "{dep} in\n{s}");
        }
        // TransformStamped, Header, Time, Transform, Vector3, Quaternion
        assert_eq!(MsgType::TfMessage.schema().matches("MSG: ").count(), 6);
    }

    #[test]
    fn stamps_round_to_the_nearest_nanosecond() {
        assert_eq!(Stamp::from_seconds(0.0), Stamp { sec: 0, nanosec: 0 });
        // 0.07 * 1e9 = 70000000.00000001: the nearest nanosecond
        assert_eq!(Stamp::from_seconds(0.07), Stamp { sec: 0, nanosec: 70_000_000 });
        assert_eq!(Stamp::from_seconds(12.345_678_9), Stamp { sec: 12, nanosec: 345_678_900 });
        assert_eq!(Stamp::from_seconds(3.0).nanos(), 3_000_000_000);
    }
}
