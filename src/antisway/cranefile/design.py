"""Shaper design for a configured crane, and the predictions of its design report."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..simulation import metrics
from .reader import CraneFile
from ..motion import HoistMove, TrapezoidalMove, shape
from ..plants import as_spatial
from ..rope_following import FollowingModes, follow_rope
from ..shapers import (
    DigitalFilter,
    Shaper,
    ShaperTable,
    design,
    design_for_crane,
    get_family,
    single_mode_family,
)
from ..simulation.simulate import simulate

__all__ = ["design_shaper", "shaper_table", "rope_filter", "full_speed_move", "predictions",
           "design_summary", "diagonal_move", "hoisting_during_move", "following_modes"]


def design_shaper(cf: CraneFile, rope_length: float | None = None) -> Shaper:
    """The configured shaper for the crane at a rope length, on every mode.

    Cached per (file, rope length): a robust design is a linear programme each time, and
    ``CraneFile`` is frozen and a ``Shaper`` immutable, so sharing the result is safe.

    Parameters
    ----------
    cf : CraneFile
    rope_length : float, optional
        m; default the nominal length.

    Returns
    -------
    Shaper
    """
    return _design(cf, float(cf.crane.rope_nominal if rope_length is None else rope_length))


@lru_cache(maxsize=64)
def _design(cf: CraneFile, rope_length: float) -> Shaper:
    return design_for_crane(cf.design.shaper, cf.plant(rope_length), cf.design.zeta, cf.design.vtol,
                            (cf.design.rope_uncertainty, cf.design.payload_uncertainty),
                            cf.frequency_factors(), prune_tol=cf.design.prune or None)


def _mode_factors(cf: CraneFile, rope: float) -> list:
    """One single-mode shaper of the configured family per shaped mode at ``rope`` m
    (unpruned): every mode, or the lowest only, as the family's traits say."""
    fam = get_family(cf.design.shaper)
    om = np.atleast_1d(cf.plant(rope).natural_frequencies()) * np.array(cf.frequency_factors())
    om = om[:fam.shaped_count(om.size)]
    return [design(fam, float(w), cf.design.zeta, cf.design.vtol) for w in om]


def shaper_table(cf: CraneFile) -> ShaperTable:
    """The configured family tabulated over the hoisting range (unpruned, for interpolation).

    Parameters
    ----------
    cf : CraneFile

    Returns
    -------
    ShaperTable
        ``table_points`` evenly spaced rope lengths and the nominal one; a one-point table
        for a fixed rope.
    """
    if not cf.crane.hoisting:
        s = design_shaper(cf)
        return ShaperTable(np.array([cf.crane.rope_nominal]), s.times[None, :].copy(),
                           s.amplitudes[None, :].copy())
    if get_family(cf.design.shaper).needs_box:
        raise ValueError(f"design.shaper = {cf.design.shaper!r} has no fixed impulse structure to "
                         "tabulate over the hoisting range; use a family with a single-mode "
                         "form (zv, zvd, ei, ...)")
    # the nominal rope is a table point, so the table there is the nominal filter exactly
    return ShaperTable.build(lambda rope: _mode_factors(cf, rope), cf.crane.rope_min, cf.crane.rope_max,
                             cf.controller.table_points, include=[cf.crane.rope_nominal])


def rope_filter(cf: CraneFile, rope_length: float | None = None) -> DigitalFilter:
    """The drive's digital filter at a rope length.

    One rule puts impulses onto samples everywhere a drive gets a filter: each impulse of
    the (unpruned, for a hoisting range) design is split linearly between its two
    neighbouring samples, the arithmetic the generated C code applies to its rope table.

    Parameters
    ----------
    cf : CraneFile
    rope_length : float, optional
        m; default the nominal length.

    Returns
    -------
    DigitalFilter
    """
    rope = float(cf.crane.rope_nominal if rope_length is None else rope_length)
    if not cf.crane.hoisting:
        return shaper_table(cf).filter(rope, cf.controller.sample_time)
    one = ShaperTable.build(lambda r: _mode_factors(cf, r), rope, rope, 1)
    return one.filter(rope, cf.controller.sample_time)


def full_speed_move(cf: CraneFile) -> TrapezoidalMove:
    """The fastest move of the configured travel within the drive limits.

    Parameters
    ----------
    cf : CraneFile

    Returns
    -------
    TrapezoidalMove
    """
    return TrapezoidalMove.from_limits(cf.drive.travel, cf.drive.v_max, cf.drive.a_max)


