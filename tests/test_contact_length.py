"""A tyre's contact length: the deck rows averaged over it (tivbi.vbi.deck.patch_points)
against exact integrals of the deck interpolation, and what it does to the loads."""

import numpy as np
import pytest

from tivbi import presets
from tivbi.errors import InputError
from tivbi.fem import Model, ShellSection
from tivbi.presets.beam import beam_bridge
from tivbi.vbi import DeckSurface

LENGTH_M = 0.2


def _plate_deck(nx=12, ny=3, size_m=(3.0, 0.9)):
    """A flat deck of nx x ny quads over size_m (m), nodes graded along x."""
    xs = np.cumsum(np.r_[0.0, np.linspace(1.0, 2.0, nx)])
    xs *= size_m[0] / xs[-1]
    ys = np.linspace(0.0, size_m[1], ny + 1)
    nodes = np.array([[x, y, 0.0] for y in ys for x in xs])
    k = lambda i, j: j * (nx + 1) + i  # noqa: E731
    quads = [[k(i, j), k(i + 1, j), k(i + 1, j + 1), k(i, j + 1)] for j in range(ny) for i in range(nx)]
    m = Model(nodes)
    m.add_shells(np.array(quads), ShellSection(E=2e11, nu=0.3, t=0.2, rho=7850.0), tag="top")
    return m, xs


def _exact_mean_of_interpolant(xs_nodes, values, lo, hi):
    """Mean over [lo, hi] of the piecewise-linear interpolant through (xs_nodes, values):
    the trapezoid rule on a grid holding every breakpoint is exact."""
    grid = np.unique(np.r_[lo, hi, xs_nodes[(xs_nodes > lo) & (xs_nodes < hi)]])
    return np.trapezoid(np.interp(grid, xs_nodes, values), grid) / (hi - lo)


def test_shell_patch_mean_equals_exact_integral_of_the_bilinear_interpolant_to_1e_12():
    model, xs = _plate_deck()
    deck = DeckSurface(model)
    u = np.zeros((model.n_nodes, 6))
    u[:, 2] = np.sin(3.0 * model.nodes[:, 0]) + 0.5 * model.nodes[:, 1]  # varies in x and y
    x = np.linspace(0.15, 2.85, 541)  # many windows straddle one or two edges
    y = 0.37
    got = deck.patch_points(x, y, LENGTH_M).deflection(u.ravel())
    line = np.sin(3.0 * xs) + 0.5 * y  # bilinear in y is linear: exact on the line
    want = [_exact_mean_of_interpolant(xs, line, a - LENGTH_M / 2, a + LENGTH_M / 2) for a in x]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())


def test_beam_patch_mean_of_a_cubic_field_equals_its_exact_mean_to_1e_12():
    model = beam_bridge([10.0], 1e9, 1e3, 1.0)
    deck = DeckSurface(model)
    u = np.zeros((model.n_nodes, 6))
    xn = model.nodes[:, 0]
    u[:, 2], u[:, 4] = xn**3, -3.0 * xn**2  # Hermite interpolation of x^3 is exact (ry = -dw/dx)
    x = np.linspace(0.35, 9.65, 94)  # windows on the deck
    lo, hi = x - 0.35, x + 0.35
    got = deck.patch_points(x, 0.0, 0.7).deflection(u.ravel())
    np.testing.assert_allclose(got, (hi**4 - lo**4) / (4 * 0.7), rtol=1e-12)


def test_patch_weights_sum_to_the_share_of_the_length_on_the_deck_to_1e_12():
    model, xs = _plate_deck()
    deck = DeckSurface(model)
    x = np.array([-0.2, -0.05, 0.0, 0.08, 1.5, 2.95, 3.1])
    p = deck.patch_points(x, 0.45, LENGTH_M)
    on = np.clip((np.minimum(x + 0.1, 3.0) - np.maximum(x - 0.1, 0.0)) / LENGTH_M, 0.0, 1.0)
    np.testing.assert_allclose(p.weights.sum(axis=-1), on, rtol=0, atol=1e-12)
    assert p.on_deck.tolist() == [False, False, True, True, True, True, False]  # the centre's
    # the mean slope of a field linear in x is its slope
    u = np.zeros((model.n_nodes, 6))
    u[:, 2] = 2.5 * model.nodes[:, 0]
    slope = np.einsum("mk,mk->m", p.slopes, u.ravel()[p.dofs])
    np.testing.assert_allclose(slope[2:6], 2.5 * on[2:6], rtol=1e-12)


