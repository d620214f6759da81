"""Compiled (numba) equations of the spatial chain and its fixed-step RK8 loop.

The same equations as :meth:`antisway.plants.spatial.SpatialChain.rhs` (see
:mod:`antisway.plants.spatial` for the derivation), for one crane, written with loops.
Parameter vector ``P``: ``[L_0..L_{n-1}, m.., c.., J.., d.., g]``.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["spatial_accel", "integrate_spatial"]


@njit(cache=True)
def spatial_accel(P, n, y, ax, ay, l, ld, ldd, F):
    """d/dt of the state ``y`` (4 n,) of one spatial chain."""
    g = P[5 * n]
    lam = l / P[0]
    lamd = ld / P[0]
    lamdd = ldd / P[0]
    A = np.zeros((n, n))
    A0 = np.zeros(n)
    for i in range(n):
        for j in range(n):
            if j < i:
                A[i, j] = P[j]
            elif j == i:
                A[i, j] = P[2 * n + i]
        A0[i] = A[i, 0]
        A[i, 0] *= lam
    e = np.empty((n, 3))
    E = np.empty((n, 3, 2))
    h = np.empty((n, 3))
    ed = np.empty((n, 3))
    for j in range(n):
        a = y[2 * j]
        b = y[2 * j + 1]
        ad = y[2 * n + 2 * j]
        bd = y[2 * n + 2 * j + 1]
        sa, ca, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
        e[j, 0], e[j, 1], e[j, 2] = sa * cb, sb, -ca * cb
        E[j, 0, 0], E[j, 1, 0], E[j, 2, 0] = ca * cb, 0.0, sa * cb
        E[j, 0, 1], E[j, 1, 1], E[j, 2, 1] = -sa * sb, cb, ca * sb
        h[j, 0] = -sa * cb * ad * ad + 2.0 * (-ca * sb) * ad * bd + (-sa * cb) * bd * bd
        h[j, 1] = -sb * bd * bd
        h[j, 2] = ca * cb * ad * ad + 2.0 * (-sa * sb) * ad * bd + ca * cb * bd * bd
        for x in range(3):
            ed[j, x] = E[j, x, 0] * ad + E[j, x, 1] * bd
    mu = np.zeros((n, n))
    s = np.zeros(n)
    nu = np.zeros(n)
    rho = np.zeros(n)
    for j in range(n):
        for i in range(n):
            mi = P[n + i]
            s[j] += mi * A[i, j]
            nu[j] += mi * A[i, j] * A0[i] * lamd
            rho[j] += mi * A[i, j] * A0[i] * lamdd
            for k in range(n):
                mu[j, k] += mi * A[i, j] * A[i, k]
    M = np.zeros((2 * n, 2 * n))
    f = np.zeros(2 * n)
    gv = np.array([ax, ay, g])
    for j in range(n):
        Jj = P[3 * n + j]
        for k in range(n):
            for p in range(2):
                for q in range(2):
                    dot = E[j, 0, p] * E[k, 0, q] + E[j, 1, p] * E[k, 1, q] + E[j, 2, p] * E[k, 2, q]
                    M[2 * j + p, 2 * k + q] = mu[j, k] * dot + (Jj * dot if j == k else 0.0)
        force = np.zeros(3)
        for x in range(3):
            acc = 0.0
            for k in range(n):
                acc += mu[j, k] * h[k, x]
            force[x] = acc + 2.0 * nu[j] * ed[0, x] + rho[j] * e[0, x] + s[j] * gv[x] + Jj * h[j, x]
        for p in range(2):
            f[2 * j + p] = -(E[j, 0, p] * force[0] + E[j, 1, p] * force[1] + E[j, 2, p] * force[2])
            f[2 * j + p] += F * A[n - 1, j] * E[j, 0, p]
    for j in range(n):  # Rayleigh damping on relative joint rates
        dj = P[4 * n + j]
        for p in range(2):
            rel = y[2 * n + 2 * j + p] - (y[2 * n + 2 * (j - 1) + p] if j > 0 else 0.0)
            f[2 * j + p] -= dj * rel
            if j > 0:
                f[2 * (j - 1) + p] += dj * rel
    qdd = np.linalg.solve(M, f)
    out = np.empty(4 * n)
    out[:2 * n] = y[2 * n:]
    out[2 * n:] = qdd
    return out


@njit(cache=True)
def integrate_spatial(P, n, y0, h, ax, ay, rope, F, A, B, keep):
    """RK8 over every step; returns the states after the steps flagged in ``keep``."""
    stages = A.shape[0]
    y = y0.copy()
    out = np.empty((int(keep.sum()), y.size))
    K = np.empty((stages, y.size))
    o = 0
    for s in range(h.size):
        for i in range(stages):
            yi = y.copy()
            for k in range(i):
                if A[i, k] != 0.0:
                    yi += h[s] * A[i, k] * K[k]
            K[i] = spatial_accel(P, n, yi, ax[s, i], ay[s, i], rope[s, i, 0], rope[s, i, 1],
                                 rope[s, i, 2], F[s, i])
        for i in range(stages):
            y += h[s] * B[i] * K[i]
        if keep[s]:
            out[o] = y
            o += 1
    return out
