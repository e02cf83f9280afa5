"""Matrix-free element-by-element products y = A u (A = K or M), in Taichi.

Element matrices are kept; the global matrix is never formed.

* :class:`ElementOperator` (any element sets given as ``products`` callbacks):
  one kernel streams the element matrices (ye = A_e u_e, parallel over
  elements), a second sums, for each node, the results of its incident elements
  in a fixed order (no atomics): deterministic and parallel.
* :class:`ChunkedStiffness` (the stiffness of a :class:`~tivbi.fem.Model`, built by
  :meth:`tivbi.fem.Model.stiffness_operator`): nodes and elements renumbered for locality and cut
  into chunks (:mod:`tivbi.fem.renumber`); one pass over the element data adds
  each element's result straight into the nodes interior to its chunk, and only
  the results for chunk-boundary nodes go through a small slot buffer summed in a
  fixed order. The element results never travel through memory, so one product
  reads the element data, the connectivity and u once and writes y once. The
  public numbering (``apply``) is the user's; the explicit integrator
  (:mod:`tivbi.vbi.explicit_kernels`) works on the internal arrays directly and
  shares the element-product functions below.

Pools: to keep the per-launch cost of Taichi's argument handling low (about
13 us per ndarray argument), a chunked operator passes all its integer data in
one i32 array ``opi`` (a header of offsets, ``H_*``) and all its element
coefficients in one float array ``kd`` (f64, or f32 with ``precision="f32"``;
products are always accumulated in f64).
"""

import os

import numpy as np
import scipy.sparse.linalg as spla
import taichi as ti

from tivbi import backend
from tivbi.fem.renumber import Partition, partition
from tivbi.fem.shell_kernels import PACKED, from_flat, packed_index, to_flat

# ---------------------------------------------------------------------------
# generic element sets (products callbacks): two kernels
# ---------------------------------------------------------------------------


@backend.kernel
def _element_products(
    ke: ti.types.ndarray(dtype=ti.f64, ndim=3),
    conn: ti.types.ndarray(dtype=ti.i32, ndim=2),
    u: ti.types.ndarray(dtype=ti.f64, ndim=2),
    ye: ti.types.ndarray(dtype=ti.f64, ndim=2),
    nen: ti.template(),
):
    """ye[e] = ke[e] u_e: streams the element matrices once, parallel over elements."""
    for e in range(ke.shape[0]):
        ue = ti.Vector.zero(ti.f64, 6 * nen)
        for b in ti.static(range(nen)):
            nb = conn[e, b]
            for s in ti.static(range(6)):
                ue[6 * b + s] = u[nb, s]
        for i in range(6 * nen):
            acc = 0.0
            for j in ti.static(range(6 * nen)):
                acc += ke[e, i, j] * ue[j]
            ye[e, i] = acc


@backend.kernel
def _gather_nodes(
    ye: ti.types.ndarray(dtype=ti.f64, ndim=2),
    node_ptr: ti.types.ndarray(dtype=ti.i32, ndim=1),
    node_inc: ti.types.ndarray(dtype=ti.i32, ndim=1),
    nen: ti.template(),
    y: ti.types.ndarray(dtype=ti.f64, ndim=2),
):
    """y[i] += sum of the element results of node i, in a fixed order (no atomics)."""
    for i in range(y.shape[0]):
        acc = ti.Vector.zero(ti.f64, 6)
        for c in range(node_ptr[i], node_ptr[i + 1]):
            f = node_inc[c]
            e = f // nen
            a = f % nen
            for r in ti.static(range(6)):
                acc[r] += ye[e, 6 * a + r]
        for r in ti.static(range(6)):
            y[i, r] = y[i, r] + acc[r]  # (+= on an ndarray would be an atomic add)


def dense_products(ke: np.ndarray):
    """Element products of stored (ne, nd, nd) element matrices, as ElementOperator takes."""
    ke = np.ascontiguousarray(ke)

    def products(conn, u, ye):
        _element_products(ke, conn, u, ye, conn.shape[1])

    products.matrices = ke
    return products


