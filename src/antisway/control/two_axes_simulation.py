"""Both travel axes in closed loop on the spatial chain (:class:`~antisway.control.two_axes.
TwoAxisController`).

Each sample the encoders read the trolley (x), the bridge (y) and the hoist, the camera's
frame reads the seen point's offsets along x and y (one
:class:`~antisway.control.sensor_sampling.SensorSampler` of two lanes: independent noise
on each coordinate, and a frame lost whole), the controller answers with the three
set-points, each travel drive ramps and lags as :class:`~antisway.control.drive.Drive`, the hoist follows its ramp, and
the compiled RK8 of :mod:`antisway.plants.spatial_kernel` carries the spherical chain to
the next sample. The per-axis design is linear and uncoupled; this is where the coupling
of the two swing planes shows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..plants.spatial import as_spatial
from ..plants.wind import Wind
from ..simulation.stepping import N_STAGES, RK_A, RK_B, RK_C_END
from .linear_model import point_arms
from .sensor_sampling import SensorSampler
from .two_axes import TwoAxisController, TwoAxisDesign, TwoAxisInputs

__all__ = ["TwoAxisRun", "run_two_axes"]

#: Phase advance of the fastest mode per integration step, rad.
PHASE_STEP = 0.25


@dataclass(frozen=True, eq=False)
class TwoAxisRun:
    """A run sampled at the controller's sample times (K samples).

    Parameters
    ----------
    time : ndarray (K,)
        s.
    position, speed, command, load_offset : ndarray (2, K)
        Trolley (row 0, x) and bridge (row 1, y): m, m/s, the set-points sent (m/s), the
        load's offset from under the trolley (m).
    rope, hoist_command : ndarray (K,)
        m (true rope), m/s.
    status : ndarray of int (2, K)
        Each axis's status word.
    """

    time: np.ndarray
    position: np.ndarray
    speed: np.ndarray
    command: np.ndarray
    load_offset: np.ndarray
    rope: np.ndarray
    hoist_command: np.ndarray
    status: np.ndarray

    @property
    def load_position(self) -> np.ndarray:
        """The load's position, m, shape (2, K)."""
        return self.position + self.load_offset


def _offsets(state, n, arms, scale):
    """The offsets along x and y of the point whose link arms are ``arms`` (n,), the rope's
    arm scaled by ``scale`` (the true rope over the crane's), m."""
    out = np.zeros(2)
    for j in range(n):
        a, b = state[2 * j], state[2 * j + 1]
        arm = arms[j] * (scale if j == 0 else 1.0)
        out[0] += arm * math.sin(a) * math.cos(b)
        out[1] += arm * math.sin(b)
    return out


def run_two_axes(crane, controller: TwoAxisController, design: TwoAxisDesign, n_samples: int,
                 commands, *, wind: Wind | None = None, start=(0.0, 0.0), seed: int = 0,
                 rope_error: float = 1.0) -> TwoAxisRun:
    """Simulate both axes and the hoist in closed loop on the spatial chain.

    Parameters
    ----------
    crane : Crane
        The true crane at the starting rope (batch ``()``), put on spherical joints.
    controller : TwoAxisController
        Made for this start.
    design : TwoAxisDesign
        Its drives (each axis's ramp, limits and lag) and sensors.
    n_samples : int
    commands : callable
        ``commands(k, t) -> dict`` of :class:`~antisway.control.two_axes.TwoAxisInputs`
        command fields (``target_x``, ``target_y``, ``hoist_target``, ``stop``, ...).
    wind : Wind, optional
        A force on the load along x, N.
    start : (float, float)
        Trolley and bridge at the start, m.
    seed : int
        Of the sensors' noise and dropouts.
    rope_error : float
        True rope over what the hoist encoder reads.

    Returns
    -------
    TwoAxisRun

    Raises
    ------
    ValueError
        A run that leaves the model (the swing past 90 degrees).
    """
    dx, dy = design.trolley.design, design.bridge.design
    dt = dx.dt
    plant = _SpatialPlant(crane, design, wind, rope_error)
    rng = np.random.default_rng(seed)
    samplers = [SensorSampler(dx.sensors, dt, 1, rng) for _ in range(2)]  # the encoders
    camera = SensorSampler(dx.sensors, dt, 2, rng, one_frame=True)  # x and y of one frame
    K = int(n_samples)
    pos, spd, cmd, off = (np.zeros((2, K)) for _ in range(4))
    status = np.zeros((2, K), int)
    ropes, hcmd = np.zeros(K), np.zeros(K)
    x, v, a, r = [float(start[0]), float(start[1])], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
    hl, hv = plant.L0 / rope_error, 0.0
    drives = (dx.drive, dy.drive)
    for k in range(K):
        t = k * dt
        scale = hl * rope_error / plant.L0
        off[:, k] = plant.offsets(plant.load_arms, scale)
        pos[:, k], spd[:, k], ropes[k] = x, v, hl * rope_error
        enc = [samplers[i].encoders(k, [x[i]], [hl]) for i in range(2)]
        frames, age = _frame(camera, plant, k, scale)
        inp = TwoAxisInputs(float(enc[0][0][0]), float(enc[1][0][0]), float(enc[0][1][0]),
                            frames[0], frames[1], int(age), **commands(k, t))
        rx, ry, h_new, sx, sy = controller.step(inp)
        cmd[:, k], hcmd[k], status[:, k] = (rx, ry), h_new, (sx, sy)
        if k == K - 1:
            break
        acc = []
        for i, r_new in enumerate((rx, ry)):
            r_new = float(drives[i].ramp(r[i], r_new, dt))
            x1, v1, a1, alpha, beta = drives[i].advance(x[i], v[i], a[i], r[i], r_new, dt)
            acc.append(plant.accel(drives[i].lag, alpha, beta))
            x[i], v[i], a[i], r[i] = float(x1), float(v1), float(a1), r_new
        plant.advance(t, acc, hl, hv, h_new)
        hl, hv = hl + 0.5 * (hv + h_new) * dt, h_new
    return TwoAxisRun(dt * np.arange(K), pos, spd, cmd, off, ropes, hcmd, status)


