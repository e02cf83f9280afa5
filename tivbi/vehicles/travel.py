"""Vehicles travelling along the bridge axis: wheel positions at any time.

Global frame: x along the road (m), y across it (m); the paper's Eq. (6) with zero
acceleration: X_i(t) = X_i0 + V t.  A vehicle with ``direction = -1`` faces -x, so
its offsets are turned by 180 degrees (its left wheels lie at smaller y).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tivbi import validate
from tivbi.errors import InputError
from tivbi.vehicles.model import Vehicle


def kmh_to_m_s(speed_kmh) -> float:
    """Convert a speed in km/h to m/s (non-negative)."""
    v = float(speed_kmh)
    if not np.isfinite(v) or v < 0.0:
        raise InputError(f"speed_kmh={speed_kmh!r} must be a non-negative finite number (km/h)")
    return v / 3.6


@dataclass(frozen=True, eq=False)
class VehicleRun:
    """A vehicle driving at constant ``speed_m_s`` (m/s, >= 0) in ``direction`` +1 or -1.

    ``lane_y_m``: y of its centre line (m); ``start_x_m``: x of its centre of mass at
    t = 0 (m); ``contact_length_m`` / ``contact_width_m``: each tyre's contact patch
    along x / across (m; 0 and 0: a point contact), over which its force is spread
    evenly.
    """

    vehicle: Vehicle
    speed_m_s: float
    lane_y_m: float = 0.0
    direction: int = 1
    start_x_m: float = 0.0
    contact_length_m: float = 0.0
    contact_width_m: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, Vehicle):
            raise InputError(f"vehicle={self.vehicle!r} must be a tivbi.vehicles.Vehicle")
        v = float(self.speed_m_s)
        if not np.isfinite(v) or v < 0.0:
            raise InputError(f"speed_m_s={self.speed_m_s!r} must be >= 0 m/s; drive the other way with direction=-1")
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise InputError(f"direction={self.direction!r} must be +1 (towards +x) or -1 (towards -x)")
        for name in ("lane_y_m", "start_x_m"):
            value = float(getattr(self, name))
            if not np.isfinite(value):
                raise InputError(f"{name}={getattr(self, name)!r} must be finite (m)")
            object.__setattr__(self, name, value)
        for name in ("contact_length_m", "contact_width_m"):
            object.__setattr__(self, name, validate.number(name, getattr(self, name), minimum=0.0, unit="m"))
        object.__setattr__(self, "speed_m_s", v)

    def com_x_m(self, t_s) -> np.ndarray:
        """x of the centre of mass (m) at times t_s (s)."""
        return self.start_x_m + self.direction * self.speed_m_s * np.asarray(t_s, dtype=float)

    def wheel_positions(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of every wheel (m): x has shape t.shape + (n_wheels,), y (n_wheels,)."""
        x = self.com_x_m(t_s)[..., None] + self.direction * self.vehicle.wheel_x_m
        return x, self.lane_y_m + self.direction * self.vehicle.wheel_y_m


@dataclass(frozen=True, eq=False)
class Traffic:
    """Several vehicles at once; wheels are numbered vehicle by vehicle."""

    runs: tuple[VehicleRun, ...]
    wheel_vehicle: np.ndarray = field(init=False, repr=False)
    wheel_index: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        runs = (self.runs,) if isinstance(self.runs, VehicleRun) else tuple(self.runs)
        if not runs or not all(isinstance(r, VehicleRun) for r in runs):
            raise InputError(f"runs={self.runs!r} must be a non-empty sequence of VehicleRun")
        counts = [r.vehicle.wheel_x_m.size for r in runs]
        object.__setattr__(self, "runs", runs)
        object.__setattr__(self, "wheel_vehicle", np.repeat(np.arange(len(runs)), counts))
        object.__setattr__(self, "wheel_index", np.concatenate([np.arange(c) for c in counts]))

    def wheel_positions(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of all wheels (m): x shape t.shape + (total wheels,), y (total wheels,)."""
        xs, ys = zip(*(r.wheel_positions(t_s) for r in self.runs))
        return np.concatenate(xs, axis=-1), np.concatenate(ys)

    def wheel_contact_patch_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Tyre contact length along x and width across of every wheel (m), in the same order."""
        n = [r.vehicle.wheel_x_m.size for r in self.runs]
        return (
            np.repeat([r.contact_length_m for r in self.runs], n).astype(float),
            np.repeat([r.contact_width_m for r in self.runs], n).astype(float),
        )

    def static_wheel_loads_n(self) -> np.ndarray:
        """Static load of every wheel (N), in the same order."""
        return np.concatenate([r.vehicle.static_wheel_loads_n for r in self.runs])
