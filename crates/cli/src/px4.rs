//! `aeroarm px4 SCENARIO`: PX4 software-in-the-loop for the multirotor family (docs/px4.md).
//!
//! A TCP server (loopback, port 4560 by default: where PX4's `simulator_mavlink` connects)
//! speaking MAVLink 2, `common` dialect, through the `mavlink` crate. Lockstep: the server sends
//! the readings of the current sample (HIL_SENSOR always; HIL_GPS, HIL_STATE_QUATERNION when
//! due), then waits for one HIL_ACTUATOR_CONTROLS, which advances the simulation by one control
//! period ([`Lockstep::actuate`], the one runner's `step`). Simulated time never moves without
//! an actuator message. The rows and summary.json are `aeroarm run`'s
//! ([`run::run_into_with`]); a peer that closes, goes silent past `--timeout` or stops
//! reading ends the run with status `disconnected` (exit 7), outputs kept; px4.json beside them
//! counts what crossed the link (messages by type, bytes dropped as malformed).

use crate::error::CliError;
use crate::{interrupt, run, Outputs};
use aeroarm_sim::multirotor::{RowMr, RunReportMr, ScenarioMr};
use aeroarm_sim::px4::motor::MotorModel;
use aeroarm_sim::px4::{Lockstep, Px4Config, Rates, Readings};
use aeroarm_sim::runner::{Recorder, RunError};
use mavlink::dialects::common::{
    HilSensorUpdatedFlags, MavMessage, MavModeFlag, HIL_GPS_DATA, HIL_SENSOR_DATA, HIL_STATE_QUATERNION_DATA,
};
use mavlink::{MavHeader, MavlinkVersion, Message};
use std::collections::BTreeMap;
use std::io::{ErrorKind, Read, Write};
use std::net::{IpAddr, SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What `aeroarm px4` is asked besides the scenario.
#[derive(Clone, Debug)]
pub(crate) struct Px4Args {
    /// The address to listen on.
    pub bind: IpAddr,
    /// The TCP port (0: any free one, said on stderr).
    pub port: u16,
    /// Seconds without an actuator message (or a blocked write) before the run ends.
    pub timeout: f64,
    /// Seconds to wait for PX4 to connect.
    pub connect_timeout: f64,
    /// The run's configuration.
    pub config: Px4Config,
    /// `--ros2`: the DDS domain of the ROS 2 side (the rows' topics, the measurement and `/clock`
    /// published, the arm's commands and the set points subscribed; docs/px4.md, "The arm over
    /// ROS 2").
    pub ros2: Option<u16>,
}

/// The link's counters (px4.json).
#[derive(Clone, Debug, Default, serde::Serialize)]
struct LinkStats {
    /// The peer's address.
    peer: Option<String>,
    /// Messages received, by MAVLink name (CRC-valid frames of the common dialect).
    received: BTreeMap<String, u64>,
    /// Messages sent, by name.
    sent: BTreeMap<String, u64>,
    /// HIL_ACTUATOR_CONTROLS applied (one control period each).
    actuator_applied: u64,
    /// Of those, while PX4 reported the vehicle disarmed (rotors idle).
    actuator_disarmed: u64,
    /// Non-finite motor commands replaced by 0.
    actuator_non_finite: u64,
    /// Messages of other types, ignored (counted in `received` too).
    ignored: u64,
    /// CRC-valid frames whose payload did not decode (e.g. a flag outside its enum).
    undecodable: u64,
    /// Bytes received.
    bytes_received: u64,
    /// Bytes that were not part of a CRC-valid frame of the dialect (malformed, unknown ids, a
    /// partial frame at the end), skipped.
    bytes_dropped: u64,
    /// Frames that arrived after the run's end (not applied).
    after_end: u64,
    /// Simulated time the ground hold released the base \[s\].
    released_t: Option<f64>,
    /// How the link ended.
    end: String,
    /// `--ros2`: what came over DDS (the arm's commands, the set points).
    #[serde(skip_serializing_if = "Option::is_none")]
    ros2: Option<aeroarm_io::ros2::dds::ServePart>,
}

/// A reader that counts what it reads.
struct Counting<R> {
    inner: R,
    bytes: u64,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }
}

