"""Roughness figures (matplotlib ``Figure`` objects, no pyplot: Agg when saved)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tivbi.errors import InputError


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
        fig.savefig(Path(path), dpi=150)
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
    roads = [Roughness(grade=g, tracks=tracks, seed=seed + i, **roughness_options) for i, g in enumerate(grades)]
    x = np.arange(0.0, length_m + 0.5 * dx_m, dx_m)
    fig, axes = _new_axes(len(roads), 2.4)
    for ax, road in zip(axes, roads):
        plot_tracks(road, x, ax=ax, title=f"grade {road.grade} ({tracks}, seed {road.seed})")
        ax.label_outer()
    if path is not None:
        fig.savefig(Path(path), dpi=150)
    return fig
