import os
import shutil
import tempfile
import uuid

import matplotlib

matplotlib.use("Agg")

from hypothesis import settings

# "ci" (the default) draws the same examples every run, so a submission's result does not
# depend on luck; "explore" draws new ones and more of them, for looking for trouble.
settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.register_profile("explore", max_examples=300, deadline=None)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

def _shared_dir(uid):
    return os.path.join(tempfile.gettempdir(), f"antisway-tests-{uid}")


# results antisway caches (the limits a law was shown to hold) go to a directory of the
# test run's own, never the user's cache; the workers of one run share it, and the parsed
# Structured Text (st_eval.parsed), so no worker repeats another's seconds of work
_RUN = os.environ.get("PYTEST_XDIST_TESTRUNUID")
_SHARED = _shared_dir(_RUN) if _RUN else tempfile.mkdtemp(prefix="antisway-tests-")
os.environ["ANTISWAY_CACHE"] = os.path.join(_SHARED, "cache")
os.environ["ANTISWAY_ST_PARSE_CACHE"] = os.path.join(_SHARED, "st-parse")


def pytest_configure(config):
    # the run's id chosen here, so the process that starts the workers knows their
    # directory and removes it at the end
    if not hasattr(config, "workerinput") and getattr(config.option, "testrunuid", "") is None:
        config.option.testrunuid = uuid.uuid4().hex


def pytest_unconfigure(config):
    if hasattr(config, "workerinput"):
        return  # the others may still be reading
    shutil.rmtree(_SHARED, ignore_errors=True)
    uid = getattr(config.option, "testrunuid", None)
    if uid:
        shutil.rmtree(_shared_dir(uid), ignore_errors=True)
