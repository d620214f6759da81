"""What a closed-loop run is judged by: settling, cycle time, errors, peaks, residual."""
from __future__ import annotations

import numpy as np

__all__ = ["SETTLE_TOLERANCE", "settle_time", "scores"]

#: The tender's window for the load around its target, m.
SETTLE_TOLERANCE = 0.05


def settle_time(time, error, tolerance: float = SETTLE_TOLERANCE, since: float = 0.0):
    """When ``|error|`` enters ``tolerance`` for good, per lane.

    Parameters
    ----------
    time : ndarray, shape (K,)
        s.
    error : ndarray, shape (N, K)
        m.
    tolerance : float
        m.
    since : float
        Only samples from this time on count, s.

    Returns
    -------
    ndarray, shape (N,)
        s (``since`` when it is within from then on; NaN when it has not settled by the
        end of the run).
    """
    keep = time >= since - 1e-12
    t = time[keep]
    out = np.abs(error[:, keep]) > tolerance
    last = np.where(out.any(axis=1), out.shape[1] - 1 - np.argmax(out[:, ::-1], axis=1), -1)
    settled = np.where(last < 0, t[0], t[np.minimum(last + 1, t.size - 1)])
    return np.where(last == t.size - 1, np.nan, settled)


def scores(run, *, disturbed_until: float = 0.0, window: float = 5.0) -> dict:
    """The figures of merit of every lane of a :class:`ClosedLoopResponse`.

    Parameters
    ----------
    run : ClosedLoopResponse
    disturbed_until : float
        End of the last disturbance (the later of the feedforward's end and a gust's end),
        s: settling is counted from it.
    window : float
        The last ``window`` s of the run give the residual swing and the errors, s.

    Returns
    -------
    dict of ndarray (N,)
        ``cycle_time_s`` (from the start until the load stays within
        :data:`SETTLE_TOLERANCE` of the target), ``settling_time_s`` (the same, counted from
        ``disturbed_until``), ``arrival_s`` (when the trolley last moved more than 1 mm
        from where it ends), ``load_error_m`` and ``trolley_error_m`` (largest over the
        last window), ``peak_speed_m_s``, ``peak_accel_m_s2``, ``residual_deg`` (largest
        ``|theta3|`` over the last window).
    """
    t = run.time
    tail = t >= t[-1] - window - 1e-12
    load_err = run.load_position - run.target
    trolley_err = run.trolley - run.target
    moving = np.abs(run.trolley - run.trolley[:, -1:]) > 1e-3
    arrival = np.where(moving.any(axis=1), t[np.minimum(
        t.size - np.argmax(moving[:, ::-1], axis=1), t.size - 1)], 0.0)
    settle = np.maximum(settle_time(t, load_err, since=disturbed_until) - disturbed_until, 0.0)
    return {"cycle_time_s": settle_time(t, load_err),
            "settling_time_s": settle,
            "arrival_s": arrival,
            "load_error_m": np.abs(load_err[:, tail]).max(axis=1),
            "trolley_error_m": np.abs(trolley_err[:, tail]).max(axis=1),
            "peak_speed_m_s": np.abs(run.trolley_velocity).max(axis=1),
            "peak_accel_m_s2": np.abs(run.trolley_accel).max(axis=1),
            "residual_deg": np.degrees(np.abs(run.theta3[:, tail]).max(axis=1))}