class _SpatialPlant:
    """The true spherical chain between samples: its state ``y`` (4 n), stepped by the
    compiled RK8 over sub-steps fine enough for its fastest mode and both drives' lags,
    with the rope the hoist pays out and the wind along x."""

    def __init__(self, crane, design, wind, rope_error):
        from ..plants.spatial_kernel import integrate_spatial  # numba, loaded only when run

        self._step = integrate_spatial
        dx, dy = design.trolley.design, design.bridge.design
        self.dt, self.wind, self.rope_error = dx.dt, wind, rope_error
        spatial = as_spatial(crane)
        self.n = n = spatial.n_links
        self.L0 = float(crane.rope_length)
        probe = crane.scaled(design.trolley.rope_range[0] / self.L0)
        h_max = PHASE_STEP / float(np.max(probe.natural_frequencies()))
        for lag in (dx.drive.lag, dy.drive.lag):
            if lag > 0:
                h_max = min(h_max, max(lag, self.dt / 64))
        n_sub = max(1, int(math.ceil(self.dt / h_max - 1e-9)))
        hs = self.dt / n_sub
        C = np.asarray(RK_C_END[:N_STAGES])
        self.t_stage = hs * np.arange(n_sub)[:, None] + C[None, :] * hs
        L, m, c, J, dd = spatial.link_arrays()
        self.P = np.ascontiguousarray(np.concatenate([L, m, c, J, dd, [spatial.g]]))
        self.keep = np.zeros(n_sub, bool)
        self.keep[-1] = True
        self.h_arr = np.full(n_sub, hs)
        self.sway = dx.sensors.sway
        seen = point_arms(crane, self.sway.point_seen) if self.sway is not None else None
        self.seen = None if seen is None else np.asarray(seen, float).reshape(n)
        self.load_arms = np.asarray(point_arms(crane, "centre"), float).reshape(n)
        self.y = np.zeros(4 * n)

    def offsets(self, arms, scale):
        """The offsets along x and y of the point of link arms ``arms``, m (:func:`_offsets`)."""
        return _offsets(self.y, self.n, arms, scale)

    def accel(self, lag, alpha, beta):
        """One axis's acceleration at the sub-steps' stages, ``alpha + beta exp(-t / lag)``."""
        t_stage = self.t_stage
        return (alpha + beta * np.exp(-t_stage / lag) if lag > 0 else
                np.full(t_stage.shape, float(alpha)))

    def advance(self, t, acc, hl, hv, h_new):
        """One sample from ``t`` with both axes' accelerations ``acc`` and the hoist ramping
        its set-point from ``hv`` to ``h_new`` from the encoder length ``hl``."""
        t_stage, e = self.t_stage, self.rope_error
        jerk = (h_new - hv) / self.dt
        hoist_tab = np.empty(t_stage.shape + (3,))
        hoist_tab[:, :, 0] = (hl + hv * t_stage + 0.5 * jerk * t_stage ** 2) * e
        hoist_tab[:, :, 1] = (hv + jerk * t_stage) * e
        hoist_tab[:, :, 2] = jerk * e
        force = (np.asarray(self.wind.at(t + t_stage), float) if self.wind is not None
                 else np.zeros(t_stage.shape))
        self.y = self._step(self.P, self.n, self.y, self.h_arr, np.ascontiguousarray(acc[0], float),
                            np.ascontiguousarray(acc[1], float), hoist_tab,
                            np.ascontiguousarray(force), RK_A, RK_B, self.keep)[0]
        if not np.all(np.isfinite(self.y)):
            raise ValueError(f"the closed loop left the model near t = {t + self.dt:.3g} s")


def _frame(camera, plant, k, scale):
    """(x and y of the camera's frame, its age) at sample ``k``: NaN and -1 without a fresh
    frame (a frame lost is lost on both axes)."""
    if plant.sway is None:
        return [math.nan, math.nan], -1
    true = [math.nan, math.nan]
    if camera.is_capture(k):
        if plant.sway.kind == "offset":
            true = list(plant.offsets(plant.seen, scale))
        else:  # the rope's angles: in the x-z plane, and out of it
            true = [float(plant.y[0]), float(plant.y[1])]
    got = camera.frame(k, true)
    if got is None:
        return [math.nan, math.nan], -1
    return [float(got[0][0]), float(got[0][1])], got[1]
