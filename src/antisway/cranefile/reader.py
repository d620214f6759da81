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
from dataclasses import dataclass

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

import numpy as np

from ..constants import OMEGA_RANGE
from ..files import MAX_CRANE_FILE, read_limited
from ..plants import build_plant
from .sections import (ControllerSection, ControlSection, CorrectionSection, CraneSection,
                       DesignSection, DriveSection, HookSection, LogSection, PayloadSection,
                       PlanSection, SensorSection)
from .sections.checks import MAX_TRAVEL, ConfigError, field_names, no_unknown, table
from .sections.payload_section import payload_keys, rig_fields

#: What this module defines (it also carries :class:`~antisway.cranefile.sections.checks.
#: ConfigError`, the one error of every section, for its callers).
__all__ = ["CraneFile", "SECTIONS", "parse", "load", "toml_data", "nesting_depth", "run_duration",
           "check_run_samples", "MAX_RUN_SAMPLES", "MAX_OPEN_LOOP_SAMPLES", "SETTLE_WINDOW",
           "MAX_NESTING"]

#: Most controller samples a simulation of the file's move may take (the move, its hoist
#: and the settling window): the work a file asks for is bounded before it starts.
MAX_RUN_SAMPLES = 100_000
#: Most samples of an open-loop run (the plan's check through the drive): its plant steps
#: in one compiled call, so only memory bounds it (about 1 kB a sample over the box).
MAX_OPEN_LOOP_SAMPLES = 250_000
#: The settling window simulated after a move, s.
SETTLE_WINDOW = 15.0
#: Deepest nesting of arrays and inline tables a crane file may use (the format needs 3).
MAX_NESTING = 16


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


@dataclass(frozen=True)
class CraneFile:
    """A validated crane installation, SI units (see the README for the file format): its
    sections, each typed (:mod:`antisway.cranefile.sections`).

    Parameters
    ----------
    crane : CraneSection
        ``[crane]``: the rope's range, gravity and the name.
    payload : PayloadSection
        ``[payload]``: the rig's type and fields.
    hook : HookSection
        ``[hook]``: the hook block's mass.
    drive : DriveSection
        ``[drive]``: the drive's limits, the reference move, the lag and the jerk limit.
    design : DesignSection
        ``[design]``: the shaper family and its uncertainty box.
    controller : ControllerSection
        ``[controller]``: the cycle and the shaper tables.
    correction : CorrectionSection
        ``[correction]``: measured over model frequency per mode.
    plan, log, sensor, control : optional
        ``[plan]``, ``[log]``, ``[sensor]`` and ``[control]`` (None where the file has none).
    """

    crane: CraneSection
    payload: PayloadSection
    drive: DriveSection
    controller: ControllerSection
    hook: HookSection = HookSection()
    design: DesignSection = DesignSection()
    correction: CorrectionSection = CorrectionSection()
    plan: PlanSection | None = None
    log: LogSection | None = None
    sensor: SensorSection | None = None
    control: ControlSection | None = None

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
                "jerk_max": p.jerk_max if p.jerk_max is not None else self.drive.jerk_max,
                "max_duration": p.max_duration, "mass_spread": p.mass_spread,
                "zeta_max": p.zeta_max, "correction": self.correction.factors,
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
        return tuple(float(v) for v in self.control.runway(self.drive.travel))

    def rope_in_range(self, rope, what: str = "rope") -> float:
        """A rope length checked against the hoisting range (None: the nominal), m.

        Raises
        ------
        ValueError
            Not a finite length inside ``[rope_min, rope_max]``; the message names ``what``.
        """
        lo, hi = self.crane.rope_min, self.crane.rope_max
        if rope is None:
            return self.crane.rope_nominal
        l = float(rope)
        if not (math.isfinite(l) and lo - 1e-9 <= l <= hi + 1e-9):
            raise ValueError(f"{what} must lie in the crane's rope range [{lo:g}, {hi:g}] m "
                             f"(got {rope!r})")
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
            target, what = self.drive.travel, "drive.travel"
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

    def frequency_factors(self) -> tuple:
        """Measured over model frequency per mode, lowest first (1.0 where none is given)."""
        if self.correction.factors is not None:
            return self.correction.factors
        return (1.0,) * self.plant().n_modes

    def plant(self, rope_length=None):
        """The crane model at ``rope_length`` (default nominal), m; arrays make a batch."""
        l = self.crane.rope_nominal if rope_length is None else rope_length
        return build_plant(self.payload.type, l, g=self.crane.g, **self.rig_fields())

    def rig_fields(self) -> dict:
        """The rig's fields as its builder takes them: the payload's (lists, and dicts for
        link tables) and the hook's mass."""
        return rig_fields(self.payload, self.hook)


