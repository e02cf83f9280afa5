"""Taichi kernels of the 4-node flat shell (6 DOF per node), f64.

Formulation, per element, in the frame of its mean plane:

* frame: normal e3 from the diagonals, e1 along the xi direction, e2 = e3 x e1;
  nodes projected on the mean plane, their offsets z_a along e3 kept for the
  warping correction (rigid links from the real nodes to the flat element,
  u_flat = u + theta x (-z_a e3));
* membrane: bilinear Q4 with Taylor's QM6 incompatible modes (condensed) and a
  Hughes-Brezzi drilling term  gamma t int (theta_z - omega)^2 dA, omega the
  in-plane rotation of the displacement field including the incompatible modes,
  gamma = ``drill`` x G (the model uses 0.1: with gamma = G the coarse pinched
  hemisphere locks, 0.962 of the reference at 16x16 against 0.987; much smaller
  values let the in-plane twisted beam go soft);
* bending: Reissner-Mindlin plate with MITC4 assumed transverse shear
  (Dvorkin & Bathe 1984), shear factor 5/6; 2x2 Gauss everywhere.

Local DOF order of a node: u, v, w, theta_x, theta_y, theta_z; rotations are the
components of the rotation vector.

The ``@ti.func`` below are the element's building blocks, defined once and shared
with the stress recovery (``stress_kernels.shell_resultant_operator``): frame and
warping offsets (``frame``, ``geometry``), section moduli (``moduli``), shape
functions and derivatives (``shape``, ``jacobian``, ``centre_jacobian``,
``derivatives``), the membrane B with the QM6 modes and drilling row
(``membrane_b``), the modes' coupling and condensation (``add_incompatible``,
``incompatible_inverse``, ``incompatible_row``), the MITC4 tying-point shear and
the plate B (``mitc4_tying``, ``plate_b``), D times a B column
(``membrane_stress``, ``plate_stress``) and the flat-element DOF maps
(``q_transpose_times``, ``to_flat``, ``from_flat``). Vector arguments annotated
``ti.template()`` are passed by reference (inlined without copies: shorter
compiles); ``membrane_b`` and ``plate_b`` fill zero matrices of the caller. The
stiffness's Gauss loop stays unrolled (its sums, and so K, do not change bit
for bit with the code's shape); the stress recovery's need not.
"""

import taichi as ti

from tivbi import backend
from tivbi.fem.layouts import SHELL_GEOM, SHELL_MATERIAL

GAUSS = 0.5773502691896257
GAUSS_POINTS = ((-GAUSS, -GAUSS), (GAUSS, -GAUSS), (GAUSS, GAUSS), (-GAUSS, GAUSS))  # (xi, eta), 2x2
SHEAR_FACTOR = 5.0 / 6.0
ND = 24


@ti.func
def shape(xi, eta):
    """Bilinear shape functions and their natural derivatives at (xi, eta)."""
    xa = ti.Vector([-1.0, 1.0, 1.0, -1.0])
    ya = ti.Vector([-1.0, -1.0, 1.0, 1.0])
    n = 0.25 * (1.0 + xa * xi) * (1.0 + ya * eta)
    dxi = 0.25 * xa * (1.0 + ya * eta)
    deta = 0.25 * ya * (1.0 + xa * xi)
    return n, dxi, deta


