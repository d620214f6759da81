"""Crane installation files (TOML): one crane, its payload, drive limits and design choice.

Example (see ``examples/``)::

    [crane]
    rope_length = { min = 4.0, max = 18.0 }   # m: one value, or the hoisting range
    [payload]
    type = "slender"                         # any key of antisway.PLANTS
    length = 3.0                             # m (slender, profile, rigged-rod)
    mass = 1.0                               # kg (every rig with a load)
    # rigging = 2.0                          # m, hook to load (hook-and-load, rigged-rod)
    # density = [900.0, 600.0, 300.0]        # kg/m, evenly spaced top to bottom (profile)
    # [[payload.link]]                       # type = "chain": one table per link below the
    # length = 2.0                           #   hook, top to bottom; also mass (kg), centre
    #                                        #   (m), inertia (kg m^2), damping (N m s/rad)
    [hook]
    mass = 0.0                               # kg, hook block at the rope's end
    [drive]
    v_max = 1.2                              # m/s
    a_max = 0.4                              # m/s^2
    travel = 12.0                            # m, the move used for predictions
    hoist_speed = 0.5                        # m/s, optional
    hoist_accel = 0.25                       # m/s^2, optional
    [design]
    shaper = "zvd"                           # any family of antisway.shapers.FAMILIES
    zeta = 0.0
    vtol = 0.05
    uncertainty = { rope = 0.1, payload = 0.1 }
    [controller]
    sample_time = 0.01                       # s
    table_points = 8                         # shapers tabulated over the hoisting range
    [plan]                                   # optional: the fastest sway-free move
    tolerance_deg = 0.1                      # residual allowed after the move, deg
    block_time = 0.1                         # s, acceleration held constant per block
    # jerk_max = 2.0                         # m/s^3, optional
    [correction]                             # optional, e.g. from `antisway identify`
    factors = [1.0, 1.0]                     # measured / model frequency per mode, lowest
                                             # first; or a1 (higher), a2 (lowest) for two

Every problem is reported as one :class:`ConfigError` (a ``ValueError``) naming the key,
the value and what is allowed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib


import numpy as np

from ..constants import (
    ACT_ABOVE,
    ACT_BELOW,
    CONTROL_MODES,
    FEEDBACK_LAWS,
    FEEDFORWARDS,
    LENGTH_RANGE,
    MAX_LAG,
    MAX_MASS,
    OMEGA_RANGE,
    REGULATE,
    ROPE_SOURCES,
    SENSOR_POINTS,
    STANDARD_GRAVITY,
    SWAY_SENSOR_KINDS,
    TABLE_POINTS,
)
from ..files import MAX_CRANE_FILE, read_limited
from ..identify.logs import TIME_UNITS
from ..plants import PLANTS, build_plant
from ..plants.rigs import LINK_KEYS, REQUIRED
from .sections import ControlSection, LogSection, PlanSection, SensorSection
from ..shapers import FAMILIES

__all__ = ["MAX_LENGTH", "ConfigError", "number", "CraneFile", "SECTIONS", "parse", "payload_keys",
           "MAX_LINKS", "load", "toml_data", "nesting_depth", "run_duration", "check_run_samples",
           "MAX_RUN_SAMPLES", "MAX_OPEN_LOOP_SAMPLES", "SPEED_RANGE", "ACCEL_RANGE", "GRAVITY_RANGE",
           "SAMPLE_TIME_RANGE", "MIN_TOLERANCE_DEG", "MAX_TRAVEL", "MAX_LAG", "MAX_NESTING",
           "SETTLE_WINDOW"]

MAX_LENGTH = LENGTH_RANGE[1]
#: Drive speeds (m/s) and accelerations (m/s^2) a crane file accepts, trolley, bridge and
#: hoist: beyond them no crane drive exists, and their squares and ratios stay far inside
#: floating point.
SPEED_RANGE = (1e-3, 20.0)
ACCEL_RANGE = (1e-3, 20.0)
#: Gravity, m/s^2.
GRAVITY_RANGE = (0.1, 100.0)
#: Controller cycles, s.
SAMPLE_TIME_RANGE = (1e-4, 1.0)
#: The smallest residual swing a plan may be asked for, deg: a tenth of a milliradian's
#: hundredth, below which the programme's constraints are rounding noise.
MIN_TOLERANCE_DEG = 1e-3
#: Most controller samples a simulation of the file's move may take (the move, its hoist
#: and the settling window): the work a file asks for is bounded before it starts.
MAX_RUN_SAMPLES = 100_000
#: Most samples of an open-loop run (the plan's check through the drive): its plant steps
#: in one compiled call, so only memory bounds it (about 1 kB a sample over the box).
MAX_OPEN_LOOP_SAMPLES = 250_000
#: The settling window simulated after a move, s.
SETTLE_WINDOW = 15.0
#: Longest move a crane file may give, m.
MAX_TRAVEL = 1e4
#: Longest speed-loop lag, s.
#: Deepest nesting of arrays and inline tables a crane file may use (the format needs 3).
MAX_NESTING = 16


class ConfigError(ValueError):
    """A crane file that cannot be used; the message names the key and what is allowed."""


def number(key, value, lo=None, hi=None, lo_open=True, hi_open=False, unit=""):
    """A crane-file number checked against its range.

    Parameters
    ----------
    key : str
        The key's dotted name, for the message.
    value : object
        What the file holds there.
    lo, hi : float, optional
        Range ends (None: unbounded).
    lo_open, hi_open : bool
        Whether each end is excluded.
    unit : str
        The file's unit of the number, for the message.

    Returns
    -------
    float

    Raises
    ------
    ConfigError
        Not a number, not finite, or out of range (the message names key, value, range).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{key} must be a number (got {type(value).__name__} {value!r})")
    v = float(value)
    bad = not math.isfinite(v) or (lo is not None and (v <= lo if lo_open else v < lo)) or \
        (hi is not None and (v >= hi if hi_open else v > hi))
    if bad:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        rng = f"{left}{lo if lo is not None else '-inf'}, {hi if hi is not None else 'inf'}{right}"
        raise ConfigError(f"{key} must lie in {rng}{' ' + unit if unit else ''} (got {value!r})")
    return v


