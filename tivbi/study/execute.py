"""Running a study: executors (serial, local processes, Dask), a resumable store
of finished runs, and the per-condition summary.

Every finished run is written at once to ``OUT/runs/<key>.h5`` (atomically), as
it comes; a re-run skips the keys already there, so an interrupted study loses
nothing and finishes without recomputing. The key (:func:`tivbi.study.spec.run_key`)
covers the case and every study-level setting that changes the result (cutoff_hz,
tivbi version, solver backend, arch), so a changed setting recomputes. A stored
run that cannot be read is named in a warning, moved to ``OUT/runs/corrupt/``
and recomputed. One study at a time writes a folder: ``OUT/runs/.lock`` (with
the pid of its holder) is locked while it runs, and only the holder removes
temporary files. Runs are pure functions of their case; BLAS is pinned to one
thread inside a run, so serial, process and Dask executors give bit-identical
numbers. When a run fails, no further runs start; those finished are saved and
the error names the failed run.

Worker processes (processes, a local Dask cluster): at most one per run left, and
refused (ResourceError, with the estimate) when they would need more memory than
``TIVBI_MEMORY_GB`` allows (:mod:`tivbi.resources`): :data:`WORKER_BASE_BYTES` each,
checked before anything runs, and that plus the bridge's model (``BYTES_PER_DOF``
per DOF of the largest bridge) once the first run per bridge has given its DOF,
before the workers start. A Dask scheduler (``scheduler``) is connected to before
any run; one that does not answer within :data:`SCHEDULER_TIMEOUT_S` is an
InputError.
"""

from __future__ import annotations

import copy
import csv
import json
import os
import sys
from pathlib import Path

import numpy as np

from tivbi import validate
from tivbi.errors import CorruptFileError, InputError
from tivbi.pipeline import forget_bridges, run_case, tabulated
from tivbi.presets.from_mesh import BYTES_PER_DOF
from tivbi.progress import bar as progress_bar
from tivbi.progress import note
from tivbi.resources import GIB, check_memory, memory_limit_bytes
from tivbi.study.codes import study_bases, write_bases
from tivbi.study.spec import Study, Task

EXECUTORS = ("serial", "processes", "dask")
#: subfolder of a study folder that keeps each bridge's modes, flexibilities and influence surfaces
BRIDGE_STORE = "bridges"
#: what marks a folder as a study folder (one of them)
STUDY_MARKERS = ("runs", "summary.csv", "study.h5")
#: memory of one worker process besides its bridge's model, bytes: Python, numpy, scipy,
#: Taichi and one run (248 MB RSS measured after a smoke-study run on the beam, Linux x86-64)
WORKER_BASE_BYTES = 0.25 * GIB
#: seconds to wait for a Dask scheduler to answer
SCHEDULER_TIMEOUT_S = 10.0


def run_task(payload: dict) -> dict:
    """Worker entry: run one case (a dict) and return its record (plain data)."""
    from threadpoolctl import threadpool_limits

    from tivbi.case import Case

    with threadpool_limits(1):
        result, summary = run_case(
            Case.from_dict(payload["case"]), cutoff_hz=payload["cutoff_hz"], store=payload.get("bridge_store")
        )
    return {
        **{k: payload[k] for k in ("key", "condition", "sample", "settings")},
        "summary": summary,
        "t_s": result.t_s,
        "midspan_deflection_m": result.midspan_deflection_m,
        "static_midspan_deflection_m": result.static_midspan_deflection_m,
        "contact_forces_n": result.contact_forces_n,
        "case": payload["case"],
    }


