"""The swing's modes from a log as it comes off a rig, or a refusal that says why not.

:func:`identify_log` takes the log apart before it fits anything:

1. **One rope.** Where the log has a rope column, each stretch at one rope length
   (:func:`antisway.identify.windows.rope_stretches`) is identified on its own; the answer is
   the stretch with the most cycles, and every stretch's frequency and effective length
   ``g / omega^2`` are reported beside it.
2. **Fresh frames.** A sensor that updates at 30 Hz logged at 140 Hz repeats its values:
   the first sample of each update is kept, put back on the camera's clock
   (:mod:`antisway.identify.frames`), and the band ends at the Nyquist frequency of the true
   update rate (and at :data:`~antisway.identify.fit.SWING_HZ_MAX`, or ``band``). The
   sensor's noise is read from the fresh samples.
3. **The free swing.** With a trolley column the fit starts where the trolley came to rest,
   judged against the swing's push. With or without one, the window is then checked two
   periods at a time against the free modes; a stretch they do not explain was driven, and
   the window starts after it.
4. **The fit** (:mod:`antisway.identify.fit`): one, two, ... modes by evidence; a component
   at a whole multiple of a mode, within its interval, is a harmonic of it (a sensor's
   nonlinearity), not a mode.
5. **The fit checked against the data.** Where the modes explain less than
   :data:`EXPLAINED_MIN` of the window's swing and leave more than :data:`MISFIT_MAX` times
   the sensor's noise, the window is not a free swing and the answer is a refusal that says
   what to change; a smaller excess is a warning (the intervals, scaled by the residual,
   widen with it).

Refusals with reasons: too short, too few cycles, no free swing, aliased, saturated, not
explained.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..constants import STANDARD_GRAVITY
from .fit import (
    MAX_FIT_SAMPLES,
    MIN_CYCLES,
    SWING_HZ_MAX,
    Identified,
    identify,
    supported,
)
from .frames import fresh_frames, sensor_noise
from .logs import Log, LogError
from .periodogram import decimate, periodogram, uniform
from .windows import forced_until, rope_stretches, trolley_stop

__all__ = ["EXPLAINED_MIN", "MISFIT_MAX", "SATURATED_FRACTION", "HARMONIC_ORDERS", "Harmonic",
           "RopeFit", "LogFit", "identify_log"]

#: Share of a window's swing power the modes must explain, unless they leave no more than
#: :data:`MISFIT_MAX` times the sensor's noise.
EXPLAINED_MIN = 0.9
#: Misfit, in sensor noise deviations, beyond which the model does not describe the window.
MISFIT_MAX = 3.0
#: Share of the samples at the angle's extreme above which the sensor is taken as clipped (a
#: sine quantised to 1 % of its amplitude spends about 4.5 % of the time at its extreme).
SATURATED_FRACTION = 0.05
#: Multiples of a mode at which a component is taken as its harmonic.
HARMONIC_ORDERS = (2, 3, 4, 5)
#: A stretch at one rope shorter than this is not tried, s (the rope was moving).
ROPE_STRETCH_MIN_S = 1.0


@dataclass(frozen=True, eq=False)
class Harmonic:
    """A component of the fit at a whole multiple of a mode.

    Parameters
    ----------
    order : int
        The multiple.
    mode : int
        Of which mode, from 0 (ascending).
    omega : float
        rad/s.
    omega_ci : (float, float)
        95 % interval, rad/s.
    amplitude : float
        rad.
    """

    order: int
    mode: int
    omega: float
    omega_ci: tuple
    amplitude: float


@dataclass(frozen=True, eq=False)
class RopeFit:
    """One stretch of a log at one rope length.

    Parameters
    ----------
    rope : float
        The logged rope, m (the stretch's median).
    span : (float, float)
        The stretch, s.
    fit : LogFit or None
        Its identification, or None where it was refused.
    reason : str or None
        Why it was refused.
    """

    rope: float
    span: tuple
    fit: LogFit | None
    reason: str | None

    @property
    def effective_length(self) -> float | None:
        """``g / omega^2`` of the lowest mode, m (a simple pendulum's length), or None."""
        if self.fit is None:
            return None
        return STANDARD_GRAVITY / float(self.fit.modes.omegas.min()) ** 2


@dataclass(frozen=True, eq=False)
class LogFit:
    """What :func:`identify_log` found, and how.

    Parameters
    ----------
    modes : Identified
        The crane's modes (harmonics left out; its ``curve`` is not available, see
        ``fitted``).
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
        Number of components -> information criterion of each order tried.
    fitted : Identified
        Every component fitted, harmonics included; ``fitted.curve(t)`` is the fit.
    harmonics : tuple of Harmonic
    noise : float
        The sensor's noise, rad.
    misfit_ratio : float
        The fit's RMS misfit over the sensor's noise.
    explained : float
        Share of the window's swing power (about its mean) the fit explains.
    frame_hz : float or None
        The camera's frame rate, where held frames were put back on its clock.
    samples : int
        Fresh samples in the window (those fitted, before any decimation).
    order_note : str or None
        Why the next order was not kept, where it had a lower information criterion.
    warnings : tuple of str
    rope : float or None
        The logged rope of this fit's stretch, m.
    ropes : tuple of RopeFit
        Every stretch at one rope, where the log has a rope column.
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
    fitted: Identified
    harmonics: tuple = ()
    noise: float = float("nan")
    misfit_ratio: float = float("nan")
    explained: float = float("nan")
    frame_hz: float | None = None
    samples: int = 0
    order_note: str | None = None
    warnings: tuple = ()
    rope: float | None = None
    ropes: tuple = ()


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
        One line with the reason: too short, too few cycles, no free swing, not explained,
        aliased, saturated, or a bad argument.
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
    if log.t.size < 20:
        raise LogError(f"too short: the log has {log.t.size} usable samples; at least 20 are needed")
    if log.rope is None:
        return _one_rope(log, modes, max_modes, band)
    return _by_rope(log, modes, max_modes, band)


def _by_rope(log: Log, modes, max_modes, band) -> LogFit:
    """Each stretch at one rope identified on its own; the one with most cycles answers."""
    name = log.columns.get("rope") or "rope"
    stretches = [(i, j, r) for i, j, r in rope_stretches(log.t, log.rope)
                 if log.t[j - 1] - log.t[i] >= ROPE_STRETCH_MIN_S]
    done = []
    for i, j, rope in stretches:
        part = Log(log.t[i:j], log.theta[i:j],
                   None if log.trolley is None else log.trolley[i:j], log.trolley_kind, 0,
                   log.columns)
        span = (float(log.t[i]), float(log.t[j - 1]))
        try:
            fit = _one_rope(part, modes, max_modes, band)
            where = f"the stretch at {rope:.4g} m of rope column {name!r}"
            reason = fit.window_reason.replace("the whole log", where, 1) \
                if fit.window_reason.startswith("the whole log") else f"{where}; {fit.window_reason}"
            done.append(RopeFit(rope, span, replace(fit, rope=rope, window_reason=reason), None))
        except LogError as err:
            done.append(RopeFit(rope, span, None, str(err)))
    good = [r for r in done if r.fit is not None]
    if not good:
        if not done:
            raise LogError(f"no free swing at one rope: rope column {name!r} never stays within "
                           "0.2 % of one length for a second (the rope moves throughout)")
        longest = max(done, key=lambda r: r.span[1] - r.span[0])
        raise LogError(f"no stretch at one rope could be identified (rope column {name!r}); the "
                       f"longest, {longest.span[0]:.3f} .. {longest.span[1]:.3f} s at "
                       f"{longest.rope:.4g} m: {longest.reason}")

    def cycles(r):
        w = r.fit.window
        return (w[1] - w[0]) * float(r.fit.modes.omegas.min())
    best = max(good, key=cycles)
    return replace(best.fit, ropes=tuple(done))


def _one_rope(log: Log, modes, max_modes, band) -> LogFit:
    """A log at one rope: its fresh frames, the part after the trolley stopped and after the
    swing's forcing, fitted and the fit judged against the data."""
    t = log.t
    if t.size < 20:
        raise LogError(f"too short: the log has {t.size} usable samples; at least 20 are needed")
    _check_saturation(log.theta)
    frames = fresh_frames(t, log.theta)
    noise = sensor_noise(frames.theta)
    span_all = float(t[-1] - t[0])
    rate = (frames.t.size - 1) / span_all if span_all > 0 else 0.0
    start, reason, forced, hint = _after_trolley(log)
    keep = frames.t >= start
    tw, thw = frames.t[keep], frames.theta[keep]
    if tw.size < 20:
        raise LogError("no free swing: fewer than 20 samples after the drive stopped")
    hi = min(0.5 * rate, SWING_HZ_MAX, band[1] if band else np.inf)
    dec = None
    if tw.size > MAX_FIT_SAMPLES:  # one anti-alias decimation, then every fit is small
        u = decimate(uniform(tw, thw), hi)
        tw, thw = u.t[u.valid], u.x[u.valid]
        dec = 1.0 / u.dt
    try:
        end, w_low, whole = _swing_forced(tw, thw, modes, max_modes, band, hi, noise,
                                          log.trolley is not None)
    except LogError as err:
        raise LogError(f"{err}{hint}") from None
    if end is not None:
        forced, reason = end, "the swing is forced until there (the free modes do not explain it)"
        tw, thw = _after_forcing(tw, thw, end, w_low, float(t[-1]), hint)
    try:
        fits, bic, note = whole if whole is not None and end is None else \
            _orders(tw, thw, modes, max_modes, band, hi)
    except LogError as err:
        if end is not None:
            raise LogError(f"no free swing: the swing is driven until {end:.3f} s of a log to "
                           f"{float(t[-1]):.3f} s; after it: {err}") from None
        raise LogError(f"{err}{hint}") from None
    full = fits[-1]
    crane_modes, harmonics = _harmonics(full)
    window = (float(tw[0]), float(tw[-1]))
    explained, ratio, warnings = _judged(tw, thw, full, noise, log)
    _check_cycles_and_alias(crane_modes, full, window, rate, hint)
    lo = MIN_CYCLES / (window[1] - window[0])
    return LogFit(crane_modes, window, reason, forced, (max(lo, band[0] if band else 0.0), hi),
                  rate, frames.repeated, dec, bic, fitted=full, harmonics=harmonics, noise=noise,
                  misfit_ratio=ratio, explained=explained, frame_hz=frames.frame_hz,
                  samples=int(np.sum((frames.t >= window[0]) & (frames.t <= window[1]))),
                  order_note=note, warnings=warnings)


def _after_trolley(log: Log):
    """(start s, reason, forced until or None, the hint a refusal adds) from the trolley."""
    if log.trolley is None:
        return float(log.t[0]), "the whole log (no trolley column, no forcing found)", None, ""
    name = log.columns.get("trolley") or "trolley"
    start, reason, forced = trolley_stop(log.t, log.theta, log.trolley, log.trolley_kind, name)
    hint = ("" if forced is None else
            f"; the window starts where trolley column {name!r} stops moving: if the trolley "
            "was at rest, ignore the column with --trolley none")
    return start, reason, forced, hint


def _after_forcing(tw, thw, end, w_low, log_end, hint):
    """The window's samples after the swing's forcing, or the refusal that none is free."""
    keep = tw >= end
    tw, thw = tw[keep], thw[keep]
    if tw.size < 20 or (tw[-1] - tw[0]) * w_low / (2 * np.pi) < MIN_CYCLES:
        raise LogError(f"no free swing: the swing is driven until {end:.3f} s of a log to "
                       f"{log_end:.3f} s (the free modes explain no stretch of "
                       f"{MIN_CYCLES:g} periods); a closed-loop run or a moving rope is not "
                       f"a free swing{hint}")
    return tw, thw


def _judged(tw, thw, full: Identified, noise, log: Log):
    """(share explained, misfit over noise, warnings) of the fit, or the refusal that the
    window is not a free swing."""
    resid = thw - full.curve(tw)
    swing = thw - thw.mean()
    explained = 1.0 - float(resid @ resid) / max(float(swing @ swing), 1e-300)
    ratio = full.rmse / noise if noise > 0 else float("inf")
    _check_explained(explained, ratio, noise, full.rmse, log)
    warnings = ()
    if ratio > MISFIT_MAX and explained < 1.0 - 1e-4:
        warnings = (f"the fit leaves {np.degrees(full.rmse):.3g} deg, {ratio:.3g} times the "
                    f"sensor's noise ({np.degrees(noise):.3g} deg): part of the swing is not a "
                    "sum of free modes here (an amplitude-dependent frequency, a sensor's "
                    "nonlinearity); the intervals are widened for it",)
    return explained, ratio, warnings


def _check_cycles_and_alias(modes: Identified, full: Identified, window, rate, hint):
    span = window[1] - window[0]
    cycles = float(modes.omegas.min()) * span / (2 * np.pi)
    if cycles < MIN_CYCLES:
        raise LogError(f"too few cycles: the fitted window ({span:.3g} s) holds {cycles:.2g} "
                       f"periods of the lowest mode; at least {MIN_CYCLES:g} are needed{hint}")
    nyquist = 0.5 * rate
    if np.max(full.omegas) / (2 * np.pi) > 0.8 * nyquist:
        raise LogError(f"aliased: a mode at {np.max(full.omegas) / (2 * np.pi):.3g} Hz is near "
                       f"the sensor's Nyquist frequency ({nyquist:.3g} Hz at {rate:.3g} fresh "
                       "samples/s); it may be a faster swing folded down")


def _swing_forced(tw, thw, modes, max_modes, band, hi, noise, stopped: bool):
    """(The end of the part of the window the free modes do not explain or None, the lowest
    mode rad/s, the window's fits or None). The modes come from the whole window where a
    trolley column says where the drive stopped (its fits are then kept for the answer),
    else from its last half (the whole where the half is too short to fit)."""
    whole = None
    if stopped:
        whole = _orders(tw, thw, modes, max_modes, band, hi)
        model = whole[0][-1]
    else:
        half = tw >= tw[0] + 0.5 * (tw[-1] - tw[0])
        try:
            fh, _, _ = _orders(tw[half], thw[half], modes, max_modes, band, hi)
        except LogError:
            fh, _, _ = _orders(tw, thw, modes, max_modes, band, hi)
        model = fh[-1]
    return (forced_until(tw, thw, model.omegas, model.zetas, noise), float(model.omegas.min()),
            whole)


def _check_explained(explained, ratio, noise, rmse, log: Log):
    if explained >= EXPLAINED_MIN or ratio <= MISFIT_MAX:
        return
    what = ("the trolley column" if log.trolley is not None else
            "a trolley column (--trolley NAME)")
    raise LogError(f"not a free swing: the modes explain {100 * max(explained, 0.0):.0f} % of the "
                   f"window's swing and leave {np.degrees(rmse):.3g} deg, {ratio:.3g} times the "
                   f"sensor's noise ({np.degrees(noise):.3g} deg); the window is driven (a move "
                   f"or a closed loop) or the rope moves: give {what} or a rope column "
                   "(--rope-column NAME), or cut the log to a free swing")


def _harmonics(fit: Identified) -> tuple[Identified, tuple]:
    """The fit's modes without the components at whole multiples of a lower mode, and those
    components as harmonics."""
    w, ci = fit.omegas, fit.omega_ci
    half = 0.5 * (ci[:, 1] - ci[:, 0])
    found = {}
    for j in range(w.size):
        for i in range(j):
            if i in found:
                continue
            for n in HARMONIC_ORDERS:
                if abs(w[j] - n * w[i]) <= max(half[j] + n * half[i], 2e-3 * w[j]):
                    found[j] = (n, i)
                    break
            if j in found:
                break
    if not found:
        return fit, ()
    keep = np.array([j not in found for j in range(w.size)])
    index = np.cumsum(keep) - 1  # position of each kept mode among the kept
    harmonics = tuple(Harmonic(n, int(index[i]), float(w[j]), (float(ci[j, 0]), float(ci[j, 1])),
                               float(fit.amplitudes[j])) for j, (n, i) in sorted(found.items()))
    modes = replace(fit, omegas=w[keep], zetas=fit.zetas[keep], amplitudes=fit.amplitudes[keep],
                    omega_ci=ci[keep], zeta_ci=fit.zeta_ci[keep], coefficients=None)
    return modes, harmonics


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
    """Fits of 1.. modes; the last one is the chosen order. Returns (fits, bic per order,
    why the next order was not kept where its information criterion was lower)."""
    span = float(tw[-1] - tw[0])
    lo = max(MIN_CYCLES / span, band[0] if band else 0.0)
    if lo >= hi:
        raise LogError(f"too few cycles: a {span:.3g} s window resolves swings above {lo:.3g} Hz "
                       f"only (two periods), and the band ends at {hi:.3g} Hz")
    _slow_check(tw, thw, lo, hi, span)
    orders = [modes] if modes is not None else range(1, max_modes + 1)
    fits, bic, note = [], {}, None
    for m in orders:
        try:
            f = identify(tw, thw, m, (2 * np.pi * lo, 2 * np.pi * hi))
        except LogError:
            if not fits:
                raise
            break
        bic[m] = f.bic
        if modes is None and fits:
            why = supported(f, fits[-1], span, hi - lo)
            if why is not None:
                if "lower information criterion, but" in why:
                    note = why
                break
        fits.append(f)
    _edge_check(fits[-1], lo, span)
    return fits, bic, note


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
