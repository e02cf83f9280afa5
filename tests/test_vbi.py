"""Coupled vehicle-bridge simulation against independent references.

References: tests/reference_vbi.py (Fryba's closed form; the half car on the
beam as a modal ODE solved by solve_ivp to 1e-10) shares no code with tivbi.
"""

import numpy as np
import pytest
import reference_vbi as ref

from tivbi.pipeline import simulate_case
from tivbi.presets.beam import beam_bridge
from tivbi.presets.cases import case
from tivbi.vbi import DeckSurface

L, EI, MASS = 32.0, 3.5e10, 5.41e3
F1 = ref.first_frequency_hz(L, EI, MASS)


def moving_force_case(alpha, element_m):
    v = alpha * 2.0 * F1 * L
    return case(
        "validation-halfcar",
        vehicle="moving-force",
        speed_kmh=3.6 * v,
        fields={"analysis.free_vibration_s": 0.4, "bridge.element_m": element_m, "analysis.cutoff_hz": 200.0},
    ), v


@pytest.mark.parametrize("method,element_m", [("modal", 0.5), ("implicit", 0.5), ("explicit", 2.0)])
@pytest.mark.parametrize("alpha", [pytest.param(0.1, marks=pytest.mark.slow), 0.2, 0.5])  # 0.1: 2-6 s a method
def test_moving_force_peak_midspan_matches_fryba_closed_form_within_1pct(alpha, method, element_m):
    c, v = moving_force_case(alpha, element_m)
    r = simulate_case(c, method)
    peak_ref, _ = ref.fryba_peak_midspan(1.0e5, v, L, EI, MASS)
    assert r.midspan_deflection_m.max() == pytest.approx(peak_ref, rel=0.01)


@pytest.mark.parametrize("speed_kmh", [120, 160])
@pytest.mark.parametrize("method", ["modal", "implicit"])
def test_halfcar_midspan_history_matches_independent_modal_ode_within_1pct_of_peak(speed_kmh, method):
    reference = ref.table1_halfcar(speed_kmh)
    r = simulate_case(case("validation-halfcar", speed_kmh=speed_kmh), method)
    w = np.interp(reference["t_s"], r.t_s, r.midspan_deflection_m)
    peak = reference["midspan_deflection_m"].max()
    assert np.abs(w - reference["midspan_deflection_m"]).max() < 0.01 * peak
    # and the tyre forces (front axle) within 2 % of their peak
    f = np.interp(reference["t_s"], r.t_s, r.contact_forces_n[:, 0])
    assert np.abs(f - reference["contact_forces_n"][:, 0]).max() < 0.02 * reference["contact_forces_n"][:, 0].max()


def test_halfcar_explicit_matches_implicit_within_1pct_of_peak():
    c = case("validation-halfcar", speed_kmh=160, fields={"bridge.element_m": 1.0})
    imp = simulate_case(c, "implicit")
    exp = simulate_case(c, "explicit")
    w = np.interp(imp.t_s, exp.t_s, exp.midspan_deflection_m)
    assert np.abs(w - imp.midspan_deflection_m).max() < 0.01 * imp.midspan_deflection_m.max()


def test_crawling_halfcar_gives_static_influence_line_deflection_within_0p5pct():
    r = simulate_case(case("validation-halfcar", speed_kmh=1.0, dt_s=0.02), "modal")
    x_front = r.wheel_x_m[:, 0]
    loads = r.contact_forces_n[0]  # static wheel loads at t = 0
    exact = sum(p * ref.static_midspan_influence_m(r.wheel_x_m[:, i], L, EI) for i, p in enumerate(loads))
    assert r.midspan_deflection_m.max() == pytest.approx(exact.max(), rel=0.005)
    # the influence-surface static history is exact to the FE discretisation
    assert np.abs(r.static_midspan_deflection_m - exact).max() < 1e-3 * exact.max()
    assert x_front[-1] > L


def test_beam_deck_interpolation_is_continuous_across_element_edges():
    model = beam_bridge([L], EI, MASS, 1.0)
    deck = DeckSurface(model)
    u = model.solve_static(np.eye(6 * model.n_nodes)[6 * 16 + 2].reshape(-1, 6) * -1e5)
    x = np.linspace(0.0, L, 3201)  # nodes every 1 m, so many samples sit on nodes
    w = deck.points(x, 0.0).deflection(u.ravel())
    jumps = np.abs(np.diff(w))
    assert jumps.max() < 3.0 * np.median(jumps) + 1e-12


