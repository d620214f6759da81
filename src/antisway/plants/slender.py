"""A rigid vertical slender payload: massless rope plus a uniform rigid rod.

Derivation (Lagrange, per unit payload mass m, trolley position x(t) prescribed and its
acceleration u = x'' the input). The rope end is ``A = (x + l sin th1, -l cos th1)``,
the rod's centre ``B = A + (lp/2)(sin th2, -cos th2)``, the rod's inertia about its
centre ``m lp^2 / 12``. Then

    T/m = 1/2 |B'|^2 + lp^2/24 th2'^2,   V/m = -g (l cos th1 + lp/2 cos th2)

and the Euler-Lagrange equations, divided by ``m l`` and ``m lp / 3``, are

    l th1'' + (lp/2) [cos(th1-th2) th2'' + sin(th1-th2) th2'^2] + cos(th1) u + g sin(th1) = 0
    (3l/2) [cos(th1-th2) th1'' - sin(th1-th2) th1'^2] + lp th2'' + (3/2) cos(th2) u
        + (3g/2) sin(th2) = 0

The ``x' th'`` and ``th1' th2'`` products of the paper's Eq. 5 cancel between
``d/dt dT/dq'`` and ``dT/dq``; they do not appear here. The payload mass cancels.
Linearised about rest:

    th1'' = -u/l - (4g/l) th1 + (3g/l) th2,    th2'' = (6g/lp)(th1 - th2)

with ``omega^2 = (g/2)[(4/l + 6/lp) -+ sqrt((4/l + 6/lp)^2 - 24/(l lp))]``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import positive
from .base import STANDARD_GRAVITY, SwingAngles, as_time


@dataclass(frozen=True, eq=False)
class SlenderPayloadCrane:
    """Rigid rod of length ``payload_length`` (m) hanging from a rope of ``rope_length`` (m).

    State ``[theta1, theta2, theta1_dot, theta2_dot]`` (rad, rad/s): rope angle and rod
    angle from the downward vertical, positive in +x. Input: trolley acceleration
    (m/s^2). Lengths may be arrays, broadcast together into a batch of cranes.

    Mode numbering: mode 1 is the lower frequency. The paper calls the *higher* root
    omega1 and the lower omega2, so paper ``omega1`` = our mode 2, paper ``omega2`` =
    our mode 1 (and the paper's factor a1 scales our mode 2).
    """

    rope_length: np.ndarray | float
    payload_length: np.ndarray | float
    g: float = STANDARD_GRAVITY

    def __post_init__(self):
        l = positive("rope_length", self.rope_length)
        lp = positive("payload_length", self.payload_length)
        try:
            np.broadcast_shapes(np.shape(l), np.shape(lp))
        except ValueError:
            raise ValueError(
                f"rope_length (shape {np.shape(l)}) and payload_length (shape {np.shape(lp)}) "
                "must broadcast together") from None
        object.__setattr__(self, "rope_length", l)
        object.__setattr__(self, "payload_length", lp)
        object.__setattr__(self, "g", positive("g", self.g, allow_array=False))

    @property
    def shape(self) -> tuple[int, ...]:
        return np.broadcast_shapes(np.shape(self.rope_length), np.shape(self.payload_length))

    @property
    def n_states(self) -> int:
        return 4

    @property
    def n_modes(self) -> int:
        return 2

    def _lengths(self):
        l, lp = np.broadcast_arrays(np.asarray(self.rope_length, float),
                                    np.asarray(self.payload_length, float))
        return l, lp

    def natural_frequencies(self) -> np.ndarray:
        """Both natural frequencies in rad/s, ascending, shape ``batch + (2,)``.

        The low root uses ``2 det / (tr + sqrt(disc))`` to avoid cancellation.
        """
        l, lp = self._lengths()
        g = self.g
        tr = g * (4.0 / l + 6.0 / lp)
        det = 6.0 * g * g / (l * lp)
        # disc = tr^2 - 4 det written as a sum of positive terms: never zero.
        disc = g * g * (16.0 / l**2 + 24.0 / (l * lp) + 36.0 / lp**2)
        root = np.sqrt(disc)
        high = 0.5 * (tr + root)
        low = det / high
        return np.sqrt(np.stack([low, high], axis=-1))

    def stiffness_matrix(self) -> np.ndarray:
        """K of the linear model ``theta'' = -K theta - b u``, shape ``batch + (2, 2)``, 1/s^2."""
        l, lp = self._lengths()
        g = self.g
        K = np.empty(l.shape + (2, 2))
        K[..., 0, 0] = 4 * g / l
        K[..., 0, 1] = -3 * g / l
        K[..., 1, 0] = -6 * g / lp
        K[..., 1, 1] = 6 * g / lp
        return K

    def mode_shapes(self) -> np.ndarray:
        """Eigenvectors of K, shape ``batch + (2, 2)``: column k is mode k (ascending).

        Normalised so the rope-angle component is 1; the second row is then the ratio
        ``theta2 / theta1`` in that mode: positive (rod swings with the rope) for mode 1,
        negative (rod swings against it) for mode 2.
        """
        l, lp = self._lengths()
        om2 = self.natural_frequencies() ** 2
        ratio = (4 * self.g - om2 * l[..., None]) / (3 * self.g)
        V = np.empty(l.shape + (2, 2))
        V[..., 0, :] = 1.0
        V[..., 1, :] = ratio
        return V

    def linear_system(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of ``x' = A x + B u``; A shape ``batch + (4, 4)``, B ``batch + (4,)``."""
        l, lp = self._lengths()
        A = np.zeros(l.shape + (4, 4))
        A[..., 0, 2] = 1.0
        A[..., 1, 3] = 1.0
        A[..., 2:, :2] = -self.stiffness_matrix()
        B = np.zeros(l.shape + (4,))
        B[..., 2] = -1.0 / l
        return A, B

    def rhs(self, state, accel) -> np.ndarray:
        """Time derivative of ``state`` (shape ``(..., 4)``) under the full nonlinear model.

        ``accel`` (m/s^2) broadcasts against ``state[..., 0]``; so do the crane's lengths.
        """
        state = np.asarray(state)
        th1, th2, w1, w2 = (state[..., i] for i in range(4))
        dd1, dd2 = self._accelerations(th1, th2, w1, w2, np.asarray(accel))
        return np.stack(np.broadcast_arrays(w1, w2, dd1, dd2), axis=-1)

    def rhs_columns(self, y: np.ndarray, u) -> np.ndarray:
        """Nonlinear derivative in state-first layout: ``y`` shape ``(4, N)`` for a flat batch
        of N cranes (lengths of shape ``(N,)`` or scalar), ``u`` scalar or ``(N,)``."""
        return self.column_rhs()(y, u)

    def column_rhs(self):
        """A fast ``f(y, u)`` for integrators: state-first ``y`` of shape ``(4, N)``.

        Both equations are evaluated as rows of (2, N) arrays with the length factors
        precomputed, so one call is about 25 numpy operations (the hot path of
        :func:`antisway.simulate.simulate`).
        """
        l, lp = self._lengths()
        g = self.g
        coef_w = np.stack([-0.5 * lp, 1.5 * l])  # multiplies s12 * [w2^2, w1^2]
        inv_len = np.stack([1.0 / l, 1.0 / lp])
        coef_u = np.array([[1.0], [1.5]])
        coef_g = np.array([[g], [1.5 * g]])
        coef_m = np.array([[0.5], [1.5]])

        def f(y, u):
            sn = np.sin(y[:2])
            cs = np.cos(y[:2])
            c12 = cs[0] * cs[1] + sn[0] * sn[1]
            s12 = sn[0] * cs[1] - cs[0] * sn[1]
            w = y[2:]
            force = (w[::-1] * w[::-1]) * coef_w
            force *= s12
            force -= cs * (coef_u * u)
            force -= coef_g * sn
            inv = 1.0 / (1.0 - 0.75 * c12 * c12)
            out = np.empty_like(y)
            out[:2] = w
            acc = force - coef_m * (c12 * force[::-1])
            acc *= inv_len
            acc *= inv
            out[2:] = acc
            return out

        return f

    def _accelerations(self, th1, th2, w1, w2, u):
        return self._accelerations_sc(np.sin(th1), np.cos(th1), np.sin(th2), np.cos(th2),
                                      w1, w2, u)

    def _accelerations_sc(self, s1, c1, s2, c2, w1, w2, u):
        """Angular accelerations from the 2x2 mass matrix solved in closed form."""
        l, lp = self.rope_length, self.payload_length
        g = self.g
        c12 = c1 * c2 + s1 * s2
        s12 = s1 * c2 - c1 * s2
        # M [th1'', th2''] = f with M = [[l, lp/2 c12], [3l/2 c12, lp]]
        f1 = -0.5 * lp * s12 * w2 * w2 - c1 * u - g * s1
        f2 = 1.5 * l * s12 * w1 * w1 - 1.5 * c2 * u - 1.5 * g * s2
        inv = 1.0 / (1.0 - 0.75 * c12 * c12)
        dd1 = (f1 - 0.5 * c12 * f2) * inv / l
        dd2 = (f2 - 1.5 * c12 * f1) * inv / lp
        return dd1, dd2

    def take(self, indices) -> "SlenderPayloadCrane":
        """The cranes at ``indices`` of a flat (1-D) batch."""
        l, lp = self._lengths()
        return SlenderPayloadCrane(l[indices], lp[indices], self.g)

    def flat(self, shape) -> "SlenderPayloadCrane":
        """The crane broadcast to batch ``shape`` and flattened to 1-D."""
        return SlenderPayloadCrane(np.broadcast_to(self.rope_length, shape).ravel(),
                                   np.broadcast_to(self.payload_length, shape).ravel(), self.g)

    def impulse_modal_coefficients(self) -> np.ndarray:
        """C with ``theta_i(t) = sum_k C[..., i, k] sin(omega_k t)`` for a unit impulse of u.

        A unit impulse of trolley acceleration sets ``theta'(0+) = (-1/l, 0)``; projecting
        it on the mode shapes gives C (rad), shape ``batch + (2, 2)`` (angles x modes).
        """
        l, _ = self._lengths()
        om = self.natural_frequencies()
        V = self.mode_shapes()
        r1, r2 = V[..., 1, 0], V[..., 1, 1]
        # c1 v1 + c2 v2 = (-1/l, 0) with v_k = (1, r_k)
        c_low = -r2 / (l * (r2 - r1))
        c_high = r1 / (l * (r2 - r1))
        coeff = np.stack([c_low, c_high], axis=-1) / om  # batch + (2,)
        return V * coeff[..., None, :]

    def impulse_response(self, t) -> SwingAngles:
        """Linear response to a unit impulse of trolley acceleration (a 1 m/s velocity step).

        Modal superposition in closed form (the paper's Eqs. 10-11, re-derived):
        ``theta_i(t) = sum_k C_ik sin(omega_k t)`` with C from
        :meth:`impulse_modal_coefficients`. Arrays of shape ``batch + (len(t),)``.
        """
        t = as_time(t)
        om = self.natural_frequencies()
        C = self.impulse_modal_coefficients()
        s = np.sin(om[..., :, None] * t)  # batch + (2 modes, nt)
        th = np.einsum("...ik,...kt->...it", C, s)
        th1, th2 = th[..., 0, :], th[..., 1, :]
        return SwingAngles(th1, th2, self._payload_angle_t(th1, th2))

    def _payload_angle_t(self, th1, th2):
        l, lp = self._lengths()
        return self.payload_angle_with(l[..., None], lp[..., None], th1, th2)

    @staticmethod
    def payload_angle_with(l, lp, theta1, theta2) -> np.ndarray:
        """theta3 for explicit lengths (broadcast), rad."""
        # rotated into the rope's frame: theta1 + atan2(h sin d, l + h cos d), d = th2 - th1;
        # the same angle as atan2(l sin th1 + h sin th2, l cos th1 + h cos th2)
        d = np.asarray(theta2) - theta1
        h = 0.5 * lp
        return theta1 + np.arctan2(h * np.sin(d), l + h * np.cos(d))

    def payload_angle(self, theta1, theta2=None) -> np.ndarray:
        """Angle of the rod's centre of mass seen from the trolley, rad.

        ``theta3 = atan((l sin th1 + lp/2 sin th2) / (l cos th1 + lp/2 cos th2))``;
        the lengths broadcast against the leading dimensions of the angles.
        """
        if theta2 is None:
            raise ValueError("theta2 is required for a slender payload")
        l, lp = self._lengths()
        th1, th2 = np.asarray(theta1), np.asarray(theta2)
        extra = th1.ndim - l.ndim
        if extra > 0:
            l = l.reshape(l.shape + (1,) * extra)
            lp = lp.reshape(lp.shape + (1,) * extra)
        return self.payload_angle_with(l, lp, th1, th2)

    def angles(self, state) -> SwingAngles:
        """Swing angles of states shaped ``batch + (4, n_time)`` (state axis second last)."""
        state = np.asarray(state)
        th1, th2 = state[..., 0, :], state[..., 1, :]
        return SwingAngles(th1, th2, self.payload_angle(th1, th2))

    def energy(self, state) -> np.ndarray:
        """Energy per unit payload mass with the trolley at rest, J/kg; state ``(..., 4)``."""
        state = np.asarray(state)
        th1, th2, w1, w2 = (state[..., i] for i in range(4))
        l, lp = self.rope_length, self.payload_length
        T = 0.5 * (l * l * w1 * w1 + lp * lp / 3.0 * w2 * w2 + l * lp * np.cos(th1 - th2) * w1 * w2)
        V = -self.g * (l * np.cos(th1) + 0.5 * lp * np.cos(th2))
        return T + V

    def scaled(self, rope_factor=1.0, payload_factor=1.0) -> "SlenderPayloadCrane":
        """A crane with both lengths multiplied by the given factors (broadcast)."""
        return SlenderPayloadCrane(np.asarray(self.rope_length) * np.asarray(rope_factor),
                                   np.asarray(self.payload_length) * np.asarray(payload_factor),
                                   self.g)

    def describe(self) -> str:
        return (f"slender-payload crane: rope l = {np.asarray(self.rope_length)} m, "
                f"payload lp = {np.asarray(self.payload_length)} m")
