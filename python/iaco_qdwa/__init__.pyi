"""Type stubs of iaco_qdwa (docs/python.md)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Cell = Tuple[int, int]
_Path = Union[str, "os.PathLike[str]"]
_Value = Union[bool, int, float, str, Sequence[Union[bool, int, float, str]]]

class Grid:
    """An occupancy grid: free and blocked cells, metres per cell, the
    world position of its bottom-left corner."""

    @staticmethod
    def from_array(
        occupied: npt.ArrayLike,
        resolution: float = 1.0,
        origin: Optional[Tuple[float, float]] = None,
    ) -> Grid:
        """From a 2-D bool or integer array, ``occupied[row, column]``, row 0
        the top line (true or non-zero: blocked); any order or strides."""
    @staticmethod
    def load(path: _Path) -> Grid:
        """A MovingAI ``.map`` or a ROS map_server ``.yaml`` (with its image)."""
    def to_array(self) -> npt.NDArray[np.bool_]:
        """The blocked cells, shape ``(height, width)``, row 0 the top line."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def shape(self) -> Tuple[int, int]: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> Tuple[float, float]: ...
    def count_blocked(self) -> int: ...
    def to_rows(self) -> List[str]: ...

class PlanResult:
    """One planning query: the ``plan --json`` object and the curves."""

    @property
    def found(self) -> bool: ...
    @property
    def planner(self) -> str: ...
    @property
    def path(self) -> npt.NDArray[np.float64]:
        """``(n, 2)``: column and row (from the top) of each waypoint cell."""
    @property
    def world_path(self) -> npt.NDArray[np.float64]:
        """``(n, 2)``: the waypoints' cell centres, metres, y up."""
    @property
    def length(self) -> Optional[float]: ...
    @property
    def turns(self) -> Optional[int]: ...
    @property
    def time_ms(self) -> float: ...
    @property
    def iterations(self) -> Optional[int]: ...
    @property
    def converged_at(self) -> Optional[int]: ...
    @property
    def convergence(self) -> npt.NDArray[np.float64]:
        """The best length in each iteration (``inf`` where none reached the goal)."""
    @property
    def mean_per_iteration(self) -> npt.NDArray[np.float64]: ...
    @property
    def explored(self) -> npt.NDArray[np.int64]:
        """``(m, 2)``: the cells the search explored."""
    def to_json(self) -> str:
        """The object ``plan --json`` prints."""

class Scenario:
    """A scenario: map, robot, goal, unknown obstacles, parameter sections."""

    @staticmethod
    def load(path: _Path) -> Scenario: ...
    @staticmethod
    def from_toml(
        text: str, name: str = "scenario", base_dir: Optional[_Path] = None
    ) -> Scenario: ...
    @staticmethod
    def embedded(name: str) -> Scenario: ...
    @staticmethod
    def names() -> List[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def grid(self) -> Grid:
        """The robot's map (the blocked cells known before the run)."""
    @property
    def truth(self) -> Grid:
        """Every blocked cell, known or not."""
    @property
    def start(self) -> Tuple[float, float]: ...
    @property
    def goal(self) -> Tuple[float, float]: ...
    @property
    def start_cell(self) -> Optional[_Cell]: ...
    @property
    def goal_cell(self) -> Optional[_Cell]: ...
    @property
    def unknown_cells(self) -> npt.NDArray[np.int64]: ...

class Run:
    """One navigation episode (the ``navigate --json`` object)."""

    @property
    def outcome(self) -> str:
        """``success``, ``collision``, ``timeout`` or ``no_path``."""
    @property
    def scenario(self) -> str: ...
    @property
    def global_planner(self) -> str: ...
    @property
    def local_planner(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def time_to_goal_s(self) -> Optional[float]: ...
    @property
    def path_length_m(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def metrics(self) -> Dict[str, Any]: ...
    @property
    def trace(self) -> Dict[str, npt.NDArray[Any]]:
        """``t``, ``x``, ``y``, ``heading``, ``v``, ``omega`` (float64, one
        entry per step) and ``mode`` (str, ``track`` or ``avoid``)."""
    @property
    def obstacles(self) -> List[Dict[str, Any]]:
        """Each unknown circle: ``radius`` and ``track``, ``(n, 2)`` float64."""
    @property
    def global_path(self) -> npt.NDArray[np.float64]: ...
    @property
    def plan_path(self) -> npt.NDArray[np.float64]: ...
    @property
    def collision(self) -> Optional[Tuple[float, float]]: ...
    def to_json(self) -> str:
        """The object ``navigate --json`` prints."""

def plan(
    grid: Grid,
    start: _Cell,
    goal: _Cell,
    planner: str = "iaco",
    seed: int = 0,
    **params: _Value,
) -> PlanResult:
    """One query of ``plan``; ``params`` are keys of the ``[aco]`` section
    (aco, iaco, aco-elitist) or of ``[pso]`` (pso)."""

def navigate(
    scenario: Scenario,
    preset: str = "default",
    global_planner: Optional[str] = None,
    local_planner: Optional[str] = None,
    seed: int = 0,
    avoid: Optional[str] = None,
    replan: Optional[str] = None,
    train_episodes: int = 60,
    qtable: Optional[_Path] = None,
    **settings: Union[_Value, Mapping[str, _Value]],
) -> Run:
    """One episode of ``navigate``: ``preset`` is ``--preset`` (``"default"``
    or ``"paper"``), ``None`` leaves a choice to the preset; ``settings`` are ``--set`` overrides,
    ``**{"dwa.predict_time": 3}`` or ``dwa={"predict_time": 3}``."""

def experiment(
    name: str,
    runs: Optional[int] = None,
    seed: int = 2026,
    jobs: Optional[int] = None,
    **settings: Union[_Value, Mapping[str, _Value]],
) -> Dict[str, Any]:
    """One protocol of ``experiment``: its ``results.json`` as a dict."""
