"""Frame-budget accounting, overrun policies, and the budget / run / trace commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

from foveacl.cli import main
from foveacl.isa import assemble, load_program
from foveacl.machine.cycle_model import FpgaModel, Stream
from foveacl.profiling.budget import FrameScheduler, measure_budget
from foveacl.profiling.samples import sample_foveas

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

THREE_HD = Stream.parse("3x1920x1080@16.6")
PAPER = load_program("paper")


def test_measured_budget_beside_the_model():
    budget = measure_budget(THREE_HD, PAPER, foveas=16, repeats=1)
    assert budget.gray_ops_per_fovea == 4 and budget.binary_ops_per_fovea == 50
    assert budget.fpga_model.foveas_per_frame == pytest.approx(45, abs=1)
    assert budget.fpga_model.gray_ops_per_s == pytest.approx(9155, rel=1e-3)
    assert budget.measured.gray_ops_per_s > 0 and budget.measured.foveas_per_frame > 0
    assert budget.measured.gray_ops_per_frame == pytest.approx(
        budget.measured.gray_ops_per_s * THREE_HD.frame_seconds
    )


def test_a_frame_within_budget():
    scheduler = FrameScheduler(THREE_HD, PAPER)
    core, report, frame = scheduler.process(sample_foveas(10).gray)
    assert frame.foveas_fit == 45 and frame.foveas_run == 10 and not frame.overrun
    assert frame.dropped == 0 and frame.late_seconds == 0
    assert 0 < frame.utilisation["gray"] < 1 and frame.measured_seconds
    assert core.count == 10 and report.ops("gray") == 40


def test_overrun_drop_policy_keeps_the_highest_ranked_foveas():
    model = FpgaModel()
    scheduler = FrameScheduler(THREE_HD, PAPER, model=model, policy="drop", mode="batched")
    foveas = sample_foveas(50).gray
    core, _report, frame = scheduler.process(foveas)
    assert frame.overrun and frame.foveas_fit == 45 and frame.foveas_run == 45
    assert frame.dropped == 5 and scheduler.overruns == 1
    np.testing.assert_array_equal(core.slot("g0").to_numpy(), foveas[:45])


def test_overrun_late_policy_runs_everything_and_says_how_late():
    scheduler = FrameScheduler(THREE_HD, PAPER, policy="late")
    _core, _report, frame = scheduler.process(sample_foveas(50).gray)
    assert frame.overrun and frame.foveas_run == 50 and frame.dropped == 0
    assert frame.late_seconds == pytest.approx(
        50 * 4 * FpgaModel().gray_op_seconds
        + 4 * FpgaModel().issue_seconds
        - THREE_HD.frame_seconds
    )


def test_unknown_policy():
    with pytest.raises(ValueError, match=r"policy: expected one of drop, late"):
        FrameScheduler(THREE_HD, PAPER, policy="hope")


def test_budget_command_json(capsys):
    assert main(["budget", "--stream", "3x1920x1080@16.6", "--program", "paper",
                 "--foveas", "8", "--json"]) == 0  # fmt: skip
    document = json.loads(capsys.readouterr().out)
    keys = {"gray_ops_per_s", "binary_ops_per_s", "gray_ops_per_frame", "binary_ops_per_frame",
            "foveas_per_frame"}  # fmt: skip
    assert set(document) == {"fpga_model", "measured"}
    assert set(document["fpga_model"]) == keys and set(document["measured"]) == keys
    assert document["fpga_model"]["foveas_per_frame"] == 45


def test_budget_command_table_and_bad_stream(capsys):
    assert main(["budget", "--stream", "4650x1280@20", "--program", "paper", "--foveas", "4"]) == 0
    assert "foveas/frame" in capsys.readouterr().out
    assert main(["budget", "--stream", "fast", "--program", "paper"]) == 2
    assert "stream: expected [COUNTx]WIDTHxHEIGHT@FPS" in capsys.readouterr().err


@pytest.mark.parametrize("mode", ["step", "batched", "fused"])
def test_run_command_stores_every_slot_and_flag(tmp_path, mode, capsys):
    foveas = sample_foveas(3).gray.astype(np.uint8)
    np.save(tmp_path / "in.npy", foveas)
    out = tmp_path / "out.npz"
    assert main(["run", "paper", "--foveas", str(tmp_path / "in.npy"), "--out", str(out),
                 "--mode", mode]) == 0  # fmt: skip
    stored = np.load(out)
    np.testing.assert_array_equal(stored["g0"], foveas)
    assert stored["b15"].shape == (3, 128, 128) and stored["flags_b1_black"].shape == (3,)
    assert not list(tmp_path.glob("*.partial"))


def test_run_command_bad_inputs(tmp_path, capsys):
    np.save(tmp_path / "small.npy", np.zeros((2, 64, 64), np.float32))
    assert main(["run", "paper", "--foveas", str(tmp_path / "small.npy"),
                 "--out", str(tmp_path / "o.npz")]) == 2  # fmt: skip
    assert "expected shape (N, 128, 128)" in capsys.readouterr().err
    assert main(["run", "paper", "--foveas", str(tmp_path / "none.npy"),
                 "--out", str(tmp_path / "o.npz")]) == 2  # fmt: skip
    assert "cannot read" in capsys.readouterr().err
    program = tmp_path / "bad.fovea"
    program.write_text("gray.abs g0 -> g9\n")
    np.save(tmp_path / "in.npy", np.zeros((1, 128, 128), np.float32))
    assert main(["run", str(program), "--foveas", str(tmp_path / "in.npy"),
                 "--out", str(tmp_path / "o.npz")]) == 2  # fmt: skip
    assert "slot 'g9' does not exist" in capsys.readouterr().err
    assert not (tmp_path / "o.npz").exists()


def test_trace_command_writes_model_and_measured_tracks(tmp_path, capsys):
    out = tmp_path / "trace.json"
    assert main(["trace", "paper", "--frames", "2", "--foveas", "4", "--out", str(out)]) == 0
    events = json.loads(out.read_text())["traceEvents"]
    names = {e["args"]["name"] for e in events if e["ph"] == "M"}
    assert {"FPGA model", "measured", "gray", "binary", "soft core"} <= names
    model = [e for e in events if e["ph"] == "X" and e["pid"] == 1 and e["cat"] == "gray"]
    measured = [e for e in events if e["ph"] == "X" and e["pid"] == 2]
    assert len(model) == 2 * 4 and len(measured) == 2 * 54
    assert all(e["dur"] > 0 for e in model + measured)
    frames = [e for e in events if e["ph"] == "i"]
    assert len(frames) == 2 * 2
    second = [e for e in model if e["args"]["frame"] == 2]
    assert min(e["ts"] for e in second) >= THREE_HD.frame_seconds * 1e6


def test_model_overlaps_the_gray_and_binary_units():
    """In the modelled trace a binary op may start while the gray unit is still busy."""
    from foveacl.profiling.trace import frame_events

    program = assemble("gray.threshold g0 -> b0 = 1\ngray.abs g0 -> g1\nbinary.not b0 -> b1\n")
    scheduler = FrameScheduler(THREE_HD, program, mode="step")
    _core, report, _frame = scheduler.process(np.zeros((2, 128, 128), np.float32))
    events = [e for e in frame_events(report, 1, 0.0, 0.5) if e["name"] != "issue"]
    gray_abs = next(e for e in events if e["name"].startswith("gray.abs"))
    binary_not = next(e for e in events if e["name"].startswith("binary.not"))
    assert binary_not["ts"] < gray_abs["ts"] + gray_abs["dur"]
