"""Stress recovery: shell stress resultants and stresses, beam and truss section
forces, linear stress rows for monitoring points, von Mises, principal stresses
and node averages (conventions: docs/stresses.md).

The ``Model`` methods of its "stresses" section call these; the element work runs
in ``stress_kernels`` (Taichi). Every function takes one displacement field
(n, 6) or (6n,), or k of them at once (k, n, 6) or (k, 6n) (e.g. mode shapes):
results then get a leading axis of length k.

Shells, per element, in its frame (rows e1, e2, e3 of ``frames``; e3 = the
normal from the diagonals, (p2 - p0) x (p3 - p1): "top" is +t/2 along it):

* in-plane stress at z = zeta t (zeta = +1/2 top, 0 mid, -1/2 bottom):
  sigma = N / t + 12 zeta M / t^2, tension positive;
* transverse shear: the parabolic (equilibrium) distribution of Q,
  tau = 1.5 (Q / t)(1 - 4 zeta^2): 1.5 Q/t at "mid", zero at "top" and "bottom"
  (free surfaces); the mean Q / t is ``shell_resultants(u).Q / t``;
* sigma_33 = 0 (plane stress).

The global tensor is R^T sigma_local R.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from tivbi import backend
from tivbi.errors import InputError
from tivbi.fem import layouts, stress_kernels

#: through-thickness position zeta = z / t of the named surfaces
SURFACES = {"top": 0.5, "mid": 0.0, "bottom": -0.5}

#: recovery points (natural coordinates): the element centre, or the 2x2 Gauss
#: points in the order (-g, -g), (g, -g), (g, g), (-g, g) (g = 1/sqrt 3)
_G = 1.0 / np.sqrt(3.0)
POINTS = {
    "centre": np.array([[0.0, 0.0]]),
    "gauss": np.array([[-_G, -_G], [_G, -_G], [_G, _G], [-_G, _G]]),
}

#: components accepted by stress_rows: global tensor entries, local (element
#: frame 1, 2, 3) tensor entries, and the resultants (element frame)
GLOBAL_COMPONENTS = {"sxx": (0, 0), "syy": (1, 1), "szz": (2, 2), "sxy": (0, 1), "sxz": (0, 2), "syz": (1, 2)}
LOCAL_COMPONENTS = {"s11": (0, 0), "s22": (1, 1), "s12": (0, 1), "s13": (0, 2), "s23": (1, 2)}
RESULTANT_COMPONENTS = layouts.SHELL_RESULTANTS.names
COMPONENTS = (*GLOBAL_COMPONENTS, *LOCAL_COMPONENTS, *RESULTANT_COMPONENTS)


@dataclass(frozen=True)
class ShellResultants:
    """Stress resultants of the shells in each element's frame (rows of ``frames``
    = local x, y, z in global axes), at the element centres (or at the 4 Gauss
    points: an extra axis of 4 after the element axis); with k displacement
    vectors every array but ``frames`` has a leading axis k.

    N: (.., n, 3) Nxx, Nyy, Nxy, N/m (tension positive);
    M: (.., n, 3) Mxx, Myy, Mxy, N m/m (M = integral of sigma z dz: Mxx > 0 puts
    the top, +z, in tension);
    Q: (.., n, 2) Qxz, Qyz, N/m (integral of the transverse shear stress);
    frames: (n, 3, 3); thickness: (n,) m."""

    N: np.ndarray
    M: np.ndarray
    Q: np.ndarray
    frames: np.ndarray
    thickness: np.ndarray


class LinearRows(NamedTuple):
    """Linear functionals of the displacements (stresses, forces, deflections at a
    point): value_i = sum_j weights[i, j] * u_flat[dofs[i, j]] (u_flat[6 * node +
    dof]); rows may be padded with zero weights."""

    dofs: np.ndarray  # (m, k) int64 flat DOF ids
    weights: np.ndarray  # (m, k)

    def evaluate(self, u) -> np.ndarray:
        """Values for u (n, 6) / (6n,) -> (m,), or (k, n, 6) / (k, 6n) -> (k, m)."""
        u = np.asarray(u, dtype=float)
        flat = u.reshape(-1) if u.ndim == 1 or (u.ndim == 2 and u.shape[1] == 6) else u.reshape(len(u), -1)
        return np.sum(flat[..., self.dofs] * self.weights, axis=-1)


# ---------------------------------------------------------------- input checks


def displacement_batch(model, u, what: str = "u"):
    """u as (k, n, 6) and whether it was a single field."""
    n = model.n_nodes
    a = np.asarray(u, dtype=float)
    if a.shape in ((n, 6), (6 * n,)):
        batch, single = a.reshape(1, n, 6), True
    elif a.ndim == 3 and a.shape[1:] == (n, 6):
        batch, single = a, False
    elif a.ndim == 2 and a.shape[1] == 6 * n:
        batch, single = a.reshape(len(a), n, 6), False
    else:
        raise InputError(
            f"{what}: shape {a.shape} is not accepted: give ({n}, 6) or ({6 * n},) for one displacement "
            f"field, (k, {n}, 6) or (k, {6 * n}) for k >= 1 of them"
        )
    if not len(batch):
        raise InputError(f"{what}: shape {a.shape} holds no displacement field (k = 0): give k >= 1")
    if not np.all(np.isfinite(batch)):
        raise InputError(f"{what}: contains non-finite values")
    return np.ascontiguousarray(batch), single


def _choice(name: str, value, accepted) -> str:
    if not isinstance(value, str) or value not in accepted:
        raise InputError(f"{name} = {value!r} is not accepted: use one of {', '.join(map(repr, accepted))}")
    return value


def _need(count: int, what: str, method: str, adder: str) -> None:
    if not count:
        raise InputError(f"{method}: the model has no {what} (add them with Model.{adder})")


def _node_major(batch: np.ndarray) -> np.ndarray:
    """(k, n, 6) -> contiguous (n, k, 6), as the product kernels read it."""
    return np.ascontiguousarray(batch.transpose(1, 0, 2))


# ---------------------------------------------------------------------- shells


def shell_operator(model, at: str = "centre", elements=None) -> np.ndarray:
    """Resultant operators (ne, npt, 8, 24) of the model's shells (1.5 kB per
    element and point), kept in the model's cache until it changes; with
    ``elements`` (ids) only theirs, (m, npt, 8, 24), from the cache if it is
    there, else computed for them alone and not kept."""
    at = _choice("at", at, tuple(POINTS))
    key = ("stress_operator", at)
    cache = model._cache
    if key in cache:
        return cache[key] if elements is None else cache[key][elements]
    op = _compute_operator(model, at, np.arange(len(model.shells)) if elements is None else elements)
    if elements is None:
        cache[key] = op
    return op


def _compute_operator(model, at: str, ids: np.ndarray) -> np.ndarray:
    from tivbi.fem.model import DRILLING_FACTOR

    backend.ensure()
    shells = model.shells
    geom = model.shell_geometry()
    pts = POINTS[at]
    ne = len(ids)
    op = np.zeros((ne, len(pts), 8, 24))
    if ne:
        xe = np.ascontiguousarray(model.nodes[shells.connectivity[ids]])
        mat = layouts.shell_material_rows(shells.sections)[shells.section_index[ids]]
        stress_kernels.shell_resultant_operator(
            xe,
            np.ascontiguousarray(mat),
            np.ascontiguousarray(geom[ids]),
            DRILLING_FACTOR,
            np.ascontiguousarray(pts),
            op,
            np.zeros((ne, 16, 4)),
        )
    return op


def shell_frames(model) -> np.ndarray:
    """(ne, 3, 3) element frames, rows e1, e2, e3 in global axes."""
    geom = model.shell_geometry()
    g = layouts.SHELL_GEOM
    return np.ascontiguousarray(geom[:, g.e1x : g.e3z + 1]).reshape(-1, 3, 3)


#: a shell whose normal is this close to vertical (sine of the angle) is horizontal (a slab): no web shear
WEB_MIN_SINE = 1e-6


def web_axes(frames) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The directions of the web shear tau_web = a1^T sigma a2 of shells with frames
    (ne, 3, 3) (rows e1, e2, e3): a1 = e3 x z, horizontal and in-plane (towards +x for
    a web), a2 = e3 x a1 (in-plane, upward), each (ne, 3); and whether each shell is
    a web (inclined or vertical, |e3 x z| >= WEB_MIN_SINE). a1 and a2 are zero on
    horizontal shells (slabs)."""
    normal = np.asarray(frames, dtype=float)[:, 2]
    a1 = np.cross(normal, [0.0, 0.0, 1.0])
    length = np.linalg.norm(a1, axis=1)
    web = length >= WEB_MIN_SINE
    a1 = np.where(web[:, None], a1 / np.where(web, length, 1.0)[:, None], 0.0)
    a1 *= np.where(a1[:, 0] < 0.0, -1.0, 1.0)[:, None]
    a2 = np.cross(normal, a1)
    a2 *= np.where(a2[:, 2] < 0.0, -1.0, 1.0)[:, None]
    return a1, a2, web


