"""
From a crane file to a PLC function block
=========================================

``antisway export st`` writes the runtime controller as IEC 61131-3 Structured Text: the
function block ``FB_AntiswayController`` with its tables as constant arrays, the shaper it
moves with, and the functions they call. Here the units are made for the example gantry
with the law its file names, the constrained MPC (its solver's four functions printed
from the same source that Python runs), written to a folder, and the block's interface
and status bits are shown: what a PLC programmer wires to the drives in a 10 ms task. The
guide's "On a PLC" gives the call and what the tests verified.
"""
import math
import tempfile
from pathlib import Path

from antisway.control.from_file import runtime_design_of
from antisway.cranefile.reader import load
from antisway.export.st_controller import CONTROLLER_BLOCK, STATUS_CONSTANTS, controller_pous
from antisway.export.st_model import st_text
from antisway.export.st_shaper import shaper_pous
from antisway.plotting import pyplot

here = Path(__file__).parent if "__file__" in globals() else Path(".")  # the gallery runs in examples/
cf = load(here / "gantry-hoisting.toml")
rd = runtime_design_of(cf)  # what `antisway control` simulates: the file's MPC
pous = shaper_pous(cf) + controller_pous(rd, cf.crane.name)
with tempfile.TemporaryDirectory() as tmp:
    for pou in pous:
        (Path(tmp) / f"{pou.name}.st").write_text(st_text(pou))
    sizes = {p.name: len(p.read_text().splitlines()) for p in sorted(Path(tmp).glob("*.st"))}
for name, lines in sizes.items():
    print(f"{name:28s} {lines:5d} lines")

# %%
# The block's interface: the readings and commands in, the set-points and the status out.
block = next(p for p in pous if p.name == CONTROLLER_BLOCK)
for section in ("VAR_INPUT", "VAR_OUTPUT"):
    print(section)
    for v in block.sections[section]:
        print(f"    {v.name:16s} {v.kind:6s} {v.comment}")

# %%
# The status bits, each a ``DWORD`` constant of the block (the C header's values).
for name, bit in sorted(STATUS_CONSTANTS.items(), key=lambda kv: kv[1]):
    print(f"{name:22s} 16#{bit:08X}")

# %%
# What the units take on the PLC: each one's constants (the tables) and its variables, in
# kilobytes (``LREAL``/``LINT`` 8 bytes, ``DINT``/``DWORD`` 4, ``BOOL`` 1; the controller's
# shaper instance counted in the shaper's bar, a ``VAR_IN_OUT`` in its owner's). A
# function's variables live only while it runs; a block's persist between cycles.
BYTES = {"LREAL": 8, "LINT": 8, "DINT": 4, "DWORD": 4, "BOOL": 1}


def kilobytes(variables):
    return sum(BYTES.get(v.kind, 0) * math.prod(hi - lo + 1 for lo, hi in v.dims)
               for v in variables) / 1024


names = [p.name for p in pous]
constant = [kilobytes(p.sections.get("VAR CONSTANT", ())) for p in pous]
state = [kilobytes(v for section in ("VAR_INPUT", "VAR_OUTPUT", "VAR") for v in p.sections.get(section, ()))
         for p in pous]  # a VAR_IN_OUT is a reference to the caller's
plt = pyplot()
fig, ax = plt.subplots(figsize=(9, 4.5))
y = range(len(names))
ax.barh([i + 0.2 for i in y], constant, height=0.4, label="constants (tables)")
ax.barh([i - 0.2 for i in y], state, height=0.4, label="variables")
ax.set_yticks(list(y), names, fontsize=8)
ax.invert_yaxis()
ax.set_xlabel("kB")
ax.legend(fontsize=8)
ax.grid(alpha=0.3, axis="x")
ax.set_title(f"{cf.crane.name}: the Structured Text units' memory "
             f"(in all {sum(constant) + sum(state):.0f} kB)", fontsize=10)
fig.tight_layout()
