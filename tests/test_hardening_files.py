"""Files in and out: --out checked before simulating and replaced as a whole (no stale
frames, no mixed series after a kill), missing or broken input files named with their field."""

import json
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import tivbi.pipeline
from tivbi.cli import main
from tivbi.errors import InputError
from tivbi.io.run_folder import check_out_folder, staged_folder

RUN = ["run", "--preset", "validation-halfcar", "--set", "bridge.element_m=1.0"]


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if a run is simulated (the checks must come first)."""

    def refuse(*args, **kwargs):
        raise AssertionError("simulated before the input was checked")

    monkeypatch.setattr(tivbi.pipeline, "run_case", refuse)


# ---- 4: --out checked before simulating, replaced as a whole ---------------------------------------------


def test_out_under_a_file_is_refused_before_simulating(tmp_path, capsys, no_simulation):
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert main(RUN + ["--out", str(blocker / "run")]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and str(blocker) in err and "not a folder" in err and "Traceback" not in err


def test_unwritable_out_is_refused_before_simulating(tmp_path, capsys, monkeypatch, no_simulation):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    real_access = os.access
    # root may write anywhere: deny as the file system would for another user
    monkeypatch.setattr(
        os,
        "access",
        lambda p, mode: False if (os.fspath(p) == str(locked) and mode & os.W_OK) else real_access(p, mode),
    )
    try:
        assert main(RUN + ["--out", str(locked / "run")]) == 2
    finally:
        locked.chmod(0o700)
    err = capsys.readouterr().err
    assert "--out" in err and str(locked) in err and "not writable" in err and "Traceback" not in err


def test_non_empty_folder_that_is_not_a_run_folder_is_refused_and_left_alone(tmp_path, capsys, no_simulation):
    home = tmp_path / "home"
    home.mkdir()
    (home / "thesis.tex").write_text("years of work")
    assert main(RUN + ["--out", str(home)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "not a tivbi run folder" in err and "summary.json" in err
    assert [p.name for p in home.iterdir()] == ["thesis.tex"]
    assert [p.name for p in tmp_path.iterdir()] == ["home"]  # no staging folder left beside it


def test_current_folder_is_refused(tmp_path, capsys, monkeypatch, no_simulation):
    monkeypatch.chdir(tmp_path)
    assert main(RUN + ["--out", "."]) == 2
    assert "current folder" in capsys.readouterr().err


def test_rerun_into_the_same_out_replaces_the_whole_folder(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(RUN + ["--frames", "8", "--out", str(out)]) == 0
    many = sorted(p.name for p in (out / "vtk").iterdir())
    (out / "left-over.txt").write_text("from an earlier run")
    assert main(RUN + ["--frames", "2", "--out", str(out)]) == 0
    few = sorted(p.name for p in (out / "vtk").iterdir())
    assert len(few) < len(many)
    side = json.loads((out / "vtk" / "bridge.pvd.json").read_text())
    listed = {f for pair in side["files"] for f in pair}
    assert {p for p in few if p.endswith(".vtu")} == listed  # no stale frames beside the new ones
    assert not (out / "left-over.txt").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no staging folders left
    assert (out / "summary.json").is_file()
    printed = capsys.readouterr().out
    assert str(out / "summary.json") in printed  # the paths printed are the final ones


def test_write_series_removes_stale_frames_of_an_earlier_longer_series(tmp_path):
    from tivbi.io.vtk import write_series
    from tivbi.pipeline import bridge_of, simulate_case
    from tivbi.presets.cases import case

    r = simulate_case(
        case("validation-halfcar", speed_kmh=120, fields={"bridge.element_m": 1.0, "output.snapshot_every": 50}),
        "modal",
    )
    model = bridge_of(r.case.bridge).model
    write_series(r, model, tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    (tmp_path / "bridge_0999.vtu").write_text("stale")
    (tmp_path / "bridge_wheels_0999.vtu").write_text("stale")
    (tmp_path / "other_0001.vtu").write_text("someone else's")
    write_series(r, model, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(before + ["other_0001.vtu"])


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two-renames"])
def test_staged_folder_keeps_the_old_folder_on_an_error(tmp_path, monkeypatch, exchange):
    if not exchange:
        monkeypatch.setattr("tivbi.io.run_folder._exchange", lambda a, b: False)
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("old")
    with pytest.raises(RuntimeError, match="boom"):
        with staged_folder(out) as stage:
            (stage / "summary.json").write_text("new")
            raise RuntimeError("boom")
    assert (out / "summary.json").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    with staged_folder(out) as stage:
        (stage / "summary.json").write_text("new")
    assert [p.name for p in out.iterdir()] == ["summary.json"] and (out / "summary.json").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_kill_while_writing_leaves_the_old_complete_folder(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("old")
    (out / "bridge.pvd").write_text("old series")
    script = textwrap.dedent(f"""
        import os, signal
        from tivbi.io.run_folder import staged_folder
        with staged_folder({str(out)!r}) as stage:
            (stage / "summary.json").write_text("new")
            (stage / "bridge_0000.vtu").write_text("new frame")
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", script])
    assert proc.returncode == -signal.SIGKILL
    assert sorted(p.name for p in out.iterdir()) == ["bridge.pvd", "summary.json"]
    assert (out / "summary.json").read_text() == "old" and (out / "bridge.pvd").read_text() == "old series"
    assert len(list(tmp_path.iterdir())) == 2  # the killed run's hidden staging folder
    with staged_folder(out) as stage:  # the next run tidies it away
        (stage / "summary.json").write_text("newer")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert (out / "summary.json").read_text() == "newer"


