"""A closed-loop scenario from a crane file: drive, sensors, feedforward and controller."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..cranefile.design import following_modes
from ..motion import HoistMove, TrapezoidalMove, shape
from ..planning.plan import plan_move
from ..cranefile.sections import ControlSection
from ..shapers import design_for_crane
from ..plants.wind import Wind
from .closed_loop import MAX_RUN_TIME, simulate_closed_loop
from .feedback_design import Weights, design_feedback
from .drive import Drive
from .plan_tables import PlanTables, plan_tables
from .runtime import RuntimeDesign
from .runtime_build import runtime_design
from .scenario import build_controller
from .scores import scores
from .sensors import Sensors, SwaySensor
from .two_axes import TwoAxisDesign

__all__ = ["runtime_design_of", "two_axis_design_of", "plan_tables_of", "check_plan_choices", "plans_on_the_drive", "feedforward_words", "Scenario", "through_drive", "feedforward_of", "drive_of", "sensors_of",
           "weights_of", "feedback_of", "gust_wind", "scenario", "run"]

#: Box corners checked by ``--box``: (rope, payload) factors times the file's spread.
BOX_CORNERS = ((0.0, 0.0), (-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0))


def drive_of(cf) -> Drive:
    """The crane file's trolley drive."""
    return Drive(cf.drive.v_max, cf.drive.a_max, cf.drive.lag, cf.drive.jerk_max)


def sensors_of(cf, kind: str | None = None) -> Sensors:
    """The crane file's ``[sensor]`` section; ``kind`` overrides its sway sensor's kind
    (``"none"``: encoders only)."""
    sec = cf.sensor
    kind = (sec.kind if sec is not None else "none") if kind is None else kind
    enc = sec.encoders() if sec is not None else {}
    if kind == "none":
        return Sensors(None, **enc)
    return Sensors(SwaySensor(kind, **(sec.sway() if sec is not None else {})), **enc)


def weights_of(cf) -> Weights:
    """The regulator's and observer's weights of ``[control]``."""
    return Weights(**(cf.control.weights() if cf.control is not None else {}))


def gust_wind(force: float, start: float, rise: float, fall: float) -> Wind:
    """A gust rising linearly to ``force`` N over ``rise`` s from ``start`` s, gone ``fall`` s later."""
    for name, v in (("rise", rise), ("fall", fall)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"gust {name} must be > 0 s (got {v!r})")
    if not (math.isfinite(start) and start >= 0):
        raise ValueError(f"gust start must be >= 0 s (got {start!r})")
    if not (math.isfinite(force) and abs(force) <= 1e7):
        raise ValueError(f"gust force must lie in [-1e7, 1e7] N (got {force!r})")
    return Wind(0.0, gust=([start, start + rise, start + rise + fall], [0.0, force, 0.0]))


@dataclass(frozen=True, eq=False)
class Scenario:
    """What :func:`run` simulates: the controller, the plants and their conditions."""

    controller: object
    plants: object
    rope_error: np.ndarray
    corners: tuple
    hoist: object
    wind: Wind | None
    t_end: float
    feedforward_end: float
    disturbed_until: float


def feedforward_of(cf, nominal, distance: float, hoist=None):
    """The feedforward of ``[control] feedforward``: the planned move over the file's box
    (``plan``, the default; its residual tolerance ``[control] plan_tolerance_deg``, else
    ``[plan] tolerance_deg``) or the file's shaper on a trapezoid at the limits (``shaper``).

    Returns
    -------
    AccelCommand
    """
    spread = (0.0 if hoist else cf.design.rope_uncertainty, cf.design.payload_uncertainty)
    ctl = cf.control or ControlSection()
    if ctl.feedforward == "plan":
        opts = cf.plan_options(hoisting=hoist is not None)
        if ctl.plan_tolerance_deg is not None:
            opts["tolerance"] = math.radians(ctl.plan_tolerance_deg)
        return plan_move(nominal, distance, cf.drive.v_max, cf.drive.a_max, sample_time=cf.controller.sample_time,
                         spread=spread, hoist=hoist, **opts).command
    shaper = design_for_crane(cf.design.shaper, nominal, cf.design.zeta, cf.design.vtol, spread,
                              cf.frequency_factors(), cf.design.prune)
    return shape(TrapezoidalMove.from_limits(distance, cf.drive.v_max, cf.drive.a_max), shaper)


