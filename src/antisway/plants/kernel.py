"""Compiled (numba) equations of motion of a planar pendulum chain, and its RK8 integrator.

The chain's equations are written once here, for any number of links, and used both by
:meth:`antisway.plants.PendulumChain.rhs` and by the simulator's integrator.

Parameter row of one crane (``params[c]``, length ``5 n + 2``)::

    [L_0 .. L_{n-1}, m_0 .. m_{n-1}, c_0 .. c_{n-1}, J_0 .. J_{n-1}, d_0 .. d_{n-1}, g, w]

link lengths L (m; ``L_0`` the rope's nominal length), masses m (kg), centre-of-mass
distances c from each link's top joint (m), inertias J about the centres (kg m^2), joint
dampings d (N m s/rad), gravity g and the wind's arm w down the lowest link (m). The
rope's centre of mass and, for a one-link chain, the wind's arm stay at the same fraction
of the rope when it is paid out.

The kernels take the number of links as ``links``, a tuple of ``n`` zeros: its length is a
compile-time constant, so each chain size gets its own compiled kernel whose loops unroll
(about 4x faster than a run-time ``n``), and numba caches each on disk.

Equations (virtual work with the trolley x(t) and rope length l(t) prescribed; see
:mod:`antisway.plants.chain` for the derivation)::

    sum_k M_jk th_k'' = -s_j (u cos th_j + g sin th_j) + sum_k mu_jk sin(th_k - th_j) th_k'^2
                        - 2 (l'/l) mu_j0 cos(th_0 - th_j) th_0' - (l''/l) mu_j0 sin(th_0 - th_j)
                        + Q_damping_j + F b_j cos th_j
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = ["chain_accel", "output_steps", "rk_stage_state", "chain_rhs_batch", "integrate_chain",
           "integrate_lanes", "centre_arms", "links_tag"]


@njit(cache=True, inline="always")
def chain_accel(links, P, th, om, l, ld, ldd, u, F, work, out):
    """Angular accelerations ``out`` (n,) of one chain; ``work`` is scratch of shape
    (4 n + 2, n) (arms, mu, the mass matrix, then the forces, sines and cosines)."""
    n = len(links)
    g = P[5 * n]
    inv_l = 1.0 / l
    rope_scale = l / P[0]  # centre of mass and wind arm on the rope stay at a fraction of it
    arm = work[:n]
    mu = work[n:2 * n]
    M = work[2 * n:3 * n]
    f = work[3 * n]
    sn = work[3 * n + 1]
    cs = work[3 * n + 2]
    for j in range(n):
        sn[j] = np.sin(th[j])
        cs[j] = np.cos(th[j])
    for i in range(n):
        for j in range(n):
            if j < i:
                arm[i, j] = l if j == 0 else P[j]
            elif j == i:
                arm[i, j] = P[2 * n] * rope_scale if i == 0 else P[2 * n + i]
            else:
                arm[i, j] = 0.0
    for j in range(n):
        for k in range(j, n):
            acc = 0.0
            for i in range(k, n):
                acc += P[n + i] * arm[i, j] * arm[i, k]
            mu[j, k] = acc
            mu[k, j] = acc
            c_jk = cs[j] * cs[k] + sn[j] * sn[k]
            M[j, k] = acc * c_jk
            M[k, j] = acc * c_jk
    hoist_v = 2.0 * ld * inv_l * om[0]
    hoist_a = ldd * inv_l
    for j in range(n):
        sj = sn[j]
        cj = cs[j]
        s_lin = 0.0
        for i in range(j, n):
            s_lin += P[n + i] * arm[i, j]
        acc = -s_lin * (u * cj + g * sj)
        for k in range(n):
            acc += mu[j, k] * (sn[k] * cj - cs[k] * sj) * om[k] * om[k]
        # rope pay-out: Coriolis-type and l'' terms
        acc -= mu[j, 0] * (hoist_v * (cs[0] * cj + sn[0] * sj) + hoist_a * (sn[0] * cj - cs[0] * sj))
        M[j, j] += P[3 * n + j]
        # Rayleigh damping at the joints: R = 1/2 sum d_i (th_i' - th_{i-1}')^2
        rel = om[j] - (om[j - 1] if j > 0 else 0.0)
        acc -= P[4 * n + j] * rel
        if j + 1 < n:
            acc += P[4 * n + j + 1] * (om[j + 1] - om[j])
        # wind: horizontal force F at arm w down the lowest link
        if j < n - 1:
            b = l if j == 0 else P[j]
        else:
            b = P[5 * n + 1] * rope_scale if j == 0 else P[5 * n + 1]
        acc += F * b * cj
        f[j] = acc
    _ldl_solve(M, f, out, n)


@njit(cache=True, inline="always")
def _ldl_solve(M, f, out, n):
    """``out`` = M^-1 f by the LDL^T factors of the symmetric positive definite M (no square
    roots); the unit lower factor overwrites M below the diagonal, D its diagonal."""
    for j in range(n):
        d = M[j, j]
        for k in range(j):
            d -= M[j, k] * M[j, k] * M[k, k]
        inv_d = 1.0 / d
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= M[i, k] * M[j, k] * M[k, k]
            M[i, j] = s * inv_d
        M[j, j] = d
    for i in range(n):
        s = f[i]
        for k in range(i):
            s -= M[i, k] * out[k]
        out[i] = s
    for i in range(n - 1, -1, -1):
        s = out[i] / M[i, i]
        for k in range(i + 1, n):
            s -= M[k, i] * out[k]
        out[i] = s


@njit(cache=True, inline="always")
def rk_stage_state(y, K, A, B, h, i, n_st, ys):
    """Into ``ys``: the state at stage ``i`` of an explicit Runge-Kutta step of length ``h``
    from ``y``, ``y + h sum_r A_ir K_r``, or the step's end ``y + h sum_r B_r K_r`` when
    ``i == n_st`` (stage slopes ``K`` (n_st, m))."""
    for q in range(y.size):
        acc_q = y[q]
        if i == n_st:
            for r in range(n_st):
                acc_q += B[r] * h * K[r, q]
        else:
            for r in range(i):
                acc_q += A[i, r] * h * K[r, q]
        ys[q] = acc_q


@njit(cache=True, inline="always")
def _hermite(x):
    """The quintic Hermite weights at the fraction ``x`` of a step: of the start's angle,
    h times its rate and h^2 times its acceleration, then the same at the end."""
    x2 = x * x
    x3 = x2 * x
    x4 = x3 * x
    x5 = x4 * x
    return (1 - 10 * x3 + 15 * x4 - 6 * x5, x - 6 * x3 + 8 * x4 - 3 * x5,
            0.5 * (x2 - 3 * x3 + 3 * x4 - x5), 10 * x3 - 15 * x4 + 6 * x5,
            -4 * x3 + 7 * x4 - 3 * x5, 0.5 * (x3 - 2 * x4 + x5))


@njit(cache=True, inline="always")
def _interpolated(y, y_new, k0, f_new, h, x, n, th_out):
    """Into ``th_out``: the link angles at the fraction ``x`` of a step of length ``h``
    (quintic Hermite between its ends ``y``, ``y_new`` with their slopes ``k0``, ``f_new``);
    whether every link hangs below horizontal and is finite."""
    h0, h1, h2, h3, h4, h5 = _hermite(x)
    ok = True
    for q in range(n):
        v = (y[q] * h0 + h * y[n + q] * h1 + h * h * k0[n + q] * h2
             + y_new[q] * h3 + h * y_new[n + q] * h4 + h * h * f_new[n + q] * h5)
        th_out[q] = v
        if not (abs(v) < 0.5 * np.pi):  # past horizontal, or not finite
            ok = False
    return ok


@njit(cache=True, inline="always")
def _theta3(th, arms, n):
    """The angle of the lowest body's centre of mass seen from the trolley, rad, from the
    link angles ``th`` and each angle's arm in that centre ``arms`` (n,), m."""
    X = 0.0
    Y = arms[0]
    for q in range(1, n):
        d = th[q] - th[0]
        X += arms[q] * np.sin(d)
        Y += arms[q] * np.cos(d)
    return th[0] + np.arctan2(X, Y)


