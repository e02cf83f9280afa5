"""Figures of runs and studies, in the style of the paper's Figs. 10-17 (PNG by default).

One run (a :class:`tivbi.vbi.Result`):

* :func:`plot_history` (Fig. 10): mid-span deflection and its static curve vs time.
* :func:`plot_filter` (Fig. 11): dynamic, low-pass and high-pass deflection of an
  :class:`tivbi.response.ImpactFactor` and the impact factor they give.
* :func:`plot_contact_forces`: tyre forces vs time, wheels named by axle.
* :func:`plot_stresses`: the stress (or force) history of each monitoring point,
  dynamic and static, one panel per point.

A study, from the rows of its ``summary.csv`` (dicts of strings, as
``csv.DictReader`` gives them): one column per varied case field, named by its
dotted field name (``vehicles.speed_kmh``, ``roughness.grade``,
``roughness.tracks``, ``bridge.variant``, ...) and the statistics over the
roughness samples of each condition (``n_samples``, ``impact_factor_mean``,
``impact_factor_max``, ``max_dynamic_deflection_m_mean``, ...):

* :func:`plot_speed_curves` (Fig. 12), :func:`plot_grade_curves` (Fig. 13),
  :func:`plot_2d_vs_3d` (Fig. 14), :func:`plot_girder_comparison` (Figs. 15/16,
  Table 7), :func:`plot_codes` (Fig. 17), and :func:`plot_paper_figures`, which
  makes whichever of these the rows support.

Titles are wrapped to fit the figure (:func:`_save`); the legends of the run
figures sit outside the plot area, so they cover no curve.

Curves show the mean over the samples (solid) and the maximum (dashed). A
varied field that a figure does not lay out (say the vehicle) is added to the
curve labels, so no two conditions share a curve. Figures are matplotlib
``Figure`` objects rendered with Agg (no pyplot, no display), written to a
temporary file and renamed into place; the format follows the path's suffix.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np

from tivbi.errors import InputError
from tivbi.io.results import atomic_path
from tivbi.io.wheels import result_wheel_names

SPEED = "vehicles.speed_kmh"
GRADE = "roughness.grade"
TRACKS = "roughness.tracks"
VARIANT = "bridge.variant"
DPI = 150
_PANEL_LETTERS = "abcdefghijklmnopqrstuvwxyz"


# ---- one run ---------------------------------------------------------------------------------------------


def plot_history(result, path, impact=None) -> Path:
    """Mid-span deflection (mm, downward positive) and the static influence-surface curve vs time (s).

    Dashed vertical lines mark when the first axle enters the first span and
    the last axle leaves it. With ``impact`` (the :class:`tivbi.response.ImpactFactor`
    of this result) the peak dynamic deflection is marked and the impact factor
    given. Returns the path written.
    """
    t = np.asarray(result.t_s, dtype=float)
    if impact is not None and np.shape(impact.t) != t.shape:
        raise InputError(
            f"impact: its record has {np.size(impact.t)} samples, the result {t.size}; "
            "pass the impact factor of this result"
        )
    fig, (ax,) = _figure(1, 1, 9.0, 4.2)
    ax.plot(t, 1e3 * result.midspan_deflection_m, lw=1.0, color="C0", label="dynamic (coupled simulation)")
    ax.plot(
        t,
        1e3 * result.static_midspan_deflection_m,
        lw=1.2,
        ls="--",
        color="C1",
        label="static (influence surface, static wheel loads)",
    )
    _mark_span_crossing(ax, result)
    if impact is not None:
        i = int(np.argmax(impact.dynamic_m))
        ax.plot(
            t[i],
            1e3 * impact.dynamic_m[i],
            "v",
            color="C3",
            ms=7,
            label=f"max dynamic {1e3 * impact.dynamic_max_m:.3f} mm",
        )
        _note(ax, f"impact factor {_impact_text(impact)}")
    x, y = result.points_m[0]
    ax.set_xlabel("time (s)")
    ax.set_ylabel("deflection (mm, downward +)")
    ax.set_title(f"Mid-span deflection at x = {x:g} m, y = {y:g} m\n{_case_label(result)}")
    ax.grid(True, alpha=0.3)
    _legend_below(fig, ax)
    return _save(fig, path)


def plot_filter(impact, path) -> Path:
    """The high-pass split of a ``"highpass"`` impact factor (paper Eq. 10, Fig. 11).

    Top: dynamic, static and low-pass (dynamic - high-pass) deflection, mm;
    bottom: the high-passed deflection, its peak and the impact factor
    mu = max |high-pass| / max static. Returns the path written.
    """
    if impact.highpass_m is None:
        raise InputError(
            f"impact.method = {impact.method!r}: plot_filter needs a 'highpass' impact factor (the method that filters)"
        )
    t = np.asarray(impact.t, dtype=float)
    fig, (top, bottom) = _figure(2, 1, 9.0, 3.4, sharex=True)
    top.plot(t, 1e3 * impact.dynamic_m, lw=1.0, color="C0", label="dynamic")
    top.plot(t, 1e3 * impact.static_m, lw=1.2, ls="--", color="C1", label="static (influence surface)")
    top.plot(t, 1e3 * impact.lowpass_m, lw=1.2, color="C2", label=f"low-pass (< {impact.cutoff_hz:.3g} Hz)")
    top.set_ylabel("deflection (mm, downward +)")
    top.set_title(
        f"(a) Mid-span deflection and its low-pass part; max static {1e3 * impact.static_max_m:.3f} mm, "
        f"max low-pass {1e3 * float(np.max(impact.lowpass_m)):.3f} mm"
    )
    bottom.plot(t, 1e3 * impact.highpass_m, lw=1.0, color="C3", label=f"high-pass (> {impact.cutoff_hz:.3g} Hz)")
    i = int(np.argmin(np.abs(t - impact.peak_time_s)))
    bottom.plot(
        t[i], 1e3 * impact.highpass_m[i], "o", color="k", ms=5, label=f"max |high-pass| {1e3 * impact.peak_m:.4f} mm"
    )
    bottom.axhline(0.0, color="0.5", lw=0.6)
    rule = {
        "fixed": "fixed",
        "auto": "auto: low-pass max = static max",
        "auto-closest": "auto, closest to low-pass max = static max",
    }.get(impact.cutoff_rule, impact.cutoff_rule)
    bottom.set_title(
        f"(b) High-passed deflection: zero-phase Butterworth order {impact.filter_order}, cut-off "
        f"{impact.cutoff_hz:.3g} Hz ({rule})"
    )
    _note(
        bottom,
        f"impact factor = max |high-pass| / max static\n= {1e3 * impact.peak_m:.4f} / "
        f"{1e3 * impact.static_max_m:.4f} = {impact.value:.4f}",
    )
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("deflection (mm)")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    return _save(fig, path)


def plot_contact_forces(result, path) -> Path:
    """Tyre forces on the road (kN, compression positive, static load included) vs time (s), one line
    per wheel; lift-offs marked. Returns the path written."""
    t = np.asarray(result.t_s, dtype=float)
    forces = 1e-3 * np.asarray(result.contact_forces_n, dtype=float)
    names = result_wheel_names(result)
    fig, (ax,) = _figure(1, 1, 9.0, 4.2)
    for w in range(forces.shape[1]):
        ax.plot(t, forces[:, w], lw=0.9, color=f"C{w % 10}", label=f"{names[w]} (y = {result.wheel_y_m[w]:+.2f} m)")
    lifts = result.lift_offs
    if lifts:
        ts = [lo[0] for lo in lifts]
        ax.plot(ts, np.zeros(len(ts)), "x", color="k", ms=7, label=f"lift-off ({len(lifts)})")
    _mark_span_crossing(ax, result)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("contact force (kN, compression +)")
    ax.set_title(f"Wheel contact forces\n{_case_label(result)}")
    ax.grid(True, alpha=0.3)
    _legend_below(fig, ax)
    return _save(fig, path)


def plot_stresses(result, path) -> Path:
    """The history of each stress monitoring point (``result.stresses``, one panel per
    point): dynamic (coupled simulation) and static (static wheel loads), MPa (kN for
    a force, component N) vs time (s). Returns the path written."""
    monitors = list(result.monitors)
    if not monitors:
        raise InputError("result.monitors: the case has no [[output.stresses]] points to plot")
    t = np.asarray(result.t_s, dtype=float)
    ncols = 1 if len(monitors) == 1 else 2
    nrows = -(-len(monitors) // ncols)
    fig, axes = _figure(nrows, ncols, 6.0 if ncols == 2 else 9.0, 2.9, sharex=True)
    for j, (ax, mon) in enumerate(zip(axes, monitors)):
        spec = mon.case
        force = spec.component == "N"
        unit, factor = ("kN", 1e-3) if force else ("MPa", 1e-6)
        ax.plot(t, factor * result.stresses[:, j], lw=0.9, color="C0", label="dynamic (coupled simulation)")
        ax.plot(t, factor * result.static_stresses[:, j], lw=1.1, ls="--", color="C1", label="static (static loads)")
        ax.axhline(0.0, color="0.5", lw=0.6)
        where = f"{spec.part or mon.kind}" + (f", {spec.surface} surface" if spec.surface else "")
        x, y, z = mon.centre_m
        ax.set_title(f"({_PANEL_LETTERS[j]}) {spec.name}\n{spec.component}, {where}, at ({x:.1f}, {y:.1f}, {z:.1f}) m")
        ax.set_ylabel(f"{spec.component} ({unit})")
        ax.grid(True, alpha=0.3)
    for ax in axes[len(monitors) :]:
        ax.set_visible(False)
    for ax in axes[len(monitors) - ncols : len(monitors)]:  # the lowest visible panel of each column
        ax.set_xlabel("time (s)")
        ax.tick_params(labelbottom=True)
    fig.suptitle(f"Stresses at the monitoring points (vehicles' part only)\n{_case_label(result)}")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize="small")
    return _save(fig, path)


def _mark_span_crossing(ax, result) -> None:
    x0, x1 = result.support_x_m[:2]
    wx = np.asarray(result.wheel_x_m, dtype=float)
    on = ((wx >= x0) & (wx <= x1)).any(axis=1)
    if not on.any():
        return
    steps = np.flatnonzero(on)
    t = result.t_s
    ax.axvline(t[steps[0]], color="0.35", ls=":", lw=1.0, label=f"first axle enters span ({t[steps[0]]:.2f} s)")
    ax.axvline(t[steps[-1]], color="0.35", ls="-.", lw=1.0, label=f"last axle leaves span ({t[steps[-1]]:.2f} s)")


def _case_label(result) -> str:
    case = result.case
    vehicles = "; ".join(f"{v.vehicle} at {v.speed_kmh:g} km/h" for v in case.vehicles)
    rough = case.roughness
    if rough.smooth:
        road = "smooth road"
    elif rough.profile_csv is not None:
        road = f"measured profile {Path(rough.profile_csv).name}"
    else:
        road = f"ISO 8608 grade {rough.grade}, {_value_text(TRACKS, rough.tracks)} roughness, seed {rough.seed}"
    bridge = case.bridge
    deck = f"{bridge.preset} {bridge.variant} girder" if bridge.kind == "box-girder" else "beam"
    return f"{case.name}: {deck}, {vehicles}, {road}, {result.method} method"


def _impact_text(impact) -> str:
    text = f"{impact.value:.4f} ({impact.method}"
    if impact.cutoff_hz is not None:
        text += f", cut-off {impact.cutoff_hz:.3g} Hz"
    return text + ")"


# ---- studies ---------------------------------------------------------------------------------------------


def plot_speed_curves(rows, path) -> Path:
    """Impact factor vs vehicle speed (km/h), one curve per roughness grade, one panel per track
    model (2D / 3D), like the paper's Fig. 12. Returns the path written."""
    table = _Table(rows, "plot_speed_curves")
    fig = _curve_figure(table, SPEED, GRADE, TRACKS, "Impact factor vs vehicle speed")
    return _save(fig, path)


