"""The cost of calling `plan` from Python, against the Rust call it wraps.

On the paper's simple map (the embedded `static-simple`, start to goal), in
one process: the Rust side is `iaco_qdwa.api::plan` timed in Rust
(`_time_plan`, no Python in the loop), the Python side is
`iaco_qdwa.plan(...)` timed with `time.perf_counter` around each call (argument
conversion, the GIL released and taken back, the result object), and the same
with the path read as a numpy array. Rounds alternate the two sides so that a
busy machine slows both alike; the figures are medians over every call, and
the overhead is the difference of the medians.

    python python/bench/plan_overhead.py [--rounds 30] [--calls 50]
"""

import argparse
import json
import statistics
import time

import iaco_qdwa
from iaco_qdwa import _iaco_qdwa as native


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--calls", type=int, default=50, help="calls per round and side")
    ap.add_argument("--planners", default="astar,iaco")
    args = ap.parse_args()
    sc = iaco_qdwa.Scenario.embedded("static-simple")
    grid, start, goal = sc.grid, sc.start_cell, sc.goal_cell
    report = {"map": "static-simple", "start": start, "goal": goal, "planners": {}}
    for planner in args.planners.split(","):
        calls = args.calls if planner in ("astar", "theta-star") else max(1, args.calls // 10)
        rust, py, py_path = [], [], []
        for _ in range(args.rounds):
            rust += native._time_plan(grid, start, goal, planner=planner, seed=0, repeats=calls)
            for _ in range(calls):
                t0 = time.perf_counter()
                iaco_qdwa.plan(grid, start, goal, planner=planner, seed=0)
                py.append(time.perf_counter() - t0)
            for _ in range(calls):
                t0 = time.perf_counter()
                iaco_qdwa.plan(grid, start, goal, planner=planner, seed=0).path
                py_path.append(time.perf_counter() - t0)
        med = {k: statistics.median(v) * 1e6 for k, v in
               (("rust_us", rust), ("python_us", py), ("python_with_path_us", py_path))}
        med["overhead_us"] = med["python_us"] - med["rust_us"]
        med["overhead_with_path_us"] = med["python_with_path_us"] - med["rust_us"]
        med["calls_per_side"] = len(rust)
        report["planners"][planner] = {k: round(v, 2) for k, v in med.items()}
        print(
            f"{planner:10} Rust {med['rust_us']:10.1f} us   Python {med['python_us']:10.1f} us   "
            f"overhead {med['overhead_us']:6.1f} us   (with .path {med['overhead_with_path_us']:6.1f} us)"
            f"   medians of {len(rust)} calls"
        )
    print(json.dumps(report))


if __name__ == "__main__":
    main()
