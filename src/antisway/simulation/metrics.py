"""Measures of a simulated run: residual and peak swing, suppression, settling, time cost.

All take a :class:`~antisway.simulation.simulate.Response` and work over its batch (results have
shape ``response.shape``). Angles in rad, times in s.
"""
from __future__ import annotations

import numpy as np

from .._validate import finite, non_negative, positive
from ..constants import TIME_MERGE

__all__ = ["residual_swing", "peak_swing", "suppression_rate", "settling_time", "shaping_time_cost"]


def _after_end_mask(response, window):
    t = response.time
    end = np.asarray(response.command_end)[..., None]
    mask = (t >= end - TIME_MERGE) & (t <= end + window + 1e-9)
    return mask


def residual_swing(response, window: float = 30.0, angle: str = "theta3") -> np.ndarray:
    """Largest ``|angle|`` after the motion ends, over a window.

    Parameters
    ----------
    response : Response
        Must cover the window: its last sample at or after ``command_end + window``.
    window : float
        s, > 0.
    angle : str
        ``"theta3"`` (payload centre of mass), ``"theta1"`` or ``"theta2"``.

    Returns
    -------
    ndarray, shape batch
        rad.

    Raises
    ------
    ValueError
        A window the response does not cover, or an unknown angle.
    """
    window = positive("window", window, allow_array=False)
    needed = float(np.max(response.command_end)) + window
    if response.time[-1] < needed - 1e-9:
        raise ValueError(f"window must fit in the simulated time: it needs t_end >= {needed:g} s "
                         f"(the run ends at {response.time[-1]:g} s)")
    theta = getattr(response, angle)
    return np.max(np.where(_after_end_mask(response, window), np.abs(theta), 0.0), axis=-1)


def peak_swing(response, angle: str = "theta3") -> np.ndarray:
    """Largest ``|angle|`` over the whole run.

    Parameters
    ----------
    response : Response
    angle : str
        ``"theta3"``, ``"theta1"`` or ``"theta2"``.

    Returns
    -------
    ndarray, shape batch
        rad.
    """
    return np.max(np.abs(getattr(response, angle)), axis=-1)


def suppression_rate(residual, baseline) -> np.ndarray:
    """Residual swing reduction relative to a baseline, ``100 (1 - residual / baseline)``.

    Negative when shaping made the swing larger (the paper's condition 6).

    Parameters
    ----------
    residual : float or array_like
        Residual swing, >= 0 (any angle unit, the same as ``baseline``).
    baseline : float or array_like
        The unshaped residual swing, > 0.

    Returns
    -------
    ndarray
        %, broadcast shape.

    Raises
    ------
    ValueError
        Non-finite or empty inputs, a negative residual or a baseline not > 0.
    """

    residual = np.asarray(finite("residual", residual), float)
    baseline = np.asarray(finite("baseline", baseline), float)
    if np.any(residual < 0):
        raise ValueError("residual must be >= 0 (a swing amplitude)")
    if np.any(baseline <= 0):
        raise ValueError("baseline must be > 0 (the unshaped residual swing)")
    return 100.0 * (1.0 - residual / baseline)


def settling_time(response, threshold: float = np.radians(0.5), angle: str = "theta3") -> np.ndarray:
    """Time after the motion ends until ``|angle|`` stays below a threshold.

    Parameters
    ----------
    response : Response
    threshold : float
        rad, > 0.
    angle : str
        ``"theta3"``, ``"theta1"`` or ``"theta2"``.

    Returns
    -------
    ndarray, shape batch
        s: 0 when it never exceeds the threshold after the end, ``inf`` when it still does
        at the last sample (the run was too short to see it settle).
    """
    threshold = positive("threshold", threshold, allow_array=False)
    theta = np.abs(getattr(response, angle))
    t = response.time
    end = np.asarray(response.command_end)
    after = t >= end[..., None] - TIME_MERGE
    over = after & (theta >= threshold)
    any_over = over.any(axis=-1)
    last = t.size - 1 - np.argmax(over[..., ::-1], axis=-1)
    settle = np.where(any_over, t[np.minimum(last + 1, t.size - 1)] - end, 0.0)
    return np.where(any_over & (last == t.size - 1), np.inf, np.maximum(settle, 0.0))


def shaping_time_cost(shaped_command, unshaped_command) -> float:
    """How much longer a shaped command takes than the unshaped one.

    Parameters
    ----------
    shaped_command, unshaped_command : AccelCommand or move

    Returns
    -------
    float
        s.
    """
    cost = shaped_command.end_time - unshaped_command.end_time
    return float(non_negative("shaping time cost", round(cost, 12)))
