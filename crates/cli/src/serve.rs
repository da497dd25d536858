//! `aeroarm serve SCENARIO`: the scenario as a ROS 2 participant over DDS (docs/ros2.md,
//! "serve"), with RustDDS (pure Rust, no ROS install). The control law is outside: an
//! [`External`] controller whose [`Link`] publishes each control sample's measurement and takes
//! the peer's command, in lockstep (the simulation waits for each period's command) or in real
//! time (wall-clock paced, the newest command held). The rows go out on trajectory.mcap's topics,
//! encoded by the one [`aeroarm_io::ros2::Encoder`]; the run goes through `aeroarm run`'s
//! [`run::run_into`] (CSV, summary, MCAP, pictures) with a wrapped scenario ([`Served`]) whose
//! simulation is [`run_external`] over the family's model.

use crate::error::CliError;
use crate::run::{self, RunScenario};
use crate::{output, Outputs};
use aeroarm_core::control::Controller;
use aeroarm_io::ros2::dds::{self, Jitter, ServePart};
use aeroarm_io::ros2::{Encoder, Ros2Family, Stamp, TOPICS};
use aeroarm_sim::external::{run_external, Ended, External, ExternalFamily, Link, LinkEnd, Offer};
use aeroarm_sim::runner::{Model, Recorder, RunError, RunReport};
use aeroarm_sim::set_point::{SetPointFamily, SetPoints, Steered};
use rustdds::no_key::{DataReader, DataWriter, Decode, DefaultDecoder, DeserializerAdapter, SerializerAdapter};
use rustdds::policy::{Durability, History, Reliability};
use rustdds::{
    DomainParticipant, DomainParticipantBuilder, QosPolicies, QosPolicyBuilder, RepresentationIdentifier,
    StatusEvented, TopicKind,
};
use std::cell::{Cell, RefCell};
use std::path::Path;
use std::time::{Duration, Instant};

/// How the simulation and the external controller share time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Each control period waits for its own command (stamped with the period's sample time).
    Lockstep,
    /// Control samples at their wall-clock times; the newest command is held.
    Realtime,
}

/// `aeroarm serve`'s options.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ServeOptions {
    /// Lockstep or real time.
    pub mode: Mode,
    /// Lockstep: the wait for each period's command; real time: the longest time without any
    /// command \[s\].
    pub timeout: f64,
    /// The wait for a peer to subscribe to the measurement before the run starts \[s\].
    pub wait_peer: f64,
    /// DDS domain id (ROS_DOMAIN_ID).
    pub domain: u16,
}

/// A message as RustDDS carries it: the CDR body after the encapsulation header, and whether it
/// came as little-endian plain CDR (the only encoding a command is read in).
#[derive(Debug)]
struct Raw {
    body: rustdds::bytes::Bytes,
    plain_le: bool,
}

/// Raw bytes through RustDDS in both directions: the payloads are [`Encoder`]'s (and read back
/// by [`dds::CdrReader`]), not serde's.
struct RawAdapter;

impl SerializerAdapter<Raw> for RawAdapter {
    type Error = std::io::Error;
    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }
    fn to_bytes(value: &Raw) -> Result<rustdds::bytes::Bytes, std::io::Error> {
        Ok(value.body.clone())
    }
}

const ENCODINGS: [RepresentationIdentifier; 6] = [
    RepresentationIdentifier::CDR_LE,
    RepresentationIdentifier::CDR_BE,
    RepresentationIdentifier::PL_CDR_LE,
    RepresentationIdentifier::PL_CDR_BE,
    RepresentationIdentifier::CDR2_LE,
    RepresentationIdentifier::CDR2_BE,
];

impl DeserializerAdapter<Raw> for RawAdapter {
    type Error = std::io::Error;
    type Decoded = Raw;
    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &ENCODINGS
    }
    fn transform_decoded(decoded: Raw) -> Raw {
        decoded
    }
}

#[derive(Clone)]
struct RawDecoder;

impl<'de> Decode<'de, Raw> for RawDecoder {
    type Error = std::io::Error;
    fn decode_bytes(self, bytes: &'de [u8], encoding: RepresentationIdentifier) -> Result<Raw, std::io::Error> {
        let plain_le = encoding == RepresentationIdentifier::CDR_LE;
        Ok(Raw { body: rustdds::bytes::Bytes::copy_from_slice(bytes), plain_le })
    }
}

