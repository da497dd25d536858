"""A Stable-Baselines3 ``VecEnv`` over the native batch (``pip install stable-baselines3``).

SB3 resets an environment in the same step its episode ends and hands the last observation
over in ``info["terminal_observation"]`` (Gymnasium's vector envs reset on the next step); this
adapter does that on the same Rust batch, seeded like the Gymnasium vector env (environment i
from ``seed + i``), so a policy trained here runs unchanged on ``gymnasium.make("aeroarm/...")``.

>>> from aeroarm.gym.sb3 import SB3VecEnv
>>> venv = SB3VecEnv("aeroarm/Dock-v0", num_envs=16, seed=0)
>>> from stable_baselines3 import PPO
>>> PPO("MlpPolicy", venv).learn(100_000)
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence

import numpy as np
from gymnasium.utils import seeding

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as e:  # pragma: no cover
    raise ImportError("aeroarm.gym.sb3 needs stable-baselines3: pip install stable-baselines3") from e

from . import _TASKS, _Task, _actions, _info_dict, _spaces

_IDS = {"aeroarm/Dock-v0": "dock", "aeroarm/ForcePush-v0": "force_push"}


class SB3VecEnv(VecEnv):
    """``num_envs`` environments of ``env_id`` (``aeroarm/Dock-v0`` or ``aeroarm/ForcePush-v0``)
    stepped in Rust in parallel with the GIL released; keyword arguments as for the envs
    (``action_mode``, ``frame_skip``, ``residual_scale``, ``wall_x``, ...)."""

    def __init__(self, env_id: str = "aeroarm/Dock-v0", num_envs: int = 8, seed: Optional[int] = None, **kwargs: Any):
        if env_id not in _IDS:
            raise ValueError(f"env_id {env_id!r}: expected one of {sorted(_IDS)}")
        self._task = _Task(_IDS[env_id], **kwargs)
        self._batch = self._task.batch(int(num_envs))
        obs, act = _spaces()
        super().__init__(int(num_envs), obs, act)
        self._rngs = [seeding.np_random(None if seed is None else seed + i)[0] for i in range(self.num_envs)]
        self._actions = np.zeros((self.num_envs, 4))
        self._no = (np.zeros(self.num_envs, dtype=bool), np.zeros((self.num_envs, 3)), np.zeros(self.num_envs, dtype=np.uint64))

    def _draw(self, idx: Sequence[int]):
        params = np.zeros((len(idx), 3))
        seeds = np.zeros(len(idx), dtype=np.uint64)
        for k, i in enumerate(idx):
            params[k], seeds[k] = self._task.draw(self._rngs[i])
        return params, seeds

    def seed(self, seed: Optional[int] = None) -> List[Optional[int]]:
        self._rngs = [seeding.np_random(None if seed is None else seed + i)[0] for i in range(self.num_envs)]
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def reset(self) -> np.ndarray:
        idx = list(range(self.num_envs))
        params, seeds = self._draw(idx)
        return self._batch.reset(idx, params, seeds)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = _actions(actions, (self.num_envs, 4))

    def step_wait(self):
        obs, rew, term, trunc = self._batch.step(self._actions, *self._no)
        done = term | trunc
        infos = [_info_dict(row) for row in self._batch.infos()]
        ended = list(np.flatnonzero(done))
        if ended:
            params, seeds = self._draw(ended)
            first = self._batch.reset(ended, params, seeds)
            for k, i in enumerate(ended):
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
                obs[i] = first[k]
        return obs, rew.astype(np.float32), done, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices=None) -> List[Any]:
        return [getattr(self, attr_name, None) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> List[Any]:
        raise AttributeError(f"SB3VecEnv has no per-environment method {method_name!r}")

    def env_is_wrapped(self, wrapper_class, indices=None) -> List[bool]:
        return [False for _ in self._get_indices(indices)]


__all__ = ["SB3VecEnv", "_TASKS"]
