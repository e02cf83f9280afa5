"""Explicit central differences: lumped mass and the Taichi matrix-free K u.

Bridge and vehicles advance with the same step (velocity-Verlet form of the
central-difference method):

    v_{n+1/2} = v_n + dt/2 a_n,   u_{n+1} = u_n + dt v_{n+1/2},
    a_{n+1} = M^-1 (f(u_{n+1}, v_{n+1/2}) - K u_{n+1}),   v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}

(damping and tyre dampers use the half-step velocity). The stable step is
2 / omega_max with omega_max from power iteration on M^-1 K; a step above it,
or a solution that blows up, raises ExplicitInstabilityError with the stable step.

The whole step runs in Taichi (:mod:`tivbi.vbi.explicit_kernels`): one pass over
the element data per step with the velocity and displacement update, the tyre
forces, the vehicles' ODE and the records fused into it, one prepared kernel
launch per step (a few microseconds: no per-step argument conversion, no
allocation, no NumPy over bridge-sized arrays), on the renumbered, chunked
stiffness of :meth:`tivbi.fem.Model.stiffness_operator`. Blow-ups are caught
from the max |u| the kernel keeps while updating u, checked every CHECK_EVERY
steps. Outputs and the states handed to ``on_step`` are in the user's node
numbering. :func:`stable_step_report` says which part and element limit the
step; :class:`MassScaling` (selective mass scaling) lengthens it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tivbi import backend
from tivbi.errors import ExplicitInstabilityError, InputError
from tivbi.fem import FreeSystem, shell_kernels
from tivbi.fem.operator import ChunkedStiffness, prepared_launch
from tivbi.fem.stress import LinearRows
from tivbi.vbi import explicit_kernels as xk
from tivbi.vbi.contact import ContactHistory
from tivbi.vbi.newmark import Histories

#: steps between blow-up checks (the kernel keeps max |u| of every step)
CHECK_EVERY = 50
#: boundary nodes per block of the kernel's boundary pass
BOUNDARY_BLOCK = 256


@dataclass(frozen=True)
class MassScaling:
    """Selective mass scaling (Olovsson, Simonsson and Unosson 2005) of the shells
    tagged ``parts``: each element adds beta m_e / 4 (I_4 - 1 1^T / 4) on each
    translation of its 4 nodes (m_e its mass), so rigid-body translations keep
    their mass and only the element's deformation content is slowed down. The
    mass is then no longer diagonal: each step solves M_s dv = dt r on the scaled
    nodes by ``iterations`` Chebyshev iterations preconditioned with diag(M_s)
    (a fixed linear map, deterministic). Default: the girder's webs, which set
    its step (``stable_step_report``)."""

    beta: float = 1.0
    parts: tuple = ("web",)
    iterations: int = 6

    def __post_init__(self):
        if not (self.beta > 0 and np.isfinite(self.beta)):
            raise InputError(f"MassScaling.beta = {self.beta!r}: must be finite and > 0")
        if int(self.iterations) < 0:
            raise InputError(f"MassScaling.iterations = {self.iterations!r}: must be >= 0")


def _scaled_elements(model, scaling: MassScaling):
    """(connectivity (m, 4) user ids, c_e = beta m_e / 4 (m,)) of the scaled shells."""
    shells = model.shells
    sel = np.isin(np.asarray(shells.tags, dtype=object), list(scaling.parts))
    if not sel.any():
        raise InputError(
            f"MassScaling.parts = {scaling.parts!r}: no shells with these tags "
            f"(the model has {sorted(set(shells.tags))})"
        )
    mq, dens = model.shell_element_data("ML")
    m_e = np.einsum("eaa->e", mq) * dens[:, 0]
    return shells.connectivity[sel], scaling.beta * m_e[sel] / 4.0


def scaled_mass(system: FreeSystem, scaling: MassScaling):
    """M_s (6n x 6n, scipy.sparse CSR): the lumped mass plus the scaled elements' terms."""
    model = system.model
    conn, c = _scaled_elements(model, scaling)
    blk = np.eye(4) - 0.25
    rows, cols, vals = [], [], []
    for d in range(3):
        rows.append(np.broadcast_to(6 * conn[:, :, None] + d, (len(conn), 4, 4)).ravel())
        cols.append(np.broadcast_to(6 * conn[:, None, :] + d, (len(conn), 4, 4)).ravel())
        vals.append((c[:, None, None] * blk[None]).ravel())
    n6 = 6 * model.n_nodes
    added = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n6, n6))
    return sp.csr_matrix(model.mass(lumped=True) + added)