def through_drive(cf, crane, command, spread=(0.0, 0.0), window: float = 30.0,
                  exact: bool = True) -> dict:
    """What the drive's lag costs a feedforward: the move sent as set-points through the
    drive of ``cf`` (its ramp and lag), against the exact acceleration, on the nominal
    crane and the corners of the box.

    Parameters
    ----------
    cf : CraneFile
    crane : Crane
        The nominal crane (batch ``()``).
    command : AccelCommand
    spread : (float, float)
        Rope and payload half-widths of the box.
    window : float
        Residual window after the move, s (at least twelve lags, which a first-order lag
        needs to close a full-speed lag's distance to 1 mm).
    exact : bool
        Also run the exact acceleration on the same corners (a caller that has checked the
        command on the chain already, as :func:`~antisway.planning.plan.plan_move` does,
        can skip it).

    Returns
    -------
    dict
        ``lag_s``; ``residual_deg`` and, with ``exact``, ``exact_residual_deg`` (worst over
        the box, through the drive and with the exact acceleration); ``arrival_delay_s`` (when the trolley
        comes within 1 mm of the target for good, after the command's end; None if it is not
        there by the window's end).
    """
    corners = BOX_CORNERS if any(spread) else BOX_CORNERS[:1]
    rf = np.array([1.0 + a * spread[0] for a, _ in corners])
    pf = np.array([1.0 + b * spread[1] for _, b in corners])
    plants = crane.scaled(rf, pf)
    drive = drive_of(cf)
    t_end = command.end_time + max(window, 12.0 * cf.drive.lag)
    out = {"lag_s": drive.lag}
    runs = (("residual_deg", drive),) + \
        ((("exact_residual_deg", Drive(cf.drive.v_max, cf.drive.a_max, 0.0)),) if exact else ())
    for key, d in runs:
        # the feedforward alone: its design's one rope length is never used for feedback
        rope = float(crane.rope_length)
        ff = build_controller(cf.plant, (rope, rope), crane, d, Sensors(), cf.controller.sample_time,
                              command, t_end, mode="feedforward")
        r = simulate_closed_loop(plants, ff, t_end, drive=d, rope_error=rf)
        tail = r.time >= command.end_time + 5.0 * max(d.lag, cf.controller.sample_time)
        out[key] = float(np.degrees(np.abs(r.theta3[:, tail]).max()))
        if d is drive:
            off = np.abs(r.trolley[0] - command.final_position) > 1e-3
            if off[-1]:
                out["arrival_delay_s"] = None
            else:
                last = r.time[np.flatnonzero(off)[-1] + 1] if off.any() else command.end_time
                out["arrival_delay_s"] = float(last - command.end_time)
    return out


