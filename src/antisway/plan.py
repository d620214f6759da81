"""The fastest trolley move that ends sway-free over an uncertainty box, within drive limits.

Method. The trolley acceleration is held constant over blocks of ``b`` controller samples
(``h = b dt`` s), ``a_k`` on block k, so what the drive receives at its sample time is
exactly the plan. For a fixed number of blocks N (duration ``T = N h``) every requirement
is linear in ``a``:

* rest to rest at the target: ``sum_k a_k h = 0`` and ``sum_k a_k h (T - t_k - h/2) = D``;
* ``|a_k| <= a_max``; the velocity is piecewise linear, so ``|v| <= v_max`` everywhere
  is ``|h sum_{k<j} a_k| <= v_max`` at the block edges;
* residual swing: after the move, mode m of a crane of the box is a free oscillation of
  complex amplitude ``F_m = sum_k a_k h sinc(w_m h / 2) exp(-i w_m (t_k + h/2))`` times
  ``|c_m beta_m| / w_m`` rad in theta3 (``beta`` the modal input gain, ``c`` theta3's
  modal weight). ``|F_m| <= r_m`` is kept by projections on ``n_dirs`` directions (an
  inscribed polygon, conservative by ``cos(pi / n_dirs)``) and ``sum_m r_m <= tol`` at
  every box point: the linear residual bound of that crane.

Under a jerk limit the variables are the accelerations at the inner block edges instead,
linear between them and 0 at the move's ends, so the jerk is ``(a_{k+1} - a_k) / h``
everywhere and ``|a_{k+1} - a_k| <= j_max h`` bounds it; each edge's hat function has the
phasor ``h sinc^2(w_m h / 2) exp(-i w_m t_k)``, and the speed, now quadratic within a
block, is held to ``v_max - j_max h^2 / 32`` at the edges and the midpoints, which keeps
it within ``v_max`` at every instant.

scipy's HiGHS decides each linear programme; a bisection on N finds the shortest, and
the plan is then simulated on the nonlinear chain at the nominal lengths and every
corner and edge midpoint of the box. Should the nonlinear residual exceed the tolerance
there, the linear design tolerance is tightened and the plan made again.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import metrics
from ._validate import positive
from .motion import AccelCommand, SCurveMove, TrapezoidalMove, shape
from .sensitivity import input_columns, nonlinear_residual_map
from .shapers import FAMILIES, design_for_crane, get_family
from .simulate import simulate

__all__ = ["MAX_PLAN_BLOCKS", "CRUISE_BLOCKS", "MAX_PLAN_SAMPLES", "CHECK_POINTS", "INTERIOR_POINTS",
           "interior_points", "cranes_at", "corrected_lengths", "PlannedMove", "rigid_body_time",
           "box_residuals",
           "plan_move", "shaped_at_limits", "matched_vtol", "shaped_moves", "tradeoff"]

#: The box is checked on the nonlinear chain at these (rope, payload) factors x spread.
CHECK_POINTS = tuple((a, b) for a in (-1.0, 0.0, 1.0) for b in (-1.0, 0.0, 1.0))


@dataclass(frozen=True, eq=False)
class PlannedMove:
    """A planned rest-to-rest trolley move.

    Parameters
    ----------
    time, accel, velocity, position : ndarray, shape (n_samples,)
        The trajectory at the controller's sample time from 0 to ``duration``: s, m/s^2,
        m/s, m.
    duration : float
        Move time, s.
    block_time : float
        Length of the blocks of constant acceleration, s.
    command : AccelCommand
        The same move, exact.
    rigid_body_time : float
        The minimum without sway constraints, s: bang-coast-bang, or the fastest S-curve
        under a jerk limit.
    residuals : ndarray, shape (n_checks,)
        Nonlinear residual swing at each of ``check_factors``, rad.
    check_factors : ndarray, shape (n_checks, 2)
        (rope, payload) length factors of the checked plants.
    tolerance, design_tolerance : float
        The residual allowed, and the one the linear programme was held to, rad.
    shorter_infeasible : bool
        The programme one block shorter was infeasible (the duration is minimal to one
        block).
    chain_iterations : tuple of tuple of float
        Where the linear model's plan failed on the chain: the worst residual (rad) of each
        successive linear programme on the chain, one tuple per block count tried (empty
        when the linear plan held).
    jerk_max : float or None
        The jerk limit the move keeps at every instant, m/s^3 (None: piecewise-constant
        acceleration).
    """

    time: np.ndarray
    accel: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    duration: float
    block_time: float
    command: AccelCommand
    rigid_body_time: float
    residuals: np.ndarray
    check_factors: np.ndarray
    tolerance: float
    design_tolerance: float
    shorter_infeasible: bool
    chain_iterations: tuple = ()
    jerk_max: float | None = None

    @property
    def worst_residual(self) -> float:
        return float(np.max(self.residuals))

    def to_dict(self) -> dict:
        return {"duration_s": self.duration, "rigid_body_time_s": self.rigid_body_time,
                "over_rigid_body_pct": 100 * (self.duration / self.rigid_body_time - 1),
                "block_time_s": self.block_time, "jerk_max_m_s3": self.jerk_max,
                "tolerance_deg": float(np.degrees(self.tolerance)),
                "worst_residual_deg": float(np.degrees(self.worst_residual)),
                "design_tolerance_deg": float(np.degrees(self.design_tolerance)),
                "shorter_by_one_block_infeasible": self.shorter_infeasible,
                "chain_iterations_deg": [[float(np.degrees(r)) for r in it]
                                         for it in self.chain_iterations],
                "time_s": self.time.tolist(), "accel": self.accel.tolist(),
                "velocity": self.velocity.tolist(), "position": self.position.tolist()}


def rigid_body_time(distance: float, v_max: float, a_max: float) -> float:
    """The minimum time of a move without sway constraints (bang-coast-bang).

    Parameters
    ----------
    distance : float
        m, > 0.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits, > 0.

    Returns
    -------
    float
        s.

    Raises
    ------
    ValueError
        A value that is not finite and positive.
    """
    return TrapezoidalMove.from_limits(distance, v_max, a_max).move_time


def _box(crane, spread, points):
    """The cranes of the box (flat) as ``(rope, payload)`` factor pairs and the chain batch."""
    s_rope, s_pay = spread
    f = np.linspace(-1.0, 1.0, points)
    pairs = [(1 + a * s_rope, 1 + b * s_pay) for a in f for b in (f if crane.n_links > 1 else [0.0])]
    pairs = np.array(sorted(set(pairs)))
    return pairs, crane.scaled(pairs[:, 0], pairs[:, 1])


def _modal_gains(box):
    """Frequencies (P, M) and theta3 amplitude per unit input integral |c beta| / w (P, M)."""
    om = box.natural_frequencies()
    V = box.mode_shapes()
    beta = np.linalg.solve(V, box.input_vector()[..., None])[..., 0]
    zeros = [np.zeros(box.shape)] * box.n_links
    _, grad = box.payload_angle(*zeros, gradient=True)
    g = np.stack(grad, axis=-1)  # (P, n)
    c = np.einsum("pn,pnm->pm", g, V)
    return om, np.abs(c * beta) / om


def _lti_map(box, h, ramps=False):
    """Residual map of a fixed rope: ``N -> (W (P M, n) complex, kappa (P M,))`` with the
    mode amplitudes ``|W a|`` (closed form per block, or per inner block edge with
    ``ramps``: ``n = N - 1``) and theta3 rad per unit of them.

    A damped mode (ratio ``zeta``) decays from each block to the move's end ``T = N h``,
    where the swing it leaves is largest: block j's phasor is ``int exp(-(sigma + i
    omega_d) (T - tau)) d tau`` over the block (``sigma = zeta omega``); undamped, that is
    the closed form below up to a phase common to all blocks. With ``ramps`` the input is
    linear between the edges: edge k's hat function weighs ``int (1 - |u| / h) exp(s u) du
    = (2 cosh(s h) - 2) / (s^2 h)`` around it, ``h sinc^2(omega h / 2)`` undamped."""
    om, kappa = _modal_gains(box)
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


def _substeps(h):
    """Integration steps per block of the chain's linearisations: about 0.01 s each."""
    return max(1, int(round(h / 0.01)))


