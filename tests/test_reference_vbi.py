"""Self-checks of the independent VBI references in ``reference_vbi.py``.

These test the yardsticks themselves (no tivbi import): the Frýba moving-force
series against statics, single-mode closed forms and a direct numerical
integration of the same modal equations; the Table 1 half car against statics,
modal convergence, two moving constant forces (Frýba superposition), equilibrium
and energy.  Numbers found: docs/reference_vbi.md.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import reference_vbi as ref
from scipy.integrate import solve_ivp

P = 1.0e5  # N
BEAM = dict(L_m=32.0, EI_nm2=3.5e10, m_kgpm=5.41e3)  # Table 1 beam


def _speed_for_alpha(alpha, L_m, EI_nm2, m_kgpm):
    return alpha * 2.0 * ref.first_frequency_hz(L_m, EI_nm2, m_kgpm) * L_m


# ---------------------------------------------------------------------------
# (a) Frýba series, static limit
# ---------------------------------------------------------------------------


def test_fryba_crawl_midspan_equals_PL3_over_48EI_within_0p1pct():
    """alpha = 1e-5: w(L/2) at mid-crossing vs P L^3 / (48 EI), tolerance 0.1 %."""
    L = BEAM["L_m"]
    v = _speed_for_alpha(1e-5, **BEAM)
    w = ref.fryba_moving_force(P, v, x_m=0.5 * L, t_s=0.5 * L / v, n_modes=50, **BEAM)
    w_static = ref.static_midspan_deflection_m(P, L, BEAM["EI_nm2"])
    assert abs(w / w_static - 1.0) < 1e-3


def test_fryba_crawl_history_follows_static_influence_line_within_0p1pct():
    """alpha = 1e-5: the whole mid-span history vs the exact static influence line,
    max error / static peak < 0.1 %."""
    L = BEAM["L_m"]
    v = _speed_for_alpha(1e-5, **BEAM)
    t = np.linspace(0.0, L / v, 401)
    w = ref.fryba_moving_force(P, v, x_m=0.5 * L, t_s=t, n_modes=50, **BEAM)
    w_static = P * ref.static_midspan_influence_m(v * t, L, BEAM["EI_nm2"])
    assert np.max(np.abs(w - w_static)) < 1e-3 * w_static.max()


# ---------------------------------------------------------------------------
# (b) Frýba dynamic amplification
# ---------------------------------------------------------------------------

# peak mid-span deflection / (P L^3 / 48 EI), 50 modes (docs/reference_vbi.md)
DAF = {0.1: 1.096454, 0.2: 1.065268, 0.5: 1.705445, 1.0: 1.548074}


@pytest.mark.parametrize("alpha", sorted(DAF))
def test_fryba_dynamic_amplification_table_within_1e_5(alpha):
    """Recorded DAF(alpha) (50 modes) within 1e-5 absolute; 100 modes agree with
    50 modes within 1e-6 (series converged)."""
    d50 = ref.fryba_dynamic_amplification(alpha, n_modes=50)
    d100 = ref.fryba_dynamic_amplification(alpha, n_modes=100)
    assert abs(d50 - DAF[alpha]) < 1e-5
    assert abs(d100 - d50) < 1e-6


@pytest.mark.parametrize(
    "alpha, exact",
    [
        # single mode: max_theta (sin theta - alpha sin(theta / alpha)) / (1 - alpha^2),
        # times 96 / pi^4 (the first mode's share of the static mid-span deflection)
        (0.5, 96.0 / np.pi**4 * np.sqrt(3.0)),  # peak at theta = 2 pi / 3, on span
        (1.0, 96.0 / np.pi**4 * np.pi / 2.0),  # resonance: free amplitude pi/2
    ],
)
def test_fryba_single_mode_peak_matches_closed_form_within_1e_9(alpha, exact):
    """One-mode DAF vs its closed form (alpha = 0.5: forced phase; alpha = 1: exact
    resonance, the peak comes in the free vibration after the force leaves)."""
    assert abs(ref.fryba_dynamic_amplification(alpha, n_modes=1) - exact) < 1e-9


def test_fryba_amplification_depends_only_on_alpha_within_1e_9():
    """Table 1 beam and another beam at the same alpha: same DAF within 1e-9; the
    Table 1 half car's speeds give alpha = 0.1335 (120 km/h) and 0.1780 (160 km/h)."""
    other = dict(L_m=20.0, EI_nm2=8.4e9, m_kgpm=1.2e4)
    assert abs(ref.speed_parameter_alpha(120 / 3.6, **BEAM) - 0.13349) < 1e-5
    assert abs(ref.speed_parameter_alpha(160 / 3.6, **BEAM) - 0.17798) < 1e-5
    for alpha in (0.2, 0.5):
        d = [
            ref.fryba_peak_midspan(P, _speed_for_alpha(alpha, **b), n_modes=20, **b)[0]
            / ref.static_midspan_deflection_m(P, b["L_m"], b["EI_nm2"])
            for b in (BEAM, other)
        ]
        assert abs(d[0] - d[1]) < 1e-9


