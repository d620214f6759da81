"""
A sweep read back with pandas
=============================

``antisway sweep`` runs every combination of a crane file's ``[sweep]`` section (rope,
load, hook block, travel, speed, shaper family, model error) on the nonlinear chain and
writes one row per point to Parquet. Here a small fleet study, read back with pandas: the
worst residual of each shaper over rope length, with a +-10 % length error.
"""
import os
import tempfile
from pathlib import Path

import pandas as pd

from antisway.plotting import pyplot
from antisway.cranefile.sweep import parse_spec, run_sweep

quick = bool(os.environ.get("ANTISWAY_DOCS_QUICK"))
ropes = "[4.0, 10.0, 16.0]" if quick else "{ min = 4.0, max = 18.0, count = 8 }"
spec = parse_spec(f"""
[crane]
rope_length = {{ min = 4.0, max = 18.0 }}
[payload]
type = "slender"
length = 3.0
mass = 2000.0
[hook]
mass = 300.0
[drive]
v_max = 1.0
a_max = 0.4
travel = 12.0
[controller]
sample_time = 0.01
[sweep]
rope = {ropes}
shaper = ["none", "zv", "zvd", "ei", "triangle-smoother"]
spread = 0.1
samples = 4
chunk = 8
""")
with tempfile.TemporaryDirectory() as tmp:
    summary = run_sweep(spec, Path(tmp) / "fleet")
    df = pd.read_parquet(Path(tmp) / "fleet" / "sweep.parquet")
print(f"{summary['points']} points in {summary['chunks']} chunks")
table = df.pivot(index="rope_m", columns="shaper", values="residual_max_deg")
print(table.round(4).to_string())
plt = pyplot()
fig, ax = plt.subplots(figsize=(8, 4))
for shaper in table.columns:
    ax.semilogy(table.index, table[shaper], "o-", ms=3, label=shaper)
ax.set_xlabel("rope length (m)")
ax.set_ylabel("worst residual over 4 cranes with +-10 % (deg)")
ax.grid(alpha=0.3)
_ = ax.legend(fontsize=8)
fig.tight_layout()
