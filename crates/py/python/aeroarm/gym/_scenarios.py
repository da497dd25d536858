"""The base scenarios of the Gymnasium tasks (aeroarm's scenario format, docs/scenario.md).

The planar two take the plant, actuators and the paper's law with the gains of
scenarios/docking.toml; the wall's position and stiffness (and the force set point) are drawn per
episode. The 3-D one (DOCK3D) is the same docking with the 3-D vehicle of scenarios/3d/docking_3d.toml,
its wall plane drawn per episode. A 0.5 ms RK4 step (two per control period) keeps the stiffest
wall drawn well resolved. DOCK_MULTIROTOR is the hexacopter370 with its 3-DOF arm, as
scenarios/multirotor/docking_wall.toml flies it.
"""

_COMMON = """
[plant]
model = "full"
gravity = 9.81
uav_mass = 1.8
uav_inertia = 0.019
link_mass = 0.01
link_inertia = 1e-4
effector_mass = 0.1
effector_inertia = 1e-4
r = 0.15
h = 0.0
c = 0.2
damping = [0.0, 0.0, 0.0, 0.0, 0.0]

[actuators]
thrust = [0.0, 30.0]
flap = [-3.0, 3.0]
f_m = [-7.0, 7.0]
f_e = [-7.0, 7.0]

[contact]
model = "kelvin-voigt"
wall_x = 1.1
stiffness = 1000.0
damping = 10.0

[controller]
kind = "paper"
rate = 1000.0
k1 = 1.0
k2 = 150.0
lambda1 = 5.0
lambda2 = 150.0
epsilon = 0.3
epsilon_m = 0.2
kp = 80.0
kd = 0.35

[sim]
integrator = "rk4"
step = 5e-4
output_rate = 50.0

[limits]
ground_y = 0.0
max_tilt = 1.0
"""

#: Dock-v0: fly from x = 0.4 m to x* = 0.75 m (3 s), then extend d_e from 0.05 m to 0.20 m
#: (3 s to 5 s) towards a wall somewhere in [1.0, 1.2] m; 8 s.
DOCK = (
    """name = "gym-dock"
duration = 8.0

[initial]
q = [0.4, 1.0, 0.0, 0.0, 0.05]
q_dot = [0.0, 0.0, 0.0, 0.0, 0.0]

[reference]
x = [[0.0, 0.4], [3.0, 0.75]]
y = 1.0
d_m = 0.0
d_e = [[3.0, 0.05], [5.0, 0.20]]
"""
    + _COMMON
)

#: ForcePush-v0: hover at x* = 0.75 m and extend d_e from 0.05 m to 0.20 m (0.5 s to 2.5 s) into
#: a wall in [1.08, 1.10] m; hold the drawn force set point; 5 s. The extension runs at Dock-v0's
#: speed (0.075 m/s): at twice that (0.5 s to 1.5 s, the task's first version) the effector hits
#: the wall at 0.15 m/s, the flap saturates from contact onset and the paper's law (a = 0) tips
#: past the 1 rad limit at 1.7-1.9 s in every episode; at 0.075 m/s it holds the wall to the end
#: (crates/py/tests/test_gym.py, test_force_push_zero_action_survives_and_reports_the_force_error).
FORCE_PUSH = (
    """name = "gym-force-push"
duration = 5.0

[initial]
q = [0.75, 1.0, 0.0, 0.0, 0.05]
q_dot = [0.0, 0.0, 0.0, 0.0, 0.0]

[reference]
x = 0.75
y = 1.0
d_m = 0.0
d_e = [[0.5, 0.05], [2.5, 0.20]]
"""
    + _COMMON
)