/// The poll interval of blocking reads (SIGINT and the timeout are checked between polls).
const POLL: Duration = Duration::from_millis(50);

/// `aeroarm px4`: listen, run the scenario in lockstep with the peer into `out` (prepared by
/// `prepare`, called once the port is bound, so that a bad port writes nothing).
pub(crate) fn run_px4(
    scn: &ScenarioMr,
    args: &Px4Args,
    out: &Path,
    quiet: bool,
    prepare: impl FnOnce() -> Result<(), CliError>,
) -> Result<(), CliError> {
    let addr = SocketAddr::new(args.bind, args.port);
    let listener = TcpListener::bind(addr)
        .map_err(|e| CliError::Input(format!("--port {}: cannot listen on {addr}: {e}", args.port)))?;
    let local = listener.local_addr().map_err(|e| CliError::Io(format!("listening on {addr}: {e}")))?;
    prepare()?;
    eprintln!(
        "{}: listening for PX4 on {local} (MAVLink 2, lockstep at {} Hz; PX4: PX4_SIM_HOSTNAME={} make px4_sitl none_iris)",
        scn.name,
        scn.rate,
        local.ip()
    );
    let mut stats = LinkStats::default();
    let dds = match args.ros2 {
        Some(domain) => Some(crate::serve::Dds::new(domain)?),
        None => None,
    };
    let outputs = Outputs { plots: false, view: false, mcap: false };
    let label = format!("px4 (rotors) + {} (joints)", scn.controller_kind.as_str());
    let result = run::run_into_with(
        scn,
        out,
        quiet,
        outputs,
        |rec, progress| serve(scn, args, &listener, dds.as_ref(), rec, progress, &mut stats),
        |s| s.controller = label,
    );
    if !stats.end.is_empty() {
        if let Err(e) = write_stats(out, &stats) {
            eprintln!("warning: writing {} failed: {e}", out.join("px4.json").display());
        }
        if !quiet {
            let dropped = stats.bytes_dropped;
            eprintln!(
                "{}: link: {} actuator messages applied ({} disarmed), {} ignored, {} undecodable, {dropped} bytes dropped; {} -> {}",
                scn.name,
                stats.actuator_applied,
                stats.actuator_disarmed,
                stats.ignored,
                stats.undecodable,
                stats.end,
                out.join("px4.json").display()
            );
        }
    }
    result
}

fn write_stats(out: &Path, stats: &LinkStats) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(stats).map_err(std::io::Error::other)?;
    text.push('\n');
    aeroarm_io::write_atomic(&out.join("px4.json"), text.as_bytes())
}

