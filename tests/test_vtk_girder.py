"""ParaView frames of the box girder (h = 1 m, a static load's field): undeformed geometry
with a displacement field, stress fields named with units that equal the model's stress
recovery and the monitoring points' values (web shear included), float32 frames of a
bounded size, progress while writing; and `tivbi show` pictures of them."""

import json
from types import SimpleNamespace

import meshio
import numpy as np
import pytest
from PIL import Image

from tivbi import progress
from tivbi.case import StressCase
from tivbi.errors import InputError
from tivbi.fem.stress import von_mises
from tivbi.io import show
from tivbi.io.vtk import CELL_FIELDS, DEFAULT_SERIES_MB, FRAME_BYTES_PER_NODE, frames_within, write_series
from tivbi.vbi.monitors import monitor_rows, monitor_values

#: the wheels' plan positions (m): two axles on the deck, one wheel on the approach
WHEEL_X_M = np.array([11.0, 11.0, 15.0, 15.0, -2.0])
WHEEL_Y_M = np.array([0.9, -0.9, 0.9, -0.9, 0.0])


@pytest.fixture(scope="module")
def girder(girder_under_load):
    """The paper girder at h = 1 m, the static field of 200 kN on the top slab at x = 12 m."""
    return girder_under_load


def static_result(u, frames=2):
    """A result of ``frames`` snapshots k u / frames (k = 1..frames), wheels standing still."""
    n = len(WHEEL_X_M)
    t = np.linspace(0.0, 0.1 * frames, frames + 1)
    return SimpleNamespace(
        case=SimpleNamespace(name="static"),
        method="static",
        t_s=t,
        snapshots=[(float(t[k]), k / frames * u) for k in range(1, frames + 1)],
        wheel_x_m=np.tile(WHEEL_X_M, (frames + 1, 1)),
        wheel_y_m=WHEEL_Y_M,
        contact_forces_n=np.full((frames + 1, n), 5.0e4),
        in_contact=np.ones((frames + 1, n), dtype=bool),
    )


@pytest.fixture(scope="module")
def series(girder, tmp_path_factory):
    """A run folder with a two-frame series of the girder's static field."""
    m, u = girder
    folder = tmp_path_factory.mktemp("run")
    pvd = write_series(static_result(u), m, folder / "vtk")
    return folder, pvd


def frame(pvd, k=-1, wheels=False):
    side = json.loads(pvd.with_name(pvd.name + ".json").read_text())
    return meshio.read(pvd.parent / side["files"][k][int(wheels)]), side


def test_frames_hold_the_undeformed_mesh_and_the_displacements_for_one_warp(girder, series):
    m, u = girder
    mesh, side = frame(series[1])
    np.testing.assert_allclose(mesh.points, m.nodes, rtol=0, atol=1e-5)  # not deformed (old: nodes + 447 u)
    np.testing.assert_allclose(mesh.point_data["displacement_m"], u[:, :3], rtol=0, atol=1e-6 * np.abs(u).max())
    scale = side["scale"]
    warped = mesh.points + scale * mesh.point_data["displacement_m"]
    peak = np.linalg.norm(warped - m.nodes, axis=1).max()
    assert peak == pytest.approx(0.03 * 30.0, rel=1e-5)  # Warp By Vector x scale: 3 % of the span, drawn once
    assert f"Warp By Vector on displacement_m with scale factor {scale:.6g}" in series[1].read_text()
    wheels, _ = frame(series[1], wheels=True)
    assert np.all(wheels.points[:, 2] == pytest.approx(0.0, abs=1e-6))  # the top slab's undeformed height
    uz = wheels.point_data["displacement_m"][:, 2]
    assert np.all(uz[:4] < 0.0) and uz[4] == 0.0  # on the deck: the deck's deflection; on the approach: none


