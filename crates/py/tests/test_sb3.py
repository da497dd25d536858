"""The Stable-Baselines3 adapter (runs where stable-baselines3 is installed: the `examples`
extra; CI does not install torch)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
import gymnasium as gym  # noqa: E402

import aeroarm.gym  # noqa: E402,F401
from aeroarm.gym.sb3 import SB3VecEnv  # noqa: E402


@pytest.mark.parametrize("env_id,act_dim", [("aeroarm/Dock-v0", 4), ("aeroarm/Dock3D-v0", 7)])
def test_sb3_vec_env_resets_in_the_same_step_and_matches_single_envs(env_id, act_dim):
    n, seed = 3, 40
    venv = SB3VecEnv(env_id, num_envs=n, seed=seed, frame_skip=200)  # 40 (Dock3D: 50) steps per episode
    envs = [gym.make(env_id, frame_skip=200).unwrapped for _ in range(n)]
    obs = venv.reset()
    assert np.array_equal(obs, np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(envs)]))
    rng = np.random.default_rng(0)
    dones = 0
    for _ in range(110):
        a = rng.uniform(-1, 1, (n, act_dim)).astype(np.float32)
        obs, rew, done, infos = venv.step(a)
        for i, e in enumerate(envs):
            o, r, te, tr, _ = e.step(a[i])
            assert np.float32(r) == rew[i] and done[i] == (te or tr)
            if te or tr:
                dones += 1
                assert np.array_equal(infos[i]["terminal_observation"], o)
                assert infos[i]["TimeLimit.truncated"] == (tr and not te)
                o, _ = e.reset()
            assert np.array_equal(obs[i], o)
    assert dones >= n


def test_ppo_learns_a_few_steps_on_it():
    from stable_baselines3 import PPO

    venv = SB3VecEnv("aeroarm/ForcePush-v0", num_envs=4, seed=0, frame_skip=50)
    PPO("MlpPolicy", venv, n_steps=32, batch_size=64, device="cpu").learn(256)
