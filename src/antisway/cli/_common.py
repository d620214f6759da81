"""Pieces every sub-command module shares."""
from __future__ import annotations

import argparse
import dataclasses
import functools
import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np

from ..control.law_limits import BAND, SETTLE, LawLimits, law_limits
from ..cranefile.reader import load
from ..constants import LENGTH_RANGE, STANDARD_GRAVITY
from ..executors import KINDS as EXECUTOR_KINDS
from ..executors import make_executor
from ..files import read_limited, write_json
from ..plants import PLANTS, REQUIRED, build_plant


class UsageError(Exception):
    """A bad command line: reported as one line on stderr with exit code 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def _numbers(text):
    """A comma-separated list of numbers (for a flag that sets density samples)."""
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"takes comma-separated numbers (got {text!r})") from None


def check_flag_range(flag, value, lo, hi):
    """Refuse ``value`` of command-line ``flag`` outside [lo, hi] (NaN included)."""
    if not (lo <= value <= hi):  # also false for NaN
        raise UsageError(f"antisway: {flag} must lie in [{lo:g}, {hi:g}] (got {value!r})")


def _rig_flags() -> dict:
    """Every rig flag of the registry -> [(rig, field name, Field), ...]."""
    out = {}
    for spec in PLANTS.values():
        for name, f in spec.fields.items():
            if f.flag:
                out.setdefault(f.flag, []).append((spec, name, f))
    return out


def _dest(flag):
    return flag.lstrip("-").replace("-", "_")


def _select_rig(given: set):
    """The registry rig that the rig flags ``given`` describe (see ``PlantType.selected_by``)."""
    selectable = [s for s in PLANTS.values() if s.selected_by is not None]
    fits = [s for s in selectable if s.selected_by <= given and given <= set(s.flags)]
    if fits:
        best = max(len(s.selected_by) for s in fits)
        top = [s for s in fits if len(s.selected_by) == best]
        if len(top) == 1:
            return top[0]
        raise UsageError(f"antisway: the flags {' '.join(sorted(given))} describe several rigs "
                         f"({', '.join(s.name for s in top)}); use --config with a crane file")
    chosen = [s for s in selectable if s.selected_by <= given]
    spec = max(chosen, key=lambda s: len(s.selected_by))
    extra = sorted(given - set(spec.flags))
    takers = [f"{s.name} ({' '.join(sorted(s.selected_by))})" for s in selectable
              if set(extra) <= set(s.flags) and s.selected_by]
    hint = f"; rigs that take it: {', '.join(takers)}" if takers else ""
    raise UsageError(f"antisway: {' '.join(extra)} does not apply to the {spec.name} rig "
                     f"({spec.doc}){hint}")


def crane_from_args(args):
    """The rig the crane flags describe, built through the plant registry.

    ``--config`` takes the rig from a crane file (its nominal rope unless ``--rope``);
    otherwise the rig flags given pick the registry rig (``PlantType.selected_by``): no
    payload flag, a point mass; ``--payload`` a slender rod; ``--rigging`` a hook and load;
    and so on, as the registry says.
    """
    if getattr(args, "config", None):
        cf = load(args.config)
        return cf.plant(args.rope)
    if args.rope is None:
        raise UsageError("antisway: --rope is required (rope length in m), or --config FILE")
    check_flag_range("--rope", args.rope, *LENGTH_RANGE)
    values = {flag: getattr(args, _dest(flag), None) for flag in _rig_flags()}
    given = {flag for flag, v in values.items() if v is not None}
    spec = _select_rig(given)
    fields = {}
    for name, f in spec.fields.items():
        v = values.get(f.flag) if f.flag else None
        if v is None:
            if f.default is REQUIRED:
                raise UsageError(f"antisway: the {spec.name} rig needs {f.flag} ({f.unit})")
            continue
        if f.from_flag is not None:
            v = f.from_flag(v)
        else:
            # the command line's lengths start at LENGTH_RANGE's low end, masses at 0
            check_flag_range(f.flag, v, LENGTH_RANGE[0] if f.kind == "length" else 0.0,
                             f.limits()[1])
        fields[name] = v
    return build_plant(spec.name, args.rope, g=args.g, **fields)


def add_crane_args(p, rope_required=True):
    """The rope, the registry's rig flags, ``--config`` and ``--g``."""
    p.add_argument("--rope", type=float, default=None, help="rope length l in m" +
                   ("" if rope_required else " (robust)"))
    for flag, users in _rig_flags().items():
        f = users[0][2]
        rigs = ", ".join(sorted({spec.name for spec, _, _ in users}))
        p.add_argument(flag, type=_numbers if f.kind == "samples" else float, default=None,
                       metavar="TOP,BOTTOM" if f.kind == "samples" else None,
                       help=f"{users[0][1].replace('_', ' ')} in {f.unit} ({rigs})")
    p.add_argument("--config", metavar="CRANE.toml", default=None,
                   help="take the rig from a crane file (its nominal rope unless --rope)")
    p.add_argument("--g", type=float, default=STANDARD_GRAVITY, help="gravity in m/s^2 (default 9.81)")


def add_executor_flags(p) -> None:
    """``--executor``, ``--workers``, ``--scheduler``, ``--dask-local`` (see antisway.executors)."""
    g = p.add_argument_group("where the work runs")
    g.add_argument("--executor", choices=EXECUTOR_KINDS, default=None,
                   help="local (this process), processes (a pool; the default when this "
                        "machine has more than one core), or dask")
    g.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes for --executor processes (default: all cores)")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on an existing Dask cluster")
    g.add_argument("--dask-local", type=int, default=None, metavar="N",
                   help="start a local Dask cluster of N worker processes")


