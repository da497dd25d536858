"""`aeroarm run --mcap` (docs/ros2.md): trajectory.mcap read by two independent ROS 2 readers.

rosbags opens the run's directory as a rosbag2 bag (its metadata.yaml) and decodes every
message with its own copies of the standard ROS 2 definitions (Humble's typestore, not the
schemas in the file); mcap-ros2-support decodes every message with the schemas in the file; both
find one message per CSV row on every topic, and the values are the CSV's to the last bit (the
CSV's numbers round-trip: crates/io/src/float.rs). Values the messages derive from the CSV's
(the planar attitude's quaternion, the body-axes velocity, the contact force's components, the
wall frame) are checked against the formulas docs/ros2.md states, evaluated here on the CSV's
numbers with the same IEEE operations, hence again to the last bit; the transform chain, composed
here, must land on the CSV's end effector.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import read_trajectory, run_cli

rosbags = pytest.importorskip("rosbags", reason="the test extra installs rosbags")
mcap_ros2 = pytest.importorskip("mcap_ros2", reason="the test extra installs mcap-ros2-support")

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)

TOPICS = {
    "/odom": "nav_msgs/msg/Odometry",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/aeroarm/contact_wrench": "geometry_msgs/msg/WrenchStamped",
    "/aeroarm/contact_wrench_wall": "geometry_msgs/msg/WrenchStamped",
    "/aeroarm/reference": "sensor_msgs/msg/JointState",
    "/aeroarm/input": "sensor_msgs/msg/JointState",
}

# (scenario, 3-D?): a planar wall with friction and wind, a 3-D yawed wall (the wall frame is not
# the axes), a 3-D slide with friction in both tangent directions and d_l, a planar run without a
# wall (no wall transform, NaN normal)
CASES = [
    ("scenarios/docking_windy_friction.toml", False),
    ("scenarios/3d/docking_yawed_wall.toml", True),
    ("scenarios/3d/push_slide_3d.toml", True),
    ("scenarios/hover.toml", False),
]
# which of them push on the wall, and which slide on it with friction (so those terms are exercised)
IN_CONTACT = {"docking_windy_friction", "docking_yawed_wall", "push_slide_3d"}
SLIDING = {"docking_windy_friction", "push_slide_3d"}


def bits(a, b) -> bool:
    """Equal to the last bit (any NaN equal to any NaN; -0.0 is not 0.0), elementwise."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        return False
    return bool(np.all((a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))))


def rotate_inverse(q, v):
    """R^T v for q = [x, y, z, w], the operations of crates/io/src/ros2/mod.rs in its order."""
    x, y, z, w = q
    r00 = 1.0 - 2.0 * (y * y + z * z)
    r01 = 2.0 * (x * y - w * z)
    r02 = 2.0 * (x * z + w * y)
    r10 = 2.0 * (x * y + w * z)
    r11 = 1.0 - 2.0 * (x * x + z * z)
    r12 = 2.0 * (y * z - w * x)
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    return [
        r00 * v[0] + r10 * v[1] + r20 * v[2],
        r01 * v[0] + r11 * v[1] + r21 * v[2],
        r02 * v[0] + r12 * v[1] + r22 * v[2],
    ]


def rotation(q) -> np.ndarray:
    """The rotation matrix of q = [x, y, z, w] (for composing the transform chain)."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def wall_axes(n):
    """docs/ros2.md's wall frame: x = n, y = (e_z x n)/|e_z x n| (e_y for a level wall), z = x cross y."""
    cx, cy = -n[1], n[0]
    s = math.sqrt(cx * cx + cy * cy)
    y = [cx / s, cy / s, 0.0] if s > 1e-9 else [0.0, 1.0, 0.0]
    z = [n[1] * y[2] - n[2] * y[1], n[2] * y[0] - n[0] * y[2], n[0] * y[1] - n[1] * y[0]]
    return n, y, z


