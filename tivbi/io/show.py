"""``tivbi show RUN_FOLDER``: pictures of a run's ParaView series, offscreen.

Reads ``RUN_FOLDER/vtk/bridge.pvd.json`` and its frames, and renders with
pyvista (offscreen) the deformed bridge coloured by a cell or point field
(default ``von_mises_top_pa``) at the frame where that field peaks (PNG), and
an animated GIF of the whole crossing (Pillow), with one colour scale for all
frames.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from tivbi import validate
from tivbi.errors import InputError

SERIES = "bridge"


def add_arguments(p) -> None:
    p.add_argument("folder", help="a run folder written by `tivbi run` (with vtk/bridge.pvd)")
    p.add_argument(
        "--field",
        default="von_mises_top_pa",
        help="cell or point field to colour by (default von_mises_top_pa; see vtk/bridge.pvd.json)",
    )
    p.add_argument("--gif", action="store_true", help="also write an animated GIF of the crossing")
    p.add_argument("--fps", type=float, default=10.0, help="GIF frames per second (default 10)")


def series_frames(folder) -> tuple[list[Path], dict]:
    """The bridge frames of a run folder's series and its legend (the .pvd.json)."""
    side = validate.existing_file("folder", Path(folder) / "vtk" / f"{SERIES}.pvd.json")
    try:
        legend = json.loads(side.read_text())
        files = [side.parent / pair[0] for pair in legend["files"]]
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        raise InputError(f"folder: {str(side)!r} is not a tivbi series legend ({exc})") from None
    missing = [f for f in files if not f.is_file()]
    if missing:
        raise InputError(f"folder: frame {str(missing[0])!r} of the series is missing; run `tivbi run` again")
    return files, legend


def _load(path: Path, field: str):
    import pyvista as pv

    grid = pv.read(str(path))
    if field not in grid.cell_data and field not in grid.point_data:
        names = sorted(set(grid.cell_data) | set(grid.point_data))
        raise InputError(f"--field = {field!r}: not in the series; accepted: {', '.join(names)}")
    return grid


def render(
    folder, field: str = "von_mises_top_pa", gif: bool = False, fps: float = 10.0, window_size=(1400, 700)
) -> list[Path]:
    """PNG of the frame where ``field`` peaks (|value|) and, with ``gif``, an animated
    GIF of every frame; returns the files written (in the run folder)."""
    validate.number("--fps", fps, minimum=0.0, strict=True, maximum=100.0)
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    pv.OFF_SCREEN = True
    files, legend = series_frames(folder)
    times = legend.get("times_s", list(range(len(files))))
    grids = [_load(f, field) for f in files]
    peaks = [float(np.abs(g[field]).max()) for g in grids]
    k = int(np.argmax(peaks))
    clim = (float(min(np.min(g[field]) for g in grids)), float(max(np.max(g[field]) for g in grids)))
    out = Path(folder)

    def picture(grid, t):
        plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
        plotter.add_mesh(
            grid, scalars=field, cmap="turbo", clim=clim, show_edges=False, scalar_bar_args={"title": field}
        )
        plotter.add_text(
            f"{legend.get('case', '')} {legend.get('method', '')}: t = {t:.3f} s, "
            f"max |{field}| = {float(np.abs(grid[field]).max()):.4g}",
            font_size=11,
        )
        plotter.camera_position = "iso"
        plotter.camera.azimuth = 20.0
        plotter.camera.elevation = -30.0  # from below the deck edge: webs and bottom slab in view
        plotter.camera.zoom(1.3)
        image = plotter.screenshot(return_img=True)
        plotter.close()
        return image

    from PIL import Image

    png = out / f"{field}_peak.png"
    Image.fromarray(picture(grids[k], times[k])).save(png)
    written = [png]
    if gif:
        frames = [Image.fromarray(picture(g, t)).convert("P", palette=Image.ADAPTIVE) for g, t in zip(grids, times)]
        path = out / f"{field}.gif"
        frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0)
        written.append(path)
    return written


def run(args) -> int:
    """`tivbi show`: render the peak frame (and the crossing) of a run folder."""
    for path in render(args.folder, args.field, args.gif, args.fps):
        print(path)
    return 0
