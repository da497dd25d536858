//! What `aeroarm serve` puts on and takes off the DDS wire besides the rows' topics
//! (docs/ros2.md, "serve"): the ROS 2 names on DDS, `/clock`, the measurement and command
//! messages, a bounds-checked CDR reader for what peers send, and summary.json's `serve` part.
//! The transport itself (the DDS participant) is the command's; this module is plain bytes.
//!
//! ROS 2's `rmw` maps a topic `/a/b` to the DDS topic `rt/a/b` and a type `pkg/msg/T` to the DDS
//! type name `pkg::msg::dds_::T_`; payloads are the plain CDR of [`super::cdr`].

use super::cdr::{Cdr, CDR_LE};
use super::msgs::{self, Stamp};
use aeroarm_sim::set_point::Channel;
use serde::{Deserialize, Serialize};

/// The measurement at every control sample (`sensor_msgs/msg/JointState`): `name` = the family's
/// state entries and `f_c`, `position` = the measured values, stamped with the sample time.
pub const MEASUREMENT: &str = "/aeroarm/measurement";
/// The command (`sensor_msgs/msg/JointState`): `name` = the family's inputs, `position` = their
/// values, stamped with the measurement's stamp it answers.
pub const COMMAND: &str = "/aeroarm/command";
/// The base's set point (`geometry_msgs/msg/PoseStamped`, frame `world`): x*, y*, z* and yaw*
/// (docs/ros2.md, "Reference set points").
pub const SET_POSE: &str = "/aeroarm/set_point/pose";
/// The arm's set points (`sensor_msgs/msg/JointState`): `name` = joints, `position` = values.
pub const SET_JOINTS: &str = "/aeroarm/set_point/joints";
/// The contact-force set point (`geometry_msgs/msg/WrenchStamped`, frame `wall`): `force.x` =
/// f_c*.
pub const SET_WRENCH: &str = "/aeroarm/set_point/wrench";
/// `geometry_msgs/msg/PoseStamped`.
pub const POSE_STAMPED_TYPE: &str = "geometry_msgs/msg/PoseStamped";
/// Simulated time (`rosgraph_msgs/msg/Clock`), every control sample.
pub const CLOCK: &str = "/clock";
/// `rosgraph_msgs/msg/Clock`.
pub const CLOCK_TYPE: &str = "rosgraph_msgs/msg/Clock";

/// The DDS topic of ROS 2 topic `name` (`/odom` -> `rt/odom`).
pub fn dds_topic(name: &str) -> String {
    format!("rt/{}", name.trim_start_matches('/'))
}

/// The DDS type name of ROS 2 type `pkg/msg/Type` (`pkg::msg::dds_::Type_`).
pub fn dds_type(name: &str) -> String {
    let (pkg, ty) = name.rsplit_once('/').unwrap_or(("", name));
    format!("{}::dds_::{ty}_", pkg.replace('/', "::"))
}

/// `rosgraph_msgs/msg/Clock` at `stamp` into `buf` (header and body).
pub fn clock(buf: &mut Vec<u8>, stamp: Stamp) {
    let mut c = Cdr::new(buf);
    c.i32(stamp.sec).u32(stamp.nanosec);
}

/// A `sensor_msgs/msg/JointState` of named values (`position` only) into `buf`.
pub fn named_values<'n>(
    buf: &mut Vec<u8>,
    stamp: Stamp,
    names: impl ExactSizeIterator<Item = &'n str>,
    values: impl ExactSizeIterator<Item = f64>,
) {
    let mut c = Cdr::new(buf);
    msgs::joint_state(&mut c, stamp, names, values, std::iter::empty(), std::iter::empty());
}

/// Why a peer's message was not taken.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Malformed(pub String);

impl std::fmt::Display for Malformed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// A bounds-checked reader of plain little-endian CDR (alignment from the start of the body,
/// after the encapsulation header); every count is checked against the bytes left, so a hostile
/// length allocates nothing.
pub struct CdrReader<'a> {
    body: &'a [u8],
    pos: usize,
}

impl<'a> CdrReader<'a> {
    /// Over `body` (the payload after the 4-byte encapsulation header).
    pub fn new(body: &'a [u8]) -> Self {
        Self { body, pos: 0 }
    }

