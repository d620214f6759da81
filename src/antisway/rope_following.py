"""Shaping that follows the rope: input shaping while the hoist changes the rope length.

A fixed shaper spaces its impulses by the period at one rope length. While hoisting, the
period changes during the shaper's own duration, so the impulses no longer cancel. Here
each mode's impulses are spaced in *phase* instead: with ``Theta_k(t) = int_0^t
omega_k(l(s)) ds`` the phase of mode k along the actual rope profile, the impulse that a
fixed shaper puts ``phi_i = omega_k t_i`` radians after an input reads the input at the
time ``tau_i(t)`` with ``Theta_k(t) - Theta_k(tau_i) = phi_i``. Several modes are shaped
in series (the product shaper), the delays composed.

Weights. A velocity step dv emitted at time s starts a swing of amplitude
``dv / sqrt(g l(s))`` (a point mass), which then changes adiabatically as ``l^(-3/4)``
while the rope moves, so later it carries ``dv l(s)^(1/4) l^(-3/4)``. The copies of one
input must therefore leave the filter with weights ``A_i l(t_emit)^(-1/4)`` to cancel.
With weights normalised to sum 1 at every output time (the bound), this holds when each
input is weighted by ``l^(1/4)`` at its mean emission phase (``Theta`` of its input plus
``sum_i A_i phi_i``): the normaliser is then ``l(t)^(1/4)`` to first order in the rope
speed (``amplitude_weighting=True``).

Bounded and exact. The output velocity is a convex combination of past input velocities:
it never exceeds the input's maximum and never reverses a one-way move, and it has no jump
when the rope starts or stops moving (delays and weights are continuous in time). At a
constant rope length the delays are the fixed shaper's and the weights its amplitudes: it
*is* the fixed shaper. The price of time-varying delays is travel: the output does not
travel exactly the input's distance. :func:`follow_rope` restores it two ways:

* ``planned`` (the hoist profile known ahead): the unshaped move's distance is solved for
  (secant iterations) so that the shaped command travels exactly the target. All the
  guarantees above hold together; the final position is exact to ``position_tol``.
* ``measured`` (only the rope length up to now, as from the drive's encoder): the filter
  is the same causal filter, and the distance it misses is known only when the shaped
  command ends; a make-up move of that distance, shaped by the fixed shaper at the final
  rope length, follows it. Bound and direction still hold; the make-up costs time and adds
  a little swing (see the measurements in the docs).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from ._validate import non_negative, positive
from .constants import ROPE_SOURCES
from .motion import AccelCommand, TrapezoidalMove
from .shapers import design
from .shapers.following import ADIABATIC_EXPONENT, FollowingModes, FollowingStream

__all__ = ["SAMPLE", "RopeFollowingCommand", "follow_rope", "FollowingModes", "FollowingStream"]

#: Output sample time of the shaped command, s (finer than any drive cycle).
SAMPLE = 0.005


@dataclass(frozen=True, eq=False)
class RopeFollowingCommand:
    """A shaped trolley command sampled on a uniform grid (first-order hold between).

    Parameters
    ----------
    time : ndarray, shape (n,)
        s, from 0.
    velocity : ndarray, shape (n,)
        m/s.
    position : ndarray, shape (n,)
        m (trapezoidal integral of ``velocity``).
    input_distance : float
        Distance of the unshaped move that was shaped, m.
    makeup_distance : float
        Distance added by the make-up move (``measured``), m.
    """

    time: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    input_distance: float
    makeup_distance: float = 0.0

    @property
    def end_time(self) -> float:
        """When the command stops, s."""
        return float(self.time[-1])

    def command(self):
        """The same command as an exact piecewise-constant acceleration.

        Returns
        -------
        AccelCommand
        """
        a = np.diff(self.velocity) / np.diff(self.time)
        return AccelCommand(self.time.copy(), a, np.zeros_like(a), "rope-following")


def _rope_on(hoist, t):
    return np.asarray(hoist.length(t), float)


def _mode_phase(crane, hoist, t):
    """omega_k(l(t)) (n, m) and the phase Theta_k(t) (n, m) on the grid."""
    l0 = float(np.asarray(crane.rope_length))
    rope = _rope_on(hoist, t)
    om = np.asarray(crane.scaled(rope / l0).natural_frequencies())  # (n, m)
    dt = np.diff(t)[:, None]
    theta = np.concatenate([np.zeros((1, om.shape[1])),
                            np.cumsum(0.5 * (om[1:] + om[:-1]) * dt, axis=0)])
    return om, theta, rope


def _shaped_velocity(move_velocity, crane, hoist, factors, t, weighting, causal=False):
    """The cascade of following filters applied to ``move_velocity(times)``.

    ``causal``: the weights may use the rope length only up to the output time (a rope
    length ahead of it is extrapolated with the current rope speed)."""
    om, theta, rope = _mode_phase(crane, hoist, t)
    speed = np.gradient(rope, t)
    if causal:  # a backward difference: what an encoder gives
        speed = np.concatenate([[0.0], np.diff(rope) / np.diff(t)])
    weight = np.ones_like(t)[:, None]  # (n, terms)
    reads = t[:, None]  # the time each term reads, composed through the cascade
    for k, f in enumerate(factors):
        phi = f.modes[0][0] * f.times  # radians after the input
        th_k = theta[:, k]
        th_at = np.interp(reads, t, th_k)  # phase at the time each term reads (n, terms)
        target = th_at[..., None] - phi  # (n, terms, impulses)
        tau = np.interp(target, th_k, t, left=-1.0)  # before the start: the crane was at rest
        amp = np.broadcast_to(f.amplitudes, tau.shape)
        if weighting:
            # each input's copies must carry l(t_emit)^(-1/4): weight it by the rope length
            # at its mean emission phase (see the module docstring)
            centre = target + float(np.dot(f.amplitudes, phi))
            if causal:  # a phase ahead of now is reached at the current frequency
                th_now = th_k[:, None, None]
                ahead = np.maximum(centre - th_now, 0.0) / om[:, k, None, None]
                when = np.interp(np.minimum(centre, th_now), th_k, t)
                l_c = np.interp(when, t, rope) + speed[:, None, None] * ahead
            else:
                l_c = np.interp(np.interp(centre, th_k, t), t, rope)
            amp = amp * np.maximum(l_c, 1e-9) ** ADIABATIC_EXPONENT
        amp = amp / amp.sum(axis=-1, keepdims=True)
        weight = (weight[..., None] * amp).reshape(t.size, -1)
        reads = tau.reshape(t.size, -1)
    v = np.where(reads >= 0, move_velocity(np.maximum(reads, 0.0)), 0.0)
    return np.einsum("nk,nk->n", weight, v)


def _run(distance, v_max, a_max, crane, hoist, factors, weighting, sample, causal=False,
         makeups=(), start=0.0):
    """Shape the fastest trapezoid of ``distance`` (plus make-up moves ``(start s, distance
    m)``) with the following filter; returns the output grid, velocity and position."""
    cmds = [(start, TrapezoidalMove.from_limits(distance, v_max, a_max).command())]
    cmds += [(t0, TrapezoidalMove.from_limits(abs(d), v_max, a_max).command(), np.sign(d))
             for t0, d in makeups]
    cmds = [(c[0], c[1], c[2] if len(c) > 2 else 1.0) for c in cmds]
    input_end = max(t0 + c.end_time for t0, c, _ in cmds)
    # long enough for the slowest mode's shaper at the longest rope of the profile
    longest = max(f.duration for f in factors) * len(factors)
    horizon = input_end + 4.0 * longest + 1.0
    t = sample * np.arange(int(np.ceil(horizon / sample)) + 1)

    def velocity(times):
        out = np.zeros_like(times)
        for t0, c, sign in cmds:
            local = times - t0
            inside = (local >= 0) & (local <= c.end_time)
            out = out + np.where(inside, sign * c.evaluate(np.clip(local, 0, c.end_time))[1], 0.0)
        return out

    v = _shaped_velocity(velocity, crane, hoist, factors, t, weighting, causal)
    moving = np.nonzero(np.abs(v) > 1e-12 * v_max)[0]
    end = min(t.size - 1, int(moving[-1]) + 2) if moving.size else 1
    v = v[:end + 1]
    v[-1] = 0.0
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * sample)])
    return t[:end + 1], v, x


def follow_rope(crane, distance: float, v_max: float, a_max: float, hoist, *,
                family: str = "zvd", zeta: float = 0.0, vtol: float = 0.05,
                mode: str = "planned", amplitude_weighting: bool = True,
                sample: float = SAMPLE, position_tol: float = 1e-4,
                start: float = 0.0) -> RopeFollowingCommand:
    """The fastest trapezoidal move of ``distance``, shaped by a shaper that follows the rope.

    Parameters
    ----------
    crane : PendulumChain
        One crane (batch shape ``()``); its rope length is replaced by the hoist's.
    distance : float
        Travel, m, > 0.
    v_max, a_max : float
        The unshaped move's speed (m/s) and acceleration (m/s^2) limits.
    hoist : HoistMove or object with length(t)
        The rope length over time, m.
    family : str
        Single-mode shaper family designed on every mode (its impulses become phases).
    zeta, vtol : float
        Design damping ratio and tolerance of the family.
    mode : {"planned", "measured"}
        How the travel is made exact (see the module docstring).
    amplitude_weighting : bool
        Weight impulses for the change of swing amplitude with rope length.
    sample : float
        Output sample time, s.
    position_tol : float
        Largest final position error accepted, m.
    start : float
        When the unshaped move starts, s (the hoist keeps its own times).

    Returns
    -------
    RopeFollowingCommand

    Raises
    ------
    ValueError
        Bad limits, an unknown mode or family, or a profile whose travel cannot be solved.
    """
    distance = positive("distance", distance, allow_array=False)
    v_max = positive("v_max", v_max, allow_array=False)
    a_max = positive("a_max", a_max, allow_array=False)
    sample = positive("sample", sample, allow_array=False)
    start = non_negative("start", start)
    if mode not in ROPE_SOURCES:
        raise ValueError(f"mode must be 'planned' or 'measured' (got {mode!r})")
    l_start = float(_rope_on(hoist, 0.0))
    base = crane.scaled(l_start / float(np.asarray(crane.rope_length)))
    factors = [design(family, float(w), zeta, vtol)
               for w in np.atleast_1d(base.natural_frequencies())]
    run = partial(_run, v_max=v_max, a_max=a_max, crane=base, hoist=hoist, factors=factors,
                  weighting=amplitude_weighting, sample=sample, start=start)
    if mode == "planned":
        return _planned_travel(run, distance, position_tol)
    return _made_up_travel(run, distance, position_tol)


def _planned_travel(run, distance, position_tol) -> RopeFollowingCommand:
    """The planned mode: the unshaped move's distance adjusted by secant steps until the
    shaped move's travel is ``distance`` within ``position_tol``, m."""
    d_in, d_prev, x_prev = distance, None, None
    for _ in range(30):
        t, v, x = run(d_in)
        err = x[-1] - distance
        if abs(err) <= position_tol:
            return RopeFollowingCommand(t, v, x, d_in)
        if d_prev is None:
            step = -err * d_in / max(x[-1], 1e-9)
        else:
            slope = (x[-1] - x_prev) / (d_in - d_prev)
            step = -err / slope if slope > 0 else -err
        d_prev, x_prev, d_in = d_in, x[-1], max(1e-6, d_in + step)
    raise ValueError(f"the travel could not be made exact within {position_tol:g} m "
                     f"(last error {err:.3g} m): the hoist profile changes too fast")


def _made_up_travel(run, distance, position_tol) -> RopeFollowingCommand:
    """The measured mode: the filter is causal; the distance it missed is known once its
    output stops, and a make-up move of that distance goes through the same filter from
    then on."""
    makeups = []
    for _ in range(8):
        t, v, x = run(distance, causal=True, makeups=makeups)
        missing = distance - x[-1]
        if abs(missing) <= position_tol:
            return RopeFollowingCommand(t, v, x, distance, float(sum(d for _, d in makeups)))
        makeups.append((float(t[-1]), float(missing)))
    raise ValueError(f"the make-up moves did not close the travel within {position_tol:g} m "
                     f"(last error {missing:.3g} m)")
