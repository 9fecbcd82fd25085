"""Fuzzing the readers of untrusted input: random and mutated input raises only foveacl's
documented errors (:class:`foveacl.FoveaclError` and its kinds), never a crash or an exception
from inside a dependency (issue 13).

Readers: the ISA decoder and assembler, the program loader, the frame reader, the MOTChallenge
result and ground-truth parsers (our sequence folders and the AOT JSON), TOML parameter and sweep
files, and the rig JSON.  Each is fed random input and valid input mutated byte by byte
(:func:`mutated`).  The budget is fixed (:data:`FUZZ`: examples per test, a deadline per example,
derandomised so that a CI run is reproducible); the suite takes well under a minute.
"""

from __future__ import annotations

import contextlib
import json
import math

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foveacl.detect.params import FoveaParams
from foveacl.errors import FoveaclError
from foveacl.evaluation.groundtruth import load_aot, load_sequence
from foveacl.evaluation.results import load_results
from foveacl.evaluation.sweep import plan
from foveacl.frontend.rig import CameraRig
from foveacl.io.frames import open_frames
from foveacl.isa import PROGRAMS, Instruction, assemble, decode, load_program
from foveacl.parameters import detector_defaults, load_params, split_params
from foveacl.track.params import TrackerParams

FUZZ = settings(
    max_examples=200,
    deadline=2000,  # ms per example: a reader that hangs fails
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    database=None,
)
"""The fixed budget of every fuzz test."""


def mutated(seed: bytes) -> st.SearchStrategy[bytes]:
    """``seed`` with up to 8 random edits: bytes deleted, inserted or replaced, a slice repeated."""
    edit = st.tuples(
        st.sampled_from(("delete", "insert", "replace", "repeat")),
        st.floats(0, 1),
        st.binary(min_size=1, max_size=4),
    )

    def apply(edits: list[tuple[str, float, bytes]]) -> bytes:
        data = bytearray(seed)
        for kind, where, new in edits:
            at = int(where * len(data))
            if kind == "delete":
                del data[at : at + len(new)]
            elif kind == "insert":
                data[at:at] = new
            elif kind == "replace":
                data[at : at + len(new)] = new
            else:
                data[at:at] = data[at : at + 16 * len(new)]
        return bytes(data)

    return st.lists(edit, max_size=8).map(apply)


def mutated_text(seed: bytes) -> st.SearchStrategy[bytes]:
    """:func:`mutated`, kept valid UTF-8 (for the readers that take text only, see
    :func:`test_ground_truth_that_is_not_text`)."""
    return mutated(seed).map(lambda data: data.decode(errors="replace").encode())


def documented_errors_only(call) -> None:
    """Run ``call``; a FoveaclError is a documented answer, anything else fails the test."""
    with contextlib.suppress(FoveaclError):
        call()


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


# -- the instruction set ----------------------------------------------------------------------


@FUZZ
@given(st.lists(st.one_of(st.integers(-(2**70), 2**70), st.integers(0, 2**64 - 1)), max_size=4))
def test_decoding_any_words(words):
    documented_errors_only(lambda: [str(i) and i.encode() for i in decode(words)])


@FUZZ
@given(st.lists(st.one_of(st.floats(), st.text(max_size=3), st.none(), st.booleans()), max_size=3))
def test_decoding_words_of_other_types(words):
    documented_errors_only(lambda: decode(words))


@FUZZ
@given(st.text(max_size=200))
def test_assembling_random_text(text):
    documented_errors_only(lambda: assemble(text))


PROGRAM_TEXT = (PROGRAMS / "paper.fovea").read_bytes()


@FUZZ
@given(mutated(PROGRAM_TEXT))
def test_assembling_mutated_programs(data):
    documented_errors_only(lambda: assemble(data.decode(errors="replace")))


@FUZZ
@given(st.sampled_from(["gray.threshold", "gray.edge", "gray.diffusion", "gray.mul_imm"]),
       st.one_of(st.floats(), st.integers(-(2**70), 2**70), st.text(max_size=4)))  # fmt: skip
def test_encoding_instructions_with_any_immediate(opcode, immediate):
    target = 0 if opcode != "gray.threshold" else 1
    documented_errors_only(lambda: Instruction(opcode, (0,), target, immediate).encode())


@FUZZ
@given(mutated(PROGRAM_TEXT))
def test_loading_mutated_program_files(scratch, data):
    path = scratch / "program.fovea"
    path.write_bytes(data)
    documented_errors_only(lambda: load_program(str(path)))


