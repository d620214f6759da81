"""Figures the library objects draw (``Response.plot``, shaper sensitivity curves).

matplotlib with the non-interactive Agg backend, imported only when a figure is made, so
the core never pays for it.
"""
from __future__ import annotations

import textwrap

import numpy as np

from .files import atomic_path
from .identify.frames import fresh_frames
from .identify.periodogram import periodogram, uniform

__all__ = ["pyplot", "save", "sensitivity_figure", "response_figure", "two_axis_figure",
           "tradeoff_figure", "identify_figure", "refused_log_figure", "closed_loop_figure"]


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (imported on first use)."""
    import matplotlib  # matplotlib: loaded when a figure is made

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # matplotlib: loaded when a figure is made

    return plt


def save(fig, path) -> None:
    """Save ``fig`` to ``path`` atomically (the format follows the suffix) and close it."""

    plt = pyplot()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, bbox_inches="tight", format=str(path).rsplit(".", 1)[-1])
    plt.close(fig)


def sensitivity_figure(shaper, omegas_design, zeta: float = 0.0, vtol: float | None = None,
                       span: tuple[float, float] = (0.0, 2.0)):
    """Residual vibration (%) against frequency, with the design frequencies marked."""
    plt = pyplot()
    w_design = np.atleast_1d(omegas_design)
    w = np.linspace(max(1e-3, span[0] * w_design.min()), span[1] * w_design.max(), 2000)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(w, 100 * shaper.sensitivity(w, zeta), lw=1.6, label=shaper.name or "shaper")
    for wd in w_design:
        ax.axvline(wd, color="0.5", ls=":", lw=1)
    if vtol is not None:
        ax.axhline(100 * vtol, color="tab:red", ls="--", lw=1, label=f"vtol = {100 * vtol:g} %")
    ax.set_xlabel("mode frequency (rad/s)")
    ax.set_ylabel("residual vibration (%)")
    ax.set_title(f"Sensitivity of {shaper.name or 'shaper'} (zeta = {zeta:g}, "
                 f"duration {shaper.duration:.3f} s)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


def response_figure(response, title: str = "", index=None):
    """theta3 (deg) and trolley velocity (m/s) against time for one run of a response.

    ``index`` picks the run of a batched response (default: the first).
    """
    plt = pyplot()
    th = response.theta3
    if th.ndim > 1:
        idx = (0,) * (th.ndim - 1) if index is None else index
        th = th[idx]
    vel = response.velocity if response.velocity.ndim == 1 else response.velocity[0]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    ax1.plot(response.time, np.degrees(th), lw=1.3)
    end = float(np.max(response.command_end))
    for ax in (ax1, ax2):
        ax.axvline(end, color="0.5", ls=":", lw=1)
        ax.grid(alpha=0.3)
    ax1.set_ylabel("payload angle theta3 (deg)")
    ax2.plot(response.time, vel, color="tab:orange", lw=1.3)
    ax2.set_ylabel("trolley velocity (m/s)")
    ax2.set_xlabel("time (s)")
    ax1.set_title(title or f"{response.model} simulation")
    return fig


def two_axis_figure(response, title: str = ""):
    """Travel in two axes: the payload angle on each axis against time, and the payload's
    path seen from above beside the trolley's.

    Parameters
    ----------
    response : Response
        A run with ``command_y`` (``theta3_x``, ``theta3_y``, ``payload_xy`` set).
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    ax1.plot(response.time, np.degrees(response.theta3_x), lw=1.2, label="theta3_x")
    ax1.plot(response.time, np.degrees(response.theta3_y), lw=1.2, label="theta3_y")
    ax1.axvline(float(np.max(response.command_end)), color="0.5", ls=":", lw=1)
    ax1.set_xlabel("time (s)")
    ax1.set_ylabel("payload angle (deg)")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    xy = response.payload_xy
    ax2.plot(response.position, response.position_y, color="0.5", lw=2, label="trolley")
    ax2.plot(xy[:, 0], xy[:, 1], lw=1.0, color="tab:red", label="payload (centre of mass)")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("y (m)")
    ax2.set_title("seen from above")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.suptitle(title or "travel in two axes")
    fig.tight_layout()
    return fig