class ElementOperator:
    """y = sum_e A_e u_e + d * u over element sets and an optional (n, 6) node
    diagonal d (springs). Each set is (connectivity (ne, nen), products) where
    ``products(conn, u, ye)`` writes the element results ye (ne, 6 nen)."""

    def __init__(self, n_nodes: int, sets, node_diagonal=None):
        self.n_nodes = int(n_nodes)
        self._sets = []
        for conn, products in sets:
            if not len(conn):
                continue
            conn = np.ascontiguousarray(conn, dtype=np.int32)
            flat = conn.ravel()
            order = np.argsort(flat, kind="stable").astype(np.int32)
            ptr = np.searchsorted(flat[order], np.arange(self.n_nodes + 1)).astype(np.int32)
            ye = np.zeros((len(conn), 6 * conn.shape[1]))
            self._sets.append((products, conn, ptr, order, ye))
        self._diag = None if node_diagonal is None else np.asarray(node_diagonal, dtype=float)

    def apply(self, u: np.ndarray) -> np.ndarray:
        """A u for u of shape (n, 6); returns (n, 6)."""
        backend.ensure()
        u = np.ascontiguousarray(u, dtype=np.float64).reshape(self.n_nodes, 6)
        y = np.zeros_like(u)
        for products, conn, ptr, inc, ye in self._sets:
            products(conn, u, ye)
            _gather_nodes(ye, ptr, inc, conn.shape[1], y)
        if self._diag is not None:
            y += self._diag * u
        return y

    def linear_operator(self) -> spla.LinearOperator:
        """The same product as a SciPy LinearOperator on flat 6n vectors."""
        return _linear_operator(self)


def _linear_operator(op) -> spla.LinearOperator:
    n6 = 6 * op.n_nodes
    return spla.LinearOperator((n6, n6), matvec=lambda v: op.apply(np.asarray(v).reshape(-1, 6)).ravel(), dtype=float)


# ---------------------------------------------------------------------------
# chunked stiffness: element products as functions, one fused pass
# ---------------------------------------------------------------------------

SHELL, LINE = 0, 1
SHELL_COEFFS = 2 * PACKED  # packed local membrane + bending blocks
SHELL_GEOM = 13  # R row-major (9) and the four warping offsets
LINE_COEFFS = 144  # dense 12 x 12 global-frame matrix

# header of the i32 pool: offsets (into opi unless noted) and counts
H_NC, H_NB, H_CHUNKS, H_SCONN, H_SSLOT, H_LCONN, H_LSLOT, H_BNODE, H_BPTR = range(9)
H_KLOC, H_GEOM, H_LKE = 9, 10, 11  # offsets into kd
H_NNODES, H_NSPRING, H_SPDOF, H_SPK = 12, 13, 14, 15  # H_SPK: offset into kd
H_LEN = 16
CHUNK_ROW = 5  # kind, first element, end element, first interior node, end interior node


@ti.func
def shell_product(kd: ti.template(), kb, gb, ue):
    """K_e u_e of shell element with packed local blocks at kd[kb:kb+156] and frame
    (R row-major, z_0..z_3) at kd[gb:gb+13], for ue (24,) in global DOFs; f64 result.
    The same arithmetic as shell_kernels.shell_stiffness_products."""
    rot = ti.Matrix([[ti.cast(kd[gb + 3 * i + j], ti.f64) for j in ti.static(range(3))] for i in ti.static(range(3))])
    zl = ti.Vector([ti.cast(kd[gb + 9 + a], ti.f64) for a in ti.static(range(4))])
    um, ub = to_flat(rot, zl, ue)
    ym = ti.Vector.zero(ti.f64, 12)
    yb = ti.Vector.zero(ti.f64, 12)
    for j in ti.static(range(12)):
        for i in ti.static(range(12)):
            p = ti.static(packed_index(min(i, j), max(i, j)))
            ym[i] += ti.cast(kd[kb + p], ti.f64) * um[j]
            yb[i] += ti.cast(kd[kb + PACKED + p], ti.f64) * ub[j]
    return from_flat(rot, zl, ym, yb)


