"""Python peers of aeroarm's docking closed loop (benches/peers/run.sh drives this file).

The same closed loop as scenarios/docking.toml: the full Lagrangian model (point masses M, m_m,
m_e and pitch inertia J_uav + J_m + J_e), the paper controller at 1 kHz with zero-order hold, a
unilateral Kelvin-Voigt wall on the end effector, the docking references. Peers:

  mujoco-loop     MuJoCo, RK4 at 1e-4 s, mj_step in a Python loop, controller in Python
  mujoco-rollout  MuJoCo, RK4, mujoco.rollout over each 1 ms control period (10 steps)
  mujoco-rollout-batch  a campaign: --trajectories N docking runs (walls spread as closed_loop.h's
                  campaign_wall_x), all advanced together: per 1 ms the controller for all N in
                  numpy, then one mujoco.rollout.Rollout(nthread=--threads) call of 10 steps each
  scipy-rk45      SciPy solve_ivp RK45 over each 1 ms zero-order-hold segment, numpy model
  numpy-rk4       a numpy RK4 loop at 1e-4 s of the same model

In MuJoCo the wall force is computed by the controller at every sample (1 kHz, held), applied to
the effector body through xfrc_applied: MuJoCo has no Kelvin-Voigt law of its own to match
aeroarm's, so its motion is compared on the contact-free part (t < 33 s) and after contact only
reported. The numpy model evaluates the wall force at every stage, like aeroarm (without locating
the onset inside a step).

Each peer prints one JSON line {"peer", "sim_s", "steps", "cpu_s", "wall_s", "steps_per_cpu_s",
"steps_per_wall_s"} and writes its 100 Hz rows (t, q, q_dot) to --csv. `compare` reads aeroarm's
trajectory.csv and the peers' CSVs and prints the differences of x, y, theta, d_e at a few times.
"""

import argparse
import csv
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

# ---- parameters (scenarios/docking.toml) ----
G = 9.81
M_UAV, J_UAV = 1.8, 0.019
M_LINK, J_LINK = 0.01, 1e-4
M_EFF, J_EFF = 0.1, 1e-4
R_ARM, H_ARM, C_FLAP = 0.15, 0.0, 0.2
WALL_X, WALL_K, WALL_B = 1.1, 1000.0, 10.0
K1S, K2S, L1S, L2S = 1.0, 150.0, 5.0, 150.0
EPS, EPS_M, KP, KD = 0.3, 0.2, 80.0, 0.35
STEP, RATE, OUTPUT_RATE = 1e-4, 1000.0, 100.0
STEPS_PER_CONTROL = 10
STEPS_PER_ROW = 100
X0 = [0.0, 1.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0]


# ---- references ----
def quintic(t, t0, v0, t1, v1):
    if t <= t0:
        return v0, 0.0, 0.0
    if t >= t1:
        return v1, 0.0, 0.0
    dt = t1 - t0
    u = (t - t0) / dt
    dv = v1 - v0
    u2 = u * u
    u3 = u2 * u
    return (
        v0 + dv * (10.0 * u3 - 15.0 * u2 * u2 + 6.0 * u3 * u2),
        dv * (30.0 * u2 - 60.0 * u3 + 30.0 * u2 * u2) / dt,
        dv * (60.0 * u - 180.0 * u2 + 120.0 * u3) / (dt * dt),
    )


def docking_refs(t):
    return (quintic(t, 2.0, 0.0, 17.0, 0.75), (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), quintic(t, 30.0, 0.05, 40.0, 0.20))


# ---- controller (aeroarm_core::control::Controller::update, kind paper) ----
def sat1(s):
    return -1.0 if s < -1.0 else (1.0 if s > 1.0 else s)


def clamp(v, lo, hi):
    return lo if v < lo else (hi if v > hi else v)


def nested(e, ed, k1, k2, l1, l2):
    return l2 * sat1(k2 / l2 * (ed + l1 * sat1(k1 / l1 * e)))


