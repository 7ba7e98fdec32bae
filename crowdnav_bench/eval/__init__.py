"""The evaluator: the paper's 20-goal protocol, results files, executors and `crowdnav-eval`.

Public API: `RunSpec` and `expand_sweep` (what to run), `iter_run` (one run, trial by trial),
`run_sweep` (many runs, written to a `ResultsStore`), `run_summary` / `aggregate` (metrics) and
`format_table`. Importing this package loads no simulator; `iter_run` does, when it runs.
"""

from crowdnav_bench.eval.metrics import run_summary
from crowdnav_bench.eval.protocol import iter_run
from crowdnav_bench.eval.results import ResultsError, ResultsStore, deterministic_view
from crowdnav_bench.eval.spec import RunSpec, expand_sweep
from crowdnav_bench.eval.stats import aggregate, paired_comparison
from crowdnav_bench.eval.sweep import run_sweep
from crowdnav_bench.eval.table import format_table

__all__ = [
    "ResultsError",
    "ResultsStore",
    "RunSpec",
    "aggregate",
    "deterministic_view",
    "expand_sweep",
    "format_table",
    "iter_run",
    "paired_comparison",
    "run_summary",
    "run_sweep",
]
