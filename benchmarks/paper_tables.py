"""Reproduce the paper's Tables 6 and 7 with the built-in studies and compare.

Run:  python benchmarks/paper_tables.py [--workers 2] [--samples 10] [--no-serial]
Runs paper-table6 with local processes and (unless --no-serial) again serially to
time both and check they agree bit for bit, then paper-table7; writes
benchmarks/paper_tables.md and benchmarks/results/paper_tables.json. Study
folders go to benchmarks/results/studies/ (run files are not committed).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import shutil
import time
from pathlib import Path

import numpy as np

from tivbi.io.plots import plot_paper_figures
from tivbi.presets import case
from tivbi.study import load_study, run_study
from tivbi.study.codes import code_rows, read_bases

HERE = Path(__file__).parent
RESULTS = HERE / "results"
SPEEDS = (20.0, 40.0, 60.0, 80.0, 100.0, 120.0)
GRADES = ("A", "B", "C")
# Chen et al. (2025) Table 6: impact factor by speed for 2D ("No") and 3D ("Yes") roughness
PAPER_TABLE6 = {
    "2d": {
        "A": (0.066, 0.094, 0.154, 0.216, 0.299, 0.310),
        "B": (0.089, 0.104, 0.176, 0.246, 0.327, 0.313),
        "C": (0.141, 0.125, 0.210, 0.296, 0.385, 0.348),
    },
    "3d": {
        "A": (0.059, 0.093, 0.152, 0.212, 0.296, 0.318),
        "B": (0.068, 0.098, 0.168, 0.235, 0.304, 0.320),
        "C": (0.085, 0.125, 0.196, 0.269, 0.342, 0.326),
    },
}
# Table 7: girder types at 20, 60, 120 km/h, grade A
PAPER_TABLE7 = {
    "corrugated": (0.066, 0.154, 0.310),
    "flat-web": (0.061, 0.158, 0.311),
    "steel-bottom": (0.247, 0.457, 0.672),
}


NOTES = """## Where we differ from the paper, and why

- **Grade A, 2D (the paper's Table 7 baseline)** is close: the same rise with speed
  up to 100 km/h, values 0.67-0.96 of the paper's. Both use Eq. 10 at 2 Hz on the
  deck centre-line mid-span; the paper's section (its Figure 8) is not given, ours
  is calibrated to its Table 3 frequencies (docs/box_girder.md).
- **Growth with grade.** Ours grows ~+40-60 % a grade, the paper's +19 %. For a
  linear bridge-vehicle system the roughness-driven part of the response scales
  with the roughness amplitude, which doubles from one ISO 8608 grade to the next
  (Gd(n0) x 4), while the smooth-road part (the vehicle entering the bridge) stays;
  a ratio between +19 % and +100 % a grade is expected, and ours is where the
  roughness part dominates. The paper's smaller growth suggests a different PSD
  scaling or band in its samples; its text does not give N, the band or the
  sampling of its profiles.
- **3D below 2D.** Same sign, stronger: -14 / -23 / -30 % (A / B / C) against the
  paper's -1 / -5 / -11 %. With independent tracks (our reading of the paper's
  Eq. 5, docs/roughness_vehicles.md) the truck's heave sees the mean of two
  uncorrelated profiles, whose variance is half the 2D one: the roughness part of
  the impact drops by up to about 1 - 1/sqrt(2) = 29 %, which grade C reaches, where
  it dominates. The paper's smaller differences suggest partly correlated tracks in
  its samples; the `coherent` track model covers that case.
- **Flat web vs corrugated.** Differences 0.003-0.018 against the paper's < 0.005:
  our flat-web girder carries vertical web stiffeners (needed: unstiffened flat webs
  have local panel modes from 12.4 Hz) and is 5 % stiffer; the samples are paired
  (same seeds), so the difference is systematic, not scatter.
