"""The study-file field table (docs/study_file.md is generated from it) is what the loader
accepts and the defaults it applies."""

import pytest

from tivbi.errors import InputError
from tivbi.study.spec import DEFAULTS, field_table, load_study


def test_field_table_names_are_exactly_the_fields_the_loader_accepts(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('base = "validation-halfcar"\nbogus = 1\n')
    with pytest.raises(InputError, match="unknown field") as info:
        load_study(path)
    accepted = str(info.value).split("accepted: ")[1].split(", ")
    assert sorted(accepted) == sorted(name for name, *_ in field_table())


def test_a_study_file_with_only_a_base_gets_the_tables_defaults(tmp_path):
    path = tmp_path / "only_base.toml"
    path.write_text('base = "paper"\n')
    study = load_study(path)
    shown = {name: default for name, default, *_ in field_table()}
    assert (study.samples, study.seed0, study.cutoff_hz) == (10, 1, 2.0)
    assert (shown["samples"], shown["seed0"], shown["cutoff_hz"]) == ("10", "1", "2.0")
    assert study.grid == DEFAULTS["grid"] == {} and list(study.conditions) == DEFAULTS["conditions"] == []
    assert study.name == "only_base" and [t.case.roughness.seed for t in study.tasks()] == list(range(1, 11))