def stable_step_s(
    system: FreeSystem,
    safety: float = 0.8,
    mass_scaling: MassScaling | None = None,
    rayleigh: tuple[float, float] = (0.0, 0.0),
) -> float:
    """safety x the central-difference limit (s): 2 / omega_max, omega_max of
    M_lumped^-1 K (computed once per system); with ``mass_scaling``, of M_s^-1 K
    (power iteration with a sparse factor of M_s, each call). With Rayleigh damping
    (alpha 1/s, beta s) the limit is (2 / omega)(sqrt(1 + xi^2) - xi), xi = alpha /
    (2 omega) + beta omega / 2 at omega_max: stiffness-proportional damping shortens it."""
    omega = system.max_frequency_rad_s() if mass_scaling is None else _scaled_omega_max(system, mass_scaling)
    xi = rayleigh[0] / (2.0 * omega) + rayleigh[1] * omega / 2.0
    return safety * (2.0 / omega) * (np.sqrt(1.0 + xi * xi) - xi)


def _scaled_omega_max(system: FreeSystem, mass_scaling: MassScaling) -> float:
    """omega_max of M_s^-1 K (rad/s) by power iteration with a sparse factor of M_s."""
    ms = system.reduce(scaled_mass(system, mass_scaling))
    lu = spla.splu(ms.tocsc())
    op = system.model.stiffness_operator()
    x = np.random.default_rng(12345).standard_normal(system.n)
    lam = 0.0
    for _ in range(200):
        kx = op.apply(system.expand(x)).reshape(-1)[system.free]
        lam_new = float(x @ kx) / float(x @ (ms @ x))
        y = lu.solve(kx)
        x = y / np.abs(y).max()
        converged = abs(lam_new - lam) < 1e-7 * abs(lam_new)
        lam = lam_new
        if converged:
            break
    return float(np.sqrt(max(lam, 0.0)))


@dataclass(frozen=True)
class PartStep:
    """The element-by-element stable step of one part (tag): 2 / omega_e,max of its
    most limiting element, which element (index in its set, user numbering) and where."""

    part: str
    kind: str
    n_elements: int
    stable_dt_s: float
    element: int
    centre_m: tuple


@dataclass(frozen=True)
class StableStepReport:
    """What limits the explicit step of a model (see :func:`stable_step_report`).

    global_dt_s: 2 / omega_max of the assembled lumped-mass system (power iteration);
    parts: the element-by-element bound 2 / omega_e,max per part, most limiting first.
    By Irons' theorem omega_max <= max_e omega_e, so every part's step is <= the
    global one; the element bound is what each part would allow on its own."""

    global_dt_s: float
    parts: tuple

    @property
    def limiting(self) -> PartStep:
        return self.parts[0]

    def table(self) -> str:
        lines = [
            f"global stable step 2/omega_max = {self.global_dt_s:.4e} s (power iteration, lumped mass)",
            "| part | kind | elements | element bound 2/omega_e (s) | limiting element | at (m) |",
            "|---|---|---:|---:|---:|---|",
        ]
        for p in self.parts:
            at = ", ".join(f"{c:.3f}" for c in p.centre_m)
            lines.append(f"| {p.part} | {p.kind} | {p.n_elements} | {p.stable_dt_s:.4e} | {p.element} | ({at}) |")
        return "\n".join(lines)


def element_omega_max(ke: np.ndarray, m_diag: np.ndarray) -> np.ndarray:
    """Largest omega_e (rad/s) of each element's K_e phi = omega^2 M_e phi, M_e the
    element's lumped (diagonal) mass (ne, nd); DOFs without mass (fixed, or truss
    rotations) are left out."""
    inv = np.where(m_diag > 0, 1.0 / np.sqrt(np.where(m_diag > 0, m_diag, 1.0)), 0.0)
    a = ke * inv[:, :, None] * inv[:, None, :]
    a = 0.5 * (a + np.swapaxes(a, 1, 2))
    lam = np.linalg.eigvalsh(a)[:, -1]
    return np.sqrt(np.maximum(lam, 0.0))


