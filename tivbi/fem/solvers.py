"""Sparse direct factorisations of symmetric positive definite matrices, behind
one interface (:class:`Factor`), and the eigen solver built on them.

Backends, fastest first (:func:`backend_names` lists those installed here):

* ``pardiso``: Intel MKL PARDISO (through the ``pypardiso`` package, which ships
  MKL's ``mkl_rt``; x86-64 only), supernodal Cholesky of the upper triangle
  (matrix type 2), METIS nested-dissection ordering, two-level parallel
  factorisation. Each :class:`PardisoFactor` owns its own PARDISO handle and frees
  the factor (phase -1) when it is garbage collected. Timings against SuperLU on
  the paper girder: benchmarks/results/dense_solvers.md.
* ``superlu``: SciPy's SuperLU in symmetric mode (always there; the fallback).

``TIVBI_SOLVER`` or the ``backend`` argument picks one; an unknown name is an
InputError listing the accepted ones. ``TIVBI_THREADS`` (if set) caps the threads
MKL uses in each PARDISO call (studies run one thread per worker).
"""

from __future__ import annotations

import ctypes
import os
import time
import weakref
from typing import Protocol

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tivbi import backend
from tivbi.errors import InputError, ResourceError, SingularModelError


class Factor(Protocol):
    """A factorisation of a symmetric positive definite matrix A (n x n)."""

    backend: str
    n: int

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """A^-1 rhs for rhs (n,) or (n, k)."""

    @property
    def entries(self) -> int:
        """Stored entries of the factor (its memory is about 12 bytes each)."""


def _singular(detail: str) -> SingularModelError:
    return SingularModelError(
        f"stiffness matrix is singular ({detail}): a mechanism is free; check supports and connectivity"
    )


# ---- SuperLU ------------------------------------------------------------------------
class SuperLUFactor:
    """SuperLU in symmetric mode (minimum degree on A + A^T, diagonal pivots). On the
    paper girder at 23 k DOF that is 6.6 M factor entries and 0.4 s, against 34 M and
    5.8 s with SuperLU's default COLAMD and partial pivoting."""

    backend = "superlu"

    def __init__(self, a: sp.spmatrix):
        self.n = a.shape[0]
        try:
            self._lu = spla.splu(
                sp.csc_matrix(a, dtype=float),
                permc_spec="MMD_AT_PLUS_A",
                diag_pivot_thresh=0.0,
                options=dict(SymmetricMode=True),
            )
        except RuntimeError as exc:
            raise _singular(str(exc)) from exc
        # A pivot that is not positive means A is not positive definite (a mechanism
        # whose pivot rounding left negative): the Cholesky backends stop there too.
        u = self._lu.U  # a copy: read what is needed and drop it
        d = u.diagonal()
        self._u_nnz = int(u.nnz)
        del u
        if not np.all(d > 0.0):
            raise _singular(f"pivot {d[~(d > 0.0)][0]:.3g} is not positive")
        self._entries: int | None = None

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self._lu.solve(np.asarray(rhs, dtype=float))

    @property
    def entries(self) -> int:
        if self._entries is None:
            self._entries = int(self._lu.L.nnz) + self._u_nnz
        return self._entries


# ---- PARDISO (MKL) ------------------------------------------------------------------------
_MKL: dict = {}


def _mkl():
    """(pardiso function, mkl_rt library) or None where MKL cannot be loaded.
    ``pypardiso`` only finds the library here; the calls below are our own, so that
    each factor keeps its handle and its 0-based index arrays (pypardiso copies and
    1-bases the matrix indices and compares or hashes the whole matrix on every solve)."""
    if "lib" not in _MKL:
        _MKL["lib"] = None
        try:
            from pypardiso import PyPardisoSolver

            lib = PyPardisoSolver().libmkl
            vp = ctypes.c_void_p
            fn = ctypes.CFUNCTYPE(None, *([vp] * 16))(("pardiso", lib))
            local = lib.MKL_Set_Num_Threads_Local
            local.argtypes, local.restype = [ctypes.c_int], ctypes.c_int
            _MKL["lib"] = (fn, lib)
            # MKL's OpenMP threads spin 200 ms after each call by default and then
            # fight NumPy's BLAS threads in the dense work between solves (block
            # Lanczos, time stepping): 2-4 x slower on 2 cores. Sleep at once instead,
            # unless the user chose otherwise.
            if "KMP_BLOCKTIME" not in os.environ:
                os.environ["KMP_BLOCKTIME"] = "0"
                try:
                    omp = ctypes.CDLL(os.path.join(os.path.dirname(lib._name), "libiomp5.so"))
                    omp.kmp_set_blocktime.argtypes = [ctypes.c_int]
                    _MKL["blocktime"] = omp.kmp_set_blocktime
                except (OSError, AttributeError):
                    pass
        except Exception:  # no pypardiso, no MKL (aarch64), an old MKL: not offered
            pass
    return _MKL["lib"]


