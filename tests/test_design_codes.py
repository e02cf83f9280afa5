"""Design-code impact factors (paper §4.5, Fig. 17) vs hand-computed values.

The paper's bridge: span 30 m (98.43 ft), first vertical bending frequency
4.84 Hz (paper Table 3), two-axle truck (paper Table 4). The paper quotes 0.26
(JTG D60) and 0.25 (Japan), "close to 0.3" for the US, Canadian and German
codes, and 0.2 / 0.4 (shear / moment) for EN 1991-2.
"""

from __future__ import annotations

import math

import pytest

from tivbi.cli import build_parser, main
from tivbi.errors import InputError
from tivbi.response import (
    aashto_lrfd_2012,
    aashto_standard,
    design_code_table,
    din_1072,
    en_1991_2_as_quoted,
    japan_jra,
    jtg_d60_2015,
    ohbdc_1991,
)
from tivbi.response.codes import run_cli


def test_jtg_d60_at_4p84hz_is_0p1767_ln_f_minus_0p0157_equal_0p263():
    hand = 0.1767 * math.log(4.84) - 0.0157  # 0.1767 * 1.57691 - 0.0157
    assert jtg_d60_2015(4.84) == pytest.approx(hand, rel=1e-12)
    assert jtg_d60_2015(4.84) == pytest.approx(0.2629, abs=5e-5)
    assert round(jtg_d60_2015(4.84), 2) == 0.26  # the paper's value


@pytest.mark.parametrize(
    "frequency_hz,expected",
    [
        (0.5, 0.05),
        (1.4999, 0.05),  # f < 1.5 Hz
        (1.5, 0.1767 * math.log(1.5) - 0.0157),  # 0.05595 at the lower end of the formula
        (14.0, 0.1767 * math.log(14.0) - 0.0157),  # 0.45058 at the upper end
        (14.0001, 0.45),
        (40.0, 0.45),  # f > 14 Hz
    ],
)
def test_jtg_d60_range_boundaries_at_1p5_and_14hz(frequency_hz, expected):
    assert jtg_d60_2015(frequency_hz) == pytest.approx(expected, rel=1e-12)


def test_japan_jra_steel_at_30m_is_20_over_80_equal_0p25_and_concrete_lane_load_variants():
    assert japan_jra(30.0) == pytest.approx(20.0 / 80.0, rel=1e-15)
    assert japan_jra(30.0, "rc", "T") == pytest.approx(0.25, rel=1e-15)
    assert japan_jra(30.0, "rc", "L") == pytest.approx(7.0 / 50.0, rel=1e-15)
    assert japan_jra(30.0, "pc", "L") == pytest.approx(10.0 / 55.0, rel=1e-15)


def test_aashto_lrfd_table_3_6_2_1_1_values_0p33_0p15_0p75():
    assert (aashto_lrfd_2012(), aashto_lrfd_2012("fatigue"), aashto_lrfd_2012("deck-joints")) == (0.33, 0.15, 0.75)


def test_aashto_standard_at_30m_is_50_over_98p43_plus_125_equal_0p224():
    span_ft = 30.0 / 0.3048  # 98.425 ft
    assert aashto_standard(30.0) == pytest.approx(50.0 / (span_ft + 125.0), rel=1e-12)
    assert aashto_standard(30.0) == pytest.approx(0.2238, abs=5e-5)


def test_aashto_standard_capped_at_0p30_below_41p67ft():
    boundary_m = (50.0 / 0.30 - 125.0) * 0.3048  # 41.667 ft = 12.70 m
    assert aashto_standard(boundary_m) == pytest.approx(0.30, rel=1e-12)
    assert aashto_standard(0.99 * boundary_m) == 0.30
    assert aashto_standard(10.0) == 0.30  # 50 / (32.8 + 125) = 0.317 uncapped
    assert aashto_standard(1.01 * boundary_m) < 0.30


@pytest.mark.parametrize("axles,expected", [(1, 0.40), (2, 0.30), (3, 0.25), (6, 0.25)])
def test_ohbdc_1991_dynamic_load_allowance_by_axle_count(axles, expected):
    assert ohbdc_1991(axles) == expected


@pytest.mark.parametrize("span_m,expected", [(10.0, 0.32), (30.0, 0.16), (50.0, 0.0), (80.0, 0.0)])
def test_din_1072_is_0p4_minus_0p008_span_floored_at_zero_from_50m(span_m, expected):
    assert din_1072(span_m) == pytest.approx(expected, abs=1e-12)


def test_en_1991_2_values_as_the_paper_quotes_them():
    assert (en_1991_2_as_quoted("shear"), en_1991_2_as_quoted("moment")) == (0.2, 0.4)