def web_shear(model, s) -> np.ndarray:
    """tau_web (Pa, see :func:`web_axes`) of the model's shells from their global
    stress tensors s (..., ne, 3, 3) (:func:`shell_stress`); zero on horizontal shells."""
    a1, a2, _ = web_axes(shell_frames(model))
    return np.einsum("ei,...eij,ej->...e", a1, _tensor(s), a2)


def shell_thickness(model) -> np.ndarray:
    shells = model.shells
    return layouts.shell_material_rows(shells.sections)[:, layouts.SHELL_MATERIAL.t][shells.section_index]


def _resultant_values(model, u, at, method):
    _need(len(model.shells), "shells", method, "add_shells")
    batch, single = displacement_batch(model, u)
    op = shell_operator(model, at)
    out = np.empty((len(batch), op.shape[0], op.shape[1], 8))
    conn = np.ascontiguousarray(model.shells.connectivity, dtype=np.int32)
    stress_kernels.shell_resultant_products(op, conn, _node_major(batch), out)
    if at == "centre":
        out = out[:, :, 0]
    return (out[0] if single else out), single


def shell_resultants(model, u, at: str = "centre") -> ShellResultants:
    res, _ = _resultant_values(model, u, at, "shell_resultants")
    r = layouts.SHELL_RESULTANTS
    return ShellResultants(
        N=res[..., r.Nxx : r.Nxy + 1],
        M=res[..., r.Mxx : r.Mxy + 1],
        Q=res[..., r.Qxz : r.Qyz + 1],
        frames=shell_frames(model),
        thickness=shell_thickness(model),
    )


