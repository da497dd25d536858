"""aeroarm/DockMultirotor-v0: check_env in both action modes, the native vector env equal to N
single envs bit for bit, seeding, the zero action being the scenario's law (it hovers and never
docks), a scripted set-point policy that docks, and the terminations (flip, the task's envelope)."""

from __future__ import annotations

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
import aeroarm  # noqa: E402
import aeroarm.gym  # noqa: E402
from aeroarm.gym import DockMultirotorEnv, DockMultirotorVectorEnv  # noqa: E402
from conftest import registered_with_a_native_vector_env, vector_env_equals_single_envs  # noqa: E402

ID = "aeroarm/DockMultirotor-v0"
NAMES = aeroarm.gym.observation_names_multirotor()
OBS, ACT = 32, 6  # the hexacopter's 3 joints: 16 + 2 * 3 + 10 and 3 + 3


def test_the_shipped_urdf_is_the_repositorys(repo):
    from pathlib import Path

    path = Path(aeroarm._native.shipped_urdf("hexacopter370_flying_arm_3.urdf"))
    assert path.read_bytes() == (repo / "models/hexacopter370_flying_arm_3.urdf").read_bytes()
    assert aeroarm._native.shipped_urdf("hexacopter370_flying_arm_3.urdf") == str(path)  # written once
    with pytest.raises(ValueError, match="no shipped URDF `nope.urdf`"):
        aeroarm._native.shipped_urdf("nope.urdf")


def test_sizes_and_names():
    assert len(NAMES) == OBS and NAMES[:3] == ("x", "y", "z") and NAMES[-3:] == ("f_c/10N", "contact", "t/duration")
    env = DockMultirotorEnv()
    assert env.observation_space.shape == (OBS,) and env.action_space.shape == (ACT,)
    assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32


@pytest.mark.parametrize("mode", ["residual", "raw"])
def test_check_env_passes(mode):
    from gymnasium.utils.env_checker import check_env

    env = DockMultirotorEnv(action_mode=mode, frame_skip=25)
    check_env(env, skip_render_check=True)


def test_registered_with_a_native_vector_env():
    registered_with_a_native_vector_env(ID, DockMultirotorEnv, DockMultirotorVectorEnv, 4, OBS)


def _pulled_up():
    """The base scenario with a reference that climbs 1.6 m in 4 s: the base leaves the task's
    1 m envelope at about 3 s (a terminating `limit` stop)."""
    return aeroarm.Scenario.from_toml(
        aeroarm.gym._dock_multirotor_text().replace("[initial]\n", "[reference]\nz = [[0.0, 1.0], [4.0, 2.6]]\n\n[initial]\n")
    )


@pytest.mark.parametrize("mode,pulled", [("residual", False), ("raw", False), ("residual", True)])
def test_the_vector_env_equals_n_single_envs(mode, pulled):
    # random actions: the episodes end at 5 s (25 steps of 0.2 s), or (pulled) by the task's
    # envelope; the batch must equal the single envs across the resets, bit for bit
    n, terms = 4, 0
    kw = dict(action_mode=mode, frame_skip=100)
    if pulled:
        kw["scenario"] = _pulled_up()

    def each(i, vinfo, info, r, te):
        nonlocal terms
        assert vinfo["status"][i] == info["status"] and vinfo["t"][i] == info["t"]
        if te:
            assert pulled and info["status"] == "limit" and r < -9.0
            terms += 1

    ends = vector_env_equals_single_envs(ID, n, 99, 60, 3, each=each, **kw)
    assert ends >= n and (terms >= n if pulled else terms == 0)


def test_seeding_and_the_drawn_wall():
    e1, e2 = DockMultirotorEnv(), DockMultirotorEnv()
    o1, i1 = e1.reset(seed=7)
    o2, i2 = e2.reset(seed=7)
    assert np.array_equal(o1, o2)
    assert (i1["wall_x"], i1["wall_yaw"], i1["stiffness"]) == (i2["wall_x"], i2["wall_yaw"], i2["stiffness"])
    a = np.full(ACT, 0.3, dtype=np.float32)
    assert np.array_equal(e1.step(a)[0], e2.step(a)[0])
    draws = [DockMultirotorEnv().reset(seed=s)[1] for s in range(30)]
    xs, yaws, ks = ([d[k] for d in draws] for k in ("wall_x", "wall_yaw", "stiffness"))
    assert 0.30 <= min(xs) < max(xs) <= 0.42 and len(set(xs)) == 30
    assert -0.35 <= min(yaws) < 0 < max(yaws) <= 0.35
    assert 200.0 <= min(ks) < max(ks) <= 2000.0
    # the first observation is the base scenario's initial state, the effector ahead of the base
    o = dict(zip(NAMES, o1))
    scn = aeroarm.Scenario.from_toml(aeroarm.gym._dock_multirotor_text())
    assert np.array_equal(o1[: len(scn.state_names)], np.array(scn.initial, dtype=np.float32))
    assert (o["z"], o["z_ref"], o["contact"], o["t/duration"]) == (1.0, 1.0, 0.0, 0.0)
    assert 0.2 < o["x_e"] < 0.3 and o["x_e"] < min(xs)
    with pytest.raises(ValueError, match="wall_yaw"):
        DockMultirotorEnv(wall_yaw=(-2.0, 2.0))
    with pytest.raises(ValueError, match="multirotor base scenario"):
        DockMultirotorEnv(scenario=aeroarm.gym._scenarios.DOCK3D)


