"""What kind of mode a shape is: bending, torsion, lateral, local — from the shape.

Every transverse node column (nodes sharing one x) of a girder is a cross
section. Its mass-weighted rigid motion in the y-z plane is fitted to each mode
shape: lateral translation v0, vertical translation w0 and rotation theta about
the section's mass centre (y_c, z_c). With node masses m_i (lumped mass
diagonal) the fit is mass-orthogonal, so the kinetic energy of the
translations splits exactly into

    sum_i m_i |u_i|^2 = sum_c M_c (v0^2 + w0^2) + sum_c J_c theta^2 + sum_i m_i ux_i^2 + residual,

shares ``lateral``, ``vertical``, ``torsion``, ``axial`` and ``distortion`` (the
residual: the section does not move rigidly — slab or web panels bend on
their own, or the cell distorts). Rules, in order:

* distortion share > the largest rigid share -> ``local <part>``, the part
  (by shell tag; beams and trusses only where a model has no shells) whose
  nodes carry the most residual energy per node;
* axial share the largest -> ``axial``;
* two rigid shares that each hold >= 25 % of the energy, one of them torsion
  -> ``bending-torsion``; vertical and lateral both >= 25 % -> ``vertical-lateral``;
* otherwise the largest: ``vertical bending``, ``lateral bending``, ``torsion``.

Symmetry about the girder's mid-length x_m: the correlation
s = sum_c M_c f(x) f(2 x_m - x) / sum_c M_c f(x)^2 of the dominant section
field f (w0, v0 or theta; interpolated at the mirrored x) is +1 for symmetric
and -1 for antisymmetric shapes; |s| < 0.5 is ``none``. ``half_waves`` counts
the sign changes of f (ignoring |f| < 10 % of its peak) plus one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tivbi.errors import InputError
from tivbi.fem import Model

SHARES = ("vertical", "lateral", "torsion", "axial", "distortion")
KINDS = ("vertical bending", "lateral bending", "torsion", "bending-torsion", "vertical-lateral", "axial")
COUPLED_SHARE = 0.25
SYMMETRY_LEVEL = 0.5
WAVE_LEVEL = 0.1


@dataclass(frozen=True)
class ModeKind:
    """Classification of one mode shape.

    Attributes:
        kind: one of :data:`KINDS` or ``local <part>`` (``local web``, ``local bottom``, ...).
        symmetry: ``symmetric``, ``antisymmetric`` or ``none`` about the girder's mid-length.
        half_waves: half-waves of the dominant section field along x (0 for local modes).
        shares: kinetic-energy shares (dict over :data:`SHARES`, summing to 1).
    """

    kind: str
    symmetry: str
    half_waves: int
    shares: dict

    @property
    def label(self) -> str:
        """E.g. ``1st symmetric vertical bending`` or ``local web``."""
        if self.kind.startswith("local") or self.symmetry == "none":
            return self.kind
        n = self.half_waves
        order = max(1, (n + 1) // 2 if self.symmetry == "symmetric" else n // 2)
        nth = {1: "1st", 2: "2nd", 3: "3rd"}.get(order, f"{order}th")
        return f"{nth} {self.symmetry} {self.kind}"


class SectionFit:
    """The cross sections (node columns) of a model and their rigid-motion fit.

    Args:
        model: any model whose nodes form transverse columns at shared x
            (the box-girder meshes do); node masses from its lumped mass.
        tol: nodes whose x differ by less than this share a column, m.
    """

    def __init__(self, model: Model, tol: float = 1e-6):
        nodes = model.nodes
        self.model = model
        mass = model.mass(lumped=True).diagonal().reshape(-1, 6)[:, 0]
        self.node_mass = mass
        key = np.round(nodes[:, 0] / tol).astype(np.int64)
        cols, self.column = np.unique(key, return_inverse=True)
        self.column = self.column.ravel()
        nc = len(cols)
        self.n_columns = nc
        self.column_mass = np.bincount(self.column, mass, nc)
        self.x = np.bincount(self.column, mass * nodes[:, 0], nc) / self.column_mass
        yc = np.bincount(self.column, mass * nodes[:, 1], nc) / self.column_mass
        zc = np.bincount(self.column, mass * nodes[:, 2], nc) / self.column_mass
        self.dy = nodes[:, 1] - yc[self.column]
        self.dz = nodes[:, 2] - zc[self.column]
        self.column_inertia = np.bincount(self.column, mass * (self.dy**2 + self.dz**2), nc)
        self.x_mid = 0.5 * (nodes[:, 0].min() + nodes[:, 0].max())
        sets = [es for es in (model.shells, model.beams, model.trusses) if len(es)][:1]
        parts = sorted(set(sets[0].tags)) if sets else []
        self.parts = tuple(parts)
        member = np.zeros((len(parts), model.n_nodes), bool)
        for es in sets:
            code = np.searchsorted(parts, np.asarray(es.tags, dtype=object).astype(str))
            member[np.repeat(code, es.connectivity.shape[1]), es.connectivity.ravel()] = True
        self.part_nodes = member

    def fit(self, shape: np.ndarray) -> dict:
        """Section fields (per column) and energies of one shape (n_nodes, 6)."""
        u = np.asarray(shape, dtype=float)[:, :3]
        m, c, nc = self.node_mass, self.column, self.n_columns
        v0 = np.bincount(c, m * u[:, 1], nc) / self.column_mass
        w0 = np.bincount(c, m * u[:, 2], nc) / self.column_mass
        twist = np.bincount(c, m * (-self.dz * u[:, 1] + self.dy * u[:, 2]), nc)
        theta = np.divide(twist, self.column_inertia, out=np.zeros(nc), where=self.column_inertia > 0)  # beam lines: 0
        ry = u[:, 1] - v0[c] + theta[c] * self.dz
        rz = u[:, 2] - w0[c] - theta[c] * self.dy
        residual = m * (ry**2 + rz**2)
        energy = {
            "vertical": float(np.sum(self.column_mass * w0**2)),
            "lateral": float(np.sum(self.column_mass * v0**2)),
            "torsion": float(np.sum(self.column_inertia * theta**2)),
            "axial": float(np.sum(m * u[:, 0] ** 2)),
            "distortion": float(residual.sum()),
        }
        return {"vertical": w0, "lateral": v0, "torsion": theta, "energy": energy, "residual": residual}

    def classify(self, shape: np.ndarray) -> ModeKind:
        """Kind, symmetry and half-waves of one mode shape (n_nodes, 6)."""
        fit = self.fit(shape)
        energy = fit["energy"]
        total = sum(energy.values())
        if not total > 0:
            raise InputError("classify: the mode shape has no translational motion")
        shares = {k: v / total for k, v in energy.items()}
        rigid = ("vertical", "lateral", "torsion")
        top = sorted(rigid, key=lambda k: -shares[k])
        if shares["distortion"] > shares[top[0]]:
            per_part = self.part_nodes @ fit["residual"] / np.maximum(self.part_nodes.sum(axis=1), 1)
            return ModeKind(f"local {self.parts[int(np.argmax(per_part))]}", "none", 0, shares)
        if shares["axial"] > shares[top[0]]:
            return ModeKind("axial", "none", 0, shares)
        first, second = top[0], top[1]
        if shares[second] >= COUPLED_SHARE and "torsion" in (first, second):
            kind = "bending-torsion"
        elif shares[second] >= COUPLED_SHARE:
            kind = "vertical-lateral"
        else:
            kind = {"vertical": "vertical bending", "lateral": "lateral bending", "torsion": "torsion"}[first]
        field = fit[first]
        return ModeKind(kind, self._symmetry(field), _half_waves(field), shares)

    def _symmetry(self, f: np.ndarray) -> str:
        mirrored = np.interp(2.0 * self.x_mid - self.x, self.x, f)
        s = float(np.sum(self.column_mass * f * mirrored) / np.sum(self.column_mass * f * f))
        if s >= SYMMETRY_LEVEL:
            return "symmetric"
        if s <= -SYMMETRY_LEVEL:
            return "antisymmetric"
        return "none"


def _half_waves(f: np.ndarray) -> int:
    big = f[np.abs(f) >= WAVE_LEVEL * np.abs(f).max()]
    return int(np.count_nonzero(np.diff(np.sign(big)) != 0)) + 1
