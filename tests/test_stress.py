"""Stress recovery: shell stresses and resultants, beam and truss forces, stress
rows, tensor functions and bad input (tivbi.fem.stress, docs/stresses.md).

Recovery point: the element centre (``at="gauss"``: the 2x2 Gauss points).
Uniform pressure is applied as consistent nodal loads (shell_problems).
"""

from __future__ import annotations

import numpy as np
import pytest
import shell_problems as sp

E, NU, T = 1.0e6, 0.25, 0.01
Q3D = sp.rotation_matrix([1.0, 2.0, 3.0], 0.7)


def _fem():
    from tivbi import fem

    return fem


def _shell_model(nodes, quads, t=T, E=E, nu=NU, tag="shell"):
    fem = _fem()
    m = fem.Model(np.asarray(nodes, dtype=float))
    m.add_shells(np.asarray(quads, dtype=np.int64), fem.ShellSection(E=E, nu=nu, t=t, rho=1.0), tag=tag)
    return m


def _plane_stress(eps, E=E, nu=NU):
    """(sxx, syy, sxy) of strains (exx, eyy, gxy)."""
    c = E / (1.0 - nu * nu)
    return np.array([c * (eps[0] + nu * eps[1]), c * (nu * eps[0] + eps[1]), c * 0.5 * (1 - nu) * eps[2]])


def _tensor2(s):
    return np.array([[s[0], s[2], 0.0], [s[2], s[1], 0.0], [0.0, 0.0, 0.0]])


def _rel(a, b, scale=None):
    """max |a - b| / max |b| (or / scale)."""
    scale = np.abs(b).max() if scale is None else scale
    return np.abs(np.asarray(a) - np.asarray(b)).max() / scale


# ------------------------------------------------------------------ kernel layouts


def test_kernel_rows_are_built_by_field_name_and_geom_columns_mean_what_they_are_named():
    from dataclasses import dataclass

    from tivbi.fem import layouts

    fem = _fem()

    @dataclass(frozen=True)
    class Reordered:  # the ShellSection fields in another order
        rho: float
        t: float
        nu: float
        E: float

    a = layouts.shell_material_rows([fem.ShellSection(E=2e11, nu=0.3, t=0.02, rho=7850.0)])
    b = layouts.shell_material_rows([Reordered(rho=7850.0, t=0.02, nu=0.3, E=2e11)])
    assert np.array_equal(a, b) and a[0, layouts.SHELL_MATERIAL.t] == 0.02
    P = layouts.LINE_PROPS
    tr = layouts.line_props_rows([fem.TrussSection(E=2e11, A=1e-3, rho=7850.0)], layouts.TRUSS)[0]
    assert (tr[P.kind], tr[P.E], tr[P.A], tr[P.rho], tr[P.Iy]) == (layouts.TRUSS, 2e11, 1e-3, 7850.0, 0.0)
    bm = layouts.line_props_rows([fem.BeamSection(E=1, G=2, A=3, Iy=4, Iz=5, J=6, rho=7)], layouts.BEAM)[0]
    assert [bm[getattr(P, k)] for k in ("E", "G", "A", "Iy", "Iz", "J", "rho")] == [1, 2, 3, 4, 5, 6, 7]
    # geom of a warped element: frame rows and the node offsets along e3
    nodes = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.1, 0.9, 0.15], [-0.1, 1.0, 0.0]])
    m = _shell_model(nodes, [[0, 1, 2, 3]])
    g, G = m.shell_element_data("K")[1][0], layouts.SHELL_GEOM
    e3 = np.cross(nodes[2] - nodes[0], nodes[3] - nodes[1])
    e3 /= np.linalg.norm(e3)
    assert np.allclose(g[[G.e3x, G.e3y, G.e3z]], e3, atol=1e-15)
    assert np.allclose(g[[G.z0, G.z1, G.z2, G.z3]], (nodes - nodes.mean(axis=0)) @ e3, atol=1e-15)
    assert G.width == 13 and G.e1x + 8 == G.e3z


# ------------------------------------------------------------------ patch tests


