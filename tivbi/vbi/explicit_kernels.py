"""Taichi kernels of the explicit (central-difference) bridge + vehicles step, f64.

One launch of :func:`advance` runs one whole step as three offloaded tasks (four
with selective mass scaling); the launch is prepared once
(:func:`tivbi.fem.operator.prepared_launch`), so it costs a few microseconds:

1. serial, tiny: the wheels (deck displacement, velocity and slope under each
   wheel from a few DOFs), the tyre forces, the records (output rows, their
   accelerations, vehicle DOFs and accelerations, forces), the vehicle ODE
   (leapfrog, the same half kicks as the bridge), and the tyre and spring forces
   applied to the bridge velocity as impulses;
2. parallel over chunks (:mod:`tivbi.fem.renumber`): every element product adds
   ``-kick M^-1 K_e u_e`` straight into the velocity of the nodes interior to its
   chunk (results for chunk-boundary nodes go to slots), then the chunk's interior
   nodes drift, ``u += dt v``, and their max |u| is kept;
3. parallel over blocks of boundary nodes: the slots are summed in a fixed order,
   kick and drift as in 2;
4. (selective mass scaling only) serial over the scaled elements: the scaled
   nodes' velocity change is corrected from the diagonal estimate to the solution
   of M_s dv = dt r by a fixed number of Chebyshev iterations, and u with it.

So a step streams the element data once and reads and writes u and v once: the
K u product itself, plus the vector update folded into it. Nothing is allocated
per step and no float atomics are used (note that ``a[i] += x`` on an ndarray is
an atomic add in Taichi, so the kernels spell additions out): the results do
not depend on the thread count. With stiffness-proportional (Rayleigh beta)
damping the elements need u + beta v of the previous half step, so the products
then accumulate in a separate array and the tyre loads go through a node force
array (``stiff``).

The pools (one i32 ``ri`` and two f64 ``st`` (state), ``rf`` (run data) arrays,
offsets in the ``R_*`` header of ``ri``) keep the argument count small.
"""

import taichi as ti

from tivbi import backend
from tivbi.fem.operator import (
    CHUNK_ROW,
    H_BNODE,
    H_BPTR,
    H_CHUNKS,
    H_GEOM,
    H_KLOC,
    H_LCONN,
    H_LKE,
    H_LSLOT,
    H_NB,
    H_NC,
    H_SCONN,
    H_SSLOT,
    LINE_COEFFS,
    SHELL,
    SHELL_COEFFS,
    SHELL_GEOM,
    line_product,
    shell_product,
)

# ---- header of the run's i32 pool ``ri`` ----------------------------------------
(
    R_J0,
    R_NSUB,
    R_N,
    R_W,
    R_NV,
    R_NOUT,
    R_OK,
    R_NSPR,
    R_NBB,
    R_BBS,
    R_CDOF,
    R_ODOF,
    R_SPDOF,
    R_PREV,
    R_CON,
    R_HIST,
    R_HW,
    R_VEH,
    R_OW,
    R_SPK,
    R_DT,
    R_ALPHA,
    R_BETA,
    R_U,
    R_V,
    R_MINV,
    R_SLOT,
    R_ACC,
    R_FEXT,
    R_Y,
    R_YV,
    R_DYN,
    R_FORCE,
    R_RHS,
    R_YA,
    R_VSAVE,
    R_CMAX,
    R_BMAX,
    R_NS,
    R_NSE,
    R_SMSK,
    R_SNODE,
    R_SCONN,
    R_SCE,
    R_SML,
    R_SDINV,
    R_SCHEB,
    R_SVOLD,
    R_SX,
    R_SR,
    R_SD,
    R_SY,
    R_SMAX,
    R_WK,
    R_LEN,
) = range(55)
# selective mass scaling (S: the nodes of the scaled elements; translations only):
# R_NS nodes (ri[R_SNODE..] internal ids), R_NSE elements (ri[R_SCONN..] 4 S-local ids each),
# rf: c_e (R_SCE), lumped mass (R_SML, 3 per node), 1 / diag(M_s) (R_SDINV; 0 at fixed DOFs),
# Chebyshev centre and half width of the spectrum of diag(M_s)^-1 M_s (R_SCHEB);
# st: v before the step (R_SVOLD), iterate, residual, direction, product (R_SX .. R_SY), max |u| (R_SMAX)
# a history row (R_HW columns): deck outputs (R_NOUT), their accelerations (R_NOUT),
# vehicle DOFs (R_NV), vehicle accelerations (R_NV), tyre forces (R_W)
# a wheel's deck row has R_WK entries (4 for a point contact, more over a contact
# length); per wheel and step the contact block of ``rf`` holds its weights (R_WK),
# slopes (R_WK), road and road rate (2 * R_WK + 2 floats), ri[R_CDOF..] its DOFs (R_WK)
#: the value max |u| is set to when u is not finite
NOT_FINITE = 1.0e300