def nesting_depth(text: str) -> int:
    """The deepest nesting of brackets and braces in a TOML text, outside strings and
    comments (a table header such as ``[[payload.link]]`` counts as its brackets).

    Parameters
    ----------
    text : str

    Returns
    -------
    int
    """
    return _deepest(text)[0]


def _deepest(text: str) -> tuple[int, int]:
    """(deepest nesting, the line it is reached on, from 1) of :func:`nesting_depth`."""
    depth = deepest = i = at = 0
    n = len(text)
    while i < n:
        c = text[i]
        if c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if c in "\"'":
            quote = c * 3 if text.startswith(c * 3, i) else c
            i += len(quote)
            while i < n and not text.startswith(quote, i):
                if c == '"' and text[i] == "\\":
                    i += 1  # an escaped character in a basic string
                elif len(quote) == 1 and text[i] == "\n":
                    break  # an unterminated one-line string: tomllib reports it
                i += 1
            i += len(quote)
            continue
        if c in "[{":
            depth += 1
            if depth > deepest:
                deepest, at = depth, i
        elif c in "]}":
            depth = max(depth - 1, 0)
        i += 1
    return deepest, text.count("\n", 0, at) + 1


def _toml_text(text: str) -> str:
    """The text tomllib may read: without a byte-order mark (some editors write one), and
    refused if nested deeper than :data:`MAX_NESTING` (tomllib recurses on nesting)."""
    text = text.removeprefix("\ufeff")
    depth, line = _deepest(text)
    if depth > MAX_NESTING:
        raise ConfigError(f"line {line} nests arrays or inline tables {depth} deep; a crane file "
                          f"uses at most {MAX_NESTING}")
    return text


def toml_data(text: str) -> dict:
    """The tables of a crane file's TOML text (a byte-order mark dropped, nesting bounded).

    Parameters
    ----------
    text : str
        TOML.

    Returns
    -------
    dict

    Raises
    ------
    ConfigError
        Nested too deep, or not valid TOML.
    """
    try:
        return tomllib.loads(_toml_text(text))
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"not valid TOML: {err}") from None


def _table(key, value):
    if not isinstance(value, dict):
        raise ConfigError(f"{key} must be a table (got {type(value).__name__} {value!r})")
    return value


def _no_unknown(section, table, allowed):
    for k in table:
        if k not in allowed:
            raise ConfigError(f"unknown key {section}.{k} (allowed: {', '.join(allowed)})")