    /// Over a whole message with its header; only little-endian plain CDR (`00 01`) is taken.
    pub fn with_header(msg: &'a [u8]) -> Result<Self, Malformed> {
        match msg {
            [a, b, _, _, body @ ..] if [*a, *b] == CDR_LE[..2] => Ok(Self::new(body)),
            _ => Err(Malformed(format!("not little-endian plain CDR ({} bytes)", msg.len()))),
        }
    }

    fn take(&mut self, n: usize, align: usize) -> Result<&'a [u8], Malformed> {
        let start = self.pos.div_ceil(align) * align;
        let end = start.checked_add(n).filter(|&e| e <= self.body.len());
        let Some(end) = end else {
            return Err(Malformed(format!("truncated: {n} bytes wanted at {start} of {}", self.body.len())));
        };
        self.pos = end;
        Ok(&self.body[start..end])
    }

    /// `int32`.
    pub fn i32(&mut self) -> Result<i32, Malformed> {
        Ok(i32::from_le_bytes(self.take(4, 4)?.try_into().expect("4 bytes")))
    }

    /// `uint32`.
    pub fn u32(&mut self) -> Result<u32, Malformed> {
        Ok(u32::from_le_bytes(self.take(4, 4)?.try_into().expect("4 bytes")))
    }

    /// `float64`.
    pub fn f64(&mut self) -> Result<f64, Malformed> {
        Ok(f64::from_le_bytes(self.take(8, 8)?.try_into().expect("8 bytes")))
    }

    /// A sequence's count, checked against the bytes left (each element at least `min` bytes).
    fn count(&mut self, min: usize) -> Result<usize, Malformed> {
        let n = self.u32()? as usize;
        if n.saturating_mul(min) > self.body.len() - self.pos {
            return Err(Malformed(format!("a sequence of {n} elements in {} bytes", self.body.len() - self.pos)));
        }
        Ok(n)
    }

    /// `string` (UTF-8, its NUL dropped).
    pub fn string(&mut self) -> Result<&'a str, Malformed> {
        let n = self.count(1)?;
        let bytes = self.take(n, 1)?;
        match bytes.split_last() {
            Some((0, s)) => std::str::from_utf8(s).map_err(|_| Malformed("a string that is not UTF-8".into())),
            _ => Err(Malformed("a string without its NUL".into())),
        }
    }

    /// `float64[]`.
    pub fn f64_seq(&mut self) -> Result<Vec<f64>, Malformed> {
        let n = self.count(8)?;
        (0..n).map(|_| self.f64()).collect()
    }

    /// `string[]`.
    pub fn string_seq(&mut self) -> Result<Vec<&'a str>, Malformed> {
        let n = self.count(5)?;
        (0..n).map(|_| self.string()).collect()
    }
}

/// A decoded `sensor_msgs/msg/JointState` with the parts a command uses.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedValues<'a> {
    /// `header.stamp`.
    pub stamp: Stamp,
    /// `name`.
    pub names: Vec<&'a str>,
    /// `position`.
    pub values: Vec<f64>,
}

/// Decode a `sensor_msgs/msg/JointState` body (after the encapsulation header).
pub fn read_named_values(body: &[u8]) -> Result<NamedValues<'_>, Malformed> {
    let mut r = CdrReader::new(body);
    let (sec, nanosec) = (r.i32()?, r.u32()?);
    if sec < 0 || nanosec >= 1_000_000_000 {
        return Err(Malformed(format!("stamp {sec} s {nanosec} ns is not a time")));
    }
    let _frame = r.string()?;
    let names = r.string_seq()?;
    let values = r.f64_seq()?;
    r.f64_seq()?; // velocity
    r.f64_seq()?; // effort
    Ok(NamedValues { stamp: Stamp { sec, nanosec }, names, values })
}