#: Dock3D-v0: the 3-D vehicle (scenario-contract-3d.md's example plant, actuators and gains)
#: flies from x = 0.4 m to x* = 0.75 m (3 s) at z = 1 m, heading yaw* = 0, then extends d_e from
#: 0.05 m to 0.20 m (3 s to 5 s) towards a wall plane whose position, normal yaw and stiffness
#: are drawn per episode (the `[contact]` below is replaced); 8 s. The same 0.5 ms RK4 step as
#: the planar tasks.
DOCK3D = """name = "gym-dock3d"
duration = 8.0

[plant]
model = "full-3d"
gravity = 9.81
uav_mass = 1.8
uav_inertia = [0.019, 0.019, 0.03]
link_mass = 0.01
link_inertia = [1e-4, 1e-4, 1e-4]
effector_mass = 0.1
effector_inertia = [1e-4, 1e-4, 1e-4]
r = 0.15
h = 0.0
c = 0.2
damping = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[actuators]
thrust = [0.0, 30.0]
flap = [-3.0, 3.0]
yaw_torque = [-0.5, 0.5]
f_m = [-7.0, 7.0]
f_l = [-7.0, 7.0]
f_e = [-7.0, 7.0]

[initial]
q = [0.4, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05]
q_dot = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[contact]
model = "kelvin-voigt"
wall_point = [1.1, 0.0, 0.0]
wall_normal = [-1.0, 0.0, 0.0]
stiffness = 1000.0
damping = 10.0

[controller]
kind = "paper"
rate = 1000.0
k1 = 1.0
k2 = 150.0
lambda1 = 5.0
lambda2 = 150.0
epsilon = 0.3
epsilon_m = 0.2
kp = 80.0
kd = 0.35
kp_yaw = 0.5
kd_yaw = 0.5

[reference]
x = [[0.0, 0.4], [3.0, 0.75]]
y = 0.0
z = 1.0
yaw = 0.0
d_m = 0.0
d_l = 0.0
d_e = [[3.0, 0.05], [5.0, 0.20]]

[sim]
integrator = "rk4"
step = 5e-4
output_rate = 50.0

[limits]
ground_z = 0.0
max_tilt = 1.0
"""

#: DockMultirotor-v0: the hexacopter370 with its 3-DOF arm (models/hexacopter370_flying_arm_3.urdf,
#: the rotor table of scenarios/multirotor/docking_wall.toml) hovers at z = 1 m with the arm
#: reaching forward (joint 1 at 1.2 rad: the gripper about 0.24 m ahead of the base), under the
#: geometric law with the arm's reaction fed forward at 500 Hz. Its reference holds the start: the
#: action's set-point offset (up to 0.25 m per axis) is what brings the gripper to a wall drawn per
#: episode (the `[contact]` below is replaced); 5 s. RK4 at 0.4 ms (5 steps per control period),
#: twice docking_wall.toml's 0.2 ms: at 0.5 ms docking_wall.toml leaves its 1 rad tilt limit at
#: t = 0.042 s (RK4 out of its stability region on the wrist's fast joint modes: the wrist's
#: damping over its inertia alone is 0.1 N m s / 3e-5 kg m^2, about 3300 1/s), at 0.4 ms it runs
#: as at 0.2 ms (max |p - p*| 22.4978537 mm against 22.4978406 mm).
#: ``{urdf}`` is the shipped URDF's path (``_native.shipped_urdf``).
DOCK_MULTIROTOR = """name = "gym-dock-multirotor"
duration = 5.0

[plant]
model = "multirotor"
urdf = "{urdf}"
gravity = 9.81
effector = "flying_arm_3__gripper"
""" + "".join(
    f"""
[[rotors]]
position = [{x}, {y}, 0.05]
spin = {spin}
drag = 0.016
thrust = [0.0, 10.0]
"""
    for x, y, spin in (
        ("0.16021469970004", "0.0925", 1),
        ("0.0", "0.185", -1),
        ("-0.16021469970004", "0.0925", 1),
        ("-0.16021469970004", "-0.0925", -1),
        ("0.0", "-0.185", 1),
        ("0.16021469970004", "-0.0925", -1),
    )
) + """
[initial]
position = [0.0, 0.0, 1.0]
joints = [1.2, 0.0, 0.0]

[controller]
kind = "geometric-ff"
rate = 500.0

[contact]
model = "kelvin-voigt"
wall_point = [0.35, 0.0, 0.0]
wall_normal = [-1.0, 0.0, 0.0]
stiffness = 500.0
damping = 5.0

[sim]
integrator = "rk4"
step = 0.0004
output_rate = 50.0

[limits]
ground_z = 0.0
max_tilt = 1.0
"""
