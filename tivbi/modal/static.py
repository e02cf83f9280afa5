"""Static mid-span deflection of a girder under a point load spread over its webs.

A point load P (N, downward) at x is put on the webs' nodes of the node column
nearest x, both webs alike, each node taking P/2 times its share of the web
height (tributary length along the web line). Applied over the full web
height, the load enters the section as the webs' shear, as a beam load
would; a load on one deck node instead deflects the slab locally (and, being
a point load on a shell, without a mesh-independent limit). The deflection
reported is the load-weighted mean downward displacement of the loaded nodes
(the work-conjugate of P): positive downward, m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tivbi.errors import InputError
from tivbi.fem import Model


@dataclass(frozen=True)
class WebLoad:
    """Node ids and weights (summing to 1) of a load spread over the webs at x (m)."""

    x: float
    nodes: np.ndarray
    weights: np.ndarray

    def loads(self, n_nodes: int, load_n: float) -> np.ndarray:
        """(n_nodes, 6) node loads of a downward force ``load_n`` (N)."""
        f = np.zeros((n_nodes, 6))
        f[self.nodes, 2] = -load_n * self.weights
        return f


def web_load(model: Model, x: float, web_tag: str = "web") -> WebLoad:
    """The nodes of the shells tagged ``web_tag`` in the node column nearest ``x``."""
    shells = model.shells
    tagged = np.asarray(shells.tags, dtype=object) == web_tag
    if not tagged.any():
        raise InputError(f"web_load: the model has no shells tagged {web_tag!r}; tags: {sorted(set(shells.tags))}")
    ids = np.unique(shells.connectivity[tagged])
    xs = model.nodes[ids, 0]
    x_col = xs[np.argmin(np.abs(xs - x))]
    col = ids[np.abs(xs - x_col) <= 1e-9]
    weights = np.zeros(len(col))
    p = model.nodes[col]
    for sign in (-1.0, 1.0):
        on = np.flatnonzero(np.sign(p[:, 1]) == sign)
        order = on[np.argsort(p[on, 2])]
        seg = np.linalg.norm(np.diff(p[order], axis=0), axis=1)
        if not len(seg):
            raise InputError(f"web_load: no web line at x = {x_col:g} m on the side y {'<' if sign < 0 else '>'} 0")
        trib = np.zeros(len(order))
        trib[:-1] += seg / 2
        trib[1:] += seg / 2
        weights[order] = 0.5 * trib / trib.sum()
    return WebLoad(x=float(x_col), nodes=col, weights=weights)


def midspan_deflection(model: Model, x: float, load_n: float = 1.0e5) -> float:
    """Downward deflection (m) under ``load_n`` (N) spread over the webs at x (m)."""
    wl = web_load(model, x)
    u = model.solve_static(wl.loads(model.n_nodes, load_n))
    return float(-np.sum(wl.weights * u[wl.nodes, 2]))