impl DefaultDecoder<Raw> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

type Writer = DataWriter<Raw, RawAdapter>;

/// ROS 2's default QoS profile (rmw_qos_profile_default): reliable, volatile, keep last 10.
fn ros2_default_qos() -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::Reliable { max_blocking_time: rustdds::Duration::from_millis(100) })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
        .build()
}

type Reader = RefCell<DataReader<Raw, RawAdapter>>;

/// The command reader's samples held until taken: a burst of other messages on the command
/// topic (a flooding peer: all writers share the no-key topic's one history) evicts the awaited
/// command only past this many; at most this many messages (a few hundred bytes each) are held.
const COMMAND_HISTORY: i32 = 4096;

/// ROS 2's default profile with a deep keep-last history ([`COMMAND_HISTORY`]) for the command
/// reader: the history is the reader's own (not matched against the writers' QoS).
fn command_qos() -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::Reliable { max_blocking_time: rustdds::Duration::from_millis(100) })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: COMMAND_HISTORY })
        .resource_limits(rustdds::policy::ResourceLimits {
            max_samples: COMMAND_HISTORY,
            max_instances: 1,
            max_samples_per_instance: COMMAND_HISTORY,
        })
        .build()
}

/// After the run, how long the command topic must be quiet before the last messages are taken
/// as all there is ([`DdsLink::drain_after_end`]).
const AFTER_END_QUIET: Duration = Duration::from_millis(300);
/// After the run, the longest the command topic is read.
const AFTER_END_LIMIT: Duration = Duration::from_secs(3);

/// The participant, its writers, the command reader and the set-point readers.
pub(crate) struct Dds {
    _participant: DomainParticipant,
    rows: Vec<Writer>,
    clock: Writer,
    measurement: Writer,
    command: Reader,
    /// [`dds::SET_POSE`], [`dds::SET_JOINTS`], [`dds::SET_WRENCH`].
    set_points: [Reader; 3],
}

fn dds_error(what: &str, e: impl std::fmt::Debug) -> CliError {
    CliError::Io(format!("DDS: {what} failed: {e:?}"))
}

impl Dds {
    pub(crate) fn new(domain: u16) -> Result<Self, CliError> {
        let participant =
            DomainParticipantBuilder::new(domain).build().map_err(|e| dds_error("joining the domain", e))?;
        let qos = ros2_default_qos();
        let publisher = participant.create_publisher(&qos).map_err(|e| dds_error("a publisher", e))?;
        let subscriber = participant.create_subscriber(&qos).map_err(|e| dds_error("a subscriber", e))?;
        let writer = |name: &str, ty: &str| -> Result<Writer, CliError> {
            let topic = participant
                .create_topic(dds::dds_topic(name), dds::dds_type(ty), &qos, TopicKind::NoKey)
                .map_err(|e| dds_error(&format!("topic {name}"), e))?;
            publisher.create_datawriter_no_key::<Raw, RawAdapter>(&topic, None).map_err(|e| dds_error("a writer", e))
        };
        let rows = TOPICS.iter().map(|(name, ty)| writer(name, ty.name())).collect::<Result<_, _>>()?;
        let joint_state = aeroarm_io::ros2::MsgType::JointState.name();
        let clock = writer(dds::CLOCK, dds::CLOCK_TYPE)?;
        let measurement = writer(dds::MEASUREMENT, joint_state)?;
        let reader = |name: &str, ty: &str, reader_qos: &QosPolicies| -> Result<Reader, CliError> {
            let topic = participant
                .create_topic(dds::dds_topic(name), dds::dds_type(ty), &qos, TopicKind::NoKey)
                .map_err(|e| dds_error(&format!("topic {name}"), e))?;
            let r = subscriber
                .create_datareader_no_key::<Raw, RawAdapter>(&topic, Some(reader_qos.clone()))
                .map_err(|e| dds_error(&format!("the reader of {name}"), e))?;
            Ok(RefCell::new(r))
        };
        let command = reader(dds::COMMAND, joint_state, &command_qos())?;
        let set_points = [
            reader(dds::SET_POSE, dds::POSE_STAMPED_TYPE, &qos)?,
            reader(dds::SET_JOINTS, joint_state, &qos)?,
            reader(dds::SET_WRENCH, aeroarm_io::ros2::MsgType::WrenchStamped.name(), &qos)?,
        ];
        Ok(Self { _participant: participant, rows, clock, measurement, command, set_points })
    }

