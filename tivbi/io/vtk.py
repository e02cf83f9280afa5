"""ParaView time series of a run: the bridge and the wheels, one pair of .vtu files per snapshot.

The files hold the UNDEFORMED geometry and the displacements as a point field, so
ParaView's *Warp By Vector* on ``displacement_m`` draws the deformed shape once
(with the magnification ``scale`` given in the .pvd comment and the .pvd.json).
:func:`write_series` writes, in ``folder``:

* ``NAME_0000.vtu``, ... the bridge mesh at each snapshot of ``result.snapshots``:
  shells as VTK_QUAD cells, beams and trusses as VTK_LINE cells, points at the
  undeformed node positions (m); point data ``displacement_m`` (ux, uy, uz, m);
  cell data ``part`` (integer codes, legend in the .pvd) and, at the element
  centres, the fields of :data:`CELL_FIELDS` (stresses in Pa, tension positive,
  :mod:`tivbi.fem.stress`; a field is zero on the cells it does not apply to).
* ``NAME_wheels_0000.vtu``, ... the wheels as VTK_VERTEX points on the undeformed
  deck surface (x, y, z_deck); point data ``displacement_m`` (0, 0, uz_deck), so the
  same Warp By Vector puts them on the deflected deck, ``contact_force_n`` (tyre
  force on the road, N, compression positive, static load included), ``wheel``
  (its index in the result's wheel arrays; names by axle in the .pvd.json) and
  ``in_contact`` (1 or 0). ``z_deck`` is the deck surface height under the wheel
  (wheels on the approach take the height of the nearest deck end), ``uz_deck``
  the deck's vertical displacement there (0 off the deck).
* ``NAME.pvd``: the collection ParaView opens, two datasets per time step
  (``part="0"`` the bridge, ``part="1"`` the wheels), ``timestep`` in s; a comment
  at its top gives the part codes and the magnification.
* ``NAME.pvd.json``: for scripts and ``tivbi show``: the part codes, the fields and
  their units, the wheel names, the magnification, the times, the file names and
  the total size in bytes.

Field values are float32 (7 significant digits; coordinates to about 2 um on a
30 m bridge), zlib-compressed: about 0.1 MB per frame at h = 1 m (see
:func:`write_series`). ``scale`` (dimensionless) is by default chosen so the
largest displacement of the series is drawn as ``AUTO_SCALE_FRACTION`` of the
model's largest dimension. Every file is written to a temporary name in
``folder`` and renamed into place; frames of an earlier series of the same name
that the new one does not list are deleted. (A kill midway can still leave the
old ``.pvd`` beside some new frames; ``tivbi run`` writes its whole run folder
aside and moves it into place, see :mod:`tivbi.io.run_folder`.)
"""

from __future__ import annotations

import json
import math
import numbers
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from tivbi import progress
from tivbi.errors import InputError
from tivbi.fem.stress import von_mises, web_shear
from tivbi.io.results import atomic_path
from tivbi.io.wheels import result_wheel_names
from tivbi.mesh import PARTS
from tivbi.vbi import DeckSurface

AUTO_SCALE_FRACTION = 0.03
FORMAT_VERSION = 2
#: bytes a frame takes per mesh node (float32, zlib): 0.11 MB at 2 212 nodes (h = 1 m),
#: 0.72 MB at 14 756 nodes (h = 0.25 m), measured on the paper girder
FRAME_BYTES_PER_NODE = 50
#: the size (MB) a run's default series is kept within (:func:`frames_within`)
DEFAULT_SERIES_MB = 200.0


