"""The paper's box girder with the Table 4 truck: the three integrators against
each other (the same shell model, lumped mass, the same vehicle and road), and
the deck contact on the shell deck.

The coupled runs on the girder at h = 0.5 m (2 to 6 min on 2 cores) are marked slow; the
same comparisons of the integrators on beams run by default (test_vbi.py)."""

import numpy as np
import pytest

from tivbi import presets
from tivbi.pipeline import bridge_of, simulate_case
from tivbi.vbi import DeckSurface


@pytest.fixture(scope="module")
def runs():
    case = presets.case(
        "paper",
        h=0.5,
        speed_kmh=60,
        grade="B",
        tracks="3d",
        seed=1,
        fields={"analysis.mass": "lumped", "analysis.approach_m": 3.0},
    )
    return {m: simulate_case(case, m) for m in ("modal", "implicit", "explicit")}


@pytest.mark.slow
def test_box_girder_modal_implicit_explicit_peak_midspan_deflection_agree_within_2pct(runs):
    peaks = {m: r.midspan_deflection_m.max() for m, r in runs.items()}
    assert peaks["modal"] == pytest.approx(peaks["implicit"], rel=0.02)
    assert peaks["explicit"] == pytest.approx(peaks["implicit"], rel=0.02)
    assert peaks["explicit"] == pytest.approx(peaks["modal"], rel=0.02)


@pytest.mark.slow
def test_stress_peaks_of_every_monitoring_point_explicit_vs_implicit_within_3pct(runs):
    explicit, implicit = _stress_peaks(runs["explicit"]), _stress_peaks(runs["implicit"])
    assert len(explicit) == 5 and explicit.keys() == implicit.keys()
    for name in explicit:
        assert explicit[name] == pytest.approx(implicit[name], rel=0.03), name


@pytest.mark.slow
def test_box_girder_implicit_vs_modal_midspan_history_within_3pct_rms(runs):
    a, b = runs["modal"].midspan_deflection_m, runs["implicit"].midspan_deflection_m
    assert np.sqrt(np.mean((a - b) ** 2)) < 0.03 * np.sqrt(np.mean(b**2))


@pytest.mark.slow
def test_box_girder_static_reference_is_the_same_for_every_method_and_near_the_dynamic_record(runs):
    modal, implicit, expl = (runs[m].static_midspan_deflection_m for m in ("modal", "implicit", "explicit"))
    np.testing.assert_allclose(modal, implicit, rtol=0, atol=1e-12 * implicit.max())  # same time grid
    assert expl.max() == pytest.approx(implicit.max(), rel=1e-4)  # finer grid samples the peak a bit differently
    assert 0.8 * implicit.max() < runs["implicit"].midspan_deflection_m.max() < 1.3 * implicit.max()


def test_shell_deck_deflection_is_continuous_on_and_between_node_lines():
    case = presets.case("paper", h=0.5)
    b = bridge_of(case.bridge)
    model, deck = b.model, b.deck
    top = np.flatnonzero(np.array(model.shells.tags) == "top")
    node_y = np.unique(np.round(model.nodes[model.shells.connectivity[top]].reshape(-1, 3)[:, 1], 9))
    loads = np.zeros((model.n_nodes, 6))
    mid = np.argmin(np.abs(model.nodes[:, 0] - 15.0) + np.abs(model.nodes[:, 1]) + np.abs(model.nodes[:, 2]))
    loads[mid, 2] = -1.0e5
    u = model.solve_static(loads).ravel()
    x = np.linspace(0.5, 29.5, 5801)  # 5 mm apart: many samples fall on element edges
    for y in (node_y[len(node_y) // 2 + 1], 0.5 * (node_y[len(node_y) // 2 + 1] + node_y[len(node_y) // 2 + 2])):
        w = deck.points(x, np.full_like(x, y)).deflection(u)
        assert deck.points(x, np.full_like(x, y)).on_deck.all()
        steps = np.abs(np.diff(w))
        # a jump at an edge would stand out; a C0 field's steps scale with the spacing
        assert steps.max() < 5.0 * np.percentile(steps, 90) + 1e-12


@pytest.mark.slow
def test_contact_forces_have_no_jumps_as_wheels_cross_element_edges(runs):
    f = runs["implicit"].contact_forces_n
    on = runs["implicit"].wheel_x_m
    inside = (on > 0.5) & (on < 29.5)
    df = np.abs(np.diff(f, axis=0))
    for w in range(f.shape[1]):
        sel = inside[1:, w] & inside[:-1, w]
        assert df[sel, w].max() < 5.0 * np.percentile(df[sel, w], 95)


def test_deck_surface_rejects_models_without_deck():
    from tivbi.fem import Model, ShellSection

    m = Model(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]))
    m.add_shells([[0, 1, 2, 3]], ShellSection(E=1e9, nu=0.3, t=0.1, rho=1.0), tag="web")
    with pytest.raises(ValueError, match="tag the deck"):
        DeckSurface(m)


@pytest.fixture(scope="module")
def default_runs():
    """The default (undamped) paper case on the test mesh, modal and implicit. The
    tyres' 0.2 m contact length keeps the wheel loads smooth as they cross element
    edges; with point contacts the implicit bottom-fibre stress carries 4-5 % of
    200-2000 Hz vibration of the mesh's highest modes, which the modal method
    leaves out above its cut-off (docs/stresses.md)."""
    case = presets.case("paper", h=0.5, fields={"analysis.approach_m": 3.0})
    assert case.vehicles[0].contact_length_m == 0.2 and case.analysis.damping_ratio == 0.0
    return {m: simulate_case(case, m) for m in ("modal", "implicit")}


def _stress_peaks(result):
    return {m.case.name: np.abs(result.stresses[:, j]).max() for j, m in enumerate(result.monitors)}


@pytest.mark.slow
def test_default_case_modal_vs_implicit_peak_midspan_deflection_within_1pct(default_runs):
    """The default case (modal with the static correction against the full-order
    implicit method): mid-span dynamic and static peaks agree within 1 %."""
    modal, implicit = default_runs["modal"], default_runs["implicit"]
    assert modal.midspan_deflection_m.max() == pytest.approx(implicit.midspan_deflection_m.max(), rel=0.01)
    assert modal.static_midspan_deflection_m.max() == pytest.approx(
        implicit.static_midspan_deflection_m.max(), rel=0.01
    )


@pytest.mark.slow
def test_stress_peaks_of_every_monitoring_point_modal_vs_implicit_within_2pct(default_runs):
    modal, implicit = (_stress_peaks(default_runs[m]) for m in ("modal", "implicit"))
    assert len(modal) == 5 and modal.keys() == implicit.keys()
    for name in modal:
        assert modal[name] == pytest.approx(implicit[name], rel=0.02), name
    modal, implicit = default_runs["modal"], default_runs["implicit"]
    np.testing.assert_allclose(
        modal.static_stresses, implicit.static_stresses, rtol=0, atol=1e-9 * np.abs(implicit.static_stresses).max()
    )
