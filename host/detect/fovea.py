"""foveacl's detector: the paper's chain on the kernel suite, one frame at a time.

Per frame (paper sections 4.3 and 5; the unit that does each step in brackets):

1. preprocessing [preprocessor]: 7 x 7 contrast, edge-density and global adaptive threshold on
   its magnitude (``polarity`` ``both``: dark aircraft and sunlit ones; ``dark``, the paper's),
   candidate tiles, fovea placement, the K best foveas cut out [dma];
2. the fovea program ``host/programs/detect.fovea`` [gray, binary], fused by default: local
   background, residues of either polarity, thresholds at ``contrast``, then binary morphology that
   keeps the small singular objects and drops large ones and the fragments beside them (the
   soft-core mode as :func:`choose_mode` resolves ``mode`` for the device);
3. the objects of the program's result, labelled per fovea (8-connected) on the host [soft core];
4. the cloud-edge test [dma]: :func:`foveacl.detect.cloud_edge.ring_probe` on a circle around each
object,
   read from the frame memory (radius
   ``ring_radius``, or half the object's length plus ``ring_margin`` when that is larger); an
   object whose ring deviates by more than ``max_ring_std`` gray levels sits on a cloud edge and
   is dropped.  Its contrast is the 3 x 3 core's extreme minus the ring's mean;
5. detections in frame pixels; objects closer than ``merge_gap`` (one object in two overlapping
   foveas, the fragments of one aircraft) merged;
6. the background's motion around each detection [dma]: the frame memory keeps the last
   ``motion_frames`` frames, and :func:`foveacl.frontend.motion_probe.motion_probe` matches
   the background of each detection against the one ``motion_frames`` back (the tracker tells a
   cloud's fragment, which moves with its cloud, from an aircraft that holds its bearing).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from foveacl.detect.background import BackgroundProbe
from foveacl.detect.cloud_edge import ring_probe
from foveacl.detect.detection import Detection
from foveacl.detect.labelling import label_foveas
from foveacl.detect.params import FoveaParams
from foveacl.detect.stages import StageRecord
from foveacl.errors import InputValueError
from foveacl.frontend.frame_history import FrameHistory
from foveacl.frontend.motion_probe import motion_probe
from foveacl.frontend.preprocessor import Candidates, Preprocessor
from foveacl.isa import Instruction, load_program
from foveacl.runtime.batch import GrayBatch
from foveacl.runtime.device import DeviceContext, default_device
from foveacl.scheduler import SoftCore
from foveacl.softcore.fused_plan import plan_fused

STAGES = ("preprocess", "fovea_program", "labelling", "cloud_edge", "background")
"""Stages whose seconds :class:`FoveaDetector` accumulates, in the order they run."""


def choose_mode(mode: str, device: DeviceContext, program: list[Instruction]) -> dict[str, str]:
    """The soft-core mode the detector runs ``program`` in on ``device``, and why.

    ``auto`` is the fastest mode the device supports: ``fused`` (one launch a frame) where the
    PE kernels are single work-items (CPUs, FPGAs), ``batched`` where they are NDRange
    work-groups (GPUs, whose fused interpreter would be one work-item a fovea).  ``fused`` falls
    back to ``batched`` where the program's build does not fit the local memory; so the detector
    never fails for want of it.

    Returns
    -------
    dict
        ``device``, ``mode``, ``work_items`` (the PE kernels' work-items per fovea) and
        ``fused_memory`` (the fused build's local memory and slot placement, or why not fused).
    """
    chosen, memory = mode, ""
    if mode == "auto":
        chosen = "fused" if device.work_items == 1 else "batched"
    if chosen == "fused":
        try:
            memory = plan_fused(program, device.device.local_mem_size).describe()
        except InputValueError as error:
            chosen, memory = "batched", str(error)
    return {
        "device": device.name, "mode": chosen, "work_items": str(device.work_items),
        "fused_memory": memory,
    }  # fmt: skip


class FoveaDetector:
    """Detections in frames of one size, by the fovea processors.

    Parameters
    ----------
    width, height : int
        Frame size.
    params : FoveaParams, optional
    device : DeviceContext, optional
        Where every unit runs (default: PoCL's CPU).
    record_stages : bool
        Keep a :class:`~foveacl.detect.stages.StageRecord` of every frame in ``last_stages``
        (for :mod:`foveacl.evaluation.funnel`; it costs the candidate mask's unpacking).

    Attributes
    ----------
    stage_seconds : dict of str to float
        Wall seconds spent in each of :data:`STAGES` so far.
    """

    def __init__(
        self,
        width: int,
        height: int,
        params: FoveaParams | None = None,
        device: DeviceContext | None = None,
        *,
        record_stages: bool = False,
    ) -> None:
        self.params = params or FoveaParams()
        self.record_stages = record_stages
        self.last_stages: StageRecord | None = None
        """With ``record_stages``: what each step kept of the last frame (None before one)."""
        p = self.params
        self.program = detector_program(p)
        self.preprocessor = Preprocessor(
            width, height, a=p.a, g=p.g, polarity=p.polarity, max_foveas=p.max_foveas,
            band=(p.band_low, p.band_high), device=device,
        )  # fmt: skip
        self.result_slot = self.program[-1].target_slot()
        self.history = (
            FrameHistory(self.preprocessor.frame, p.motion_frames) if p.motion_frames else None
        )
        self.background = BackgroundProbe(width, height, p.motion_frames, motion_probe)
        self.frames_seen = 0
        self.stage_seconds = dict.fromkeys(STAGES, 0.0)
        self.soft_core = choose_mode(p.mode, device or default_device(), self.program)
        """What :func:`choose_mode` chose: the mode every frame's fovea program runs in."""
        self._soft_core: SoftCore | None = None

    def detect(self, frame: np.ndarray, number: int | None = None) -> list[Detection]:
        """The detections of one gray frame.

        Parameters
        ----------
        frame : numpy.ndarray
        number : int, optional
            The frame's number (increasing); default: one more than the last.

        Raises
        ------
        InputValueError
            A frame of the wrong size or type (see
            :func:`foveacl.frontend.frame_input.check_frame`).
        """
        self.frames_seen = number = self.frames_seen + 1 if number is None else number
        detections = self._detect(frame)
        clock = time.perf_counter()
        if self.history is not None:
            detections = self._with_background(detections, number)
            self.history.remember(number)
        self._lap("background", clock)
        return detections

    def _with_background(self, detections: list[Detection], number: int) -> list[Detection]:
        """The detections with their background's motion since ``motion_frames`` frames ago."""
        return self.background.measure(
            number, self.preprocessor.frame,
            lambda frames_back: self.history.earlier(number, frames_back), detections,
        )  # fmt: skip

    def _detect(self, frame: np.ndarray) -> list[Detection]:
        """Steps 1 to 5 of the module's text on one frame."""
        clock = time.perf_counter()
        candidates = self.preprocessor.run(frame)
        clock = self._lap("preprocess", clock)
        probes = np.zeros((0, 3), np.float32)
        none = np.zeros(0, np.float32)
        tested = (none, none, np.zeros(0, bool))  # contrast, ring deviation, accepted
        detections: list[Detection] = []
        if candidates.batch is not None:
            core = self._core(candidates.batch)
            core.run(self.program, self.soft_core["mode"])
            objects = core.slot(self.result_slot).to_numpy()
            clock = self._lap("fovea_program", clock)
            probes, boxes = self._label(objects, candidates.foveas)
            clock = self._lap("labelling", clock)
            if len(probes):
                tested = self._tests(ring_probe(self.preprocessor.frame, probes))
                detections = self._accept(boxes, *tested)
                self._lap("cloud_edge", clock)
        if self.record_stages:
            self.last_stages = self._stages(candidates, probes, tested, detections)
        return detections

    def _stages(
        self,
        candidates: Candidates,
        probes: np.ndarray,
        tested: tuple[np.ndarray, np.ndarray, np.ndarray],
        detections: list[Detection],
    ) -> StageRecord:
        """The :class:`StageRecord` of the frame just detected; ``tested``: what
        :meth:`_tests` made of its objects."""
        contrast, deviation, accepted = tested
        return StageRecord(
            g=candidates.g, candidates=candidates.mask, foveas=candidates.foveas,
            probes=probes, ring_deviation=deviation, contrast=contrast, accepted=accepted,
            detections=detections,
        )  # fmt: skip

    def _core(self, foveas: GrayBatch) -> SoftCore:
        """The detector's soft core, made on the first frame with foveas (slots for
        ``max_foveas``), loaded with ``foveas``: its queues, slots and programs serve every
        frame."""
        if self._soft_core is None:
            self._soft_core = SoftCore(foveas, capacity=self.params.max_foveas)
        else:
            self._soft_core.load(foveas)
        return self._soft_core

    def _lap(self, stage: str, start: float) -> float:
        now = time.perf_counter()
        self.stage_seconds[stage] += now - start
        return now

    def _label(self, objects: np.ndarray, foveas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Probes (x, y, radius) and boxes (x, y, w, h) of every fovea's objects that fit
        ``max_area`` and ``max_length``, frame pixels."""
        p = self.params
        stats, centroids, fovea = label_foveas(objects)
        longest = stats[:, 2:4].max(axis=1)
        fits = (stats[:, 4] <= p.max_area) & (longest <= p.max_length)
        radius = np.maximum(p.ring_radius, longest[fits] / 2 + p.ring_margin)
        origin = foveas[fovea[fits], :2]
        probes = np.column_stack([centroids[fits] + origin, radius]).astype(np.float32)
        boxes = stats[fits, :4] + np.column_stack([origin, np.zeros_like(origin)])
        return probes, boxes

    def _accept(
        self, boxes: np.ndarray, contrast: np.ndarray, deviation: np.ndarray, keep: np.ndarray
    ) -> list[Detection]:
        """The objects ``keep`` marks (those that passed :meth:`_tests`), in frame pixels,
        merged."""
        kept = []  # x0, y0, x1, y1, contrast, score, ring deviation
        for index in np.flatnonzero(keep):
            x0, y0, w, h = boxes[index]
            score = abs(contrast[index]) / (1.0 + deviation[index])
            kept.append([x0, y0, x0 + w, y0 + h, contrast[index], score, deviation[index]])
        return [
            Detection(
                float(x0 + x1) / 2,
                float(y0 + y1) / 2,
                float(x1 - x0),
                float(y1 - y0),
                float(c),
                float(s),
                ring_deviation=float(d),
            )
            for x0, y0, x1, y1, c, s, d in merge_boxes(kept, self.params.merge_gap)
        ]

    def _tests(self, stats: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each object's contrast (its core's extreme farther from the ring's mean, minus the
        mean) and ring deviation, from its ring statistics, and whether it passes the cloud-edge
        and contrast tests."""
        p = self.params
        mean, deviation, low, high = stats.T
        dark, bright = low - mean, high - mean
        contrast = np.where(-dark >= bright, dark, bright)
        keep = (
            (deviation <= p.max_ring_std)
            & (np.abs(contrast) >= p.min_contrast)
            & (np.abs(contrast) >= p.min_snr * deviation)
        )
        return contrast, deviation, keep


def merge_boxes(boxes: list[list[float]], gap: float) -> list[list[float]]:
    """The boxes ``[x0, y0, x1, y1, contrast, score, *rest]``, each united in turn with every box
    merged so far that lies less than ``gap`` pixels away.

    Box by box, the merged boxes are walked in order and each one near the new box joins it (the
    union keeps the stronger contrast with what follows the score, and the higher score), so a
    box that has grown may reach the next: the same object seen by two overlapping foveas, and
    the fragments of one aircraft (fuselage and wing tips far away), become one detection.  The
    walk jumps from one near box to the next, each found over every box at once in NumPy: a
    frame of hundreds of objects (a cloud deck's edge) costs a few array operations a box, not a
    quadratic walk.
    """
    merged: list[list[float]] = []
    low = np.empty((len(boxes), 2))  # the merged boxes' x0, y0, in their order
    high = np.empty((len(boxes), 2))  # and their x1, y1
    corners = np.array([box[:4] for box in boxes], float).reshape(-1, 4)
    for box, box_corners in zip(boxes, corners, strict=True):
        joined, start = [], 0
        box_low, box_high = box_corners[:2], box_corners[2:]
        while True:
            count = len(merged)
            # the gap to each merged box from `start` on: the largest of the four side gaps
            apart = np.maximum(low[start:count] - box_high, box_low - high[start:count])
            near = apart.max(axis=1, initial=-np.inf) < gap
            if not near.any():
                break
            start += int(near.argmax())
            box = _unite(box, merged[start])
            box_low, box_high = np.array(box[0:2], float), np.array(box[2:4], float)
            joined.append(start)
            start += 1
        if joined:
            kept = np.ones(len(merged), bool)
            kept[joined] = False
            merged = [other for other, keep in zip(merged, kept, strict=True) if keep]
            low[: len(merged)], high[: len(merged)] = (
                low[: len(kept)][kept],
                high[: len(kept)][kept],
            )
        low[len(merged)], high[len(merged)] = box[0:2], box[2:4]
        merged.append(box)
    return merged


def _unite(box: list[float], other: list[float]) -> list[float]:
    """The union of two boxes, with the stronger contrast (``box``'s on a tie) and what follows
    the score (the stronger object's ring deviation), and the higher score."""
    strongest = box if abs(box[4]) >= abs(other[4]) else other
    return [
        min(box[0], other[0]), min(box[1], other[1]), max(box[2], other[2]),
        max(box[3], other[3]), strongest[4], max(box[5], other[5]), *strongest[6:],
    ]  # fmt: skip


def detector_program(params: FoveaParams) -> list[Instruction]:
    """The detector's fovea program: ``params.program`` with its thresholds at ``contrast``.

    Raises
    ------
    InputValueError
        A program that does not load or assemble, or whose last instruction does not write a
        binary slot (the detector's objects).
    """
    program = _with_threshold(load_program(params.program), params.contrast)
    result_slot = program[-1].target_slot() if program else None
    if not result_slot or not result_slot.startswith("b"):
        raise InputValueError(
            f"program {params.program!r}: its last instruction must write a binary slot, the "
            f"detector's objects; it writes {result_slot!r}"
        )
    return program


def _with_threshold(program: list[Instruction], level: float) -> list[Instruction]:
    """The program with every ``gray.threshold`` level set to ``level``."""
    return [
        replace(instruction, immediate=float(level))
        if instruction.opcode == "gray.threshold"
        else instruction
        for instruction in program
    ]
