"""3-D scenarios (`[plant] model = "full-3d"`) from Python against the CLI: the same columns,
files and summary; Python controllers on the 3-D plant (the 25-number state, 7 inputs); the
Simulator stepping a 3-D run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import aeroarm
from conftest import (
    cli_run,
    commanded_replays_the_open_loop,
    python_open_loop_replays_the_cli,
    read_trajectory,
    refused_alike,
    run_cli,
    same,
    shipped_scenario,
    strip_wall_clock,
)
from paper3 import Paper3Again


docking3 = shipped_scenario("docking3", "3d/docking_3d.toml")
hover3 = shipped_scenario("hover3", "3d/hover_3d.toml")


def test_a_3d_scenario_loads_with_its_own_keys(docking3, repo):
    s = docking3
    assert s.is_3d and s.model == "full-3d" and s.controller_kind == "paper"
    assert s.actuators == {
        "thrust": (0.0, 30.0),
        "flap": (-3.0, 3.0),
        "yaw_torque": (-0.5, 0.5),
        "f_m": (-7.0, 7.0),
        "f_l": (-7.0, 7.0),
        "f_e": (-7.0, 7.0),
    }
    assert s.wall == {"point": [1.1, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0], "moving": False}
    assert s.wall_x is None  # the planar getter; a 3-D wall is a plane
    assert s.initial == [0.0, 0.0, 1.0, 0, 0, 0, 0, 0, 0.05] + [0.0] * 9
    assert (s.duration, s.rate, s.step, s.output_rate) == (60.0, 1000.0, 1e-4, 100.0)
    planar = aeroarm.Scenario.load(repo / "scenarios/docking.toml")
    assert not planar.is_3d and planar.model == "full" and planar.wall is None
    # with_values stays 3-D and validates with the 3-D loader
    yawed = s.with_values({"contact.wall_normal": [-math.cos(0.3), -math.sin(0.3), 0.0]})
    assert yawed.is_3d and yawed.wall["normal"] == pytest.approx([-math.cos(0.3), -math.sin(0.3), 0.0])
    assert "full-3d" in repr(yawed)


def test_3d_scenario_errors_carry_the_cli_message_and_the_key(cli, repo, tmp_path):
    text = (repo / "scenarios/3d/docking_3d.toml").read_text()
    bad = text.replace("uav_inertia = [0.019, 0.019, 0.03]", "uav_inertia = [0.019, -0.019, 0.03]")
    assert bad != text
    path = tmp_path / "bad.toml"
    e = refused_alike(cli, path, bad)
    assert e.key == "plant.uav_inertia[1]"
    assert e.line == bad.splitlines().index(next(l for l in bad.splitlines() if "-0.019" in l)) + 1
    # an unknown key of the 3-D tables
    e = refused_alike(cli, path, text.replace("kp_yaw = 0.5", "kp_yew = 0.5"))
    assert e.key == "controller.kp_yew"
    docking = aeroarm.Scenario.load(repo / "scenarios/3d/docking_3d.toml")
    with pytest.raises(aeroarm.ScenarioError) as e:
        docking.with_values({"actuators.f_l": [7.0, -7.0]})
    assert e.value.key == "actuators.f_l"


def test_3d_columns_equal_the_cli_trajectory_bit_for_bit(cli, repo, tmp_path):
    """`aeroarm run scenarios/3d/docking_3d.toml` (the whole 60 s: approach, extension, contact)
    against `aeroarm.run` of the same file."""
    path = repo / "scenarios/3d/docking_3d.toml"
    out = tmp_path / "out"
    run_cli(cli, "run", path, "--out", out, "--quiet", "--no-plots", "--no-view")
    ref, ref_summary = read_trajectory(out / "trajectory.csv"), json.loads((out / "summary.json").read_text())
    run = aeroarm.run(path)
    assert run.is_3d
    assert list(run.columns) == list(ref) == list(aeroarm.COLUMNS3)
    assert list(aeroarm.COLUMNS3[:5]) == ["t", "x", "y", "z", "roll"] and "omega_z" in aeroarm.COLUMNS3
    assert len(run) == len(ref["t"]) == 6001
    for name in ref:
        assert same(run.columns[name], ref[name]), name
    assert run.status == ref_summary["status"] == "ok"
    assert strip_wall_clock(run.summary) == strip_wall_clock(ref_summary)
    assert run.summary["model"] == "full-3d" and run.summary["spatial"]["max_tilt"] > 0
    assert run.summary["max_f_c"] > 0.5 and run.summary["time_in_contact"] > 10.0 and run.summary["final_in_contact"]


#: open loop with every input non-zero (F_x about the one that holds the arm's weight torque); the run
#: leaves the tilt envelope after about 0.9 s (status "limit"), as the planar open loop does
OPEN_LOOP = {
    "duration": 3.0,
    "controller.kind": "open-loop",
    "controller.input": [18.9, 0.99, -0.04, 0.01, 0.99, 0.03, 0.02],
}


def test_a_python_open_loop_law_reproduces_the_3d_open_loop_run_bit_for_bit(cli, docking3, tmp_path):
    # called about 0.9 s at 1 kHz
    run, _, _ = python_open_loop_replays_the_cli(
        cli,
        docking3.with_values(OPEN_LOOP),
        OPEN_LOOP["controller.input"],
        tmp_path,
        25,
        {"x", "z", "z_dot", "yaw", "yaw_ddot", "d_l", "d_l_dddot", "f_c"},
    )
    # the state the law got is the measured state: at each output row its q, q_dot and omega are
    # the row's (no sensor model), its quaternion is unit
    assert np.isnan(run.columns["roll_c"]).all() and np.isnan(run.columns["v_c_z"]).all()
    assert np.abs(run.columns["y"]).max() > 1e-3 and np.abs(run.columns["roll"]).max() > 1e-2


def test_the_state_a_3d_law_gets(docking3):
    scn = docking3.with_values({"duration": 0.5, "controller.kind": "open-loop", "controller.input": OPEN_LOOP["controller.input"]})
    seen = {}

    def law(t, state, reference):
        seen[round(t, 9)] = state.copy()
        return OPEN_LOOP["controller.input"]

    run = aeroarm.run(scn, controller=law)
    names = aeroarm.STATE3_NAMES
    assert len(names) == 25 and names[:9] == ("x", "y", "z", "roll", "pitch", "yaw", "d_m", "d_l", "d_e")
    assert names[18:] == ("omega_x", "omega_y", "omega_z", "qw", "qx", "qy", "qz")
    cols = run.columns
    for j in range(0, len(cols["t"]), 10):
        x = seen[round(cols["t"][j], 9)]
        for i, name in enumerate(names[:21]):
            assert x[i] == cols[name][j], name  # no sensor model: the true state at the sample
            if i < 9:
                assert x[i] == cols[name + "_meas"][j], name
        q = x[21:]
        assert abs(np.linalg.norm(q) - 1.0) < 1e-15
        assert np.allclose(q, [cols["qw"][j], cols["qx"][j], cols["qy"][j], cols["qz"][j]], rtol=0, atol=1e-15)


@pytest.mark.parametrize("which, duration", [("docking3", 45.0), ("hover3", 15.0)])
def test_a_python_3d_paper_law_reproduces_kind_paper(which, duration, request):
    scn = request.getfixturevalue(which).with_values({"duration": duration})
    ref = aeroarm.run(scn)
    run = aeroarm.run(scn, controller=Paper3Again(scn.to_toml_text()))
    worst = 0.0
    for name in aeroarm.COLUMNS3:
        a, b = run.columns[name], ref.columns[name]
        # Python's sin/cos/atan2/acos/hypot (the C library's) and the Rust core's (libm) may
        # differ in the last bit; the closed loop carries that along
        ok = np.isclose(a, b, rtol=1e-7, atol=1e-7) | (np.isnan(a) & np.isnan(b))
        assert ok.all(), (name, np.nanmax(np.abs(a - b)))
        if not np.isnan(a).all():
            worst = max(worst, float(np.nanmax(np.abs(a - b))))
    print(f"measure: py3d.paper_law_port_{which}_max_abs_diff = {worst:.2e}")
    if which == "docking3":
        assert ref.summary["time_in_contact"] > 1.0
    else:  # every out-of-plane term at work: roll, yaw, the lateral joint
        for name in ("roll_c", "yaw", "d_l", "f_l", "F_y", "tau_z", "omega_x"):
            assert np.abs(ref.columns[name]).max() > 1e-3, name


def test_a_3d_law_takes_the_force_reading_and_a_keyword(docking3):
    scn = docking3.with_values({"duration": 40.0})
    law = Paper3Again(scn.to_toml_text())
    forces = []

    def positional(t, x, r, f_c):
        forces.append(f_c)
        return law.update(t, x, r)

    run = aeroarm.run(scn, controller=positional)
    assert forces[0] == 0.0 and max(forces) > 0.1 and max(forces) == pytest.approx(run.summary["max_f_c"], rel=1e-12)

    class Keyword:
        def update(self, t, x, r, *, contact_force):
            assert contact_force >= 0.0
            return law.update(t, x, r)

    assert aeroarm.run(scn.with_values({"duration": 0.5}), controller=Keyword()).status == "ok"


def test_simulator_steps_reproduce_a_3d_run(docking3):
    scn = docking3.with_values({"duration": 2.0})
    ref = aeroarm.run(scn)
    sim = aeroarm.Simulator(scn, record=True)
    assert sim.is_3d and sim.state.shape == (25,) and sim.plant_state.shape == (19,)
    assert np.array_equal(sim.state[:18], np.array(scn.initial))  # a level start: exact round trip
    n = 0
    while not sim.step():
        n += 1
    assert n == 2000 and sim.status == "ok"
    assert list(sim.columns) == list(aeroarm.COLUMNS3)
    for name in aeroarm.COLUMNS3:
        assert same(sim.columns[name], ref.columns[name]), name
    assert strip_wall_clock(sim.summary()) == strip_wall_clock(ref.summary)
    # the last row is the final state: state[:21] are its q, q_dot, omega, then the quaternion
    for i, name in enumerate(aeroarm.STATE3_NAMES):
        assert sim.state[i] == ref.columns[name][-1], name
    p = sim.plant_state
    assert np.array_equal(p[:3], sim.state[:3]) and np.array_equal(p[7:10], sim.state[6:9])
    assert np.allclose(p[3:7] / np.linalg.norm(p[3:7]), sim.state[21:], rtol=0, atol=1e-15)
    # an external command equal to the open-loop input reproduces the open-loop run
    commanded_replays_the_open_loop(scn.with_values(OPEN_LOOP), OPEN_LOOP["controller.input"], aeroarm.COLUMNS3)


def test_simulator_3d_commands_and_contact(docking3):
    sim = aeroarm.Simulator(docking3)
    assert sim.t == 0.0 and not sim.in_contact and sim.contact_force == 0.0 and sim.status == "running"
    sim.step([18.9, 0.1, -0.1, 0.01, 0.99, 0.02, 0.03])
    assert sim.t == pytest.approx(1e-3) and np.array_equal(sim.applied, [18.9, 0.1, -0.1, 0.01, 0.99, 0.02, 0.03])
    sim.step([99.0, -9.0, 9.0, 1.0, 0.0, -8.0, 8.0])
    assert np.array_equal(sim.applied, [30.0, -3.0, 3.0, 0.5, 0.0, -7.0, 7.0])  # clamped to [actuators]
    with pytest.raises(ValueError, match="7 numbers"):
        sim.step([18.0, 0.0, 0.98, 0.0])
    with pytest.raises(ValueError, match="tau_z = NaN is not finite"):
        sim.step([18.0, 0, 0, float("nan"), 0.98, 0, 0])
    assert sim.measured.shape == (25,) and sim.measured_contact_force == 0.0
    # on the wall: start with the effector 1 cm inside a 1000 N/m wall
    inside = docking3.with_values({"initial.q": [0.0, 0.0, 1.0, 0, 0, 0, 0, 0, 0.05], "contact.wall_point": [0.19, 0.0, 0.0]})
    sim = aeroarm.Simulator(inside)
    assert sim.in_contact and sim.contact_force == pytest.approx(10.0, rel=1e-12)
    sim.reset()
    assert sim.t == 0.0


def test_check_gives_the_3d_conditions_as_aeroarm_check(docking3, cli, repo):
    r = aeroarm.check(docking3)
    assert r["model"] == "full-3d"
    ids = [c["id"] for c in r["conditions"]]
    assert len(ids) == 25 and "eq10_1_l" in ids and "prop1_f_l" in ids
    assert [a["axis"] for a in r["attitude_loop"]] == ["roll", "pitch", "yaw"]
    # the same verdict and failed conditions as the CLI's JSON report
    out = run_cli(cli, "check", repo / "scenarios/3d/docking_3d.toml", "--json", check=False)
    report = json.loads(out.stdout)
    assert r["failed"] == report["failed"] and r["passes"] == (out.returncode == 0)
    assert [c["value"] for c in r["conditions"]] == [c["value"] for c in report["conditions"]]


