"""Shortest non-negative shapers meeting a residual bound over sets of frequencies.

Specified insensitivity (SI, Singhose et al. 1996) and robust multi-mode design share
one linear programme: for a trial duration T, put candidate impulses on a uniform grid
over [0, T] and ask for non-negative amplitudes summing to 1 whose residual
``V(omega_j) <= vtol`` at every sampled frequency. ``|P| <= v`` is enforced through
its projections on ``n_dirs`` directions (an inscribed regular polygon, conservative by
``cos(pi / n_dirs)``). The shortest feasible T is found by bisection; scipy's HiGHS
solves each programme.
"""
from __future__ import annotations

import numpy as np

from .._validate import count, damping, fraction, positive
from ..constants import MAX_BAND_RATIO
from .families import check_omega
from .shaper import Shaper

__all__ = ["min_duration_shaper", "band", "si", "box_frequency_bands", "robust_box",
           "worst_residual_over_box"]


def _rows(T, omegas, zeta, n_grid, n_dirs):
    """The impulse grid (n_t,) and the residual's projections (dirs, n_w, n_t)."""
    t = np.linspace(0.0, T, n_grid + 1)
    wd = omegas * np.sqrt(1 - zeta * zeta)
    decay = np.exp(zeta * omegas[:, None] * (t[None, :] - T))  # (n_w, n_t)
    phase = wd[:, None] * t[None, :]
    phis = np.arange(n_dirs) * 2 * np.pi / n_dirs
    return t, decay[None] * np.cos(phase[None] - phis[:, None, None])


def _solve(rows, t, vtol, n_dirs):
    from scipy.optimize import linprog  # lazily: scipy.optimize is slow to import

    A_ub = rows.reshape(-1, t.size)
    b_ub = np.full(A_ub.shape[0], vtol * np.cos(np.pi / n_dirs))
    c = np.zeros(t.size)
    c[-1] = -1.0  # prefer an impulse at T, so the shaper's duration is T
    return linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=np.ones((1, t.size)), b_eq=[1.0],
                   bounds=(0, None), method="highs")


def _feasible(T, omegas, vtol, zeta, n_grid, n_dirs):
    """The amplitudes and grid of the programme at duration T, or None when infeasible."""
    t, rows = _rows(T, omegas, zeta, n_grid, n_dirs)
    res = _solve(rows, t, vtol, n_dirs)
    return (res.x, t) if res.status == 0 else None


def _is_feasible(T, omegas, vtol, zeta, n_grid, n_dirs):
    """Whether the programme at duration T is feasible, by cutting planes: the programme on
    every eighth frequency, then again with each frequency the solution misses added,
    until the solution meets them all (feasible) or the subset is infeasible (so is the
    whole). It decides what :func:`_feasible` decides, on far fewer rows."""
    t, rows = _rows(T, omegas, zeta, n_grid, n_dirs)
    bound = vtol * np.cos(np.pi / n_dirs)
    active = np.zeros(omegas.size, bool)
    active[::8] = True
    active[-1] = True
    while True:
        res = _solve(rows[:, active], t, vtol, n_dirs)
        if res.status != 0:
            return False
        missed = np.any(rows @ res.x > bound + 1e-9, axis=0) & ~active
        if not missed.any():
            return True
        active |= missed


