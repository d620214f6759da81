"""What coupling costs the per-axis design: both axes on the spatial chain against each
axis alone on the planar chain.

The drive's controller of each axis is designed on the planar (uncoupled) model. Here the
two-axis controller runs the example gantry with a bridge (8 m at 0.6 m/s and 0.2 m/s^2)
on the spherical chain, with the file's camera and law, and each axis's set-points are
then replayed on the planar chain:

* full-speed diagonal moves, at the nominal crane and the uncertainty box's corners;
* the diagonal while hoisting 18 -> 4 m;
* a move along x, and one along y started 10 s into it (the swing in two planes at once);
* a 1.5 kN gust along x while the bridge moves along y (across the move).

For each axis it prints the load's largest offset from under the trolley during the run
(the swing) and over its last 10 s (the residual), the residual of the same set-points
replayed on the planar chain, and the largest difference of the load's offset between the
two at any sample (the coupling: the same commands, so nothing else differs).

Run: ``python benchmarks/bench_two_axes.py``.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from antisway.control.from_file import gust_wind, two_axis_design_of
from antisway.control.two_axes_coupling import coupling_run
from antisway.cranefile.reader import parse

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "gantry-hoisting.toml"
BRIDGE = "travel_y = 8.0\nv_max_y = 0.6\na_max_y = 0.2\n"
SAMPLES = 6000  # 60 s


def case(d, name, plant, start, targets, commands, rope_error=1.0, wind_x=None):
    """Both axes on the spatial chain, then each axis's set-points replayed on the planar
    chain: the same commands, so the difference is the coupling alone."""
    t0 = time.perf_counter()
    got = coupling_run(d, plant, start, targets, commands, SAMPLES, wind=wind_x,
                       rope_error=rope_error)
    cells = [f"{1000 * a.swing:6.0f} {1000 * a.residual:7.1f} {1000 * a.planar_residual:7.1f} "
             f"{1000 * a.coupling:8.1f}" for a in got.axes]
    print(f"{name:<46} " + "  ".join(cells) + f"  ({time.perf_counter() - t0:.0f} s)")


def _to(x, y, rope_to, switch=None):
    """Commands: the target (x, y) and the hoist's; ``switch = (t, y2)``: y2 from t s."""
    def commands(k, t):
        yy = switch[1] if switch is not None and t >= switch[0] else y
        return {"target_x": x, "target_y": yy, "hoist_target": rope_to}
    return commands


def main() -> int:
    text = EXAMPLE.read_text().replace("travel = ", BRIDGE + "travel = ", 1)
    cf = parse(text)
    d = two_axis_design_of(cf)
    print(f"{cf.crane.name}: both axes ({d.trolley.law.upper()}, {d.trolley.design.sensors.sway.kind} "
          f"camera) on the spatial chain against each axis alone on the planar chain")
    print(f"{'':<46} {'x: swing, residual, planar, coupling (mm)':>37}  "
          f"{'y: swing, residual, planar, coupling (mm)':>37}")
    ru, pu = cf.design.rope_uncertainty, cf.design.payload_uncertainty
    for fr, fp in ((1.0, 1.0), (1 - ru, 1 - pu), (1 - ru, 1 + pu), (1 + ru, 1 - pu), (1 + ru, 1 + pu)):
        plant = cf.plant(11.0).scaled(fr, fp)
        case(d, f"diagonal (25, 7) m, rope x{fr:.2f}, payload x{fp:.2f}", plant, (0.0, 0.0),
             (25.0, 7.0), _to(25.0, 7.0, 11.0), rope_error=fr)
    case(d, "diagonal (25, 7) m hoisting 18 -> 4 m", cf.plant(18.0), (0.0, 0.0),
         (25.0, 7.0), _to(25.0, 7.0, 4.0))
    case(d, "x to 25 m, then y to 7 m at 10 s (two planes)", cf.plant(11.0), (0.0, 0.0),
         (25.0, 7.0), _to(25.0, 0.0, 11.0, switch=(10.0, 7.0)))
    case(d, "bridge 0 -> 7 m, a 1.5 kN gust along x at 5 s", cf.plant(11.0), (10.0, 0.0),
         (10.0, 7.0), _to(10.0, 7.0, 11.0), wind_x=gust_wind(1500.0, 5.0, 2.0, 3.0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
