"""TrajectorySampler and TrackingController (docs/python.md §5): the samples are
`omniplan export`'s to the digit, the controller's law is the closed loop's, and it tracks."""
import json

import numpy as np
import pytest

import omniplan
from conftest import run_cli


@pytest.fixture(scope="module")
def saved(slalom_plan, tmp_path_factory):
    path = tmp_path_factory.mktemp("tracking") / "slalom.json"
    slalom_plan.trajectory.save(path)
    return path


def export_rows(path, *flags):
    code, out, err = run_cli("export", path, "--format", "json", *flags)
    assert code == 0, err
    return np.array(json.loads(out)["samples"])


def stacked(samples):
    """The samples in `omniplan export`'s column order."""
    return np.column_stack([samples["t"], samples["states"], samples["pose_rates"],
                            samples["controls"], samples["wheel_rates"], samples["reactions"]])


def test_samples_at_rate_are_the_programs_export(slalom_plan, saved):
    sampler = omniplan.TrajectorySampler(slalom_plan.trajectory)
    samples = sampler.sample_at_rate(100)
    np.testing.assert_array_equal(stacked(samples), export_rows(saved, "--rate", "100"))
    n = len(samples["t"])
    assert samples["gains"].shape == (n, 3, 6) and samples["states"].shape == (n, 6)
    assert samples["t"][0] == sampler.start_time and samples["t"][-1] == sampler.end_time


def test_samples_at_knots_are_the_files_rows(slalom_plan, saved):
    tr = slalom_plan.trajectory
    knots = omniplan.TrajectorySampler(tr).samples_at_knots()
    np.testing.assert_array_equal(stacked(knots), export_rows(saved, "--knots"))
    np.testing.assert_array_equal(knots["t"], tr.t)
    np.testing.assert_array_equal(knots["states"], tr.states)
    np.testing.assert_array_equal(knots["gains"], tr.gains)


def test_one_sample(slalom_plan):
    tr = slalom_plan.trajectory
    sampler = omniplan.TrajectorySampler(tr)
    s = sampler.sample(tr.t[5])
    assert s["t"] == tr.t[5]
    np.testing.assert_array_equal(s["state"], tr.states[5])
    np.testing.assert_array_equal(s["control"], tr.controls[5])
    np.testing.assert_array_equal(s["gain"], tr.gains[5])
    assert s["pose_rate"].shape == s["wheel_rates"].shape == s["reactions"].shape == (3,)
    # Held at the ends.
    np.testing.assert_array_equal(sampler.sample(tr.t[-1] + 10)["state"], tr.states[-1])
    assert sampler.has_feedback and sampler.vehicle.name == tr.vehicle.name
    assert sampler.trajectory.to_dict() == tr.to_dict()


def test_bad_rate_names_it(slalom_plan):
    sampler = omniplan.TrajectorySampler(slalom_plan.trajectory)
    for rate in (0, -5, 1e12):
        with pytest.raises(omniplan.InputError, match=r"^rate: "):
            sampler.sample_at_rate(rate)


def test_controller_on_the_reference_is_the_feedforward(slalom_plan):
    tr = slalom_plan.trajectory
    controller = omniplan.TrackingController(tr)
    sampler = omniplan.TrajectorySampler(tr)
    for t in (0.0, 0.5 * tr.duration, tr.duration):
        s = sampler.sample(t)
        cmd = controller.command(t, s["state"])
        np.testing.assert_array_equal(cmd["error"], np.zeros(6))
        np.testing.assert_array_equal(cmd["voltages"], np.clip(
            s["control"], -controller.voltage_limit, controller.voltage_limit))
        np.testing.assert_array_equal(cmd["feedforward"], s["control"])
        np.testing.assert_array_equal(controller.voltages(t, s["state"]), cmd["voltages"])
    assert controller.period == 0 and controller.end_time == pytest.approx(tr.duration)


def test_controller_corrects_an_error_with_its_gain(slalom_plan):
    tr = slalom_plan.trajectory
    controller = omniplan.TrackingController(tr)
    k = len(tr) // 2
    measured = tr.states[k] + np.array([0.01, 0, 0, 0, 0, 0])
    cmd = controller.command(tr.t[k], measured)
    np.testing.assert_allclose(cmd["error"], [-0.01, 0, 0, 0, 0, 0], atol=1e-15)
    expected = tr.controls[k] + tr.gains[k] @ cmd["error"]
    limit = controller.voltage_limit
    np.testing.assert_allclose(cmd["voltages"], np.clip(expected, -limit, limit), atol=1e-9)
    assert cmd["saturated"] == bool(np.any(np.abs(expected) > limit))


def test_controller_needs_gains_and_a_good_period():
    kinodynamic = omniplan.plan(omniplan.load_map("open_field"), refine=False,
                                geometric_routes=0).trajectory
    with pytest.raises(omniplan.InputError, match=r"^trajectory\.feedback"):
        omniplan.TrackingController(kinodynamic)
    assert not omniplan.TrajectorySampler(kinodynamic).has_feedback
    with pytest.raises(omniplan.InputError, match=r"^period: "):
        omniplan.TrackingController(omniplan.plan(omniplan.load_map("slalom")).trajectory,
                                    period=-1)
    with pytest.raises(omniplan.InputError, match=r"^measured: "):
        omniplan.TrackingController(omniplan.plan(omniplan.load_map("slalom")).trajectory
                                    ).command(0, [0, 0, 0])


def test_held_commands_track_the_exact_vehicle(slalom_plan):
    """At 100 Hz with each command held (period = 0.01 s) the planned vehicle stays on the plan;
    with U_ff sampled at the command times (period 0) it does not (docs/feedback.md §7)."""
    tr = slalom_plan.trajectory

    def max_error(period):
        controller = omniplan.TrackingController(tr, period=period)
        reference = omniplan.TrajectorySampler(tr).sample_at_rate(100)
        state, worst = tr.states[0].copy(), 0.0
        for k, t in enumerate(reference["t"][:-1]):
            worst = max(worst, np.hypot(*(state[:2] - reference["states"][k, :2])))
            u = controller.voltages(t, state)
            state = omniplan.simulate(tr.vehicle, state, u, reference["t"][k + 1] - t)
        return worst

    held = max_error(0.01)
    assert held < 0.02 and max_error(0.0) > 5 * held
