"""Damped EI, two- and three-hump EI and unity-magnitude ZV, solved numerically.

These shapers are defined by conditions on the sensitivity curve ``V(r)``, with
``r = omega / omega_design``:

* EI: ``V(1) = vtol`` and ``dV/dr(1) = 0`` (a hump at the design frequency) and
  ``V = 0`` at one free frequency either side;
* EI2: ``V(1) = 0``, two free humps at ``vtol``, two free outer zeros;
* EI3: a hump at ``r = 1`` and two free humps, all at ``vtol``, and four free zeros;
* UM-ZV: amplitudes fixed at ``[1, -1, 1]``, ``V(1) = 0``.

Each is a square system of equations in the amplitudes, the impulse times and the free
frequencies. It is solved by least squares, starting from the exact undamped form and
following the damping ratio up in small steps (continuation), so the undamped case
returns the closed form and the damped case is exact to solver tolerance rather than a
curve fit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import damping, in_range
from . import families
from .families import check_omega
from .residual import residual_vibration
from .shaper import Shaper

__all__ = ["HumpSpec", "SPECS", "design"]


@dataclass(frozen=True)
class HumpSpec:
    """Which conditions define a hump shaper (see the module docstring).

    Parameters
    ----------
    name : str
    centre : str
        ``"hump"`` or ``"zero"``: what the sensitivity curve has at the design frequency.
    free_amplitudes : bool
        Whether the amplitudes are unknowns too.
    n_humps, n_zeros : int
        Free humps of height vtol and free zeros of the sensitivity curve, besides the
        centre.
    max_zeta : float
        Largest design damping attempted; beyond it the form does not exist.
    verified_zeta : float
        Solved for every vtol in [0.05, 0.2] up to this damping (the tests cover it).
    """

    name: str
    centre: str  # "hump" or "zero" at r = 1
    free_amplitudes: bool
    n_humps: int  # free humps besides the centre
    n_zeros: int  # free zeros besides the centre
    max_zeta: float  # attempted up to here; beyond it the form does not exist
    verified_zeta: float  # solved for every vtol in [0.05, 0.2] up to here (tests cover it)


#: With damping, side zeros of the curve approach each other and merge (or two impulses
#: do), and the form stops existing; where depends on vtol. Past ``verified_zeta`` a
#: design may raise ValueError: use :func:`antisway.shapers.si` for such bands instead.
SPECS = {
    "ei": HumpSpec("ei", "hump", True, 0, 2, 0.49, 0.3),
    "ei2": HumpSpec("ei2", "zero", True, 2, 2, 0.4, 0.15),
    "ei3": HumpSpec("ei3", "hump", True, 2, 4, 0.3, 0.1),
    "um-zv": HumpSpec("um-zv", "zero", False, 0, 0, 0.49, 0.49),
}


def _p_and_dp(r, tau, amps, zeta):
    """Phasor P(r) (times referenced to the last impulse) and dP/dr."""
    s = zeta + 1j * np.sqrt(1 - zeta * zeta)
    d = tau - tau[-1]
    e = amps * np.exp(r * s * d)
    return e.sum(), (e * s * d).sum()


def _equations(x, spec, amps_fixed, n, zeta, vtol):
    k = 0
    if spec.free_amplitudes:
        amps = x[:n]
        k = n
    else:
        amps = amps_fixed
    tau = np.concatenate([[0.0], x[k:k + n - 1]])
    k += n - 1
    humps = x[k:k + spec.n_humps]
    zeros = x[k + spec.n_humps:]
    eqs = []
    if spec.free_amplitudes:
        eqs.append(amps.sum() - 1.0)

    def hump(r):
        p, dp = _p_and_dp(r, tau, amps, zeta)
        return [abs(p) - vtol, (np.conj(p) * dp).real]

    def zero(r):
        p, _ = _p_and_dp(r, tau, amps, zeta)
        return [p.real, p.imag]

    eqs += hump(1.0) if spec.centre == "hump" else zero(1.0)
    for r in humps:
        eqs += hump(r)
    for r in zeros:
        eqs += zero(r)
    return np.array(eqs)


def _features(shaper: Shaper, omega: float, spec: HumpSpec):
    """Free hump and zero frequency ratios of an undamped shaper, found on a fine scan."""
    r = np.linspace(0.02, 1.98, 19601)
    v = residual_vibration(shaper.times, shaper.amplitudes, r * omega)
    interior = np.arange(1, r.size - 1)
    peaks = interior[(v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])]
    dips = interior[(v[1:-1] < v[:-2]) & (v[1:-1] <= v[2:])]
    away = lambda idx: idx[np.abs(r[idx] - 1.0) > 1e-3]  # noqa: E731
    humps = r[away(peaks)] if spec.centre == "hump" else r[peaks]
    zeros = r[away(dips)] if spec.centre == "zero" else r[dips]
    zeros = zeros[v[np.searchsorted(r, zeros)] < 1e-3]
    if humps.size != spec.n_humps or zeros.size != spec.n_zeros:
        raise RuntimeError(f"undamped {spec.name} has an unexpected sensitivity curve")
    return humps, zeros


def _undamped(name, omega, vtol):
    if name == "ei":
        return families.ei_undamped(omega, vtol)
    if name == "ei2":
        return families.ei2_undamped(omega, vtol)
    if name == "ei3":
        return families.ei3_undamped(omega, vtol)
    return families.um_zv_undamped(omega)


def design(name: str, omega, zeta: float = 0.0, vtol: float = 0.05, zeta_step: float = 0.05) -> Shaper:
    """Design an insensitive shaper ("ei", "ei2", "ei3", "um-zv") for one mode.

    The undamped closed form when ``zeta == 0``; otherwise the defining conditions solved by
    continuation in zeta.

    Parameters
    ----------
    name : str
    omega : float
        Mode frequency, rad/s.
    zeta : float
        Design damping ratio, in [0, the family's ``max_zeta``].
    vtol : float
        Hump height, in [1e-4, 0.5].
    zeta_step : float
        Continuation step in zeta.

    Returns
    -------
    Shaper

    Raises
    ------
    ValueError
        A parameter out of range, or conditions the solver cannot meet to 1e-10.
    """
    spec = SPECS[name]
    omega = check_omega("omega", omega)
    zeta = damping("zeta", zeta)
    if zeta > spec.max_zeta:
        raise ValueError(f"zeta must lie in [0, {spec.max_zeta:g}] for {name} (got {zeta!r}): "
                         "at higher damping two of its impulses merge")
    # the hump families are solved for tolerances in [1e-4, 0.5]; below, their humps vanish
    vtol = in_range("vtol", vtol, 1e-4, 0.5, hi_open=False) if spec.name != "um-zv" else 0.0
    base = _undamped(name, omega, vtol)
    if zeta == 0.0:
        return base
    n = len(base)
    humps, zeros = _features(base, omega, spec)
    tau = base.times * omega
    amps_fixed = None if spec.free_amplitudes else base.amplitudes.copy()
    x = np.concatenate(([*base.amplitudes] if spec.free_amplitudes else [], tau[1:], humps, zeros))
    x = _continued(x, (spec, amps_fixed, n), zeta, vtol, zeta_step)
    err = np.max(np.abs(_equations(x, spec, amps_fixed, n, zeta, vtol)))
    k = n if spec.free_amplitudes else 0
    amps = x[:n] if spec.free_amplitudes else amps_fixed
    tau = np.concatenate([[0.0], x[k:k + n - 1]])
    shaper_ok = err <= 1e-10 and _proper_humps(x, spec, tau, amps, n, zeta)
    if not shaper_ok:
        raise ValueError(f"no {name} shaper exists for zeta = {zeta!r} with vtol = {vtol!r} "
                         f"(no solution of its conditions with a proper hump shape; residual {err:.1e}); zeta up to "
                         f"{spec.verified_zeta:g} is supported for vtol in [0.05, 0.2], or use si()")
    return Shaper(tau / omega, amps / amps.sum(), ((omega, zeta),), name)


def _continued(x, args, zeta, vtol, zeta_step):
    """The conditions' solution at ``zeta``, followed up from the undamped one ``x`` in
    steps of ``zeta_step`` (halved where the solver loses it, grown where it holds)."""
    from scipy.optimize import least_squares  # lazily: scipy.optimize is slow to import

    z, step = 0.0, zeta_step
    with np.errstate(over="ignore", invalid="ignore"):
        while z < zeta and step > 1e-4:
            z_next = min(zeta, z + step)
            sol = least_squares(_equations, x, args=args + (z_next, vtol), method="lm",
                                xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
            if np.max(np.abs(sol.fun)) < 1e-8:
                x, z = sol.x, z_next
                step *= 1.5
            else:
                step /= 2
        sol = least_squares(_equations, x, args=args + (zeta, vtol), method="lm",
                            xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
    return sol.x


def _proper_humps(x, spec, tau, amps, n, zeta) -> bool:
    """Whether a solution is a shaper of the family's shape: impulse times increasing, its
    humps and zeros at frequency ratios in (0.2, 2.5), and every hump a maximum of the
    residual curve, not a dip that touches vtol."""
    k0 = n if spec.free_amplitudes else 0
    features = x[k0 + n - 1:]
    if not (np.all(np.diff(tau) > 0) and np.all((features > 0.2) & (features < 2.5))):
        return False
    h = 1e-3
    centre = [1.0] if spec.centre == "hump" else []
    for r in centre + list(x[k0 + n - 1:k0 + n - 1 + spec.n_humps]):
        v = residual_vibration(tau, amps, np.array([r - h, r, r + h]), zeta)
        if not (v[1] >= v[0] and v[1] >= v[2]):
            return False
    return True