    /// `/clock` at `stamp` (`buf` the encoding buffer).
    pub(crate) fn publish_clock(&self, buf: &mut Vec<u8>, stamp: Stamp) -> std::io::Result<()> {
        dds::clock(buf, stamp);
        Self::publish(&self.clock, buf)
    }

    /// `/aeroarm/measurement` at `stamp`: `names` (the family's state entries, then `f_c`) and
    /// their measured `values`.
    pub(crate) fn publish_measurement<'n>(
        &self,
        buf: &mut Vec<u8>,
        stamp: Stamp,
        names: impl ExactSizeIterator<Item = &'n str>,
        values: impl ExactSizeIterator<Item = f64>,
    ) -> std::io::Result<()> {
        dds::named_values(buf, stamp, names, values);
        Self::publish(&self.measurement, buf)
    }

    /// Publish a whole encoded message (header included) on `w`.
    fn publish(w: &Writer, msg: &[u8]) -> std::io::Result<()> {
        let body = rustdds::bytes::Bytes::copy_from_slice(&msg[4..]);
        w.write(Raw { body, plain_le: true }, None).map_err(|e| std::io::Error::other(format!("DDS write: {e:?}")))
    }

    /// Wait up to `limit` for a subscriber of the measurement (the peer); whether one came.
    fn wait_for_peer(&self, limit: Duration) -> bool {
        let start = Instant::now();
        while start.elapsed() < limit {
            let matched = std::iter::from_fn(|| self.measurement.try_recv_status()).any(
                |s| matches!(s, rustdds::DataWriterStatus::PublicationMatched { current, .. } if current.count() > 0),
            );
            if matched {
                // let the peer's command writer match our reader too
                std::thread::sleep(Duration::from_millis(300));
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }
}

/// The rows on trajectory.mcap's topics.
pub(crate) struct DdsRows<'a, R: Ros2Family + 'static> {
    pub dds: &'a Dds,
    pub encoder: Encoder<R>,
}

impl<R: Ros2Family> Recorder<R> for DdsRows<'_, R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        let rows = &self.dds.rows;
        self.encoder.encode(row, |topic, msg| Dds::publish(&rows[topic], msg))
    }
}

/// Rows to both.
pub(crate) struct Both<'a, 'b, R>(pub &'a mut dyn Recorder<R>, pub &'b mut dyn Recorder<R>);

impl<R> Recorder<R> for Both<'_, '_, R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        self.0.record(row)?;
        self.1.record(row)
    }
}

/// The link over DDS: measurement and `/clock` out, commands in.
struct DdsLink<'a> {
    dds: &'a Dds,
    opts: ServeOptions,
    state_names: &'static [&'static str],
    inputs: &'static [&'static str],
    record: &'static [&'static str],
    rate: f64,
    buf: Vec<u8>,
    scratch: Vec<f64>,
    part: ServePart,
    /// Real time: the wall clock of sample 0, the last command's arrival, whether a new one came
    /// this period, the lateness sums.
    start: Option<Instant>,
    last_command: Option<Instant>,
    last_stamp: Option<Stamp>,
    lateness: (f64, f64, f64, u64, u64),
    /// The set points taken, for the reference ([`Steered`]).
    points: SetPoints,
    /// The arm's joint names (a joint set point's names).
    joints: Vec<String>,
    /// Whether the base set point has y* and yaw* (not the planar family).
    spatial: bool,
    /// The last sequence number taken from each command writer (gaps are lost commands).
    sequences: Vec<(rustdds::GUID, i64)>,
}

