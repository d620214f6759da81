"""The study's figures; the shared helpers live in :mod:`antisway.plotting`."""
from __future__ import annotations

import numpy as np

from .boundary import boundary_curve
from .correction import PAPER_NAMES, PARAMS
from ..plotting import pyplot, response_figure, save, sensitivity_figure  # noqa: F401

__all__ = ["boundary_map_figure", "boundary_fit_figure", "calibration_distribution_figure",
           "calibration_example_figure", "STUDY_COLORS", "conditions_figure", "ranking_figure",
           "robustness_box_figure", "robustness_best_figure", "FIGURES", "draw"]

# --- study figures -----------------------------------------------------------------------

def boundary_map_figure(result, fit=None):
    """Peak impulse-response angle over the (l, lp) grid, with the valid region marked."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5))
    peak = np.degrees(result.peak.T)
    mesh = ax.pcolormesh(result.rope, result.payload, np.minimum(peak, 40), shading="nearest",
                         cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="peak |theta| after a 1 m/s step (deg, clipped at 40)")
    L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
    ax.scatter(L[result.valid], LP[result.valid], s=3, c="0.85", label="valid (<= threshold)")
    ax.contour(result.rope, result.payload, peak, levels=[np.degrees(result.threshold)],
               colors="tab:red", linewidths=1.5)
    if fit is not None:
        ll = np.linspace(result.rope.min(), result.rope.max(), 400)
        ax.plot(ll, fit(ll), "w--", lw=1.2, label="fitted boundary")
    ax.set_ylim(result.payload.min(), result.payload.max())
    ax.set_xlabel("rope length l (m)")
    ax.set_ylabel("payload length lp (m)")
    ax.set_title(f"Small-angle applicability: {result.valid_count} valid configurations")
    ax.legend(loc="upper right", fontsize=8)
    return fig


def boundary_fit_figure(result, fit, transitions, paper):
    """Transition points, our fitted curve and the paper's curve."""

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
    ax.scatter(L[~result.valid], LP[~result.valid], s=4, c="tab:red", alpha=0.4, label="invalid")
    ax.scatter(L[result.valid], LP[result.valid], s=4, c="tab:green", alpha=0.3, label="valid")
    ax.plot(*transitions, "ko", ms=4, label="transition points")
    ll = np.linspace(result.rope.min(), result.rope.max(), 400)
    ax.plot(ll, fit(ll), "b-", lw=1.6, label="our fit")
    ax.plot(ll, boundary_curve(ll, **paper), "m--", lw=1.2, label="paper's constants")
    ax.set_ylim(result.payload.min() - 0.5, result.payload.max() + 0.5)
    ax.set_xlim(result.rope.min() - 0.5, min(result.rope.max(), 12))
    ax.set_xlabel("rope length l (m)")
    ax.set_ylabel("payload length lp (m)")
    ax.set_title("Boundary fit: lp > c0 - c1(1-exp(-l/tau1)) - c2(1-exp(-l/tau2))")
    ax.legend(fontsize=8)
    return fig


def calibration_distribution_figure(cal):
    """Histograms of the fitted parameters (the paper's names) and the RMSE improvement."""

    plt = pyplot()
    fig, axes = plt.subplots(2, 4, figsize=(12, 5.5))
    for ax, i in zip(axes.flat, range(7)):
        ax.hist(cal.params[:, i], bins=40, color="tab:blue", alpha=0.8)
        ax.set_title(f"{PAPER_NAMES[PARAMS[i]]} (mean {cal.params[:, i].mean():.4g})", fontsize=9)
    ax = axes.flat[7]
    ax.hist(cal.improvement_pct, bins=40, color="tab:green", alpha=0.8)
    ax.set_title(f"RMSE improvement % (mean {cal.improvement_pct.mean():.1f})", fontsize=9)
    fig.suptitle(f"Correction parameters over {cal.rope.size} valid configurations")
    fig.tight_layout()
    return fig


def calibration_example_figure(t, reference, raw, corrected, rope, payload):
    """The response (the three curves lie within a line's width of each other) and, below,
    each model's error against the reference, where they differ."""
    plt = pyplot()
    fig, (ax, err) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 2]})
    ax.plot(t, np.degrees(reference), "b-", lw=1.6, label="reference (nonlinear simulation)")
    ax.plot(t, np.degrees(raw), "r--", lw=1.2, label="analytic model")
    ax.plot(t, np.degrees(corrected), "g:", lw=1.4, label="corrected model")
    ax.set_ylabel("theta3 (deg)")
    ax.set_title(f"Unit-impulse response, l = {rope:g} m, lp = {payload:g} m")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    err.plot(t, np.degrees(raw - reference), "r-", lw=1.0, label="analytic - reference")
    err.plot(t, np.degrees(corrected - reference), "g-", lw=1.0, label="corrected - reference")
    err.set_xlabel("time (s)")
    err.set_ylabel("error (deg)")
    err.grid(alpha=0.3)
    err.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return fig


