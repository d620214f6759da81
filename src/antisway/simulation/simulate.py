"""Batched swing simulation: exact linear, and fast high-order nonlinear, for any chain.

``simulate(crane, command, t_end)`` runs every crane of a batch (and/or every command
of a list) at once.

* ``model="linear"``: the linear model solved in closed form by modal superposition;
  on each piecewise-linear input segment each mode is a forced oscillator with an exact
  solution, so there is no integration error at all. Constant rope, no wind, no damping.
* ``model="nonlinear"``: the full equations of the pendulum chain (hoisting, wind and
  joint damping included), integrated by a compiled kernel (:mod:`antisway.plants.kernel`)
  with a fixed-step explicit Runge-Kutta method of order 8 (the Dormand-Prince 8(5,3)
  tableau, as in :class:`scipy.integrate.DOP853`, used without its error estimator) whose
  steps land exactly on every breakpoint of every input (trolley command, hoist profile,
  gust series), so no discontinuity falls inside a step. The step is
  ``max_phase_step / omega_max``, omega_max the highest linear natural frequency of a
  group of similar cranes at the shortest rope of the run; outputs between steps come
  from quintic Hermite interpolation of the angles using the angles, rates and angular
  accelerations at both ends of the step.
"""
from __future__ import annotations

import numpy as np

from .._validate import positive
from ..constants import TIME_MERGE as MERGE_TIME
from .response import Response
from .spatial_sim import simulate_spatial
from .stepping import (
    RK_A,
    RK_B,
    RK_C_END,
    as_commands,
    check_hoist,
    hoist_tables,
    segment_table,
    shortest_rope,
    step_grid,
)
from ..plants.wind import Wind

#: The plant models a run can be simulated on.
MODELS = ("linear", "nonlinear")

__all__ = ["MODELS", "DEFAULT_PHASE_STEP", "DEFAULT_MIN_ROPE", "simulate", "simulate_lanes", "simulate_scores",
           "Response"]

#: Default phase advance of the fastest mode per step (rad): keeps theta3 within ~3e-9 rad
#: of a tight adaptive reference even at 60 deg swing (see tests/test_simulate.py).
DEFAULT_PHASE_STEP = 0.25
#: Shortest rope a simulation accepts anywhere along a hoist profile, m.
DEFAULT_MIN_ROPE = 0.5


def simulate(crane, command, t_end: float, dt: float = 0.01, model: str = "nonlinear",
             initial_state=None, max_phase_step: float = DEFAULT_PHASE_STEP, *, hoist=None,
             wind=None, min_rope_length: float = DEFAULT_MIN_ROPE, command_y=None) -> Response:
    """Simulate the swing of ``crane`` under trolley ``command`` from 0 to ``t_end`` s.

    Parameters
    ----------
    crane : PendulumChain
        Any plant, possibly batched (shape ``batch``).
    command : AccelCommand, move, or list of them
        The trolley's acceleration; a list is a command batch, broadcast against the
        crane batch as a trailing axis.
    t_end : float
        End of the run, s; not before the (last) command ends.
    dt : float
        Output sample time, s: samples every ``dt`` up to the first at or after ``t_end``.
    model : {"nonlinear", "linear"}
    initial_state : array_like, optional
        ``batch + (2 n_links,)`` (rad, rad/s); default rest.
    max_phase_step : float
        Phase advance of the fastest mode per integration step, rad.
    hoist : HoistMove or object with length(t), speed(t), accel(t), optional
        The rope length over time (m); it replaces the crane's rope length for the whole
        batch. Nonlinear model only.
    wind : Wind, optional
        Horizontal force on the lowest body. Nonlinear model only.
    min_rope_length : float
        Shortest rope accepted anywhere along the hoist profile, m.
    command_y : AccelCommand or move, optional
        The trolley's motion along y (travel in two axes): the crane then swings on
        spherical joints (:class:`antisway.plants.spatial.SpatialChain`; a planar chain is
        converted) and the response has ``theta3_x``, ``theta3_y`` and ``payload_xy``.
        A spatial crane without ``command_y`` moves along x only.

    Returns
    -------
    Response

    Raises
    ------
    ValueError
        For bad arguments, a rope shorter than ``min_rope_length``, or a run that leaves
        the model (the state stops being finite).
    """
    if command_y is not None or getattr(crane, "spatial", False):
        return simulate_spatial(crane, command, command_y, t_end, dt, model, initial_state,
                                max_phase_step, hoist, wind, min_rope_length)
    cmds = as_commands(command)
    dt, t_end, min_rope_length, hoist, inputs = _checked_run(
        crane, cmds, dt, t_end, model, max_phase_step, min_rope_length, hoist, wind)
    n_cmd = len(cmds)
    shape = np.broadcast_shapes(crane.shape, (n_cmd,)) if n_cmd > 1 else crane.shape
    flat = crane.flat(shape)
    N = int(np.prod(shape, dtype=int))
    cmd_index = (np.broadcast_to(np.arange(n_cmd), shape).ravel() if n_cmd > 1
                 else np.zeros(N, dtype=int))
    y0 = _initial(initial_state, shape, crane.n_states)

    # sample every dt up to the first sample at or after t_end
    time = dt * np.arange(int(np.ceil(t_end / dt - 1e-9)) + 1)
    extra = [getattr(hoist, "breakpoints", ()) if hoist is not None else (),
             wind.breakpoints if wind is not None else ()]
    table = segment_table(cmds, float(time[-1]), extra)
    rope_t = None
    if model == "linear":
        link_angles = _linear(flat, table, cmd_index, time, y0.T)
    else:
        link_angles = _nonlinear(flat, table, cmd_index, time, y0, max_phase_step, hoist, wind,
                                 min_rope_length)
        if hoist is not None:
            rope_t = np.asarray(hoist.length(time), float)
    return _response(crane, flat, shape, cmds, cmd_index, time, link_angles, hoist, model,
                     inputs, rope_t)