def test_wheel_lifts_off_a_step_and_contact_force_never_pulls(tmp_path):
    x = np.linspace(-60.0, 80.0, 14001)
    bump = np.where((x > 10.0) & (x < 10.3), 0.05, 0.0)  # a 5 cm high, 0.3 m long step
    csv = tmp_path / "bump.csv"
    np.savetxt(csv, np.c_[x, bump, bump], delimiter=",")
    base = dict(
        vehicle="quarter-car", speed_kmh=60.0, fields={"roughness.profile_csv": str(csv), "bridge.element_m": 0.5}
    )
    attached = simulate_case(case("validation-halfcar", separation=False, **base), "modal")
    assert attached.contact_forces_n.min() < -1000.0  # without separation the tyre pulls
    for method in ("modal", "implicit"):
        r = simulate_case(case("validation-halfcar", separation=True, **base), method)
        assert r.contact_forces_n.min() >= 0.0
        assert len(r.lift_offs) >= 1
        t0, wheel, x0, _ = r.lift_offs[0]
        assert 10.0 <= x0 <= 11.0
        assert r.t_s[-1] == pytest.approx(attached.t_s[-1])


def test_negative_speed_unknown_method_and_unknown_field_are_rejected_with_names():
    with pytest.raises(ValueError, match="speed_kmh"):
        case("validation-halfcar", speed_kmh=-10)
    with pytest.raises(ValueError, match="method"):
        simulate_case(case("validation-halfcar"), "rk4")
    with pytest.raises(ValueError, match="unknown field"):
        case("validation-halfcar", fields={"analysis.dt": 0.001})
    with pytest.raises(ValueError, match="starts on the deck"):
        simulate_case(case("validation-halfcar", fields={"vehicles.start_x_m": 10.0}), "modal")


def test_two_moving_forces_in_opposite_directions_superpose_exactly():
    fields = {
        "bridge.element_m": 0.5,
        "analysis.dt_s": 2e-3,
        "analysis.cutoff_hz": 100.0,
        "analysis.free_vibration_s": 2.0,
    }
    east = {"vehicle": "moving-force", "speed_kmh": 80.0, "lane_y_m": 0.0, "direction": 1, "start_x_m": -1.0}
    west = {"vehicle": "moving-force", "speed_kmh": 60.0, "lane_y_m": 0.0, "direction": -1, "start_x_m": 33.0}
    base = case("validation-halfcar", fields=fields).to_dict()
    runs = []
    for vehicles in ([east, west], [east], [west]):
        d = {**base, "vehicles": vehicles}
        from tivbi.case import Case

        runs.append(simulate_case(Case.from_dict(d), "modal"))
    both, a, b = runs
    n = min(len(a.t_s), len(b.t_s))
    total = a.midspan_deflection_m[:n] + b.midspan_deflection_m[:n]
    assert np.abs(both.midspan_deflection_m[:n] - total).max() < 1e-6 * np.abs(total).max()
    assert both.contact_forces_n.shape[1] == 2


def test_explicit_step_above_the_stable_step_is_refused_with_the_stable_step():
    from tivbi.vbi import ExplicitInstabilityError

    with pytest.raises(ExplicitInstabilityError, match="stable step"):
        simulate_case(case("validation-halfcar", dt_s=1e-3, fields={"bridge.element_m": 1.0}), "explicit")


def test_rayleigh_damping_modal_matches_implicit_and_damps_the_free_vibration():
    fields = {"bridge.element_m": 0.5, "analysis.free_vibration_s": 1.5, "analysis.cutoff_hz": 100.0}
    damped = case("validation-halfcar", speed_kmh=160, damping_ratio=0.05, fields=fields)
    modal, implicit = simulate_case(damped, "modal"), simulate_case(damped, "implicit")
    assert (
        np.abs(modal.midspan_deflection_m - implicit.midspan_deflection_m).max()
        < 0.01 * implicit.midspan_deflection_m.max()
    )
    undamped = simulate_case(case("validation-halfcar", speed_kmh=160, fields=fields), "modal")
    tail = modal.t_s > modal.t_s[-1] - 0.5
    assert np.abs(modal.midspan_deflection_m[tail]).max() < 0.5 * np.abs(undamped.midspan_deflection_m[tail]).max()


def test_two_span_continuous_beam_modal_matches_implicit_within_1pct():
    c = case(
        "validation-halfcar",
        vehicle="moving-force",
        speed_kmh=100.0,
        fields={"bridge.spans_m": [20.0, 20.0], "bridge.element_m": 0.5, "analysis.cutoff_hz": 100.0},
    )
    modal, implicit = simulate_case(c, "modal"), simulate_case(c, "implicit")
    peak = implicit.midspan_deflection_m.max()
    assert modal.points_m[0, 0] == pytest.approx(10.0)  # mid-span of the first span
    assert np.abs(modal.midspan_deflection_m - implicit.midspan_deflection_m).max() < 0.01 * peak
    assert implicit.midspan_deflection_m.min() < -0.05 * peak  # the load on span 2 lifts span 1
