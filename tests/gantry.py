"""The example gantry that the runtime controller's tests drive: its crane file, its
runtime design, whether a C compiler is there for the C twin, and scratch folders for it."""
import atexit
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from antisway.export.compiled import compiler
from antisway.cranefile.reader import load
from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import RUNTIME_STATUS

EXAMPLE = Path(__file__).parent.parent / "examples" / "gantry-hoisting.toml"
HAS_CC = compiler() is not None
needs_cc = pytest.mark.skipif(not HAS_CC, reason="no C compiler (cc or gcc) on PATH")


@pytest.fixture(scope="module")
def cf():
    return load(EXAMPLE)


@pytest.fixture(scope="module")
def rd(cf):
    return runtime_design_of(cf)


def has(status, name):
    """Whether each status word has the bit ``name``."""
    return (np.asarray(status) & RUNTIME_STATUS[name]) != 0


def scratch(prefix="antisway-test-") -> str:
    """A new folder for compiled twins a module keeps loaded, removed when the process ends
    (pytest's own temporary folders are per test or per fixture scope)."""
    path = tempfile.mkdtemp(prefix=prefix)
    atexit.register(shutil.rmtree, path, True)
    return path