@ti.func
def frame(xe: ti.template(), e):
    """Rotation (rows e1, e2, e3) and local coordinates x, y, z of the 4 nodes."""
    p0 = ti.Vector([xe[e, 0, 0], xe[e, 0, 1], xe[e, 0, 2]])
    p1 = ti.Vector([xe[e, 1, 0], xe[e, 1, 1], xe[e, 1, 2]])
    p2 = ti.Vector([xe[e, 2, 0], xe[e, 2, 1], xe[e, 2, 2]])
    p3 = ti.Vector([xe[e, 3, 0], xe[e, 3, 1], xe[e, 3, 2]])
    c = 0.25 * (p0 + p1 + p2 + p3)
    e3 = (p2 - p0).cross(p3 - p1).normalized()
    g1 = 0.5 * (p1 + p2 - p0 - p3)
    e1 = (g1 - g1.dot(e3) * e3).normalized()
    e2 = e3.cross(e1)
    rot = ti.Matrix.rows([e1, e2, e3])
    q0, q1, q2, q3 = rot @ (p0 - c), rot @ (p1 - c), rot @ (p2 - c), rot @ (p3 - c)
    xl = ti.Vector([q0[0], q1[0], q2[0], q3[0]])
    yl = ti.Vector([q0[1], q1[1], q2[1], q3[1]])
    zl = ti.Vector([q0[2], q1[2], q2[2], q3[2]])
    return rot, xl, yl, zl


@ti.func
def jacobian(dxi, deta, xl, yl):
    return ti.Matrix([[dxi.dot(xl), dxi.dot(yl)], [deta.dot(xl), deta.dot(yl)]])


@ti.func
def q_transpose_times(seg, rot, z):
    """(Q^T seg) for a node with Q = [[R, z P R], [0, R]], P = [[0,-1,0],[1,0,0],[0,0,0]]:
    maps local (flat-element) DOFs of a node to global DOFs of the real node."""
    su = ti.Vector([seg[0], seg[1], seg[2]])
    sr = ti.Vector([seg[3], seg[4], seg[5]])
    out_u = rot.transpose() @ su
    # (z P R)^T su = z R^T P^T su ; P^T su = (su1, -su0, 0)
    pts = ti.Vector([su[1], -su[0], 0.0])
    out_r = rot.transpose() @ (sr + z * pts)
    return ti.Vector([out_u[0], out_u[1], out_u[2], out_r[0], out_r[1], out_r[2]])


@ti.func
def to_global(ke: ti.template(), e, rot, zl, nn: ti.template()):
    """In place ke[e] <- Q^T ke[e] Q, block by block (Q node-block diagonal)."""
    nd = 6 * nn
    for i in range(nd):  # right multiply: row segments
        for b in range(nn):
            seg = ti.Vector([ke[e, i, 6 * b + c] for c in ti.static(range(6))])
            new = q_transpose_times(seg, rot, zl[b])
            for c in ti.static(range(6)):
                ke[e, i, 6 * b + c] = new[c]
    for j in range(nd):  # left multiply: column segments
        for a in range(nn):
            seg = ti.Vector([ke[e, 6 * a + c, j] for c in ti.static(range(6))])
            new = q_transpose_times(seg, rot, zl[a])
            for c in ti.static(range(6)):
                ke[e, 6 * a + c, j] = new[c]


PACKED = 78  # entries of a packed symmetric 12 x 12 block


def packed_index(i: int, j: int) -> int:
    """Position of entry (i, j), i <= j, of a 12 x 12 symmetric block packed row by row."""
    return i * 12 - i * (i - 1) // 2 + (j - i)


@ti.func
def packed(i, j):
    """packed_index inside kernels (i <= j)."""
    return i * 12 - i * (i - 1) // 2 + (j - i)


