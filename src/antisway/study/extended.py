"""The extended study: what the paper's model leaves out, measured on the full model.

``antisway study extended`` runs four parts and writes ``index.html`` with their tables,
and each table as CSV and all of them as JSON:

1. **Model error.** A heavy-lift hook block carrying a vertical, tapered monopile, against
   the two simple models a designer reaches for: a point mass at the rope's end and a
   uniform rod of the pile's length. Natural frequencies of each, and the residual swing
   on the true rig of shapers designed on each.
2. **Hoisting.** The comparison of :mod:`.hoisting` on the example gantry: fixed shapers,
   the rope table handed over, a smoother and the rope-following shaper.
3. **Diagonal moves.** Bridge and trolley at once: residual per axis, shaped and not, and
   the coupling of the two axes at large angles (the spatial chain against two independent
   planar chains).
4. **Wind.** A gust during and after a shaped move: the swing feedforward cannot remove,
   against still air.

The monopile's dimensions are representative of the large monopiles of recent offshore
wind farms as publicly described (lengths of 60-90 m, diameters of 7-10 m, masses of 1000-2000
t): a 70 m pile of 1300 t whose steel thickens towards the bottom, its linear density
running from 14 t/m at the top to 23 t/m at the bottom, under a 60 t hook block, on 30 m
of rope. They are an illustration of the order of magnitude, not a specific project.
"""
from __future__ import annotations

import html
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..simulation import metrics
from ..cranefile.reader import load
from ..files import write_csv, write_json
from ..motion import TrapezoidalMove, shape
from ..plants import as_spatial, build_plant
from ..progress import progress_bar
from ..shapers import Shaper, multimode
from ..simulation.simulate import simulate
from ..plants.wind import Wind
from .hoisting import delayed, hoisting_comparison

__all__ = ["MONOPILE", "PILE_MOVE", "ModelRow", "DiagonalRow", "WindRow", "model_error",
           "diagonal_moves", "wind_gust", "run_extended"]

#: The monopile rig (see the module docstring): rope m, pile length m, density top and
#: bottom kg/m, hook block kg.
MONOPILE = {"rope_m": 30.0, "length_m": 70.0, "density_top_kg_m": 14_000.0,
            "density_bottom_kg_m": 23_000.0, "hook_mass_kg": 60_000.0}
#: The monopile's reference move: travel m, speed m/s, acceleration m/s^2.
PILE_MOVE = (10.0, 0.3, 0.05)


@dataclass(frozen=True)
class ModelRow:
    """Frequencies of one model and the residual on the true rig of a shaper designed on it."""

    model: str
    omega1_rad_s: float
    omega2_rad_s: float | None
    error_omega1_pct: float
    residual_on_true_rig_deg: float
    residual_pct_of_unshaped: float


@dataclass(frozen=True)
class DiagonalRow:
    """One two-axis move: residual per axis (deg) and the cross-axis coupling (deg)."""

    case: str
    accel_m_s2: float
    residual_x_deg: float
    residual_y_deg: float
    peak_deg: float
    coupling_deg: float


@dataclass(frozen=True)
class WindRow:
    """A shaped move in still air or with a gust: residual after the move (deg)."""

    case: str
    gust_n: float
    residual_deg: float
    residual_still_air_deg: float


def _monopile():
    p = MONOPILE
    top, bottom = p["density_top_kg_m"], p["density_bottom_kg_m"]
    L = p["length_m"]
    return build_plant("profile", p["rope_m"], length=L,
                       density=lambda s: top + (bottom - top) * s / L, hook_mass=p["hook_mass_kg"])


def model_error(window: float = 60.0) -> list:
    """Part 1: simple models against the hook block and tapered monopile.

    Parameters
    ----------
    window : float
        Residual window, s.

    Returns
    -------
    list of ModelRow
    """

    truth = _monopile()
    p = MONOPILE
    mass = float(truth.links[-1].mass) + p["hook_mass_kg"]
    models = {
        "point mass at the rope's end": build_plant("point-mass", p["rope_m"], mass=mass),
        "point mass at the pile's centre": build_plant(
            "point-mass", p["rope_m"] + float(truth.links[-1].com), mass=mass),
        "uniform rod (the paper's model)": build_plant("slender", p["rope_m"], length=p["length_m"],
                                                      mass=mass),
        "hook block + tapered pile (true)": truth,
    }
    move = TrapezoidalMove.from_limits(*PILE_MOVE)
    w_true = np.atleast_1d(truth.natural_frequencies())
    cmds = {"unshaped": shape(move, Shaper.unit())}
    for name, m in models.items():
        cmds[name] = shape(move, multimode("zvd", np.atleast_1d(m.natural_frequencies()), 0.0))
    names = list(cmds)
    r = simulate(truth, [cmds[n] for n in names], max(c.end_time for c in cmds.values()) + window)
    res = np.degrees(metrics.residual_swing(r, window))
    base = res[0]
    rows = []
    for k, (name, m) in enumerate(models.items(), start=1):
        w = np.atleast_1d(m.natural_frequencies())
        rows.append(ModelRow(name, float(w[0]), float(w[1]) if w.size > 1 else None,
                             float(100 * (w[0] / w_true[0] - 1)), float(res[k]),
                             float(100 * res[k] / base)))
    return rows


