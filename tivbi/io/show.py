"""``tivbi show RUN_FOLDER``: pictures of a run's ParaView series, offscreen.

Reads ``RUN_FOLDER/vtk/bridge.pvd.json`` and its frames and renders with pyvista
(offscreen) the bridge, deformed by its displacements magnified by the series'
``scale`` (stated in the title), coloured by a cell or point field (default
``von_mises_top_pa``) at the frame where that field peaks (PNG), and, with
``--gif``, an animated GIF of the whole crossing (Pillow); one colour scale for
all frames. Two views: from above (the top slab) and from below (the bottom slab
and the webs), each framed to fill its half of the image; the wheels are drawn
as black balls on the deflected deck. Stresses are shown in MPa, forces in kN,
displacements in mm; a signed field has a diverging colour map centred on zero
(limits -m, +m), an unsigned one (von Mises, a displacement's length) a
sequential map from 0.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tivbi import validate
from tivbi.errors import InputError
from tivbi.io.vtk import CELL_FIELDS, FORMAT_VERSION, POINT_FIELDS

SERIES = "bridge"
BACKGROUND = "white"
#: the two views: name, the direction from the camera to the bridge (x along the span, z up), where the name goes
VIEWS = (
    ("from above", (0.2, 1.0, -0.5), "upper_left"),
    ("from below", (0.2, 1.0, 0.45), "upper_right"),
)
#: the fraction of its view the bridge's projected bounding box fills (the larger of its width and height)
FILL = 0.96
#: the shown unit and factor from each SI unit
DISPLAY_UNITS = {"Pa": ("MPa", 1e-6), "N": ("kN", 1e-3), "m": ("mm", 1e3)}
WHEEL_RADIUS_FRACTION = 0.012  # of the bridge's length
WINDOW = (1600, 900)  # image size, pixels
TITLE_ROW, BAR_ROW = 0.12, 0.3  # heights of the title and colour-bar rows, in view heights


def add_arguments(p) -> None:
    p.add_argument("folder", help="a run folder written by `tivbi run` (with vtk/bridge.pvd)")
    p.add_argument(
        "--field",
        default="von_mises_top_pa",
        help="cell or point field to colour by (default von_mises_top_pa; see vtk/bridge.pvd.json)",
    )
    p.add_argument("--gif", action="store_true", help="also write an animated GIF of the crossing")
    p.add_argument("--fps", type=float, default=10.0, help="GIF frames per second (default 10)")


def series_frames(folder) -> tuple[list[tuple[Path, Path]], dict]:
    """The (bridge, wheels) frames of a run folder's series and its legend (the .pvd.json)."""
    side = validate.existing_file("folder", Path(folder) / "vtk" / f"{SERIES}.pvd.json")
    try:
        legend = json.loads(side.read_text())
        files = [(side.parent / pair[0], side.parent / pair[1]) for pair in legend["files"]]
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        raise InputError(f"folder: {str(side)!r} is not a tivbi series legend ({exc})") from None
    if legend.get("version") != FORMAT_VERSION:
        raise InputError(
            f"folder: {str(side)!r} is a series of version {legend.get('version')!r} (deformed geometry); "
            f"tivbi show reads version {FORMAT_VERSION}: run `tivbi run` again"
        )
    missing = [f for pair in files for f in pair if not f.is_file()]
    if missing:
        raise InputError(f"folder: frame {str(missing[0])!r} of the series is missing; run `tivbi run` again")
    return files, legend


@dataclass(frozen=True)
class Colouring:
    """How a field is shown: ``label`` (readable name), ``unit`` (shown unit),
    ``factor`` (SI value x factor = shown value), ``signed``, ``cmap`` and the colour
    limits ``clim`` (shown unit; -m..m for a signed field, 0..m otherwise)."""

    field: str
    label: str
    unit: str
    factor: float
    signed: bool
    cmap: str
    clim: tuple[float, float]


def colouring(field: str, values) -> Colouring:
    """The :class:`Colouring` of ``field`` whose SI values over all frames are ``values``
    (arrays; a vector field by its length)."""
    what, si_unit, signed = {**CELL_FIELDS, **POINT_FIELDS}[field]
    unit, factor = DISPLAY_UNITS[si_unit]
    vector = any(np.ndim(v) == 2 for v in values)
    peak = max(float(np.max(np.abs(_length(v)))) for v in values) * factor
    peak = peak if peak > 0.0 else 1.0
    signed = signed and not vector
    label = f"magnitude of {what}" if vector else what
    clim = (-peak, peak) if signed else (0.0, peak)
    return Colouring(field, label, unit, factor, signed, "RdBu_r" if signed else "viridis", clim)


def title(legend: dict, colour: Colouring, t_s: float, peak: float) -> str:
    """The picture's title: case, method, time, field, its peak (shown unit) and the magnification."""
    return (
        f"{legend.get('case', '')} ({legend.get('method', '')}), t = {t_s:.3f} s: {colour.label}, "
        f"peak {peak:.4g} {colour.unit}; displacements drawn x {legend['scale']:.4g}"
    )


def _length(v) -> np.ndarray:
    """A scalar field as it is, a vector field (n, 3) by its length."""
    v = np.asarray(v, dtype=float)
    return np.linalg.norm(v, axis=1) if v.ndim == 2 else v


def _values(grid, field: str) -> np.ndarray:
    return _length(grid[field])


