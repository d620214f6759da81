"""Wind on the load: a horizontal force, steady plus an optional gust series."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Wind"]


@dataclass(frozen=True, eq=False)
class Wind:
    """A horizontal force on the lowest body of the chain, N (positive toward +x).

    Parameters
    ----------
    force : float
        Steady part, N.
    center : float, optional
        Where it acts, m down the lowest link from its top joint (the centre of pressure);
        default that link's centre of mass.
    gust : tuple (times, forces), optional
        A gust added to the steady part: ``times`` (s, ascending) and ``forces`` (N) of the
        same length, interpolated linearly; before the first time and after the last the
        gust holds its end values, so a passing gust starts and ends at 0 N.
    """

    force: float = 0.0
    center: float | None = None
    gust: tuple | None = None

    def __post_init__(self):
        f = float(self.force) if np.ndim(self.force) == 0 else np.nan
        if not np.isfinite(f):
            raise ValueError(f"force must be a finite number in N (got {self.force!r})")
        object.__setattr__(self, "force", f)
        if self.center is not None:
            c = float(self.center) if np.ndim(self.center) == 0 else np.nan
            if not (np.isfinite(c) and c >= 0):
                raise ValueError(f"center must be a finite distance >= 0 m (got {self.center!r})")
            object.__setattr__(self, "center", c)
        if self.gust is not None:
            try:
                t, F = (np.asarray(v, float) for v in self.gust)
            except (TypeError, ValueError):
                raise ValueError("gust must be a pair (times s, forces N) of equal-length arrays") from None
            if t.ndim != 1 or t.shape != F.shape or t.size < 2:
                raise ValueError(f"gust must be two 1-D arrays of equal length >= 2 "
                                 f"(got shapes {t.shape} and {F.shape})")
            if not (np.all(np.isfinite(t)) and np.all(np.isfinite(F))):
                raise ValueError("gust times and forces must be finite")
            if t[0] < 0 or np.any(np.diff(t) <= 0):
                raise ValueError("gust times must start at >= 0 s and ascend strictly")
            t.setflags(write=False)
            F.setflags(write=False)
            object.__setattr__(self, "gust", (t, F))

    @property
    def breakpoints(self) -> np.ndarray:
        """Times where the force's slope changes, s."""
        return np.zeros(0) if self.gust is None else self.gust[0]

    def at(self, t) -> np.ndarray:
        """The force at times ``t`` (s), N."""
        t = np.asarray(t, float)
        if self.gust is None:
            return np.full(t.shape, self.force)
        return self.force + np.interp(t, *self.gust)
