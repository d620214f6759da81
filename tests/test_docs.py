"""The documentation builds with warnings as errors, and the guide's examples run."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
# the build writes the gallery into docs/: one worker builds it, the others leave it alone
pytestmark = pytest.mark.xdist_group("docs")
GUIDE = sorted((DOCS / "guide").glob("*.rst"))


EXAMPLES = sorted((DOCS.parent / "examples").glob("plot_*.py"))


@pytest.fixture(scope="module")
def html(tmp_path_factory):
    """The documentation built once, the gallery's examples run afresh (reduced sizes)."""
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    pytest.importorskip("sphinx_gallery")
    shutil.rmtree(DOCS / "gallery", ignore_errors=True)  # no cached example output
    out = tmp_path_factory.mktemp("docs") / "html"
    env = {**os.environ, "ANTISWAY_DOCS_QUICK": "1", "MPLBACKEND": "Agg"}
    run = subprocess.run([sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q",
                          "-b", "html", str(DOCS), str(out)],
                         capture_output=True, text=True, timeout=900, env=env)
    return run, out


def test_the_docs_build_without_a_warning(html):
    run, out = html
    assert run.returncode == 0, run.stderr[-3000:]
    page = (out / "api" / "models.html").read_text()
    assert "PendulumChain" in page and "Parameters" in page  # docstrings reached the page


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
def test_every_gallery_example_ran_and_shows_its_figures(html, example):
    run, out = html
    assert run.returncode == 0, run.stderr[-3000:]
    page = (out / "gallery" / f"{example.stem}.html").read_text()
    figures = re.findall(rf'src="[^"]*sphx_glr_{example.stem}_\d+\.png"', page)
    assert len(figures) >= 1, f"{example.stem}: no figure on its page"
    for src in figures:
        name = re.search(r"sphx_glr_[\w]+\.png", src).group(0)
        assert (out / "_images" / name).stat().st_size > 5000  # a drawn figure, not a blank
    assert "Traceback" not in page


def test_the_guide_pages_show_figures(html):
    run, out = html
    assert run.returncode == 0, run.stderr[-3000:]
    for name in ("design", "identify", "plan", "sweep", "export", "control"):
        page = (out / "guide" / f"{name}.html").read_text()
        assert re.search(r'<img[^>]+src="[^"]*sphx_glr_plot_\d+_\w+_001\.png"', page), name
    index = (out / "gallery" / "index.html").read_text()
    assert len(re.findall(r"sphx_glr_plot_\d+_\w+_thumb\.png", index)) >= len(EXAMPLES)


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
              "antisway.plants.rigs", "antisway.plants.wind", "antisway.shapers.shaper",
              "antisway.shapers.families", "antisway.shapers.hump", "antisway.shapers.smoothers", "antisway.shapers.optimal",
              "antisway.shapers.catalogue", "antisway.shapers.residual", "antisway.shapers.digital",
              "antisway.shapers.streaming", "antisway.motion", "antisway.planning.plan", "antisway.planning.plan_request",
              "antisway.simulation.simulate", "antisway.simulation.metrics", "antisway.cranefile.reader", "antisway.cranefile.sections", "antisway.cranefile.sections.checks", "antisway.cranefile.sections.crane_section", "antisway.cranefile.sections.payload_section", "antisway.cranefile.sections.drive_section", "antisway.cranefile.sections.design_section", "antisway.cranefile.sections.controller_section", "antisway.cranefile.sections.correction_section", "antisway.cranefile.sections.plan_section", "antisway.cranefile.sections.sensor_section", "antisway.cranefile.sections.control_section", "antisway.cranefile.sections.log_section", "antisway.cranefile.design",
              "antisway.cranefile.design_report", "antisway.export.c_shaper", "antisway.identify.fit",
              "antisway.files", "antisway.progress", "antisway.study.boundary", "antisway.study.correction",
              "antisway.executors", "antisway.cranefile.sweep", "antisway.rope_following",
              "antisway.study.hoisting", "antisway.plants.spatial", "antisway.simulation.spatial_sim",
              "antisway.simulation.stepping", "antisway.simulation.response", "antisway.shapers.following",
              "antisway.shapers.following_kernel",
              "antisway.plants.rigged", "antisway.identify.logs", "antisway.identify.periodogram",
              "antisway.identify.frames", "antisway.identify.windows", "antisway.identify.from_log",
              "antisway.identify.drive_lag",
              "antisway.control.profile", "antisway.control.runtime",
              "antisway.control.runtime_simulation", "antisway.control.shift",
              "antisway.control.sensor_sampling", "antisway.control.runtime_build",
              "antisway.control.drive_scenario", "antisway.control.runtime_laws",
              "antisway.control.margins", "antisway.control.plan_tables",
              "antisway.control.two_axes", "antisway.control.two_axes_simulation",
              "antisway.control.two_axes_coupling", "antisway.study.two_axes_part",
              "antisway.export.c_runtime", "antisway.export.compiled", "antisway.export.c_two_axes", "antisway.export.c_names",
              "antisway.export.compiled_two_axes", "antisway.export.st_model",
              "antisway.export.st_shaper", "antisway.planning.sensitivity",
              "antisway.planning.programme", "antisway.control.mpc_solver",
              "antisway.control.mpc_kernels", "antisway.control.runtime_kernels",
              "antisway.control.observer_kernels", "antisway.control.regulator_kernels",
              "antisway.control.compiled_kernels", "antisway.control.hoist_kernel",
              "antisway.control.encoder_kernels", "antisway.control.trolley_kernel",
              "antisway.export.one_source", "antisway.export.st_mpc", "antisway.export.c_mpc"]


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


def test_the_export_guide_lists_every_status_bit_of_the_controller():
    from antisway.control.runtime import RUNTIME_STATUS

    text = (DOCS / "guide" / "export.rst").read_text()
    rows = dict(re.findall(r"\* - ``([a-z_]+)``\n\s+- (\d+)", text))
    assert {k: int(v) for k, v in rows.items()} == {k: v for k, v in RUNTIME_STATUS.items() if v}


def test_no_gallery_page_prints_an_object_repr(html):
    from page_checks import object_reprs

    run, out = html
    assert run.returncode == 0, run.stderr[-3000:]
    pages = sorted((out / "gallery").glob("plot_*.html"))
    assert len(pages) == len(EXAMPLES)
    found = {p.name: object_reprs(p.read_text()) for p in pages}
    assert not any(found.values()), found


def test_the_object_repr_check_catches_a_printed_legend():
    from page_checks import object_reprs

    planted = '<pre>&lt;matplotlib.legend.Legend object at 0x7f3a2c1d9e50&gt;</pre>'
    assert object_reprs(planted) == ["<matplotlib.legend.Legend object at 0x7f3a2c1d9e50>"]
    assert object_reprs("<pre>at 0x10 the object</pre>") == []