def _patch_field(rotate, field):
    """The MacNeal–Harder patch (5 distorted elements) with an exact field at all
    nodes; returns (model, U, exact global stress at top, mid, bottom)."""
    nodes, quads, _, _ = sp.macneal_patch(rotate)
    Q = np.eye(3) if rotate is None else rotate
    local = nodes @ Q
    x, y = local[:, 0], local[:, 1]
    U = np.zeros((len(nodes), 6))
    if field == "membrane":
        H = 1e-3 * np.array([[1.0, 0.4], [0.8, -0.5]])
        u_loc = np.column_stack([local[:, :2] @ H.T, 0 * x])
        r_loc = np.tile([0.0, 0.0, 0.5 * (H[1, 0] - H[0, 1])], (len(x), 1))
        s = _tensor2(_plane_stress([H[0, 0], H[1, 1], H[0, 1] + H[1, 0]]))
        exact = {"top": s, "mid": s, "bottom": s}
    else:
        a, b, c = 1e-3 * np.array([1.0, -0.6, 0.8])
        w = a * x**2 + b * y**2 + c * x * y
        u_loc = np.column_stack([0 * w, 0 * w, w])
        r_loc = np.column_stack([2 * b * y + c * x, -(2 * a * x + c * y), 0 * w])
        # curvatures kxx = d(ry)/dx, kyy = -d(rx)/dy, kxy = d(ry)/dy - d(rx)/dx
        s_top = _tensor2(_plane_stress([-2 * a, -2 * b, -2 * c]) * 0.5 * T)
        exact = {"top": s_top, "mid": 0.0 * s_top, "bottom": -s_top}
    U[:, :3] = u_loc @ Q.T
    U[:, 3:] = r_loc @ Q.T
    exact = {k: Q @ v @ Q.T for k, v in exact.items()}
    return _shell_model(nodes, quads), U, exact


@pytest.mark.parametrize("rotate", [None, Q3D], ids=["xy_plane", "rotated_3d"])
@pytest.mark.parametrize("field", ["membrane", "bending"])
def test_patch_constant_membrane_and_bending_states_give_exact_stresses_to_1e_10(rotate, field):
    m, U, exact = _patch_field(rotate, field)
    scale = max(np.abs(v).max() for v in exact.values())
    worst = 0.0
    for surface in ("top", "mid", "bottom"):
        for at in ("centre", "gauss"):
            s = m.shell_stress(U, surface, at=at)
            assert s.shape == ((5, 3, 3) if at == "centre" else (5, 4, 3, 3))
            worst = max(worst, np.abs(s - exact[surface]).max() / scale)
    r = m.shell_resultants(U)
    print(f"\n[stress] patch {field}: max error / max stress {worst:.1e}; |Q| max {np.abs(r.Q).max():.1e}")
    assert worst <= 1e-10
    # the transverse shear of a constant-curvature state is zero (MITC4 tying)
    D = E * T**3 / (12 * (1 - NU**2))
    assert np.abs(r.Q).max() <= 1e-10 * D * 1e-3 / T


@pytest.mark.parametrize("case", ["warped_element", "cylinder_patch"])
def test_rigid_body_motions_of_warped_and_curved_shells_give_zero_stress_to_1e_12(case):
    """Through the rigid links (warping correction) a rigid motion of warped
    elements strains nothing: every resultant vanishes (relative to those of a
    random field)."""
    if case == "warped_element":
        nodes, quads = np.array([[0.0, 0, 0], [1.0, 0, 0], [1.1, 0.9, 0.15], [-0.1, 1.0, 0]]), [[0, 1, 2, 3]]
    else:
        nodes, quads = sp.cylinder_patch(4)
    m = _shell_model(nodes, quads)
    rb = sp.rigid_body_modes(nodes)  # (6, n, 6)
    rng = np.random.default_rng(1)
    ref = m.shell_resultants(rng.standard_normal(rb.shape[1:]))
    got = m.shell_resultants(rb, at="gauss")
    worst = max(np.abs(getattr(got, k)).max() / np.abs(getattr(ref, k)).max() for k in ("N", "M", "Q"))
    print(f"\n[stress] rigid-body motions, {case}: max |resultant| / random-field scale {worst:.1e}")
    assert worst <= 1e-12


