"""The mesh data type: nodes, quads and lines with part and section tags.

A :class:`Mesh` is a plain frozen container, independent of the finite-element
code (``tivbi.fem`` reads it, never the other way round). Coordinates are in m;
section properties are SI (Pa, m, m^2, m^4, kg/m^3).

Tags are stored as small integer codes per element, indexing
:attr:`Mesh.part_names` and :attr:`Mesh.section_names`; :meth:`Mesh.from_tags`
builds a mesh from per-element strings.
"""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from tivbi.errors import InputError
from tivbi.sections import BeamSection, ShellSection, TrussSection

#: The standard parts of a box girder, in code order.
PARTS: tuple[str, ...] = ("top", "bottom", "web", "diaphragm", "tendon")


# Section specs are the finite elements' section records (plain data, tivbi.sections).
ShellSpec, TrussSpec, BeamSpec = ShellSection, TrussSection, BeamSection
Spec = ShellSpec | TrussSpec | BeamSpec
_SPEC_KINDS = {cls.kind: cls for cls in (ShellSpec, TrussSpec, BeamSpec)}


def spec_to_dict(spec: Spec) -> dict:
    """A JSON-ready dict of a section spec, with its ``kind``."""
    return {"kind": spec.kind, **dataclasses.asdict(spec)}


def spec_from_dict(data: Mapping) -> Spec:
    """Inverse of :func:`spec_to_dict`."""
    data = dict(data)
    kind = data.pop("kind", None)
    if kind not in _SPEC_KINDS:
        raise InputError(f"section kind = {kind!r} is not one of {', '.join(sorted(_SPEC_KINDS))}")
    cls = _SPEC_KINDS[kind]
    names = [f.name for f in dataclasses.fields(cls)]
    if sorted(data) != sorted(names):
        raise InputError(f"{kind} section fields {sorted(data)} must be exactly {sorted(names)}")
    return cls(**{k: float(v) for k, v in data.items()})


def _frozen(a, dtype, shape_tail, what: str) -> np.ndarray:
    a = np.array(a, dtype=dtype, copy=True)
    if shape_tail is not None and (a.ndim != 1 + len(shape_tail) or a.shape[1:] != shape_tail):
        if a.size == 0:
            a = a.reshape((0,) + shape_tail)
        else:
            raise InputError(f"{what} has shape {a.shape}; expected (n, {', '.join(map(str, shape_tail))})")
    a.setflags(write=False)
    return a


def _codes(names: Sequence[str], what: str) -> tuple[tuple[str, ...], np.ndarray]:
    arr = np.asarray(names, dtype=str)
    if arr.ndim != 1:
        raise InputError(f"{what} must be a 1-D sequence of names; got shape {arr.shape}")
    table, codes = np.unique(arr, return_inverse=True)
    return tuple(str(s) for s in table), codes


