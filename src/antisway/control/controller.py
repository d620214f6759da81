"""The sampled controller: a Kalman filter with delayed frames, LQR, and the feedforward.

Every quantity the feedback sees is a deviation from the *reference*: what the trolley
encoder and the sway sensor read, sample by sample, when the feedforward's set-points
drive the nominal plant in still air (or, for feedback alone, the plant at rest on the
target). On the nominal plant in still air the deviations are zero, so the feedback
adds nothing to the feedforward; model error, wind and sensor noise make them non-zero
and the loop acts on them.

The observer is a Kalman filter on the deviation model (:mod:`antisway.control.feedback_design`), its covariance
propagated sample by sample so that measurement patterns (a 10 Hz sensor in a 100 Hz
loop, dropouts) are handled exactly. A sway frame that arrives ``d`` samples after its
capture is fused at its capture time: the filter goes back to its prediction for that
sample, updates with the frame and the encoder reading of then, and runs forward again
over the stored inputs and encoder readings (exact for a linear model, and at most ``d``
extra steps per frame). Without a frame for longer than one period plus the latency the
filter runs on its model and the encoders alone, and the status says so.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import CONTROL_MODES, ENGAGE_WHEN, REGULATE
from .feedback_design import ControlDesign
from .status import RUNTIME_STATUS

__all__ = ["MODES", "ENGAGE", "STATUS", "Reference", "reading_status", "SwayController"]

#: What the controller does (:data:`antisway.constants.CONTROL_MODES`).
MODES = CONTROL_MODES
#: When the feedback starts to act on top of a feedforward.
ENGAGE = ENGAGE_WHEN
#: Status bits returned every sample: the drive's controller's for the readings and the MPC.
STATUS = {k: RUNTIME_STATUS[k] for k in ("ok", "sway_lost", "trolley_invalid", "rope_invalid",
                                         "sway_invalid", "mpc_fallback")}


@dataclass(frozen=True, eq=False)
class Reference:
    """What the controller expects at each sample ``k`` (time ``k dt``).

    Parameters
    ----------
    setpoint : ndarray, shape (K,)
        The feedforward's velocity set-point commanded at sample k (reached by the drive's
        ramp at sample k + 1), m/s; 0 after the move.
    trolley : ndarray, shape (K,)
        The trolley encoder's reading, m.
    sway : ndarray, shape (K,)
        The sway sensor's reading (m, or rad for an angle sensor).
    target : float
        Where the move ends, m.
    """

    setpoint: np.ndarray
    trolley: np.ndarray
    sway: np.ndarray
    target: float

    @classmethod
    def at_rest(cls, target: float, n_samples: int) -> "Reference":
        """Feedback alone: the plant at rest on ``target`` from the start."""
        z = np.zeros(n_samples)
        return cls(z, np.full(n_samples, float(target)), z.copy(), float(target))

    @staticmethod
    def at(values, k):
        """``values`` (one of the reference's arrays) at sample(s) ``k``, held at its last
        value past the end."""
        return values[np.minimum(k, values.size - 1)]


def reading_status(trolley, rope) -> np.ndarray:
    """The status bits the encoder readings set: ``trolley_invalid`` where the trolley's is
    not finite, ``rope_invalid`` where the rope's is not a finite positive length.

    Parameters
    ----------
    trolley, rope : ndarray
        Readings, m (any shape, the same).

    Returns
    -------
    ndarray of int
        Bits of :data:`STATUS`.
    """
    trolley = np.asarray(trolley, float)
    rope = np.asarray(rope, float)
    status = np.where(np.isfinite(rope) & (rope > 0), 0, STATUS["rope_invalid"])
    return status | np.where(np.isfinite(trolley), 0, STATUS["trolley_invalid"])


class SwayController:
    """The controller of a batch of ``N`` lanes (cranes), stepped once per sample.

    Parameters
    ----------
    design : ControlDesign
    reference : Reference
    mode : {"feedforward", "feedback", "both"}
        ``feedback`` needs a reference made by :meth:`Reference.at_rest`.
    engage : {"after_move", "always"}
        When the feedback acts in ``both``: from the sample the feedforward's move ends
        (the observer runs from the start), or from the start. During a move, a model
        error's deviation from the reference is one the feedforward (a plan robust over the
        box) removes by the move's end; feedback acting on it then fights it.
    regulate : {"trolley", "load"}
        What the feedback holds on the reference under a steady push (the estimated wind
        force): the trolley (the chain at its deflected equilibrium), or the load (the
        trolley standing off against the push), as the drive's ``[control] regulate``.
    """

    #: The feedback law's name (a key of ``antisway.control.scenario.CONTROLLERS``).
    law = "lqr"

    def __init__(self, design: ControlDesign, reference: Reference, mode: str = "both",
                 engage: str = "after_move", *, regulate: str = "trolley"):
        if mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)} (got {mode!r})")
        if engage not in ENGAGE:
            raise ValueError(f"engage must be one of {', '.join(ENGAGE)} (got {engage!r})")
        if regulate not in REGULATE:
            raise ValueError(f"regulate must be one of {', '.join(REGULATE)} (got {regulate!r})")
        self.regulate = regulate
        moving = np.flatnonzero(np.abs(np.asarray(reference.setpoint)) > 1e-9)
        self.engage_sample = 0 if (engage == "always" or mode == "feedback" or not moving.size) \
            else int(moving[-1]) + 1
        self.design = design
        self.reference = reference
        self.mode = mode
        sway = design.sensors.sway
        self.frame_samples = sway.frame_samples(design.dt) if sway is not None else 0
        self.delay = sway.delay_samples(design.dt) if sway is not None else 0

    # --- state ------------------------------------------------------------------------

    def start(self, n_lanes: int, rope) -> None:
        """Reset to rest at the start of the reference, for ``n_lanes`` lanes on rope ``rope`` m."""
        d = self.design
        ma = d.n_states + 1
        self.N = int(n_lanes)
        self.z = np.zeros((self.N, ma))
        # the start is known: at rest, no force (a small spread keeps the filter alert)
        self.P = np.broadcast_to(np.eye(ma) * 1e-10, (self.N, ma, ma)).copy()
        self.P[:, -1, -1] = 1.0
        self.r = np.zeros(self.N)
        self.rope = np.broadcast_to(np.asarray(rope, float), (self.N,)).copy()
        self.sway_age = np.zeros(self.N, int)
        self._tab = self._tab_rope = None
        H = self.delay + 1
        self._hist = [None] * H
        self.k = 0

    def feedforward_ahead(self, n_samples: int) -> np.ndarray:
        """The set-points of the next ``n_samples`` samples of a feedforward alone, which reads
        no measurement: what :meth:`step` returns for them in every lane (the status bits
        of those samples are :func:`reading_status` of their readings).

        Parameters
        ----------
        n_samples : int

        Returns
        -------
        ndarray, shape (n_samples,)
            m/s.
        """
        if self.mode != "feedforward":
            raise ValueError(f"only a feedforward runs ahead (this controller's mode is "
                             f"{self.mode!r})")
        if not np.all(self.r == self.r[0]):
            raise ValueError("the lanes' set-points differ: step them one sample at a time")
        d = self.design
        ref = self.reference
        k = self.k + np.arange(int(n_samples))
        out = d.drive.ramp_sequence(float(self.r[0]), ref.at(ref.setpoint, k), d.dt)
        if out.size:
            self.r = np.full(self.N, out[-1])
        self.k += out.size
        return out

    # --- one sample -------------------------------------------------------------------

    def step(self, trolley, rope, frame=None):
        """Measurements of sample k in, set-points out.

        Parameters
        ----------
        trolley : ndarray, shape (N,)
            Trolley encoder, m (NaN: no reading).
        rope : ndarray, shape (N,)
            Hoist encoder, m (NaN or <= 0: no reading; the last good one is held).
        frame : (int, ndarray), optional
            A sway frame arriving now: the sample it was captured at and its values (N,)
            (NaN where it dropped out).

        Returns
        -------
        setpoint : ndarray, shape (N,)
            The drive's velocity set-point, m/s, within its limits.
        status : ndarray of int, shape (N,)
            Bits of :data:`STATUS`.
        """
        d = self.design
        k = self.k
        ref = self.reference
        trolley = np.asarray(trolley, float)
        rope = np.asarray(rope, float)
        status = reading_status(trolley, rope)
        rope_ok = np.isfinite(rope) & (rope > 0)
        self.rope = np.where(rope_ok, rope, self.rope)
        x_ok = np.isfinite(trolley)
        alpha_ref = (ref.at(ref.setpoint, k) - (ref.at(ref.setpoint, k - 1) if k else 0.0)) / d.dt
        if self.mode == "feedforward":
            r_new = d.drive.ramp(self.r, np.full(self.N, ref.at(ref.setpoint, k)), d.dt)
            self.r = r_new
            self.k += 1
            return r_new, status
        if self._tab is None or not np.array_equal(self.rope, self._tab_rope):
            self._tab, self._tab_rope = d.at(self.rope), self.rope.copy()
        tab = self.tab = self._tab
        H = len(self._hist)
        dy = np.where(x_ok, trolley - ref.at(ref.trolley, k), np.nan)
        self._hist[k % H] = {"z": self.z, "P": self.P, "dy": dy, "tab": tab, "du": None}
        self.sway_age += 1
        if frame is not None and 0 <= k - frame[0] < H and self._hist[frame[0] % H] is not None:
            j, values = frame
            values = np.asarray(values, float)
            valid = np.isfinite(values)
            status |= np.where(valid | (values != values), 0, STATUS["sway_invalid"])
            h = self._hist[j % H]
            z, P = self._update_trolley(h["z"], h["P"], h["dy"])
            row = np.zeros((self.N, d.n_states + 1))
            row[:, :d.n_links] = h["tab"]["sway_arms"]
            ds = np.where(valid, values - ref.at(ref.sway, j), 0.0)
            z, P = _update(z, P, row, ds, d.sensors.sway.variance, valid)
            self.sway_age = np.where(valid, k - j, self.sway_age)
            for i in range(j + 1, k + 1):
                prev = self._hist[(i - 1) % H]
                z, P = _predict(z, P, prev["tab"], prev["du"])
                self._hist[i % H]["z"], self._hist[i % H]["P"] = z, P
                z, P = self._update_trolley(z, P, self._hist[i % H]["dy"])
        else:
            z, P = self._update_trolley(self.z, self.P, dy)
        if d.sensors.sway is not None:
            lost = self.sway_age > self.frame_samples + self.delay + 1
            status |= np.where(lost, STATUS["sway_lost"], 0)
        m = d.n_states
        err = z[:, :m] - tab["equilibrium"] * z[:, m:]
        if self.regulate == "trolley":
            err[:, d.x_index] = z[:, d.x_index]
        alpha = alpha_ref
        if k >= self.engage_sample:
            alpha = alpha_ref + self._feedback(k, err, tab)
            status |= self.last_status
        r_new = d.drive.ramp(self.r, self.r + alpha * d.dt, d.dt)
        du = (r_new - self.r) / d.dt - alpha_ref
        self._hist[k % H]["du"] = du
        self.z, self.P = _predict(z, P, tab, du)
        self.estimate = z
        self.r = r_new
        self.k += 1
        return r_new, status

    def _feedback(self, k, err, tab):
        """The deviation of the set-point ramp rate from the feedforward's (N,), m/s^2: LQR."""
        self.last_status = 0
        return -np.einsum("ni,ni->n", tab["K"], err)

    def _update_trolley(self, z, P, dy):
        d = self.design
        row = np.zeros(d.n_states + 1)
        row[d.x_index] = 1.0
        valid = np.isfinite(dy)
        return _update(z, P, np.broadcast_to(row, z.shape), np.where(valid, dy, 0.0),
                       d.sensors.trolley_variance, valid)


def _predict(z, P, tab, du):
    Phi = tab["Phi"]
    z = np.matmul(Phi, z[:, :, None])[:, :, 0] + tab["Gamma"] * du[:, None]
    P = np.matmul(np.matmul(Phi, P), np.swapaxes(Phi, 1, 2)) + tab["Qd"]
    return z, 0.5 * (P + np.swapaxes(P, 1, 2))


def _update(z, P, row, y, var, valid):
    """A scalar Kalman update ``y = row . z + noise(var)`` in the lanes where ``valid``."""
    Ph = np.matmul(P, row[:, :, None])[:, :, 0]
    S = np.einsum("ni,ni->n", row, Ph) + var
    gain = np.where(valid[:, None], Ph / S[:, None], 0.0)
    innov = y - np.einsum("ni,ni->n", row, z)
    z = z + gain * innov[:, None]
    P = P - gain[:, :, None] * Ph[:, None, :]
    return z, P
