"""The 20 lowest modes of the paper girder on dense meshes: time and memory.

Run:  python benchmarks/bench_modes.py [--sizes 0.125 0.0625] [--modes 20]
Writes benchmarks/results/modes.json and modes.md.

Each size runs in its own process, which builds the girder, makes the free-DOF
system's K (its upper triangle) and M, factorises K (PARDISO where installed) and
calls ``FreeSystem.modes`` (shift-invert thick-restart block Lanczos; K's triangle on
disk from the Lanczos until it is next needed), as ``tivbi run`` does. Per size: seconds of the build,
the factorisation and the eigen-solution, the resident memory (``VmRSS``) after
each and the process's peak (``ru_maxrss``) up to the factor and in all, in GiB (2^30 bytes) and GB (1e9).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

RESULTS = Path(__file__).parent / "results"

ONE = r"""
import json, resource, sys, time
from tivbi import backend, presets

def rss():
    with open("/proc/self/status") as f:
        return next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmRSS"))

backend.ensure()
h, count = float(sys.argv[1]), int(sys.argv[2])
rec = {"h_m": h, "modes": count}
t = time.perf_counter()
model = presets.bridge("paper", h=h)
system = model.system()
rec["free_dof"] = system.n
rec["k_triangle_entries"] = int(system.stiffness_upper.nnz)
rec["m_entries"] = int(system.mass().nnz)  # assembled before the factor, as in FreeSystem.modes
rec.update(build_s=time.perf_counter() - t, rss_build=rss())
t = time.perf_counter()
factor = system.factor()
rec.update(factor_s=time.perf_counter() - t, rss_factor=rss(), backend=system.backend, factor_entries=factor.entries)
rec["peak_factor"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
t = time.perf_counter()
freqs, _ = system.modes(count)
rec.update(eigen_s=time.perf_counter() - t, rss_modes=rss())
rec["peak"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
rec["frequencies_hz"] = [float(f) for f in freqs]
print(json.dumps(rec))
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[0.125, 0.0625])
    parser.add_argument("--modes", type=int, default=20)
    args = parser.parse_args()
    rows = []
    for h in args.sizes:
        proc = subprocess.run([sys.executable, "-c", ONE, str(h), str(args.modes)], capture_output=True, text=True)
        if proc.returncode != 0:
            print(proc.stderr[-2000:], file=sys.stderr)
            return 1
        rec = json.loads(proc.stdout.strip().splitlines()[-1])
        rec["load"] = os.getloadavg()[0]
        rows.append(rec)
        print(json.dumps(rec), flush=True)
    RESULTS.mkdir(exist_ok=True)
    stamp = time.strftime("%Y-%m-%d %H:%M")
    (RESULTS / "modes.json").write_text(json.dumps({"date": stamp, "cpus": os.cpu_count(), "rows": rows}, indent=1))
    gib, gb = 2.0**30, 1e9
    lines = [
        f"# The {args.modes} lowest modes of the paper girder (`python benchmarks/bench_modes.py`)",
        "",
        f"{stamp}, {os.cpu_count()} cores, each size in its own process; memory in GiB (GB in brackets).",
        "",
        "| h (m) | free DOF | backend | factor entries | build (s) | factor (s) | modes (s) | factor + modes (s) "
        "| RSS built | RSS factorised | peak to the factor | peak | lowest, highest (Hz) | load |",
        "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|",
    ]
    for r in rows:
        mem = [f"{r[k] / gib:.2f} ({r[k] / gb:.2f})" for k in ("rss_build", "rss_factor", "peak_factor", "peak")]
        lines.append(
            f"| {r['h_m']:g} | {r['free_dof']} | {r['backend']} | {r['factor_entries'] / 1e6:.1f} M | "
            f"{r['build_s']:.1f} | {r['factor_s']:.1f} | {r['eigen_s']:.1f} | {r['factor_s'] + r['eigen_s']:.1f} | "
            f"{' | '.join(mem)} | {r['frequencies_hz'][0]:.4f}, {r['frequencies_hz'][-1]:.4f} | {r['load']:.1f} |"
        )
    (RESULTS / "modes.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
