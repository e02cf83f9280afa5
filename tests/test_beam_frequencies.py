"""2-node beam element: natural frequencies of a 20-element beam vs the
Euler–Bernoulli closed form (first 3 bending modes per plane; the first 6 of
the free 3-D beam).

Beam (shell_problems.BEAM): L = 20 m, E = 210 GPa, rho = 7850, A = 0.01 m^2,
Iy = 1e-6 m^4 (deflection along up = z), Iz = 4e-6 m^4 (deflection along y),
J = 5e-6 m^4.  Radius of gyration 1-2 cm on 20 m, so a Timoshenko element's
shear and rotary-inertia corrections to the first 3 modes are < 1e-4: the
Euler–Bernoulli values are the reference.  Closed forms:
f_n = (beta_n L)^2 / (2 pi L^2) sqrt(EI / (rho A)); beta_n L = n pi (simply
supported), 1.8751, 4.6941, 7.8548, 10.9955 (cantilever).  Axial and torsional modes lie
above 40 Hz, far from the bending modes (0.07-4 Hz).
"""

from __future__ import annotations

import numpy as np
import pytest
import shell_problems as sp


def _frequencies(p, k):
    m = sp.make_model(p)
    f, shapes = m.modes(k)
    f = np.asarray(f, dtype=float)
    assert f.shape == (k,) and np.asarray(shapes).shape == (k, p.n_nodes, 6)
    return f, np.asarray(shapes)


def _report(record_property, label, f, ref):
    ratio = f / ref
    print(
        f"\n[beam] {label}: computed {np.round(f, 5).tolist()} Hz, "
        f"EB {np.round(ref, 5).tolist()}, ratios {np.round(ratio, 6).tolist()}"
    )
    record_property("ratios", ",".join(f"{r:.7f}" for r in ratio))
    return ratio


@pytest.mark.parametrize("plane,dof", [("xz", 2), ("xy", 1)], ids=["xz_Iy_uz", "xy_Iz_uy"])
@pytest.mark.parametrize("support", ["ss", "cantilever"])
def test_beam_20_elements_first_3_frequencies_within_0p5pct_of_euler_bernoulli(record_property, support, plane, dof):
    p = sp.straight_beam(support, 20, plane)
    f, shapes = _frequencies(p, 3)
    ratio = _report(record_property, f"{support} beam, plane {plane}", f, p.reference)
    assert np.all(np.abs(ratio - 1.0) <= 0.005)
    # the modes deflect along the expected axis (Iy <-> up = z, Iz <-> y)
    lateral = np.abs(shapes[:, :, dof]).max(axis=1)
    other = np.abs(shapes[:, :, 3 - dof]).max(axis=1)
    assert np.all(other <= 1e-9 * lateral)


@pytest.mark.parametrize("support", ["ss", "cantilever"])
def test_3d_beam_20_elements_first_6_frequencies_both_planes_within_0p5pct(record_property, support):
    """Full 3-D beam: the first 6 modes are bending modes of the two planes
    (Iz = 4 Iy, so the planes' frequencies differ by a factor 2): modes 1-4 of
    the soft plane (uz) and 1-2 of the stiff plane (uy), interleaved."""
    p = sp.straight_beam(support, 20, None)
    f, shapes = _frequencies(p, 6)
    ratio = _report(record_property, f"{support} beam, 3-D", f, p.reference)
    assert np.all(np.abs(ratio - 1.0) <= 0.005)
    # mode 1 bends in the soft plane (deflection uz), mode 2 in the stiff (uy)
    assert np.abs(shapes[0, :, 1]).max() <= 1e-6 * np.abs(shapes[0, :, 2]).max()
    assert np.abs(shapes[1, :, 2]).max() <= 1e-6 * np.abs(shapes[1, :, 1]).max()
