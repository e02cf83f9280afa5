"""The deck surface: where a wheel at (x, y) stands, and how the deck moves there.

A point is located in O(1) with a uniform bin grid over the deck's plan; inside
its element the natural coordinates come from inverting the bilinear map
(Newton). The deck's vertical displacement at the point is then a weighted sum
of a few DOFs, ``w = sum_k weight_k u[dof_k]``, with ``slope_k`` the weights of
dw/dx; a tyre force F (downward) goes onto the same DOFs as -F weight_k
(consistent nodal loads N^T F).

* shells: bilinear N_a of the 4 nodes' uz;
* beams along x: cubic Hermite on (uz, ry) of the 2 nodes (ry = -dw/dx).

A tyre with a contact patch (length b along x, width c across, m) acts as the mean
of these rows over the patch (:meth:`DeckSurface.patch_points`): its force is
spread evenly over it and the deck displacement under it is the mean there. Two
Gauss points on each piece between the element edges (node lines across) the patch
crosses make the mean exact for the bilinear and cubic interpolation, so the load
on a node varies smoothly (C1) as the wheel passes, where a point load's has kinks
at every edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tivbi import progress
from tivbi.errors import InputError
from tivbi.fem import Model
from tivbi.resources import check_memory

DECK_TAGS = ("top", "deck")
#: temporaries of one block of contact patches (bytes); the result is checked separately
BLOCK_BYTES = 2.0**27
#: bytes per Gauss point of a block (sample, located point: DOFs, weights, slopes, search
#: temporaries; peak measured with tracemalloc on the h = 1 m girder deck: 860-2730 B)
PATCH_BYTES_PER_SAMPLE = 3000.0
#: seconds per Gauss point (measured on the h = 1 m girder deck, 2 busy cores: 10-27 us)
PATCH_SECONDS_PER_SAMPLE = 2e-5
#: bytes per deck DOF of a patch's row in the result (DOF id, weight, slope)
PATCH_BYTES_PER_ENTRY = 24.0
_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


@dataclass(frozen=True)
class DeckPoints:
    """Interpolation at m points: flat DOF ids (m, 4), weights of w and of dw/dx,
    and whether the point is on the deck (off-deck points have zero weights)."""

    dofs: np.ndarray
    weights: np.ndarray
    slopes: np.ndarray
    on_deck: np.ndarray

    def deflection(self, u_flat: np.ndarray) -> np.ndarray:
        """Vertical deck displacement (m, upward positive) at the points."""
        return np.einsum("...k,...k->...", self.weights, u_flat[self.dofs])


class DeckSurface:
    """The deck of a model: shells tagged 'top'/'deck', else its beams (taken to run along x)."""

    def __init__(self, model: Model):
        self.model = model
        shells = model.shells
        deck = np.array([t in DECK_TAGS for t in shells.tags], dtype=bool)
        if deck.any():
            self.kind = "shell"
            self.connectivity = shells.connectivity[deck]
            self._build_bins(model.nodes[self.connectivity][:, :, :2])
        elif len(model.beams):
            self.kind = "beam"
            conn = model.beams.connectivity
            x = model.nodes[conn][:, :, 0]
            order = np.argsort(x.min(axis=1))
            self.connectivity = conn[order]
            self._x0 = x[order].min(axis=1)
            self._x1 = x[order].max(axis=1)
        else:
            raise InputError("deck: the model has no shells tagged 'top' or 'deck' and no beams; tag the deck elements")
        xy = model.nodes[self.connectivity][:, :, :2].reshape(-1, 2)
        self.x_range_m = (float(xy[:, 0].min()), float(xy[:, 0].max()))
        self.y_range_m = (float(xy[:, 1].min()), float(xy[:, 1].max()))

    # ---- shells -------------------------------------------------------------
    def _build_bins(self, quad_xy: np.ndarray) -> None:
        lo, hi = quad_xy.min(axis=1), quad_xy.max(axis=1)
        size = float(np.median(np.max(hi - lo, axis=1)))
        self._origin = lo.min(axis=0)
        self._size = size
        self._extent_m = np.median(hi - lo, axis=0)  # typical element size along x and across
        self._shape = np.maximum(np.ceil((hi.max(axis=0) - self._origin) / size).astype(int), 1)
        i0 = np.floor((lo - self._origin) / size).astype(int)
        i1 = np.minimum(np.floor((hi - self._origin) / size).astype(int), self._shape - 1)
        span = (i1 - i0 + 1).max(axis=0)
        elems, bins = [], []
        for dx in range(span[0]):
            for dy in range(span[1]):
                ix, iy = i0[:, 0] + dx, i0[:, 1] + dy
                ok = (ix <= i1[:, 0]) & (iy <= i1[:, 1])
                elems.append(np.flatnonzero(ok))
                bins.append(ix[ok] * self._shape[1] + iy[ok])
        elems, bins = np.concatenate(elems), np.concatenate(bins)
        order = np.lexsort((elems, bins))
        self._bin_elems = elems[order]
        self._bin_ptr = np.searchsorted(bins[order], np.arange(self._shape.prod() + 1))
        self._quad_xy = quad_xy

    def _locate_shell(self, x, y):
        m = len(x)
        elem = np.full(m, -1)
        nat = np.zeros((m, 2))
        ij = np.floor((np.c_[x, y] - self._origin) / self._size).astype(int)
        inside = (ij >= 0).all(axis=1) & (ij < self._shape).all(axis=1)
        pts = np.flatnonzero(inside)
        b = ij[pts, 0] * self._shape[1] + ij[pts, 1]
        count = self._bin_ptr[b + 1] - self._bin_ptr[b]
        pid = np.repeat(pts, count)
        first = np.repeat(self._bin_ptr[b] - np.cumsum(count) + count, count)
        cand = self._bin_elems[first + np.arange(len(pid))]
        q = self._quad_xy[cand]
        pxy = np.c_[x[pid], y[pid]]
        tol = 1e-9 * self._size
        box = np.all((pxy >= q.min(axis=1) - tol) & (pxy <= q.max(axis=1) + tol), axis=1)  # cheap cull first
        pid, cand = pid[box], cand[box]
        xi = _inverse_bilinear(self._quad_xy[cand], pxy[box])
        ok = np.all(np.abs(xi) <= 1.0 + 1e-9, axis=1)
        pid, cand, xi = pid[ok][::-1], cand[ok][::-1], xi[ok][::-1]  # first candidate wins
        elem[pid] = cand
        nat[pid] = xi
        return elem, nat

    def _edges_x(self, y0: float) -> np.ndarray:
        """Sorted x (m) where the line y = y0 crosses the deck elements' edges."""
        if self.kind == "beam":
            return np.unique(np.r_[self._x0, self._x1])
        a = self._quad_xy
        b = np.roll(a, -1, axis=1)
        ya, yb = a[..., 1] - y0, b[..., 1] - y0
        cross = (ya * yb <= 0.0) & (ya != yb)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a[..., 0] + (-ya) / (yb - ya) * (b[..., 0] - a[..., 0])
        along = (ya == 0.0) & (yb == 0.0)
        return np.unique(np.r_[xc[cross], a[..., 0][along], b[..., 0][along]])

    # ---- public -----------------------------------------------------------
    def points(self, x_m, y_m) -> DeckPoints:
        """Interpolation data at points (x_m, y_m) (same shape, m)."""
        x = np.asarray(x_m, dtype=float)
        y = np.broadcast_to(np.asarray(y_m, dtype=float), x.shape)
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        if not (np.isfinite(x).all() and np.isfinite(y).all()):
            raise InputError("deck points: coordinates must be finite (m)")
        dofs = np.zeros((len(x), 4), dtype=np.int64)
        weights = np.zeros((len(x), 4))
        slopes = np.zeros((len(x), 4))
        if self.kind == "shell":
            elem, nat = self._locate_shell(x, y)
            on = elem >= 0
            conn = self.connectivity[elem[on]]
            xi, eta = nat[on, 0], nat[on, 1]
            n = 0.25 * (1 + _CORNERS[:, 0] * xi[:, None]) * (1 + _CORNERS[:, 1] * eta[:, None])
            dn_dxi = 0.25 * _CORNERS[:, 0] * (1 + _CORNERS[:, 1] * eta[:, None])
            dn_deta = 0.25 * _CORNERS[:, 1] * (1 + _CORNERS[:, 0] * xi[:, None])
            q = self._quad_xy[elem[on]]
            jac = np.stack(
                [np.einsum("pa,pac->pc", dn_dxi, q), np.einsum("pa,pac->pc", dn_deta, q)], axis=1
            )  # rows d/dxi, d/deta of (x, y)
            inv = np.linalg.inv(jac)
            dofs[on] = 6 * conn + 2
            weights[on] = n
            slopes[on] = inv[:, 0, 0, None] * dn_dxi + inv[:, 0, 1, None] * dn_deta
        else:
            k = np.searchsorted(self._x0, x, side="right") - 1
            on = (k >= 0) & (x <= self._x1[np.clip(k, 0, None)] + 1e-12)
            k = k[on]
            conn = self.connectivity[k]
            x0, x1 = self._x0[k], self._x1[k]
            h = x1 - x0
            s = (x[on] - x0) / h
            # Hermite shape functions on (w1, dw/dx1, w2, dw/dx2); ry = -dw/dx
            nw = np.c_[1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, h * (s**3 - s**2)]
            dnw = np.c_[(-6 * s + 6 * s**2) / h, 1 - 4 * s + 3 * s**2, (6 * s - 6 * s**2) / h, 3 * s**2 - 2 * s]
            sign = np.array([1.0, -1.0, 1.0, -1.0])
            first = self.model.nodes[conn[:, 0], 0] <= self.model.nodes[conn[:, 1], 0]
            left = np.where(first, conn[:, 0], conn[:, 1])
            right = np.where(first, conn[:, 1], conn[:, 0])
            dofs[on] = np.c_[6 * left + 2, 6 * left + 4, 6 * right + 2, 6 * right + 4]
            weights[on] = nw * sign
            slopes[on] = dnw * sign
        return DeckPoints(
            dofs.reshape(shape + (4,)),
            weights.reshape(shape + (4,)),
            slopes.reshape(shape + (4,)),
            on.reshape(shape),
        )

    def patch_points(self, x_m, y_m, length_m, width_m=0.0) -> DeckPoints:
        """Interpolation at points (x_m, y_m) averaged over a contact patch
        ``length_m`` along x by ``width_m`` across (m, >= 0, broadcast to the
        points): the rows of a tyre whose force is spread evenly over the patch.
        Exact for the deck interpolation where the deck's node lines run along x
        (every mesh tivbi builds). ``on_deck``: the centre is on the deck and so is
        every part of the patch between the deck's ends (x_range_m), so a patch on
        the deck has weights summing to 1; one reaching past a side edge is off.

        The points are done in blocks of about BLOCK_BYTES of temporaries; the
        result's size is estimated and checked (tivbi.resources) before any block."""
        x = np.asarray(x_m, dtype=float)
        y = np.broadcast_to(np.asarray(y_m, dtype=float), x.shape)
        b = np.broadcast_to(np.asarray(length_m, dtype=float), x.shape)
        c = np.broadcast_to(np.asarray(width_m, dtype=float), x.shape)
        for name, v in (("length", b), ("width", c)):
            bad = ~(np.isfinite(v) & (v >= 0.0))
            if bad.any():
                raise InputError(f"contact {name}: {v[bad].ravel()[0]!r} m; accepted: >= 0 m")
        if not ((b > 0.0).any() or (c > 0.0).any()):
            return self.points(x, y)
        shape = x.shape
        x, y, b, c = x.ravel(), y.ravel(), b.ravel(), c.ravel()
        m = len(x)
        width, samples = self.patch_size(float(b.max()), float(c.max()))
        check_memory(
            f"contact patches ({float(b.max()):g} m x {float(c.max()):g} m) at {m} wheel positions: "
            f"about {width} deck DOFs and {samples} Gauss points each",
            m * width * PATCH_BYTES_PER_ENTRY * 2.0 + BLOCK_BYTES,
            "accepted: a shorter vehicles.contact_length_m / contact_width_m, or fewer steps",
        )
        block = max(int(BLOCK_BYTES // (samples * PATCH_BYTES_PER_SAMPLE)), 1)
        starts = range(0, m, block)
        parts = []
        seconds = PATCH_SECONDS_PER_SAMPLE * m * samples
        what = f"contact patches at {m} wheel positions ({samples} points each, about {seconds:.0f} s)"
        with progress.bar(len(starts), what, "block", show=None if len(starts) > 1 else False) as bar:
            for s in starts:
                parts.append(self._patch_block(x[s : s + block], y[s : s + block], b[s : s + block], c[s : s + block]))
                bar.update(1)
        k = max(p[0].shape[1] for p in parts)
        dofs, weights, slopes = (np.concatenate([_pad_rows(p[i], k, i == 0) for p in parts]) for i in range(3))
        on_deck = np.concatenate([p[3] for p in parts])
        return DeckPoints(
            dofs.reshape(shape + (k,)),
            weights.reshape(shape + (k,)),
            slopes.reshape(shape + (k,)),
            on_deck.reshape(shape),
        )

    def patch_size(self, length_m: float, width_m: float) -> tuple[int, int]:
        """(deck DOFs, Gauss points) of a patch ``length_m`` by ``width_m`` (m), estimated
        from the element size: two Gauss points per element piece along and across, one
        node per corner of the pieces (shells: uz; beams: uz and ry); a point contact: 4."""
        if length_m == 0.0 and width_m == 0.0:
            return 4, 1
        if self.kind == "beam":
            size = float(np.median(self._x1 - self._x0))
            nx = int(np.ceil(length_m / size)) + 1
            return 2 * (nx + 1), 2 * nx
        nx, ny = (int(np.ceil(v / size)) + 1 for v, size in zip((length_m, width_m), self._extent_m))
        return (nx + 1) * (ny + 1), 4 * nx * ny

    def _patch_block(self, x, y, b, c):
        """patch_points of flat arrays: (dofs, weights, slopes, on_deck)."""
        m = len(x)
        centre_on = self.points(x, y).on_deck
        node_y = self._node_lines_y()
        sy, wy = _gauss_pieces(y, c, [(np.arange(m), node_y)])  # (m, qy) lines across
        qy = sy.shape[1]
        ys, xs, bs = sy.ravel(), np.repeat(x, qy), np.repeat(b, qy)
        lines, line_of = np.unique(ys, return_inverse=True)
        groups = [(np.flatnonzero(line_of == k), self._edges_x(float(y0))) for k, y0 in enumerate(lines)]
        sx, wx = _gauss_pieces(xs, bs, groups)  # (m qy, qx) points along each line
        qx = sx.shape[1]
        pts = self.points(sx, np.repeat(ys[:, None], qx, axis=1))
        between = (sx > self.x_range_m[0] + 1e-9) & (sx < self.x_range_m[1] - 1e-9)
        beside = (between & ~pts.on_deck).reshape(m, qy * qx).any(axis=1)  # part of the patch past a side edge
        share = (wx.reshape(m, qy, qx) * wy[:, :, None]).reshape(m, qy * qx, 1)
        dofs = pts.dofs.reshape(m, -1)
        weights = (pts.weights.reshape(m, qy * qx, -1) * share).reshape(m, -1)
        slopes = (pts.slopes.reshape(m, qy * qx, -1) * share).reshape(m, -1)
        return (*_merge_rows(dofs, weights, slopes), centre_on & ~beside)

    def _node_lines_y(self) -> np.ndarray:
        """Sorted y (m) of the deck's nodes (a beam deck: none, it has no width)."""
        if self.kind == "beam":
            return np.zeros(0)
        return np.unique(self._quad_xy[..., 1])


def _pad_rows(rows: np.ndarray, width: int, repeat_last: bool) -> np.ndarray:
    """Rows (m, k) widened to ``width`` columns: with their last value (DOF ids) or zeros."""
    if rows.shape[1] == width:
        return rows
    fill = np.repeat(rows[:, -1:], width - rows.shape[1], axis=1) if repeat_last else 0.0
    return np.concatenate([rows, np.zeros((len(rows), width - rows.shape[1]), rows.dtype) + fill], axis=1)


def _gauss_pieces(centre: np.ndarray, length: np.ndarray, groups) -> tuple[np.ndarray, np.ndarray]:
    """Two Gauss points on each piece of [centre - length/2, centre + length/2]
    between sorted cut positions, groups = [(rows, cuts)]: samples (m, q) and their
    shares of the mean (each row sums to 1; zero-length pieces get zero shares; a
    zero length: the centre alone)."""
    lo, hi = centre - 0.5 * length, centre + 0.5 * length
    counts = []
    for rows, cuts in groups:
        first = np.searchsorted(cuts, lo[rows], side="right")
        counts.append((first, np.searchsorted(cuts, hi[rows], side="left") - first))
    n_cut = max([int(n.max(initial=0)) for _, n in counts] + [0])
    inner_cuts = np.repeat(hi[:, None], n_cut, axis=1)
    j = np.arange(n_cut)
    for (rows, cuts), (first, count) in zip(groups, counts):
        if len(cuts):  # else: a line beside the deck, no cuts
            at = cuts[np.minimum(first[:, None] + j, len(cuts) - 1)]
            inner_cuts[rows] = np.where(j < count[:, None], at, hi[rows, None])
    ends = np.concatenate([lo[:, None], inner_cuts, hi[:, None]], axis=1)  # ascending
    mid, half = 0.5 * (ends[:, 1:] + ends[:, :-1]), 0.5 * (ends[:, 1:] - ends[:, :-1])
    g = half / np.sqrt(3.0)
    samples = np.concatenate([mid - g, mid + g], axis=1)
    point = length == 0.0
    share = np.concatenate([half, half], axis=1) / np.where(point, 1.0, length)[:, None]
    share[point] = 0.0
    share[point, 0] = 1.0
    samples[point, 0] = centre[point]
    return samples, share


def _merge_rows(dofs: np.ndarray, *values: np.ndarray):
    """Rows (m, k) with repeated DOFs summed into one entry each; rows padded (with
    their last DOF and zero values) to the widest."""
    order = np.argsort(dofs, axis=1, kind="stable")
    d = np.take_along_axis(dofs, order, axis=1)
    new = np.ones_like(d, dtype=bool)
    new[:, 1:] = d[:, 1:] != d[:, :-1]
    slot = np.cumsum(new, axis=1) - 1
    width = int(slot.max(initial=0)) + 1
    rows = np.repeat(np.arange(len(d)), d.shape[1])
    out_d = np.zeros((len(d), width), dtype=dofs.dtype)
    out_d[rows, slot.ravel()] = d.ravel()
    last = slot[:, -1]
    pad = np.arange(width) > last[:, None]
    out_d = np.where(pad, out_d[np.arange(len(d)), last][:, None], out_d)
    target = rows * width + slot.ravel()
    merged = [
        np.bincount(target, np.take_along_axis(v, order, axis=1).ravel(), minlength=len(d) * width).reshape(-1, width)
        for v in values
    ]
    return (out_d, *merged)


def _inverse_bilinear(quad_xy: np.ndarray, p: np.ndarray, iterations: int = 12) -> np.ndarray:
    """Natural coordinates (xi, eta) of points p (m, 2) in quads (m, 4, 2), by Newton."""
    nat = np.zeros((len(p), 2))
    for _ in range(iterations):
        xi, eta = nat[:, 0:1], nat[:, 1:2]
        n = 0.25 * (1 + _CORNERS[:, 0] * xi) * (1 + _CORNERS[:, 1] * eta)
        dxi = 0.25 * _CORNERS[:, 0] * (1 + _CORNERS[:, 1] * eta)
        deta = 0.25 * _CORNERS[:, 1] * (1 + _CORNERS[:, 0] * xi)
        r = np.einsum("pa,pac->pc", n, quad_xy) - p
        a, c = np.einsum("pa,pac->cp", dxi, quad_xy)  # d(x, y)/dxi
        b, d = np.einsum("pa,pac->cp", deta, quad_xy)  # d(x, y)/deta
        det = a * d - b * c  # the 2 x 2 Jacobian solved in closed form (batched linalg.solve is slow)
        step = np.stack([d * r[:, 0] - b * r[:, 1], a * r[:, 1] - c * r[:, 0]], axis=1) / det[:, None]
        nat -= step
        if np.abs(step).max(initial=0.0) < 1e-14:
            break
    return nat
