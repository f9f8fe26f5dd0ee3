"""Run IACO-QDWA on the paper's State 1 scenario and plot the run with
matplotlib (not a dependency of the package: `pip install matplotlib`).

    python examples/python/navigate_plot.py [OUT.png]
"""

import sys

import numpy as np

import iaco_qdwa

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit("this example draws with matplotlib: pip install matplotlib")

scenario = iaco_qdwa.Scenario.embedded("dynamic-state1")
run = iaco_qdwa.navigate(scenario, global_planner="iaco", local_planner="qdwa", seed=0)
print(run)
print({k: v for k, v in run.metrics.items()})

grid = scenario.grid
res, (ox, oy) = grid.resolution, grid.origin
extent = (ox, ox + grid.width * res, oy, oy + grid.height * res)
fig, (ax, ax_v) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [3, 2]})
ax.imshow(grid.to_array(), cmap="Greys", extent=extent, origin="upper")
ax.plot(*run.global_path.T, "--", color="tab:blue", label="route")
tr = run.trace
avoid = tr["mode"] == "avoid"
ax.plot(tr["x"], tr["y"], color="tab:green", label="robot")
ax.plot(tr["x"][avoid], tr["y"][avoid], ".", color="tab:red", markersize=3, label="avoid mode")
for o in run.obstacles:
    ax.plot(*o["track"].T, color="tab:orange", alpha=0.6)
    ax.add_patch(plt.Circle(tuple(o["track"][-1]), o["radius"], color="tab:orange", alpha=0.4))
ax.set_title(f"{run.scenario}: {run.global_planner}+{run.local_planner}, {run.outcome}")
ax.set_aspect("equal")
ax.legend(loc="upper left", fontsize=8)
ax_v.plot(tr["t"], tr["v"], label="v (m/s)")
ax_v.plot(tr["t"], tr["omega"], label="omega (rad/s)")
ax_v.plot(tr["t"], np.unwrap(tr["heading"]), label="heading (rad)")
ax_v.set_xlabel("t (s)")
ax_v.legend(fontsize=8)
out = sys.argv[1] if len(sys.argv) > 1 else "navigate.png"
fig.tight_layout()
fig.savefig(out, dpi=120, bbox_inches="tight")
print("wrote", out)