@ti.func
def wheel_forces(ri: ti.template(), rf: ti.template(), st: ti.template(), j):
    """Tyre forces at step j (st[R_FORCE]) and their dynamic part (st[R_DYN]) from the
    bridge state u_j, v_{j-1/2} and the vehicle state y_j, yv_{j-1/2}."""
    nw, nv = ri[R_W], ri[R_NV]
    ou, ov = ri[R_U], ri[R_V]
    veh = ri[R_VEH]
    ol = veh + 3 * nv * nv
    ok = ol + nw * nv
    wk = ri[R_WK]
    for w in range(nw):
        cb = ri[R_CON] + (j * nw + w) * (2 * wk + 2)
        db = ri[R_CDOF] + (j * nw + w) * wk
        s = 0.0
        sd = 0.0
        ss = 0.0
        for k in range(wk):
            d = ri[db + k]
            s += rf[cb + k] * st[ou + d]
            sd += rf[cb + k] * st[ov + d]
            ss += rf[cb + wk + k] * st[ou + d]
        kt, ct, ps, cv = rf[ok + w], rf[ok + nw + w], rf[ok + 2 * nw + w], rf[ok + 3 * nw + w]
        dyn = kt * (s + rf[cb + 2 * wk]) + ct * (sd + rf[cb + 2 * wk + 1]) + cv * ss
        ly = 0.0
        lyv = 0.0
        for q in range(nv):
            ly += rf[ol + w * nv + q] * st[ri[R_Y] + q]
            lyv += rf[ol + w * nv + q] * st[ri[R_YV] + q]
        st[ri[R_DYN] + w] = dyn
        st[ri[R_FORCE] + w] = ps + dyn - kt * ly - ct * lyv


@ti.func
def record(ri: ti.template(), rf: ti.template(), st: ti.template(), j):
    """hist[j]: output rows (value = sum_k weight_k u[dof_k]; deck points: upward
    displacement), vehicle DOFs, tyre forces; and the acceleration of the output rows
    at step j - 1 from the velocity change of that step's kick (saved below)."""
    nw, nv, no, ok = ri[R_W], ri[R_NV], ri[R_NOUT], ri[R_OK]
    hb = ri[R_HIST] + j * ri[R_HW]
    for o in range(no):
        acc = 0.0
        for k in range(ok):
            acc += rf[ri[R_OW] + ok * o + k] * st[ri[R_U] + ri[ri[R_ODOF] + ok * o + k]]
        rf[hb + o] = acc
    for q in range(nv):
        rf[hb + 2 * no + q] = st[ri[R_Y] + q]
    for w in range(nw):
        rf[hb + 2 * no + 2 * nv + w] = st[ri[R_FORCE] + w]
    output_accelerations(ri, rf, st, j)


@ti.func
def output_accelerations(ri: ti.template(), rf: ti.template(), st: ti.template(), j):
    """Acceleration of the output rows at step j - 1 >= 1: (v_{j-1/2} - v_{j-3/2}) / dt
    (the old loop's a_{j-1}); then v_{j-1/2} at the output DOFs is saved."""
    no, ok = ri[R_NOUT], ri[R_OK]
    if j >= 2:
        hb = ri[R_HIST] + (j - 1) * ri[R_HW]
        dt = rf[ri[R_DT]]
        for o in range(no):
            acc = 0.0
            for k in range(ok):
                i = ok * o + k
                acc += rf[ri[R_OW] + i] * (st[ri[R_V] + ri[ri[R_ODOF] + i]] - st[ri[R_VSAVE] + i])
            rf[hb + no + o] = acc / dt
    for i in range(no * ok):
        st[ri[R_VSAVE] + i] = st[ri[R_V] + ri[ri[R_ODOF] + i]]