impl<'a> DdsLink<'a> {
    fn new<F: ExternalFamily + SetPointFamily>(
        dds: &'a Dds,
        opts: ServeOptions,
        rate: f64,
        points: SetPoints,
        joints: Vec<String>,
    ) -> Self {
        let mode = match opts.mode {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        };
        Self {
            dds,
            opts,
            state_names: F::STATE_NAMES,
            inputs: F::INPUT_NAMES,
            record: F::RECORD_NAMES,
            rate,
            buf: Vec::with_capacity(1024),
            scratch: vec![0.0; F::INPUT_NAMES.len() + F::RECORD_NAMES.len()],
            part: ServePart { mode: mode.into(), domain: opts.domain, timeout_s: opts.timeout, ..ServePart::default() },
            start: None,
            last_command: None,
            last_stamp: None,
            lateness: (0.0, 0.0, 0.0, 0, 0),
            points,
            joints,
            spatial: F::SPATIAL_BASE,
            sequences: Vec::new(),
        }
    }

    /// Count the command samples DDS never handed over: the gap before `sn` in its writer's
    /// sequence numbers (writers beyond the first 64 are not tracked).
    fn count_gap(&mut self, id: rustdds::SampleIdentity) {
        let sn = i64::from(id.sequence_number);
        let tracked = self.sequences.len();
        match self.sequences.iter_mut().find(|(w, _)| *w == id.writer_guid) {
            Some((_, last)) => {
                self.part.lost_commands += (sn - *last - 1).max(0) as u64;
                *last = sn.max(*last);
            }
            None if tracked < 64 => {
                // a writer's numbers start at 1: the ones before its first sample were lost too
                self.part.lost_commands += (sn - 1).max(0) as u64;
                self.sequences.push((id.writer_guid, sn));
            }
            None => {}
        }
    }

    /// Every set point waiting, taken at sample `k` ([`take_set_points`]).
    fn take_set_points(&mut self, k: u64, late_before: u64) {
        let at = SampleClock { k, rate: self.rate };
        take_set_points(self.dds, &mut self.part, &self.points, &self.joints, self.spatial, at, late_before);
    }

    fn offer(&mut self, offer: &Offer<'_>, stamp: Stamp) -> Result<(), LinkEnd> {
        let io = |e: std::io::Error| LinkEnd { status: "timeout", reason: format!("publishing failed: {e}") };
        dds::clock(&mut self.buf, stamp);
        Dds::publish(&self.dds.clock, &self.buf).map_err(io)?;
        let names = self.state_names.iter().copied().chain(std::iter::once("f_c"));
        let names: Vec<&str> = names.collect();
        self.dds
            .publish_measurement(&mut self.buf, stamp, names.into_iter(), offer.measured.iter().copied())
            .map_err(io)
    }

    /// Every message on the command topic taken so far, valid or not, and the ones DDS lost.
    fn heard(&self) -> u64 {
        let p = &self.part;
        p.commands + p.late_commands + p.malformed + p.lost_commands + p.after_end
    }

    /// After the run's last control sample: what still comes on the command topic is read (the
    /// messages already on their way, a flood that outlasts the run), counted as `after_end`
    /// (malformed ones as `malformed`, gaps as `lost_commands`), until the topic has been quiet
    /// for [`AFTER_END_QUIET`] or for at most [`AFTER_END_LIMIT`] in all.
    fn drain_after_end(&mut self) {
        let start = Instant::now();
        let mut last = (start, self.heard());
        while last.0.elapsed() < AFTER_END_QUIET && start.elapsed() < AFTER_END_LIMIT {
            self.drain(|part, _, _| {
                part.after_end += 1;
                false
            });
            let heard = self.heard();
            if heard != last.1 {
                last = (Instant::now(), heard);
            } else {
                std::thread::sleep(Duration::from_millis(1));
            }
        }
    }

    /// Every command waiting: valid ones through `take(stamp, values)`, the others counted.
    fn drain(&mut self, mut take: impl FnMut(&mut ServePart, Stamp, &[f64]) -> bool) -> bool {
        let dds = self.dds;
        let mut reader = dds.command.borrow_mut();
        loop {
            let sample = match reader.take_next_sample() {
                Ok(Some(s)) => {
                    self.count_gap(s.sample_info().sample_identity());
                    s.into_value()
                }
                Ok(None) => return false,
                Err(e) => {
                    self.part.malformed += 1;
                    self.part.first_malformed.get_or_insert_with(|| format!("unreadable sample: {e:?}"));
                    continue;
                }
            };
            let read = if sample.plain_le {
                dds::read_command(&sample.body, self.inputs, self.record, &mut self.scratch)
            } else {
                Err(dds::Malformed("not little-endian plain CDR (XCDR1)".into()))
            };
            match read {
                Ok(stamp) => {
                    if take(&mut self.part, stamp, &self.scratch) {
                        return true;
                    }
                }
                Err(e) => {
                    self.part.malformed += 1;
                    self.part.first_malformed.get_or_insert(e.0);
                }
            }
        }
    }

