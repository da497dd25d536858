"""aeroarm: a planar ducted-fan UAV with a 2-DOF prismatic arm pushing on a compliant wall, its
3-D extension (a 3-joint arm, walls as planes of any orientation), and multirotors carrying
revolute arms read from URDF.

The Python face of the Rust toolkit: the same scenario files, the same runner (zero-order hold at
``controller.rate``, clamping to the actuator ranges, sensor/actuator/disturbance models, metrics,
recording) and the same output files as the ``aeroarm`` command-line tool. A scenario with
``[plant] model = "full-3d"`` is a 3-D one, with the 3-D columns (``COLUMNS3``) and 7 inputs;
one with ``"multirotor"`` a multirotor, with the columns of its URDF's joints and its rotors
(``q_<joint>``, ``thrust_<i>``, ...) and the inputs ``Scenario.input_names``. Every family runs
through the same runner and the same classes. See docs/python.md.

>>> import aeroarm
>>> scn = aeroarm.Scenario.load("scenarios/docking.toml")
>>> run = aeroarm.run(scn)
>>> run.columns["f_c"].max(), run.status
"""

from __future__ import annotations

import csv as _csv
import io as _io
import json as _json
import os as _os
from pathlib import Path as _Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import Law, Multibody, Scenario, ScenarioError

__version__: str = _native.__version__

#: The trajectory.csv column names of a planar run, in file order (``run.columns`` has these keys).
COLUMNS: tuple = tuple(_native.column_names())

#: The trajectory.csv column names of a 3-D run, in file order: the 3-D contract's 43 columns,
#: then the extensions (``run.columns`` of a 3-D run has these keys).
COLUMNS3: tuple = tuple(_native.column_names_3d())

#: What each of the 25 numbers of a 3-D state is, as a Python controller gets it and
#: ``Simulator.state`` gives it: ``q = [x, y, z, roll, pitch, yaw, d_m, d_l, d_e]`` and
#: ``q_dot`` (Euler rates) in the contract's order, the body rates ``omega``, the unit attitude
#: quaternion ``[qw, qx, qy, qz]``.
STATE3_NAMES: tuple = tuple(_native.state3_names())

__all__ = [
    "COLUMNS",
    "COLUMNS3",
    "STATE3_NAMES",
    "Campaign",
    "Law",
    "Multibody",
    "Run",
    "Scenario",
    "ScenarioError",
    "Simulator",
    "check",
    "run",
    "sweep",
    "sweep_csv",
]

PathLike = Union[str, "_os.PathLike[str]"]


def _scenario(scn: Any, what: str = "scenario") -> Scenario:
    if isinstance(scn, Scenario):
        return scn
    if isinstance(scn, (str, _os.PathLike)):
        return Scenario.load(_os.fspath(scn))
    raise TypeError(f"{what} must be an aeroarm.Scenario or a path to a scenario file, got {type(scn).__name__}")


def _optional_pandas():
    try:
        import pandas  # noqa: F401
    except ImportError:
        return None
    return pandas


