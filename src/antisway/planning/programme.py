"""The linear programmes of a planned move (:func:`antisway.planning.plan.plan_move`).

The residual maps (fixed rope, closed form per block; hoisting, from the linear
time-varying model), the programme of one block count (sparse: the speeds tied to the
accelerations by one recursion per block edge), its solution by HiGHS, the ramp of a long
move's cruise plan, and the successive programmes on the nonlinear chain. The method is
described in :mod:`antisway.planning.plan`.
"""
from __future__ import annotations

import copy

import numpy as np

from ..motion import AccelCommand, SCurveMove
from .sensitivity import adjoint_columns, modal_functionals, nonlinear_residual_map

__all__ = ["modal_gains", "fixed_rope_map", "SwingBound", "chain_substeps", "hoisting_map", "programme",
           "n_variables", "solve_move", "SLP_ITERATIONS", "refine_on_chain", "chain_map",
           "solve_ramp", "cruise_move", "solve_lp", "SIMPLEX_TIME_LIMIT", "IPM_TIME_LIMIT"]


def modal_gains(box):
    """Frequencies and the payload angle's gain of each mode of a batch of cranes.

    Parameters
    ----------
    box : PendulumChain
        Batch ``(P,)``.

    Returns
    -------
    om : ndarray, shape (P, M)
        Natural frequencies, rad/s.
    gain : ndarray, shape (P, M)
        theta3's amplitude per unit integral of the trolley's acceleration,
        ``abs(c beta) / omega`` (``beta`` the modal input gain, ``c`` theta3's modal weight),
        rad per m/s.
    """
    om = box.natural_frequencies()
    V = box.mode_shapes()
    beta = np.linalg.solve(V, box.input_vector()[..., None])[..., 0]
    zeros = [np.zeros(box.shape)] * box.n_links
    _, grad = box.payload_angle(*zeros, gradient=True)
    g = np.stack(grad, axis=-1)  # (P, n)
    c = np.einsum("pn,pnm->pm", g, V)
    return om, np.abs(c * beta) / om


def fixed_rope_map(box, h, ramps=False):
    """Residual map of a fixed rope, in closed form.

    The mode amplitudes a move leaves are ``|W x|``, and theta3 rad per unit of each is
    ``kappa``. A damped mode (ratio ``zeta``) decays from each block to the move's end ``T
    = N h``, where the swing it leaves is largest: block j's phasor is ``int exp(-(sigma +
    i omega_d) (T - tau)) d tau`` over the block (``sigma = zeta omega``); undamped, that
    is ``h sinc(omega h / 2) exp(-i omega (t_j + h / 2))`` up to a phase common to all
    blocks. With ``ramps`` the input is linear between the edges: edge k's hat function
    weighs ``int (1 - |u| / h) exp(s u) du = (2 cosh(s h) - 2) / (s^2 h)`` around it,
    ``h sinc^2(omega h / 2)`` undamped.

    Parameters
    ----------
    box : PendulumChain
        The cranes of the box, batch ``(P,)``.
    h : float
        Block length, s.
    ramps : bool
        The variables are the accelerations at the inner block edges (a jerk limit).

    Returns
    -------
    residual_map : callable
        ``N -> (W (P M, n) complex, kappa (P M,))``, ``n = N`` blocks or ``N - 1`` edges.
    PM_shape : (int, int)
        Cranes and modes.
    """
    om, kappa = modal_gains(box)
    w = om.reshape(-1)[:, None]
    zeta = box.damping_ratios().reshape(-1)[:, None]
    damped = bool(np.any(zeta > 0))
    s = zeta * w + 1j * w * np.sqrt(1.0 - np.minimum(zeta, 0.99) ** 2)  # sigma + i omega_d

    def residual_map(N):
        T = N * h
        if ramps:
            t = h * np.arange(1, N)
            if damped:
                return (np.exp(-s * (T - t[None, :])) * (2.0 * np.cosh(s * h) - 2.0) / (s * s * h),
                        kappa.reshape(-1))
            return h * np.sinc(w * h / 2 / np.pi) ** 2 * np.exp(-1j * w * t[None, :]), \
                kappa.reshape(-1)
        t = h * np.arange(N)
        if damped:
            return (np.exp(-s * (T - t[None, :] - h)) * (1.0 - np.exp(-s * h)) / s,
                    kappa.reshape(-1))
        return h * np.sinc(w * h / 2 / np.pi) * np.exp(-1j * w * (t[None, :] + h / 2)), \
            kappa.reshape(-1)

    return residual_map, om.shape