/// The command in `body` for a family with inputs `inputs` and optional record values `record`:
/// every input named once, in any order, each value finite, and any of the record values; into
/// `out` (inputs, then record values, NaN where not sent). The command's stamp.
pub fn read_command(body: &[u8], inputs: &[&str], record: &[&str], out: &mut [f64]) -> Result<Stamp, Malformed> {
    let m = read_named_values(body)?;
    let all = || inputs.iter().chain(record).copied().collect::<Vec<_>>().join(", ");
    if m.names.len() != m.values.len() || m.names.len() < inputs.len() || m.names.len() > inputs.len() + record.len() {
        return Err(Malformed(format!(
            "{} names and {} values; a command is the {} inputs [{}] and any of [{}]",
            m.names.len(),
            m.values.len(),
            inputs.len(),
            inputs.join(", "),
            record.join(", ")
        )));
    }
    if let Some(n) = m.names.iter().find(|n| !inputs.contains(n) && !record.contains(n)) {
        return Err(Malformed(format!("unknown name {n} (a command names [{}])", all())));
    }
    for (i, name) in inputs.iter().chain(record).enumerate() {
        let mut at = m.names.iter().enumerate().filter(|(_, n)| *n == name).map(|(j, _)| j);
        let (j, again) = (at.next(), at.next());
        if again.is_some() {
            return Err(Malformed(format!("{name} named twice")));
        }
        let Some(j) = j else {
            if i < inputs.len() {
                return Err(Malformed(format!("no input named {name} (names [{}])", m.names.join(", "))));
            }
            out[i] = f64::NAN;
            continue;
        };
        let v = m.values[j];
        if i < inputs.len() && !v.is_finite() {
            return Err(Malformed(format!("{name} = {v} is not finite")));
        }
        out[i] = v;
    }
    Ok(m.stamp)
}

/// A stamped header's stamp and frame, checked (`sec >= 0`, `nanosec < 1e9`).
fn header<'a>(r: &mut CdrReader<'a>) -> Result<(Stamp, &'a str), Malformed> {
    let (sec, nanosec) = (r.i32()?, r.u32()?);
    if sec < 0 || nanosec >= 1_000_000_000 {
        return Err(Malformed(format!("stamp {sec} s {nanosec} ns is not a time")));
    }
    Ok((Stamp { sec, nanosec }, r.string()?))
}

fn finite(name: &str, v: f64) -> Result<f64, Malformed> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Malformed(format!("{name} = {v} is not finite")))
    }
}

/// The set points of a `geometry_msgs/msg/PoseStamped` body on [`SET_POSE`] (frame `world` or
/// empty, ENU). `spatial`: x*, y*, z* = the position, yaw* = the orientation's heading (ZYX yaw;
/// a unit quaternion within 1e-6). Planar: x* = `position.x`, y* = `position.z` (the plane is
/// `y = 0` of the embedding: `position.y` must be 0), the orientation ignored (the planar
/// attitude is the law's, not a reference).
pub fn read_pose_set_point(body: &[u8], spatial: bool) -> Result<(Stamp, Vec<(Channel, f64)>), Malformed> {
    let mut r = CdrReader::new(body);
    let (stamp, frame) = header(&mut r)?;
    if !(frame.is_empty() || frame == super::WORLD) {
        return Err(Malformed(format!("frame_id {frame:?}: a pose set point is in {}", super::WORLD)));
    }
    let p = [finite("position.x", r.f64()?)?, finite("position.y", r.f64()?)?, finite("position.z", r.f64()?)?];
    let [x, y, z, w] = [
        finite("orientation.x", r.f64()?)?,
        finite("orientation.y", r.f64()?)?,
        finite("orientation.z", r.f64()?)?,
        finite("orientation.w", r.f64()?)?,
    ];
    if !spatial {
        if p[1] != 0.0 {
            return Err(Malformed(format!("position.y = {}: the planar family moves in the plane y = 0", p[1])));
        }
        return Ok((stamp, vec![(Channel::X, p[0]), (Channel::Z, p[2])]));
    }
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    if (norm - 1.0).abs() > 1e-6 {
        return Err(Malformed(format!("orientation [{x}, {y}, {z}, {w}] is not a unit quaternion (norm {norm})")));
    }
    // the heading; a pure yaw by its half angle (exact for the quarter turns)
    let yaw = if x == 0.0 && y == 0.0 {
        let a = 2.0 * z.atan2(w);
        if a > std::f64::consts::PI {
            a - std::f64::consts::TAU
        } else if a <= -std::f64::consts::PI {
            a + std::f64::consts::TAU
        } else {
            a
        }
    } else {
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    };
    Ok((stamp, vec![(Channel::X, p[0]), (Channel::Y, p[1]), (Channel::Z, p[2]), (Channel::Yaw, yaw)]))
}