def _ltv_map(box, hoist, h, n_max, ramps=False):
    """Residual map while hoisting, from the linear time-varying model.

    The linearisation about rest, ``x' = A(t) x + B(t) u``, comes from the chain's own
    ``rhs`` by complex-step differentiation along the rope profile. The adjoint
    ``lambda' = -A^T lambda`` is integrated back (RK4, steps of about 0.01 s) from the end
    ``T_f`` (after the hoist and the longest move) for each modal functional of the final
    rope (q_m and q_m'/omega_m, so ``|F_m|`` is the mode's amplitude, constant once the
    rope stops); a block's weight is ``int lambda^T B`` over it (an inner edge's, with
    ``ramps``, the same weighted by its hat function).
    """
    n = box.n_links
    substeps = _substeps(h)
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
    om = end.natural_frequencies()
    V = end.mode_shapes()
    Vi = np.linalg.inv(V)  # (P, n, n)
    P, M = om.shape
    lam = np.zeros((P, 2 * M, 2 * n))  # functionals: q_m, then q_m'/omega_m
    lam[:, :M, :n] = Vi
    lam[:, M:, n:] = Vi / om[..., None]
    At = np.swapaxes(A, -1, -2)

    def f(i, x):
        return -np.einsum("pij,pfj->pfi", At[i], x)

    g = np.empty((2 * K + 1, P, 2 * M))  # lambda^T B along the grid
    g[-1] = np.einsum("pfi,pi->pf", lam, B[-1])
    for k in range(K, 0, -1):  # RK4 backward from grid point k to k-1
        i = 2 * k
        k1 = f(i, lam)
        k2 = f(i - 1, lam - 0.5 * step * k1)
        k3 = f(i - 1, lam - 0.5 * step * k2)
        k4 = f(i - 2, lam - step * k3)
        mid = lam - 0.5 * step * (k1 + k2) / 2  # value at the half point, for Simpson
        lam = lam - step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        g[i - 1] = np.einsum("pfi,pi->pf", mid, B[i - 1])
        g[i - 2] = np.einsum("pfi,pi->pf", lam, B[i - 2])
    n_blocks = K // substeps
    cols = input_columns(g, step, substeps, ramps)  # (Nb or Nb + 1, P, 2M)
    W = (cols[..., :M] + 1j * cols[..., M:]).transpose(1, 2, 0).reshape(P * M, -1)
    zeros = [np.zeros(end.shape)] * n
    _, grad = end.payload_angle(*zeros, gradient=True)
    kappa = np.abs(np.einsum("pn,pnm->pm", np.stack(grad, axis=-1), V)).reshape(-1)

    def residual_map(N):
        if N > n_blocks:
            raise ValueError(f"the hoisting map covers {n_blocks} blocks (asked for {N})")
        return (W[:, 1:N] if ramps else W[:, :N]), kappa

    return residual_map, (P, M)


