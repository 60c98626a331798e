"""For every shipped map, seed 1: `omniplan plan MAP --seed 1 --out A.json` and
`omniplan.plan(omniplan.load_map(MAP), seed=1).trajectory.save(B.json)` write the same trajectory
file, but for its wall-clock fields, after the same `--json` summary (a plan that is no answer
writes no file: the same status and message). Two CTest entries share the maps
(OMNIPLAN_EQUALITY_SHARD = 1 or 2) so that `ctest -j2` runs them side by side."""
import json
import os

import pytest

import omniplan
from conftest import MAPS, run_cli, without_clock

# The file's fields that differ between two runs of the same plan by the program itself.
CLOCK_FIELDS = [("planning_time",), ("verification", "refinement", "refine_time")]

# gate_run's search runs until the 30 s --time-limit stops it: not reproducible (the program says
# "time limit: not reproducible"). With an iteration cap and a limit far out of reach, both
# sides run the same deterministic searches (225,313 iterations of 300,000 to the chosen route).
CAPPED = {"max_iterations": 300_000, "time_limit": 1000.0}
# robust/warehouse's closed-loop rounds take 33 of its 47 s per side; the other robust maps
# compare those rounds, this one its waypoints, limits and robust rows without them.
OPTIONS = {"gate_run.json": CAPPED, "robust/gate_run.json": CAPPED,
           "robust/warehouse.json": {"closed_loop_rounds": 0}}

# The second CTest entry's maps: about half of the time (measured beside the first: 43 s, 22 s,
# 11 s, 10 s and 10 s of the ~160 s, the rest 1-8 s each).
SHARD_2 = {"robust/warehouse.json", "warehouse.json", "robust/hairpin.json",
           "robust/cluttered.json", "robust/corridor.json"}


def shipped_maps():
    return [p.relative_to(MAPS).as_posix()
            for folder in (MAPS, MAPS / "robust", MAPS / "grid", MAPS / "robotino")
            for p in sorted(folder.glob("*.json"))]


def shard_maps(shard):
    """The maps of one CTest entry (every map when shard is None)."""
    return [n for n in shipped_maps() if shard is None or (n in SHARD_2) == (shard == "2")]


def file_without_clock(trajectory_file):
    data = json.loads(trajectory_file.read_text())
    for path in CLOCK_FIELDS:
        parent = data
        for key in path[:-1]:
            parent = parent.get(key, {})
        parent.pop(path[-1], None)
    return data


def cli_flags(options):
    flags = []
    for key, value in options.items():
        flags += ["--" + key.replace("_", "-"), str(value)]
    return flags


def test_the_shards_cover_every_shipped_map():
    assert len(shipped_maps()) >= 25
    assert sorted(shard_maps("1") + shard_maps("2")) == sorted(shipped_maps())
    assert SHARD_2 <= set(shipped_maps()) and set(OPTIONS) <= set(shipped_maps())


EXIT_CODES = {"verified": 0, "no_solution": 3, "verification_failed": 4}


@pytest.mark.parametrize("name", shard_maps(os.environ.get("OMNIPLAN_EQUALITY_SHARD")))
def test_plan_writes_the_programs_file(name, tmp_path):
    path = MAPS / name
    options = OPTIONS.get(name, {})
    code, out, err = run_cli("plan", path, "--seed", "1", "--out", tmp_path / "A.json",
                             "--report", "", "--quiet", "--json", *cli_flags(options),
                             cwd=tmp_path)
    result = omniplan.plan(omniplan.load_map(path), seed=1, **options)
    # A search stopped by the wall clock is not reproducible: such a map needs an iteration cap.
    assert not result.summary["planner"]["stopped_by_time_limit"], name
    # The same outcome, and the same summary but for its clock and output fields.
    assert code == EXIT_CODES[result.status], (code, result.status, err)
    summary, own = json.loads(out), result.summary
    for d in (summary, own):
        del d["out"], d["report"]
    assert without_clock(own) == without_clock(summary)
    if not result.verified:  # nothing written: the program prints the result's message
        assert err.splitlines()[-1] == "omniplan plan: " + result.message
        assert not (tmp_path / "A.json").exists()
        return
    result.trajectory.save(tmp_path / "B.json")
    assert file_without_clock(tmp_path / "B.json") == file_without_clock(tmp_path / "A.json")