/// `(index in the known names, name, value)` of each name a message gives.
type Named<'a> = Vec<(usize, &'a str, f64)>;

/// An arm command's `(joint index, effort)` per joint named (`None`: handed back to the law).
pub type ArmEfforts = Vec<(usize, Option<f64>)>;

/// The names of a `sensor_msgs/msg/JointState` body, each one of `known` (at most once, any
/// order), with their `position` values, unchecked: `(index in known, name, value)`. `what`
/// names the message in errors ("a joint set point"), `kind` and `set` an unknown name's kind
/// and the allowed set ("joint", "the arm's joints").
fn named_subset<'a>(
    body: &'a [u8],
    known: &[String],
    what: &str,
    kind: &str,
    set: &str,
) -> Result<(Stamp, Named<'a>), Malformed> {
    let m = read_named_values(body)?;
    if m.names.is_empty() || m.names.len() != m.values.len() {
        return Err(Malformed(format!(
            "{} names and {} values; {what} names some of [{}]",
            m.names.len(),
            m.values.len(),
            known.join(", ")
        )));
    }
    let mut out = Vec::with_capacity(m.names.len());
    for (i, (name, v)) in m.names.iter().zip(&m.values).enumerate() {
        let Some(j) = known.iter().position(|n| n == name) else {
            return Err(Malformed(format!("unknown {kind} {name} ({set} are [{}])", known.join(", "))));
        };
        if m.names[..i].contains(name) {
            return Err(Malformed(format!("{name} named twice")));
        }
        out.push((j, *name, *v));
    }
    Ok((m.stamp, out))
}

/// The set points of a `sensor_msgs/msg/JointState` body on [`SET_JOINTS`]: `name` some of
/// `joints` (each at most once, any order), `position` their values, finite; `velocity` and
/// `effort` ignored (a set point is held: its rates are 0).
pub fn read_joint_set_point(body: &[u8], joints: &[String]) -> Result<(Stamp, Vec<(Channel, f64)>), Malformed> {
    let (stamp, named) = named_subset(body, joints, "a joint set point", "joint", "the arm's joints")?;
    let points = named.into_iter().map(|(j, name, v)| Ok((Channel::Joint(j), finite(name, v)?)));
    Ok((stamp, points.collect::<Result<_, _>>()?))
}

/// `aeroarm px4 --ros2`'s arm command in a `sensor_msgs/msg/JointState` body on [`COMMAND`]:
/// `name` some of `efforts` (the joints' effort inputs `tau_1 ..`; each at most once, any
/// order), `position` their efforts \[N m or N\]: finite, or NaN to hand the joint back to the
/// scenario's joint law (`None`); an infinity is refused. `(joint index, effort)` per name.
pub fn read_arm_command(body: &[u8], efforts: &[String]) -> Result<(Stamp, ArmEfforts), Malformed> {
    let (stamp, named) = named_subset(body, efforts, "an arm command", "input", "the arm's efforts")?;
    let efforts = named.into_iter().map(|(j, name, v)| Ok((j, if v.is_nan() { None } else { Some(finite(name, v)?) })));
    Ok((stamp, efforts.collect::<Result<_, _>>()?))
}

/// The set point of a `geometry_msgs/msg/WrenchStamped` body on [`SET_WRENCH`] (frame `wall` or
/// empty): f_c* = `force.x`, the normal force on the wall (the x of
/// `/aeroarm/contact_wrench_wall`); the friction components and the torque must be 0 (they are
/// not references).
pub fn read_wrench_set_point(body: &[u8]) -> Result<(Stamp, Vec<(Channel, f64)>), Malformed> {
    let mut r = CdrReader::new(body);
    let (stamp, frame) = header(&mut r)?;
    if !(frame.is_empty() || frame == super::WALL) {
        return Err(Malformed(format!("frame_id {frame:?}: a force set point is in {}", super::WALL)));
    }
    let f = finite("force.x", r.f64()?)?;
    for name in ["force.y", "force.z", "torque.x", "torque.y", "torque.z"] {
        let v = r.f64()?;
        if v != 0.0 {
            return Err(Malformed(format!("{name} = {v}: only the normal force force.x is a set point")));
        }
    }
    Ok((stamp, vec![(Channel::Force, f)]))
}

