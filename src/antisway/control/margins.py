"""How far the regulator is from instability: its margins over the rope table and the box.

The loop is broken at the plant's input, the ramp rate ``alpha`` of the drive's set-point:
``L(z) = K (zI - Phi)^-1 Gamma`` of the sampled model (:mod:`antisway.control.linear_model`)
of the *true* crane, a corner of the uncertainty box, under the design's gain ``K`` at
that table rope, the regulator acting on the crane's state (the observer's own loss of
margin is not in these numbers). For each rope of the design's table and each corner:

* the gain margin (how much more, or less, gain the loop takes), dB;
* the phase margin, deg, and the delay margin, its phase over the crossover frequency, s;
* the largest true drive lag the loop stays stable with (the declared lag is the
  design's; a drive slower than it is the commonest surprise on site), s.

The margins come from the loop's frequency response on the unit circle, evaluated on a
fine grid up to the Nyquist frequency. python-control's ``stability_margins`` by its
default method gave 0.065 s of delay margin for a loop of the example gantry whose closed
loop with a delay of 15 samples is stable and with 20 is not (the chain's near-cancelling
modes defeat its polynomial search); on an ``frd`` of this grid it agrees with this
module to 1e-8, a hundred times slower. The lag limit is a bisection on the closed loop's
eigenvalues with the lag in the model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import MAX_LAG
from .linear_model import sampled_model

__all__ = ["LoopMargins", "loop_margins", "regulator_margins", "averaged_loop_radius", "GRID"]

#: (rope, payload) factors of the box's corners, times the file's spread, and the nominal.
CORNERS = ((0.0, 0.0), (-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0))


@dataclass(frozen=True)
class LoopMargins:
    """The margins of one loop (see the module docstring).

    Parameters
    ----------
    rope : float
        The design's table rope, m.
    rope_factor, payload_factor : float
        The true crane's lengths over the nominal.
    gain_margin_db : float
        The nearest gain change that destabilises the loop, dB: positive, a rise; negative,
        a fall (a loop with an unstable open-loop mode has both); inf where the phase never
        crosses -180 deg.
    phase_margin_deg : float
    delay_margin_s : float
    lag_limit_s : float
        The largest true drive lag still stable (``MAX_LAG`` where every lag up to it is).
    """

    rope: float
    rope_factor: float
    payload_factor: float
    gain_margin_db: float
    phase_margin_deg: float
    delay_margin_s: float
    lag_limit_s: float


def _loop(crane, lag, dt, K):
    """``(Phi, Gamma, K)`` of one crane with a drive lag, the gain padded with zero for a
    lag state the design has not got."""
    model = sampled_model(crane, lag, dt)
    Phi, Gamma = model.Phi[0], model.Gamma[0]
    gain = np.zeros(Phi.shape[0])
    gain[:K.size] = K
    return Phi, Gamma, gain


def _stable(crane, lag, dt, K) -> bool:
    Phi, Gamma, gain = _loop(crane, lag, dt, K)
    return bool(np.max(np.abs(np.linalg.eigvals(Phi - np.outer(Gamma, gain)))) < 1.0)


def _lag_limit(crane, dt, K, declared) -> float:
    """The largest true lag in [0, MAX_LAG] up to which the loop stays stable, s."""
    if not _stable(crane, declared, dt, K):
        return 0.0
    if _stable(crane, MAX_LAG, dt, K):
        return MAX_LAG
    lo, hi = declared, MAX_LAG
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _stable(crane, mid, dt, K) else (lo, mid)
    return lo


def averaged_loop_radius(crane, lag: float, n: int, dt: float, K) -> float:
    """The closed loop's largest eigenvalue modulus when the set-points are averaged over
    ``n`` samples before the drive (a jerk limit, :meth:`~antisway.control.drive.Drive.
    jerk_samples`): the gain ``K`` on the true crane with its drive ``lag``, the drive
    taking the average of the regulator's last ``n`` ramp rates, exactly (the design's
    model has the average as a lag, :meth:`~antisway.control.drive.Drive.model_lag`).

    Where the true drive has no lag state and the design has one, the gain on it acts on
    the trolley's acceleration, the drive's last averaged rate.

    Parameters
    ----------
    crane : Crane
        One crane (batch ``(1,)`` or ``()``).
    lag : float
        The true drive's lag, s.
    n : int
        Samples averaged, >= 1.
    dt : float
        s.
    K : ndarray, shape (m,)
        The design's gain.

    Returns
    -------
    float
        < 1: stable.
    """
    model = sampled_model(crane, lag, dt)
    Phi, Gamma = np.asarray(model.Phi).reshape(-1, model.n_states), np.asarray(model.Gamma).reshape(-1)
    mt = Phi.shape[0]
    K = np.asarray(K, float)
    N = mt + n  # the crane's states, then the regulator's last n rates u[k-1] .. u[k-n]
    # u[k] = F X[k]
    F = np.zeros(N)
    F[:min(mt, K.size)] = -K[:mt]
    if K.size > mt:  # the design's acceleration state: the last averaged rate
        F[mt:mt + n] -= K[mt] / n
    # the rate sent: (u[k] + u[k-1] + ... + u[k-n+1]) / n
    sent = F / n
    sent[mt:mt + n - 1] += 1.0 / n
    A = np.zeros((N, N))
    A[:mt, :mt] = Phi
    A[:mt] += np.outer(Gamma, sent)
    A[mt] = F
    for i in range(1, n):
        A[mt + i, mt + i - 1] = 1.0
    return float(np.max(np.abs(np.linalg.eigvals(A))))


#: Frequencies of the response's grid, up to the Nyquist frequency.
GRID = 40_000


def loop_margins(Phi, Gamma, K, dt):
    """Gain, phase and delay margins of ``L(z) = K (zI - Phi)^-1 Gamma`` (negative feedback).

    Parameters
    ----------
    Phi : ndarray, shape (m, m)
    Gamma, K : ndarray, shape (m,)
    dt : float
        s.

    Returns
    -------
    gain_margin_db, phase_margin_deg, delay_margin_s : float
        The gain change nearest to 0 dB that puts the loop through -1 (inf: none), the
        smallest phase margin over the gain crossovers, and the smallest of each
        crossover's phase margin over its frequency (inf: no crossover).
    """
    w = np.geomspace(1e-4, np.pi / dt, GRID)
    z = np.exp(1j * w * dt)
    m = Phi.shape[0]
    resolvent = z[:, None, None] * np.eye(m)[None] - Phi[None]
    L = np.einsum("i,wi->w", K, np.linalg.solve(resolvent, np.broadcast_to(Gamma, (GRID, m))[..., None])[..., 0])
    mag = np.abs(L)
    pm, dm = np.inf, np.inf
    for i in np.flatnonzero(np.diff(np.sign(mag - 1.0)) != 0):
        f = (1.0 - mag[i]) / (mag[i + 1] - mag[i])  # interpolated to |L| = 1
        wc = w[i] + f * (w[i + 1] - w[i])
        Lc = L[i] + f * (L[i + 1] - L[i])
        margin = float(np.degrees(np.angle(-Lc)))  # phase of L from -180 deg
        pm = min(pm, abs(margin))
        dm = min(dm, np.radians(abs(margin)) / wc)
    gm = np.inf
    for i in np.flatnonzero(np.diff(np.sign(L.imag)) != 0):
        f = -L.imag[i] / (L.imag[i + 1] - L.imag[i])
        re = L.real[i] + f * (L.real[i + 1] - L.real[i])
        if re < 0:
            db = float(-20.0 * np.log10(-re))
            gm = db if abs(db) < abs(gm) else gm
    return gm, pm, dm


def regulator_margins(design, crane_at, spread=(0.0, 0.0)) -> list:
    """The regulator's margins at every table rope and every corner of the box.

    Parameters
    ----------
    design : ControlDesign
        Its gains ``K`` over ``ropes``, drive and sample time.
    crane_at : callable
        ``crane_at(ropes) -> Crane`` batch ``(P,)``: the nominal rig at those ropes.
    spread : (float, float)
        Relative half-widths of the rope and payload lengths.

    Returns
    -------
    list of LoopMargins
    """
    dt = design.dt
    lag = float(design.drive.model_lag(dt))  # the lag the gains were designed with
    corners = CORNERS if any(spread) else CORNERS[:1]
    out = []
    for p, rope in enumerate(np.asarray(design.ropes, float)):
        base = crane_at(np.array([rope]))
        for a, b in corners:
            crane = base.scaled(np.array([1.0 + a * spread[0]]), np.array([1.0 + b * spread[1]]))
            gm, pm, dm = loop_margins(*_loop(crane, lag, dt, design.K[p]), dt)
            out.append(LoopMargins(float(rope), 1.0 + a * spread[0], 1.0 + b * spread[1], gm,
                                   pm, dm, _lag_limit(crane, dt, design.K[p], lag)))
    return out
