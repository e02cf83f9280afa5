"""Square-plate natural frequencies (NAFEMS-style, docs/references.md).

10 m x 10 m steel plate, E = 200 GPa, nu = 0.3, rho = 8000.

Mesh choice: 32 x 32 everywhere (1089 nodes, 6534 DOF; well under a second per
eigen-solve).  Bilinear MITC4 frequencies converge as O(h^2): with the
consistent mass from above, with the lumped mass mostly from below.  The 4th
simply supported mode (2, 2) has 2 half-waves per direction; measured on this
element (consistent mass) its error is +7.2 % at 8 x 8, +1.7 % at 16 x 16,
+0.73 % at 24 x 24, +0.39 % at 32 x 32 and +0.15 % at 48 x 48 (a factor ~4 per
halving of h).  24 x 24 would pass the 1 % tolerance with only a 0.27 % margin,
so 32 x 32 leaves a 2.5x margin.  The cantilever references (NAFEMS FV16:
0.421 ... Hz) lie 0.7-1 % above the converged thin-plate values (Leissa:
lambda^2 = 3.471, 8.507, 21.29, 27.20, 30.96 -> 0.418, 1.024, 2.563, 3.275,
3.728 Hz), so the discretisation error must stay well below 1 %: at 32 x 32 it
is ~0.1 % (consistent) and ~0.3 % (lumped).  The thick-plate (t/a = 0.1, NAFEMS
FV52) references are Mindlin's (shear deformation and rotary inertia,
kappa = pi^2/12): an element without rotary inertia in its mass converges to
46.23, 111.16, 111.16, 171.54 Hz (+0.7 %, +1.6 %, +1.6 %, +2.2 %), so the thick
plate also tests the rotary inertia of the consistent and the lumped mass.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import shell_problems as sp

N = 32
MASS = pytest.mark.parametrize("lumped", [False, True], ids=["consistent", "lumped"])


@cache
def _modes(n: int, t: float, support: str, k: int, lumped: bool = False):
    p = sp.square_plate(n, t, support)
    m = sp.make_model(p)
    f, shapes = m.modes(k, lumped=lumped)
    f = np.asarray(f, dtype=float)
    shapes = np.asarray(shapes)
    assert f.shape == (k,) and shapes.shape == (k, p.n_nodes, 6)
    assert np.all(np.diff(f) >= 0.0)
    return p, m, f, shapes


def _report(record_property, label, f, ref):
    ratio = f / ref
    print(
        f"\n[plate] {label}: computed {np.round(f, 4).tolist()} Hz, "
        f"reference {ref.tolist()}, ratios {np.round(ratio, 5).tolist()}"
    )
    record_property("ratios", ",".join(f"{r:.6f}" for r in ratio))
    return ratio


def test_reference_values_match_plate_theory():
    """The docs/references.md values are Leissa's (thin) and Mindlin's (thick)."""
    thin = [sp.leissa_ss_plate_hz(m, n, 0.05) for m, n in [(1, 1), (1, 2), (2, 1), (2, 2)]]
    np.testing.assert_allclose(sp.PLATE_SS_THIN_HZ[:4], thin, rtol=3e-4)
    thick = [sp.mindlin_ss_plate_hz(m, n, 1.0) for m, n in [(1, 1), (1, 2), (2, 1), (2, 2)]]
    np.testing.assert_allclose(sp.PLATE_SS_THICK_HZ, thick, rtol=3e-4)


@MASS
def test_simply_supported_thin_plate_first_4_modes_within_1pct(record_property, lumped):
    p, _, f, _ = _modes(N, 0.05, "ss", 6, lumped)
    ref = sp.PLATE_SS_THIN_HZ[:4]  # 2.377, 5.942, 5.942, 9.507
    ratio = _report(record_property, f"SS thin plate {N}x{N} lumped={lumped}", f[:4], ref)
    assert np.all(np.abs(ratio - 1.0) <= 0.01)
    # the (1, 2) / (2, 1) pair is repeated on the symmetric mesh
    assert f[2] - f[1] <= 1e-6 * f[1]
    print(f"[plate] SS thin plate modes 5, 6: {f[4]:.4f}, {f[5]:.4f} Hz (reference 11.884 x2)")


@MASS
def test_simply_supported_thick_plate_first_4_modes_within_2pct(record_property, lumped):
    p, _, f, _ = _modes(N, 1.0, "ss", 4, lumped)
    ref = sp.PLATE_SS_THICK_HZ  # 45.897, 109.44 x2, 167.89
    ratio = _report(record_property, f"SS thick plate {N}x{N} lumped={lumped}", f, ref)
    assert np.all(np.abs(ratio - 1.0) <= 0.02)
    assert f[2] - f[1] <= 1e-6 * f[1]


@MASS
def test_cantilever_plate_first_5_modes_within_2pct(record_property, lumped):
    p, _, f, _ = _modes(N, 0.05, "cantilever", 5, lumped)
    ref = sp.PLATE_CANTILEVER_HZ  # 0.421 1.029 2.582 3.306 3.753
    ratio = _report(record_property, f"cantilever plate {N}x{N} lumped={lumped}", f, ref)
    assert np.all(np.abs(ratio - 1.0) <= 0.02)


@MASS
def test_plate_mode_shapes_are_mass_normalised_and_stiffness_orthogonal(lumped):
    """Phi^T M Phi = I and Phi^T K Phi = diag(omega^2), within 1e-8, with the
    mass used and the unconstrained K (shapes vanish on fixed DOFs)."""
    p, m, f, shapes = _modes(N, 0.05, "ss", 6, lumped)
    phi = shapes.reshape(len(f), -1).T
    fixed = p.fixed_mask().ravel()
    assert np.abs(phi[fixed]).max() <= 1e-12 * np.abs(phi).max()
    K, M = m.stiffness(), m.mass(lumped=lumped)
    mm = phi.T @ (M @ phi)
    kk = phi.T @ (K @ phi)
    omega2 = (2.0 * np.pi * f) ** 2
    np.testing.assert_allclose(mm, np.eye(len(f)), atol=1e-8)
    np.testing.assert_allclose(kk / omega2.max(), np.diag(omega2) / omega2.max(), atol=1e-8)
