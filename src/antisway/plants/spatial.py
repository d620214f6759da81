"""The spatial pendulum chain: the planar chain's links on spherical joints, for a trolley
that travels in x and y (bridge and trolley at once) while the rope is hoisted.

Parametrisation. Link j has two swing angles ``(a_j, b_j)`` and points down along

    e_j = (sin a_j cos b_j,  sin b_j,  -cos a_j cos b_j)

``a_j`` is its swing in the x-z plane and ``b_j`` its tilt out of it: regular at the hanging
position (the chart is singular only at ``b_j = +-pi/2``, a link lying horizontal in y),
and with every ``b_j = 0`` it is the planar chain's ``th_j = a_j`` exactly. State layout:
``[a_0, b_0, ..., a_{n-1}, b_{n-1}, a_0', b_0', ...]`` (rad, rad/s).

Derivation (d'Alembert, as for the planar chain). The centre of link i is
``r_i = s(t) + sum_j A_ij e_j`` with the planar arms ``A_ij`` (``L_j`` above, ``c_i`` on it;
the rope's arms scale with l(t)/L_0 as it pays out) and s(t) the suspension point moving
in x and y. A slender rigid link's rotational energy about its transverse axes is
``1/2 J |e_j'|^2`` (spin about its own axis is left out: it is not excited by the trolley
and does not couple to the swing of an axisymmetric body). With ``E_j = de_j/d(a_j, b_j)``
(3 x 2) and ``e_j'' = E_j q_j'' + h_j`` (``h_j`` the second-derivative terms), virtual work
gives for each link

    sum_k (mu_jk E_j^T E_k + J_j delta_jk E_j^T E_j) q_k''
        = -E_j^T [ sum_k mu_jk h_k + 2 nu_j e_0' + rho_j e_0 + s_j (s'' + g z) ] - J_j E_j^T h_j
          + Q_damping_j + Q_wind_j

with ``mu_jk = sum_i m_i A_ij A_ik``, ``s_j = sum_i m_i A_ij``, ``nu_j = sum_i m_i A_ij A_i0'``
and ``rho_j = sum_i m_i A_ij A_i0''``. Damping is the Rayleigh function
``1/2 sum_j d_j |q_j' - q_{j-1}'|^2``; wind is a horizontal force along x at the planar
chain's arm down the lowest link. The sympy Lagrangian in the tests checks these equations.
"""
from __future__ import annotations

import numpy as np

from .base import STANDARD_GRAVITY
from .chain import PendulumChain

__all__ = ["basis", "SpatialChain", "as_spatial"]


def basis(q):
    """Each link's unit vector and its derivatives in the two swing angles.

    Parameters
    ----------
    q : ndarray, shape (..., n, 2)
        Swing angles of every link, rad.

    Returns
    -------
    e : ndarray, shape (..., n, 3)
        Unit vector along each link, downward at rest.
    E : ndarray, shape (..., n, 3, 2)
        de/dq.
    second : tuple of ndarray, each shape (..., n, 3)
        The second derivatives (e_aa, e_ab, e_bb).
    """
    a, b = q[..., 0], q[..., 1]
    sa, ca, sb, cb = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
    z = np.zeros_like(a)
    e = np.stack([sa * cb, sb, -ca * cb], axis=-1)
    ea = np.stack([ca * cb, z, sa * cb], axis=-1)
    eb = np.stack([-sa * sb, cb, ca * sb], axis=-1)
    eaa = np.stack([-sa * cb, z, ca * cb], axis=-1)
    eab = np.stack([-ca * sb, z, -sa * sb], axis=-1)
    ebb = np.stack([-sa * cb, -sb, ca * cb], axis=-1)
    return e, np.stack([ea, eb], axis=-1), (eaa, eab, ebb)


