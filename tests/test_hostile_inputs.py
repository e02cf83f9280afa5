"""Hostile inputs of issue 19 that gave unphysical results, runaway memory or time, or
threw a finished run away: each test states the case and what must happen now."""

import json

import numpy as np
import pytest

from tivbi import presets
from tivbi.cli import main
from tivbi.errors import InputError, ResourceError
from tivbi.pipeline import impact_factors
from tivbi.roughness import MeasuredRoughness, Roughness
from tivbi.vbi.deck import DeckSurface

BEAM = ["--preset", "validation-halfcar", "--set", "bridge.element_m=1.0", "--frames", "0"]


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


@pytest.fixture(scope="module")
def girder_deck():
    return DeckSurface(presets.bridge("paper", h=1.0))


# ---- a contact patch past the deck edge ---------------------------------------------------
def test_contact_patch_load_shares_sum_to_one_on_the_deck_and_a_patch_past_the_side_edge_is_off(girder_deck):
    deck = girder_deck
    x = np.linspace(1.0, 29.0, 57)  # patch 0.2 m long: wholly between the deck's ends
    y_edge = deck.y_range_m[1]
    for y in (0.0, 2.3, y_edge - 0.31):  # 0.6 m wide patches inside the deck
        p = deck.patch_points(x, y, 0.2, 0.6)
        assert p.on_deck.all()
        np.testing.assert_allclose(p.weights.sum(axis=-1), 1.0, rtol=0, atol=1e-12)
    for y in (y_edge - 0.29, y_edge):  # the centre on the deck, part of the patch past its edge
        p = deck.patch_points(x, y, 0.2, 0.6)
        assert not p.on_deck.any()
        assert deck.points(x, y).on_deck.all()


def test_a_run_whose_contact_patch_reaches_past_the_deck_edge_is_refused_naming_lane_and_width(capsys, tmp_path):
    rc, _, err = _run(
        capsys,
        [
            "run",
            "--h",
            "1",
            "--method",
            "implicit",  # no modes needed before the refusal
            "--frames",
            "0",
            "--set",
            "vehicles.lane_y_m=4.6",
            "--set",
            "vehicles.contact_width_m=0.6",
            "--out",
            str(tmp_path / "r"),
        ],
    )
    assert rc == 2
    assert "vehicles[0].lane_y_m = 4.6" in err and "contact_width_m = 0.6" in err
    assert "deck y -5.50..5.50 m" in err and "lose load" in err
    assert not (tmp_path / "r").exists()


# ---- unphysical results ---------------------------------------------------------------------
def test_tyres_pulling_without_separation_warn_on_stderr_and_in_summary_json(capsys, tmp_path):
    x = np.arange(-200.0, 200.0, 0.05)
    road = 10.0 * np.sin(2 * np.pi * x / 4.0)  # 10 m amplitude, 4 m waves: the tyres must pull
    csv = tmp_path / "road.csv"
    np.savetxt(csv, np.c_[x, road, road], delimiter=",", header="x,left,right")
    out = tmp_path / "r"
    rc, _, err = _run(capsys, ["run", *BEAM, "--set", f"roughness.profile_csv='{csv}'", "--out", str(out)])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    (warning,) = [w for w in summary["warnings"] if "tyres pull" in w]
    assert "analysis.separation" in warning and "kN" in warning
    assert "tivbi: warning: tyres pull" in err


@pytest.mark.parametrize("make", [lambda b: Roughness("A", n_harmonics=16, patch_m=b), None])
def test_a_roughness_patch_longer_than_a_tyre_patch_is_refused(make):
    x = np.linspace(0.0, 5e6, 11)
    build = make or (lambda b: MeasuredRoughness(x, 0 * x, 0 * x, patch_m=b))
    assert build(1.0).patch_m == 1.0  # the longest accepted
    with pytest.raises(InputError, match=r"patch_m = 1e\+06 m: longer than a tyre contact patch.*0 to 1 m"):
        build(1e6)


def test_a_case_with_a_roughness_patch_longer_than_a_tyre_patch_is_refused_where_it_enters():
    assert presets.case("paper", fields={"roughness.patch_m": 1.0}).roughness.patch_m == 1.0
    with pytest.raises(InputError, match=r"roughness.patch_m = 1e\+06 m: longer than a tyre contact patch"):
        presets.case("paper", fields={"roughness.patch_m": 1e6})


def test_a_modal_cutoff_below_the_second_frequency_is_refused_with_the_frequencies(capsys, tmp_path):
    rc, _, err = _run(capsys, ["run", *BEAM, "--set", "analysis.cutoff_hz=0.5", "--out", str(tmp_path / "r")])
    assert rc == 2
    assert "analysis.cutoff_hz = 0.5: 0 bridge mode(s) below it (f1 = " in err and "f2 = " in err


# ---- a finished run is kept when a secondary impact-factor method does not apply -----------
def test_impact_factors_report_a_method_without_a_valley_as_not_defined_and_keep_the_others():
    t = np.linspace(0.0, 2.0, 401)
    static = np.sin(np.pi * t / 2.0)
    values, reasons = impact_factors(t, 1.1 * static, static)  # no vibration: no valley for JTG/T J21
    assert values["jtg-j21"] is None and "no vibration valley" in reasons["jtg-j21"]
    assert values["definition"] == pytest.approx(0.1, abs=1e-12)
    assert set(reasons) == {"jtg-j21"}