def _checked_run(crane, cmds, dt, t_end, model, max_phase_step, min_rope_length, hoist, wind):
    """(dt, t_end, min_rope_length, hoist, inputs) of a run, each checked; ``inputs`` names
    what drives the chain besides the trolley (the hoist, the wind, damping)."""
    dt = positive("dt", dt, allow_array=False)
    t_end = positive("t_end", t_end, allow_array=False)
    last_end = max(c.end_time for c in cmds)
    if t_end < last_end:
        raise ValueError(f"t_end must be >= the command's end time {last_end:g} s (got {t_end!r})")
    if model not in MODELS:
        raise ValueError(f"model must be 'linear' or 'nonlinear' (got {model!r})")
    positive("max_phase_step", max_phase_step, allow_array=False)
    min_rope_length = positive("min_rope_length", min_rope_length, allow_array=False)
    hoist = check_hoist(hoist)
    if wind is not None and not isinstance(wind, Wind):
        raise ValueError(f"wind must be an antisway.Wind (got {type(wind).__name__})")
    inputs = ("trolley",) + (("hoist",) if hoist is not None else ()) \
        + (("wind",) if wind is not None else ()) + (("damping",) if crane.is_damped else ())
    if model == "linear" and len(inputs) > 1:
        raise ValueError(f"model='linear' needs a fixed rope, still air and no damping "
                         f"(this run has {', '.join(inputs[1:])}); use model='nonlinear'")
    if wind is not None and wind.center is not None:
        low = np.asarray(crane.links[-1].length)
        if np.any(wind.center > low * (1 + 1e-12)):
            raise ValueError(f"wind center must lie on the lowest link, in [0, {float(np.min(low)):g}] m "
                             f"(got {wind.center!r})")
    return dt, t_end, min_rope_length, hoist, inputs


def _initial(initial_state, shape, n):
    """The flat batch's initial states (N, n): rest, or ``initial_state`` broadcast."""
    N = int(np.prod(shape, dtype=int))
    if initial_state is None:
        return np.zeros((N, n))
    y0 = np.broadcast_to(np.asarray(initial_state, float), shape + (n,)).reshape(N, n).copy()
    if not np.all(np.isfinite(y0)):
        raise ValueError("initial_state must be finite")
    return y0


