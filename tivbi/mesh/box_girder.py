"""Parametric single-cell box girder with corrugated (or flat) steel webs.

Coordinates (m): x along the bridge, 0 at the first support; y across, 0 on the
centre line; z up, 0 on the top slab's mid-plane (the bottom slab's mid-plane is
at z = -slab_spacing). Shells sit on mid-surfaces: the webs run from the bottom
slab's mid-plane to the top slab's, the diaphragms fill the cell between them.

:class:`BoxGirder` holds the parameters (defaults: the paper's 30 m bridge as
a starting point for calibration); :func:`mesh_box_girder` turns it into a
conforming structured quad :class:`~tivbi.mesh.Mesh` for a target element size.
See ``docs/box_girder.md`` for the geometry, the defaults and the mesh scheme.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from tivbi import validate
from tivbi.errors import InputError
from tivbi.mesh.core import Mesh, ShellSpec, TrussSpec

VARIANTS: tuple[str, ...] = ("corrugated", "flat-web", "steel-bottom")

#: Edge signatures (sorted part names of the quads on an edge) a box girder has.
JUNCTIONS = frozenset(
    {
        ("top", "top", "web"),
        ("bottom", "web"),
        ("diaphragm", "top", "top"),
        ("diaphragm", "top"),
        ("bottom", "bottom", "diaphragm"),
        ("bottom", "diaphragm"),
        ("diaphragm", "web", "web"),
        ("diaphragm", "web"),
    }
)

#: A fold closer than this fraction of min(flat, inclined) to a support,
#: diaphragm or mid-span is moved onto it (no sliver elements).
FOLD_SNAP = 0.2


def _require(cond: bool, owner: str, name: str, value, accepted: str) -> None:
    if not cond:
        raise InputError(f"{owner}.{name} = {value!r}: {accepted}")


def _finite_positive(owner: str, name: str, value) -> None:
    validate.number(f"{owner}.{name}", value, minimum=0.0, strict=True)


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material: E (Pa), nu, rho (kg/m^3)."""

    E: float
    nu: float
    rho: float

    def __post_init__(self):
        _finite_positive("Material", "E", self.E)
        _finite_positive("Material", "rho", self.rho)
        _require(
            isinstance(self.nu, (int, float)) and -1.0 < self.nu < 0.5,
            "Material",
            "nu",
            self.nu,
            "must lie in (-1, 0.5)",
        )

    @property
    def G(self) -> float:
        """Shear modulus, Pa."""
        return self.E / (2.0 * (1.0 + self.nu))

    def shell(self, t: float) -> ShellSpec:
        """A shell section of thickness t (m) in this material."""
        return ShellSpec(E=self.E, nu=self.nu, t=t, rho=self.rho)


#: C50 concrete (paper Table 2).
CONCRETE_C50 = Material(E=34.5e9, nu=0.2, rho=2410.0)
#: Q345 steel (paper Table 2).
STEEL_Q345 = Material(E=206e9, nu=0.3, rho=7850.0)
#: Prestressing strand; Table 2 prints 1.95e10 MPa, read as 1.95e5 MPa = 195 GPa.
PRESTRESSING_STEEL = Material(E=195e9, nu=0.3, rho=7850.0)


