"""The foveacl command line."""

from __future__ import annotations

import json

import pytest

from foveacl.cli import main

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES


def test_devices_lists_pocl(capsys):
    assert main(["devices"]) == 0
    out = capsys.readouterr().out
    assert "Portable Computing Language" in out and "0:0" in out and "KiB" in out


def test_devices_json(capsys):
    assert main(["devices", "--json"]) == 0
    devices = json.loads(capsys.readouterr().out)
    assert devices[0]["spec"] == "0:0" and devices[0]["local_memory_bytes"] > 0


def test_ops_table_checks_every_op(capsys):
    assert main(["ops", "--batch", "4", "--min-time", "0.001"]) == 0
    out = capsys.readouterr().out
    for op in ("gray.local_average", "gray.edge(135)", "binary.reconstruct", "binary.logic_not"):
        assert op in out
    assert " NO " not in out
    assert "109,227" in out and "860" in out  # the cycle model's gray and binary op times


def test_ops_json(capsys):
    assert main(["ops", "--batch", "2", "--min-time", "0.001", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["batch"] == 2 and all(row["matches_reference"] for row in table["ops"])
    assert all(row["ns_per_fovea_op"] > 0 for row in table["ops"])


def test_unknown_device_is_a_clear_error(capsys):
    assert main(["ops", "--device", "no-such-device"]) == 2
    assert "no OpenCL platform or device matches 'no-such-device'" in capsys.readouterr().err
