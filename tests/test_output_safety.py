"""``--out`` and ``--force``: nothing antisway did not write is removed, two runs never
silently replace each other, and no temporary directory is left behind."""
import errno
import json
import os
import shutil
from pathlib import Path

import pytest

from antisway.cli import main
from antisway.files import OUTPUT_MARK, atomic_path, transactional_dir

SWEEP = """
[crane]
rope_length = 6.0
[payload]
type = "slender"
length = 2.0
mass = 500.0
[hook]
mass = 100.0
[drive]
v_max = 0.8
a_max = 0.4
[controller]
sample_time = 0.01
[sweep]
rope = [4.0, 6.0]
payload = [2.0]
travel = [3.0]
shaper = ["zvd"]
samples = 1
chunk = 2
window = 5.0
"""


def _hidden_leftovers(directory: Path) -> list:
    return sorted(p.name for p in directory.iterdir() if ".partial-" in p.name or ".old-" in p.name)


@pytest.fixture
def no_removal(monkeypatch):
    """Record every attempt to remove a tree instead of removing it."""
    calls = []
    real = shutil.rmtree

    def record(path, *a, **k):
        calls.append(str(path))
        if "tmp" in str(path) and ".partial-" in str(path):  # a run's own scratch may go
            return real(path, *a, **k)
        raise AssertionError(f"rmtree({path!r}) reached")

    monkeypatch.setattr(shutil, "rmtree", record)
    return calls


@pytest.fixture
def sweep_file(tmp_path):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(SWEEP)
    return cfg


def _protected_targets(tmp_path, monkeypatch):
    home = tmp_path / "home"
    home.mkdir()
    (home / ".profile").write_text("mine")
    monkeypatch.setenv("HOME", str(home))
    work = tmp_path / "work"
    work.mkdir()
    (work / "notes.txt").write_text("mine")
    monkeypatch.chdir(work)
    return {"cwd": ".", "home": "~", "parent": "..", "root": "/"}