def scenario(cf, *, target=None, rope=None, hoist_to=None, gust=None, sensor=None, mode=None,
             box=False, t_end=None, engage="after_move", controller=None, lag=None,
             latency=None, noise=None, command=None, hoist=None) -> Scenario:
    """The closed-loop scenario of a crane file.

    Parameters
    ----------
    cf : CraneFile
    target : float, optional
        Travel, m (default ``[drive] travel``).
    rope : float, optional
        Rope length at the start, m (default the nominal).
    hoist_to : float, optional
        Rope length to hoist to during the move at the hoist's limits, m.
    gust : (force, start, rise, fall), optional
        N, s, s, s.
    sensor : str, optional
        Sway sensor kind override (``"none"``: encoders only).
    mode : str, optional
        ``"both"``, ``"feedback"`` or ``"feedforward"`` (default ``[control] mode``).
    box : bool
        Also run the uncertainty box's corners (``[design] uncertainty``).
    t_end : float, optional
        Length of the run, s (default: 15 s after the move, the hoist and the gust).
    engage : {"after_move", "always"}
    controller : {"lqr", "mpc"}, optional
        The feedback law (default ``[control] controller``, else the LQR).
    lag, latency, noise : float, optional
        Override the drive's lag (s), the sway sensor's latency (s) and noise.
    command : AccelCommand, optional
        The feedforward, made already (by :func:`feedforward_of`).
    hoist : HoistMove, optional
        A rope profile of its own (instead of ``hoist_to`` at the hoist's limits).

    Returns
    -------
    Scenario
    """
    ctl = cf.control or ControlSection()
    _require_the_payload_mass(cf)
    if cf.drive.jerk_max is not None:
        raise ValueError("[drive] jerk_max is kept by the drive's controller (antisway control, "
                         "export c), not by the batch closed loop that studies other controllers: "
                         "remove it to study them")
    mode = ctl.mode if mode is None else mode
    if t_end is not None and not (math.isfinite(t_end) and 0 < t_end <= MAX_RUN_TIME):
        raise ValueError(f"t_end must lie in (0, {MAX_RUN_TIME:g}] s (got {t_end!r})")
    rope = cf.rope_in_range(rope)
    distance = cf.target_in_runway(target)
    nominal = cf.plant(rope)
    hoist = _hoist_of(cf, rope, hoist, hoist_to)
    spread = (0.0 if hoist else cf.design.rope_uncertainty, cf.design.payload_uncertainty)
    if command is None:
        command = feedforward_of(cf, nominal, distance, hoist)
    wind = None if gust is None else gust_wind(*gust)
    t_end = _run_end(command, hoist, wind, t_end)
    drive, sensors, design = feedback_of(cf, sensor, lag, latency, noise)
    controller = build_controller(cf.plant, (cf.crane.rope_min, cf.crane.rope_max), nominal, drive, sensors,
                                  cf.controller.sample_time, command, t_end, mode=mode, hoist=hoist,
                                  design=design, engage=engage,
                                  controller=controller or ctl.controller,
                                  regulate=ctl.regulate)
    corners = BOX_CORNERS if box else BOX_CORNERS[:1]
    rf = np.array([1.0 + a * spread[0] for a, _ in corners])
    pf = np.array([1.0 + b * spread[1] for _, b in corners])
    plants = nominal.scaled(rf, pf)
    disturbed = max(command.end_time, float(wind.breakpoints[-1]) if wind else 0.0)
    return Scenario(controller, plants, rf, corners, hoist, wind, t_end, command.end_time, disturbed)


def _hoist_of(cf, rope, hoist, hoist_to):
    """The rope's profile of a scenario: ``hoist`` as given, or to ``hoist_to`` m from
    ``rope`` m at the hoist's limits (None: a fixed rope)."""
    if hoist is not None and hoist_to is not None:
        raise ValueError("give hoist or hoist_to, not both")
    if hoist_to is None:
        return hoist
    if cf.drive.hoist_speed is None or cf.drive.hoist_accel is None:
        raise ValueError("--hoist-to needs drive.hoist_speed and drive.hoist_accel in the crane file")
    hoist_to = cf.rope_in_range(hoist_to, "hoist_to")
    return HoistMove.from_limits(rope, hoist_to, cf.drive.hoist_speed, cf.drive.hoist_accel)


