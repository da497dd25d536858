//! What `aeroarm serve` puts on and takes off the DDS wire besides the rows' topics
//! (docs/ros2.md, "serve"): the ROS 2 names on DDS, `/clock`, the measurement and command
//! messages, a bounds-checked CDR reader for what peers send, and summary.json's `serve` part.
//! The transport itself (the DDS participant) is the command's; this module is plain bytes.
//!
//! ROS 2's `rmw` maps a topic `/a/b` to the DDS topic `rt/a/b` and a type `pkg/msg/T` to the DDS
//! type name `pkg::msg::dds_::T_`; payloads are the plain CDR of [`super::cdr`].

use super::cdr::{Cdr, CDR_LE};
use super::msgs::{self, Stamp};
use serde::{Deserialize, Serialize};

/// The measurement at every control sample (`sensor_msgs/msg/JointState`): `name` = the family's
/// state entries and `f_c`, `position` = the measured values, stamped with the sample time.
pub const MEASUREMENT: &str = "/aeroarm/measurement";
/// The command (`sensor_msgs/msg/JointState`): `name` = the family's inputs, `position` = their
/// values, stamped with the measurement's stamp it answers.
pub const COMMAND: &str = "/aeroarm/command";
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

    #[test]
    fn the_clock_is_a_time() {
        let mut buf = Vec::new();
        clock(&mut buf, Stamp { sec: 3, nanosec: 7 });
        assert_eq!(buf, [0, 1, 0, 0, 3, 0, 0, 0, 7, 0, 0, 0]);
    }
}
