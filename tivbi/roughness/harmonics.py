"""Fast evaluation of a harmonic sum with uniformly spaced frequencies.

The roughness models are sums r(x) = Re sum_k c_k exp(i 2 pi n_k x) with
n_k = n_first + k dn (cycles/m) and complex amplitudes c_k (m).  A direct sum costs
one cosine per harmonic and point (about 9 ns each here: 40 s for 1e6 points and
4096 harmonics).  We evaluate it instead as a type-2 non-uniform FFT (Dutt & Rokhlin
1993; Gaussian kernel of Greengard & Lee 2004, SIAM Review 46, 443): one FFT of
length 2N per coefficient set, then 24 Gaussian-weighted grid values per point.
The result equals the direct sum to about 1e-11 of the profile's rms (checked in the
tests); nothing is interpolated from a sampled profile.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tivbi.errors import InputError

_OVERSAMPLING = 2
_HALF_WIDTH = 12  # grid points each side; ~12 digits at oversampling 2 (Greengard & Lee)
_CHUNK = 8192  # points per block: bounds memory to ~8192 x 24 complex values
_TWO_PI = 2.0 * np.pi


def _two_pi_frac(v: np.ndarray) -> np.ndarray:
    """2 pi (v - floor(v)): the phase of exp(i 2 pi v) reduced to [0, 2 pi)."""
    return _TWO_PI * (v - np.floor(v))


@dataclass(frozen=True, eq=False)
class HarmonicSum:
    """r(x) = Re sum_k c_k exp(i 2 pi (n_first + k dn) x), evaluated at any x (m).

    ``coefficients`` c_k in m (complex), ``n_first_cpm`` and ``dn_cpm`` in cycles/m.
    """

    coefficients: np.ndarray
    n_first_cpm: float
    dn_cpm: float
    _grid: np.ndarray = field(init=False, repr=False)
    _tau: float = field(init=False, repr=False)
    _n_centre_cpm: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        c = np.asarray(self.coefficients, dtype=complex)
        if c.ndim != 1 or c.size < 2:
            raise InputError(f"coefficients must be a 1-D array of >= 2 values, got shape {c.shape}")
        if c.size % 2:
            c = np.append(c, 0.0)  # even mode count; the extra harmonic has zero amplitude
        m = c.size
        k = np.arange(m) - m // 2
        m_grid = _OVERSAMPLING * m
        tau = np.pi * _HALF_WIDTH / (m * m * _OVERSAMPLING * (_OVERSAMPLING - 0.5))
        kernel_hat = np.sqrt(tau / np.pi) * np.exp(-(k.astype(float) ** 2) * tau)
        padded = np.zeros(m_grid, dtype=complex)
        padded[k % m_grid] = c / (_TWO_PI * kernel_hat)
        object.__setattr__(self, "coefficients", c)
        object.__setattr__(self, "_grid", m_grid * np.fft.ifft(padded))
        object.__setattr__(self, "_tau", tau)
        object.__setattr__(self, "_n_centre_cpm", self.n_first_cpm + (m // 2) * self.dn_cpm)

    @property
    def frequencies_cpm(self) -> np.ndarray:
        """n_k (cycles/m) of every coefficient."""
        return self.n_first_cpm + self.dn_cpm * np.arange(self.coefficients.size)

    def __call__(self, x_m: np.ndarray) -> np.ndarray:
        """Values at positions ``x_m`` (m, any shape), same shape, in the units of c_k."""
        x = np.asarray(x_m, dtype=float)
        flat = x.reshape(-1)
        out = np.empty(flat.size)
        m_grid = self._grid.size
        h = _TWO_PI / m_grid
        offsets = np.arange(-_HALF_WIDTH + 1, _HALF_WIDTH + 1)
        four_tau = 4.0 * self._tau
        for start in range(0, flat.size, _CHUNK):
            xc = flat[start : start + _CHUNK]
            u = _two_pi_frac(self.dn_cpm * xc)  # the envelope is 2 pi-periodic in u
            m0 = np.floor(u / h).astype(np.int64)
            dist = (u - m0 * h)[:, None] - offsets * h
            weights = np.exp(-(dist * dist) / four_tau)
            envelope = np.einsum("ij,ij->i", self._grid[(m0[:, None] + offsets) % m_grid], weights)
            envelope *= h  # trapezoidal rule: 2 pi / m_grid
            phase = _two_pi_frac(self._n_centre_cpm * xc)
            out[start : start + _CHUNK] = np.cos(phase) * envelope.real - np.sin(phase) * envelope.imag
        return out.reshape(x.shape)