class RunStore:
    """Finished runs of a study, one HDF5 file each under ``folder/runs``.

    Reading needs nothing; writing (and removing temporary files) needs the lock:
    ``with RunStore(out) as store: ...`` (or :meth:`acquire` / :meth:`release`)."""

    ARRAYS = ("t_s", "midspan_deflection_m", "static_midspan_deflection_m", "contact_forces_n")
    LOCK = ".lock"

    def __init__(self, folder):
        self.out = Path(folder)
        self.folder = self.out / "runs"
        self.folder.mkdir(parents=True, exist_ok=True)
        self._lock_fd = None

    # ---- lock --------------------------------------------------------------------------------------------
    @property
    def lock_path(self) -> Path:
        return self.folder / self.LOCK

    def acquire(self) -> RunStore:
        """Lock the store against a second writer; an InputError naming the lock
        file and the pid of its holder if another process has it."""
        if self._lock_fd is not None:
            return self
        path = self.lock_path
        try:
            import fcntl
        except ModuleNotFoundError:  # not Linux/Unix: an exclusively created pid file
            try:
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                raise self._busy(path, " (if no such process runs, delete the lock file)") from None
        else:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise self._busy(path, "") from None
            os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        os.fsync(fd)
        self._lock_fd = fd
        return self

    def _busy(self, path: Path, hint: str) -> InputError:
        try:
            pid = path.read_text().strip() or "unknown"
        except OSError:
            pid = "unknown"
        return InputError(
            f"--out = {str(self.out)!r}: the study folder is in use by another tivbi study "
            f"(pid {pid}; lock file {str(path)!r}){hint}; wait for it to finish or give "
            "another --out"
        )

    def release(self) -> None:
        if self._lock_fd is None:
            return
        fd, self._lock_fd = self._lock_fd, None
        try:
            import fcntl
        except ModuleNotFoundError:
            os.close(fd)
            self.lock_path.unlink(missing_ok=True)
            return
        os.ftruncate(fd, 0)  # the file stays (unlinking a flock'ed file races); the lock goes with the fd
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)

    def __enter__(self) -> RunStore:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()

    def _need_lock(self, what: str) -> None:
        if self._lock_fd is None:
            raise RuntimeError(f"RunStore.{what} needs the store's lock (with RunStore(out) as store: ...)")

    # ---- runs --------------------------------------------------------------------------------------------
    def path(self, key: str) -> Path:
        return self.folder / f"{key}.h5"

    def remove_partial(self) -> None:
        """Delete temporary files a killed run left behind (the lock holder only:
        another study's temporary files are its runs in progress)."""
        self._need_lock("remove_partial")
        leftovers = [
            *self.folder.glob(".*.tmp"),
            *self.out.glob(".summary.csv.*.tmp"),
            *self.out.glob(".study.h5.*.tmp"),
        ]
        for tmp in leftovers:
            tmp.unlink(missing_ok=True)

    def has(self, key: str) -> bool:
        return self.path(key).exists()

    def usable(self, key: str, warn=None) -> bool:
        """Whether run ``key`` is stored and readable. A stored run that cannot be read
        is moved aside to ``runs/corrupt/`` with a warning line (``warn``, default
        stderr) and counts as not stored, so it is computed again."""
        if not self.has(key):
            return False
        try:
            self.load(key)
        except CorruptFileError as exc:
            moved = self.quarantine(key)
            (warn or _warn)(f"warning: {exc}; moved it to {moved} and computing the run again")
            return False
        return True

    def quarantine(self, key: str) -> Path:
        """Move the stored file of run ``key`` to ``runs/corrupt/`` (a free name); its new path."""
        self._need_lock("quarantine")
        src = self.path(key)
        dest_dir = self.folder / "corrupt"
        dest_dir.mkdir(exist_ok=True)
        dest, n = dest_dir / src.name, 1
        while dest.exists():
            dest, n = dest_dir / f"{src.name}.{n}", n + 1
        os.replace(src, dest)
        return dest

    def save(self, record: dict) -> None:
        import h5py

        from tivbi.io.results import atomic_path, versions, write_histories

        self._need_lock("save")
        with atomic_path(self.path(record["key"])) as tmp:
            with h5py.File(tmp, "w") as f:
                attrs = {k: record[k] for k in ("key", "condition", "sample", "summary", "case", "settings")}
                write_histories(f, {k: record[k] for k in self.ARRAYS}, {**attrs, "versions": versions()})

    def load(self, key: str) -> dict:
        """The stored run ``key``; a file that cannot be read (truncated, from another
        program, another key) raises CorruptFileError naming it."""
        import h5py

        from tivbi.io.results import read_attrs

        path = self.path(key)
        try:
            with h5py.File(path, "r") as f:
                record = {**read_attrs(f), **{k: f[k][()] for k in self.ARRAYS}}
        except FileNotFoundError:
            raise
        except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
            raise CorruptFileError(
                f"stored run {str(path)!r} cannot be read (truncated or not a tivbi run "
                f"file: {type(exc).__name__}: {exc})"
            ) from None
        if record.get("key") != key or not isinstance(record.get("summary"), dict):
            raise CorruptFileError(
                f"stored run {str(path)!r} is not the run {key} (its key attribute is {record.get('key')!r})"
            )
        return record


