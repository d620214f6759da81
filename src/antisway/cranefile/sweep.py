"""Design-space sweeps: every combination of rope, payload, speed and shaper of a fleet.

A ``[sweep]`` section in a crane file lists values (or ``{min, max, count}`` ranges) for

========== ==================================================== ============
axis       what it sets                                         unit
========== ==================================================== ============
rope       rope length                                          m
payload    payload length (slender, profile) or rigging         m
hook_mass  hook block mass                                      kg
travel     trolley travel                                       m
speed      cruise speed (the drive's ``a_max`` is kept)         m/s
shaper     ``none`` or a shaper family, on every mode           \\-
spread     relative error of the plant's lengths                \\-
========== ==================================================== ============

and the sweep is their cartesian product (axes not listed keep the crane file's value).
Each point designs its shaper on the nominal crane's modes, shapes the fastest trapezoid
of its travel and speed, and simulates it on the nonlinear chain (steps of at most
``max_phase_step`` rad of its fastest mode, 0.5 unless the section says). With ``spread >
0`` the plant is ``samples`` cranes whose rope and payload lengths carry independent uniform
errors of +-spread, drawn from the point's own random stream (:func:`antisway.executors.
sample_rng` of its index), so every point's result depends on nothing but its index.

Scores per point: residual swing after the move (mean and worst over the samples, deg),
peak swing (deg), move time (s) and the peak drive command (the shaped command's largest
speed, m/s: above ``speed`` for shapers with negative impulses).

Results go to ``OUT/sweep.parquet`` (pyarrow). Chunks are written as they finish, each to
its own file in ``OUT/parts/`` by an atomic rename, so an interrupted sweep keeps every
finished chunk whole and ``resume=True`` computes only the rest; the final file is written
(atomically) once every chunk is there.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .reader import parse, toml_data
from .sections.checks import MAX_LENGTH, SPEED_RANGE, ConfigError, number
from ..constants import MAX_MASS
from ..executors import LocalExecutor, chunks, sample_rng
from ..files import (MAX_CRANE_FILE, atomic_path, check_target, mark_output, read_limited,
                     resolve_out, write_json)
from ..motion import TrapezoidalMove, shape
from ..plants import REQUIRED, build_plant
from ..shapers import FAMILIES, Shaper, design_for_crane
from ..simulation.simulate import simulate_scores

__all__ = ["AXES", "UNITS", "SWEEP_PHASE_STEP", "MAX_POINTS", "COLUMNS", "SweepSpec", "parse_spec",
           "require_parquet", "chunk_fingerprint", "load_spec", "evaluate_point", "evaluate_chunk",
           "run_sweep"]

#: The axes, in the order of the product (the last varies fastest).
AXES = ("rope", "payload", "hook_mass", "travel", "speed", "shaper", "spread")
UNITS = {"rope": "m", "payload": "m", "hook_mass": "kg", "travel": "m", "speed": "m/s",
         "shaper": "", "spread": ""}
#: Phase advance per integration step of a sweep's points, rad (``[sweep] max_phase_step``).
SWEEP_PHASE_STEP = 0.5
#: Largest sweep accepted, points.
MAX_POINTS = 10_000_000
#: What a sweep writes into its directory (``parts/`` only while it runs).
OUTPUTS = ("sweep.json", "parts", "sweep.parquet", "summary.json")
COLUMNS = ("index", "rope_m", "payload_m", "hook_mass_kg", "travel_m", "speed_m_s", "shaper",
           "spread", "samples", "residual_mean_deg", "residual_max_deg", "peak_deg",
           "move_time_s", "peak_command_m_s", "error")


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the crane file's base values and the values of every axis.

    Parameters
    ----------
    crane : CraneFile
        The base installation (payload type, gravity, drive, design settings).
    axes : tuple of (str, tuple)
        Every axis of ``AXES`` with its values, in that order.
    samples : int
        Plants per point when its spread is > 0.
    seed : int
        Seed of every point's random stream.
    chunk : int
        Points per chunk (one task, one part file).
    window : float
        Residual window after the move, s.
    max_phase_step : float
        Phase advance of each point's fastest mode per integration step, rad
        (:func:`antisway.simulation.simulate.simulate`). The sweep's default, 0.5, is twice
        ``simulate``'s: on the example sweep it moves no residual or peak by more than
        2e-8 deg, and halves the steps.
    """

    crane: object
    axes: tuple
    samples: int = 8
    seed: int = 2026
    chunk: int = 256
    window: float = 30.0
    max_phase_step: float = SWEEP_PHASE_STEP

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values per axis."""
        return tuple(len(v) for _, v in self.axes)

    @property
    def n_points(self) -> int:
        return int(math.prod(self.shape))

    @property
    def n_chunks(self) -> int:
        return -(-self.n_points // self.chunk)

    def point(self, index: int) -> dict:
        """The axis values of point ``index`` (row-major over ``AXES``)."""
        coords = np.unravel_index(int(index), self.shape)
        return {name: values[k] for (name, values), k in zip(self.axes, coords)}

    def describe(self) -> dict:
        """Plain values for the manifest: what makes two sweeps the same sweep."""
        return {"crane": _plain(asdict(self.crane)),
                "axes": {name: list(values) for name, values in self.axes},
                "samples": self.samples, "seed": self.seed, "chunk": self.chunk,
                "window": self.window, "max_phase_step": self.max_phase_step,
                "points": self.n_points}

    def fingerprint(self) -> str:
        """SHA-256 of :meth:`describe`, to refuse resuming a different sweep."""
        text = json.dumps(self.describe(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()


def _plain(value):
    """``value`` as JSON's values: dicts, lists (for tuples and sets, sorted), numbers, text."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (frozenset, set)):
        return sorted(_plain(v) for v in value)
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value


