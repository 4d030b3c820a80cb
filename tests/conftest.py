"""Test-wide settings: under CI (CI=true) hypothesis runs derandomized, so a landing run is
reproducible; local runs keep exploring new examples (and replay failures from .hypothesis)."""

import os
import sys
from pathlib import Path

from hypothesis import settings

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the tests' shared helpers (_meshes, ...)

settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")
