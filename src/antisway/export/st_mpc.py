"""The drive's MPC in Structured Text: its kernels printed from their one source, its
solver's tables built on the PLC at start-up, and the law's part of the controller block.

The four functions are :mod:`antisway.control.mpc_kernels` as
:mod:`antisway.export.one_source` prints them: ``<prefix>MpcPoint`` (the table point),
``<prefix>MpcHessian`` and ``<prefix>MpcInverse`` (a table point's solver data from the
sampled model, whose tables they hold as constants) and ``<prefix>MpcRate`` (the solve).
The solver's own tables (the inverse of each iteration's matrix, 8 x 40 x 40 values for
the example) are far larger than the model they are made from, so the block builds them
itself, one table point a cycle from its first call, the same kernels in the same order
as Python's :class:`~antisway.control.mpc_solver.AdmmTables`: the same numbers to the
last bit. Until they are built the law is the LQR with its damper and the status says
``ST_MPC_FALLBACK``.
"""
from __future__ import annotations

import numpy as np

from ..control.mpc import HORIZON
from ..control.mpc_kernels import mpc_hessian, mpc_inverse, mpc_rate, nearest_point
from ..control.mpc_solver import ADMM, admm_tables
from ..control.runtime import RuntimeDesign
from .one_source import read, to_st
from .st_model import StVar

__all__ = ["mpc_pous", "mpc_variables", "mpc_body"]


def _names(prefix: str) -> dict:
    return {k: f"{prefix}Mpc{k}" for k in ("Point", "Hessian", "Inverse", "Rate")}


def mpc_pous(rd: RuntimeDesign, prefix: str = "Antisway") -> list:
    """The MPC's four functions for ``rd``'s design.

    Parameters
    ----------
    rd : RuntimeDesign
        A design whose law is the MPC.
    prefix : str
        Their names' start (``"AntiswayBridge"``: the bridge's copy, its own tables).

    Returns
    -------
    list of StPou
    """
    t = admm_tables(rd.design)
    m, n, P = t.m, t.n, t.points
    names = _names(prefix)
    point = to_st(read(nearest_point), {}, name=names["Point"],
                  constants={"ropes": (np.asarray(rd.design.ropes, float), 1)})
    hessian = to_st(read(mpc_hessian), {
        "phib": m * m, "gamb": m, "tv": m, "tm": m * m, "pw": m * m, "sd": n * m, "ud": n * m,
        "vd": n * m, "hmat": n * n, "gmap": P * n * m}, name=names["Hessian"],
        constants={"phi": (t.phi, m), "gam": (t.gam, m), "qw": (t.qw, m), "pn": (t.pn, m),
                   "rw": (t.rw, 1)},
        scratch=("phib", "gamb", "tv", "tm", "pw", "sd", "ud", "vd"))
    inverse = to_st(read(mpc_inverse), {"hmat": n * n, "lmat": n * n, "col": n,
                                        "minv": P * n * n},
                    name=names["Inverse"], scratch=("lmat", "col"))
    rate = to_st(read(mpc_rate), {"err": m, "minv": P * n * n, "gmap": P * n * m, "q": n,
                                  "rhs": n, "x": n, "xt": n, "z": 2 * n, "y": 2 * n,
                                  "fallback": 1},
                 name=names["Rate"], constants={"rho": (t.rho, 1)},
                 scratch=("q", "rhs", "x", "xt", "z", "y"))
    return [point, hessian, inverse, rate]