STUDY_COLORS = {"original": "0.4", "zvd": "tab:orange", "dual-zvd": "tab:blue",
                "corrected-dual-zvd": "tab:green", "corrected-dual-zvd-paper": "tab:olive",
                "zvd-com": "tab:purple", "zvdd": "tab:brown", "ei": "tab:pink",
                "dual-ei": "tab:cyan", "robust": "tab:red"}


def conditions_figure(result, conditions, zeta, methods):
    """theta3 against time per condition for the given methods at one design damping."""
    plt = pyplot()
    fig, axes = plt.subplots(4, 2, figsize=(12, 12), sharex=False)
    for ax, cond in zip(axes.flat, conditions):
        time, theta3, runs = result.responses[cond.number]
        for name in methods:
            i = runs.index((name, zeta))
            ax.plot(time, np.degrees(theta3[i]), lw=1.0, color=STUDY_COLORS.get(name),
                    label=name)
        ax.set_title(f"Condition {cond.number}: l = {cond.rope:g} m, D = {cond.distance:g} m, "
                     f"T = {cond.move_time:g} s", fontsize=9)
        ax.set_ylabel("theta3 (deg)")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Payload swing per method, design zeta = {zeta:g} (nonlinear plant)")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), fontsize=8,
               bbox_to_anchor=(0.5, 0.965), frameon=False)  # above the panels, off the curves
    return fig


def ranking_figure(rows, conditions, zeta, methods):
    """Residual swing per method and condition (log scale) at one design damping."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(12, 4.8))
    width = 0.8 / len(methods)
    for j, name in enumerate(methods):
        vals = [next(r.residual_deg for r in rows if r.condition == c.number
                     and r.method == name and r.design_zeta == zeta) for c in conditions]
        x = np.arange(len(conditions)) + (j - len(methods) / 2 + 0.5) * width
        ax.bar(x, np.maximum(vals, 1e-4), width, label=name, color=STUDY_COLORS.get(name))
    ax.set_yscale("log")
    ax.set_xticks(np.arange(len(conditions)), [f"C{c.number}" for c in conditions])
    ax.set_ylabel("max residual theta3 (deg)")
    ax.set_title(f"Residual swing by method, design zeta = {zeta:g}")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7, ncol=len(methods) // 2 + 1, loc="upper center",
              bbox_to_anchor=(0.5, -0.08), frameon=False)  # below the axes, off the bars
    fig.tight_layout()
    return fig


def robustness_box_figure(rob, zeta, methods):
    plt = pyplot()
    fig, axes = plt.subplots(4, 2, figsize=(12, 13))
    for c, (ax, cond) in enumerate(zip(axes.flat, rob.conditions)):
        cols = [rob.runs.index((n, zeta)) for n in methods]
        ax.boxplot([rob.residual_deg[c, :, j] for j in cols], tick_labels=methods)
        ax.set_yscale("log")
        ax.tick_params(axis="x", labelrotation=45, labelsize=7)
        ax.set_title(f"Condition {cond.number}", fontsize=9)
        ax.set_ylabel("residual (deg)")
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(f"Residual swing over {rob.residual_deg.shape[1]} perturbed plants "
                 f"(design zeta = {zeta:g})")
    fig.tight_layout(h_pad=2.0)  # room for the rotated method names above the next title
    return fig


def robustness_best_figure(rob, zeta):
    plt = pyplot()
    best = rob.best(zeta)
    fig, ax = plt.subplots(figsize=(9, 4))
    nums = list(best)
    vals = [best[n][1] for n in nums]
    colors = [STUDY_COLORS.get(best[n][0], "0.5") for n in nums]
    ax.bar([f"C{n}" for n in nums], vals, color=colors)
    winners = list(dict.fromkeys(best[n][0] for n in nums))  # the method is the bar's colour
    handles = [plt.Rectangle((0, 0), 1, 1, color=STUDY_COLORS.get(w, "0.5")) for w in winners]
    ax.legend(handles, winners, fontsize=8, title="best method", loc="upper left",
              bbox_to_anchor=(1.01, 1.0))
    ax.set_ylabel("mean residual of the best method (deg)")
    ax.set_title(f"Best method per condition (design zeta = {zeta:g})")
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return fig


#: Every study figure by name, for :func:`draw`.
FIGURES = {f.__name__: f for f in (boundary_map_figure, boundary_fit_figure,
                                   calibration_distribution_figure, calibration_example_figure,
                                   conditions_figure, ranking_figure, robustness_box_figure,
                                   robustness_best_figure)}


def draw(name: str, path: str, *args) -> str:
    """Make the figure ``FIGURES[name](*args)`` and save it to ``path``; a worker's job.

    Returns
    -------
    str
        ``path``.
    """
    save(FIGURES[name](*args), path)
    return path
