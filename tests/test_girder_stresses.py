"""The paper girder under the Table 4 truck's static wheel loads at mid-span:
shell stresses against beam theory with the section's own properties."""

import numpy as np
import pytest

from tivbi.mesh import beam_properties
from tivbi.pipeline import bridge_of
from tivbi.presets import case, paper_girder
from tivbi.vehicles import load_vehicle

SPAN = 30.0


def _static_truck(variant):
    c = case("paper", h=0.5, variant=variant)
    bridge = bridge_of(c.bridge)
    model, deck = bridge.model, bridge.deck
    truck = load_vehicle("truck-3d-table4")
    x = SPAN / 2 + truck.wheel_x_m - np.mean(truck.wheel_x_m)
    pts = deck.points(x, truck.wheel_y_m)
    f = np.zeros(6 * model.n_nodes)
    np.add.at(f, pts.dofs.ravel(), -(pts.weights * truck.static_wheel_loads_n[:, None]).ravel())
    u = model.solve_static(f.reshape(-1, 6))
    return model, u, x, truck.static_wheel_loads_n, paper_girder(variant)


def _moment(x_loads, p, x):
    return float(np.sum(np.where(x_loads <= x, p * x_loads * (SPAN - x), p * x * (SPAN - x_loads)) / SPAN))


def _column(model, tag, x):
    tags = np.asarray(model.shells.tags, dtype=object)
    ids = np.flatnonzero(tags == tag)
    xc = model.nodes[model.shells.connectivity[ids]].mean(axis=1)[:, 0]
    near = xc[np.argmin(np.abs(xc - x))]
    return ids[np.abs(xc - near) < 1e-6], float(near)


@pytest.mark.parametrize("variant", ["corrugated", "flat-web"])
def test_bottom_slab_mean_sxx_at_midspan_within_5pc_of_beam_theory(variant):
    model, u, xl, p, girder = _static_truck(variant)
    ids, xc = _column(model, "bottom", SPAN / 2 + 0.6)  # between the axles, off the diaphragm
    s = model.shell_stress(u, "mid")[ids, 0, 0]
    xyz = model.nodes[model.shells.connectivity[ids]]
    area = 0.5 * np.linalg.norm(np.cross(xyz[:, 2] - xyz[:, 0], xyz[:, 3] - xyz[:, 1]), axis=1)
    mean = float(np.sum(s * area) / np.sum(area))
    props = beam_properties(girder)
    beam = (
        _moment(xl, p, xc) * (props.z_centroid + girder.slab_spacing) / props.I * girder.bottom_material.E / props.E_ref
    )  # tension in the bottom slab: M (z_c - z_b) / I
    assert mean == pytest.approx(beam, rel=0.05)


@pytest.mark.parametrize("variant", ["corrugated", "flat-web"])
def test_web_shear_near_a_support_within_10pc_of_v_over_hw_tw(variant):
    model, u, xl, p, girder = _static_truck(variant)
    ids, xc = _column(model, "web", 5.0)
    s = model.shell_stress(u, "mid")
    frames = model.shell_resultants(u).frames[ids]
    sig = s[ids]
    normal = frames[:, 2]
    a1 = np.cross(normal, [0.0, 0.0, 1.0])
    a1 /= np.linalg.norm(a1, axis=1)[:, None]
    a2 = np.cross(normal, a1)
    tau = np.abs(np.einsum("ei,eij,ej->e", a1, sig, a2))
    shear = float(np.sum(p * (SPAN - xl)) / SPAN)  # the reaction at x = 0: the shear between it and the loads
    # each web carries half; V / (h_w t_w) with h_w the web's height (its slant length times cos of the slope:
    # the vertical part of the web's shear force)
    expected = 0.5 * shear / (girder.slab_spacing * girder.web_thickness)
    assert float(np.mean(tau)) == pytest.approx(expected, rel=0.10)
