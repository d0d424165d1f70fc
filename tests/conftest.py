"""Shared fixtures. Plots render off-screen.

``SHEARER_DOE_REQUIRE_DATA=1`` (set by CI) turns a missing ``shared/data`` into a failure: the
tests on the real recordings then fail instead of skipping silently.
"""

import os
from pathlib import Path

import matplotlib as mpl
import pytest

mpl.use("Agg")

_CANDIDATES = [
    os.environ.get("SHEARER_DOE_SHARED_DATA", ""),
    Path(__file__).resolve().parents[2] / "shared" / "data",
    "/work/shared/data",
]


def pytest_sessionstart(session):
    if os.environ.get("SHEARER_DOE_REQUIRE_DATA") != "1":
        return
    if not any(c and Path(c).is_dir() for c in _CANDIDATES):
        raise pytest.UsageError(
            "SHEARER_DOE_REQUIRE_DATA=1 but shared/data was not found (looked in "
            f"{[str(c) for c in _CANDIDATES if c]}); set SHEARER_DOE_SHARED_DATA."
        )
