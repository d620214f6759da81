"""The paper's study: boundary, calibrate, robustness, reproduce."""
from __future__ import annotations

import json

from ..files import MAX_LOG_FILE, check_target, read_limited, transactional_dir
from ..study import paper
from ..study.feedback import run_control_study
from ..study.settings import StudyConfig
from ..study.extended import run_extended
from ..study.pipeline import (
    reproduce,
    stage_boundary,
    stage_calibration,
    stage_robustness,
)
from ._common import Parser, add_executor_flags, executor_from

__all__ = ["cmd_boundary", "cmd_calibrate", "cmd_robustness", "cmd_reproduce", "cmd_extended", "cmd_control_study",
           "register"]


def _study_config(args):
    kw = {}
    for name in ("rope_min", "rope_max", "payload_min", "payload_max", "threshold_deg",
                 "accel_fraction", "runs", "spread", "seed"):
        value = getattr(args, name, None)
        if value is not None:
            kw[name] = value
    if getattr(args, "step", None) is not None:
        kw["grid_step"] = args.step
    if getattr(args, "linear_plant", False):
        kw["plant"] = "linear"
    return StudyConfig(**kw)


def _factors_from(path):
    try:

        data = json.loads(read_limited(path, MAX_LOG_FILE, "calibration file").decode("utf-8"))
        return float(data["a2"]), float(data["a1"])  # (low, high) in the paper's names
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise ValueError(f"--calibration {path!r} is not a readable calibration.json "
                         f"({type(err).__name__}: {err})") from None


def _run_stage(args, work):
    cfg = _study_config(args)
    check_target(args.out, args.force)  # before any worker starts
    with executor_from(args) as ex, transactional_dir(args.out, args.force) as tmp:
        headline = work(cfg, tmp, ex)
    print(headline)
    print(f"written to {args.out}/")
    return 0


def cmd_boundary(args) -> int:
    def work(cfg, tmp, ex):
        result, fit = stage_boundary(cfg, tmp, args.quiet, ex)
        c = ", ".join(f"{k} = {v:.5g}" for k, v in fit.curve().items())
        return (f"valid configurations: {result.valid_count} of {result.valid.size} "
                f"(paper: {paper.VALID_COUNT})\nfitted boundary, lp = level + amp1 exp(-(l - l_ref)/tau1)"
                f" + amp2 exp(-(l - l_ref)/tau2): {c} (m)")
    return _run_stage(args, work)


def cmd_calibrate(args) -> int:
    def work(cfg, tmp, ex):
        s = stage_calibration(cfg, tmp, quiet=args.quiet, executor=ex).summary()
        means = ", ".join(f"{k} = {s[k]:.5g}" for k in ("a1", "a2", "phi1", "phi2", "b0", "b1", "b2"))
        return (f"{s['configurations']} configurations; means: {means}\n"
                f"mean RMSE improvement: {s['rmse_improvement_pct']:.2f} % "
                f"(paper: {paper.CALIBRATION_MEANS['rmse_improvement_pct']:g} %)")
    return _run_stage(args, work)


def cmd_robustness(args) -> int:
    factors = _factors_from(args.calibration) if args.calibration else None

    def work(cfg, tmp, ex):
        f = factors
        if f is None:
            f = stage_calibration(cfg, tmp, quiet=args.quiet, executor=ex).frequency_factors()
        rob = stage_robustness(cfg, tmp, f, quiet=args.quiet, executor=ex)
        lines = [f"{cfg.runs} runs per condition, +-{100 * cfg.spread:g} % on l and lp, seed {cfg.seed}"]
        for z in cfg.design_zetas:
            best = rob.best(z)
            lines.append(f"best method per condition (design zeta {z:g}): " + ", ".join(
                f"C{k} {v[0]}" for k, v in best.items()))
        return "\n".join(lines)
    return _run_stage(args, work)


def cmd_reproduce(args) -> int:
    def work(cfg, tmp, ex):
        h = reproduce(cfg, tmp, args.quiet, ex)
        pm = paper.CALIBRATION_MEANS
        lines = [f"valid configurations: {h['valid_count']} (paper {paper.VALID_COUNT})",
                 f"calibrated mean factors: a1 (high mode) = {h['calibration']['a1']:.5f}, "
                 f"a2 (low mode) = {h['calibration']['a2']:.5f} (paper {pm['a1']:g}, {pm['a2']:g})"]
        for z, av in h["averages"].items():
            lines.append(f"mean suppression over {paper.KEPT_CONDITIONS} kept conditions, "
                         f"design zeta {z:g}: " + ", ".join(
                f"{m} {av[m]['kept']:.1f} %" for m in ("zvd", "dual-zvd", "corrected-dual-zvd")))
        lines.append(f"report: {args.out}/index.html")
        return "\n".join(lines)
    return _run_stage(args, work)


