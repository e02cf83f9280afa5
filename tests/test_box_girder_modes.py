"""The paper's girder as a shell model: Table 3, beam-theory cross-checks, variants.

Paper (Chen et al. 2025) Table 3, ANSYS SHELL181 at 0.5 m: 4.84 Hz 1st symmetric
vertical bending, 12.92 Hz 1st antisymmetric vertical bending, 12.94 Hz
bending-torsion coupling. Here: the preset at its default mesh (h = 0.5 m).
"""

from __future__ import annotations

import numpy as np
import pytest

from tivbi.mesh import beam_properties, timoshenko_frequencies_hz, timoshenko_midspan_deflection
from tivbi.modal import midspan_deflection, modal_table
from tivbi.presets import Stiffeners, build_bridge

SPAN = 30.0
LOAD = 1.0e5  # N


class Solved:
    def __init__(self, variant: str, k: int):
        self.bridge = build_bridge("paper", h=0.5, variant=variant)
        self.table = modal_table(self.bridge.model, k)
        self.f = self.table.frequencies_hz
        self.kinds = self.table.kinds


@pytest.fixture(scope="module")
def corrugated():
    return Solved("corrugated", 6)


@pytest.fixture(scope="module")
def flat_web():
    return Solved("flat-web", 6)


@pytest.fixture(scope="module")
def steel_bottom():
    return Solved("steel-bottom", 6)


def beam_estimate_hz(girder, n_modes=2):
    """Timoshenko f_n with the diaphragms' modal mass: each diaphragm mass M_d at
    x_d adds 2 M_d sin^2(n pi x_d / L) / L to the mass per length of mode n
    (Rayleigh, sine mode shapes; support diaphragms add nothing)."""
    p = beam_properties(girder)
    x = girder.diaphragm_x
    t = np.where(girder.is_support_x(x), girder.support_diaphragm_thickness, girder.diaphragm_thickness)
    m_d = p.diaphragm_mass * t / t.sum()
    out = []
    for n in range(1, n_modes + 1):
        added = 2.0 * np.sum(m_d * np.sin(n * np.pi * x / SPAN) ** 2) / SPAN
        q = type(p)(**{**p.__dict__, "mass_per_length": p.mass_per_length + added})
        out.append(timoshenko_frequencies_hz(q, SPAN, n)[n - 1])
    return np.array(out)


# ---- Table 3 -------------------------------------------------------------------------


def test_table3_mode1_symmetric_vertical_bending_within_3pct_of_4p84hz(corrugated):
    k = corrugated.kinds[0]
    assert (k.kind, k.symmetry, k.half_waves) == ("vertical bending", "symmetric", 1)
    assert k.label == "1st symmetric vertical bending"
    assert corrugated.f[0] == pytest.approx(4.84, rel=0.03)
    assert corrugated.f[0] == pytest.approx(4.851, abs=0.005)  # measured at calibration


def test_table3_mode2_antisymmetric_vertical_bending_within_8pct_of_12p92hz(corrugated):
    k = corrugated.kinds[1]
    assert (k.kind, k.symmetry, k.half_waves) == ("vertical bending", "antisymmetric", 2)
    assert k.label == "1st antisymmetric vertical bending"
    assert corrugated.f[1] == pytest.approx(12.92, rel=0.08)
    assert corrugated.f[1] == pytest.approx(12.561, abs=0.01)


def test_table3_mode3_first_torsion_the_papers_bending_torsion_within_8pct_of_12p94hz(corrugated):
    # the section rotates rigidly (torsion share >= 90 %), symmetric about mid-span,
    # coupled with a little lateral bending: what the paper calls bending-torsion
    k = corrugated.kinds[2]
    assert k.kind in ("torsion", "bending-torsion") and k.symmetry == "symmetric" and k.half_waves == 1
    assert k.shares["torsion"] >= 0.9 and 0.0 < k.shares["lateral"] <= 0.05
    assert corrugated.f[2] == pytest.approx(12.94, rel=0.08)
    assert corrugated.f[2] == pytest.approx(12.963, abs=0.01)
    assert corrugated.f[1] < corrugated.f[2]  # the paper's order