@dataclass(frozen=True)
class Corrugation:
    """Trapezoidal corrugation of a steel web (defaults: Japanese 1600-type).

    The web's mid-surface is offset horizontally (in y, away from the centre
    line) by +depth/2 on outer flat panels and -depth/2 on inner ones; the
    inclined panels join them. One period (flat, inclined, flat, inclined) is
    2 (flat + inclined) = 1.6 m long along x.

    Attributes:
        flat: flat panel length a, m.
        inclined: inclined panel's projection b on the bridge axis, m.
        depth: corrugation depth d (offset between outer and inner flats), m.
        phase: x of the centre of an outer flat panel, m; None puts it at the
            mid-point of the first span (a single span is then mirror-symmetric).
    """

    flat: float = 0.43
    inclined: float = 0.37
    depth: float = 0.22
    phase: float | None = None

    def __post_init__(self):
        for name in ("flat", "inclined", "depth"):
            _finite_positive("Corrugation", name, getattr(self, name))
        _require(
            self.phase is None or (isinstance(self.phase, (int, float)) and math.isfinite(self.phase)),
            "Corrugation",
            "phase",
            self.phase,
            "must be a finite x coordinate in m, or None",
        )

    @property
    def inclined_length(self) -> float:
        """True length c of an inclined panel, m."""
        return math.hypot(self.inclined, self.depth)

    @property
    def period(self) -> float:
        """Length of one corrugation wave along x, m."""
        return 2.0 * (self.flat + self.inclined)

    @property
    def shear_factor(self) -> float:
        """G_eff / G = (a + b) / (a + c): the web's shear stiffness reduction."""
        return (self.flat + self.inclined) / (self.flat + self.inclined_length)

    @property
    def length_factor(self) -> float:
        """Developed web length per unit length along x: (a + c) / (a + b)."""
        return 1.0 / self.shear_factor

    def knots(self, x0: float, x1: float, phase: float) -> tuple[np.ndarray, np.ndarray]:
        """Fold points (x, offset) covering [x0, x1] plus one beyond each end, m."""
        a, b, p = self.flat, self.inclined, self.period
        u = np.array([0.0, a, a + b, 2 * a + b])
        o = 0.5 * self.depth * np.array([1.0, 1.0, -1.0, -1.0])
        start = phase - 0.5 * a
        k = np.arange(math.floor((x0 - start) / p) - 1, math.ceil((x1 - start) / p) + 1)
        x = (start + p * k[:, None] + u[None, :]).ravel()
        off = np.tile(o, len(k))
        keep = np.flatnonzero((x > x0) & (x < x1))
        sel = slice(keep[0] - 1, keep[-1] + 2) if len(keep) else slice(None)
        return x[sel], off[sel]


@dataclass(frozen=True)
class Tendon:
    """External tendon: a polyline of truss elements between diaphragm nodes.

    Attributes:
        points: (x, y, z) vertices, m, in increasing x; every x must be a
            diaphragm position (anchors and deviators); y, z are snapped to the
            nearest node of that diaphragm's mesh.
        area: steel area, m^2.
        material: tendon steel.
    """

    points: tuple[tuple[float, float, float], ...]
    area: float
    material: Material = PRESTRESSING_STEEL

    def __post_init__(self):
        pts = tuple(tuple(float(c) for c in p) for p in self.points)
        object.__setattr__(self, "points", pts)
        _require(
            len(pts) >= 2 and all(len(p) == 3 for p in pts),
            "Tendon",
            "points",
            self.points,
            "must be two or more (x, y, z) points",
        )
        xs = [p[0] for p in pts]
        _require(
            all(b > a for a, b in zip(xs, xs[1:])),
            "Tendon",
            "points",
            self.points,
            "x must increase strictly from point to point",
        )
        _finite_positive("Tendon", "area", self.area)


