"""The Python bindings against the command line: the same documents, the
same messages; the arrays' shapes and dtypes; numpy layouts."""

import json
import re
import threading

import numpy as np
import pytest

import iaco_qdwa
from iaco_qdwa import Grid, Scenario, experiment, navigate, plan

TIMINGS = {"time_ms", "compute_ms"}


def without_timings(doc):
    """A JSON document with its wall-time fields (`*_ms`) removed, at any depth."""
    if isinstance(doc, dict):
        return {
            k: without_timings(v)
            for k, v in doc.items()
            if not k.endswith("_ms") and k != "notes"
        }
    if isinstance(doc, list):
        return [without_timings(v) for v in doc]
    return doc


def assert_same_refusal(python_message, cli_message):
    """The binding's message is the command line's; for a word-valued flag
    the command line's parser words it (``invalid value 'X' for '--flag'
    [possible values: ...]``), and the binding's message must then name the
    same bad value and every possible value."""
    parsed = re.match(r"invalid value '([^']*)' for '[^']*' \[possible values: ([^\]]*)\]", cli_message)
    if parsed is None:
        assert python_message == cli_message
        return
    value, possible = parsed.group(1), parsed.group(2).split(", ")
    assert value in python_message, (python_message, cli_message)
    for word in possible:
        assert word in python_message, (word, python_message, cli_message)


# --- plan ---------------------------------------------------------------


@pytest.mark.parametrize(
    "planner,seed",
    [("astar", 0), ("theta-star", 0), ("any-angle", 0), ("iaco", 0), ("iaco", 7), ("aco", 3), ("pso", 2)],
)

def test_plan_equals_plan_json(cli, simple, simple_map, planner, seed):
    start, goal = simple.start_cell, simple.goal_cell
    (expected,) = cli.json(
        "plan", "--map", str(simple_map), "--planner", planner,
        "--start", f"{start[0]},{start[1]}", "--goal", f"{goal[0]},{goal[1]}",
        "--seed", str(seed),
    )
    for grid in (Grid.load(simple_map), simple.grid, Grid.from_array(simple.grid.to_array())):
        result = plan(grid, start, goal, planner=planner, seed=seed)
        got = json.loads(result.to_json())
        assert list(got) == list(expected), "the same keys in the same order"
        assert without_timings(got) == without_timings(expected)
        assert result.path.tolist() == [[float(x), float(y)] for x, y in expected["path"]]
        assert result.length == expected["length"]
        assert result.turns == expected["turns"]


def test_plan_arrays_have_their_shapes_and_dtypes(simple):
    r = plan(simple.grid, simple.start_cell, simple.goal_cell, planner="iaco", seed=1)
    assert r.found
    assert r.path.dtype == np.float64 and r.path.ndim == 2 and r.path.shape[1] == 2
    assert r.world_path.shape == r.path.shape and r.world_path.dtype == np.float64
    # A cell's centre in metres: x = column + 0.5, y = height - row - 0.5 (1 m cells).
    h = simple.grid.height
    assert np.array_equal(r.world_path[:, 0], r.path[:, 0] + 0.5)
    assert np.array_equal(r.world_path[:, 1], h - r.path[:, 1] - 0.5)
    assert r.convergence.dtype == np.float64 and r.convergence.shape == (r.iterations,)
    assert r.mean_per_iteration.shape == (r.iterations,)
    assert r.explored.dtype == np.int64 and r.explored.shape[1] == 2
    assert r.time_ms > 0
    # The final path is the best ant's, shortened: never longer than the best of any iteration.
    assert r.length <= min(r.convergence) + 1e-9
    exact = plan(simple.grid, simple.start_cell, simple.goal_cell, planner="astar")
    assert exact.convergence.shape == (0,) and exact.iterations is None