@ti.func
def membrane_dof(m):
    """Local DOF of membrane index m < 12 (u, v, theta_z of node m // 3)."""
    k = m % 3
    return 6 * (m // 3) + (0 if k == 0 else (1 if k == 1 else 5))


@ti.func
def bending_dof(m):
    """Local DOF of bending index m < 12 (w, theta_x, theta_y of node m // 3)."""
    return 6 * (m // 3) + 2 + m % 3


@ti.func
def gauss_point(gp):
    """(xi, eta) of the 2x2 Gauss point gp, for a run-time gp (a loop that is not
    unrolled)."""
    xi = ti.Vector([GAUSS_POINTS[g][0] for g in ti.static(range(4))])[gp]
    eta = ti.Vector([GAUSS_POINTS[g][1] for g in ti.static(range(4))])[gp]
    return xi, eta


@ti.func
def moduli(mat: ti.template(), e, drill):
    """nu and the section moduli of shell e (mat rows SHELL_MATERIAL): membrane
    cm = E t / (1 - nu^2), bending cb = cm t^2 / 12, transverse shear cs = k G t,
    drilling gd = drill G t."""
    young, nu, t = mat[e, SHELL_MATERIAL.E], mat[e, SHELL_MATERIAL.nu], mat[e, SHELL_MATERIAL.t]
    shear_mod = young / (2.0 * (1.0 + nu))
    cm = young * t / (1.0 - nu * nu)
    cb = cm * t * t / 12.0
    cs = SHEAR_FACTOR * shear_mod * t
    gd = drill * shear_mod * t
    return nu, cm, cb, cs, gd


@ti.func
def centre_jacobian(xl: ti.template(), yl: ti.template()):
    """det J and J^-1 at the element centre (the QM6 modes' reference)."""
    n0, dxi0, deta0 = shape(0.0, 0.0)
    j0 = jacobian(dxi0, deta0, xl, yl)
    return j0.determinant(), j0.inverse()


@ti.func
def derivatives(xi, eta, xl: ti.template(), yl: ti.template()):
    """At (xi, eta): shape functions n, their x and y derivatives dnx, dny,
    det J and J^-1."""
    n, dxi, deta = shape(xi, eta)
    jm = jacobian(dxi, deta, xl, yl)
    det = jm.determinant()
    ji = jm.inverse()
    dnx = ji[0, 0] * dxi + ji[0, 1] * deta
    dny = ji[1, 0] * dxi + ji[1, 1] * deta
    return n, dnx, dny, det, ji


@ti.func
def membrane_b(
    bm: ti.template(),
    xi,
    eta,
    n: ti.template(),
    dnx: ti.template(),
    dny: ti.template(),
    det,
    det0,
    inv0: ti.template(),
):
    """Membrane B at (xi, eta) into bm (a zero 4 x 16 matrix), from
    derivatives(xi, eta, ...) and centre_jacobian: rows exx, eyy, gxy and
    theta_z - omega (omega the in-plane rotation); columns u, v, theta_z of the
    4 nodes, then Taylor's QM6 modes (u; 1 - xi^2, 1 - eta^2), (v; the same),
    whose derivatives use the centre Jacobian and the factor det0 / det (so
    that the element passes the patch test)."""
    s = det0 / det
    p1x, p1y = s * inv0[0, 0] * (-2.0 * xi), s * inv0[1, 0] * (-2.0 * xi)
    p2x, p2y = s * inv0[0, 1] * (-2.0 * eta), s * inv0[1, 1] * (-2.0 * eta)
    for a in ti.static(range(4)):
        bm[0, 3 * a] = dnx[a]
        bm[2, 3 * a] = dny[a]
        bm[3, 3 * a] = 0.5 * dny[a]
        bm[1, 3 * a + 1] = dny[a]
        bm[2, 3 * a + 1] = dnx[a]
        bm[3, 3 * a + 1] = -0.5 * dnx[a]
        bm[3, 3 * a + 2] = n[a]
    bm[0, 12], bm[2, 12], bm[3, 12] = p1x, p1y, 0.5 * p1y
    bm[0, 13], bm[2, 13], bm[3, 13] = p2x, p2y, 0.5 * p2y
    bm[1, 14], bm[2, 14], bm[3, 14] = p1y, p1x, -0.5 * p1x
    bm[1, 15], bm[2, 15], bm[3, 15] = p2y, p2x, -0.5 * p2x


@ti.func
def column(m: ti.template(), j):
    """Column j of the matrix m (by reference: not copied)."""
    return ti.Vector([m[r, j] for r in ti.static(range(m.n))])


@ti.func
def membrane_stress(b, cm, nu, gd):
    """D b for a membrane column or strain b (membrane_b): Nxx, Nyy, Nxy and
    the drilling term gd (theta_z - omega)."""
    return ti.Vector([cm * (b[0] + nu * b[1]), cm * (nu * b[0] + b[1]), cm * 0.5 * (1.0 - nu) * b[2], gd * b[3]])


@ti.func
def mitc4_tying(xl: ti.template(), yl: ti.template()):
    """MITC4 covariant transverse shear rows (12: w, theta_x, theta_y per node) at
    the tying points: xi-component at A (0, 1) and C (0, -1), eta-component at
    B (-1, 0) and D (1, 0) (Dvorkin & Bathe); returns those of A, C, B, D."""
    ga = ti.Vector.zero(ti.f64, 12)
    gc = ti.Vector.zero(ti.f64, 12)
    gb = ti.Vector.zero(ti.f64, 12)
    gdd = ti.Vector.zero(ti.f64, 12)
    for p in ti.static(range(4)):
        pxi = ti.static((0.0, 0.0, -1.0, 1.0)[p])
        peta = ti.static((1.0, -1.0, 0.0, 0.0)[p])
        n, dxi, deta = shape(pxi, peta)
        jp = jacobian(dxi, deta, xl, yl)
        g = ti.Vector.zero(ti.f64, 12)
        for a in ti.static(range(4)):
            if ti.static(p < 2):  # xi component
                g[3 * a] = dxi[a]
                g[3 * a + 1] = -n[a] * jp[0, 1]
                g[3 * a + 2] = n[a] * jp[0, 0]
            else:  # eta component
                g[3 * a] = deta[a]
                g[3 * a + 1] = -n[a] * jp[1, 1]
                g[3 * a + 2] = n[a] * jp[1, 0]
        if ti.static(p == 0):
            ga = g
        elif ti.static(p == 1):
            gc = g
        elif ti.static(p == 2):
            gb = g
        else:
            gdd = g
    return ga, gc, gb, gdd


@ti.func
def plate_b(
    bb: ti.template(),
    xi,
    eta,
    dnx: ti.template(),
    dny: ti.template(),
    ji: ti.template(),
    ga: ti.template(),
    gc: ti.template(),
    gb: ti.template(),
    gdd: ti.template(),
):
    """Plate B at (xi, eta) into bb (a zero 5 x 12 matrix): rows
    kxx = dtheta_y/dx, kyy = -dtheta_x/dy, kxy = dtheta_y/dy - dtheta_x/dx, then
    the transverse shear gxz, gyz: the tying-point strains (mitc4_tying)
    interpolated and turned to x, y by J^-1; columns w, theta_x, theta_y of the
    4 nodes."""
    for a in ti.static(range(4)):
        bb[0, 3 * a + 2] = dnx[a]
        bb[1, 3 * a + 1] = -dny[a]
        bb[2, 3 * a + 1] = -dnx[a]
        bb[2, 3 * a + 2] = dny[a]
    for j in range(12):
        gxi = 0.5 * (1.0 + eta) * ga[j] + 0.5 * (1.0 - eta) * gc[j]
        geta = 0.5 * (1.0 + xi) * gdd[j] + 0.5 * (1.0 - xi) * gb[j]
        bb[3, j] = ji[0, 0] * gxi + ji[0, 1] * geta
        bb[4, j] = ji[1, 0] * gxi + ji[1, 1] * geta


@ti.func
def plate_stress(b, cb, cs, nu):
    """D b for a plate column b (plate_b): Mxx, Myy, Mxy, Qxz, Qyz."""
    return ti.Vector(
        [
            cb * (b[0] + nu * b[1]),
            cb * (nu * b[0] + b[1]),
            cb * 0.5 * (1.0 - nu) * b[2],
            cs * b[3],
            cs * b[4],
        ]
    )


@ti.func
def add_incompatible(kinc: ti.template(), e, bm: ti.template(), det, cm, nu, gd):
    """kinc[e] += det B^T D_m B_a at a Gauss point (bm: membrane_b): columns of
    the QM6 modes, rows 0..11 their coupling K_ca to the nodal membrane DOFs,
    rows 12..15 their own stiffness K_aa (drilling term included)."""
    for q in range(4):
        d = membrane_stress(column(bm, 12 + q), cm, nu, gd)
        for i in range(16):
            kinc[e, i, q] += det * column(bm, i).dot(d)


@ti.func
def incompatible_inverse(kinc: ti.template(), e):
    """K_aa^-1 of the QM6 modes from kinc[e] rows 12..15."""
    return ti.Matrix([[kinc[e, 12 + p, q] for q in ti.static(range(4))] for p in ti.static(range(4))]).inverse()


@ti.func
def incompatible_row(kinc: ti.template(), e, i):
    """Row i of kinc[e] (i < 12: the coupling K_ca of membrane DOF i to the 4 modes)."""
    return ti.Vector([kinc[e, i, q] for q in ti.static(range(4))])


@backend.kernel
def shell_stiffness(
    xe: ti.types.ndarray(dtype=ti.f64, ndim=3),
    mat: ti.types.ndarray(dtype=ti.f64, ndim=2),
    drill: ti.f64,
    kloc: ti.types.ndarray(dtype=ti.f64, ndim=2),
    geom: ti.types.ndarray(dtype=ti.f64, ndim=2),
    kinc: ti.types.ndarray(dtype=ti.f64, ndim=3),
):
    """Local stiffness of quads xe (ne, 4, 3) with mat rows SHELL_MATERIAL, as
    two symmetric 12 x 12 blocks packed (upper triangle, see ``packed``) in
    kloc (ne, 156): membrane (u, v, theta_z per node) first, then bending (w,
    theta_x, theta_y per node); in the element frame; geom[e] (SHELL_GEOM) =
    R row-major and the node offsets z_0..z_3; kinc (ne, 16, 4) is scratch
    (the membrane columns of the QM6 modes)."""
    for e in range(xe.shape[0]):
        rot, xl, yl, zl = frame(xe, e)
        for i, j in ti.static(ti.ndrange(3, 3)):
            geom[e, SHELL_GEOM.e1x + 3 * i + j] = rot[i, j]
        for a in ti.static(range(4)):
            geom[e, SHELL_GEOM.z0 + a] = zl[a]
        nu, cm, cb, cs, gd = moduli(mat, e, drill)
        for i in range(2 * PACKED):
            kloc[e, i] = 0.0
        for i, j in ti.ndrange(16, 4):
            kinc[e, i, j] = 0.0
        det0, inv0 = centre_jacobian(xl, yl)
        ga, gc, gb, gdd = mitc4_tying(xl, yl)

        for gp in ti.static(range(4)):
            xi, eta = ti.static(GAUSS_POINTS[gp])
            n, dnx, dny, det, ji = derivatives(xi, eta, xl, yl)
            bm = ti.Matrix.zero(ti.f64, 4, 16)
            membrane_b(bm, xi, eta, n, dnx, dny, det, det0, inv0)
            for j in range(12):  # membrane + drilling
                d = membrane_stress(column(bm, j), cm, nu, gd)
                for i in range(j + 1):
                    kloc[e, packed(i, j)] += det * column(bm, i).dot(d)
            add_incompatible(kinc, e, bm, det, cm, nu, gd)
            bb = ti.Matrix.zero(ti.f64, 5, 12)
            plate_b(bb, xi, eta, dnx, dny, ji, ga, gc, gb, gdd)
            for j in range(12):  # bending + MITC4 transverse shear
                d = plate_stress(column(bb, j), cb, cs, nu)
                for i in range(j + 1):
                    kloc[e, PACKED + packed(i, j)] += det * column(bb, i).dot(d)

        # static condensation of the incompatible modes
        kinv = incompatible_inverse(kinc, e)
        for i in range(12):
            hi = kinv @ incompatible_row(kinc, e, i)
            for j in range(i, 12):
                kloc[e, packed(i, j)] -= hi.dot(incompatible_row(kinc, e, j))


@ti.func
def geometry(geom: ti.template(), e):
    rot = ti.Matrix([[geom[e, SHELL_GEOM.e1x + 3 * i + j] for j in ti.static(range(3))] for i in ti.static(range(3))])
    zl = ti.Vector([geom[e, SHELL_GEOM.z0 + a] for a in ti.static(range(4))])
    return rot, zl


@backend.kernel
def shell_expand(
    kloc: ti.types.ndarray(dtype=ti.f64, ndim=2),
    geom: ti.types.ndarray(dtype=ti.f64, ndim=2),
    ke: ti.types.ndarray(dtype=ti.f64, ndim=3),
):
    """Global-frame element stiffness ke (ne, 24, 24) from the local blocks."""
    for e in range(kloc.shape[0]):
        rot, zl = geometry(geom, e)
        for i, j in ti.ndrange(ND, ND):
            ke[e, i, j] = 0.0
        for i, j in ti.ndrange(12, 12):
            p = packed(ti.min(i, j), ti.max(i, j))
            ke[e, membrane_dof(i), membrane_dof(j)] = kloc[e, p]
            ke[e, bending_dof(i), bending_dof(j)] = kloc[e, PACKED + p]
        to_global(ke, e, rot, zl, 4)


@ti.func
def to_flat(rot, zl, ue):
    """Global DOFs ue (24,) of the real nodes -> the flat element's local DOFs
    (rotation, warping links): membrane (12: u, v, theta_z per node) and bending
    (12: w, theta_x, theta_y per node), in the order of the packed blocks."""
    um = ti.Vector.zero(ti.f64, 12)
    ub = ti.Vector.zero(ti.f64, 12)
    for a in ti.static(range(4)):
        tl = rot @ ti.Vector([ue[6 * a], ue[6 * a + 1], ue[6 * a + 2]])
        rl = rot @ ti.Vector([ue[6 * a + 3], ue[6 * a + 4], ue[6 * a + 5]])
        um[3 * a] = tl[0] - zl[a] * rl[1]
        um[3 * a + 1] = tl[1] + zl[a] * rl[0]
        um[3 * a + 2] = rl[2]
        ub[3 * a] = tl[2]
        ub[3 * a + 1] = rl[0]
        ub[3 * a + 2] = rl[1]
    return um, ub


@ti.func
def from_flat(rot, zl, ym, yb):
    """The transpose of to_flat: local membrane and bending forces (12, 12) ->
    global forces (24,) on the real nodes."""
    out = ti.Vector.zero(ti.f64, 24)
    for a in ti.static(range(4)):
        fl = ti.Vector([ym[3 * a], ym[3 * a + 1], yb[3 * a], yb[3 * a + 1], yb[3 * a + 2], ym[3 * a + 2]])
        fg = q_transpose_times(fl, rot, zl[a])
        for c in ti.static(range(6)):
            out[6 * a + c] = fg[c]
    return out


@backend.kernel
def shell_stiffness_products(
    kloc: ti.types.ndarray(dtype=ti.f64, ndim=2),
    geom: ti.types.ndarray(dtype=ti.f64, ndim=2),
    conn: ti.types.ndarray(dtype=ti.i32, ndim=2),
    u: ti.types.ndarray(dtype=ti.f64, ndim=2),
    ye: ti.types.ndarray(dtype=ti.f64, ndim=2),
):
    """ye[e] = K_e u_e without forming K_e: u_e to the flat element's local DOFs
    (rotation, warping links), the two 12 x 12 local blocks, and back."""
    for e in range(kloc.shape[0]):
        rot, zl = geometry(geom, e)
        ue = ti.Vector.zero(ti.f64, 24)
        for a in ti.static(range(4)):
            for c in ti.static(range(6)):
                ue[6 * a + c] = u[conn[e, a], c]
        um, ub = to_flat(rot, zl, ue)
        # unrolled symmetric products: each packed entry read once, 12 independent sums
        ym = ti.Vector.zero(ti.f64, 12)
        yb = ti.Vector.zero(ti.f64, 12)
        for j in ti.static(range(12)):
            for i in ti.static(range(12)):
                p = ti.static(packed_index(min(i, j), max(i, j)))
                ym[i] += kloc[e, p] * um[j]
                yb[i] += kloc[e, PACKED + p] * ub[j]
        out = from_flat(rot, zl, ym, yb)
        for i in ti.static(range(ND)):
            ye[e, i] = out[i]


@backend.kernel
def shell_mass(
    xe: ti.types.ndarray(dtype=ti.f64, ndim=3),
    mat: ti.types.ndarray(dtype=ti.f64, ndim=2),
    lumped: ti.i32,
    mq: ti.types.ndarray(dtype=ti.f64, ndim=3),
    dens: ti.types.ndarray(dtype=ti.f64, ndim=2),
):
    """Mass of quads as mq (ne, 4, 4) = int N_a N_b dA (consistent) or its row sums
    on the diagonal (lumped), times dens (ne, 2) = (rho t, rotary inertia) per unit
    area for the translations and for all three rotations. Rotary inertia: rho t^3/12
    (consistent); lumped: rho t (t^2 + A_e) / 12 with A_e the element area, i.e. the
    plate's own plus that of a strip as wide as the element. Without the scaling the
    thickness-shear and drilling rotations of thin plates (t << h) limit the explicit
    step to ~t/c; with it the limit is ~h/c, as for membrane waves, and modes whose
    wavelength spans several elements change by O((h / wavelength)^2)."""
    for e in range(xe.shape[0]):
        rot, xl, yl, zl = frame(xe, e)
        rho, t = mat[e, SHELL_MATERIAL.rho], mat[e, SHELL_MATERIAL.t]
        m = ti.Matrix.zero(ti.f64, 4, 4)
        for gp in ti.static(range(4)):
            xi, eta = ti.static(GAUSS_POINTS[gp])
            n, dxi, deta = shape(xi, eta)
            det = jacobian(dxi, deta, xl, yl).determinant()
            m += det * n.outer_product(n)
        for a, b in ti.static(ti.ndrange(4, 4)):
            if lumped:
                mq[e, a, b] = m[a, 0] + m[a, 1] + m[a, 2] + m[a, 3] if a == b else 0.0
            else:
                mq[e, a, b] = m[a, b]
        dens[e, 0] = rho * t
        dens[e, 1] = rho * t * t * t / 12.0
        if lumped:  # scaled rotary inertia: see the docstring
            area = 0.0
            for a, b in ti.static(ti.ndrange(4, 4)):
                area += m[a, b]
            dens[e, 1] = rho * t * (t * t + area) / 12.0


@backend.kernel
def shell_mass_products(
    mq: ti.types.ndarray(dtype=ti.f64, ndim=3),
    dens: ti.types.ndarray(dtype=ti.f64, ndim=2),
    conn: ti.types.ndarray(dtype=ti.i32, ndim=2),
    u: ti.types.ndarray(dtype=ti.f64, ndim=2),
    ye: ti.types.ndarray(dtype=ti.f64, ndim=2),
):
    """ye[e] = M_e u_e (mass isotropic per node: same in every frame)."""
    for e in range(mq.shape[0]):
        for a in ti.static(range(4)):
            for c in ti.static(range(6)):
                acc = 0.0
                for b in ti.static(range(4)):
                    acc += mq[e, a, b] * u[conn[e, b], c]
                ye[e, 6 * a + c] = acc * dens[e, 0 if c < 3 else 1]
