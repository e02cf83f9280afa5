"""Node and element order for the matrix-free products: locality and race-free chunks.

The user's node numbering stays the public one; the operators and the explicit
integrator work internally in the order made here:

1. nodes by reverse Cuthill-McKee on the node graph (scipy.sparse.csgraph): nodes
   that share elements get nearby numbers, whatever order the mesh came in;
2. elements by the smallest RCM number of their nodes, then cut into *chunks* of
   consecutive elements (one element kind per chunk);
3. a node whose elements all lie in one chunk is *interior* to it; the others are
   *boundary* nodes. The final internal numbering sorts nodes by (owning chunk =
   the first chunk that uses them, boundary flag, RCM number), so each chunk's
   interior nodes are one contiguous range, next to its elements' other nodes.

A kernel then runs the chunks in parallel and each chunk serially: its elements
add their results straight into its interior nodes (no other chunk touches them,
so no atomics and a fixed summation order), and write the results for boundary
nodes into *slots*, which a second parallel pass sums per boundary node in a
fixed order. Results are deterministic, independent of the thread count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

#: default number of elements per chunk (bounded so that there are enough chunks
#: for the threads; see :func:`chunk_size`)
MAX_CHUNK = 4096
MIN_CHUNK = 128


def node_graph(n_nodes: int, connectivities) -> sp.csr_matrix:
    """(n, n) node adjacency of all element sets (nonzero where two nodes share an
    element, diagonal included)."""
    rows, cols = [np.arange(n_nodes)], [np.arange(n_nodes)]
    for conn in connectivities:
        conn = np.asarray(conn, dtype=np.int64)
        if not len(conn):
            continue
        nen = conn.shape[1]
        rows.append(np.repeat(conn, nen, axis=1).ravel())
        cols.append(np.tile(conn, (1, nen)).ravel())
    r, c = np.concatenate(rows), np.concatenate(cols)
    g = sp.csr_matrix((np.ones(len(r), dtype=np.int8), (r, c)), shape=(n_nodes, n_nodes))
    g.sum_duplicates()
    return g


def rcm_order(n_nodes: int, connectivities) -> np.ndarray:
    """Reverse Cuthill-McKee order of the nodes (new position -> node id)."""
    g = node_graph(n_nodes, connectivities)
    return np.asarray(reverse_cuthill_mckee(g, symmetric_mode=True), dtype=np.int64)


def bandwidth(connectivities, rank=None) -> int:
    """Largest node-number difference inside an element (in ``rank`` numbering)."""
    worst = 0
    for conn in connectivities:
        conn = np.asarray(conn, dtype=np.int64)
        if not len(conn):
            continue
        c = conn if rank is None else rank[conn]
        worst = max(worst, int((c.max(axis=1) - c.min(axis=1)).max()))
    return worst


def chunk_size(n_elements: int, threads: int = 2) -> int:
    """Elements per chunk: about 8 chunks per thread, within MIN_CHUNK..MAX_CHUNK."""
    return int(np.clip(n_elements // (8 * max(threads, 1)) + 1, MIN_CHUNK, MAX_CHUNK))


@dataclass(frozen=True)
class Partition:
    """Internal order of a model's nodes and elements (see the module docstring).

    order (n,): internal node -> user node id; rank (n,): user node id -> internal.
    element_order[k] (ne_k,): internal element position -> user element index of set k.
    chunks (nc, 5) int: (set k, first element, end element, first interior node,
    end interior node), element positions in set k's internal order, node ids internal.
    conn[k] (ne_k, nen): internal node ids of set k's elements in internal order.
    slot[k] (ne_k, nen): -1 where the corner's node is interior to the element's
    chunk, else the slot that receives the corner's result.
    boundary (nb,): internal ids of the boundary nodes (and of nodes no element uses);
    slot_ptr (nb + 1,): slots slot_ptr[b]..slot_ptr[b+1] belong to boundary[b],
    in element order.
    """

    order: np.ndarray
    rank: np.ndarray
    element_order: tuple
    chunks: np.ndarray
    conn: tuple
    slot: tuple
    boundary: np.ndarray
    slot_ptr: np.ndarray

    @property
    def n_nodes(self) -> int:
        return len(self.order)

    @property
    def n_slots(self) -> int:
        return int(self.slot_ptr[-1])

    @property
    def n_interior(self) -> int:
        return int((self.chunks[:, 4] - self.chunks[:, 3]).sum())

    def to_internal(self, a: np.ndarray) -> np.ndarray:
        """Node array (n, ...) in user order -> internal order."""
        return a[self.order]

    def to_user(self, a: np.ndarray) -> np.ndarray:
        """Node array (n, ...) in internal order -> user order."""
        return a[self.rank]

    def flat_dofs_to_internal(self, dofs: np.ndarray) -> np.ndarray:
        """Flat DOF ids 6 node + c (user numbering) -> internal flat ids."""
        dofs = np.asarray(dofs, dtype=np.int64)
        return 6 * self.rank[dofs // 6] + dofs % 6


def partition(
    n_nodes: int, connectivities, chunk: int | None = None, renumber: bool = True, threads: int = 2
) -> Partition:
    """Internal numbering and chunks for element sets ``connectivities`` (each
    (ne_k, nen_k) user node ids). ``renumber=False`` keeps the user's node and
    element order (chunks and interior/boundary classification still apply), to
    measure what the renumbering buys."""
    conns = [np.asarray(c, dtype=np.int64) for c in connectivities]
    if any(c.ndim != 2 for c in conns):
        raise ValueError("partition: connectivities must be (ne, nen) arrays")
    if renumber:
        rcm = rcm_order(n_nodes, conns)
    else:
        rcm = np.arange(n_nodes, dtype=np.int64)
    rcm_rank = np.empty(n_nodes, dtype=np.int64)
    rcm_rank[rcm] = np.arange(n_nodes)
    total = sum(len(c) for c in conns)
    size = chunk or chunk_size(total, threads)
    element_order, chunk_rows, chunk_of = [], [], []
    n_chunks = 0
    for k, conn in enumerate(conns):
        if renumber and len(conn):
            key = rcm_rank[conn].min(axis=1)
            eo = np.argsort(key, kind="stable")
        else:
            eo = np.arange(len(conn))
        element_order.append(eo)
        starts = np.arange(0, len(conn), size)
        for s in starts:
            chunk_rows.append((k, int(s), int(min(s + size, len(conn)))))
        cid = np.empty(len(conn), dtype=np.int64)
        cid[:] = n_chunks + np.arange(len(conn)) // size  # chunk of internal element position
        chunk_of.append(cid)
        n_chunks += len(starts)
    # incident chunks of each node: owner = smallest, boundary if several
    owner = np.full(n_nodes, np.iinfo(np.int64).max)
    last = np.full(n_nodes, -1)
    for conn, eo, cid in zip(conns, element_order, chunk_of):
        if not len(conn):
            continue
        nodes = conn[eo].ravel()
        ch = np.repeat(cid, conn.shape[1])
        np.minimum.at(owner, nodes, ch)
        np.maximum.at(last, nodes, ch)
    used = last >= 0
    boundary_flag = ~used | (owner != last)
    owner_key = np.where(used, owner, n_chunks)
    order = np.lexsort((rcm_rank, boundary_flag, owner_key)).astype(np.int64)
    rank = np.empty(n_nodes, dtype=np.int64)
    rank[order] = np.arange(n_nodes)
    # interior node ranges per chunk
    interior = ~boundary_flag[order]
    own_sorted = owner_key[order]
    chunks = np.zeros((n_chunks, 5), dtype=np.int64)
    for c, (k, e0, e1) in enumerate(chunk_rows):
        sel = np.flatnonzero(interior & (own_sorted == c))
        lo = int(sel[0]) if len(sel) else 0
        hi = int(sel[-1]) + 1 if len(sel) else 0
        if len(sel) and hi - lo != len(sel):  # pragma: no cover - guaranteed by the sort
            raise AssertionError("interior nodes of a chunk are not contiguous")
        chunks[c] = (k, e0, e1, lo, hi)
    # boundary nodes and their slots (in internal element order, set by set)
    boundary = np.flatnonzero(~interior).astype(np.int64)
    bindex = np.full(n_nodes, -1, dtype=np.int64)
    bindex[boundary] = np.arange(len(boundary))
    new_conn, corner_node, corner_ref = [], [], []
    for k, (conn, eo) in enumerate(zip(conns, element_order)):
        ci = rank[conn[eo]] if len(conn) else np.zeros((0, conn.shape[1]), dtype=np.int64)
        new_conn.append(ci)
        flat = ci.ravel()
        isb = bindex[flat] >= 0
        corner_node.append(bindex[flat[isb]])
        corner_ref.append(np.c_[np.full(isb.sum(), k), np.flatnonzero(isb)])
    allb = np.concatenate(corner_node) if corner_node else np.zeros(0, dtype=np.int64)
    allref = np.concatenate(corner_ref) if corner_ref else np.zeros((0, 2), dtype=np.int64)
    # slots grouped by boundary node; stable: within a node, in set then element order
    srt = np.argsort(allb, kind="stable")
    slot_of_corner = np.empty(len(allb), dtype=np.int64)
    slot_of_corner[srt] = np.arange(len(allb))
    slot_ptr = np.searchsorted(allb[srt], np.arange(len(boundary) + 1)).astype(np.int64)
    slots = []
    for k, ci in enumerate(new_conn):
        s = np.full(ci.size, -1, dtype=np.int64)
        mine = allref[:, 0] == k
        s[allref[mine, 1]] = slot_of_corner[mine]
        slots.append(s.reshape(ci.shape))
    return Partition(order, rank, tuple(element_order), chunks, tuple(new_conn), tuple(slots), boundary, slot_ptr)
