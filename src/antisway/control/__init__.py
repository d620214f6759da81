"""Sway feedback: sensor and drive models, observer, regulator and closed-loop simulation.

The controller sits on top of the plant interface and the feedforward the rest of
antisway makes (shaped or planned moves): :func:`design_feedback` tabulates LQR gains
and the observer's model over the rope length, :class:`SwayController` runs a Kalman
filter on the deviations from the feedforward's reference and feeds back, and
:func:`simulate_closed_loop` runs it at its sample time on the nonlinear chain.
:class:`RuntimeController` is the controller that runs on the drive (one crane, any
target, exact arrival while hoisting, faults with status bits), also generated as C.
"""
from .closed_loop import ClosedLoopResponse, simulate_closed_loop
from .controller import MODES, STATUS, Reference, SwayController
from .feedback_design import ControlDesign, Weights, design_feedback
from .drive import MAX_LAG, Drive
from .linear_model import POINTS, SampledModel, point_arms, sampled_model
from .mpc import MpcController
from .runtime import (
           OPERATOR,
           RUNTIME_STATUS,
           TARGET,
           Inputs,
           RuntimeController,
           RuntimeDesign,
)
from .sensors import IDEAL, SWAY_KINDS, Sensors, SwaySensor

__all__ = ["ClosedLoopResponse", "simulate_closed_loop", "MODES", "STATUS", "Reference",
           "SwayController", "MpcController", "ControlDesign", "Weights", "design_feedback", "MAX_LAG", "Drive",
           "POINTS", "SampledModel", "point_arms", "sampled_model", "IDEAL", "SWAY_KINDS",
           "Sensors", "SwaySensor", "RuntimeController", "RuntimeDesign", "Inputs",
           "RUNTIME_STATUS", "TARGET", "OPERATOR"]