def _episode(env, seed, policy):
    obs, info = env.reset(seed=seed)
    contact, steps, rewards = 0, 0, []
    while True:
        obs, r, te, tr, info = env.step(policy(dict(zip(NAMES, obs)), info))
        steps += 1
        rewards.append(r)
        contact += info["in_contact"]
        if te or tr:
            return obs, te, tr, info, contact, steps, rewards


class Approach:
    """Scripted, from the observation alone (the wall is not observed): move the base's set
    point forward (+x) at 0.1 m/s, up to the action's 0.25 m; on the first contact, hold it 2 cm
    further than it was."""

    def __init__(self):
        self.held = None

    def __call__(self, o, info):
        s = min(1.0, 0.4 * o["t/duration"] * 5.0)  # 0.1 m/s in units of 0.25 m
        if self.held is None and o["contact"] > 0.5:
            self.held = min(1.0, s + 0.08)
        if self.held is not None:
            s = self.held
        a = np.zeros(ACT, dtype=np.float32)
        a[0] = s
        return a


def test_the_zero_action_hovers_and_a_scripted_set_point_policy_docks():
    env = DockMultirotorEnv()
    # a = 0: the scenario's law holds the start; the gripper never reaches a wall drawn past it
    last, te, tr, info, contact, steps, _ = _episode(env, 3, lambda o, i: np.zeros(ACT, dtype=np.float32))
    assert tr and not te and info["status"] == "ok" and info["t"] == 5.0 and steps == 250
    assert contact == 0 and abs(last[0]) < 0.01 and abs(last[2] - 1.0) < 0.01
    # ... and it is that law to the bit: aeroarm.run of the episode's scenario ends in the same state
    n = [-math.cos(info["wall_yaw"]), -math.sin(info["wall_yaw"]), 0.0]
    scn = aeroarm.Scenario.from_toml(aeroarm.gym._dock_multirotor_text()).with_values(
        {"contact.wall_point": [info["wall_x"], 0.0, 0.0], "contact.wall_normal": n, "contact.stiffness": info["stiffness"]}
    )
    run = aeroarm.run(scn)
    assert run.status == "ok" and run.summary["time_in_contact"] == 0.0
    end = np.array([run.columns[c][-1] for c in scn.state_names[:-4]], dtype=np.float32)
    assert np.array_equal(last[: len(end)], end)
    # the scripted policy docks on every drawn wall (yawed ones too) and keeps contact
    for seed in range(4):
        policy = Approach()
        last, te, tr, info, contact, steps, rewards = _episode(env, seed, policy)
        o = dict(zip(NAMES, last))
        assert tr and not te and info["status"] == "ok", (seed, info)
        assert policy.held is not None and o["contact"] == 1.0 and info["in_contact"], (seed, info)
        assert contact > 50 and 0.0 < info["f_c"] < 5.0, (seed, contact, info)
        assert rewards[-1] > 0.8  # in contact, no gap, level, a gentle force
        # the effector is on the drawn plane
        n = np.array([-math.cos(info["wall_yaw"]), -math.sin(info["wall_yaw"]), 0.0])
        p_e = np.array([o["x_e"], o["y_e"], o["z_e"]], dtype=np.float64)
        assert abs(float(-n @ (p_e - np.array([info["wall_x"], 0.0, 0.0])))) < 0.01


def test_the_tasks_envelope_terminates():
    # a set point pushed 0.25 m sideways every step, reset each step: within the envelope, no stop
    env2 = DockMultirotorEnv(frame_skip=10, wall_x=(0.42, 0.42))
    env2.reset(seed=0)
    a = np.zeros(ACT, dtype=np.float32)
    a[1] = 1.0
    for _ in range(100):
        _, r, te, tr, info = env2.step(a)
        assert not te
    # the task's envelope: a base that keeps being pulled up leaves it (1 m from its start) as `limit`
    env3 = DockMultirotorEnv(frame_skip=10, scenario=_pulled_up())
    env3.reset(seed=0)
    for _ in range(250):
        _, r, te, tr, info = env3.step(np.zeros(ACT, dtype=np.float32))
        if te or tr:
            break
    assert te and not tr and info["status"] == "limit" and r < -9.0, info
    assert 1.0 < info["t"] < 4.0