_PARDISO_ERRORS = {
    -1: "input inconsistent",
    -2: "not enough memory",
    -3: "reordering problem",
    -4: "zero or negative pivot",
    -5: "unclassified internal error",
    -6: "reordering failed",
    -7: "diagonal matrix is singular",
    -8: "32-bit integer overflow",
    -9: "not enough memory for OOC",
    -10: "error opening OOC files",
    -11: "read/write error with OOC files",
    -12: "pardiso_64 needed",
}


def _threads() -> int:
    """TIVBI_THREADS as an int, 0 where unset (MKL's own default)."""
    return backend.threads() or 0


def upper_csr(a: sp.spmatrix) -> sp.csr_matrix:
    """Upper triangle (with the diagonal) of ``a`` as a CSR matrix with sorted int32
    indices, without the COO copies of ``sp.triu`` (lean at 1 M DOF); ``a`` itself
    where it is that already (no copy)."""
    a = a.tocsr() if sp.issparse(a) else sp.csr_matrix(a)
    if not a.has_sorted_indices:
        a = a.copy()
        a.sort_indices()
    n = a.shape[0]
    counts = np.diff(a.indptr)
    rows = np.repeat(np.arange(n, dtype=np.int32), counts)
    keep = a.indices >= rows
    del rows
    if keep.all() and a.indices.dtype == np.int32 and a.indptr.dtype == np.int32 and a.data.dtype == np.float64:
        return a
    kept = np.add.reduceat(keep, a.indptr[:-1]) if n else np.zeros(0, dtype=np.int64)
    kept[counts == 0] = 0  # reduceat of an empty row reads the next row's first entry
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(kept, out=indptr[1:])
    return sp.csr_matrix(
        (np.ascontiguousarray(a.data[keep], dtype=np.float64), a.indices[keep].astype(np.int32), indptr), shape=a.shape
    )


def symmetric_from_upper(upper: sp.csr_matrix) -> sp.csr_matrix:
    """The symmetric matrix U + U^T - diag(U) of its upper triangle U (CSR)."""
    return sp.csr_matrix(upper + upper.T - sp.diags(upper.diagonal()))


def _release(fn, pt: np.ndarray, n: int, iparm: np.ndarray) -> None:
    """PARDISO phase -1: free all memory of the handle ``pt``."""
    if not pt.any():
        return
    i32 = lambda v: ctypes.byref(ctypes.c_int32(v))  # noqa: E731
    dummy_i = np.zeros(2, dtype=np.int32)
    dummy_d = np.zeros(2)
    err = ctypes.c_int32(0)
    fn(
        pt.ctypes.data,
        i32(1),
        i32(1),
        i32(2),
        i32(-1),
        i32(n),
        dummy_d.ctypes.data,
        dummy_i.ctypes.data,
        dummy_i.ctypes.data,
        dummy_i.ctypes.data,
        i32(1),
        iparm.ctypes.data,
        i32(0),
        dummy_d.ctypes.data,
        dummy_d.ctypes.data,
        ctypes.byref(err),
    )
    pt[:] = 0


#: columns per PARDISO call for a row-major block of right-hand sides (64 is within
#: 10 % of the best time per column at 1 M DOF; memory 2 n x 64 x 8 bytes)
SOLVE_PANEL = 64

#: right-hand-side counts that PARDISO (the MKL wheel here, 2 threads) solves more slowly in
#: one call than one by one: on the paper girder 2 RHS take 0.335 s against 2 x 0.104 s
#: at 355 k DOF and 0.665 s against 2 x 0.307 s at 1.26 M DOF (4 RHS: 0.17 and 0.71 s)
SLOW_NRHS = (2, 3)


#: what a factor passes PARDISO for A's values and columns once it is factorised
_NO_MATRIX = np.zeros(1)
_NO_COLUMNS = np.zeros(1, dtype=np.int32)


