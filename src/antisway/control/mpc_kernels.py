"""The MPC's arithmetic on the drive, written once: the kernels Python runs and
:mod:`antisway.export.one_source` prints as C and as Structured Text.

Every function here keeps to that module's subset (plain loops over flat arrays, one type
per variable, no library): :func:`nearest_point` picks the programme's table point,
:func:`mpc_hessian` and :func:`mpc_inverse` build a table point's solver data from the
sampled model (on the PLC at start-up, where the tables would be too large to ship), and
:func:`mpc_rate` solves the programme (:mod:`antisway.control.mpc_solver` says how).
Arrays are flat and row-major; ``p`` is a table point, ``m`` the regulated states, ``n``
the blocks.
"""
from math import sqrt

__all__ = ["nearest_point", "mpc_hessian", "mpc_inverse", "mpc_rate"]


def nearest_point(rope: float, ropes: list[float], points: int) -> int:
    """The table point nearest ``rope``: the left point of its interval, or the right one
    past the middle, the ends clamped (the rule of :func:`antisway.control.mpc.table_point`).

    Parameters
    ----------
    rope : float
        m.
    ropes : list of float, shape (points,)
        The table's ropes, m, ascending.
    points : int

    Returns
    -------
    int
    """
    if points < 2:
        return 0
    i = 0
    for j in range(points - 1):
        if ropes[j + 1] <= rope:
            i = j + 1
    if i > points - 2:
        i = points - 2
    w = (rope - ropes[i]) / (ropes[i + 1] - ropes[i])
    if w > 0.5:
        return i + 1
    return i


def _blocked_model(p: int, m: int, b: int, phi: list[float], gam: list[float],
                   phib: list[float], gamb: list[float], tv: list[float],
                   tm: list[float]) -> None:
    """The model over a block of ``b`` samples at table point ``p``: ``phib = phi^b`` and
    ``gamb = sum over i < b of phi^i gam``."""
    base = p * m * m
    for r in range(m):
        for s in range(m):
            phib[r * m + s] = 0.0
        phib[r * m + r] = 1.0
        gamb[r] = 0.0
        tv[r] = gam[p * m + r]
    for k in range(b):
        for r in range(m):
            gamb[r] += tv[r]
        for r in range(m):
            acc = 0.0
            for s in range(m):
                acc += phi[base + r * m + s] * tv[s]
            tm[r] = acc
        for r in range(m):
            tv[r] = tm[r]
        for r in range(m):
            for s in range(m):
                acc = 0.0
                for a in range(m):
                    acc += phi[base + r * m + a] * phib[a * m + s]
                tm[r * m + s] = acc
        for r in range(m * m):
            phib[r] = tm[r]


def _block_responses(p: int, m: int, n: int, qw: list[float], pn: list[float],
                     phib: list[float], gamb: list[float], sd: list[float], ud: list[float],
                     vd: list[float]) -> None:
    """The blocked input's response after d blocks, ``s_d = phib^d gamb`` into ``sd``,
    and it weighted by Q into ``ud`` and by the terminal weight into ``vd``."""
    base = p * m * m
    for r in range(m):
        sd[r] = gamb[r]
    for d in range(1, n):
        for r in range(m):
            acc = 0.0
            for s in range(m):
                acc += phib[r * m + s] * sd[(d - 1) * m + s]
            sd[d * m + r] = acc
    for d in range(n):
        for r in range(m):
            acc = 0.0
            acc2 = 0.0
            for s in range(m):
                acc += qw[base + r * m + s] * sd[d * m + s]
                acc2 += pn[base + r * m + s] * sd[d * m + s]
            ud[d * m + r] = acc
            vd[d * m + r] = acc2


def _hessian(p: int, n: int, m: int, rw: list[float], sd: list[float], ud: list[float],
             vd: list[float], hmat: list[float]) -> None:
    """The condensed Hessian into ``hmat`` (n n): ``H[i, k] = sum over blocks j >= k of
    s_(j-i)' W_j s_(j-k)``, W = Q but P_N at the end, plus the input weight."""
    for i in range(n):
        for k in range(i, n):
            h = 0.0
            for a in range(n - 1 - k):
                for r in range(m):
                    h += sd[(a + k - i) * m + r] * ud[a * m + r]
            for r in range(m):
                h += sd[(n - 1 - i) * m + r] * vd[(n - 1 - k) * m + r]
            if i == k:
                h += rw[p]
            hmat[i * n + k] = h
            hmat[k * n + i] = h


