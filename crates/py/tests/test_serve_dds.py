"""`aeroarm serve` against a real DDS: Cyclone DDS's Python binding (the DDS behind
`rmw_cyclonedds_cpp`), with the ROS 2 topic names (`rt/...`) and type names
(`pkg::msg::dds_::Type_`) and the standard message layouts declared here with `cyclonedds.idl`
from the ROS 2 `.msg` definitions (docs/ros2.md, "serve").

The node in these tests is what a ROS 2 controller node is on the wire: it reads
`/aeroarm/measurement`, computes a command and writes `/aeroarm/command` stamped with the
measurement's stamp. Closing the loop in lockstep with the paper's law (through
`aeroarm.Law`, the scenario's own law as a function of the measurement) gives `aeroarm run`'s
trajectory.csv bit for bit; a node that stops answering, or never answers, ends the run with
status "timeout" and the rows so far under their partial name; malformed and wrong-type commands
are counted and dropped.

Discovery is unicast on loopback (no multicast in a sandbox): Cyclone with `CYCLONEDDS_URI`
(`<Peers>` 127.0.0.1, multicast off), RustDDS announcing itself to the loopback ports of the
first participant indices (its `same_host_loopback`). Each test takes its own domain id, every
wait is bounded, and each serve process is killed if it outlives its test."""


import json
import os
import random
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from conftest import read_trajectory, run_cli, same

os.environ.setdefault(
    "CYCLONEDDS_URI",
    "<CycloneDDS><Domain id='any'><General><Interfaces><NetworkInterface address='127.0.0.1'/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><Peers><Peer address='127.0.0.1'/></Peers>"
    "</Discovery></Domain></CycloneDDS>",
)

cyclonedds = pytest.importorskip("cyclonedds")

import aeroarm  # noqa: E402
from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.annotations import final  # noqa: E402
from cyclonedds.idl.types import array, float64, int32, sequence, uint32  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402


# --- the ROS 2 message types, as rosidl generates them for DDS (XCDR1, final) -------------------


@final
@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@final
@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@final
@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


@final
@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time


@final
@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@final
@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@final
@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@final
@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@final
@dataclass
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose
    covariance: array[float64, 36]


@final
@dataclass
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@final
@dataclass
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist
    covariance: array[float64, 36]


@final
@dataclass
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


@final
@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@final
@dataclass
class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
    force: Vector3
    torque: Vector3


@final
@dataclass
class WrenchStamped(IdlStruct, typename="geometry_msgs::msg::dds_::WrenchStamped_"):
    header: Header
    wrench: Wrench


@final
@dataclass
class Wrong(IdlStruct, typename="std_msgs::msg::dds_::Float64_"):
    data: float64


# ROS 2's default profile (reliable, volatile, keep last 10), in XCDR1 as rmw_cyclonedds_cpp
QOS = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(10),
    Policy.DataRepresentation(use_cdrv0_representation=True),
)

PLANAR_STATE = ["x", "y", "theta", "d_m", "d_e", "x_dot", "y_dot", "theta_dot", "d_m_dot", "d_e_dot"]
PLANAR_INPUTS = ["T", "F", "f_m", "f_e"]
PLANAR_RECORD = ["theta_c", "v_c_x", "v_c_y"]
SPATIAL_INPUTS = ["T", "F_x", "F_y", "tau_z", "f_m", "f_l", "f_e"]
SPATIAL_RECORD = ["roll_c", "pitch_c", "yaw_c", "v_c_x", "v_c_y", "v_c_z"]


def _domain() -> int:
    return random.randint(1, 200)