def diagonal_moves(window: float = 30.0) -> list:
    """Part 3: two-axis moves on the example gantry at 11 m of rope.

    Parameters
    ----------
    window : float
        Residual window, s.

    Returns
    -------
    list of DiagonalRow
        Two-axis moves of 12 m and 8 m at the same limits (so the path bends; unshaped and
        each axis shaped by the same modes), and an L-shaped path at rising accelerations;
        the coupling is the
        largest difference in payload angle between the spatial chain and two independent
        planar chains (one per axis).
    """

    rig = build_plant("slender", 11.0, length=3.0)
    spatial = as_spatial(rig)
    s = multimode("zvd", rig.natural_frequencies(), 0.0)
    rows = []

    def run(case, cx, cy, accel):
        end = max(cx.end_time, cy.end_time)
        r = simulate(spatial, cx, end + window, command_y=cy)
        px = simulate(rig, cx, end + window)
        py = simulate(rig, cy, end + window)
        after = r.time >= end
        coupling = max(np.abs(r.theta3_x - px.theta3).max(), np.abs(r.theta3_y - py.theta3).max())
        rows.append(DiagonalRow(case, accel, float(np.degrees(np.abs(r.theta3_x[after]).max())),
                                float(np.degrees(np.abs(r.theta3_y[after]).max())),
                                float(np.degrees(r.theta3.max())), float(np.degrees(coupling))))

    for a in (0.2, 0.4):
        mx = TrapezoidalMove.from_limits(12.0, 1.0, a)
        my = TrapezoidalMove.from_limits(8.0, 1.0, a)
        run("12 m x 8 m at the same limits, unshaped", mx.command(), my.command(), a)
        run("12 m x 8 m at the same limits, shaped per axis", shape(mx, s), shape(my, s), a)
    for a in (0.4, 1.0, 2.0):
        mx = TrapezoidalMove.from_limits(6.0, 1.0, a).command()
        my = TrapezoidalMove.from_limits(6.0, 1.0, a).command()
        # the y move starts when the x move brakes: an L with a rounded corner
        start = mx.end_time - 1.0 / a
        my = delayed(my, start)
        run("L-shaped 6 m then 6 m, unshaped", mx, my, a)
    return rows


def wind_gust(window: float = 30.0) -> list:
    """Part 4: a gust on the load during and after a shaped move (example gantry, 11 m).

    Parameters
    ----------
    window : float
        Residual window, s.

    Returns
    -------
    list of WindRow
    """

    rig = build_plant("slender", 11.0, length=3.0, mass=2000.0, hook_mass=300.0)
    cmd = shape(TrapezoidalMove.from_limits(12.0, 1.0, 0.4),
                multimode("zvd", rig.natural_frequencies(), 0.0))
    end = cmd.end_time
    t_end = end + 8.0 + window
    still = float(np.degrees(metrics.residual_swing(simulate(rig, cmd, t_end), window)))
    rows = []
    for case, t0 in (("gust during the move", 0.4 * end), ("gust after the move", end + 1.0)):
        for force in (500.0, 2000.0):
            gust = Wind(0.0, gust=([t0, t0 + 2.0, t0 + 5.0], [0.0, force, 0.0]))
            r = simulate(rig, cmd, t_end + 6.0, wind=gust)
            # measured once the gust has passed as well as the move
            after = r.time >= max(end, t0 + 5.0)
            res = float(np.degrees(np.abs(r.theta3[after]).max()))
            rows.append(WindRow(case, force, res, still))
    return rows


def _table(rows) -> str:
    if not rows:
        return "<p>(none)</p>"
    d = [asdict(r) for r in rows]
    cols = list(d[0])

    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return html.escape("-" if v is None else str(v))

    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{cell(r[c])}</td>" for c in cols) + "</tr>" for r in d)
    return f"<table><tr>{head}</tr>{body}</table>"


