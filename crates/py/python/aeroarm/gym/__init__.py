"""Gymnasium environments on aeroarm's runner (docs/python.md, "Gymnasium").

``import aeroarm.gym`` registers

- ``aeroarm/Dock-v0``: approach and keep contact with a wall of randomized position and stiffness;
- ``aeroarm/ForcePush-v0``: hold a contact-force set point on a wall;
- ``aeroarm/Dock3D-v0``: Dock-v0 with the 3-D vehicle (7 inputs) and a wall plane of randomized
  position, normal yaw and stiffness (see :class:`Dock3DEnv`);
- ``aeroarm/DockMultirotor-v0``: the hexacopter370 with its 3-DOF revolute arm docking its
  gripper on such a wall, the geometric law inside (see :class:`DockMultirotorEnv`).

Each has a single env (``gymnasium.make``) and a native vector env (``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point")``) that steps all N environments in Rust, in parallel,
with the GIL released; autoreset mode ``NEXT_STEP``. ``aeroarm.gym.sb3.SB3VecEnv`` adapts the
same batch to Stable-Baselines3.

Observation (float32, 18): the state ``[x, y, theta, d_m, d_e, x_dot, y_dot, theta_dot, d_m_dot,
d_e_dot]``, the references ``x*, y*, d_m*, d_e*`` at t, ``f_c / 10 N``, the contact flag,
``t / duration``, ``f_ref / 10 N`` (0 for Dock).

Action (float32, 4, in [-1, 1], clipped): ``action_mode="residual"`` (default) adds
``residual_scale * a * (hi - lo) / 2`` to the paper's law's command ``[T, F, f_m, f_e]`` (a = 0 is
the paper's controller); ``action_mode="raw"`` is the input itself, ``lo + (a + 1) (hi - lo) / 2``
for each actuator range. The runner clamps to the ranges either way.

Each step holds the action for ``frame_skip`` control periods (default 20: 50 Hz at the
scenarios' 1 kHz).

Dock3D-v0's observation (float32, 35, ``observation_names_3d``) is the 25-number 3-D state of
``aeroarm.STATE3_NAMES`` (q, q_dot, body rates, quaternion), the references ``x*, y*, z*, yaw*,
d_m*, d_l*, d_e*``, ``f_c / 10 N``, the contact flag and ``t / duration``; its action (float32, 7)
maps to ``[T, F_x, F_y, tau_z, f_m, f_l, f_e]`` the same two ways.

DockMultirotor-v0's observation (float32, ``observation_names_multirotor()``: 32 for the
hexacopter's 3 joints) is the multirotor state of ``Scenario.state_names``, the effector point,
the references ``x*, y*, z*, yaw*``, ``f_c / 10 N``, the contact flag and ``t / duration``; its
action (float32, 3 + joints) is an offset of the base's set point and the arm's efforts (see
:class:`DockMultirotorEnv`).
"""

from __future__ import annotations

import math
import os
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
    from gymnasium.utils import seeding
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space
except ImportError as e:  # pragma: no cover
    raise ImportError("aeroarm.gym needs gymnasium >= 1.0: pip install gymnasium") from e

from .. import Scenario, _native
from . import _scenarios

__all__ = [
    "DockEnv",
    "ForcePushEnv",
    "Dock3DEnv",
    "DockMultirotorEnv",
    "AeroarmVectorEnv",
    "DockVectorEnv",
    "ForcePushVectorEnv",
    "Dock3DVectorEnv",
    "DockMultirotorVectorEnv",
    "OBS_DIM",
    "OBS3_DIM",
    "observation_names",
    "observation_names_3d",
    "observation_names_multirotor",
]

OBS_DIM = 18
OBS3_DIM = 35

#: What each observation entry is.
observation_names = (
    "x", "y", "theta", "d_m", "d_e", "x_dot", "y_dot", "theta_dot", "d_m_dot", "d_e_dot",
    "x_ref", "y_ref", "d_m_ref", "d_e_ref", "f_c/10N", "contact", "t/duration", "f_ref/10N",
)  # fmt: skip

#: What each Dock3D-v0 observation entry is.
observation_names_3d = tuple(_native.state3_names()) + (
    "x_ref", "y_ref", "z_ref", "yaw_ref", "d_m_ref", "d_l_ref", "d_e_ref", "f_c/10N", "contact", "t/duration",
)  # fmt: skip

#: The infos' keys of the planar tasks and of the 3-D and multirotor ones, in the batches'
#: `infos()` order.
_INFO = ("t", "f_c", "in_contact", "status", "wall_x", "f_ref")
_INFO3 = ("t", "f_c", "in_contact", "status", "wall_x", "wall_yaw", "stiffness")


