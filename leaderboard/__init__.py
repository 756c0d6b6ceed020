"""The clue-gym leaderboard: suites as data, a resumable runner (local or Ray), tables, figures.

::

    clue-gym leaderboard --suite quick --jobs 2      # leaderboard/results/quick/
    clue-gym report --suite quick                    # its tables and the paper's figures

Modules: :mod:`leaderboard.suite` (YAML suites → :class:`Job` dataclasses),
:mod:`leaderboard.jobs` (run one job, write its files atomically), :mod:`leaderboard.runner`
(the backends, resume, the exit-code rule), :mod:`leaderboard.aggregate` (mean ± std tables),
:mod:`leaderboard.figures` and :mod:`leaderboard.report` (the paper's figures and tables).
"""

from leaderboard.suite import Job, Suite, SuiteError, load_suite

__all__ = ["Job", "Suite", "SuiteError", "load_suite"]