/// summary.json's `serve` part: how the run was driven over DDS and what came in.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ServePart {
    /// `lockstep` or `realtime`.
    pub mode: String,
    /// DDS domain id.
    pub domain: u16,
    /// Lockstep: how long each period waits for its command \[s\]; real time: how long without
    /// any command stops the run \[s\].
    pub timeout_s: f64,
    /// Commands taken (a period's own in lockstep; any valid one in real time).
    pub commands: u64,
    /// Real time: commands that arrived after their period had passed (stamp older than the
    /// current sample; still applied, as the newest held); lockstep: commands for another
    /// period than the awaited one (stale, dropped).
    pub late_commands: u64,
    /// Real time: control periods that began without a new command since the previous one (the
    /// last command held).
    pub held_periods: u64,
    /// Messages on the command topic that were not a valid command (wrong layout, type, names,
    /// non-finite values), dropped.
    pub malformed: u64,
    /// The first such message's problem.
    pub first_malformed: Option<String>,
    /// Samples on the command topic that DDS never handed over (gaps in a writer's sequence
    /// numbers: overwritten in the reader's history under a flood, or lost).
    #[serde(default)]
    pub lost_commands: u64,
    /// Messages on the command topic taken after the run's last control sample (read until the
    /// topic has been quiet for a moment, bounded; docs/ros2.md, "Every message counted"): not
    /// applied. Malformed ones among them are counted in `malformed`, gaps in `lost_commands`.
    #[serde(default)]
    pub after_end: u64,
    /// `aeroarm px4 --ros2`: joints handed back to the scenario's joint law (a command naming
    /// `tau_j` with the value NaN; docs/px4.md).
    #[serde(default)]
    pub released: u64,
    /// Set-point messages taken (docs/ros2.md, "Reference set points").
    #[serde(default)]
    pub set_points: u64,
    /// Of those, stamped before the sample they were taken at (lockstep) or before the previous
    /// sample (real time): applied from the next sample all the same.
    #[serde(default)]
    pub late_set_points: u64,
    /// Messages on the set-point topics that were not a valid set point, dropped.
    #[serde(default)]
    pub malformed_set_points: u64,
    /// The first such message's topic and problem.
    #[serde(default)]
    pub first_malformed_set_point: Option<String>,
    /// Real time: the control samples' lateness against the wall clock \[s\]: mean, RMS, max,
    /// and the samples over one period late.
    pub jitter: Option<Jitter>,
}

