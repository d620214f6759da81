import os
import tempfile

import matplotlib

matplotlib.use("Agg")

from hypothesis import settings

# "ci" (the default) draws the same examples every run, so a submission's result does not
# depend on luck; "explore" draws new ones and more of them, for looking for trouble.
settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.register_profile("explore", max_examples=300, deadline=None)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# results antisway caches (the limits a law was shown to hold) go to a directory of the
# test run's own, never the user's cache
os.environ["ANTISWAY_CACHE"] = tempfile.mkdtemp(prefix="antisway-cache-")
