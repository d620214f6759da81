"""Pieces every sub-command module shares."""
from __future__ import annotations

import argparse

from ..config import load
from ..constants import LENGTH_RANGE, MAX_MASS, STANDARD_GRAVITY
from ..executors import make_executor
from ..plants import build_plant


class UsageError(Exception):
    """A bad command line: reported as one line on stderr with exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def _taper(text):
    try:
        top, bottom = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--taper takes TOP,BOTTOM linear densities in kg/m "
                                         f"(got {text!r})") from None
    return top, bottom


def check_flag_range(flag, value, lo, hi):
    """Refuse ``value`` of command-line ``flag`` outside [lo, hi] (NaN included)."""
    if not (lo <= value <= hi):  # also false for NaN
        raise UsageError(f"antisway: {flag} must lie in [{lo:g}, {hi:g}] (got {value!r})")


def crane_from_args(args):
    """The rig the crane flags describe, built through the plant registry.

    ``--config`` takes the rig from a crane file (its nominal rope unless ``--rope``);
    otherwise ``--rigging`` makes a hook-and-load pair, ``--taper`` a tapered payload of
    ``--payload`` m, ``--payload`` a slender rod, and no payload a point mass.
    """

    if getattr(args, "config", None):

        cf = load(args.config)
        return cf.crane(args.rope)
    if args.rope is None:
        raise UsageError("antisway: --rope is required (rope length in m), or --config FILE")
    rigging, payload, taper, hook_mass, payload_mass = (
        getattr(args, k, None) for k in ("rigging", "payload", "taper", "hook_mass", "payload_mass"))
    check_flag_range("--rope", args.rope, *LENGTH_RANGE)
    for flag, v in (("--payload", payload), ("--rigging", rigging)):
        if v is not None:
            check_flag_range(flag, v, *LENGTH_RANGE)
    for flag, v in (("--hook-mass", hook_mass), ("--payload-mass", payload_mass)):
        if v is not None:
            check_flag_range(flag, v, 0.0, MAX_MASS)
    fields = {}
    if rigging is not None:
        if payload is not None or taper is not None:
            raise UsageError("antisway: --rigging (hook and load) excludes --payload and --taper")
        if hook_mass is None:
            raise UsageError("antisway: --rigging needs --hook-mass (kg)")
        kind = "hook-and-load"
        fields = {"rigging": rigging, "hook_mass": hook_mass}
        if payload_mass is not None:
            fields["mass"] = payload_mass
    elif taper is not None:
        if payload is None:
            raise UsageError("antisway: --taper needs --payload (the payload's length in m)")
        if payload_mass is not None:
            raise UsageError("antisway: --taper sets the payload's mass; drop --payload-mass")
        kind = "profile"
        fields = {"length": payload, "density": list(taper)}
        if hook_mass is not None:
            fields["hook_mass"] = hook_mass
    else:
        kind = "point-mass" if payload is None else "slender"
        if payload is not None:
            fields["length"] = payload
        if payload_mass is not None:
            fields["mass"] = payload_mass
        if hook_mass is not None:
            if kind == "point-mass":
                raise UsageError("antisway: --hook-mass needs a payload below the hook "
                                 "(--payload, --rigging or --taper)")
            fields["hook_mass"] = hook_mass
    if kind == "profile":  # a linear taper: Simpson's rule on top, middle, bottom is exact
        top, bottom = fields["density"]
        fields["density"] = [top, 0.5 * (top + bottom), bottom]
    return build_plant(kind, args.rope, g=args.g, **fields)


def add_crane_args(p, payload_help="payload length lp in m (a rigid rod; omit for a point mass)",
                   rope_required=True):
    p.add_argument("--rope", type=float, default=None, help="rope length l in m" +
                   ("" if rope_required else " (robust)"))
    p.add_argument("--payload", type=float, default=None, help=payload_help)
    p.add_argument("--payload-mass", type=float, default=None, help="payload (load) mass in kg")
    p.add_argument("--hook-mass", type=float, default=None, help="hook block mass in kg")
    p.add_argument("--rigging", type=float, default=None,
                   help="rigging length in m from hook to a compact load (hook and load)")
    p.add_argument("--taper", type=_taper, default=None, metavar="TOP,BOTTOM",
                   help="linear density of the payload in kg/m at its top and bottom")
    p.add_argument("--config", metavar="CRANE.toml", default=None,
                   help="take the rig from a crane file (its nominal rope unless --rope)")
    p.add_argument("--g", type=float, default=STANDARD_GRAVITY, help="gravity in m/s^2 (default 9.81)")


def add_executor_flags(p) -> None:
    """``--executor``, ``--workers``, ``--scheduler``, ``--dask-local`` (see antisway.executors)."""
    g = p.add_argument_group("where the work runs")
    g.add_argument("--executor", choices=["local", "processes", "dask"], default=None,
                   help="local (this process, default), processes (all cores), or dask")
    g.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes for --executor processes (default: all cores)")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on an existing Dask cluster")
    g.add_argument("--dask-local", type=int, default=None, metavar="N",
                   help="start a local Dask cluster of N worker processes")


def executor_from(args):
    """The executor the flags ask for (a context manager)."""

    kind = args.executor or ("dask" if args.scheduler or args.dask_local else "local")
    if args.dask_local is not None and args.scheduler:
        raise UsageError("antisway: give --scheduler or --dask-local, not both")
    if kind != "dask" and (args.scheduler or args.dask_local is not None):
        raise UsageError(f"antisway: --scheduler and --dask-local need --executor dask (got {kind})")
    if kind != "processes" and args.workers is not None:
        raise UsageError("antisway: --workers is for --executor processes "
                         "(use --dask-local N for a local Dask cluster)")
    workers = args.dask_local if kind == "dask" else args.workers
    return make_executor(kind, workers, args.scheduler)