def tradeoff_figure(rows, tolerance_deg: float, rigid_time: float):
    """Move time against the uncertainty box a move stays within tolerance over."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9.5, 4.5))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    for m in methods:
        pts = [(100 * r["width"], r["move_time_s"]) for r in rows if r["method"] == m and r["within"]]
        if not pts:
            ax.plot([], [], "x", label=f"{m}: never within")
            continue
        x, y = zip(*pts)
        ax.plot(x, y, "o-" if m == "planner" else "s--", lw=1.5, label=m)
    ax.axhline(rigid_time, color="0.4", ls=":", lw=1, label=f"rigid-body minimum {rigid_time:.2f} s")
    ax.set_xlabel("box half-width, rope and payload (%)")
    ax.set_ylabel("move time (s)")
    shaped = "S-curves" if any(r.get("profile") == "s-curve" for r in rows) else "trapezoids"
    ax.set_title(f"Fastest move with residual under {tolerance_deg:g} deg over the box "
                 f"(shaped {shaped} at the drive limits)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside, not over
    fig.tight_layout()
    return fig


def _log_clock(t):
    """(offset s, x-axis label) that puts a log's times on a readable axis: an epoch or
    other large clock is shown from the log's start."""
    t0 = float(t[0])
    if abs(t0) < 1e4:
        return 0.0, "time (s)"
    return t0, f"time since {t0:.10g} s (the log's first row)"


