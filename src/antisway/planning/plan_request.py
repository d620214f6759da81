"""What a plan is asked for, checked: the move, the drive's limits, the box, the swing
bound and the grid of blocks the programmes are written on (:class:`PlanRequest`), and the
rigid-body times and corrected lengths it is built from."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import positive
from ..motion import SCurveMove, TrapezoidalMove

__all__ = ["MAX_PLAN_BLOCKS", "CRUISE_BLOCKS", "MAX_PLAN_SAMPLES", "PlanRequest", "plan_request",
           "rigid_body_time", "corrected_lengths"]

#: Most blocks a plan may have: the linear programme (and its time) grows with them, and
#: 1500 blocks already take minutes on two cores.
MAX_PLAN_BLOCKS = 1500
#: A fixed-rope move whose rigid-body time exceeds this many blocks, and that has room for
#: a cruise, is planned as a ramp, a cruise and the mirrored ramp
#: (:func:`~antisway.planning.programme.cruise_move`), whose programmes do not grow with the
#: distance.
CRUISE_BLOCKS = 200
#: Most samples a plan's trajectory may hold (memory: four float arrays of this length).
MAX_PLAN_SAMPLES = 5_000_000


@dataclass(frozen=True)
class PlanRequest:
    """A plan's inputs, checked, and the grid of its blocks.

    Parameters
    ----------
    distance, v_max, a_max, tolerance, dt : float
        Travel (m), speed (m/s) and acceleration (m/s^2) limits, residual tolerance (rad)
        and controller sample time (s).
    jerk_max : float or None
        Jerk limit, m/s^3.
    spread : (float, float)
        Rope and payload half-widths of the box.
    mass_spread, zeta_max : float
        The box's payload-mass half-width and largest damping ratio.
    max_swing : float or None
        Largest payload angle during the move, rad.
    lengths : (float, float) or None
        Rope and payload length factors of the corrected crane (None: no correction).
    hoist : HoistMove or None
    h : float
        Block length, s (a whole number of samples).
    t_rigid : float
        The rigid-body minimum, s.
    n_max : int
        Most blocks searched.
    cruising : bool
        Whether the move is planned as a ramp, a cruise and the mirrored ramp.
    """

    distance: float  # m
    v_max: float  # m/s
    a_max: float  # m/s^2
    tolerance: float  # rad
    dt: float  # s
    jerk_max: float | None  # m/s^3
    spread: tuple
    mass_spread: float
    zeta_max: float
    max_swing: float | None  # rad
    lengths: tuple | None
    hoist: object
    h: float  # s
    t_rigid: float  # s
    n_max: int
    cruising: bool


def plan_request(crane, distance, v_max, a_max, tolerance, sample_time, spread, jerk_max,
                 block_time, max_duration, box_points, hoist, mass_spread, zeta_max, correction,
                 max_swing) -> PlanRequest:
    """The arguments of :func:`~antisway.planning.plan.plan_move`, checked, and its grid.

    Parameters
    ----------
    crane : PendulumChain
        One crane.
    distance, v_max, a_max, tolerance, sample_time, spread, jerk_max, block_time
        As :func:`~antisway.planning.plan.plan_move` takes them.
    max_duration, box_points, hoist, mass_spread, zeta_max, correction, max_swing
        As :func:`~antisway.planning.plan.plan_move` takes them.

    Returns
    -------
    PlanRequest

    Raises
    ------
    ValueError
        The message names the argument and what is allowed.
    """
    if crane.shape != ():
        raise ValueError(f"crane must be one crane, not a batch (got shape {crane.shape})")
    if not (isinstance(box_points, int) and box_points >= 2):
        raise ValueError(f"box_points must be an integer >= 2 (got {box_points!r})")
    limits = _limits(distance, v_max, a_max, tolerance, sample_time, jerk_max)
    box = _box_axes(crane, spread, mass_spread, zeta_max, correction, hoist)
    max_swing = _swing_bound(max_swing, limits["jerk_max"], hoist)
    return PlanRequest(**limits, **box, max_swing=max_swing, hoist=hoist,
                       **_grid(crane, limits, box["spread"], hoist, block_time, max_duration))


def _limits(distance, v_max, a_max, tolerance, sample_time, jerk_max) -> dict:
    """The move's travel, limits, tolerance and sample time, each checked."""
    out = {k: positive(k, v, allow_array=False) for k, v in (
        ("distance", distance), ("v_max", v_max), ("a_max", a_max), ("tolerance", tolerance))}
    if out["tolerance"] >= np.radians(10):
        raise ValueError(f"tolerance must lie in (0, 10 deg) (got {np.degrees(out['tolerance'])!r} "
                         "deg)")
    out["dt"] = positive("sample_time", sample_time, allow_array=False)
    out["jerk_max"] = None if jerk_max is None else positive("jerk_max", jerk_max,
                                                             allow_array=False)
    return out