@pytest.mark.parametrize("which", ["cwd", "home", "parent", "root"])
def test_sweep_force_never_reaches_the_working_directory_home_or_root(
        which, tmp_path, monkeypatch, capsys, sweep_file, no_removal):
    out = _protected_targets(tmp_path, monkeypatch)[which]
    out = os.path.expanduser(out)
    before = sorted(os.listdir(out))
    assert main(["sweep", str(sweep_file), "--out", out, "--force", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--force" in err and "Traceback" not in err
    assert no_removal == [] and sorted(os.listdir(out)) == before


def test_sweep_force_refuses_a_directory_holding_what_antisway_did_not_write(
        tmp_path, capsys, sweep_file, no_removal):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    assert main(["sweep", str(sweep_file), "--out", str(mine), "--force", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "thesis.tex" in err and "did not write" in err
    assert (mine / "thesis.tex").read_text() == "years of work" and no_removal == []


def test_sweep_force_replaces_its_own_output_but_not_a_file_added_to_it(
        tmp_path, capsys, sweep_file):
    out = tmp_path / "o"
    assert main(["sweep", str(sweep_file), "--out", str(out), "--quiet"]) == 0
    listed = json.loads((out / OUTPUT_MARK).read_text())["entries"]
    assert {"sweep.json", "sweep.parquet", "summary.json"} <= set(listed)
    (out / "sweep.parquet").write_bytes(b"stale")
    assert main(["sweep", str(sweep_file), "--out", str(out), "--force", "--quiet"]) == 0
    assert (out / "sweep.parquet").read_bytes()[:4] == b"PAR1"  # rewritten
    (out / "my-analysis.ipynb").write_text("{}")
    assert main(["sweep", str(sweep_file), "--out", str(out), "--force", "--quiet"]) == 2
    assert "my-analysis.ipynb" in capsys.readouterr().err
    assert (out / "my-analysis.ipynb").read_text() == "{}"


@pytest.mark.parametrize("manifest", ["[1, 2]", '"text"', "{}", "null", "{" * 5])
def test_sweep_resume_refuses_a_manifest_that_is_not_one(manifest, tmp_path, capsys, sweep_file):
    out = tmp_path / "o"
    out.mkdir()
    (out / "sweep.json").write_text(manifest)
    assert main(["sweep", str(sweep_file), "--out", str(out), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "is not a sweep manifest" in err and "Traceback" not in err


def test_every_out_command_refuses_force_on_a_foreign_directory(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "keep.txt").write_text("x")
    crane = str(Path(__file__).parent.parent / "examples" / "gantry-hoisting.toml")
    for argv in (["reproduce"], ["design", crane], ["export", "c", crane],
                 ["plan", crane, "--distance", "3"], ["control", crane, "--target", "3"]):
        assert main(argv + ["--out", str(mine), "--force"]) == 2, argv
        err = capsys.readouterr().err
        assert "did not write" in err and "keep.txt" in err, argv
    assert sorted(os.listdir(mine)) == ["keep.txt"] and sorted(os.listdir(tmp_path)) == ["mine"]


def test_a_run_that_finds_its_out_filled_by_another_replaces_nothing(tmp_path):
    out = tmp_path / "report"
    with pytest.raises(ValueError, match="was filled while this run worked"):
        with transactional_dir(out) as first:
            (first / "index.html").write_text("first")
            with transactional_dir(out) as second:  # started while the first is working
                (second / "index.html").write_text("second")
    assert (out / "index.html").read_text() == "second"
    assert _hidden_leftovers(tmp_path) == []
    with transactional_dir(out, force=True) as third:  # --force may replace antisway's own
        (third / "index.html").write_text("third")
    assert (out / "index.html").read_text() == "third"


def test_two_reproduce_runs_into_one_new_out_do_not_both_succeed(tmp_path, monkeypatch, capsys):
    from antisway.cli import study as cli_study

    out = tmp_path / "report"
    runs = []

    def racing(config, target, *a, **k):
        runs.append(target)
        (Path(target) / "index.html").write_text(f"run {len(runs)}")
        if len(runs) == 1:  # the second run starts and finishes while the first works
            assert main(["reproduce", "--out", str(out), "--quiet"]) == 0
        return {"valid_count": 0, "calibration": {"a1": 1.0, "a2": 1.0}, "averages": {}}

    monkeypatch.setattr(cli_study, "reproduce", racing)
    rc = main(["reproduce", "--out", str(out), "--quiet"])
    assert rc == 2 and "was filled while this run worked" in capsys.readouterr().err
    assert (out / "index.html").read_text() == "run 2"
    assert _hidden_leftovers(tmp_path) == [] and len(runs) == 2


def test_an_out_that_is_a_link_is_written_through_and_stays_a_link(tmp_path):
    real = tmp_path / "disk" / "reports"
    real.mkdir(parents=True)
    link = tmp_path / "latest"
    link.symlink_to(real)
    for force in (False, True):
        with transactional_dir(link, force=force) as tmp:
            (tmp / "index.html").write_text(f"force={force}")
        assert link.is_symlink() and (real / "index.html").read_text() == f"force={force}"
    assert _hidden_leftovers(tmp_path) == [] and _hidden_leftovers(real.parent) == []


def test_a_dangling_link_is_refused_and_leaves_nothing(tmp_path):
    link = tmp_path / "gone"
    link.symlink_to(tmp_path / "nowhere")
    with pytest.raises(ValueError, match="symbolic link to a missing path"):
        with transactional_dir(link):
            raise AssertionError("the block must not run")
    assert sorted(os.listdir(tmp_path)) == ["gone"] and not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("which", ["cwd", "parent", "root"])
def test_refused_force_targets_leave_no_partial_directory(which, tmp_path, monkeypatch):
    out = _protected_targets(tmp_path, monkeypatch)[which]
    parent = Path(os.path.realpath(out)).parent
    before = sorted(os.listdir(parent))
    with pytest.raises(ValueError, match="never replaces"):
        with transactional_dir(out, force=True):
            raise AssertionError("the block must not run")
    assert sorted(os.listdir(parent)) == before


def test_a_full_disk_names_the_file_being_written(tmp_path, monkeypatch):
    target = tmp_path / "table.csv"

    def full(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "replace", full)
    with pytest.raises(OSError, match="table.csv") as caught:
        with atomic_path(target) as tmp:
            tmp.write_text("x")
    assert caught.value.filename == str(target) and os.listdir(tmp_path) == []


def test_a_sweep_blocked_by_a_directory_names_that_path(tmp_path, capsys, sweep_file):
    out = tmp_path / "o"
    assert main(["sweep", str(sweep_file), "--out", str(out), "--quiet"]) == 0
    (out / "sweep.parquet").unlink()
    (out / "sweep.parquet").mkdir()  # a directory where the table must go
    (out / "sweep.parquet" / "x").write_text("x")
    assert main(["sweep", str(sweep_file), "--out", str(out), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(out / "sweep.parquet") in err and ".sweep.parquet." not in err
    assert "Traceback" not in err
