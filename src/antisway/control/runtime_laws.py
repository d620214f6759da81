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

__all__ = ["RUNTIME_LAWS", "DAMPER", "LqrLaw", "MpcLaw"]

#: The saturated swing damper that the LQR hands the rate to while its own would pass
#: ``a_max`` (a clipped LQR loses the swing's phase and can pump a large swing up):
#: ``gain`` is the ramp rate per m/s of the load's speed relative to the trolley, times the
#: first mode's frequency (rad/s); ``return`` the bandwidth of the slow trolley loop
#: beneath it, as a fraction of that frequency (critically damped); ``exit`` the fraction
#: of ``a_max`` the LQR's own rate must fall within to take the rate back. A gain of 1 damps
#: faster at the nominal crane but, at the box's short-rope, heavy-payload corner after a
#: 6 kN gust and a move, let a 1 m swing grow (bench_controller.py); 0.5 brings every corner back.
DAMPER = {"gain": 0.5, "return": 0.3, "exit": 0.5}


class LqrLaw:
    """``alpha = -K(rope) e``, the gains interpolated over rope length, while that rate is
    within ``a_max``; beyond it, until the LQR's rate is back within ``DAMPER["exit"]``
    of ``a_max``, the saturated swing damper of :data:`DAMPER`::

        alpha = clip(g w v_rel - (c w)^2 e_x - 2 c w e_v, -a_max, a_max)

    (``v_rel`` the load's speed relative to the trolley, m/s; ``e_x``, ``e_v`` the
    trolley's position and speed errors; ``w`` the first mode's frequency, rad/s). Its
    swing term takes energy out of the swing whatever the amplitude (the swing's energy
    changes at ``-a v_rel``), and the trolley loop beneath it is slow against the swing, so
    that a gust the drive cannot match is worn down at the limit instead of pumped up.

    Parameters
    ----------
    design : ControlDesign
    """

    name = "lqr"

    def __init__(self, design: ControlDesign):
        self.design = design
        self._damping = [0]  # lqr_bounded's state: the damper acts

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
                           DAMPER["exit"], bool(starting), self._damping)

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
