"""Monte-Carlo validation and parameter studies: many runs of one scenario.

- :mod:`~feedsim.validation.plan`: seeds ``A:B`` times the ``--grid`` product, resolved up front;
- :mod:`~feedsim.validation.executors`: a local process pool or Ray, workers that compile once;
- :mod:`~feedsim.validation.store`: the Parquet results file, incremental and resumable;
- :mod:`~feedsim.validation.statistics`: pass rates with Wilson intervals, error quantiles;
- :mod:`~feedsim.validation.report`: the report figure;
- :func:`run_sweep` (in :mod:`~feedsim.validation.engine`) ties them together for ``feedsim sweep``.
"""

from __future__ import annotations

from feedsim.validation.engine import SweepResult, run_sweep

__all__ = ["SweepResult", "run_sweep"]