def _nanos(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Node:
    """The external controller: a DDS participant with the ROS 2 names. `law(k, t, measured, f_c)`
    gives `(u, record)`; `answer_until` samples are answered, later ones are not (the node
    "dies": it leaves the domain). `extra(writer_bundle, k)` may send junk before the answer."""

    def __init__(self, domain, rate, law, answer_until=None, extra=None, wrong_type=False, names=None):
        self.dp = DomainParticipant(domain)
        self.names = names or PLANAR_INPUTS + PLANAR_RECORD
        self.rate, self.law, self.answer_until, self.extra = rate, law, answer_until, extra
        self.measurement = DataReader(self.dp, Topic(self.dp, "rt/aeroarm/measurement", JointState, qos=QOS), qos=QOS)
        self.command = DataWriter(self.dp, Topic(self.dp, "rt/aeroarm/command", JointState, qos=QOS), qos=QOS)
        self.clock = DataReader(self.dp, Topic(self.dp, "rt/clock", Clock, qos=QOS), qos=QOS)
        self.odom = DataReader(self.dp, Topic(self.dp, "rt/odom", Odometry, qos=QOS), qos=QOS)
        self.set_pose = DataWriter(self.dp, Topic(self.dp, "rt/aeroarm/set_point/pose", PoseStamped, qos=QOS), qos=QOS)
        self.set_joints = DataWriter(self.dp, Topic(self.dp, "rt/aeroarm/set_point/joints", JointState, qos=QOS), qos=QOS)
        self.set_wrench = DataWriter(
            self.dp, Topic(self.dp, "rt/aeroarm/set_point/wrench", WrenchStamped, qos=QOS), qos=QOS
        )
        self.wrong = None
        if wrong_type:
            # a publisher of another type on the command's topic name: DDS keeps it apart
            self.wrong_dp = DomainParticipant(domain)
            self.wrong = DataWriter(self.wrong_dp, Topic(self.wrong_dp, "rt/aeroarm/command", Wrong, qos=QOS), qos=QOS)
        self.samples = 0
        self.odom_seen: list = []
        self.clock_seen: list = []
        self.thread = threading.Thread(target=self._loop, daemon=True)
        self.stop = threading.Event()

    def send(self, stamp: Time, names, values):
        self.command.write(
            JointState(header=Header(stamp=stamp, frame_id=""), name=names, position=values, velocity=[], effort=[])
        )

    def _loop(self):
        idle_since = time.monotonic()
        while not self.stop.is_set() and time.monotonic() - idle_since < 60.0:
            # (a participant that leaves the domain ends its instances: InvalidSample, skipped)
            self.clock_seen += [_nanos(c.clock) for c in self.clock.take(N=100) if isinstance(c, Clock)]
            self.odom_seen += [o for o in self.odom.take(N=100) if isinstance(o, Odometry)]
            msgs = [m for m in self.measurement.take(N=10) if isinstance(m, JointState)]
            if not msgs:
                time.sleep(0.0001)
                continue
            idle_since = time.monotonic()
            for m in msgs:
                k = round(_nanos(m.header.stamp) * self.rate / 1e9)
                t = k / self.rate  # the sample time as the runner has it: k / rate
                if self.answer_until is not None and self.samples >= self.answer_until:
                    self.samples += 1
                    continue
                values = list(m.position)
                u, record = self.law(k, t, values[:-1], values[-1])
                if self.extra is not None:
                    self.extra(self, m.header.stamp, k)
                self.send(m.header.stamp, self.names, list(u) + list(record))
                self.samples += 1

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        self.thread.join(timeout=10)


def serve(cli: Path, scn: Path, out: Path, domain: int, *args: str, timeout: float = 120.0):
    """Start `aeroarm serve` (returns the process; the caller waits with a bound)."""
    cmd = [str(cli), "serve", str(scn), "--out", str(out), "--domain", str(domain), "--no-plots", "--no-view", "-q"]
    return subprocess.Popen([*cmd, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(p: subprocess.Popen, limit: float = 180.0):
    try:
        out, err = p.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        raise AssertionError(f"aeroarm serve did not end within {limit} s: {err}")
    return p.returncode, err


def short_scenario(repo: Path, tmp: Path, name: str, duration: float, extra: str = "") -> Path:
    text = (repo / "scenarios" / name).read_text()
    text = text.replace("duration = 60.0", f"duration = {duration}").replace("duration = 30.0", f"duration = {duration}")
    path = tmp / f"short_{name}"
    path.write_text(text + extra)
    return path


def contact_scenario(repo: Path, tmp: Path, duration: float) -> Path:
    """docking.toml started near the wall (x = 0.85 m), the arm extending into it within 1 s:
    contact from t = 0.4 s (the wall's force law, the law's arm loop against it, the flap
    saturating for a moment) within a short run."""
    path = short_scenario(repo, tmp, "docking.toml", duration)
    text = path.read_text()
    for a, b in [
        ("q = [0.0, 1.0, 0.0, 0.0, 0.05]", "q = [0.85, 1.0, 0.0, 0.0, 0.05]"),
        ("x = [[2.0, 0.0], [17.0, 0.75]]", "x = 0.85"),
        ("d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]]", "d_e = [[0.0, 0.05], [1.0, 0.15]]"),
    ]:
        assert a in text, a
        text = text.replace(a, b)
    path.write_text(text)
    return path


def paper_law(scn: aeroarm.Scenario):
    """The scenario's own law (`aeroarm.Law`), made in the node's thread on its first call."""
    law = []

    def f(k, t, measured, f_c):
        if not law:
            law.append(aeroarm.Law(scn))
        return law[0].update(t, measured, f_c)

    return f


def same_trajectory(run: Path, served: Path) -> dict:
    """`served`'s trajectory.csv is `run`'s: the same columns, every value to the last bit; `run`'s."""
    want = read_trajectory(run / "trajectory.csv")
    got = read_trajectory(served / "trajectory.csv")
    assert list(got) == list(want)
    for name in want:
        assert same(got[name], want[name]), f"column {name} differs"
    return want


def test_the_paper_law_over_dds_in_lockstep_is_aeroarm_run_bit_for_bit(cli, repo, tmp_path):
    scn_path = contact_scenario(repo, tmp_path, 2.0)
    scn = aeroarm.Scenario.load(scn_path)
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")
    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "served", domain, "--wait-peer", "30", "--timeout", "10")
    with Node(domain, scn.rate, paper_law(scn)) as node:
        code, err = finish(p)
    assert code == 0, err
    want = same_trajectory(tmp_path / "run", tmp_path / "served")
    # the run pushed on the wall and clamped an input: contact and saturation were exercised
    assert want["f_c"].max() > 4.0 and np.any(want["F_cmd"] != want["F"])
    summary = json.loads((tmp_path / "served" / "summary.json").read_text())
    assert summary["status"] == "ok"
    s = summary["serve"]
    assert s["mode"] == "lockstep" and s["commands"] == summary["control_samples"] == node.samples
    assert s["malformed"] == 0 and s["late_commands"] == 0
    # /clock came every sample, in order; /odom with the CSV's pose
    assert node.clock_seen == sorted(node.clock_seen) and len(node.clock_seen) >= 0.9 * summary["control_samples"]
    assert len(node.odom_seen) > 0
    o = node.odom_seen[-1]
    assert o.header.frame_id == "world" and o.child_frame_id == "base_link"
    t = _nanos(o.header.stamp) / 1e9
    i = int(np.argmin(np.abs(want["t"] - t)))
    assert o.pose.pose.position.x == want["x"][i] and o.pose.pose.position.z == want["y"][i]


def test_a_3d_run_over_dds_is_aeroarm_run_bit_for_bit(cli, repo, tmp_path):
    """The same external controller and node for the 3-D family: 19 measured entries and f_c,
    7 inputs and 6 record values."""
    text = (repo / "scenarios" / "3d" / "docking_3d.toml").read_text().replace("duration = 60.0", "duration = 1.0")
    scn_path = tmp_path / "docking_3d_short.toml"
    scn_path.write_text(text)
    scn = aeroarm.Scenario.load(scn_path)
    assert scn.is_3d
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")
    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "served", domain, "--timeout", "10")
    with Node(domain, scn.rate, paper_law(scn), names=SPATIAL_INPUTS + SPATIAL_RECORD) as node:
        code, err = finish(p)
    assert code == 0, err
    want = same_trajectory(tmp_path / "run", tmp_path / "served")
    assert node.samples == json.loads((tmp_path / "served" / "summary.json").read_text())["control_samples"]


MULTIROTOR_INPUTS = [f"T_{i}" for i in range(1, 9)] + [f"tau_{j}" for j in range(1, 9)]


def test_a_multirotor_run_over_dds_is_aeroarm_run_bit_for_bit(cli, repo, tmp_path):
    """The same external controller and node for the multirotor family: its 37 state entries
    and f_c measured, its 16 inputs (T_1..T_8, tau_1..tau_8) commanded; the node sends the
    scenario's open-loop efforts (the hexacopter tumbling with its arm moving) and the served
    trajectory.csv is aeroarm run's."""
    text = (repo / "scenarios" / "multirotor" / "tumbling_open_loop.toml").read_text()
    text = text.replace("duration = 2.0", "duration = 0.5").replace('urdf = "../../models/', f'urdf = "{repo}/models/')
    scn_path = tmp_path / "tumbling_short.toml"
    scn_path.write_text(text)
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")
    u = [0.0] * 16
    u[8:11] = [0.05, -0.04, 0.01]  # the file's joint efforts; its six rotors are off
    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "served", domain, "--timeout", "10")
    with Node(domain, 100.0, lambda k, t, measured, f_c: (u, []), names=MULTIROTOR_INPUTS) as node:
        code, err = finish(p)
    assert code == 0, err
    want = same_trajectory(tmp_path / "run", tmp_path / "served")
    assert np.ptp(want["q_flying_arm_3__j_base_link_link_1"]) > 0.01, "the arm moved"
    assert node.samples == json.loads((tmp_path / "served" / "summary.json").read_text())["control_samples"]