def executor_from(args):
    """The executor the flags ask for (a context manager)."""

    kind = args.executor or ("dask" if args.scheduler or args.dask_local else "auto")
    if args.dask_local is not None and args.scheduler:
        raise UsageError("antisway: give --scheduler or --dask-local, not both")
    if kind != "dask" and (args.scheduler or args.dask_local is not None):
        raise UsageError(f"antisway: --scheduler and --dask-local need --executor dask (got {kind})")
    if kind == "auto" and args.workers is not None:
        kind = "processes"
    if kind != "processes" and args.workers is not None:
        raise UsageError("antisway: --workers is for --executor processes "
                         "(use --dask-local N for a local Dask cluster)")
    workers = args.dask_local if kind == "dask" else args.workers
    return make_executor(kind, workers, args.scheduler)


#: Largest cache entry read, bytes.
_CACHE_ENTRY = 1 << 16


def cache_dir() -> Path:
    """Where antisway keeps results that are slow to make and fixed by their inputs:
    ``$ANTISWAY_CACHE``, else ``$XDG_CACHE_HOME/antisway``, else ``~/.cache/antisway``."""
    root = os.environ.get("ANTISWAY_CACHE")
    if not root:
        root = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                            "antisway")
    return Path(root)


@functools.lru_cache(maxsize=1)
def _source_digest() -> str:
    """A digest of antisway's own source: a cached result made by other code is not read."""
    h = hashlib.sha256()
    for path in sorted(Path(__file__).resolve().parents[1].rglob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()


def _canonical(value) -> str:
    """``value`` as text that is the same in every process (sets sorted, unlike ``repr``)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return type(value).__name__ + "(" + ",".join(
            f"{f.name}={_canonical(getattr(value, f.name))}" for f in dataclasses.fields(value)) + ")"
    if isinstance(value, (set, frozenset)):
        return "{" + ",".join(sorted(_canonical(v) for v in value)) + "}"
    if isinstance(value, dict):
        return "{" + ",".join(sorted(f"{_canonical(k)}:{_canonical(v)}" for k, v in value.items())) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_canonical(v) for v in value) + "]"
    if isinstance(value, np.ndarray):  # its repr elides a long array's middle
        return f"array{value.shape}{value.dtype}:{hashlib.sha256(value.tobytes()).hexdigest()}"
    return repr(value)


def _limits_key(cf, law) -> str:
    text = "|".join([_canonical(cf), law, _source_digest()])
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _design_key(cf, rd) -> str:
    """What :func:`law_limits` reads: the drive's controller, the chain at the nominal rope
    and gravity (a file that differs elsewhere, in its [plan] say, has the same limits)."""
    crane = cf.plant(cf.crane.rope_nominal)
    text = "|".join(["design", _canonical(rd), _canonical(list(crane.links)), repr(float(crane.g)),
                     repr(float(cf.crane.rope_nominal)), _source_digest()])
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _cached_limits(path):
    """(found, the entry) of a cache file (not found: missing, unreadable or damaged)."""
    try:
        data = json.loads(read_limited(path, _CACHE_ENTRY, "cache entry"))
        lim = None if data is None else LawLimits(**data)
        if lim is not None and not _plausible(lim):
            raise ValueError("a damaged cache entry")
    except (ValueError, TypeError):
        return False, None
    return True, lim


def _keep(path, lim) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json(path, None if lim is None else dataclasses.asdict(lim))
    except (OSError, ValueError):
        pass  # not kept: the result is printed all the same


def _plausible(lim) -> bool:
    numbers = (lim.gust_n, lim.lag_gust_n, lim.lag_s, lim.declared_lag_s, lim.weight_n)
    return (isinstance(lim.law, str) and all(isinstance(v, (int, float)) and math.isfinite(v)
                                             and v >= 0 for v in numbers)
            and lim.weight_n > 0 and (lim.failed_n is None or isinstance(lim.failed_n, (int, float))))


def shown_limits(cf, laws, design_of) -> list:
    """What each law was shown to hold (:func:`~antisway.control.law_limits.law_limits`),
    kept in :func:`cache_dir` by the crane file, the law and antisway's source, and by
    what the check reads (a file changed only where the check does not look is not
    checked again; the check takes seconds; a cache that cannot be read or written is
    passed by).

    Parameters
    ----------
    cf : CraneFile
    laws : iterable of str
    design_of : callable
        ``design_of(law) -> RuntimeDesign``, the drive's controller with that law as
        exported; called only where the cache has no entry (a ValueError: the law is
        left out).

    Returns
    -------
    list of LawLimits
        Empty where no law acts.
    """
    shown = []
    for law in laws:
        by_file = cache_dir() / f"law-limits-{_limits_key(cf, law)}.json"
        found, lim = _cached_limits(by_file)
        if not found:
            try:
                rd = design_of(law)
            except ValueError:  # a law this file's drive cannot run: nothing to show
                continue
            by_design = cache_dir() / f"law-limits-{_design_key(cf, rd)}.json"
            found, lim = _cached_limits(by_design)
            if not found:
                lim = law_limits(cf, rd)
                _keep(by_design, lim)
            _keep(by_file, lim)
        if lim is not None:
            shown.append(lim)
    return shown


def limits_lines(cf, shown) -> list:
    """The lines that say :func:`shown_limits` to a person (none for an empty list)."""
    if not shown:
        return []
    return [f"gusts and drive lags each law was shown to hold (the drive's controller at rest "
            f"at {cf.crane.rope_nominal:g} m on the nonlinear chain, a gust on the load rising over "
            "2 s from 2 s and gone 3 s later; "
            f"back within {1e3 * BAND:g} mm within {SETTLE:g} s after it ends; the C and the "
            "ST run the same arithmetic):"] + [f"  {lim.words()}" for lim in shown]
