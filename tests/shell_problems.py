"""Verification problems for the shell and beam elements (pure NumPy builders).

Each builder returns a :class:`Problem`: mesh, section, supports, loads, the
quantity to measure and its literature reference (``docs/references.md``).
Nothing here imports tivbi at module level; :func:`make_model`
turns a problem into a ``tivbi.fem.Model``.

Conventions
-----------
* 6 DOF per node: ``ux uy uz rx ry rz`` (translations, then the components of the
  rotation vector in global axes, right-hand rule).
* Structured meshes number nodes ``j * (nx + 1) + i`` (``i`` along the first
  parameter, ``j`` along the second); quads are in cyclic (counter-clockwise in
  parameter space) order.
* On a symmetry plane with normal ``n`` the translation along ``n`` and the
  rotations about the two axes lying in the plane are fixed (e.g. plane ``x = 0``:
  ``ux, ry, rz``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")

#: symmetry-plane restraints, keyed by the plane's normal axis
SYMMETRY = {
    "x": ("ux", "ry", "rz"),
    "y": ("uy", "rx", "rz"),
    "z": ("uz", "rx", "ry"),
}

# 2x2 Gauss rule and the corner coordinates of the bilinear reference square
_G = 1.0 / np.sqrt(3.0)
_GAUSS = np.array([[-_G, -_G], [_G, -_G], [_G, _G], [-_G, _G]])
_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


@dataclass
class Problem:
    """A verification problem: mesh + supports + loads + what to measure."""

    name: str
    nodes: np.ndarray  # (n, 3)
    section: dict  # ShellSection / BeamSection kwargs
    quads: np.ndarray | None = None  # (e, 4) shell connectivity
    lines: np.ndarray | None = None  # (e, 2) beam connectivity
    up: tuple = (0.0, 0.0, 1.0)  # beam orientation vector
    fixed: list = field(default_factory=list)  # [(node_ids, dof names)]
    loads: np.ndarray | None = None  # (n, 6)
    probe_nodes: np.ndarray | None = None  # nodes whose displacement is measured
    probe_dir: np.ndarray | None = None  # (3,) unit vector: measured direction
    reference: object = None  # float (static) or array (frequencies)
    meta: dict = field(default_factory=dict)

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    def measure(self, u: np.ndarray) -> float:
        """Mean over the probe nodes of the translation along ``probe_dir``."""
        u = np.asarray(u).reshape(self.n_nodes, 6)
        return float(np.mean(u[self.probe_nodes, :3] @ self.probe_dir))

    def fixed_mask(self) -> np.ndarray:
        """(n, 6) boolean mask of the fixed DOFs."""
        mask = np.zeros((self.n_nodes, 6), dtype=bool)
        for ids, dofs in self.fixed:
            cols = [DOF_NAMES.index(d) for d in dofs]
            mask[np.ix_(np.asarray(ids, dtype=np.int64), cols)] = True
        return mask


# --------------------------------------------------------------------------- meshes


def grid(nx: int, ny: int):
    """Structured grid on the unit square.

    Returns ``(s, t, quads, i, j)``: parameter coordinates of the
    ``(nx+1)(ny+1)`` nodes, the (nx*ny, 4) quads in counter-clockwise order, and
    each node's integer grid indices.
    """
    j, i = np.divmod(np.arange((nx + 1) * (ny + 1)), nx + 1)
    s = i / nx
    t = j / ny
    ei, ej = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    ei, ej = ei.ravel(), ej.ravel()
    n0 = ej * (nx + 1) + ei
    quads = np.stack([n0, n0 + 1, n0 + nx + 2, n0 + nx + 1], axis=1)
    return s, t, quads.astype(np.int64), i, j


def node_id(nx: int, i: int, j: int) -> int:
    return int(j * (nx + 1) + i)


def quad_shape(xi: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """Bilinear shape functions N_a(xi, eta), shape (..., 4)."""
    xi = np.asarray(xi)[..., None]
    eta = np.asarray(eta)[..., None]
    return 0.25 * (1.0 + _CORNERS[:, 0] * xi) * (1.0 + _CORNERS[:, 1] * eta)


def _quad_jacobian_vectors(nodes: np.ndarray, quads: np.ndarray):
    """dX/dxi and dX/deta at the 2x2 Gauss points: two arrays (e, 4, 3)."""
    X = nodes[quads]  # (e, 4, 3)
    xi = _GAUSS[:, 0][:, None]  # (g, 1)
    eta = _GAUSS[:, 1][:, None]
    dN_dxi = 0.25 * _CORNERS[:, 0] * (1.0 + _CORNERS[:, 1] * eta)  # (g, 4)
    dN_deta = 0.25 * _CORNERS[:, 1] * (1.0 + _CORNERS[:, 0] * xi)
    Xxi = np.einsum("ga,ead->egd", dN_dxi, X)
    Xeta = np.einsum("ga,ead->egd", dN_deta, X)
    return Xxi, Xeta


def quad_areas(nodes: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Area of each bilinear quad (2x2 Gauss; exact for flat quads)."""
    Xxi, Xeta = _quad_jacobian_vectors(nodes, quads)
    dA = np.linalg.norm(np.cross(Xxi, Xeta), axis=-1)  # (e, g), weights are 1
    return dA.sum(axis=1)


