"""Element and assembly checks: symmetry, rigid-body modes, patch tests,
matrix-free operator, determinism, singular-model errors and mass totals."""

from __future__ import annotations

import re

import numpy as np
import pytest
import shell_problems as sp

from tivbi.fem.assembly import BlockPattern

E, NU = 1.0e6, 0.25


def _fem():
    from tivbi import fem

    return fem


def _shell_model(nodes, quads, t=0.1, E=E, nu=NU, rho=1.0):
    fem = _fem()
    m = fem.Model(np.asarray(nodes, dtype=float))
    m.add_shells(np.asarray(quads, dtype=np.int64), fem.ShellSection(E=E, nu=nu, t=t, rho=rho))
    return m


def _dense(A):
    return A.toarray() if hasattr(A, "toarray") else np.asarray(A)


# ------------------------------------------------------------------ mixed model

#: plate 2.0 x 1.5 on a 4 x 3 grid, interior nodes moved in-plane and lifted
#: out of plane (warped quads), two shell sections, beam stiffeners along two
#: node lines, trusses on diagonals between shell nodes
MIXED = dict(
    shell_a=dict(E=2.1e11, nu=0.3, t=0.02, rho=7850.0),
    shell_b=dict(E=3.45e10, nu=0.2, t=0.05, rho=2410.0),
    beam=dict(E=2.1e11, G=8.1e10, A=4.0e-3, Iy=2.0e-5, Iz=8.0e-6, J=1.0e-6, rho=7850.0),
    truss=dict(E=1.95e11, A=1.4e-4, rho=7850.0),
)


def _mixed_geometry(flat=False, seed=7):
    nx, ny = 4, 3
    s, t, quads, i, j = sp.grid(nx, ny)
    rng = np.random.default_rng(seed)
    interior = (i > 0) & (i < nx) & (j > 0) & (j < ny)
    s = s + np.where(interior, rng.uniform(-0.25, 0.25, s.shape) / nx, 0.0)
    t = t + np.where(interior, rng.uniform(-0.25, 0.25, t.shape) / ny, 0.0)
    z = np.zeros_like(s) if flat else np.where(interior, rng.uniform(-0.05, 0.05, s.shape), 0.0)
    nodes = np.column_stack([2.0 * s, 1.5 * t, z])
    beams = np.array(
        [[sp.node_id(nx, a, 0), sp.node_id(nx, a + 1, 0)] for a in range(nx)]
        + [[sp.node_id(nx, 2, b), sp.node_id(nx, 2, b + 1)] for b in range(ny)],
        dtype=np.int64,
    )
    trusses = np.array(
        [
            [sp.node_id(nx, 0, 0), sp.node_id(nx, 1, 1)],
            [sp.node_id(nx, 3, 1), sp.node_id(nx, 4, 3)],
            [sp.node_id(nx, 0, 3), sp.node_id(nx, 2, 0)],
        ],
        dtype=np.int64,
    )
    half = len(quads) // 2
    return nodes, quads[:half], quads[half:], beams, trusses


def _mixed_model(flat=False):
    fem = _fem()
    nodes, qa, qb, beams, trusses = _mixed_geometry(flat)
    m = fem.Model(nodes)
    m.add_shells(qa, fem.ShellSection(**MIXED["shell_a"]))
    m.add_shells(qb, fem.ShellSection(**MIXED["shell_b"]))
    m.add_beams(beams, fem.BeamSection(**MIXED["beam"]), up=(0, 0, 1))
    m.add_trusses(trusses, fem.TrussSection(**MIXED["truss"]))
    return m


def test_mixed_model_geometry_helpers():
    nodes, qa, qb, beams, trusses = _mixed_geometry()
    assert len(qa) + len(qb) == 12 and beams.shape == (7, 2) and trusses.shape == (3, 2)
    beam_len = np.linalg.norm(nodes[beams[:, 1]] - nodes[beams[:, 0]], axis=1)
    assert beam_len.sum() == pytest.approx(2.0 + 1.5, rel=0.05)


# --------------------------------------------------------------------- symmetry


