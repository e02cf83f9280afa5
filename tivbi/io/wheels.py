"""Names of a run's wheels by vehicle and axle ("axle 1 left"), in the order of the
result's wheel arrays (vehicle by vehicle, then the vehicle's own wheel order)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tivbi.errors import InputError
from tivbi.vehicles import load_vehicle

_FOUR = ("left outer", "left inner", "right inner", "right outer")


def axle_wheel_names(vehicle) -> list[str]:
    """'axle 1 left', 'axle 1 right', ... for a :class:`tivbi.vehicles.Vehicle`'s wheels.

    Left and right are the driver's (+y of the vehicle, facing its driving
    direction); an axle with one wheel is named 'axle N', one with four wheels
    'axle N left outer' ... 'right outer', any other count by the wheel's y offset (m)."""
    names = []
    for axle in np.unique(vehicle.wheel_axle):
        ids = np.flatnonzero(vehicle.wheel_axle == axle)
        order = ids[np.argsort(-vehicle.wheel_y_m[ids], kind="stable")]
        if len(ids) == 1:
            sides = {ids[0]: ""}
        elif len(ids) == 2:
            sides = dict(zip(order, (" left", " right")))
        elif len(ids) == 4:
            sides = {w: f" {side}" for w, side in zip(order, _FOUR)}
        else:
            sides = {w: f" at y {vehicle.wheel_y_m[w]:+.2f} m" for w in ids}
        names += [(w, f"axle {axle + 1}{sides[w]}") for w in ids]
    return [name for _, name in sorted(names)]


def wheel_names(case) -> list[str]:
    """The names of the wheels of a case's vehicles, in the result's wheel order; with
    more than one vehicle each is prefixed 'vehicle K (NAME), ' (K from 0, as in ``vehicles[K]``)."""
    out = []
    several = len(case.vehicles) > 1
    for k, vc in enumerate(case.vehicles):
        prefix = f"vehicle {k} ({Path(str(vc.vehicle)).stem}), " if several else ""
        out += [prefix + name for name in axle_wheel_names(load_vehicle(vc.vehicle))]
    return out


def result_wheel_names(result) -> list[str]:
    """:func:`wheel_names` of a run's case, one per wheel of its arrays; 'wheel K' each
    where they cannot be told (a vehicle file no longer readable, a case without vehicles)."""
    n = int(np.shape(result.wheel_y_m)[0])
    try:
        names = wheel_names(result.case) if getattr(result.case, "vehicles", None) else []
    except (InputError, OSError):
        names = []
    return names if len(names) == n else [f"wheel {w}" for w in range(n)]