def identify_figure(log, fit, title: str = ""):
    """A log, the window fitted, the fitted swing, and the periodogram of the window.

    Parameters
    ----------
    log : antisway.identify.logs.Log
    fit : antisway.identify.from_log.LogFit
    title : str

    Returns
    -------
    matplotlib.figure.Figure
        Three panels: angle (deg) against time with the window shaded and the fit drawn
        over it; the residual of the window's fresh samples (held frames taken once, at the
        camera's clock) against the sensor's noise; the window's power against frequency
        (Hz) with the identified modes, their 95 % intervals and any harmonics marked.
    """
    plt = pyplot()
    fig, (top, mid, bottom) = plt.subplots(3, 1, figsize=(8, 8.5))
    t0, t1 = fit.window
    off, label = _log_clock(log.t)
    frames = fresh_frames(log.t, log.theta)
    inside = (frames.t >= t0) & (frames.t <= t1)
    tt, th = frames.t[inside], frames.theta[inside]
    top.plot(log.t - off, np.degrees(log.theta), lw=0.6, color="0.55", label="log")
    top.axvspan(t0 - off, t1 - off, color="tab:blue", alpha=0.08, label="fitted window")
    fitted = fit.fitted.curve(tt)
    top.plot(tt - off, np.degrees(fitted), lw=1.0, color="tab:blue", label="fit")
    if fit.forced_until is not None:
        stopped = "trolley" in fit.window_reason
        top.axvline(fit.forced_until - off, color="tab:red", ls="--", lw=1,
                    label="the drive stopped" if stopped else "forced until")
    top.set_xlabel(label)
    top.set_ylabel("angle (deg)")
    top.set_title(title or f"{fit.modes.omegas.size} mode(s) by evidence; {fit.window_reason}",
                  fontsize=10)
    top.legend(loc="upper right", fontsize=8)
    mid.plot(tt - off, np.degrees(th - fitted), lw=0.5, color="0.3",
             label="residual of the fresh samples")
    for sign in (-3, 3):
        mid.axhline(sign * np.degrees(fit.noise), color="tab:red", lw=0.8, ls=":",
                    label="3 x the sensor's noise" if sign > 0 else None)
    mid.set_xlabel(label)
    mid.set_ylabel("residual (deg)")
    mid.legend(loc="upper right", fontsize=8)
    u = uniform(tt, th)
    freq, power = periodogram(u, 0.0, fit.band_hz[1])
    bottom.semilogy(freq, power / power.max(), lw=0.8, color="0.3")
    for w, (lo, hi) in zip(fit.modes.omegas, fit.modes.omega_ci):
        bottom.axvline(w / (2 * np.pi), color="tab:blue", lw=1)
        bottom.axvspan(lo / (2 * np.pi), hi / (2 * np.pi), color="tab:blue", alpha=0.25)
    for k, h in enumerate(fit.harmonics):
        bottom.axvline(h.omega / (2 * np.pi), color="tab:orange", lw=1, ls="--",
                       label="harmonic" if k == 0 else None)
    bottom.axvspan(0.0, fit.band_hz[0], color="tab:red", alpha=0.06, label="below the band")
    f_top = float(np.max(fit.fitted.omegas)) / (2 * np.pi)
    bottom.set_xlim(0.0, min(fit.band_hz[1], max(3.0 * f_top, 4.0 * fit.band_hz[0])))
    bottom.set_xlabel("frequency (Hz)")
    bottom.set_ylabel("relative power")
    bottom.legend(loc="upper right", fontsize=8)
    for ax in (top, mid, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def refused_log_figure(log, reason: str):
    """A log that identification refused, with the reason as its title.

    Parameters
    ----------
    log : antisway.identify.logs.Log
    reason : str

    Returns
    -------
    matplotlib.figure.Figure
        The angle (deg) against time, and the trolley and rope columns where the log has
        them.
    """
    plt = pyplot()
    extra = [(v, n) for v, n in ((log.trolley, "trolley"), (log.rope, "rope")) if v is not None]
    fig, axes = plt.subplots(1 + len(extra), 1, figsize=(8, 3.2 + 2.2 * len(extra)), sharex=True)
    axes = np.atleast_1d(axes)
    off, label = _log_clock(log.t)
    axes[0].plot(log.t - off, np.degrees(log.theta), lw=0.6, color="0.3")
    axes[0].set_ylabel("angle (deg)")
    axes[0].set_title("refused: " + textwrap.fill(reason, 95), fontsize=8, loc="left")
    for ax, (v, name) in zip(axes[1:], extra):
        ax.plot(log.t - off, v, lw=0.8, color="tab:blue")
        ax.set_ylabel(f"{name} ({'m/s' if name == 'trolley' and log.trolley_kind == 'speed' else 'm'})")
    axes[-1].set_xlabel(label)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def closed_loop_figure(time, load_error, theta3_deg, commands, velocity, labels, tolerance: float,
                       title: str = ""):
    """Load error (m), swing (deg) and set-point against trolley speed (m/s) of closed-loop
    runs, one line per run; arrays (n_runs, n_time)."""
    plt = pyplot()
    fig, ax = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for i, label in enumerate(labels):
        ax[0].plot(time, load_error[i], lw=1, label=label)
        ax[1].plot(time, theta3_deg[i], lw=1)
        ax[2].plot(time, velocity[i], lw=1)
    ax[2].plot(time, commands[0], "k:", lw=1, label="set-point")
    for s in (-tolerance, tolerance):
        ax[0].axhline(s, color="grey", lw=0.8, ls="--")
    ax[0].set_ylim(-max(4 * tolerance, float(np.nanmax(np.abs(load_error[:, -time.size // 3:])) * 1.2)),
                   max(4 * tolerance, float(np.nanmax(np.abs(load_error[:, -time.size // 3:])) * 1.2)))
    ax[0].set_ylabel("load - target (m)")
    ax[1].set_ylabel("theta3 (deg)")
    ax[2].set_ylabel("trolley speed (m/s)")
    ax[2].set_xlabel("time (s)")
    ax[0].legend(fontsize=7, loc="upper right")
    ax[2].legend(fontsize=7, loc="upper right")
    if title:
        ax[0].set_title(title)
    fig.tight_layout()
    return fig
