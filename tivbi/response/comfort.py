"""Ride comfort of an acceleration history: ISO 2631-1:1997 frequency weighting, r.m.s., VDV, MTVV.

Accelerations are in m/s^2 (``a_m_s2``), uniformly sampled at ``dt_s``; the
vibration dose value is in m/s^1.75.

Weightings (ISO 2631-1:1997 Annex A, Table A.2; the same parameters are
ISO 8041's). Each is the product of analogue transfer functions in
p = j 2 pi f, omega_i = 2 pi f_i:

* band limiting, 2nd-order Butterworth high-pass at f1 and low-pass at f2:
  H_h = 1 / (1 + sqrt(2) omega1/p + (omega1/p)^2),
  H_l = 1 / (1 + sqrt(2) p/omega2 + (p/omega2)^2);
* acceleration-velocity transition:
  H_t = (1 + p/omega3) / (1 + p/(Q4 omega4) + (p/omega4)^2);
* upward step (Wk only here):
  H_s = (1 + p/(Q5 omega5) + (p/omega5)^2) / (1 + p/(Q6 omega6) + (p/omega6)^2) (omega5/omega6)^2.

============  =====  =====  =====  =====  ====  =====  ====  =====  ====
weighting     f1 Hz  f2 Hz  f3 Hz  f4 Hz  Q4    f5 Hz  Q5    f6 Hz  Q6
============  =====  =====  =====  =====  ====  =====  ====  =====  ====
Wk (z axis)   0.4    100    12.5   12.5   0.63  2.37   0.91  3.35   0.91
Wd (x, y)     0.4    100    2.0    2.0    0.63  -      -     -      -
Wc (seat x)   0.4    100    8.0    8.0    0.63  -      -     -      -
============  =====  =====  =====  =====  ====  =====  ====  =====  ====

Wk is the principal weighting for vertical (z) vibration, Wd for horizontal
(x, y) vibration of seated, standing or recumbent persons (ISO 2631-1 §6.4,
Table 1); Wc for the seat-back x axis. Their magnitudes are tabulated in
ISO 2631-1 Table 3; :func:`weighting_response` reproduces that table within
0.3 % (Wk) and 1.2 % (Wd) at the nominal third-octave centres 0.5-80 Hz.

Digital application, ``method``:

``"fft"`` (default)
    frequency-domain application of the analogue response: the record, zero
    padded by ``SETTLE_DECAYS`` decay times of the weighting's slowest pole
    (14 s for all three), is multiplied in the frequency domain by H(j 2 pi f)
    at the FFT bins and transformed back. That is the analogue weighting,
    exact at every frequency below Nyquist whatever the time step, applied
    causally from rest at the first sample (no wrap-around); the output
    samples past the record's end are dropped.
``"bilinear"``
    a causal IIR filter (``scipy.signal.sosfilt``) of second-order sections,
    each made digital by the bilinear transform prewarped at its own corner
    (f1, f2, f4 and sqrt(f5 f6)): exact at those corners, with the frequency
    axis compressed towards Nyquist elsewhere: against the analogue
    weighting, Wk and Wd lose 0.35 % at 80 Hz for dt = 0.5 ms, 1.4 % for
    dt = 1 ms and 9 % for dt = 2.5 ms (under 0.1 % up to 16 Hz for dt <= 1 ms).
    It needs f2 = 100 Hz below Nyquist (dt < 5 ms).

Both start from rest: a record that starts abruptly away from zero (or a
sine that starts at t = 0) gives the weighting's start-up transient, as a
meter switched on at t = 0 would. Content above Nyquist cannot be weighted:
the standard's range, 0.5-80 Hz, needs dt <= 1/160 s.

Values (ISO 2631-1 §6): the weighted r.m.s. a_w = (1/T integral a_w(t)^2 dt)^(1/2)
(§6.1, Eq. 1) over the record's duration T = n dt; the crest factor
max |a_w| / a_w (§6.2.1: the basic method normally suffices for crest factors
<= 9); the running r.m.s. with linear integration over tau = 1 s and its
maximum, the MTVV (§6.3.1, Eq. 2); the VDV (integral a_w(t)^4 dt)^(1/4) (§6.3.2,
Eq. 5); the additional methods are recommended when MTVV / a_w > 1.5 or
VDV / (a_w T^(1/4)) > 1.75 (§6.3.3, Eqs. 6-7). Integrals are sums x dt.
:data:`COMFORT_REACTIONS` is the informative scale of Annex C.2.3 for public
transport (overlapping ranges of a_w, m/s^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tivbi.errors import InputError
from tivbi.validate import choice, history, number

WEIGHTINGS = ("Wk", "Wd", "Wc")
METHODS = ("fft", "bilinear")
DEFAULT_TAU_S = 1.0
SETTLE_DECAYS = 25.0  # zero padding of the "fft" method: e^-25 = 1.4e-11 of the slowest pole's response left
CREST_FACTOR_LIMIT = 9.0
MTVV_RATIO_LIMIT = 1.5
VDV_RATIO_LIMIT = 1.75


@dataclass(frozen=True)
class WeightingParameters:
    """ISO 2631-1 Table A.2 parameters of a weighting (Hz; ``None`` for a section the weighting lacks)."""

    f1_hz: float
    f2_hz: float
    f3_hz: float | None
    f4_hz: float | None
    q4: float | None
    f5_hz: float | None = None
    q5: float | None = None
    f6_hz: float | None = None
    q6: float | None = None


#: ISO 2631-1:1997 Table A.2 parameters of the weightings provided (ISO 8041 lists the same).
WEIGHTING_PARAMETERS = {
    "Wk": WeightingParameters(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": WeightingParameters(0.4, 100.0, 2.0, 2.0, 0.63),
    "Wc": WeightingParameters(0.4, 100.0, 8.0, 8.0, 0.63),
}

#: ISO 2631-1:1997 Annex C.2.3 (informative): likely reactions to total weighted r.m.s. values, m/s^2.
COMFORT_REACTIONS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


@dataclass(frozen=True, eq=False)
class ComfortReport:
    """ISO 2631-1 values of one acceleration history (see :func:`comfort_report`).

    ``weighted_m_s2`` is the weighted history; ``rms_m_s2`` a_w,
    ``vdv_m_s1_75`` the VDV, ``peak_m_s2`` max |a_w|, ``crest_factor``
    peak / a_w, ``mtvv_m_s2`` the maximum 1 s running r.m.s.;
    ``mtvv_ratio`` = MTVV / a_w and ``vdv_ratio`` = VDV / (a_w T^(1/4)) with
    the standard's limits 1.5 and 1.75; ``basic_method_sufficient`` is True
    when the crest factor is <= 9 and both ratios are within their limits
    (§6.2.1, §6.3.3); ``reactions`` the Annex C.2.3 labels whose ranges hold
    a_w. ``weighting`` is ``None`` for a history given already weighted.
    """

    weighting: str | None
    method: str | None
    dt_s: float
    duration_s: float
    weighted_m_s2: np.ndarray
    rms_m_s2: float
    vdv_m_s1_75: float
    peak_m_s2: float
    crest_factor: float
    mtvv_m_s2: float
    tau_s: float
    mtvv_ratio: float
    vdv_ratio: float
    basic_method_sufficient: bool
    reactions: tuple[str, ...]


def weighting_response(f_hz, weighting: str = "Wk") -> np.ndarray:
    """The analogue weighting H(j 2 pi f) (complex, dimensionless) at frequencies ``f_hz`` (Hz, >= 0).

    |H| is the ISO 2631-1 Table 3 weighting factor (e.g. Wk: 0.482 at 1 Hz,
    1.039 at 5 Hz, 0.768 at 16 Hz).
    """
    params = WEIGHTING_PARAMETERS[_weighting(weighting)]
    try:
        f = np.asarray(f_hz, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"f_hz = {f_hz!r}: must be a frequency in Hz or an array of them") from None
    if not np.all(np.isfinite(f) & (f >= 0.0)):
        raise InputError(f"f_hz = {f_hz!r}: frequencies must be finite and >= 0 Hz")
    s = 2j * math.pi * f
    h = np.ones(f.shape, dtype=complex)
    for b, a, _ in _analogue_sections(params):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return h


def weighting_sos(dt_s: float, weighting: str = "Wk") -> np.ndarray:
    """Second-order sections (``scipy.signal.sosfilt`` form) of the ``"bilinear"`` realisation at step ``dt_s``.

    Each analogue section is made digital by the bilinear transform prewarped
    at its corner frequency; needs every corner (f2 = 100 Hz the highest)
    below the Nyquist frequency 1 / (2 dt_s).
    """
    from scipy.signal import bilinear, tf2sos  # lazy: scipy.signal takes ~1 s to import

    dt = _dt(dt_s)
    name = _weighting(weighting)
    nyquist = 0.5 / dt
    rows = []
    for b, a, f_warp in _analogue_sections(WEIGHTING_PARAMETERS[name]):
        if not f_warp < nyquist:
            raise InputError(
                f"dt_s = {dt_s!r}: method 'bilinear' needs the {name} corner at {f_warp:g} Hz below the "
                f"Nyquist frequency, {nyquist:.6g} Hz here (dt_s < {0.5 / f_warp:.6g} s); "
                "method 'fft' takes any time step"
            )
        w = 2.0 * math.pi * f_warp
        fs_warped = w / (2.0 * math.tan(0.5 * w * dt))  # scipy's bilinear uses s = 2 fs (z - 1) / (z + 1)
        bz, az = bilinear(b, a, fs=fs_warped)
        rows.append(tf2sos(bz, az))
    return np.vstack(rows)


def weighted_acceleration(a_m_s2, dt_s: float, weighting: str = "Wk", *, method: str = "fft") -> np.ndarray:
    """The ISO 2631-1 frequency-weighted history a_w (m/s^2) of ``a_m_s2`` (m/s^2, 1-D, step ``dt_s`` s).

    ``weighting`` is ``"Wk"`` (vertical), ``"Wd"`` (horizontal) or ``"Wc"``;
    ``method`` ``"fft"`` (analogue response applied in the frequency domain)
    or ``"bilinear"`` (causal IIR filter); see the module doc.
    """
    a = history("a_m_s2", a_m_s2)
    dt = _dt(dt_s)
    name = _weighting(weighting)
    how = choice("method", method, METHODS, fold_case=True)
    if how == "bilinear":
        from scipy.signal import sosfilt  # lazy, as in weighting_sos

        return sosfilt(weighting_sos(dt, name), a)
    from scipy.fft import irfft, next_fast_len, rfft, rfftfreq

    slowest = min(-np.roots(den).real.max() for _, den, _ in _analogue_sections(WEIGHTING_PARAMETERS[name]))
    n = a.size
    length = next_fast_len(n + math.ceil(SETTLE_DECAYS / slowest / dt), real=True)
    spectrum = rfft(a, length) * weighting_response(rfftfreq(length, dt), name)
    return irfft(spectrum, length)[:n]


def weighted_rms(a_m_s2, dt_s: float, weighting: str | None = "Wk", *, method: str = "fft") -> float:
    """Weighted r.m.s. a_w (m/s^2, ISO 2631-1 §6.1, Eq. 1) over the whole record.

    ``weighting=None`` takes ``a_m_s2`` as already weighted.
    """
    aw = _weighted(a_m_s2, dt_s, weighting, method)
    return float(np.sqrt(np.mean(aw * aw)))


def vdv(a_m_s2, dt_s: float, weighting: str | None = "Wk", *, method: str = "fft") -> float:
    """Vibration dose value (integral a_w^4 dt)^(1/4), m/s^1.75 (ISO 2631-1 §6.3.2, Eq. 5)."""
    aw = _weighted(a_m_s2, dt_s, weighting, method)
    return float(np.sum(aw**4) * _dt(dt_s)) ** 0.25


def crest_factor(a_m_s2, dt_s: float, weighting: str | None = "Wk", *, method: str = "fft") -> float:
    """max |a_w| / a_w r.m.s. (ISO 2631-1 §6.2.1); nan for a history that weights to zero."""
    aw = _weighted(a_m_s2, dt_s, weighting, method)
    rms = float(np.sqrt(np.mean(aw * aw)))
    return float(np.max(np.abs(aw))) / rms if rms > 0.0 else math.nan


def running_rms(
    a_m_s2, dt_s: float, weighting: str | None = "Wk", *, method: str = "fft", tau_s: float = DEFAULT_TAU_S
) -> np.ndarray:
    """Running r.m.s. of a_w with linear integration over the last ``tau_s`` (ISO 2631-1 §6.3.1, Eq. 2), m/s^2.

    The window is round(tau_s / dt_s) samples (at least one); before the
    record starts a_w is taken as zero, so the first tau_s ramps up.
    """
    aw = _weighted(a_m_s2, dt_s, weighting, method)
    return _running_rms(aw, _dt(dt_s), _tau(tau_s, dt_s))


def mtvv(
    a_m_s2, dt_s: float, weighting: str | None = "Wk", *, method: str = "fft", tau_s: float = DEFAULT_TAU_S
) -> float:
    """Maximum transient vibration value: the largest :func:`running_rms` (m/s^2, ISO 2631-1 §6.3.1)."""
    return float(running_rms(a_m_s2, dt_s, weighting, method=method, tau_s=tau_s).max())


def comfort_reactions(rms_m_s2: float) -> tuple[str, ...]:
    """The ISO 2631-1 Annex C.2.3 reactions whose a_w ranges [low, high) hold ``rms_m_s2`` (one or two)."""
    value = number("rms_m_s2", rms_m_s2, minimum=0.0, unit="m/s^2")
    return tuple(label for lo, hi, label in COMFORT_REACTIONS if lo <= value < hi)


def comfort_report(
    a_m_s2, dt_s: float, weighting: str | None = "Wk", *, method: str = "fft", tau_s: float = DEFAULT_TAU_S
) -> ComfortReport:
    """All the ISO 2631-1 values of one acceleration history (m/s^2, step ``dt_s``), weighted once."""
    dt = _dt(dt_s)
    name = None if weighting is None else _weighting(weighting)
    aw = _weighted(a_m_s2, dt, name, method)
    tau = _tau(tau_s, dt)
    duration = aw.size * dt
    rms = float(np.sqrt(np.mean(aw * aw)))
    peak = float(np.max(np.abs(aw)))
    dose = float(np.sum(aw**4) * dt) ** 0.25
    transient = float(_running_rms(aw, dt, tau).max())
    if rms > 0.0:
        crest, mtvv_ratio, vdv_ratio = peak / rms, transient / rms, dose / (rms * duration**0.25)
    else:
        crest = mtvv_ratio = vdv_ratio = math.nan
    sufficient = bool(crest <= CREST_FACTOR_LIMIT and mtvv_ratio <= MTVV_RATIO_LIMIT and vdv_ratio <= VDV_RATIO_LIMIT)
    return ComfortReport(
        weighting=name,
        method=None if name is None else choice("method", method, METHODS, fold_case=True),
        dt_s=dt,
        duration_s=duration,
        weighted_m_s2=aw,
        rms_m_s2=rms,
        vdv_m_s1_75=dose,
        peak_m_s2=peak,
        crest_factor=crest,
        mtvv_m_s2=transient,
        tau_s=tau * dt,
        mtvv_ratio=mtvv_ratio,
        vdv_ratio=vdv_ratio,
        basic_method_sufficient=sufficient,
        reactions=comfort_reactions(rms),
    )


def _analogue_sections(p: WeightingParameters):
    """(numerator, denominator, prewarp frequency Hz) of each second-order section, descending powers of s."""
    w1, w2 = 2.0 * math.pi * p.f1_hz, 2.0 * math.pi * p.f2_hz
    sections = [
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, math.sqrt(2.0) * w1, w1 * w1]), p.f1_hz),  # high-pass
        (np.array([w2 * w2]), np.array([1.0, math.sqrt(2.0) * w2, w2 * w2]), p.f2_hz),  # low-pass
    ]
    if p.f4_hz is not None:  # acceleration-velocity transition
        w3, w4 = 2.0 * math.pi * p.f3_hz, 2.0 * math.pi * p.f4_hz
        sections.append((np.array([w4 * w4 / w3, w4 * w4]), np.array([1.0, w4 / p.q4, w4 * w4]), p.f4_hz))
    if p.f6_hz is not None:  # upward step: (s^2 + w5/Q5 s + w5^2) / (s^2 + w6/Q6 s + w6^2)
        w5, w6 = 2.0 * math.pi * p.f5_hz, 2.0 * math.pi * p.f6_hz
        sections.append(
            (np.array([1.0, w5 / p.q5, w5 * w5]), np.array([1.0, w6 / p.q6, w6 * w6]), math.sqrt(p.f5_hz * p.f6_hz))
        )
    return sections


def _weighted(a_m_s2, dt_s, weighting, method) -> np.ndarray:
    if weighting is None:
        _dt(dt_s)
        return history("a_m_s2", a_m_s2)
    return weighted_acceleration(a_m_s2, dt_s, weighting, method=method)


def _running_rms(aw: np.ndarray, dt: float, window: int) -> np.ndarray:
    c = np.concatenate([[0.0], np.cumsum(aw * aw)])
    i = np.arange(1, aw.size + 1)
    sums = c[i] - c[np.maximum(i - window, 0)]
    return np.sqrt(np.maximum(sums, 0.0) / window)


def _weighting(weighting) -> str:
    return choice("weighting", weighting, WEIGHTINGS, fold_case=True)


def _dt(dt_s) -> float:
    return number("dt_s", dt_s, minimum=0.0, strict=True, unit="s")


def _tau(tau_s, dt_s) -> int:
    tau = number("tau_s", tau_s, minimum=0.0, strict=True, unit="s")
    return max(1, round(tau / _dt(dt_s)))