def test_design_code_table_for_the_paper_bridge_matches_hand_values():
    rows = design_code_table(30.0, 4.84, 2)
    assert rows == design_code_table()  # defaults are the paper's bridge
    values = {row.code: row.value for row in rows}
    hand = {
        "JTG D60-2015 (China)": 0.1767 * math.log(4.84) - 0.0157,
        "JRA SHB (Japan), steel": 0.25,
        "AASHTO LRFD 2012 (USA)": 0.33,
        "AASHTO LRFD 2012, fatigue": 0.15,
        "AASHTO Standard 2002 (USA)": 50.0 / (30.0 / 0.3048 + 125.0),
        "OHBDC 1991 (Canada)": 0.30,
        "DIN 1072:1985 (Germany)": 0.16,
        "EN 1991-2, shear (paper, 30 m)": 0.2,
        "EN 1991-2, moment (paper, 30 m)": 0.4,
    }
    assert list(values) == list(hand)
    for code, value in hand.items():
        assert values[code] == pytest.approx(value, rel=1e-12), code
    for code, clause, value in rows:  # plain (code, clause, value) tuples
        assert code and clause and 0.0 <= value <= 1.0


def test_en_1991_2_rows_only_for_a_30m_span_the_papers_reading_is_never_claimed_for_another_bridge(capsys):
    en = [r.code for r in design_code_table(30.0, 3.0, 3) if r.code.startswith("EN 1991-2")]
    assert en == ["EN 1991-2, shear (paper, 30 m)", "EN 1991-2, moment (paper, 30 m)"]  # any bridge of 30 m
    for span_m in (20.0, 29.0, 32.0, 60.0):
        rows = design_code_table(span_m, 4.84, 2)
        assert [r.code for r in rows] == [r.code for r in design_code_table()][:7], span_m
    assert main(["codes", "--span-m", "32"]) == 0
    out = capsys.readouterr().out
    assert "EN 1991-2: the paper's 0.2 shear / 0.4 moment are its reading for a 30 m span; not shown" in out


@pytest.mark.parametrize(
    "call,message",
    [
        (lambda: jtg_d60_2015(0.0), r"frequency_hz = 0.0: must be a finite number > 0, in Hz"),
        (lambda: jtg_d60_2015(float("nan")), r"frequency_hz = nan: must be a finite number > 0, in Hz"),
        (lambda: japan_jra(-30.0), r"span_m = -30.0: must be a finite number > 0, in m"),
        (lambda: japan_jra(30.0, "timber"), r"bridge_type = 'timber': must be one of steel, rc, pc"),
        (lambda: japan_jra(30.0, "rc", "X"), r"load = 'X': must be one of T, L"),
        (lambda: aashto_lrfd_2012("bearings"), r"case = 'bearings': must be one of deck-joints, fatigue, other"),
        (lambda: aashto_standard(float("inf")), r"span_m = inf: must be a finite number > 0, in m"),
        (lambda: ohbdc_1991(0), r"axles = 0: must be a whole number of axles >= 1"),
        (lambda: ohbdc_1991(2.5), r"axles = 2.5: must be a whole number of axles >= 1"),
        (lambda: ohbdc_1991(True), r"axles = True: must be a whole number of axles >= 1"),
        (lambda: din_1072("thirty"), r"span_m = 'thirty': must be a finite number > 0, in m"),
        (lambda: en_1991_2_as_quoted("torsion"), r"effect = 'torsion': must be one of shear, moment"),
    ],
)
def test_bad_code_inputs_raise_value_error_naming_field_value_and_accepted(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_tivbi_codes_prints_the_paper_bridge_table(capsys):
    assert main(["codes"]) == 0
    out = capsys.readouterr().out
    assert "span 30 m (98.4 ft), first frequency 4.84 Hz, 2 axles" in out
    for code, clause, value in design_code_table():
        line = next(li for li in out.splitlines() if li.strip().startswith(code))
        assert clause in line and line.rstrip().endswith(f"{value:.3f}")
    assert "0.263" in out and "0.250" in out


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--span-m", "-1"], "--span-m = '-1': must be a span length in m, > 0"),
        (["--frequency-hz", "abc"], "--frequency-hz = 'abc': must be a frequency in Hz, > 0"),
        (["--axles", "2.5"], "--axles = '2.5': must be a whole number of axles >= 1"),
        (["--axles", "0"], "--axles = '0': must be a whole number of axles >= 1"),
    ],
)
def test_tivbi_codes_bad_input_exits_2_naming_option_value_and_range(argv, message, capsys):
    assert main(["codes", *argv]) == 2
    assert message in capsys.readouterr().err
    with pytest.raises(InputError, match="must be"):
        run_cli(build_parser().parse_args(["codes", *argv]))
