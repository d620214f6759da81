"""``[control]``: the drive's feedback, its feedforward, its thresholds and the runway."""
from __future__ import annotations

from dataclasses import dataclass

from ...constants import (ACT_ABOVE, ACT_BELOW, CONTROL_MODES, FEEDBACK_LAWS, FEEDFORWARDS,
                          PLAN_POINTS, QUICK_STOP_HOLDS, REGULATE, ROPE_SOURCES,
                          TABLE_POINTS)
from .checks import MIN_TOLERANCE_DEG, ConfigError, choices_and_numbers, given

__all__ = ["ControlSection", "CONTROL_RANGES", "RUNTIME_THRESHOLDS"]

#: The numbers of ``[control]``: (low, high, low end open, unit).
#: The weights are Bryson scales (their inverse squares weigh the cost): the low ends keep
#: the Riccati equation's weights inside 1e12 of each other.
CONTROL_RANGES = {"plan_tolerance_deg": (MIN_TOLERANCE_DEG, 10.0, False, "deg"),
                  "load_m": (1e-4, 100.0, False, "m"), "load_speed_m_s": (1e-4, 100.0, False, "m/s"),
                  "link_rate": (1e-4, 100.0, False, "rad/s"),
                  "force_rate_n": (1e-3, 1e9, False, "N/s^0.5"),
                  "model_accel": (1e-6, 100.0, False, "rad/s^2"),
                  "drive_accel": (1e-6, 100.0, False, "m/s^2"),
                  "table_points": (2, 64, False, ""), "plan_points": (1, 64, False, ""),
                  "runway_min": (-1e5, 1e5, False, "m"),
                  "runway_max": (-1e5, 1e5, False, "m"),
                  "bridge_runway_min": (-1e5, 1e5, False, "m"),
                  "bridge_runway_max": (-1e5, 1e5, False, "m"),
                  "act_above_m": (0.0, 10.0, True, "m"), "act_below_m": (0.0, 10.0, True, "m"),
                  "arrive_tol_m": (1e-6, 1.0, False, "m"),
                  "frozen_travel_m": (1e-4, 10.0, False, "m"),
                  "position_timeout_s": (0.0, 60.0, True, "s"),
                  "rope_jump_m": (1e-4, 100.0, False, "m"), "rope_resync_s": (0.0, 60.0, True, "s"),
                  "rope_margin_m": (0.0, 1e3, True, "m"), "runway_margin_m": (0.0, 1e3, True, "m"),
                  "frozen_frames": (0, 10_000, False, "")}
#: The whole numbers among them.
_INTEGERS = ("table_points", "plan_points", "frozen_frames")
_CHOICES = {"mode": CONTROL_MODES, "feedforward": FEEDFORWARDS, "controller": FEEDBACK_LAWS,
            "rope_source": ROPE_SOURCES, "regulate": REGULATE, "quick_stop": QUICK_STOP_HOLDS}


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
    quick_stop : {"damp", "still"}
        What a held ``stop = 2`` does once the trolley rests: ``"damp"`` (the default), the
        quickest bang-bang plan within the limits and then the swing damper take out the
        swing the stop left, within the stated band of where the trolley stopped; ``"still"``, the trolley stands still and the load swings on.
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
    quick_stop: str = "damp"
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

    @classmethod
    def read(cls, table: dict, travel: float, travel_y: float | None) -> "ControlSection":
        """The section from its TOML table (its keys already checked), its runways checked
        against the reference move (``travel``, and ``travel_y`` for the bridge), m.

        Raises
        ------
        ConfigError
            A choice not allowed, a number out of :data:`CONTROL_RANGES`, the regulator's
            hand-back above its start, an empty runway, or a bridge runway without a bridge.
        """
        given_keys = choices_and_numbers("control", table, CONTROL_RANGES, _CHOICES, _INTEGERS)
        section = cls(**given_keys, stated=frozenset(given_keys))
        above = section.act_above_m if section.act_above_m is not None else ACT_ABOVE
        below = section.act_below_m if section.act_below_m is not None else ACT_BELOW
        if below > above:
            raise ConfigError(f"control.act_below_m must be <= control.act_above_m (got "
                              f"{below:g} > {above:g} m; the defaults are {ACT_BELOW:g} and "
                              f"{ACT_ABOVE:g} m)")
        lo, hi = section.runway(travel)
        if not lo < hi:
            raise ConfigError(f"control.runway_min must be < control.runway_max (got runway "
                              f"[{lo:g}, {hi:g}] m)")
        bridge = (section.bridge_runway_min, section.bridge_runway_max)
        if any(v is not None for v in bridge):
            if not travel_y:
                raise ConfigError("control.bridge_runway_min/max are the bridge's runway: they "
                                  "need drive.travel_y (the move's second axis), or remove them")
            lo, hi = section.bridge_runway(travel_y)
            if not lo < hi:
                raise ConfigError(f"control.bridge_runway_min must be < control.bridge_runway_max "
                                  f"(got runway [{lo:g}, {hi:g}] m)")
        return section

    def runway(self, travel: float) -> tuple[float, float]:
        """Where the trolley may go, m: ``runway_min/max``, by default from 0 to the
        reference move's end ``travel``."""
        return (min(0.0, travel) if self.runway_min is None else self.runway_min,
                max(0.0, travel) if self.runway_max is None else self.runway_max)

    def bridge_runway(self, travel_y: float) -> tuple[float, float]:
        """Where the bridge may go, m: ``bridge_runway_min/max``, by default from 0 to the
        reference move's second axis ``travel_y``."""
        return (min(0.0, travel_y) if self.bridge_runway_min is None else self.bridge_runway_min,
                max(0.0, travel_y) if self.bridge_runway_max is None else self.bridge_runway_max)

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
