"""The Stable-Baselines3 adapter's own contract on every task, Dock3D-v0 and DockMultirotor-v0 included, without
stable-baselines3 (``aeroarm.gym._same_step.SameStepBatch``, which ``SB3VecEnv`` is built on):
an environment whose episode ends is reset in the same step, its last observation handed over in
``info["terminal_observation"]``, and every step equals that of N single Gymnasium envs seeded
``seed + i``. test_sb3.py runs SB3's own class where stable-baselines3 is installed."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import aeroarm.gym  # noqa: F401
from aeroarm.gym._same_step import IDS, SameStepBatch


@pytest.mark.parametrize(
    "env_id,act_dim,obs_dim",
    [("aeroarm/Dock-v0", 4, 18), ("aeroarm/ForcePush-v0", 4, 18), ("aeroarm/Dock3D-v0", 7, 35), ("aeroarm/DockMultirotor-v0", 6, 32)],
)
def test_same_step_reset_matches_single_envs(env_id, act_dim, obs_dim):
    n, seed, frame_skip = 3, 40, 400  # 0.4 s a step: 20 steps per 8 s episode
    venv = SameStepBatch(env_id, num_envs=n, seed=seed, frame_skip=frame_skip)
    assert venv.observation_space.shape == (obs_dim,) and venv.action_space.shape == (act_dim,)
    envs = [gym.make(env_id, frame_skip=frame_skip).unwrapped for _ in range(n)]
    obs = venv.reset()
    assert obs.shape == (n, obs_dim)
    assert np.array_equal(obs, np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(envs)]))
    rng = np.random.default_rng(0)
    dones = 0
    for _ in range(45):
        a = rng.uniform(-1, 1, (n, act_dim)).astype(np.float32)
        obs, rew, done, infos = venv.step(a)
        assert rew.dtype == np.float32 and done.dtype == bool and len(infos) == n
        for i, e in enumerate(envs):
            o, r, te, tr, info = e.step(a[i])
            assert np.float32(r) == rew[i] and done[i] == (te or tr)
            assert {k: v for k, v in infos[i].items() if k in info} == info
            if te or tr:
                dones += 1
                assert np.array_equal(infos[i]["terminal_observation"], o)
                assert infos[i]["TimeLimit.truncated"] == (tr and not te)
                o, _ = e.reset()
            else:
                assert "terminal_observation" not in infos[i]
            assert np.array_equal(obs[i], o)
    assert dones >= n


def test_seed_reseeds_and_bad_arguments_are_clear_errors():
    venv = SameStepBatch("aeroarm/Dock3D-v0", num_envs=2, seed=5)
    first = venv.reset()
    assert venv.seed(5) == [5, 6]
    assert np.array_equal(venv.reset(), first)
    with pytest.raises(ValueError, match="action must have shape"):
        venv.step(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="env_id"):
        SameStepBatch("aeroarm/Nope-v0")
    with pytest.raises(TypeError, match="wall_yaw"):
        SameStepBatch("aeroarm/Dock-v0", wall_yaw=(0.0, 0.1))
    assert sorted(IDS) == sorted(k for k in gym.registry if k.startswith("aeroarm/"))
