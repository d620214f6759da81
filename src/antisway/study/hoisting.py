"""Shaping while hoisting, compared: fixed shapers, smoothers and the rope-following shaper.

For one crane and one travel at its drive limits, every hoisting case (hauling in and paying
out over the whole rope range, the hoist starting before, during and after the travel) is
simulated on the nonlinear chain with each method, and scored by the residual swing over
the window after *all* motion has stopped (trolley and hoist), the peak drive command, the
move time and the final position error.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..simulation import metrics
from ..constants import ROPE_SOURCES
from ..motion import AccelCommand, HoistMove, TrapezoidalMove, shape
from ..rope_following import follow_rope
from ..shapers import (
    Shaper,
    ShaperTable,
    StreamingShaper,
    design,
    multimode,
    triangle_smoother,
)
from ..simulation.simulate import simulate

__all__ = ["TIMINGS", "HoistingRow", "hoisting_comparison", "delayed"]

#: (label, when the hoist starts relative to the travel): before, during, after.
TIMINGS = (("before", -5.0), ("during", 5.0), ("after", None))


@dataclass(frozen=True)
class HoistingRow:
    """One (case, method) result.

    Parameters
    ----------
    case : str
        Hoist direction and when it starts ("haul in, hoist during").
    method : str
    residual_deg : float
        Largest payload angle over the window after all motion stops, deg.
    residual_pct : float
        The same, % of the unshaped move's.
    peak_command_m_s : float
        Largest trolley speed commanded, m/s.
    move_time_s : float
        When the trolley command ends, s.
    position_error_m : float
        Distance from the target at the end, m.
    """

    case: str
    method: str
    residual_deg: float
    residual_pct: float
    peak_command_m_s: float
    move_time_s: float
    position_error_m: float


def _fixed(family, crane, rope, zeta, vtol):
    c = crane.scaled(rope / float(np.asarray(crane.rope_length)))
    return multimode(family, np.atleast_1d(c.natural_frequencies()), zeta, vtol, prune_tol=None)


def hoisting_comparison(crane, rope_min, rope_max, distance, v_max, a_max, hoist_speed,
                        hoist_accel, family="zvd", zeta=0.0, vtol=0.05, window=30.0,
                        timings=TIMINGS) -> list:
    """Every hoisting case x method.

    Parameters
    ----------
    crane : PendulumChain
        One crane; its rope length is replaced by the hoist's.
    rope_min, rope_max : float
        The hoisting range, m; each case hoists over all of it.
    distance, v_max, a_max : float
        The travel at the drive limits: m, m/s, m/s^2.
    hoist_speed, hoist_accel : float
        Hoist limits, m/s, m/s^2.
    family : str
        The shaper family of the fixed and the following shapers.
    zeta, vtol : float
    window : float
        Residual window after all motion stops, s.
    timings : sequence of (str, float or None)
        When the hoist starts relative to the travel start (s); None: when it ends.

    Returns
    -------
    list of HoistingRow
    """

    move = TrapezoidalMove.from_limits(distance, v_max, a_max)
    rows = []
    for direction, (l0, l1) in (("haul in", (rope_max, rope_min)),
                                ("pay out", (rope_min, rope_max))):
        for label, offset in timings:
            offset = move.move_time if offset is None else offset
            travel_start = max(0.0, -offset)
            hoist = HoistMove.from_limits(l0, l1, hoist_speed, hoist_accel,
                                          start=max(0.0, offset))
            case = f"{direction}, hoist {label}"
            longest = crane.scaled(rope_max / float(np.asarray(crane.rope_length)))
            lowest = float(np.min(longest.natural_frequencies()))
            methods = {
                "unshaped": Shaper.unit(),
                "fixed at start": _fixed(family, crane, l0, zeta, vtol),
                "fixed at end": _fixed(family, crane, l1, zeta, vtol),
                "fixed at mean": _fixed(family, crane, 0.5 * (l0 + l1), zeta, vtol),
                "triangle smoother": triangle_smoother(lowest, zeta),
            }
            commands = {}
            for name, s in methods.items():
                shaped = shape(move, s)
                commands[name] = (delayed(shaped, travel_start), shaped.end_time + travel_start)
            commands["table hand-over"] = _table_handover(crane, rope_min, rope_max, family,
                                                          zeta, vtol, move, hoist, travel_start)
            for mode in ROPE_SOURCES:
                c = follow_rope(crane, distance, v_max, a_max, hoist, family=family, zeta=zeta,
                                vtol=vtol, mode=mode, start=travel_start)
                commands[f"following, {mode}"] = (c.command(), c.end_time)
            base = None
            for name, (cmd, end) in commands.items():
                t_end = max(end, hoist.end_time) + window
                r = simulate(crane, cmd, t_end, hoist=hoist)
                res = float(np.degrees(metrics.residual_swing(r, window)))
                base = res if name == "unshaped" else base
                rows.append(HoistingRow(case, name, res, 100.0 * res / base,
                                        float(np.max(np.abs(r.velocity))), float(end),
                                        float(abs(r.position[-1] - distance))))
    return rows


def _table_handover(crane, rope_min, rope_max, family, zeta, vtol, move, hoist, start,
                    dt=0.01, points=8, every=0.5):
    """Today's hoisting shaper: a table of shapers over rope length, handed over by
    ``StreamingShaper.set_shaper`` whenever the rope has moved ``every`` m."""

    l0 = float(np.asarray(crane.rope_length))

    def factors(rope):
        c = crane.scaled(rope / l0)
        return [design(family, float(w), zeta, vtol) for w in np.atleast_1d(c.natural_frequencies())]

    table = ShaperTable.build(factors, rope_min, rope_max, points)
    rope0 = float(hoist.length(0.0))
    stream = StreamingShaper(table.filter(rope0, dt), dt, max_generations=256)
    cmd = move.command()
    horizon = start + cmd.end_time + 4 * max(f.duration for f in factors(rope_max)) + 1
    t = dt * np.arange(int(np.ceil(horizon / dt)) + 1)
    local = np.clip(t - start, 0.0, cmd.end_time)
    v_in = np.where((t >= start) & (t - start <= cmd.end_time), cmd.evaluate(local)[1], 0.0)
    out, last = np.empty(t.size), rope0
    for k, (tk, vk) in enumerate(zip(t, v_in)):
        rope = float(hoist.length(tk))
        if abs(rope - last) >= every:
            stream.set_shaper(table.filter(rope, dt))
            last = rope
        out[k] = stream.push(float(vk))
    moving = np.nonzero(np.abs(out) > 1e-12)[0]
    end = int(moving[-1]) + 2
    v = out[:end + 1]
    v[-1] = 0.0
    a = np.diff(v) / dt
    return AccelCommand(t[:end + 1].copy(), a, np.zeros_like(a), "table"), float(t[end])


def delayed(command, start):
    """A command started later.

    Parameters
    ----------
    command : AccelCommand
    start : float
        Delay, s (<= 0: the command itself).

    Returns
    -------
    AccelCommand
        At rest until ``start``, then ``command``.
    """
    if start <= 0:
        return command
    return AccelCommand(np.concatenate([[0.0], command.breakpoints + start]),
                        np.concatenate([[0.0], command.accel]),
                        np.concatenate([[0.0], command.jerk]), command.name)