def _dock_multirotor_text() -> str:
    return _scenarios.DOCK_MULTIROTOR.replace("{urdf}", _native.shipped_urdf("hexacopter370_flying_arm_3.urdf"))


def observation_names_multirotor(scenario: Any = None) -> tuple:
    """What each DockMultirotor-v0 observation entry is, for its default base scenario or for
    ``scenario`` (a multirotor Scenario or path): the state of ``Scenario.state_names``, then
    ``x_e, y_e, z_e`` (the effector point), ``x_ref, y_ref, z_ref, yaw_ref``, ``f_c/10N``,
    ``contact``, ``t/duration``."""
    if scenario is None:
        scn = Scenario.from_toml(_dock_multirotor_text())
    elif isinstance(scenario, Scenario):
        scn = scenario
    else:
        scn = Scenario.load(scenario)
    return tuple(scn.state_names) + (
        "x_e", "y_e", "z_e", "x_ref", "y_ref", "z_ref", "yaw_ref", "f_c/10N", "contact", "t/duration",
    )  # fmt: skip

#: Per task: its base scenario (text, or a function making it), its native batch, its infos, and
#: its episode parameters in the native batch's order, each ``(name, default range, drawn
#: log-uniformly)``. The sizes are the native batch's (``obs_dim``, ``act_dim``).
_TASKS = {
    "dock": {
        "text": _scenarios.DOCK,
        "batch": "EnvBatch",
        "info": _INFO,
        "params": (("wall_x", (1.0, 1.2), False), ("stiffness", (300.0, 3000.0), True), ("f_ref", (0.0, 0.0), False)),
    },
    "force_push": {
        "text": _scenarios.FORCE_PUSH,
        "batch": "EnvBatch",
        "info": _INFO,
        "params": (("wall_x", (1.08, 1.10), False), ("stiffness", (500.0, 2000.0), True), ("f_ref", (1.0, 4.0), False)),
    },
    "dock3d": {
        "text": _scenarios.DOCK3D,
        "batch": "EnvBatch3",
        "info": _INFO3,
        "params": (("wall_x", (1.0, 1.2), False), ("wall_yaw", (-0.35, 0.35), False), ("stiffness", (300.0, 3000.0), True)),
    },
    "dock_multirotor": {
        "text": _dock_multirotor_text,
        "batch": "EnvBatchMultirotor",
        "info": _INFO3,
        "params": (("wall_x", (0.30, 0.42), False), ("wall_yaw", (-0.35, 0.35), False), ("stiffness", (200.0, 2000.0), True)),
    },
}


