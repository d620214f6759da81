"""The residual swing of a block-wise move on the nonlinear chain, and its gradient.

For the move's block accelerations ``a`` (N blocks of ``h`` s; or its acceleration at the
N + 1 block edges, linear in between, for a jerk-limited move) the chain is integrated
(RK4, ``h / substeps`` steps) to the move's end ``T``; the residual is the mode
amplitudes of the state there, ``F_m = (V^-1 q)_m + i (V^-1 q')_m / omega_m`` (modes of
the crane at rest, so ``|F_m|`` is the free swing the move leaves). Its gradient with
respect to each block's acceleration comes from the adjoint of the chain linearised
*along that trajectory* (complex-step derivatives of the chain's own ``rhs``),
``lambda' = -A(t)^T lambda`` from ``lambda(T) = dF/dx``, a block's column being ``int
lambda^T B`` over it (an edge's, the same integral weighted by its hat function). It is
what a planner needs to iterate linear programmes on the nonlinear model
(:func:`antisway.planning.plan.plan_move`); the planner's hoisting map runs the same adjoint
(:func:`modal_functionals`, :func:`adjoint_columns`) along the rope profile instead.
"""
from __future__ import annotations

import numpy as np

__all__ = ["nonlinear_residual_map", "input_columns", "modal_functionals", "adjoint_columns"]

_STEP = 1e-30


def input_columns(g, step: float, substeps: int, ramps: bool = False) -> np.ndarray:
    """Integrals of a sampled function against each block's input shape (Simpson's rule).

    Parameters
    ----------
    g : ndarray, shape (2 K + 1, ...)
        Values at the grid points ``k step`` and the halves between, in time order; ``K``
        a whole number of blocks of ``substeps`` steps.
    step : float
        s.
    substeps : int
        Steps per block.
    ramps : bool
        False: one column per block (``int g`` over it). True: one per block edge, ``int g
        phi_k`` with ``phi_k`` the hat function that is 1 at edge k and 0 at its neighbours
        (the input linear between edges).

    Returns
    -------
    ndarray, shape (n_blocks, ...) or (n_blocks + 1, ...)
    """
    K = (g.shape[0] - 1) // 2
    nb = K // substeps
    g0, gm, g1 = g[0:-1:2], g[1::2], g[2::2]
    per_block = (nb, substeps) + g.shape[1:]
    m0 = (step / 6 * (g0 + 4 * gm + g1)).reshape(per_block).sum(axis=1)
    if not ramps:
        return m0
    s = (np.arange(K) % substeps).reshape((K,) + (1,) * (g.ndim - 1))
    rising = step / 6 * (g0 * s + 4 * gm * (s + 0.5) + g1 * (s + 1)) / substeps
    m1 = rising.reshape(per_block).sum(axis=1)  # against the hat rising over the block
    out = np.zeros((nb + 1,) + g.shape[1:], dtype=np.result_type(g, float))
    out[:-1] += m0 - m1
    out[1:] += m1
    return out


def modal_functionals(crane):
    """The modes of cranes at rest as functionals of the state, and theta3 per unit of each.

    Parameters
    ----------
    crane : PendulumChain
        Batch ``(P,)``.

    Returns
    -------
    om : ndarray, shape (P, M)
        Natural frequencies, rad/s.
    Vi : ndarray, shape (P, M, n)
        Inverse mode shapes: ``Vi q`` is the modal coordinates of the link angles ``q``.
    lam : ndarray, shape (P, 2 M, 2 n)
        The functionals ``q_m`` then ``q_m' / omega_m`` of the state, so that ``F_m = lam_m
        x + i lam_{M+m} x`` is mode m's complex amplitude (its modulus the free swing).
    kappa : ndarray, shape (P M,)
        The payload angle's rad per unit of each mode amplitude.
    """
    n = crane.n_links
    om = crane.natural_frequencies()
    V = crane.mode_shapes()
    Vi = np.linalg.inv(V)
    P, M = om.shape
    lam = np.zeros((P, 2 * M, 2 * n))
    lam[:, :M, :n] = Vi
    lam[:, M:, n:] = Vi / om[..., None]
    zeros = [np.zeros(crane.shape)] * n
    _, grad = crane.payload_angle(*zeros, gradient=True)
    kappa = np.abs(np.einsum("pn,pnm->pm", np.stack(grad, axis=-1), V)).reshape(-1)
    return om, Vi, lam, kappa


