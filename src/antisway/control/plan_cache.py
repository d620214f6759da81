"""The planned moves' tables kept on disk between runs, by what they are made from.

Tabulating a crane's planned moves solves thousands of linear programmes (a minute or
more). :func:`~antisway.control.plan_tables.plan_tables` asks here first: the key is a
SHA-256 over everything the tables depend on (the cranes of each table rope's box, the
drive's limits, the sample, the tolerance, the table's layout) and over antisway's own
source, so a changed crane file, a changed option or changed code never reads an old
table. Whether the tables came from a crane file or from Python objects does not matter:
equal inputs give equal keys.

Each entry is one JSON file, ``plan-tables-<key>.json``: text, read with a size limit,
written atomically. An entry that cannot be read, or does not hold what its key says, is
ignored (the tables are made again and the entry replaced); nothing else in the folder is
touched.
"""
from __future__ import annotations

import hashlib
import json
import pickle
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..files import atomic_path, read_limited

__all__ = ["FORMAT", "MAX_ENTRY_BYTES", "tables_key", "load", "save"]

#: The entries' layout; a new one never reads an old one.
FORMAT = 1
#: The largest entry read, bytes.
MAX_ENTRY_BYTES = 64 * 2 ** 20


@lru_cache(maxsize=1)
def _code_digest() -> bytes:
    """antisway's own source (tables made by other code are not read)."""
    h = hashlib.sha256()
    for path in sorted(Path(__file__).resolve().parents[1].rglob("*.py")):
        h.update(path.read_bytes())
    return h.digest()


def tables_key(inputs) -> str:
    """The key of the tables made from ``inputs``: hex SHA-256.

    Parameters
    ----------
    inputs : object
        Everything the tables depend on, picklable (floats, ints, arrays, the box's cranes).

    Returns
    -------
    str
    """
    h = hashlib.sha256()
    h.update(f"antisway plan tables {FORMAT}".encode())
    h.update(_code_digest())
    h.update(pickle.dumps(inputs, protocol=4))
    return h.hexdigest()


def _entry(folder, key: str) -> Path:
    return Path(folder) / f"plan-tables-{key}.json"


def load(folder, key: str) -> dict | None:
    """The fields of the tables kept under ``key`` in ``folder``, or None (none kept, or an
    entry that cannot be read or does not hold what its key says).

    Parameters
    ----------
    folder : str or Path
    key : str
        From :func:`tables_key`.

    Returns
    -------
    dict or None
        :class:`~antisway.control.plan_tables.PlanTables`' fields, arrays as arrays.
    """
    path = _entry(folder, key)
    if not path.is_file():
        return None
    try:
        got = json.loads(read_limited(path, MAX_ENTRY_BYTES, "plan tables cache entry"))
        if got.get("format") != FORMAT or got.get("key") != key:
            return None
        fields = got["tables"]
        fields["ropes"] = np.array(fields["ropes"], float)
        fields["edges"] = np.array(fields["edges"], float)
        for name in ("ramps", "shorts"):
            fields[name] = tuple(tuple(np.array(v, np.int16) for v in per_rope)
                                 for per_rope in fields[name])
        fields["spread"] = tuple(float(s) for s in fields["spread"])
        if fields["ropes"].ndim != 1 or fields["edges"].shape != (fields["ropes"].size + 1,) \
                or not (len(fields["ramps"]) == len(fields["shorts"]) == fields["ropes"].size):
            return None
        return fields
    except (ValueError, KeyError, TypeError, AttributeError, OverflowError):
        return None


def save(folder, key: str, fields: dict) -> None:
    """Keep the tables' fields under ``key`` in ``folder`` (made if missing), atomically.

    Parameters
    ----------
    folder : str or Path
    key : str
    fields : dict
        :class:`~antisway.control.plan_tables.PlanTables`' fields.

    Raises
    ------
    OSError
        The folder cannot be made or written (naming the entry).
    """
    Path(folder).mkdir(parents=True, exist_ok=True)
    doc = dict(fields)
    doc["ropes"] = [float(v) for v in fields["ropes"]]
    doc["edges"] = [float(v) for v in fields["edges"]]
    for name in ("ramps", "shorts"):
        doc[name] = [[v.astype(int).tolist() for v in per_rope] for per_rope in fields[name]]
    doc["spread"] = [float(s) for s in fields["spread"]]
    text = json.dumps({"format": FORMAT, "key": key, "tables": doc}, separators=(",", ":"))
    with atomic_path(_entry(folder, key)) as tmp:
        tmp.write_text(text)