@pytest.mark.parametrize("alpha", [pytest.param(0.1, marks=pytest.mark.slow), 0.2, 0.5, 1.0])  # 0.1: the longest
def test_fryba_series_matches_direct_integration_within_0p1pct(alpha):
    """Closed form vs solve_ivp (DOP853, rtol 1e-12) of the same modal equations
    q_n'' + omega_n^2 q_n = (2P / mL) sin(Omega_n t) on the span, free after:
    mid-span and quarter-span histories, max error / peak < 0.1 % (observed ~1e-9);
    the DAF from the peak finder vs the sampled numerical history, 0.1 %."""
    n_modes = 10
    L, EI, m = BEAM["L_m"], BEAM["EI_nm2"], BEAM["m_kgpm"]
    v = _speed_for_alpha(alpha, **BEAM)
    T = L / v
    T_free = 2.0 / ref.first_frequency_hz(L, EI, m)
    n = np.arange(1, n_modes + 1)
    omega = ref.beam_circular_frequencies_rps(L, EI, m, n_modes)
    Omega = n * np.pi * v / L
    a = 2.0 * P / (m * L)

    def forced(t, y):
        return np.concatenate([y[n_modes:], a * np.sin(Omega * t) - omega**2 * y[:n_modes]])

    def free(t, y):
        return np.concatenate([y[n_modes:], -(omega**2) * y[:n_modes]])

    t_on = np.linspace(0.0, T, 4001)
    t_off = np.linspace(T, T + T_free, 4001)
    kw = dict(method="DOP853", rtol=1e-12, atol=1e-16)
    s_on = solve_ivp(forced, (0.0, T), np.zeros(2 * n_modes), t_eval=t_on, **kw)
    s_off = solve_ivp(free, (T, T + T_free), s_on.y[:, -1], t_eval=t_off, **kw)
    t = np.concatenate([t_on, t_off])
    q = np.concatenate([s_on.y[:n_modes], s_off.y[:n_modes]], axis=1).T
    for x in (0.5 * L, 0.25 * L):
        w_num = q @ np.sin(n * np.pi * x / L)
        w_ser = ref.fryba_moving_force(P, v, x_m=x, t_s=t, n_modes=n_modes, **BEAM)
        assert np.max(np.abs(w_ser - w_num)) < 1e-3 * np.max(np.abs(w_num))
    peak, _ = ref.fryba_peak_midspan(P, v, n_modes=n_modes, **BEAM)
    w_mid = q @ np.sin(n * np.pi / 2.0)
    assert peak >= w_mid.max() * (1.0 - 1e-9)
    assert abs(peak / w_mid.max() - 1.0) < 1e-3


