"""iaco_qdwa: mobile-robot navigation on occupancy grids from Python.

Global planning (ACO, IACO, the elitist ACO, PSO, A*, Theta*, the any-angle
optimum), local planning (DWA, QDWA), the IACO-QDWA hybrid of Algorithm 1 in a
deterministic simulator, and the paper's seeded experiments. The Rust library
does the work; this package is its binding (pyo3 + numpy). Reference:
docs/python.md in the repository.
"""

from ._iaco_qdwa import (
    Grid,
    PlanResult,
    Run,
    Scenario,
    __version__,
    experiment,
    navigate,
    plan,
)

__all__ = [
    "Grid",
    "PlanResult",
    "Run",
    "Scenario",
    "__version__",
    "experiment",
    "navigate",
    "plan",
]