@ti.func
def line_product(kd: ti.template(), lb, ue):
    """K_e u_e of a line element with its dense 12 x 12 matrix at kd[lb:lb+144]."""
    out = ti.Vector.zero(ti.f64, 12)
    for i in ti.static(range(12)):
        acc = 0.0
        for j in ti.static(range(12)):
            acc += ti.cast(kd[lb + 12 * i + j], ti.f64) * ue[j]
        out[i] = acc
    return out


@ti.func
def gather(opi: ti.template(), u: ti.template(), cb, e, nen: ti.template()):
    """(6 nen,) displacements of element e (connectivity of nen internal node ids
    each at opi[cb:]) and its node ids."""
    nodes = ti.Vector([opi[cb + nen * e + a] for a in ti.static(range(nen))])
    ue = ti.Vector.zero(ti.f64, 6 * nen)
    for a in ti.static(range(nen)):
        for c in ti.static(range(6)):
            ue[6 * a + c] = u[nodes[a], c]
    return ue, nodes


@ti.func
def scatter(opi: ti.template(), y: ti.template(), slots: ti.template(), sb, e, nodes, ye, nen: ti.template()):
    """Add element e's product ye into y at its chunk-interior nodes and write the
    rest to their slots (ids at opi[sb:], -1: interior)."""
    for a in ti.static(range(nen)):
        s = opi[sb + nen * e + a]
        if s < 0:  # (y[i] += x on global memory would be an atomic add)
            for r in ti.static(range(6)):
                y[nodes[a], r] = y[nodes[a], r] + ye[6 * a + r]
        else:
            for r in ti.static(range(6)):
                slots[s, r] = ye[6 * a + r]