def plot_grade_curves(rows, path) -> Path:
    """Impact factor vs roughness grade, one curve per speed, one panel per track model, like the
    paper's Fig. 13. Returns the path written."""
    table = _Table(rows, "plot_grade_curves")
    fig = _curve_figure(table, GRADE, SPEED, TRACKS, "Impact factor vs road roughness grade (ISO 8608)")
    return _save(fig, path)


def plot_2d_vs_3d(rows, path) -> Path:
    """Impact factor vs speed for each track model (2D, 3D), one panel per grade, like the paper's
    Fig. 14. Returns the path written."""
    table = _Table(rows, "plot_2d_vs_3d")
    table.require(TRACKS)
    fig = _curve_figure(table, SPEED, TRACKS, GRADE, "Impact factor: 2D vs 3D road roughness")
    return _save(fig, path)


def plot_girder_comparison(rows, path) -> Path:
    """Per girder variant vs speed (km/h): (a) impact factor, (b) peak mid-span deflection (mm),
    dynamic mean and max over the samples and static; like the paper's Figs. 15/16 and Table 7.
    Returns the path written."""
    table = _Table(rows, "plot_girder_comparison")
    table.require(SPEED, VARIANT)
    curves = table.curves(SPEED, VARIANT, None)[None]
    fig, (ax_if, ax_d) = _figure(1, 2, 6.2, 4.6)
    for k, (label, points) in enumerate(curves.items()):
        x = [table.number(r, SPEED) for r in points]
        color = f"C{k % 10}"
        ax_if.plot(x, [table.number(r, "impact_factor_mean") for r in points], "o-", color=color, label=label)
        ax_if.plot(x, [table.number(r, "impact_factor_max") for r in points], "--", color=color)
        ax_d.plot(
            x,
            [1e3 * table.number(r, "max_dynamic_deflection_m_mean") for r in points],
            "o-",
            color=color,
            label=f"{label}: dynamic",
        )
        ax_d.plot(x, [1e3 * table.number(r, "max_dynamic_deflection_m_max") for r in points], "--", color=color)
        ax_d.plot(
            x,
            [1e3 * table.number(r, "max_static_deflection_m") for r in points],
            "s:",
            color=color,
            ms=4,
            label=f"{label}: static",
        )
    ax_if.set_title("(a) Impact factor")
    ax_if.set_ylabel("impact factor (-)")
    ax_d.set_title("(b) Peak mid-span deflection")
    ax_d.set_ylabel("deflection (mm, downward +)")
    for ax in (ax_if, ax_d):
        ax.set_xlabel("vehicle speed (km/h)")
        ax.grid(True, alpha=0.3)
        _legend_with_styles(ax)
    fig.suptitle(f"Girder variants compared{table.samples_text()}")
    return _save(fig, path)


