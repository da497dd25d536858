"""The multirotor family against a second simulator: MuJoCo (the `mujoco` package) loads the
shipped hexacopter370 URDF with a free joint on its root and, with its RK4 integrator at the same
step and the same applied joint efforts (zero rotor thrust), reproduces the open-loop tumbling run
`aeroarm run scenarios/multirotor/tumbling_open_loop.toml` (the base spinning, the joints driven
against their URDF damping) to 1e-8 m over 2 s. MuJoCo integrates its own quaternion (its
exponential map) and its own dynamics; aeroarm integrates the quaternion's ODE and the
articulated-body algorithm: two implementations, one trajectory (docs/multirotor.md)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from conftest import run_cli

SCENARIO = "scenarios/multirotor/tumbling_open_loop.toml"


def quat_wxyz(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The unit quaternion of ZYX Euler angles (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def test_tumbling_run_matches_mujoco(cli, repo, tmp_path):
    mujoco = pytest.importorskip("mujoco")
    from test_multibody import HEXA, mujoco_model

    out = tmp_path / "run"
    run_cli(cli, "run", SCENARIO, "--out", out, "--no-plots", "--no-view")
    with open(out / "trajectory.csv", newline="") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]

    m = mujoco_model(HEXA, mujoco)
    step, output_rate = 2e-4, 100.0  # the scenario's [sim]
    m.opt.timestep = step
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.opt.gravity[:] = [0.0, 0.0, -9.81]
    d = mujoco.MjData(m)
    names = [m.joint(k + 1).name for k in range(m.njnt - 1)]
    r0 = rows[0]
    d.qpos[:] = np.concatenate(
        [[r0["x"], r0["y"], r0["z"]], quat_wxyz(r0["roll"], r0["pitch"], r0["yaw"]), [r0["q_" + n] for n in names]]
    )
    # MuJoCo's free joint: inertial linear velocity (the contract's p_dot), then the body rates
    d.qvel[:] = np.concatenate(
        [
            [r0["x_dot"], r0["y_dot"], r0["z_dot"]],
            [r0["omega_x"], r0["omega_y"], r0["omega_z"]],
            [r0["qd_" + n] for n in names],
        ]
    )
    assert all(r0[f"thrust_{i}"] == 0.0 for i in range(1, 7))
    d.qfrc_applied[:] = np.concatenate([np.zeros(6), [r0["tau_" + n] for n in names]])
    per_row = round(1.0 / (output_rate * step))
    worst_p = worst_q = 0.0
    for r in rows[1:]:
        for _ in range(per_row):
            mujoco.mj_step(m, d)
        worst_p = max(worst_p, float(np.abs(np.array([r["x"], r["y"], r["z"]]) - d.qpos[:3]).max()))
        worst_q = max(worst_q, float(np.abs(np.array([r["q_" + n] for n in names]) - d.qpos[7:]).max()))
    assert rows[-1]["t"] == pytest.approx(2.0)
    travelled = float(np.abs(np.array([rows[-1]["z"] - r0["z"]])).max())
    print(f"tumbling vs MuJoCo over 2 s: max |p - p_mujoco| = {worst_p:.3e} m, max joint diff {worst_q:.3e} rad "
          f"(the base fell {travelled:.3f} m)")
    assert travelled > 1.0  # the run does move
    assert worst_p < 1e-8 and worst_q < 1e-8
