"""The user documentation cannot rot: the generated file pages equal their definitions,
every field has a description, the links lead somewhere, and the README's walkthrough
and Python blocks run as written."""

import dataclasses
import re
import shlex
import textwrap
from pathlib import Path

import meshio
import pytest

from tivbi import case as case_module
from tivbi import fielddocs
from tivbi.case import STRESS_COMPONENTS, tomllib
from tivbi.cli import main
from tivbi.errors import InputError
from tivbi.mesh import BoxGirder
from tivbi.presets.bridges import paper_girder
from tivbi.templates import template_text
from tivbi.vehicles.spec import VehicleSpec

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
CASE_SECTIONS = {"bridge", "vehicles", "roughness", "analysis", "output"}


def _blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", text, flags=re.S | re.M)


def test_every_field_of_the_validators_dataclasses_has_a_description_and_none_more():
    for cls, docs in fielddocs.DESCRIPTIONS.items():
        names = {f.name for f in dataclasses.fields(cls)}
        assert set(docs) == names, f"{cls.__name__}: undocumented {names - set(docs)}, unknown {set(docs) - names}"
        assert all(d.meaning.strip() for d in docs.values()), cls.__name__
    # every dataclass of a case file is on the case page, so a new table cannot be left out
    in_module = {c for c in vars(case_module).values() if dataclasses.is_dataclass(c) and c.__module__ == "tivbi.case"}
    assert in_module == {cls for _, cls, _ in fielddocs.CASE_TABLES}
    assert set(fielddocs.VEHICLE_KEYS) == {f.name for f in dataclasses.fields(VehicleSpec)}
    assert set(fielddocs.TOML_OVERRIDES) <= {f.name for f in dataclasses.fields(BoxGirder)}


def test_no_description_names_a_case_field_that_does_not_exist():
    fields = {
        prefix.rstrip("."): {f.name for f in dataclasses.fields(cls)}
        for _, cls, prefix in fielddocs.CASE_TABLES
        if prefix
    }
    named = [
        (section, name)
        for docs in fielddocs.DESCRIPTIONS.values()
        for doc in docs.values()
        for section, name in re.findall(r"`([a-z]+)\.([a-z_]+)", doc.meaning)
        if section in CASE_SECTIONS
    ]
    assert named  # the descriptions do refer to other fields (analysis.approach_m, ...)
    missing = [f"{s}.{n}" for s, n in named if n not in fields[s]]
    assert not missing
    # a bare field-like name (`unsprung_mass_kg`) must be a field of some file, or a component value
    known = {f.name for cls in fielddocs.DESCRIPTIONS for f in dataclasses.fields(cls)} | set(STRESS_COMPONENTS)
    bare = {
        token
        for docs in fielddocs.DESCRIPTIONS.values()
        for doc in docs.values()
        for token in re.findall(r"`([a-z][a-z0-9]*(?:_[a-z0-9]+)+)`", doc.meaning)
    }
    assert bare and not bare - known


def test_committed_field_pages_equal_the_text_generated_from_the_definitions():
    assert fielddocs.stale_pages(ROOT) == [], "run python -m tivbi.devtools docs"


def test_bridge_page_marks_as_case_file_overrides_exactly_the_girder_fields_a_toml_value_can_set():
    """A number or a list of numbers (what TOML gives) is accepted for each field the
    page lists under bridge.overrides, and refused for the fields it marks Python."""
    paper = paper_girder()
    toml_values = {"diaphragms": [0.0, 15.0, 30.0], "bearings_y": [0.0]}
    for f in dataclasses.fields(BoxGirder):
        if f.name in fielddocs.TOML_OVERRIDES:
            value = toml_values.get(f.name, getattr(paper, f.name))
            value = list(value) if isinstance(value, tuple) else value
            paper_girder(**{f.name: value})
        else:
            with pytest.raises(InputError, match=f.name):
                paper_girder(**{f.name: {"E": 2e11}})


def test_every_relative_link_in_the_readme_and_docs_points_to_an_existing_file():
    pages = [README, *sorted((ROOT / "docs").glob("*.md")), ROOT / "benchmarks" / "results" / "history.md"]
    broken = []
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            if not (page.parent / target.split("#")[0]).exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not broken


