"""Benchmarks of the Python package (docs/python.md, "Benchmarks"). Not timed tests: numbers.

    pip install "./crates/py[bench]"         # + torch, stable-baselines3 for RotorPy's env
    python benches/python/bench.py [--quick] [--peers]

1. `aeroarm.run` against the CLI on scenarios/docking.toml (60 s at 1 kHz, RK4 at 10 kHz): the
   Python call (rows kept in memory, then `save`), the CLI process (`aeroarm run --no-plots
   --no-view`), and the runner's own time in the CLI's summary.json.
2. `Simulator.step` calls per second (one control period each) with the scenario's law and with
   a command from Python.
3. The native vector env (aeroarm/Dock-v0, frame_skip 20: one env step = 20 control periods =
   40 RK4 steps of the full model) in env-steps/s for 1, 64 and 1024 envs.
4. With --peers, in the same run: RotorPy's batched `QuadrotorEnv` (torch, rk4, 100 Hz, one
   integration step per env step) and pybullet stepped the way gym-pybullet-drones steps it
   (240 Hz physics, 8 physics steps per 30 Hz env step, four rotor forces and a yaw torque per
   drone per physics step, all drones in one world): gym-pybullet-drones itself is not on the PyPI
   index this machine reaches.

Prints `name: value` lines (machine-dependent: quote them with the date and the machine).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]


def say(name: str, value) -> None:
    print(f"{name}: {value}", flush=True)


def best_of(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_run(repeat: int) -> None:
    import aeroarm

    scn = aeroarm.Scenario.load(REPO / "scenarios/docking.toml")
    cli = Path(os.environ.get("AEROARM_BIN", REPO / "target/release/aeroarm"))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cli"
        t_cli = best_of(
            lambda: subprocess.run(
                [str(cli), "run", str(REPO / "scenarios/docking.toml"), "--out", str(out), "--quiet", "--no-plots", "--no-view"],
                check=True,
            ),
            repeat,
        )
        runner = json.loads((out / "summary.json").read_text())["wall_clock_s"]
        t_run = best_of(lambda: aeroarm.run(scn), repeat)
        t_save = best_of(lambda: aeroarm.run(scn).save(Path(tmp) / "py"), repeat)
    say("run.cli_process_s", f"{t_cli:.3f}")
    say("run.cli_runner_s (summary.json wall_clock_s)", f"{runner:.3f}")
    say("run.python_run_s (rows in memory, columns as numpy)", f"{t_run:.3f}")
    say("run.python_run_and_save_s", f"{t_save:.3f}")
    say("run.python_over_cli_process", f"{t_save / t_cli:.2f}x")


def bench_simulator(repeat: int) -> None:
    import aeroarm

    scn = aeroarm.Scenario.load(REPO / "scenarios/docking.toml").with_values({"duration": 10.0})
    sim = aeroarm.Simulator(scn)
    n = round(scn.duration * scn.rate) + 1

    def own():
        sim.reset()
        while not sim.step():
            pass

    t_own = best_of(own, repeat)
    say("simulator.step_own_law_per_s", f"{n / t_own:.0f}")
    # a command from Python every period: the paper's law's own command, read back from the
    # run (so the run docks as usual and the loop is the cost of step(u) itself)
    ref = aeroarm.Simulator(scn, record=False)
    commands = []
    while not ref.step():
        commands.append(ref.applied.tolist())
    commands.append(ref.applied.tolist())
    t0 = time.perf_counter()
    sim.reset()
    for u in commands:
        if sim.step(u):
            break
    t_ext = time.perf_counter() - t0
    say("simulator.step_python_command_per_s", f"{len(commands) / t_ext:.0f}")


def bench_python_law() -> None:
    import aeroarm

    sys.path.insert(0, str(REPO / "crates/py/tests"))
    from test_api import PaperAgain

    scn = aeroarm.Scenario.load(REPO / "scenarios/docking.toml")
    law = PaperAgain(scn.to_toml_text())
    t0 = time.perf_counter()
    aeroarm.run(scn, controller=law)
    dt = time.perf_counter() - t0
    say("run.python_paper_law_s (docking, 60 001 Python calls)", f"{dt:.3f} ({dt / 60001 * 1e6:.1f} us per control period)")


def bench_vector(sizes, steps: int) -> None:
    import gymnasium as gym

    import aeroarm.gym  # noqa: F401

    for n in sizes:
        venv = gym.make_vec("aeroarm/Dock-v0", num_envs=n, vectorization_mode="vector_entry_point")
        venv.reset(seed=0)
        a = np.zeros((n, 4), dtype=np.float32)
        k = max(5, steps // n) if n > 1 else steps
        venv.step(a)
        t0 = time.perf_counter()
        for _ in range(k):
            venv.step(a)
        dt = time.perf_counter() - t0
        say(f"vector_env.dock_{n}_envs_env_steps_per_s", f"{n * k / dt:.0f} ({n * k * 40 / dt / 1e6:.2f} M RK4 steps/s)")


def bench_rotorpy(sizes, steps: int) -> None:
    try:
        import torch
        from rotorpy.learning.quadrotor_environments import QuadrotorEnv
        from rotorpy.vehicles.crazyflie_params import quad_params
        import rotorpy
    except Exception as e:  # noqa: BLE001
        say("peers.rotorpy", f"not run: {type(e).__name__}: {e}")
        return
    torch.set_num_threads(os.cpu_count() or 1)
    from rotorpy.vehicles.multirotor import BatchedMultirotorParams

    for n in sizes:
        init_speed = 1788.53
        x0 = {
            "x": torch.zeros(n, 3).double(),
            "v": torch.zeros(n, 3).double(),
            "q": torch.tensor([0, 0, 0, 1]).repeat(n, 1).double(),
            "w": torch.zeros(n, 3).double(),
            "wind": torch.zeros(n, 3).double(),
            "rotor_speeds": torch.tensor([init_speed] * 4).repeat(n, 1).double(),
        }
        params = BatchedMultirotorParams([quad_params] * n, n, torch.device("cpu"))
        env = QuadrotorEnv(n, initial_states=x0, control_mode="cmd_motor_speeds", quad_params=params, max_time=60, sim_rate=100)
        env.reset()
        a = np.zeros((n, 4))
        k = max(5, steps // n) if n > 1 else steps
        env.step(a)
        t0 = time.perf_counter()
        for _ in range(k):
            env.step(a)
        dt = time.perf_counter() - t0
        say(f"peers.rotorpy_{n}_envs_env_steps_per_s", f"{n * k / dt:.0f} (rotorpy {getattr(rotorpy, '__version__', '3.0.0')}, torch {torch.__version__})")


def bench_pybullet(sizes, steps: int) -> None:
    try:
        import pybullet as p
    except Exception as e:  # noqa: BLE001
        say("peers.pybullet", f"not run: {type(e).__name__}: {e}")
        return
    for n in sizes:
        cid = p.connect(p.DIRECT)
        p.setGravity(0, 0, -9.8, physicsClientId=cid)
        p.setTimeStep(1 / 240, physicsClientId=cid)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.05, 0.05, 0.01], physicsClientId=cid)
        drones = [
            p.createMultiBody(0.027, shape, basePosition=[0.2 * (i % 32), 0.2 * (i // 32), 1.0], physicsClientId=cid)
            for i in range(n)
        ]
        f = 0.027 * 9.8 / 4
        arms = [[0.028, 0.028, 0], [-0.028, 0.028, 0], [-0.028, -0.028, 0], [0.028, -0.028, 0]]

        def env_step():
            for _ in range(8):  # 240 Hz physics, 30 Hz control (gym-pybullet-drones' defaults)
                for d in drones:
                    p.getBasePositionAndOrientation(d, physicsClientId=cid)
                    p.getBaseVelocity(d, physicsClientId=cid)
                    for arm in arms:
                        p.applyExternalForce(d, -1, [0, 0, f], arm, p.LINK_FRAME, physicsClientId=cid)
                    p.applyExternalTorque(d, -1, [0, 0, 0], p.LINK_FRAME, physicsClientId=cid)
                p.stepSimulation(physicsClientId=cid)

        k = max(3, steps // n) if n > 1 else steps
        env_step()
        t0 = time.perf_counter()
        for _ in range(k):
            env_step()
        dt = time.perf_counter() - t0
        p.disconnect(cid)
        say(f"peers.pybullet_gpd_style_{n}_drones_env_steps_per_s", f"{n * k / dt:.0f} (8 physics steps each)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repeats and steps")
    ap.add_argument("--peers", action="store_true", help="also RotorPy and pybullet")
    args = ap.parse_args()
    repeat, steps = (1, 2000) if args.quick else (3, 20000)
    sizes = [1, 64, 1024]
    import aeroarm

    say("machine", f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, aeroarm {aeroarm.__version__}")
    say("date", time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    bench_run(repeat)
    bench_simulator(repeat)
    bench_python_law()
    bench_vector(sizes, steps)
    if args.peers:
        for peer in (bench_rotorpy, bench_pybullet):
            try:
                peer(sizes, steps // 4)
            except Exception as e:  # noqa: BLE001  (a peer's failure is reported, not fatal)
                say(f"peers.{peer.__name__}", f"failed: {type(e).__name__}: {e}")


if __name__ == "__main__":
    sys.exit(main())