class SwingBound:
    """A residual map whose programmes also hold the payload angle during the move.

    ``theta3`` of a linear crane under a block-wise acceleration is linear in the blocks:
    mode m contributes ``c_m beta_m / omega_m int a(tau) sin(omega_m (t - tau)) dtau`` (the
    modal input gain ``beta``, theta3's modal weight ``c``, signed, so the modes add as they
    do on the crane). The programme holds ``|theta3|`` at every block edge and midpoint, on
    every crane given, within ``bound cos(omega h / 4)`` (``omega`` the fastest mode): between
    those samples, half a block apart, a swing exceeds its samples by at most that factor,
    so the bound holds at every instant of the linear model. Damping is left out, which
    only overstates the swing.

    Parameters
    ----------
    residual_map : callable
        The map it wraps (:func:`fixed_rope_map`, piecewise-constant blocks).
    cranes : PendulumChain
        The cranes whose swing is held, batch ``(Q,)``.
    h : float
        Block length, s.
    bound : float
        Largest payload angle allowed during the move, rad.
    """

    def __init__(self, residual_map, cranes, h: float, bound: float):
        self.residual_map = residual_map
        self.h = float(h)
        om = cranes.natural_frequencies()
        self.bound = float(bound) * float(np.cos(min(np.max(om) * self.h / 4.0, np.pi / 4)))
        V = cranes.mode_shapes()
        beta = np.linalg.solve(V, cranes.input_vector()[..., None])[..., 0]
        zeros = [np.zeros(cranes.shape)] * cranes.n_links
        _, grad = cranes.payload_angle(*zeros, gradient=True)
        c = np.einsum("qn,qnm->qm", np.stack(grad, axis=-1), V)
        self.om = om.reshape(-1, om.shape[-1])
        self.gain = (c * beta / om).reshape(self.om.shape)

    def __call__(self, N):
        return self.residual_map(N)

    def around(self, residual_map) -> "SwingBound":
        """The same bound on another residual map (the chain's, in successive programmes).

        Parameters
        ----------
        residual_map : callable

        Returns
        -------
        SwingBound
        """
        other = copy.copy(self)
        other.residual_map = residual_map
        return other

    def swing(self, N):
        """The rows of theta3 at the sampled times over the N block accelerations.

        Parameters
        ----------
        N : int
            Blocks.

        Returns
        -------
        S : ndarray, shape (Q 2 N, N)
            rad per m/s^2.
        bound : float
            rad.
        """
        h = self.h
        t = np.sort(np.concatenate([h * np.arange(1, N + 1), h * (np.arange(N) + 0.5)]))
        start = h * np.arange(N)
        end = np.minimum(start[None, :] + h, t[:, None])  # (T, N)
        active = t[:, None] > start[None, :]
        rows = []
        for om, gain in zip(self.om, self.gain):
            w = om[:, None, None]
            part = (np.cos(w * (t[None, :, None] - end[None])) -
                    np.cos(w * (t[None, :, None] - start[None, None, :]))) / w
            rows.append(np.einsum("m,mtn->tn", gain, part) * active)
        return np.concatenate(rows), self.bound


def chain_substeps(h):
    """Integration steps per block of the chain's linearisations, about 0.01 s each.

    Parameters
    ----------
    h : float
        Block length, s.

    Returns
    -------
    int
        At least 1.
    """
    return max(1, int(round(h / 0.01)))


