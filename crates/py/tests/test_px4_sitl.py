"""`aeroarm px4` against a stand-in for PX4 written with pymavlink (docs/px4.md).

The stand-in is what PX4's simulator_mavlink does on its side of the link: it connects to the
simulator's TCP port on loopback, reads HIL_SENSOR / HIL_GPS / HIL_STATE_QUATERNION (pymavlink
checks every CRC), and answers each sample with one HIL_ACTUATOR_CONTROLS. Checked here: the
lockstep (time advances one control period per actuator message and stalls without one, time_usec
strictly increasing), the IMU against an independent computation (Pinocchio's articulated-body
algorithm on the same URDF, the rotor wrench written here from the scenario's table, the rows of
trajectory.csv; to float32 precision, noise off), a hover flown through the protocol by a simple
attitude-and-thrust loop in the stand-in, and bad peers (malformed bytes, wrong message types, a
flood, a closed socket, a silent peer, no peer). Every socket is on 127.0.0.1, every loop bounded,
every wait with a timeout.
"""

from __future__ import annotations

import csv
import json
import math
import random
import re
import socket
import subprocess
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO

common = pytest.importorskip("pymavlink.dialects.v20.common")

HOVER = REPO / "scenarios" / "multirotor" / "hover_arm_sweep_ff.toml"
URDF = REPO / "models" / "hexacopter370_flying_arm_3.urdf"
RATE = 500.0
EPOCH_US = 1000  # TIME_EPOCH_US: time_usec of t = 0
ARMED = 128  # MAV_MODE_FLAG_SAFETY_ARMED


def scenario(tmp: Path, duration: float, name: str = "px4_test") -> Path:
    """The shipped hover-with-arm-sweep scenario, shorter, with a row at every control sample."""
    text = HOVER.read_text()
    text = text.replace('urdf = "../../models/', f'urdf = "{REPO / "models"}/')
    text = re.sub(r"^duration = .*$", f"duration = {duration}", text, flags=re.M)
    text = re.sub(r"^name = .*$", f'name = "{name}"', text, flags=re.M)
    text = re.sub(r"^output_rate = .*$", f"output_rate = {RATE}", text, flags=re.M)
    assert f"rate = {RATE}" in text
    p = tmp / f"{name}.toml"
    p.write_text(text)
    return p


class Server:
    """`aeroarm px4` on an ephemeral loopback port, its stderr drained by a thread."""

    def __init__(self, cli: Path, scn: Path, out: Path, *flags: str):
        self.out = out
        self.p = subprocess.Popen(
            [str(cli), "px4", str(scn), "--out", str(out), "--port", "0", *flags],
            stderr=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            text=True,
            cwd=REPO,
        )
        self.lines: list[str] = []
        self.port = None
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            line = self.p.stderr.readline()
            if not line:
                break
            self.lines.append(line)
            m = re.search(r"listening for PX4 on 127\.0\.0\.1:(\d+)", line)
            if m:
                self.port = int(m.group(1))
                break
        assert self.port, "".join(self.lines)
        self.drain = threading.Thread(target=lambda: self.lines.extend(self.p.stderr), daemon=True)
        self.drain.start()

    def wait(self, timeout: float = 60) -> int:
        try:
            rc = self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            raise
        self.drain.join(timeout=5)
        return rc

    def stderr(self) -> str:
        return "".join(self.lines)