def plot_codes(rows, code_rows, path, basis: str = "") -> Path:
    """Horizontal bars: this study's mean and maximum impact factor per grade next to the
    design-code values (``code_rows``: objects with ``.code``, ``.clause``, ``.value``, as from
    :func:`tivbi.response.design_code_table`), like the paper's Fig. 17.

    A grade's mean is the sample-weighted mean of ``impact_factor_mean`` over its
    conditions (all speeds and track models), its max the largest ``impact_factor_max``.
    ``basis``: what the code values were computed from (span, frequency, axles), shown
    under the title. Returns the path written.
    """
    table = _Table(rows, "plot_codes")
    code_rows = list(code_rows)
    if not code_rows:
        raise InputError("code_rows: empty; pass tivbi.response.design_code_table(...) rows")
    labels, values, colors = [], [], []
    groups = table.groups(GRADE) if table.has(GRADE) else {None: table.rows}
    for k, (grade, members) in enumerate(groups.items()):
        weights = np.array([table.number(r, "n_samples") for r in members])
        weights = np.where(np.isnan(weights), 1.0, weights)
        means = np.array([table.number(r, "impact_factor_mean") for r in members])
        name = "this study" if grade is None else f"this study, grade {grade}"
        labels += [f"{name}: mean", f"{name}: max"]
        values += [
            float(np.sum(weights * means) / np.sum(weights)),
            max(table.number(r, "impact_factor_max") for r in members),
        ]
        colors += [_lighter(f"C{k % 10}"), f"C{k % 10}"]
    for row in code_rows:
        labels.append(f"{row.code} [{row.clause}]")
        values.append(float(row.value))
        colors.append("0.6")
    fig, (ax,) = _figure(1, 1, 9.0, 0.32 * len(labels) + 1.4)
    pos = np.arange(len(labels))[::-1]
    ax.barh(pos, values, color=colors, edgecolor="0.2", lw=0.5)
    for p, v in zip(pos, values):
        ax.text(v, p, f" {v:.3f}", va="center", fontsize="small")
    ax.set_yticks(pos, labels, fontsize="small")
    ax.set_xlim(0.0, 1.15 * max(max(values), 1e-9))
    ax.set_xlabel("impact factor (-)")
    notes = "".join(f"\n{n}" for n in (textwrap.fill(basis, 80), table.samples_note()) if n)
    ax.set_title("Impact factor: this study (coloured) vs design codes (grey)" + notes, fontsize="medium")
    ax.grid(True, axis="x", alpha=0.3)
    return _save(fig, path)


