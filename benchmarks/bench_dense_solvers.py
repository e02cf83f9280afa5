"""Sparse direct backends on the paper girder: factorisation, solves, 20 modes and the
wheel-path flexibility block, per mesh size and backend.

Run:  python benchmarks/bench_dense_solvers.py [--sizes 0.5 0.25 0.125 0.0625]
          [--backends pardiso superlu] [--modes 20] [--flex 0.0625] [--flex-chunks 32 64 128]
Writes benchmarks/results/dense_solvers.json and dense_solvers.md.

Each (size, backend) runs in its own process, so that the peak resident memory
(``resource.getrusage``: Python, Taichi, model, matrices, factor) belongs to it
alone; ``rss_*_gb`` are the current resident sizes (psutil) at each phase. Per
record: the factorisation of the reduced K (PARDISO: ordering + numerical phase),
factor entries, the best of three single-RHS solves and of two 64-RHS solves, the
20 lowest modes by :func:`tivbi.fem.solvers.lowest_modes` (block Lanczos) and, with
the fastest backend, by ARPACK for comparison. SuperLU is skipped at 1.26 M DOF
(about 19 GB). ``--flex`` measures ``FreeSystem.flexibility`` at the deck DOFs under
two wheel lines (y = +-0.9 m, x at the mesh spacing) with the fastest backend,
and the same block from PARDISO's Schur complement
(:func:`tivbi.fem.solvers.pardiso_inverse_block`).
The machine is shared: the load average is recorded with each record; compare
backends within one run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

from bench_operator import best_of  # this folder's timing helper

RESULTS = Path(__file__).parent / "results"
DENSE_DOF = 1_000_000  # SuperLU needs ~19 GB above this on the paper girder


def _peak_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # KB on Linux


def _rss_gb() -> float:
    import psutil

    return psutil.Process().memory_info().rss / 1e9


def one(h: float, backend: str, modes: int, arpack: bool) -> dict:
    """Benchmark one (mesh size, backend) in this process; returns the record."""
    import numpy as np

    from tivbi import backend as ti_backend
    from tivbi import presets
    from tivbi.fem import solvers

    ti_backend.ensure()
    rec = {"h_m": h, "backend": backend, "load_start": os.getloadavg()[0]}
    t = time.perf_counter()
    model = presets.bridge("paper", h=h)
    system = model.system(backend)
    k = system.stiffness
    m = system.mass()
    rec.update(
        build_s=time.perf_counter() - t,
        free_dof=int(system.n),
        k_nnz=int(k.nnz),
        rss_model_gb=_rss_gb(),
        peak_model_gb=_peak_gb(),
    )
    t = time.perf_counter()
    fac = system.factor()
    rec["factor_s"] = time.perf_counter() - t
    rec["entries"] = int(fac.entries)
    rec.update(getattr(fac, "timings", {}))
    if hasattr(fac, "memory_kb"):
        rec["pardiso_memory_gb"] = fac.memory_kb["factor_solve"] / 1e6
    rec["rss_factor_gb"] = _rss_gb()
    rng = np.random.default_rng(0)
    f1 = rng.standard_normal(system.n)
    rhs64 = np.asfortranarray(rng.standard_normal((system.n, 64)))
    rec["solve_1_s"] = best_of(lambda: fac.solve(f1), 3)
    rec["solve_64_s"] = best_of(lambda: fac.solve(rhs64), 2)
    u = fac.solve(f1)
    rec["residual"] = float(np.linalg.norm(k @ u - f1) / np.linalg.norm(f1))
    del u
    rec["peak_solves_gb"] = _peak_gb()
    if modes:
        rss0 = _rss_gb()
        t = time.perf_counter()
        freqs, _ = solvers.lowest_modes(m, modes, fac)  # what FreeSystem.modes runs (Lanczos)
        rec["modes_s"] = time.perf_counter() - t
        rec["modes_rss_added_gb"] = _rss_gb() - rss0
        rec["frequencies_hz"] = [float(x) for x in freqs]
        if arpack:  # the alternatives, with the fastest backend
            stats: dict = {}
            t = time.perf_counter()
            with ti_backend.single_threaded_blas():
                lam, vec = solvers.block_lanczos(m, modes, fac, stats=stats)
            fb = np.sqrt(lam) / (2.0 * np.pi)  # ascending
            rec["block_modes_s"] = time.perf_counter() - t
            rec["block_stats"] = {key: (round(v, 3) if isinstance(v, float) else v) for key, v in stats.items()}
            rec["block_max_freq_rel_diff"] = float(np.max(np.abs(fb / freqs - 1)))
            del lam, vec
            t = time.perf_counter()
            with ti_backend.single_threaded_blas():
                lam, vec = solvers.arpack_modes(m, modes, fac, tol=0.0)  # the tolerance before
            fa = np.sqrt(np.sort(lam)) / (2.0 * np.pi)
            rec["arpack_tol0_modes_s"] = time.perf_counter() - t
            rec["arpack_tol0_max_freq_rel_diff"] = float(np.max(np.abs(fa / freqs - 1)))
            del lam, vec
    rec["peak_gb"] = _peak_gb()
    rec["load_end"] = os.getloadavg()[0]
    return rec


def flexibility(h: float, chunks: list[int]) -> dict:
    """FreeSystem.flexibility at the wheel-path DOFs (two wheel lines) with the fastest
    backend: the DOF count, one full block per chunk size in ``chunks`` (the first
    only, the others timed on 2 chunks' worth of columns)."""
    import numpy as np

    from tivbi import backend as ti_backend
    from tivbi import presets
    from tivbi.fem import free_system, solvers
    from tivbi.vbi.deck import DeckSurface

    ti_backend.ensure()
    rec = {"h_m": h, "load_start": os.getloadavg()[0]}
    model = presets.bridge("paper", h=h)
    system = model.system()
    deck = DeckSurface(model)
    x0, x1 = deck.x_range_m
    x = np.arange(x0, x1 + 1e-9, h)
    pts = deck.points(np.concatenate([x, x]), np.concatenate([np.full_like(x, -0.9), np.full_like(x, 0.9)]))
    dofs = system.index[np.unique(pts.dofs[pts.on_deck])]
    dofs = dofs[dofs >= 0]
    rec.update(backend=system.backend, free_dof=int(system.n), points=int(2 * len(x)), dofs=int(len(dofs)))
    schur = None
    if "pardiso" in solvers.backend_names():  # first, while no other factor is held
        t = time.perf_counter()
        schur = solvers.pardiso_inverse_block(system.stiffness, dofs)
        rec["schur_inverse_s"] = time.perf_counter() - t
        rec["peak_schur_gb"] = _peak_gb()
    t = time.perf_counter()
    fac = system.factor()
    rec["factor_s"] = time.perf_counter() - t
    rec["rss_factor_gb"] = _rss_gb()
    per_col = {}
    for chunk in chunks:  # time per column of one FreeSystem-style chunk (rhs C-order, rows picked)
        cols = dofs[:chunk]
        rhs = np.zeros((system.n, len(cols)))
        rhs[cols, np.arange(len(cols))] = 1.0
        t = time.perf_counter()
        _ = fac.solve(rhs)[dofs]
        per_col[str(chunk)] = (time.perf_counter() - t) / len(cols)
        del rhs, _
    rec["solve_s_per_column"] = per_col
    rec["peak_chunks_gb"] = _peak_gb()
    free_system.FLEXIBILITY_CHUNK = chunks[0]
    t = time.perf_counter()
    flex = system.flexibility(dofs)
    rec[f"flexibility_s_chunk_{chunks[0]}"] = time.perf_counter() - t
    rec["flexibility_shape"] = list(flex.shape)
    if schur is not None:
        rec["schur_vs_chunked_rel_diff"] = float(np.linalg.norm(schur - flex) / np.linalg.norm(flex))
    rec["peak_gb"] = _peak_gb()
    rec["load_end"] = os.getloadavg()[0]
    return rec


def _run(args: list[str]) -> dict | None:
    cmd = [sys.executable, __file__, *args]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        print(out.stderr[-3000:], file=sys.stderr)
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


def _table(records: list[dict]) -> list[str]:
    lines = [
        "| h (m) | free DOF | backend | factor (s) | ordering + numerical (s) | factor entries | "
        "solve 1 RHS (s) | solve 64 RHS (s) | 20 modes (s) | block Lanczos (s, solves x RHS) | "
        "ARPACK tol 0 (s) | model RSS (GB) | peak RSS (GB) | load |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        split = f"{r['analysis_s']:.1f} + {r['numerical_s']:.1f}" if "analysis_s" in r else ""
        bs = r.get("block_stats", {})
        block = f"{r['block_modes_s']:.1f} ({bs.get('solves')} x {bs.get('block')})" if "block_modes_s" in r else ""
        tol0 = f"{r['arpack_tol0_modes_s']:.1f}" if "arpack_tol0_modes_s" in r else ""
        lines.append(
            f"| {r['h_m']} | {r['free_dof']:,} | {r['backend']} | {r['factor_s']:.1f} | {split} | "
            f"{r['entries'] / 1e6:.0f} M | {r['solve_1_s']:.3f} | {r['solve_64_s']:.2f} | "
            f"{r.get('modes_s', float('nan')):.1f} | {block} | {tol0} | "
            f"{r['rss_model_gb']:.2f} | {r['peak_gb']:.2f} | {r['load_start']:.1f}-{r['load_end']:.1f} |"
        )
    return lines


def _ratios(records: list[dict]) -> list[str]:
    lines = []
    by_h: dict = {}
    for r in records:
        by_h.setdefault(r["h_m"], {})[r["backend"]] = r
    for h, rs in by_h.items():
        if "superlu" in rs and len(rs) > 1:
            for name, r in rs.items():
                if name == "superlu":
                    continue
                s = rs["superlu"]
                lines.append(
                    f"- h = {h} m ({r['free_dof']:,} DOF): {name} vs superlu: "
                    f"factor x{s['factor_s'] / r['factor_s']:.1f}, "
                    f"entries x{s['entries'] / r['entries']:.2f}, solve 1 RHS x{s['solve_1_s'] / r['solve_1_s']:.1f}, "
                    f"solve 64 RHS x{s['solve_64_s'] / r['solve_64_s']:.1f}, "
                    f"20 modes x{s['modes_s'] / r['modes_s']:.1f}, "
                    f"peak RSS {r['peak_gb']:.2f} vs {s['peak_gb']:.2f} GB"
                )
        elif "superlu" not in rs:
            lines.append(f"- h = {h} m: superlu not run (about 19 GB at 1.26 M DOF)")
        for name, r in rs.items():
            if "block_modes_s" in r:
                lines.append(
                    f"- h = {h} m, {name}, 20 modes: lowest_modes (its default method) {r['modes_s']:.1f} s; "
                    f"block Lanczos {r['block_modes_s']:.1f} s "
                    f"(frequencies within {r['block_max_freq_rel_diff']:.1e}); "
                    f"ARPACK tol 0 {r['arpack_tol0_modes_s']:.1f} s (within {r['arpack_tol0_max_freq_rel_diff']:.1e})"
                )
    return lines


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.5, 0.25, 0.125, 0.0625])
    ap.add_argument("--backends", nargs="+", default=None)
    ap.add_argument("--modes", type=int, default=20)
    ap.add_argument("--flex", type=float, nargs="*", default=[0.0625])
    ap.add_argument("--flex-chunks", type=int, nargs="+", default=[64, 32, 128])
    ap.add_argument("--one", nargs=2, metavar=("H", "BACKEND"), help=argparse.SUPPRESS)
    ap.add_argument("--one-flex", type=float, help=argparse.SUPPRESS)
    ap.add_argument("--arpack", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(one(float(args.one[0]), args.one[1], args.modes, args.arpack)))
        return
    if args.one_flex:
        print(json.dumps(flexibility(args.one_flex, args.flex_chunks)))
        return

    from tivbi.fem import solvers

    backends = args.backends or list(solvers.backend_names())
    fastest = backends[0]
    records, flex = [], []
    for h in args.sizes:
        for name in backends:
            if name == "superlu" and h <= 0.0625:
                print(f"h = {h}: superlu skipped (about 19 GB at 1.26 M DOF)", flush=True)
                continue
            extra = ["--arpack"] if name == fastest else []
            rec = _run(["--one", str(h), name, "--modes", str(args.modes), *extra])
            if rec is None:
                print(f"h = {h}, {name}: failed", flush=True)
                continue
            records.append(rec)
            print(json.dumps(rec), flush=True)
    for h in args.flex:
        rec = _run(["--one-flex", str(h), "--flex-chunks", *map(str, args.flex_chunks)])
        if rec is not None:
            flex.append(rec)
            print(json.dumps(rec), flush=True)

    RESULTS.mkdir(exist_ok=True)
    meta = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "threads": os.environ.get("TIVBI_THREADS", ""),
    }
    (RESULTS / "dense_solvers.json").write_text(
        json.dumps({"meta": meta, "records": records, "flexibility": flex}, indent=2)
    )
    lines = [
        "# Sparse direct backends on the paper girder",
        "",
        f"Python {meta['python']}, {meta['machine']}, {meta['cpus']} cores (shared: see the load averages "
        "in the JSON). `python benchmarks/bench_dense_solvers.py`; each (size, backend) in its own process.",
        "",
        *_table(records),
        "",
        *_ratios(records),
        "",
        "Other backends: python-mumps (MUMPS) has one Linux wheel on PyPI (0.0.2), built against NumPy 1.x: "
        "it does not import under NumPy 2; its later releases are source only (they need the MUMPS "
        "libraries). scikit-sparse (CHOLMOD) has no wheel (source only, needs libsuitesparse). Neither "
        "is offered; SuperLU stays the fallback where MKL is missing.",
        "",
    ]
    for r in flex:
        pc = ", ".join(f"{c}: {v * 1e3:.0f} ms" for c, v in r["solve_s_per_column"].items())
        key = next(k for k in r if k.startswith("flexibility_s_chunk_"))
        lines += [
            f"Flexibility at h = {r['h_m']} m ({r['free_dof']:,} DOF, {r['backend']}): {r['dofs']} wheel-path "
            f"DOFs from {r['points']} points; solve time per column by chunk size {pc}; full block "
            f"{r[key]:.0f} s with chunk {key.rsplit('_', 1)[1]} (after a {r['factor_s']:.0f} s factorisation); "
            f"peak RSS {r['peak_gb']:.1f} GB."
        ]
        if "schur_inverse_s" in r:
            lines += [
                f"PARDISO Schur complement (solvers.pardiso_inverse_block, its own factorisation included): "
                f"{r['schur_inverse_s']:.0f} s, peak RSS {r['peak_schur_gb']:.1f} GB, agrees with the chunked "
                f"block to {r['schur_vs_chunked_rel_diff']:.1e}."
            ]
        lines += [""]
    (RESULTS / "dense_solvers.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
