"""What a job returns: the record that the jobs, the tables and the report folder share.

It sits below all three (:mod:`~foveacl.evaluation.jobs` makes it,
:mod:`~foveacl.evaluation.tables` and :mod:`~foveacl.evaluation.report` read it), so that none of
them imports another for it.
"""

from __future__ import annotations

from dataclasses import dataclass

from foveacl.evaluation.metrics import SequenceEvaluation


@dataclass(frozen=True)
class Outcome:
    """What a job returns: its evaluation, or the error that stopped it.

    ``seconds`` is the job's wall time, ``detector_seconds`` the detector's own (decoding
    excluded; 0 for result files), ``skipped`` the frames the detector could not use.
    """

    set_name: str
    sequence: str
    evaluation: SequenceEvaluation | None
    error: str | None
    seconds: float
    detector_seconds: float
    skipped: int
    overlay: bytes | None
