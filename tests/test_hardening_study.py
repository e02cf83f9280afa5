"""Study stores that cannot go stale, corrupt or be shared by accident: run keys over every
setting, corrupt runs moved aside and recomputed, one writer per folder, bad grids rejected up
front, finished runs kept when one fails."""

import csv
import dataclasses
import os

import numpy as np
import pytest

import tivbi
from tivbi.cli import main
from tivbi.errors import InputError
from tivbi.study import RunStore, load_study, run_study
from tivbi.study.spec import run_key

STUDY = """name = "tiny"
base = "validation-halfcar"
samples = {samples}
cutoff_hz = {cutoff}

[case]
"vehicles.vehicle" = "truck-3d-table4"
"roughness.grade" = "B"
"bridge.element_m" = 1.0
"analysis.approach_m" = 5.0

[grid]
{grid}
"""


def study_file(folder, samples=1, cutoff=2.0, grid='"vehicles.speed_kmh" = [40.0, 80.0]', name="tiny.toml"):
    path = folder / name
    text = STUDY.format(samples=samples, cutoff=cutoff, grid=grid)
    if "profile_csv" in grid:  # a grade does not apply to a measured profile (refused)
        text = text.replace('"roughness.grade" = "B"\n', "")
    path.write_text(text)
    return path