def _programme(N, h, jerk_max, residual_map, PM_shape, tol, n_dirs, *, a_bounds, v_range,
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
    a_bounds : list of (float, float)
        Bounds of each ``x``.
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
        ``A_ub, b_ub, A_eq, b_eq, bounds, n, n_r, reach`` (the distance per unit of each
        ``x``).
    """
    from scipy.sparse import (  # scipy.sparse: with the planner
        coo_matrix,
        csr_matrix,
        hstack,
        vstack,
    )

    P, M = PM_shape
    n_r = P * M
    T = N * h
    jerk = jerk_max is not None
    n = N - 1 if jerk else N
    nv = N - 1
    margin = jerk_max * h * h / 32 if jerk else 0.0
    lo, hi = v_range[0] + margin * (v_range[0] < 0), v_range[1] - margin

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

    # edges[k] = the acceleration at edge k (0 .. N) as a combination of x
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
        eq.append(hstack([csr_matrix(reach[None, :]), csr_matrix((1, n_r + nv))]))
        b_eq.append([distance])

    ub, b_ub = [A_res, A_sum], [b_res, np.full(P, tol)]
    if jerk:
        # block midpoints: v_j + h (3 a_j + a_{j+1}) / 8, with v_0 = 0
        pick = coo_matrix((np.ones(nv), (np.arange(1, N), np.arange(nv))), shape=(N, nv))
        mid = hstack([h * (3 * edges[:-1] + edges[1:]) / 8, csr_matrix((N, n_r)), pick]).tocsr()
        if ramp:
            mid = mid[:-1]
        ub += [mid, -mid]
        b_ub += [np.full(mid.shape[0], hi), np.full(mid.shape[0], -lo)]
        steps = hstack([edges[1:] - edges[:-1], csr_matrix((N, n_r + nv))])
        ub += [steps, -steps]
        b_ub += [np.full(N, jerk_max * h)] * 2
    return {"A_ub": vstack(ub).tocsr(), "b_ub": np.concatenate(b_ub),
            "A_eq": vstack(eq).tocsr(), "b_eq": np.concatenate(b_eq),
            "bounds": list(a_bounds) + [(0, None)] * n_r + [(lo, hi)] * nv,
            "n": n, "n_r": n_r, "nv": nv, "reach": reach}


def _n_vars(N, jerk_max):
    """The move's variables for N blocks (:func:`_programme`)."""
    return N - 1 if jerk_max is not None else N


def _solve_lp(N, h, distance, v_max, a_max, jerk_max, residual_map, PM_shape, tol, n_dirs,
              offset=None, bounds=None):
    """The move's variables (:func:`_programme`) of a feasible plan, or None. ``offset``
    (P M,) complex adds a constant to the residual phasors (an affine map); ``bounds`` is
    ``(lo, hi)`` (n,) each, within ``+-a_max`` (a trust region)."""
    from scipy.optimize import linprog  # scipy.optimize: slow to import

    n = _n_vars(N, jerk_max)
    if N < 2 or n < 1:  # one block cannot start and end at rest and travel
        return None
    box = [(-a_max, a_max)] * n if bounds is None else \
        [(max(-a_max, float(lo)), min(a_max, float(hi))) for lo, hi in zip(*bounds)]
    lp = _programme(N, h, jerk_max, residual_map, PM_shape, tol, n_dirs, a_bounds=box,
                    v_range=(-v_max, v_max), end_speed=0.0, distance=distance, offset=offset)
    c = np.concatenate([np.zeros(n), np.full(lp["n_r"], 1.0 / max(tol, 1e-300)),
                        np.zeros(lp["nv"])])  # prefer margin
    res = linprog(c, A_ub=lp["A_ub"], b_ub=lp["b_ub"], A_eq=lp["A_eq"], b_eq=lp["b_eq"],
                  bounds=lp["bounds"], method="highs")
    return res.x[:n] if res.status == 0 else None


#: Successive linear programmes on the nonlinear chain: most iterations per block count,
#: and most block counts tried (each 5 % longer) before the planner gives up.
SLP_ITERATIONS = 10
SLP_LENGTHENINGS = 6


def _refine_nonlinear(accel, h, distance, v_max, a_max, jerk_max, check_box, tol, n_dirs):
    """Successive linear programmes on the chain linearised along its own trajectory.

    Each iteration takes the mode amplitudes the current blocks leave at the move's end on
    every checked crane, and their gradient (:func:`antisway.sensitivity.
    nonlinear_residual_map`), and solves the planner's programme on that affine map within
    a trust region around the current blocks; the step is kept when the residual it leaves
    on the chain falls, and the region grows, else it shrinks.

    Returns
    -------
    accel : ndarray or None
        Blocks whose residual on the chain is within ``tol`` at every checked crane.
    history : list of float
        The worst residual (rad) at each iterate, the first the linear plan's.
    """
    P = check_box.shape[0]
    N = accel.size + (jerk_max is not None)

    def worst(F, kappa):
        return float(np.max((np.abs(F) * kappa).reshape(P, -1).sum(axis=1)))

    F, J, kappa = _chain_map(check_box, accel, h, jerk_max)
    history = [worst(F, kappa)]
    pm = (P, F.size // P)
    radius = 0.1 * a_max
    for _ in range(SLP_ITERATIONS):
        if history[-1] <= tol:
            return accel, history
        trial = _solve_lp(N, h, distance, v_max, a_max, jerk_max,
                          lambda N, J=J, kappa=kappa: (J, kappa), pm, tol, n_dirs,
                          offset=F - J @ accel, bounds=(accel - radius, accel + radius))
        if trial is None:
            radius *= 2.0
            if radius > 2.0 * a_max:
                break
            continue
        F1, J1, kappa1 = _chain_map(check_box, trial, h, jerk_max)
        r1 = worst(F1, kappa1)
        if r1 < history[-1]:
            accel, F, J, kappa = trial, F1, J1, kappa1
            history.append(r1)
            radius = min(2.0 * a_max, 1.5 * radius)
        else:
            radius *= 0.5
    return (accel if history[-1] <= tol else None), history


def _chain_map(check_box, x, h, jerk_max):
    """:func:`~antisway.sensitivity.nonlinear_residual_map` in the plan's variables."""
    if jerk_max is None:
        return nonlinear_residual_map(check_box, x, h, _substeps(h))
    F, J, kappa = nonlinear_residual_map(check_box, np.concatenate([[0.0], x, [0.0]]), h,
                                         _substeps(h), ramps=True)
    return F, J[:, 1:-1], kappa


def _rigid_time(distance, v_max, a_max, jerk_max):
    """The fastest move without sway constraints (an S-curve under a jerk limit), s."""
    if jerk_max is None:
        return rigid_body_time(distance, v_max, a_max)
    return SCurveMove.from_limits(distance, v_max, a_max, jerk_max).move_time


def _shortest(distance, v_max, a_max, jerk_max, rmap, pm, tol, h, n_max, n_dirs):
    """(N, variables, shorter_infeasible) of the fewest blocks that are feasible."""
    def solve(N):
        return _solve_lp(N, h, distance, v_max, a_max, jerk_max, rmap, pm, tol, n_dirs)

    n_lo = max(2, int(np.floor(_rigid_time(distance, v_max, a_max, jerk_max) / h)) - 1)
    lo_tested = False  # n_lo starts as a bound, not as a solved programme
    n_hi = min(n_lo + 1, n_max)
    best = solve(n_hi)
    while best is None:
        n_lo, n_hi, lo_tested = n_hi, min(n_max, int(np.ceil(n_hi * 1.25)) + 1), True
        best = solve(n_hi)
        if best is None and n_hi >= n_max:
            raise ValueError(f"no move reaches the residual tolerance within max_duration = "
                             f"{n_max * h:g} s: widen the tolerance, narrow the box or allow "
                             "a longer move")
    while n_hi - n_lo > 1:
        mid = (n_lo + n_hi) // 2
        trial = solve(mid)
        if trial is None:
            n_lo, lo_tested = mid, True
        else:
            n_hi, best = mid, trial
    # one block shorter is infeasible: already solved, or solved now
    shorter_infeasible = (lo_tested and n_lo == n_hi - 1) or solve(n_hi - 1) is None
    return n_hi, best, shorter_infeasible


def interior_points(n: int, dims: int, seed: int = 0) -> np.ndarray:
    """A Latin-hypercube sample of the box's interior: ``n`` points in ``(-1, 1)^dims``.

    Parameters
    ----------
    n : int
        Points (0: none).
    dims : int
        Axes (1 for a single link's rope, 2 for rope and payload).
    seed : int
        Of the sample (fixed, so that a plan is reproducible).

    Returns
    -------
    ndarray, shape (n, dims)
        Each axis cut into ``n`` equal strata, one point in each, strata paired at random.
    """
    rng = np.random.default_rng(seed)
    u = (np.stack([rng.permutation(n) for _ in range(dims)], axis=1) + rng.random((n, dims))) / max(n, 1)
    return 2.0 * u - 1.0


#: Latin-hypercube points of the box's interior that a plan is checked at, beside the
#: corners, edge midpoints and the nominal crane.
INTERIOR_POINTS = 6


def cranes_at(crane, factors):
    """The cranes of the box at ``factors``.

    Parameters
    ----------
    crane : PendulumChain
        The nominal crane.
    factors : ndarray, shape (n, 2) or (n, 4)
        Rope and payload length factors, and optionally the payload's mass factor and the
        slowest mode's damping ratio (:meth:`~antisway.plants.chain.PendulumChain.varied`).

    Returns
    -------
    PendulumChain
        Batch ``(n,)``.
    """
    f = np.asarray(factors, float)
    box = crane.scaled(f[:, 0], f[:, 1])
    return box.varied(f[:, 2], f[:, 3]) if f.shape[1] > 2 else box


def corrected_lengths(crane, factors) -> tuple[float, float]:
    """Rope and payload length factors whose chain has the corrected frequencies.

    A correction (``[correction]``, :func:`antisway.identify.correction_factors`) says the
    crane swings at ``factors`` times the model's frequencies. The chain with those
    frequencies is found by stretching its lengths: one factor for every length when the
    factors are equal (the frequencies then scale as ``length^-1/2``, exactly), else the
    rope's and the payload's apart (least squares in their logarithms).

    Parameters
    ----------
    crane : PendulumChain
        One crane.
    factors : sequence of float
        Measured over model frequency per mode, lowest first, each in [0.5, 2].

    Returns
    -------
    (float, float)
        Rope and payload length factors.

    Raises
    ------
    ValueError
        A factor out of range, the wrong count, or factors that no rope and payload
        lengths give to 0.5 %.
    """
    om = np.atleast_1d(np.asarray(crane.natural_frequencies(), float))
    c = np.asarray(factors, float)
    if c.shape != om.shape:
        raise ValueError(f"correction must give {om.size} factors, one per mode (got {c.size})")
    if not (np.all(np.isfinite(c)) and np.all((c >= 0.5) & (c <= 2.0))):
        raise ValueError(f"correction factors must lie in [0.5, 2] (got {c.tolist()})")
    if np.allclose(c, c[0], rtol=0, atol=1e-12):
        f = float(c[0]) ** -2
        return f, f
    from scipy.optimize import least_squares  # scipy.optimize: slow to import

    target = np.log(om * c)

    def misfit(u):
        return np.log(np.atleast_1d(crane.scaled(np.exp(u[0]), np.exp(u[1])).natural_frequencies())) - target

    u0 = np.full(2, -2.0 * np.log(float(np.exp(np.mean(np.log(c))))))
    fit = least_squares(misfit, u0, bounds=(np.log(0.2), np.log(5.0)), xtol=1e-14, ftol=1e-14)
    worst = float(np.max(np.abs(np.expm1(misfit(fit.x)))))
    if worst > 5e-3:
        raise ValueError(f"correction factors {c.tolist()}: no rope and payload lengths give these "
                         f"frequencies (closest {100 * worst:.2g} % off); plan on the model")
    return float(np.exp(fit.x[0])), float(np.exp(fit.x[1]))


def box_residuals(crane, command, spread, window: float = 30.0,
                  hoist=None, interior: int = 0, mass_spread: float = 0.0,
                  zeta_max: float = 0.0, corrected=None) -> tuple[np.ndarray, np.ndarray]:
    """Nonlinear residual swing of a command at the nominal lengths and around the box.

    Parameters
    ----------
    crane : PendulumChain
        The nominal crane.
    command : AccelCommand
    spread : float or (float, float)
        Relative half-widths of the rope and payload lengths.
    window : float
        Residual window after all motion stops, s.
    hoist : HoistMove, optional
        A hoist during the move.
    interior : int
        Latin-hypercube points of the interior checked too (:func:`interior_points`).
    mass_spread : float
        Relative half-width of the payload's mass against the hook's (a chain only).
    zeta_max : float
        Largest damping ratio of the slowest mode (the box runs from 0).
    corrected : (float, float), optional
        Rope and payload length factors of a corrected crane (:func:`corrected_lengths`):
        the box is then swept from the model (0) to the corrected crane (1), at 0, 1/2 and
        1 and along the interior points' extra axis.

    Returns
    -------
    factors : ndarray, shape (n, 2), or (n, 4) with a mass spread or damping
        (rope, payload[, mass, zeta]) factors: every point of the box's 3 x 3 (x 3 x 3)
        grid (its centre, corners, edge and face midpoints; fewer for one link or a fixed
        rope), three times along a correction, then the interior points.
    residuals : ndarray, shape (n,)
        rad.
    """
    spread = np.broadcast_to(np.asarray(spread, float), (2,))
    two = crane.n_links > 1
    mass = mass_spread if two else 0.0
    extra = mass > 0 or zeta_max > 0
    pts = sorted({(1 + a * spread[0], 1 + b * spread[1]) for a, b in CHECK_POINTS
                  if two or b == 0.0})
    if extra:
        pts = sorted({p + (1 + c * mass, (0.5 + 0.5 * e) * zeta_max) for p in pts
                      for c in (-1.0, 0.0, 1.0) for e in (-1.0, 0.0, 1.0)})
    corr = np.log(np.asarray((1.0, 1.0) if corrected is None else corrected, float))

    def along(p, e):  # a point of the box moved a fraction e of the way to the correction
        return (p[0] * float(np.exp(e * corr[0])), p[1] * float(np.exp(e * corr[1]))) + tuple(p[2:])

    corrected = bool(np.any(corr != 0))
    if corrected:
        pts = sorted({along(p, e) for p in pts for e in (0.0, 0.5, 1.0)})
    axes = [spread[0] > 0, two and spread[1] > 0, mass > 0, zeta_max > 0, corrected]
    if interior and any(axes):
        lhs = interior_points(interior, int(sum(axes)))
        for q in lhs:
            u = iter(q)
            x = [next(u) if on else 0.0 for on in axes]
            p = (1 + x[0] * spread[0], 1 + x[1] * spread[1])
            p = p + ((1 + x[2] * mass, (0.5 + 0.5 * x[3]) * zeta_max) if extra else ())
            pts.append(along(p, 0.5 + 0.5 * x[4]) if corrected else p)
    f = np.array(pts)
    end = max(command.end_time, hoist.end_time if hoist is not None else 0.0)
    r = simulate(cranes_at(crane, f), command, end + window, hoist=hoist)
    return f, metrics.residual_swing(r, window)


#: Most blocks a plan may have: the linear programme (and its time) grows with them, and
#: 1500 blocks already take minutes on two cores.
MAX_PLAN_BLOCKS = 1500
#: A fixed-rope move whose rigid-body time exceeds this many blocks, and that has room for
#: a cruise, is planned as a ramp, a cruise and the mirrored ramp (:func:`_cruise_plan`),
#: whose programmes do not grow with the distance.
CRUISE_BLOCKS = 200
#: Most samples a plan's trajectory may hold (memory: four float arrays of this length).
MAX_PLAN_SAMPLES = 5_000_000


def _solve_ramp(N, h, v_max, a_max, jerk_max, residual_map, PM_shape, tol, n_dirs):
    """The ramp from rest to ``v_max`` in N blocks that covers the most ground while its
    own residual phasors stay within ``tol`` over the box: (the move's variables of
    :func:`_programme`, distance m) or None. With a jerk limit the acceleration is 0 at
    both ends, so the ramp runs into the cruise without a step."""
    from scipy.optimize import linprog  # scipy.optimize: slow to import

    n = _n_vars(N, jerk_max)
    if N < 2 or n < 1:
        return None
    lp = _programme(N, h, jerk_max, residual_map, PM_shape, tol, n_dirs,
                    a_bounds=[(-a_max, a_max)] * n, v_range=(0.0, v_max), end_speed=v_max,
                    ramp=True)
    reach = lp["reach"]  # the ramp's distance per unit of each variable
    c = np.concatenate([-reach / max(v_max * N * h, 1e-300),
                        np.full(lp["n_r"], 1e-6 / max(tol, 1e-300)), np.zeros(lp["nv"])])
    res = linprog(c, A_ub=lp["A_ub"], b_ub=lp["b_ub"], A_eq=lp["A_eq"], b_eq=lp["b_eq"],
                  bounds=lp["bounds"], method="highs")
    if res.status != 0:
        return None
    a = res.x[:n]
    return a, float(reach @ a)


def _cruise_plan(distance, v_max, a_max, jerk_max, rmap, pm, tol, h, dt, n_dirs, n_max):
    """A long move as a ramp to ``v_max``, a cruise and the ramp mirrored in time.

    The mirrored ramp's residual phasors have the moduli of the first ramp's (linear,
    undamped), so whatever the cruise's length the residual is at most twice one ramp's:
    each ramp is held to ``tol / 2``. The ramp's block count is chosen for the shortest
    whole move (ramp time against the ground it covers), so the programmes, and the
    planning time, do not depend on the distance. The cruise is rounded up to whole samples
    and the accelerations scaled (down) to keep the distance exact.

    Returns
    -------
    (AccelCommand, bool) or None
        The move, and whether one block shorter ramps were infeasible; None when the move
        is too short to cruise.
    """
    ramp_time = v_max / a_max if jerk_max is None else \
        v_max / min(a_max, np.sqrt(v_max * jerk_max)) + min(a_max, np.sqrt(v_max * jerk_max)) / jerk_max
    n0 = max(2, int(np.ceil(ramp_time / h - 1e-9)))
    results = {}

    def total(N):
        if N not in results:
            got = _solve_ramp(N, h, v_max, a_max, jerk_max, rmap, pm, tol / 2, n_dirs)
            results[N] = None if got is None else (got, 2 * N * h + (distance - 2 * got[1]) / v_max)
        return results[N]

    N = n0
    while total(N) is None:  # the first block count that can reach v_max within tolerance
        N = N + max(1, N // 8)
        if N > n_max:
            return None
    first = N
    # the ramp's best length lies within about a period of the slowest mode past the first
    span = max(8, first)
    coarse = range(first, min(n_max, first + span) + 1, max(1, span // 12))
    best = min((N for N in coarse if total(N) is not None), key=lambda N: total(N)[1])
    for N in range(max(first, best - span // 12), min(n_max, best + span // 12) + 1):
        if total(N) is not None and total(N)[1] < total(best)[1]:
            best = N
    (a, reach), _ = total(best)
    cruise = (distance - 2 * reach) / v_max
    if cruise < 0:
        return None
    steps = int(np.ceil(cruise / dt - 1e-9))
    cruise_t = steps * dt
    scale = distance / (2 * reach + v_max * cruise_t)
    N = best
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
    cmd = AccelCommand(bp, accel, jerk, "planned, cruising")
    return cmd, first == best and first > n0


def plan_move(crane, distance: float, v_max: float, a_max: float, *, tolerance: float,
              sample_time: float, spread=(0.0, 0.0), jerk_max: float | None = None,
              block_time: float = 0.1, max_duration: float | None = None, box_points: int = 4,
              n_dirs: int = 12, window: float = 30.0, hoist=None, mass_spread: float = 0.0,
              zeta_max: float = 0.0, correction=None) -> PlannedMove:
    """The shortest rest-to-rest move whose residual swing stays under a tolerance over the box.

    Piecewise-constant acceleration over blocks (piecewise linear under a jerk limit); one
    linear programme (HiGHS) per block count on the linear model's residual map, bisected
    to the fewest blocks, then checked on the nonlinear chain.

    Parameters
    ----------
    crane : PendulumChain
        One crane (batch shape ``()``), nominal lengths.
    distance : float
        Travel, m.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits.
    tolerance : float
        Residual swing allowed after the move, rad.
    sample_time : float
        Controller sample time, s; blocks are whole numbers of samples.
    spread : float or (float, float)
        Relative half-widths of the rope and payload lengths, in [0, 0.5).
    jerk_max : float, optional
        Jerk limit, m/s^3: the acceleration is then linear between the block edges and 0 at
        both ends, ``|jerk| <= jerk_max`` at every instant, and ``|v| <= v_max`` holds
        between the edges too.
    block_time : float
        Length of the blocks (rounded to samples), s.
    max_duration : float, optional
        Longest move considered, s (default 5 times the rigid-body minimum).
    box_points : int
        Grid points per box axis in the linear programme.
    n_dirs : int
        Directions of the polygon that bounds each residual phasor.
    window : float
        Residual window of the nonlinear check, s.
    hoist : HoistMove, optional
        A hoist during the move (the rope follows it, so only the payload spread applies; a
        rope spread must be 0). The residual map then comes from the linear time-varying
        model; the residual is measured once the trolley and the hoist have both stopped.
    mass_spread : float
        Relative half-width of the payload's mass against the hook's, in [0, 0.5) (a chain
        only: a point mass's swing does not depend on it).
    zeta_max : float
        Largest damping ratio of the slowest mode, in [0, 0.3]: the box runs from an
        undamped crane to this one (damping at the rope's joint).
    correction : sequence of float, optional
        Measured over model frequency per mode, lowest first (``[correction]``): the box
        then runs from the model to the crane with these frequencies
        (:func:`corrected_lengths`), so the plan holds on both and between.

    Returns
    -------
    PlannedMove

    Raises
    ------
    ValueError
        Bad limits, an empty or too wide box, a tolerance the block grid cannot meet, or no
        feasible move within ``max_duration``.
    """
    distance = positive("distance", distance, allow_array=False)
    v_max = positive("v_max", v_max, allow_array=False)
    a_max = positive("a_max", a_max, allow_array=False)
    tolerance = positive("tolerance", tolerance, allow_array=False)
    if tolerance >= np.radians(10):
        raise ValueError(f"tolerance must lie in (0, 10 deg) (got {np.degrees(tolerance)!r} deg)")
    dt = positive("sample_time", sample_time, allow_array=False)
    if jerk_max is not None:
        jerk_max = positive("jerk_max", jerk_max, allow_array=False)
    pair = np.broadcast_to(np.asarray(spread, float), (2,))
    for name, v in zip(("rope spread", "payload spread"), pair):
        if not (np.isfinite(v) and 0 <= v < 0.5):
            raise ValueError(f"{name} must lie in [0, 0.5) (got {float(v)!r})")
    spread = (float(pair[0]), float(pair[1]))
    if crane.shape != ():
        raise ValueError(f"crane must be one crane, not a batch (got shape {crane.shape})")
    for name, v, hi in (("mass_spread", mass_spread, 0.5), ("zeta_max", zeta_max, 0.3)):
        if not (np.ndim(v) == 0 and np.isfinite(v) and 0 <= v < hi + (name == "zeta_max") * 1e-12):
            raise ValueError(f"{name} must lie in [0, {hi:g}{']' if name == 'zeta_max' else ')'} "
                             f"(got {v!r})")
    mass_spread, zeta_max = float(mass_spread), float(zeta_max)
    if (mass_spread or zeta_max) and hoist is not None:
        raise ValueError("mass_spread and zeta_max are not planned with a hoist")
    lengths = None if correction is None else corrected_lengths(crane, correction)
    if lengths == (1.0, 1.0):
        lengths = None
    if lengths is not None and hoist is not None:
        raise ValueError("a correction is not planned with a hoist (the rope follows the hoist)")
    if hoist is not None and spread[0] != 0:
        raise ValueError(f"rope spread must be 0 with a hoist: the rope length follows the hoist "
                         f"(got {spread[0]!r})")
    if not (isinstance(box_points, int) and box_points >= 2):
        raise ValueError(f"box_points must be an integer >= 2 (got {box_points!r})")
    b = max(1, int(round(positive("block_time", block_time, allow_array=False) / dt)))
    h = b * dt
    t_rigid = _rigid_time(distance, v_max, a_max, jerk_max)
    max_duration = max(5 * t_rigid, 2 * h) if max_duration is None else \
        positive("max_duration", max_duration, allow_array=False)
    if max_duration < t_rigid:
        raise ValueError(f"max_duration must be >= the rigid-body minimum {t_rigid:.4g} s for "
                         f"{distance:g} m within the limits (got {max_duration!r})")
    n_rigid = int(np.ceil(t_rigid / h - 1e-9))
    # a cruise needs room for two ramps, each about the rigid ramp plus the slowest period
    period = 2 * np.pi / float(np.min(crane.natural_frequencies())) * np.sqrt(1 + spread[0])
    ramp_room = 2 * v_max * (v_max / a_max + period)
    cruising = hoist is None and n_rigid > CRUISE_BLOCKS and (distance > ramp_room or
                                                              n_rigid > MAX_PLAN_BLOCKS)
    if cruising and t_rigid / dt > MAX_PLAN_SAMPLES:
        raise ValueError(f"distance {distance:g} m: the move takes {t_rigid:.4g} s at least, more "
                         f"than {MAX_PLAN_SAMPLES} samples of {dt:g} s in the trajectory; plan "
                         "it in parts")
    if n_rigid > MAX_PLAN_BLOCKS and not cruising:
        raise ValueError(f"distance {distance:g} m: the rigid-body move alone takes {n_rigid} "
                         f"blocks of {h:g} s, and a plan is limited to {MAX_PLAN_BLOCKS} blocks "
                         f"(the linear programme grows with them); give block_time >= "
                         f"{t_rigid / MAX_PLAN_BLOCKS:.2g} s, or plan a shorter move")
    pairs, box = _box(crane, spread, box_points)
    if lengths is not None:  # the box at the model and at the corrected crane
        pairs = np.vstack([pairs, pairs * np.array(lengths)])
        box = crane.scaled(pairs[:, 0], pairs[:, 1])
    masses = [1 - mass_spread, 1 + mass_spread] if mass_spread and crane.n_links > 1 else [1.0]
    zetas = [0.0, zeta_max] if zeta_max else [0.0]
    if len(masses) * len(zetas) > 1:  # the programme's box: the corners of the extra axes
        var = np.array([(m, z) for m in masses for z in zetas])
        box = box.varied(var[:, :1], var[:, 1:]).flat((var.shape[0], box.shape[0]))
    n_max = max(int(np.floor(max_duration / h)), 2)
    if hoist is None:
        rmap, pm = _lti_map(box, h, jerk_max is not None)
    else:
        rmap, pm = _ltv_map(box, hoist, h, n_max, ramps=jerk_max is not None)
    design_tol = 0.9 * tolerance
    iterations = []
    for attempt in range(4):
        planned = None
        if cruising:
            planned = _cruise_plan(distance, v_max, a_max, jerk_max, rmap, pm, design_tol, h, dt,
                                   n_dirs, min(n_max, MAX_PLAN_BLOCKS))
        if planned is not None:
            cmd, shorter = planned
        else:
            N, accel, shorter = _shortest(distance, v_max, a_max, jerk_max, rmap, pm, design_tol,
                                          h, n_max, n_dirs)
            accel = np.clip(accel, -a_max, a_max)
            cmd = _command(accel, h, distance, jerk_max)
        factors, res = box_residuals(crane, cmd, spread, window, hoist, INTERIOR_POINTS,
                                     mass_spread, zeta_max, lengths)
        if np.max(res) <= tolerance:
            break
        if planned is None and hoist is None:
            # the linear model does not hold: iterate programmes on the chain itself
            got = _plan_on_chain(crane, factors, accel, N, h, distance, v_max, a_max, jerk_max,
                                 design_tol, tolerance, n_dirs, n_max, spread, window, rmap, pm,
                                 iterations, (mass_spread, zeta_max, lengths))
            if got is not None:
                cmd, factors, res, shorter = got
                break
        design_tol *= 0.9 * tolerance / float(np.max(res))
    else:
        raise ValueError(f"the plan's nonlinear residual {np.degrees(np.max(res)):.3g} deg stays "
                         f"above the tolerance {np.degrees(tolerance):.3g} deg over the box, also "
                         f"after {sum(len(i) for i in iterations)} linear programmes on the "
                         "nonlinear chain: allow a longer move (max_duration), narrow the box or "
                         "widen the tolerance")
    duration = float(cmd.end_time)
    time = dt * np.arange(int(round(duration / dt)) + 1)
    a_s, v_s, x_s = cmd.evaluate(time)
    a_s = np.append(cmd.segment_values(time[:-1])[0], 0.0)  # sample k holds its block's value
    return PlannedMove(time, a_s, v_s, x_s, duration, float(h), cmd, t_rigid, res, factors,
                       tolerance, design_tol, shorter,
                       tuple(tuple(float(r) for r in it) for it in iterations), jerk_max)


def _plan_on_chain(crane, factors, accel, N, h, distance, v_max, a_max, jerk_max, design_tol,
                   tolerance, n_dirs, n_max, spread, window, rmap, pm, iterations, variations):
    """The linear plan refined on the nonlinear chain (:func:`_refine_nonlinear`) at its
    block count, then at counts 5 % longer each (started from the linear plan there), until
    the chain's residual is within ``tolerance`` at every checked crane. (Bisecting back
    between the last count that failed and the one that held, from the move that held
    squeezed in time, saved 0.3 s of the fast gantry's 15.9 s and tripled the planning
    time, so it is not done.)

    Returns
    -------
    (AccelCommand, factors, residuals, bool) or None
        The move, the checked cranes' factors and residuals (rad), and whether a shorter
        move was infeasible (unknown on the chain: False).
    """
    check = cranes_at(crane, factors)
    for _ in range(SLP_LENGTHENINGS):
        refined, history = _refine_nonlinear(accel, h, distance, v_max, a_max, jerk_max, check,
                                             design_tol, n_dirs)
        iterations.append(history)
        if refined is not None:
            cmd = _command(np.clip(refined, -a_max, a_max), h, distance, jerk_max)
            f, res = box_residuals(crane, cmd, spread, window, interior=INTERIOR_POINTS,
                                   mass_spread=variations[0], zeta_max=variations[1],
                                   corrected=variations[2])
            if np.max(res) <= tolerance:
                return cmd, f, res, False
        N = min(n_max, int(np.ceil(N * 1.05)))
        accel = _solve_lp(N, h, distance, v_max, a_max, jerk_max, rmap, pm, design_tol, n_dirs)
        if accel is None:
            return None
    return None


def _command(x, h, distance, jerk_max=None):
    """The plan's variables as an exact command, with the last rounding of the position
    taken up by scaling (the programme's equalities hold to its tolerance, ~1e-9): block
    accelerations, or with a jerk limit the inner edges' (linear between, 0 at both ends)."""
    N = x.size + (jerk_max is not None)
    bp = h * np.arange(N + 1)
    if jerk_max is None:
        cmd = AccelCommand(bp, x, np.zeros(N), "planned")
        v_end = cmd.final_velocity
        if abs(v_end) > 0:  # remove the programme's rounding of the final velocity
            x = x - v_end / (N * h)
            cmd = AccelCommand(bp, x, np.zeros(N), "planned")
        return AccelCommand(bp, x * distance / cmd.final_position, np.zeros(N), "planned")
    x = x - np.sum(x) / x.size  # the final speed, h sum(x), to 0
    edges = np.concatenate([[0.0], x, [0.0]])
    cmd = AccelCommand(bp, edges[:-1], np.diff(edges) / h, "planned, jerk-limited")
    edges = edges * distance / cmd.final_position
    return AccelCommand(bp, edges[:-1], np.diff(edges) / h, "planned, jerk-limited")


def shaped_at_limits(move_distance: float, shaper, v_max: float, a_max: float,
                     jerk_max: float | None = None) -> AccelCommand:
    """A shaped trapezoid (or S-curve) whose *shaped* command uses the full limits.

    A shaper with positive impulses spreads the acceleration, so the unshaped move can
    accelerate harder: its acceleration is raised (bisection) until the shaped command's
    peak equals ``a_max``; the cruise speed stays ``v_max`` (impulses sum to 1). Under a
    jerk limit the unshaped move is the fastest S-curve (:meth:`~antisway.motion.
    SCurveMove.from_limits`), its jerk raised in proportion to its acceleration, until the
    shaped command's peak acceleration reaches ``a_max`` or its peak jerk ``jerk_max``.

    Parameters
    ----------
    move_distance : float
        m.
    shaper : Shaper
    v_max, a_max : float
        m/s, m/s^2.
    jerk_max : float, optional
        m/s^3.

    Returns
    -------
    AccelCommand
    """

    def peak(a):
        if jerk_max is None:
            cmd = shape(TrapezoidalMove.from_limits(move_distance, v_max, a), shaper)
            return float(np.max(np.abs(cmd.accel))), cmd
        cmd = shape(SCurveMove.from_limits(move_distance, v_max, a, jerk_max * a / a_max), shaper)
        # the acceleration is linear within segments: its peak is at a segment's end
        ends = np.abs(np.concatenate([cmd.accel, cmd.accel + cmd.jerk * np.diff(cmd.breakpoints)]))
        return max(float(np.max(ends)), float(np.max(np.abs(cmd.jerk))) * a_max / jerk_max), cmd

    lo, hi = a_max, a_max
    p, best = peak(a_max)
    while True:
        p_hi, c_hi = peak(hi * 2)
        if p_hi > a_max * (1 + 1e-12) or hi > 1e3 * a_max:
            break
        hi *= 2
        best = c_hi
    hi *= 2
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        p, c = peak(mid)
        if p <= a_max * (1 + 1e-12):
            lo, best = mid, c
        else:
            hi = mid
    return best


def matched_vtol(crane, distance: float, v_max: float, a_max: float, tolerance: float,
                 window: float = 30.0) -> float:
    """The relative residual (vtol) that matches an absolute tolerance.

    Parameters
    ----------
    crane : PendulumChain
    distance, v_max, a_max : float
        The fastest unshaped move: m, m/s, m/s^2.
    tolerance : float
        Residual swing allowed, rad.
    window : float
        Residual window, s.

    Returns
    -------
    float
        ``tolerance`` over the unshaped fastest move's residual, with a 10 % margin, clipped
        to [1e-3, 0.5]: so EI and robust shapers are designed for the planner's tolerance.
    """

    move = TrapezoidalMove.from_limits(distance, v_max, a_max).command()
    base = float(metrics.residual_swing(simulate(crane, move, move.end_time + window), window))
    return float(np.clip(0.9 * tolerance / max(base, 1e-300), 1e-3, 0.5))


def _comparison(families):
    """The families compared with the planner: those named, or the registry's default."""
    if families is None:
        return [f for f in FAMILIES.values() if f.in_comparison]
    return [get_family(f) for f in families]


def _accel_step(cmd):
    """The largest jump of a command's acceleration (from and to rest included), m/s^2."""
    ends = cmd.accel + cmd.jerk * np.diff(cmd.breakpoints)
    return float(np.max(np.abs(np.concatenate([cmd.accel, [0.0]]) - np.concatenate([[0.0], ends]))))


def shaped_moves(crane, distance: float, v_max: float, a_max: float, spread, vtol: float = 0.05,
                 families=None, window: float = 30.0, jerk_max: float | None = None,
                 correction=None) -> list[dict]:
    """Move time and worst nonlinear residual over the box of shaped trapezoids and S-curves.

    Each family designed for the nominal crane as its traits say (on every mode, the lowest
    only, or over the box): plain (the shaper's length added to the fastest trapezoid) and
    at the drive limits (:func:`shaped_at_limits`); under a jerk limit, the fastest S-curve
    shaped the same two ways beside them.

    Parameters
    ----------
    crane : PendulumChain
    distance, v_max, a_max : float
        m, m/s, m/s^2.
    spread : float or (float, float)
        Box half-widths.
    vtol : float
        Relative residual of the EI and robust designs (see :func:`matched_vtol`).
    families : sequence of str, optional
        Shaper families; default those of the registry marked ``in_comparison``.
    window : float
        Residual window, s.
    jerk_max : float, optional
        Jerk limit, m/s^3: S-curves join the table.
    correction : sequence of float, optional
        Frequency factors per mode (as :func:`plan_move`): the shapers are designed for the
        corrected crane, and checked over the box from the model to it.

    Returns
    -------
    list of dict
        Per shaper, ``profile`` ("trapezoid" or "s-curve") and ``how`` ("plain" or "at
        limits"): ``move_time_s``, ``worst_residual_deg``, ``peak_accel_m_s2``,
        ``peak_speed_m_s`` and ``peak_jerk_m_s3`` (None where the acceleration steps).
    """

    lengths = None if correction is None else corrected_lengths(crane, correction)
    target = crane if lengths is None else crane.scaled(*lengths)
    designs = [(f.name, design_for_crane(f, target, 0.0, vtol, spread))
               for f in _comparison(families)]
    profiles = [("trapezoid", TrapezoidalMove.from_limits(distance, v_max, a_max), None)]
    if jerk_max is not None:
        jerk_max = positive("jerk_max", jerk_max, allow_array=False)
        profiles.append(("s-curve", SCurveMove.from_limits(distance, v_max, a_max, jerk_max),
                         jerk_max))
    rows = []
    for name, s in designs:
        for profile, plain, jerk in profiles:
            for how, cmd in (("plain", shape(plain, s)),
                             ("at limits", shaped_at_limits(distance, s, v_max, a_max, jerk))):
                _, res = box_residuals(crane, cmd, spread, window, corrected=lengths)
                _, v, _ = cmd.evaluate(np.linspace(0, cmd.end_time, 2001))
                ends = cmd.accel + cmd.jerk * np.diff(cmd.breakpoints)
                rows.append({"shaper": name, "profile": profile, "how": how,
                             "move_time_s": cmd.end_time,
                             "worst_residual_deg": float(np.degrees(np.max(res))),
                             "peak_accel_m_s2": float(np.max(np.abs(np.concatenate([cmd.accel, ends])))),
                             "peak_speed_m_s": float(np.max(np.abs(v))),
                             "peak_jerk_m_s3": None if _accel_step(cmd) > 1e-9 * a_max else
                             float(np.max(np.abs(cmd.jerk)))})
    return rows


def tradeoff(crane, distance: float, v_max: float, a_max: float, *, tolerance: float,
             sample_time: float, widths=(0.0, 0.05, 0.1, 0.15, 0.2, 0.25), vtol: float = 0.05,
             families=None, design_spread: float = 0.1,
             **plan_kwargs) -> list[dict]:
    """Move time against the width of the box over which the residual stays under tolerance.

    Parameters
    ----------
    crane : PendulumChain
    distance, v_max, a_max : float
        m, m/s, m/s^2.
    tolerance : float
        rad.
    sample_time : float
        s.
    widths : sequence of float
        Half-widths of the box (rope and payload alike).
    vtol : float
        Relative residual of the EI and robust designs.
    families : sequence of str, optional
        Shaper families; default those of the registry marked ``in_comparison``.
    design_spread : float
        The box the box families (robust, si) are designed for.
    **plan_kwargs
        Passed to :func:`plan_move`; a ``jerk_max`` among them makes the shaped moves
        S-curves (:func:`shaped_at_limits`), and a ``correction`` designs them for the
        corrected crane and checks them over the box from the model to it.

    Returns
    -------
    list of dict
        Per width and method: move time, worst residual, and ``within`` where it meets the
        tolerance.
    """

    rows = []
    for w in widths:
        p = plan_move(crane, distance, v_max, a_max, tolerance=tolerance, sample_time=sample_time,
                      spread=(w, w), **plan_kwargs)
        rows.append({"method": "planner", "width": w, "move_time_s": p.duration,
                     "worst_residual_deg": float(np.degrees(p.worst_residual)), "within": True})
    box = (design_spread, design_spread)
    correction = plan_kwargs.get("correction")
    lengths = None if correction is None else corrected_lengths(crane, correction)
    target = crane if lengths is None else crane.scaled(*lengths)
    designs = [(f"{f.name} +-{100 * design_spread:g} %" if f.needs_box else f.name,
                design_for_crane(f, target, 0.0, vtol, box)) for f in _comparison(families)]
    for name, s in designs:  # S-curves under the plan's jerk limit, trapezoids without
        cmd = shaped_at_limits(distance, s, v_max, a_max, plan_kwargs.get("jerk_max"))
        for w in widths:
            _, res = box_residuals(crane, cmd, (w, w), corrected=lengths)
            worst = float(np.max(res))
            rows.append({"method": name, "width": w, "move_time_s": cmd.end_time,
                         "worst_residual_deg": float(np.degrees(worst)), "within": worst <= tolerance})
    return rows
