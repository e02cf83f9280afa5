"""A user's mesh file as the bridge: the same model and the same run as the preset."""

import numpy as np
import pytest

from tivbi import presets
from tivbi.case import BridgeCase
from tivbi.mesh import write_mesh
from tivbi.pipeline import simulate_case


def test_bridge_from_a_mesh_file_gives_the_preset_frequencies_and_run(tmp_path):
    path, _ = write_mesh(presets.build_bridge("paper", h=1.0).mesh, tmp_path / "girder.vtu")
    fields = {"analysis.approach_m": 2.0, "analysis.n_modes": 12}
    preset = presets.case("paper", h=1.0, grade="none", fields=fields)
    # the mesh file is the bridge: the box girder's element size does not apply to it (its default, then)
    user = preset.replace({"bridge.kind": "mesh", "bridge.mesh_path": str(path), "bridge.h_m": BridgeCase().h_m})
    a, b = simulate_case(preset, "modal"), simulate_case(user, "modal")
    np.testing.assert_allclose(b.frequencies_hz, a.frequencies_hz, rtol=1e-9)
    assert b.midspan_deflection_m.max() == pytest.approx(a.midspan_deflection_m.max(), rel=1e-6)


def test_mesh_bridge_without_a_path_is_rejected():
    with pytest.raises(ValueError, match="mesh_path"):
        presets.case("paper", fields={"bridge.kind": "mesh"})
