"""Closed-loop simulation: the controller at its sample time, the nonlinear chain between.

Each sample ``k`` (time ``k dt``): the sensors read the plant (encoders every sample, a
sway frame every ``period``, reaching the controller ``latency`` later, possibly lost),
the controller turns the readings into a velocity set-point, the drive ramps to it and
its speed loop lags (:class:`~antisway.control.drive.Drive`, integrated exactly), and the
compiled kernel (:mod:`.loop_kernel`) carries every lane's chain to the next sample under
that trolley acceleration, the hoist profile and the wind. The controller is vectorised
over the batch, the kernel parallel over it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validate import count, positive
from ..simulation.stepping import (
    N_STAGES,
    RK_A,
    RK_B,
    RK_C_END,
    check_hoist,
    hoist_tables,
    shortest_rope,
    step_grid,
)
from ..plants.wind import Wind
from .controller import SwayController, reading_status
from .drive import Drive
from .linear_model import point_arms
from .sensor_sampling import SensorSampler
from .sensors import Sensors, quantise

__all__ = ["MAX_RUN_TIME", "ClosedLoopResponse", "simulate_closed_loop"]

#: Phase advance of the fastest mode per integration step, rad (as the open-loop path).
PHASE_STEP = 0.25
#: Longest closed-loop run, s (its record holds a dozen arrays of lanes x samples).
MAX_RUN_TIME = 3600.0


@dataclass(frozen=True, eq=False)
class ClosedLoopResponse:
    """A closed-loop run of N lanes sampled at the controller's sample times.

    Parameters
    ----------
    time : ndarray, shape (K,)
        s.
    theta3 : ndarray, shape (N, K)
        Angle of the lowest body's centre of mass seen from the trolley, rad.
    angles : ndarray, shape (N, n_links, K)
        Every link angle, rad.
    trolley, trolley_velocity, trolley_accel : ndarray, shape (N, K)
        m, m/s, m/s^2.
    rope_length : ndarray, shape (N, K)
        The true rope length, m.
    load_offset : ndarray, shape (N, K)
        Horizontal position of the load (the lowest body's centre of mass) relative to the
        trolley, m.
    measurements : dict of ndarray (N, K)
        ``trolley`` and ``rope`` (encoders, m), ``sway`` (the frame that reached the
        controller at that sample; NaN where none did) and ``sway_true`` (what a perfect
        sway sensor would read at that sample).
    estimates : dict of ndarray (N, K)
        The observer's ``load_offset`` deviation (m) and ``force`` (N); empty for the
        feedforward alone.
    commands : ndarray, shape (N, K)
        The velocity set-point sent at each sample, m/s.
    status : ndarray of int, shape (N, K)
        The controller's status bits (:data:`antisway.control.STATUS`).
    target : float
        The target of the move, m.
    drive : Drive
    """

    time: np.ndarray
    theta3: np.ndarray
    angles: np.ndarray
    trolley: np.ndarray
    trolley_velocity: np.ndarray
    trolley_accel: np.ndarray
    rope_length: np.ndarray
    load_offset: np.ndarray
    measurements: dict
    estimates: dict
    commands: np.ndarray
    status: np.ndarray
    target: float
    drive: Drive = field(repr=False, default=None)

    @property
    def load_position(self) -> np.ndarray:
        """The load's horizontal position, m, (N, K)."""
        return self.trolley + self.load_offset


def _sway_reading(sway, arms, theta, scale):
    """What the sway sensor sees without noise (N,): the offset of its point (the rope's arm
    scaled with the rope, ``scale`` (N,)), or the top link's angle."""
    if sway.kind != "offset":
        return theta[:, 0]
    return np.sum(arms * np.sin(theta), axis=1) + (scale - 1.0) * arms[:, 0] * np.sin(theta[:, 0])


def _checked(crane, controller, t_end, seed, sensors, drive, wind, hoist):
    """The arguments of :func:`simulate_closed_loop`, checked: (t_end, seed, sensors, drive,
    hoist), the defaults taken from the controller's design."""
    if not isinstance(controller, SwayController):
        raise ValueError(f"controller must be an antisway.control.SwayController "
                         f"(got {type(controller).__name__})")
    design = controller.design
    t_end = positive("t_end", t_end, allow_array=False)
    if t_end > MAX_RUN_TIME:
        raise ValueError(f"t_end must lie in (0, {MAX_RUN_TIME:g}] s (got {t_end!r})")
    seed = count("seed", seed, 0, 2**63 - 1)
    sensors = design.sensors if sensors is None else sensors
    if not isinstance(sensors, Sensors):
        raise ValueError(f"sensors must be an antisway.control.Sensors (got {type(sensors).__name__})")
    drive = design.drive if drive is None else drive
    if not isinstance(drive, Drive):
        raise ValueError(f"drive must be an antisway.control.Drive (got {type(drive).__name__})")
    if wind is not None and not isinstance(wind, Wind):
        raise ValueError(f"wind must be an antisway.Wind (got {type(wind).__name__})")
    hoist = check_hoist(hoist)
    if crane.n_links != design.n_links:
        raise ValueError(f"crane has {crane.n_links} links but the controller was designed for "
                         f"{design.n_links}")
    return t_end, seed, sensors, drive, hoist


@dataclass(frozen=True, eq=False)
class _Grid:
    """The shared step grid of a closed-loop run: step starts ``t0`` and lengths ``h`` (S,) s,
    the first step of each sample ``first`` (K,), the hoist's and the wind's values at the
    stages, the chains' kernel parameters and the RK stage fractions ``C``."""

    t0: np.ndarray
    h: np.ndarray
    first: np.ndarray
    hoist_tab: np.ndarray
    wind_tab: np.ndarray
    params: np.ndarray
    C: np.ndarray


def _step_grid(flat, time, hoist, wind, rope_error, drive, dt) -> _Grid:
    """Every sample, hoist and gust breakpoint, stepped finely enough for the fastest mode
    at the shortest rope and for the drive's lag."""
    extra = [getattr(hoist, "breakpoints", ()) if hoist is not None else (),
             wind.breakpoints if wind is not None else ()]
    bp = np.unique(np.concatenate([time] + [np.asarray(e, float) for e in extra]))
    bp = bp[(bp >= 0) & (bp <= time[-1])]
    bp = bp[np.concatenate([[True], np.diff(bp) > 1e-9])]
    probe = flat
    if hoist is not None:
        shortest = shortest_rope(hoist, bp, 0.5)
        probe = flat.scaled(shortest * rope_error / np.asarray(flat.rope_length))
    h_max = PHASE_STEP / float(probe.natural_frequencies().max())
    if drive.lag > 0:
        h_max = min(h_max, max(drive.lag, dt / 64))
    seg, t0, h, _ = step_grid(bp, h_max)
    hoist_tab = np.zeros((t0.size, N_STAGES + 1, 3)) if hoist is None else hoist_tables(hoist, bp, seg, t0, h)
    t_stage = t0[:, None] + RK_C_END[None, :] * h[:, None]
    wind_tab = np.zeros(t_stage.shape) if wind is None else np.ascontiguousarray(wind.at(t_stage))
    first = np.searchsorted(t0, time - 1e-12)
    params = np.ascontiguousarray(flat.kernel_parameters(None if wind is None else wind.center))
    C = np.ascontiguousarray(RK_C_END[:N_STAGES])
    return _Grid(t0, h, first, hoist_tab, wind_tab, params, C)


def _open_loop(controller, sensors, drive, rng, outages, rec, status, time, rope_read):
    """A feedforward's set-points and the drive's response, computed ahead for one lane
    (all lanes are driven alike), and the encoder readings and sway frames' draws of the
    whole run, drawn in the order the sample-by-sample loop draws them.

    Fills ``rec``'s trolley, command, reading and estimate rows and ``status``; returns the
    drive's acceleration coefficients ``alpha, beta`` (K - 1,) of every sample but the last
    and the frames ``(capture sample, noise draws (N,), lost (N,))``.
    """
    N, K = status.shape
    dt = controller.design.dt
    setpoints = controller.feedforward_ahead(K)
    cmd = drive.ramp_sequence(0.0, setpoints, dt)  # the drive's own ramp generator
    x, v, a, alpha, beta = drive.run(cmd, dt)
    sway = sensors.sway
    frame_every = sway.frame_samples(dt) if sway is not None else 0
    # a generator fills an array draw by draw, so one call for many samples gives the
    # numbers of one call per sample
    frames = []
    if sway is None:
        noise = rng.standard_normal((K, N))
    else:
        noise = np.empty((K, N))
        for k in range(0, K, frame_every):
            noise[k] = rng.standard_normal(N)
            draws = rng.standard_normal(N)
            lost = rng.random(N) < sway.dropout
            if any(s <= time[k] < e for s, e in outages):
                lost[:] = True
            frames.append((k, draws, lost))
            noise[k + 1:k + frame_every] = rng.standard_normal(
                (min(k + frame_every, K) - k - 1, N))
    for key, row in (("x", x), ("v", v), ("a", a), ("cmd", cmd)):
        rec[key][:] = row
    with np.errstate(invalid="ignore", over="ignore"):
        rec["m_x"][:] = quantise(x[:, None] + sensors.trolley_noise * noise,
                                 sensors.trolley_quantum).T
        rec["m_l"][:] = quantise(rope_read, sensors.rope_quantum)
    for key in ("m_s", "s_true", "e_load", "e_force"):
        rec[key][:] = np.nan
    status[:] = reading_status(rec["m_x"], rec["m_l"])
    return alpha, beta, frames


def simulate_closed_loop(crane, controller: SwayController, t_end: float, *, target=None,
                         hoist=None, wind=None, sensors: Sensors | None = None,
                         drive: Drive | None = None, rope_error=1.0, seed: int = 0,
                         outages=(), initial_state=None, progress=None) -> ClosedLoopResponse:
    """Run ``controller`` on ``crane`` (a batch of lanes) from 0 to ``t_end`` s.

    Parameters
    ----------
    crane : Crane
        The true plants, any batch shape (flattened into N lanes).
    controller : SwayController
    t_end : float
        s; the run ends at the first sample at or after it.
    target : float, optional
        The move's target for the record (default the controller reference's), m.
    hoist : HoistMove or object with length(t), speed(t), accel(t), optional
        What the hoist encoder reads over time, m; each lane's rope is ``rope_error``
        times it.
    wind : Wind, optional
        Force on the load, N (the same for every lane).
    sensors : Sensors, optional
        The sensors fitted (default those the controller was designed for).
    drive : Drive, optional
        The true drive (default the controller's).
    rope_error : float or array_like
        True rope length over what the hoist encoder reads (batch-broadcast): the model
        error of the rope.
    seed : int
        Of the sensors' noise and dropouts.
    outages : sequence of (start, end)
        Times (s) when no sway frame gets through.
    initial_state : array_like, optional
        batch + (2 n_links,), rad and rad/s; default rest.
    progress : callable, optional
        ``progress(done, total)`` in lane-samples, about a hundred times over the run.

    Returns
    -------
    ClosedLoopResponse
    """
    t_end, seed, sensors, drive, hoist = _checked(crane, controller, t_end, seed, sensors, drive,
                                                  wind, hoist)
    lanes = _Lanes(crane, controller.design.dt, t_end, rope_error, initial_state, hoist, wind,
                   drive, sensors)
    outages = [(float(a), float(b)) for a, b in outages]
    rng = np.random.default_rng(seed)
    controller.start(lanes.N, lanes.rope_read[:, 0])
    # an open-loop feedforward reads no measurement: its set-points and the drive's
    # response are known before the plant moves, so they are computed ahead for one lane
    # (every lane gets the same) and the plant runs afterwards, in one compiled call
    if controller.mode == "feedforward":
        _run_open_loop(lanes, controller, sensors, drive, rng, outages, hoist)
        if progress is not None:
            progress(lanes.K * lanes.N, lanes.K * lanes.N)
    else:
        _run_closed_loop(lanes, controller, sensors, drive, rng, outages, hoist, progress)
    return _response(lanes, controller, target, hoist, drive)


class _Lanes:
    """The N lanes of a batch run: the flat plants, their state ``y`` (N, 2 n), the step
    grid, what the hoist encoder reads, the sensor's arms, and the records (N, K)."""

    def __init__(self, crane, dt, t_end, rope_error, initial_state, hoist, wind, drive,
                 sensors):
        shape = crane.shape
        self.N = N = int(np.prod(shape, dtype=int))
        self.flat = flat = crane.flat(shape)
        self.n = n = flat.n_links
        self.dt = dt
        self.rope_error = np.broadcast_to(positive("rope_error", rope_error),
                                          shape).reshape(N).astype(float)
        self.K = K = int(np.ceil(t_end / dt - 1e-9)) + 1
        self.time = time = dt * np.arange(K)
        self.y = np.zeros((N, 2 * n))
        if initial_state is not None:
            self.y = np.broadcast_to(np.asarray(initial_state, float),
                                     shape + (2 * n,)).reshape(N, 2 * n).copy()
            if not np.all(np.isfinite(self.y)):
                raise ValueError("initial_state must be finite")
        self.grid = _step_grid(flat, time, hoist, wind, self.rope_error, drive, dt)
        self.rope_read = (np.asarray(hoist.length(time), float)[None, :] if hoist is not None
                          else (np.asarray(flat.rope_length, float) / self.rope_error)[:, None]
                          * np.ones(K))
        self.sway = sway = sensors.sway
        self.arms = point_arms(flat, sway.point_seen) if sway is not None else None
        self.delay = sway.delay_samples(dt) if sway is not None else 0
        self.load_arms = point_arms(flat, "centre")
        self.L0 = np.asarray(flat.rope_length, float).reshape(N)
        self.rec = {k: np.empty((N, K)) for k in ("x", "v", "a", "cmd", "m_x", "m_l", "m_s",
                                                  "s_true", "e_load", "e_force")}
        self.status = np.zeros((N, K), int)
        self.angles = np.empty((N, n, K))

    def sway_now(self, k, link_angles):
        """What the sway sensor sees at sample ``k`` of every lane."""
        return _sway_reading(self.sway, self.arms, link_angles,
                             self.rope_read[:, k] * self.rope_error / self.L0)


def _run_open_loop(lanes, controller, sensors, drive, rng, outages, hoist):
    """The feedforward's set-points for one lane, then every plant in one compiled call,
    and the sway frames it would have read."""
    from ..plants.kernel import links_tag  # numba
    from .loop_kernel import advance_run  # numba: compiled only when first used

    g, K, N, n, time, rec = lanes.grid, lanes.K, lanes.N, lanes.n, lanes.time, lanes.rec
    alpha, beta, frames = _open_loop(controller, sensors, drive, rng, outages, rec,
                                     lanes.status, time, lanes.rope_read)
    states = np.full((N, K, 2 * n), np.nan)
    left = np.empty(N, np.int64)
    steps = g.first[-1] if K > 1 else 0
    sample_of = np.repeat(np.arange(K - 1), np.diff(g.first)).astype(np.int64)
    alphas, betas = (np.ascontiguousarray(np.broadcast_to(c[:, None], (K - 1, N)))
                     for c in (alpha, beta))
    advance_run(links_tag(n), g.params, lanes.y,
                np.ascontiguousarray(g.t0[:steps] - time[sample_of]),
                np.ascontiguousarray(g.h[:steps]), sample_of, alphas, betas, drive.lag,
                lanes.rope_error, np.ascontiguousarray(g.hoist_tab[:steps, :N_STAGES]),
                hoist is not None, np.ascontiguousarray(g.wind_tab[:steps, :N_STAGES]), RK_A,
                RK_B, g.C, states, left)
    if np.any(left >= 0):
        k = int(left[left >= 0].min())
        raise ValueError(f"the closed loop left the model near t = {time[k]:.3g} s (a link "
                         "swung past horizontal): the controller is unstable on this plant")
    lanes.angles[:] = np.moveaxis(states[:, :, :n], 1, 2)
    sway = lanes.sway
    if sway is not None:
        with np.errstate(invalid="ignore", over="ignore"):
            for k in range(K):
                rec["s_true"][:, k] = lanes.sway_now(k, states[:, k, :n])
            for j, draws, lost in frames:
                if j + lanes.delay < K:
                    val = quantise(rec["s_true"][:, j] + sway.noise * draws, sway.quantum)
                    rec["m_s"][:, j + lanes.delay] = np.where(lost, np.nan, val)


def _run_closed_loop(lanes, controller, sensors, drive, rng, outages, hoist, progress):
    """Sample by sample: the sensors read every lane, the controller answers, the drive
    ramps and lags, and the compiled kernel carries the plants to the next sample."""
    from ..plants.kernel import links_tag  # numba
    from .loop_kernel import advance_sample  # numba: compiled only when first used

    g, K, N, n, time, rec, y = lanes.grid, lanes.K, lanes.N, lanes.n, lanes.time, lanes.rec, lanes.y
    dt = lanes.dt
    x, v, a, r = np.zeros(N), np.zeros(N), np.zeros(N), np.zeros(N)
    sampler = SensorSampler(sensors, dt, N, rng, outages=outages)
    every = max(1, K // 100)
    with np.errstate(invalid="ignore", over="ignore"):
        for k in range(K):
            lanes.angles[:, :, k] = y[:, :n]
            rec["x"][:, k], rec["v"][:, k], rec["a"][:, k] = x, v, a
            m_x, m_l = sampler.encoders(k, x, lanes.rope_read[:, k])
            true = lanes.sway_now(k, y[:, :n]) if lanes.sway is not None else None
            rec["s_true"][:, k] = true if true is not None else np.nan
            got = sampler.frame(k, true)
            frame = None if got is None else (k - got[1], got[0])
            rec["m_x"][:, k], rec["m_l"][:, k] = m_x, m_l
            rec["m_s"][:, k] = frame[1] if frame is not None else np.nan
            r_new, st = controller.step(m_x, m_l, frame)
            if progress is not None and (k % every == 0 or k == K - 1):
                progress((k + 1) * N, K * N)
            lanes.status[:, k] = st
            _record_estimate(rec, k, controller, n)
            r_new = drive.ramp(r, r_new, dt)  # the drive's own ramp generator
            rec["cmd"][:, k] = r_new
            if k == K - 1:
                break
            x, v, a, alpha, beta = drive.advance(x, v, a, r, r_new, dt)
            r = r_new
            i0, i1 = g.first[k], g.first[k + 1]
            advance_sample(links_tag(n), g.params, y, np.ascontiguousarray(g.t0[i0:i1] - time[k]),
                           np.ascontiguousarray(g.h[i0:i1]), np.ascontiguousarray(alpha),
                           np.ascontiguousarray(beta), drive.lag, lanes.rope_error,
                           np.ascontiguousarray(g.hoist_tab[i0:i1, :N_STAGES]), hoist is not None,
                           np.ascontiguousarray(g.wind_tab[i0:i1, :N_STAGES]), RK_A, RK_B, g.C)
            if not np.all(np.isfinite(y)) or np.any(np.abs(y[:, :n]) >= 0.5 * np.pi):
                raise ValueError(f"the closed loop left the model near t = {time[k + 1]:.3g} s "
                                 "(a link swung past horizontal): the controller is unstable "
                                 "on this plant")


def _record_estimate(rec, k, controller, n):
    """The observer's load offset and force at sample ``k`` (NaN without an observer)."""
    est = getattr(controller, "estimate", None)
    if est is None:
        rec["e_load"][:, k] = rec["e_force"][:, k] = np.nan
        return
    rec["e_load"][:, k] = np.sum(controller.tab["load_arms"] * est[:, :n], axis=1)
    rec["e_force"][:, k] = est[:, controller.design.n_states]


def _response(lanes, controller, target, hoist, drive) -> ClosedLoopResponse:
    """The run's response: theta3, the load's offset on the true rope, the records."""
    rec, angles, n = lanes.rec, lanes.angles, lanes.n
    rope_true = lanes.rope_read * lanes.rope_error[:, None]
    theta3 = lanes.flat.payload_angle(*(angles[:, j] for j in range(n)),
                                      rope_length=rope_true if hoist is not None else None)
    sines = np.sin(angles)
    load_offset = np.einsum("nj,njk->nk", lanes.load_arms, sines) \
        + (rope_true / lanes.L0[:, None] - 1.0) * lanes.load_arms[:, :1] * sines[:, 0]
    target = controller.reference.target if target is None else float(target)
    meas = {"trolley": rec["m_x"], "rope": rec["m_l"], "sway": rec["m_s"], "sway_true": rec["s_true"]}
    est = {} if controller.mode == "feedforward" else {"load_offset": rec["e_load"], "force": rec["e_force"]}
    return ClosedLoopResponse(lanes.time, theta3, angles, rec["x"], rec["v"], rec["a"], rope_true,
                              load_offset, meas, est, rec["cmd"], lanes.status, target, drive)