@ti.func
def vehicle_step(ri: ti.template(), rf: ti.template(), st: ti.template(), j, dt):
    """ya = M^-1 (L^T dyn - K y - C yv); the two half kicks of the old loop
    (one at j = 0), then the drift y += dt yv."""
    nw, nv = ri[R_W], ri[R_NV]
    veh = ri[R_VEH]
    om, okv, ocv, ol = veh, veh + nv * nv, veh + 2 * nv * nv, veh + 3 * nv * nv
    oy, oyv, orhs, oya = ri[R_Y], ri[R_YV], ri[R_RHS], ri[R_YA]
    for p in range(nv):
        acc = 0.0
        for w in range(nw):
            acc += rf[ol + w * nv + p] * st[ri[R_DYN] + w]
        for q in range(nv):
            acc -= rf[okv + p * nv + q] * st[oy + q] + rf[ocv + p * nv + q] * st[oyv + q]
        st[orhs + p] = acc
    for p in range(nv):
        acc = 0.0
        for q in range(nv):
            acc += rf[om + p * nv + q] * st[orhs + q]
        st[oya + p] = acc
        if j >= 1:
            rf[ri[R_HIST] + j * ri[R_HW] + 2 * ri[R_NOUT] + nv + p] = acc
    h = 0.5 * dt
    for p in range(nv):
        yv = st[oyv + p]
        if j > 0:
            yv = yv + h * st[oya + p]
        yv = yv + h * st[oya + p]
        st[oyv + p] = yv
        st[oy + p] = st[oy + p] + dt * yv


@ti.func
def bridge_loads(ri: ti.template(), rf: ti.template(), st: ti.template(), j, kick, scale, stiff: ti.template()):
    """Tyre loads -w_k P (consistent nodal loads) and spring forces -k u at step j:
    as velocity impulses kick M^-1 f (times ``scale`` = 1 / (1 - kick alpha), which
    the chunk pass multiplies back), or (``stiff``) into the node force array."""
    nw, wk = ri[R_W], ri[R_WK]
    om = ri[R_MINV]
    if ti.static(stiff):
        for k in range(wk * nw):  # clear the previous step's wheel DOFs
            st[ri[R_FEXT] + ri[ri[R_PREV] + k]] = 0.0
    for w in range(nw):
        db = ri[R_CDOF] + (j * nw + w) * wk
        cb = ri[R_CON] + (j * nw + w) * (2 * wk + 2)
        f = st[ri[R_FORCE] + w]
        for k in range(wk):
            d = ri[db + k]
            load = -rf[cb + k] * f
            if ti.static(stiff):
                st[ri[R_FEXT] + d] = st[ri[R_FEXT] + d] + load
                ri[ri[R_PREV] + wk * w + k] = d
            else:
                st[ri[R_V] + d] = st[ri[R_V] + d] + kick * st[om + d] * load * scale
    for k in range(ri[R_NSPR]):
        d = ri[ri[R_SPDOF] + k]
        load = -rf[ri[R_SPK] + k] * st[ri[R_U] + d]
        if ti.static(stiff):
            st[ri[R_FEXT] + d] = st[ri[R_FEXT] + d] + load
        else:
            st[ri[R_V] + d] = st[ri[R_V] + d] + kick * st[om + d] * load * scale


@ti.func
def node_update(ri: ti.template(), st: ti.template(), n, force, kick, damp, dt, stiff: ti.template()):
    """Kick and drift of node n with element force sum ``force`` (6,) not yet applied
    (boundary nodes; ``stiff``: interior nodes too); returns its max |u|."""
    ou, ov, om = ri[R_U] + 6 * n, ri[R_V] + 6 * n, ri[R_MINV] + 6 * n
    m = 0.0
    for r in ti.static(range(6)):
        f = -force[r]
        if ti.static(stiff):
            f += st[ri[R_FEXT] + 6 * n + r]
        v = st[ov + r] * damp + kick * st[om + r] * f
        st[ov + r] = v
        x = st[ou + r] + dt * v
        st[ou + r] = x
        a = ti.abs(x)
        if not (a < NOT_FINITE):
            a = NOT_FINITE
        m = ti.max(m, a)
    return m


