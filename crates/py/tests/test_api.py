"""The package against the CLI: the same columns, files, messages and conditions."""

from __future__ import annotations

import json

import numpy as np
import pytest

import aeroarm
from conftest import (
    cli_run,
    commanded_replays_the_open_loop,
    python_open_loop_replays_the_cli,
    refused_alike,
    run_cli,
    same,
    shipped_scenario,
    strip_wall_clock,
)

SHORT = {"duration": 40.0}  # docking up to contact and a few seconds on the wall


docking = shipped_scenario("docking", "docking.toml", SHORT)


def test_columns_equal_the_cli_trajectory_column_for_column(cli, docking, tmp_path):
    ref, ref_summary, _ = cli_run(cli, docking, tmp_path)
    run = aeroarm.run(docking)
    assert list(run.columns) == list(ref) == list(aeroarm.COLUMNS)
    assert len(run) == len(ref["t"]) > 1000
    for name in ref:
        assert same(run.columns[name], ref[name]), name
    assert run.status == ref_summary["status"] == "ok"
    assert run.summary["max_f_c"] == ref_summary["max_f_c"] > 0


@pytest.mark.parametrize(
    "rel, duration, foreign, text",
    [("docking.toml", 40.0, "trajectory.csv", "not ours"), ("3d/docking_3d.toml", 2.0, "summary.json", "{}")],
)
def test_save_writes_the_cli_files(cli, repo, tmp_path, rel, duration, foreign, text):
    scn = aeroarm.Scenario.load(repo / "scenarios" / rel).with_values({"duration": duration})
    _, ref_summary, out = cli_run(cli, scn, tmp_path)
    run = aeroarm.run(scn)
    d = run.save(tmp_path / "mine")
    assert (d / "trajectory.csv").read_bytes() == (out / "trajectory.csv").read_bytes()
    mine = json.loads((d / "summary.json").read_text())
    assert set(mine) == set(ref_summary)
    assert strip_wall_clock(mine) == strip_wall_clock(ref_summary)
    assert strip_wall_clock(run.summary) == strip_wall_clock(ref_summary)
    # the CLI's marker: `aeroarm run` may replace it, and a Python save replaces an earlier one
    assert (d / ".aeroarm-output").read_text() == (out / ".aeroarm-output").read_text()
    run.save(out)
    # a directory with a file aeroarm did not write is refused, unless forced
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / foreign).write_text(text)
    with pytest.raises(FileExistsError, match="aeroarm did not write"):
        run.save(tmp_path / "foreign")
    run.save(tmp_path / "foreign", force=True)


@pytest.mark.parametrize(
    "rel, columns", [("docking.toml", "COLUMNS"), ("3d/docking_3d.toml", "COLUMNS3"), ("multirotor/docking_wall.toml", None)]
)
def test_to_pandas(repo, rel, columns):
    """Every family's run as a DataFrame: its columns (the family's table; the multirotor's are
    named by its URDF) and a row per output sample (1 s at 100 Hz)."""
    pd = pytest.importorskip("pandas")
    run = aeroarm.run(aeroarm.Scenario.load(repo / "scenarios" / rel).with_values({"duration": 1.0}))
    df = run.to_pandas()
    names = list(getattr(aeroarm, columns)) if columns else list(run.columns)
    assert isinstance(df, pd.DataFrame) and list(df.columns) == names and len(df) == 101
    assert all(same(df[c].to_numpy(), run.columns[c]) for c in names)


# open loop is unstable: the run leaves the tilt envelope (status "limit") after about 0.9 s
OPEN_LOOP = {"duration": 3.0, "controller.kind": "open-loop", "controller.input": [18.74, 0.98, 0.98, 0.0]}


def test_a_python_open_loop_controller_reproduces_the_cli_open_loop_run(cli, docking, tmp_path):
    # every control period at 1 kHz, every column bit for bit: the same runner, the same input
    run, _, calls = python_open_loop_replays_the_cli(
        cli, docking.with_values(OPEN_LOOP), OPEN_LOOP["controller.input"], tmp_path, 10, {"x", "x_dot", "x_ddot", "d_e", "d_e_dot"}
    )
    assert calls[1] == 1e-3
    assert run.status == "limit"


