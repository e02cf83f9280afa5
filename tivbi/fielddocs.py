"""Field-by-field pages of the input files, generated from the definitions the
validators use, so the documentation cannot drift from the code.

Field names and defaults come from the dataclasses (:mod:`tivbi.case`,
:mod:`tivbi.vehicles.spec`, :class:`tivbi.mesh.BoxGirder` with the paper preset's
values); units and meanings from the tables here, which a test holds to exactly the
dataclasses' fields. ``python -m tivbi.devtools docs`` writes the pages
(:data:`PAGES`); a test checks that the committed pages equal :func:`pages`.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import NamedTuple

from tivbi.case import (
    BRIDGE_KIND_FIELDS,
    BRIDGE_KINDS,
    METHODS,
    STRESS_COMPONENTS,
    SURFACES,
    AnalysisCase,
    BridgeCase,
    Case,
    OutputCase,
    RoughnessCase,
    StressCase,
    VehicleCase,
)
from tivbi.mesh import VARIANTS, BoxGirder
from tivbi.presets.bridges import paper_girder
from tivbi.roughness import GRADES, TRACK_MODELS
from tivbi.study.spec import field_table
from tivbi.templates import template_text
from tivbi.vehicles.spec import AxleSpec, VehicleSpec


class Doc(NamedTuple):
    """A field's unit (empty: none) and meaning (Markdown)."""

    unit: str
    meaning: str


def _one_of(values) -> str:
    return ", ".join(f"`{v}`" for v in values)


