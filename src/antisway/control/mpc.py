"""A constrained model-predictive controller on the same observer (OSQP).

Each re-plan solves, for every lane, the quadratic programme of the regulated error
``e = z - z_eq(F)`` over a horizon of ``blocks`` blocks of ``block`` samples, the ramp
rate's deviation ``u_j`` held over each block (move blocking keeps a horizon longer than
the swing's period small)::

    minimise   sum_j e_j' (b Q) e_j + (b R) u_j^2 + e_N' P_N e_N
    subject to e_{j+1} = Phi_b e_j + Gamma_b u_j
               |alpha_ref_j + u_j| <= a_max                   (the ramp rate)
               |r + b dt sum_{i<=j} (alpha_ref_i + u_i)| <= v_max   (the set-point)

with ``P_N`` the Riccati solution of the blocked model (so the tail costs what the LQR
would). The model, weights and observer are those of the LQR (:mod:`antisway.control.feedback_design`); the
limits are met exactly by construction, and the drive's ramp holds them again. Should a
programme fail (infeasible, not converged) the lane falls back to the LQR, clipped, with
the status bit ``mpc_fallback``.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .controller import STATUS, Reference, SwayController
from .feedback_design import ControlDesign, interpolation

__all__ = ["MpcController", "SOLVER_SETTINGS", "HORIZON", "condensed", "programmes", "bounds", "constraint_matrix", "table_point",
           "terminal_weight", "new_solver", "solved"]

#: OSQP's settings for every programme, in Python and in the generated C: a cold start, the
#: step size adapted every 25 iterations (not on a timer), so that a solve depends on its
#: programme alone and the C solver's iterates are the Python one's; and at most 150
#: iterations, so that a solve on the drive takes a bounded time (under 1 ms).
SOLVER_SETTINGS = dict(verbose=False, warm_starting=False, polishing=False, rho=0.1,
                       adaptive_rho=True, adaptive_rho_interval=25, eps_abs=1e-7, eps_rel=1e-7,
                       max_iter=150)
#: Samples per block, blocks in the horizon, and samples between two programmes.
HORIZON = {"block": 20, "blocks": 40, "replan": 5}


def condensed(design: ControlDesign, p: int, block: int, blocks: int):
    """The condensed programme of table point ``p``: its Hessian and the linear term's map.

    Parameters
    ----------
    design : ControlDesign
    p : int
        Table point (rope length ``design.ropes[p]``).
    block, blocks : int
        Samples per block and blocks in the horizon.

    Returns
    -------
    H : ndarray, shape (blocks, blocks)
        Symmetric positive definite.
    G : ndarray, shape (blocks, m)
        The linear term is ``G @ e`` for the regulated error ``e`` (m,).
    """
    d = design
    m, b, N = d.n_states, block, blocks
    Phib, Gamb = _blocked(d, p, b)
    Q = d.Q[p] * b
    R = d.R * b
    PN = terminal_weight(design, p, block)
    Sx = np.empty((N, m, m))
    Su = np.zeros((N, m, N))
    A = np.eye(m)
    for j in range(N):
        A = Phib @ A
        Sx[j] = A
        for i in range(j + 1):
            Su[j, :, i] = np.linalg.matrix_power(Phib, j - i) @ Gamb
    W = np.broadcast_to(Q, (N, m, m)).copy()
    W[-1] = PN
    H = np.einsum("jai,jab,jbk->ik", Su, W, Su) + R * np.eye(N)
    G = np.einsum("jai,jab,jbc->ic", Su, W, Sx)
    return 0.5 * (H + H.T), G


def _blocked(d: ControlDesign, p: int, b: int):
    """The model of table point ``p`` over one block of ``b`` samples, the ramp rate held."""
    m = d.n_states
    Phi, Gam = d.Phi[p, :m, :m], d.Gamma[p, :m]
    return np.linalg.matrix_power(Phi, b), sum(np.linalg.matrix_power(Phi, i) @ Gam for i in range(b))


def terminal_weight(design: ControlDesign, p: int, block: int) -> np.ndarray:
    """The programme's terminal weight at table point ``p``: the Riccati solution of the
    blocked model, so that the tail beyond the horizon costs what the LQR would.

    Returns
    -------
    ndarray, shape (m, m)
    """
    from scipy.linalg import solve_discrete_are  # scipy: its Riccati solver

    Phib, Gamb = _blocked(design, p, block)
    return solve_discrete_are(Phib, Gamb[:, None], design.Q[p] * block,
                              np.array([[design.R * block]]))


def constraint_matrix(blocks: int, block: int, dt: float) -> np.ndarray:
    """The programme's constraints on its variables ``u`` (blocks,): each ramp rate, then
    the set-point's change at each block's end, ``block dt sum_{i<=j} u_i``.

    Returns
    -------
    ndarray, shape (2 blocks, blocks)
    """
    return np.vstack([np.eye(blocks), np.tril(np.ones((blocks, blocks))) * block * dt])


def table_point(ropes: np.ndarray, rope) -> np.ndarray:
    """The table point nearest each rope length (the programme's model): the left point of
    the interval, or the right one past its middle (the C code's rule too).

    Parameters
    ----------
    ropes : ndarray, shape (P,)
        m, increasing.
    rope : array_like, shape (N,)
        m.

    Returns
    -------
    ndarray of int, shape (N,)
        Indices into ``ropes``.
    """
    i, w = interpolation(ropes, rope)
    return i + (w > 0.5)


def bounds(r: float, v_max: float, a_max: float, a_ref: np.ndarray, drift: np.ndarray):
    """The programme's bounds on its rows (:func:`constraint_matrix`): each block's ramp
    rate ``a_ref + u`` within ``a_max``, and the set-point ``r + drift + change`` at each
    block's end within ``v_max`` (a set-point already beyond it: kept feasible).

    Parameters
    ----------
    r : float
        The set-point now, m/s.
    v_max, a_max : float
        Limits, m/s and m/s^2.
    a_ref, drift : ndarray, shape (blocks,)
        The feedforward's ramp rate per block (m/s^2) and the set-point change it makes by
        each block's end (m/s); zeros at rest.

    Returns
    -------
    lo, hi : ndarray, shape (2 blocks,)
    """
    lo = np.concatenate([-a_max - a_ref, -v_max - r - drift])
    hi = np.concatenate([a_max - a_ref, v_max - r - drift])
    return np.minimum(lo, hi), hi


@lru_cache(maxsize=16)
def programmes(design: ControlDesign, block: int, blocks: int) -> tuple:
    """:func:`condensed` at every table point of ``design``, worked out once per design
    (every controller built on it shares them)."""
    return tuple(condensed(design, p, block, blocks) for p in range(design.ropes.size))


def new_solver(H: np.ndarray, A: np.ndarray):
    """An OSQP solver set up on Hessian ``H`` and constraints ``A`` (bounds +-1 until updated),
    with :data:`SOLVER_SETTINGS`."""
    import osqp  # osqp: imported only when an MPC runs
    import scipy.sparse as sparse  # scipy: OSQP takes sparse matrices

    n = H.shape[0]
    s = osqp.OSQP()
    s.setup(P=sparse.triu(sparse.csc_matrix(H), format="csc"), q=np.zeros(n),
            A=sparse.csc_matrix(A), l=-np.ones(A.shape[0]), u=np.ones(A.shape[0]),
            **SOLVER_SETTINGS)
    return s


def solved(result) -> bool:
    """Whether an OSQP result can be used: solved, solved to the loose tolerance, or the
    iterate where the iteration bound stopped it (ADMM's iterates approach the solution,
    and the drive's ramp holds the limits again), all of it finite."""
    from osqp import SolverStatus  # osqp: the result came from it

    ok = (SolverStatus.OSQP_SOLVED, SolverStatus.OSQP_SOLVED_INACCURATE,
          SolverStatus.OSQP_MAX_ITER_REACHED)
    return result.info.status_val in ok and bool(np.all(np.isfinite(result.x)))


class MpcController(SwayController):
    """:class:`SwayController` whose feedback is a constrained MPC (see the module docstring).

    Parameters
    ----------
    design, reference, mode, engage, regulate
        As :class:`SwayController`.
    block : int
        Samples per block of the horizon, >= 1.
    blocks : int
        Blocks in the horizon, in [2, 200].
    replan : int
        Samples between two programmes (the plan's input is held in between), >= 1.
    """

    law = "mpc"

    def __init__(self, design: ControlDesign, reference: Reference, mode: str = "both",
                 engage: str = "after_move", block: int = HORIZON["block"],
                 blocks: int = HORIZON["blocks"], replan: int = HORIZON["replan"],
                 regulate: str = "trolley"):
        super().__init__(design, reference, mode, engage, regulate=regulate)
        for name, v, lo, hi in (("block", block, 1, 1000), ("blocks", blocks, 2, 200),
                                ("replan", replan, 1, 1000)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
                raise ValueError(f"{name} must be an integer in [{lo}, {hi}] (got {v!r})")
        self.block, self.blocks, self.replan = int(block), int(blocks), int(replan)

    def start(self, n_lanes: int, rope) -> None:
        super().start(n_lanes, rope)
        self._solvers = [dict() for _ in range(self.N)]
        self._plan = np.zeros(self.N)
        self._plan_status = np.zeros(self.N, int)

    def _matrices(self, p):
        """Condensed programme of table point ``p``."""
        return programmes(self.design, self.block, self.blocks)[p]

    def _solver(self, lane, p):
        s = self._solvers[lane].get(p)
        if s is None:
            H, _ = self._matrices(p)
            s = new_solver(H, constraint_matrix(self.blocks, self.block, self.design.dt))
            self._solvers[lane][p] = s
        return s

    def _feedback(self, k, err, tab):
        d = self.design
        self.last_status = self._plan_status
        if (k - self.engage_sample) % self.replan != 0:
            return self._plan
        ref = self.reference
        N, b, dt = self.blocks, self.block, d.dt
        samples = np.arange(k, k + N * b)
        sp = ref.at(ref.setpoint, samples)
        prev = np.concatenate([[ref.at(ref.setpoint, k - 1) if k else 0.0], sp[:-1]])
        a_ref = ((sp - prev) / dt).reshape(N, b).mean(axis=1)
        lo_a, hi_a = -d.drive.a_max - a_ref, d.drive.a_max - a_ref  # the first block's clip
        drift = np.cumsum(a_ref) * b * dt
        p_idx = table_point(d.ropes, self.rope)
        lqr = -np.einsum("ni,ni->n", tab["K"], err)
        status = np.zeros(self.N, int)
        u0 = np.empty(self.N)
        for lane in range(self.N):
            p = int(p_idx[lane])
            _, G = self._matrices(p)
            s = self._solver(lane, p)
            r = self.r[lane]
            lo, hi = bounds(r, d.drive.v_max, d.drive.a_max, a_ref, drift)
            s.update(q=G @ err[lane], l=lo, u=hi)
            res = s.solve(raise_error=False)
            if solved(res):
                u0[lane] = np.clip(res.x[0], lo_a[0], hi_a[0])
            else:
                u0[lane] = np.clip(lqr[lane], lo_a[0], hi_a[0])
                status[lane] = STATUS["mpc_fallback"]
        self._plan, self._plan_status = u0, status
        self.last_status = status
        return u0