def _cases(cf: CraneFile):
    """(label, rope, payload factor pairs) for the nominal and the corners of the box."""
    ru, pu = cf.design.rope_uncertainty, cf.design.payload_uncertainty
    corners = [(1.0, 1.0)] + [(1 + a * ru, 1 + b * pu) for a in (-1, 1) for b in (-1, 1)]
    if cf.plant().n_links == 1:  # nothing below the rope to stretch
        corners = [(1.0, 1.0), (1 - ru, 1.0), (1 + ru, 1.0)]
    ropes = [cf.crane.rope_min, cf.crane.rope_nominal, cf.crane.rope_max] if cf.crane.hoisting else [cf.crane.rope_nominal]
    return ropes, corners


def predictions(cf: CraneFile, window: float = 30.0) -> list:
    """Residual swing of the full-speed move around the uncertainty box (nonlinear model).

    The shaper is the one designed for the nominal lengths at each rope length.

    Parameters
    ----------
    cf : CraneFile
    window : float
        Residual window, s.

    Returns
    -------
    list of dict
        One row per (design rope, plant): lengths (m), case, unshaped and shaped residual
        (deg), at each end and the middle of a hoisting range.
    """
    move = full_speed_move(cf)
    ropes, corners = _cases(cf)
    rows = []
    fr = np.array([c[0] for c in corners])[:, None]
    fp = np.array([c[1] for c in corners])[:, None]
    unshaped = move.command()
    for rope in ropes:  # one batched run per rope: every corner, unshaped and shaped
        cmd = shape(move, design_shaper(cf, rope))
        r = simulate(cf.plant(rope).scaled(fr, fp), [unshaped, cmd], cmd.end_time + window)
        res = np.degrees(metrics.residual_swing(r, window))
        peak = np.degrees(metrics.peak_swing(r))
        for k, (f_rope, f_payload) in enumerate(corners):
            rows.append({"rope_design_m": rope, "rope_m": rope * f_rope,
                         "payload_m": None if cf.payload.sweep_length is None
                         else cf.payload.sweep_length * f_payload,
                         "case": "nominal" if (f_rope, f_payload) == (1.0, 1.0) else "box corner",
                         "unshaped_residual_deg": float(res[k, 0]),
                         "shaped_residual_deg": float(res[k, 1]), "peak_deg": float(peak[k, 1])})
    return rows


def design_summary(cf: CraneFile) -> dict:
    """Everything the design report states, as plain values.

    Parameters
    ----------
    cf : CraneFile

    Returns
    -------
    dict
        Natural frequencies, the shaper, its digital form, the move and the predictions.
    """
    s = design_shaper(cf)
    digital = rope_filter(cf)
    move = full_speed_move(cf)
    preds = predictions(cf)
    nominal = [p for p in preds if p["case"] == "nominal" and p["rope_design_m"] == cf.crane.rope_nominal]
    return {
        "name": cf.crane.name, "rope_nominal_m": cf.crane.rope_nominal, "hoisting_range_m": [cf.crane.rope_min, cf.crane.rope_max],
        "payload": cf.payload.type, "payload_length_m": cf.payload.sweep_length,
        "natural_frequencies_rad_s": np.atleast_1d(cf.plant().natural_frequencies()).tolist(),
        "shaper": s.to_dict(), "added_delay_s": s.duration,
        "digital": {"sample_time_s": cf.controller.sample_time, "delays": digital.delays.tolist(),
                    "gains": digital.gains.tolist()},
        "move": {"distance_m": move.distance, "move_time_s": move.move_time,
                 "accel_time_s": move.accel_time, "cruise_speed_m_s": move.cruise_speed},
        "predictions": preds,
        "nominal_residual_deg": nominal[0]["shaped_residual_deg"],
        "worst_residual_deg": max(p["shaped_residual_deg"] for p in preds),
        "diagonal": diagonal_move(cf) if cf.drive.travel_y else None,
        "hoisting": hoisting_during_move(cf) if cf.drive.hoist_lengths else None,
    }