def _response(crane, flat, shape, cmds, cmd_index, time, link_angles, hoist, model, inputs,
              rope_t):
    """The Response of simulated link angles (N, n, n_time): theta3, the commands' signals,
    the motion's end; a run that left the model is refused."""
    _check_hanging(link_angles, time)
    n = flat.n_states
    N = link_angles.shape[0]
    na = n // 2
    n_cmd = len(cmds)
    theta3 = np.empty((N, time.size))
    for i in range(0, N, 256):  # a block of cranes at a time stays in cache
        sl = slice(i, min(N, i + 256))
        theta3[sl] = flat.take(sl).payload_angle(*(link_angles[sl, j] for j in range(na)),
                                                 rope_length=rope_t)
    sig = np.array([c.evaluate(time) for c in cmds])  # (n_cmd, 3, nt)
    if n_cmd == 1:
        acc, vel, pos = sig[0]
    else:
        acc, vel, pos = sig[:, 0], sig[:, 1], sig[:, 2]
    ends = np.array([c.end_time for c in cmds])[cmd_index].reshape(shape)
    if hoist is not None:  # the run's motion ends when the hoist has stopped too
        hoist_end = getattr(hoist, "end_time", None)
        if hoist_end is None:
            hoist_end = float(np.max(getattr(hoist, "breakpoints", [0.0]), initial=0.0))
        ends = np.maximum(ends, min(float(hoist_end), float(time[-1])))
    full = link_angles.reshape(shape + (na, time.size))
    return Response(time, full[..., 0, :], full[..., -1, :], theta3.reshape(shape + (time.size,)),
                    acc, vel, pos, ends, model, crane, full, rope_t, inputs)


def _lane_grids(runs, dt, max_phase_step):
    """Each run's step grids (shared by its cranes of similar frequency, as :func:`simulate`
    groups them) and lanes: (prepared runs or their errors, grids (h, fresh, u_tab, step,
    frac), lanes (kernel parameters, grid), number of links)."""
    positive("max_phase_step", max_phase_step, allow_array=False)
    prepared, grids, lanes = [], [], []  # grids: (h, fresh, u_tab, step, frac); lanes: (params, grid)
    n_links = None
    valid = []
    for crane, command, t_end in runs:
        try:
            cmds = as_commands(command)
            if len(cmds) != 1:
                raise ValueError("simulate_lanes takes one command per run")
            t_end = positive("t_end", t_end, allow_array=False)
            if t_end < cmds[0].end_time:
                raise ValueError(f"t_end must be >= the command's end time {cmds[0].end_time:g} s "
                                 f"(got {t_end!r})")
            if n_links is None:
                n_links = crane.n_links
            elif crane.n_links != n_links:
                raise ValueError("every run of simulate_lanes must have the same number of links")
        except ValueError as err:
            prepared.append(err)
            continue
        valid.append((len(prepared), crane, cmds, t_end))
        prepared.append(None)
    if not valid:
        return prepared, grids, lanes, n_links
    # every run's cranes in one batch: their frequencies and kernel rows in one call each
    # (the same per-matrix arithmetic as one run alone, so the same bits)
    flats = [crane.flat(crane.shape) for _, crane, _, _ in valid]
    every = type(flats[0]).concatenate(flats)
    w_every = every.natural_frequencies().max(axis=-1)
    params_every = every.kernel_parameters(None)
    start = np.cumsum([0] + [int(np.prod(f.shape, dtype=int)) for f in flats])
    tables = {}  # runs of one command and length share its segment table
    for k, (slot, crane, cmds, t_end) in enumerate(valid):
        shape = crane.shape
        flat = flats[k]
        N = int(start[k + 1] - start[k])
        time = dt * np.arange(int(np.ceil(t_end / dt - 1e-9)) + 1)
        key = (id(cmds[0]), float(time[-1]))
        if key not in tables:
            tables[key] = segment_table(cmds, float(time[-1]), [(), ()])
        table = tables[key]
        w_max = w_every[start[k]:start[k + 1]]
        params = params_every[start[k]:start[k + 1]]
        order = np.empty(N, dtype=int)
        for idx in _frequency_groups(w_max):
            _, _, h, fresh, u_tab, step, frac = _group_steps(
                table, max_phase_step / float(w_max[idx].max()), time)
            grids.append((h, fresh, u_tab[0], step, frac))
            for c in idx:
                order[c] = len(lanes)
                lanes.append((params[c], len(grids) - 1))
        prepared[slot] = (crane, flat, shape, cmds, time, N, order)
    return prepared, grids, lanes, n_links