class Run:
    """A finished run: ``columns`` (trajectory.csv's columns as numpy arrays: ``COLUMNS`` for a
    planar run, ``COLUMNS3`` for a 3-D one, a multirotor's table for a multirotor run),
    ``summary`` (summary.json's content), ``status``, ``family``, ``is_3d``; ``to_pandas()``,
    ``save(dir)``."""

    def __init__(self, native: "_native.RunResult"):
        self._native = native
        array = native.array()
        names = native.column_names()
        self.columns: Dict[str, np.ndarray] = {name: array[i] for i, name in enumerate(names)}
        self.summary: Dict[str, Any] = _json.loads(native.summary_json())

    @property
    def is_3d(self) -> bool:
        """Whether it is a 3-D run (``plant.model = "full-3d"``)."""
        return self._native.is_3d

    @property
    def family(self) -> str:
        """The plant family: ``"planar"``, ``"3d"`` or ``"multirotor"``."""
        return self._native.family

    @property
    def status(self) -> str:
        """summary.json's status: ``ok``, ``diverged``, ``crashed`` or ``limit``."""
        return self.summary["status"]

    def __len__(self) -> int:
        return len(self._native)

    def __repr__(self) -> str:
        return f"Run(status={self.status!r}, rows={len(self)}, scenario={self.summary.get('scenario')!r})"

    def to_pandas(self):
        """The columns as a pandas DataFrame (needs pandas)."""
        pd = _optional_pandas()
        if pd is None:
            raise ImportError("Run.to_pandas() needs pandas: pip install pandas")
        return pd.DataFrame(self.columns)

    def save(self, dir: PathLike, force: bool = False, mcap: Optional[bool] = None) -> _Path:
        """Write trajectory.csv and summary.json into ``dir`` as ``aeroarm run --out dir`` does:
        the same bytes (the summary's wall-clock fields aside), the same directory marker and
        checks (an earlier run there is replaced; files aeroarm did not write, or another kind of
        result, raise FileExistsError unless ``force``). ``aeroarm plot DIR`` and ``aeroarm view
        DIR`` draw the figures and the page from them.

        ``mcap=True`` also writes trajectory.mcap and metadata.yaml (ROS 2 messages: the
        directory is a rosbag2 bag, docs/ros2.md) with ``aeroarm run --mcap``'s writer;
        ``mcap=None`` (default) does what the scenario's ``[output] mcap`` says, as ``aeroarm
        run`` does. Planar and 3-D runs have it; ``mcap=True`` on a multirotor run raises
        ValueError (not written for that family yet) and writes nothing."""
        d = _Path(dir)
        if mcap is not None and not isinstance(mcap, bool):
            raise TypeError(f"mcap must be True, False or None, got {type(mcap).__name__}")
        self._native.save(_os.fspath(d), bool(force), mcap)
        return d


def run(scenario: Union[Scenario, PathLike], controller: Any = None) -> Run:
    """Run ``scenario`` to its end with its own controller, or with ``controller``: an object
    with ``update(t, state, reference) -> [T, F, f_m, f_e]`` or a plain callable with that
    signature (``state`` the 10 measured numbers ``[q, q_dot]`` as a numpy array, ``reference``
    a dict of the reference sample). It runs through the same runner as the shipped laws. An
    exception inside it stops the run and is re-raised with its traceback.

    A 3-D scenario takes the same kind of controller: ``state`` is then the 25 measured numbers
    of ``STATE3_NAMES`` (``q``, ``q_dot``, body rates, quaternion), ``reference`` has ``x, y, z,
    yaw, d_m, d_l, d_e, f_c`` (each with ``_dot``, ``_ddot``, ``_dddot``), and it returns the 7
    inputs ``[T, F_x, F_y, tau_z, f_m, f_l, f_e]`` (or a dict with ``u`` and optionally
    ``attitude_c`` and ``v_c``, 3 numbers each).

    A multirotor scenario's law gets ``state`` as ``scenario.state_names`` (position, ZYX
    Euler angles, the joints by URDF name, velocity, body rates, joint rates, quaternion),
    ``reference`` with ``x, y, z, yaw, f_c`` and ``q_<joint>`` (each with ``_dot``, ``_ddot``,
    ``_dddot``), and returns ``scenario.input_names``: the rotor thrusts ``T_1 .. T_r`` then the
    joint efforts ``tau_<joint>`` (or a dict with ``u``)."""
    return Run(_native.run(_scenario(scenario), controller))


def check(scenario: Union[Scenario, PathLike]) -> Dict[str, Any]:
    """The paper's design conditions for ``scenario`` (what ``aeroarm check`` evaluates):
    ``conditions`` (a list of dicts: id, group, name, equation, value, relation, limit, unit,
    holds, margins), ``verdict``, ``passes``, ``failed``, ``notes``, ``attitude_loop``. A 3-D
    scenario gives the 3-D conditions (per component and per axis; ``attitude_loop`` is then a
    list of the roll, pitch and yaw loops), as ``aeroarm check`` does; a multirotor scenario
    gives the multirotor's conditions (the vehicle's, the set-up's, the configured law's) with
    ``aeroarm check --json``'s keys plus ``passes`` and ``verdict``."""
    return _json.loads(_native.check(_scenario(scenario)))