@ti.func
def element_state(
    opi: ti.template(), ri: ti.template(), st: ti.template(), cb, e, beta, nen: ti.template(), stiff: ti.template()
):
    """u_e of element e (nen internal node ids at opi[cb:]), plus beta v_e with
    stiffness-proportional damping (``stiff``), and its node ids."""
    ou, ov = ri[R_U], ri[R_V]
    nodes = ti.Vector([opi[cb + nen * e + a] for a in ti.static(range(nen))])
    ue = ti.Vector.zero(ti.f64, 6 * nen)
    for a in ti.static(range(nen)):
        for r in ti.static(range(6)):
            ue[6 * a + r] = st[ou + 6 * nodes[a] + r]
            if ti.static(stiff):
                ue[6 * a + r] += beta * st[ov + 6 * nodes[a] + r]
    return ue, nodes


@ti.func
def element_kick(
    opi: ti.template(),
    ri: ti.template(),
    st: ti.template(),
    sb,
    e,
    nodes,
    ye,
    kick,
    nen: ti.template(),
    stiff: ti.template(),
):
    """Element e's product ye: at chunk-interior nodes (slot id -1 at opi[sb:]) the
    velocity kick -kick M^-1 ye (or, ``stiff``, added to the node forces); at the
    others into their slots."""
    ov, om, osl, oacc = ri[R_V], ri[R_MINV], ri[R_SLOT], ri[R_ACC]
    for a in ti.static(range(nen)):
        s = opi[sb + nen * e + a]
        if s < 0:  # (writes spelled out: += on an ndarray is an atomic add)
            for r in ti.static(range(6)):
                i = 6 * nodes[a] + r
                if ti.static(stiff):
                    st[oacc + i] = st[oacc + i] + ye[6 * a + r]
                else:
                    st[ov + i] = st[ov + i] - kick * st[om + i] * ye[6 * a + r]
        else:
            for r in ti.static(range(6)):
                st[osl + 6 * s + r] = ye[6 * a + r]


@ti.func
def element_pass(
    opi: ti.template(),
    kd: ti.template(),
    ri: ti.template(),
    st: ti.template(),
    c,
    kick,
    damp,
    dt,
    beta,
    stiff: ti.template(),
):
    """Chunk c: interior nodes' damping factor, every element's product into the
    interior nodes (or slots), interior nodes' drift; returns max |u| of its nodes."""
    row = opi[H_CHUNKS] + CHUNK_ROW * c
    kind, e0, e1, n0, n1 = opi[row], opi[row + 1], opi[row + 2], opi[row + 3], opi[row + 4]
    ou, ov, oacc = ri[R_U], ri[R_V], ri[R_ACC]
    if ti.static(stiff):
        for i in range(6 * n0, 6 * n1):
            st[oacc + i] = 0.0
    else:
        if damp != 1.0:
            for i in range(6 * n0, 6 * n1):
                st[ov + i] = st[ov + i] * damp
    if kind == SHELL:
        kl, gl = opi[H_KLOC], opi[H_GEOM]
        for e in range(e0, e1):
            ue, nodes = element_state(opi, ri, st, opi[H_SCONN], e, beta, 4, stiff)
            ye = shell_product(kd, kl + SHELL_COEFFS * e, gl + SHELL_GEOM * e, ue)
            element_kick(opi, ri, st, opi[H_SSLOT], e, nodes, ye, kick, 4, stiff)
    else:
        for e in range(e0, e1):
            ue, nodes = element_state(opi, ri, st, opi[H_LCONN], e, beta, 2, stiff)
            ye = line_product(kd, opi[H_LKE] + LINE_COEFFS * e, ue)
            element_kick(opi, ri, st, opi[H_LSLOT], e, nodes, ye, kick, 2, stiff)
    m = 0.0
    for n in range(n0, n1):
        if ti.static(stiff):
            acc = ti.Vector([st[oacc + 6 * n + r] for r in ti.static(range(6))])
            m = ti.max(m, node_update(ri, st, n, acc, kick, damp, dt, stiff))
        else:
            for r in ti.static(range(6)):
                x = st[ou + 6 * n + r] + dt * st[ov + 6 * n + r]
                st[ou + 6 * n + r] = x
                a = ti.abs(x)
                if not (a < NOT_FINITE):
                    a = NOT_FINITE
                m = ti.max(m, a)
    return m


