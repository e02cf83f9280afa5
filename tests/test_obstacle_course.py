"""Shell obstacle course (MacNeal & Harder 1985; Belytschko et al. 1985).

References: docs/references.md. Each test prints computed /
reference and records it as a junit property ``ratio``.  The problem set-ups
(meshes, symmetry supports, loads) are in ``shell_problems.py``.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import shell_problems as sp


@cache
def _solve(builder: str, *args):
    p = getattr(sp, builder)(*args)
    m = sp.make_model(p)
    u = np.asarray(m.solve_static(p.loads))
    assert u.shape == (p.n_nodes, 6)
    assert np.all(np.isfinite(u))
    # supported DOFs stay (numerically) at zero
    assert np.abs(u[p.fixed_mask()]).max() <= 1e-9 * np.abs(u).max()
    value = p.measure(u)
    return value, value / p.reference, p.reference, u


def _report(record_property, label, value, ratio, ref):
    print(f"\n[obstacle] {label}: computed {value:.6g}, reference {ref:.6g}, ratio {ratio:.5f}")
    record_property("ratio", f"{ratio:.6f}")
    record_property("computed", f"{value:.6g}")


# ----------------------------------------------------------- problem set-up checks
# (pure NumPy; they guard the builders the element tests rely on)


@pytest.mark.parametrize("distort", [0.0, 0.3])
def test_scordelis_lo_self_weight_total_is_90_times_area_within_0p1pct(distort):
    p = sp.scordelis_lo(16, distort)
    total = p.loads[:, 2].sum()
    exact_area = 25.0 * 25.0 * np.deg2rad(40.0)  # quarter-model surface
    assert np.allclose(p.loads[:, [0, 1, 3, 4, 5]], 0.0)
    # consistent loads add up to 90 x facet area exactly, facets ~ the true surface
    assert total == pytest.approx(-90.0 * sp.quad_areas(p.nodes, p.quads).sum(), rel=1e-13)
    assert total == pytest.approx(-90.0 * exact_area, rel=1e-3)


def test_scordelis_lo_distorted_mesh_moves_interior_nodes_up_to_30pct_and_stays_valid():
    n = 16
    p0, p1 = sp.scordelis_lo(n), sp.scordelis_lo(n, 0.3)
    R = 25.0
    # nodes stay on the cylinder
    assert np.allclose(np.hypot(p1.nodes[:, 1], p1.nodes[:, 2]), R, rtol=1e-14)
    d = np.abs(p1.nodes - p0.nodes)
    hx, hs = 25.0 / n, R * np.deg2rad(40.0) / n
    assert d[:, 0].max() <= 0.3 * hx + 1e-12
    assert d[:, 0].max() >= 0.25 * hx  # the distortion is real
    assert np.hypot(d[:, 1], d[:, 2]).max() <= 0.3 * hs * 1.001
    centroid = p1.nodes[p1.quads].mean(axis=1)
    normal = centroid * np.array([0.0, 1.0, 1.0])
    assert sp.quad_jacobian_dets(p1.nodes, p1.quads, normal).min() > 0.0
    # boundary (and so the measured node) untouched
    s, t, _, i, j = sp.grid(n, n)
    boundary = (i == 0) | (i == n) | (j == 0) | (j == n)
    assert np.array_equal(p1.nodes[boundary], p0.nodes[boundary])


# ---------------------------------------------------------------- obstacle course


def test_scordelis_lo_16x16_within_3pct_of_0p3024(record_property):
    value, ratio, ref, _ = _solve("scordelis_lo", 16)
    _report(record_property, "Scordelis-Lo 16x16 (aim 0.3 %)", value, ratio, ref)
    assert abs(ratio - 1.0) <= 0.03


def test_scordelis_lo_distorted_16x16_within_5pct_of_0p3024(record_property):
    value, ratio, ref, _ = _solve("scordelis_lo", 16, 0.3)
    _report(record_property, "Scordelis-Lo distorted 16x16 (aim 0.5 %)", value, ratio, ref)
    assert abs(ratio - 1.0) <= 0.05


def test_pinched_hemisphere_16x16_within_3pct_of_0p094(record_property):
    value, ratio, ref, u = _solve("pinched_hemisphere", 16)
    _report(record_property, "pinched hemisphere 16x16", value, ratio, ref)
    assert abs(ratio - 1.0) <= 0.03
    # the inward-loaded point moves inward by the same amount (symmetry of the
    # quarter model under a 90 deg turn with load reversal), to 1e-6
    b = sp.pinched_hemisphere(16).meta["second_load_node"]
    assert -u[b, 1] == pytest.approx(value, rel=1e-6)


@pytest.mark.parametrize("nx,ny", [(12, 2), (24, 4)], ids=["12x2", "24x4"])
@pytest.mark.parametrize(
    "load,ref", [("in-plane", 5.424e-3), ("out-of-plane", 1.754e-3)], ids=["in-plane_5p424e-3", "out-of-plane_1p754e-3"]
)
def test_twisted_beam_tip_displacement_along_load_within_3pct(record_property, nx, ny, load, ref):
    value, ratio, pref, _ = _solve("twisted_beam", nx, ny, load)
    assert pref == ref
    _report(record_property, f"twisted beam {nx}x{ny} {load} (aim 0.1 %)", value, ratio, ref)
    assert abs(ratio - 1.0) <= 0.03


def test_pinched_cylinder_32x32_within_5pct_of_1p8249e_5(record_property):
    value, ratio, ref, _ = _solve("pinched_cylinder", 32)
    _report(record_property, "pinched cylinder 32x32 (aim 1.1 %)", value, ratio, ref)
    assert abs(ratio - 1.0) <= 0.05


def test_pinched_cylinder_converges_monotonically_8_16_32(record_property):
    ratios = [_solve("pinched_cylinder", n)[1] for n in (8, 16, 32)]
    print("\n[obstacle] pinched cylinder ratios 8x8, 16x16, 32x32: " + ", ".join(f"{r:.5f}" for r in ratios))
    record_property("ratios", ",".join(f"{r:.6f}" for r in ratios))
    errors = [abs(1.0 - r) for r in ratios]
    steps = np.diff(ratios)
    assert np.all(steps > 0) or np.all(steps < 0)  # monotone sequence
    assert errors[0] > errors[1] > errors[2]  # ... towards the reference
    assert errors[2] <= 0.05