@dataclass(frozen=True, eq=False)
class Mesh:
    """Quads (shells) and lines (trusses, beams) with part and section tags.

    Attributes:
        nodes: (n, 3) coordinates, m.
        quads: (e, 4) node ids per quad.
        quad_part, quad_section: (e,) codes into ``part_names`` / ``section_names``.
        part_names, section_names: the tag tables.
        sections: section name -> :class:`ShellSpec` / :class:`TrussSpec` / :class:`BeamSpec`.
        lines: (l, 2) node ids per line element; line_part, line_section as for quads.
        node_sets: named node-id arrays; ``support_0``, ``support_1``, ... are the
            bearing nodes of each support line, in order of x.
        deck_grid: (nx, ny) node ids of a structured deck (top slab), indexed
            [column along x, line across y]; None for an unstructured deck.
        junctions: the known multi-part edge signatures (sorted tuples of the
            part names of the quads sharing an edge), or None to accept any
            edge joining different parts with no part used more than twice.
    """

    nodes: np.ndarray
    quads: np.ndarray
    quad_part: np.ndarray
    quad_section: np.ndarray
    part_names: tuple[str, ...]
    section_names: tuple[str, ...]
    sections: Mapping[str, Spec]
    lines: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    line_part: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int16))
    line_section: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int16))
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    deck_grid: np.ndarray | None = None
    junctions: frozenset | None = None

    def __post_init__(self):
        s = object.__setattr__
        s(self, "nodes", _frozen(self.nodes, np.float64, (3,), "nodes"))
        s(self, "quads", _frozen(self.quads, np.int64, (4,), "quads"))
        s(self, "lines", _frozen(self.lines, np.int64, (2,), "lines"))
        for name, n in (
            ("quad_part", len(self.quads)),
            ("quad_section", len(self.quads)),
            ("line_part", len(self.lines)),
            ("line_section", len(self.lines)),
        ):
            a = _frozen(getattr(self, name), np.int16, (), name)
            if a.shape != (n,):
                raise InputError(f"{name} has shape {a.shape}; expected ({n},), one code per element")
            s(self, name, a)
        s(self, "part_names", tuple(str(p) for p in self.part_names))
        s(self, "section_names", tuple(str(p) for p in self.section_names))
        for codes, table, what in (
            (self.quad_part, self.part_names, "quad_part"),
            (self.line_part, self.part_names, "line_part"),
            (self.quad_section, self.section_names, "quad_section"),
            (self.line_section, self.section_names, "line_section"),
        ):
            if codes.size and (codes.min() < 0 or codes.max() >= len(table)):
                raise InputError(f"{what} codes must lie in [0, {len(table)}); got {codes.min()}..{codes.max()}")
        s(self, "sections", types.MappingProxyType(dict(self.sections)))
        s(
            self,
            "node_sets",
            types.MappingProxyType(
                {str(k): _frozen(v, np.int64, (), f"node_sets[{k!r}]") for k, v in self.node_sets.items()}
            ),
        )
        if self.deck_grid is not None:
            g = _frozen(self.deck_grid, np.int64, None, "deck_grid")
            if g.ndim != 2:
                raise InputError(f"deck_grid must be 2-D (nx, ny); got shape {g.shape}")
            s(self, "deck_grid", g)
        if self.junctions is not None:
            s(self, "junctions", frozenset(tuple(sorted(j)) for j in self.junctions))

    @classmethod
    def from_tags(
        cls,
        nodes,
        quads,
        quad_parts: Sequence[str],
        quad_sections: Sequence[str] | None = None,
        sections: Mapping[str, Spec] | None = None,
        lines=None,
        line_parts: Sequence[str] = (),
        line_sections: Sequence[str] | None = None,
        node_sets: Mapping[str, np.ndarray] | None = None,
        deck_grid=None,
        junctions=None,
    ) -> Mesh:
        """Build a mesh from per-element part (and section) names.

        A missing section list means each element's section is named after its part.
        Standard parts (:data:`PARTS`) keep their codes; other part names follow.
        """
        quad_parts = np.asarray(quad_parts, dtype=str).reshape(-1)
        line_parts = np.asarray(line_parts, dtype=str).reshape(-1)
        quad_sections = quad_parts if quad_sections is None else np.asarray(quad_sections, dtype=str)
        line_sections = line_parts if line_sections is None else np.asarray(line_sections, dtype=str)
        lines = np.zeros((0, 2), np.int64) if lines is None else lines
        nq = len(quad_parts)
        for what, a, n in (
            ("quad_parts", quad_parts, len(quads)),
            ("quad_sections", quad_sections, nq),
            ("line_parts", line_parts, len(lines)),
            ("line_sections", line_sections, len(line_parts)),
        ):
            if len(a) != n:
                raise InputError(f"{what} has {len(a)} names; expected {n}, one per element")
        used, part_codes = _codes(np.concatenate([quad_parts, line_parts]), "parts")
        part_names = PARTS + tuple(sorted(set(used) - set(PARTS)))
        part_codes = np.array([part_names.index(p) for p in used], np.int16)[part_codes]
        sec_names, sec_codes = _codes(np.concatenate([quad_sections, line_sections]), "sections")
        return cls(
            nodes=nodes,
            quads=quads,
            quad_part=part_codes[:nq],
            quad_section=sec_codes[:nq],
            part_names=part_names,
            section_names=sec_names,
            sections=dict(sections or {}),
            lines=lines,
            line_part=part_codes[nq:],
            line_section=sec_codes[nq:],
            node_sets=dict(node_sets or {}),
            deck_grid=deck_grid,
            junctions=junctions,
        )

    # ---- sizes -------------------------------------------------------------
    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_quads(self) -> int:
        return len(self.quads)

    @property
    def n_lines(self) -> int:
        return len(self.lines)

    @property
    def n_dof(self) -> int:
        """Degrees of freedom before supports: 6 per node (ux uy uz rx ry rz)."""
        return 6 * self.n_nodes

    # ---- tags ---------------------------------------------------------------
    def _part_code(self, part: str) -> int:
        if part not in self.part_names:
            raise InputError(f"part = {part!r} is not one of {', '.join(self.part_names)}")
        return self.part_names.index(part)

    def quads_of(self, part: str) -> np.ndarray:
        """Indices of the quads tagged ``part``."""
        return np.flatnonzero(self.quad_part == self._part_code(part))

    def lines_of(self, part: str) -> np.ndarray:
        """Indices of the lines tagged ``part``."""
        return np.flatnonzero(self.line_part == self._part_code(part))

    def nodes_of(self, part: str) -> np.ndarray:
        """Sorted node ids used by the elements tagged ``part``."""
        code = self._part_code(part)
        return np.unique(
            np.concatenate([self.quads[self.quad_part == code].ravel(), self.lines[self.line_part == code].ravel()])
        )

    @property
    def quad_part_names(self) -> np.ndarray:
        """(e,) part name of each quad."""
        return np.asarray(self.part_names, dtype=object)[self.quad_part]

    @property
    def quad_section_names(self) -> np.ndarray:
        """(e,) section name of each quad."""
        return np.asarray(self.section_names, dtype=object)[self.quad_section]

    @property
    def deck_quads(self) -> np.ndarray:
        """Indices of the deck (top slab) quads."""
        return self.quads_of("top")

    @property
    def deck_nodes(self) -> np.ndarray:
        """Node ids of the deck (top slab)."""
        return self.nodes_of("top")

    @property
    def supports(self) -> tuple[np.ndarray, ...]:
        """Bearing node ids of each support line (node sets ``support_0``, ...)."""
        out = []
        while f"support_{len(out)}" in self.node_sets:
            out.append(self.node_sets[f"support_{len(out)}"])
        return tuple(out)

    # ---- geometry -------------------------------------------------------------
    def quad_edge_lengths(self) -> np.ndarray:
        """(e, 4) lengths of the quad edges (corner k to k+1), m."""
        p = self.nodes[self.quads]
        return np.linalg.norm(np.roll(p, -1, axis=1) - p, axis=2)

    def quad_areas(self) -> np.ndarray:
        """(e,) quad areas from the diagonals (exact for flat quads), m^2."""
        p = self.nodes[self.quads]
        return 0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1)

    def summary(self) -> dict:
        """Counts: nodes, quads, lines, DOF, and quads/lines per part."""
        out = {"nodes": self.n_nodes, "quads": self.n_quads, "lines": self.n_lines, "dof": self.n_dof}
        for code, name in enumerate(self.part_names):
            nq = int(np.count_nonzero(self.quad_part == code))
            nl = int(np.count_nonzero(self.line_part == code))
            if nq or nl:
                out[name] = nq + nl
        return out
