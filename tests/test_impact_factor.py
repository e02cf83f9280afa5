"""Impact-factor methods (paper §3.3, Eqs. 8-10) on synthetic records with known answers.

The static curve is the mid-span deflection influence line of a simply
supported 30 m beam under one load crossing at 20 km/h (5.4 s, content below
1 Hz), scaled to 5 mm; the dynamic record adds a sinusoid at the paper bridge's
first frequency, 4.84 Hz, of known amplitude a. The zero-phase 4th-order
Butterworth high-pass has |H|^2 = 1 / (1 + (fc/f)^8): 0.99915 at 4.84 Hz for
fc = 2 Hz, so "highpass" must return a / max(static) within 1 %.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from tivbi.response import ImpactFactor, impact_factor, impact_factor_from_signals, zero_phase_highpass

SPAN_M = 30.0
SPEED_M_S = 20.0 / 3.6
FS_HZ = 500.0
F1_HZ = 4.84
STATIC_MAX_M = 5e-3


def _crossing():
    t = np.arange(0.0, SPAN_M / SPEED_M_S, 1.0 / FS_HZ)
    x = SPEED_M_S * t
    xi = np.where(x <= SPAN_M / 2, x, SPAN_M - x)
    shape = xi * (3 * SPAN_M**2 - 4 * xi**2) / SPAN_M**3  # 1 at mid-span
    return t, STATIC_MAX_M * shape


def _static_plus_sine(amplitude_ratio, phase=0.7, frequency_hz=F1_HZ):
    t, static = _crossing()
    dynamic = static + amplitude_ratio * STATIC_MAX_M * np.sin(2 * np.pi * frequency_hz * t + phase)
    return t, dynamic, static


@pytest.mark.parametrize("amplitude_ratio", [0.02, 0.1, 0.3])
@pytest.mark.parametrize("phase", [0.0, 0.7, 2.0])
def test_highpass_2hz_of_static_plus_4p84hz_sine_equals_amplitude_ratio_within_1pct(amplitude_ratio, phase):
    t, dynamic, static = _static_plus_sine(amplitude_ratio, phase)
    r = impact_factor_from_signals(t, dynamic, static, method="highpass", cutoff_hz=2.0)
    print(f"\n[impact] highpass a/Ys = {amplitude_ratio}, phase {phase}: mu = {r.value:.6f}")
    assert r.value == pytest.approx(amplitude_ratio, rel=0.01)
    assert (r.method, r.cutoff_hz, r.cutoff_rule, r.filter_order) == ("highpass", 2.0, "fixed", 4)
    np.testing.assert_allclose(r.highpass_m + r.lowpass_m, dynamic, rtol=0, atol=1e-15)
    # the low-pass part is the static curve to within 0.1 % of its maximum
    assert np.max(np.abs(r.lowpass_m - static)) < 1e-3 * STATIC_MAX_M
    assert r.static_max_m == pytest.approx(STATIC_MAX_M, rel=1e-6)


@pytest.mark.parametrize("phase", [0.0, 0.7, math.pi / 2, 3.0])
def test_highpass_edge_padding_within_0p2pct_where_scipy_default_padding_overshoots_over_5pct(phase):
    """A sinusoid cut at an arbitrary phase at both record ends: the trend/residual
    padding leaves no edge peak; scipy's default odd padding (27 samples) does."""
    t, dynamic, static = _static_plus_sine(0.1, phase)
    ours = impact_factor_from_signals(t, dynamic, static, cutoff_hz=2.0).value
    sos = butter(4, 2.0, btype="highpass", fs=FS_HZ, output="sos")
    naive = np.max(np.abs(sosfiltfilt(sos, dynamic))) / STATIC_MAX_M
    print(f"\n[impact] edge phase {phase:.2f}: ours mu/0.1 = {ours / 0.1:.5f}, scipy default {naive / 0.1:.4f}")
    assert ours == pytest.approx(0.1, rel=0.002)
    assert naive > 0.105


