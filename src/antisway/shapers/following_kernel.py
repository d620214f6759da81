"""One sample of the rope-following shaper, as a kernel: plain Python over arrays that
numba compiles for the simulations (the same function, the same operations in the same
order as the generated C ``antisway_push_rope``).

The stream's state is four ring buffers of ``size`` samples: the input, the rope, and each
mode's phase (the integral of its frequency over the rope the stream has read). An output
sample reads the input where each mode's impulses fall in phase, one mode after the other
(the cascade), each impulse weighted for the swing's change of amplitude with the rope.
"""
from __future__ import annotations

import types

import numpy as np

__all__ = ["push_rope", "push_rope_compiled", "terms_needed"]


def terms_needed(amplitudes: np.ndarray) -> int:
    """The most read positions of one output sample.

    Parameters
    ----------
    amplitudes : ndarray, shape (modes, impulses)
        Each mode's impulse amplitudes (zeros pad the shorter rows).

    Returns
    -------
    int
        The product of each mode's nonzero impulses (the cascade's branches).
    """
    n = 1
    for row in np.asarray(amplitudes):
        n *= max(1, int(np.count_nonzero(row)))
    return n


def _value(buf, n, pos):
    """``buf`` at fractional sample index ``pos`` (linear); 0 before the stream started."""
    size = buf.shape[0]
    if pos < 0.0:
        return 0.0
    i = int(pos)
    f = pos - i
    if i >= n - 1:
        return buf[(n - 1) % size]
    return buf[i % size] * (1.0 - f) + buf[(i + 1) % size] * f


def _index_of(ph, n, target):
    """Fractional index where the phase ``ph`` equals ``target`` (-1 before the start)."""
    size = ph.shape[0]
    lo = n - size
    if lo < 0:
        lo = 0
    hi = n - 1
    if target < ph[lo % size]:
        return -1.0
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ph[mid % size] <= target:
            lo = mid
        else:
            hi = mid
    a, b = ph[lo % size], ph[hi % size]
    if b <= a:
        return float(lo)
    f = (target - a) / (b - a)
    return lo + (f if f < 1.0 else 1.0)


def _frequencies_at(rope, ropes, omegas):
    """Each mode's frequency at ``rope`` m, rad/s: the table interpolated linearly
    (extrapolated past its ends)."""
    points = ropes.shape[0]
    k = 0
    while k < points - 2 and ropes[k + 1] <= rope:
        k += 1
    w = (rope - ropes[k]) / (ropes[k + 1] - ropes[k])
    om = np.empty(omegas.shape[1])
    for m in range(omegas.shape[1]):
        om[m] = (1 - w) * omegas[k, m] + w * omegas[k + 1, m]
    return om


def _advance_phases(phase, omega_prev, om, n, dt):
    """Write sample ``n`` of each mode's phase (the trapezoidal integral of its frequency)
    and keep the frequencies ``om`` for the next sample."""
    size = phase.shape[1]
    for m in range(om.shape[0]):
        prev = phase[m, (n - 1) % size] if n > 0 else 0.0
        step = 0.5 * (omega_prev[m] + om[m]) * dt if n > 0 else 0.0
        phase[m, n % size] = prev + step
        omega_prev[m] = om[m]


def _rope_at(ph, rope_buf, n_now, centre, now, rope, speed, omega):
    """The rope, m, where an impulse's phase ``centre`` falls: read back where it has
    passed, else ahead along the rope's speed; at least 1e-9 m."""
    if centre <= now:  # before the stream started: the rope then
        at = _index_of(ph, n_now, centre)
        l_c = _value(rope_buf, n_now, at if at > 0.0 else 0.0)
    else:
        l_c = rope + speed * (centre - now) / omega
    return l_c if l_c > 1e-9 else 1e-9


def _impulse_reads(ph, n_now, p, imp_phases, imp_amps, weighting, exponent, shift, now,
                   rope_buf, rope, speed, omega, reads, amps):
    """(count, sum of amplitudes) of one mode's impulses read from the term at fractional
    index ``p`` (-1: before the start): where each reads into ``reads`` and its amplitude,
    weighted for the rope where it reads, into ``amps``."""
    th = _value(ph, n_now, p) if p >= 0.0 else -1.0
    used, total = 0, 0.0
    for i in range(imp_amps.shape[0]):
        a = imp_amps[i]
        if a == 0.0:
            continue
        target = th - imp_phases[i]
        tau = _index_of(ph, n_now, target) if p >= 0.0 else -1.0
        if weighting:
            a = a * _rope_at(ph, rope_buf, n_now, target + shift, now, rope, speed,
                             omega) ** exponent
        reads[used] = tau
        amps[used] = a
        total += a
        used += 1
    return used, total