- **Steel bottom plate.** Not reproduced: ours changes the impact factor by
  +5 to +10 %, the paper's rises 2-3.7x (and its dynamic deflection by 22-33 %).
  Our steel-bottom girder meets the paper's criterion (equal mid-span static
  deflection, within 0.1 %) with longitudinal ribs and cross beams on the 20 mm
  plate; it is lighter, f1 = 5.32 Hz against 4.85 Hz, and its dynamic deflection
  rises 4-7 % (these at h = 0.5 m, before the tendons). Without the ribs (f1 3.6 Hz:
  local bottom-plate modes) the impact factor is still 0.115-0.128 at 60 km/h, grade
  A, 2D, three seeds (corrugated 0.093-0.151): local plate modes hardly move the
  deck centre line. The paper's
  variant must differ in ways its text does not give (plate stiffening,
  connection, mass); we report our numbers as they are.
"""


def run(name, out, executor, workers, samples):
    t = time.perf_counter()
    path = run_study(load_study(name, samples=samples), out, executor=executor, workers=workers)
    wall = time.perf_counter() - t
    with open(path) as f:
        rows = list(csv.DictReader(f))
    codes, basis = code_rows(read_bases(out))  # the study's own bridges, as `tivbi study` does
    plot_paper_figures(rows, Path(out) / "figures", code_rows=codes, code_basis=basis)
    return rows, wall, path.read_bytes()


def fresh(folder: Path) -> Path:
    if folder.exists():
        shutil.rmtree(folder)
    return folder


def table6_lines(rows):
    get = {(float(r["vehicles.speed_kmh"]), r["roughness.grade"], r["roughness.tracks"]): r for r in rows}
    lines = [
        "| speed (km/h) | roughness | " + " | ".join(f"{g}: tivbi mean / max / paper" for g in GRADES) + " |",
        "|---:|---|" + "---|" * len(GRADES),
    ]
    for i, v in enumerate(SPEEDS):
        for tracks in ("2d", "3d"):
            cells = []
            for g in GRADES:
                r = get[(v, g, tracks)]
                cells.append(
                    f"{float(r['impact_factor_mean']):.3f} / {float(r['impact_factor_max']):.3f} / "
                    f"{PAPER_TABLE6[tracks][g][i]:.3f}"
                )
            lines.append(f"| {v:.0f} | {tracks.upper()} | " + " | ".join(cells) + " |")
    return lines, get


def trend_checks(get, rows7):
    checks = []
    mean = {
        (g, tr): np.mean([float(get[(v, g, tr)]["impact_factor_mean"]) for v in SPEEDS])
        for g in GRADES
        for tr in ("2d", "3d")
    }
    paper = {(g, tr): np.mean(PAPER_TABLE6[tr][g]) for g in GRADES for tr in ("2d", "3d")}
    for tr in ("2d", "3d"):
        ours = [mean[(g, tr)] for g in GRADES]
        theirs = [paper[(g, tr)] for g in GRADES]
        growth = np.mean([ours[i + 1] / ours[i] - 1 for i in range(2)])
        checks.append(
            (
                f"impact factor rises with grade ({tr.upper()}): A < B < C",
                ours[0] < ours[1] < ours[2],
                f"tivbi {' < '.join(f'{x:.3f}' for x in ours)} (+{100 * growth:.1f} % a grade); "
                f"paper {' / '.join(f'{x:.3f}' for x in theirs)}",
            )
        )
    for g in GRADES:
        d = mean[(g, "3d")] / mean[(g, "2d")] - 1
        dp = paper[(g, "3d")] / paper[(g, "2d")] - 1
        checks.append((f"3D below 2D on average, grade {g}", d < 0, f"tivbi {100 * d:+.1f} %, paper {100 * dp:+.1f} %"))
    if rows7:
        by = {(r["bridge.variant"], float(r["vehicles.speed_kmh"])): float(r["impact_factor_mean"]) for r in rows7}
        diffs = [abs(by[("flat-web", v)] - by[("corrugated", v)]) for v in (20.0, 60.0, 120.0)]
        checks.append(
            (
                "flat web ~ corrugated (|difference| < 0.005, paper's statement)",
                max(diffs) < 0.005,
                "differences " + ", ".join(f"{d:.4f}" for d in diffs),
            )
        )
        ratio = [by[("steel-bottom", v)] / by[("corrugated", v)] for v in (20.0, 60.0, 120.0)]
        checks.append(
            (
                "steel bottom plate much higher (ratio > 1.5)",
                min(ratio) > 1.5,
                "ratios " + ", ".join(f"{x:.2f}" for x in ratio) + " (paper 3.74, 2.97, 2.17)",
            )
        )
    return checks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--samples", type=int, default=10)
    parser.add_argument("--no-serial", action="store_true", help="skip the serial timing run of Table 6")
    args = parser.parse_args()
    studies = RESULTS / "studies"
    rows6, wall_proc, text_proc = run(
        "paper-table6", fresh(studies / "paper-table6"), "processes", args.workers, args.samples
    )
    timing = {"processes_s": wall_proc, "workers": args.workers}
    if not args.no_serial:
        _, wall_serial, text_serial = run(
            "paper-table6", fresh(studies / "paper-table6-serial"), "serial", 1, args.samples
        )
        timing.update(serial_s=wall_serial, speedup=wall_serial / wall_proc, identical=text_serial == text_proc)
    rows7, wall7, _ = run("paper-table7", fresh(studies / "paper-table7"), "processes", args.workers, args.samples)
    timing["table7_processes_s"] = wall7
    lines6, get = table6_lines(rows6)
    checks = trend_checks(get, rows7)
    lines = [
        "# The paper's Tables 6 and 7 reproduced",
        "",
        f"{time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores ({platform.node()}); "
        f"`python benchmarks/paper_tables.py --workers {args.workers} --samples {args.samples}`. "
        "Built-in studies `paper-table6` and `paper-table7` (`tivbi study NAME`): default mesh "
        f"(h = {case('paper').bridge.h_m:g} m, the 0.2 m tyre contact length, two draped tendons), "
        "modal method with static correction, no bridge damping, the Table 4 truck on the deck centre line, "
        f"{args.samples} roughness samples (seeds) per condition; impact factor by the paper's Eq. 10 "
        "(zero-phase 4th-order Butterworth high-pass at 2 Hz).",
        "",
        f"Wall time of paper-table6 ({len(rows6)} conditions x {args.samples} samples): "
        f"{timing['processes_s']:.0f} s with {args.workers} processes"
        + (
            f", {timing['serial_s']:.0f} s serial (ratio {timing['speedup']:.2f}); summaries bit-identical: "
            f"{timing['identical']}"
            if "serial_s" in timing
            else ""
        )
        + ".",
        "",
        "## Table 6: impact factor by speed, grade and roughness dimension",
        "",
        *lines6,
        "",
        "## Table 7: girder types, grade A, 2D roughness",
        "",
        "| girder | " + " | ".join(f"{v:.0f} km/h: tivbi mean / max / paper" for v in (20, 60, 120)) + " |",
        "|---|---|---|---|",
    ]
    by7 = {(r["bridge.variant"], float(r["vehicles.speed_kmh"])): r for r in rows7}
    for variant, paper in PAPER_TABLE7.items():
        cells = [
            f"{float(by7[(variant, v)]['impact_factor_mean']):.3f} / "
            f"{float(by7[(variant, v)]['impact_factor_max']):.3f} / {p:.3f}"
            for v, p in zip((20.0, 60.0, 120.0), paper)
        ]
        lines.append(f"| {variant} | " + " | ".join(cells) + " |")
    lines += ["", "## The paper's trends", "", "| trend | holds | numbers |", "|---|---|---|"]
    lines += [f"| {name} | {'yes' if ok else '**no**'} | {text} |" for name, ok, text in checks]
    lines += ["", NOTES]
    (HERE / "paper_tables.md").write_text("\n".join(lines) + "\n")
    (RESULTS / "paper_tables.json").write_text(
        json.dumps(
            dict(
                timing=timing,
                table6=rows6,
                table7=rows7,
                checks=[dict(trend=n, holds=bool(o), numbers=t) for n, o, t in checks],
            ),
            indent=2,
        )
    )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