class Expected:
    """What each topic must carry at CSV row i, from the CSV's columns."""

    def __init__(self, csv: dict, spatial: bool):
        self.c, self.spatial = csv, spatial
        self.joints = ["d_m", "d_l", "d_e"] if spatial else ["d_m", "d_e"]
        self.effort = ["f_m", "f_l", "f_e"] if spatial else ["f_m", "f_e"]
        self.reference = (
            ["x_ref", "y_ref", "z_ref", "yaw_ref", "d_m_ref", "d_l_ref", "d_e_ref", "f_c_ref"]
            if spatial
            else ["x_ref", "y_ref", "d_m_ref", "d_e_ref", "f_c_ref"]
        )
        self.input = ["T", "F_x", "F_y", "tau_z", "f_m", "f_l", "f_e"] if spatial else ["T", "F", "f_m", "f_e"]

    def v(self, name, i):
        return float(self.c[name][i])

    def pose(self, i):
        v = self.v
        if self.spatial:
            return [v("x", i), v("y", i), v("z", i)], [v("qx", i), v("qy", i), v("qz", i), v("qw", i)]
        half = -0.5 * v("theta", i)  # pitch = -theta about y
        return [v("x", i), 0.0, v("y", i)], [0.0, math.sin(half), 0.0, math.cos(half)]

    def twist(self, i):
        v = self.v
        _, q = self.pose(i)
        if self.spatial:
            vel = [v("x_dot", i), v("y_dot", i), v("z_dot", i)]
            return rotate_inverse(q, vel), [v("omega_x", i), v("omega_y", i), v("omega_z", i)]
        return rotate_inverse(q, [v("x_dot", i), 0.0, v("y_dot", i)]), [0.0, -v("theta_dot", i), 0.0]

    def contact(self, i):
        v = self.v
        if self.spatial:
            n = [v("wall_normal_x", i), v("wall_normal_y", i), v("wall_normal_z", i)]
            point = [v("wall_point_x", i), v("wall_point_y", i), v("wall_point_z", i)]
            ft = [v("f_t_x", i), v("f_t_y", i), v("f_t_z", i)]
        else:
            wx = v("wall_x", i)
            n = [math.nan] * 3 if math.isnan(wx) else [-1.0, 0.0, 0.0]
            point, ft = [wx, 0.0, 0.0], [0.0, 0.0, v("f_t", i)]
        return n, point, v("f_c", i), ft

    def wrench_world(self, i):
        n, _, fc, ft = self.contact(i)
        if any(math.isnan(x) for x in n):
            return ft
        return [fc * n[k] + ft[k] for k in range(3)]

    def wrench_wall(self, i):
        n, _, fc, ft = self.contact(i)
        if any(math.isnan(x) for x in n):
            return [fc, 0.0, 0.0]
        _, y, z = wall_axes(n)
        return [fc, y[0] * ft[0] + y[1] * ft[1] + y[2] * ft[2], z[0] * ft[0] + z[1] * ft[1] + z[2] * ft[2]]


def vec(m) -> list:
    return [m.x, m.y, m.z]


def quat(m) -> list:
    return [m.x, m.y, m.z, m.w]


def check_message(topic: str, m, e: Expected, i: int, mount) -> None:
    """Message `m` of `topic` against CSV row i."""
    ns = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec if topic != "/tf" else None
    if ns is not None:
        assert ns == round(e.v("t", i) * 1e9), (topic, i)
    where = f"{topic} row {i}"
    if topic == "/odom":
        p, q = e.pose(i)
        lin, ang = e.twist(i)
        assert (m.header.frame_id, m.child_frame_id) == ("world", "base_link")
        assert bits(vec(m.pose.pose.position), p), where
        assert bits(quat(m.pose.pose.orientation), q), where
        assert bits(vec(m.twist.twist.linear), lin), where
        assert bits(vec(m.twist.twist.angular), ang), where
        assert not np.any(m.pose.covariance) and not np.any(m.twist.covariance)
    elif topic == "/joint_states":
        assert list(m.name) == e.joints
        assert bits(m.position, [e.v(j, i) for j in e.joints]), where
        assert bits(m.velocity, [e.v(j + "_dot", i) for j in e.joints]), where
        assert bits(m.effort, [e.v(f, i) for f in e.effort]), where
    elif topic in ("/aeroarm/reference", "/aeroarm/input"):
        names = e.reference if topic == "/aeroarm/reference" else e.input
        assert list(m.name) == names
        assert bits(m.position, [e.v(k, i) for k in names]), where
        assert len(m.velocity) == 0 and len(m.effort) == 0
    elif topic == "/aeroarm/contact_wrench":
        assert m.header.frame_id == "world"
        assert bits(vec(m.wrench.force), e.wrench_world(i)), where
        assert bits(vec(m.wrench.torque), [0.0, 0.0, 0.0]), where
    elif topic == "/aeroarm/contact_wrench_wall":
        assert m.header.frame_id == "wall"
        assert bits(vec(m.wrench.force), e.wrench_wall(i)), where
    elif topic == "/tf":
        check_tf(m, e, i, mount)
    else:
        raise AssertionError(topic)


