"""The module's loaders, data objects, one-shot computations and errors (docs/python.md), each
result against what the omniplan program prints for the same input."""
import json
import math
import pathlib

import numpy as np
import pytest

import omniplan
from conftest import MAPS, VEHICLE, cli_error, run_cli


def write_json(path, value):
    path.write_text(json.dumps(value))
    return path


# ---- vehicles ----

def test_version_is_the_programs():
    code, out, _ = run_cli("--version")
    assert code == 0 and omniplan.__version__ in out


def test_shipped_maps_resolve_beside_the_package():
    folder = pathlib.Path(omniplan.default_map_dir())
    assert (folder / "slalom.json").is_file()
    assert (folder / "vehicles" / "paper_symmetric.json").is_file()
    # The build tree's copy (build/share/omniplan/maps), not python3's own prefix.
    assert folder.parts[-3:] == ("share", "omniplan", "maps")


def test_vehicle_from_file_and_from_its_dict(vehicle):
    again = omniplan.load_vehicle(vehicle.to_dict())
    assert again.to_dict() == vehicle.to_dict()
    assert omniplan.load_vehicle(str(VEHICLE)).to_dict() == vehicle.to_dict()


def test_vehicle_params_are_the_files(vehicle):
    data = json.loads(VEHICLE.read_text())
    assert vehicle.params.mass == data["mass"]
    assert vehicle.name == data["name"] == vehicle.params.name
    assert len(vehicle.params.wheels) == 3
    assert vehicle.params.to_dict() == vehicle.to_dict()


def test_perturbed_vehicle_by_dict_and_by_method(vehicle):
    m = vehicle.params.mass
    by_dict = omniplan.load_vehicle({**vehicle.to_dict(), "mass": 1.1 * m})
    by_method = vehicle.perturbed(mass=1.1 * m)
    assert by_dict.params.mass == pytest.approx(1.1 * m)
    assert by_method.to_dict() == by_dict.to_dict()
    assert vehicle.params.mass == m  # the original is unchanged


def test_vehicle_derived_values(vehicle):
    # The paper's symmetric vehicle: D^N g = (g, g, g) (docs/model.md §9).
    np.testing.assert_allclose(vehicle.static_reactions, [9.81] * 3, rtol=1e-12)
    assert vehicle.static_margin == pytest.approx(9.81)
    assert vehicle.CN.shape == (3, 3)
    assert vehicle.yaw_scale == pytest.approx(math.sqrt(vehicle.params.yaw_inertia))


def test_bad_vehicle_file_message_is_the_programs(tmp_path, vehicle):
    bad = write_json(tmp_path / "bad.json", {**vehicle.to_dict(), "mass": -1})
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_vehicle(bad)
    assert str(e.value) == cli_error("vehicle", bad)
    assert e.value.field == "vehicle.mass" and e.value.kind == "file"


def test_bad_vehicle_dict_raises_input_error(vehicle):
    with pytest.raises(omniplan.InputError, match=r"^vehicle\.mass: "):
        omniplan.load_vehicle({**vehicle.to_dict(), "mass": "heavy"})


def test_vehicle_of_a_wrong_type_is_a_type_error():
    with pytest.raises(TypeError):
        omniplan.load_vehicle(3)
    with pytest.raises(TypeError):
        omniplan.load_vehicle({**json.loads(VEHICLE.read_text()), "mass": object()})


def test_input_error_is_a_value_error():
    assert issubclass(omniplan.InputError, ValueError)
    with pytest.raises(ValueError):
        omniplan.load_vehicle("/no/such/vehicle.json")


def test_unreadable_file_message_is_the_programs():
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_vehicle("/no/such/vehicle.json")
    assert str(e.value) == cli_error("vehicle", "/no/such/vehicle.json")


# ---- maps ----

def test_map_by_name_and_by_path_are_one_map():
    by_name = omniplan.load_map("slalom")
    by_path = omniplan.load_map(MAPS / "slalom.json")
    assert by_name.name == "slalom" and by_name.to_dict() == by_path.to_dict()


def test_map_properties():
    m = omniplan.load_map(MAPS / "corridor.json")
    data = json.loads((MAPS / "corridor.json").read_text())
    assert m.name == data["name"]
    assert m.start["x"] == data["start"]["x"] and m.start["v"].shape == (3,)
    assert m.goal["y"] == data["goal"]["y"]
    assert m.limits["voltage"] == data["limits"]["voltage"]
    assert m.vehicle.name == "paper_symmetric" and not m.is_grid
    assert m.source.endswith("corridor.json")


def test_map_dict_round_trip():
    m = omniplan.load_map("cluttered")
    assert omniplan.load_map(m.to_dict()).to_dict() == m.to_dict()