class Simulator:
    """One run advanced one control period at a time.

    ``step(u=None)`` holds ``u = [T, F, f_m, f_e]`` for one period (clamped to the actuator
    ranges, through the actuator model), or lets the scenario's own law command when ``u`` is
    None. ``reset(seed=None)`` starts again (``seed`` reseeds sensors and disturbances).

    On a 3-D scenario ``u`` is the 7 inputs ``[T, F_x, F_y, tau_z, f_m, f_l, f_e]``, ``state``
    and ``measured`` the 25 numbers of ``STATE3_NAMES`` and ``plant_state`` the 19 integrated
    ones (position, quaternion, joints, inertial velocity, body rates, joint rates).

    On a multirotor scenario ``u`` is ``scenario.input_names`` (rotor thrusts, then joint
    efforts), ``state`` and ``measured`` are ``scenario.state_names`` and ``plant_state`` the 37
    integrated numbers (docs/python.md, "Multirotor scenarios")."""

    def __init__(self, scenario: Union[Scenario, PathLike], record: bool = False):
        self.scenario = _scenario(scenario)
        self._sim = _native.Simulator(self.scenario, record)

    def reset(self, seed: Optional[int] = None) -> np.ndarray:
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
                raise TypeError(f"seed must be an int or None, got {type(seed).__name__}")
            if not 0 <= int(seed) < 2**64:
                raise ValueError(f"seed = {seed}: expected 0 <= seed < 2**64")
            seed = int(seed)
        self._sim.reset(seed)
        return self.state

    def step(self, u: Optional[Sequence[float]] = None) -> bool:
        """Advance one control period; returns whether the run is over."""
        return self._sim.step(u)

    @property
    def is_3d(self) -> bool:
        return self._sim.is_3d

    @property
    def family(self) -> str:
        """The plant family: ``"planar"``, ``"3d"`` or ``"multirotor"``."""
        return self._sim.family

    @property
    def state_names(self) -> tuple:
        """What each number of ``state`` (and ``measured``) is."""
        return tuple(self.scenario.state_names)

    @property
    def t(self) -> float:
        return self._sim.t

    @property
    def state(self) -> np.ndarray:
        """The true state: planar ``[q, q_dot]`` (10), 3-D the 25 numbers of ``STATE3_NAMES``."""
        return self._sim.state

    @property
    def plant_state(self) -> np.ndarray:
        """The integrated state: planar as ``state``; 3-D the 19 numbers ``[p, quaternion w x y z
        (as integrated), d_m d_l d_e, p_dot, omega, joint rates]``."""
        return self._sim.plant_state

    @property
    def measured(self) -> np.ndarray:
        return self._sim.measured

    @property
    def measured_contact_force(self) -> float:
        """The force sensor's reading at the latest control sample [N]."""
        return self._sim.measured_contact_force

    @property
    def applied(self) -> np.ndarray:
        return self._sim.applied

    @property
    def in_contact(self) -> bool:
        return self._sim.in_contact

    @property
    def contact_force(self) -> float:
        return self._sim.contact_force

    @property
    def done(self) -> bool:
        return self._sim.done

    @property
    def status(self) -> str:
        return self._sim.status

    def summary(self) -> Dict[str, Any]:
        """summary.json's content for the run so far (complete once ``done``)."""
        return _json.loads(self._sim.summary_json())

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """The rows recorded so far (``record=True``), as trajectory.csv's columns."""
        array = self._sim.array()
        return {name: array[i] for i, name in enumerate(self._sim.column_names())}


# --- campaigns --------------------------------------------------------------------------------


def _campaign_source(path_or_text: Any):
    """(text, origin, base_dir, name) of a campaign given as a path or as TOML text."""
    if isinstance(path_or_text, _os.PathLike) or (
        isinstance(path_or_text, str) and "\n" not in path_or_text and path_or_text.endswith(".toml")
    ):
        p = _Path(path_or_text)
        text = _native.read_sweep(_os.fspath(p))
        return text, str(p), str(p.parent if str(p.parent) else "."), p.stem
    if isinstance(path_or_text, str):
        return path_or_text, "<string>", ".", "sweep"
    raise TypeError(f"sweep takes a campaign file path or its TOML text, got {type(path_or_text).__name__}")


