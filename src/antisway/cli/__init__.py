"""The ``antisway`` command: parses, calls the library, prints. No physics here.

Each group of sub-commands is a module with a ``register(subparsers)`` function; a new
group is one module and one line in ``GROUPS``.
"""
from __future__ import annotations

import sys

from .. import __version__
from . import basic, closed_loop, controller, plan, study, sweep
from ._common import Parser, UsageError

GROUPS = (basic, study, controller, closed_loop, plan, sweep)


def build_parser() -> Parser:
    parser = Parser(prog="antisway", description="Feedforward anti-sway control for bridge cranes.")
    parser.add_argument("--version", action="version", version=f"antisway {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for group in GROUPS:
        group.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return args.func(args)
    except (UsageError, ValueError) as err:
        msg = str(err).splitlines()[0] if str(err) else type(err).__name__
        if not msg.startswith("antisway"):
            msg = f"antisway: error: {msg}"
        print(msg, file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and closed early
        sys.stderr.close()
        return 0
    except OSError as err:  # an output that cannot be created or written
        where = f" {err.filename!r}" if getattr(err, "filename", None) else ""
        print(f"antisway: error: cannot write{where}: {err.strerror or err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("antisway: interrupted", file=sys.stderr)
        return 130


__all__ = ["main", "build_parser", "UsageError"]
