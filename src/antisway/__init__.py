"""antisway: feedforward anti-sway control for cranes.

Crane models (pendulum chains: rope, hook block, rigging, payloads of any mass profile),
input shapers, shaped moves, batched simulation with hoisting and wind, and the paper's
study. SI units and radians throughout.
"""
from .plants import (
                     PLANTS,
                     Crane,
                     Link,
                     PendulumChain,
                     PointMassCrane,
                     SlenderPayloadCrane,
                     SwingAngles,
                     build_plant,
)
from .plants.wind import Wind

__version__ = "0.2.0"

__all__ = ["Crane", "SwingAngles", "Link", "PendulumChain", "PointMassCrane",
           "SlenderPayloadCrane", "PLANTS", "build_plant", "Wind", "__version__"]