def quad_jacobian_dets(nodes: np.ndarray, quads: np.ndarray, normal) -> np.ndarray:
    """Signed Jacobians (X_xi x X_eta) . normal at the Gauss points, (e, 4).

    ``normal`` is (3,) or (e, 3). Used to check that meshes are not inverted.
    """
    Xxi, Xeta = _quad_jacobian_vectors(nodes, quads)
    normal = np.broadcast_to(np.asarray(normal, float), (len(quads), 3))
    return np.einsum("egd,ed->eg", np.cross(Xxi, Xeta), normal)


def consistent_pressure_loads(nodes: np.ndarray, quads: np.ndarray, traction) -> np.ndarray:
    """Consistent nodal forces of a uniform traction (force per area, (3,)).

    f_a = sum_g N_a(g) |X_xi x X_eta|(g) * traction over each quad, 2x2 Gauss
    (exact for flat quads: A_e / 4 per node on parallelograms).  Returns (n, 6)
    with zero moments.
    """
    traction = np.asarray(traction, dtype=float)
    Xxi, Xeta = _quad_jacobian_vectors(nodes, quads)
    dA = np.linalg.norm(np.cross(Xxi, Xeta), axis=-1)  # (e, g)
    N = quad_shape(_GAUSS[:, 0], _GAUSS[:, 1])  # (g, 4)
    w = np.einsum("eg,ga->ea", dA, N)  # (e, 4)
    loads = np.zeros((len(nodes), 6))
    np.add.at(loads[:, :3], quads.ravel(), w.ravel()[:, None] * traction[None, :])
    return loads


def distort_interior(s, t, i, j, nx, ny, fraction=0.3, seed=0):
    """Move interior grid nodes randomly by up to ``fraction`` of the element
    size in each parameter direction (uniform, seeded). Boundary nodes stay."""
    rng = np.random.default_rng(seed)
    interior = (i > 0) & (i < nx) & (j > 0) & (j < ny)
    ds = rng.uniform(-fraction, fraction, size=s.shape) / nx
    dt = rng.uniform(-fraction, fraction, size=t.shape) / ny
    return s + np.where(interior, ds, 0.0), t + np.where(interior, dt, 0.0)


# ------------------------------------------------------------------ obstacle course


def scordelis_lo(n: int = 16, distort: float = 0.0, seed: int = 2024, diaphragm_rx: bool = False) -> Problem:
    """Scordelis–Lo roof, quarter model, ``n x n`` elements.

    Cylinder axis along x, R = 25, x in [0, 25] (x = 0: mid-length symmetry
    plane, x = 25: rigid end diaphragm), arc angle theta in [0, 40 deg] measured
    from the crown (y = R sin theta, z = R cos theta).  Self-weight 90 per unit
    area along -z as consistent nodal loads.

    Supports: x = 0 symmetry (ux, ry, rz); crown y = 0 symmetry (uy, rx, rz);
    diaphragm x = 25: uy = uz = 0 (the diaphragm is rigid in its own plane);
    straight edge theta = 40 deg free.  Measured: downward displacement (-uz) at
    the mid-length free-edge node; reference 0.3024.

    ``distort``: move interior nodes by up to this fraction of the element size in
    (x, theta) parameter space, so they stay on the cylinder.
    """
    R, half_len, phi = 25.0, 25.0, np.deg2rad(40.0)
    s, t, quads, i, j = grid(n, n)
    if distort:
        s, t = distort_interior(s, t, i, j, n, n, distort, seed)
    x = half_len * s
    th = phi * t
    nodes = np.column_stack([x, R * np.sin(th), R * np.cos(th)])
    loads = consistent_pressure_loads(nodes, quads, (0.0, 0.0, -90.0))
    diaphragm = ("uy", "uz", "rx") if diaphragm_rx else ("uy", "uz")
    fixed = [
        (np.flatnonzero(i == 0), SYMMETRY["x"]),
        (np.flatnonzero(j == 0), SYMMETRY["y"]),
        (np.flatnonzero(i == n), diaphragm),
    ]
    probe = np.array([node_id(n, 0, n)])
    return Problem(
        name=f"scordelis_lo_{n}x{n}" + ("_distorted" if distort else ""),
        nodes=nodes,
        quads=quads,
        section=dict(E=4.32e8, nu=0.0, t=0.25, rho=1.0),
        fixed=fixed,
        loads=loads,
        probe_nodes=probe,
        probe_dir=np.array([0.0, 0.0, -1.0]),
        reference=0.3024,
        meta=dict(area=half_len * R * phi),
    )


