"""Applicability boundary of the small-angle model (the paper's Sec. 2.3, Figs. 3-4).

A configuration (l, lp) is *valid* when the peak of ``|theta1|``, ``|theta2|`` and ``|theta3|`` in
the analytic response to a unit impulse of trolley acceleration (a 1 m/s velocity step)
over 0..30 s stays at or below a threshold (the paper's is 10 deg). The valid region is then fitted
with the paper's form ``lp > c0 - c1 (1 - exp(-l/tau1)) - c2 (1 - exp(-l/tau2))``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ._validate import count, finite_vector, positive
from .constants import STANDARD_GRAVITY
from .executors import chunks, run_all
from .plants import build_plant

__all__ = ["grid_axis", "BoundarySweep", "sweep", "boundary_curve", "transition_points",
           "BoundaryFit", "fit_boundary"]


def grid_axis(lo: float, hi: float, step: float, name: str) -> np.ndarray:
    """``lo, lo + step, ..., hi`` (inclusive), validated.

    Parameters
    ----------
    lo, hi : float
        First and last value, m, > 0, ``hi >= lo``.
    step : float
        m, > 0.
    name : str
        The axis ("rope", "payload"), for messages.

    Returns
    -------
    ndarray
        m.

    Raises
    ------
    ValueError
        A bound or step that is not finite and positive, or ``hi < lo``.
    """
    lo = positive(f"{name} minimum", lo, allow_array=False)
    hi = positive(f"{name} maximum", hi, allow_array=False)
    step = positive(f"{name} step", step, allow_array=False)
    if hi < lo:
        raise ValueError(f"{name} maximum must be >= its minimum (got {lo!r} .. {hi!r})")
    return lo + step * np.arange(int(np.floor((hi - lo) / step + 1e-9)) + 1)


@dataclass(frozen=True, eq=False)
class BoundarySweep:
    """Result of :func:`sweep`.

    Parameters
    ----------
    rope : ndarray, shape (n_l,)
        Rope lengths, m.
    payload : ndarray, shape (n_lp,)
        Payload lengths, m.
    peak : ndarray, shape (n_l, n_lp)
        Peak angle of the small-angle model after a 1 m/s velocity step, rad.
    threshold : float
        Validity threshold, rad.
    g : float
        Gravity, m/s^2.
    """

    rope: np.ndarray
    payload: np.ndarray
    peak: np.ndarray
    threshold: float
    g: float

    @property
    def valid(self) -> np.ndarray:
        return self.peak <= self.threshold

    @property
    def valid_count(self) -> int:
        return int(self.valid.sum())

    def valid_configurations(self) -> tuple[np.ndarray, np.ndarray]:
        """(l, lp) of every valid configuration, 1-D arrays in grid order."""
        L, LP = np.meshgrid(self.rope, self.payload, indexing="ij")
        return L[self.valid], LP[self.valid]


def sweep(rope, payload, threshold_deg: float, duration: float = 30.0, dt: float = 0.01,
          g: float = STANDARD_GRAVITY, chunk: int = 512, executor=None) -> BoundarySweep:
    """Peak impulse-response angle of every (l, lp) on a grid, and which are valid.

    Parameters
    ----------
    rope : array_like, shape (n_l,)
        Rope lengths, m, > 0.
    payload : array_like, shape (n_lp,)
        Payload lengths, m, > 0.
    threshold_deg : float
        A configuration is valid when its peak angle stays at or below this, deg.
    duration : float
        Length of the response considered, s.
    dt : float
        Sample time of the response, s.
    g : float
        Gravity, m/s^2.
    chunk : int
        Configurations evaluated per batch.
    executor : Executor, optional
        Where the chunks run (:mod:`antisway.executors`); default this process.

    Returns
    -------
    BoundarySweep

    Raises
    ------
    ValueError
        Empty, non-finite or non-positive lengths, or a bad threshold, duration or step.
    """

    rope = positive("rope", finite_vector("rope", rope))
    payload = positive("payload", finite_vector("payload", payload))
    threshold = np.radians(positive("threshold_deg", threshold_deg, allow_array=False))
    t = np.arange(int(round(positive("duration", duration, allow_array=False)
                            / positive("dt", dt, allow_array=False))) + 1) * dt
    L, LP = np.meshgrid(rope, payload, indexing="ij")
    flat_l, flat_lp = L.ravel(), LP.ravel()
    g = positive("g", g, allow_array=False)
    tasks = [(flat_l[c.start:c.stop], flat_lp[c.start:c.stop], g, t)
             for c in chunks(flat_l.size, count("chunk", chunk, 1, 10**7))]
    peak = np.concatenate(run_all(_peak_angles, tasks, executor))
    return BoundarySweep(rope, payload, peak.reshape(L.shape), float(threshold), g)


def _peak_angles(task) -> np.ndarray:
    """Peak of |theta1|, |theta2|, |theta3| of one chunk of configurations, rad."""
    rope, payload, g, t = task
    r = build_plant("slender", rope, g=g, length=payload).impulse_response(t)
    return np.max(np.maximum(np.maximum(np.abs(r.theta1), np.abs(r.theta2)), np.abs(r.theta3)),
                  axis=-1)


def boundary_curve(l, c0, c1, tau1, c2, tau2):
    """The paper's boundary form ``c0 - c1 (1 - exp(-l/tau1)) - c2 (1 - exp(-l/tau2))``.

    Parameters
    ----------
    l : float or array_like
        Rope length, m.
    c0, c1, c2 : float
        m.
    tau1, tau2 : float
        m.

    Returns
    -------
    ndarray
        The payload length above which the small-angle model is valid, m, shape of ``l``.
    """
    l = np.asarray(l, float)
    return c0 - c1 * (1 - np.exp(-l / tau1)) - c2 * (1 - np.exp(-l / tau2))


def transition_points(result: BoundarySweep) -> tuple[np.ndarray, np.ndarray]:
    """Where validity changes along each rope length of a sweep.

    Parameters
    ----------
    result : BoundarySweep

    Returns
    -------
    l : ndarray
        Rope lengths with both valid and invalid payloads, m.
    lp : ndarray
        For each, the payload length midway between the largest invalid and the smallest
        valid one, m.
    """
    ls, lps = [], []
    step = np.diff(result.payload).mean() if result.payload.size > 1 else 0.0
    for i, l in enumerate(result.rope):
        v = result.valid[i]
        if v.all() or not v.any():
            continue
        first_valid = result.payload[np.argmax(v)]
        ls.append(l)
        lps.append(first_valid - step / 2)
    return np.array(ls), np.array(lps)


@dataclass(frozen=True)
class BoundaryFit:
    """The fitted boundary curve (:func:`boundary_curve`); callable on rope lengths.

    Parameters
    ----------
    c0, c1, tau1, c2, tau2 : float
        Constants, m.
    rmse : float
        RMS distance of the transition points from the curve, m.
    misclassified : int
        Grid points on the wrong side of the curve.
    """
    c0: float
    c1: float
    tau1: float
    c2: float
    tau2: float
    rmse: float  # m, of the fitted curve against the transition points
    misclassified: int  # grid points on the wrong side of the curve

    def constants(self) -> dict:
        return {"c0": self.c0, "c1": self.c1, "tau1": self.tau1, "c2": self.c2, "tau2": self.tau2}

    def __call__(self, l):
        return boundary_curve(l, self.c0, self.c1, self.tau1, self.c2, self.tau2)


def _residuals(p, ls, lps, all_valid, none_valid, below, above):
    return np.concatenate([
        boundary_curve(ls, *p) - lps,
        np.maximum(0.0, boundary_curve(all_valid, *p) - below),
        np.maximum(0.0, above - boundary_curve(none_valid, *p))])


#: Function evaluations of a start's screening run, of a full run, and how far behind the
#: leading start (cost ratio) a start may be after screening to be run to the end.
SCREEN_NFEV, FULL_NFEV, SCREEN_FACTOR = 1000, 20000, 4.0


def _fit_from(task):
    x0, lower, upper, data, max_nfev = task
    return least_squares(_residuals, x0, bounds=(lower, upper), x_scale="jac",
                         max_nfev=max_nfev, args=data)


def fit_boundary(result: BoundarySweep, starts=(), executor=None) -> BoundaryFit:
    """Least-squares fit of the paper's boundary form to the transition points (scipy).

    Rope lengths whose payloads are all valid (all invalid) add one-sided residuals that
    keep the curve below (above) the grid there. Bounds: c0, c1, c2 >= 0 and
    0.01 <= tau <= 100 m. The lowest cost of the starts run to the end is kept; the two
    exponentials are ordered so that tau1 <= tau2.

    Parameters
    ----------
    result : BoundarySweep
    starts : sequence of dict
        Extra starting points (the five constants by name), tried before two generic ones.
        Every start is first run for ``SCREEN_NFEV`` evaluations; those within
        ``SCREEN_FACTOR`` of the best cost then are run to convergence.
    executor : Executor, optional
        Runs the starts as separate tasks (:mod:`antisway.executors`).

    Returns
    -------
    BoundaryFit

    Raises
    ------
    ValueError
        Fewer than 5 rope lengths with a transition (widen the grid).
    """
    ls, lps = transition_points(result)
    if ls.size < 5:
        raise ValueError(f"the sweep has only {ls.size} rope lengths with a transition; "
                         "at least 5 are needed to fit 5 constants (widen the grid)")
    step = float(np.diff(result.payload).mean()) if result.payload.size > 1 else 0.0
    all_valid = result.rope[result.valid.all(axis=1)]
    none_valid = result.rope[~result.valid.any(axis=1)]
    below = result.payload.min() - step / 2  # the curve must pass under an all-valid column
    above = result.payload.max() + step / 2  # and over an all-invalid one

    starts = [[s[k] for k in ("c0", "c1", "tau1", "c2", "tau2")] for s in starts] + [
        [lps.max() * 2, lps.max() * 2, ls.min(), lps.max() / 2, ls.mean()],
        [lps.max(), lps.max() - lps.min(), np.ptp(ls) / 5 + 0.1, 1.0, np.ptp(ls) + 1],
    ]
    lower = [0, 0, 0.01, 0, 0.01]
    upper = [np.inf, np.inf, 100, np.inf, 100]

    data = (ls, lps, all_valid, none_valid, below, above)
    tasks = [(np.clip(x0, np.array(lower) + 1e-9, np.minimum(upper, 1e6)), lower, upper, data)
             for x0 in starts]
    # screen every start on a short budget, then run only the promising ones to the end
    # (a start far behind after SCREEN_NFEV evaluations has never won on the paper's grid)
    screened = run_all(_fit_from, [t + (SCREEN_NFEV,) for t in tasks], executor)
    lead = min(s.cost for s in screened)
    keep = [t for t, s in zip(tasks, screened) if s.cost <= SCREEN_FACTOR * lead]
    best = None
    for sol in run_all(_fit_from, [t + (FULL_NFEV,) for t in keep], executor):
        if best is None or sol.cost < best.cost:
            best = sol
    c0, c1, t1, c2, t2 = best.x
    if t1 > t2:
        c1, t1, c2, t2 = c2, t2, c1, t1
    L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
    predicted = LP > boundary_curve(L, c0, c1, t1, c2, t2)
    rmse = float(np.sqrt(np.mean(best.fun[:ls.size] ** 2)))
    return BoundaryFit(float(c0), float(c1), float(t1), float(c2), float(t2), rmse,
                       int(np.sum(predicted != result.valid)))
