#!/usr/bin/env python3
"""The time cost of each task feature (docs/planning.md §9.6): `omniplan plan` on each task map
as shipped and with one feature taken out (or added: `warehouse` with acceleration caps,
`hairpin` with limits.max_yaw_rate 3), the same SST seeds, one route each, the median refined
duration, the counts of refined (and so verified) runs and the refined peak
yaw rate (from the trajectory's own verification record, or its knots when the map has no task
rows). Prints a Markdown table; per-run lines go to stderr.

usage: benchmarks/task_feature_cost.py build/planner/omniplan [--seeds 1-10] [--time-limit 30]
"""
import argparse
import copy
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def without(path):
    """A variant maker: the map with the key at `path` (a list of keys; "*" for every list item)
    removed."""
    def make(m):
        m = copy.deepcopy(m)
        def drop(node, keys):
            if isinstance(node, list) and keys[0] == "*":
                for item in node:
                    drop(item, keys[1:])
                return
            if len(keys) == 1:
                node.pop(keys[0], None)
            elif keys[0] in node:
                drop(node[keys[0]], keys[1:])
        drop(m, path)
        return m
    return make


def with_limits(**limits):
    """A variant maker: the map with these entries added to its limits."""
    def make(m):
        m = copy.deepcopy(m)
        m.setdefault("limits", {}).update(limits)
        return m
    return make


def shipped_map(m):
    return m


# (map, feature, with maker, without maker): the map with the feature against the map without
# it, both made from the shipped map (an added feature: with = the maker, without = as shipped).
FEATURES = [
    ("warehouse", "max_speed 1 m/s", shipped_map, without(["limits", "max_speed"])),
    ("warehouse", "stops at the stations", shipped_map, without(["waypoints", "*", "stop"])),
    ("warehouse", "headings at the stations", shipped_map, without(["waypoints", "*", "theta"])),
    ("warehouse", "max_acceleration 2 m/s², max_yaw_acceleration 10 rad/s² (added)",
     with_limits(max_acceleration=2.0, max_yaw_acceleration=10.0), shipped_map),
    ("gate_run", "max_yaw_rate 1.5 rad/s", shipped_map, without(["limits", "max_yaw_rate"])),
    ("orbit", "point_at heading", shipped_map, without(["heading"])),
    ("hairpin", "max_yaw_rate 3 rad/s (added)", with_limits(max_yaw_rate=3.0), shipped_map),
]


def peak_yaw_rate(trajectory):
    tasks = trajectory.get("verification", {}).get("tasks")
    if tasks and tasks.get("peak_yaw_rate") is not None:
        return tasks["peak_yaw_rate"]
    t, states = trajectory["t"], trajectory["states"]
    return max(abs(states[k + 1][2] - states[k][2]) / (t[k + 1] - t[k])
               for k in range(len(t) - 1) if t[k + 1] > t[k])


def plan(omniplan, map_json, seed, time_limit, tmp):
    map_file = os.path.join(tmp, "map.json")
    out = os.path.join(tmp, "out.json")
    with open(map_file, "w") as f:
        json.dump(map_json, f)
    if os.path.exists(out):
        os.remove(out)
    run = subprocess.run(
        [omniplan, "plan", map_file, "--seed", str(seed), "--time-limit", str(time_limit),
         "--routes", "1", "--json", "--quiet", "--out", out, "--report", ""],
        capture_output=True, text=True)
    try:
        summary = json.loads(run.stdout)
    except ValueError:
        summary = {}
    refinement = summary.get("refinement", {})
    result = {"exit": run.returncode, "solved": bool(summary.get("planner", {}).get("solved")),
              "refined": bool(refinement.get("success")), "duration": None, "peak_yaw_rate": None}
    if result["refined"] and os.path.exists(out):
        with open(out) as f:
            trajectory = json.load(f)
        result["duration"] = trajectory["duration"] if "duration" in trajectory else (
            trajectory["t"][-1] - trajectory["t"][0])
        result["verified"] = trajectory.get("verification", {}).get("passed")
        result["peak_yaw_rate"] = peak_yaw_rate(trajectory)
    return result


def median(xs):
    return statistics.median(xs) if xs else math.nan


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("omniplan")
    parser.add_argument("--seeds", default="1-10")
    parser.add_argument("--time-limit", type=float, default=30)
    parser.add_argument("--maps", default="warehouse,gate_run,orbit,hairpin")
    a = parser.parse_args()
    lo, hi = (int(s) for s in a.seeds.split("-"))
    wanted = a.maps.split(",")
    cases = [c for c in FEATURES if c[0] in wanted]
    print("| map | feature | with: refined [s] (median) | without [s] (median) | cost | "
          "refined & verified with / without | peak yaw rate with / without [rad/s] |")
    print("|---|---|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, feature, make_with, make_without in cases:
            with open(os.path.join(ROOT, "maps", name + ".json")) as f:
                shipped = json.load(f)
            if isinstance(shipped.get("vehicle"), str):  # the variants are written elsewhere
                shipped["vehicle"] = os.path.join(ROOT, "maps", shipped["vehicle"])
            with_map, without_map = make_with(shipped), make_without(shipped)
            runs = []
            for seed in range(lo, hi + 1):
                w = plan(a.omniplan, with_map, seed, a.time_limit, tmp)
                o = plan(a.omniplan, without_map, seed, a.time_limit, tmp)
                runs.append((w, o))
                print(f"# {name} / {feature} seed {seed}: with {w}, without {o}", file=sys.stderr)
            dw = [w["duration"] for w, _ in runs if w["refined"]]
            do = [o["duration"] for _, o in runs if o["refined"]]
            pw = [w["peak_yaw_rate"] for w, _ in runs if w["refined"]]
            po = [o["peak_yaw_rate"] for _, o in runs if o["refined"]]
            mw, mo = median(dw), median(do)
            print(f"| {name} | {feature} | {mw:.3f} | {mo:.3f} | {mw - mo:+.3f} s "
                  f"({100 * (mw / mo - 1):+.1f} %) | {len(dw)} / {len(do)} of {len(runs)} | "
                  f"{max(pw) if pw else math.nan:.3f} / {max(po) if po else math.nan:.3f} |")


if __name__ == "__main__":
    main()
