"""Fixtures of the iaco_qdwa tests: the command-line binary the bindings are
compared with, and a MovingAI copy of the paper's simple map."""

import json
import os
import pathlib
import subprocess

import pytest

import iaco_qdwa

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary() -> pathlib.Path:
    given = os.environ.get("IACO_QDWA_BIN")
    if given:
        return pathlib.Path(given)
    for profile in ("debug", "release"):
        path = ROOT / "target" / profile / "iaco-qdwa"
        if path.exists():
            return path
    return ROOT / "target" / "debug" / "iaco-qdwa"


class Cli:
    """Runs the iaco-qdwa binary (built by `cargo build` / `cargo test`)."""

    def __init__(self, path: pathlib.Path):
        if not path.exists():
            pytest.fail(
                f"{path} does not exist: build it with `cargo build --locked` "
                "or set IACO_QDWA_BIN to the iaco-qdwa binary"
            )
        self.path = path

    def run(self, *args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(self.path), *args], capture_output=True, text=True, cwd=ROOT
        )

    def json(self, *args: str):
        done = self.run(*args, "--json")
        assert done.returncode in (0, 1), done.stderr
        return [json.loads(line) for line in done.stdout.splitlines()]

    def error(self, *args: str) -> str:
        """The message of a bad-input run (exit status 2), without the prefix."""
        done = self.run(*args)
        assert done.returncode == 2, (done.returncode, done.stdout, done.stderr)
        line = done.stderr.strip().splitlines()[-1]
        prefix = "iaco-qdwa: error: "
        assert line.startswith(prefix), line
        return line[len(prefix) :]


@pytest.fixture(scope="session")
def cli() -> Cli:
    return Cli(_binary())


@pytest.fixture(scope="session")
def simple() -> iaco_qdwa.Scenario:
    return iaco_qdwa.Scenario.embedded("static-simple")


@pytest.fixture(scope="session")
def simple_map(tmp_path_factory, simple) -> pathlib.Path:
    """The simple map written as a MovingAI .map file."""
    grid = simple.grid
    rows = grid.to_rows()
    path = tmp_path_factory.mktemp("maps") / "simple.map"
    path.write_text(
        f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n"
        + "\n".join(rows)
        + "\n"
    )
    return path
