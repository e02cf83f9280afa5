"""Taichi kernels of the stress recovery, f64.

Shells: ``shell_resultant_operator`` builds, per element and recovery point
(natural coordinates xi, eta), the 8 x 24 matrix from the element's global
displacements (4 nodes x ux uy uz rx ry rz) to the stress resultants
``layouts.SHELL_RESULTANTS`` (Nxx, Nyy, Nxy, Mxx, Myy, Mxy, Qxz, Qyz) in the
element frame. It is made of the ``shell_kernels.shell_stiffness`` building
blocks (the ``@ti.func`` there), so it is the stiffness's element:

* the frame and the warping offsets are read from the stiffness's ``geom``
  (``layouts.SHELL_GEOM``), so the rigid links are exactly the stiffness's
  (u_flat = u + theta x (-z_a e3));
* membrane strain (``membrane_b``): bilinear part plus Taylor's QM6
  incompatible modes, whose amplitudes are recovered with the stiffness's own
  condensation, alpha = -K_aa^-1 K_ac u_m (``add_incompatible`` at the 2x2 Gauss
  points, membrane and drilling rows); their strains carry the det0 / det
  factor. At the element centre their strains vanish (they are linear in xi,
  eta), at Gauss points they do not;
* curvatures and the MITC4 transverse shear (``plate_b``: tying-point strains
  interpolated to the point, not the raw displacement gradient);
* N = t D e, M = t^3/12 D kappa (D the plane-stress matrix), Q = k G t gamma
  with k = 5/6 (``membrane_stress``, ``plate_stress``). The drilling penalty is
  not a stress and gives none.

``shell_resultant_products`` applies the operators to k displacement vectors at
once (loop over elements outside, vectors inside, so an element's operator is read
from memory once for all k).

Lines: ``line_end_forces`` gives the section forces at both ends of beams and
trusses in element axes (``layouts.LINE_END_FORCES``) from the global element
stiffness: f = K_e u_e, rotated into the element frame; end 1 gets -f (the force
of the part beyond the section on the part before it), end 2 +f, so N > 0 is
tension at both ends.
"""

import taichi as ti

from tivbi import backend
from tivbi.fem.layouts import SHELL_RESULTANTS as RES
from tivbi.fem.line_kernels import line_frame
from tivbi.fem.shell_kernels import (
    add_incompatible,
    bending_dof,
    centre_jacobian,
    column,
    derivatives,
    frame,
    gauss_point,
    geometry,
    incompatible_inverse,
    incompatible_row,
    membrane_b,
    membrane_dof,
    membrane_stress,
    mitc4_tying,
    moduli,
    plate_b,
    plate_stress,
    q_transpose_times,
)

MEMBRANE_ROWS = (RES.Nxx, RES.Nyy, RES.Nxy)
PLATE_ROWS = (RES.Mxx, RES.Myy, RES.Mxy, RES.Qxz, RES.Qyz)


@backend.kernel
def shell_resultant_operator(
    xe: ti.types.ndarray(dtype=ti.f64, ndim=3),
    mat: ti.types.ndarray(dtype=ti.f64, ndim=2),
    geom: ti.types.ndarray(dtype=ti.f64, ndim=2),
    drill: ti.f64,
    pts: ti.types.ndarray(dtype=ti.f64, ndim=2),
    op: ti.types.ndarray(dtype=ti.f64, ndim=4),
    kinc: ti.types.ndarray(dtype=ti.f64, ndim=3),
):
    """op (ne, npt, 8, 24): resultants SHELL_RESULTANTS at the points pts (npt, 2)
    (natural coordinates) from the element's global DOFs; xe (ne, 4, 3), mat rows
    SHELL_MATERIAL, geom (SHELL_GEOM) from shell_stiffness, drill as there;
    kinc (ne, 16, 4) is scratch."""
    for e in range(xe.shape[0]):
        rot, zl = geometry(geom, e)
        _rot, xl, yl, _zl = frame(xe, e)  # rot, zl: the stiffness's, from geom
        nu, cm, cb, cs, gd = moduli(mat, e, drill)
        det0, inv0 = centre_jacobian(xl, yl)
        ga, gc, gb, gdd = mitc4_tying(xl, yl)

        # K_ac (rows 0..11) and K_aa (rows 12..15) of the incompatible modes (a
        # Gauss loop that is not unrolled: compiles faster; the stiffness's sums up
        # to rounding)
        for i, q in ti.ndrange(16, 4):
            kinc[e, i, q] = 0.0
        for gp in range(4):
            xi, eta = gauss_point(gp)
            n, dnx, dny, det, ji = derivatives(xi, eta, xl, yl)
            bm = ti.Matrix.zero(ti.f64, 4, 16)
            membrane_b(bm, xi, eta, n, dnx, dny, det, det0, inv0)
            add_incompatible(kinc, e, bm, det, cm, nu, gd)
        # rows 0..11 <- H^T, H = K_aa^-1 K_ac^T: the amplitudes are alpha = -H u_m
        kinv = incompatible_inverse(kinc, e)
        for i in range(12):
            hi = kinv @ incompatible_row(kinc, e, i)
            for q in ti.static(range(4)):
                kinc[e, i, q] = hi[q]

        for p in range(pts.shape[0]):
            xi, eta = pts[p, 0], pts[p, 1]
            n, dnx, dny, det, ji = derivatives(xi, eta, xl, yl)
            bm = ti.Matrix.zero(ti.f64, 4, 16)
            membrane_b(bm, xi, eta, n, dnx, dny, det, det0, inv0)
            bb = ti.Matrix.zero(ti.f64, 5, 12)
            plate_b(bb, xi, eta, dnx, dny, ji, ga, gc, gb, gdd)
            for r, c in ti.ndrange(8, 24):
                op[e, p, r, c] = 0.0
            for j in range(12):
                eps = column(bm, j)  # with the condensed modes' strains
                for q in ti.static(range(4)):
                    eps -= column(bm, 12 + q) * kinc[e, j, q]
                sn = membrane_stress(eps, cm, nu, gd)
                sb = plate_stress(column(bb, j), cb, cs, nu)
                for r in ti.static(range(3)):
                    op[e, p, MEMBRANE_ROWS[r], membrane_dof(j)] = sn[r]
                for r in ti.static(range(5)):
                    op[e, p, PLATE_ROWS[r], bending_dof(j)] = sb[r]
            # local flat-element DOFs -> global DOFs of the real nodes: row r <- r Q
            for r in range(8):
                for b in ti.static(range(4)):
                    seg = ti.Vector([op[e, p, r, 6 * b + c] for c in ti.static(range(6))])
                    new = q_transpose_times(seg, rot, zl[b])
                    for c in ti.static(range(6)):
                        op[e, p, r, 6 * b + c] = new[c]


