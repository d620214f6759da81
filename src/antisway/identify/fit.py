"""Natural frequencies and damping of the swing, identified from a measured angle log.

The free swing is fitted by a sum of damped sinusoids plus a drift line,

    theta(t) = c0 + c1 t + sum_k exp(-zeta_k w_k t) (a_k cos(w_dk t) + b_k sin(w_dk t)),
    w_dk = w_k sqrt(1 - zeta_k^2),

by variable projection: for given (w_k, zeta_k) the amplitudes and the drift are a linear
least-squares solve, and scipy's ``least_squares`` adjusts the frequencies and dampings.
Starts come from the peaks of a bounded periodogram (:mod:`antisway.identify.periodogram`), one
mode at a time on what the modes found so far leave unexplained.

:func:`identify_log` takes a log as it comes off a rig:

* **Updates, not samples.** A sensor that updates at 29 Hz logged at 140 Hz repeats its
  values; only the first sample of each update is kept, and the band ends at the Nyquist
  frequency of the true update rate (and at :data:`SWING_HZ_MAX`, or ``band``).
* **Band.** It starts at two periods in the fitted window; a swing slower than that is a
  refusal (too few cycles), not a wrong answer.
* **Free swing only.** With a trolley position or speed column the fit starts where the
  drive stopped. Without one, the last half of the log is fitted, and the window is
  extended back for as long as the model still explains the log; where it stops doing so
  the swing was forced (a move), and that is reported.
* **Model order by evidence.** One, two, ... modes are fitted and the number with the
  least Bayesian information criterion kept, with the residual's autocorrelation taken
  into account (the effective number of independent samples), and a mode is kept only if
  its amplitude is significant and it is resolved from the others.
* **Uncertainty.** 95 % confidence intervals of every frequency and damping ratio from the
  fit's Jacobian, widened for the residual's autocorrelation.
* **Refusals with reasons:** too short, too few cycles, no free swing, aliased, saturated.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np

from .logs import Log, LogError
from .periodogram import decimate, hold_runs, periodogram, uniform

__all__ = ["LogError", "Identified", "LogFit", "identify", "identify_log", "correction_factors",
           "SWING_HZ_MAX", "ZETA_SWING_MAX", "MIN_CYCLES", "MAX_FIT_SAMPLES", "Z95", "encoder_jitter",
           "JITTER_BAND"]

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
#: Misfit, as a share of the free swing's size, beyond which a stretch of the log is forced.
FORCED_SHARE = 0.05
#: A fraction of repeated samples above which the log is taken as held updates.
HELD_FRACTION = 0.3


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


@dataclass(frozen=True, eq=False)
class LogFit:
    """What :func:`identify_log` found, and how.

    Parameters
    ----------
    modes : Identified
        The chosen fit.
    window : (float, float)
        The fitted part of the log, s.
    window_reason : str
        Why it starts there.
    forced_until : float or None
        The end of the forced (driven) part of the log, s, where one was found.
    band_hz : (float, float)
        The frequencies searched.
    update_rate_hz : float
        The log's rate of fresh samples.
    repeated : float
        Fraction of samples that repeated the one before (held updates).
    decimated_to_hz : float or None
        The rate the window was decimated to before the fit, if it was.
    bic : dict
        Number of modes -> information criterion of each order tried.
    """

    modes: Identified
    window: tuple
    window_reason: str
    forced_until: float | None
    band_hz: tuple
    update_rate_hz: float
    repeated: float
    decimated_to_hz: float | None
    bic: dict


def _basis(t, w, z):
    wd = w * np.sqrt(1 - z * z)
    env = np.exp(-np.outer(t, z * w))
    return np.hstack([np.ones((t.size, 1)), t[:, None], env * np.cos(np.outer(t, wd)),
                      env * np.sin(np.outer(t, wd))])


def _effective_samples(residual) -> float:
    """Samples of a residual that count as independent: n / (1 + 2 sum of its positive
    autocorrelations), summed until they first fall below 0.05 (at most n / 4 lags)."""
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
        coef, *_ = np.linalg.lstsq(A, theta, rcond=None)
        return A @ coef - theta

    w0 = np.exp(start[:m])
    lower = np.concatenate([np.log(w0 * 0.8), np.full(m, np.log(1e-5))])
    upper = np.concatenate([np.log(w0 * 1.2), np.full(m, np.log(0.9))])
    return least_squares(resid, np.clip(start, lower + 1e-9, upper - 1e-9), bounds=(lower, upper),
                         x_scale="jac", xtol=1e-12, ftol=1e-12)


def _result(tt, theta, p, sol, n_modes) -> Identified:
    w, z = np.exp(p[:n_modes]), np.exp(p[n_modes:])
    A = _basis(tt, w, z)
    coef, *_ = np.linalg.lstsq(A, theta, rcond=None)
    residual = theta - A @ coef
    amp = np.hypot(coef[2:2 + n_modes], coef[2 + n_modes:])
    n = tt.size
    rss = float(residual @ residual)
    n_eff = _effective_samples(residual)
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
        coef, *_ = np.linalg.lstsq(_basis(tt, w, z), theta, rcond=None)
        resid_u = np.where(u.valid, u.x - _basis(grid_t, w, z) @ coef, 0.0)
    return _result(tt, theta, p, sol, modes)


def encoder_jitter(x) -> float:
    """The standard deviation of a trolley column's noise (encoder jitter and quantisation),
    in its own unit: from the median of its second differences, which a move's smooth
    motion barely touches (a sample's noise enters three of them, sqrt(6) times its own).

    Parameters
    ----------
    x : ndarray, shape (N,)

    Returns
    -------
    float
    """
    d2 = np.diff(np.asarray(x, float), 2)
    if d2.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0))


#: How many noise deviations (:func:`encoder_jitter`) a trolley column must leave its
#: resting value by to count as moving.
JITTER_BAND = 5.0


def _free_window(log_t, theta, trolley, kind):
    """(start s, reason, forced until) of the free swing from a trolley column: the trolley
    has stopped once it stays at rest, to within its encoder's noise."""
    x = np.asarray(trolley, float)
    noise = encoder_jitter(x)
    if kind == "speed":
        peak = float(np.max(np.abs(x)))
        moving = np.abs(x) > max(1e-3, 0.01 * peak, JITTER_BAND * noise)
    else:
        tail = x[-max(5, x.size // 20):]
        rest = float(np.median(tail))
        # at rest: within the noise band of where it ends (and 0.1 mm, a quantum's floor)
        moving = np.abs(x - rest) > max(JITTER_BAND * noise, 1e-4)
    if not moving.any():
        return float(log_t[0]), "the trolley column shows no move", None
    stop = float(log_t[np.flatnonzero(moving)[-1]])
    if stop >= log_t[-1] - 1e-12:
        raise LogError("no free swing: the trolley is still moving at the end of the log")
    return stop, "the trolley stopped there (trolley column)", stop


def _forced_part(tt, theta, fit: Identified, t_fit0):
    """The end of the part of the log the free-swing model does not explain, or None."""
    w, z = fit.omegas, fit.zetas
    A = _basis(tt - t_fit0, w, z)
    mine = tt >= t_fit0
    coef, *_ = np.linalg.lstsq(A[mine], theta[mine], rcond=None)
    resid = theta - A @ coef
    base = float(np.sqrt(np.mean(resid[mine] ** 2)))
    swing = float(np.std(theta[mine]))
    # forcing (a move) misfits by the order of the swing itself; a model extrapolated back
    # over a long clean log drifts by far less than FORCED_SHARE of it
    allowed = 3.0 * base + FORCED_SHARE * swing
    period = 2 * np.pi / float(w.min())
    edges = np.arange(tt[0], t_fit0 + 1e-9, period)
    worst_end = None
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (tt >= a) & (tt < b)
        if sel.sum() >= 4 and np.sqrt(np.mean(resid[sel] ** 2)) > allowed:
            worst_end = b
    return worst_end


def identify_log(log: Log, modes: int | None = None, max_modes: int = 3,
                 band: tuple[float, float] | None = None) -> LogFit:
    """Identify the swing's modes from a log as it comes off a rig (module docstring).

    Parameters
    ----------
    log : Log
        From :func:`antisway.identify.logs.read_log`.
    modes : int, optional
        Fit exactly this many modes (1-4); default: chosen by evidence up to ``max_modes``.
    max_modes : int
        Most modes tried, in [1, 4].
    band : (float, float), optional
        Frequencies to search, Hz (narrowed to what the log can show).

    Returns
    -------
    LogFit

    Raises
    ------
    LogError
        One line with the reason: too short, too few cycles, no free swing, aliased,
        saturated, or a bad argument.
    """
    if modes is not None and not (isinstance(modes, (int, np.integer)) and 1 <= modes <= 4):
        raise LogError(f"modes must be an integer in [1, 4] (got {modes!r})")
    if not (isinstance(max_modes, (int, np.integer)) and 1 <= max_modes <= 4):
        raise LogError(f"max_modes must be an integer in [1, 4] (got {max_modes!r})")
    if band is not None:
        pair = np.asarray(band, dtype=float).ravel()
        if pair.size != 2 or not (np.all(np.isfinite(pair)) and 0 <= pair[0] < pair[1]):
            raise LogError(f"band must be LO,HI in Hz with 0 <= LO < HI (got {band!r})")
        band = (float(pair[0]), float(pair[1]))
    t, theta = log.t, log.theta
    if t.size < 20:
        raise LogError(f"too short: the log has {t.size} usable samples; at least 20 are needed")
    span_all = float(t[-1] - t[0])
    # held updates: keep the first sample of each
    _check_saturation(theta)
    t_u, th_u, repeated = hold_runs(t, theta)
    if repeated < HELD_FRACTION:
        t_u, th_u, repeated_used = t, theta, 0.0
    else:
        repeated_used = repeated
    rate = (t_u.size - 1) / span_all if span_all > 0 else 0.0
    # the free part of the log
    forced, reason = None, "the whole log (no trolley column, no forcing found)"
    start = float(t[0])
    if log.trolley is not None:
        start, reason, forced = _free_window(t, theta, log.trolley, log.trolley_kind)
    keep = t_u >= start
    tw, thw = t_u[keep], th_u[keep]
    if tw.size < 20:
        raise LogError("no free swing: fewer than 20 samples after the drive stopped")
    nyquist = 0.5 * rate
    hi = min(nyquist, SWING_HZ_MAX, band[1] if band else np.inf)
    dec = None
    if tw.size > MAX_FIT_SAMPLES:  # one anti-alias decimation, then every fit is small
        u = decimate(uniform(tw, thw), hi)
        tw, thw = u.t[u.valid], u.x[u.valid]
        dec = 1.0 / u.dt
    fits, bic = _orders(tw, thw, modes, max_modes, band, hi)
    if log.trolley is None:  # where does the model stop explaining the log?
        half = tw >= tw[0] + 0.5 * (tw[-1] - tw[0])
        fh, _ = _orders(tw[half], thw[half], len(fits[-1].omegas) if modes is None else modes,
                        len(fits[-1].omegas) if modes is None else modes, band, hi)
        end_forced = _forced_part(tw - tw[0], thw, fh[-1], float(tw[half][0] - tw[0]))
        if end_forced is not None:
            forced = float(tw[0] + end_forced)
            start = forced
            reason = "the part before it is forced (the free-swing model does not explain it)"
            keep = tw >= start
            tw, thw = tw[keep], thw[keep]
            if tw.size < 20:
                raise LogError("no free swing: the log is driven almost to its end")
            fits, bic = _orders(tw, thw, modes, max_modes, band, hi)
    best = fits[-1]
    window = (float(tw[0]), float(tw[-1]))
    span = window[1] - window[0]
    w_low = float(best.omegas.min())
    if w_low * span / (2 * np.pi) < MIN_CYCLES:
        raise LogError(f"too few cycles: the fitted window ({span:.3g} s) holds "
                       f"{w_low * span / (2 * np.pi):.2g} periods of the lowest mode; at least "
                       f"{MIN_CYCLES:g} are needed")
    if np.max(best.omegas) / (2 * np.pi) > 0.8 * nyquist:
        raise LogError(f"aliased: a mode at {np.max(best.omegas) / (2 * np.pi):.3g} Hz is near "
                       f"the sensor's Nyquist frequency ({nyquist:.3g} Hz at {rate:.3g} fresh "
                       "samples/s); it may be a faster swing folded down")
    lo = MIN_CYCLES / span
    return LogFit(best, window, reason, forced, (max(lo, band[0] if band else 0.0), hi), rate,
                  repeated_used, dec, bic)


#: Share of the samples at the angle's extreme above which the sensor is taken as clipped (a
#: sine quantised to 1 % of its amplitude spends about 4.5 % of the time at its extreme).
SATURATED_FRACTION = 0.05


def _check_saturation(theta):
    """Refuse a log whose angle never moves, or sticks at its extreme (a sensor at the end
    of its range)."""
    n = theta.size
    if theta.max() == theta.min():
        raise LogError(f"no motion: every angle sample is {theta.max():.6g} rad; the log holds "
                       "no swing to identify")
    for ext in (theta.max(), theta.min()):
        at = int(np.sum(theta == ext))
        if at >= max(10, SATURATED_FRACTION * n) and abs(ext) > 0:
            raise LogError(f"saturated: {at} samples sit at the extreme {ext:.6g} rad; the "
                           "sensor's range was exceeded, so the swing there is unknown")


def _orders(tw, thw, modes, max_modes, band, hi):
    """Fits of 1.. modes; the last one is the chosen order. Returns (fits, bic per order)."""
    span = float(tw[-1] - tw[0])
    lo = max(MIN_CYCLES / span, band[0] if band else 0.0)
    if lo >= hi:
        raise LogError(f"too few cycles: a {span:.3g} s window resolves swings above {lo:.3g} Hz "
                       f"only (two periods), and the band ends at {hi:.3g} Hz")
    _slow_check(tw, thw, lo, hi, span)
    orders = [modes] if modes is not None else range(1, max_modes + 1)
    fits, bic = [], {}
    for m in orders:
        try:
            f = identify(tw, thw, m, (2 * np.pi * lo, 2 * np.pi * hi))
        except LogError:
            if not fits:
                raise
            break
        if modes is None and fits and not _supported(f, fits[-1], span, hi - lo):
            bic[m] = f.bic
            break
        bic[m] = f.bic
        fits.append(f)
    _edge_check(fits[-1], lo, span)
    return fits, bic


def _supported(new: Identified, old: Identified, span: float, band_width: float) -> bool:
    """Whether the fit with one mode more is supported by the log: a lower information
    criterion, every pair of modes resolved, and every amplitude above what noise reaches
    at 5 % false-alarm probability anywhere in the band (``span * band_width`` independent
    frequencies searched)."""
    if np.any(new.zetas > ZETA_SWING_MAX):
        return False
    n_eff = min(new.n_eff, old.n_eff)  # one count of independent samples for both orders
    gain = n_eff * 2.0 * np.log(max(new.rmse, 1e-300) / max(old.rmse, 1e-300))
    extra = 4 * (new.omegas.size - old.omegas.size) * np.log(max(n_eff, 2.0))
    if not gain + extra < 0:
        return False
    w = new.omegas
    half = 0.5 * (new.omega_ci[:, 1] - new.omega_ci[:, 0])
    for i, j in itertools.combinations(range(w.size), 2):
        gap = abs(w[i] - w[j])
        if gap < 2 * np.pi / span or gap < 3 * (half[i] + half[j]):
            return False
    searched = max(span * band_width, 1.0)
    factor = np.sqrt(2.0 * np.log(searched / 0.05))
    sigma = new.rmse * np.sqrt(2.0 / max(new.n_eff, 1.0))
    return bool(np.all(new.amplitudes > factor * sigma))


def _slow_check(tw, thw, lo, hi, span):
    """Refuse a window whose strongest swing is slower than two periods in it."""
    u = uniform(tw - tw[0], thw)
    if u.x.size > MAX_FIT_SAMPLES:
        u = decimate(u, hi)
    x = u.x - np.polyval(np.polyfit(u.t, u.x, 1), u.t)  # drift is not swing
    freq, power = periodogram(type(u)(u.t0, u.dt, x, u.valid), 0.0, hi)
    if freq.size > 2 and freq[int(np.argmax(power[1:])) + 1] < lo:
        raise LogError(f"too few cycles: the strongest swing in the {span:.3g} s window is "
                       f"slower than {lo:.3g} Hz (two periods in the window); log at least "
                       f"{MIN_CYCLES:g} full periods")


def _edge_check(fit: Identified, lo_hz: float, span: float):
    """A lowest mode pinned at the band's lower edge is a swing too slow for the window."""
    f_low = float(fit.omegas.min()) / (2 * np.pi)
    if f_low <= lo_hz * 1.02:
        raise LogError(f"too few cycles: the swing's period is longer than half the fitted "
                       f"window ({span:.3g} s); log at least {MIN_CYCLES:g} full periods")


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
