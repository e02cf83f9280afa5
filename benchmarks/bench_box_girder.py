"""The paper's box girder: time and memory to build, assemble and solve its modes vs mesh size.

Run:  python benchmarks/bench_box_girder.py [--sizes 1 0.5 0.25 0.125 0.0625] [--k 10]
Writes benchmarks/results/box_girder.json and box_girder.md.

Each size runs in its own process, so that the peak resident memory
(``resource.getrusage``, the whole process: Python, Taichi, matrices, LU
factor) belongs to that size alone. Phases: mesh (geometry + quads), model
(shell/beam sets, supports), K (Taichi element kernels + BSR assembly), M,
factor (SuperLU of the free-DOF K, symmetric minimum-degree ordering, see
tivbi.fem.solvers.factorize), eigen (shift-invert Lanczos for k modes), kinds
(effective masses and classification). Absolute times depend on the machine;
compare sizes within one run.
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

RESULTS = Path(__file__).parent / "results"


def one(h: float, k: int) -> dict:
    """Benchmark one mesh size in this process; returns the record."""
    from tivbi import backend
    from tivbi.mesh import mesh_box_girder
    from tivbi.modal import tabulate
    from tivbi.presets import PAPER_STIFFENERS, model_from_mesh, paper_girder
    from tivbi.presets.stiffeners import add_stiffeners

    backend.ensure()
    rec = {"h_m": h}
    t = time.perf_counter()
    girder = paper_girder("corrugated")
    mesh = add_stiffeners(mesh_box_girder(girder, h), PAPER_STIFFENERS["corrugated"], girder.diaphragm_x)
    rec["mesh_s"] = time.perf_counter() - t
    rec.update(nodes=mesh.n_nodes, quads=mesh.n_quads, dof=mesh.n_dof)
    t = time.perf_counter()
    model = model_from_mesh(mesh)
    rec["model_s"] = time.perf_counter() - t
    t = time.perf_counter()
    K = model.stiffness()
    rec["K_s"] = time.perf_counter() - t
    t = time.perf_counter()
    model.mass()
    rec["M_s"] = time.perf_counter() - t
    rec["K_nnz"] = int(K.nnz)
    t = time.perf_counter()
    rec["factor_entries"] = model.factor_entries()
    rec["factor_s"] = time.perf_counter() - t
    rec["free_dof"] = int(len(model.free_dofs()))
    t = time.perf_counter()
    freqs, shapes = model.modes(k)
    rec["eigen_s"] = time.perf_counter() - t
    t = time.perf_counter()
    table = tabulate(model, freqs, shapes)
    rec["kinds_s"] = time.perf_counter() - t
    rec["f_hz"] = [round(float(f), 5) for f in table.frequencies_hz[:3]]
    rec["total_s"] = sum(rec[p] for p in ("mesh_s", "model_s", "K_s", "M_s", "factor_s", "eigen_s"))
    rec["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return rec


def markdown(records: list[dict], k: int) -> str:
    lines = [
        f"# Paper box girder (corrugated): build, assemble, {k} modes\n",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}. "
        "Times in s, memory = peak RSS of the process for that size.\n",
        "| h (m) | nodes | DOF | mesh | model | K | M | factor | eigen | kinds | total | "
        "LU entries (M) | peak RSS (MB) | f1, f2, f3 (Hz) |",
        "|---" * 14 + "|",
    ]
    for r in records:
        if "error" in r:
            lines.append(f"| {r['h_m']:g} | | | {r['error']} |" + " |" * 10)
            continue
        lines.append(
            f"| {r['h_m']:g} | {r['nodes']} | {r['dof']} | {r['mesh_s']:.2f} | {r['model_s']:.2f} | {r['K_s']:.1f} | "
            f"{r['M_s']:.1f} | {r['factor_s']:.1f} | {r['eigen_s']:.1f} | {r['kinds_s']:.1f} | {r['total_s']:.1f} | "
            f"{r['factor_entries'] / 1e6:.1f} | {r['peak_rss_mb']:.0f} | "
            f"{', '.join(f'{f:.3f}' for f in r['f_hz'])} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[1.0, 0.5, 0.25, 0.125, 0.0625])
    parser.add_argument("--k", type=int, default=10)
    parser.add_argument("--one", type=float, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--timeout", type=float, default=3600.0, help="seconds per size (default 3600)")
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(one(args.one, args.k)))
        return
    records = []
    for h in args.sizes:
        cmd = [sys.executable, __file__, "--one", str(h), "--k", str(args.k)]
        try:
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
        except subprocess.TimeoutExpired:
            records.append({"h_m": h, "error": f"timed out after {args.timeout:g} s"})
            continue
        if run.returncode != 0:
            tail = (run.stderr.strip().splitlines() or ["no output"])[-1]
            records.append({"h_m": h, "error": f"exit {run.returncode}: {tail[:120]}"})
        else:
            records.append(json.loads(run.stdout.strip().splitlines()[-1]))
        print(json.dumps(records[-1]), flush=True)
    RESULTS.mkdir(exist_ok=True)
    meta = {
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "k": args.k,
        "records": records,
    }
    (RESULTS / "box_girder.json").write_text(json.dumps(meta, indent=1))
    (RESULTS / "box_girder.md").write_text(markdown(records, args.k))
    print(markdown(records, args.k))


if __name__ == "__main__":
    main()
