"""The baseline the speed targets are measured against: scipy's solve_ivp(DOP853) run crane
by crane on a lean numpy right-hand side of the two-link chain (written out here in scalars,
so the loop pays no batching overhead of the library's own ``rhs``)."""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def two_link_rhs(link0, link1, g, u, rope):
    """f(t, y) for a rope (``link0``: length, mass, com) and a payload link (``link1``:
    length, mass, com, inertia); ``u(t)`` trolley acceleration; ``rope(t)`` -> (l, l', l'')."""
    L0, m0, c0 = link0
    _, m1, c1, J1 = link1
    kappa = c0 / L0

    def f(t, y):
        th0, th1, w0, w1 = y
        l, ld, ldd = rope(t)
        a = u(t)
        mu00 = (m0 * kappa * kappa + m1) * l * l
        mu01 = m1 * l * c1
        mu11 = m1 * c1 * c1 + J1
        s0 = (m0 * kappa + m1) * l
        s1 = m1 * c1
        d = th0 - th1
        cd, sd = np.cos(d), np.sin(d)
        f0 = -s0 * (a * np.cos(th0) + g * np.sin(th0)) - mu01 * sd * w1 * w1 - 2 * ld / l * mu00 * w0
        f1 = (-s1 * (a * np.cos(th1) + g * np.sin(th1)) + mu01 * sd * w0 * w0
              - 2 * ld / l * mu01 * cd * w0 - ldd / l * mu01 * sd)
        det = mu00 * mu11 - (mu01 * cd) ** 2
        return [w0, w1, (mu11 * f0 - mu01 * cd * f1) / det, (mu00 * f1 - mu01 * cd * f0) / det]

    return f


def solve_loop(cranes, breakpoints, u, rope, t_eval, rtol=1e-10, atol=1e-12):
    """Angles (N, 2, len(t_eval)) crane by crane, restarting at every input breakpoint."""
    out = np.empty((len(cranes), 2, t_eval.size))
    for k, (link0, link1, g) in enumerate(cranes):
        f = two_link_rhs(link0, link1, g, u, rope)
        y = np.zeros(4)
        for a, b in zip(breakpoints[:-1], breakpoints[1:]):
            sol = solve_ivp(f, (a, b), y, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
            y = sol.y[:, -1]
            m = (t_eval >= a) & (t_eval <= b)
            out[k, :, m] = sol.sol(t_eval[m])[:2].T
    return out
