"""Multirotor scenarios (`[plant] model = "multirotor"`) from Python against the CLI: the same
columns (by the contract's names: q_<joint> by URDF name, thrust_<i>, ...), files and summary,
through the same classes as the other families; Python laws on the multirotor (its state, its
inputs); the Simulator stepping a multirotor run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import aeroarm
from conftest import read_trajectory, refused_alike, run_cli, same, shipped_scenario, strip_wall_clock

JOINTS = ["flying_arm_3__j_base_link_link_1", "flying_arm_3__j_link_1_link_2", "flying_arm_3__j_link_2_link_3"]


def _nan_equal(a, b) -> bool:
    """JSON values equal, NaN (None in JSON) equal to NaN."""
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


docking = shipped_scenario("docking", "multirotor/docking_wall.toml")
tumbling = shipped_scenario("tumbling", "multirotor/tumbling_open_loop.toml")


def cli_files(cli, path: Path, out: Path):
    run_cli(cli, "run", path, "--out", out, "--quiet", "--no-plots", "--no-view")
    return read_trajectory(out / "trajectory.csv"), json.loads((out / "summary.json").read_text())


def test_a_multirotor_scenario_loads_with_its_urdf_names(docking):
    s = docking
    assert s.family == "multirotor" and s.model == "multirotor" and not s.is_3d
    assert s.controller_kind == "geometric-ff" and (s.duration, s.rate, s.step, s.output_rate) == (6.0, 500.0, 2e-4, 100.0)
    assert s.input_names == [f"T_{i}" for i in range(1, 7)] + [f"tau_{j}" for j in JOINTS]
    # thrust ranges from the rotor table, efforts from the URDF's <limit effort>
    assert s.actuators == {**{f"T_{i}": (0.0, 10.0) for i in range(1, 7)}, **dict(zip([f"tau_{j}" for j in JOINTS], [(-1.0, 1.0), (-1.0, 1.0), (-0.3, 0.3)]))}
    assert s.state_names == ["x", "y", "z", "roll", "pitch", "yaw", *[f"q_{j}" for j in JOINTS], "x_dot", "y_dot", "z_dot", "omega_x", "omega_y", "omega_z", *[f"qd_{j}" for j in JOINTS], "qw", "qx", "qy", "qz"]
    assert s.initial == [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.2, 0.0, 0.0] + [0.0] * 9 + [1.0, 0.0, 0.0, 0.0]
    assert s.wall == {"point": [0.3, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0], "moving": False}
    assert 'model="multirotor"' in repr(s)
    # with_values stays a multirotor and finds the URDF from the file's directory
    stiff = s.with_values({"contact.stiffness": 800.0, "duration": 1.0})
    assert stiff.family == "multirotor" and stiff.duration == 1.0


def test_multirotor_errors_carry_the_cli_message_and_the_key(cli, repo, tmp_path):
    text = (repo / "scenarios/multirotor/docking_wall.toml").read_text()
    bad = text.replace('effector = "flying_arm_3__gripper"', 'effector = "no_such_link"').replace(
        "../../models/", str(repo / "models") + "/"
    )
    e = refused_alike(cli, tmp_path / "bad.toml", bad)
    assert e.key == "plant.effector" and "no_such_link" in str(e)
    # the URDF is found from the scenario's directory: text without a file to be relative to fails there
    with pytest.raises(aeroarm.ScenarioError) as e:
        aeroarm.Scenario.from_toml(text.replace("../../models/", "./no_models_here/"))
    assert e.value.key == "plant.urdf"


@pytest.mark.parametrize("name", ["docking_wall", "tumbling_open_loop"])
def test_multirotor_columns_and_files_equal_the_cli_bit_for_bit(cli, repo, tmp_path, name):
    """`aeroarm run` of a shipped multirotor scenario against `aeroarm.run` of the same file: the
    columns bit for bit, trajectory.csv byte for byte, summary.json but for the wall clock."""
    path = repo / f"scenarios/multirotor/{name}.toml"
    ref, ref_summary = cli_files(cli, path, tmp_path / "cli")
    run = aeroarm.run(path)
    assert run.family == "multirotor" and not run.is_3d
    assert list(run.columns) == list(ref)
    assert list(ref)[:10] == ["t", "x", "y", "z", "roll", "pitch", "yaw", *[f"q_{j}" for j in JOINTS]]
    assert {"thrust_1", "thrust_6", f"tau_{JOINTS[2]}", "f_c", "x_e", "penetration"} <= set(ref)
    # the extensions the 3-D and planar files have: measured state, disturbances, the laws'
    # diagnostics, the wall
    assert {"x_meas", "yaw_meas", *[f"q_meas_{j}" for j in JOINTS], "f_uav_x", "f_eff_z", "f_t", "f_c_ref",
            "f_c_meas", "f_c_est", "k_est", "tank_energy", "d_e_ref", "d_e_cmd", "wall_point_x", "wall_normal_z"} <= set(ref)
    # no sensor model: the measured columns are the state's; no law diagnostics: NaN
    for c in ("x", "z", "yaw", *[f"q_{j}" for j in JOINTS]):
        assert same(run.columns[c.replace("q_", "q_meas_", 1) if c.startswith("q_") else f"{c}_meas"], run.columns[c]), c
    assert np.isnan(run.columns["tank_energy"]).all() and np.isnan(run.columns["d_e_ref"]).all()
    assert len(run) == len(ref["t"])
    for c in ref:
        assert same(run.columns[c], ref[c]), c
    assert _nan_equal(strip_wall_clock(run.summary), strip_wall_clock(ref_summary))
    assert run.summary["model"] == "multirotor" and run.summary["multirotor"]["joints"] == JOINTS
    d = run.save(tmp_path / "mine")
    assert (d / "trajectory.csv").read_bytes() == (tmp_path / "cli" / "trajectory.csv").read_bytes()
    assert _nan_equal(strip_wall_clock(json.loads((d / "summary.json").read_text())), strip_wall_clock(ref_summary))
    if name == "docking_wall":
        assert run.summary["time_in_contact"] > 3.0 and run.columns["f_c"].max() > 0.3 and run.status == "ok"
    # the directory is marked as a run's, as the CLI marks it
    assert sorted(p.name for p in d.iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())


def test_the_simulator_steps_reproduce_run_and_expose_the_state(docking, tumbling):
    run = aeroarm.run(docking)
    sim = aeroarm.Simulator(docking, record=True)
    assert sim.family == "multirotor" and sim.state_names == tuple(docking.state_names)
    assert list(sim.state) == docking.initial and sim.t == 0.0 and not sim.done
    n = 0
    while not sim.step():
        n += 1
        if n == 1000:  # 2 s: the state is the CSV row's at a time both have
            i = int(round(sim.t * docking.output_rate))
            assert run.columns["t"][i] == sim.t
            for k, name in enumerate(docking.state_names[:-4]):
                assert sim.state[k] == run.columns[name][i], name
            # the quaternion is the unit one the laws read
            assert abs(np.linalg.norm(sim.state[-4:]) - 1.0) < 1e-15
            assert sim.plant_state.shape == (37,) and sim.applied.shape == (9,)
            # the law's applied efforts are within the URDF's ranges
            assert all(abs(sim.applied[6 + j]) <= e for j, e in enumerate([1.0, 1.0, 0.3]))
    assert n == 3000 and sim.status == "ok" and sim.done
    for c in run.columns:
        assert same(sim.columns[c], run.columns[c]), c
    assert _nan_equal(strip_wall_clock(sim.summary()), strip_wall_clock(run.summary))
    assert sim.in_contact == run.summary["final_in_contact"] and sim.contact_force == run.columns["f_c"][-1]

    # commands from Python: the open-loop input set every period reproduces the open-loop run
    u = [0.0] * 6 + [0.05, -0.04, 0.01]
    ref = aeroarm.run(tumbling)
    sim = aeroarm.Simulator(tumbling, record=True)
    while not sim.step(u):
        pass
    for c in ref.columns:
        assert same(sim.columns[c], ref.columns[c]), c
    assert list(sim.applied) == u
    with pytest.raises(ValueError, match=r"9 numbers \[T_1, .*tau_flying_arm_3__j_link_2_link_3\]"):
        aeroarm.Simulator(tumbling).step([0.0] * 7)
    with pytest.raises(ValueError, match="T_2 = NaN is not finite"):
        aeroarm.Simulator(tumbling).step([0.0, float("nan")] + [0.0] * 7)


class OpenLoopAgain:
    """The open-loop law in Python, keeping the states it was given."""

    def __init__(self, u):
        self.u, self.seen = list(u), []

    def update(self, t, state, reference):
        self.seen.append((t, np.array(state), dict(reference)))
        return self.u


def test_a_python_law_on_a_multirotor_reproduces_the_cli_open_loop_run(cli, repo, tumbling, tmp_path):
    ref, _ = cli_files(cli, repo / "scenarios/multirotor/tumbling_open_loop.toml", tmp_path / "cli")
    law = OpenLoopAgain([0.0] * 6 + [0.05, -0.04, 0.01])
    run = aeroarm.run(tumbling, law)
    assert run.summary["controller"] == "python"
    for c in ref:
        assert same(run.columns[c], ref[c]), c
    # the law got the state of `state_names` (the CSV's at the same time) and the reference by name
    assert len(law.seen) == 201  # 2 s at 100 Hz and the closing sample
    t, state, reference = law.seen[100]
    i = int(np.flatnonzero(ref["t"] == t)[0])
    for k, name in enumerate(tumbling.state_names[:-4]):
        assert state[k] == ref[name][i], name
    assert set(reference) >= {"x", "z_ddot", "yaw_dot", "f_c", *[f"q_{j}" for j in JOINTS], f"q_{JOINTS[0]}_dddot"}
    assert reference[f"q_{JOINTS[1]}"] == -0.4  # the initial joint value: the default reference
    # a wrong return value names the inputs; an exception comes back with its traceback
    with pytest.raises(ValueError, match=r"must be 9 numbers \[T_1"):
        aeroarm.run(tumbling, lambda t, x, r: [0.0] * 4)

    def boom(t, x, r):
        raise ZeroDivisionError("inside the law")

    with pytest.raises(ZeroDivisionError, match="inside the law"):
        aeroarm.run(tumbling, boom)


def test_check_gives_the_cli_conditions(cli, repo, tmp_path):
    """`aeroarm.check` of a multirotor scenario gives `aeroarm check --json`'s report (the
    vehicle's, the set-up's and the law's conditions, docs/multirotor.md): the same conditions
    with the same values and verdict; a variant that breaks one (gravity 30 m/s^2: the six 10 N
    rotors cannot hover the vehicle with the 1.5 margin) fails it in both."""
    import json
    import subprocess

    shipped = repo / "scenarios/multirotor/docking_wall.toml"
    heavy = tmp_path / "heavy.toml"
    text = shipped.read_text().replace("gravity = 9.81", "gravity = 30.0")
    heavy.write_text(text.replace('"../../models/', '"' + str(repo / "models") + "/"))
    for path in (shipped, heavy):
        p = subprocess.run([str(cli), "check", str(path), "--json"], capture_output=True, text=True)
        ref = json.loads(p.stdout)
        mine = aeroarm.check(aeroarm.Scenario.load(path))
        assert mine["failed"] == ref["failed"] and mine["all_hold"] == ref["all_hold"], (mine, ref)
        assert mine["verdict"] == ref["outcome"] and mine["passes"] == (p.returncode == 0)
        assert [(c["id"], c["value"], c["holds"]) for c in mine["conditions"]] == [
            (c["id"], c["value"], c["holds"]) for c in ref["conditions"]
        ]
        ids = {c["id"] for c in mine["conditions"]}
        assert {"hover_thrust_max", "allocation_rank", "contact_step"} <= ids
        if path == heavy:
            assert "hover_thrust_max" in mine["failed"] and not mine["passes"]
        else:
            assert mine["passes"], mine["failed"]


def test_mcap_is_written_through_the_cli_writer(docking, tmp_path):
    """`Run.save(dir, mcap=True)` writes trajectory.mcap and metadata.yaml (the CLI's writer,
    the multirotor's layout: /joint_states by URDF joint name), one message per row and topic,
    and a rosbag2 reader opens it; without it no bag is written."""
    run = aeroarm.run(docking.with_values({"duration": 0.1}))
    d = run.save(tmp_path / "bag", mcap=True)
    assert (d / "trajectory.mcap").exists() and (d / "metadata.yaml").exists()
    rosbags = pytest.importorskip("rosbags.rosbag2")
    with rosbags.Reader(d) as bag:
        topics = {c.topic: c for c in bag.connections}
        assert "/joint_states" in topics and "/tf" in topics and "/odom" in topics
        assert all(c.msgcount == len(run) for c in bag.connections)
    run.save(tmp_path / "plain")
    assert (tmp_path / "plain" / "trajectory.csv").exists() and not (tmp_path / "plain" / "trajectory.mcap").exists()