def load_frame(paths: tuple[Path, Path], field: str, scale: float):
    """A (bridge, wheels) frame read with pyvista and warped by its displacements x ``scale``."""
    import pyvista as pv

    bridge, wheels = (pv.read(str(p)) for p in paths)
    if field not in CELL_FIELDS and field not in POINT_FIELDS or field not in bridge.array_names:
        names = sorted(n for n in bridge.array_names if n in CELL_FIELDS or n in POINT_FIELDS)
        raise InputError(f"--field = {field!r}: not a field of the bridge frames; accepted: {', '.join(names)}")
    return bridge.warp_by_vector("displacement_m", factor=scale), wheels.warp_by_vector("displacement_m", factor=scale)


def _frame_view(renderer, points: np.ndarray, direction, aspect: float) -> None:
    """Point the renderer's camera along ``direction`` (parallel projection) so the
    points' projected bounding box fills FILL of the view."""
    d = np.asarray(direction, dtype=float)
    d /= np.linalg.norm(d)
    up = np.array([0.0, 0.0, 1.0]) - d[2] * d
    up /= np.linalg.norm(up)
    right = np.cross(d, up)
    h, v = points @ right, points @ up
    centre = points.mean(axis=0)
    centre = (
        centre + (0.5 * (h.max() + h.min()) - centre @ right) * right + (0.5 * (v.max() + v.min()) - centre @ up) * up
    )
    camera = renderer.camera
    camera.parallel_projection = True
    camera.focal_point = tuple(centre)
    camera.position = tuple(centre - 10.0 * np.ptp(points, axis=0).max() * d)
    camera.up = tuple(up)
    camera.parallel_scale = 0.5 * max(np.ptp(v), np.ptp(h) / aspect) / FILL
    renderer.reset_camera_clipping_range()


def picture(bridge, wheels, colour: Colouring, text: str, window_size=WINDOW) -> np.ndarray:
    """The RGB image (h, w, 3) of a warped bridge frame and its wheels: a title row,
    the two VIEWS, and the colour bar."""
    import pyvista as pv

    weights = (TITLE_ROW, 1.0, 1.0, BAR_ROW)
    plotter = pv.Plotter(
        off_screen=True, window_size=list(window_size), shape=(len(weights), 1), row_weights=weights, border=False
    )
    plotter.set_background(BACKGROUND)
    length = float(np.ptp(bridge.points[:, 0])) or 1.0
    balls = wheels.glyph(geom=pv.Sphere(radius=WHEEL_RADIUS_FRACTION * length), scale=False, orient=False)
    shown = bridge.copy()
    shown["shown"] = colour.factor * _values(bridge, colour.field)
    aspect = window_size[0] / (window_size[1] / sum(weights))
    plotter.subplot(0, 0)
    plotter.add_text(text, position="upper_left", font_size=13, color="black")
    for row, (name, direction, corner) in enumerate(VIEWS, start=1):
        plotter.subplot(row, 0)
        actor = plotter.add_mesh(
            shown,
            scalars="shown",
            cmap=colour.cmap,
            clim=colour.clim,
            show_scalar_bar=False,
            preference="cell" if colour.field in CELL_FIELDS else "point",
            ambient=0.7,
            diffuse=0.35,
            specular=0.0,
            line_width=4,
        )
        plotter.add_mesh(balls, color="black")
        plotter.add_text(name, position=corner, font_size=10, color="black")
        _frame_view(plotter.renderer, shown.points, direction, aspect)
    plotter.subplot(len(weights) - 1, 0)
    plotter.add_text(f"{colour.label} ({colour.unit})", position="upper_edge", font_size=12, color="black")
    bar = plotter.add_scalar_bar(
        title="",
        mapper=actor.mapper,
        color="black",
        position_x=0.25,
        position_y=0.05,
        width=0.5,
        height=0.55,
        label_font_size=14,
        fmt="%.3g",
    )
    bar.SetTextPositionToPrecedeScalarBar()  # the numbers below the bar, its title (a text) above
    image = plotter.screenshot(return_img=True)
    plotter.close()
    return image


def render(
    folder, field: str = "von_mises_top_pa", gif: bool = False, fps: float = 10.0, window_size=WINDOW
) -> list[Path]:
    """PNG of the frame where ``field`` peaks (|value|) and, with ``gif``, an animated
    GIF of every frame; returns the files written (in the run folder)."""
    validate.number("--fps", fps, minimum=0.0, strict=True, maximum=100.0)
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv
    from PIL import Image

    pv.OFF_SCREEN = True
    files, legend = series_frames(folder)
    times = legend.get("times_s", list(range(len(files))))
    frames = [load_frame(pair, field, legend["scale"]) for pair in files]
    colour = colouring(field, [b[field] for b, _ in frames])
    peaks = [colour.factor * float(np.abs(_values(b, field)).max()) for b, _ in frames]
    out = Path(folder)

    def image(k):
        text = title(legend, colour, times[k], peaks[k])
        return Image.fromarray(picture(*frames[k], colour, text, window_size))

    png = out / f"{field}_peak.png"
    image(int(np.argmax(peaks))).save(png)
    written = [png]
    if gif:
        pictures = [image(k).convert("P", palette=Image.ADAPTIVE) for k in range(len(frames))]
        path = out / f"{field}.gif"
        pictures[0].save(path, save_all=True, append_images=pictures[1:], duration=int(1000 / fps), loop=0)
        written.append(path)
    return written


def run(args) -> int:
    """`tivbi show`: render the peak frame (and the crossing) of a run folder."""
    for path in render(args.folder, args.field, args.gif, args.fps):
        print(path)
    return 0
