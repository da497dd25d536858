"""Train a PPO policy on aeroarm/Dock-v0 with Stable-Baselines3 on the native vector env.

    pip install "./crates/py[examples]"        # gymnasium, stable-baselines3 (and torch)
    python examples/python/train_ppo.py --timesteps 200000

The policy acts as a residual on the paper's controller (action_mode="residual", the default):
a = 0 is the paper's law. It is evaluated, before and after training, on the same 20 episodes
(seeds 1000..1019: the same walls) against the paper's law alone (a = 0) and random actions;
the numbers go to stdout as JSON. docs/python.md reports one run.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import numpy as np

import aeroarm.gym  # noqa: F401  (registers the envs)
from aeroarm.gym.sb3 import SB3VecEnv


def evaluate(policy, episodes: int = 20, seed: int = 1000, **kw) -> dict:
    """Mean return, contact fraction and stop count of `policy(obs) -> action` on fixed seeds."""
    env = gym.make("aeroarm/Dock-v0", **kw)
    returns, contact, stops = [], [], 0
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        total, steps, touching = 0.0, 0, 0
        while True:
            obs, r, term, trunc, info = env.step(policy(obs))
            total += r
            steps += 1
            touching += info["in_contact"]
            if term or trunc:
                stops += term
                break
        returns.append(total)
        contact.append(touching / steps)
    return {
        "mean_return": float(np.mean(returns)),
        "std_return": float(np.std(returns)),
        "contact_fraction": float(np.mean(contact)),
        "stops": stops,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timesteps", type=int, default=200_000)
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--torch-threads", type=int, default=1)
    ap.add_argument("--save", default=None, help="where to save the policy (zip)")
    args = ap.parse_args()

    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(args.torch_threads)
    rng = np.random.default_rng(0)
    baseline = evaluate(lambda o: np.zeros(4, dtype=np.float32))
    random = evaluate(lambda o: rng.uniform(-1, 1, 4).astype(np.float32))

    venv = SB3VecEnv("aeroarm/Dock-v0", num_envs=args.envs, seed=args.seed)
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=1024, learning_rate=3e-4, gamma=0.99, seed=args.seed, verbose=0, device="cpu")
    started = time.perf_counter()
    model.learn(total_timesteps=args.timesteps)
    train_s = time.perf_counter() - started
    trained = evaluate(lambda o: model.predict(o, deterministic=True)[0])
    if args.save:
        model.save(args.save)
    print(
        json.dumps(
            {
                "env": "aeroarm/Dock-v0 (residual on the paper's law)",
                "timesteps": args.timesteps,
                "envs": args.envs,
                "train_seconds": round(train_s, 1),
                "steps_per_second": round(args.timesteps / train_s),
                "torch": torch.__version__,
                "paper_law_only": baseline,
                "random_actions": random,
                "trained": trained,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
