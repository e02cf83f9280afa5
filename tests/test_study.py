"""Studies: grid x samples, executors that agree bit for bit, resume after a kill."""

import os
import signal
import subprocess
import sys
import time

import pytest

from tivbi.study import load_study, run_study


@pytest.fixture(scope="module")
def serial_summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    path = run_study(load_study("smoke"), out, executor="serial", progress=False)
    return out, path.read_bytes()


def test_smoke_study_has_every_condition_and_sample_and_sane_impact_factors(serial_summary):
    out, text = serial_summary
    study = load_study("smoke")
    lines = text.decode().strip().splitlines()
    assert len(lines) == 1 + 4  # header + 2 speeds x 2 track models
    assert len(list((out / "runs").glob("*.h5"))) == len(study.tasks()) == 8
    header = lines[0].split(",")
    for line in lines[1:]:
        row = dict(zip(header, line.split(",")))
        assert int(row["n_samples"]) == 2
        assert 0.0 < float(row["impact_factor_mean"]) < 1.0
        assert float(row["impact_factor_min"]) <= float(row["impact_factor_mean"]) <= float(row["impact_factor_max"])
        assert float(row["max_dynamic_deflection_m_max"]) > float(row["max_static_deflection_m"]) * 0.9
    assert (out / "study.h5").is_file()


@pytest.mark.parametrize("executor", ["processes", pytest.param("dask", marks=pytest.mark.slow)])  # a cluster: 10-20 s
def test_process_and_dask_executors_give_bit_identical_summary_to_serial(serial_summary, tmp_path, executor):
    if executor == "dask":
        pytest.importorskip("distributed")  # the dask extra
    _, serial = serial_summary
    path = run_study(load_study("smoke"), tmp_path, executor=executor, workers=2, progress=False)
    assert path.read_bytes() == serial
    # the bridge's modes and influence surfaces were computed once, before the workers, and shared
    stores = list((tmp_path / "bridges").iterdir())
    assert len(stores) == 1
    assert sorted({p.name.split("-")[0] for p in stores[0].iterdir()}) == ["flexibility", "modes", "static"]


def test_killed_study_resumes_without_recomputing_and_matches_uninterrupted(serial_summary, tmp_path):
    _, serial = serial_summary
    env = {**os.environ, "TIVBI_THREADS": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "tivbi", "study", "smoke", "--out", str(tmp_path)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    runs = tmp_path / "runs"
    deadline = time.time() + 240
    while time.time() < deadline and len(list(runs.glob("*.h5"))) < 3:
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.h5")}
    assert 3 <= len(done) < 8, "the study should have been killed midway"
    path = run_study(load_study("smoke"), tmp_path, executor="serial", progress=False)
    after = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.h5")}
    assert len(after) == 8
    assert all(after[name] == mtime for name, mtime in done.items())  # finished runs not recomputed
    assert not list(runs.glob(".*.tmp"))
    assert path.read_bytes() == serial


def test_study_rejects_unknown_fields_and_bad_values_with_names(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "validation-halfcar"\n[grid]\n"vehicles.speed" = [10.0]\n')
    with pytest.raises(ValueError, match="speed"):
        load_study(bad)
    bad.write_text('base = "validation-halfcar"\nsamples = 0\n')
    with pytest.raises(ValueError, match="samples"):
        load_study(bad)
    with pytest.raises(ValueError, match="neither built in"):
        load_study("no-such-study")