@dataclass(frozen=True)
class CraneFile:
    """A validated crane installation, SI units (see the README for the file format).

    Parameters
    ----------
    rope_min, rope_max : float
        Hoisting range, m (equal for a fixed rope).
    payload : str
        A key of ``antisway.PLANTS``.
    payload_fields : tuple of (str, object)
        The rig's fields for its builder.
    g : float
        Gravity, m/s^2.
    v_max, a_max : float
        Trolley limits, m/s, m/s^2.
    travel : float
        The move used for predictions, m.
    shaper : str
        A shaper family (``antisway.shapers.FAMILIES``).
    zeta, vtol : float
        Design damping ratio and residual tolerance.
    rope_uncertainty, payload_uncertainty : float
        Relative half-widths of the uncertainty box.
    prune : float
        Multi-mode pruning threshold.
    sample_time : float or None
        Controller cycle, s (None only in a file read with ``controller_required=False``).
    table_points : int
        Rope lengths tabulated over the hoisting range.
    name : str
    factors : tuple of float, optional
        Measured over model frequency per mode, lowest first (``[correction]``).
    hoist_speed, hoist_accel : float, optional
        Hoist limits, m/s, m/s^2.
    plan : PlanSection, optional
        The ``[plan]`` section.
    travel_y, v_max_y, a_max_y : float, optional
        The reference move's second axis (``[drive] travel_y``) and its drive limits
        (default those of x), m, m/s, m/s^2.
    hoist_during_move : (float, float), optional
        The rope's start and end lengths while the reference move travels (``[drive]
        hoist_during_move = true``), m.
    log : LogSection, optional
        The ``[log]`` section (how ``antisway identify`` reads this crane's logs).
    drive_lag : float
        The speed loop's first-order lag (``[drive] lag``), s.
    drive_jerk : float, optional
        The drive's jerk limit (``[drive] jerk_max``), m/s^3: held by the drive's
        controller, and the planner's jerk limit where ``[plan]`` gives none.
    sensor : SensorSection, optional
        The ``[sensor]`` section (what the controller measures).
    control : ControlSection, optional
        The ``[control]`` section (the feedback's weights and mode).
    """

    rope_min: float
    rope_max: float
    payload: str  # a key of antisway.plants.PLANTS
    payload_fields: tuple  # ((field, value), ...) for the rig's builder
    g: float
    v_max: float
    a_max: float
    travel: float
    shaper: str
    zeta: float
    vtol: float
    rope_uncertainty: float
    payload_uncertainty: float
    prune: float
    sample_time: float | None
    table_points: int
    name: str = ""
    factors: tuple | None = None  # measured / model frequency per mode, lowest first
    hoist_speed: float | None = None  # m/s
    hoist_accel: float | None = None  # m/s^2
    plan: PlanSection | None = None  # the [plan] section, if given
    travel_y: float | None = None  # m, the second axis of the reference move
    v_max_y: float | None = None  # m/s
    a_max_y: float | None = None  # m/s^2
    hoist_during_move: tuple | None = None  # (start length m, end length m)
    log: LogSection | None = None  # the [log] section, if given
    drive_lag: float = 0.0  # s
    sensor: SensorSection | None = None  # the [sensor] section, if given
    control: ControlSection | None = None  # the [control] section, if given
    drive_jerk: float | None = None  # m/s^3

    def plan_options(self, hoisting: bool = False) -> dict:
        """Keyword arguments of :func:`antisway.planning.plan.plan_move` from ``[plan]`` (defaults
        where the section is silent): tolerance (rad), block_time, jerk_max, max_duration,
        mass_spread and zeta_max (the box's payload-mass and damping axes; jerk_max is
        ``[drive] jerk_max`` where ``[plan]`` gives none), the
        ``[correction]`` factors (the box runs from the model to the corrected crane) and
        max_swing (rad, the bound on the swing during the move). A plan while ``hoisting`` is
        on the model (the rope follows the hoist), so it gets no mass, damping or correction
        axis, and no swing bound."""
        p = self.plan or PlanSection()
        opts = {"tolerance": math.radians(p.tolerance_deg), "block_time": p.block_time,
                "jerk_max": p.jerk_max if p.jerk_max is not None else self.drive_jerk,
                "max_duration": p.max_duration,
                "mass_spread": p.mass_spread, "zeta_max": p.zeta_max, "correction": self.factors,
                "max_swing": None if p.max_swing_deg is None else math.radians(p.max_swing_deg)}
        if hoisting:
            opts.update(mass_spread=0.0, zeta_max=0.0, correction=None, max_swing=None)
        return opts

    @property
    def runway(self) -> tuple[float, float] | None:
        """Where the trolley may go, m: ``[control] runway_min/max``, by default from 0 to
        the reference move's end (the runtime controller's); None without ``[control]``
        (no controller for the drive, so no runway)."""
        if self.control is None:
            return None
        return tuple(float(v) for v in _runway(self.control, self.travel))

    def rope_in_range(self, rope, what: str = "rope") -> float:
        """A rope length checked against the hoisting range (None: the nominal), m.

        Raises
        ------
        ValueError
            Not a finite length inside ``[rope_min, rope_max]``; the message names ``what``.
        """
        if rope is None:
            return self.rope_nominal
        l = float(rope)
        if not (math.isfinite(l) and self.rope_min - 1e-9 <= l <= self.rope_max + 1e-9):
            raise ValueError(f"{what} must lie in the crane's rope range [{self.rope_min:g}, "
                             f"{self.rope_max:g}] m (got {rope!r})")
        return l

    def target_in_runway(self, target, what: str = "target", start: float = 0.0,
                         limit: int | None = None) -> float:
        """A move's travel from ``start`` checked as the drive's controller checks a target:
        finite, not zero, its end on the runway (if the file has ``[control]``), and a
        simulation of it within
        :data:`MAX_RUN_SAMPLES` (None: the reference move ``[drive] travel``), m.

        Raises
        ------
        ValueError
            The message names ``what`` and the allowed range.
        """
        if target is None:
            target, what = self.travel, "drive.travel"
        d = float(target)
        if not (math.isfinite(d) and 0 < d <= MAX_TRAVEL):
            raise ValueError(f"{what} must lie in (0, {MAX_TRAVEL:g}] m (got {target!r})")
        lo, hi = self.runway or (-math.inf, math.inf)
        if not lo - 1e-9 <= start <= hi + 1e-9:
            raise ValueError(f"the trolley's start {start:g} m is off the runway [{lo:g}, {hi:g}] m "
                             "(control.runway_min/max)")
        if not lo - 1e-9 <= start + d <= hi + 1e-9:
            raise ValueError(f"{what} = {d:g} m ends at {start + d:g} m, off the runway "
                             f"[{lo:g}, {hi:g}] m (control.runway_min/max)")
        check_run_samples(self, d, what=f"the move of {what} = {d:g} m", limit=limit)
        return d

    @property
    def plant_type(self):
        """The rig's registry entry (:class:`antisway.plants.PlantType`)."""
        return PLANTS[self.payload]

    @property
    def payload_length(self) -> float | None:
        """The length a sweep's payload axis varies (the rig's ``sweep_length``), m; None
        for a rig without one."""
        key = self.plant_type.sweep_length
        return None if key is None else dict(self.payload_fields).get(key)

    def frequency_factors(self) -> tuple:
        """Measured over model frequency per mode, lowest first (1.0 where none is given)."""
        if self.factors is not None:
            return self.factors
        return (1.0,) * self.crane().n_modes

    @property
    def hoisting(self) -> bool:
        return self.rope_max > self.rope_min

    @property
    def rope_nominal(self) -> float:
        """Mid hoisting range (or the single rope length), m."""
        return 0.5 * (self.rope_min + self.rope_max)

    def crane(self, rope_length=None):
        """The crane model at ``rope_length`` (default nominal); arrays make a batch."""
        l = self.rope_nominal if rope_length is None else rope_length
        return build_plant(self.payload, l, g=self.g, **self.rig_fields())

    def rig_fields(self) -> dict:
        """The rig's fields as its builder takes them (lists, and dicts for link tables)."""
        return _thawed(self.payload, self.payload_fields)