def frames_within(model, frames: int, megabytes: float = DEFAULT_SERIES_MB) -> int:
    """The number of frames, at most ``frames`` and at least 1, whose series on
    ``model`` stays within ``megabytes`` MB (FRAME_BYTES_PER_NODE a node a frame):
    60 frames at h = 0.25 m (about 44 MB), 19 at h = 0.0625 m on the paper girder."""
    per_frame = FRAME_BYTES_PER_NODE * len(model.nodes)
    return max(1, min(int(frames), int(megabytes * 1e6 // per_frame)))


_TIME_RTOL = 1e-6  # a snapshot time matches a step of result.t_s within this fraction of a step
_FLOAT = np.float32

#: the bridge cell fields: name -> (what it is, unit, signed); stresses at the element centres
CELL_FIELDS = {
    "von_mises_top_pa": ("von Mises stress, shell top surface", "Pa", False),
    "von_mises_bottom_pa": ("von Mises stress, shell bottom surface", "Pa", False),
    "sigma_xx_top_pa": ("normal stress along x (span), shell top surface", "Pa", True),
    "sigma_xx_bottom_pa": ("normal stress along x (span), shell bottom surface", "Pa", True),
    "sigma_yy_top_pa": ("normal stress along y (across), shell top surface", "Pa", True),
    "sigma_yy_bottom_pa": ("normal stress along y (across), shell bottom surface", "Pa", True),
    "tau_web_mid_pa": ("web in-plane shear (horizontal-vertical), mid-surface; 0 on slabs", "Pa", True),
    "axial_force_n": ("beam and truss axial force, tension positive", "N", True),
}
#: the point fields of the bridge and the wheels: name -> (what it is, unit, signed)
POINT_FIELDS = {
    "displacement_m": ("displacement ux, uy, uz", "m", True),
    "contact_force_n": ("tyre force on the road, compression positive (wheels)", "N", True),
}


def write_series(result, model, folder, name: str = "bridge", scale: float | None = None) -> Path:
    """Write the snapshots of ``result`` on ``model`` as a ParaView series; returns the .pvd path.

    ``result``: a :class:`tivbi.vbi.Result` with snapshots (``output.snapshot_every > 0``);
    ``model``: the :class:`tivbi.fem.Model` it ran on (``tivbi.pipeline.bridge_of(case.bridge).model``);
    ``name``: file-name stem; ``scale``: the displacement magnification for drawing
    (dimensionless, >= 0; None: automatic, see the module doc); the files hold the
    undeformed geometry and the true displacements whatever the scale. A progress
    bar runs over the frames, and a line gives their number and size (MB).
    """
    if not result.snapshots:
        raise InputError(
            "result.snapshots is empty: run the case with output.snapshot_every > 0 "
            "(the number of time steps between full-field snapshots) to write a VTK series"
        )
    if not isinstance(name, str) or not name or Path(name).name != name or name in (".", ".."):
        raise InputError(f"name = {name!r}: must be a plain file-name stem (no folders)")
    times, fields = _snapshots(result, model)
    steps = _steps(result.t_s, times)
    if scale is None:
        scale = _auto_scale(model, fields)
    elif isinstance(scale, bool) or not isinstance(scale, numbers.Real) or not math.isfinite(scale) or scale < 0.0:
        raise InputError(f"scale = {scale!r}: must be a finite displacement magnification >= 0, or None (automatic)")
    scale = float(scale)
    cells, codes, part_names = _cells(model)
    deck = DeckSurface(model)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    width = max(4, len(str(len(times) - 1)))
    files, size = [], 0
    with progress.bar(len(times), f"writing {len(times)} ParaView frames", unit="frame") as bar:
        for k, (u, j) in enumerate(zip(fields, steps)):
            bridge_file = f"{name}_{k:0{width}d}.vtu"
            wheels_file = f"{name}_wheels_{k:0{width}d}.vtu"
            _write_bridge(folder / bridge_file, model, u, cells, codes)
            _write_wheels(folder / wheels_file, result, deck, u, j)
            files.append((bridge_file, wheels_file))
            size += (folder / bridge_file).stat().st_size + (folder / wheels_file).stat().st_size
            bar.update(1)
    legend = {"part_codes": dict(enumerate(part_names)), "datasets": {"0": "bridge", "1": "wheels"}, "scale": scale}
    side = {
        "format": "tivbi.vtk-series",
        "version": FORMAT_VERSION,
        "case": result.case.name,
        "method": result.method,
        **legend,
        "geometry": "undeformed; Warp By Vector on displacement_m with the scale factor 'scale' draws the deformation",
        "times_s": times,
        "files": files,
        "bytes": size,
        "wheel_names": result_wheel_names(result),
        "cell_data": {k: f"{what} ({unit})" for k, (what, unit, _) in CELL_FIELDS.items()},
        "point_data": {k: f"{what} ({unit})" for k, (what, unit, _) in POINT_FIELDS.items()},
    }
    pvd = folder / f"{name}.pvd"
    with atomic_path(pvd.with_name(pvd.name + ".json")) as tmp:
        tmp.write_text(json.dumps(side, indent=1) + "\n")
    _write_pvd(pvd, times, files, legend)
    _remove_stale_frames(folder, name, files)
    progress.note(f"{len(files)} ParaView frames ({folder.name}/{pvd.name}): {size / 1e6:.1f} MB")
    return pvd


def _remove_stale_frames(folder: Path, name: str, files) -> None:
    """Delete frames of an earlier series of ``name`` in ``folder`` that the new one does
    not list (an earlier run with more snapshots), so none is mistaken for this run's."""
    keep = {f for pair in files for f in pair}
    frame = re.compile(rf"^{re.escape(name)}_(wheels_)?\d+\.vtu$")
    for path in folder.iterdir():
        if frame.match(path.name) and path.name not in keep and path.is_file():
            path.unlink(missing_ok=True)


def _snapshots(result, model) -> tuple[list[float], list[np.ndarray]]:
    times, fields = [], []
    for k, (t, u) in enumerate(result.snapshots):
        u = np.asarray(u, dtype=float)
        if u.shape != (model.n_nodes, 6):
            raise InputError(
                f"result.snapshots[{k}]: displacement shape {u.shape}; the model has "
                f"{model.n_nodes} nodes, so it must be ({model.n_nodes}, 6) — is this the "
                "model the result ran on?"
            )
        times.append(float(t))
        fields.append(u)
    if np.any(np.diff(times) <= 0.0):
        raise InputError(f"result.snapshots: times {times} s must be strictly increasing")
    return times, fields


def _steps(t_s, times) -> np.ndarray:
    """Index in ``t_s`` of each snapshot time."""
    t_s = np.asarray(t_s, dtype=float)
    times = np.asarray(times, dtype=float)
    j = np.clip(np.searchsorted(t_s, times), 0, len(t_s) - 1)
    j = np.where((j > 0) & (np.abs(t_s[j - 1] - times) < np.abs(t_s[j] - times)), j - 1, j)
    step = (t_s[-1] - t_s[0]) / max(len(t_s) - 1, 1)
    bad = np.flatnonzero(np.abs(t_s[j] - times) > _TIME_RTOL * step)
    if len(bad):
        k = int(bad[0])
        raise InputError(
            f"result.snapshots[{k}]: time {times[k]!r} s is not one of result.t_s (nearest {t_s[j[k]]!r} s)"
        )
    return j


def _auto_scale(model, fields) -> float:
    extent = float(np.ptp(model.nodes, axis=0).max())
    peak = max(float(np.linalg.norm(u[:, :3], axis=1).max()) for u in fields)
    return AUTO_SCALE_FRACTION * extent / peak if peak > 0.0 else 1.0


def _cells(model):
    """meshio cell blocks, their part codes and the code table (PARTS first, then other tags sorted)."""
    lines = np.concatenate([model.beams.connectivity, model.trusses.connectivity]).reshape(-1, 2)
    tags = list(model.shells.tags) + list(model.beams.tags) + list(model.trusses.tags)
    if not tags:
        raise InputError("model: it has no shells, beams or trusses to draw")
    table = PARTS + tuple(sorted(set(tags) - set(PARTS)))
    code = np.array([table.index(tag) for tag in tags], dtype=np.int32)
    nq = len(model.shells)
    blocks = [("quad", model.shells.connectivity, code[:nq]), ("line", lines, code[nq:])]
    blocks = [b for b in blocks if len(b[1])]
    return [(kind, conn) for kind, conn, _ in blocks], [c for _, _, c in blocks], table


def cell_stresses(model, u) -> dict[str, np.ndarray]:
    """The :data:`CELL_FIELDS` of a displacement field u (n, 6), per cell in
    :func:`_cells`' order (shells, then beams, then trusses): stresses in Pa, forces in N."""
    n_lines = len(model.beams) + len(model.trusses)
    shells = {}
    if len(model.shells):
        for surface in ("top", "bottom"):
            s = model.shell_stress(u, surface)
            shells[f"von_mises_{surface}_pa"] = von_mises(s)
            shells[f"sigma_xx_{surface}_pa"] = s[:, 0, 0]
            shells[f"sigma_yy_{surface}_pa"] = s[:, 1, 1]
        shells["tau_web_mid_pa"] = web_shear(model, model.shell_stress(u, "mid"))
    out = {
        name: np.concatenate([shells.get(name, np.zeros(len(model.shells))), np.zeros(n_lines)])
        for name in CELL_FIELDS
        if name != "axial_force_n"
    }
    axial = np.zeros(n_lines)
    if len(model.beams):
        axial[: len(model.beams)] = model.beam_forces(u)[:, 1, 0]
    if len(model.trusses):
        axial[len(model.beams) :] = model.truss_forces(u)
    out["axial_force_n"] = np.concatenate([np.zeros(len(model.shells)), axial])
    return out


def _write_bridge(path: Path, model, u, cells, codes) -> None:
    import meshio

    split = np.cumsum([len(c) for _, c in cells])[:-1]
    cell_data = {"part": codes}
    cell_data.update({k: np.split(v.astype(_FLOAT), split) for k, v in cell_stresses(model, u).items()})
    mesh = meshio.Mesh(
        model.nodes.astype(_FLOAT), cells, point_data={"displacement_m": u[:, :3].astype(_FLOAT)}, cell_data=cell_data
    )
    with atomic_path(path) as tmp:
        mesh.write(tmp, file_format="vtu", binary=True, compression="zlib")


def _write_wheels(path: Path, result, deck, u, step) -> None:
    import meshio

    x = np.asarray(result.wheel_x_m[step], dtype=float)
    y = np.asarray(result.wheel_y_m, dtype=float)
    n = len(x)
    uz = deck.points(x, y).deflection(u.ravel())
    point_data = {
        "displacement_m": np.c_[np.zeros((n, 2)), uz].astype(_FLOAT),
        "contact_force_n": np.asarray(result.contact_forces_n[step], dtype=_FLOAT),
        "wheel": np.arange(n, dtype=np.int32),
        "in_contact": np.asarray(result.in_contact[step]).astype(np.int8),
    }
    points = np.c_[x, y, _deck_z(deck, x, y)].astype(_FLOAT)
    mesh = meshio.Mesh(points, [("vertex", np.arange(n).reshape(-1, 1))], point_data=point_data)
    with atomic_path(path) as tmp:
        mesh.write(tmp, file_format="vtu", binary=True, compression="zlib")


def _deck_z(deck, x, y) -> np.ndarray:
    """Deck surface height (m) at plan points, taken at the nearest point of the deck's plan box;
    where that is not on the deck, the height of the nearest deck node in plan."""
    nodes = deck.model.nodes
    pts = deck.points(np.clip(x, *deck.x_range_m), np.clip(y, *deck.y_range_m))
    on_uz = (pts.dofs % 6 == 2) & pts.on_deck[:, None]  # beams also weight rotations: keep the uz terms
    z = np.sum(np.where(on_uz, pts.weights * nodes[pts.dofs // 6, 2], 0.0), axis=1)
    off = ~pts.on_deck
    if off.any():
        ids = np.unique(deck.connectivity)
        d = np.hypot(nodes[ids, 0] - x[off, None], nodes[ids, 1] - y[off, None])
        z[off] = nodes[ids[np.argmin(d, axis=1)], 2]
    return z


def _write_pvd(path: Path, times, files, legend) -> None:
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    codes = ", ".join(f"{c} = {n}" for c, n in legend["part_codes"].items())
    note = (
        f' tivbi series: part="0" bridge mesh, part="1" wheels. Bridge cell data \'part\' codes: {codes}. '
        "Geometry undeformed: apply Warp By Vector on displacement_m with scale factor "
        f"{legend['scale']:.6g} to draw the displacements magnified x {legend['scale']:.6g}. "
    )
    root.append(ET.Comment(note.replace("--", "- -")))
    coll = ET.SubElement(root, "Collection")
    for t, (bridge_file, wheels_file) in zip(times, files):
        for part, file in (("0", bridge_file), ("1", wheels_file)):
            ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part=part, file=file)
    ET.indent(root)
    with atomic_path(path) as tmp:
        ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