@dataclass(frozen=True)
class BoxGirder:
    """Parameters of a single-cell box girder (all lengths in m).

    Attributes:
        spans: span lengths between supports; several spans make a continuous girder.
        overhang: girder length beyond the first and last supports.
        height: overall girder height, top of the top slab to the bottom face of
            the bottom slab (default 2.375: slab mid-planes 2.1 apart).
        top_width, top_thickness: top slab (deck) width and thickness.
        bottom_width: bottom slab width, between the web mid-surfaces (mean over
            the corrugation); bottom_thickness: its thickness.
        web_slope: horizontal outward run of each web per unit rise (0: vertical).
        web_thickness: steel web plate thickness.
        corrugation: web corrugation profile; None for a flat web.
        diaphragms: x of the transverse diaphragms; None: at every support and at
            the third points of every span.
        diaphragm_thickness: thickness of diaphragms away from supports.
        support_diaphragm_thickness: thickness of diaphragms at supports.
        bearings_y: y of the bearings on the bottom slab at each support (snapped
            to the nearest bottom-slab node); None: every bottom-slab node on the
            support line (the paper's boundary condition).
        tendons: external tendons (trusses between diaphragms).
        slab_material, bottom_material, web_material, diaphragm_material.
    """

    spans: tuple[float, ...] = (30.0,)
    overhang: float = 0.0
    height: float = 2.375
    top_width: float = 11.0
    top_thickness: float = 0.25
    bottom_width: float = 6.75
    bottom_thickness: float = 0.30
    web_slope: float = 0.0
    web_thickness: float = 0.009
    corrugation: Corrugation | None = field(default_factory=Corrugation)
    diaphragms: tuple[float, ...] | None = None
    diaphragm_thickness: float = 0.30
    support_diaphragm_thickness: float = 0.60
    bearings_y: tuple[float, ...] | None = None
    tendons: tuple[Tendon, ...] = ()
    slab_material: Material = CONCRETE_C50
    bottom_material: Material = CONCRETE_C50
    web_material: Material = STEEL_Q345
    diaphragm_material: Material = CONCRETE_C50

    def __post_init__(self):
        own = "BoxGirder"
        for name in ("spans", "diaphragms", "bearings_y", "tendons"):
            value = getattr(self, name)
            if value is not None:
                _require(name == "tendons" or np.ndim(value) == 1, own, name, value, "must be a sequence")
                object.__setattr__(self, name, tuple(value) if name == "tendons" else tuple(float(v) for v in value))
        _require(len(self.spans) >= 1, own, "spans", self.spans, "must hold at least one span length")
        for s in self.spans:
            _require(math.isfinite(s) and s > 0, own, "spans", self.spans, "span lengths must be positive")
        _require(
            isinstance(self.overhang, (int, float)) and math.isfinite(self.overhang) and self.overhang >= 0,
            own,
            "overhang",
            self.overhang,
            "must be a length >= 0",
        )
        for name in (
            "height",
            "top_width",
            "top_thickness",
            "bottom_width",
            "bottom_thickness",
            "web_thickness",
            "diaphragm_thickness",
            "support_diaphragm_thickness",
        ):
            _finite_positive(own, name, getattr(self, name))
        _require(
            isinstance(self.web_slope, (int, float)) and abs(self.web_slope) <= 1.0,
            own,
            "web_slope",
            self.web_slope,
            "must lie in [-1, 1] (horizontal run per unit rise)",
        )
        _require(
            self.slab_spacing > 0,
            own,
            "height",
            self.height,
            f"must exceed top_thickness/2 + bottom_thickness/2 = "
            f"{0.5 * (self.top_thickness + self.bottom_thickness):g} m",
        )
        for name in ("slab_material", "bottom_material", "web_material", "diaphragm_material"):
            _require(isinstance(getattr(self, name), Material), own, name, getattr(self, name), "must be a Material")
        _require(
            self.corrugation is None or isinstance(self.corrugation, Corrugation),
            own,
            "corrugation",
            self.corrugation,
            "must be a Corrugation or None (flat web)",
        )
        hd = self.half_depth
        _require(
            min(self.web_bottom_y, self.web_top_y) - hd > 0,
            own,
            "bottom_width",
            self.bottom_width,
            f"the webs (corrugation half depth {hd:g} m, web_slope {self.web_slope:g}) would cross the centre line",
        )
        _require(
            self.top_width / 2 - self.web_top_y - hd > 0,
            own,
            "top_width",
            self.top_width,
            f"must exceed 2 * (web top y + corrugation depth/2) = {2 * (self.web_top_y + hd):g} m "
            f"(the top slab needs cantilevers outside the webs)",
        )
        x0, x1 = self.x_start, self.x_end
        for x in self.diaphragm_x:
            _require(
                x0 - 1e-9 <= x <= x1 + 1e-9,
                own,
                "diaphragms",
                self.diaphragms,
                f"positions must lie on the girder, in [{x0:g}, {x1:g}] m",
            )
        if self.bearings_y is not None:
            _require(len(self.bearings_y) >= 1, own, "bearings_y", self.bearings_y, "must hold at least one y")
            for y in self.bearings_y:
                _require(
                    abs(y) <= self.web_bottom_y - hd,
                    own,
                    "bearings_y",
                    self.bearings_y,
                    f"bearings must lie on the bottom slab, |y| <= {self.web_bottom_y - hd:g} m",
                )
        for i, tendon in enumerate(self.tendons):
            _require(isinstance(tendon, Tendon), own, f"tendons[{i}]", tendon, "must be a Tendon")
            for x, y, z in tendon.points:
                _require(
                    np.min(np.abs(self.diaphragm_x - x)) <= 1e-6,
                    own,
                    f"tendons[{i}].points",
                    (x, y, z),
                    f"x must be a diaphragm position, one of {self.diaphragm_x.tolist()} m",
                )
                inside = -self.slab_spacing <= z <= 0 and abs(y) <= self.web_y(z) - hd
                _require(
                    inside,
                    own,
                    f"tendons[{i}].points",
                    (x, y, z),
                    "must lie inside the box cell (between the webs and the slab mid-planes)",
                )

    # ---- variants ----------------------------------------------------------
    @classmethod
    def variant(cls, name: str = "corrugated", **overrides) -> BoxGirder:
        """The paper's girder variants (section 4.4), any field overridable.

        * ``corrugated``: corrugated steel webs, concrete slabs (the defaults).
        * ``flat-web``: flat steel webs of the same thickness.
        * ``steel-bottom``: a 20 mm Q345 bottom plate instead of the concrete
          bottom slab, girder height 2.6 m.
        """
        base = {
            "corrugated": {},
            "flat-web": {"corrugation": None},
            "steel-bottom": {"bottom_material": STEEL_Q345, "bottom_thickness": 0.020, "height": 2.6},
        }
        if name not in base:
            raise InputError(f"variant = {name!r} is not one of {', '.join(VARIANTS)}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise InputError(f"BoxGirder has no field(s) {unknown}; fields: {sorted(known)}")
        return cls(**{**base[name], **overrides})

    # ---- derived geometry ----------------------------------------------------
    @property
    def length(self) -> float:
        """Total length between the first and the last support, m."""
        return float(sum(self.spans))

    @property
    def support_x(self) -> np.ndarray:
        """x of the supports, m."""
        return np.concatenate([[0.0], np.cumsum(self.spans)])

    @property
    def midspan_x(self) -> np.ndarray:
        """x of the span mid-points, m."""
        s = self.support_x
        return 0.5 * (s[:-1] + s[1:])

    @property
    def x_start(self) -> float:
        return -float(self.overhang)

    @property
    def x_end(self) -> float:
        return self.length + float(self.overhang)

    @property
    def slab_spacing(self) -> float:
        """Distance between the top and bottom slab mid-planes (the web height), m."""
        return self.height - 0.5 * (self.top_thickness + self.bottom_thickness)

    @property
    def half_depth(self) -> float:
        """Half the corrugation depth (0 for flat webs), m."""
        return 0.0 if self.corrugation is None else 0.5 * self.corrugation.depth

    @property
    def web_bottom_y(self) -> float:
        """|y| of the web mid-surface at the bottom slab (corrugation mean), m."""
        return 0.5 * self.bottom_width

    @property
    def web_top_y(self) -> float:
        """|y| of the web mid-surface at the top slab (corrugation mean), m."""
        return self.web_bottom_y + self.web_slope * self.slab_spacing

    def web_y(self, z) -> np.ndarray:
        """|y| of the web mid-surface (corrugation mean) at height z, m."""
        return self.web_bottom_y + self.web_slope * (np.asarray(z) + self.slab_spacing)

    @property
    def cantilever(self) -> float:
        """Top slab length outside the web (mean over the corrugation), m."""
        return 0.5 * self.top_width - self.web_top_y

    @property
    def corrugation_phase(self) -> float:
        """x of the centre of an outer flat panel (resolved default), m."""
        c = self.corrugation
        if c is None or c.phase is None:
            return 0.5 * self.spans[0]
        return float(c.phase)

    @property
    def diaphragm_x(self) -> np.ndarray:
        """Sorted x of the diaphragms, m."""
        if self.diaphragms is not None:
            return np.unique(np.asarray(self.diaphragms, float))
        s = self.support_x
        thirds = (s[:-1, None] + (s[1:] - s[:-1])[:, None] * np.array([1 / 3, 2 / 3])).ravel()
        return np.unique(np.concatenate([s, thirds]))

    def is_support_x(self, x) -> np.ndarray:
        """Whether each x is a support position (within 1e-6 m)."""
        x = np.atleast_1d(np.asarray(x, float))
        return np.min(np.abs(x[:, None] - self.support_x[None, :]), axis=1) <= 1e-6


def draped_tendons(
    girder: BoxGirder,
    area: float = 2.66e-3,
    y: float | None = None,
    z_support: float | None = None,
    z_deviator: float | None = None,
) -> tuple[Tendon, Tendon]:
    """Two mirror-image external tendons through every diaphragm.

    Anchored at ``z_support`` at support diaphragms and deviated to
    ``z_deviator`` at the others. Defaults: area 2.66e-3 m^2 (19 strands of
    15.2 mm, 140 mm^2 each), y = +-(bottom_width/2 - 0.5), z_support at the cell's
    mid-height, z_deviator 0.25 m above the bottom slab's mid-plane.
    """
    xs = girder.diaphragm_x
    if len(xs) < 2:
        raise InputError(f"draped_tendons needs two or more diaphragms; the girder has {len(xs)}")
    d = girder.slab_spacing
    y = girder.web_bottom_y - 0.5 if y is None else float(y)
    z_support = -0.5 * d if z_support is None else float(z_support)
    z_deviator = -d + 0.25 if z_deviator is None else float(z_deviator)
    z = np.where(girder.is_support_x(xs), z_support, z_deviator)
    return tuple(
        Tendon(points=tuple((float(x), s * y, float(zz)) for x, zz in zip(xs, z)), area=area) for s in (-1.0, 1.0)
    )


# ---- meshing ---------------------------------------------------------------------


def _grid_quads(g: np.ndarray) -> np.ndarray:
    """Quads of a structured (na, nb) node-id grid; normal = e_a x e_b."""
    return np.stack([g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]], axis=-1).reshape(-1, 4)


