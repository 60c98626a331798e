"""omniplan.plan (docs/python.md §3): its keywords, result objects and errors, its summary against
`omniplan plan --json`, and that it releases the GIL."""
import json
import sys
import threading

import pytest

import omniplan
from conftest import MAPS, run_cli, without_clock

def test_plan_result(slalom_plan):
    r = slalom_plan
    assert r.status == "verified" and r.verified
    assert r.message == "" and r.map_name == "slalom"
    assert r.trajectory.stage == "refined" and r.verification["passed"] is True
    assert r.closed_loop is None  # the slalom map has no uncertainty block
    chosen = [c for c in r.candidates if c.chosen]
    assert len(chosen) == 1 and chosen[0].index == r.chosen and chosen[0].refined


def test_candidates(slalom_plan):
    cs = slalom_plan.candidates
    assert [c.index for c in cs] == list(range(len(cs)))
    for c in cs:
        assert c.source in ("ompl", "visibility-graph", "grid-search")
        assert c.geometric == (c.source != "ompl")
        assert (c.search_time is None) == c.geometric
        assert set(c.durations) == {"kinodynamic", "screened", "refined"}
        assert (c.durations["refined"] is not None) == c.refined
        assert c.refined or c.skipped or c.refinement_status
    chosen = cs[slalom_plan.chosen]
    assert chosen.durations["refined"] == slalom_plan.trajectory.duration


def test_summary_is_the_programs_json(slalom_plan, tmp_path):
    code, out, _ = run_cli("plan", "slalom", "--seed", "1", "--out", "", "--report", "",
                           "--json", "--quiet", cwd=tmp_path)
    assert code == 0
    assert without_clock(slalom_plan.summary) == without_clock(json.loads(out))
    assert slalom_plan.summary["out"] is None and slalom_plan.summary["report"] is None


def test_plan_defaults_are_plan_options():
    # The signature shows PlanOptions' defaults, taken from the library.
    defaults = omniplan._omniplan._plan_defaults()
    assert defaults["seed"] == 1 and defaults["routes"] == 4 and defaults["jobs"] == 0
    assert defaults["time_limit"] == 30 and defaults["condition"] == "exact"
    import inspect
    params = inspect.signature(omniplan.plan).parameters
    assert list(params)[1:] == list(defaults)
    assert all(params[k].default == v for k, v in defaults.items())


def test_no_solution_is_a_status():
    r = omniplan.plan(omniplan.load_map("corridor"), routes=1, geometric_routes=0,
                      max_iterations=50)
    assert r.status == "no_solution" and not r.verified
    assert r.trajectory is None and r.verification is None
    assert "50" in r.message
    assert r.summary["planner"]["solved"] is False


def test_no_refine_keeps_the_search():
    r = omniplan.plan(omniplan.load_map("open_field"), refine=False, geometric_routes=0)
    assert r.verified and r.trajectory.stage == "kinodynamic" and r.trajectory.gains is None
    assert r.trajectory.control_interpolation == "zero_order_hold"


def test_same_seed_same_trajectory(slalom_plan):
    again = omniplan.plan(omniplan.load_map("slalom"), seed=1, jobs=1)
    a, b = again.trajectory.to_dict(), slalom_plan.trajectory.to_dict()
    for d in (a, b):
        del d["planning_time"]
        del d["verification"]["refinement"]["refine_time"]
    assert a == b


def test_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError, match="nodes"):
        omniplan.plan(omniplan.load_map("slalom"), nodes=50)


def test_wrong_types_are_type_errors():
    m = omniplan.load_map("slalom")
    for kw in ({"seed": "1"}, {"refine": 1}, {"time_limit": "30"}, {"planner": 3},
               {"uncertainty": {"mass": object()}}):
        with pytest.raises(TypeError):
            omniplan.plan(m, **kw)
    with pytest.raises(TypeError):
        omniplan.plan("slalom")


def test_bad_values_name_the_keyword():
    m = omniplan.load_map("slalom")
    cases = {"intervals": {"intervals": 1}, "time_limit": {"time_limit": -1},
             "seed": {"seed": -1}, "condition": {"condition": "sloppy"},
             "linear_solver": {"linear_solver": "ma57"},
             "initial_guess": {"initial_guess": "guess"}, "planner": {"planner": "RRTX"}}
    for field, kw in cases.items():
        with pytest.raises(omniplan.InputError) as e:
            omniplan.plan(m, **kw)
        assert str(e.value).startswith(field + ": "), (field, str(e.value))


def test_structured_keywords_are_checked():
    m = omniplan.load_map("slalom")
    with pytest.raises(omniplan.InputError, match=r"^uncertainty\.bogus"):
        omniplan.plan(m, uncertainty={"bogus": 0.1})
    with pytest.raises(omniplan.InputError, match=r"^verification\.bogus"):
        omniplan.plan(m, verification={"bogus": 0.1})
    with pytest.raises(omniplan.InputError, match=r"^feedback_weights\.position"):
        omniplan.plan(m, feedback_weights={"position": -1})


def test_plan_releases_the_gil():
    """A second Python thread counts while plan runs. With the GIL held for the plan it could
    count only in the slices around a call (measured below around a call that holds the GIL);
    released, it counts through the whole plan."""
    m = omniplan.load_map("slalom")
    count, stop = [0], threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    thread = threading.Thread(target=counter)
    thread.start()
    try:
        leak = 0
        for _ in range(50):  # around calls that hold the GIL
            before = count[0]
            omniplan.load_map("slalom")
            leak = max(leak, count[0] - before)
        before = count[0]
        r = omniplan.plan(m, seed=1, jobs=1)
        during = count[0] - before
    finally:
        stop.set()
        thread.join()
        sys.setswitchinterval(old)
    assert r.verified
    assert during > 20 * max(leak, 1), (during, leak)


def test_robust_plan_has_a_closed_loop_check():
    m = omniplan.load_map(MAPS / "robust" / "open_field.json")
    r = omniplan.plan(m, seed=1)
    assert r.verified and r.closed_loop is not None and r.closed_loop["passed"] is True
    assert r.trajectory.to_dict()["uncertainty"] == m.uncertainty
