"""One crane in closed loop with a runtime controller (Python or the generated C).

Each sample the sensors read the plant, an optional fault injector corrupts the readings,
the commands of the sample are asked for, the controller answers with trolley and hoist
set-points, the drives ramp to them (the trolley's speed loop lags, integrated exactly by
:class:`~antisway.control.drive.Drive`; the hoist follows its ramp), and the compiled
kernel carries the nonlinear chain to the next sample with the rope the hoist paid out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..simulation.stepping import N_STAGES, RK_A, RK_B, RK_C_END
from ..plants.wind import Wind
from .linear_model import point_arms
from .runtime import RUNTIME_STATUS, Inputs
from .sensor_sampling import SensorSampler

__all__ = ["RuntimeRun", "run_runtime"]

#: Phase advance of the fastest mode per integration step, rad.
PHASE_STEP = 0.25


@dataclass(frozen=True, eq=False)
class RuntimeRun:
    """A run sampled at the controller's sample times (K samples).

    Parameters
    ----------
    time, trolley, trolley_velocity, rope, load_offset, command, hoist_command : ndarray (K,)
        s, m, m/s, m (true rope), m (load from trolley), m/s, m/s.
    trolley_accel, theta3 : ndarray (K,)
        m/s^2; the angle of the lowest body's centre of mass seen from the trolley, rad.
    force_estimate : ndarray (K,)
        The observer's wind force after each sample, N (NaN for a controller that does
        not show its estimate).
    status : ndarray of int (K,)
    readings : dict of ndarray (K,)
        What reached the controller: ``trolley``, ``rope``, ``sway``, ``sway_age``.
    inputs : list of Inputs
        Everything the controller was given, sample by sample (to replay it).
    """

    time: np.ndarray
    trolley: np.ndarray
    trolley_velocity: np.ndarray
    rope: np.ndarray
    load_offset: np.ndarray
    command: np.ndarray
    hoist_command: np.ndarray
    status: np.ndarray
    readings: dict
    inputs: list
    trolley_accel: np.ndarray
    theta3: np.ndarray
    force_estimate: np.ndarray

    @property
    def load_position(self):
        return self.trolley + self.load_offset

    def has(self, name: str) -> np.ndarray:
        """Samples whose status has bit ``name`` (bool, (K,))."""
        return (self.status & RUNTIME_STATUS[name]) != 0


def run_runtime(crane, controller, rd, n_samples: int, commands, *, wind: Wind | None = None,
                drive=None, sensors=None, rope_error: float = 1.0, seed: int = 0,
                corrupt=None, start=0.0, on_sample=None) -> RuntimeRun:
    """Run ``controller`` on one crane for ``n_samples`` samples.

    Parameters
    ----------
    crane : Crane
        The true plant (batch ``()``), at the starting rope length.
    controller : object
        ``step(Inputs) -> (trolley set-point, hoist set-point, status)``, made for the
        readings at the start (:class:`~antisway.control.runtime.RuntimeController`, or
        its C twin).
    rd : RuntimeDesign
    n_samples : int
    commands : callable
        ``commands(k, t, state) -> dict`` of :class:`~antisway.control.runtime.Inputs`
        fields (target, mode, speed, hoist_mode, hoist_target, hoist_speed, stop, v_max,
        a_max); ``state`` holds ``status``, ``trolley``, ``load`` and ``rope`` of the
        previous sample.
    wind : Wind, optional
    drive : Drive, optional
        The true drive (default the design's).
    sensors : Sensors, optional
        Those fitted (default the design's).
    rope_error : float
        True rope over what the hoist encoder reads.
    seed : int
    corrupt : callable, optional
        ``corrupt(k, t, readings) -> readings`` (a dict: trolley, rope, sway, sway_age):
        faults injected.
    start : float
        Trolley position at the start, m.
    on_sample : callable, optional
        Called with ``(k, state)`` after each sample; return True to stop the run early.

    Returns
    -------
    RuntimeRun
    """
    from ..plants.kernel import links_tag  # numba
    from .loop_kernel import advance_one  # numba: compiled only when first used

    d = rd.design
    dt = d.dt
    drive = d.drive if drive is None else drive
    sensors = d.sensors if sensors is None else sensors
    n = crane.n_links
    rng = np.random.default_rng(seed)
    L0 = float(crane.rope_length)
    rope = L0 / rope_error  # what the encoder reads
    probe = crane.scaled(rd.rope_range[0] / L0)
    h_max = PHASE_STEP / float(np.max(probe.natural_frequencies()))
    if drive.lag > 0:
        h_max = min(h_max, max(drive.lag, dt / 64))
    n_sub = max(1, int(math.ceil(dt / h_max - 1e-9)))
    hs = dt / n_sub
    params = np.ascontiguousarray(crane.flat((1,)).kernel_parameters(None if wind is None else wind.center))
    C = np.ascontiguousarray(RK_C_END[:N_STAGES])
    s_off = hs * np.arange(n_sub)
    h_arr = np.full(n_sub, hs)
    t_stage = s_off[:, None] + C[None, :] * hs
    sway = sensors.sway
    arms = point_arms(crane, sway.point_seen) if sway is not None else None
    load_arms = point_arms(crane, "centre")
    sampler = SensorSampler(sensors, dt, 1, rng)
    K = int(n_samples)
    rec = {k: np.full(K, np.nan) for k in ("x", "v", "a", "l", "load", "cmd", "hcmd", "m_x", "m_l",
                                           "m_s", "age", "force")}
    angles = np.full((n, K), np.nan)
    status = np.zeros(K, int)
    inputs = []
    y = np.zeros((1, 2 * n))
    x = float(start)
    v = a = r = 0.0
    hl, hv = rope, 0.0  # hoist encoder length and set-point
    state = {"status": 0, "trolley": x, "load": x, "rope": rope}
    for k in range(K):
        t = k * dt
        L = hl * rope_error
        sin = np.sin(y[0, :n])
        load = float(np.sum(load_arms * sin) + (L / L0 - 1.0) * load_arms[0] * sin[0])
        rec["x"][k], rec["v"][k], rec["a"][k], rec["l"][k], rec["load"][k] = x, v, a, L, load
        angles[:, k] = y[0, :n]
        m_x, m_l = (float(v[0]) for v in sampler.encoders(k, [x], [hl]))
        true = math.nan
        if sampler.is_capture(k):
            true = (float(np.sum(arms * sin) + (L / L0 - 1.0) * arms[0] * sin[0])
                    if sway.kind == "offset" else float(y[0, 0]))
        got = sampler.frame(k, [true])
        frame, age = (float(got[0][0]), got[1]) if got is not None else (math.nan, -1)
        readings = {"trolley": m_x, "rope": m_l, "sway": frame, "sway_age": age}
        if corrupt is not None:
            readings = corrupt(k, t, dict(readings))
        inp = Inputs(readings["trolley"], readings["rope"], readings["sway"],
                     int(readings["sway_age"]), **commands(k, t, state))
        inputs.append(inp)
        r_new, h_new, st = controller.step(inp)
        rec["m_x"][k], rec["m_l"][k], rec["m_s"][k], rec["age"][k] = (
            readings["trolley"], readings["rope"], readings["sway"], readings["sway_age"])
        rec["cmd"][k], rec["hcmd"][k], status[k] = r_new, h_new, st
        est = getattr(controller, "estimate", None)
        if est is not None:
            rec["force"][k] = float(est[-1])
        state = {"status": st, "trolley": x, "load": x + load, "rope": L, "k": k}
        if on_sample is not None and on_sample(k, state):
            K = k + 1
            break
        if k == K - 1:
            break
        r_new = float(drive.ramp(r, r_new, dt))
        x1, v1, a1, alpha, beta = drive.advance(x, v, a, r, r_new, dt)
        # the hoist ramps its set-point linearly over the sample
        jerk = (h_new - hv) / dt
        hoist_tab = np.empty((n_sub, N_STAGES, 3))
        hoist_tab[:, :, 0] = hl + hv * t_stage + 0.5 * jerk * t_stage ** 2
        hoist_tab[:, :, 1] = hv + jerk * t_stage
        hoist_tab[:, :, 2] = jerk
        wind_tab = (np.ascontiguousarray(wind.at(t + t_stage)) if wind is not None
                    else np.zeros((n_sub, N_STAGES)))
        advance_one(links_tag(n), params, y, s_off, h_arr,
                       np.array([float(alpha)]), np.array([float(beta)]), drive.lag,
                       np.array([rope_error]), hoist_tab, True, wind_tab, RK_A, RK_B, C)
        if not np.all(np.isfinite(y)) or np.any(np.abs(y[0, :n]) >= 0.5 * np.pi):
            raise ValueError(f"the closed loop left the model near t = {t + dt:.3g} s")
        x, v, a, r = float(x1), float(v1), float(a1), r_new
        hl, hv = hl + 0.5 * (hv + h_new) * dt, h_new
    cut = slice(0, K)
    theta3 = crane.payload_angle(*angles[:, cut], rope_length=rec["l"][cut])
    return RuntimeRun(dt * np.arange(K), rec["x"][cut], rec["v"][cut], rec["l"][cut],
                      rec["load"][cut], rec["cmd"][cut], rec["hcmd"][cut], status[cut],
                      {"trolley": rec["m_x"][cut], "rope": rec["m_l"][cut],
                       "sway": rec["m_s"][cut], "sway_age": rec["age"][cut]}, inputs,
                      rec["a"][cut], np.asarray(theta3, float), rec["force"][cut])