def test_plan_params_set_the_aco_section(simple):
    few = plan(simple.grid, simple.start_cell, simple.goal_cell, planner="iaco", seed=1, iterations=5, ants=4)
    assert few.iterations == 5
    with pytest.raises(ValueError, match=r"aco\.antz: unknown field `antz`"):
        plan(simple.grid, simple.start_cell, simple.goal_cell, planner="iaco", antz=4)
    with pytest.raises(ValueError, match=r"aco\.ants: 0 is out of range"):
        plan(simple.grid, simple.start_cell, simple.goal_cell, planner="iaco", ants=0)
    with pytest.raises(ValueError, match="`astar` has no parameters"):
        plan(simple.grid, simple.start_cell, simple.goal_cell, planner="astar", ants=4)


def test_no_path_is_a_result():
    walled = np.zeros((5, 5), dtype=bool)
    walled[:, 2] = True
    r = plan(Grid.from_array(walled), (0, 0), (4, 4), planner="astar")
    assert not r.found and r.length is None and r.turns is None
    assert r.path.shape == (0, 2)


# --- grids and numpy layouts ---------------------------------------------


def test_grid_round_trips_its_array(simple):
    a = simple.grid.to_array()
    assert a.dtype == np.bool_ and a.shape == (simple.grid.height, simple.grid.width)
    assert a.shape == simple.grid.shape
    assert np.array_equal(Grid.from_array(a).to_array(), a)
    assert np.array_equal(Grid.from_array(a.astype(np.uint8) * 255).to_array(), a)
    assert Grid.from_array(a).count_blocked() == int(a.sum())
    g = Grid.from_array(a, resolution=0.5, origin=(2.0, -1.0))
    assert g.resolution == 0.5 and g.origin == (2.0, -1.0)


def test_fortran_ordered_and_strided_arrays_are_read_by_index(simple):
    a = simple.grid.to_array()
    start, goal = simple.start_cell, simple.goal_cell
    expected = plan(Grid.from_array(a), start, goal, planner="astar").path
    fortran = np.asfortranarray(a)
    assert not fortran.flags.c_contiguous
    # A strided view: every other column of a wider array.
    wide = np.zeros((a.shape[0], 2 * a.shape[1]), dtype=bool)
    wide[:, ::2] = a
    view = wide[:, ::2]
    assert not view.flags.c_contiguous and not view.flags.f_contiguous
    flipped = a[::-1][::-1]  # negative strides twice: the same cells
    transposed = np.ascontiguousarray(a.T).T
    for layout in (fortran, view, flipped, transposed, a.astype(np.uint8)[:, :]):
        g = Grid.from_array(layout)
        assert np.array_equal(g.to_array(), a)
        assert np.array_equal(plan(g, start, goal, planner="astar").path, expected)
    # A list of lists is an array too, of bools or of ints (int64); any integer type.
    assert np.array_equal(Grid.from_array(a.tolist()).to_array(), a)
    assert np.array_equal(Grid.from_array(a.astype(int).tolist()).to_array(), a)
    assert np.array_equal(Grid.from_array(np.asfortranarray(a.astype(np.int32))[::-1][::-1]).to_array(), a)


def test_bad_arrays_are_value_errors():
    with pytest.raises(ValueError, match="expected a 2-D array of bool or integers"):
        Grid.from_array(np.zeros((3, 3, 3), dtype=bool))
    with pytest.raises(ValueError, match="expected a 2-D array of bool or integers"):
        Grid.from_array(np.zeros((3, 3), dtype=np.float64))
    # Too many cells: refused before anything the size of the map is allocated.
    with pytest.raises(ValueError, match="more than the limit"):
        Grid.from_array(np.broadcast_to(np.False_, (1 << 15, 1 << 14)))  # zero strides, no memory
    with pytest.raises(ValueError, match="map size 0 x 3 is empty"):
        Grid.from_array(np.zeros((3, 0), dtype=bool))
    with pytest.raises(ValueError, match=r"resolution: -1 is out of range, expected \(0, inf\)"):
        Grid.from_array(np.zeros((3, 3), dtype=bool), resolution=-1.0)
    with pytest.raises(ValueError, match="origin"):
        Grid.from_array(np.zeros((3, 3), dtype=bool), origin=(float("nan"), 0.0))