/// The lateness of the control samples against their wall-clock deadlines.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Jitter {
    /// Samples measured.
    pub samples: u64,
    /// Mean lateness \[s\].
    pub mean_s: f64,
    /// RMS lateness \[s\].
    pub rms_s: f64,
    /// Largest lateness \[s\].
    pub max_s: f64,
    /// Samples more than one control period late (overruns).
    pub overruns: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ros2_names_on_dds() {
        assert_eq!(dds_topic("/odom"), "rt/odom");
        assert_eq!(dds_topic("/aeroarm/command"), "rt/aeroarm/command");
        assert_eq!(dds_type("sensor_msgs/msg/JointState"), "sensor_msgs::msg::dds_::JointState_");
        assert_eq!(dds_type(CLOCK_TYPE), "rosgraph_msgs::msg::dds_::Clock_");
    }

    /// What the writer writes the reader reads back; reordered names are taken by name; a wrong
    /// count, a missing name, a NaN, a truncated body, a huge count are errors, not panics.
    #[test]
    fn commands_are_read_by_name_and_bad_ones_are_refused() {
        let inputs = ["T", "F", "f_m", "f_e"];
        let mut buf = Vec::new();
        let stamp = Stamp::from_seconds(1.25);
        named_values(&mut buf, stamp, ["f_e", "T", "F", "f_m"].into_iter(), [4.0, 1.0, 2.0, 3.0].into_iter());
        let record = ["theta_c"];
        let mut out = [0.0; 5];
        assert_eq!(read_command(&buf[4..], &inputs, &record, &mut out), Ok(stamp));
        assert_eq!(out[..4], [1.0, 2.0, 3.0, 4.0]);
        assert!(out[4].is_nan(), "a record value not sent is NaN");
        named_values(
            &mut buf,
            stamp,
            ["theta_c", "f_e", "T", "F", "f_m"].into_iter(),
            [0.5, 4.0, 1.0, 2.0, 3.0].into_iter(),
        );
        assert_eq!(read_command(&buf[4..], &inputs, &record, &mut out), Ok(stamp));
        assert_eq!(out, [1.0, 2.0, 3.0, 4.0, 0.5]);
        let bad = |names: &[&str], values: &[f64]| {
            let mut b = Vec::new();
            named_values(&mut b, stamp, names.iter().copied(), values.iter().copied());
            read_command(&b[4..], &inputs, &record, &mut [0.0; 5]).unwrap_err().0
        };
        assert!(bad(&["T", "F", "f_m"], &[1.0, 2.0, 3.0]).contains("3 names"));
        assert!(bad(&["T", "F", "f_m", "x"], &[1.0, 2.0, 3.0, 4.0]).contains("unknown name x"));
        assert!(bad(&["T", "F", "f_m", "T"], &[1.0, 2.0, 3.0, 4.0]).contains("T named twice"));
        assert!(bad(&["T", "F", "f_m", "theta_c"], &[1.0, 2.0, 3.0, 4.0]).contains("no input named f_e"));
        assert!(bad(&["T", "F", "f_m", "f_e"], &[1.0, f64::NAN, 3.0, 4.0]).contains("F = NaN"));
        for cut in [0, 3, 9, buf.len() - 5] {
            assert!(read_command(&buf[4..cut.max(4)], &inputs, &record, &mut out).is_err(), "cut at {cut}");
        }
        let mut huge = buf.clone();
        huge[4 + 8..4 + 12].copy_from_slice(&u32::MAX.to_le_bytes()); // the frame id's length
        assert!(read_command(&huge[4..], &inputs, &record, &mut out).is_err());
        assert!(CdrReader::with_header(&[0, 0, 0, 0, 1]).is_err(), "big-endian is refused");
    }

    /// The three set-point messages read back by family; bad frames, off-plane points,
    /// non-unit quaternions, unknown joints, friction and torque are refused, not panics.
    #[test]
    fn set_points_are_read_and_bad_ones_refused() {
        let stamp = Stamp::from_seconds(0.48);
        let pose = |frame: &str, p: [f64; 3], q: [f64; 4]| {
            let mut b = Vec::new();
            let mut c = Cdr::new(&mut b);
            c.i32(stamp.sec).u32(stamp.nanosec).string(frame).f64s(&p).f64s(&q);
            b
        };
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let ok = pose("world", [0.3, -0.2, 1.5], [0.0, 0.0, h, h]);
        let (s, v) = read_pose_set_point(&ok[4..], true).unwrap();
        assert_eq!(s, stamp);
        let want =
            [(Channel::X, 0.3), (Channel::Y, -0.2), (Channel::Z, 1.5), (Channel::Yaw, std::f64::consts::FRAC_PI_2)];
        assert_eq!(v, want);
        // a tilted quaternion: its heading (ZYX yaw 0.3 of roll 0.2, pitch -0.1, yaw 0.3)
        let (r, pch, y) = (0.2f64, -0.1f64, 0.3f64);
        let (cr, sr, cp, sp, cy, sy) =
            ((r / 2.0).cos(), (r / 2.0).sin(), (pch / 2.0).cos(), (pch / 2.0).sin(), (y / 2.0).cos(), (y / 2.0).sin());
        let q = [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ];
        let (_, v) = read_pose_set_point(&pose("", [0.0; 3], q)[4..], true).unwrap();
        assert!((v[3].1 - 0.3).abs() < 1e-15, "{}", v[3].1);
        // yaw wraps into (-pi, pi]: a half turn and a bit, with w < 0
        let a = 3.5f64;
        let (_, v) =
            read_pose_set_point(&pose("", [0.0; 3], [0.0, 0.0, (a / 2.0).sin(), (a / 2.0).cos()])[4..], true).unwrap();
        assert!((v[3].1 - (a - std::f64::consts::TAU)).abs() < 1e-15);
        // planar: x and z, y must be 0, the orientation ignored
        let (_, v) = read_pose_set_point(&pose("world", [0.3, 0.0, 1.5], [0.0; 4])[4..], false).unwrap();
        assert_eq!(v, [(Channel::X, 0.3), (Channel::Z, 1.5)]);
        let err = |b: &[u8], spatial| read_pose_set_point(&b[4..], spatial).unwrap_err().0;
        assert!(err(&ok, false).contains("position.y = -0.2"));
        assert!(err(&pose("map", [0.0; 3], [0.0, 0.0, 0.0, 1.0]), true).contains("frame_id \"map\""));
        assert!(err(&pose("", [0.0; 3], [0.0; 4]), true).contains("not a unit quaternion"));
        assert!(err(&pose("", [f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]), true).contains("position.x = NaN"));
        assert!(read_pose_set_point(&ok[4..ok.len() - 3], true).is_err(), "truncated");

        let joints = vec!["d_m".to_string(), "d_e".to_string()];
        let mut b = Vec::new();
        named_values(&mut b, stamp, ["d_e"].into_iter(), [0.1].into_iter());
        assert_eq!(read_joint_set_point(&b[4..], &joints), Ok((stamp, vec![(Channel::Joint(1), 0.1)])));
        let jerr = |names: &[&str], values: &[f64]| {
            let mut b = Vec::new();
            named_values(&mut b, stamp, names.iter().copied(), values.iter().copied());
            read_joint_set_point(&b[4..], &joints).unwrap_err().0
        };
        assert!(jerr(&["d_l"], &[0.1]).contains("unknown joint d_l"));
        assert!(jerr(&["d_e", "d_e"], &[0.1, 0.2]).contains("named twice"));
        assert!(jerr(&["d_e"], &[f64::INFINITY]).contains("not finite"));
        assert!(jerr(&[], &[]).contains("0 names"));

        // the arm's efforts (px4 --ros2): NaN hands a joint back, an infinity is refused
        let efforts = vec!["tau_1".to_string(), "tau_2".to_string()];
        let mut b = Vec::new();
        named_values(&mut b, stamp, ["tau_2", "tau_1"].into_iter(), [f64::NAN, 0.5].into_iter());
        assert_eq!(read_arm_command(&b[4..], &efforts), Ok((stamp, vec![(1, None), (0, Some(0.5))])));
        let aerr = |names: &[&str], values: &[f64]| {
            let mut b = Vec::new();
            named_values(&mut b, stamp, names.iter().copied(), values.iter().copied());
            read_arm_command(&b[4..], &efforts).unwrap_err().0
        };
        assert!(aerr(&["tau_3"], &[0.1]).contains("unknown input tau_3"));
        assert!(aerr(&["tau_1"], &[f64::NEG_INFINITY]).contains("tau_1 = -inf is not finite"));
        assert!(aerr(&["tau_1", "tau_1"], &[0.1, f64::NAN]).contains("named twice"));
        assert!(aerr(&["tau_1"], &[]).contains("1 names and 0 values"));

        let wrench = |frame: &str, f: [f64; 3], t: [f64; 3]| {
            let mut b = Vec::new();
            msgs::wrench_stamped(&mut Cdr::new(&mut b), stamp, frame, f, t);
            b
        };
        let (_, v) = read_wrench_set_point(&wrench("wall", [4.0, 0.0, 0.0], [0.0; 3])[4..]).unwrap();
        assert_eq!(v, [(Channel::Force, 4.0)]);
        assert!(read_wrench_set_point(&wrench("world", [4.0, 0.0, 0.0], [0.0; 3])[4..])
            .unwrap_err()
            .0
            .contains("frame_id"));
        assert!(read_wrench_set_point(&wrench("", [4.0, 1.0, 0.0], [0.0; 3])[4..])
            .unwrap_err()
            .0
            .contains("force.y = 1"));
        assert!(read_wrench_set_point(&wrench("", [4.0, 0.0, 0.0], [0.0, 0.0, 2.0])[4..])
            .unwrap_err()
            .0
            .contains("torque.z"));
    }

    #[test]
    fn the_clock_is_a_time() {
        let mut buf = Vec::new();
        clock(&mut buf, Stamp { sec: 3, nanosec: 7 });
        assert_eq!(buf, [0, 1, 0, 0, 3, 0, 0, 0, 7, 0, 0, 0]);
    }
}