def _values(key, raw, lo, hi, unit):
    if isinstance(raw, dict):
        extra = set(raw) - {"min", "max", "count"}
        if extra or not {"min", "max", "count"} <= set(raw):
            raise ConfigError(f"sweep.{key} as a table needs exactly min, max and count")
        a = number(f"sweep.{key}.min", raw["min"], lo, hi, lo_open=False)
        b = number(f"sweep.{key}.max", raw["max"], lo, hi, lo_open=False)
        n = raw["count"]
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 10_000:
            raise ConfigError(f"sweep.{key}.count must be an integer in [1, 10000] (got {n!r})")
        if b < a:
            raise ConfigError(f"sweep.{key}.max must be >= min (got {a!r} .. {b!r})")
        return tuple(float(v) for v in np.linspace(a, b, n))
    items = raw if isinstance(raw, list) else [raw]
    if not items:
        raise ConfigError(f"sweep.{key} must not be empty")
    return tuple(number(f"sweep.{key}", v, lo, hi, lo_open=False) for v in items)


def _default(f):
    """A field's default as a sweep's base value (0 where there is none)."""
    return 0.0 if f is None or f.default is REQUIRED else f.default


def parse_spec(text: str) -> SweepSpec:
    """The sweep of a crane file's text.

    Parameters
    ----------
    text : str
        TOML with a ``[sweep]`` section (see the module docstring).

    Returns
    -------
    SweepSpec

    Raises
    ------
    ConfigError
        The crane file is invalid, the section is missing, or a value is out of range.
    """

    cf = parse(text)
    data = toml_data(text)
    if "sweep" not in data:
        raise ConfigError("the crane file has no [sweep] section (see antisway.cranefile.sweep)")
    sec = data["sweep"]
    fields = cf.rig_fields()
    payload_key = cf.payload.plant_type.sweep_length
    if "payload" in sec and payload_key is None:
        raise ConfigError(f"sweep.payload does not apply to payload type {cf.payload.type!r} (it has "
                          "no single length to vary)")
    if "hook_mass" in sec and "hook_mass" not in cf.payload.plant_type.fields:
        raise ConfigError(f"sweep.hook_mass does not apply to payload type {cf.payload.type!r}")
    axes = {
        "rope": _values("rope", sec.get("rope", cf.crane.rope_nominal), 0, MAX_LENGTH, "m"),
        "payload": _values("payload", sec.get("payload", fields.get(payload_key, 0.0)),
                           0, MAX_LENGTH, "m") if payload_key else (0.0,),
        "hook_mass": _values("hook_mass", sec.get("hook_mass", fields.get(
            "hook_mass", _default(cf.payload.plant_type.fields.get("hook_mass")))), 0, MAX_MASS, "kg"),
        "travel": _values("travel", sec.get("travel", cf.drive.travel), 0, 1e4, "m"),
        "speed": _values("speed", sec.get("speed", cf.drive.v_max), 0, SPEED_RANGE[1], "m/s"),
        "spread": _values("spread", sec.get("spread", 0.0), 0, 0.5, ""),
    }
    for key in ("rope", "payload", "travel", "speed"):
        if key in axes and any(v <= 0 for v in axes[key]) and (key != "payload" or payload_key):
            raise ConfigError(f"sweep.{key} values must be > 0")
    shapers = sec.get("shaper", cf.design.shaper)
    shapers = shapers if isinstance(shapers, list) else [shapers]
    allowed = ["none"] + list(FAMILIES)
    for s in shapers:
        if s not in allowed:
            raise ConfigError(f"sweep.shaper must be among {', '.join(allowed)} (got {s!r})")
    if not shapers:
        raise ConfigError("sweep.shaper must not be empty")
    axes["shaper"] = tuple(shapers)
    samples, seed, chunk = sec.get("samples", 8), sec.get("seed", 2026), sec.get("chunk", 256)
    for key, v, lo, hi in (("samples", samples, 1, 1024), ("seed", seed, 0, 2**63 - 1),
                           ("chunk", chunk, 1, 100_000)):
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise ConfigError(f"sweep.{key} must be an integer in [{lo}, {hi}] (got {v!r})")
    window = number("sweep.window", sec.get("window", 30.0), 0, 600)
    phase = number("sweep.max_phase_step", sec.get("max_phase_step", SWEEP_PHASE_STEP), 0, 1.0)
    spec = SweepSpec(cf, tuple((k, axes[k]) for k in AXES), samples, seed, chunk, window, phase)
    if spec.n_points > MAX_POINTS:
        raise ConfigError(f"the sweep has {spec.n_points} points; at most {MAX_POINTS} are accepted")
    return spec


