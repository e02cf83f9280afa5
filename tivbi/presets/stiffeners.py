"""Steel stiffeners of the girder variants, as beam lines on the mesh's node lines.

The paper names no stiffeners, but its variants need them: a 20 mm steel bottom
plate spanning 6 m between the webs and 10 m between diaphragms vibrates on its
own at 3.6 Hz, below the girder's first mode, and flat 9 mm web panels 2.1 m x
10 m do so from 12.4 Hz. Real steel box girders carry longitudinal ribs and
cross beams on the bottom flange and vertical stiffeners on flat webs; so do
the variants here (sizes in :mod:`tivbi.presets.bridges`).

Every stiffener is a chain of 2-node beams along existing node lines, sharing
the shells' nodes (no offset): the rib's eccentricity enters through its
bending inertia, taken as that of the rib with its tributary plate strip about
their common centroid, minus the strip's own inertia (the shell has that), see
:meth:`Rib.section`.

* ``web``: vertical stiffeners on both webs, full height, at columns spaced at
  most ``web_spacing`` between consecutive diaphragms;
* ``bottom``: longitudinal ribs on the bottom slab at the node lines nearest the
  fractions ``bottom_eta`` of its half-width (-1 left web ... 0 centre ... 1 right web);
* ``crossbeam``: transverse beams across the bottom slab, web to web, at columns
  spaced at most ``crossbeam_spacing`` between diaphragms.

Target positions are snapped to the nearest node column / line of the mesh
(exact for the paper's meshes at h = 1 ... 0.0625 m for the web stiffeners, within
half a column spacing otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tivbi import validate
from tivbi.errors import InputError
from tivbi.mesh import STEEL_Q345, BeamSpec, Material, Mesh

PART = "stiffener"


def _positive(owner: str, name: str, value, zero_ok: bool = False) -> None:
    validate.number(f"{owner}.{name}", value, minimum=0.0, strict=not zero_ok, unit="m")


@dataclass(frozen=True)
class Rib:
    """A welded steel rib: a plate ``depth`` x ``thickness`` standing on the
    stiffened plate, with an optional flange ``flange_width`` x
    ``flange_thickness`` on its free edge (a T; 0 for a flat bar). m."""

    depth: float
    thickness: float
    flange_width: float = 0.0
    flange_thickness: float = 0.0
    material: Material = STEEL_Q345

    def __post_init__(self):
        _positive("Rib", "depth", self.depth)
        _positive("Rib", "thickness", self.thickness)
        _positive("Rib", "flange_width", self.flange_width, zero_ok=True)
        _positive("Rib", "flange_thickness", self.flange_thickness, zero_ok=True)
        if (self.flange_width > 0) != (self.flange_thickness > 0):
            raise InputError(f"Rib flange {self.flange_width!r} x {self.flange_thickness!r} m: give both or neither")

    @property
    def area(self) -> float:
        """Cross-section area of the rib, m^2."""
        return self.depth * self.thickness + self.flange_width * self.flange_thickness

    def section(self, plate_thickness: float, plate_material: Material, strip_width: float) -> BeamSpec:
        """Beam section of the rib on a plate (the beam lies on the plate's mid-plane).

        Iy (bending out of the plate) = I of rib + plate strip (width
        ``strip_width``, transformed to the rib's modulus) about their common
        centroid, minus the strip's own b t^3 / 12; A, Iz, J and the mass are
        the rib's alone (J = sum b t^3 / 3 of its plates). SI units.
        """
        n = plate_material.E / self.material.E
        tp = plate_thickness
        # (area, centroid above the plate mid-plane, own inertia) of plate strip, rib web, rib flange
        parts = np.array(
            [
                [n * strip_width * tp, 0.0, n * strip_width * tp**3 / 12],
                [self.depth * self.thickness, tp / 2 + self.depth / 2, self.thickness * self.depth**3 / 12],
                [
                    self.flange_width * self.flange_thickness,
                    tp / 2 + self.depth + self.flange_thickness / 2,
                    self.flange_width * self.flange_thickness**3 / 12,
                ],
            ]
        )
        a, z, own = parts.T
        zc = np.sum(a * z) / np.sum(a)
        iy = float(np.sum(own + a * (z - zc) ** 2) - own[0])
        iz = self.depth * self.thickness**3 / 12 + self.flange_thickness * self.flange_width**3 / 12
        j = (self.depth * self.thickness**3 + self.flange_width * self.flange_thickness**3) / 3
        return BeamSpec(E=self.material.E, G=self.material.G, A=self.area, Iy=iy, Iz=iz, J=j, rho=self.material.rho)


@dataclass(frozen=True)
class Stiffeners:
    """Which stiffeners a girder carries (see the module notes); all optional.

    Attributes:
        web_rib, web_spacing: vertical web stiffeners and their largest spacing, m.
        bottom_rib, bottom_eta: longitudinal bottom-slab ribs and their positions
            as fractions of the bottom half-width, in (-1, 1).
        crossbeam, crossbeam_spacing: transverse bottom beams and their largest spacing, m.
    """

    web_rib: Rib | None = None
    web_spacing: float = 1.0
    bottom_rib: Rib | None = None
    bottom_eta: tuple[float, ...] = ()
    crossbeam: Rib | None = None
    crossbeam_spacing: float = 1.6

    def __post_init__(self):
        _positive("Stiffeners", "web_spacing", self.web_spacing)
        _positive("Stiffeners", "crossbeam_spacing", self.crossbeam_spacing)
        eta = tuple(float(e) for e in self.bottom_eta)
        object.__setattr__(self, "bottom_eta", eta)
        if any(not -1.0 < e < 1.0 for e in eta):
            raise InputError(
                f"Stiffeners.bottom_eta = {self.bottom_eta!r}: fractions of the bottom half-width "
                f"must lie in (-1, 1) (the webs are at -1 and 1)"
            )
        if eta and self.bottom_rib is None:
            raise InputError("Stiffeners.bottom_eta is given but bottom_rib is None: give the rib section")

    @property
    def empty(self) -> bool:
        return self.web_rib is None and not self.bottom_eta and self.crossbeam is None


def _column_grid(mesh: Mesh, ids: np.ndarray, across: int, what: str) -> np.ndarray:
    """Node ids as an (nx, m) grid: columns of equal x, sorted along axis ``across`` within each."""
    p = mesh.nodes[ids]
    ids = ids[np.lexsort((p[:, across], np.round(p[:, 0], 9)))]
    _, counts = np.unique(np.round(mesh.nodes[ids, 0], 9), return_counts=True)
    if np.ptp(counts) != 0:
        raise InputError(
            f"stiffeners: the {what} nodes do not form columns of equal size along x "
            f"({counts.min()}..{counts.max()} per column); stiffeners need a structured box-girder mesh"
        )
    return ids.reshape(len(counts), counts[0])


def _bay_targets(x_columns: np.ndarray, diaphragm_x: np.ndarray, spacing: float) -> tuple[np.ndarray, float]:
    """Column indices of stiffeners spaced evenly, at most ``spacing`` apart, inside
    every bay between diaphragms, and the largest pitch used (m)."""
    if len(diaphragm_x) < 2:
        raise InputError(f"stiffeners: need two or more diaphragms to bound the bays; got x = {diaphragm_x.tolist()}")
    picks, pitch = [], 0.0
    for a, b in zip(diaphragm_x[:-1], diaphragm_x[1:]):
        n = math.ceil((b - a) / spacing - 1e-9)
        targets = a + (b - a) * np.arange(1, n) / n
        picks.append(np.argmin(np.abs(x_columns[None, :] - targets[:, None]), axis=1))
        pitch = max(pitch, (b - a) / n)
    return np.unique(np.concatenate(picks)), pitch


def _chains(grid: np.ndarray, axis: int) -> np.ndarray:
    """Segments between consecutive nodes of a grid along ``axis`` -> (k, 2)."""
    a = np.moveaxis(grid, axis, -1)
    return np.stack([a[..., :-1], a[..., 1:]], axis=-1).reshape(-1, 2)


def add_stiffeners(mesh: Mesh, stiffeners: Stiffeners, diaphragm_x) -> Mesh:
    """A copy of ``mesh`` with the stiffeners as beam lines of part ``stiffener``.

    Sections ``web_stiffener``, ``bottom_rib``, ``crossbeam``; the tributary strip
    of each rib is its spacing. ``diaphragm_x`` (m) bounds the bays.
    """
    if stiffeners.empty:
        return mesh
    dx = np.unique(np.asarray(diaphragm_x, float))
    lines, names, sections = [], [], dict(mesh.sections)

    def plate(part: str):
        spec = mesh.sections[mesh.section_names[mesh.quad_section[mesh.quads_of(part)[0]]]]
        return spec.t, Material(E=spec.E, nu=spec.nu, rho=spec.rho)

    def add(name: str, segs: np.ndarray, spec: BeamSpec):
        lines.append(segs)
        names.extend([name] * len(segs))
        sections[name] = spec

    if stiffeners.web_rib is not None:
        web = mesh.nodes_of("web")
        right = _column_grid(mesh, web[mesh.nodes[web, 1] > 0], 2, "right web")
        left = _column_grid(mesh, web[mesh.nodes[web, 1] < 0], 2, "left web")
        cols, spacing = _bay_targets(mesh.nodes[right[:, 0], 0], dx, stiffeners.web_spacing)
        t, mat = plate("web")
        add(
            "web_stiffener",
            np.concatenate([_chains(right[cols], 1), _chains(left[cols], 1)]),
            stiffeners.web_rib.section(t, mat, spacing),
        )
    if stiffeners.bottom_eta or stiffeners.crossbeam is not None:
        bottom = _column_grid(mesh, mesh.nodes_of("bottom"), 1, "bottom slab")
        t, mat = plate("bottom")
        x_cols = mesh.nodes[bottom[:, 0], 0]
        if stiffeners.bottom_eta:
            eta = np.linspace(-1.0, 1.0, bottom.shape[1])
            rows = np.unique(np.argmin(np.abs(eta[None, :] - np.asarray(stiffeners.bottom_eta)[:, None]), axis=1))
            width = float(np.ptp(mesh.nodes[bottom[0], 1]))
            add(
                "bottom_rib",
                _chains(bottom[:, rows], 0),
                stiffeners.bottom_rib.section(t, mat, width / (len(rows) + 1)),
            )
        if stiffeners.crossbeam is not None:
            cols, spacing = _bay_targets(x_cols, dx, stiffeners.crossbeam_spacing)
            add("crossbeam", _chains(bottom[cols], 1), stiffeners.crossbeam.section(t, mat, spacing))
    new = np.concatenate(lines)
    return Mesh.from_tags(
        mesh.nodes,
        mesh.quads,
        mesh.quad_part_names,
        mesh.quad_section_names,
        sections=sections,
        lines=np.concatenate([mesh.lines, new]),
        line_parts=np.concatenate([np.asarray(mesh.part_names, dtype=object)[mesh.line_part], [PART] * len(new)]),
        line_sections=np.concatenate([np.asarray(mesh.section_names, dtype=object)[mesh.line_section], names]),
        node_sets=dict(mesh.node_sets),
        deck_grid=mesh.deck_grid,
        junctions=mesh.junctions,
    )
