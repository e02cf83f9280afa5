"""Contact history: where every wheel is at every time step, what the deck and
the road are there, and the vehicles' matrices stacked into one system.

Everything the integrators need per step is computed here once, vectorised over
steps and wheels; the time loops then only index arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from tivbi.vbi.deck import DeckPoints, DeckSurface
from tivbi.vehicles import Traffic


@dataclass(frozen=True)
class ContactHistory:
    """Wheel data on the time grid t_s (N + 1,) for W wheels.

    points: deck interpolation at each wheel, shape (N + 1, W, k): the mean over the
    tyre's contact patch (k = 4 for point contacts);
    road_m / road_rate_m_s: roughness under each wheel and its time derivative
    v_x dr/dx (m, m/s); speed_x_m_s (W,): signed speed along x;
    wheel_x_m (N + 1, W).
    Vehicles (all stacked): M, C, K (n_v x n_v, on a rigid road, tyres included),
    L (W x n_v) with L y = vertical displacement of each tyre's upper end,
    tyre_k, tyre_c (W,), static_load_n (W,).
    """

    t_s: np.ndarray
    dt_s: float
    points: DeckPoints
    road_m: np.ndarray
    road_rate_m_s: np.ndarray
    speed_x_m_s: np.ndarray
    wheel_x_m: np.ndarray
    wheel_y_m: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    L: np.ndarray
    tyre_k: np.ndarray
    tyre_c: np.ndarray
    static_load_n: np.ndarray

    @property
    def n_steps(self) -> int:
        return len(self.t_s) - 1

    def initial_vehicle_state(self) -> np.ndarray:
        """Static equilibrium of the vehicles on the road at t = 0 (the deck is at rest
        and unloaded, so the wheels must start off the deck)."""
        force = self.L.T @ (self.tyre_k * self.road_m[0])
        return np.linalg.solve(self.K, force)


def contact_history(deck: DeckSurface, traffic: Traffic, roads, t_s: np.ndarray) -> ContactHistory:
    """Precompute the contact data of ``traffic`` on ``deck`` at times ``t_s`` (s).

    ``roads``: one tivbi.roughness.Roughness (or None: smooth) per vehicle run.
    """
    x, y = traffic.wheel_positions(t_s)
    y = np.broadcast_to(y, x.shape)
    points = deck.patch_points(x, y, *traffic.wheel_contact_patch_m())
    speed = np.concatenate([np.full(r.vehicle.wheel_x_m.size, r.direction * r.speed_m_s) for r in traffic.runs])
    road = np.zeros_like(x)
    rate = np.zeros_like(x)
    for run, rough in enumerate(roads):
        cols = traffic.wheel_vehicle == run
        if rough is not None:
            road[:, cols] = rough.profile(x[:, cols], y[:, cols])
            rate[:, cols] = rough.slope(x[:, cols], y[:, cols]) * speed[cols]
    vehicles = [r.vehicle for r in traffic.runs]
    L = sla.block_diag(*[v.contact_matrix for v in vehicles])
    return ContactHistory(
        t_s=np.asarray(t_s, dtype=float),
        dt_s=float(t_s[1] - t_s[0]),
        points=points,
        road_m=road,
        road_rate_m_s=rate,
        speed_x_m_s=speed,
        wheel_x_m=x,
        wheel_y_m=np.asarray(y[0]),
        M=sla.block_diag(*[v.M for v in vehicles]),
        C=sla.block_diag(*[v.C for v in vehicles]),
        K=sla.block_diag(*[v.K for v in vehicles]),
        L=np.atleast_2d(L),
        tyre_k=np.concatenate([v.tyre_k_n_per_m for v in vehicles]),
        tyre_c=np.concatenate([v.tyre_c_n_s_per_m for v in vehicles]),
        static_load_n=traffic.static_wheel_loads_n(),
    )