class Campaign:
    """A campaign (sweep file) checked and ready to run anywhere: it holds the file's text and
    its base scenario's text, so it pickles to workers that do not share this file system.

    ``run_shard(k, n)`` is ``aeroarm sweep --shard k/n``'s runs.csv text; ``merge(parts)`` joins
    shards' texts as ``aeroarm merge`` does; ``table(text)`` reads runs.csv text into a DataFrame
    (or a dict of arrays without pandas)."""

    def __init__(self, text: str, origin: str = "<string>", base_dir: PathLike = ".", name: str = "sweep"):
        self.text, self.origin, self.name = text, origin, name
        self.total, self.keys, self.base_path, self.base_text = _native.sweep_plan(text, origin, _os.fspath(base_dir), name)

    @classmethod
    def load(cls, path_or_text: Any) -> "Campaign":
        """A campaign from a sweep file's path, or from its TOML text (``base`` relative to the
        current directory)."""
        if isinstance(path_or_text, Campaign):
            return path_or_text
        return cls(*_campaign_source(path_or_text))

    def run_shard(self, k: int = 1, n: int = 1, threads: int = 0) -> str:
        """The runs.csv text (header and rows) of shard ``k`` of ``n`` (1-based), run on
        ``threads`` threads (0: all cores) with the GIL released."""
        return _native.sweep_runs_csv(self.text, self.origin, self.base_path, self.base_text, self.name, int(k), int(n), int(threads))

    def merge(self, parts: Sequence[str]) -> str:
        """Join shards' runs.csv texts (every run exactly once) into the campaign's."""
        parts = list(parts)
        return parts[0] if len(parts) == 1 else _native.merge_runs_csv(parts, self.total)

    @staticmethod
    def table(text: str):
        """runs.csv text as a pandas DataFrame (a dict of numpy arrays without pandas)."""
        return _table_from_csv(text)

    def __repr__(self) -> str:
        return f"Campaign({self.name!r}, {self.total} runs, keys={self.keys})"


def _run_shard(campaign: "Campaign", k: int, n: int, threads: int) -> str:
    return campaign.run_shard(k, n, threads)


def sweep_csv(
    path_or_text: Union[PathLike, str, "Campaign"],
    client: Any = None,
    shards: Optional[int] = None,
    threads: Optional[int] = None,
) -> str:
    """The campaign's runs.csv text, byte for byte what ``aeroarm sweep`` writes.

    Without ``client`` the runs go on this machine's cores. With a ``dask.distributed.Client``
    the campaign is cut into ``shards`` shards (default: the cluster's total threads) exactly as
    ``aeroarm sweep --shard k/n`` cuts it; the shards run on the workers (each on ``threads``
    threads, default 1) and are joined as ``aeroarm merge`` joins them."""
    c = Campaign.load(path_or_text)
    if client is None:
        n = 1 if shards is None else int(shards)
        return c.merge([c.run_shard(k, n, 0 if threads is None else threads) for k in range(1, n + 1)])
    if shards is None:
        nthreads = client.nthreads()
        shards = max(1, sum(nthreads.values())) if nthreads else 1
    n = max(1, min(int(shards), max(c.total, 1)))
    t = 1 if threads is None else int(threads)
    futures = client.map(_run_shard, [c] * n, range(1, n + 1), [n] * n, [t] * n, pure=False)
    return c.merge(client.gather(futures))


def _table_from_csv(text: str):
    pd = _optional_pandas()
    if pd is not None:
        return pd.read_csv(_io.StringIO(text), keep_default_na=False, na_values=["NaN", "nan"], dtype={"reason": str})
    rows = list(_csv.reader(_io.StringIO(text)))
    header, body = rows[0], rows[1:]
    out: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        col = [r[j] for r in body]
        try:
            if name in ("index", "grid_index", "sample", "pass"):
                out[name] = np.array([int(v) for v in col], dtype=np.int64)
            elif name == "seed":
                out[name] = np.array([int(v) for v in col], dtype=np.uint64)
            else:
                out[name] = np.array([float(v) for v in col], dtype=np.float64)
        except ValueError:
            out[name] = np.array(col, dtype=object)
    return out


def sweep(
    path_or_text: Union[PathLike, str],
    client: Any = None,
    shards: Optional[int] = None,
    threads: Optional[int] = None,
):
    """Run a campaign (a sweep file's path or its TOML text) and return its runs table: a pandas
    DataFrame when pandas is installed, else a dict of numpy arrays, with exactly the rows and
    columns of ``aeroarm sweep``'s runs.csv. ``client``: a ``dask.distributed.Client`` to map the
    shards over its workers (see :func:`sweep_csv`)."""
    return _table_from_csv(sweep_csv(path_or_text, client=client, shards=shards, threads=threads))
