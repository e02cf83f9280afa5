"""Assembly of element matrices into a 6x6-block (BSR) sparsity pattern.

The pattern is computed once from the connectivities (NumPy, vectorised). Each
global block is the sum of its element contributions gathered in a fixed order
by a Taichi kernel: no float atomics, so results are bit-identical run to run.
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
