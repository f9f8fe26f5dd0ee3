"""Plan on a grid made with numpy: IACO and A* between two corners of a
random map, their lengths, turns and convergence.

    pip install ./python
    python examples/python/plan_numpy.py
"""

import numpy as np

import iaco_qdwa

rng = np.random.default_rng(7)
occupied = rng.random((32, 32)) < 0.2  # occupied[row, column], row 0 the top line
occupied[0, 0] = occupied[-1, -1] = False
grid = iaco_qdwa.Grid.from_array(occupied)
start, goal = (0, 0), (31, 31)  # (column, row from the top)

for planner in ("astar", "iaco"):
    r = iaco_qdwa.plan(grid, start, goal, planner=planner, seed=1)
    if not r.found:
        print(f"{planner}: no path")
        continue
    line = f"{planner:6} length {r.length:.3f} cells, {r.turns} turns, {len(r.path)} waypoints, {r.time_ms:.2f} ms"
    if r.iterations:
        line += f", best length first reached in iteration {r.converged_at} of {r.iterations}"
    print(line)

# The ACO parameters are keywords of `plan` (the [aco] section of a scenario).
quick = iaco_qdwa.plan(grid, start, goal, planner="iaco", seed=1, ants=10, iterations=20)
print("iaco with 10 ants, 20 iterations:", quick)
print("best length per iteration:", np.round(quick.convergence, 2))
