#!/usr/bin/env python3
"""The closed-loop evidence (docs/robust.md, section "Closed-loop evidence"): today's nominal
refined plans of every shipped map (maps/<map>.json) and the robust plans (maps/robust/<map>.json)
run through `omniplan verify` under the robust maps' uncertainty block: the nominal vehicle, every
vertex of the box and --samples seeded random vehicles, closed loop with the file's feedback.
Prints a Markdown table per kind of plan, then one summary line per map: how many seeds' robust
plans pass, the price (median robust against nominal duration over the seeds where both were
refined), the refinement time of the kept candidate (`verification.refinement.refine_time`,
wall: robust against nominal, the same routes and seeds, in one run), and how many vehicles the
nominal plans tip.

usage: benchmarks/closed_loop_evidence.py build/planner/omniplan [--seeds 1-5] [--samples 100]
       [--maps open_field,pillar,...] [--keep DIR] [--robust/--no-robust]

--keep DIR stores the plans there (DIR/<kind>_<map>_<seed>.json) and reuses the ones already
there, so that a run can be resumed; without it they go to a temporary folder.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MAPS = ["open_field", "pillar", "slalom", "corridor", "cluttered", "hairpin", "orbit",
        "gate_run", "warehouse"]


def plan(omniplan, map_file, seed, out, time_limit):
    """Plans unless `out` exists; returns (exit code or None when reused, seconds)."""
    if os.path.exists(out):
        return None, 0.0
    start = time.time()
    run = subprocess.run([omniplan, "plan", map_file, "--seed", str(seed), "--time-limit",
                          str(time_limit), "--quiet", "--report", "", "--out", out],
                         capture_output=True, text=True)
    if run.returncode != 0:
        print(f"# plan {map_file} seed {seed}: exit {run.returncode}: {run.stderr.strip()}",
              file=sys.stderr)
    return run.returncode, time.time() - start


def verify(omniplan, trajectory, map_file, uncertainty, samples, seed):
    start = time.time()
    run = subprocess.run([omniplan, "verify", trajectory, "--map", map_file,
                          "--uncertainty", json.dumps(uncertainty),
                          "--samples", str(samples), "--seed", str(seed), "--json", "--quiet"],
                         capture_output=True, text=True)
    if run.returncode not in (0, 4):
        raise RuntimeError(f"verify {trajectory}: exit {run.returncode}: {run.stderr.strip()}")
    report = json.loads(run.stdout)
    report["seconds"] = time.time() - start
    return report


def retightening(trajectory):
    """plan's re-refinements (docs/feedback.md §6): the count and the last one's margins, or '–'."""
    rounds = trajectory.get("verification", {}).get("closed_loop", {}).get("retightening", [])
    if not rounds:
        return "–"
    last = rounds[-1]
    return (f"{len(rounds)}: ε + {last['reaction_margin_raise']:.2f} N"
            + (f", μ − {last['friction_lowering']:.3f}" if last["friction_lowering"] else "")
            + (f", clearance + {1e3 * last['clearance_raise']:.1f} mm"
               if last.get("clearance_raise") else ""))


def row(name, seed, duration, report, nominal_duration=None, trajectory=None):
    lowest = min(report["all"], key=lambda r: r["min_reaction_margin"])  # the lowest N_i
    eps = report["reaction_margin"]
    vertices = [r for r in report["all"] if r["label"].startswith("vertex")]
    samples = [r for r in report["all"] if r["label"].startswith("sample")]
    tol = 0.01  # N: "below the margin" as verify counts it (reaction_tolerance)
    def count(runs, test):
        return sum(1 for r in runs if test(r))
    tips = lambda r: r["lost_contact"]
    below = lambda r: r["min_reaction_margin"] < -tol
    failed = lambda r: not r["passed"]
    return (f"| {name} | {seed} | {duration:.3f} | {'passed' if report['passed'] else 'FAILED'} | "
            f"{count(vertices, failed)} / {count(vertices, tips)} / {count(vertices, below)} "
            f"of {len(vertices)} | "
            f"{count(samples, failed)} / {count(samples, tips)} / {count(samples, below)} "
            f"of {len(samples)} | "
            f"{lowest['min_reaction_margin'] + eps:.3f} ({lowest['label']}) | "
            f"{report['nominal']['max_tracking_error'] * 1e3:.3f} | "
            f"{max(r['max_tracking_error'] for r in report['all']) * 1e3:.1f} | "
            f"{report['seconds']:.1f} |"
            + ("" if trajectory is None else
               f" {retightening(trajectory)} | "
               + (f"{100 * (duration / nominal_duration - 1):+.1f} % |" if nominal_duration
                  else "– |")))


HEADER = ("| map | seed | duration [s] | closed loop | vertices: failed / tip / below ε | "
          "samples: failed / tip / below ε | worst min N_i [N] (run) | nominal tracking [mm] | "
          "max tracking [mm] | verify [s] |\n|---|---:|---:|---|---:|---:|---:|---:|---:|---:|")
ROBUST_HEADER = (HEADER.split("\n")[0] + " re-tightening | price vs nominal |\n"
                 + HEADER.split("\n")[1] + "---|---:|")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("omniplan")
    parser.add_argument("--seeds", default="1-1")
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--sample-seed", type=int, default=1)
    parser.add_argument("--maps", default=",".join(MAPS))
    parser.add_argument("--time-limit", type=float, default=30)
    parser.add_argument("--keep", default="")
    parser.add_argument("--no-robust", action="store_true")
    a = parser.parse_args()
    lo, hi = (int(s) for s in a.seeds.split("-"))
    keep = a.keep or tempfile.mkdtemp(prefix="closed_loop_evidence_")
    os.makedirs(keep, exist_ok=True)
    kinds = ["nominal"] + ([] if a.no_robust else ["robust"])
    lines = {kind: [] for kind in kinds}
    durations = {}  # (map, seed) -> the nominal plan's duration
    summary = {}  # map -> kind -> list of per-seed figures
    for name in a.maps.split(","):
        with open(os.path.join(ROOT, "maps", "robust", name + ".json")) as f:
            uncertainty = json.load(f)["uncertainty"]
        for seed in range(lo, hi + 1):
            for kind in kinds:
                map_file = os.path.join(ROOT, "maps", *([] if kind == "nominal" else ["robust"]),
                                        name + ".json")
                out = os.path.join(keep, f"{kind}_{name}_{seed}.json")
                code, seconds = plan(a.omniplan, map_file, seed, out, a.time_limit)
                if not os.path.exists(out):
                    lines[kind].append(f"| {name} | {seed} | – | no plan (plan exit {code}, "
                                       f"{seconds:.0f} s) | | | | | | |"
                                       + (" | |" if kind == "robust" else ""))
                    print(lines[kind][-1], file=sys.stderr)
                    continue
                with open(out) as f:
                    trajectory = json.load(f)
                if trajectory["stage"] != "refined":
                    lines[kind].append(f"| {name} | {seed} | {trajectory['duration']:.3f} | "
                                       "not refined (no feedback) | | | | | | |")
                    continue
                report = verify(a.omniplan, out, map_file, uncertainty, a.samples, a.sample_seed)
                summary.setdefault(name, {}).setdefault(kind, []).append({
                    "seed": seed, "duration": trajectory["duration"], "passed": report["passed"],
                    "refine_time": trajectory["verification"]["refinement"].get("refine_time"),
                    "tips": sum(1 for r in report["all"] if r["lost_contact"]),
                    "runs": len(report["all"]),
                    "worst": min(r["min_reaction_margin"] for r in report["all"])})
                if kind == "nominal":
                    durations[(name, seed)] = trajectory["duration"]
                    lines[kind].append(row(name, seed, trajectory["duration"], report))
                else:
                    lines[kind].append(row(name, seed, trajectory["duration"], report,
                                           durations.get((name, seed)), trajectory))
                print(f"# {kind}: " + lines[kind][-1], file=sys.stderr)
    for kind in kinds:
        print(f"\n{kind} plans ({'maps/<map>.json' if kind == 'nominal' else 'maps/robust/<map>.json'}):\n")
        print(HEADER if kind == "nominal" else ROBUST_HEADER)
        print("\n".join(lines[kind]))
    print_summary(summary, hi - lo + 1)


def print_summary(summary, seeds):
    med = lambda xs: statistics.median(xs) if xs else float("nan")
    print(f"\nsummary per map ({seeds} seeds; medians over the seeds where both plans were "
          "refined):\n")
    print("| map | robust plans passing the closed loop | nominal [s] | robust [s] | price | "
          "nominal refine [s] | robust refine [s] | robust / nominal refine | nominal plans: "
          "runs that tip (median of seeds) | robust: worst min N_i − ε [N] |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, kinds in summary.items():
        nominal = {f["seed"]: f for f in kinds.get("nominal", [])}
        robust = {f["seed"]: f for f in kinds.get("robust", [])}
        both = [s for s in robust if s in nominal]
        nd = med([nominal[s]["duration"] for s in both])
        rd = med([robust[s]["duration"] for s in both])
        nt = med([nominal[s]["refine_time"] for s in both if nominal[s]["refine_time"]])
        rt = med([robust[s]["refine_time"] for s in both if robust[s]["refine_time"]])
        tips = med([f["tips"] for f in nominal.values()])
        runs = max((f["runs"] for f in nominal.values()), default=0)
        worst = min((f["worst"] for f in robust.values()), default=float("nan"))
        passing = sum(1 for f in robust.values() if f["passed"])
        print(f"| {name} | {passing} of {seeds} | {nd:.3f} | {rd:.3f} | "
              f"{100 * (rd / nd - 1):+.1f} % | {nt:.2f} | {rt:.2f} | {rt / nt:.1f} × | "
              f"{tips:g} of {runs} | {worst:+.3f} |")


if __name__ == "__main__":
    main()
