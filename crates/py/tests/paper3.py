"""The 3-D paper law (scenario-contract-3d.md, "Controllers": the arm, position, thrust-vectoring
and attitude laws) written again in Python with numpy from crates/core/src/spatial/control.rs,
operation for operation (the quaternion and rotation formulas are nalgebra's, which the Rust laws
call), so that it reproduces `kind = "paper"` up to the last-bit differences between Python's C
library and the Rust `libm` crate in sin, cos, atan2, acos and hypot.

It reads the 25-number state of `aeroarm.STATE3_NAMES`: positions and joints from `q`, their
rates from `q_dot`, the attitude from the quaternion and the body rates from `omega` (the Euler
angles are not used: the laws never need them)."""

from __future__ import annotations

import math

import numpy as np

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib


def wrap_pi(a: float) -> float:
    """An angle wrapped to (-pi, pi] (rotation::wrap_pi)."""
    if -math.pi < a <= math.pi:
        return a
    w = math.remainder(a, 2.0 * math.pi)
    if w <= -math.pi:
        w += 2.0 * math.pi
    return w


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of [w, x, y, z] quaternions, in nalgebra's order of operations."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def quat_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """[w, x, y, z] of R = Rz(yaw) Ry(pitch) Rx(roll) (nalgebra's from_euler_angles)."""
    sr, cr = math.sin(roll * 0.5), math.cos(roll * 0.5)
    sp, cp = math.sin(pitch * 0.5), math.cos(pitch * 0.5)
    sy, cy = math.sin(yaw * 0.5), math.cos(yaw * 0.5)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def rotation_third_row(q: np.ndarray) -> np.ndarray:
    """The third row of R of a unit quaternion [w, x, y, z] (R^T e_z)."""
    w, i, j, k = q
    ww, ii, jj, kk = w * w, i * i, j * j, k * k
    ik, wj, wi, jk = i * k * 2.0, w * j * 2.0, w * i * 2.0, j * k * 2.0
    return np.array([ik - wj, wi + jk, ww - ii - jj + kk])


def log_vee(q: np.ndarray) -> np.ndarray:
    """The rotation vector of a unit quaternion [w, x, y, z], angle in [0, pi]."""
    v = q[1:] if q[0] >= 0.0 else -q[1:]
    sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    if sq <= 0.0:
        return np.zeros(3)
    n = math.sqrt(sq)
    angle = math.atan2(n, abs(q[0])) * 2.0
    return (v / n) * angle


class Paper3Again:
    """`kind = "paper"` of a 3-D scenario, from its TOML text."""

    def __init__(self, scn_text: str):
        cfg = tomllib.loads(scn_text)
        k, p, a = cfg["controller"], cfg["plant"], cfg["actuators"]
        nominal = {**p, **k.get("model", {})}
        self.star = (k["k1"], k["k2"], k["lambda1"], k["lambda2"])
        self.eps, self.eps_m = k["epsilon"], k["epsilon_m"]
        self.kp, self.kd, self.kp_yaw, self.kd_yaw = k["kp"], k["kd"], k["kp_yaw"], k["kd_yaw"]
        self.kappa_sign = 1.0 if k.get("kappa_m_sign", "stabilizing") == "printed" else -1.0
        self.M, self.m, self.g = nominal["uav_mass"], nominal["effector_mass"], p["gravity"]
        self.r, self.h, self.c = nominal["r"], nominal["h"], nominal["c"]
        self.f_e, self.f_l, self.f_m = a["f_e"], a["f_l"], a["f_m"]

    def nested(self, eps: float, e: np.ndarray, e_dot: np.ndarray) -> np.ndarray:
        """kappa(e, e_dot) componentwise with the gains scheduled at eps (NestedSaturation::eval3)."""
        k1s, k2s, l1, l2s = self.star
        k1, k2, l2 = eps * k1s, eps * k2s, eps * l2s
        inner = np.clip(e * (k1 / l1), -1.0, 1.0) * l1
        return np.clip((e_dot + inner) * (k2 / l2), -1.0, 1.0) * l2

    @staticmethod
    def clamp(v: float, r) -> float:
        lo, hi = r
        return lo if v < lo else hi if v > hi else v

    def vectoring(self, w: np.ndarray, v_c: np.ndarray, yaw: float):
        """(roll_c, pitch_c) with Rz(yaw) Ry(pitch_c) Rx(roll_c) w = v_c (vectoring_angles)."""
        sy, cy = math.sin(yaw), math.cos(yaw)
        u = np.array([cy * v_c[0] + sy * v_c[1], -sy * v_c[0] + cy * v_c[1], v_c[2]])
        rho = math.hypot(w[1], w[2])
        if rho > 0.0:
            beta = math.atan2(w[2], w[1])
            a = math.acos(min(max(u[1] / rho, -1.0), 1.0))
            plus, minus = wrap_pi(-beta + a), wrap_pi(-beta - a)
            roll = minus if abs(minus) < abs(plus) else plus
        else:
            roll = 0.0
        z_w = math.sin(roll) * w[1] + math.cos(roll) * w[2]
        pitch = wrap_pi(math.atan2(u[0], u[2]) - math.atan2(w[0], z_w))
        return roll, pitch

    def update(self, t, x, ref):
        p, d = x[0:3], x[6:9]  # [x, y, z], [d_m, d_l, d_e]
        v, d_dot = x[9:12], x[15:18]
        omega, quat = x[18:21], x[21:25]
        # arm, eqs. (7)-(9) extended: [f_e, f_l, f_m]
        e = np.array([d[2] - ref["d_e"], d[1] - ref["d_l"], d[0] - ref["d_m"]])
        e_dot = np.array([d_dot[2] - ref["d_e_dot"], d_dot[1] - ref["d_l_dot"], d_dot[0] - ref["d_m_dot"]])
        gravity = rotation_third_row(quat) * (self.m * self.g)
        acc = np.array([ref["d_e_ddot"], ref["d_l_ddot"], ref["d_m_ddot"]])
        arm = gravity + acc * self.m + self.nested(self.eps_m, e, e_dot) * self.kappa_sign
        # position, eqs. (17)-(18) extended
        ep = np.array([p[0] - ref["x"], p[1] - ref["y"], p[2] - ref["z"]])
        ep_dot = np.array([v[0] - ref["x_dot"], v[1] - ref["y_dot"], v[2] - ref["z_dot"]])
        v_c = np.array([0.0, 0.0, self.M * self.g]) - self.nested(self.eps, ep, ep_dot)
        # thrust vectoring with the applied (clamped) arm forces, eq. (16) extended
        f_e, f_l, f_m = self.clamp(arm[0], self.f_e), self.clamp(arm[1], self.f_l), self.clamp(arm[2], self.f_m)
        vc2 = v_c[0] * v_c[0] + v_c[1] * v_c[1] + v_c[2] * v_c[2]
        s = math.sqrt(max(vc2 - f_e * f_e - f_l * f_l, 0.0))
        w = np.array([-f_e, -f_l, s])
        yaw_c = ref["yaw"]
        roll_c, pitch_c = self.vectoring(w, v_c, yaw_c)
        # attitude, eqs. (20)-(22) extended
        q_c = quat_from_euler(roll_c, pitch_c, yaw_c)
        conj = np.array([q_c[0], -q_c[1], -q_c[2], -q_c[3]])
        e_r = log_vee(quat_mul(conj, quat))
        tau_fb = -np.array(
            [
                self.kp * (e_r[0] + self.kd * omega[0]),
                self.kp * (e_r[1] + self.kd * omega[1]),
                self.kp_yaw * (e_r[2] + self.kd_yaw * omega[2]),
            ]
        )
        lever = np.array([self.r + d[2], d[1], d[0] - self.h])
        f = np.array([f_e, f_l, f_m])
        tau_ff = np.array(
            [
                lever[1] * f[2] - lever[2] * f[1],
                lever[2] * f[0] - lever[0] * f[2],
                lever[0] * f[1] - lever[1] * f[0],
            ]
        )
        tau = tau_ff + tau_fb
        u = [s + f_m, -tau[1] / self.c, tau[0] / self.c, tau[2], arm[2], arm[1], arm[0]]
        return {"u": u, "attitude_c": [roll_c, pitch_c, yaw_c], "v_c": v_c}
