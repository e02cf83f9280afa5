"""Explicit central differences: lumped mass and the Taichi matrix-free K u.

Bridge and vehicles advance with the same step (velocity-Verlet form of the
central-difference method):

    v_{n+1/2} = v_n + dt/2 a_n,   u_{n+1} = u_n + dt v_{n+1/2},
    a_{n+1} = M^-1 (f(u_{n+1}, v_{n+1/2}) - K u_{n+1}),   v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}

(damping and tyre dampers use the half-step velocity). The stable step is
2 / omega_max with omega_max from power iteration on M^-1 K; a step above it,
or a solution that blows up, raises ExplicitInstabilityError with the stable step.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from tivbi.errors import ExplicitInstabilityError, InputError
from tivbi.fem import FreeSystem
from tivbi.vbi.contact import ContactHistory
from tivbi.vbi.deck import DeckPoints
from tivbi.vbi.newmark import Histories


def stable_step_s(system: FreeSystem, safety: float = 0.8) -> float:
    """safety * 2 / omega_max (s), omega_max of M_lumped^-1 K (computed once per system)."""
    return safety * 2.0 / system.max_frequency_rad_s()


@dataclass(frozen=True, eq=False)
class ExplicitBridge:
    """The bridge for :func:`integrate`: its free-DOF system, the output points,
    Rayleigh damping (alpha 1/s, beta s) and the stable step (s, from
    :func:`stable_step_s` with safety 1)."""

    system: FreeSystem
    outputs: DeckPoints
    rayleigh: tuple[float, float] = (0.0, 0.0)
    stable_dt_s: float | None = None

    def full_field(self, u: np.ndarray) -> np.ndarray:
        return u.copy()


def integrate(bridge: ExplicitBridge, contact: ContactHistory, separation: bool = False,
              on_step: Callable[[int, np.ndarray], None] | None = None) -> Histories:
    """Advance bridge + vehicles explicitly (the signature of
    :func:`tivbi.vbi.newmark.integrate`; wheels cannot lift off here)."""
    if separation:
        raise InputError("analysis.separation = true: wheel lift-off is available with the modal and implicit "
                         "methods, not explicit")
    system, outputs = bridge.system, bridge.outputs
    model = system.model
    dt = contact.dt_s
    stable = bridge.stable_dt_s if bridge.stable_dt_s is not None else stable_step_s(system, safety=1.0)
    if dt > stable:
        raise ExplicitInstabilityError(
            f"explicit: dt = {dt:.3e} s exceeds the stable step 2/omega_max = {stable:.3e} s; "
            f"use dt_s <= {0.8 * stable:.3e} s"
        )
    minv = system.inverse_lumped_mass()
    mdiag = system.lumped_mass_diagonal()
    op = model.stiffness_operator()
    alpha, beta = bridge.rayleigh
    n_steps, n_w = contact.n_steps, len(contact.tyre_k)
    k, c, ps, L = contact.tyre_k, contact.tyre_c, contact.static_load_n, contact.L
    pts = contact.points
    mv_inv = np.linalg.inv(contact.M)
    cv = c * contact.speed_x_m_s
    u = np.zeros((model.n_nodes, 6))
    v = np.zeros_like(u)
    y = contact.initial_vehicle_state()
    yv = np.zeros_like(y)

    def accelerations(j, u, v, y, yv):
        flat_u, flat_v = u.ravel(), v.ravel()
        w, ws = pts.weights[j], pts.slopes[j]
        d = pts.dofs[j]
        s = np.einsum("wk,wk->w", w, flat_u[d])
        sd = np.einsum("wk,wk->w", w, flat_v[d])
        ss = np.einsum("wk,wk->w", ws, flat_u[d])
        road, rate = contact.road_m[j], contact.road_rate_m_s[j]
        dyn = k * (s + road) + c * (sd + rate) + cv * ss
        force = ps + dyn - k * (L @ y) - c * (L @ yv)
        f = np.zeros(6 * model.n_nodes)
        np.add.at(f, d.ravel(), -(w * force[:, None]).ravel())
        f = f.reshape(-1, 6)
        ku = op.apply(u + beta * v) if beta else op.apply(u)
        a = minv * (f - ku - alpha * mdiag * v)
        ya = mv_inv @ (L.T @ dyn - contact.K @ y - contact.C @ yv)
        return a, ya, force

    out = Histories.zeros(n_steps, len(outputs.weights), len(y), n_w)
    a, ya, force = accelerations(0, u, v, y, yv)
    out.vehicle_dofs[0], out.force_n[0] = y, force
    scale = 0.0
    for j in range(1, n_steps + 1):
        v += 0.5 * dt * a
        yv += 0.5 * dt * ya
        u += dt * v
        y = y + dt * yv
        a, ya, force = accelerations(j, u, v, y, yv)
        v += 0.5 * dt * a
        yv += 0.5 * dt * ya
        out.deck_m[j] = outputs.deflection(u.ravel())
        out.deck_acceleration_m_s2[j] = outputs.deflection(a.ravel())
        out.vehicle_dofs[j], out.force_n[j] = y, force
        out.vehicle_accelerations[j] = ya
        if j % 50 == 0 or j == n_steps:
            peak = float(np.abs(u).max())
            if not np.isfinite(peak) or (scale > 0 and peak > 1e4 * scale) or peak > 1e3:
                raise ExplicitInstabilityError(
                    f"explicit: solution blew up at t = {contact.t_s[j]:.4f} s (max |u| = {peak:.3e}) "
                    f"with dt = {dt:.3e} s; the stable step estimate is {stable:.3e} s"
                )
            scale = max(scale, peak)
        if on_step is not None:
            on_step(j, u)
    return out