def _columns(g: BoxGirder, h: float) -> tuple[np.ndarray, np.ndarray]:
    """x of the transverse node columns and the web offset there, m."""
    x0, x1 = g.x_start, g.x_end
    required = np.unique(np.concatenate([[x0, x1], g.support_x, g.midspan_x, g.diaphragm_x]))
    c = g.corrugation
    if c is None:
        kx, ko = np.array([x0, x1]), np.zeros(2)
        breaks = required
    else:
        kx, ko = c.knots(x0, x1, g.corrugation_phase)
        inside = (kx > x0) & (kx < x1)
        j = np.clip(np.searchsorted(required, kx), 1, len(required) - 1)
        near = np.where(kx - required[j - 1] < required[j] - kx, required[j - 1], required[j])
        snap = inside & (np.abs(kx - near) < FOLD_SNAP * min(c.flat, c.inclined))
        kx = np.where(snap, near, kx)
        breaks = np.unique(np.concatenate([required, kx[inside]]))
    breaks = breaks[np.concatenate([[True], np.diff(breaks) > 1e-9])]
    ob = np.interp(breaks, kx, ko)
    dx = np.diff(breaks)
    n = np.maximum(1, np.ceil(np.hypot(dx, np.diff(ob)) / h - 1e-9)).astype(np.int64)
    seg = np.repeat(np.arange(len(n)), n)
    k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    x = np.append(breaks[:-1][seg] + dx[seg] * k / n[seg], x1)
    return x, np.interp(x, kx, ko)