def test_a_node_that_stops_answering_ends_the_run_with_status_timeout(cli, repo, tmp_path):
    scn_path = short_scenario(repo, tmp_path, "docking.toml", 3.0)
    scn = aeroarm.Scenario.load(scn_path)
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")
    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "served", domain, "--timeout", "1.0", "--mcap")
    with Node(domain, scn.rate, paper_law(scn), answer_until=120):
        code, err = finish(p)
    assert code == 7, err
    assert "timeout at t = " in err and "trajectory.csv.partial" in err
    out = tmp_path / "served"
    assert not (out / "trajectory.csv").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "timeout"
    assert summary["stop"]["t"] == 120 / scn.rate
    assert "no command on /aeroarm/command for the sample at t = " in summary["stop"]["reason"]
    assert summary["serve"]["commands"] == 120
    # the rows so far are the run's rows up to the last period whose command came
    got = read_trajectory(out / "trajectory.csv.partial")
    want = read_trajectory(tmp_path / "run" / "trajectory.csv")
    n = len(got["t"])
    assert n > 0 and got["t"][-1] < 120 / scn.rate
    for name in want:
        assert same(got[name], want[name][:n]), f"column {name} differs"
    assert (out / "trajectory.mcap.partial").exists()


def test_no_answer_at_all_times_out_and_a_node_that_leaves_too(cli, repo, tmp_path):
    scn_path = short_scenario(repo, tmp_path, "docking.toml", 2.0)
    scn = aeroarm.Scenario.load(scn_path)
    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "never", domain, "--timeout", "0.5")
    node = Node(domain, scn.rate, paper_law(scn), answer_until=0)
    with node:
        code, err = finish(p)
    assert code == 7, err
    summary = json.loads((tmp_path / "never" / "summary.json").read_text())
    assert summary["status"] == "timeout" and summary["stop"]["t"] == 0.0 and summary["serve"]["commands"] == 0
    # a node whose participant goes away mid-run (deleted: it leaves the domain)
    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "left", domain, "--timeout", "1.0")
    node = Node(domain, scn.rate, paper_law(scn))
    with node:
        deadline = time.monotonic() + 60
        while node.samples < 50 and time.monotonic() < deadline:
            time.sleep(0.01)
        node.stop.set()
        node.thread.join(timeout=10)
        del node.command, node.measurement, node.clock, node.odom
        node.dp = None
        code, err = finish(p)
    assert code == 7, err
    summary = json.loads((tmp_path / "left" / "summary.json").read_text())
    assert summary["status"] == "timeout" and summary["serve"]["commands"] >= 50
    assert (tmp_path / "left" / "trajectory.csv.partial").exists()


def test_no_peer_is_a_clear_error(cli, repo, tmp_path):
    scn_path = short_scenario(repo, tmp_path, "docking.toml", 1.0)
    p = serve(cli, scn_path, tmp_path / "alone", _domain(), "--wait-peer", "1")
    code, err = finish(p, 60)
    assert code == 7 and "no peer subscribed to rt/aeroarm/measurement within --wait-peer 1 s" in err
    assert not (tmp_path / "alone" / "summary.json").exists()