def test_zero_length_rows_equal_the_point_rows_exactly():
    model, _ = _plate_deck()
    deck = DeckSurface(model)
    x = np.linspace(0.1, 2.9, 50)
    a, b = deck.points(x, 0.3), deck.patch_points(x, 0.3, 0.0)
    for name in ("dofs", "weights", "slopes", "on_deck"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_nodal_load_share_has_slope_jumps_of_1_over_h_for_a_point_and_none_over_a_length():
    """A point load's share on a node is a hat in x: its slope jumps by 1/h at the
    edges (the kinks that excite the mesh's highest modes). Spread over a length b it
    is C1: its slope changes by at most 4 ds / (b h) over two samples ds apart. The node
    sits on the line y = 0.3 m, between elements h1 and h2 long."""
    model, xs = _plate_deck(nx=6)
    deck = DeckSurface(model)
    node = int(np.argmin(np.abs(model.nodes[:, 0] - xs[3]) + np.abs(model.nodes[:, 1] - 0.3)))
    h1, h2 = xs[3] - xs[2], xs[4] - xs[3]
    ds = 1e-3
    x = np.arange(xs[1], xs[5], ds)
    for length, bound in ((0.0, None), (LENGTH_M, 4.0 * ds / (LENGTH_M * min(np.diff(xs))))):
        p = deck.patch_points(x, 0.3, length)
        share = np.where(p.dofs == 6 * node + 2, p.weights, 0.0).sum(axis=-1)
        slope = np.diff(share) / ds
        jump = np.abs(slope[2:] - slope[:-2])  # a kink between samples shows in full
        if bound is None:
            assert jump.max() == pytest.approx(1.0 / h1 + 1.0 / h2, rel=1e-6)  # at the node's peak
        else:
            assert jump.max() < bound * 1.01


@pytest.mark.parametrize("field", ["contact_length_m", "contact_width_m"])
def test_a_negative_contact_length_or_width_is_an_error_naming_the_field(field):
    with pytest.raises(InputError, match=rf"vehicles.{field}.*-0.1"):
        presets.case("paper", **{field: -0.1})


@pytest.mark.parametrize("field", ["contact_length_m", "contact_width_m"])
def test_a_contact_patch_longer_than_a_metre_is_an_error_naming_the_field_and_the_bound(field):
    """Truck tyre footprints are 0.15-0.4 m: a patch of tens of metres is an input error, not a run."""
    presets.case("paper", **{field: 1.0})  # the bound itself is accepted
    with pytest.raises(InputError, match=rf"vehicles.{field} = 50.*<= 1"):
        presets.case("paper", **{field: 50.0})


def test_shell_patch_with_a_width_equals_the_exact_mean_over_the_rectangle_to_1e_12():
    """Separable nodal values f(x) g(y) on a grid: the bilinear interpolant is the
    product of the two piecewise-linear ones, so its mean over a rectangle is the
    product of the two means."""
    model, xs = _plate_deck(nx=12, ny=9)
    ys = np.linspace(0.0, 0.9, 10)
    deck = DeckSurface(model)
    u = np.zeros((model.n_nodes, 6))
    f, g = np.sin(3.0 * model.nodes[:, 0]), 1.0 + np.cos(4.0 * model.nodes[:, 1])
    u[:, 2] = f * g
    x = np.linspace(0.3, 2.7, 37)
    y, width = 0.41, 0.35  # the patch spans several node lines across
    got = deck.patch_points(x, y, LENGTH_M, width).deflection(u.ravel())
    across = _exact_mean_of_interpolant(ys, 1.0 + np.cos(4.0 * ys), y - width / 2, y + width / 2)
    along = [_exact_mean_of_interpolant(xs, np.sin(3.0 * xs), a - LENGTH_M / 2, a + LENGTH_M / 2) for a in x]
    np.testing.assert_allclose(got, np.array(along) * across, rtol=0, atol=1e-12)
    p = deck.patch_points(x, y, LENGTH_M, width)
    np.testing.assert_allclose(p.weights.sum(axis=-1), 1.0, rtol=1e-12)


def test_a_width_on_a_beam_deck_changes_nothing():
    model = beam_bridge([10.0], 1e9, 1e3, 1.0)
    deck = DeckSurface(model)
    x = np.linspace(0.5, 9.5, 19)
    a, b = deck.patch_points(x, 0.0, 0.4), deck.patch_points(x, 0.0, 0.4, 0.6)
    u = np.random.default_rng(1).standard_normal(6 * model.n_nodes)
    np.testing.assert_allclose(a.deflection(u), b.deflection(u), rtol=1e-13)
