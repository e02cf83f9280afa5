"""Explicit integration at the memory-traffic limit: the girder's K u (chunked,
renumbered) against a NumPy read of the same bytes, the fused explicit step
against its K u, renumbering, float32 coefficients, the per-part stable step,
and the default case on the dense mesh (h = 0.0625 m, 1.26 M DOF).

Run:  python benchmarks/bench_explicit.py [--sizes 0.5 0.25 0.125] [--dense-steps 2000] [--no-dense]
Writes benchmarks/results/explicit.json and explicit.md. Ratios are from one run
on one machine; every time is the best of several repeats, wall clock and CPU
time of the process (the machine is shared: the CPU time shows how much of the
wall time was spent computing).
"""
from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from tivbi import backend, presets
from tivbi.fem.operator import _chunked_apply, chunked_stiffness, prepared_launch
from tivbi.fem.renumber import bandwidth
from tivbi.pipeline import bridge_of, forget_bridges
from tivbi.vbi import DeckSurface, explicit
from tivbi.vbi import explicit_kernels as xk
from tivbi.vbi.contact import contact_history
from tivbi.vbi.simulate import _roads, time_grid, traffic_of

RESULTS = Path(__file__).parent / "results"


def timed(f, n: int, repeat: int = 7) -> dict:
    """Best per-call wall and CPU (process) time over ``repeat`` rounds of ``n`` calls, ms."""
    walls, cpus = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        for _ in range(n):
            f()
        walls.append((time.perf_counter() - w) / n)
        cpus.append((time.process_time() - c) / n)
    return dict(wall_ms=1e3 * min(walls), cpu_ms=1e3 * min(cpus))


