"""Beam-theory section properties of a box girder and Timoshenko estimates.

The girder is idealised as a Timoshenko beam bending about the horizontal axis:

* Axial/bending stiffness from the slabs (and flat webs); corrugated webs carry
  no axial force (accordion effect: their axial stiffness is of order
  E (t/d)^2, negligible) and are left out of A and I.
* Shear stiffness from the webs alone: S = sum over webs G_eff t_w D cos(theta)
  with D the slab spacing, theta the web inclination and, for corrugated webs,
  G_eff = G (a + b) / (a + c) (a flat panel, b inclined projection, c inclined
  length). The slabs' shear contribution is neglected (shear correction 1 on
  the web area).
* Mass per length from slabs and webs (corrugated webs with their developed
  length); diaphragm masses are reported separately, not smeared.

Units: m, Pa, N, kg; frequencies in Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tivbi.errors import InputError
from tivbi.mesh.box_girder import BoxGirder


@dataclass(frozen=True)
class BeamProperties:
    """Section properties of a box girder as a Timoshenko beam.

    Attributes:
        E_ref: reference modulus of the transformed section (top slab's), Pa.
        A: axially effective area transformed to E_ref, m^2.
        I: second moment of the transformed area about the horizontal axis
            through the elastic centroid, m^4.
        z_centroid: z of the elastic centroid (top slab mid-plane at 0), m.
        G_eff: web shear modulus with the corrugation factor, Pa.
        web_shear_area: sum of t_w D cos(theta) over the webs, m^2.
        shear_stiffness: S = G_eff * web_shear_area, N.
        mass_per_length: slabs plus webs, kg/m.
        rotary_inertia: mass moment of inertia per length of the slabs about
            the elastic centroid, kg m.
        diaphragm_mass: total mass of all diaphragms, kg (not in mass_per_length).
    """

    E_ref: float
    A: float
    I: float
    z_centroid: float
    G_eff: float
    web_shear_area: float
    shear_stiffness: float
    mass_per_length: float
    rotary_inertia: float
    diaphragm_mass: float

    @property
    def EA(self) -> float:
        """Axial stiffness, N."""
        return self.E_ref * self.A

    @property
    def EI(self) -> float:
        """Bending stiffness, N m^2."""
        return self.E_ref * self.I


def beam_properties(girder: BoxGirder) -> BeamProperties:
    """Timoshenko-beam section properties of ``girder`` (see the module notes)."""
    g = girder
    d = g.slab_spacing
    cos_t = 1.0 / math.hypot(1.0, g.web_slope)
    slant = d / cos_t
    e_ref = g.slab_material.E
    # (E, area, z, own second moment, rho) of each axially effective part
    parts = [
        (
            g.slab_material.E,
            g.top_width * g.top_thickness,
            0.0,
            g.top_width * g.top_thickness**3 / 12,
            g.slab_material.rho,
        ),
        (
            g.bottom_material.E,
            g.bottom_width * g.bottom_thickness,
            -d,
            g.bottom_width * g.bottom_thickness**3 / 12,
            g.bottom_material.rho,
        ),
    ]
    web_area = 2.0 * g.web_thickness * slant  # both webs, per unit length of x
    if g.corrugation is None:
        parts.append((g.web_material.E, web_area, -0.5 * d, web_area * d**2 / 12, g.web_material.rho))
        shear_factor, length_factor = 1.0, 1.0
    else:
        shear_factor, length_factor = g.corrugation.shear_factor, g.corrugation.length_factor
    e, a, z, i_own, rho = (np.array(c, float) for c in zip(*parts))
    n = e / e_ref
    area = float(np.sum(n * a))
    zc = float(np.sum(n * a * z) / area)
    inertia = float(np.sum(n * (i_own + a * (z - zc) ** 2)))
    slabs = slice(0, 2)
    rotary = float(np.sum(rho[slabs] * (i_own[slabs] + a[slabs] * (z[slabs] - zc) ** 2)))
    mass = float(np.sum(rho[slabs] * a[slabs]) + g.web_material.rho * web_area * length_factor)
    g_eff = g.web_material.G * shear_factor
    shear_area = 2.0 * g.web_thickness * d * cos_t
    # diaphragm area: the cell between the web mid-surfaces and the slab mid-planes
    cell_area = d * (g.web_bottom_y + g.web_top_y)
    t = np.where(g.is_support_x(g.diaphragm_x), g.support_diaphragm_thickness, g.diaphragm_thickness)
    dia_mass = float(g.diaphragm_material.rho * cell_area * t.sum())
    return BeamProperties(
        E_ref=e_ref,
        A=area,
        I=inertia,
        z_centroid=zc,
        G_eff=g_eff,
        web_shear_area=shear_area,
        shear_stiffness=g_eff * shear_area,
        mass_per_length=mass,
        rotary_inertia=rotary,
        diaphragm_mass=dia_mass,
    )


def _check_span(span: float) -> None:
    if not (isinstance(span, (int, float)) and math.isfinite(span) and span > 0):
        raise InputError(f"span = {span!r}: must be a positive length in m")


def timoshenko_frequencies_hz(
    props: BeamProperties, span: float, n_modes: int = 2, rotary_inertia: bool = True
) -> np.ndarray:
    """Bending frequencies (Hz) of a simply supported Timoshenko beam.

    For mode n, k = n pi / L solves
    m J w^4 - (S J k^2 + m EI k^2 + m S) w^2 + S EI k^4 = 0
    (m mass per length, J rotary inertia per length, S shear stiffness); the
    lower root is the bending frequency. With J = 0 it is
    w^2 = (EI k^4 / m) / (1 + EI k^2 / S).
    """
    _check_span(span)
    if not (isinstance(n_modes, (int, np.integer)) and n_modes >= 1):
        raise InputError(f"n_modes = {n_modes!r}: must be an integer >= 1")
    k = np.arange(1, n_modes + 1) * math.pi / span
    m, s, ei = props.mass_per_length, props.shear_stiffness, props.EI
    j = props.rotary_inertia if rotary_inertia else 0.0
    a = m * j
    b = s * j * k**2 + m * ei * k**2 + m * s
    c = s * ei * k**4
    w2 = 2.0 * c / (b + np.sqrt(b * b - 4.0 * a * c))  # lower root, stable as a -> 0
    return np.sqrt(w2) / (2.0 * math.pi)


def timoshenko_midspan_deflection(props: BeamProperties, span: float, load: float) -> float:
    """Mid-span deflection (m) of a simply supported Timoshenko beam under a
    point load ``load`` (N) at mid-span: P L^3 / (48 EI) + P L / (4 S)."""
    _check_span(span)
    if not (isinstance(load, (int, float)) and math.isfinite(load)):
        raise InputError(f"load = {load!r}: must be a finite force in N")
    return load * span**3 / (48.0 * props.EI) + load * span / (4.0 * props.shear_stiffness)