def test_readme_is_at_most_200_lines_and_keeps_the_two_quick_start_commands():
    text = README.read_text()
    assert len(text.splitlines()) <= 200
    quick = _blocks(text.split("## Quick start", 1)[1], "bash")[0]
    commands = [line.split("#")[0].strip() for line in quick.splitlines()]
    assert commands == ["pip install . && tivbi run", 'pip install ".[test]" && python -m pytest']


def _walkthrough() -> list[list[str]]:
    section = README.read_text().split("## Your own case", 1)[1]
    lines = [line.split("#")[0].strip() for line in _blocks(section, "bash")[0].splitlines()]
    return [shlex.split(line) for line in lines if line]


def _run_files_row(name: str) -> str:
    section = README.read_text().split("## What a run writes", 1)[1]
    return next(line for line in section.splitlines() if line.startswith(f"| `{name}` |"))


def _run_files() -> list[str]:
    """The files the README's 'What a run writes' table names."""
    section = README.read_text().split("## What a run writes", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^\| `([^`]+)` \|", section, flags=re.M)


@pytest.mark.slow
def test_readme_walkthrough_runs_as_written_and_writes_the_files_the_readme_names(tmp_path, monkeypatch):
    """Every line of the walkthrough is a tivbi command that exits 0 in an empty
    folder (the templates are on the h = 1 m mesh: no rewriting needed), and the run
    and study folders hold what the README says they hold."""
    monkeypatch.chdir(tmp_path)
    steps = _walkthrough()
    assert all(s[0] == "tivbi" for s in steps)  # nothing the test would skip
    assert {"template", "run", "study"} <= {s[1] for s in steps}
    for argv in steps:
        assert main(argv[1:]) == 0, " ".join(argv)
    files = _run_files()
    assert {"summary.json", "results.h5", "vtk/bridge.pvd"} <= set(files)
    missing = [f for f in files if not (tmp_path / "runs" / "my_case" / f).is_file()]
    assert not missing
    vtk = tmp_path / "runs" / "my_case" / "vtk"
    frames = sorted(p for p in vtk.iterdir() if re.fullmatch(r"bridge_\d+\.vtu", p.name))
    assert len(frames) in range(55, 66)  # "about 60 frames"
    bridge, wheels = meshio.read(frames[0]), meshio.read(vtk / frames[0].name.replace("bridge_", "bridge_wheels_"))
    written = {*bridge.point_data, *bridge.cell_data, *wheels.point_data}
    named = re.findall(r"`([a-z_]+_(?:m|pa|mpa|n))`", _run_files_row("vtk/bridge.pvd"))
    assert named and set(named) <= written
    for name in ("summary.csv", "study.h5"):
        assert (tmp_path / "studies" / "my_study" / name).is_file()
    assert list((tmp_path / "studies" / "my_study" / "figures").glob("*.png"))


@pytest.mark.slow
@pytest.mark.parametrize("page", ["README.md", "docs/development.md"])
def test_python_blocks_of_the_readme_and_development_notes_run_when_pasted(page, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    blocks = _blocks((ROOT / page).read_text(), "python")
    assert blocks
    for code in blocks:
        exec(compile(code, page, "exec"), {})
    out = capsys.readouterr().out
    if page == "README.md":
        peak_mm, mu = map(float, re.search(r"peak ([\d.]+) mm, impact factor (-?[\d.]+)", out).groups())
        assert 1.0 < peak_mm < 5.0 and 0.0 < mu < 1.0  # the paper case at 80 km/h: ~3 mm, mu ~ 0.1-0.2
    else:
        got, exact = map(float, re.search(r"deflection ([\d.]+) mm; P L\^3 / \(48 E I\) = ([\d.]+) mm", out).groups())
        assert got == pytest.approx(exact, rel=1e-3)


def test_readme_web_stress_point_is_the_one_the_case_template_writes():
    section = README.read_text().split("## Your own case", 1)[1].split("\n## ", 1)[0]
    snippet = re.search(r"^( *)```toml\n(.*?)^\1```", section, flags=re.S | re.M).group(2)
    point = tomllib.loads(textwrap.dedent(snippet))["output"]["stresses"][0]
    template = tomllib.loads(template_text("case"))["output"]["stresses"]
    assert point in template and point["part"] == "web" and point["component"] == "tau_web"
