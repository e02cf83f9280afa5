"""Taichi kernels of the 2-node line elements (6 DOF per node), f64.

* beam: 3D Euler-Bernoulli (axial EA, torsion GJ, bending EIz in the local x-y
  plane, EIy in the local x-z plane); local z is the element's ``up`` vector made
  normal to the axis, local y = z x x.
* truss: axial bar EA/L; no rotational stiffness or mass.

``props`` rows: ``layouts.LINE_PROPS`` (kind, E, G, A, Iy, Iz, J, rho), kind
``layouts.BEAM`` or ``layouts.TRUSS``.
Lumped beam rotary inertia, the same about all three axes (so the lumped mass
stays diagonal in any frame): rho A (L / 2) L^2 / 12, the inertia of the half
element as a rod. It keeps explicit steps from being limited by the rotations and
barely changes bending modes longer than a few elements (Euler-Bernoulli has no
rotary inertia); torsional modes are not represented accurately by it.
"""

import taichi as ti

from tivbi import backend
from tivbi.fem.layouts import BEAM
from tivbi.fem.layouts import LINE_PROPS as P
from tivbi.fem.shell_kernels import to_global

ND = 12


@ti.func
def line_frame(xe: ti.template(), up: ti.template(), e):
    p0 = ti.Vector([xe[e, 0, 0], xe[e, 0, 1], xe[e, 0, 2]])
    p1 = ti.Vector([xe[e, 1, 0], xe[e, 1, 1], xe[e, 1, 2]])
    d = p1 - p0
    length = d.norm()
    e1 = d / length
    u = ti.Vector([up[e, 0], up[e, 1], up[e, 2]])
    e3 = (u - u.dot(e1) * e1).normalized()
    e2 = e3.cross(e1)
    return ti.Matrix.rows([e1, e2, e3]), length


@ti.func
def bending_block(ke: ti.template(), e, dofs, c, length, sign):
    """Adds the 4x4 Hermite bending stiffness c/L^3 [...] on DOFs (v1, r1, v2, r2);
    sign = +1 for (v, theta_z), -1 for (w, theta_y)."""
    sl = sign * length
    l2 = length * length
    kb = ti.Matrix(
        [
            [12.0, 6.0 * sl, -12.0, 6.0 * sl],
            [6.0 * sl, 4.0 * l2, -6.0 * sl, 2.0 * l2],
            [-12.0, -6.0 * sl, 12.0, -6.0 * sl],
            [6.0 * sl, 2.0 * l2, -6.0 * sl, 4.0 * l2],
        ]
    )
    for i, j in ti.static(ti.ndrange(4, 4)):
        ke[e, dofs[i], dofs[j]] += c / (l2 * length) * kb[i, j]


@ti.func
def bending_mass(me: ti.template(), e, dofs, c, length, sign):
    """Adds the consistent 4x4 bending mass c L / 420 [...] on (v1, r1, v2, r2)."""
    sl = sign * length
    l2 = length * length
    mb = ti.Matrix(
        [
            [156.0, 22.0 * sl, 54.0, -13.0 * sl],
            [22.0 * sl, 4.0 * l2, 13.0 * sl, -3.0 * l2],
            [54.0, 13.0 * sl, 156.0, -22.0 * sl],
            [-13.0 * sl, -3.0 * l2, -22.0 * sl, 4.0 * l2],
        ]
    )
    for i, j in ti.static(ti.ndrange(4, 4)):
        me[e, dofs[i], dofs[j]] += c * length / 420.0 * mb[i, j]


@ti.func
def pair(m: ti.template(), e, i, j, v):
    """Adds the 2-node bar pattern v [[1, -1], [-1, 1]] on DOFs i (node 0), j (node 1)."""
    m[e, i, i] += v
    m[e, j, j] += v
    m[e, i, j] -= v
    m[e, j, i] -= v


@backend.kernel
def line_stiffness(
    xe: ti.types.ndarray(dtype=ti.f64, ndim=3),
    up: ti.types.ndarray(dtype=ti.f64, ndim=2),
    props: ti.types.ndarray(dtype=ti.f64, ndim=2),
    ke: ti.types.ndarray(dtype=ti.f64, ndim=3),
):
    """Global-frame stiffness ke (ne, 12, 12) of beams and trusses."""
    for e in range(xe.shape[0]):
        rot, length = line_frame(xe, up, e)
        for i, j in ti.ndrange(ND, ND):
            ke[e, i, j] = 0.0
        young, area = props[e, P.E], props[e, P.A]
        pair(ke, e, 0, 6, young * area / length)
        if props[e, P.kind] == BEAM:
            pair(ke, e, 3, 9, props[e, P.G] * props[e, P.J] / length)
            bending_block(ke, e, ti.Vector([1, 5, 7, 11]), young * props[e, P.Iz], length, 1.0)
            bending_block(ke, e, ti.Vector([2, 4, 8, 10]), young * props[e, P.Iy], length, -1.0)
        to_global(ke, e, rot, ti.Vector.zero(ti.f64, 2), 2)


@backend.kernel
def line_mass(
    xe: ti.types.ndarray(dtype=ti.f64, ndim=3),
    up: ti.types.ndarray(dtype=ti.f64, ndim=2),
    props: ti.types.ndarray(dtype=ti.f64, ndim=2),
    lumped: ti.i32,
    me: ti.types.ndarray(dtype=ti.f64, ndim=3),
):
    """Mass me (ne, 12, 12) of beams and trusses, consistent or lumped."""
    for e in range(xe.shape[0]):
        rot, length = line_frame(xe, up, e)
        for i, j in ti.ndrange(ND, ND):
            me[e, i, j] = 0.0
        rho, area = props[e, P.rho], props[e, P.A]
        mass = rho * area * length
        is_beam = props[e, P.kind] == BEAM
        if lumped:
            for k in ti.static(range(3)):
                me[e, k, k] = 0.5 * mass
                me[e, 6 + k, 6 + k] = 0.5 * mass
            if is_beam:
                inertia = 0.5 * rho * area * length * length * length / 12.0
                for k in ti.static(range(3, 6)):
                    me[e, k, k] = inertia
                    me[e, 6 + k, 6 + k] = inertia
        else:
            if is_beam:
                # axial and torsion: linear interpolation; bending: Hermite
                polar = rho * (props[e, P.Iy] + props[e, P.Iz]) * length
                for k in ti.static((0, 3)):
                    c = mass if k == 0 else polar
                    me[e, k, k] += c / 3.0
                    me[e, 6 + k, 6 + k] += c / 3.0
                    me[e, k, 6 + k] += c / 6.0
                    me[e, 6 + k, k] += c / 6.0
                bending_mass(me, e, ti.Vector([1, 5, 7, 11]), rho * area, length, 1.0)
                bending_mass(me, e, ti.Vector([2, 4, 8, 10]), rho * area, length, -1.0)
            else:
                for k in ti.static(range(3)):
                    me[e, k, k] += mass / 3.0
                    me[e, 6 + k, 6 + k] += mass / 3.0
                    me[e, k, 6 + k] += mass / 6.0
                    me[e, 6 + k, k] += mass / 6.0
        if is_beam and not lumped:
            to_global(me, e, rot, ti.Vector.zero(ti.f64, 2), 2)
