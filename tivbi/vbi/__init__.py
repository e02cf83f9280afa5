"""Vehicle-bridge interaction: deck contact, coupled integrators, simulate()."""

from tivbi.case import AnalysisCase, BridgeCase, Case, OutputCase, RoughnessCase, VehicleCase
from tivbi.errors import ExplicitInstabilityError
from tivbi.vbi.bridge import DeckBridge
from tivbi.vbi.deck import DeckPoints, DeckSurface
from tivbi.vbi.simulate import Result, simulate

__all__ = [
    "Case",
    "BridgeCase",
    "VehicleCase",
    "RoughnessCase",
    "AnalysisCase",
    "OutputCase",
    "DeckBridge",
    "DeckSurface",
    "DeckPoints",
    "Result",
    "simulate",
    "ExplicitInstabilityError",
]