def stable_step_report(system: FreeSystem, chunk: int = 8192) -> StableStepReport:
    """The stable step per part (shell tags, beams, trusses) from element-by-element
    estimates 2 / omega_e,max (element lumped mass, the model's supports applied),
    and the global one from power iteration."""
    model = system.model
    free = system.free_mask()
    parts = []
    shells = model.shells
    if len(shells):
        kloc, geom = model.shell_element_data("K")
        mq, dens = model.shell_element_data("ML")
        conn = shells.connectivity
        omega = np.zeros(len(shells))
        backend.ensure()
        for e0 in range(0, len(shells), chunk):
            e1 = min(e0 + chunk, len(shells))
            ke = np.zeros((e1 - e0, 24, 24))
            shell_kernels.shell_expand(np.ascontiguousarray(kloc[e0:e1]), np.ascontiguousarray(geom[e0:e1]), ke)
            diag = np.einsum("eaa->ea", mq[e0:e1])
            m = (diag[:, :, None] * np.repeat(dens[e0:e1], 3, axis=1)[:, None, :]).reshape(e1 - e0, 24)
            m = m * free[conn[e0:e1]].reshape(e1 - e0, 24)
            omega[e0:e1] = element_omega_max(ke, m)
        parts += _part_steps(model, shells, omega, "shell")
    conn_l = model.line_element_data()[0]
    if len(conn_l):
        ke = model.line_element_matrices("K")
        me = np.einsum("eii->ei", model.line_element_matrices("ML")) * free[conn_l].reshape(len(conn_l), 12)
        omega = element_omega_max(ke, me)
        nb = len(model.beams)
        if nb:
            parts += _part_steps(model, model.beams, omega[:nb], "beam")
        if len(model.trusses):
            parts += _part_steps(model, model.trusses, omega[nb:], "truss")
    parts.sort(key=lambda p: p.stable_dt_s)
    return StableStepReport(stable_step_s(system, safety=1.0), tuple(parts))


def _part_steps(model, es, omega, kind) -> list:
    tags = np.asarray(es.tags, dtype=object)
    out = []
    for tag in dict.fromkeys(es.tags):
        sel = np.flatnonzero(tags == tag)
        k = sel[np.argmax(omega[sel])]
        dt = 2.0 / omega[k] if omega[k] > 0 else np.inf
        centre = tuple(float(c) for c in model.nodes[es.connectivity[k]].mean(axis=0))
        out.append(PartStep(str(tag), kind, len(sel), float(dt), int(k), centre))
    return out


@dataclass(frozen=True, eq=False)
class ExplicitBridge:
    """The bridge for :func:`integrate`: its free-DOF system, the output points,
    Rayleigh damping (alpha 1/s, beta s) and the stable step (s, from
    :func:`stable_step_s` with safety 1).

    ``state_every``: ``on_step(j, u)`` is called after every step; u is the node
    displacement array (n, 6) (user numbering) at steps that are multiples of
    ``state_every`` and at the last step, None at the others (0: only the last).
    The default (1) hands every state over, which costs a renumbering copy per
    step; give the snapshot interval instead.
    ``renumber``: work in reverse Cuthill-McKee order (outputs unchanged).
    ``precision``: "f64", or "f32" element coefficients (see benchmarks/results/explicit.md).
    ``initial_u``: displacements (n, 6) at t = 0, at rest (free-vibration checks; default 0).
    ``mass_scaling``: :class:`MassScaling` (then ``stable_dt_s`` should come from
    ``stable_step_s(system, 1.0, mass_scaling)``)."""

    system: FreeSystem
    outputs: LinearRows
    rayleigh: tuple[float, float] = (0.0, 0.0)
    stable_dt_s: float | None = None
    state_every: int = 1
    renumber: bool = True
    precision: str = "f64"
    initial_u: np.ndarray | None = None
    mass_scaling: MassScaling | None = None

    def full_field(self, u: np.ndarray, forces=None, step=None) -> np.ndarray:
        if u is None:
            raise InputError("explicit: this step's state was not kept (ExplicitBridge.state_every)")
        return u.copy()

    def operator(self) -> ChunkedStiffness:
        return self.system.model.stiffness_operator(renumber=self.renumber, precision=self.precision)


