"""The MPC's programme solved in a fixed number of ADMM iterations, in fixed memory.

The drive's MPC (:class:`~antisway.control.runtime_laws.MpcLaw`) solves, every
``replan`` samples, the condensed programme of :mod:`antisway.control.mpc` at the table
point nearest the rope::

    minimise 1/2 u'Hu + q'u   subject to   l <= A u <= h,   A = [I; c L]

(``u`` the blocks' ramp-rate deviations, ``L`` lower-triangular ones, ``c`` the block's
length in s). :func:`~antisway.control.mpc_kernels.mpc_rate` runs the alternating-direction method of multipliers of
OSQP (Stellato et al. 2020) with everything that makes OSQP's solve data-dependent fixed
at design time: the step ``rho`` per table point, the relaxation, a cold start and
exactly :data:`ADMM` ``["iterations"]`` iterations. The linear system of each iteration
has a matrix that depends on the table point only, so its inverse is worked out once
(:func:`admm_tables`, through the kernels :func:`~antisway.control.mpc_kernels.mpc_hessian`
and :func:`~antisway.control.mpc_kernels.mpc_inverse`, which the PLC runs at start-up),
and an iteration is one dense product and a few passes over
the rows: a PLC runs it as well as C does, in a time that depends on nothing but the
sizes (:func:`flops_per_solve`).

Why this and not OSQP's generated solver: OSQP adapts its step to the iterates and stops
on a tolerance, so the work of a solve varies and its code (a sparse LDL' factorisation
and its update) has no Structured Text form. Why ADMM and not a dual fast gradient
method: the programme's constraints are a box on ``u`` *and* on its running sums, so a
projection onto them is itself a programme, and the dual method's certified iteration
bound for this conditioning (the Hessian's eigenvalues span about 4 000 to one) runs to
thousands of iterations; ADMM with the step set from the Hessian's extreme eigenvalues
reaches the first move within 2e-4 m/s^2 of OSQP's tight solution in 150 on the
programmes of gusts and moves over the box (the tests hold it to that); on random states
far harsher than a crane reaches it does not always converge, and says so.

The usable answer is the first block's rate; where the iterations do not reach a point
whose constraints hold to :data:`ADMM` ``["residual"]`` of ``a_max`` (the programme is
infeasible: a set-point beyond a lowered ``v_max`` by more than one block can take back)
or the iterate is not finite, the law falls back to the LQR's rate, clipped, and says so.

The kernels of :mod:`antisway.control.mpc_kernels` are written in the subset of
:mod:`antisway.export.one_source`: the exported C and Structured Text are printed from
them, and Python runs them as they read (the reference) or compiled by numba
(:func:`~antisway.control.compiled_kernels.compiled`).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .compiled_kernels import compiled
from .feedback_design import ControlDesign
from .mpc import HORIZON, terminal_weight
from .mpc_kernels import mpc_hessian, mpc_inverse, mpc_rate, nearest_point

__all__ = ["ADMM", "AdmmTables", "admm_tables", "flops_per_solve", "rate_of", "point_of"]

#: The solver's fixed settings: iterations per solve; the step, as a fraction of the
#: geometric mean of the Hessian's extreme eigenvalues (measured best over the shift's
#: programmes: 0.3 and 1.0 leave 7 and 60 times the error of 0.5 after 150 iterations);
#: the proximal term; the relaxation; and the largest constraint residual, as a fraction
#: of ``a_max``, of a usable answer.
ADMM = {"iterations": 150, "rho_scale": 0.5, "sigma": 1e-6, "alpha": 1.6, "residual": 0.025}

class AdmmTables:
    """What :func:`~antisway.control.mpc_kernels.mpc_rate` reads for one design, built by
    the kernels from the model's tables (as the PLC builds them at start-up).

    Parameters
    ----------
    design : ControlDesign

    Attributes
    ----------
    M : ndarray, shape (P n n,)
        Each table point's inverse of the iteration's matrix.
    G : ndarray, shape (P n m,)
        Each table point's linear term's map.
    rho : ndarray, shape (P,)
        Each table point's step.
    phi, gam, qw, pn, rw : ndarray
        The model's tables the kernels build them from (flat, as
        :func:`~antisway.control.mpc_kernels.mpc_hessian` takes them).
    points, m, n, block : int
    c : float
        A block's length, s.
    """

    def __init__(self, design: ControlDesign):
        d = design
        block, n, m = HORIZON["block"], HORIZON["blocks"], d.n_states
        P = d.ropes.size
        flat = lambda a: np.ascontiguousarray(np.asarray(a, float).ravel())  # noqa: E731
        self.phi, self.gam = flat(d.Phi[:, :m, :m]), flat(d.Gamma[:, :m])
        self.qw = flat(np.asarray(d.Q)[:, :m, :m] * block)
        self.pn = flat([terminal_weight(d, p, block) for p in range(P)])
        self.rw = flat(np.full(P, d.R * block))
        self.points, self.n, self.m, self.block = P, n, m, block
        self.c = block * d.dt
        self.M, self.G, self.rho = np.zeros(P * n * n), np.zeros(P * n * m), np.zeros(P)
        hessian, inverse = compiled(mpc_hessian), compiled(mpc_inverse)
        work = self.setup_scratch()
        for p in range(P):
            hessian(p, m, n, block, self.phi, self.gam, self.qw, self.pn, self.rw, *work[:8],
                    work[8], self.G)
            ev = np.linalg.eigvalsh(work[8].reshape(n, n))
            self.rho[p] = ADMM["rho_scale"] * float(np.sqrt(ev[0] * ev[-1]))
            if not inverse(p, n, ADMM["sigma"], float(self.rho[p]), self.c, work[8], work[9],
                           work[10], self.M):
                raise ValueError(f"the MPC's programme at rope {d.ropes[p]:g} m is not convex")

    def setup_scratch(self) -> list:
        """The scratch arrays of :func:`~antisway.control.mpc_kernels.mpc_hessian` (phib,
        gamb, tv, tm, pw, sd, ud, vd, hmat) and of
        :func:`~antisway.control.mpc_kernels.mpc_inverse` (lmat, col), in that order."""
        m, n = self.m, self.n
        return [np.zeros(m * m), np.zeros(m), np.zeros(m), np.zeros(m * m), np.zeros(m * m),
                np.zeros(n * m), np.zeros(n * m), np.zeros(n * m), np.zeros(n * n),
                np.zeros(n * n), np.zeros(n)]

    def scratch(self) -> dict:
        """Fresh scratch arrays for one solve (fixed memory: sized by the tables alone)."""
        n = self.n
        return {"q": np.zeros(n), "rhs": np.zeros(n), "x": np.zeros(n), "xt": np.zeros(n),
                "z": np.zeros(2 * n), "y": np.zeros(2 * n), "fallback": np.zeros(1, np.int64)}


@lru_cache(maxsize=16)
def admm_tables(design: ControlDesign) -> AdmmTables:
    """:class:`AdmmTables` of ``design``, worked out once per design."""
    return AdmmTables(design)


def point_of(design: ControlDesign, rope: float) -> int:
    """The programme's table point at a rope length
    (:func:`~antisway.control.mpc_kernels.nearest_point`).

    Parameters
    ----------
    design : ControlDesign
    rope : float
        m.

    Returns
    -------
    int
    """
    ropes = np.ascontiguousarray(design.ropes, float)
    return nearest_point(float(rope), ropes, int(ropes.size))


def rate_of(tables: AdmmTables, p: int, err, r: float, v_max: float, a_max: float, lqr: float,
            scratch: dict, fast: bool = True) -> tuple:
    """:func:`~antisway.control.mpc_kernels.mpc_rate` on ``tables``.

    Parameters
    ----------
    tables : AdmmTables
    p : int
        Table point.
    err : ndarray, shape (m,)
    r, v_max, a_max, lqr : float
    scratch : dict
        From :meth:`AdmmTables.scratch`.
    fast : bool
        numba's compiled kernel, or the Python function as it reads.

    Returns
    -------
    rate : float
        m/s^2.
    fallback : bool
    """
    fn = compiled(mpc_rate) if fast else mpc_rate
    s = scratch
    rate = fn(int(p), np.ascontiguousarray(err, float), float(r), float(v_max), float(a_max),
              float(lqr), tables.points, tables.m, tables.n, tables.c, ADMM["iterations"],
              ADMM["sigma"], ADMM["alpha"], ADMM["residual"], tables.M, tables.G, tables.rho,
              s["q"], s["rhs"], s["x"], s["xt"], s["z"], s["y"], s["fallback"])
    return float(rate), bool(s["fallback"][0])


def flops_per_solve(m: int, n: int, iterations: int) -> int:
    """Floating-point operations of one :func:`~antisway.control.mpc_kernels.mpc_rate` (additions, multiplications,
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
