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

__all__ = ["advance_sample"]


@njit(cache=True, parallel=True)
def advance_sample(links, params, y, s0, h, alpha, beta, tau, rope_scale, hoist_tab, has_hoist,
                   wind_tab, A, B, C):
    """Advance ``y`` (N, 2n) in place over the steps ``s0`` (S,) (start from the sample's
    start, s) of lengths ``h`` (S,). ``hoist_tab`` (S, n_st, 3): ``[l, l', l'']`` at each
    stage of the nominal profile; ``wind_tab`` (S, n_st): N; ``A``, ``B``, ``C``: the
    tableau."""
    n = len(links)
    N = y.shape[0]
    S = h.size
    n_st = B.size
    m = 2 * n
    for c in prange(N):
        P = params[c]
        work = np.empty((4 * n + 2, n))
        K = np.empty((n_st, m))
        ys = np.empty(m)
        th = np.empty(n)
        om = np.empty(n)
        acc = np.empty(n)
        sc = rope_scale[c]
        for s in range(S):
            hs = h[s]
            for i in range(n_st):
                rk_stage_state(y[c], K, A, B, hs, i, n_st, ys)
                for q in range(n):
                    th[q] = ys[q]
                    om[q] = ys[n + q]
                t = s0[s] + C[i] * hs
                u = alpha[c]
                if tau > 0.0:
                    u += beta[c] * np.exp(-t / tau)
                if has_hoist:
                    l = sc * hoist_tab[s, i, 0]
                    ld = sc * hoist_tab[s, i, 1]
                    ldd = sc * hoist_tab[s, i, 2]
                else:
                    l = P[0]
                    ld = 0.0
                    ldd = 0.0
                chain_accel(links, P, th, om, l, ld, ldd, u, wind_tab[s, i], work, acc)
                for q in range(n):
                    K[i, q] = om[q]
                    K[i, n + q] = acc[q]
            rk_stage_state(y[c], K, A, B, hs, n_st, n_st, ys)
            y[c, :] = ys