def test_inplane_bending_of_one_rectangle_exact_at_gauss_points_with_recovered_qm6_modes_1e_10():
    """Pure in-plane bending u = k x y, v = -k (x^2 + nu y^2)/2 lies in the span of
    the bilinear + QM6 incompatible field: with the amplitudes recovered by the
    stiffness's condensation the Gauss-point stresses are exact (sxx = E k y,
    the rest zero); without them sxy = E k x / (2 (1 + nu)) at the Gauss points."""
    a, b, k = 2.0, 1.0, 1e-3
    xy = np.array([[-a / 2, -b / 2], [a / 2, -b / 2], [a / 2, b / 2], [-a / 2, b / 2]])
    nodes = np.column_stack([xy, np.zeros(4)]) @ Q3D.T + np.array([0.3, -0.2, 0.5])
    x, y = xy[:, 0], xy[:, 1]
    U = np.zeros((4, 6))
    U[:, :3] = np.column_stack([k * x * y, -0.5 * k * (x**2 + NU * y**2), 0 * x]) @ Q3D.T
    U[:, 3:] = np.column_stack([0 * x, 0 * x, -k * x]) @ Q3D.T
    m = _shell_model(nodes, [[0, 1, 2, 3]])
    s = m.shell_stress(U, "mid", at="gauss", axes="local")[0]  # (4, 3, 3)
    g = 1.0 / np.sqrt(3.0)
    gy = np.array([-g, -g, g, g]) * b / 2
    exact = np.zeros((4, 3, 3))
    exact[:, 0, 0] = E * k * gy
    err = np.abs(s - exact).max() / (E * k * b / 2)
    print(f"\n[stress] in-plane bending, Gauss points: max error / max stress {err:.1e}")
    assert err <= 1e-10
    frames = m.shell_resultants(U).frames[0]
    sg = m.shell_stress(U, "top", at="gauss")[0]
    assert _rel(sg, np.einsum("ai,pab,bj->pij", frames, exact, frames)) <= 1e-10


# ------------------------------------------------------------------ plates


