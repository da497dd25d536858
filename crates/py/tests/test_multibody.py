"""The multirotor family's rigid-body model against an independent implementation.

aeroarm's `Multibody` (aeroarm_core::multibody: ABA, CRBA, RNEA on the tree that
aeroarm_sim::urdf reads) against Pinocchio (the `pin` package), which reads the same URDF with its
own parser and a `JointModelFreeFlyer` root: the mass matrix, the inverse dynamics and the forward
dynamics over 200 random states, to 1e-9 relative, for the shipped hexacopter370 + 3-DOF arm and
for a randomly generated 6-joint tree (revolute, prismatic and continuous joints, a branch, fixed
links in between, skewed axes, rotated inertial frames). Both use Pinocchio's free-flyer
conventions (`Multibody`'s docstring): q = [p, quaternion xyzw, joints], v = [base twist in base
coordinates, joint rates]; Pinocchio orders its joints depth first and stores a continuous joint
as [cos, sin], so the rows are mapped by joint name.

MuJoCo (the `mujoco` package, the second simulator) reads the shipped URDFs with its own parser:
its forward dynamics (damping included) agree with ours over 200 random states. The open-loop
tumbling run against MuJoCo is the multirotor family's (it needs the rotors and the runner).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import aeroarm

pin = pytest.importorskip("pinocchio")

ROOT = Path(__file__).resolve().parents[3]
MODELS = ROOT / "models"
HEXA = MODELS / "hexacopter370_flying_arm_3.urdf"
QUAD = MODELS / "iris_flying_arm_2.urdf"
STATES = 200
TOL = 1e-9


def random_tree_urdf(rng: np.random.Generator) -> str:
    """A 6-joint tree: base -> j1 (revolute) -> j2 (prismatic) -> [fixed] -> j3 (continuous),
    and a branch base -> [fixed] -> j4 (prismatic) -> j5 (revolute), j1's link -> j6 (revolute).
    Random origins, axes, masses, centres of mass, inertias and inertial frames."""

    def vec(scale=1.0):
        return " ".join(f"{x:.17g}" for x in rng.uniform(-scale, scale, 3))

    def inertial(mass_scale=1.0):
        m = rng.uniform(0.05, 1.0) * mass_scale
        # principal moments that satisfy the triangle inequality (a physical body)
        a, b = rng.uniform(0.2, 1.0, 2)
        c = rng.uniform(abs(a - b) + 0.05, a + b)
        moments = np.array([a, b, c]) * m * 0.01
        return (
            f'<inertial><origin xyz="{vec(0.1)}" rpy="{vec(np.pi)}"/><mass value="{m:.17g}"/>'
            f'<inertia ixx="{moments[0]:.17g}" ixy="0" ixz="0" iyy="{moments[1]:.17g}" iyz="0" '
            f'izz="{moments[2]:.17g}"/></inertial>'
        )

    def axis():
        a = rng.normal(size=3)
        a /= np.linalg.norm(a)
        return " ".join(f"{x:.17g}" for x in a)

    links = ["base", "l1", "l2", "l2f", "l3", "bf", "l4", "l5", "l6"]
    lines = ['<robot name="random_tree">']
    for name in links:
        mass_scale = 3.0 if name == "base" else 1.0
        body = inertial(mass_scale) if name not in ("bf",) else ""
        lines.append(f'  <link name="{name}">{body}</link>')
    joints = [
        ("j1", "revolute", "base", "l1"),
        ("j2", "prismatic", "l1", "l2"),
        ("f1", "fixed", "l2", "l2f"),
        ("j3", "continuous", "l2f", "l3"),
        ("f2", "fixed", "base", "bf"),
        ("j4", "prismatic", "bf", "l4"),
        ("j5", "revolute", "l4", "l5"),
        ("j6", "revolute", "l1", "l6"),
    ]
    for name, ty, parent, child in joints:
        extra = ""
        if ty != "fixed":
            damping = rng.uniform(0.0, 0.2)
            extra = f'<axis xyz="{axis()}"/><dynamics damping="{damping:.17g}"/>'
            if ty != "continuous":
                extra += '<limit effort="5" lower="-2" upper="2" velocity="10"/>'
        lines.append(
            f'  <joint name="{name}" type="{ty}"><origin xyz="{vec(0.3)}" rpy="{vec(np.pi)}"/>'
            f'<parent link="{parent}"/><child link="{child}"/>{extra}</joint>'
        )
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


class Pair:
    """The same URDF in aeroarm and in Pinocchio, with the index maps between them."""

    def __init__(self, path: Path):
        self.ours = aeroarm.Multibody.from_urdf(str(path))
        self.model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        n = len(self.ours.joint_names)
        assert self.model.nv == 6 + n
        self.iv = list(range(6))  # our row -> Pinocchio's row
        self.joints = []  # (our index, pinocchio idx_q, nq)
        for k, name in enumerate(self.ours.joint_names):
            jid = self.model.getJointId(name)
            assert jid < self.model.njoints, name
            j = self.model.joints[jid]
            self.iv.append(j.idx_v)
            self.joints.append((k, j.idx_q, j.nq))

    def random_state(self, rng):
        n = len(self.joints)
        p = rng.uniform(-2, 2, 3)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)  # x y z w
        qj = rng.uniform(-2.5, 2.5, n)
        ours_q = np.concatenate([p, quat, qj])
        pin_q = np.zeros(self.model.nq)
        pin_q[:3] = p
        pin_q[3:7] = quat
        for k, iq, nq in self.joints:
            if nq == 1:
                pin_q[iq] = qj[k]
            else:  # continuous: [cos, sin]
                pin_q[iq : iq + 2] = [np.cos(qj[k]), np.sin(qj[k])]
        return ours_q, pin_q

    def to_pin(self, x):
        out = np.zeros(self.model.nv)
        out[self.iv] = x
        return out

    def from_pin(self, x):
        return np.asarray(x)[self.iv]


def rel(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / max(np.linalg.norm(b), 1e-300)


def compare(pair: Pair, seed: int):
    rng = np.random.default_rng(seed)
    worst = {"M": 0.0, "rnea": 0.0, "aba": 0.0, "fd_damped": 0.0}
    nv = pair.model.nv
    for _ in range(STATES):
        q, qp = pair.random_state(rng)
        v = rng.normal(size=nv) * 2.0
        a = rng.normal(size=nv) * 5.0
        tau = rng.normal(size=nv) * 3.0
        vp, ap, taup = pair.to_pin(v), pair.to_pin(a), pair.to_pin(tau)

        m_pin = pin.crba(pair.model, pair.data, qp)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        m_ours = pair.ours.mass_matrix(q)
        worst["M"] = max(worst["M"], rel(m_ours, m_pin[np.ix_(pair.iv, pair.iv)]))

        worst["rnea"] = max(
            worst["rnea"], rel(pair.ours.rnea(q, v, a), pair.from_pin(pin.rnea(pair.model, pair.data, qp, vp, ap)))
        )
        worst["aba"] = max(
            worst["aba"], rel(pair.ours.aba(q, v, tau), pair.from_pin(pin.aba(pair.model, pair.data, qp, vp, taup)))
        )
        # the plant's forward dynamics: efforts minus URDF damping * qd (Pinocchio's aba has no
        # damping: the damping torque goes into its tau, the damping values from its own parser)
        efforts = tau[6:]
        tau_d = np.zeros(nv)
        tau_d[6:] = efforts
        tau_d_pin = pair.to_pin(tau_d) - pair.model.damping * vp
        worst["fd_damped"] = max(
            worst["fd_damped"],
            rel(pair.ours.forward_dynamics(q, v, efforts), pair.from_pin(pin.aba(pair.model, pair.data, qp, vp, tau_d_pin))),
        )
    return worst


def test_hexacopter_matches_pinocchio():
    pair = Pair(HEXA)
    assert pair.ours.total_mass == pytest.approx(pin.computeTotalMass(pair.model), rel=1e-14)
    np.testing.assert_array_equal(pair.from_pin(pair.model.damping)[6:], pair.ours.damping)
    worst = compare(pair, seed=1)
    for k, e in worst.items():
        print(f"measure: multibody.pinocchio.hexacopter.{k} = {e:.1e}")
    for k, e in worst.items():
        assert e < TOL, (k, e)


def test_random_tree_matches_pinocchio(tmp_path):
    rng = np.random.default_rng(21)
    path = tmp_path / "random_tree.urdf"
    path.write_text(random_tree_urdf(rng))
    pair = Pair(path)
    assert len(pair.ours.joint_names) == 6
    # the tree is really branched and mixed: Pinocchio's depth-first order differs from the file's
    assert pair.iv != sorted(pair.iv)
    assert pair.ours.total_mass == pytest.approx(pin.computeTotalMass(pair.model), rel=1e-14)
    worst = compare(pair, seed=2)
    for k, e in worst.items():
        print(f"measure: multibody.pinocchio.random_tree.{k} = {e:.1e}")
    for k, e in worst.items():
        assert e < TOL, (k, e)


def test_energy_matches_pinocchio():
    pair = Pair(HEXA)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, qp = pair.random_state(rng)
        v = rng.normal(size=pair.model.nv)
        t, u = pair.ours.energy(q, v)
        assert t == pytest.approx(pin.computeKineticEnergy(pair.model, pair.data, qp, pair.to_pin(v)), rel=1e-12)
        assert u == pytest.approx(pin.computePotentialEnergy(pair.model, pair.data, qp), rel=1e-12, abs=1e-12)


def test_effector_position_matches_pinocchio():
    pair = Pair(HEXA)
    fid = pair.model.getFrameId("flying_arm_3__gripper")
    rng = np.random.default_rng(4)
    for _ in range(20):
        q, qp = pair.random_state(rng)
        pin.framesForwardKinematics(pair.model, pair.data, qp)
        want = pair.data.oMf[fid].translation
        got = pair.ours.point_position("flying_arm_3__gripper", q)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def mujoco_model(path: Path, mujoco):
    """MuJoCo's model of a URDF with a free joint on the root (MuJoCo welds a URDF's root to
    the world), static bodies kept apart (fusestatic off: the fixed links are bodies of their
    own, so the masses are MuJoCo's sums, not ours) and the URDF's joint friction removed (MuJoCo
    reads `friction` as a friction loss; the contract ignores it)."""
    text = path.read_text()
    at = text.index(">", text.index("<robot")) + 1
    text = text[:at] + '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>' + text[at:]
    spec = mujoco.MjSpec.from_string(text)
    spec.worldbody.first_body().add_freejoint()
    for j in spec.joints:
        j.frictionloss = 0.0
    return spec.compile()


@pytest.mark.parametrize("path", [HEXA, QUAD], ids=["hexacopter", "quadrotor"])
def test_forward_dynamics_match_mujoco(path):
    """MuJoCo reads the same URDF (its own parser and its own recursive algorithms, damping
    included): the accelerations of 200 random states with random joint efforts agree. MuJoCo's
    free joint has the inertial linear velocity (the contract's p_dot) and the body rates, and its
    qacc is [p_ddot, omega_dot, qdd] with p_ddot = R (v_b_dot + omega x v_b)."""
    mujoco = pytest.importorskip("mujoco")
    m = mujoco_model(path, mujoco)
    d = mujoco.MjData(m)
    ours = aeroarm.Multibody.from_urdf(str(path))
    n = len(ours.joint_names)
    assert m.nv == 6 + n
    assert [m.joint(k + 1).name for k in range(n)] == ours.joint_names
    assert float(m.body_mass.sum()) == pytest.approx(ours.total_mass, rel=1e-12)
    np.testing.assert_array_equal(m.dof_damping[6:], ours.damping)
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(STATES):
        p = rng.uniform(-2, 2, 3)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)  # w x y z
        qj = rng.uniform(-1.6, 1.6, n)
        vb, w, qd = rng.normal(size=3), rng.normal(size=3) * 2, rng.normal(size=n) * 2
        efforts = rng.uniform(-1, 1, n) * 0.3
        r = np.zeros(9)
        mujoco.mju_quat2Mat(r, quat)
        r = r.reshape(3, 3)
        d.qpos[:] = np.concatenate([p, quat, qj])
        d.qvel[:] = np.concatenate([r @ vb, w, qd])
        d.qfrc_applied[:] = np.concatenate([np.zeros(6), efforts])
        mujoco.mj_forward(m, d)
        a = ours.forward_dynamics(np.concatenate([p, quat[[1, 2, 3, 0]], qj]), np.concatenate([vb, w, qd]), efforts)
        mine = np.concatenate([r @ (a[:3] + np.cross(w, vb)), a[3:]])
        worst = max(worst, rel(mine, d.qacc))
    print(f"measure: multibody.mujoco.{path.stem}.forward_dynamics = {worst:.1e}")
    assert worst < TOL


def test_bad_urdf_is_a_value_error_naming_the_line(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="b">\n  <link name="base"/>\n</robot>\n')
    with pytest.raises(ValueError, match=r"bad.urdf:2: <link name=\"base\">: a moving link .* needs an <inertial>"):
        aeroarm.Multibody.from_urdf(str(bad))