def local_stress_map(thickness: np.ndarray, surface: str) -> np.ndarray:
    """(ne, 3, 3, 8): local stress tensor at the surface from the 8 resultants."""
    zeta = SURFACES[_choice("surface", surface, tuple(SURFACES))]
    r = layouts.SHELL_RESULTANTS
    t = np.asarray(thickness, dtype=float)
    c = np.zeros((len(t), 3, 3, 8))
    shear = 1.5 * (1.0 - 4.0 * zeta * zeta) / t
    for (i, j), n_col, m_col in (((0, 0), r.Nxx, r.Mxx), ((1, 1), r.Nyy, r.Myy), ((0, 1), r.Nxy, r.Mxy)):
        for a, b in {(i, j), (j, i)}:
            c[:, a, b, n_col] = 1.0 / t
            c[:, a, b, m_col] = 12.0 * zeta / t**2
    for (i, j), q_col in (((0, 2), r.Qxz), ((1, 2), r.Qyz)):
        c[:, i, j, q_col] = shear
        c[:, j, i, q_col] = shear
    return c


def global_stress_map(frames: np.ndarray, thickness: np.ndarray, surface: str) -> np.ndarray:
    """(ne, 3, 3, 8): global stress tensor R^T sigma_local R from the resultants."""
    c = local_stress_map(thickness, surface)
    return np.einsum("eai,eabr,ebj->eijr", frames, c, frames, optimize=True)


