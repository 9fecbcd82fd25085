"""The ``foveacl`` command line: one module per sub-command.

Sub-commands:
  devices   list every OpenCL platform and device
  ops       check every op against OpenCV on sample foveas and time it beside OpenCV and the FPGA
  budget    a stream's frame budget for a fovea program: the FPGA model beside this device
  run       run a fovea program on saved foveas and store every slot and flag
  trace     a Chrome / Perfetto trace of a program over several frames, model beside device
  simulate  render an encounter (or a suite of them) with ground truth
  detect    detect and track intruders in a video or an image folder
  evaluate  score a detector's parameter sweep, or result files, against ground truth

Exit statuses, the same for every sub-command:
  0  done
  1  done, but part of the work failed and is named in the output (an evaluation job, an op that
     does not match its reference)
  2  stopped by an error foveacl names in one line on standard error: bad usage or input
     (:class:`~foveacl.errors.InputValueError`, :class:`~foveacl.errors.InputTypeError`), a
     device that is missing or failed, a program that does not settle
     (:class:`~foveacl.errors.FoveaclError`)
  130, 143  stopped by SIGINT or SIGTERM (128 + the signal's number), said in one line
     (:mod:`foveacl.cli.signals`): ``detect`` first finishes its frame and writes the outputs of
     the frames done; ``simulate --suite`` keeps the sequences it finished; every other command
     leaves its outputs unwritten

Outputs are transactions (:class:`foveacl.io.outputs.Outputs`): checked before any input frame
is read, written beside their targets and moved onto them at the end, so a command that fails
or is interrupted leaves the earlier files as they were, and a killed one leaves only
``.partial`` files.

Any other exception is a bug in foveacl and ends with Python's traceback.
"""

from __future__ import annotations

from foveacl.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
