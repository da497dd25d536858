"""The package against the CLI: the same columns, files, messages and conditions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import aeroarm
from conftest import read_trajectory, run_cli, same

SHORT = {"duration": 40.0}  # docking up to contact and a few seconds on the wall


@pytest.fixture(scope="module")
def docking(repo):
    return aeroarm.Scenario.load(repo / "scenarios/docking.toml").with_values(SHORT)


def cli_run(cli, scn: aeroarm.Scenario, tmp: Path):
    src = tmp / "scenario.toml"
    src.write_text(scn.to_toml_text())
    out = tmp / "out"
    p = run_cli(cli, "run", src, "--out", out, "--quiet", "--no-plots", "--no-view", check=False)
    assert p.returncode in (0, 3, 4, 5), p.stderr
    return read_trajectory(out / "trajectory.csv"), json.loads((out / "summary.json").read_text()), out


def test_columns_equal_the_cli_trajectory_column_for_column(cli, docking, tmp_path):
    ref, ref_summary, _ = cli_run(cli, docking, tmp_path)
    run = aeroarm.run(docking)
    assert list(run.columns) == list(ref) == list(aeroarm.COLUMNS)
    assert len(run) == len(ref["t"]) > 1000
    for name in ref:
        assert same(run.columns[name], ref[name]), name
    assert run.status == ref_summary["status"] == "ok"
    assert run.summary["max_f_c"] == ref_summary["max_f_c"] > 0


#: summary.json's wall-clock fields (the only ones that differ between two runs)
WALL_CLOCK = {"wall_clock_s", "steps_per_s", "real_time_factor"}


def _strip(summary: dict) -> dict:
    assert WALL_CLOCK <= set(summary)
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK}


def test_save_writes_the_cli_files(cli, docking, tmp_path):
    _, ref_summary, out = cli_run(cli, docking, tmp_path)
    run = aeroarm.run(docking)
    d = run.save(tmp_path / "mine")
    assert (d / "trajectory.csv").read_bytes() == (out / "trajectory.csv").read_bytes()
    mine = json.loads((d / "summary.json").read_text())
    assert set(mine) == set(ref_summary)
    assert _strip(mine) == _strip(ref_summary)
    assert _strip(run.summary) == _strip(ref_summary)
    # the CLI's marker: `aeroarm run` may replace it, and a Python save replaces an earlier one
    assert (d / ".aeroarm-output").read_text() == (out / ".aeroarm-output").read_text()
    run.save(out)
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "trajectory.csv").write_text("not ours")
    with pytest.raises(FileExistsError, match="aeroarm did not write"):
        run.save(tmp_path / "foreign")
    run.save(tmp_path / "foreign", force=True)


def test_to_pandas(docking):
    pd = pytest.importorskip("pandas")
    df = aeroarm.run(docking.with_values({"duration": 1.0})).to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == list(aeroarm.COLUMNS) and len(df) == 101


# open loop is unstable: the run leaves the tilt envelope (status "limit") after about 0.9 s
OPEN_LOOP = {"duration": 3.0, "controller.kind": "open-loop", "controller.input": [18.74, 0.98, 0.98, 0.0]}


def test_a_python_open_loop_controller_reproduces_the_cli_open_loop_run(cli, docking, tmp_path):
    scn = docking.with_values(OPEN_LOOP)
    ref, ref_summary, _ = cli_run(cli, scn, tmp_path)
    u = OPEN_LOOP["controller.input"]
    calls = []

    def open_loop(t, state, reference):
        calls.append(t)
        assert state.shape == (10,) and state.dtype == np.float64
        assert set(reference) >= {"x", "x_dot", "x_ddot", "d_e", "d_e_dot"}
        return u

    run = aeroarm.run(scn, controller=open_loop)
    assert len(calls) == ref_summary["control_samples"] > 500  # every control period at 1 kHz
    assert calls[1] == 1e-3
    assert run.status == ref_summary["status"] == "limit"
    for name in ref:
        a, b = run.columns[name], ref[name]
        assert a.shape == b.shape
        ok = np.isclose(a, b, rtol=0, atol=1e-12) | (np.isnan(a) & np.isnan(b))
        assert ok.all(), (name, np.max(np.abs(a - b)))
        assert same(a, b), name  # in fact bit for bit: the same runner, the same input
    assert run.summary["controller"] == "python"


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


def test_a_controller_exception_stops_the_run_and_is_reraised_with_its_traceback(docking):
    class Boom(RuntimeError):
        pass

    def bad(t, state, reference):
        if t >= 0.25:
            raise Boom(f"at t = {t}")
        return [18.0, 0.0, 0.98, 0.0]

    with pytest.raises(Boom, match="at t = 0.25") as info:
        aeroarm.run(docking, controller=bad)
    assert any(frame.name == "bad" for frame in info.traceback)


@pytest.mark.parametrize(
    "ret, match",
    [([1.0, 2.0, 3.0], "4 numbers"), ([1.0, 2.0, 3.0, float("nan")], "f_e = NaN is not finite"), ("abcd", "4 numbers"), (None, "4 numbers"), ({"x": 1}, "without `u`")],
)
def test_a_controller_returning_the_wrong_thing_is_a_clear_error(docking, ret, match):
    with pytest.raises((ValueError, TypeError), match=match):
        aeroarm.run(docking, controller=lambda t, s, r: ret)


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
    assert _strip(sim.summary()) == _strip(ref.summary)
    # an external command equal to the open-loop input reproduces the open-loop run
    ol = scn.with_values(OPEN_LOOP)
    sim = aeroarm.Simulator(ol, record=True)
    sim.reset(seed=3)
    while not sim.step(OPEN_LOOP["controller.input"]):
        pass
    ref = aeroarm.run(ol)
    assert sim.status == ref.status == "limit"
    for name in aeroarm.COLUMNS:
        if name in ("theta_c", "v_c_x", "v_c_y"):
            continue
        assert same(sim.columns[name], ref.columns[name]), name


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
    path.write_text(bad)
    p = run_cli(cli, "validate", path, check=False)
    assert p.returncode == 2
    with pytest.raises(aeroarm.ScenarioError) as e:
        aeroarm.Scenario.load(path)
    assert isinstance(e.value, ValueError)
    assert p.stderr.strip() == f"error: {e.value}"
    assert e.value.key == "contact.stiffness"
    line = bad.splitlines().index("stiffness = -1000.0") + 1
    assert (e.value.line, e.value.column) == (line, 13)
    # an unknown key
    path.write_text(bad.replace("stiffness = -1000.0", "stifness = 1000.0"))
    p = run_cli(cli, "validate", path, check=False)
    with pytest.raises(aeroarm.ScenarioError) as e:
        aeroarm.Scenario.load(path)
    assert p.stderr.strip() == f"error: {e.value}"
    assert e.value.key == "contact.stifness" and e.value.line == line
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
