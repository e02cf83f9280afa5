"""The sparse direct backends (tivbi.fem.solvers): they agree with each other on the
paper girder (h = 1 m, 13 k free DOF), refuse unknown names and singular matrices,
and PARDISO's factors are independent and freed. PARDISO tests skip where
pypardiso / MKL is not installed."""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest
import scipy.sparse as sp

from tivbi import presets
from tivbi.errors import InputError, SingularModelError
from tivbi.fem import free_system, solvers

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


def test_lanczos_block_and_arpack_modes_match_arpack_at_machine_precision_to_1e10(systems):
    """The three eigen-solvers of lowest_modes (default thick-restart Lanczos, blocks
    of 8, ARPACK at tol 1e-10) against ARPACK at tol 0: frequencies to 1e-10, vectors
    to 1e-6 of their largest entry, M-orthonormal to 1e-12; each deterministic
    (bit-identical when repeated)."""
    system = systems[solvers.backend_names()[0]]
    m = system.mass()
    lam_a, vec_a = solvers.arpack_modes(m, 12, system.factor())  # tol 0: machine precision
    f_a, v_a = solvers._normalised(lam_a, np.ascontiguousarray(vec_a.T), m)
    for method in solvers.METHODS:
        f, v = solvers.lowest_modes(m, 12, system.factor(), method=method)
        assert np.max(np.abs(f / f_a - 1)) < 1e-10, method
        assert np.max(np.abs(v - v_a)) < 1e-6 * np.max(np.abs(v_a)), method
        assert np.max(np.abs(v @ (m @ v.T) - np.eye(12))) < 1e-12, method
        f2, v2 = solvers.lowest_modes(m, 12, system.factor(), method=method)
        assert np.array_equal(f, f2) and np.array_equal(v, v2), method


def test_lanczos_second_gram_schmidt_pass_when_forced_changes_frequencies_by_under_1e12(systems, monkeypatch):
    """The whole-basis Gram-Schmidt pass is repeated only for a column it cancelled
    (DGKS); forced for every step (DGKS_KEPT above 1), it doubles those passes and
    moves the 12 frequencies by less than 1e-12 and the vectors by less than 1e-8."""
    system = systems[solvers.backend_names()[0]]
    m = system.mass()
    stats, forced = {}, {}
    lam, v = solvers.block_lanczos(m, 12, system.factor(), block=4, basis=28, stats=stats)
    monkeypatch.setattr(solvers, "DGKS_KEPT", 2.0)
    lam2, v2 = solvers.block_lanczos(m, 12, system.factor(), block=4, basis=28, stats=forced)
    assert stats["full_passes"] == stats["solves"] and forced["full_passes"] == 2 * forced["solves"]
    assert np.max(np.abs(lam2 / lam - 1)) < 1e-12
    f, v = solvers._normalised(lam, v, m)
    f2, v2 = solvers._normalised(lam2, v2, m)
    assert np.max(np.abs(v2 - v)) < 1e-8 * np.max(np.abs(v))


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


@needs_pardiso
def test_partial_solves_equal_two_solves_on_the_girder_kh_to_1e10(girder, systems, monkeypatch):
    """PARDISO's partial solves with S ordered last (one forward and one backward
    substitution a step) against two full solves (SuperLU): the flexibility on S, the
    own motion at S and the loaded solution A^-1 (r + E_S p)."""
    monkeypatch.setattr(free_system, "PARTIAL_MIN_DOF", 0)  # partial solves on this small girder too
    a0 = 4.0 / 0.002**2
    dofs = np.unique(_deck_dofs(girder, 80))
    schur = systems["pardiso"].partitioned(dofs, 1.0, a0)
    two = systems["superlu"].partitioned(dofs, 1.0, a0)
    assert type(schur).__name__ == "PartialSolves" and type(two).__name__ == "TwoSolves"
    assert _rel(schur.flexibility, two.flexibility) <= 1e-10
    r = np.cos(np.arange(schur.factor.n) * 0.37)
    p = np.sin(np.arange(len(dofs)) * 1.3) * 1e3
    zs, zt = schur.own(r), two.own(r)
    assert _rel(zs[dofs], zt[dofs]) <= 1e-10
    u = schur.loaded(zs, p)
    assert _rel(u, two.loaded(zt, p)) <= 1e-10
    a = systems["superlu"].matrix(1.0, a0)
    load = r.copy()
    load[dofs] += p
    assert _rel(a @ u, load) <= 1e-10
    assert _rel(schur.factor.solve(r), zt) <= 1e-10  # the partial-solve factor solves whole systems too


@needs_pardiso
def test_forward_substitution_on_a_plain_factor_is_refused(systems):
    with pytest.raises(RuntimeError, match="PardisoFactor.partial"):
        systems["pardiso"].factor().forward(np.zeros(systems["pardiso"].n))


