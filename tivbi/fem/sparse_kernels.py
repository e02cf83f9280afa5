"""A CSR sparse matrix times a vector or a block of vectors in Taichi, parallel over rows: SciPy's product
runs on one thread, and in a time loop whose other work is memory bound a second
core nearly halves it (benchmarks/results/implicit_step.md).

Deterministic: each row is summed by one thread in the stored order, so the result
does not depend on the thread count (and equals SciPy's to rounding only)."""

import numpy as np
import scipy.sparse as sp
import taichi as ti

from tivbi import backend


@backend.kernel
def _csr_matvec(
    indptr: ti.types.ndarray(dtype=ti.i32, ndim=1),
    indices: ti.types.ndarray(dtype=ti.i32, ndim=1),
    data: ti.types.ndarray(dtype=ti.f64, ndim=1),
    x: ti.types.ndarray(dtype=ti.f64, ndim=1),
    y: ti.types.ndarray(dtype=ti.f64, ndim=1),
):
    for i in range(y.shape[0]):
        acc = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            acc += data[k] * x[indices[k]]
        y[i] = acc


@backend.kernel
def _csr_matmat(
    indptr: ti.types.ndarray(dtype=ti.i32, ndim=1),
    indices: ti.types.ndarray(dtype=ti.i32, ndim=1),
    data: ti.types.ndarray(dtype=ti.f64, ndim=1),
    x: ti.types.ndarray(dtype=ti.f64, ndim=2),
    y: ti.types.ndarray(dtype=ti.f64, ndim=2),
):
    """y = A x for a block x (n, k): a kernel of its own, as a vector through it takes
    1.2 x _csr_matvec's time (9.2 against 7.7 ms for M at 1.26 M DOF)."""
    for i in range(y.shape[0]):
        for c in range(x.shape[1]):  # the row's entries stay in cache for its columns
            acc = 0.0
            for k in range(indptr[i], indptr[i + 1]):
                acc += data[k] * x[indices[k], c]
            y[i, c] = acc


class ParallelCSR:
    """``a @ x`` for vectors x (n,) and blocks x (n, k) by the Taichi kernels above;
    the matrix's arrays are kept (int32 row pointers and column indices: below 2^31
    entries, f64 values). ``matvec`` and ``dtype`` make it a SciPy operator too
    (``scipy.sparse.linalg.aslinearoperator``)."""

    dtype = np.dtype(np.float64)

    def __init__(self, a: sp.spmatrix):
        backend.ensure()
        a = sp.csr_matrix(a)
        if a.nnz >= 2**31:
            raise ValueError(f"ParallelCSR: {a.nnz} entries exceed 32-bit indices")
        self.shape = a.shape
        self._indptr = np.ascontiguousarray(a.indptr, dtype=np.int32)
        self._indices = np.ascontiguousarray(a.indices, dtype=np.int32)
        self._data = np.ascontiguousarray(a.data, dtype=np.float64)

    def __matmul__(self, x: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.shape[:1] != (self.shape[1],) or x.ndim > 2:
            raise ValueError(f"ParallelCSR: vector shape {x.shape} does not match the matrix {self.shape}")
        y = np.empty((self.shape[0],) + x.shape[1:])
        if x.ndim == 1:
            _csr_matvec(self._indptr, self._indices, self._data, x, y)
        elif x.shape[1]:
            _csr_matmat(self._indptr, self._indices, self._data, x, y)
        return y

    def matvec(self, x: np.ndarray) -> np.ndarray:
        """a @ x for x (n,) or (n, 1), as SciPy's operators take it."""
        x = np.asarray(x)
        return (self @ x.ravel()).reshape(self.shape[0], *x.shape[1:])


#: entries from which :func:`for_products` takes the Taichi kernel: below, SciPy's
#: one-thread product is faster (in a time loop at 0.7 M entries 0.3 ms against 1 ms:
#: the launch and the threads' wake-up cost more than the second core gains)
PARALLEL_MIN_NNZ = 2_000_000


def for_products(a: sp.spmatrix):
    """``a`` in the form whose ``@ x`` is fastest here: :class:`ParallelCSR` from
    PARALLEL_MIN_NNZ entries, else the SciPy matrix itself."""
    return ParallelCSR(a) if a.nnz >= PARALLEL_MIN_NNZ else a
