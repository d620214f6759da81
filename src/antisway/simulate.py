"""Batched swing simulation: exact linear, and fast high-order nonlinear.

``simulate(crane, command, t_end)`` runs every crane of a batch (and/or every command
of a list) at once, vectorised over the batch.

* ``model="linear"``: the linear model solved in closed form by modal superposition;
  on each piecewise-linear input segment each mode is a forced oscillator with an exact
  solution, so there is no integration error at all.
* ``model="nonlinear"``: the full equations, integrated with a fixed-step explicit
  Runge-Kutta method of order 8 (the Dormand-Prince 8(5,3) tableau, used without its
  error estimator) whose steps land exactly on every breakpoint of every command, so the
  discontinuities in acceleration never fall inside a step. The step is
  ``max_phase_step / omega_max`` (omega_max the batch's highest linear natural frequency),
  and outputs between steps come from quintic Hermite interpolation of the angles using
  the angles, rates and angular accelerations at both ends of the step.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

from ._validate import positive
from .motion import _as_command
from .plants import SlenderPayloadCrane

_A = _dop.A[:_dop.N_STAGES, :_dop.N_STAGES]
_B = _dop.B
_C = _dop.C[:_dop.N_STAGES]

#: Default phase advance of the fastest mode per step (rad): keeps theta3 within ~3e-9 rad
#: of a tight adaptive reference even at 60 deg swing (see tests/test_simulate.py).
DEFAULT_PHASE_STEP = 0.25


@dataclass(frozen=True, eq=False)
class Response:
    """A simulated run. Angles in rad, shape ``batch + (n_time,)``; time in s, ``(n_time,)``.

    ``accel``, ``velocity`` and ``position`` are the trolley's (m/s^2, m/s, m), shape
    ``(n_commands, n_time)`` for a list of commands, ``(n_time,)`` for one.
    ``command_end`` is when each run's command ends (s, shape ``batch``).
    """

    time: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray
    accel: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    command_end: np.ndarray
    model: str
    crane: object = field(repr=False, default=None)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.theta3.shape[:-1]

    def to_pandas(self):
        """A long-format DataFrame: one row per run and time (needs pandas installed)."""
        try:
            import pandas as pd
        except ImportError as err:  # pragma: no cover - depends on the environment
            raise ImportError("Response.to_pandas needs pandas: pip install pandas") from err
        idx = np.indices(self.shape).reshape(len(self.shape), -1).T if self.shape else [()]
        frames = []
        for run, i in enumerate(idx):
            i = tuple(i)
            cmd = i[-1] if self.accel.ndim > 1 and i else None
            pick = (lambda a: a[cmd]) if cmd is not None else (lambda a: a)
            frames.append(pd.DataFrame({
                "run": run, "time": self.time, "theta1": self.theta1[i], "theta2": self.theta2[i],
                "theta3": self.theta3[i], "accel": pick(self.accel),
                "velocity": pick(self.velocity), "position": pick(self.position)}))
        return pd.concat(frames, ignore_index=True)

    def plot(self, path=None, title: str = ""):
        """theta3 (deg) and the trolley velocity against time; saved to ``path`` if given."""
        from .study.figures import response_figure, save

        fig = response_figure(self, title)
        if path is not None:
            save(fig, path)
        return fig


def _commands(command):
    if isinstance(command, (list, tuple)):
        if not command:
            raise ValueError("command must not be an empty list")
        return [_as_command(c) for c in command]
    return [_as_command(command)]


def _segment_table(cmds, t_end):
    """Union of every command's breakpoints up to t_end; per-command (accel, jerk) on each."""
    bp = np.unique(np.concatenate([c.breakpoints for c in cmds] + [[0.0, t_end]]))
    bp = bp[bp <= t_end]
    bp = bp[np.concatenate([[True], np.diff(bp) > 1e-12])]
    if bp[-1] < t_end:
        bp = np.append(bp, t_end)
    starts = bp[:-1]
    a = np.empty((len(cmds), starts.size))
    j = np.empty_like(a)
    for k, c in enumerate(cmds):
        a[k], j[k] = c.segment_values(starts)
    return bp, a, j


