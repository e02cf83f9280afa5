"""The user-facing commands over the pipeline: run, study, plot, presets."""

from __future__ import annotations

from pathlib import Path

from tivbi.errors import InputError

OVERRIDES = (
    ("--speed", "speed_kmh", float, "vehicle speed, km/h (every vehicle)"),
    ("--grade", "grade", str, "roughness grade A-H or none"),
    ("--tracks", "tracks", str, "roughness track model: 2d, 3d, coherent, surface"),
    ("--seed", "seed", int, "roughness seed"),
    ("--method", "method", str, "integrator: modal, implicit, explicit"),
    ("--h", "h_m", float, "box-girder element size, m"),
    ("--variant", "variant", str, "girder variant: corrugated, flat-web, steel-bottom"),
)


def add_run_arguments(p) -> None:
    p.add_argument("case", nargs="?", help="case TOML file (default: the --preset)")
    p.add_argument("--preset", default="paper", help="case preset (see `tivbi presets`); default paper")
    for flag, _, kind, text in OVERRIDES:
        p.add_argument(flag, type=kind, help=text)
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="any case field, e.g. --set analysis.dt_s=0.001 (repeatable; value as TOML)",
    )
    p.add_argument("--out", help="output folder (default runs/CASE-NAME)")
    p.add_argument("--frames", type=int, default=60, help="snapshots for the ParaView series (0: none)")


def _parse_sets(items) -> dict:
    from tivbi.case import tomllib

    out = {}
    for item in items:
        if "=" not in item:
            raise InputError(f"--set {item!r}: use FIELD=VALUE, e.g. analysis.dt_s=0.001")
        key, text = item.split("=", 1)
        try:
            out[key.strip()] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            out[key.strip()] = text
    return out


def build_case(args):
    from tivbi.case import Case
    from tivbi.presets.cases import ALIASES, case

    overrides = {}
    for flag, alias, _, _ in OVERRIDES:
        value = getattr(args, flag[2:].replace("-", "_"))
        if value is not None:
            overrides[ALIASES[alias]] = value
    overrides.update(_parse_sets(args.set))
    base = Case.from_toml(args.case) if args.case else case(args.preset)
    built = base.replace(overrides) if overrides else base
    _check_applies(args, built)
    return built


def _check_applies(args, built) -> None:
    """Flags that would change nothing for this case are refused, not ignored."""
    kind = built.bridge.kind
    for flag, value in (("--h", args.h), ("--variant", args.variant)):
        if value is not None and kind != "box-girder":
            raise InputError(f"{flag} {value}: applies to box-girder bridges; this case's bridge.kind is {kind!r}")
    if args.tracks is not None and (built.roughness.smooth or built.roughness.profile_csv is not None):
        why = (
            "the road is smooth (roughness.grade = none)"
            if built.roughness.smooth
            else "a measured profile (roughness.profile_csv) gives the tracks"
        )
        raise InputError(f"--tracks {args.tracks}: has no effect because {why}")