def _box_axes(crane, spread, mass_spread, zeta_max, correction, hoist) -> dict:
    """The box's rope and payload half-widths, mass and damping axes and corrected lengths,
    checked against each other and the hoist."""
    pair = np.broadcast_to(np.asarray(spread, float), (2,))
    for name, v in zip(("rope spread", "payload spread"), pair):
        if not (np.isfinite(v) and 0 <= v < 0.5):
            raise ValueError(f"{name} must lie in [0, 0.5) (got {float(v)!r})")
    for name, v, hi in (("mass_spread", mass_spread, 0.5), ("zeta_max", zeta_max, 0.3)):
        if not (np.ndim(v) == 0 and np.isfinite(v) and 0 <= v < hi + (name == "zeta_max") * 1e-12):
            raise ValueError(f"{name} must lie in [0, {hi:g}{']' if name == 'zeta_max' else ')'} "
                             f"(got {v!r})")
    if (mass_spread or zeta_max) and hoist is not None:
        raise ValueError("mass_spread and zeta_max are not planned with a hoist")
    lengths = None if correction is None else corrected_lengths(crane, correction)
    if lengths == (1.0, 1.0):
        lengths = None
    if lengths is not None and hoist is not None:
        raise ValueError("a correction is not planned with a hoist (the rope follows the hoist)")
    if hoist is not None and pair[0] != 0:
        raise ValueError(f"rope spread must be 0 with a hoist: the rope length follows the hoist "
                         f"(got {float(pair[0])!r})")
    return {"spread": (float(pair[0]), float(pair[1])), "mass_spread": float(mass_spread),
            "zeta_max": float(zeta_max), "lengths": lengths}


def _swing_bound(max_swing, jerk_max, hoist):
    """The swing bound, rad, checked (None: not bounded)."""
    if max_swing is None:
        return None
    max_swing = positive("max_swing", max_swing, allow_array=False)
    if max_swing >= np.radians(45):
        raise ValueError(f"max_swing must lie in (0, 45 deg) (got {np.degrees(max_swing)!r} deg)")
    if jerk_max is not None or hoist is not None:
        raise ValueError("max_swing is planned for piecewise-constant blocks on a fixed rope: "
                         "not with a jerk limit or a hoist")
    return max_swing


def _grid(crane, limits, spread, hoist, block_time, max_duration) -> dict:
    """The block length, the rigid-body minimum, the most blocks and whether the move
    cruises, with the bounds on the work they ask for."""
    distance, v_max, a_max, dt = (limits[k] for k in ("distance", "v_max", "a_max", "dt"))
    h = max(1, int(round(positive("block_time", block_time, allow_array=False) / dt))) * dt
    t_rigid = rigid_body_time(distance, v_max, a_max, limits["jerk_max"])
    max_duration = max(5 * t_rigid, 2 * h) if max_duration is None else \
        positive("max_duration", max_duration, allow_array=False)
    if max_duration < t_rigid:
        raise ValueError(f"max_duration must be >= the rigid-body minimum {t_rigid:.4g} s for "
                         f"{distance:g} m within the limits (got {max_duration!r})")
    n_rigid = int(np.ceil(t_rigid / h - 1e-9))
    # a cruise needs room for two ramps, each about the rigid ramp plus the slowest period
    period = 2 * np.pi / float(np.min(crane.natural_frequencies())) * np.sqrt(1 + spread[0])
    ramp_room = 2 * v_max * (v_max / a_max + period)
    cruising = hoist is None and n_rigid > CRUISE_BLOCKS and (distance > ramp_room or
                                                              n_rigid > MAX_PLAN_BLOCKS)
    if cruising and t_rigid / dt > MAX_PLAN_SAMPLES:
        raise ValueError(f"distance {distance:g} m: the move takes {t_rigid:.4g} s at least, more "
                         f"than {MAX_PLAN_SAMPLES} samples of {dt:g} s in the trajectory; plan "
                         "it in parts")
    if n_rigid > MAX_PLAN_BLOCKS and not cruising:
        raise ValueError(f"distance {distance:g} m: the rigid-body move alone takes {n_rigid} "
                         f"blocks of {h:g} s, and a plan is limited to {MAX_PLAN_BLOCKS} blocks "
                         f"(the linear programme grows with them); give block_time >= "
                         f"{t_rigid / MAX_PLAN_BLOCKS:.2g} s, or plan a shorter move")
    return {"h": h, "t_rigid": t_rigid, "n_max": max(int(np.floor(max_duration / h)), 2),
            "cruising": cruising}