def rows(csv_path):
    with open(csv_path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The tiny study (2 conditions x 1 sample) run once: (study file, out folder, summary.csv bytes)."""
    folder = tmp_path_factory.mktemp("tiny")
    path = study_file(folder)
    out = folder / "out"
    csv_path = run_study(load_study(path), out, progress=False)
    return path, out, csv_path.read_bytes()


# ---- 1: the key of a run covers every setting that changes its result ----------------------------------


def test_run_key_changes_with_cutoff_version_and_solver_and_is_the_task_key(monkeypatch):
    study = load_study("smoke")
    task = study.tasks()[0]
    assert task.key == run_key(task.case, study.cutoff_hz)
    base = run_key(task.case, 2.0)
    assert run_key(task.case, 2.0) == base  # stable
    assert run_key(task.case, 5.0) != base  # study cutoff_hz
    assert dataclasses.replace(study, cutoff_hz=5.0).tasks()[0].key == run_key(task.case, 5.0)
    monkeypatch.setattr(tivbi, "__version__", "99.0.0")
    assert run_key(task.case, 2.0) != base  # code version
    monkeypatch.undo()
    monkeypatch.setenv("TIVBI_SOLVER", "some-other-backend")
    assert run_key(task.case, 2.0) != base  # solver backend
    monkeypatch.undo()
    assert run_key(task.case, 2.0) == base


def test_rerun_with_another_cutoff_into_the_same_out_recomputes(finished, tmp_path, capsys):
    path, out, first = finished
    again = study_file(tmp_path, cutoff=5.0)
    assert main(["study", str(again), "--out", str(out)]) == 0
    new = rows(out / "summary.csv")
    old = list(csv.DictReader(first.decode().splitlines()))
    assert [r["vehicles.speed_kmh"] for r in new] == [r["vehicles.speed_kmh"] for r in old]
    for a, b in zip(old, new):
        assert float(a["impact_factor_mean"]) != float(b["impact_factor_mean"])  # not the stored 2 Hz runs
        # the same simulation, so the deflections agree; only the high-pass cutoff differs
        assert float(a["max_dynamic_deflection_m_max"]) == pytest.approx(
            float(b["max_dynamic_deflection_m_max"]), rel=1e-12
        )
    study = load_study(again)
    store = RunStore(out)
    for t in study.tasks():
        rec = store.load(t.key)
        assert rec["summary"]["impact_factor_method"].startswith("highpass 5 Hz")
        assert rec["settings"]["cutoff_hz"] == 5.0 and rec["settings"]["tivbi"] == tivbi.__version__
    # and back at 2 Hz: the stored 2 Hz runs are reused, giving the first numbers exactly
    assert main(["study", str(path), "--out", str(out)]) == 0
    assert (out / "summary.csv").read_bytes() == first


# ---- 5: corrupt stored runs, one writer per folder ------------------------------------------------------


def test_truncated_stored_run_is_named_moved_aside_and_recomputed(finished, tmp_path, capsys):
    path, done, first = finished
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out)]) == 0
    victim = sorted((out / "runs").glob("*.h5"))[0]
    data = victim.read_bytes()
    victim.write_bytes(data[: len(data) // 3])  # a truncated file
    capsys.readouterr()
    assert main(["study", str(path), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and victim.name in err and "Traceback" not in err
    moved = out / "runs" / "corrupt" / victim.name
    assert moved.is_file() and moved.read_bytes() == data[: len(data) // 3]
    assert victim.is_file() and victim.stat().st_size > len(data) // 3
    assert (out / "summary.csv").read_bytes() == first


def test_stored_run_of_another_program_is_a_corrupt_file_error_naming_it(finished, tmp_path):
    from tivbi.errors import CorruptFileError

    _, out, _ = finished
    store = RunStore(tmp_path)
    store.path("0123456789abcdef").write_text("not hdf5")
    with pytest.raises(CorruptFileError, match="0123456789abcdef.h5"):
        store.load("0123456789abcdef")


def test_second_study_on_a_locked_folder_is_refused_naming_the_lock_and_pid(finished, tmp_path, capsys):
    path, _, _ = finished
    out = tmp_path / "out"
    holder = RunStore(out)
    other_tmp = out / "runs" / ".abc.h5.xyz.tmp"  # the holder's run being written
    other_tmp.write_bytes(b"in progress")
    with holder:
        assert main(["study", str(path), "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert str(holder.lock_path) in err and f"pid {os.getpid()}" in err and "Traceback" not in err
        assert "--out" in err
        assert other_tmp.exists()  # not the second writer's to delete
        assert not list((out / "runs").glob("*.h5"))
    with pytest.raises(RuntimeError, match="lock"):
        holder.remove_partial()  # only the lock holder removes temp files
    with holder:
        holder.remove_partial()
    assert not other_tmp.exists()


def test_study_out_must_be_writable_and_not_a_foreign_folder(finished, tmp_path, capsys):
    path, _, _ = finished
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert main(["study", str(path), "--out", str(blocker / "out")]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "a-file" in err and "not a folder" in err
    home = tmp_path / "home"
    home.mkdir()
    (home / "notes.txt").write_text("mine")
    assert main(["study", str(path), "--out", str(home)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "not a tivbi study folder" in err
    assert sorted(p.name for p in home.iterdir()) == ["notes.txt"]


# ---- 9: bad grid values fail before any run; finished runs survive a failing one ------------------------


@pytest.mark.parametrize(
    "grid,field,value",
    [
        ('"roughness.grade" = ["A", "Z"]', "roughness.grade", "'Z'"),
        ('"vehicles.speed_kmh" = [40.0, -3.0]', "vehicles.speed_kmh", "-3"),
        ('"roughness.tracks" = ["2d", "4d"]', "roughness.tracks", "'4d'"),
        ('"roughness.profile_csv" = ["no-such-profile.csv"]', "roughness.profile_csv", "no-such-profile.csv"),
    ],
)
def test_bad_grid_value_fails_before_any_run(tmp_path, capsys, grid, field, value):
    path = study_file(tmp_path, grid=grid)
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert field in err and value in err and str(path) in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize(
    "text,field",
    [
        ("cutoff_hz = 'two'", "cutoff_hz"),
        ("cutoff_hz = -1.0", "cutoff_hz"),
        ("samples = 1.5", "samples"),
        ("seed0 = -1", "seed0"),
        ('name = "../escape"', "name"),
    ],
)
def test_bad_study_settings_name_the_field(tmp_path, capsys, text, field):
    body = STUDY.format(samples=1, cutoff=2.0, grid='"vehicles.speed_kmh" = [40.0]')
    key = text.split(" = ")[0]
    body = "\n".join(line for line in body.splitlines() if not line.startswith(f"{key} ="))
    path = tmp_path / "bad.toml"
    path.write_text(f"{text}\n{body}\n")
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err


def test_study_toml_that_is_a_folder_or_empty_is_an_input_error(tmp_path, capsys):
    folder = tmp_path / "x.toml"
    folder.mkdir()
    assert main(["study", str(folder)]) == 2
    assert "is a folder" in capsys.readouterr().err
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    assert main(["study", str(empty)]) == 2
    assert "empty" in capsys.readouterr().err


@pytest.mark.parametrize("executor", ["serial", "processes"])
def test_a_failing_run_keeps_the_finished_ones_and_names_the_failed_run(tmp_path, capsys, executor):
    # a measured profile too short for the approach: that run fails while simulating, the other runs
    good = tmp_path / "good.csv"
    x = np.linspace(-60.0, 120.0, 1801)
    np.savetxt(good, np.c_[x, 1e-3 * np.sin(x), 1e-3 * np.cos(x)], delimiter=",")
    short = tmp_path / "short.csv"
    x = np.linspace(0.0, 3.0, 31)
    np.savetxt(short, np.c_[x, 0 * x, 0 * x], delimiter=",")
    grid = f'"roughness.profile_csv" = ["{good}", "{short}"]\n"roughness.grade" = ["none"]'  # no random road
    path = study_file(tmp_path, grid=grid)
    out = tmp_path / "out"
    argv = ["study", str(path), "--out", str(out)] + (["--workers", "2"] if executor == "processes" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "condition 1" in err and "short.csv" in err and "1 of 2 runs are saved" in err
    assert "Traceback" not in err
    study = load_study(path)
    store = RunStore(out)
    assert store.has(study.tasks()[0].key) and not store.has(study.tasks()[1].key)
    assert store.load(study.tasks()[0].key)["summary"]["impact_factor"] > 0.0


def test_run_study_rejects_bad_executor_and_workers(finished, tmp_path):
    path, _, _ = finished
    with pytest.raises(InputError, match="executor.*serial"):
        run_study(load_study(path), tmp_path, executor="threads", progress=False)
    with pytest.raises(InputError, match="workers"):
        run_study(load_study(path), tmp_path, workers=0, progress=False)