@FUZZ
@given(st.text(max_size=300))
def test_loading_a_program_by_any_name(name):
    documented_errors_only(lambda: load_program(name))


# -- frames -----------------------------------------------------------------------------------


def _image(suffix: str, shape: tuple[int, ...]) -> bytes:
    pixels = np.arange(np.prod(shape), dtype=np.uint8).reshape(shape)
    return cv2.imencode(suffix, pixels)[1].tobytes()


IMAGES = [_image(".png", (6, 8)), _image(".png", (6, 8, 3)), _image(".jpg", (8, 8)),
          _image(".bmp", (5, 7))]  # fmt: skip


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(range(len(IMAGES))), st.data()), min_size=1, max_size=4))
def test_reading_folders_of_mutated_frames(scratch, frames):
    folder = scratch / "frames"
    folder.mkdir(exist_ok=True)
    for old in folder.iterdir():
        old.unlink()
    for index, (kind, data) in enumerate(frames):
        suffix = (".png", ".png", ".jpg", ".bmp")[kind]
        (folder / f"{index:03d}{suffix}").write_bytes(data.draw(mutated(IMAGES[kind])))
    documented_errors_only(lambda: list(open_frames(folder)))


def test_a_frame_whose_header_opencv_refuses_is_skipped(scratch):
    """Found by the fuzzer: a BMP claiming 2**30 rows makes cv2.imread raise, not return None."""
    folder = scratch / "huge"
    folder.mkdir()
    header = bytearray(IMAGES[3])
    header[22:26] = (2**30).to_bytes(4, "little")  # biHeight
    (folder / "1.bmp").write_bytes(bytes(header))
    (folder / "2.png").write_bytes(IMAGES[0])
    source = open_frames(folder)
    assert [number for number, _ in source] == [2]
    assert "1.bmp: cannot be decoded" in source.skipped[0].reason


# -- results and ground truth -----------------------------------------------------------------

MOT_ROWS = b"1,1,10,12,4,3,0.9,-1,-1,-1\n2,1,11,12,4,3,1,-1,-1,-1\n3,2,40.5,7,2,2\n"


@FUZZ
@given(mutated(MOT_ROWS))
def test_reading_mutated_result_files(scratch, data):
    path = scratch / "s.txt"
    path.write_bytes(data)
    documented_errors_only(lambda: load_results(path, 5))


@FUZZ
@given(st.binary(max_size=200))
def test_reading_random_result_files(scratch, data):
    path = scratch / "r.txt"
    path.write_bytes(data)
    documented_errors_only(lambda: load_results(path, 5))


META = json.dumps({
    "fps": 10, "camera": {"width": 8, "height": 6},
    "frames": [{"range": 900.0 - 10 * k, "time_to_collision": 9.0 - 0.1 * k} for k in range(3)],
}).encode()  # fmt: skip


@pytest.fixture(scope="module")
def sequence(scratch):
    folder = scratch / "sequence"
    (folder / "img").mkdir(parents=True)
    (folder / "gt").mkdir()
    for index in range(3):
        (folder / "img" / f"{index + 1:06d}.png").write_bytes(IMAGES[0])
    return folder


@FUZZ
@given(mutated_text(META), mutated(MOT_ROWS))
def test_reading_mutated_sequence_folders(sequence, meta, rows):
    (sequence / "meta.json").write_bytes(meta)
    (sequence / "gt" / "gt.txt").write_bytes(rows)
    documented_errors_only(lambda: load_sequence(sequence))


AOT = json.dumps({"metadata": {}, "samples": {"f1": {
    "metadata": {"fps": 10.0, "resolution": {"width": 8, "height": 6}},
    "entities": [
        {"img_name": "1000f1.png", "blob": {"frame": 1, "range_distance_m": 800},
         "id": "Airplane1", "bb": [1, 1, 3, 2]},
        {"img_name": "1001f1.png", "blob": {"frame": 2}},
    ],
}}}).encode()  # fmt: skip


@FUZZ
@given(mutated_text(AOT))
def test_reading_mutated_aot_ground_truth(scratch, data):
    path = scratch / "groundtruth.json"
    path.write_bytes(data)
    documented_errors_only(lambda: load_aot(path))


@pytest.mark.parametrize("name", ["meta.json", "groundtruth.json"])
def test_ground_truth_that_is_not_text(sequence, scratch, name):
    if name == "meta.json":
        (sequence / "meta.json").write_bytes(b"\x80" + META)
        (sequence / "gt" / "gt.txt").write_bytes(MOT_ROWS)
        documented_errors_only(lambda: load_sequence(sequence))
    else:
        (scratch / name).write_bytes(b"\x80" + AOT)
        documented_errors_only(lambda: load_aot(scratch / name))


