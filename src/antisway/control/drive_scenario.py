"""The crane file's move on the drive's controller: what ``antisway control`` simulates.

One :class:`~antisway.control.runtime.RuntimeController` per plant (the nominal crane, and
the corners of the uncertainty box with ``box``), each run by
:func:`~antisway.control.runtime_simulation.run_runtime` on its own nonlinear chain with
the file's sensors and drive: the controller that ``antisway export c`` generates, with the
same design, shaper, law and thresholds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..cranefile.sections import ControlSection
from ..plants.wind import Wind
from .closed_loop import MAX_RUN_TIME
from .drive import Drive
from .from_file import BOX_CORNERS, feedback_of, gust_wind, runtime_design_of
from .profile import Profile
from .runtime import RUNTIME_STATUS, RuntimeController, RuntimeDesign
from .runtime_simulation import run_runtime
from .scores import scores

__all__ = ["DriveScenario", "DriveRuns", "drive_scenario", "run_drive_scenario"]


@dataclass(frozen=True, eq=False)
class DriveScenario:
    """What :func:`run_drive_scenario` runs.

    Parameters
    ----------
    rd : RuntimeDesign
        The drive's controller.
    plants : list of Crane
        The true cranes, one per lane, at the starting rope.
    rope_error, payload_factor : ndarray (N,)
        Each lane's true rope over the encoder's, and its payload length over the nominal.
    start_rope, target, hoist_to : float
        m (``hoist_to``: the rope at the end; the start's when the hoist stays).
    wind : Wind or None
    drive : Drive
        The true drive.
    t_end : float
        Length of the run, s.
    move_estimate : float
        When the feedforward's move ends at the latest (the rigid profile at the limits in
        force while hoisting, the hoist's move, and the shaper's longest length), s.
    gust_end : float
        When the gust is over, s (0: no gust).
    """

    rd: RuntimeDesign
    plants: list
    rope_error: np.ndarray
    payload_factor: np.ndarray
    start_rope: float
    target: float
    hoist_to: float
    wind: Wind | None
    drive: Drive
    t_end: float
    move_estimate: float
    gust_end: float


@dataclass(frozen=True, eq=False)
class DriveRuns:
    """The lanes of a :class:`DriveScenario`, stacked (N lanes, K samples), with the fields
    :func:`~antisway.control.scores.scores` and the figures read.

    Parameters
    ----------
    time : ndarray (K,)
        s.
    trolley, trolley_velocity, trolley_accel, rope_length, load_offset, theta3 : ndarray (N, K)
        m, m/s, m/s^2, m, m, rad.
    commands, hoist_commands : ndarray (N, K)
        The set-points sent, m/s.
    status : ndarray of int (N, K)
        :data:`~antisway.control.runtime.RUNTIME_STATUS` bits.
    measurements : dict of ndarray (N, K)
        What reached the controller: ``trolley``, ``rope``, ``sway``.
    force_estimate : ndarray (N, K)
        The observer's wind force, N.
    target : float
        m.
    feedforward_end : ndarray (N,)
        When each lane's feedforward move was over (first sample ``engaged``), s; NaN if
        it never was.
    inputs : list of list of Inputs
        What each lane's controller was given, sample by sample (to replay it, in C).
    """

    time: np.ndarray
    trolley: np.ndarray
    trolley_velocity: np.ndarray
    trolley_accel: np.ndarray
    rope_length: np.ndarray
    load_offset: np.ndarray
    theta3: np.ndarray
    commands: np.ndarray
    hoist_commands: np.ndarray
    status: np.ndarray
    measurements: dict
    force_estimate: np.ndarray
    target: float
    feedforward_end: np.ndarray
    inputs: list

    @property
    def load_position(self) -> np.ndarray:
        return self.trolley + self.load_offset

    def has(self, name: str) -> np.ndarray:
        """Samples whose status has a bit.

        Parameters
        ----------
        name : str
            A :data:`~antisway.control.runtime.RUNTIME_STATUS` name.

        Returns
        -------
        ndarray of bool, shape (N, K)
        """
        return (self.status & RUNTIME_STATUS[name]) != 0


def drive_scenario(cf, *, target=None, rope=None, hoist_to=None, gust=None, sensor=None,
                   mode=None, box=False, t_end=None, controller=None, lag=None, latency=None,
                   noise=None, plan=None) -> DriveScenario:
    """The crane file's move on the drive's controller.

    Parameters
    ----------
    cf : CraneFile
    target : float, optional
        Travel from 0, m (default ``[drive] travel``).
    rope : float, optional
        Rope at the start, m (default the nominal).
    hoist_to : float, optional
        Rope to hoist to during the move, m.
    gust : (force, start, rise, fall), optional
        N, s, s, s.
    sensor : str, optional
        Sway sensor kind override (``"none"``: encoders only).
    mode : {"both", "feedforward"}, optional
        Default ``[control] mode`` (``"feedback"`` has no form on the drive: refused).
    box : bool
        Also the corners of the uncertainty box.
    t_end : float, optional
        Length of the run, s (default 15 s after the move, the hoist and the gust).
    controller : {"lqr", "mpc"}, optional
        The law (default ``[control] controller``).
    lag, latency, noise : float, optional
        The drive's lag (s), the sway sensor's latency (s) and noise: the design is made
        for them, as a file stating them would have it.
    plan : PlanTables, optional
        The planned moves' tables, made already for this file (``feedforward = "plan"``).

    Returns
    -------
    DriveScenario
    """
    ctl = cf.control or ControlSection()
    mode = ctl.mode if mode is None else mode
    if mode == "feedback":
        raise ValueError("mode 'feedback' is not on the drive's controller, which always moves by "
                         "its feedforward: use 'both' or 'feedforward'")
    if t_end is not None and not (math.isfinite(t_end) and 0 < t_end <= MAX_RUN_TIME):
        raise ValueError(f"t_end must lie in (0, {MAX_RUN_TIME:g}] s (got {t_end!r})")
    rope = cf.rope_in_range(rope)
    distance = cf.target_in_runway(target)
    hoist_to = rope if hoist_to is None else cf.rope_in_range(hoist_to, "hoist_to")
    if hoist_to != rope and (cf.drive.hoist_speed is None or cf.drive.hoist_accel is None):
        raise ValueError("--hoist-to needs drive.hoist_speed and drive.hoist_accel in the crane file")
    drive, _, design = feedback_of(cf, sensor, lag, latency, noise)
    rd = runtime_design_of(cf, sensor, design=design, law=controller, plan=plan)
    if mode == "feedforward":
        rd = replace(rd, feedback="never")
    hoisting = hoist_to != rope
    fv, fa = (rd.speed_factor, rd.accel_factor) if hoist_to < rope else (1.0, 1.0)
    move = Profile(0.0, 0.0, 0.0, distance, cf.drive.v_max / fv, cf.drive.a_max / fa).t_end
    if hoisting:
        move = max(move, Profile(0.0, rope, 0.0, hoist_to, rd.hoist_v, rd.hoist_a).t_end)
    move += (rd.settle_samples + 1) * cf.controller.sample_time
    wind = None if gust is None else gust_wind(*gust)
    gust_end = float(wind.breakpoints[-1]) if wind is not None else 0.0
    t_end = max(move, gust_end) + 15.0 if t_end is None else float(t_end)
    if t_end > MAX_RUN_TIME:
        raise ValueError(f"the run would last {t_end:.0f} s, more than {MAX_RUN_TIME:g} s: give a "
                         "nearer target or a shorter --t-end")
    if t_end < move:
        raise ValueError(f"t_end must be >= the move's end {move:.3f} s (got {t_end!r})")
    spread = (0.0 if hoisting else cf.design.rope_uncertainty, cf.design.payload_uncertainty)
    corners = BOX_CORNERS if box else BOX_CORNERS[:1]
    rf = np.array([1.0 + a * spread[0] for a, _ in corners])
    pf = np.array([1.0 + b * spread[1] for _, b in corners])
    nominal = cf.plant(rope)
    plants = [nominal.scaled(float(f), float(p)) for f, p in zip(rf, pf)]
    return DriveScenario(rd, plants, rf, pf, rope, distance, hoist_to, wind, drive, t_end, move,
                         gust_end)


def run_drive_scenario(sc: DriveScenario, seed: int = 0, progress=None):
    """Run every lane of a scenario.

    Parameters
    ----------
    sc : DriveScenario
    seed : int
        Of the sensors' noise and dropouts (the same for every lane).
    progress : callable, optional
        ``progress(done, total)`` in lane-samples.

    Returns
    -------
    runs : DriveRuns
    scores : dict of ndarray (N,)
        :func:`~antisway.control.scores.scores`, the settling counted from the later of
        the nominal lane's move end and the gust's end.
    """
    dt = sc.rd.dt
    K = int(math.ceil(sc.t_end / dt - 1e-9)) + 1
    N = len(sc.plants)

    def commands(k, t, state):
        return {"target": sc.target, "hoist_target": sc.hoist_to}

    runs = []
    for i, (plant, rf) in enumerate(zip(sc.plants, sc.rope_error)):
        def tick(k, state, i=i):
            if progress is not None and (k % 100 == 0 or k == K - 1):
                progress(i * K + k + 1, N * K)
            return False
        ctl = RuntimeController(sc.rd, 0.0, sc.start_rope)  # what the hoist encoder reads
        runs.append(run_runtime(plant, ctl, sc.rd, K, commands, wind=sc.wind, drive=sc.drive,
                                rope_error=float(rf), seed=seed, on_sample=tick))
    stack = {name: np.stack([getattr(r, name) for r in runs]) for name in
             ("trolley", "trolley_velocity", "trolley_accel", "rope", "load_offset", "theta3",
              "command", "hoist_command", "status")}
    engaged = (stack["status"] & RUNTIME_STATUS["engaged"]) != 0
    time = runs[0].time
    ff_end = np.where(engaged.any(axis=1), time[np.argmax(engaged, axis=1)], np.nan)
    out = DriveRuns(time, stack["trolley"], stack["trolley_velocity"], stack["trolley_accel"],
                    stack["rope"], stack["load_offset"], stack["theta3"], stack["command"],
                    stack["hoist_command"], stack["status"],
                    {k: np.stack([r.readings[k] for r in runs]) for k in ("trolley", "rope", "sway")},
                    np.stack([r.force_estimate for r in runs]), sc.target, ff_end,
                    [r.inputs for r in runs])
    moved = ff_end[0] if np.isfinite(ff_end[0]) else sc.move_estimate
    return out, scores(out, disturbed_until=max(float(moved), sc.gust_end))
