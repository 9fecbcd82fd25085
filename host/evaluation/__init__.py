"""The automatic evaluation framework (paper section 4.2): ``foveacl evaluate``.

Sequences with ground truth (our simulator's folders or the AOT dataset's ``groundtruth.json``)
are evaluated against a detector run over a parameter sweep, or against MOTChallenge result files;
every sequence x parameter set is one job, run in local worker processes or on a Dask cluster.

Modules, one job each:

- :mod:`~foveacl.evaluation.groundtruth`: reading and checking the ground truth;
- :mod:`~foveacl.evaluation.results`: reading MOTChallenge result files;
- :mod:`~foveacl.evaluation.matching`: the two box-matching rules (ours, and the AOT challenge's);
- :mod:`~foveacl.evaluation.metrics`: one sequence's MOT metrics (motmetrics), encounters, range
  bins, false alarms;
- :mod:`~foveacl.evaluation.aot`: the AOT challenge's EDR, HFAR, AFDR and FPPI;
- :mod:`~foveacl.evaluation.sweep`: parameter files and sweep files;
- :mod:`~foveacl.evaluation.jobs`: the jobs and where they run;
- :mod:`~foveacl.evaluation.tables`: per-set tables and the summary;
- :mod:`~foveacl.evaluation.plots`, :mod:`~foveacl.evaluation.report`: PNG plots, the report folder;
- :mod:`~foveacl.evaluation.evaluation`: all of it in one call, :func:`evaluate`;
- :mod:`~foveacl.cli.evaluate`: the ``foveacl evaluate`` sub-command.

In Python: :func:`foveacl.evaluation.evaluation.evaluate`, then
:func:`foveacl.evaluation.report.write_reports`.  The package itself imports nothing, so that
``foveacl``'s other sub-commands start fast.
"""