def navier_ss_centre_moment(q, a, nu, terms=401):
    """Navier series of the centre moment Mx of the SS square plate under q."""
    mm = np.arange(1, terms, 2)[:, None]
    nn = np.arange(1, terms, 2)[None, :]
    sign = (-1.0) ** ((mm - 1) // 2 + (nn - 1) // 2)
    return float(np.sum(16 * q * a**2 / np.pi**4 * sign * (mm**2 + nu * nn**2) / (mm * nn * (mm**2 + nn**2) ** 2)))


PLATE_Q = 1.0e3  # Pa, downward


def _plate(support):
    """32 x 32 plate (a = 10 m, t = 0.1 m, nu = 0.3) under q = 1 kPa downward
    (consistent nodal loads); ux, uy, rz fixed everywhere (pure bending);
    "ss": hard simple support, "clamped": all edge DOFs fixed."""
    n = 32
    p = sp.square_plate(n, 0.1, "ss")
    if support == "clamped":
        _, _, _, i, j = sp.grid(n, n)
        edge = np.flatnonzero((i == 0) | (i == n) | (j == 0) | (j == n))
        p.fixed = [(np.arange(p.n_nodes), ("ux", "uy", "rz")), (edge, sp.DOF_NAMES)]
    m = sp.make_model(p)
    u = m.solve_static(sp.consistent_pressure_loads(p.nodes, p.quads, (0.0, 0.0, -PLATE_Q)))
    return m, u


@pytest.fixture(scope="module")
def ss_plate():
    return _plate("ss")


def _centre_values(m, u):
    """Node-averaged (area-weighted: the 4 elements around the centre node)
    moment tensor (global axes) and bottom stress at the plate centre."""
    r = m.shell_resultants(u)
    M = r.M
    z = np.zeros(len(M))
    Ml = np.stack([np.stack([M[:, 0], M[:, 2], z], -1), np.stack([M[:, 2], M[:, 1], z], -1), np.zeros((len(M), 3))], -2)
    Mg = np.einsum("eai,eab,ebj->eij", r.frames, Ml, r.frames)
    c = sp.node_id(32, 16, 16)
    return m.nodal_average(Mg)[c], m.nodal_average(m.shell_stress(u, "bottom"))[c]


def navier_ss_qx(x, y, q, a, terms=801):
    """Navier series of the transverse shear Qx (z up, load q downward)."""
    mm = np.arange(1, terms, 2)[:, None]
    nn = np.arange(1, terms, 2)[None, :]
    al, be = mm * np.pi / a, nn * np.pi / a
    w_times_d = 16 * (-q) / (np.pi**6 * mm * nn * (mm**2 / a**2 + nn**2 / a**2) ** 2)
    return float(np.sum(w_times_d * (al**2 + be**2) * al * np.cos(al * x) * np.sin(be * y)))


def test_ss_plate_32x32_uniform_pressure_centre_moment_within_2pc_of_navier(ss_plate):
    M, s_bottom = _centre_values(*ss_plate)
    q, a, t = PLATE_Q, 10.0, 0.1
    ref = navier_ss_centre_moment(q, a, 0.3)
    ratio = -M[0, 0] / ref  # sagging: Mxx < 0 (bottom in tension)
    print(
        f"\n[stress] SS plate 32x32: Navier Mx = {ref / (q * a * a):.5f} q a^2; "
        f"computed/Navier {ratio:.5f} (Myy {-M[1, 1] / ref:.5f}); bottom sxx / (6 M/t^2) "
        f"{s_bottom[0, 0] / (6 * ref / t**2):.5f}"
    )
    assert ref / (q * a * a) == pytest.approx(0.0479, abs=1e-4)  # Timoshenko's table
    assert abs(ratio - 1) <= 0.02 and abs(-M[1, 1] / ref - 1) <= 0.02
    assert abs(s_bottom[0, 0] / (6 * ref / t**2) - 1) <= 0.02  # tension at the bottom
    assert abs(M[0, 1]) <= 1e-6 * ref


def test_ss_plate_transverse_shear_qx_on_the_centre_strip_within_2pc_of_navier(ss_plate):
    """MITC4 shear recovery: Qx at the centres of the elements next to the centre
    line y = a/2, 0 < x < 3 m (edge value of the series: -0.337 q a)."""
    m, u = ss_plate
    q, a = PLATE_Q, 10.0
    r = m.shell_resultants(u)
    qx = np.einsum("ea,ea->e", r.frames[:, :2, 0], r.Q)  # global x component
    cen = m.nodes[m.shells.connectivity].mean(axis=1)
    sel = np.flatnonzero(np.isclose(cen[:, 1], a / 2 - a / 64) & (cen[:, 0] < 3.0))
    ratio = np.array([qx[e] / navier_ss_qx(cen[e, 0], cen[e, 1], q, a) for e in sel])
    print(
        f"\n[stress] SS plate Qx / Navier on the centre strip: {ratio.min():.5f}..{ratio.max():.5f} "
        f"(edge series value {navier_ss_qx(0.0, a / 2, q, a) / (q * a):.4f} q a)"
    )
    assert len(sel) == 10 and np.all(np.abs(ratio - 1) <= 0.02)


def test_clamped_plate_32x32_uniform_pressure_centre_moment_within_3pc_of_timoshenko():
    """Reference 0.0231 q a^2 (Timoshenko & Woinowsky-Krieger, nu = 0.3; the more
    accurate series value is about 0.0229 q a^2)."""
    M, s_bottom = _centre_values(*_plate("clamped"))
    q, a, t = PLATE_Q, 10.0, 0.1
    ref = 0.0231 * q * a * a
    ratio = -M[0, 0] / ref
    print(f"\n[stress] clamped plate 32x32: computed/0.0231 q a^2 = {ratio:.5f}, Myy {-M[1, 1] / ref:.5f}")
    assert abs(ratio - 1) <= 0.03 and abs(-M[1, 1] / ref - 1) <= 0.03
    assert abs(s_bottom[0, 0] / (6 * ref / t**2) - 1) <= 0.03


# ------------------------------------------------------------------ box cantilever

BOX = dict(b=1.0, h=1.0, t=0.02, L=8.0, nb=10, nh=10, nx=80, P=1.0e5)


def _box_cantilever():
    """Square box 1 x 1 m (wall mid-planes), t = 0.02 m, 8 m long, 0.1 m shells,
    clamped at x = 0 (all DOFs of the root ring), tip shear P = 100 kN downward
    on the web nodes with the beam-theory shear-flow distribution."""
    fem = _fem()
    b, h, t, L, nb, nh, nx, P = (BOX[k] for k in ("b", "h", "t", "L", "nb", "nh", "nx", "P"))
    ring = (
        [(-b / 2 + b * k / nb, h / 2) for k in range(nb)]
        + [(b / 2, h / 2 - h * k / nh) for k in range(nh)]
        + [(b / 2 - b * k / nb, -h / 2) for k in range(nb)]
        + [(-b / 2, -h / 2 + h * k / nh) for k in range(nh)]
    )
    ring = np.array(ring)
    nr = len(ring)
    xs = np.linspace(0.0, L, nx + 1)
    nodes = np.column_stack([np.repeat(xs, nr), np.tile(ring[:, 0], nx + 1), np.tile(ring[:, 1], nx + 1)])
    i, k = np.divmod(np.arange(nx * nr), nr)
    a, c = i * nr + k, i * nr + (k + 1) % nr
    quads = np.column_stack([a, a + nr, c + nr, c])
    is_web = (k >= nb) & (k < nb + nh) | (k >= 2 * nb + nh)
    m = fem.Model(nodes)
    sec = fem.ShellSection(E=2.1e11, nu=0.3, t=t, rho=7850.0)
    m.add_shells(quads[~is_web], sec, tag="flange")
    m.add_shells(quads[is_web], sec, tag="web")
    m.fix(np.arange(nr), "all")
    I = 2 * b * t * (h / 2) ** 2 + 2 * t * h**3 / 12 + 2 * b * t**3 / 12
    loads = np.zeros((len(nodes), 6))
    for kk in np.flatnonzero(np.isclose(np.abs(ring[:, 0]), b / 2)):
        z = ring[kk, 1]
        dz = h / nh * (0.5 if np.isclose(abs(z), h / 2) else 1.0)
        loads[nx * nr + kk, 2] -= t * (b * h / 4 + (h * h / 4 - z * z) / 2) * dz
    loads[:, 2] *= P / -loads[:, 2].sum()
    u = m.solve_static(loads)
    return m, u, I


@pytest.fixture(scope="module")
def box():
    return _box_cantilever()


def test_box_cantilever_flange_bending_stress_1_to_2_depths_from_clamp_within_3pc_of_Mc_over_I(box):
    """Every flange element whose centre lies 1 to 2 depths from the clamp: mid-surface
    sxx against M(x) (h/2) / I, M(x) = P (L - x) (top in tension)."""
    m, u, I = box
    h, L, P = BOX["h"], BOX["L"], BOX["P"]
    s = m.shell_stress(u, "mid")
    cen = m.nodes[m.shells.connectivity].mean(axis=1)
    flange = np.array([tg == "flange" for tg in m.shells.tags])
    sel = flange & (cen[:, 0] >= 1.0 * h) & (cen[:, 0] <= 2.0 * h)
    ref = P * (L - cen[sel, 0]) * (h / 2) / I * np.sign(cen[sel, 2])
    ratio = s[sel, 0, 0] / ref
    print(
        f"\n[stress] box cantilever flanges at 1-2 depths: sxx / (M c / I) in "
        f"{ratio.min():.4f}..{ratio.max():.4f} (mean {ratio.mean():.4f}, {sel.sum()} elements)"
    )
    assert np.all(np.abs(ratio - 1) <= 0.03)
    # the webs: linear, M z / I, within 3 % of the flange value
    web = ~flange & (cen[:, 0] >= 1.0 * h) & (cen[:, 0] <= 2.0 * h)
    ref_w = P * (L - cen[web, 0]) * cen[web, 2] / I
    err_w = np.abs(s[web, 0, 0] - ref_w) / (P * (L - cen[web, 0]) * (h / 2) / I)
    print(f"[stress] box webs at 1-2 depths: |sxx - M z / I| / (M c / I) <= {err_w.max():.4f}")
    assert err_w.max() <= 0.03


def test_box_cantilever_web_shear_within_5pc_of_VQ_over_I_and_mean_of_V_over_2ht(box):
    """Webs with centres 2 to 6 m from the clamp (2 depths from the clamp and from
    the loaded tip): sxz (mid-surface, the web's in-plane shear) against
    V Q(z) / (2 I t) per element, and its mean over the web depth against
    V / (2 h t); V = -P (the section force on the +x face points down)."""
    m, u, I = box
    b, h, t, P = BOX["b"], BOX["h"], BOX["t"], BOX["P"]
    s = m.shell_stress(u, "mid")
    cen = m.nodes[m.shells.connectivity].mean(axis=1)
    web = np.array([tg == "web" for tg in m.shells.tags])
    sel = web & (cen[:, 0] >= 2.0) & (cen[:, 0] <= 6.0)
    z = cen[sel, 2]
    ref = -P / I * (b * h / 4 + (h * h / 4 - z * z) / 2)
    ratio = s[sel, 0, 2] / ref
    worst_mean = 0.0
    for xc in np.unique(np.round(cen[sel, 0], 9)):
        for side in (-1.0, 1.0):
            one = sel & np.isclose(cen[:, 0], xc) & (np.sign(cen[:, 1]) == side)
            worst_mean = max(worst_mean, abs(s[one, 0, 2].mean() / (-P / (2 * h * t)) - 1))
    print(
        f"\n[stress] box webs 2-6 m: sxz / (V Q / 2 I t) in {ratio.min():.4f}..{ratio.max():.4f}; "
        f"mean over the depth vs V / (2 h t): worst {worst_mean:.4f}"
    )
    assert np.all(np.abs(ratio - 1) <= 0.05)
    assert worst_mean <= 0.05


# ------------------------------------------------------------------ beams, trusses


def test_cantilever_beam_forces_equal_statics_to_1e_10():
    """Inclined 3-D cantilever (10 elements), forces and moments at three nodes:
    section forces at both ends of every element from the loads beyond them."""
    fem = _fem()
    d = np.array([1.0, 2.0, 0.5]) / np.linalg.norm([1.0, 2.0, 0.5])
    nodes = np.linspace(0.0, 10.0, 11)[:, None] * d
    lines = np.column_stack([np.arange(10), np.arange(1, 11)])
    sec = fem.BeamSection(E=2.1e11, G=8.1e10, A=1e-2, Iy=2e-5, Iz=8e-6, J=1e-5, rho=7850.0)
    m = fem.Model(nodes)
    m.add_beams(lines, sec, up=(0.0, 0.0, 1.0))
    m.fix([0], "all")
    rng = np.random.default_rng(5)
    loads = np.zeros((11, 6))
    loads[[4, 7, 10]] = rng.uniform(-1.0, 1.0, (3, 6)) * np.array([1e4, 1e4, 1e4, 1e3, 1e3, 1e3])
    f = m.beam_forces(m.solve_static(loads))
    assert f.shape == (10, 2, 6)
    e3 = np.array([0.0, 0.0, 1.0]) - d[2] * d
    e3 /= np.linalg.norm(e3)
    R = np.array([d, np.cross(e3, d), e3])
    exact = np.zeros((10, 2, 6))
    for e in range(10):
        for end, at in ((0, e), (1, e + 1)):
            beyond = np.arange(e + 1, 11)
            F = loads[beyond, :3].sum(axis=0)
            M = (loads[beyond, 3:] + np.cross(nodes[beyond] - nodes[at], loads[beyond, :3])).sum(axis=0)
            exact[e, end] = np.concatenate([R @ F, R @ M])
    err_f = np.abs(f[..., :3] - exact[..., :3]).max() / np.abs(exact[..., :3]).max()
    err_m = np.abs(f[..., 3:] - exact[..., 3:]).max() / np.abs(exact[..., 3:]).max()
    print(f"\n[stress] cantilever beam forces vs statics: forces {err_f:.1e}, moments {err_m:.1e}")
    assert err_f <= 1e-10 and err_m <= 1e-10


def test_tripod_truss_forces_equal_statics_and_EA_du_over_L_to_1e_10():
    fem = _fem()
    nodes = np.array([[0.0, 0.0, 2.0], [1.5, 0.0, 0.0], [-0.8, 1.2, 0.0], [-0.6, -1.4, 0.0]])
    bars = np.array([[0, 1], [2, 0], [0, 3]])
    EA = 2.0e11 * 1e-3
    m = fem.Model(nodes)
    m.add_trusses(bars, fem.TrussSection(E=2.0e11, A=1e-3, rho=7850.0))
    m.fix([1, 2, 3], "all")
    P = np.array([3.0e3, -2.0e3, -1.0e4])
    loads = np.zeros((4, 6))
    loads[0, :3] = P
    u = m.solve_static(loads)
    n = m.truss_forces(u)
    # statics at the apex: sum_i N_i e_i + P = 0, e_i from the apex along bar i
    e = np.array([nodes[b[1] if b[0] == 0 else b[0]] - nodes[0] for b in bars])
    e /= np.linalg.norm(e, axis=1)[:, None]
    statics = np.linalg.solve(e.T, -P)
    d = nodes[bars[:, 1]] - nodes[bars[:, 0]]
    length = np.linalg.norm(d, axis=1)
    hooke = EA * np.einsum("ij,ij->i", u[bars[:, 1], :3] - u[bars[:, 0], :3], d / length[:, None]) / length
    print(f"\n[stress] tripod truss N = {np.round(n, 3).tolist()} N; statics {np.round(statics, 3).tolist()}")
    assert n.shape == (3,)
    assert _rel(n, statics) <= 1e-10 and _rel(n, hooke) <= 1e-10


def test_mixed_model_truss_forces_are_EA_du_over_L_for_any_u_and_beams_come_first():
    import test_element_checks as tec

    m = tec._mixed_model()
    nodes, _, _, beams, trusses = tec._mixed_geometry()
    u = np.random.default_rng(9).standard_normal((len(nodes), 6)) * 1e-3
    d = nodes[trusses[:, 1]] - nodes[trusses[:, 0]]
    length = np.linalg.norm(d, axis=1)
    EA = tec.MIXED["truss"]["E"] * tec.MIXED["truss"]["A"]
    hooke = EA * np.einsum("ij,ij->i", u[trusses[:, 1], :3] - u[trusses[:, 0], :3], d / length[:, None]) / length
    assert _rel(m.truss_forces(u), hooke) <= 1e-12
    f = m.beam_forces(u)
    assert f.shape == (len(beams), 2, 6)
    # a beam with no loads along it is in equilibrium: end 1 and end 2 forces agree
    assert _rel(f[:, 0, :3], f[:, 1, :3]) <= 1e-12
    # several vectors at once = one at a time
    U = np.stack([u, 2 * u, -u])
    assert _rel(m.beam_forces(U), np.stack([f, 2 * f, -f])) <= 1e-14


# ------------------------------------------------------------------ rows, batches


@pytest.fixture(scope="module")
def warped():
    import test_element_checks as tec

    m = tec._mixed_model()
    u = np.random.default_rng(11).standard_normal((len(m.nodes), 6)) * 1e-3
    return m, u


def test_stress_rows_dot_u_equal_shell_stress_components_to_1e_12(warped):
    m, u = warped
    from tivbi.fem import stress

    ids = np.array([0, 3, 7, 11])
    flat = u.ravel()
    for surface in ("top", "mid", "bottom"):
        sg = m.shell_stress(u, surface)[ids]
        sl = m.shell_stress(u, surface, axes="local")[ids]
        scale = np.abs(sg).max()
        for comp, (i, j) in stress.GLOBAL_COMPONENTS.items():
            dofs, w = m.stress_rows(ids, surface, comp)
            assert dofs.shape == (4, 24) and w.shape == (4, 24)
            assert _rel((w * flat[dofs]).sum(axis=1), sg[:, i, j], scale) <= 1e-12
        for comp, (i, j) in stress.LOCAL_COMPONENTS.items():
            rows = m.stress_rows(ids, surface, comp)
            assert _rel(rows.evaluate(u), sl[:, i, j], scale) <= 1e-12
    r = m.shell_resultants(u)
    for k, comp in enumerate(("Nxx", "Nyy", "Nxy")):
        assert _rel(m.stress_rows(ids, component=comp).evaluate(u), r.N[ids, k]) <= 1e-12
    U = np.stack([u, -2 * u])
    rows = m.stress_rows(ids, "mid", "sxz")
    ref = m.shell_stress(U, "mid")[:, ids, 0, 2]
    assert rows.evaluate(U).shape == (2, 4) and _rel(rows.evaluate(U), ref) <= 1e-12


def test_stress_of_k_vectors_at_once_equals_one_at_a_time(warped):
    m, u = warped
    U = np.stack([u, 0.5 * u[::-1], -u])
    batch = m.shell_stress(U, "top")
    assert batch.shape == (3, len(m.shells), 3, 3)
    for k in range(3):
        assert _rel(batch[k], m.shell_stress(U[k], "top")) <= 1e-14
    r = m.shell_resultants(U.reshape(3, -1))
    assert r.N.shape == (3, len(m.shells), 3) and r.Q.shape == (3, len(m.shells), 2)
    f = r.frames
    assert np.allclose(np.einsum("eij,ekj->eik", f, f), np.eye(3), atol=1e-14)


# ------------------------------------------------------------------ tensor tools


def test_von_mises_and_principal_stresses_of_known_tensors():
    from tivbi.fem.stress import principal, von_mises

    s = np.zeros((3, 3, 3))
    s[0, 0, 0] = 5.0  # uniaxial
    s[1, 0, 1] = s[1, 1, 0] = 2.0  # pure shear
    s[2] = np.diag([1.0, 2.0, 3.0])
    vm = von_mises(s)
    assert vm == pytest.approx([5.0, 2.0 * np.sqrt(3.0), np.sqrt(3.0)], rel=1e-14)
    w, v = principal(s)
    assert w[1] == pytest.approx([2.0, 0.0, -2.0], abs=1e-14)
    assert w[2] == pytest.approx([3.0, 2.0, 1.0], rel=1e-14)
    rng = np.random.default_rng(2)
    a = rng.standard_normal((6, 3, 3))
    a = a + np.swapaxes(a, 1, 2)
    w, v = principal(a)
    assert np.allclose(np.einsum("eij,ej,ekj->eik", v, w, v), a, atol=1e-13)
    Rt = sp.rotation_matrix([0.3, -1.0, 2.0], 1.1)
    assert np.allclose(von_mises(Rt @ a @ Rt.T), von_mises(a), rtol=1e-13)


def test_nodal_average_is_area_weighted_and_nan_off_the_shells():
    fem = _fem()
    # two elements of widths 1 and 3 sharing the edge x = 1; node 6 belongs to a beam only
    nodes = np.array([[0, 0, 0], [1, 0, 0], [4, 0, 0], [0, 1, 0], [1, 1, 0], [4, 1, 0], [5, 0, 0]], float)
    m = fem.Model(nodes)
    m.add_shells(np.array([[0, 1, 4, 3]]), fem.ShellSection(E=E, nu=NU, t=T, rho=1.0), tag="a")
    m.add_shells(np.array([[1, 2, 5, 4]]), fem.ShellSection(E=E, nu=NU, t=T, rho=1.0), tag="b")
    m.add_beams(np.array([[2, 6]]), fem.BeamSection(E=1, G=1, A=1, Iy=1, Iz=1, J=1, rho=1))
    avg = m.nodal_average(np.array([1.0, 5.0]))
    assert avg[[0, 3]] == pytest.approx([1.0, 1.0])
    assert avg[[1, 4]] == pytest.approx([(1 * 1.0 + 3 * 5.0) / 4] * 2, rel=1e-14)
    assert avg[[2, 5]] == pytest.approx([5.0, 5.0]) and np.isnan(avg[6])
    only_a = m.nodal_average(np.array([1.0, 5.0]), tags="a")
    assert only_a[1] == 1.0 and np.isnan(only_a[2])
    batch = m.nodal_average(np.arange(3 * 2 * 9, dtype=float).reshape(3, 2, 3, 3))  # (k, ne, 3, 3)
    assert batch.shape == (3, 7, 3, 3)
    square = np.arange(2 * 2 * 9, dtype=float).reshape(2, 2, 3, 3)  # k == ne: say which
    assert np.array_equal(m.nodal_average(square, axis=1)[1], m.nodal_average(square[1]), equal_nan=True)


# ------------------------------------------------------------------ bad input


def test_bad_input_raises_input_error_naming_field_value_and_choices(warped):
    from tivbi.errors import InputError

    m, u = warped
    fem = _fem()
    with pytest.raises(InputError, match=r"surface = 'middle'.*'top', 'mid', 'bottom'"):
        m.shell_stress(u, "middle")
    with pytest.raises(InputError, match=r"component = 'von_mises'.*'sxx'"):
        m.stress_rows([0], "top", "von_mises")
    with pytest.raises(InputError, match=r"at = 'nodes'.*'centre', 'gauss'"):
        m.shell_resultants(u, at="nodes")
    with pytest.raises(InputError, match=r"u: shape \(\d+, 5\).*\(\d+, 6\)"):
        m.shell_stress(u[:, :5])
    with pytest.raises(InputError, match=r"u: shape \(2, 3\)"):
        m.beam_forces(np.zeros((2, 3)))
    bad = u.copy()
    bad[0, 0] = np.nan
    with pytest.raises(InputError, match=r"u: shape \(0, \d+, 6\) holds no displacement field"):
        m.shell_stress(np.zeros((0, len(m.nodes), 6)))
    with pytest.raises(InputError, match=r"u: contains non-finite"):
        m.shell_resultants(bad)
    with pytest.raises(InputError, match=r"elements: shell element id 99 outside 0\.\.11"):
        m.stress_rows([0, 99], "top", "sxx")
    shells_only = _shell_model(*sp.macneal_patch()[:2])
    with pytest.raises(InputError, match=r"beam_forces: the model has no beams"):
        shells_only.beam_forces(np.zeros((8, 6)))
    with pytest.raises(InputError, match=r"truss_forces: the model has no trusses"):
        shells_only.truss_forces(np.zeros((8, 6)))
    beam_only = fem.Model(np.array([[0.0, 0, 0], [1.0, 0, 0]]))
    beam_only.add_beams(np.array([[0, 1]]), fem.BeamSection(E=1, G=1, A=1, Iy=1, Iz=1, J=1, rho=1))
    with pytest.raises(InputError, match=r"shell_stress: the model has no shells"):
        beam_only.shell_stress(np.zeros((2, 6)))
    with pytest.raises(InputError, match=r"tags: 'deck' is not a shell tag"):
        m.nodal_average(np.zeros(len(m.shells)), tags="deck")