def test_stress_fields_are_named_with_units_and_equal_the_stress_recovery_and_the_monitors(girder, series):
    m, u = girder
    mesh, side = frame(series[1])
    quads = dict(zip(mesh.cell_data, (v[0] for v in mesh.cell_data.values())))
    assert set(mesh.cell_data) == {"part", *CELL_FIELDS}
    assert all(name.endswith(("_pa", "_n")) for name in CELL_FIELDS)
    assert side["cell_data"]["tau_web_mid_pa"].endswith("(Pa)")
    bottom, top = m.shell_stress(u, "bottom"), m.shell_stress(u, "top")
    scale = np.abs(bottom).max()
    np.testing.assert_allclose(quads["sigma_xx_bottom_pa"], bottom[:, 0, 0], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(quads["sigma_yy_top_pa"], top[:, 1, 1], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(quads["von_mises_top_pa"], von_mises(top), rtol=0, atol=1e-6 * scale)
    specs = (
        StressCase(name="tau", x_m=1.0, y_m=3.2, z_m=-1.0, part="web", surface="mid", component="tau_web"),
        StressCase(name="sxx", x_m=15.0, y_m=0.0, part="bottom", surface="bottom", component="sxx"),
    )
    monitors, rows = monitor_rows(m, specs)
    tau, sxx = monitor_values(monitors, rows.evaluate(u))
    assert abs(tau) > 1e4  # a web shear of tens of kPa near the support
    assert quads["tau_web_mid_pa"][monitors[0].element] == pytest.approx(tau, rel=1e-5)
    assert quads["sigma_xx_bottom_pa"][monitors[1].element] == pytest.approx(sxx, rel=1e-5)
    slabs = np.isin(np.asarray(m.shells.tags), ["top", "bottom"])
    assert np.all(quads["tau_web_mid_pa"][slabs] == 0.0) and np.abs(quads["tau_web_mid_pa"][~slabs]).max() > 0.0


def test_frames_are_float32_and_a_tenth_of_a_megabyte_at_h_1(girder, series):
    m, _ = girder
    mesh, side = frame(series[1])
    assert mesh.points.dtype == np.float32 and mesh.point_data["displacement_m"].dtype == np.float32
    assert all(v[0].dtype == np.float32 for k, v in mesh.cell_data.items() if k != "part")
    files = [series[1].parent / f for pair in side["files"] for f in pair]
    assert side["bytes"] == sum(f.stat().st_size for f in files)
    per_frame = side["bytes"] / len(side["files"])
    # 2 212 nodes, 2 230 cells: 0.38 MB a frame in float64 with deformed points and rotations
    assert per_frame < 0.16e6
    # the default frame count's size rule (FRAME_BYTES_PER_NODE) holds within 30 % of what is written
    assert per_frame == pytest.approx(FRAME_BYTES_PER_NODE * len(m.nodes), rel=0.3)


def test_default_frames_keep_the_series_within_its_size_bound_and_never_below_one():
    def of(nodes):
        return SimpleNamespace(nodes=np.zeros((nodes, 3)))

    assert frames_within(of(14_756), 60) == 60  # the paper girder at h = 0.25 m: 44 MB
    assert frames_within(of(210_000), 60) == int(DEFAULT_SERIES_MB * 1e6 // (FRAME_BYTES_PER_NODE * 210_000))
    assert FRAME_BYTES_PER_NODE * 210_000 * frames_within(of(210_000), 60) <= DEFAULT_SERIES_MB * 1e6
    assert frames_within(of(10**9), 60) == 1


def test_writing_frames_reports_progress_and_the_size(girder, tmp_path, capsys):
    m, u = girder
    progress.enable()
    try:
        write_series(static_result(u, frames=3), m, tmp_path)
    finally:
        progress.enable(False)
    err = capsys.readouterr().err
    size = sum(p.stat().st_size for p in tmp_path.glob("*.vtu")) / 1e6
    assert "writing 3 ParaView frames" in err
    assert f"3 ParaView frames ({tmp_path.name}/bridge.pvd): {size:.1f} MB" in err


# ---- tivbi show --------------------------------------------------------------------------------------------


def drawn(image) -> np.ndarray:
    """Pixels that are not the white background."""
    a = np.asarray(image.convert("RGB")).astype(int)
    return np.abs(a - 255).sum(axis=2) > 30


def test_show_fills_the_picture_with_the_bridge_and_states_magnification_and_mpa(series):
    folder, pvd = series
    (png,) = show.render(folder, field="sigma_xx_bottom_pa")
    image = Image.open(png)
    assert image.size == show.WINDOW
    assert drawn(image).mean() > 0.4  # the old framing drew the bridge on a sixth of the picture
    side = json.loads(pvd.with_name(pvd.name + ".json").read_text())
    text = show.title(side, show.colouring("sigma_xx_bottom_pa", [np.array([-2e6, 1e6])]), 0.2, 2.0)
    assert f"displacements drawn x {side['scale']:.4g}" in text and "MPa" in text


def test_show_colours_signed_fields_symmetric_about_zero_in_mpa(girder):
    m, u = girder
    sxx = m.shell_stress(u, "bottom")[:, 0, 0]
    signed = show.colouring("sigma_xx_bottom_pa", [sxx, 0.5 * sxx])
    peak = 1e-6 * np.abs(sxx).max()
    assert signed.clim == pytest.approx((-peak, peak), rel=1e-12) and signed.signed and signed.cmap == "RdBu_r"
    assert signed.unit == "MPa" and "normal stress along x" in signed.label
    unsigned = show.colouring("von_mises_top_pa", [von_mises(m.shell_stress(u, "top"))])
    assert unsigned.clim[0] == 0.0 and not unsigned.signed and unsigned.cmap == "viridis"
    moved = show.colouring("displacement_m", [u[:, :3]])
    assert moved.unit == "mm" and moved.clim == pytest.approx((0.0, 1e3 * np.linalg.norm(u[:, :3], axis=1).max()))
    assert not moved.signed and moved.label == "magnitude of displacement ux, uy, uz"  # a vector by its length


def test_show_draws_the_wheels(series):
    folder, _ = series
    files, side = show.series_frames(folder)
    bridge_frame, wheels = show.load_frame(files[-1], "von_mises_top_pa", side["scale"])
    colour = show.colouring("von_mises_top_pa", [bridge_frame["von_mises_top_pa"]])
    with_wheels = show.picture(bridge_frame, wheels, colour, "t")
    away = wheels.translate((0.0, 0.0, 1e4))  # out of the views: the same picture without the wheels
    without = show.picture(bridge_frame, away, colour, "t")
    black = [(np.asarray(i)[..., :3].max(axis=2) < 40).sum() for i in (with_wheels, without)]
    assert black[0] - black[1] > 500  # five balls of 0.36 m on a 30 m bridge drawn 1 600 px wide


def test_show_refuses_an_unknown_field_and_an_old_series(series, tmp_path):
    folder, pvd = series
    with pytest.raises(InputError, match=r"--field = 'sxx_top_pa'.*accepted:.*sigma_xx_top_pa"):
        show.render(folder, field="sxx_top_pa")
    old = tmp_path / "old" / "vtk"
    old.mkdir(parents=True)
    side = json.loads(pvd.with_name(pvd.name + ".json").read_text())
    (old / "bridge.pvd.json").write_text(json.dumps(dict(side, version=1)))
    with pytest.raises(InputError, match="version 1.*run `tivbi run` again"):
        show.render(tmp_path / "old")