def rigid_body_time(distance: float, v_max: float, a_max: float,
                    jerk_max: float | None = None) -> float:
    """The minimum time of a move without sway constraints: bang-coast-bang, or the
    fastest S-curve under a jerk limit.

    Parameters
    ----------
    distance : float
        m, > 0.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits, > 0.
    jerk_max : float, optional
        Jerk limit, m/s^3 (None: none).

    Returns
    -------
    float
        s.

    Raises
    ------
    ValueError
        A value that is not finite and positive.
    """
    if jerk_max is None:
        return TrapezoidalMove.from_limits(distance, v_max, a_max).move_time
    return SCurveMove.from_limits(distance, v_max, a_max, jerk_max).move_time


def corrected_lengths(crane, factors) -> tuple[float, float]:
    """Rope and payload length factors whose chain has the corrected frequencies.

    A correction (``[correction]``, :func:`antisway.identify.fit.correction_factors`) says the
    crane swings at ``factors`` times the model's frequencies. The chain with those
    frequencies is found by stretching its lengths: one factor for every length when the
    factors are equal (the frequencies then scale as ``length^-1/2``, exactly), else the
    rope's and the payload's apart (least squares in their logarithms).

    Parameters
    ----------
    crane : PendulumChain
        One crane.
    factors : sequence of float
        Measured over model frequency per mode, lowest first, each in [0.5, 2].

    Returns
    -------
    (float, float)
        Rope and payload length factors.

    Raises
    ------
    ValueError
        A factor out of range, the wrong count, or factors that no rope and payload
        lengths give to 0.5 %.
    """
    om = np.atleast_1d(np.asarray(crane.natural_frequencies(), float))
    c = np.asarray(factors, float)
    if c.shape != om.shape:
        raise ValueError(f"correction must give {om.size} factors, one per mode (got {c.size})")
    if not (np.all(np.isfinite(c)) and np.all((c >= 0.5) & (c <= 2.0))):
        raise ValueError(f"correction factors must lie in [0.5, 2] (got {c.tolist()})")
    if np.allclose(c, c[0], rtol=0, atol=1e-12):
        f = float(c[0]) ** -2
        return f, f
    from scipy.optimize import least_squares  # scipy.optimize: slow to import

    target = np.log(om * c)

    def misfit(u):
        return np.log(np.atleast_1d(crane.scaled(np.exp(u[0]), np.exp(u[1])).natural_frequencies())) - target

    u0 = np.full(2, -2.0 * np.log(float(np.exp(np.mean(np.log(c))))))
    fit = least_squares(misfit, u0, bounds=(np.log(0.2), np.log(5.0)), xtol=1e-14, ftol=1e-14)
    worst = float(np.max(np.abs(np.expm1(misfit(fit.x)))))
    if worst > 5e-3:
        raise ValueError(f"correction factors {c.tolist()}: no rope and payload lengths give these "
                         f"frequencies (closest {100 * worst:.2g} % off); plan on the model")
    return float(np.exp(fit.x[0])), float(np.exp(fit.x[1]))


