"""How large a gust, and how large a true drive lag, a feedback law was shown to ride out.

The check runs the drive's controller (the same arithmetic as its C and ST) on the
nonlinear chain at the crane's nominal rope, at rest mid-runway: a gust on the load rises
over 2 s from 2 s and is gone 3 s later: before the controller has a period of sway
frames to act on, the harder case (a gust on a crane in operation is met about 1 s after
it starts, and settles sooner). The law *holds* a case when the load is back
within :data:`BAND` of the target within :data:`SETTLE` after the gust ends and stays
there for :data:`STAY`.

The gusts climb :data:`GUST_FRACTIONS` of the hanging weight at the declared lag and stop
at the first that fails; then, from the largest that held down, the first gust that holds
with the true lag at 0 and at :data:`LAG_MULTIPLE` times the declared one (of
:data:`LAG_FLOOR` where none is declared), both. The limits are what was shown on this ladder: not a proof for every gust below
them, nor a bound above them.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .from_file import gust_wind
from .runtime import RuntimeController
from .runtime_simulation import run_runtime

__all__ = ["GUST_FRACTIONS", "LAG_MULTIPLE", "SETTLE", "BAND", "STAY", "LawLimits", "law_limits"]

#: Gusts tried, as fractions of the hanging load's weight, in the order tried.
GUST_FRACTIONS = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3)
#: The largest true drive lag tried, as a multiple of the declared lag.
LAG_MULTIPLE = 2.0
#: The lag multiplied where the file declares none, s.
LAG_FLOOR = 0.1
#: Settling allowed after the gust ends, s; the band, m; how long the load must stay in it, s.
SETTLE, BAND, STAY = 20.0, 0.05, 5.0
_START, _RISE, _FALL = 2.0, 2.0, 3.0


@dataclass(frozen=True)
class LawLimits:
    """What :func:`law_limits` showed for one law.

    Parameters
    ----------
    law : str
    gust_n : float
        The largest gust that held at the declared lag, N (0: not even the smallest).
    failed_n : float or None
        The first gust that failed at the declared lag, N (None: the whole ladder held).
    lag_gust_n : float
        The largest gust, no larger than ``gust_n``, that held at true lags of 0 and
        ``lag_s`` too, N.
    lag_s : float
        The largest true lag tried, s.
    declared_lag_s : float
        The file's lag, s.
    weight_n : float
        The hanging load's weight, N.
    """

    law: str
    gust_n: float
    failed_n: float | None
    lag_gust_n: float
    lag_s: float
    declared_lag_s: float
    weight_n: float

    def words(self) -> str:
        """One line for a person."""
        def kn(f):
            return f"{f / 1e3:.3g} kN ({100 * f / self.weight_n:.3g} % of the load's weight)"
        if self.gust_n == 0.0:
            return (f"{self.law.upper()}: not shown to hold even a gust of {kn(self.failed_n)}")
        above = ("the largest tried" if self.failed_n is None
                 else f"{self.failed_n / 1e3:.3g} kN did not")
        lags = (f"at true lags 0 and {self.lag_s:g} s, gusts to {kn(self.lag_gust_n)}"
                if self.lag_gust_n > 0.0 else f"not shown at true lags 0 and {self.lag_s:g} s")
        return (f"{self.law.upper()}: gusts to {kn(self.gust_n)} at the declared lag "
                f"{self.declared_lag_s:g} s ({above}); {lags}")

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self), "settle_s": SETTLE, "band_m": BAND}


def _holds(cf, rd, rope, force, lag) -> bool:
    x0 = 0.5 * (rd.runway[0] + rd.runway[1])
    gust_end = _START + _RISE + _FALL
    steps = int(math.ceil((gust_end + SETTLE + STAY) / rd.dt)) + 1
    drive = dataclasses.replace(rd.design.drive, lag=lag)
    judged = gust_end + SETTLE

    def out_of_band(k, state):  # the case is decided: the rest of the run changes nothing
        return k * rd.design.dt >= judged and not abs(state["load"] - x0) <= BAND

    run = run_runtime(cf.plant(rope), RuntimeController(rd, x0, rope), rd, steps,
                      lambda k, t, s: {"target": x0, "hoist_target": rope},
                      wind=gust_wind(force, _START, _RISE, _FALL), drive=drive, start=x0, seed=2,
                      on_sample=out_of_band)
    late = run.time >= judged
    return run.time.size == steps and bool(np.all(np.abs(run.load_position[late] - x0) <= BAND))


def _climb(holds, fractions):
    """The largest of ``fractions`` (ascending) before the first that fails, and that one."""
    held = 0.0
    for f in fractions:
        if not holds(f):
            return held, f
        held = f
    return held, None


def law_limits(cf, rd) -> LawLimits | None:
    """The gusts and the true lags the law of ``rd`` was shown to hold (see the module).

    Parameters
    ----------
    cf : CraneFile
    rd : RuntimeDesign
        The drive's controller of ``cf`` with the law to check.

    Returns
    -------
    LawLimits or None
        None where the regulator never acts (no sway sensor, or ``feedback = "never"``).
    """
    if not rd.acts:
        return None
    rope = cf.crane.rope_nominal
    crane = cf.plant(rope)
    weight = float(sum(np.sum(link.mass) for link in crane.links)) * cf.crane.g
    declared = rd.design.drive.lag
    worst = LAG_MULTIPLE * (declared if declared > 0 else LAG_FLOOR)
    held, failed = _climb(lambda f: _holds(cf, rd, rope, f * weight, declared), GUST_FRACTIONS)
    lag_held = 0.0
    for f in sorted((f for f in GUST_FRACTIONS if f <= held), reverse=True):
        # the longer lag first: the one more likely to fail, so the other is not run
        if _holds(cf, rd, rope, f * weight, worst) and _holds(cf, rd, rope, f * weight, 0.0):
            lag_held = f
            break
    return LawLimits(rd.law, held * weight, None if failed is None else failed * weight,
                     lag_held * weight, worst, declared, weight)
