"""A parameter study: a base case, a grid of conditions (any case field) and a
number of roughness samples (seeds) per condition."""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from tivbi import validate
from tivbi.case import Case, read_toml
from tivbi.errors import InputError


def run_settings(cutoff_hz: float) -> dict:
    """Everything besides the case that changes the result of a run: the study's
    ``cutoff_hz`` (high-pass impact factor), the tivbi version, the sparse solver
    backend (``TIVBI_SOLVER``) and the Taichi arch (``TIVBI_ARCH``)."""
    from tivbi import __version__
    from tivbi.fem.solvers import default_backend

    return {
        "cutoff_hz": float(cutoff_hz),
        "tivbi": __version__,
        "solver": default_backend(),
        "arch": os.environ.get("TIVBI_ARCH", "cpu").strip().lower() or "cpu",
    }


def run_key(case: Case, cutoff_hz: float) -> str:
    """The one place a stored run's key is derived: sha1 (16 hex digits) of the case
    and :func:`run_settings` as sorted JSON. A run is reused only when its key
    matches, so changing any of them recomputes it."""
    text = json.dumps({"case": case.to_dict(), "settings": run_settings(cutoff_hz)}, sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Task:
    """One run: condition index, sample index, the fully specified case and the
    study's high-pass cutoff (Hz)."""

    condition: int
    sample: int
    case: Case
    cutoff_hz: float = 2.0

    @property
    def key(self) -> str:
        """Stable identifier of everything that shapes the result (:func:`run_key`)."""
        return run_key(self.case, self.cutoff_hz)

    @property
    def settings(self) -> dict:
        return run_settings(self.cutoff_hz)


@dataclass(frozen=True)
class Study:
    """``grid``: dotted case field -> list of values (full factorial, in order);
    ``conditions``: an explicit list of {field: value} added after the grid;
    ``samples`` roughness seeds ``seed0 .. seed0 + samples - 1`` per condition;
    ``cutoff_hz`` of the high-pass impact factor (paper Eq. 10)."""

    name: str
    base: Case
    grid: dict = field(default_factory=dict)
    conditions: tuple = ()
    samples: int = 10
    seed0: int = 1
    cutoff_hz: float = 2.0
    origin: str | None = field(default=None, compare=False, repr=False)  # the study file, for messages

    def __post_init__(self):
        o = self.origin

        def at(name):
            return f"{o}: {name}" if o else name

        validate.safe_name(at("study.name"), self.name)
        if not isinstance(self.samples, int) or isinstance(self.samples, bool) or self.samples < 1:
            raise InputError(f"{at('study.samples')} = {self.samples!r}: must be an integer >= 1")
        object.__setattr__(self, "seed0", validate.number("study.seed0", self.seed0, minimum=0, integer=True, origin=o))
        object.__setattr__(
            self, "cutoff_hz", validate.number("study.cutoff_hz", self.cutoff_hz, minimum=0.0, strict=True, origin=o)
        )
        if not isinstance(self.grid, dict):
            raise InputError(f"{at('study.grid')} = {self.grid!r}: must be a table of field = [values]")
        for key, values in self.grid.items():
            if not isinstance(values, list) or not values:
                raise InputError(f"{at(f'study.grid.{key}')} = {values!r}: must be a non-empty list of values")
        for c in self.conditions:
            if not isinstance(c, dict):
                raise InputError(f"{at('study.conditions')}: {c!r} must be a table of field = value")
        for i, values in enumerate(self.condition_list()):  # every field and value now, before any run
            try:
                _check_files(self.base.replace({**values, "roughness.seed": self.seed0 + self.samples - 1}))
            except InputError as exc:
                raise InputError(f"{at(f'study condition {i}')} ({_label(values)}): {exc}") from None

    def condition_list(self) -> list[dict]:
        keys = list(self.grid)
        grid = [dict(zip(keys, combo)) for combo in itertools.product(*self.grid.values())] if keys else []
        out = grid + [dict(c) for c in self.conditions]
        return out or [{}]

    def varied_fields(self) -> list[str]:
        seen = []
        for c in self.condition_list():
            seen += [k for k in c if k not in seen]
        return seen

    def tasks(self) -> list[Task]:
        """Every (condition, sample) run, conditions in order, samples inside."""
        out = []
        for i, cond in enumerate(self.condition_list()):
            for s in range(self.samples):
                out.append(Task(i, s, self.base.replace({**cond, "roughness.seed": self.seed0 + s}), self.cutoff_hz))
        return out

    @classmethod
    def from_dict(cls, data: dict, origin: str = "study") -> Study:
        allowed = {"name", "base", "case", "grid", "conditions", "samples", "seed0", "cutoff_hz"}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise InputError(f"{origin}: unknown field(s) {', '.join(unknown)}; accepted: {', '.join(sorted(allowed))}")
        from tivbi.presets.cases import case as preset_case

        base_name = data.get("base", "paper")
        if not isinstance(base_name, str):
            raise InputError(f"{origin}: base = {base_name!r}: must be a case preset name or a case .toml file")
        base = preset_case(base_name) if not base_name.endswith(".toml") else Case.from_toml(base_name)
        if "case" in data:  # dotted overrides of the base
            if not isinstance(data["case"], dict):
                raise InputError(f"{origin}: case = {data['case']!r}: must be a table of field = value")
            try:
                base = base.replace(data["case"])
            except InputError as exc:
                raise InputError(f"{origin}: [case]: {exc}") from None
        grid = data.get("grid", {})
        conditions = data.get("conditions", ())
        if not isinstance(conditions, (list, tuple)):
            raise InputError(f"{origin}: conditions = {conditions!r}: must be a list of tables ([[conditions]])")
        return cls(
            name=data.get("name", Path(origin).stem),
            base=base,
            grid=dict(grid) if isinstance(grid, dict) else grid,
            conditions=tuple(conditions),
            samples=data.get("samples", 10),
            seed0=data.get("seed0", 1),
            cutoff_hz=data.get("cutoff_hz", 2.0),
            origin=origin,
        )

    @classmethod
    def from_toml(cls, path) -> Study:
        return cls.from_dict(read_toml(path, "study"), origin=str(path))


def _folder():
    return resources.files("tivbi") / "presets" / "studies"


def study_names() -> tuple[str, ...]:
    """Names of the built-in studies."""
    return tuple(sorted(p.name[:-5] for p in _folder().iterdir() if p.name.endswith(".toml")))


def load_study(name_or_path, samples: int | None = None) -> Study:
    """A built-in study by name or a study TOML file; ``samples`` overrides its count."""
    text = str(name_or_path)
    if text in study_names():
        with resources.as_file(_folder() / f"{text}.toml") as path:
            study = Study.from_toml(path)
    elif text.endswith(".toml"):
        study = Study.from_toml(text)
    else:
        raise InputError(f"study {text!r} is neither built in ({', '.join(study_names())}) nor a .toml file")
    if samples is not None:
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise InputError(f"--samples = {samples!r}: must be an integer >= 1")
        study = dataclasses.replace(study, samples=samples)
    return study


def _check_files(case: Case) -> None:
    """The files a case reads exist (checked before a study starts its runs)."""
    if case.roughness.profile_csv is not None:
        validate.existing_file("roughness.profile_csv", case.roughness.profile_csv)
    if case.bridge.kind == "mesh":
        validate.existing_file("bridge.mesh_path", case.bridge.mesh_path)


def _label(values: dict) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in values.items()) or "the base case"
