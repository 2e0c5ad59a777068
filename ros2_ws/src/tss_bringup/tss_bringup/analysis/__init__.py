"""Analysis: what reads runs (bags, recorded states) and computes from them.

What belongs here, in three layers, each importing only the layers above it:

- **metric modules** (pure functions of sampled arrays, checked on signals with known
  answers; the helpers tests use live here): :mod:`.metrics` (the rebound metrics of
  ``./tss report``), :mod:`.slack_metrics` (slack and snap metrics that converge under
  refinement, and the comparison of two runs), :mod:`.transients` (settling,
  shortfalls, bounce height, score against the paper), :mod:`.libration` (the libration
  a measured distance drives), :mod:`.text` (numbers for tables);
- **bags and figures**: :mod:`.bagdata` (one bag read, and its metrics),
  :mod:`.figures` (the report's figures and figure helpers), :mod:`.report`
  (``./tss report``);
- **experiments**, which run simulations and judge them by the metric modules:
  :mod:`.reproduce` (``./tss reproduce``, its table rows in :mod:`.reproduce_claims`),
  :mod:`.calibration_study` (``./tss reproduce --calibration-study``), :mod:`.converge`
  (``./tss converge``) and :mod:`.model_compare` (``./tss compare``).

The rule (tests/test_package_deps.py checks it): analysis reads bags and computes; it
never imports the tools' command lines (mission, node, replay, recorder_node, live_view,
bag, bench, sweep*), only the libraries it reads and flies runs with (bagio, planning,
simulate, progress). An experiment imports the metric modules and the bag, figure and report
modules, never another experiment; a module ``<experiment>_<part>`` is part of its experiment.
"""
