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
from typing import NamedTuple

from tivbi import validate
from tivbi.case import Case, from_folder, read_toml
from tivbi.errors import InputError

#: the case field a study's samples vary
SEED = "roughness.seed"


class StudyField(NamedTuple):
    """One top-level field of a study file: name, default (TOML spelling, or how
    it is chosen), unit (empty: none) and meaning (Markdown)."""

    name: str
    default: object
    unit: str
    meaning: str


#: every top-level field of a study file; :meth:`Study.from_dict` accepts exactly
#: these, with these defaults, and docs/study_file.md is generated from them
FIELDS = (
    StudyField("name", None, "", "the study's name: its folder is `studies/NAME` (default: the file's name)"),
    StudyField(
        "base",
        "paper",
        "",
        "the base case: a case preset (`tivbi presets`) or the path of a case `.toml` file (docs/case_file.md); "
        "file paths here and in `[case]`, `[grid]`, `[[conditions]]` are relative to the study file's folder",
    ),
    StudyField(
        "samples",
        10,
        "",
        f"roughness samples per condition, >= 1: sample s runs with `{SEED}` = seed0 + s (the base case's seed "
        "is replaced); a condition without a random road (grade `none`, a measured `profile_csv`) needs 1",
    ),
    StudyField("seed0", 1, "", "the seed of the first sample, an integer >= 0"),
    StudyField(
        "cutoff_hz",
        2.0,
        "Hz",
        "high-pass cut-off of the impact factor (paper Eq. 10) in summary.csv and the figures, > 0",
    ),
    StudyField(
        "case",
        {},
        "",
        f'`[case]`: dotted case fields set for every run, e.g. `"vehicles.speed_kmh" = 80.0` (not `{SEED}`: use seed0)',
    ),
    StudyField(
        "grid",
        {},
        "",
        "`[grid]`: dotted case field = list of values; every combination is a condition (in order, the last "
        f"field fastest). A grid over `{SEED}` gives each run its seed itself and needs samples = 1",
    ),
    StudyField(
        "conditions",
        [],
        "",
        "`[[conditions]]`: tables of dotted case field = value, each one more condition after the grid's "
        "(no grid and no conditions: the base case alone)",
    ),
)
DEFAULTS = {f.name: f.default for f in FIELDS}


def field_table() -> list[tuple[str, str, str, str]]:
    """Rows (name, default, unit, meaning) of every study-file field, as the docs show them."""
    return [(f.name, _toml(f.default), f.unit, f.meaning) for f in FIELDS]


