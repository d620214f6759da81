"""The optional sections of a crane file, typed, with their defaults in one place.

:func:`antisway.cranefile.reader.parse` checks each section's keys, ranges and choices and builds
these from what the file gives; a key the file leaves out takes the default written here.
A field whose default is ``None`` takes its owner's default where it is used (the sensor
model's noise, the regulator's weights), so that no default is written twice.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

from ..constants import PLAN_POINTS, TABLE_POINTS

__all__ = ["SensorSection", "ControlSection", "PlanSection", "LogSection", "given"]


def given(section) -> dict:
    """The fields of ``section`` that are not None, as keyword arguments.

    Parameters
    ----------
    section : SensorSection, ControlSection, PlanSection or LogSection

    Returns
    -------
    dict
        Field name to value.
    """
    return {f.name: getattr(section, f.name) for f in fields(section)
            if getattr(section, f.name) is not None}


@dataclass(frozen=True)
class SensorSection:
    """``[sensor]``: what the controller measures (:class:`antisway.control.Sensors`).

    A field left None takes the sensor model's default.

    Parameters
    ----------
    kind : {"offset", "angle", "none"}
        The sway sensor ("none": encoders only).
    point : {"hook", "top", "centre"}, optional
        The point an offset sensor sees.
    noise, quantum : float, optional
        The sway reading's noise (standard deviation) and resolution, m or rad.
    period, latency : float, optional
        Time between frames and from capture to arrival, s.
    dropout : float, optional
        Fraction of frames lost.
    trolley_noise, trolley_quantum, rope_quantum : float, optional
        The encoders' noise and resolutions, m.
    """

    kind: str = "offset"
    point: str | None = None
    noise: float | None = None  # m or rad
    quantum: float | None = None  # m or rad
    period: float | None = None  # s
    latency: float | None = None  # s
    dropout: float | None = None
    trolley_noise: float | None = None  # m
    trolley_quantum: float | None = None  # m
    rope_quantum: float | None = None  # m

    def sway(self) -> dict:
        """The sway sensor's fields the file gives."""
        return {k: v for k, v in given(self).items()
                if k in ("point", "noise", "quantum", "period", "latency", "dropout")}

    def encoders(self) -> dict:
        """The encoders' fields the file gives."""
        return {k: v for k, v in given(self).items()
                if k in ("trolley_noise", "trolley_quantum", "rope_quantum")}


@dataclass(frozen=True)
class ControlSection:
    """``[control]``: the feedback, its feedforward and the drive's runway.

    Parameters
    ----------
    mode : {"feedforward", "feedback", "both"}
    feedforward : {"shaper", "plan"}
        What moves the trolley: ``"shaper"`` (the default), the ``[design]`` shaper on a
        rigid-body profile; ``"plan"``, on the drive's controller the planner's fixed-rope
        moves from tables (:mod:`antisway.control.plan_tables`) and the shaper while
        hoisting, in the batch closed loop the planned move.
    controller : {"lqr", "mpc"}
        The feedback law.
    rope_source : {"planned", "measured"}
        Where the rope-following shaper takes the rope length from.
    regulate : {"trolley", "load"}
        What the drive's controller holds on target under a steady push (wind): the
        trolley, the load hanging deflected; or the load, the trolley standing off against
        the push by the observer's estimate of the deflection.
    plan_tolerance_deg : float, optional
        The planned feedforward's residual tolerance, deg (None: ``[plan] tolerance_deg``).
    load_m, load_speed_m_s, link_rate, force_rate_n, model_accel, drive_accel : float, optional
        Bryson scales of the regulator and the observer: m, m/s, rad/s, N/s^0.5, rad/s^2,
        m/s^2 (None: :class:`antisway.control.Weights`' defaults).
    table_points : int
        Rope lengths the feedback is tabulated at over the hoisting range.
    plan_points : int
        Rope lengths the drive's planned moves are tabulated at (``feedforward = "plan"``),
        spaced geometrically over the hoisting range: more points, moves nearer the
        planner's at each rope, and larger tables.
    runway_min, runway_max : float, optional
        Where the trolley may go, m (None: from 0 to the reference move's end).
    bridge_runway_min, bridge_runway_max : float, optional
        Where the bridge may go, m (None: from 0 to ``[drive] travel_y``).
    act_above_m, act_below_m : float, optional
        The drive's regulator starts when the swing beyond the model's exceeds
        ``act_above_m`` and hands back below ``act_below_m``, m at the hook.
    arrive_tol_m : float, optional
        Trolley error under which the drive's controller reports ``arrived``, m.
    frozen_travel_m : float, optional
        Commanded travel with an unchanged encoder reading that marks it frozen, m.
    position_timeout_s : float, optional
        How long the trolley may go unmeasured before a stop, s.
    rope_jump_m, rope_resync_s : float, optional
        Largest accepted jump of the rope reading from the prediction, m, and how long a
        jump must persist to be taken as the new length, s.
    rope_margin_m, runway_margin_m : float, optional
        How far outside the rope range and the runway an encoder reading is plausible, m
        (None: 10 % of the longest rope but at least 0.5 m; 0.5 m).
    frozen_frames : int, optional
        Identical sway frames in a row that mark the sensor frozen (0: not checked).
    stated : frozenset of str
        The keys the file gave (the others are defaults).
    """

    mode: str = "both"
    feedforward: str = "shaper"
    controller: str = "lqr"
    rope_source: str = "planned"
    regulate: str = "trolley"
    plan_tolerance_deg: float | None = None  # deg
    load_m: float | None = None  # m
    load_speed_m_s: float | None = None  # m/s
    link_rate: float | None = None  # rad/s
    force_rate_n: float | None = None  # N/s^0.5
    model_accel: float | None = None  # rad/s^2
    drive_accel: float | None = None  # m/s^2
    table_points: int = TABLE_POINTS
    plan_points: int = PLAN_POINTS
    runway_min: float | None = None  # m
    runway_max: float | None = None  # m
    bridge_runway_min: float | None = None  # m
    bridge_runway_max: float | None = None  # m
    act_above_m: float | None = None  # m
    act_below_m: float | None = None  # m
    arrive_tol_m: float | None = None  # m
    frozen_travel_m: float | None = None  # m
    position_timeout_s: float | None = None  # s
    rope_jump_m: float | None = None  # m
    rope_resync_s: float | None = None  # s
    rope_margin_m: float | None = None  # m
    runway_margin_m: float | None = None  # m
    frozen_frames: int | None = None
    stated: frozenset = frozenset()

    def weights(self) -> dict:
        """The regulator's and observer's weights the file gives."""
        return {k: v for k, v in given(self).items()
                if k in ("load_m", "load_speed_m_s", "link_rate", "force_rate_n", "model_accel",
                         "drive_accel")}

    def thresholds(self) -> dict:
        """The drive's controller's thresholds the file gives, as
        :class:`~antisway.control.runtime.RuntimeDesign` fields."""
        out = {}
        for key, v in given(self).items():
            if key in RUNTIME_THRESHOLDS:
                out[RUNTIME_THRESHOLDS[key]] = v
        return out


