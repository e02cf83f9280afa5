"""Synthesised road roughness: two wheel tracks ('2d', '3d', 'coherent') or a surface.

Harmonic superposition (paper Eq. 4): r(x) = sum_k a_k cos(2 pi n_k x + phi_k) with
n_k = n1 + (k + 1/2) dn, dn = (n2 - n1) / N, a_k = sqrt(2 * integral of Gd over bin k)
(so the variance is exactly the integral of Gd over the band) and phases phi_k drawn
from ``numpy.random.default_rng(seed)``.  Coordinates: x along the road (m), y across
it (m, positive to the left of a vehicle driving towards +x), r upwards (m).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from numbers import Integral

import numpy as np

from tivbi import validate
from tivbi.errors import InputError
from tivbi.resources import check_memory
from tivbi.roughness.harmonics import HarmonicSum
from tivbi.roughness.psd import (
    DEFAULT_BAND_CPM,
    N0_CPM,
    LoheZeheleinCoherence,
    RoadPSD,
    isotropic_coherence,
)

TRACK_MODELS = ("2d", "3d", "coherent", "surface")
"""'2d': left = right; '3d': independent tracks; 'coherent': Loehe-Zehelein coherence
between the tracks; 'surface': isotropic Gaussian surface r(x, y)."""


#: memory per harmonic while a road is synthesised (bytes): the bins, phases and
#: amplitudes, and per track and derivative a HarmonicSum's padded FFT grid (2N complex)
#: with its FFT temporaries (peak measured with tracemalloc at 2^20 harmonics: 368 B
#: for 'coherent', 313 B for '3d')
BYTES_PER_HARMONIC = 400.0
#: longest tyre contact patch (m) a moving average may stand for: truck tyre footprints
#: are 0.15-0.4 m long; a 1 m average already halves the road's 1 m waves and removes
#: every wave shorter than it, so a longer one would average the road away
MAX_PATCH_M = 1.0


def check_patch_m(name: str, value) -> float:
    """A tyre contact-patch length (m) for a moving average: 0 (none) to MAX_PATCH_M."""
    value = validate.number(name, value, minimum=0.0, unit="m")
    if value > MAX_PATCH_M:
        raise InputError(
            f"{name} = {value:g} m: longer than a tyre contact patch; a moving average over it removes every "
            f"road wave shorter than {value:g} m (the road is averaged away); accepted: 0 to {MAX_PATCH_M:g} m"
        )
    return value


def check_seed(seed) -> int:
    """A seed must be a non-negative integer (numpy.random.default_rng)."""
    if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
        raise InputError(f"seed={seed!r} must be a non-negative integer")
    return int(seed)


def finite_number(name: str, value, positive: bool = False, nonnegative: bool = False) -> float:
    """``value`` as a float, or InputError naming ``name`` if not finite (or not > 0 / >= 0)."""
    return validate.number(name, value, minimum=0.0 if positive or nonnegative else None, strict=positive)


def left_track_mask(y_m: np.ndarray, lane_center_m: float, track_m: float) -> np.ndarray:
    """True where y (m) is on the left track (y >= lane centre), False on the right.

    The two tracks lie at lane_center_m +/- track_m / 2; a y further than track_m from
    the centre is on neither and raises ValueError (use tracks='surface' for lanes).
    """
    offset = y_m - lane_center_m
    bad = np.abs(offset) > track_m
    if np.any(bad):
        raise InputError(
            f"y={float(np.asarray(y_m)[bad].flat[0])!r} m is more than track_m={track_m} m from "
            f"lane_center_m={lane_center_m}: a two-track model has tracks at "
            f"{lane_center_m} +/- {track_m / 2} m only; use tracks='surface' for several lanes"
        )
    return offset >= 0.0


@dataclass(frozen=True, eq=False)
class Roughness:
    """A seeded random road profile; ``profile(x, y)`` gives the elevation in m.

    grade: ISO 8608 class 'A'-'H' (Gd(n0) = 16e-6 * 4^k m^3), or None with ``gd0_m3``.
    tracks: '2d' (left = right), '3d' (independent phases per track, same PSD),
        'coherent' (Loehe-Zehelein coherence between the tracks), 'surface' (isotropic).
    seed: non-negative int for ``numpy.random.default_rng``; same seed, same road.
    gd0_m3, waviness, n0_cpm, band_cpm: Gd(n0) (m^3), w, n0 and (n1, n2) (cycles/m).
    n_harmonics: N; dn = (n2 - n1)/N; the profile repeats after 1/dn (1.45 km at 4096).
    track_m: wheel-track spacing b (m); the tracks lie at lane_center_m +/- b/2.
    patch_m: tyre contact-patch length (m) for a moving average along x (0: none).
    coherence: LoheZeheleinCoherence for 'coherent' (default: the grade's parameters).
    """

    grade: str | None = "B"
    tracks: str = "3d"
    seed: int = 7
    gd0_m3: float | None = None
    waviness: float = 2.0
    n0_cpm: float = N0_CPM
    band_cpm: tuple[float, float] = DEFAULT_BAND_CPM
    n_harmonics: int = 4096
    track_m: float = 1.8
    lane_center_m: float = 0.0
    patch_m: float = 0.0
    coherence: LoheZeheleinCoherence | None = None
    psd_model: RoadPSD = field(init=False, repr=False)
    frequencies_cpm: np.ndarray = field(init=False, repr=False)
    _tracks: dict | None = field(init=False, repr=False, default=None)
    _surface: tuple[np.ndarray, np.ndarray] | None = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        if self.tracks not in TRACK_MODELS:
            raise InputError(f"tracks={self.tracks!r} is not a track model; accepted: {', '.join(TRACK_MODELS)}")
        set_("seed", check_seed(self.seed))
        if self.gd0_m3 is None:
            psd = RoadPSD.from_grade(self.grade, waviness=self.waviness, n0_cpm=self.n0_cpm, band_cpm=self.band_cpm)
        else:
            if self.grade is not None:
                RoadPSD.from_grade(self.grade)  # validates the label
            psd = RoadPSD(self.gd0_m3, self.waviness, self.n0_cpm, self.band_cpm)
        set_("psd_model", psd)
        set_("grade", None if self.grade is None else self.grade.upper())
        if isinstance(self.n_harmonics, bool) or not isinstance(self.n_harmonics, Integral) or self.n_harmonics < 16:
            raise InputError(f"n_harmonics={self.n_harmonics!r} must be an integer >= 16")
        check_memory(
            f"n_harmonics = {self.n_harmonics}: the road's harmonics",
            BYTES_PER_HARMONIC * float(self.n_harmonics),
            "accepted: fewer harmonics (the default 4096 repeats the road only after 1.45 km)",
        )
        set_("track_m", finite_number("track_m", self.track_m, positive=True))
        set_("lane_center_m", finite_number("lane_center_m", self.lane_center_m))
        set_("patch_m", check_patch_m("patch_m", self.patch_m))
        if self.tracks == "coherent":
            if self.coherence is None:
                if self.grade is None:
                    raise InputError("tracks='coherent' with grade=None needs coherence=LoheZeheleinCoherence(...)")
                set_("coherence", LoheZeheleinCoherence.for_grade(self.grade, psd.waviness))
            elif not isinstance(self.coherence, LoheZeheleinCoherence):
                raise InputError(f"coherence={self.coherence!r} must be a LoheZeheleinCoherence")
        elif self.coherence is not None:
            raise InputError(f"coherence={self.coherence!r} applies to tracks='coherent' only, not {self.tracks!r}")
        self._synthesise()

    def _synthesise(self) -> None:
        n1, n2 = self.psd_model.band_cpm
        count = int(self.n_harmonics)
        dn = (n2 - n1) / count
        edges = n1 + dn * np.arange(count + 1)
        n = 0.5 * (edges[:-1] + edges[1:])
        amplitude = np.sqrt(2.0 * self.psd_model.integral_m2(edges[:-1], edges[1:]))
        amplitude *= np.sinc(n * self.patch_m)  # moving average over the patch: sin(pi n b)/(pi n b)
        object.__setattr__(self, "frequencies_cpm", n)
        rng = np.random.default_rng(self.seed)
        phase = lambda: np.exp(1j * rng.uniform(0.0, 2.0 * np.pi, count))  # noqa: E731
        n_first = n[0]
        if self.tracks == "surface":
            c = amplitude * phase()
            # direction psi of each wave from the x axis: p(psi) ~ cos^(w-1) psi, i.e.
            # sin^2 psi ~ Beta(1/2, w/2); for w = 2, sin psi is uniform on (-1, 1).
            from scipy.special import betaincinv

            s = np.sqrt(betaincinv(0.5, 0.5 * self.psd_model.waviness, rng.uniform(0.0, 1.0, count)))
            s *= rng.choice([-1.0, 1.0], count)
            object.__setattr__(self, "_surface", (c, n * s / np.sqrt(1.0 - s * s)))
            return
        if self.tracks == "2d":
            left = right = amplitude * phase()
        elif self.tracks == "3d":
            left, right = amplitude * phase(), amplitude * phase()
        else:
            rho = self.coherence(n, self.track_m)
            common, own_left, own_right = phase(), phase(), phase()
            left = amplitude * (np.sqrt(rho) * common + np.sqrt(1.0 - rho) * own_left)
            right = amplitude * (np.sqrt(rho) * common + np.sqrt(1.0 - rho) * own_right)
        # (left, right) harmonic sums of r and of dr/dx = Re sum i 2 pi n_k c_k exp(...)
        sums = {}
        for derivative, scale in ((False, 1.0), (True, 2j * np.pi * n)):
            left_sum = HarmonicSum(scale * left, n_first, dn)
            sums[derivative] = (left_sum, left_sum if right is left else HarmonicSum(scale * right, n_first, dn))
        object.__setattr__(self, "_tracks", sums)

    # -- evaluation -----------------------------------------------------------------
    def _evaluate(self, x_m, y_m, derivative: bool) -> np.ndarray:
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(0.0 if y_m is None else y_m, dtype=float)
        if y_m is None and self.tracks != "2d":
            raise InputError(f"tracks={self.tracks!r}: profile(x, y) needs y (m) to pick the track")
        x, y = np.broadcast_arrays(x, y)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise InputError("x_m and y_m must be finite (m)")
        out = np.empty(x.shape)
        if self.tracks == "surface":
            n = self.frequencies_cpm
            c, ky = self._surface
            if derivative:
                c = 2j * np.pi * n * c
            lines, where = np.unique(y, return_inverse=True)
            where = where.reshape(x.shape)
            for i, y_line in enumerate(lines):
                on_line = where == i
                line = HarmonicSum(c * np.exp(2j * np.pi * ky * y_line), n[0], n[1] - n[0])
                out[on_line] = line(x[on_line])
            return out
        left, right = self._tracks[derivative]
        if self.tracks == "2d":
            return left(x)
        on_left = left_track_mask(y, self.lane_center_m, self.track_m)
        out[on_left] = left(x[on_left])
        out[~on_left] = right(x[~on_left])
        return out

    def profile(self, x_m, y_m=None) -> np.ndarray:
        """Elevation r (m) at positions x_m (m) and y_m (m), broadcast together.

        Two-track models: y >= lane_center_m reads the left track, y < lane_center_m
        the right one ('2d' ignores y).  'surface': any (x, y); points sharing a y are
        evaluated together (one FFT per distinct y).
        """
        return self._evaluate(x_m, y_m, derivative=False)

    def slope(self, x_m, y_m=None) -> np.ndarray:
        """dr/dx (m/m) at (x_m, y_m), exact derivative of ``profile``; ż_r = v dr/dx."""
        return self._evaluate(x_m, y_m, derivative=True)

    def track_profiles(self, x_m) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) profiles (m) at x_m (m), on y = lane_center_m +/- track_m / 2."""
        x = np.asarray(x_m, dtype=float)
        half = 0.5 * self.track_m
        return (self.profile(x, self.lane_center_m + half), self.profile(x, self.lane_center_m - half))

    def psd(self, n_cpm) -> np.ndarray:
        """Target one-sided PSD of ``profile`` along x (m^3): Gd(n) sinc^2(n patch_m)."""
        n = np.asarray(n_cpm, dtype=float)
        return self.psd_model(n) * np.sinc(n * self.patch_m) ** 2

    def coherence_model(self, n_cpm, separation_m: float | None = None) -> np.ndarray:
        """Real coherence S_LR / Gd between the tracks at n_cpm (cycles/m); squared: MSC.

        '2d': 1; '3d': 0; 'coherent': Loehe-Zehelein Xi(2 pi n); 'surface': the isotropic
        gamma(n, d) for lines ``separation_m`` apart (default track_m).
        """
        n = np.asarray(n_cpm, dtype=float)
        if separation_m is not None and self.tracks != "surface":
            raise InputError(f"separation_m applies to tracks='surface' only, not {self.tracks!r}")
        if self.tracks == "2d":
            return np.ones_like(n)
        if self.tracks == "3d":
            return np.zeros_like(n)
        if self.tracks == "coherent":
            return self.coherence(n, self.track_m)
        d = self.track_m if separation_m is None else finite_number("separation_m", separation_m)
        return isotropic_coherence(n, d, self.psd_model.waviness)

    def plot(self, x_m=None, *, ax=None, path=None, title: str | None = None):
        """Left/right profiles (mm) against x (m, default 0-100 m); saves to ``path``."""
        from tivbi.roughness.plot import plot_tracks

        return plot_tracks(self, x_m, ax=ax, path=path, title=title)
