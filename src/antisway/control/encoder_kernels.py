"""The drive controller's encoder monitors written once: kernels that
:class:`~antisway.control.runtime.RuntimeController` runs and
:mod:`antisway.export.one_source` prints as C and as Structured Text.

A reading is good when it is finite, within its range (and a margin) and not frozen: a
reading that stays the same while the set-point says the axis has travelled more than
``frozen_travel`` is a stuck encoder. A bad rope reading is replaced by the prediction from
the hoist's set-point; one that jumps from the prediction is not believed until it has
stayed off for ``resync`` s. A trolley reading bad for longer than ``timeout`` s sets the
fault stop, which clears once it has been good for as long.
"""

__all__ = ["ROPE_STATE", "TROLLEY_STATE", "rope_reading", "trolley_reading"]

#: The rope monitor's numbers: the estimate m, the last good reading m, the set-point's
#: travel while the reading stood still m, and the time the reading has been off the
#: prediction s.
ROPE_STATE = ("estimate", "last", "still", "jump_time")
#: The trolley monitor's numbers: the last good reading m, the set-point's travel while it
#: stood still m, the time bad s and the time good s.
TROLLEY_STATE = ("last", "still", "bad_time", "good_time")


def _watch_still(ok: bool, reading: float, moved: float, state: list[float], last: int,
                 still: int) -> None:
    """The travel ``moved`` (m) the set-point asked for this sample added up in
    ``state[still]`` while a good reading stays at the last one, ``state[last]`` (0 once it
    moves or is bad); the last good reading kept."""
    if ok and reading == state[last]:
        state[still] += moved
    else:
        state[still] = 0.0
    if ok:
        state[last] = reading


def rope_reading(rope_in: float, setpoint: float, dt: float, lo: float, hi: float,
                 margin: float, frozen_travel: float, jump: float, resync: float,
                 rope: list[float]) -> int:
    """The rope encoder's reading judged, and the rope estimate taken.

    Parameters
    ----------
    rope_in : float
        The reading, m.
    setpoint : float
        The hoist's set-point sent the last sample, m/s.
    dt : float
        s.
    lo, hi, margin : float
        The rope range and the margin a reading may be outside it, m.
    frozen_travel : float
        m.
    jump : float
        The largest step from the prediction believed at once, m.
    resync : float
        How long a reading off the prediction must stay off to be believed, s.
    rope : list of float, shape (4,)
        The monitor's state (:data:`ROPE_STATE`), one sample on; ``rope[0]`` the estimate.

    Returns
    -------
    int
        0 good, 1 not a good reading (the prediction taken), 2 off the prediction.
    """
    pred = rope[0] + setpoint * dt
    ok = rope_in - rope_in == 0.0 and lo - margin <= rope_in and rope_in <= hi + margin
    _watch_still(ok, rope_in, abs(setpoint) * dt, rope, 1, 2)
    if rope[2] > frozen_travel:
        ok = False
    code = 0
    if not ok:
        code = 1
        rope[0] = pred
        rope[3] = 0.0
    elif abs(rope_in - pred) > jump:
        code = 2
        rope[3] += dt
        rope[0] = pred
        if rope[3] >= resync:
            rope[0] = rope_in
    else:
        rope[3] = 0.0
        rope[0] = rope_in
    return code


def trolley_reading(x_in: float, sent: float, dt: float, lo: float, hi: float, margin: float,
                    frozen_travel: float, timeout: float, x: list[float], fault: list[int],
                    out: list[int]) -> None:
    """The trolley encoder's reading judged, and the fault stop of the position timeout.

    Parameters
    ----------
    x_in : float
        The reading, m.
    sent : float
        The set-point sent the last sample, m/s.
    dt : float
        s.
    lo, hi, margin : float
        The runway and the margin a reading may be outside it, m.
    frozen_travel : float
        m.
    timeout : float
        s.
    x : list of float, shape (4,)
        The monitor's state (:data:`TROLLEY_STATE`), one sample on.
    fault : list of int, shape (1,)
        The fault stop (1 set), one sample on.
    out : list of int, shape (4,)
        Set to: the reading is good, it is not a reading in range, it is frozen, the fault
        stop cleared this sample (each 1 or 0).
    """
    ok = x_in - x_in == 0.0 and lo - margin <= x_in and x_in <= hi + margin
    _watch_still(ok, x_in, abs(sent) * dt, x, 0, 1)
    out[1] = 0
    out[2] = 0
    out[3] = 0
    if not ok:
        out[1] = 1
    elif x[1] > frozen_travel:
        ok = False
        out[2] = 1
    if ok:
        x[2] = 0.0
        x[3] += dt
    else:
        x[2] += dt
        x[3] = 0.0
    if x[2] > timeout:
        fault[0] = 1
    elif fault[0] != 0 and x[3] > timeout:
        fault[0] = 0
        out[3] = 1
    out[0] = 0
    if ok:
        out[0] = 1
