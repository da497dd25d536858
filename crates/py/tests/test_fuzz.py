"""Bad input to every entry point: a clear Python exception (ValueError, TypeError, OSError,
RuntimeError, aeroarm.ScenarioError), never a crash or a Rust panic (pyo3's PanicException is a
BaseException, so it fails these tests)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import aeroarm

CLEAR = (ValueError, TypeError, OSError, RuntimeError, KeyError, OverflowError)
N = 300


def junk(rng: np.random.Generator):
    """A random, mostly wrong, input."""
    pool = [
        lambda: None,
        lambda: True,
        lambda: int(rng.integers(-(2**62), 2**62)),
        lambda: 2**70,
        lambda: float(rng.normal()) * 10 ** float(rng.integers(-5, 300)),
        lambda: math.nan,
        lambda: math.inf,
        lambda: -math.inf,
        lambda: "x" * int(rng.integers(0, 5)),
        lambda: b"\x00\xff",
        lambda: [],
        lambda: [float(v) for v in rng.normal(size=int(rng.integers(0, 7)))],
        lambda: [math.nan] * 4,
        lambda: [1.0, "a", 2.0, 3.0],
        lambda: rng.normal(size=tuple(int(d) for d in rng.integers(0, 5, size=int(rng.integers(0, 3))))),
        lambda: rng.integers(0, 3, size=4).astype(np.int8),
        lambda: np.array([1, 2, 3, 4], dtype=object),
        lambda: np.full(4, np.inf),
        lambda: {"u": [1.0, 2.0]},
        lambda: {"u": [1.0, 2.0, 3.0, 4.0], "v_c": [1.0]},
        lambda: {"x": 1},
        lambda: object(),
        lambda: (1, 2, 3, 4),
        lambda: range(4),
    ]
    return pool[int(rng.integers(len(pool)))]()


def clear(f, *args):
    try:
        f(*args)
    except CLEAR:
        pass


@pytest.fixture(scope="module")
def scn(repo):
    return aeroarm.Scenario.load(repo / "scenarios/docking.toml").with_values({"duration": 0.05})


def test_scenario_text_and_values(scn):
    rng = np.random.default_rng(1)
    keys = ["contact.stiffness", "controller.rate", "duration", "initial.q[2]", "initial.q[9]", "plant", "", ".", "a..b",
            "sim.step", "controller.kind", "reference.x", "limits.max_tilt", "x" * 300, "initial.q", "sensors.noise.x"]  # fmt: skip
    lines = ["duration = ", "[plant]", "uav_mass = -1", "= 3", "[[grid]]", "x = [", '"', "rate = 1e400", "\x00",
             "duration = 1.0", "[controller]\nkind = 'nope'", "[sim]\nstep = 0.0"]  # fmt: skip
    for _ in range(N):
        clear(scn.with_values, {keys[int(rng.integers(len(keys)))]: junk(rng)})
        text = "\n".join(lines[int(i)] for i in rng.integers(0, len(lines), size=int(rng.integers(0, 5))))
        clear(aeroarm.Scenario.from_toml, text)
        clear(scn.with_values, junk(rng))
        clear(aeroarm.Scenario.load, junk(rng))
        clear(aeroarm.run, junk(rng))
        clear(aeroarm.check, junk(rng))
        clear(aeroarm.sweep_csv, text + "\n")


def test_controllers_returning_junk(scn):
    rng = np.random.default_rng(2)
    for _ in range(N):
        value = junk(rng)
        clear(aeroarm.run, scn, lambda t, s, r, v=value: v)
    clear(aeroarm.run, scn, lambda: 0)  # wrong signature: a TypeError from the call


def test_simulator_steps_with_junk(scn):
    rng = np.random.default_rng(3)
    sim = aeroarm.Simulator(scn)
    for _ in range(N):
        clear(sim.step, junk(rng))
        clear(sim.reset, junk(rng))
        if sim.done:
            sim.reset()
    assert sim.t >= 0.0


def test_envs_with_junk():
    gym = pytest.importorskip("gymnasium")
    import aeroarm.gym

    rng = np.random.default_rng(4)
    env = aeroarm.gym.DockEnv(frame_skip=100)
    env.reset(seed=0)
    venv = gym.make_vec("aeroarm/ForcePush-v0", num_envs=4, vectorization_mode="vector_entry_point", frame_skip=100)
    venv.reset(seed=0)
    for _ in range(N):
        clear(env.step, junk(rng))
        clear(venv.step, junk(rng))
        clear(lambda: venv.reset(seed=junk(rng)))
        clear(lambda: aeroarm.gym.DockEnv(frame_skip=junk(rng)))
        clear(lambda: aeroarm.gym.ForcePushEnv(wall_x=junk(rng)))
        clear(lambda: aeroarm.gym.DockEnv(residual_scale=junk(rng)))
    env.reset(seed=1)
    obs, *_ = env.step(np.zeros(4))
    assert np.all(np.isfinite(obs))


# --- the 3-D entry points ---------------------------------------------------------------------


def junk3(rng: np.random.Generator):
    """A random, mostly wrong, input for the 3-D entry points (7 inputs, 3-vectors)."""
    pool = [
        lambda: [math.nan] * 7,
        lambda: np.full(7, -np.inf),
        lambda: [float(v) for v in rng.normal(size=7) * 10 ** float(rng.integers(-5, 300))],
        lambda: np.array([1, 2, 3, 4, 5, 6, 7], dtype=object),
        lambda: [1.0, 2.0, 3.0, "x", 5.0, 6.0, 7.0],
        lambda: {"u": [18.0, 0, 0, 0, 1.0, 0, 0], "attitude_c": [1.0]},
        lambda: {"u": [18.0, 0, 0, 0, 1.0, 0, 0], "v_c": "abc"},
        lambda: {"u": [18.0, 0, 0, 0, 1.0, 0, 0], "attitude_c": [math.nan] * 3, "v_c": np.zeros(3)},
        lambda: rng.normal(size=(7, 1)),
    ]
    if rng.random() < 0.5:
        return pool[int(rng.integers(len(pool)))]()
    return junk(rng)


@pytest.fixture(scope="module")
def scn3(repo):
    return aeroarm.Scenario.load(repo / "scenarios/3d/docking_3d.toml").with_values({"duration": 0.05})


def test_3d_scenario_values(scn3):
    rng = np.random.default_rng(11)
    keys = ["contact.wall_normal", "contact.wall_point", "plant.uav_inertia", "initial.q[5]", "controller.kp_yaw",
            "actuators.yaw_torque", "reference.yaw", "plant.model", "controller.input", "limits.d_l"]  # fmt: skip
    for _ in range(N):
        clear(scn3.with_values, {keys[int(rng.integers(len(keys)))]: junk3(rng)})


def test_3d_controllers_returning_junk(scn3):
    rng = np.random.default_rng(12)
    for _ in range(N):
        value = junk3(rng)
        clear(aeroarm.run, scn3, lambda t, s, r, v=value: v)


def test_3d_simulator_steps_with_junk(scn3):
    rng = np.random.default_rng(13)
    sim = aeroarm.Simulator(scn3)
    for _ in range(N):
        clear(sim.step, junk3(rng))
        clear(sim.reset, junk(rng))
        if sim.done:
            sim.reset()
    assert sim.t >= 0.0 and sim.state.shape == (25,)


def test_dock3d_with_junk():
    gym = pytest.importorskip("gymnasium")
    import aeroarm.gym

    rng = np.random.default_rng(14)
    env = aeroarm.gym.Dock3DEnv(frame_skip=100)
    env.reset(seed=0)
    venv = gym.make_vec("aeroarm/Dock3D-v0", num_envs=4, vectorization_mode="vector_entry_point", frame_skip=100)
    venv.reset(seed=0)
    for _ in range(N):
        clear(env.step, junk3(rng))
        clear(venv.step, junk3(rng))
        clear(lambda: venv.reset(seed=junk(rng)))
        clear(lambda: aeroarm.gym.Dock3DEnv(wall_yaw=junk(rng)))
        clear(lambda: aeroarm.gym.Dock3DEnv(stiffness=junk(rng)))
        clear(lambda: aeroarm.gym.Dock3DEnv(scenario=junk(rng)))
    env.reset(seed=1)
    obs, *_ = env.step(np.zeros(7))
    assert np.all(np.isfinite(obs))


# --- the multirotor entry points ----------------------------------------------------------------


def junk_mr(rng: np.random.Generator):
    """A random, mostly wrong, input for the multirotor entry points (the hexacopter's 9 inputs,
    its 6 actions)."""
    pool = [
        lambda: [math.nan] * 9,
        lambda: np.full(9, np.inf),
        lambda: [float(v) for v in rng.normal(size=9) * 10 ** float(rng.integers(-5, 300))],
        lambda: [float(v) for v in rng.normal(size=6) * 10 ** float(rng.integers(-5, 300))],
        lambda: [1.0] * 8 + ["x"],
        lambda: {"u": [4.0] * 6 + [0.0] * 3},
        lambda: {"u": [4.0] * 6},
        lambda: rng.normal(size=(9, 1)),
    ]
    if rng.random() < 0.5:
        return pool[int(rng.integers(len(pool)))]()
    return junk(rng)


@pytest.fixture(scope="module")
def scn_mr(repo):
    return aeroarm.Scenario.load(repo / "scenarios/multirotor/docking_wall.toml").with_values({"duration": 0.02})


def test_multirotor_scenario_values(scn_mr):
    rng = np.random.default_rng(21)
    keys = ["plant.urdf", "plant.effector", "plant.effector_offset", "initial.joints", "initial.attitude",
            "controller.kx", "controller.input", "rotors", "reference.joints", "contact.wall_normal"]  # fmt: skip
    for _ in range(N // 3):
        clear(scn_mr.with_values, {keys[int(rng.integers(len(keys)))]: junk_mr(rng)})


def test_multirotor_controllers_and_simulator_with_junk(scn_mr):
    rng = np.random.default_rng(22)
    for _ in range(N // 3):
        value = junk_mr(rng)
        clear(aeroarm.run, scn_mr, lambda t, s, r, v=value: v)
    sim = aeroarm.Simulator(scn_mr)
    for _ in range(N):
        clear(sim.step, junk_mr(rng))
        clear(sim.reset, junk(rng))
        if sim.done:
            sim.reset()
    assert sim.t >= 0.0 and sim.state.shape == (22,)


def test_dock_multirotor_with_junk():
    gym = pytest.importorskip("gymnasium")
    import aeroarm.gym

    rng = np.random.default_rng(23)
    env = aeroarm.gym.DockMultirotorEnv(frame_skip=5)
    env.reset(seed=0)
    venv = gym.make_vec("aeroarm/DockMultirotor-v0", num_envs=3, vectorization_mode="vector_entry_point", frame_skip=5)
    venv.reset(seed=0)
    for _ in range(N // 3):
        clear(env.step, junk_mr(rng))
        clear(venv.step, junk_mr(rng))
        clear(lambda: venv.reset(seed=junk(rng)))
        clear(lambda: aeroarm.gym.DockMultirotorEnv(wall_x=junk(rng)))
        clear(lambda: aeroarm.gym.DockMultirotorEnv(scenario=junk(rng)))
    env.reset(seed=1)
    obs, *_ = env.step(np.zeros(6))
    assert np.all(np.isfinite(obs))
