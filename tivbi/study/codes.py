"""The design-code impact factors of a study's own bridges and vehicles (paper Fig. 17).

Each code formula takes the span, the first vertical bending frequency or the
number of axles (:mod:`tivbi.response.codes`). A study takes them from its runs:

* span: the longest span between support lines, m (the governing span of the
  span-based codes; a simply supported bridge's span);
* frequency: the lowest mode classed ``vertical bending`` (:class:`tivbi.modal.SectionFit`)
  among the lowest :data:`MODES_SEARCHED`; where none is, the fundamental mode
  (JTG D60's "fundamental frequency of the structure"), said in the basis;
* axles: those of the heaviest vehicle of the case (the design truck that
  produces the load effect, OHBDC).

A study whose conditions run on several bridges or vehicles has one basis per
distinct (span, frequency, axles); :func:`code_rows` gives a code one row per
basis where their values differ, labelled with the basis. The bases are kept in
``OUT/code_basis.json`` (:data:`BASIS_FILE`), so ``tivbi plot`` redraws with them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from tivbi.errors import InputError
from tivbi.io.results import write_json
from tivbi.modal import SectionFit
from tivbi.pipeline import bridge_of, bridge_store_key, forget_bridges
from tivbi.response import design_code_table
from tivbi.vehicles import load_spec, load_vehicle

#: file of a study folder with the code bases of its conditions
BASIS_FILE = "code_basis.json"
#: modes searched for the first vertical bending mode
MODES_SEARCHED = 20


def bridge_basis(case, store=None) -> dict:
    """span_m (longest span), frequency_hz and mode (first vertical bending mode, or the
    fundamental one), axles (heaviest vehicle) of ``case``; ``store``: a study's bridge
    store folder, where the modes are read or kept."""
    bridge = bridge_of(case.bridge)
    if store is not None:
        bridge.model.system().attach_store(Path(store) / bridge_store_key(case.bridge))
    span = float(np.max(np.diff(bridge.support_x_m)))
    model = bridge.model
    freqs, shapes = model.modes(min(MODES_SEARCHED, len(model.free_dofs()) - 1))
    fit = SectionFit(model)
    mode = None
    for i, shape in enumerate(shapes):
        try:
            kind = fit.classify(shape)
        except InputError:  # no translation (a beam line's twist): not a bending mode
            continue
        if kind.kind == "vertical bending":
            mode = (i, kind.label)
            break
    if mode is None:
        mode = (0, f"fundamental mode: no vertical bending among the lowest {len(freqs)}")
    heaviest = max(case.vehicles, key=lambda v: load_vehicle(v.vehicle).total_mass_kg)
    return {
        "span_m": span,
        "frequency_hz": float(freqs[mode[0]]),
        "mode": f"mode {mode[0] + 1}, {mode[1]}",
        "axles": len(load_spec(heaviest.vehicle).axles),
    }


def study_bases(study, store=None) -> list[dict]:
    """The distinct code bases of ``study`` (:func:`bridge_basis`), each with the
    ``conditions`` (indices) it applies to, in the order of their first condition."""
    bases, seen = [], {}
    first_sample = [t for t in study.tasks() if t.sample == 0]
    for task in first_sample:
        key = json.dumps([task.case.to_dict()["bridge"], [v.vehicle for v in task.case.vehicles]], sort_keys=True)
        if key not in seen:
            seen[key] = bridge_basis(task.case, store)
        basis = seen[key]
        same = next((b for b in bases if all(b[k] == basis[k] for k in basis)), None)
        if same is None:
            bases.append({**basis, "conditions": [task.condition]})
        else:
            same["conditions"].append(task.condition)
    forget_bridges()
    return bases


def write_bases(bases: list[dict], out) -> Path:
    """``OUT/code_basis.json`` (atomic)."""
    return write_json(Path(out) / BASIS_FILE, {"bases": bases})


def read_bases(out) -> list[dict] | None:
    """The code bases kept in study folder ``out``; None for a folder without them
    (a study of an older tivbi)."""
    path = Path(out) / BASIS_FILE
    if not path.is_file():
        return None
    try:
        bases = json.loads(path.read_text())["bases"]
        for b in bases:
            b["span_m"], b["frequency_hz"], b["axles"] = float(b["span_m"]), float(b["frequency_hz"]), int(b["axles"])
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{str(path)!r} is not a tivbi code basis file ({type(exc).__name__}: {exc})") from None
    return bases


def basis_text(basis: dict) -> str:
    """E.g. ``L = 32 m, f1 = 3.9 Hz (mode 1, 1st symmetric vertical bending), 2 axles``."""
    return (
        f"L = {basis['span_m']:g} m, f1 = {basis['frequency_hz']:.3g} Hz ({basis['mode']}), "
        f"{basis['axles']} axle{'s' if basis['axles'] != 1 else ''}"
    )


def code_rows(bases: list[dict]):
    """(rows, note): the design-code rows for ``bases`` (``.code``, ``.clause``, ``.value``)
    and a line saying what they were computed from. With several bases, a code whose
    value differs between them has one row per basis, its label naming the basis."""
    tables = [design_code_table(b["span_m"], b["frequency_hz"], b["axles"]) for b in bases]
    if len(bases) == 1:
        return tables[0], f"codes for this study's bridge: {basis_text(bases[0])}"
    rows, order = [], list(dict.fromkeys(r.code for t in tables for r in t))
    for code in order:
        found = [(b, r) for b, t in zip(bases, tables) for r in t if r.code == code]
        if len(found) == len(bases) and all(math.isclose(r.value, found[0][1].value) for _, r in found):
            rows.append(found[0][1])
        else:
            rows += [r._replace(code=f"{r.code} ({_short(b)})") for b, r in found]
    note = f"codes per bridge and vehicle of this study ({len(bases)} kinds), from the longest span, the first "
    return rows, note + "vertical bending frequency and the heaviest vehicle's axles"


def _short(basis: dict) -> str:
    return f"L {basis['span_m']:g} m, f1 {basis['frequency_hz']:.3g} Hz, {basis['axles']} axles"