SECTIONS = {
    "crane": ("rope_length", "g", "name"),
    "payload": (),  # "type" and every rig's payload fields: see payload_keys()
    "hook": ("mass",),
    "drive": ("v_max", "a_max", "travel", "hoist_speed", "hoist_accel", "travel_x", "travel_y",
              "v_max_y", "a_max_y", "hoist_during_move", "hoist_start_length",
              "hoist_end_length", "lag", "jerk_max"),
    "design": ("shaper", "zeta", "vtol", "uncertainty", "prune"),
    "controller": ("sample_time", "table_points"),
    "correction": ("factors", "a1", "a2"),
    # the typed sections' keys are their fields
    "plan": tuple(f.name for f in fields(PlanSection)),
    "log": tuple(f.name for f in fields(LogSection)),
    "sensor": tuple(f.name for f in fields(SensorSection)),
    "control": tuple(f.name for f in fields(ControlSection)),
    # read by antisway.cranefile.sweep (antisway sweep); checked here only for unknown keys
    "sweep": ("rope", "payload", "hook_mass", "travel", "speed", "shaper", "spread",
              "samples", "seed", "chunk", "window", "max_phase_step"),
}


def parse(text: str, controller_required: bool = True) -> CraneFile:
    """Parse and validate the text of a crane file.

    Parameters
    ----------
    text : str
        TOML.
    controller_required : bool
        False reads a file without ``[controller]`` (its ``sample_time`` None, and the
        checks against it not made): enough to identify a log of the crane, not to run it.

    Returns
    -------
    CraneFile

    Raises
    ------
    ConfigError
        A ``ValueError`` naming the key and what is allowed: invalid TOML, an unknown key, a
        wrong type or an out-of-range value.
    """

    data = toml_data(text)
    _no_unknown("file", data, SECTIONS)
    for sec, keys in SECTIONS.items():
        _no_unknown(sec, _table(sec, data.get(sec, {})), payload_keys() if sec == "payload" else keys)
    crane = data.get("crane", {})
    if "rope_length" not in crane:
        raise ConfigError("crane.rope_length is required (a number in m, or {min, max})")
    rope = crane["rope_length"]
    if isinstance(rope, dict):
        _no_unknown("crane.rope_length", rope, ("min", "max"))
        if "min" not in rope or "max" not in rope:
            raise ConfigError("crane.rope_length as a table needs both min and max (m)")
        lo = number("crane.rope_length.min", rope["min"], *LENGTH_RANGE, lo_open=False, unit="m")
        hi = number("crane.rope_length.max", rope["max"], *LENGTH_RANGE, lo_open=False, unit="m")
        if hi < lo:
            raise ConfigError(f"crane.rope_length.max must be >= min (got min {lo!r}, max {hi!r})")
    else:
        lo = hi = number("crane.rope_length", rope, *LENGTH_RANGE, lo_open=False, unit="m")
    g = number("crane.g", crane.get("g", STANDARD_GRAVITY), *GRAVITY_RANGE, lo_open=False,
               unit="m/s^2")
    name = crane.get("name", "")
    if not isinstance(name, str):
        raise ConfigError(f"crane.name must be a string (got {name!r})")

    payload = data.get("payload", {})
    kind, fields = _payload(payload, _table("hook", data.get("hook", {})))

    drive = data.get("drive", {})
    for key in ("v_max", "a_max"):
        if key not in drive:
            raise ConfigError(f"drive.{key} is required ({'m/s' if key == 'v_max' else 'm/s^2'})")
    v_max = _speed("drive.v_max", drive["v_max"])
    a_max = _accel("drive.a_max", drive["a_max"])
    if "travel" in drive and "travel_x" in drive:
        raise ConfigError("drive.travel and drive.travel_x are the same move: give one of them")
    travel_key = "travel_x" if "travel_x" in drive else "travel"
    travel = number(f"drive.{travel_key}", drive.get(travel_key, 2 * v_max * v_max / a_max), 0,
                    MAX_TRAVEL, unit="m")
    travel_y = number("drive.travel_y", drive["travel_y"], 0, MAX_TRAVEL, unit="m") \
        if "travel_y" in drive else None
    for key in ("v_max_y", "a_max_y"):
        if key in drive and travel_y is None:
            raise ConfigError(f"drive.{key} needs drive.travel_y (the move's second axis)")
    v_max_y = _speed("drive.v_max_y", drive.get("v_max_y", v_max)) if travel_y else None
    a_max_y = _accel("drive.a_max_y", drive.get("a_max_y", a_max)) if travel_y else None
    hoist_speed = _speed("drive.hoist_speed", drive["hoist_speed"]) if "hoist_speed" in drive else None
    hoist_accel = _accel("drive.hoist_accel", drive["hoist_accel"]) if "hoist_accel" in drive else None
    during = drive.get("hoist_during_move", False)
    if not isinstance(during, bool):
        raise ConfigError(f"drive.hoist_during_move must be true or false (got {during!r})")
    hoist_move = None
    if during:
        if hoist_speed is None or hoist_accel is None:
            raise ConfigError("drive.hoist_during_move needs drive.hoist_speed and drive.hoist_accel")
        hoist_move = tuple(number(f"drive.{k}", drive.get(k, default), 0, MAX_LENGTH, unit="m")
                           for k, default in (("hoist_start_length", hi), ("hoist_end_length", lo)))
        for k, v in zip(("hoist_start_length", "hoist_end_length"), hoist_move):
            if not lo - 1e-12 <= v <= hi + 1e-12:
                raise ConfigError(f"drive.{k} must lie in the rope range [{lo:g}, {hi:g}] m "
                                  f"(got {v!r})")
        if hoist_move[0] == hoist_move[1]:
            raise ConfigError("drive.hoist_start_length and hoist_end_length must differ")
    else:
        for k in ("hoist_start_length", "hoist_end_length"):
            if k in drive:
                raise ConfigError(f"drive.{k} needs drive.hoist_during_move = true")

    design = data.get("design", {})
    shaper = design.get("shaper", "zvd")
    allowed = list(FAMILIES)
    if shaper not in allowed:
        raise ConfigError(f"design.shaper must be one of {', '.join(allowed)} (got {shaper!r})")
    zeta = number("design.zeta", design.get("zeta", 0.0), 0, 1, lo_open=False, hi_open=True)
    vtol = number("design.vtol", design.get("vtol", 0.05), 0, 1, hi_open=True)
    unc = _table("design.uncertainty", design.get("uncertainty", {}))
    _no_unknown("design.uncertainty", unc, ("rope", "payload"))
    ru = number("design.uncertainty.rope", unc.get("rope", 0.1), 0, 0.5, lo_open=False, hi_open=True)
    pu = number("design.uncertainty.payload", unc.get("payload", 0.1), 0, 0.5, lo_open=False,
                hi_open=True)
    prune = number("design.prune", design.get("prune", 1e-3), 0, 0.1, lo_open=False)

    ctl = data.get("controller", {})
    if "sample_time" not in ctl and (controller_required or ctl):
        raise ConfigError("controller.sample_time is required (s)")
    dt = None if "sample_time" not in ctl else number(
        "controller.sample_time", ctl["sample_time"], *SAMPLE_TIME_RANGE, lo_open=False, unit="s")
    pts = ctl.get("table_points", TABLE_POINTS)
    if isinstance(pts, bool) or not isinstance(pts, int) or not 2 <= pts <= 64:
        raise ConfigError(f"controller.table_points must be an integer in [2, 64] (got {pts!r})")
    try:  # the rig must build at both ends of the rope range (masses, lengths, density)
        ends = {rope: build_plant(kind, rope, g=g, **_thawed(kind, fields)) for rope in (lo, hi)}
        n_modes = ends[lo].n_modes
    except ValueError as err:
        raise ConfigError(f"payload: {err}") from None
    factors = _correction(_table("correction", data.get("correction", {})), n_modes,
                          FAMILIES[shaper])
    plan = None
    if "plan" in data:
        sec = data["plan"]
        plan = []
        for key in sec:
            lo_p, hi_p, lo_open, hi_open, unit = _PLAN_RANGES[key]
            plan.append((key, number(f"plan.{key}", sec[key], lo_p, hi_p, lo_open=lo_open,
                                     hi_open=hi_open, unit=unit)))
        plan = PlanSection(**dict(plan))
        if dt is not None and plan.block_time < dt:
            raise ConfigError(f"plan.block_time must be >= controller.sample_time = {dt:g} s "
                              f"(got {plan.block_time!r})")
        if plan.max_swing_deg is not None and plan.jerk_max is not None:
            raise ConfigError("plan.max_swing_deg is planned for blocks of constant acceleration: "
                              "not with plan.jerk_max (give one of them)")
    lag = number("drive.lag", drive.get("lag", 0.0), 0, MAX_LAG, lo_open=False, unit="s")
    jerk = drive.get("jerk_max")
    if jerk is not None:
        jerk = number("drive.jerk_max", jerk, *_PLAN_RANGES["jerk_max"][:4],
                      unit=_PLAN_RANGES["jerk_max"][4])
        if plan is not None and plan.max_swing_deg is not None and plan.jerk_max is None:
            raise ConfigError("plan.max_swing_deg is planned for blocks of constant acceleration: "
                              "not with drive.jerk_max, which the planner would keep to")
    sensor = _choices_and_numbers("sensor", data.get("sensor"), _SENSOR_RANGES, _SENSOR_CHOICES)
    sensor = None if sensor is None else SensorSection(**dict(sensor))
    control = _choices_and_numbers("control", data.get("control"), _CONTROL_RANGES, _CONTROL_CHOICES)
    control = None if control is None else ControlSection(**dict(control),
                                                          stated=frozenset(dict(control)))
    if sensor is not None and sensor.period is not None and dt is not None:
        frames = sensor.period / dt
        if abs(frames - round(frames)) > 1e-6 * max(frames, 1.0) or round(frames) < 1:
            raise ConfigError(f"sensor.period must be a whole number of controller.sample_time = "
                              f"{dt:g} s (got {sensor.period!r})")
    if control is not None:
        above = control.act_above_m if control.act_above_m is not None else ACT_ABOVE
        below = control.act_below_m if control.act_below_m is not None else ACT_BELOW
        if below > above:
            raise ConfigError(f"control.act_below_m must be <= control.act_above_m (got "
                              f"{below:g} > {above:g} m; the defaults are {ACT_BELOW:g} and "
                              f"{ACT_ABOVE:g} m)")
        r_lo, r_hi = _runway(control, travel)
        if not r_lo < r_hi:
            raise ConfigError(f"control.runway_min must be < control.runway_max (got runway "
                              f"[{r_lo:g}, {r_hi:g}] m)")
        bridge = (control.bridge_runway_min, control.bridge_runway_max)
        if any(v is not None for v in bridge):
            if not travel_y:
                raise ConfigError("control.bridge_runway_min/max are the bridge's runway: they "
                                  "need drive.travel_y (the move's second axis), or remove them")
            b_lo = min(0.0, travel_y) if bridge[0] is None else bridge[0]
            b_hi = max(0.0, travel_y) if bridge[1] is None else bridge[1]
            if not b_lo < b_hi:
                raise ConfigError(f"control.bridge_runway_min must be < control.bridge_runway_max "
                                  f"(got runway [{b_lo:g}, {b_hi:g}] m)")
    cf = CraneFile(lo, hi, kind, fields, g, v_max, a_max, travel, shaper, zeta, vtol, ru, pu,
                   prune, dt, pts, name, factors, hoist_speed, hoist_accel, plan, travel_y,
                   v_max_y, a_max_y, hoist_move, _log_section(data.get("log")), lag, sensor,
                   control, jerk)
    _check_modes(ends)
    if dt is None:  # nothing is run at a cycle: no run to size
        return cf
    try:
        check_run_samples(cf, travel, hoist_move, f"the move of drive.{travel_key} = {travel:g} m")
    except ValueError as err:
        raise ConfigError(str(err)) from None
    return cf


