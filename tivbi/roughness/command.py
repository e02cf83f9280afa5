"""``tivbi roughness``: left/right roughness profiles per grade (a figure like Fig. 3)."""

from __future__ import annotations

import argparse

from tivbi.errors import InputError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--grades", default="A,B,C", help="comma-separated ISO 8608 classes A-H (default: A,B,C)")
    parser.add_argument("--tracks", default="3d", help="track model: 2d, 3d, coherent or surface (default: 3d)")
    parser.add_argument("--seed", type=int, default=7, help="random seed, a non-negative integer (default: 7)")
    parser.add_argument("--length-m", type=float, default=100.0, help="plotted length in m (default: 100)")
    parser.add_argument("--dx-m", type=float, default=0.05, help="sample spacing in m (default: 0.05)")
    parser.add_argument("--track-m", type=float, default=1.8, help="wheel-track spacing in m (default: 1.8)")
    parser.add_argument(
        "--patch-m",
        type=float,
        default=0.0,
        help="tyre contact-patch length in m for a moving average (default: 0, none)",
    )
    parser.add_argument("--n-harmonics", type=int, default=4096, help="number of harmonics N (default: 4096)")
    parser.add_argument("--out", default="roughness.png", help="output image (default: roughness.png)")


def run(args: argparse.Namespace) -> int:
    from tivbi.roughness.plot import image_path, plot_grades

    grades = tuple(g.strip() for g in args.grades.split(",") if g.strip())
    if not grades:
        raise InputError(f"--grades={args.grades!r} names no class; accepted: A-H, comma-separated")
    image_path("--out", args.out)
    plot_grades(
        grades,
        tracks=args.tracks,
        seed=args.seed,
        length_m=args.length_m,
        dx_m=args.dx_m,
        path=args.out,
        track_m=args.track_m,
        patch_m=args.patch_m,
        n_harmonics=args.n_harmonics,
    )
    print(f"wrote {args.out}")
    return 0
