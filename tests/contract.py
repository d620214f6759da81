"""The reproduction's tolerance contract (README, "Reproducing the paper"), as a checker.

``compare(report, golden)`` takes a report directory written by ``antisway reproduce`` and
the golden copy in ``tests/golden`` and returns one line per cell outside the contract.
Each quantity is held to the precision the data determine it to, so that the contract
holds on any CPU and BLAS kernel:

* the boundary: the valid-configuration count and every grid point's validity exactly,
  its peak angle to 1e-9 relative; the fitted curve as a curve, its threshold at every
  rope length of the grid to 1e-6 relative (of at least 1 m), every grid point on the same
  side of it (but one within that tolerance of the curve), the misclassified count
  exactly, the fit RMSE to 1e-6 relative;
* each configuration's fit: its RMSE before and after to 1e-9 relative (or 1e-12 deg),
  each parameter to 1e-4 relative (of the larger of the value and a thousandth of its
  column's largest magnitude) *or* to 0.05 of its own standard error, the standard errors
  to 1e-2 relative;
* the calibration means to 1e-6 relative or 0.05 of the mean standard error (the most a
  mean moves when each row moves within its own); the mean RMSEs and improvement to 1e-9
  relative;
* every condition and robustness residual (and peak) to 1e-4 deg, the suppression rates
  derived from them to 0.01 %, settling times to one output sample (0.01 s), move times
  to 1e-6 relative (the precision of the mean factors the corrected shapers use), other
  numbers to 1e-9 relative, integers and text exactly, always compared as numbers;
* the report's text, figures left out: the words equal, and every number it prints for a
  person equal to the digits printed, one unit in the last printed digit allowed.
"""
from __future__ import annotations

import csv
import gzip
import io
import json
import math
import re
from pathlib import Path

VALID_PEAK_RTOL = 1e-9
THRESHOLD_RTOL = 1e-6
THRESHOLD_SCALE_M = 1.0
FIT_RMSE_RTOL = 1e-6
MEANS_RTOL = 1e-6
PARAMS_RTOL = 1e-4
PARAMS_SE_FRACTION = 0.05
SE_RTOL = 1e-2
RMSE_RTOL = 1e-9
RMSE_ATOL_DEG = 1e-12
RESIDUAL_ATOL_DEG = 1e-4
SUPPRESSION_ATOL_PCT = 0.01
SETTLING_ATOL_S = 0.011
MOVE_TIME_RTOL = 1e-6
NUMBER_RTOL = 1e-9
CALIBRATION_PARAMS = ("a2", "a1", "phi2", "phi1", "b0", "b1", "b2")
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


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


