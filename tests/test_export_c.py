"""The generated C code, compiled with the system compiler, against StreamingShaper."""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from antisway.cranefile.reader import load
from antisway.cranefile.design import rope_filter, shaper_table
from antisway.export.c_shaper import export_c
from antisway.shapers import StreamingShaper

EXAMPLES = Path(__file__).parent.parent / "examples"
CC = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include "antisway_shaper.h"
int main(int argc, char **argv) {
    long n, switch_at, k;
    double rope;
    FILE *in, *out;
    antisway_shaper s;
    antisway_filter f;
    if (argc != 6) return 2;
    n = atol(argv[1]);
    switch_at = atol(argv[2]);
    rope = atof(argv[3]);
    in = fopen(argv[4], "rb");
    out = fopen(argv[5], "wb");
    if (!in || !out) return 3;
    antisway_init(&s, &antisway_nominal_filter);
    for (k = 0; k < n; k++) {
        double x, y;
        if (k == switch_at) {
            if (antisway_filter_for_rope(rope, &f) != 0) return 4;
            if (antisway_set_filter(&s, &f) != 0) return 5;
        }
        if (fread(&x, sizeof x, 1, in) != 1) return 6;
        y = antisway_push(&s, x);
        fwrite(&y, sizeof y, 1, out);
    }
    fclose(in); fclose(out);
    return 0;
}
"""


def _build(cf, tmp_path, name, source):
    """Export ``cf``'s shaper and compile it with ``source`` (warnings are errors)."""
    export_c(cf, tmp_path)
    (tmp_path / f"{name}.c").write_text(source)
    exe = tmp_path / name
    subprocess.run([CC, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror",
                    "-ffp-contract=off", "-o", str(exe), str(tmp_path / f"{name}.c"),
                    str(tmp_path / "antisway_shaper.c"), "-lm"], check=True, cwd=tmp_path)
    return exe


@pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on PATH")
@pytest.mark.parametrize("example, rope", [("gantry-hoisting.toml", 13.7), ("rigged-pile.toml", 9.3),
                                           ("overhead-point-mass.toml", 6.0)])
def test_c_shaper_matches_streaming_shaper(tmp_path, example, rope):
    cf = load(EXAMPLES / example)
    exe = _build(cf, tmp_path, "driver", DRIVER)
    n, switch_at = 100_000, 50_000
    x = np.random.default_rng(5).uniform(-1, 1, n)
    x.tofile(tmp_path / "in.bin")
    subprocess.run([str(exe), str(n), str(switch_at), repr(rope), str(tmp_path / "in.bin"),
                    str(tmp_path / "out.bin")], check=True)
    y_c = np.fromfile(tmp_path / "out.bin")
    ref = StreamingShaper(rope_filter(cf),
                          cf.controller.sample_time)
    y = np.concatenate([ref.push_many(x[:switch_at]), []])
    ref.set_shaper(shaper_table(cf).filter(rope, cf.controller.sample_time))
    y = np.concatenate([y, ref.push_many(x[switch_at:])])
    assert y_c.shape == y.shape
    assert np.max(np.abs(y_c - y)) < 1e-12


NOMINAL_VS_TABLE = r"""
#include <stdio.h>
#include "antisway_shaper.h"
int main(int argc, char **argv) {
    antisway_filter f;
    int k;
    double rope;
    if (argc != 2 || sscanf(argv[1], "%lf", &rope) != 1) return 2;
    if (antisway_filter_for_rope(rope, &f) != 0) return 3;
    if (f.n != antisway_nominal_filter.n) { printf("taps %d vs %d\n", f.n, antisway_nominal_filter.n); return 1; }
    for (k = 0; k < f.n; k++)
        if (f.delay[k] != antisway_nominal_filter.delay[k] || f.gain[k] != antisway_nominal_filter.gain[k]) {
            printf("tap %d: %d %.17g vs %d %.17g\n", k, f.delay[k], f.gain[k],
                   antisway_nominal_filter.delay[k], antisway_nominal_filter.gain[k]);
            return 1;
        }
    return 0;
}
"""


@pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on PATH")
def test_c_rope_table_at_the_nominal_rope_is_the_nominal_filter(tmp_path):
    cf = load(EXAMPLES / "gantry-hoisting.toml")
    exe = _build(cf, tmp_path, "check", NOMINAL_VS_TABLE)
    out = subprocess.run([str(exe), repr(cf.crane.rope_nominal)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout


ROPE_DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include "antisway_shaper.h"
int main(int argc, char **argv) {
    long n, k;
    FILE *in, *out;
    antisway_shaper s;
    antisway_filter f;
    if (argc != 4) return 2;
    n = atol(argv[1]);
    in = fopen(argv[2], "rb");
    out = fopen(argv[3], "wb");
    if (!in || !out) return 3;
    if (antisway_filter_for_rope(10.0, &f) != 0) return 4;   /* set up as for antisway_push */
    antisway_init(&s, &f);
    for (k = 0; k < n; k++) {
        double xr[2], y;
        if (fread(xr, sizeof xr[0], 2, in) != 2) return 6;
        y = antisway_push_rope(&s, xr[0], xr[1]);
        fwrite(&y, sizeof y, 1, out);
    }
    fclose(in); fclose(out);
    return 0;
}
"""


@pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on PATH")
@pytest.mark.parametrize("example", ["gantry-hoisting.toml", "overhead-point-mass.toml",
                                     "rigged-pile.toml"])
def test_c_rope_following_matches_the_python_stream(tmp_path, example):
    from antisway.cranefile.design import following_modes
    from antisway.motion import HoistMove, TrapezoidalMove

    cf = load(EXAMPLES / example)
    exe = _build(cf, tmp_path, "rope", ROPE_DRIVER)
    dt = cf.controller.sample_time
    t = dt * np.arange(int(60 / dt))
    move = TrapezoidalMove.from_limits(12.0, cf.drive.v_max, cf.drive.a_max).command()
    _, v, _ = move.evaluate(np.minimum(t, move.end_time))
    v = np.where(t <= move.end_time, v, 0.0) + np.random.default_rng(3).normal(0, 0.01, t.size)
    hoist = HoistMove.from_limits(cf.crane.rope_max, cf.crane.rope_min, 0.5, 0.25, start=2.0) \
        if cf.crane.hoisting else HoistMove(cf.crane.rope_min, cf.crane.rope_min, 1.0, 0.2)
    rope = hoist.length(t) + np.random.default_rng(4).normal(0, 1e-3, t.size)  # encoder noise
    np.column_stack([v, rope]).tofile(tmp_path / "in.bin")
    subprocess.run([str(exe), str(t.size), str(tmp_path / "in.bin"), str(tmp_path / "out.bin")],
                   check=True)
    y_c = np.fromfile(tmp_path / "out.bin")
    ref = StreamingShaper(rope_filter(cf), dt, follow=following_modes(cf))
    y = np.array([ref.push(float(a), float(b)) for a, b in zip(v, rope)])
    assert np.max(np.abs(y_c - y)) < 1e-12
    assert np.max(np.abs(y)) > 0.5  # it did shape a move