class PaperAgain:
    """The paper's law (eqs. 7-9, 16-18, 20-22) written again in Python from the paper, as
    crates/sim/tests/plugin.rs writes it in Rust."""

    def __init__(self, scn_text: str):
        try:
            import tomllib
        except ImportError:  # Python < 3.11
            import tomli as tomllib

        cfg = tomllib.loads(scn_text)
        k = cfg["controller"]
        p = cfg["plant"]
        self.gains = (k["k1"], k["k2"], k["lambda1"], k["lambda2"])
        self.eps, self.eps_m, self.kp, self.kd = k["epsilon"], k["epsilon_m"], k["kp"], k["kd"]
        self.M, self.m, self.g = p["uav_mass"], p["effector_mass"], p["gravity"]
        self.r, self.h, self.c = p["r"], p["h"], p["c"]
        self.f_lim = cfg["actuators"]["f_e"][1]

    def nested(self, eps, e, e_dot):
        k1, k2, l1, l2 = self.gains
        k1, k2, l2 = eps * k1, eps * k2, eps * l2
        sat = lambda s: min(max(s, -1.0), 1.0)  # noqa: E731
        return l2 * sat(k2 / l2 * (e_dot + l1 * sat(k1 / l1 * e)))

    def update(self, t, x, r):
        import math

        s, c = math.sin(x[2]), math.cos(x[2])
        mg = self.m * self.g
        f_e = s * mg + self.m * r["d_e_ddot"] - self.nested(self.eps_m, x[4] - r["d_e"], x[9] - r["d_e_dot"])
        f_m = c * mg + self.m * r["d_m_ddot"] - self.nested(self.eps_m, x[3] - r["d_m"], x[8] - r["d_m_dot"])
        fe, fm = min(max(f_e, -self.f_lim), self.f_lim), min(max(f_m, -self.f_lim), self.f_lim)
        vx = -self.nested(self.eps, x[0] - r["x"], x[5] - r["x_dot"])
        vy = self.M * self.g - self.nested(self.eps, x[1] - r["y"], x[6] - r["y_dot"])
        root = math.sqrt(max(vx * vx + vy * vy - fe * fe, 0.0))
        arg = lambda ax, ay: math.atan2(-ax, ay)  # noqa: E731
        theta_c = arg(vx, vy) + arg(fe, root)
        tau = -(x[3] - self.h) * fe + (self.r + x[4]) * fm - self.kp * ((x[2] - theta_c) + self.kd * x[7])
        return {"u": [root + fm, tau / self.c, f_m, f_e], "theta_c": theta_c, "v_c": [vx, vy]}


def test_a_python_paper_law_reproduces_kind_paper(docking):
    scn = docking.with_values({"duration": 38.0})
    ref = aeroarm.run(scn)
    run = aeroarm.run(scn, controller=PaperAgain(scn.to_toml_text()))
    assert ref.summary["time_in_contact"] > 1.0
    for name in aeroarm.COLUMNS:
        a, b = run.columns[name], ref.columns[name]
        # Python's sin/cos/atan2 (the C library's) and the Rust core's (libm) may differ in the
        # last bit; the closed loop carries that along (seen: at most ~4e-9 N on F)
        ok = np.isclose(a, b, rtol=1e-7, atol=1e-7) | (np.isnan(a) & np.isnan(b))
        assert ok.all(), (name, np.nanmax(np.abs(a - b)))


#: a shipped scenario of each family and an input its Python law may return
FAMILY_INPUTS = [
    ("docking.toml", [18.0, 0.0, 0.98, 0.0]),
    ("3d/docking_3d.toml", [18.9, 0, 0, 0, 0.99, 0, 0]),
    ("multirotor/tumbling_open_loop.toml", [0.0] * 9),
]