class PardisoFactor:
    """MKL PARDISO Cholesky (real SPD, matrix type 2) of the upper triangle of A,
    nested-dissection (METIS) ordering; factorised once (phase 12), solved many
    times (phase 33, multi-RHS in one call). Owns its PARDISO handle; the factor is
    freed (phase -1) when this object is garbage collected or :meth:`free` is called."""

    backend = "pardiso"
    MTYPE = 2

    def __init__(
        self,
        a: sp.spmatrix,
        iparm: dict[int, int] | None = None,
        schur_dofs: np.ndarray | None = None,
        partial_dofs: np.ndarray | None = None,
    ):
        lib = _mkl()
        if lib is None:
            raise InputError("solver = 'pardiso' is not available here (pypardiso / MKL not installed)")
        self._fn, self._lib = lib
        self.n = int(a.shape[0])
        u = upper_csr(a)
        if u.nnz >= 2**31:
            raise ResourceError(f"PARDISO: {u.nnz} upper-triangle entries exceed its 32-bit indices (n = {self.n})")
        diag = u.diagonal()
        if not np.all(diag > 0.0):
            bad = int(np.flatnonzero(~(diag > 0.0))[0])
            raise _singular(f"diagonal entry {bad} is {diag[bad]:.3g}")
        self._a, self._ia, self._ja = u.data, u.indptr, u.indices
        self._pt = np.zeros(64, dtype=np.int64)
        self._iparm = np.zeros(64, dtype=np.int32)
        ip = self._iparm
        ip[0] = 1  # iparm(1): our settings, not the defaults
        ip[1] = 2  # iparm(2): METIS nested dissection
        ip[7] = 0  # iparm(8): no iterative refinement (Cholesky of SPD)
        ip[17] = -1  # iparm(18): report the factor's nonzeros
        ip[23] = 1  # iparm(24): two-level parallel factorisation (2 x faster at 1 M DOF)
        ip[26] = 0  # iparm(27): no matrix checker
        ip[34] = 1  # iparm(35): 0-based indices
        for i, v in (iparm or {}).items():  # PARDISO's 1-based numbering (tuning, tests)
            ip[i - 1] = v
        self._perm = np.zeros(1, dtype=np.int32)
        self._schur = None
        if schur_dofs is not None:  # iparm(36) = 1: their Schur complement, dense, into x
            self._perm = np.zeros(self.n, dtype=np.int32)
            self._perm[schur_dofs] = 1
            self._schur = np.zeros((len(schur_dofs), len(schur_dofs)))
        #: the DOFs (sorted) of the partial solves (iparm 31), None without
        self.partial_dofs = None
        if partial_dofs is not None:  # marked in perm, which PARDISO then orders last
            self.partial_dofs = np.unique(np.asarray(partial_dofs, dtype=np.int64))
            self._perm = np.zeros(self.n, dtype=np.int32)
            self._perm[self.partial_dofs] = 1
        self._finalizer = weakref.finalize(self, _release, self._fn, self._pt, self.n, ip)
        t0 = time.perf_counter()
        self._call(11, np.zeros(1), np.zeros(1), 1)  # ordering and symbolic factorisation
        t1 = time.perf_counter()
        x = self._schur if self._schur is not None else np.zeros(1)
        self._call(22, np.zeros(self.n), x, 1)  # numerical factorisation
        ip[30] = 0  # iparm(31) marks the analysis; each partial solve sets its own mode
        # The solves (phases 33, 331, 333) of a Cholesky factor without iterative
        # refinement read the factor only, not A (a test solves after A is freed):
        # holding no reference to A's values and columns lets the caller free them
        # while the factor lives (0.4 GiB at 1.26 M DOF).
        self._a, self._ja = _NO_MATRIX, _NO_COLUMNS
        #: seconds of the ordering (phase 11) and numerical (phase 22) factorisation
        self.timings = {"analysis_s": t1 - t0, "numerical_s": time.perf_counter() - t1}
        self._entries = int(ip[17])
        #: PARDISO's peak memory (KB): analysis, and factor + solve (iparm 15, 16 + 17)
        self.memory_kb = {"analysis": int(ip[14]), "factor_solve": int(ip[15]) + int(ip[16])}

    def _call(self, phase: int, b: np.ndarray, x: np.ndarray, nrhs: int) -> None:
        i32 = lambda v: ctypes.byref(ctypes.c_int32(v))  # noqa: E731
        err = ctypes.c_int32(0)
        threads = _threads()
        prev = self._lib.MKL_Set_Num_Threads_Local(threads) if threads else None
        if "blocktime" in _MKL:  # per calling thread: set it where the solves are called
            _MKL["blocktime"](0)
        try:
            self._fn(
                self._pt.ctypes.data,
                i32(1),
                i32(1),
                i32(self.MTYPE),
                i32(phase),
                i32(self.n),
                self._a.ctypes.data,
                self._ia.ctypes.data,
                self._ja.ctypes.data,
                self._perm.ctypes.data,
                i32(nrhs),
                self._iparm.ctypes.data,
                i32(0),
                b.ctypes.data,
                x.ctypes.data,
                ctypes.byref(err),
            )
        finally:
            if prev is not None:
                self._lib.MKL_Set_Num_Threads_Local(prev)
        code = err.value
        if code == 0:
            return
        what = _PARDISO_ERRORS.get(code, "unknown error")
        if code in (-4, -7):
            raise _singular(f"PARDISO error {code}: {what} at equation {int(self._iparm[29])}")
        if code in (-2, -9):
            raise ResourceError(f"PARDISO error {code}: {what} (n = {self.n})")
        raise RuntimeError(f"PARDISO error {code}: {what} (phase {phase}, n = {self.n})")

    @classmethod
    def partial(cls, a: sp.spmatrix, dofs: np.ndarray) -> PardisoFactor:
        """The factorisation of ``a`` set up for partial solves on ``dofs`` (iparm 31:
        PARDISO orders them last, so that a right-hand side that lives on them only, or
        a solution wanted on them only, touches the last block of the factor):
        :meth:`forward`, :meth:`backward` and :meth:`solve_at` besides :meth:`solve`."""
        return cls(a, iparm={31: 3}, partial_dofs=dofs)

    @property
    def schur(self) -> np.ndarray:
        """The Schur complement A_SS - A_SI A_II^-1 A_IS (dense) on the ``schur_dofs``
        given (in increasing DOF order)."""
        if self._schur is None:
            raise RuntimeError("PARDISO factor has no Schur block (made without schur_dofs)")
        return self._schur

    def forward(self, rhs: np.ndarray, sparse: bool = False) -> np.ndarray:
        """Forward substitution L^-1 rhs (phase 331) of rhs (n,); ``sparse``: rhs is zero
        off :attr:`partial_dofs` (then only the factor's last block is read)."""
        return self._partial(331, 2 if sparse else 0, rhs)

    def backward(self, y: np.ndarray, selected: bool = False) -> np.ndarray:
        """Backward substitution L^-T y (phase 333): A^-1 rhs from y = forward(rhs);
        ``selected``: only the entries at :attr:`partial_dofs` are computed (the others
        are not meaningful), from the factor's last block."""
        return self._partial(333, 3 if selected else 0, y)

    def solve_at(self, rhs: np.ndarray) -> np.ndarray:
        """(A^-1 rhs) at :attr:`partial_dofs` (len(dofs), k) for right-hand sides (n, k)
        that are zero off them (phase 33, iparm 31 = 1: the last block only)."""
        b = np.asfortranarray(rhs, dtype=np.float64)
        x = np.zeros_like(b, order="F")
        self._partial(33, 1, b, x)
        return x[self.partial_dofs]

    def _partial(self, phase: int, mode: int, b: np.ndarray, x: np.ndarray | None = None) -> np.ndarray:
        if self.partial_dofs is None:
            raise RuntimeError("PARDISO partial solves need a factor made by PardisoFactor.partial")
        b = np.ascontiguousarray(b, dtype=np.float64) if x is None else b
        if b.shape[0] != self.n or (x is None and b.ndim != 1):
            raise ValueError(f"vector shape {b.shape} does not match the factor ({self.n},)")
        out = np.zeros(self.n) if x is None else x
        self._iparm[30] = mode
        try:
            self._call(phase, b, out, 1 if b.ndim == 1 else b.shape[1])
        finally:
            self._iparm[30] = 0
        return out

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        b = np.asarray(rhs, dtype=np.float64)
        if b.ndim == 1:
            b = np.ascontiguousarray(b)
        if b.shape[:1] != (self.n,) or b.ndim > 2:
            raise ValueError(f"rhs shape {b.shape} does not match the factor ({self.n}, k)")
        if not self._pt.any():
            raise RuntimeError("PARDISO factor was freed")
        nrhs = 1 if b.ndim == 1 else b.shape[1]
        if nrhs == 0:
            return np.zeros(b.shape)
        if nrhs in SLOW_NRHS:  # one column at a time is faster (see SLOW_NRHS)
            return np.stack([self.solve(np.ascontiguousarray(b[:, j])) for j in range(nrhs)], axis=1)
        if b.ndim == 1 or b.flags.f_contiguous:  # PARDISO's layout: column-major n x nrhs
            x = np.empty_like(b, order="F")
            self._call(33, b, x, nrhs)
            return x
        # a row-major block: solve it in column-major panels, so that memory is the
        # result plus two n x SOLVE_PANEL buffers, not two more copies of the block
        out = np.empty(b.shape)
        for j in range(0, nrhs, SOLVE_PANEL):
            bj = np.asfortranarray(b[:, j : j + SOLVE_PANEL])
            xj = np.empty_like(bj, order="F")
            self._call(33, bj, xj, bj.shape[1])
            out[:, j : j + bj.shape[1]] = xj
        return out

    @property
    def entries(self) -> int:
        return self._entries

    def free(self) -> None:
        """Free the factor now (it is freed anyway when this object is collected)."""
        self._finalizer()


