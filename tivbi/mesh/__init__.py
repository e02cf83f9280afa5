"""Parametric box-girder geometry, quad meshes, mesh checks and mesh files.

>>> from tivbi.mesh import BoxGirder, mesh_box_girder, check_mesh, write_mesh
>>> mesh = mesh_box_girder(BoxGirder.variant("corrugated"), h=0.5)
>>> quality = check_mesh(mesh)          # raises MeshError naming bad elements
>>> write_mesh(mesh, "bridge.vtu")      # + bridge.vtu.json (tags, sections, supports)
"""

from tivbi.mesh.box_girder import (
    CONCRETE_C50,
    JUNCTIONS,
    PRESTRESSING_STEEL,
    STEEL_Q345,
    VARIANTS,
    BoxGirder,
    Corrugation,
    Material,
    Tendon,
    draped_tendons,
    mesh_box_girder,
)
from tivbi.mesh.checks import MeshError, MeshQuality, check_mesh
from tivbi.mesh.core import PARTS, BeamSpec, Mesh, ShellSpec, TrussSpec
from tivbi.mesh.io import read_mesh, sidecar_path, write_mesh
from tivbi.mesh.section import (
    BeamProperties,
    beam_properties,
    timoshenko_frequencies_hz,
    timoshenko_midspan_deflection,
)

__all__ = [
    "PARTS",
    "Mesh",
    "ShellSpec",
    "TrussSpec",
    "BeamSpec",
    "MeshError",
    "MeshQuality",
    "check_mesh",
    "VARIANTS",
    "JUNCTIONS",
    "BoxGirder",
    "Corrugation",
    "Material",
    "Tendon",
    "CONCRETE_C50",
    "STEEL_Q345",
    "PRESTRESSING_STEEL",
    "draped_tendons",
    "mesh_box_girder",
    "read_mesh",
    "write_mesh",
    "sidecar_path",
    "BeamProperties",
    "beam_properties",
    "timoshenko_frequencies_hz",
    "timoshenko_midspan_deflection",
]