def test_malformed_and_wrong_type_commands_are_counted_and_dropped(cli, repo, tmp_path):
    scn_path = short_scenario(repo, tmp_path, "docking.toml", 1.0)
    scn = aeroarm.Scenario.load(scn_path)
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")
    junk = [
        (PLANAR_INPUTS[:3], [1.0, 2.0, 3.0]),  # too few
        (PLANAR_INPUTS[:3] + ["bogus"], [1.0, 2.0, 3.0, 4.0]),  # unknown name
        (PLANAR_INPUTS, [1.0, float("nan"), 3.0, 4.0]),  # not finite
        (PLANAR_INPUTS, [1.0, 2.0]),  # names and values disagree
    ]

    def extra(node, stamp, k):
        if k % 10 == 0:
            names, values = junk[(k // 10) % len(junk)]
            node.send(stamp, names, values)
            node.send(Time(sec=stamp.sec + 100, nanosec=0), PLANAR_INPUTS, [0.0, 0.0, 0.0, 0.0])  # another sample's
            if node.wrong is not None:
                node.wrong.write(Wrong(data=1.0))

    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "served", domain, "--timeout", "10")
    with Node(domain, scn.rate, paper_law(scn), extra=extra, wrong_type=True):
        code, err = finish(p)
    assert code == 0, err
    summary = json.loads((tmp_path / "served" / "summary.json").read_text())
    s = summary["serve"]
    kicks = len(range(0, summary["control_samples"], 10))
    assert s["malformed"] == kicks, s
    assert s["late_commands"] == kicks, s
    assert s["first_malformed"].startswith("3 names and 3 values")
    # the junk changed nothing: the run is aeroarm run's
    want = read_trajectory(tmp_path / "run" / "trajectory.csv")
    got = read_trajectory(tmp_path / "served" / "trajectory.csv")
    for name in want:
        assert same(got[name], want[name]), f"column {name} differs"


def held_first_command(scn: aeroarm.Scenario):
    """The paper's law's command at the first sample, then held: a node as fast as a node can be
    (the transport's timing is what is measured). The paper's law itself, one period late as a
    real-time command is, tilts this hover past its limit within about a second at 250 Hz: its
    attitude damping k_P k_D is tuned for the 1 kHz loop without delay."""
    law = paper_law(scn)
    first = []

    def f(k, t, measured, f_c):
        if not first:
            first.append(law(k, t, measured, f_c))
        return first[0]

    return f


def realtime(cli, repo, tmp_path, rate: float, seconds: float = 4.0):
    """A real-time run of the hover at `rate` Hz (no `[limits]`: the timing, not the flight, is
    measured) with a node answering each measurement; summary.json."""
    scn_path = short_scenario(repo, tmp_path, "hover.toml", seconds)
    text = scn_path.read_text().replace("[controller]\n", f"[controller]\nrate = {rate}\n", 1)
    text = text.split("[limits]")[0]
    scn_path.write_text(text)
    scn = aeroarm.Scenario.load(scn_path)
    assert scn.rate == rate
    domain = _domain()
    out = tmp_path / f"rt{int(rate)}"
    p = serve(cli, scn_path, out, domain, "--realtime", "--timeout", "2")
    with Node(domain, scn.rate, held_first_command(scn)):
        code, err = finish(p)
    assert code == 0, err
    return json.loads((out / "summary.json").read_text())


@pytest.mark.parametrize("rate", [250.0, 1000.0])
def test_realtime_counts_late_commands_and_measures_jitter(cli, repo, tmp_path, rate):
    summary = realtime(cli, repo, tmp_path, rate)
    s = summary["serve"]
    j = s["jitter"]
    assert s["mode"] == "realtime"
    assert j["samples"] == summary["control_samples"]
    assert 0 <= j["mean_s"] <= j["max_s"] and j["rms_s"] >= j["mean_s"] - 1e-15
    assert s["commands"] > 0 and s["late_commands"] <= s["commands"]
    # paced by the wall clock: the run took about its duration
    assert summary["wall_clock_s"] >= 0.95 * summary["duration"]
    print(
        f"\nserve.realtime.{int(rate)}hz [machine]: samples {j['samples']}, commands {s['commands']}, "
        f"late {s['late_commands']}, held periods {s['held_periods']}, jitter mean {j['mean_s'] * 1e6:.1f} us, "
        f"rms {j['rms_s'] * 1e6:.1f} us, max {j['max_s'] * 1e6:.1f} us, overruns {j['overruns']}"
    )


def test_realtime_set_points_are_taken_counted_and_recorded_from_the_next_sample(cli, repo, tmp_path):
    """Real time at 250 Hz (a row every sample), the node answering each measurement with a held
    command: answering the measurement of t_K = 1.0 s it sends a base set point (x* 0 -> 0.1 m,
    y* 1.0 -> 1.05 m) and an arm set point (d_m* -> 0.02 m). Each is taken at the first sample
    after it came (the wall clock decides which: sample j > K) and is in the reference columns
    from sample j + 1 on, exactly, the scenario's references before; the summary counts both,
    and as late exactly those taken after sample K + 1 (stamped before the previous sample)."""
    rate, k_set = 250.0, 250
    scn_path = short_scenario(repo, tmp_path, "hover.toml", 2.0)
    text = scn_path.read_text().replace("[controller]\n", f"[controller]\nrate = {rate}\n", 1)
    text = text.split("[limits]")[0].replace("output_rate = 100.0", f"output_rate = {rate}")
    scn_path.write_text(text)
    scn = aeroarm.Scenario.load(scn_path)
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")

    def extra(node, stamp, k):
        if k == k_set:
            node.set_pose.write(pose_set_point(stamp, (0.1, 0.0, 1.05)))
            node.set_joints.write(
                JointState(header=Header(stamp=stamp, frame_id=""), name=["d_m"], position=[0.02], velocity=[], effort=[])
            )

    domain = _domain()
    out = tmp_path / "served"
    p = serve(cli, scn_path, out, domain, "--realtime", "--timeout", "5")
    with Node(domain, scn.rate, held_first_command(scn), extra=extra):
        code, err = finish(p)
    assert code == 0, err
    got = read_trajectory(out / "trajectory.csv")
    want = read_trajectory(tmp_path / "run" / "trajectory.csv")  # the scenario's references
    k = np.rint(got["t"] * rate).astype(int)
    assert np.array_equal(k, np.arange(len(k)))
    late = 0
    for cols, values in [(("x_ref", "y_ref"), (0.1, 1.05)), (("d_m_ref",), (0.02,))]:
        moved = got[cols[0]] == values[0]
        first = int(np.argmax(moved))
        assert moved.any() and np.all(moved[first:]), cols
        j = first - 1  # the sample it was taken at
        assert j > k_set, (cols, j)
        for c, v in zip(cols, values):
            assert np.all(got[c][first:] == v), c
            assert same(got[c][:first], want[c][:first]), c
        late += int(j > k_set + 1)
    s = json.loads((out / "summary.json").read_text())["serve"]
    assert (s["set_points"], s["late_set_points"], s["malformed_set_points"]) == (2, late, 0), s


def pose_set_point(stamp: Time, position, q=(0.0, 0.0, 0.0, 1.0), frame="world") -> PoseStamped:
    return PoseStamped(
        header=Header(stamp=stamp, frame_id=frame),
        pose=Pose(position=Point(*position), orientation=Quaternion(*q)),
    )


def wrench_set_point(stamp: Time, force, torque=(0.0, 0.0, 0.0), frame="wall") -> WrenchStamped:
    return WrenchStamped(
        header=Header(stamp=stamp, frame_id=frame), wrench=Wrench(force=Vector3(*force), torque=Vector3(*torque))
    )


def test_set_points_moved_mid_run_are_a_scenario_with_the_same_step_bit_for_bit(cli, repo, tmp_path):
    """A node that, answering the measurement of t = 0.999 s, sends a base pose set point
    (x* 0.85 -> 0.8 m, y* 1.0 -> 1.05 m), an arm set point (d_m* 0 -> 0.02 m) and a force set point
    (f_c* 0 -> 2 N), then the paper's law's command for the stepped references: trajectory.csv
    is `aeroarm run`'s of the scenario whose knot lists step between t = 0.999 s and 1.0 s, in
    every column to the last bit (the reference columns step at 1.0 s), and the summary counts
    three set points, none late or malformed; then malformed ones (off-plane, unknown joint,
    friction, another frame, from the future) are counted and change nothing."""
    base = contact_scenario(repo, tmp_path, 1.6)
    text = base.read_text()
    import re

    stepped_text = text
    for key, line in [
        ("x = 0.85", "x = [[0.9995, 0.85], [1.0, 0.8]]"),
        ("y = 1.0", "y = [[0.9995, 1.0], [1.0, 1.05]]"),
        ("d_m = 0.0", "d_m = [[0.9995, 0.0], [1.0, 0.02]]\nf_c = [[0.9995, 0.0], [1.0, 2.0]]"),
    ]:
        stepped_text, n = re.subn(rf"^{re.escape(key)}\b.*$", line, stepped_text, count=1, flags=re.M)
        assert n == 1, key
    stepped = tmp_path / "stepped.toml"
    stepped.write_text(stepped_text)
    scn = aeroarm.Scenario.load(stepped)
    run_cli(cli, "run", stepped, "--out", tmp_path / "run", "--no-plots", "--no-view")

    def extra(node, stamp, k):
        if k == 999:
            node.set_pose.write(pose_set_point(stamp, (0.8, 0.0, 1.05), q=(0.0, 0.0, 0.0, 0.0)))
            node.set_joints.write(
                JointState(header=Header(stamp=stamp, frame_id=""), name=["d_m"], position=[0.02], velocity=[], effort=[])
            )
            node.set_wrench.write(wrench_set_point(stamp, (2.0, 0.0, 0.0)))
        if k == 1200:
            # malformed: off the plane, an unknown joint, friction, another frame, the future
            node.set_pose.write(pose_set_point(stamp, (0.8, 0.1, 1.05)))
            node.set_joints.write(
                JointState(header=Header(stamp=stamp, frame_id=""), name=["d_l"], position=[0.0], velocity=[], effort=[])
            )
            node.set_wrench.write(wrench_set_point(stamp, (2.0, 1.0, 0.0)))
            node.set_wrench.write(wrench_set_point(stamp, (2.0, 0.0, 0.0), frame="world"))
            node.set_wrench.write(wrench_set_point(Time(sec=stamp.sec + 5, nanosec=0), (9.0, 0.0, 0.0)))

    domain = _domain()
    p = serve(cli, base, tmp_path / "served", domain, "--timeout", "10")
    with Node(domain, scn.rate, paper_law(scn), extra=extra):
        code, err = finish(p)
    assert code == 0, err
    want = same_trajectory(tmp_path / "run", tmp_path / "served")
    i = int(np.flatnonzero(want["t"] == 1.0)[0])
    assert [want[c][i - 1] for c in ("x_ref", "y_ref", "d_m_ref", "f_c_ref")] == [0.85, 1.0, 0.0, 0.0]
    assert [want[c][i] for c in ("x_ref", "y_ref", "d_m_ref", "f_c_ref")] == [0.8, 1.05, 0.02, 2.0]
    s = json.loads((tmp_path / "served" / "summary.json").read_text())["serve"]
    assert (s["set_points"], s["late_set_points"], s["malformed_set_points"]) == (3, 0, 5), s
    assert s["first_malformed_set_point"].startswith("/aeroarm/set_point/pose: position.y = 0.1"), s


def stepped_knots(text: str, k: int, rate: float, steps) -> str:
    """`text` with each `key = value` line of `steps` (key, old value, new value) replaced by a
    knot list stepping from the old to the new value between t_k and t_{k+1} (a set point taken
    at sample k)."""
    import re

    a, b = (k + 0.5) / rate, (k + 1) / rate
    for key, old, new in steps:
        line = f"{key} = [[{a!r}, {old!r}], [{b!r}, {new!r}]]"
        text, n = re.subn(rf"^{re.escape(key)} = .*$", line, text, count=1, flags=re.M)
        assert n == 1, key
    return text


def test_3d_pose_and_yaw_set_points_over_dds_are_the_knot_step_bit_for_bit(cli, repo, tmp_path):
    """The 3-D family: a node that, answering the measurement of t_K = 0.5 s, sends a base pose
    set point (x*, y*, z* and a yaw* of 0.1 rad, as a pure-yaw quaternion [0, 0, sin 0.05,
    cos 0.05]: yaw* = 2 atan2(z, w)) and an arm set point (d_l*), then the paper's law's
    commands for the stepped references: trajectory.csv is `aeroarm run`'s of the scenario
    whose knot lists step between 0.5 s and 0.501 s, in every column to the last bit (the
    reference columns, yaw_ref included, step at 0.501 s)."""
    import math

    rate, k_set = 1000.0, 500
    text = (repo / "scenarios" / "3d" / "docking_3d.toml").read_text().replace("duration = 60.0", "duration = 1.0")
    text = text.replace("x = [[0.0, 0.0], [5.0, 0.0], [25.0, 0.75]]", "x = 0.0")
    base = tmp_path / "docking_3d_short.toml"
    base.write_text(text)
    qz, qw = math.sin(0.05), math.cos(0.05)
    yaw = 2.0 * math.atan2(qz, qw)  # what aeroarm reads from the quaternion, the same operations
    point = {"x": 0.05, "y": -0.03, "z": 1.04, "yaw": yaw, "d_l": 0.01}
    stepped = tmp_path / "stepped_3d.toml"
    old = {"x": 0.0, "y": 0.0, "z": 1.0, "yaw": 0.0, "d_l": 0.0}
    stepped.write_text(stepped_knots(text, k_set, rate, [(c, old[c], v) for c, v in point.items()]))
    scn = aeroarm.Scenario.load(stepped)
    assert scn.is_3d and scn.rate == rate
    run_cli(cli, "run", stepped, "--out", tmp_path / "run", "--no-plots", "--no-view")

    def extra(node, stamp, k):
        if k == k_set:
            node.set_pose.write(pose_set_point(stamp, (point["x"], point["y"], point["z"]), q=(0.0, 0.0, qz, qw)))
            node.set_joints.write(
                JointState(header=Header(stamp=stamp, frame_id=""), name=["d_l"], position=[point["d_l"]], velocity=[], effort=[])
            )

    domain = _domain()
    p = serve(cli, base, tmp_path / "served", domain, "--timeout", "10")
    with Node(domain, scn.rate, paper_law(scn), extra=extra, names=SPATIAL_INPUTS + SPATIAL_RECORD):
        code, err = finish(p)
    assert code == 0, err
    want = same_trajectory(tmp_path / "run", tmp_path / "served")
    i = int(np.flatnonzero(want["t"] >= (k_set + 1) / rate)[0])
    assert [want[f"{c}_ref"][i - 1] for c in point] == [old[c] for c in point]
    assert [want[f"{c}_ref"][i] for c in point] == list(point.values())
    # the law followed the new heading: the base turned towards yaw*
    heading = want["yaw_meas"]
    assert abs(heading[-1] - yaw) < abs(heading[i] - yaw), (heading[i], heading[-1])
    s = json.loads((tmp_path / "served" / "summary.json").read_text())["serve"]
    assert (s["set_points"], s["late_set_points"], s["malformed_set_points"]) == (2, 0, 0), s


def test_multirotor_pose_yaw_and_joint_set_points_over_dds_are_the_knot_step_bit_for_bit(cli, repo, tmp_path):
    """The multirotor family (the open-loop tumbling hexacopter, its 16 inputs from the node):
    answering the measurement of t_K = 0.2 s the node sends a pose set point with a tilted
    orientation (roll 0.2, pitch -0.1, yaw 0.4: yaw* is its ZYX heading, computed here with
    aeroarm's formula, `atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))`) and a joint set point by URDF
    name: trajectory.csv is `aeroarm run`'s of the scenario whose references step between
    0.2 s and 0.21 s (x_ref .. yaw_ref, q_ref_<joint>), bit for bit."""
    import math

    rate, k_set = 100.0, 20
    joint = "flying_arm_3__j_base_link_link_1"
    text = (repo / "scenarios" / "multirotor" / "tumbling_open_loop.toml").read_text()
    text = text.replace("duration = 2.0", "duration = 0.5").replace('urdf = "../../models/', f'urdf = "{repo}/models/')
    text = text.replace("[sim]", f"[reference]\nx = 0.0\ny = 0.0\nz = 10.0\nyaw = 0.0\n[reference.joints]\n{joint} = 0.0\n\n[sim]")
    base = tmp_path / "tumbling_short.toml"
    base.write_text(text)
    r, pch, y = 0.2, -0.1, 0.4
    cr, sr, cp, sp, cy, sy = (math.cos(r / 2), math.sin(r / 2), math.cos(pch / 2), math.sin(pch / 2), math.cos(y / 2), math.sin(y / 2))
    qx, qy = sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy
    qz, qw = cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    assert abs(yaw - 0.4) < 1e-15
    point = {"x": 0.3, "y": -0.2, "z": 9.5, "yaw": yaw, joint: 0.25}
    old = {"x": 0.0, "y": 0.0, "z": 10.0, "yaw": 0.0, joint: 0.0}
    stepped = tmp_path / "stepped_mr.toml"
    stepped.write_text(stepped_knots(text, k_set, rate, [(c, old[c], v) for c, v in point.items()]))
    run_cli(cli, "run", stepped, "--out", tmp_path / "run", "--no-plots", "--no-view")
    u = [0.0] * 16
    u[8:11] = [0.05, -0.04, 0.01]  # the file's open-loop efforts

    def law(k, t, measured, f_c):
        return u, []

    def extra(node, stamp, k):
        if k == k_set:
            node.set_pose.write(pose_set_point(stamp, (point["x"], point["y"], point["z"]), q=(qx, qy, qz, qw)))
            node.set_joints.write(
                JointState(header=Header(stamp=stamp, frame_id=""), name=[joint], position=[point[joint]], velocity=[], effort=[])
            )

    domain = _domain()
    p = serve(cli, base, tmp_path / "served", domain, "--timeout", "10")
    with Node(domain, rate, law, extra=extra, names=MULTIROTOR_INPUTS):
        code, err = finish(p)
    assert code == 0, err
    want = same_trajectory(tmp_path / "run", tmp_path / "served")
    cols = ["x_ref", "y_ref", "z_ref", "yaw_ref", f"q_ref_{joint}"]
    i = int(np.flatnonzero(want["t"] >= (k_set + 1) / rate)[0])
    assert [want[c][i - 1] for c in cols] == list(old.values())
    assert [want[c][i] for c in cols] == list(point.values())
    s = json.loads((tmp_path / "served" / "summary.json").read_text())["serve"]
    assert (s["set_points"], s["late_set_points"], s["malformed_set_points"]) == (2, 0, 0), s


def stale_command() -> JointState:
    """A valid planar command for another sample (t = 1000 s): counted, never applied."""
    return JointState(
        header=Header(stamp=Time(sec=1000, nanosec=0), frame_id=""), name=PLANAR_INPUTS, position=[0.0] * 4, velocity=[], effort=[]
    )


def peak_rss_kb(p: subprocess.Popen, stop: threading.Event, out: list):
    """Poll the process's peak resident set (VmHWM) until it ends."""
    while not stop.is_set() and p.poll() is None:
        try:
            for line in Path(f"/proc/{p.pid}/status").read_text().splitlines():
                if line.startswith("VmHWM:"):
                    out.append(int(line.split()[1]))
        except OSError:
            break
        time.sleep(0.02)


def test_a_flooding_peer_is_counted_exactly_in_bounded_memory(cli, repo, tmp_path):
    """A second participant floods the command topic with commands for another sample and with
    malformed ones, 42 before each of the node's answers (42 times the 1 kHz control rate) during
    the first 1,200 of 2,000 samples, while the node answers every measurement with the paper's law: the run
    completes, trajectory.csv is `aeroarm run`'s bit for bit, every flooded message is counted
    exactly once (for another sample, malformed, or lost in DDS under the flood: a gap in the
    writer's sequence numbers), and the peak memory stays near an unflooded run's."""
    scn_path = contact_scenario(repo, tmp_path, 2.0)
    scn = aeroarm.Scenario.load(scn_path)
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")

    def served(out: Path, flood: bool):
        domain = _domain()
        p = serve(cli, scn_path, out, domain, "--timeout", "20")
        rss: list = []
        stop = threading.Event()
        watch = threading.Thread(target=peak_rss_kb, args=(p, stop, rss), daemon=True)
        watch.start()
        counts = {"stale": 0, "junk": 0, "bytes": 0}
        flooder = []
        if flood:
            dp = DomainParticipant(domain)
            flooder.append(DataWriter(dp, Topic(dp, "rt/aeroarm/command", JointState, qos=QOS), qos=QOS))
        stale = stale_command()
        junk = JointState(
            header=Header(stamp=Time(sec=0, nanosec=0), frame_id="x" * 200),
            name=["bogus"] * 4,
            position=[float("nan")] * 4,
            velocity=[1.0] * 50,
            effort=[],
        )

        def extra(node, stamp, k):
            # before each of the first 1,200 answers: 40 commands for another sample and 2
            # malformed ones from another participant, 42 times the control rate
            if flooder and k < 1200:
                for _ in range(40):
                    flooder[0].write(stale)
                flooder[0].write(junk)
                flooder[0].write(junk)
                counts["stale"] += 40
                counts["junk"] += 2

        with Node(domain, scn.rate, paper_law(scn), extra=extra):
            code, err = finish(p)
        stop.set()
        watch.join(timeout=5)
        assert code == 0, err
        return json.loads((out / "summary.json").read_text()), max(rss, default=0), counts

    quiet, quiet_rss, _ = served(tmp_path / "quiet", False)
    loud, loud_rss, counts = served(tmp_path / "loud", True)
    s = loud["serve"]
    sent = counts["stale"] + counts["junk"]
    per_period = sent / 1200
    counts["bytes"] = counts["stale"] * 120 + counts["junk"] * 700
    # every flooded message counted once: for another sample, malformed, lost in DDS, or after
    # the run's end (none here: the flood ends at sample 1,200)
    assert s["late_commands"] + s["malformed"] + s["lost_commands"] + s["after_end"] == sent, (s, counts)
    assert s["malformed"] <= counts["junk"] and s["late_commands"] <= counts["stale"]
    assert s["commands"] == loud["control_samples"] == quiet["control_samples"]
    want = read_trajectory(tmp_path / "run" / "trajectory.csv")
    got = read_trajectory(tmp_path / "loud" / "trajectory.csv")
    for name in want:
        assert same(got[name], want[name]), f"column {name} differs"
    # bounded memory: the flood is not buffered
    assert loud_rss - quiet_rss < 16_000, (loud_rss, quiet_rss, counts)
    print(
        f"\nserve.flood [machine]: {sent} flooded messages ({per_period:.0f} per control period, about "
        f"{counts['bytes'] / 1e6:.1f} MB): {s['late_commands']} for another sample, {s['malformed']} malformed, "
        f"{s['lost_commands']} lost in DDS; peak RSS {loud_rss} kB flooded, {quiet_rss} kB quiet"
    )


def test_an_unpaced_flood_is_counted_to_the_last_message(cli, repo, tmp_path):
    """A second participant writes commands for another sample and malformed ones as fast as a
    Python thread writes them, unpaced, from the run's first measurement through its last sample
    and 1,000 more after it (when the run is over), while the node answers every measurement
    with the paper's law. Every message the flooder wrote (a write DDS accepted) is counted
    exactly once: for another sample (`late_commands`), `malformed`, lost in DDS before
    aeroarm saw it (`lost_commands`: gaps in the writer's RTPS sequence numbers, as DDS numbers
    them), or taken after the run's last sample (`after_end`); the run is aeroarm run's bit for
    bit. Before `after_end` (the reading after the run) the messages still in the reader's
    history or on their way when the last sample was taken were in no counter."""
    scn_path = contact_scenario(repo, tmp_path, 1.0)
    scn = aeroarm.Scenario.load(scn_path)
    run_cli(cli, "run", scn_path, "--out", tmp_path / "run", "--no-plots", "--no-view")
    samples = json.loads((tmp_path / "run" / "summary.json").read_text())["control_samples"]
    domain = _domain()
    p = serve(cli, scn_path, tmp_path / "served", domain, "--timeout", "30")
    dp = DomainParticipant(domain)
    flooder = DataWriter(dp, Topic(dp, "rt/aeroarm/command", JointState, qos=QOS), qos=QOS)
    stale = stale_command()
    junk = JointState(
        header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""),
        name=["bogus"] * 4,
        position=[float("nan")] * 4,
        velocity=[],
        effort=[],
    )
    sent = {"stale": 0, "junk": 0, "refused": 0, "after": 0}
    node_box: list = []

    def flood():
        # from the first measurement answered to 1,000 messages past the node's last answer;
        # bounded by a wall-clock limit
        deadline = time.monotonic() + 120
        while (not node_box or node_box[0].samples == 0) and time.monotonic() < deadline:
            time.sleep(0.001)
        i = 0
        while time.monotonic() < deadline and sent["after"] < 1000:
            msg = junk if i % 20 == 19 else stale
            try:
                flooder.write(msg)
            except Exception:  # a write DDS refused (e.g. timed out): never sent
                sent["refused"] += 1
                continue
            sent["junk" if msg is junk else "stale"] += 1
            i += 1
            if node_box[0].samples >= samples:
                sent["after"] += 1

    thread = threading.Thread(target=flood, daemon=True)
    thread.start()
    with Node(domain, scn.rate, paper_law(scn)) as node:
        node_box.append(node)
        code, err = finish(p)
    thread.join(timeout=30)
    assert not thread.is_alive()
    assert code == 0, err
    summary = json.loads((tmp_path / "served" / "summary.json").read_text())
    s = summary["serve"]
    total = sent["stale"] + sent["junk"]
    counted = s["late_commands"] + s["malformed"] + s["lost_commands"] + s.get("after_end", 0)
    assert counted == total, (s, sent)
    assert s["commands"] == summary["control_samples"] == samples
    assert s["malformed"] <= sent["junk"] and s["late_commands"] <= sent["stale"]
    want = read_trajectory(tmp_path / "run" / "trajectory.csv")
    got = read_trajectory(tmp_path / "served" / "trajectory.csv")
    for name in want:
        assert same(got[name], want[name]), f"column {name} differs"
    print(
        f"\nserve.flood.unpaced [machine]: {total} flooded messages ({sent['refused']} writes refused by DDS, not "
        f"sent): {s['late_commands']} for another sample, {s['malformed']} malformed, {s['lost_commands']} lost in "
        f"DDS, {s.get('after_end', 0)} after the run's end, over {samples} control samples"
    )