def hoisting_map(box, hoist, h, n_max, ramps=False):
    """Residual map while hoisting, from the linear time-varying model.

    The linearisation about rest, ``x' = A(t) x + B(t) u``, comes from the chain's own
    ``rhs`` by complex-step differentiation along the rope profile. The adjoint
    ``lambda' = -A^T lambda`` is integrated back (RK4, steps of about 0.01 s) from the end
    ``T_f`` (after the hoist and the longest move) for each modal functional of the final
    rope (q_m and q_m'/omega_m, so ``|F_m|`` is the mode's amplitude, constant once the
    rope stops); a block's weight is ``int lambda^T B`` over it (an inner edge's, with
    ``ramps``, the same weighted by its hat function).

    Parameters
    ----------
    box : PendulumChain
        The cranes of the box at the hoist's first rope length, batch ``(P,)``.
    hoist : HoistMove
        The rope's motion.
    h : float
        Block length, s.
    n_max : int
        Most blocks a move may have.
    ramps : bool
        The variables are the accelerations at the inner block edges (a jerk limit).

    Returns
    -------
    residual_map : callable
        ``N -> (W (P M, n) complex, kappa (P M,))`` for ``N <= n_max``.
    PM_shape : (int, int)
        Cranes and modes.
    """
    n = box.n_links
    substeps = chain_substeps(h)
    T_f = max(n_max * h, float(hoist.end_time) + h)
    K = int(np.ceil(T_f / h)) * substeps
    step = T_f / K
    t = step * np.arange(2 * K + 1) / 2  # grid and half points
    rope = tuple(np.asarray(f(t), float)[:, None] for f in (hoist.length, hoist.speed, hoist.accel))
    eye = 1e-30j * np.eye(2 * n)
    states = np.broadcast_to(eye[:, None, None, :], (2 * n, t.size) + box.shape + (2 * n,))
    A = (box.rhs(states, 0.0, rope=rope).imag / 1e-30)  # (2n cols, T, P, 2n rows)
    A = np.moveaxis(A, 0, -1)  # (T, P, rows, cols)
    B = box.rhs(np.zeros(box.shape + (2 * n,), complex), 1e-30j, rope=rope).imag / 1e-30  # (T, P, 2n)
    end = box.scaled(rope[0][-1, 0] / np.asarray(box.rope_length), 1.0)
    _, _, lam, kappa = modal_functionals(end)  # the modes of the final rope
    W = adjoint_columns(np.swapaxes(A, -1, -2), B, lam, step, substeps, ramps)
    n_blocks = K // substeps
    P, M = lam.shape[0], lam.shape[1] // 2

    def residual_map(N):
        if N > n_blocks:
            raise ValueError(f"the hoisting map covers {n_blocks} blocks (asked for {N})")
        return (W[:, 1:N] if ramps else W[:, :N]), kappa

    return residual_map, (P, M)


def programme(N, h, jerk_max, residual_map, PM_shape, tol, n_dirs, *, a_bounds, v_range,
              end_speed, distance=None, offset=None, ramp=False):
    """The constraints of one linear programme of N blocks, sparse.

    The variables are ``[x (n), r (P M), v (N - 1)]``: ``x`` the move's (without a jerk
    limit the N block accelerations, held over each block; with one, the accelerations at
    the N - 1 inner block edges, linear between them and 0 at both ends, so the jerk is
    bounded everywhere), ``r`` the bound of each residual phasor, ``v`` the speed at the
    inner edges, tied to ``x`` by one sparse recursion per edge (a dense cumulative sum
    would make the programme quadratic in N). With a jerk limit the speed is quadratic
    within a block: a quadratic with ``|v''| <= j_max`` sampled every ``h / 2`` peaks at
    most ``j_max h^2 / 32`` above its samples, so the edges and midpoints are held that
    much inside ``v_range``.

    Parameters
    ----------
    N : int
        Blocks.
    h : float
        Block length, s.
    jerk_max : float or None
        Jerk limit, m/s^3.
    residual_map : callable
        ``N -> (W (P M, n) complex, kappa (P M,))``.
    PM_shape : (int, int)
        Cranes P and modes M of the map.
    tol : float
        Residual allowed at every crane, rad.
    n_dirs : int
        Directions of the polygon that bounds each residual phasor.
    a_bounds : list of (float, float)
        Bounds of each ``x``, m/s^2.
    v_range : (float, float)
        The speed's range, m/s.
    end_speed : float
        The speed at the end, m/s.
    distance : float, optional
        The distance at the end, m (None: free).
    offset : ndarray, complex, shape (P M,), optional
        A constant added to the residual phasors (an affine map).
    ramp : bool
        A ramp into a cruise: the last block's midpoint is not held (its acceleration falls
        to 0 without changing sign, so its speed rises to ``end_speed``).

    Returns
    -------
    dict
        ``A_ub, b_ub, A_eq, b_eq, bounds`` for :func:`scipy.optimize.linprog`, ``swing``
        (None, or a :class:`SwingBound`'s rows, dense, and its bound, which
        :func:`solve_lp` adds as they bind); ``n``,
        ``n_r``, ``nv`` (the three groups' sizes) and ``reach`` (n,), the distance per unit
        of each ``x``, m per m/s^2.
    """
    from scipy.sparse import vstack  # scipy.sparse: with the planner

    P, M = PM_shape
    n_r = P * M
    jerk = jerk_max is not None
    n = N - 1 if jerk else N
    nv = N - 1
    margin = jerk_max * h * h / 32 if jerk else 0.0
    lo, hi = v_range[0] + margin * (v_range[0] < 0), v_range[1] - margin
    ub, b_ub = _residual_rows(residual_map, N, n, (P, M), nv, n_dirs, tol, offset)
    edges, eq, b_eq, reach = _speed_rows(N, h, jerk, n, n_r, end_speed, distance)
    swing = getattr(residual_map, "swing", None)
    if swing is not None:  # the payload angle during the move (SwingBound), rows added lazily
        S, bound = swing(N)
        swing = (np.hstack([S, np.zeros((S.shape[0], n_r + nv))]), bound)
    if jerk:
        rows, bounds = _jerk_rows(edges, N, h, n_r, jerk_max, (lo, hi), ramp)
        ub += rows
        b_ub += bounds
    return {"A_ub": vstack(ub).tocsr(), "b_ub": np.concatenate(b_ub),
            "A_eq": vstack(eq).tocsr(), "b_eq": np.concatenate(b_eq),
            "bounds": list(a_bounds) + [(0, None)] * n_r + [(lo, hi)] * nv,
            "n": n, "n_r": n_r, "nv": nv, "reach": reach, "swing": swing}


