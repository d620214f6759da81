"""Progress bars: a live bar on a terminal, plain lines in a log, nothing when quiet."""
import io

from antisway.progress import progress_bar


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _run(stream, quiet=False, total=40):
    with progress_bar("work", total, quiet, stream) as bar:
        for k in range(1, total + 1):
            bar(k, total)


def test_a_log_gets_whole_lines_and_the_final_count():
    log = io.StringIO()
    _run(log)
    text = log.getvalue()
    assert "\r" not in text and text.endswith("\n")
    lines = text.splitlines()
    assert 1 <= len(lines) <= 4, lines  # start and end, not a line per item
    assert lines[-1].startswith("work: 40/40 (100 %)")


def test_the_total_stays_fixed_when_the_work_reports_in_chunks():
    log = io.StringIO()
    with progress_bar("calibrate", 2625, False, log) as bar:
        for k in range(1, 166):
            bar(k, 165)  # chunks of the 2625 configurations
    lines = log.getvalue().splitlines()
    assert all("/2625 " in line for line in lines), lines
    assert lines[-1].startswith("calibrate: 2625/2625 (100 %)")


def test_a_terminal_gets_a_bar_redrawn_in_place():
    term = _Terminal()
    _run(term)
    text = term.getvalue()
    assert "\r" in text and "40/40" in text and "100%" in text


def test_quiet_writes_nothing():
    log = io.StringIO()
    _run(log, quiet=True)
    assert log.getvalue() == ""


def test_a_failed_run_still_closes_the_bar_without_claiming_completion():
    import pytest

    log = io.StringIO()
    with pytest.raises(RuntimeError):
        with progress_bar("work", 10, False, log) as bar:
            bar(3)
            raise RuntimeError("stop")
    assert "10/10" not in log.getvalue() and "3/10" in log.getvalue()


def test_the_study_commands_are_quiet_on_request(tmp_path, capsys):
    from antisway.cli import main

    rc = main(["boundary", "--quiet", "--out", str(tmp_path / "b"), "--rope-min", "1",
               "--rope-max", "6", "--payload-max", "12"])
    assert rc == 0 and capsys.readouterr().err == ""
    rc = main(["boundary", "--out", str(tmp_path / "c"), "--rope-min", "1",
               "--rope-max", "6", "--payload-max", "12"])
    assert rc == 0 and "boundary: 3/3 (100 %)" in capsys.readouterr().err