def floor_read(nbytes: int, n: int) -> dict:
    """The memory-traffic floor: NumPy reading ``nbytes`` (one pass, a sum)."""
    a = np.ones(max(nbytes // 8, 1))
    a.sum()
    return timed(a.sum, n)


def stepper(system, deck, case, n_steps, stable, precision="f64", renumber=True):
    """The integrator's own step loop (explicit._Run) on the case's contact history."""
    traffic = traffic_of(case, deck.x_range_m)
    t = 0.8 * stable * np.arange(n_steps + 1)
    contact = contact_history(deck, traffic, _roads(case, traffic), t)
    outputs = deck.points(np.array([15.0]), np.array([0.0]))
    bridge = explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable, state_every=0, precision=precision,
                                     renumber=renumber)
    op = bridge.operator()
    run = explicit._Run(bridge, contact, op)
    launch = run.launcher(op)
    state = {"j": 0}

    def one():
        run.ri[xk.R_J0] = state["j"] % n_steps
        state["j"] += 1
        launch()

    return one, contact, outputs, bridge


def size_row(h: float, steps: int) -> dict:
    case = presets.case("paper", h=h, speed_kmh=60, grade="A", tracks="3d")
    t0 = time.perf_counter()
    b = bridge_of(case.bridge)
    model, deck = b.model, b.deck
    build_s = time.perf_counter() - t0
    system = model.system()
    t0 = time.perf_counter()
    op = chunked_stiffness(model)
    op_s = time.perf_counter() - t0
    part = op.partition
    n = model.n_nodes
    rng = np.random.default_rng(0)
    u = rng.standard_normal((n, 6))
    y = np.zeros_like(u)
    reps = 40 if n * 6 < 100_000 else 10
    old = model.stiffness_operator()
    old.apply(u)
    r = dict(h_m=h, n_dof=6 * n, elements=len(model.shells) + len(model._line_data()[0]), build_s=build_s,
             operator_build_s=op_s, chunks=op.n_chunks, boundary_node_fraction=len(part.boundary) / n,
             bandwidth_user=bandwidth([model.shells.connectivity]),
             bandwidth_rcm=bandwidth([model.shells.connectivity], part.rank))
    r["ku_old"] = timed(lambda: old.apply(u), reps)
    r["ku_public"] = timed(lambda: op.apply(u), reps)
    internal = prepared_launch(_chunked_apply, op.opi, op.kd, op.aux, u, y, op.slots)
    r["ku"] = timed(internal, reps)
    plain = chunked_stiffness(model, renumber=False)
    internal_user = prepared_launch(_chunked_apply, plain.opi, plain.kd, plain.aux, u, y, plain.slots)
    r["ku_user_order"] = timed(internal_user, reps)
    # bytes one product must move: coefficients + connectivity and slot maps + u read + y written
    r["bytes"] = op.element_bytes() + 2 * u.nbytes
    r["floor"] = floor_read(r["bytes"], reps)
    stable = explicit.stable_step_s(system, safety=1.0)
    r["stable_dt_s"] = stable
    one, contact, outputs, bridge = stepper(system, deck, case, steps, stable)
    one()
    r["step"] = timed(one, min(steps, 200), repeat=5)
    t0 = time.perf_counter()
    explicit.integrate(bridge, contact)
    r["integrate_wall_s"] = time.perf_counter() - t0
    r["integrate_steps"] = steps
    for k in ("ku_old", "ku_public", "ku", "ku_user_order", "step"):
        r[k + "_over_floor_wall"] = r[k]["wall_ms"] / r["floor"]["wall_ms"]
    r["step_over_ku_wall"] = r["step"]["wall_ms"] / r["ku"]["wall_ms"]
    r["step_over_ku_cpu"] = r["step"]["cpu_ms"] / r["ku"]["cpu_ms"]
    r["ku_over_floor_cpu"] = r["ku"]["cpu_ms"] / r["floor"]["cpu_ms"]
    if h <= 0.5:
        r["stable_report"] = explicit.stable_step_report(system).table()
    print(f"h {h:6.4f}  {6 * n:8d} DOF  K u {r['ku']['wall_ms']:.3f} ms (floor {r['floor']['wall_ms']:.3f}, "
          f"x{r['ku_over_floor_wall']:.2f}; old {r['ku_old']['wall_ms']:.3f}; user order "
          f"{r['ku_user_order']['wall_ms']:.3f})  step {r['step']['wall_ms']:.3f} ms (x{r['step_over_ku_wall']:.3f} K u)",
          flush=True)
    return r


def float32_check(h: float, steps: int) -> dict:
    """f32 element coefficients: K u time and error, and the coupled response."""
    case = presets.case("paper", h=h, speed_kmh=120, fields={"analysis.approach_m": 0.05})
    b = bridge_of(case.bridge)
    model, deck = b.model, b.deck
    system = model.system()
    stable = explicit.stable_step_s(system, safety=1.0)
    op64, op32 = chunked_stiffness(model), chunked_stiffness(model, precision="f32")
    loads = np.zeros((model.n_nodes, 6))
    loads[np.argmin(np.abs(model.nodes[:, 0] - 15.0) + np.abs(model.nodes[:, 1]) + np.abs(model.nodes[:, 2])), 2] = -1e5
    us = model.solve_static(loads)  # a smooth field: K u is a small difference of large element terms
    k64, k32 = op64.apply(us), op32.apply(us)
    u = np.random.default_rng(0).standard_normal((model.n_nodes, 6))
    y = np.zeros_like(u)
    reps = 20
    t64 = timed(prepared_launch(_chunked_apply, op64.opi, op64.kd, op64.aux, u, y, op64.slots), reps)
    t32 = timed(prepared_launch(_chunked_apply, op32.opi, op32.kd, op32.aux, u, y, op32.slots), reps)
    traffic = traffic_of(case, deck.x_range_m)
    t = 0.8 * stable * np.arange(steps + 1)
    contact = contact_history(deck, traffic, _roads(case, traffic), t)
    outputs = deck.points(np.array([15.0, 5.0]), np.array([0.0, 0.0]))
    hist = {p: explicit.integrate(explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable, state_every=0,
                                                          precision=p), contact) for p in ("f64", "f32")}
    d64, d32 = hist["f64"].deck_m, hist["f32"].deck_m
    out = dict(h_m=h, ku_static_field_rel_err=float(np.abs(k32 - k64).max() / np.abs(k64).max()),
               ku_static_field_rel_err_free=float(np.abs((k32 - k64) * system.free_mask()).max()
                                                  / np.abs(loads).max()),
               ku_f64=t64, ku_f32=t32, steps=steps,
               deck_history_rel_err=float(np.abs(d32 - d64).max() / np.abs(d64).max()),
               force_history_rel_err=float(np.abs(hist["f32"].force_n - hist["f64"].force_n).max()
                                           / np.abs(hist["f64"].force_n).max()))
    print(f"f32 h {h}: K u(static) err {out['ku_static_field_rel_err']:.2e} (residual vs load "
          f"{out['ku_static_field_rel_err_free']:.2e}), deck history err {out['deck_history_rel_err']:.2e}, "
          f"K u {t32['wall_ms']:.3f} vs {t64['wall_ms']:.3f} ms", flush=True)
    return out