def _range(name: str, v: Any, positive: bool = False) -> Tuple[float, float]:
    try:
        lo, hi = (float(x) for x in v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (low, high) pair of numbers, got {v!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"{name} = ({lo}, {hi}): expected finite low <= high")
    if positive and lo <= 0:
        raise ValueError(f"{name} = ({lo}, {hi}): expected low > 0")
    return lo, hi


def _scenario_source(scenario: Any, default: Any) -> Tuple[str, str]:
    """The base scenario's text and origin (a multirotor's URDF is found from its origin's
    directory, as for a scenario file)."""
    if scenario is None:
        return (default() if callable(default) else default), "<env scenario>"
    if isinstance(scenario, Scenario):
        return scenario.to_toml_text(), scenario.origin
    if isinstance(scenario, os.PathLike) or (isinstance(scenario, str) and scenario.endswith(".toml")):
        scn = Scenario.load(os.fspath(scenario))
        return scn.to_toml_text(), scn.origin
    if isinstance(scenario, str):
        return scenario, "<env scenario>"
    raise TypeError(f"scenario must be an aeroarm.Scenario, a path or TOML text, got {type(scenario).__name__}")


def _common(action_mode: str, frame_skip: Any) -> int:
    if action_mode not in ("raw", "residual"):
        raise ValueError(
            f"action_mode = {action_mode!r}: expected 'residual' (added to the paper's law) or 'raw' "
            "(the input, normalized to the actuator ranges)"
        )
    if isinstance(frame_skip, bool) or not isinstance(frame_skip, (int, np.integer)) or not 1 <= frame_skip <= 10**6:
        raise ValueError(f"frame_skip = {frame_skip!r}: expected an int from 1 to 1000000 control periods")
    return int(frame_skip)


class _Task:
    """A task's configuration, of either family: its base scenario and the ranges its episodes'
    parameters are drawn from (``_TASKS``: the planar tasks' ``wall_x`` [m], ``stiffness``
    [N/m] and ``f_ref`` [N]; the 3-D task's ``wall_x``, the yaw of the wall's normal ``wall_yaw``
    [rad] and ``stiffness``)."""

    def __init__(
        self,
        task: str,
        action_mode: str = "residual",
        frame_skip: int = 20,
        residual_scale: float = 0.2,
        scenario: Any = None,
        **ranges: Optional[Sequence[float]],
    ):
        cfg = _TASKS[task]
        names = [p[0] for p in cfg["params"]]
        for k in ranges:
            if k not in names:
                raise TypeError(f"unexpected keyword argument {k!r} for task {task!r} (its ranges: {', '.join(names)})")
        self.task = task
        self.text, self.origin = _scenario_source(scenario, cfg["text"])
        self.frame_skip = _common(action_mode, frame_skip)
        self.action_mode = action_mode
        self.residual_scale = float(residual_scale)
        self.n_params = len(names)
        self.info_names = cfg["info"]
        self._log = [log for _, _, log in cfg["params"]]
        self._ranges = []
        for name, default, log in cfg["params"]:
            v = ranges.get(name)
            r = _range(name, default if v is None else v, positive=log)
            setattr(self, name, r)
            self._ranges.append(r)
        if task in ("dock3d", "dock_multirotor") and max(abs(v) for v in self.wall_yaw) >= math.pi / 2:
            raise ValueError(f"wall_yaw = {self.wall_yaw}: expected |wall_yaw| < pi/2 (the wall faces the vehicle)")
        self._native = getattr(_native, cfg["batch"])

    def batch(self, n: int):
        """``n`` environments in one native batch; its sizes become the task's."""
        b = self._native(self.text, self.task, n, self.action_mode, self.frame_skip, self.residual_scale, self.origin)
        self.obs_dim, self.act_dim = b.obs_dim, b.act_dim
        return b

    def draw(self, rng: np.random.Generator) -> Tuple[np.ndarray, int]:
        """One episode's parameters (in the native batch's order) and realism seed, from ``rng``
        (in that order, each uniform or log-uniform over its range)."""
        p = []
        for (lo, hi), log in zip(self._ranges, self._log):
            p.append(math.exp(rng.uniform(math.log(lo), math.log(hi))) if log else rng.uniform(lo, hi))
        seed = int(rng.integers(0, 2**63 - 1))
        return np.array(p, dtype=np.float64), seed


def _make_task(task: str, **kwargs: Any) -> _Task:
    return _Task(task, **kwargs)


def _spaces(obs_dim: int = OBS_DIM, act_dim: int = 4):
    obs = spaces.Box(low=-np.inf, high=np.inf, shape=(obs_dim,), dtype=np.float32)
    act = spaces.Box(low=-1.0, high=1.0, shape=(act_dim,), dtype=np.float32)
    return obs, act


def _actions(a: Any, shape: Tuple[int, ...]) -> np.ndarray:
    """``a`` as a float64 array of ``shape``, finite; clear errors otherwise."""
    try:
        arr = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"action must be numbers of shape {shape}, got {type(a).__name__}") from None
    if arr.shape != shape:
        if arr.size == math.prod(shape):
            arr = arr.reshape(shape)
        else:
            raise ValueError(f"action must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"action{list(bad)} = {arr[tuple(bad)]} is not finite (NaN or inf)")
    return np.ascontiguousarray(arr)


def _info_dict(row, names: Tuple[str, ...] = _INFO) -> Dict[str, Any]:
    return dict(zip(names, row))


class _AeroarmEnv(gym.Env):
    metadata = {"render_modes": []}
    _task_name = ""

    def __init__(self, **kwargs: Any):
        self._task = _make_task(self._task_name, **kwargs)
        self._batch = self._task.batch(1)
        self.observation_space, self.action_space = _spaces(self._task.obs_dim, self._task.act_dim)
        self._no_params = np.zeros((1, self._task.n_params))
        self._no_seed = np.zeros(1, dtype=np.uint64)
        self._mask = np.zeros(1, dtype=bool)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        params, s = self._task.draw(self.np_random)
        obs = self._batch.reset([0], params[None, :], np.array([s], dtype=np.uint64))
        return obs[0], _info_dict(self._batch.infos()[0], self._task.info_names)

    def step(self, action: Any):
        a = _actions(action, (self._task.act_dim,))
        obs, r, term, trunc = self._batch.step(a[None, :], self._mask, self._no_params, self._no_seed)
        info = _info_dict(self._batch.infos()[0], self._task.info_names)
        return obs[0], float(r[0]), bool(term[0]), bool(trunc[0]), info


class DockEnv(_AeroarmEnv):
    """``aeroarm/Dock-v0``: approach and keep contact with a wall of randomized position
    (``wall_x``, default U[1.0, 1.2] m) and stiffness (``stiffness``, log-uniform [300, 3000] N/m).

    Reward per step: ``contact - gap - 0.1 |theta| - 0.1 max(f_c - 5 N, 0)`` with ``gap`` the end
    effector's distance to the wall (0 in contact, at most 1 m) and ``contact`` 1 in contact; -10
    more on a terminating stop."""

    _task_name = "dock"


class ForcePushEnv(_AeroarmEnv):
    """``aeroarm/ForcePush-v0``: hold the contact force at a set point ``f_ref`` (default U[1, 4]
    N) on a wall at ``wall_x`` (U[1.08, 1.10] m) of ``stiffness`` (log-uniform [500, 2000] N/m).

    Reward per step: ``1 - min(|f_c - f_ref| / f_ref, 2) - 0.1 |theta|``; -10 more on a
    terminating stop."""

    _task_name = "force_push"


class Dock3DEnv(_AeroarmEnv):
    """``aeroarm/Dock3D-v0``: Dock-v0 with the 3-D vehicle (scenario-contract-3d.md's plant,
    actuators and paper's law; 7 inputs). The wall is the plane through ``[wall_x, 0, 0]`` with
    the unit normal ``-[cos(wall_yaw), sin(wall_yaw), 0]`` into the free side, drawn per episode:
    ``wall_x`` U[1.0, 1.2] m, ``wall_yaw`` U[-0.35, 0.35] rad (the vehicle's heading set point
    stays yaw* = 0, so a yawed wall is met obliquely), ``stiffness`` log-uniform [300, 3000] N/m.

    Reward per step: ``contact - gap - 0.1 tilt - 0.1 max(f_c - 5 N, 0)`` with ``gap`` the end
    effector's distance to the plane along its normal (0 in contact, at most 1 m), ``tilt`` the
    angle of the thrust axis from the vertical and ``contact`` 1 in contact; -10 more on a
    terminating stop. Infos: ``t, f_c, in_contact, status, wall_x, wall_yaw, stiffness``."""

    _task_name = "dock3d"


class DockMultirotorEnv(_AeroarmEnv):
    """``aeroarm/DockMultirotor-v0``: the hexacopter370 with its 3-DOF revolute arm
    (``models/hexacopter370_flying_arm_3.urdf``; base scenario ``DOCK_MULTIROTOR`` in
    ``_scenarios.py``) hovers at z = 1 m with the arm reaching forward and must bring its gripper
    onto a wall and keep it there. The wall is the plane through ``[wall_x, 0, 0]`` with the unit
    normal ``-[cos(wall_yaw), sin(wall_yaw), 0]``, drawn per episode: ``wall_x`` U[0.30, 0.42] m
    (the gripper starts about 0.24 m ahead of the base), ``wall_yaw`` U[-0.35, 0.35] rad,
    ``stiffness`` log-uniform [200, 2000] N/m. 5 s.

    Action (float32, ``3 + joints``, in [-1, 1]): the geometric SE(3) law with its rotor
    allocation stays inside and flies the base; ``a[0:3]`` offsets its position set point by
    ``0.25 m * a`` (both modes: ``a = 0`` hovers where it started, which never docks), ``a[3:]``
    are the arm's joint efforts: ``action_mode="residual"`` adds ``residual_scale * a * (hi - lo)
    / 2`` to the law's joint PD, ``"raw"`` replaces it by ``lo + (a + 1)(hi - lo) / 2`` (the URDF
    effort ranges). Raw rotor thrusts are not an action: a hexacopter flown from thrusts held
    for 20 ms tips over within a few decisions.

    Reward per step: Dock3D-v0's, ``contact - gap - 0.1 tilt - 0.1 max(f_c - 5 N, 0)``; -10 more on
    a terminating stop: below the ground (``crashed``), tilt over 1 rad (``limit``: a flip), the
    base more than 1 m from its start (``limit``: the task's envelope), a non-finite state
    (``diverged``). Truncation at 5 s. Infos: ``t, f_c, in_contact, status, wall_x, wall_yaw,
    stiffness``. Default ``frame_skip`` 10 (50 Hz decisions at the 500 Hz control rate: 250 steps
    an episode)."""

    _task_name = "dock_multirotor"

    def __init__(self, frame_skip: int = 10, **kwargs: Any):
        super().__init__(frame_skip=frame_skip, **kwargs)


class AeroarmVectorEnv(VectorEnv):
    """N environments of one task stepped in Rust in parallel with the GIL released (autoreset
    mode NEXT_STEP: the step after an episode ends resets that environment and returns its first
    observation with reward 0). Seeding follows Gymnasium: ``reset(seed=s)`` seeds environment i
    with ``s + i``, so the batch equals N single envs reset with those seeds."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}
    _task_name = ""

    def __init__(self, num_envs: int = 1, **kwargs: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r}: expected an int >= 1")
        kwargs.pop("max_episode_steps", None)
        self._task = _make_task(self._task_name, **kwargs)
        self.num_envs = int(num_envs)
        self._batch = self._task.batch(self.num_envs)
        self.single_observation_space, self.single_action_space = _spaces(self._task.obs_dim, self._task.act_dim)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs: list = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False

    def reset(self, *, seed: Any = None, options: Optional[dict] = None):
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        else:
            try:
                seeds = list(seed)
            except TypeError:
                raise TypeError(f"reset: seed must be None, an int or {n} ints, got {type(seed).__name__}") from None
            if len(seeds) != n:
                raise ValueError(f"reset: {len(seeds)} seeds for {n} environments")
        for i, s in enumerate(seeds):
            if s is not None and (isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0):
                raise TypeError(f"reset: seed {s!r} for environment {i}: expected None or an int >= 0")
            s = None if s is None else int(s)
            if s is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(s)
        params = np.zeros((n, self._task.n_params))
        rs = np.zeros(n, dtype=np.uint64)
        for i in range(n):
            params[i], rs[i] = self._task.draw(self._rngs[i])
        obs = self._batch.reset(list(range(n)), params, rs)
        self._autoreset[:] = False
        self._started = True
        return obs, self._infos()

    def step(self, actions: Any):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = _actions(actions, (self.num_envs, self._task.act_dim))
        params = np.zeros((self.num_envs, self._task.n_params))
        rs = np.zeros(self.num_envs, dtype=np.uint64)
        for i in np.flatnonzero(self._autoreset):
            params[i], rs[i] = self._task.draw(self._rngs[i])
        obs, r, term, trunc = self._batch.step(a, self._autoreset, params, rs)
        self._autoreset = term | trunc
        return obs, r, term, trunc, self._infos()

    def _infos(self) -> Dict[str, Any]:
        rows = self._batch.infos()
        cols = list(zip(*rows))
        names = self._task.info_names
        out: Dict[str, Any] = {}
        ones = np.ones(self.num_envs, dtype=bool)
        for name, col in zip(names, cols):
            out[name] = np.array(col, dtype=object if name == "status" else None)
            out["_" + name] = ones
        return out

    def close_extras(self, **kwargs: Any) -> None:
        pass


class DockVectorEnv(AeroarmVectorEnv):
    """The native vector env of ``aeroarm/Dock-v0``."""

    _task_name = "dock"


class ForcePushVectorEnv(AeroarmVectorEnv):
    """The native vector env of ``aeroarm/ForcePush-v0``."""

    _task_name = "force_push"


class Dock3DVectorEnv(AeroarmVectorEnv):
    """The native vector env of ``aeroarm/Dock3D-v0``."""

    _task_name = "dock3d"


class DockMultirotorVectorEnv(AeroarmVectorEnv):
    """The native vector env of ``aeroarm/DockMultirotor-v0``."""

    _task_name = "dock_multirotor"

    def __init__(self, num_envs: int = 1, frame_skip: int = 10, **kwargs: Any):
        super().__init__(num_envs, frame_skip=frame_skip, **kwargs)


def _register() -> None:
    for name, env, venv in (
        ("aeroarm/Dock-v0", "aeroarm.gym:DockEnv", "aeroarm.gym:DockVectorEnv"),
        ("aeroarm/ForcePush-v0", "aeroarm.gym:ForcePushEnv", "aeroarm.gym:ForcePushVectorEnv"),
        ("aeroarm/Dock3D-v0", "aeroarm.gym:Dock3DEnv", "aeroarm.gym:Dock3DVectorEnv"),
        ("aeroarm/DockMultirotor-v0", "aeroarm.gym:DockMultirotorEnv", "aeroarm.gym:DockMultirotorVectorEnv"),
    ):
        if name not in gym.registry:
            gym.register(id=name, entry_point=env, vector_entry_point=venv)


_register()