#: per dataclass: field name -> Doc; a test holds each to exactly the class's fields
DESCRIPTIONS: dict[type, dict[str, Doc]] = {
    Case: {
        "name": Doc("", "the case's name: the run folder is `runs/NAME` (letters, digits, `-`, `_`, `.`)"),
        "bridge": Doc("", "the `[bridge]` table (below; [bridge_file.md](bridge_file.md))"),
        "vehicles": Doc("", "one `[[vehicles]]` table per vehicle on the bridge (below)"),
        "roughness": Doc("", "the `[roughness]` table (below)"),
        "analysis": Doc("", "the `[analysis]` table (below)"),
        "output": Doc("", "the `[output]` table and its `[[output.stresses]]` points (below)"),
    },
    BridgeCase: {
        "kind": Doc("", f"{_one_of(BRIDGE_KINDS)}: a shell box girder, a planar beam, or your own mesh file"),
        "preset": Doc("", "box-girder: the preset girder (`paper`: the paper's calibrated 30 m girder)"),
        "h_m": Doc("m", "box-girder: target element size (at most 1; 0.25 is the converged default, 0.5 the paper's)"),
        "variant": Doc("", f"box-girder: {_one_of(VARIANTS)}"),
        "overrides": Doc(
            "SI", "box-girder: girder fields, e.g. `{spans = [30.0, 30.0]}` ([bridge_file.md](bridge_file.md))"
        ),
        "spans_m": Doc("m", "beam: span lengths (continuous over the inner supports)"),
        "ei_n_m2": Doc("N m²", "beam: bending stiffness E I"),
        "mass_kg_per_m": Doc("kg/m", "beam: mass per length"),
        "element_m": Doc("m", "beam: element length"),
        "mesh_path": Doc(
            "",
            "mesh: the path of a tagged quad mesh file (.vtu or .msh with its .json sidecar), "
            "relative to the case file's folder",
        ),
    },
    VehicleCase: {
        "vehicle": Doc(
            "",
            "a vehicle preset (`tivbi presets`) or the path of a vehicle file ([vehicle_file.md](vehicle_file.md)), "
            "relative to the case file's folder",
        ),
        "speed_kmh": Doc("km/h", "speed, > 0"),
        "lane_y_m": Doc("m", "lane centre line across the deck (+ left of the bridge's centre line)"),
        "direction": Doc("", "`1` towards +x, `-1` towards −x"),
        "start_x_m": Doc(
            "m", "x of the centre of mass at t = 0; none: the leading axle `analysis.approach_m` before the deck"
        ),
        "contact_length_m": Doc(
            "m", "tyre contact length along the road, 0 to 1; each tyre force is spread evenly over it (0: a point)"
        ),
        "contact_width_m": Doc("m", "tyre contact width across the road, 0 to 1 (with the length: a rectangle)"),
    },
    RoughnessCase: {
        "grade": Doc("", f"ISO 8608 class, one of {_one_of(GRADES)}, or `none` (a smooth road)"),
        "tracks": Doc(
            "", f"{_one_of(TRACK_MODELS)}: `2d` the same profile under both wheel tracks, `3d` different ones"
        ),
        "seed": Doc("", "random seed of the road; vehicle i gets seed + 1000 i"),
        "n_harmonics": Doc("", "harmonics of the random road (paper Eq. 4), ≥ 16"),
        "patch_m": Doc("m", "moving average of the road over a tyre contact patch, 0 to 1 (0: none)"),
        "profile_csv": Doc(
            "",
            "a measured profile (CSV columns x, left, right in m) instead of the random road; "
            "a path relative to the case file's folder",
        ),
    },
    AnalysisCase: {
        "method": Doc("", f"{_one_of(METHODS)}: modal superposition, or all DOFs implicitly or explicitly"),
        "dt_s": Doc("s", "time step; none: 1/(20 f_cut), on rough roads also ≤ 1/(8 v n_max), n_max = 2.83 cycles/m"),
        "approach_m": Doc("m", "rigid approach slab before the deck"),
        "free_vibration_s": Doc("s", "time simulated after the last axle leaves the bridge"),
        "cutoff_hz": Doc(
            "Hz", "modal: highest mode kept; none: max(30 Hz, 2.5 × highest vehicle frequency, v × 2.83 / 2)"
        ),
        "n_modes": Doc("", "modal: the number of modes instead of `analysis.cutoff_hz`; none: by the cut-off"),
        "damping_ratio": Doc("", "bridge damping ratio, Rayleigh at the first two modes (0: none, as the paper), < 1"),
        "separation": Doc("", "`true`: wheels may lift off the deck (modal, implicit)"),
        "static_correction": Doc("", "modal: add the static flexibility of the modes above the cut-off"),
        "mass": Doc("", "`consistent` or `lumped` mass for the modal and implicit methods (explicit: always lumped)"),
    },
    OutputCase: {
        "points_m": Doc(
            "m",
            "deck points `[[x, y], ...]` whose vertical displacement is recorded; "
            "none: mid-span of the first span, y = 0",
        ),
        "snapshot_every": Doc(
            "steps",
            "full-field snapshots every N steps for the ParaView series (0: none; `tivbi run --frames` sets it)",
        ),
        "stresses": Doc("", "stress monitoring points: `[[output.stresses]]` tables (below)"),
    },
    StressCase: {
        "name": Doc("", "the point's name in the printout, summary.json and results.h5; names must differ"),
        "x_m": Doc("m", "x of the point (along the bridge from the first support)"),
        "y_m": Doc("m", "y of the point (across, + left of the centre line)"),
        "z_m": Doc("m", "z of the point (0: the top slab's mid-plane, − down); none: the nearest element in x, y"),
        "part": Doc(
            "",
            "the part whose element nearest the point is taken: `top`, `bottom`, `web`, `diaphragm`, "
            "`tendon`; none: any",
        ),
        "surface": Doc("", f"shell surface, {_one_of(SURFACES)} (none: `mid`); leave it out for component `N`"),
        "component": Doc(
            "Pa (N)",
            f"{_one_of(STRESS_COMPONENTS)}: global, element-frame, von Mises, a web's shear, a truss or "
            "beam force ([stresses.md](stresses.md))",
        ),
        "detail_category": Doc("MPa", "EN 1993-1-9 detail category Δσ_C: the fatigue damage per crossing is reported"),
    },
    VehicleSpec: {
        "name": Doc("", "the vehicle's name"),
        "description": Doc("", "one line on what it is"),
        "source": Doc("", "where the values come from"),
        "body_mass_kg": Doc("kg", "the body's (sprung) mass"),
        "pitch_inertia_kg_m2": Doc(
            "kg m²",
            "about the lateral axis through the centre of mass: required when the axles are at several x, "
            "refused otherwise",
        ),
        "roll_inertia_kg_m2": Doc(
            "kg m²", "about the longitudinal axis: required when the wheels are at several y, refused otherwise"
        ),
        "axles": Doc("", "one `[[axles]]` table per axle (below; at least one)"),
    },
    AxleSpec: {
        "x_m": Doc("m", "the axle's x, + ahead of the centre of mass"),
        "wheel_y_m": Doc("m", "y of each of its wheels, + left, distinct"),
        "unsprung_mass_kg": Doc(
            "kg", "per wheel; 0: the tyre acts on the body directly and no suspension may be given"
        ),
        "tyre_stiffness_n_per_m": Doc("N/m", "per wheel, > 0"),
        "tyre_damping_n_s_per_m": Doc("N s/m", "per wheel"),
        "suspension_stiffness_n_per_m": Doc(
            "N/m", "per wheel, between the body and the unsprung mass: required when `unsprung_mass_kg` > 0"
        ),
        "suspension_damping_n_s_per_m": Doc("N s/m", "per wheel, beside the suspension spring"),
    },
    BoxGirder: {
        "spans": Doc("m", "span lengths between supports; several spans: a continuous girder"),
        "overhang": Doc("m", "girder length beyond the first and the last support"),
        "height": Doc("m", "overall height, top of the top slab to the bottom face of the bottom slab"),
        "top_width": Doc("m", "top slab (deck) width"),
        "top_thickness": Doc("m", "top slab thickness"),
        "bottom_width": Doc("m", "bottom slab width between the web mid-surfaces"),
        "bottom_thickness": Doc("m", "bottom slab thickness"),
        "web_slope": Doc("", "horizontal outward run of each web per unit rise (0: vertical), in [−1, 1]"),
        "web_thickness": Doc("m", "steel web plate thickness"),
        "corrugation": Doc(
            "m", 'web corrugation (flat, inclined, depth, phase); in a case file: `variant = "flat-web"` for none'
        ),
        "diaphragms": Doc(
            "m", "x of the transverse diaphragms; none: at every support and the third points of every span"
        ),
        "diaphragm_thickness": Doc("m", "thickness of the diaphragms away from the supports"),
        "support_diaphragm_thickness": Doc("m", "thickness of the diaphragms at the supports"),
        "bearings_y": Doc("m", "y of the bearings at each support; none: every bottom-slab node of the support line"),
        "tendons": Doc("", "external tendons (trusses between diaphragms, no prestress force)"),
        "slab_material": Doc("Pa, kg/m³", "top slab material (E, ν, ρ)"),
        "bottom_material": Doc("Pa, kg/m³", "bottom slab material"),
        "web_material": Doc("Pa, kg/m³", "web material"),
        "diaphragm_material": Doc("Pa, kg/m³", "diaphragm material"),
    },
}

