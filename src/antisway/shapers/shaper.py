"""The Shaper value type: an impulse sequence that commands are convolved with."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import damping, fraction, positive
from ..constants import TIME_MERGE as TIME_MERGE_TOL
from .residual import residual_vibration

__all__ = ["Shaper"]

#: Impulses closer in time than this (s) are merged into one.


@dataclass(frozen=True, eq=False)
class Shaper:
    """An input shaper: impulses of ``amplitudes`` at ``times``.

    Parameters
    ----------
    times : array_like, shape (n,)
        Impulse times, s, ascending, the first 0.
    amplitudes : array_like, shape (n,)
        Impulse amplitudes, summing to 1 (negative ones allowed, e.g. UM-ZV).
    modes : tuple of (float, float)
        The ``(omega rad/s, zeta)`` pairs it was designed for (used by
        :func:`antisway.shapers.discretize`).
    name : str
        For display only.
    factors : tuple of Shaper
        The single-mode shapers whose convolution this shaper exactly is (empty when it is
        not such a product, e.g. after pruning).

    Raises
    ------
    ValueError
        Times not finite, not ascending or not starting at 0; amplitudes not finite, of
        another length, or not summing to 1.
    """

    times: np.ndarray
    amplitudes: np.ndarray
    modes: tuple = field(default=())
    name: str = ""
    factors: tuple = field(default=(), repr=False)

    def __post_init__(self):
        t = np.atleast_1d(np.asarray(self.times, dtype=float))
        a = np.atleast_1d(np.asarray(self.amplitudes, dtype=float))
        if t.ndim != 1 or t.shape != a.shape or t.size == 0:
            raise ValueError("times and amplitudes must be non-empty 1-D arrays of equal length "
                             f"(got shapes {t.shape} and {a.shape})")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
            raise ValueError("times and amplitudes must be finite")
        if t[0] != 0.0:
            raise ValueError(f"times must start at 0 s (got {t[0]!r})")
        if np.any(np.diff(t) <= 0):
            raise ValueError("times must be strictly ascending")
        if abs(a.sum() - 1.0) > 1e-9:
            raise ValueError(f"amplitudes must sum to 1 (got {a.sum()!r})")
        t.setflags(write=False)
        a.setflags(write=False)
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "amplitudes", a)
        object.__setattr__(self, "modes", tuple((float(w), float(z)) for w, z in self.modes))

    @classmethod
    def unit(cls) -> "Shaper":
        """The identity shaper: one impulse of 1 at t = 0 (no shaping)."""
        return cls(np.zeros(1), np.ones(1), (), "none")

    @classmethod
    def from_impulses(cls, times, amplitudes, modes=(), name="", factors=()) -> "Shaper":
        """Sort, merge coincident impulses and shift so the first is at 0."""
        t = np.asarray(times, dtype=float).ravel()
        a = np.asarray(amplitudes, dtype=float).ravel()
        order = np.argsort(t, kind="stable")
        t, a = t[order], a[order]
        t = t - t[0]
        keep_t, keep_a = [t[0]], [a[0]]
        for ti, ai in zip(t[1:], a[1:]):
            if ti - keep_t[-1] <= TIME_MERGE_TOL:
                keep_a[-1] += ai
            else:
                keep_t.append(ti)
                keep_a.append(ai)
        return cls(np.array(keep_t), np.array(keep_a), modes, name, factors)

    def _factor_list(self):
        """Single-mode factors of this shaper, or None if it is not such a product."""
        if self.factors:
            return self.factors
        if len(self.modes) == 1:
            return (self,)
        if not self.modes and len(self) == 1:
            return ()  # the identity
        return None

    # --- algebra ---------------------------------------------------------------------
    def __mul__(self, other: "Shaper") -> "Shaper":
        """Convolution: every pair of impulses, times added, equal times merged."""
        if not isinstance(other, Shaper):
            return NotImplemented
        t = (self.times[:, None] + other.times[None, :]).ravel()
        a = (self.amplitudes[:, None] * other.amplitudes[None, :]).ravel()
        name = "*".join(n for n in (self.name, other.name) if n)
        fa, fb = self._factor_list(), other._factor_list()
        factors = fa + fb if fa is not None and fb is not None and len(fa + fb) > 1 else ()
        return Shaper.from_impulses(t, a, self.modes + other.modes, name, factors)

    def prune(self, tol: float = 1e-3) -> "Shaper":
        """Drop impulses with ``|amplitude| < tol`` and renormalise to sum 1.

        The paper's rule for Dual-ZVD. Times are shifted so the first kept impulse is at 0.
        """
        tol = positive("tol", tol, allow_array=False)
        keep = np.abs(self.amplitudes) >= tol
        if not keep.any():
            raise ValueError(f"tol = {tol!r} would drop every impulse (largest "
                             f"|amplitude| is {np.abs(self.amplitudes).max()!r})")
        a = self.amplitudes[keep]
        factors = self.factors if keep.all() else ()  # no longer an exact product
        return Shaper.from_impulses(self.times[keep], a / a.sum(), self.modes, self.name, factors)

    # --- properties -------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Time of the last impulse, s: the delay shaping adds to a move."""
        return float(self.times[-1])

    def __len__(self) -> int:
        return self.times.size

    def residual_vibration(self, omega, zeta: float = 0.0) -> np.ndarray:
        """Residual vibration fraction of a mode at ``omega`` rad/s (array ok), damping ``zeta``."""
        positive("omega", omega)
        return residual_vibration(self.times, self.amplitudes, omega, damping("zeta", zeta))

    def sensitivity(self, omegas, zeta: float = 0.0) -> np.ndarray:
        """The sensitivity curve: residual vibration over an array of frequencies (rad/s)."""
        return self.residual_vibration(omegas, zeta)

    def insensitivity(self, omega_design, vtol: float = 0.05, zeta: float = 0.0) -> float:
        """Width of the band around ``omega_design`` where the residual stays <= ``vtol``.

        Returned as a fraction of ``omega_design`` (ZVD: about 0.29 at 5 %). The band is
        the contiguous one containing the design frequency; 0 if it is not below vtol.
        """
        w0 = positive("omega_design", omega_design, allow_array=False)
        vtol = fraction("vtol", vtol)
        zeta = damping("zeta", zeta)
        limit = vtol * (1 + 1e-9)  # EI designs sit exactly at vtol at the design frequency

        def excess(r):
            return float(residual_vibration(self.times, self.amplitudes, r * w0, zeta)) - limit

        if excess(1.0) > 0:
            return 0.0
        edges = []
        for direction in (-1.0, 1.0):
            step = 1e-3
            r = 1.0
            while True:
                nxt = r + direction * step
                if nxt <= 1e-6:
                    edges.append(1e-6)
                    break
                if excess(nxt) > 0:
                    from scipy.optimize import brentq  # scipy.optimize: slow to import
                    edges.append(brentq(excess, min(r, nxt), max(r, nxt), xtol=1e-12))
                    break
                r = nxt
                if abs(r - 1.0) > 50:
                    raise ValueError("the residual stays below vtol over the whole scanned band")
        return float(edges[1] - edges[0])

    def table(self) -> str:
        """A readable impulse table."""
        lines = [f"{'i':>3}  {'time (s)':>12}  {'amplitude':>12}"]
        for i, (t, a) in enumerate(zip(self.times, self.amplitudes), 1):
            lines.append(f"{i:>3}  {t:>12.6f}  {a:>12.6f}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"name": self.name, "duration_s": self.duration,
                "times_s": self.times.tolist(), "amplitudes": self.amplitudes.tolist(),
                "modes": [{"omega_rad_s": w, "zeta": z} for w, z in self.modes]}