class _Run:
    """The pools of one run (layouts: tivbi.vbi.explicit_kernels)."""

    def __init__(self, bridge: ExplicitBridge, contact: ContactHistory, op: ChunkedStiffness):
        system, outputs = bridge.system, bridge.outputs
        part = op.partition
        n, n_steps = system.n_nodes, contact.n_steps
        n_w, n_v = len(contact.tyre_k), contact.M.shape[0]
        out_w = np.asarray(outputs.weights, dtype=float).reshape(len(outputs.weights), -1)
        out_d = np.asarray(outputs.dofs, dtype=np.int64).reshape(out_w.shape)
        n_out, k_out = out_w.shape
        alpha, beta = (float(x) for x in bridge.rayleigh)
        self.stiff = beta != 0.0
        self.n_chunks = op.n_chunks
        self.n_bb = (len(part.boundary) + BOUNDARY_BLOCK - 1) // BOUNDARY_BLOCK
        minv = part.to_internal(system.inverse_lumped_mass())
        sms = _scaling_data(system, part, bridge.mass_scaling) if bridge.mass_scaling is not None else None
        n_s = 0 if sms is None else len(sms["nodes"])
        n_se = 0 if sms is None else len(sms["conn"])
        if sms is not None:  # the element passes' first estimate uses diag(M_s)
            minv[sms["nodes"], :3] = sms["dinv"]
        # ---- state (f64)
        sizes = dict(
            U=6 * n,
            V=6 * n,
            MINV=6 * n,
            SLOT=6 * max(part.n_slots, 1),
            ACC=6 * n if self.stiff else 0,
            FEXT=6 * n if self.stiff else 0,
            Y=n_v,
            YV=n_v,
            DYN=n_w,
            FORCE=n_w,
            RHS=n_v,
            YA=n_v,
            VSAVE=max(n_out * k_out, 1),
            CMAX=self.n_chunks,
            BMAX=max(self.n_bb, 1),
            SVOLD=3 * n_s,
            SX=3 * n_s,
            SR=3 * n_s,
            SD=3 * n_s,
            SY=3 * n_s,
            SMAX=1,
        )
        so = _offsets(sizes)
        st = np.zeros(so["_end"] + 1)
        st[so["MINV"] : so["MINV"] + 6 * n] = minv.ravel()
        if bridge.initial_u is not None:
            u0 = np.asarray(bridge.initial_u, dtype=float).reshape(n, 6) * system.free_mask()
            st[so["U"] : so["U"] + 6 * n] = part.to_internal(u0).ravel()
        st[so["Y"] : so["Y"] + n_v] = contact.initial_vehicle_state()
        # ---- run data (f64): contact per step, histories, vehicles, outputs, springs, scalars
        hw = 2 * n_out + 2 * n_v + n_w
        wk = contact.points.dofs.shape[-1]
        con = np.concatenate(
            [
                contact.points.weights.reshape(n_steps + 1, n_w, wk),
                contact.points.slopes.reshape(n_steps + 1, n_w, wk),
                contact.road_m[..., None],
                contact.road_rate_m_s[..., None],
            ],
            axis=2,
        )
        veh = np.concatenate(
            [
                np.linalg.inv(contact.M).ravel(),
                contact.K.ravel(),
                contact.C.ravel(),
                contact.L.ravel(),
                contact.tyre_k,
                contact.tyre_c,
                contact.static_load_n,
                contact.tyre_c * contact.speed_x_m_s,
            ]
        )
        fsizes = dict(
            CON=con.size,
            HIST=(n_steps + 1) * hw,
            VEH=veh.size,
            OW=max(n_out * k_out, 1),
            SPK=max(len(op.spring_k), 1),
            DT=1,
            ALPHA=1,
            BETA=1,
            SCE=n_se,
            SML=3 * n_s,
            SDINV=3 * n_s,
            SCHEB=2,
        )
        fo = _offsets(fsizes)
        rf = np.zeros(fo["_end"] + 1)
        rf[fo["CON"] : fo["CON"] + con.size] = con.ravel()
        rf[fo["VEH"] : fo["VEH"] + veh.size] = veh
        rf[fo["OW"] : fo["OW"] + out_w.size] = out_w.ravel()
        rf[fo["SPK"] : fo["SPK"] + len(op.spring_k)] = op.spring_k
        rf[fo["DT"]], rf[fo["ALPHA"]], rf[fo["BETA"]] = contact.dt_s, alpha, beta
        if sms is not None:
            rf[fo["SCE"] : fo["SCE"] + n_se] = sms["c"]
            rf[fo["SML"] : fo["SML"] + 3 * n_s] = sms["ml"].ravel()
            rf[fo["SDINV"] : fo["SDINV"] + 3 * n_s] = sms["dinv"].ravel()
            rf[fo["SCHEB"] : fo["SCHEB"] + 2] = sms["theta"], sms["delta"]
        # ---- run data (i32)
        cdof = part.flat_dofs_to_internal(contact.points.dofs.reshape(n_steps + 1, n_w, wk))
        odof = part.flat_dofs_to_internal(out_d)
        isizes = dict(
            CDOF=cdof.size,
            ODOF=max(odof.size, 1),
            SPDOF=max(len(op.spring_dofs), 1),
            PREV=wk * n_w,
            SNODE=n_s,
            SCONN=4 * n_se,
        )
        io = _offsets(isizes, start=xk.R_LEN)
        ri = np.zeros(io["_end"] + 1, dtype=np.int64)
        ri[io["CDOF"] : io["CDOF"] + cdof.size] = cdof.ravel()
        ri[io["ODOF"] : io["ODOF"] + odof.size] = odof.ravel()
        ri[io["SPDOF"] : io["SPDOF"] + len(op.spring_dofs)] = op.spring_dofs
        if sms is not None:
            ri[io["SNODE"] : io["SNODE"] + n_s] = sms["nodes"]
            ri[io["SCONN"] : io["SCONN"] + 4 * n_se] = sms["conn"].ravel()
        head = {
            xk.R_N: n_steps,
            xk.R_W: n_w,
            xk.R_WK: wk,
            xk.R_NV: n_v,
            xk.R_NOUT: n_out,
            xk.R_OK: k_out,
            xk.R_NSPR: len(op.spring_dofs),
            xk.R_NBB: self.n_bb,
            xk.R_BBS: BOUNDARY_BLOCK,
            xk.R_HW: hw,
            xk.R_NS: n_s,
            xk.R_NSE: n_se,
            xk.R_SMSK: 0 if sms is None else int(bridge.mass_scaling.iterations),
        }
        for name, val in io.items():
            if name != "_end":
                head[getattr(xk, "R_" + name)] = val
        for name, val in fo.items():
            if name != "_end":
                head[getattr(xk, "R_" + name)] = val
        for name, val in so.items():
            if name != "_end":
                head[getattr(xk, "R_" + name)] = val
        for k, v in head.items():
            ri[k] = v
        if max(len(st), len(rf), int(ri.max(initial=0)), len(ri)) >= 2**31:
            raise InputError(
                f"explicit: {n_steps} steps x {n_w} wheels exceed the kernel's 32-bit indexing; "
                "split the run or raise dt_s"
            )
        self.ri = np.ascontiguousarray(ri.astype(np.int32))
        self.st, self.rf = st, rf
        self.so, self.fo = so, fo
        self.n, self.n_out, self.n_v, self.n_w, self.hw = n, n_out, n_v, n_w, hw
        self.n_steps = n_steps

    def launcher(self, op: ChunkedStiffness):
        """One step per call of the returned function, at step self.ri[R_J0]."""
        self.ri[xk.R_NSUB] = 0  # the compiling launch does nothing
        launch = prepared_launch(xk.advance, op.opi, op.kd, self.st, self.ri, self.rf, 1, self.stiff)
        self.ri[xk.R_NSUB] = 1
        return launch

    def peak_and_reset(self) -> float:
        a = self.st[self.so["CMAX"] : self.so["CMAX"] + self.n_chunks]
        b = self.st[self.so["BMAX"] : self.so["BMAX"] + max(self.n_bb, 1)]
        c = self.st[self.so["SMAX"] : self.so["SMAX"] + 1]
        peak = max(float(a.max(initial=0.0)), float(b.max(initial=0.0)), float(c[0]))
        a[:] = 0.0
        b[:] = 0.0
        c[:] = 0.0
        return peak

    def u_internal(self) -> np.ndarray:
        return self.st[self.so["U"] : self.so["U"] + 6 * self.n].reshape(self.n, 6)

    def v_internal(self) -> np.ndarray:
        return self.st[self.so["V"] : self.so["V"] + 6 * self.n].reshape(self.n, 6)

    def histories(self) -> Histories:
        h = self.rf[self.fo["HIST"] : self.fo["HIST"] + (self.n_steps + 1) * self.hw].reshape(self.n_steps + 1, self.hw)
        no, nv = self.n_out, self.n_v
        return Histories(
            deck_m=h[:, :no].copy(),
            deck_acceleration_m_s2=h[:, no : 2 * no].copy(),
            vehicle_dofs=h[:, 2 * no : 2 * no + nv].copy(),
            vehicle_accelerations=h[:, 2 * no + nv : 2 * no + 2 * nv].copy(),
            force_n=h[:, 2 * no + 2 * nv :].copy(),
            in_contact=np.ones((self.n_steps + 1, self.n_w), dtype=bool),
        )


