"""Road roughness (paper §2.2): ISO 8608 PSDs, seeded synthesis, track models.

from tivbi.roughness import Roughness
road = Roughness(grade="B", tracks="3d", seed=7)
road.profile([0.0, 10.0], [0.9, -0.9])   # m; y >= 0 is the left track
"""

from tivbi.roughness.fields import MAX_PATCH_M, TRACK_MODELS, Roughness, check_patch_m, check_seed
from tivbi.roughness.measured import MeasuredRoughness
from tivbi.roughness.plot import plot_grades, plot_tracks
from tivbi.roughness.psd import (
    DEFAULT_BAND_CPM,
    GRADES,
    LOHE_ZEHELEIN_PARAMETERS,
    N0_CPM,
    LoheZeheleinCoherence,
    RoadPSD,
    grade_gd0_m3,
    isotropic_coherence,
)

__all__ = [
    "DEFAULT_BAND_CPM",
    "GRADES",
    "LOHE_ZEHELEIN_PARAMETERS",
    "MAX_PATCH_M",
    "N0_CPM",
    "TRACK_MODELS",
    "LoheZeheleinCoherence",
    "MeasuredRoughness",
    "Roughness",
    "RoadPSD",
    "check_patch_m",
    "check_seed",
    "grade_gd0_m3",
    "isotropic_coherence",
    "plot_grades",
    "plot_tracks",
]
