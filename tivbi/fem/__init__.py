"""Finite elements: 4-node shells, 2-node beams and trusses (Taichi kernels),
assembly, matrix-free operators, supports and solvers."""

from tivbi.errors import SingularModelError
from tivbi.fem.free_system import FreeSystem
from tivbi.fem.model import ElementSet, Model
from tivbi.fem.supports import DOF_NAMES
from tivbi.sections import BeamSection, ShellSection, TrussSection

__all__ = [
    "Model",
    "FreeSystem",
    "ElementSet",
    "ShellSection",
    "BeamSection",
    "TrussSection",
    "SingularModelError",
    "DOF_NAMES",
]