def _scaling_data(system: FreeSystem, part, scaling: MassScaling) -> dict:
    """The kernel's view of M_s on the scaled nodes (internal numbering, translations):
    S-local element connectivity, c_e, lumped mass, 1 / diag(M_s) and the Chebyshev
    interval of diag(M_s)^-1 M_s (bounds from 0 <= c_e (I - 1 1^T/4) <= c_e I)."""
    conn_user, c = _scaled_elements(system.model, scaling)
    conn_int = part.rank[conn_user]
    nodes, local = np.unique(conn_int, return_inverse=True)
    local = local.reshape(conn_int.shape)
    free = part.to_internal(system.free_mask())[nodes, :3] > 0
    ml = part.to_internal(system.lumped_mass_diagonal())[nodes, :3]
    added = np.zeros(len(nodes))
    np.add.at(added, local.ravel(), np.repeat(c, 4))  # sum of c_e at each node
    diag = ml + 0.75 * added[:, None]
    dinv = np.where(free, 1.0 / np.where(free, diag, 1.0), 0.0)
    lo = float((ml / np.where(free, diag, 1.0))[free].min())
    hi = float(((ml + added[:, None]) / np.where(free, diag, 1.0))[free].max())
    return dict(
        nodes=nodes.astype(np.int64),
        conn=local.astype(np.int64),
        c=c,
        ml=ml,
        dinv=dinv,
        theta=0.5 * (hi + lo),
        delta=max(0.5 * (hi - lo), 1e-12),
    )


