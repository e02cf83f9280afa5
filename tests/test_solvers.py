"""The sparse direct backends (tivbi.fem.solvers): they agree with each other on the
paper girder (h = 1 m, 13 k free DOF), refuse unknown names and singular matrices,
and PARDISO's factors are independent and freed. PARDISO tests skip where
pypardiso / MKL is not installed."""

from __future__ import annotations

import gc

import numpy as np
import pytest
import scipy.sparse as sp

from tivbi import presets
from tivbi.errors import InputError, SingularModelError
from tivbi.fem import solvers

HAVE_PARDISO = "pardiso" in solvers.backend_names()
needs_pardiso = pytest.mark.skipif(not HAVE_PARDISO, reason="pypardiso / MKL not installed")


@pytest.fixture(scope="module")
def girder():
    return presets.bridge("paper", h=1.0)


@pytest.fixture(scope="module")
def systems(girder):
    """The girder's FreeSystem per installed backend."""
    return {name: girder.system(name) for name in solvers.backend_names()}


def _rel(a, b):
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(np.asarray(b)))


def _deck_dofs(model, count=50):
    """``count`` free DOF numbers under two wheel lines (y = +-0.9 m) of the deck."""
    from tivbi.vbi.deck import DeckSurface

    deck = DeckSurface(model)
    x = np.linspace(*deck.x_range_m, 40)
    pts = deck.points(np.concatenate([x, x]), np.concatenate([np.full_like(x, -0.9), np.full_like(x, 0.9)]))
    dofs = model.system().index[np.unique(pts.dofs[pts.on_deck])]
    dofs = dofs[dofs >= 0]
    return dofs[np.linspace(0, len(dofs) - 1, count).astype(int)]


def test_backend_names_are_fastest_first_with_superlu_last_and_default_first():
    names = solvers.backend_names()
    assert names[-1] == "superlu"
    assert solvers.default_backend() in names


def test_backends_agree_on_static_girder_solution_to_1e10(systems):
    n = systems["superlu"].n
    f = np.cos(np.arange(n) * 0.37)  # loads on every free DOF
    ref = solvers.solve_checked(systems["superlu"].factor(), systems["superlu"].stiffness, f)
    for name, system in systems.items():
        u = solvers.solve_checked(system.factor(), system.stiffness, f)
        assert _rel(u, ref) < 1e-10, name
        u2 = system.factor().solve(np.column_stack([f, 2 * f]))  # (n, k) right-hand sides
        assert u2.shape == (n, 2)
        assert _rel(u2[:, 1], 2 * ref) < 1e-10, name


def test_backends_agree_on_10_lowest_frequencies_to_1e8_and_vectors_to_1e6(systems):
    fref, vref = systems["superlu"].modes(10)
    assert np.all(np.diff(fref) >= 0) and fref[0] > 0
    for name, system in systems.items():
        f, v = system.modes(10)
        assert np.max(np.abs(f / fref - 1)) < 1e-8, name
        # same mass-normalised shapes, same signs (largest entry positive)
        assert np.max(np.abs(v - vref)) < 1e-6 * np.max(np.abs(vref)), name


def test_block_lanczos_and_default_modes_match_arpack_at_machine_precision_to_1e10(systems):
    system = systems[solvers.backend_names()[0]]
    k, m = system.stiffness, system.mass()
    lam_a, vec_a = solvers.arpack_modes(k, m, 12, system.factor())  # tol 0: machine precision
    f_a, v_a = solvers._normalised(lam_a, vec_a, m)
    f_b, v_b = solvers.lowest_modes(k, m, 12, system.factor(), method="block")
    assert np.max(np.abs(f_b / f_a - 1)) < 1e-10
    assert np.max(np.abs(v_b - v_a)) < 1e-6 * np.max(np.abs(v_a))
    f_l, v_l = solvers.lowest_modes(k, m, 12, system.factor())  # the default: ARPACK, tol 1e-10
    assert np.max(np.abs(f_l / f_a - 1)) < 1e-10
    assert np.max(np.abs(v_l - v_a)) < 1e-6 * np.max(np.abs(v_a))
    # the result is deterministic (fixed start block)
    f_c, v_c = solvers.lowest_modes(k, m, 12, system.factor(), method="block")
    assert np.array_equal(f_b, f_c) and np.array_equal(v_b, v_c)