    fn lockstep(&mut self, offer: &Offer<'_>, command: &mut [f64]) -> Result<(), LinkEnd> {
        let stamp = Stamp::from_seconds(offer.t);
        self.offer(offer, stamp)?;
        let limit = Duration::from_secs_f64(self.opts.timeout);
        let start = Instant::now();
        let mut spins = 0u32;
        loop {
            let got = self.drain(|part, s, values| {
                if s == stamp {
                    command.copy_from_slice(values);
                    part.commands += 1;
                    true
                } else {
                    part.late_commands += 1;
                    false
                }
            });
            if got {
                self.last_stamp = Some(stamp);
                self.take_set_points(offer.k, stamp.nanos());
                return Ok(());
            }
            if crate::interrupt::interrupted() {
                // SIGINT: the held command; the run's recorder stops it before any row of this
                // period (as `aeroarm run` stops on SIGINT)
                return Ok(());
            }
            if start.elapsed() >= limit {
                let last = match self.last_stamp {
                    Some(s) => format!("the last was for t = {} s", s.nanos() as f64 * 1e-9),
                    None => "none came before".into(),
                };
                return Err(LinkEnd {
                    status: "timeout",
                    reason: format!(
                        "no command on {} for the sample at t = {} s within {} s ({} commands taken, {last}; \
                         {} malformed, {} for other samples, {} lost in DDS)",
                        dds::COMMAND,
                        offer.t,
                        self.opts.timeout,
                        self.part.commands,
                        self.part.malformed,
                        self.part.late_commands,
                        self.part.lost_commands
                    ),
                });
            }
            spins += 1;
            if spins < 200 {
                std::thread::yield_now();
            } else {
                std::thread::sleep(Duration::from_micros(50));
            }
        }
    }

    fn realtime(&mut self, offer: &Offer<'_>, command: &mut [f64]) -> Result<(), LinkEnd> {
        if self.start.is_none() {
            // the first sample waits for its command as in lockstep (nothing is held before the
            // controller has spoken); the wall clock starts when it has come
            self.lockstep(offer, command)?;
            let now = Instant::now();
            (self.start, self.last_command) = (Some(now), Some(now));
            self.lateness.4 += 1;
            return Ok(());
        }
        let start = self.start.unwrap_or_else(Instant::now);
        let deadline = start + Duration::from_secs_f64(offer.k as f64 / self.rate);
        // sleep to near the deadline, then spin: the sample is taken at its wall-clock time
        loop {
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            let left = deadline - now;
            if left > Duration::from_micros(300) {
                std::thread::sleep(left - Duration::from_micros(200));
            } else {
                std::hint::spin_loop();
            }
        }
        let late = Instant::now().duration_since(deadline).as_secs_f64();
        let l = &mut self.lateness;
        l.0 += late;
        l.1 += late * late;
        l.2 = l.2.max(late);
        if late > 1.0 / self.rate {
            l.3 += 1;
        }
        l.4 += 1;
        // the commands that came during the period: the newest is applied
        let previous = Stamp::from_seconds((offer.k.saturating_sub(1)) as f64 / self.rate).nanos();
        let mut fresh = false;
        let mut newest: Option<Stamp> = None;
        self.drain(|part, s, values| {
            part.commands += 1;
            if s.nanos() < previous {
                part.late_commands += 1;
            }
            if newest.is_none_or(|n| s.nanos() >= n.nanos()) {
                newest = Some(s);
                command.copy_from_slice(values);
            }
            fresh = true;
            false
        });
        self.take_set_points(offer.k, previous);
        let now = Instant::now();
        if fresh {
            self.last_command = Some(now);
            self.last_stamp = newest;
        } else if offer.k > 0 {
            self.part.held_periods += 1;
        }
        let since = self.last_command.unwrap_or(start);
        if now.duration_since(since).as_secs_f64() > self.opts.timeout {
            return Err(LinkEnd {
                status: "timeout",
                reason: format!(
                    "no command on {} for {} s of wall time (at the sample t = {} s; {} commands taken)",
                    dds::COMMAND,
                    self.opts.timeout,
                    offer.t,
                    self.part.commands
                ),
            });
        }
        self.offer(offer, Stamp::from_seconds(offer.t))
    }