def test_effective_mass_of_mode1_within_5pct_of_sine_beam_with_diaphragms(corrugated):
    g, t = corrugated.bridge.girder, corrugated.table
    p = beam_properties(g)
    x = g.diaphragm_x
    th = np.where(g.is_support_x(x), g.support_diaphragm_thickness, g.diaphragm_thickness)
    m_d = p.diaphragm_mass * th / th.sum()
    phi = np.sin(np.pi * x / SPAN)
    gamma = 2 * p.mass_per_length * SPAN / np.pi + np.sum(m_d * phi)
    modal_mass = p.mass_per_length * SPAN / 2 + np.sum(m_d * phi**2)
    fraction = gamma**2 / modal_mass / t.reference_mass[2]  # 0.742 by hand
    assert t.effective_mass_fraction[0, 2] == pytest.approx(fraction, rel=0.05)
    # total mass = the lumped masses; every column of fractions sums to <= 1
    lumped = corrugated.bridge.model.mass(lumped=True).diagonal().reshape(-1, 6)[:, 0].sum()
    assert t.reference_mass[:3] == pytest.approx([lumped] * 3, rel=1e-9)
    assert (t.effective_mass_fraction.sum(axis=0) <= 1.0 + 1e-9).all()
    # torsion: rotation about x dominates mode 3, vertical translation mode 1
    assert np.argmax(t.effective_mass_fraction[:, 3]) == 2 and t.effective_mass_fraction[2, 3] > 0.7


# ---- beam theory -----------------------------------------------------------------------


def test_timoshenko_f1_f2_within_10pct_of_shell_model(corrugated):
    beam = beam_estimate_hz(corrugated.bridge.girder)
    np.testing.assert_allclose(corrugated.f[:2], beam, rtol=0.10)
    np.testing.assert_allclose(beam, [4.93, 13.29], atol=0.01)  # hand values of the estimate


def test_midspan_web_load_deflection_within_10pct_of_timoshenko(corrugated):
    shell = midspan_deflection(corrugated.bridge.model, SPAN / 2, LOAD)
    beam = timoshenko_midspan_deflection(beam_properties(corrugated.bridge.girder), SPAN, LOAD)
    assert shell == pytest.approx(beam, rel=0.10)
    assert shell == pytest.approx(0.624e-3, rel=0.01)  # measured, m


def test_flat_web_has_higher_f2_over_f1_than_corrugated_as_the_beam_estimate(corrugated, flat_web):
    assert [k.label for k in flat_web.kinds[:2]] == [
        "1st symmetric vertical bending",
        "1st antisymmetric vertical bending",
    ]
    shell_gain = (flat_web.f[1] / flat_web.f[0]) / (corrugated.f[1] / corrugated.f[0]) - 1.0
    b_flat, b_corr = beam_estimate_hz(flat_web.bridge.girder), beam_estimate_hz(corrugated.bridge.girder)
    beam_gain = (b_flat[1] / b_flat[0]) / (b_corr[1] / b_corr[0]) - 1.0
    assert shell_gain > 0.0
    assert shell_gain == pytest.approx(beam_gain, abs=0.01)  # within 1 percentage point
    # and its webs shorten the deflection (paper: 4.2 % less dynamic deflection)
    ratio = midspan_deflection(flat_web.bridge.model, SPAN / 2, LOAD) / midspan_deflection(
        corrugated.bridge.model, SPAN / 2, LOAD
    )
    assert ratio == pytest.approx(0.950, abs=0.01)


# ---- variants ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["flat_web", "steel_bottom"])
def test_stiffened_variants_first_four_modes_are_global(name, request):
    v = request.getfixturevalue(name)
    kinds = [k.kind for k in v.kinds[:4]]
    assert not any(k.startswith("local") for k in kinds), kinds
    assert {"vertical bending", "torsion", "lateral bending"} == set(kinds)


def test_steel_bottom_midspan_deflection_within_2pct_of_corrugated(corrugated, steel_bottom):
    # the paper's equivalence: equal mid-span static deflection (20 mm plate, 2.6 m, ribs)
    ratio = midspan_deflection(steel_bottom.bridge.model, SPAN / 2, LOAD) / midspan_deflection(
        corrugated.bridge.model, SPAN / 2, LOAD
    )
    assert ratio == pytest.approx(1.0, abs=0.02)
    assert steel_bottom.bridge.girder.height == 2.6
    assert steel_bottom.bridge.mesh.sections["bottom_slab"].t == 0.020


def test_unstiffened_steel_bottom_plate_has_a_local_mode_below_the_girders_first():
    b = build_bridge("paper", h=1.0, variant="steel-bottom", stiffeners=Stiffeners())
    t = modal_table(b.model, 1)
    assert t.kinds[0].kind == "local bottom" and t.frequencies_hz[0] < 4.0