def load_spec(path) -> SweepSpec:
    """Read a crane file with a ``[sweep]`` section (at most 1 MiB).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    SweepSpec

    Raises
    ------
    ConfigError
        Unreadable, too large or invalid.
    """

    try:
        raw = read_limited(path, MAX_CRANE_FILE, "crane file")
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"crane file {str(path)!r} is not UTF-8 text") from None
    except ValueError as err:
        raise ConfigError(str(err)) from None
    return parse_spec(text)


def evaluate_point(spec: SweepSpec, index: int, cache: dict | None = None) -> dict:
    """Design, simulate and score one point of the sweep.

    Parameters
    ----------
    spec : SweepSpec
    index : int
        The point, in [0, spec.n_points).
    cache : dict, optional
        Cranes and shapers already made for other points (of a chunk): the same values
        make the same objects, so a point's result does not depend on what else is in it.

    Returns
    -------
    dict
        One row of ``COLUMNS``. A point the model cannot carry (the move is too violent
        for the rope) has no scores and says why in ``error``.
    """
    row, job = _prepare(spec, index, {} if cache is None else cache)
    if job is None:
        return row
    return _score(row, job[1], simulate_scores([job], spec.window,
                                               max_phase_step=spec.max_phase_step)[0])


def _prepare(spec, index, cache):
    """The row of a point with its axis values, and its run ``(plants, command, t_end)``
    (None when the design already failed: the row says why)."""
    p = spec.point(index)
    cf = spec.crane
    fields = cf.rig_fields()
    key = cf.payload.plant_type.sweep_length
    if key is not None:
        fields[key] = p["payload"]
    if "hook_mass" in cf.payload.plant_type.fields:
        fields["hook_mass"] = p["hook_mass"]
    row = {"index": int(index), "rope_m": p["rope"], "payload_m": p["payload"],
           "hook_mass_kg": p["hook_mass"], "travel_m": p["travel"], "speed_m_s": p["speed"],
           "shaper": p["shaper"], "spread": p["spread"], "samples": 1,
           "residual_mean_deg": None, "residual_max_deg": None, "peak_deg": None,
           "move_time_s": None, "peak_command_m_s": None, "error": None}
    try:
        rig = (p["rope"], p["payload"], p["hook_mass"])
        crane = cache.get(rig)
        if crane is None:
            crane = cache[rig] = build_plant(cf.payload.type, p["rope"], g=cf.crane.g, **fields)
        shaper = cache.get(rig + (p["shaper"],))
        if shaper is None and p["shaper"] == "none":
            shaper = Shaper.unit()
        elif shaper is None:
            shaper = cache[rig + (p["shaper"],)] = design_for_crane(
                p["shaper"], crane, cf.design.zeta, cf.design.vtol, (cf.design.rope_uncertainty, cf.design.payload_uncertainty),
                prune_tol=cf.design.prune or None)
        move = rig + (p["shaper"], p["travel"], p["speed"])  # shared by the spread axis
        cmd = cache.get(move)
        if cmd is None:
            cmd = cache[move] = shape(TrapezoidalMove.from_limits(p["travel"], p["speed"], cf.drive.a_max),
                                      shaper)
        plants = crane
        if p["spread"] > 0:
            s = p["spread"]
            f = sample_rng(spec.seed, index).uniform(1 - s, 1 + s, size=(spec.samples, 2))
            plants = (crane.scaled(f[:, 0], f[:, 1]) if crane.n_links > 1
                      else crane.scaled(f[:, 0]))
            row["samples"] = spec.samples
    except ValueError as err:
        row["error"] = str(err).splitlines()[0]
        return row, None
    return row, (plants, cmd, cmd.end_time + spec.window)


