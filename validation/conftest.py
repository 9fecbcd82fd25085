"""Shared fixtures: the device under test and structured test foveas."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

from foveacl import default_device

REQUIRE_TOOLS = os.environ.get("FOVEACL_REQUIRE_TOOLS") == "1"
"""Set by .ci/run: a missing external tool (oclgrind, clang) fails its test instead of skipping."""


def require_tool(name: str) -> str:
    """The path of an external tool; skips (or, in CI, fails) when it is not installed."""
    path = shutil.which(name)
    if path is None:
        message = f"{name} is not installed (apt-get install {name}); .ci/run installs it"
        if REQUIRE_TOOLS:
            pytest.fail(message)
        pytest.skip(message)
    return path


@pytest.fixture(scope="session")
def device():
    return default_device()


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
