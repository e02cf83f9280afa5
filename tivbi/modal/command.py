"""``tivbi modes`` and ``tivbi convergence``: modal table, mode files, mesh convergence."""

from __future__ import annotations

import argparse

from tivbi import validate
from tivbi.case import BridgeCase, field_default
from tivbi.errors import InputError

#: the defaults of a case's [bridge] table, so `tivbi modes` shows the bridge `tivbi run` simulates
PRESET, H_M, VARIANT = (field_default(BridgeCase, name) for name in ("preset", "h_m", "variant"))


def add_modes_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``tivbi modes``."""
    parser.add_argument("--bridge", default=PRESET, help=f"bridge preset (default {PRESET})")
    parser.add_argument(
        "--h", type=float, default=H_M, help=f"element size, m (default {H_M:g}, a case's default bridge.h_m)"
    )
    parser.add_argument("--variant", default=VARIANT, help=f"corrugated, flat-web or steel-bottom (default {VARIANT})")
    parser.add_argument("--k", type=int, default=10, help="number of modes (default 10)")
    parser.add_argument(
        "--out", default=None, metavar="DIR", help="write modes.vtu, modes.md, modes.json and mode_NN.png there"
    )
    parser.add_argument("--no-png", action="store_true", help="with --out: skip the PNG images")


def add_convergence_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``tivbi convergence``."""
    parser.add_argument("--bridge", default=PRESET, help=f"bridge preset (default {PRESET})")
    parser.add_argument(
        "--sizes",
        type=float,
        nargs="+",
        default=[1.0, 0.5, 0.25, 0.125],
        metavar="H",
        help="element sizes, m (default 1 0.5 0.25 0.125; the three finest in a common ratio)",
    )
    parser.add_argument(
        "--variant", help=f"corrugated, flat-web or steel-bottom (default {VARIANT}; with --response: the case's)"
    )
    parser.add_argument("--k", type=int, default=3, help="modes to track (default 3)")
    parser.add_argument(
        "--out",
        default="convergence",
        metavar="DIR",
        help="folder for convergence.csv, .md and .png (default ./convergence)",
    )


def _check(args) -> None:
    from tivbi.mesh import VARIANTS
    from tivbi.presets import bridge_names

    if args.bridge not in bridge_names():
        raise InputError(f"--bridge = {args.bridge!r}: must be one of {', '.join(bridge_names())}")
    if args.variant is not None and args.variant not in VARIANTS:
        raise InputError(f"--variant = {args.variant!r}: must be one of {', '.join(VARIANTS)}")
    if args.k < 1:
        raise InputError(f"--k = {args.k!r}: the number of modes must be >= 1")
    for h in getattr(args, "sizes", [getattr(args, "h", 1.0)]):
        if not h > 0:
            raise InputError(f"element size {h!r}: must be a positive length in m")


def run_modes(args: argparse.Namespace) -> int:
    """Build the bridge, print the modal table, write the files."""
    import json
    from pathlib import Path

    from tivbi.modal.table import modal_table
    from tivbi.presets import build_bridge

    _check(args)
    if args.out is not None:
        validate.writable_folder("--out", args.out)  # before the modes: a bad --out fails at once
    b = build_bridge(args.bridge, h=args.h, variant=args.variant)
    print(f"{args.bridge} bridge, {args.variant}, h = {args.h:g} m: {b.mesh.n_nodes} nodes, {b.mesh.n_dof} DOF")
    table = modal_table(b.model, args.k)
    print(table.text())
    if args.out is not None:
        from tivbi.modal.export import render_modes_png, write_modes_vtu

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_modes_vtu(b.model, table, out / "modes.vtu")
        (out / "modes.md").write_text(table.markdown())
        (out / "modes.json").write_text(
            json.dumps(
                {
                    "bridge": args.bridge,
                    "variant": args.variant,
                    "h_m": args.h,
                    "dof": b.mesh.n_dof,
                    "modes": table.rows(),
                },
                indent=1,
            )
        )
        pngs = [] if args.no_png else render_modes_png(b.model, table, out)
        print(f"wrote {out / 'modes.vtu'}, modes.md, modes.json" + (f" and {len(pngs)} PNG images" if pngs else ""))
    return 0


def run_convergence(args: argparse.Namespace) -> int:
    """Run the study, print and write the table and the plot."""
    from pathlib import Path

    from tivbi.modal.convergence import convergence_study, plot_convergence

    _check(args)
    validate.writable_folder("--out", args.out)  # before the study: a bad --out fails at once

    def progress(h, dof, seconds):
        print(f"  h = {h:g} m: {dof} DOF, {seconds:.1f} s", flush=True)

    try:
        conv = convergence_study(args.sizes, args.k, args.variant or VARIANT, args.bridge, progress=progress)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "convergence.csv").write_text(conv.csv())
    (out / "convergence.md").write_text(conv.markdown())
    plot_convergence(conv, out / "convergence.png")
    print(conv.markdown())
    print(f"wrote {out / 'convergence.csv'}, convergence.md, convergence.png")
    return 0