# --- the command line's messages ----------------------------------------


def test_plan_errors_carry_the_command_lines_messages(cli, simple, simple_map):
    grid = Grid.load(simple_map)
    start, goal = simple.start_cell, simple.goal_cell
    blocked = tuple(int(v) for v in np.argwhere(grid.to_array())[0][::-1])
    cases = [
        (dict(planner="nope"), ["--planner", "nope", "--start", "0,0", "--goal", "1,1"], (0, 0), (1, 1)),
        (dict(planner="astar"), ["--planner", "astar", "--start", f"{blocked[0]},{blocked[1]}",
                                  "--goal", f"{goal[0]},{goal[1]}"], blocked, goal),
        (dict(planner="astar"), ["--planner", "astar", "--start", "-1,3",
                                  "--goal", f"{goal[0]},{goal[1]}"], (-1, 3), goal),
        (dict(planner="astar"), ["--planner", "astar", "--start", f"{start[0]},{start[1]}",
                                  "--goal", "30,20"], start, (30, 20)),
    ]
    for kwargs, flags, s, g in cases:
        message = cli.error("plan", "--map", str(simple_map), *flags)
        with pytest.raises(ValueError) as e:
            plan(grid, s, g, **kwargs)
        assert_same_refusal(str(e.value), message)


def test_missing_files_are_file_not_found_with_the_cli_message(cli, tmp_path):
    missing = tmp_path / "nope.map"
    message = cli.error("plan", "--map", str(missing), "--planner", "astar", "--start", "0,0", "--goal", "1,1")
    with pytest.raises(FileNotFoundError) as e:
        Grid.load(missing)
    assert str(e.value) == message
    missing = tmp_path / "nope.toml"
    message = cli.error("navigate", str(missing))
    with pytest.raises(FileNotFoundError) as e:
        Scenario.load(missing)
    assert str(e.value) == message


def test_bad_scenario_files_raise_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[map]\nrows = ["...", "..."]\n[robot]\nstart = [0.5, 0.5]\nradius = -1\n'
        "[goal]\nposition = [2.5, 1.5]\n"
    )
    message = cli.error("navigate", str(bad))
    with pytest.raises(ValueError) as e:
        Scenario.load(bad)
    assert str(e.value) == message
    with pytest.raises(ValueError) as e:
        Scenario.from_toml(bad.read_text())
    assert str(e.value) == message.replace(str(bad), "<string>")
    with pytest.raises(ValueError, match="no such embedded scenario"):
        Scenario.embedded("nope")


def test_navigate_errors_carry_the_command_lines_messages(cli, simple):
    cases = [
        (dict(preset="best"), ["--preset", "best"]),
        (dict(avoid="sideways"), ["--avoid", "sideways"]),
        (dict(replan="sometimes"), ["--replan", "sometimes"]),
        (dict(local_planner="teb"), ["--local", "teb"]),
        (dict(global_planner="rrt"), ["--global", "rrt"]),
        (dict(train_episodes=10**9), ["--train-episodes", str(10**9)]),
        ({"dwa.predict_tim": 3}, ["--set", "dwa.predict_tim=3"]),
        (dict(dwa={"predict_time": -3}), ["--set", "dwa.predict_time=-3"]),
        ({"nope.key": 1}, ["--set", "nope.key=1"]),
    ]
    for kwargs, flags in cases:
        message = cli.error("navigate", "static-simple", *flags)
        with pytest.raises(ValueError) as e:
            navigate(simple, **kwargs)
        assert_same_refusal(str(e.value), message)