def _run_end(command, hoist, wind, t_end):
    """How long a scenario runs, s: ``t_end``, by default 15 s after the move, the hoist
    and the gust, checked against the move's end and :data:`MAX_RUN_TIME`."""
    ends = [command.end_time, hoist.end_time if hoist else 0.0,
            float(wind.breakpoints[-1]) if wind else 0.0]
    t_end = max(ends) + 15.0 if t_end is None else float(t_end)
    if t_end > MAX_RUN_TIME:
        raise ValueError(f"the run would last {t_end:.0f} s, more than {MAX_RUN_TIME:g} s: give a "
                         "nearer target or a shorter --t-end")
    if t_end < command.end_time:
        raise ValueError(f"t_end must be >= the move's end {command.end_time:.3f} s (got {t_end!r})")
    return t_end


def feedback_of(cf, sensor=None, lag=None, latency=None, noise=None):
    """The drive, the sensors and the feedback tables of a crane file, with overrides.

    Parameters
    ----------
    cf : CraneFile
    sensor : str, optional
        Sway sensor kind override (``"none"``: encoders only).
    lag, latency, noise : float, optional
        The drive's lag (s), the sway sensor's latency (s) and noise, instead of the
        file's: the design is made for them, as a file stating them would have it.

    Returns
    -------
    drive : Drive
    sensors : Sensors
    design : ControlDesign
    """
    ctl = cf.control or ControlSection()
    drive = drive_of(cf) if lag is None else Drive(cf.drive.v_max, cf.drive.a_max, lag)
    sensors = sensors_of(cf, sensor)
    if sensors.sway is not None and (latency is not None or noise is not None):
        sensors = replace(sensors, sway=replace(
            sensors.sway, latency=sensors.sway.latency if latency is None else latency,
            noise=sensors.sway.noise if noise is None else noise))
    design = design_feedback(cf.plant, (cf.crane.rope_min, cf.crane.rope_max), drive, sensors, cf.controller.sample_time,
                             weights_of(cf), ctl.table_points)
    return drive, sensors, design


def run(sc: Scenario, seed: int = 0, progress=None):
    """Simulate a scenario: (ClosedLoopResponse, scores dict of per-lane arrays);
    ``progress(done, total)`` in lane-samples."""
    r = simulate_closed_loop(sc.plants, sc.controller, sc.t_end, hoist=sc.hoist, wind=sc.wind,
                             rope_error=sc.rope_error, seed=seed, progress=progress)
    return r, scores(r, disturbed_until=sc.disturbed_until)


def runtime_design_of(cf, sensor: str | None = None, rope_source: str | None = None,
                      design=None, law: str | None = None, plan: PlanTables | None = None,
                      progress=None) -> RuntimeDesign:
    """The runtime controller's design for a crane file: the feedback tables and law of
    ``[control]`` (``mode = "feedforward"``: the regulator never acts), the rope-following
    shaper of ``[design]``, with ``feedforward = "plan"`` the planned moves' tables
    (:func:`plan_tables_of`), the runway of ``[control]`` (default ``[0, travel]``) and the
    hoist limits of ``[drive]``. A ``[control]`` choice the drive's controller cannot run
    (``mode = "feedback"``) is refused (ValueError naming the key).

    Parameters
    ----------
    cf : CraneFile
    sensor : str, optional
        Sway sensor kind override (``"none"``: encoders only).
    rope_source : {"planned", "measured"}, optional
        Default ``[control] rope_source``, else ``"planned"``.
    design : ControlDesign, optional
        Reuse the feedback tables (the same sensors).
    law : {"lqr", "mpc"}, optional
        The feedback law (default ``[control] controller``).
    plan : PlanTables, optional
        Reuse the planned moves' tables (made already for this file).
    progress : callable, optional
        ``progress(done)`` with the planned moves' table ropes done so far.
    """
    ctl = cf.control or ControlSection()
    _refuse_what_the_drive_cannot_run(ctl)
    if plan is None and plans_on_the_drive(cf):
        plan = plan_tables_of(cf, progress)
    _require_the_payload_mass(cf)
    sensors = sensors_of(cf, sensor)
    if ctl.regulate == "load" and (sensors.sway is None or ctl.mode == "feedforward"):
        raise ValueError("[control] regulate = 'load' needs a sway sensor ([sensor] kind) and "
                         "mode = 'both': without them the load's stand-off under a push is not "
                         "observed (set regulate = 'trolley')")
    modes = replace(following_modes(cf), weighting=False)  # a position stream: constant amplitudes
    runway = cf.runway or (min(0.0, cf.drive.travel), max(0.0, cf.drive.travel))
    settings = ctl.thresholds()  # the rest: RuntimeDesign's defaults, the same from Python
    return runtime_design(cf.plant, (cf.crane.rope_min, cf.crane.rope_max), drive_of(cf), sensors,
                          cf.controller.sample_time, runway, hoist_v=cf.drive.hoist_speed or 0.0,
                          hoist_a=cf.drive.hoist_accel or 0.0, weights=weights_of(cf),
                          table_points=ctl.table_points, law=law or ctl.controller, modes=modes,
                          design=design, rope_source=rope_source or ctl.rope_source,
                          regulate=ctl.regulate, quick_stop=ctl.quick_stop,
                          feedback="never" if ctl.mode == "feedforward" else "sensor",
                          plan=plan, **settings)