def plot_paper_figures(rows, folder, code_rows=None, code_basis: str = "") -> list[Path]:
    """Write every study figure the rows support into ``folder``; returns their paths.

    fig12_impact_vs_speed.png (>= 2 speeds), fig13_impact_vs_grade.png (>= 2 grades),
    fig14_2d_vs_3d.png (>= 2 track models and a speed column), fig15_16_girders.png
    (>= 2 girder variants and a speed column), fig17_codes.png (``code_rows`` given;
    ``code_basis`` says what they were computed from, :func:`plot_codes`).
    A study that varies none of these gives an empty list.
    """
    table = _Table(rows, "plot_paper_figures")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    if table.count(SPEED) >= 2:
        paths.append(plot_speed_curves(rows, folder / "fig12_impact_vs_speed.png"))
    if table.count(GRADE) >= 2:
        paths.append(plot_grade_curves(rows, folder / "fig13_impact_vs_grade.png"))
    if table.count(TRACKS) >= 2 and table.has(SPEED):
        paths.append(plot_2d_vs_3d(rows, folder / "fig14_2d_vs_3d.png"))
    if table.count(VARIANT) >= 2 and table.has(SPEED):
        paths.append(plot_girder_comparison(rows, folder / "fig15_16_girders.png"))
    if code_rows is not None:
        paths.append(plot_codes(rows, code_rows, folder / "fig17_codes.png", code_basis))
    return paths