def test_experiment_errors_carry_the_command_lines_messages(cli, tmp_path):
    out = str(tmp_path / "out")
    for kwargs, flags in [
        (dict(name="nope"), ["nope"]),
        (dict(name="static", runs=0), ["static", "--runs", "0"]),
        (dict(name="static", jobs=0), ["static", "--jobs", "0"]),
        (dict(name="static", aco={"ants": 0}), ["static", "--set", "aco.ants=0"]),
    ]:
        # `benchmark` and `merge` are subcommands of the command line only.
        message = cli.error("experiment", *flags, "--out", out).replace(", benchmark, merge", "")
        with pytest.raises(ValueError) as e:
            experiment(**kwargs)
        assert str(e.value) == message


def test_wrong_argument_values_are_value_errors(simple):
    for start in [(1.5, 2), (1,), "1,2", (True, 2), None]:
        with pytest.raises(ValueError, match="start: expected"):
            plan(simple.grid, start, simple.goal_cell, planner="astar")
    with pytest.raises(ValueError, match="cannot be a parameter"):
        navigate(simple, **{"dwa.predict_time": object()})
    # Arguments of the wrong type or sign are bad input too, not TypeError/OverflowError.
    for call, message in [
        (lambda: plan("grid", (0, 0), (1, 1)), "grid: expected an iaco_qdwa.Grid"),
        (lambda: plan(simple.grid, (0, 0), (1, 1), seed=-1), "seed: expected an integer"),
        (lambda: plan(simple.grid, (0, 0), (1, 1), planner=3), "planner: expected"),
        (lambda: navigate(3), "scenario: expected an iaco_qdwa.Scenario"),
        (lambda: navigate(simple, train_episodes=-1), "train_episodes: expected"),
        (lambda: experiment("static", runs="x"), "runs: expected"),
        (lambda: Grid.from_array([[0]], resolution="a"), "resolution: expected a number"),
        (lambda: Scenario.load(None), "path: expected a path"),
    ]:
        with pytest.raises(ValueError, match=message):
            call()


# --- navigate and experiment --------------------------------------------


@pytest.mark.parametrize(
    "scenario,flags,kwargs",
    [
        ("local-20x20", ["--preset", "paper", "--global", "straight", "--local", "dwa", "--seed", "3"],
         dict(preset="paper", global_planner="straight", local_planner="dwa", seed=3)),
        ("dynamic-state1", ["--preset", "paper", "--global", "iaco", "--local", "dwa", "--seed", "1"],
         dict(preset="paper", global_planner="iaco", local_planner="dwa", seed=1)),
        ("dynamic-state2", ["--preset", "paper", "--global", "astar", "--local", "qdwa",
                            "--train-episodes", "3", "--set", "dwa.predict_time=2.5", "--avoid", "yield"],
         dict(preset="paper", global_planner="astar", local_planner="qdwa", train_episodes=3,
              avoid="yield", dwa={"predict_time": 2.5})),
        ("dynamic-unknown-static", ["--preset", "paper", "--global", "theta-star", "--local", "dwa",
                                    "--replan", "blocked", "--seed", "2"],
         dict(preset="paper", global_planner="theta-star", local_planner="dwa", replan="blocked", seed=2)),
        # Each preset with every other choice left to it (IACO, QDWA, its policies).
        ("dynamic-state2", ["--preset", "paper", "--train-episodes", "2", "--seed", "4"],
         dict(preset="paper", train_episodes=2, seed=4)),
        ("dynamic-state2", ["--train-episodes", "2", "--seed", "4"],
         dict(train_episodes=2, seed=4)),
        ("dynamic-unknown-static", ["--preset", "default", "--train-episodes", "2", "--set", "sim.time_limit=40"],
         dict(preset="default", train_episodes=2, sim={"time_limit": 40})),
    ],
)
def test_navigate_equals_navigate_json(cli, scenario, flags, kwargs):
    (expected,) = cli.json("navigate", scenario, *flags)
    run = navigate(Scenario.embedded(scenario), **kwargs)
    got = json.loads(run.to_json())
    assert list(got) == list(expected)
    assert without_timings(got) == without_timings(expected)
    assert run.outcome == expected["outcome"]
    tr = run.trace
    assert set(tr) == {"t", "x", "y", "heading", "v", "omega", "mode"}
    n = len(expected["trace"]["t"])
    for key in ("t", "x", "y", "heading", "v", "omega"):
        assert tr[key].dtype == np.float64 and tr[key].shape == (n,)
    assert tr["heading"].tolist() == expected["trace"]["theta"]
    assert tr["mode"].dtype.kind == "U" and tr["mode"].tolist() == expected["trace"]["mode"]
    assert len(run.obstacles) == len(expected["obstacles"])
    for mine, theirs in zip(run.obstacles, expected["obstacles"]):
        assert mine["radius"] == theirs["radius"]
        assert mine["track"].shape == (len(theirs["x"]), 2)
        assert mine["track"][:, 0].tolist() == theirs["x"]
    assert run.global_path.shape == (len(expected["global_path"]), 2)
    assert run.metrics["steps"] == expected["steps"] == run.steps


