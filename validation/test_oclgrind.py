"""Every kernel once under Oclgrind, with its data-race and uninitialised-value checkers.

Oclgrind's exit status does not reflect what it found, so the tests read its log.  A negative
control proves that the log does catch a broken kernel.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from validation.conftest import require_tool

ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = re.compile(r"Invalid|race|divergence|uninitiali[sz]ed", re.IGNORECASE)

BROKEN = """
import numpy as np, pyopencl as cl
ctx = cl.create_some_context(interactive=False)
queue = cl.CommandQueue(ctx)
program = cl.Program(ctx, "__kernel void k(__global int *a) { a[get_global_id(0) + 1] = 1; }")
buffer = cl.Buffer(ctx, cl.mem_flags.READ_WRITE, 16)
program.build().k(queue, (4,), None, buffer)
queue.finish()
"""


def run_under_oclgrind(tmp_path: Path, *command: str) -> tuple[subprocess.CompletedProcess, str]:
    oclgrind = require_tool("oclgrind")
    log = tmp_path / "oclgrind.log"
    # room for a fused build with every slot local (Oclgrind's default is OpenCL's minimum, 32 KiB;
    # the opset also runs the fused program built for 32 KiB, its gray slots global)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OCLGRIND_LOCAL_MEM_SIZE": str(1 << 20)}
    env.pop("PYOPENCL_CTX", None)
    done = subprocess.run(
        [oclgrind, "--data-races", "--uninitialized", "--log", str(log), *command],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=900,
    )
    return done, log.read_text() if log.exists() else ""


@pytest.mark.slow
def test_the_whole_op_set_is_clean_under_oclgrind(tmp_path):
    done, log = run_under_oclgrind(tmp_path, sys.executable, "validation/oclgrind_opset.py")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "wrong: none" in done.stdout
    problems = [line for line in log.splitlines() if PROBLEMS.search(line)]
    assert not problems, "\n".join(problems[:20])


@pytest.mark.slow
def test_oclgrind_log_catches_a_broken_kernel(tmp_path):
    """Negative control: an out-of-bounds write must show up in the log that the test reads."""
    _done, log = run_under_oclgrind(tmp_path, sys.executable, "-c", BROKEN)
    assert PROBLEMS.search(log), log