def _speed(key, value):
    return number(key, value, *SPEED_RANGE, lo_open=False, unit="m/s")


def _accel(key, value):
    return number(key, value, *ACCEL_RANGE, lo_open=False, unit="m/s^2")


def _check_modes(ends):
    """The rig's swing frequencies at both ends of the rope range (``{rope m: crane}``) must
    be ones a shaper is designed for."""
    for rope, crane in ends.items():
        w = np.asarray(crane.natural_frequencies(), dtype=float).ravel()
        if not np.all(np.isfinite(w)) or w.min() < OMEGA_RANGE[0] or w.max() > OMEGA_RANGE[1]:
            raise ConfigError(
                f"the rig's swing frequencies at rope length {rope:g} m span "
                f"{w.min():.4g}-{w.max():.4g} rad/s, outside the {OMEGA_RANGE[0]:g}-"
                f"{OMEGA_RANGE[1]:g} rad/s antisway designs for: change crane.rope_length, "
                "crane.g or the payload's lengths, masses and inertias")


def run_duration(cf, distance, hoist=None) -> float:
    """How long a simulation of a move of ``distance`` lasts: the rigid-body move at the
    trolley's limits, the hoist, one period of the slowest mode per shaper impulse span,
    the drive's lag settling and the settling window.

    Parameters
    ----------
    cf : CraneFile
    distance : float
        Travel, m.
    hoist : (float, float), optional
        Rope start and end lengths hoisted during the move, m.

    Returns
    -------
    float
        Seconds.
    """
    d = abs(float(distance))
    v, a = cf.v_max, cf.a_max
    move = d / v + v / a if d >= v * v / a else 2.0 * math.sqrt(d / a)
    if hoist is not None and cf.hoist_speed and cf.hoist_accel:
        hv, ha = cf.hoist_speed, cf.hoist_accel
        h = abs(hoist[1] - hoist[0])
        move = max(move, h / hv + hv / ha if h >= hv * hv / ha else 2.0 * math.sqrt(h / ha))
    slowest = 2.0 * math.pi / float(np.min(cf.crane(cf.rope_max).natural_frequencies()))
    return move + 2.0 * slowest + 10.0 * cf.drive_lag + SETTLE_WINDOW


