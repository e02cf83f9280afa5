"""ISO 2631-1:1997 frequency weightings and comfort values against the standard's table and closed forms.

Reference weighting factors: ISO 2631-1:1997 Table 3 (third-octave centres 0.5-80 Hz), as
transcribed in public code (the standard's own text was not reachable here): Wk and Wd
0.5-16 Hz from a table given as "REF_WK / REF_WD" in an ISO 2631-1 self-test (two
independent transcriptions agree on the Wk column), Wd 20-80 Hz from a second transcription
("WK_TABLE", Wd column; the first one's values there are truncated). Tolerance 2 %; the
analogue weighting of ISO 2631-1 Annex A meets them within 0.3 % (Wk) and 1.2 % (Wd).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import sosfreqz

from tivbi.errors import InputError
from tivbi.response import (
    WEIGHTINGS,
    ComfortReport,
    comfort_reactions,
    comfort_report,
    crest_factor,
    mtvv,
    vdv,
    weighted_acceleration,
    weighted_rms,
    weighting_response,
    weighting_sos,
)

TABLE_3_HZ = (
    0.5,
    0.63,
    0.8,
    1.0,
    1.25,
    1.6,
    2.0,
    2.5,
    3.15,
    4.0,
    5.0,
    6.3,
    8.0,
    10.0,
    12.5,
    16.0,
    20.0,
    25.0,
    31.5,
    40.0,
    50.0,
    63.0,
    80.0,
)
TABLE_3_WK = (
    0.418,
    0.459,
    0.477,
    0.482,
    0.484,
    0.494,
    0.531,
    0.631,
    0.804,
    0.967,
    1.039,
    1.054,
    1.036,
    0.988,
    0.902,
    0.768,
    0.636,
    0.513,
    0.405,
    0.314,
    0.246,
    0.186,
    0.132,
)
TABLE_3_WD = (
    0.853,
    0.944,
    0.992,
    1.011,
    1.008,
    0.968,
    0.890,
    0.776,
    0.642,
    0.512,
    0.409,
    0.323,
    0.253,
    0.201,
    0.160,
    0.125,
    0.100,
    0.0796,
    0.0630,
    0.0496,
    0.0387,
    0.0295,
    0.0213,
)
TABLE = [("Wk", f, w) for f, w in zip(TABLE_3_HZ, TABLE_3_WK)] + [("Wd", f, w) for f, w in zip(TABLE_3_HZ, TABLE_3_WD)]


@pytest.mark.parametrize("weighting, f_hz, factor", TABLE, ids=[f"{w}-{f:g}Hz" for w, f, _ in TABLE])
def test_analogue_weighting_matches_iso_2631_1_table_3_within_2pct(weighting, f_hz, factor):
    assert abs(weighting_response(f_hz, weighting)) == pytest.approx(factor, rel=0.02)


def test_named_table_3_values():
    # Wk: 0.418 at 0.5 Hz, 0.482 at 1 Hz, about 1 from 4 to 8 Hz (1.039 at 5 Hz), 0.768 at 16 Hz; Wd: 1.011 at 1 Hz
    h = np.abs(weighting_response([0.5, 1.0, 4.0, 5.0, 6.3, 8.0, 16.0], "Wk"))
    np.testing.assert_allclose(h, [0.418, 0.482, 0.967, 1.039, 1.054, 1.036, 0.768], rtol=0.005)
    assert abs(weighting_response(1.0, "Wd")) == pytest.approx(1.011, rel=0.005)
    assert abs(weighting_response(0.0, "Wk")) == 0.0  # band-limiting high-pass


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_bilinear_realisation_at_0p5ms_matches_table_3_within_2pct(weighting):
    dt = 5e-4
    _, h = sosfreqz(weighting_sos(dt, weighting), worN=np.array(TABLE_3_HZ), fs=1.0 / dt)
    table = TABLE_3_WK if weighting == "Wk" else TABLE_3_WD
    np.testing.assert_allclose(np.abs(h), table, rtol=0.02)
    # and the analogue weighting within 0.4 % (the compressed axis near Nyquist: -0.35 % at 80 Hz)
    np.testing.assert_allclose(np.abs(h), np.abs(weighting_response(TABLE_3_HZ, weighting)), rtol=4e-3)


# Sines from rest at t = 0 over T = 60 s, dt = 1 ms: a_w -> A |W(f)| sin(...) after the start-up transient
# (the 0.4 Hz high-pass decays in ~2 s), which changes the r.m.s. and VDV by < 0.2 %.
SINES = [("Wk", 5.0, 1.039), ("Wk", 16.0, 0.768), ("Wd", 1.0, 1.011), ("Wd", 8.0, 0.253)]


def _sine(f_hz, amplitude=0.5, duration_s=60.0, dt=1e-3):
    t = np.arange(round(duration_s / dt)) * dt
    return amplitude * np.sin(2 * np.pi * f_hz * t), dt, amplitude, duration_s


@pytest.mark.parametrize("method", ["fft", "bilinear"])
@pytest.mark.parametrize("weighting, f_hz, factor", SINES)
def test_weighted_rms_of_sine_is_amplitude_over_root2_times_table_factor_within_1pct(method, weighting, f_hz, factor):
    a, dt, amplitude, _ = _sine(f_hz)
    rms = weighted_rms(a, dt, weighting, method=method)
    assert rms == pytest.approx(amplitude / math.sqrt(2.0) * factor, rel=0.01)
    assert rms == pytest.approx(amplitude / math.sqrt(2.0) * abs(weighting_response(f_hz, weighting)), rel=3e-3)


@pytest.mark.parametrize("method", ["fft", "bilinear"])
@pytest.mark.parametrize("weighting, f_hz, factor", SINES)
def test_vdv_of_stationary_sine_matches_closed_form_within_1pct(method, weighting, f_hz, factor):
    # integral_0^T (A|W| sin wt)^4 dt = 3/8 (A|W|)^4 T for whole periods
    a, dt, amplitude, duration = _sine(f_hz)
    w = abs(weighting_response(f_hz, weighting))
    assert vdv(a, dt, weighting, method=method) == pytest.approx(
        (3.0 / 8.0 * (amplitude * w) ** 4 * duration) ** 0.25, rel=0.01
    )


def test_crest_factor_mtvv_and_ratios_of_a_ramped_sine():
    # a 2 s half-cosine ramp-in avoids the start-up overshoot, so a_w ~ |W| a and the crest factor is a's own
    a, dt, amplitude, duration = _sine(5.0)
    n_ramp = round(2.0 / dt)
    a[:n_ramp] *= 0.5 * (1.0 - np.cos(np.pi * np.arange(n_ramp) / n_ramp))
    own_crest = np.max(np.abs(a)) / np.sqrt(np.mean(a * a))
    assert crest_factor(a, dt, "Wk") == pytest.approx(own_crest, rel=0.01)
    assert own_crest == pytest.approx(math.sqrt(2.0), rel=0.02)
    w = abs(weighting_response(5.0, "Wk"))
    assert mtvv(a, dt, "Wk") == pytest.approx(amplitude * w / math.sqrt(2.0), rel=0.01)
    r = comfort_report(a, dt, "Wk")
    assert isinstance(r, ComfortReport)
    assert r.vdv_ratio == pytest.approx((3.0 / 8.0) ** 0.25 * math.sqrt(2.0), rel=0.01)  # 1.107 for a sine
    assert r.mtvv_ratio == pytest.approx(1.0, rel=0.02)
    assert r.basic_method_sufficient
    assert (r.duration_s, r.tau_s, r.weighting, r.method) == (pytest.approx(duration), 1.0, "Wk", "fft")
    assert r.rms_m_s2 == pytest.approx(weighted_rms(a, dt, "Wk"), rel=1e-12)
    assert r.reactions == comfort_reactions(r.rms_m_s2) == ("a little uncomfortable",)  # a_w = 0.35 m/s^2


def test_already_weighted_input_and_a_shock():
    dt = 1e-3
    t = np.arange(20000) * dt
    aw = 0.1 * np.sin(2 * np.pi * 5.0 * t)
    assert crest_factor(aw, dt, None) == pytest.approx(math.sqrt(2.0), rel=1e-6)
    assert weighted_rms(aw, dt, None) == pytest.approx(0.1 / math.sqrt(2.0), rel=1e-6)
    assert vdv(aw, dt, None) == pytest.approx((3.0 / 8.0 * 0.1**4 * 20.0) ** 0.25, rel=1e-6)
    shock = aw.copy()
    shock[10000:10020] += 5.0  # 20 ms pulse
    r = comfort_report(shock, dt, None)
    assert r.crest_factor > 9.0 and r.mtvv_ratio > 1.5 and not r.basic_method_sufficient
    assert r.weighting is None and r.method is None


def test_fft_and_bilinear_agree_on_broadband_history():
    rng = np.random.default_rng(7)
    dt = 5e-4
    a = rng.normal(size=40000)  # white to 1 kHz, 20 s
    for weighting in WEIGHTINGS:
        x = weighted_acceleration(a, dt, weighting, method="fft")
        y = weighted_acceleration(a, dt, weighting, method="bilinear")
        assert np.sqrt(np.mean(x * x)) == pytest.approx(np.sqrt(np.mean(y * y)), rel=2e-3)  # 0.05 % seen
        assert np.sqrt(np.mean((x - y) ** 2)) < 0.02 * np.sqrt(np.mean(x * x))  # 0.5 % seen


def test_fft_method_takes_a_coarse_step_bilinear_refuses_it():
    a, dt, amplitude, _ = _sine(5.0, dt=0.01)  # Nyquist 50 Hz < f2 = 100 Hz
    assert weighted_rms(a, dt, "Wk") == pytest.approx(amplitude / math.sqrt(2.0) * 1.039, rel=0.01)
    with pytest.raises(
        InputError,
        match=r"dt_s = 0.01: method 'bilinear' needs the Wk corner at 100 Hz below the "
        r"Nyquist frequency, 50 Hz here .*method 'fft' takes any time step",
    ):
        weighted_rms(a, dt, "Wk", method="bilinear")


def test_comfort_reactions_annex_c():
    assert comfort_reactions(0.2) == ("not uncomfortable",)
    assert comfort_reactions(0.55) == ("a little uncomfortable", "fairly uncomfortable")
    assert comfort_reactions(1.0) == ("uncomfortable",)
    assert comfort_reactions(2.2) == ("very uncomfortable", "extremely uncomfortable")
    assert comfort_reactions(3.0) == ("extremely uncomfortable",)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: weighted_rms(np.zeros(10), 1e-3, "Wz"), r"weighting = 'Wz': accepted Wk, Wd, Wc"),
        (lambda: weighted_rms(np.zeros(10), 0.0, "Wk"), r"dt_s = 0.0: must be a finite number > 0, in s"),
        (lambda: weighted_rms(np.zeros(10), 1e-3, "Wk", method="iir"), r"method = 'iir': accepted fft, bilinear"),
        (lambda: weighted_rms([0.0, math.inf, 0.0], 1e-3), r"a_m_s2\[1\] = inf: all samples must be finite"),
        (lambda: weighted_rms(np.zeros((3, 3)), 1e-3), r"a_m_s2: shape \(3, 3\); must be 1-D"),
        (lambda: mtvv(np.zeros(10), 1e-3, tau_s=-1.0), r"tau_s = -1.0: must be a finite number > 0"),
        (lambda: weighting_response(-1.0), r"f_hz = -1.0: frequencies must be finite and >= 0 Hz"),
        (lambda: comfort_reactions(-0.1), r"rms_m_s2 = -0.1"),
    ],
)
def test_input_errors_name_field_value_and_accepted(call, message):
    with pytest.raises(InputError, match=message):
        call()


def test_weighting_name_case_folded_and_zero_history():
    assert weighted_rms(np.zeros(100), 1e-3, "wk") == 0.0
    assert math.isnan(crest_factor(np.zeros(100), 1e-3, "WD"))
