"""aeroarm/Dock3D-v0: check_env in both action modes, the native vector env equal to N single
envs and, stepped in the SIMD lanes, to the scalar runs bit for bit, seeding, the zero residual
being the 3-D paper law, the wall plane drawn per episode."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
import aeroarm  # noqa: E402
import aeroarm.gym  # noqa: E402
from aeroarm.gym import Dock3DEnv, Dock3DVectorEnv  # noqa: E402
from conftest import registered_with_a_native_vector_env, vector_env_equals_single_envs, zero_action_episode  # noqa: E402

ID = "aeroarm/Dock3D-v0"


@pytest.mark.parametrize("mode", ["residual", "raw"])
def test_check_env_passes(mode):
    from gymnasium.utils.env_checker import check_env

    env = Dock3DEnv(action_mode=mode, frame_skip=50)
    check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (35,) and env.action_space.shape == (7,)
    assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32
    assert len(aeroarm.gym.observation_names_3d) == 35 == aeroarm.gym.OBS3_DIM


def test_registered_with_a_native_vector_env():
    registered_with_a_native_vector_env(ID, Dock3DEnv, Dock3DVectorEnv, 5, 35)


@pytest.mark.parametrize("mode", ["residual", "raw"])
def test_the_vector_env_equals_n_single_envs(mode):
    ends = vector_env_equals_single_envs(ID, 5, 321, 100, 6, action_mode=mode, frame_skip=100)  # 80 steps per episode
    assert ends >= 5


# One process steps a vector env of `n` environments with seeded random actions across an
# episode's end and prints a hash of every observation, reward, terminated and truncated.
_STEPPED = r"""
import hashlib, sys
import gymnasium as gym
import numpy as np
import aeroarm.gym
env_id, n, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", frame_skip=50)
obs, _ = venv.reset(seed=11)
h = hashlib.sha256(obs.tobytes())
rng = np.random.default_rng(3)
ends = 0
for _ in range(steps):
    obs, r, te, tr, _ = venv.step(rng.uniform(-1, 1, size=venv.action_space.shape).astype(np.float32))
    ends += int(te.sum() + tr.sum())
    for x in (obs, r, te, tr):
        h.update(np.ascontiguousarray(x).tobytes())
