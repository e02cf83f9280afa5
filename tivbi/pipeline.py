"""One case end to end: simulate, impact factors, and the run folder.

summary = run_case(case)                 # numbers only (what studies store)
write_run_folder(result, summary, out)   # summary.json, results.h5, PNGs, .pvd
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from dataclasses import asdict
from pathlib import Path

import numpy as np

from tivbi import __version__
from tivbi.case import BridgeCase, Case
from tivbi.fem import solvers
from tivbi.presets import case_bridge
from tivbi.response import comfort_report, fatigue_report, impact_factor_from_signals
from tivbi.vbi import DeckBridge, simulate

#: impact-factor evaluations every run reports; the first is "the" impact factor
IMPACT_METHODS = (("highpass", 2.0), ("definition", None), ("jtg-j21", None))


def impact_factors(t_s, dynamic, static, cutoff_hz=2.0) -> dict:
    """Impact factors of a response history by the paper's three methods (Eqs. 10,
    8, 9); a response whose static extreme is negative (compression, a shear of
    either sign) is taken with that sign turned positive."""
    sign = 1.0 if static.max() >= -static.min() else -1.0
    out = {}
    for method, default_cutoff in IMPACT_METHODS:
        cutoff = cutoff_hz if method == "highpass" else default_cutoff
        kwargs = {"cutoff_hz": cutoff} if cutoff is not None else {}
        out[method] = float(
            impact_factor_from_signals(t_s, sign * dynamic, sign * static, method=method, **kwargs).value
        )
    return out


def stress_summary(result, cutoff_hz=2.0) -> dict:
    """Per monitoring point: where it is, its extremes dynamic and static, its impact
    factors (Eqs. 8-10 on the stress history) and, with a detail category, the
    EN 1993-1-9 fatigue damage of the crossing (rainflow, Miner)."""
    out = {}
    for j, mon in enumerate(result.monitors):
        spec, s, st = mon.case, result.stresses[:, j], result.static_stresses[:, j]
        unit = "n" if spec.component == "N" else "pa"
        entry = {
            "component": spec.component,
            "surface": spec.surface,
            "part": spec.part,
            "element_kind": mon.kind,
            "element": mon.element,
            "centre_m": list(mon.centre_m),
            f"max_{unit}": float(s.max()),
            f"min_{unit}": float(s.min()),
            f"static_max_{unit}": float(st.max()),
            f"static_min_{unit}": float(st.min()),
        }
        if np.abs(st).max() > 0.0:
            factors = impact_factors(result.t_s, s, st, cutoff_hz)
            entry.update(impact_factor=factors["highpass"], impact_factors=factors)
        if spec.detail_category is not None:
            report = fatigue_report(s, spec.detail_category)
            entry["fatigue"] = {
                "detail_category_mpa": spec.detail_category,
                "damage_per_crossing": report.damage_per_crossing,
                "crossings_to_failure": report.crossings_to_failure,
                "max_range_pa": report.max_range_pa,
                "cycles": float(report.cycles.total),
            }
        out[spec.name] = entry
    return out


def comfort_summary(result) -> list[dict]:
    """ISO 2631-1 Wk-weighted RMS and VDV of each vehicle's body heave acceleration."""
    out, start = [], 0
    for i, vc in enumerate(result.case.vehicles):
        heave = result.vehicle_accelerations[:, start]
        report = comfort_report(heave, result.dt_s, "Wk")
        out.append(
            {
                "vehicle": i,
                "name": vc.vehicle,
                "heave_peak_m_s2": float(np.abs(heave).max()),
                "heave_wk_rms_m_s2": report.rms_m_s2,
                "heave_wk_vdv_m_s1_75": report.vdv_m_s1_75,
            }
        )
        start += result.info["vehicle_dofs"][i]
    return out


def summarise(result, cutoff_hz=2.0) -> dict:
    """The key numbers of a run (SI units)."""
    factors = impact_factors(result.t_s, result.midspan_deflection_m, result.static_midspan_deflection_m, cutoff_hz)
    return {
        "impact_factor": factors["highpass"],
        "impact_factor_method": f"highpass {cutoff_hz:g} Hz (paper Eq. 10)",
        "impact_factors": factors,
        "max_dynamic_deflection_m": float(result.midspan_deflection_m.max()),
        "max_static_deflection_m": float(result.static_midspan_deflection_m.max()),
        "max_deck_acceleration_m_s2": float(np.abs(result.deck_acceleration_m_s2[:, 0]).max()),
        "stresses": stress_summary(result, cutoff_hz),
        "comfort": comfort_summary(result),
        "frequencies_hz": [float(f) for f in result.frequencies_hz[:10]],
        "method": result.method,
        "lift_offs": len(result.lift_offs),
        **{k: result.info[k] for k in ("dt_s", "n_steps", "n_modes", "cutoff_hz", "n_dof", "wall_s", "solver")},
    }


def tabulated(summary: dict) -> dict[str, float]:
    """The numbers of a run summary a study tabulates (mean, max, min, std over
    seeds): the impact factor and deflection, the deck acceleration, and per
    stress point its peak, impact factor and fatigue damage."""
    out = {
        "impact_factor": summary["impact_factor"],
        "max_dynamic_deflection_m": summary["max_dynamic_deflection_m"],
        "max_deck_acceleration_m_s2": summary["max_deck_acceleration_m_s2"],
    }
    for name, s in summary.get("stresses", {}).items():
        unit = "n" if s["component"] == "N" else "pa"
        out[f"{name}_max_abs_{unit}"] = max(s[f"max_{unit}"], -s[f"min_{unit}"])
        if "impact_factor" in s:
            out[f"{name}_impact_factor"] = s["impact_factor"]
        if "fatigue" in s:
            out[f"{name}_damage_per_crossing"] = s["fatigue"]["damage_per_crossing"]
    return out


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


def bridge_store_key(spec: BridgeCase) -> str:
    """Folder name for the stored modes and flexibilities of a bridge: its inputs, the
    code version, the solver backend and the Taichi arch."""
    text = json.dumps(
        {
            "bridge": asdict(spec),
            "version": __version__,
            "solver": solvers.default_backend(),
            "arch": os.environ.get("TIVBI_ARCH", "cpu"),
        },
        sort_keys=True,
    )
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def run_case(case: Case, method: str | None = None, cutoff_hz=2.0, store=None):
    """Simulate ``case`` and summarise it: (result, summary). ``store``: a folder
    whose subfolder per bridge keeps its modes, flexibilities and influence
    surfaces for other runs and processes (studies)."""
    if store is not None:
        bridge_of(case.bridge).model.system().attach_store(Path(store) / bridge_store_key(case.bridge))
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
