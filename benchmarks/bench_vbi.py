"""Time per VBI run for each integrator on the default box girder (paper case at
120 km/h, 3D grade B), and the explicit step cost vs DOF up to the dense mesh.

Run:  python benchmarks/bench_vbi.py [--sizes 1.0 0.5 0.25 0.125 0.0625] [--skip-runs]
Writes benchmarks/results/vbi.json and vbi.md (one run, one machine: compare ratios).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from tivbi import backend, presets
from tivbi.pipeline import bridge_of, forget_bridges, simulate_case
from tivbi.vbi import explicit
from tivbi.vbi.contact import contact_history
from tivbi.vbi.simulate import _roads, traffic_of

RESULTS = Path(__file__).parent / "results"


def integrator_runs() -> list[dict]:
    case = presets.case("paper", speed_kmh=120, grade="B", tracks="3d", seed=1)
    t = time.perf_counter()
    bridge_of(case.bridge)
    build_s = time.perf_counter() - t
    rows = []
    for method in ("modal", "modal", "implicit", "explicit"):
        t = time.perf_counter()
        r = simulate_case(case, method)
        wall = time.perf_counter() - t
        rows.append(
            dict(
                method=method,
                wall_s=wall,
                n_steps=r.info["n_steps"],
                dt_s=r.info["dt_s"],
                n_dof=r.info["n_dof"],
                n_modes=r.info["n_modes"],
                peak_mm=1e3 * float(r.midspan_deflection_m.max()),
                build_s=build_s,
            )
        )
        print(
            f"{method:9s} {wall:8.2f} s  {r.info['n_steps']:6d} steps of {r.info['dt_s']:.2e} s  "
            f"{r.info['n_dof']} DOF  peak {rows[-1]['peak_mm']:.4f} mm"
        )
    rows[0]["note"] = "first modal run: modes and static correction computed"
    rows[1]["note"] = "second modal run: modes reused"
    return rows


def explicit_step_costs(sizes, steps: int = 200) -> list[dict]:
    rows = []
    for h in sizes:
        case = presets.case("paper", speed_kmh=60, grade="B", h=h)
        t = time.perf_counter()
        bridge = bridge_of(case.bridge)
        model, deck = bridge.model, bridge.deck
        build = time.perf_counter() - t
        stable = explicit.stable_step_s(model.system(), safety=1.0)
        traffic = traffic_of(case, deck.x_range_m)
        tgrid = 0.8 * stable * np.arange(steps + 1)
        contact = contact_history(deck, traffic, _roads(case, traffic), tgrid)
        outputs = deck.points(np.array([15.0]), np.array([0.0]))
        solver = explicit.ExplicitBridge(model.system(), outputs, stable_dt_s=stable)
        explicit.integrate(solver, contact)  # warm-up (kernels, caches)
        t = time.perf_counter()
        explicit.integrate(solver, contact)
        per_step = (time.perf_counter() - t) / steps
        u = np.random.default_rng(0).standard_normal((model.n_nodes, 6))
        op = model.stiffness_operator()
        t = time.perf_counter()
        for _ in range(20):
            op.apply(u)
        matvec = (time.perf_counter() - t) / 20
        rows.append(
            dict(
                h_m=h,
                n_dof=6 * model.n_nodes,
                build_s=build,
                stable_dt_s=stable,
                step_ms=1e3 * per_step,
                matvec_ms=1e3 * matvec,
            )
        )
        print(
            f"h {h:6.4f} m  {6 * model.n_nodes:8d} DOF  stable dt {stable:.2e} s  "
            f"step {1e3 * per_step:7.3f} ms (K u {1e3 * matvec:7.3f} ms)"
        )
        del bridge, model, deck, solver
        forget_bridges()  # free the model before the next (larger) one
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[1.0, 0.5, 0.25, 0.125, 0.0625])
    parser.add_argument("--skip-runs", action="store_true", help="only the explicit step costs")
    args = parser.parse_args()
    backend.ensure()
    runs = [] if args.skip_runs else integrator_runs()
    steps = explicit_step_costs(args.sizes)
    meta = dict(
        machine=platform.node(),
        cores=os.cpu_count(),
        arch=backend.arch(),
        command="python benchmarks/bench_vbi.py",
        date=time.strftime("%Y-%m-%d"),
    )
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "vbi.json").write_text(json.dumps(dict(meta=meta, runs=runs, explicit_steps=steps), indent=2))
    lines = [
        "# VBI runs and explicit step cost",
        "",
        f"{meta['date']}, {meta['cores']} cores, Taichi arch {meta['arch']}; `{meta['command']}`",
        "",
    ]
    if runs:
        lines += [
            "Paper case, 120 km/h, 3D grade B, default mesh (h = 0.5 m):",
            "",
            "| method | wall (s) | steps | dt (s) | DOF | modes | peak (mm) | note |",
            "|---|---:|---:|---:|---:|---:|---:|---|",
        ]
        lines += [
            f"| {r['method']} | {r['wall_s']:.2f} | {r['n_steps']} | {r['dt_s']:.2e} | {r['n_dof']} | "
            f"{r['n_modes']} | {r['peak_mm']:.4f} | {r.get('note', '')} |"
            for r in runs
        ]
        lines.append("")
    lines += [
        "Explicit central differences, cost of one step (bridge K u, vehicles, contact):",
        "",
        "| h (m) | DOF | stable dt (s) | step (ms) | K u (ms) |",
        "|---:|---:|---:|---:|---:|",
    ]
    lines += [
        f"| {r['h_m']} | {r['n_dof']} | {r['stable_dt_s']:.2e} | {r['step_ms']:.3f} | {r['matvec_ms']:.3f} |"
        for r in steps
    ]
    (RESULTS / "vbi.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
