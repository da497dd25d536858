"""A controller written in Python, run through aeroarm's runner (zero-order hold at
controller.rate, clamping, sensor/actuator/disturbance models, metrics, recording).

    pip install ./crates/py
    python examples/python/custom_controller.py

The law: the paper's arm law (eqs. 7-9) for the joints, and a PD hover with an integral term on
x for the UAV (a simple stand-in, not the paper's thrust vectoring). It keeps its integral in
itself; `reset()` is called at the start of every run.
"""

import math
from pathlib import Path

import numpy as np

import aeroarm

REPO = Path(__file__).resolve().parents[2]


class PidHoverWithArm:
    def __init__(self, M=1.8, m=0.1, g=9.81, r=0.15, c=0.2):
        self.M, self.m, self.g, self.r, self.c = M, m, g, r, c
        self.rate = 1000.0

    def reset(self):
        self.ix = 0.0

    def arm(self, e, e_dot, eps=0.2, k=(1.0, 150.0, 5.0, 150.0)):
        k1, k2, l1, l2 = k[0] * eps, k[1] * eps, k[2], k[3] * eps
        sat = lambda s: max(-1.0, min(1.0, s))  # noqa: E731
        return l2 * sat(k2 / l2 * (e_dot + l1 * sat(k1 / l1 * e)))

    def update(self, t, x, ref):
        # x = [x, y, theta, d_m, d_e, x_dot, y_dot, theta_dot, d_m_dot, d_e_dot] as measured
        s, co = math.sin(x[2]), math.cos(x[2])
        mg = self.m * self.g
        f_e = s * mg + self.m * ref["d_e_ddot"] - self.arm(x[4] - ref["d_e"], x[9] - ref["d_e_dot"])
        f_m = co * mg + self.m * ref["d_m_ddot"] - self.arm(x[3] - ref["d_m"], x[8] - ref["d_m_dot"])
        ex, ey = x[0] - ref["x"], x[1] - ref["y"]
        self.ix += ex / self.rate
        ax = -4.0 * ex - 3.0 * x[5] - 0.5 * self.ix  # desired accelerations
        ay = -6.0 * ey - 4.0 * x[6]
        vx, vy = self.M * ax - f_e, self.M * (self.g + ay) + f_m  # force the body must produce
        theta_c = math.atan2(-vx, vy)
        thrust = math.hypot(vx, vy)
        tau = (self.r + x[4]) * f_m - 80.0 * ((x[2] - theta_c) + 0.35 * x[7])
        return {"u": [thrust, tau / self.c, f_m, f_e], "theta_c": theta_c, "v_c": [vx, vy]}


scn = aeroarm.Scenario.load(REPO / "scenarios/docking.toml")
paper = aeroarm.run(scn)
mine = aeroarm.run(scn, controller=PidHoverWithArm())
for name, r in (("paper", paper), ("python PID", mine)):
    s = r.summary
    print(
        f"{name:>10}: status {s['status']}, max position error {s['max_position_error']:.4f} m, "
        f"max f_c {s['max_f_c']:.3f} N, {s['time_in_contact']:.2f} s in contact"
    )
mine.save(REPO / "out/python/custom_controller")

# a plain callable works too: here an open-loop hover that soon tilts out of the envelope
hover = aeroarm.run(scn.with_values({"duration": 2.0}), controller=lambda t, x, r: np.array([18.74, 0.98, 0.98, 0.0]))
print(f"open-loop hover: {hover.status} at t = {hover.summary['t_end']:.3f} s")