def _score(row, cmd, scored, speeds=None):
    """The row scored from its run's (peak, residual) swing (or the error the run gave);
    ``speeds`` keeps each command's peak speed for the points that share it."""
    if isinstance(scored, ValueError):
        row["error"] = str(scored).splitlines()[0]
        return row
    peak, residual = (np.degrees(np.atleast_1d(v)) for v in scored)
    speeds = {} if speeds is None else speeds
    if id(cmd) not in speeds:
        _, v, _ = cmd.evaluate(cmd.breakpoints)  # the speed is piecewise linear: peaks at knots
        speeds[id(cmd)] = float(np.max(np.abs(v)))
    row.update(residual_mean_deg=float(residual.mean()), residual_max_deg=float(residual.max()),
               peak_deg=float(np.max(peak)), move_time_s=float(cmd.end_time),
               peak_command_m_s=speeds[id(cmd)])
    return row


def evaluate_chunk(task) -> dict:
    """Every point of one chunk: ``task = (spec, range of indices)``.

    The points are designed one by one (cranes and shapers shared within the chunk) and
    simulated together, each on its own step grid,
    scored in the kernel (:func:`antisway.simulation.simulate.simulate_scores`), so every point's result
    is the one it has alone, whatever the chunk.

    Parameters
    ----------
    task : tuple of (SweepSpec, range)

    Returns
    -------
    dict
        Column name -> list, in ``COLUMNS`` order.
    """
    spec, indices = task
    cache = {}
    prepared = [_prepare(spec, i, cache) for i in indices]
    jobs = [job for _, job in prepared if job is not None]
    results = iter(simulate_scores(jobs, spec.window, max_phase_step=spec.max_phase_step))
    speeds = {}
    rows = [row if job is None else _score(row, job[1], next(results), speeds)
            for row, job in prepared]
    return {c: [r[c] for r in rows] for c in COLUMNS}