def _gradient_map(p: int, n: int, m: int, phib: list[float], ud: list[float],
                  vd: list[float], pw: list[float], tm: list[float], gmap: list[float]) -> None:
    """The linear term's map into ``gmap``'s rows of ``p``: ``G[i, :] = sum over blocks
    j >= i of (W_j s_(j-i))' phib^(j+1)``."""
    for i in range(n * m):
        gmap[p * n * m + i] = 0.0
    for r in range(m):
        for s in range(m):
            pw[r * m + s] = phib[r * m + s]
    for j in range(n):
        if j > 0:
            for r in range(m):
                for s in range(m):
                    acc = 0.0
                    for a in range(m):
                        acc += phib[r * m + a] * pw[a * m + s]
                    tm[r * m + s] = acc
            for r in range(m * m):
                pw[r] = tm[r]
        for i in range(j + 1):
            for s in range(m):
                acc = 0.0
                for r in range(m):
                    if j < n - 1:
                        acc += ud[(j - i) * m + r] * pw[r * m + s]
                    else:
                        acc += vd[(j - i) * m + r] * pw[r * m + s]
                gmap[(p * n + i) * m + s] += acc


def mpc_hessian(p: int, m: int, n: int, b: int, phi: list[float], gam: list[float],
                qw: list[float], pn: list[float], rw: list[float], phib: list[float],
                gamb: list[float], tv: list[float], tm: list[float], pw: list[float],
                sd: list[float], ud: list[float], vd: list[float], hmat: list[float],
                gmap: list[float]) -> None:
    """The condensed programme of table point ``p`` (:func:`antisway.control.mpc.condensed`):
    its Hessian into ``hmat`` (n n) and the linear term's map into ``gmap``'s rows of ``p``.

    Parameters
    ----------
    p, m, n, b : int
        Table point, states, blocks, samples per block.
    phi, gam : list of float, shapes (P m m,), (P m,)
        The sampled model per table point.
    qw, pn : list of float, shape (P m m,)
        The blocked state weight (``b Q``) and the terminal weight per table point.
    rw : list of float, shape (P,)
        The blocked input weight (``b R``).
    phib, tm, pw : list of float, shape (m m,)
        Scratch: the blocked transition, a product, its powers.
    gamb, tv : list of float, shape (m,)
        Scratch.
    sd, ud, vd : list of float, shape (n m,)
        Scratch: the blocked input's response after d blocks, and it weighted.
    hmat : list of float, shape (n n,)
    gmap : list of float, shape (P n m,)
    """
    _blocked_model(p, m, b, phi, gam, phib, gamb, tv, tm)
    _block_responses(p, m, n, qw, pn, phib, gamb, sd, ud, vd)
    _hessian(p, n, m, rw, sd, ud, vd, hmat)
    _gradient_map(p, n, m, phib, ud, vd, pw, tm, gmap)


def mpc_inverse(p: int, n: int, sigma: float, rho: float, c: float, hmat: list[float],
                lmat: list[float], col: list[float], minv: list[float]) -> bool:
    """The inverse of ``H + sigma I + rho A'A`` (``A`` the programme's constraints, blocks
    of ``c`` s) into ``minv``'s rows of table point ``p``, by Cholesky's factor; False where
    the matrix is not positive definite (nothing written then).

    Parameters
    ----------
    p, n : int
    sigma, rho, c : float
    hmat : list of float, shape (n n,)
        From :func:`mpc_hessian`.
    lmat : list of float, shape (n n,)
        Scratch: the factor.
    col : list of float, shape (n,)
        Scratch.
    minv : list of float, shape (P n n,)

    Returns
    -------
    bool
    """
    # A'A = I + c^2 L'L, and (L'L)[i, k] = n - max(i, k) for L the running sums
    for i in range(n):
        for k in range(i + 1):
            v = hmat[i * n + k] + ((rho * c) * c) * float(n - i)
            if i == k:
                v += sigma + rho
            for a in range(k):
                v -= lmat[i * n + a] * lmat[k * n + a]
            if i == k:
                if not (v > 0.0):
                    return False
                lmat[i * n + i] = sqrt(v)
            else:
                lmat[i * n + k] = v / lmat[k * n + k]
    base = p * n * n
    for j in range(n):
        for i in range(n):  # L y = e_j
            v = 0.0
            if i == j:
                v = 1.0
            for a in range(i):
                v -= lmat[i * n + a] * col[a]
            col[i] = v / lmat[i * n + i]
        for ii in range(n):  # L' x = y, from the last row
            i = (n - 1) - ii
            v = col[i]
            for a in range(i + 1, n):
                v -= lmat[a * n + i] * minv[base + a * n + j]
            minv[base + i * n + j] = v / lmat[i * n + i]
    return True


def _admm_start(pt: int, m: int, n: int, gmap: list[float], err: list[float],
                q: list[float], x: list[float], z: list[float], y: list[float]) -> None:
    """The programme's linear term ``q = G err`` at table point ``pt``, and the iterates
    ``x``, ``z`` and ``y`` at 0."""
    for j in range(n):
        s = 0.0
        for a in range(m):
            s += gmap[(pt * n + j) * m + a] * err[a]
        q[j] = s
        x[j] = 0.0
        z[j] = 0.0
        z[n + j] = 0.0
        y[j] = 0.0
        y[n + j] = 0.0