def _padded(rows, n_after):
    """``rows`` on the move's variables, zero on the ``n_after`` variables after them."""
    from scipy.sparse import csr_matrix, hstack  # scipy.sparse: with the planner

    return hstack([csr_matrix(rows), csr_matrix((rows.shape[0], n_after))])


def _residual_rows(residual_map, N, n, PM_shape, nv, n_dirs, tol, offset):
    """(rows, bounds) that hold every residual phasor inside its polygon of ``n_dirs``
    directions and the phasors' bounds of each crane within ``tol`` rad."""
    from scipy.sparse import coo_matrix, csr_matrix, hstack  # scipy.sparse: with the planner

    P, M = PM_shape
    n_r = P * M
    weight, kappa = residual_map(N)  # residual phasors of each variable, (P M, n)
    phis = np.arange(n_dirs) * 2 * np.pi / n_dirs
    rows = (np.exp(-1j * phis)[:, None, None] * weight[None]).real * kappa[None, :, None]
    A_res = hstack([csr_matrix(rows.reshape(-1, n)),
                    csr_matrix(np.tile(-np.cos(np.pi / n_dirs) * np.eye(n_r), (n_dirs, 1))),
                    csr_matrix((n_dirs * n_r, nv))])
    b_res = np.zeros(A_res.shape[0]) if offset is None else \
        -((np.exp(-1j * phis)[:, None] * offset[None, :]).real * kappa[None, :]).reshape(-1)
    sums = coo_matrix((np.ones(n_r), (np.repeat(np.arange(P), M), np.arange(n_r))), shape=(P, n_r))
    A_sum = hstack([csr_matrix((P, n)), sums, csr_matrix((P, nv))])
    return [A_res, A_sum], [b_res, np.full(P, tol)]


