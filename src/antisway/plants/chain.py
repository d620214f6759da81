"""The planar pendulum chain: rope, hook block, rigging and payloads of any mass profile.

Sketch (links hang from the joint above; link 0 is the rope, whose length may change)::

      trolley x(t) ===o===            joint 0 (on the trolley)
                       \\  link 0: rope, length l(t), hook mass at its end
                        o              joint 1 (the hook)
                        |  link 1: rigging or payload, mass m_1 at c_1 down the link
                        |
                        *  ...         the lowest link carries the payload

Derivation. Link j makes angle ``th_j`` with the downward vertical (positive toward +x);
``e_j = (sin th_j, -cos th_j)`` points down it and ``n_j = (cos th_j, sin th_j)``. The
centre of mass of link i is ``r_i = x e_x + sum_j a_ij e_j`` with arms ``a_ij = L_j`` for
``j < i`` (``L_0 = l(t)``), ``a_ii = c_i`` and 0 below. Virtual work with x(t) and l(t)
prescribed (the rope's tension does no virtual work, since a virtual rotation does not
change l) gives, for every j,

    sum_i m_i a_ij n_j . r_i'' + J_j th_j'' = -g s_j sin th_j + Q_damping_j + Q_wind_j

with ``s_j = sum_i m_i a_ij``. Writing ``mu_jk = sum_i m_i a_ij a_ik`` and using
``a_i0' = (l'/l) a_i0``:

    sum_k [mu_jk cos(th_j - th_k) + J_j delta_jk] th_k''
        = -s_j (x'' cos th_j + g sin th_j) + sum_k mu_jk sin(th_k - th_j) th_k'^2
          - 2 (l'/l) mu_j0 cos(th_0 - th_j) th_0' - (l''/l) mu_j0 sin(th_0 - th_j)
          - d_j (th_j' - th_{j-1}') + d_{j+1} (th_{j+1}' - th_j') + F b_j cos th_j

where ``d_j`` is the viscous damping at link j's top joint (a Rayleigh function
``R = 1/2 sum d_j (th_j' - th_{j-1}')^2``, with ``th_{-1}' = 0``) and the wind, a
horizontal force F at arm ``b`` down the lowest link, has generalised force
``F b_j cos th_j`` (``b_j = L_j`` above the lowest link). For one link with its mass at
the end this is ``l th'' + 2 l' th' + g sin th = -x'' cos th``. Linearised about rest:

    M0 th'' + D th' + K th = -s x'' + b F,     M0 = mu + diag(J),  K = g diag(s)

and the natural frequencies solve the generalised symmetric eigenproblem
``K v = omega^2 M0 v``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import count, finite, positive
from .base import STANDARD_GRAVITY, SwingAngles, as_time

__all__ = ["Link", "PendulumChain", "mass_properties"]

_FIELDS = ("length", "mass", "com", "inertia", "damping")


def _array(name, value):
    """``value`` as a float array, finite and non-empty (ValueError naming ``name``)."""
    return np.asarray(finite(name, value), dtype=float)


def _positive(name, value):
    arr = _array(name, value)
    _check(name, arr, arr > 0, "> 0 m")
    return arr


def _mass(name, value):
    arr = _array(name, value)
    _check(name, arr, arr >= 0, ">= 0 kg")
    return arr


def _check(name, arr, ok, allowed):
    if not np.all(ok):
        bad = float(np.broadcast_to(arr, np.shape(ok))[~np.asarray(ok)].flat[0])
        raise ValueError(f"{name} must be {allowed} (got {bad!r})")


@dataclass(frozen=True, eq=False)
class Link:
    """One rigid link of a pendulum chain, hanging from the joint above it.

    Parameters
    ----------
    length : float or array_like
        Distance from its top joint to the joint below (or its lower end), m, > 0.
    mass : float or array_like
        Mass it carries, kg, >= 0.
    com : float or array_like, optional
        Distance of that mass's centre from the top joint, m, in [0, length]; default the
        lower end (a point mass on a massless link).
    inertia : float or array_like
        Moment of inertia about the centre of mass, kg m^2, >= 0.
    damping : float or array_like
        Viscous damping at the top joint, N m s/rad, >= 0.

    Arrays make a batch of links (broadcast together with the other links of a chain).
    """

    length: object
    mass: object = 0.0
    com: object = None
    inertia: object = 0.0
    damping: object = 0.0

    def __post_init__(self):
        length = _array("length", self.length)
        _check("length", length, length > 0, "> 0 m")
        mass = _array("mass", self.mass)
        _check("mass", mass, mass >= 0, ">= 0 kg")
        com = length if self.com is None else _array("com", self.com)
        _check("com", com, (com >= 0) & (com <= length * (1 + 1e-12)),
               "within its link, in [0, length] m")
        inertia = _array("inertia", self.inertia)
        _check("inertia", inertia, inertia >= 0, ">= 0 kg m^2")
        damping = _array("damping", self.damping)
        _check("damping", damping, damping >= 0, ">= 0 N m s/rad")
        for k, v in zip(_FIELDS, (length, mass, com, inertia, damping)):
            object.__setattr__(self, k, v)


class PendulumChain:
    """A planar chain of rigid links under a trolley (see the module docstring).

    Parameters
    ----------
    links : sequence of Link
        From the rope (link 0) down to the payload; at least one. The lowest link must
        carry mass (``mass > 0`` at ``com > 0``). Link fields may be arrays: they broadcast
        into a batch of chains of shape ``shape``.
    g : float
        Gravity, m/s^2.

    Notes
    -----
    State layout (every plant): ``[th_0 .. th_{n-1}, th_0' .. th_{n-1}']`` (rad, rad/s),
    link angles from the downward vertical, positive toward +x; input the trolley
    acceleration (m/s^2). Modes are numbered from the lowest frequency. Outputs
    (:class:`SwingAngles`): ``theta1`` the rope, ``theta2`` the lowest link, ``theta3`` the
    angle of the lowest link's centre of mass seen from the trolley.
    """

    def __init__(self, links, g: float = STANDARD_GRAVITY):
        links = list(links)
        if not links or not all(isinstance(k, Link) for k in links):
            raise ValueError("links must be a non-empty sequence of Link")
        g = positive("g", g, allow_array=False)
        try:
            shape = np.broadcast_shapes(*[np.shape(getattr(k, f)) for k in links for f in _FIELDS])
        except ValueError:
            raise ValueError("the links' parameters must broadcast together (one batch shape)") from None
        cols = {f: np.stack([np.broadcast_to(getattr(k, f), shape) for k in links], axis=-1)
                for f in _FIELDS}
        self._init(cols, g)
        self._check_every_joint_carries_inertia()

    def _init(self, cols, g):
        low_m, low_c = cols["mass"][..., -1], cols["com"][..., -1]
        if not np.all((low_m > 0) & (low_c > 0)):
            raise ValueError("mass of the lowest link must be > 0 at com > 0 m: a chain needs a "
                             "load below the rope (got mass "
                             f"{float(np.min(low_m))!r} kg at com {float(np.min(low_c))!r} m)")
        for f, v in cols.items():
            v = np.array(v, dtype=float)
            v.setflags(write=False)
            object.__setattr__(self, f"_{f}", v)
        object.__setattr__(self, "g", float(g))

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is immutable")

    def _check_every_joint_carries_inertia(self):
        """Refuse a chain with a joint that has nothing to swing (two massless links meeting
        at a joint with no mass there, say): its mass matrix is singular. The test is on
        the structure, not on the matrix's eigenvalues, so a legitimately tiny rod is not
        taken for a missing one: the arms of the bodies with mass, and the angles of the
        links with inertia, must span every joint angle."""
        n = self.n_links
        # the pattern of the arms (which are zero), with generic values in place of the
        # lengths: its rank is the structural rank, free of the lengths' scales
        generic = np.sqrt(np.arange(2.0, n * n + 2.0)).reshape(n, n)  # no special structure
        pattern = np.where(self._arms() > 0, generic, 0.0)
        rows = np.concatenate([np.where((self._mass > 0)[..., None], pattern, 0.0),
                               np.where((self._inertia > 0)[..., None], np.eye(n), 0.0)], axis=-2)
        s = np.linalg.svd(rows, compute_uv=False)
        if np.all(s[..., -1] > 1e-9 * s[..., 0]):
            return
        raise ValueError("the chain has a joint with nothing to swing (its mass matrix is "
                         "singular): a massless link meets a point mass with nothing at the "
                         "joint between; give the upper link a mass (a hook block) or the "
                         "lower one inertia")

    @classmethod
    def _from_columns(cls, cols, g):
        obj = object.__new__(cls)
        obj._init(cols, g)
        return obj

    # --- constructors for common rigs -------------------------------------------------

    @classmethod
    def point_mass(cls, rope, mass=1.0, g: float = STANDARD_GRAVITY) -> "PendulumChain":
        """A point mass on a rope.

        The rig::

            ===o===
                \\  rope
                 *  mass (kg)
        """
        return PendulumChain([Link(_positive("rope", rope), _mass("mass", mass))], g)

    @classmethod
    def slender(cls, rope, payload_length, payload_mass=1.0, hook_mass=0.0,
                g: float = STANDARD_GRAVITY) -> "PendulumChain":
        """A uniform rigid rod pinned at the hook.

        The rig::

            ===o===
                \\  rope
                 o  hook (hook_mass)
                 |
                 |  rod of payload_length, payload_mass
                 |
        """
        rope, hook_mass = _positive("rope", rope), _mass("hook_mass", hook_mass)
        lp = _positive("payload_length", payload_length)
        m = _mass("payload_mass", payload_mass)
        with np.errstate(over="ignore"):  # an overflowing inertia is refused by Link
            inertia = m * lp * lp / 12.0
        return PendulumChain([Link(rope, hook_mass), Link(lp, m, 0.5 * lp, inertia)], g)

    @classmethod
    def hook_and_load(cls, rope, hook_mass, rigging, load_mass,
                      g: float = STANDARD_GRAVITY) -> "PendulumChain":
        """Two point masses, the classic double pendulum.

        The rig::

            ===o===
                \\  rope
                 *  hook block (hook_mass)
                  \\  rigging (slings)
                   *  load (load_mass)
        """
        return PendulumChain([Link(_positive("rope", rope), _mass("hook_mass", hook_mass)),
                              Link(_positive("rigging", rigging), _mass("load_mass", load_mass))], g)

    @classmethod
    def profile(cls, rope, payload_length, density, hook_mass=0.0, nodes: int = 64,
                g: float = STANDARD_GRAVITY) -> "PendulumChain":
        """A rigid payload with any mass distribution along its axis, pinned at the hook.

        The rig::

            ===o===
                \\  rope
                 o  hook
                 #  s = 0: the payload's top
                 ##   density(s), kg/m (e.g. a tapered monopile)
                 ###  s = payload_length

        ``density``: a callable ``density(s)`` (kg/m, s in m from the payload's top,
        vectorised over s), integrated by ``nodes``-point Gauss-Legendre; or samples
        (kg/m) at evenly spaced points from top to bottom, integrated by Simpson's rule.
        Mass, centre of mass and inertia about it follow from the integrals.
        """
        rope, hook_mass = _positive("rope", rope), _mass("hook_mass", hook_mass)
        lp = _positive("payload_length", payload_length)
        m, c, J = mass_properties(lp, density, count("nodes", nodes, 2, 4096))
        return PendulumChain([Link(rope, hook_mass), Link(lp, m, c, J)], g)

    # --- batch ----------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape."""
        return self._length.shape[:-1]

    @property
    def n_links(self) -> int:
        return self._length.shape[-1]

    @property
    def n_modes(self) -> int:
        return self.n_links

    @property
    def n_states(self) -> int:
        return 2 * self.n_links

    @property
    def links(self) -> tuple[Link, ...]:
        """The links, each with fields of the batch shape."""
        return tuple(Link(*(getattr(self, f"_{f}")[..., j] for f in _FIELDS))
                     for j in range(self.n_links))

    @property
    def rope_length(self):
        """Rope length (link 0), m, batch shape (a float for one crane)."""
        l = self._length[..., 0]
        return float(l) if l.ndim == 0 else l

    @property
    def is_damped(self) -> bool:
        return bool(np.any(self._damping > 0))

    def _columns(self):
        return {f: getattr(self, f"_{f}") for f in _FIELDS}

    def flat(self, shape) -> "PendulumChain":
        """The chain broadcast to batch ``shape`` and flattened to 1-D."""
        n = self.n_links
        cols = {f: np.broadcast_to(v, tuple(shape) + (n,)).reshape(-1, n)
                for f, v in self._columns().items()}
        return type(self)._from_columns(cols, self.g)

    @classmethod
    def concatenate(cls, chains) -> "PendulumChain":
        """One flat batch of several chains' flattened batches, in order.

        Parameters
        ----------
        chains : sequence of PendulumChain
            Chains of the same number of links and gravity.

        Returns
        -------
        PendulumChain
            Batch ``(sum of their sizes,)``.

        Raises
        ------
        ValueError
            No chains, or chains of different links or gravity.
        """
        chains = list(chains)
        if not chains or any(c.n_links != chains[0].n_links or c.g != chains[0].g for c in chains):
            raise ValueError("concatenate needs chains of the same number of links and gravity")
        n = chains[0].n_links
        cols = {f: np.concatenate([getattr(c, f"_{f}").reshape(-1, n) for c in chains])
                for f in _FIELDS}
        return cls._from_columns(cols, chains[0].g)

    def take(self, indices) -> "PendulumChain":
        """The chains at ``indices`` of a flat (1-D) batch."""
        return type(self)._from_columns({f: v[indices] for f, v in self._columns().items()}, self.g)

    def scaled(self, rope_factor=1.0, payload_factor=1.0) -> "PendulumChain":
        """The rope length times ``rope_factor`` and every link below it stretched by
        ``payload_factor`` (lengths and centres scale, masses stay, inertias scale with its
        square); the factors broadcast against the batch into a new batch."""
        rf = np.asarray(rope_factor, float)[..., None]
        pf = np.asarray(payload_factor, float)[..., None]
        n = self.n_links
        first = np.arange(n) == 0
        scale = np.where(first, rf, pf)
        cols = self._columns()
        cols = {"length": cols["length"] * scale, "com": cols["com"] * scale,
                "inertia": cols["inertia"] * np.where(first, 1.0, pf * pf),
                "mass": cols["mass"], "damping": cols["damping"]}
        shape = np.broadcast_shapes(*[v.shape for v in cols.values()])
        cols = {f: np.broadcast_to(v, shape) for f, v in cols.items()}
        return type(self)._from_columns(cols, self.g)

    def varied(self, mass_factor=1.0, zeta=0.0) -> "PendulumChain":
        """The payload's mass, and damping at the rope's joint.

        Parameters
        ----------
        mass_factor : float or array_like
            Every link below the rope carries this times its mass (and inertia): the
            payload against the hook.
        zeta : float or array_like
            Damping ratio of the slowest mode, >= 0, given by viscous damping at the rope's
            joint (replacing any there): ``2 zeta omega_1 M0[0, 0]`` for a point mass
            (``M0`` the mass matrix at rest, ``omega_1`` the undamped frequency), rescaled
            for a chain until the slowest mode's ratio is ``zeta``.

        Returns
        -------
        PendulumChain
            The factors broadcast against the batch into a new batch.
        """
        mf = np.asarray(mass_factor, float)[..., None]
        n = self.n_links
        first = np.arange(n) == 0
        cols = self._columns()
        scale = np.where(first, 1.0, mf)
        cols = {"length": cols["length"], "com": cols["com"], "inertia": cols["inertia"] * scale,
                "mass": cols["mass"] * scale, "damping": cols["damping"]}
        z = np.asarray(zeta, float)
        if np.any(z < 0) or not np.all(np.isfinite(z)):
            raise ValueError(f"zeta must be finite and >= 0 (got {zeta!r})")
        shape = np.broadcast_shapes(*[v.shape for v in cols.values()], z.shape + (n,))
        cols = {f: np.broadcast_to(v, shape).copy() for f, v in cols.items()}
        cols["damping"][..., 0] = 0.0
        bare = type(self)._from_columns(cols, self.g)
        z = np.broadcast_to(z, shape[:-1])
        w1 = bare.natural_frequencies()[..., 0]
        c0 = 2.0 * z * w1 * bare.mass_matrix()[..., 0, 0]  # exact for a point mass
        for _ in range(3 if n > 1 else 0):  # a chain: rescale to the slowest mode's ratio
            cols["damping"][..., 0] = c0
            got = type(self)._from_columns(cols, self.g).damping_ratios()[..., 0]
            c0 = np.where(got > 0, c0 * z / np.where(got > 0, got, 1.0), c0)
        cols["damping"][..., 0] = c0
        return type(self)._from_columns(cols, self.g)

    def kernel_parameters(self, wind_center=None) -> np.ndarray:
        """Rows ``(N, 5 n + 2)`` of a flat batch for the compiled kernel (layout in
        :mod:`antisway.plants.kernel`); ``wind_center`` (m down the lowest link) defaults
        to the lowest link's centre of mass."""
        c = self._columns()
        N = int(np.prod(self.shape, dtype=int))
        n = self.n_links
        arm = c["com"][..., -1] if wind_center is None else \
            np.broadcast_to(np.asarray(wind_center, float), self.shape)
        out = np.empty((N, 5 * n + 2))
        for k, f in enumerate(_FIELDS):
            out[:, k * n:(k + 1) * n] = c[f].reshape(N, n)
        out[:, 5 * n] = self.g
        out[:, 5 * n + 1] = np.reshape(arm, N)
        return out

    def _own_kernel_parameters(self):
        kp = self.__dict__.get("_kp")
        if kp is None:  # immutable chain: compute once
            kp = self.kernel_parameters()
            object.__setattr__(self, "_kp", kp)
        return kp

    # --- linear model -----------------------------------------------------------------

    def _arms(self):
        """a_ij (batch + (n, n)): arm of link j in the position of body i's centre."""
        L, c = self._length, self._com
        n = self.n_links
        i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        return np.where(j < i, L[..., None, :], 0.0) + np.where(j == i, c[..., None, :], 0.0)

    def mass_matrix(self) -> np.ndarray:
        """M0 = mu + diag(J) of the linear model, batch + (n, n), kg m^2."""
        a = self._arms()
        mu = np.einsum("...i,...ij,...ik->...jk", self._mass, a, a)
        return mu + self._inertia[..., None, :] * np.eye(self.n_links)

    def gravity_moments(self) -> np.ndarray:
        """s_j = sum_i m_i a_ij (batch + (n,)), kg m: K = g diag(s), input vector -s."""
        return np.einsum("...i,...ij->...j", self._mass, self._arms())

    def damping_matrix(self) -> np.ndarray:
        """D of the Rayleigh function, batch + (n, n), N m s/rad."""
        d = self._damping
        n = self.n_links
        D = np.zeros(self.shape + (n, n))
        idx = np.arange(n)
        D[..., idx, idx] = d
        D[..., idx[:-1], idx[:-1]] += d[..., 1:]
        D[..., idx[:-1], idx[1:]] = -d[..., 1:]
        D[..., idx[1:], idx[:-1]] = -d[..., 1:]
        return D

    def stiffness_matrix(self) -> np.ndarray:
        """``M0^-1 K`` of ``th'' = -M0^-1 K th - b u`` (batch + (n, n)), 1/s^2."""
        K = self.g * self.gravity_moments()[..., None, :] * np.eye(self.n_links)
        return _solve(self.mass_matrix(), K)

    def input_vector(self) -> np.ndarray:
        """b with ``th'' = ... + b u`` for a trolley acceleration u: ``-M0^-1 s`` (batch + (n,)), rad/m."""
        return -_solve(self.mass_matrix(), self.gravity_moments()[..., None])[..., 0]

    def _eig(self):
        """Frequencies (ascending) and mode shapes from Cholesky-reduced ``eigh``."""
        M = self.mass_matrix()
        Kd = self.g * self.gravity_moments()
        C = np.linalg.cholesky(M)
        Ci = np.linalg.inv(C)
        S = Ci * Kd[..., None, :]
        S = S @ np.swapaxes(Ci, -1, -2)
        w2, W = np.linalg.eigh(0.5 * (S + np.swapaxes(S, -1, -2)))
        V = np.swapaxes(Ci, -1, -2) @ W
        # each shape scaled to a top-link angle of 1; a mode the top link does not take part
        # in (a link far lighter than the rest) is scaled to unit length instead
        top = V[..., :1, :]
        norm = np.linalg.norm(V, axis=-2, keepdims=True)
        return np.sqrt(w2), V / np.where(np.abs(top) > 1e-12 * norm, top, norm)

    def natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies in rad/s, ascending, shape ``batch + (n_modes,)``."""
        return self._eig()[0]

    def mode_shapes(self) -> np.ndarray:
        """Mode shapes, batch + (n, n_modes): column k is mode k (ascending), normalised so
        the rope-angle component is 1 (other rows: link angle / rope angle in that mode)."""
        return self._eig()[1]

    def damping_ratios(self) -> np.ndarray:
        """Modal damping ratios from the damped linear model's eigenvalues, batch + (n_modes,).

        Each complex pair ``lambda`` gives ``zeta = -Re(lambda) / |lambda|``, assigned to
        modes in order of ``|lambda|``; zeros for an undamped chain.
        """
        if not self.is_damped:
            return np.zeros(self.shape + (self.n_modes,))
        A, _ = self.linear_system()
        lam = np.linalg.eigvals(A)
        order = np.argsort(np.abs(lam) + 1e-9 * (lam.imag < 0), axis=-1)
        lam = np.take_along_axis(lam, order, axis=-1)
        n = self.n_modes
        # complex pairs sit next to each other once sorted by modulus: take one of each
        picked = lam[..., ::2][..., :n]
        return -picked.real / np.abs(picked)

    def linear_system(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of ``x' = A x + B u``; A shape ``batch + (2n, 2n)``, B ``batch + (2n,)``."""
        n = self.n_links
        M = self.mass_matrix()
        A = np.zeros(self.shape + (2 * n, 2 * n))
        A[..., :n, n:] = np.eye(n)
        A[..., n:, :n] = -self.stiffness_matrix()
        A[..., n:, n:] = -_solve(M, self.damping_matrix())
        B = np.zeros(self.shape + (2 * n,))
        B[..., n:] = self.input_vector()
        return A, B

    def impulse_modal_coefficients(self) -> np.ndarray:
        """C with ``theta_i(t) = sum_k C[..., i, k] sin(omega_k t)`` for a unit impulse of u.

        The impulse sets ``theta'(0+) = b`` (:meth:`input_vector`); projected on the mode
        shapes V it gives ``C_ik = V_ik (V^-1 b)_k / omega_k`` (rad), batch + (n, n_modes).
        """
        om = self.natural_frequencies()
        V = self.mode_shapes()
        q = np.linalg.solve(V, self.input_vector()[..., None])[..., 0]
        return V * (q / om)[..., None, :]

    def impulse_response(self, t) -> SwingAngles:
        """Linear response to a unit impulse of trolley acceleration (a 1 m/s velocity step).

        Modal superposition, ``theta_i(t) = sum_k C_ik sin(omega_k t)``; arrays of shape
        ``batch + (len(t),)``.
        """
        t = as_time(t)
        om = self.natural_frequencies()
        C = self.impulse_modal_coefficients()
        th = np.einsum("...ik,...kt->...it", C, np.sin(om[..., :, None] * t))
        return self.angles_of(th)

    # --- nonlinear model --------------------------------------------------------------

    def rhs(self, state, accel, rope=None, wind=0.0, wind_center=None) -> np.ndarray:
        """Nonlinear time derivative of ``state`` (batch-broadcast ``(..., 2n)``).

        Parameters
        ----------
        state : array_like, shape ``(..., 2n)``
        accel : float or array_like
            Trolley acceleration, m/s^2, broadcast against ``state[..., 0]``.
        rope : tuple (l, l', l''), optional
            Rope length (m), speed (m/s) and acceleration (m/s^2) now; default the fixed
            rope length.
        wind : float or array_like
            Horizontal force on the lowest link, N, at ``wind_center`` m down it (default
            its centre of mass).

        Returns
        -------
        ndarray, shape ``broadcast + (2n,)``
        """

        state = np.asarray(state)
        dtype = complex if (np.iscomplexobj(state) or np.iscomplexobj(accel)
                            or np.iscomplexobj(wind) or np.iscomplexobj(rope)) else float
        state = state.astype(dtype)
        n = self.n_links
        if state.shape[-1:] != (2 * n,):
            raise ValueError(f"state must have shape (..., {2 * n}) (got {state.shape})")
        l_now = self._length[..., 0] if rope is None else rope[0]
        ld, ldd = (0.0, 0.0) if rope is None else (rope[1], rope[2])
        shape = np.broadcast_shapes(self.shape, state.shape[:-1], np.shape(accel),
                                    np.shape(l_now), np.shape(ld), np.shape(ldd), np.shape(wind))
        N = int(np.prod(shape, dtype=int))
        inputs = np.stack([np.broadcast_to(np.asarray(v, dtype), shape).reshape(N)
                           for v in (accel, l_now, ld, ldd, wind)], axis=-1)
        if wind_center is None and shape == self.shape:
            params = self._own_kernel_parameters()
        else:
            params = self.flat(shape).kernel_parameters(
                None if wind_center is None else np.broadcast_to(wind_center, shape).ravel())
        y = np.ascontiguousarray(np.broadcast_to(state, shape + (2 * n,)).reshape(N, 2 * n))
        from .kernel import (  # numba: compiled only when first used
            chain_rhs_batch,
            links_tag,
        )
        return chain_rhs_batch(links_tag(n), params, y, np.ascontiguousarray(inputs)).reshape(shape + (2 * n,))

    def payload_arms(self) -> np.ndarray:
        """Arms of each link in the position of the lowest body's centre, batch + (n,), m.

        The lowest body's centre sits at ``sum_j a_j (sin th_j, -cos th_j)`` below the
        trolley: ``a_j`` is link j's length above it, and its own centre's distance for the
        lowest link.
        """
        return self._arms()[..., -1, :]

    def payload_angle(self, *link_angles, rope_length=None, gradient: bool = False):
        """Angle of the lowest link's centre of mass seen from the trolley, rad.

        ``link_angles``: one array per link (``theta1``, ``theta2``, ...), batch-leading,
        any trailing (time) axes; ``rope_length`` (m) broadcasts like them (default fixed).
        Computed in the rope's frame, ``th_0 + atan2(sum a_j sin(th_j - th_0),
        sum a_j cos(th_j - th_0))``. With ``gradient``, also d theta3 / d theta_j as a
        list (one array per link).
        """
        n = self.n_links
        if len(link_angles) != n:
            raise ValueError(f"payload_angle needs {n} link angle arrays (got {len(link_angles)})")
        th = [np.asarray(a, float) for a in link_angles]
        extra = max(a.ndim for a in th) - len(self.shape)
        arms = self.payload_arms()
        arms = arms.reshape(self.shape + (1,) * max(extra, 0) + (n,))
        a = [arms[..., j] for j in range(n)]
        if rope_length is not None:
            a[0] = a[0] * np.asarray(rope_length, float) / self._length[..., 0].reshape(
                self.shape + (1,) * max(extra, 0))
        X = 0.0
        Y = a[0]
        rot = []  # sin and cos of each link's angle relative to the rope
        for j in range(1, n):
            d = th[j] - th[0]
            sd, cd = np.sin(d), np.cos(d)
            rot.append((sd, cd))
            X = X + a[j] * sd
            Y = Y + a[j] * cd
        theta3 = th[0] + np.arctan2(X, Y)
        if not gradient:
            return theta3
        inv_R2 = 1.0 / (X * X + Y * Y)
        grads = [a[0] * Y * inv_R2]
        for j, (sd, cd) in enumerate(rot, start=1):
            grads.append(a[j] * (cd * Y + sd * X) * inv_R2)
        return theta3, grads

    def angles_of(self, link_angles, rope_length=None) -> SwingAngles:
        """SwingAngles of link angles shaped ``batch + (n, ...)`` (link axis after the batch)."""
        th = np.asarray(link_angles, float)
        k = len(self.shape)
        per_link = [np.take(th, j, axis=k) for j in range(self.n_links)]
        return SwingAngles(per_link[0], per_link[-1],
                           self.payload_angle(*per_link, rope_length=rope_length))

    def angles(self, state) -> SwingAngles:
        """Swing angles of states shaped ``batch + (2n, n_time)`` (state axis second last)."""
        state = np.asarray(state, float)
        return self.angles_of(state[..., :self.n_links, :])

    def energy(self, state) -> np.ndarray:
        """Kinetic plus potential energy with the trolley at rest and a fixed rope, J.

        ``state`` shape ``(..., 2n)``; the potential is zero at the suspension point.
        """
        state = np.asarray(state, float)
        n = self.n_links
        th, om = state[..., :n], state[..., n:]
        a = self._arms()
        m, J = self._mass, self._inertia
        vx = np.einsum("...ij,...j->...i", a, om * np.cos(th))
        vy = np.einsum("...ij,...j->...i", a, om * np.sin(th))
        y = -np.einsum("...ij,...j->...i", a, np.cos(th))
        return np.sum(0.5 * m * (vx * vx + vy * vy) + 0.5 * J * om * om + m * self.g * y, axis=-1)

    def describe(self) -> str:
        L = self._length
        return (f"{self.n_links}-link pendulum chain: link lengths {np.round(L, 6).tolist()} m, "
                f"masses {np.round(self._mass, 6).tolist()} kg")


