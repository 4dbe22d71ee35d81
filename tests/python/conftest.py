"""Shared fixtures of the Python tests (run by scripts/test.sh after ctest).

The bit-equality tests run the CLI of the CMake build, `unstuck detect`, found through the
UNSTUCK_BIN environment variable. Without it they are skipped, unless UNSTUCK_REQUIRE_BIN is set
(scripts/test.sh sets both), when they fail instead.
"""

from __future__ import annotations

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def unstuck_bin() -> pathlib.Path:
    path = os.environ.get("UNSTUCK_BIN")
    if not path:
        if os.environ.get("UNSTUCK_REQUIRE_BIN"):
            pytest.fail("UNSTUCK_BIN is not set (the unstuck CLI of the CMake build)")
        pytest.skip("UNSTUCK_BIN is not set (the unstuck CLI of the CMake build)")
    binary = pathlib.Path(path)
    if not binary.is_file() or not os.access(binary, os.X_OK):
        pytest.fail(f"UNSTUCK_BIN={path}: not an executable file")
    return binary