def mesh_box_girder(girder: BoxGirder, h: float, *, max_nodes: int = 5_000_000) -> Mesh:
    """Structured, conforming quad mesh of a box girder for target element size h.

    Every element edge is at most h long (m); every fold of the corrugation, every
    support, diaphragm and span mid-point is a transverse node column. The slab
    node lines follow the web's zigzag edge, so each web edge node is a slab node.

    Args:
        girder: the geometry.
        h: target (maximum) element edge length, m.
        max_nodes: refuse meshes with more nodes than this.

    Returns:
        A :class:`Mesh` with parts top, bottom, web, diaphragm (and tendon),
        sections top_slab, bottom_slab, web, diaphragm, support_diaphragm (tendon,
        tendon_1, ...), node sets support_0, support_1, ... and the deck grid.
    """
    if not isinstance(girder, BoxGirder):
        raise InputError(f"girder = {girder!r}: must be a BoxGirder")
    if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
        raise InputError(f"h = {h!r}: the element size must be a positive length in m")
    g = girder
    x, o = _columns(g, h)
    nx = len(x)
    d, yb, yt, hd = g.slab_spacing, g.web_bottom_y, g.web_top_y, g.half_depth
    w2 = 0.5 * g.top_width
    n_c = max(1, math.ceil((w2 - yt + hd) / h - 1e-9))
    n_in = 2 * max(1, math.ceil((max(yb, yt) + hd) / h - 1e-9))  # even: a node line on y = 0
    n_z = max(1, math.ceil(d * math.hypot(1.0, g.web_slope) / h - 1e-9))
    n_t, n_b, n_w = 2 * n_c + n_in + 1, n_in + 1, n_z - 1
    base = n_t + n_b + 2 * n_w

    dia_x = g.diaphragm_x
    dia_col = np.searchsorted(x, dia_x - 1e-9)
    extra = np.zeros(nx, np.int64)
    extra[dia_col] = (n_in - 1) * n_w
    total = int(nx * base + extra.sum())
    if total > max_nodes:
        raise InputError(f"h = {h!r} m gives {total} nodes, more than max_nodes = {max_nodes}; use a larger h")
    off = np.concatenate([[0], np.cumsum(base + extra)[:-1]])[:, None]
    top = off + np.arange(n_t)
    bot = off + n_t + np.arange(n_b)
    web_l = off + n_t + n_b + np.arange(n_w)
    web_r = off + n_t + n_b + n_w + np.arange(n_w)

    xyz = np.empty((total, 3))
    xyz[:, 0] = np.repeat(x, base + extra)
    yw_top = yt + o
    left = -w2 + (np.arange(n_c + 1) / n_c)[None, :] * (w2 - yw_top)[:, None]
    eta = np.linspace(-1.0, 1.0, n_in + 1)
    xyz[top, 1] = np.concatenate([left[:, :-1], eta[None, :] * yw_top[:, None], -left[:, ::-1][:, 1:]], axis=1)
    xyz[top, 2] = 0.0
    xyz[bot, 1] = eta[None, :] * (yb + o)[:, None]
    xyz[bot, 2] = -d
    lev = np.arange(1, n_z) / n_z
    y_lev = yb + lev * (yt - yb)
    xyz[web_r, 1] = y_lev[None, :] + o[:, None]
    xyz[web_l, 1] = -xyz[web_r, 1]
    xyz[web_r, 2] = xyz[web_l, 2] = -d + lev * d

    wl = np.concatenate([bot[:, :1], web_l, top[:, n_c : n_c + 1]], axis=1)
    wr = np.concatenate([bot[:, -1:], web_r, top[:, n_c + n_in : n_c + n_in + 1]], axis=1)
    blocks = [
        (_grid_quads(top), "top", "top_slab"),
        (_grid_quads(bot), "bottom", "bottom_slab"),
        (_grid_quads(wl), "web", "web"),
        (_grid_quads(wr)[:, ::-1], "web", "web"),
    ]
    dia_grids = []
    for i, xd in zip(dia_col, dia_x):
        grid = np.empty((n_in + 1, n_z + 1), np.int64)
        grid[:, 0], grid[:, -1] = bot[i], top[i, n_c : n_c + n_in + 1]
        grid[0, :], grid[-1, :] = wl[i], wr[i]
        inner = off[i, 0] + base + np.arange((n_in - 1) * n_w).reshape(n_in - 1, n_w)
        grid[1:-1, 1:-1] = inner
        xyz[inner, 1] = eta[1:-1, None] * (y_lev + o[i])[None, :]
        xyz[inner, 2] = (-d + lev * d)[None, :]
        dia_grids.append(grid)
        support = bool(g.is_support_x(xd)[0])
        blocks.append((_grid_quads(grid), "diaphragm", "support_diaphragm" if support else "diaphragm"))

    quads = np.concatenate([b[0] for b in blocks])
    quad_parts = np.repeat([b[1] for b in blocks], [len(b[0]) for b in blocks])
    quad_sections = np.repeat([b[2] for b in blocks], [len(b[0]) for b in blocks])
    sections = {
        "top_slab": g.slab_material.shell(g.top_thickness),
        "bottom_slab": g.bottom_material.shell(g.bottom_thickness),
        "web": g.web_material.shell(g.web_thickness),
        "diaphragm": g.diaphragm_material.shell(g.diaphragm_thickness),
        "support_diaphragm": g.diaphragm_material.shell(g.support_diaphragm_thickness),
    }
    used_sections = set(quad_sections.tolist())
    sections = {k: v for k, v in sections.items() if k in used_sections}

    lines, line_sections = _tendon_lines(g, xyz, dia_x, dia_grids, sections)
    node_sets = {}
    for k, i in enumerate(np.searchsorted(x, g.support_x - 1e-9)):
        row = bot[i]
        if g.bearings_y is None:
            node_sets[f"support_{k}"] = row
            continue
        pick = row[np.argmin(np.abs(xyz[row, 1][None, :] - np.asarray(g.bearings_y)[:, None]), axis=1)]
        if len(np.unique(pick)) < len(pick):
            raise InputError(
                f"bearings_y = {g.bearings_y!r}: two bearings snap to the same node at h = {h!r} m; "
                f"use a smaller h or bearings further apart"
            )
        node_sets[f"support_{k}"] = pick
    return Mesh.from_tags(
        xyz,
        quads,
        quad_parts,
        quad_sections,
        sections=sections,
        lines=lines,
        line_parts=["tendon"] * len(lines),
        line_sections=line_sections,
        node_sets=node_sets,
        deck_grid=top,
        junctions=JUNCTIONS,
    )


def _tendon_lines(g: BoxGirder, xyz: np.ndarray, dia_x: np.ndarray, dia_grids: list, sections: dict):
    """Truss lines of the tendons, vertices snapped to diaphragm nodes."""
    lines, names, specs = [], [], {}
    for tendon in g.tendons:
        spec = TrussSpec(E=tendon.material.E, A=tendon.area, rho=tendon.material.rho)
        if spec not in specs:
            specs[spec] = "tendon" if not specs else f"tendon_{len(specs)}"
            sections[specs[spec]] = spec
        ids = []
        for x, y, z in tendon.points:
            grid = dia_grids[int(np.argmin(np.abs(dia_x - x)))].ravel()
            ids.append(grid[np.argmin(np.hypot(xyz[grid, 1] - y, xyz[grid, 2] - z))])
        lines.extend(zip(ids[:-1], ids[1:]))
        names.extend([specs[spec]] * (len(ids) - 1))
    return np.array(lines, np.int64).reshape(-1, 2), names