def min_duration_shaper(omegas, vtol: float = 0.05, zeta: float = 0.0, *, n_grid: int = 160,
                        n_dirs: int = 16, margin: float = 0.005, rel_tol: float = 2e-3,
                        name: str = "optimal") -> Shaper:
    """Shortest non-negative shaper with residual at most ``vtol`` at every given frequency.

    A linear programme per candidate duration on a time grid (HiGHS), bisected on the
    duration.

    Parameters
    ----------
    omegas : array_like
        Frequencies that sample the bands densely, rad/s, any shape.
    vtol : float
        Residual tolerance, a fraction.
    zeta : float
        Design damping ratio, in [0, 1).
    n_grid : int
        Time-grid steps; the duration is optimal to about ``1 / n_grid`` of it.
    n_dirs : int
        Directions of the polygonal inner approximation of each residual disc.
    margin : float
        Fraction of vtol kept in reserve so the bound also holds between the samples.
    rel_tol : float
        Relative tolerance of the duration bisection.
    name : str
        Name of the result.

    Returns
    -------
    Shaper

    Raises
    ------
    ValueError
        No shaper up to the longest allowed duration meets the tolerance.
    """
    w = np.unique(positive("omegas", omegas).ravel())
    vtol = fraction("vtol", vtol)
    zeta = damping("zeta", zeta)
    v_design = vtol * (1.0 - margin)
    # a non-negative shaper needs at least half a period of the highest frequency
    lo = 0.0
    hi = np.pi / w.max()
    while not _is_feasible(hi, w, v_design, zeta, n_grid, n_dirs):
        lo, hi = hi, hi * 1.5
        if hi > 400 * np.pi / w.min():
            raise ValueError(f"no non-negative shaper reaches vtol = {vtol!r} over these "
                             "frequencies within 200 periods of the lowest")
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        if _is_feasible(mid, w, v_design, zeta, n_grid, n_dirs):
            hi = mid
        else:
            lo = mid
    best = _feasible(hi, w, v_design, zeta, n_grid, n_dirs)  # the whole programme, once
    amps, t = best
    keep = amps > 1e-9
    a = amps[keep]
    return Shaper.from_impulses(t[keep], a / a.sum(), (), name)


def _meets_spec(shaper: Shaper, bands, vtol: float, zeta: float) -> Shaper:
    """The design, after checking its residual densely over every band (it is designed on
    samples); a design that misses vtol between them is refused with its worst residual."""
    dense = np.concatenate([np.linspace(lo, hi, 400) for lo, hi in bands])
    worst = float(np.max(shaper.residual_vibration(dense, zeta)))
    if worst > vtol * (1 + 1e-6):
        raise ValueError(f"the shortest shaper found leaves a residual of {100 * worst:.3g} % "
                         f"inside the band, above vtol = {100 * vtol:g} %: narrow the band or "
                         "widen vtol")
    return shaper


def band(omega_lo, omega_hi, samples: int = 64) -> np.ndarray:
    """Uniform samples of a frequency band, validated.

    Parameters
    ----------
    omega_lo, omega_hi : float
        Band edges, rad/s, within ``constants.OMEGA_RANGE``, ``omega_hi > omega_lo`` and
        ``omega_hi / omega_lo`` at most ``constants.MAX_BAND_RATIO``.
    samples : int
        Number of samples, in [2, 100000].

    Returns
    -------
    ndarray, shape (samples,)
        rad/s.

    Raises
    ------
    ValueError
        An edge or the count out of range, or an empty or too wide band.
    """

    lo = check_omega("omega_lo", omega_lo)
    hi = check_omega("omega_hi", omega_hi)
    if not hi > lo:
        raise ValueError(f"the band must not be empty: omega_hi must be > omega_lo "
                         f"(got omega_lo = {lo!r}, omega_hi = {hi!r})")
    if hi / lo > MAX_BAND_RATIO:
        raise ValueError(f"the band omega_hi / omega_lo must be at most {MAX_BAND_RATIO:g} "
                         f"(got {hi / lo:.3g}): no short shaper covers a wider one")

    return np.linspace(lo, hi, count("samples", samples, 2, 100_000))


def si(omega_lo, omega_hi, vtol: float = 0.05, zeta: float = 0.0, **kwargs) -> Shaper:
    """Specified-insensitivity shaper: residual at most ``vtol`` over a whole frequency band.

    Parameters
    ----------
    omega_lo, omega_hi : float
        Band edges, rad/s, within ``constants.OMEGA_RANGE`` and at most
        ``constants.MAX_BAND_RATIO`` apart.
    vtol : float
        Residual tolerance, a fraction.
    zeta : float
        Design damping ratio, in [0, 1).
    **kwargs
        Passed to :func:`min_duration_shaper`.

    Returns
    -------
    Shaper
        The shortest non-negative shaper meeting the specification, checked densely.

    Raises
    ------
    ValueError
        A band out of range, or a design that misses vtol somewhere in the band (the
        message gives its worst residual).
    """
    w = band(omega_lo, omega_hi)
    s = min_duration_shaper(w, vtol, zeta, name="si", **kwargs)
    mid = float(np.sqrt(omega_lo * omega_hi))
    return _meets_spec(Shaper(s.times, s.amplitudes, ((mid, zeta),), "si"),
                       [(w[0], w[-1])], vtol, zeta)


