"""The design report of ``antisway design``: tables, a sensitivity figure and a Markdown page."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import plotting as figures
from .design import design_shaper
from ..files import write_csv, write_json
from ..shapers import box_frequency_bands

__all__ = ["sensitivity_over_uncertainty_figure", "write_design_report"]


def sensitivity_over_uncertainty_figure(cf, shaper):
    """The shaper's sensitivity curve with each mode's frequency range over the uncertainty box.

    Parameters
    ----------
    cf : CraneFile
    shaper : Shaper

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = figures.pyplot()
    crane = cf.plant()
    bands = box_frequency_bands(crane, (cf.design.rope_uncertainty, cf.design.payload_uncertainty))
    w_nom = np.atleast_1d(crane.natural_frequencies())
    w = np.linspace(0.3 * w_nom.min(), 1.6 * w_nom.max(), 3000)
    fig, ax = plt.subplots(figsize=(8, 4))
    for k, (lo, hi) in enumerate(bands):
        ax.axvspan(lo, hi, color="tab:orange", alpha=0.2,
                   label="frequencies over the uncertainty box" if k == 0 else None)
    ax.plot(w, 100 * shaper.sensitivity(w, cf.design.zeta), lw=1.5, label=shaper.name)
    for x in w_nom:
        ax.axvline(x, color="0.4", ls=":", lw=1)
    ax.axhline(100 * cf.design.vtol, color="tab:red", ls="--", lw=1, label=f"vtol {100 * cf.design.vtol:g} %")
    ax.set_xlabel("mode frequency (rad/s)")
    ax.set_ylabel("residual vibration (%)")
    ax.set_ylim(0, min(100, 100 * float(shaper.sensitivity(w, cf.design.zeta).max()) + 5))
    ax.set_title(f"{cf.crane.name or 'crane'}: shaper sensitivity (design zeta {cf.design.zeta:g})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def write_design_report(cf, summary: dict, out) -> None:
    """Write the design report of ``antisway design`` into a directory.

    Parameters
    ----------
    cf : CraneFile
    summary : dict
        :func:`antisway.cranefile.design.design_summary` of ``cf``.
    out : str or Path
        An existing directory (the CLI gives a transactional one): ``design.json``,
        ``impulses.csv``, ``predictions.csv``, ``sensitivity.png`` and ``design.md``.
    """
    out = Path(out)
    s = design_shaper(cf)
    write_json(out / "design.json", summary)
    d = summary["digital"]
    write_csv(out / "impulses.csv", [{"kind": "continuous", "index": i, "time_s": float(t),
                                      "amplitude": float(a)}
                                     for i, (t, a) in enumerate(zip(s.times, s.amplitudes))] +
              [{"kind": "digital", "index": i, "time_s": k * d["sample_time_s"], "amplitude": g}
               for i, (k, g) in enumerate(zip(d["delays"], d["gains"]))])
    write_csv(out / "predictions.csv", summary["predictions"])
    figures.save(sensitivity_over_uncertainty_figure(cf, s), out / "sensitivity.png")
    lines = [f"# Shaper design: {cf.crane.name or 'crane'}", "",
             f"* rope length {cf.crane.rope_min:g}..{cf.crane.rope_max:g} m (design at {cf.crane.rope_nominal:g} m), "
             f"payload {cf.payload.type}" + (f" {cf.payload.sweep_length:g} m" if cf.payload.sweep_length else ""),
             "* natural frequencies: " + ", ".join(f"{w:.4f} rad/s"
                                                   for w in summary["natural_frequencies_rad_s"]),
             f"* shaper: {s.name}, design zeta {cf.design.zeta:g}, {len(s)} impulses",
             f"* added move delay: {s.duration:.3f} s",
             f"* controller sample time {cf.controller.sample_time:g} s: {len(d['delays'])} taps", "",
             "## Impulses", "", "| i | time (s) | amplitude |", "|---|---|---|"]
    lines += [f"| {i + 1} | {t:.6f} | {a:.6f} |" for i, (t, a) in enumerate(zip(s.times, s.amplitudes))]
    lines += ["", f"## Discretised at {cf.controller.sample_time:g} s", "", "| delay (samples) | gain |",
              "|---|---|"]
    lines += [f"| {k} | {g:.9f} |" for k, g in zip(d["delays"], d["gains"])]
    m = summary["move"]
    lines += ["", "## Predicted residual swing", "",
              f"Full-speed move: {m['distance_m']:g} m in {m['move_time_s']:.3f} s (cruise "
              f"{m['cruise_speed_m_s']:.3f} m/s), simulated on the nonlinear model; the shaper is "
              "designed for the nominal lengths, the plant takes each corner of the uncertainty "
              f"box (rope +-{100 * cf.design.rope_uncertainty:g} %, payload "
              f"+-{100 * cf.design.payload_uncertainty:g} %).", "",
              "| design rope (m) | plant rope (m) | plant payload (m) | case | unshaped (deg) | "
              "shaped (deg) |", "|---|---|---|---|---|---|"]
    for p in summary["predictions"]:
        pl = "-" if p["payload_m"] is None else f"{p['payload_m']:.3f}"
        lines.append(f"| {p['rope_design_m']:g} | {p['rope_m']:.3f} | {pl} | {p['case']} | "
                     f"{p['unshaped_residual_deg']:.4f} | {p['shaped_residual_deg']:.4f} |")
    lines += ["", f"Nominal residual {summary['nominal_residual_deg']:.4f} deg; worst case "
              f"{summary['worst_residual_deg']:.4f} deg.", "", "![sensitivity](sensitivity.png)", ""]
    dg = summary.get("diagonal")
    if dg:
        lines += ["## Diagonal full-speed move", "",
                  f"{dg['travel_x_m']:g} m in x and {dg['travel_y_m']:g} m in y at once, each axis at "
                  "its own limits and shaped on its own; nominal crane, spatial model.", "",
                  "| | move time (s) | residual x (deg) | residual y (deg) | total (deg) |",
                  "|---|---|---|---|---|"]
        for k in ("unshaped", "shaped"):
            lines.append(f"| {k} | {dg[k + '_move_time_s']:.3f} | {dg[k + '_residual_x_deg']:.4f} | "
                         f"{dg[k + '_residual_y_deg']:.4f} | {dg[k + '_residual_deg']:.4f} |")
        lines.append("")
        write_csv(out / "diagonal.csv", [dg])
    hs = summary.get("hoisting")
    if hs:
        l0, l1 = cf.drive.hoist_lengths
        lines += ["## Hoisting during the move", "",
                  f"The rope goes from {l0:g} m to {l1:g} m at the hoist's limits while the trolley "
                  "travels; residual measured after all motion stops.", "",
                  "| method | residual (deg) | peak command (m/s) | move time (s) | position error (m) |",
                  "|---|---|---|---|---|"]
        lines += [f"| {r['method']} | {r['residual_deg']:.4f} | {r['peak_command_m_s']:.6f} | "
                  f"{r['move_time_s']:.3f} | {r['position_error_m']:.2e} |" for r in hs]
        lines.append("")
        write_csv(out / "hoisting.csv", hs)
    (out / "design.md").write_text("\n".join(lines))
