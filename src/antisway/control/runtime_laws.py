"""The feedback laws of the runtime controller: the scheduled LQR and the constrained MPC.

A law turns the regulated error (the observer's estimate less the equilibrium under the
estimated force, the trolley against where the feedforward rests) into the set-point's
ramp rate, m/s^2, within the limits in force. Their arithmetic is written once, as kernels
that the C and the Structured Text print (:func:`~antisway.control.regulator_kernels.lqr_bounded`,
the MPC's solver of :mod:`antisway.control.mpc_solver`). A new law is one class here and one line in
:data:`RUNTIME_LAWS`.
"""
from __future__ import annotations

from .feedback_design import ControlDesign
from .mpc import HORIZON
from .mpc_solver import admm_tables, point_of, rate_of
from .regulator_kernels import lqr_bounded

__all__ = ["RUNTIME_LAWS", "DAMPER", "damper_lead", "LqrLaw", "MpcLaw"]

#: The saturated swing damper that the LQR hands the rate to while its own would pass
#: ``a_max`` (a clipped LQR loses the swing's phase and can pump a large swing up;
#: :func:`~antisway.control.regulator_kernels.swing_damper`): ``gain`` the linear damping
#: per rad/s of the first mode (a damping ratio of about ``gain / 2``), ``return`` the
#: bandwidth of the slow return of the trolley's mean position as a fraction of that
#: frequency, ``track`` the gain of its speed loop, 1/s, ``lead`` how far ahead of the
#: drive's declared lag the swing is taken, s, and ``exit`` the fraction of ``a_max`` the
#: LQR's own rate must fall within to take the rate back. Chosen on the example gantry's
#: box with gusts of 4 and 6 kN and true lags of 0 to twice the declared
#: (``benchmarks/bench_controller.py``).
DAMPER = {"gain": 1.0, "return": 0.3, "track": 3.0, "lead": 0.2, "exit": 0.3}


def damper_lead(design: ControlDesign) -> float:
    """How far ahead the damper takes the swing: the drive's declared lag plus
    ``DAMPER["lead"]`` (the lag of the damper's speed loop).

    Parameters
    ----------
    design : ControlDesign

    Returns
    -------
    float
        s.
    """
    return float(design.drive.lag) + DAMPER["lead"]


class LqrLaw:
    """``alpha = -K(rope) e``, the gains interpolated over rope length, while that rate is
    within ``a_max``; beyond it, until the LQR's rate is back within ``DAMPER["exit"]``
    of ``a_max``, the saturated swing damper of :data:`DAMPER`
    (:func:`~antisway.control.regulator_kernels.swing_damper`). The damper makes the
    trolley's speed follow the swing, so that its rate is near ``a_max`` in the sign of the
    load's speed relative to the trolley, the most a swing can lose (its energy changes at
    ``-a v_rel``), with the swing taken ahead by the drive's lag; a slow return of the
    trolley's mean position runs beneath it. A gust the drive cannot match is worn down at
    the limit instead of pumped up, and the trolley stays near its target meanwhile.

    Parameters
    ----------
    design : ControlDesign
    """

    name = "lqr"

    def __init__(self, design: ControlDesign):
        self.design = design
        self._damping = [0]  # lqr_bounded's state: the damper acts
        self._lead = damper_lead(design)

    def bounded(self, starting: bool, err, tab, omega: float, a_max: float) -> float:
        """The LQR's ramp rate, or the damper's while the LQR's would pass ``a_max``.

        Parameters
        ----------
        starting : bool
            The regulator starts to act this sample (the LQR first).
        err : ndarray, shape (m,)
            Regulated error.
        tab : dict
            The design's tables at the rope (``K`` and ``load_arms`` among them).
        omega : float
            The first mode's frequency at the rope, rad/s.
        a_max : float
            m/s^2.

        Returns
        -------
        float
            m/s^2.
        """
        d = self.design
        return lqr_bounded(d.n_states, d.n_links, d.x_index, tab["K"], tab["load_arms"], err,
                           float(omega), float(a_max), DAMPER["gain"], DAMPER["return"],
                           DAMPER["track"], self._lead, DAMPER["exit"], bool(starting),
                           self._damping)

    @property
    def damping(self) -> bool:
        """The saturated swing damper holds the rate."""
        return bool(self._damping[0])

    def rate(self, k: int, starting: bool, err, tab, rope: float, omega: float, r: float,
             v_max: float, a_max: float):
        """The ramp rate this sample.

        Parameters
        ----------
        k : int
            Sample.
        starting : bool
            The regulator starts to act this sample.
        err : ndarray, shape (m,)
            Regulated error.
        tab : dict
            The design's tables at ``rope`` (``K`` among them).
        rope : float
            m.
        omega : float
            The first mode's frequency at ``rope``, rad/s.
        r : float
            The set-point now, m/s.
        v_max, a_max : float
            Limits in force, m/s and m/s^2.

        Returns
        -------
        rate : float
            m/s^2 (the limiter that follows holds the limits again).
        fallback : bool
            The law fell back to another (the MPC to the LQR).
        """
        return self.bounded(starting, err, tab, omega, a_max), False


class MpcLaw(LqrLaw):
    """The MPC of :mod:`antisway.control.mpc` at rest (no feedforward left to follow): the
    programme of the table point nearest the rope, solved when the regulator starts and
    every ``replan`` samples after by the fixed-iteration solver of
    :mod:`antisway.control.mpc_solver`, its first block's ramp rate held in between. A
    programme without a usable answer (infeasible, not finite) falls back to the LQR with
    its damper (:meth:`LqrLaw.bounded`).

    Parameters
    ----------
    design : ControlDesign
    fast : bool
        The solver compiled by numba (the simulations' path), or the Python function as it
        reads (the reference).
    """

    name = "mpc"

    def __init__(self, design: ControlDesign, fast: bool = True):
        super().__init__(design)
        self.block, self.blocks, self.replan = (HORIZON[k] for k in ("block", "blocks", "replan"))
        self.tables = admm_tables(design)
        self.scratch = self.tables.scratch()
        self.fast = fast
        self.k0 = 0
        self.held = (0.0, False)

    def rate(self, k, starting, err, tab, rope, omega, r, v_max, a_max):
        """The MPC's ramp rate (see :meth:`LqrLaw.rate` for the arguments).

        Parameters
        ----------
        k : int
        starting : bool
        err : ndarray, shape (m,)
        tab : dict
        rope, omega, r, v_max, a_max : float

        Returns
        -------
        rate : float
            m/s^2.
        fallback : bool
            No usable answer: the LQR's rate, with its damper.
        """
        if starting:
            self.k0 = k
        if (k - self.k0) % self.replan:
            return self.held
        # the fallback's rate on every programme's sample, as the C computes it, so that the
        # damper's state is the same whichever way the solves go
        lqr = self.bounded(starting, err, tab, omega, a_max)
        self.held = rate_of(self.tables, point_of(self.design, rope), err, r, v_max, a_max, lqr,
                            self.scratch, self.fast)
        return self.held


#: The laws by the name ``[control] controller`` gives.
RUNTIME_LAWS = {"lqr": LqrLaw, "mpc": MpcLaw}