def diagonal_move(cf: CraneFile, window: float = 30.0) -> dict:
    """The full-speed move in both axes at once (``[drive] travel_y``), nominal crane.

    Each axis is the fastest trapezoid of its travel within its own limits, shaped on its
    own by the designed shaper; simulated on the spatial chain.

    Parameters
    ----------
    cf : CraneFile
    window : float
        Residual window after the move, s.

    Returns
    -------
    dict
        Travels (m), move time (s), and the residual swing per axis and in total, unshaped
        and shaped (deg).
    """

    crane = as_spatial(cf.plant())
    mx = full_speed_move(cf)
    my = TrapezoidalMove.from_limits(cf.drive.travel_y, cf.drive.v_max_y, cf.drive.a_max_y)
    s = design_shaper(cf)
    out = {"travel_x_m": cf.drive.travel, "travel_y_m": cf.drive.travel_y}
    for label, (cx, cy) in (("unshaped", (mx.command(), my.command())),
                            ("shaped", (shape(mx, s), shape(my, s)))):
        end = max(cx.end_time, cy.end_time)
        r = simulate(crane, cx, end + window, command_y=cy)
        after = r.time >= end
        out[f"{label}_move_time_s"] = float(end)
        out[f"{label}_residual_x_deg"] = float(np.degrees(np.abs(r.theta3_x[after]).max()))
        out[f"{label}_residual_y_deg"] = float(np.degrees(np.abs(r.theta3_y[after]).max()))
        out[f"{label}_residual_deg"] = float(np.degrees(r.theta3[after].max()))
    return out


def hoisting_during_move(cf: CraneFile, window: float = 30.0) -> list:
    """The full-speed move while the hoist runs (``[drive] hoist_during_move``).

    The hoist moves the rope from ``hoist_start_length`` to ``hoist_end_length`` at its
    limits, starting with the travel. Compared: no shaping, the designed shaper fixed at
    the start and at the end length, and the rope-following shaper (planned).

    Parameters
    ----------
    cf : CraneFile
    window : float
        Residual window after all motion stops, s.

    Returns
    -------
    list of dict
        Per method: residual (deg), peak drive command (m/s), move time (s) and final
        position error (m).
    """

    l0, l1 = cf.drive.hoist_lengths
    hoist = HoistMove.from_limits(l0, l1, cf.drive.hoist_speed, cf.drive.hoist_accel)
    move = full_speed_move(cf)
    crane = cf.plant(l0)
    commands = {"unshaped": (move.command(), move.move_time),
                f"fixed at {l0:g} m": None, f"fixed at {l1:g} m": None}
    for name, rope in ((f"fixed at {l0:g} m", l0), (f"fixed at {l1:g} m", l1)):
        c = shape(move, design_shaper(cf, rope))
        commands[name] = (c, c.end_time)
    family = single_mode_family(cf.design.shaper).name
    f = follow_rope(crane, cf.drive.travel, cf.drive.v_max, cf.drive.a_max, hoist, family=family, zeta=cf.design.zeta,
                    vtol=cf.design.vtol)
    commands["following the rope"] = (f.command(), f.end_time)
    rows = []
    for name, (cmd, end) in commands.items():
        r = simulate(crane, cmd, max(end, hoist.end_time) + window, hoist=hoist)
        rows.append({"method": name,
                     "residual_deg": float(np.degrees(metrics.residual_swing(r, window))),
                     "peak_command_m_s": float(np.max(np.abs(r.velocity))),
                     "move_time_s": float(end),
                     "position_error_m": float(abs(r.position[-1] - cf.drive.travel))})
    return rows


def following_modes(cf: CraneFile):
    """The crane's modes over its hoisting range, for shaping that follows the rope.

    A family with a single-mode form is designed on every mode, frequencies scaled by the
    file's correction factors. A family designed over the uncertainty box (``si``,
    ``robust``) is designed for the whole crane at its nominal rope, over the file's box
    (``[design] uncertainty`` and the payload's), and follows the rope as one train
    whose phases are the first mode's: at the nominal rope it is that design exactly.

    Parameters
    ----------
    cf : CraneFile

    Returns
    -------
    FollowingModes
    """

    fam = get_family(cf.design.shaper)
    family = single_mode_family(fam)
    modes = FollowingModes.from_crane(cf.plant(), cf.crane.rope_min, cf.crane.rope_max, family.name, cf.design.zeta,
                                      cf.design.vtol)
    scaled = modes.omegas * np.array(cf.frequency_factors())[None, :]
    if fam.needs_box:
        train = design_shaper(cf)
        w1 = float(np.interp(cf.crane.rope_nominal, modes.ropes, scaled[:, 0]))
        return FollowingModes(modes.ropes, scaled[:, :1], (w1 * np.asarray(train.times))[None, :],
                              np.asarray(train.amplitudes, float)[None, :], modes.weighting)
    keep = family.shaped_count(scaled.shape[1])
    return FollowingModes(modes.ropes, scaled[:, :keep], modes.phases[:keep],
                          modes.amplitudes[:keep], modes.weighting)
