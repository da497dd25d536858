"""Quickstart: run the docking scenario from Python and plot it with matplotlib.

    pip install ./crates/py matplotlib
    python examples/python/quickstart.py            # writes out/python/quickstart.png
"""

from pathlib import Path

import aeroarm

REPO = Path(__file__).resolve().parents[2]

scn = aeroarm.Scenario.load(REPO / "scenarios/docking.toml")
run = aeroarm.run(scn)  # the CLI's runner, rows in memory
c = run.columns  # trajectory.csv's columns as numpy arrays
print(run, f"max f_c = {c['f_c'].max():.3f} N, {run.summary['time_in_contact']:.2f} s in contact")

# the same files as `aeroarm run scenarios/docking.toml --out out/python/docking`
run.save(REPO / "out/python/docking")

# a variation: a stiffer wall and a weaker arm loop, dotted keys as in campaigns
stiff = aeroarm.run(scn.with_values({"contact.stiffness": 3e3, "controller.epsilon_m": 0.1}))

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    raise SystemExit("plotting needs matplotlib: pip install matplotlib")

fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
ax[0].plot(c["t"], c["x"], label="x")
ax[0].plot(c["t"], c["x_ref"], "--", label="x*")
ax[0].set_ylabel("x [m]")
ax[1].plot(c["t"], c["d_e"], label="d_e")
ax[1].plot(c["t"], c["d_e_ref"], "--", label="d_e*")
ax[1].set_ylabel("d_e [m]")
ax[2].plot(c["t"], c["f_c"], label="k = 1000 N/m, eps_m = 0.2")
ax[2].plot(stiff.columns["t"], stiff.columns["f_c"], label="k = 3000 N/m, eps_m = 0.1")
ax[2].set_ylabel("f_c [N]")
ax[2].set_xlabel("t [s]")
for a in ax:
    a.legend(loc="upper left")
    a.grid(alpha=0.3)
out = REPO / "out/python/quickstart.png"
out.parent.mkdir(parents=True, exist_ok=True)
fig.tight_layout()
fig.savefig(out, dpi=100)
print(f"-> {out}")
