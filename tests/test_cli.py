"""The command line: output matches the library, bad input is one line and exit 2."""
import json

import numpy as np
import pytest

from antisway import PointMassCrane, SlenderPayloadCrane
from antisway.cli import main


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_modes_json_matches_library(capsys):
    rc, out, _ = run(capsys, "modes", "--rope", "3", "--payload", "3", "--json")
    assert rc == 0
    rep = json.loads(out)
    om = SlenderPayloadCrane(3, 3).natural_frequencies()
    assert [m["omega_rad_s"] for m in rep["modes"]] == pytest.approx(om, rel=1e-15)
    assert rep["modes"][0]["frequency_hz"] == pytest.approx(om[0] / (2 * np.pi))
    assert rep["modes"][1]["paper_name"] == "omega1"


def test_modes_table_for_point_mass(capsys):
    rc, out, _ = run(capsys, "modes", "--rope", "4")
    assert rc == 0
    om = PointMassCrane(4).natural_frequencies()[0]
    assert f"{om:.5f}" in out and "Point-mass" in out


@pytest.mark.parametrize("argv", [
    ["modes", "--rope", "-3", "--payload", "3"],
    ["modes", "--rope", "3", "--payload", "0"],
    ["modes", "--rope", "nan"],
    ["modes", "--rope", "abc"],
    ["modes"],
    ["nosuchcommand"],
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err