@backend.kernel
def _chunked_apply(
    opi: ti.types.ndarray(dtype=ti.i32, ndim=1),
    kd: ti.types.ndarray(ndim=1),
    aux: ti.types.ndarray(dtype=ti.f64, ndim=1),
    u: ti.types.ndarray(dtype=ti.f64, ndim=2),
    y: ti.types.ndarray(dtype=ti.f64, ndim=2),
    slots: ti.types.ndarray(dtype=ti.f64, ndim=2),
):
    """y = K u in the internal numbering (u, y (n, 6)); aux: spring stiffnesses."""
    ti.loop_config(block_dim=1)
    for c in range(opi[H_NC]):
        row = opi[H_CHUNKS] + CHUNK_ROW * c
        kind, e0, e1, n0, n1 = opi[row], opi[row + 1], opi[row + 2], opi[row + 3], opi[row + 4]
        for n in range(n0, n1):
            for r in ti.static(range(6)):
                y[n, r] = 0.0
        if kind == SHELL:
            for e in range(e0, e1):
                ue, nodes = gather(opi, u, opi[H_SCONN], e, 4)
                ye = shell_product(kd, opi[H_KLOC] + SHELL_COEFFS * e, opi[H_GEOM] + SHELL_GEOM * e, ue)
                scatter(opi, y, slots, opi[H_SSLOT], e, nodes, ye, 4)
        else:
            for e in range(e0, e1):
                ue, nodes = gather(opi, u, opi[H_LCONN], e, 2)
                ye = line_product(kd, opi[H_LKE] + LINE_COEFFS * e, ue)
                scatter(opi, y, slots, opi[H_LSLOT], e, nodes, ye, 2)
    for b in range(opi[H_NB]):
        node = opi[opi[H_BNODE] + b]
        acc = ti.Vector.zero(ti.f64, 6)
        for s in range(opi[opi[H_BPTR] + b], opi[opi[H_BPTR] + b + 1]):
            for r in ti.static(range(6)):
                acc[r] += slots[s, r]
        for r in ti.static(range(6)):
            y[node, r] = acc[r]
    for k in range(opi[H_NSPRING]):
        d = opi[opi[H_SPDOF] + k]
        y[d // 6, d % 6] = y[d // 6, d % 6] + aux[k] * u[d // 6, d % 6]


@backend.kernel
def _permute_rows(
    src: ti.types.ndarray(dtype=ti.f64, ndim=2),
    index: ti.types.ndarray(dtype=ti.i32, ndim=1),
    dst: ti.types.ndarray(dtype=ti.f64, ndim=2),
):
    """dst[i] = src[index[i]]."""
    for i in range(dst.shape[0]):
        k = index[i]
        for r in ti.static(range(6)):
            dst[i, r] = src[k, r]


class ChunkedStiffness:
    """The stiffness of a model as a chunked matrix-free operator (module docstring).

    ``apply(u)`` takes and returns (n, 6) arrays in the user's numbering;
    ``apply_internal(u, y)`` works on internal arrays (``partition.order``: internal
    -> user node). ``precision="f32"`` stores the element coefficients in float32
    (half the traffic; accumulation stays f64)."""

    def __init__(
        self,
        n_nodes: int,
        shell_conn,
        shell_kloc,
        shell_geom,
        line_conn,
        line_ke,
        springs=None,
        renumber: bool = True,
        precision: str = "f64",
        chunk=None,
        threads=None,
    ):
        if precision not in ("f64", "f32"):
            raise ValueError(f"precision = {precision!r}: accepted 'f64', 'f32'")
        backend.ensure()
        self.n_nodes = n = int(n_nodes)
        self.precision = precision
        shell_conn = np.asarray(shell_conn, dtype=np.int64).reshape(-1, 4)
        line_conn = np.asarray(line_conn, dtype=np.int64).reshape(-1, 2)
        part = partition(n, [shell_conn, line_conn], chunk=chunk, renumber=renumber, threads=threads or _threads())
        self.partition: Partition = part
        eo_s, eo_l = part.element_order
        ns, nl = len(shell_conn), len(line_conn)
        fdt = np.float64 if precision == "f64" else np.float32
        kloc = np.asarray(shell_kloc, dtype=float).reshape(ns, SHELL_COEFFS)[eo_s]
        geom = np.asarray(shell_geom, dtype=float).reshape(ns, SHELL_GEOM)[eo_s]
        lke = np.asarray(line_ke, dtype=float).reshape(nl, LINE_COEFFS)[eo_l]
        # springs: (n, 6) node diagonal in user numbering -> internal flat DOFs
        spr = np.zeros((n, 6)) if springs is None else np.asarray(springs, dtype=float).reshape(n, 6)
        spr_int = spr[part.order].ravel()
        sp_dofs = np.flatnonzero(spr_int).astype(np.int64)
        self.spring_dofs, self.spring_k = sp_dofs, spr_int[sp_dofs]
        kd_parts = [kloc.ravel(), geom.ravel(), lke.ravel()]
        off_kd = np.cumsum([0] + [len(p) for p in kd_parts])
        self.kd = np.ascontiguousarray(np.concatenate(kd_parts + [np.zeros(1)]).astype(fdt))
        self.aux = np.ascontiguousarray(np.r_[self.spring_k, 0.0])
        ints = [
            part.chunks.ravel(),
            part.conn[0].ravel(),
            part.slot[0].ravel(),
            part.conn[1].ravel(),
            part.slot[1].ravel(),
            part.boundary,
            part.slot_ptr,
            sp_dofs,
        ]
        off = np.cumsum([H_LEN] + [len(p) for p in ints])
        header = np.zeros(H_LEN, dtype=np.int64)
        header[H_NC], header[H_NB] = len(part.chunks), len(part.boundary)
        (
            header[H_CHUNKS],
            header[H_SCONN],
            header[H_SSLOT],
            header[H_LCONN],
            header[H_LSLOT],
            header[H_BNODE],
            header[H_BPTR],
            header[H_SPDOF],
        ) = off[:8]
        header[H_KLOC], header[H_GEOM], header[H_LKE] = off_kd[:3]
        header[H_NNODES], header[H_NSPRING], header[H_SPK] = n, len(sp_dofs), 0
        allints = np.concatenate([header] + [np.asarray(p, dtype=np.int64) for p in ints] + [np.zeros(1, np.int64)])
        if allints.max(initial=0) >= 2**31 or len(self.kd) >= 2**31:
            raise ValueError("chunked operator: model too large for 32-bit indices")
        self.opi = np.ascontiguousarray(allints.astype(np.int32))
        self.slots = np.zeros((max(part.n_slots, 1), 6))
        self._order32 = np.ascontiguousarray(part.order.astype(np.int32))
        self._rank32 = np.ascontiguousarray(part.rank.astype(np.int32))
        self._u = np.zeros((n, 6))
        self._y = np.zeros((n, 6))

    @property
    def n_chunks(self) -> int:
        return len(self.partition.chunks)

    def element_bytes(self) -> int:
        """Bytes one product must stream besides the vectors: coefficients and connectivity."""
        return int(
            self.kd.nbytes + 4 * (sum(c.size for c in self.partition.conn) + sum(s.size for s in self.partition.slot))
        )

    def apply_internal(self, u: np.ndarray, y: np.ndarray) -> None:
        """y = K u, both (n, 6) in the internal numbering (y is overwritten)."""
        _chunked_apply(self.opi, self.kd, self.aux, u, y, self.slots)

    def apply(self, u: np.ndarray) -> np.ndarray:
        """K u for u (n, 6) in the user's numbering; returns (n, 6)."""
        backend.ensure()
        u = np.ascontiguousarray(u, dtype=np.float64).reshape(self.n_nodes, 6)
        _permute_rows(u, self._order32, self._u)
        _chunked_apply(self.opi, self.kd, self.aux, self._u, self._y, self.slots)
        out = np.empty_like(u)
        _permute_rows(self._y, self._rank32, out)
        return out

    def linear_operator(self) -> spla.LinearOperator:
        """The same product as a SciPy LinearOperator on flat 6n vectors."""
        return _linear_operator(self)


def prepared_launch(kernel, *args):
    """A no-argument callable that launches Taichi ``kernel`` with ``args`` (NumPy
    arrays for its ndarray parameters, Python values for its template parameters).

    Taichi's ordinary call converts every argument on every launch (about 13 us
    per ndarray here); for a kernel launched once per time step with the same
    arrays that is most of the step on small models. This prepares the launch
    context once and reuses it (Taichi's internal launch API, checked against
    1.7); where that API is missing it falls back to the ordinary call. The arrays
    must stay alive and must not be reallocated while the callable is used."""
    backend.ensure()
    kernel(*args)  # compiles (offline cache) and checks the arguments

    def plain():
        kernel(*args)

    try:
        from taichi.lang import impl

        primal = kernel._primal
        key = primal.ensure_compiled(*args)
        t_kernel = primal.compiled_kernels[key]
        ctx = t_kernel.make_launch_context()
        slot = 0
        for a, meta in zip(args, primal.arguments):
            if isinstance(meta.annotation, ti.template):
                continue
            if not (isinstance(a, np.ndarray) and a.flags.c_contiguous):
                return plain
            ctx.set_arg_external_array_with_shape((slot,), int(a.ctypes.data), a.nbytes, a.shape, 0)
            slot += 1
        prog = impl.get_runtime().prog
        data = prog.compile_kernel(prog.config(), prog.get_device_caps(), t_kernel)
    except Exception:  # noqa: BLE001 - any change of Taichi's internals: ordinary launches
        return plain
    if backend.arch() != "cpu":
        return plain  # device arrays need Taichi's copies around each launch

    def fast():
        prog.launch_kernel(data, ctx)

    fast._keep = (args, ctx, data)
    return fast


def _threads() -> int:
    return backend.threads() or (os.cpu_count() or 1)