def test_navigate_with_a_file_scenario_equals_the_cli(cli):
    path = "scenarios/local-20x20.toml"
    (expected,) = cli.json(
        "navigate", path, "--preset", "paper", "--global", "astar", "--local", "dwa",
        "--set", "sim.time_limit=20"
    )
    from conftest import ROOT

    run = navigate(
        Scenario.load(ROOT / path), preset="paper", global_planner="astar", local_planner="dwa",
        **{"sim.time_limit": 20},
    )
    assert without_timings(json.loads(run.to_json())) == without_timings(expected)


def test_experiment_equals_results_json(cli, tmp_path):
    out = tmp_path / "static"
    done = cli.run("experiment", "static", "--runs", "2", "--jobs", "1", "--out", str(out))
    assert done.returncode == 0, done.stderr
    expected = json.loads((out / "results.json").read_text())
    got = experiment("static", runs=2, jobs=2)
    assert without_timings(got) == without_timings(expected)
    assert got["experiment"] == "static" and got["seed"] == 2026


def test_long_calls_let_other_threads_run(simple):
    """Two navigations on two threads give the results one thread gives."""
    sc = Scenario.embedded("dynamic-state1")
    alone = [navigate(sc, preset="paper", local_planner="dwa", seed=s).to_json() for s in (1, 2)]
    results = {}

    def work(s):
        results[s] = navigate(sc, preset="paper", local_planner="dwa", seed=s).to_json()

    threads = [threading.Thread(target=work, args=(s,)) for s in (1, 2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [without_timings(json.loads(results[s])) for s in (1, 2)] == [
        without_timings(json.loads(a)) for a in alone
    ]


def test_module_surface():
    assert iaco_qdwa.__version__
    assert "static-simple" in Scenario.names()
    sc = Scenario.embedded("dynamic-unknown-static")
    assert sc.unknown_cells.dtype == np.int64 and sc.unknown_cells.shape[1] == 2
    assert sc.truth.count_blocked() == sc.grid.count_blocked() + len(sc.unknown_cells)
    assert "Grid(width=30" in repr(Scenario.embedded("static-simple").grid)


@pytest.mark.parametrize("map_file", ["tests/data/ros/tiny.yaml", "tests/data/arena.map"])
def test_map_files_load_as_the_cli_reads_them(cli, map_file):
    """A ROS map_server and a MovingAI file: the grid `plan` reads, shown by
    an A* query between the first and the last free cell."""
    from conftest import ROOT

    grid = Grid.load(ROOT / map_file)
    free = np.argwhere(~grid.to_array())  # (row, column)
    start = (int(free[0][1]), int(free[0][0]))
    goal = (int(free[-1][1]), int(free[-1][0]))
    (expected,) = cli.json(
        "plan", "--map", map_file, "--planner", "astar",
        "--start", f"{start[0]},{start[1]}", "--goal", f"{goal[0]},{goal[1]}",
    )
    got = json.loads(plan(grid, start, goal, planner="astar").to_json())
    assert without_timings(got) == without_timings(expected)
    if map_file.endswith(".yaml"):
        assert grid.resolution != 1.0 or grid.origin != (0.0, 0.0)