#: Each section's keys: the typed sections' fields, or the keys their ``read`` takes.
SECTIONS = {
    "crane": CraneSection.KEYS,
    "payload": (),  # "type" and every rig's payload fields: see payload_keys()
    "hook": HookSection.KEYS,
    "drive": DriveSection.KEYS,
    "design": DesignSection.KEYS,
    "controller": ControllerSection.KEYS,
    "correction": CorrectionSection.KEYS,
    "plan": field_names(PlanSection),
    "log": field_names(LogSection),
    "sensor": field_names(SensorSection),
    "control": tuple(k for k in field_names(ControlSection) if k != "stated"),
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
    data = _known_tables(toml_data(text))
    crane = CraneSection.read(data["crane"])
    payload = PayloadSection.read(data["payload"])
    hook = HookSection.read(data["hook"], payload)
    drive = DriveSection.read(data["drive"], crane)
    design = DesignSection.read(data["design"])
    controller = ControllerSection.read(data["controller"], controller_required)
    ends = _rig_at_ends(crane, payload, hook)
    cf = CraneFile(
        crane=crane, payload=payload, hook=hook, drive=drive, design=design,
        controller=controller,
        correction=CorrectionSection.read(data["correction"], ends[0].n_modes, design.family),
        plan=_plan(data, controller, drive),
        sensor=_sensor(data, controller),
        control=None if "control" not in data else ControlSection.read(
            data["control"], drive.travel, drive.travel_y),
        log=None if "log" not in data else LogSection.read(data["log"]))
    _check_modes(dict(zip((crane.rope_min, crane.rope_max), ends)))
    if controller.sample_time is not None:  # a file run at a cycle: its run sized
        key = DriveSection.travel_key(data["drive"])
        try:
            check_run_samples(cf, drive.travel, drive.hoist_lengths,
                              f"the move of drive.{key} = {drive.travel:g} m")
        except ValueError as err:
            raise ConfigError(str(err)) from None
    return cf


def _known_tables(data: dict) -> dict:
    """The file's tables, every section and key known; an absent required-or-defaulted
    section as an empty table (the optional ones stay absent)."""
    no_unknown("file", data, SECTIONS)
    for sec, keys in SECTIONS.items():
        no_unknown(sec, table(sec, data.get(sec, {})), payload_keys() if sec == "payload" else keys)
    return {**{sec: {} for sec in ("crane", "payload", "hook", "drive", "design", "controller",
                                   "correction")}, **data}


def _rig_at_ends(crane, payload, hook) -> tuple:
    """The rig built at both ends of the rope range (its masses, lengths and density
    checked there)."""
    fields = rig_fields(payload, hook)
    try:
        return tuple(build_plant(payload.type, rope, g=crane.g, **fields)
                     for rope in (crane.rope_min, crane.rope_max))
    except ValueError as err:
        raise ConfigError(f"payload: {err}") from None


def _plan(data, controller, drive) -> PlanSection | None:
    """``[plan]``, checked against the cycle and the drive's jerk limit."""
    if "plan" not in data:
        return None
    plan = PlanSection.read(data["plan"])
    dt = controller.sample_time
    if dt is not None and plan.block_time < dt:
        raise ConfigError(f"plan.block_time must be >= controller.sample_time = {dt:g} s "
                          f"(got {plan.block_time!r})")
    if plan.max_swing_deg is not None and plan.jerk_max is not None:
        raise ConfigError("plan.max_swing_deg is planned for blocks of constant acceleration: "
                          "not with plan.jerk_max (give one of them)")
    if plan.max_swing_deg is not None and drive.jerk_max is not None:
        raise ConfigError("plan.max_swing_deg is planned for blocks of constant acceleration: "
                          "not with drive.jerk_max, which the planner would keep to")
    return plan


def _sensor(data, controller) -> SensorSection | None:
    """``[sensor]``, its frame period a whole number of controller cycles."""
    if "sensor" not in data:
        return None
    sensor = SensorSection.read(data["sensor"])
    dt = controller.sample_time
    if sensor.period is not None and dt is not None:
        frames = sensor.period / dt
        if abs(frames - round(frames)) > 1e-6 * max(frames, 1.0) or round(frames) < 1:
            raise ConfigError(f"sensor.period must be a whole number of controller.sample_time = "
                              f"{dt:g} s (got {sensor.period!r})")
    return sensor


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
    v, a = cf.drive.v_max, cf.drive.a_max
    move = d / v + v / a if d >= v * v / a else 2.0 * math.sqrt(d / a)
    if hoist is not None and cf.drive.hoist_speed and cf.drive.hoist_accel:
        hv, ha = cf.drive.hoist_speed, cf.drive.hoist_accel
        h = abs(hoist[1] - hoist[0])
        move = max(move, h / hv + hv / ha if h >= hv * hv / ha else 2.0 * math.sqrt(h / ha))
    slowest = 2.0 * math.pi / float(np.min(cf.plant(cf.crane.rope_max).natural_frequencies()))
    return move + 2.0 * slowest + 10.0 * cf.drive.lag + SETTLE_WINDOW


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
    n = run_duration(cf, distance, hoist) / cf.controller.sample_time
    limit = MAX_RUN_SAMPLES if limit is None else int(limit)
    if n > limit:
        raise ValueError(
            f"{what} and its settling take about {n * cf.controller.sample_time:.4g} s = {n:.3g} samples of "
            f"controller.sample_time = {cf.controller.sample_time:g} s, more than {limit} a run "
            f"may simulate: raise controller.sample_time, drive.a_max or drive.v_max, or "
            f"shorten the move")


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
