"""The documentation builds with warnings as errors, and the guide's examples run."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
GUIDE = sorted((DOCS / "guide").glob("*.rst"))


def test_the_docs_build_without_a_warning(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    run = subprocess.run([sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q",
                          "-b", "html", str(DOCS), str(tmp_path / "html")],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    page = (tmp_path / "html" / "api" / "models.html").read_text()
    assert "PendulumChain" in page and "Parameters" in page  # docstrings reached the page


def _examples(page: Path):
    blocks = re.findall(r"\.\. code-block:: python\n\n((?:    .*\n|\n)+)", page.read_text())
    return [re.sub(r"^    ", "", b, flags=re.M) for b in blocks]


@pytest.mark.parametrize("page", [p for p in GUIDE if p.stem != "reproduce"], ids=lambda p: p.stem)
def test_the_guide_examples_run(page, monkeypatch):
    # reproduce's example is the whole study; tests/test_study.py runs it at a small size
    monkeypatch.chdir(DOCS.parent)
    for code in _examples(page):
        exec(compile(code, str(page), "exec"), {})


def test_every_workflow_has_a_page():
    assert {p.stem for p in GUIDE} >= {"reproduce", "design", "export", "identify", "plan", "sweep"}
    index = (DOCS / "index.rst").read_text()
    assert all(f"guide/{p.stem}" in index for p in GUIDE)


#: The modules of the API reference; every public function and class in them documents
#: its parameters and what it returns in numpydoc sections.
DOCUMENTED = ["antisway.plants.chain", "antisway.plants.point_mass", "antisway.plants.slender",
              "antisway.plants.registry", "antisway.wind", "antisway.shapers.shaper",
              "antisway.shapers.families", "antisway.shapers.hump", "antisway.shapers.smoothers", "antisway.shapers.optimal",
              "antisway.shapers.registry", "antisway.shapers.residual", "antisway.shapers.digital",
              "antisway.shapers.streaming", "antisway.motion", "antisway.plan",
              "antisway.simulate", "antisway.metrics", "antisway.config", "antisway.design",
              "antisway.design_report", "antisway.export_c", "antisway.identify",
              "antisway.files", "antisway.progress", "antisway.boundary", "antisway.correction",
              "antisway.executors", "antisway.sweep", "antisway.rope_following",
              "antisway.study.hoisting", "antisway.plants.spatial", "antisway.spatial_sim",
              "antisway.stepping", "antisway.response", "antisway.shapers.following",
              "antisway.plants.rigged", "antisway.logs", "antisway.periodogram"]


def _public(module_name):
    import importlib
    import inspect

    mod = importlib.import_module(module_name)
    for name, obj in vars(mod).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module_name:
            continue
        if inspect.isfunction(obj) or inspect.isclass(obj):
            yield f"{module_name}.{name}"


@pytest.mark.parametrize("module_name", DOCUMENTED)
def test_public_docstrings_have_numpydoc_sections(module_name):
    validate = pytest.importorskip("numpydoc.validate").validate
    missing = []
    for qualname in _public(module_name):
        codes = {code for code, _ in validate(qualname)["errors"]}
        # PR01: a parameter left undocumented; RT01: no Returns section
        if codes & {"PR01", "RT01", "GL08"}:
            missing.append((qualname, sorted(codes & {"PR01", "RT01", "GL08"})))
    assert not missing, missing
