"""The residual swing of a block-wise move on the nonlinear chain, and its gradient.

For the move's block accelerations ``a`` (N blocks of ``h`` s) the chain is integrated
(RK4, ``h / substeps`` steps) to the move's end ``T``; the residual is the mode
amplitudes of the state there, ``F_m = (V^-1 q)_m + i (V^-1 q')_m / omega_m`` (modes of
the crane at rest, so ``|F_m|`` is the free swing the move leaves). Its gradient with
respect to each block's acceleration comes from the adjoint of the chain linearised
*along that trajectory* (complex-step derivatives of the chain's own ``rhs``),
``lambda' = -A(t)^T lambda`` from ``lambda(T) = dF/dx``, a block's column being ``int
lambda^T B`` over it. It is what a planner needs to iterate linear programmes on the
nonlinear model (:func:`antisway.plan.plan_move`).
"""
from __future__ import annotations

import numpy as np

__all__ = ["nonlinear_residual_map"]

_STEP = 1e-30


def _states(box, accel, h, substeps):
    """RK4 states at the grid (K + 1, P, 2n) and the halves between (K, P, 2n)."""
    n = box.n_links
    K = accel.size * substeps
    dt = h / substeps
    u = np.repeat(accel, substeps)
    x = np.zeros(box.shape + (2 * n,))
    grid = np.empty((K + 1,) + x.shape)
    half = np.empty((K,) + x.shape)
    grid[0] = x
    for k in range(K):
        f0 = box.rhs(x, u[k])
        k2 = box.rhs(x + 0.5 * dt * f0, u[k])
        k3 = box.rhs(x + 0.5 * dt * k2, u[k])
        k4 = box.rhs(x + dt * k3, u[k])
        x1 = x + dt / 6 * (f0 + 2 * k2 + 2 * k3 + k4)
        f1 = box.rhs(x1, u[k])
        half[k] = 0.5 * (x + x1) + dt / 8 * (f0 - f1)  # cubic Hermite midpoint
        grid[k + 1] = x = x1
    return grid, half, u


def nonlinear_residual_map(box, accel, h: float, substeps: int = 10):
    """Mode amplitudes at the move's end and their gradient in the block accelerations.

    Parameters
    ----------
    box : Crane
        The cranes checked, batch shape ``(P,)``, at rest at the start.
    accel : ndarray, shape (N,)
        Block accelerations, m/s^2.
    h : float
        Block length, s.
    substeps : int
        Integration steps per block.

    Returns
    -------
    F : ndarray, complex, shape (P M,)
        Mode amplitudes at ``T = N h`` (rad of the modal coordinates).
    J : ndarray, complex, shape (P M, N)
        ``dF / da``, per m/s^2 of each block.
    kappa : ndarray, shape (P M,)
        The payload angle's rad per unit of each mode amplitude.
    """
    accel = np.asarray(accel, float)
    N = accel.size
    n = box.n_links
    grid, half, u = _states(box, accel, h, substeps)
    K = N * substeps
    dt = h / substeps
    # states and inputs at every grid and half point, in time order
    pts = np.empty((2 * K + 1,) + grid.shape[1:])
    pts[0::2], pts[1::2] = grid, half
    u_pts = np.empty(2 * K + 1)
    u_pts[0::2] = np.append(u, u[-1])
    u_pts[1::2] = u
    eye = _STEP * 1j * np.eye(2 * n)
    probe = pts[None] + eye[:, None, None, :]  # (2n cols, T, P, 2n)
    A = box.rhs(probe, u_pts[None, :, None]).imag / _STEP  # (cols, T, P, rows)
    At = np.moveaxis(A, 0, -1)  # (T, P, rows, cols)
    At = np.swapaxes(At, -1, -2)  # transposed: (T, P, cols, rows)
    B = box.rhs(pts.astype(complex), u_pts[:, None] + _STEP * 1j).imag / _STEP  # (T, P, 2n)
    om = box.natural_frequencies()
    V = box.mode_shapes()
    Vi = np.linalg.inv(V)
    P, M = om.shape
    lam = np.zeros((P, 2 * M, 2 * n))
    lam[:, :M, :n] = Vi
    lam[:, M:, n:] = Vi / om[..., None]
    xT = grid[-1]
    F = (np.einsum("pmi,pi->pm", Vi, xT[:, :n])
         + 1j * np.einsum("pmi,pi->pm", Vi, xT[:, n:]) / om)

    def f(i, x):
        return -np.einsum("pij,pfj->pfi", At[i], x)

    g = np.empty((2 * K + 1, P, 2 * M))
    g[-1] = np.einsum("pfi,pi->pf", lam, B[-1])
    for k in range(K, 0, -1):
        i = 2 * k
        k1 = f(i, lam)
        k2 = f(i - 1, lam - 0.5 * dt * k1)
        k3 = f(i - 1, lam - 0.5 * dt * k2)
        k4 = f(i - 2, lam - dt * k3)
        mid = lam - 0.5 * dt * (k1 + k2) / 2
        lam = lam - dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        g[i - 1] = np.einsum("pfi,pi->pf", mid, B[i - 1])
        g[i - 2] = np.einsum("pfi,pi->pf", lam, B[i - 2])
    per_step = dt / 6 * (g[0:-1:2] + 4 * g[1::2] + g[2::2])
    blocks = per_step.reshape(N, substeps, P, 2 * M).sum(axis=1)
    J = (blocks[..., :M] + 1j * blocks[..., M:]).transpose(1, 2, 0).reshape(P * M, N)
    zeros = [np.zeros(box.shape)] * n
    _, grad = box.payload_angle(*zeros, gradient=True)
    kappa = np.abs(np.einsum("pn,pnm->pm", np.stack(grad, axis=-1), V)).reshape(-1)
    return F.reshape(-1), J, kappa
