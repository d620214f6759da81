"""Natural frequencies and damping of the swing, identified from a measured angle log.

The free swing is fitted by a sum of damped sinusoids plus a drift line,

    theta(t) = c0 + c1 t + sum_k exp(-zeta_k w_k t) (a_k cos(w_dk t) + b_k sin(w_dk t)),
    w_dk = w_k sqrt(1 - zeta_k^2),

by variable projection: for given (w_k, zeta_k) the amplitudes and the drift are a linear
least-squares solve, and scipy's ``least_squares`` adjusts the frequencies and dampings.
Starts come from the peaks of a bounded periodogram (:mod:`antisway.identify.periodogram`), one
mode at a time on what the modes found so far leave unexplained.

The log as it comes off a rig (held frames, moves, a rope that changes) is taken apart by
:func:`antisway.identify.from_log.identify_log`; this module fits a window that is a free
swing.

* **Model order by evidence** (:func:`supported`): one mode more is kept only where the
  Bayesian information criterion falls, with the residual's autocorrelation taken into
  account (the effective number of independent samples), its amplitude is significant and
  it is resolved from the others.
* **Uncertainty.** 95 % confidence intervals of every frequency and damping ratio from the
  fit's Jacobian, scaled by the residual (so they widen with model error) and widened for
  its autocorrelation.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np

from .linear_fit import coefficients
from .logs import LogError
from .periodogram import decimate, periodogram, uniform

__all__ = ["LogError", "Identified", "identify", "supported", "correction_factors", "effective_samples",
           "SWING_HZ_MAX", "ZETA_SWING_MAX", "MIN_CYCLES", "MAX_FIT_SAMPLES", "Z95"]

#: No crane swing mode lies above this, Hz (a 2.5 mm pendulum swings at 10 Hz).
SWING_HZ_MAX = 10.0
#: A mode damped more than this is a transient (a filter's or a drive's), not a swing.
ZETA_SWING_MAX = 0.5
#: Fewest periods of the lowest mode a fitted window must hold.
MIN_CYCLES = 2.0
#: Longest series fitted directly; a longer one is fitted on its decimated form.
MAX_FIT_SAMPLES = 200_000
#: Two-sided 95 % quantile of the normal distribution.
Z95 = 1.959963984540054


@dataclass(frozen=True, eq=False)
class Identified:
    """Modes identified from a log.

    Parameters
    ----------
    omegas : ndarray, shape (modes,)
        Undamped natural frequencies, rad/s, ascending.
    zetas : ndarray, shape (modes,)
        Damping ratios.
    amplitudes : ndarray, shape (modes,)
        Initial envelope of each mode, rad.
    offset : float
        rad.
    rmse : float
        Of the fit, rad.
    samples : int
        Samples fitted.
    omega_ci, zeta_ci : ndarray, shape (modes, 2)
        95 % confidence intervals, rad/s and -.
    bic : float
        Bayesian information criterion of the fit (effective samples).
    n_eff : float
        Samples of the residual that count as independent.
    coefficients : ndarray, shape (2 + 2 modes,), or None
        Offset (rad), drift (rad/s), then each mode's cosine and sine amplitudes (rad).
    t0 : float
        The time the fit's clock starts from, s.
    """

    omegas: np.ndarray
    zetas: np.ndarray
    amplitudes: np.ndarray
    offset: float
    rmse: float
    samples: int
    omega_ci: np.ndarray | None = None
    zeta_ci: np.ndarray | None = None
    bic: float = float("nan")
    n_eff: float = float("nan")
    coefficients: np.ndarray | None = None
    t0: float = 0.0

    def curve(self, t) -> np.ndarray:
        """The fitted swing at times ``t`` (s, the log's clock), rad.

        Parameters
        ----------
        t : array_like, shape (n,)

        Returns
        -------
        ndarray, shape (n,)
        """
        if self.coefficients is None:
            raise ValueError("this fit carries no coefficients to evaluate")
        tt = np.asarray(t, float) - self.t0
        return _basis(tt, self.omegas, self.zetas) @ self.coefficients


def _basis(t, w, z):
    wd = w * np.sqrt(1 - z * z)
    env = np.exp(-np.outer(t, z * w))
    return np.hstack([np.ones((t.size, 1)), t[:, None], env * np.cos(np.outer(t, wd)),
                      env * np.sin(np.outer(t, wd))])


def effective_samples(residual) -> float:
    """Samples of a residual that count as independent: n / (1 + 2 sum of its positive
    autocorrelations), summed until they first fall below 0.05 (at most n / 4 lags).

    Parameters
    ----------
    residual : ndarray, shape (n,)

    Returns
    -------
    float
    """
    r = residual - residual.mean()
    n = r.size
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfft(r, nfft)
    acf = np.fft.irfft(f * np.conj(f), nfft)[: n // 4 + 1]
    if acf[0] <= 0:
        return float(n)
    rho = acf[1:] / acf[0]
    stop = np.flatnonzero(rho < 0.05)
    tail = rho[: stop[0]] if stop.size else rho
    return float(n / max(1.0 + 2.0 * tail.sum(), 1.0))


def _fit(tt, theta, start):
    from scipy.optimize import least_squares  # scipy.optimize: slow to import

    m = start.size // 2

    def resid(p):
        A = _basis(tt, np.exp(p[:m]), np.exp(p[m:]))
        coef = coefficients(A, theta)
        return A @ coef - theta

    w0 = np.exp(start[:m])
    lower = np.concatenate([np.log(w0 * 0.8), np.full(m, np.log(1e-5))])
    upper = np.concatenate([np.log(w0 * 1.2), np.full(m, np.log(0.9))])
    return least_squares(resid, np.clip(start, lower + 1e-9, upper - 1e-9), bounds=(lower, upper),
                         x_scale="jac", xtol=1e-12, ftol=1e-12)


def _result(tt, theta, p, sol, n_modes) -> Identified:
    w, z = np.exp(p[:n_modes]), np.exp(p[n_modes:])
    A = _basis(tt, w, z)
    coef = coefficients(A, theta)
    residual = theta - A @ coef
    amp = np.hypot(coef[2:2 + n_modes], coef[2 + n_modes:])
    n = tt.size
    rss = float(residual @ residual)
    n_eff = effective_samples(residual)
    k = 4 * n_modes + 2
    s2 = rss / max(n - k, 1)
    J = sol.jac
    try:
        cov = np.linalg.pinv(J.T @ J) * s2 * (n / n_eff)
    except np.linalg.LinAlgError:  # pragma: no cover - pinv converges for finite J
        cov = np.full((2 * n_modes, 2 * n_modes), np.inf)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    spread = np.exp(np.minimum(Z95 * sd, 50.0))  # the parameters are log(omega), log(zeta)
    w_ci = np.stack([w / spread[:n_modes], w * spread[:n_modes]], axis=-1)
    z_ci = np.stack([z / spread[n_modes:], np.minimum(z * spread[n_modes:], 1.0)], axis=-1)
    bic = n_eff * np.log(max(rss, 1e-300) / n) + k * np.log(max(n_eff, 2.0))
    order = np.argsort(w)
    m = n_modes
    coef_sorted = np.concatenate([coef[:2], coef[2:2 + m][order], coef[2 + m:][order]])
    return Identified(w[order], z[order], amp[order], float(coef[0]), float(np.sqrt(rss / n)), n,
                      w_ci[order], z_ci[order], float(bic), float(n_eff), coef_sorted)


def identify(t, theta, modes: int = 2, omega_range: tuple[float, float] | None = None) -> Identified:
    """Fit a given number of damped modes to a free-swing log (see the module docstring).

    Parameters
    ----------
    t, theta : array_like, shape (n,)
        Times (s, strictly increasing; uneven sampling and gaps are fine) and angles (rad).
    modes : int
        Number of modes to fit, in [1, 4].
    omega_range : (float, float), optional
        Band searched for the starts, rad/s; default two periods in the log up to the
        Nyquist frequency of the median spacing (and :data:`SWING_HZ_MAX`).

    Returns
    -------
    Identified

    Raises
    ------
    LogError
        A ``ValueError``: shapes that differ, too few samples, or no fit.
    """
    t = np.asarray(t, float)
    theta = np.asarray(theta, float)
    if t.shape != theta.shape or t.ndim != 1:
        raise LogError("t and theta must be 1-D arrays of equal length")
    if not (isinstance(modes, (int, np.integer)) and 1 <= modes <= 4):
        raise LogError(f"modes must be an integer in [1, 4] (got {modes!r})")
    if t.size < 10 * modes + 10:
        raise LogError(f"the log has {t.size} usable samples; at least {10 * modes + 10} are needed")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(theta)) and np.all(np.diff(t) > 0)):
        raise LogError("t must increase strictly and t, theta be finite")
    tt = t - t[0]
    span = float(tt[-1])
    u = uniform(tt, theta)
    lo, hi = omega_range or (2 * np.pi * MIN_CYCLES / span,
                             2 * np.pi * min(0.5 / u.dt, SWING_HZ_MAX))
    if tt.size > MAX_FIT_SAMPLES or u.x.size > MAX_FIT_SAMPLES:
        u = decimate(u, hi / (2 * np.pi))
        keep = u.valid
        tt, theta = u.t[keep], u.x[keep]
    found = _fit_modes(tt, theta, u, modes, lo, hi)
    return replace(found, t0=float(t[0]))


def _fit_modes(tt, theta, u, modes, lo, hi) -> Identified:
    """``modes`` modes on the samples (tt, theta), starts from the uniform form ``u``."""
    p = np.zeros(0)
    grid_t = u.t
    resid_u = u.x - u.x.mean()
    sol = None
    for k in range(modes):
        freq, power = periodogram(type(u)(u.t0, u.dt, resid_u, u.valid), lo / (2 * np.pi),
                                  hi / (2 * np.pi))
        if freq.size < 3:
            raise LogError("the band holds too few frequencies to search: the log is too short")
        inner = np.flatnonzero((power[1:-1] > power[:-2]) & (power[1:-1] >= power[2:])) + 1
        w_grid = 2 * np.pi * freq
        if p.size:  # not a peak already taken
            taken = np.exp(p[:k])
            inner = inner[np.all(np.abs(w_grid[inner, None] / taken - 1) > 0.05, axis=1)]
        if inner.size == 0:
            raise LogError(f"the log shows only {k} distinct modes; {modes} were asked for")
        w_new = w_grid[inner[np.argmax(power[inner])]]
        start = np.concatenate([p[:k], [np.log(w_new)], p[k:], [np.log(0.01)]])
        sol = _fit(tt, theta, start)
        p = sol.x
        w, z = np.exp(p[:k + 1]), np.exp(p[k + 1:])
        coef = coefficients(_basis(tt, w, z), theta)
        resid_u = np.where(u.valid, u.x - _basis(grid_t, w, z) @ coef, 0.0)
    return _result(tt, theta, p, sol, modes)


def supported(new: Identified, old: Identified, span: float, band_width: float) -> str | None:
    """Why the fit with one mode more is not supported by the log, or None where it is.

    It is supported by a lower information criterion, every pair of modes resolved, and
    every amplitude above what noise reaches at 5 % false-alarm probability anywhere in
    the band (``span * band_width`` independent frequencies searched).

    Parameters
    ----------
    new, old : Identified
        The fits with one mode more and the one before.
    span : float
        The window, s.
    band_width : float
        The band searched, Hz.

    Returns
    -------
    str or None
    """
    k = new.omegas.size
    if np.any(new.zetas > ZETA_SWING_MAX):
        return f"{k} modes: one is damped beyond zeta {ZETA_SWING_MAX:g} (a transient, not a swing)"
    n_eff = min(new.n_eff, old.n_eff)  # one count of independent samples for both orders
    gain = n_eff * 2.0 * np.log(max(new.rmse, 1e-300) / max(old.rmse, 1e-300))
    extra = 4 * (k - old.omegas.size) * np.log(max(n_eff, 2.0))
    if not gain + extra < 0:
        return f"{k} modes: no lower information criterion"
    w = new.omegas
    half = 0.5 * (new.omega_ci[:, 1] - new.omega_ci[:, 0])
    for i, j in itertools.combinations(range(w.size), 2):
        gap = abs(w[i] - w[j])
        if gap < 2 * np.pi / span or gap < 3 * (half[i] + half[j]):
            return (f"{k} modes: a lower information criterion, but modes at "
                    f"{w[i] / (2 * np.pi):.4g} and {w[j] / (2 * np.pi):.4g} Hz are not resolved "
                    "from each other in this window")
    searched = max(span * band_width, 1.0)
    factor = np.sqrt(2.0 * np.log(searched / 0.05))
    sigma = new.rmse * np.sqrt(2.0 / max(new.n_eff, 1.0))
    weak = new.amplitudes <= factor * sigma
    if np.any(weak):
        f = new.omegas[np.argmax(weak)] / (2 * np.pi)
        return (f"{k} modes: a lower information criterion, but the one at {f:.4g} Hz is no "
                "larger than noise reaches somewhere in the band")
    return None


def correction_factors(identified: Identified, crane) -> dict:
    """Identified over model frequency per mode, for a crane file's ``[correction]``.

    Each identified frequency is matched to one model mode, in order, so that the sum of
    ``|log(identified / model)|`` is least (a log rarely shows the high modes of a long
    chain). Modes the log does not show keep the factor 1.

    Parameters
    ----------
    identified : Identified
    crane : Crane
        The model of the crane the log came from.

    Returns
    -------
    dict
        ``factors`` (one per model mode, lowest first), ``matched_modes`` (the model mode,
        from 0, of each identified frequency), and for a rig of one or two modes with every
        mode identified also the paper's ``a1`` (higher mode) and ``a2`` (lowest mode).

    Raises
    ------
    LogError
        More frequencies identified than the model has modes.
    """
    model = np.atleast_1d(crane.natural_frequencies())
    seen = identified.omegas
    if seen.size > model.size:
        raise LogError(f"the crane model has {model.size} modes but {seen.size} were identified "
                       "(use --modes to match)")
    best = min(itertools.combinations(range(model.size), seen.size),
               key=lambda idx: float(np.sum(np.abs(np.log(seen / model[list(idx)])))))
    factors = np.ones(model.size)
    factors[list(best)] = seen / model[list(best)]
    out = {"factors": factors.tolist(), "matched_modes": list(best)}
    if model.size == seen.size == 1:
        out["a2"] = float(factors[0])
    elif model.size == seen.size == 2:
        out.update(a1=float(factors[1]), a2=float(factors[0]))
    return out