def check_run_samples(cf, distance, hoist=None, what="the move", limit=None):
    """Refuse a simulation of more than :data:`MAX_RUN_SAMPLES` controller samples.

    Parameters
    ----------
    cf : CraneFile
    distance : float
        Travel, m.
    hoist : (float, float), optional
        Rope start and end lengths hoisted during the move, m.
    what : str
        The move, for the message.
    limit : int, optional
        Most samples (default :data:`MAX_RUN_SAMPLES`; an open-loop run, which steps every
        sample in one compiled call, may take :data:`MAX_OPEN_LOOP_SAMPLES`).

    Raises
    ------
    ValueError
        The one line names what to change.
    """
    n = run_duration(cf, distance, hoist) / cf.sample_time
    limit = MAX_RUN_SAMPLES if limit is None else int(limit)
    if n > limit:
        raise ValueError(
            f"{what} and its settling take about {n * cf.sample_time:.4g} s = {n:.3g} samples of "
            f"controller.sample_time = {cf.sample_time:g} s, more than {limit} a run "
            f"may simulate: raise controller.sample_time, drive.a_max or drive.v_max, or "
            f"shorten the move")


#: The numbers of ``[plan]``: (low, high, low end open, high end open, unit).
_PLAN_RANGES = {"tolerance_deg": (MIN_TOLERANCE_DEG, 10.0, False, True, "deg"),
                "block_time": (1e-4, 10.0, False, True, "s"),
                "jerk_max": (1e-3, 1e4, False, False, "m/s^3"),
                "max_duration": (0.0, 1e4, True, False, "s"),
                "mass_spread": (0.0, 0.5, False, True, ""), "zeta_max": (0.0, 0.3, False, False, ""),
                "max_swing_deg": (0.0, 45.0, True, True, "deg")}
