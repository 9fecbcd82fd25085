"""The automatic evaluation framework (paper section 4.2): ``foveacl evaluate``.

Sequences with ground truth (our simulator's folders or the AOT dataset's ``groundtruth.json``)
are evaluated against a detector run over a parameter sweep, or against MOTChallenge result files;
every sequence x parameter set is one job, run in local worker processes or on a Dask cluster.

Modules, one job each:

- :mod:`~host.evaluation.groundtruth`: reading and checking the ground truth;
- :mod:`~host.evaluation.results`: reading MOTChallenge result files;
- :mod:`~host.evaluation.matching`: the two box-matching rules (ours, and the AOT challenge's);
- :mod:`~host.evaluation.metrics`: one sequence's MOT metrics (motmetrics), encounters, range
  bins, false alarms;
- :mod:`~host.evaluation.aot`: the AOT challenge's EDR, HFAR, AFDR and FPPI;
- :mod:`~host.evaluation.sweep`: parameter files and sweep files;
- :mod:`~host.evaluation.jobs`: the jobs and where they run;
- :mod:`~host.evaluation.tables`: per-set tables and the summary;
- :mod:`~host.evaluation.plots`, :mod:`~host.evaluation.report`: PNG plots, the report folder;
- :mod:`~host.evaluation.evaluation`: all of it in one call, :func:`evaluate`;
- :mod:`~host.evaluation.cli`: the ``foveacl evaluate`` sub-command.

In Python: :func:`host.evaluation.evaluation.evaluate`, then
:func:`host.evaluation.report.write_reports`.  The package itself imports nothing, so that
``foveacl``'s other sub-commands start fast.
"""
