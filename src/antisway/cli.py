"""The ``antisway`` command: parses, calls the library, prints. No physics here."""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from . import __version__
from .plants import PointMassCrane, SlenderPayloadCrane


class UsageError(Exception):
    """A bad command line: reported as one line on stderr with exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def _crane(args) -> PointMassCrane | SlenderPayloadCrane:
    if getattr(args, "payload", None) is None:
        return PointMassCrane(args.rope, g=args.g)
    return SlenderPayloadCrane(args.rope, args.payload, g=args.g)


def _add_crane_args(p, payload_help="payload (rigid rod) length lp in m; omit for a point mass"):
    p.add_argument("--rope", type=float, required=True, help="rope length l in m")
    p.add_argument("--payload", type=float, default=None, help=payload_help)
    p.add_argument("--g", type=float, default=9.81, help="gravity in m/s^2 (default 9.81)")


# --- modes --------------------------------------------------------------------------

def modes_report(crane) -> dict:
    """Frequencies, periods and mode shapes of one crane as plain values."""
    om = crane.natural_frequencies()
    V = crane.mode_shapes()
    slender = isinstance(crane, SlenderPayloadCrane)
    out = {
        "model": "slender" if slender else "point-mass",
        "rope_length_m": float(crane.rope_length),
        "g_m_s2": crane.g,
        "modes": [],
    }
    if slender:
        out["payload_length_m"] = float(crane.payload_length)
    for k in range(om.shape[-1]):
        mode = {
            "mode": k + 1,
            "omega_rad_s": float(om[k]),
            "frequency_hz": float(om[k] / (2 * np.pi)),
            "period_s": float(2 * np.pi / om[k]),
            "shape": {"theta1": float(V[0, k])},
        }
        if slender:
            mode["shape"]["theta2"] = float(V[1, k])
            mode["paper_name"] = "omega2" if k == 0 else "omega1"
        out["modes"].append(mode)
    return out


def _print_modes(rep: dict) -> None:
    if rep["model"] == "slender":
        print(f"Slender payload crane: rope l = {rep['rope_length_m']:g} m, "
              f"payload lp = {rep['payload_length_m']:g} m, g = {rep['g_m_s2']:g} m/s^2")
        print(f"{'mode':>4}  {'omega (rad/s)':>13}  {'f (Hz)':>8}  {'period (s)':>10}  "
              f"{'shape th1 : th2':>16}  paper")
        for m in rep["modes"]:
            print(f"{m['mode']:>4}  {m['omega_rad_s']:>13.5f}  {m['frequency_hz']:>8.5f}  "
                  f"{m['period_s']:>10.5f}  {'1 : ' + format(m['shape']['theta2'], '+.5f'):>16}"
                  f"  {m['paper_name']}")
        print("mode 1 = lower frequency (rod swings with the rope); the paper calls it omega2.")
    else:
        print(f"Point-mass crane: rope l = {rep['rope_length_m']:g} m, g = {rep['g_m_s2']:g} m/s^2")
        m = rep["modes"][0]
        print(f"omega = {m['omega_rad_s']:.5f} rad/s, f = {m['frequency_hz']:.5f} Hz, "
              f"period = {m['period_s']:.5f} s")


def cmd_modes(args) -> int:
    rep = modes_report(_crane(args))
    if args.json:
        print(json.dumps(rep, indent=2))
    else:
        _print_modes(rep)
    return 0


# --- shaper -------------------------------------------------------------------------

def design_from_args(family: str, omegas, zeta: float, vtol: float, prune: float):
    """The shaper the ``shaper`` command describes (registry family, or ``si`` on a band)."""
    from . import shapers

    if family == "si":
        if len(omegas) != 2:
            raise UsageError("antisway shaper: si needs exactly two --omega values (band edges)")
        return shapers.si(min(omegas), max(omegas), vtol, zeta)
    shapers.get_family(family)
    if len(omegas) == 1:
        return shapers.design(family, omegas[0], zeta, vtol)
    return shapers.multimode(family, omegas, zeta, vtol, prune_tol=prune or None)


def cmd_shaper(args) -> int:
    omegas = [2 * np.pi * w for w in args.omega] if args.hz else list(args.omega)
    s = design_from_args(args.family, omegas, args.zeta, args.vtol, args.prune)
    residuals = [float(s.residual_vibration(w, args.zeta)) for w in omegas]
    if args.plot:
        from .study.figures import save, sensitivity_figure

        save(sensitivity_figure(s, omegas, args.zeta, args.vtol if args.family.startswith(
            ("ei", "si")) else None), args.plot)
    if args.json:
        rep = s.to_dict()
        rep["residual_at_design"] = residuals
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{s.name} shaper: {len(s)} impulses, duration {s.duration:.6f} s, zeta = {args.zeta:g}")
    print(s.table())
    for w, v in zip(omegas, residuals):
        print(f"residual at {w:.5f} rad/s ({w / (2 * np.pi):.5f} Hz): {100 * v:.4g} %")
    if args.plot:
        print(f"sensitivity curve written to {args.plot}")
    return 0


def _register_shaper(sub):
    from .shapers import FAMILIES

    p = sub.add_parser("shaper", help="design an input shaper and print its impulses")
    p.add_argument("family", choices=list(FAMILIES) + ["si"], metavar="FAMILY",
                   help="one of: " + ", ".join(list(FAMILIES) + ["si"]))
    p.add_argument("--omega", type=float, action="append", required=True,
                   help="mode frequency (rad/s; Hz with --hz); repeat for a multi-mode shaper, "
                        "or give the band edges for si")
    p.add_argument("--hz", action="store_true", help="--omega values are in Hz")
    p.add_argument("--zeta", type=float, default=0.0, help="design damping ratio (default 0)")
    p.add_argument("--vtol", type=float, default=0.05, help="residual tolerance (default 0.05)")
    p.add_argument("--prune", type=float, default=1e-3,
                   help="multi-mode: drop impulses below this and renormalise (0 keeps all)")
    p.add_argument("--plot", metavar="FILE.png", help="write the sensitivity curve")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_shaper)


# --- simulate -----------------------------------------------------------------------

def simulate_report(crane, move, shaper_name=None, zeta=0.0, vtol=0.05, model="nonlinear",
                    window=30.0, settle_deg=0.5):
    """Shape ``move`` for every mode of ``crane``, simulate it and measure the swing."""
    from . import metrics, shapers
    from .motion import shape
    from .simulate import simulate

    if shaper_name in (None, "none"):
        shaper = shapers.Shaper.unit()
    else:
        shaper = shapers.multimode(shaper_name, crane.natural_frequencies(), zeta, vtol)
    cmd = shape(move, shaper)
    r = simulate(crane, cmd, cmd.end_time + window, model=model)
    rep = {
        "model": model,
        "shaper": shaper.name, "shaper_zeta": zeta, "impulses": len(shaper),
        "distance_m": move.distance, "move_time_s": cmd.end_time,
        "unshaped_move_time_s": move.move_time, "accel_time_s": move.accel_time,
        "peak_swing_deg": float(np.degrees(metrics.peak_swing(r))),
        "residual_swing_deg": float(np.degrees(metrics.residual_swing(r, window))),
        "residual_window_s": window,
        "settling_time_s": float(metrics.settling_time(r, np.radians(settle_deg))),
        "settle_threshold_deg": settle_deg,
    }
    return rep, r


def cmd_simulate(args) -> int:
    from .motion import TrapezoidalMove

    crane = _crane(args)
    accel_time = args.accel_time if args.accel_time is not None else args.move_time / 5
    move = TrapezoidalMove(args.distance, args.move_time, accel_time)
    rep, r = simulate_report(crane, move, args.shaper, args.zeta, args.vtol,
                             "linear" if args.linear else "nonlinear", args.window, args.settle_deg)
    if args.plot:
        r.plot(args.plot, title=f"{crane.describe()}; shaper {rep['shaper']}")
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{crane.describe()}; {args.distance:g} m in {args.move_time:g} s "
          f"(ramps {accel_time:g} s); {rep['model']} model")
    print(f"shaper: {rep['shaper']} ({rep['impulses']} impulses, design zeta {args.zeta:g})")
    print(f"move time:       {rep['move_time_s']:.3f} s "
          f"(+{rep['move_time_s'] - rep['unshaped_move_time_s']:.3f} s for shaping)")
    print(f"peak swing:      {rep['peak_swing_deg']:.4f} deg")
    print(f"residual swing:  {rep['residual_swing_deg']:.4f} deg "
          f"(max |theta3| over {args.window:g} s after the command ends)")
    print(f"settling time:   {rep['settling_time_s']:.2f} s (until |theta3| < {args.settle_deg:g} deg)")
    if args.plot:
        print(f"figure written to {args.plot}")
    return 0


def _register_simulate(sub):
    from .shapers import FAMILIES

    p = sub.add_parser("simulate", help="simulate a (shaped) trapezoidal move and measure the swing")
    _add_crane_args(p)
    p.add_argument("--distance", type=float, required=True, help="travel distance in m")
    p.add_argument("--move-time", type=float, required=True, help="unshaped move time in s")
    p.add_argument("--accel-time", type=float, default=None,
                   help="ramp time in s (default move-time / 5)")
    p.add_argument("--shaper", choices=["none"] + list(FAMILIES), default="none",
                   help="shaper family, designed on every mode of the crane (default none)")
    p.add_argument("--zeta", type=float, default=0.0, help="design damping ratio (default 0)")
    p.add_argument("--vtol", type=float, default=0.05, help="EI-family tolerance (default 0.05)")
    p.add_argument("--linear", action="store_true", help="use the (exact) linear model")
    p.add_argument("--window", type=float, default=30.0, help="residual window in s (default 30)")
    p.add_argument("--settle-deg", type=float, default=0.5,
                   help="settling threshold in deg (default 0.5)")
    p.add_argument("--plot", metavar="FILE.png", help="draw theta3 and trolley velocity")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_simulate)


# --- the paper's study ---------------------------------------------------------------

def _study_config(args):
    from .study.config import StudyConfig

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
        data = json.loads(open(path).read())
        return float(data["a2"]), float(data["a1"])  # (low, high) in the paper's names
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise ValueError(f"--calibration {path!r} is not a readable calibration.json "
                         f"({type(err).__name__}: {err})") from None


def _run_stage(args, work):
    from .study.output import transactional_dir

    cfg = _study_config(args)
    with transactional_dir(args.out, args.force) as tmp:
        headline = work(cfg, tmp)
    print(headline)
    print(f"written to {args.out}/")
    return 0


def cmd_boundary(args) -> int:
    from .study.pipeline import stage_boundary

    def work(cfg, tmp):
        result, fit = stage_boundary(cfg, tmp, args.quiet)
        c = ", ".join(f"{k} = {v:.5g}" for k, v in fit.constants().items())
        return (f"valid configurations: {result.valid_count} of {result.valid.size} "
                f"(paper: 2657)\nfitted boundary: {c}")
    return _run_stage(args, work)


def cmd_calibrate(args) -> int:
    from .study.pipeline import stage_calibration

    def work(cfg, tmp):
        s = stage_calibration(cfg, tmp, quiet=args.quiet).summary()
        means = ", ".join(f"{k} = {s[k]:.5g}" for k in ("a1", "a2", "phi1", "phi2", "b0", "b1", "b2"))
        return (f"{s['configurations']} configurations; means: {means}\n"
                f"mean RMSE improvement: {s['rmse_improvement_pct']:.2f} % (paper: 51.6 %)")
    return _run_stage(args, work)


def cmd_robustness(args) -> int:
    from .study.pipeline import stage_calibration, stage_robustness

    factors = _factors_from(args.calibration) if args.calibration else None

    def work(cfg, tmp):
        f = factors
        if f is None:
            f = stage_calibration(cfg, tmp, quiet=args.quiet).frequency_factors()
        rob = stage_robustness(cfg, tmp, f, quiet=args.quiet)
        lines = [f"{cfg.runs} runs per condition, +-{100 * cfg.spread:g} % on l and lp, seed {cfg.seed}"]
        for z in cfg.design_zetas:
            best = rob.best(z)
            lines.append(f"best method per condition (design zeta {z:g}): " + ", ".join(
                f"C{k} {v[0]}" for k, v in best.items()))
        return "\n".join(lines)
    return _run_stage(args, work)


def cmd_reproduce(args) -> int:
    from .study.pipeline import reproduce

    def work(cfg, tmp):
        h = reproduce(cfg, tmp, args.quiet)
        lines = [f"valid configurations: {h['valid_count']} (paper 2657)",
                 f"calibrated mean factors: a1 (high mode) = {h['calibration']['a1']:.5f}, "
                 f"a2 (low mode) = {h['calibration']['a2']:.5f} (paper 1.1309, 0.9581)"]
        for z, av in h["averages"].items():
            lines.append(f"mean suppression over 7 kept conditions, design zeta {z:g}: " + ", ".join(
                f"{m} {av[m]['kept']:.1f} %" for m in ("zvd", "dual-zvd", "corrected-dual-zvd")))
        lines.append(f"report: {args.out}/index.html")
        return "\n".join(lines)
    return _run_stage(args, work)


def _study_parser(sub, name, help_, func, default_out, grid=True, mc=False, motion=False):
    p = sub.add_parser(name, help=help_)
    p.add_argument("--out", default=default_out, metavar="DIR",
                   help=f"output directory (default {default_out})")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    if grid:
        p.add_argument("--rope-min", type=float, help="grid: smallest rope length, m (default 1)")
        p.add_argument("--rope-max", type=float, help="grid: largest rope length, m (default 35)")
        p.add_argument("--payload-min", type=float, help="grid: smallest payload, m (default 0.5)")
        p.add_argument("--payload-max", type=float, help="grid: largest payload, m (default 20)")
        p.add_argument("--step", type=float, help="grid step, m (default 0.5)")
        p.add_argument("--threshold-deg", type=float, help="validity threshold, deg (default 10)")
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


def _register_study(sub):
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


# --- from design to the controller ------------------------------------------------------

def cmd_design(args) -> int:
    from .config import load
    from .design import design_summary
    from .study.design_report import write_design_report
    from .study.output import check_target, transactional_dir

    cf = load(args.config)
    if args.out:
        check_target(args.out, args.force)  # before the work, not after
    summary = design_summary(cf)
    if args.out:
        with transactional_dir(args.out, args.force) as tmp:
            write_design_report(cf, summary, tmp)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    sh = summary["shaper"]
    print(f"{cf.name or args.config}: {sh['name']} shaper, {len(sh['times_s'])} impulses, "
          f"added delay {summary['added_delay_s']:.3f} s, {len(summary['digital']['delays'])} taps "
          f"at {cf.sample_time:g} s")
    print(f"predicted residual swing of the full-speed move: nominal "
          f"{summary['nominal_residual_deg']:.4f} deg, worst case {summary['worst_residual_deg']:.4f} deg")
    if args.out:
        print(f"design report: {args.out}/design.md")
    return 0


def cmd_export(args) -> int:
    from .config import load
    from .export_c import export_c
    from .study.output import transactional_dir

    cf = load(args.config)
    with transactional_dir(args.out, args.force) as tmp:
        facts = export_c(cf, tmp)
    print(f"wrote {', '.join(facts['files'])} to {args.out}/ ({facts['taps']} taps, "
          f"{facts['table_points']}-point rope table, history {facts['history']} samples)")
    return 0


def cmd_identify(args) -> int:
    from .identify import LogError, correction_factors, identify, read_log

    cols = tuple(c.strip() for c in args.columns.split(",")) if args.columns else None
    if cols is not None and len(cols) != 2:
        raise UsageError("antisway identify: --columns takes two names: time,angle")
    try:
        text = open(args.log, encoding="utf-8").read()
    except (OSError, UnicodeDecodeError) as err:
        raise LogError(f"cannot read log {args.log!r}: {err}") from None
    t, th, gaps = read_log(text, cols)
    ident = identify(t, th, args.modes)
    crane = None
    if args.config:
        from .config import load

        cf = load(args.config)
        if cf.hoisting and args.rope is None:
            raise UsageError("antisway identify: the crane file has a hoisting range; give the rope "
                             "length of the log with --rope")
        crane = cf.crane(args.rope)
    elif args.rope is not None:
        crane = _crane(args)
    rep = {"samples": ident.samples, "nan_dropped": gaps, "span_s": float(t[-1] - t[0]),
           "omegas_rad_s": ident.omegas.tolist(), "zetas": ident.zetas.tolist(),
           "amplitudes_rad": ident.amplitudes.tolist(), "fit_rmse_rad": ident.rmse}
    if crane is not None:
        rep["model_omegas_rad_s"] = np.atleast_1d(crane.natural_frequencies()).tolist()
        rep["correction"] = correction_factors(ident, crane)
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{ident.samples} samples over {rep['span_s']:.2f} s ({gaps} NaN samples dropped); "
          f"fit RMSE {np.degrees(ident.rmse):.4f} deg")
    for k, (w, z) in enumerate(zip(ident.omegas, ident.zetas), 1):
        print(f"mode {k}: omega {w:.5f} rad/s ({w / (2 * np.pi):.5f} Hz), zeta {z:.4f}")
    if crane is not None:
        print("model: " + ", ".join(f"{w:.5f}" for w in rep["model_omegas_rad_s"]) + " rad/s")
        print("[correction]  # measured / model frequency, for the crane file")
        for key, v in rep["correction"].items():
            print(f"{key} = {v:.5f}  # {'higher' if key == 'a1' else 'lowest'} mode")
    return 0


def _register_controller(sub):
    p = sub.add_parser("design", help="design the shaper of a crane file and report on it")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", help="write the design report here")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.add_argument("--json", action="store_true", help="print the design as JSON")
    p.set_defaults(func=cmd_design)
    p = sub.add_parser("export", help="generate controller code for a crane file")
    p.add_argument("language", choices=["c"], help="target language (c: dependency-free C99)")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.set_defaults(func=cmd_export)
    p = sub.add_parser("identify", help="frequencies and damping of the swing from an angle log")
    p.add_argument("log", metavar="LOG.csv", help="CSV with a header: time (s) and angle (rad, or "
                                                  "a column name ending in _deg)")
    p.add_argument("--columns", help="time and angle column names, e.g. t,theta (default: first two)")
    p.add_argument("--modes", type=int, default=2, help="number of modes to fit (default 2)")
    p.add_argument("--config", metavar="CONFIG.toml", help="crane file for the correction factors")
    p.add_argument("--rope", type=float, help="rope length in m (instead of, or with, --config)")
    p.add_argument("--payload", type=float, help="payload length in m (with --rope)")
    p.add_argument("--g", type=float, default=9.81, help=argparse.SUPPRESS)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_identify)


# --- entry point ----------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="antisway", description="Feedforward anti-sway control for bridge cranes.")
    parser.add_argument("--version", action="version", version=f"antisway {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("modes", help="natural frequencies and mode shapes of a crane")
    _add_crane_args(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=cmd_modes)

    for register in _EXTRA_COMMANDS:
        register(sub)
    return parser


#: Functions ``register(subparsers)`` adding further sub-commands (one line per command).
_EXTRA_COMMANDS: list = [_register_shaper, _register_simulate, _register_study,
                         _register_controller]


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return args.func(args)
    except (UsageError, ValueError) as err:
        msg = str(err).splitlines()[0] if str(err) else type(err).__name__
        if not msg.startswith("antisway"):
            msg = f"antisway: error: {msg}"
        print(msg, file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("antisway: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and closed early
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