/// The lockstep session: accept one peer, then sensors out / one actuator message in, until the
/// scenario's duration or the peer's end.
#[allow(clippy::too_many_arguments)]
fn serve(
    scn: &ScenarioMr,
    args: &Px4Args,
    listener: &TcpListener,
    dds: Option<&crate::serve::Dds>,
    rec: &mut dyn Recorder<RowMr>,
    progress: &mut dyn FnMut(f64),
    stats: &mut LinkStats,
) -> Result<RunReportMr, RunError> {
    let mut ls = Lockstep::new(scn, args.config.clone());
    let mut ros = dds.map(|dds| Ros2Side::new(dds, scn, args.ros2.unwrap_or(0)));
    if let Some(r) = &ros {
        ls = ls.steered(r.points.clone());
    }
    let mut rows = dds.map(|dds| crate::serve::DdsRows {
        dds,
        encoder: aeroarm_io::ros2::Encoder::<RowMr>::new(crate::run::RunScenario::mcap_layout(scn)),
    });
    let mut both;
    let rec: &mut dyn Recorder<RowMr> = match &mut rows {
        Some(rows) => {
            both = crate::serve::Both(rec, rows);
            &mut both
        }
        None => rec,
    };
    let end = |ls: &mut Lockstep, stats: &mut LinkStats, rec: &mut dyn Recorder<RowMr>, why: String| {
        stats.end = why.clone();
        ls.stop(why, rec)
    };
    let stream = match accept(listener, args.connect_timeout)? {
        Some(s) => s,
        None => {
            let why = format!("no PX4 connected within {} s (--connect-timeout)", args.connect_timeout);
            end(&mut ls, stats, rec, why)?;
            return Ok(ls.report());
        }
    };
    stats.peer = stream.peer_addr().ok().map(|a| a.to_string());
    let _ = stream.set_nodelay(true);
    let timeout = Duration::from_secs_f64(args.timeout);
    let setup = stream
        .set_read_timeout(Some(POLL))
        .and_then(|_| stream.set_write_timeout(Some(timeout)))
        .and_then(|_| stream.try_clone());
    let mut writer = match setup {
        Ok(w) => w,
        Err(e) => {
            end(&mut ls, stats, rec, format!("the connection to PX4 failed: {e}"))?;
            return Ok(ls.report());
        }
    };
    let mut reader = mavlink::MavlinkReader::new(Counting { inner: stream, bytes: 0 });
    let mut framed = 0u64;
    let mut sender = Sender { seq: 0, buf: Vec::with_capacity(512) };
    let duration = scn.duration.max(1e-12);
    let finish_stats = |stats: &mut LinkStats, ls: &Lockstep, reader_bytes: u64, framed: u64| {
        stats.actuator_applied = ls.tally.applied;
        stats.actuator_disarmed = ls.tally.disarmed;
        stats.actuator_non_finite = ls.tally.non_finite;
        stats.released_t = ls.tally.released_t;
        stats.bytes_received = reader_bytes;
        stats.bytes_dropped = reader_bytes.saturating_sub(framed);
    };
    loop {
        if ls.done() {
            // the vehicle stopped the run (crashed, limit, a joint's stroke): the session is over,
            // PX4's further messages are not applied
            let stop = ls.report().stop.map(|s| format!("{} at t = {} s: {}", s.kind.as_str(), s.t, s.reason));
            stats.end = format!("the run stopped ({})", stop.unwrap_or_default());
            framed += drain(&mut reader, stats);
            break;
        }
        if ls.at_end() {
            ls.finish(rec)?;
            stats.end = format!("the scenario's duration ({} s) was reached", scn.duration);
            framed += drain(&mut reader, stats);
            break;
        }
        let readings = ls.readings();
        if let Err(e) = sender.send_readings(&mut writer, &readings, stats) {
            let why = if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) {
                format!("PX4 stopped reading: a write blocked for {} s (--timeout)", args.timeout)
            } else {
                format!("the connection to PX4 failed while sending: {e}")
            };
            end(&mut ls, stats, rec, why)?;
            break;
        }
        // wait for one actuator message
        let deadline = Instant::now() + timeout;
        let why = loop {
            match reader.read_any_raw_message::<MavMessage>() {
                Ok(raw) => {
                    framed += frame_len(&raw) as u64;
                    let msg = match MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
                        Ok(m) => m,
                        Err(_) => {
                            stats.undecodable += 1;
                            continue;
                        }
                    };
                    *stats.received.entry(msg.message_name().to_string()).or_default() += 1;
                    match msg {
                        MavMessage::HIL_ACTUATOR_CONTROLS(d) => {
                            let armed = d.mode.contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
                            ls.actuate(&d.controls, armed, rec)?;
                            if let Some(r) = &mut ros {
                                r.exchange(&mut ls);
                            }
                            break None;
                        }
                        _ => stats.ignored += 1,
                    }
                }
                Err(mavlink::error::MessageReadError::Io(e)) => match e.kind() {
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted => {
                        if interrupt::interrupted() {
                            finish_stats(stats, &ls, reader.get_ref().bytes, framed);
                            stats.end = "interrupted (SIGINT)".into();
                            return Err(RunError::Record(std::io::Error::new(ErrorKind::Interrupted, "interrupted")));
                        }
                        if Instant::now() >= deadline {
                            break Some(format!(
                                "no HIL_ACTUATOR_CONTROLS from PX4 for {} s (--timeout)",
                                args.timeout
                            ));
                        }
                    }
                    ErrorKind::UnexpectedEof => break Some("PX4 closed the connection".to_string()),
                    _ => break Some(format!("the connection to PX4 failed: {e}")),
                },
                Err(mavlink::error::MessageReadError::Parse(_)) => stats.undecodable += 1,
            }
        };
        if let Some(why) = why {
            end(&mut ls, stats, rec, why)?;
            break;
        }
        progress(ls.t() / duration);
    }
    finish_stats(stats, &ls, reader.get_ref().bytes, framed);
    stats.ros2 = ros.map(|r| r.part);
    Ok(ls.report())
}