#: ``[control]`` keys of the drive's controller's thresholds, and the RuntimeDesign fields they set.
RUNTIME_THRESHOLDS = {"act_above_m": "act_above", "act_below_m": "act_below",
                      "arrive_tol_m": "arrive_tol", "frozen_travel_m": "frozen_travel",
                      "position_timeout_s": "position_timeout", "rope_jump_m": "rope_jump",
                      "rope_resync_s": "rope_resync", "rope_margin_m": "rope_margin",
                      "runway_margin_m": "runway_margin", "frozen_frames": "frozen_frames"}


@dataclass(frozen=True)
class PlanSection:
    """``[plan]``: the planner's tolerance, blocks, jerk limit and box axes.

    Parameters
    ----------
    tolerance_deg : float
        Residual swing allowed after the move, deg.
    block_time : float
        Length of a block of constant acceleration (or jerk), s.
    jerk_max : float, optional
        Jerk limit, m/s^3 (None: none).
    max_duration : float, optional
        Longest move searched, s (None: the planner's own bound).
    mass_spread : float
        Relative half-width of the box's payload-mass axis.
    zeta_max : float
        Largest damping ratio of the box's damping axis.
    max_swing_deg : float, optional
        Largest payload angle during the move, deg (None: not bounded); on a fixed rope,
        without a jerk limit.
    """

    tolerance_deg: float = 0.1  # deg
    block_time: float = 0.1  # s
    jerk_max: float | None = None  # m/s^3, None: no limit
    max_duration: float | None = None  # s, None: the planner's own bound
    mass_spread: float = 0.0
    zeta_max: float = 0.0
    max_swing_deg: float | None = None  # deg, None: not bounded


@dataclass(frozen=True)
class LogSection:
    """``[log]``: how ``antisway identify`` reads this crane's logs.

    Parameters
    ----------
    time, angle : str, optional
        The time and angle columns' names (both or neither; None: found by name).
    trolley : str, optional
        The trolley position or speed column (None: found by name).
    time_unit : {"s", "ms", "us"}, optional
        None: from the column's name, else the sample spacing.
    band_hz : (float, float), optional
        Frequencies searched, Hz.
    max_modes : int
        Most modes tried when their number is chosen by evidence.
    """

    time: str | None = None
    angle: str | None = None
    trolley: str | None = None
    time_unit: str | None = None
    band_hz: tuple | None = None  # (low, high) Hz
    max_modes: int = 3