# ---- registry ---------------------------------------------------------------------------
#: every backend tivbi knows, fastest first; ``available`` says whether it is installed
_ALL = {
    "pardiso": (PardisoFactor, lambda: _mkl() is not None),
    "superlu": (SuperLUFactor, lambda: True),
}


def backend_names() -> tuple[str, ...]:
    """Backends that can be asked for here (installed), fastest first."""
    return tuple(name for name, (_, available) in _ALL.items() if available())


def default_backend() -> str:
    """``TIVBI_SOLVER`` if set, else the first (fastest) installed backend."""
    return os.environ.get("TIVBI_SOLVER", "").strip() or backend_names()[0]


def check_backend(name: str) -> str:
    """``name`` if it is an installed backend, else an InputError listing them."""
    names = backend_names()
    if name not in names:
        extra = " (known but not installed here)" if name in _ALL else ""
        raise InputError(f"solver = {name!r}{extra} (TIVBI_SOLVER or analysis.solver): accepted {', '.join(names)}")
    return name


def factorize(a: sp.spmatrix, backend: str | None = None) -> Factor:
    """Factorise the SPD matrix ``a`` with ``backend`` (default :func:`default_backend`).
    A singular matrix raises SingularModelError."""
    return _ALL[check_backend(backend or default_backend())][0](a)


