"""Taichi kernels of the stress recovery, f64.

Shells: ``shell_resultant_operator`` builds, per element and recovery point
(natural coordinates xi, eta), the 8 x 24 matrix from the element's global
displacements (4 nodes x ux uy uz rx ry rz) to the stress resultants
``layouts.SHELL_RESULTANTS`` (Nxx, Nyy, Nxy, Mxx, Myy, Mxy, Qxz, Qyz) in the
element frame. It follows ``shell_kernels.shell_stiffness`` step by step:

* the frame and the warping offsets are read from the stiffness's ``geom``
  (``layouts.SHELL_GEOM``), so the rigid links are exactly the stiffness's
  (u_flat = u + theta x (-z_a e3));
* membrane strain: bilinear part plus Taylor's QM6 incompatible modes, whose
  amplitudes are recovered with the stiffness's own condensation,
  alpha = -K_aa^-1 K_ac u_m (K_aa, K_ac integrated with 2x2 Gauss, membrane and
  drilling rows, as in the stiffness); their strains carry the same det0 / det
  factor. At the element centre their strains vanish (they are linear in xi,
  eta), at Gauss points they do not;
* curvatures from the bilinear rotations; transverse shear from the MITC4
  tying-point strains interpolated to the point (not the raw displacement
  gradient);
* N = t D e, M = t^3/12 D kappa (D the plane-stress matrix), Q = k G t gamma
  with k = 5/6. The drilling penalty is not a stress and gives none.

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

from tivbi.fem.layouts import SHELL_MATERIAL as MAT
from tivbi.fem.layouts import SHELL_RESULTANTS as RES
from tivbi.fem.line_kernels import line_frame
from tivbi.fem.shell_kernels import (
    GAUSS,
    SHEAR_FACTOR,
    bending_dof,
    frame,
    geometry,
    jacobian,
    membrane_dof,
    q_transpose_times,
    shape,
)


@ti.func
def membrane_rows(bw: ti.template(), e, xi, eta, xl, yl, det0, inv0):
    """Membrane B at (xi, eta) into bw[e] (4 x 16): rows exx, eyy, gxy,
    theta_z - omega; columns u, v, theta_z of the 4 nodes, then the 4 QM6
    incompatible modes (as in shell_stiffness). Returns det J."""
    n, dxi, deta = shape(xi, eta)
    jm = jacobian(dxi, deta, xl, yl)
    det = jm.determinant()
    ji = jm.inverse()
    dnx = ji[0, 0] * dxi + ji[0, 1] * deta
    dny = ji[1, 0] * dxi + ji[1, 1] * deta
    s = det0 / det
    p1x, p1y = s * inv0[0, 0] * (-2.0 * xi), s * inv0[1, 0] * (-2.0 * xi)
    p2x, p2y = s * inv0[0, 1] * (-2.0 * eta), s * inv0[1, 1] * (-2.0 * eta)
    for r, c in ti.ndrange(4, 16):
        bw[e, r, c] = 0.0
    for a in ti.static(range(4)):
        bw[e, 0, 3 * a] = dnx[a]
        bw[e, 2, 3 * a] = dny[a]
        bw[e, 3, 3 * a] = 0.5 * dny[a]
        bw[e, 1, 3 * a + 1] = dny[a]
        bw[e, 2, 3 * a + 1] = dnx[a]
        bw[e, 3, 3 * a + 1] = -0.5 * dnx[a]
        bw[e, 3, 3 * a + 2] = n[a]
    bw[e, 0, 12], bw[e, 2, 12], bw[e, 3, 12] = p1x, p1y, 0.5 * p1y
    bw[e, 0, 13], bw[e, 2, 13], bw[e, 3, 13] = p2x, p2y, 0.5 * p2y
    bw[e, 1, 14], bw[e, 2, 14], bw[e, 3, 14] = p1y, p1x, -0.5 * p1x
    bw[e, 1, 15], bw[e, 2, 15], bw[e, 3, 15] = p2y, p2x, -0.5 * p2x
    return det


@ti.func
def mitc4_tying(xl, yl):
    """Covariant transverse shear rows (12: w, theta_x, theta_y per node) at the
    MITC4 tying points: xi-component at A (0, 1) and C (0, -1), eta-component at
    B (-1, 0) and D (1, 0) (as in shell_stiffness)."""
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
            if ti.static(p < 2):
                g[3 * a] = dxi[a]
                g[3 * a + 1] = -n[a] * jp[0, 1]
                g[3 * a + 2] = n[a] * jp[0, 0]
            else:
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


@ti.kernel
def shell_resultant_operator(
    xe: ti.types.ndarray(dtype=ti.f64, ndim=3),
    mat: ti.types.ndarray(dtype=ti.f64, ndim=2),
    geom: ti.types.ndarray(dtype=ti.f64, ndim=2),
    drill: ti.f64,
    pts: ti.types.ndarray(dtype=ti.f64, ndim=2),
    op: ti.types.ndarray(dtype=ti.f64, ndim=4),
    kinc: ti.types.ndarray(dtype=ti.f64, ndim=3),
    bw: ti.types.ndarray(dtype=ti.f64, ndim=3),
):
    """op (ne, npt, 8, 24): resultants SHELL_RESULTANTS at the points pts (npt, 2)
    (natural coordinates) from the element's global DOFs; xe (ne, 4, 3), mat rows
    SHELL_MATERIAL, geom (SHELL_GEOM) from shell_stiffness, drill as there;
    kinc (ne, 16, 4) and bw (ne, 4, 16) are scratch."""
    for e in range(xe.shape[0]):
        rot, zl = geometry(geom, e)
        rot_f, xl, yl, zl_f = frame(xe, e)
        young, nu, t = mat[e, MAT.E], mat[e, MAT.nu], mat[e, MAT.t]
        shear_mod = young / (2.0 * (1.0 + nu))
        cm = young * t / (1.0 - nu * nu)
        cb = cm * t * t / 12.0
        cs = SHEAR_FACTOR * shear_mod * t
        gd = drill * shear_mod * t
        n0, dxi0, deta0 = shape(0.0, 0.0)
        j0 = jacobian(dxi0, deta0, xl, yl)
        det0 = j0.determinant()
        inv0 = j0.inverse()

        # K_ac (rows 0..11) and K_aa (rows 12..15) of the incompatible modes
        for i, q in ti.ndrange(16, 4):
            kinc[e, i, q] = 0.0
        for gp in ti.static(range(4)):
            xi = ti.static((-GAUSS, GAUSS, GAUSS, -GAUSS)[gp])
            eta = ti.static((-GAUSS, -GAUSS, GAUSS, GAUSS)[gp])
            det = membrane_rows(bw, e, xi, eta, xl, yl, det0, inv0)
            for q in range(4):
                j = 12 + q
                d0 = cm * (bw[e, 0, j] + nu * bw[e, 1, j])
                d1 = cm * (nu * bw[e, 0, j] + bw[e, 1, j])
                d2 = cm * 0.5 * (1.0 - nu) * bw[e, 2, j]
                d3 = gd * bw[e, 3, j]
                for i in range(16):
                    kinc[e, i, q] += det * (bw[e, 0, i] * d0 + bw[e, 1, i] * d1 + bw[e, 2, i] * d2 + bw[e, 3, i] * d3)
        # rows 0..11 <- H^T, H = K_aa^-1 K_ac^T: the amplitudes are alpha = -H u_m
        kii = ti.Matrix([[kinc[e, 12 + p, q] for q in ti.static(range(4))] for p in ti.static(range(4))])
        kinv = kii.inverse()
        for i in range(12):
            ci = ti.Vector([kinc[e, i, q] for q in ti.static(range(4))])
            hi = kinv @ ci
            for q in ti.static(range(4)):
                kinc[e, i, q] = hi[q]

        ga, gc, gb, gdd = mitc4_tying(xl, yl)
        for p in range(pts.shape[0]):
            xi, eta = pts[p, 0], pts[p, 1]
            for r, c in ti.ndrange(8, 24):
                op[e, p, r, c] = 0.0
            membrane_rows(bw, e, xi, eta, xl, yl, det0, inv0)
            for j in range(12):
                eps = ti.Vector([0.0, 0.0, 0.0])
                for r in ti.static(range(3)):
                    acc = bw[e, r, j]
                    for q in ti.static(range(4)):
                        acc -= bw[e, r, 12 + q] * kinc[e, j, q]
                    eps[r] = acc
                col = membrane_dof(j)
                op[e, p, RES.Nxx, col] = cm * (eps[0] + nu * eps[1])
                op[e, p, RES.Nyy, col] = cm * (nu * eps[0] + eps[1])
                op[e, p, RES.Nxy, col] = cm * 0.5 * (1.0 - nu) * eps[2]
            n, dxi, deta = shape(xi, eta)
            jm = jacobian(dxi, deta, xl, yl)
            ji = jm.inverse()
            dnx = ji[0, 0] * dxi + ji[0, 1] * deta
            dny = ji[1, 0] * dxi + ji[1, 1] * deta
            for a in ti.static(range(4)):
                # kxx = dtheta_y/dx, kyy = -dtheta_x/dy, kxy = dtheta_y/dy - dtheta_x/dx
                cx, cy = 6 * a + 3, 6 * a + 4
                op[e, p, RES.Mxx, cx] = cb * nu * (-dny[a])
                op[e, p, RES.Myy, cx] = cb * (-dny[a])
                op[e, p, RES.Mxy, cx] = cb * 0.5 * (1.0 - nu) * (-dnx[a])
                op[e, p, RES.Mxx, cy] = cb * dnx[a]
                op[e, p, RES.Myy, cy] = cb * nu * dnx[a]
                op[e, p, RES.Mxy, cy] = cb * 0.5 * (1.0 - nu) * dny[a]
            for j in range(12):
                gxi = 0.5 * (1.0 + eta) * ga[j] + 0.5 * (1.0 - eta) * gc[j]
                geta = 0.5 * (1.0 + xi) * gdd[j] + 0.5 * (1.0 - xi) * gb[j]
                col = bending_dof(j)
                op[e, p, RES.Qxz, col] = cs * (ji[0, 0] * gxi + ji[0, 1] * geta)
                op[e, p, RES.Qyz, col] = cs * (ji[1, 0] * gxi + ji[1, 1] * geta)
            # local flat-element DOFs -> global DOFs of the real nodes: row r <- r Q
            for r in range(8):
                for b in ti.static(range(4)):
                    seg = ti.Vector([op[e, p, r, 6 * b + c] for c in ti.static(range(6))])
                    new = q_transpose_times(seg, rot, zl[b])
                    for c in ti.static(range(6)):
                        op[e, p, r, 6 * b + c] = new[c]


@ti.kernel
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
            ue = ti.Vector.zero(ti.f64, 24)
            for a in ti.static(range(4)):
                nb = conn[e, a]
                for c in ti.static(range(6)):
                    ue[6 * a + c] = u[nb, kk, c]
            for p in range(op.shape[1]):
                for r in range(8):
                    acc = 0.0
                    for j in ti.static(range(24)):
                        acc += op[e, p, r, j] * ue[j]
                    out[kk, e, p, r] = acc


@ti.kernel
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
            ue = ti.Vector.zero(ti.f64, 12)
            for a in ti.static(range(2)):
                nb = conn[e, a]
                for c in ti.static(range(6)):
                    ue[6 * a + c] = u[nb, kk, c]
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