class StandIn:
    """PX4's side of the link: a TCP client speaking MAVLink 2 through pymavlink."""

    def __init__(self, port: int):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=10)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.mav = common.MAVLink(None, srcSystem=1, srcComponent=1)
        self.mav.robust_parsing = True
        self.queue: list = []
        self.bad = 0
        self.received = 0

    def _feed(self, data: bytes) -> None:
        for m in self.mav.parse_buffer(data) or []:
            if m.get_type() == "BAD_DATA":
                self.bad += 1
            else:
                self.received += 1
                self.queue.append(m)

    def poll(self, timeout: float) -> list:
        """Everything that arrives within `timeout` s."""
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                break
            self.sock.settimeout(left)
            try:
                data = self.sock.recv(65536)
            except socket.timeout:
                break
            if not data:
                break
            self._feed(data)
        out, self.queue = self.queue, []
        return out

    def sample(self, timeout: float = 10) -> list:
        """The messages of the next sample: up to and including its HIL_SENSOR, and the GPS / state
        messages that follow it in the same write."""
        deadline = time.monotonic() + timeout
        while not any(m.get_type() == "HIL_SENSOR" for m in self.queue):
            left = deadline - time.monotonic()
            assert left > 0, "no HIL_SENSOR within the timeout"
            self.sock.settimeout(left)
            data = self.sock.recv(65536)
            assert data, "the server closed the connection"
            self._feed(data)
        # the rest of the same write (GPS, state) is already here or right behind
        self.sock.settimeout(0.0005)
        try:
            data = self.sock.recv(65536)
            if data:
                self._feed(data)
        except (socket.timeout, BlockingIOError):
            pass
        i = next(k for k, m in enumerate(self.queue) if m.get_type() == "HIL_SENSOR")
        # the messages up to the next HIL_SENSOR belong to this sample
        j = next((k for k, m in enumerate(self.queue) if k > i and m.get_type() == "HIL_SENSOR"), len(self.queue))
        out, self.queue = self.queue[:j], self.queue[j:]
        return out

    def actuators(self, controls, armed: bool = True, t_us: int = 0) -> None:
        c = list(controls) + [0.0] * (16 - len(controls))
        msg = self.mav.hil_actuator_controls_encode(t_us, c, ARMED if armed else 0, 0)
        self.sock.sendall(msg.pack(self.mav))

    def send(self, msg) -> None:
        self.sock.sendall(msg.pack(self.mav))

    def close(self) -> None:
        self.sock.close()


def read_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], np.array(rows[1:], dtype=float)
    return {h: body[:, i] for i, h in enumerate(head)}


def by_type(msgs, name):
    return [m for m in msgs if m.get_type() == name]


HOVER_U = math.sqrt(2.5689 * 9.81 / 6 / 10.0)  # about the hover command under the quadratic curve


