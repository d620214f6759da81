"""The drive's speed loop from a log of set-points and measured trolley speed: the value of
``[drive] lag``, with its interval, or why a first-order lag does not describe the loop.

The crane file models the speed loop as a first-order lag, ``tau v' + v = u``. From a log
the loop is fitted twice by output error (the model run from the logged set-point and
compared with the measured speed, which leaves the speed's noise out of the regressors):

* a **first-order lag** with a steady gain and a dead time, ``tau v' + v = g u(t - d)``;
* a **second-order loop**, ``v'' + 2 zeta w v' + w^2 v = g w^2 u(t - d) + b w u'(t - d)``,
  which is what a force-driven drive under a PI speed controller does (the controller's
  zero is ``b``), ringing where ``zeta`` is small.

The set-point is taken as held over each row, as a PLC writes it each cycle.

Both by variable projection (the gain, an offset and the initial state are a linear solve;
``tau``, ``w``, ``zeta`` and ``d`` are adjusted by scipy's ``least_squares``), on the log
put on a uniform grid. The intervals come from the fit's Jacobian, scaled by the residual
and widened for its autocorrelation. The first-order lag is the answer unless the
second-order loop explains the log decisively better (a lower information criterion by
more than :data:`DECISIVE_BIC`, and a misfit of the first order beyond :data:`MISFIT_MAX`
times the speed's noise); then the answer says so, and gives the frequency response the
log shows (cross-spectrum over the set-point's spectrum, where they are coherent) beside the
nearest first-order lag's.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fit import Z95, effective_samples
from .frames import sensor_noise
from .linear_fit import coefficients
from .logs import DriveLog, LogError
from .periodogram import decimate, uniform

__all__ = ["DECISIVE_BIC", "MISFIT_MAX", "COHERENT", "LoopFit", "DriveLag", "identify_lag",
           "second_order_zoh"]

#: Information-criterion margin by which the second-order loop must win.
DECISIVE_BIC = 10.0
#: Misfit, in the speed's noise deviations, that a first-order lag may leave.
MISFIT_MAX = 3.0
#: Coherence above which the log's frequency response is reported at a frequency.
COHERENT = 0.97
#: Most samples fitted; a longer log is decimated first.
MAX_SAMPLES = 100_000


@dataclass(frozen=True, eq=False)
class LoopFit:
    """One model of the speed loop fitted to a log.

    Parameters
    ----------
    order : int
        1 (lag) or 2.
    params : dict
        ``tau`` (s), or ``omega`` (rad/s), ``zeta`` and ``zero`` (the PI zero's weight);
        ``gain``; ``delay`` (s).
    ci : dict
        95 % intervals of the same keys.
    rmse : float
        m/s.
    bic : float
        Information criterion (effective samples).
    """

    order: int
    params: dict
    ci: dict
    rmse: float
    bic: float

    def response(self, f_hz) -> np.ndarray:
        """The model's frequency response, set-point to speed, at ``f_hz`` (complex).

        Parameters
        ----------
        f_hz : array_like, shape (k,)

        Returns
        -------
        ndarray, shape (k,)
        """
        s = 2j * np.pi * np.asarray(f_hz, float)
        p = self.params
        delay = np.exp(-s * p["delay"])
        if self.order == 1:
            return p["gain"] * delay / (1 + s * p["tau"])
        w, z = p["omega"], p["zeta"]
        return delay * (p["gain"] * w * w + p["zero"] * w * s) / (s * s + 2 * z * w * s + w * w)

    def low_frequency_lag(self) -> float:
        """The first-order lag with the same phase at low frequency, s (the lag, or the
        second-order loop's ``(2 zeta - b / g) / w``, plus the dead time)."""
        p = self.params
        if self.order == 1:
            return p["tau"] + p["delay"]
        return max((2 * p["zeta"] - p["zero"] / p["gain"]) / p["omega"], 0.0) + p["delay"]


@dataclass(frozen=True, eq=False)
class DriveLag:
    """What :func:`identify_lag` found.

    Parameters
    ----------
    lag : LoopFit
        The first-order lag.
    second : LoopFit or None
        The second-order loop (None where it could not be fitted).
    first_order : bool
        Whether a first-order lag describes the loop.
    lag_value : float
        The value for ``[drive] lag``, s: ``tau``, plus the dead time where there is one (a
        delay and a lag have the same phase at low frequency); for a loop that is not a
        first-order lag, the second-order loop's :meth:`LoopFit.low_frequency_lag`.
    lag_ci : (float, float)
        Its 95 % interval, s (NaN where the loop is not a first-order lag).
    noise : float
        The measured speed's noise, m/s.
    misfit_ratio : float
        The first-order lag's misfit over that noise.
    response : list of (float, float, float)
        (Hz, gain, phase deg) of the log's own frequency response where the set-point and
        the speed are coherent.
    notes : tuple of str
    window : (float, float)
        The log's span, s.
    """

    lag: LoopFit
    second: LoopFit | None
    first_order: bool
    lag_value: float
    lag_ci: tuple
    noise: float
    misfit_ratio: float
    response: list
    notes: tuple
    window: tuple


def _first_order(u, dt, tau):
    """The unit-gain lag's response to ``u`` held over each step, from rest."""
    from scipy.signal import lfilter  # scipy.signal: slow to import

    a = np.exp(-dt / tau)
    return lfilter([0.0, 1.0 - a], [1.0, -a], u)


def second_order_zoh(dt, omega, zeta):
    """The zero-order-hold discretisation of ``w^2 / (s^2 + 2 zeta w s + w^2)`` and of
    ``w s / (...)``, in closed form (what ``scipy.signal.cont2discrete(..., "zoh")`` gives,
    without a matrix exponential per call).

    The state is ``x = (y, y')`` of ``y'' + 2 zeta w y' + w^2 y = u``; its transition over
    ``dt`` is ``Phi = exp(-sigma dt) (ch I + sh (A + sigma I))`` with ``sigma = zeta w``,
    ``mu^2 = sigma^2 - w^2``, ``ch = cosh(mu dt)`` and ``sh = sinh(mu dt) / mu`` (their
    circular forms when ``mu^2 < 0``, the series near 0), and the input's ``Gamma =
    A^-1 (Phi - I) B``.

    Parameters
    ----------
    dt : float
        The sample time, s (> 0).
    omega : float
        The natural frequency, rad/s (> 0).
    zeta : float
        The damping ratio (> 0).

    Returns
    -------
    (b_low, b_zero, a)
        The numerators of the two transfer functions in ``z^-1``, (3,) each, and their
        common denominator ``(1, -trace Phi, det Phi)``.
    """
    sigma = zeta * omega
    mu2 = sigma * sigma - omega * omega
    m = np.sqrt(abs(mu2)) * dt
    if m < 1e-4:  # the series of cosh and sinh / mu, to the rounding of a double
        ch = 1.0 + mu2 * dt * dt / 2.0
        sh = dt * (1.0 + mu2 * dt * dt / 6.0)
    elif mu2 > 0.0:
        ch, sh = np.cosh(m), np.sinh(m) * dt / m
    else:
        ch, sh = np.cos(m), np.sin(m) * dt / m
    e = np.exp(-sigma * dt)
    # Phi = e (ch I + sh (A + sigma I)), A = [[0, 1], [-w^2, -2 sigma]]
    p11, p12 = e * (ch + sh * sigma), e * sh
    p21, p22 = -e * sh * omega * omega, e * (ch - sh * sigma)
    # Gamma = A^-1 (Phi - I) (0, 1): A^-1 = [[-2 sigma, -1], [w^2, 0]] / w^2
    w2 = omega * omega
    g1 = (-2.0 * sigma * p12 - (p22 - 1.0)) / w2
    g2 = p12
    a = np.array([1.0, -(p11 + p22), p11 * p22 - p12 * p21])
    out = []
    for c1, c2 in ((w2, 0.0), (0.0, omega)):  # y = w^2 x1, and y = w x2 (w s)
        lead = c1 * g1 + c2 * g2
        # C adj(zI - Phi) Gamma = z (C Gamma) + C [[-p22, p12], [p21, -p11]] Gamma
        tail = c1 * (-p22 * g1 + p12 * g2) + c2 * (p21 * g1 - p11 * g2)
        out.append(np.array([0.0, lead, tail]))
    return out[0], out[1], a


def _second_order(u, dt, omega, zeta):
    """The responses of ``w^2 / (s^2 + 2 zeta w s + w^2)`` and of ``w s / (...)`` (a PI
    controller's zero) to ``u`` held over each step, from rest: (n, 2)."""
    from scipy.signal import lfilter  # scipy.signal: slow to import

    b_low, b_zero, a = second_order_zoh(dt, omega, zeta)
    return np.stack([lfilter(b_low, a, u), lfilter(b_zero, a, u)], axis=-1)


def _delayed(t, u, delay):
    """``u(t - delay)``, the first value held before the log starts."""
    return np.interp(t - delay, t, u)


def _free(t, order, x):
    """The homogeneous responses the initial state leaves: (n, k)."""
    if order == 1:
        return np.exp(-t / x[0])[:, None]
    w, z = x
    sigma, wd = z * w, w * np.sqrt(max(1 - z * z, 1e-12))
    env = np.exp(-sigma * t)
    return np.c_[env * np.cos(wd * t), env * np.sin(wd * t)]


def _design(t, dt, u, order, x, delay):
    """Columns: the forced response (its steady gain first), an offset, the free ones."""
    ud = _delayed(t, u, delay)
    forced = _first_order(ud, dt, x[0])[:, None] if order == 1 else _second_order(ud, dt, *x)
    return np.c_[forced, np.ones(t.size), _free(t, order, x)]


def _fit(t, dt, u, v, order, start, max_delay):
    from scipy.optimize import least_squares  # scipy.optimize: slow to import

    k = 1 if order == 1 else 2

    def unpack(p):
        x = np.exp(p[:k])
        return x, p[k]

    def resid(p):
        x, delay = unpack(p)
        A = _design(t, dt, u, order, x, delay)
        coef = coefficients(A, v)
        return A @ coef - v

    if order == 1:
        lo = [np.log(0.25 * dt), 0.0]
        hi = [np.log(max(t[-1], 10 * dt)), max_delay]
    else:
        lo = [np.log(2 * np.pi / max(t[-1], 10 * dt)), np.log(0.02), 0.0]
        hi = [np.log(np.pi / dt), np.log(2.0), max_delay]
    p0 = np.clip(start, np.add(lo, 1e-9), np.subtract(hi, 1e-9))
    sol = least_squares(resid, p0, bounds=(lo, hi), x_scale="jac", xtol=1e-12, ftol=1e-12)
    x, delay = unpack(sol.x)
    A = _design(t, dt, u, order, x, delay)
    coef = coefficients(A, v)
    r = v - A @ coef
    n = t.size
    rss = float(r @ r)
    n_eff = effective_samples(r)
    m = k + 1 + A.shape[1]
    s2 = rss / max(n - m, 1)
    J = np.c_[sol.jac, A]  # the linear parameters' columns: their own uncertainty
    cov = np.linalg.pinv(J.T @ J) * s2 * (n / n_eff)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    spread = np.exp(np.minimum(Z95 * sd[:k], 50.0))
    gain, gain_sd = float(coef[0]), float(sd[k + 1])
    delay_sd = float(sd[k])
    if order == 1:
        params = {"tau": float(x[0]), "gain": gain, "delay": float(delay)}
        ci = {"tau": (float(x[0] / spread[0]), float(x[0] * spread[0]))}
    else:
        params = {"omega": float(x[0]), "zeta": float(x[1]), "gain": gain, "zero": float(coef[1]),
                  "delay": float(delay)}
        ci = {"omega": (float(x[0] / spread[0]), float(x[0] * spread[0])),
              "zeta": (float(x[1] / spread[1]), float(x[1] * spread[1]))}
    ci["gain"] = (gain - Z95 * gain_sd, gain + Z95 * gain_sd)
    ci["delay"] = (max(0.0, float(delay) - Z95 * delay_sd), float(delay) + Z95 * delay_sd)
    bic = n_eff * np.log(max(rss, 1e-300) / n) + m * np.log(max(n_eff, 2.0))
    return LoopFit(order, params, ci, float(np.sqrt(rss / n)), float(bic)), sol.x


def _log_response(u, v, dt):
    """(Hz, gain, phase deg) where the set-point and the speed are coherent."""
    from scipy.signal import coherence, csd, welch  # scipy.signal: slow to import

    seg = int(min(u.size, max(64, u.size // 4)))  # seven half-overlapping segments
    f, puu = welch(u, fs=1 / dt, nperseg=seg)
    _, puv = csd(u, v, fs=1 / dt, nperseg=seg)
    _, coh = coherence(u, v, fs=1 / dt, nperseg=seg)
    ok = np.flatnonzero((coh >= COHERENT) & (puu > 0) & (f > 0))
    if ok.size == 0:
        return []
    pick = ok[np.unique(np.linspace(0, ok.size - 1, min(8, ok.size)).round().astype(int))]
    h = puv[pick] / puu[pick]
    return [(float(fk), float(abs(hk)), float(np.degrees(np.angle(hk)))) for fk, hk in zip(f[pick], h)]


def identify_lag(log: DriveLog, max_delay: float | None = None) -> DriveLag:
    """The drive's speed loop from a log of set-points and measured speed (module docstring).

    Parameters
    ----------
    log : DriveLog
        From :func:`antisway.identify.logs.read_drive_log`.
    max_delay : float, optional
        Longest dead time tried, s (default a tenth of the log, at most 1 s).

    Returns
    -------
    DriveLag

    Raises
    ------
    LogError
        Too short, a set-point that never changes, a lag the log cannot resolve.
    """
    t, u = log.t, log.setpoint
    if t.size < 50:
        raise LogError(f"too short: the drive log has {t.size} usable rows; at least 50 are needed")
    if np.ptp(u) <= 0:
        raise LogError("the set-point never changes: a lag is seen only in the speed's answer to "
                       "set-point steps or ramps; log a move")
    dt, tt, uu, vv = _on_grid(log)
    span = float(tt[-1])
    delay_max = min(0.1 * span, 1.0) if max_delay is None else float(max_delay)
    noise = sensor_noise(vv)
    tau0 = _coarse_lag(tt, dt, uu, vv, span)
    lag, _ = _fit(tt, dt, uu, vv, 1, [np.log(tau0), 0.0], delay_max)
    try:
        second, _ = _fit(tt, dt, uu, vv, 2, [np.log(1.0 / max(tau0, dt)), np.log(0.7), 0.0],
                         delay_max)
    except (ValueError, np.linalg.LinAlgError):  # pragma: no cover - a degenerate log
        second = None
    ratio = lag.rmse / noise if noise > 0 else float("inf")
    first_order = not (second is not None and second.bic < lag.bic - DECISIVE_BIC
                       and ratio > MISFIT_MAX and second.params["zeta"] < 1.0)
    if first_order:
        value, ci, notes = _lag_value(lag, dt, span)
        response = []
    else:
        w, z = second.params["omega"], second.params["zeta"]
        value, ci = second.low_frequency_lag(), (float("nan"), float("nan"))
        notes = [f"not a first-order lag: a second-order loop at {w / (2 * np.pi):.3g} Hz with "
                 f"zeta {z:.2f} fits it far better (information criterion {second.bic:.0f} "
                 f"against {lag.bic:.0f}; the best lag leaves {ratio:.3g} times the speed's "
                 "noise); the lag given has its phase at low frequency and leaves the "
                 "resonance out"]
        response = _log_response(uu, vv, dt)
    return DriveLag(lag, second, first_order, float(value), (float(ci[0]), float(ci[1])), noise,
                    float(ratio), response, tuple(notes), (float(t[0]), float(t[-1])))


def _on_grid(log: DriveLog):
    """(dt, t from 0, set-point, speed) on a uniform grid, decimated where the log is long."""
    gu, gv = uniform(log.t, log.setpoint), uniform(log.t, log.speed)
    dt, tt, uu, vv = gu.dt, gu.t - gu.t0, gu.x, gv.x
    if uu.size > MAX_SAMPLES:  # the loop is far slower than such a log's rate
        f_keep = 1.0 / (dt * uu.size / MAX_SAMPLES * 8)
        du, dv = decimate(gu, f_keep), decimate(gv, f_keep)
        keep = du.valid & dv.valid
        dt, tt, uu, vv = du.dt, (du.t - du.t0)[keep], du.x[keep], dv.x[keep]
    return dt, tt, uu, vv


def _coarse_lag(tt, dt, uu, vv, span) -> float:
    """The lag of least misfit on a coarse logarithmic scan: the fit's start."""
    taus = np.geomspace(max(dt, 1e-3), max(span / 3, 2 * dt), 24)
    scores = []
    for tau in taus:
        A = _design(tt, dt, uu, 1, [tau], 0.0)
        coef = coefficients(A, vv)
        scores.append(float(np.sum((A @ coef - vv) ** 2)))
    return float(taus[int(np.argmin(scores))])


def _lag_value(lag: LoopFit, dt, span):
    """(value s, interval, notes) for ``[drive] lag`` from a first-order fit, or the refusal
    that the log cannot tell it."""
    tau = lag.params["tau"]
    if tau < 0.5 * dt:
        raise LogError(f"the lag ({tau:.3g} s) is shorter than half the log's spacing "
                       f"({dt:.3g} s): the log cannot resolve it; log faster")
    if tau > span / 3:
        raise LogError(f"the lag ({tau:.3g} s) is longer than a third of the log ({span:.3g} s): "
                       "log longer moves")
    notes = []
    g_lo, g_hi = lag.ci["gain"]
    if not g_lo <= 1.0 <= g_hi and abs(lag.params["gain"] - 1) > 0.02:
        notes.append(f"the loop's steady gain is {lag.params['gain']:.3f}, not 1: the drive "
                     "does not reach its set-point (a limit, friction, or a scaled column)")
    delay = lag.params["delay"]
    value, ci = tau, lag.ci["tau"]
    if lag.ci["delay"][0] > 0.05 * tau:
        value = tau + delay
        ci = (lag.ci["tau"][0] + lag.ci["delay"][0], lag.ci["tau"][1] + lag.ci["delay"][1])
        notes.append(f"a dead time of {delay:.3g} s: [drive] lag takes it as part of the lag "
                     f"({tau:.3g} + {delay:.3g} s, the same phase at low frequency)")
    return value, ci, notes
