"""Simulation of travel in two axes: the spatial chain under a trolley moving in x and y.

A fixed-step Runge-Kutta 8 (the Dormand-Prince tableau of the planar path) in numpy, with
steps landing on every breakpoint of every input and on every output sample, so outputs
need no interpolation. Slower per run than the compiled planar kernel; one crane or a
small batch at a time.
"""
from __future__ import annotations

import numpy as np

from .._validate import positive
from ..motion import AccelCommand
from ..plants.spatial import as_spatial, basis
from .response import Response
from .stepping import (
    RK_A,
    RK_B,
    RK_C_END,
    as_command,
    check_hoist,
    hoist_tables,
    segment_table,
    shortest_rope,
    step_grid,
)

__all__ = ["simulate_spatial"]


def simulate_spatial(crane, command_x, command_y, t_end, dt=0.01, model="nonlinear",
                     initial_state=None, phase_step=0.25, hoist=None, wind=None,
                     min_rope=0.5):
    """The response of a spatial chain to trolley commands in x and y.

    Parameters
    ----------
    crane : Crane
        A planar chain is put on spherical joints.
    command_x, command_y : AccelCommand or move
        The trolley's motion along x and y (``command_y`` None: at rest in y).
    t_end, dt : float
        End of the run and output sample time, s.
    model : str
        Only ``"nonlinear"``.
    initial_state : array_like, optional
        ``batch + (4 n,)``; default rest.
    phase_step : float
        Phase advance of the fastest mode per step, rad.
    hoist : HoistMove, optional
    wind : Wind, optional
        Along x.
    min_rope : float
        Shortest rope accepted, m.

    Returns
    -------
    Response

    Raises
    ------
    ValueError
        Bad arguments, or a run that leaves the model.
    """
    if model != "nonlinear":
        raise ValueError("travel in two axes is simulated on the nonlinear model only "
                         f"(got model={model!r})")
    spatial = as_spatial(crane)
    if spatial.shape not in ((),):
        raise ValueError(f"travel in two axes simulates one crane at a time (got a batch of "
                         f"shape {spatial.shape})")
    cx = as_command(command_x)
    cy = as_command(command_y) if command_y is not None else AccelCommand.zero()
    dt = positive("dt", dt, allow_array=False)
    t_end = positive("t_end", t_end, allow_array=False)
    last = max(cx.end_time, cy.end_time)
    if t_end < last:
        raise ValueError(f"t_end must be >= the commands' end time {last:g} s (got {t_end!r})")
    positive("max_phase_step", phase_step, allow_array=False)
    hoist = check_hoist(hoist)
    time = dt * np.arange(int(np.ceil(t_end / dt - 1e-9)) + 1)
    y = np.zeros(4 * spatial.n_links) if initial_state is None else \
        np.array(initial_state, float).reshape(4 * spatial.n_links)
    if not np.all(np.isfinite(y)):
        raise ValueError("initial_state must be finite")
    out = _integrated(spatial, cx, cy, time, y, phase_step, hoist, wind, min_rope)
    return _response(spatial, cx, cy, time, out, hoist, wind, last, model)


