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
    d = rd.design
    dt = d.dt
    drive = d.drive if drive is None else drive
    sensors = d.sensors if sensors is None else sensors
    plant = _Plant(crane, rd, drive, wind, rope_error, sensors.sway)
    sampler = SensorSampler(sensors, dt, 1, np.random.default_rng(seed))
    rec = _Record(int(n_samples), crane.n_links)
    x, v, a, r = float(start), 0.0, 0.0, 0.0
    hl, hv = plant.L0 / rope_error, 0.0  # hoist encoder length and set-point
    state = {"status": 0, "trolley": x, "load": x, "rope": hl}
    for k in range(rec.size):
        t = k * dt
        L = hl * rope_error
        load = plant.load_offset(L)
        rec.plant(k, x, v, a, L, load, plant.y[0, :crane.n_links])
        readings = _readings(sampler, plant, k, x, hl, L)
        if corrupt is not None:
            readings = corrupt(k, t, dict(readings))
        inp = Inputs(readings["trolley"], readings["rope"], readings["sway"],
                     int(readings["sway_age"]), **commands(k, t, state))
        r_new, h_new, st = controller.step(inp)
        rec.controller(k, inp, readings, r_new, h_new, st, getattr(controller, "estimate", None))
        state = {"status": st, "trolley": x, "load": x + load, "rope": L, "k": k}
        if on_sample is not None and on_sample(k, state):
            rec.size = k + 1
            break
        if k == rec.size - 1:
            break
        r_new = _ramp(drive, r, r_new, dt)
        x1, v1, a1, alpha, beta = drive.advance(x, v, a, r, r_new, dt)
        plant.advance(t, alpha, beta, hl, hv, h_new)
        x, v, a, r = float(x1), float(v1), float(a1), r_new
        hl, hv = hl + 0.5 * (hv + h_new) * dt, h_new
    return rec.run(crane, dt)


class _Plant:
    """The true chain between samples: its state ``y`` (1, 2 n), stepped by the compiled
    kernel over sub-steps fine enough for its fastest mode and the drive's lag, with the
    rope the hoist pays out and the wind."""

    def __init__(self, crane, rd, drive, wind, rope_error, sway):
        from ..plants.kernel import links_tag  # numba
        from .loop_kernel import advance_one  # numba: compiled only when first used

        self._step, self._tag = advance_one, links_tag(crane.n_links)
        dt = rd.design.dt
        self.n, self.dt, self.drive, self.wind, self.rope_error = (crane.n_links, dt, drive,
                                                                   wind, rope_error)
        self.L0 = float(crane.rope_length)
        probe = crane.scaled(rd.rope_range[0] / self.L0)
        h_max = PHASE_STEP / float(np.max(probe.natural_frequencies()))
        if drive.lag > 0:
            h_max = min(h_max, max(drive.lag, dt / 64))
        n_sub = max(1, int(math.ceil(dt / h_max - 1e-9)))
        hs = dt / n_sub
        self.params = np.ascontiguousarray(
            crane.flat((1,)).kernel_parameters(None if wind is None else wind.center))
        self.C = np.ascontiguousarray(RK_C_END[:N_STAGES])
        self.s_off, self.h_arr = hs * np.arange(n_sub), np.full(n_sub, hs)
        self.t_stage = self.s_off[:, None] + self.C[None, :] * hs
        self.sway = sway
        self.arms = point_arms(crane, sway.point_seen) if sway is not None else None
        self.load_arms = point_arms(crane, "centre")
        self.y = np.zeros((1, 2 * self.n))
        # the kernel's per-sample arguments, filled in place each sample
        self._hoist_tab = np.empty(self.t_stage.shape + (3,))
        self._hoist_of = None  # the (hl, hv, h_new) the table holds
        self._no_wind = np.zeros(self.t_stage.shape)
        self._alpha, self._beta = np.zeros(1), np.zeros(1)
        self._rope_error = np.array([float(rope_error)])

    def _offset(self, arms, L):
        sin = np.sin(self.y[0, :self.n])
        terms = (arms * sin).tolist()  # summed in order, as numpy sums a few terms
        return float(sum(terms) + (L / self.L0 - 1.0) * arms[0] * sin[0])

    def load_offset(self, L) -> float:
        """The load's centre from the trolley at rope ``L``, m."""
        return self._offset(self.load_arms, L)

    def sway_truth(self, L) -> float:
        """What the sway sensor sees now: the offset of its point, m, or the top angle, rad."""
        return self._offset(self.arms, L) if self.sway.kind == "offset" else float(self.y[0, 0])

    def advance(self, t, alpha, beta, hl, hv, h_new):
        """One sample from ``t``: the trolley's acceleration ``alpha + beta s`` over it, the
        hoist ramping its set-point linearly from ``hv`` to ``h_new`` from length ``hl``."""
        t_stage = self.t_stage
        hoist_tab = self._hoist_tab
        if (hl, hv, h_new) != self._hoist_of:  # the same as the last sample's: kept
            jerk = (h_new - hv) / self.dt
            hoist_tab[:, :, 0] = hl + hv * t_stage + 0.5 * jerk * t_stage ** 2
            hoist_tab[:, :, 1] = hv + jerk * t_stage
            hoist_tab[:, :, 2] = jerk
            self._hoist_of = (hl, hv, h_new)
        wind_tab = (np.ascontiguousarray(self.wind.at(t + t_stage)) if self.wind is not None
                    else self._no_wind)
        self._alpha[0], self._beta[0] = alpha, beta
        self._step(self._tag, self.params, self.y, self.s_off, self.h_arr, self._alpha,
                   self._beta, self.drive.lag, self._rope_error, hoist_tab, True, wind_tab,
                   RK_A, RK_B, self.C)
        # a NaN fails the comparison; the few values as floats, without numpy's per-call cost
        y = self.y[0].tolist()
        if not (all(math.isfinite(v) for v in y) and max(abs(v) for v in y[:self.n]) < 0.5 * np.pi):
            raise ValueError(f"the closed loop left the model near t = {t + self.dt:.3g} s")


