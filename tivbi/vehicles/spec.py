"""Vehicle specifications: a rigid body on axles, read from TOML or built in Python.

Vehicle frame: x forward from the body's centre of mass (m), y to the left (m),
z up.  Every per-wheel value is given per axle and applies to each wheel of it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from tivbi import validate
from tivbi.errors import InputError


def _number(where: str, name: str, value, *, minimum: float = 0.0, strict: bool = False) -> float:
    return validate.number(f"{where}{name}", value, minimum=None if minimum == -np.inf else minimum, strict=strict)


@dataclass(frozen=True)
class AxleSpec:
    """One axle at ``x_m`` (m, + forward of the CoM) with wheels at ``wheel_y_m`` (m, + left).

    Per wheel: ``unsprung_mass_kg`` (0: the tyre acts on the body directly, and no
    suspension may be given), suspension spring/damper between body and unsprung
    mass (N/m, N s/m), tyre spring/damper between unsprung mass and road (N/m, N s/m).
    """

    x_m: float
    wheel_y_m: tuple[float, ...]
    unsprung_mass_kg: float
    tyre_stiffness_n_per_m: float
    tyre_damping_n_s_per_m: float = 0.0
    suspension_stiffness_n_per_m: float | None = None
    suspension_damping_n_s_per_m: float = 0.0

    def validated(self, index: int) -> AxleSpec:
        where = f"axles[{index}]."
        try:
            y = tuple(float(v) for v in np.atleast_1d(np.asarray(self.wheel_y_m, dtype=float)))
        except (TypeError, ValueError):
            raise InputError(f"{where}wheel_y_m={self.wheel_y_m!r} must be a list of numbers (m)") from None
        if not y or not all(np.isfinite(y)) or len(set(y)) != len(y):
            raise InputError(f"{where}wheel_y_m={self.wheel_y_m!r} must be distinct finite offsets (m), at least one")
        mu = _number(where, "unsprung_mass_kg", self.unsprung_mass_kg)
        ks = self.suspension_stiffness_n_per_m
        if mu > 0.0:
            if ks is None:
                raise InputError(f"{where}suspension_stiffness_n_per_m is required when unsprung_mass_kg > 0")
            ks = _number(where, "suspension_stiffness_n_per_m", ks, strict=True)
        elif ks is not None or self.suspension_damping_n_s_per_m:
            raise InputError(
                f"{where}suspension_* given with unsprung_mass_kg=0: without an unsprung mass the tyre "
                "spring/damper joins the body to the road; give tyre_* only"
            )
        return AxleSpec(
            x_m=_number(where, "x_m", self.x_m, minimum=-np.inf),
            wheel_y_m=y,
            unsprung_mass_kg=mu,
            tyre_stiffness_n_per_m=_number(where, "tyre_stiffness_n_per_m", self.tyre_stiffness_n_per_m, strict=True),
            tyre_damping_n_s_per_m=_number(where, "tyre_damping_n_s_per_m", self.tyre_damping_n_s_per_m),
            suspension_stiffness_n_per_m=ks,
            suspension_damping_n_s_per_m=_number(
                where, "suspension_damping_n_s_per_m", self.suspension_damping_n_s_per_m
            ),
        )


@dataclass(frozen=True)
class VehicleSpec:
    """A linear multibody vehicle: rigid body (heave, pitch, roll as applicable) on axles.

    ``body_mass_kg``; ``pitch_inertia_kg_m2`` about the lateral axis through the CoM,
    required when the wheels are at more than one x; ``roll_inertia_kg_m2`` about the
    longitudinal axis, required when the wheels are at more than one y.
    """

    name: str
    body_mass_kg: float
    axles: tuple[AxleSpec, ...]
    pitch_inertia_kg_m2: float | None = None
    roll_inertia_kg_m2: float | None = None
    description: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"name={self.name!r} must be a non-empty string")
        object.__setattr__(self, "body_mass_kg", _number("", "body_mass_kg", self.body_mass_kg, strict=True))
        axles = tuple(self.axles) if not isinstance(self.axles, AxleSpec) else (self.axles,)
        if not axles or not all(isinstance(a, AxleSpec) for a in axles):
            raise InputError(f"axles={self.axles!r} must be a non-empty sequence of AxleSpec")
        axles = tuple(a.validated(i) for i, a in enumerate(axles))
        object.__setattr__(self, "axles", axles)
        xs = {a.x_m for a in axles}
        ys = {y for a in axles for y in a.wheel_y_m}
        for attr, needed, coords, axis in (
            ("pitch_inertia_kg_m2", len(xs) > 1, xs, "x"),
            ("roll_inertia_kg_m2", len(ys) > 1, ys, "y"),
        ):
            value = getattr(self, attr)
            if needed and value is None:
                raise InputError(f"{attr} is required: the wheels are at several {axis} ({sorted(coords)} m)")
            if not needed and value is not None:
                raise InputError(
                    f"{attr}={value!r} given but every wheel is at {axis}={next(iter(coords))} m: "
                    "that rotation would have no stiffness; leave it out"
                )
            if value is not None:
                object.__setattr__(self, attr, _number("", attr, value, strict=True))

    @classmethod
    def from_dict(cls, data: dict, origin: str = "vehicle spec") -> VehicleSpec:
        """Build from the TOML layout: name, description, source, [body], [[axles]]."""
        top = {"name", "description", "source", "body", "axles"}
        body_keys = {"mass_kg", "pitch_inertia_kg_m2", "roll_inertia_kg_m2"}
        axle_keys = {f.name for f in fields(AxleSpec)}
        _check_keys(origin, data, top)
        for key in ("name", "body", "axles"):
            if key not in data:
                raise InputError(f"{origin}: missing '{key}' (required: name, [body], [[axles]])")
        body = data["body"]
        if not isinstance(body, dict):
            raise InputError(f"{origin}: 'body' must be a table with keys {sorted(body_keys)}")
        _check_keys(f"{origin} [body]", body, body_keys)
        if "mass_kg" not in body:
            raise InputError(f"{origin} [body]: missing 'mass_kg'")
        if not isinstance(data["axles"], list) or not data["axles"]:
            raise InputError(f"{origin}: 'axles' must be a non-empty array of tables ([[axles]])")
        axles = []
        for i, axle in enumerate(data["axles"]):
            _check_keys(f"{origin} axles[{i}]", axle, axle_keys)
            for key in ("x_m", "wheel_y_m", "unsprung_mass_kg", "tyre_stiffness_n_per_m"):
                if key not in axle:
                    raise InputError(f"{origin} axles[{i}]: missing '{key}'")
            axles.append(AxleSpec(**axle))
        return cls(
            name=data["name"],
            body_mass_kg=body["mass_kg"],
            axles=tuple(axles),
            pitch_inertia_kg_m2=body.get("pitch_inertia_kg_m2"),
            roll_inertia_kg_m2=body.get("roll_inertia_kg_m2"),
            description=str(data.get("description", "")),
            source=str(data.get("source", "")),
        )

    @classmethod
    def from_toml(cls, path) -> VehicleSpec:
        """Read a vehicle TOML file (see tivbi/presets/vehicles/ for examples)."""
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        path = Path(path)
        try:
            with path.open("rb") as handle:
                data = tomllib.load(handle)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{path}: not valid TOML: {exc}") from None
        return cls.from_dict(data, origin=str(path))


def _check_keys(where: str, table, accepted: set) -> None:
    if not isinstance(table, dict):
        raise InputError(f"{where} must be a table, got {table!r}")
    unknown = sorted(set(table) - accepted)
    if unknown:
        raise InputError(f"{where}: unknown key(s) {unknown}; accepted: {sorted(accepted)}")