def test_map_overrides_are_the_programs_options(tmp_path):
    m = omniplan.load_map("open_field", start=(1.0, 1.5, 0.1), goal=[8, 2, 0.5], voltage=30,
                          margin=0.5)
    assert (m.start["x"], m.start["y"], m.start["theta"]) == (1.0, 1.5, 0.1)
    assert (m.goal["x"], m.goal["y"], m.goal["theta"]) == (8, 2, 0.5)
    assert m.limits["voltage"] == 30 and m.limits["reaction_margin"] == 0.5
    # The same overrides over the map's dict give the same map.
    d = omniplan.load_map("open_field").to_dict()
    same = omniplan.load_map(d, start=(1.0, 1.5, 0.1), goal=[8, 2, 0.5], voltage=30, margin=0.5)
    assert same.to_dict() == m.to_dict()


def test_map_with_a_vehicle_object(vehicle):
    heavy = vehicle.perturbed(mass=1.1 * vehicle.params.mass)
    m = omniplan.load_map("slalom", vehicle=heavy)
    assert m.vehicle.params.mass == heavy.params.mass
    assert omniplan.load_map("slalom", vehicle=VEHICLE).vehicle.to_dict() == vehicle.to_dict()


def test_unknown_map_name_message_is_the_programs(tmp_path):
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_map("no_such_map")
    assert str(e.value) == cli_error("plan", "no_such_map", cwd=tmp_path)


def test_bad_map_file_message_is_the_programs(tmp_path):
    data = json.loads((MAPS / "corridor.json").read_text())
    data["vehicle"] = str(VEHICLE)
    data["obstacles"][0]["type"] = "triangle"
    bad = write_json(tmp_path / "bad_map.json", data)
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_map(bad)
    assert str(e.value) == cli_error("plan", bad, cwd=tmp_path)
    assert e.value.field == "map.obstacles[0].type"


def test_invalid_json_message_is_the_programs(tmp_path):
    bad = tmp_path / "broken.json"
    bad.write_text('{"name": "broken", ')
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_map(bad)
    assert str(e.value) == cli_error("plan", bad, cwd=tmp_path)


def test_option_errors_name_the_keyword_where_the_program_names_its_option(tmp_path):
    grid = MAPS / "grid" / "tb3_sandbox.yaml"
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_map(grid)
    assert e.value.kind == "option" and e.value.field == "start"
    assert "--" + str(e.value) == cli_error("plan", grid, cwd=tmp_path)


def test_bare_grid_with_start_and_goal():
    m = omniplan.load_map(MAPS / "grid" / "tb3_sandbox.yaml", start=(-1.8, -0.5, 0),
                          goal=(1.8, 0.5, 0))
    assert m.is_grid and m.name == "tb3_sandbox"


def test_pose_of_a_wrong_size_is_an_input_error():
    with pytest.raises(omniplan.InputError, match=r"^start: "):
        omniplan.load_map("slalom", start=(1, 2))
    with pytest.raises(TypeError):
        omniplan.load_map("slalom", start="1,2,3")


def test_map_with_uncertainty():
    m = omniplan.load_map("slalom").with_uncertainty({"mass": 0.05})
    assert m.uncertainty["mass"] == 0.05
    with pytest.raises(omniplan.InputError, match=r"^uncertainty\.bogus"):
        omniplan.load_map("slalom").with_uncertainty({"bogus": 1})


# ---- trajectories ----

def test_trajectory_arrays(slalom_plan):
    tr = slalom_plan.trajectory
    k = len(tr)
    assert tr.t.shape == (k,) and tr.states.shape == (k, 6)
    assert tr.controls.shape == (k, 3) and tr.reactions.shape == (k, 3)
    assert tr.gains.shape == (k, 3, 6)
    assert tr.stage == "refined" and tr.duration == pytest.approx(tr.t[-1] - tr.t[0])
    assert tr.vehicle.name == "paper_symmetric" and tr.map == "slalom"
    assert tr.verification["passed"] is True
    assert tr.control_interpolation == "linear"


def test_trajectory_arrays_are_the_files(slalom_plan, tmp_path):
    tr = slalom_plan.trajectory
    tr.save(tmp_path / "t.json")
    data = json.loads((tmp_path / "t.json").read_text())
    np.testing.assert_array_equal(tr.t, data["t"])
    np.testing.assert_array_equal(tr.states, data["states"])
    np.testing.assert_array_equal(tr.controls, data["controls"])
    assert data == tr.to_dict()


