"""The base scenarios of the Gymnasium tasks (aeroarm's scenario format, docs/scenario.md).

Both take the plant, actuators and the paper's law with the gains of scenarios/docking.toml; the
wall's position and stiffness (and the force set point) are drawn per episode. A 0.5 ms RK4 step
(two per control period) keeps the stiffest wall drawn well resolved.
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

#: ForcePush-v0: hover at x* = 0.75 m and extend d_e from 0.05 m to 0.20 m (0.5 s to 1.5 s) into
#: a wall in [1.08, 1.10] m; hold the drawn force set point; 5 s.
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
d_e = [[0.5, 0.05], [1.5, 0.20]]
"""
    + _COMMON
)