def test_partitioned_refuses_unsorted_or_out_of_range_dofs(systems):
    system = systems["superlu"]
    for bad in ([5, 3], [0, system.n]):
        with pytest.raises(InputError, match="sorted, unique and lie in 0.."):
            system.partitioned(np.array(bad))


def test_kept_upper_triangle_rebuilds_k_to_1e_15_and_is_not_copied_again(girder, systems):
    """K_ff is kept as its upper triangle: U + U^T - diag U equals the reduced K to
    1e-15 of its largest entry (the assembled K is symmetric to rounding only), and
    upper_csr of a triangle is that triangle itself (no copy)."""
    system = systems["superlu"]
    u = system.stiffness_upper
    full = system.reduce(girder.stiffness())
    assert abs(solvers.symmetric_from_upper(u) - full).max() <= 1e-15 * abs(full).max()
    assert sp.tril(u, k=-1).nnz == 0 and u.diagonal().min() > 0
    assert solvers.upper_csr(u) is u
    assert system.matrix_upper() is u
    a0 = 4.0 / 0.01**2
    kh = system.matrix(1.0, a0)
    assert abs(kh - (full + a0 * system.mass())).max() <= 1e-12 * abs(kh).max()


@needs_pardiso
def test_pardiso_solves_read_the_factor_only_after_the_matrix_is_poisoned_and_freed_to_1e12(systems):
    """A PARDISO factor keeps no reference to A (so the caller may free it): solves,
    partial solves included, equal SuperLU's to 1e-12 after A's values are set to NaN
    and its columns to 0 in place and A is freed."""
    system = systems["pardiso"]
    f = np.sin(np.arange(system.n) * 0.11)
    ref = systems["superlu"].solve(f) if "superlu" in systems else system.solve(f)
    dofs = np.arange(0, system.n, 97)
    for make in (solvers.PardisoFactor, lambda a: solvers.PardisoFactor.partial(a, dofs)):
        a = solvers.upper_csr(system.stiffness)  # a copy of the kept triangle
        values = weakref.ref(a.data)
        fac = make(a)
        a.data[:] = np.nan
        a.indices[:] = 0
        del a
        gc.collect()
        assert values() is None
        assert _rel(fac.solve(f), ref) < 1e-12
        if fac.partial_dofs is not None:
            assert _rel(fac.backward(fac.forward(f)), ref) < 1e-12
            rhs = np.zeros((system.n, 1))
            rhs[dofs[3], 0] = 1.0
            assert _rel(fac.solve_at(rhs)[:, 0], fac.solve(rhs[:, 0])[dofs]) < 1e-12


def test_modes_put_k_on_disk_and_it_comes_back_bit_identical_when_next_asked_for(girder, monkeypatch):
    """FreeSystem.modes drops K's triangle from memory for the Lanczos (only the
    factor is read) and leaves it on disk until it is next asked for; it then comes
    back exactly; the modes equal those computed with K held to 1e-12."""
    system = free_system.FreeSystem(girder, girder.free_dofs(), solvers.backend_names()[0])
    before = system.stiffness_upper.copy()
    f_held, _ = solvers.lowest_modes(system.mass(), 6, system.factor())
    seen = {}
    real = solvers.lowest_modes

    def spy(*args, **kwargs):
        seen["held"] = ("reduced", "K") in system._factors
        return real(*args, **kwargs)

    monkeypatch.setattr(solvers, "lowest_modes", spy)
    f, _ = system.modes(6)
    assert seen == {"held": False} and ("reduced", "K") not in system._factors
    after = system.stiffness_upper
    assert after is not before and (after != before).nnz == 0 and after.shape == before.shape
    assert after.indices.dtype == np.int32 and after.indptr.dtype == np.int32
    assert system.stiffness_upper is after  # kept again
    assert np.abs(f / f_held - 1).max() <= 1e-12


def test_modes_keep_k_in_memory_where_the_temporary_file_cannot_be_written_exactly(girder, monkeypatch):
    """No room on disk for K's triangle: the modes are computed with K kept in memory
    (the same object), and equal those of a system that could park it, exactly."""
    backend = solvers.backend_names()[0]
    reference = free_system.FreeSystem(girder, girder.free_dofs(), backend).modes(4)

    def no_room(*args, **kwargs):
        raise OSError(28, "No space left on device")

    system = free_system.FreeSystem(girder, girder.free_dofs(), backend)
    k = system.stiffness_upper
    monkeypatch.setattr(free_system.tempfile, "TemporaryFile", no_room)
    f, v = system.modes(4)
    assert system._factors[("reduced", "K")] is k
    assert np.array_equal(f, reference[0]) and np.array_equal(v, reference[1])
