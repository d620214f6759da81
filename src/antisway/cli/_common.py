"""Pieces every sub-command module shares."""
from __future__ import annotations

import argparse

from ..plants import PointMassCrane, SlenderPayloadCrane


class UsageError(Exception):
    """A bad command line: reported as one line on stderr with exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def crane_from_args(args) -> PointMassCrane | SlenderPayloadCrane:
    if getattr(args, "payload", None) is None:
        return PointMassCrane(args.rope, g=args.g)
    return SlenderPayloadCrane(args.rope, args.payload, g=args.g)


def add_crane_args(p, payload_help="payload (rigid rod) length lp in m; omit for a point mass"):
    p.add_argument("--rope", type=float, required=True, help="rope length l in m")
    p.add_argument("--payload", type=float, default=None, help=payload_help)
    p.add_argument("--g", type=float, default=9.81, help="gravity in m/s^2 (default 9.81)")
