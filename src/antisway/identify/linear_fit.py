"""The linear least-squares solve inside the identification's fits.

The fits solve it once per residual evaluation (variable projection): thousands of solves
of a tall basis of a few columns. Its normal equations, after the columns are scaled to
unit length, are about as well conditioned as the basis itself (a condition number near
14 for the swing's damped sinusoids, offset and drift), so their Cholesky solve loses
nothing that matters and is an order of magnitude cheaper than an SVD of the basis; a
basis whose scaled Gram matrix is worse conditioned than :data:`GRAM_CONDITION_MAX` is
solved by :func:`numpy.linalg.lstsq`.
"""
from __future__ import annotations

import numpy as np

__all__ = ["coefficients", "GRAM_CONDITION_MAX"]

#: The scaled Gram matrix's condition number above which the SVD solves instead (its
#: solve then loses up to about 1e-10 of the coefficients).
GRAM_CONDITION_MAX = 1e6


def coefficients(A, y):
    """The least-squares coefficients of ``y`` on the columns of ``A``.

    Parameters
    ----------
    A : ndarray, shape (n, k)
        The basis, ``n >= k``.
    y : ndarray, shape (n,)

    Returns
    -------
    ndarray, shape (k,)
        ``argmin |A c - y|``.
    """
    scale = np.sqrt(np.einsum("ij,ij->j", A, A))
    if np.all(scale > 0) and np.all(np.isfinite(scale)):
        As = A / scale
        G = As.T @ As
        if np.linalg.cond(G) <= GRAM_CONDITION_MAX:
            return np.linalg.solve(G, As.T @ y) / scale
    return np.linalg.lstsq(A, y, rcond=None)[0]
