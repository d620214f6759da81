"""``antisway reproduce`` against the golden tables, within the README's tolerance contract;
and the contract checker proven on planted deviations."""
import gzip
import json
import shutil
from pathlib import Path

import contract
import pytest

from antisway.cli import main

GOLDEN = Path(__file__).parent / "golden"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "report"
    assert main(["reproduce", "--out", str(out), "--quiet"]) == 0
    return out


def test_the_study_keeps_its_contract(report):
    assert contract.compare(report, GOLDEN) == []


def _copy(report, tmp_path):
    dst = tmp_path / "planted"
    shutil.copytree(report, dst, ignore=shutil.ignore_patterns("figures"))
    return dst


def _edit_csv(path, row, column, change):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    cells = lines[row + 1].split(",")
    k = header.index(column)
    cells[k] = repr(change(float(cells[k])))
    lines[row + 1] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("plant, expected", [
    (lambda d: _edit_csv(d / "calibration.csv", 17, "a1", lambda v: v * (1 + 3e-4)),
     "calibration row 17"),
    (lambda d: _edit_csv(d / "conditions.csv", 5, "residual_deg", lambda v: v + 3e-4),
     "conditions.csv row 5: residual_deg"),
    (lambda d: _edit_csv(d / "robustness.csv", 40, "dual-zvd_zeta0_residual_deg", lambda v: v - 2e-4),
     "robustness.csv row 40"),
    (lambda d: (d / "boundary.json").write_text(json.dumps(
        {**json.loads((d / "boundary.json").read_text()), "valid_count": 2624})),
     "boundary: valid_count 2624"),
    (lambda d: (d / "index.html").write_text((d / "index.html").read_text().replace("2625", "2626", 1)),
     "index.html"),
])
def test_the_contract_catches_a_planted_deviation(report, tmp_path, plant, expected):
    planted = _copy(report, tmp_path)
    plant(planted)
    found = contract.compare(planted, GOLDEN)
    assert any(line.startswith(expected) for line in found), found


def test_deviations_inside_the_contract_pass(report, tmp_path):
    planted = _copy(report, tmp_path)
    _edit_csv(planted / "calibration.csv", 17, "a1", lambda v: v * (1 + 5e-5))
    _edit_csv(planted / "conditions.csv", 5, "residual_deg", lambda v: v + 5e-5)
    assert contract.compare(planted, GOLDEN) == []


def test_the_golden_copy_is_small_and_whole():
    size = sum(p.stat().st_size for p in GOLDEN.iterdir())
    assert size < 500_000
    assert gzip.decompress((GOLDEN / "calibration.csv.gz").read_bytes()).count(b"\n") == 2626