def test_messages_written_before_aeroarm_listened_are_counted_lost_by_their_sequence_numbers(cli, repo, tmp_path):
    """A participant writes 500 commands on the command topic before `aeroarm serve` exists (a
    volatile writer: DDS never delivers them to a reader that matched later), then 10 for
    another sample during the run: the gap before the first sample aeroarm took from that writer
    (RTPS numbers a writer's samples 1, 2, ...) is counted in `lost_commands`, so the counters
    still sum to the 510 written; DDS's numbers, not a difference."""
    scn_path = short_scenario(repo, tmp_path, "docking.toml", 0.3)
    scn = aeroarm.Scenario.load(scn_path)
    domain = _domain()
    dp = DomainParticipant(domain)
    early = DataWriter(dp, Topic(dp, "rt/aeroarm/command", JointState, qos=QOS), qos=QOS)
    stale = stale_command()
    for _ in range(500):
        early.write(stale)

    def extra(node, stamp, k):
        if k == 100:
            for _ in range(10):
                early.write(stale)

    p = serve(cli, scn_path, tmp_path / "served", domain, "--timeout", "10")
    with Node(domain, scn.rate, paper_law(scn), extra=extra):
        code, err = finish(p)
    assert code == 0, err
    s = json.loads((tmp_path / "served" / "summary.json").read_text())["serve"]
    assert s["late_commands"] + s["malformed"] + s["lost_commands"] + s["after_end"] == 510, s
    # at most the writer's keep-last 10 could have reached the late-joining reader
    assert s["lost_commands"] >= 490 and s["malformed"] == 0, s
    print(f"\nserve.lost_before_match: {s['lost_commands']} lost, {s['late_commands']} for another sample of 510")


