"""Deck and vehicle accelerations recorded by the integrators, against the Fryba
closed form (second derivative of its modal series) and between methods."""

import numpy as np
import pytest
import reference_vbi as ref

from tivbi.pipeline import simulate_case
from tivbi.presets import case

L, EI, MASS, P = 32.0, 3.5e10, 5.41e3, 1.0e5


def _fryba_midspan_acceleration(v, t, n_modes):
    """d^2 w / dt^2 at mid-span by a fine central difference of the closed form."""
    h = 1e-5
    w = [ref.fryba_moving_force(P, v, L, EI, MASS, 0.5 * L, t + s, n_modes) for s in (-h, 0.0, h)]
    return (w[0] - 2 * w[1] + w[2]) / h**2


def test_midspan_acceleration_of_a_moving_force_matches_fryba_three_mode_series_within_2pc():
    v = 0.2 * 2.0 * ref.first_frequency_hz(L, EI, MASS) * L
    c = case(
        "validation-halfcar",
        vehicle="moving-force",
        speed_kmh=3.6 * v,
        fields={
            "bridge.element_m": 0.5,
            "analysis.n_modes": 5,
            "analysis.static_correction": False,
            "analysis.dt_s": 2e-4,
            "analysis.free_vibration_s": 0.3,
        },
    )
    r = simulate_case(c, "modal")
    # the beam's 5 lowest modes: bending 1, 2, 3 and two axial ones (no mid-span motion)
    bending = ref.beam_circular_frequencies_rps(L, EI, MASS, 3) / (2 * np.pi)
    assert np.isclose(r.frequencies_hz[:, None], bending[None, :], rtol=1e-3).any(axis=0).all()
    t_on = r.t_s - r.t_s[0] + r.wheel_x_m[0, 0] / v  # the force is at x = 0 at t_on = 0
    keep = (t_on > 0.05) & (t_on < L / v - 0.05)
    ref_a = _fryba_midspan_acceleration(v, t_on[keep], 3)
    ours = r.deck_acceleration_m_s2[keep, 0]
    assert np.abs(ours - ref_a).max() <= 0.02 * np.abs(ref_a).max()


@pytest.mark.slow  # the explicit run: about 10 s
def test_vehicle_heave_acceleration_agrees_between_modal_implicit_and_explicit_within_1pc():
    c = case("validation-halfcar", fields={"bridge.element_m": 2.0})
    runs = {m: simulate_case(c, m) for m in ("modal", "implicit", "explicit")}
    rms = {m: float(np.sqrt(np.mean(r.vehicle_accelerations[:, 0] ** 2))) for m, r in runs.items()}
    peak = {m: float(np.abs(r.vehicle_accelerations[:, 0]).max()) for m, r in runs.items()}
    for m in ("implicit", "explicit"):
        assert rms[m] == pytest.approx(rms["modal"], rel=0.01)
        assert peak[m] == pytest.approx(peak["modal"], rel=0.01)
    deck = {m: float(np.sqrt(np.mean(r.deck_acceleration_m_s2[:, 0] ** 2))) for m, r in runs.items()}
    assert deck["explicit"] == pytest.approx(deck["implicit"], rel=0.05)  # both resolve all beam modes
    assert 0.85 * deck["implicit"] < deck["modal"] <= deck["implicit"]  # modal: modes below 30 Hz only