def run(args) -> int:
    """`tivbi run`: one case end to end; prints the key numbers, writes the run folder."""
    from tivbi import validate
    from tivbi.io.run_folder import check_out_folder
    from tivbi.pipeline import run_case, snapshot_every, write_run_folder

    case = build_case(args)
    if args.frames < 0:
        raise InputError(f"--frames = {args.frames}: must be an integer >= 0 (0: no ParaView series)")
    if args.frames:
        case = snapshot_every(case, args.frames)
    if args.out is None:
        out = Path("runs") / validate.safe_name("case.name (the default --out is runs/CASE-NAME)", case.name)
    else:
        out = Path(args.out)
    check_out_folder(out, "--out")  # before simulating: a bad --out fails in a second, not after the run
    result, summary = run_case(case)
    files = write_run_folder(result, summary, out, pvd=bool(args.frames))
    print(
        f"case {case.name}: {result.method}, {summary['n_steps']} steps of {summary['dt_s']:.2e} s, "
        f"{summary['n_modes']} modes below {summary['cutoff_hz']:.1f} Hz, {summary['n_dof']} DOF"
    )
    print(f"first frequencies (Hz): {', '.join(f'{f:.3f}' for f in summary['frequencies_hz'][:3])}")
    print(f"impact factor (high-pass 2 Hz, paper Eq. 10): {summary['impact_factor']:.4f}")
    print(
        f"  definition (Eq. 8): {summary['impact_factors']['definition']:.4f}   "
        f"JTG/T J21 (Eq. 9): {summary['impact_factors']['jtg-j21']:.4f}"
    )
    print(f"max dynamic mid-span deflection: {1e3 * summary['max_dynamic_deflection_m']:.4f} mm")
    print(f"max static mid-span deflection:  {1e3 * summary['max_static_deflection_m']:.4f} mm")
    print(f"max deck acceleration at mid-span: {summary['max_deck_acceleration_m_s2']:.4f} m/s^2")
    for c in summary["comfort"]:
        print(
            f"vehicle {c['vehicle']} ({c['name']}) body heave: ISO 2631-1 Wk RMS {c['heave_wk_rms_m_s2']:.4f} m/s^2, "
            f"VDV {c['heave_wk_vdv_m_s1_75']:.4f} m/s^1.75"
        )
    if summary["stresses"]:
        print(_stress_table(summary["stresses"]))
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


def _stress_table(stresses: dict) -> str:
    """The stress points of a run summary as aligned text (MPa; kN for forces)."""
    lines = [
        f"{'stress point':28s} {'component':>10s} {'max':>10s} {'min':>10s} {'static':>10s} {'impact':>8s}"
        f" {'damage/crossing':>16s}"
    ]
    for name, s in stresses.items():
        force = s["component"] == "N"
        unit, scale = ("kN", 1e-3) if force else ("MPa", 1e-6)
        key = "n" if force else "pa"
        static = max(s[f"static_max_{key}"], s[f"static_min_{key}"], key=abs)
        damage = f"{s['fatigue']['damage_per_crossing']:.3e}" if "fatigue" in s else "-"
        mu = f"{s['impact_factor']:.4f}" if "impact_factor" in s else "-"
        lines.append(
            f"{name:28s} {s['component']:>10s} {scale * s[f'max_{key}']:10.4f} {scale * s[f'min_{key}']:10.4f}"
            f" {scale * static:10.4f} {mu:>8s} {damage:>16s}  {unit}"
        )
    return "\n".join(lines)


def add_study_arguments(p) -> None:
    p.add_argument("study", help="built-in study name (see `tivbi presets`) or a study TOML file")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument(
        "--executor",
        choices=("serial", "processes", "dask"),
        help="default: serial for 1 worker, processes for more, dask with --scheduler",
    )
    p.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://host:8786")
    p.add_argument("--samples", type=int, help="roughness samples per condition (overrides the study)")
    p.add_argument("--out", help="output folder (default studies/STUDY-NAME)")


def study(args) -> int:
    """`tivbi study`: run or resume a study; writes summary.csv, study.h5, figures."""
    import csv

    from tivbi.io.plots import plot_paper_figures
    from tivbi.response import design_code_table
    from tivbi.study import load_study, run_study
    from tivbi.study.execute import check_study_folder

    if args.workers < 1:
        raise InputError(f"--workers = {args.workers}: must be an integer >= 1")
    spec = load_study(args.study, samples=args.samples)  # validates every condition before any run
    executor = args.executor or ("dask" if args.scheduler else "processes" if args.workers > 1 else "serial")
    out = check_study_folder(args.out or Path("studies") / spec.name, "--out")
    csv_path = run_study(spec, out, executor=executor, workers=args.workers, scheduler=args.scheduler)
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    figures = plot_paper_figures(rows, out / "figures", code_rows=design_code_table())
    print(f"study {spec.name}: {len(rows)} conditions x {spec.samples} samples -> {csv_path}")
    for row in rows:
        label = ", ".join(f"{k}={row[k]}" for k in spec.varied_fields())
        print(
            f"  {label}: impact factor mean {float(row['impact_factor_mean']):.4f}, "
            f"max {float(row['impact_factor_max']):.4f}"
        )
    if figures:
        print("figures: " + ", ".join(str(f) for f in figures))
    return 0


