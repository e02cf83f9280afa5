"""Bridge modes below a cut-off frequency, and Rayleigh damping from the modes."""

from __future__ import annotations

import numpy as np

from tivbi.errors import InputError
from tivbi.fem import Model


def modes_below(model: Model, cutoff_hz: float, n_modes: int | None = None, lumped: bool = False):
    """(frequencies_hz, shapes (m, n, 6)): every mode below ``cutoff_hz`` (at least 2),
    or exactly ``n_modes`` when given; consistent or lumped mass.

    Modes are computed 20, 40, 80, ... at a time until one lies above the cut-off;
    the result depends only on the model and the request (Model.modes caches each
    k), never on what a process computed before, so runs are bit-identical
    whichever worker does them."""
    if n_modes is not None:
        return model.modes(n_modes, lumped=lumped)
    nfree = len(model.free_dofs())
    k = 20
    while True:
        freqs, shapes = model.modes(min(k, nfree - 1), lumped=lumped)
        if freqs[-1] > cutoff_hz or k >= nfree - 1:
            break
        k *= 2
    count = max(int(np.searchsorted(freqs, cutoff_hz)), 2)
    return freqs[:count], shapes[:count]


def rayleigh_coefficients(damping_ratio: float, frequencies_hz) -> tuple[float, float]:
    """(alpha 1/s, beta s) of C = alpha M + beta K with the given damping ratio at the
    first two modes; (0, 0) for no damping."""
    if damping_ratio == 0.0:
        return 0.0, 0.0
    if len(frequencies_hz) < 2:
        raise InputError("analysis.damping_ratio: Rayleigh damping needs at least two modes")
    w1, w2 = 2 * np.pi * frequencies_hz[0], 2 * np.pi * frequencies_hz[1]
    return 2 * damping_ratio * w1 * w2 / (w1 + w2), 2 * damping_ratio / (w1 + w2)