def test_highpass_gain_at_3hz_matches_butterworth_squared_response_and_has_zero_phase():
    t, dynamic, static = _static_plus_sine(0.1, phase=0.0, frequency_hz=3.0)
    r = impact_factor_from_signals(t, dynamic, static, cutoff_hz=2.0)
    gain = 1.0 / (1.0 + (2.0 / 3.0) ** 8)  # forward-backward 4th order
    assert r.value == pytest.approx(0.1 * gain, rel=0.005)
    sine = 0.1 * STATIC_MAX_M * np.sin(2 * np.pi * 3.0 * t)
    middle = slice(len(t) // 4, 3 * len(t) // 4)
    np.testing.assert_allclose(r.highpass_m[middle], gain * sine[middle], rtol=0, atol=5e-3 * 0.1 * STATIC_MAX_M)


def test_definition_equals_max_of_static_plus_sine_over_max_static_minus_one():
    t, dynamic, static = _static_plus_sine(0.1)
    r = impact_factor_from_signals(t, dynamic, static, method="definition")
    expected = dynamic.max() / static.max() - 1.0
    assert r.value == pytest.approx(expected, rel=1e-12)
    assert r.peak_time_s == t[np.argmax(dynamic)]
    assert r.highpass_m is None and r.cutoff_hz is None


def test_jtg_j21_on_constant_plus_sine_equals_amplitude_over_constant_within_0p01pct():
    fs = 2000.0
    t = np.arange(0.0, 2.0, 1.0 / fs)
    constant, amplitude = 4e-3, 0.6e-3
    dynamic = constant + amplitude * np.sin(2 * np.pi * F1_HZ * t + 0.3)
    static = np.full_like(t, constant)
    r = impact_factor_from_signals(t, dynamic, static, method="jtg-j21")
    print(f"\n[impact] jtg-j21: mu = {r.value:.6f}, expected {amplitude / constant}")
    assert r.value == pytest.approx(amplitude / constant, rel=1e-4)
    assert r.valley_m == pytest.approx(constant - amplitude, rel=1e-5)
    # the valley is the one following the peak, half a period later
    assert r.valley_time_s - r.peak_time_s == pytest.approx(0.5 / F1_HZ, abs=2.0 / fs)


def test_jtg_j21_uses_preceding_valley_when_the_peak_ends_the_record():
    t = np.linspace(0.0, 0.8125, 813)  # ends on the 4th crest of a 4 Hz sine
    dynamic = 4e-3 + 0.5e-3 * np.sin(2 * np.pi * 4.0 * t) + 1e-3 * t  # rising: global max at the last sample
    r = impact_factor_from_signals(t, dynamic, np.full_like(t, 4e-3), method="jtg-j21")
    assert r.peak_time_s == t[-1]
    last_period = (t > 0.5625) & (t < 0.8125)  # between the 3rd and 4th crests
    assert r.valley_time_s == t[last_period][np.argmin(dynamic[last_period])]
    assert r.value == pytest.approx(r.peak_m / (0.5 * (r.peak_m + r.valley_m)) - 1.0, rel=1e-12)


@pytest.mark.parametrize("amplitude_ratio", [0.05, 0.2])
def test_auto_cutoff_low_pass_max_equals_static_max_within_1e_minus_6(amplitude_ratio):
    t, dynamic, static = _static_plus_sine(amplitude_ratio)
    r = impact_factor_from_signals(t, dynamic, static, cutoff_hz="auto", bridge_frequency_hz=F1_HZ)
    print(
        f"\n[impact] auto: a/Ys = {amplitude_ratio}: cut-off {r.cutoff_hz:.4f} Hz, mu = {r.value:.6f}, "
        f"residual {r.cutoff_residual_m:.2e} m"
    )
    assert r.cutoff_rule == "auto"
    assert 0.2 < r.cutoff_hz < 0.9 * F1_HZ
    assert abs(r.lowpass_m.max() - static.max()) < 1e-6 * STATIC_MAX_M
    # independent check: filter again at the returned cut-off
    lowpass = dynamic - zero_phase_highpass(dynamic, static, FS_HZ, r.cutoff_hz)
    assert abs(lowpass.max() - static.max()) < 1e-6 * STATIC_MAX_M
    assert r.value == pytest.approx(amplitude_ratio, rel=0.01)


def test_auto_cutoff_scan_capped_at_0p9_bridge_frequency_falls_back_to_closest_cutoff_0p9hz():
    """With bridge_frequency_hz = 1 the scan ends at 0.9 Hz, below the crossing
    (about 1.8 Hz here): e(fc) < 0 throughout, closest to 0 at the cap."""
    t, dynamic, static = _static_plus_sine(0.1)
    with pytest.warns(RuntimeWarning, match="between 0.2 and 0.9 Hz"):
        r = impact_factor_from_signals(t, dynamic, static, cutoff_hz="auto", bridge_frequency_hz=1.0)
    assert r.cutoff_rule == "auto-closest"
    assert r.cutoff_hz == pytest.approx(0.9, rel=1e-12)
    assert -1e-3 * STATIC_MAX_M < r.cutoff_residual_m < 0


def test_auto_cutoff_without_crossing_warns_and_returns_closest_scanned_cutoff():
    t, static = _crossing()
    dynamic = 0.5 * static + 0.01 * STATIC_MAX_M * np.sin(2 * np.pi * F1_HZ * t)  # never reaches max static
    with pytest.warns(RuntimeWarning, match="does not rise through the static maximum"):
        r = impact_factor_from_signals(t, dynamic, static, cutoff_hz="auto")
    assert r.cutoff_rule == "auto-closest"
    assert r.cutoff_residual_m == pytest.approx(r.lowpass_m.max() - STATIC_MAX_M, rel=1e-9)
    assert r.cutoff_residual_m < 0


def test_impact_factor_reads_t_and_deflections_from_a_result_object():
    t, dynamic, static = _static_plus_sine(0.1)
    result = SimpleNamespace(t=t, midspan_deflection_m=dynamic, static_midspan_deflection_m=static)
    for method in ("highpass", "definition", "jtg-j21"):
        r = impact_factor(result, method=method)
        assert isinstance(r, ImpactFactor)
        assert r.value == impact_factor_from_signals(t, dynamic, static, method=method).value
    with pytest.raises(ValueError, match="no attribute 'static_midspan_deflection_m'"):
        impact_factor(SimpleNamespace(t=t, midspan_deflection_m=dynamic))


def _bad(**changes):
    t = np.arange(100) / FS_HZ
    static = STATIC_MAX_M * np.sin(np.pi * t / t[-1])
    dynamic = static + 0.1 * STATIC_MAX_M * np.sin(2 * np.pi * F1_HZ * t)
    kwargs = dict(t=t, dynamic_m=dynamic, static_m=static, method="highpass", cutoff_hz=2.0)
    kwargs.update(changes)
    return kwargs


@pytest.mark.parametrize(
    "changes,message",
    [
        (dict(method="fft"), r"method = 'fft': must be one of highpass, definition, jtg-j21"),
        (dict(dynamic_m=np.zeros(10)), r"dynamic_m: shape \(10,\); must match t's shape"),
        (dict(static_m=np.zeros((2, 50))), r"static_m: shape \(2, 50\); must be 1-D"),
        (dict(t=[0.0, 1.0]), r"t: shape \(2,\); must be 1-D with at least 3 samples"),
        (dict(dynamic_m=np.r_[np.nan, np.zeros(99)]), r"dynamic_m\[0\] = nan: all samples must be finite"),
        (dict(t=np.r_[0.0, 0.0, np.arange(2, 100) / FS_HZ]), r"t\[0:2\] = \[0.0, 0.0\]: t must be strictly increasing"),
        (dict(t=np.r_[0.0, np.arange(1, 100) / FS_HZ + 1e-4]), r"t must be uniformly sampled"),
        (dict(static_m=np.zeros(100)), r"static_m: its maximum is 0.0 m; must be positive"),
        (dict(cutoff_hz=0.0), r"cutoff_hz = 0.0: must be in \(0, 250\) Hz"),
        (dict(cutoff_hz=-2.0), r"cutoff_hz = -2.0: must be in \(0, 250\) Hz"),
        (dict(cutoff_hz=250.0), r"cutoff_hz = 250.0: must be in \(0, 250\) Hz, the Nyquist frequency"),
        (dict(cutoff_hz="fast"), r"cutoff_hz = 'fast': must be a frequency in Hz or 'auto'"),
        (dict(order=0), r"order = 0: the Butterworth order must be an integer from 1 to 10"),
        (dict(cutoff_hz="auto", bridge_frequency_hz=-1.0), r"bridge_frequency_hz = -1.0: must be a positive"),
        (
            dict(cutoff_hz="auto", auto_range_hz=(5.0, 1.0)),
            r"auto_range_hz = \(5.0, 1.0\): must satisfy 0 < low < high",
        ),
        (dict(cutoff_hz="auto", bridge_frequency_hz=0.2), r"auto_range_hz = .*the scan range ends at 0.18 Hz"),
    ],
)
def test_bad_input_raises_value_error_naming_field_value_and_accepted(changes, message):
    with pytest.raises(ValueError, match=message):
        impact_factor_from_signals(**_bad(**changes))


def test_jtg_j21_without_oscillation_raises_value_error():
    t, static = _crossing()
    with pytest.raises(ValueError, match="no vibration valley"):
        impact_factor_from_signals(t, static, static, method="jtg-j21")


@pytest.mark.parametrize(
    "args,message",
    [
        ((np.zeros(10), np.zeros(9), FS_HZ, 2.0), r"dynamic_m, static_m: shapes \(10,\), \(9,\); must be equal"),
        ((np.zeros(10), np.zeros(10), 0.0, 2.0), r"fs_hz = 0.0: must be a positive sampling frequency in Hz"),
        ((np.zeros(10), np.zeros(10), FS_HZ, 300.0), r"cutoff_hz = 300.0: must be in \(0, 250\) Hz"),
    ],
)
def test_zero_phase_highpass_bad_input_raises_value_error_naming_field(args, message):
    with pytest.raises(ValueError, match=message):
        zero_phase_highpass(*args)


@pytest.mark.parametrize("speed_kmh,expected", [(20.0, 0.011), (60.0, 0.034), (120.0, 0.061)])
def test_highpass_of_paper_truck_static_curve_alone_leaks_documented_0p011_to_0p061(speed_kmh, expected):
    """Eq. 10's own bias (docs/response.md): the axle entry/exit kinks of the static
    curve of the paper's truck (axles 6.25 m apart, 27/73 % load) on the 30 m span,
    with 10 m approaches, survive the 2 Hz high-pass."""
    v = speed_kmh / 3.6
    t = np.arange(0.0, (SPAN_M + 6.25 + 20.0) / v, 1.0 / FS_HZ)
    x = v * t - 10.0

    def line(p):
        xi = np.where(p <= SPAN_M / 2, p, SPAN_M - p)
        return np.where((p >= 0) & (p <= SPAN_M), xi * (3 * SPAN_M**2 - 4 * xi**2) / SPAN_M**3, 0.0)

    static = 0.27 * line(x) + 0.73 * line(x - 6.25)
    r = impact_factor_from_signals(t, static, static, cutoff_hz=2.0)
    print(f"\n[impact] static-only highpass at {speed_kmh:g} km/h: mu = {r.value:.4f}")
    assert r.value == pytest.approx(expected, abs=0.0015)
