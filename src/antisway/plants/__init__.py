"""Crane models: what swings under the trolley.

Every model is a :class:`PendulumChain` (``chain.py``); ``PointMassCrane`` and
``SlenderPayloadCrane`` are the paper's two special cases with their closed forms.
``PLANTS`` maps the registry names used by crane files and the CLI to their builders.
"""
from .base import STANDARD_GRAVITY, Crane, SwingAngles
from .chain import Link, PendulumChain, mass_properties
from .point_mass import PointMassCrane
from .rigs import PLANTS, REQUIRED, Field, PlantType, build_plant
from .rigged import rigged_rod
from .slender import SlenderPayloadCrane
from .spatial import SpatialChain, as_spatial

__all__ = ["Crane", "SwingAngles", "Link", "PendulumChain", "PointMassCrane",
           "SlenderPayloadCrane", "PLANTS", "PlantType", "Field", "REQUIRED", "build_plant",
           "mass_properties", "rigged_rod",
           "STANDARD_GRAVITY", "SpatialChain", "as_spatial"]