@ti.func
def scaled_mass_product(ri: ti.template(), rf: ti.template(), st: ti.template(), src, dst):
    """st[dst] = M_s st[src] on the scaled nodes' translations (3 per node):
    M_lumped x + sum_e c_e (x_a - mean_e x), serially in element order."""
    ns = ri[R_NS]
    for q in range(3 * ns):
        st[dst + q] = rf[ri[R_SML] + q] * st[src + q]
    for e in range(ri[R_NSE]):
        b = ri[R_SCONN] + 4 * e
        ids = ti.Vector([ri[b + a] for a in ti.static(range(4))])
        ce = rf[ri[R_SCE] + e]
        for r in ti.static(range(3)):
            mean = 0.0
            for a in ti.static(range(4)):
                mean += st[src + 3 * ids[a] + r]
            mean *= 0.25
            for a in ti.static(range(4)):
                q = dst + 3 * ids[a] + r
                st[q] = st[q] + ce * (st[src + 3 * ids[a] + r] - mean)


@ti.func
def scaled_mass_solve(ri: ti.template(), rf: ti.template(), st: ti.template(), damp, dt):
    """The element passes gave the scaled nodes v = damp v_old + diag(M_s)^-1 kick r
    (and drifted u with it); solve M_s dv = kick r instead, by R_SMSK Chebyshev
    iterations preconditioned with diag(M_s) from that first (Jacobi) estimate, then
    correct v and u. A fixed linear map: deterministic, no reductions."""
    ns = ri[R_NS]
    ox, orr, od, oy = ri[R_SX], ri[R_SR], ri[R_SD], ri[R_SY]
    theta, delta = rf[ri[R_SCHEB]], rf[ri[R_SCHEB] + 1]
    ou, ov, odinv = ri[R_U], ri[R_V], ri[R_SDINV]
    for i in range(ns):
        n = ri[ri[R_SNODE] + i]
        for r in ti.static(range(3)):
            st[ox + 3 * i + r] = st[ov + 6 * n + r] - damp * st[ri[R_SVOLD] + 3 * i + r]
    scaled_mass_product(ri, rf, st, ox, oy)
    for q in range(3 * ns):  # b = diag(M_s) x0 (x0 the Jacobi estimate), r = b - M_s x0
        dinv = rf[odinv + q]
        b = 0.0
        if dinv > 0.0:
            b = st[ox + q] / dinv
        st[orr + q] = b - st[oy + q]
        st[od + q] = dinv * st[orr + q] / theta
    sigma = theta / delta
    rho = 1.0 / sigma
    for _ in range(ri[R_SMSK]):
        for q in range(3 * ns):
            st[ox + q] = st[ox + q] + st[od + q]
        scaled_mass_product(ri, rf, st, od, oy)
        rho1 = 1.0 / (2.0 * sigma - rho)
        for q in range(3 * ns):
            st[orr + q] = st[orr + q] - st[oy + q]
            st[od + q] = rho1 * rho * st[od + q] + 2.0 * rho1 / delta * rf[odinv + q] * st[orr + q]
        rho = rho1
    m = 0.0
    for i in range(ns):
        n = ri[ri[R_SNODE] + i]
        for r in ti.static(range(3)):
            v = damp * st[ri[R_SVOLD] + 3 * i + r] + st[ox + 3 * i + r]
            x = st[ou + 6 * n + r] + dt * (v - st[ov + 6 * n + r])
            st[ov + 6 * n + r] = v
            st[ou + 6 * n + r] = x
            a = ti.abs(x)
            if not (a < NOT_FINITE):
                a = NOT_FINITE
            m = ti.max(m, a)
    st[ri[R_SMAX]] = ti.max(st[ri[R_SMAX]], m)


