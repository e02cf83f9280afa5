"""Beam bridges: Euler-Bernoulli beam elements over point supports (planar)."""

from __future__ import annotations

import numpy as np

from tivbi.fem import BeamSection, Model


def beam_bridge(spans_m, ei_n_m2: float, mass_kg_per_m: float, element_m: float) -> Model:
    """Euler-Bernoulli beam along x (y = z = 0) over supports at 0, L1, L1 + L2, ...
    (pinned at x = 0, rollers elsewhere), moving in the vertical x-z plane only.
    Section: E = 1e10 Pa, scaled so that E Iy = ``ei_n_m2`` (N m^2) and rho A =
    ``mass_kg_per_m`` (kg/m); no rotary inertia in bending (Euler-Bernoulli)."""
    edges = support_x_m(spans_m)
    xs = [
        np.linspace(a, b, max(int(np.ceil((b - a) / element_m - 1e-9)), 1) + 1) for a, b in zip(edges[:-1], edges[1:])
    ]
    x = np.unique(np.concatenate(xs))
    nodes = np.c_[x, np.zeros_like(x), np.zeros_like(x)]
    m = Model(nodes)
    e_mod = 1.0e10
    section = BeamSection(
        E=e_mod, G=e_mod / 2.6, A=1.0, Iy=ei_n_m2 / e_mod, Iz=ei_n_m2 / e_mod, J=ei_n_m2 / e_mod, rho=mass_kg_per_m
    )
    m.add_beams(np.c_[np.arange(len(x) - 1), np.arange(1, len(x))], section, up=(0.0, 0.0, 1.0), tag="deck")
    supports = np.searchsorted(x, edges)
    m.fix(np.arange(len(x)), ("uy", "rx", "rz"))  # planar: bending in the x-z plane only
    m.fix(supports[:1], ("ux",))
    m.fix(supports, ("uz",))
    return m


def support_x_m(spans_m) -> np.ndarray:
    """Support positions x (m) of consecutive spans starting at x = 0."""
    return np.concatenate([[0.0], np.cumsum(spans_m)])
