"""
Shaper families and their sensitivity
=====================================

Every family of ``antisway.shapers.FAMILIES`` designed for one mode at 1 rad/s, and how
much residual swing it leaves when the real frequency is off: the sensitivity curve. The
wider a curve's valley, the more robust the shaper; the longer the shaper, the more time
it adds to a move.
"""
import numpy as np

from antisway.plotting import pyplot
from antisway.shapers import FAMILIES, design

plt = pyplot()
w = np.linspace(0.3, 2.0, 800)
fig, ax = plt.subplots(figsize=(8, 4.5))
for name, fam in FAMILIES.items():
    if fam.needs_box:  # robust and SI are designed over a crane's box: see the design example
        continue
    s = design(name, 1.0, 0.0, 0.05)
    ax.plot(w, 100 * s.sensitivity(w), lw=1.2, label=f"{name} ({s.duration:.2f} s)")
    print(f"{name:<18} {len(s):>2} impulses, {s.duration:6.3f} s: {fam.summary}")
ax.axhline(5, color="0.4", ls="--", lw=0.8)
ax.set_xlabel("real frequency / design frequency")
ax.set_ylabel("residual swing (% of unshaped)")
ax.set_ylim(0, 100)
ax.grid(alpha=0.3)
ax.legend(fontsize=7, ncol=2)
ax.set_title("Sensitivity of each family, designed at 1 rad/s (duration in brackets)")
