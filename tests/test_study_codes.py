"""A study's design-code values (Fig. 17) come from its own bridges and vehicles, are kept in
the study folder and are what `tivbi plot` redraws with -- never the paper bridge's 30 m,
4.84 Hz and two axles."""

import json
import math

import pytest

from tivbi.cli import main
from tivbi.presets.cases import case
from tivbi.response import design_code_table, japan_jra, jtg_d60_2015, ohbdc_1991
from tivbi.study.codes import BASIS_FILE, bridge_basis, code_rows, read_bases

EI_N_M2 = 3.5e10
MASS_KG_PER_M = 5.41e3

STUDY = """name = "codes"
base = "validation-halfcar"
samples = 1

[case]
"vehicles.vehicle" = "{vehicle}"
"roughness.grade" = "B"
"bridge.element_m" = 0.5
"analysis.approach_m" = 5.0

[grid]
"vehicles.speed_kmh" = [60.0]
{grid}
"""


def beam_f1_hz(span_m):
    """First bending frequency of a simply supported Euler-Bernoulli beam, Hz."""
    return math.pi / (2.0 * span_m**2) * math.sqrt(EI_N_M2 / MASS_KG_PER_M)


def run(tmp_path, vehicle, grid):
    path = tmp_path / "codes.toml"
    path.write_text(STUDY.format(vehicle=vehicle, grid=grid))
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def one_bridge(tmp_path_factory):
    """A 20 m beam and the three-axle truck (the paper: 30 m, 4.84 Hz, two axles)."""
    return run(tmp_path_factory.mktemp("one"), "three-axle-truck", '"bridge.spans_m" = [[20.0]]')


def test_code_basis_is_the_study_beams_20m_span_its_bending_frequency_and_three_axles(one_bridge):
    (basis,) = read_bases(one_bridge)
    assert basis["span_m"] == 20.0
    assert basis["frequency_hz"] == pytest.approx(beam_f1_hz(20.0), rel=2e-3)  # 0.5 m elements: FE within 0.2 %
    assert "vertical bending" in basis["mode"] and basis["axles"] == 3 and basis["conditions"] == [0]


def test_study_code_rows_use_the_study_bridge_and_leave_out_the_papers_en_1991_2_reading(one_bridge):
    rows, note = code_rows(read_bases(one_bridge))
    values = {r.code: r.value for r in rows}
    assert values["JRA SHB (Japan), steel"] == pytest.approx(20.0 / 70.0, rel=1e-12)  # not 20/80
    assert values["JTG D60-2015 (China)"] == pytest.approx(jtg_d60_2015(beam_f1_hz(20.0)), abs=1e-3)
    assert values["OHBDC 1991 (Canada)"] == 0.25  # three axles, not the paper truck's 0.30
    assert not any(code.startswith("EN 1991-2") for code in values)  # the paper's 30 m reading
    assert "L = 20 m" in note and "3 axles" in note
    assert rows != design_code_table()


def test_tivbi_plot_redraws_the_code_figure_with_the_stored_values(one_bridge, capsys):
    capsys.readouterr()
    assert main(["plot", str(one_bridge)]) == 0
    out = capsys.readouterr().out
    assert "L = 20 m" in out and "3 axles" in out and "fig17_codes.png" in out
    assert (one_bridge / "figures" / "fig17_codes.png").stat().st_size > 10_000


def test_plot_of_a_folder_without_code_basis_leaves_the_code_figure_out_and_says_so(one_bridge, tmp_path, capsys):
    folder = tmp_path / "old"
    folder.mkdir()
    (folder / "summary.csv").write_bytes((one_bridge / "summary.csv").read_bytes())
    assert main(["plot", str(folder)]) == 0
    assert BASIS_FILE in capsys.readouterr().out
    assert not (folder / "figures" / "fig17_codes.png").exists()


def test_a_corrupt_code_basis_file_is_an_input_error_naming_it(one_bridge, tmp_path, capsys):
    folder = tmp_path / "bad"
    folder.mkdir()
    (folder / "summary.csv").write_bytes((one_bridge / "summary.csv").read_bytes())
    (folder / BASIS_FILE).write_text(json.dumps({"bases": [{"span_m": 20.0}]}))
    assert main(["plot", str(folder)]) == 2
    err = capsys.readouterr().err
    assert BASIS_FILE in err and "Traceback" not in err


def test_two_spans_give_per_bridge_rows_where_the_codes_differ_and_one_where_they_agree(tmp_path):
    out = run(tmp_path, "truck-3d-table4", '"bridge.spans_m" = [[20.0], [30.0]]')
    bases = read_bases(out)
    assert [b["span_m"] for b in bases] == [20.0, 30.0] and [b["conditions"] for b in bases] == [[0], [1]]
    assert bases[1]["frequency_hz"] == pytest.approx(beam_f1_hz(30.0), rel=2e-3)
    rows, note = code_rows(bases)
    values = {r.code: r.value for r in rows}
    b20 = f"L 20 m, f1 {bases[0]['frequency_hz']:.3g} Hz, 2 axles"
    b30 = f"L 30 m, f1 {bases[1]['frequency_hz']:.3g} Hz, 2 axles"
    jra = {code: v for code, v in values.items() if code.startswith("JRA")}
    jra_20, jra_30 = f"JRA SHB (Japan), steel ({b20})", f"JRA SHB (Japan), steel ({b30})"
    assert jra == {jra_20: japan_jra(20.0), jra_30: japan_jra(30.0)}
    assert values["OHBDC 1991 (Canada)"] == ohbdc_1991(2)  # the same for both: one row
    assert [c for c in values if c.startswith("EN 1991-2")] == [  # the paper's reading, for the 30 m span only
        f"EN 1991-2, shear (paper, 30 m) ({b30})",
        f"EN 1991-2, moment (paper, 30 m) ({b30})",
    ]
    assert "per bridge" in note


@pytest.mark.slow
def test_paper_girder_basis_is_30m_and_its_first_vertical_bending_near_the_papers_4p84hz():
    basis = bridge_basis(case("paper").replace({"bridge.h_m": 1.0}))
    assert basis["span_m"] == 30.0 and basis["axles"] == 2
    assert basis["mode"] == "mode 1, 1st symmetric vertical bending"
    assert basis["frequency_hz"] == pytest.approx(4.84, rel=0.02)  # h = 1 m: 4.89 Hz (4.85 at the paper's 0.5 m)
    paper = {r.code: r.value for r in design_code_table()}
    ours = {r.code: r.value for r in design_code_table(basis["span_m"], basis["frequency_hz"], basis["axles"])}
    assert ours.keys() == paper.keys()
    assert ours["JTG D60-2015 (China)"] == pytest.approx(paper["JTG D60-2015 (China)"], abs=0.002)
