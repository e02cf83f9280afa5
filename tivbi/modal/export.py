"""Mode shapes to files: one .vtu for ParaView, PNG images rendered off screen.

The .vtu (meshio) holds the model's shells as ``quad`` cells and its beams and
trusses as ``line`` cells, cell data ``part`` (codes: the index in
:data:`tivbi.mesh.PARTS` — top 0, bottom 1, web 2, diaphragm 3, tendon 4 —
then other tags in sorted order, as in :mod:`tivbi.mesh.io`), and per mode a
point-data vector ``mode_01_4.851Hz`` (translations ux, uy, uz scaled to a
largest value of 1; use ParaView's Warp By Vector with a scale of a few m).
PNGs are rendered with pyvista off screen (EGL/OSMesa; no display needed).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from tivbi.errors import InputError
from tivbi.fem import Model
from tivbi.mesh import PARTS
from tivbi.modal.table import ModalTable


def part_codes(tags) -> tuple[np.ndarray, tuple[str, ...]]:
    """Integer codes of element tags (PARTS first, others sorted) and the code table."""
    names, inverse = np.unique(np.asarray(tags, dtype=str), return_inverse=True)
    table = PARTS + tuple(sorted(set(names.tolist()) - set(PARTS)))
    code_of = np.array([table.index(n) for n in names], np.int32)
    return code_of[inverse.ravel()], table


def _cells(model: Model):
    lines = np.concatenate([model.beams.connectivity, model.trusses.connectivity]).reshape(-1, 2)
    line_tags = list(model.beams.tags) + list(model.trusses.tags)
    codes, table = part_codes(list(model.shells.tags) + line_tags)
    nq = len(model.shells)
    blocks = [("quad", model.shells.connectivity, codes[:nq]), ("line", lines, codes[nq:])]
    return [b for b in blocks if len(b[1])], table


def unit_shapes(table: ModalTable) -> np.ndarray:
    """(k, n_nodes, 3) translations of each mode scaled to a largest |u| of 1."""
    u = table.shapes[:, :, :3]
    peak = np.linalg.norm(u, axis=2).max(axis=1)
    return u / np.where(peak > 0, peak, 1.0)[:, None, None]


def mode_names(table: ModalTable) -> list[str]:
    return [f"mode_{i + 1:02d}_{f:.3f}Hz" for i, f in enumerate(table.frequencies_hz)]


def write_modes_vtu(model: Model, table: ModalTable, path) -> Path:
    """Write the mesh and every mode shape to ``path`` (.vtu)."""
    import meshio

    path = Path(path)
    if path.suffix.lower() != ".vtu":
        raise InputError(f"mode file {str(path)!r}: must end in .vtu")
    blocks, _ = _cells(model)
    shapes = unit_shapes(table)
    point_data = {name: shapes[i] for i, name in enumerate(mode_names(table))}
    meshio.Mesh(
        model.nodes,
        [(k, c) for k, c, _ in blocks],
        point_data=point_data,
        cell_data={"part": [p for _, _, p in blocks]},
    ).write(path, binary=True)
    return path


def render_modes_png(
    model: Model, table: ModalTable, folder, amplitude_m: float | None = None, window_size=(1200, 700)
) -> list[Path]:
    """One PNG per mode (``mode_01.png``, ...): the deformed girder coloured by
    |u| over the undeformed outline. ``amplitude_m``: largest displacement
    drawn, m (default 6 % of the model's length)."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")  # no X: skip VTK's X attempt
    import pyvista as pv

    pv.OFF_SCREEN = True
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    blocks, _ = _cells(model)
    cells, types = [], []
    for kind, conn, _ in blocks:
        n = conn.shape[1]
        cells.append(np.hstack([np.full((len(conn), 1), n), conn]).ravel())
        types.append(np.full(len(conn), pv.CellType.QUAD if kind == "quad" else pv.CellType.LINE, np.uint8))
    grid = pv.UnstructuredGrid(np.concatenate(cells), np.concatenate(types), model.nodes)
    length = float(np.ptp(model.nodes[:, 0]))
    amp = 0.06 * length if amplitude_m is None else float(amplitude_m)
    shapes = unit_shapes(table)
    paths = []
    for i, (f, kind) in enumerate(zip(table.frequencies_hz, table.kinds)):
        deformed = grid.copy()
        deformed.points = model.nodes + amp * shapes[i]
        deformed["|u|"] = np.linalg.norm(shapes[i], axis=1)
        plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
        plotter.add_mesh(grid, style="wireframe", color="lightgray", opacity=0.25)
        plotter.add_mesh(
            deformed,
            scalars="|u|",
            cmap="viridis",
            show_edges=False,
            clim=(0.0, 1.0),
            scalar_bar_args={"title": "|u| (scaled)"},
        )
        plotter.add_text(f"mode {i + 1}: {f:.3f} Hz, {kind.label}", font_size=12)
        plotter.camera_position = "iso"
        plotter.camera.azimuth = 20.0
        plotter.camera.zoom(1.3)
        out = folder / f"mode_{i + 1:02d}.png"
        plotter.screenshot(str(out))
        plotter.close()
        paths.append(out)
    return paths
