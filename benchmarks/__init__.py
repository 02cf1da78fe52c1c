"""quatkit's benchmark suite (``python -m benchmarks.run``; docs/performance.md).

- ``bench_<family>.py``: the cases, one asv-style class per kernel and kind of input,
  each beside its pure-NumPy baseline (``suite.py``: what a case is made of;
  ``cases.py``: all of them, in table order; ``numpy_helpers.py``: the baselines'
  shared pieces);
- ``harness.py``: sampling, the small call and the thread-scaling check;
- ``roofline.py``: the copy-bandwidth limit;
- ``report.py`` and ``plot.py``: the table, the JSON and the picture;
- ``targets.py``: the project's targets (``--targets``);
- ``run.py``: the main job.
"""
