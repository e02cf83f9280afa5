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
from tivbi.fem.operator import _chunked_apply, prepared_launch
from tivbi.fem.renumber import bandwidth, rcm_order
from tivbi.pipeline import bridge_of, forget_bridges
from tivbi.vbi import explicit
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


def interleaved(cases: dict, rounds: int = 9) -> dict:
    """{name: (f, n)}: per-call best wall and CPU time (ms) of each, the rounds of
    all names interleaved so that each sees the same (shared) machine."""
    walls = {k: [] for k in cases}
    cpus = {k: [] for k in cases}
    for _ in range(rounds):
        for k, (f, n) in cases.items():
            w, c = time.perf_counter(), time.process_time()
            for _ in range(n):
                f()
            walls[k].append((time.perf_counter() - w) / n)
            cpus[k].append((time.process_time() - c) / n)
    return {k: dict(wall_ms=1e3 * min(walls[k]), cpu_ms=1e3 * min(cpus[k])) for k in cases}


def floor_reader(nbytes: int):
    """The memory-traffic floor: NumPy reading ``nbytes`` (one pass, a sum)."""
    a = np.ones(max(nbytes // 8, 1))
    a.sum()
    return a.sum


def stepper(system, deck, case, n_steps, stable, precision="f64", renumber=True):
    """The integrator's own step loop (explicit._Run) on the case's contact history."""
    traffic = traffic_of(case, deck.x_range_m)
    t = 0.8 * stable * np.arange(n_steps + 1)
    contact = contact_history(deck, traffic, _roads(case, traffic), t)
    outputs = deck.points(np.array([15.0]), np.array([0.0]))
    bridge = explicit.ExplicitBridge(
        system, outputs, (0.0, 0.0), stable, state_every=0, precision=precision, renumber=renumber
    )
    op = bridge.operator()
    run = explicit._Run(bridge, contact, op)
    launch = run.launcher(op)
    state = {"j": 0}

    def one():
        run.ri[xk.R_J0] = state["j"] % n_steps
        state["j"] += 1
        launch()

    return one, contact, outputs, bridge


def rcm_bandwidth(model) -> int:
    """Bandwidth of the shells in reverse Cuthill-McKee order alone (before the chunk sort)."""
    order = rcm_order(model.n_nodes, [model.shells.connectivity, model.line_element_data()[0]])
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return bandwidth([model.shells.connectivity], rank)


def size_row(h: float, steps: int) -> dict:
    case = presets.case("paper", h=h, speed_kmh=60, grade="A", tracks="3d")
    t0 = time.perf_counter()
    b = bridge_of(case.bridge)
    model, deck = b.model, b.deck
    build_s = time.perf_counter() - t0
    system = model.system()
    t0 = time.perf_counter()
    op = model.stiffness_operator()
    op_s = time.perf_counter() - t0
    part = op.partition
    n = model.n_nodes
    rng = np.random.default_rng(0)
    u = rng.standard_normal((n, 6))
    y = np.zeros_like(u)
    reps = 40 if n * 6 < 100_000 else 8
    old = model.stiffness_operator()
    old.apply(u)
    r = dict(
        h_m=h,
        n_dof=6 * n,
        elements=len(model.shells) + len(model.line_element_data()[0]),
        build_s=build_s,
        operator_build_s=op_s,
        chunks=op.n_chunks,
        boundary_node_fraction=len(part.boundary) / n,
        bandwidth_user=bandwidth([model.shells.connectivity]),
        bandwidth_rcm=rcm_bandwidth(model),
        bandwidth_chunked=bandwidth([model.shells.connectivity], part.rank),
    )
    internal = prepared_launch(_chunked_apply, op.opi, op.kd, op.aux, u, y, op.slots)
    plain = model.stiffness_operator(renumber=False)
    internal_user = prepared_launch(_chunked_apply, plain.opi, plain.kd, plain.aux, u, y, plain.slots)
    # bytes one product must move: coefficients + connectivity and slot maps + u read + y written
    r["bytes"] = op.element_bytes() + 2 * u.nbytes
    stable = explicit.stable_step_s(system, safety=1.0)
    r["stable_dt_s"] = stable
    one, contact, outputs, bridge = stepper(system, deck, case, steps, stable)
    one()
    times = interleaved(
        dict(
            ku=(internal, reps),
            step=(one, reps),
            floor=(floor_reader(r["bytes"]), reps),
            ku_user_order=(internal_user, reps),
            ku_public=(lambda: op.apply(u), max(reps // 4, 2)),
            ku_old=(lambda: old.apply(u), max(reps // 4, 2)),
        )
    )
    r.update(times)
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
    print(
        f"h {h:6.4f}  {6 * n:8d} DOF  K u {r['ku']['wall_ms']:.3f} ms (floor {r['floor']['wall_ms']:.3f}, "
        f"x{r['ku_over_floor_wall']:.2f}; old {r['ku_old']['wall_ms']:.3f}; user order "
        f"{r['ku_user_order']['wall_ms']:.3f})  step {r['step']['wall_ms']:.3f} ms "
        f"(x{r['step_over_ku_wall']:.3f} K u)",
        flush=True,
    )
    return r


def shuffled_check(h: float = 0.125) -> dict:
    """What renumbering buys on a badly numbered mesh: the girder with its nodes
    numbered at random, K u with and without the RCM renumbering."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from test_explicit import _shuffled_twin

    model = presets.bridge("paper", h=h)
    twin, _ = _shuffled_twin(model, np.random.default_rng(7))
    u = np.random.default_rng(0).standard_normal((twin.n_nodes, 6))
    y = np.zeros_like(u)
    ops = {name: twin.stiffness_operator(renumber=rn) for name, rn in (("renumbered", True), ("user", False))}
    cases = {name: (prepared_launch(_chunked_apply, o.opi, o.kd, o.aux, u, y, o.slots), 8) for name, o in ops.items()}
    cases["old"] = (lambda: twin.stiffness_operator().apply(u), 3)
    t = interleaved(cases)
    out = dict(
        h_m=h,
        n_dof=6 * twin.n_nodes,
        bandwidth_user=bandwidth([twin.shells.connectivity]),
        bandwidth_rcm=rcm_bandwidth(twin),
        ku_renumbered=t["renumbered"],
        ku_user_order=t["user"],
        ku_old=t["old"],
        boundary_user=len(ops["user"].partition.boundary) / twin.n_nodes,
        boundary_renumbered=len(ops["renumbered"].partition.boundary) / twin.n_nodes,
    )
    print(
        f"shuffled h {h}: K u renumbered {t['renumbered']['wall_ms']:.2f} ms, user order {t['user']['wall_ms']:.2f} "
        f"ms, old {t['old']['wall_ms']:.2f} ms",
        flush=True,
    )
    return out


def float32_check(h: float, steps: int) -> dict:
    """f32 element coefficients: K u time and error, and the coupled response."""
    case = presets.case("paper", h=h, speed_kmh=120, fields={"analysis.approach_m": 0.05})
    b = bridge_of(case.bridge)
    model, deck = b.model, b.deck
    system = model.system()
    stable = explicit.stable_step_s(system, safety=1.0)
    op64, op32 = model.stiffness_operator(), model.stiffness_operator(precision="f32")
    loads = np.zeros((model.n_nodes, 6))
    loads[np.argmin(np.abs(model.nodes[:, 0] - 15.0) + np.abs(model.nodes[:, 1]) + np.abs(model.nodes[:, 2])), 2] = -1e5
    us = model.solve_static(loads)  # a smooth field: K u is a small difference of large element terms
    k64, k32 = op64.apply(us), op32.apply(us)
    u = np.random.default_rng(0).standard_normal((model.n_nodes, 6))
    y = np.zeros_like(u)
    reps = 20
    tt = interleaved(
        dict(
            f64=(prepared_launch(_chunked_apply, op64.opi, op64.kd, op64.aux, u, y, op64.slots), reps),
            f32=(prepared_launch(_chunked_apply, op32.opi, op32.kd, op32.aux, u, y, op32.slots), reps),
        )
    )
    t64, t32 = tt["f64"], tt["f32"]
    traffic = traffic_of(case, deck.x_range_m)
    t = 0.8 * stable * np.arange(steps + 1)
    contact = contact_history(deck, traffic, _roads(case, traffic), t)
    outputs = deck.points(np.array([15.0, 5.0]), np.array([0.0, 0.0]))
    hist = {
        p: explicit.integrate(
            explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable, state_every=0, precision=p), contact
        )
        for p in ("f64", "f32")
    }
    d64, d32 = hist["f64"].deck_m, hist["f32"].deck_m
    out = dict(
        h_m=h,
        ku_static_field_rel_err=float(np.abs(k32 - k64).max() / np.abs(k64).max()),
        ku_static_field_rel_err_free=float(np.abs((k32 - k64) * system.free_mask()).max() / np.abs(loads).max()),
        ku_f64=t64,
        ku_f32=t32,
        steps=steps,
        deck_history_rel_err=float(np.abs(d32 - d64).max() / np.abs(d64).max()),
        force_history_rel_err=float(
            np.abs(hist["f32"].force_n - hist["f64"].force_n).max() / np.abs(hist["f64"].force_n).max()
        ),
    )
    print(
        f"f32 h {h}: K u(static) err {out['ku_static_field_rel_err']:.2e} (residual vs load "
        f"{out['ku_static_field_rel_err_free']:.2e}), deck history err {out['deck_history_rel_err']:.2e}, "
        f"K u {t32['wall_ms']:.3f} vs {t64['wall_ms']:.3f} ms",
        flush=True,
    )
    return out


def stepping(r: dict):
    """One step of run r per call, cycling over its first 100 steps."""
    state = {"j": 0}

    def one():
        r["run"].ri[xk.R_J0] = state["j"] % 100
        state["j"] += 1
        r["launch"]()

    return one


def alternate_full_runs(runs: dict, block: int = 500) -> dict:
    """Run every crossing through (as explicit.integrate does), in alternating blocks
    of ``block`` steps, so that the runs share the machine's load; wall time per run
    and the mid-span peak (mm, downward)."""
    for r in runs.values():
        r["run"] = explicit._Run(r["bridge"], r["contact"], r["bridge"].operator())
        r["launch"] = r["run"].launcher(r["bridge"].operator())
        r["j"], r["wall"] = 0, 0.0
    while any(r["j"] < r["contact"].n_steps for r in runs.values()):
        for r in runs.values():
            n = r["contact"].n_steps
            if r["j"] >= n:
                continue
            w = time.perf_counter()
            for j in range(r["j"], min(r["j"] + block, n)):
                r["run"].ri[xk.R_J0] = j
                r["launch"]()
            r["wall"] += time.perf_counter() - w
            r["j"] = min(r["j"] + block, n)
    out = {}
    for name, r in runs.items():
        run = r["run"]
        run.ri[xk.R_J0] = r["contact"].n_steps
        r["launch"]()
        xk.finish(run.ri, run.rf, run.st)
        hist = run.histories()
        out[name] = dict(wall_s=r["wall"], steps=r["contact"].n_steps, peak_mm=-1e3 * float(hist.deck_m[:, 0].min()))
    return out


def mass_scaling_check(h: float = 0.5) -> dict:
    """Selective mass scaling of the webs (beta = 1): step gain, the lowest 20
    frequencies, the cost of a step (interleaved with the lumped step), and the
    default case (presets.case("paper"), 60 km/h, 3D grade A) run through with both."""
    import scipy.sparse.linalg as spla

    case = presets.case("paper", h=h)
    b = bridge_of(case.bridge)
    model, deck = b.model, b.deck
    system = model.system()
    scaling = explicit.MassScaling(beta=1.0, parts=("web",), iterations=6)
    st_l = explicit.stable_step_s(system, 1.0)
    st_s = explicit.stable_step_s(system, 1.0, scaling)
    K = system.stiffness
    inv = spla.LinearOperator(K.shape, matvec=system.factor().solve, dtype=float)
    freqs = {}
    masses = (("lumped", system.mass(lumped=True)), ("scaled", system.reduce(explicit.scaled_mass(system, scaling))))
    for name, m in masses:
        lam = spla.eigsh(K, 20, M=m.tocsc(), sigma=0, which="LM", OPinv=inv, tol=1e-10)[0]
        freqs[name] = np.sort(np.sqrt(np.abs(lam))) / (2 * np.pi)
    dev = np.abs(freqs["scaled"] / freqs["lumped"] - 1)
    # step cost, interleaved rounds
    traffic = traffic_of(case, deck.x_range_m)
    grid = time_grid(case, b, "explicit")  # 0.8 x the lumped stable step
    t_end = float(grid[-1])
    outputs = deck.points(np.array([15.0]), np.array([0.0]))
    runs = {}
    for name, stable, scal in (("lumped", st_l, None), ("scaled", st_s, scaling)):
        dt = 0.8 * stable
        t = dt * np.arange(int(np.ceil(t_end / dt - 1e-9)) + 1)
        contact = contact_history(deck, traffic, _roads(case, traffic), t)
        bridge = explicit.ExplicitBridge(system, outputs, (0.0, 0.0), stable, state_every=0, mass_scaling=scal)
        op = bridge.operator()
        run = explicit._Run(bridge, contact, op)
        runs[name] = dict(run=run, launch=run.launcher(op), contact=contact, bridge=bridge, t=t)
    per = interleaved({name: (stepping(r), 100) for name, r in runs.items()}, rounds=7)
    full = alternate_full_runs(runs)
    out = dict(
        h_m=h,
        beta=1.0,
        parts=["web"],
        iterations=6,
        stable_lumped_s=st_l,
        stable_scaled_s=st_s,
        step_gain=st_s / st_l,
        freq_lumped_hz=freqs["lumped"].tolist(),
        freq_max_rel_dev=float(dev.max()),
        step_ms_lumped=per["lumped"]["wall_ms"],
        step_ms_scaled=per["scaled"]["wall_ms"],
        full=full,
        peak_rel_diff=full["scaled"]["peak_mm"] / full["lumped"]["peak_mm"] - 1,
        wall_gain=full["lumped"]["wall_s"] / full["scaled"]["wall_s"],
    )
    print(
        f"SMS h {h}: step x{out['step_gain']:.3f}, 20 freqs within {100 * out['freq_max_rel_dev']:.3f} %, "
        f"step {out['step_ms_scaled']:.3f} vs {out['step_ms_lumped']:.3f} ms, default case peak "
        f"{full['scaled']['peak_mm']:.4f} vs {full['lumped']['peak_mm']:.4f} mm "
        f"({100 * out['peak_rel_diff']:+.3f} %), "
        f"wall {full['scaled']['wall_s']:.1f} vs {full['lumped']['wall_s']:.1f} s",
        flush=True,
    )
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
    out = dict(
        h_m=0.0625,
        n_dof=6 * model.n_nodes,
        build_s=build_s,
        stable_step_s=stable_s,
        stable_dt_s=stable,
        dt_s=float(grid[1] - grid[0]),
        n_steps_full=n_total,
        steps_timed=steps,
        timed_wall_s=wall,
        timed_cpu_s=cpu,
        operator_build_s=op_s,
        contact_s_for_timed=contact_s,
        step_ms=1e3 * per_step,
        extrapolated_integration_s=per_step * n_total,
        extrapolated_total_s=build_s + stable_s + op_s + per_step * n_total,
    )
    print(
        f"dense default case: {out['n_dof']} DOF, {n_total} steps of {out['dt_s']:.3e} s; {steps} steps took "
        f"{wall:.1f} s ({1e3 * per_step:.2f} ms/step) -> full run {out['extrapolated_integration_s'] / 60:.1f} min "
        f"of integration",
        flush=True,
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[0.5, 0.25, 0.125])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--dense-steps", type=int, default=2000)
    parser.add_argument("--no-dense", action="store_true")
    parser.add_argument("--only-dense", action="store_true", help="only the dense default case (merged into the json)")
    parser.add_argument("--report-only", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--only-shuffled", action="store_true", help="only the randomly numbered girder (merged)")
    args = parser.parse_args()
    backend.ensure()
    meta = dict(
        machine=platform.node(),
        processor=platform.processor(),
        cores=os.cpu_count(),
        arch=backend.arch(),
        threads=os.environ.get("TIVBI_THREADS", "all"),
        command="python benchmarks/bench_explicit.py",
        date=time.strftime("%Y-%m-%d %H:%M"),
        load_average_start=os.getloadavg(),
    )
    if args.report_only:  # rewrite explicit.md from explicit.json (after editing the report layout)
        old = json.loads((RESULTS / "explicit.json").read_text())
        (RESULTS / "explicit.md").write_text(
            report(
                old["meta"],
                old["sizes"],
                old["float32"],
                old.get("dense"),
                old.get("mass_scaling"),
                old.get("shuffled"),
            )
        )
        return
    if args.only_shuffled:
        old = json.loads((RESULTS / "explicit.json").read_text())
        old["shuffled"] = shuffled_check(0.125)
        (RESULTS / "explicit.json").write_text(json.dumps(old, indent=2, default=float))
        (RESULTS / "explicit.md").write_text(
            report(
                old["meta"], old["sizes"], old["float32"], old.get("dense"), old.get("mass_scaling"), old["shuffled"]
            )
        )
        return
    if args.only_dense:
        old = json.loads((RESULTS / "explicit.json").read_text()) if (RESULTS / "explicit.json").exists() else {}
        dense = dense_default_case(args.dense_steps)
        old["dense"] = dense
        old.setdefault("meta", meta)["dense_run"] = dict(
            date=time.strftime("%Y-%m-%d %H:%M"), load_average_end=os.getloadavg()
        )
        (RESULTS / "explicit.json").write_text(json.dumps(old, indent=2, default=float))
        (RESULTS / "explicit.md").write_text(
            report(
                old["meta"],
                old.get("sizes", []),
                old.get("float32", []),
                dense,
                old.get("mass_scaling"),
                old.get("shuffled"),
            )
        )
        return
    rows = []
    for h in args.sizes:
        rows.append(size_row(h, args.steps))
        forget_bridges()
        gc.collect()
    f32 = []
    for h, steps in ((0.5, 3000), (0.125, 600)):
        f32.append(float32_check(h, steps))
        forget_bridges()
        gc.collect()
    sms = mass_scaling_check(0.5)
    forget_bridges()
    gc.collect()
    old = json.loads((RESULTS / "explicit.json").read_text()) if (RESULTS / "explicit.json").exists() else {}
    dense = old.get("dense") if args.no_dense else dense_default_case(args.dense_steps)
    meta["load_average_end"] = os.getloadavg()
    RESULTS.mkdir(parents=True, exist_ok=True)
    shuffled = shuffled_check(0.125)
    (RESULTS / "explicit.json").write_text(
        json.dumps(
            dict(meta=meta, sizes=rows, float32=f32, mass_scaling=sms, shuffled=shuffled, dense=dense),
            indent=2,
            default=float,
        )
    )
    (RESULTS / "explicit.md").write_text(report(meta, rows, f32, dense, sms, shuffled))


def report(meta, rows, f32, dense, sms=None, shuffled=None) -> str:
    la0 = ", ".join(f"{x:.1f}" for x in meta["load_average_start"])
    la1 = ", ".join(f"{x:.1f}" for x in meta["load_average_end"])
    lines = [
        "# Explicit integration: K u at the memory-traffic floor, fused steps",
        "",
        f"{meta['date']}, {meta['cores']} cores, Taichi arch {meta['arch']}, threads {meta['threads']}; "
        f"`{meta['command']}`; load average at start {la0}, at end {la1} (a shared machine: "
        "wall times are the best of 9 interleaved rounds, CPU = process time, both threads summed; CPU close "
        "to wall means the two threads together got about one core).",
        "",
        "K u of the paper girder (chunked, RCM-renumbered, one pass over the element data) against the "
        "floor, a NumPy read (`a.sum()`) of the bytes one product must move (element coefficients, "
        "connectivity and slot maps, u read, y written); `old`: the previous two-kernel ElementOperator; "
        "`public`: `apply()` with the permutations to and from the user numbering; `user order`: the same "
        "chunked kernel without renumbering. Times in ms, wall (CPU).",
        "",
        "Bandwidth: largest node-number difference inside an element, user order / RCM / the chunked "
        "internal order (sorted by chunk, so its bandwidth is larger: what counts there is that a chunk's "
        "nodes are contiguous).",
        "",
        "| h (m) | DOF | chunks | boundary nodes | bandwidth | floor | K u | K u / floor | "
        "K u user order | public | old | explicit step | step / K u |",
        "|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:

        def f(k):
            return f"{r[k]['wall_ms']:.3f} ({r[k]['cpu_ms']:.3f})"

        lines.append(
            f"| {r['h_m']} | {r['n_dof']} | {r['chunks']} | {100 * r['boundary_node_fraction']:.0f} % | "
            f"{r['bandwidth_user']} / {r['bandwidth_rcm']} / {r.get('bandwidth_chunked', '-')} | {f('floor')} | "
            f"{f('ku')} | "
            f"{r['ku_over_floor_wall']:.2f} ({r['ku_over_floor_cpu']:.2f}) | {f('ku_user_order')} | {f('ku_public')} | "
            f"{f('ku_old')} | {f('step')} | {r['step_over_ku_wall']:.3f} ({r['step_over_ku_cpu']:.3f}) |"
        )
    big = [r for r in rows if r["n_dof"] >= 350_000]
    mid = [r for r in rows if r["n_dof"] >= 88_000]
    small = [r for r in rows if r["n_dof"] < 88_000]
    lines += [
        "",
        "Against the targets (this run): girder K u <= 1.5 x floor at >= 355 k DOF: "
        + ", ".join(f"{r['ku_over_floor_wall']:.2f}" for r in big)
        + "; step <= 1.05 x K u at >= 88 k DOF: "
        + ", ".join(f"{r['step_over_ku_wall']:.3f}" for r in mid)
        + "; step <= 1.15 x K u at 23 k DOF: "
        + ", ".join(f"{r['step_over_ku_wall']:.3f}" for r in small)
        + (
            f"; dense default case <= 40 min: {dense['extrapolated_total_s'] / 60:.0f} min (extrapolated)"
            if dense
            else ""
        )
        + ".",
    ]
    if shuffled:
        sh = shuffled
        lines += [
            "",
            f"The same girder (h = {sh['h_m']} m, {sh['n_dof']} DOF) with its nodes numbered at random "
            f"(bandwidth {sh['bandwidth_user']}; RCM {sh['bandwidth_rcm']}): K u "
            f"{sh['ku_renumbered']['wall_ms']:.2f} ms renumbered, {sh['ku_user_order']['wall_ms']:.2f} ms in "
            f"the random order (chunk-boundary nodes {100 * sh['boundary_user']:.0f} % instead of "
            f"{100 * sh['boundary_renumbered']:.0f} %), {sh['ku_old']['wall_ms']:.2f} ms with the old "
            "operator (CPU times: "
            f"{sh['ku_renumbered']['cpu_ms']:.2f} / {sh['ku_user_order']['cpu_ms']:.2f} / "
            f"{sh['ku_old']['cpu_ms']:.2f} ms).",
        ]
    lines += [
        "",
        "Float32 element coefficients (accumulation in f64):",
        "",
        "| h (m) | K u f64 (ms) | K u f32 (ms) | K u error on a static deflection field | "
        "coupled deck history error (steps) |",
        "|---:|---:|---:|---:|---:|",
    ]
    for r in f32:
        lines.append(
            f"| {r['h_m']} | {r['ku_f64']['wall_ms']:.3f} | {r['ku_f32']['wall_ms']:.3f} | "
            f"{r['ku_static_field_rel_err']:.2e} | {r['deck_history_rel_err']:.2e} ({r['steps']}) |"
        )
    if sms:
        fl, fs = sms["full"]["lumped"], sms["full"]["scaled"]
        lines += [
            "",
            f"Selective mass scaling of the webs (beta = {sms['beta']}, {sms['iterations']} Chebyshev "
            f"iterations per step), h = {sms['h_m']} m:",
            "",
            f"- stable step {sms['stable_lumped_s']:.4e} -> {sms['stable_scaled_s']:.4e} s "
            f"(x{sms['step_gain']:.3f}); lowest 20 frequencies within {100 * sms['freq_max_rel_dev']:.3f} %",
            f"- one step {sms['step_ms_lumped']:.3f} -> {sms['step_ms_scaled']:.3f} ms (interleaved best of 7)",
            f"- default case (60 km/h, 3D grade A), whole crossing: {fl['steps']} -> {fs['steps']} steps, "
            f"wall {fl['wall_s']:.1f} -> {fs['wall_s']:.1f} s (x{sms['wall_gain']:.2f}); mid-span peak "
            f"{fl['peak_mm']:.4f} -> {fs['peak_mm']:.4f} mm ({100 * sms['peak_rel_diff']:+.3f} %)",
        ]
    for r in rows:
        if "stable_report" in r:
            lines += [
                "",
                f"Stable step per part, h = {r['h_m']} m (element-by-element bound, `explicit.stable_step_report`):",
                "",
                r["stable_report"],
            ]
    if dense:
        lines += [
            "",
            'Default case (`presets.case("paper")`, 60 km/h, 3D grade A) on h = 0.0625 m, explicit:',
            "",
            f"- {dense['n_dof']} DOF, {dense['n_steps_full']} steps of {dense['dt_s']:.3e} s "
            f"(0.8 x the stable step {dense['stable_dt_s']:.3e} s)",
            f"- model build {dense['build_s']:.1f} s, stable step (power iteration) "
            f"{dense['stable_step_s']:.1f} s, "
            f"chunked operator {dense['operator_build_s']:.1f} s",
            f"- {dense['steps_timed']} steps of the run's grid timed: {dense['timed_wall_s']:.1f} s wall "
            f"({dense['timed_cpu_s']:.1f} s CPU), {dense['step_ms']:.2f} ms per step",
            f"- extrapolated to the full run: integration {dense['extrapolated_integration_s'] / 60:.1f} min, "
            f"with build and set-up {dense['extrapolated_total_s'] / 60:.1f} min (not run in full; the "
            "static influence-surface reference of `simulate` is not included)",
        ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
