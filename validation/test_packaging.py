"""A normal (non-editable) install ships the kernels: build the wheel, install it, run an op."""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

SMOKE = """
import sys, numpy as np, cv2
import foveacl
from foveacl import gray
from foveacl.runtime.kernel_cache import kernel_root
assert foveacl.__file__.startswith(sys.prefix), foveacl.__file__
assert str(kernel_root()).startswith(sys.prefix), kernel_root()
x = np.random.default_rng(0).integers(0, 256, (2, 128, 128)).astype(np.float32)
ref = np.stack([cv2.blur(f, (3, 3), borderType=cv2.BORDER_REPLICATE) for f in x])
assert np.array_equal(gray.local_average(x), ref)
from foveacl.isa import load_program
from foveacl.scheduler import SoftCore
core = SoftCore(x)
report = core.run(load_program("paper"), "fused")
assert report.ops("binary") == 2 * 50
from foveacl.frontend.preprocessor import Preprocessor
frame = np.random.default_rng(1).integers(0, 256, (100, 150)).astype(np.uint8)
assert Preprocessor(150, 100, g=0.0, adapt=False).run(frame).batch.count >= 1
print("installed kernels at", kernel_root())
"""


@pytest.mark.slow
def test_wheel_installs_and_runs_an_op(tmp_path):
    wheels = tmp_path / "wheels"
    source = tmp_path / "source"  # the checkout without what git ignores (an old build/)
    tracked = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        check=True,
        capture_output=True,
        text=True,
        cwd=ROOT,
    ).stdout.split("\0")
    for name in filter(None, tracked):
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, source / name)
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "--wheel-dir",
            str(wheels),
            str(source),
        ],
        check=True,
        capture_output=True,
        cwd=tmp_path,
    )
    (wheel,) = wheels.glob("foveacl-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    top_level = {
        name.split("/")[0] for name in names if not name.split("/")[0].endswith(".dist-info")
    }
    assert top_level == {"foveacl"}, top_level  # one import name, the project's
    for shipped in ("foveacl/kernels/common/foveacl.h", "foveacl/kernels/binary/erode.cl",
                    "foveacl/kernels/softcore/fused.cl", "foveacl/programs/paper.fovea",
                    "foveacl/kernels/preproc/frame.h", "foveacl/kernels/preproc/contrast.cl",
                    "foveacl/kernels/dma/cutout.cl"):  # fmt: skip
        assert shipped in names, shipped

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    # the dependencies come from this environment; foveacl itself only from the wheel
    Path(site, "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--no-deps",
            "--no-index",
            str(wheel),
        ],
        check=True,
        capture_output=True,
    )
    done = subprocess.run([python, "-c", SMOKE], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    console = subprocess.run(
        [venv / "bin" / "foveacl", "devices"], capture_output=True, text=True, cwd=tmp_path
    )
    assert console.returncode == 0 and "Portable Computing Language" in console.stdout