def test_a_kill_between_the_two_renames_is_recovered(tmp_path):
    # where the atomic exchange is unavailable the old folder is renamed aside first
    out = tmp_path / "run"
    aside = tmp_path / ".run.tivbi-999999999-abc.old"  # a dead process's
    aside.mkdir()
    (aside / "summary.json").write_text("old")
    with staged_folder(out) as stage:
        assert (out / "summary.json").read_text() == "old"  # restored before anything else
        (stage / "summary.json").write_text("new")
    assert (out / "summary.json").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_check_out_folder_accepts_new_empty_and_earlier_run_folders(tmp_path):
    assert check_out_folder(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    (tmp_path / "empty").mkdir()
    check_out_folder(tmp_path / "empty")
    (tmp_path / "earlier").mkdir()
    (tmp_path / "earlier" / "summary.json").write_text("{}")
    (tmp_path / "earlier" / "results.h5").write_text("")
    check_out_folder(tmp_path / "earlier")
    with pytest.raises(InputError, match="--out"):
        check_out_folder(tmp_path / "earlier" / "summary.json")


# ---- 7: missing and broken input files -------------------------------------------------------------------


def test_case_path_that_is_a_folder(tmp_path, capsys):
    assert main(["run", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "case file" in err and str(tmp_path) in err and "is a folder" in err and "Traceback" not in err


def test_case_file_that_is_not_toml_text(tmp_path, capsys):
    path = tmp_path / "case.toml"
    path.write_bytes(b"\xff\xfe\x00binary")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert "case file" in err and str(path) in err and "Traceback" not in err


@pytest.mark.parametrize(
    "content,expected",
    [
        (None, "no such file"),
        ("", "empty"),
        ("x,left,right\n1,x,2\n", "not a CSV table"),
        ("x,left,right\n0,0\n1,0\n", "3 columns"),
    ],
)
def test_measured_profile_problems_name_the_field_and_file(tmp_path, capsys, content, expected):
    path = tmp_path / "profile.csv"
    if content is not None:
        path.write_text(content)
    assert (
        main(
            RUN
            + [
                "--set",
                f"roughness.profile_csv={json.dumps(str(path))}",
                "--frames",
                "0",
                "--out",
                str(tmp_path / "run"),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "roughness.profile_csv" in err and str(path) in err and expected in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    "content,expected",
    [
        (None, "no such file"),
        (b"", "empty"),
        (b'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"', "cannot be read as a mesh"),
        (b"garbage", "cannot be read as a mesh"),
    ],
)
def test_mesh_file_problems_name_the_field_and_file(tmp_path, capsys, content, expected):
    path = tmp_path / "girder.vtu"
    if content is not None:
        path.write_bytes(content)
    assert (
        main(
            ["run", "--preset", "validation-halfcar"]  # no beam field (element_m): it does not apply to a mesh
            + [
                "--set",
                'bridge.kind="mesh"',
                "--set",
                f"bridge.mesh_path={json.dumps(str(path))}",
                "--frames",
                "0",
                "--out",
                str(tmp_path / "run"),
            ]
        )
        == 2
    )
    captured = capsys.readouterr()
    assert "bridge.mesh_path" in captured.err and str(path) in captured.err and expected in captured.err
    assert "Traceback" not in captured.err and "Error: Couldn't" not in captured.out


def test_read_mesh_raises_input_errors_naming_the_file(tmp_path):
    from tivbi.errors import CorruptFileError
    from tivbi.mesh import read_mesh

    with pytest.raises(InputError, match="no such file"):
        read_mesh(tmp_path / "missing.vtu")
    empty = tmp_path / "empty.vtu"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="empty.vtu.*empty"):
        read_mesh(empty)
    broken = tmp_path / "broken.msh"
    broken.write_bytes(b"$MeshFormat\n2.2 1 8\n")
    with pytest.raises(CorruptFileError, match="broken.msh"):
        read_mesh(broken, field="mesh file")
    folder = tmp_path / "folder.vtu"
    folder.mkdir()
    with pytest.raises(InputError, match="is a folder"):
        read_mesh(folder)


def test_measured_roughness_from_csv_names_the_file(tmp_path):
    from tivbi.roughness import MeasuredRoughness

    with pytest.raises(InputError, match="roughness.profile_csv.*no such file"):
        MeasuredRoughness.from_csv(tmp_path / "missing.csv")
    path = tmp_path / "p.csv"
    path.write_text("x,left,right\n0,0,0\n0,1,1\n")
    with pytest.raises(InputError, match="p.csv.*increase strictly"):
        MeasuredRoughness.from_csv(path)
    x = np.linspace(0.0, 10.0, 11)
    np.savetxt(path, np.c_[x, 0 * x, 0 * x], delimiter=",")
    road = MeasuredRoughness.from_csv(path)
    assert road.x_m[-1] == 10.0
    with pytest.raises(InputError, match=r"roughness.profile_csv = .*p.csv.*x = 12.0 m is outside"):
        road.profile(np.array([5.0, 12.0]), 0.0)
