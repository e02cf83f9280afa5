"""Bad input caught where it enters (issue: hardened inputs, defects 2, 3, 6, 8, 9):
each test asserts the CLI exit status 2 and the field named, or the correct result."""

import numpy as np
import pytest

from tivbi import presets
from tivbi.case import Case
from tivbi.cli import main
from tivbi.errors import InputError, ResourceError, SingularModelError
from tivbi.fem import Model, ShellSection
from tivbi.pipeline import simulate_case

BEAM = ["--preset", "validation-halfcar", "--set", "bridge.element_m=1.0", "--frames", "0"]


def _exit_and_error(capsys, argv):
    rc = main(argv)
    return rc, capsys.readouterr().err


# ---- 2: no runaway runs -------------------------------------------------------
@pytest.mark.parametrize("extra", [["--speed", "1e-3"], ["--set", "analysis.dt_s=1e-9"]])
def test_runs_too_long_for_memory_are_refused_with_the_estimate_exit_2(capsys, tmp_path, extra):
    rc, err = _exit_and_error(capsys, ["run", *BEAM, *extra, "--out", str(tmp_path / "r")])
    assert rc == 2
    assert "needs about" in err and "GiB" in err and "steps" in err
    assert not (tmp_path / "r").exists()


def test_memory_limit_is_configurable_and_refusal_happens_before_allocating(monkeypatch):
    monkeypatch.setenv("TIVBI_MEMORY_GB", "1e-6")  # 1 kB: every run is refused
    with pytest.raises(ResourceError, match="TIVBI_MEMORY_GB"):
        simulate_case(presets.case("validation-halfcar", fields={"bridge.element_m": 1.0}))
    monkeypatch.setenv("TIVBI_MEMORY_GB", "-3")
    with pytest.raises(InputError, match="TIVBI_MEMORY_GB = '-3'"):
        simulate_case(presets.case("validation-halfcar", fields={"bridge.element_m": 1.0}))


def test_a_girder_mesh_too_large_for_memory_is_refused_before_meshing(monkeypatch):
    monkeypatch.setenv("TIVBI_MEMORY_GB", "4")
    with pytest.raises(ResourceError, match=r"h = 0.01 m .*DOF.*needs about .* GiB"):
        presets.bridge("paper", h=0.01)


# ---- 3: wheels off the deck --------------------------------------------------------
@pytest.mark.parametrize("lane", [5.0, 50.0])
def test_a_wheel_running_off_the_deck_edge_is_an_error_naming_lane_y_m(capsys, tmp_path, lane):
    rc, err = _exit_and_error(
        capsys,
        ["run", "--h", "1.0", "--set", f"vehicles.lane_y_m={lane}", "--frames", "0", "--out", str(tmp_path / "r")],
    )
    assert rc == 2
    assert f"vehicles[0].lane_y_m = {lane:g}" in err and "runs off the deck" in err


# ---- 6: disconnected parts, empty models ------------------------------------------------
def _plate(x0):
    xs, ys = np.meshgrid(np.linspace(x0, x0 + 1.0, 3), np.linspace(0.0, 1.0, 3), indexing="ij")
    nodes = np.c_[xs.ravel(), ys.ravel(), np.zeros(9)]
    q = np.array([[0, 3, 4, 1], [1, 4, 5, 2], [3, 6, 7, 4], [4, 7, 8, 5]])
    return nodes, q


def test_a_part_not_connected_to_the_supports_is_a_singular_model_error_naming_it():
    (n1, q1), (n2, q2) = _plate(0.0), _plate(5.0)
    m = Model(np.vstack([n1, n2]))
    sec = ShellSection(E=2e11, nu=0.3, t=0.01, rho=7850.0)
    m.add_shells(q1, sec, tag="deck")
    m.add_shells(q2 + 9, sec, tag="loose-plate")
    m.fix(np.arange(9), "all")
    with pytest.raises(SingularModelError, match=r"part of 9 nodes .*loose-plate.* not connected"):
        m.modes(3)
    m.fix([9, 11, 15, 17], "all")  # now supported: it solves
    assert m.modes(3)[0][0] > 0.0