def paper_controller(x, refs):
    """x = [q, q_dot] (sequence of 10 floats); returns the clamped [T, F, f_m, f_e]."""
    rx, ry, rdm, rde = refs
    s, c = math.sin(x[2]), math.cos(x[2])
    k1, k2, l1, l2 = EPS_M * K1S, EPS_M * K2S, L1S, EPS_M * L2S
    mg = M_EFF * G
    fe_c = s * mg + M_EFF * rde[2] - nested(x[4] - rde[0], x[9] - rde[1], k1, k2, l1, l2)
    fm_c = c * mg + M_EFF * rdm[2] - nested(x[3] - rdm[0], x[8] - rdm[1], k1, k2, l1, l2)
    f_e, f_m = clamp(fe_c, -7.0, 7.0), clamp(fm_c, -7.0, 7.0)
    pk1, pk2, pl1, pl2 = EPS * K1S, EPS * K2S, L1S, EPS * L2S
    vx = -nested(x[0] - rx[0], x[5] - rx[1], pk1, pk2, pl1, pl2)
    vy = M_UAV * G - nested(x[1] - ry[0], x[6] - ry[1], pk1, pk2, pl1, pl2)
    root = math.sqrt(max(vx * vx + vy * vy - f_e * f_e, 0.0))
    theta_c = math.atan2(-vx, vy) + math.atan2(-f_e, root)
    tau = -(x[3] - H_ARM) * f_e + (R_ARM + x[4]) * f_m - KP * ((x[2] - theta_c) + KD * x[7])
    return [clamp(root + f_m, 0.0, 30.0), clamp(tau / C_FLAP, -3.0, 3.0), f_m, f_e]


def wall_force(x):
    s, c = math.sin(x[2]), math.cos(x[2])
    a, b = x[3] - H_ARM, R_ARM + x[4]
    delta = x[0] + c * b - s * a - WALL_X
    if delta <= 0.0:
        return 0.0
    delta_dot = x[5] + (-s * b - c * a) * x[7] - s * x[8] + c * x[9]
    return max(WALL_K * delta + WALL_B * delta_dot, 0.0)


# ---- the full model in numpy (M(q) assembled, np.linalg.solve) ----
def derivative_numpy(x, u):
    th, dm, de = x[2], x[3], x[4]
    thd, ad, ld = x[7], x[8], x[9]
    s, c = math.sin(th), math.cos(th)
    a, b = dm - H_ARM, R_ARM + de
    mm, me = M_LINK, M_EFF
    t = np.array([c, s])
    n = np.array([-s, c])
    jm = np.zeros((2, 5))
    jm[:, 0:2] = np.eye(2)
    jm[:, 2] = R_ARM * n - a * t
    jm[:, 3] = n
    je = np.zeros((2, 5))
    je[:, 0:2] = np.eye(2)
    je[:, 2] = b * n - a * t
    je[:, 3] = n
    je[:, 4] = t
    mq = mm * jm.T @ jm + me * je.T @ je
    mq[0, 0] += M_UAV
    mq[1, 1] += M_UAV
    mq[2, 2] += J_UAV + J_LINK + J_EFF
    gm = -thd * thd * (R_ARM * t + a * n) - 2.0 * thd * ad * t
    ge = -thd * thd * (b * t + a * n) + 2.0 * thd * (ld * n - ad * t)
    up = np.array([0.0, G])
    bias = mm * jm.T @ (gm + up) + me * je.T @ (ge + up)
    bias[1] += M_UAV * G
    fc = wall_force(x)
    T, F, f_m, f_e = u
    xi = np.array([-s * T + c * F, c * T + s * F, C_FLAP * F, f_m, f_e]) - fc * je[0]
    qdd = np.linalg.solve(mq, xi - bias)
    return np.concatenate((x[5:], qdd))


# ---- drivers ----
class Rows:
    def __init__(self):
        self.rows = []

    def add(self, t, x):
        self.rows.append([t] + [float(v) for v in x])

    def write(self, path):
        if not path:
            return
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "x", "y", "theta", "d_m", "d_e", "x_dot", "y_dot", "theta_dot", "d_m_dot", "d_e_dot"])
            for r in self.rows:
                w.writerow([repr(v) for v in r])


def mujoco_model():
    import mujoco

    m = mujoco.MjModel.from_xml_path(os.path.join(HERE, "aeroarm_planar.xml"))
    return mujoco, m, m.body("effector").id


