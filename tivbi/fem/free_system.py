"""The free-DOF system of a model: numbering, reduced K and M, factorisations,
solves, modes and flexibilities. Everything that solves with the model's
matrices (static, modal, implicit, explicit) goes through one FreeSystem, which
keeps what it computes (factorisations per matrix combination, modes per count,
flexibility blocks per DOF set) until the model changes, and, with a store
folder attached (:meth:`FreeSystem.attach_store`), keeps modes and flexibility
blocks on disk for other processes working on the same bridge.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from tivbi import progress
from tivbi.errors import InputError
from tivbi.fem import solvers, sparse_kernels
from tivbi.fem.partitioned import PartialSolves, PartitionedSolve, TwoSolves
from tivbi.resources import memory_limit_bytes

if TYPE_CHECKING:  # typing only: Model builds FreeSystem
    from tivbi.fem.model import Model

#: columns of the multi-RHS solves of a flexibility block (backends without a Schur
#: complement); memory n_free x this x 8 bytes
FLEXIBILITY_CHUNK = 64

#: free DOFs from which :meth:`FreeSystem.partitioned` takes PARDISO's partial solves
#: (benchmarks/results/implicit_step.md: 1.8 x faster a step at 88 k DOF, no faster
#: at 23 k, where four PARDISO calls a step cost more than two)
PARTIAL_MIN_DOF = 50_000


class FreeSystem:
    """Linear algebra on the free DOFs of ``model`` (flat indices ``free``).

    ``index[flat]`` is the free-DOF number of a flat DOF (6 node + dof), -1 where the
    DOF is fixed or inactive. ``backend`` names the sparse direct solver
    (:func:`tivbi.fem.solvers.backend_names`; default ``TIVBI_SOLVER`` or the fastest).
    """

    def __init__(self, model: Model, free: np.ndarray, backend: str | None = None):
        self.model = model
        self.free = free
        self.n = len(free)
        self.n_nodes = model.n_nodes
        self.index = np.full(6 * model.n_nodes, -1, dtype=np.int64)
        self.index[free] = np.arange(self.n)
        self.backend = solvers.check_backend(backend or solvers.default_backend())
        self._factors: dict = {}
        self._modes: dict = {}
        self._flex: dict = {}
        self._omega_max: float | None = None
        self._store: Path | None = None
        self._parked = None  # (file, shape, parts) of K's triangle while it is on disk

    def attach_store(self, folder) -> None:
        """Keep modes and flexibility blocks in ``folder`` too (created if needed): a
        request finds them there before computing, and what is computed is written
        there (atomically). The folder must belong to this model and backend only
        (the caller keys it, e.g. by the bridge's inputs and the code version)."""
        self._store = Path(folder)
        self._store.mkdir(parents=True, exist_ok=True)

    def _stored(self, name: str, compute: Callable[[], dict]) -> dict:
        """Arrays of ``compute()``, read from / written to the store when attached."""
        if self._store is None:
            return compute()
        path = self._store / f"{name}.npz"
        if path.is_file():
            try:
                with np.load(path) as f:
                    return {k: f[k] for k in f.files}
            except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:  # torn or foreign: compute again
                warnings.warn(f"stored {str(path)!r} cannot be read ({exc}); discarded, computing it again")
                path.unlink(missing_ok=True)
        arrays = compute()
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp, path)
        return arrays

    # ---- matrices -------------------------------------------------------------
    def reduce(self, a: sp.spmatrix) -> sp.csr_matrix:
        """Rows and columns of a global matrix at the free DOFs."""
        return sp.csr_matrix(a)[self.free][:, self.free]

    @property
    def stiffness_upper(self) -> sp.csr_matrix:
        """Upper triangle (with the diagonal) of the reduced stiffness K_ff (N/m): the
        form it is kept in (half the memory; PARDISO factorises it without a copy)."""
        return self._reduced("K", self.model.stiffness)

    @property
    def stiffness(self) -> sp.csr_matrix:
        """Reduced stiffness K_ff (N/m), whole: made from :attr:`stiffness_upper` at
        each call (0.8 GB at 1.26 M DOF; the solvers here read the triangle)."""
        return solvers.symmetric_from_upper(self.stiffness_upper)

    def _park_stiffness(self) -> None:
        """Write K's kept triangle to a temporary file and drop it from memory (the
        factors hold no reference to it); :meth:`_reduced` reads it back when it is
        next asked for. The eigen-solution reads K's factor only, so this takes 0.4 GiB
        off its peak at 1.26 M DOF and off what is held after it. Where another
        reference keeps the triangle alive (a caller's), nothing is gained and nothing
        breaks."""
        k = self._factors.pop(("reduced", "K"), None)
        if k is None:
            return
        parts = (k.data, k.indices, k.indptr)
        f = None
        try:
            f = tempfile.TemporaryFile(prefix="tivbi-K-")  # deleted when closed
            for part in parts:
                part.tofile(f)
        except OSError:  # no room for it on disk: it stays in memory
            if f is not None:
                f.close()
            self._factors[("reduced", "K")] = k
            return
        self._parked = (f, k.shape, [(part.dtype, part.size) for part in parts])

    def _unpark_stiffness(self) -> sp.csr_matrix:
        f, shape, parts = self._parked
        self._parked = None
        with f:
            f.seek(0)
            arrays = [np.fromfile(f, dtype=dtype, count=size) for dtype, size in parts]
        return sp.csr_matrix(tuple(arrays), shape=shape, copy=False)

    def mass(self, lumped: bool = False) -> sp.csr_matrix:
        """Reduced mass M_ff (kg, kg m^2), consistent or lumped (0.14 GB consistent at
        1.26 M DOF: 6 entries a node pair, :meth:`Model.mass`)."""
        return self._reduced("ML" if lumped else "M", lambda: self.model.mass(lumped))

    def _reduced(self, key, build: Callable):
        """The reduced K (its upper triangle) or M, kept; the model's full copy is freed
        (K: about 0.8 GB at 1.26 M DOF) once the free DOFs are known."""
        k = ("reduced", key)
        if k not in self._factors and key == "K" and self._parked is not None:
            self._factors[k] = self._unpark_stiffness()
        if k not in self._factors:
            reduced = self.reduce(build())
            self._factors[k] = solvers.upper_csr(reduced) if key == "K" else reduced
            if key != "ML":  # a diagonal: small, and the explicit method reads it
                self.model.drop_assembled(key)
        return self._factors[k]

    def free_mask(self) -> np.ndarray:
        """(n_nodes, 6) float: 1 at free DOFs, 0 elsewhere."""
        mask = np.zeros(6 * self.n_nodes)
        mask[self.free] = 1.0
        return mask.reshape(-1, 6)

    def expand(self, x_free: np.ndarray) -> np.ndarray:
        """Free-DOF vector(s) (..., n_free) -> node arrays (..., n_nodes, 6), zero at fixed DOFs."""
        x_free = np.asarray(x_free)
        out = np.zeros(x_free.shape[:-1] + (6 * self.n_nodes,))
        out[..., self.free] = x_free
        return out.reshape(x_free.shape[:-1] + (self.n_nodes, 6))

    # ---- factorisations and solves -----------------------------------------------
    @staticmethod
    def _factor_key(k_coef: float, m_coef: float, lumped: bool) -> tuple:
        return ("factor", float(k_coef), float(m_coef), bool(lumped) and m_coef != 0.0)

    def factor(self, k_coef: float = 1.0, m_coef: float = 0.0, lumped: bool = False) -> solvers.Factor:
        """Factorisation of k_coef K_ff + m_coef M_ff (kept per combination)."""
        key = self._factor_key(k_coef, m_coef, lumped)
        if key not in self._factors:
            what = "K" if not m_coef else "K + a M"
            with progress.phase(f"factorising {what} ({self.n} free DOF, {self.backend})"):
                self._factors[key] = solvers.factorize(self._for_backend(k_coef, m_coef, lumped), self.backend)
        return self._factors[key]

    def release_factor(self, k_coef: float = 1.0, m_coef: float = 0.0, lumped: bool = False) -> None:
        """Free the factorisation of k_coef K_ff + m_coef M_ff now, if held (a later
        solve makes it again)."""
        factor = self._factors.pop(self._factor_key(k_coef, m_coef, lumped), None)
        if factor is not None and hasattr(factor, "free"):
            factor.free()

    def holds_factor(self, k_coef: float = 1.0, m_coef: float = 0.0, lumped: bool = False) -> bool:
        """Whether the factorisation of k_coef K_ff + m_coef M_ff is held now."""
        return self._factor_key(k_coef, m_coef, lumped) in self._factors

    def matrix(self, k_coef: float = 1.0, m_coef: float = 0.0, lumped: bool = False) -> sp.csr_matrix:
        """k_coef K_ff + m_coef M_ff, whole."""
        return solvers.symmetric_from_upper(self.matrix_upper(k_coef, m_coef, lumped))

    def matrix_upper(self, k_coef: float = 1.0, m_coef: float = 0.0, lumped: bool = False) -> sp.csr_matrix:
        """Upper triangle of k_coef K_ff + m_coef M_ff (:attr:`stiffness_upper` itself,
        not a copy, for 1 and 0)."""
        a = self.stiffness_upper * k_coef if k_coef != 1.0 else self.stiffness_upper
        return solvers.upper_csr(a + m_coef * self.mass(lumped)) if m_coef else a

    def _for_backend(self, k_coef: float, m_coef: float, lumped: bool) -> sp.csr_matrix:
        """The matrix as this backend factorises it: PARDISO the upper triangle, others whole."""
        if self.backend == "pardiso":
            return self.matrix_upper(k_coef, m_coef, lumped)
        return self.matrix(k_coef, m_coef, lumped)

    def factor_entries(self) -> int:
        """Entries of the stiffness factorisation (12 bytes each), computing it if needed."""
        return self.factor().entries

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """K_ff^-1 rhs, rhs (n_free,) or (n_free, k)."""
        return self.factor().solve(rhs)

    def static_solutions(self, rhs: np.ndarray) -> np.ndarray:
        """K_ff^-1 rhs for a few right-hand sides rhs (n_free, k) (influence surfaces),
        kept per rhs and, with a store, on disk."""
        rhs = np.ascontiguousarray(rhs, dtype=float)
        key = ("static", hashlib.sha1(rhs.tobytes() + str(rhs.shape).encode()).hexdigest()[:16])
        if key not in self._factors:
            self._factors[key] = self._stored(f"static-{key[1]}", lambda: {"u": self.solve(rhs)})["u"]
        return self._factors[key]

    def solve_static(self, loads) -> np.ndarray:
        """Displacements (n_nodes, 6) under node loads (n_nodes, 6) (N, N m); residual checked."""
        f = np.asarray(loads, dtype=float).reshape(-1)[self.free]
        return self.expand(solvers.solve_checked(self.factor(), self.stiffness, f))

    # ---- derived data ------------------------------------------------------------
    def modes(self, k: int, lumped: bool = False):
        """Lowest ``k`` frequencies (Hz) and mass-normalised vectors (k, n_free); the same
        arrays for a repeated request."""
        key = (int(k), bool(lumped))
        if key not in self._modes:

            def compute():
                with progress.phase(f"{int(k)} lowest modes ({self.n} free DOF)"):
                    m = sparse_kernels.for_products(self.mass(lumped))  # on both cores
                    factor = self.factor()
                    self._park_stiffness()  # the eigen-solution reads K's factor only
                    f, v = solvers.lowest_modes(m, int(k), factor)
                return {"frequencies_hz": f, "vectors": v}

            arrays = self._stored(f"modes-{int(k)}-{'lumped' if lumped else 'consistent'}", compute)
            self._modes[key] = arrays["frequencies_hz"], arrays["vectors"]
        return self._modes[key]

    def flexibility(
        self, dofs: np.ndarray, k_coef: float = 1.0, m_coef: float = 0.0, lumped: bool = False
    ) -> np.ndarray:
        """(k_coef K + m_coef M)^-1 at the free DOF numbers ``dofs`` (|S|, |S|): with
        PARDISO the inverse of the Schur complement on ``dofs`` (a factorisation of its
        own, freed on return, no solves), else multi-RHS solves in chunks with the
        kept factor; memory O(factor + |S|^2 + n_free x chunk), never n_free x |S|.
        Where a held PARDISO factor of the same matrix and the Schur one would not
        both fit in the memory limit (:mod:`tivbi.resources`), the held one is freed
        first (and made again by the next solve). Kept per DOF set and matrix (and
        in the store)."""
        dofs = np.asarray(dofs, dtype=np.int64)
        if dofs.size and (dofs.min() < 0 or dofs.max() >= self.n):
            raise InputError(f"flexibility: DOF numbers must lie in 0..{self.n - 1}")
        key = (dofs.tobytes(), float(k_coef), float(m_coef), bool(lumped))
        if key not in self._flex:

            def compute():
                if self.backend == "pardiso":
                    self._free_factor_for_schur(self._factor_key(k_coef, m_coef, lumped), len(dofs))
                    a = self.matrix_upper(k_coef, m_coef, lumped)
                    block = lambda: solvers.pardiso_inverse_block(a, dofs)  # noqa: E731
                else:
                    factor = self.factor(k_coef, m_coef, lumped)
                    block = lambda: solvers.inverse_block(factor, dofs, FLEXIBILITY_CHUNK)  # noqa: E731
                with progress.phase(f"flexibility at {len(dofs)} wheel-path and output DOFs ({self.backend})"):
                    return {"flexibility": block()}

            digest = hashlib.sha1(np.asarray([k_coef, m_coef, float(lumped)]).tobytes() + key[0]).hexdigest()[:16]
            self._flex[key] = self._stored(f"flexibility-{digest}", compute)["flexibility"]
        return self._flex[key]

    def partitioned(
        self, dofs: np.ndarray, k_coef: float = 1.0, m_coef: float = 0.0, lumped: bool = False
    ) -> PartitionedSolve:
        """Solves with A = k_coef K + m_coef M and loads at the free DOF numbers
        ``dofs`` (sorted, unique) in two stages (:mod:`tivbi.fem.partitioned`): with
        PARDISO from PARTIAL_MIN_DOF free DOFs one factorisation with ``dofs`` ordered
        last for partial solves (each coupled step costs one solve; A's plain factor
        is not made), else the kept factor of A and :meth:`flexibility` (two solves a
        step). Kept per DOF set and matrix."""
        dofs = np.asarray(dofs, dtype=np.int64)
        if dofs.size and (dofs.min() < 0 or dofs.max() >= self.n or np.any(np.diff(dofs) <= 0)):
            raise InputError(f"partitioned: DOF numbers must be sorted, unique and lie in 0..{self.n - 1}")
        key = ("partitioned", dofs.tobytes()) + self._factor_key(k_coef, m_coef, lumped)[1:]
        if key not in self._factors:
            if self.backend == "pardiso" and dofs.size and self.n >= PARTIAL_MIN_DOF:
                what = "K" if not m_coef else "K + a M"
                with progress.phase(f"factorising {what} for partial solves on {len(dofs)} DOF ({self.n} free DOF)"):
                    factor = solvers.PardisoFactor.partial(self.matrix_upper(k_coef, m_coef, lumped), dofs)
                with progress.phase(f"flexibility at {len(dofs)} wheel-path DOFs (partial solves)"):
                    self._factors[key] = PartialSolves(factor)
            else:
                flex = self.flexibility(dofs, k_coef, m_coef, lumped)
                self._factors[key] = TwoSolves(self.factor(k_coef, m_coef, lumped), dofs, flex)
        return self._factors[key]

    def _free_factor_for_schur(self, key: tuple, n_schur: int) -> None:
        """Free the held factor ``key`` if a second one of its size (12 bytes an entry)
        and the dense Schur block and its inverse would pass the memory limit."""
        held = self._factors.get(key)
        if held is not None and 12.0 * held.entries + 3 * 8.0 * n_schur**2 > memory_limit_bytes():
            progress.note(f"freeing the held factor ({12.0 * held.entries / 2**30:.1f} GiB) for the Schur complement")
            self.release_factor(*key[1:])

    def max_frequency_rad_s(self, iterations: int = 80) -> float:
        """Largest eigenvalue of M_lumped^-1 K (rad/s) by power iteration with the
        matrix-free K (from below); computed once."""
        if self._omega_max is None:
            minv = self.inverse_lumped_mass()
            op = self.model.stiffness_operator()
            x = np.random.default_rng(12345).standard_normal((self.n_nodes, 6)) * self.free_mask()
            lam = 0.0
            for _ in range(iterations):
                y = minv * op.apply(x)
                lam_new = float(np.vdot(x, y) / np.vdot(x, x))
                x = y / np.abs(y).max()
                converged = abs(lam_new - lam) < 1e-6 * abs(lam_new)
                lam = lam_new
                if converged:
                    break
            self._omega_max = float(np.sqrt(max(lam, 0.0)))
        return self._omega_max

    def lumped_mass_diagonal(self) -> np.ndarray:
        """(n_nodes, 6) lumped mass at the free DOFs (zero elsewhere), kg and kg m^2."""
        return self.model.mass(lumped=True).diagonal().reshape(-1, 6) * self.free_mask()

    def inverse_lumped_mass(self) -> np.ndarray:
        """(n_nodes, 6) 1 / lumped mass at the free DOFs (zero elsewhere)."""
        m = self.lumped_mass_diagonal()
        free = self.free_mask() > 0
        bad = np.argwhere(free & ~(m > 0))
        if len(bad):
            node, dof = bad[0]
            raise InputError(f"explicit: node {node} DOF {dof} is free but has no lumped mass (rho = 0?)")
        return np.where(free, 1.0 / np.where(free, m, 1.0), 0.0)
