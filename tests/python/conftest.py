"""Shared fixtures of the Python module's tests (docs/python.md): the module, the omniplan
program (env OMNIPLAN_CLI) and the source tree's maps."""
import os
import pathlib
import subprocess

import pytest

import omniplan

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]
MAPS = SOURCE_DIR / "maps"
VEHICLE = MAPS / "vehicles" / "paper_symmetric.json"


def cli_path():
    path = os.environ.get("OMNIPLAN_CLI")
    if not path:
        pytest.fail("OMNIPLAN_CLI must name the omniplan program (CTest sets it)")
    return path


def run_cli(*args, cwd=None):
    """Runs the omniplan program; returns (exit code, stdout, stderr)."""
    done = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, check=False)
    return done.returncode, done.stdout, done.stderr


def cli_error(*args, cwd=None):
    """The one line the program prints for a bad input, without its 'omniplan: ' prefix."""
    code, _, err = run_cli(*args, cwd=cwd)
    assert code in (1, 2), (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("omniplan: "), err
    return lines[0][len("omniplan: "):]


# Wall-clock fields of a plan's summary: two runs of the same plan differ only there.
SUMMARY_CLOCK_FIELDS = {"planning_time", "first_solution_time", "search_time", "refine_time",
                        "solve_time", "time"}


def without_clock(value):
    """A summary without its wall-clock fields."""
    if isinstance(value, dict):
        return {k: without_clock(v) for k, v in value.items() if k not in SUMMARY_CLOCK_FIELDS}
    if isinstance(value, list):
        return [without_clock(v) for v in value]
    return value


@pytest.fixture(scope="session")
def vehicle():
    return omniplan.load_vehicle(VEHICLE)


@pytest.fixture(scope="session")
def slalom_plan():
    """One plan of the slalom map, shared by the tests that only read it."""
    return omniplan.plan(omniplan.load_map("slalom"), seed=1)