def check_tf(m, e: Expected, i: int, mount) -> None:
    """world -> base_link -> arm_mount -> arm_<joint>... -> effector, and world -> wall."""
    tfs = {(t.header.frame_id, t.child_frame_id): t for t in m.transforms}
    for t in m.transforms:
        assert t.header.stamp.sec * 10**9 + t.header.stamp.nanosec == round(e.v("t", i) * 1e9)
    chain = ["world", "base_link", "arm_mount", *[f"arm_{j}" for j in e.joints], "effector"]
    p, q = e.pose(i)
    base = tfs[("world", "base_link")].transform
    assert bits(vec(base.translation), p) and bits(quat(base.rotation), q)
    assert bits(vec(tfs[("base_link", "arm_mount")].transform.translation), mount)
    for j, parent in zip(e.joints, chain[2:]):
        t = tfs[(parent, f"arm_{j}")].transform
        assert bits(quat(t.rotation), [0.0, 0.0, 0.0, 1.0])
        assert bits(vec(t.translation), [a * e.v(j, i) for a in AXES[j]]), (j, i)
    # compose the chain: it must end on the CSV's effector
    pos, rot = np.zeros(3), np.eye(3)
    for parent, child in zip(chain, chain[1:]):
        t = tfs[(parent, child)].transform
        pos = pos + rot @ np.array(vec(t.translation))
        rot = rot @ rotation(quat(t.rotation))
    eff = [e.v("x_e", i), e.v("y_e", i), e.v("z_e", i)] if e.spatial else [e.v("x_e", i), 0.0, e.v("y_e", i)]
    assert np.allclose(pos, eff, rtol=0, atol=1e-12), (i, pos, eff)
    n, point, _, _ = e.contact(i)
    if any(math.isnan(x) for x in n):
        assert ("world", "wall") not in tfs
        assert len(tfs) == len(chain) - 1
    else:
        wall = tfs[("world", "wall")].transform
        assert bits(vec(wall.translation), point)
        r = rotation(quat(wall.rotation))
        for k, axis in enumerate(wall_axes(n)):
            assert np.allclose(r[:, k], axis, rtol=0, atol=1e-14)


def decoded(path: Path):
    """(topic, schema, channel, message, decoded message) of every message, with mcap-ros2-support's
    decoder (the schemas in the file)."""
    with open(path, "rb") as f:
        for schema, channel, message, ros_msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            yield channel.topic, schema, channel, message, ros_msg


def run_with_mcap(cli: Path, scenario: Path, out: Path) -> dict:
    """Run a shipped scenario with `--mcap`, its rows at 10 Hz (the whole run, fewer rows to decode
    in Python: every contact phase is still in it)."""
    text, n = re.subn(r"(?m)^output_rate = .*$", "output_rate = 10.0", scenario.read_text())
    assert n == 1, scenario
    copy = out.parent / scenario.name
    copy.write_text(text)
    run_cli(cli, "run", copy, "--out", out, "--mcap", "--no-plots", "--no-view", "-q")
    return read_trajectory(out / "trajectory.csv")


def mount_of(out: Path) -> list:
    """base_link -> arm_mount: [r, 0, -h] (summary.json's geometry)."""
    g = json.loads((out / "summary.json").read_text())["geometry"]
    return [g["r"], 0.0, 0.0 - g["h"]]


AXES = {"d_m": [0.0, 0.0, 1.0], "d_l": [0.0, 1.0, 0.0], "d_e": [1.0, 0.0, 0.0]}