def adjoint_columns(At, B, lam, step: float, substeps: int, ramps: bool = False) -> np.ndarray:
    """Each block's (or edge's) column of the modal amplitudes' gradient, by the adjoint.

    ``lambda' = -A(t)^T lambda`` is integrated back (RK4) from ``lam`` at the end over the
    grid, and ``lambda^T B`` is integrated against each block's input shape
    (:func:`input_columns`).

    Parameters
    ----------
    At : ndarray, shape (2 K + 1, P, 2 n, 2 n)
        The transposed state matrix ``A^T`` at the grid points ``k step`` and the halves
        between, in time order.
    B : ndarray, shape (2 K + 1, P, 2 n)
        The input vector at the same points.
    lam : ndarray, shape (P, 2 M, 2 n)
        The functionals at the end (:func:`modal_functionals`).
    step : float
        Grid step, s.
    substeps : int
        Steps per block.
    ramps : bool
        Columns per block edge (the input linear between edges) instead of per block.

    Returns
    -------
    ndarray, complex, shape (P M, n_columns)
        ``dF / d(input)``.
    """
    K = (At.shape[0] - 1) // 2
    P, M2 = lam.shape[:2]
    M = M2 // 2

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
    cols = input_columns(g, step, substeps, ramps)
    return (cols[..., :M] + 1j * cols[..., M:]).transpose(1, 2, 0).reshape(P * M, -1)


def _inputs(accel, h, substeps, ramps):
    """The input at each step's start, middle and end (K,) each."""
    if not ramps:
        u = np.repeat(accel, substeps)
        return u, u, u
    N = accel.size - 1
    K = N * substeps
    t = np.arange(2 * K + 1) / (2 * substeps)  # in blocks
    u = np.interp(t, np.arange(N + 1), accel)
    return u[0:-1:2], u[1::2], u[2::2]


def _states(box, inputs, h, substeps):
    """RK4 states at the grid (K + 1, P, 2n) and the halves between (K, P, 2n)."""
    n = box.n_links
    u0, um, u1 = inputs
    K = u0.size
    dt = h / substeps
    x = np.zeros(box.shape + (2 * n,))
    grid = np.empty((K + 1,) + x.shape)
    half = np.empty((K,) + x.shape)
    grid[0] = x
    for k in range(K):
        f0 = box.rhs(x, u0[k])
        k2 = box.rhs(x + 0.5 * dt * f0, um[k])
        k3 = box.rhs(x + 0.5 * dt * k2, um[k])
        k4 = box.rhs(x + dt * k3, u1[k])
        x1 = x + dt / 6 * (f0 + 2 * k2 + 2 * k3 + k4)
        f1 = box.rhs(x1, u1[k])
        half[k] = 0.5 * (x + x1) + dt / 8 * (f0 - f1)  # cubic Hermite midpoint
        grid[k + 1] = x = x1
    return grid, half


def nonlinear_residual_map(box, accel, h: float, substeps: int = 10, ramps: bool = False):
    """Mode amplitudes at the move's end and their gradient in the block accelerations.

    Parameters
    ----------
    box : Crane
        The cranes checked, batch shape ``(P,)``, at rest at the start.
    accel : ndarray, shape (N,), or (N + 1,) with ``ramps``
        Block accelerations, or the acceleration at the block edges, m/s^2.
    h : float
        Block length, s.
    substeps : int
        Integration steps per block.
    ramps : bool
        The acceleration is linear between the block edges (a jerk-limited move).

    Returns
    -------
    F : ndarray, complex, shape (P M,)
        Mode amplitudes at ``T = N h`` (rad of the modal coordinates).
    J : ndarray, complex, shape (P M, accel.size)
        ``dF / da``, per m/s^2 of each block (or edge).
    kappa : ndarray, shape (P M,)
        The payload angle's rad per unit of each mode amplitude.
    """
    accel = np.asarray(accel, float)
    n = box.n_links
    inputs = _inputs(accel, h, substeps, ramps)
    grid, half = _states(box, inputs, h, substeps)
    K = inputs[0].size
    dt = h / substeps
    # states and inputs at every grid and half point, in time order
    pts = np.empty((2 * K + 1,) + grid.shape[1:])
    pts[0::2], pts[1::2] = grid, half
    u_pts = np.empty(2 * K + 1)
    u_pts[0::2] = np.append(inputs[0], inputs[2][-1])
    u_pts[1::2] = inputs[1]
    eye = _STEP * 1j * np.eye(2 * n)
    probe = pts[None] + eye[:, None, None, :]  # (2n cols, T, P, 2n)
    A = box.rhs(probe, u_pts[None, :, None]).imag / _STEP  # (cols, T, P, rows)
    At = np.moveaxis(A, 0, -1)  # (T, P, rows, cols)
    At = np.swapaxes(At, -1, -2)  # transposed: (T, P, cols, rows)
    B = box.rhs(pts.astype(complex), u_pts[:, None] + _STEP * 1j).imag / _STEP  # (T, P, 2n)
    om, Vi, lam, kappa = modal_functionals(box)
    xT = grid[-1]
    F = (np.einsum("pmi,pi->pm", Vi, xT[:, :n])
         + 1j * np.einsum("pmi,pi->pm", Vi, xT[:, n:]) / om)
    J = adjoint_columns(At, B, lam, dt, substeps, ramps)
    return F.reshape(-1), J, kappa
