"""The drive's controller's design from Python objects: a crane, its drive and sensors.

:func:`runtime_design` is what :func:`antisway.control.from_file.runtime_design_of` calls
with a crane file's values; a user wiring the controller into a simulator of their own
calls it with theirs.
"""
from __future__ import annotations

import numpy as np

from ..constants import TABLE_POINTS
from ..shapers.catalogue import single_mode_family
from ..shapers.following import FollowingModes
from .feedback_design import Weights, design_feedback
from .margins import averaged_loop_radius
from .runtime import RuntimeDesign, hoist_margins

__all__ = ["runtime_design"]


def runtime_design(crane, rope_range, drive, sensors, sample_time: float, runway, *,
                   hoist_v: float = 0.0, hoist_a: float = 0.0, shaper: str = "zvd",
                   zeta: float = 0.0, vtol: float = 0.05, weights: Weights | None = None,
                   table_points: int = TABLE_POINTS, law: str = "lqr", modes=None,
                   design=None, **settings) -> RuntimeDesign:
    """Design the runtime controller of one crane.

    Parameters
    ----------
    crane : PendulumChain or callable
        One crane (batch ``()``), whose rope is scaled over ``rope_range``; or
        ``crane(ropes) -> Crane`` building the rig at those rope lengths (a crane file's
        ``CraneFile.crane``).
    rope_range : (float, float)
        Shortest and longest rope, m.
    drive : Drive
        The trolley's drive (limits and lag).
    sensors : Sensors
        What the controller measures.
    sample_time : float
        The drive's command cycle, s.
    runway : (float, float)
        Where the trolley may go, m.
    hoist_v, hoist_a : float
        Hoist limits, m/s and m/s^2 (0: the hoist is not commanded).
    shaper : str
        A single-mode shaper family (``zv``, ``zvd``, ``ei``, ...), designed on every mode
        and following the rope.
    zeta, vtol : float
        The shaper's design damping ratio and residual tolerance.
    weights : Weights, optional
        The regulator's and observer's Bryson scales.
    table_points : int
        Rope lengths the feedback is tabulated at.
    law : {"lqr", "mpc"}
        The feedback law.
    modes : FollowingModes, optional
        The shaper's modes, made already (instead of ``shaper``, ``zeta``, ``vtol``).
    design : ControlDesign, optional
        The feedback tables, made already for this crane, drive and sensors.
    **settings
        Any other :class:`~antisway.control.runtime.RuntimeDesign` field (thresholds,
        ``feedback``, ``rope_source``, margins).

    Returns
    -------
    RuntimeDesign
    """
    lo, hi = (float(v) for v in rope_range)
    drive.check_jerk_window(sample_time)  # before the work it sizes
    if callable(crane):
        crane_at = crane
    else:
        l0 = float(np.asarray(crane.rope_length))
        def crane_at(ropes):
            return crane.scaled(np.asarray(ropes, float) / l0)
    if modes is None:
        family = single_mode_family(shaper)
        if family.name != str(shaper).lower():
            raise ValueError(f"shaper {shaper!r} is designed over a box for a whole crane: give "
                             "modes (a crane file's following_modes) or a single-mode family")
        modes = FollowingModes.from_crane(crane_at(hi), lo, hi, family.name, zeta, vtol,
                                          weighting=False)
    if design is None:
        design = design_feedback(crane_at, (lo, hi), drive, sensors, sample_time,
                                 weights or Weights(), table_points)
    _check_the_averaged_loop(crane_at, design, settings.get("feedback", "sensor"))
    hv, ha = float(hoist_v), float(hoist_a)
    if hv <= 0 or ha <= 0:
        hv = ha = 0.0
    fv, fa = hoist_margins(modes, hv, (lo, hi))
    return RuntimeDesign(design, modes, tuple(runway), (lo, hi), hv, ha, fv, fa, law=law,
                         **settings)


def _check_the_averaged_loop(crane_at, design, feedback) -> None:
    """Refuse a jerk limit whose averaging of the set-points leaves the regulator unstable
    at a table rope (:func:`~antisway.control.margins.averaged_loop_radius`; ValueError)."""
    drive, dt = design.drive, design.dt
    n = drive.jerk_samples(dt)
    acts = feedback == "always" or (feedback == "sensor" and design.sensors.sway is not None)
    if n == 1 or not acts or not np.all(np.isfinite(design.K)):
        return
    for p, rope in enumerate(np.asarray(design.ropes, float)):
        radius = averaged_loop_radius(crane_at(np.array([rope])), drive.lag, n, dt, design.K[p])
        if radius >= 1.0:
            raise ValueError(f"the drive's jerk_max = {drive.jerk_max:g} m/s^3 ([drive] jerk_max) averages the set-points over "
                             f"{n} samples ({n * dt:g} s), and with that delay in its loop the "
                             f"regulator is unstable at rope {rope:g} m (closed-loop eigenvalue "
                             f"{radius:.5f}): raise jerk_max, or run the feedforward alone")