def test_a_model_without_elements_says_so():
    m = Model(np.eye(3))
    m.fix([0], "all")
    with pytest.raises(SingularModelError, match="no elements"):
        m.modes(2)


# ---- 8: the right field blamed ----------------------------------------------------------
def test_too_fast_a_crossing_names_the_speed(capsys, tmp_path):
    rc, err = _exit_and_error(capsys, ["run", *BEAM, "--speed", "1e5", "--out", str(tmp_path / "r")])
    assert rc == 2 and "vehicles.speed_kmh = 100000" in err and "steps" in err


def test_a_time_step_coarser_than_a_tenth_of_the_first_period_names_dt_s(capsys, tmp_path):
    rc, err = _exit_and_error(capsys, ["run", *BEAM, "--set", "analysis.dt_s=0.5", "--out", str(tmp_path / "r")])
    assert rc == 2 and "analysis.dt_s = 0.5" in err and "first bridge period" in err


def test_a_vehicle_starting_beyond_the_deck_names_start_x_m():
    c = presets.case("validation-halfcar", fields={"vehicles.start_x_m": 1e4, "bridge.element_m": 1.0})
    with pytest.raises(InputError, match=r"vehicles\[0\].start_x_m = 10000.*never crosses"):
        simulate_case(c)


# ---- 9: checks that come late or not at all -----------------------------------------------
@pytest.mark.parametrize("flag", [["--h", "0.25"], ["--variant", "flat-web"]])
def test_girder_flags_on_a_beam_bridge_are_refused(capsys, tmp_path, flag):
    rc, err = _exit_and_error(capsys, ["run", *BEAM, *flag, "--out", str(tmp_path / "r")])
    assert rc == 2 and flag[0] in err and "box-girder" in err


def test_tracks_on_a_smooth_road_are_refused(capsys, tmp_path):
    rc, err = _exit_and_error(capsys, ["run", *BEAM, "--tracks", "2d", "--out", str(tmp_path / "r")])
    assert rc == 2 and "--tracks 2d" in err and "smooth" in err


def test_a_mesh_size_coarser_than_one_metre_is_refused_not_silently_coarsest(capsys, tmp_path):
    rc, err = _exit_and_error(capsys, ["run", "--h", "100", "--out", str(tmp_path / "r")])
    assert rc == 2 and "bridge.h_m = 100.0" in err and "<= 1" in err


def test_two_vehicles_in_the_same_place_are_refused():
    d = presets.case("validation-halfcar", fields={"bridge.element_m": 1.0}).to_dict()
    d["vehicles"] = [d["vehicles"][0], dict(d["vehicles"][0])]
    with pytest.raises(InputError, match=r"vehicles\[0\] and vehicles\[1\] stand in the same place"):
        simulate_case(Case.from_dict(d))


@pytest.mark.parametrize("name", ["../../x", "a/b", "..", ""])
def test_a_case_name_that_is_a_path_is_refused(name):
    with pytest.raises(InputError, match="name = "):
        presets.case("validation-halfcar", fields={"name": name})


def test_grade_and_tracks_are_both_case_insensitive_and_normalised():
    c = presets.case("paper", grade="b", tracks="2D", variant="Flat-Web")
    assert (c.roughness.grade, c.roughness.tracks, c.bridge.variant) == ("B", "2d", "flat-web")
    with pytest.raises(InputError, match="roughness.grade = 'Z': accepted A, B"):
        presets.case("paper", grade="Z")
    with pytest.raises(InputError, match="vehicles.vehicle = 'no-such-truck': accepted a preset"):
        presets.case("paper", vehicle="no-such-truck")


def test_only_input_errors_exit_2_other_exceptions_are_reported_as_bugs(capsys, monkeypatch):
    import tivbi.commands

    def broken(args):
        raise ValueError("operands could not be broadcast together")  # a NumPy-style internal error

    monkeypatch.setattr(tivbi.commands, "presets", broken)
    rc = main(["presets"])
    err = capsys.readouterr().err
    assert rc == 1 and "Traceback" in err and "this is a bug" in err
