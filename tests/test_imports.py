"""The core imports no plotting or data-frame library: figures are drawn by the modules that
write reports (``plotting``, the study's figures), which import matplotlib only when called."""
import subprocess
import sys

CORE = ["antisway", "antisway.simulation.simulate", "antisway.shapers", "antisway.study.correction",
        "antisway.study.boundary", "antisway.simulation.metrics", "antisway.motion", "antisway.cranefile.design",
        "antisway.identify.fit", "antisway.cranefile.reader", "antisway.export.c_shaper", "antisway.cli",
        "antisway.executors", "antisway.cranefile.sweep", "antisway.study.pipeline"]


def test_core_does_not_import_matplotlib_or_pandas():
    code = ("import sys\n" + "".join(f"import {m}\n" for m in CORE) +
            "print('matplotlib' in sys.modules, 'pandas' in sys.modules, 'dask' in sys.modules,"
            " 'distributed' in sys.modules, 'pyarrow' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False"] * 5
