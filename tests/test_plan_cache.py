"""The planned moves' tables as an outside program builds them: in its own process unless
it asks for more, from a script with no ``__main__`` guard, on the executor it passes, and
kept on disk by what they are made from (read back equal; a change of input, or a damaged
entry, makes them anew)."""
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from antisway.cli import main
from antisway.control import plan_tables as tables_module
from antisway.control.from_file import plan_tables_of
from antisway.cranefile.reader import load
from antisway.executors import LocalExecutor
from test_plan_tables import PLANNED

ROOT = Path(__file__).resolve().parents[1]
TWO_ROPES = PLANNED.format(mass="mass = 1500.0", shaper="zvd", kind="offset",
                           control="plan_points = 2").replace(
    "rope_length = 10.0", "rope_length = { min = 9.0, max = 11.0 }")


@pytest.fixture(scope="module")
def crane(tmp_path_factory):
    path = tmp_path_factory.mktemp("cache") / "crane.toml"
    path.write_text(TWO_ROPES)
    return path


@pytest.fixture(scope="module")
def made(crane):
    """The tables made with no cache, in this process."""
    return plan_tables_of(load(crane))


def _same(a, b):
    assert np.array_equal(a.ropes, b.ropes) and np.array_equal(a.edges, b.edges)
    for name in ("block", "dt", "v_max", "a_max", "tolerance", "spread", "unit"):
        assert getattr(a, name) == getattr(b, name), name
    for name in ("ramps", "shorts"):
        got, want = getattr(a, name), getattr(b, name)
        assert len(got) == len(want)
        for g, w in zip(got, want):
            assert len(g) == len(w) and all(x.dtype == y.dtype and np.array_equal(x, y)
                                            for x, y in zip(g, w))


def _no_solving(monkeypatch):
    def refuse(task):
        raise AssertionError("the tables were made, not read")
    monkeypatch.setattr(tables_module, "_rope_moves", refuse)


def test_kept_tables_are_read_back_equal_without_solving(crane, made, tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    _same(plan_tables_of(load(crane), cache=cache), made)
    assert len(list(cache.glob("plan-tables-*.json"))) == 1
    _no_solving(monkeypatch)
    _same(plan_tables_of(load(crane), cache=cache), made)


def test_a_changed_input_makes_them_anew(crane, made, tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    plan_tables_of(load(crane), cache=cache)
    slower = tmp_path / "slower.toml"
    slower.write_text(TWO_ROPES.replace("v_max = 0.8", "v_max = 0.7"))
    _no_solving(monkeypatch)
    with pytest.raises(AssertionError, match="made, not read"):
        plan_tables_of(load(slower), cache=cache)


@pytest.mark.parametrize("damage", ["truncated", "other key", "not json", "wrong shape"])
def test_a_damaged_entry_is_made_anew_and_replaced(crane, made, tmp_path, damage):
    cache = tmp_path / "cache"
    plan_tables_of(load(crane), cache=cache)
    (entry,) = cache.glob("plan-tables-*.json")
    text = entry.read_text()
    doc = json.loads(text)
    if damage == "truncated":
        entry.write_text(text[: len(text) // 2])
    elif damage == "other key":
        doc["key"] = "0" * 64
        entry.write_text(json.dumps(doc))
    elif damage == "not json":
        entry.write_text("[control]\n")
    else:
        doc["tables"]["edges"] = doc["tables"]["edges"][:-1]
        entry.write_text(json.dumps(doc))
    other = cache / "notes.txt"
    other.write_text("mine")
    _same(plan_tables_of(load(crane), cache=cache), made)
    assert json.loads(entry.read_text()) == json.loads(text)  # replaced by a whole entry
    assert other.read_text() == "mine"


def test_the_executor_passed_is_used_and_gives_the_same_bits(crane, made):
    calls = []

    class Counting(LocalExecutor):
        def map(self, fn, tasks, progress=None):
            calls.append(len(tasks))
            return super().map(fn, tasks, progress)

    with Counting() as ex:
        _same(plan_tables_of(load(crane), executor=ex), made)
    assert calls == [2]
    with pytest.raises(ValueError, match="workers or an executor"):
        tables_module.plan_tables(lambda rope: None, (9.0, 11.0), 0.8, 0.4, 0.01, tolerance=1e-3,
                                  longest=10.0, workers=2, executor=LocalExecutor())


def test_a_script_without_a_main_guard_builds_them(crane, tmp_path):
    """Made in the script's own process by default: no pool re-running the script's top
    level (which, on spawn, died with BrokenProcessPool)."""
    script = tmp_path / "outside.py"
    script.write_text(textwrap.dedent(f"""\
        from antisway.cranefile.reader import load
        from antisway.control.from_file import plan_tables_of
        tables = plan_tables_of(load({str(crane)!r}))
        print("ropes", tables.ropes.size)
        """))
    got = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         cwd=tmp_path, timeout=600)
    assert got.returncode == 0, got.stderr
    assert got.stdout.strip() == "ropes 2"


def test_the_command_line_keeps_them_in_its_cache(crane, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("ANTISWAY_CACHE", str(tmp_path / "cache"))
    args = ["control", str(crane), "--target", "3", "--t-end", "15", "--json", "--executor", "local"]
    assert main(args) == 0
    first = json.loads(capsys.readouterr().out)
    assert len(list((tmp_path / "cache" / "plan-tables").glob("plan-tables-*.json"))) == 1
    _no_solving(monkeypatch)
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out) == first