def test_knot_reactions_are_reactions_of_the_knots(slalom_plan):
    tr = slalom_plan.trajectory
    for k in (0, len(tr) // 2, len(tr) - 1):
        np.testing.assert_allclose(
            omniplan.reactions(tr.vehicle, tr.states[k, 3:], tr.controls[k]), tr.reactions[k],
            atol=1e-9)


def test_load_trajectory_from_file_and_dict(slalom_plan, tmp_path):
    slalom_plan.trajectory.save(tmp_path / "t.json")
    from_file = omniplan.load_trajectory(tmp_path / "t.json")
    from_dict = omniplan.load_trajectory(slalom_plan.trajectory.to_dict())
    assert from_file.to_dict() == from_dict.to_dict() == slalom_plan.trajectory.to_dict()


def test_unverified_trajectory_is_not_saved(slalom_plan, tmp_path):
    data = slalom_plan.trajectory.to_dict()
    data["verification"]["passed"] = False
    with pytest.raises(RuntimeError):
        omniplan.load_trajectory(data).save(tmp_path / "t.json")
    assert not (tmp_path / "t.json").exists()


def test_unwritable_path_is_an_input_error(slalom_plan, tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(omniplan.InputError):
        slalom_plan.trajectory.save(tmp_path / "file" / "t.json")


def test_bad_trajectory_file_message_is_the_programs(slalom_plan, tmp_path):
    data = slalom_plan.trajectory.to_dict()
    data["states"][3] = [0, 0]
    bad = write_json(tmp_path / "bad_traj.json", data)
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_trajectory(bad)
    assert str(e.value) == cli_error("verify", bad, cwd=tmp_path)


# ---- reactions, simulate ----

def test_reactions_equal_the_programs_json_exactly(vehicle):
    v, u = [0.3, -0.5, 0.2], [10, -5, 3]
    code, out, _ = run_cli("reactions", VEHICLE, "--v", "0.3,-0.5,0.2", "--u", "10,-5,3",
                           "--json")
    assert code == 0
    n = omniplan.reactions(vehicle, v, u)
    assert n.shape == (3,) and list(n) == json.loads(out)["N"]  # every digit


def test_reactions_bad_values(vehicle):
    with pytest.raises(omniplan.InputError, match=r"^v: "):
        omniplan.reactions(vehicle, [1, 2], [0, 0, 0])
    with pytest.raises(omniplan.InputError, match=r"^u: "):
        omniplan.reactions(vehicle, [0, 0, 0], [1e9, 0, 0])
    with pytest.raises(TypeError):
        omniplan.reactions(vehicle, None, [0, 0, 0])


def test_simulate_at_rest_without_voltage_stays(vehicle):
    end = omniplan.simulate(vehicle, np.zeros(6), np.zeros(3), 1.0)
    assert end.shape == (6,)
    np.testing.assert_array_equal(end, np.zeros(6))


def test_simulate_samples_end_where_the_final_state_is(vehicle):
    state, u = [0, 0, 0, 0.1, 0.2, 0], [5, -3, 2]
    end = omniplan.simulate(vehicle, state, u, 0.5)
    run = omniplan.simulate(vehicle, state, u, 0.5, samples=True, sample_interval=0.1)
    assert run["t"].shape == (6,) and run["states"].shape == (6, 6)
    assert run["reactions"].shape == (6, 3)
    np.testing.assert_allclose(run["states"][-1], end, atol=1e-8)
    np.testing.assert_array_equal(run["states"][0], state)
    # The sampled reactions are those of the sampled state.
    np.testing.assert_allclose(run["reactions"][-1], omniplan.reactions(vehicle, end[3:], u))


def test_simulate_bad_duration(vehicle):
    with pytest.raises(omniplan.InputError, match=r"^duration: "):
        omniplan.simulate(vehicle, np.zeros(6), np.zeros(3), -1)
    with pytest.raises(omniplan.InputError, match=r"^state: "):
        omniplan.simulate(vehicle, np.zeros(5), np.zeros(3), 1)


# ---- verification ----

def test_verify_is_the_plans_verification(slalom_plan):
    report = omniplan.verify(omniplan.load_map("slalom"), slalom_plan.trajectory)
    assert report["passed"] is True
    assert report == slalom_plan.verification


def test_verify_finds_a_violation(slalom_plan):
    data = slalom_plan.trajectory.to_dict()
    data["controls"] = [[1.5 * u for u in row] for row in data["controls"]]
    report = omniplan.verify(omniplan.load_map("slalom"), omniplan.load_trajectory(data))
    assert report["passed"] is False and report["violations"]


def test_verify_closed_loop_is_the_programs(slalom_plan, tmp_path):
    slalom_plan.trajectory.save(tmp_path / "t.json")
    code, out, _ = run_cli("verify", tmp_path / "t.json", "--uncertainty", '{"mass": 0.05}',
                           "--samples", "2", "--json", "--quiet")
    assert code in (0, 4)
    expected = json.loads(out)
    del expected["trajectory"]
    got = omniplan.verify_closed_loop(omniplan.load_map("slalom"), slalom_plan.trajectory,
                                      uncertainty={"mass": 0.05}, samples=2)
    assert got == expected
    assert got["passed"] == (code == 0)


# ---- circle, profile ----

def test_circle_is_the_programs_json():
    code, out, _ = run_cli("circle", "--laps", "1", "--json")
    assert code == 0
    r = omniplan.circle(laps=1)
    assert r.status == "verified" and r.verified and r.message == ""
    assert r.summary == json.loads(out)
    p = r.profile
    assert p["t"].shape == p["s"].shape and p["controls"].shape == (len(p["t"]), 3)
    assert p["s"][-1] == pytest.approx(2 * math.pi, rel=1e-9)


def test_circle_options_are_the_programs(vehicle):
    code, out, _ = run_cli("circle", VEHICLE, "--radius", "2", "--heading", "fixed",
                           "--voltage-limit", "24", "--json")
    assert code == 0
    r = omniplan.circle(vehicle, radius=2, heading="fixed", voltage_limit=24)
    assert r.summary == json.loads(out) and r.profile is None


def test_circle_bad_option_names_the_keyword(tmp_path):
    with pytest.raises(omniplan.InputError) as e:
        omniplan.circle(radius=0)
    assert e.value.field == "radius" and e.value.kind == "option"
    assert "--" + str(e.value) == cli_error("circle", "--radius", "0", cwd=tmp_path)
    with pytest.raises(omniplan.InputError, match=r"^heading: "):
        omniplan.circle(heading="sideways")


def test_profile_is_the_programs_json():
    path = MAPS / "paths" / "s_curve.json"
    code, out, _ = run_cli("profile", path, "--voltage-limit", "24", "--json")
    assert code == 0
    r = omniplan.profile(omniplan.load_path(path), voltage_limit=24)
    assert r.verified and r.summary == json.loads(out)
    assert r.profile["t"][-1] == pytest.approx(r.summary["min_time"])
    assert omniplan.profile(path, voltage_limit=24).summary == r.summary


def test_load_path():
    p = omniplan.load_path(MAPS / "paths" / "s_curve.json")
    data = json.loads((MAPS / "paths" / "s_curve.json").read_text())
    assert p.samples.shape == (len(data["samples"]), 3) and p.name == data["name"]
    assert p.vehicle.name == "paper_symmetric" and not p.from_trajectory
    assert set(p.limits) >= {"voltage", "reaction_margin", "friction", "max_speed"}


def test_bad_path_file_message_is_the_programs(tmp_path):
    data = json.loads((MAPS / "paths" / "s_curve.json").read_text())
    data["vehicle"] = str(VEHICLE)
    data["samples"][3] = [0, "x", 0]
    bad = write_json(tmp_path / "bad_path.json", data)
    with pytest.raises(omniplan.InputError) as e:
        omniplan.load_path(bad)
    assert str(e.value) == cli_error("profile", bad, cwd=tmp_path)
    with pytest.raises(omniplan.InputError) as e:
        omniplan.profile(bad)
    assert str(e.value) == cli_error("profile", bad, cwd=tmp_path)


def test_installed_package_finds_its_maps(tmp_path):
    """`cmake --install` puts the package under lib/python3.X/dist-packages and the maps under
    share/omniplan/maps of the same prefix: the installed package finds them by itself."""
    import os
    import subprocess
    import sys
    build, cmake = os.environ.get("OMNIPLAN_BUILD_DIR"), os.environ.get("OMNIPLAN_CMAKE")
    if not (build and cmake):
        pytest.skip("OMNIPLAN_BUILD_DIR and OMNIPLAN_CMAKE name the build (CTest sets them)")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", build, "--prefix", prefix], check=True,
                   capture_output=True)
    site = prefix / "lib" / f"python3.{sys.version_info.minor}" / "dist-packages"
    env = {k: v for k, v in os.environ.items() if k not in ("OMNIPLAN_MAP_DIR", "PYTHONPATH")}
    env["PYTHONPATH"] = str(site)
    code = ("import omniplan; print(omniplan.__file__); print(omniplan.default_map_dir()); "
            "print(omniplan.load_map('slalom').name)")
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, check=True,
                         capture_output=True, text=True).stdout.splitlines()
    assert out == [str(site / "omniplan" / "__init__.py"),
                   str(prefix / "share" / "omniplan" / "maps"), "slalom"]
