"""Stress peaks of the default paper case (undamped, grade A, 60 km/h, 3 m approach)
with point tyre contacts and with the 0.2 m contact length: modal vs implicit on
h = 0.5 and 0.25 m, explicit vs implicit (lumped mass) on h = 0.5 m.

Run:  python benchmarks/bench_contact_length.py [--sizes 0.5 0.25] [--skip-explicit]
Writes benchmarks/results/contact_length.json and contact_length.md.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from tivbi import presets
from tivbi.pipeline import forget_bridges, simulate_case

RESULTS = Path(__file__).parent / "results"
LENGTHS_M = (0.0, 0.2)


def peaks(result) -> dict:
    return {m.case.name: float(np.abs(result.stresses[:, j]).max()) for j, m in enumerate(result.monitors)}


def compare(h: float, length: float, methods: tuple[str, str], mass: str) -> dict:
    case = presets.case(
        "paper", h=h, contact_length_m=length, fields={"analysis.approach_m": 3.0, "analysis.mass": mass}
    )
    row = dict(h_m=h, contact_length_m=length, mass=mass, methods=list(methods), wall_s={})
    got = {}
    for m in methods:
        t = time.perf_counter()
        got[m] = peaks(simulate_case(case, m))
        row["wall_s"][m] = time.perf_counter() - t
    a, b = got[methods[0]], got[methods[1]]
    row["peaks"] = got
    row["relative_difference"] = {k: a[k] / b[k] - 1.0 for k in a}
    print(h, length, methods, {k: f"{v:+.4f}" for k, v in row["relative_difference"].items()}, flush=True)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.5, 0.25])
    ap.add_argument("--skip-explicit", action="store_true")
    args = ap.parse_args()
    rows = []
    for h in args.sizes:
        for b in LENGTHS_M:
            rows.append(compare(h, b, ("modal", "implicit"), "consistent"))
        if h == max(args.sizes) and not args.skip_explicit:
            for b in LENGTHS_M:
                rows.append(compare(h, b, ("explicit", "implicit"), "lumped"))
        forget_bridges()
    RESULTS.mkdir(exist_ok=True)
    meta = dict(machine=platform.node(), processor=platform.processor(), date=time.strftime("%Y-%m-%d %H:%M"))
    (RESULTS / "contact_length.json").write_text(json.dumps(dict(meta=meta, rows=rows), indent=1))
    names = list(rows[0]["peaks"][rows[0]["methods"][0]])
    lines = [
        "# Stress peaks: point tyre contacts vs a 0.2 m contact length",
        "",
        f"{meta['date']}, {meta['machine']}: `python benchmarks/bench_contact_length.py`. Default paper case",
        "(undamped, grade A, 60 km/h, 3 m approach); relative difference of each monitoring point's peak |value|.",
        "",
        "| h (m) | contact (m) | mass | compared | " + " | ".join(names) + " | wall (s) |",
        "|---|---|---|---|" + "---|" * len(names) + "---|",
    ]
    for r in rows:
        diffs = " | ".join(f"{100 * r['relative_difference'][k]:+.2f} %" for k in names)
        wall = " / ".join(f"{v:.0f}" for v in r["wall_s"].values())
        pair = " vs ".join(r["methods"])
        lines.append(f"| {r['h_m']:g} | {r['contact_length_m']:g} | {r['mass']} | {pair} | {diffs} | {wall} |")
    (RESULTS / "contact_length.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