def dense_default_case(steps: int) -> dict:
    """presets.case("paper") (60 km/h, 3D grade A) on h = 0.0625 m: the integrator's
    step timed over ``steps`` steps of the run's own grid, extrapolated to all steps."""
    case = presets.case("paper", h=0.0625)
    t0 = time.perf_counter()
    b = bridge_of(case.bridge)
    model, deck = b.model, b.deck
    build_s = time.perf_counter() - t0
    system = model.system()
    t0 = time.perf_counter()
    stable = explicit.stable_step_s(system, safety=1.0)
    stable_s = time.perf_counter() - t0
    grid = time_grid(case, b, "explicit")
    n_total = len(grid) - 1
    t0 = time.perf_counter()
    traffic = traffic_of(case, deck.x_range_m)
    contact = contact_history(deck, traffic, _roads(case, traffic), grid[: steps + 1])
    contact_s = time.perf_counter() - t0
    outputs = deck.points(np.array([15.0]), np.array([0.0]))
    bridge = explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable, state_every=0)
    t0 = time.perf_counter()
    bridge.operator()
    op_s = time.perf_counter() - t0
    t0, c0 = time.perf_counter(), time.process_time()
    explicit.integrate(bridge, contact)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    per_step = wall / steps
    out = dict(h_m=0.0625, n_dof=6 * model.n_nodes, build_s=build_s, stable_step_s=stable_s, stable_dt_s=stable,
               dt_s=float(grid[1] - grid[0]), n_steps_full=n_total, steps_timed=steps, timed_wall_s=wall,
               timed_cpu_s=cpu, operator_build_s=op_s, contact_s_for_timed=contact_s,
               step_ms=1e3 * per_step, extrapolated_integration_s=per_step * n_total,
               extrapolated_total_s=build_s + stable_s + op_s + per_step * n_total)
    print(f"dense default case: {out['n_dof']} DOF, {n_total} steps of {out['dt_s']:.3e} s; {steps} steps took "
          f"{wall:.1f} s ({1e3 * per_step:.2f} ms/step) -> full run {out['extrapolated_integration_s'] / 60:.1f} min "
          f"of integration", flush=True)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[0.5, 0.25, 0.125])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--dense-steps", type=int, default=2000)
    parser.add_argument("--no-dense", action="store_true")
    args = parser.parse_args()
    backend.ensure()
    meta = dict(machine=platform.node(), processor=platform.processor(), cores=os.cpu_count(), arch=backend.arch(),
                threads=os.environ.get("TIVBI_THREADS", "all"), command="python benchmarks/bench_explicit.py",
                date=time.strftime("%Y-%m-%d %H:%M"), load_average_start=os.getloadavg())
    rows = []
    for h in args.sizes:
        rows.append(size_row(h, args.steps))
        forget_bridges()
        gc.collect()
    f32 = [float32_check(0.5, 3000)]
    forget_bridges()
    gc.collect()
    dense = None if args.no_dense else dense_default_case(args.dense_steps)
    meta["load_average_end"] = os.getloadavg()
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "explicit.json").write_text(json.dumps(dict(meta=meta, sizes=rows, float32=f32, dense=dense),
                                                      indent=2, default=float))
    (RESULTS / "explicit.md").write_text(report(meta, rows, f32, dense))


