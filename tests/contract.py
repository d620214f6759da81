"""The reproduction's tolerance contract (README, "Reproducing the paper"), as a checker.

``compare(report, golden)`` takes a report directory written by ``antisway reproduce`` and
the golden copy in ``tests/golden`` and returns one line per cell outside the contract:

* the valid-configuration count exactly;
* the boundary constants and the calibration means to 1e-6 relative;
* every configuration's fitted correction parameters to 1e-4 relative (of the larger of
  the value and a thousandth of its column's largest magnitude, so that a parameter near
  zero is not held to its own rounding);
* every condition and robustness residual (and peak) to 1e-4 deg, the suppression rates
  derived from them to 0.01 %, settling times to one output sample (0.01 s), every other
  cell (move times, impulse counts, lengths) exactly;
* every number the report rounds for a person unchanged: the report's text, figures left
  out, equal.
"""
from __future__ import annotations

import csv
import gzip
import io
import json
import math
import re
from pathlib import Path

BOUNDARY_RTOL = 1e-6
MEANS_RTOL = 1e-6
PARAMS_RTOL = 1e-4
RESIDUAL_ATOL_DEG = 1e-4
SUPPRESSION_ATOL_PCT = 0.01
SETTLING_ATOL_S = 0.011
CALIBRATION_PARAMS = ("a2", "a1", "phi2", "phi1", "b0", "b1", "b2")
MEANS = CALIBRATION_PARAMS + ("rmse_improvement_pct",)


def _text(path: Path) -> str:
    if path.exists():
        return path.read_text()
    return gzip.decompress(Path(str(path) + ".gz").read_bytes()).decode()


def _rows(path: Path) -> list:
    return list(csv.DictReader(io.StringIO(_text(path))))


def report_text(html: str) -> str:
    """The report's HTML with its embedded figures left out."""
    return re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "IMG", html)


def _close(a: float, b: float, rtol: float = 0.0, atol: float = 0.0, scale: float = 0.0) -> bool:
    if math.isinf(a) or math.isinf(b) or math.isnan(a) or math.isnan(b):
        return a == b or (math.isnan(a) and math.isnan(b))
    return abs(a - b) <= atol + rtol * max(abs(b), scale)


def compare(report, golden) -> list:
    """Every cell of ``report`` outside the contract against ``golden``, one line each."""
    report, golden = Path(report), Path(golden)
    out = []
    got, want = (json.loads(_text(d / "boundary.json")) for d in (report, golden))
    if got["valid_count"] != want["valid_count"]:
        out.append(f"boundary: valid_count {got['valid_count']} != {want['valid_count']}")
    for k, v in want["constants"].items():
        if not _close(got["constants"][k], v, BOUNDARY_RTOL):
            out.append(f"boundary: constant {k} {got['constants'][k]!r} != {v!r} (1e-6 rel)")
    got, want = (json.loads(_text(d / "calibration.json")) for d in (report, golden))
    for k in MEANS:
        if not _close(got[k], want[k], MEANS_RTOL):
            out.append(f"calibration: mean {k} {got[k]!r} != {want[k]!r} (1e-6 rel)")
    g_rows, w_rows = _rows(report / "calibration.csv"), _rows(golden / "calibration.csv")
    if len(g_rows) != len(w_rows):
        out.append(f"calibration: {len(g_rows)} configurations != {len(w_rows)}")
    else:
        scale = {k: max(abs(float(r[k])) for r in w_rows) for k in CALIBRATION_PARAMS}
        for i, (g, w) in enumerate(zip(g_rows, w_rows)):
            if (g["rope_m"], g["payload_m"]) != (w["rope_m"], w["payload_m"]):
                out.append(f"calibration row {i}: configuration {g['rope_m']},{g['payload_m']} "
                           f"!= {w['rope_m']},{w['payload_m']}")
                continue
            for k in CALIBRATION_PARAMS:
                if not _close(float(g[k]), float(w[k]), PARAMS_RTOL, scale=1e-3 * scale[k]):
                    out.append(f"calibration row {i} ({w['rope_m']} m, {w['payload_m']} m): {k} "
                               f"{g[k]} != {w[k]} (1e-4 rel)")
    for name in ("conditions.csv", "robustness.csv", "robustness_summary.csv"):
        g_rows, w_rows = _rows(report / name), _rows(golden / name)
        if len(g_rows) != len(w_rows) or (g_rows and set(g_rows[0]) != set(w_rows[0])):
            out.append(f"{name}: rows or columns differ")
            continue
        for i, (g, w) in enumerate(zip(g_rows, w_rows)):
            for k, v in w.items():
                tol = RESIDUAL_ATOL_DEG if k.endswith("_deg") else SUPPRESSION_ATOL_PCT \
                    if k.endswith("_pct") else SETTLING_ATOL_S if k.startswith("settling") else None
                if tol is not None:
                    if not _close(float(g[k]), float(v), atol=tol):
                        out.append(f"{name} row {i}: {k} {g[k]} != {v} ({tol:g})")
                elif g[k] != v and not _numeric_equal(g[k], v):
                    out.append(f"{name} row {i}: {k} {g[k]!r} != {v!r}")
    if report_text((report / "index.html").read_text()) != _text(golden / "report.html.txt"):
        out.append("index.html: a number the report prints for a person changed")
    return out


def _numeric_equal(a: str, b: str) -> bool:
    """Cells that are not residuals (suppression, times, counts) must be the same number."""
    try:
        return float(a) == float(b)
    except ValueError:
        return False