#: BoxGirder fields a case file's ``bridge.overrides`` can set (numbers and lists of
#: numbers); the others hold Python objects (tivbi.presets.bridge(..., field=...))
TOML_OVERRIDES = (
    "spans",
    "overhang",
    "height",
    "top_width",
    "top_thickness",
    "bottom_width",
    "bottom_thickness",
    "web_slope",
    "web_thickness",
    "diaphragms",
    "diaphragm_thickness",
    "support_diaphragm_thickness",
    "bearings_y",
)

#: where each VehicleSpec field sits in a vehicle file
VEHICLE_KEYS = {
    "name": "name",
    "description": "description",
    "source": "source",
    "body_mass_kg": "[body] mass_kg",
    "pitch_inertia_kg_m2": "[body] pitch_inertia_kg_m2",
    "roll_inertia_kg_m2": "[body] roll_inertia_kg_m2",
    "axles": "[[axles]]",
}

#: case tables in page order: heading, dataclass, prefix of the dotted names
CASE_TABLES = (
    ("Top level", Case, ""),
    ("`[bridge]`", BridgeCase, "bridge."),
    ("`[[vehicles]]`", VehicleCase, "vehicles."),
    ("`[roughness]`", RoughnessCase, "roughness."),
    ("`[analysis]`", AnalysisCase, "analysis."),
    ("`[output]`", OutputCase, "output."),
    ("`[[output.stresses]]`", StressCase, ""),
)

GENERATED = "<!-- generated by `python -m tivbi.devtools docs` from the validators' definitions; do not edit -->"