@pytest.mark.parametrize("rel, u", FAMILY_INPUTS)
def test_a_controller_exception_stops_the_run_and_is_reraised_with_its_traceback(repo, rel, u):
    class Boom(RuntimeError):
        pass

    def bad(t, state, reference):
        if t >= 0.25:
            raise Boom(f"at t = {t}")
        return u

    with pytest.raises(Boom, match="at t = 0.25") as info:
        aeroarm.run(aeroarm.Scenario.load(repo / "scenarios" / rel).with_values({"duration": 1.0}), controller=bad)
    assert any(frame.name == "bad" for frame in info.traceback)


@pytest.mark.parametrize(
    "rel, ret, match",
    [
        ("docking.toml", [1.0, 2.0, 3.0], "4 numbers"),
        ("docking.toml", [1.0, 2.0, 3.0, float("nan")], "f_e = NaN is not finite"),
        ("docking.toml", "abcd", "4 numbers"),
        ("docking.toml", None, "4 numbers"),
        ("docking.toml", {"x": 1}, "without `u`"),
        ("3d/docking_3d.toml", [18.0, 0.0, 0.98, 0.0], "7 numbers \\[T, F_x, F_y, tau_z, f_m, f_l, f_e\\]"),
        ("3d/docking_3d.toml", [18.0, 0, 0, 0, 0.98, 0, float("inf")], "f_e = inf is not finite"),
        ("3d/docking_3d.toml", {"u": [18.0, 0, 0, 0, 0.98, 0, 0], "attitude_c": [0.0]}, "attitude_c` must be 3 numbers"),
        ("3d/docking_3d.toml", {"attitude_c": [0, 0, 0]}, "without `u`"),
        ("3d/docking_3d.toml", None, "7 numbers"),
    ],
)
def test_a_controller_returning_the_wrong_thing_is_a_clear_error(repo, rel, ret, match):
    scn = aeroarm.Scenario.load(repo / "scenarios" / rel).with_values({"duration": 0.1})
    with pytest.raises((ValueError, TypeError), match=match):
        aeroarm.run(scn, controller=lambda t, s, r: ret)


def test_a_controller_object_with_reset_and_update(docking):
    class Hover:
        def __init__(self):
            self.resets = 0
            self.n = 0

        def reset(self):
            self.resets += 1

        def update(self, t, state, reference):
            self.n += 1
            return np.array([17.8, 0.0, 0.98, 0.0])

    h = Hover()
    run = aeroarm.run(docking.with_values({"duration": 0.3}), controller=h)
    assert (h.resets, h.n) == (1, 301) == (1, run.summary["control_samples"]) and run.status == "ok"
    with pytest.raises(TypeError, match="update"):
        aeroarm.run(docking, controller=42)


def test_simulator_steps_reproduce_run(docking):
    scn = docking.with_values({"duration": 5.0})
    ref = aeroarm.run(scn)
    sim = aeroarm.Simulator(scn, record=True)
    n = 0
    while not sim.step():
        n += 1
    assert n == 5000 and sim.status == "ok" and sim.done
    for name in aeroarm.COLUMNS:
        assert same(sim.columns[name], ref.columns[name]), name
    assert strip_wall_clock(sim.summary()) == strip_wall_clock(ref.summary)
    # an external command equal to the open-loop input reproduces the open-loop run
    ol, u = scn.with_values(OPEN_LOOP), OPEN_LOOP["controller.input"]
    assert commanded_replays_the_open_loop(ol, u, aeroarm.COLUMNS, skip=("theta_c", "v_c_x", "v_c_y")) == "limit"


def test_simulator_state_and_time(docking):
    sim = aeroarm.Simulator(docking)
    assert sim.t == 0.0 and not sim.in_contact and sim.status == "running"
    assert np.array_equal(sim.state, np.array(docking.initial))
    sim.step([18.0, 0.0, 0.98, 0.0])
    assert sim.measured_contact_force == 0.0 and np.array_equal(sim.measured, np.array(docking.initial))
    assert sim.t == pytest.approx(1e-3) and np.array_equal(sim.applied, [18.0, 0.0, 0.98, 0.0])
    sim.step([99.0, 0.0, 0.0, 0.0])
    assert sim.applied[0] == 30.0  # clamped to actuators.thrust
    sim.reset()
    assert sim.t == 0.0
    with pytest.raises(ValueError, match="not finite"):
        sim.step([np.inf, 0, 0, 0])
    with pytest.raises(ValueError, match="4 numbers"):
        sim.step([1, 2])


