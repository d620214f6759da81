"""The controller that runs on the drive: any target, exact arrival, faults with status codes.

One crane, stepped once per sample. Each sample it takes the encoder readings, the sway
sensor's frame when one arrives, and the operator's commands (a target or a joystick
speed for the trolley, a target or a speed for the hoist, a stop request, the limits in
force), and returns the trolley's and the hoist's velocity set-points and a status word.
The same arithmetic is generated as C99 by :mod:`antisway.export.c_runtime`.

How it moves. A rigid-body profile (:class:`~antisway.control.profile.Profile`, planned
again whenever the target or the limits change, from its state then) gives a position
``S`` per sample. The rope-following shaper (:class:`~antisway.shapers.following.
FollowingStream`, its impulses spaced in phase along the rope the controller plans or
measures, with constant amplitudes) shapes that *position*: ``X = sum_i A_i
S(tau_i)``, the amplitudes summing to 1. The set-point sent is the forward difference
``r_k = (X_{k+1} - X_k) / dt``. The drive's ramp makes the trolley travel ``(r_{k-1} +
r_k) dt / 2`` over sample k, and a lag keeps the integral of speed, so the sum
telescopes: the trolley ends exactly at ``X_end = S_end``, the target, whatever the rope
did on the way. Shaping the speed instead loses travel while the rope moves (the delays
change under the input), and making it up costs time and, when the rope lengthens, a
reversal. A convex combination of a monotone profile with constant weights is monotone:
a one-way move stays one way. (Amplitudes weighted for the swing's change with rope
length, as the speed stream of :mod:`antisway.rope_following` has, would add a term
``sum_i A_i' S(tau_i)`` to the speed: unshaped, it leaves centimetres of swing.) A moving
rope also adds a term of its own to the load's motion in the shaper's phase time, which
no spacing of impulses cancels; an offset stepped on an ideal model of the first mode
takes it out and is zero once the rope is still or the load at rest
(:func:`~antisway.control.runtime_kernels.rope_rate_offset`); as it fades at a move's end
with the hoist still running, a one-way move's set-point may dip below zero for one sample
(by under 1 mm/s on the example gantry).

What that costs. While the rope shortens, ``tau_i`` runs faster than time and the
shaped speed exceeds the profile's; the profile's limits are scaled down by factors
worked out over the hoisting range (:func:`hoist_margins`) whenever the hoist shortens
the rope during a move, so that the set-point stays within the drive's limits (a
lengthening rope slows the delays: the shaped speed stays under the profile's). A final stage
holds ``|r| <= v_max`` and ``|r_k - r_{k-1}| <= a_max dt`` in every case; if it ever
acts (status ``limited``) the travel it cut is re-aimed into the profile (``D``, the
travel the set-points sent will have made, against ``X``).

A jerk-limited drive (``Drive.jerk_max``). What the last stage gives is averaged over the
last ``n`` samples (:attr:`RuntimeDesign.jerk_samples`, ``n >= 2 a_max / (jerk_max dt)``)
before it is sent. A moving average of set-points within ``v_max``, whose steps are within
``a_max dt``, is within both, and its ramp rate changes by at most ``2 a_max / n`` a
sample: within ``jerk_max dt``, whatever asked for the speed (profile, planned move,
regulator, a stop). It travels what its input travels once drained, so the arrival stays
exact; its path is a convex combination of the input's, so the runway holds; it trails
the input by at most ``v_max (n - 1) dt / 2``, which every stop bound adds. Its cost is
``(n - 1) dt`` on every move, and a delay in the regulator's loop: the design's model
takes the average as a lag of the same mean delay (:meth:`~antisway.control.drive.Drive.
model_lag`), and the observer the last stage's rate.

Feedback. A Kalman filter (the design's tables over rope length, a wind force state,
delayed frames fused at their capture time, exactly as in :class:`~antisway.control.
controller.SwayController`) runs every sample. When the move is over (the profile at
rest and the shaper drained) the scheduled LQR acts toward rest at the target: with a
sway sensor it damps what the feedforward left and rejects a gust; without one it acts
on the model's prediction alone.

Faults, each a status bit (:data:`RUNTIME_STATUS`):

* trolley encoder NaN, off the runway or frozen (unchanged while the commands moved it
  ``frozen_travel``): the observer runs on the drive model; after ``position_timeout``
  the controller stops, shaped, and resumes when the encoder is good again;
* rope encoder NaN, out of range, frozen, or jumping more than ``rope_jump`` from the
  hoist's prediction: the prediction is used instead (a jump that persists
  ``rope_resync`` s is taken as the new length);
* sway frame NaN, out of range, frozen or too late: ignored; no frame for a period plus
  the latency: ``sway_lost``, the observer runs on the model; a new frame recovers;
* target or hoist target off the runway or rope range, or infinite: rejected, the
  previous one kept (NaN is no command: the previous one kept, no status);
* ``stop = 1``: the profile brakes at the limits, shaped (the set-point held, never
  raised, until the shaped one falls below it; nearly sway-free, up to one shaper length
  longer); ``stop = 2``: the set-point ramps to zero at ``a_max`` now. Neither reverses
  the move; the hoist ramps to rest too. Once a quick stop has brought the trolley to
  rest, and while the stop is held, the quickest bang-bang plan within the limits takes
  out the swing it left and the swing damper follows
  (:func:`~antisway.control.hold_kernels.hold_rate`), within
  :attr:`RuntimeDesign.hold_band` of where the trolley stopped and on the runway
  (``stop_distances()["hold"]``);
* new limits: taken if within the design's (the profile re-planned), else rejected; a
  speed above a lowered ``v_max`` ramps down at ``a_max``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..constants import ACT_ABOVE, ACT_BELOW, FEEDBACK_LAWS, QUICK_STOP_HOLDS, REGULATE, ROPE_SOURCES
from ..shapers.following import FollowingModes, FollowingStream
from .compiled_kernels import compiled
from .encoder_kernels import rope_reading, trolley_reading
from .feedback_design import ControlDesign
from .hoist_kernel import hoist_step
from .hold_kernels import hold_rate
from .observer_kernels import kf_predict, kf_trolley, kf_update, nominal_step, tables_at
from .plan_tables import PlanTables
from .profile import PROFILE_LAYOUT, rigid_plan
from .regulator_kernels import first_omega, frame_swing, push_frame, regulated_error, stand_off
from .runtime_kernels import (accept_limits, commands, jerk_average, limit_setpoint, rope_rate_offset,
                              stop_hold)
from .trolley_kernel import trolley_reference
from .runtime_laws import DAMPER, RUNTIME_LAWS, damper_lead
from .status import RUNTIME_STATUS

__all__ = ["RUNTIME_STATUS", "TARGET", "OPERATOR", "RUNWAY_SLACK", "RuntimeDesign", "Inputs", "RuntimeController",
           "hoist_margins"]

#: Trolley modes.
TARGET, OPERATOR = 0, 1
#: How far past a runway end the guard lets a braking trolley come to rest, m: rounding,
#: and the last sample of a shaped arrival on the end (well inside the 1 mm the controller
#: promises).
RUNWAY_SLACK = 2.5e-4


#: The default plausibility margin of the rope reading: this fraction of the longest rope,
#: but at least ``ROPE_MARGIN_MIN`` m (a real rope a few per cent off a fixed-rope file's
#: length is a rope, not a broken encoder).
ROPE_MARGIN_FRACTION, ROPE_MARGIN_MIN = 0.1, 0.5
#: The lag through which the rope's-rate offset reaches the set-point, s
#: (:func:`~antisway.control.runtime_kernels.rope_rate_offset`).
ROPE_RATE_SMOOTH = 0.05
#: The default largest plausible sway reading: this fraction of the longest rope for an
#: offset sensor, m, or this angle, rad.
SWAY_MAX_FRACTION, SWAY_MAX_ANGLE = 0.5, 0.6


@dataclass(frozen=True, eq=False)
class RuntimeDesign:
    """Everything the runtime controller is built from (and the C code holds as constants).

    Parameters
    ----------
    design : ControlDesign
        Observer and regulator tables, drive, sensors, sample time.
    modes : FollowingModes
        The shaper's modes over rope length.
    runway : (float, float)
        Where the trolley may go, m.
    rope_range : (float, float)
        Where the hoist may go, m.
    hoist_v, hoist_a : float
        Hoist limits, m/s, m/s^2 (0: the hoist is not commanded).
    speed_factor, accel_factor : float
        Division of the profile's speed and acceleration limits while the hoist moves (>= 1).
    rope_source : {"planned", "measured"}
        The rope the shaper follows: the hoist profile it commands, or the encoder.
    frozen_travel : float
        Commanded travel with an unchanged encoder reading that marks it frozen, m.
    position_timeout : float
        How long the trolley may go unmeasured before a stop, s.
    rope_jump : float
        Largest accepted difference of a rope reading from the prediction, m.
    rope_resync : float
        How long a jumped rope reading must persist to be taken, s.
    sway_max : float, optional
        Largest plausible sway reading (m, or rad for an angle sensor); None: half the
        longest rope for an offset sensor (or none), 0.6 rad for an angle sensor
        (:data:`SWAY_MAX_FRACTION`, :data:`SWAY_MAX_ANGLE`).
    rope_margin, runway_margin : float
        How far outside the rope range and the runway an encoder reading is still taken
        as plausible, m (a real rope or trolley a little off the design's, not a broken
        encoder); ``rope_margin`` None: 10 % of the longest rope, at least 0.5 m
        (:data:`ROPE_MARGIN_FRACTION`, :data:`ROPE_MARGIN_MIN`).
    frozen_frames : int
        Identical sway frames in a row that mark the sensor frozen (0: not checked).
    arrive_tol : float
        Trolley error under which it is ``arrived``, m (from its stand-off point with
        ``regulate = "load"``).
    feedback : {"sensor", "always", "never"}
        When the regulator acts after a move: only with a sway sensor fitted (without one
        the feedforward's exact arrival is left alone), always (on the model's prediction
        when there is no sensor), or never.
    act_above, act_below : float
        The regulator starts when the swing the sway sensor sees beyond the nominal chain's
        (amplitude, from the variance over one period of the frames captured since the
        last move ended, less what the model predicts without wind or regulator, less the
        sensor's noise) exceeds
        ``act_above`` and hands back below ``act_below``; the feedforward then makes up,
        shaped, whatever the regulator left of the position (so the trolley ends exactly on
        target and does not hunt on sensor noise at standstill), m (an angle sensor's
        frames count as the rope length times the angle).
    v_floor_fraction, a_floor_fraction : float
        The lowest limits in force a limits change may set, as fractions of the design's
        ``v_max`` and ``a_max``, in (0, 1]. The stops and the runway guard brake at the
        acceleration in force, so ``a_floor`` bounds every stopping distance
        (:meth:`stop_distances`).
    law : {"lqr", "mpc"}
        The feedback law (:data:`~antisway.control.runtime_laws.RUNTIME_LAWS`).
    regulate : {"trolley", "load"}
        What is held on target under a steady push (the observer's wind force ``F``).
        ``"trolley"``: the regulator damps the swing about the chain's deflected
        equilibrium with the trolley on target, and the load hangs off it by the push.
        ``"load"``: the regulator damps it about the equilibrium with the *load* on
        target, and the trolley then stands off against the push by ``lean`` (m): the
        static deflection the sway frames show (their mean over the last period, by the
        design's deflection per newton), taken when the regulator hands back, and again,
        shaped, whenever at rest with the load calm (swing under ``act_below``) it departs
        from the one taken by more than ``act_below`` (a deadband: the trolley does not
        follow the frames' noise). Needs a sway sensor and an acting regulator.
    quick_stop : {"damp", "still"}
        What a held ``stop = 2`` does once the trolley rests: ``"damp"``, the quickest
        plan and the swing damper take out the swing the stop left within
        :attr:`hold_band` (:func:`~antisway.control.hold_kernels.hold_rate`); ``"still"``, nothing moves.
    plan : PlanTables, optional
        The planner's fixed-rope moves (:mod:`~antisway.control.plan_tables`): a move
        started from rest with the hoist still, at the design's limits and within the
        tables' ropes, is the tabulated planned move instead of the shaped profile (None:
        every move is shaped).
    """

    design: ControlDesign
    modes: FollowingModes
    runway: tuple
    rope_range: tuple
    hoist_v: float
    hoist_a: float
    speed_factor: float = 1.0
    accel_factor: float = 1.0
    rope_source: str = "planned"
    frozen_travel: float = 0.02
    position_timeout: float = 0.5
    rope_jump: float = 0.05
    rope_resync: float = 0.5
    sway_max: float | None = None
    rope_margin: float | None = None
    runway_margin: float = 0.5
    frozen_frames: int = 20
    arrive_tol: float = 1e-3
    feedback: str = "sensor"
    act_above: float = ACT_ABOVE
    act_below: float = ACT_BELOW
    v_floor_fraction: float = 0.01
    a_floor_fraction: float = 0.25
    law: str = "lqr"
    regulate: str = "trolley"
    quick_stop: str = "damp"
    plan: PlanTables | None = None

    def __post_init__(self):
        for name, choices in (("rope_source", ROPE_SOURCES),
                              ("feedback", ("sensor", "always", "never")),
                              ("law", FEEDBACK_LAWS), ("regulate", REGULATE),
                              ("quick_stop", QUICK_STOP_HOLDS)):
            if getattr(self, name) not in choices:
                raise ValueError(f"{name} must be one of {', '.join(choices)} "
                                 f"(got {getattr(self, name)!r})")
        lo, hi = (float(v) for v in self.runway)
        r_lo, r_hi = (float(v) for v in self.rope_range)
        if not (np.isfinite([lo, hi]).all() and lo < hi):
            raise ValueError(f"runway must be (min, max) with min < max m (got {self.runway!r})")
        if not (np.isfinite([r_lo, r_hi]).all() and 0 < r_lo <= r_hi):
            raise ValueError(f"rope_range must be (min, max) with 0 < min <= max m (got {self.rope_range!r})")
        # the defaults that depend on the crane, worked out here whichever path builds it
        sway = self.design.sensors.sway
        if self.rope_margin is None:
            object.__setattr__(self, "rope_margin", max(ROPE_MARGIN_MIN, ROPE_MARGIN_FRACTION * r_hi))
        if self.sway_max is None:
            object.__setattr__(self, "sway_max", SWAY_MAX_FRACTION * r_hi
                               if sway is None or sway.kind == "offset" else SWAY_MAX_ANGLE)
        for name in ("speed_factor", "accel_factor"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) >= 1.0):
                raise ValueError(f"{name} must be >= 1 (got {getattr(self, name)!r})")
        for name in ("hoist_v", "hoist_a"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) >= 0.0):
                raise ValueError(f"{name} must be >= 0 (got {getattr(self, name)!r})")
        for name in ("frozen_travel", "position_timeout", "rope_jump", "rope_resync", "sway_max",
                     "arrive_tol", "act_above", "act_below", "rope_margin", "runway_margin"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise ValueError(f"{name} must be > 0 (got {getattr(self, name)!r})")
        if self.act_below > self.act_above:
            raise ValueError(f"act_below must be <= act_above (got {self.act_below!r} > {self.act_above!r})")
        for name in ("v_floor_fraction", "a_floor_fraction"):
            if not (np.isfinite(getattr(self, name)) and 0.0 < getattr(self, name) <= 1.0):
                raise ValueError(f"{name} must be in (0, 1] (got {getattr(self, name)!r})")
        if not (isinstance(self.frozen_frames, int) and 0 <= self.frozen_frames <= 10_000):
            raise ValueError(f"frozen_frames must be an integer in [0, 10000] (got {self.frozen_frames!r})")
        self.design.drive.check_jerk_window(self.dt)
        if self.regulate == "load" and not self.acts:
            raise ValueError("regulate = 'load' needs a sway sensor and a regulator that acts "
                             "(feedback 'sensor' or 'always' with a sensor fitted): without them "
                             "the load's stand-off under a push is not observed")
        plan = self.plan
        if plan is not None:
            d = self.design
            if not (plan.dt == d.dt and plan.v_max == d.drive.v_max and plan.a_max == d.drive.a_max):
                raise ValueError(f"plan tables must be made for this drive: dt {d.dt!r} s, v_max "
                                 f"{d.drive.v_max!r} m/s, a_max {d.drive.a_max!r} m/s^2 (got "
                                 f"{plan.dt!r}, {plan.v_max!r}, {plan.a_max!r})")
            # what choosing a move reads, worked out at design time, not in a sample's step
            plan.reaches, plan.room  # noqa: B018

    @property
    def dt(self) -> float:
        return self.design.dt

    @property
    def acts(self) -> bool:
        """Whether the regulator may act at all: ``feedback = "always"``, or ``"sensor"``
        with a sway sensor fitted."""
        return self.feedback == "always" or (self.feedback == "sensor"
                                             and self.design.sensors.sway is not None)

    @cached_property
    def hold_band(self) -> float:
        """How far either way of where a quick stop brought the trolley to rest the regulator
        may take it while the stop is held, m (0 where the regulator never acts): the
        largest swing a stop can leave, ``2 a_max / omega^2`` at the slowest first mode
        (braking at ``a_max`` moves the load's rest by ``a_max / omega^2``, and the swing
        about it is at most that again; 0 with ``quick_stop = "still"``)."""
        if not self.acts or self.quick_stop == "still":
            return 0.0
        slowest = float(np.min(self.modes.omegas[:, 0]))
        return 2.0 * self.design.drive.a_max / (slowest * slowest)

    @property
    def v_floor(self) -> float:
        """The lowest speed limit a limits change may set, m/s."""
        return self.v_floor_fraction * self.design.drive.v_max

    @property
    def a_floor(self) -> float:
        """The lowest acceleration limit a limits change may set, m/s^2."""
        return self.a_floor_fraction * self.design.drive.a_max

    @property
    def worst_stop_distance(self) -> float:
        """The farthest a ``stop = 2`` travels from any state within the limits, m: full
        speed braked at the lowest acceleration a limits change may set, plus one sample and
        the drive lag's trail (``stop_distances()["quick"]``)."""
        return self.stop_distances()["quick"]

    @property
    def shaper_mean_delay(self) -> float:
        """The rope-following shaper's mean delay at the longest rope, s: how far its output
        lags a profile moving at constant speed, in time (the modes' cascade adds them)."""
        slowest = self.modes.omegas.min(axis=0)
        return float(np.sum(np.sum(self.modes.amplitudes * self.modes.phases, axis=1) / slowest))

    def stop_distances(self, a_max: float | None = None) -> dict:
        """The farthest each kind of stop travels from its onset, from any state within the
        limits, m.

        Each adds the drive's lag times ``v_max``: a lagging trolley trails the travel of
        the set-points sent by that much, and makes it up after they stop; and, for a
        jerk-limited drive, ``v_max (n - 1) dt / 2`` by which the averaged set-points sent
        trail the last stage's (:attr:`jerk_samples` ``n``).

        * ``quick`` (``stop = 2``): full speed braked at ``a_max``, plus one sample.
        * ``shaped`` (``stop = 1``): the shaped output trails the profile by at most
          ``v_max`` times the shaper's mean delay (:attr:`shaper_mean_delay`), and the
          profile then brakes at ``a_max`` (divided by ``accel_factor`` while hoisting);
          one sample more for the onset.
        * ``fault`` (the trolley unmeasured for ``position_timeout``): that long at
          ``v_max``, one sample to trip, then a shaped stop.
        * ``hold``: a quick stop held, the regulator damping the swing it left within
          :attr:`hold_band` of where the trolley came to rest (and the runway's slack).

        Parameters
        ----------
        a_max : float, optional
            The acceleration limit in force, m/s^2 (default the lowest a limits change may
            set, :attr:`a_floor`: the bound over every state).

        Returns
        -------
        dict of float
            ``quick``, ``shaped``, ``fault``, ``hold``, m.
        """
        v, dt = self.design.drive.v_max, self.dt
        a = self.a_floor if a_max is None else float(a_max)
        if not (math.isfinite(a) and self.a_floor <= a <= self.design.drive.a_max):
            raise ValueError(f"a_max must lie in [{self.a_floor:g}, {self.design.drive.a_max:g}] "
                             f"m/s^2 (got {a_max!r})")
        trail = v * self.design.drive.model_lag(dt)  # the lag, and the average's trail
        shaped = (v * self.shaper_mean_delay + v * v / (2.0 * a / self.accel_factor) + v * dt
                  + trail)
        quick = v * v / (2.0 * a) + v * dt + trail
        return {"quick": quick, "shaped": shaped, "fault": v * (self.position_timeout + dt) + shaped,
                "hold": quick + (self.hold_band + RUNWAY_SLACK if self.hold_band > 0.0 else 0.0)}

    @property
    def jerk_samples(self) -> int:
        """Samples the set-points are averaged over before they are sent: the least ``n``
        with ``2 a_max / (n dt) <= jerk_max`` (1 without a jerk limit)."""
        return self.design.drive.jerk_samples(self.dt)

    @property
    def window_frames(self) -> int:
        """Sway frames held to judge the swing: one period at the longest rope."""
        sway = self.design.sensors.sway
        if sway is None:
            return 1
        slowest = float(np.min(self.modes.omegas[:, 0]))
        return int(math.ceil(2.0 * math.pi / slowest / (sway.frame_samples(self.dt) * self.dt))) + 1

    @property
    def settle_samples(self) -> int:
        """Samples after the profile stops until the shaper has drained (at the longest rope)."""
        return self.modes.longest_delay(self.design.dt) + 2


def hoist_margins(modes: FollowingModes, hoist_v: float, rope_range) -> tuple:
    """Factors by which the profile's limits are divided while the hoist moves.

    The shaped position reads the profile at delayed times ``tau_i(t)``; while the rope
    shortens at ``v_h`` they run faster than time, ``tau_i' = omega(now) / omega(then)``
    for each mode's impulse (a rope ``v_h`` times the impulse's delay longer then). The
    shaped speed is at most the profile's times the amplitude-weighted mean of those
    rates, multiplied over the modes; the speed factor is its largest value over the
    hoisting range. The acceleration of a shaped move has slack of its own (the impulses
    split each ramp), so the same factor is used for it; the final stage and the re-aim
    of :class:`RuntimeController` cover what is left.

    Parameters
    ----------
    modes : FollowingModes
        The shaper's modes over rope length.
    hoist_v : float
        Hoist speed limit, m/s (0: no hoisting).
    rope_range : (float, float)
        Shortest and longest rope, m.

    Returns
    -------
    speed_factor, accel_factor : float
    """
    lo, hi = rope_range
    if hoist_v <= 0.0 or hi <= lo:
        return 1.0, 1.0
    worst = 1.0
    for rope in np.linspace(lo, hi, 64):
        now = modes.omega_at(float(rope))
        factor = 1.0
        for k in range(modes.n_modes):
            mean = 0.0
            for phase, amp in zip(modes.phases[k], modes.amplitudes[k]):
                then = min(hi, float(rope) + hoist_v * float(phase) / now[k])
                mean += float(amp) * now[k] / modes.omega_at(then)[k]
            factor *= mean
        worst = max(worst, factor)
    return worst, worst


@dataclass
class Inputs:
    """One sample's inputs (NaN where a reading is missing).

    Parameters
    ----------
    trolley, rope : float
        Encoders, m.
    sway : float
        A sway frame arriving now (m, or rad), NaN: it dropped out.
    sway_age : int
        Samples since that frame's capture; -1: no frame this sample.
    mode : int
        :data:`TARGET` or :data:`OPERATOR` (any other: the current mode kept, status
        ``target_rejected``).
    target : float
        Trolley target, m (target mode); NaN: no target this sample, the current one kept.
    speed : float
        Joystick speed request, m/s (operator mode).
    hoist_mode : int
        0: go to ``hoist_target``; 1: follow ``hoist_speed`` (any other: the current mode
        kept, status ``hoist_rejected``).
    hoist_target, hoist_speed : float
        m (NaN: none this sample, the current one kept), m/s.
    stop : int
        0 run; 1 stop shaped; 2 stop now (any other code: 1).
    v_max, a_max : float
        Trolley limits in force, m/s, m/s^2.
    """

    trolley: float
    rope: float
    sway: float = math.nan
    sway_age: int = -1
    mode: int = TARGET
    target: float = math.nan
    speed: float = 0.0
    hoist_mode: int = 0
    hoist_target: float = math.nan
    hoist_speed: float = 0.0
    stop: int = 0
    v_max: float = math.nan
    a_max: float = math.nan


class _Hoist:
    """The hoist's state as :func:`~antisway.control.hoist_kernel.hoist_step` keeps it."""

    def __init__(self, rope: float):
        self.numbers = [float(rope), 0.0, float(rope), 0.0]  # HOIST_STATE[0]
        self.flags = [0, 0]                                  # HOIST_STATE[1]
        self.profile = [0.0] * len(PROFILE_LAYOUT)
        self.brake = [0.0] * len(PROFILE_LAYOUT)

    H = property(lambda self: self.numbers[0], doc="The hoist's reference, m.")
    h = property(lambda self: self.numbers[1], doc="Its speed, m/s.")
    target = property(lambda self: self.numbers[2], doc="Its target, m.")
    setpoint = property(lambda self: self.numbers[3], doc="The set-point sent, m/s.")
    mode = property(lambda self: self.flags[0], doc="The hoist mode in force.")
    planned = property(lambda self: self.flags[1] != 0, doc="Its profile is planned.")
    t_end = property(lambda self: self.profile[10], doc="When the profile ends, s.")
    rests_at = property(lambda self: self.profile[3], doc="Where the profile ends, m.")


@dataclass
class _History:
    z: list = field(default_factory=list)
    P: list = field(default_factory=list)
    y: list = field(default_factory=list)
    rope: list = field(default_factory=list)
    alpha: list = field(default_factory=list)
    nom: list = field(default_factory=list)


class RuntimeController:
    """The runtime controller of one crane.

    Parameters
    ----------
    rd : RuntimeDesign
    trolley, rope : float
        The first encoder readings, m (the crane at rest there).
    """

    def __init__(self, rd: RuntimeDesign, trolley: float, rope: float):
        d = rd.design
        self.rd, self.d, self.dt = rd, d, d.dt
        if not (math.isfinite(trolley) and math.isfinite(rope) and rope > 0.0):
            raise ValueError(f"the first readings must be finite (trolley {trolley!r} m, rope {rope!r} m)")
        self.v_max, self.a_max = d.drive.v_max, d.drive.a_max
        self.m, self.ma = d.n_states, d.n_states + 1
        sway = d.sensors.sway
        self.delay = sway.delay_samples(self.dt) if sway is not None else 0
        self.frame_samples = sway.frame_samples(self.dt) if sway is not None else 0
        self.check_frozen_sway = (sway is not None and rd.frozen_frames > 0
                                  and sway.noise > sway.quantum)
        self.act = rd.acts
        self.law = RUNTIME_LAWS[rd.law](d)
        self.k = 0
        # the trolley's reference
        self.origin = trolley
        self._su = [float(trolley), 0.0]  # trolley_kernel.REFERENCE_STATE
        self._ref_flags = [0, 0]
        self._aim = [0.0]
        self._prof = [0.0] * len(PROFILE_LAYOUT)
        self._brake = [0.0] * len(PROFILE_LAYOUT)
        self.X = float(trolley)
        self._cmd = [float(trolley), 0.0]  # the target in force m, the stop's direction
        self._cmd_flags = [TARGET, 0]      # the mode in force, the stop in force
        self._said = [0, 0, 0, 0]
        self.rest_samples = rd.settle_samples + 1  # at rest from the start
        self.last_S = trolley
        self.was_hoisting = False
        self.stream = FollowingStream(rd.modes, self.dt)
        self.stream.push(0.0, rope)
        # rope_rate_offset's: the ideal load m, m/s, the offset m, the last shaped position m;
        # a restart, at this speed
        self._rate = [float(trolley), 0.0, 0.0, float(trolley)]
        self._rate_reset = [0, 0.0]
        self.r = 0.0           # the last stage's set-point, m/s
        self.sent = 0.0        # the set-point sent: the average of the last n of them
        self.jerk_buf = [0.0] * rd.jerk_samples
        self.D = trolley       # where the drive comes to rest on the commands so far, m
        self.lean = 0.0        # and + lean: the stand-off under a push (regulate = "load"), m
        self.was_acting = False
        self._cut = [0]  # the limiter kernel's flag: the request was cut
        self._hold = [0.0] * 12  # stop_hold's (held, stopped, ends), hold_rate's (phase, plan)
        self._limits = [0.0, 0.0]  # the limits kernel's answer
        self.hoist = _Hoist(rope)
        # measurements
        self._rope = [float(rope), float(rope), 0.0, 0.0]  # encoder_kernels.ROPE_STATE
        self._trolley = [float(trolley), 0.0, 0.0, 0.0]    # encoder_kernels.TROLLEY_STATE
        self._fault = [0]
        self._reading = [0, 0, 0, 0]
        self.sway_age = 0
        self.sway_last, self.sway_same = math.nan, 0
        self.win = np.zeros(rd.window_frames)
        self.ring = [0, -1]  # push_frame's: the next slot, the frames since the last move
        self.was_engaged = True  # at rest from the start
        self.swing_seen = False  # the swing has been judged since the start (a first frame)
        # observer
        z = np.zeros(self.ma)
        z[d.x_index] = trolley
        P = np.eye(self.ma) * 1e-10
        P[-1, -1] = 1.0
        self.z, self.P = z, P.reshape(-1)  # the covariance row after row, as the kernels take it
        self._kernels = _observer_kernels()
        self._omegas = np.ascontiguousarray(rd.modes.omegas, float).reshape(-1)
        self._mode_ropes = np.ascontiguousarray(rd.modes.ropes, float)
        self._frames = np.zeros(1)
        self._taken = [0]
        self._zn1 = np.zeros(self.m)
        self._flat = _flat_tables(d)
        ma = self.ma
        self._work = dict(z1=np.zeros(ma), tmp=np.zeros(ma * ma), p1=np.zeros(ma * ma),
                          row=np.zeros(ma), ph=np.zeros(ma))
        H = self.delay + 1
        self.hist = _History([None] * H, [None] * H, [math.nan] * H, [rope] * H, [0.0] * H,
                             [0.0] * H)
        self.zn = np.zeros(self.m)
        self._nom_held = np.zeros(1, dtype=np.int64)  # nominal_step's: acted, not yet calm
        self._tab_cache = None
        self.planned = None    # the tabulated planned move under way (PlannedDriveMove)
        self.plan_k0 = 0       # the sample it started at

    # --- tables ----------------------------------------------------------------------

    def _tab(self, rope):
        """The design's tables at ``rope`` m
        (:func:`~antisway.control.observer_kernels.tables_at`; the last rope's kept: at a
        fixed rope, and between the encoder's steps, it is asked for again and again). Its
        ``"Phi"`` and ``"Qd"`` are views of the flat ``"phi"`` and ``"qd"`` the kernels take."""
        cached = self._tab_cache
        if cached is not None and cached[0] == rope:
            return cached[1]
        d, ma, nl = self.d, self.ma, self.d.n_links
        out = {"phi": np.zeros(ma * ma), "Gamma": np.zeros(ma), "K": np.zeros(ma - 1),
               "equilibrium": np.zeros(ma - 1), "sway_arms": np.zeros(nl),
               "load_arms": np.zeros(nl), "qd": np.zeros(ma * ma)}
        self._kernels["tables_at"](float(rope), d.ropes, d.ropes.size, ma, nl, *self._flat,
                                   out["phi"], out["Gamma"], out["K"], out["equilibrium"],
                                   out["sway_arms"], out["load_arms"], out["qd"], np.zeros(1))
        out["Phi"], out["Qd"] = out["phi"].reshape(ma, ma), out["qd"].reshape(ma, ma)
        self._tab_cache = (rope, out)
        return out

    # --- one sample ------------------------------------------------------------------

    def step(self, inp: Inputs):
        """One sample: readings and commands in; ``(trolley set-point m/s, hoist set-point
        m/s, status bits)`` out.

        The stages, in order: the limits, the rope and trolley encoders' monitors, the
        commands, the hoist, the trolley's rigid profile, the rope-following shaping, the
        observer, the feedback law, the limiter; each returns the status bits it sets.

        What a set-point means to the drive. The controller assumes a speed-controlled
        drive whose speed reference ramps linearly from the previous set-point ``r_{k-1}``
        to this one ``r_k`` over the next sample (and a lag, if the design has one, after
        it), so the trolley travels ``(r_{k-1} + r_k) dt / 2`` over the sample; the
        set-points' rate ``(r_k - r_{k-1}) / dt`` is within ``a_max``; it may step from one
        sample to the next by up to ``2 a_max`` without a jerk limit, and by at most
        ``jerk_max dt`` with one (``Drive.jerk_max``: the set-points sent are then the
        average of the last :attr:`RuntimeDesign.jerk_samples`). A drive that holds each
        set-point for the sample instead travels ``r_k dt``: the travel still sums to the
        target, but its path runs half a sample ahead of the model's.

        Parameters
        ----------
        inp : Inputs
            This sample's readings and commands.

        Returns
        -------
        trolley, hoist : float
            Velocity set-points, m/s.
        status : int
            :data:`RUNTIME_STATUS` bits.
        """
        dt = self.dt
        t_now = self.k * dt
        status, replan = self._limits_stage(inp)
        s, rope = self._rope_stage(inp)
        status |= s
        s, y_x, x_ok, recovered = self._trolley_stage(inp)
        status |= s
        s, request, stop, onset, changed = self._command_stage(inp)
        status |= s
        replan = replan or recovered or changed
        status |= self._hoist_step(inp, stop, rope, t_now)
        fv, fa, started = self._hoisting_factors(t_now)
        planning, replan = self._plan_stage(stop, replan or started, rope, t_now)
        if planning:
            r_ff = self._planned_stage(rope, t_now)
        else:
            replan = self._profile_stage(stop, onset, replan, request, fv, fa, t_now)
            r_ff = self._shaping_stage(stop, rope)
        # observer: this sample's readings, a late frame fused at its capture
        self._observe(inp, y_x, rope)
        status |= self._sway_status
        s, r_req, engaged, acting, swing, tab = self._law_stage(stop, r_ff, rope)
        status |= s
        # the last stage: the limits in force, no reversal while stopping
        r_new, limited = self._limit(r_req, stop)
        status |= self._advance_stage(r_new, limited, stop, acting, engaged, swing, tab)
        if swing >= 0.0:
            self.swing_seen = True
        if (self.mode == TARGET and engaged and not acting and x_ok and self.swing_seen
                and abs(inp.trolley - self._goal(0.0)) <= self.rd.arrive_tol):
            status |= RUNTIME_STATUS["arrived"]
        self.k += 1
        return self.sent, self.hoist.setpoint, status

    # --- the stages of a sample ---------------------------------------------------------

    def _limits_stage(self, inp):
        """A limit change that keeps within the design and can still stop: (status, replan)."""
        rd, d, S = self.rd, self.d, RUNTIME_STATUS
        lo, hi = self.rd.runway
        code = accept_limits(float(inp.v_max), float(inp.a_max), self.v_max, self.a_max,
                             rd.v_floor, d.drive.v_max, rd.a_floor, d.drive.a_max, self.r,
                             self.D, self.dt, float(lo), float(hi), RUNWAY_SLACK, self._limits)
        if code == 2:
            return S["limits_rejected"], False
        if code == 1:
            self.v_max, self.a_max = self._limits
            return S["limits_changed"], True
        return 0, False

    @property
    def rope_est(self) -> float:
        """The rope estimate, m."""
        return self._rope[0]

    @property
    def fault(self) -> bool:
        """The fault stop of the trolley encoder's timeout is set."""
        return self._fault[0] != 0

    def _rope_stage(self, inp):
        """The rope encoder's monitor (range, frozen, jumps;
        :func:`~antisway.control.encoder_kernels.rope_reading`): (status, rope estimate m)."""
        rd, S = self.rd, RUNTIME_STATUS
        lo, hi = rd.rope_range
        code = rope_reading(float(inp.rope), self.hoist.setpoint, self.dt, float(lo), float(hi),
                            float(rd.rope_margin), float(rd.frozen_travel), float(rd.rope_jump),
                            float(rd.rope_resync), self._rope)
        status = S["rope_invalid"] if code == 1 else (S["rope_jump"] if code == 2 else 0)
        return status, self.rope_est

    def _trolley_stage(self, inp):
        """The trolley encoder's monitor (range, frozen, the position timeout's fault stop;
        :func:`~antisway.control.encoder_kernels.trolley_reading`): (status, the reading the
        observer takes or NaN, reading good, fault cleared)."""
        rd, S = self.rd, RUNTIME_STATUS
        r_lo, r_hi = rd.runway
        out = self._reading
        trolley_reading(float(inp.trolley), self.sent, self.dt, float(r_lo), float(r_hi),
                        float(rd.runway_margin), float(rd.frozen_travel),
                        float(rd.position_timeout), self._trolley, self._fault, out)
        status = ((S["trolley_invalid"] if out[1] else 0) | (S["trolley_frozen"] if out[2] else 0)
                  | (S["fault_stop"] if self._fault[0] else 0))
        x_ok = out[0] != 0
        return status, (inp.trolley if x_ok else math.nan), x_ok, out[3] != 0

    target = property(lambda self: self._cmd[0], doc="The target in force, m.")
    stop_dir = property(lambda self: self._cmd[1], doc="The stop's direction, +1, -1 or 0.")
    mode = property(lambda self: self._cmd_flags[0], doc="The trolley's mode in force.")
    stop_kind = property(lambda self: self._cmd_flags[1], doc="The stop in force, 0, 1 or 2.")

    def _command_stage(self, inp):
        """Mode, target, operator speed and stop
        (:func:`~antisway.control.runtime_kernels.commands`): (status, speed request m/s,
        stop kind, a stop's first sample, a changed command)."""
        r_lo, r_hi = self.rd.runway
        S, said = RUNTIME_STATUS, self._said
        mode = int(inp.mode) if inp.mode in (TARGET, OPERATOR) else -1  # -1: unknown
        stop = int(inp.stop) if inp.stop in (0, 1, 2) else -1
        request = commands(mode, float(inp.target), float(inp.speed), stop, self.fault, self.r,
                           float(r_lo), float(r_hi), self._cmd, self._cmd_flags, said)
        if said[3]:
            self._resync()
        stop = self.stop_kind
        status = (S["target_rejected"] if said[0] else 0) | (S["stopping"] if stop else 0)
        return status, request, stop, bool(said[2]), bool(said[1])

    def _hoisting_factors(self, t_now):
        """The profile's speed and acceleration divisors while the rope shortens, and whether
        that started now: (fv, fa, started)."""
        rd = self.rd
        # only a shortening rope makes the shaped set-point run ahead of the profile
        hz = self.hoist
        hoisting = (hz.h < 0.0 or hz.setpoint < 0.0
                    or (hz.planned and hz.t_end > t_now and hz.rests_at < hz.H))
        started = hoisting and not self.was_hoisting  # the limits the profile keeps to change
        self.was_hoisting = hoisting
        return (rd.speed_factor if hoisting else 1.0), (rd.accel_factor if hoisting else 1.0), started

    S = property(lambda self: self._su[0], lambda self, v: self._su.__setitem__(0, float(v)),
                 doc="The rigid reference's position, m.")
    u = property(lambda self: self._su[1], lambda self, v: self._su.__setitem__(1, float(v)),
                 doc="Its speed, m/s.")
    aim = property(lambda self: self._aim[0], lambda self, v: self._aim.__setitem__(0, float(v)),
                   doc="The profile aims at the goal plus this, m (the travel the last stage cut).")
    releaned = property(lambda self: self._ref_flags[1] != 0,
                        lambda self, v: self._ref_flags.__setitem__(1, int(bool(v))),
                        doc="The stand-off was taken anew: the profile plans to it.")

    def _profile_stage(self, stop, onset, replan, request, fv, fa, t_now):
        """The trolley's rigid profile, one sample on (a stop, the target, or the operator's
        speed kept to the runway; :func:`~antisway.control.trolley_kernel.trolley_reference`);
        returns ``replan`` as this stage leaves it."""
        r_lo, r_hi = self.rd.runway
        return trolley_reference(
            int(stop), bool(onset), int(self.mode), bool(replan), float(request), float(fv),
            float(fa), float(t_now), self.dt, self.v_max, self.a_max, float(r_lo), float(r_hi),
            self.X, self.D, self.r, self.was_acting, self.target, self.lean, self._su,
            self._prof, self._ref_flags, self._aim, self._brake)

    def _plan_stage(self, stop, replan, rope, t_now):
        """The tabulated planned move: started on a new target from rest with the hoist
        still and the design's limits in force, and handed to the shaper when anything
        interrupts it (a stop, a new target or mode, new limits, the hoist, a fault);
        returns (this sample moves by the plan, replan)."""
        tables = self.rd.plan
        if tables is None:
            return False, replan
        hz = self.hoist
        still = (hz.h == 0.0 and hz.setpoint == 0.0
                 and (not hz.planned or hz.t_end <= t_now))
        if self.planned is not None:
            if stop or replan or self.mode != TARGET or not still:
                self._hand_over(rope)
                return False, True
            return True, False
        at_rest = (self.u == 0.0 and abs(self.X - self.S) <= 1e-9 and abs(self.r) <= 1e-12
                   and self.rest_samples > self.rd.settle_samples)
        if not (replan and stop == 0 and self.mode == TARGET and still and at_rest
                and not self.was_acting and self.v_max == self.d.drive.v_max
                and self.a_max == self.d.drive.a_max):
            return False, replan
        table_rope = self._shaper_rope(rope)
        if not float(tables.edges[0]) <= table_rope <= float(tables.edges[-1]):
            return False, replan
        aim = self.X - (self.D + 0.5 * self.r * self.dt)
        if abs(aim - self.aim) > 1e-9:
            self.aim = aim
        self.releaned = False
        r_lo, r_hi = self.rd.runway
        goal = self._goal(self.aim)
        room = tables.room
        if not r_lo + room <= goal <= r_hi - room:
            return False, replan  # onto a runway end: the shaper, whose arrival the guard allows
        move = tables.choose(table_rope, goal - self.X)
        if move is None:
            return False, replan
        self.planned, self.plan_k0 = move, self.k
        return True, False

    def _planned_stage(self, rope, t_now):
        """One sample of the planned move: its set-point, m/s. At its end the reference
        rests where it arrived, and the shaper restarts there."""
        dt = self.dt
        move = self.planned
        m = self.k - self.plan_k0 + 1
        r_ff = self.rd.plan.speed(move, m)
        self.X = self.X + r_ff * dt
        self.S, self.u, self.last_S = self.X, r_ff, self.X
        self.rest_samples = 0
        if m >= move.samples:
            self.planned = None
            self.origin = self.X
            self.stream = FollowingStream(self.rd.modes, dt)
            self.stream.push(0.0, self._shaper_rope(rope))
            self._rate_reset = [1, 0.0]
            self.u = 0.0
            rigid_plan(self._prof, float(t_now), self.X, 0.0, self.X, self.v_max, self.a_max)
            self._ref_flags[0] = 1
            self.rest_samples = self.rd.settle_samples + 1
        return r_ff

    def _hand_over(self, rope):
        """An interrupted planned move handed to the rope-following shaper at the plan's
        speed: the stream's history is filled with a past at that speed, so its output
        goes on from the reference without a step, and the profile re-plans from there."""
        dt, v = self.dt, self.u
        stream = FollowingStream(self.rd.modes, dt)
        n = stream.size
        rope_now = self._shaper_rope(rope)
        y = 0.0
        for j in range(n):
            y = stream.push(-v * dt * (n - 1 - j), rope_now)
        self.stream = stream
        self.origin = self.X - y
        self.S = self.last_S = self.origin
        self._rate_reset = [1, v]
        self.planned = None
        self._ref_flags[0] = 0

    def _shaper_rope(self, rope):
        """The rope the shaper follows next sample, m (the hoist's plan, or the encoder)."""
        if self.rd.rope_source == "planned":
            return self.hoist.H
        return rope + self.hoist.setpoint * self.dt

    def _shaping_stage(self, stop, rope):
        """The profile through the rope-following shaper: the feedforward set-point, m/s."""
        if stop == 2:
            return 0.0
        dt = self.dt
        moving = self.u != 0.0 or self.S != self.last_S
        self.rest_samples = 0 if moving else self.rest_samples + 1
        follows = self._shaper_rope(rope)
        shaped = self.origin + self.stream.push(self.S - self.origin, follows)
        reset, speed = self._rate_reset
        X_next = rope_rate_offset(shaped, follows, self.hoist.setpoint, self._omega(follows), dt,
                                  ROPE_RATE_SMOOTH, bool(reset), speed, self._rate)
        self._rate_reset = [0, 0.0]
        r_ff = (X_next - self.X) / dt
        self.X = X_next
        self.last_S = self.S
        return r_ff

    def _law_stage(self, stop, r_ff, rope):
        """Feedback once the move is over, with hysteresis on the swing: (status, requested
        set-point m/s, engaged, acting, swing m, the tables at ``rope``)."""
        rd, d = self.rd, self.d
        status = 0
        engaged = (stop == 0 and self.rest_samples > 1 and abs(self.X - self.S) <= 1e-9
                   and abs(r_ff) <= 1e-9)
        tab = self._tab(rope)
        r_req = r_ff
        if engaged:
            status |= RUNTIME_STATUS["engaged"]
        if engaged and not self.was_engaged:
            # a move just ended: its swing is judged on the frames from now on (during a
            # move a plant off the nominal one departs from the model's swing by more than
            # it will leave)
            self.ring[1] = 0
        self.was_engaged = engaged
        acting = False
        swing, frames = self._swing(rope) if self.act else (0.0, 0.0)
        lo, hi = rd.runway
        held = stop_hold(int(stop), self.fault, self.r, self.D, rd.hold_band, float(lo),
                         float(hi), self._hold)
        lost = bool(self._sway_status & RUNTIME_STATUS["sway_lost"])
        held_rate = 0.0
        if held and self.act:
            # a quick stop at rest: the swing it left taken out by the quickest plan, then
            # damped, about where the trolley stopped
            err = np.zeros(self.m)
            regulated_error(self.m, d.x_index, self.z, tab["equilibrium"], 0.0, 0.0,
                            self._hold[1], False, err)
            held_rate = hold_rate(self.m, d.n_links, d.x_index, tab["load_arms"], err,
                                  float(self._omega(rope)), self.a_max, self.v_max,
                                  float(d.drive.lag), self.D, self.dt, lost, DAMPER["gain"],
                                  DAMPER["return"], DAMPER["track"], damper_lead(d), self._hold)
            acting = not lost
        elif engaged and self.act:
            # a steady push: the chain at its deflected equilibrium, and the trolley on
            # target, or standing off so that the load is (less the stand-off already taken)
            err = np.zeros(self.m)
            regulated_error(self.m, d.x_index, self.z, tab["equilibrium"], self.lean, self.aim,
                            self.X, rd.regulate == "load", err)
            acting = swing > rd.act_above or (self.was_acting and swing > rd.act_below)
            if rd.regulate == "load":
                self._take_lean(acting, swing, frames, tab)
        if acting and held:
            r_req = self.r + held_rate * self.dt
        elif acting:
            rate, fallback = self.law.rate(self.k, not self.was_acting, err, tab, rope,
                                           self._omega(rope), self.r,
                                           self.v_max, self.a_max)
            r_req = self.r + rate * self.dt
            if fallback:
                status |= RUNTIME_STATUS["mpc_fallback"]
        return status, r_req, engaged, acting, swing, tab

    def _take_lean(self, acting, swing, frames, tab):
        """``regulate = "load"``: the stand-off under the push the frames show, taken when
        the regulator hands back or at rest with the load calm
        (:func:`~antisway.control.regulator_kernels.stand_off`)."""
        d = self.d
        lost = bool(self._sway_status & RUNTIME_STATUS["sway_lost"])
        self.lean = stand_off(d.n_links, d.x_index, tab["sway_arms"], tab["equilibrium"],
                              float(frames), float(swing), self.lean, bool(acting),
                              self.was_acting, self.rd.act_below, lost, self._taken)
        if self._taken[0]:
            self.releaned = True

    def _goal(self, aim):
        """Where the profile comes to rest for the target, m: ``target + lean`` kept to the
        runway, plus ``aim`` (the travel the last stage cut, so that the trolley itself
        arrives there; ``aim = 0``: where the trolley is to arrive)."""
        r_lo, r_hi = self.rd.runway
        goal = self.target + self.lean
        return (r_lo if goal < r_lo else (r_hi if goal > r_hi else goal)) + aim

    def _advance_stage(self, r_new, limited, stop, acting, engaged, swing, tab):
        """The limited set-point taken: distance, the observer's prediction, the nominal
        chain; returns the status bits (limited, acting)."""
        rd, dt, S = self.rd, self.dt, RUNTIME_STATUS
        status = 0
        self.D += 0.5 * (self.r + r_new) * dt
        self.was_acting = acting
        if limited and not stop:
            status |= S["limited"]
        buf = self.jerk_buf
        self.sent = jerk_average(buf, len(buf), self.k % len(buf), float(r_new))
        # the model's input: the last stage's rate (its lag stands in for the average)
        alpha = (r_new - self.r) / dt
        self._predict(tab, alpha)
        self.hist.alpha[self.k % len(self.hist.alpha)] = alpha
        # the nominal chain: what the commands other than the regulator's do to it in still
        # air; rest while the regulator owns the swing, until the load is calm after it, or
        # while the load is at rest (the frames are then judged as they are, and nothing
        # drifts over a shift)
        calm = engaged and 0.0 <= swing < rd.act_below
        self._kernels["nominal_step"](self.m, self.ma, tab["phi"], tab["Gamma"], self.zn,
                                      0.0 if acting else float(alpha), bool(acting), bool(calm),
                                      self._nom_held, self._zn1)
        self.r = r_new
        if acting:
            status |= S["acting"]
        return status

    # --- pieces ----------------------------------------------------------------------

    def _swing(self, rope):
        """The frames of the last period at ``rope`` beyond the nominal chain's
        (:func:`~antisway.control.regulator_kernels.frame_swing`): the swing's amplitude (m;
        an angle's times the rope), and their mean (the sensor's unit); (-1, 0) until a
        period of frames has come in since the last move ended ((0, 0) without a sway
        sensor)."""
        if self.frame_samples == 0:
            return 0.0, 0.0
        frames = self._frames
        amp = self._kernels["frame_swing"](self._omega(rope), self.frame_samples * self.dt,
                                          self.win, len(self.win), self.ring[0], self.ring[1],
                                          self.d.sensors.sway.variance, frames)
        if amp >= 0.0 and self.d.sensors.sway.kind == "angle":
            amp *= rope  # an angle's swing counts at the hook
        return amp, float(frames[0])

    def _omega(self, rope):
        """The first mode's frequency at ``rope`` m, rad/s
        (:func:`~antisway.control.regulator_kernels.first_omega`)."""
        modes = self.rd.modes
        return self._kernels["first_omega"](float(rope), self._mode_ropes, self._mode_ropes.size,
                                            self._omegas, modes.n_modes)

    def _resync(self):
        """After a stop that left the reference: restart it where the trolley is."""
        x = self.D + 0.5 * self.r * self.dt
        self.origin = x
        self.S, self.u, self.X = x, 0.0, x
        self.stream = FollowingStream(self.rd.modes, self.dt)
        self.stream.push(0.0, self.rope_est)
        self._rate_reset = [1, 0.0]
        self.last_S = x
        self._ref_flags[0] = 0

    def _limit(self, r_req, stop):
        """The set-point sent (:func:`~antisway.control.runtime_kernels.limit_setpoint`) and
        whether the request was cut."""
        lo, hi = self.rd.runway
        if self._hold[0] != 0.0:  # the quick stop's hold: both ways, within its ends
            stop, lo, hi = 0, self._hold[2], self._hold[3]
        r1 = limit_setpoint(float(r_req), int(stop), self.r, self.D, self.stop_dir, self.v_max,
                            self.a_max, self.dt, float(lo), float(hi), RUNWAY_SLACK, self._cut)
        return r1, bool(self._cut[0])

    def _hoist_step(self, inp, stop, rope, t_now):
        """The hoist one sample on (:func:`~antisway.control.hoist_kernel.hoist_step`); its
        status bits."""
        rd, hz = self.rd, self.hoist
        lo, hi = rd.rope_range
        code = int(inp.hoist_mode) if inp.hoist_mode in (0, 1) else -1  # -1: unknown
        rejected = hoist_step(code, float(inp.hoist_target),
                              float(inp.hoist_speed), bool(stop), float(t_now), self.dt,
                              float(rd.hoist_v), float(rd.hoist_a), float(lo), float(hi),
                              hz.numbers, hz.flags, hz.profile, hz.brake)
        return RUNTIME_STATUS["hoist_rejected"] if rejected else 0

    def _observe(self, inp, y_x, rope):
        d, S = self.d, RUNTIME_STATUS
        hist = self.hist
        H = len(hist.z)
        k = self.k
        i = k % H
        hist.z[i], hist.P[i], hist.y[i], hist.rope[i] = self.z.copy(), self.P.copy(), y_x, rope
        hist.nom[i] = float(self._tab(rope)["sway_arms"] @ self.zn[:d.n_links])
        self._sway_status = 0
        self.sway_age += 1
        age = inp.sway_age
        fused = False
        if d.sensors.sway is not None and age >= 0:
            value = inp.sway
            ok = (age < H and age <= k and math.isfinite(value)
                  and abs(value) <= self.rd.sway_max)
            if ok and self.check_frozen_sway:
                self.sway_same = self.sway_same + 1 if value == self.sway_last else 0
                self.sway_last = value
                if self.sway_same >= self.rd.frozen_frames - 1:
                    ok = False
            if not ok and not math.isnan(value):
                self._sway_status |= S["sway_invalid"]
            if ok:
                j = k - age
                h = j % H
                z, P = hist.z[h].copy(), hist.P[h].copy()
                self._update_x(z, P, hist.y[h])
                row = np.zeros(self.ma)
                row[:d.n_links] = self._tab(hist.rope[h])["sway_arms"]
                self._kernels["kf_update"](self.ma, z, P, row, float(value),
                                           d.sensors.sway.variance, self._work["ph"])
                self.sway_age = age
                push_frame(self.win, len(self.win), self.ring, float(value - hist.nom[h]))
                for q in range(j + 1, k + 1):
                    p = (q - 1) % H
                    self._predict_on(z, P, self._tab(hist.rope[p]), hist.alpha[p])
                    hist.z[q % H], hist.P[q % H] = z.copy(), P.copy()
                    self._update_x(z, P, hist.y[q % H])
                self.z, self.P = z, P
                fused = True
        if not fused:
            self._update_x(self.z, self.P, y_x)
        if d.sensors.sway is not None and self.sway_age > self.frame_samples + self.delay + 1:
            self._sway_status |= S["sway_lost"]

    def _update_x(self, z, P, y):
        """``z``, ``P`` updated in place with a trolley reading ``y`` m (none if NaN)."""
        w = self._work
        self._kernels["kf_trolley"](self.ma, self.d.x_index, z, P, float(y),
                                    self.d.sensors.trolley_variance, not math.isnan(y),
                                    w["row"], w["ph"])

    def _predict_on(self, z, P, tab, alpha):
        """``z``, ``P`` predicted in place one sample on at the trolley's acceleration
        ``alpha`` m/s^2."""
        w = self._work
        self._kernels["kf_predict"](self.ma, z, P, tab["phi"], tab["Gamma"], tab["qd"],
                                    float(alpha), w["z1"], w["tmp"], w["p1"])

    def _predict(self, tab, alpha):
        self._predict_on(self.z, self.P, tab, alpha)

    @property
    def estimate(self):
        """The observer's state: the model's states and the wind force (N)."""
        return self.z.copy()



def _observer_kernels() -> dict:
    """The observer's kernels and the mode table's lookup, compiled (the same arithmetic as
    they read and as the C)."""
    return {fn.__name__: compiled(fn) for fn in (tables_at, kf_predict, kf_update, kf_trolley,
                                                  frame_swing, nominal_step, first_omega)}


def _flat_tables(d: ControlDesign) -> tuple:
    """The design's tables, each flat, in :func:`~antisway.control.observer_kernels.tables_at`'s
    order."""
    return tuple(np.ascontiguousarray(getattr(d, name), float).reshape(-1) for name in (
        "Phi", "Gamma", "K", "equilibrium", "sway_arms", "load_arms", "Qd"))