#: The numbers of ``[sensor]``: (low, high, low end open, unit).
_SENSOR_RANGES = {"noise": (0.0, 1.0, False, "m or rad"), "quantum": (0.0, 0.1, False, "m or rad"),
                  "period": (0.0, 10.0, True, "s"), "latency": (0.0, 2.0, False, "s"),
                  "dropout": (0.0, 0.999, False, ""), "trolley_noise": (0.0, 0.1, False, "m"),
                  "trolley_quantum": (0.0, 0.1, False, "m"), "rope_quantum": (0.0, 0.1, False, "m")}
_SENSOR_CHOICES = {"kind": SWAY_SENSOR_KINDS + ("none",), "point": SENSOR_POINTS}
#: The numbers of ``[control]``.
#: The weights are Bryson scales (their inverse squares weigh the cost): the low ends keep
#: the Riccati equation's weights inside 1e12 of each other.
_CONTROL_RANGES = {"plan_tolerance_deg": (MIN_TOLERANCE_DEG, 10.0, False, "deg"),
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
_CONTROL_INTEGERS = ("table_points", "plan_points", "frozen_frames")
_CONTROL_CHOICES = {"mode": CONTROL_MODES, "feedforward": FEEDFORWARDS,
                    "controller": FEEDBACK_LAWS, "rope_source": ROPE_SOURCES,
                    "regulate": REGULATE}


def _choices_and_numbers(section, sec, ranges, choices):
    """A section of strings from fixed choices and numbers in ranges, as (key, value) pairs
    (the fields of its :mod:`antisway.cranefile.sections` type)."""
    if sec is None:
        return None
    out = []
    for key, value in sec.items():
        if key in choices:
            if value not in choices[key]:
                raise ConfigError(f"{section}.{key} must be one of "
                                  f"{', '.join(repr(c) for c in choices[key])} (got {value!r})")
            out.append((key, value))
        else:
            lo, hi, lo_open, unit = ranges[key]
            whole = key in _CONTROL_INTEGERS
            if whole and (isinstance(value, bool) or not isinstance(value, int)):
                raise ConfigError(f"{section}.{key} must be an integer in [{lo}, {hi}] (got {value!r})")
            checked = number(f"{section}.{key}", value, lo, hi, lo_open=lo_open, unit=unit)
            out.append((key, int(checked) if whole else checked))
    return tuple(out)


def _log_section(sec):
    """The ``[log]`` section, checked: column names, time unit, band (Hz), most modes."""
    if sec is None:
        return None
    out = []
    for key in ("time", "angle", "trolley"):
        if key in sec:
            if not isinstance(sec[key], str) or not sec[key]:
                raise ConfigError(f"log.{key} must be a column name (got {sec[key]!r})")
            out.append((key, sec[key]))
    if ("time" in sec) != ("angle" in sec):
        raise ConfigError("log.time and log.angle name the columns together: give both")
    if "time_unit" in sec:
        if sec["time_unit"] not in TIME_UNITS:
            raise ConfigError(f"log.time_unit must be 's', 'ms' or 'us' (got {sec['time_unit']!r})")
        out.append(("time_unit", sec["time_unit"]))
    if "band_hz" in sec:
        b = sec["band_hz"]
        if not (isinstance(b, list) and len(b) == 2):
            raise ConfigError(f"log.band_hz must be [LO, HI] in Hz (got {b!r})")
        lo_b = number("log.band_hz[0]", b[0], 0, 1e3, lo_open=False)
        hi_b = number("log.band_hz[1]", b[1], 0, 1e3)
        if hi_b <= lo_b:
            raise ConfigError(f"log.band_hz must have LO < HI (got {b!r})")
        out.append(("band_hz", (lo_b, hi_b)))
    if "max_modes" in sec:
        m = sec["max_modes"]
        if isinstance(m, bool) or not isinstance(m, int) or not 1 <= m <= 4:
            raise ConfigError(f"log.max_modes must be an integer in [1, 4] (got {m!r})")
        out.append(("max_modes", m))
    return LogSection(**dict(out))


def _runway(control: ControlSection, travel: float) -> tuple[float, float]:
    """``[control] runway_min/max``, by default from 0 to the reference move's end, m."""
    return (min(0.0, travel) if control.runway_min is None else control.runway_min,
            max(0.0, travel) if control.runway_max is None else control.runway_max)


def payload_keys() -> tuple:
    """Every key a ``[payload]`` section may hold.

    Returns
    -------
    tuple of str
        ``type`` and each registered rig's payload fields.
    """
    keys = ["type"]
    for spec in PLANTS.values():
        keys += [k for k, f in spec.fields.items() if f.section == "payload" and k not in keys]
    return tuple(keys)


def _thawed(kind, fields):
    """A rig's fields as its builder takes them (lists, and dicts for link tables)."""
    kinds = {k: f.kind for k, f in PLANTS[kind].fields.items()}
    return {k: ([dict(p) for p in v] if kinds[k] == "links" else
                list(v) if isinstance(v, tuple) else v) for k, v in fields}


def _correction(corr, n_modes, family):
    """Frequency factors per mode from ``[correction]`` (None when the section is empty)."""
    if not corr:
        return None
    if family.needs_box:
        raise ConfigError(f"correction applies to the shaper families designed on the modes, not "
                          f"design.shaper = {family.name!r} (its uncertainty box already covers "
                          "the frequency error)")
    if "factors" in corr:
        if "a1" in corr or "a2" in corr:
            raise ConfigError("give correction.factors or correction.a1/a2, not both")
        raw = corr["factors"]
        if not isinstance(raw, list) or len(raw) != n_modes:
            raise ConfigError(f"correction.factors must be a list of {n_modes} numbers, one per "
                              f"mode of this rig, lowest first (got {raw!r})")
        return tuple(number(f"correction.factors[{k}]", v, 0.5, 2.0, lo_open=False)
                     for k, v in enumerate(raw))
    if n_modes == 1 and "a1" in corr:
        raise ConfigError("correction.a1 applies only to a rig with two modes (this one has one "
                          "mode: use correction.a2)")
    if n_modes > 2:
        raise ConfigError(f"correction.a1 and a2 name the two modes of a two-link rig; this rig "
                          f"has {n_modes} modes: use correction.factors = [...] (lowest first)")
    a2 = number("correction.a2", corr.get("a2", 1.0), 0.5, 2.0, lo_open=False)
    if n_modes == 1:
        return (a2,)
    return (a2, number("correction.a1", corr.get("a1", 1.0), 0.5, 2.0, lo_open=False))


def _payload(payload, hook):
    """(type, fields) of the ``[payload]`` and ``[hook]`` sections, validated per type."""
    kind = payload.get("type", "point-mass")
    if kind not in PLANTS:
        raise ConfigError(f"payload.type must be one of {', '.join(repr(k) for k in PLANTS)} "
                          f"(got {kind!r})")
    spec = PLANTS[kind].fields
    given = {k: v for k, v in payload.items() if k != "type"}
    if "mass" in hook:
        given["hook_mass"] = hook["mass"]
    fields = []
    for key, value in given.items():
        where = "hook.mass" if key == "hook_mass" else f"payload.{key}"
        if key not in spec:
            raise ConfigError(f"{where} does not apply to payload.type = {kind!r} "
                              f"(it takes: {', '.join(spec) or 'no fields'})")
        fields.append((key, _field_value(where, spec[key], value)))
    for key, f in spec.items():
        if f.default is REQUIRED and key not in given:
            where = "hook.mass" if key == "hook_mass" else f"payload.{key}"
            raise ConfigError(f"{where} is required for payload.type = {kind!r} ({f.unit})")
    return kind, tuple(fields)


#: Ranges of the numbers of one ``[[payload.link]]`` table: (low, high, low end open).
_LINK_RANGES = {"length": (LENGTH_RANGE[0], MAX_LENGTH, False), "mass": (0.0, MAX_MASS, False),
                "centre": (0.0, MAX_LENGTH, False),
                "inertia": (0.0, MAX_MASS * MAX_LENGTH ** 2, False), "damping": (0.0, 1e12, False)}
#: Most links a chain may list.
MAX_LINKS = 16


def _field_value(where, f, value):
    """One rig field from the file, checked by its kind; hashable (tuples for lists)."""
    if f.kind == "samples":
        if not (isinstance(value, list) and len(value) >= 3):
            raise ConfigError(f"{where} must be a list of at least 3 numbers in {f.unit}, "
                              f"evenly spaced from the payload's top to its bottom (got {value!r})")
        return tuple(number(f"{where}[{i}]", v, 0, MAX_MASS, lo_open=False)
                     for i, v in enumerate(value))
    if f.kind == "links":
        if not (isinstance(value, list) and value and all(isinstance(x, dict) for x in value)):
            raise ConfigError(f"{where} must be one or more [[{where}]] tables ({f.unit})")
        if len(value) > MAX_LINKS:
            raise ConfigError(f"{where} takes at most {MAX_LINKS} links (got {len(value)})")
        links = []
        for k, table in enumerate(value):
            _no_unknown(f"{where}[{k}]", table, tuple(LINK_KEYS))
            if "length" not in table:
                raise ConfigError(f"{where}[{k}].length is required (m)")
            links.append(tuple((key, number(f"{where}[{k}].{key}", table[key], lo, hi, lo_open=op))
                               for key, (lo, hi, op) in _LINK_RANGES.items() if key in table))
        return tuple(links)
    lo, hi, lo_open = f.limits()
    return number(where, value, lo, hi, lo_open=lo_open)


def load(path, controller_required: bool = True) -> CraneFile:
    """Read and validate a crane file (at most 1 MiB).

    Parameters
    ----------
    path : str or Path
    controller_required : bool
        As :func:`parse` takes it.

    Returns
    -------
    CraneFile

    Raises
    ------
    ConfigError
        Unreadable, too large, or invalid (see :func:`parse`).
    """

    try:
        raw = read_limited(path, MAX_CRANE_FILE, "crane file")
    except ValueError as err:
        raise ConfigError(str(err)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"crane file {str(path)!r} is not UTF-8 text") from None
    return parse(text, controller_required)
