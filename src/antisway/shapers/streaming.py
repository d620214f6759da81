"""Causal, sample-by-sample shaping for a drive or PLC, and rope-length shaper tables.

:class:`StreamingShaper` filters a command sampled every ``dt`` s (operator joystick or
PLC velocity set-point) through a digital shaper: ``y[n] = sum_k g_k x[n - d_k]``, with
the inputs kept in a ring buffer.

Changing the shaper (a new rope length while hoisting) without a jump. Every input
sample is a unit of commanded motion that the shaper spreads over its delays; because a
shaper's gains sum to 1, each input is emitted exactly once in total. Swapping the gains
abruptly would re-spread inputs already half emitted, and the integral of the output
(the position actually commanded) would jump. So a change starts a new *generation*: the
inputs received before the change are finished by the shaper that started them, the
inputs from the change on go through the new one. The sum of all outputs therefore
always equals the sum of all inputs: the commanded position never jumps, and the move
ends where the operator asked.

The price is a short transient when the new shaper is *shorter* (rope hoisted in): the
motion the old shaper still held is released earlier, and for the few samples by which
the delays differ both shapers' impulses overlap, so the output can exceed the input's
range by up to the largest gain (0.5 for ZVD; total extra displacement ``gain x delay
difference x input``). Changing to a longer shaper never overshoots. Keep that margin on
the drive's speed limit, or change the shaper in small steps. A generation is dropped once its last input has left its
longest delay; ``max_generations`` bounds how many can overlap (change the shaper at most
every ``max_delay / max_generations`` samples or raise it).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .._validate import finite_vector, positive
from .digital import discretize
from .following import FollowingStream
from .shaper import Shaper

__all__ = ["DigitalFilter", "StreamingShaper", "ShaperTable"]


@dataclass(frozen=True, eq=False)
class DigitalFilter:
    """A shaper as integer delays and gains at a sample time.

    Parameters
    ----------
    delays : array_like of int, shape (n,)
        Delays, samples, ascending, >= 0.
    gains : array_like, shape (n,)
        Gains (sum 1).
    dt : float
        Sample time, s, > 0.

    Raises
    ------
    ValueError
        Delays not ascending non-negative integers, gains not finite or of another length,
        or ``dt`` not > 0.
    """

    delays: np.ndarray
    gains: np.ndarray
    dt: float

    def __post_init__(self):
        delays = finite_vector("delays", self.delays)
        if np.any(delays < 0) or np.any(delays != np.rint(delays)) or np.any(np.diff(delays) < 0):
            raise ValueError("delays must be ascending non-negative integers (samples)")
        gains = finite_vector("gains", self.gains)
        if gains.shape != delays.shape:
            raise ValueError(f"gains must have one entry per delay (got {gains.size} gains for "
                             f"{delays.size} delays)")
        object.__setattr__(self, "delays", delays.astype(int))
        object.__setattr__(self, "gains", gains)
        object.__setattr__(self, "dt", positive("dt", self.dt, allow_array=False))

    @classmethod
    def from_shaper(cls, shaper: Shaper, dt: float) -> "DigitalFilter":
        d = discretize(shaper, dt)
        return cls(np.rint(d.times / dt).astype(int), d.amplitudes.copy(), float(dt))

    @property
    def max_delay(self) -> int:
        return int(self.delays[-1])


class StreamingShaper:
    """Shape a sampled command one sample at a time (see the module docstring).

    Parameters
    ----------
    shaper : Shaper or DigitalFilter
        A :class:`Shaper` is split onto the grid by :func:`antisway.shapers.discretize`.
    dt : float
        Sample time, s, > 0.
    max_generations : int
        How many shapers may overlap after changes (:meth:`set_shaper`).
    follow : FollowingModes, optional
        The crane's modes over its hoisting range
        (:class:`antisway.shapers.FollowingModes`): then ``push(value,
        rope_length)`` shapes by following the rope instead of the fixed filter.

    Raises
    ------
    ValueError
        ``dt`` or ``max_generations`` out of range.
    """

    def __init__(self, shaper, dt: float, max_generations: int = 16, follow=None):
        self.dt = positive("dt", dt, allow_array=False)
        if not (isinstance(max_generations, int) and max_generations >= 1):
            raise ValueError(f"max_generations must be an integer >= 1 (got {max_generations!r})")
        self.max_generations = max_generations
        self._n = 0
        self._hist = np.zeros(1)
        self._gens: list = []  # [filter, first input index, end index or None]
        self._start(self._filter(shaper))
        self._follow = None
        if follow is not None:
            self._follow = FollowingStream(follow, self.dt)

    def _filter(self, shaper) -> DigitalFilter:
        if isinstance(shaper, DigitalFilter):
            if abs(shaper.dt - self.dt) > 1e-12 * self.dt:
                raise ValueError(f"the filter's dt {shaper.dt!r} differs from the stream's {self.dt!r}")
            return shaper
        if isinstance(shaper, Shaper):
            return DigitalFilter.from_shaper(shaper, self.dt)
        raise ValueError(f"shaper must be a Shaper or DigitalFilter (got {type(shaper)!r})")

    def _start(self, f: DigitalFilter):
        need = max([f.max_delay] + [g[0].max_delay for g in self._gens]) + 1
        if need > self._hist.size:  # grow the ring, keeping the last samples in place
            old, size = self._hist, self._hist.size
            new = np.zeros(max(need, 2 * size))
            for m in range(max(0, self._n - size), self._n):
                new[m % new.size] = old[m % size]
            self._hist = new
        self._gens.append([f, self._n, None])

    @property
    def generations(self) -> int:
        return len(self._gens)

    def set_shaper(self, shaper) -> None:
        """Use ``shaper`` for every input from the next one on (no jump: see the module)."""
        f = self._filter(shaper)
        if len(self._gens) >= self.max_generations:
            raise ValueError(f"the shaper changed again while {len(self._gens)} earlier shapers are "
                             f"still finishing their inputs (max_generations = "
                             f"{self.max_generations}); change it less often")
        self._gens[-1][2] = self._n
        self._start(f)

    def push(self, value: float, rope_length: float | None = None) -> float:
        """Take one input sample, return one shaped output sample.

        Parameters
        ----------
        value : float
            The set-point this cycle (velocity, m/s).
        rope_length : float, optional
            The rope length measured this cycle, m: the output then follows the rope
            (needs ``follow=`` at construction; see :mod:`antisway.rope_following`). Its
            output is bounded by the inputs and never reverses a one-way move; the
            travel it misses while the rope moves is :attr:`travel_deficit`.

        Returns
        -------
        float
        """
        if rope_length is not None:
            if self._follow is None:
                raise ValueError("push(value, rope_length) needs a StreamingShaper made with "
                                 "follow=FollowingModes(...)")
            rope = positive("rope_length", rope_length, allow_array=False)
            y = self._follow.push(float(value), rope)
            self._travel = getattr(self, "_travel", 0.0) + (float(value) - y) * self.dt
            return y
        n = self._n
        H = self._hist.size
        self._hist[n % H] = value
        y = 0.0
        for f, start, end in self._gens:
            for d, g in zip(f.delays.tolist(), f.gains.tolist()):
                m = n - d
                if m >= start and (end is None or m < end):
                    y += g * self._hist[m % H]
        self._n = n + 1
        self._retire()
        return y

    @property
    def travel_deficit(self) -> float:
        """Input travel not yet emitted by the rope-following path, m: what is still in the
        filter plus what following the rope lost (final once the filter has emptied)."""
        return getattr(self, "_travel", 0.0)

    def push_many(self, values) -> np.ndarray:
        """Push a block of samples; the same outputs as calling :meth:`push` on each."""
        x = np.asarray(values, dtype=float).ravel()
        if not self._gens or x.size == 0:
            return np.zeros(0)
        n0 = self._n
        H = self._hist.size
        back = min(n0, H)
        past = np.array([self._hist[m % H] for m in range(n0 - back, n0)])
        ext = np.concatenate([past, x])  # ext[j] is input number n0 - back + j
        idx = np.arange(n0, n0 + x.size)
        y = np.zeros(x.size)
        for f, start, end in self._gens:
            for d, g in zip(f.delays.tolist(), f.gains.tolist()):
                m = idx - d
                ok = (m >= start) & ((m < end) if end is not None else True) & (m >= n0 - back)
                y += np.where(ok, g * ext[np.clip(m - (n0 - back), 0, None)], 0.0)
        for k, v in enumerate(x):  # keep the ring and the generations as push() would
            self._hist[(n0 + k) % H] = v
        self._n = n0 + x.size
        self._retire()
        return y

    def _retire(self):
        keep = []
        for gen in self._gens:
            f, start, end = gen
            if end is not None and self._n > end - 1 + f.max_delay:
                continue  # its last input has left its longest delay
            keep.append(gen)
        self._gens = keep


@dataclass(frozen=True, eq=False)
class ShaperTable:
    """Shapers tabulated over a rope-length range and interpolated linearly between points.

    Parameters
    ----------
    ropes : array_like, shape (n_points,)
        Rope lengths, m, > 0, strictly ascending.
    times, amplitudes : array_like, shape (n_points, n_impulses)
        Impulses per rope length in a fixed structural order (the product order of the
        per-mode factors, not sorted), so a rope length between two points interpolates
        each impulse with its counterpart.

    Raises
    ------
    ValueError
        Ropes not positive and ascending, or shapes that do not match.
    """

    ropes: np.ndarray
    times: np.ndarray
    amplitudes: np.ndarray

    def __post_init__(self):
        ropes = finite_vector("ropes", self.ropes)
        if np.any(ropes <= 0) or np.any(np.diff(ropes) <= 0):
            raise ValueError("ropes must be rope lengths > 0 m in strictly ascending order")
        T, A = np.asarray(self.times, float), np.asarray(self.amplitudes, float)
        if T.ndim != 2 or T.shape != A.shape or T.shape[0] != ropes.size:
            raise ValueError(f"times and amplitudes must both have shape (len(ropes), n) = "
                             f"({ropes.size}, n) (got {T.shape} and {A.shape})")
        if not (np.all(np.isfinite(T)) and np.all(np.isfinite(A))):
            raise ValueError("times and amplitudes must be finite")
        for k, v in (("ropes", ropes), ("times", T), ("amplitudes", A)):
            object.__setattr__(self, k, v)

    @classmethod
    def build(cls, make_factors, rope_min: float, rope_max: float, points: int,
              include=()) -> "ShaperTable":
        """``make_factors(rope) -> [Shaper, ...]``: one single-mode shaper per mode, at
        ``points`` evenly spaced rope lengths plus those in ``include`` (m)."""
        ropes = np.unique(np.append(np.linspace(rope_min, rope_max, points),
                                    np.asarray(include, float)))
        T, A = [], []
        for l in ropes:
            factors = make_factors(float(l))
            combos = list(itertools.product(*[range(len(f)) for f in factors]))
            T.append([sum(f.times[i] for f, i in zip(factors, c)) for c in combos])
            A.append([float(np.prod([f.amplitudes[i] for f, i in zip(factors, c)])) for c in combos])
        return cls(ropes, np.array(T), np.array(A))

    def impulses(self, rope: float) -> tuple[np.ndarray, np.ndarray]:
        """Interpolated (times s, amplitudes summing to 1) at ``rope`` m (clamped to the range)."""
        r = float(np.clip(rope, self.ropes[0], self.ropes[-1]))
        k = int(np.clip(np.searchsorted(self.ropes, r, side="right") - 1, 0, self.ropes.size - 2)) \
            if self.ropes.size > 1 else 0
        if self.ropes.size == 1:
            t, a = self.times[0], self.amplitudes[0]
        else:
            w = (r - self.ropes[k]) / (self.ropes[k + 1] - self.ropes[k])
            t = (1 - w) * self.times[k] + w * self.times[k + 1]
            a = (1 - w) * self.amplitudes[k] + w * self.amplitudes[k + 1]
        return t, a / a.sum()

    def filter(self, rope: float, dt: float) -> DigitalFilter:
        """The digital filter at ``rope``: each impulse split linearly between its two
        neighbouring samples (the same arithmetic as the generated C code)."""
        t, a = self.impulses(rope)
        n_max = int(np.floor(t.max() / dt)) + 2
        gains = np.zeros(n_max)
        for ti, ai in zip(t, a):
            pos = ti / dt
            k = int(np.floor(pos))
            frac = pos - k
            gains[k] += ai * (1.0 - frac)
            gains[k + 1] += ai * frac
        delays = np.flatnonzero(gains != 0.0)
        return DigitalFilter(delays, gains[delays], float(dt))