@ti.func
def gather(u: ti.template(), conn: ti.template(), e, kk, nen: ti.template()):
    """(6 nen,) DOFs of element e's nodes in displacement vector kk of u (n, k, 6)."""
    ue = ti.Vector.zero(ti.f64, 6 * nen)
    for a in ti.static(range(nen)):
        nb = conn[e, a]
        for c in ti.static(range(6)):
            ue[6 * a + c] = u[nb, kk, c]
    return ue


@backend.kernel
def shell_resultant_products(
    op: ti.types.ndarray(dtype=ti.f64, ndim=4),
    conn: ti.types.ndarray(dtype=ti.i32, ndim=2),
    u: ti.types.ndarray(dtype=ti.f64, ndim=3),
    out: ti.types.ndarray(dtype=ti.f64, ndim=4),
):
    """out (k, ne, npt, 8) = op[e] u_e for k displacement vectors u (n, k, 6)
    (node-major: the k values of a node lie together)."""
    for e in range(op.shape[0]):
        for kk in range(u.shape[1]):
            ue = gather(u, conn, e, kk, 4)
            for p in range(op.shape[1]):
                for r in range(8):
                    acc = 0.0
                    for j in ti.static(range(24)):
                        acc += op[e, p, r, j] * ue[j]
                    out[kk, e, p, r] = acc


@backend.kernel
def line_end_forces(
    xe: ti.types.ndarray(dtype=ti.f64, ndim=3),
    up: ti.types.ndarray(dtype=ti.f64, ndim=2),
    ke: ti.types.ndarray(dtype=ti.f64, ndim=3),
    conn: ti.types.ndarray(dtype=ti.i32, ndim=2),
    u: ti.types.ndarray(dtype=ti.f64, ndim=3),
    out: ti.types.ndarray(dtype=ti.f64, ndim=4),
):
    """out (k, ne, 2, 6): section forces LINE_END_FORCES at both ends, element
    axes, for k displacement vectors u (n, k, 6) (node-major); ke (ne, 12, 12)
    global."""
    for e in range(ke.shape[0]):
        rot, length = line_frame(xe, up, e)
        for kk in range(u.shape[1]):
            ue = gather(u, conn, e, kk, 2)
            f = ti.Vector.zero(ti.f64, 12)
            for i in range(12):
                acc = 0.0
                for j in ti.static(range(12)):
                    acc += ke[e, i, j] * ue[j]
                f[i] = acc
            for a in ti.static(range(2)):
                sign = ti.static(-1.0 if a == 0 else 1.0)
                fl = rot @ ti.Vector([f[6 * a], f[6 * a + 1], f[6 * a + 2]])
                ml = rot @ ti.Vector([f[6 * a + 3], f[6 * a + 4], f[6 * a + 5]])
                for c in ti.static(range(3)):
                    out[kk, e, a, c] = sign * fl[c]
                    out[kk, e, a, 3 + c] = sign * ml[c]