def run_mujoco_loop(sim_s, rows):
    mujoco, m, eff = mujoco_model()
    d = mujoco.MjData(m)
    d.qpos[:] = X0[:5]
    d.qvel[:] = X0[5:]
    steps = int(round(sim_s / STEP))
    qpos, qvel, ctrl, xfrc = d.qpos, d.qvel, d.ctrl, d.xfrc_applied
    step = mujoco.mj_step
    for n in range(steps + 1):
        if n % STEPS_PER_CONTROL == 0:
            x = list(qpos) + list(qvel)
            ctrl[:] = paper_controller(x, docking_refs((n // STEPS_PER_CONTROL) / RATE))
            xfrc[eff, 0] = -wall_force(x)
        if n % STEPS_PER_ROW == 0:
            rows.add(n * STEP, list(qpos) + list(qvel))
        if n == steps:
            break
        step(m, d)
    return steps


def run_mujoco_rollout(sim_s, rows):
    mujoco, m, eff = mujoco_model()
    from mujoco import rollout

    d = mujoco.MjData(m)
    d.qpos[:] = X0[:5]
    d.qvel[:] = X0[5:]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    cspec = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_XFRC_APPLIED
    nstate = mujoco.mj_stateSize(m, spec)
    nctrl = mujoco.mj_stateSize(m, cspec)
    state = np.empty(nstate)
    mujoco.mj_getState(m, d, state, spec)
    # index of qpos/qvel in the full-physics state: [time, qpos, qvel, act, ...]
    iq, iv = 1, 1 + m.nq
    control = np.zeros((1, STEPS_PER_CONTROL, nctrl))
    out = np.empty((1, STEPS_PER_CONTROL, nstate))
    periods = int(round(sim_s * RATE))
    for k in range(periods + 1):
        x = list(state[iq : iq + m.nq]) + list(state[iv : iv + m.nv])
        if k % (STEPS_PER_ROW // STEPS_PER_CONTROL) == 0:
            rows.add(k / RATE, x)
        if k == periods:
            break
        u = paper_controller(x, docking_refs(k / RATE))
        c = np.zeros(nctrl)
        c[: m.nu] = u
        c[m.nu + 6 * eff] = -wall_force(x)
        control[0, :, :] = c
        rollout.rollout([m], [d], state.reshape(1, nstate), control, control_spec=cspec, state=out, nstep=STEPS_PER_CONTROL, skip_checks=True)
        state = out[0, -1].copy()
    return periods * STEPS_PER_CONTROL


# ---- the campaign: N trajectories at once (numpy over the trajectories) ----
def campaign_wall_x(i, n):
    return 1.05 + 0.1 * (i + 0.5) / n


def sat_v(s):
    return np.clip(s, -1.0, 1.0)


def nested_v(e, ed, k1, k2, l1, l2):
    return l2 * sat_v(k2 / l2 * (ed + l1 * sat_v(k1 / l1 * e)))


def paper_controller_v(x, refs):
    """paper_controller for the rows of x (N x 10): returns T, F, f_m, f_e (each N)."""
    rx, ry, rdm, rde = refs
    s, c = np.sin(x[:, 2]), np.cos(x[:, 2])
    k1, k2, l1, l2 = EPS_M * K1S, EPS_M * K2S, L1S, EPS_M * L2S
    mg = M_EFF * G
    fe_c = s * mg + M_EFF * rde[2] - nested_v(x[:, 4] - rde[0], x[:, 9] - rde[1], k1, k2, l1, l2)
    fm_c = c * mg + M_EFF * rdm[2] - nested_v(x[:, 3] - rdm[0], x[:, 8] - rdm[1], k1, k2, l1, l2)
    f_e, f_m = np.clip(fe_c, -7.0, 7.0), np.clip(fm_c, -7.0, 7.0)
    pk1, pk2, pl1, pl2 = EPS * K1S, EPS * K2S, L1S, EPS * L2S
    vx = -nested_v(x[:, 0] - rx[0], x[:, 5] - rx[1], pk1, pk2, pl1, pl2)
    vy = M_UAV * G - nested_v(x[:, 1] - ry[0], x[:, 6] - ry[1], pk1, pk2, pl1, pl2)
    root = np.sqrt(np.maximum(vx * vx + vy * vy - f_e * f_e, 0.0))
    theta_c = np.arctan2(-vx, vy) + np.arctan2(-f_e, root)
    tau = -(x[:, 3] - H_ARM) * f_e + (R_ARM + x[:, 4]) * f_m - KP * ((x[:, 2] - theta_c) + KD * x[:, 7])
    return np.clip(root + f_m, 0.0, 30.0), np.clip(tau / C_FLAP, -3.0, 3.0), f_m, f_e


def wall_force_v(x, wall_x):
    s, c = np.sin(x[:, 2]), np.cos(x[:, 2])
    a, b = x[:, 3] - H_ARM, R_ARM + x[:, 4]
    delta = x[:, 0] + c * b - s * a - wall_x
    delta_dot = x[:, 5] + (-s * b - c * a) * x[:, 7] - s * x[:, 8] + c * x[:, 9]
    return np.where(delta > 0.0, np.maximum(WALL_K * delta + WALL_B * delta_dot, 0.0), 0.0)


def run_mujoco_rollout_batch(sim_s, rows, n=8, threads=2):
    """The campaign through mujoco.rollout: all n trajectories per 1 ms period in one call."""
    mujoco, m, eff = mujoco_model()
    from mujoco import rollout

    datas = [mujoco.MjData(m) for _ in range(threads)]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    cspec = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_XFRC_APPLIED
    nstate = mujoco.mj_stateSize(m, spec)
    nctrl = mujoco.mj_stateSize(m, cspec)
    d0 = datas[0]
    d0.qpos[:] = X0[:5]
    d0.qvel[:] = X0[5:]
    one = np.empty(nstate)
    mujoco.mj_getState(m, d0, one, spec)
    state = np.tile(one, (n, 1))
    iq, iv = 1, 1 + m.nq
    wall_x = np.array([campaign_wall_x(i, n) for i in range(n)])
    control = np.zeros((n, STEPS_PER_CONTROL, nctrl))
    out = np.empty((n, STEPS_PER_CONTROL, nstate))
    models = [m] * n
    periods = int(round(sim_s * RATE))
    with rollout.Rollout(nthread=threads) as r:
        for k in range(periods):
            x = np.concatenate((state[:, iq:iq + m.nq], state[:, iv:iv + m.nv]), axis=1)
            u = paper_controller_v(x, docking_refs(k / RATE))
            for j in range(4):
                control[:, :, j] = u[j][:, None]
            control[:, :, m.nu + 6 * eff] = -wall_force_v(x, wall_x)[:, None]
            r.rollout(models, datas, state, control, control_spec=cspec, state=out, nstep=STEPS_PER_CONTROL, skip_checks=True)
            state = out[:, -1].copy()
    x = np.concatenate((state[:, iq:iq + m.nq], state[:, iv:iv + m.nv]), axis=1)
    rows.add(sim_s, x[n // 2])
    return n * periods * STEPS_PER_CONTROL


def run_numpy_rk4(sim_s, rows):
    x = np.array(X0)
    steps = int(round(sim_s / STEP))
    h = STEP
    u = None
    for n in range(steps + 1):
        if n % STEPS_PER_CONTROL == 0:
            u = paper_controller(x, docking_refs((n // STEPS_PER_CONTROL) / RATE))
        if n % STEPS_PER_ROW == 0:
            rows.add(n * h, x)
        if n == steps:
            break
        k1 = derivative_numpy(x, u)
        k2 = derivative_numpy(x + 0.5 * h * k1, u)
        k3 = derivative_numpy(x + 0.5 * h * k2, u)
        k4 = derivative_numpy(x + h * k3, u)
        x = x + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
    return steps


def run_scipy_rk45(sim_s, rows, rtol=1e-9, atol=1e-12):
    from scipy.integrate import solve_ivp

    x = np.array(X0)
    periods = int(round(sim_s * RATE))
    per_row = STEPS_PER_ROW // STEPS_PER_CONTROL
    for k in range(periods + 1):
        if k % per_row == 0:
            rows.add(k / RATE, x)
        if k == periods:
            break
        u = paper_controller(x, docking_refs(k / RATE))
        sol = solve_ivp(lambda t, y: derivative_numpy(y, u), (k / RATE, (k + 1) / RATE), x, method="RK45", rtol=rtol, atol=atol, max_step=1.0 / RATE)
        x = sol.y[:, -1]
    return periods * STEPS_PER_CONTROL


PEERS = {
    "mujoco-loop": run_mujoco_loop,
    "mujoco-rollout": run_mujoco_rollout,
    "mujoco-rollout-batch": run_mujoco_rollout_batch,
    "numpy-rk4": run_numpy_rk4,
    "scipy-rk45": run_scipy_rk45,
}


def cmd_run(args):
    rows = Rows()
    c0, w0 = time.process_time(), time.perf_counter()
    name, sim_s = args.peer, args.duration
    if args.peer == "mujoco-rollout-batch":
        steps = run_mujoco_rollout_batch(args.duration, rows, args.trajectories, args.threads)
        name = f"mujoco-rollout-batch, {args.threads} threads, {args.trajectories} trajectories"
        sim_s = args.duration * args.trajectories
    else:
        steps = PEERS[args.peer](args.duration, rows)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    rows.write(args.csv)
    print(json.dumps({"peer": name, "sim_s": sim_s, "steps": steps, "cpu_s": cpu, "wall_s": wall,
                      "steps_per_cpu_s": steps / cpu, "steps_per_wall_s": steps / wall}))


def read_rows(path):
    with open(path) as f:
        r = csv.DictReader(f)
        out = {}
        for row in r:
            t = round(float(row["t"]) * OUTPUT_RATE)
            out[t] = {k: float(row[k]) for k in ("x", "y", "theta", "d_e")}
        return out


def cmd_compare(args):
    ref = read_rows(args.aeroarm)
    times = [float(t) for t in args.times.split(",")]
    print(f"{'peer':<18} {'t [s]':>6} {'dx [m]':>10} {'dy [m]':>10} {'dtheta':>10} {'dd_e [m]':>10}")
    for spec in args.peers:
        name, path = spec.split("=", 1)
        rows = read_rows(path)
        for t in times:
            k = round(t * OUTPUT_RATE)
            if k not in rows or k not in ref:
                continue
            d = {q: rows[k][q] - ref[k][q] for q in ("x", "y", "theta", "d_e")}
            print(f"{name:<18} {t:6.1f} {d['x']:10.2e} {d['y']:10.2e} {d['theta']:10.2e} {d['d_e']:10.2e}")
        # max over the contact-free part and over everything compared
        common = sorted(set(rows) & set(ref))
        free = [k for k in common if k <= 33 * OUTPUT_RATE]
        for label, ks in (("t<=33s", free), ("all", common)):
            if ks:
                m = max(max(abs(rows[k][q] - ref[k][q]) for q in ("x", "y", "theta", "d_e")) for k in ks)
                print(f"{name:<18} max |diff| of x, y, theta, d_e over {label} ({ks[-1] / OUTPUT_RATE:g} s): {m:.2e}")


def cmd_time(args):
    """Run a command `--reps` times; report the fastest child CPU time (user + sys) and wall time."""
    import subprocess

    best_cpu = best_wall = float("inf")
    for _ in range(args.reps):
        w0 = time.perf_counter()
        proc = subprocess.Popen(args.command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _, status, ru = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - w0
        if status != 0:
            sys.exit(f"{args.command}: exit status {status}")
        best_cpu = min(best_cpu, ru.ru_utime + ru.ru_stime)
        best_wall = min(best_wall, wall)
    print(json.dumps({"peer": args.name, "sim_s": args.sim_s, "steps": args.steps, "cpu_s": best_cpu, "wall_s": best_wall,
                      "steps_per_cpu_s": args.steps / best_cpu, "steps_per_wall_s": args.steps / best_wall}))


def cmd_table(args):
    """The peer table from the JSON lines of one run: steps/s and aeroarm's ratio to each peer."""
    results = []
    with open(args.results) as f:
        for line in f:
            line = line.strip()
            if line.startswith("{"):
                results.append(json.loads(line))
    base = next(r for r in results if r["peer"] == args.baseline)
    print(f"{'peer':<28} {'sim [s]':>7} {'steps/s (CPU)':>14} {'steps/s (wall)':>15} {'us/step':>8} {'aeroarm is x faster':>20}")
    for r in sorted(results, key=lambda r: -r["steps_per_cpu_s"]):
        ratio = base["steps_per_cpu_s"] / r["steps_per_cpu_s"]
        print(f"{r['peer']:<28} {r['sim_s']:7g} {r['steps_per_cpu_s']:14,.0f} {r['steps_per_wall_s']:15,.0f} "
              f"{1e6 / r['steps_per_cpu_s']:8.3f} {ratio:20.2f}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("peer", choices=sorted(PEERS))
    r.add_argument("--duration", type=float, default=60.0)
    r.add_argument("--csv")
    r.add_argument("--threads", type=int, default=2, help="mujoco-rollout-batch: rollout threads")
    r.add_argument("--trajectories", type=int, default=8, help="mujoco-rollout-batch: trajectories")
    c = sub.add_parser("compare")
    c.add_argument("aeroarm")
    c.add_argument("peers", nargs="+", help="NAME=FILE.csv")
    c.add_argument("--times", default="1,2,5,10,20,30,35,40,60")
    tm = sub.add_parser("time")
    tm.add_argument("--name", required=True)
    tm.add_argument("--reps", type=int, default=3)
    tm.add_argument("--sim-s", type=float, required=True)
    tm.add_argument("--steps", type=int, required=True)
    tm.add_argument("command", nargs=argparse.REMAINDER)
    tb = sub.add_parser("table")
    tb.add_argument("results")
    tb.add_argument("--baseline", default="aeroarm run (CSV)")
    args = p.parse_args()
    {"run": cmd_run, "compare": cmd_compare, "time": cmd_time, "table": cmd_table}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