/// The ROS 2 side of `aeroarm px4 --ros2`: after each actuator message (control sample k
/// applied), the arm's commands and the set points that came, effective from sample k + 1, then
/// the measurement of sample k and `/clock` at t_{k+1} (docs/px4.md, "The arm over ROS 2").
struct Ros2Side<'a> {
    dds: &'a crate::serve::Dds,
    points: aeroarm_sim::set_point::SetPoints,
    joints: Vec<String>,
    efforts: Vec<String>,
    part: aeroarm_io::ros2::dds::ServePart,
    buf: Vec<u8>,
}

impl<'a> Ros2Side<'a> {
    fn new(dds: &'a crate::serve::Dds, scn: &ScenarioMr, domain: u16) -> Self {
        use aeroarm_io::ros2::Ros2Family;
        let joints = RowMr::joint_names(&crate::run::RunScenario::mcap_layout(scn));
        let efforts = (1..=joints.len()).map(|j| format!("tau_{j}")).collect();
        let part = aeroarm_io::ros2::dds::ServePart { mode: "px4".into(), domain, ..Default::default() };
        Self { dds, points: Default::default(), joints, efforts, part, buf: Vec::with_capacity(64) }
    }

    fn exchange(&mut self, ls: &mut Lockstep) {
        let next = ls.sample_index();
        let at = crate::serve::SampleClock { k: next.saturating_sub(1), rate: ls.rate() };
        let late_before = aeroarm_io::ros2::Stamp::from_seconds(next.saturating_sub(2) as f64 / ls.rate()).nanos();
        let (dds, part) = (self.dds, &mut self.part);
        crate::serve::take_set_points(dds, part, &self.points, &self.joints, true, at, late_before);
        crate::serve::take_arm_commands(dds, part, &self.efforts, at, |j, e| ls.command_joint(j, e));
        // the measurement the joint law read at sample k (as `aeroarm serve` publishes it), then
        // the time of sample k + 1
        use aeroarm_core::family::{Family, Multirotor};
        let stamp = aeroarm_io::ros2::Stamp::from_seconds(at.k as f64 / ls.rate());
        let m = ls.measured();
        let x = Multirotor::measured_state(m);
        let names = Multirotor::STATE_NAMES.iter().copied().chain(std::iter::once("f_c"));
        let values = (0..Multirotor::STATE_NAMES.len()).map(|i| x[i]).chain(std::iter::once(m.contact_force));
        let (names, values): (Vec<&str>, Vec<f64>) = (names.collect(), values.collect());
        let _ = dds.publish_measurement(&mut self.buf, stamp, names.into_iter(), values.into_iter());
        let _ = dds.publish_clock(&mut self.buf, aeroarm_io::ros2::Stamp::from_seconds(next as f64 / ls.rate()));
    }
}

/// After the run's end, read what the peer had already sent (bounded: 1 s, 1e6 frames), so that
/// its frames count as frames and not as dropped bytes; they are tallied as `after_end`.
/// Returns their bytes on the wire.
fn drain<R: Read>(reader: &mut mavlink::MavlinkReader<R>, stats: &mut LinkStats) -> u64 {
    let deadline = Instant::now() + Duration::from_secs(1);
    let mut framed = 0;
    for _ in 0..1_000_000 {
        if Instant::now() >= deadline {
            break;
        }
        match reader.read_any_raw_message::<MavMessage>() {
            Ok(raw) => {
                framed += frame_len(&raw) as u64;
                stats.after_end += 1;
            }
            Err(_) => break,
        }
    }
    framed
}