def test_scenario_errors_carry_the_cli_message_and_the_key(cli, repo, tmp_path):
    bad = (repo / "scenarios/docking.toml").read_text().replace("stiffness = 1000.0", "stiffness = -1000.0")
    path = tmp_path / "bad.toml"
    e = refused_alike(cli, path, bad)
    assert e.key == "contact.stiffness"
    line = bad.splitlines().index("stiffness = -1000.0") + 1
    assert (e.line, e.column) == (line, 13)
    # an unknown key
    e = refused_alike(cli, path, bad.replace("stiffness = -1000.0", "stifness = 1000.0"))
    assert e.key == "contact.stifness" and e.line == line
    # a file that is not there
    with pytest.raises(aeroarm.ScenarioError, match="cannot read scenario"):
        aeroarm.Scenario.load(tmp_path / "missing.toml")


def test_with_values_returns_a_new_validated_scenario(docking):
    s = docking.with_values({"contact.stiffness": 3e3, "controller.epsilon_m": 0.1})
    assert s is not docking and "stiffness = 3000.0" in s.to_toml_text()
    assert "stiffness = 1000.0" in docking.to_toml_text()
    with pytest.raises(aeroarm.ScenarioError) as e:
        docking.with_values({"controller.epsilon_m": float("nan")})
    assert e.value.key == "controller.epsilon_m"
    with pytest.raises(aeroarm.ScenarioError) as e:
        docking.with_values({"plant.nope": 1})
    assert e.value.key == "plant.nope"
    with pytest.raises(TypeError):
        docking.with_values([("contact.stiffness", 1.0)])
    assert aeroarm.Scenario.from_toml("duration = 2.0").duration == 2.0


def test_check_gives_the_cli_conditions(cli, repo):
    path = repo / "scenarios/docking.toml"
    p = run_cli(cli, "check", path, "--json", check=False)
    ref = json.loads(p.stdout)
    mine = aeroarm.check(aeroarm.Scenario.load(path))
    assert mine["failed"] == ref["failed"]
    assert mine["all_hold"] == ref["all_hold"]
    assert mine["verdict"] == ref["outcome"]
    assert len(mine["conditions"]) > 5
    assert all({"id", "value", "limit", "holds"} <= set(c) for c in mine["conditions"])
    assert mine["notes"] == [n if isinstance(n, str) else n for n in ref.get("notes", mine["notes"])]


def test_a_python_law_can_take_the_force_sensor_reading(docking):
    scn = docking.with_values({"duration": 36.0})
    ref = aeroarm.run(scn)
    law = PaperAgain(scn.to_toml_text())
    seen = []

    def positional(t, x, r, f_c):
        seen.append((t, f_c))
        return law.update(t, x, r)

    run = aeroarm.run(scn, controller=positional)
    forces = np.array([f for _, f in seen])
    assert len(seen) == 36001 and forces[0] == 0.0 and forces.max() > 0.5
    # the reading is the true f_c at the sample (no [sensors.force]): the recorded f_c at 100 Hz
    at = {round(t, 6): f for t, f in seen}
    rows = run.columns
    for t, f_c in zip(rows["t"][::50], rows["f_c"][::50]):
        assert at[round(t, 6)] == pytest.approx(f_c, rel=1e-12, abs=1e-12)
    assert np.allclose(run.columns["f_c"], ref.columns["f_c"], rtol=1e-7, atol=1e-7)

    class Keyword:
        def update(self, t, x, r, *, contact_force):
            assert contact_force >= 0.0
            return law.update(t, x, r)

    assert aeroarm.run(scn.with_values({"duration": 1.0}), controller=Keyword()).status == "ok"
