"""Roughness figures (matplotlib ``Figure`` objects, no pyplot: Agg when saved)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tivbi import progress
from tivbi.errors import InputError
from tivbi.resources import check_memory

#: memory per plotted sample and grade (bytes): the two track profiles and matplotlib's
#: copies of the line paths (peak measured with tracemalloc: 135 B)
PLOT_BYTES_PER_SAMPLE = 150.0
#: time per plotted sample and grade (s): evaluating the tracks and drawing them
#: (measured on 2 cores: 1.5e-6 s)
PLOT_SECONDS_PER_SAMPLE = 2e-6


def image_path(field: str, path) -> Path:
    """``path`` as a Path with an image format matplotlib writes (png, pdf, svg, ...)
    in an existing folder; InputError naming ``field`` otherwise."""
    from matplotlib.figure import Figure

    p = Path(path)
    formats = sorted(Figure().canvas.get_supported_filetypes())
    if p.suffix.lower().lstrip(".") not in formats:
        raise InputError(
            f"{field} = {str(p)!r}: not an image file name; accepted: a name ending in .{', .'.join(formats)}"
        )
    if not p.parent.is_dir():
        raise InputError(f"{field} = {str(p)!r}: folder {str(p.parent)!r} does not exist")
    return p


def _new_axes(rows: int, height_in: float):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, height_in * rows), layout="constrained")
    return fig, fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]


def plot_tracks(roughness, x_m=None, *, ax=None, path=None, title: str | None = None):
    """Plot the left and right track profiles (mm) of ``roughness`` against x (m).

    ``x_m`` defaults to 0-100 m every 0.05 m.  Draws on ``ax`` if given, else on a new
    figure; writes a PNG (or any matplotlib format) to ``path`` if given.  Returns the
    figure.
    """
    x = np.arange(0.0, 100.0 + 1e-9, 0.05) if x_m is None else np.asarray(x_m, dtype=float)
    if ax is None:
        fig, (ax,) = _new_axes(1, 3.0)
    else:
        fig = ax.figure
    left, right = roughness.track_profiles(x)
    ax.plot(x, 1e3 * left, lw=0.9, label="left wheel track")
    ax.plot(x, 1e3 * right, lw=0.9, label="right wheel track")
    ax.set_ylabel("roughness (mm)")
    ax.set_xlabel("x (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    if title is not None:
        ax.set_title(title)
    if path is not None:
        fig.savefig(image_path("path", path), dpi=150)
    return fig


def plot_grades(
    grades=("A", "B", "C"),
    *,
    tracks: str = "3d",
    seed: int = 7,
    length_m: float = 100.0,
    dx_m: float = 0.05,
    path=None,
    **roughness_options,
):
    """A figure like the paper's Fig. 3: left/right profiles for each grade, one panel each.

    Grade number i (0, 1, ...) uses seed ``seed + i``, so the panels are independent
    samples as in Fig. 3; other keyword arguments go to ``Roughness``.  ``length_m``
    and ``dx_m`` (m) set the plotted stretch.  Saves to ``path`` if given and returns
    the figure.
    """
    from tivbi.roughness.fields import Roughness, check_seed

    seed = check_seed(seed)
    if isinstance(grades, str):
        grades = tuple(grades)
    if not grades:
        raise InputError("grades must name at least one ISO 8608 class")
    if not (np.isfinite(length_m) and length_m > 0 and np.isfinite(dx_m) and 0 < dx_m <= length_m):
        raise InputError(f"length_m={length_m} and dx_m={dx_m} must satisfy 0 < dx_m <= length_m")
    if path is not None:
        path = image_path("path", path)
    samples = float(np.floor(length_m / dx_m + 0.5)) + 1.0
    check_memory(
        f"length_m = {length_m:g} m every dx_m = {dx_m:g} m: {samples:.3g} samples x {len(grades)} grade(s)",
        PLOT_BYTES_PER_SAMPLE * samples * len(grades),
        "accepted: a shorter length_m or a larger dx_m",
    )
    roads = [Roughness(grade=g, tracks=tracks, seed=seed + i, **roughness_options) for i, g in enumerate(grades)]
    x = np.arange(0.0, length_m + 0.5 * dx_m, dx_m)
    fig, axes = _new_axes(len(roads), 2.4)
    seconds = PLOT_SECONDS_PER_SAMPLE * samples * len(grades)
    with progress.phase(f"plotting {x.size} samples x {len(roads)} grade(s) (about {seconds:.0f} s)"):
        for ax, road in zip(axes, roads):
            plot_tracks(road, x, ax=ax, title=f"grade {road.grade} ({tracks}, seed {road.seed})")
            ax.label_outer()
        if path is not None:
            fig.savefig(path, dpi=150)
    return fig