def _spreads(spread):
    """(rope, payload) relative half-widths from one number or a pair."""
    arr = np.asarray(spread, float)
    if arr.shape not in ((), (1,), (2,)):
        raise ValueError(f"spread must be one number or a (rope, payload) pair "
                         f"(got shape {arr.shape})")
    pair = np.broadcast_to(arr, (2,))
    for name, v in zip(("rope spread", "payload spread"), pair):
        if not (np.isfinite(v) and 0 <= v < 1):
            raise ValueError(f"{name} must lie in [0, 1) (got {float(v)!r})")
    return float(pair[0]), float(pair[1])


def box_frequency_bands(crane, spread=0.1, samples: int = 21) -> np.ndarray:
    """Range of each natural frequency over an uncertainty box of the crane's lengths.

    Parameters
    ----------
    crane : Crane
        One crane (not a batch).
    spread : float or (float, float)
        Relative half-width of the box, in [0, 1): one for every length, or (rope, payload).
    samples : int
        Samples per axis of the box (corners included), in [2, 1000].

    Returns
    -------
    ndarray, shape (n_modes, 2)
        [min, max] rad/s per mode.

    Raises
    ------
    ValueError
        ``spread`` or ``samples`` out of range.
    """

    s_rope, s_payload = _spreads(spread)
    samples = count("samples", samples, 2, 1000)
    f = np.linspace(1 - s_rope, 1 + s_rope, samples)
    g = np.linspace(1 - s_payload, 1 + s_payload, samples)
    if crane.n_links > 1:
        boxed = crane.scaled(f[:, None], g[None, :])
    else:  # a single link has no payload length to vary
        boxed = crane.scaled(f)
    om = boxed.natural_frequencies()
    om = om.reshape(-1, om.shape[-1])
    return np.stack([om.min(axis=0), om.max(axis=0)], axis=-1)


def robust_box(crane, spread=0.1, vtol: float = 0.05, zeta: float = 0.0,
               samples_per_band: int = 64, **kwargs) -> Shaper:
    """Shortest non-negative shaper keeping every mode's residual at most ``vtol`` over a box.

    The box is every set of lengths within ``(1 +- spread)`` of the crane's nominal ones.
    The residual depends on the lengths only through the natural frequencies, so the box
    maps to one frequency band per mode (:func:`box_frequency_bands`), and the design is the
    multi-band :func:`min_duration_shaper` over their union.

    Parameters
    ----------
    crane : Crane
        The nominal crane.
    spread : float or (float, float)
        Relative half-width of the box, in [0, 1): one, or (rope, payload).
    vtol : float
        Residual tolerance, a fraction.
    zeta : float
        Design damping ratio, in [0, 1).
    samples_per_band : int
        Frequencies sampled per band.
    **kwargs
        Passed to :func:`min_duration_shaper`.

    Returns
    -------
    Shaper

    Raises
    ------
    ValueError
        A parameter out of range, or a box the shaper cannot cover within vtol (the
        message gives the worst residual reached).
    """
    bands = box_frequency_bands(crane, spread)
    if np.any(bands[:, 1] <= bands[:, 0]):  # no uncertainty: a band of one frequency
        bands = bands * np.array([1 - 1e-6, 1 + 1e-6])
    w = np.concatenate([np.linspace(lo, hi, samples_per_band) for lo, hi in bands])
    s = min_duration_shaper(w, vtol, zeta, name="robust", **kwargs)
    nominal = np.asarray(crane.natural_frequencies()).ravel()
    return _meets_spec(Shaper(s.times, s.amplitudes, tuple((float(x), zeta) for x in nominal),
                              "robust"), bands, vtol, zeta)


def worst_residual_over_box(shaper: Shaper, crane, spread=0.1, zeta: float = 0.0,
                            samples: int = 41) -> float:
    """Largest residual of any mode of any crane in an uncertainty box (dense sampling).

    Parameters
    ----------
    shaper : Shaper
    crane : Crane
        The nominal crane.
    spread : float or (float, float)
        Relative half-width of the box, in [0, 1).
    zeta : float
        Damping ratio the residual is evaluated at, in [0, 1).
    samples : int
        Samples per axis of the box.

    Returns
    -------
    float
        Residual vibration, a fraction.
    """
    bands = box_frequency_bands(crane, spread, samples=samples)
    w = np.concatenate([np.linspace(lo, hi, 400) for lo, hi in bands])
    return float(np.max(shaper.residual_vibration(w, zeta)))
