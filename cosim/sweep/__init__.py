"""Parameter sweeps ("studies"): a grid of closed-loop runs described by a data file.

- :mod:`~ris_predictive_control.cosim.sweep.study` - the study file format and the grid points;
- :mod:`~ris_predictive_control.cosim.sweep.store` - the point store (``points.jsonl``, written
  as points finish) and the result files derived from it;
- :mod:`~ris_predictive_control.cosim.sweep.execute` - running the points (processes or Dask).
"""