def push_rope(x, rope_buf, phase, omega_prev, n, value, rope, dt, ropes, omegas,
              imp_phases, imp_amps, weighting, exponent, pos, wt):
    """Push one input sample and the rope length now; the output sample.

    Parameters
    ----------
    x, rope_buf : ndarray, shape (size,)
        Ring buffers of the input and of the rope read, m; sample ``n`` is written.
    phase : ndarray, shape (modes, size)
        Each mode's phase ring buffer, rad; sample ``n`` is written.
    omega_prev : ndarray, shape (modes,)
        Each mode's frequency at the last sample, rad/s; updated.
    n : int
        Samples pushed before this one.
    value : float
        The input sample (the set-point), m.
    rope : float
        The rope length read, m, finite and within the table (the caller's clamp).
    dt : float
        Sample time, s.
    ropes : ndarray, shape (points,)
        The frequency table's rope lengths, m, ascending.
    omegas : ndarray, shape (points, modes)
        The frequencies there, rad/s.
    imp_phases, imp_amps : ndarray, shape (modes, impulses)
        Each mode's impulses as phase after the input, rad, and their amplitudes.
    weighting : bool
        Weight each impulse by the rope where it reads (``l ** exponent``).
    exponent : float
    pos, wt : ndarray, shape (2, terms)
        Work space of at least :func:`terms_needed` columns.

    Returns
    -------
    float
        The output sample, m.
    """
    size = x.shape[0]
    modes = omegas.shape[1]
    om = _frequencies_at(rope, ropes, omegas)
    _advance_phases(phase, omega_prev, om, n, dt)
    speed = (rope - rope_buf[(n - 1) % size]) / dt if n > 0 else 0.0
    x[n % size] = value
    rope_buf[n % size] = rope
    n_now = n + 1  # the buffers hold n + 1 samples now
    cur, n_terms = 0, 1
    pos[0, 0] = float(n)
    wt[0, 0] = 1.0
    impulses = imp_phases.shape[1]
    reads = np.empty(impulses)
    amps = np.empty(impulses)
    for m in range(modes):
        ph = phase[m]
        now = ph[n % size]
        shift = 0.0
        for i in range(impulses):
            shift += imp_amps[m, i] * imp_phases[m, i]
        nxt, made = 1 - cur, 0
        for j in range(n_terms):
            used, total = _impulse_reads(ph, n_now, pos[cur, j], imp_phases[m], imp_amps[m],
                                         weighting, exponent, shift, now, rope_buf, rope,
                                         speed, om[m], reads, amps)
            for i in range(used):
                pos[nxt, made] = reads[i]
                wt[nxt, made] = wt[cur, j] * amps[i] / total
                made += 1
        n_terms = made
        cur = nxt
    y = 0.0
    for j in range(n_terms):
        y += wt[cur, j] * _value(x, n_now, pos[cur, j])
    return y


def push_rope_compiled():
    """:func:`push_rope` compiled by numba (cached on disk), for the simulations.

    Returns
    -------
    callable
        numba's dispatcher, called as :func:`push_rope` is.
    """
    import numba  # numba: the kernel's compiled path, compiled when first used

    value = numba.njit(cache=True)(_value)
    index_of = numba.njit(cache=True)(_index_of)
    rope_at = numba.njit(cache=True)(_with(_rope_at, _value=value, _index_of=index_of))
    reads = numba.njit(cache=True)(_with(_impulse_reads, _value=value, _index_of=index_of,
                                         _rope_at=rope_at))
    return numba.njit(cache=True)(_with(
        push_rope, _value=value, _index_of=index_of, _impulse_reads=reads,
        _frequencies_at=numba.njit(cache=True)(_frequencies_at),
        _advance_phases=numba.njit(cache=True)(_advance_phases)))


def _with(fn, **names):
    """``fn`` reading ``names`` as its globals (numba binds a global function at compile
    time, so the helpers it calls must be compiled ones)."""
    return types.FunctionType(fn.__code__, {**fn.__globals__, **names}, fn.__name__,
                              fn.__defaults__, fn.__closure__)