def two_axis_design_of(cf, sensor: str | None = None, law: str | None = None,
                       plan: PlanTables | None = None) -> TwoAxisDesign:
    """Both travel axes' designs for a crane file: the trolley's (:func:`runtime_design_of`)
    and the bridge's, the same file with ``[drive] v_max_y``, ``a_max_y`` and the runway
    of ``[control] bridge_runway_min/max`` (default from 0 to ``[drive] travel_y``); the
    same crane, hoist, sensors, drive lag, law and thresholds.

    Parameters
    ----------
    cf : CraneFile
    sensor : str, optional
        Sway sensor kind override (``"none"``: encoders only).
    law : {"lqr", "mpc"}, optional
    plan : PlanTables, optional
        The trolley's planned moves' tables, made already (the bridge's are its own).

    Returns
    -------
    TwoAxisDesign

    Raises
    ------
    ValueError
        A file without ``[drive] travel_y``, or a choice either axis refuses.
    """
    if cf.drive.travel_y is None:
        raise ValueError("two axes need [drive] travel_y (and v_max_y, a_max_y): the bridge's "
                         "move and limits")
    ctl = cf.control or ControlSection()
    lo, hi = ctl.bridge_runway(cf.drive.travel_y)
    if not lo < hi:
        raise ValueError(f"[control] bridge_runway_min must be < bridge_runway_max (got [{lo:g}, "
                         f"{hi:g}] m)")
    bridge = replace(cf, drive=replace(cf.drive, v_max=cf.drive.v_max_y, a_max=cf.drive.a_max_y,
                                       travel=cf.drive.travel_y),
                     control=replace(ctl, runway_min=lo, runway_max=hi))
    return TwoAxisDesign(runtime_design_of(cf, sensor, law=law, plan=plan),
                         runtime_design_of(bridge, sensor, law=law))


def feedforward_words(cf, rd: RuntimeDesign) -> str:
    """What the drive's controller moves by, in words (the CLI's and the study's)."""
    shaped = f"rope-following {str(cf.design.shaper).upper()} shaper on a rigid-body profile"
    if rd.plan is None:
        return shaped
    pt = rd.plan
    swing = "" if pt.max_swing is None else \
        f", the payload within {math.degrees(pt.max_swing):.3g} deg while moving"
    return (f"planned moves from tables ({pt.ropes.size} rope{'s' if pt.ropes.size > 1 else ''}, "
            f"{pt.nbytes / 1024:.0f} KiB) from rest at a fixed rope and the design's limits{swing}; "
            f"otherwise the {shaped}")


def plans_on_the_drive(cf) -> bool:
    """Whether the file asks for the planned moves on the drive: ``[control] feedforward =
    "plan"`` (the default, ``"shaper"``, shapes its moves with the ``[design]`` shaper)."""
    ctl = cf.control
    return ctl is not None and ctl.feedforward == "plan"


