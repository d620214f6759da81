"""A closed-loop scenario assembled: feedforward, its reference run, and the controller."""
from __future__ import annotations

import numpy as np

from ..motion import as_command
from .closed_loop import simulate_closed_loop
from .controller import MODES, Reference, SwayController
from .feedback_design import Weights, design_feedback
from .mpc import MpcController
from .sensors import Sensors

__all__ = ["BATCH_LAWS", "CONTROLLERS", "feedforward_setpoints", "build_controller"]

#: The batch simulation's controller of each feedback law it has (the drive's controller
#: may have more: :data:`antisway.control.runtime_laws.RUNTIME_LAWS`).
BATCH_LAWS = {cls.law: cls for cls in (SwayController, MpcController)}
#: Their names.
CONTROLLERS = tuple(BATCH_LAWS)


def feedforward_setpoints(command, dt: float, n_samples: int) -> np.ndarray:
    """The drive set-points that make the ideal drive follow ``command``.

    Parameters
    ----------
    command : AccelCommand
        The feedforward (a shaped or planned move).
    dt : float
        Sample time, s.
    n_samples : int

    Returns
    -------
    ndarray, shape (n_samples,)
        ``setpoint[k]``, the command's speed at ``(k + 1) dt`` (the ramp reaches it over
        sample k), m/s.
    """
    t = dt * np.arange(1, n_samples + 1)
    return np.asarray(as_command(command).evaluate(t)[1], float)


def build_controller(crane_at, rope_range, nominal, drive, sensors: Sensors, dt: float, command,
                     t_end: float, *, mode: str = "both", weights: Weights = Weights(),
                     table_points: int = 8, hoist=None, design=None,
                     engage: str = "after_move", controller: str = "lqr",
                     mpc_options: dict | None = None, regulate: str = "trolley") -> SwayController:
    """A controller with its feedforward and reference, ready for :func:`simulate_closed_loop`.

    Parameters
    ----------
    crane_at : callable
        ``crane_at(ropes) -> Crane`` of batch ``(P,)``: the nominal rig at rope lengths m.
    rope_range : (float, float)
        m.
    nominal : Crane
        The nominal plant (batch ``()``) the reference is run on.
    drive : Drive
    sensors : Sensors
    dt : float
        s.
    command : AccelCommand
        The feedforward move (``final_position`` is the target).
    t_end : float
        Length of the runs it will drive, s.
    mode : {"feedforward", "feedback", "both"}
    weights : Weights
    table_points : int
    hoist : HoistMove, optional
    design : ControlDesign, optional
        Reuse a design (the same drive, sensors and sample time).
    engage : {"after_move", "always"}
        When the feedback acts on top of the feedforward (:class:`SwayController`).
    controller : {"lqr", "mpc"}
        The feedback: the scheduled LQR, or the constrained MPC (:class:`MpcController`).
    mpc_options : dict, optional
        ``block``, ``blocks``, ``replan`` of the MPC.
    regulate : {"trolley", "load"}
        What the feedback holds on target under a steady push (:class:`SwayController`).

    Returns
    -------
    SwayController
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {', '.join(MODES)} (got {mode!r})")
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {', '.join(CONTROLLERS)} in the batch "
                         f"simulation (got {controller!r}; the drive's controller, antisway "
                         "control, runs every law of the file)")
    def make(*args):
        options = (mpc_options or {}) if BATCH_LAWS[controller] is MpcController else {}
        return BATCH_LAWS[controller](*args, regulate=regulate, **options)
    if design is None:
        design = design_feedback(crane_at, rope_range, drive, sensors, dt, weights, table_points,
                                 regulator=mode != "feedforward")
    command = as_command(command)
    K = int(np.ceil(t_end / dt - 1e-9)) + 1
    target = float(command.final_position)
    sp = feedforward_setpoints(command, dt, K)
    if mode == "feedback":
        return make(design, Reference.at_rest(target, K), "feedback")
    ff = SwayController(design, Reference(sp, np.zeros(K), np.zeros(K), target), "feedforward")
    if mode == "feedforward":
        return ff
    run = simulate_closed_loop(nominal, ff, t_end, hoist=hoist, sensors=sensors.noiseless())
    sway = run.measurements["sway_true"][0]
    ref = Reference(sp, run.trolley[0], np.nan_to_num(sway), target)
    return make(design, ref, "both", engage)