@njit(cache=True, inline="always")
def _rk_step(links, P, y, h, fresh, A, B, u_row, hoist_rows, has_hoist, wind_row, L0, K, ys,
             th, om, y_new, f_new, acc, work):
    """One explicit Runge-Kutta step of length ``h`` from ``y``: the stage slopes into
    ``K``, the end's state into ``y_new`` and its slope into ``f_new``. The first stage's
    slope is the last step's end unless the step is ``fresh``; the inputs at each stage and
    the end are ``u_row``, ``wind_row`` (n_st + 1,) and, with ``has_hoist``, the rope's
    ``hoist_rows`` (n_st + 1, 3), else the rope ``L0`` m."""
    n = len(links)
    n_st = B.size
    m = 2 * n
    for i in range(n_st + 1):
        if i == 0 and not fresh:
            for q in range(m):
                K[0, q] = f_new[q]
            continue
        rk_stage_state(y, K, A, B, h, i, n_st, ys)
        if i == n_st:
            y_new[:] = ys
        for q in range(n):
            th[q] = ys[q]
            om[q] = ys[n + q]
        if has_hoist:
            l = hoist_rows[i, 0]
            ld = hoist_rows[i, 1]
            ldd = hoist_rows[i, 2]
        else:
            l = L0
            ld = 0.0
            ldd = 0.0
        chain_accel(links, P, th, om, l, ld, ldd, u_row[i], wind_row[i], work, acc)
        if i < n_st:
            for q in range(n):
                K[i, q] = om[q]
                K[i, n + q] = acc[q]
        else:
            for q in range(n):
                f_new[q] = om[q]
                f_new[n + q] = acc[q]


