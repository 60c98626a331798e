#!/usr/bin/env python3
"""The price of robustness (docs/robust.md §6): `omniplan plan` on every shipped map and on its
robust variant (maps/robust/), the same SST seeds, and the refined durations, the refinement's
solve times (the robust refinement's against the nominal one, the same routes and seeds, in one
run) and the open-loop corner check of the robust plans, as a Markdown table.

usage: benchmarks/robust_price.py build/planner/omniplan [--seeds 1-5] [--time-limit 30] [--maps a,b]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MAPS = ["open_field", "pillar", "slalom", "corridor", "cluttered", "hairpin", "warehouse",
        "gate_run", "orbit"]


def plan(omniplan, map_file, seed, time_limit, out):
    run = subprocess.run(
        [omniplan, "plan", map_file, "--seed", str(seed), "--time-limit", str(time_limit),
         "--json", "--quiet", "--out", out, "--report", ""],
        capture_output=True, text=True)
    summary = json.loads(run.stdout) if run.stdout.strip() else {}
    refinement = summary.get("refinement", {})
    robust = None
    if refinement.get("success") and os.path.exists(out):
        with open(out) as f:
            robust = json.load(f).get("verification", {}).get("refinement", {}).get(
                "robust_vertices")
    return {"exit": run.returncode, "success": bool(refinement.get("success")),
            "duration": refinement.get("duration"), "solve_time": refinement.get("solve_time"),
            "iterations": refinement.get("iterations"),
            "verified": summary.get("verification", {}).get("passed"), "robust": robust}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("omniplan")
    parser.add_argument("--seeds", default="1-5")
    parser.add_argument("--time-limit", type=float, default=30)
    parser.add_argument("--maps", default=",".join(MAPS))
    a = parser.parse_args()
    lo, hi = (int(s) for s in a.seeds.split("-"))
    print("| map | nominal [s] | robust [s] | price | nominal solve [s] | robust solve [s] | "
          "robust refined / verified / corner check passed | worst corner min N_i - eps [N] | "
          "worst corner max \\|U_i\\| [V] | worst corner min mu N_i - \\|F_i\\| [N] |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.maps.split(","):
            rows = []
            for seed in range(lo, hi + 1):
                n = plan(a.omniplan, os.path.join(ROOT, "maps", name + ".json"), seed,
                         a.time_limit, os.path.join(tmp, "n.json"))
                r = plan(a.omniplan, os.path.join(ROOT, "maps", "robust", name + ".json"), seed,
                         a.time_limit, os.path.join(tmp, "r.json"))
                rows.append((n, r))
                print(f"# {name} seed {seed}: nominal {n}, robust {r}", file=sys.stderr)
            both = [(n, r) for n, r in rows if n["success"] and r["success"]]
            med = lambda xs: statistics.median(xs) if xs else float("nan")
            nd = med([n["duration"] for n, _ in both])
            rd = med([r["duration"] for _, r in both])
            ns = med([n["solve_time"] for n, _ in both])
            rs = med([r["solve_time"] for _, r in both])
            refined = sum(r["success"] for _, r in rows)
            verified = sum(bool(r["success"] and r["verified"]) for _, r in rows)
            passed = sum(bool(r["robust"] and r["robust"]["passed"]) for _, r in rows)
            corners = [r["robust"] for _, r in rows if r["robust"]]
            worst_n = min((c["min_reaction_margin"] for c in corners), default=float("nan"))
            worst_u = max((c["max_voltage"] for c in corners), default=float("nan"))
            allowance = corners[0]["voltage_allowance"] if corners else float("nan")
            slips = [c["min_friction_margin"] for c in corners if "min_friction_margin" in c]
            worst_f = f"{min(slips):.4f}" if slips else "no mu"
            print(f"| {name} | {nd:.3f} | {rd:.3f} | {100 * (rd / nd - 1):+.1f} % | {ns:.2f} | "
                  f"{rs:.2f} | {refined}/{verified}/{passed} of {len(rows)} | {worst_n:.4f} | "
                  f"{worst_u:.2f} of {allowance:.1f} | {worst_f} |", flush=True)


if __name__ == "__main__":
    main()
