"""The control study's two-axis part: the drive's controller on both travel axes of the
example gantry with a bridge, on the spherical chain, and what the coupling of the two
swing planes costs the per-axis (planar) design
(:func:`~antisway.control.two_axes_coupling.coupling_run`).

Cases: a full-speed diagonal move at the nominal crane and the uncertainty box's corners,
the diagonal while hoisting from the longest rope to the shortest, and a gust along x
while the bridge moves along y (across the move).
"""
from __future__ import annotations

import html
from dataclasses import dataclass, replace

from ..control.from_file import gust_wind, two_axis_design_of
from ..control.two_axes_coupling import RESIDUAL_WINDOW, coupling_run
from ..plotting import pyplot, save

__all__ = ["BRIDGE_LIMITS", "TwoAxisRow", "two_axes_cases", "two_axes_figure", "two_axes_table"]

#: The bridge the study gives the example gantry: (travel m, v_max m/s, a_max m/s^2).
BRIDGE_LIMITS = (8.0, 0.6, 0.2)

#: Samples of each run (60 s at 10 ms).
SAMPLES = 6000


@dataclass(frozen=True)
class TwoAxisRow:
    """One case's one axis (:class:`~antisway.control.two_axes_coupling.AxisCoupling`).

    Parameters
    ----------
    case, axis : str
    swing_mm, residual_mm, planar_residual_mm, coupling_mm, error_mm : float
        As the AxisCoupling's fields, mm.
    """

    case: str
    axis: str
    swing_mm: float
    residual_mm: float
    planar_residual_mm: float
    coupling_mm: float
    error_mm: float


def _with_bridge(cf):
    travel, v, a = BRIDGE_LIMITS
    return replace(cf, drive=replace(cf.drive, travel_y=travel, v_max_y=v, a_max_y=a))


def _to(x, y, rope):
    return lambda k, t: {"target_x": x, "target_y": y, "hoist_target": rope}


def two_axes_cases(cf, quick: bool = False):
    """Run the part on ``cf`` (the drive's file, without a bridge: the study's is given).

    Parameters
    ----------
    cf : CraneFile
    quick : bool
        The nominal diagonal alone.

    Returns
    -------
    rows : list of TwoAxisRow
    runs : dict
        ``"hoisting"`` and ``"gust"``: those cases' TwoAxisRun (none when quick), for
        :func:`two_axes_figure`.
    label : str
        The bridge and the law, in words.
    """
    xy = _with_bridge(cf)
    d = two_axis_design_of(xy)
    x_to = min(cf.drive.travel, d.trolley.runway[1])
    y_to = min(0.875 * BRIDGE_LIMITS[0], d.bridge.runway[1])
    ru, pu = cf.design.rope_uncertainty, cf.design.payload_uncertainty
    corners = [(1.0, 1.0)] + ([] if quick else [(1 - ru, 1 - pu), (1 - ru, 1 + pu),
                                                (1 + ru, 1 - pu), (1 + ru, 1 + pu)])
    L = cf.crane.rope_nominal
    cases = [(f"diagonal ({x_to:g}, {y_to:g}) m, rope x{fr:.2f}, payload x{fp:.2f}",
              cf.plant(L).scaled(fr, fp), (0.0, 0.0), (x_to, y_to), _to(x_to, y_to, L),
              fr, None) for fr, fp in corners]
    if not quick:
        cases += [
            (f"diagonal hoisting {cf.crane.rope_max:g} -> {cf.crane.rope_min:g} m", cf.plant(cf.crane.rope_max),
             (0.0, 0.0), (x_to, y_to), _to(x_to, y_to, cf.crane.rope_min), 1.0, None),
            (f"bridge 0 -> {y_to:g} m, a 1.5 kN gust along x at 5 s", cf.plant(L),
             (0.5 * x_to, 0.0), (0.5 * x_to, y_to), _to(0.5 * x_to, y_to, L), 1.0,
             gust_wind(1500.0, 5.0, 2.0, 3.0))]
    rows, runs = [], {}
    for name, plant, start, targets, commands, rope_error, wind in cases:
        got = coupling_run(d, plant, start, targets, commands, SAMPLES, wind=wind,
                           rope_error=rope_error)
        for key in ("hoisting", "gust"):
            if key in name:
                runs[key] = got.run
        for axis, a in zip(("x (trolley)", "y (bridge)"), got.axes):
            rows.append(TwoAxisRow(name, axis, 1e3 * a.swing, 1e3 * a.residual,
                                   1e3 * a.planar_residual, 1e3 * a.coupling, 1e3 * a.error))
    law = d.trolley.law.upper() if d.trolley.acts else "no feedback"
    label = (f"a bridge of {BRIDGE_LIMITS[0]:g} m at {BRIDGE_LIMITS[1]:g} m/s and "
             f"{BRIDGE_LIMITS[2]:g} m/s^2 beside the trolley's limits; the drive's controller "
             f"({law}) on each axis")
    return rows, runs, label