def _speed_rows(N, h, jerk, n, n_r, end_speed, distance):
    """(edges, equality rows, their values, reach): the speed's recursion over the inner
    edges, the end's speed and the distance; ``edges`` (N + 1, n) the acceleration at each
    block edge as a combination of the move's variables, ``reach`` (n,) m per m/s^2."""
    from scipy.sparse import coo_matrix, csr_matrix, hstack  # scipy.sparse: with the planner

    nv, T = N - 1, N * h
    edges = None
    if jerk:
        edges = coo_matrix((np.ones(n), (np.arange(1, N), np.arange(n))), shape=(N + 1, n)).tocsr()
        gain = 0.5 * h * (edges[:-1] + edges[1:])  # speed gained over each block (N, n)
    else:
        gain = h * csr_matrix(np.eye(N)) if N < 2 else \
            coo_matrix((np.full(N, h), (np.arange(N), np.arange(N))), shape=(N, N)).tocsr()
    # v_j - v_{j-1} = gain_{j-1} x for the inner edges j = 1 .. N-1 (v_0 = 0)
    diff = coo_matrix((np.concatenate([np.ones(nv), -np.ones(max(nv - 1, 0))]),
                       (np.concatenate([np.arange(nv), np.arange(1, nv)]),
                        np.concatenate([np.arange(nv), np.arange(max(nv - 1, 0))]))), shape=(nv, nv))
    A_rec = hstack([-gain[:nv], csr_matrix((nv, n_r)), diff])
    # the end: v_{N-1} + gain_{N-1} x = end_speed; the distance: reach x
    last_v = coo_matrix((np.ones(min(nv, 1)), (np.zeros(min(nv, 1), int), np.arange(nv - 1, nv))),
                        shape=(1, nv))
    A_end = hstack([gain[N - 1:N], csr_matrix((1, n_r)), last_v])
    reach = h * (T - h * np.arange(1, N)) if jerk else h * (T - h * np.arange(N) - h / 2)
    eq, b_eq = [A_rec, A_end], [np.zeros(nv), [end_speed]]
    if distance is not None:
        eq.append(_padded(reach[None, :], n_r + nv))
        b_eq.append([distance])
    return edges, eq, b_eq, reach


def _jerk_rows(edges, N, h, n_r, jerk_max, speeds, ramp):
    """(rows, bounds) under a jerk limit: the speed at the block midpoints within
    ``speeds`` (m/s; not the last block's of a ramp) and each block's change of
    acceleration within ``jerk_max h``."""
    from scipy.sparse import coo_matrix, csr_matrix, hstack  # scipy.sparse: with the planner

    nv = N - 1
    lo, hi = speeds
    # block midpoints: v_j + h (3 a_j + a_{j+1}) / 8, with v_0 = 0
    pick = coo_matrix((np.ones(nv), (np.arange(1, N), np.arange(nv))), shape=(N, nv))
    mid = hstack([h * (3 * edges[:-1] + edges[1:]) / 8, csr_matrix((N, n_r)), pick]).tocsr()
    if ramp:
        mid = mid[:-1]
    steps = _padded(edges[1:] - edges[:-1], n_r + nv)
    return ([mid, -mid, steps, -steps],
            [np.full(mid.shape[0], hi), np.full(mid.shape[0], -lo)] + [np.full(N, jerk_max * h)] * 2)


def n_variables(N, jerk_max):
    """The move's variables for N blocks (:func:`programme`).

    Parameters
    ----------
    N : int
        Blocks.
    jerk_max : float or None
        Jerk limit (its variables are the N - 1 inner edges).

    Returns
    -------
    int
    """
    return N - 1 if jerk_max is not None else N


def solve_move(N, h, distance, v_max, a_max, jerk_max, residual_map, PM_shape, tol, n_dirs,
               offset=None, bounds=None):
    """The move's variables of a feasible plan of N blocks, rest to rest.

    Parameters
    ----------
    N : int
        Blocks.
    h : float
        Block length, s.
    distance : float
        Travel, m.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits.
    jerk_max : float or None
        Jerk limit, m/s^3 (None: piecewise-constant acceleration).
    residual_map : callable
        ``N -> (W (P M, n) complex, kappa (P M,))``, from :func:`fixed_rope_map` or
        :func:`hoisting_map`.
    PM_shape : (int, int)
        Cranes P and modes M of the map.
    tol : float
        Residual allowed at every crane, rad.
    n_dirs : int
        Directions of the polygon that bounds each residual phasor.
    offset : ndarray, complex, shape (P M,), optional
        A constant added to the residual phasors (an affine map).
    bounds : (ndarray, ndarray), optional
        ``(lo, hi)``, (n,) each, within ``+-a_max``: a trust region.

    Returns
    -------
    ndarray, shape (n,), or None
        The variables (:func:`programme`), or None when the programme is infeasible.
    """
    n = n_variables(N, jerk_max)
    if N < 2 or n < 1:  # one block cannot start and end at rest and travel
        return None
    box = [(-a_max, a_max)] * n if bounds is None else \
        [(max(-a_max, float(lo)), min(a_max, float(hi))) for lo, hi in zip(*bounds)]
    lp = programme(N, h, jerk_max, residual_map, PM_shape, tol, n_dirs, a_bounds=box,
                   v_range=(-v_max, v_max), end_speed=0.0, distance=distance, offset=offset)
    c = np.concatenate([np.zeros(n), np.full(lp["n_r"], 1.0 / max(tol, 1e-300)),
                        np.zeros(lp["nv"])])  # prefer margin
    res = solve_lp(c, lp)
    return res.x[:n] if res.status == 0 else None