JSON_SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(), st.text(max_size=8)
)
JSON_VALUES = st.recursive(
    JSON_SCALARS,
    lambda children: (
        st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=8), children, max_size=3)
    ),
    max_leaves=8,
)


@FUZZ
@given(st.dictionaries(st.sampled_from(["samples", "metadata", "f1", "entities"]), JSON_VALUES))
def test_reading_random_aot_documents(scratch, document):
    path = scratch / "groundtruth.json"
    path.write_text(json.dumps(document))
    documented_errors_only(lambda: load_aot(path))


# -- parameter files, sweeps, rigs ------------------------------------------------------------


def toml_value(value: object) -> str:
    """A TOML literal for a generated value (TOML writes NaN and infinity as nan and inf)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return json.dumps(value)


PARAMETER_NAMES = sorted({*detector_defaults("foveacl"), *detector_defaults("cmo"), "nosuch"})
TOML_VALUES = st.one_of(
    st.booleans(), st.integers(-(2**63), 2**63 - 1), st.floats(), st.text(max_size=8),
    st.lists(st.one_of(st.integers(-5, 50), st.floats(-5, 50)), max_size=3),
)  # fmt: skip


@FUZZ
@given(st.sampled_from(["foveacl", "cmo"]),
       st.dictionaries(st.sampled_from(PARAMETER_NAMES), TOML_VALUES, max_size=4))  # fmt: skip
def test_parameter_files_of_any_names_and_values(scratch, detector, values):
    path = scratch / "p.toml"
    path.write_text("".join(f"{name} = {toml_value(v)}\n" for name, v in values.items()))
    documented_errors_only(lambda: split_params(detector, load_params(path)))


@FUZZ
@given(mutated(b'a = 2.0\nmax_coast = 10\nmode = "fused"\nprogram = "detect"\n'))
def test_mutated_parameter_files(scratch, data):
    path = scratch / "p.toml"
    path.write_bytes(data)
    documented_errors_only(lambda: split_params("foveacl", load_params(path)))


SWEEP = (b'detector = "cmo"\n[params]\nmax_coast = 5\n[grid]\nthreshold = [12.0, 40.0]\n'
         b'[baseline]\ndetector = "foveacl"\nmax_ring_std = 7.5\n')  # fmt: skip


@FUZZ
@given(mutated(SWEEP))
def test_mutated_sweep_files(scratch, data):
    path = scratch / "s.toml"
    path.write_bytes(data)
    documented_errors_only(lambda: plan(sweep_file=path))


@FUZZ
@given(st.dictionaries(st.sampled_from(["detector", "params", "grid", "baseline", "other"]),
                       st.one_of(TOML_VALUES, st.dictionaries(
                           st.sampled_from([*PARAMETER_NAMES, "detector"]), TOML_VALUES,
                           max_size=3))))  # fmt: skip
def test_sweep_files_of_any_tables(scratch, document):
    lines = [f"{key} = {toml_value(v)}" for key, v in document.items() if not isinstance(v, dict)]
    for table, values in document.items():
        if isinstance(values, dict):
            lines += [f"[{table}]", *(f"{k} = {toml_value(v)}" for k, v in values.items())]
    path = scratch / "s.toml"
    path.write_text("\n".join(lines) + "\n")
    documented_errors_only(lambda: plan(sweep_file=path))


RIG = CameraRig().to_json().encode()
RIG_FIELDS = [*json.loads(RIG), "lens"]


@FUZZ
@given(mutated(RIG))
def test_mutated_rig_files(scratch, data):
    path = scratch / "rig.json"
    path.write_bytes(data)
    documented_errors_only(lambda: CameraRig.from_json(path))


@FUZZ
@given(st.one_of(st.dictionaries(st.sampled_from(RIG_FIELDS), JSON_VALUES), JSON_VALUES))
def test_rig_files_of_any_fields_and_values(scratch, document):
    path = scratch / "rig.json"
    path.write_text(json.dumps(document))
    documented_errors_only(lambda: CameraRig.from_json(path))


@FUZZ
@given(st.sampled_from([FoveaParams, TrackerParams]),
       st.dictionaries(st.sampled_from(PARAMETER_NAMES), TOML_VALUES, max_size=3))  # fmt: skip
def test_parameter_records_made_in_code(record, values):
    known = {name: value for name, value in values.items() if name in record.__dataclass_fields__}
    documented_errors_only(lambda: record(**known))