def _solve(M, rhs):
    """``M^-1 rhs`` with one step of iterative refinement: mass matrices of long ropes with
    short payloads are badly conditioned, and the refinement keeps exact zeros near zero."""
    x = np.linalg.solve(M, rhs)
    return x + np.linalg.solve(M, rhs - M @ x)


def mass_properties(payload_length, density, nodes: int = 64):
    """Mass, centre of mass and inertia of a straight payload with a linear density.

    Parameters
    ----------
    payload_length : float or array_like
        Length, m, > 0; its shape is the batch shape of the results.
    density : callable or array_like
        ``density(s)`` in kg/m at ``s`` m from the payload's top (vectorised over s),
        integrated by Gauss-Legendre; or samples at evenly spaced points from top to bottom
        (kg/m, at least 3), integrated by Simpson's rule.
    nodes : int
        Gauss-Legendre nodes for a callable density.

    Returns
    -------
    mass : ndarray
        kg.
    com : ndarray
        Centre of mass, m from the top.
    inertia : ndarray
        About the centre of mass, kg m^2.

    Raises
    ------
    ValueError
        A non-finite or negative density, or no mass at all.
    """
    lp = np.asarray(payload_length, float)
    if callable(density):
        x, w = np.polynomial.legendre.leggauss(int(nodes))
        s = 0.5 * lp[..., None] * (x + 1.0)
        rho = np.asarray(density(s), float)
        wts = 0.5 * lp[..., None] * w
    else:
        from scipy.integrate import simpson  # scipy.integrate: slow to import

        rho = _array("density", density)
        if rho.ndim != 1 or rho.size < 3:
            raise ValueError(f"density samples must be a 1-D array of at least 3 values "
                             f"(got shape {rho.shape})")
        s = lp[..., None] * np.linspace(0.0, 1.0, rho.size)
        rho = np.broadcast_to(rho, s.shape)
    if not np.all(np.isfinite(rho)) or np.any(rho < 0):
        raise ValueError("density must be finite and >= 0 kg/m along the payload")
    if callable(density):
        def integrate(f):
            return np.sum(f * wts, axis=-1)
    else:
        def integrate(f):
            return simpson(f, x=s, axis=-1)
    m = integrate(rho)
    if not np.all(m > 0):
        raise ValueError("density must give the payload a mass > 0 kg")
    c = integrate(rho * s) / m
    J = integrate(rho * (s - c[..., None]) ** 2)
    return m, c, J