def simulate_lanes(runs, dt: float = 0.01, max_phase_step: float = DEFAULT_PHASE_STEP) -> list:
    """Many independent runs in one compiled call, each on a step grid of its own.

    Every run is a fixed rope in still air from rest, nonlinear: what :func:`simulate` does
    with ``simulate(crane, command, t_end, dt)``, bit for bit, whatever the other runs are
    (each lane of the kernel does the arithmetic it would do alone), but without a kernel
    call and its Python around it per run.

    Parameters
    ----------
    runs : sequence of (crane, command, t_end)
        A crane (any batch; one command) and how long to run it, s. Every crane must have
        the same number of links.
    dt : float
        Output sample time, s.
    max_phase_step : float
        As :func:`simulate`.

    Returns
    -------
    list of Response or ValueError
        One per run, or the error that run gives alone (a command that ends after
        ``t_end``, a swing that leaves the model).
    """
    dt = positive("dt", dt, allow_array=False)
    prepared, grids, lanes, n_links = _lane_grids(runs, dt, max_phase_step)
    out, lane_off = None, None
    if lanes:
        out, _, _, _, lane_off = _run_lanes(prepared, grids, lanes, n_links, True, None)
    results = []
    for item in prepared:
        if isinstance(item, ValueError):
            results.append(item)
            continue
        crane, flat, shape, cmds, time, N, order = item
        angles = np.empty((N, n_links, time.size))
        for c in range(N):
            k = order[c]
            angles[c] = out[:, lane_off[k]:lane_off[k + 1]]
        inputs = ("trolley",) + (("damping",) if crane.is_damped else ())
        try:
            results.append(_response(crane, flat, shape, cmds, np.zeros(N, dtype=int), time,
                                     angles, None, "nonlinear", inputs, None))
        except ValueError as err:
            results.append(err)
    return results


def _check_hanging(link_angles, time):
    """Refuse a run that left the model: a state that stopped being finite, or a link past
    horizontal (the load no longer hangs); the error says when it first happened."""
    if link_angles.size == 0:
        return
    # two passes without temporaries decide the usual case: a NaN fails both comparisons
    if link_angles.max() < 0.5 * np.pi and link_angles.min() > -0.5 * np.pi:
        return
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(link_angles) | (np.abs(link_angles) >= 0.5 * np.pi)
    if not bad.any():
        return
    k = int(np.argmax(bad.any(axis=(0, 1))))
    at = link_angles[..., k]
    if not np.all(np.isfinite(at)):
        raise ValueError(f"the simulation left the model near t = {time[k]:.3g} s (the swing grew "
                         "without bound): the move is too violent for this rope")
    j = int(np.argmax((np.abs(at) >= 0.5 * np.pi).any(axis=0)))
    raise ValueError(f"link {j + 1} swung past horizontal near t = {time[k]:.3g} s, so the load "
                     "no longer hangs from the rope: the move is too violent for this rope")


# --- exact linear path -------------------------------------------------------------------

def _linear(flat, table, cmd_index, time, y0):
    bp, a_tab, j_tab = table
    n_ang = flat.n_states // 2
    om = flat.natural_frequencies()  # (N, m)
    V = flat.mode_shapes()  # (N, n_ang, m)
    Vinv = np.linalg.inv(V)
    _, B = flat.linear_system()
    beta = np.einsum("nij,nj->ni", Vinv, B[:, n_ang:])  # modal input gains
    q = np.einsum("nij,jn->ni", Vinv, y0[:n_ang])
    qd = np.einsum("nij,jn->ni", Vinv, y0[n_ang:])
    S = bp.size - 1
    q_start = np.empty((S,) + q.shape)
    qd_start = np.empty_like(q_start)
    om2 = om * om
    for s in range(S):
        q_start[s], qd_start[s] = q, qd
        h = bp[s + 1] - bp[s]
        q, qd = _modal_advance(q, qd, h, a_tab[cmd_index, s][:, None], j_tab[cmd_index, s][:, None],
                               beta, om, om2)
    seg_of = np.clip(np.searchsorted(bp, time, side="right") - 1, 0, S - 1)
    theta = np.empty((q.shape[0], n_ang, time.size))
    for s in np.unique(seg_of):
        idx = np.flatnonzero(seg_of == s)
        sl = slice(idx[0], idx[-1] + 1)
        tau = time[sl] - bp[s]
        a = a_tab[cmd_index, s][:, None]
        j = j_tab[cmd_index, s][:, None]
        qp, qpd = beta * a / om2, beta * j / om2
        e, ed = q_start[s] - qp, qd_start[s] - qpd
        # theta_i(tau) = sum_m V_im [qp_m + qpd_m tau + e_m cos(w_m tau) + ed_m/w_m sin(w_m tau)]
        const = np.einsum("nim,nm->in", V, qp)[..., None]
        slope = np.einsum("nim,nm->in", V, qpd)[..., None]
        block = const + slope * tau
        for m in range(om.shape[1]):
            wt = om[:, m, None] * tau
            cos_w, sin_w = np.cos(wt), np.sin(wt)
            for i in range(n_ang):
                block[i] += (V[:, i, m] * e[:, m])[:, None] * cos_w
                block[i] += (V[:, i, m] * ed[:, m] / om[:, m])[:, None] * sin_w
        theta[:, :, sl] = np.moveaxis(block, 0, 1)
    return theta