@njit(cache=True)
def chain_rhs_batch(links, params, state, inputs):
    """d(state)/dt for a flat batch: ``params`` (N, 5n+2), ``state`` (N, 2n), ``inputs``
    (N, 5) holding ``[u, l, l', l'', F]`` per crane, state and inputs of one dtype (float64,
    or complex128 for complex-step differentiation). Returns (N, 2n)."""
    n = len(links)
    N = state.shape[0]
    dt = inputs.dtype  # float, or complex for complex-step derivatives
    out = np.empty((N, 2 * n), dtype=dt)
    work = np.empty((4 * n + 2, n), dtype=dt)
    acc = np.empty(n, dtype=dt)
    for c in range(N):
        chain_accel(links, params[c], state[c, :n], state[c, n:], inputs[c, 1], inputs[c, 2],
                    inputs[c, 3], inputs[c, 0], inputs[c, 4], work, acc)
        out[c, :n] = state[c, n:]
        out[c, n:] = acc
    return out


@njit(cache=True, parallel=True)
def integrate_chain(links, params, y0, step_h, fresh, u_tab, cmd_index, hoist_tab, has_hoist,
                    wind_tab, out_step, out_s, A, B):
    """Fixed-step explicit Runge-Kutta over a prepared step grid, every crane on its own.

    ``step_h`` (S,) step lengths; ``fresh`` (S,) whether a step starts a new input segment
    (its first stage is then evaluated anew rather than taken from the last step's end);
    inputs at every stage and at each step's end: ``u_tab`` (n_cmd, S, n_st + 1),
    ``hoist_tab`` (S, n_st + 1, 3) of ``[l, l', l'']`` (unused unless ``has_hoist``),
    ``wind_tab`` (S, n_st + 1). Outputs: the angles at the fractions ``out_s`` of the steps
    ``out_step`` by quintic Hermite interpolation, shape (N, n, n_out).
    """
    n = len(links)
    N = params.shape[0]
    S = step_h.size
    n_st = B.size
    nt = out_step.size
    m = 2 * n
    out = np.empty((N, n, nt))
    for c in prange(N):
        P = params[c]
        work = np.empty((4 * n + 2, n))
        K = np.empty((n_st, m))
        y = np.empty(m)
        for q in range(m):
            y[q] = y0[c, q]
        ys = np.empty(m)
        th = np.empty(n)
        om = np.empty(n)
        y_new = np.empty(m)
        f_new = np.empty(m)
        acc = np.empty(n)
        ci = cmd_index[c]
        L0 = P[0]
        k_out = 0
        for s in range(S):
            h = step_h[s]
            _rk_step(links, P, y, h, fresh[s], A, B, u_tab[ci, s], hoist_tab[s], has_hoist,
                     wind_tab[s], L0, K, ys, th, om, y_new, f_new, acc, work)
            while k_out < nt and out_step[k_out] == s:
                h0, h1, h2, h3, h4, h5 = _hermite(out_s[k_out])
                for q in range(n):
                    out[c, q, k_out] = (y[q] * h0 + h * y[n + q] * h1 + h * h * K[0, n + q] * h2
                                        + y_new[q] * h3 + h * y_new[n + q] * h4
                                        + h * h * f_new[n + q] * h5)
                k_out += 1
            for q in range(m):
                y[q] = y_new[q]
    return out