def test_the_arm_over_ros2_while_px4_flies_the_rotors(cli, tmp_path):
    """`aeroarm px4 --ros2`: a pymavlink stand-in for PX4 drives the lockstep (hover thrust) while
    a Cyclone DDS node, at the same time, moves the first joint's set point (the scenario's joint
    law follows it), then commands the second joint's effort directly, then hands that joint back
    to the joint law (the effort NaN). Each takes effect at the sample after the actuator message
    it came before, exactly; `/clock`, `/joint_states` and `/aeroarm/measurement` (the
    multirotor's 37 state entries and f_c, as `aeroarm serve` publishes them) carry the CSV's
    values; px4.json counts what came over DDS."""
    import test_px4_sitl as px4

    scn = px4.scenario(tmp_path, 0.2, "px4_ros2")
    out = tmp_path / "out"
    domain = _domain()
    srv = px4.Server(cli, scn, out, "--no-noise", "--no-ground-hold", "--timeout", "10", "--ros2", "--domain", str(domain))
    dp = DomainParticipant(domain)
    set_joints = DataWriter(dp, Topic(dp, "rt/aeroarm/set_point/joints", JointState, qos=QOS), qos=QOS)
    command = DataWriter(dp, Topic(dp, "rt/aeroarm/command", JointState, qos=QOS), qos=QOS)
    clock = DataReader(dp, Topic(dp, "rt/clock", Clock, qos=QOS), qos=QOS)
    joint_states = DataReader(dp, Topic(dp, "rt/joint_states", JointState, qos=QOS), qos=QOS)
    measurement = DataReader(dp, Topic(dp, "rt/aeroarm/measurement", JointState, qos=QOS), qos=QOS)
    measured: list = []
    stand_in = px4.StandIn(srv.port)
    stand_in.sample()
    # discovery both ways before the first message
    deadline = time.monotonic() + 30
    while (set_joints.get_matched_subscriptions() == [] or command.get_matched_subscriptions() == []) and (
        time.monotonic() < deadline
    ):
        time.sleep(0.05)
    assert command.get_matched_subscriptions(), "aeroarm px4 --ros2 did not subscribe"
    names = None
    clocks, states = [], []
    n = int(0.2 * px4.RATE)
    for k in range(n):
        stamp = Time(sec=0, nanosec=round(k / px4.RATE * 1e9))
        if k in (20, 40, 60):
            wait = time.monotonic() + 20
            while not states and time.monotonic() < wait:
                states += [s for s in joint_states.take(N=100) if isinstance(s, JointState)]
                time.sleep(0.05)
            names = list(states[-1].name)  # the URDF's joints, as /joint_states names them
            if k == 20:
                set_joints.write(
                    JointState(header=Header(stamp=stamp, frame_id=""), name=[names[0]], position=[0.3], velocity=[], effort=[])
                )
            else:
                # the effort, then NaN: the joint handed back to the joint law
                effort = 0.05 if k == 40 else float("nan")
                command.write(
                    JointState(header=Header(stamp=stamp, frame_id=""), name=["tau_2"], position=[effort], velocity=[], effort=[])
                )
            time.sleep(0.5)  # lockstep: time waits for the stand-in; the message is there first
        stand_in.actuators([px4.HOVER_U] * 6)
        if k < n - 1:  # after the last period the run ends: no further sample
            stand_in.sample()
        clocks += [_nanos(c.clock) for c in clock.take(N=100) if isinstance(c, Clock)]
        states += [s for s in joint_states.take(N=100) if isinstance(s, JointState)]
        measured += [s for s in measurement.take(N=100) if isinstance(s, JointState)]
    rc = srv.wait()
    time.sleep(0.2)
    clocks += [_nanos(c.clock) for c in clock.take(N=100) if isinstance(c, Clock)]
    states += [s for s in joint_states.take(N=100) if isinstance(s, JointState)]
    measured += [s for s in measurement.take(N=100) if isinstance(s, JointState)]
    stand_in.close()
    assert rc == 0, srv.stderr()
    traj = px4.read_csv(out / "trajectory.csv")
    t = traj["t"]
    q_ref = traj[f"q_ref_{names[0]}"]
    tau = traj[f"tau_{names[1]}"]
    after_set = t >= 21 / px4.RATE - 1e-12
    after_cmd = t >= 41 / px4.RATE - 1e-12
    released = t >= 61 / px4.RATE - 1e-12
    assert np.all(q_ref[after_set] == 0.3) and not np.any(q_ref[~after_set] == 0.3)
    commanded = after_cmd & ~released
    assert np.all(tau[commanded] == 0.05) and not np.any(tau[~commanded] == 0.05)
    # handed back: the joint law's effort again, which moves with the state (a held value would not)
    assert np.all(np.isfinite(tau[released])) and np.ptp(tau[released]) > 0
    # the joint law followed the set point: the first joint moved towards 0.3
    q = traj[f"q_{names[0]}"]
    assert abs(q[-1] - 0.3) < abs(q[20] - 0.3)
    link = json.loads((out / "px4.json").read_text())
    r = link["ros2"]
    assert (r["set_points"], r["commands"], r["released"], r["malformed"], r["malformed_set_points"]) == (1, 2, 1, 0, 0), r
    assert r["mode"] == "px4" and r["domain"] == domain
    assert link["actuator_applied"] == n
    # published as serve publishes: /clock every sample in order, /joint_states with the CSV's rows
    assert clocks == sorted(clocks) and len(clocks) >= 0.9 * n
    assert len(states) >= 0.5 * len(t)
    last = states[-1]
    i = int(np.argmin(np.abs(t - _nanos(last.header.stamp) / 1e9)))
    assert list(last.position) == [traj[f"q_{j}"][i] for j in last.name]
    # /aeroarm/measurement: what the joint law read at each sample (no sensor models here: the
    # state of the CSV's row at that sample), stamped with the sample's time
    state_names = ["x", "y", "z", "qw", "qx", "qy", "qz", *[f"q_{j}" for j in range(1, 9)], "x_dot", "y_dot", "z_dot"]
    state_names += ["omega_x", "omega_y", "omega_z", *[f"qd_{j}" for j in range(1, 9)], *[f"thrust_{j}" for j in range(1, 9)]]
    assert len(measured) >= 0.5 * n
    for m in measured:
        assert list(m.name) == state_names + ["f_c"]
        i = round(_nanos(m.header.stamp) * px4.RATE / 1e9)
        assert _nanos(m.header.stamp) == round(i / px4.RATE * 1e9)
        v = dict(zip(m.name, m.position))
        for c in ["x", "y", "z", "x_dot", "y_dot", "z_dot", "omega_x", "omega_y", "omega_z", "f_c"]:
            assert v[c] == traj[c][i], (c, i)
        for j, joint in enumerate(names, start=1):
            assert (v[f"q_{j}"], v[f"qd_{j}"]) == (traj[f"q_{joint}"][i], traj[f"qd_{joint}"][i]), (joint, i)
