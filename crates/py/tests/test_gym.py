"""The Gymnasium tasks: check_env, make_vec's native vector env, and the vector env equal to N
single envs stepped with the same seeds and actions."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
import aeroarm.gym  # noqa: E402
from aeroarm.gym import AeroarmVectorEnv, DockEnv, ForcePushEnv  # noqa: E402
from conftest import vector_env_equals_single_envs, zero_action_episode  # noqa: E402

IDS = ["aeroarm/Dock-v0", "aeroarm/ForcePush-v0"]


@pytest.mark.parametrize("cls", [DockEnv, ForcePushEnv])
@pytest.mark.parametrize("mode", ["residual", "raw"])
def test_check_env_passes(cls, mode):
    from gymnasium.utils.env_checker import check_env

    env = cls(action_mode=mode, frame_skip=50)
    check_env(env, skip_render_check=True)
    assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32


@pytest.mark.parametrize("env_id", IDS)
def test_make_vec_returns_the_native_vector_env(env_id):
    venv = gym.make_vec(env_id, num_envs=8, vectorization_mode="vector_entry_point")
    assert isinstance(venv, AeroarmVectorEnv)
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    obs, info = venv.reset(seed=0)
    assert obs.shape == (8, 18) and obs.dtype == np.float32 and venv.observation_space.contains(obs)
    obs, r, term, trunc, info = venv.step(venv.action_space.sample())
    assert r.shape == term.shape == trunc.shape == (8,)
    venv.close()
    env = gym.make(env_id)
    assert isinstance(env.unwrapped, (DockEnv, ForcePushEnv))


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("mode", ["residual", "raw"])
def test_the_vector_env_equals_n_single_envs(env_id, mode):
    # 80 (Dock) or 50 (ForcePush) steps per episode
    ends = vector_env_equals_single_envs(env_id, 6, 123, 120, 5, action_mode=mode, frame_skip=100)
    assert ends >= 6  # every env crossed at least one episode boundary


def test_seeding_follows_gymnasium():
    e1, e2 = DockEnv(), DockEnv()
    o1, i1 = e1.reset(seed=7)
    o2, i2 = e2.reset(seed=7)
    assert np.array_equal(o1, o2) and i1["wall_x"] == i2["wall_x"]
    o3, i3 = e2.reset(seed=8)
    assert i3["wall_x"] != i1["wall_x"]
    assert 1.0 <= i1["wall_x"] <= 1.2


def test_zero_residual_is_the_paper_controller_and_docks():
    env = DockEnv(frame_skip=20)
    env.reset(seed=1)
    total, contact = 0.0, 0
    while True:
        o, r, te, tr, info = env.step(np.zeros(4, dtype=np.float32))
        total += r
        contact += info["in_contact"]
        if te or tr:
            break
    assert tr and not te and info["status"] == "ok" and info["t"] == 8.0
    assert contact > 0


def test_bad_actions_are_clear_errors():
    env = DockEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([0, np.nan, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(TypeError):
        env.step("left")
    with pytest.raises(ValueError, match="action_mode"):
        DockEnv(action_mode="torque")
    venv = AeroarmVectorEnv.__new__(aeroarm.gym.DockVectorEnv)
    venv.__init__(num_envs=3)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((3, 4)))
    venv.reset(seed=1)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="not finite"):
        venv.step(np.full((3, 4), np.inf))



@pytest.mark.parametrize("env_id, cls, steps", [(IDS[0], DockEnv, 400), (IDS[1], ForcePushEnv, 250)])
def test_an_episode_is_duration_over_the_step_length_steps(env_id, cls, steps):
    # 8 s (Dock) or 5 s (ForcePush) at 50 Hz decisions: 400 or 250 steps, each advancing time by
    # 20 ms; the step that reaches the duration is the truncated one (no step of zero length after it)
    ts, te, tr, info = zero_action_episode(cls(frame_skip=20), 3)
    assert tr and not te and info["status"] == "ok"
    assert len(ts) == steps and ts[-1] == steps * 0.02
    assert np.allclose(np.diff(ts), 0.02, rtol=0, atol=1e-9)
    # the native vector env ends the episode on the same step
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=3)
    for k in range(1, steps + 2):
        _, _, te, tr, _ = venv.step(np.zeros((2, 4), dtype=np.float32))
        if tr[0] or te[0]:
            break
    assert k == steps and tr[0] and not te[0]
    venv.close()


def test_force_push_zero_action_survives_and_reports_the_force_error():
    # a = 0 is the base law (the paper's): it must hold the wall for the whole episode in at
    # least 9 of 10 drawn episodes, so that a residual has something to improve on. The force
    # error it leaves (the residual's job) is reported: |f_c - f_ref| / f_ref over the last second.
    env = ForcePushEnv(frame_skip=20)
    truncated, errors = 0, []
    for seed in range(10):
        env.reset(seed=seed)
        last = []
        while True:
            o, r, te, tr, info = env.step(np.zeros(4, dtype=np.float32))
            if info["t"] > 4.0:
                last.append(abs(info["f_c"] - info["f_ref"]) / info["f_ref"])
            if te or tr:
                break
        truncated += tr and not te and info["status"] == "ok" and info["t"] == 5.0
        if tr:
            assert info["in_contact"] and info["f_c"] > 0, (seed, info)
            errors.append(float(np.mean(last)))
    print(f"ForcePush-v0, a = 0: {truncated}/10 episodes reach t = 5 s")
    assert truncated >= 9
    print(f"relative force error over the last second: mean {np.mean(errors):.3f}, range {min(errors):.3f}..{max(errors):.3f}")
    assert all(np.isfinite(errors)) and all(0.0 <= e < 1.0 for e in errors)