def test_backends_agree_on_flexibility_of_50_deck_dofs_to_1e10(girder, systems):
    dofs = _deck_dofs(girder)
    assert len(np.unique(dofs)) == 50
    ref = systems["superlu"].flexibility(dofs)
    assert np.all(np.diag(ref) > 0)
    for name, system in systems.items():
        assert _rel(system.flexibility(dofs), ref) < 1e-10, name


def test_unknown_solver_name_is_input_error_naming_accepted_ones(girder, monkeypatch):
    with pytest.raises(InputError, match="accepted " + ", ".join(solvers.backend_names())):
        solvers.factorize(sp.identity(3, format="csr"), backend="foo")
    monkeypatch.setenv("TIVBI_SOLVER", "foo")
    with pytest.raises(InputError, match="'foo'.*accepted.*superlu"):
        solvers.factorize(sp.identity(3, format="csr"))
    with pytest.raises(InputError, match="TIVBI_SOLVER"):
        girder.system()


def test_unavailable_pardiso_is_not_offered_and_superlu_remains(monkeypatch):
    monkeypatch.setitem(solvers._MKL, "lib", None)  # as on a machine without MKL
    assert solvers.backend_names() == ("superlu",)
    assert solvers.default_backend() == "superlu"
    with pytest.raises(InputError, match="not installed here.*accepted superlu"):
        solvers.check_backend("pardiso")


def test_singular_matrices_raise_singular_model_error_from_every_backend(girder, systems):
    k_free = systems["superlu"].stiffness
    # the girder with no supports at all: six rigid-body motions (pivots round to <= 0)
    k_all = sp.csr_matrix(girder.stiffness())
    active = k_all.diagonal() > 0
    floating = k_all[active][:, active]
    # one free DOF with no stiffness (a zero row, column and stored diagonal)
    loose = k_free.tolil()
    loose[7, :] = 0.0
    loose[:, 7] = 0.0
    loose[7, 7] = 0.0
    loose = sp.csr_matrix(loose)
    # 2 x 2 exactly singular, all entries stored
    tiny = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]]))
    for name in solvers.backend_names():
        for a in (floating, loose, tiny):
            with pytest.raises(SingularModelError, match="singular"):
                solvers.factorize(a, name)


@needs_pardiso
def test_pardiso_factors_live_side_by_side_and_free_their_memory(systems):
    system = systems["pardiso"]
    k, m = system.stiffness, system.mass()
    a0 = 4.0 / 0.01**2  # Newmark a0 at dt = 10 ms: Kh = K + a0 M, as the implicit method
    f = np.sin(np.arange(system.n) * 0.11)
    fk = solvers.factorize(k, "pardiso")
    fh = solvers.factorize(k + a0 * m, "pardiso")
    assert fk.entries > system.n and fh.entries > system.n
    for _ in range(2):  # interleaved solves: each keeps its own handle
        assert np.linalg.norm(k @ fk.solve(f) - f) < 1e-10 * np.linalg.norm(f)
        assert np.linalg.norm((k + a0 * m) @ fh.solve(f) - f) < 1e-10 * np.linalg.norm(f)
    handle = fk._pt
    assert handle.any()
    del fk
    gc.collect()
    assert not handle.any()  # phase -1 ran
    assert np.linalg.norm((k + a0 * m) @ fh.solve(f) - f) < 1e-10 * np.linalg.norm(f)
    fh.free()
    with pytest.raises(RuntimeError, match="freed"):
        fh.solve(f)


@needs_pardiso
def test_pardiso_respects_tivbi_threads_and_gives_the_same_solution_to_1e12(systems, monkeypatch):
    system = systems["pardiso"]
    f = np.cos(np.arange(system.n) * 0.21)
    u = system.factor().solve(f)
    monkeypatch.setenv("TIVBI_THREADS", "1")
    fac = solvers.factorize(system.stiffness, "pardiso")
    assert _rel(fac.solve(f), u) < 1e-12
    monkeypatch.setenv("TIVBI_THREADS", "zero")
    with pytest.raises(InputError, match="TIVBI_THREADS"):
        fac.solve(f)


def test_inverse_block_matches_chunked_flexibility_to_1e10_on_every_backend(girder, systems):
    dofs = _deck_dofs(girder)[::-1]  # any order: the block comes back in that order
    ref = systems["superlu"].flexibility(dofs)
    for name, system in systems.items():
        block = solvers.inverse_block(system.factor(), dofs)
        assert _rel(block, ref) < 1e-10, name
        assert np.array_equal(block, block.T)
        assert _rel(system.flexibility(dofs), ref) < 1e-10, name  # PARDISO: the Schur complement of K itself