# ---------------------------------------------------------------------------
# (c) half car, static limit
# ---------------------------------------------------------------------------


def test_halfcar_1kmh_follows_static_influence_line_within_0p5pct():
    """1 km/h (alpha = 1.1e-3): mid-span history vs the exact static influence line
    of the two static wheel loads, max error / static peak < 0.5 % (observed
    0.061 %); contact forces within 0.05 % of the static wheel loads.  Radau with
    loose tolerances: the crawl is 145 s of quasi-static response."""
    p = ref.TABLE1
    res = ref.halfcar_on_beam(1.0, n_modes=16, method="Radau", rtol=1e-6, atol=1e-7, dt_out_s=0.01)
    F = p.static_wheel_loads_n()
    w_static = (ref.static_midspan_influence_m(res["axle_positions_m"], p.span_m, p.beam_EI_nm2) * F).sum(axis=1)
    w = res["midspan_deflection_m"]
    assert np.max(np.abs(w - w_static)) < 5e-3 * w_static.max()
    assert np.max(np.abs(res["contact_forces_n"] - F)) < 5e-4 * F.max()


# ---------------------------------------------------------------------------
# (d) half car at 120 and 160 km/h
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("speed_kmh", [120, 160])
def test_halfcar_modal_convergence_n_vs_2n_within_0p05pct(speed_kmh):
    """n = 8 vs n = 16 modes: max |w_mid(8) - w_mid(16)| / peak < 0.05 % (observed
    0.016 % at both speeds); the default n_modes = 16 is converged ten times better
    (16 vs 32: 0.0017 %, docs/reference_vbi.md)."""
    w8 = ref.table1_halfcar(speed_kmh, 8)["midspan_deflection_m"]
    w16 = ref.table1_halfcar(speed_kmh, 16)["midspan_deflection_m"]
    assert np.max(np.abs(w8 - w16)) < 5e-4 * w16.max()


@pytest.mark.parametrize("speed_kmh, peak_mm", [(120, 9.00338), (160, 9.27111)])
def test_halfcar_peak_midspan_recorded_value_within_1e_4(speed_kmh, peak_mm):
    """Peak mid-span deflection (16 modes, 1 ms output) vs the recorded value,
    relative 1e-4 (guards the reference against accidental change)."""
    peak = ref.table1_halfcar(speed_kmh, 16)["midspan_deflection_m"].max()
    assert abs(peak / (peak_mm * 1e-3) - 1.0) < 1e-4


