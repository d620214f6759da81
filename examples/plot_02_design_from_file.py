"""
Design a crane from its file and read the report
================================================

``examples/gantry-hoisting.toml`` describes a shipyard gantry: 4 to 18 m of rope, a 3 m
slender load, 12 m of travel at 1 m/s and 0.4 m/s^2. ``antisway design`` designs its shaper
on both modes and predicts the residual swing of a full-speed move on the nonlinear model,
for the nominal crane and every corner of the uncertainty box; the same from Python:
"""
from pathlib import Path

import numpy as np

from antisway.cranefile.reader import load
from antisway.cranefile.design import design_summary
from antisway.plotting import sensitivity_figure

here = Path(__file__).parent if "__file__" in globals() else Path(".")  # the gallery runs in examples/
cf = load(here / "gantry-hoisting.toml")
summary = design_summary(cf)
s = summary["shaper"]
print(f"{cf.crane.name}: {s['name']} with {len(s['times_s'])} impulses, "
      f"adds {summary['added_delay_s']:.2f} s")
print(f"natural frequencies at {cf.crane.rope_nominal:g} m: "
      + ", ".join(f"{w:.4f}" for w in summary["natural_frequencies_rad_s"]) + " rad/s")
print(f"{'design rope':>11} {'rope':>6} {'payload':>7} {'case':>10} {'unshaped':>9} {'shaped':>8}")
for p in summary["predictions"]:
    print(f"{p['rope_design_m']:>11.1f} {p['rope_m']:>6.2f} {p['payload_m']:>7.2f} {p['case']:>10} "
          f"{p['unshaped_residual_deg']:>8.3f}° {p['shaped_residual_deg']:>7.4f}°")

# %%
# The shaper's sensitivity over the frequencies the uncertainty box reaches.
from antisway.cranefile.design import design_shaper  # noqa: E402

crane = cf.plant()
fig = sensitivity_figure(design_shaper(cf), np.atleast_1d(crane.natural_frequencies()),
                         cf.design.zeta, cf.design.vtol)