def cmd_extended(args) -> int:
    check_target(args.out, args.force)
    with transactional_dir(args.out, args.force) as tmp:
        h = run_extended(tmp, args.quiet)
    print(f"extended study in {sum(h['seconds'].values()):.0f} s: "
          + ", ".join(f"{k} {v:.0f} s" for k, v in h["seconds"].items()))
    print(f"rope-following shaper, worst hoisting case: {h['following_worst_pct']:.2f} % of the "
          "unshaped residual")
    print(f"report: {args.out}/index.html")
    return 0


def cmd_control_study(args) -> int:
    check_target(args.out, args.force)
    with transactional_dir(args.out, args.force) as tmp:
        h = run_control_study(tmp, args.quiet, args.quick)
    print(f"control study in {sum(h['seconds'].values()):.0f} s: full-speed move, worst cycle time "
          f"to +-50 mm {h['cycle_time_s']:.2f} s with feedback; 2 kN gust after the move, worst "
          f"settling " + ("not within the run" if h["gust_settling_s"] is None
                          else f"{h['gust_settling_s']:.2f} s") + " after its end")
    print(f"report: {args.out}/index.html")
    return 0


def _study_parser(sub, name, help_, func, default_out, grid=True, mc=False, motion=False):
    p = sub.add_parser(name, help=help_)
    p.add_argument("--out", default=default_out, metavar="DIR",
                   help=f"output directory (default {default_out})")
    p.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    add_executor_flags(p)
    if grid:
        p.add_argument("--rope-min", type=float, help="grid: smallest rope length, m (default 1)")
        p.add_argument("--rope-max", type=float, help="grid: largest rope length, m (default 35)")
        p.add_argument("--payload-min", type=float, help="grid: smallest payload, m (default 0.5)")
        p.add_argument("--payload-max", type=float, help="grid: largest payload, m (default 20)")
        p.add_argument("--step", type=float, help="grid step, m (default 0.5)")
        p.add_argument("--threshold-deg", type=float, help="validity threshold, deg (default: the paper's)")
    if motion:
        p.add_argument("--accel-fraction", type=float,
                       help="trapezoid ramp time as a fraction of the move time (default 0.2)")
        p.add_argument("--linear-plant", action="store_true",
                       help="simulate the linear model instead of the nonlinear one")
    if mc:
        p.add_argument("--runs", type=int, help="Monte Carlo runs per condition (default 50)")
        p.add_argument("--spread", type=float, help="uniform error on l and lp (default 0.1)")
        p.add_argument("--seed", type=int, help="random seed (default 2026)")
    p.set_defaults(func=func)
    return p


def register(sub):
    _study_parser(sub, "boundary", "applicability boundary of the small-angle model",
                  cmd_boundary, "antisway-boundary")
    _study_parser(sub, "calibrate", "fit the data-driven correction on every valid configuration",
                  cmd_calibrate, "antisway-calibration")
    p = _study_parser(sub, "robustness", "Monte Carlo robustness of every method",
                      cmd_robustness, "antisway-robustness", mc=True, motion=True)
    p.add_argument("--calibration", metavar="FILE",
                   help="calibration.json from a calibrate run (default: calibrate first)")
    _study_parser(sub, "reproduce", "run the paper's whole study and write the report",
                  cmd_reproduce, "antisway-report", mc=True, motion=True)

    p = sub.add_parser("study", help="studies beyond the paper")
    studies = p.add_subparsers(dest="study", required=True, parser_class=Parser)
    e = studies.add_parser("extended", help="model error, hoisting, diagonal moves and wind")
    e.add_argument("--out", default="antisway-extended", metavar="DIR",
                   help="output directory (default antisway-extended)")
    e.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    e.add_argument("--quiet", action="store_true", help="no progress bar")
    e.set_defaults(func=cmd_extended)
    c = studies.add_parser("control", help="feedforward, feedback and both on the example gantry")
    c.add_argument("--out", default="antisway-control", metavar="DIR",
                   help="output directory (default antisway-control)")
    c.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    c.add_argument("--quick", action="store_true", help="fewer cases (a smoke run)")
    c.set_defaults(func=cmd_control_study)
