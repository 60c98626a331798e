#!/usr/bin/env python3
"""Compares the per-run records of two omniplan bench logs of one map (docs/formats.md §8).

Usage: compare_bench_logs.py LOG_A LOG_B

Every (planner, seed) must appear once in each log, and its fields that a seed determines must be
equal: outcome, status, solved, the trajectory's duration, length, segments and margins, the
refined duration, Ipopt's status, the verification and the exit code. Wall-clock fields (time,
refinement time, memory, wall time) and the header (host, start, total time, shard) may differ.
Exits 0 when the logs agree, 1 with one line per difference otherwise.
"""
import math
import sys

DETERMINISTIC = [
    "solved", "approximate solution", "status", "outcome", "kinodynamic duration",
    "solution length", "solution segments", "min reaction margin kinodynamic",
    "refined duration", "ipopt status", "min reaction margin refined", "verification passed",
    "exit code",
]


class LogError(Exception):
    pass


def read_log(path):
    """(experiment name, map file, {(planner, seed): {property: text}}) of a one-experiment log."""
    with open(path, encoding="utf-8") as f:
        lines = [line.rstrip("\n") for line in f]
    pos = 0

    def take():
        nonlocal pos
        if pos >= len(lines):
            raise LogError(f"{path}: ends early")
        pos += 1
        return lines[pos - 1]

    def count(suffix):
        line = take()
        if not line.endswith(suffix):
            raise LogError(f"{path}:{pos}: expected '<n> {suffix}', got '{line}'")
        return int(line.split()[0])

    take()  # OMPL version
    name = take().split()[-1]
    map_file = None
    for _ in range(count("experiment properties")):
        key, _, value = take().partition(" = ")
        if key.startswith("map_file "):
            map_file = value
    while not take().startswith("Starting at"):
        pass
    for _ in range(2):  # setup and CPU blocks
        if take() != "<<<|":
            raise LogError(f"{path}:{pos}: expected '<<<|'")
        while take() != "|>>>":
            pass
    while not lines[pos].endswith("enum types"):
        take()
    for _ in range(count("enum types")):
        take()
    runs = {}
    for _ in range(count("planners")):
        planner = take()
        for _ in range(count("common properties")):
            take()
        properties = [take().rsplit(" ", 1)[0] for _ in range(count("properties for each run"))]
        if "seed" not in properties:
            raise LogError(f"{path}:{pos}: no seed property")
        for _ in range(count("runs")):
            values = [v.strip() for v in take().split(";")]
            if values and values[-1] == "":
                values.pop()
            if len(values) != len(properties):
                raise LogError(f"{path}:{pos}: {len(values)} values for {len(properties)} fields")
            record = dict(zip(properties, values))
            key = (planner, int(record["seed"]))
            if key in runs:
                raise LogError(f"{path}:{pos}: {planner} seed {key[1]} appears twice")
            runs[key] = record
        if take() != ".":
            raise LogError(f"{path}:{pos}: expected '.' after the runs of {planner}")
    return name, map_file, runs


def same(a, b):
    try:
        x, y = float(a), float(b)
    except ValueError:
        return a == b
    return (math.isnan(x) and math.isnan(y)) or x == y


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    path_a, path_b = sys.argv[1:]
    try:
        name_a, map_a, runs_a = read_log(path_a)
        name_b, map_b, runs_b = read_log(path_b)
    except (OSError, LogError, ValueError, IndexError) as e:
        print(f"compare_bench_logs: {e}", file=sys.stderr)
        return 1
    problems = []
    if (name_a, map_a) != (name_b, map_b):
        problems.append(f"experiment {name_a} ({map_a}) vs {name_b} ({map_b})")
    for key in sorted(runs_a.keys() - runs_b.keys()):
        problems.append(f"{key[0]} seed {key[1]} only in {path_a}")
    for key in sorted(runs_b.keys() - runs_a.keys()):
        problems.append(f"{key[0]} seed {key[1]} only in {path_b}")
    for key in sorted(runs_a.keys() & runs_b.keys()):
        a, b = runs_a[key], runs_b[key]
        for field in DETERMINISTIC:
            if field not in a or field not in b:
                problems.append(f"{key[0]} seed {key[1]}: no '{field}' field")
            elif not same(a[field], b[field]):
                problems.append(f"{name_a} {key[0]} seed {key[1]}: {field} {a[field]} ({path_a})"
                                f" != {b[field]} ({path_b})")
    if not runs_a:
        problems.append(f"{path_a} has no runs")
    for p in problems:
        print(f"compare_bench_logs: {p}", file=sys.stderr)
    if not problems:
        print(f"{name_a}: {len(runs_a)} runs, every deterministic field equal")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
