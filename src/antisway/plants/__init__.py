"""Crane models: what swings under the trolley.

``PLANTS`` maps the registry names used by the CLI and the studies to the classes.
"""
from .base import STANDARD_GRAVITY, Crane, SwingAngles
from .point_mass import PointMassCrane
from .slender import SlenderPayloadCrane

PLANTS = {
    "point-mass": PointMassCrane,
    "slender": SlenderPayloadCrane,
}

__all__ = ["Crane", "SwingAngles", "PointMassCrane", "SlenderPayloadCrane", "PLANTS",
           "STANDARD_GRAVITY"]
