"""Impact factor of a mid-span deflection record (paper §3.3, Eqs. 8-10).

All methods take a uniformly sampled record of the dynamic deflection
``dynamic_m`` and of the static deflection ``static_m`` under the vehicle's
static wheel loads at the same vehicle positions (both downward positive).

``"highpass"`` (Eq. 10)
    mu = max |high-passed dynamic| / max static, with a zero-phase
    Butterworth high-pass (``scipy.signal.butter`` + ``sosfiltfilt``, order 4
    by default) at ``cutoff_hz``: 2 Hz (the paper's choice) or ``"auto"`` (the
    paper's rule, :func:`auto_cutoff_hz`).
``"definition"`` (Eq. 8, JTG D60-2015)
    mu = max dynamic / max static - 1.
``"jtg-j21"`` (Eq. 9, JTG/T J21-01-2015)
    mu = f_dmax / ((f_dmax + f_dmin) / 2) - 1, with f_dmax the maximum dynamic
    deflection and f_dmin the first vibration valley *after* it (a local
    minimum with prominence >= ``VALLEY_PROMINENCE`` x f_dmax); if the peak
    ends the record, the last valley before it.

A method that does not apply to a record (Eq. 9 on a record without a vibration
valley: heavy damping, a slow crossing) raises :class:`ImpactFactorUndefined`, an
InputError whose message says why; :func:`tivbi.pipeline.impact_factors` reports
that method as not defined and keeps the others.

Record edges. A zero-phase filter needs signal beyond both ends; padding by
plain reflection either shifts the level (odd) or breaks the slope (even) of a
vibration cut at an arbitrary phase, and the filter turns that into a fake
peak of 7-27 % of the vibration amplitude at the edge (12-17 % with scipy's
default 15-sample odd padding, see tests/test_impact_factor.py). Here the
record is split into trend (``static_m``) and residual (dynamic - static), each padded
for ``PAD_CUTOFF_PERIODS`` periods of the cut-off: the trend by repeated
point reflection about its end values (keeps value and slope; the static
curve's low-frequency shape continues smoothly), the residual by a sinusoid
at its dominant frequency above the cut-off, fitted over its last period and
faded out with a half-cosine taper (keeps value, slope and level). The
transients then fall in the padding, which is cut away.

What the high-pass cannot separate: sharp features of the static curve itself
have content above the cut-off and stay in the high-passed record. Each axle
entering or leaving the span puts a slope kink in the static curve; inside
the record that kink alone gives max |HP(static)| / max static at 2 Hz of
0.011, 0.034 and 0.061 at 20, 60 and 120 km/h for the paper's two-axle truck
(6.25 m, 27/73 % load split) on its 30 m span with 10 m approaches, versus
< 0.005 for one load on a record that starts and ends with the crossing (the
edge kinks are absorbed by the padding). That bias belongs to Eq. 10, not to
the padding; compare with ``"definition"``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from tivbi import validate
from tivbi.errors import InputError

METHODS = ("highpass", "definition", "jtg-j21")
DEFAULT_CUTOFF_HZ = 2.0
DEFAULT_ORDER = 4
AUTO_RANGE_HZ = (0.2, 10.0)
AUTO_BELOW_BRIDGE_FREQUENCY = 0.9  # the auto scan stays below 0.9 x the bridge's first frequency
AUTO_BELOW_NYQUIST = 0.9  # ... and below 0.9 x the Nyquist frequency
AUTO_GRID_POINTS = 48
PAD_CUTOFF_PERIODS = 4.0
VALLEY_PROMINENCE = 1e-3
_UNIFORM_RTOL = 1e-6


class ImpactFactorUndefined(InputError):
    """The impact factor by this method is not defined for this record (the message says why)."""


@dataclass(frozen=True, eq=False)
class ImpactFactor:
    """An impact factor and the signals it was computed from (for Fig. 11-style plots).

    ``peak_m`` is the numerator of the method (max |high-passed| for
    ``"highpass"``, the maximum dynamic deflection otherwise) and
    ``peak_time_s`` its time. Filter fields are ``None`` for the methods that
    do not filter; ``valley_*`` only for ``"jtg-j21"``. ``cutoff_rule`` is
    ``"fixed"``, ``"auto"`` (a root of the auto rule was found) or
    ``"auto-closest"`` (no root in the scanned range: the scanned cut-off whose
    low-pass maximum came closest to the static maximum); ``cutoff_residual_m``
    is max(low-pass) - max(static) at the cut-off used.
    """

    value: float
    method: str
    t: np.ndarray
    dynamic_m: np.ndarray
    static_m: np.ndarray
    static_max_m: float
    dynamic_max_m: float
    peak_m: float
    peak_time_s: float
    cutoff_hz: float | None = None
    cutoff_rule: str | None = None
    filter_order: int | None = None
    highpass_m: np.ndarray | None = None
    lowpass_m: np.ndarray | None = None
    cutoff_residual_m: float | None = None
    valley_m: float | None = None
    valley_time_s: float | None = None


def impact_factor(
    result,
    method: str = "highpass",
    cutoff_hz: float | str = DEFAULT_CUTOFF_HZ,
    *,
    order: int = DEFAULT_ORDER,
    bridge_frequency_hz: float | None = None,
    auto_range_hz: tuple[float, float] = AUTO_RANGE_HZ,
) -> ImpactFactor:
    """Impact factor of a simulation result.

    ``result`` is any object with ``t`` (s), ``midspan_deflection_m`` and
    ``static_midspan_deflection_m`` (m, downward positive), all of shape (nt,).
    The other arguments are those of :func:`impact_factor_from_signals`.
    """
    signals = []
    for name in ("t", "midspan_deflection_m", "static_midspan_deflection_m"):
        if not hasattr(result, name):
            raise InputError(
                f"result = {type(result).__name__} object: it has no attribute {name!r}; "
                "expected t, midspan_deflection_m and static_midspan_deflection_m"
            )
        signals.append(getattr(result, name))
    return impact_factor_from_signals(
        *signals,
        method=method,
        cutoff_hz=cutoff_hz,
        order=order,
        bridge_frequency_hz=bridge_frequency_hz,
        auto_range_hz=auto_range_hz,
    )


def impact_factor_from_signals(
    t,
    dynamic_m,
    static_m,
    method: str = "highpass",
    cutoff_hz: float | str = DEFAULT_CUTOFF_HZ,
    *,
    order: int = DEFAULT_ORDER,
    bridge_frequency_hz: float | None = None,
    auto_range_hz: tuple[float, float] = AUTO_RANGE_HZ,
) -> ImpactFactor:
    """Impact factor from arrays: ``t`` (s), ``dynamic_m`` and ``static_m`` (m), each (nt,).

    ``cutoff_hz`` (a number in (0, Nyquist) or ``"auto"``), ``order``,
    ``bridge_frequency_hz`` and ``auto_range_hz`` are used by ``"highpass"``
    only. Raises ``ValueError`` naming the field, its value and what is accepted.
    """
    if method not in METHODS:
        raise InputError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    t, dynamic, static, fs_hz = _check_signals(t, dynamic_m, static_m)
    static_max = float(static.max())
    i_dyn = int(np.argmax(dynamic))
    common = dict(
        method=method,
        t=t,
        dynamic_m=dynamic,
        static_m=static,
        static_max_m=static_max,
        dynamic_max_m=float(dynamic[i_dyn]),
    )
    if method == "definition":
        return ImpactFactor(
            value=float(dynamic[i_dyn]) / static_max - 1.0,
            peak_m=float(dynamic[i_dyn]),
            peak_time_s=float(t[i_dyn]),
            **common,
        )
    if method == "jtg-j21":
        return _jtg_j21(t, dynamic, i_dyn, common)
    _check_order(order)
    if isinstance(cutoff_hz, str):
        if cutoff_hz != "auto":
            raise InputError(f"cutoff_hz = {cutoff_hz!r}: must be a frequency in Hz or 'auto'")
        cutoff, _, rule = auto_cutoff_hz(
            t, dynamic, static, order=order, bridge_frequency_hz=bridge_frequency_hz, auto_range_hz=auto_range_hz
        )
    else:
        cutoff, rule = _check_cutoff(cutoff_hz, fs_hz), "fixed"
    highpass = zero_phase_highpass(dynamic, static, fs_hz, cutoff, order)
    lowpass = dynamic - highpass
    i_hp = int(np.argmax(np.abs(highpass)))
    peak = float(abs(highpass[i_hp]))
    return ImpactFactor(
        value=peak / static_max,
        peak_m=peak,
        peak_time_s=float(t[i_hp]),
        cutoff_hz=cutoff,
        cutoff_rule=rule,
        filter_order=order,
        highpass_m=highpass,
        lowpass_m=lowpass,
        cutoff_residual_m=float(lowpass.max()) - static_max,
        **common,
    )


def zero_phase_highpass(dynamic_m, static_m, fs_hz: float, cutoff_hz: float, order: int = DEFAULT_ORDER) -> np.ndarray:
    """Zero-phase Butterworth high-pass of a uniformly sampled dynamic record.

    ``static_m`` only shapes the edge padding (see the module doc). The
    forward-backward pass squares the magnitude response:
    |H(f)|^2 = 1 / (1 + (cutoff_hz / f)^(2 order)).
    """
    from scipy.signal import butter, sosfiltfilt  # lazy: scipy.signal takes ~1 s to import (tivbi --help)

    dynamic = np.asarray(dynamic_m, dtype=float)
    static = np.asarray(static_m, dtype=float)
    if dynamic.ndim != 1 or dynamic.shape != static.shape or dynamic.size < 3:
        raise InputError(
            f"dynamic_m, static_m: shapes {dynamic.shape}, {static.shape}; must be equal and 1-D "
            "with at least 3 samples"
        )
    if not (isinstance(fs_hz, (int, float)) and math.isfinite(fs_hz) and fs_hz > 0.0):
        raise InputError(f"fs_hz = {fs_hz!r}: must be a positive sampling frequency in Hz")
    _check_order(order)
    cutoff_hz = _check_cutoff(cutoff_hz, fs_hz)
    sos = butter(order, cutoff_hz, btype="highpass", fs=fs_hz, output="sos")
    npad = math.ceil(PAD_CUTOFF_PERIODS * fs_hz / cutoff_hz)
    residual = dynamic - static
    omega = 2.0 * math.pi * _dominant_frequency_hz(residual, fs_hz, cutoff_hz) / fs_hz  # rad per sample
    padded = _point_reflection(static, npad) + np.concatenate(
        [
            _sinusoid_continuation(residual[::-1], npad, omega)[::-1],
            residual,
            _sinusoid_continuation(residual, npad, omega),
        ]
    )
    return sosfiltfilt(sos, padded, padtype=None)[npad : npad + dynamic.size]


def auto_cutoff_hz(
    t,
    dynamic_m,
    static_m,
    *,
    order: int = DEFAULT_ORDER,
    bridge_frequency_hz: float | None = None,
    auto_range_hz: tuple[float, float] = AUTO_RANGE_HZ,
) -> tuple[float, float, str]:
    """The paper's cut-off rule: the low-pass part (dynamic - high-pass) peaks at the static maximum.

    With e(fc) = max(dynamic - highpass_fc(dynamic)) - max(static), the scan
    covers ``AUTO_GRID_POINTS`` log-spaced cut-offs from ``auto_range_hz[0]`` to
    the smallest of ``auto_range_hz[1]``, ``AUTO_BELOW_BRIDGE_FREQUENCY`` x
    ``bridge_frequency_hz`` (if given) and ``AUTO_BELOW_NYQUIST`` x Nyquist.
    e rises from negative (a low cut-off leaves only part of the static curve
    in the low-pass) to positive (a cut-off near the bridge frequency lets the
    vibration into it), but not monotonically: the zero-phase low-pass
    overshoots sharp static features and e can cross zero several times. The
    cut-off is the *last* up-crossing of e in the range (the highest cut-off
    whose low-pass part still peaks at, not above, the static maximum, so the
    high-pass keeps as little quasi-static content as the rule allows),
    refined by Brent's method to 1e-6 relative. If e has no up-crossing in the
    range (the low-pass part exceeds the static maximum at every scanned
    cut-off, or never reaches it), the scanned cut-off with the smallest |e|
    is returned with rule ``"auto-closest"`` and a ``RuntimeWarning``.

    Returns (cut-off in Hz, e at that cut-off in m, rule).
    """
    from scipy.optimize import brentq  # lazy, as in zero_phase_highpass

    t, dynamic, static, fs_hz = _check_signals(t, dynamic_m, static_m)
    _check_order(order)
    lo, hi = _auto_range(auto_range_hz, bridge_frequency_hz, fs_hz)
    static_max = float(static.max())

    def excess(fc: float) -> float:
        return float((dynamic - zero_phase_highpass(dynamic, static, fs_hz, fc, order)).max()) - static_max

    grid = np.geomspace(lo, hi, AUTO_GRID_POINTS)
    e = np.array([excess(fc) for fc in grid])
    crossing = np.flatnonzero((e[:-1] <= 0.0) & (e[1:] > 0.0))
    if crossing.size:
        k = int(crossing[-1])
        fc = float(brentq(excess, grid[k], grid[k + 1], xtol=1e-9, rtol=1e-6))
        return fc, excess(fc), "auto"
    k = int(np.argmin(np.abs(e)))
    warnings.warn(
        f"cutoff_hz = 'auto': the low-pass maximum does not rise through the static maximum "
        f"({static_max:.6g} m) between {lo:.4g} and {hi:.4g} Hz (excess {e[0]:.3g} m at {lo:.4g} Hz, "
        f"{e[-1]:.3g} m at {hi:.4g} Hz); using the closest, {grid[k]:.4g} Hz",
        RuntimeWarning,
        stacklevel=3,
    )
    return float(grid[k]), float(e[k]), "auto-closest"


def _jtg_j21(t, dynamic, i_peak: int, common: dict) -> ImpactFactor:
    from scipy.signal import find_peaks  # lazy, as in zero_phase_highpass

    f_dmax = float(dynamic[i_peak])
    if not f_dmax > 0.0:
        raise ImpactFactorUndefined(
            f"dynamic_m: its maximum is {f_dmax!r} m; method 'jtg-j21' needs a positive (downward) peak deflection"
        )
    valleys, _ = find_peaks(-dynamic, prominence=VALLEY_PROMINENCE * f_dmax)
    after, before = valleys[valleys > i_peak], valleys[valleys < i_peak]
    if after.size:
        i_valley = int(after[0])
    elif before.size:
        i_valley = int(before[-1])
    else:
        raise ImpactFactorUndefined(
            "dynamic_m: no vibration valley (local minimum with prominence >= "
            f"{VALLEY_PROMINENCE:g} x the peak {f_dmax:.6g} m) around the peak; method 'jtg-j21' "
            "needs an oscillating record"
        )
    f_dmin = float(dynamic[i_valley])
    center = 0.5 * (f_dmax + f_dmin)
    if not center > 0.0:
        raise ImpactFactorUndefined(
            f"dynamic_m: the amplitude centre (f_dmax + f_dmin)/2 = {center!r} m at the peak must be "
            "positive for method 'jtg-j21'"
        )
    return ImpactFactor(
        value=f_dmax / center - 1.0,
        peak_m=f_dmax,
        peak_time_s=float(t[i_peak]),
        valley_m=f_dmin,
        valley_time_s=float(t[i_valley]),
        **common,
    )


def _point_reflection(x: np.ndarray, npad: int) -> np.ndarray:
    """``x`` with ``npad`` samples added at each end by repeated point reflection about its end values.

    The continuation keeps the value and the slope at each end.
    """
    y = x
    while (y.size - x.size) // 2 < npad:
        y = np.concatenate([2.0 * y[0] - y[:0:-1], y, 2.0 * y[-1] - y[-2::-1]])
    offset = (y.size - x.size) // 2
    return y[offset - npad : offset + x.size + npad]


def _dominant_frequency_hz(x: np.ndarray, fs_hz: float, above_hz: float) -> float:
    """Frequency of the largest spectral peak of ``x`` above ``above_hz`` (Hann window, 8x zero padding)."""
    nfft = 1 << int(math.ceil(math.log2(8 * x.size)))
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size), nfft))
    f = np.fft.rfftfreq(nfft, 1.0 / fs_hz)
    band = f > above_hz
    return float(f[band][np.argmax(spectrum[band])])


def _sinusoid_continuation(x: np.ndarray, npad: int, omega: float) -> np.ndarray:
    """``npad`` samples continuing ``x`` past its last sample as a fading sinusoid.

    Over the last period (2 pi / omega samples) x is fitted by least squares
    with x_end + A (cos(omega s) - 1) + B sin(omega s), s counted back from the
    end, so the continuation starts at x's last value with the fitted slope;
    the sinusoid then fades to its mean (x_end - A) with a half-cosine taper
    over the padding, which adds no content near or below the cut-off.
    """
    m = min(x.size, max(3, math.ceil(2.0 * math.pi / omega) + 1))
    s = -np.arange(m)[::-1].astype(float)
    basis = np.column_stack([np.cos(omega * s) - 1.0, np.sin(omega * s)])
    (a, b), *_ = np.linalg.lstsq(basis, x[-m:] - x[-1], rcond=None)
    s = np.arange(1, npad + 1, dtype=float)
    taper = 0.5 * (1.0 + np.cos(np.pi * s / npad))
    return x[-1] - a + (a * np.cos(omega * s) + b * np.sin(omega * s)) * taper


def _check_signals(t, dynamic_m, static_m):
    t, dynamic, static = (
        validate.history(name, value, min_samples=3)
        for name, value in (("t", t), ("dynamic_m", dynamic_m), ("static_m", static_m))
    )
    for name, a in (("dynamic_m", dynamic), ("static_m", static)):
        if a.shape != t.shape:
            raise InputError(f"{name}: shape {a.shape}; must match t's shape {t.shape}")
    dt = np.diff(t)
    if not np.all(dt > 0.0):
        i = int(np.flatnonzero(dt <= 0.0)[0])
        raise InputError(f"t[{i}:{i + 2}] = {t[i : i + 2].tolist()}: t must be strictly increasing")
    step = (t[-1] - t[0]) / (t.size - 1)
    deviation = float(np.max(np.abs(dt - step)))
    if deviation > _UNIFORM_RTOL * step:
        raise InputError(
            f"t: time steps vary by up to {deviation:.3g} s around {step:.6g} s; "
            f"t must be uniformly sampled (relative tolerance {_UNIFORM_RTOL:g})"
        )
    static_max = float(static.max())
    if not static_max > 0.0:
        raise ImpactFactorUndefined(
            f"static_m: its maximum is {static_max!r} m; must be positive (downward deflection "
            "under the static wheel loads)"
        )
    return t, dynamic, static, 1.0 / step


def _check_order(order) -> None:
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 1 <= order <= 10:
        raise InputError(f"order = {order!r}: the Butterworth order must be an integer from 1 to 10")


def _check_cutoff(cutoff_hz, fs_hz: float) -> float:
    nyquist = 0.5 * fs_hz
    try:
        fc = float(cutoff_hz)
    except (TypeError, ValueError):
        raise InputError(f"cutoff_hz = {cutoff_hz!r}: must be a frequency in Hz or 'auto'") from None
    if not (math.isfinite(fc) and 0.0 < fc < nyquist):
        raise InputError(
            f"cutoff_hz = {cutoff_hz!r}: must be in (0, {nyquist:.6g}) Hz, the Nyquist frequency "
            f"of this record (sampled at {fs_hz:.6g} Hz), or 'auto'"
        )
    return fc


def _auto_range(auto_range_hz, bridge_frequency_hz, fs_hz: float) -> tuple[float, float]:
    try:
        lo, hi = (float(f) for f in auto_range_hz)
    except (TypeError, ValueError):
        raise InputError(f"auto_range_hz = {auto_range_hz!r}: must be two frequencies (low, high) in Hz") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
        raise InputError(f"auto_range_hz = {auto_range_hz!r}: must satisfy 0 < low < high (Hz)")
    if bridge_frequency_hz is not None:
        try:
            f1 = float(bridge_frequency_hz)
        except (TypeError, ValueError):
            f1 = math.nan
        if not (math.isfinite(f1) and f1 > 0.0):
            raise InputError(
                f"bridge_frequency_hz = {bridge_frequency_hz!r}: must be a positive frequency in Hz or None"
            )
        hi = min(hi, AUTO_BELOW_BRIDGE_FREQUENCY * f1)
    hi = min(hi, AUTO_BELOW_NYQUIST * 0.5 * fs_hz)
    if not lo < hi:
        raise InputError(
            f"auto_range_hz = {auto_range_hz!r}: the scan range ends at {hi:.4g} Hz (bounded by "
            f"{AUTO_BELOW_BRIDGE_FREQUENCY:g} x bridge_frequency_hz = {bridge_frequency_hz!r} and "
            f"{AUTO_BELOW_NYQUIST:g} x the Nyquist frequency {0.5 * fs_hz:.4g} Hz), at or below its "
            f"low end {lo:.4g} Hz"
        )
    return lo, hi