def last_digit(token: str) -> float:
    """One unit in the last digit of a printed number ("2.50" -> 0.01, "1.2e+03" -> 100)."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (int(exponent or 0) - decimals)


def printed_numbers_differ(got: str, want: str) -> list:
    """Where two texts differ beyond their printed digits: their words must be equal, and
    each number within one unit in the last digit printed (of either)."""
    g_words, w_words = NUMBER.split(got), NUMBER.split(want)
    if g_words != w_words:
        i = next((k for k, (a, b) in enumerate(zip(g_words, w_words)) if a != b),
                 min(len(g_words), len(w_words)))
        where = (w_words[i] if i < len(w_words) else "")[:60]
        return [f"the text changed near {where!r}"]
    out = []
    for a, b in zip(NUMBER.findall(got), NUMBER.findall(want)):
        if abs(float(a) - float(b)) > max(last_digit(a), last_digit(b)) * (1 + 1e-9):
            out.append(f"printed {a} != {b}")
    return out


def _compare_boundary(report: Path, golden: Path) -> list:
    out = []
    got, want = (json.loads(_text(d / "boundary.json")) for d in (report, golden))
    for k in ("valid_count", "misclassified_points", "grid_points"):
        if got[k] != want[k]:
            out.append(f"boundary: {k} {got[k]} != {want[k]}")
    if not _close(got["fit_rmse_m"], want["fit_rmse_m"], FIT_RMSE_RTOL):
        out.append(f"boundary: fit_rmse_m {got['fit_rmse_m']!r} != {want['fit_rmse_m']!r}")
    if got["threshold_rope_m"] != want["threshold_rope_m"]:
        return out + ["boundary: the threshold's rope lengths differ"]
    curve_g = dict(zip(got["threshold_rope_m"], got["threshold_payload_m"]))
    curve_w = dict(zip(want["threshold_rope_m"], want["threshold_payload_m"]))
    for l, v in curve_w.items():
        if not _close(curve_g[l], v, THRESHOLD_RTOL, scale=THRESHOLD_SCALE_M):
            out.append(f"boundary: threshold at {l:g} m {curve_g[l]!r} != {v!r} "
                       f"({THRESHOLD_RTOL:g} rel)")
    g_grid, w_grid = _rows(report / "boundary_grid.csv"), _rows(golden / "boundary_grid.csv")
    if len(g_grid) != len(w_grid):
        return out + ["boundary_grid.csv: rows differ"]
    for i, (g, w) in enumerate(zip(g_grid, w_grid)):
        l, lp = float(w["rope_m"]), float(w["payload_m"])
        if (float(g["rope_m"]), float(g["payload_m"])) != (l, lp):
            out.append(f"boundary_grid.csv row {i}: configuration differs")
            continue
        if g["valid"] != w["valid"]:
            out.append(f"boundary_grid.csv row {i} ({l} m, {lp} m): valid {g['valid']} != {w['valid']}")
        if not _close(float(g["peak_deg"]), float(w["peak_deg"]), VALID_PEAK_RTOL):
            out.append(f"boundary_grid.csv row {i}: peak_deg {g['peak_deg']} != {w['peak_deg']}")
        near = abs(lp - curve_w[l]) <= THRESHOLD_RTOL * max(abs(curve_w[l]), THRESHOLD_SCALE_M)
        if (lp > curve_g[l]) != (lp > curve_w[l]) and not near:
            out.append(f"boundary: the curve classifies ({l} m, {lp} m) differently")
    return out


def _compare_calibration(report: Path, golden: Path) -> list:
    out = []
    g_rows, w_rows = _rows(report / "calibration.csv"), _rows(golden / "calibration.csv")
    if len(g_rows) != len(w_rows):
        return [f"calibration: {len(g_rows)} configurations != {len(w_rows)}"]
    scale = {k: max(abs(float(r[k])) for r in w_rows) for k in CALIBRATION_PARAMS}
    for i, (g, w) in enumerate(zip(g_rows, w_rows)):
        where = f"calibration row {i} ({w['rope_m']} m, {w['payload_m']} m)"
        if (g["rope_m"], g["payload_m"]) != (w["rope_m"], w["payload_m"]):
            out.append(f"calibration row {i}: configuration {g['rope_m']},{g['payload_m']} "
                       f"!= {w['rope_m']},{w['payload_m']}")
            continue
        for k in ("rmse_before_deg", "rmse_after_deg"):
            if not _close(float(g[k]), float(w[k]), RMSE_RTOL, RMSE_ATOL_DEG):
                out.append(f"{where}: {k} {g[k]} != {w[k]} ({RMSE_RTOL:g} rel)")
        for k in CALIBRATION_PARAMS:
            a, b, se = float(g[k]), float(w[k]), float(w["se_" + k])
            if not (_close(a, b, PARAMS_RTOL, scale=1e-3 * scale[k])
                    or abs(a - b) <= PARAMS_SE_FRACTION * se):
                out.append(f"{where}: {k} {g[k]} != {w[k]} ({PARAMS_RTOL:g} rel, or "
                           f"{PARAMS_SE_FRACTION:g} of its standard error {se:.3g})")
            if not _close(float(g["se_" + k]), float(w["se_" + k]), SE_RTOL):
                out.append(f"{where}: se_{k} {g['se_' + k]} != {w['se_' + k]} ({SE_RTOL:g} rel)")
    got, want = (json.loads(_text(d / "calibration.json")) for d in (report, golden))
    for k in CALIBRATION_PARAMS:
        mean_se = sum(float(r["se_" + k]) for r in w_rows) / len(w_rows)
        if not (_close(got[k], want[k], MEANS_RTOL)
                or abs(got[k] - want[k]) <= PARAMS_SE_FRACTION * mean_se):
            out.append(f"calibration: mean {k} {got[k]!r} != {want[k]!r} ({MEANS_RTOL:g} rel, "
                       f"or {PARAMS_SE_FRACTION:g} of the mean standard error {mean_se:.3g})")
    for k in ("rmse_improvement_pct", "rmse_before_mean_deg", "rmse_after_mean_deg"):
        if not _close(got[k], want[k], RMSE_RTOL):
            out.append(f"calibration: {k} {got[k]!r} != {want[k]!r} ({RMSE_RTOL:g} rel)")
    if got["configurations"] != want["configurations"]:
        out.append(f"calibration: configurations {got['configurations']} != {want['configurations']}")
    return out


def _cell_differs(column: str, got: str, want: str):
    """The tolerance a study cell broke, or None when it is within it."""
    try:
        a, b = float(got), float(want)
    except ValueError:
        return None if got == want else "text"
    if column.endswith("_deg"):
        return None if _close(a, b, atol=RESIDUAL_ATOL_DEG) else f"{RESIDUAL_ATOL_DEG:g} deg"
    if column.endswith("_pct"):
        return None if _close(a, b, atol=SUPPRESSION_ATOL_PCT) else f"{SUPPRESSION_ATOL_PCT:g} %"
    if column.startswith("settling"):
        return None if _close(a, b, atol=SETTLING_ATOL_S) else f"{SETTLING_ATOL_S:g} s"
    if column.endswith("move_time_s"):
        return None if _close(a, b, MOVE_TIME_RTOL) else f"{MOVE_TIME_RTOL:g} rel"
    if re.fullmatch(r"[-+]?\d+", want):
        return None if a == b else "exactly"
    return None if _close(a, b, NUMBER_RTOL) else f"{NUMBER_RTOL:g} rel"


def compare(report, golden) -> list:
    """Every cell of ``report`` outside the contract against ``golden``, one line each."""
    report, golden = Path(report), Path(golden)
    out = _compare_boundary(report, golden) + _compare_calibration(report, golden)
    for name in ("conditions.csv", "robustness.csv", "robustness_summary.csv"):
        g_rows, w_rows = _rows(report / name), _rows(golden / name)
        if len(g_rows) != len(w_rows) or (g_rows and set(g_rows[0]) != set(w_rows[0])):
            out.append(f"{name}: rows or columns differ")
            continue
        for i, (g, w) in enumerate(zip(g_rows, w_rows)):
            for k, v in w.items():
                broke = _cell_differs(k, g[k], v)
                if broke:
                    out.append(f"{name} row {i}: {k} {g[k]} != {v} ({broke})")
    got = report_text((report / "index.html").read_text())
    out += [f"index.html: {line}" for line in
            printed_numbers_differ(got, _text(golden / "report.html.txt"))]
    return out


GOLDEN_FILES = {"boundary.json": False, "boundary_grid.csv": True, "calibration.csv": True,
                "calibration.json": False, "conditions.csv": False, "conditions.json": False,
                "robustness.csv": True, "robustness.json": False,
                "robustness_summary.csv": False}


def write_golden(report, golden) -> None:
    """Replace the golden copy with a report's tables (the large ones gzipped, with no
    timestamp so that the same tables give the same bytes) and its text."""
    report, golden = Path(report), Path(golden)
    golden.mkdir(parents=True, exist_ok=True)
    for name, packed in GOLDEN_FILES.items():
        data = (report / name).read_bytes()
        if packed:
            (golden / (name + ".gz")).write_bytes(gzip.compress(data, 9, mtime=0))
        else:
            (golden / name).write_bytes(data)
    (golden / "report.html.txt").write_text(report_text((report / "index.html").read_text()))


if __name__ == "__main__":
    import sys

    usage = "usage: python tests/contract.py compare|write REPORT_DIR [GOLDEN_DIR]"
    if len(sys.argv) not in (3, 4) or sys.argv[1] not in ("compare", "write"):
        sys.exit(usage)
    where = Path(sys.argv[3]) if len(sys.argv) == 4 else Path(__file__).parent / "golden"
    if sys.argv[1] == "write":
        write_golden(sys.argv[2], where)
    else:
        found = compare(sys.argv[2], where)
        print("\n".join(found) or "within the contract")
        sys.exit(1 if found else 0)
