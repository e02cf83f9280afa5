"""Column layouts of the arrays the Taichi kernels read and write, declared once.

Each :class:`Layout` names the columns of a per-element row; kernels index with
the names (``mat[e, SHELL_MATERIAL.t]``; Python ints, constant when Taichi
compiles the kernel) and the rows are built from the section objects by field
name (:meth:`Layout.row`), so neither side depends on the order of a dataclass's
fields.

* ``SHELL_MATERIAL`` (E, nu, t, rho): one row per shell, from a ShellSection.
* ``SHELL_GEOM``: written by ``shell_kernels.shell_stiffness``; the element
  frame, rows e1, e2, e3 in global axes (``e1x .. e3z``, row-major, so column
  ``e1x + 3 i + j`` is R[i, j]), then the offsets ``z0 .. z3`` of the real nodes
  from the element's mean plane along e3 (the warping-correction links).
* ``LINE_PROPS`` (kind, E, G, A, Iy, Iz, J, rho): one row per beam or truss;
  ``kind`` is ``BEAM`` or ``TRUSS``; a truss has no G, Iy, Iz, J (the row holds
  ``TRUSS_DEFAULTS`` there; the kernels do not read them for a truss).
* ``SHELL_RESULTANTS`` (Nxx, Nyy, Nxy, Mxx, Myy, Mxy, Qxz, Qyz): the rows of the
  shell stress-resultant operator (``stress_kernels``), element frame, N/m and
  N m/m.
* ``LINE_END_FORCES`` (N, Vy, Vz, T, My, Mz): the section forces at each end of a
  line element (``stress_kernels.line_end_forces``), element axes, N and N m.
"""

from __future__ import annotations

import numpy as np


class Layout:
    """Named columns of a kernel array row: ``layout.NAME`` is the column index."""

    def __init__(self, *names: str):
        if len(set(names)) != len(names):
            raise ValueError(f"Layout: repeated column names in {names}")
        self.names = tuple(names)
        for i, name in enumerate(names):
            setattr(self, name, i)

    @property
    def width(self) -> int:
        """Number of columns."""
        return len(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def __repr__(self) -> str:
        return f"Layout{self.names}"

    def row(self, obj=None, **values) -> list[float]:
        """One row: each column from ``values`` if given there, else from the
        attribute of ``obj`` of the same name (an AttributeError names a column
        that neither provides)."""
        out = []
        for name in self.names:
            out.append(float(values[name] if name in values else getattr(obj, name)))
        return out

    def table(self, objs, **values) -> np.ndarray:
        """Rows of several objects, (len(objs), width)."""
        return np.array([self.row(o, **values) for o in objs], dtype=float).reshape(-1, self.width)


SHELL_MATERIAL = Layout("E", "nu", "t", "rho")

SHELL_GEOM = Layout(
    "e1x",
    "e1y",
    "e1z",
    "e2x",
    "e2y",
    "e2z",
    "e3x",
    "e3y",
    "e3z",
    "z0",
    "z1",
    "z2",
    "z3",
)

LINE_PROPS = Layout("kind", "E", "G", "A", "Iy", "Iz", "J", "rho")

SHELL_RESULTANTS = Layout("Nxx", "Nyy", "Nxy", "Mxx", "Myy", "Mxy", "Qxz", "Qyz")

LINE_END_FORCES = Layout("N", "Vy", "Vz", "T", "My", "Mz")

#: values of LINE_PROPS.kind
BEAM = 0.0
TRUSS = 1.0
#: the columns a truss section does not have
TRUSS_DEFAULTS = dict(G=1.0, Iy=0.0, Iz=0.0, J=0.0)


def shell_material_rows(sections) -> np.ndarray:
    """SHELL_MATERIAL rows of ShellSections, (len(sections), 4)."""
    return SHELL_MATERIAL.table(sections)


def line_props_rows(sections, kind: float) -> np.ndarray:
    """LINE_PROPS rows of BeamSections (kind BEAM) or TrussSections (kind TRUSS)."""
    extra = dict(TRUSS_DEFAULTS) if kind == TRUSS else {}
    return LINE_PROPS.table(sections, kind=kind, **extra)
