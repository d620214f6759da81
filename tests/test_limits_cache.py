"""The limits each law was shown to hold are kept by crane file, law and source: made once,
read after, made anew for another crane or a damaged entry, and never in the way."""
import dataclasses
import json

import pytest

from antisway.cli import _common
from antisway.control.from_file import runtime_design_of
from antisway.control.law_limits import LawLimits
from gantry import cf  # noqa: F401 (fixture)


@pytest.fixture
def counted(monkeypatch, tmp_path):
    monkeypatch.setenv("ANTISWAY_CACHE", str(tmp_path / "cache"))
    calls = []

    def fake(cf, rd):
        calls.append(rd.law)
        return LawLimits(rd.law, 1000.0 * len(calls), 2000.0, 500.0, 0.4, 0.2, 22563.0)

    monkeypatch.setattr(_common, "law_limits", fake)
    return calls


@pytest.fixture(scope="module")
def lqr(cf):
    return runtime_design_of(cf, law="lqr")


def test_made_once_then_read(cf, lqr, counted, tmp_path):
    first = _common.shown_limits(cf, ['lqr'], lambda law: lqr)
    again = _common.shown_limits(cf, ['lqr'], lambda law: lqr)
    assert counted == ["lqr"] and first == again and first[0].gust_n == 1000.0
    # one entry by the file, one by what the check reads
    assert len(list((tmp_path / "cache").glob("law-limits-*.json"))) == 2


def test_a_file_changed_only_where_the_check_does_not_look_is_not_checked_again(
        cf, lqr, counted, tmp_path):
    _common.shown_limits(cf, ['lqr'], lambda law: lqr)
    plan = dataclasses.replace(cf.plan, tolerance_deg=0.05)
    replanned = dataclasses.replace(cf, plan=plan)
    assert replanned != cf  # another file: its own entry by the file, but the same check
    again = _common.shown_limits(replanned, ['lqr'], lambda law: runtime_design_of(replanned, law=law))
    assert counted == ["lqr"] and again[0].gust_n == 1000.0


def test_another_crane_or_a_damaged_entry_is_made_anew(cf, lqr, counted, tmp_path):
    _common.shown_limits(cf, ['lqr'], lambda law: lqr)
    other = dataclasses.replace(cf, drive=dataclasses.replace(cf.drive, lag=0.25))
    assert _common.shown_limits(other, ['lqr'], lambda law: runtime_design_of(other, law=law)
                                )[0].gust_n == 2000.0  # another crane, another design: made anew
    entry = sorted((tmp_path / "cache").glob("law-limits-*.json"))
    for damaged in ("{", "[1, 2]", json.dumps({"law": "lqr"}),
                    json.dumps({**dataclasses.asdict(_common.shown_limits(cf, ['lqr'], lambda law: lqr)[0]),
                                "gust_n": -1.0})):
        for path in entry:
            path.write_text(damaged)
        before = len(counted)
        assert _common.shown_limits(cf, ['lqr'], lambda law: lqr)[0].gust_n > 0
        assert len(counted) == before + 1  # made anew, not read


def test_a_cache_that_cannot_be_written_is_passed_by(cf, lqr, counted, tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("ANTISWAY_CACHE", str(blocker / "cache"))
    assert _common.shown_limits(cf, ['lqr'], lambda law: lqr)[0].gust_n == 1000.0
    assert _common.shown_limits(cf, ['lqr'], lambda law: lqr)[0].gust_n == 2000.0  # nothing kept, made again