def pinched_cylinder(n: int = 32, diaphragm_rx: bool = False) -> Problem:
    """Pinched cylinder with rigid end diaphragms, one-eighth model, ``n x n``.

    Axis along x, R = 300, x in [0, 300] (x = 0: mid-length symmetry plane,
    x = 300: diaphragm), theta in [0, 90 deg] from +z towards +y
    (y = R sin theta, z = R cos theta).  The two opposite loads P = 1 act along
    -z at (0, 0, R) and +z at (0, 0, -R); the model carries P/4 at (0, 0, R).

    Supports: x = 0 (ux, ry, rz); y = 0 (uy, rx, rz); z = 0 (uz, rx, ry);
    diaphragm x = 300: uy = uz = 0.  Measured: radial (-uz) displacement under
    the load; reference 1.8249e-5.
    """
    R, half_len, t_sh = 300.0, 300.0, 3.0
    s, t, quads, i, j = grid(n, n)
    x = half_len * s
    th = 0.5 * np.pi * t
    nodes = np.column_stack([x, R * np.sin(th), R * np.cos(th)])
    nodes[j == n, 2] = 0.0  # exactly on the z = 0 plane
    load_node = node_id(n, 0, 0)
    loads = np.zeros((len(nodes), 6))
    loads[load_node, 2] = -0.25
    diaphragm = ("uy", "uz", "rx") if diaphragm_rx else ("uy", "uz")
    fixed = [
        (np.flatnonzero(i == 0), SYMMETRY["x"]),
        (np.flatnonzero(j == 0), SYMMETRY["y"]),
        (np.flatnonzero(j == n), SYMMETRY["z"]),
        (np.flatnonzero(i == n), diaphragm),
    ]
    return Problem(
        name=f"pinched_cylinder_{n}x{n}",
        nodes=nodes,
        quads=quads,
        section=dict(E=3.0e6, nu=0.3, t=t_sh, rho=1.0),
        fixed=fixed,
        loads=loads,
        probe_nodes=np.array([load_node]),
        probe_dir=np.array([0.0, 0.0, -1.0]),
        reference=1.8249e-5,
    )


