"""A law is one object: a law planted in a scratch copy of antisway (one line in
``FEEDBACK_LAWS``, one class and one registry line in ``runtime_laws.py``) reaches the crane
file and ``antisway control``, which runs it; ``export c``, ``export st`` and the batch
simulation, which have no form of it, refuse it in one line instead of running another
law. The check is shown to catch a copy that silently runs another law."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "gantry-hoisting.toml"

PLANTED = '''

class PlantedLaw(LqrLaw):
    """A planted law: the LQR's arithmetic, and a mark on disk each time it is asked."""

    name = "planted"

    def rate(self, k, starting, err, tab, rope, omega, r, v_max, a_max):
        import os

        with open(os.environ["PLANTED_MARK"], "a") as f:
            f.write("planted\\n")
        return super().rate(k, starting, err, tab, rope, omega, r, v_max, a_max)


RUNTIME_LAWS["planted"] = PlantedLaw
'''


def _copy(root: Path) -> Path:
    """antisway with the planted law, under ``root``."""
    shutil.copytree(ROOT / "src" / "antisway", root / "antisway",
                    ignore=shutil.ignore_patterns("__pycache__"))
    const = root / "antisway" / "constants.py"
    text = const.read_text()
    assert 'FEEDBACK_LAWS = ("lqr", "mpc")' in text
    const.write_text(text.replace('FEEDBACK_LAWS = ("lqr", "mpc")',
                                  'FEEDBACK_LAWS = ("lqr", "mpc", "planted")'))
    laws = root / "antisway" / "control" / "runtime_laws.py"
    laws.write_text(laws.read_text() + PLANTED)
    return root


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    root = _copy(tmp_path_factory.mktemp("planted"))
    crane = root / "crane.toml"
    text = EXAMPLE.read_text()
    assert 'controller = "mpc"' in text
    crane.write_text(text.replace('controller = "mpc"', 'controller = "planted"', 1))
    return root


def _python(root: Path, *args, mark: Path):
    env = dict(os.environ, PYTHONPATH=str(root), PLANTED_MARK=str(mark),
               ANTISWAY_CACHE=str(root / "cache"))
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env,
                          cwd=root, timeout=900)


def _refused(p, words) -> bool:
    """The run refused in one line naming the law (rc 2), and ran no law."""
    err = p.stderr.strip().splitlines()
    return p.returncode == 2 and len(err) == 1 and words in err[0] and "Traceback" not in p.stderr


def test_antisway_control_runs_the_planted_law(scratch, tmp_path):
    mark = tmp_path / "mark"
    p = _python(scratch, "-m", "antisway", "control", "crane.toml", "--target", "5",
                "--gust", "3000,2,2,3", "--t-end", "40", mark=mark)
    assert p.returncode == 0, p.stderr
    assert mark.exists() and mark.read_text().count("planted") > 100  # it acted, every sample


@pytest.mark.parametrize("target, words", [("c", "controller = 'planted' has no C form"),
                                           ("st", "controller = 'planted' has no Structured Text form")])
def test_the_exports_refuse_the_planted_law_in_one_line(scratch, tmp_path, target, words):
    mark = tmp_path / "mark"
    p = _python(scratch, "-m", "antisway", "export", target, "crane.toml", "--out",
                str(tmp_path / "out"), mark=mark)
    assert _refused(p, words), (p.returncode, p.stderr)
    assert not (tmp_path / "out").exists() and not mark.exists()


BATCH = """
import sys
from antisway.cranefile.reader import load
from antisway.control.from_file import scenario
try:
    sc = scenario(load("crane.toml"), box=False)
except ValueError as e:
    print("refused:", e)
    sys.exit(0)
print("built:", type(sc.controller).__name__)
"""


def test_the_batch_simulation_refuses_the_planted_law(scratch, tmp_path):
    p = _python(scratch, "-c", BATCH, mark=tmp_path / "mark")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("refused:") and "planted" in p.stdout and "batch" in p.stdout


def test_the_check_catches_a_copy_that_runs_another_law(tmp_path):
    # the batch simulation as it was: every law but the LQR built as the MPC
    root = _copy(tmp_path / "old")
    scen = root / "antisway" / "control" / "scenario.py"
    text = scen.read_text()
    old = ("        options = (mpc_options or {}) if BATCH_LAWS[controller] is MpcController else {}\n"
           "        return BATCH_LAWS[controller](*args, regulate=regulate, **options)")
    assert old in text
    scen.write_text(text.replace(old, (
        "        if controller == 'lqr':\n"
        "            return SwayController(*args, regulate=regulate)\n"
        "        return MpcController(*args, regulate=regulate, **(mpc_options or {}))")).replace(
        "    if controller not in CONTROLLERS:", "    if controller not in CONTROLLERS + ('planted',):"))
    (root / "crane.toml").write_text(EXAMPLE.read_text().replace('controller = "mpc"',
                                                                 'controller = "planted"', 1))
    p = _python(root, "-c", BATCH, mark=tmp_path / "mark")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("built: MpcController")  # what the test above would catch
