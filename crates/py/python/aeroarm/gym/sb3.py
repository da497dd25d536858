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

from typing import Any, List, Optional

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as e:  # pragma: no cover
    raise ImportError("aeroarm.gym.sb3 needs stable-baselines3: pip install stable-baselines3") from e

from . import _TASKS
from ._same_step import IDS, SameStepBatch


class SB3VecEnv(SameStepBatch, VecEnv):
    """``num_envs`` environments of ``env_id`` (``aeroarm/Dock-v0``, ``aeroarm/ForcePush-v0``,
    ``aeroarm/Dock3D-v0`` or ``aeroarm/DockMultirotor-v0``) stepped in Rust in parallel with the GIL released; keyword arguments
    as for the envs (``action_mode``, ``frame_skip``, ``residual_scale``, ``wall_x``, ...). The
    methods are :class:`aeroarm.gym._same_step.SameStepBatch`'s."""

    def __init__(self, env_id: str = "aeroarm/Dock-v0", num_envs: int = 8, seed: Optional[int] = None, **kwargs: Any):
        SameStepBatch.__init__(self, env_id, num_envs, seed, **kwargs)
        VecEnv.__init__(self, self.num_envs, self.observation_space, self.action_space)
        SameStepBatch.seed(self, seed)  # VecEnv's constructor may reset its own seeds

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


__all__ = ["SB3VecEnv", "IDS", "_TASKS"]