class _Table:
    """Summary rows: condition columns (dotted case fields) and numeric statistics."""

    def __init__(self, rows, who: str):
        self.rows = [dict(r) for r in rows]
        self.who = who
        if not self.rows:
            raise InputError(f"{who}: rows is empty; pass the rows of a study's summary.csv")
        self.columns = set().union(*(r.keys() for r in self.rows))
        self.require("impact_factor_mean", "impact_factor_max")
        self.conditions = sorted(c for c in self.columns if "." in c)

    def has(self, column: str) -> bool:
        return column in self.columns

    def require(self, *columns: str) -> None:
        for c in columns:
            if c not in self.columns:
                raise InputError(f"{self.who}: rows have no column {c!r} (columns: {', '.join(sorted(self.columns))})")

    def number(self, row: dict, column: str) -> float:
        value = row.get(column, "")
        if value is None or (isinstance(value, str) and not value.strip()):
            return math.nan
        try:
            return float(value)
        except (TypeError, ValueError):
            raise InputError(f"{self.who}: column {column!r} = {value!r}: must be a number") from None

    def values(self, column: str) -> list:
        """Distinct values of a condition column, in natural order (numbers numerically)."""
        return sorted({str(r.get(column, "")) for r in self.rows}, key=_natural)

    def count(self, column: str) -> int:
        return len(self.values(column)) if self.has(column) else 0

    def groups(self, column: str) -> dict:
        return {v: [r for r in self.rows if str(r.get(column, "")) == v] for v in self.values(column)}

    def curves(self, x: str, line: str, panel: str | None) -> dict:
        """{panel value (None: one panel): {curve label: rows sorted by x}}; the curve key is the
        ``line`` value plus every other condition column that varies."""
        others = [c for c in self.conditions if c not in (x, line, panel) and self.count(c) >= 2]
        keys = ([line] if self.has(line) else []) + others
        panels = self.groups(panel) if panel is not None and self.has(panel) else {None: self.rows}
        out = {}
        for pv, members in panels.items():
            by_key: dict = {}
            for r in sorted(members, key=lambda r: tuple(_natural(str(r.get(k, ""))) for k in keys)):
                label = ", ".join(_value_text(k, str(r.get(k, ""))) for k in keys) or "all conditions"
                by_key.setdefault(label, []).append(r)
            out[pv] = {label: sorted(rs, key=lambda r: _natural(str(r.get(x, "")))) for label, rs in by_key.items()}
        return out

    def samples_note(self) -> str:
        """'10 roughness samples per condition' (or a range), '' without ``n_samples``."""
        counts = [self.number(r, "n_samples") for r in self.rows]
        n = sorted({int(c) for c in counts if not math.isnan(c)})
        if not n:
            return ""
        what = f"{n[0]}" if len(n) == 1 else f"{n[0]}-{n[-1]}"
        return f"{what} roughness samples per condition"

    def samples_text(self) -> str:
        """The samples note in parentheses after a title (with a leading space), or ''."""
        note = self.samples_note()
        return f" ({note})" if note else ""