def _warn(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _payloads(tasks: list[Task], bridge_store: Path) -> list[dict]:
    return [
        {
            "key": t.key,
            "condition": t.condition,
            "sample": t.sample,
            "case": t.case.to_dict(),
            "cutoff_hz": t.cutoff_hz,
            "settings": t.settings,
            "bridge_store": str(bridge_store),
        }
        for t in tasks
    ]


def _first_per_bridge(payloads: list[dict]) -> list[int]:
    """Index of the first payload of each distinct bridge (run before the others, in
    this process, so that the workers find its modes and flexibilities stored)."""
    seen, first = set(), []
    for i, p in enumerate(payloads):
        key = json.dumps(p["case"]["bridge"], sort_keys=True)
        if key not in seen:
            seen.add(key)
            first.append(i)
    return first


# Executors yield (payload, record, None) for a finished run and (payload, None, exception) for a failed
# one. After the first failure they start no further runs, but still yield those already running.


def _serial(payloads):
    for p in payloads:
        try:
            record = run_task(p)
        except Exception as exc:  # noqa: BLE001 - reported by run_study with the run named
            yield p, None, exc
            return
        yield p, record, None


def _processes(payloads, workers: int):
    import multiprocessing
    from concurrent.futures import CancelledError, ProcessPoolExecutor, as_completed

    saved = os.environ.get("TIVBI_THREADS")
    os.environ["TIVBI_THREADS"] = "1"  # workers share the cores
    try:
        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(run_task, p): p for p in payloads}
            failed = False
            for fut in as_completed(futures):
                try:
                    record = fut.result()
                except CancelledError:
                    continue
                except Exception as exc:  # noqa: BLE001
                    if not failed:
                        failed = True
                        for other in futures:
                            other.cancel()  # those not started; running ones finish and are saved
                    yield futures[fut], None, exc
                    continue
                yield futures[fut], record, None
    finally:
        if saved is None:
            os.environ.pop("TIVBI_THREADS", None)
        else:
            os.environ["TIVBI_THREADS"] = saved


def _distributed():
    """The ``distributed`` package; InputError saying how to install it where it is missing."""
    try:
        import distributed
    except ModuleNotFoundError:
        raise InputError(
            "executor = 'dask': needs the dask and distributed packages; pip install 'tivbi[dask]', "
            "or use the executor 'processes'"
        ) from None
    return distributed


def connect_scheduler(address: str):
    """A Dask client of the scheduler at ``address``; InputError naming it when it does
    not answer within SCHEDULER_TIMEOUT_S (or is no address)."""
    try:
        return _distributed().Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, ValueError, TypeError) as exc:
        raise InputError(
            f"--scheduler = {address!r}: no Dask scheduler answered within {SCHEDULER_TIMEOUT_S:g} s "
            f"({type(exc).__name__}: {exc}); accepted: the address of a running scheduler, e.g. tcp://host:8786"
        ) from None


def _dask(payloads, workers: int, client=None):
    """Runs on the scheduler of ``client``, or on a local cluster of ``workers`` processes."""
    distributed = _distributed()
    as_completed = distributed.as_completed
    cluster = None
    if client is None:
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, env={"TIVBI_THREADS": "1"}, dashboard_address=None
        )
        client = distributed.Client(cluster)
    try:
        futures = {}
        for p in payloads:
            futures[client.submit(run_task, p, pure=False)] = p
        failed = False
        for fut in as_completed(list(futures)):
            if fut.cancelled():
                continue
            try:
                record = fut.result()
            except Exception as exc:  # noqa: BLE001
                if fut.cancelled():
                    continue
                if not failed:
                    failed = True
                    client.cancel([f for f in futures if not f.done()])
                yield futures[fut], None, exc
                continue
            yield futures[fut], record, None
    finally:
        if cluster is not None:  # a scheduler's client is its caller's to close
            client.close()
            cluster.close()


