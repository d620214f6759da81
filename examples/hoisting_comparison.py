"""Shaping while hoisting on the example gantry: every hoisting case, every method.

The gantry of ``gantry-hoisting.toml`` (rope 4-18 m, a 3 m slender load, 12 m of travel at
1 m/s and 0.4 m/s^2, the hoist at 0.5 m/s and 0.25 m/s^2) hauls in and pays out over its
whole range, the hoist starting 5 s before the travel, 5 s into it, or when it ends. Each
case is simulated on the nonlinear chain with: no shaping; ZVD on both modes fixed at the
start, end and mean rope length; the triangle smoother at the lowest frequency; the rope
table handed over while hoisting (today's StreamingShaper.set_shaper); and the
rope-following shaper, planned and measured.

    python examples/hoisting_comparison.py
"""
from antisway.cranefile.reader import load
from antisway.study.hoisting import hoisting_comparison

cf = load(__file__.rsplit("/", 1)[0] + "/gantry-hoisting.toml")
drive = cf.drive
rows = hoisting_comparison(cf.plant(), cf.crane.rope_min, cf.crane.rope_max, drive.travel,
                           drive.v_max, drive.a_max, drive.hoist_speed, drive.hoist_accel)
case = None
for r in rows:
    if r.case != case:
        case = r.case
        print(f"\n{case}\n  {'method':<20} {'residual deg':>12} {'% unshaped':>10} "
              f"{'peak m/s':>18} {'move s':>7} {'pos err m':>9}")
    print(f"  {r.method:<20} {r.residual_deg:12.4f} {r.residual_pct:10.2f} "
          f"{r.peak_command_m_s:18.15f} {r.move_time_s:7.2f} {r.position_error_m:9.1e}")
