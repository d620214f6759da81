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

#: One worker runs the module: its study (about 25 s) is made once.
pytestmark = pytest.mark.xdist_group("contract")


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


def _cell(path, row, column):
    lines = path.read_text().splitlines()
    return float(lines[row + 1].split(",")[lines[0].split(",").index(column)])


def _edit_json(path, change):
    path.write_text(json.dumps(change(json.loads(path.read_text()))))


def _move_threshold(d, rope, factor):
    def change(b):
        i = b["threshold_rope_m"].index(rope)
        b["threshold_payload_m"][i] *= factor
        return b
    _edit_json(d / "boundary.json", change)


def _move_by_its_error(d, row, column, fraction):
    se = _cell(d / "calibration.csv", row, "se_" + column)
    _edit_csv(d / "calibration.csv", row, column, lambda v: v + fraction * se)


# row 847 is (13 m, 11.5 m): b0 there is a flat direction of the fit (its standard error
# is thousands of times the 1e-4 relative tolerance of its value)
FLAT_ROW, FLAT = 847, "b0"


@pytest.mark.parametrize("plant, expected", [
    (lambda d: _edit_csv(d / "calibration.csv", 17, "a1", lambda v: v * (1 + 3e-4)),
     "calibration row 17"),
    (lambda d: _move_by_its_error(d, FLAT_ROW, FLAT, 0.06), f"calibration row {FLAT_ROW}"),
    (lambda d: _edit_csv(d / "calibration.csv", 17, "rmse_after_deg", lambda v: v * (1 + 1e-8)),
     "calibration row 17 (2.0 m, 18.5 m): rmse_after_deg"),
    (lambda d: _edit_csv(d / "conditions.csv", 5, "residual_deg", lambda v: v + 3e-4),
     "conditions.csv row 5: residual_deg"),
    (lambda d: _edit_csv(d / "conditions.csv", 3, "move_time_s", lambda v: v + 1e-4),
     "conditions.csv row 3: move_time_s"),
    (lambda d: _edit_csv(d / "robustness.csv", 40, "dual-zvd_zeta0_residual_deg", lambda v: v - 2e-4),
     "robustness.csv row 40"),
    (lambda d: _edit_json(d / "boundary.json", lambda b: {**b, "valid_count": 2624}),
     "boundary: valid_count 2624"),
    (lambda d: _move_threshold(d, 3.0, 1 + 1e-4), "boundary: threshold at 3 m"),
    (lambda d: _move_threshold(d, 3.0, 1.2), "boundary: the curve classifies (3.0 m"),
    (lambda d: (d / "index.html").write_text((d / "index.html").read_text().replace(">2625<", ">2627<", 1)),
     "index.html: printed 2627"),
])
def test_the_contract_catches_a_planted_deviation(report, tmp_path, plant, expected):
    planted = _copy(report, tmp_path)
    plant(planted)
    found = contract.compare(planted, GOLDEN)
    assert any(line.startswith(expected) for line in found), found


def test_deviations_inside_the_contract_pass(report, tmp_path):
    planted = _copy(report, tmp_path)
    _edit_csv(planted / "calibration.csv", 17, "a1", lambda v: v * (1 + 5e-5))
    _move_by_its_error(planted, FLAT_ROW, FLAT, 0.04)
    _edit_csv(planted / "conditions.csv", 5, "residual_deg", lambda v: v + 5e-5)
    # the two move times of the other CPU, 7e-13 s apart
    _edit_csv(planted / "conditions.csv", 3, "move_time_s", lambda v: v + 7e-13)
    _move_threshold(planted, 3.0, 1 + 1e-7)
    assert contract.compare(planted, GOLDEN) == []


def test_the_flat_direction_is_flat():
    """The planted row's b0 is only determined to thousands of times the value rule, and
    a1 there is held by the value rule (its error is smaller): the two planted kinds are
    what their names say."""
    rows = contract._rows(GOLDEN / "calibration.csv")
    flat, firm = rows[FLAT_ROW], rows[17]
    assert float(flat["se_" + FLAT]) * contract.PARAMS_SE_FRACTION > \
        100 * contract.PARAMS_RTOL * abs(float(flat[FLAT]))
    assert float(firm["se_a1"]) * contract.PARAMS_SE_FRACTION < \
        0.1 * contract.PARAMS_RTOL * abs(float(firm["a1"]))


@pytest.mark.parametrize("got, want, ok", [
    ("suppression 85.9 %", "suppression 85.9 %", True),
    ("suppression 86.0 %", "suppression 85.9 %", True),   # one unit in the last digit
    ("suppression 86.1 %", "suppression 85.9 %", False),
    ("a1 = 0.9996", "a1 = 0.99959", True),               # %g dropped a digit
    ("a1 = 0.9997", "a1 = 0.99959", False),
    ("c1 1.39495e+87", "c1 1.39496e+87", True),
    ("c1 1.39493e+87", "c1 1.39496e+87", False),
    ("2625 valid", "2626 valid", True),                   # the count itself is held exactly in boundary.json
    ("2625 valid", "2627 valid", False),
    ("2625 valid", "2625 valid.", False),                 # the words must be equal
])
def test_printed_numbers_are_read_to_their_digits(got, want, ok):
    assert (contract.printed_numbers_differ(got, want) == []) == ok


def test_the_golden_copy_is_written_as_the_contract_reads_it(report, tmp_path):
    contract.write_golden(report, tmp_path / "golden")
    assert contract.compare(report, tmp_path / "golden") == []
    assert {p.name for p in (tmp_path / "golden").iterdir()} == \
        {p.name for p in GOLDEN.iterdir()}


def test_the_golden_copy_is_small_and_whole():
    size = sum(p.stat().st_size for p in GOLDEN.iterdir())
    assert size < 700_000
    assert gzip.decompress((GOLDEN / "calibration.csv.gz").read_bytes()).count(b"\n") == 2626


def test_no_table_of_the_report_repeats_a_sentence_in_more_than_three_cells(report):
    from page_checks import repeated_sentences

    assert repeated_sentences((report / "index.html").read_text()) == []


def test_the_repetition_check_catches_a_repeated_explanation():
    from page_checks import repeated_sentences

    cell = "<td>Ours is 0.5 x the paper's. Both shapers are designed for zeta = 0.2.</td>"
    planted = "<table><tr>" + cell * 4 + "</tr></table>"
    assert sorted(repeated_sentences(planted)) == [
        ("Both shapers are designed for zeta = 0.2.", 4), ("Ours is 0.5 x the paper's.", 4)]
    assert repeated_sentences("<table><tr>" + cell * 3 + "</tr></table>") == []