def check_study_folder(out, field: str = "--out") -> Path:
    """``out`` as a Path if a study may write there: writable (or creatable), and new,
    empty or a study folder already (it holds runs/, summary.csv or study.h5)."""
    out = validate.writable_folder(field, out)
    if out.is_dir() and any(out.iterdir()) and not any((out / m).exists() for m in STUDY_MARKERS):
        raise InputError(
            f"{field} = {str(out)!r} is a folder that is not empty and not a tivbi study folder "
            f"(it has none of {', '.join(STUDY_MARKERS)}); give a new or empty folder, or an "
            "earlier study's folder to resume it"
        )
    return out


def run_study(
    study: Study,
    out,
    executor: str = "serial",
    workers: int = 2,
    scheduler: str | None = None,
    progress: bool = True,
) -> Path:
    """Run (or finish) ``study`` into folder ``out``; returns the summary.csv path.
    ``progress``: a progress bar of the runs on stderr (plain lines when stderr
    is not a terminal)."""
    validate.choice("executor", executor, EXECUTORS)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"workers = {workers!r}: must be an integer >= 1")
    if scheduler is not None and executor != "dask":
        raise InputError(f"--scheduler = {scheduler!r}: applies to the executor 'dask', not {executor!r}")
    if executor == "dask":
        _distributed()  # installed, before any run
    out = check_study_folder(out)
    client = connect_scheduler(scheduler) if scheduler else None
    try:
        with RunStore(out) as store:
            store.remove_partial()
            tasks = study.tasks()
            keys = list(dict.fromkeys(t.key for t in tasks))  # conditions that give the same case share its run
            todo = list({t.key: t for t in tasks if not store.usable(t.key)}.values())
            payloads = _payloads(todo, out / BRIDGE_STORE)
            first, rest = payloads, []
            if executor != "serial":  # one run per bridge first, here: its modes and flexibilities are then shared
                firsts = set(_first_per_bridge(payloads))
                first = [p for i, p in enumerate(payloads) if i in firsts]
                rest = [p for i, p in enumerate(payloads) if i not in firsts]
            n_workers = min(workers, len(rest))
            if n_workers and client is None:
                if n_workers < workers:
                    note(f"study {study.name}: {len(rest)} runs for the workers: {n_workers} workers")
                check_workers(n_workers, 0)
            with progress_bar(
                len(keys), f"study {study.name}", unit="run", initial=len(keys) - len(todo), show=progress
            ) as bar:
                failures = _save_all(_serial(first), store, bar)
                forget_bridges()  # the workers build their own; free this process's copy
                if rest and not failures:
                    if client is None:
                        check_workers(n_workers, max(store.load(p["key"])["summary"]["n_dof"] for p in first))
                    pool = _processes(rest, n_workers) if executor == "processes" else _dask(rest, n_workers, client)
                    failures = _save_all(pool, store, bar)
            if failures:
                _raise_failure(study, store, tasks, *failures[0], n_failed=len(failures))
            return write_outputs(study, store, out)
    finally:
        if client is not None:
            client.close()


def _save_all(results, store: RunStore, bar) -> list:
    """Save each finished run of an executor's ``results``; the failures (payload, exception)."""
    failures = []
    for payload, record, exc in results:
        if exc is not None:
            failures.append((payload, exc))
            continue
        store.save(record)
        bar.update(1)
    return failures


def check_workers(n_workers: int, n_dof: int) -> None:
    """ResourceError when ``n_workers`` processes, each WORKER_BASE_BYTES and its bridge's
    model (BYTES_PER_DOF x ``n_dof``), exceed the memory budget (TIVBI_MEMORY_GB)."""
    each = WORKER_BASE_BYTES + BYTES_PER_DOF * n_dof
    check_memory(
        f"--workers = {n_workers}: {n_workers} worker processes of about {each / GIB:.2f} GiB each"
        + (f" (a bridge of {n_dof} DOF)" if n_dof else " (at least, before the bridge is known)"),
        n_workers * each,
        f"use at most {max(int(memory_limit_bytes() // each), 1)} workers",
    )