def simulate(crane, command, t_end: float, dt: float = 0.01, model: str = "nonlinear",
             initial_state=None, max_phase_step: float = DEFAULT_PHASE_STEP) -> Response:
    """Simulate the swing of ``crane`` under trolley ``command`` from 0 to ``t_end`` s.

    ``crane``: a crane model, possibly batched (lengths arrays). ``command``: an
    :class:`~antisway.motion.AccelCommand`, a move with ``.command()``, or a list of them
    (a command batch, broadcast against the crane batch as a trailing axis). Outputs are
    sampled every ``dt`` s up to the first sample at or after ``t_end``. ``initial_state`` (batch + (n_states,)) defaults to rest.
    ``t_end`` must not come before the (last) command ends.
    """
    cmds = _commands(command)
    dt = positive("dt", dt, allow_array=False)
    t_end = positive("t_end", t_end, allow_array=False)
    last_end = max(c.end_time for c in cmds)
    if t_end < last_end:
        raise ValueError(f"t_end must be >= the command's end time {last_end:g} s (got {t_end!r})")
    if model not in ("linear", "nonlinear"):
        raise ValueError(f"model must be 'linear' or 'nonlinear' (got {model!r})")
    positive("max_phase_step", max_phase_step, allow_array=False)

    n_cmd = len(cmds)
    shape = np.broadcast_shapes(crane.shape, (n_cmd,)) if n_cmd > 1 else crane.shape
    flat = crane.flat(shape)
    N = int(np.prod(shape, dtype=int))
    cmd_index = (np.broadcast_to(np.arange(n_cmd), shape).ravel() if n_cmd > 1
                 else np.zeros(N, dtype=int))
    n = crane.n_states
    y0 = np.zeros((n, N))
    if initial_state is not None:
        y0 = np.broadcast_to(np.asarray(initial_state, float), shape + (n,)).reshape(N, n).T.copy()

    # sample every dt up to the first sample at or after t_end
    time = dt * np.arange(int(np.ceil(t_end / dt - 1e-9)) + 1)
    table = _segment_table(cmds, float(time[-1]))
    if model == "linear":
        angles = _linear(flat, table, cmd_index, time, y0)
    else:
        angles = _nonlinear(flat, table, cmd_index, time, y0, max_phase_step)
    th1 = angles[0].reshape(shape + (time.size,))
    th2 = angles[-1].reshape(shape + (time.size,))
    th3 = _payload_angle_chunked(flat, angles).reshape(shape + (time.size,)) \
        if isinstance(flat, SlenderPayloadCrane) else th1
    sig = np.array([c.evaluate(time) for c in cmds])  # (n_cmd, 3, nt)
    if n_cmd == 1:
        sig = sig[0]
        acc, vel, pos = sig
    else:
        acc, vel, pos = sig[:, 0], sig[:, 1], sig[:, 2]
    ends = np.array([c.end_time for c in cmds])[cmd_index].reshape(shape)
    return Response(time, th1, th2, th3, acc, vel, pos, ends, model, crane)


def _payload_angle_chunked(flat, angles, rows: int = 64):
    """theta3 for (2, N, nt) angles, a block of cranes at a time to stay in cache."""
    l, lp = flat._lengths()
    out = np.empty(angles.shape[1:])
    for i in range(0, out.shape[0], rows):
        sl = slice(i, i + rows)
        out[sl] = flat.payload_angle_with(l[sl, None], lp[sl, None], angles[0, sl], angles[1, sl])
    return out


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
    theta = np.empty((n_ang, q.shape[0], time.size))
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
        theta[:, :, sl] = block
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