def shell_stress(model, u, surface: str = "top", at: str = "centre", axes: str = "global") -> np.ndarray:
    """Cauchy stress tensors (.., ne, 3, 3) (Pa) at the element centres (or
    Gauss points: (.., ne, 4, 3, 3)), global axes (or ``axes="local"``: the
    element frames)."""
    _choice("surface", surface, tuple(SURFACES))
    _choice("axes", axes, ("global", "local"))
    res, _ = _resultant_values(model, u, at, "shell_stress")
    thickness = shell_thickness(model)
    if axes == "local":
        c = local_stress_map(thickness, surface)
    else:
        c = global_stress_map(shell_frames(model), thickness, surface)
    if at == "centre":
        return np.einsum("eijr,...er->...eij", c, res, optimize=True)
    return np.einsum("eijr,...epr->...epij", c, res, optimize=True)


def stress_rows(model, elements, surface: str = "top", component: str = "sxx") -> LinearRows:
    """Rows r (with their DOF ids) such that the centre value of ``component`` of
    the shell elements ``elements`` is r . u_flat."""
    _need(len(model.shells), "shells", "stress_rows", "add_shells")
    _choice("surface", surface, tuple(SURFACES))
    _choice("component", component, COMPONENTS)
    ne = len(model.shells)
    ids = np.atleast_1d(np.asarray(elements))
    if ids.ndim != 1 or not (ids.size == 0 or np.issubdtype(ids.dtype, np.integer)):
        raise InputError(f"elements: {elements!r} must be a shell element id or a 1-D sequence of them")
    ids = ids.astype(np.int64)
    bad = ids[(ids < 0) | (ids >= ne)]
    if len(bad):
        raise InputError(f"elements: shell element id {int(bad[0])} outside 0..{ne - 1}")
    op = shell_operator(model, "centre", ids)[:, 0]  # (m, 8, 24)
    if component in RESULTANT_COMPONENTS:
        weights = op[:, getattr(layouts.SHELL_RESULTANTS, component)]
    else:
        thickness = shell_thickness(model)[ids]
        if component in LOCAL_COMPONENTS:
            c = local_stress_map(thickness, surface)
            i, j = LOCAL_COMPONENTS[component]
        else:
            c = global_stress_map(shell_frames(model)[ids], thickness, surface)
            i, j = GLOBAL_COMPONENTS[component]
        weights = np.einsum("er,erj->ej", c[:, i, j], op)
    conn = model.shells.connectivity[ids]
    dofs = (6 * conn[:, :, None] + np.arange(6)[None, None, :]).reshape(len(ids), 24)
    return LinearRows(dofs.astype(np.int64), np.ascontiguousarray(weights))


# ----------------------------------------------------------------------- lines


def line_axial_rows(model, elements, kind: str = "truss") -> LinearRows:
    """Rows of the axial force N = E A / L e . (u2 - u1) (N, tension positive) of
    trusses (``kind`` 'truss') or beams ('beam') ``elements`` (m,): (m, 24) padded."""
    es = model.trusses if kind == "truss" else model.beams
    _need(
        len(es),
        f"{kind}es" if kind == "truss" else "beams",
        "line_axial_rows",
        "add_trusses" if kind == "truss" else "add_beams",
    )
    ids = np.atleast_1d(np.asarray(elements, dtype=np.int64))
    bad = ids[(ids < 0) | (ids >= len(es))]
    if len(bad):
        raise InputError(f"elements: {kind} element id {int(bad[0])} outside 0..{len(es) - 1}")
    conn = es.connectivity[ids]
    d = model.nodes[conn[:, 1]] - model.nodes[conn[:, 0]]
    length = np.linalg.norm(d, axis=1)
    ea = np.array([es.section_of(i).E * es.section_of(i).A for i in ids])
    k = (ea / length)[:, None] * (d / length[:, None])  # (m, 3)
    dofs = np.zeros((len(ids), 24), dtype=np.int64)
    weights = np.zeros((len(ids), 24))
    dofs[:, :3] = 6 * conn[:, :1] + np.arange(3)
    dofs[:, 3:6] = 6 * conn[:, 1:2] + np.arange(3)
    weights[:, :3], weights[:, 3:6] = -k, k
    return LinearRows(dofs, weights)


def line_forces(model, u) -> tuple[np.ndarray, bool]:
    """Section forces (k, n_lines, 2, 6) of beams then trusses, element axes."""
    batch, single = displacement_batch(model, u)
    conn, up, _ = model.line_element_data()
    ke = model.line_element_matrices("K")
    out = np.zeros((len(batch), len(conn), 2, 6))
    if len(conn):
        backend.ensure()
        xe = np.ascontiguousarray(model.nodes[conn])
        stress_kernels.line_end_forces(
            xe,
            np.ascontiguousarray(up),
            np.ascontiguousarray(ke),
            np.ascontiguousarray(conn, dtype=np.int32),
            _node_major(batch),
            out,
        )
    return out, single


