"""Applicability boundary of the small-angle model (the paper's Sec. 2.3, Figs. 3-4).

A configuration (l, lp) is *valid* when the peak of ``|theta1|``, ``|theta2|`` and ``|theta3|`` in
the analytic response to a unit impulse of trolley acceleration (a 1 m/s velocity step)
over 0..30 s stays at or below a threshold (the paper's is 10 deg). The valid region is then fitted
with the paper's form ``lp > c0 - c1 (1 - exp(-l/tau1)) - c2 (1 - exp(-l/tau2))``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear, minimize

from .._validate import count, finite_vector, positive
from ..constants import STANDARD_GRAVITY
from ..executors import chunks, run_all
from ..plants import build_plant

__all__ = ["grid_axis", "BoundarySweep", "sweep", "boundary_curve", "transition_points",
           "BoundaryFit", "reference_form", "fit_boundary"]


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
    """The fitted boundary curve; callable on rope lengths.

    The paper's form ``c0 - c1 (1 - exp(-l/tau1)) - c2 (1 - exp(-l/tau2))`` is kept in a
    well-conditioned parametrisation about a reference length ``l_ref`` (the shortest rope
    with a transition):

        lp(l) = level + amp1 exp(-(l - l_ref)/tau1) + amp2 exp(-(l - l_ref)/tau2)

    so that ``c1 = amp1 exp(l_ref/tau1)``, ``c2 = amp2 exp(l_ref/tau2)`` and
    ``c0 = level + c1 + c2``. With a short time constant the paper's c0 and c1 are huge
    and nearly cancel while ``amp1`` stays of the size of the payloads.

    Parameters
    ----------
    l_ref : float
        Reference rope length, m.
    level, amp1, amp2 : float
        m.
    tau1, tau2 : float
        Decay lengths, m, ``tau1 <= tau2``.
    rmse : float
        RMS distance of the transition points from the curve, m.
    misclassified : int
        Grid points on the wrong side of the curve.
    """
    l_ref: float
    level: float
    amp1: float
    tau1: float
    amp2: float
    tau2: float
    rmse: float
    misclassified: int

    def curve(self) -> dict:
        """The well-conditioned constants by name, m."""
        return {"l_ref": self.l_ref, "level": self.level, "amp1": self.amp1,
                "tau1": self.tau1, "amp2": self.amp2, "tau2": self.tau2}

    def constants(self) -> dict:
        """The same curve in the paper's form (c0, c1, tau1, c2, tau2), m.

        c0 and c1 may be very large and nearly cancel; compare curves, not these.
        """
        c1 = self.amp1 * np.exp(self.l_ref / self.tau1)
        c2 = self.amp2 * np.exp(self.l_ref / self.tau2)
        return {"c0": float(self.level + c1 + c2), "c1": float(c1), "tau1": self.tau1,
                "c2": float(c2), "tau2": self.tau2}

    def __call__(self, l):
        return _reference_form(np.asarray(l, float), self.l_ref, self.level, self.amp1,
                               self.tau1, self.amp2, self.tau2)


def reference_form(constants: dict, l_ref: float) -> dict:
    """The paper-form constants (c0, c1, tau1, c2, tau2) about ``l_ref``.

    Parameters
    ----------
    constants : dict
        c0, c1, tau1, c2, tau2, m.
    l_ref : float
        m.

    Returns
    -------
    dict
        level, amp1, tau1, amp2, tau2 and l_ref, m (see :class:`BoundaryFit`).
    """
    c0, c1, t1, c2, t2 = (float(constants[k]) for k in ("c0", "c1", "tau1", "c2", "tau2"))
    return {"l_ref": float(l_ref), "level": c0 - c1 - c2, "amp1": c1 * np.exp(-l_ref / t1),
            "tau1": t1, "amp2": c2 * np.exp(-l_ref / t2), "tau2": t2}


def _decay(l, l_ref, tau):
    # exp(+700) is the largest finite exponential; a curve that far above the grid is as
    # good as infinite for classifying it
    return np.exp(np.minimum(-(l - l_ref) / tau, 700.0))


def _reference_form(l, l_ref, level, amp1, tau1, amp2, tau2):
    return level + amp1 * _decay(l, l_ref, tau1) + amp2 * _decay(l, l_ref, tau2)


#: Bounds of the decay lengths, m, and the log-spaced values per axis the profile is
#: searched over before it is refined.
TAU_BOUNDS = (0.01, 100.0)
TAU_GRID = 17


@dataclass(frozen=True)
class _Data:
    ls: np.ndarray  # rope lengths with a transition, m
    lps: np.ndarray  # their transition payload lengths, m
    all_valid: np.ndarray  # rope lengths whose payloads are all valid: curve <= below
    none_valid: np.ndarray  # all invalid: curve >= above
    below: float
    above: float
    l_ref: float


def _inner(data: _Data, tau1: float, tau2: float):
    """The best (level, amp1, amp2) for fixed decay lengths, and its cost.

    For fixed decay lengths the problem is convex (linear residuals and one-sided linear
    penalties, amp >= 0), so its minimum is unique. It is found by semi-smooth Newton
    steps: each solves the bounded linear least squares of the transition rows and the
    penalties violated at the last solution (exactly, by BVLS); a solution whose violated
    set is its own satisfies the convex problem's optimality conditions. Should the sets
    cycle, the best of the visited solutions is kept.
    """
    def rows(l):
        return np.stack([np.ones_like(l), _decay(l, data.l_ref, tau1),
                         _decay(l, data.l_ref, tau2)], axis=-1)

    A_eq, A_le, A_ge = rows(data.ls), rows(data.all_valid), rows(data.none_valid)

    def residuals(x):
        return np.concatenate([A_eq @ x - data.lps, np.maximum(0.0, A_le @ x - data.below),
                               np.maximum(0.0, data.above - A_ge @ x)])

    le = np.zeros(A_le.shape[0], bool)
    ge = np.zeros(A_ge.shape[0], bool)
    seen, best = set(), None
    for _ in range(2 * (le.size + ge.size) + 4):
        A = np.vstack([A_eq, A_le[le], A_ge[ge]])
        y = np.concatenate([data.lps, np.full(le.sum(), data.below), np.full(ge.sum(), data.above)])
        scale = np.maximum(np.abs(A).max(axis=0), 1e-300)
        x = lsq_linear(A / scale, y, bounds=([-np.inf, 0, 0], np.inf), method="bvls",
                       tol=1e-14).x / scale
        r = residuals(x)
        if best is None or r @ r < best[1]:
            best = (x, float(r @ r), r[:data.ls.size])
        seen.add((le.tobytes(), ge.tobytes()))
        le, ge = A_le @ x > data.below, A_ge @ x < data.above
        if (le.tobytes(), ge.tobytes()) in seen:
            break
    return best


def fit_boundary(result: BoundarySweep) -> BoundaryFit:
    """Least-squares fit of the paper's boundary form to the transition points.

    Rope lengths whose payloads are all valid (all invalid) add one-sided residuals that
    keep the curve below (above) the grid there. Bounds: c1, c2 >= 0 and
    0.01 <= tau1 <= tau2 <= 100 m. For fixed decay lengths the best level and amplitudes
    solve a convex problem exactly; the decay lengths are searched on a log grid and the
    best point refined with bounds (L-BFGS-B), so the global minimum of the profile is
    found and an optimum on a bound is reached exactly. The result is therefore the same
    curve on any machine to rounding, where a local fit of the five constants from a
    start stops anywhere along the near-flat valley that a short decay length leaves.

    Parameters
    ----------
    result : BoundarySweep

    Returns
    -------
    BoundaryFit

    Raises
    ------
    ValueError
        Fewer than 3 rope lengths with a transition (widen the grid).
    """
    ls, lps = transition_points(result)
    if ls.size < 3:
        raise ValueError(f"the sweep has only {ls.size} rope lengths with a transition; "
                         "at least 3 are needed to fit the boundary (widen the grid)")
    step = float(np.diff(result.payload).mean()) if result.payload.size > 1 else 0.0
    data = _Data(ls, lps, result.rope[result.valid.all(axis=1)],
                 result.rope[~result.valid.any(axis=1)],
                 float(result.payload.min() - step / 2), float(result.payload.max() + step / 2),
                 float(ls.min()))
    lo, hi = np.log(TAU_BOUNDS)
    grid = np.linspace(lo, hi, TAU_GRID)

    def profile(u):
        t1, t2 = np.exp(np.clip(u, lo, hi))
        return _inner(data, min(t1, t2), max(t1, t2))[1]

    pairs = [(a, b) for i, a in enumerate(grid) for b in grid[i + 1:]]
    costs = [profile(np.array(p)) for p in pairs]
    u0 = np.array(pairs[int(np.argmin(costs))])
    sol = minimize(profile, u0, method="L-BFGS-B", bounds=[(lo, hi), (lo, hi)],
                   options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 500})
    u = sol.x if sol.fun <= min(costs) else u0
    t1, t2 = sorted(_on_bound(t) for t in np.exp(np.clip(u, lo, hi)))
    (level, amp1, amp2), _, fitted = _inner(data, t1, t2)
    L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
    above = LP > _reference_form(L, data.l_ref, level, amp1, t1, amp2, t2)
    return BoundaryFit(data.l_ref, float(level), float(amp1), t1, float(amp2), t2,
                       float(np.sqrt(np.mean(fitted ** 2))), int(np.sum(above != result.valid)))


def _on_bound(tau: float) -> float:
    """A decay length within rounding of one of ``TAU_BOUNDS`` is that bound."""
    for bound in TAU_BOUNDS:
        if abs(tau - bound) <= 1e-9 * bound:
            return bound
    return float(tau)
