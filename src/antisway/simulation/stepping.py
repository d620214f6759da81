"""The fixed-step grid every nonlinear simulation path steps on.

The planar path (:mod:`antisway.simulation.simulate`) and the spatial path
(:mod:`antisway.simulation.spatial_sim`) share it: the Dormand-Prince 8 tableau, the union of every
input's breakpoints with each command's (acceleration, jerk) on each segment, steps of at
most ``h_max`` that land on every breakpoint, and the hoist's rope length, speed and
acceleration at every stage.
"""
from __future__ import annotations

import numpy as np

from .. import _dop853 as DOP853
from ..constants import TIME_MERGE as MERGE_TIME
from ..motion import as_command

__all__ = ["N_STAGES", "RK_A", "RK_B", "RK_C_END", "as_commands", "segment_table", "check_hoist",
           "step_grid", "hoist_tables", "shortest_rope"]

#: Stages of the Runge-Kutta method.
N_STAGES = DOP853.N_STAGES
#: Its coefficient matrix and weights.
RK_A = np.ascontiguousarray(DOP853.A[:N_STAGES, :N_STAGES], dtype=float)
RK_B = np.ascontiguousarray(DOP853.B, dtype=float)
#: Stage nodes plus the step's end, where the output derivative is taken.
RK_C_END = np.append(DOP853.C[:N_STAGES], 1.0)


def as_commands(command):
    """The trolley commands of one move or a list of them.

    Parameters
    ----------
    command : AccelCommand, move, or list of them

    Returns
    -------
    list of AccelCommand

    Raises
    ------
    ValueError
        An empty list, or something that is not a command.
    """
    if isinstance(command, (list, tuple)):
        if not command:
            raise ValueError("command must not be an empty list")
        return [as_command(c) for c in command]
    return [as_command(command)]


def segment_table(cmds, t_end, extra=()):
    """Union of every input's breakpoints up to t_end; per-command (accel, jerk) on each.

    Parameters
    ----------
    cmds : list of AccelCommand
    t_end : float
        End of the run, s.
    extra : sequence of array_like
        Further breakpoints (output samples, hoist and gust breakpoints), s.

    Returns
    -------
    bp : ndarray, shape (m + 1,)
        Breakpoints from 0 to ``t_end``, s.
    accel, jerk : ndarray, shape (n_commands, m)
        Each command's acceleration and jerk at the start of each segment.
    """
    bp = np.unique(np.concatenate([c.breakpoints for c in cmds] + [np.asarray(e, float) for e in extra]
                                  + [[0.0, t_end]]))
    bp = bp[(bp >= 0) & (bp <= t_end)]
    bp = bp[np.concatenate([[True], np.diff(bp) > MERGE_TIME])]
    if bp[-1] < t_end:
        bp = np.append(bp, t_end)
    starts = bp[:-1]
    a = np.empty((len(cmds), starts.size))
    j = np.empty_like(a)
    for k, c in enumerate(cmds):
        a[k], j[k] = c.segment_values(starts)
    return bp, a, j


def check_hoist(hoist):
    """A hoist profile, checked for ``length(t)``, ``speed(t)`` and ``accel(t)``.

    Parameters
    ----------
    hoist : HoistMove or object, or None

    Returns
    -------
    object or None
        ``hoist`` itself.

    Raises
    ------
    ValueError
        One of the three functions is missing.
    """
    if hoist is None:
        return None
    for name in ("length", "speed", "accel"):
        if not callable(getattr(hoist, name, None)):
            raise ValueError(f"hoist must have length(t), speed(t) and accel(t) "
                             f"(got {type(hoist).__name__} without {name})")
    return hoist


def step_grid(bp, h_max):
    """Steps of at most ``h_max`` landing on every breakpoint.

    Parameters
    ----------
    bp : ndarray, shape (m + 1,)
        Breakpoints, s.
    h_max : float
        Longest step, s.

    Returns
    -------
    segment : ndarray of int, shape (S,)
        The segment of each step.
    t0, h : ndarray, shape (S,)
        Start and length of each step, s.
    fresh : ndarray of bool, shape (S,)
        Whether the step starts a segment.
    """
    seg_len = np.diff(bp)
    per_seg = np.maximum(1, np.ceil(seg_len / h_max - 1e-9).astype(int))
    seg = np.repeat(np.arange(seg_len.size), per_seg)
    first = np.repeat(np.cumsum(per_seg) - per_seg, per_seg)
    k = np.arange(seg.size) - first
    h = seg_len[seg] / per_seg[seg]
    return seg, bp[seg] + k * h, h, k == 0


def hoist_tables(hoist, bp, seg, t0, h):
    """Rope length, speed and acceleration at every stage of every step.

    Parameters
    ----------
    hoist : HoistMove or object with length, speed and accel
    bp : ndarray
        Breakpoints, s.
    seg, t0, h : ndarray, shape (S,)
        The steps (:func:`step_grid`).

    Returns
    -------
    ndarray, shape (S, N_STAGES + 1, 3)
        m, m/s, m/s^2.
    """
    tau = (t0 - bp[seg])[:, None] + RK_C_END[None, :] * h[:, None]
    if hasattr(hoist, "rope_command") and hasattr(hoist, "start_length"):
        rc = hoist.rope_command()  # exact piecewise polynomial on every segment
        a, j = rc.segment_values(bp[:-1])
        _, v, x = rc.evaluate(bp[:-1])
        a, j, v, x = a[seg, None], j[seg, None], v[seg, None], x[seg, None]
        length = hoist.start_length + x + v * tau + a * tau**2 / 2 + j * tau**3 / 6
        speed = v + a * tau + j * tau**2 / 2
        accel = a + j * tau
    else:
        t = bp[seg][:, None] + tau
        length, speed, accel = (np.broadcast_to(np.asarray(f(t), float), t.shape)
                                for f in (hoist.length, hoist.speed, hoist.accel))
    return np.ascontiguousarray(np.stack([length, speed, accel], axis=-1))


def shortest_rope(hoist, bp, min_rope):
    """The shortest rope over the run, checked against ``min_rope``.

    Parameters
    ----------
    hoist : HoistMove or object with length, speed and accel
    bp : ndarray
        Breakpoints, s.
    min_rope : float
        Shortest rope accepted, m.

    Returns
    -------
    float
        m.

    Raises
    ------
    ValueError
        The profile is not finite, or the rope gets shorter than ``min_rope``.
    """
    seg, t0, h, _ = step_grid(bp, max(float(bp[-1]) / 4000.0, 1e-3))
    tab = hoist_tables(hoist, bp, seg, t0, h)
    if not np.all(np.isfinite(tab)):
        raise ValueError("hoist length, speed and accel must be finite over the whole run")
    shortest = float(tab[..., 0].min())
    if shortest < min_rope:
        t_bad = float((t0[:, None] + RK_C_END * h[:, None]).ravel()[np.argmin(tab[..., 0].ravel())])
        raise ValueError(f"rope length must stay >= min_rope_length = {min_rope:g} m along the "
                         f"hoist profile (it reaches {shortest:g} m at t = {t_bad:.3g} s)")
    return shortest
