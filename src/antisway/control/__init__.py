"""Sway feedback: sensor and drive models, observer, regulator and closed-loop simulation.

The controller sits on top of the plant interface and the feedforward the rest of
antisway makes (shaped or planned moves): :func:`design_feedback` tabulates LQR gains
and the observer's model over the rope length, :class:`SwayController` runs a Kalman
filter on the deviations from the feedforward's reference and feeds back, and
:func:`simulate_closed_loop` runs it at its sample time on the nonlinear chain.
"""
from .closed_loop import ClosedLoopResponse, simulate_closed_loop
from .controller import MODES, STATUS, Reference, SwayController
from .design import ControlDesign, Weights, design_feedback
from .drive import MAX_LAG, Drive
from .linear_model import POINTS, SampledModel, point_arms, sampled_model
from .mpc import MpcController
from .sensors import IDEAL, SWAY_KINDS, Sensors, SwaySensor

__all__ = ["ClosedLoopResponse", "simulate_closed_loop", "MODES", "STATUS", "Reference",
           "SwayController", "MpcController", "ControlDesign", "Weights", "design_feedback", "MAX_LAG", "Drive",
           "POINTS", "SampledModel", "point_arms", "sampled_model", "IDEAL", "SWAY_KINDS",
           "Sensors", "SwaySensor"]
