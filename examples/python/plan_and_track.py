#!/usr/bin/env python3
"""Plans the robust slalom map, samples the plan at 100 Hz and tracks it with its LQR feedback at
100 Hz on a simulated vehicle 10 % heavier than the planned one (docs/python.md §5); plots x-y
(reference and tracked), the wheel reactions N_i and the voltages U_i into a PNG.

    PYTHONPATH=build/python python3 examples/python/plan_and_track.py [OUT.png] [MAP]

Prints the largest tracking error and the smallest N_i of the tracked run. The robust map's
uncertainty block (mass ±10 %, docs/robust.md) keeps a voltage reserve for the feedback and a
margin above N_i = eps; a nominal plan (MAP = slalom) uses every volt and sits on eps, and the
heavier vehicle tips on it (docs/feedback.md §3).
"""
import os
import sys

import matplotlib

if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import omniplan  # noqa: E402

RATE = 100.0  # Hz, of the samples and of the controller


def track(trajectory, vehicle):
    """Runs the controller at RATE against `vehicle`, the voltages held between its calls."""
    # period: the command is held for 1/RATE s, so U_ff is the file's mean over that time.
    controller = omniplan.TrackingController(trajectory, period=1 / RATE)
    sampler = omniplan.TrajectorySampler(trajectory)
    reference = sampler.sample_at_rate(RATE)
    state = trajectory.states[0].copy()
    states, voltages, reactions = [], [], []
    for k, t in enumerate(reference["t"]):
        command = controller.command(t, state)
        u = command["voltages"]
        states.append(state)
        voltages.append(u)
        reactions.append(omniplan.reactions(vehicle, state[3:], u))
        if k + 1 < len(reference["t"]):
            state = omniplan.simulate(vehicle, state, u, reference["t"][k + 1] - t)
    return reference, np.array(states), np.array(voltages), np.array(reactions)


def plot(path, trajectory, reference, states, voltages, reactions):
    fig, (ax_xy, ax_n, ax_u) = plt.subplots(3, 1, figsize=(8, 11))
    ax_xy.plot(reference["states"][:, 0], reference["states"][:, 1], label="reference")
    ax_xy.plot(states[:, 0], states[:, 1], "--", label="tracked, mass +10 %")
    ax_xy.set(xlabel="x [m]", ylabel="y [m]", title=f"{trajectory.map}: x-y")
    ax_xy.axis("equal")
    ax_xy.legend()
    t = reference["t"]
    for i in range(3):
        color = f"C{i}"
        ax_n.plot(t, reactions[:, i], color=color, label=f"N{i + 1} tracked")
        ax_n.plot(t, reference["reactions"][:, i], ":", color=color, label=f"N{i + 1} planned")
        ax_u.plot(t, voltages[:, i], color=color, label=f"U{i + 1}")
    ax_n.axhline(trajectory.reaction_margin, color="k", lw=0.8, label="eps")
    ax_n.set(xlabel="t [s]", ylabel="N [N]", title="normal wheel reactions")
    ax_n.legend(ncol=3, fontsize="small")
    for limit in (-trajectory.voltage_limit, trajectory.voltage_limit):
        ax_u.axhline(limit, color="k", lw=0.8)
    ax_u.set(xlabel="t [s]", ylabel="U [V]", title="voltages (feedforward + feedback)")
    ax_u.legend(ncol=3, fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "plan_and_track.png"
    map_name = (sys.argv[2] if len(sys.argv) > 2 else
                os.path.join(omniplan.default_map_dir(), "robust", "slalom.json"))
    m = omniplan.load_map(map_name)
    result = omniplan.plan(m, seed=1)
    if not result.verified:
        sys.exit(f"no verified plan on {m.name}: {result.message}")
    trajectory = result.trajectory
    heavy = m.vehicle.perturbed(mass=1.1 * m.vehicle.params.mass)
    reference, states, voltages, reactions = track(trajectory, heavy)
    error = np.hypot(*(states[:, :2] - reference["states"][:, :2]).T)
    plot(out, trajectory, reference, states, voltages, reactions)
    print(f"{m.name}: planned {trajectory.duration:.3f} s, tracked at {RATE:g} Hz with "
          f"mass {heavy.params.mass:g} kg (planned {m.vehicle.params.mass:g} kg)")
    print(f"max tracking error {error.max():.4f} m at t = {reference['t'][error.argmax()]:.2f} s")
    print(f"min N_i {reactions.min():.4f} N (planned min {trajectory.reactions.min():.4f} N, "
          f"eps {trajectory.reaction_margin:g} N)")
    print(f"plot: {out}")


if __name__ == "__main__":
    main()