def _ramp(drive, previous: float, requested: float, dt: float) -> float:
    """:meth:`Drive.ramp <antisway.control.drive.Drive.ramp>` for one lane, on floats: the
    same operations (NaN holds; the step, then the speed limit)."""
    req = requested if math.isfinite(requested) else previous
    step = drive.a_max * dt
    return min(max(min(max(req, previous - step), previous + step), -drive.v_max), drive.v_max)


def _readings(sampler, plant, k, x, hl, L) -> dict:
    """What the sensors deliver at sample ``k``: the encoders and the sway frame with its
    age (NaN and -1 without a fresh frame)."""
    m_x, m_l = sampler.encoders_one(k, x, hl)
    true = plant.sway_truth(L) if sampler.is_capture(k) else math.nan
    got = sampler.frame(k, [true])
    frame, age = (float(got[0][0]), got[1]) if got is not None else (math.nan, -1)
    return {"trolley": m_x, "rope": m_l, "sway": frame, "sway_age": age}


class _Record:
    """The run's samples as they are made (``size`` shrinks when a run stops early)."""

    def __init__(self, size, n_links):
        self.size = size
        self.rec = {k: np.full(size, np.nan) for k in ("x", "v", "a", "l", "load", "cmd", "hcmd",
                                                      "m_x", "m_l", "m_s", "age", "force")}
        self.angles = np.full((n_links, size), np.nan)
        self.status = np.zeros(size, int)
        self.inputs = []

    def plant(self, k, x, v, a, L, load, angles):
        rec = self.rec
        rec["x"][k], rec["v"][k], rec["a"][k], rec["l"][k], rec["load"][k] = x, v, a, L, load
        self.angles[:, k] = angles

    def controller(self, k, inp, readings, r_new, h_new, st, estimate):
        rec = self.rec
        self.inputs.append(inp)
        rec["m_x"][k], rec["m_l"][k], rec["m_s"][k], rec["age"][k] = (
            readings["trolley"], readings["rope"], readings["sway"], readings["sway_age"])
        rec["cmd"][k], rec["hcmd"][k], self.status[k] = r_new, h_new, st
        if estimate is not None:
            rec["force"][k] = float(estimate[-1])

    def run(self, crane, dt) -> RuntimeRun:
        rec, cut = self.rec, slice(0, self.size)
        theta3 = crane.payload_angle(*self.angles[:, cut], rope_length=rec["l"][cut])
        return RuntimeRun(dt * np.arange(self.size), rec["x"][cut], rec["v"][cut],
                          rec["l"][cut], rec["load"][cut], rec["cmd"][cut], rec["hcmd"][cut],
                          self.status[cut], {"trolley": rec["m_x"][cut], "rope": rec["m_l"][cut],
                                             "sway": rec["m_s"][cut], "sway_age": rec["age"][cut]},
                          self.inputs, rec["a"][cut], np.asarray(theta3, float),
                          rec["force"][cut])