def pardiso_inverse_block(a: sp.spmatrix, dofs: np.ndarray) -> np.ndarray:
    """(A^-1)[dofs][:, dofs] for the SPD matrix ``a`` (or its upper triangle) as the
    inverse of PARDISO's Schur complement of A on ``dofs`` (iparm 36): one
    factorisation with ``dofs`` ordered last, on a handle freed on return, no solves.
    On the paper girder at 1.26 M DOF and its 2,196 wheel-path DOFs: 23 s against
    17 s + 234 s for a factorisation and the chunked solves, and a lower peak
    (benchmarks/results/dense_solvers.md)."""
    dofs = np.asarray(dofs, dtype=np.int64)
    n = a.shape[0]
    uniq, pos = np.unique(dofs, return_inverse=True)
    if len(uniq) == 0:
        return np.zeros((0, 0))
    if uniq[0] < 0 or uniq[-1] >= n:
        raise InputError(f"inverse_block: DOF numbers must lie in 0..{n - 1}")
    # iparm(24) = 0: the two-level factorisation does not do Schur complements
    fac = PardisoFactor(a, iparm={24: 0, 36: 1}, schur_dofs=uniq)
    schur = fac.schur
    fac.free()
    inv = np.linalg.inv(0.5 * (schur + schur.T))  # rows in increasing DOF order
    inv = 0.5 * (inv + inv.T)
    return inv if len(uniq) == len(dofs) and np.all(np.diff(dofs) > 0) else inv[np.ix_(pos, pos)]


def inverse_block(factor: Factor, dofs: np.ndarray, chunk: int = 64) -> np.ndarray:
    """(A^-1)[dofs][:, dofs] (|S|, |S|), symmetric, by multi-RHS solves of ``chunk``
    unit columns with ``factor`` (memory n x chunk x 8 bytes per buffer); with the
    matrix at hand and PARDISO, :func:`pardiso_inverse_block` makes it without solves."""
    dofs = np.asarray(dofs, dtype=np.int64)
    n = factor.n
    out = np.zeros((len(dofs), len(dofs)))
    for start in range(0, len(dofs), chunk):
        cols = dofs[start : start + chunk]
        rhs = np.zeros((n, len(cols)), order="F")
        rhs[cols, np.arange(len(cols))] = 1.0
        out[:, start : start + len(cols)] = factor.solve(rhs)[dofs]
    return 0.5 * (out + out.T)


def solve_checked(factor: Factor, a: sp.spmatrix, f: np.ndarray) -> np.ndarray:
    """Solve A u = f and check the residual (catches near-singular mechanisms)."""
    u = factor.solve(f)
    scale = np.linalg.norm(f)
    resid = np.linalg.norm(a @ u - f)
    if not np.all(np.isfinite(u)) or (scale > 0 and resid > 1e-6 * scale):
        raise SingularModelError(
            f"static solution is not reliable (relative residual {resid / max(scale, 1e-300):.2e}): "
            "the stiffness is (nearly) singular; check supports and connectivity"
        )
    return u