@njit(cache=True)
def output_steps(t0, h, time):
    """The step of each output time and its fraction into it: what
    ``clip(searchsorted(t0, time, side="right") - 1, 0, len(t0) - 1)`` and ``(time -
    t0[step]) / h[step]`` give, by one merge of the two ascending arrays.

    Parameters
    ----------
    t0, h : ndarray, shape (S,)
        Start and length of each step, s, ascending.
    time : ndarray, shape (T,)
        Output times, s, ascending.

    Returns
    -------
    step : ndarray of int64, shape (T,)
    frac : ndarray, shape (T,)
    """
    S = t0.size
    step = np.empty(time.size, np.int64)
    frac = np.empty(time.size)
    j = 0
    for i in range(time.size):
        while j + 1 < S and t0[j + 1] <= time[i]:
            j += 1
        step[i] = j
        frac[i] = (time[i] - t0[j]) / h[j]
    return step, frac


def centre_arms(params, n: int) -> np.ndarray:
    """Each link angle's arm in the lowest body's centre of mass, from parameter rows.

    Parameters
    ----------
    params : ndarray, shape (N, 5 n + 2)
        Parameter rows (layout above).
    n : int
        Links.

    Returns
    -------
    ndarray, shape (N, n)
        The upper links' lengths, then the lowest link's centre-of-mass distance, m.
    """
    return np.ascontiguousarray(np.concatenate([params[:, :n - 1], params[:, 3 * n - 1:3 * n]],
                                               axis=1))


def links_tag(n: int) -> tuple:
    """The ``links`` argument of the kernels for an ``n``-link chain."""
    return (0,) * int(n)


@njit(cache=True, parallel=True)
def integrate_lanes(links, params, grid_of, step_h, fresh, u_tab, step_off, out_step, out_s,
                    out_off, lane_off, keep, arms, after, A, B):
    """:func:`integrate_chain` with every lane on a step grid of its own (fixed rope, still
    air, from rest), each doing exactly the arithmetic it would do alone.

    Lane c runs grid ``g = grid_of[c]``: steps ``step_h[step_off[g]:step_off[g + 1]]`` with
    inputs ``u_tab`` (rows of the same range, (total steps, n_st + 1)), output samples at
    the local steps ``out_step`` and fractions ``out_s`` of ``out_off[g]:out_off[g + 1]``.
    With ``keep`` the link angles at the samples are written from column ``lane_off[c]``
    of the first result, (n, lane_off[N]); without, that result is empty. Either way, at
    every sample the angle theta3 of the lowest body's centre of mass seen from the trolley
    (``arms[c]``, m: each link angle's arm in its position) is scored: its largest
    magnitude over the run and over the samples ``after[c, 0] .. after[c, 1]`` (local
    indices: the residual window), and the first sample where a link is past horizontal
    or the state is not finite (-1: none).

    Returns
    -------
    out (n, lane_off[N] or 0), peak (N,), residual (N,), first_bad (N,) int
    """
    n = len(links)
    N = params.shape[0]
    n_st = B.size
    m = 2 * n
    out = np.empty((n, lane_off[N] if keep else 0))
    peak = np.zeros(N)
    resid = np.zeros(N)
    first_bad = np.full(N, -1)
    for c in prange(N):
        P = params[c]
        grid = grid_of[c]
        work = np.empty((4 * n + 2, n))
        K = np.empty((n_st, m))
        y = np.zeros(m)
        ys = np.empty(m)
        th = np.empty(n)
        om = np.empty(n)
        y_new = np.empty(m)
        f_new = np.empty(m)
        acc = np.empty(n)
        L0 = P[0]
        k_out = out_off[grid]
        k_end = out_off[grid + 1]
        k_first = k_out
        pk = 0.0
        rs = 0.0
        bad = -1
        th_out = np.empty(n)
        still_rope = np.zeros((n_st + 1, 3))  # a fixed rope and still air
        still_air = np.zeros(n_st + 1)
        s0 = step_off[grid]
        for s in range(step_off[grid + 1] - s0):
            g = s0 + s
            h = step_h[g]
            _rk_step(links, P, y, h, fresh[g], A, B, u_tab[g], still_rope, False, still_air, L0,
                     K, ys, th, om, y_new, f_new, acc, work)
            while k_out < k_end and out_step[k_out] == s:
                ok = _interpolated(y, y_new, K[0], f_new, h, out_s[k_out], n, th_out)
                local = k_out - k_first
                if keep:
                    for q in range(n):
                        out[q, lane_off[c] + local] = th_out[q]
                if not ok and bad < 0:
                    bad = local
                t3 = abs(_theta3(th_out, arms[c], n))
                if t3 > pk:
                    pk = t3
                if after[c, 0] <= local <= after[c, 1] and t3 > rs:
                    rs = t3
                k_out += 1
            for q in range(m):
                y[q] = y_new[q]
        peak[c] = pk
        resid[c] = rs
        first_bad[c] = bad
    return out, peak, resid, first_bad
