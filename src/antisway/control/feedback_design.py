"""The feedback design: LQR gains and the observer's model, tabulated over rope length.

At each tabulated rope length the sampled model (:mod:`.linear_model`) is augmented with
the wind force as a random-walk state ``F`` (N), which the observer estimates; the
regulator (python-control's ``dlqr``) acts on the chain, trolley and drive states, and
the estimated force moves the state it regulates to, the equilibrium under that force
with the load on its reference (so a steady push is rejected without offset). Between
tabulated lengths every matrix is interpolated linearly in the rope length.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import count, positive
from ..constants import TABLE_POINTS
from .drive import Drive
from .linear_model import point_arms, sampled_model
from .sensors import Sensors

__all__ = ["Weights", "ControlDesign", "design_feedback", "interpolation"]


@dataclass(frozen=True)
class Weights:
    """What the regulator trades, each as the size that costs one unit (Bryson's rule).

    Parameters
    ----------
    load_m : float
        Load position error, m.
    load_speed_m_s : float
        Load speed relative to the trolley (the swing's rate), m/s.
    link_rate : float
        Each link's angular rate, rad/s (damps the modes the load's motion hardly shows,
        a payload rocking about its hook).
    speed_m_s : float or None
        Trolley speed error, m/s (None: the drive's v_max).
    effort_m_s2 : float or None
        Set-point ramp rate, m/s^2 (None: the drive's a_max).
    force_rate_n : float
        How fast the observer lets the wind force change: random-walk intensity, N/sqrt(s).
    model_accel : float
        Model error the observer allows on each link's angular acceleration, rad/s^2/sqrt(s).
    drive_accel : float
        How far the observer lets the trolley's speed stray from the drive model (slip,
        load on the drive), m/s^2/sqrt(s).
    """

    load_m: float = 0.2
    load_speed_m_s: float = 0.3
    link_rate: float = 0.05
    speed_m_s: float | None = None
    effort_m_s2: float | None = None
    force_rate_n: float = 300.0
    model_accel: float = 0.01
    drive_accel: float = 0.01

    def __post_init__(self):
        for name in ("load_m", "load_speed_m_s", "link_rate", "force_rate_n", "model_accel",
                     "drive_accel"):
            object.__setattr__(self, name, positive(name, getattr(self, name), allow_array=False))
        for name in ("speed_m_s", "effort_m_s2"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, positive(name, getattr(self, name), allow_array=False))


@dataclass(frozen=True, eq=False)
class ControlDesign:
    """Tables of the feedback design over rope length (P tabulated lengths).

    Parameters
    ----------
    ropes : ndarray, shape (P,)
        m, ascending.
    Phi, Gamma : ndarray, shape (P, ma, ma), (P, ma)
        The observer's sampled model (``ma = m + 1``: the plant's m states and F).
    K : ndarray, shape (P, m)
        Regulator gains, m/s^2 per state unit: ``alpha = -K (z - z_eq)``.
    equilibrium : ndarray, shape (P, m)
        ``z_eq`` per newton of force.
    sway_arms : ndarray, shape (P, n_links)
        The sway sensor's row on the link angles (m, or 1 on the rope for an angle sensor).
    Qd : ndarray, shape (P, ma, ma)
        Process noise per sample.
    drive : Drive
    sensors : Sensors
    dt : float
        Sample time, s.
    n_links : int
    lagged : bool
    closed_loop_radius : ndarray, shape (P,)
        Largest closed-loop eigenvalue modulus of the regulated model (< 1: stable).
    Q : ndarray, shape (P, m, m)
        The regulator's state weight per sample; ``R`` (float) its input weight.
    """

    ropes: np.ndarray
    Phi: np.ndarray
    Gamma: np.ndarray
    K: np.ndarray
    equilibrium: np.ndarray
    sway_arms: np.ndarray
    load_arms: np.ndarray
    Qd: np.ndarray
    drive: Drive
    sensors: Sensors
    dt: float
    n_links: int
    lagged: bool
    closed_loop_radius: np.ndarray
    Q: np.ndarray = None
    R: float = 1.0

    @property
    def n_states(self) -> int:
        """Plant states of the model (without the force)."""
        return self.K.shape[-1]

    @property
    def x_index(self) -> int:
        return 2 * self.n_links

    def at(self, rope):
        """Every table interpolated at the lanes' rope lengths ``rope`` (N,) m: a dict of
        arrays with a leading lane axis."""
        i, w = interpolation(self.ropes, rope)
        out = {}
        for name in ("Phi", "Gamma", "K", "equilibrium", "sway_arms", "load_arms", "Qd"):
            tab = getattr(self, name)
            if tab.shape[0] == 1:
                out[name] = np.broadcast_to(tab[0], (np.size(rope),) + tab.shape[1:])
                continue
            wk = w.reshape((-1,) + (1,) * (tab.ndim - 1))
            out[name] = tab[i] * (1.0 - wk) + tab[i + 1] * wk
        return out


def interpolation(ropes, rope):
    """Left index and weight of each of ``rope`` (N,) in the ascending table ``ropes`` (P,),
    clamped to its ends."""
    rope = np.atleast_1d(np.asarray(rope, float))
    if ropes.size == 1:
        return np.zeros(rope.size, int), np.zeros(rope.size)
    i = np.clip(np.searchsorted(ropes, rope, side="right") - 1, 0, ropes.size - 2)
    w = np.clip((rope - ropes[i]) / (ropes[i + 1] - ropes[i]), 0.0, 1.0)
    return i, w


def design_feedback(crane_at, rope_range, drive: Drive, sensors: Sensors, dt: float,
                    weights: Weights = Weights(), table_points: int = TABLE_POINTS,
                    regulator: bool = True) -> ControlDesign:
    """Design the regulator and the observer's model over the hoisting range.

    Parameters
    ----------
    crane_at : callable
        ``crane_at(rope_lengths) -> Crane`` with batch shape ``(P,)``: the nominal rig at
        those rope lengths (m).
    rope_range : (float, float)
        Shortest and longest rope, m (equal: one length).
    drive : Drive
    sensors : Sensors
    dt : float
        Controller sample time, s.
    weights : Weights
    table_points : int
        Rope lengths tabulated over a hoisting range, in [2, 64].
    regulator : bool
        Design the LQR gains. ``False`` for a feedforward alone, which never reads them:
        its gains and spectral radii are NaN, and python-control is not loaded.

    Returns
    -------
    ControlDesign

    Raises
    ------
    ValueError
        Bad arguments, or a rope length where no stabilising gain exists.
    """
    dt = positive("dt", dt, allow_array=False)
    lo, hi = (float(v) for v in rope_range)
    if not (0 < lo <= hi):
        raise ValueError(f"rope_range must be (min, max) with 0 < min <= max m (got {rope_range!r})")
    P = 1 if hi == lo else count("table_points", table_points, 2, 64)
    ropes = np.linspace(lo, hi, P)
    crane = crane_at(ropes)
    model = sampled_model(crane, drive.model_lag(dt), dt)
    n, m = crane.n_links, model.n_states
    load = point_arms(crane, "centre")
    sway = sensors.sway
    if sway is None or sway.kind == "offset":
        sway_arms = point_arms(crane, "hook" if sway is None else sway.point)
    else:
        sway_arms = np.zeros((P, n))
        sway_arms[:, 0] = 1.0
    v_scale = weights.speed_m_s or drive.v_max
    u_scale = weights.effort_m_s2 or drive.a_max
    K = np.full((P, m), np.nan)
    Qs = np.empty((P, m, m))
    radius = np.full(P, np.nan)
    ct = None
    if regulator:
        import control as ct  # python-control: imported where a regulator is designed
    for p in range(P):
        Qs[p] = _state_weight(model, load[p], n, weights, v_scale)
        if regulator:
            K[p], radius[p] = _lqr_gain(ct, model.Phi[p], model.Gamma[p], Qs[p], u_scale, ropes[p])
    if regulator and np.any(radius >= 1.0):
        bad = float(ropes[int(np.argmax(radius))])
        raise ValueError(f"no stabilising feedback at rope length {bad:g} m (closed-loop "
                         f"eigenvalue {float(radius.max()):.6f}); change the [control] weights")
    Phi, Gamma, eq, Qd = _observer_model(model, crane, load, weights, dt)
    return ControlDesign(ropes, Phi, Gamma, K, eq, sway_arms, load, Qd, drive, sensors, dt, n,
                         model.lagged, radius, Qs, 1.0 / u_scale ** 2)


def _state_weight(model, load, n, weights, v_scale):
    """The regulator's state weight at one rope (m, m): the load's offset and speed, the
    trolley's speed, and a little on every state, which keeps the Riccati well posed."""
    m = model.n_states
    c_pos = model.row(load)
    c_pos[2 * n] = 1.0
    c_rate = np.zeros(m)
    c_rate[n:2 * n] = load
    c_v = np.zeros(m)
    c_v[2 * n + 1] = 1.0
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        Q = (np.outer(c_pos, c_pos) / weights.load_m ** 2 + np.outer(c_rate, c_rate)
             / weights.load_speed_m_s ** 2 + np.outer(c_v, c_v) / v_scale ** 2
             + 1e-6 * np.eye(m))
        idx = np.arange(n, 2 * n)
        Q[idx, idx] += 1.0 / weights.link_rate ** 2
    return Q


def _lqr_gain(ct, Phi, Gamma, Q, u_scale, rope):
    """(gain (m,), closed-loop spectral radius) of the discrete LQR at one rope of
    ``rope`` m, ``ct`` being python-control."""
    try:
        if not np.all(np.isfinite(Q)):
            raise ArithmeticError("a weight overflows")
        Kp, _, _ = ct.dlqr(Phi, Gamma[:, None], Q, np.array([[1.0 / u_scale ** 2]]))
    except (ValueError, TypeError, ArithmeticError, np.linalg.LinAlgError) as err:
        # the Riccati solver's own words ("symplectic pencil", ...) name no key
        raise ValueError(f"no LQR gain at rope length {rope:g} m: the Riccati equation "
                         f"has no stabilising solution for these weights ({type(err).__name__}"
                         "); change [control] load_m, load_speed_m_s or link_rate") from None
    K = np.asarray(Kp)[0]
    return K, float(np.max(np.abs(np.linalg.eigvals(Phi - np.outer(Gamma, K)))))


def _observer_model(model, crane, load, weights, dt):
    """(Phi, Gamma, equilibrium per newton, process noise) of the observer's model: the
    sampled model with the wind's force as a random-walk state."""
    P, m, n = model.Phi.shape[0], model.n_states, crane.n_links
    ma = m + 1
    Phi = np.zeros((P, ma, ma))
    Phi[:, :m, :m] = model.Phi
    Phi[:, :m, m] = model.Gw
    Phi[:, m, m] = 1.0
    Gamma = np.zeros((P, ma))
    Gamma[:, :m] = model.Gamma
    # equilibrium under a force F with the load on its reference: K theta = w F (statics),
    # trolley moved back by the load's offset
    stiff = crane.g * crane.gravity_moments()
    theta_eq = point_arms(crane, "centre") / stiff
    eq = np.zeros((P, m))
    eq[:, :n] = theta_eq
    eq[:, 2 * n] = -np.sum(load * theta_eq, axis=-1)
    Qd = np.zeros((P, ma, ma))
    Qd[:, m, m] = weights.force_rate_n ** 2 * dt
    idx = np.arange(n, 2 * n)
    Qd[:, idx, idx] = weights.model_accel ** 2 * dt
    Qd[:, 2 * n + 1, 2 * n + 1] = weights.drive_accel ** 2 * dt
    return Phi, Gamma, eq, Qd
