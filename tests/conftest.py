"""Fixtures several test files share."""

import numpy as np
import pytest

from tivbi.presets import bridge


@pytest.fixture(scope="session")
def girder_under_load():
    """(model, u): the paper girder at h = 1 m and its static field (m, rad) under 200 kN
    spread over the top slab's nodes at x = 12 m."""
    m = bridge("paper", h=1.0)
    f = np.zeros((m.n_nodes, 6))
    top = np.flatnonzero(np.isclose(m.nodes[:, 2], 0.0) & (np.abs(m.nodes[:, 0] - 12.0) < 0.6))
    f[top, 2] = -2.0e5 / len(top)
    return m, m.solve_static(f)
