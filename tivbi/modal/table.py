"""Modal analysis table: frequencies, effective mass fractions, mode kinds.

Effective mass of mode i in direction r (mass-normalised shape phi_i, consistent
mass M): m_eff = (phi_i^T M r)^2; its fraction is m_eff / (r^T M r). r is a
rigid-body field: unit translation along x, y or z, or a unit rotation about
the x axis through the model's mass centre (rotations included). Supported
DOFs are zero in phi, so the fractions of all modes add up to the share of the
mass that is free to move (below 1 for the girders: the support lines' share).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tivbi.errors import InputError
from tivbi.fem import Model
from tivbi.modal.classify import SectionFit

DIRECTIONS = ("x", "y", "z", "rx")


def rigid_fields(model: Model) -> np.ndarray:
    """(4, n_nodes, 6) unit translations x, y, z and unit rotation about x
    through the mass centre (y_c, z_c)."""
    nodes = model.nodes
    mass = model.mass(lumped=True).diagonal().reshape(-1, 6)[:, 0]
    c = mass @ nodes / mass.sum()
    r = np.zeros((4, model.n_nodes, 6))
    for k in range(3):
        r[k, :, k] = 1.0
    r[3, :, 1] = -(nodes[:, 2] - c[2])
    r[3, :, 2] = nodes[:, 1] - c[1]
    r[3, :, 3] = 1.0
    return r


@dataclass(frozen=True)
class ModalTable:
    """The lowest modes of a model.

    Attributes:
        frequencies_hz: (k,) natural frequencies, Hz.
        shapes: (k, n_nodes, 6) mass-normalised mode shapes.
        kinds: a :class:`tivbi.modal.ModeKind` per mode.
        effective_mass_fraction: (k, 4) fractions for :data:`DIRECTIONS`.
        reference_mass: (4,) r^T M r: total mass (kg) for x, y, z; polar mass
            moment of inertia about the x axis through the mass centre (kg m^2).
    """

    frequencies_hz: np.ndarray
    shapes: np.ndarray
    kinds: tuple
    effective_mass_fraction: np.ndarray
    reference_mass: np.ndarray

    def __len__(self) -> int:
        return len(self.frequencies_hz)

    def rows(self) -> list[dict]:
        """One dict per mode: mode, f_hz, kind, label, symmetry, half_waves, m_x ... m_rx, shares."""
        out = []
        for i, (f, k) in enumerate(zip(self.frequencies_hz, self.kinds)):
            row = {
                "mode": i + 1,
                "f_hz": float(f),
                "kind": k.kind,
                "label": k.label,
                "symmetry": k.symmetry,
                "half_waves": k.half_waves,
            }
            row.update({f"m_{d}": float(v) for d, v in zip(DIRECTIONS, self.effective_mass_fraction[i])})
            row.update({f"share_{s}": float(v) for s, v in k.shares.items()})
            out.append(row)
        return out

    def markdown(self) -> str:
        """The table in Markdown: frequency, kind, effective mass fractions (%)."""
        head = "| mode | f (Hz) | kind | m_x % | m_y % | m_z % | m_rx % |\n|---|---|---|---|---|---|---|\n"
        body = "".join(
            f"| {r['mode']} | {r['f_hz']:.3f} | {r['label']} | {100 * r['m_x']:.1f} | {100 * r['m_y']:.1f} | "
            f"{100 * r['m_z']:.1f} | {100 * r['m_rx']:.1f} |\n"
            for r in self.rows()
        )
        return head + body

    def text(self) -> str:
        """The table as aligned plain text."""
        lines = [f"{'mode':>4} {'f (Hz)':>8}  {'kind':<38} {'m_x %':>6} {'m_y %':>6} {'m_z %':>6} {'m_rx %':>6}"]
        for r in self.rows():
            lines.append(
                f"{r['mode']:>4} {r['f_hz']:>8.3f}  {r['label']:<38} {100 * r['m_x']:>6.1f} "
                f"{100 * r['m_y']:>6.1f} {100 * r['m_z']:>6.1f} {100 * r['m_rx']:>6.1f}"
            )
        return "\n".join(lines)


def modal_table(model: Model, k: int = 10) -> ModalTable:
    """Lowest ``k`` modes of a supported model, their effective masses and kinds
    (the model keeps its stiffness factorisation for later solves)."""
    if not (isinstance(k, (int, np.integer)) and k >= 1):
        raise InputError(f"k = {k!r}: the number of modes must be an integer >= 1")
    return tabulate(model, *model.modes(int(k)))


def tabulate(model: Model, frequencies_hz: np.ndarray, shapes: np.ndarray) -> ModalTable:
    """Effective masses and kinds of given modes (mass-normalised shapes (k, n_nodes, 6))."""
    mass = model.mass()
    r = rigid_fields(model).reshape(4, -1)
    mr = (mass @ r.T).T  # (4, ndof)
    ref = np.einsum("ij,ij->i", r, mr)
    gamma = shapes.reshape(len(frequencies_hz), -1) @ mr.T  # (k, 4)
    fit = SectionFit(model)
    kinds = tuple(fit.classify(s) for s in shapes)
    return ModalTable(
        frequencies_hz=np.asarray(frequencies_hz),
        shapes=shapes,
        kinds=kinds,
        effective_mass_fraction=gamma**2 / ref[None, :],
        reference_mass=ref,
    )
