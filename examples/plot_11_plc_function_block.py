"""
From a crane file to a PLC function block
=========================================

``antisway export st`` writes the runtime controller as IEC 61131-3 Structured Text: the
function block ``FB_AntiswayController`` with its tables as constant arrays, the shaper it
moves with, and the functions they call. Here the units are made for the example gantry
with the scheduled LQR (the file's MPC has no Structured Text form: the command refuses it
in one line and asks for ``--controller lqr``), written to a folder, and the block's
interface and status bits are shown: what a PLC programmer wires to the drives in a 10 ms
task. The guide's "On a PLC" gives the call and what the tests verified.
"""
import tempfile
from pathlib import Path

from antisway.control.from_file import runtime_design_of
from antisway.cranefile.reader import load
from antisway.export.st_controller import CONTROLLER_BLOCK, STATUS_CONSTANTS, controller_pous
from antisway.export.st_model import st_text
from antisway.export.st_shaper import shaper_pous

here = Path(__file__).parent if "__file__" in globals() else Path(".")  # the gallery runs in examples/
cf = load(here / "gantry-hoisting.toml")
rd = runtime_design_of(cf, law="lqr")  # what `antisway control --controller lqr` simulates
pous = shaper_pous(cf) + controller_pous(rd, cf.name)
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
