"""antisway: feedforward anti-sway control for bridge cranes.

Payload models (point mass, rigid slender rod), input shapers, shaped moves, batched
simulation and the paper's study. SI units and radians throughout.
"""
from .plants import PLANTS, Crane, PointMassCrane, SlenderPayloadCrane, SwingAngles

__version__ = "0.1.0"

__all__ = ["Crane", "SwingAngles", "PointMassCrane", "SlenderPayloadCrane", "PLANTS",
           "__version__"]