def _offsets(sizes: dict, start: int = 0) -> dict:
    out, pos = {}, start
    for name, size in sizes.items():
        out[name] = pos
        pos += int(size)
    out["_end"] = pos
    return out


def integrate(
    bridge: ExplicitBridge,
    contact: ContactHistory,
    separation: bool = False,
    on_step: Callable[[int, np.ndarray], None] | None = None,
) -> Histories:
    """Advance bridge + vehicles explicitly (the signature of
    :func:`tivbi.vbi.newmark.integrate`; wheels cannot lift off here).
    ``on_step(j, u)``: see :class:`ExplicitBridge` (``state_every``)."""
    if separation:
        raise InputError(
            "analysis.separation = true: wheel lift-off is available with the modal and implicit methods, not explicit"
        )
    system = bridge.system
    dt = contact.dt_s
    stable = bridge.stable_dt_s if bridge.stable_dt_s is not None else stable_step_s(system, safety=1.0)
    if dt > stable:
        raise ExplicitInstabilityError(
            f"explicit: dt = {dt:.3e} s exceeds the stable step 2/omega_max = {stable:.3e} s; "
            f"use dt_s <= {0.8 * stable:.3e} s"
        )
    backend.ensure()
    op = bridge.operator()
    run = _Run(bridge, contact, op)
    n_steps = contact.n_steps
    every = bridge.state_every
    if every is None or every < 0:
        raise InputError(f"ExplicitBridge.state_every = {every!r}: must be an integer >= 0")
    ri = run.ri
    step = run.launcher(op)
    scale = 0.0
    for j in range(n_steps):
        ri[xk.R_J0] = j
        step()
        if (j + 1) % CHECK_EVERY == 0 or j + 1 == n_steps:
            peak = run.peak_and_reset()
            if not np.isfinite(peak) or peak >= xk.NOT_FINITE or (scale > 0 and peak > 1e4 * scale) or peak > 1e3:
                raise ExplicitInstabilityError(
                    f"explicit: solution blew up by t = {contact.t_s[j + 1]:.4f} s (max |u| = {peak:.3e}) "
                    f"with dt = {dt:.3e} s; the stable step estimate is {stable:.3e} s"
                )
            scale = max(scale, peak)
        if on_step is not None:
            keep = j + 1 == n_steps or (every and (j + 1) % every == 0)
            on_step(j + 1, op.partition.to_user(run.u_internal()) if keep else None)
    # the records of the last step; its accelerations need one more (unrecorded) advance
    ri[xk.R_J0] = n_steps
    step()
    xk.finish(run.ri, run.rf, run.st)
    return run.histories()