def test_lockstep_time_crc_and_closed_socket(cli, tmp_path):
    """One control period per actuator message, nothing without one; valid CRCs; the GPS and the
    ground truth at their rates; a closed socket ends the run as `disconnected`, outputs kept."""
    scn = scenario(tmp_path, 2.0)
    out = tmp_path / "out"
    srv = Server(cli, scn, out, "--no-noise", "--no-ground-hold", "--timeout", "5")
    px4 = StandIn(srv.port)
    first = px4.sample()
    s0 = by_type(first, "HIL_SENSOR")[0]
    assert s0.time_usec == EPOCH_US
    # at t = 0 every reading is due
    assert {m.get_type() for m in first} == {"HIL_SENSOR", "HIL_GPS", "HIL_STATE_QUATERNION"}
    # time stalls: nothing more arrives while no actuator message is sent
    assert px4.poll(0.4) == []
    times = [s0.time_usec]
    gps_times, state_times = [], []
    n = 60
    for k in range(n):
        px4.actuators([HOVER_U] * 6)
        msgs = px4.sample()
        sensors = by_type(msgs, "HIL_SENSOR")
        assert len(sensors) == 1, msgs
        times.append(sensors[0].time_usec)
        gps_times += [m.time_usec for m in by_type(msgs, "HIL_GPS")]
        state_times += [m.time_usec for m in by_type(msgs, "HIL_STATE_QUATERNION")]
    # strictly monotonic, one control period (2000 us at 500 Hz) per actuator message
    assert np.all(np.diff(times) == int(1e6 / RATE)), np.diff(times)
    # GPS at 10 Hz (every 50th sample), ground truth at 50 Hz (every 10th)
    assert gps_times == [EPOCH_US + 100_000 * k for k in range(1, n // 50 + 1)]
    assert state_times == [EPOCH_US + 20_000 * k for k in range(1, n // 10 + 1)]
    assert px4.bad == 0 and px4.received == n + 1 + len(gps_times) + len(state_times) + 2
    # stalls again
    assert px4.poll(0.3) == []
    px4.close()
    rc = srv.wait()
    assert rc == 7, srv.stderr()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "disconnected"
    assert "closed the connection" in summary["stop"]["reason"]
    t_end = n / RATE
    assert summary["t_end"] == pytest.approx(t_end)
    traj = read_csv(out / "trajectory.csv")
    assert traj["t"][-1] == pytest.approx(t_end) and len(traj["t"]) == n + 1
    link = json.loads((out / "px4.json").read_text())
    assert link["actuator_applied"] == n and link["bytes_dropped"] == 0
    assert link["sent"]["HIL_SENSOR"] == n + 1
    assert "disconnected" in srv.stderr()


# --- the IMU against an independent computation -------------------------------------------------


def rotors_of(path: Path) -> list[dict]:
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    return tomllib.loads(path.read_text())["rotors"]


def euler_to_r(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = map(float, (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)))
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])


def test_imu_equals_the_simulation_to_float32(cli, tmp_path):
    """HIL_SENSOR's specific force and gyro (noise off) against the state in trajectory.csv: the gyro
    is the body rates in FRD; the accelerometer is R^T (p_ddot - g0) at the base origin, p_ddot from
    Pinocchio's ABA (free-flyer root, the same URDF) with the rotor wrench summed here from the
    scenario's rotor table, the joint efforts and the URDF damping, at the rows' state and the input
    held over the period that just ended."""
    pin = pytest.importorskip("pinocchio")
    scn = scenario(tmp_path, 1.0)
    out = tmp_path / "out"
    srv = Server(cli, scn, out, "--no-noise", "--no-ground-hold", "--timeout", "5")
    px4 = StandIn(srv.port)
    rng = random.Random(3)
    imu = {}
    for k in range(120):
        s = by_type(px4.sample(), "HIL_SENSOR")[0]
        imu[s.time_usec] = (np.array([s.xacc, s.yacc, s.zacc], dtype=np.float32), np.array([s.xgyro, s.ygyro, s.zgyro], dtype=np.float32))
        # uneven commands: the base tumbles and accelerates, every term of the dynamics is exercised
        px4.actuators([HOVER_U * (1 + 0.3 * rng.uniform(-1, 1)) for _ in range(6)])
    px4.sample()
    px4.close()
    assert srv.wait() == 7
    traj = read_csv(out / "trajectory.csv")
    rotors = rotors_of(scn)
    model = pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())
    data = model.createData()
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    joints = [h[len("q_"):] for h in traj if h.startswith("q_") and not h.startswith(("q_ref_", "q_meas_"))]
    worst_acc = worst_gyro = 0.0
    checked = 0
    for k in range(1, len(traj["t"])):
        t_us = EPOCH_US + round(traj["t"][k] * 1e6)
        if t_us not in imu:
            continue
        acc, gyro = imu[t_us]
        r = euler_to_r(traj["roll"][k], traj["pitch"][k], traj["yaw"][k])
        omega = np.array([traj["omega_x"][k], traj["omega_y"][k], traj["omega_z"][k]])
        p_dot = np.array([traj["x_dot"][k], traj["y_dot"][k], traj["z_dot"][k]])
        quat = pin.Quaternion(r)
        q = np.concatenate([[traj["x"][k], traj["y"][k], traj["z"][k]], quat.coeffs(), [traj["q_" + j][k] for j in joints]])
        qd = np.array([traj["qd_" + j][k] for j in joints])
        v = np.concatenate([r.T @ p_dot, omega, qd])
        # the input held over [t_{k-1}, t_k]: the previous row's thrusts and efforts
        f, n = np.zeros(3), np.zeros(3)
        for i, rot in enumerate(rotors):
            thrust = traj[f"thrust_{i + 1}"][k - 1]
            a = np.array(rot.get("axis", [0.0, 0.0, 1.0]))
            a = a / np.linalg.norm(a)
            pos = np.array(rot["position"])
            f += thrust * a
            n += np.cross(pos, thrust * a) - rot["spin"] * rot["drag"] * thrust * a
        tau_j = np.array([traj["tau_" + j][k - 1] for j in joints]) - model.damping[6:] * qd
        tau = np.concatenate([f, n, tau_j])
        a = pin.aba(model, data, q, v, tau)
        vb, vb_dot = v[:3], a[:3]
        specific = vb_dot + np.cross(omega, vb) - r.T @ np.array([0.0, 0.0, -9.81])
        want_acc = (FLU_TO_FRD @ specific).astype(np.float32)
        want_gyro = (FLU_TO_FRD @ omega).astype(np.float32)
        # one float32 unit in the last place: the wire's rounding of two f64 values ~1e-14 apart
        ulp = np.spacing(np.abs(want_acc))
        assert np.all(np.abs(acc - want_acc) <= ulp), (k, acc, want_acc)
        assert np.array_equal(gyro, want_gyro), (k, gyro, want_gyro)
        worst_acc = max(worst_acc, float(np.max(np.abs(acc - want_acc) / ulp)))
        worst_gyro = max(worst_gyro, float(np.max(np.abs(gyro - want_gyro))))
        checked += 1
    assert checked >= 100
    tumble = float(np.max(np.abs(traj["roll"])) + np.max(np.abs(traj["pitch"])))
    assert tumble > 0.05, "the commands must tilt the base for the check to mean something"
    print(f"\nIMU vs Pinocchio: {checked} samples, accelerometer within {worst_acc:.0f} float32 ulp, gyro max diff {worst_gyro}")


# --- a hover flown through the protocol ---------------------------------------------------------


def total_mass(urdf: Path) -> float:
    return sum(float(m.get("value")) for m in ET.parse(urdf).getroot().iter("mass"))


def vee(m):
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def quat_to_r(w, x, y, z):
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_a_stand_in_loop_hovers_the_hexacopter_through_the_protocol(cli, tmp_path):
    """A PX4-like cascade in the stand-in, on the wire's messages only: position from
    HIL_STATE_QUATERNION's lat/lon/alt and velocity, attitude from its quaternion, body rates from
    HIL_SENSOR's gyro (noise on, seed 0); a PID on position gives the thrust vector, a PD on SO(3)
    the moments; allocation by the pseudo-inverse of the rotor table in FRD; u = sqrt(T / T_max)
    (the quadratic curve). The arm sweeps its joints under the scenario's joint law meanwhile."""
    duration = 4.0
    scn = scenario(tmp_path, duration)
    out = tmp_path / "out"
    srv = Server(cli, scn, out, "--state-rate", str(RATE), "--timeout", "5")
    px4 = StandIn(srv.port)
    rotors = rotors_of(scn)
    mass, g, t_max = total_mass(URDF), 9.81, 10.0
    # allocation rows [collective thrust along -z_frd; moments FRD] per rotor
    cols = []
    for rot in rotors:
        a = FLU_TO_FRD @ np.array(rot.get("axis", [0.0, 0.0, 1.0]))
        r = FLU_TO_FRD @ np.array(rot["position"])
        moment = np.cross(r, a) - rot["spin"] * rot["drag"] * a
        cols.append(np.concatenate([[-a[2]], moment]))
    mix = np.linalg.pinv(np.array(cols).T)
    lat0 = lon0 = alt0 = None
    r_earth = 6378137.0
    errors = []
    state = None
    integral = np.zeros(3)
    steps = int(duration * RATE)
    for k in range(steps):
        msgs = px4.sample()
        sensor = by_type(msgs, "HIL_SENSOR")[0]
        st = by_type(msgs, "HIL_STATE_QUATERNION")
        if st:
            state = st[0]
        if lat0 is None:
            lat0, lon0, alt0 = state.lat, state.lon, state.alt
        north = math.radians((state.lat - lat0) * 1e-7) * r_earth
        east = math.radians((state.lon - lon0) * 1e-7) * r_earth * math.cos(math.radians(lat0 * 1e-7))
        down = -(state.alt - alt0) * 1e-3
        p = np.array([north, east, down])
        v = np.array([state.vx, state.vy, state.vz]) * 1e-2
        errors.append(float(np.linalg.norm(p)))
        R = quat_to_r(*state.attitude_quaternion)
        w = np.array([sensor.xgyro, sensor.ygyro, sensor.zgyro])
        # position PID (NED), thrust vector against gravity (+z down)
        integral += p / RATE
        a_des = -6.0 * p - 4.0 * v - 4.0 * integral
        F = mass * (a_des - np.array([0.0, 0.0, g]))
        b3 = -F / np.linalg.norm(F)  # desired body z (down)
        collective = float(F @ (-R[:, 2]))  # the thrust vector along the body up axis (-z_frd)
        heading = np.array([0.0, 1.0, 0.0])  # keep the initial heading: nose east (aeroarm's yaw 0)
        b2 = np.cross(b3, heading)
        b2 /= np.linalg.norm(b2)
        Rd = np.column_stack([np.cross(b2, b3), b2, b3])
        e_r = 0.5 * vee(Rd.T @ R - R.T @ Rd)
        moments = -4.0 * e_r - 0.6 * w
        thrust = np.clip(mix @ np.concatenate([[collective], moments]), 0.0, t_max)
        px4.actuators(np.sqrt(thrust / t_max))
    # the last actuator message brought the run to its duration: it ends without another sample
    px4.close()
    rc = srv.wait()
    assert rc == 0, srv.stderr()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok"
    traj = read_csv(out / "trajectory.csv")
    p0 = np.array([0.0, 0.0, 1.0])
    dev = np.linalg.norm(np.column_stack([traj["x"], traj["y"], traj["z"]]) - p0, axis=1)
    arm = float(np.max(np.abs(traj["q_flying_arm_3__j_base_link_link_1"])))
    tilt = float(np.max(np.hypot(traj["roll"], traj["pitch"])))
    print(
        f"\nhover through the protocol, {duration} s at {RATE:.0f} Hz, arm sweeping (joint 1 up to {arm:.2f} rad): "
        f"max |p - p0| {dev.max() * 1000:.1f} mm, RMS {np.sqrt(np.mean(dev**2)) * 1000:.1f} mm, "
        f"final {dev[-1] * 1000:.1f} mm, max tilt {tilt:.3f} rad"
    )
    assert arm > 0.5, "the arm must sweep while the base hovers"
    assert dev.max() < 0.2 and tilt < 0.2
    assert px4.bad == 0


# --- bad peers ----------------------------------------------------------------------------------


def test_bad_peers_are_counted_never_fatal(cli, tmp_path):
    """Malformed bytes, wrong message types and a flood are counted in px4.json and the lockstep goes
    on; wrong types never advance time."""
    scn = scenario(tmp_path, 0.2)
    out = tmp_path / "out"
    srv = Server(cli, scn, out, "--no-noise", "--no-ground-hold", "--timeout", "5")
    px4 = StandIn(srv.port)
    px4.sample()
    # wrong types: heartbeat, a HIL_SENSOR sent the wrong way, a command; time does not move
    px4.send(px4.mav.heartbeat_encode(2, 12, 0, 0, 0))
    px4.send(px4.mav.hil_sensor_encode(5, *([0.0] * 13), 0))
    px4.send(px4.mav.command_long_encode(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
    assert px4.poll(0.3) == []
    # malformed bytes (seeded garbage with MAVLink markers in it, then zeros that complete any
    # frame the garbage started, so that it is rejected), then a valid message
    rng = random.Random(11)
    garbage = bytes(rng.choice([0xFD, 0xFE, rng.randrange(256)]) for _ in range(3000)) + bytes(300)
    px4.sock.sendall(garbage)
    px4.actuators([HOVER_U] * 6)
    s1 = by_type(px4.sample(), "HIL_SENSOR")[0]
    assert s1.time_usec == EPOCH_US + 2000
    # a flood of heartbeats in one burst, then the lockstep goes on
    hb = px4.mav.heartbeat_encode(2, 12, 0, 0, 0).pack(px4.mav)
    px4.sock.sendall(hb * 20_000)
    px4.actuators([HOVER_U] * 6)
    s2 = by_type(px4.sample(), "HIL_SENSOR")[0]
    assert s2.time_usec == EPOCH_US + 4000
    # a flood of actuator messages without reading: the run goes to its end (0.2 s = 100 periods)
    for _ in range(500):
        px4.actuators([HOVER_U] * 6)
    rc = srv.wait()
    assert rc == 0, srv.stderr()
    link = json.loads((out / "px4.json").read_text())
    assert link["received"]["HEARTBEAT"] == 20_001
    assert link["received"]["HIL_SENSOR"] == 1 and link["received"]["COMMAND_LONG"] == 1
    assert link["ignored"] == 20_003
    assert link["bytes_dropped"] == len(garbage), link
    assert link["actuator_applied"] == 100
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok"
    assert len(read_csv(out / "trajectory.csv")["t"]) == 101
    print(f"\nbad peers: {link['bytes_dropped']} malformed bytes dropped, {link['ignored']} messages ignored, run ok")


def test_silent_peer_and_no_peer_end_as_disconnected(cli, tmp_path):
    scn = scenario(tmp_path, 1.0)
    # a peer that connects, reads, and never answers
    out = tmp_path / "silent"
    srv = Server(cli, scn, out, "--timeout", "0.5")
    px4 = StandIn(srv.port)
    px4.sample()
    started = time.monotonic()
    rc = srv.wait(timeout=20)
    waited = time.monotonic() - started
    assert rc == 7 and 0.3 < waited < 10
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "disconnected" and "--timeout" in s["stop"]["reason"] and s["t_end"] == 0.0
    assert len(read_csv(out / "trajectory.csv")["t"]) == 1
    px4.close()
    # nobody connects
    out = tmp_path / "nobody"
    srv = Server(cli, scn, out, "--connect-timeout", "0.3")
    assert srv.wait(timeout=20) == 7
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "disconnected" and "no PX4 connected" in s["stop"]["reason"]


def test_a_peer_that_stops_reading_ends_the_run_within_the_timeout(cli, tmp_path):
    """A stand-in that connects with a small receive buffer and sends actuator messages as fast as
    it can without ever reading: the server's writes fill the socket buffers and block; after
    `--timeout` the run ends as `disconnected` ("stopped reading"), trajectory.csv and px4.json
    written, the process gone within 5 s of the peer's last send (a blocked send of 3 s)."""
    scn = scenario(tmp_path, 600.0, "stopped_reading")
    out = tmp_path / "out"
    srv = Server(cli, scn, out, "--no-noise", "--timeout", "1.0")
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.settimeout(10)
    sock.connect(("127.0.0.1", srv.port))
    mav = common.MAVLink(None, srcSystem=1, srcComponent=1)
    # below the weight: the ground hold keeps the base (the arm sweeps), the run cannot stop
    frame = mav.hil_actuator_controls_encode(0, [0.3] * 6 + [0.0] * 10, ARMED, 0).pack(mav)
    burst = frame * 100
    # each burst's send is bounded; a slow server (window updates come in 64 KiB steps) is not
    # one that stopped reading, a blocked server ends within its 1 s and resets our sends
    sock.settimeout(3.0)
    sent, deadline = 0, time.monotonic() + 120
    while time.monotonic() < deadline:
        try:
            sock.sendall(burst)
            sent += len(burst)
        except (socket.timeout, BlockingIOError, ConnectionError):
            break  # the server no longer reads (blocked writing to us, or gone)
    blocked_at = time.monotonic()
    assert blocked_at < deadline, "the server kept reading for two minutes"
    rc = srv.wait(timeout=30)
    ended = time.monotonic() - blocked_at
    sock.close()
    assert rc == 7, srv.stderr()
    assert ended < 5.0, f"the run ended {ended:.1f} s after the peer's sends blocked"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "disconnected"
    assert "stopped reading" in summary["stop"]["reason"] and "--timeout" in summary["stop"]["reason"]
    link = json.loads((out / "px4.json").read_text())
    assert "stopped reading" in link["end"]
    traj = read_csv(out / "trajectory.csv")
    n = link["actuator_applied"]
    assert n > 100 and len(traj["t"]) == n + 1 and traj["t"][-1] == pytest.approx(n / RATE)
    assert summary["t_end"] == pytest.approx(n / RATE)
    print(
        f"\npx4.stopped_reading: {n} periods before the writes blocked, {sent} bytes sent by the peer, "
        f"ended {ended:.2f} s after the peer's sends blocked (--timeout 1.0)"
    )


def test_a_run_the_vehicle_stops_ends_the_link(cli, tmp_path):
    """Hover thrust on every rotor without a ground hold while the arm sweeps: the vehicle tilts
    past `max_tilt` at t = 0.632 s and the run stops as `limit` (exit 5). The session ends there:
    the server closes the connection, the actuator messages sent after the stop are not applied
    (px4.json counts exactly the periods simulated), trajectory.csv ends at the stop. (Before,
    the lockstep went on "applying" messages to the stopped run until PX4 went away.)"""
    scn = scenario(tmp_path, 600.0, "tilts")
    out = tmp_path / "out"
    srv = Server(cli, scn, out, "--no-noise", "--no-ground-hold", "--timeout", "5")
    px4 = StandIn(srv.port)
    px4.sample()
    applied, closed = 0, False
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            px4.actuators([HOVER_U] * 6)
            applied += 1
            px4.sample(timeout=5)
        except (AssertionError, OSError):
            closed = True  # no further sample: the server closed the connection
            break
    rc = srv.wait(timeout=30)
    px4.close()
    assert closed and rc == 5, srv.stderr()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "limit" and "max_tilt" in summary["stop"]["reason"]
    link = json.loads((out / "px4.json").read_text())
    stop_k = round(summary["t_end"] * RATE)
    # the message of the period that began at the stop is counted, none after it
    assert link["actuator_applied"] == stop_k + 1 and applied <= stop_k + 2, (link, applied)
    assert link["end"].startswith("the run stopped (limit at t = ")
    traj = read_csv(out / "trajectory.csv")
    assert traj["t"][-1] == summary["t_end"] and len(traj["t"]) == stop_k + 1


def test_bad_arguments_exit_2_and_write_nothing(cli, tmp_path):
    scn = scenario(tmp_path, 1.0)
    cases = [
        (["--motor-map", "0,1,2"], "3 outputs for 6 rotors"),
        (["--motor-map", "0,1,2,3,4,16"], "allowed: 0 to 15"),
        (["--motor-map", "0,1,2,3,4,4"], "two rotors"),
        (["--thrust-model-factor", "1.5"], "THR_MDL_FAC"),
        (["--timeout", "0"], "--timeout"),
        (["--gps-rate", "0"], "--gps-rate"),
    ]
    for flags, words in cases:
        out = tmp_path / "never"
        p = subprocess.run([str(cli), "px4", str(scn), "--out", str(out), "--port", "0", *flags], capture_output=True, text=True, timeout=30)
        assert p.returncode == 2 and words in p.stderr, (flags, p.stderr)
        assert not out.exists()
    planar = REPO / "scenarios" / "docking.toml"
    if planar.exists():
        p = subprocess.run([str(cli), "px4", str(planar), "--out", str(tmp_path / "never"), "--port", "0"], capture_output=True, text=True, timeout=30)
        assert p.returncode == 2 and "multirotor scenario" in p.stderr
    # a port that is taken: exit 2, nothing written
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        p = subprocess.run([str(cli), "px4", str(scn), "--out", str(tmp_path / "never"), "--port", str(port)], capture_output=True, text=True, timeout=30)
        assert p.returncode == 2 and "cannot listen" in p.stderr, p.stderr
        assert not (tmp_path / "never").exists()