def _hermite5(s):
    """Quintic Hermite basis at fractions ``s`` of a step, shape (6, len(s))."""
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    return np.array([1 - 10 * s3 + 15 * s4 - 6 * s5,
                     s - 6 * s3 + 8 * s4 - 3 * s5,
                     0.5 * (s2 - 3 * s3 + 3 * s4 - s5),
                     10 * s3 - 15 * s4 + 6 * s5,
                     -4 * s3 + 7 * s4 - 3 * s5,
                     0.5 * (s3 - 2 * s4 + s5)])


#: Cost model of one right-hand-side evaluation on this kind of machine: a fixed part
#: (numpy call overhead) plus a part per crane (float64 sin/cos dominate), in us.
_EVAL_FIXED_US, _EVAL_PER_CRANE_US = 20.0, 0.04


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
            c = best[i] + w[cuts[j] - 1] * (_EVAL_FIXED_US + _EVAL_PER_CRANE_US * (cuts[j] - cuts[i]))
            if c < best[j]:
                best[j], prev[j] = c, i
    groups, j = [], cuts.size - 1
    while j > 0:
        groups.append(order[cuts[prev[j]]:cuts[j]])
        j = prev[j]
    return groups[::-1]


def _nonlinear(flat, table, cmd_index, time, y0, phase_step):
    na = flat.n_states // 2
    out = np.empty((na, y0.shape[1], time.size))
    w_max = flat.natural_frequencies().max(axis=-1)
    for idx in _frequency_groups(w_max):
        sub = flat.take(idx)
        out[:, idx, :] = _integrate(sub.column_rhs(), table, cmd_index[idx], time, y0[:, idx],
                                    phase_step / float(w_max[idx].max()), na)
    return out


def _integrate(rhs, table, cmd_index, time, y0, h_max, na):
    """Fixed-step RK8 over every segment of ``table``; angles at ``time``, (na, N, nt)."""
    bp, a_tab, j_tab = table
    n, N = y0.shape
    out = np.empty((na, N, time.size))
    same_cmd = a_tab.shape[0] == 1
    n_st = _dop.N_STAGES
    K = np.empty((n_st, n, N))
    K2 = K.reshape(n_st, n * N)  # stages as rows: one BLAS product per stage combination
    y = y0.copy()
    i_out = 0
    nt = time.size
    for s in range(bp.size - 1):
        t_seg, t_next = bp[s], bp[s + 1]
        a_c, j_c = a_tab[:, s], j_tab[:, s]
        if same_cmd:
            a_s, j_s = float(a_c[0]), float(j_c[0])
        else:
            a_s, j_s = a_c[cmd_index], j_c[cmd_index]
        steps = max(1, int(np.ceil((t_next - t_seg) / h_max - 1e-9)))
        h = (t_next - t_seg) / steps
        hA = h * _A
        hB = h * _B
        f = rhs(y, a_s)
        last_segment = s == bp.size - 2
        for k in range(steps):
            t0 = t_seg + k * h
            tau0 = t0 - t_seg
            K[0] = f
            yf = y.reshape(-1)
            for i in range(1, n_st):
                ys = (yf + hA[i, :i] @ K2[:i]).reshape(n, N)
                K[i] = rhs(ys, a_s + j_s * (tau0 + _C[i] * h))
            y_new = (yf + hB @ K2).reshape(n, N)
            f_new = rhs(y_new, a_s + j_s * (tau0 + h))
            t1 = t_seg + (k + 1) * h if k < steps - 1 else t_next
            stop = nt if (last_segment and k == steps - 1) else \
                int(np.searchsorted(time, t1 - 1e-12, side="left"))
            if stop > i_out:
                H = _hermite5((time[i_out:stop] - t0) / h)
                out[:, :, i_out:stop] = (
                    y[:na, :, None] * H[0] + h * y[na:, :, None] * H[1]
                    + h * h * f[na:, :, None] * H[2] + y_new[:na, :, None] * H[3]
                    + h * y_new[na:, :, None] * H[4] + h * h * f_new[na:, :, None] * H[5])
                i_out = stop
            y, f = y_new, f_new
    return out
