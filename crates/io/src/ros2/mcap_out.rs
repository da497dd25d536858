//! `trajectory.mcap`: the rows as ROS 2 messages ([`super::TOPICS`], CDR, `ros2msg` schemas) in
//! an MCAP file (the `mcap` crate), streamed, and `metadata.yaml` next to it so that the run's
//! directory is a rosbag2 bag (`ros2 bag play DIR`, `rosbags` open it).
//!
//! Streamed with flat memory: the writer holds one chunk (the crate's default target size,
//! uncompressed) and one index entry per finished chunk, never the rows. Atomic like the CSV:
//! written to `trajectory.mcap.partial`, synced and renamed by [`McapRecorder::finish`], and only
//! then `metadata.yaml`. A run that stops early drops the recorder: the `mcap` writer then closes
//! the partial file (summary and footer), so it holds, readable, exactly the rows the CSV's
//! partial file holds; no `metadata.yaml` is written for it.

use super::{Encoder, Ros2Family, Stamp, TOPICS};
use aeroarm_sim::runner::Recorder;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The file name next to `trajectory.csv`.
pub const MCAP_FILE: &str = "trajectory.mcap";
/// rosbag2's metadata file.
pub const METADATA_FILE: &str = "metadata.yaml";

/// The QoS every topic is recorded with (rosbag2's `offered_qos_profiles`, the integer enums of
/// `rmw`): ROS 2's default profile, reliable, volatile, keep last 10, no deadline, lifespan or
/// lease (docs/ros2.md, "QoS").
const QOS: &str = "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n";

fn mcap_err(e: mcap::McapError) -> std::io::Error {
    match e {
        mcap::McapError::Io(e) => e,
        e => std::io::Error::other(e),
    }
}

/// Streams a family's rows to `DIR/trajectory.mcap.partial` (module docs).
pub struct McapRecorder<R: Ros2Family> {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    encoder: Encoder<R>,
    channels: [u16; TOPICS.len()],
    counts: [u64; TOPICS.len()],
    span: Option<(u64, u64)>,
    sequence: u32,
    dir: PathBuf,
}

impl<R: Ros2Family> McapRecorder<R> {
    /// Create `dir/trajectory.mcap.partial` with the schemas and channels of [`TOPICS`], for a
    /// run laid out as `layout` says.
    pub fn create(dir: &Path, layout: R::Layout) -> std::io::Result<Self> {
        let file = File::create(partial(dir))?;
        let opts = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("aeroarm ", env!("CARGO_PKG_VERSION")))
            .compression(None);
        let mut writer = opts.create(BufWriter::with_capacity(1 << 16, file)).map_err(mcap_err)?;
        let meta = BTreeMap::from([("offered_qos_profiles".to_string(), QOS.to_string())]);
        let mut channels = [0u16; TOPICS.len()];
        for (slot, (topic, ty)) in channels.iter_mut().zip(TOPICS) {
            let schema = writer.add_schema(ty.name(), "ros2msg", ty.schema().as_bytes()).map_err(mcap_err)?;
            *slot = writer.add_channel(schema, topic, "cdr", &meta).map_err(mcap_err)?;
        }
        Ok(Self {
            writer: Some(writer),
            encoder: Encoder::new(layout),
            channels,
            counts: [0; TOPICS.len()],
            span: None,
            sequence: 0,
            dir: dir.to_path_buf(),
        })
    }

    /// Close the file (summary, footer), sync, rename it to `trajectory.mcap`, then write
    /// `metadata.yaml` (atomically); returns the MCAP's path.
    pub fn finish(mut self) -> std::io::Result<PathBuf> {
        let Some(mut writer) = self.writer.take() else { unreachable!("finish consumes the recorder") };
        writer.finish().map_err(mcap_err)?;
        let file = writer.into_inner().into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        let path = self.dir.join(MCAP_FILE);
        std::fs::rename(partial(&self.dir), &path)?;
        crate::write_atomic(&self.dir.join(METADATA_FILE), self.metadata().as_bytes())?;
        Ok(path)
    }

    /// rosbag2's `metadata.yaml` (version 5, read by ROS 2 Humble and later and by rosbags).
    fn metadata(&self) -> String {
        use std::fmt::Write as _;
        let (start, end) = self.span.unwrap_or((0, 0));
        let total: u64 = self.counts.iter().sum();
        let qos = QOS.replace('\n', "\\n");
        let mut y = String::from("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n");
        let _ = write!(
            y,
            "  duration:\n    nanoseconds: {}\n  starting_time:\n    nanoseconds_since_epoch: {start}\n  message_count: {total}\n  topics_with_message_count:\n",
            end - start
        );
        for ((topic, ty), n) in TOPICS.iter().zip(self.counts) {
            let _ = write!(
                y,
                "    - topic_metadata:\n        name: {topic}\n        type: {}\n        serialization_format: cdr\n        offered_qos_profiles: \"{qos}\"\n      message_count: {n}\n",
                ty.name()
            );
        }
        let _ = write!(
            y,
            "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - {MCAP_FILE}\n  files:\n    - path: {MCAP_FILE}\n      starting_time:\n        nanoseconds_since_epoch: {start}\n      duration:\n        nanoseconds: {}\n      message_count: {total}\n",
            end - start
        );
        y
    }
}

fn partial(dir: &Path) -> PathBuf {
    dir.join(format!("{MCAP_FILE}.partial"))
}

impl<R: Ros2Family> Recorder<R> for McapRecorder<R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        let Some(writer) = self.writer.as_mut() else { unreachable!("finish consumes the recorder") };
        let ns = Stamp::from_seconds(R::time(row)).nanos();
        let (channels, counts, sequence) = (&self.channels, &mut self.counts, self.sequence);
        self.encoder.encode(row, |topic, data| {
            counts[topic] += 1;
            let header =
                mcap::records::MessageHeader { channel_id: channels[topic], sequence, log_time: ns, publish_time: ns };
            writer.write_to_known_channel(&header, data).map_err(mcap_err)
        })?;
        self.sequence = self.sequence.wrapping_add(1);
        self.span = Some(self.span.map_or((ns, ns), |(a, _)| (a, ns)));
        Ok(())
    }
}

/// A recorder that may be absent (`--mcap` not asked): records into the inner one if there is one.
pub struct Maybe<T>(pub Option<T>);

impl<Row, T: Recorder<Row>> Recorder<Row> for Maybe<T> {
    fn record(&mut self, row: &Row) -> std::io::Result<()> {
        match &mut self.0 {
            Some(r) => r.record(row),
            None => Ok(()),
        }
    }
}