def test_a_heavily_damped_run_is_written_with_jtg_j21_not_defined(capsys, tmp_path):
    out = tmp_path / "r"
    rc, stdout, _ = _run(capsys, ["run", *BEAM, "--set", "analysis.damping_ratio=0.1", "--out", str(out)])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["impact_factors"]["jtg-j21"] is None
    assert "no vibration valley" in summary["impact_factors_not_defined"]["jtg-j21"]
    assert isinstance(summary["impact_factors"]["definition"], float)
    assert "JTG/T J21 (Eq. 9): not defined" in stdout


# ---- runaway memory and time: estimated and refused before allocating ------------------------
def test_a_road_with_too_many_harmonics_is_refused_with_its_estimate(monkeypatch):
    monkeypatch.setenv("TIVBI_MEMORY_GB", "0.1")  # 2^20 harmonics need about 0.4 GiB (0.37 measured)
    with pytest.raises(ResourceError, match=r"n_harmonics = 1048576.*needs about 0.39 GiB"):
        Roughness("A", n_harmonics=2**20)
    assert Roughness("A", n_harmonics=2**16).n_harmonics == 2**16  # 0.02 GiB fits


def test_contact_patches_tens_of_metres_long_are_refused_before_allocating(monkeypatch, girder_deck):
    monkeypatch.setenv("TIVBI_MEMORY_GB", "0.1")
    x = np.linspace(-40.0, 70.0, 2000)  # 3.6 M Gauss points: about 2 GiB of temporaries in one go before
    with pytest.raises(ResourceError, match=r"contact patches \(30 m x 10 m\) at 2000 wheel positions"):
        girder_deck.patch_points(x, 0.0, 30.0, 10.0)


def test_contact_patch_temporaries_stay_within_one_block_not_the_whole_history(monkeypatch, girder_deck):
    # before: all Gauss points at once, 3.2 GiB peak for the 263 k wheel positions of an explicit run at h = 1 m
    import tracemalloc

    from tivbi.vbi import deck as deck_module

    monkeypatch.setattr(deck_module, "BLOCK_BYTES", 2.0**22, raising=False)  # 4 MiB blocks
    x = np.linspace(-5.0, 35.0, 10000)
    tracemalloc.start()
    try:
        p = girder_deck.patch_points(x, 1.0, 0.2, 0.0)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    result = p.dofs.nbytes + p.weights.nbytes + p.slopes.nbytes
    assert peak < 3 * result + 3 * 2**22  # the result, its blocks before joining, one block's temporaries


def test_a_run_with_a_huge_approach_is_refused_with_the_modal_arrays_counted(capsys, tmp_path, monkeypatch):
    # 1.8 M steps: contact data and histories about 1.4 GiB, the modes under the wheels 1 GiB more
    monkeypatch.setenv("TIVBI_MEMORY_GB", "2")
    rc, _, err = _run(capsys, ["run", *BEAM, "--set", "analysis.approach_m=1e5", "--out", str(tmp_path / "r")])
    assert rc == 2
    assert "1800728 steps" in err and "needs about 2.3" in err and "approach_m" in err


# ---- tivbi roughness -------------------------------------------------------------------------
def test_roughness_command_refuses_an_output_that_is_not_an_image(capsys, tmp_path):
    rc, _, err = _run(capsys, ["roughness", "--out", str(tmp_path / "x.txt")])
    assert rc == 2
    assert "--out = " in err and "x.txt" in err and ".png" in err and ".pdf" in err


def test_roughness_command_refuses_a_huge_length_with_its_estimate(capsys, tmp_path):
    rc, _, err = _run(capsys, ["roughness", "--length-m", "1e9", "--out", str(tmp_path / "r.png")])
    assert rc == 2
    assert "length_m = 1e+09 m" in err and "needs about" in err and "GiB" in err
    assert not (tmp_path / "r.png").exists()


def test_a_cutoff_above_the_mode_cap_is_refused_naming_the_field_and_the_last_mode_found(monkeypatch):
    """analysis.cutoff_hz = 1e6 on the girder searched for every mode (13 k of them at h = 1 m,
    minutes and GBs): the search stops at MAX_MODES (40 here, to keep the test fast)."""
    from tivbi.presets.beam import beam_bridge
    from tivbi.vbi import modes_cache

    model = beam_bridge([32.0], 3.5e10, 5.41e3, 0.5)
    monkeypatch.setattr(modes_cache, "MAX_MODES", 40)
    with pytest.raises(InputError, match=r"analysis.cutoff_hz = 1e\+06: about \d+ or more .* than the 40 "):
        modes_cache.modes_below(model, 1e6)  # refused after the first 20 modes: 20 sqrt(1e6 / f20) > 40
    freqs, _ = model.modes(20)
    with pytest.raises(InputError, match=r"about \d+ or more bridge modes .*\(mode 40 at"):  # 40 found: the cap
        modes_cache.modes_below(model, float(freqs[-1]) * 3.9)  # sqrt(3.9) x 20 < 40: the estimate lets it search
    freqs, _ = modes_cache.modes_below(model, 30.0)  # the usual cut-off is untouched: 3 modes below 30 Hz
    assert len(freqs) >= 2 and freqs[-1] < 30.0


def test_modes_that_would_not_fit_in_memory_are_refused_before_they_are_computed(monkeypatch):
    from tivbi.presets.beam import beam_bridge
    from tivbi.vbi import modes_cache

    model = beam_bridge([32.0], 3.5e10, 5.41e3, 0.5)
    monkeypatch.setenv("TIVBI_MEMORY_GB", "0.0001")  # 100 kB; 200 modes need (2 x 200 + 20) vectors of 6 n_nodes
    with pytest.raises(ResourceError, match=r"analysis.n_modes: 200 bridge modes on \d+ DOF needs about"):
        modes_cache.modes_below(model, 30.0, n_modes=200)