def _admm_iteration(n: int, c: float, sigma: float, alpha: float, rho_p: float, a_lo: float,
                    a_max: float, v_lo: float, v_hi: float, pt: int, minv: list[float],
                    q: list[float], rhs: list[float], x: list[float], xt: list[float],
                    z: list[float], y: list[float]) -> None:
    """One ADMM iteration: the linear system by its stored inverse, then the relaxed
    projection of the rates onto ``[a_lo, a_max]`` and of the set-points onto
    ``[v_lo, v_hi]``, and the multipliers' step."""
    # the right-hand side sigma x - q + A'(rho z - y), A' summing the set-point rows
    # from the last block back
    tail = 0.0
    for jj in range(n):
        jr = (n - 1) - jj
        tail += (rho_p * z[n + jr]) - y[n + jr]
        rhs[jr] = (((sigma * x[jr]) - q[jr]) + ((rho_p * z[jr]) - y[jr])) + (c * tail)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += minv[(pt * n + i) * n + j] * rhs[j]
        xt[i] = s
    run = 0.0
    for j in range(n):
        run += xt[j]
        relaxed = (alpha * xt[j]) + ((1.0 - alpha) * z[j])
        zn = relaxed + (y[j] / rho_p)
        if zn < a_lo:
            zn = a_lo
        if zn > a_max:
            zn = a_max
        y[j] += rho_p * (relaxed - zn)
        z[j] = zn
        relaxed = (alpha * (c * run)) + ((1.0 - alpha) * z[n + j])
        zn = relaxed + (y[n + j] / rho_p)
        if zn < v_lo:
            zn = v_lo
        if zn > v_hi:
            zn = v_hi
        y[n + j] += rho_p * (relaxed - zn)
        z[n + j] = zn
        x[j] = (alpha * xt[j]) + ((1.0 - alpha) * x[j])


def _admm_usable(n: int, c: float, a_max: float, v_lo: float, v_hi: float, residual: float,
                 x: list[float]) -> bool:
    """Whether the answer ``x`` is finite and keeps the rates and set-points within their
    bounds to ``residual`` of ``a_max``."""
    worst = 0.0
    run = 0.0
    usable = True
    for j in range(n):
        if not (x[j] >= -1.7976931348623157e308 and x[j] <= 1.7976931348623157e308):
            usable = False
        run += x[j]
        over = abs(x[j]) - a_max
        if over > worst:
            worst = over
        if (c * run) - v_hi > worst:
            worst = (c * run) - v_hi
        if v_lo - (c * run) > worst:
            worst = v_lo - (c * run)
    if worst > residual * a_max:
        usable = False
    return usable


def mpc_rate(p: int, err: list[float], r: float, v_max: float, a_max: float, lqr: float,
             points: int, m: int, n: int, c: float, iterations: int, sigma: float,
             alpha: float, residual: float, minv: list[float], gmap: list[float],
             rho: list[float], q: list[float], rhs: list[float], x: list[float],
             xt: list[float], z: list[float], y: list[float], fallback: list[int]) -> float:
    """The MPC's ramp rate at table point ``p``, m/s^2, within ``a_max``.

    Parameters
    ----------
    p : int
        Table point (clamped to ``[0, points - 1]``).
    err : list of float, shape (m,)
        The regulated error.
    r, v_max, a_max, lqr : float
        The set-point now (m/s), the limits in force (m/s, m/s^2), and the LQR's rate
        (m/s^2, the fallback).
    points, m, n : int
        Table points, states, blocks.
    c : float
        A block's length, s.
    iterations : int
        ADMM iterations.
    sigma, alpha, residual : float
        :data:`ADMM`'s proximal term, relaxation and residual fraction.
    minv : list of float, shape (points * n * n,)
        Per table point, the inverse of ``H + sigma I + rho A'A``, row-major.
    gmap : list of float, shape (points * n * m,)
        Per table point, the linear term's map (``q = G err``).
    rho : list of float, shape (points,)
        Per table point, the step.
    q, rhs, x, xt : list of float, shape (n,)
        Scratch.
    z, y : list of float, shape (2 n,)
        Scratch: the constraint rows' copy and multipliers.
    fallback : list of int, shape (1,)
        Set to 1 when the answer is the LQR's, else 0.

    Returns
    -------
    float
    """
    pt = p
    if pt < 0:
        pt = 0
    if pt > points - 1:
        pt = points - 1
    rho_p = rho[pt]
    a_lo = -a_max
    v_lo = (-v_max) - r
    v_hi = v_max - r
    if v_lo > v_hi:
        v_lo = v_hi  # a set-point beyond a limit already: the bound kept feasible
    _admm_start(pt, m, n, gmap, err, q, x, z, y)
    for k in range(iterations):
        _admm_iteration(n, c, sigma, alpha, rho_p, a_lo, a_max, v_lo, v_hi, pt, minv, q, rhs,
                        x, xt, z, y)
    usable = _admm_usable(n, c, a_max, v_lo, v_hi, residual, x)
    out = lqr
    fallback[0] = 1
    if usable:
        out = x[0]
        fallback[0] = 0
    if out < a_lo:
        out = a_lo
    if out > a_max:
        out = a_max
    return out
