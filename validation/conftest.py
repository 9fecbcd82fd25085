"""Shared fixtures: the devices under test and structured test foveas.

The suite per device, the way pyopencl's tests take ``ctx_factory``: every device test runs once
on each device that ``FOVEACL_TEST_DEVICES`` names (comma-separated specs of
:func:`foveacl.open_device`: ``pocl``, ``intel``, ``fpga``, ``P:D``, a name; default ``pocl``, the
embedded device).  A device test is one that takes the ``device`` fixture, or lives in a module
marked ``pytestmark = pytest.mark.usefixtures("on_device")``; while it runs, the device under test
is the default device (``PYOPENCL_CTX``, which the command-line subprocesses inherit too).
"""

from __future__ import annotations

import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import pyopencl as cl
import pytest

from foveacl import default_device, open_device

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


TEST_DEVICES = tuple(
    spec.strip() for spec in os.environ.get("FOVEACL_TEST_DEVICES", "pocl").split(",") if spec
)
"""The devices every device test runs on."""


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "device_spec" in metafunc.fixturenames:
        metafunc.parametrize("device_spec", TEST_DEVICES, ids=TEST_DEVICES, scope="session")


REMARKS_ONLY = r"(?s)(?!.*\bwarning\b)"
"""Compiler output without a warning line passes (Intel's compilers remark on every build what they
vectorised); a warning still fails the test (setup.cfg makes CompilerWarning an error)."""


@pytest.fixture
def on_device(device_spec, monkeypatch):
    """The device under test, made the default device for the test."""
    monkeypatch.setenv("PYOPENCL_CTX", device_spec)
    monkeypatch.setenv("PYOPENCL_COMPILER_OUTPUT", "1")  # the log in the warning, for REMARKS_ONLY
    # pytest restores the warning filters after each test
    warnings.filterwarnings("ignore", REMARKS_ONLY, cl.CompilerWarning)
    opened = open_device(device_spec)
    assert default_device() is opened
    return opened


@pytest.fixture
def device(on_device):
    return on_device


def skip_unless(condition: bool, reason: str) -> None:
    """A capability skip: ``reason`` says what the device under test lacks."""
    if not condition:
        pytest.skip(reason)


def folder_files(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` by its path relative to it, with its bytes: a snapshot to
    compare a folder with, before and after a run or against another folder."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