@pytest.mark.parametrize("lumped", [False, True])
def test_stiffness_and_mass_symmetric_to_1e_13_on_mixed_warped_model(lumped):
    m = _mixed_model()
    n = 6 * len(m.nodes)
    K = m.stiffness()
    M = m.mass(lumped=lumped)
    assert K.shape == (n, n) and M.shape == (n, n)
    K, M = _dense(K), _dense(M)
    assert np.all(np.isfinite(K)) and np.all(np.isfinite(M))
    assert np.abs(K - K.T).max() <= 1e-13 * np.abs(K).max()
    assert np.abs(M - M.T).max() <= 1e-13 * np.abs(M).max()
    # stiffness diagonal is positive on every DOF touched by a shell
    assert np.diag(K).min() > 0.0


# ------------------------------------------------------------ rigid-body modes

SINGLE_FLAT = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.1, 0.9, 0.0], [-0.1, 1.0, 0.0]])
SINGLE_WARPED = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.1, 0.9, 0.15], [-0.1, 1.0, 0.0]])


def _zero_energy_check(nodes, quads, t):
    m = _shell_model(nodes, quads, t=t)
    K = _dense(m.stiffness())
    K = 0.5 * (K + K.T)
    ev = np.linalg.eigvalsh(K)
    scale = ev.max()
    n_zero = int(np.sum(np.abs(ev) <= 1e-10 * scale))
    # the 6 rigid-body motions (3 translations, 3 rotations) lie in the null space
    rb = sp.rigid_body_modes(nodes).reshape(6, -1).T
    residual = np.abs(K @ rb).max() / (np.abs(K).max() * np.abs(rb).max())
    return n_zero, ev[:8] / scale, residual


@pytest.mark.parametrize("nodes", [SINGLE_FLAT, SINGLE_WARPED], ids=["flat", "warped"])
def test_free_single_shell_element_has_exactly_6_zero_energy_modes(nodes):
    n_zero, ev, residual = _zero_energy_check(nodes, np.array([[0, 1, 2, 3]]), t=0.1)
    print(f"\n[element] free element: eigenvalues 1-8 / max {np.array2string(ev, precision=2)}")
    assert n_zero == 6
    assert ev[6] >= 1e-8  # no near-mechanism either
    assert residual <= 1e-12


def test_free_curved_cylinder_patch_4x4_has_exactly_6_zero_energy_modes():
    nodes, quads = sp.cylinder_patch(4)
    n_zero, ev, residual = _zero_energy_check(nodes, quads, t=0.05)
    print(f"\n[element] free 4x4 cylinder patch: eigenvalues 1-8 / max {np.array2string(ev, precision=2)}")
    assert n_zero == 6
    assert ev[6] >= 1e-8
    assert residual <= 1e-12


# ------------------------------------------------------------------ patch tests

Q3D = sp.rotation_matrix([1.0, 2.0, 3.0], 0.7)


def _patch_solve(rotate, field):
    """Prescribe an exact field on the 4 boundary nodes of the MacNeal–Harder
    patch, solve for the 4 interior nodes (all 6 DOFs) with the partitioned
    unconstrained K, return (computed, exact) interior values."""
    nodes, quads, boundary, interior = sp.macneal_patch(rotate)
    Q = np.eye(3) if rotate is None else rotate
    local = nodes @ Q  # local plane coordinates (x, y, 0)
    x, y = local[:, 0], local[:, 1]
    U = np.zeros((len(nodes), 6))
    if field == "membrane":
        # constant strain with a rigid rotation: u = H x, drilling = (v,x - u,y)/2
        H = 1e-3 * np.array([[1.0, 0.4], [0.8, -0.5]])
        omega = 0.5 * (H[1, 0] - H[0, 1])
        u_loc = np.column_stack([local[:, :2] @ H.T, np.zeros(len(x))])
        r_loc = np.tile([0.0, 0.0, omega], (len(x), 1))
    else:
        # constant curvature: w = a x^2 + b y^2 + c x y; rx = w,y, ry = -w,x
        a, b, c = 1e-3 * np.array([1.0, -0.6, 0.8])
        w = a * x**2 + b * y**2 + c * x * y
        u_loc = np.column_stack([0 * w, 0 * w, w])
        r_loc = np.column_stack([2 * b * y + c * x, -(2 * a * x + c * y), 0 * w])
    U[:, :3] = u_loc @ Q.T
    U[:, 3:] = r_loc @ Q.T
    m = _shell_model(nodes, quads, t=0.01)
    K = _dense(m.stiffness())
    free = np.zeros((len(nodes), 6), dtype=bool)
    free[interior] = True
    f = free.ravel()
    u = U.ravel()
    uf = np.linalg.solve(K[np.ix_(f, f)], -K[np.ix_(f, ~f)] @ u[~f])
    return uf.reshape(-1, 6), U[interior], U


