"""The MPC's programme solved in a fixed number of ADMM iterations, in fixed memory.

The drive's MPC (:class:`~antisway.control.runtime_laws.MpcLaw`) solves, every
``replan`` samples, the condensed programme of :mod:`antisway.control.mpc` at the table
point nearest the rope::

    minimise 1/2 u'Hu + q'u   subject to   l <= A u <= h,   A = [I; c L]

(``u`` the blocks' ramp-rate deviations, ``L`` lower-triangular ones, ``c`` the block's
length in s). :func:`mpc_rate` runs the alternating-direction method of multipliers of
OSQP (Stellato et al. 2020) with everything that makes OSQP's solve data-dependent fixed
at design time: the step ``rho`` per table point, the relaxation, a cold start and
exactly :data:`ADMM` ``["iterations"]`` iterations. The linear system of each iteration
has a matrix that depends on the table point only, so its inverse is worked out here,
once (:func:`admm_tables`), and an iteration is one dense product and a few passes over
the rows: a PLC runs it as well as C does, in a time that depends on nothing but the
sizes (:func:`flops_per_solve`).

Why this and not OSQP's generated solver: OSQP adapts its step to the iterates and stops
on a tolerance, so the work of a solve varies and its code (a sparse LDL' factorisation
and its update) has no Structured Text form. Why ADMM and not a dual fast gradient
method: the programme's constraints are a box on ``u`` *and* on its running sums, so a
projection onto them is itself a programme, and the dual method's certified iteration
bound for this conditioning (the Hessian's eigenvalues span about 4 000 to one) runs to
thousands of iterations; ADMM with the step set from the Hessian's extreme eigenvalues
reaches the first move within 1e-4 m/s^2 of OSQP's tight solution in 150 (the tests
hold it to that on the shift's programmes and on random states over the box).

The usable answer is the first block's rate; where the iterations do not reach a point
whose constraints hold to :data:`ADMM` ``["residual"]`` of ``a_max`` (the programme is
infeasible: a set-point beyond a lowered ``v_max`` by more than one block can take back)
or the iterate is not finite, the law falls back to the LQR's rate, clipped, and says so.

:func:`mpc_rate` is written in the subset of :mod:`antisway.export.one_source`: the
exported C and Structured Text are printed from this function, and Python runs it as it
reads (the reference) or compiled by numba (:func:`compiled_mpc_rate`).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .feedback_design import ControlDesign
from .mpc import HORIZON, constraint_matrix, programmes

__all__ = ["ADMM", "AdmmTables", "admm_tables", "mpc_rate", "compiled_mpc_rate",
           "flops_per_solve", "rate_of"]

#: The solver's fixed settings: iterations per solve; the step, as a fraction of the
#: geometric mean of the Hessian's extreme eigenvalues (measured best over the shift's
#: programmes: 0.3 and 1.0 leave 7 and 60 times the error of 0.5 after 150 iterations);
#: the proximal term; the relaxation; and the largest constraint residual, as a fraction
#: of ``a_max``, of a usable answer.
ADMM = {"iterations": 150, "rho_scale": 0.5, "sigma": 1e-6, "alpha": 1.6, "residual": 0.025}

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
    for k in range(iterations):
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
    # the constraints at the answer: the rates and the set-points within their bounds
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


class AdmmTables:
    """What :func:`mpc_rate` reads for one design, worked out once.

    Parameters
    ----------
    design : ControlDesign

    Attributes
    ----------
    M : ndarray, shape (P * n * n,)
    G : ndarray, shape (P * n * m,)
    rho : ndarray, shape (P,)
    points, m, n : int
    c : float
        A block's length, s.
    """

    def __init__(self, design: ControlDesign):
        block, blocks = HORIZON["block"], HORIZON["blocks"]
        A = constraint_matrix(blocks, block, design.dt)
        Ms, Gs, rhos = [], [], []
        for H, G in programmes(design, block, blocks):
            ev = np.linalg.eigvalsh(H)
            rho = ADMM["rho_scale"] * float(np.sqrt(ev[0] * ev[-1]))
            K = H + ADMM["sigma"] * np.eye(blocks) + rho * (A.T @ A)
            Ms.append(np.linalg.inv(0.5 * (K + K.T)))
            Gs.append(G)
            rhos.append(rho)
        self.M = np.ascontiguousarray(np.array(Ms).ravel())
        self.G = np.ascontiguousarray(np.array(Gs).ravel())
        self.rho = np.array(rhos)
        self.points, self.n, self.m = len(rhos), blocks, design.n_states
        self.c = block * design.dt

    def scratch(self) -> dict:
        """Fresh scratch arrays for one solve (fixed memory: sized by the tables alone)."""
        n = self.n
        return {"q": np.zeros(n), "rhs": np.zeros(n), "x": np.zeros(n), "xt": np.zeros(n),
                "z": np.zeros(2 * n), "y": np.zeros(2 * n), "fallback": np.zeros(1, np.int64)}


@lru_cache(maxsize=16)
def admm_tables(design: ControlDesign) -> AdmmTables:
    """:class:`AdmmTables` of ``design``, worked out once per design."""
    return AdmmTables(design)


@lru_cache(maxsize=1)
def compiled_mpc_rate():
    """:func:`mpc_rate` compiled by numba (the same function, the same arithmetic)."""
    import numba  # numba: the kernel's compiled path

    return numba.njit(cache=True)(mpc_rate)


def rate_of(tables: AdmmTables, p: int, err, r: float, v_max: float, a_max: float, lqr: float,
            scratch: dict, compiled: bool = True) -> tuple:
    """:func:`mpc_rate` on ``tables``.

    Parameters
    ----------
    tables : AdmmTables
    p : int
        Table point.
    err : ndarray, shape (m,)
    r, v_max, a_max, lqr : float
    scratch : dict
        From :meth:`AdmmTables.scratch`.
    compiled : bool
        numba's compiled kernel, or the Python function as it reads.

    Returns
    -------
    rate : float
        m/s^2.
    fallback : bool
    """
    fn = compiled_mpc_rate() if compiled else mpc_rate
    s = scratch
    rate = fn(int(p), np.ascontiguousarray(err, float), float(r), float(v_max), float(a_max),
              float(lqr), tables.points, tables.m, tables.n, tables.c, ADMM["iterations"],
              ADMM["sigma"], ADMM["alpha"], ADMM["residual"], tables.M, tables.G, tables.rho,
              s["q"], s["rhs"], s["x"], s["xt"], s["z"], s["y"], s["fallback"])
    return float(rate), bool(s["fallback"][0])


def flops_per_solve(m: int, n: int, iterations: int) -> int:
    """Floating-point operations of one :func:`mpc_rate` (additions, multiplications,
    divisions and comparisons of doubles, as written).

    Parameters
    ----------
    m, n : int
        States and blocks.
    iterations : int

    Returns
    -------
    int
    """
    setup = 5 + 2 * n * m  # the bounds, then q = G err
    # per block and iteration: the right-hand side 10, its row of the product 2 n, the
    # two constraint rows and the relaxed x 28
    per_iteration = n * (10 + 2 * n + 28)
    check = 16 * n + 4  # the residual, every branch taken; then the clip
    return setup + iterations * per_iteration + check
