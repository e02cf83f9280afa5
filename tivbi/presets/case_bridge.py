"""The finite-element bridge a case's ``[bridge]`` table asks for."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tivbi.case import BridgeCase
from tivbi.fem import Model
from tivbi.mesh import BoxGirder, read_mesh
from tivbi.presets.beam import beam_bridge, support_x_m
from tivbi.presets.bridges import bridge
from tivbi.presets.from_mesh import model_from_mesh


@dataclass(frozen=True, eq=False)
class CaseBridge:
    """A supported model and the x of its support lines (m, ascending)."""

    model: Model
    support_x_m: tuple[float, ...]


def case_bridge(spec: BridgeCase) -> CaseBridge:
    """Build the bridge of ``spec``: a box-girder preset, a beam, or a user's mesh file."""
    if spec.kind == "beam":
        model = beam_bridge(spec.spans_m, spec.ei_n_m2, spec.mass_kg_per_m, spec.element_m)
        edges = support_x_m(spec.spans_m)
    elif spec.kind == "mesh":
        mesh = read_mesh(spec.mesh_path)
        model = model_from_mesh(mesh)
        edges = np.sort([float(mesh.nodes[ids, 0].mean()) for ids in mesh.supports])
    else:
        model = bridge(spec.preset, h=spec.h_m, variant=spec.variant, **spec.overrides)
        edges = support_x_m(spec.overrides.get("spans", BoxGirder().spans))
    return CaseBridge(model, tuple(float(x) for x in edges))