#: ARPACK's relative tolerance on the Ritz estimates in lowest_modes: frequencies
#: agree with tol = 0 (machine precision) to ~1e-14, with 15 % fewer solves
ARPACK_TOL = 1e-10

#: block size of the default eigen-solver (``method="lanczos"``): a Krylov space from
#: one vector holds one vector of each eigenspace, so a single-vector Lanczos with full
#: reorthogonalisation misses the second mode of a double eigenvalue (a square
#: plate's); blocks find up to this many equal modes (symmetric structures' pairs).
#: Four, as PARDISO solves four right-hand sides in about 2.5 single solves (0.81 s
#: against 0.32 s at 1.26 M DOF here, see SLOW_NRHS): 20 modes of the paper girder
#: take 100 right-hand sides in 25 blocks, against 76 in 38 blocks of two
LANCZOS_BLOCK = 4

#: basis vectors of the default eigen-solver beyond the modes wanted: the basis is the
#: solver's memory (n (count + this + block) 8 bytes)
LANCZOS_EXTRA = 20

#: the share of a column's squared M-norm that one Gram-Schmidt pass against the whole
#: basis must leave for block_lanczos not to repeat it (Daniel, Gragg, Kaufman and
#: Stewart 1976: 1/sqrt 2 of the norm)
DGKS_KEPT = 0.5

#: rows per block where a basis is combined in place (Ritz vectors; temporary 8 x k x this bytes)
ROW_BLOCK = 65536

METHODS = ("lanczos", "block", "arpack")


def lowest_modes(m_free: sp.spmatrix, count: int, factor: Factor, *, method: str = "lanczos"):
    """Lowest ``count`` eigenpairs of K x = w^2 M x by shift-invert Lanczos (shift 0;
    K enters through ``factor``, its factorisation, only: any other shift would need a
    factorisation of its own; ``m_free`` a matrix or operator):
    :func:`block_lanczos` with blocks of LANCZOS_BLOCK vectors and ``count +
    LANCZOS_EXTRA`` basis vectors (``method="lanczos"``, the default: the least
    memory), the same with blocks of 8 (``"block"``) or ARPACK (``"arpack"``: fixed
    v0, tol ARPACK_TOL; SciPy's extraction holds its basis, a copy and the vectors
    at once: 1.4 x the peak above the factor at 1.26 M DOF).
    The Lanczos methods fall back to ARPACK on a breakdown.

    Returns (frequencies in Hz, mass-normalised vectors (count, nfree)); signs fixed
    so the largest entry of each vector is positive (deterministic).
    """
    nfree = factor.n
    if not 1 <= count < nfree:
        raise InputError(f"modes: k = {count!r} must be between 1 and {nfree - 1} (free DOFs - 1)")
    if method not in METHODS:
        raise InputError(f"modes: method = {method!r}: accepted {', '.join(METHODS)}")
    lam = rows = None
    # The dense work between solves is on tall thin blocks (memory bound): OpenBLAS's
    # threads gain nothing there and, spinning against MKL's, cost 2-10 x on 2 cores.
    with backend.single_threaded_blas():
        if method == "lanczos":  # (None, None) where the basis would not fit: ARPACK
            lam, rows = block_lanczos(m_free, count, factor, block=LANCZOS_BLOCK, basis=count + LANCZOS_EXTRA)
        elif method == "block":
            lam, rows = block_lanczos(m_free, count, factor)
        if lam is None:
            lam, vec = arpack_modes(m_free, count, factor, tol=ARPACK_TOL)
            rows = np.ascontiguousarray(vec.T)
            del vec
        return _normalised(lam, rows, m_free)


def _normalised(lam: np.ndarray, rows: np.ndarray, m_free: sp.spmatrix):
    """Sorted (Hz, vectors (count, n)) from eigenvalues and vectors as rows (count, n),
    which are mass-normalised in place, largest entry positive: of entries within
    1e-6 of the largest magnitude (mirror images in a symmetric structure), the
    first, so that the sign does not hang on rounding."""
    for v in rows:
        v /= np.sqrt(v @ (m_free @ v))
        mag = np.abs(v)
        v *= np.sign(v[np.argmax(mag >= (1.0 - 1e-6) * mag.max())])
    order = np.argsort(lam)
    if np.any(order != np.arange(len(lam))):
        rows = rows[order]
    freqs = np.sqrt(np.clip(lam[order], 0.0, None)) / (2.0 * np.pi)
    return freqs, rows


