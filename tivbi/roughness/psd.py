"""Road displacement PSDs (ISO 8608 = GB/T 7031-2005) and two-track coherence models.

Symbols follow the paper (Chen et al. 2025, Eq. 3): Gd(n) = Gd(n0) (n / n0)^-w with
spatial frequency n in cycles/m, n0 = 0.1 cycles/m, w = 2, Gd in m^3 (m^2 per cycle/m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tivbi import validate
from tivbi.errors import InputError

GRADES = "ABCDEFGH"
"""ISO 8608 road classes, best (A) to worst (H)."""

N0_CPM = 0.1
"""Reference spatial frequency n0 (cycles/m)."""

DEFAULT_BAND_CPM = (0.011, 2.83)
"""Default generation band [n1, n2] (cycles/m): wavelengths 0.35 m to 91 m."""


def grade_gd0_m3(grade: str) -> float:
    """Geometric-mean Gd(n0) (m^3) of ISO 8608 class ``grade``: 16e-6 * 4^k for A, B, C, ..."""
    if not isinstance(grade, str) or len(grade) != 1 or grade.upper() not in GRADES:
        raise InputError(f"grade={grade!r} is not an ISO 8608 class; accepted: {', '.join(GRADES)}")
    return 16e-6 * 4.0 ** GRADES.index(grade.upper())


def _positive(name: str, value: float) -> float:
    return validate.number(name, value, minimum=0.0, strict=True)


def check_band(band_cpm) -> tuple[float, float]:
    """Validate a spatial-frequency band (n1, n2) in cycles/m with 0 < n1 < n2."""
    try:
        n1, n2 = (float(v) for v in band_cpm)
    except (TypeError, ValueError):
        raise InputError(f"band_cpm={band_cpm!r} must be two numbers (n1, n2) in cycles/m") from None
    if not (np.isfinite(n1) and np.isfinite(n2) and 0.0 < n1 < n2):
        raise InputError(f"band_cpm={band_cpm!r} must satisfy 0 < n1 < n2 (cycles/m), both finite")
    return n1, n2


@dataclass(frozen=True)
class RoadPSD:
    """One-sided displacement PSD Gd(n) = Gd(n0) (n/n0)^-w inside ``band_cpm``, 0 outside.

    ``gd0_m3``: Gd(n0) in m^3; ``waviness``: w; ``n0_cpm``: n0 (cycles/m);
    ``band_cpm``: (n1, n2) in cycles/m.
    """

    gd0_m3: float
    waviness: float = 2.0
    n0_cpm: float = N0_CPM
    band_cpm: tuple[float, float] = DEFAULT_BAND_CPM

    def __post_init__(self) -> None:
        object.__setattr__(self, "gd0_m3", _positive("gd0_m3", self.gd0_m3))
        object.__setattr__(self, "waviness", _positive("waviness", self.waviness))
        object.__setattr__(self, "n0_cpm", _positive("n0_cpm", self.n0_cpm))
        object.__setattr__(self, "band_cpm", check_band(self.band_cpm))

    @classmethod
    def from_grade(cls, grade: str, **kwargs) -> RoadPSD:
        """The ISO 8608 class mean: Gd(n0) = 16, 64, 256, ... e-6 m^3 for A, B, C, ..."""
        return cls(grade_gd0_m3(grade), **kwargs)

    def __call__(self, n_cpm) -> np.ndarray:
        """Gd(n) in m^3 at spatial frequencies ``n_cpm`` (cycles/m); 0 outside the band."""
        n = np.asarray(n_cpm, dtype=float)
        n1, n2 = self.band_cpm
        inside = (n >= n1) & (n <= n2)
        safe = np.where(inside, n, self.n0_cpm)
        return np.where(inside, self.gd0_m3 * (safe / self.n0_cpm) ** (-self.waviness), 0.0)

    def integral_m2(self, n_lo_cpm, n_hi_cpm) -> np.ndarray:
        """Exact integral of Gd over [n_lo, n_hi] (clipped to the band), m^2: a variance."""
        n1, n2 = self.band_cpm
        lo = np.clip(np.asarray(n_lo_cpm, dtype=float), n1, n2)
        hi = np.clip(np.asarray(n_hi_cpm, dtype=float), n1, n2)
        w, n0 = self.waviness, self.n0_cpm
        if np.isclose(w, 1.0):
            return self.gd0_m3 * n0 * np.log(hi / lo)
        return self.gd0_m3 * n0**w * (hi ** (1.0 - w) - lo ** (1.0 - w)) / (1.0 - w)

    @property
    def variance_m2(self) -> float:
        """sigma^2 = integral of Gd over the whole band (m^2)."""
        return float(self.integral_m2(*self.band_cpm))


# Loehe & Zehelein (2005), as tabulated in Project Chrono's RandomSurfaceTerrain
# (src/chrono_vehicle/terrain/RandomSurfaceTerrain.cpp): (Omega_p in rad/m, p) per class.
LOHE_ZEHELEIN_PARAMETERS = {
    "A": (8.5, 3.5),
    "B": (5.3, 2.2),
    "C": (3.0, 1.3),
    "D": (1.6, 0.8),
    "E": (0.8, 0.5),
}


@dataclass(frozen=True)
class LoheZeheleinCoherence:
    """Two-track coherence Xi(Omega) = [1 + (Omega b^a / Omega_p)^w]^-p.

    Omega = 2 pi n (rad/m), b = track width (m).  Parameters ``omega_p_rad_m``
    (Omega_p, rad/m), ``p``, ``a`` and ``waviness`` (w).  Xi is taken as the real
    (ordinary, not squared) coherence S_LR / Gd; the squared coherence is Xi^2.
    """

    omega_p_rad_m: float
    p: float
    a: float = 1.0
    waviness: float = 2.0

    def __post_init__(self) -> None:
        for name in ("omega_p_rad_m", "p", "a", "waviness"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))

    @classmethod
    def for_grade(cls, grade: str, waviness: float = 2.0) -> LoheZeheleinCoherence:
        """Published parameters for ISO classes A-E (a = 1)."""
        grade_gd0_m3(grade)
        key = grade.upper()
        if key not in LOHE_ZEHELEIN_PARAMETERS:
            raise InputError(
                f"grade={grade!r}: the Loehe-Zehelein coherence is published for classes "
                f"{', '.join(LOHE_ZEHELEIN_PARAMETERS)} only; pass coherence="
                "LoheZeheleinCoherence(omega_p_rad_m, p) explicitly or use tracks='3d'"
            )
        omega_p, p = LOHE_ZEHELEIN_PARAMETERS[key]
        return cls(omega_p, p, 1.0, waviness)

    def __call__(self, n_cpm, track_m: float) -> np.ndarray:
        """Xi at spatial frequencies ``n_cpm`` (cycles/m) for track width ``track_m`` (m)."""
        omega = 2.0 * np.pi * np.asarray(n_cpm, dtype=float)
        return (1.0 + (omega * track_m**self.a / self.omega_p_rad_m) ** self.waviness) ** (-self.p)


def isotropic_coherence(n_cpm, separation_m: float, waviness: float = 2.0) -> np.ndarray:
    """Real coherence between parallel lines ``separation_m`` apart on an isotropic surface.

    For the 2D spectrum S(kappa) ~ kappa^-(w+1), whose line PSD is ~ n^-w:
    gamma(n, d) = 2 (X/2)^(w/2) K_{w/2}(X) / Gamma(w/2), X = 2 pi n d
    (w = 2: X K1(X)); Kamash & Robson (1978), J. Sound Vib. 57, 89.
    """
    from scipy.special import gamma, kv

    nu = 0.5 * waviness
    x = 2.0 * np.pi * np.abs(np.asarray(n_cpm, dtype=float)) * abs(float(separation_m))
    with np.errstate(invalid="ignore", over="ignore"):
        value = 2.0 * (0.5 * x) ** nu * kv(nu, x) / gamma(nu)
    return np.where(x > 0.0, np.nan_to_num(value, nan=0.0), 1.0)