def _modal_advance(q, qd, tau, a, j, beta, om, om2):
    """Exact state of ``q'' = -om^2 q + beta (a + j tau)`` after ``tau`` s."""
    qp = beta * a / om2
    qpd = beta * j / om2
    e, ed = q - qp, qd - qpd
    c, s = np.cos(om * tau), np.sin(om * tau)
    q_new = qp + qpd * tau + e * c + ed / om * s
    qd_new = qpd - e * om * s + ed * c
    return q_new, qd_new


# --- nonlinear path ------------------------------------------------------------------------

#: Cost model of the compiled integrator: a crane costs its group's highest frequency
#: (steps per second of run), a group a fixed set-up cost worth this many crane-rad/s.
_GROUP_COST = 10.0


def _frequency_groups(w_max: np.ndarray, candidates: int = 16) -> list[np.ndarray]:
    """Split a batch into groups of similar fastest-mode frequency.

    Each group is integrated with its own step (``phase_step / its max frequency``), so
    slow cranes do not take the fast ones' small steps. Group edges are chosen among
    quantiles by dynamic programming on the cost model above.
    """
    order = np.argsort(w_max, kind="stable")
    w = w_max[order]
    n = w.size
    if n < 4 * candidates:
        return [order]
    cuts = np.unique(np.linspace(0, n, candidates + 1).astype(int))
    best = np.full(cuts.size, np.inf)
    prev = np.zeros(cuts.size, dtype=int)
    best[0] = 0.0
    for j in range(1, cuts.size):
        for i in range(j):
            c = best[i] + _GROUP_COST + w[cuts[j] - 1] * (cuts[j] - cuts[i])
            if c < best[j]:
                best[j], prev[j] = c, i
    groups, j = [], cuts.size - 1
    while j > 0:
        groups.append(order[cuts[prev[j]]:cuts[j]])
        j = prev[j]
    return groups[::-1]


def _group_steps(table, h_max, time):
    """A group's steps on the segment table ``(bp, accel, jerk)``: (segment, start, length,
    fresh) of each step (:func:`step_grid`), every command's acceleration at each stage
    ``(n_cmd, S, N_STAGES + 1)``, and the step and fraction of every output time."""
    from ..plants.kernel import output_steps  # numba: compiled only when first used

    bp, a_tab, j_tab = table
    seg, t0, h, fresh = step_grid(bp, h_max)
    tau = (t0 - bp[seg])[:, None] + RK_C_END[None, :] * h[:, None]
    u_tab = np.ascontiguousarray(a_tab[:, seg, None] + j_tab[:, seg, None] * tau[None])
    step, frac = output_steps(t0, h, np.ascontiguousarray(time, dtype=float))
    return seg, t0, h, fresh, u_tab, step, frac


def _nonlinear(flat, table, cmd_index, time, y0, phase_step, hoist, wind, min_rope):
    from ..plants.kernel import (  # numba: compiled only when first used
        integrate_chain,
        links_tag,
    )

    bp, a_tab, j_tab = table
    n = flat.n_links
    out = np.empty((y0.shape[0], n, time.size))
    probe = flat
    if hoist is not None:  # step for the fastest mode at the shortest rope of the run
        probe = flat.scaled(shortest_rope(hoist, bp, min_rope) / np.asarray(flat.rope_length))
    w_max = probe.natural_frequencies().max(axis=-1)
    params_all = flat.kernel_parameters(None if wind is None else wind.center)
    for idx in _frequency_groups(w_max):
        seg, t0, h, fresh, u_tab, step, frac = _group_steps(table, phase_step / float(w_max[idx].max()),
                                                            time)
        t_stage = t0[:, None] + RK_C_END[None, :] * h[:, None]
        wind_tab = np.zeros(t_stage.shape) if wind is None else np.ascontiguousarray(wind.at(t_stage))
        hoist_tab = np.zeros((1, 1, 3)) if hoist is None else hoist_tables(hoist, bp, seg, t0, h)
        out[idx] = integrate_chain(links_tag(n), np.ascontiguousarray(params_all[idx]),
                                   np.ascontiguousarray(y0[idx]), h, fresh, u_tab,
                                   np.ascontiguousarray(cmd_index[idx]), hoist_tab,
                                   hoist is not None, wind_tab, step, frac, RK_A, RK_B)
    return out


