"""The self-contained HTML report of ``antisway reproduce``."""
from __future__ import annotations

import base64
import html
from pathlib import Path

import numpy as np

from .. import __version__
from .boundary import TAU_BOUNDS, reference_form, transition_points
from . import paper
from .methods import METHODS, PAPER_METHODS

__all__ = ["CSS", "KEPT", "write_report"]

CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.4}
table{border-collapse:collapse;margin:0.6em 0 1.4em;font-size:13px}
td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}th{background:#eee}
td.l,th.l{text-align:left}img{max-width:100%;border:1px solid #ddd;margin:0.4em 0}
.note{background:#f6f6f0;border-left:4px solid #cc9;padding:0.5em 1em}"""


def _on_bounds(fit) -> str:
    said = []
    if fit.tau1 == TAU_BOUNDS[0]:
        said.append(f"tau1 on its lower bound ({TAU_BOUNDS[0]:g} m: the curve drops from above "
                    "the grid to the first transition within centimetres of rope)")
    if fit.tau2 == TAU_BOUNDS[1]:
        said.append(f"tau2 on its upper bound ({TAU_BOUNDS[1]:g} m: nearly a straight line)")
    return ": the least-squares optimum has " + " and ".join(said) if said else ""


def _img(out: Path, name: str) -> str:
    data = base64.b64encode((out / "figures" / name).read_bytes()).decode()
    return f'<img alt="{name}" src="data:image/png;base64,{data}">'


def _table(header, rows, left=1) -> str:
    h = "".join(f'<th class="{"l" if i < left else ""}">{html.escape(str(c))}</th>'
                for i, c in enumerate(header))
    body = ""
    for r in rows:
        body += "<tr>" + "".join(f'<td class="{"l" if i < left else ""}">{c}</td>'
                                 for i, c in enumerate(r)) + "</tr>\n"
    return f"<table><tr>{h}</tr>\n{body}</table>"


def _f(x, nd=4):
    if x is None:
        return "n/a"
    if isinstance(x, float) and not np.isfinite(x):
        return "inf"
    return f"{x:.{nd}g}" if isinstance(x, float) else str(x)


#: Why a row of Table 3 differs from the paper's, by the note's letter; each is printed
#: once below the table.
DIFFERENCE_NOTES = {
    "a": "Unshaped swing: it depends only on the ramp time, which the paper does not state "
         "(ours: move time / 5).",
    "b": f"Both shapers are designed for zeta = {paper.DESIGN_ZETA:g} but the plant is "
         "undamped, so the residual is set by that mismatch and by the unstated ramp time; the "
         "paper's Simulink reference also differs from its own model.",
    "c": "The paper's table has no value here.",
}


def _difference_note(method, published) -> str:
    """The letter of :data:`DIFFERENCE_NOTES` that explains a row of Table 3."""
    if published is None:
        return "c"
    return "a" if method == "original" else "b"


KEPT = f"the {paper.KEPT_CONDITIONS} kept conditions"


def _summary_section(cfg, boundary_result, cal, cond_res) -> list:
    names = cfg.method_names()
    paper_methods = [m for m in PAPER_METHODS if m in names]
    s, pm = cal.summary(), paper.CALIBRATION_MEANS
    items = [f"{boundary_result.valid_count} valid configurations (paper {paper.VALID_COUNT}).",
             f"Calibrated mean frequency factors a1 (high mode) = {s['a1']:.5f}, a2 (low mode) = "
             f"{s['a2']:.5f} (paper {pm['a1']:g}, {pm['a2']:g}); mean RMSE improvement "
             f"{s['rmse_improvement_pct']:.1f} % (paper {pm['rmse_improvement_pct']:g} %)."]
    for z in cfg.design_zetas:
        av = cond_res.averages(z)
        paper_part = ", ".join(f"{m} {av[m]['kept']:.1f} %" for m in paper_methods if m != "original")
        top = max((m for m in names if m != "original"), key=lambda m: av[m]["kept"])
        items.append(f"Design zeta {z:g}: mean suppression over {KEPT} "
                     f"{paper_part}; best overall {top} ({av[top]['kept']:.1f} %).")
    return ["<h2>Summary</h2><ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in items)
            + "</ul>"]


def _choices_section(cfg) -> list:
    names = cfg.method_names()
    choice_rows = [[k, html.escape(", ".join(names) + " (all)" if k == "methods" and v is None
                                   else str(v))]
                   for k, v in cfg.describe().items() if k != "conditions"]
    return ["<h2>Choices</h2>", _table(["setting", "value"], choice_rows, left=2),
            "<div class='note'><ul>"
            "<li>Plant: the full nonlinear double pendulum (rope + rigid rod), derived by "
            "Lagrange; the paper's Eq. 5 carries terms that cancel in a correct derivation.</li>"
            f"<li>Trapezoid ramp time = {cfg.accel_fraction:g} x move time (ramps inside the "
            "move); the paper does not state it.</li>"
            f"<li>Design damping: the paper's {paper.DESIGN_ZETA:g} and a realistic 0.0 (crane "
            "sway is lightly damped); the plant itself is undamped.</li>"
            "<li>Modes are numbered from the lowest. The paper's omega1 is the higher root, so "
            "its a1 and phi1 belong to the high mode; tables use the paper's names.</li>"
            f"<li>Residual swing: max |theta3| over the {cfg.residual_window:g} s after the "
            "shaped command ends.</li>"
            "<li>Methods: " + "; ".join(f"<b>{m.name}</b>: {html.escape(m.summary)}"
                                       for m in map(METHODS.get, names)) + ".</li></ul></div>"]


def _boundary_section(out, boundary_result, fit) -> list:
    ls = transition_points(boundary_result)[0]
    published = reference_form(paper.BOUNDARY_CONSTANTS, fit.l_ref)
    names = {"level": "level (m)", "amp1": "amp1 (m)", "tau1": "tau1 (m)", "amp2": "amp2 (m)",
             "tau2": "tau2 (m)"}
    ours = fit.curve()
    c1 = fit.constants()["c1"]
    return ["<h2>1. Applicability boundary</h2>", _table(["quantity", "ours", "paper"], [
        ["valid configurations", boundary_result.valid_count, paper.VALID_COUNT]] + [
        [label, _f(ours[k], 6), _f(published[k], 6)] for k, label in names.items()] + [
        ["fit RMSE (m)", _f(fit.rmse), "n/a"], ["grid points on the wrong side", fit.misclassified,
                                                "n/a"]]),
        f"<p>The curve is written about l_ref = {fit.l_ref:g} m, the shortest rope with a "
        "transition: lp(l) = level + amp1 exp(-(l - l_ref)/tau1) + amp2 exp(-(l - l_ref)/tau2), "
        "the paper's form with c1 = amp1 exp(l_ref/tau1), c2 = amp2 exp(l_ref/tau2) and "
        "c0 = level + c1 + c2 (the paper's column is its constants in this form). "
        f"Only rope lengths {', '.join(f'{x:g}' for x in ls)} m have both valid and "
        "invalid payload lengths on this grid, so the paper's five constants are poorly "
        f"determined{_on_bounds(fit)}; the paper-form c0 and c1 are then {_f(c1, 3)} and "
        f"nearly cancel (the paper's, {paper.BOUNDARY_CONSTANTS['c0']:g} and "
        f"{paper.BOUNDARY_CONSTANTS['c1']:g}, show the same). Compare the curves, not the "
        "constants.</p>",
        _img(out, "boundary_map.png"), _img(out, "boundary_fit.png")]


def _calibration_section(out, cal) -> list:
    s, pm = cal.summary(), paper.CALIBRATION_MEANS
    params = ["a1", "a2", "phi1", "phi2", "b0", "b1", "b2"]
    return ["<h2>2. Data-driven correction</h2>",
            _table(["parameter (mean)", "ours", "paper"],
                   [[n, _f(s[n], 5), _f(pm[n], 5)] for n in params] +
                   [["RMSE improvement %", _f(s["rmse_improvement_pct"], 4),
                     _f(pm["rmse_improvement_pct"], 4)],
                    ["configurations", s["configurations"], paper.VALID_COUNT]]),
            "<p>Our reference is the nonlinear simulation of the same physics, so the "
            "analytic model differs from it only by the small-angle error: the fitted factors "
            "stay within a fraction of a percent of 1, b1 near 1 and the phases near 0, and "
            "the correction removes almost all of a residual that was small to begin with "
            f"(mean RMSE {s['rmse_before_mean_deg']:.3g} deg before, "
            f"{s['rmse_after_mean_deg']:.3g} deg after). The paper's b1 = {pm['b1']:.2g} and "
            f"phases of {pm['phi2']:.1f} and {pm['phi1']:.1f} rad "
            "cannot come from linearisation error; its Simulink reference must "
            "differ from its analytic model in some other way the paper does not describe.</p>",
            _img(out, "calibration_distribution.png"), _img(out, "calibration_example.png")]


def _conditions_section(out, cfg, cond_res) -> list:
    names = cfg.method_names()
    parts = ["<h2>3. Eight operating conditions</h2>"]
    for z in cfg.design_zetas:
        av = cond_res.averages(z)
        parts.append(f"<h3>Design zeta = {z:g}</h3>")
        body = []
        for cond in cfg.conditions:
            rows = [cond_res.row(cond.number, m, z) for m in names]
            body.append([f"C{cond.number}"] + [
                f"{_f(r.residual_deg, 3)}&nbsp;({r.suppression_pct:.1f}&nbsp;%)" for r in rows])
        body.append([f"mean suppression, {paper.KEPT_CONDITIONS} kept"]
                    + [f"{av[m]['kept']:.1f} %" for m in names])
        body.append([f"mean suppression, all {len(cfg.conditions)}"]
                    + [f"{av[m]['all']:.1f} %" for m in names])
        body.append(["mean move time (s)"] + [f"{av[m]['mean_move_time_s']:.2f}" for m in names])
        parts.append("<p>Max residual theta3 in deg (suppression vs Original).</p>")
        parts.append(_table(["condition"] + names, body))
        best = max((m for m in names if m != "original"), key=lambda m: av[m]["kept"])
        parts.append(f"<p>Best mean suppression over {KEPT}: <b>{best}</b> "
                     f"({av[best]['kept']:.1f} %), costing {av[best]['mean_move_time_s']:.2f} s "
                     "of mean move time.</p>")
        parts += [_img(out, f"conditions_zeta{z:g}.png"), _img(out, f"ranking_zeta{z:g}.png")]
    return parts


def _robustness_section(out, cfg, rob) -> list:
    names = cfg.method_names()
    parts = ["<h2>4. Robustness (Monte Carlo)</h2>",
             f"<p>{cfg.runs} runs per condition, independent uniform errors of "
             f"+-{100 * cfg.spread:g} % on l and lp applied to the plant, shapers designed from "
             f"nominal values, seed {cfg.seed}.</p>"]
    summary = {(r.condition, r.method, r.design_zeta): r for r in rob.summary_rows()}
    for z in cfg.design_zetas:
        parts.append(f"<h3>Design zeta = {z:g}: mean / p95 residual (deg)</h3>")
        body = []
        best = rob.best(z)
        for cond in cfg.conditions:
            cells = [f"{_f(r.mean_deg, 3)} / {_f(r.p95_deg, 3)}"
                     for r in (summary[(cond.number, m, z)] for m in names)]
            body.append([f"C{cond.number}"] + cells + [best[cond.number][0]])
        parts.append(_table(["condition"] + names + ["best (mean)"], body))
        parts += [_img(out, f"robustness_box_zeta{z:g}.png"),
                  _img(out, f"robustness_best_zeta{z:g}.png")]
    return parts


def _comparison_section(cfg, cond_res) -> list:
    names = cfg.method_names()
    paper_methods = [m for m in PAPER_METHODS if m in names]
    z_paper = paper.DESIGN_ZETA if paper.DESIGN_ZETA in cfg.design_zetas else cfg.design_zetas[0]
    parts = ["<h2>5. The paper's figures against ours</h2>",
             f"<p>Table 3 (max residual theta3, deg) at the paper's design zeta = {z_paper:g}, "
             "nonlinear plant.</p>"]
    body = []
    for cond in cfg.conditions:
        for m in paper_methods:
            ours = cond_res.row(cond.number, m, z_paper).residual_deg
            published = paper.TABLE3.get(cond.number, {}).get(m)
            ratio = "n/a" if not published else f"{ours / published:.2g}"
            body.append([f"C{cond.number}", m, _f(ours, 4), _f(published, 4), ratio,
                         f"({_difference_note(m, published)})"])
    parts.append(_table(["condition", "method", "ours", "paper", "ours / paper", "why (note)"],
                        body, left=2))
    parts.append("<p>Why they differ: " + " ".join(
        f"({k}) {html.escape(v)}" for k, v in DIFFERENCE_NOTES.items()) + "</p>")
    av = cond_res.averages(z_paper)
    body = [[m, f"{av[m]['kept']:.1f}", f"{paper.MEAN_SUPPRESSION[m]:.1f}"]
            for m in paper.MEAN_SUPPRESSION if m in names]
    parts.append(f"<p>Mean suppression over {KEPT} (%). The ranking, not the "
                 "values, is what transfers: with an undamped plant both double-pendulum designs "
                 "beat the single-pendulum ZVD, and our correction changes the frequencies by "
                 "well under 1 %, so Corrected-Dual-ZVD and Dual-ZVD nearly coincide.</p>")
    parts.append(_table(["method", "ours", "paper"], body))
    return parts


def write_report(out, cfg, boundary_result, fit, cal, cond_res, rob) -> None:
    """``index.html`` in ``out`` (which already holds the stages' figures), self-contained."""
    out = Path(out)
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>antisway study</title>"
             f"<style>{CSS}</style></head><body>",
             "<h1>Model-correction-based feedforward anti-sway control: reproduction</h1>",
             f"<p>antisway {__version__}. Every number below was computed by this run; the "
             "paper's published values are shown beside ours, never used as targets. Tables are "
             "also in the CSV and JSON files beside this page.</p>"]
    parts += _summary_section(cfg, boundary_result, cal, cond_res)
    parts += _choices_section(cfg)
    parts += _boundary_section(out, boundary_result, fit)
    parts += _calibration_section(out, cal)
    parts += _conditions_section(out, cfg, cond_res)
    parts += _robustness_section(out, cfg, rob)
    parts += _comparison_section(cfg, cond_res)
    parts.append("</body></html>")
    (out / "index.html").write_text("\n".join(parts))
