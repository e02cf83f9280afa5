"""Assembly of element matrices into global sparse matrices.

:class:`BlockPattern` (the stiffness): a 6x6-block (BSR) sparsity pattern computed
once from the connectivities (NumPy, vectorised); each global block is the sum of
its element contributions gathered in a fixed order by a Taichi kernel: no float
atomics, so results are bit-identical run to run. :func:`assemble_isotropic` (the
shells' mass, the same on each DOF of a node) stores 6 entries a node pair instead
of 36; :func:`assemble_elements` sums a few dense element matrices (the lines').
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import taichi as ti

from tivbi import backend


@backend.kernel
def _gather_blocks(
    ke: ti.types.ndarray(dtype=ti.f64, ndim=3),
    order: ti.types.ndarray(dtype=ti.i32, ndim=1),
    starts: ti.types.ndarray(dtype=ti.i32, ndim=1),
    nen: ti.i32,
    data: ti.types.ndarray(dtype=ti.f64, ndim=3),
):
    for k in range(data.shape[0]):
        for c in range(starts[k], starts[k + 1]):
            f = order[c]
            e = f // (nen * nen)
            r = f % (nen * nen)
            a = r // nen
            b = r % nen
            for i in ti.static(range(6)):
                for j in ti.static(range(6)):
                    data[k, i, j] += ke[e, 6 * a + i, 6 * b + j]


@dataclass(frozen=True)
class _KindSlots:
    order: np.ndarray  # contributions (e * nen^2 + a * nen + b) sorted by block
    starts: np.ndarray  # (nblocks + 1,) offsets into order
    nen: int


class BlockPattern:
    """Node-block sparsity of a model with the given element connectivities
    (each (ne, nen) node ids); every node has its diagonal block."""

    def __init__(self, n_nodes: int, connectivities: list[np.ndarray]):
        self.n_nodes = n = int(n_nodes)
        keys, parts = [np.arange(n, dtype=np.int64) * (n + 1)], []
        for conn in connectivities:
            conn = np.asarray(conn, dtype=np.int64)
            nen = conn.shape[1]
            rows = np.repeat(conn, nen, axis=1)
            cols = np.tile(conn, (1, nen))
            k = (rows * n + cols).ravel()
            parts.append((len(k), nen))
            keys.append(k)
        allkeys = np.concatenate(keys)
        uniq, inverse = np.unique(allkeys, return_inverse=True)
        self.indices = (uniq % n).astype(np.int32)
        self.indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)
        self.n_blocks = len(uniq)
        self._diag = inverse[:n]
        self._kinds = []
        offset = n
        for count, nen in parts:
            slot = inverse[offset : offset + count]
            offset += count
            order = np.argsort(slot, kind="stable").astype(np.int32)
            starts = np.searchsorted(slot[order], np.arange(self.n_blocks + 1)).astype(np.int32)
            self._kinds.append(_KindSlots(order, starts, nen))

    def node_graph(self) -> sp.csr_matrix:
        """(n, n) node adjacency: nonzero where two nodes share an element."""
        data = np.ones(len(self.indices), dtype=np.int8)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n_nodes, self.n_nodes))

    def assemble(self, element_matrices: list[np.ndarray], node_diagonal=None) -> sp.csr_matrix:
        """Global matrix (6n x 6n, CSR) from element matrices (one (ne, 6 nen, 6 nen)
        array per connectivity, in the order given at construction), plus an optional
        (n, 6) diagonal (e.g. node springs)."""
        backend.ensure()
        data = np.zeros((self.n_blocks, 6, 6))
        for kind, ke in zip(self._kinds, element_matrices):
            if len(ke):
                _gather_blocks(np.ascontiguousarray(ke), kind.order, kind.starts, kind.nen, data)
        if node_diagonal is not None:
            idx = np.arange(6)
            data[self._diag[:, None], idx, idx] += node_diagonal
        n6 = 6 * self.n_nodes
        bsr = sp.bsr_matrix((data, self.indices, self.indptr), shape=(n6, n6))
        return bsr.tocsr()


def assemble_isotropic(
    n_nodes: int, conn: np.ndarray, node_matrices: np.ndarray, dof_weights: np.ndarray
) -> sp.csr_matrix:
    """Global matrix (6n x 6n, CSR) of elements that act alike and uncoupled on each of
    a node's six DOFs (the shells' mass: isotropic per node, the same in every frame):
    element e adds ``node_matrices[e, a, b] * dof_weights[e, c]`` at (6 conn[e, a] + c,
    6 conn[e, b] + c). Stored without the zeros of the 6 x 6 node blocks
    (:class:`BlockPattern` holds 36 entries a node pair, this 6). Deterministic: each
    scalar pattern is summed by SciPy in a fixed order.

    conn (ne, nen) node ids; node_matrices (ne, nen, nen); dof_weights (ne, 6)."""
    n = int(n_nodes)
    conn = np.asarray(conn, dtype=np.int64)
    nen = conn.shape[1]
    rows, cols = np.repeat(conn, nen, axis=1).ravel(), np.tile(conn, (1, nen)).ravel()
    weights = np.asarray(dof_weights, dtype=float)
    keys = [weights[:, c].tobytes() for c in range(6)]
    scalar = {}  # each distinct weight column -> its summed values on the one scalar pattern
    for c, key in enumerate(keys):
        if key not in scalar:
            s = sp.csr_matrix(((node_matrices * weights[:, c, None, None]).ravel(), (rows, cols)), shape=(n, n))
            scalar[key] = s.data
    indptr, indices = s.indptr, s.indices
    counts = np.diff(indptr)
    indptr6 = np.zeros(6 * n + 1, dtype=np.int64)
    indptr6[1:] = np.cumsum(np.repeat(counts, 6))
    row = np.repeat(np.arange(n, dtype=np.int64), counts)
    within = np.arange(len(indices), dtype=np.int64) - indptr[row]
    indices6 = np.empty(6 * len(indices), dtype=np.int32)
    data6 = np.empty(6 * len(indices))
    for c in range(6):  # row 6 i + c: row i's pattern, columns 6 j + c
        pos = indptr6[6 * row + c] + within
        indices6[pos] = 6 * indices + c
        data6[pos] = scalar[keys[c]]
    return sp.csr_matrix((data6, indices6, indptr6.astype(np.int32)), shape=(6 * n, 6 * n))


def assemble_elements(n_nodes: int, conn: np.ndarray, element_matrices: np.ndarray) -> sp.csr_matrix:
    """Global matrix (6n x 6n, CSR) of a few elements' dense matrices (ne, 6 nen,
    6 nen) with connectivity conn (ne, nen), summed by SciPy (deterministic)."""
    n6 = 6 * int(n_nodes)
    conn = np.asarray(conn, dtype=np.int64)
    dofs = (6 * conn[:, :, None] + np.arange(6)).reshape(len(conn), 6 * conn.shape[1])
    nd = dofs.shape[1]
    rows, cols = np.repeat(dofs, nd, axis=1).ravel(), np.tile(dofs, (1, nd)).ravel()
    return sp.csr_matrix((np.asarray(element_matrices, dtype=float).ravel(), (rows, cols)), shape=(n6, n6))