@pytest.mark.parametrize("rotate", [None, Q3D], ids=["xy_plane", "rotated_3d"])
def test_membrane_patch_constant_strain_interior_exact_to_1e_10(rotate):
    got, exact, U = _patch_solve(rotate, "membrane")
    err_u = np.abs(got[:, :3] - exact[:, :3]).max() / np.abs(U[:, :3]).max()
    err_r = np.abs(got[:, 3:] - exact[:, 3:]).max() / np.abs(U[:, 3:]).max()
    print(f"\n[patch] membrane: rel. error translations {err_u:.2e}, rotations {err_r:.2e}")
    assert err_u <= 1e-10
    assert err_r <= 1e-10  # drilling rotation = the membrane's rigid rotation


@pytest.mark.parametrize("rotate", [None, Q3D], ids=["xy_plane", "rotated_3d"])
def test_bending_patch_constant_curvature_interior_w_and_rotations_exact_to_1e_10(rotate):
    got, exact, U = _patch_solve(rotate, "bending")
    err_u = np.abs(got[:, :3] - exact[:, :3]).max() / np.abs(U[:, :3]).max()
    err_r = np.abs(got[:, 3:] - exact[:, 3:]).max() / np.abs(U[:, 3:]).max()
    print(f"\n[patch] bending: rel. error w {err_u:.2e}, rotations {err_r:.2e}")
    assert err_u <= 1e-10
    assert err_r <= 1e-10


# ------------------------------------------------------- operator, determinism


def test_matrix_free_apply_stiffness_equals_assembled_K_times_u_to_1e_12():
    m = _mixed_model()
    n = len(m.nodes)
    u = np.random.default_rng(3).standard_normal((n, 6))
    K = m.stiffness()
    ref = (K @ u.ravel()).reshape(n, 6)
    y = np.asarray(m.apply_stiffness(u))
    assert y.shape == (n, 6)
    rel = np.abs(y - ref).max() / np.abs(ref).max()
    print(f"\n[operator] |K_mf u - K u|_max / |K u|_max = {rel:.2e}")
    assert rel <= 1e-12


@pytest.mark.parametrize("lumped", [False, True], ids=["consistent", "lumped"])
def test_matrix_free_apply_mass_equals_assembled_M_times_u_to_1e_12(lumped):
    m = _mixed_model()
    n = len(m.nodes)
    u = np.random.default_rng(4).standard_normal((n, 6))
    ref = (m.mass(lumped=lumped) @ u.ravel()).reshape(n, 6)
    y = np.asarray(m.apply_mass(u, lumped=lumped))
    assert y.shape == (n, 6)
    rel = np.abs(y - ref).max() / np.abs(ref).max()
    print(f"\n[operator] |M_mf u - M u|_max / |M u|_max = {rel:.2e} (lumped={lumped})")
    assert rel <= 1e-12


@pytest.mark.parametrize("lumped", [False, True], ids=["consistent", "lumped"])
def test_mass_without_block_zeros_equals_block_assembly_of_full_element_matrices_to_1e_15(lumped):
    """Model.mass stores the shells' mass as one scalar pattern per DOF (6 entries a
    node pair): it equals the 6x6-block assembly (BlockPattern) of the same elements'
    full 24 x 24 (and the lines' 12 x 12) matrices to 1e-15 of its largest entry, with
    at most 1/4 of the block assembly's stored entries."""
    m = _mixed_model()
    key = "ML" if lumped else "M"
    mq, dens = m.shell_element_data(key)
    per_dof = np.repeat(dens, 3, axis=1)
    me = (mq[:, :, None, :, None] * (np.eye(6)[None, None] * per_dof[:, None, :, None])[:, :, :, None, :]).reshape(
        len(mq), 24, 24
    )
    lconn = m.line_element_data()[0]
    block = BlockPattern(len(m.nodes), [m.shells.connectivity, lconn]).assemble([me, m.line_element_matrices(key)])
    mass = m.mass(lumped=lumped)
    assert mass.has_canonical_format
    assert abs(mass - block).max() <= 1e-15 * abs(block).max()
    assert mass.nnz <= block.nnz / 4
    if lumped:
        assert mass.nnz == (mass.diagonal() != 0).sum()  # a diagonal, stored as one


