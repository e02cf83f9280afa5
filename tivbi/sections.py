"""Cross-section and material data of the elements (SI units): plain data, shared
by the mesh (sections per element) and the finite elements."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from tivbi import validate
from tivbi.errors import InputError


def _check_positive(obj, names, allow_zero=()):
    for name in names:
        validate.number(f"{type(obj).__name__}.{name}", getattr(obj, name), minimum=0.0, strict=name not in allow_zero)


@dataclass(frozen=True)
class ShellSection:
    """Homogeneous isotropic shell: Young's modulus ``E`` (Pa), Poisson's ratio
    ``nu``, thickness ``t`` (m), density ``rho`` (kg/m^3)."""

    E: float
    nu: float
    t: float
    rho: float
    kind: ClassVar[str] = "shell"

    def __post_init__(self):
        _check_positive(self, ("E", "t"))
        _check_positive(self, ("rho",), allow_zero=("rho",))
        if not (isinstance(self.nu, (int, float)) and -1.0 < self.nu < 0.5):
            raise InputError(f"ShellSection.nu = {self.nu!r}: must lie in (-1, 0.5)")

    @property
    def G(self) -> float:
        """Shear modulus, Pa."""
        return self.E / (2.0 * (1.0 + self.nu))


@dataclass(frozen=True)
class BeamSection:
    """Euler-Bernoulli 3D beam: ``E``, ``G`` (Pa); area ``A`` (m^2); second moments
    ``Iy`` (bending about the local y axis, i.e. deflection along the local z = the
    ``up`` direction) and ``Iz`` (deflection along local y), torsion constant ``J``
    (m^4); density ``rho`` (kg/m^3)."""

    E: float
    G: float
    A: float
    Iy: float
    Iz: float
    J: float
    rho: float
    kind: ClassVar[str] = "beam"

    def __post_init__(self):
        _check_positive(self, ("E", "G", "A", "Iy", "Iz", "J"))
        _check_positive(self, ("rho",), allow_zero=("rho",))


@dataclass(frozen=True)
class TrussSection:
    """Axial bar (tendon, link): ``E`` (Pa), area ``A`` (m^2), density ``rho`` (kg/m^3)."""

    E: float
    A: float
    rho: float
    kind: ClassVar[str] = "truss"

    def __post_init__(self):
        _check_positive(self, ("E", "A"))
        _check_positive(self, ("rho",), allow_zero=("rho",))