class SpatialChain:
    """A pendulum chain on spherical joints under a trolley moving in x and y.

    Parameters
    ----------
    links : sequence of Link
        As for :class:`PendulumChain` (link 0 the rope); fields may be arrays (a batch).
    g : float
        Gravity, m/s^2.

    Notes
    -----
    State ``batch + (4 n,)``: each link's ``(a_j, b_j)``, then their rates (see the module
    docstring). Inputs: the trolley's accelerations in x and y (m/s^2), optionally the rope
    length, speed and acceleration, and a wind force along x on the lowest link.
    """

    spatial = True

    def __init__(self, links, g: float = STANDARD_GRAVITY):
        object.__setattr__(self, "planar", PendulumChain(links, g))

    def __setattr__(self, name, value):
        raise AttributeError("SpatialChain is immutable")

    @classmethod
    def from_planar(cls, chain: PendulumChain) -> "SpatialChain":
        """The same links on spherical joints.

        Parameters
        ----------
        chain : PendulumChain

        Returns
        -------
        SpatialChain
        """
        return cls(chain.links, chain.g)

    @classmethod
    def point_mass(cls, rope, mass=1.0, g: float = STANDARD_GRAVITY) -> "SpatialChain":
        """A point mass on a rope (see :meth:`PendulumChain.point_mass`)."""
        return cls.from_planar(PendulumChain.point_mass(rope, mass, g))

    @classmethod
    def slender(cls, rope, payload_length, payload_mass=1.0, hook_mass=0.0,
                g: float = STANDARD_GRAVITY) -> "SpatialChain":
        """A uniform rod pinned at the hook (see :meth:`PendulumChain.slender`)."""
        return cls.from_planar(PendulumChain.slender(rope, payload_length, payload_mass,
                                                     hook_mass, g))

    @classmethod
    def hook_and_load(cls, rope, hook_mass, rigging, load_mass,
                      g: float = STANDARD_GRAVITY) -> "SpatialChain":
        """A hook block and a compact load (see :meth:`PendulumChain.hook_and_load`)."""
        return cls.from_planar(PendulumChain.hook_and_load(rope, hook_mass, rigging,
                                                           load_mass, g))

    @classmethod
    def profile(cls, rope, payload_length, density, hook_mass=0.0, nodes: int = 64,
                g: float = STANDARD_GRAVITY) -> "SpatialChain":
        """A payload of any mass profile (see :meth:`PendulumChain.profile`)."""
        return cls.from_planar(PendulumChain.profile(rope, payload_length, density, hook_mass,
                                                     nodes, g))

    # --- what it shares with the planar chain --------------------------------------------

    @property
    def g(self) -> float:
        return self.planar.g

    @property
    def shape(self) -> tuple:
        return self.planar.shape

    @property
    def n_links(self) -> int:
        return self.planar.n_links

    @property
    def n_states(self) -> int:
        return 4 * self.n_links

    @property
    def rope_length(self):
        return self.planar.rope_length

    @property
    def is_damped(self) -> bool:
        return self.planar.is_damped

    def natural_frequencies(self):
        """Undamped natural frequencies, rad/s: the planar chain's (each twice, x and y)."""
        return self.planar.natural_frequencies()

    def link_arrays(self):
        """(length, mass, com, inertia, damping) of every link, each of shape (n_links,)."""
        p = self.planar
        return p._length, p._mass, p._com, p._inertia, p._damping

    def _arms(self, scale):
        """A_ij (batch + (n, n)) with the rope's arms scaled by ``scale`` = l(t)/L_0."""
        L, m, c, J, d = self.link_arrays()
        n = self.n_links
        i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        A = np.where(j < i, L[..., None, :], 0.0) + np.where(j == i, c[..., None, :], 0.0)
        s = np.where(np.arange(n) == 0, 1.0, 0.0)
        return A * (1.0 + (np.asarray(scale)[..., None, None] - 1.0) * s)

    # --- dynamics -----------------------------------------------------------------------

    def rhs(self, state, accel_x, accel_y=0.0, rope=None, wind=0.0):
        """Nonlinear time derivative of ``state``.

        Parameters
        ----------
        state : array_like, shape batch + (4 n,)
        accel_x, accel_y : float or array_like
            The trolley's accelerations, m/s^2.
        rope : tuple (l, l', l''), optional
            Rope length (m), speed (m/s) and acceleration (m/s^2); default the fixed rope.
        wind : float or array_like
            Horizontal force along x on the lowest link, N.

        Returns
        -------
        ndarray, shape batch + (4 n,)
        """
        L, m, c, J, d = self.link_arrays()
        n = self.n_links
        state = np.asarray(state, float)
        q = state[..., :2 * n].reshape(state.shape[:-1] + (n, 2))
        qd = state[..., 2 * n:].reshape(state.shape[:-1] + (n, 2))
        L0 = L[..., 0]
        if rope is None:
            lam, lamd, lamdd = np.ones_like(L0), 0.0 * L0, 0.0 * L0
        else:
            lam, lamd, lamdd = (np.asarray(v, float) / L0 for v in rope)
        A = self._arms(lam)
        A0 = self._arms(np.ones_like(L0))[..., :, 0]  # nominal arms on the rope
        Ad0 = A0 * np.asarray(lamd)[..., None]
        Add0 = A0 * np.asarray(lamdd)[..., None]
        mu = np.einsum("...i,...ij,...ik->...jk", m, A, A)
        s = np.einsum("...i,...ij->...j", m, A)
        nu = np.einsum("...i,...ij,...i->...j", m, A, Ad0)
        rho = np.einsum("...i,...ij,...i->...j", m, A, Add0)
        e, E, (eaa, eab, ebb) = basis(q)
        ad, bd = qd[..., 0:1], qd[..., 1:2]
        h = eaa * ad * ad + 2.0 * eab * ad * bd + ebb * bd * bd  # (..., n, 3)
        edot = np.einsum("...nkc,...nc->...nk", E, qd)
        # mass matrix, blocks (j, k) of 2 x 2
        EtE = np.einsum("...jxa,...kxb->...jkab", E, E)
        M = mu[..., None, None] * EtE
        idx = np.arange(n)
        M[..., idx, idx, :, :] += J[..., :, None, None] * EtE[..., idx, idx, :, :]
        M = M.transpose(*range(M.ndim - 4), -4, -2, -3, -1).reshape(M.shape[:-4] + (2 * n, 2 * n))
        gz = np.zeros(e.shape[:-2] + (3,))
        gz[..., 0] = np.broadcast_to(accel_x, gz.shape[:-1])
        gz[..., 1] = np.broadcast_to(accel_y, gz.shape[:-1])
        gz[..., 2] = self.g
        force = (np.einsum("...jk,...kx->...jx", mu, h)
                 + 2.0 * nu[..., :, None] * edot[..., None, 0, :]
                 + rho[..., :, None] * e[..., None, 0, :]
                 + s[..., :, None] * gz[..., None, :]
                 + J[..., :, None] * h)
        f = -np.einsum("...jxa,...jx->...ja", E, force)
        # Rayleigh damping on relative joint rates
        rel = qd - np.concatenate([np.zeros_like(qd[..., :1, :]), qd[..., :-1, :]], axis=-2)
        damp = -d[..., :, None] * rel
        damp[..., :-1, :] += d[..., 1:, None] * rel[..., 1:, :]
        f = f + damp
        wind = np.asarray(wind, float)
        if np.any(wind != 0):
            arm = np.array(A[..., -1, :])  # the wind acts at the lowest body's centre
            Fx = np.zeros(e.shape[:-2] + (3,))
            Fx[..., 0] = np.broadcast_to(wind, Fx.shape[:-1])
            f = f + arm[..., :, None] * np.einsum("...jxa,...x->...ja", E, Fx)
        f = f.reshape(f.shape[:-2] + (2 * n,))
        qdd = np.linalg.solve(M, f[..., None])[..., 0]
        return np.concatenate([qd.reshape(qd.shape[:-2] + (2 * n,)), qdd], axis=-1)

    # --- what is measured -----------------------------------------------------------------

    def body_positions(self, state, rope_length=None):
        """Centre of every link relative to the suspension point, m.

        Parameters
        ----------
        state : array_like, shape (..., 4 n)
        rope_length : float or array_like, optional
            m; default the fixed rope.

        Returns
        -------
        ndarray, shape (..., n, 3)
        """
        state = np.asarray(state, float)
        n = self.n_links
        q = state[..., :2 * n].reshape(state.shape[:-1] + (n, 2))
        lam = 1.0 if rope_length is None else np.asarray(rope_length, float) / self.planar._length[..., 0]
        A = self._arms(np.broadcast_to(lam, np.broadcast_shapes(np.shape(lam), self.shape)))
        e, _, _ = basis(q)
        return np.einsum("...ij,...jx->...ix", A, e)

    def energy(self, state, velocity=(0.0, 0.0)):
        """Kinetic plus potential energy (zero at the suspension point), fixed rope, J.

        Parameters
        ----------
        state : array_like, shape (..., 4 n)
        velocity : (float, float)
            The trolley's velocity (m/s) in x and y.

        Returns
        -------
        ndarray
        """
        m, J = self.planar._mass, self.planar._inertia
        e, edot, r, v = self._kinematics(state)
        v = v + np.array([velocity[0], velocity[1], 0.0])
        T = 0.5 * np.sum(m * np.sum(v * v, axis=-1), axis=-1) \
            + 0.5 * np.sum(J * np.sum(edot * edot, axis=-1), axis=-1)
        return T + np.sum(m * self.g * r[..., 2], axis=-1)

    def angular_momentum_z(self, state, rope=None):
        """Angular momentum about the vertical through the suspension point (trolley at
        rest), kg m^2/s.

        Parameters
        ----------
        state : array_like, shape (..., 4 n)
        rope : tuple (l, l'), optional
            Rope length (m) and speed (m/s); default the fixed rope.

        Returns
        -------
        ndarray
        """
        m, J = self.planar._mass, self.planar._inertia
        e, edot, r, v = self._kinematics(state, rope)
        Lz = np.sum(m * (r[..., 0] * v[..., 1] - r[..., 1] * v[..., 0]), axis=-1)
        return Lz + np.sum(J * (e[..., 0] * edot[..., 1] - e[..., 1] * edot[..., 0]), axis=-1)

    def _kinematics(self, state, rope=None):
        """Unit vectors e, their rates, centres r and their velocities relative to the
        suspension point (at rest), for ``rope`` = (l, l') or the fixed rope."""
        L = self.planar._length
        n = self.n_links
        state = np.asarray(state, float)
        q = state[..., :2 * n].reshape(state.shape[:-1] + (n, 2))
        qd = state[..., 2 * n:].reshape(state.shape[:-1] + (n, 2))
        lam, lamd = (1.0, 0.0) if rope is None else (rope[0] / L[..., 0], rope[1] / L[..., 0])
        A = self._arms(np.broadcast_to(lam, np.broadcast_shapes(np.shape(lam), self.shape)))
        A0 = self._arms(np.ones_like(L[..., 0]))[..., :, 0]
        e, E, _ = basis(q)
        edot = np.einsum("...nkc,...nc->...nk", E, qd)
        r = np.einsum("...ij,...jx->...ix", A, e)
        v = np.einsum("...ij,...jx->...ix", A, edot) \
            + (A0 * np.asarray(lamd)[..., None])[..., :, None] * e[..., None, 0, :]
        return e, edot, r, v

    def describe(self) -> str:
        return "spatial " + self.planar.describe()


def as_spatial(crane) -> SpatialChain:
    """A crane on spherical joints, for travel in two axes.

    Parameters
    ----------
    crane : Crane
        A planar chain (put on spherical joints) or a spatial one (returned as it is).

    Returns
    -------
    SpatialChain
    """
    return crane if getattr(crane, "spatial", False) else SpatialChain.from_planar(crane)