/// The length of a frame on the wire \[bytes\]: magic, header, payload, checksum, signature.
fn frame_len(raw: &mavlink::MAVLinkMessageRaw) -> usize {
    match raw {
        mavlink::MAVLinkMessageRaw::V1(m) => 8 + m.payload().len(),
        mavlink::MAVLinkMessageRaw::V2(m) => {
            let signed = m.incompatibility_flags() & 0x01 != 0;
            12 + m.payload().len() + if signed { 13 } else { 0 }
        }
    }
}

/// Accept one connection within `timeout_s` \[s\] (SIGINT ends the wait as an interruption).
fn accept(listener: &TcpListener, timeout_s: f64) -> Result<Option<TcpStream>, RunError> {
    listener.set_nonblocking(true)?;
    let deadline = Instant::now() + Duration::from_secs_f64(timeout_s);
    loop {
        match listener.accept() {
            Ok((s, _)) => {
                s.set_nonblocking(false)?;
                return Ok(Some(s));
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => {
                if interrupt::interrupted() {
                    return Err(RunError::Record(std::io::Error::new(ErrorKind::Interrupted, "interrupted")));
                }
                if Instant::now() >= deadline {
                    return Ok(None);
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(e) => return Err(RunError::Record(e)),
        }
    }
}

/// The simulator's MAVLink identity: system 1 (PX4's), component 51 (MAV_COMP_ID_SIMULATOR...
/// PX4 ignores it).
const HEADER_SYSTEM: u32 = 1;
const HEADER_COMPONENT: u8 = 51;

struct Sender {
    seq: u8,
    buf: Vec<u8>,
}

impl Sender {
    fn push(&mut self, msg: &MavMessage, stats: &mut LinkStats) -> std::io::Result<()> {
        let header = MavHeader { system_id: HEADER_SYSTEM, component_id: HEADER_COMPONENT, sequence: self.seq };
        self.seq = self.seq.wrapping_add(1);
        mavlink::write_versioned_msg(&mut self.buf, MavlinkVersion::V2, header, msg)
            .map_err(|e| std::io::Error::other(format!("{e:?}")))?;
        *stats.sent.entry(msg.message_name().to_string()).or_default() += 1;
        Ok(())
    }

    /// HIL_SENSOR, and HIL_GPS / HIL_STATE_QUATERNION when due, in one write.
    fn send_readings(&mut self, w: &mut impl Write, r: &Readings, stats: &mut LinkStats) -> std::io::Result<()> {
        self.buf.clear();
        for m in messages(r) {
            self.push(&m, stats)?;
        }
        w.write_all(&self.buf)?;
        w.flush()
    }
}

/// The messages of one sample's readings (docs/px4.md, "What it sends"), f64 rounded to the
/// wire's f32 and integers.
fn messages(r: &Readings) -> Vec<MavMessage> {
    let mut out = Vec::with_capacity(3);
    let mut fields = HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_XACC
        | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_YACC
        | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_ZACC
        | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_XGYRO
        | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_YGYRO
        | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_ZGYRO;
    let mut s = HIL_SENSOR_DATA {
        time_usec: r.time_usec,
        xacc: r.imu.accel[0] as f32,
        yacc: r.imu.accel[1] as f32,
        zacc: r.imu.accel[2] as f32,
        xgyro: r.imu.gyro[0] as f32,
        ygyro: r.imu.gyro[1] as f32,
        zgyro: r.imu.gyro[2] as f32,
        ..HIL_SENSOR_DATA::default()
    };
    if let Some(m) = r.mag {
        s.xmag = m[0] as f32;
        s.ymag = m[1] as f32;
        s.zmag = m[2] as f32;
        fields |= HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_XMAG
            | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_YMAG
            | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_ZMAG;
    }
    if let Some(b) = r.baro {
        // hPa (mbar) on the wire
        s.abs_pressure = (b.pressure / 100.0) as f32;
        s.pressure_alt = b.pressure_alt as f32;
        s.temperature = b.temperature as f32;
        fields |= HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_ABS_PRESSURE
            | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_PRESSURE_ALT
            | HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_TEMPERATURE;
    }
    s.fields_updated = fields;
    out.push(MavMessage::HIL_SENSOR(s));
    if let Some(g) = r.gps {
        let v = g.vel_ned;
        let ground = v[0].hypot(v[1]);
        let cog = if ground > 0.05 { v[1].atan2(v[0]).to_degrees().rem_euclid(360.0) } else { 0.0 };
        out.push(MavMessage::HIL_GPS(HIL_GPS_DATA {
            time_usec: r.time_usec,
            lat: (g.lat * 1e7).round() as i32,
            lon: (g.lon * 1e7).round() as i32,
            alt: (g.alt * 1000.0).round() as i32,
            // HDOP / VDOP x 100 (1.0: a good fix)
            eph: 100,
            epv: 100,
            vel: (ground * 100.0).round().clamp(0.0, 65534.0) as u16,
            vn: cm_s(v[0]),
            ve: cm_s(v[1]),
            vd: cm_s(v[2]),
            cog: (cog * 100.0).round().clamp(0.0, 35999.0) as u16,
            fix_type: 3,
            satellites_visible: 10,
        }));
    }
    if let Some(t) = r.state {
        let q = t.quaternion;
        let ground = t.vel_ned.norm();
        out.push(MavMessage::HIL_STATE_QUATERNION(HIL_STATE_QUATERNION_DATA {
            time_usec: r.time_usec,
            attitude_quaternion: [q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32],
            rollspeed: t.body_rates[0] as f32,
            pitchspeed: t.body_rates[1] as f32,
            yawspeed: t.body_rates[2] as f32,
            lat: (t.lat_lon_alt[0] * 1e7).round() as i32,
            lon: (t.lat_lon_alt[1] * 1e7).round() as i32,
            alt: (t.lat_lon_alt[2] * 1000.0).round() as i32,
            vx: cm_s(t.vel_ned[0]),
            vy: cm_s(t.vel_ned[1]),
            vz: cm_s(t.vel_ned[2]),
            ind_airspeed: (ground * 100.0).round().clamp(0.0, 65534.0) as u16,
            true_airspeed: (ground * 100.0).round().clamp(0.0, 65534.0) as u16,
            // mG
            xacc: mg(t.accel[0]),
            yacc: mg(t.accel[1]),
            zacc: mg(t.accel[2]),
        }));
    }
    out
}

/// m/s to the wire's cm/s (saturated).
fn cm_s(v: f64) -> i16 {
    (v * 100.0).round().clamp(-32767.0, 32767.0) as i16
}

/// m/s^2 to the wire's milli-g (g = 9.80665, saturated).
fn mg(a: f64) -> i16 {
    (a / 9.80665 * 1000.0).round().clamp(-32767.0, 32767.0) as i16
}

/// `aeroarm px4`'s flags (docs/px4.md).
#[derive(clap::Args)]
pub(crate) struct Px4Cli {
    /// Scenario file of the multirotor family (TOML, docs/multirotor.md); its controller's joint
    /// law drives the arm, PX4 drives the rotors; `controller.rate` is the lockstep rate.
    scenario: PathBuf,
    /// Output directory (created if missing): trajectory.csv, summary.json, px4.json.
    #[arg(long, short)]
    out: PathBuf,
    /// TCP port to listen on (PX4's simulator_mavlink connects to 4560; 0: any free port).
    #[arg(long, default_value_t = 4560)]
    port: u16,
    /// Address to listen on (loopback by default; 0.0.0.0 for PX4 in another container or host).
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// Seconds without an actuator message (or with a blocked write) before the run ends as
    /// `disconnected`.
    #[arg(long, default_value_t = 10.0)]
    timeout: f64,
    /// Seconds to wait for PX4 to connect.
    #[arg(long, default_value_t = 120.0)]
    connect_timeout: f64,
    /// Sensors read the true values (no noise, no bias).
    #[arg(long)]
    no_noise: bool,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The thrust curve's f, PX4's THR_MDL_FAC: relative thrust (1 - f) u + f u^2.
    #[arg(long, default_value_t = 1.0)]
    thrust_model_factor: f64,
    /// PX4 output index (from 0) of each rotor in `[[rotors]]` order, e.g. 0,1,2,3,4,5 (default).
    #[arg(long, value_delimiter = ',')]
    motor_map: Option<Vec<usize>>,
    /// Magnetometer rate in Hz.
    #[arg(long, default_value_t = 100.0)]
    mag_rate: f64,
    /// Barometer rate in Hz.
    #[arg(long, default_value_t = 50.0)]
    baro_rate: f64,
    /// HIL_GPS rate in Hz.
    #[arg(long, default_value_t = 10.0)]
    gps_rate: f64,
    /// HIL_STATE_QUATERNION (ground truth) rate in Hz.
    #[arg(long, default_value_t = 50.0)]
    state_rate: f64,
    /// Release the base at once (by default it is held at its initial pose until the rotors'
    /// collective thrust first reaches the vehicle's weight: aeroarm has no ground contact).
    #[arg(long)]
    no_ground_hold: bool,
    /// Also a ROS 2 participant over DDS: the rows' topics, `/aeroarm/measurement` and `/clock`
    /// published as `aeroarm serve` publishes them, the arm's joint efforts taken from
    /// `/aeroarm/command` (an effort NaN hands the joint back to the joint law) and the reference
    /// set points from `/aeroarm/set_point/*` (docs/px4.md).
    #[arg(long)]
    ros2: bool,
    /// DDS domain id with --ros2 (ROS_DOMAIN_ID).
    #[arg(long, default_value_t = 0, requires = "ros2")]
    domain: u16,
    /// No summary on stderr (the listening line is always printed).
    #[arg(long, short)]
    quiet: bool,
    /// Write into DIR even if it holds files that are not an earlier aeroarm result.
    #[arg(long)]
    force: bool,
}

/// `aeroarm px4 SCENARIO --out DIR ...`.
pub(crate) fn cmd_px4(a: Px4Cli) -> Result<(), CliError> {
    let scn = match crate::kind::load_any(&a.scenario)? {
        crate::kind::AnyScenario::Multirotor(s) => s,
        _ => {
            return Err(CliError::Input(format!(
                "{}: `aeroarm px4` needs a multirotor scenario ([plant] model = \"multirotor\", docs/multirotor.md)",
                a.scenario.display()
            )))
        }
    };
    for w in &scn.warnings {
        eprintln!("warning: {}: {w}", a.scenario.display());
    }
    let rates = Rates { mag: a.mag_rate, baro: a.baro_rate, gps: a.gps_rate, state: a.state_rate };
    let config = config(&scn, !a.no_noise, a.seed, a.thrust_model_factor, a.motor_map, rates, !a.no_ground_hold)?;
    let args = Px4Args {
        bind: a.bind,
        port: a.port,
        timeout: check_timeout("--timeout", a.timeout)?,
        connect_timeout: check_timeout("--connect-timeout", a.connect_timeout)?,
        config,
        ros2: a.ros2.then_some(a.domain),
    };
    let (out, force) = (a.out, a.force);
    run_px4(&scn, &args, &out, a.quiet, || crate::prepare(&out, crate::output::Kind::Run, force))
}

/// Check the flags against the scenario and build the run's configuration.
#[allow(clippy::too_many_arguments)]
pub(crate) fn config(
    scn: &ScenarioMr,
    noise: bool,
    seed: u64,
    thrust_model_factor: f64,
    motor_map: Option<Vec<usize>>,
    rates: Rates,
    ground_hold: bool,
) -> Result<Px4Config, CliError> {
    let n = scn.params.rotor_count;
    let mut c = Px4Config::new(n);
    if !(0.0..=1.0).contains(&thrust_model_factor) {
        return Err(CliError::Input(format!(
            "--thrust-model-factor {thrust_model_factor}: must be in [0, 1] (PX4's THR_MDL_FAC)"
        )));
    }
    c.motor = MotorModel { factor: thrust_model_factor };
    if let Some(map) = motor_map {
        if map.len() != n {
            return Err(CliError::Input(format!(
                "--motor-map: {} outputs for {n} rotors (one PX4 output index per [[rotors]] entry, in order)",
                map.len()
            )));
        }
        for (i, &o) in map.iter().enumerate() {
            if o >= 16 {
                return Err(CliError::Input(format!(
                    "--motor-map: rotor {}: output {o} (allowed: 0 to 15, HIL_ACTUATOR_CONTROLS' 16 controls)",
                    i + 1
                )));
            }
            if map[..i].contains(&o) {
                return Err(CliError::Input(format!("--motor-map: output {o} is given to two rotors")));
            }
        }
        c.motor_map = map;
    }
    for (name, f) in [
        ("--mag-rate", rates.mag),
        ("--baro-rate", rates.baro),
        ("--gps-rate", rates.gps),
        ("--state-rate", rates.state),
    ] {
        if !(f.is_finite() && f > 0.0) {
            return Err(CliError::Input(format!("{name} {f}: must be a rate > 0 Hz")));
        }
    }
    c.rates = rates;
    c.noise.noise = noise;
    c.noise.seed = seed;
    c.ground_hold = ground_hold;
    Ok(c)
}

/// A timeout flag's value \[s\]: finite and > 0.
pub(crate) fn check_timeout(name: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 && v < 1e9 {
        Ok(v)
    } else {
        Err(CliError::Input(format!("{name} {v}: must be a number of seconds > 0")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aeroarm_core::nalgebra::Vector3;
    use aeroarm_sim::px4::sensors::{BaroReading, GpsReading, ImuReading};

    /// Encoded by the crate and read back by it: the fields, the flags, f32 rounding.
    #[test]
    fn messages_round_trip_through_the_wire() {
        let r = Readings {
            t: 0.5,
            time_usec: 501_000,
            imu: ImuReading { accel: Vector3::new(0.1, -0.2, -9.81), gyro: Vector3::new(0.01, 0.02, -0.03) },
            mag: Some(Vector3::new(0.2, 0.0, 0.43)),
            baro: Some(BaroReading { pressure: 95_000.0, pressure_alt: 540.0, temperature: 11.0 }),
            gps: Some(GpsReading { lat: 47.4, lon: 8.5, alt: 489.0, vel_ned: Vector3::new(1.0, 1.0, -0.5) }),
            state: None,
        };
        let mut stats = LinkStats::default();
        let mut sender = Sender { seq: 0, buf: Vec::new() };
        let mut wire = Vec::new();
        sender.send_readings(&mut wire, &r, &mut stats).unwrap();
        let mut reader = mavlink::MavlinkReader::new(&wire[..]);
        let (_, a) = reader.read_message::<MavMessage>(MavlinkVersion::V2).unwrap();
        let (_, b) = reader.read_message::<MavMessage>(MavlinkVersion::V2).unwrap();
        let MavMessage::HIL_SENSOR(s) = a else { panic!("{a:?}") };
        assert_eq!(s.time_usec, 501_000);
        assert_eq!(s.zacc, -9.81f32);
        assert_eq!(s.abs_pressure, 950.0);
        assert!(s.fields_updated.contains(HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_XMAG));
        assert!(!s.fields_updated.contains(HilSensorUpdatedFlags::HIL_SENSOR_UPDATED_DIFF_PRESSURE));
        let MavMessage::HIL_GPS(g) = b else { panic!("{b:?}") };
        assert_eq!((g.lat, g.lon, g.alt), (474_000_000, 85_000_000, 489_000));
        assert_eq!((g.vn, g.ve, g.vd, g.vel, g.cog), (100, 100, -50, 141, 4500));
        assert_eq!(stats.sent["HIL_SENSOR"], 1);
    }
}
