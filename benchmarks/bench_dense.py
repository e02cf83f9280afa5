"""The paper case end to end on dense girder meshes: every phase's time, steps,
peak RSS, factor entries, for each sparse solver backend, in one run.

Each (h, backend, method) runs ``tivbi run --h H --frames 0`` in its own process
(so peak RSS is that run's), with TIVBI_PROGRESS phase lines parsed for the
phase times; then, in one process, two seeds of the same bridge are run back to
back (what a study's second run costs once the bridge's modes and flexibility
exist). Results: benchmarks/results/dense.md and dense.json.

    python benchmarks/bench_dense.py                       # h = 0.5, 0.25, 0.125, 0.0625, modal
    python benchmarks/bench_dense.py --sizes 0.5 0.25 --methods modal implicit --backends pardiso superlu

Rows measured earlier (benchmarks/results/dense.json) are kept unless measured again.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).parent / "results"
PHASE = re.compile(r"tivbi: +(?P<what>[^\n]*?): (?P<s>\d+\.\d) s$", re.M)
SECOND_SEED = """
import json, sys, time
from tivbi import presets
from tivbi.pipeline import run_case
h, method = float(sys.argv[1]), sys.argv[2]
out = {}
for seed in (1, 2):
    t = time.perf_counter()
    _, s = run_case(presets.case("paper", h=h, seed=seed, method=method))
    out[f"seed{seed}_s"] = time.perf_counter() - t
print(json.dumps(out))
"""


def run_one(h: float, backend: str, method: str) -> dict:
    env = {**os.environ, "TIVBI_SOLVER": backend, "TIVBI_PROGRESS": "1"}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        cmd = [
            "/usr/bin/time",
            "-v",
            sys.executable,
            "-m",
            "tivbi",
            "run",
            "--h",
            str(h),
            "--method",
            method,
            "--frames",
            "0",
            "--out",
            str(out),
        ]
        start = time.perf_counter()
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - start
        rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)
        row = {
            "h_m": h,
            "backend": backend,
            "method": method,
            "rc": proc.returncode,
            "wall_s": wall,
            "peak_rss_gib": int(rss.group(1)) / 1024**2 if rss else None,
            "phases_s": {m["what"]: float(m["s"]) for m in PHASE.finditer(proc.stderr)},
        }
        if proc.returncode == 0:
            summary = json.loads((out / "summary.json").read_text())
            row.update(
                {
                    k: summary[k]
                    for k in (
                        "n_dof",
                        "n_steps",
                        "dt_s",
                        "n_modes",
                        "impact_factor",
                        "max_dynamic_deflection_m",
                        "max_static_deflection_m",
                    )
                }
            )
        else:
            row["error"] = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "failed"
    return row


def second_seed(h: float, backend: str, method: str) -> dict:
    env = {**os.environ, "TIVBI_SOLVER": backend}
    proc = subprocess.run(
        [sys.executable, "-c", SECOND_SEED, str(h), method],
        env=env,
        capture_output=True,
        text=True,
        cwd=Path(__file__).parent,
    )
    return json.loads(proc.stdout.strip().splitlines()[-1]) if proc.returncode == 0 else {"error": proc.stderr[-300:]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[0.5, 0.25, 0.125, 0.0625])
    parser.add_argument("--backends", nargs="+", default=["pardiso", "superlu"])
    parser.add_argument("--methods", nargs="+", default=["modal"])
    parser.add_argument(
        "--superlu-max-dof",
        type=float,
        default=4e5,
        help="skip SuperLU above this many DOF (it needs about 19 GB at 1.26 M DOF)",
    )
    args = parser.parse_args()
    # rows of earlier calls are kept unless this call measures the same (h, backend, method)
    old = json.loads((RESULTS / "dense.json").read_text())["rows"] if (RESULTS / "dense.json").is_file() else []
    rows = []
    for h in args.sizes:
        for method in args.methods:
            for backend in args.backends:
                dof = 23424 * (0.5 / h) ** 2
                if backend == "superlu" and dof > args.superlu_max_dof:
                    print(f"h {h:g} m {method} {backend}: skipped (about {dof:.3g} DOF)", flush=True)
                    continue
                row = run_one(h, backend, method)
                if row["rc"] == 0 and method == "modal":
                    row["second_seed"] = second_seed(h, backend, method)
                rows.append(row)
                print(json.dumps(row), flush=True)
    done = {(r["h_m"], r["backend"], r["method"]) for r in rows}
    rows = sorted(
        [r for r in old if (r["h_m"], r["backend"], r["method"]) not in done] + rows,
        key=lambda r: (-r["h_m"], r["method"], r["backend"]),
    )
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "dense.json").write_text(
        json.dumps({"machine": os.uname().nodename, "cpus": os.cpu_count(), "rows": rows}, indent=1)
    )
    lines = [
        "# The paper case on dense meshes, end to end (`python benchmarks/bench_dense.py`)",
        "",
        f"{os.cpu_count()} cores; Taichi on the CPU; each run its own process (`tivbi run --h H --frames 0`).",
        "",
        "| h (m) | DOF | method | solver | wall (s) | peak RSS (GiB) | steps | modes | phases (s) | "
        "2nd seed in one process (s) | impact factor | peak (mm) |",
        "|---" * 12 + "|",
    ]
    for r in rows:
        phases = "; ".join(f"{k} {v:.1f}" for k, v in r["phases_s"].items())
        seed = r.get("second_seed", {}).get("seed2_s")
        lines.append(
            f"| {r['h_m']:g} | {r.get('n_dof', '-')} | {r['method']} | {r['backend']} | {r['wall_s']:.1f} | "
            f"{r['peak_rss_gib']:.2f} | {r.get('n_steps', '-')} | {r.get('n_modes', '-')} | {phases} | "
            f"{'-' if seed is None else f'{seed:.1f}'} | "
            f"{r.get('impact_factor', float('nan')):.4f} | {1e3 * r.get('max_dynamic_deflection_m', 0):.4f} |"
        )
    (RESULTS / "dense.md").write_text("\n".join(lines) + "\n")
    print("wrote benchmarks/results/dense.md, dense.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
