"""Shared fixtures: the repository, the `aeroarm` CLI binary the results are compared with."""

from __future__ import annotations

import csv
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]


def _binary() -> Path:
    if os.environ.get("AEROARM_BIN"):
        return Path(os.environ["AEROARM_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "aeroarm"


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> Path:
    b = _binary()
    if not b.exists():
        pytest.fail(f"the aeroarm CLI is not built at {b}: run `cargo build --release -p aeroarm` (or set AEROARM_BIN)")
    return b


def shipped_scenario(name: str, rel: str, values: dict | None = None):
    """A module-scoped fixture `name`: the shipped scenario `scenarios/<rel>`, with `values` set
    (`docking3 = shipped_scenario("docking3", "3d/docking_3d.toml")` in a test module)."""

    @pytest.fixture(scope="module", name=name)
    def scenario():
        import aeroarm

        s = aeroarm.Scenario.load(REPO / "scenarios" / rel)
        return s.with_values(values) if values else s

    return scenario


def run_cli(cli: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    p = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, cwd=REPO)
    if check and p.returncode not in (0,):
        raise AssertionError(f"aeroarm {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


#: summary.json's wall-clock fields (the only ones that differ between two runs)
WALL_CLOCK = {"wall_clock_s", "steps_per_s", "real_time_factor"}


def strip_wall_clock(summary: dict) -> dict:
    """A summary without its wall-clock fields (which it must have)."""
    assert WALL_CLOCK <= set(summary)
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK}


def cli_run(cli: Path, scn, tmp: Path):
    """`aeroarm run` of scenario `scn` (an `aeroarm.Scenario`, written to `tmp`), a physical stop
    allowed: its trajectory.csv's columns, its summary.json and its output directory."""
    src = tmp / "scenario.toml"
    src.write_text(scn.to_toml_text())
    out = tmp / "out"
    p = run_cli(cli, "run", src, "--out", out, "--quiet", "--no-plots", "--no-view", check=False)
    assert p.returncode in (0, 3, 4, 5), p.stderr
    return read_trajectory(out / "trajectory.csv"), json.loads((out / "summary.json").read_text()), out


def python_open_loop_replays_the_cli(cli: Path, scn, u: list, tmp: Path, n_state: int, reference_keys: set):
    """`scn` (an open-loop scenario of input `u`) run by `aeroarm run` and by `aeroarm.run` with a
    Python law that returns `u`: the law is called at every control sample
    (more than 500) with the state (`n_state` float64s) and a reference holding
    `reference_keys`; the run's status and every column are the CLI's, bit for bit, and the
    summary names the Python controller. The run, the CLI's summary and the law's call times."""
    import aeroarm

    ref, ref_summary, _ = cli_run(cli, scn, tmp)
    calls = []

    def open_loop(t, state, reference):
        calls.append(t)
        assert state.shape == (n_state,) and state.dtype == np.float64
        assert set(reference) >= reference_keys
        return u

    run = aeroarm.run(scn, controller=open_loop)
    assert len(calls) == ref_summary["control_samples"] > 500
    assert run.status == ref_summary["status"]
    for name in ref:
        assert same(run.columns[name], ref[name]), name
    assert run.summary["controller"] == "python"
    return run, ref_summary, calls


def commanded_replays_the_open_loop(ol, u: list, columns, skip=()) -> str:
    """An `aeroarm.Simulator` of `ol` (an open-loop scenario of input `u`) stepped with `u` as
    its external command reproduces `aeroarm.run(ol)`: the same status and, bit for bit, every
    column of `columns` but `skip`; the status."""
    import aeroarm

    sim = aeroarm.Simulator(ol, record=True)
    sim.reset(seed=3)
    while not sim.step(u):
        pass
    ref = aeroarm.run(ol)
    assert sim.status == ref.status
    for name in columns:
        if name not in skip:
            assert same(sim.columns[name], ref.columns[name]), name
    return sim.status


def refused_alike(cli: Path, path: Path, text: str):
    """Write `text` to `path`: `aeroarm validate` refuses it (exit 2) and `aeroarm.Scenario.load`
    raises an `aeroarm.ScenarioError` (a `ValueError`) whose message is the CLI's; the error."""
    import aeroarm

    path.write_text(text)
    p = run_cli(cli, "validate", path, check=False)
    assert p.returncode == 2, p.stderr
    with pytest.raises(aeroarm.ScenarioError) as e:
        aeroarm.Scenario.load(path)
    assert isinstance(e.value, ValueError)
    assert p.stderr.strip() == f"error: {e.value}"
    return e.value


def read_trajectory(path: Path) -> dict:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


def same(a: np.ndarray, b: np.ndarray) -> bool:
    """Bitwise equal, NaN equal to NaN."""
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def vector_env_equals_single_envs(env_id: str, n: int, seed: int, steps: int, rng_seed: int, each=None, **kw) -> int:
    """Step `gym.make_vec(env_id, num_envs=n)` (the native vector env) and `n` single envs
    `gym.make(env_id)` with the same seeds (`seed + i`) and seeded random actions in [-1, 1], for
    `steps` steps across the episodes' ends (NEXT_STEP autoreset: the step after an end resets):
    every observation, reward, terminated and truncated bit for bit equal. `each(i, vinfo, info,
    r, terminated)` checks more per env and step (the single env's info, its reward). Returns how
    many episodes ended."""
    import gymnasium as gym

    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)
    envs = [gym.make(env_id, **kw).unwrapped for _ in range(n)]
    vobs, _ = venv.reset(seed=seed)
    sobs = np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(envs)])
    assert np.array_equal(vobs, sobs)
    rng = np.random.default_rng(rng_seed)
    pending = [False] * n
    ends = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, size=(n, envs[0].action_space.shape[0])).astype(np.float32)
        vobs, vr, vterm, vtrunc, vinfo = venv.step(a)
        for i, e in enumerate(envs):
            if pending[i]:  # NEXT_STEP autoreset: this step resets
                o, info = e.reset()
                r, te, tr = 0.0, False, False
                pending[i] = False
            else:
                o, r, te, tr, info = e.step(a[i])
                pending[i] = te or tr
                ends += te or tr
            assert np.array_equal(vobs[i], o), i
            assert vr[i] == r and vterm[i] == te and vtrunc[i] == tr
            if each is not None:
                each(i, vinfo, info, r, te)
    venv.close()
    return ends