def mpc_variables(rd: RuntimeDesign) -> tuple:
    """The block's constants and state for the MPC.

    Parameters
    ----------
    rd : RuntimeDesign
        A design whose law is the MPC.

    Returns
    -------
    constants, state : tuple of StVar
    """
    t = admm_tables(rd.design)
    m, n, P = t.m, t.n, t.points
    constants = (
        StVar("NP_MPC", "DINT", init=P, comment="the MPC's table points"),
        StVar("MPC_M", "DINT", init=m), StVar("MPC_N", "DINT", init=n, comment="blocks"),
        StVar("MPC_B", "DINT", init=t.block, comment="samples per block"),
        StVar("MPC_C", "LREAL", init=float(t.c), comment="s: a block"),
        StVar("MPC_REPLAN", "LINT", init=HORIZON["replan"], comment="samples between programmes"),
        StVar("MPC_ITER", "DINT", init=ADMM["iterations"], comment="ADMM iterations a solve"),
        StVar("MPC_SIGMA", "LREAL", init=float(ADMM["sigma"])),
        StVar("MPC_ALPHA", "LREAL", init=float(ADMM["alpha"])),
        StVar("MPC_RESIDUAL", "LREAL", init=float(ADMM["residual"])),
        StVar("T_MPC_RHO", "LREAL", ((0, P - 1),), t.rho, comment="each table point's step"))
    state = (
        StVar("MpcM", "LREAL", ((0, P * n * n - 1),), comment="the solver's inverses, built at start-up"),
        StVar("MpcG", "LREAL", ((0, P * n * m - 1),), comment="the linear term's maps"),
        StVar("MpcH", "LREAL", ((0, n * n - 1),), comment="a table point's Hessian, while built"),
        StVar("MpcFlag", "DINT", ((0, 0),)),
        StVar("MpcInit", "DINT", comment="table points built (NP_MPC: ready; more: failed)"),
        StVar("MpcK0", "LINT", comment="the sample the regulator started at"),
        StVar("MpcHeld", "LREAL", comment="m/s2: the last programme's rate"),
        StVar("MpcFellBack", "BOOL"), StVar("MpcOk", "BOOL"), StVar("Programme", "BOOL"))
    return constants, state


def mpc_body(step_body: str, lqr_rate: str, prefix: str = "Antisway") -> str:
    """The block's statements with the MPC: its tables built first, one table point a
    cycle, and the LQR's part (``lqr_rate``, inside ``IF Acting``) computed on each
    programme's sample as the fallback the solve takes.

    Parameters
    ----------
    step_body : str
        The LQR block's statements.
    lqr_rate : str
        Their part that sets ``Rate`` from the LQR and its damper.
    prefix : str
        As :func:`mpc_pous`.

    Returns
    -------
    str
    """
    f = _names(prefix)
    if step_body.count(lqr_rate) != 1:
        raise ValueError("the block's statements do not hold the LQR's part once")
    inner = "".join("    " + line if line.strip() else line for line in lqr_rate.splitlines(True))
    law = f"""\
        IF NOT WasActing THEN
            MpcK0 := Samples;
        END_IF;
        Programme := (Samples - MpcK0) MOD MPC_REPLAN = 0;
        IF Programme THEN  (* the LQR with its damper: the programme's fallback *)
{inner}            IF MpcInit = NP_MPC THEN  (* the nearest table point's programme *)
                MpcHeld := {f['Rate']}(p := {f['Point']}(rope := RopeNow, points := NP_MPC),
                    err := Err, r := R, v_max := VMaxNow, a_max := AMaxNow, lqr := Rate,
                    points := NP_MPC, m := MPC_M, n := MPC_N, c := MPC_C,
                    iterations := MPC_ITER, sigma := MPC_SIGMA, alpha := MPC_ALPHA,
                    residual := MPC_RESIDUAL, minv := MpcM, gmap := MpcG, fallback := MpcFlag);
                MpcFellBack := MpcFlag[0] <> 0;
            ELSE  (* the tables not built (yet) *)
                MpcHeld := Rate;
                MpcFellBack := TRUE;
            END_IF;
        END_IF;
        Rate := MpcHeld;
        IF MpcFellBack THEN
            St := St OR ST_MPC_FALLBACK;
        END_IF;
"""
    init = f"""\
IF MpcInit < NP_MPC THEN  (* the MPC's tables: one table point a cycle from the first call *)
    {f['Hessian']}(p := MpcInit, m := MPC_M, n := MPC_N, b := MPC_B, hmat := MpcH, gmap := MpcG);
    MpcOk := {f['Inverse']}(p := MpcInit, n := MPC_N, sigma := MPC_SIGMA,
        rho := T_MPC_RHO[MpcInit], c := MPC_C, hmat := MpcH, minv := MpcM);
    IF MpcOk THEN
        MpcInit := MpcInit + 1;
    ELSE
        MpcInit := NP_MPC + 1;
    END_IF;
END_IF;
"""
    return init + step_body.replace(lqr_rate, law)