def _raise_failure(study: Study, store: RunStore, tasks, payload: dict, exc: Exception, n_failed: int):
    cond = study.condition_list()[payload["condition"]]
    label = ", ".join(f"{k} = {v!r}" for k, v in cond.items()) or "the base case"
    saved = sum(store.has(t.key) for t in tasks)
    where = (
        f"study {study.name}: run {payload['key']} (condition {payload['condition']}: {label}; sample "
        f"{payload['sample']}, roughness.seed = {payload['case']['roughness']['seed']}) failed"
    )
    after = (
        f"{saved} of {len(tasks)} runs are saved in {str(store.folder)!r}"
        f"{f'; {n_failed} runs failed' if n_failed > 1 else ''}; run the study again to resume"
    )
    if isinstance(exc, InputError):
        try:  # the same kind of error (and its attributes), with the run named
            new = copy.copy(exc)
            new.args = (f"{where}: {exc}; {after}",)
        except Exception:  # noqa: BLE001 - a subclass that does not copy
            new = InputError(f"{where}: {exc}; {after}")
        raise new from None
    exc.add_note(f"{where}; {after}")
    raise exc


def condition_rows(study: Study, store: RunStore) -> list[dict]:
    """Per condition: the varied fields and mean / max / min / std over samples of
    every tabulated response (:func:`tivbi.pipeline.tabulated`: the impact factor,
    deflection, deck acceleration, and each stress point's peak, impact factor
    and fatigue damage)."""
    tasks = study.tasks()
    fields = study.varied_fields()
    rows = []
    for i, cond in enumerate(study.condition_list()):
        runs = [store.load(t.key)["summary"] for t in tasks if t.condition == i]
        row = {"condition": i, **{f: cond.get(f, "") for f in fields}, "n_samples": len(runs)}
        table = [tabulated(r) for r in runs]
        for name in table[0]:
            v = np.array([t[name] for t in table])
            row.update(
                {
                    f"{name}_mean": v.mean(),
                    f"{name}_max": v.max(),
                    f"{name}_min": v.min(),
                    f"{name}_std": v.std(ddof=1) if len(v) > 1 else 0.0,
                }
            )
        for method in ("definition", "jtg-j21"):  # a method not defined for a run (None) is left out; none: ""
            defined = [r["impact_factors"][method] for r in runs if r["impact_factors"][method] is not None]
            row[f"impact_factor_{method.replace('-', '_')}_mean"] = float(np.mean(defined)) if defined else ""
        row["max_static_deflection_m"] = float(np.mean([r["max_static_deflection_m"] for r in runs]))
        rows.append(row)
    return rows


def write_outputs(study: Study, store: RunStore, out: Path) -> Path:
    """summary.csv, study.h5 (every run's histories, inputs, summary, versions; one
    group per distinct run, ``runs/<key>``, with the (condition, sample) pairs it
    serves in its ``tasks`` attribute) and code_basis.json (the design-code inputs of
    each bridge and vehicle, :mod:`tivbi.study.codes`)."""
    import h5py

    from tivbi.io.results import atomic_path, versions, write_histories

    rows = condition_rows(study, store)
    csv_path = out / "summary.csv"
    with atomic_path(csv_path) as tmp:
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            for row in rows:
                writer.writerow(
                    {k: (repr(float(v)) if isinstance(v, (float, np.floating)) else v) for k, v in row.items()}
                )
    with atomic_path(out / "study.h5") as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["study"] = json.dumps(
                {
                    "name": study.name,
                    "grid": study.grid,
                    "samples": study.samples,
                    "seed0": study.seed0,
                    "cutoff_hz": study.cutoff_hz,
                    "base": study.base.to_dict(),
                }
            )
            f.attrs["versions"] = json.dumps(versions())
            runs = f.create_group("runs")
            served = {}
            for t in study.tasks():
                served.setdefault(t.key, []).append([t.condition, t.sample])
            for key, pairs in served.items():
                rec = store.load(key)
                write_histories(
                    runs.create_group(key),
                    {k: rec[k] for k in RunStore.ARRAYS},
                    {"tasks": pairs, **{k: rec[k] for k in ("summary", "case", "settings") if k in rec}},
                )
    write_bases(study_bases(study, out / BRIDGE_STORE), out)
    return csv_path