print(h.hexdigest(), ends)
"""


@pytest.mark.parametrize("env_id", [ID, "aeroarm/Dock-v0"])
def test_the_vector_env_in_lanes_equals_the_scalar_runs_bit_for_bit(env_id):
    # 37 environments: two chunks of 16 advanced in SIMD lanes and a remainder of 5; 170 steps of
    # 50 ms cross the 8 s episodes' ends (autoreset). AEROARM_LANES=off runs every environment on
    # the scalar path (`runner::step`), 4 in lanes of four: the same bytes.
    def stepped(lanes):
        env = dict(os.environ, AEROARM_LANES=lanes)
        out = subprocess.run(
            [sys.executable, "-c", _STEPPED, env_id, "37", "170"], env=env, capture_output=True, text=True, timeout=600
        )
        assert out.returncode == 0, out.stderr
        return out.stdout.split()

    scalar, lanes = stepped("off"), stepped("4")
    assert int(scalar[1]) >= 37, scalar  # every environment's episode ended at least once
    assert lanes == scalar


def test_seeding_and_the_drawn_wall():
    e1, e2 = Dock3DEnv(), Dock3DEnv()
    o1, i1 = e1.reset(seed=7)
    o2, i2 = e2.reset(seed=7)
    assert np.array_equal(o1, o2) and (i1["wall_x"], i1["wall_yaw"], i1["stiffness"]) == (
        i2["wall_x"],
        i2["wall_yaw"],
        i2["stiffness"],
    )
    draws = [Dock3DEnv().reset(seed=s)[1] for s in range(40)]
    xs = [d["wall_x"] for d in draws]
    yaws = [d["wall_yaw"] for d in draws]
    ks = [d["stiffness"] for d in draws]
    assert 1.0 <= min(xs) < max(xs) <= 1.2 and len(set(xs)) == 40
    assert -0.35 <= min(yaws) < 0 < max(yaws) <= 0.35
    assert 300.0 <= min(ks) < max(ks) <= 3000.0
    # the observation starts at the base scenario's initial state and references
    names = aeroarm.gym.observation_names_3d
    o = dict(zip(names, o1))
    assert (o["x"], o["z"], o["d_e"], o["qw"], o["x_ref"], o["z_ref"], o["t/duration"]) == (0.4, 1.0, np.float32(0.05), 1.0, 0.4, 1.0, 0.0)
    with pytest.raises(ValueError, match="wall_yaw"):
        Dock3DEnv(wall_yaw=(-2.0, 2.0))


def _episode(env, seed):
    _, info = env.reset(seed=seed)
    contact, first = 0, None
    while True:
        o, r, te, tr, info = env.step(np.zeros(7, dtype=np.float32))
        contact += info["in_contact"]
        if info["in_contact"] and first is None:
            first = dict(zip(aeroarm.gym.observation_names_3d, o))
        if te or tr:
            return o, te, tr, info, contact, first


def test_zero_residual_is_the_3d_paper_law_and_docks_on_a_yawed_wall():
    # a wall within the arm's reach (x* + r + d_e* = 1.1 m at the end of the extension), yawed
    env = Dock3DEnv(frame_skip=20, wall_x=(1.03, 1.05), wall_yaw=(0.2, 0.3))
    last, te, tr, info, contact, first = _episode(env, seed=1)
    assert tr and not te and info["status"] == "ok" and info["t"] == 8.0
    assert contact > 10 and 0.2 <= info["wall_yaw"] <= 0.3
    # the effector meets the plane through [wall_x, 0, 0] with normal -[cos, sin, 0] (the drawn yaw)
    yaw, wall_x = info["wall_yaw"], info["wall_x"]
    n = np.array([-math.cos(yaw), -math.sin(yaw), 0.0])
    # the lever to the effector at contact: r + d_e along x_b (level, heading 0 to rounding)
    p_e = np.array([first["x"] + 0.15 + first["d_e"], first["y"], first["z"]])
    assert abs(float(-n @ (p_e - np.array([wall_x, 0.0, 0.0])))) < 2e-3
    # the same episode run by aeroarm.run with the scenario's own law ends in the same state (a zero
    # residual is the law's command to the bit)
    scn = aeroarm.Scenario.from_toml(aeroarm.gym._scenarios.DOCK3D).with_values(
        {"contact.wall_point": [wall_x, 0.0, 0.0], "contact.wall_normal": n.tolist(), "contact.stiffness": info["stiffness"]}
    )
    run = aeroarm.run(scn)
    assert run.summary["time_in_contact"] > 3.0 and run.summary["final_in_contact"]
    end = np.array([run.columns[name][-1] for name in aeroarm.STATE3_NAMES], dtype=np.float32)
    assert np.array_equal(last[:25], end)  # the observation is float32
    assert info["f_c"] == run.columns["f_c"][-1] > 0


def test_raw_zero_action_is_mid_range_and_bad_actions_are_clear_errors():
    env = Dock3DEnv(action_mode="raw")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(4))
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([0, 0, 0, np.nan, 0, 0, 0]))
    venv = Dock3DVectorEnv(num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 7)))
    with pytest.raises(ValueError, match="3-D base scenario"):
        Dock3DEnv(scenario=aeroarm.gym._scenarios.DOCK)


def test_an_episode_is_400_steps():
    # 8 s at 50 Hz decisions: 400 steps of 20 ms; the step that reaches t = 8 s is the truncated one
    ts, te, tr, info = zero_action_episode(Dock3DEnv(frame_skip=20, wall_x=(1.03, 1.05)), 2)
    assert tr and not te and info["status"] == "ok"
    assert len(ts) == 400 and ts[-1] == 8.0
    assert np.allclose(np.diff(ts), 0.02, rtol=0, atol=1e-9)
    venv = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", wall_x=(1.03, 1.05))
    venv.reset(seed=2)
    for k in range(1, 402):
        _, _, te, tr, _ = venv.step(np.zeros((2, 7), dtype=np.float32))
        if tr[0] or te[0]:
            break
    assert k == 400 and tr[0] and not te[0]
    venv.close()