def _integrated(spatial, cx, cy, time, y, phase_step, hoist, wind, min_rope):
    """The state at every output sample (time.size, 4 n) from ``y``: fixed RK8 steps that
    land on every breakpoint and sample, the fastest mode advancing ``phase_step`` rad a
    step at the shortest rope, in the compiled kernel."""
    from ..plants.spatial_kernel import integrate_spatial  # numba, loaded only when run

    n = spatial.n_links
    extra = [time, getattr(hoist, "breakpoints", ()) if hoist is not None else (),
             wind.breakpoints if wind is not None else ()]
    bp, a_tab, j_tab = segment_table([cx, cy], float(time[-1]), extra)
    probe = spatial.planar
    if hoist is not None:
        probe = probe.scaled(shortest_rope(hoist, bp, min_rope) / probe.rope_length)
    w_max = float(np.max(probe.natural_frequencies()))
    seg, t0, h, _ = step_grid(bp, phase_step / w_max)
    tau = (t0 - bp[seg])[:, None] + RK_C_END[None, :] * h[:, None]
    ax = a_tab[0, seg, None] + j_tab[0, seg, None] * tau
    ay = a_tab[1, seg, None] + j_tab[1, seg, None] * tau
    L, m, c, J, d = spatial.link_arrays()
    P = np.concatenate([L, m, c, J, d, [spatial.g]])
    if hoist is not None:
        rope = hoist_tables(hoist, bp, seg, t0, h)
    else:
        rope = np.zeros(ax.shape + (3,))
        rope[..., 0] = L[0]
    force = (np.asarray(wind.at(t0[:, None] + RK_C_END[None, :] * h[:, None]), float)
             if wind is not None else np.zeros(ax.shape))
    k_out = np.searchsorted(time, t0 + h - 1e-9 * np.maximum(1.0, t0 + h), side="left")
    keep = (k_out < time.size) & (np.abs(time[np.minimum(k_out, time.size - 1)] - (t0 + h))
                                  <= 1e-9 * np.maximum(1.0, t0 + h))
    states = integrate_spatial(P, n, y, np.ascontiguousarray(h), np.ascontiguousarray(ax),
                               np.ascontiguousarray(ay), np.ascontiguousarray(rope),
                               np.ascontiguousarray(force), RK_A, RK_B, keep)
    out = np.empty((time.size, 4 * n))
    out[0] = y
    out[k_out[keep]] = states
    if not np.all(np.isfinite(out)):
        k = int(np.argmax(~np.isfinite(out).all(axis=1)))
        raise ValueError(f"the simulation left the model near t = {time[k]:.3g} s (the swing "
                         "grew without bound): the move is too violent for this rope")
    return out


def _response(spatial, cx, cy, time, out, hoist, wind, last, model) -> Response:
    """The Response of a spatial run: the swing angles, the load's offsets along x and y,
    the trolley's motion on both axes and the state."""
    n = spatial.n_links
    rope_t = None if hoist is None else np.asarray(hoist.length(time), float)
    q = out[:, :2 * n].reshape(time.size, n, 2)
    if np.any(np.abs(q[..., 1]) >= 0.5 * np.pi) or np.any(np.abs(q[..., 0]) >= 0.5 * np.pi):
        k = int(np.argmax((np.abs(q) >= 0.5 * np.pi).any(axis=(1, 2))))
        raise ValueError(f"a link swung past horizontal near t = {time[k]:.3g} s, so the load "
                         "no longer hangs from the rope: the move is too violent for this rope")
    bodies = spatial.body_positions(out, rope_t)
    low = bodies[:, -1, :]  # the lowest body's centre, from the suspension point
    e, _, _ = basis(q)
    total = lambda v: np.arctan2(np.hypot(v[..., 0], v[..., 1]), -v[..., 2])  # noqa: E731
    sx, sy = cx.evaluate(time), cy.evaluate(time)
    xy = np.stack([sx[2] + low[:, 0], sy[2] + low[:, 1]], axis=-1)
    inputs = ("trolley",) + (("hoist",) if hoist is not None else ()) \
        + (("wind",) if wind is not None else ()) + (("damping",) if spatial.is_damped else ())
    hoist_end = 0.0 if hoist is None else min(float(getattr(hoist, "end_time", 0.0)), float(time[-1]))
    ends = np.asarray(max(last, hoist_end))
    return Response(time, total(e[:, 0]), total(e[:, -1]), total(low), sx[0], sx[1], sx[2],
                    ends, model, spatial, out.T.reshape(4 * n, time.size)[:2 * n].reshape(n, 2, time.size),
                    rope_t, inputs,
                    theta3_x=np.arctan2(low[:, 0], -low[:, 2]),
                    theta3_y=np.arctan2(low[:, 1], -low[:, 2]),
                    velocity_y=sy[1], position_y=sy[2], payload_xy=xy, state=out)
