"""Peers of aeroarm's multirotor family (benches/peers/run_mr.sh drives this file).

The model: models/hexacopter370_flying_arm_3.urdf (eagle-mpc's hexacopter370 with the 3-DOF
flying_arm_3; 9 generalized velocities), read by each library's own URDF parser with a free
root. The run: scenarios/multirotor/tumbling_open_loop.toml (open loop, zero rotor thrust,
constant joint efforts against the URDF damping, the base tumbling; RK4 at 0.2 ms for 2 s,
10 000 steps), the run crates/py/tests/test_multirotor_mujoco.py checks MuJoCo against.

  pinocchio        Pinocchio's `pin.aba` (the articulated-body algorithm, the `pin` package from
                   PyPI, `buildModelFromUrdf` with `JointModelFreeFlyer`) called in a Python loop
                   at the run's initial state: one forward dynamics per call (an RK4 step takes 4)
  mujoco-loop      MuJoCo (the `mujoco` package, its URDF reader, a free joint on the root, its
                   RK4 at 0.2 ms, the run's joint efforts as qfrc_applied): mj_step in a Python loop
  mujoco-rollout   the same steps in one `mujoco.rollout` call (the loop in C)

Each peer prints one JSON line {"peer", "what", "count", "cpu_s", "per_s", "us_each"}: `what` is
"evaluations" (forward dynamics calls) or "RK4 steps"; process CPU time, best of --reps (the
machine is shared). The MuJoCo peers also compare their trajectory with aeroarm's trajectory.csv
(--csv, the run's 100 Hz rows) and print the largest base-position and joint differences.
`table` prints the rows of one run side by side with aeroarm's ratio to each.
"""

import argparse
import csv
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
HEXA = os.path.join(ROOT, "models", "hexacopter370_flying_arm_3.urdf")
STEP, OUTPUT_RATE = 2e-4, 100.0  # the scenario's [sim]