def check_plan_choices(cf) -> None:
    """Refuse, in one line naming the key, a ``[plan]`` choice the drive's planned moves do
    not hold: a jerk limit of the planner's own, a mass or damping axis, a correction
    (ValueError). The drive's jerk limit holds (the drive's controller averages the
    set-points, a filter that passes no more of any mode, nor of the swing while moving,
    than the move's), and so does ``max_swing_deg``."""
    opts = cf.plan_options()
    stated_jerk = cf.plan is not None and cf.plan.jerk_max is not None
    for key, given in (("jerk_max", stated_jerk),
                       ("mass_spread", bool(opts["mass_spread"])), ("zeta_max", bool(opts["zeta_max"])),
                       ("[correction]", opts["correction"] is not None)):
        if given:
            raise ValueError(f"{key if key.startswith('[') else '[plan] ' + key} is not held by "
                             "the drive's planned moves: remove it, or set [control] feedforward "
                             "= 'shaper'")


def plan_tables_of(cf, progress=None, *, executor=None, cache=None) -> PlanTables:
    """The drive's planned moves for a crane file (:func:`~antisway.control.plan_tables.
    plan_tables`): ``[drive]`` limits, the ``[controller]`` sample time, the ``[design]``
    box, the tolerance of ``[control] plan_tolerance_deg`` (else ``[plan]``), ``[plan]
    block_time`` and ``max_swing_deg``, ``[control] plan_points`` ropes, and moves up to the
    runway's length. A
    ``[plan]`` choice the tables do not hold is refused (:func:`check_plan_choices`).
    ``executor`` (:mod:`antisway.executors`; default this process) and ``cache`` (a folder
    the tables are kept in by what they are made from) are ``plan_tables``'."""
    check_plan_choices(cf)
    ctl = cf.control or ControlSection()
    opts = cf.plan_options()
    tol = opts["tolerance"] if ctl.plan_tolerance_deg is None else math.radians(ctl.plan_tolerance_deg)
    if opts["max_swing"] is not None and not opts["max_swing"] > 2 * tol:
        raise ValueError(f"[plan] max_swing_deg must be above twice the planned moves' tolerance, "
                         f"{math.degrees(2 * tol):.3g} deg, for the drive's tables (got "
                         f"{math.degrees(opts['max_swing']):.3g})")
    lo, hi = cf.runway or (min(0.0, cf.drive.travel), max(0.0, cf.drive.travel))
    return plan_tables(cf.plant, (cf.crane.rope_min, cf.crane.rope_max), cf.drive.v_max, cf.drive.a_max, cf.controller.sample_time,
                       tolerance=tol, longest=hi - lo,
                       spread=(cf.design.rope_uncertainty, cf.design.payload_uncertainty),
                       block_time=opts["block_time"], points=ctl.plan_points,
                       max_swing=opts["max_swing"], progress=progress, executor=executor, cache=cache)


def _require_the_payload_mass(cf) -> None:
    """Refuse a rig whose load mass the file leaves to the default: the observer's wind
    force state is in newtons, so a 1 kg stand-in would scale it wrongly (ValueError)."""
    if "mass" in cf.payload.plant_type.fields and "mass" not in dict(cf.payload.fields):
        raise ValueError(f"payload.mass is needed for the feedback (payload.type = "
                         f"{cf.payload.type!r}): its observer estimates the wind force in N, so give "
                         "the load's mass in kg")


def _refuse_what_the_drive_cannot_run(ctl: ControlSection) -> None:
    """The choices of ``[control]`` the runtime controller has no way to honour, refused in
    one line naming the key (a default that the file does not state is not a choice: the
    drive's feedforward is then the file's shaper, and its export says so)."""
    if ctl.mode == "feedback":
        raise ValueError("[control] mode = 'feedback' is not on the drive's controller, which "
                         "always moves by its feedforward: set mode = 'both' or 'feedforward'")