def beam_forces(model, u) -> np.ndarray:
    _need(len(model.beams), "beams", "beam_forces", "add_beams")
    out, single = line_forces(model, u)
    out = out[:, : len(model.beams)]
    return out[0] if single else out


def truss_forces(model, u) -> np.ndarray:
    nb, nt = len(model.beams), len(model.trusses)
    _need(nt, "trusses", "truss_forces", "add_trusses")
    out, single = line_forces(model, u)
    axial = out[:, nb : nb + nt, 1, layouts.LINE_END_FORCES.N]
    return axial[0] if single else axial


# ------------------------------------------------------------ tensor functions


def _tensor(s, what="stress"):
    s = np.asarray(s, dtype=float)
    if s.ndim < 2 or s.shape[-2:] != (3, 3):
        raise InputError(f"{what}: shape {s.shape} must end with (3, 3)")
    return s


def von_mises(s) -> np.ndarray:
    """Von Mises equivalent stress of tensors (..., 3, 3) -> (...)."""
    s = _tensor(s)
    dev = s - np.trace(s, axis1=-2, axis2=-1)[..., None, None] * np.eye(3) / 3.0
    return np.sqrt(1.5 * np.einsum("...ij,...ij->...", dev, dev))


def principal(s):
    """Principal stresses (..., 3), descending (s1 >= s2 >= s3), and their unit
    directions (..., 3, 3) (column i belongs to value i)."""
    s = _tensor(s)
    w, v = np.linalg.eigh(0.5 * (s + np.swapaxes(s, -1, -2)))
    return w[..., ::-1], v[..., ::-1]


def shell_areas(model) -> np.ndarray:
    """(ne,) element areas (of the quad projected on its mean plane), m^2."""
    p = model.nodes[model.shells.connectivity]
    return 0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1)


def nodal_average(model, values, tags=None, axis=None) -> np.ndarray:
    """Area-weighted average at the nodes of per-shell-element values: the
    element axis ``axis`` (default: 0 if its length is the number of shells, else
    1, as in (k, ne, ...)) becomes the node axis. Node value = sum A_e v_e /
    sum A_e over the shells (of the given ``tags``, if any) that use the node;
    NaN at nodes without such shells. Average global tensors (not local ones,
    whose frames differ), and parts that meet at a kink separately (``tags``)."""
    shells = model.shells
    ne = len(shells)
    _need(ne, "shells", "nodal_average", "add_shells")
    v = np.asarray(values, dtype=float)
    if axis is None:
        axis = 0 if v.ndim and v.shape[0] == ne else 1
    if not (isinstance(axis, (int, np.integer)) and 0 <= axis < v.ndim and v.shape[axis] == ne):
        raise InputError(f"values: shape {v.shape} must have the {ne} shell elements on axis {axis}")
    use = np.ones(ne, dtype=bool)
    if tags is not None:
        wanted = {tags} if isinstance(tags, str) else set(tags)
        known = set(shells.tags)
        unknown = sorted(wanted - known)
        if unknown:
            raise InputError(f"tags: {unknown[0]!r} is not a shell tag of the model: use {sorted(known)}")
        use = np.array([t in wanted for t in shells.tags], dtype=bool)
    w = shell_areas(model) * use
    vv = np.moveaxis(v, axis, 0)  # (ne, ...)
    conn = shells.connectivity
    incidence = sp.csr_matrix((np.repeat(w, 4), (conn.ravel(), np.repeat(np.arange(ne), 4))), shape=(model.n_nodes, ne))
    num = incidence @ vv.reshape(ne, -1)
    den = np.asarray(incidence.sum(axis=1)).ravel()
    with np.errstate(invalid="ignore", divide="ignore"):
        avg = num / den[:, None]
    avg[den == 0] = np.nan
    return np.moveaxis(avg.reshape(model.n_nodes, *vv.shape[1:]), 0, axis)