def pinched_hemisphere(n: int = 16) -> Problem:
    """Pinched hemisphere with an 18 deg hole, quarter model, ``n x n``.

    R = 10, azimuth phi in [0, 90 deg] (first parameter), latitude in
    [0, 72 deg] from the equator (second parameter):
    x = R cos(lat) cos(phi), y = R cos(lat) sin(phi), z = R sin(lat).
    Loads on the equator: +1 along +x at (R, 0, 0) (outward), -1 along y at
    (0, R, 0) (inward) - the alternating +-2 of the full model, halved by the
    symmetry planes.

    Supports: plane y = 0 (uy, rx, rz); plane x = 0 (ux, ry, rz); uz at one
    equator node (phi = 45 deg) removes the rigid translation along z (its
    reaction is zero by equilibrium).  Equator and hole edges are free.
    Measured: ux at (R, 0, 0); reference 0.094.
    """
    R = 10.0
    s, t, quads, i, j = grid(n, n)
    ph = 0.5 * np.pi * s
    lat = np.deg2rad(72.0) * t
    nodes = np.column_stack([R * np.cos(lat) * np.cos(ph), R * np.cos(lat) * np.sin(ph), R * np.sin(lat)])
    nodes[i == n, 0] = 0.0  # exactly on the x = 0 plane
    a = node_id(n, 0, 0)  # (R, 0, 0)
    b = node_id(n, n, 0)  # (0, R, 0)
    loads = np.zeros((len(nodes), 6))
    loads[a, 0] = 1.0
    loads[b, 1] = -1.0
    fixed = [
        (np.flatnonzero(i == 0), SYMMETRY["y"]),
        (np.flatnonzero(i == n), SYMMETRY["x"]),
        (np.array([node_id(n, n // 2, 0)]), ("uz",)),
    ]
    return Problem(
        name=f"pinched_hemisphere_{n}x{n}",
        nodes=nodes,
        quads=quads,
        section=dict(E=6.825e7, nu=0.3, t=0.04, rho=1.0),
        fixed=fixed,
        loads=loads,
        probe_nodes=np.array([a]),
        probe_dir=np.array([1.0, 0.0, 0.0]),
        reference=0.094,
        meta=dict(second_load_node=b),
    )


def twisted_beam(nx: int = 12, ny: int = 2, load: str = "in-plane") -> Problem:
    """Twisted beam (MacNeal & Harder): length 12, width 1.1, 90 deg twist.

    Axis along x; a point at width coordinate w in [-0.55, 0.55] and x lies at
    (x, w cos b, w sin b), b = (pi/2) x / 12: the width runs along y at the
    clamped root and along z at the tip.  ``nx`` elements along, ``ny`` across.

    Unit tip load, distributed over the tip nodes as a uniform edge load
    (consistent: end nodes get half a share): ``"in-plane"`` is along z (the
    tip's width direction), reference 5.424e-3; ``"out-of-plane"`` along y
    (the tip's normal), reference 1.754e-3.  Measured: mean tip-node
    displacement along the load.
    """
    length, width = 12.0, 1.1
    s, t, quads, i, j = grid(nx, ny)
    x = length * s
    w = width * (t - 0.5)
    b = 0.5 * np.pi * s
    nodes = np.column_stack([x, w * np.cos(b), w * np.sin(b)])
    tip = np.flatnonzero(i == nx)
    tip = tip[np.argsort(j[tip])]
    share = np.full(len(tip), 1.0 / ny)
    share[[0, -1]] *= 0.5
    if load == "in-plane":
        direction, ref = np.array([0.0, 0.0, 1.0]), 5.424e-3
    elif load == "out-of-plane":
        direction, ref = np.array([0.0, 1.0, 0.0]), 1.754e-3
    else:
        raise ValueError(load)
    nodes[tip, 1] = 0.0  # tip section lies exactly in the x-z plane
    loads = np.zeros((len(nodes), 6))
    loads[tip, :3] = share[:, None] * direction[None, :]
    fixed = [(np.flatnonzero(i == 0), DOF_NAMES)]
    return Problem(
        name=f"twisted_beam_{nx}x{ny}_{load}",
        nodes=nodes,
        quads=quads,
        section=dict(E=29.0e6, nu=0.22, t=0.32, rho=1.0),
        fixed=fixed,
        loads=loads,
        probe_nodes=tip,
        probe_dir=direction,
        reference=ref,
    )


# ------------------------------------------------------------------------- plates

PLATE = dict(a=10.0, E=200.0e9, nu=0.3, rho=8000.0)

#: NAFEMS-style reference frequencies (Hz), docs/references.md
PLATE_SS_THIN_HZ = np.array([2.377, 5.942, 5.942, 9.507, 11.884, 11.884])
PLATE_SS_THICK_HZ = np.array([45.897, 109.44, 109.44, 167.89])
PLATE_CANTILEVER_HZ = np.array([0.421, 1.029, 2.582, 3.306, 3.753])


def leissa_ss_plate_hz(
    m: int, n: int, t: float, a: float = 10.0, E: float = 200e9, nu: float = 0.3, rho: float = 8000.0
) -> float:
    """Kirchhoff simply supported square plate: (pi/2)((m^2+n^2)/a^2) sqrt(D/(rho t))."""
    D = E * t**3 / (12.0 * (1.0 - nu**2))
    return 0.5 * np.pi * (m * m + n * n) / a**2 * np.sqrt(D / (rho * t))


def mindlin_ss_plate_hz(
    m: int,
    n: int,
    t: float,
    a: float = 10.0,
    E: float = 200e9,
    nu: float = 0.3,
    rho: float = 8000.0,
    kappa: float = np.pi**2 / 12.0,
) -> float:
    """Mindlin (shear + rotary inertia) frequency of the hard simply supported
    square plate, lowest (flexural) root of the 2x2 frequency determinant."""
    G = E / (2.0 * (1.0 + nu))
    D = E * t**3 / (12.0 * (1.0 - nu**2))
    I = rho * t**3 / 12.0
    S = kappa * G * t
    k2 = (m * m + n * n) * (np.pi / a) ** 2
    # det [[S k2 - rho t w2, S k], [S k, D k2 + S - I w2]] = 0
    A = rho * t * I
    B = -(rho * t * (D * k2 + S) + I * S * k2)
    C = S * k2 * (D * k2 + S) - S * S * k2
    w2 = (-B - np.sqrt(B * B - 4.0 * A * C)) / (2.0 * A)
    return float(np.sqrt(w2) / (2.0 * np.pi))


def square_plate(n: int, t: float, support: str) -> Problem:
    """10 m square steel plate in the x-y plane, ``n x n`` elements.

    ``support="ss"``: hard simple support (NAFEMS FV52 style): uz = 0 on all
    edges, plus the rotation about the edge-normal axis (rx on x = 0 / x = a,
    ry on y = 0 / y = a; it is dw/ds = 0 along the edge); the in-plane DOFs
    ux, uy, rz are fixed everywhere (pure bending problem, no in-plane
    rigid-body modes).

    ``support="cantilever"``: edge x = 0 clamped (all 6 DOFs), everything else
    free (a full shell problem: in-plane modes exist but lie far above the
    first five bending modes).
    """
    a = PLATE["a"]
    s, tt, quads, i, j = grid(n, n)
    nodes = np.column_stack([a * s, a * tt, np.zeros_like(s)])
    section = dict(E=PLATE["E"], nu=PLATE["nu"], t=t, rho=PLATE["rho"])
    if support == "ss":
        xedge = np.flatnonzero((i == 0) | (i == n))
        yedge = np.flatnonzero((j == 0) | (j == n))
        fixed = [
            (np.arange(len(nodes)), ("ux", "uy", "rz")),
            (xedge, ("uz", "rx")),
            (yedge, ("uz", "ry")),
        ]
        ref = PLATE_SS_THIN_HZ[:4] if t < 0.5 else PLATE_SS_THICK_HZ
    elif support == "cantilever":
        fixed = [(np.flatnonzero(i == 0), DOF_NAMES)]
        ref = PLATE_CANTILEVER_HZ
    else:
        raise ValueError(support)
    return Problem(
        name=f"plate_{support}_t{t}_{n}x{n}",
        nodes=nodes,
        quads=quads,
        section=section,
        fixed=fixed,
        reference=np.asarray(ref, float),
    )


# -------------------------------------------------------------------------- beams

#: slender steel beam: r = sqrt(I/A) = 1 cm on 20 m, so shear deformation and
#: rotary inertia change the first 3 frequencies by < 1e-4 (Euler–Bernoulli holds)
BEAM = dict(L=20.0, E=210.0e9, G=80.77e9, A=1.0e-2, Iy=1.0e-6, Iz=4.0e-6, J=5.0e-6, rho=7850.0)

#: cantilever eigenvalues beta_n L (cos b cosh b = -1)
CANTILEVER_BETA_L = np.array(
    [1.8751040687119611, 4.6940911329741746, 7.8547574382376126, 10.995540734875467, 14.137168391046471]
)


def eb_beam_hz(
    support: str, EI: float, n_modes: int = 3, L: float = BEAM["L"], rhoA: float = BEAM["rho"] * BEAM["A"]
) -> np.ndarray:
    """Euler–Bernoulli bending frequencies (Hz) of a uniform beam."""
    if support == "ss":
        bl = np.pi * np.arange(1, n_modes + 1)
    elif support == "cantilever":
        bl = CANTILEVER_BETA_L[:n_modes]
    else:
        raise ValueError(support)
    return bl**2 / (2.0 * np.pi * L**2) * np.sqrt(EI / rhoA)


def straight_beam(support: str, n_el: int = 20, plane: str | None = None) -> Problem:
    """Beam along x of ``n_el`` 2-node elements, up = (0, 0, 1).

    ``support="ss"``: node 0 pinned (ux, uy, uz, rx — rx stops the torsional
    rigid rotation), last node on rollers (uy, uz).  ``"cantilever"``: node 0
    clamped.  ``plane="xz"`` keeps only bending in the x-z plane (deflection uz,
    governed by Iy) by fixing uy, rx, rz everywhere; ``"xy"`` keeps deflection uy
    (Iz) by fixing uz, rx, ry; ``None`` leaves the full 3-D beam.
    """
    L = BEAM["L"]
    x = np.linspace(0.0, L, n_el + 1)
    nodes = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    lines = np.column_stack([np.arange(n_el), np.arange(1, n_el + 1)]).astype(np.int64)
    last = n_el
    if support == "ss":
        fixed = [(np.array([0]), ("ux", "uy", "uz", "rx")), (np.array([last]), ("uy", "uz"))]
    elif support == "cantilever":
        fixed = [(np.array([0]), DOF_NAMES)]
    else:
        raise ValueError(support)
    everywhere = np.arange(n_el + 1)
    if plane == "xz":
        fixed.append((everywhere, ("uy", "rx", "rz")))
    elif plane == "xy":
        fixed.append((everywhere, ("uz", "rx", "ry")))
    elif plane is not None:
        raise ValueError(plane)
    section = {k: BEAM[k] for k in ("E", "G", "A", "Iy", "Iz", "J", "rho")}
    if plane == "xz":
        ref = eb_beam_hz(support, BEAM["E"] * BEAM["Iy"])
    elif plane == "xy":
        ref = eb_beam_hz(support, BEAM["E"] * BEAM["Iz"])
    else:  # first 6 of both planes, sorted: deflection uz (Iy) and uy (Iz)
        ref = np.sort(
            np.concatenate(
                [eb_beam_hz(support, BEAM["E"] * BEAM["Iy"], 5), eb_beam_hz(support, BEAM["E"] * BEAM["Iz"], 5)]
            )
        )[:6]
    return Problem(
        name=f"beam_{support}_{plane or '3d'}_{n_el}",
        nodes=nodes,
        lines=lines,
        section=section,
        fixed=fixed,
        reference=ref,
    )


# ------------------------------------------------------------------- patch tests


def macneal_patch(rotate: np.ndarray | None = None):
    """MacNeal–Harder 5-element patch on the 0.24 x 0.12 rectangle.

    Returns ``(nodes, quads, boundary, interior)``; nodes lie in the x-y plane,
    or, with ``rotate`` (3x3 orthogonal), in the rotated plane ``X = Q x``.
    """
    xy = np.array(
        [
            [0.00, 0.00],
            [0.24, 0.00],
            [0.24, 0.12],
            [0.00, 0.12],  # boundary corners
            [0.04, 0.02],
            [0.18, 0.03],
            [0.16, 0.08],
            [0.08, 0.08],  # interior
        ]
    )
    quads = np.array([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]], dtype=np.int64)
    nodes = np.column_stack([xy, np.zeros(len(xy))])
    if rotate is not None:
        nodes = nodes @ np.asarray(rotate).T
    return nodes, quads, np.arange(4), np.arange(4, 8)


def rotation_matrix(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about ``axis`` (Rodrigues)."""
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * Kx + (1 - np.cos(angle)) * Kx @ Kx


def rigid_body_modes(nodes: np.ndarray, center=None) -> np.ndarray:
    """The 6 rigid-body displacement fields, (6, n, 6): 3 translations, then
    rotations about x, y, z through ``center`` (u = theta x (X - c), r = theta)."""
    nodes = np.asarray(nodes, float)
    c = nodes.mean(axis=0) if center is None else np.asarray(center, float)
    r = nodes - c
    modes = np.zeros((6, len(nodes), 6))
    for d in range(3):
        modes[d, :, d] = 1.0
        theta = np.eye(3)[d]
        modes[3 + d, :, :3] = np.cross(theta, r)
        modes[3 + d, :, 3 + d] = 1.0
    return modes


def cylinder_patch(n: int = 4, R: float = 1.0, length: float = 1.0, angle: float = np.deg2rad(60.0)):
    """Curved n x n patch of a cylinder (axis x), nodes and quads."""
    s, t, quads, i, j = grid(n, n)
    th = angle * (t - 0.5)
    nodes = np.column_stack([length * s, R * np.sin(th), R * np.cos(th)])
    return nodes, quads


# ------------------------------------------------------------------ tivbi bridge


def make_model(p: Problem):
    """Build a ``tivbi.fem.Model`` for a problem (imports tivbi lazily)."""
    from tivbi.fem import BeamSection, Model, ShellSection

    m = Model(np.asarray(p.nodes, dtype=float))
    if p.quads is not None:
        m.add_shells(p.quads, ShellSection(**p.section))
    if p.lines is not None:
        m.add_beams(p.lines, BeamSection(**p.section), up=p.up)
    for ids, dofs in p.fixed:
        m.fix(np.asarray(ids, dtype=np.int64), dofs=tuple(dofs))
    return m
