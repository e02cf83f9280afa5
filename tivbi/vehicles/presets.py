"""Vehicle presets: TOML files shipped in tivbi/presets/vehicles/, loadable by name."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from tivbi.errors import InputError
from tivbi.vehicles.model import Vehicle
from tivbi.vehicles.spec import VehicleSpec


def _preset_dir():
    return resources.files("tivbi") / "presets" / "vehicles"


def preset_names() -> tuple[str, ...]:
    """Names of the shipped vehicle presets (file stems), sorted."""
    return tuple(sorted(p.name[:-5] for p in _preset_dir().iterdir() if p.name.endswith(".toml")))


def load_spec(name_or_path) -> VehicleSpec:
    """A preset by name (e.g. 'truck-3d-table4') or any vehicle TOML file by path."""
    text = str(name_or_path)
    if text in preset_names():
        with resources.as_file(_preset_dir() / f"{text}.toml") as path:
            return VehicleSpec.from_toml(path)
    path = Path(text)
    if path.suffix == ".toml" and path.is_file():
        return VehicleSpec.from_toml(path)
    raise InputError(f"vehicle {text!r} is neither a preset ({', '.join(preset_names())}) nor a .toml file")


def load_vehicle(name_or_path) -> Vehicle:
    """Build the ``Vehicle`` of a preset name or TOML path."""
    return Vehicle(load_spec(name_or_path))