def simulate_scores(runs, window: float, dt: float = 0.01,
                    max_phase_step: float = DEFAULT_PHASE_STEP) -> list:
    """Peak and residual swing of many runs in one compiled call, without their time series.

    What ``metrics.peak_swing`` and ``metrics.residual_swing(r, window)`` give on
    ``simulate(crane, command, t_end, dt)`` (theta3, to rounding: the kernel evaluates the
    angle itself), with each run on its own step grid so that a run's numbers do not depend
    on the others (bit for bit).

    Parameters
    ----------
    runs : sequence of (crane, command, t_end)
        As :func:`simulate_lanes`; ``t_end`` at least the command's end plus ``window``.
    window : float
        Residual window after the command ends, s.
    dt, max_phase_step : float
        As :func:`simulate`.

    Returns
    -------
    list of (peak, residual) or ValueError
        Arrays of each run's batch shape, rad; or the error the run gives (a window past
        ``t_end``, a swing that leaves the model).
    """
    window = positive("window", window, allow_array=False)
    dt = positive("dt", dt, allow_array=False)
    prepared, grids, lanes, n_links = _lane_grids(runs, dt, max_phase_step)
    if not lanes:
        return prepared
    _, peak, resid, bad, _ = _run_lanes(prepared, grids, lanes, n_links, False, window)
    results = []
    for item in prepared:
        if isinstance(item, ValueError):
            results.append(item)
            continue
        crane, flat, shape, cmds, time, N, order = item
        b = bad[order]
        if np.any(b >= 0):
            t_bad = float(time[int(np.min(b[b >= 0]))])
            results.append(ValueError(f"a link swung past horizontal near t = {t_bad:.3g} s, so "
                                      "the load no longer hangs from the rope: the move is too "
                                      "violent for this rope"))
            continue
        results.append((peak[order].reshape(shape), resid[order].reshape(shape)))
    return results


def _run_lanes(prepared, grids, lanes, n_links, keep, window):
    """The lanes through the compiled kernel: (angles or an empty array, peak, residual,
    first bad sample, each lane's first output column). With a residual ``window``, a run
    whose output does not cover it is replaced by its error in ``prepared``."""
    from ..plants.kernel import (  # numba: compiled only when first used
        centre_arms,
        integrate_lanes,
        links_tag,
    )

    params = np.ascontiguousarray(np.array([lane[0] for lane in lanes]))
    arms = centre_arms(params, n_links)
    after = np.zeros((len(lanes), 2), dtype=np.int64)
    after[:, 1] = -1
    for k, item in enumerate(prepared):
        if isinstance(item, ValueError) or window is None:
            continue
        crane, flat, shape, cmds, time, N, order = item
        end = cmds[0].end_time
        if time[-1] < end + window - 1e-9:
            prepared[k] = ValueError(f"window must fit in the simulated time: it needs t_end "
                                     f">= {end + window:g} s (the run ends at {time[-1]:g} s)")
            continue
        # the window's samples: time is ascending, so its first and last by bisection
        after[order] = (np.searchsorted(time, end - MERGE_TIME, side="left"),
                        np.searchsorted(time, end + window + 1e-9, side="right") - 1)
    step_off = np.cumsum([0] + [g[0].size for g in grids])
    out_off = np.cumsum([0] + [g[3].size for g in grids])
    grid_of = np.array([lane[1] for lane in lanes])
    lane_off = np.cumsum(np.concatenate([[0], [grids[g][3].size for g in grid_of]]))
    out, peak, resid, bad = integrate_lanes(
        links_tag(n_links), params, grid_of,
        np.concatenate([g[0] for g in grids]), np.concatenate([g[1] for g in grids]),
        np.ascontiguousarray(np.concatenate([g[2] for g in grids])), step_off,
        np.concatenate([g[3] for g in grids]), np.concatenate([g[4] for g in grids]), out_off,
        lane_off, keep, arms, after, RK_A, RK_B)
    return out, peak, resid, bad, lane_off