#: Seconds HiGHS's dual simplex gets before the interior-point method takes over, and the
#: interior-point method's own limit. Some long programmes stall the simplex for minutes
#: while the interior-point method solves them in a second.
SIMPLEX_TIME_LIMIT = 10.0
IPM_TIME_LIMIT = 120.0


def solve_lp(c, lp):
    """``linprog`` of a programme (:func:`programme`'s dict) with HiGHS, in bounded time.

    Parameters
    ----------
    c : ndarray, shape (n,)
        Costs.
    lp : dict
        ``A_ub``, ``b_ub``, ``A_eq``, ``b_eq``, ``bounds``, and ``swing``: None, or the
        swing's rows on the variables and their bound (``|rows x| <= bound``).

    Returns
    -------
    scipy.optimize.OptimizeResult
        Status 0 solved, 2 infeasible (3 unbounded).

    Raises
    ------
    ValueError
        Neither method finished within its time limit.
    """
    from scipy.sparse import csr_matrix, vstack  # scipy.sparse: with the planner

    swing = lp.get("swing")
    if swing is None:
        return _linprog(c, lp["A_ub"], lp["b_ub"], lp)
    # the swing's rows, dense and thousands, are added as the solutions break them: the
    # optimum of the rows kept that keeps every row is the optimum of all of them
    rows, bound = swing
    held = np.zeros(rows.shape[0], bool)
    A_ub, b_ub = lp["A_ub"], lp["b_ub"]
    while True:
        res = _linprog(c, A_ub, b_ub, lp)
        if res.status != 0:
            return res
        broken = (np.abs(rows @ res.x) > bound + SWING_SLACK) & ~held
        if not broken.any():
            return res
        held |= broken
        more = rows[broken]
        A_ub = vstack([A_ub, csr_matrix(more), csr_matrix(-more)]).tocsr()
        b_ub = np.concatenate([b_ub, np.full(2 * more.shape[0], bound)])


#: How far a solution's swing may pass the bound before its row is added, rad (below the
#: solver's own feasibility tolerance).
SWING_SLACK = 1e-9


def _linprog(c, A_ub, b_ub, lp):
    """HiGHS' simplex on a programme, its interior-point method if the simplex stalls."""
    from scipy.optimize import linprog  # scipy.optimize: slow to import

    args = dict(A_ub=A_ub, b_ub=b_ub, A_eq=lp["A_eq"], b_eq=lp["b_eq"], bounds=lp["bounds"])
    res = linprog(c, **args, method="highs", options={"time_limit": SIMPLEX_TIME_LIMIT})
    if res.status == 1:  # the simplex stalled: the interior-point method, then crossover
        res = linprog(c, **args, method="highs-ipm", options={"time_limit": IPM_TIME_LIMIT})
    if res.status == 1:
        raise ValueError(f"the planner's linear programme ({c.size} variables) did not finish "
                         f"in {SIMPLEX_TIME_LIMIT + IPM_TIME_LIMIT:g} s: raise plan.block_time "
                         "(fewer blocks) or plan.tolerance_deg")
    return res


#: Successive linear programmes on the nonlinear chain: most iterations per block count.
SLP_ITERATIONS = 10