def add_plot_arguments(p) -> None:
    p.add_argument("folder", help="a study output folder (with summary.csv)")


def plot(args) -> int:
    """`tivbi plot`: the paper-style figures of a finished study, again."""
    import csv

    from tivbi.io.plots import plot_paper_figures
    from tivbi.response import design_code_table

    path = Path(args.folder) / "summary.csv"
    if not path.is_file():
        raise InputError(f"folder {args.folder!r} has no summary.csv; run `tivbi study` first")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for fig in plot_paper_figures(rows, Path(args.folder) / "figures", code_rows=design_code_table()):
        print(fig)
    return 0


def add_presets_arguments(p) -> None:
    pass


def presets(args) -> int:
    """`tivbi presets`: every preset by kind."""
    from tivbi.presets import bridge_names
    from tivbi.presets.cases import case_names
    from tivbi.study import study_names
    from tivbi.vehicles import preset_names

    for kind, names in (
        ("cases", case_names()),
        ("bridges", bridge_names()),
        ("vehicles", preset_names()),
        ("studies", study_names()),
    ):
        print(f"{kind}: {', '.join(names)}")
    return 0


def add_convergence_arguments(p) -> None:
    from tivbi.modal.command import add_convergence_arguments as frequency_arguments

    frequency_arguments(p)
    p.add_argument(
        "--response",
        action="store_true",
        help="the coupled response of a case (--preset, default paper) instead of the frequencies",
    )
    p.add_argument("--preset", default="paper", help="with --response: the case preset (default paper)")
    p.add_argument("--method", help="with --response: modal, implicit or explicit (default the case's)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="with --response: any case field (repeatable; value as TOML)",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.02,
        help="with --response: relative tolerance of the converged-mesh rule (default 0.02)",
    )


def convergence(args) -> int:
    """`tivbi convergence`: frequencies (default) or, with --response, the coupled response."""
    from tivbi.modal.command import run_convergence as frequency_convergence

    if not args.response:
        return frequency_convergence(args)
    import json

    from tivbi import validate
    from tivbi.convergence import RULE_FIELDS, coarsest_converged, response_convergence
    from tivbi.presets.cases import case as preset_case

    tol = validate.number("--tolerance", args.tolerance, minimum=0.0, strict=True, maximum=0.5)
    base = preset_case(args.preset).replace({"bridge.variant": args.variant, **_parse_sets(args.set)})
    out = Path(args.out)
    check_out = validate.writable_folder("--out", out)
    conv = response_convergence(base, args.sizes, args.method)
    h = coarsest_converged(conv, RULE_FIELDS, tol)
    check_out.mkdir(parents=True, exist_ok=True)
    text = conv.markdown() + (
        f"\ncoarsest mesh with {', '.join(RULE_FIELDS)} within {100 * tol:g} % of the "
        f"reference (Richardson limit, else the finest mesh): h = {h:g} m\n"
    )
    (out / "response_convergence.md").write_text(text)
    (out / "response_convergence.json").write_text(
        json.dumps(
            {
                "case": base.to_dict(),
                "sizes_m": conv.sizes_m.tolist(),
                "dof": conv.dof.tolist(),
                "seconds": conv.seconds.tolist(),
                "peak_rss_gib": conv.peak_rss_gib.tolist(),
                "fields": conv.fields,
                "values": conv.values.tolist(),
                "order": conv.order.tolist(),
                "richardson": conv.richardson.tolist(),
                "converged_h_m": h,
                "tolerance": tol,
            },
            indent=1,
            default=float,
        )
    )
    print(text)
    print(f"wrote {out / 'response_convergence.md'}, response_convergence.json")
    return 0
