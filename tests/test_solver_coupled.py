"""One coupled run (modal, implicit) on every installed sparse solver backend: the same histories.

On the validation beam by default; on the box girder (h = 1 m, its stress points too; about a
minute on 2 cores) in the slow selection."""

import numpy as np
import pytest

from tivbi.fem import free_system, solvers
from tivbi.pipeline import forget_bridges, simulate_case
from tivbi.presets import case

BRIDGES = {
    "beam": lambda: case("validation-halfcar", speed_kmh=120),
    "box-girder": lambda: case("paper", h=1.0, speed_kmh=120),
}


@pytest.mark.skipif(len(solvers.backend_names()) < 2, reason="only one sparse solver backend installed")
@pytest.mark.parametrize("bridge", ["beam", pytest.param("box-girder", marks=pytest.mark.slow)])
@pytest.mark.parametrize("method", ["modal", "implicit"])
def test_backends_agree_on_a_coupled_run_to_1e_6(monkeypatch, method, bridge):
    """Implicit: PARDISO's partial solves (one solve a step) against SuperLU's two solves."""
    monkeypatch.setattr(free_system, "PARTIAL_MIN_DOF", 0)  # partial solves on these small models too
    c = BRIDGES[bridge]()
    runs = {}
    for name in solvers.backend_names():
        monkeypatch.setenv("TIVBI_SOLVER", name)
        forget_bridges()
        runs[name] = simulate_case(c, method)
        assert runs[name].info["solver"] == name
    forget_bridges()
    ref = runs["superlu"]
    assert ref.stresses.shape[1] == (5 if bridge == "box-girder" else 0)  # the beam has no stress points
    for name, r in runs.items():
        scale = np.abs(ref.midspan_deflection_m).max()
        assert np.abs(r.midspan_deflection_m - ref.midspan_deflection_m).max() <= 1e-6 * scale, name
        s = np.abs(ref.stresses).max(axis=0)
        assert (np.abs(r.stresses - ref.stresses).max(axis=0) <= 1e-6 * s).all(), name