    /// The counters for summary.json.
    fn part(&self) -> ServePart {
        let mut part = self.part.clone();
        let (sum, sq, max, overruns, samples) = self.lateness;
        if samples > 0 {
            let k = samples as f64;
            part.jitter = Some(Jitter { samples, mean_s: sum / k, rms_s: (sq / k).sqrt(), max_s: max, overruns });
        }
        part
    }
}

impl Link for DdsLink<'_> {
    fn exchange(&mut self, offer: &Offer<'_>, command: &mut [f64]) -> Result<(), LinkEnd> {
        match self.opts.mode {
            Mode::Lockstep => self.lockstep(offer, command),
            Mode::Realtime => self.realtime(offer, command),
        }
    }
}

/// A control sample's index and the control rate: `t_k = k / rate`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SampleClock {
    /// k.
    pub k: u64,
    /// Control rate \[Hz\].
    pub rate: f64,
}

/// Every message waiting on `reader` decoded by `read`; stamped after sample `at`: refused;
/// `take(part, stamp, values)` for each valid one, `refuse(part, topic: problem)` for the others.
fn take_each<V>(
    reader: &Reader,
    at: SampleClock,
    part: &mut ServePart,
    read: impl Fn(&[u8]) -> Result<(Stamp, V), dds::Malformed>,
    mut take: impl FnMut(&mut ServePart, Stamp, V),
    mut refuse: impl FnMut(&mut ServePart, String),
) {
    let now = Stamp::from_seconds(at.k as f64 / at.rate).nanos();
    let mut reader = reader.borrow_mut();
    loop {
        let read = match reader.take_next_sample() {
            Ok(Some(s)) => {
                let sample = s.into_value();
                if sample.plain_le {
                    read(&sample.body)
                } else {
                    Err(dds::Malformed("not little-endian plain CDR (XCDR1)".into()))
                }
            }
            Ok(None) => return,
            Err(e) => Err(dds::Malformed(format!("unreadable sample: {e:?}"))),
        };
        let read = read.and_then(|(stamp, values)| {
            if stamp.nanos() > now {
                let t = stamp.nanos() as f64 * 1e-9;
                Err(dds::Malformed(format!("stamped t = {t} s, after the sample t = {} s", at.k as f64 / at.rate)))
            } else {
                Ok((stamp, values))
            }
        });
        match read {
            Ok((stamp, values)) => take(part, stamp, values),
            Err(e) => refuse(part, e.0),
        }
    }
}

/// Every set point waiting, taken at sample `at` and effective from sample k + 1
/// ([`aeroarm_sim::set_point`]); stamped after t_k: refused; before `late_before` \[ns\]:
/// counted late. `joints`: the arm's joint names; `spatial`: the base has y* and yaw*.
pub(crate) fn take_set_points(
    dds: &Dds,
    part: &mut ServePart,
    points: &SetPoints,
    joints: &[String],
    spatial: bool,
    at: SampleClock,
    late_before: u64,
) {
    let from = (at.k + 1) as f64 / at.rate;
    let topics = [dds::SET_POSE, dds::SET_JOINTS, dds::SET_WRENCH];
    for (i, topic) in topics.into_iter().enumerate() {
        let read = |body: &[u8]| match i {
            0 => dds::read_pose_set_point(body, spatial),
            1 => dds::read_joint_set_point(body, joints),
            _ => dds::read_wrench_set_point(body),
        };
        take_each(
            &dds.set_points[i],
            at,
            part,
            read,
            |part, stamp, values| {
                part.set_points += 1;
                if stamp.nanos() < late_before {
                    part.late_set_points += 1;
                }
                for (c, v) in values {
                    points.set(c, v, from);
                }
            },
            |part, problem| {
                part.malformed_set_points += 1;
                part.first_malformed_set_point.get_or_insert_with(|| format!("{topic}: {problem}"));
            },
        );
    }
}