@backend.kernel
def advance(
    opi: ti.types.ndarray(dtype=ti.i32, ndim=1),
    kd: ti.types.ndarray(ndim=1),
    st: ti.types.ndarray(dtype=ti.f64, ndim=1),
    ri: ti.types.ndarray(dtype=ti.i32, ndim=1),
    rf: ti.types.ndarray(dtype=ti.f64, ndim=1),
    substeps: ti.template(),
    stiff: ti.template(),
):
    """Steps j = ri[R_J0] .. ri[R_J0] + ri[R_NSUB] - 1: records step j (and the
    output accelerations of step j - 1), advances to j + 1."""
    for s in ti.static(range(substeps)):
        ti.loop_config(serialize=True)
        for _ in range(1):
            j = ri[R_J0] + s
            nsub = ri[R_NSUB]
            if s < nsub:
                dt = rf[ri[R_DT]]
                kick = dt
                if j == 0:
                    kick = 0.5 * dt
                alpha = rf[ri[R_ALPHA]]
                wheel_forces(ri, rf, st, j)
                record(ri, rf, st, j)
                vehicle_step(ri, rf, st, j, dt)
                for i in range(ri[R_NS]):  # selective mass scaling: v of the scaled nodes before the step
                    for r in ti.static(range(3)):
                        st[ri[R_SVOLD] + 3 * i + r] = st[ri[R_V] + 6 * ri[ri[R_SNODE] + i] + r]
                bridge_loads(ri, rf, st, j, kick, 1.0 / (1.0 - kick * alpha), stiff)
        ti.loop_config(block_dim=1)
        for c in range(ti.select(s < ri[R_NSUB], opi[H_NC], 0)):
            j = ri[R_J0] + s
            dt = rf[ri[R_DT]]
            kick = dt
            if j == 0:
                kick = 0.5 * dt
            damp = 1.0 - kick * rf[ri[R_ALPHA]]
            m = element_pass(opi, kd, ri, st, c, kick, damp, dt, rf[ri[R_BETA]], stiff)
            st[ri[R_CMAX] + c] = ti.max(st[ri[R_CMAX] + c], m)
        ti.loop_config(block_dim=1)
        for bb in range(ti.select(s < ri[R_NSUB], ri[R_NBB], 0)):
            j = ri[R_J0] + s
            dt = rf[ri[R_DT]]
            kick = dt
            if j == 0:
                kick = 0.5 * dt
            damp = 1.0 - kick * rf[ri[R_ALPHA]]
            osl = ri[R_SLOT]
            m = 0.0
            b1 = ti.min((bb + 1) * ri[R_BBS], opi[H_NB])
            for b in range(bb * ri[R_BBS], b1):
                n = opi[opi[H_BNODE] + b]
                acc = ti.Vector.zero(ti.f64, 6)
                for q in range(opi[opi[H_BPTR] + b], opi[opi[H_BPTR] + b + 1]):
                    for r in ti.static(range(6)):
                        acc[r] += st[osl + 6 * q + r]
                m = ti.max(m, node_update(ri, st, n, acc, kick, damp, dt, stiff))
            st[ri[R_BMAX] + bb] = ti.max(st[ri[R_BMAX] + bb], m)
        ti.loop_config(serialize=True)
        for _ in range(ti.select(s < ri[R_NSUB] and ri[R_NS] > 0, 1, 0)):
            j = ri[R_J0] + s
            dt = rf[ri[R_DT]]
            kick = dt
            if j == 0:
                kick = 0.5 * dt
            scaled_mass_solve(ri, rf, st, 1.0 - kick * rf[ri[R_ALPHA]], dt)


@backend.kernel
def finish(
    ri: ti.types.ndarray(dtype=ti.i32, ndim=1),
    rf: ti.types.ndarray(dtype=ti.f64, ndim=1),
    st: ti.types.ndarray(dtype=ti.f64, ndim=1),
):
    """After the extra advance of step N: the output accelerations of step N."""
    for _ in range(1):
        output_accelerations(ri, rf, st, ri[R_N] + 1)