def _sparse_parts(A):
    """The arrays that define a SciPy sparse matrix as stored (CSR/CSC/BSR),
    or of its CSR form otherwise."""
    if not hasattr(A, "indptr"):
        A = A.tocsr()
    return [np.asarray(A.data), np.asarray(A.indices), np.asarray(A.indptr)]


def test_two_assemblies_are_bit_identical():
    a, b = _mixed_model(), _mixed_model()
    for get in (lambda m: m.stiffness(), lambda m: m.mass(lumped=False), lambda m: m.mass(lumped=True)):
        A1, A2, A3 = get(a), get(b), get(a)
        p1, p2, p3 = _sparse_parts(A1), _sparse_parts(A2), _sparse_parts(A3)
        for x1, x2, x3 in zip(p1, p2, p3):
            assert np.array_equal(x1, x2)  # two models
            assert np.array_equal(x1, x3)  # same model, assembled again


# ------------------------------------------------------------ singular models


def _plate(nx=4, ny=4):
    s, t, quads, i, j = sp.grid(nx, ny)
    nodes = np.column_stack([2.0 * s, 2.0 * t, np.zeros_like(s)])
    return nodes, quads, i, j


def test_too_few_supports_raises_naming_translation_uz():
    """Edge x = 0 fixed in everything but uz: the plate can still translate
    rigidly along z."""
    nodes, quads, i, j = _plate()
    m = _shell_model(nodes, quads, t=0.02, E=2.1e11, nu=0.3, rho=7850.0)
    m.fix(np.flatnonzero(i == 0), dofs=("ux", "uy", "rx", "ry", "rz"))
    loads = np.zeros((len(nodes), 6))
    loads[-1, 2] = -1.0e3
    with pytest.raises(ValueError, match=r"(?i)rigid[- ]body") as info:
        m.solve_static(loads)
    msg = str(info.value)
    print(f"\n[singular] {msg}")
    assert re.search(r"(?i)translation[^.;]*\b(uz|z)\b", msg)


def test_too_few_supports_raises_naming_rotation_about_x():
    """Beam along x with translations fixed at both ends: the rigid rotation
    about the beam's own axis (x) is free."""
    fem = _fem()
    x = np.linspace(0.0, 10.0, 6)
    nodes = np.column_stack([x, 0 * x, 0 * x])
    m = fem.Model(nodes)
    m.add_beams(np.column_stack([np.arange(5), np.arange(1, 6)]), fem.BeamSection(**MIXED["beam"]), up=(0, 0, 1))
    m.fix(np.array([0, 5]), dofs=("ux", "uy", "uz"))
    loads = np.zeros((6, 6))
    loads[2, 2] = -1.0e3
    with pytest.raises(ValueError, match=r"(?i)rigid[- ]body") as info:
        m.solve_static(loads)
    msg = str(info.value)
    print(f"\n[singular] {msg}")
    assert re.search(r"(?i)rotation[^.;]*\b(rx|x)\b", msg)


def test_too_few_supports_raises_in_modes_too():
    nodes, quads, i, j = _plate()
    m = _shell_model(nodes, quads, t=0.02, E=2.1e11, nu=0.3, rho=7850.0)
    m.fix(np.flatnonzero(i == 0), dofs=("ux", "uy", "rx", "ry", "rz"))
    with pytest.raises(ValueError, match=r"(?i)rigid[- ]body"):
        m.modes(3)


def test_singular_model_error_is_exported_value_error():
    fem = _fem()
    assert issubclass(fem.SingularModelError, ValueError)


# ---------------------------------------------------------------------- masses


