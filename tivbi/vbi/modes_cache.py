"""Bridge modes below a cut-off frequency, and Rayleigh damping from the modes."""

from __future__ import annotations

import numpy as np

from tivbi.errors import InputError
from tivbi.fem import Model
from tivbi.resources import check_memory

#: most modes the search below a cut-off computes: a cut-off that needs more is
#: refused (past it the implicit method, every DOF, is the cheaper way)
MAX_MODES = 500


def modes_below(model: Model, cutoff_hz: float, n_modes: int | None = None, lumped: bool = False):
    """(frequencies_hz, shapes (m, n, 6)): every mode below ``cutoff_hz`` (at least 2),
    or exactly ``n_modes`` when given; consistent or lumped mass.

    Modes are computed 20, 40, 80, ... at a time (at most MAX_MODES, each request
    checked against the memory budget first) until one lies above the cut-off;
    the result depends only on the model and the request (Model.modes caches each
    k), never on what a process computed before, so runs are bit-identical
    whichever worker does them."""
    if n_modes is not None:
        _check_fits(model, n_modes, "analysis.n_modes")
        return model.modes(n_modes, lumped=lumped)
    nfree = len(model.free_dofs())
    k = 20
    while True:
        _check_fits(model, min(k, nfree - 1), "the modal cut-off (analysis.cutoff_hz)")
        freqs, shapes = model.modes(min(k, nfree - 1), lumped=lumped)
        if freqs[-1] > cutoff_hz or k >= nfree - 1:
            break
        # modes below f grow at least as sqrt(f) (a beam's count; a plate's grows as f)
        at_least = int(len(freqs) * np.sqrt(cutoff_hz / freqs[-1]))
        if k >= MAX_MODES or at_least > MAX_MODES:
            raise InputError(
                f"analysis.cutoff_hz = {cutoff_hz:g}: about {max(at_least, len(freqs))} or more bridge modes lie "
                f"below it (mode {len(freqs)} at {freqs[-1]:.4g} Hz; modes below f grow at least as sqrt f), more "
                f"than the {MAX_MODES} the modal method computes; accepted: a lower cut-off, analysis.n_modes "
                "(exactly that many modes), or analysis.method = 'implicit' (every DOF)"
            )
        k = min(2 * k, MAX_MODES)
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


def _check_fits(model: Model, k: int, field: str) -> None:
    """Refuse ``k`` modes whose shapes and Lanczos basis (about 2 k + 20 vectors of
    6 x n_nodes float64) would exceed the memory budget."""
    check_memory(
        f"{field}: {k} bridge modes on {6 * model.n_nodes} DOF",
        (2 * k + 20) * 6 * model.n_nodes * 8.0,
        hint="ask for fewer modes (a lower analysis.cutoff_hz or analysis.n_modes) or use analysis.method = 'implicit'",
    )