def two_axes_figure(out, runs) -> None:
    """``two_axes.png``: the gust across the bridge's move from above (trolley and load),
    and the load's offsets along x and y against time in the hoisting diagonal.

    Parameters
    ----------
    out : Path
        The report's folder.
    runs : dict
        The ``runs`` of :func:`two_axes_cases`.
    """
    plt = pyplot()
    fig, (top, ax) = plt.subplots(1, 2, figsize=(10, 3.6))
    gust = runs["gust"]
    top.plot(gust.position[0], gust.position[1], lw=1.5, label="trolley")
    load = gust.load_position
    top.plot(load[0], load[1], lw=0.8, label="load")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(fontsize=8)
    top.set_title("the bridge's move, a 1.5 kN gust along x, from above")
    run = runs["hoisting"]
    for i, name in enumerate(("x", "y")):
        ax.plot(run.time, 1e3 * run.load_offset[i], lw=1, label=f"load offset along {name}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("mm")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("the diagonal while hoisting, spatial chain")
    fig.tight_layout()
    save(fig, out / "two_axes.png")


def two_axes_table(rows, label: str) -> str:
    """The part's HTML: what it ran, its table and its figure.

    Parameters
    ----------
    rows : list of TwoAxisRow
    label : str
        As :func:`two_axes_cases` returns.

    Returns
    -------
    str
    """
    cols = ["case", "axis", "swing_mm", "residual_mm", "planar_residual_mm", "coupling_mm",
            "error_mm"]
    body = ["<table><tr>" + "".join(f"<th>{c}</th>" for c in cols) + "</tr>"]
    for r in rows:
        cells = [html.escape(r.case), html.escape(r.axis)] + [
            f"{getattr(r, c):.2f}" if c == "coupling_mm" else f"{getattr(r, c):.1f}" for c in cols[2:]]
        body.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    body.append("</table>")
    worst = max(r.coupling_mm for r in rows)
    return "\n".join([
        "<h2>Both travel axes on the spatial chain</h2>",
        f"<p>The example gantry with {html.escape(label)}, both axes stepped by the two-axis "
        "controller (the one <code>antisway export c</code> generates for a file with a "
        "bridge) on the spherical chain, then each axis's set-points replayed on the planar "
        "chain of that axis alone. <i>swing</i>: the load's largest offset from under the "
        f"trolley; <i>residual</i>: its largest over the last {RESIDUAL_WINDOW:g} s; "
        "<i>planar_residual</i>: the same of the planar replay; <i>coupling</i>: the largest "
        "difference of the load's offset between the two at any sample (the same commands, "
        "so the coupling alone); <i>error</i>: the axis's distance from its target at the "
        f"end. The largest coupling here is {worst:.2f} mm.</p>",
        "\n".join(body),
        "<img src='two_axes.png' style='max-width:100%'>"
        if any("hoisting" in r.case for r in rows) else ""])
