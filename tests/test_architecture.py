"""The layout rules of the README (checked by tests/architecture.py, which proves it can fail on
planted copies), and every registered plant run through the whole interface."""
import shutil
from pathlib import Path

import architecture
import numpy as np
import pytest
import scipy.linalg

from antisway import PLANTS, build_plant
from antisway.motion import TrapezoidalMove
from antisway.simulation.simulate import simulate

SRC = Path(__file__).resolve().parents[1] / "src" / "antisway"
README = SRC.parents[1] / "README.md"


# --- the layout rules (tests/architecture.py), on the package and on planted copies ----------

LAYERS = architecture.layers_from_readme(README.read_text())


def test_the_readme_declares_the_layers_of_every_module():
    assert LAYERS["plants"] < LAYERS["shapers"] < LAYERS["motion"] < LAYERS["simulation"] < \
        LAYERS["planning"] < LAYERS["study"] < LAYERS["cli"]
    names = {p.stem if p.is_file() else p.name for p in SRC.iterdir()
             if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").exists()}
    assert set(LAYERS) == names  # no module left out, and no name of a module that is not there


def test_the_package_keeps_every_layout_rule():
    found = list(architecture.imports(SRC))
    assert len(found) > 300 and sum(i.in_function for i in found) >= 10  # the walk sees them
    assert architecture.violations(SRC, LAYERS) == []


def test_no_published_number_is_typed_outside_the_paper_module():
    long, named = architecture.published(SRC / "study" / "paper.py")
    assert {2657, 1.1309, 51.6, 62.1822} <= long  # the scan itself works
    assert (10.0, {"boundary", "threshold"}) in named
    assert architecture.retyped_numbers(SRC) == []


def test_core_never_imports_study_or_cli():
    for imp in architecture.imports(SRC):
        if imp.module.startswith(("antisway.study", "antisway.cli")) or imp.module == "antisway.__main__":
            continue
        assert not imp.target.startswith(("antisway.study", "antisway.cli")), imp


def _planted(tmp_path, edits, new_files=()):
    """A copy of the package with ``edits`` ((file, old text or None to append, new text))."""
    root = tmp_path / "antisway"
    shutil.copytree(SRC, root, ignore=shutil.ignore_patterns("__pycache__"))
    for rel, text in new_files:
        (root / rel).write_text(text)
    for rel, old, new in edits:
        path = root / rel
        text = path.read_text()
        if old is None:
            text += "\n" + new + "\n"
        else:
            assert old in text, (rel, old)
            text = text.replace(old, new, 1)
        path.write_text(text)
    return root


FN = "\n\ndef _planted_helper():\n    {}\n    return None\n"

PLANTS_OF_EACH_KIND = {
    "cycle through an in-function import": (
        [("motion.py", None, FN.format("from .rope_following import follow_rope  # scipy"))],
        "import cycle: antisway.motion -> antisway.rope_following"),
    "plants -> simulate": (
        [("plants/chain.py", "from .base import",
          "from ..simulation.simulate import simulate\nfrom .base import")],
        "upward import: antisway.plants.chain (layer 2) imports antisway.simulation.simulate"),
    "plants -> shapers": (
        [("plants/chain.py", None, FN.format("from ..shapers import zvd  # scipy"))],
        "upward import: antisway.plants.chain (layer 2) imports antisway.shapers"),
    "a private module from outside its package": (
        [("simulation/simulate.py", "from ..plants.wind import Wind",
          "from ..plants.wind import Wind\nfrom ..plants._secret import X")],
        "private module: antisway.simulation.simulate imports antisway.plants._secret"),
    "a private name across modules": (
        [("cranefile/sweep.py", "from ..plants import REQUIRED, build_plant\n",
          "from ..plants import REQUIRED, build_plant\nfrom .reader import _known_tables\n")],
        "private name: antisway.cranefile.sweep takes _known_tables from antisway.cranefile.reader"),
    "a private name through a module": (
        [("cranefile/design.py", None, FN.format("return metrics._after_end_mask"))],
        "private name: antisway.cranefile.design uses metrics._after_end_mask"),
    "a concrete plant named outside plants/": (
        [("cranefile/design.py", None, "from ..plants import PointMassCrane" + FN.format(
            "isinstance(None, PointMassCrane)"))],
        "concrete plant: antisway.cranefile.design names PointMassCrane"),
    "an own module imported inside a function": (
        [("cranefile/design.py", None, FN.format("from ..simulation.metrics import peak_swing"))],
        "in-function import: antisway.cranefile.design imports antisway.simulation.metrics"),
    "a heavy import without its comment": (
        [("cranefile/design.py", None, FN.format("import pyarrow"))],
        "in-function import without a comment naming pyarrow: antisway.cranefile.design"),
    "a module without a layer": ([], "no layer: antisway.newthing"),
    "a module name used twice": ([], "repeated module name: response"),
    "a package's name hiding its module": (
        [("cranefile/__init__.py", None, "from .reader import load as design")],
        "shadowed module: antisway.cranefile.design"),
    "allowed values written out again": (
        [("cli/control.py", "choices=FEEDBACK_LAWS", 'choices=("lqr", "mpc")')],
        "allowed values listed twice: ['lqr', 'mpc'] in antisway.cli.control line"),
    "allowed values written out again in a membership test": (
        [("rope_following.py", "if mode not in ROPE_SOURCES:", 'if mode not in ("measured", "planned"):')],
        "allowed values listed twice: ['measured', 'planned']"),
}


@pytest.mark.parametrize("kind", sorted(PLANTS_OF_EACH_KIND))
def test_the_checker_catches_each_kind_of_violation(tmp_path, kind):
    edits, expected = PLANTS_OF_EACH_KIND[kind]
    extra = [("plants/_secret.py", "X = 1\n"), ("newthing.py", '"""A new module."""\n'),
             ("control/response.py", '"""A second response."""\n')]
    clean = architecture.violations(_planted(tmp_path / "clean", [], extra[:1]), LAYERS)
    assert clean == []
    new = extra[:1] + ([extra[1]] if kind.endswith("layer") else []) + \
        ([extra[2]] if kind.endswith("twice") else [])
    root = _planted(tmp_path / "planted", edits, new)
    found = architecture.violations(root, LAYERS)
    assert any(v.startswith(expected) for v in found), found


@pytest.mark.parametrize("edit, expected", [
    (("study/boundary.py", None, "THRESHOLD_DEG = 10.0"), "retypes the paper's 10.0 as THRESHOLD_DEG"),
    (("study/boundary.py", "def sweep(rope, payload, threshold_deg: float,",
      "def sweep(rope, payload, threshold_deg: float = 10,"), "as threshold_deg"),
    (("simulation/metrics.py", None, 'NOTE = "(paper 51.6 %)"'), "quotes the paper's 51.6"),
    (("simulation/metrics.py", None, "FACTOR = 1.1309"), "retypes the paper's 1.1309"),
    (("study/settings.py", "design_zetas: tuple = (DESIGN_ZETA, 0.0)",
      "design_zetas: tuple = (0.2, 0.0)"), "retypes the paper's 0.2 as design_zetas"),
])
def test_the_number_scan_catches_a_published_number_typed_again(tmp_path, edit, expected):
    root = _planted(tmp_path, [edit])
    found = architecture.retyped_numbers(root)
    assert any(expected in v for v in found), found


def test_tableau_equals_scipys_dop853():
    from scipy.integrate import DOP853

    from antisway import _dop853 as tab

    n = DOP853.n_stages
    assert tab.N_STAGES == n
    np.testing.assert_array_equal(tab.A, DOP853.A[:n, :n])
    np.testing.assert_array_equal(tab.B, DOP853.B)
    np.testing.assert_array_equal(tab.C, DOP853.C[:n])


# --- the plant contract ------------------------------------------------------------------------

@pytest.fixture(params=sorted(PLANTS), scope="module")
def plant(request):
    spec = PLANTS[request.param]
    return build_plant(request.param, 8.0, **spec.example)


def test_frequencies_and_shapes_solve_the_generalised_eigenproblem(plant):
    M = plant.mass_matrix()
    K = plant.g * np.diag(plant.gravity_moments())
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    om = plant.natural_frequencies()
    assert om.shape == (plant.n_modes,) and np.all(np.diff(om) > 0)
    np.testing.assert_allclose(om, np.sqrt(w2), rtol=1e-10)
    V = plant.mode_shapes()
    assert V.shape == (plant.n_links, plant.n_modes)
    np.testing.assert_allclose(V[0], 1.0)
    np.testing.assert_allclose(K @ V, M @ V * om**2, rtol=1e-9, atol=1e-9 * np.abs(K).max())


def test_linear_system_is_the_jacobian_of_rhs(plant):
    A, B = plant.linear_system()
    n = plant.n_states
    assert A.shape == (n, n) and B.shape == (n,)
    h = 1e-30
    J = np.column_stack([plant.rhs(1j * h * np.eye(n)[j], 0.0).imag / h for j in range(n)])
    np.testing.assert_allclose(J, A, rtol=1e-10, atol=1e-12 * np.abs(A).max())
    Bn = plant.rhs(np.zeros(n, complex), 1j * h).imag / h
    np.testing.assert_allclose(Bn, B, rtol=1e-10, atol=1e-10 * np.abs(B).max())
    np.testing.assert_array_equal(plant.rhs(np.zeros(n), 0.0), np.zeros(n))


def test_impulse_response_equals_the_matrix_exponential(plant):
    A, B = plant.linear_system()
    t = np.linspace(0, 12, 7)
    want = np.array([(scipy.linalg.expm(A * tk) @ B)[:plant.n_links] for tk in t]).T
    got = plant.impulse_response(t)
    np.testing.assert_allclose(got.theta1, want[0], atol=1e-10)
    np.testing.assert_allclose(got.theta2, want[-1], atol=1e-10)
    np.testing.assert_allclose(got.theta3, plant.payload_angle(*want), atol=1e-10)


def test_batches_flatten_take_and_scale_consistently(plant):
    big = plant.scaled(np.array([[0.8], [1.0], [1.25]]), np.array([0.9, 1.1]))
    assert big.shape == (3, 2)
    flat = big.flat(big.shape)
    assert flat.shape == (6,)
    one = flat.take([3])
    np.testing.assert_allclose(one.natural_frequencies()[0], big.natural_frequencies()[1, 1])
    np.testing.assert_allclose(big.scaled(1.0, 1.0).natural_frequencies(), big.natural_frequencies())
    assert flat.kernel_parameters().shape == (6, 5 * plant.n_links + 2)
    np.testing.assert_allclose(np.asarray(big.rope_length)[:, 0], 8.0 * np.array([0.8, 1.0, 1.25]))


def test_linear_and_nonlinear_simulations_agree_for_a_gentle_move(plant):
    cmd = TrapezoidalMove(0.5, 6.0, 2.0).command()
    lin = simulate(plant, cmd, 20.0, model="linear")
    non = simulate(plant, cmd, 20.0)
    peak = np.max(np.abs(lin.theta3))
    assert peak > 1e-4
    np.testing.assert_allclose(non.theta3, lin.theta3, atol=0.02 * peak)
    assert lin.angles.shape == (plant.n_links, lin.time.size)


def test_every_plant_satisfies_the_crane_protocol(plant):
    from antisway import Crane

    assert isinstance(plant, Crane)


def test_every_public_module_declares_its_public_names():
    import importlib
    import inspect

    for path in sorted(SRC.rglob("*.py")):
        if path.name.startswith("_") and path.name != "__init__.py":
            continue
        name = architecture.module_name(SRC, path)
        mod = importlib.import_module(name)
        assert hasattr(mod, "__all__"), f"{name} has no __all__"
        missing = [n for n in mod.__all__ if not hasattr(mod, n)]
        assert not missing, f"{name}.__all__ names what it lacks: {missing}"
        own = [n for n, obj in vars(mod).items() if not n.startswith("_") and
               (inspect.isfunction(obj) or inspect.isclass(obj)) and obj.__module__ == name]
        assert set(own) <= set(mod.__all__), f"{name}.__all__ leaves out {set(own) - set(mod.__all__)}"


# --- functions a reader can hold in mind -----------------------------------------------------

def test_no_function_is_longer_than_the_limit():
    assert architecture.long_functions(SRC) == {}


def test_the_length_check_catches_a_long_function_and_counts_its_docstring(tmp_path):
    body = "\n".join(f"        x{i} = {i}" for i in range(60))
    doc = '        """A planted function.\n\n' + "\n".join(f"        line {i}" for i in range(25)) \
        + '\n        """'
    planted = f"\n\nclass _Planted:\n    @staticmethod\n    def grown():\n{doc}\n{body}\n        return 0\n"
    root = _planted(tmp_path, [("motion.py", None, planted)])
    found = architecture.long_functions(root)
    assert found.get("antisway.motion:_Planted.grown", 0) > architecture.MAX_FUNCTION_LINES
    short = _planted(tmp_path / "short", [("motion.py", None, planted.replace(doc + "\n", ""))])
    assert "antisway.motion:_Planted.grown" not in architecture.long_functions(short)