def _curve_figure(table: _Table, x: str, line: str, panel: str, title: str):
    """Mean (solid) and max (dashed) impact factor vs ``x``, a curve per ``line`` value, a panel per
    ``panel`` value (one panel if that column is missing)."""
    table.require(x)
    curves = table.curves(x, line, panel)
    categorical = x != SPEED
    categories = table.values(x)
    fig, axes = _figure(1, len(curves), 6.0 if len(curves) > 1 else 8.0, 4.6, sharey=True)
    for a, (ax, (pv, lines)) in enumerate(zip(axes, curves.items())):
        for k, (label, points) in enumerate(lines.items()):
            xs = (
                [categories.index(str(r.get(x, ""))) for r in points]
                if categorical
                else [table.number(r, x) for r in points]
            )
            color = f"C{k % 10}"
            ax.plot(xs, [table.number(r, "impact_factor_mean") for r in points], "o-", color=color, label=label)
            ax.plot(xs, [table.number(r, "impact_factor_max") for r in points], "--", color=color, lw=1.0)
        if categorical:
            ax.set_xticks(range(len(categories)), [_value_text(x, c) for c in categories])
        ax.set_xlabel(_axis_label(x))
        ax.grid(True, alpha=0.3)
        prefix = f"({_PANEL_LETTERS[a]}) " if len(curves) > 1 else ""
        ax.set_title(
            prefix
            + (
                _value_text(panel, pv) + " roughness"
                if panel == TRACKS and pv is not None
                else _value_text(panel, pv)
                if pv is not None
                else "all conditions"
            )
        )
        _legend_with_styles(ax)
    axes[0].set_ylabel("impact factor (-)")
    fig.suptitle(f"{title}{table.samples_text()}")
    return fig


def _legend_with_styles(ax) -> None:
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    handles += [Line2D([], [], color="k", marker="o", ls="-"), Line2D([], [], color="k", ls="--")]
    labels += ["mean over samples", "max over samples"]
    ax.legend(handles, labels, fontsize="small", loc="best")


def _natural(value: str):
    try:
        return (0, float(value), "")
    except ValueError:
        return (1, 0.0, value)


def _value_text(column: str | None, value) -> str:
    if column == SPEED:
        return f"{float(value):g} km/h"
    if column == GRADE:
        return f"grade {value}"
    if column == TRACKS:
        return value.upper() if value.lower() in ("2d", "3d") else value
    if column == VARIANT:
        return str(value)
    return f"{column} = {value}"


def _axis_label(column: str) -> str:
    return {
        SPEED: "vehicle speed (km/h)",
        GRADE: "road roughness grade (ISO 8608)",
        TRACKS: "roughness track model",
        VARIANT: "girder variant",
    }.get(column, column)


def _lighter(color: str):
    from matplotlib.colors import to_rgb

    return tuple(0.45 + 0.55 * c for c in to_rgb(color))


# ---- figure plumbing ---------------------------------------------------------------------------------------


def _figure(nrows: int, ncols: int, width_in: float, height_in: float, **kwargs):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in * ncols, height_in * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, list(fig.subplots(nrows, ncols, squeeze=False, **kwargs).ravel())


def _legend_below(fig, ax) -> None:
    """The axes' legend below the figure's plot area (outside it: it covers no curve)."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2 if len(labels) > 3 else 1, fontsize="small")


def _note(ax, text: str) -> None:
    ax.text(
        0.01,
        0.97,
        text,
        transform=ax.transAxes,
        va="top",
        ha="left",
        fontsize="small",
        bbox=dict(boxstyle="round", facecolor="white", alpha=0.85, edgecolor="0.7"),
    )


def _fit_titles(fig) -> None:
    """Wrap each title to fit: a suptitle, or an axes title whose axes is alone in
    its row, inside the figure (it is centred where it is); an axes title beside
    others to its axes' width (a title wider than that is cut at the figure's
    edges or runs into the next)."""
    fig.draw_without_rendering()  # lays the figure out: the axes get their places
    renderer = fig.canvas.get_renderer()
    width = fig.bbox.width
    rows: dict = {}
    for ax in fig.axes:
        if ax.get_visible():
            rows.setdefault(round(ax.bbox.y1), []).append(ax)
    texts = [(text, None) for text in fig.texts]
    texts += [(ax.title, None if len(row) == 1 else 1.05 * ax.bbox.width) for row in rows.values() for ax in row]
    for text, room in texts:
        for _ in range(4):
            box = text.get_window_extent(renderer)
            centre = 0.5 * (box.x0 + box.x1)
            fits = 0.98 * (room if room is not None else 2.0 * min(centre, width - centre))
            if box.width <= fits or not text.get_text():
                break
            lines = text.get_text().split("\n")
            chars = max(20, int(max(len(line) for line in lines) * fits / box.width * 0.95))
            text.set_text("\n".join(textwrap.fill(line, chars) for line in lines))


def _save(fig, path) -> Path:
    path = Path(path)
    fmt = path.suffix[1:].lower() or "png"
    _fit_titles(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=DPI)
    return path