def report(meta, rows, f32, dense) -> str:
    la0 = ", ".join(f"{x:.1f}" for x in meta["load_average_start"])
    la1 = ", ".join(f"{x:.1f}" for x in meta["load_average_end"])
    lines = ["# Explicit integration: K u at the memory-traffic floor, fused steps", "",
             f"{meta['date']}, {meta['cores']} cores, Taichi arch {meta['arch']}, threads {meta['threads']}; "
             f"`{meta['command']}`; load average at start {la0}, at end {la1} (a shared machine: "
             "wall times are the best of 5-7 repeats, CPU = process time, both threads summed).", "",
             "K u of the paper girder (chunked, RCM-renumbered, one pass over the element data) against the "
             "floor, a NumPy read (`a.sum()`) of the bytes one product must move (element coefficients, "
             "connectivity and slot maps, u read, y written); `old`: the previous two-kernel ElementOperator; "
             "`public`: `apply()` with the permutations to and from the user numbering; `user order`: the same "
             "chunked kernel without renumbering. Times in ms, wall (CPU).", "",
             "| h (m) | DOF | chunks | boundary nodes | bandwidth user / RCM | floor | K u | K u / floor | "
             "K u user order | public | old | explicit step | step / K u |",
             "|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        def f(k):
            return f"{r[k]['wall_ms']:.3f} ({r[k]['cpu_ms']:.3f})"
        lines.append(
            f"| {r['h_m']} | {r['n_dof']} | {r['chunks']} | {100 * r['boundary_node_fraction']:.0f} % | "
            f"{r['bandwidth_user']} / {r['bandwidth_rcm']} | {f('floor')} | {f('ku')} | "
            f"{r['ku_over_floor_wall']:.2f} ({r['ku_over_floor_cpu']:.2f}) | {f('ku_user_order')} | {f('ku_public')} | "
            f"{f('ku_old')} | {f('step')} | {r['step_over_ku_wall']:.3f} ({r['step_over_ku_cpu']:.3f}) |")
    lines += ["", "Float32 element coefficients (accumulation in f64):", "",
              "| h (m) | K u f64 (ms) | K u f32 (ms) | K u error on a static deflection field | "
              "coupled deck history error (steps) |", "|---:|---:|---:|---:|---:|"]
    for r in f32:
        lines.append(f"| {r['h_m']} | {r['ku_f64']['wall_ms']:.3f} | {r['ku_f32']['wall_ms']:.3f} | "
                     f"{r['ku_static_field_rel_err']:.2e} | {r['deck_history_rel_err']:.2e} ({r['steps']}) |")
    for r in rows:
        if "stable_report" in r:
            lines += ["", f"Stable step per part, h = {r['h_m']} m (element-by-element bound, "
                      "`explicit.stable_step_report`):", "", r["stable_report"]]
    if dense:
        lines += ["", "Default case (`presets.case(\"paper\")`, 60 km/h, 3D grade A) on h = 0.0625 m, explicit:", "",
                  f"- {dense['n_dof']} DOF, {dense['n_steps_full']} steps of {dense['dt_s']:.3e} s "
                  f"(0.8 x the stable step {dense['stable_dt_s']:.3e} s)",
                  f"- model build {dense['build_s']:.1f} s, stable step (power iteration) {dense['stable_step_s']:.1f} s, "
                  f"chunked operator {dense['operator_build_s']:.1f} s",
                  f"- {dense['steps_timed']} steps of the run's grid timed: {dense['timed_wall_s']:.1f} s wall "
                  f"({dense['timed_cpu_s']:.1f} s CPU), {dense['step_ms']:.2f} ms per step",
                  f"- extrapolated to the full run: integration {dense['extrapolated_integration_s'] / 60:.1f} min, "
                  f"with build and set-up {dense['extrapolated_total_s'] / 60:.1f} min (not run in full; the "
                  "static influence-surface reference of `simulate` is not included)"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
