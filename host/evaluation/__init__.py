"""The automatic evaluation framework (paper section 4.2): ``foveacl evaluate``.

Sequences with ground truth (our simulator's folders or the AOT dataset's ``groundtruth.json``)
are evaluated against a detector run over a parameter sweep, or against MOTChallenge result files;
every sequence x parameter set is one job, run in local worker processes or on a Dask cluster.

Modules, one job each:

- :mod:`~foveacl.evaluation.truth`: one sequence's ground truth, what its loaders share;
- :mod:`~foveacl.evaluation.groundtruth`: finding sequences, reading our sequence folders;
- :mod:`~foveacl.evaluation.aotgroundtruth`: reading the AOT dataset's ``groundtruth.json``;
- :mod:`~foveacl.evaluation.results`: reading MOTChallenge result files and AOT results files;
- :mod:`~foveacl.evaluation.matching`: the two box-matching rules (ours, and the AOT challenge's);
- :mod:`~foveacl.evaluation.metrics`: one sequence's MOT metrics (motmetrics), encounters, range
  bins, false alarms;
- :mod:`~foveacl.evaluation.aot`: the AOT challenge's EDR, HFAR, AFDR and FPPI, with
  :mod:`~foveacl.evaluation.aotrule` (its two rule sets, a sequence's counts) and
  :mod:`~foveacl.evaluation.aotencounters` (its encounters);
- :mod:`~foveacl.evaluation.sweep`: parameter files and sweep files;
- :mod:`~foveacl.evaluation.outcome`: what a job returns, shared by the jobs, tables and report;
- :mod:`~foveacl.evaluation.jobs`: the jobs, where they run, and the
  :class:`~foveacl.evaluation.jobs.DetectorRunner` they take to run a detector;
- :mod:`~foveacl.evaluation.tables`: per-set tables and the summary;
- :mod:`~foveacl.evaluation.plots`, :mod:`~foveacl.evaluation.report`: PNG plots, the report folder;
- :mod:`~foveacl.evaluation.evaluation`: all of it in one call, :func:`evaluate`;
- :mod:`~foveacl.cli.evaluate`: the ``foveacl evaluate`` sub-command.

In Python: :func:`foveacl.evaluation.evaluation.evaluate` (with
``runner=foveacl.pipeline.run_on_sequence`` to run a detector), then
:func:`foveacl.evaluation.report.write_reports`.  The package itself imports nothing, so that
``foveacl``'s other sub-commands start fast.

Layering: the modules import one another without a cycle, and none of them imports OpenCL
(pyopencl, :mod:`foveacl.runtime`, :mod:`foveacl.ops`, :mod:`foveacl.pipeline`...), not even
inside a function: the detector comes in as the runner that the caller (``foveacl evaluate``, the
composition root) passes.  ``validation/test_evaluation_runs.py`` checks both.
"""