@pytest.mark.parametrize("lumped", [False, True], ids=["consistent", "lumped"])
def test_mass_translational_totals_equal_rho_t_area_plus_rho_A_L_to_1e_12(lumped):
    nodes, qa, qb, beams, trusses = _mixed_geometry(flat=True)
    m = _mixed_model(flat=True)
    M = m.mass(lumped=lumped)
    sa, sb, b, tr = MIXED["shell_a"], MIXED["shell_b"], MIXED["beam"], MIXED["truss"]
    length = lambda lines: np.linalg.norm(nodes[lines[:, 1]] - nodes[lines[:, 0]], axis=1).sum()
    expected = (
        sa["rho"] * sa["t"] * sp.quad_areas(nodes, qa).sum()
        + sb["rho"] * sb["t"] * sp.quad_areas(nodes, qb).sum()
        + b["rho"] * b["A"] * length(beams)
        + tr["rho"] * tr["A"] * length(trusses)
    )
    n = len(nodes)
    for d in range(3):
        e = np.zeros((n, 6))
        e[:, d] = 1.0
        total = e.ravel() @ (M @ e.ravel())
        assert total == pytest.approx(expected, rel=1e-12)


def test_shell_only_mass_total_equals_rho_t_area_on_curved_mesh_to_1e_6():
    nodes, quads = sp.cylinder_patch(4)
    m = _shell_model(nodes, quads, t=0.05, rho=2.0)
    expected = 2.0 * 0.05 * sp.quad_areas(nodes, quads).sum()
    for lumped in (False, True):
        M = m.mass(lumped=lumped)
        for d in range(3):
            e = np.zeros((len(nodes), 6))
            e[:, d] = 1.0
            assert e.ravel() @ (M @ e.ravel()) == pytest.approx(expected, rel=1e-6)


def test_lumped_mass_is_diagonal_with_positive_rotary_inertia():
    nodes, quads, i, j = _plate()
    t, rho = 0.02, 7850.0
    m = _shell_model(nodes, quads, t=t, E=2.1e11, nu=0.3, rho=rho)
    M = _dense(m.mass(lumped=True))
    off = M - np.diag(np.diag(M))
    assert np.abs(off).max() == 0.0
    diag = np.diag(M).reshape(-1, 6)
    # translations: rho t (tributary area) > 0; rotations: rho t^3/12 (area)
    # or a documented scaling of it - at least a millionth of it, at every node
    corner_area = (2.0 / 4) * (2.0 / 4) / 4
    assert diag[:, :3].min() >= 0.99 * rho * t * corner_area
    assert diag[:, 3:].min() >= 1e-6 * rho * t**3 / 12.0 * corner_area
    print(
        f"\n[mass] lumped rotary inertia per node: min {diag[:, 3:].min():.3e}, "
        f"rho t^3/12 x corner area = {rho * t**3 / 12.0 * corner_area:.3e}"
    )


# ---------------------------------------------------------------------- springs


def test_tip_spring_in_parallel_with_cantilever_beam_matches_closed_form_to_1e_6():
    """20-element cantilever (Euler–Bernoulli static solution is nodally exact)
    with a vertical spring k at the tip: w_tip = P / (3 EI / L^3 + k)."""
    p = sp.straight_beam("cantilever", 20, None)
    m = sp.make_model(p)
    EI, L = sp.BEAM["E"] * sp.BEAM["Iy"], sp.BEAM["L"]
    k = 2.0 * 3.0 * EI / L**3
    m.add_springs(np.array([20]), "uz", k)
    loads = np.zeros((21, 6))
    loads[20, 2] = -1.0e3
    u = m.solve_static(loads)
    expected = -1.0e3 / (3.0 * EI / L**3 + k)
    assert u[20, 2] == pytest.approx(expected, rel=1e-6)


def test_springs_remove_the_free_translation_and_carry_the_whole_load():
    """The plate of the singular-model test, now on vertical springs along the
    supported edge: it solves, and the spring forces balance the load (1e-10)."""
    nodes, quads, i, j = _plate()
    m = _shell_model(nodes, quads, t=0.02, E=2.1e11, nu=0.3, rho=7850.0)
    edge = np.flatnonzero(i == 0)
    m.fix(edge, dofs=("ux", "uy", "rx", "ry", "rz"))
    k = 1.0e7
    m.add_springs(edge, "uz", k)
    loads = np.zeros((len(nodes), 6))
    loads[-1, 2] = -1.0e3
    u = m.solve_static(loads)
    assert np.all(np.isfinite(u))
    reaction = -k * u[edge, 2].sum()
    assert reaction == pytest.approx(1.0e3, rel=1e-10)
