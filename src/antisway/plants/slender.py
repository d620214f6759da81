"""A rigid vertical slender payload: massless rope plus a uniform rigid rod.

Derivation (Lagrange, per unit payload mass m, trolley position x(t) prescribed and its
acceleration u = x'' the input). The rope end is ``A = (x + l sin th1, -l cos th1)``,
the rod's centre ``B = A + (lp/2)(sin th2, -cos th2)``, the rod's inertia about its
centre ``m lp^2 / 12``. Then::

    T/m = 1/2 |B'|^2 + lp^2/24 th2'^2,   V/m = -g (l cos th1 + lp/2 cos th2)

and the Euler-Lagrange equations, divided by ``m l`` and ``m lp / 3``, are::

    l th1'' + (lp/2) [cos(th1-th2) th2'' + sin(th1-th2) th2'^2] + cos(th1) u + g sin(th1) = 0
    (3l/2) [cos(th1-th2) th1'' - sin(th1-th2) th1'^2] + lp th2'' + (3/2) cos(th2) u
        + (3g/2) sin(th2) = 0

The ``x' th'`` and ``th1' th2'`` products of the paper's Eq. 5 cancel between
``d/dt dT/dq'`` and ``dT/dq``; they do not appear here. The payload mass cancels.
Linearised about rest::

    th1'' = -u/l - (4g/l) th1 + (3g/l) th2,    th2'' = (6g/lp)(th1 - th2)

with ``omega^2 = (g/2)[(4/l + 6/lp) -+ sqrt((4/l + 6/lp)^2 - 24/(l lp))]``.
"""
from __future__ import annotations

import numpy as np

from .._validate import positive
from .base import STANDARD_GRAVITY
from .chain import Link, PendulumChain

__all__ = ["SlenderPayloadCrane"]


class SlenderPayloadCrane(PendulumChain):
    """A rigid uniform rod hanging from a rope under a trolley (the paper's model).

    The two-link :class:`PendulumChain` ``PendulumChain.slender(rope_length,
    payload_length, payload_mass)`` (a massless hook; the payload mass cancels from the
    swing) with its closed-form frequencies and mode shapes. State ``[theta1, theta2,
    theta1_dot, theta2_dot]`` (rad, rad/s): rope angle and rod angle from the downward
    vertical, positive in +x.

    Mode numbering: mode 1 is the lower frequency. The paper calls the *higher* root omega1
    and the lower omega2, so paper ``omega1`` = our mode 2 (and the paper's factor a1
    scales our mode 2).

    Parameters
    ----------
    rope_length, payload_length : float or array_like
        m, > 0; arrays broadcast together into a batch of cranes.
    g : float
        Gravity, m/s^2.
    payload_mass : float or array_like
        kg.

    Raises
    ------
    ValueError
        A length, mass or gravity that is not finite and positive.
    """

    def __init__(self, rope_length, payload_length, g: float = STANDARD_GRAVITY, payload_mass=1.0):
        l = positive("rope_length", rope_length)
        lp = positive("payload_length", payload_length)
        try:
            np.broadcast_shapes(np.shape(l), np.shape(lp))
        except ValueError:
            raise ValueError(
                f"rope_length (shape {np.shape(l)}) and payload_length (shape {np.shape(lp)}) "
                "must broadcast together") from None
        lp = np.asarray(lp)
        m = np.asarray(positive("payload_mass", payload_mass))
        with np.errstate(over="ignore"):  # an overflowing inertia is refused by Link
            inertia = m * lp * lp / 12.0
        super().__init__([Link(l, 0.0), Link(lp, m, 0.5 * lp, inertia)], g)

    @property
    def payload_length(self):
        """Rod length, m (batch shape; a float for one crane)."""
        lp = self._length[..., 1]
        return float(lp) if lp.ndim == 0 else lp

    def natural_frequencies(self) -> np.ndarray:
        """Both natural frequencies in rad/s, ascending, shape ``batch + (2,)``.

        The low root uses ``2 det / (tr + sqrt(disc))`` to avoid cancellation.
        """
        l, lp = self._length[..., 0], self._length[..., 1]
        g = self.g
        tr = g * (4.0 / l + 6.0 / lp)
        det = 6.0 * g * g / (l * lp)
        # disc = tr^2 - 4 det written as a sum of positive terms: never zero.
        disc = g * g * (16.0 / l**2 + 24.0 / (l * lp) + 36.0 / lp**2)
        high = 0.5 * (tr + np.sqrt(disc))
        low = det / high
        return np.sqrt(np.stack([low, high], axis=-1))

    def mode_shapes(self) -> np.ndarray:
        """Eigenvectors of K, shape ``batch + (2, 2)``: column k is mode k (ascending).

        Normalised so the rope-angle component is 1; the second row is then the ratio
        ``theta2 / theta1`` in that mode: positive (rod swings with the rope) for mode 1,
        negative (rod swings against it) for mode 2.
        """
        l = self._length[..., 0]
        om2 = self.natural_frequencies() ** 2
        V = np.empty(self.shape + (2, 2))
        V[..., 0, :] = 1.0
        V[..., 1, :] = (4 * self.g - om2 * l[..., None]) / (3 * self.g)
        return V

    def describe(self) -> str:
        return (f"slender-payload crane: rope l = {np.asarray(self.rope_length)} m, "
                f"payload lp = {np.asarray(self.payload_length)} m")
