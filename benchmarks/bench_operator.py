"""K @ u: Taichi matrix-free (element by element) vs SciPy's assembled CSR product,
plus the memory-traffic floor, and element + assembly time vs DOF.

Run:  python benchmarks/bench_operator.py [--max-n 400]
Writes benchmarks/results/operator.json and operator.md. Ratios are measured in
one run on one machine; absolute times depend on it.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from tivbi import backend
from tivbi.fem import Model, ShellSection

RESULTS = Path(__file__).parent / "results"


def plate_mesh(n: int):
    """n x n quads on a gently curved 10 m plate (so no element is exactly flat)."""
    x = np.linspace(0.0, 10.0, n + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    nodes = np.c_[X.ravel(), Y.ravel(), 0.05 * np.sin(X.ravel() / 3.0) * np.cos(Y.ravel() / 4.0)]
    i = (np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]).ravel()
    quads = np.stack([i, i + n + 1, i + n + 2, i + 1], axis=-1)
    return nodes, quads


def best_of(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def copy_bandwidth_gbs(nbytes: int = 400_000_000) -> float:
    a = np.ones(nbytes // 8)
    b = np.empty_like(a)
    np.copyto(b, a)
    t = best_of(lambda: np.copyto(b, a), 5)
    return 2 * a.nbytes / t / 1e9


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[40, 80, 130, 250, 400])
    args = parser.parse_args()
    backend.ensure()
    bw = copy_bandwidth_gbs()
    rows = []
    for n in args.sizes:
        nodes, quads = plate_mesh(n)
        m = Model(nodes)
        m.add_shells(quads, ShellSection(E=2e11, nu=0.3, t=0.05, rho=8000.0))
        t = time.perf_counter()
        kloc, geom = m.shell_element_data("K")
        t_elem = time.perf_counter() - t
        t = time.perf_counter()
        K = m.stiffness()
        t_asm = time.perf_counter() - t
        op = m.stiffness_operator()
        u = np.random.default_rng(0).standard_normal((len(nodes), 6))
        uf = u.ravel()
        repeat = 20 if n <= 130 else 5
        op.apply(u)
        t_mf = best_of(lambda: op.apply(u), repeat)
        t_sp = best_of(lambda: K @ uf, repeat)
        err = np.abs(op.apply(u).ravel() - K @ uf).max() / np.abs(K @ uf).max()
        # element data + gathered u (once per element) + element results (write, read) + y
        ye_bytes = len(quads) * 24 * 8
        traffic = kloc.nbytes + geom.nbytes + 16 * len(quads) + 2 * ye_bytes + ye_bytes + 2 * uf.nbytes
        floor = traffic / (bw * 1e9)
        csr_bytes = K.data.nbytes + K.indices.nbytes + K.indptr.nbytes + 2 * uf.nbytes
        rows.append(
            dict(
                dof=6 * len(nodes),
                elements=len(quads),
                element_s=t_elem,
                assembly_s=t_asm,
                matfree_s=t_mf,
                scipy_s=t_sp,
                speedup_vs_scipy=t_sp / t_mf,
                matfree_floor_s=floor,
                matfree_over_floor=t_mf / floor,
                scipy_floor_s=csr_bytes / (bw * 1e9),
                rel_err=err,
            )
        )
        r = rows[-1]
        print(
            f"{r['dof']:>8d} DOF  elements {t_elem:6.2f} s  assembly {t_asm:6.2f} s  "
            f"K@u matrix-free {1e3 * t_mf:7.2f} ms  SciPy {1e3 * t_sp:7.2f} ms  "
            f"SciPy/MF {r['speedup_vs_scipy']:5.2f}  MF/floor {r['matfree_over_floor']:5.2f}  err {err:.1e}"
        )
    meta = dict(
        machine=platform.node(),
        processor=platform.processor(),
        cores=os.cpu_count(),
        arch=backend.arch(),
        copy_bandwidth_gbs=bw,
        command="python benchmarks/bench_operator.py",
        date=time.strftime("%Y-%m-%d"),
    )
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "operator.json").write_text(json.dumps(dict(meta=meta, rows=rows), indent=2))
    lines = [
        "# K @ u: Taichi matrix-free vs SciPy CSR; element and assembly time",
        "",
        f"{meta['date']}, {meta['cores']} cores, Taichi arch {meta['arch']}, "
        f"copy bandwidth {bw:.1f} GB/s; `{meta['command']}`",
        "",
        "| DOF | elements | element matrices (s) | assembly (s) | matrix-free (ms) | SciPy (ms) "
        "| SciPy / matrix-free | matrix-free / traffic floor | rel. error |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['dof']} | {r['elements']} | {r['element_s']:.2f} | {r['assembly_s']:.2f} | "
            f"{1e3 * r['matfree_s']:.2f} | {1e3 * r['scipy_s']:.2f} | {r['speedup_vs_scipy']:.2f} | "
            f"{r['matfree_over_floor']:.2f} | {r['rel_err']:.1e} |"
        )
    (RESULTS / "operator.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
