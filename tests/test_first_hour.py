"""A new user's first hour: every concrete command the README and the guide show runs with
only the core install, with rc 0, or refuses in one line with rc 2 where it needs an extra.

The core install is stood for by blocking, in a fresh interpreter, every package that only
the extras install (pytest, hypothesis, sympy, pandas, pyarrow, Dask, Sphinx); a planted
regression (python-control blocked too, as if it were an extra) shows the check catches a
command that needs more than the core.
"""
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Top-level packages installed only by the extras of pyproject.toml.
EXTRAS_ONLY = ("pytest", "xdist", "hypothesis", "sympy", "pandas", "pyarrow", "dask", "distributed",
               "sphinx", "numpydoc", "sphinx_gallery")
#: Commands left to their own tests: the paper's whole study takes a minute.
SLOW = ("antisway reproduce",)
RUNNER = """
import importlib.abc, sys
BLOCK = set(sys.argv[1].split(","))
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name.split(".")[0] in BLOCK:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Blocked())
from antisway.cli import main
sys.exit(main(sys.argv[2:]))
"""


def shown_commands():
    """The concrete ``antisway ...`` lines of the README and the guide pages (no
    placeholders such as CONFIG.toml or [options]), in order, without duplicates."""
    seen = []
    pages = [ROOT / "README.md", *sorted((ROOT / "docs" / "guide").glob("*.rst"))]
    for page in pages:
        for line in page.read_text().splitlines():
            m = re.match(r"^\s+(?:\$ )?(antisway [^#]*?)\s*(?:#.*)?$", line)
            if not m:
                continue
            cmd = m.group(1)
            if re.search(r"[\[\]|]|\b[A-Z][A-Z0-9_]*(\.[a-z]+)?\b", cmd) or cmd in seen:
                continue
            seen.append(cmd)
    return seen


def run_core_only(cmd, cwd, blocked=EXTRAS_ONLY, timeout=300):
    return subprocess.run([sys.executable, "-c", RUNNER, ",".join(blocked), *cmd.split()[1:]],
                          cwd=cwd, capture_output=True, text=True, timeout=timeout)


def problem(p):
    """What is wrong with a command's run (None: rc 0, or one line and rc 2)."""
    if p.returncode == 0 and "Traceback" not in p.stderr:
        return None
    lines = p.stderr.strip().splitlines()
    if p.returncode == 2 and len(lines) == 1:
        return None
    return f"rc {p.returncode}: {p.stderr.strip()[-400:]}"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    where = tmp_path_factory.mktemp("first-hour")
    shutil.copytree(ROOT / "examples", where / "examples")
    return where


def test_the_pages_show_the_main_commands():
    shown = " ".join(shown_commands())
    for sub in ("control", "design", "export c", "plan", "sweep"):
        assert f"antisway {sub} examples/" in shown, sub


@pytest.mark.parametrize("cmd", [c for c in shown_commands() if not c.startswith(SLOW)])
def test_every_command_shown_runs_with_the_core_install(cmd, workdir):
    files = [w for w in cmd.split() if w.endswith((".toml", ".csv")) and not w.startswith("-")]
    missing = [f for f in files if not (workdir / f).exists()]
    if missing:  # a user's own file (swing.csv, crane.toml): its refusal must be one line
        p = run_core_only(cmd, workdir)
        assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
        return
    for out in re.findall(r"--out (\S+)", cmd):
        shutil.rmtree(workdir / out, ignore_errors=True)
    assert problem(run_core_only(cmd, workdir)) is None


def test_the_check_catches_a_command_that_needs_more_than_the_core(workdir):
    cmd = "antisway control examples/gantry-hoisting.toml --target 12"
    assert cmd in " ".join(shown_commands()) or "gantry-hoisting.toml" in cmd
    assert problem(run_core_only(cmd, workdir, EXTRAS_ONLY + ("control",))) is not None


def test_a_missing_extra_is_named_in_one_line(workdir):
    p = run_core_only("antisway sweep examples/sweep.toml --out fleet-blocked", workdir)
    assert p.returncode == 2 and "antisway[sweep]" in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