def registered_with_a_native_vector_env(env_id: str, env_cls, vec_cls, n: int, obs_dim: int) -> None:
    """`env_id` is registered: `gym.make` gives an `env_cls`, `gym.make_vec` the native `vec_cls`
    (an `AeroarmVectorEnv`) whose reset and step give `n` observations of `obs_dim` float32s in
    its observation space, the per-env info (time, contact, status, the drawn wall), and `n`
    rewards and flags."""
    import gymnasium as gym
    from aeroarm.gym import AeroarmVectorEnv

    assert env_id in gym.registry
    env = gym.make(env_id)
    assert isinstance(env.unwrapped, env_cls)
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    assert isinstance(venv, vec_cls) and isinstance(venv, AeroarmVectorEnv)
    obs, info = venv.reset(seed=0)
    assert obs.shape == (n, obs_dim) and obs.dtype == np.float32 and venv.observation_space.contains(obs)
    assert set(info) >= {"t", "f_c", "in_contact", "status", "wall_x", "wall_yaw", "stiffness"}
    obs, r, term, trunc, info = venv.step(venv.action_space.sample())
    assert r.shape == term.shape == trunc.shape == (n,)
    venv.close()


def zero_action_episode(env, seed: int):
    """Reset `env` with `seed` and step it with zero actions to its episode's end: every step's
    time `info["t"]`, and the last step's terminated, truncated and info."""
    env.reset(seed=seed)
    ts = []
    while True:
        _, _, te, tr, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        ts.append(info["t"])
        if te or tr:
            return ts, te, tr, info