/// `aeroarm px4 --ros2`: every arm command waiting on the command topic (a `JointState` naming
/// some of `names`, the joints' effort inputs `tau_1 ..`; [`dds::read_arm_command`]), taken at
/// sample `at`: `apply(j, effort)` for each joint named, held from sample k + 1 on (`None`: the
/// joint is handed back to the scenario's joint law, counted as `released`).
pub(crate) fn take_arm_commands(
    dds: &Dds,
    part: &mut ServePart,
    names: &[String],
    at: SampleClock,
    mut apply: impl FnMut(usize, Option<f64>),
) {
    take_each(
        &dds.command,
        at,
        part,
        |body| dds::read_arm_command(body, names),
        |part, _, efforts| {
            part.commands += 1;
            for (j, e) in efforts {
                part.released += u64::from(e.is_none());
                apply(j, e);
            }
        },
        |part, problem| {
            part.malformed += 1;
            part.first_malformed.get_or_insert(problem);
        },
    );
}

/// A family's scenario as `aeroarm serve` runs it: its model (the law is replaced by the
/// external controller) and its control rate.
pub(crate) trait Serve: RunScenario<F: ExternalFamily + SetPointFamily> {
    /// The scenario's own law (replaced).
    type Law: Controller<Self::F>;
    /// The scenario's model.
    fn model(&self) -> Model<Self::F, Self::Law>;
    /// Control rate \[Hz\].
    fn rate(&self) -> f64;
}

impl Serve for aeroarm_sim::scenario::Scenario {
    type Law = aeroarm_core::control::ShippedController;
    fn model(&self) -> Model<Self::F, Self::Law> {
        aeroarm_sim::scenario::Scenario::model(self)
    }
    fn rate(&self) -> f64 {
        self.rate
    }
}

impl Serve for aeroarm_sim::spatial::Scenario3 {
    type Law = aeroarm_core::spatial::control::ShippedController3;
    fn model(&self) -> Model<Self::F, Self::Law> {
        aeroarm_sim::spatial::Scenario3::model(self)
    }
    fn rate(&self) -> f64 {
        self.rate
    }
}

impl Serve for aeroarm_sim::multirotor::ScenarioMr {
    type Law = aeroarm_core::multirotor::control::ShippedControllerMr;
    fn model(&self) -> Model<Self::F, Self::Law> {
        aeroarm_sim::multirotor::ScenarioMr::model(self)
    }
    fn rate(&self) -> f64 {
        self.rate
    }
}

/// The scenario with its simulation over DDS: everything else is the scenario's, so
/// [`run::run_into`] writes what `aeroarm run` writes.
struct Served<'a, S: Serve> {
    scn: &'a S,
    dds: &'a Dds,
    opts: ServeOptions,
    part: RefCell<Option<ServePart>>,
    ended: RefCell<Option<Ended<S::F>>>,
    wall: Cell<f64>,
}