@pytest.mark.parametrize("scenario,spatial", CASES, ids=[Path(c[0]).stem for c in CASES])
def test_every_message_decodes_as_standard_ros2_and_equals_the_csv(cli, repo, tmp_path, scenario, spatial):
    out = tmp_path / "run"
    csv = run_with_mcap(cli, repo / scenario, out)
    rows = len(csv["t"])
    e = Expected(csv, spatial)
    mount = mount_of(out)
    stem = Path(scenario).stem
    assert (csv["f_c"] > 0).any() == (stem in IN_CONTACT)
    friction = [csv["f_t_y"], csv["f_t_z"]] if spatial else [csv["f_t"]]
    assert all((f != 0).any() for f in friction) == (stem in SLIDING)
    assert np.isnan(csv["wall_normal_x" if spatial else "wall_x"]).all() == (stem == "hover")

    # rosbags opens the directory as a rosbag2 bag (metadata.yaml) and decodes with its own
    # (Humble's) definitions
    with Reader(out) as bag:
        assert {c.topic: c.msgtype for c in bag.connections} == TOPICS
        assert all(c.msgcount == rows for c in bag.connections)
        assert bag.message_count == rows * len(TOPICS)
        for c in bag.connections:
            # the schema in the file is the standard definition, field for field
            types = get_types_from_msg(c.msgdef.data, c.msgtype)
            for name, fields in types.items():
                assert fields == TYPESTORE.fielddefs[name], name
        seen = {t: 0 for t in TOPICS}
        last_ns = {t: -1 for t in TOPICS}
        for conn, ns, raw in bag.messages():
            i = seen[conn.topic]
            assert ns == round(e.v("t", i) * 1e9) and ns > last_ns[conn.topic]
            m = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
            check_message(conn.topic, m, e, i, mount)
            seen[conn.topic], last_ns[conn.topic] = i + 1, ns
        assert seen == {t: rows for t in TOPICS}

    # the high-level reader too
    with AnyReader([out], default_typestore=TYPESTORE) as r:
        assert sum(1 for _ in r.messages()) == rows * len(TOPICS)

    # mcap-ros2-support decodes with the schemas in the file: the same values
    seen = {t: 0 for t in TOPICS}
    for topic, schema, channel, _, ros_msg in decoded(out / "trajectory.mcap"):
        assert schema.name == TOPICS[topic] and schema.encoding == "ros2msg"
        assert channel.message_encoding == "cdr"
        check_message(topic, ros_msg, e, seen[topic], mount)
        seen[topic] += 1
    assert seen == {t: rows for t in TOPICS}


def test_the_scenario_key_asks_for_it_and_a_plain_run_writes_none(cli, repo, tmp_path):
    text = (repo / "scenarios/hover.toml").read_text()
    (tmp_path / "plain.toml").write_text(text)
    (tmp_path / "keyed.toml").write_text(text + "\n[output]\nmcap = true\n")
    run_cli(cli, "run", tmp_path / "plain.toml", "--out", tmp_path / "plain", "--no-plots", "--no-view", "-q")
    assert not (tmp_path / "plain" / "trajectory.mcap").exists()
    assert not (tmp_path / "plain" / "metadata.yaml").exists()
    run_cli(cli, "run", tmp_path / "keyed.toml", "--out", tmp_path / "keyed", "--no-plots", "--no-view", "-q")
    rows = len(read_trajectory(tmp_path / "keyed" / "trajectory.csv")["t"])
    with Reader(tmp_path / "keyed") as bag:
        assert bag.message_count == rows * len(TOPICS)
    # a new run without it into the same directory removes the old bag with the old CSV
    run_cli(cli, "run", tmp_path / "plain.toml", "--out", tmp_path / "keyed", "--no-plots", "--no-view", "-q")
    assert not (tmp_path / "keyed" / "trajectory.mcap").exists()
    assert not (tmp_path / "keyed" / "metadata.yaml").exists()
    # a wrong value names the key
    (tmp_path / "bad.toml").write_text(text + "\n[output]\nmcap = 1\n")
    p = run_cli(cli, "validate", tmp_path / "bad.toml", check=False)
    assert p.returncode == 2 and "mcap" in p.stderr, p.stderr


@pytest.mark.skipif(os.name != "posix", reason="SIGINT")
def test_an_interrupted_run_keeps_in_the_mcap_what_the_csv_keeps(cli, tmp_path):
    (tmp_path / "long.toml").write_text("duration = 3000.0\n[sim]\noutput_rate = 50.0\n[output]\nmcap = true\n")
    out = tmp_path / "run"
    child = subprocess.Popen(
        [str(cli), "run", str(tmp_path / "long.toml"), "--out", str(out), "--no-plots", "--no-view"],
        stderr=subprocess.PIPE,
        text=True,
    )
    partial = out / "trajectory.csv.partial"
    t0 = time.time()
    while not (partial.exists() and partial.stat().st_size > 200_000):
        assert child.poll() is None and time.time() - t0 < 60
        time.sleep(0.02)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode == 130, err
    assert not (out / "trajectory.mcap").exists() and not (out / "metadata.yaml").exists()
    assert not (out / "summary.json").exists()
    lines = partial.read_text().splitlines()
    rows = len(lines) - 1
    assert rows > 100
    last_t = float(lines[-1].split(",")[0])
    # the partial MCAP was closed (summary, footer): readable, the same rows on every topic
    seen: dict = {}
    last = 0
    for topic, _, _, message, _ in decoded(out / "trajectory.mcap.partial"):
        seen[topic] = seen.get(topic, 0) + 1
        last = max(last, message.log_time)
    assert seen == {t: rows for t in TOPICS}
    assert last == round(last_t * 1e9)