def _value(value) -> str:
    """A default in TOML spelling."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, float):
        return f"{value:.4g}".replace("e+", "e") if abs(value) >= 1e5 else repr(value)
    if isinstance(value, (list, tuple)):
        if any(dataclasses.is_dataclass(v) for v in value):
            return f"{len(value)} table(s)"
        return "`[" + ", ".join(_value(v).strip("`") for v in value) + "]`"
    if isinstance(value, dict):
        return "`{}`" if not value else f"`{value}`"
    if dataclasses.is_dataclass(value):
        return ", ".join(f"{f.name} {_value(getattr(value, f.name))}" for f in dataclasses.fields(value))
    return str(value)


def _default(f: dataclasses.Field) -> str:
    if f.default is not dataclasses.MISSING:
        value = f.default
    elif f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
    else:
        return "required"
    if dataclasses.is_dataclass(value):
        return "table"
    return _value(value)


def _table(cls, name_of, only=None) -> str:
    """A Markdown table of the fields of ``cls`` (those in ``only``, in its order): name
    (``name_of``), default, unit, meaning."""
    docs = DESCRIPTIONS[cls]
    rows = ["| field | default | unit | meaning |", "|---|---|---|---|"]
    by_name = {f.name: f for f in dataclasses.fields(cls)}
    for f in (by_name[n] for n in only) if only is not None else by_name.values():
        doc = docs[f.name]
        rows.append(f"| {name_of(f.name)} | {_default(f)} | {doc.unit} | {doc.meaning} |")
    return "\n".join(rows)


def case_page() -> str:
    """docs/case_file.md: every field of a case file."""
    parts = [
        "# Case files",
        "",
        GENERATED,
        "",
        "A case is a TOML file: `tivbi run my_case.toml`. Every field has a default and is checked",
        "where it enters (a wrong name or value stops the run with exit status 2 and a message",
        "naming the field, the value and what is accepted). `tivbi template case` writes a",
        "commented example; `tivbi run` without a file runs the paper's case,",
        "[tivbi/presets/cases/paper.toml](../tivbi/presets/cases/paper.toml). The dotted names",
        "(`vehicles.speed_kmh`) are what `tivbi run --set FIELD=VALUE` and a study's `[case]`",
        "and `[grid]` tables take; a `vehicles.` field applies to every vehicle, `vehicles.0.…`",
        "to the first. SI units, except the speed in km/h.",
    ]
    for heading, cls, prefix in CASE_TABLES:
        only = ("name",) if cls is Case else None  # the other top-level fields are the tables below
        parts += ["", f"## {heading}", "", _table(cls, lambda n, p=prefix: f"`{p}{n}`", only)]
    parts += [
        "",
        "Stresses are those the vehicles cause (the bridge's self-weight and prestress are not",
        "included), in Pa (component `N`: a force in N, tension positive).",
        "",
        "## Example (`tivbi template case`)",
        "",
        "```toml",
        template_text("case").rstrip(),
        "```",
        "",
    ]
    return "\n".join(parts)


def vehicle_page() -> str:
    """docs/vehicle_file.md: every key of a vehicle file."""
    parts = [
        "# Vehicle files",
        "",
        GENERATED,
        "",
        "A vehicle is a rigid body on axles (a linear multibody model: body heave, pitch and roll",
        "where the wheels need them, one unsprung mass per wheel), in a TOML file named by a case's",
        '`[[vehicles]] vehicle = "my_truck.toml"`. Vehicle frame: x forward from the body\'s',
        "centre of mass, y to the left, z up. Per-wheel values are given once per axle and apply to",
        "each wheel of it. Unknown or missing keys and unphysical values stop the run with exit",
        "status 2 naming the key. `tivbi template vehicle` writes a commented example; the presets",
        "(`tivbi presets`) are in [tivbi/presets/vehicles/](../tivbi/presets/vehicles/); the model,",
        "its frequencies and the presets: [roughness_vehicles.md](roughness_vehicles.md).",
        "",
        "## Top level and `[body]`",
        "",
        _table(VehicleSpec, lambda n: f"`{VEHICLE_KEYS[n]}`", VEHICLE_KEYS),
        "",
        "## `[[axles]]`",
        "",
        _table(AxleSpec, lambda n: f"`{n}`"),
        "",
        "Static wheel loads follow from gravity (g = 9.81 m/s²): the lever rule for two axles, the",
        "suspension stiffnesses for three or more.",
        "",
        "## Example (`tivbi template vehicle`)",
        "",
        "```toml",
        template_text("vehicle").rstrip(),
        "```",
        "",
    ]
    return "\n".join(parts)


def bridge_page() -> str:
    """docs/bridge_file.md: a case's ``[bridge]`` table, its kinds and the girder fields."""
    paper = paper_girder("corrugated")
    docs = DESCRIPTIONS[BridgeCase]
    defaults = {f.name: _default(f) for f in dataclasses.fields(BridgeCase)}
    parts = [
        "# The bridge (`[bridge]` in a case file)",
        "",
        GENERATED,
        "",
        f"`bridge.kind` is one of {_one_of(BRIDGE_KINDS)}; each kind reads its own fields (another",
        "kind's field set to anything but its default is refused):",
        "",
        "- `box-girder`: a shell model of a single-cell box girder, the paper's calibrated 30 m",
        "  corrugated steel web girder by default ([box_girder.md](box_girder.md)); meshed at `h_m`.",
        "- `beam`: simply supported Euler–Bernoulli spans (continuous over inner supports), planar:",
        "  fast, for checks and studies of the vehicle.",
        "- `mesh`: your own tagged quad mesh, read by `tivbi.mesh.read_mesh` (part tags, sections in",
        "  its JSON sidecar, node sets `support_0`, `support_1`, …; the deck is part `top`;",
        "  [box_girder.md](box_girder.md#parts-sections-files)).",
        "",
        "| kind | field | default | unit | meaning |",
        "|---|---|---|---|---|",
        f"| all | `bridge.kind` | {defaults['kind']} |  | {docs['kind'].meaning} |",
    ]
    for kind, names in BRIDGE_KIND_FIELDS.items():
        parts += [f"| {kind} | `bridge.{n}` | {defaults[n]} | {docs[n].unit} | {docs[n].meaning} |" for n in names]
    parts += [
        "",
        "## Girder fields (`bridge.overrides`)",
        "",
        "`overrides` replaces fields of the box girder, e.g.",
        "`overrides = {spans = [30.0, 30.0], diaphragms = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]}`",
        "(a two-span continuous girder). Coordinates: x along the bridge from the first support,",
        "y across from the centre line, z up from the top slab's mid-plane. The values below are the",
        '`paper` preset\'s (`variant = "corrugated"`; the other variants change the bottom slab or',
        "the webs and add stiffeners, [box_girder.md](box_girder.md#stiffeners-and-variants)).",
        "Fields marked Python hold objects: set them through",
        '`tivbi.presets.bridge("paper", h=..., FIELD=...)`, not in a case file.',
        "",
        "| field | paper preset | unit | meaning | in a case file |",
        "|---|---|---|---|---|",
    ]
    girder_docs = DESCRIPTIONS[BoxGirder]
    for f in dataclasses.fields(BoxGirder):
        value = getattr(paper, f.name)
        shown = f"{len(value)} draped tendons" if f.name == "tendons" else _value(value)
        where = "`bridge.overrides`" if f.name in TOML_OVERRIDES else "Python"
        doc = girder_docs[f.name]
        parts.append(f"| `{f.name}` | {shown} | {doc.unit} | {doc.meaning} | {where} |")
    parts.append("")
    return "\n".join(parts)