def arpack_modes(m_free: sp.spmatrix, count: int, factor: Factor, tol: float = 0.0):
    """(eigenvalues w^2, vectors (n, count)) by ARPACK shift-invert (shift 0), fixed v0,
    a basis of ``arpack_basis(count)`` vectors."""
    nfree = factor.n
    op = spla.LinearOperator((nfree, nfree), matvec=factor.solve, dtype=float)
    v0 = np.cos(np.arange(nfree) * 0.7) + 1.5
    ncv = arpack_basis(count, nfree)
    # in shift-invert mode eigsh reads of A its shape and type only: K^-1 stands for it
    return spla.eigsh(op, k=count, M=m_free, sigma=0.0, which="LM", OPinv=op, v0=v0, tol=tol, ncv=ncv)


def arpack_basis(count: int, nfree: int) -> int:
    """ARPACK's basis size (vectors of nfree entries) for ``count`` modes: count + 10,
    at least 20 (SciPy's default is 2 count + 1: for 20 modes on the paper girder at
    355 k DOF, 30 vectors take 62 solves and 41 take 64, so 11 fewer vectors cost
    nothing and save 0.1 GiB at 1.26 M DOF)."""
    return min(nfree - 1, max(20, count + 10))


def block_lanczos(
    m_free: sp.spmatrix,
    count: int,
    factor: Factor,
    block: int | None = None,
    basis: int | None = None,
    tol: float = 1e-7,
    max_solves: int = 400,
    stats: dict | None = None,
):
    """Lowest ``count`` eigenpairs of K x = lam M x by block Lanczos on T = K^-1 M
    (self-adjoint in the M inner product), with full M-reorthogonalisation and thick
    restarts (keeping the best count + 2 block Ritz vectors, at most half-way
    between count and the basis); ``factor`` = K's factorisation.

    Each step solves one block of ``block`` right-hand sides (default 8, count / 4
    above 32 modes) and orthogonalises its image in the M inner product by classical
    Gram-Schmidt: once against the blocks the three-term recurrence couples it to
    (the previous block and its own; every kept vector after a restart), which
    removes nearly all of it, then once against the whole basis, a second time only
    for a column that this pass cancelled to below 1/sqrt 2 of its M-norm (Daniel,
    Gragg, Kaufman and Stewart's criterion): about two passes over the basis a step
    instead of four, three M products a step (the basis's are not kept). The basis
    holds at most ``basis`` + ``block`` vectors (default 2 count + 3 block): that is
    the memory, n (basis + block) 8 bytes; the updates run in row blocks of
    ROW_BLOCK (no n x block temporaries) and the eigenvectors are made in the
    basis's first rows in place. Converged when every wanted Ritz pair has
    ||T x - theta x||_M <= tol theta: the eigenvalue error is then about tol^2
    (frequencies to ~1e-14 at the default 1e-7), the vectors' about tol / (relative
    gap). The start block is fixed (seeded): deterministic.

    Returns (lam (count,) ascending, vectors as rows (count, n)), or (None, None)
    after a breakdown (the block lost rank) or ``max_solves`` blocks without
    convergence. ``stats`` (a dict), if given, receives counts and seconds.
    """
    start = time.perf_counter()
    n = m_free.shape[0]
    p = int(block or max(8, count // 4))
    mmax = max(int(basis or 2 * count + 2 * p), count + 2 * p)
    if mmax + p > n:
        return None, None
    # the basis as columns of a column-major view of one flat buffer, so that its
    # first ``count`` columns, the eigenvectors at the end, are the buffer's start
    buffer = np.empty((mmax + p) * n)
    q = buffer.reshape(mmax + p, n).T
    h = np.zeros((mmax + p, mmax + p))  # Q^T M T Q, block Hessenberg
    w = np.random.default_rng(20240605).standard_normal((n, p))
    w, m_last, _ = _m_orthonormal(w, m_free @ w)  # m_last: M times the newest block
    if w is None:
        return None, None
    q[:, :p] = w
    nk, nb, lo = 0, p, 0  # columns whose T image is in h; of the basis; first one coupled to the newest block
    solve_s = 0.0
    solves = passes = 0
    while solves < max_solves:
        t0 = time.perf_counter()
        b = np.asfortranarray(m_last)  # PARDISO's layout: the solve makes no copy of its own
        del m_last
        w = factor.solve(b)  # T q_block = K^-1 (M q_block)
        del b
        w = np.ascontiguousarray(w)
        solve_s += time.perf_counter() - t0
        solves += 1
        coef = np.zeros((nb, p))
        coef[lo:] = _project_out(q, lo, nb, w, m_free @ w)
        for _ in range(2):  # the whole basis; again for the columns it cancelled (DGKS)
            mw = m_free @ w
            before = np.einsum("ij,ij->j", w, mw)
            c = _project_out(q, 0, nb, w, mw)
            coef += c
            passes += 1
            if np.all(before - np.sum(c**2, axis=0) >= DGKS_KEPT * before):
                break
        del mw
        h[:nb, nk:nb] = coef
        scale = float(np.sqrt(np.max(np.sum(coef**2, axis=0))))  # M-norm of T q projected on Q
        w, m_last, r = _m_orthonormal(w, m_free @ w, scale)
        if w is None:
            return None, None
        q[:, nb : nb + p] = w
        del w  # (the basis holds it: one n x block array less in the next solve)
        h[nb : nb + p, nk:nb] = r
        lo, nk, nb = nk, nb, nb + p
        theta, y = np.linalg.eigh(0.5 * (h[:nk, :nk] + h[:nk, :nk].T))
        theta, y = theta[::-1], y[:, ::-1]  # largest theta = lowest lam first
        if nk >= count:
            resid = np.linalg.norm(h[nk:nb, :nk] @ y[:, :count], axis=0) / np.abs(theta[:count])
            if stats is not None:
                stats.update(
                    solves=solves,
                    rhs=solves * p,
                    basis=nb,
                    block=p,
                    full_passes=passes,
                    max_resid=float(resid.max()),
                    total_s=time.perf_counter() - start,
                    solve_s=solve_s,
                )
            if np.all(theta[:count] > 0) and np.all(resid <= tol):
                _combine_in_place(q, nk, y[:, :count])
                del q
                buffer.resize(count * n, refcheck=False)  # the eigenvectors; the rest is freed
                return 1.0 / theta[:count], buffer.reshape(count, n)
        if nb + p > mmax:  # thick restart: keep the best Ritz vectors and the last block
            # two blocks of spare Ritz vectors (25 blocks, not 26 with one, at 1.26 M DOF)
            keep = min(nk - p, count + 2 * p, (nk + count) // 2)
            _combine_in_place(q, nk, y[:, :keep])
            q[:, keep : keep + p] = q[:, nk:nb]
            coupling = h[nk:nb, :nk] @ y[:, :keep]
            h[:] = 0.0
            h[:keep, :keep] = np.diag(theta[:keep])
            h[keep : keep + p, :keep] = coupling
            lo, nk, nb = 0, keep, keep + p  # the last block couples to every kept vector
    return None, None


def _project_out(q: np.ndarray, first: int, end: int, w: np.ndarray, mw: np.ndarray) -> np.ndarray:
    """One classical Gram-Schmidt pass: c = Q^T (M w) for the basis columns
    q[:, first:end], then w -= Q c in place (row block by row block); returns c."""
    c = q[:, first:end].T @ mw
    for r in range(0, w.shape[0], ROW_BLOCK):
        w[r : r + ROW_BLOCK] -= q[r : r + ROW_BLOCK, first:end] @ c
    return c


def _combine_in_place(q: np.ndarray, ncols: int, y: np.ndarray) -> None:
    """q[:, :k] = q[:, :ncols] @ y (y (ncols, k), k <= ncols) row block by row block:
    each block's rows depend on themselves only, so no n x k temporary is made."""
    k = y.shape[1]
    for r in range(0, q.shape[0], ROW_BLOCK):
        q[r : r + ROW_BLOCK, :k] = q[r : r + ROW_BLOCK, :ncols] @ y


def _m_orthonormal(w: np.ndarray, mw: np.ndarray, scale: float | None = None):
    """M-orthonormalise the block ``w`` (``mw`` = M w) by Cholesky QR, twice (the
    second pass on the transformed M w, no new product), both in place and in row
    blocks (the second Gram matrix summed while the first transform is applied: three
    sweeps over w and M w): (Q, M Q, R) with Q^T M Q = I and w = Q R. (None, None,
    None) where w has (numerically) lost rank (a pivot of R below 1e-13 of ``scale``,
    the size of w before its projection, or of R)."""
    g = w.T @ mw
    r_total = np.eye(w.shape[1])
    for it in range(2):
        try:
            r = np.linalg.cholesky(0.5 * (g + g.T)).T
        except np.linalg.LinAlgError:
            return None, None, None
        d = np.abs(np.diag(r))
        if it == 0 and d.min() <= 1e-13 * max(scale or 0.0, d.max()):
            return None, None, None
        r_inv = sla.solve_triangular(r, np.eye(len(r)))
        g = np.zeros_like(g)
        for b in range(0, w.shape[0], ROW_BLOCK):
            wb = w[b : b + ROW_BLOCK] = w[b : b + ROW_BLOCK] @ r_inv
            mwb = mw[b : b + ROW_BLOCK] = mw[b : b + ROW_BLOCK] @ r_inv
            if it == 0:
                g += wb.T @ mwb
        r_total = r @ r_total
    return w, mw, r_total
