"""Hostile study inputs: a grid over the roughness seed, duplicate conditions, an unreachable
Dask scheduler, a torn bridge-store file, a thousand workers, and progress written to a file."""

import csv
import time

import h5py
import pytest

from tivbi.cli import main
from tivbi.errors import InputError, ResourceError
from tivbi.study import execute, load_study, run_study

STUDY = """name = "hostile"
base = "validation-halfcar"
samples = {samples}

[case]
"vehicles.vehicle" = "truck-3d-table4"
"roughness.grade" = "B"
"bridge.element_m" = 1.0
"analysis.approach_m" = 5.0
{case}
[grid]
{grid}
{conditions}
"""


def study_file(folder, grid='"vehicles.speed_kmh" = [40.0, 80.0]', samples=1, case="", conditions=""):
    path = folder / "hostile.toml"
    path.write_text(STUDY.format(samples=samples, grid=grid, case=case, conditions=conditions))
    return path


def rows(out):
    with open(out / "summary.csv") as f:
        return list(csv.DictReader(f))


# ---- a grid over the seed -----------------------------------------------------------------------------


def test_grid_over_the_seed_with_one_sample_runs_each_seed_and_writes_study_h5(tmp_path, capsys):
    path = study_file(tmp_path, grid='"roughness.seed" = [1, 2]')
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out)]) == 0
    table = rows(out)
    assert [r["roughness.seed"] for r in table] == ["1", "2"]
    factors = [float(r["impact_factor_mean"]) for r in table]
    assert factors[0] != factors[1]  # two roads, two impact factors (not one seed twice)
    study = load_study(path)
    assert [t.case.roughness.seed for t in study.tasks()] == [1, 2]
    with h5py.File(out / "study.h5") as f:
        assert sorted(f["runs"]) == sorted(t.key for t in study.tasks())


def test_grid_over_the_seed_with_several_samples_is_refused_naming_both_fields(tmp_path, capsys):
    path = study_file(tmp_path, grid='"roughness.seed" = [1, 2]', samples=2)
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "roughness.seed" in err and "samples = 2" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    with pytest.raises(InputError, match="samples"):  # --samples 2 on a seed grid of samples = 1
        load_study(study_file(tmp_path, grid='"roughness.seed" = [1, 2]'), samples=2)


def test_samples_of_a_condition_without_a_random_road_are_refused_not_run_as_copies(tmp_path, capsys):
    path = study_file(tmp_path, grid='"roughness.grade" = ["B", "none"]', samples=2)
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "study.samples = 2: condition 1 (roughness.grade = 'none') has no random road" in err
    smooth = load_study(study_file(tmp_path, grid='"roughness.grade" = ["B", "none"]', samples=1))
    assert [t.case.roughness.seed for t in smooth.tasks()] == [1, 1]


def test_seed_in_the_case_table_is_refused_pointing_to_seed0(tmp_path, capsys):
    path = study_file(tmp_path, case='"roughness.seed" = 7')
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "[case] roughness.seed = 7" in err and "seed0" in err


def test_two_conditions_with_the_same_case_share_one_run_and_study_h5_is_written(tmp_path):
    conditions = '[[conditions]]\n"vehicles.speed_kmh" = 60.0\n[[conditions]]\n"vehicles.speed_kmh" = 60.0\n'
    path = study_file(tmp_path, grid="", conditions=conditions)
    out = tmp_path / "out"
    run_study(load_study(path), out, progress=False)
    table = rows(out)
    assert len(table) == 2 and table[0]["impact_factor_mean"] == table[1]["impact_factor_mean"]
    assert len(list((out / "runs").glob("*.h5"))) == 1
    with h5py.File(out / "study.h5") as f:
        (key,) = f["runs"]
        assert f["runs"][key].attrs["tasks"] == "[[0, 0], [1, 0]]"


# ---- an unreachable scheduler, a torn bridge store ------------------------------------------------------


def test_unreachable_scheduler_is_an_input_error_within_the_timeout_before_any_run(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(execute, "SCHEDULER_TIMEOUT_S", 2.0)
    path = study_file(tmp_path)
    out = tmp_path / "out"
    start = time.perf_counter()
    assert main(["study", str(path), "--out", str(out), "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert time.perf_counter() - start < 30.0
    err = capsys.readouterr().err
    assert "--scheduler = 'tcp://127.0.0.1:9'" in err and "2 s" in err and "Traceback" not in err
    assert not list(out.glob("runs/*.h5"))


def test_scheduler_with_another_executor_is_refused(tmp_path, capsys):
    path = study_file(tmp_path)
    argv = ["study", str(path), "--out", str(tmp_path / "out"), "--executor", "processes", "--scheduler", "tcp://x:1"]
    assert main(argv) == 2
    assert "--scheduler" in capsys.readouterr().err


def test_torn_bridge_store_file_is_discarded_with_a_warning_and_recomputed(tmp_path):
    path = study_file(tmp_path)
    out = tmp_path / "out"
    first = run_study(load_study(path), out, progress=False).read_bytes()
    (store,) = (out / "bridges").iterdir()
    modes = sorted(store.glob("modes-*.npz"))
    assert modes
    for victim in modes:
        victim.write_bytes(victim.read_bytes()[:100])  # truncated
    for run in (out / "runs").glob("*.h5"):
        run.unlink()  # the runs are computed again and read the store
    with pytest.warns(UserWarning, match=f"{modes[0].name}.*cannot be read"):
        again = run_study(load_study(path), out, progress=False).read_bytes()
    assert again == first
    assert all(v.stat().st_size > 100 for v in modes)  # rewritten whole


# ---- many workers -------------------------------------------------------------------------------------


def test_workers_beyond_the_memory_budget_are_refused_with_the_estimate_before_any_run(tmp_path, monkeypatch):
    monkeypatch.setenv("TIVBI_MEMORY_GB", "0.3")
    path = study_file(tmp_path, grid='"vehicles.speed_kmh" = [40.0, 60.0, 80.0]')
    out = tmp_path / "out"
    with pytest.raises(ResourceError, match=r"--workers = 2: 2 worker processes of about 0.25 GiB.*0.30 GiB allowed"):
        run_study(load_study(path), out, executor="processes", workers=2, progress=False)
    assert not list(out.glob("runs/*.h5"))


def test_worker_estimate_grows_with_the_bridge_dof_and_names_how_many_fit(monkeypatch):
    monkeypatch.setenv("TIVBI_MEMORY_GB", "10")
    execute.check_workers(10, 100_000)  # 10 x (0.25 GiB + 0.56 GiB) = 8.1 GiB: fits
    with pytest.raises(ResourceError, match=r"1000 worker processes.*use at most 40 workers"):
        execute.check_workers(1000, 0)


@pytest.mark.slow
def test_a_thousand_workers_start_one_per_run_left(tmp_path, monkeypatch):
    monkeypatch.setenv("TIVBI_MEMORY_GB", "4")
    started = []
    real = execute._processes
    monkeypatch.setattr(execute, "_processes", lambda payloads, workers: started.append(workers) or real(payloads, 1))
    path = study_file(tmp_path)
    run_study(load_study(path), tmp_path / "out", executor="processes", workers=1000, progress=False)
    assert started == [1]  # two runs: the first here, one left for the workers


# ---- progress into a file -----------------------------------------------------------------------------


def test_study_progress_to_a_file_is_plain_lines_without_carriage_returns(tmp_path, capsys):
    path = study_file(tmp_path)
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err  # captured stderr is not a terminal
    assert "\r" not in err
    assert "tivbi: study hostile: 2/2 runs" in err.splitlines()