def _toml(value) -> str:
    if value is None:
        return "(see meaning)"
    if isinstance(value, str):
        return f'"{value}"'
    return {dict: "empty", list: "none"}.get(type(value), repr(value))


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
    ``samples`` roughness seeds ``seed0 .. seed0 + samples - 1`` per condition
    (a condition that sets ``roughness.seed`` itself runs that seed once: it needs
    ``samples = 1``); ``cutoff_hz`` of the high-pass impact factor (paper Eq. 10)."""

    name: str
    base: Case
    grid: dict = field(default_factory=dict)
    conditions: tuple = ()
    samples: int = DEFAULTS["samples"]
    seed0: int = DEFAULTS["seed0"]
    cutoff_hz: float = DEFAULTS["cutoff_hz"]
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
        if self.samples != 1 and any(SEED in c for c in self.condition_list()):
            where = f"study.grid.{SEED}" if SEED in self.grid else f"study.conditions: {SEED}"
            raise InputError(
                f"{at(where)} with study.samples = {self.samples}: the samples would replace the seeds you give; "
                f"accepted: samples = 1 with {SEED} in the grid or conditions (each run its own seed), or "
                f"no {SEED} there and seed0 / samples for the seeds"
            )
        for i, values in enumerate(self.condition_list()):  # every field and value now, before any run
            try:
                case = self._sample_case(values, self.samples - 1)
                _check_files(case)
            except InputError as exc:
                raise InputError(f"{at(f'study condition {i}')} ({_label(values)}): {exc}") from None
            if self.samples > 1 and not _random_road(case):
                why = "roughness.grade = 'none'" if case.roughness.smooth else "a measured roughness.profile_csv"
                raise InputError(
                    f"{at('study.samples')} = {self.samples}: condition {i} ({_label(values)}) has no random road "
                    f"({why}), so its samples would be the same run; accepted: samples = 1, or a random road "
                    "(roughness.grade A-H without a profile_csv)"
                )

    def _sample_case(self, values: dict, sample: int) -> Case:
        """The case of condition ``values``, sample ``sample``: the seed seed0 + sample on
        a random road whose seed the condition does not set."""
        case = self.base.replace(values)
        if SEED in values or not _random_road(case):
            return case
        return case.replace({SEED: self.seed0 + sample})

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
                out.append(Task(i, s, self._sample_case(cond, s), self.cutoff_hz))
        return out

    @classmethod
    def from_dict(cls, data: dict, origin: str = "study", folder=".") -> Study:
        """The study of a table; relative file paths (the base case, case.PATH_FIELDS
        in [case], [grid] and [[conditions]]) are taken from ``folder``."""
        allowed = set(DEFAULTS)
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise InputError(f"{origin}: unknown field(s) {', '.join(unknown)}; accepted: {', '.join(sorted(allowed))}")
        from tivbi.presets.cases import case as preset_case

        base_name = data.get("base", DEFAULTS["base"])
        if not isinstance(base_name, str):
            raise InputError(f"{origin}: base = {base_name!r}: must be a case preset name or a case .toml file")
        base = preset_case(base_name) if not base_name.endswith(".toml") else Case.from_toml(Path(folder) / base_name)
        data = _paths_from(data, folder)
        if "case" in data:  # dotted overrides of the base
            if not isinstance(data["case"], dict):
                raise InputError(f"{origin}: case = {data['case']!r}: must be a table of field = value")
            if SEED in data["case"]:
                raise InputError(
                    f"{origin}: [case] {SEED} = {data['case'][SEED]!r}: the samples set the seed; accepted: "
                    f"seed0 = N (sample s runs seed N + s), or {SEED} in [grid] / [[conditions]] with samples = 1"
                )
            try:
                base = base.replace(data["case"])
            except InputError as exc:
                raise InputError(f"{origin}: [case]: {exc}") from None
        grid = data.get("grid", DEFAULTS["grid"])
        conditions = data.get("conditions", DEFAULTS["conditions"])
        if not isinstance(conditions, (list, tuple)):
            raise InputError(f"{origin}: conditions = {conditions!r}: must be a list of tables ([[conditions]])")
        return cls(
            name=data.get("name", Path(origin).stem),
            base=base,
            grid=dict(grid) if isinstance(grid, dict) else grid,
            conditions=tuple(conditions),
            samples=data.get("samples", DEFAULTS["samples"]),
            seed0=data.get("seed0", DEFAULTS["seed0"]),
            cutoff_hz=data.get("cutoff_hz", DEFAULTS["cutoff_hz"]),
            origin=origin,
        )

    @classmethod
    def from_toml(cls, path) -> Study:
        return cls.from_dict(read_toml(path, "study"), origin=str(path), folder=Path(path).parent)


def _paths_from(data: dict, folder) -> dict:
    """``data`` with the relative file paths of its [case], [grid] and [[conditions]]
    taken from ``folder`` (tables of another shape are left for the checks)."""
    data = dict(data)
    if isinstance(data.get("case"), dict):
        data["case"] = {k: from_folder(k, v, folder) for k, v in data["case"].items()}
    if isinstance(data.get("grid"), dict):
        data["grid"] = {
            k: [from_folder(k, v, folder) for v in values] if isinstance(values, list) else values
            for k, values in data["grid"].items()
        }
    if isinstance(data.get("conditions"), list):
        data["conditions"] = [
            {k: from_folder(k, v, folder) for k, v in c.items()} if isinstance(c, dict) else c
            for c in data["conditions"]
        ]
    return data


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


def _random_road(case: Case) -> bool:
    """Whether the case's road is random (its seed matters): a grade, no measured profile."""
    return not case.roughness.smooth and case.roughness.profile_csv is None


def _label(values: dict) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in values.items()) or "the base case"