def study_page() -> str:
    """docs/study_file.md: every field of a study file (tivbi.study.spec.field_table)."""
    parts = [
        "# Study files",
        "",
        GENERATED,
        "",
        "A study runs one base case under many conditions: `tivbi study my_study.toml` (or a",
        "built-in study by name: `tivbi presets`). Every combination of the `[grid]` values, then",
        "each `[[conditions]]` table, is a condition; each condition runs `samples` times with the",
        "roughness seeds seed0, seed0 + 1, …. The output folder (`studies/NAME`, or `--out`) holds",
        "`summary.csv` (one row per condition: its fields and the mean, max, min and std of each",
        "number over the samples), `code_basis.json` (the span, frequency and axles of the design-code",
        "figure),",
        "`study.h5` (every run's histories), `figures/` and the runs; rerunning the study skips",
        "the runs already done. Unknown fields and bad values stop it with exit status 2 before",
        "any run. Field names in `[case]`, `[grid]` and `[[conditions]]` are a case's dotted",
        "fields ([case_file.md](case_file.md)).",
        "",
        "| field | default | unit | meaning |",
        "|---|---|---|---|",
        *(f"| `{name}` | {default} | {unit} | {meaning} |" for name, default, unit, meaning in field_table()),
        "",
        "## Example (`tivbi template study`)",
        "",
        "```toml",
        template_text("study").rstrip(),
        "```",
        "",
    ]
    return "\n".join(parts)


#: page (relative to the repository root) -> the function that writes its text
PAGES = {
    "docs/case_file.md": case_page,
    "docs/vehicle_file.md": vehicle_page,
    "docs/bridge_file.md": bridge_page,
    "docs/study_file.md": study_page,
}


def pages() -> dict[str, str]:
    """Every generated page: path relative to the repository root -> text."""
    return {path: make() for path, make in PAGES.items()}


def write_pages(root) -> list[Path]:
    """Write :func:`pages` under the repository ``root``; the paths written."""
    out = []
    for rel, text in pages().items():
        path = Path(root) / rel
        path.write_text(text)
        out.append(path)
    return out


def stale_pages(root) -> list[str]:
    """The pages under ``root`` that differ from :func:`pages` (or are missing)."""
    return [
        rel
        for rel, text in pages().items()
        if not (Path(root) / rel).is_file() or (Path(root) / rel).read_text() != text
    ]