def _schema():
    import pyarrow as pa  # pyarrow: optional extra

    types = {"index": pa.int64(), "shaper": pa.string(), "error": pa.string(),
             "samples": pa.int32()}
    return pa.schema([(c, types.get(c, pa.float64())) for c in COLUMNS])


def _part_name(k: int) -> str:
    return f"part-{k:06d}.parquet"


#: The key of a part file's metadata that holds its chunk's fingerprint.
CHUNK_KEY = b"antisway.chunk"


def chunk_fingerprint(spec: SweepSpec, points: range) -> str:
    """What one part file must hold: the sweep's fingerprint and the chunk's point indices.

    Parameters
    ----------
    spec : SweepSpec
    points : range
        The chunk's point indices.

    Returns
    -------
    str
        A SHA-256 hex digest.
    """
    return hashlib.sha256(f"{spec.fingerprint()}:{points.start}:{points.stop}".encode()).hexdigest()


def _write_table(columns: dict, path: Path, fingerprint: str) -> None:
    import pyarrow as pa  # pyarrow: optional extra
    import pyarrow.parquet as pq  # pyarrow: optional extra


    table = pa.table(columns, schema=_schema().with_metadata({CHUNK_KEY: fingerprint.encode()}))
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


def _finished_parts(parts: Path, spec: SweepSpec) -> set[int]:
    """Chunks whose part file is complete: readable, with every row, and its fingerprint
    that of this sweep's chunk (a part copied over another is recomputed)."""
    import pyarrow.parquet as pq  # pyarrow: optional extra

    done = set()
    for k, points in enumerate(chunks(spec.n_points, spec.chunk)):
        path = parts / _part_name(k)
        if not path.is_file():
            continue
        try:
            meta = pq.read_metadata(path)
            mark = (meta.metadata or {}).get(CHUNK_KEY, b"").decode()
        except Exception:  # a damaged part is recomputed  # noqa: BLE001
            continue
        if meta.num_rows == len(points) and mark == chunk_fingerprint(spec, points):
            done.add(k)
    return done


def require_parquet() -> None:
    """Refuse before any work when pyarrow, which writes the sweep's Parquet files, is
    missing.

    Raises
    ------
    ValueError
        One line naming the extra to install.
    """
    try:
        import pyarrow  # noqa: F401  (pyarrow: optional extra, checked before any work)
    except ImportError:
        raise ValueError("a sweep writes Parquet files: pip install 'antisway[sweep]'") from None


