"""The Stable-Baselines3 adapter's contract, without Stable-Baselines3 (``aeroarm.gym.sb3``
builds ``SB3VecEnv`` on it).

SB3 resets an environment in the same step its episode ends and hands the last observation
over in ``info["terminal_observation"]`` (Gymnasium's vector envs reset on the next step);
:class:`SameStepBatch` does that on the native batch of any task (``aeroarm/Dock-v0``,
``aeroarm/ForcePush-v0``, ``aeroarm/Dock3D-v0``, ``aeroarm/DockMultirotor-v0``), seeded like the Gymnasium vector env
(environment i from ``seed + i``), so a policy trained on it runs unchanged on
``gymnasium.make("aeroarm/...")``.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence

import numpy as np
from gymnasium.utils import seeding

from . import _actions, _info_dict, _make_task, _spaces

#: The registered ids and their native tasks.
IDS = {
    "aeroarm/Dock-v0": "dock",
    "aeroarm/ForcePush-v0": "force_push",
    "aeroarm/Dock3D-v0": "dock3d",
    "aeroarm/DockMultirotor-v0": "dock_multirotor",
}
#: Keyword defaults of a task that differ from the others' (as its Gymnasium env has them).
DEFAULTS = {"dock_multirotor": {"frame_skip": 10}}


class SameStepBatch:
    """``num_envs`` environments of ``env_id`` with SB3's ``VecEnv`` methods (``reset()``,
    ``step_async``/``step_wait``, ``seed``) and its same-step reset; keyword arguments as for the
    envs (``action_mode``, ``frame_skip``, ``residual_scale``, ``wall_x``, ...)."""

    def __init__(self, env_id: str = "aeroarm/Dock-v0", num_envs: int = 8, seed: Optional[int] = None, **kwargs: Any):
        if env_id not in IDS:
            raise ValueError(f"env_id {env_id!r}: expected one of {sorted(IDS)}")
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r}: expected an int >= 1")
        self._task = _make_task(IDS[env_id], **{**DEFAULTS.get(IDS[env_id], {}), **kwargs})
        self.num_envs = int(num_envs)
        self._batch = self._task.batch(self.num_envs)
        self.observation_space, self.action_space = _spaces(self._task.obs_dim, self._task.act_dim)
        self.seed(seed)
        n, t = self.num_envs, self._task
        self._actions = np.zeros((n, t.act_dim))
        self._no = (np.zeros(n, dtype=bool), np.zeros((n, t.n_params)), np.zeros(n, dtype=np.uint64))

    def _draw(self, idx: Sequence[int]):
        params = np.zeros((len(idx), self._task.n_params))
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
        self._actions = _actions(actions, (self.num_envs, self._task.act_dim))

    def step_wait(self):
        obs, rew, term, trunc = self._batch.step(self._actions, *self._no)
        done = term | trunc
        infos = [_info_dict(row, self._task.info_names) for row in self._batch.infos()]
        ended = list(np.flatnonzero(done))
        if ended:
            params, seeds = self._draw(ended)
            first = self._batch.reset(ended, params, seeds)
            for k, i in enumerate(ended):
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
                obs[i] = first[k]
        return obs, rew.astype(np.float32), done, infos

    def step(self, actions: np.ndarray):
        self.step_async(actions)
        return self.step_wait()

    def close(self) -> None:
        pass
