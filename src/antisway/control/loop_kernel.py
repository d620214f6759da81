"""Compiled (numba) advance of a batch of chains over one controller sample.

Between two samples the drive's acceleration of lane c is ``alpha_c + beta_c exp(-s /
tau)`` (s from the sample's start; :class:`~antisway.control.drive.Drive`), the rope
``scale_c`` times the shared hoist profile, and the wind the shared gust series. The
steps of the sample (shared by every lane; they land on the hoist's and the gust's
breakpoints) are explicit Runge-Kutta steps of order 8 on the chain's equations
(:func:`antisway.plants.kernel.chain_accel`).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..plants.kernel import chain_accel, rk_stage_state

__all__ = ["advance_sample", "advance_one", "advance_run"]


@njit(cache=True)
def _step(links, P, yc, K, A, B, C, hs, t0, alpha, beta, tau, sc, hoist_row, has_hoist,
          wind_row, work, ys, th, om, acc):
    """One explicit Runge-Kutta step of length ``hs`` of one lane's state ``yc`` (in place),
    starting ``t0`` s after its sample's start; the drive's acceleration ``alpha + beta
    exp(-t / tau)``, the rope ``sc`` times ``hoist_row`` (n_st, 3) and the wind
    ``wind_row`` (n_st,) at the stages. ``K``, ``work``, ``ys``, ``th``, ``om``, ``acc``:
    scratch."""
    n = len(links)
    n_st = B.size
    for i in range(n_st):
        rk_stage_state(yc, K, A, B, hs, i, n_st, ys)
        for q in range(n):
            th[q] = ys[q]
            om[q] = ys[n + q]
        t = t0 + C[i] * hs
        u = alpha
        if tau > 0.0 and beta != 0.0:  # beta underflows to 0 a few hundred lags into a cruise
            u += beta * np.exp(-t / tau)
        if has_hoist:
            l = sc * hoist_row[i, 0]
            ld = sc * hoist_row[i, 1]
            ldd = sc * hoist_row[i, 2]
        else:
            l = P[0]
            ld = 0.0
            ldd = 0.0
        chain_accel(links, P, th, om, l, ld, ldd, u, wind_row[i], work, acc)
        for q in range(n):
            K[i, q] = om[q]
            K[i, n + q] = acc[q]
    rk_stage_state(yc, K, A, B, hs, n_st, n_st, ys)
    yc[:] = ys


def _advance_sample(links, params, y, s0, h, alpha, beta, tau, rope_scale, hoist_tab, has_hoist,
                    wind_tab, A, B, C):
    """Advance ``y`` (N, 2n) in place over the steps ``s0`` (S,) (start from the sample's
    start, s) of lengths ``h`` (S,). ``hoist_tab`` (S, n_st, 3): ``[l, l', l'']`` at each
    stage of the nominal profile; ``wind_tab`` (S, n_st): N; ``A``, ``B``, ``C``: the
    tableau."""
    n = len(links)
    N = y.shape[0]
    n_st = B.size
    m = 2 * n
    for c in prange(N):
        work = np.empty((4 * n + 2, n))
        K = np.empty((n_st, m))
        ys = np.empty(m)
        th = np.empty(n)
        om = np.empty(n)
        acc = np.empty(n)
        for s in range(h.size):
            _step(links, params[c], y[c], K, A, B, C, h[s], s0[s], alpha[c], beta[c], tau,
                  rope_scale[c], hoist_tab[s], has_hoist, wind_tab[s], work, ys, th, om, acc)


#: The lanes of a batch in parallel.
advance_sample = njit(cache=True, parallel=True)(_advance_sample)
#: One lane, on the calling thread (a thread pool's wake-up per sample costs more than
#: the lane's steps).
advance_one = njit(cache=True)(_advance_sample)


@njit(cache=True, parallel=True)
def advance_run(links, params, y, s0, h, sample_of, alpha, beta, tau, rope_scale, hoist_tab,
                has_hoist, wind_tab, A, B, C, states, left):
    """Advance ``y`` (N, 2n) over a whole run whose drive accelerations are known before it
    starts (an open-loop feedforward): the steps of every sample in one call.

    ``s0`` (S,) is each step's start from its sample's start, s; ``sample_of`` (S,) its
    sample; ``alpha``, ``beta`` (K - 1, N) the drive's acceleration terms per sample (as in
    :func:`advance_sample`). ``states`` (N, K, 2n) receives the state at each sample's
    start; ``left`` (N,) the first sample at which a lane left the model (a link past
    horizontal, or not finite), or -1. A lane that leaves stops there."""
    n = len(links)
    N = y.shape[0]
    S = h.size
    n_st = B.size
    m = 2 * n
    K = states.shape[1]
    for c in prange(N):
        work = np.empty((4 * n + 2, n))
        Kst = np.empty((n_st, m))
        ys = np.empty(m)
        th = np.empty(n)
        om = np.empty(n)
        acc = np.empty(n)
        left[c] = -1
        states[c, 0, :] = y[c]
        for s in range(S):
            k = sample_of[s]
            _step(links, params[c], y[c], Kst, A, B, C, h[s], s0[s], alpha[k, c], beta[k, c],
                  tau, rope_scale[c], hoist_tab[s], has_hoist, wind_tab[s], work, ys, th, om,
                  acc)
            if s == S - 1 or sample_of[s + 1] != k:  # the end of sample k
                bad = False
                for q in range(m):
                    if not np.isfinite(ys[q]):
                        bad = True
                for q in range(n):
                    if abs(ys[q]) >= 0.5 * np.pi:
                        bad = True
                if k + 1 < K:
                    states[c, k + 1, :] = ys
                if bad:
                    left[c] = k + 1
                    break
