"""Case presets: TOML files in tivbi/presets/cases/, with keyword overrides."""

from __future__ import annotations

from importlib import resources

from tivbi.case import Case
from tivbi.errors import InputError

#: keyword -> dotted case field, for presets.case(name, **overrides)
ALIASES = {
    "speed_kmh": "vehicles.speed_kmh",
    "vehicle": "vehicles.vehicle",
    "lane_y_m": "vehicles.lane_y_m",
    "contact_length_m": "vehicles.contact_length_m",
    "contact_width_m": "vehicles.contact_width_m",
    "grade": "roughness.grade",
    "tracks": "roughness.tracks",
    "seed": "roughness.seed",
    "method": "analysis.method",
    "dt_s": "analysis.dt_s",
    "n_modes": "analysis.n_modes",
    "cutoff_hz": "analysis.cutoff_hz",
    "damping_ratio": "analysis.damping_ratio",
    "separation": "analysis.separation",
    "free_vibration_s": "analysis.free_vibration_s",
    "h": "bridge.h_m",
    "h_m": "bridge.h_m",
    "variant": "bridge.variant",
}


def _folder():
    return resources.files("tivbi") / "presets" / "cases"


def case_names() -> tuple[str, ...]:
    """Names of the shipped case presets."""
    return tuple(sorted(p.name[:-5] for p in _folder().iterdir() if p.name.endswith(".toml")))


def case(name: str = "paper", **overrides) -> Case:
    """A preset case with overrides: aliases (speed_kmh, grade, tracks, seed, method,
    dt_s, h, variant, ...) or dotted fields passed as a dict in ``fields``."""
    if name not in case_names():
        raise InputError(f"case preset {name!r} is unknown; accepted: {', '.join(case_names())}")
    with resources.as_file(_folder() / f"{name}.toml") as path:
        base = Case.from_toml(path)
    dotted = dict(overrides.pop("fields", {}) or {})
    for key, value in overrides.items():
        if key not in ALIASES:
            raise InputError(f"case override {key!r} is unknown; accepted: {', '.join(sorted(ALIASES))}, fields=")
        dotted[ALIASES[key]] = value
    return base.replace(dotted) if dotted else base