def test_the_foxglove_layout_names_only_what_the_bag_has(cli, repo, tmp_path):
    """docs/foxglove/aeroarm-layout.json: every plotted message path resolves on a decoded message
    of a 3-D bag, and every frame the 3-D panel shows is in its /tf."""
    layout = json.loads((repo / "docs/foxglove/aeroarm-layout.json").read_text())
    out = tmp_path / "run"
    run_with_mcap(cli, repo / "scenarios/3d/push_slide_3d.toml", out)
    first: dict = {}
    with Reader(out) as bag:
        for conn, _, raw in bag.messages():
            first.setdefault(conn.topic, TYPESTORE.deserialize_cdr(raw, conn.msgtype))
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    assert len(paths) >= 7
    for path in paths:
        topic = max((t for t in TOPICS if path.startswith(t + ".")), key=len)
        value = first[topic]
        for part in path[len(topic) + 1 :].split("."):
            name, _, index = part.partition("[")
            value = getattr(value, name)
            if index:
                value = value[int(index.rstrip("]"))]
        assert isinstance(value, float), path
    frames = {t.child_frame_id for t in first["/tf"].transforms} | {"world"}
    shown = {k.removeprefix("frame:") for k in layout["configById"]["3D!aeroarm"]["transforms"]}
    assert shown <= frames, shown - frames
    assert layout["configById"]["3D!aeroarm"]["followTf"] in frames
    assert set(layout["configById"]["3D!aeroarm"]["topics"]) <= set(TOPICS)