impl<S: Serve> RunScenario for Served<'_, S> {
    type F = S::F;
    type Row = S::Row;
    type Keep = S::Keep;
    fn facts(&self) -> run::Facts<'_> {
        self.scn.facts()
    }
    fn label(&self) -> String {
        format!("{} (served)", self.scn.label())
    }
    fn table(&self) -> aeroarm_io::Table<Self::Row> {
        self.scn.table()
    }
    fn mcap_layout(&self) -> <Self::Row as Ros2Family>::Layout {
        self.scn.mcap_layout()
    }
    fn keep(outputs: Outputs) -> Self::Keep {
        S::keep(outputs)
    }
    fn simulate(
        &self,
        rec: &mut dyn Recorder<Self::Row>,
        progress: &mut dyn FnMut(f64),
    ) -> Result<RunReport<Self::F>, RunError> {
        let started = Instant::now();
        let points = SetPoints::new();
        let joints = <S::Row as Ros2Family>::joint_names(&self.scn.mcap_layout());
        let link = DdsLink::new::<S::F>(self.dds, self.opts, self.scn.rate(), points.clone(), joints);
        let inputs = vec![0.0; <S::F as aeroarm_core::family::Family>::INPUT_NAMES.len()];
        let mut model = self.scn.model().with_controller(External::<S::F, _>::new(link, &inputs));
        // the references: the scenario's, moved by the set points the peers send
        model.reference = <S::F as SetPointFamily>::boxed(Steered::new(model.reference, points));
        let mut rows = DdsRows { dds: self.dds, encoder: Encoder::<S::Row>::new(self.scn.mcap_layout()) };
        let result = run_external(&model, &mut Both(rec, &mut rows), progress);
        model.controller.link_mut().drain_after_end();
        *self.part.borrow_mut() = Some(model.controller.link().part());
        self.wall.set(started.elapsed().as_secs_f64());
        match result? {
            Ok(report) => Ok(report),
            Err(ended) => {
                let reason = ended.end.reason.clone();
                *self.ended.borrow_mut() = Some(ended);
                Err(RunError::Record(std::io::Error::other(reason)))
            }
        }
    }
    fn summary(&self, report: &RunReport<Self::F>, wall_time: f64) -> output::Summary {
        let mut s = self.scn.summary(report, wall_time);
        // the law was the peer's, whatever the file names
        s.controller = "external".into();
        s.serve = self.part.borrow().clone();
        s
    }
    fn metrics_phrase(&self, m: &<Self::F as aeroarm_sim::engine::RunFamily>::Metrics) -> String {
        self.scn.metrics_phrase(m)
    }
    fn monitor_line(
        &self,
        m: &<Self::F as aeroarm_sim::engine::RunFamily>::Metrics,
        events: &[aeroarm_io::MonitorEvent],
    ) -> String {
        self.scn.monitor_line(m, events)
    }
    fn pictures(
        &self,
        kept: Self::Keep,
        summary: output::Summary,
        out: &Path,
        outputs: Outputs,
        quiet: bool,
    ) -> Result<(), CliError> {
        self.scn.pictures(kept, summary, out, outputs, quiet)
    }
}

/// `aeroarm serve` of a loaded scenario of any family that has an external controller.
pub(crate) fn serve_scenario<S: Serve>(
    scn: &S,
    path: &Path,
    out: &Path,
    quiet: bool,
    outputs: Outputs,
    force: bool,
    opts: ServeOptions,
) -> Result<(), CliError> {
    for (flag, v) in [("--timeout", opts.timeout), ("--wait-peer", opts.wait_peer)] {
        if !(v.is_finite() && v > 0.0 && v <= 86_400.0) {
            return Err(CliError::Input(format!("{flag} {v}: must be a time in seconds in (0, 86400]")));
        }
    }
    for w in scn.facts().warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    output::prepare_dir(out, output::Kind::Run, force)?;
    let dds = Dds::new(opts.domain)?;
    let name = scn.facts().name;
    if !quiet {
        eprintln!(
            "{name}: serving on DDS domain {} ({}), waiting up to {} s for a subscriber of {}",
            opts.domain,
            if opts.mode == Mode::Lockstep { "lockstep" } else { "real time" },
            opts.wait_peer,
            dds::dds_topic(dds::MEASUREMENT)
        );
    }
    if !dds.wait_for_peer(Duration::from_secs_f64(opts.wait_peer)) {
        return Err(CliError::Timeout(format!(
            "{name}: no peer subscribed to {} within --wait-peer {} s; nothing was run",
            dds::dds_topic(dds::MEASUREMENT),
            opts.wait_peer
        )));
    }
    let served =
        Served { scn, dds: &dds, opts, part: RefCell::new(None), ended: RefCell::new(None), wall: Cell::new(0.0) };
    let result = run::run_into(&served, out, quiet, outputs);
    let Some(ended) = served.ended.take() else { return result };
    // The rows so far stay under their partial names (as for an interrupted run); summary.json
    // says how the run ended.
    let mut summary = served.summary(&ended.report, served.wall.get());
    summary.status = aeroarm_io::summary::Status::Timeout;
    summary.stop = Some(aeroarm_io::summary::StopInfo { reason: ended.end.reason.clone(), t: ended.t });
    if let Err(e) = summary.write(out) {
        return Err(CliError::Io(format!("writing {} failed: {e}", out.join("summary.json").display())));
    }
    Err(CliError::Timeout(format!(
        "{name}: {} at t = {} s: {}; rows up to then are in {} (incomplete), summary.json has status \"timeout\"",
        ended.end.status,
        ended.t,
        ended.end.reason,
        out.join("trajectory.csv.partial").display()
    )))
}
