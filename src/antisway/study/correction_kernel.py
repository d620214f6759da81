"""Compiled (numba) projected Levenberg-Marquardt fit of the seven correction parameters.

The same iteration as :func:`antisway.study.correction._lm_batched` (damping, projection on the
bounds, acceptance, stopping rule and growing windows), run one configuration per thread.
The model, its Jacobian, ``J^T J`` and ``J^T r`` are accumulated sample by sample, so no
``(n, n_time, 7)`` Jacobian is ever stored: this is what makes it faster than the array
version, whose time goes to writing and reading that array.

The corrected payload angle of a two-link chain, with link angles
``theta_i = sum_k C_ik sin(a_k omega_k t + phi_k)`` and the payload's arms ``A0`` (the
rope) and ``A1`` (the payload's centre of mass below the hook)::

    theta3 = b0 + b1 (theta_1 + atan2(A1 sin d, A0 + A1 cos d)) + b2 t,  d = theta_2 - theta_1

The phasor ``exp(i psi_k)`` is built as in the array version: exact at the start of each
block of ``block`` samples, times a table of in-block rotations.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = ["lm_fit"]


@njit(cache=True)
def _evaluate(om, C, A0, A1, p, ref, t, m, uniform, A, g, rot):
    """Cost ``sum r^2`` over the first ``m`` samples; fills ``A = J^T J`` (7, 7) and
    ``g = J^T r`` (7,). ``rot`` is scratch (2, block) complex, its width the phasor
    recurrence's block."""
    block = rot.shape[1]
    a_lo, a_hi, phi_lo, phi_hi = p[0], p[1], p[2], p[3]
    b0, b1, b2 = p[4], p[5], p[6]
    r0 = a_lo * om[0]
    r1 = a_hi * om[1]
    A[:, :] = 0.0
    g[:] = 0.0
    dt = t[1] - t[0]
    if uniform:
        for j in range(block):
            x0 = r0 * (dt * j)
            x1 = r1 * (dt * j)
            rot[0, j] = complex(np.cos(x0), np.sin(x0))
            rot[1, j] = complex(np.cos(x1), np.sin(x1))
    cost = 0.0
    row = np.empty(7)
    z0 = 0j
    z1 = 0j
    h0 = 0j
    h1 = 0j
    for s in range(m):
        tt = t[s]
        if uniform:
            j = s % block
            if j == 0:
                start = t[0] + (dt * block) * (s // block)
                y0 = r0 * start + phi_lo
                y1 = r1 * start + phi_hi
                h0 = complex(np.cos(y0), np.sin(y0))
                h1 = complex(np.cos(y1), np.sin(y1))
            z0 = h0 * rot[0, j]
            z1 = h1 * rot[1, j]
        else:
            y0 = r0 * tt + phi_lo
            y1 = r1 * tt + phi_hi
            z0 = complex(np.cos(y0), np.sin(y0))
            z1 = complex(np.cos(y1), np.sin(y1))
        s0, s1 = z0.imag, z1.imag
        th1 = C[0, 0] * s0 + C[0, 1] * s1
        th2 = C[1, 0] * s0 + C[1, 1] * s1
        d = th2 - th1
        sd, cd = np.sin(d), np.cos(d)
        X = A1 * sd
        Y = A0 + A1 * cd
        raw = th1 + np.arctan2(X, Y)
        inv_R2 = 1.0 / (X * X + Y * Y)
        g1 = A0 * Y * inv_R2
        g2 = A1 * (cd * Y + sd * X) * inv_R2
        r = b0 + b1 * raw + b2 * tt - ref[s]
        dphi0 = b1 * (g1 * C[0, 0] + g2 * C[1, 0]) * z0.real
        dphi1 = b1 * (g1 * C[0, 1] + g2 * C[1, 1]) * z1.real
        row[0] = dphi0 * om[0] * tt
        row[1] = dphi1 * om[1] * tt
        row[2] = dphi0
        row[3] = dphi1
        row[4] = 1.0
        row[5] = raw
        row[6] = tt
        cost += r * r
        for i in range(7):
            g[i] += row[i] * r
            for k in range(i, 7):
                A[i, k] += row[i] * row[k]
    for i in range(7):
        for k in range(i):
            A[i, k] = A[k, i]
    return cost


@njit(cache=True, inline="always")
def _lm_window(om, C, A0, A1, p, ref, t, m, uni, iterations, gain_tol, lower, upper, A, g,
               A_new, g_new, M, rot):
    """Damped Gauss-Newton steps on the first ``m`` samples from ``p`` (updated in place),
    the damping divided by 3 after a step that lowers the cost and multiplied by 4 after
    one that does not, until a step gains less than ``gain_tol`` or the damping passes 1e8;
    ``A``, ``g`` hold the normal matrix and gradient at ``p``."""
    lam = 1e-3
    cost = _evaluate(om, C, A0, A1, p, ref, t, m, uni, A, g, rot)
    for _ in range(iterations):
        for i in range(7):
            for k in range(7):
                M[i, k] = A[i, k]
            M[i, i] += lam * (A[i, i] + 1e-12)
        step = np.linalg.solve(M, g)
        trial = np.minimum(np.maximum(p - step, lower), upper)
        cost_new = _evaluate(om, C, A0, A1, trial, ref, t, m, uni, A_new, g_new, rot)
        better = cost_new < cost
        gain = (cost - cost_new) / max(cost, 1e-300) if better else 0.0
        if better:
            p[:] = trial
            cost = cost_new
            A[:, :] = A_new
            g[:] = g_new
            lam = max(lam / 3, 1e-12)
        else:
            lam = min(lam * 4, 1e12)
        if (better and gain < gain_tol) or lam > 1e8:
            break


@njit(cache=True, parallel=True)
def lm_fit(om, C, arms, ref, t, p0, counts, uniform, uniform_full, block, iterations, gain_tol,
           lower, upper):
    """Fit every configuration over growing windows.

    Parameters
    ----------
    om : ndarray, shape (n, 2)
        Natural frequencies, rad/s, low mode first.
    C : ndarray, shape (n, 2, 2)
        Impulse modal coefficients, rad per (m/s).
    arms : ndarray, shape (n, 2)
        The payload's arms: rope length and the payload's centre of mass below the hook, m.
    ref : ndarray, shape (n, n_time)
        Reference payload angle, rad.
    t : ndarray, shape (n_time,)
        s.
    p0 : ndarray, shape (n, 7)
        Starting parameters.
    counts : ndarray of int, shape (n_windows,)
        Samples in each window, growing.
    uniform : ndarray of bool, shape (n_windows,)
        The window's times are a uniform grid of more than two blocks (the phasor
        recurrence applies).
    uniform_full : bool
        The same for the whole record.
    block : int
        Samples per block of the phasor recurrence.
    iterations : int
        Most damped steps per window.
    gain_tol : float
        Stop once an accepted step improves the cost by less than this, relative.
    lower, upper : ndarray, shape (7,)
        Bounds.

    Returns
    -------
    params : ndarray, shape (n, 7)
    cost_before, cost_after : ndarray, shape (n,)
        ``sum r^2`` over the whole record at ``p0`` and at the solution, rad^2.
    normal : ndarray, shape (n, 7, 7)
        ``J^T J`` over the whole record at the solution.
    """
    n = p0.shape[0]
    out = np.empty_like(p0)
    before = np.empty(n)
    after = np.empty(n)
    normal = np.empty((n, 7, 7))
    full = t.size
    for c in prange(n):
        A = np.empty((7, 7))
        g = np.empty(7)
        A_new = np.empty((7, 7))
        g_new = np.empty(7)
        M = np.empty((7, 7))
        rot = np.empty((2, block), np.complex128)
        p = p0[c].copy()
        A0, A1 = arms[c, 0], arms[c, 1]
        before[c] = _evaluate(om[c], C[c], A0, A1, p, ref[c], t, full, uniform_full, A, g, rot)
        for w in range(counts.size):
            _lm_window(om[c], C[c], A0, A1, p, ref[c], t, counts[w], uniform[w], iterations,
                       gain_tol, lower, upper, A, g, A_new, g_new, M, rot)
        out[c] = p
        after[c] = _evaluate(om[c], C[c], A0, A1, p, ref[c], t, full, uniform_full,
                             normal[c], g, rot)
    return out, before, after, normal