@pytest.mark.parametrize("scenario", ["scenarios/docking_windy_friction.toml", "scenarios/3d/push_slide_3d.toml"])
def test_run_save_with_mcap_writes_the_cli_bag_byte_for_byte(cli, repo, tmp_path, scenario):
    """`aeroarm.run(...).save(dir, mcap=True)` writes trajectory.mcap and metadata.yaml with the
    CLI's writer: the same bytes as `aeroarm run --mcap` (the stamps are simulated time; nothing
    in either file depends on the wall clock), and rosbags opens the directory."""
    import aeroarm

    text, n = re.subn(r"(?m)^output_rate = .*$", "output_rate = 10.0", (repo / scenario).read_text())
    assert n == 1
    copy = tmp_path / Path(scenario).name
    copy.write_text(text)
    run_cli(cli, "run", copy, "--out", tmp_path / "cli", "--mcap", "--no-plots", "--no-view", "-q")
    run = aeroarm.run(copy)
    d = run.save(tmp_path / "py", mcap=True)
    for name in ("trajectory.csv", "trajectory.mcap", "metadata.yaml"):
        assert (d / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    with Reader(d) as bag:
        assert bag.message_count == len(run) * len(TOPICS)
    # default: as the scenario's [output] mcap says (here nothing); a save without it removes the old bag
    run.save(d)
    assert not (d / "trajectory.mcap").exists() and not (d / "metadata.yaml").exists()
    keyed = aeroarm.Scenario.from_toml(text + "\n[output]\nmcap = true\n", origin=str(copy))
    aeroarm.run(keyed).save(tmp_path / "keyed")
    assert (tmp_path / "keyed" / "trajectory.mcap").read_bytes() == (tmp_path / "cli" / "trajectory.mcap").read_bytes()
    aeroarm.run(keyed).save(tmp_path / "unkeyed", mcap=False)
    assert not (tmp_path / "unkeyed" / "trajectory.mcap").exists()
    with pytest.raises(TypeError, match="mcap"):
        run.save(tmp_path / "bad", mcap="yes")


def quat_zyx(roll, pitch, yaw):
    """[x, y, z, w] of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return [sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy]


def same_rotation(a, b, tol=1e-9) -> bool:
    """Two unit quaternions [x, y, z, w] of the same rotation (q and -q)."""
    d = abs(float(np.dot(a, b)))
    return abs(d - 1.0) < tol


def test_a_multirotor_run_decodes_as_standard_ros2_and_equals_the_csv(cli, repo, tmp_path):
    """The multirotor's messages: /joint_states with the URDF's joint names and the CSV's q, qd,
    tau to the last bit; /odom at the CSV's base position (the attitude the CSV's Euler angles');
    /tf world -> base_link -> every link -> effector, composed here, landing on the CSV's effector
    point; the contact wrench f_c n on the CSV's f_c; the named references and inputs the very
    CSV columns."""
    src = repo / "scenarios/multirotor/docking_wall.toml"
    text, n = re.subn(r"(?m)^output_rate = .*$", "output_rate = 20.0", src.read_text())
    text, k = re.subn(r'(?m)^urdf = "\.\./\.\./models/', f'urdf = "{repo}/models/', text)
    assert n == 1 and k == 1
    copy = tmp_path / src.name
    copy.write_text(text)
    out = tmp_path / "run"
    run_cli(cli, "run", copy, "--out", out, "--mcap", "--no-plots", "--no-view", "-q")
    csv = read_trajectory(out / "trajectory.csv")
    summary = json.loads((out / "summary.json").read_text())
    joints = summary["multirotor"]["joints"]
    normal = summary["geometry"]["wall_normal"]
    rows = len(csv["t"])
    assert (csv["f_c"] > 0).any(), "the run pushes on the wall"

    def check(topic, m, i):
        if topic == "/joint_states":
            assert list(m.name) == joints
            assert bits(m.position, [csv["q_" + j][i] for j in joints])
            assert bits(m.velocity, [csv["qd_" + j][i] for j in joints])
            assert bits(m.effort, [csv["tau_" + j][i] for j in joints])
        elif topic == "/odom":
            p = m.pose.pose.position
            assert bits([p.x, p.y, p.z], [csv["x"][i], csv["y"][i], csv["z"][i]])
            o = m.pose.pose.orientation
            assert same_rotation([o.x, o.y, o.z, o.w], quat_zyx(csv["roll"][i], csv["pitch"][i], csv["yaw"][i]))
            w = m.twist.twist.angular
            assert bits([w.x, w.y, w.z], [csv["omega_x"][i], csv["omega_y"][i], csv["omega_z"][i]])
        elif topic == "/tf":
            poses = {t.child_frame_id: (t.header.frame_id, t.transform) for t in m.transforms}
            assert poses["base_link"][0] == "world"

            def world(frame):
                """The frame's pose in world, composed down the tree: (R, p)."""
                parent, t = poses[frame]
                r = rotation([t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w])
                p = np.array([t.translation.x, t.translation.y, t.translation.z])
                if parent == "world":
                    return r, p
                rp, pp = world(parent)
                return rp @ r, pp + rp @ p

            _, pe = world("effector")
            assert np.allclose(pe, [csv["x_e"][i], csv["y_e"][i], csv["z_e"][i]], rtol=0, atol=1e-9), (pe, i)
            links = {c for c, (parent, _) in poses.items() if parent == "base_link"}
            assert len(links) >= len(joints) + 1, links
            assert "wall" in poses
        elif topic == "/aeroarm/contact_wrench":
            f = m.wrench.force
            assert np.allclose([f.x, f.y, f.z], [csv["f_c"][i] * c for c in normal], rtol=0, atol=1e-12)
        elif topic == "/aeroarm/contact_wrench_wall":
            assert bits(m.wrench.force.x, csv["f_c"][i])
        elif topic in ("/aeroarm/reference", "/aeroarm/input"):
            names = list(m.name)
            prefixes = ("x_ref", "y_ref", "z_ref", "yaw_ref", "q_ref_") if topic == "/aeroarm/reference" else ("thrust_", "tau_")
            assert names and all(n.startswith(prefixes) and not n.startswith("thrust_cmd") for n in names), names
            assert bits(m.position, [csv[n][i] for n in names])

    with Reader(out) as bag:
        assert {c.topic: c.msgtype for c in bag.connections} == TOPICS
        assert all(c.msgcount == rows for c in bag.connections)
        seen = {t: 0 for t in TOPICS}
        for conn, ns, raw in bag.messages():
            i = seen[conn.topic]
            assert ns == round(csv["t"][i] * 1e9)
            check(conn.topic, TYPESTORE.deserialize_cdr(raw, conn.msgtype), i)
            seen[conn.topic] += 1
        assert seen == {t: rows for t in TOPICS}
    seen = {t: 0 for t in TOPICS}
    for topic, schema, _, _, ros_msg in decoded(out / "trajectory.mcap"):
        assert schema.name == TOPICS[topic]
        check(topic, ros_msg, seen[topic])
        seen[topic] += 1
    assert seen == {t: rows for t in TOPICS}