def run_sweep(spec: SweepSpec, out, executor=None, resume: bool = False, force: bool = False,
              progress=None, on_chunk=None) -> dict:
    """Run a sweep into a directory, chunk by chunk (see the module docstring).

    Parameters
    ----------
    spec : SweepSpec
    out : str or Path
        Output directory: ``sweep.json`` (the manifest), ``parts/`` while running, then
        ``sweep.parquet`` and ``summary.json``.
    executor : Executor, optional
        Where the chunks run (:mod:`antisway.executors`); default this process.
    resume : bool
        Continue an interrupted sweep of the same spec in ``out``: finished chunks are
        kept, not recomputed.
    force : bool
        Replace a non-empty ``out`` that holds something else.
    progress : callable, optional
        ``progress(done, total)`` in chunks.
    on_chunk : callable, optional
        ``on_chunk(k)`` after chunk ``k`` is safely written (tests interrupt here).

    Returns
    -------
    dict
        The summary: points, chunks computed and reused, failed points, per-shaper means.

    Raises
    ------
    ValueError
        ``out`` is in the way (a file, or a non-empty directory without ``force`` or
        ``resume``), or ``resume`` is asked for a different sweep.
    """

    require_parquet()
    manifest = {"fingerprint": spec.fingerprint(), "spec": spec.describe(), "columns": COLUMNS}
    out = _resumed(out, manifest) if resume else _emptied(out, force)
    parts = out / "parts"
    parts.mkdir(parents=True, exist_ok=True)
    mark_output(out, OUTPUTS)
    write_json(out / "sweep.json", manifest)
    done = _finished_parts(parts, spec) if resume else set()
    ranges = chunks(spec.n_points, spec.chunk)
    todo = [k for k in range(len(ranges)) if k not in done]
    executor = executor or LocalExecutor()
    finished = len(done)
    if progress is not None:
        progress(finished, len(ranges))
    for j, columns in executor.imap_unordered(evaluate_chunk, [(spec, ranges[k]) for k in todo]):
        _write_table(columns, parts / _part_name(todo[j]), chunk_fingerprint(spec, ranges[todo[j]]))
        finished += 1
        if progress is not None:
            progress(finished, len(ranges))
        if on_chunk is not None:
            on_chunk(todo[j])
    summary = _combine(spec, out, parts)
    summary.update(computed_chunks=len(todo), reused_chunks=len(done),
                   executor=executor.describe())
    write_json(out / "summary.json", summary)
    shutil.rmtree(parts)
    return summary


def _resumed(out, manifest) -> Path:
    """The directory of an interrupted sweep of the same spec as ``manifest``."""
    out = resolve_out(out)
    if not (out / "sweep.json").is_file():
        raise ValueError(f"nothing to resume in {str(out)!r} (no sweep.json)")
    try:
        old = json.loads(read_limited(out / "sweep.json", MAX_CRANE_FILE, "sweep manifest"))
    except ValueError:
        old = None
    if not isinstance(old, dict) or "fingerprint" not in old:
        raise ValueError(f"{str(out / 'sweep.json')!r} is not a sweep manifest")
    if old["fingerprint"] != manifest["fingerprint"]:
        raise ValueError(f"{str(out)!r} holds a different sweep; resume needs the same "
                         "crane file (or run without --resume into a new directory)")
    return out


def _emptied(out, force) -> Path:
    """A new or empty directory for a sweep; with ``force``, one antisway wrote, emptied."""
    try:
        out = check_target(out, force)
    except ValueError as err:
        if force or "not empty" not in str(err):
            raise
        raise ValueError(f"output directory {str(out)!r} is not empty; use --resume to "
                         "continue a sweep there or --force to replace it") from None
    if out.is_dir():  # --force: check_target found only what antisway wrote here
        for entry in out.iterdir():
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
    return out


def _combine(spec: SweepSpec, out: Path, parts: Path) -> dict:
    import pyarrow as pa  # pyarrow: optional extra
    import pyarrow.parquet as pq  # pyarrow: optional extra


    tables = [pq.read_table(parts / _part_name(k)).replace_schema_metadata(None).cast(_schema())
              for k in range(spec.n_chunks)]
    table = pa.concat_tables(tables)
    with atomic_path(out / "sweep.parquet") as tmp:
        pq.write_table(table, tmp)
    cols = table.to_pydict()
    failed = sum(e is not None for e in cols["error"])
    per_shaper = {}
    for name, rows in itertools.groupby(sorted(
            (s, r) for s, r, e in zip(cols["shaper"], cols["residual_max_deg"], cols["error"])
            if e is None), key=lambda x: x[0]):
        vals = [r for _, r in rows]
        per_shaper[name] = {"points": len(vals), "mean_residual_max_deg": float(np.mean(vals))}
    return {"points": spec.n_points, "chunks": spec.n_chunks, "failed_points": failed,
            "per_shaper": per_shaper, "axes": {k: len(v) for k, v in spec.axes},
            "file": "sweep.parquet"}
