"""The rope-following shaper's tables and its sample-by-sample stream.

:class:`FollowingModes` holds each mode's frequency over rope length and its single-mode
shaper as phases; :class:`FollowingStream` applies them one sample at a time, reading the
measured rope length (see :mod:`antisway.rope_following` for the method, and the offline
shaping of a planned move).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .._validate import count, positive
from .catalogue import design
from .following_kernel import push_rope, push_rope_compiled, terms_needed

__all__ = ["ADIABATIC_EXPONENT", "FollowingModes", "FollowingStream"]

#: Amplitude weight of an impulse reading the input at rope length l: l ** ADIABATIC_EXPONENT.
ADIABATIC_EXPONENT = 0.25


@dataclass(frozen=True, eq=False)
class FollowingModes:
    """What a streaming shaper needs to follow the rope: each mode's frequency over rope
    length, and each mode's single-mode shaper as phases.

    Parameters
    ----------
    ropes : ndarray, shape (points,)
        Rope lengths of the frequency table, m, ascending.
    omegas : ndarray, shape (points, modes)
        Natural frequencies at those lengths, rad/s.
    phases : ndarray, shape (modes, impulses)
        Each mode's impulses as phase after the input, rad, ascending from 0.
    amplitudes : ndarray, shape (modes, impulses)
        Their amplitudes (each row sums to 1).
    weighting : bool
        Weight impulses for the swing's change of amplitude with rope length.
    """

    ropes: np.ndarray
    omegas: np.ndarray
    phases: np.ndarray
    amplitudes: np.ndarray
    weighting: bool = True

    @classmethod
    def from_crane(cls, crane, rope_min: float, rope_max: float, family: str = "zvd",
                   zeta: float = 0.0, vtol: float = 0.05, points: int = 33,
                   weighting: bool = True) -> "FollowingModes":
        """Tabulate a crane's modes over its hoisting range.

        Parameters
        ----------
        crane : PendulumChain
            One crane; its rope length is scaled over the range.
        rope_min, rope_max : float
            m, ``0 < rope_min <= rope_max``.
        family : str
            The single-mode shaper family, designed at ``rope_min`` (its phases are the
            same at every length for an undamped design).
        zeta, vtol : float
        points : int
            Table points, in [2, 1000].
        weighting : bool

        Returns
        -------
        FollowingModes
        """
        lo = positive("rope_min", rope_min, allow_array=False)
        hi = positive("rope_max", rope_max, allow_array=False)
        if hi < lo:
            raise ValueError(f"rope_max must be >= rope_min (got {lo!r} .. {hi!r})")
        ropes = np.linspace(lo, hi, count("points", points, 2, 1000)) if hi > lo else np.array([lo, lo * (1 + 1e-9)])
        l0 = float(np.asarray(crane.rope_length))
        omegas = np.atleast_2d(np.asarray(crane.scaled(ropes / l0).natural_frequencies()))
        if omegas.shape[0] != ropes.size:
            omegas = omegas.T
        shapers = [design(family, float(w), zeta, vtol) for w in omegas[0]]
        n = max(len(s) for s in shapers)
        phases = np.zeros((len(shapers), n))
        amps = np.zeros((len(shapers), n))
        for k, s in enumerate(shapers):
            phases[k, :len(s)] = s.modes[0][0] * s.times
            phases[k, len(s):] = phases[k, len(s) - 1]
            amps[k, :len(s)] = s.amplitudes
        return cls(ropes, omegas, phases, amps, weighting)

    @property
    def n_modes(self) -> int:
        return self.omegas.shape[1]

    def omega_at(self, rope: float) -> list:
        """Each mode's frequency at ``rope`` m (linear in the table, clamped), rad/s."""
        r = min(max(rope, float(self.ropes[0])), float(self.ropes[-1]))
        k = 0
        while k < self.ropes.size - 2 and float(self.ropes[k + 1]) <= r:
            k += 1
        w = (r - float(self.ropes[k])) / (float(self.ropes[k + 1]) - float(self.ropes[k]))
        return [(1 - w) * float(self.omegas[k, m]) + w * float(self.omegas[k + 1, m])
                for m in range(self.n_modes)]

    def longest_delay(self, dt: float) -> int:
        """Samples of history the cascade can reach back, at the longest rope."""
        slowest = self.omegas.min(axis=0)
        return int(np.ceil(float(np.sum(self.phases[:, -1] / slowest)) / dt)) + 2


class FollowingStream:
    """The rope-following shaper, one sample at a time (used by ``StreamingShaper.push``).

    The arithmetic is :func:`~antisway.shapers.following_kernel.push_rope`, the same
    operations in the same order as the generated C ``antisway_push_rope``, so the two
    agree to rounding; numba's compilation of it runs unless ``compiled=False``.

    Parameters
    ----------
    modes : FollowingModes
    dt : float
        Sample time, s.
    compiled : bool, optional
        Run numba's compiled kernel (the default), or the Python function as it reads.
    """

    def __init__(self, modes: FollowingModes, dt: float, compiled: bool = True):
        self.modes = modes
        self.dt = positive("dt", dt, allow_array=False)
        self.size = modes.longest_delay(self.dt) + 4
        self.x = np.zeros(self.size)
        self.rope = np.zeros(self.size)
        self.phase = np.zeros((modes.n_modes, self.size))
        self.omega_prev = np.zeros(modes.n_modes)
        self.n = 0
        terms = terms_needed(modes.amplitudes)
        self._pos, self._wt = np.zeros((2, terms)), np.zeros((2, terms))
        self._tables = (np.ascontiguousarray(modes.ropes, dtype=float),
                        np.ascontiguousarray(modes.omegas, dtype=float),
                        np.ascontiguousarray(modes.phases, dtype=float),
                        np.ascontiguousarray(modes.amplitudes, dtype=float),
                        bool(modes.weighting), float(ADIABATIC_EXPONENT))
        self._push = _compiled_push() if compiled else push_rope

    def push(self, value: float, rope: float) -> float:
        """One input sample (the set-point) and the rope length now (m); one output.

        A rope reading that is not finite is taken as the last one pushed (the longest
        rope of the table before any), and every reading is clamped to the table's range,
        so no reading makes the output undefined.
        """
        m, n = self.modes, self.n
        if not math.isfinite(rope):
            rope = float(self.rope[(n - 1) % self.size]) if n > 0 else float(m.ropes[-1])
        rope = min(max(float(rope), float(m.ropes[0])), float(m.ropes[-1]))
        y = self._push(self.x, self.rope, self.phase, self.omega_prev, n, float(value), rope,
                       self.dt, *self._tables, self._pos, self._wt)
        self.n = n + 1
        return float(y)


@functools.lru_cache(maxsize=1)
def _compiled_push():
    return push_rope_compiled()