def refine_on_chain(accel, h, distance, v_max, a_max, jerk_max, check_box, tol, n_dirs,
                    swing=None):
    """Successive linear programmes on the chain linearised along its own trajectory.

    Each iteration takes the mode amplitudes the current blocks leave at the move's end on
    every checked crane, and their gradient (:func:`antisway.planning.sensitivity.
    nonlinear_residual_map`), and solves the planner's programme on that affine map within
    a trust region around the current blocks; the step is kept when the residual it leaves
    on the chain falls, and the region grows, else it shrinks.

    Parameters
    ----------
    accel : ndarray, shape (n,)
        The starting move's variables (:func:`programme`), m/s^2.
    h : float
        Block length, s.
    distance : float
        Travel, m.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits.
    jerk_max : float or None
        Jerk limit, m/s^3.
    check_box : PendulumChain
        The checked cranes, batch ``(P,)``.
    tol : float
        Residual allowed at every checked crane, rad.
    n_dirs : int
        Directions of the polygon that bounds each residual phasor.
    swing : SwingBound, optional
        The bound on the swing during the move, held in every programme too.

    Returns
    -------
    accel : ndarray or None
        Variables whose residual on the chain is within ``tol`` at every checked crane.
    history : list of float
        The worst residual (rad) at each iterate, the first the starting move's.
    """
    P = check_box.shape[0]
    N = accel.size + (jerk_max is not None)

    def worst(F, kappa):
        return float(np.max((np.abs(F) * kappa).reshape(P, -1).sum(axis=1)))

    F, J, kappa = chain_map(check_box, accel, h, jerk_max)
    history = [worst(F, kappa)]
    pm = (P, F.size // P)
    radius = 0.1 * a_max
    for _ in range(SLP_ITERATIONS):
        if history[-1] <= tol:
            return accel, history
        local = lambda N, J=J, kappa=kappa: (J, kappa)  # noqa: E731 (the map at this iterate)
        trial = solve_move(N, h, distance, v_max, a_max, jerk_max,
                          local if swing is None else swing.around(local), pm, tol, n_dirs,
                          offset=F - J @ accel, bounds=(accel - radius, accel + radius))
        if trial is None:
            radius *= 2.0
            if radius > 2.0 * a_max:
                break
            continue
        F1, J1, kappa1 = chain_map(check_box, trial, h, jerk_max)
        r1 = worst(F1, kappa1)
        if r1 < history[-1]:
            accel, F, J, kappa = trial, F1, J1, kappa1
            history.append(r1)
            radius = min(2.0 * a_max, 1.5 * radius)
        else:
            radius *= 0.5
    return (accel if history[-1] <= tol else None), history


def chain_map(check_box, x, h, jerk_max):
    """The residual on the chain and its gradient, in the plan's variables.

    Parameters
    ----------
    check_box : PendulumChain
        Batch ``(P,)``.
    x : ndarray, shape (n,)
        The variables (:func:`programme`), m/s^2.
    h : float
        Block length, s.
    jerk_max : float or None
        Jerk limit (the variables are then the inner block edges).

    Returns
    -------
    F, J, kappa : ndarray
        As :func:`~antisway.planning.sensitivity.nonlinear_residual_map`, ``J`` (P M, n).
    """
    if jerk_max is None:
        return nonlinear_residual_map(check_box, x, h, chain_substeps(h))
    F, J, kappa = nonlinear_residual_map(check_box, np.concatenate([[0.0], x, [0.0]]), h,
                                         chain_substeps(h), ramps=True)
    return F, J[:, 1:-1], kappa


def solve_ramp(N, h, v_max, a_max, jerk_max, residual_map, PM_shape, tol, n_dirs):
    """The ramp from rest to ``v_max`` in N blocks that covers the most ground while its
    own residual phasors stay within ``tol`` over the box. With a jerk limit the
    acceleration is 0 at both ends, so the ramp runs into the cruise without a step.

    Parameters
    ----------
    N : int
        Blocks.
    h : float
        Block length, s.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits.
    jerk_max : float or None
        Jerk limit, m/s^3.
    residual_map : callable
        ``N -> (W (P M, n) complex, kappa (P M,))``.
    PM_shape : (int, int)
        Cranes P and modes M of the map.
    tol : float
        Residual allowed of the ramp alone, rad.
    n_dirs : int
        Directions of the polygon that bounds each residual phasor.

    Returns
    -------
    (ndarray, float) or None
        The variables (:func:`programme`) and the distance the ramp covers, m; None when
        infeasible.
    """
    n = n_variables(N, jerk_max)
    if N < 2 or n < 1:
        return None
    lp = programme(N, h, jerk_max, residual_map, PM_shape, tol, n_dirs,
                   a_bounds=[(-a_max, a_max)] * n, v_range=(0.0, v_max), end_speed=v_max,
                   ramp=True)
    reach = lp["reach"]  # the ramp's distance per unit of each variable
    c = np.concatenate([-reach / max(v_max * N * h, 1e-300),
                        np.full(lp["n_r"], 1e-6 / max(tol, 1e-300)), np.zeros(lp["nv"])])
    res = solve_lp(c, lp)
    if res.status != 0:
        return None
    a = res.x[:n]
    return a, float(reach @ a)


#: Time a cruising move may give away for fewer blocks in its ramp, s (far below a sample).
_CRUISE_SLACK = 1e-6


def cruise_move(distance, v_max, a_max, jerk_max, rmap, pm, tol, h, dt, n_dirs, n_max):
    """A long move as a ramp to ``v_max``, a cruise and the ramp mirrored in time.

    The mirrored ramp's residual phasors have the moduli of the first ramp's (linear,
    undamped), so whatever the cruise's length the residual is at most twice one ramp's:
    each ramp is held to ``tol / 2``. The ramp's block count is chosen for the shortest
    whole move (ramp time against the ground it covers), so the programmes, and the
    planning time, do not depend on the distance. The cruise is rounded up to whole samples
    and the accelerations scaled (down) to keep the distance exact.

    Parameters
    ----------
    distance : float
        Travel, m.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits.
    jerk_max : float or None
        Jerk limit, m/s^3.
    rmap : callable
        The residual map (:func:`fixed_rope_map`).
    pm : (int, int)
        Its cranes and modes.
    tol : float
        Residual allowed of the whole move, rad.
    h, dt : float
        Block length and sample time, s.
    n_dirs : int
        Directions of the polygon that bounds each residual phasor.
    n_max : int
        Most blocks a ramp may have.

    Returns
    -------
    (AccelCommand, bool) or None
        The move, and whether one block shorter ramps were infeasible; None when the move
        is too short to cruise.
    """
    ramp_time = v_max / a_max if jerk_max is None else SCurveMove.ramp(v_max, a_max, jerk_max)[0]
    n0 = max(2, int(np.ceil(ramp_time / h - 1e-9)))
    if n0 > n_max:  # no ramp to full speed fits the programme
        return None
    results = {}

    def total(N):
        if N not in results:
            got = solve_ramp(N, h, v_max, a_max, jerk_max, rmap, pm, tol / 2, n_dirs)
            results[N] = None if got is None else (got, 2 * N * h + (distance - 2 * got[1]) / v_max)
        return results[N]

    N = n0
    while total(N) is None:  # the first block count that can reach v_max within tolerance
        N = N + max(1, N // 8)
        if N > n_max:
            return None
    first = N
    # A ramp of N blocks followed by one block at v_max is a ramp of N + 1 blocks that covers
    # v_max h more, so the move's time never grows with N: the shortest move is reached at
    # the end of the range, and the search wants the fewest blocks that reach it. The range
    # ends about a period of the slowest mode past the first feasible count.
    hi = min(n_max, first + max(8, first))
    if total(hi) is None:  # not expected (see above); then the best of the range's ends
        hi = first
    goal = total(hi)[1] + _CRUISE_SLACK
    lo = first - 1  # total(lo) is above the goal or infeasible; total(hi) is within it
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if total(mid) is not None and total(mid)[1] <= goal:
            hi = mid
        else:
            lo = mid
    best = hi
    (a, reach), _ = total(best)
    cmd = _mirrored(a, reach, best, h, dt, distance, v_max, jerk_max)
    return None if cmd is None else (cmd, first == best and first > n0)


def _mirrored(a, reach, N, h, dt, distance, v_max, jerk_max):
    """The ramp of ``N`` blocks (its variables ``a``, covering ``reach`` m), a cruise at
    ``v_max`` rounded up to whole samples, and the ramp mirrored in time, scaled (down) to
    cover ``distance`` m exactly (None: too short to cruise)."""
    cruise = (distance - 2 * reach) / v_max
    if cruise < 0:
        return None
    steps = int(np.ceil(cruise / dt - 1e-9))
    cruise_t = steps * dt
    scale = distance / (2 * reach + v_max * cruise_t)
    bp = np.concatenate([h * np.arange(N + 1), N * h + cruise_t + h * np.arange(N + 1)])
    if jerk_max is None:
        accel = np.concatenate([a, [0.0], -a[::-1]]) * scale
        jerk = np.zeros(accel.size)
    else:  # the ramp's edges, linear between, then the same mirrored in time
        up = np.concatenate([[0.0], a, [0.0]]) * scale
        down = -up[::-1]
        accel = np.concatenate([up[:-1], [0.0], down[:-1]])
        jerk = np.concatenate([np.diff(up) / h, [0.0], np.diff(down) / h])
    if cruise_t == 0:
        bp = np.delete(bp, N + 1)
        accel, jerk = np.delete(accel, N), np.delete(jerk, N)
    return AccelCommand(bp, accel, jerk, "planned, cruising")