def test_halfcar_static_wheel_loads_lever_rule():
    """Static wheel loads sum to the total weight (rel. 1e-12); Table 1 is symmetric,
    each axle (3.85e4 / 2 + 4330) g = 231 319.8 N; an asymmetric body follows the
    lever rule; the runs start with exactly these contact forces."""
    p = ref.TABLE1
    F = p.static_wheel_loads_n()
    assert abs(F.sum() / ((3.85e4 + 2 * 4330.0) * 9.81) - 1.0) < 1e-12
    assert np.allclose(F, (3.85e4 / 2 + 4330.0) * 9.81, rtol=1e-12, atol=0.0)
    q = dataclasses.replace(p, front_axle_to_cm_m=3.0, rear_axle_to_cm_m=5.4)
    Fq = q.static_wheel_loads_n()
    W, Wm = q.body_mass_kg * q.g_mps2, q.wheelset_mass_kg * q.g_mps2
    assert np.allclose(Fq, [W * 5.4 / 8.4 + Wm, W * 3.0 / 8.4 + Wm], rtol=1e-12, atol=0.0)
    assert abs(Fq.sum() / q.total_weight_n() - 1.0) < 1e-12
    for speed_kmh in (120, 160):
        assert np.allclose(ref.table1_halfcar(speed_kmh, 16)["contact_forces_n"][0], F, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize("geometry", [(4.2, 4.2), (3.0, 5.4)])
@pytest.mark.parametrize("road", [None, (lambda x: 0.01 + 0.002 * x, lambda x: 0.002 + 0.0 * x)])
def test_halfcar_initial_state_is_static_equilibrium(geometry, road):
    """At t = 0 (front axle at x = 0, beam undeformed) every vehicle acceleration
    and beam modal acceleration is zero (abs. 1e-12), for the symmetric and an
    asymmetric body, on a flat road and on a road profile (elevation r(x))."""
    p = dataclasses.replace(ref.TABLE1, front_axle_to_cm_m=geometry[0], rear_axle_to_cm_m=geometry[1])
    profile, slope = road if road is not None else (None, None)
    system = ref._HalfCarSystem(p, 0.0, 8, profile, slope)
    ydot = system.rhs(0.0, system.initial_state(), (True, False))
    assert np.max(np.abs(ydot)) < 1e-12


def test_halfcar_two_massless_soft_tyres_equal_two_fryba_forces_within_1e_6():
    """Tyre stiffness -> 0, no tyre damping: the contact forces are the constant
    static wheel loads, so the mid-span history (crossing + 1 s free vibration) must
    be the superposition of two Frýba solutions, the rear one delayed by 8.4 m / v:
    max error / peak < 1e-6 (observed 5e-10).  Checks modal mass, signs, the
    entry/exit splitting and the free vibration of the coupled solver."""
    p = dataclasses.replace(ref.TABLE1, tyre_stiffness_npm=1e-6, tyre_damping_nspm=0.0)
    res = ref.halfcar_on_beam_with_free_vibration(120, 1.0, n_modes=8, params=p)
    v = 120 / 3.6
    F = p.static_wheel_loads_n()
    w_fryba = sum(
        Fi
        * ref.fryba_moving_force(
            1.0, v, p.span_m, p.beam_EI_nm2, p.beam_mass_kgpm, 0.5 * p.span_m, res["t_s"] - delay_s, n_modes=8
        )
        for Fi, delay_s in zip(F, (0.0, p.axle_spacing_m / v))
    )
    w = res["midspan_deflection_m"]
    assert np.max(np.abs(w - w_fryba)) < 1e-6 * w.max()
    assert np.max(np.abs(res["contact_forces_n"] - F)) < 1e-6


def test_halfcar_tyre_force_uses_total_contact_velocity_within_1e_4():
    """Sinusoidal road (1 mm, 5 m wavelength), 120 km/h: the reported tyre force
    equals k_t (z_w - u) + c_t (z_w' - du/dt) with u = w(x_i(t), t) - r(x_i) and
    du/dt from a central difference of the output history (convective term v dw/dx
    and road slope included), max error < 1e-4 of the dynamic force range (observed
    5e-8); the convective damper term c_t v dw/dx alone reaches 12 % of that range."""
    p = ref.TABLE1
    amp, lam = 1e-3, 5.0

    def profile(x):
        return amp * np.sin(2 * np.pi * x / lam)

    def slope(x):
        return amp * 2 * np.pi / lam * np.cos(2 * np.pi * x / lam)

    dt = 1e-5
    res = ref.halfcar_on_beam(120, n_modes=8, dt_out_s=dt, road_profile=profile, road_slope=slope, t_end_s=0.5)
    t, x = res["t_s"], res["axle_positions_m"]
    k = np.arange(1, 9) * np.pi / p.span_m
    on = (x > 0.0) & (x < p.span_m)
    w = np.einsum("tn,tin->ti", res["modal_displacements_m"], np.sin(x[..., None] * k)) * on
    u = w - profile(x)
    dudt = np.gradient(u, dt, axis=0)
    zw, zwd = res["wheelset_heave_m"], res["vehicle_velocities"][:, 2:4]
    Ft = p.static_wheel_loads_n() + p.tyre_stiffness_npm * (zw - u) + p.tyre_damping_nspm * (zwd - dudt)
    # central differences are invalid next to the rear-axle entry (kink in u)
    far = np.abs(t[:, None] - res["event_times_s"][None, :]).min(axis=1) > 3 * dt
    far[[0, -1]] = False
    F = res["contact_forces_n"]
    span = F.max() - F.min()
    assert np.max(np.abs(Ft - F)[far]) < 1e-4 * span
    dwdx = np.einsum("tn,tin->ti", res["modal_displacements_m"], k * np.cos(x[..., None] * k)) * on
    assert np.max(np.abs(p.tyre_damping_nspm * (120 / 3.6) * dwdx)) > 0.05 * span


def test_halfcar_constant_road_elevation_changes_nothing_but_the_vehicle_datum():
    """A uniform 10 mm road elevation (r = 0.01, r' = 0): beam history and contact
    forces identical to the smooth road (1e-9 of peak / of the static load); body
    and wheelset heaves shifted by -10 mm (up), pitch unchanged (abs. 1e-12)."""
    base = ref.table1_halfcar(160, 8)
    res = ref.halfcar_on_beam(160, n_modes=8, road_profile=lambda x: 0.01 + 0.0 * x, road_slope=lambda x: 0.0 * x)
    w0 = base["midspan_deflection_m"]
    assert np.max(np.abs(res["midspan_deflection_m"] - w0)) < 1e-9 * w0.max()
    F0 = base["static_wheel_loads_n"]
    assert np.max(np.abs(res["contact_forces_n"] - base["contact_forces_n"])) < 1e-9 * F0.max()
    assert np.max(np.abs(res["body_heave_m"] - (base["body_heave_m"] - 0.01))) < 1e-12
    assert np.max(np.abs(res["wheelset_heave_m"] - (base["wheelset_heave_m"] - 0.01))) < 1e-12
    assert np.max(np.abs(res["body_pitch_rad"] - base["body_pitch_rad"])) < 1e-12


def test_halfcar_free_vibration_energy():
    """120 km/h + 2 s after the rear axle leaves: the undamped beam's modal energy
    sum (mL/4)(q'^2 + omega^2 q^2) stays constant (rel. 1e-7, observed 3e-9) and the vehicle's
    mechanical energy (on the rigid road, springs measured from static equilibrium)
    never increases (it is damped)."""
    p = ref.TABLE1
    res = ref.halfcar_on_beam_with_free_vibration(120, 2.0, n_modes=8)
    after = res["t_s"] >= res["event_times_s"][-1]
    omega = ref.beam_circular_frequencies_rps(p.span_m, p.beam_EI_nm2, p.beam_mass_kgpm, 8)
    q, qd = res["modal_displacements_m"][after], res["modal_velocities_mps"][after]
    E_beam = 0.25 * p.beam_mass_kgpm * p.span_m * np.sum(qd**2 + omega**2 * q**2, axis=1)
    assert np.ptp(E_beam) < 1e-7 * E_beam.mean()

    zb, th = res["body_heave_m"][after], res["body_pitch_rad"][after]
    zw = res["wheelset_heave_m"][after]
    vel = res["vehicle_velocities"][after]
    zs = np.stack([zb + p.front_axle_to_cm_m * th, zb - p.rear_axle_to_cm_m * th], axis=1)
    E_veh = 0.5 * (
        p.body_mass_kg * vel[:, 0] ** 2
        + p.body_pitch_inertia_kgm2 * vel[:, 1] ** 2
        + p.wheelset_mass_kg * np.sum(vel[:, 2:] ** 2, axis=1)
        + p.suspension_stiffness_npm * np.sum((zs - zw) ** 2, axis=1)
        + p.tyre_stiffness_npm * np.sum(zw**2, axis=1)
    )
    assert np.all(np.diff(E_veh) <= 1e-9 * E_veh[0])
    assert E_veh[-1] < 0.5 * E_veh[0]