def run_extended(out, quiet: bool = False) -> dict:
    """Every part, into ``out`` (an existing empty directory).

    Parameters
    ----------
    out : str or Path
    quiet : bool
        No progress bar.

    Returns
    -------
    dict
        The headline numbers.
    """

    out = Path(out)
    examples = Path(__file__).resolve().parents[3] / "examples" / "gantry-hoisting.toml"
    times = {}
    with progress_bar("extended", 4, quiet) as bar:
        t = time.perf_counter()
        models = model_error()
        times["model error"] = time.perf_counter() - t
        bar(1)
        t = time.perf_counter()
        if examples.is_file():
            cf = load(examples)
            rig, lims = cf.plant(), (cf.crane.rope_min, cf.crane.rope_max, cf.drive.travel, cf.drive.v_max, cf.drive.a_max,
                                     cf.drive.hoist_speed, cf.drive.hoist_accel)
        else:  # an installed package without the examples: the same gantry, typed here

            rig, lims = build_plant("slender", 11.0, length=3.0), (4.0, 18.0, 12.0, 1.0, 0.4, 0.5, 0.25)
        hoisting = hoisting_comparison(rig, *lims)
        times["hoisting"] = time.perf_counter() - t
        bar(2)
        t = time.perf_counter()
        diagonal = diagonal_moves()
        times["diagonal"] = time.perf_counter() - t
        bar(3)
        t = time.perf_counter()
        wind = wind_gust()
        times["wind"] = time.perf_counter() - t
        bar(4)
    parts = {"model_error": models, "hoisting": hoisting, "diagonal": diagonal, "wind": wind}
    for name, rows in parts.items():
        write_csv(out / f"{name}.csv", rows)
    write_json(out / "extended.json", {name: [asdict(r) for r in rows]
                                       for name, rows in parts.items()}
               | {"monopile": MONOPILE, "seconds": times})
    follow = [r for r in hoisting if r.method == "following, planned"]
    page = [
        "<!doctype html><html><head><meta charset='utf-8'><title>antisway extended study</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
        "table{border-collapse:collapse;font-size:13px;margin:0.5em 0 1.5em}"
        "td,th{border:1px solid #bbb;padding:3px 7px}th{background:#eee}</style></head><body>",
        "<h1>The extended study</h1>",
        f"<p>Every number was computed by this run ({sum(times.values()):.0f} s). "
        "Tables are also in the CSV and JSON files beside this page.</p>",
        "<h2>1. Model error: a hook block with a tapered monopile</h2>",
        f"<p>{html.escape(_rig_sentence())} Reference move {PILE_MOVE[0]:g} m at "
        f"{PILE_MOVE[1]:g} m/s and {PILE_MOVE[2]:g} m/s^2; each model's ZVD (on all its modes) "
        "is simulated on the true rig.</p>", _table(models),
        "<h2>2. Shaping while hoisting</h2>",
        "<p>The example gantry (rope 4-18 m, 3 m slender load, 12 m at its drive limits) "
        "hoisting over the whole range; residual after all motion stops. The rope-following "
        "shaper (planned) stays at or below "
        f"{max(r.residual_pct for r in follow):.2f} % of the unshaped residual in every case.</p>",
        _table(hoisting),
        "<h2>3. Diagonal moves</h2>",
        "<p>Coupling: the largest difference in payload angle between the spatial chain and "
        "two independent planar chains, one per axis. A straight diagonal is planar in its own "
        "plane; the coupling grows with the angles the move excites.</p>", _table(diagonal),
        "<h2>4. Wind</h2>",
        "<p>A gust rising to its peak in 2 s and gone 3 s later, on a ZVD-shaped move. Still "
        "air leaves the residual shown beside it; a gust's swing is not something a "
        "feedforward command can know about.</p>", _table(wind),
        "</body></html>"]
    (out / "index.html").write_text("\n".join(page))
    return {"seconds": times, "following_worst_pct": max(r.residual_pct for r in follow)}


def _rig_sentence() -> str:
    p = MONOPILE
    return (f"A {p['length_m']:g} m monopile, linear density {p['density_top_kg_m'] / 1000:g} t/m "
            f"at the top to {p['density_bottom_kg_m'] / 1000:g} t/m at the bottom, under a "
            f"{p['hook_mass_kg'] / 1000:g} t hook block on {p['rope_m']:g} m of rope.")
