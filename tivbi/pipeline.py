"""One case end to end: simulate, impact factors, and the run folder.

    summary = run_case(case)                 # numbers only (what studies store)
    write_run_folder(result, summary, out)   # summary.json, results.h5, PNGs, .pvd
"""
from __future__ import annotations

import functools
import json
from dataclasses import asdict
from pathlib import Path

from tivbi.case import BridgeCase, Case
from tivbi.presets import case_bridge
from tivbi.vbi import DeckBridge, simulate

#: impact-factor evaluations every run reports; the first is "the" impact factor
IMPACT_METHODS = (("highpass", 2.0), ("definition", None), ("jtg-j21", None))


def impact_factors(result, cutoff_hz=2.0) -> dict:
    """Impact factors of a result by the paper's three methods (Eqs. 10, 8, 9)."""
    from tivbi.response import impact_factor

    out = {}
    for method, default_cutoff in IMPACT_METHODS:
        cutoff = cutoff_hz if method == "highpass" else default_cutoff
        kwargs = {"cutoff_hz": cutoff} if cutoff is not None else {}
        out[method] = float(impact_factor(result, method=method, **kwargs).value)
    return out


def summarise(result, cutoff_hz=2.0) -> dict:
    """The key numbers of a run (SI units)."""
    factors = impact_factors(result, cutoff_hz)
    return {
        "impact_factor": factors["highpass"],
        "impact_factor_method": f"highpass {cutoff_hz:g} Hz (paper Eq. 10)",
        "impact_factors": factors,
        "max_dynamic_deflection_m": float(result.midspan_deflection_m.max()),
        "max_static_deflection_m": float(result.static_midspan_deflection_m.max()),
        "frequencies_hz": [float(f) for f in result.frequencies_hz[:10]],
        "method": result.method,
        "lift_offs": len(result.lift_offs),
        **{k: result.info[k] for k in ("dt_s", "n_steps", "n_modes", "cutoff_hz", "n_dof", "wall_s")},
    }


@functools.lru_cache(maxsize=2)
def _bridge(key: str) -> DeckBridge:
    built = case_bridge(BridgeCase(**json.loads(key)))
    return DeckBridge(built.model, built.support_x_m)


def bridge_of(spec: BridgeCase) -> DeckBridge:
    """The built bridge of a case's ``[bridge]`` table; the last two are kept per
    process, so the runs of a study on one bridge share its model, modes and
    factorisations."""
    return _bridge(json.dumps(asdict(spec), sort_keys=True))


def forget_bridges() -> None:
    """Drop the bridges kept by :func:`bridge_of` (frees their memory)."""
    _bridge.cache_clear()


def simulate_case(case: Case, method: str | None = None):
    """:func:`tivbi.vbi.simulate` on the case's own bridge (built or reused)."""
    return simulate(case, bridge_of(case.bridge), method)


def run_case(case: Case, method: str | None = None, cutoff_hz=2.0):
    """Simulate ``case`` and summarise it: (result, summary)."""
    result = simulate_case(case, method)
    return result, summarise(result, cutoff_hz)


def write_run_folder(result, summary: dict, out, pvd: bool = True) -> list[Path]:
    """summary.json (with the inputs and versions), results.h5, PNG plots (paper
    Figs. 10 and 11 style, contact forces) and, with snapshots, a ParaView series.

    The folder is replaced as a whole (:func:`tivbi.io.run_folder.staged_folder`):
    written into a temporary sibling and moved into place at the end, so nothing of
    an earlier run stays and a kill leaves the old folder or the new one. ``out``
    must be new, empty or an earlier run folder (InputError otherwise)."""
    from tivbi.io import plots
    from tivbi.io.results import versions, write_json, write_result
    from tivbi.io.run_folder import staged_folder
    from tivbi.response import impact_factor

    out = Path(out)
    with staged_folder(out) as stage:
        full = {**summary, "inputs": result.case.to_dict(), "versions": versions()}
        files = [write_json(stage / "summary.json", full), write_result(stage / "results.h5", result, summary)]
        impact = impact_factor(result, method="highpass", cutoff_hz=2.0)
        files.append(plots.plot_history(result, stage / "midspan_deflection.png", impact=impact))
        files.append(plots.plot_filter(impact, stage / "highpass_filter.png"))
        files.append(plots.plot_contact_forces(result, stage / "contact_forces.png"))
        if pvd and result.snapshots:
            from tivbi.io.vtk import write_series

            files.append(write_series(result, bridge_of(result.case.bridge).model, stage / "vtk"))
        files = [out / Path(f).relative_to(stage) for f in files]
    return files


def snapshot_every(case: Case, frames: int = 60) -> Case:
    """The case with about ``frames`` full-field snapshots over the run."""
    from tivbi.vbi.simulate import time_grid

    steps = len(time_grid(case, bridge_of(case.bridge))) - 1
    return case.replace({"output.snapshot_every": max(steps // frames, 1)})
