"""Cost of stress output: the Taichi stress recovery of every shell against the K·u
product of the same model (both on the paper girder), the per-step cost of
monitoring rows, and a run of the default case with 10 monitoring points against
the same run without any.

Run:  python benchmarks/bench_stress.py [--sizes 0.5 0.25 0.125] [--run-h 0.125]
Writes benchmarks/results/stress.json and stress.md (one run, one machine: compare ratios).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import time
from pathlib import Path

import numpy as np
from bench_operator import best_of  # this folder's timing helper

from tivbi import backend, presets
from tivbi.case import StressCase
from tivbi.pipeline import bridge_of, forget_bridges, simulate_case

RESULTS = Path(__file__).parent / "results"
REPEAT = 5


def recovery_costs(h: float) -> dict:
    """Seconds per call (best of REPEAT) of K·u, shell stresses on one surface and all
    three, and 10 monitoring rows applied to u, on the paper girder at h."""
    model = bridge_of(presets.case("paper", h=h).bridge).model
    u = np.random.default_rng(0).standard_normal((model.n_nodes, 6)) * 1e-4
    op = model.stiffness_operator()
    op.apply(u)  # compile and warm up
    model.shell_stress(u, "top")
    t_ku = best_of(lambda: op.apply(u), REPEAT)
    t_one = best_of(lambda: model.shell_stress(u, "top"), REPEAT)
    t_three = best_of(lambda: [model.shell_stress(u, s) for s in ("top", "mid", "bottom")], REPEAT)
    shells = np.linspace(0, len(model.shells) - 1, 10).astype(int)
    dofs, weights = model.stress_rows(shells, "bottom", "sxx")
    flat = u.ravel()
    t_rows = best_of(lambda: np.einsum("mk,mk->m", weights, flat[dofs]), 50)
    row = dict(
        h_m=h,
        dof=6 * model.n_nodes,
        shells=len(model.shells),
        ku_s=t_ku,
        stress_one_surface_s=t_one,
        stress_three_surfaces_s=t_three,
        ten_rows_s=t_rows,
        stress_over_ku=t_one / t_ku,
        rows_over_ku=t_rows / t_ku,
    )
    print(row, flush=True)
    forget_bridges()
    return row


def ten_points() -> list[StressCase]:
    """The paper case's five points and five more along the bottom slab and webs."""
    base = list(presets.case("paper").output.stresses)
    extra = [
        StressCase(name=f"bottom_{x:g}_sxx", x_m=x, y_m=0.0, part="bottom", surface="bottom", component="sxx")
        for x in (5.0, 10.0, 20.0)
    ] + [
        StressCase(name=f"web_{x:g}_tau", x_m=x, y_m=3.2, z_m=-1.0, part="web", surface="mid", component="tau_web")
        for x in (3.0, 27.0)
    ]
    return base + extra


def monitored_run(h: float) -> dict:
    """Wall time of the default case at h, modal, without and with 10 monitoring points
    (after an untimed run that builds the bridge and its modes, which both share)."""
    case = presets.case("paper", h=h)
    simulate_case(case.replace({"output.stresses": ()}), "modal")
    out = {}
    for label, points in (("none", ()), ("ten", tuple(ten_points()))):
        c = case.replace({"output.stresses": points})
        t = time.perf_counter()
        r = simulate_case(c, "modal")
        out[label] = dict(wall_s=time.perf_counter() - t, steps=len(r.t) - 1, monitors=len(r.monitors))
        print(h, label, out[label], flush=True)
    out["h_m"] = h
    out["extra_s"] = out["ten"]["wall_s"] - out["none"]["wall_s"]
    out["ratio"] = out["ten"]["wall_s"] / out["none"]["wall_s"]
    out["peak_rss_gib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    forget_bridges()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.5, 0.25, 0.125])
    ap.add_argument("--run-h", type=float, default=0.125)
    args = ap.parse_args()
    costs = [recovery_costs(h) for h in args.sizes]
    run = monitored_run(args.run_h)
    meta = dict(
        machine=platform.node(),
        processor=platform.processor(),
        threads=backend.threads() or os.cpu_count(),
        arch=backend.arch(),
        date=time.strftime("%Y-%m-%d %H:%M"),
    )
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "stress.json").write_text(json.dumps(dict(meta=meta, recovery=costs, run=run), indent=1))
    lines = [
        "# Cost of stress output",
        "",
        f"{meta['date']}, {meta['machine']}, {meta['threads']} thread(s): `python benchmarks/bench_stress.py`.",
        f"Best of {REPEAT} calls each, paper girder at each h, Taichi arch {meta['arch']}.",
        "",
        "| h (m) | DOF | shells | K·u (ms) | stresses, 1 surface (ms) | 3 surfaces (ms) | 10 rows · u (µs) "
        "| 1 surface / K·u | 10 rows / K·u |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in costs:
        lines.append(
            f"| {c['h_m']:g} | {c['dof']} | {c['shells']} | {1e3 * c['ku_s']:.2f} | "
            f"{1e3 * c['stress_one_surface_s']:.2f} | {1e3 * c['stress_three_surfaces_s']:.2f} | "
            f"{1e6 * c['ten_rows_s']:.1f} | {c['stress_over_ku']:.2f} | {c['rows_over_ku']:.2e} |"
        )
    lines += [
        "",
        f"Default case (modal, h = {run['h_m']:g} m, {run['none']['steps']} steps), same process, after a run that",
        "built the bridge and its modes (both runs share them); the 10-point run also computes 10 more static",
        "influence surfaces and a new flexibility block (the points' DOFs join the wheel paths'):",
        f"no monitoring points {run['none']['wall_s']:.1f} s, 10 points {run['ten']['wall_s']:.1f} s "
        f"(+{run['extra_s']:.1f} s, x{run['ratio']:.2f}); peak RSS of the benchmark {run['peak_rss_gib']:.2f} GiB.",
    ]
    (RESULTS / "stress.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
