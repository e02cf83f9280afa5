"""Rainflow counting (ASTM E1049-85), EN 1993-1-9 S-N curves and Miner damage against hand counts.

Stresses are in Pa; MPa = 1e6 Pa. Counting rule (ASTM E1049-85 §5.4.4, three-point): read
reversals one by one onto a stack; X is the range of the last two points, Y the range before
it. While the stack has >= 3 points and X >= Y: if Y contains the starting point S, count Y as
a half cycle and drop its first point (the next point becomes S); otherwise count Y as one
cycle and drop both its points. At the end every remaining range is a half cycle.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from tivbi.errors import InputError
from tivbi.response import (
    DETAIL_CATEGORIES_MPA,
    Cycles,
    DetailCategory,
    FatigueReport,
    endurance_cycles,
    fatigue_report,
    gamma_mf,
    miner_damage,
    rainflow_cycles,
)

MPA = 1e6


def _as_rows(cycles: Cycles):
    """(range MPa, mean MPa, count) rows, sorted, for order-free comparison."""
    return sorted(zip((cycles.ranges_pa / MPA).tolist(), (cycles.means_pa / MPA).tolist(), cycles.counts.tolist()))


# History H1 = [0, 100, 20, 60, -50, 80, 0] MPa, counted by hand:
#   stack [0, 100]
#   +20   [0, 100, 20]          X = 80,  Y = 100: X < Y
#   +60   [0, 100, 20, 60]      X = 40,  Y = 80:  X < Y
#   -50   [0, 100, 20, 60, -50] X = 110, Y = 40 (20-60, no S): one cycle, range 40, mean 40; drop 20, 60
#         [0, 100, -50]         X = 150, Y = 100 (0-100, holds S): half cycle, range 100, mean 50; drop 0
#   +80   [100, -50, 80]        X = 130, Y = 150: X < Y
#   0     [100, -50, 80, 0]     X = 80,  Y = 130: X < Y
#   end: half cycles 100 -> -50 (range 150, mean 25), -50 -> 80 (130, mean 15), 80 -> 0 (80, mean 40)
H1_MPA = [0.0, 100.0, 20.0, 60.0, -50.0, 80.0, 0.0]
H1_ROWS = sorted([(40.0, 40.0, 1.0), (100.0, 50.0, 0.5), (150.0, 25.0, 0.5), (130.0, 15.0, 0.5), (80.0, 40.0, 0.5)])

# History H2 = ASTM E1049-85's rainflow example [-2, 1, -3, 5, -1, 3, -4, 4, -2] x 10 MPa, by hand (units of 10 MPa):
#   [-2, 1, -3]       X = 4, Y = 3 (holds S): half, range 3, mean -0.5; drop -2 (S = 1)
#   [1, -3, 5]        X = 8, Y = 4 (holds S): half, range 4, mean -1;   drop 1  (S = -3)
#   [-3, 5, -1]       X = 6 < Y = 8
#   [-3, 5, -1, 3]    X = 4 < Y = 6
#   [.., -1, 3, -4]   X = 7, Y = 4 (-1-3, no S): one cycle, range 4, mean 1; drop -1, 3
#   [-3, 5, -4]       X = 9, Y = 8 (holds S): half, range 8, mean 1; drop -3 (S = 5)
#   [5, -4, 4]        X = 8 < Y = 9;  [5, -4, 4, -2]  X = 6 < Y = 8
#   end: halves 9 (mean 0.5), 8 (mean 0), 6 (mean 1)
# Totals 3: 0.5, 4: 1.5, 6: 0.5, 8: 1.0, 9: 0.5 cycles, ASTM's tabulated result.
H2_MPA = [10.0 * v for v in (-2, 1, -3, 5, -1, 3, -4, 4, -2)]
H2_ROWS = sorted(
    [
        (30.0, -5.0, 0.5),
        (40.0, -10.0, 0.5),
        (40.0, 10.0, 1.0),
        (80.0, 10.0, 0.5),
        (90.0, 5.0, 0.5),
        (80.0, 0.0, 0.5),
        (60.0, 10.0, 0.5),
    ]
)


@pytest.mark.parametrize("history_mpa, rows", [(H1_MPA, H1_ROWS), (H2_MPA, H2_ROWS)], ids=["H1", "ASTM-example"])
def test_rainflow_matches_hand_count_exactly(history_mpa, rows):
    cycles = rainflow_cycles(np.array(history_mpa) * MPA)
    assert _as_rows(cycles) == rows
    assert cycles.total == sum(r[2] for r in rows)


def test_rainflow_astm_example_totals_per_range():
    cycles = rainflow_cycles(np.array(H2_MPA) * MPA)
    totals = {}
    for r, c in zip(cycles.ranges_pa / MPA, cycles.counts):
        totals[r] = totals.get(r, 0.0) + c
    assert totals == {30.0: 0.5, 40.0: 1.5, 60.0: 0.5, 80.0: 1.0, 90.0: 0.5}


def test_rainflow_plateaus_and_flat_history():
    # interior plateaus are not reversals: [0, 50, 50, 0] is 0 -> 50 -> 0, two half cycles of 50 MPa
    assert _as_rows(rainflow_cycles(np.array([0.0, 50.0, 50.0, 0.0]) * MPA)) == [(50.0, 25.0, 0.5), (50.0, 25.0, 0.5)]
    flat = rainflow_cycles(np.full(5, 3.0 * MPA))
    assert flat.ranges_pa.size == 0 and flat.total == 0.0


def test_rainflow_missing_package_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "rainflow", None)  # makes `import rainflow` raise ImportError
    with pytest.raises(ModuleNotFoundError, match=r"rainflow.*pip install 'rainflow>=3.2'"):
        rainflow_cycles([0.0, 1.0, 0.0])


@pytest.mark.parametrize(
    "bad, message",
    [
        ([1.0], r"stress_pa: shape \(1,\)"),
        ([[0.0, 1.0], [2.0, 3.0]], r"stress_pa: shape \(2, 2\)"),
        ([0.0, math.nan, 1.0], r"stress_pa\[1\] = nan"),
        ("abc", r"stress_pa = 'abc'"),
    ],
)
def test_rainflow_rejects_bad_histories(bad, message):
    with pytest.raises(InputError, match=message):
        rainflow_cycles(bad)


# Category 71, gamma_Ff = gamma_Mf = 1: Delta_sigma_C = 71 MPa,
#   Delta_sigma_D = (2/5)^(1/3) 71 = 52.313247 MPa, Delta_sigma_L = (5/100)^(1/5) Delta_sigma_D = 28.734635 MPa.
#   1.0 x 100 MPa (>= D, m = 3): N = 2e6 (71/100)^3     = 715 822     -> 1.0 / N = 1.3969953e-6
#   0.5 x  80 MPa (>= D, m = 3): N = 2e6 (71/80)^3      = 1 398 074   -> 0.5 / N = 3.5763081e-7
#   1.0 x  40 MPa (L..D, m = 5): N = 5e6 (52.3132/40)^5 = 1.9130e7    -> 1.0 / N = 5.2272294e-8
#   0.5 x  30 MPa (L..D, m = 5): N = 5e6 (52.3132/30)^5 = 8.0616e7    -> 0.5 / N = 6.2022301e-9
#   1.0 x  20 MPa (< L):         no damage
#   D = 1.8131007e-6 (551 541 such blocks to failure)
HAND_CYCLES = Cycles(
    ranges_pa=np.array([100.0, 80.0, 40.0, 30.0, 20.0]) * MPA,
    means_pa=np.zeros(5),
    counts=np.array([1.0, 0.5, 1.0, 0.5, 1.0]),
)


def test_miner_damage_hand_computed_category_71_no_partial_factors():
    d_c = 71.0
    d_d = (2.0 / 5.0) ** (1.0 / 3.0) * d_c
    expected = (
        1.0 / (2e6 * (d_c / 100.0) ** 3)
        + 0.5 / (2e6 * (d_c / 80.0) ** 3)
        + 1.0 / (5e6 * (d_d / 40.0) ** 5)
        + 0.5 / (5e6 * (d_d / 30.0) ** 5)
    )
    assert expected == pytest.approx(1.8131006738e-6, rel=1e-10)
    assert miner_damage(HAND_CYCLES, DetailCategory(71), gamma_ff=1.0, gamma_mf=1.0) == pytest.approx(
        expected, rel=1e-12
    )
    assert miner_damage(HAND_CYCLES, 71, gamma_mf=1.0) == pytest.approx(expected, rel=1e-12)


# gamma_Ff = 1.1, gamma_Mf = 1.35: ranges become 110, 88, 44, 33, 22 MPa against
#   C = 71/1.35 = 52.592593, D = 52.313247/1.35 = 38.750554, L = 28.734635/1.35 = 21.284915 MPa:
#   110, 88, 44 (>= D, m = 3): 1/(2e6 (C/110)^3) + 0.5/(2e6 (C/88)^3) + 1/(2e6 (C/44)^3)
#                            = 4.5748232e-6 + 1.1711548e-6 + 2.9278869e-7
#   33, 22 (L..D, m = 5):      0.5/(5e6 (D/33)^5) + 1/(5e6 (D/22)^5) = 4.4789905e-8 + 1.1796518e-8
#   (the 40 MPa cycle moved to the m = 3 branch, the 20 MPa one above the cut-off)
#   D = 6.0953531e-6
def test_miner_damage_hand_computed_with_partial_factors():
    c = 71.0 / 1.35
    d = (2.0 / 5.0) ** (1.0 / 3.0) * 71.0 / 1.35
    expected = (
        1.0 / (2e6 * (c / 110.0) ** 3)
        + 0.5 / (2e6 * (c / 88.0) ** 3)
        + 1.0 / (2e6 * (c / 44.0) ** 3)
        + 0.5 / (5e6 * (d / 33.0) ** 5)
        + 1.0 / (5e6 * (d / 22.0) ** 5)
    )
    assert expected == pytest.approx(6.0953531074e-6, rel=1e-10)
    assert miner_damage(HAND_CYCLES, DetailCategory(71), gamma_ff=1.1, gamma_mf=1.35) == pytest.approx(
        expected, rel=1e-12
    )
    # gamma_Mf defaults to 1.35, gamma_Ff to 1.0
    assert miner_damage(HAND_CYCLES, 71, gamma_ff=1.1) == pytest.approx(expected, rel=1e-12)


def test_sn_curve_knees_and_cut_off():
    cat = DetailCategory(90)
    assert cat.delta_sigma_d_pa / cat.delta_sigma_c_pa == pytest.approx(0.737, abs=5e-4)  # EN 1993-1-9 Fig. 7.1
    assert cat.delta_sigma_l_pa / cat.delta_sigma_d_pa == pytest.approx(0.549, abs=5e-4)
    f = dict(gamma_ff=1.0, gamma_mf=1.0)
    assert endurance_cycles(90e6, cat, **f) == pytest.approx(2e6, rel=1e-12)
    assert endurance_cycles(cat.delta_sigma_d_pa, cat, **f) == pytest.approx(5e6, rel=1e-12)
    assert endurance_cycles(cat.delta_sigma_d_pa * (1 - 1e-12), cat, **f) == pytest.approx(5e6, rel=1e-9)
    assert endurance_cycles(cat.delta_sigma_l_pa, cat, **f) == pytest.approx(1e8, rel=1e-12)
    assert endurance_cycles(cat.delta_sigma_l_pa * (1 - 1e-9), cat, **f) == math.inf
    assert endurance_cycles(0.0, cat, **f) == math.inf
    # partial factors: gamma_Ff Delta_sigma against Delta_sigma_C / gamma_Mf
    assert endurance_cycles(90e6 / 1.35, cat) == pytest.approx(2e6, rel=1e-12)
    assert endurance_cycles(90e6 / 1.2, cat, gamma_ff=1.2, gamma_mf=1.0) == pytest.approx(2e6, rel=1e-12)
    assert endurance_cycles(180e6, cat, **f) == pytest.approx(2e6 / 8, rel=1e-12)
    n = endurance_cycles(np.array([[180e6, 90e6], [10e6, 0.0]]), cat, **f)
    assert n.shape == (2, 2) and n[0, 0] == pytest.approx(2.5e5) and np.isinf(n[1]).all()


def test_fatigue_report_spectrum_damage_and_crossings_for_hand_counted_history():
    r = fatigue_report(np.array(H1_MPA) * MPA, DetailCategory(71), gamma_mf=1.0, bin_width_mpa=10.0)
    assert isinstance(r, FatigueReport)
    # ranges 40 (1.0), 80, 100, 130, 150 (0.5 each); 150 = the last edge, in the closed last bin
    np.testing.assert_array_equal(r.bin_edges_mpa, np.arange(16) * 10.0)
    expected_counts = np.zeros(15)
    expected_counts[[4, 8, 10, 13, 14]] = [1.0, 0.5, 0.5, 0.5, 0.5]
    np.testing.assert_array_equal(r.bin_counts, expected_counts)
    # all five ranges are above Delta_sigma_D = 52.31 MPa except 40 MPa (m = 5 branch)
    d_d = (2.0 / 5.0) ** (1.0 / 3.0) * 71.0
    expected = 1.0 / (5e6 * (d_d / 40.0) ** 5) + sum(0.5 / (2e6 * (71.0 / s) ** 3) for s in (80.0, 100.0, 130.0, 150.0))
    assert r.damage_per_crossing == pytest.approx(expected, rel=1e-12)
    assert r.bin_damage.sum() == pytest.approx(expected, rel=1e-12)
    assert r.bin_damage[4] == pytest.approx(1.0 / (5e6 * (d_d / 40.0) ** 5), rel=1e-12)
    assert r.crossings_to_failure == pytest.approx(1.0 / expected, rel=1e-12)
    assert r.max_range_pa == 150.0 * MPA
    assert (r.gamma_ff, r.gamma_mf, r.category.delta_sigma_c_mpa) == (1.0, 1.0, 71.0)


def test_fatigue_report_below_cut_off_is_infinite_life():
    r = fatigue_report(np.array([0.0, 10.0, 0.0, 5.0]) * MPA, 36)  # Delta_sigma_L/1.35 = 10.7 MPa for 36
    assert r.damage_per_crossing == 0.0 and r.crossings_to_failure == math.inf
    flat = fatigue_report(np.zeros(4), 36)
    assert flat.max_range_pa == 0.0 and flat.bin_counts.tolist() == [0.0]


@pytest.mark.parametrize("bad", [72, 0, 170.0, "71", True, None, math.nan])
def test_detail_category_rejects_values_not_in_en_1993_1_9(bad):
    with pytest.raises(InputError, match=r"delta_sigma_c_mpa = .*must be one of EN 1993-1-9's 160, 140, .*, 40, 36"):
        DetailCategory(bad)


def test_detail_category_accepts_every_standard_category_as_int_or_float():
    assert DETAIL_CATEGORIES_MPA == (160, 140, 125, 112, 100, 90, 80, 71, 63, 56, 50, 45, 40, 36)
    for c in DETAIL_CATEGORIES_MPA:
        assert DetailCategory(float(c)) == DetailCategory(np.int64(c))
        assert DetailCategory(c).delta_sigma_c_pa == c * MPA


def test_gamma_mf_table_3_1_and_partial_factor_checks():
    assert gamma_mf() == 1.35
    assert gamma_mf("safe life", "low") == 1.15
    assert gamma_mf("damage tolerant", "high") == 1.15
    assert gamma_mf("Damage tolerant", "low") == 1.00
    with pytest.raises(InputError, match=r"assessment = 'fail safe': accepted damage tolerant, safe life"):
        gamma_mf("fail safe")
    with pytest.raises(InputError, match=r"gamma_mf = 0.9: must be a finite number >= 1"):
        miner_damage(HAND_CYCLES, 71, gamma_mf=0.9)
    with pytest.raises(InputError, match=r"gamma_ff = nan"):
        endurance_cycles(1e6, 71, gamma_ff=math.nan)


def test_cycles_and_ranges_input_checks():
    with pytest.raises(InputError, match=r"means_pa: 2 values; .*equal lengths"):
        Cycles([1.0], [0.0, 0.0], [1.0])
    with pytest.raises(InputError, match=r"ranges_pa\[0\] = -1.0: stress ranges must be >= 0 Pa"):
        Cycles([-1.0], [0.0], [1.0])
    with pytest.raises(InputError, match=r"counts\[0\] = 0.0: cycle counts must be > 0"):
        Cycles([1.0], [0.0], [0.0])
    with pytest.raises(InputError, match=r"range_pa\[0\] = -5.0"):
        endurance_cycles(-5.0, 71)
    with pytest.raises(InputError, match=r"cycles = list object: must be a Cycles record"):
        miner_damage([1.0, 2.0], 71)
    with pytest.raises(InputError, match=r"bin_width_mpa = 0.0"):
        fatigue_report([0.0, 1e6], 71, bin_width_mpa=0.0)
    c = rainflow_cycles([0.0, 1e6, 0.0])
    with pytest.raises(ValueError):
        c.ranges_pa[0] = 5.0  # read-only record