def read_rows(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def quat_wxyz(roll, pitch, yaw):
    """The unit quaternion of ZYX Euler angles (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def rotation(qw):
    w, x, y, z = qw
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def initial(rows, names):
    """The run's first row: position, quaternion (w, x, y, z), joints, inertial velocity, body
    rates, joint rates, joint efforts."""
    r0 = rows[0]
    qw = quat_wxyz(r0["roll"], r0["pitch"], r0["yaw"])
    return (np.array([r0["x"], r0["y"], r0["z"]]), qw, np.array([r0["q_" + n] for n in names]),
            np.array([r0["x_dot"], r0["y_dot"], r0["z_dot"]]),
            np.array([r0["omega_x"], r0["omega_y"], r0["omega_z"]]),
            np.array([r0["qd_" + n] for n in names]), np.array([r0["tau_" + n] for n in names]))


def cpu():
    return time.process_time()


def emit(peer, what, count, cpu_s, **extra):
    line = {"peer": peer, "what": what, "count": count, "cpu_s": cpu_s, "per_s": count / cpu_s,
            "us_each": 1e6 * cpu_s / count}
    line.update(extra)
    print(json.dumps(line), flush=True)


def mujoco_model(mujoco):
    """As crates/py/tests/test_multibody.py: the URDF with a free joint on the root, static bodies
    kept apart, the URDF's joint friction removed (the contract ignores it)."""
    text = open(HEXA).read()
    at = text.index(">", text.index("<robot")) + 1
    text = text[:at] + '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>' + text[at:]
    spec = mujoco.MjSpec.from_string(text)
    spec.worldbody.first_body().add_freejoint()
    for j in spec.joints:
        j.frictionloss = 0.0
    m = spec.compile()
    m.opt.timestep = STEP
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.opt.gravity[:] = [0.0, 0.0, -9.81]
    return m


def cmd_pinocchio(args):
    import pinocchio as pin

    model = pin.buildModelFromUrdf(HEXA, pin.JointModelFreeFlyer())
    data = model.createData()
    names = [model.names[k] for k in range(2, model.njoints)]
    p, qw, qj, p_dot, omega, qd, tau_j = initial(read_rows(args.csv), names)
    # Pinocchio's free flyer: q = [p, x, y, z, w, joints], v = [v_b (body frame), omega, qd]
    q = np.concatenate([p, qw[1:], qw[:1], qj])
    v = np.concatenate([rotation(qw).T @ p_dot, omega, qd])
    tau = np.concatenate([np.zeros(6), tau_j])
    aba = pin.aba
    best = float("inf")
    for _ in range(args.reps):
        c0 = cpu()
        for _ in range(args.calls):
            aba(model, data, q, v, tau)
        best = min(best, cpu() - c0)
    emit("Pinocchio aba (Python loop)", "evaluations", args.calls, best, version=pin.__version__)


def compare(m, trajectory, rows, names):
    """The largest |p - p_aeroarm| [m] and joint difference [rad] over the 100 Hz rows."""
    per_row = round(1.0 / (OUTPUT_RATE * STEP))
    worst_p = worst_q = 0.0
    for k, r in enumerate(rows[1:], start=1):
        qpos = trajectory[k * per_row - 1]
        worst_p = max(worst_p, float(np.abs(np.array([r["x"], r["y"], r["z"]]) - qpos[:3]).max()))
        worst_q = max(worst_q, float(np.abs(np.array([r["q_" + n] for n in names]) - qpos[7:]).max()))
    return worst_p, worst_q


def mujoco_setup(mujoco, rows):
    m = mujoco_model(mujoco)
    names = [m.joint(k + 1).name for k in range(m.njnt - 1)]
    p, qw, qj, p_dot, omega, qd, tau_j = initial(rows, names)
    d = mujoco.MjData(m)
    d.qpos[:] = np.concatenate([p, qw, qj])
    d.qvel[:] = np.concatenate([p_dot, omega, qd])  # the free joint: inertial p_dot, body rates
    d.qfrc_applied[:] = np.concatenate([np.zeros(6), tau_j])
    return m, d, names


def cmd_mujoco_loop(args):
    import mujoco

    rows = read_rows(args.csv)
    nstep = (len(rows) - 1) * round(1.0 / (OUTPUT_RATE * STEP))
    best, trajectory = float("inf"), None
    for _ in range(args.reps):
        m, d, names = mujoco_setup(mujoco, rows)
        out = np.empty((nstep, m.nq))
        step = mujoco.mj_step
        c0 = cpu()
        for k in range(nstep):
            step(m, d)
            out[k] = d.qpos
        best = min(best, cpu() - c0)
        trajectory = out
    wp, wq = compare(m, trajectory, rows, names)
    emit("MuJoCo mj_step RK4 (Python loop)", "RK4 steps", nstep, best, version=mujoco.__version__,
         max_position_diff_m=wp, max_joint_diff_rad=wq)


def cmd_mujoco_rollout(args):
    import mujoco
    from mujoco import rollout

    rows = read_rows(args.csv)
    nstep = (len(rows) - 1) * round(1.0 / (OUTPUT_RATE * STEP))
    best, trajectory = float("inf"), None
    for _ in range(args.reps):
        m, d, names = mujoco_setup(mujoco, rows)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        cspec = mujoco.mjtState.mjSTATE_QFRC_APPLIED
        state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state, spec)
        control = np.tile(d.qfrc_applied, (1, nstep, 1))
        out = np.empty((1, nstep, state.size))
        c0 = cpu()
        rollout.rollout([m], [d], state.reshape(1, -1), control, control_spec=cspec, state=out, nstep=nstep,
                        skip_checks=True)
        best = min(best, cpu() - c0)
        trajectory = out[0, :, 1 : 1 + m.nq]  # the full-physics state: [time, qpos, qvel, ...]
    wp, wq = compare(m, trajectory, rows, names)
    emit("MuJoCo rollout RK4 (C loop)", "RK4 steps", nstep, best, version=mujoco.__version__,
         max_position_diff_m=wp, max_joint_diff_rad=wq)


def cmd_table(args):
    """Each peer's rate next to aeroarm's of the same kind (evaluations or RK4 steps)."""
    results = [json.loads(l) for l in open(args.results) if l.strip().startswith("{")]
    print(f"{'peer':<44} {'what':<12} {'per s (CPU)':>14} {'us each':>9} {'aeroarm is x faster':>20}")
    for r in results:
        base = next((b for b in results if b["what"] == r["what"] and b["peer"].startswith("aeroarm")), None)
        ratio = base["per_s"] / r["per_s"] if base else float("nan")
        print(f"{r['peer']:<44} {r['what']:<12} {r['per_s']:14,.0f} {r['us_each']:9.3f} {ratio:20.2f}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ("pinocchio", "mujoco-loop", "mujoco-rollout"):
        s = sub.add_parser(name)
        s.add_argument("--csv", required=True, help="aeroarm's trajectory.csv of the tumbling run")
        s.add_argument("--reps", type=int, default=3)
        s.add_argument("--calls", type=int, default=100_000, help="pinocchio: aba calls per rep")
    t = sub.add_parser("table")
    t.add_argument("results")
    args = p.parse_args()
    {"pinocchio": cmd_pinocchio, "mujoco-loop": cmd_mujoco_loop, "mujoco-rollout": cmd_mujoco_rollout,
     "table": cmd_table}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
